//! The [`LevelOutput`]s of a Navier–Stokes state on a patch hierarchy.

use super::LevelOutput;
use crate::fluid::hierarchy::HierarchyNavierStokes;
use anyhow::{ensure, Result};
use bolus_amr::TagSet;

/// Cell vector array of the fluid velocity (length/time): per cell, the mean of its two
/// faces' normal components, from [`HierarchyNavierStokes::u`].
pub const FLUID_VELOCITY: &str = "u";
/// Cell scalar array of the kinematic pressure `pi = p / rho` (length²/time²) at `t - dt/2`,
/// from [`HierarchyNavierStokes::pi`].
pub const KINEMATIC_PRESSURE: &str = "pi";

/// One [`LevelOutput`] per level of `ns` (coarsest first) holding the velocity
/// [`FLUID_VELOCITY`] and the kinematic pressure [`KINEMATIC_PRESSURE`], ready for
/// [`super::write_step`].
///
/// `tags[l]`, when present, is level `l`'s refinement tag set (cells of level `l`; e.g. the
/// tags the last regrid clustered into level `l + 1`) and is written as the [`super::TAGS`]
/// array of level `l`; `tags` may be shorter than the hierarchy (levels without an entry, or
/// with `None`, get no tag array) but not longer.
///
/// Values are written as held: coarse cells under a finer level hold whatever `ns` keeps there
/// (the average of their children between steps, `HierarchyNavierStokes`'s invariant), and
/// ParaView hides them by itself (vtkOverlappingAMR blanking).
pub fn hierarchy_outputs<'a>(
    ns: &'a HierarchyNavierStokes,
    tags: &[Option<&'a TagSet>],
) -> Result<Vec<LevelOutput<'a>>> {
    let n = ns.hier.num_levels();
    ensure!(
        ns.u.len() == n && ns.pi.len() == n,
        "hierarchy_outputs: {} velocity and {} pressure levels for {n} levels",
        ns.u.len(),
        ns.pi.len()
    );
    ensure!(
        tags.len() <= n,
        "hierarchy_outputs: tags for {} levels, the hierarchy has {n}",
        tags.len()
    );
    Ok((0..n)
        .map(|l| {
            let u = &ns.u[l];
            let out = LevelOutput::new(&ns.hier.levels[l])
                .vector(FLUID_VELOCITY, [&u[0], &u[1], &u[2]])
                .scalar(KINEMATIC_PRESSURE, &ns.pi[l]);
            match tags.get(l).copied().flatten() {
                Some(t) => out.tags(t),
                None => out,
            }
        })
        .collect())
}
