//! Multigrid convergence on the Helmholtz/Poisson operator: rates per V-cycle, independence of
//! the patch split, discretisation error order against exact solutions.

use bolus_amr::geom::IBox;
use bolus_amr::mg::{BcKind, HelmholtzOp, LevelOp, MgParams, Multigrid};
use bolus_amr::{Centring, Geometry, LevelData, PatchLevel};
use std::f64::consts::PI;

fn level(
    n: [i64; 3],
    len: [f64; 3],
    max_box: i64,
    periodic: [bool; 3],
) -> std::sync::Arc<PatchLevel> {
    PatchLevel::chopped(Geometry::new(n, [0.0; 3], len, periodic), [max_box; 3], 4)
}

/// Fill `f` with `g(x)` at the points of its centring.
fn set_fn(f: &mut LevelData, g: impl Fn([f64; 3]) -> f64 + Sync) {
    let geom = f.level.geom.clone();
    let c = f.centring;
    f.par_for_each(|_, o, a| {
        for p in o.iter().flat_map(IBox::iter) {
            let n = a.at(p);
            a.data_mut()[n] = g(geom.position(p, c));
        }
    });
}

fn solve_rate(n: i64, aspect: f64, bc: BcKind, centring: Centring) -> (f64, usize) {
    let lev = level([n; 3], [1.0, 1.0, aspect], 32, [false; 3]);
    let op = HelmholtzOp::new(lev, centring, 0.0, 1.0, [bc; 6]);
    let mut mg = Multigrid::new(
        op,
        MgParams {
            tol: 1e-10,
            max_cycles: 40,
            ..Default::default()
        },
    );
    let mut f = mg.op().new_data();
    // a rough right side: deterministic pseudo-random values
    let mut s = 12345u64;
    f.par_for_each(|_, _, _| {});
    for a in f.arrays_mut() {
        for v in a.data_mut() {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            *v = ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5;
        }
    }
    let mut x = mg.op().new_data();
    let st = mg.solve(&mut x, &f);
    (st.mean_rate(), st.cycles)
}

#[test]
fn poisson_rates_cell_centred() {
    for bc in [BcKind::Dirichlet, BcKind::Neumann] {
        for aspect in [1.0, 2.0, 5.0, 20.0] {
            let (rate, cycles) = solve_rate(32, aspect, bc, Centring::Cell);
            eprintln!("bc {bc:?} aspect {aspect}: rate {rate:.3} cycles {cycles}");
            assert!(rate <= 0.15, "rate {rate}");
        }
    }
}

#[test]
fn poisson_second_order_dirichlet() {
    let mut errs = Vec::new();
    for n in [16, 32] {
        let lev = level([n; 3], [1.0; 3], 8, [false; 3]);
        let op = HelmholtzOp::new(lev, Centring::Cell, 0.0, 1.0, [BcKind::Dirichlet; 6]);
        let mut mg = Multigrid::new(
            op,
            MgParams {
                tol: 1e-12,
                ..Default::default()
            },
        );
        let mut f = mg.op().new_data();
        let ex = |x: [f64; 3]| (PI * x[0]).sin() * (PI * x[1]).sin() * (PI * x[2]).sin();
        set_fn(&mut f, |x| 3.0 * PI * PI * ex(x));
        let mut u = mg.op().new_data();
        let st = mg.solve(&mut u, &f);
        assert!(st.converged);
        let mut e = mg.op().new_data();
        set_fn(&mut e, ex);
        e.axpby(1.0, -1.0, &u);
        errs.push(e.max_abs());
    }
    let order = (errs[0] / errs[1]).log2();
    eprintln!("errors {errs:?} order {order}");
    assert!(order > 1.9, "order {order}");
}
