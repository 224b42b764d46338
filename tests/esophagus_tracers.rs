//! The bolus's tracers (docs/esophagus.md, "Bolus tracers") on the demo's t = 0 state: the
//! seeding fills the bolus's lumen (every tracer classified in the lumen, their volume the
//! lumen's over the bolus's sections to the lattice's accuracy), and the motion is exact for
//! a uniform flow and second order in `dt` for a rotation about the axis (the kernel
//! interpolates linear fields exactly, so what is left is Heun's rule).

use bolus::diag::esophagus::ring_area;
use bolus::diag::BolusTracers;
use bolus::driver::{esophagus_geometry, ib_setup};
use bolus::fluid::VelocityProfile;
use bolus::io::config::{Config, DEFAULT_CONFIG_TOML};

struct Field(fn([f64; 3]) -> [f64; 3]);

impl VelocityProfile for Field {
    fn velocity(&self, x: [f64; 3], _t: f64) -> [f64; 3] {
        (self.0)(x)
    }
}

/// The demo's integrator at t = 0, its esophagus geometry and tracers of `spacing`.
fn demo(
    spacing: f64,
) -> (
    bolus::ib::IbIntegrator,
    bolus::diag::esophagus::EsophagusGeometry,
    BolusTracers,
) {
    let cfg = Config::from_str(DEFAULT_CONFIG_TOML, "esophagus-demo.toml", &[]).unwrap();
    let mut case = ib_setup(&cfg).unwrap();
    let geo = esophagus_geometry(&cfg, case.esophagus.take().unwrap()).unwrap();
    let it = case.integrator;
    let tr = BolusTracers::new(
        &geo.mesh.tube,
        &geo.lumen_rest_area,
        geo.center,
        &it,
        spacing,
    )
    .unwrap();
    (it, geo, tr)
}

#[test]
fn the_seeding_fills_the_bolus_lumen() {
    let (it, geo, tr) = demo(0.4);
    let s = tr.shares(&it.x);
    assert_eq!(s.in_lumen, 1.0, "{s:?}");
    assert_eq!(s.out + s.elsewhere, 0.0);
    // the lumen's volume over the sections the tracers span, by CSA x section spacing
    let t = &geo.mesh.tube;
    let (zlo, zhi) =
        tr.x.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p[2]), b.max(p[2]))
            });
    let z = |k: usize| it.x[k * t.nodes_per_section + t.ring_offset[0]][2];
    let lumen: f64 = (0..t.n_z - 1)
        .map(|k| {
            let (za, zb) = (z(k), z(k + 1));
            let overlap = (zb.min(zhi + 0.2) - za.max(zlo - 0.2)).max(0.0);
            let a = 0.5
                * (ring_area(t, &it.x, 0, k, geo.center)
                    + ring_area(t, &it.x, 0, k + 1, geo.center));
            a * overlap.min(zb - za)
        })
        .sum();
    let rel = (tr.volume() - lumen).abs() / lumen;
    eprintln!(
        "{} tracers, {} of the lumen's {lumen}: {rel:.2e}",
        tr.x.len(),
        tr.volume()
    );
    // measured 2.2e-3 (3 958 tracers): the lattice's cut cells along the wall, whose errors
    // of either sign mostly cancel; bound under 2x that
    assert!(
        rel < 4e-3,
        "tracers {} of {lumen} ({} tracers)",
        tr.volume(),
        tr.x.len()
    );
    assert!(tr.x.len() > 2000, "{}", tr.x.len());
}

#[test]
fn a_uniform_flow_moves_every_tracer_exactly() {
    let (mut it, _, mut tr) = demo(0.8);
    it.fluid.set_velocity(&Field(|_| [0.0, 0.0, -10.0]), 0.0);
    let x0 = tr.x.clone();
    let dt = 1e-3;
    tr.advance(&it, dt).unwrap(); // the first step starts from the t = 0 velocity, zero
    for _ in 0..20 {
        tr.advance(&it, dt).unwrap();
    }
    let want = -10.0 * (0.5 * dt + 20.0 * dt);
    for (a, b) in tr.x.iter().zip(&x0) {
        assert!((a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12);
        assert!(
            (a[2] - b[2] - want).abs() < 1e-12,
            "{} vs {want}",
            a[2] - b[2]
        );
    }
}

#[test]
fn a_rotation_is_followed_at_second_order_in_dt() {
    // solid-body rotation about the axis (0, 0) at 20 rad/s for 0.02 s (0.4 rad)
    let err = |n: usize| {
        let (mut it, _, mut tr) = demo(0.8);
        it.fluid
            .set_velocity(&Field(|x| [-20.0 * x[1], 20.0 * x[0], 0.0]), 0.0);
        let dt = 0.02 / n as f64;
        // the t = 0 velocity of the seeding is zero: start from the rotation's own
        tr.advance(&it, 0.0).unwrap();
        let x0 = tr.x.clone();
        for _ in 0..n {
            tr.advance(&it, dt).unwrap();
        }
        let (c, s) = (0.4f64.cos(), 0.4f64.sin());
        tr.x.iter()
            .zip(&x0)
            .map(|(a, b)| {
                let want = [c * b[0] - s * b[1], s * b[0] + c * b[1]];
                ((a[0] - want[0]).powi(2) + (a[1] - want[1]).powi(2)).sqrt()
            })
            .fold(0.0, f64::max)
    };
    let (e1, e2) = (err(10), err(20));
    let order = (e1 / e2).log2();
    eprintln!("rotation errors {e1:e}, {e2:e}: order {order:.3}");
    assert!(order > 1.85, "errors {e1:e}, {e2:e}: order {order}");
    // measured 3.4e-4 at n = 10 (bound under 2x)
    assert!(e1 < 6e-4, "{e1}");
}
