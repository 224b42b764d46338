//! Parameters of hierarchy building, and their validation.

use crate::cluster::ClusterParams;
use crate::geom::{IBox, IntVect};

/// What [`build_hierarchy`](super::build_hierarchy) must deliver.
///
/// Level `l + 1` refines level `l` by `ratios[l]`; the clustering sizes are in cells of the
/// level being made (the finer one), as AMReX states its blocking factor.
#[derive(Clone, Debug)]
pub struct HierarchyParams {
    /// Most levels, the base level included: `>= 1`.
    pub max_levels: usize,
    /// `ratios[l]`: fine cells per coarse cell of level `l + 1` over `l`, per direction; each
    /// component 1, 2 or 4 and at least one above 1 (2×2×2, 4×4×4, 2×2×1 ...). At least
    /// `max_levels - 1` entries.
    pub ratios: Vec<IntVect>,
    /// Clustering of every new level, in its own cells. Each blocking factor must be a
    /// multiple of every ratio in that direction, so that every box of a finer level is a union
    /// of whole cells of the level below.
    pub cluster: ClusterParams,
    /// Proper-nesting buffer, in cells of the coarser level: `>= 1`.
    pub nesting_buffer: i64,
    /// `fixed_boxes[l]`: cells of level `l` (in its index space) always tagged, hence always
    /// refined into level `l + 1` when nesting allows. May be shorter than `max_levels - 1`.
    pub fixed_boxes: Vec<Vec<IBox>>,
}

impl HierarchyParams {
    /// `Ok` when every field is in range; otherwise the message names the field, its value and
    /// the allowed range.
    pub fn validate(&self) -> Result<(), String> {
        if self.max_levels < 1 {
            return Err(format!("max_levels = {}: allowed >= 1", self.max_levels));
        }
        if self.ratios.len() + 1 < self.max_levels {
            return Err(format!(
                "ratios has {} entries: allowed >= max_levels - 1 = {}",
                self.ratios.len(),
                self.max_levels - 1
            ));
        }
        for (l, r) in self.ratios.iter().take(self.max_levels - 1).enumerate() {
            if (0..3).any(|d| ![1, 2, 4].contains(&r[d])) || (0..3).all(|d| r[d] == 1) {
                return Err(format!(
                    "ratios[{l}] = {r:?}: allowed components 1, 2 or 4, at least one above 1"
                ));
            }
        }
        if self.nesting_buffer < 1 {
            return Err(format!(
                "nesting_buffer = {}: allowed >= 1 coarse cell",
                self.nesting_buffer
            ));
        }
        if let Err(e) = self.cluster.validate() {
            return Err(format!("cluster: {e}"));
        }
        for (l, r) in self.ratios.iter().take(self.max_levels - 1).enumerate() {
            for d in 0..3 {
                let bf = self.cluster.blocking_factor[d];
                if bf % r[d] != 0 {
                    return Err(format!(
                        "cluster.blocking_factor[{d}] = {bf}: allowed multiples of ratios[{l}][{d}] = {}",
                        r[d]
                    ));
                }
            }
            if let Err(e) = self.coarse_cluster(*r).validate() {
                return Err(format!(
                    "cluster (in cells of level {l}, divided by ratios[{l}] = {r:?}): {e}"
                ));
            }
        }
        Ok(())
    }
    /// The clustering parameters in cells of the coarser level: every size divided by `r`.
    pub fn coarse_cluster(&self, r: IntVect) -> ClusterParams {
        let c = &self.cluster;
        ClusterParams {
            efficiency: c.efficiency,
            blocking_factor: [0, 1, 2].map(|d| c.blocking_factor[d] / r[d]),
            max_box_size: [0, 1, 2].map(|d| c.max_box_size[d] / r[d]),
            min_box_size: [0, 1, 2].map(|d| c.min_box_size[d] / r[d]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ok() -> HierarchyParams {
        HierarchyParams {
            max_levels: 3,
            ratios: vec![IntVect::splat(2), IntVect::new(2, 2, 1)],
            cluster: ClusterParams::new(0.7, [4, 4, 2], [32, 32, 16]),
            nesting_buffer: 1,
            fixed_boxes: Vec::new(),
        }
    }

    #[test]
    fn validation_names_the_bad_field() {
        assert_eq!(ok().validate(), Ok(()));
        let mut p = ok();
        p.max_levels = 0;
        assert!(p.validate().unwrap_err().starts_with("max_levels = 0"));
        let mut p = ok();
        p.ratios.pop();
        assert!(p.validate().unwrap_err().starts_with("ratios has 1"));
        let mut p = ok();
        p.ratios[1] = IntVect::new(3, 2, 1);
        assert!(p.validate().unwrap_err().starts_with("ratios[1] = (3,2,1)"));
        let mut p = ok();
        p.nesting_buffer = 0;
        assert!(p.validate().unwrap_err().starts_with("nesting_buffer = 0"));
        let mut p = ok();
        p.cluster.blocking_factor = [4, 4, 1];
        p.cluster.min_box_size = [4, 4, 1];
        let e = p.validate().unwrap_err();
        assert!(e.starts_with("cluster.blocking_factor[2] = 1"), "{e}");
        let mut p = ok();
        p.cluster.efficiency = 1.5;
        assert!(p.validate().unwrap_err().starts_with("cluster: efficiency"));
    }
}
