//! Distributing the patches of a level over workers by a work estimate.

use crate::geom::{IBox, IntVect};

/// Morton key of `p - origin` (all components `>= 0`, below `2^21`): the bits of `i`, `j`,
/// `k` interleaved, `i` lowest.
pub fn morton_key(p: IntVect, origin: IntVect) -> u64 {
    let spread = |v: i64| -> u64 {
        debug_assert!(
            (0..1 << 21).contains(&v),
            "Morton coordinate {v} out of range"
        );
        let mut x = v as u64 & 0x1f_ffff;
        x = (x | x << 32) & 0x1f_0000_0000_ffff;
        x = (x | x << 16) & 0x1f_0000_ff00_00ff;
        x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
        x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
        x = (x | x << 2) & 0x1249_2492_4924_9249;
        x
    };
    let q = p - origin;
    spread(q[0]) | spread(q[1]) << 1 | spread(q[2]) << 2
}

/// Patch indices in space-filling (Morton) order of their low corners, ties by index.
pub fn sfc_order(boxes: &[IBox]) -> Vec<usize> {
    let origin = boxes
        .iter()
        .fold(IntVect::splat(i64::MAX), |m, b| m.min(b.lo));
    let mut order: Vec<usize> = (0..boxes.len()).collect();
    order.sort_by_key(|&p| (morton_key(boxes[p].lo, origin), p));
    order
}

/// Work estimate of each box: `cells + c_node * nodes`, where `nodes` counts the entries of
/// `node_cells` (cells of this level holding a Lagrangian node, repeats counted) inside the box.
/// Units: cell updates; `c_node` is the cost of one node's spread and interpolation in cell
/// updates.
pub fn work_estimate(boxes: &[IBox], node_cells: &[IntVect], c_node: f64) -> Vec<f64> {
    let mut nodes = vec![0usize; boxes.len()];
    for c in node_cells {
        if let Some(p) = boxes.iter().position(|b| b.contains(*c)) {
            nodes[p] += 1;
        }
    }
    boxes
        .iter()
        .zip(&nodes)
        .map(|(b, &n)| b.num_pts() as f64 + c_node * n as f64)
        .collect()
}

/// Worker of each patch, for `n >= 1` workers: longest processing time first (Graham's LPT,
/// AMReX's knapsack without swaps). Patches in decreasing `work`, ties in space-filling order,
/// each to the least-loaded worker (ties: the lowest). A pure function of its arguments.
///
/// Bounds: `max load <= (4/3 - 1/(3n)) opt` (Graham 1969), and, as for any greedy list
/// schedule, `max load <= mean + (1 - 1/n) max work`.
pub fn distribute(boxes: &[IBox], work: &[f64], n: usize) -> Vec<usize> {
    assert!(n >= 1, "distribute over {n} workers");
    assert_eq!(boxes.len(), work.len(), "one work estimate per box");
    let sfc = sfc_order(boxes);
    let mut rank = vec![0usize; boxes.len()];
    for (r, &p) in sfc.iter().enumerate() {
        rank[p] = r;
    }
    let mut order: Vec<usize> = (0..boxes.len()).collect();
    order.sort_by(|&a, &b| work[b].total_cmp(&work[a]).then(rank[a].cmp(&rank[b])));
    let mut load = vec![0.0f64; n];
    let mut owner = vec![0usize; boxes.len()];
    for p in order {
        let w = (0..n)
            .min_by(|&a, &b| load[a].total_cmp(&load[b]).then(a.cmp(&b)))
            .expect("n >= 1");
        owner[p] = w;
        load[w] += work[p];
    }
    owner
}

/// Load of each of the `n` workers.
pub fn loads(owner: &[usize], work: &[f64], n: usize) -> Vec<f64> {
    let mut l = vec![0.0; n];
    for (&o, &w) in owner.iter().zip(work) {
        l[o] += w;
    }
    l
}

/// Imbalance `max load / mean load` (1 is perfect; 1 for no work).
pub fn imbalance(owner: &[usize], work: &[f64], n: usize) -> f64 {
    let l = loads(owner, work, n);
    let mean = l.iter().sum::<f64>() / n as f64;
    if mean == 0.0 {
        1.0
    } else {
        l.iter().copied().fold(0.0, f64::max) / mean
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn morton_interleaves_i_lowest() {
        assert_eq!(morton_key(IntVect::new(1, 0, 0), IntVect::ZERO), 1);
        assert_eq!(morton_key(IntVect::new(0, 1, 0), IntVect::ZERO), 2);
        assert_eq!(morton_key(IntVect::new(0, 0, 1), IntVect::ZERO), 4);
        assert_eq!(morton_key(IntVect::new(3, 0, 0), IntVect::ZERO), 9);
        assert_eq!(
            morton_key(IntVect::new((1 << 21) - 1, 0, 0), IntVect::ZERO),
            0x1249_2492_4924_9249
        );
    }
}
