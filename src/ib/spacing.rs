//! Lagrangian node spacing along the fiber surfaces (docs/ib.md, "Node spacing").
//!
//! Leakage happens through a surface, between the nodes spanning it, so a node's spacing is
//! measured on its surface cells: per Cartesian direction `d`,
//!
//! ```text
//! s_d(k) = max over the surface cells c containing k, over the pairs (a, b) of c's nodes
//!          (4 edges and 2 diagonals) of |X_b,d - X_a,d|          (length units)
//! ```
//!
//! element vectors by the minimum image in periodic directions. The long diagonal of a
//! sheared (helical) quad is its real gap, hence the diagonals. A structure without surface
//! cells (IBAMR files) falls back to its springs: `s_d(k)` = the largest `|ΔX_d|` over the
//! springs at `k`, radial springs included (an over-estimate across the wall).

use crate::fiber::{image_near, Structure};
use rayon::prelude::*;

/// `s_d` of every node from surface cells `cells` (see the module docs), nodes at `x`,
/// element vectors by the minimum image of `period`. A node in no cell gets `[0; 3]`.
pub fn surface_spacing(
    x: &[[f64; 3]],
    cells: &[[usize; 4]],
    period: &[Option<f64>; 3],
) -> Vec<[f64; 3]> {
    // per cell the largest pair projection, then per node the max over its cells
    let cell_s: Vec<[f64; 3]> = cells
        .par_iter()
        .map(|c| {
            let mut s = [0.0f64; 3];
            for a in 0..4 {
                for b in a + 1..4 {
                    let xa = x[c[a]];
                    let xb = image_near(xa, x[c[b]], period);
                    for d in 0..3 {
                        s[d] = s[d].max((xb[d] - xa[d]).abs());
                    }
                }
            }
            s
        })
        .collect();
    let mut out = vec![[0.0f64; 3]; x.len()];
    for (c, s) in cells.iter().zip(&cell_s) {
        for &k in c {
            for d in 0..3 {
                out[k][d] = out[k][d].max(s[d]);
            }
        }
    }
    out
}

/// The fallback without surface cells: `s_d(k)` = the largest `|ΔX_d|` over the springs at
/// node `k` (minimum image).
pub fn spring_spacing(s: &Structure, x: &[[f64; 3]]) -> Vec<[f64; 3]> {
    let mut out = vec![[0.0f64; 3]; x.len()];
    for sp in &s.springs {
        let xa = x[sp.i];
        let xb = image_near(xa, x[sp.j], &s.period);
        for d in 0..3 {
            let v = (xb[d] - xa[d]).abs();
            out[sp.i][d] = out[sp.i][d].max(v);
            out[sp.j][d] = out[sp.j][d].max(v);
        }
    }
    out
}

/// `s_d` of every node of `s` at positions `x`: from its surface cells when it has them, else
/// from its springs ([`spring_spacing`]).
pub fn node_spacing(s: &Structure, x: &[[f64; 3]]) -> Vec<[f64; 3]> {
    match &s.surface_cells {
        Some(cells) => surface_spacing(x, cells, &s.period),
        None => spring_spacing(s, x),
    }
}

/// The connected components of the surface-cell graph (two nodes connected when they share a
/// cell), numbered in order of their smallest node; a node in no cell is its own component.
/// For a tube these are the ring surfaces: the fiber layers of the uniformity rule
/// ([`crate::ib::interaction`]).
pub fn surface_groups(n_nodes: usize, cells: &[[usize; 4]]) -> Vec<u32> {
    let mut parent: Vec<usize> = (0..n_nodes).collect();
    fn root(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    for c in cells {
        for &k in &c[1..] {
            let (a, b) = (root(&mut parent, c[0]), root(&mut parent, k));
            if a != b {
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    let mut id = vec![u32::MAX; n_nodes];
    let mut next = 0u32;
    let mut out = vec![0u32; n_nodes];
    for (k, o) in out.iter_mut().enumerate() {
        let r = root(&mut parent, k);
        if id[r] == u32::MAX {
            id[r] = next;
            next += 1;
        }
        *o = id[r];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::tube::{generate_tube, TubeSpec};

    #[test]
    fn without_surface_cells_the_springs_set_the_spacing() {
        use crate::fiber::Spring;
        let s = Structure {
            nodes: vec![[0.0, 0.0, 0.0], [0.3, -0.1, 0.0], [0.0, 0.5, 9.75]],
            springs: vec![Spring::new(0, 1, 1.0, 0.3), Spring::new(0, 2, 1.0, 0.5)],
            period: [None, None, Some(10.0)],
            ..Default::default()
        };
        let sp = node_spacing(&s, &s.nodes);
        // the 0-2 spring wraps in z: dz = -0.25, not 9.75
        assert_eq!(
            sp,
            vec![[0.3, 0.5, 0.25], [0.3, 0.1, 0.0], [0.0, 0.5, 0.25]]
        );
    }

    #[test]
    fn tube_surface_groups_are_its_rings() {
        let mut spec = TubeSpec::paper(0.5, &[(2, 8), (2, 16)]);
        spec.n_z = 5;
        let mesh = generate_tube(&spec).unwrap();
        let cells = mesh.surface_cells();
        assert_eq!(cells.len(), (2 * 8 + 2 * 16) * 4);
        let g = surface_groups(mesh.nodes.len(), &cells);
        for (k, &gk) in g.iter().enumerate() {
            assert_eq!(gk as usize, mesh.node_site(k)[0], "node {k}");
        }
    }
}
