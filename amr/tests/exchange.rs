//! Ghost exchange, ownership, reductions, layout copies and the physical-boundary seam on a
//! chopped 12x10x8 domain, for every centring, with and without periodic directions.

use bolus_amr::geom::{Centring, IBox, IntVect};
use bolus_amr::ghost::{BoundaryFill, Side};
use bolus_amr::level::{Geometry, PatchLevel};
use bolus_amr::{FArray, LevelData};
use std::sync::{Arc, Mutex};

const N: [i64; 3] = [12, 10, 8];
const SENTINEL: f64 = -7.0e12;

const CENTRINGS: [Centring; 5] = [
    Centring::Cell,
    Centring::Face(0),
    Centring::Face(1),
    Centring::Face(2),
    Centring::Node,
];

const PERIODICITIES: [[bool; 3]; 5] = [
    [false, false, false],
    [true, true, true],
    [true, false, true],
    [false, true, false],
    [false, false, true],
];

fn geometry(periodic: [bool; 3]) -> Geometry {
    Geometry::new(N, [0.0, -1.0, 0.5], [1.2, 0.0, 1.3], periodic)
}

fn chopped(periodic: [bool; 3]) -> Arc<PatchLevel> {
    PatchLevel::chopped(geometry(periodic), [4, 4, 4], 2)
}

/// A different tiling of the same domain, with patches of odd sizes.
fn rechopped(periodic: [bool; 3]) -> Arc<PatchLevel> {
    PatchLevel::chopped(geometry(periodic), [5, 3, 6], 1)
}

/// The point of the domain that `p` stands for: periodic directions wrapped into `[0, n)`.
fn wrap(p: IntVect, periodic: [bool; 3]) -> IntVect {
    IntVect([0, 1, 2].map(|d| {
        if periodic[d] {
            p[d].rem_euclid(N[d])
        } else {
            p[d]
        }
    }))
}

/// Distinct, exactly representable value per domain point.
fn f(w: IntVect) -> f64 {
    0.5 + (w[0] + 10) as f64 + 100.0 * (w[1] + 10) as f64 + 10_000.0 * (w[2] + 10) as f64
}

fn domain_pts(c: Centring, periodic: [bool; 3]) -> usize {
    (0..3)
        .map(|d| (N[d] + i64::from(c.is_node(d) && !periodic[d])) as usize)
        .product()
}

/// Data with every stored point at `SENTINEL` except the owned points, which hold `f`.
fn owned_data(level: &Arc<PatchLevel>, c: Centring, ngrow: i64) -> LevelData {
    let mut ld = LevelData::new(level, c, ngrow);
    ld.set_val(SENTINEL);
    for p in 0..ld.num_patches() {
        let o = ld.owned(p).to_vec();
        let a = ld.patch_mut(p);
        for q in o.iter().flat_map(IBox::iter) {
            a.set(q[0], q[1], q[2], f(q));
        }
    }
    ld
}

fn configs() -> impl Iterator<Item = ([bool; 3], Centring, i64)> {
    PERIODICITIES.into_iter().flat_map(|per| {
        CENTRINGS
            .into_iter()
            .flat_map(move |c| [1, 2].into_iter().map(move |g| (per, c, g)))
    })
}

#[test]
fn the_level_is_chopped_into_many_blocked_patches() {
    let level = chopped([false; 3]);
    assert!(level.covers_domain());
    assert_eq!(level.num_patches(), 3 * 3 * 2);
    for b in level.boxes() {
        assert!((0..3).all(|d| b.len(d) <= 4 && b.lo[d] % 2 == 0 && b.len(d) % 2 == 0));
    }
    assert!(rechopped([false; 3]).num_patches() > level.num_patches());
}

#[test]
fn every_domain_point_has_exactly_one_owner() {
    for (per, c, _) in configs().filter(|cfg| cfg.2 == 1) {
        let level = chopped(per);
        let dom = level.domain(c);
        let owned: Vec<Vec<IBox>> = (0..level.num_patches())
            .map(|p| level.owned(p, c))
            .collect();
        assert!(
            owned.iter().all(|o| o.len() == 1),
            "a covering level owns one box a patch"
        );
        let owned: Vec<IBox> = owned.into_iter().map(|o| o[0]).collect();
        for p in dom.iter() {
            let n = owned.iter().filter(|o| o.contains(p)).count();
            let is_image = (0..3).any(|d| per[d] && c.is_node(d) && p[d] == N[d]);
            let expect = usize::from(!is_image);
            assert_eq!(n, expect, "{p:?} has {n} owners ({c:?}, periodic {per:?})");
        }
        for (p, o) in owned.iter().enumerate() {
            assert!(level.valid(p, c).contains_box(o));
        }
    }
}

#[test]
fn exchange_fills_ghosts_and_shared_points_from_owners() {
    for (per, c, ngrow) in configs() {
        let level = chopped(per);
        let dom = level.domain(c);
        let mut ld = owned_data(&level, c, ngrow);
        ld.exchange();
        let ctx = format!("{c:?}, periodic {per:?}, ngrow {ngrow}");
        let mut checked_ghosts = 0;
        for p in 0..ld.num_patches() {
            let a = ld.patch(p);
            assert_eq!(*a.gbox(), level.valid(p, c).grow(ngrow));
            for q in a.gbox().iter() {
                let w = wrap(q, per);
                let v = a.get(q[0], q[1], q[2]);
                if dom.contains(w) {
                    assert_eq!(v, f(w), "patch {p} point {q:?} ({ctx})");
                    if !a.valid().contains(q) {
                        checked_ghosts += 1;
                    }
                } else {
                    assert_eq!(
                        v, SENTINEL,
                        "exchange wrote {q:?} outside the domain ({ctx})"
                    );
                }
            }
        }
        assert!(checked_ghosts > 0);
    }
}

#[test]
fn non_owned_shared_points_equal_the_owners_value() {
    for (per, c, ngrow) in configs() {
        if c == Centring::Cell {
            continue;
        }
        let level = chopped(per);
        let mut ld = owned_data(&level, c, ngrow);
        ld.exchange();
        let mut shared = 0;
        for p in 0..ld.num_patches() {
            let valid = level.valid(p, c);
            for q in valid.iter().filter(|q| !ld.owned(p)[0].contains(*q)) {
                let w = wrap(q, per);
                let owner = (0..ld.num_patches())
                    .find(|&o| ld.owned(o)[0].contains(w))
                    .unwrap_or_else(|| panic!("{w:?} has no owner"));
                assert_ne!(owner, p, "{q:?} is its own patch's image");
                assert_eq!(
                    ld.patch(p).get(q[0], q[1], q[2]),
                    ld.patch(owner).get(w[0], w[1], w[2]),
                    "{q:?} of patch {p} vs owner {owner} ({c:?}, periodic {per:?})"
                );
                shared += 1;
            }
        }
        assert!(shared > 0);
    }
}

#[test]
fn reductions_count_each_point_once() {
    for (per, c, ngrow) in configs() {
        let level = chopped(per);
        let ctx = format!("{c:?}, periodic {per:?}, ngrow {ngrow}");
        let dom = level.domain(c);
        let pts: Vec<IntVect> = dom.iter().filter(|p| *p == wrap(*p, per)).collect();
        assert_eq!(pts.len(), domain_pts(c, per));
        let sum: f64 = pts.iter().map(|p| f(*p)).sum();
        let sum2: f64 = pts.iter().map(|p| f(*p) * f(*p)).sum();
        let max = pts.iter().map(|p| f(*p)).fold(0.0, f64::max);

        let mut ld = owned_data(&level, c, ngrow);
        assert_eq!(ld.num_owned(), domain_pts(c, per), "{ctx}");
        // Non-owned and ghost points still hold the sentinel: none may enter a reduction.
        for exchanged in [false, true] {
            if exchanged {
                ld.exchange();
            }
            assert_eq!(ld.sum(), sum, "{ctx}");
            assert_eq!(ld.dot(&ld), sum2, "{ctx}");
            assert_eq!(ld.max_abs(), max, "{ctx}");
        }
        let mut ones = ld.like();
        ones.set_val(1.0);
        assert_eq!(ones.sum(), domain_pts(c, per) as f64, "{ctx}");
        assert_eq!(ld.dot(&ones), sum, "{ctx}");
        ones.add_const(1.0);
        assert_eq!(ones.sum(), 2.0 * domain_pts(c, per) as f64, "{ctx}");
    }
}

#[test]
fn face_point_counts() {
    let nx = N[0] as usize;
    let ny = N[1] as usize;
    let nz = N[2] as usize;
    let count = |c, per| LevelData::new(&chopped(per), c, 1).num_owned();
    assert_eq!(count(Centring::Face(0), [false; 3]), (nx + 1) * ny * nz);
    assert_eq!(count(Centring::Face(0), [true; 3]), nx * ny * nz);
    assert_eq!(
        count(Centring::Face(1), [true, false, true]),
        nx * (ny + 1) * nz
    );
    assert_eq!(
        count(Centring::Node, [false; 3]),
        (nx + 1) * (ny + 1) * (nz + 1)
    );
    assert_eq!(
        count(Centring::Node, [false, true, false]),
        (nx + 1) * ny * (nz + 1)
    );
    assert_eq!(count(Centring::Cell, [false; 3]), nx * ny * nz);
}

#[test]
fn copy_from_layout_between_chops_preserves_owned_values() {
    for (per, c, ngrow) in configs() {
        let a_level = chopped(per);
        let b_level = rechopped(per);
        let src = owned_data(&a_level, c, ngrow);
        let mut dst = LevelData::new(&b_level, c, 1);
        dst.set_val(SENTINEL);
        dst.copy_from_layout(&src);
        let ctx = format!("{c:?}, periodic {per:?}");
        for p in 0..dst.num_patches() {
            let a = dst.patch(p);
            for q in dst.owned_points(p) {
                assert_eq!(a.get(q[0], q[1], q[2]), f(q), "{q:?} ({ctx})");
            }
            // Every valid point with an owner in the source layout is copied too.
            for q in a.valid().iter().filter(|q| *q == wrap(*q, per)) {
                assert_eq!(a.get(q[0], q[1], q[2]), f(q), "valid {q:?} ({ctx})");
            }
            for q in a.gbox().iter().filter(|q| !a.valid().contains(*q)) {
                assert_eq!(
                    a.get(q[0], q[1], q[2]),
                    SENTINEL,
                    "ghost {q:?} written ({ctx})"
                );
            }
        }
        assert_eq!(dst.sum(), src.sum());
        // And back again.
        let mut back = LevelData::new(&a_level, c, 0);
        back.copy_from_layout(&dst);
        assert_eq!(back.dot(&back), src.dot(&src));
    }
}

/// Records each call and fills the region with a per-side marker.
struct Recorder {
    calls: Mutex<Vec<(Side, IBox, IBox)>>,
}

impl BoundaryFill for Recorder {
    fn fill(&self, _p: usize, arr: &mut FArray, region: &IBox, side: Side, _geom: &Geometry) {
        self.calls
            .lock()
            .unwrap()
            .push((side, *region, *arr.gbox()));
        arr.fill_region(region, marker(side));
    }
}

fn marker(side: Side) -> f64 {
    -1000.0 - side.index() as f64
}

/// Zeroth-order extrapolation: each ghost takes the value of the boundary point it faces along
/// the side's direction, which for edges and corners is itself a ghost filled by an earlier
/// direction.
struct Clamp;

impl BoundaryFill for Clamp {
    fn fill(&self, _p: usize, arr: &mut FArray, region: &IBox, side: Side, geom: &Geometry) {
        let dom = geom.domain.convert(arr.valid().centring);
        let d = side.dir;
        let edge = if side.high { dom.hi[d] } else { dom.lo[d] };
        for q in region.iter() {
            let src = q.with(d, edge);
            assert!(arr.gbox().contains(src), "{src:?} not stored");
            let v = arr.get(src[0], src[1], src[2]);
            arr.set(q[0], q[1], q[2], v);
        }
    }
}

#[test]
fn fill_boundary_sees_only_non_periodic_outside_regions() {
    for (per, c, ngrow) in configs() {
        let level = chopped(per);
        let dom = level.domain(c);
        let ctx = format!("{c:?}, periodic {per:?}, ngrow {ngrow}");
        let mut ld = owned_data(&level, c, ngrow);
        let rec = Recorder {
            calls: Mutex::new(Vec::new()),
        };
        ld.fill_ghosts(&rec);
        let calls = rec.calls.into_inner().unwrap();
        let mut sides_seen = [false; 6];
        for (side, region, gbox) in &calls {
            let d = side.dir;
            assert!(!per[d], "fill called on periodic side {side:?} ({ctx})");
            assert!(!region.is_empty());
            assert_eq!(region.centring, c);
            assert!(gbox.contains_box(region), "{region:?} outside {gbox:?}");
            if side.high {
                assert_eq!(region.lo[d], dom.hi[d] + 1, "{ctx}");
                assert_eq!(region.hi[d], gbox.hi[d]);
            } else {
                assert_eq!(region.hi[d], dom.lo[d] - 1, "{ctx}");
                assert_eq!(region.lo[d], gbox.lo[d]);
            }
            assert_eq!(region.len(d), ngrow);
            for e in (0..3).filter(|&e| e != d) {
                assert_eq!(
                    (region.lo[e], region.hi[e]),
                    (gbox.lo[e], gbox.hi[e]),
                    "{ctx}"
                );
            }
            sides_seen[side.index()] = true;
        }
        for s in Side::ALL {
            assert_eq!(sides_seen[s.index()], !per[s.dir], "side {s:?} ({ctx})");
        }
        // Every stored point is now set: in-domain from owners, the rest by the boundary fill,
        // the last non-periodic direction it lies beyond winning at edges and corners.
        for p in 0..ld.num_patches() {
            let a = ld.patch(p);
            for q in a.gbox().iter() {
                let w = wrap(q, per);
                let v = a.get(q[0], q[1], q[2]);
                let last_out = (0..3).rev().find_map(|d| {
                    if w[d] > dom.hi[d] {
                        Some(Side { dir: d, high: true })
                    } else if w[d] < dom.lo[d] {
                        Some(Side {
                            dir: d,
                            high: false,
                        })
                    } else {
                        None
                    }
                });
                match last_out {
                    None => assert_eq!(v, f(w), "{q:?} ({ctx})"),
                    Some(s) => assert_eq!(v, marker(s), "{q:?} ({ctx})"),
                }
            }
        }
    }
}

#[test]
fn fill_boundary_fills_edges_and_corners_in_direction_order() {
    for (per, c, ngrow) in configs() {
        let level = chopped(per);
        let dom = level.domain(c);
        let ctx = format!("{c:?}, periodic {per:?}, ngrow {ngrow}");
        let mut ld = owned_data(&level, c, ngrow);
        ld.fill_ghosts(&Clamp);
        let clamp = |w: IntVect| IntVect([0, 1, 2].map(|d| w[d].clamp(dom.lo[d], dom.hi[d])));
        for p in 0..ld.num_patches() {
            let a = ld.patch(p);
            for q in a.gbox().iter() {
                let w = clamp(wrap(q, per));
                assert_eq!(a.get(q[0], q[1], q[2]), f(w), "{q:?} ({ctx})");
            }
        }
    }
    // The corner ghost beyond all three low sides is written.
    let level = chopped([false; 3]);
    let mut ld = owned_data(&level, Centring::Cell, 1);
    let p = (0..ld.num_patches())
        .find(|&p| level.boxes()[p].lo == IntVect::ZERO)
        .unwrap();
    assert_eq!(ld.patch(p).get(-1, -1, -1), SENTINEL);
    ld.fill_ghosts(&Clamp);
    assert_eq!(ld.patch(p).get(-1, -1, -1), f(IntVect::ZERO));
    let q = (0..ld.num_patches())
        .find(|&p| level.boxes()[p].hi == IntVect::new(11, 9, 7))
        .unwrap();
    assert_eq!(ld.patch(q).get(12, 10, 8), f(IntVect::new(11, 9, 7)));
}

/// A level that does not cover the domain, as a fine AMR level: boxes that touch each other
/// only partly, one on the periodic low side, one on the domain's high side.
fn partial_level(per: [bool; 3]) -> Arc<PatchLevel> {
    let g = Geometry::new(N, [0.0; 3], [1.0; 3], per);
    let b = |lo: [i64; 3], hi: [i64; 3]| IBox::new(IntVect(lo), IntVect(hi));
    PatchLevel::new(
        g,
        vec![
            b([0, 0, 0], [3, 3, 3]),
            b([4, 2, 0], [7, 5, 1]),
            b([2, 4, 2], [5, 7, 5]),
            b([8, 8, 2], [N[0] - 1, N[1] - 1, N[2] - 1]),
        ],
    )
}

#[test]
fn every_point_of_a_partial_level_has_exactly_one_owner() {
    for (per, c, _) in configs().filter(|cfg| cfg.2 == 1) {
        let level = partial_level(per);
        let n = level.num_patches();
        let mut held = std::collections::HashMap::new();
        for p in 0..n {
            for q in level.valid(p, c).iter() {
                held.entry(wrap(q, per)).or_insert_with(Vec::new).push(p);
            }
        }
        let mut count = std::collections::HashMap::new();
        for p in 0..n {
            let own = level.owned(p, c);
            for b in &own {
                assert!(
                    level.valid(p, c).contains_box(b),
                    "patch {p} owns {b:?} outside"
                );
            }
            for q in own.iter().flat_map(IBox::iter) {
                *count.entry(wrap(q, per)).or_insert(0) += 1;
            }
        }
        for (w, holders) in &held {
            assert_eq!(
                count.get(w).copied().unwrap_or(0),
                1,
                "{w:?} held by {holders:?} ({c:?}, periodic {per:?})"
            );
        }
    }
}

#[test]
fn exchange_on_a_partial_level_fills_every_held_ghost() {
    for (per, c, ngrow) in configs() {
        let level = partial_level(per);
        let mut ld = owned_data(&level, c, ngrow);
        ld.exchange();
        let holds = |w: IntVect| (0..level.num_patches()).any(|p| level.valid(p, c).contains(w));
        let mut filled = 0;
        for p in 0..ld.num_patches() {
            let a = ld.patch(p);
            for q in a.gbox().iter() {
                let w = wrap(q, per);
                if level.domain(c).contains(w) && holds(w) {
                    assert_eq!(
                        a.get(q[0], q[1], q[2]),
                        f(w),
                        "patch {p} point {q:?} ({c:?}, periodic {per:?}, ngrow {ngrow})"
                    );
                    filled += 1;
                }
            }
        }
        assert!(filled > 0);
    }
}
