//! Index boxes with a centring: the unit of the block-structured data model.

use super::intvect::IntVect;
use std::fmt;

/// Where the points of a box sit relative to the cells of its level.
///
/// A direction is *node* centred when the points lie on cell faces normal to it: `Face(d)` is
/// node centred in `d` only, `Node` in every direction. A cell box `[lo, hi]` holds the faces
/// `[lo, hi + e_d]` in `Face(d)` centring.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug, Default)]
pub enum Centring {
    #[default]
    Cell,
    Face(usize),
    Node,
}

impl Centring {
    /// True when the points are node centred along direction `d`.
    #[inline]
    pub fn is_node(self, d: usize) -> bool {
        match self {
            Centring::Cell => false,
            Centring::Face(n) => n == d,
            Centring::Node => true,
        }
    }
    /// 0 or 1 per direction: the offset of the point from the cell centre, in half cells.
    pub fn node_mask(self) -> IntVect {
        IntVect([0, 1, 2].map(|d| i64::from(self.is_node(d))))
    }
    /// Physical offset of point `i` from `prob_lo + i*dx`, in units of dx: 0.5 for cells, 0 for nodes.
    #[inline]
    pub fn offset(self, d: usize) -> f64 {
        if self.is_node(d) {
            0.0
        } else {
            0.5
        }
    }
}

/// An inclusive box `[lo, hi]` of lattice points of one centring. Empty when `hi < lo` in any
/// direction.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct IBox {
    pub lo: IntVect,
    pub hi: IntVect,
    pub centring: Centring,
}

impl IBox {
    pub fn new(lo: IntVect, hi: IntVect) -> Self {
        IBox {
            lo,
            hi,
            centring: Centring::Cell,
        }
    }
    pub fn with_centring(lo: IntVect, hi: IntVect, centring: Centring) -> Self {
        IBox { lo, hi, centring }
    }
    /// The cell box `[0, n - 1]`.
    pub fn from_size(n: [i64; 3]) -> Self {
        IBox::new(IntVect::ZERO, IntVect(n) - IntVect::ONE)
    }
    pub fn empty() -> Self {
        IBox::new(IntVect::ZERO, IntVect::splat(-1))
    }
    pub fn is_empty(&self) -> bool {
        (0..3).any(|d| self.hi[d] < self.lo[d])
    }
    /// Points per direction (0 for an empty box).
    pub fn size(&self) -> IntVect {
        IntVect([0, 1, 2].map(|d| (self.hi[d] - self.lo[d] + 1).max(0)))
    }
    pub fn len(&self, d: usize) -> i64 {
        (self.hi[d] - self.lo[d] + 1).max(0)
    }
    pub fn num_pts(&self) -> usize {
        self.size().product() as usize
    }
    pub fn contains(&self, p: IntVect) -> bool {
        (0..3).all(|d| self.lo[d] <= p[d] && p[d] <= self.hi[d])
    }
    /// Offset of `p` (inside the box) in an array over the box, `i` fastest: the layout of
    /// [`crate::FArray`] over its ghost box.
    #[inline]
    pub fn linear_index(&self, p: IntVect) -> usize {
        debug_assert!(self.contains(p), "{p:?} not in {self:?}");
        let s = self.size();
        ((p[0] - self.lo[0]) + s[0] * ((p[1] - self.lo[1]) + s[1] * (p[2] - self.lo[2]))) as usize
    }
    /// True when every point of `o` (same centring) lies in `self`; an empty `o` is contained.
    pub fn contains_box(&self, o: &IBox) -> bool {
        debug_assert_eq!(self.centring, o.centring);
        o.is_empty() || (self.contains(o.lo) && self.contains(o.hi))
    }
    pub fn intersect(&self, o: &IBox) -> IBox {
        debug_assert_eq!(
            self.centring, o.centring,
            "intersect of different centrings"
        );
        IBox::with_centring(self.lo.max(o.lo), self.hi.min(o.hi), self.centring)
    }
    pub fn intersects(&self, o: &IBox) -> bool {
        !self.intersect(o).is_empty()
    }
    pub fn grow(&self, n: i64) -> IBox {
        IBox::with_centring(
            self.lo - IntVect::splat(n),
            self.hi + IntVect::splat(n),
            self.centring,
        )
    }
    pub fn grow_vec(&self, n: IntVect) -> IBox {
        IBox::with_centring(self.lo - n, self.hi + n, self.centring)
    }
    pub fn grow_dir(&self, d: usize, n: i64) -> IBox {
        let mut b = *self;
        b.lo[d] -= n;
        b.hi[d] += n;
        b
    }
    pub fn shift(&self, s: IntVect) -> IBox {
        IBox::with_centring(self.lo + s, self.hi + s, self.centring)
    }
    /// The same region of space in another centring: converting cell to node along `d` adds
    /// the high face (`hi_d + 1`), node to cell removes it.
    pub fn convert(&self, c: Centring) -> IBox {
        let mut b = *self;
        for d in 0..3 {
            match (self.centring.is_node(d), c.is_node(d)) {
                (false, true) => b.hi[d] += 1,
                (true, false) => b.hi[d] -= 1,
                _ => {}
            }
        }
        b.centring = c;
        b
    }
    /// Refine by ratio `r`: cell directions `[lo r, (hi + 1) r - 1]`, node directions `[lo r, hi r]`.
    pub fn refine(&self, r: IntVect) -> IBox {
        let mut b = *self;
        for d in 0..3 {
            b.lo[d] = self.lo[d] * r[d];
            b.hi[d] = if self.centring.is_node(d) {
                self.hi[d] * r[d]
            } else {
                (self.hi[d] + 1) * r[d] - 1
            };
        }
        b
    }
    /// Coarsen by ratio `r`: the smallest coarse box covering this one. Cell directions
    /// `[floor(lo/r), floor(hi/r)]`, node directions `[floor(lo/r), ceil(hi/r)]`.
    pub fn coarsen(&self, r: IntVect) -> IBox {
        let mut b = *self;
        b.lo = self.lo.floor_div(r);
        let fh = self.hi.floor_div(r);
        let ch = self.hi.ceil_div(r);
        for d in 0..3 {
            b.hi[d] = if self.centring.is_node(d) {
                ch[d]
            } else {
                fh[d]
            };
        }
        b
    }
    /// True when `coarsen(r).refine(r) == self` for a cell box.
    pub fn coarsenable(&self, r: IntVect) -> bool {
        self.coarsen(r).refine(r) == *self
    }
    /// The slab of `self` in the plane `i_d = i` (empty when `i` is outside the box).
    pub fn with_plane(&self, d: usize, i: i64) -> IBox {
        let mut b = *self;
        b.lo[d] = i.max(b.lo[d]);
        b.hi[d] = i.min(b.hi[d]);
        b
    }
    /// The points of `self` not in `o`, as disjoint boxes (at most six).
    pub fn difference(&self, o: &IBox) -> Vec<IBox> {
        let mut out = Vec::new();
        let isect = self.intersect(o);
        if isect.is_empty() {
            if !self.is_empty() {
                out.push(*self);
            }
            return out;
        }
        let mut rest = *self;
        for d in 0..3 {
            if rest.lo[d] < isect.lo[d] {
                let mut b = rest;
                b.hi[d] = isect.lo[d] - 1;
                out.push(b);
                rest.lo[d] = isect.lo[d];
            }
            if rest.hi[d] > isect.hi[d] {
                let mut b = rest;
                b.lo[d] = isect.hi[d] + 1;
                out.push(b);
                rest.hi[d] = isect.hi[d];
            }
        }
        out
    }
    /// Slab of thickness `n` just outside the low (`high = false`) or high side of `self` in
    /// direction `d`, spanning `self` in the other directions.
    pub fn adjacent(&self, d: usize, high: bool, n: i64) -> IBox {
        let mut b = *self;
        if high {
            b.lo[d] = self.hi[d] + 1;
            b.hi[d] = self.hi[d] + n;
        } else {
            b.hi[d] = self.lo[d] - 1;
            b.lo[d] = self.lo[d] - n;
        }
        b
    }
    /// Iterator over the points, `i` fastest.
    pub fn iter(&self) -> BoxIter {
        BoxIter {
            b: *self,
            cur: self.lo,
            done: self.is_empty(),
        }
    }
}

impl fmt::Debug for IBox {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "[{:?}..{:?} {:?}]", self.lo, self.hi, self.centring)
    }
}

pub struct BoxIter {
    b: IBox,
    cur: IntVect,
    done: bool,
}

impl Iterator for BoxIter {
    type Item = IntVect;
    fn next(&mut self) -> Option<IntVect> {
        if self.done {
            return None;
        }
        let p = self.cur;
        self.cur[0] += 1;
        if self.cur[0] > self.b.hi[0] {
            self.cur[0] = self.b.lo[0];
            self.cur[1] += 1;
            if self.cur[1] > self.b.hi[1] {
                self.cur[1] = self.b.lo[1];
                self.cur[2] += 1;
                if self.cur[2] > self.b.hi[2] {
                    self.done = true;
                }
            }
        }
        Some(p)
    }
}
