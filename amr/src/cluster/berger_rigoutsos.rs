//! Berger–Rigoutsos clustering of tagged cells into boxes (Berger & Rigoutsos 1991, as in
//! AMReX's `ClusterList` and SAMRAI's `BergerRigoutsos`), on blocks of the blocking factor.

use super::cut;
use super::params::ClusterParams;
use super::tags::TagSet;
use crate::geom::{IBox, IntVect};
use rayon::prelude::*;
use std::borrow::Cow;

/// Regions of at least this many blocks split their two halves over rayon tasks.
const PAR_NODE_BLOCKS: usize = 1 << 15;
/// Regions of at least this many blocks compute their signatures in parallel slabs.
const PAR_SIGNATURE_BLOCKS: usize = 1 << 20;
/// Planes (along `k`) per slab of a parallel signature.
const SLAB_PLANES: i64 = 4;

/// Boxes covering every tag of `tags`, by Berger–Rigoutsos on the tags coarsened by the
/// blocking factor (see `docs/amr.md`, "Clustering and nesting").
///
/// Guarantees, for valid `params` and a tag domain that is a union of whole blocks:
/// - every tagged cell lies in exactly one box, and every box lies in `tags.domain()`;
/// - every box is a union of whole blocks (`lo` and `hi + 1` are multiples of the blocking
///   factor), at most `max_box_size` and at least `min_box_size` cells long per direction
///   (or the domain's length, when that is shorter);
/// - every box either meets the efficiency threshold in blocks, or is *at minimum size*:
///   shorter than `2 min_box_size` in every direction, so that no cut leaves two parts of at
///   least `min_box_size`;
/// - the list is sorted by low corner, `k` first, then `j`, then `i` (the storage order of
///   cells), and is the same for any number of threads.
///
/// Panics when `params` fails [`ClusterParams::validate`] or the domain is not made of whole
/// blocks.
pub fn berger_rigoutsos(tags: &TagSet, params: &ClusterParams) -> Vec<IBox> {
    if let Err(e) = params.validate() {
        panic!("invalid clustering parameters: {e}");
    }
    let bf = IntVect(params.blocking_factor);
    let domain = tags.domain();
    assert!(
        domain.is_empty() || domain.coarsenable(bf),
        "tag domain {domain:?} is not a union of whole blocks of {bf:?}"
    );
    let blocks = if bf == IntVect::ONE {
        Cow::Borrowed(tags)
    } else {
        Cow::Owned(tags.coarsen(bf))
    };
    if blocks.is_empty() {
        return Vec::new();
    }
    let bdom = blocks.domain();
    let min = params.min_blocks();
    let c = Clusterer {
        tags: &blocks,
        params,
        min: [0, 1, 2].map(|d| min[d].min(bdom.len(d))),
        max: params.max_blocks(),
    };
    let mut out: Vec<IBox> = c.node(bdom).iter().map(|b| b.refine(bf)).collect();
    sort_boxes(&mut out);
    out
}

/// Sorts boxes by low corner, `k` first, then `j`, then `i` (then by high corner), the order
/// every function of this module returns.
pub fn sort_boxes(boxes: &mut [IBox]) {
    boxes.sort_by_key(|b| (b.lo[2], b.lo[1], b.lo[0], b.hi[2], b.hi[1], b.hi[0]));
}

/// The clustering of one tag set in block space.
struct Clusterer<'a> {
    tags: &'a TagSet,
    params: &'a ClusterParams,
    /// Minimum and maximum box length in blocks.
    min: [i64; 3],
    max: [i64; 3],
}

impl Clusterer<'_> {
    /// The boxes for the tags in region `p`, a box of the block domain at least `min` long in
    /// every direction. Every returned box lies in `p`, and the boxes are disjoint.
    fn node(&self, p: IBox) -> Vec<IBox> {
        let mut sig = [0, 1, 2].map(|d| vec![0i64; p.len(d) as usize]);
        self.signatures(&p, &mut sig);
        let total: i64 = sig[2].iter().sum();
        if total == 0 {
            return Vec::new();
        }
        // The tight box of the tags: first and last non-zero plane per direction.
        let mut t = p;
        for (d, sd) in sig.iter().enumerate() {
            let first = sd.iter().position(|&s| s != 0).unwrap_or(0);
            let last = sd.iter().rposition(|&s| s != 0).unwrap_or(0);
            t.lo[d] = p.lo[d] + first as i64;
            t.hi[d] = p.lo[d] + last as i64;
        }
        let b = self.grow_to_min(&t, &p);
        let tight: [&[i64]; 3] = [0, 1, 2].map(|d| {
            let o = (t.lo[d] - p.lo[d]) as usize;
            &sig[d][o..o + t.len(d) as usize]
        });
        let efficient = self.params.efficient(total as usize, b.num_pts());
        let oversize = [0, 1, 2].map(|d| b.len(d) > self.max[d]);
        let cut = if efficient {
            None
        } else {
            self.br_cut(&tight, &t, &b)
        };
        let cut = cut.or_else(|| {
            oversize
                .contains(&true)
                .then(|| self.chop_cut(&tight, &t, &b, oversize))
        });
        let Some((d, at)) = cut else {
            return vec![b];
        };
        drop(sig);
        let (mut lower, mut upper) = (b, b);
        lower.hi[d] = at - 1;
        upper.lo[d] = at;
        if p.num_pts() >= PAR_NODE_BLOCKS {
            let (mut l, u) = rayon::join(|| self.node(lower), || self.node(upper));
            l.extend(u);
            l
        } else {
            let mut l = self.node(lower);
            l.extend(self.node(upper));
            l
        }
    }

    /// `t` lengthened to `min` blocks where it is shorter, centred on `t` and kept inside `p`
    /// (possible since `p` is at least `min` long).
    fn grow_to_min(&self, t: &IBox, p: &IBox) -> IBox {
        let mut b = *t;
        for d in 0..3 {
            let (len, min) = (t.len(d), self.min[d]);
            if len < min {
                let lo = (t.lo[d] - (min - len) / 2)
                    .max(p.lo[d])
                    .min(p.hi[d] - min + 1);
                b.lo[d] = lo;
                b.hi[d] = lo + min - 1;
            }
        }
        b
    }

    /// Cut positions `[amin, amax]` along `d` that leave both parts of `b` at least `min`
    /// long and cut inside the tight box `t`.
    fn admissible(&self, d: usize, t: &IBox, b: &IBox) -> (i64, i64) {
        let amin = (b.lo[d] + self.min[d]).max(t.lo[d] + 1);
        let amax = (b.hi[d] + 1 - self.min[d]).min(t.hi[d]);
        (amin, amax)
    }

    /// Length of `b` along `d` in cells (blocks times blocking factor): longer directions are
    /// preferred so that boxes stay compact.
    fn cells(&self, d: usize, b: &IBox) -> i64 {
        b.len(d) * self.params.blocking_factor[d]
    }

    /// The Berger–Rigoutsos cut of an inefficient box, as `(direction, at)`: the hole nearest
    /// the centre in the longest direction that has one; else the strongest inflection
    /// (ties: longer direction, nearer the centre, lower direction); else a bisection of the
    /// longest direction that can be cut. `None` when `b` is at minimum size.
    fn br_cut(&self, sig: &[&[i64]; 3], t: &IBox, b: &IBox) -> Option<(usize, i64)> {
        let mut best_hole: Option<((i64, i64, usize), i64)> = None;
        let mut best_infl: Option<((i64, i64, i64, usize), i64)> = None;
        let mut best_bisect: Option<((i64, usize), i64)> = None;
        for (d, &sd) in sig.iter().enumerate() {
            let (amin, amax) = self.admissible(d, t, b);
            if amin > amax {
                continue;
            }
            let cells = self.cells(d, b);
            if let Some((at, c)) = cut::hole(sd, t.lo[d], amin, amax) {
                let key = (-cells, c, d);
                if !matches!(best_hole, Some((k, _)) if k <= key) {
                    best_hole = Some((key, at));
                }
            }
            if let Some((at, s, c)) = cut::inflection(sd, t.lo[d], amin, amax) {
                let key = (-s, -cells, c, d);
                if !matches!(best_infl, Some((k, _)) if k <= key) {
                    best_infl = Some((key, at));
                }
            }
            if b.len(d) >= 2 * self.min[d] {
                let key = (-cells, d);
                if !matches!(best_bisect, Some((k, _)) if k <= key) {
                    best_bisect = Some((key, b.lo[d] + b.len(d) / 2));
                }
            }
        }
        best_hole
            .map(|((_, _, d), at)| (d, at))
            .or(best_infl.map(|((_, _, _, d), at)| (d, at)))
            .or(best_bisect.map(|((_, d), at)| (d, at)))
    }

    /// The cut of an efficient box longer than `max` in some direction: among those
    /// directions, the hole nearest the centre in the longest one that has a hole, else the
    /// first cut of an even chop of the longest one.
    fn chop_cut(&self, sig: &[&[i64]; 3], t: &IBox, b: &IBox, oversize: [bool; 3]) -> (usize, i64) {
        let mut best_hole: Option<((i64, i64, usize), i64)> = None;
        let mut best_even: Option<((i64, usize), i64)> = None;
        for d in (0..3).filter(|&d| oversize[d]) {
            // b is longer than max >= 2 min - 1 blocks here, so the range is not empty.
            let (amin, amax) = self.admissible(d, t, b);
            let cells = self.cells(d, b);
            if let Some((at, c)) = cut::hole(sig[d], t.lo[d], amin, amax) {
                let key = (-cells, c, d);
                if !matches!(best_hole, Some((k, _)) if k <= key) {
                    best_hole = Some((key, at));
                }
            }
            let key = (-cells, d);
            if !matches!(best_even, Some((k, _)) if k <= key) {
                let at = cut::even(b.lo[d], b.len(d), self.max[d], amin, amax);
                best_even = Some((key, at));
            }
        }
        best_hole
            .map(|((_, _, d), at)| (d, at))
            .or(best_even.map(|((_, d), at)| (d, at)))
            .expect("an oversize direction")
    }

    /// Signatures of region `p` into zeroed `sig` (one entry per plane of `p`). Large regions
    /// are summed over slabs of `k` planes in parallel; the sums are of integers, so the
    /// result does not depend on the number of threads.
    fn signatures(&self, p: &IBox, sig: &mut [Vec<i64>; 3]) {
        if p.num_pts() < PAR_SIGNATURE_BLOCKS || p.len(2) < 2 * SLAB_PLANES {
            self.tags.add_signatures(p, sig);
            return;
        }
        let slabs: Vec<IBox> = (p.lo[2]..=p.hi[2])
            .step_by(SLAB_PLANES as usize)
            .map(|k| {
                let mut s = *p;
                s.lo[2] = k;
                s.hi[2] = (k + SLAB_PLANES - 1).min(p.hi[2]);
                s
            })
            .collect();
        let parts: Vec<[Vec<i64>; 3]> = slabs
            .par_iter()
            .map(|s| {
                let mut q = [0, 1, 2].map(|d| vec![0i64; s.len(d) as usize]);
                self.tags.add_signatures(s, &mut q);
                q
            })
            .collect();
        for (s, q) in slabs.iter().zip(&parts) {
            for d in 0..2 {
                for (a, v) in sig[d].iter_mut().zip(&q[d]) {
                    *a += v;
                }
            }
            let o = (s.lo[2] - p.lo[2]) as usize;
            sig[2][o..o + q[2].len()].copy_from_slice(&q[2]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(eff: f64, bf: i64, max: i64) -> ClusterParams {
        ClusterParams::new(eff, [bf; 3], [max; 3])
    }

    #[test]
    fn no_tags_no_boxes() {
        let t = TagSet::new(IBox::from_size([16, 16, 16]));
        assert!(berger_rigoutsos(&t, &params(0.7, 4, 16)).is_empty());
    }

    #[test]
    fn two_separated_blobs_give_their_two_bounding_boxes() {
        let mut t = TagSet::new(IBox::from_size([32, 32, 16]));
        let a = IBox::new(IntVect::new(2, 3, 1), IntVect::new(7, 9, 4));
        let b = IBox::new(IntVect::new(20, 18, 10), IntVect::new(29, 27, 15));
        t.set_box(&a);
        t.set_box(&b);
        assert_eq!(berger_rigoutsos(&t, &params(0.9, 1, 32)), vec![a, b]);
        // With blocking factor 4 each blob is rounded out to whole blocks.
        let got = berger_rigoutsos(&t, &params(0.9, 4, 32));
        assert_eq!(
            got,
            vec![
                IBox::new(IntVect::new(0, 0, 0), IntVect::new(7, 11, 7)),
                IBox::new(IntVect::new(20, 16, 8), IntVect::new(31, 27, 15)),
            ]
        );
    }

    #[test]
    fn an_l_shape_splits_at_its_corner() {
        // The L: a 16 x 4 bar along i (j in [0, 3]) and a 4 x 8 stem along j (i in [0, 3],
        // j in [4, 11]), two cells thick; one box would be 192 / 384 efficient. No holes. The
        // j signature is [32; 4] then [8; 8], Laplacian -24 at j = 3 and +24 at j = 4:
        // strength 48. The i signature is [24; 4] then [8; 12]: strength 32. So the cut is
        // at j = 4, giving the bar and the stem, each full.
        let mut t = TagSet::new(IBox::from_size([16, 16, 2]));
        let bar = IBox::new(IntVect::new(0, 0, 0), IntVect::new(15, 3, 1));
        let stem = IBox::new(IntVect::new(0, 4, 0), IntVect::new(3, 11, 1));
        t.set_box(&bar);
        t.set_box(&stem);
        assert_eq!(berger_rigoutsos(&t, &params(0.8, 1, 64)), vec![bar, stem]);
    }

    #[test]
    fn a_full_box_is_one_box_chopped_by_the_maximum_size() {
        let d = IBox::from_size([40, 16, 8]);
        let mut t = TagSet::new(d);
        t.set_box(&d);
        let got = berger_rigoutsos(&t, &ClusterParams::new(0.7, [4, 4, 4], [16, 16, 8]));
        // 40 = 16 + 12 + 12 along i; 16 and 8 fit.
        let want: Vec<IBox> = [(0, 15), (16, 27), (28, 39)]
            .iter()
            .map(|&(a, b)| IBox::new(IntVect::new(a, 0, 0), IntVect::new(b, 15, 7)))
            .collect();
        assert_eq!(got, want);
    }
}
