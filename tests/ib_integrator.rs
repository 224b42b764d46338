//! The explicit midpoint IB step (`bolus::ib::IbIntegrator`): a structure at rest stays at
//! rest, a free pre-stretched ring conserves momentum and contracts symmetrically, a stretched
//! spring pair closes with its midpoint fixed (docs/ib.md, "Time integration").

use bolus::fiber::{Spring, Structure};
use bolus::fluid::{FluidBc, FluidParams, NavierStokes, SideBc};
use bolus::ib::{stiffness_dt, IbIntegrator, Kernel};
use bolus_amr::{Geometry, PatchLevel};
use std::f64::consts::PI;

fn fluid(periodic: bool) -> NavierStokes {
    let geom = Geometry::new([16; 3], [0.0; 3], [1.0; 3], [periodic; 3]);
    let level = PatchLevel::chopped(geom, [8; 3], 4);
    let bc = if periodic {
        FluidBc {
            sides: std::array::from_fn(|_| SideBc::Periodic),
        }
    } else {
        FluidBc::all_walls()
    };
    let params = FluidParams {
        mu: 0.1,
        ..FluidParams::default()
    };
    NavierStokes::on_level(level, bc, params)
}

fn umax(ns: &NavierStokes) -> f64 {
    (0..3).map(|d| ns.u[0][d].max_abs()).fold(0.0, f64::max)
}

/// `sum over faces of u dV` per component (owned faces: each periodic face once).
fn momentum(ns: &NavierStokes) -> [f64; 3] {
    let dv = ns.hier.levels[0].geom.cell_volume();
    std::array::from_fn(|d| ns.u[0][d].sum() * dv)
}

fn centroid(x: &[[f64; 3]]) -> [f64; 3] {
    let n = x.len() as f64;
    std::array::from_fn(|d| x.iter().map(|p| p[d]).sum::<f64>() / n)
}

#[test]
fn stiffness_dt_gives_the_paper_step() {
    // 0.2 mm cells, water, S = 4 kPa: 0.02 ms (docs/ib.md, "Time integration")
    let dt = stiffness_dt(2e-4, 1000.0, 4000.0);
    assert!((dt - 2e-5).abs() < 1e-18, "{dt}");
}

/// Springs at rest length (axis-aligned, exactly representable lengths) in fluid at rest
/// between walls: nothing moves.
#[test]
fn structure_at_rest_stays_at_rest() {
    let mut s = Structure::default();
    for k in 0..2 {
        for j in 0..2 {
            for i in 0..2 {
                let p = |c: usize| 0.375 + 0.25 * c as f64;
                s.nodes.push([p(i), p(j), p(k)]);
            }
        }
    }
    for a in 0..8usize {
        for d in [1usize, 2, 4] {
            if a & d == 0 {
                s.springs.push(Spring::new(a, a | d, 50.0, 0.25));
            }
        }
    }
    let x0 = s.nodes.clone();
    let mut ib = IbIntegrator::on_level(fluid(false), s, Kernel::Ib4, 1.0).unwrap();
    for _ in 0..10 {
        let st = ib.step(1e-3).unwrap();
        assert_eq!(st.max_force, 0.0);
    }
    let u = umax(&ib.fluid);
    eprintln!("at rest: max |u| {u:e}");
    assert!(u < 1e-14, "max |u| = {u}");
    assert_eq!(ib.x, x0);
    assert!((ib.time - 1e-2).abs() < 1e-15);
}

/// A closed ring of N nodes of radius r about the box centre in the plane z = 1/2, springs
/// with rest length `stretch` times the chord.
fn ring(n: usize, r: f64, k: f64, stretch: f64) -> Structure {
    let mut s = Structure::default();
    for j in 0..n {
        let th = 2.0 * PI * j as f64 / n as f64;
        s.nodes.push([0.5 + r * th.cos(), 0.5 + r * th.sin(), 0.5]);
    }
    let chord = 2.0 * r * (PI / n as f64).sin();
    for j in 0..n {
        s.springs
            .push(Spring::new(j, (j + 1) % n, k, stretch * chord));
    }
    s
}

#[test]
fn free_ring_conserves_momentum_and_contracts_symmetrically() {
    let (n, r0) = (64, 0.25);
    let mut ib =
        IbIntegrator::on_level(fluid(true), ring(n, r0, 20.0, 0.8), Kernel::Ib4, 1.0).unwrap();
    let c0 = centroid(&ib.x);
    let dt = 2e-3;
    let (mut f_dt, mut p_max, mut c_max) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..25 {
        let st = ib.step(dt).unwrap();
        f_dt += dt
            * ib.core
                .forces()
                .iter()
                .map(|f| f.iter().map(|v| v.abs()).sum::<f64>())
                .sum::<f64>();
        let p = momentum(&ib.fluid);
        p_max = p.iter().fold(p_max, |m, v| m.max(v.abs()));
        let c = centroid(&ib.x);
        c_max = (0..3).fold(c_max, |m, d| m.max((c[d] - c0[d]).abs()));
        assert!(st.fluid.cfl < 0.5, "CFL {}", st.fluid.cfl);
    }
    let radius: f64 =
        ib.x.iter()
            .map(|p| ((p[0] - 0.5).powi(2) + (p[1] - 0.5).powi(2)).sqrt())
            .sum::<f64>()
            / n as f64;
    let (rmin, rmax) = ib.x.iter().fold((f64::MAX, 0.0f64), |(a, b), p| {
        let r = ((p[0] - 0.5).powi(2) + (p[1] - 0.5).powi(2)).sqrt();
        (a.min(r), b.max(r))
    });
    eprintln!(
        "ring: momentum max {p_max:e} (sum |F| dt {f_dt:e}, rel {:e}), centroid drift {c_max:e}, \
         mean radius {r0} -> {radius}, spread {:e}, max |u| {:e}",
        p_max / f_dt,
        rmax - rmin,
        umax(&ib.fluid)
    );
    assert!(
        p_max <= 1e-12 * f_dt,
        "momentum {p_max} vs sum |F| dt {f_dt}"
    );
    assert!(c_max < 1e-10, "centroid moved {c_max}");
    assert!(radius < r0 - 1e-3, "ring did not contract: {radius}");
    assert!(
        ib.x.iter().all(|p| (p[2] - 0.5).abs() < 1e-12),
        "ring left its plane"
    );
}

#[test]
fn stretched_spring_pair_closes_about_a_fixed_midpoint() {
    let mut s = Structure {
        nodes: vec![[0.35, 0.5, 0.5], [0.65, 0.5, 0.5]],
        ..Default::default()
    };
    s.springs.push(Spring::new(0, 1, 5.0, 0.1));
    let mut ib = IbIntegrator::on_level(fluid(true), s, Kernel::Ib4, 1.0).unwrap();
    let mut d_prev = 0.3;
    let mut m_max = 0.0f64;
    for _ in 0..25 {
        ib.step(2e-3).unwrap();
        let d = ib.x[1][0] - ib.x[0][0];
        assert!(d < d_prev, "nodes did not approach: {d} after {d_prev}");
        d_prev = d;
        let m: [f64; 3] = std::array::from_fn(|c| 0.5 * (ib.x[0][c] + ib.x[1][c]));
        m_max = (0..3).fold(m_max, |a, c| a.max((m[c] - 0.5).abs()));
    }
    eprintln!("pair: distance 0.3 -> {d_prev}, midpoint drift {m_max:e}");
    assert!(m_max < 1e-12, "midpoint moved {m_max}");
}

#[test]
fn node_leaving_the_domain_is_an_error() {
    let s = Structure {
        nodes: vec![[0.5, 0.5, 0.5], [1.2, 0.5, 0.5]],
        ..Default::default()
    };
    let err = IbIntegrator::on_level(fluid(false), s, Kernel::Ib4, 1.0)
        .err()
        .expect("node outside the walls");
    let msg = format!("{err:#}");
    assert!(msg.contains("node 1") && msg.contains("1.2"), "{msg}");
}

/// The node tolerance is a field: 1.5 cells outside a wall (h = 1/16) fails at the default
/// tolerance of one cell and passes at two, clamped onto the wall for the transfer; the error
/// is typed and names the node, its position and the tolerance.
#[test]
fn node_tolerance_is_in_cells_and_configurable() {
    use bolus::ib::IbError;
    let x_out = 1.0 + 1.5 / 16.0;
    let s = Structure {
        nodes: vec![[0.5, 0.5, 0.5], [0.5, x_out, 0.5]],
        ..Default::default()
    };
    let err = IbIntegrator::on_level(fluid(false), s.clone(), Kernel::Ib4, 1.0)
        .err()
        .expect("1.5 cells out with tolerance 1");
    match &err {
        IbError::NodeOutside {
            node: 1,
            dir: 1,
            tolerance,
            x,
            ..
        } => {
            assert_eq!(*tolerance, 1.0);
            assert_eq!(x[1], x_out);
        }
        other => panic!("{other:?}"),
    }
    assert!(
        format!("{err}").contains("more than 1 cells outside"),
        "{err}"
    );
    let mut ib = IbIntegrator::on_level(fluid(false), s.clone(), Kernel::Ib4, 2.0).unwrap();
    let clamped = ib.inside(&ib.x).unwrap();
    assert_eq!(clamped[1][1], 1.0);
    assert_eq!(ib.x[1][1], x_out, "the state keeps the unclamped position");
    ib.step(1e-3).unwrap();
    assert!(IbIntegrator::on_level(fluid(false), s, Kernel::Ib4, 1.49).is_err());
}

/// A much too stiff spring at a large step blows up; the step reports it instead of
/// carrying NaNs on.
#[test]
fn blow_up_is_an_error_naming_step_and_cfl() {
    let mut s = Structure {
        nodes: vec![[0.35, 0.5, 0.5], [0.65, 0.5, 0.5]],
        ..Default::default()
    };
    s.springs.push(Spring::new(0, 1, 1e8, 0.1));
    let mut ib = IbIntegrator::on_level(fluid(true), s, Kernel::Ib4, 1.0).unwrap();
    let mut err = None;
    for _ in 0..200 {
        if let Err(e) = ib.step(1e-2) {
            err = Some(format!("{e:#}"));
            break;
        }
    }
    let msg = err.expect("the run should blow up");
    eprintln!("{msg}");
    assert!(msg.contains("step") && msg.contains("CFL"), "{msg}");
}
