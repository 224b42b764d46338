//! Muscle activation on one level and on two (issue 13): the rest-length laws travel with the
//! structure, so the uniform and the hierarchy IB integrators both apply them. A z-periodic
//! tube segment whose circumferential springs contract under a stationary Gaussian activation
//! (`a(z) = a0 exp(-(z - z0)^2 / 2 lambda^2)`, docs/fibers.md, "Force laws and energies") is
//! stepped on a uniform grid of `h` and on a two-level grid (base `2h`, a fixed fine box of
//! `h` around the tube, every node interacting with the fine level).

use bolus::fiber::{ActivationProfile, ActivationWave, ActiveStrain, MuscleActivation, Structure};
use bolus::fluid::{FluidBc, FluidParams, NavierStokes, SideBc};
use bolus::ib::{IbIntegrator, Interaction, Kernel, LevelIb};
use bolus::model::convert::FAMILY_CIRCUMFERENTIAL;
use bolus::model::{generate_tube, tube_structure, TubeMesh, TubeSpec, TubeStructureOptions};
use bolus_amr::{Geometry, IBox, IntVect, PatchHierarchy, PatchLevel};

/// Fine cell size (length).
const H: f64 = 0.125;
/// Peak reduction of the circumferential rest lengths.
const A0: f64 = 0.1;
/// Gaussian width of the activation (length).
const LAMBDA: f64 = 0.3;

/// The activation: a wave so slow (`c = 1e-3`) that over the run its segment `(0, 2)` and
/// centre `z0 = 1` stand still, started long ago (`t0 = -2000`).
fn activation() -> MuscleActivation {
    MuscleActivation {
        strain: ActiveStrain::Reference,
        wave: ActivationWave {
            length: 2.0,
            speed: 1e-3,
            segment: 2.0,
            t0: -2000.0,
        },
        profile: ActivationProfile::Gaussian {
            a0: A0,
            lambda: LAMBDA,
        },
    }
}

/// The tube of `configs/tube_segment.toml` at rest (radii 1 to 1.25, 3 rings of 64 nodes, 16
/// sections over the period 2, S = 4e4) in the box `[-2, 2]^2 x [0, 2]`, centred on the axis
/// `x = y = 0`, its circumferential springs activated.
fn tube() -> (Structure, TubeMesh) {
    let spec = TubeSpec {
        inner_radius: 1.0,
        outer_radius: 1.25,
        length: 2.0,
        layers: vec![(3, 64)],
        n_z: 16,
        modulus: 4e4,
        periodic_z: true,
        hold_ends: false,
        predilate_inner_radius: None,
    };
    let mesh = generate_tube(&spec).expect("the segment's spec is valid");
    let opts = TubeStructureOptions {
        radial_tension_only: true,
        ..Default::default()
    };
    let mut s = tube_structure(&mesh, &opts);
    let law = s.rest_laws.register(activation());
    for sp in s
        .springs
        .iter_mut()
        .filter(|sp| sp.family == FAMILY_CIRCUMFERENTIAL)
    {
        sp.rest_fn = Some(law);
    }
    (s, mesh)
}

fn bc() -> FluidBc {
    FluidBc {
        sides: std::array::from_fn(|i| {
            if i >= 4 {
                SideBc::Periodic
            } else {
                SideBc::Traction {
                    backflow: 0.0,
                    full: true,
                }
            }
        }),
    }
}

fn params() -> FluidParams {
    FluidParams {
        rho: 1.0,
        mu: 1.0,
        ..FluidParams::default()
    }
}

/// `[-2, 2]^2 x [0, 2]` at cell size `h`.
fn geometry(h: f64) -> Geometry {
    let n = (4.0 / h).round() as i64;
    let nz = (2.0 / h).round() as i64;
    Geometry::new(
        [n, n, nz],
        [-2.0, -2.0, 0.0],
        [2.0, 2.0, 2.0],
        [false, false, true],
    )
}

/// The uniform integrator at `H`.
fn uniform() -> IbIntegrator {
    let level = PatchLevel::chopped(geometry(H), [16, 16, 16], 4);
    let ns = NavierStokes::on_level(level, bc(), params());
    IbIntegrator::on_level(ns, tube().0, Kernel::Ib4, 1.0).expect("the tube fits the box")
}

/// The two-level integrator: base `2 H`, the fine box `[-1.5, 1.5]^2 x [0, 2]` at `H`, every
/// node on level 1 with the fine kernel width.
fn two_level() -> IbIntegrator {
    let g0 = geometry(2.0 * H);
    let base = PatchLevel::chopped(g0.clone(), [8, 8, 8], 4);
    let r = IntVect::splat(2);
    // coarse cells [2, 14) in x and y (-1.5..1.5), all 8 in z
    let fine = IBox::new(IntVect::new(2, 2, 0), IntVect::new(13, 13, 7)).refine(r);
    let boxes = bolus_amr::geom::chop(&[fine], [12, 12, 16], 4);
    let hier = PatchHierarchy {
        levels: vec![base, PatchLevel::new(g0.refine(r), boxes)],
        ratios: vec![r],
    };
    let (s, _) = tube();
    let n = s.n_nodes();
    let inter = Interaction {
        level: vec![1; n],
        leak: vec![false; n],
        width: vec![[H; 3]; n],
    };
    let fluid = NavierStokes::new(hier.clone(), bc(), params());
    let transfer = LevelIb::new(hier, bc(), Kernel::Ib4);
    IbIntegrator::new(fluid, transfer, s, inter, None).expect("the tube is valid")
}

/// The rest length `(1 - a(z, t)) r0` (docs/fibers.md, "Force laws and energies") at time
/// `t`, written out here from the Gaussian profile about `z0(t) = L - c (t - t0) + dL / 2`
/// (not through `MuscleActivation`).
fn expected_rest(r0: f64, z: f64, t: f64) -> f64 {
    let z0 = 2.0 - 1e-3 * (t + 2000.0) + 1.0;
    let dz = z - z0;
    (1.0 - A0 * (-0.5 * dz * dz / (LAMBDA * LAMBDA)).exp()) * r0
}

#[test]
fn an_activated_spring_has_the_same_force_on_one_level_and_on_two() {
    let dt = 1.25e-4;
    let mut one = uniform();
    let mut two = two_level();
    one.step(dt).expect("uniform step");
    two.step(dt).expect("two-level step");
    // From rest X^{n+1/2} = X^n on both, so the forces at t = dt/2 are those of the same
    // positions and the same activated rest lengths: bit for bit.
    let (f1, f2) = (one.core.forces(), two.core.forces());
    assert!(f1.iter().zip(f2).all(|(a, b)| a == b));
    let (r1, r2) = (one.core.rest_lengths(), two.core.rest_lengths());
    assert_eq!(r1, r2);
    let s = &one.structure;
    let mut worst: f64 = 0.0;
    let mut shortened = 0;
    for (sp, &r) in s.springs.iter().zip(r1) {
        let want = match sp.rest_fn {
            Some(_) => expected_rest(sp.rest_length, sp.z_ref, 0.5 * dt),
            None => sp.rest_length,
        };
        worst = worst.max((r - want).abs() / sp.rest_length);
        shortened += usize::from(r < sp.rest_length * (1.0 - 1e-3));
    }
    assert!(worst < 1e-14, "rest length off by {worst:e} of r0");
    // the Gaussian shortens the circumferential springs of the middle sections
    assert!(shortened > 3 * 64, "only {shortened} springs shortened");
    let fmax = f1
        .iter()
        .map(|f| (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt())
        .fold(0.0, f64::max);
    assert!(fmax > 1.0, "activation gives no force ({fmax})");
}

/// Mean inner radius of the sections nearest `z = 1` (the activation's centre) and `z = 0`.
fn inner_radii(mesh: &TubeMesh, x: &[[f64; 3]]) -> (f64, f64) {
    let ring = |k: usize| {
        let n = mesh.ring_n_theta[0];
        (0..n)
            .map(|j| {
                let p = x[mesh.node_index(0, j, k)];
                (p[0] * p[0] + p[1] * p[1]).sqrt()
            })
            .sum::<f64>()
            / n as f64
    };
    (ring(mesh.n_z / 2), ring(0))
}

#[test]
fn an_activated_tube_contracts_the_same_on_one_level_and_on_two() {
    let (_, mesh) = tube();
    let dt = 1.25e-4;
    let steps = 200;
    let mut one = uniform();
    let mut two = two_level();
    for _ in 0..steps {
        one.step(dt).expect("uniform step");
        two.step(dt).expect("two-level step");
    }
    let (m1, e1) = inner_radii(&mesh, &one.x);
    let (m2, e2) = inner_radii(&mesh, &two.x);
    let (d1, d2) = (m1 - 1.0, m2 - 1.0);
    eprintln!(
        "mid-section inner radius change: one level {d1:.6e}, two levels {d2:.6e}; end \
         section {:.6e} / {:.6e}",
        e1 - 1.0,
        e2 - 1.0
    );
    // the middle contracts (and, the lumen volume being fixed, the ends bulge)
    assert!(d1 < -1e-3 && d2 < -1e-3, "no contraction: {d1:e}, {d2:e}");
    assert!(e1 > 1.0 && e2 > 1.0, "the ends do not bulge: {e1}, {e2}");
    let rel = (d1 - d2).abs() / d1.abs();
    eprintln!("relative difference of the contraction: {rel:.3e}");
    assert!(rel < BOUND, "contraction differs by {rel:.3e} of itself");
}

/// Bound on the relative difference of the mid-section contraction: twice the 2.95e-3 measured
/// (docs/amr.md, "Activation on a hierarchy", says where the difference comes from).
const BOUND: f64 = 6e-3;
