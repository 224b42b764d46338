//! The Navier–Stokes step on a hierarchy: the composite velocity stays discretely
//! divergence-free to solver tolerance through the steps and through a regrid onto another
//! layout (docs/amr.md, "Time step on the hierarchy").

use bolus::analytic::ethier_steinman::EthierSteinman;
use bolus::fluid::NavierStokes;
use bolus::verify::amr::es_two_level;
use bolus_amr::{IBox, IntVect, PatchHierarchy, PatchLevel};

fn es_fluid(n: i64) -> (NavierStokes, EthierSteinman) {
    es_two_level::fluid(es_two_level::hierarchy(n))
}

#[test]
fn composite_divergence_stays_at_solver_tolerance_over_the_steps() {
    let pool = rayon::ThreadPoolBuilder::new().build().unwrap();
    let r = pool.install(|| es_two_level::run(8));
    println!("{r:?}");
    assert!(r.max_rel_div <= 1e-12, "max_rel_div {:e}", r.max_rel_div);
    assert!(r.errors.u_linf.is_finite() && r.errors.u_linf < 0.05);
}

#[test]
fn a_regrid_keeps_the_velocity_divergence_free_and_accurate() {
    let (mut ns, es) = es_fluid(16);
    for _ in 0..5 {
        ns.step(2e-4, None);
    }
    let before = ns.max_rel_div();
    // a new level 1: the old box [4, 11]^3 shifted by one coarse cell in x and grown in y
    // (at least two coarse cells from every wall: docs/amr.md, "Known limitations")
    let base = ns.hier.levels[0].clone();
    let r = IntVect::splat(2);
    let fine = IBox::new(IntVect::new(3, 3, 4), IntVect::new(10, 12, 11)).refine(r);
    let new = PatchHierarchy {
        levels: vec![
            base.clone(),
            PatchLevel::new(base.geom.refine(r), vec![fine]),
        ],
        ratios: vec![r],
    };
    ns.regrid(new);
    let after = ns.max_rel_div();
    println!("max_rel_div before {before:e}, after the regrid {after:e}");
    assert!(after <= 1e-12, "after the regrid: {after:e}");
    // the new fine cells hold interpolated data: still close to the exact solution
    for _ in 0..3 {
        let st = ns.step(2e-4, None);
        println!(
            "step after regrid: div {:e} cycles {}",
            st.max_rel_div, st.poisson.cycles
        );
        assert!(st.max_rel_div <= 1e-12, "{:e}", st.max_rel_div);
    }
    let mut worst: f64 = 0.0;
    let g = ns.hier.levels[1].geom.clone();
    for d in 0..3 {
        let c = bolus_amr::Centring::Face(d);
        let u = &ns.u[1][d];
        for p in 0..u.num_patches() {
            for q in u.owned_points(p) {
                let x = g.position(q, c);
                let ex = es.velocity(x, ns.time)[d];
                worst = worst.max((u.patch(p).get(q[0], q[1], q[2]) - ex).abs());
            }
        }
    }
    println!("fine-level velocity error after the regrid and 3 steps: {worst:e}");
    // the two-level state on 16^3 carries errors of about 1e-2 (docs/amr.md); a regrid that
    // broke the interpolation would show O(1)
    assert!(worst < 0.05, "{worst:e}");
}

/// The CI twin of `bolus verify amr`'s moving membrane: six regrids in t = 0.1.
#[test]
fn a_carried_membrane_is_followed_by_its_boxes_and_keeps_its_volume() {
    let pool = rayon::ThreadPoolBuilder::new().build().unwrap();
    let (ad, un) = pool.install(|| {
        (
            bolus::verify::amr::moving::run(true, 0.1),
            bolus::verify::amr::moving::run(false, 0.1),
        )
    });
    println!("{ad:?}\n{un:?}");
    assert!(ad.regrids >= 5 && ad.boxes_followed, "{ad:?}");
    assert!((ad.travelled - 0.1).abs() < 1e-3, "{ad:?}");
    let bound = bolus::verify::amr::MOVING_FACTOR * un.volume_drift;
    assert!(
        ad.volume_drift <= bound,
        "drift {:e} > {bound:e}",
        ad.volume_drift
    );
}

/// The Ethier–Steinman velocity with point values at face centres for face averages.
struct Points(EthierSteinman);

impl bolus::fluid::VelocityProfile for Points {
    fn velocity(&self, x: [f64; 3], t: f64) -> [f64; 3] {
        self.0.velocity(x, t)
    }
    fn face_average(&self, comp: usize, lo: [f64; 3], hi: [f64; 3], t: f64) -> f64 {
        let c = std::array::from_fn(|d| 0.5 * (lo[d] + hi[d]));
        self.0.velocity(c, t)[comp]
    }
}

/// The truncation error `L_h u - lap u` of the explicit viscous term on the composite faces
/// of the two-level Ethier–Steinman hierarchy (fine box `[-1/2, 1/2]^3`), point values, ghosts
/// as a step fills them (`lap u = -d^2 u` for this flow). Returns the max over (uncovered
/// coarse faces within two coarse cells of the fine box, fine faces within half a fine cell
/// of its surface), walls excluded.
fn interface_truncation(n: i64) -> (f64, f64) {
    use bolus::fluid::viscous::add_laplacian;
    use bolus::fluid::{FluidBc, SideBc};
    use bolus_amr::{Centring, LevelData};
    use std::sync::Arc;
    let (mut ns, es) = es_fluid(n);
    ns.bc = FluidBc {
        sides: std::array::from_fn(|_| SideBc::Velocity(Arc::new(Points(es)))),
    };
    ns.set_velocity(&Points(es), 0.0);
    ns.fill_velocity_ghosts(0.0);
    ns.sharpen_covered(0.0);
    let mut worst = [0.0f64; 2];
    for (l, w) in worst.iter_mut().enumerate() {
        let g = ns.hier.levels[l].geom.clone();
        let h = g.dx[0];
        for d in 0..3 {
            let c = Centring::Face(d);
            let u = &ns.u[l][d];
            let mut out = LevelData::new(&u.level, c, 0);
            add_laplacian(u, &mut out, 1.0, |p| u.level.valid(p, c));
            for p in 0..u.num_patches() {
                for q in u.owned_points(p) {
                    let x = g.position(q, c);
                    if x.iter().any(|v| (v.abs() - 1.0).abs() < 2.5 * h) {
                        continue;
                    }
                    // signed distance to the fine box surface, in this level's cells
                    let dist = x.iter().map(|v| v.abs() - 0.5).fold(f64::MIN, f64::max) / h;
                    let counts = match l {
                        0 => dist > 1e-9 && dist <= 2.0 + 1e-9,
                        _ => dist >= -0.5 - 1e-9,
                    };
                    if counts {
                        let lap = -es.d * es.d * es.velocity(x, 0.0)[d];
                        let tau = (out.patch(p).get(q[0], q[1], q[2]) - lap).abs();
                        *w = w.max(tau);
                    }
                }
            }
        }
    }
    (worst[0], worst[1])
}

/// The coarse faces beside a fine box read covered faces in their explicit Laplacian. With
/// the covered faces at the fine field's point values (`sharpen_covered`) the truncation
/// error there is second order; with face-area averages it would be `O(1)` (0.12–0.14 at
/// every n: `O(h^2) / h^2`). The fine faces at the interface read quadratic coarse-fine
/// ghosts: `O(h^3) / h^2`, first order.
#[test]
fn coarse_faces_beside_a_fine_box_see_second_order_covered_values() {
    let (c16, f16) = interface_truncation(16);
    let (c32, f32) = interface_truncation(32);
    let (oc, of) = ((c16 / c32).log2(), (f16 / f32).log2());
    println!("coarse beside the box {c16:.3e} -> {c32:.3e} (order {oc:.2}); fine at the interface {f16:.3e} -> {f32:.3e} (order {of:.2})");
    assert!(oc >= 1.8, "coarse-side truncation order {oc}");
    assert!(of >= 0.9, "fine-side truncation order {of}");
}

/// `u_x = (1 + z^2 - z^4/2)(0.7 - 1.3 y + 2.1 y^2)`, `u_y = u_z = 0`: quadratic in the wall
/// normal `y`, quartic along the wall in `z`.
struct WallProfile;

impl bolus::fluid::VelocityProfile for WallProfile {
    fn velocity(&self, x: [f64; 3], _t: f64) -> [f64; 3] {
        let z = x[2];
        let y = x[1];
        [
            (1.0 + z * z - 0.5 * z.powi(4)) * (0.7 - 1.3 * y + 2.1 * y * y),
            0.0,
            0.0,
        ]
    }
}

/// The two tangential ghost layers of `u_x` beside the prescribed-velocity side `y = 0`,
/// against the exact face averages there, for each wall rule: the worst error.
fn wall_ghost_error(rule: bolus::fluid::bc::WallGhost) -> f64 {
    use bolus::fluid::bc::{fill_velocity_boundary, set_face_averages, VelocityProfile};
    use bolus::fluid::{FluidBc, SideBc};
    use bolus_amr::{Centring, Geometry, LevelData};
    use std::sync::Arc;
    let g = Geometry::new([8, 8, 8], [0.0; 3], [1.0; 3], [false; 3]);
    let level = PatchLevel::chopped(g.clone(), [4, 4, 4], 2);
    let bc = FluidBc {
        sides: std::array::from_fn(|_| SideBc::Velocity(Arc::new(WallProfile))),
    };
    let mut u = [0, 1, 2].map(|d| LevelData::new(&level, Centring::Face(d), 2));
    set_face_averages(&mut u, &WallProfile, 0.0);
    for ud in u.iter_mut() {
        ud.exchange();
    }
    fill_velocity_boundary(&mut u, &bc, 1.0, 0.0, None, rule);
    let c = Centring::Face(0);
    let mut worst = 0.0f64;
    for p in 0..u[0].num_patches() {
        let a = u[0].patch(p);
        let v = *a.valid();
        for j in [-1, -2] {
            for k in v.lo[2]..=v.hi[2] {
                for i in v.lo[0]..=v.hi[0] {
                    if v.lo[1] != 0 {
                        continue;
                    }
                    let x = g.position(IntVect::new(i, j, k), c);
                    let (mut lo, mut hi) = (x, x);
                    for e in 1..3 {
                        lo[e] -= 0.5 * g.dx[e];
                        hi[e] += 0.5 * g.dx[e];
                    }
                    let exact = WallProfile.face_average(0, lo, hi, 0.0);
                    worst = worst.max((a.get(i, j, k) - exact).abs());
                }
            }
        }
    }
    worst
}

/// The face-average wall rule reproduces the face averages of a profile quadratic across the
/// wall in both ghost layers (the wall value averaged along it by 3-point Gauss, exact for the
/// quartic); the point rule, which the implicit single-level solve shares with its multigrid,
/// is off by `O(h^2)` there.
#[test]
fn the_face_average_wall_ghost_is_exact_for_quadratics_across_the_wall() {
    use bolus::fluid::bc::WallGhost;
    let (avg, pts) = (
        wall_ghost_error(WallGhost::Averages),
        wall_ghost_error(WallGhost::Points),
    );
    println!("ghost error: averages {avg:.2e}, points {pts:.2e}");
    assert!(avg <= 1e-13, "face-average rule: {avg:e}");
    assert!(pts >= 1e-4, "the point rule should differ: {pts:e}");
}
