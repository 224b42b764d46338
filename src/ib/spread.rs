//! Force spreading `g(x_f) = sum_k F_k delta_h(x_f - X_k)` onto the faces of each velocity
//! component (docs/ib.md, "Spreading").

use super::boundary::{transpose_boundary, zero_dirichlet_planes};
use super::{node_stencils, with_rule, IbTransfer, NodeBins, StencilRule};
use bolus_amr::geom::Centring;
use bolus_amr::{FArray, LevelData};
use rayon::prelude::*;

impl IbTransfer {
    /// Spread nodal forces `fs` (force units) at nodes `xs` into the force density `g`
    /// (force per volume): `g[d]` is set on every valid point (owned points and their copies on
    /// shared faces); ghost points of `g` are zeroed. Exactly the transpose of
    /// [`interpolate`](Self::interpolate) divided by the cell volume.
    ///
    /// The nodes are binned once ([`bin_nodes`](Self::bin_nodes)). Per patch (in parallel,
    /// each patch writing only its own three scratch arrays): every node in the patch's cells,
    /// in the bins' cell order, adds its weights into the patch and its ghost ring for all
    /// three components (the 1-D stencils computed once per node and direction, shared by the
    /// components); the ghosts beyond physical sides are folded back with the transpose of the
    /// boundary fill. Then per component the known normal planes are cleared and the ghosts
    /// are summed into their owners (`LevelData::sum_ghosts_into_owners`), in a fixed order.
    /// The sums are in an order fixed by the positions, so `g` is bitwise the same for any
    /// thread count.
    pub fn spread(&self, xs: &[[f64; 3]], fs: &[[f64; 3]], g: &mut [LevelData; 3]) {
        assert_eq!(xs.len(), fs.len(), "one force per node");
        let bins = self.bin_nodes(xs);
        self.spread_binned(&bins, fs, g);
    }

    /// [`spread`](Self::spread) with the nodes already binned (`bins` from
    /// [`bin_nodes`](Self::bin_nodes) of the same positions; `fs` indexed by node).
    pub fn spread_binned(&self, bins: &NodeBins, fs: &[[f64; 3]], g: &mut [LevelData; 3]) {
        assert_eq!(fs.len(), bins.nodes.len(), "one force per binned node");
        let geom = &self.level.geom;
        for (comp, gd) in g.iter().enumerate() {
            assert_eq!(
                gd.centring,
                Centring::Face(comp),
                "g[{comp}] must be on Face({comp})"
            );
        }
        let [mut w0, mut w1, mut w2] =
            [0, 1, 2].map(|d| LevelData::new(&self.level, Centring::Face(d), self.ngrow));
        let patches: Vec<_> = bins.patches().collect();
        w0.arrays_mut()
            .par_iter_mut()
            .zip(w1.arrays_mut())
            .zip(w2.arrays_mut())
            .zip(&patches)
            .for_each(|(((a0, a1), a2), &(nodes, pos))| {
                let mut arrays = [a0, a1, a2];
                with_rule!(self.kernel, self.scale, rule => self.spread_patch(rule, &mut arrays, nodes, pos, fs));
                for (comp, a) in arrays.into_iter().enumerate() {
                    transpose_boundary(a, &self.bc, comp, geom);
                }
            });
        for (comp, (work, gd)) in [w0, w1, w2].iter_mut().zip(g.iter_mut()).enumerate() {
            zero_dirichlet_planes(work, &self.bc, comp);
            work.sum_ghosts_into_owners();
            work.exchange();
            gd.set_val(0.0);
            gd.copy_from_layout(work);
        }
    }

    /// The nodes of one patch (`nodes`, at `pos`) add `F_k,d / dV prod_e w_e` to the stencil
    /// points of each component `d` in `arrays[d]`.
    #[inline]
    fn spread_patch<R: StencilRule>(
        &self,
        rule: &R,
        arrays: &mut [&mut FArray; 3],
        nodes: &[usize],
        pos: &[[f64; 3]],
        fs: &[[f64; 3]],
    ) {
        let geom = &self.level.geom;
        let inv_vol = 1.0 / geom.cell_volume();
        for (&k, &y) in nodes.iter().zip(pos) {
            let [[nx, cx], [ny, cy], [nz, cz]] = node_stencils(rule, geom, y);
            let f = fs[k];
            // the three components written out: a loop over `comp` choosing the stencils by
            // index kept the weights in memory, read back at every row
            add_stencil(arrays[0], f[0] * inv_vol, &nx, &cy, &cz);
            add_stencil(arrays[1], f[1] * inv_vol, &cx, &ny, &cz);
            add_stencil(arrays[2], f[2] * inv_vol, &cx, &cy, &nz);
        }
    }
}

/// `a(i0x + i, i0y + j, i0z + k) += f wx[i] wy[j] wz[k]`, as `(f wz) wy` times each `wx` along
/// the contiguous x rows.
#[inline(always)]
pub(crate) fn add_stencil<W: AsRef<[f64]>>(
    a: &mut FArray,
    f: f64,
    (ix, wx): &(i64, W),
    (iy, wy): &(i64, W),
    (iz, wz): &(i64, W),
) {
    let (wx, wy, wz) = (wx.as_ref(), wy.as_ref(), wz.as_ref());
    let [_, jy, kz] = a.strides();
    let base = a.idx(*ix, *iy, *iz);
    let data = a.data_mut();
    // index loops: for the fixed-size weights the bounds are constants and the loops unroll
    // (the iterator form left most of the loop control in place)
    let n = wx.len();
    for kc in 0..wz.len() {
        let fz = f * wz[kc];
        for jc in 0..wy.len() {
            let fyz = fz * wy[jc];
            let row = &mut data[base + kc * kz + jc * jy..][..n];
            for i in 0..n {
                row[i] += fyz * wx[i];
            }
        }
    }
}
