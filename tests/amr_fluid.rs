//! The Navier–Stokes step on a hierarchy: the composite velocity stays discretely
//! divergence-free to solver tolerance through the steps and through a regrid onto another
//! layout (docs/amr.md, "Time step on the hierarchy").

use bolus::analytic::ethier_steinman::EthierSteinman;
use bolus::fluid::hierarchy::HierarchyNavierStokes;
use bolus::verify::amr::es_two_level;
use bolus_amr::{IBox, IntVect, PatchHierarchy, PatchLevel};

fn es_fluid(n: i64) -> (HierarchyNavierStokes, EthierSteinman) {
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
