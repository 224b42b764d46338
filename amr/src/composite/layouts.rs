//! Layouts and random fields of the composite checks: small hierarchies (nested boxes, boxes
//! on the domain sides, a periodic seam, ratio 4, 2 x 2 x 1) and hashed data.

use super::grid::CompositeGrid;
use crate::data::LevelData;
use crate::geom::{chop, Centring, IBox, IntVect};
use crate::level::{Geometry, PatchHierarchy, PatchLevel};
use crate::mg::BcKind;

/// A hash of `s` mapped to `[-1/2, 1/2)`.
pub fn hash_unit(mut s: u64) -> f64 {
    s = s.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (s >> 29);
    s = s.wrapping_mul(0xBF58_476D_1CE4_E5B9) ^ (s >> 32);
    s = s.wrapping_mul(0x94D0_49BB_1331_11EB) ^ (s >> 29);
    (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
}

fn key(tag: u64, p: IntVect) -> u64 {
    let m = |x: i64| (x + 4096) as u64 & 0xFFFF;
    tag << 48 ^ m(p[0]) << 32 ^ m(p[1]) << 16 ^ m(p[2])
}

/// A hierarchy from level 0 (the geometry chopped into patches of at most `max_box`) and,
/// per finer level, its ratio and boxes in that level's index space, each chopped to
/// `max_box`.
pub fn hierarchy(
    geom: Geometry,
    max_box: [i64; 3],
    fine: &[(IntVect, Vec<IBox>)],
) -> PatchHierarchy {
    let mut levels = vec![PatchLevel::chopped(geom.clone(), max_box, 1)];
    let mut ratios = Vec::new();
    let mut g = geom;
    for (r, boxes) in fine {
        g = g.refine(*r);
        let bl = chop(boxes, max_box, 1);
        levels.push(PatchLevel::new(g.clone(), bl));
        ratios.push(*r);
    }
    PatchHierarchy { levels, ratios }
}

pub fn ibox(lo: [i64; 3], hi: [i64; 3]) -> IBox {
    IBox::new(IntVect(lo), IntVect(hi))
}

/// The projection layout: 16^3 base on the unit cube in patches of 8^3; level 1 (ratio 2) an
/// interior box and a box on the high x and low z sides; level 2 (ratio 2) a box inside each,
/// the second on the same two sides.
/// The cubic adaptive-vs-uniform pair's hierarchy at t = 0 (`bolus bench --only composite`
/// and the composite cost tests): base 40 x 40 x 50 on `[-4, 4]^2 x [0, 10]` in boxes of
/// 40 x 20 x 50, one level refined 2 x 2 x 2 over the 18 x 18 x 50 coarse cells around the tube
/// in two boxes of 36 x 36 x 50 (the boxes `bolus run` builds there).
pub fn tube_hierarchy() -> PatchHierarchy {
    let g = Geometry::new(
        [40, 40, 50],
        [-4.0, -4.0, 0.0],
        [4.0, 4.0, 10.0],
        [false; 3],
    );
    let r = IntVect::splat(2);
    let fine = chop(
        &[ibox([11, 11, 0], [28, 28, 49]).refine(r)],
        [36, 36, 50],
        1,
    );
    PatchHierarchy {
        levels: vec![
            PatchLevel::chopped(g.clone(), [40, 20, 50], 1),
            PatchLevel::new(g.refine(r), fine),
        ],
        ratios: vec![r],
    }
}

/// [`tube_hierarchy`]'s composite grid with the pressure's sides of the pair: Dirichlet on the
/// four traction sides, Neumann on the walls z = 0, 10.
pub fn tube_grid() -> CompositeGrid {
    let d = BcKind::Dirichlet;
    let n = BcKind::Neumann;
    CompositeGrid::with_bc(tube_hierarchy(), [d, d, d, d, n, n])
}

pub fn projection_hierarchy() -> PatchHierarchy {
    let g = Geometry::new([16; 3], [0.0; 3], [1.0; 3], [false; 3]);
    let r = IntVect::splat(2);
    hierarchy(
        g,
        [8; 3],
        &[
            (
                r,
                vec![
                    ibox([2, 2, 2], [7, 7, 7]).refine(r),
                    ibox([10, 4, 0], [15, 11, 5]).refine(r),
                ],
            ),
            (
                r,
                vec![
                    ibox([6, 6, 6], [13, 13, 13]).refine(r),
                    ibox([24, 12, 0], [31, 19, 7]).refine(r),
                ],
            ),
        ],
    )
}

/// [`projection_hierarchy`] made periodic in y, with two more level-1 boxes on the low and
/// high y sides that abut through the periodic seam.
pub fn periodic_hierarchy() -> PatchHierarchy {
    let g = Geometry::new([16; 3], [0.0; 3], [1.0; 3], [false, true, false]);
    let r = IntVect::splat(2);
    hierarchy(
        g,
        [8; 3],
        &[
            (
                r,
                vec![
                    ibox([2, 2, 2], [7, 7, 7]).refine(r),
                    ibox([10, 4, 0], [15, 11, 5]).refine(r),
                    ibox([4, 0, 10], [7, 3, 13]).refine(r),
                    ibox([4, 12, 10], [7, 15, 13]).refine(r),
                ],
            ),
            (
                r,
                vec![
                    ibox([6, 6, 6], [13, 13, 13]).refine(r),
                    ibox([24, 12, 0], [31, 19, 7]).refine(r),
                ],
            ),
        ],
    )
}

/// Random face data: each face a hash of its level, direction and index (wrapped in periodic
/// directions, so every copy of a face agrees), zero on the Neumann sides (walls); on a
/// Dirichlet side (outflow) the normal faces stay random and the projection adjusts them.
///
/// Two ghost layers, as the hierarchy Navier–Stokes integrator keeps its velocity (the
/// composite operators read and write valid faces only).
pub fn random_faces(grid: &CompositeGrid, seed: u64) -> Vec<[LevelData; 3]> {
    let mut u: Vec<[LevelData; 3]> = (0..grid.num_levels())
        .map(|l| [0, 1, 2].map(|d| LevelData::new(grid.level(l), Centring::Face(d), 2)))
        .collect();
    for (l, ul) in u.iter_mut().enumerate() {
        let g = grid.level(l).geom.clone();
        for (d, ud) in ul.iter_mut().enumerate() {
            let dom = g.domain.convert(Centring::Face(d));
            let tag = seed * 64 + (l as u64) * 4 + d as u64;
            ud.par_for_each(|_, _, a| {
                for p in a.valid().iter() {
                    let closed = |high: bool| grid.bc[2 * d + usize::from(high)] == BcKind::Neumann;
                    let wall =
                        (p[d] == dom.lo[d] && closed(false)) || (p[d] == dom.hi[d] && closed(true));
                    let w = IntVect([0, 1, 2].map(|e| {
                        if g.periodic[e] {
                            p[e].rem_euclid(g.period(e))
                        } else {
                            p[e]
                        }
                    }));
                    let v = if wall { 0.0 } else { hash_unit(key(tag, w)) };
                    a.set(p[0], p[1], p[2], v);
                }
            });
        }
    }
    u
}

/// Random cell data (hash of level and index) on every level.
pub fn random_cells(grid: &CompositeGrid, seed: u64) -> Vec<LevelData> {
    let mut f = grid.new_cells();
    for (l, fl) in f.iter_mut().enumerate() {
        let tag = seed * 64 + l as u64;
        fl.par_for_each(|_, _, a| {
            for p in a.valid().iter() {
                a.set(p[0], p[1], p[2], hash_unit(key(tag, p)));
            }
        });
    }
    f
}

/// Nested cubic hierarchies of `nlevels` levels on the unit cube, ratio 2: 16^3 base, each
/// finer level a 16^3-cell box in the middle of the one below, plus from level 1 on a second
/// box on the low x, y, z corner of the domain.
pub fn cubic_hierarchy(nlevels: usize) -> PatchHierarchy {
    let g = Geometry::new([16; 3], [0.0; 3], [1.0; 3], [false; 3]);
    let r = IntVect::splat(2);
    let mut fine = Vec::new();
    let mut n = 16;
    for l in 1..nlevels {
        // boxes in the coarse (level l - 1) index space
        let c = n / 2;
        let mut bs = vec![ibox([c - 4; 3], [c + 3; 3]).refine(r)];
        if l == 1 {
            bs.push(ibox([0; 3], [3; 3]).refine(r));
        }
        fine.push((r, bs));
        n *= 2;
    }
    hierarchy(g, [16; 3], &fine)
}

/// A two-level hierarchy with ratio 4: 16^3 base, an 8^3-coarse-cell box in the middle and one
/// on the low corner.
pub fn ratio4_hierarchy() -> PatchHierarchy {
    let g = Geometry::new([16; 3], [0.0; 3], [1.0; 3], [false; 3]);
    let r = IntVect::splat(4);
    hierarchy(
        g,
        [16; 3],
        &[(
            r,
            vec![
                ibox([4; 3], [11; 3]).refine(r),
                ibox([0; 3], [2; 3]).refine(r),
            ],
        )],
    )
}

/// `nlevels` levels refined 2 x 2 x 1: base 16^3 cells of aspect `h_z / h_x = 20 / 2^(n-1)` on
/// `[0,1]^2 x [0, 20/2^(n-1)]`, so the finest level has aspect 20; each finer level covers
/// the middle half of the one below in x and y and all but one cell at each end in z.
pub fn aniso_hierarchy(nlevels: usize) -> PatchHierarchy {
    let a0 = 20.0 / f64::from(1u32 << (nlevels - 1));
    let g = Geometry::new([16; 3], [0.0; 3], [1.0, 1.0, a0], [false; 3]);
    let r = IntVect::new(2, 2, 1);
    let mut fine = Vec::new();
    let mut n = 16;
    for l in 1..nlevels {
        let c = n / 2;
        let z = l as i64;
        fine.push((
            r,
            vec![ibox([c - 4, c - 4, z], [c + 3, c + 3, 15 - z]).refine(r)],
        ));
        n *= 2;
    }
    hierarchy(g, [16; 3], &fine)
}

/// Every stored point (ghosts included) set to a random value.
pub fn randomise(a: &mut LevelData, seed: u64) {
    for (p, arr) in a.arrays_mut().iter_mut().enumerate() {
        for (n, v) in arr.data_mut().iter_mut().enumerate() {
            *v = hash_unit(seed ^ ((p as u64) << 40) ^ n as u64);
        }
    }
}
