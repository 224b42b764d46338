//! When to regrid: a node moved half a fine cell, or changed its interaction level.

/// The node positions and interaction levels at the last regrid (docs/amr.md, "Regrid
/// trigger and tag buffer": regrid when a node has moved half a fine cell since the last
/// regrid or its level changed).
#[derive(Clone, Debug, Default)]
pub struct RegridTrigger {
    positions: Vec<[f64; 3]>,
    levels: Vec<usize>,
}

impl RegridTrigger {
    /// Remembers the state of a regrid made now.
    pub fn new(positions: &[[f64; 3]], levels: &[usize]) -> Self {
        let mut t = RegridTrigger::default();
        t.mark(positions, levels);
        t
    }
    /// Records that a regrid was made with these positions and levels.
    pub fn mark(&mut self, positions: &[[f64; 3]], levels: &[usize]) {
        assert_eq!(positions.len(), levels.len(), "one level per node");
        self.positions.clear();
        self.positions.extend_from_slice(positions);
        self.levels.clear();
        self.levels.extend_from_slice(levels);
    }
    /// The node positions of the last regrid.
    pub fn positions(&self) -> &[[f64; 3]] {
        &self.positions
    }
    /// The node levels of the last regrid.
    pub fn levels(&self) -> &[usize] {
        &self.levels
    }
    /// True when the node count changed, or some node `k` has
    /// `|x_k[d] - x_k^0[d]| > fine_h[d] / 2` in some direction `d` (lengths, `fine_h` the cell
    /// size of the finest level), or a level other than at the last regrid.
    pub fn needs_regrid(&self, positions: &[[f64; 3]], levels: &[usize], fine_h: [f64; 3]) -> bool {
        if positions.len() != self.positions.len() || levels.len() != self.levels.len() {
            return true;
        }
        levels.iter().zip(&self.levels).any(|(a, b)| a != b)
            || positions
                .iter()
                .zip(&self.positions)
                .any(|(x, x0)| (0..3).any(|d| (x[d] - x0[d]).abs() > 0.5 * fine_h[d]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn fires_past_half_a_fine_cell_in_any_direction_or_on_a_level_change() {
        let h = [0.1, 0.1, 0.4];
        let t = RegridTrigger::new(&[[0.0; 3], [1.0; 3]], &[1, 2]);
        assert!(!t.needs_regrid(&[[0.05, -0.05, 0.2], [1.0; 3]], &[1, 2], h));
        assert!(t.needs_regrid(&[[0.0, 0.0501, 0.0], [1.0; 3]], &[1, 2], h));
        assert!(t.needs_regrid(&[[0.0, 0.0, 0.2001], [1.0; 3]], &[1, 2], h));
        assert!(t.needs_regrid(&[[0.0; 3], [1.0; 3]], &[1, 1], h));
        assert!(t.needs_regrid(&[[0.0; 3]], &[1], h));
    }
}
