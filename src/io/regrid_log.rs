//! The one-line log record of a regrid (docs/output.md, "Regrid log line").

use bolus_amr::PatchHierarchy;
use std::fmt::Write as _;

/// One line (no trailing newline) describing the hierarchy a regrid built:
///
/// ```text
/// regrid at step S, t = T: level 0 B0 boxes C0 cells; level 1 B1 boxes C1 cells; total C cells
/// ```
///
/// `S` the step the regrid happened at, `T` its simulation time (run time units, Rust's
/// shortest round-trip form), `Bl` the number of patches of level `l` (coarsest 0), `Cl` its
/// cells (covered coarse cells included, as stored), `C = sum Cl`.
pub fn regrid_summary(hier: &PatchHierarchy, step: u64, t: f64) -> String {
    let mut s = format!("regrid at step {step}, t = {t}:");
    for (l, lev) in hier.levels.iter().enumerate() {
        let sep = if l == 0 { "" } else { ";" };
        let _ = write!(
            s,
            "{sep} level {l} {} boxes {} cells",
            lev.num_patches(),
            lev.num_cells()
        );
    }
    let _ = write!(s, "; total {} cells", hier.num_cells());
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use bolus_amr::{Geometry, IBox, IntVect, PatchLevel};

    #[test]
    fn two_level_line_counts_boxes_and_cells() {
        let g0 = Geometry::new([8, 8, 4], [0.0; 3], [1.0; 3], [false; 3]);
        let r = IntVect::new(2, 2, 1);
        let l0 = PatchLevel::chopped(g0.clone(), [4, 8, 4], 2);
        let l1 = PatchLevel::new(
            g0.refine(r),
            vec![
                IBox::new(IntVect::new(4, 4, 0), IntVect::new(7, 7, 3)),
                IBox::new(IntVect::new(8, 4, 0), IntVect::new(11, 9, 1)),
            ],
        );
        let hier = PatchHierarchy {
            levels: vec![l0, l1],
            ratios: vec![r],
        };
        assert_eq!(
            regrid_summary(&hier, 120, 0.012),
            "regrid at step 120, t = 0.012: level 0 2 boxes 256 cells; \
             level 1 2 boxes 112 cells; total 368 cells"
        );
        let one = PatchHierarchy::single(hier.levels[0].clone());
        assert_eq!(
            regrid_summary(&one, 0, 0.0),
            "regrid at step 0, t = 0: level 0 2 boxes 256 cells; total 256 cells"
        );
    }
}
