//! The [`LevelOutput`]s of a Navier–Stokes state on a patch hierarchy.

use super::error::{ensure, Result};
use super::LevelOutput;
use crate::fluid::NavierStokes;
use bolus_amr::composite::inner::remove_composite_mean;
use bolus_amr::composite::ops::composite_divergence;
use bolus_amr::{LevelData, TagSet};

/// Cell vector array of the fluid velocity (length/time): per cell, the mean of its two
/// faces' normal components, from [`NavierStokes::u`]. Same name as the uniform
/// run's output (docs/running.md).
pub const FLUID_VELOCITY: &str = "velocity";
/// Cell scalar array of the physical pressure `p = rho pi` (pressure units) at `t - dt/2`,
/// from [`NavierStokes::pi`], its composite mean removed when no side fixes the
/// pressure's level.
pub const PRESSURE: &str = "pressure";
/// Cell scalar array of the composite divergence `D_c u` (1/time) of the face velocity, 0 on
/// covered cells.
pub const DIVERGENCE: &str = "divergence";

/// The derived fields of an output step that `ns` does not hold itself: the physical
/// pressure `rho pi` of every level (mean-free over the composite cells when the pressure is
/// determined up to a constant, else as held) and the composite divergence.
pub struct HierarchyFields {
    pub pressure: Vec<LevelData>,
    pub divergence: Vec<LevelData>,
}

impl HierarchyFields {
    pub fn new(ns: &NavierStokes) -> Self {
        let rho = ns.params.rho;
        let mut pressure: Vec<LevelData> = ns
            .pi
            .iter()
            .map(|pi| {
                let mut p = pi.clone();
                p.scale(rho);
                p
            })
            .collect();
        if ns.bc.pressure_singular() {
            remove_composite_mean(ns.grid(), &mut pressure);
        }
        let mut divergence = ns.grid().new_cells();
        composite_divergence(ns.grid(), &ns.u, &mut divergence);
        HierarchyFields {
            pressure,
            divergence,
        }
    }

    /// One [`LevelOutput`] per level of `ns` (coarsest first) holding [`FLUID_VELOCITY`],
    /// [`PRESSURE`] and [`DIVERGENCE`], ready for [`super::write_step`]; `self` must be built from `ns`.
    ///
    /// `tags[l]`, when `Some`, is level `l`'s refinement tag set (cells of level `l`, e.g. the
    /// tags the last regrid clustered into level `l + 1`), written as the [`super::TAGS`]
    /// array of level `l`; `tags` may be shorter than the hierarchy (levels without an entry
    /// get no tag array) but not longer.
    ///
    /// Values are written as held: coarse cells under a finer level hold the average of their
    /// children between steps (`NavierStokes`'s invariant), and ParaView hides them
    /// by itself (vtkOverlappingAMR blanking).
    pub fn outputs<'a>(
        &'a self,
        ns: &'a NavierStokes,
        tags: &[Option<&'a TagSet>],
    ) -> Result<Vec<LevelOutput<'a>>> {
        let n = ns.hier.num_levels();
        ensure!(
            ns.u.len() == n && self.pressure.len() == n,
            "hierarchy outputs: {} velocity and {} pressure levels for {n} levels",
            ns.u.len(),
            self.pressure.len()
        );
        ensure!(
            tags.len() <= n,
            "hierarchy outputs: tags for {} levels, the hierarchy has {n}",
            tags.len()
        );
        Ok((0..n)
            .map(|l| {
                let u = &ns.u[l];
                let out = LevelOutput::new(&ns.hier.levels[l])
                    .vector(FLUID_VELOCITY, [&u[0], &u[1], &u[2]])
                    .scalar(PRESSURE, &self.pressure[l])
                    .scalar(DIVERGENCE, &self.divergence[l]);
                match tags.get(l).copied().flatten() {
                    Some(t) => out.tags(t),
                    None => out,
                }
            })
            .collect())
    }
}
