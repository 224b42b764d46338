//! A tensioned closed membrane carried through a periodic box by a uniform flow, the
//! hierarchy regridding as it goes (docs/amr.md, "Verification"): its boxes must follow it,
//! and its enclosed volume must drift no more than on the uniform grid at the fine spacing.

use crate::driver::amr::AmrRule;
use crate::fluid::NavierStokes;
use crate::fluid::{FluidBc, FluidParams, SideBc, UniformVelocity, ViscousScheme};
use crate::ib::IbIntegrator;
use crate::ib::{Kernel, LevelIb, RegridStrategy};
use crate::model::membrane::{enclosed_volume, tensioned_icosphere};
use crate::verify::nan_max;
use bolus_amr::{ClusterParams, Geometry, IntVect, PatchHierarchy, PatchLevel};

/// One run of the moving membrane.
#[derive(Clone, Debug)]
pub struct MovingRun {
    pub levels: usize,
    pub steps: usize,
    pub regrids: usize,
    /// Regrids whose boxes differed from the old ones (the others keep the state in place).
    pub layout_changes: usize,
    /// `max_t |V(t) - V(0)| / V(0)`.
    pub volume_drift: f64,
    /// Distance the membrane's centroid travelled (length).
    pub travelled: f64,
    /// Whether after every regrid every node transferred on its interaction level or finer
    /// (its whole scaled support inside that level's boxes).
    pub boxes_followed: bool,
    /// Time of the first regrid after which some node transferred coarser than its
    /// interaction level, and how many nodes.
    pub first_unfollowed: Option<(f64, usize)>,
    /// Nodes whose interaction level dropped below the finest level by the end (spacing grown
    /// past the hysteresis band).
    pub coarsened_nodes: usize,
}

/// An icosphere (radius 0.15, 2562 nodes, tension 0.002, stiffness 1) starting at
/// (0.3, 0.5, 0.5) in the periodic unit box on a `16^3` base, carried by `u = (1, 0, 0)` for
/// `t_end`; rho = 1, mu = 0.01, dt = 5e-4. `adaptive`: 2 levels (ratio 2) from the node rule,
/// regridding at half a fine cell; else one level at the fine spacing `32^3`.
pub fn run(adaptive: bool, t_end: f64) -> MovingRun {
    let n = if adaptive { 16 } else { 32 };
    let geom = Geometry::new([n; 3], [0.0; 3], [1.0; 3], [true; 3]);
    let base = PatchLevel::chopped(geom.clone(), [16; 3], 4);
    let m = tensioned_icosphere([0.3, 0.5, 0.5], 0.15, 4, 1.0, 0.002);
    let mut s = m.structure;
    s.surface_cells = Some(
        m.triangles
            .iter()
            .map(|t| [t[0], t[1], t[2], t[2]])
            .collect(),
    );
    let r = IntVect::splat(2);
    let mut geoms = vec![geom.clone()];
    if adaptive {
        geoms.push(geom.refine(r));
    }
    let rule = AmrRule::node_rule(
        geoms,
        r,
        ClusterParams::new(0.7, [4; 3], [32; 3]),
        Kernel::Ib4,
    );
    let inter = rule.interaction(&s, &s.nodes, None);
    let hier: PatchHierarchy = rule
        .build(base, &s.nodes, &inter, rule.max_displacement(0.0))
        .0;
    let bc = FluidBc {
        sides: std::array::from_fn(|_| SideBc::Periodic),
    };
    let params = FluidParams {
        rho: 1.0,
        mu: 0.01,
        viscous: ViscousScheme::Explicit,
        ..FluidParams::default()
    };
    let mut fluid = NavierStokes::new(hier.clone(), bc.clone(), params);
    fluid.set_velocity(
        &UniformVelocity {
            value: [1.0, 0.0, 0.0],
            ramp: 0.0,
        },
        0.0,
    );
    let transfer = LevelIb::new(hier, bc, Kernel::Ib4);
    let tris = m.triangles.clone();
    let period = s.period;
    let v0 = enclosed_volume(&s.nodes, &tris, &period);
    let c0 = centroid(&s.nodes);
    let mut it = IbIntegrator::new(
        fluid,
        transfer,
        s,
        inter,
        adaptive.then(|| Box::new(rule) as Box<dyn RegridStrategy>),
    )
    .expect("the membrane is valid");
    let dt = 5e-4;
    let steps = (t_end / dt).round() as usize;
    let (mut drift, mut followed) = (0.0f64, true);
    let mut first_unfollowed = None;
    for _ in 0..steps {
        let st = it.step(dt).expect("moving membrane step");
        drift = nan_max(
            drift,
            (enclosed_volume(&it.x, &tris, &period) - v0).abs() / v0,
        );
        if st.regridded {
            let w = it.interaction.width.clone();
            let place = it.transfer.place(&it.x, &w);
            let off = place
                .level
                .iter()
                .zip(&it.interaction.level)
                .filter(|(t, l)| t < l)
                .count();
            if off > 0 && first_unfollowed.is_none() {
                first_unfollowed = Some((it.time, off));
            }
            followed &= off == 0;
        }
    }
    let c1 = centroid(&it.x);
    let finest = (it.fluid.num_levels() - 1) as u8;
    let coarsened_nodes = it.interaction.level.iter().filter(|&&l| l < finest).count();
    MovingRun {
        levels: it.fluid.num_levels(),
        steps,
        regrids: it.regrids,
        layout_changes: it.layout_changes,
        volume_drift: drift,
        travelled: c1[0] - c0[0],
        boxes_followed: followed,
        first_unfollowed,
        coarsened_nodes,
    }
}

fn centroid(x: &[[f64; 3]]) -> [f64; 3] {
    let n = x.len() as f64;
    [0, 1, 2].map(|d| x.iter().map(|p| p[d]).sum::<f64>() / n)
}

#[cfg(test)]
mod tests {
    /// The full-size pair (at least 100 regrids), printed and held to `bolus verify amr`'s
    /// bounds: `cargo test --release --lib moving_full -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn moving_full() {
        let pool = rayon::ThreadPoolBuilder::new().build().unwrap();
        let mut runs = Vec::new();
        for adaptive in [true, false] {
            let t = std::time::Instant::now();
            let r = pool.install(|| super::run(adaptive, 1.6));
            println!("adaptive {adaptive}: {r:?} in {:?}", t.elapsed());
            runs.push(r);
        }
        let (ad, un) = (&runs[0], &runs[1]);
        assert!(ad.regrids >= 100 && ad.boxes_followed, "{ad:?}");
        let bound = super::super::MOVING_FACTOR * un.volume_drift;
        assert!(
            ad.volume_drift <= bound,
            "drift {} > {bound}",
            ad.volume_drift
        );
    }
}
