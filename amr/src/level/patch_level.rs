//! A level: disjoint patches covering part (level 0: all) of a geometry.

use super::geometry::Geometry;
use crate::geom::{chop, difference_list, Centring, IBox};
use crate::ghost::ExchangePlan;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// The box layout of one refinement level (SAMRAI's PatchLevel, AMReX's BoxArray + Geometry).
///
/// Patch `p` is the cell box `boxes[p]`; boxes are disjoint and inside `geom.domain`. Ghost
/// exchange plans are built once per (centring, ghost width) and shared by all data on it.
#[derive(Debug)]
pub struct PatchLevel {
    pub geom: Geometry,
    boxes: Vec<IBox>,
    plans: Mutex<HashMap<(Centring, i64), Arc<ExchangePlan>>>,
    owners: Mutex<HashMap<Centring, Arc<Ownership>>>,
}

/// For every patch, the disjoint boxes of the points of one centring that it owns.
pub type Ownership = Vec<Vec<IBox>>;

impl PatchLevel {
    /// A level made of the given disjoint cell boxes.
    pub fn new(geom: Geometry, boxes: Vec<IBox>) -> Arc<Self> {
        for b in &boxes {
            assert!(
                geom.domain.contains_box(b),
                "box {b:?} outside domain {:?}",
                geom.domain
            );
        }
        Arc::new(PatchLevel {
            geom,
            boxes,
            plans: Mutex::new(HashMap::new()),
            owners: Mutex::new(HashMap::new()),
        })
    }
    /// The whole domain chopped into patches of at most `max_box` cells per direction, with
    /// cuts on multiples of `blocking`.
    pub fn chopped(geom: Geometry, max_box: [i64; 3], blocking: i64) -> Arc<Self> {
        let boxes = chop(&[geom.domain], max_box, blocking);
        PatchLevel::new(geom, boxes)
    }
    pub fn boxes(&self) -> &[IBox] {
        &self.boxes
    }
    pub fn num_patches(&self) -> usize {
        self.boxes.len()
    }
    pub fn num_cells(&self) -> usize {
        self.boxes.iter().map(IBox::num_pts).sum()
    }
    /// True when the patches tile the whole domain.
    pub fn covers_domain(&self) -> bool {
        self.num_cells() == self.geom.domain.num_pts()
    }
    /// Points of centring `c` that patch `p` owns, as disjoint boxes; every point held by some
    /// patch of the level is owned by exactly one.
    ///
    /// The first box is the patch's interior rule: its cells, and of the node-centred points
    /// on a face shared by two patches, those of the patch on the high side; the domain's high
    /// face belongs to the patch beside it unless the direction is periodic (then it is the
    /// image of the low face). A level that does not cover the domain also has points on a
    /// patch's high side that no patch holds on its low side (a coarse-fine interface): each
    /// goes to the lowest-numbered patch holding it, as further boxes. A level that covers
    /// the domain has exactly one box per patch.
    pub fn owned(&self, p: usize, c: Centring) -> Vec<IBox> {
        self.ownership(c)[p].clone()
    }
    /// [`owned`](Self::owned) for every patch, built once per centring and shared.
    pub fn ownership(&self, c: Centring) -> Arc<Ownership> {
        let mut m = self.owners.lock().expect("ownership cache poisoned");
        m.entry(c)
            .or_insert_with(|| Arc::new(self.build_ownership(c)))
            .clone()
    }
    /// The interior rule of [`owned`](Self::owned) for patch `p`.
    fn interior_owned(&self, p: usize, c: Centring) -> IBox {
        let b = self.boxes[p];
        let mut o = IBox::with_centring(b.lo, b.hi, c);
        for d in 0..3 {
            if c.is_node(d) && b.hi[d] == self.geom.domain.hi[d] && !self.geom.periodic[d] {
                o.hi[d] += 1;
            }
        }
        o
    }
    fn build_ownership(&self, c: Centring) -> Ownership {
        let n = self.boxes.len();
        let interior: Vec<IBox> = (0..n).map(|p| self.interior_owned(p, c)).collect();
        if c == Centring::Cell {
            return interior.into_iter().map(|o| vec![o]).collect();
        }
        let shifts = &self.geom.periodic_shifts();
        let images = move |bx: &IBox| {
            let bx = *bx;
            shifts.iter().map(move |s| bx.shift(*s))
        };
        (0..n)
            .map(|p| {
                let valid = self.valid(p, c);
                let near = valid.grow(1);
                let mut taken: Vec<IBox> = interior
                    .iter()
                    .flat_map(images)
                    .filter(|o| o.intersects(&near))
                    .collect();
                taken.extend(
                    (0..p)
                        .flat_map(|q| images(&self.valid(q, c)))
                        .filter(|v| v.intersects(&near)),
                );
                let mut own = vec![interior[p]];
                for rest in valid.difference(&interior[p]) {
                    own.extend(difference_list(&rest, &taken));
                }
                own
            })
            .collect()
    }
    /// All points of centring `c` on patch `p`'s cells (both bounding faces included).
    pub fn valid(&self, p: usize, c: Centring) -> IBox {
        self.boxes[p].convert(c)
    }
    /// The domain in centring `c`.
    pub fn domain(&self, c: Centring) -> IBox {
        self.geom.domain.convert(c)
    }
    /// The shared ghost-exchange plan for data of centring `c` with `ngrow` ghosts.
    pub fn plan(&self, c: Centring, ngrow: i64) -> Arc<ExchangePlan> {
        let mut m = self.plans.lock().expect("plan cache poisoned");
        m.entry((c, ngrow))
            .or_insert_with(|| Arc::new(ExchangePlan::build(self, c, ngrow)))
            .clone()
    }
}
