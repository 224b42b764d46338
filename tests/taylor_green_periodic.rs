//! Periodic Taylor–Green vortex in the x–z plane on anisotropic cells (dz = 2 dx): exercises
//! the periodic exchange of every field and the anisotropic operators; second order expected.

use bolus::fluid::{FluidBc, FluidParams, NavierStokes, SideBc, VelocityProfile};
use bolus::verify::errors::{errors, Exact};
use bolus_amr::{Geometry, PatchLevel};

const NU: f64 = 0.1;

struct TaylorGreen;

impl VelocityProfile for TaylorGreen {
    fn velocity(&self, x: [f64; 3], t: f64) -> [f64; 3] {
        let f = (-2.0 * NU * t).exp();
        [
            x[0].sin() * x[2].cos() * f,
            0.0,
            -x[0].cos() * x[2].sin() * f,
        ]
    }
}

impl Exact for TaylorGreen {
    fn pressure(&self, x: [f64; 3], t: f64) -> f64 {
        0.25 * ((2.0 * x[0]).cos() + (2.0 * x[2]).cos()) * (-4.0 * NU * t).exp()
    }
}

fn run(n: i64) -> bolus::verify::errors::Errors {
    let tau = 2.0 * std::f64::consts::PI;
    let geom = Geometry::new([n, 4, n / 2], [0.0; 3], [tau, 1.0, tau], [true; 3]);
    let level = PatchLevel::chopped(geom, [16; 3], 4);
    let bc = FluidBc {
        sides: std::array::from_fn(|_| SideBc::Periodic),
    };
    let mut ns = NavierStokes::on_level(
        level,
        bc,
        FluidParams {
            mu: NU,
            ..FluidParams::default()
        },
    );
    ns.set_velocity(&TaylorGreen, 0.0);
    let steps = (n / 4) as usize;
    let dt = 1.0 / steps as f64;
    for _ in 0..steps {
        let st = ns.step(dt, None);
        assert!(st.max_rel_div <= 1e-10, "divergence {}", st.max_rel_div);
    }
    errors(&ns, &TaylorGreen, dt)
}

#[test]
fn taylor_green_second_order_on_anisotropic_periodic_cells() {
    let (c, f) = (run(32), run(64));
    let ou = (c.u_linf / f.u_linf).log2();
    let op = (c.p_l2 / f.p_l2).log2();
    eprintln!("{c:?}\n{f:?}\norders u_linf {ou:.3} p_l2 {op:.3}");
    assert!(ou >= 1.8, "velocity order {ou}");
    // measured 1.935 / 2.18 (docs/verification.md): each bound at most 0.15 below
    assert!(op >= 2.05, "pressure order {op}");
}
