//! Same-level ghost exchange: copies from neighbouring patches and periodic images.

use crate::geom::{Centring, IBox, IntVect};
use crate::level::PatchLevel;

/// One copy of an exchange: the points `dst_region` of patch `dst` come from patch `src` at
/// `dst_region - shift` (a nonzero shift is a periodic image).
#[derive(Clone, Debug)]
pub struct Copy {
    pub src: usize,
    pub shift: IntVect,
    pub dst_region: IBox,
}

/// For every patch, the copies that fill its ghost (and non-owned shared) points from the
/// owners. Built once per layout, centring and ghost width.
#[derive(Debug)]
pub struct ExchangePlan {
    pub copies: Vec<Vec<Copy>>,
    /// [`incoming`](Self::incoming), computed with the plan.
    incoming: Vec<Vec<(usize, usize, usize)>>,
}

impl ExchangePlan {
    pub fn build(level: &PatchLevel, c: Centring, ngrow: i64) -> Self {
        let g = &level.geom;
        let shifts = g.periodic_shifts();
        let owned = level.ownership(c);
        let copies = (0..level.num_patches())
            .map(|p| {
                let gb = level.valid(p, c).grow(ngrow);
                let mut v = Vec::new();
                for (q, oq) in owned.iter().enumerate() {
                    for (s, ob) in shifts.iter().flat_map(|s| oq.iter().map(move |b| (s, b))) {
                        if q == p && *s == IntVect::ZERO {
                            continue;
                        }
                        let r = gb.intersect(&ob.shift(*s));
                        if !r.is_empty() {
                            v.push(Copy {
                                src: q,
                                shift: *s,
                                dst_region: r,
                            });
                        }
                    }
                }
                v
            })
            .collect::<Vec<Vec<Copy>>>();
        let incoming = incoming_of(&copies);
        ExchangePlan { copies, incoming }
    }

    /// The reverse of the plan: for every owner patch `q`, the copies `(p, i, offset)` that read
    /// from it (`copies[p][i].src == q`), ordered by `p` then `i`; `offset` is where copy `i`'s
    /// values start in patch `p`'s packed buffer (copies packed in order, `i` fastest).
    pub fn incoming(&self) -> &[Vec<(usize, usize, usize)>] {
        &self.incoming
    }
}

/// [`ExchangePlan::incoming`] of `copies`.
fn incoming_of(copies: &[Vec<Copy>]) -> Vec<Vec<(usize, usize, usize)>> {
    let mut inc = vec![Vec::new(); copies.len()];
    for (p, cs) in copies.iter().enumerate() {
        let mut off = 0;
        for (i, c) in cs.iter().enumerate() {
            inc[c.src].push((p, i, off));
            off += c.dst_region.num_pts();
        }
    }
    inc
}
