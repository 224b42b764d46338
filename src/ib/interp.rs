//! Velocity interpolation `U_k = sum_f u(x_f) delta_h(x_f - X_k) h^3` from the faces of each
//! velocity component (docs/ib.md, "Interpolation").

use super::boundary::{zero_dirichlet_planes, IbGhostFill};
use super::{node_stencils, with_rule, IbTransfer, NodeBins, StencilRule};
use bolus_amr::geom::Centring;
use bolus_amr::{FArray, LevelData};
use rayon::prelude::*;

impl IbTransfer {
    /// Interpolate the MAC velocity `u` (component `d` on Face(`d`), read on owned points) to
    /// the nodes `xs`.
    ///
    /// The owned values are copied into scratch arrays with the kernel's ghost width; the
    /// known normal planes are set to zero (they are not unknowns: the homogeneous part of the
    /// boundary condition); ghosts come from `exchange` and the linear boundary fill
    /// [`IbGhostFill`]. The nodes are binned once ([`bin_nodes`](Self::bin_nodes)); each patch
    /// evaluates its own nodes, in parallel, all three components per node (the 1-D stencils
    /// computed once per node and direction). Each value is a sum in a fixed order: the result
    /// is bitwise the same for any thread count.
    pub fn interpolate(&self, u: &[LevelData; 3], xs: &[[f64; 3]]) -> Vec<[f64; 3]> {
        let bins = self.bin_nodes(xs);
        self.interpolate_binned(u, &bins)
    }

    /// [`interpolate`](Self::interpolate) with the nodes already binned; the result is indexed
    /// by node (`bins.nodes.len()` entries, node indices `0..` as binned).
    pub fn interpolate_binned(&self, u: &[LevelData; 3], bins: &NodeBins) -> Vec<[f64; 3]> {
        let work: Vec<LevelData> = u
            .iter()
            .enumerate()
            .map(|(comp, ud)| {
                assert_eq!(
                    ud.centring,
                    Centring::Face(comp),
                    "u[{comp}] must be on Face({comp})"
                );
                let mut w = LevelData::new(&self.level, Centring::Face(comp), self.ngrow);
                w.copy_from_layout(ud);
                zero_dirichlet_planes(&mut w, &self.bc, comp);
                w.fill_ghosts(&IbGhostFill { bc: &self.bc, comp });
                w
            })
            .collect();
        let mut sorted = vec![[0.0; 3]; bins.nodes.len()];
        let runs = bins.split_mut(&mut sorted);
        let patches: Vec<_> = bins.patches().collect();
        work[0]
            .arrays()
            .par_iter()
            .zip(work[1].arrays())
            .zip(work[2].arrays())
            .zip(patches)
            .zip(runs)
            .for_each(|((((a0, a1), a2), (_, pos)), out)| {
                let arrays = [a0, a1, a2];
                with_rule!(self.kernel, self.scale, rule => self.interp_patch(rule, &arrays, pos, out));
            });
        let mut out = vec![[0.0; 3]; bins.nodes.len()];
        for (&k, v) in bins.nodes.iter().zip(&sorted) {
            out[k] = *v;
        }
        out
    }

    /// `out[i][d] = sum u_d prod_e w_e` over component `d`'s stencil of the node at `pos[i]`.
    #[inline]
    fn interp_patch<R: StencilRule>(
        &self,
        rule: &R,
        arrays: &[&FArray; 3],
        pos: &[[f64; 3]],
        out: &mut [[f64; 3]],
    ) {
        let geom = &self.level.geom;
        for (&y, o) in pos.iter().zip(out) {
            let [[nx, cx], [ny, cy], [nz, cz]] = node_stencils(rule, geom, y);
            // the three components written out (see `spread_patch`)
            *o = [
                sum_stencil(arrays[0], &nx, &cy, &cz),
                sum_stencil(arrays[1], &cx, &ny, &cz),
                sum_stencil(arrays[2], &cx, &cy, &nz),
            ];
        }
    }
}

/// `sum_k wz[k] sum_j wy[j] sum_i wx[i] a(i0x + i, i0y + j, i0z + k)`, the x sums along the
/// contiguous rows.
#[inline(always)]
pub(crate) fn sum_stencil<W: AsRef<[f64]>>(
    a: &FArray,
    (ix, wx): &(i64, W),
    (iy, wy): &(i64, W),
    (iz, wz): &(i64, W),
) -> f64 {
    let (wx, wy, wz) = (wx.as_ref(), wy.as_ref(), wz.as_ref());
    let [_, jy, kz] = a.strides();
    let base = a.idx(*ix, *iy, *iz);
    let data = a.data();
    // index loops: for the fixed-size weights the bounds are constants and the loops unroll
    let n = wx.len();
    let mut s = 0.0;
    for kc in 0..wz.len() {
        let mut sk = 0.0;
        for jc in 0..wy.len() {
            let row = &data[base + kc * kz + jc * jy..][..n];
            let mut sj = 0.0;
            for i in 0..n {
                sj += row[i] * wx[i];
            }
            sk += sj * wy[jc];
        }
        s += sk * wz[kc];
    }
    s
}
