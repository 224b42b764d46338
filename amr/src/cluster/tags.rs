//! Tag sets: the cells of a level flagged for refinement, one bit per cell of a box.

use crate::geom::{Centring, IBox, IntVect};

/// The tagged cells of a cell box `domain`, stored as one bit per cell.
///
/// Layout: rows along `i`, each padded to whole 64-bit words; rows ordered `j` fastest, then
/// `k`. Word-aligned rows let the clustering read a row segment with a few masked popcounts
/// (the `j` and `k` signatures) and walk only the set bits for the `i` signature.
///
/// Why a bit array and not a sorted list of `IntVect`s: the tags that matter here are bands
/// around an immersed surface plus a buffer, dense inside the band; at 24 bytes a tag a list
/// costs 192 times the bit array per tagged cell, and a bit array answers membership,
/// coarsening and growing in time linear in `volume / 64` without sorting or searching. The
/// price is `volume / 8` bytes for the whole `domain` (2 MiB for 256^3), paid even where
/// nothing is tagged: on a very large fine level, give the tag set the bounding box of the
/// patches that can hold tags rather than the whole level domain.
#[derive(Clone, PartialEq, Eq)]
pub struct TagSet {
    domain: IBox,
    /// Words per row along `i`.
    wpr: usize,
    ny: usize,
    bits: Vec<u64>,
}

/// Calls `f(word, mask)` for the words holding bits `a..=b` of a row, `mask` selecting exactly
/// those bits of each word.
#[inline]
fn for_each_word(a: usize, b: usize, mut f: impl FnMut(usize, u64)) {
    let (wa, wb) = (a / 64, b / 64);
    for w in wa..=wb {
        let mut m = !0u64;
        if w == wa {
            m &= !0u64 << (a % 64);
        }
        if w == wb && b % 64 < 63 {
            m &= (1u64 << (b % 64 + 1)) - 1;
        }
        f(w, m);
    }
}

impl TagSet {
    /// An empty tag set on the cell box `domain` (which may itself be empty).
    pub fn new(domain: IBox) -> Self {
        assert_eq!(domain.centring, Centring::Cell, "tags live on cells");
        let s = domain.size();
        let wpr = (s[0] as usize).div_ceil(64);
        let ny = s[1] as usize;
        TagSet {
            domain,
            wpr,
            ny,
            bits: vec![0; wpr * ny * s[2] as usize],
        }
    }
    /// A tag set on `domain` holding exactly the given points (each must lie in `domain`).
    pub fn from_points(domain: IBox, pts: impl IntoIterator<Item = IntVect>) -> Self {
        let mut t = TagSet::new(domain);
        for p in pts {
            t.set(p);
        }
        t
    }
    /// The cell box the tags live on; every tag lies in it.
    pub fn domain(&self) -> IBox {
        self.domain
    }
    #[inline]
    fn row(&self, j: i64, k: i64) -> usize {
        (((k - self.domain.lo[2]) as usize) * self.ny + (j - self.domain.lo[1]) as usize) * self.wpr
    }
    #[inline]
    fn bit(&self, i: i64) -> usize {
        (i - self.domain.lo[0]) as usize
    }
    /// Tags cell `p`. Panics when `p` is outside the domain.
    pub fn set(&mut self, p: IntVect) {
        assert!(
            self.domain.contains(p),
            "tag {p:?} outside {:?}",
            self.domain
        );
        let (r, b) = (self.row(p[1], p[2]), self.bit(p[0]));
        self.bits[r + b / 64] |= 1 << (b % 64);
    }
    /// True when `p` is tagged; false for any point outside the domain.
    pub fn get(&self, p: IntVect) -> bool {
        if !self.domain.contains(p) {
            return false;
        }
        let (r, b) = (self.row(p[1], p[2]), self.bit(p[0]));
        self.bits[r + b / 64] >> (b % 64) & 1 == 1
    }
    /// Tags every cell of `b ∩ domain`.
    pub fn set_box(&mut self, b: &IBox) {
        let c = self.domain.intersect(&b.convert(Centring::Cell));
        if c.is_empty() {
            return;
        }
        let (a, z) = (self.bit(c.lo[0]), self.bit(c.hi[0]));
        for k in c.lo[2]..=c.hi[2] {
            for j in c.lo[1]..=c.hi[1] {
                let r = self.row(j, k);
                let bits = &mut self.bits;
                for_each_word(a, z, |w, m| bits[r + w] |= m);
            }
        }
    }
    /// Keeps only the tags also set in `mask` (bitwise AND); both must have the same domain.
    pub fn retain(&mut self, mask: &TagSet) {
        assert_eq!(self.domain, mask.domain, "retain: different tag domains");
        for (w, m) in self.bits.iter_mut().zip(&mask.bits) {
            *w &= m;
        }
    }
    /// Number of tagged cells.
    pub fn count(&self) -> usize {
        self.bits.iter().map(|w| w.count_ones() as usize).sum()
    }
    /// True when no cell is tagged.
    pub fn is_empty(&self) -> bool {
        self.bits.iter().all(|&w| w == 0)
    }
    /// Number of tagged cells in `b` (cells of `b` outside the domain count as untagged).
    pub fn count_in(&self, b: &IBox) -> usize {
        let c = self.domain.intersect(&b.convert(Centring::Cell));
        if c.is_empty() {
            return 0;
        }
        let (a, z) = (self.bit(c.lo[0]), self.bit(c.hi[0]));
        let mut n = 0usize;
        for k in c.lo[2]..=c.hi[2] {
            for j in c.lo[1]..=c.hi[1] {
                let r = self.row(j, k);
                for_each_word(a, z, |w, m| {
                    n += (self.bits[r + w] & m).count_ones() as usize
                });
            }
        }
        n
    }
    /// The smallest box holding every tag (empty when there is none).
    pub fn bounding_box(&self) -> IBox {
        let mut lo = IntVect::splat(i64::MAX);
        let mut hi = IntVect::splat(i64::MIN);
        for k in self.domain.lo[2]..=self.domain.hi[2] {
            for j in self.domain.lo[1]..=self.domain.hi[1] {
                let r = self.row(j, k);
                let words = &self.bits[r..r + self.wpr];
                let (Some(first), Some(last)) = (
                    words.iter().position(|&w| w != 0),
                    words.iter().rposition(|&w| w != 0),
                ) else {
                    continue;
                };
                let i0 = (first * 64) as i64 + i64::from(words[first].trailing_zeros());
                let i1 = (last * 64 + 63) as i64 - i64::from(words[last].leading_zeros());
                lo = lo.min(IntVect::new(self.domain.lo[0] + i0, j, k));
                hi = hi.max(IntVect::new(self.domain.lo[0] + i1, j, k));
            }
        }
        if lo[0] == i64::MAX {
            IBox::empty()
        } else {
            IBox::new(lo, hi)
        }
    }
    /// The tagged cells in storage order: `i` fastest, then `j`, then `k`.
    pub fn iter(&self) -> impl Iterator<Item = IntVect> + '_ {
        let d = self.domain;
        let ny = self.ny.max(1);
        self.bits
            .chunks(self.wpr.max(1))
            .enumerate()
            .flat_map(move |(r, row)| {
                let (j, k) = (d.lo[1] + (r % ny) as i64, d.lo[2] + (r / ny) as i64);
                row.iter().enumerate().flat_map(move |(w, &word)| {
                    SetBits(word).map(move |b| IntVect::new(d.lo[0] + (w * 64 + b) as i64, j, k))
                })
            })
    }
    /// Tags coarsened by `r` per direction: a cell of `domain.coarsen(r)` is tagged exactly
    /// when at least one of its fine cells (inside this domain) is tagged.
    pub fn coarsen(&self, r: IntVect) -> TagSet {
        assert!(
            (0..3).all(|d| r[d] >= 1),
            "coarsening ratio {r:?} must be positive"
        );
        let cd = self.domain.coarsen(r);
        let mut out = TagSet::new(cd);
        if self.domain.is_empty() {
            return out;
        }
        // Per coarse row: OR the fine rows it covers, then mark the coarse cell of each set
        // bit, skipping the rest of that coarse cell's bits.
        let mut merged = vec![0u64; self.wpr];
        let (d, r0) = (self.domain, r[0] as usize);
        for ck in cd.lo[2]..=cd.hi[2] {
            for cj in cd.lo[1]..=cd.hi[1] {
                merged.iter_mut().for_each(|w| *w = 0);
                for k in (ck * r[2]).max(d.lo[2])..=((ck + 1) * r[2] - 1).min(d.hi[2]) {
                    for j in (cj * r[1]).max(d.lo[1])..=((cj + 1) * r[1] - 1).min(d.hi[1]) {
                        let src = self.row(j, k);
                        for (m, &w) in merged.iter_mut().zip(&self.bits[src..src + self.wpr]) {
                            *m |= w;
                        }
                    }
                }
                let dst = out.row(cj, ck);
                // Bit b of the row is cell d.lo[0] + b, in coarse cell floor((d.lo[0] + b) / r0),
                // which is bit (b + shift) / r0 of the coarse row (cd.lo[0] = floor(d.lo[0] / r0)).
                let shift = d.lo[0].rem_euclid(r[0]) as usize;
                let mut w = 0;
                while w < merged.len() {
                    if merged[w] == 0 {
                        w += 1;
                        continue;
                    }
                    let b = w * 64 + merged[w].trailing_zeros() as usize;
                    let cb = (b + shift) / r0;
                    out.bits[dst + cb / 64] |= 1 << (cb % 64);
                    // Clear the bits of this coarse cell: fine bits up to (cb + 1) r0 - shift.
                    let end = (cb + 1) * r0 - shift;
                    while w < merged.len() && (w + 1) * 64 <= end {
                        merged[w] = 0;
                        w += 1;
                    }
                    if w < merged.len() && end > w * 64 {
                        merged[w] &= !0u64 << (end - w * 64);
                    }
                }
            }
        }
        out
    }
    /// Tags grown by `n[d] >= 0` cells per direction and clipped to the domain: a cell is
    /// tagged exactly when some tagged cell lies within `n[d]` cells of it in every direction
    /// `d` (the box `[p - n, p + n]` around it holds a tag). Periodic images are not made here.
    pub fn grow(&self, n: [i64; 3]) -> TagSet {
        assert!(
            n.iter().all(|&v| v >= 0),
            "tag buffer {n:?} must be non-negative"
        );
        if self.domain.is_empty() {
            return self.clone();
        }
        // Along i: each run of set bits [s, e] becomes [s - n0, e + n0].
        let nx = self.domain.len(0);
        let mut gx = TagSet::new(self.domain);
        for (r, row) in self.bits.chunks(self.wpr).enumerate() {
            let out = &mut gx.bits[r * self.wpr..(r + 1) * self.wpr];
            let mut run: Option<(i64, i64)> = None;
            let flush = |s: i64, e: i64, out: &mut [u64]| {
                let (a, z) = ((s - n[0]).max(0) as usize, (e + n[0]).min(nx - 1) as usize);
                for_each_word(a, z, |w, m| out[w] |= m);
            };
            for (w, &word) in row.iter().enumerate() {
                for b in SetBits(word) {
                    let i = (w * 64 + b) as i64;
                    run = match run {
                        Some((s, e)) if i == e + 1 => Some((s, i)),
                        Some((s, e)) => {
                            flush(s, e, out);
                            Some((i, i))
                        }
                        None => Some((i, i)),
                    };
                }
            }
            if let Some((s, e)) = run {
                flush(s, e, out);
            }
        }
        // Along j, then k: a row is the OR of the source rows within the buffer.
        let gy = gx.dilate_rows(1, n[1] as usize);
        gy.dilate_rows(2, n[2] as usize)
    }
    /// Rows ORed over `±n` neighbouring rows along direction `d` (1 or 2), clipped.
    fn dilate_rows(&self, d: usize, n: usize) -> TagSet {
        if n == 0 {
            return self.clone();
        }
        let s = self.domain.size();
        let (ny, nz) = (s[1] as usize, s[2] as usize);
        let mut out = TagSet::new(self.domain);
        for k in 0..nz {
            for j in 0..ny {
                let dst = (k * ny + j) * self.wpr;
                let (c, len) = if d == 1 { (j, ny) } else { (k, nz) };
                for c2 in c.saturating_sub(n)..=(c + n).min(len - 1) {
                    let src = if d == 1 {
                        (k * ny + c2) * self.wpr
                    } else {
                        (c2 * ny + j) * self.wpr
                    };
                    for w in 0..self.wpr {
                        out.bits[dst + w] |= self.bits[src + w];
                    }
                }
            }
        }
        out
    }
    /// Adds into `sig[d][x - b.lo[d]]` the number of tags in the plane `x` of `b` normal to
    /// `d`, for the three directions. `b` must lie in the domain and each `sig[d]` must hold
    /// at least `b.len(d)` entries. No allocation.
    pub(crate) fn add_signatures(&self, b: &IBox, sig: &mut [Vec<i64>; 3]) {
        debug_assert!(self.domain.contains_box(b));
        if b.is_empty() {
            return;
        }
        let (a, z) = (self.bit(b.lo[0]), self.bit(b.hi[0]));
        let [sx, sy, sz] = sig;
        for k in b.lo[2]..=b.hi[2] {
            let mut plane = 0i64;
            for j in b.lo[1]..=b.hi[1] {
                let r = self.row(j, k);
                let mut line = 0i64;
                for_each_word(a, z, |w, m| {
                    let mut word = self.bits[r + w] & m;
                    line += i64::from(word.count_ones());
                    let base = w * 64 - a;
                    while word != 0 {
                        let t = word.trailing_zeros() as usize;
                        sx[base + t] += 1;
                        word &= word - 1;
                    }
                });
                sy[(j - b.lo[1]) as usize] += line;
                plane += line;
            }
            sz[(k - b.lo[2]) as usize] += plane;
        }
    }
}

impl std::fmt::Debug for TagSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "TagSet({:?}, {} tags)", self.domain, self.count())
    }
}

/// The positions of the set bits of a word, lowest first.
struct SetBits(u64);

impl Iterator for SetBits {
    type Item = usize;
    #[inline]
    fn next(&mut self) -> Option<usize> {
        if self.0 == 0 {
            return None;
        }
        let t = self.0.trailing_zeros() as usize;
        self.0 &= self.0 - 1;
        Some(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dom() -> IBox {
        IBox::new(IntVect::new(-3, 2, -1), IntVect::new(130, 6, 3))
    }

    #[test]
    fn set_get_count_and_iterate_in_storage_order() {
        let pts = [
            IntVect::new(130, 6, 3),
            IntVect::new(-3, 2, -1),
            IntVect::new(61, 4, 0),
            IntVect::new(60, 4, 0),
        ];
        let t = TagSet::from_points(dom(), pts);
        assert_eq!(t.count(), 4);
        assert!(pts.iter().all(|&p| t.get(p)));
        assert!(!t.get(IntVect::new(59, 4, 0)) && !t.get(IntVect::new(500, 4, 0)));
        let order: Vec<_> = t.iter().collect();
        assert_eq!(order, vec![pts[1], pts[3], pts[2], pts[0]]);
        assert_eq!(t.bounding_box(), dom());
        assert_eq!(
            t.count_in(&IBox::new(IntVect::new(60, 0, 0), IntVect::new(200, 9, 9))),
            3
        );
    }

    #[test]
    fn grow_is_the_box_dilation_and_coarsen_the_any_rule() {
        let mut t = TagSet::new(dom());
        t.set(IntVect::new(63, 4, 1));
        t.set(IntVect::new(64, 4, 1));
        let g = t.grow([2, 1, 3]);
        let want = IBox::new(IntVect::new(61, 3, -1), IntVect::new(66, 5, 3));
        assert_eq!(g.count(), want.num_pts());
        assert!(want.iter().all(|p| g.get(p)));
        let c = t.coarsen(IntVect::new(64, 2, 2));
        assert_eq!(c.domain(), dom().coarsen(IntVect::new(64, 2, 2)));
        let got: Vec<_> = c.iter().collect();
        assert_eq!(got, vec![IntVect::new(0, 2, 0), IntVect::new(1, 2, 0)]);
    }
}
