//! Proper nesting: where the boxes of a finer level may lie over the next coarser one.

use super::berger_rigoutsos::sort_boxes;
use crate::geom::{difference_list, Centring, IBox, IntVect};

/// The proper-nesting rule between a coarse level and the next finer one (see `docs/amr.md`).
///
/// A fine cell is *properly nested* when its coarse parent cell `c` has every coarse cell
/// within `buffer` cells of it (the box `[c - buffer, c + buffer]`) covered by the coarse
/// boxes, where cells beyond a non-periodic domain face do not count (a fine box may touch the
/// physical boundary) and cells beyond a periodic face stand for their periodic images.
#[derive(Clone, Debug, PartialEq)]
pub struct NestingRule {
    /// Refinement ratio, fine cells per coarse cell per direction (2 2 2, 4 4 4, 2 2 1, ...).
    pub ratio: IntVect,
    /// Coarse cells of coarse level required around every fine cell's parent, >= 1.
    pub buffer: i64,
    /// The coarse level's domain, a cell box.
    pub domain: IBox,
    /// Periodic directions of the domain.
    pub periodic: [bool; 3],
}

impl NestingRule {
    /// The rule on a domain with physical (non-periodic) boundaries in every direction.
    pub fn new(ratio: IntVect, buffer: i64, domain: IBox) -> Self {
        assert!(
            (0..3).all(|d| ratio[d] >= 1),
            "ratio {ratio:?} must be positive"
        );
        assert!(
            buffer >= 1,
            "nesting buffer {buffer} must be at least one coarse cell"
        );
        assert_eq!(domain.centring, Centring::Cell);
        NestingRule {
            ratio,
            buffer,
            domain,
            periodic: [false; 3],
        }
    }
    /// The same rule with the given periodic directions.
    pub fn with_periodic(mut self, periodic: [bool; 3]) -> Self {
        self.periodic = periodic;
        self
    }
    /// The fine level's domain.
    pub fn fine_domain(&self) -> IBox {
        self.domain.refine(self.ratio)
    }
    /// The coarse cells over which fine cells may lie, as disjoint boxes sorted as
    /// [`sort_boxes`] sorts: exactly the cells `c` of `coarse ∩ domain` whose buffer box
    /// `[c - buffer, c + buffer]`, read through the rule's boundary treatment, lies in the
    /// union of `coarse`. This is the union shrunk by `buffer`, not each box shrunk: where two
    /// coarse boxes abut, fine cells may straddle the seam.
    pub fn region(&self, coarse: &[IBox]) -> Vec<IBox> {
        let uncovered = difference_list(&self.domain, coarse);
        // Every image of an uncovered cell poisons the coarse cells within `buffer` of it.
        let mut poison = Vec::new();
        let reach = [0, 1, 2].map(|d| {
            if self.periodic[d] {
                self.buffer / self.domain.len(d).max(1) + 1
            } else {
                0
            }
        });
        for u in &uncovered {
            for sk in -reach[2]..=reach[2] {
                for sj in -reach[1]..=reach[1] {
                    for si in -reach[0]..=reach[0] {
                        let s = IntVect::new(si, sj, sk).scale(self.domain.size());
                        poison.push(u.shift(s).grow(self.buffer));
                    }
                }
            }
        }
        // Overlapping coarse boxes (not a valid level, but harmless) are made disjoint first.
        let mut out: Vec<IBox> = coarse
            .iter()
            .enumerate()
            .flat_map(|(n, c)| difference_list(&c.intersect(&self.domain), &coarse[..n]))
            .flat_map(|c| difference_list(&c, &poison))
            .collect();
        sort_boxes(&mut out);
        out
    }
    /// Fine cells that may not hold fine boxes when fine boxes are made of whole blocks of
    /// `blocking` fine cells: every block of the fine domain with any cell outside the
    /// refined nesting region, as block-aligned fine boxes.
    fn forbidden_blocks(&self, coarse: &[IBox], blocking: [i64; 3]) -> Vec<IBox> {
        let bf = IntVect(blocking);
        let fine = self.fine_domain();
        assert!(
            fine.coarsenable(bf),
            "fine domain {fine:?} is not a union of whole blocks of {bf:?}"
        );
        let region = self.region(coarse);
        difference_list(&self.domain, &region)
            .iter()
            .map(|b| b.refine(self.ratio).coarsen(bf).refine(bf))
            .collect()
    }
    /// The fine cells where fine boxes of whole `blocking` blocks may lie: the blocks of the
    /// fine domain all of whose cells refine the nesting region. Disjoint, sorted, aligned to
    /// `blocking`.
    pub fn fine_region(&self, coarse: &[IBox], blocking: [i64; 3]) -> Vec<IBox> {
        let forbidden = self.forbidden_blocks(coarse, blocking);
        let mut out = difference_list(&self.fine_domain(), &forbidden);
        sort_boxes(&mut out);
        out
    }
    /// The proposed fine boxes clipped to [`fine_region`](Self::fine_region): the returned
    /// boxes hold exactly the cells of `fine` (inside the fine domain) that lie in that
    /// region. Disjoint when `fine` is; aligned to `blocking` when `fine` is; properly nested
    /// always; sorted. Tags in the clipped-off cells are lost: a regrid that needs them must
    /// first make the coarse level cover them.
    pub fn clip(&self, fine: &[IBox], coarse: &[IBox], blocking: [i64; 3]) -> Vec<IBox> {
        let forbidden = self.forbidden_blocks(coarse, blocking);
        let fd = self.fine_domain();
        let mut out: Vec<IBox> = fine
            .iter()
            .map(|f| f.intersect(&fd))
            .filter(|f| !f.is_empty())
            .flat_map(|f| difference_list(&f, &forbidden))
            .collect();
        sort_boxes(&mut out);
        out
    }
    /// True when every cell of every fine box lies in the fine domain and is properly nested
    /// in `coarse`.
    pub fn is_nested(&self, fine: &[IBox], coarse: &[IBox]) -> bool {
        let region = self.region(coarse);
        let fd = self.fine_domain();
        fine.iter().all(|f| {
            f.is_empty()
                || (fd.contains_box(f)
                    && difference_list(&f.coarsen(self.ratio), &region).is_empty())
        })
    }
}

/// True when the cell boxes `fine_boxes` are properly nested in `coarse_boxes` with at least
/// `buffer` coarse cells of the coarser level around each, for refinement `ratio` and the
/// coarse domain `domain` with physical boundaries (see [`NestingRule`]; for periodic domains
/// use [`NestingRule::with_periodic`] and [`NestingRule::is_nested`]).
pub fn properly_nested(
    fine_boxes: &[IBox],
    coarse_boxes: &[IBox],
    ratio: IntVect,
    buffer: i64,
    domain: &IBox,
) -> bool {
    NestingRule::new(ratio, buffer, *domain).is_nested(fine_boxes, coarse_boxes)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn b(lo: [i64; 3], hi: [i64; 3]) -> IBox {
        IBox::new(IntVect(lo), IntVect(hi))
    }

    #[test]
    fn region_shrinks_the_union_but_not_at_physical_faces() {
        let dom = b([0, 0, 0], [15, 15, 15]);
        // Two abutting boxes: the seam at i = 8 is not shrunk; the low faces touch the domain.
        let coarse = [b([0, 0, 0], [7, 7, 7]), b([8, 0, 0], [11, 7, 7])];
        let rule = NestingRule::new(IntVect::splat(2), 1, dom);
        let region = rule.region(&coarse);
        let cells: usize = region.iter().map(IBox::num_pts).sum();
        assert_eq!(cells, b([0, 0, 0], [10, 6, 6]).num_pts());
        assert!(region
            .iter()
            .all(|r| b([0, 0, 0], [10, 6, 6]).contains_box(r)));
        // Periodic in i: the low face now needs the (absent) image at i = 15.
        let per = rule.clone().with_periodic([true, false, false]);
        let cells: usize = per.region(&coarse).iter().map(IBox::num_pts).sum();
        assert_eq!(cells, b([1, 0, 0], [10, 6, 6]).num_pts());
    }

    #[test]
    fn a_fine_box_may_touch_the_physical_boundary_but_not_a_coarse_fine_one() {
        let dom = b([0, 0, 0], [7, 7, 7]);
        let coarse = [b([0, 0, 0], [3, 3, 3])];
        let r = IntVect::new(2, 2, 1);
        assert!(properly_nested(
            &[b([0, 0, 0], [5, 5, 2])],
            &coarse,
            r,
            1,
            &dom
        ));
        assert!(!properly_nested(
            &[b([0, 0, 0], [6, 5, 2])],
            &coarse,
            r,
            1,
            &dom
        ));
        assert!(!properly_nested(
            &[b([0, 0, 0], [5, 5, 3])],
            &coarse,
            r,
            1,
            &dom
        ));
        // Clipping with blocking factor 4 keeps only the whole blocks inside [0, 5]^2 x [0, 2].
        let rule = NestingRule::new(r, 1, dom);
        let clipped = rule.clip(&[b([0, 0, 0], [7, 7, 7])], &coarse, [4, 4, 1]);
        assert_eq!(clipped, vec![b([0, 0, 0], [3, 3, 2])]);
    }
}
