//! Parameters of the clustering, in cells of the level being clustered.

/// What the Berger–Rigoutsos clustering must deliver (see `docs/amr.md`).
///
/// All sizes are in cells of the level the tags live on. A *block* is a cell box of
/// `blocking_factor` cells per direction with its low corner on a multiple of it; the
/// clustering works on blocks, so every box it returns is a union of whole blocks.
#[derive(Clone, Debug, PartialEq)]
pub struct ClusterParams {
    /// A box is accepted when (tagged blocks) / (blocks in the box) >= `efficiency`, where a
    /// block is tagged when any of its cells is. With a blocking factor of 1 this is the
    /// fraction of tagged cells. In `(0, 1]`.
    pub efficiency: f64,
    /// Cells per block per direction, >= 1: box corners `lo` and `hi + 1` are multiples of it.
    pub blocking_factor: [i64; 3],
    /// Largest box length per direction, >= `blocking_factor`; boxes are at most
    /// `floor(max_box_size / blocking_factor)` whole blocks long.
    pub max_box_size: [i64; 3],
    /// Smallest box length per direction: a multiple of `blocking_factor`, at least one block.
    /// No box is shorter (unless the domain is), and a box is cut in a direction only when
    /// both parts keep at least this length.
    pub min_box_size: [i64; 3],
}

impl ClusterParams {
    /// Parameters with the smallest minimum box size, one block per direction.
    pub fn new(efficiency: f64, blocking_factor: [i64; 3], max_box_size: [i64; 3]) -> Self {
        ClusterParams {
            efficiency,
            blocking_factor,
            max_box_size,
            min_box_size: blocking_factor,
        }
    }
    /// `Ok` when the parameters are consistent: efficiency in `(0, 1]`, positive blocking
    /// factors, `min_box_size` a positive multiple of the blocking factor, and room in
    /// `max_box_size` for `2 min - 1` blocks, so that any box longer than the maximum can be
    /// cut into two parts no shorter than the minimum.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.efficiency > 0.0 && self.efficiency <= 1.0) {
            return Err(format!("efficiency {} not in (0, 1]", self.efficiency));
        }
        for d in 0..3 {
            let (bf, mx, mn) = (
                self.blocking_factor[d],
                self.max_box_size[d],
                self.min_box_size[d],
            );
            if bf < 1 {
                return Err(format!(
                    "blocking factor {bf} in direction {d} must be >= 1"
                ));
            }
            if mn < bf || mn % bf != 0 {
                return Err(format!(
                    "min box size {mn} in direction {d} must be a positive multiple of the \
                     blocking factor {bf}"
                ));
            }
            if mx / bf < 2 * (mn / bf) - 1 {
                return Err(format!(
                    "max box size {mx} in direction {d} must hold 2 min - 1 = {} blocks of {bf}",
                    2 * (mn / bf) - 1
                ));
            }
        }
        Ok(())
    }
    /// Minimum box length in blocks per direction.
    pub(crate) fn min_blocks(&self) -> [i64; 3] {
        [0, 1, 2].map(|d| self.min_box_size[d] / self.blocking_factor[d])
    }
    /// Maximum box length in blocks per direction.
    pub(crate) fn max_blocks(&self) -> [i64; 3] {
        [0, 1, 2].map(|d| self.max_box_size[d] / self.blocking_factor[d])
    }
    /// True when `tagged` of `total` blocks meet the efficiency threshold.
    #[inline]
    pub fn efficient(&self, tagged: usize, total: usize) -> bool {
        tagged as f64 / total as f64 >= self.efficiency
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn validation_rejects_each_inconsistency() {
        assert!(ClusterParams::new(0.7, [8, 4, 1], [32, 4, 7])
            .validate()
            .is_ok());
        assert!(ClusterParams::new(0.0, [8; 3], [32; 3]).validate().is_err());
        assert!(ClusterParams::new(0.7, [0, 1, 1], [32; 3])
            .validate()
            .is_err());
        assert!(ClusterParams::new(0.7, [8; 3], [7, 8, 8])
            .validate()
            .is_err());
        let mut p = ClusterParams::new(0.7, [2; 3], [12; 3]);
        p.min_box_size = [6, 2, 3];
        assert!(p.validate().is_err(), "3 is not a multiple of 2");
        p.min_box_size = [6, 2, 2];
        assert!(p.validate().is_ok(), "12 / 2 = 6 >= 2 * 3 - 1 blocks");
        p.min_box_size = [8, 2, 2];
        assert!(p.validate().is_err(), "6 < 2 * 4 - 1 blocks");
    }
}
