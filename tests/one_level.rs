//! The uniform grid as the one-level hierarchy (issue 13): on one level the hierarchy fluid
//! step and the level-aware transfer reproduce the single-level ones (the IB step's twin is in
//! `tests/ib_integrator.rs`, beside the ring it steps).

use bolus::fluid::{FluidBc, SideBc};
use bolus::ib::level_aware::LevelIb;
use bolus::ib::Kernel;
use bolus::rng::Rng;
use bolus::verify::amr::adjoint::hash01;
use bolus::verify::amr::es_two_level;
use bolus_amr::{Geometry, PatchHierarchy, PatchLevel};

/// On one level the Crank–Nicolson hierarchy step is the single-level step (`docs/amr.md`,
/// "Crank–Nicolson viscosity on the hierarchy"): Ethier–Steinman on 16^3 in 8^3 patches, five
/// steps of the single-level study's dt (the first one repeated as its start asks), velocity
/// and mean-free pressure against `NavierStokes` on the same level. The two differ only in
/// their solvers' iterates (composite against single-level multigrid, each to its tolerance).
#[test]
fn one_level_crank_nicolson_is_the_single_level_step() {
    use bolus::fluid::{FluidParams, ViscousScheme};
    let pool = rayon::ThreadPoolBuilder::new().build().unwrap();
    pool.install(|| {
        let (mut single, _, _, dt) =
            bolus::verify::ethier_steinman::setup(16, 8, FluidParams::default());
        let hier = PatchHierarchy {
            levels: vec![single.level.clone()],
            ratios: Vec::new(),
        };
        let (mut one, _) = es_two_level::fluid_with(hier, ViscousScheme::CrankNicolson);
        let mut worst_u: f64 = 0.0;
        let mut worst_p: f64 = 0.0;
        for _ in 0..5 {
            single.step(dt, None);
            one.step(dt, None);
            let umax = single.u.iter().map(|u| u.max_abs()).fold(0.0, f64::max);
            for d in 0..3 {
                let mut diff = single.u[d].clone();
                diff.axpby(1.0, -1.0, &one.u[0][d]);
                worst_u = worst_u.max(diff.max_abs() / umax);
            }
            let ps = single.pressure_mean_free();
            let mut ph = one.pi[0].clone();
            let mean = ph.sum() / ph.num_owned() as f64;
            ph.add_const(-mean);
            let pmax = ps.max_abs();
            let mut diff = ps.clone();
            diff.axpby(1.0, -1.0, &ph);
            worst_p = worst_p.max(diff.max_abs() / pmax);
        }
        println!("one level against the single-level step: u {worst_u:.3e}, p {worst_p:.3e}");
        assert!(
            worst_u <= BOUND_U,
            "velocity differs by {worst_u:e} of max |u|"
        );
        assert!(
            worst_p <= BOUND_P,
            "pressure differs by {worst_p:e} of max |p|"
        );
    });
}

/// Bounds of `one_level_crank_nicolson_is_the_single_level_step`: round-off. Measured 5.9e-16
/// (velocity) and 2.3e-14 (pressure); a term the two steps treated differently would differ
/// at the truncation error, 1e-3 of the solution here.
const BOUND_U: f64 = 1e-12;
const BOUND_P: f64 = 1e-12;

/// On one level the level-aware transfer is the single-level one (issue 13: the uniform grid
/// as the one-level hierarchy): random nodes on a level of 8 patches with a wall, a traction
/// side and a periodic direction, every node at scale 1; the spread force densities and the
/// interpolated velocities of `LevelIb` against `IbTransfer`, relative to their largest value.
#[test]
fn one_level_transfer_is_the_single_level_transfer() {
    use bolus::ib::IbTransfer;
    use bolus_amr::{Centring, LevelData};
    let g = Geometry::new([16, 16, 8], [0.0; 3], [1.0, 1.0, 0.5], [false, false, true]);
    let level = PatchLevel::chopped(g.clone(), [8, 8, 4], 4);
    let bc = FluidBc {
        sides: [
            SideBc::Wall,
            SideBc::Traction { backflow: 0.0 },
            SideBc::Wall,
            SideBc::Wall,
            SideBc::Periodic,
            SideBc::Periodic,
        ],
    };
    let mut rng = Rng(0x00dd_ba11_5eed);
    let n = 500;
    let xs: Vec<[f64; 3]> = (0..n)
        .map(|_| [rng.uniform(), rng.uniform(), 0.5 * rng.uniform()])
        .collect();
    let fs: Vec<[f64; 3]> = (0..n)
        .map(|_| {
            [
                rng.uniform() - 0.5,
                rng.uniform() - 0.5,
                rng.uniform() - 0.5,
            ]
        })
        .collect();
    let single = IbTransfer::new(level.clone(), bc.clone(), Kernel::Ib4);
    let hier = PatchHierarchy {
        levels: vec![level.clone()],
        ratios: Vec::new(),
    };
    let one = LevelIb::new(hier, bc, Kernel::Ib4);
    let width = vec![g.dx; n];
    let place = one.place(&xs, &width);
    assert!(place.level.iter().all(|&l| l == 0));
    // spreading
    let mut g1 = [0, 1, 2].map(|d| LevelData::new(&level, Centring::Face(d), 0));
    single.spread(&xs, &fs, &mut g1);
    let g2 = one.spread(&place, &xs, &fs);
    let (mut worst, mut top) = (0.0f64, 0.0f64);
    for d in 0..3 {
        // point by point: the two carry different ghost widths
        for p in 0..g1[d].num_patches() {
            let (a, b) = (g1[d].patch(p), g2[0][d].patch(p));
            for q in g1[d].owned_points(p) {
                let (x, y) = (a.get(q[0], q[1], q[2]), b.get(q[0], q[1], q[2]));
                top = top.max(x.abs());
                worst = worst.max((x - y).abs());
            }
        }
    }
    // interpolation of a random field with its ghosts filled as a step leaves them
    let mut u = [0, 1, 2].map(|d| LevelData::new(&level, Centring::Face(d), 2));
    for (d, ud) in u.iter_mut().enumerate() {
        ud.par_for_each(|p, _, a| {
            for q in a.valid().iter() {
                a.set(q[0], q[1], q[2], hash01(0, d, q) + 0.1 * p as f64);
            }
        });
    }
    bolus::fluid::navier_stokes::fill_velocity(&mut u, &one.bc, 1.0, 0.0, None);
    let v1 = single.interpolate(&u, &xs);
    let v2 = one.interpolate(&place, std::slice::from_ref(&u), &xs);
    let (mut worst_i, mut top_i) = (0.0f64, 0.0f64);
    for (a, b) in v1.iter().zip(&v2) {
        for d in 0..3 {
            top_i = top_i.max(a[d].abs());
            worst_i = worst_i.max((a[d] - b[d]).abs());
        }
    }
    println!(
        "one level against IbTransfer: spread {:.3e}, interpolation {:.3e} (relative)",
        worst / top,
        worst_i / top_i
    );
    assert!(worst <= 1e-13 * top, "spread differs by {:e}", worst / top);
    assert!(
        worst_i <= 1e-13 * top_i,
        "interpolation differs by {:e}",
        worst_i / top_i
    );
}
