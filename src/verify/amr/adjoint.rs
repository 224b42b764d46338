//! Adjointness of level-aware spreading and interpolation on a three-level hierarchy with
//! nodes of mixed interaction levels, in the composite inner product (docs/ib.md,
//! "Level-aware IB").

use crate::fluid::{FluidBc, SideBc};
use crate::ib::boundary::zero_dirichlet_planes;
use crate::ib::level_aware::{FaceData, LevelIb, Placement};
use crate::ib::Kernel;
use crate::rng::Rng;
use bolus_amr::geom::Centring;
use bolus_amr::geom::{IBox, IntVect};
use bolus_amr::{Geometry, LevelData, PatchHierarchy, PatchLevel};

/// A deterministic value in [-1/2, 1/2) for face `p` of component `d` on level `m`.
pub fn hash01(m: usize, d: usize, p: IntVect) -> f64 {
    let mut h = 0x9e3779b97f4a7c15u64 ^ (m as u64) << 60 ^ (d as u64) << 56;
    for c in p.0 {
        h = (h ^ c as u64).wrapping_mul(0x100000001b3).rotate_left(29);
    }
    h ^= h >> 33;
    h = h.wrapping_mul(0xff51afd7ed558ccd);
    h ^= h >> 33;
    (h >> 11) as f64 / (1u64 << 53) as f64 - 0.5
}

fn bx(lo: [i64; 3], hi: [i64; 3]) -> IBox {
    IBox::new(IntVect(lo), IntVect(hi))
}

/// Three levels, ratio 2, `dz = 2 dx`: a wall on low x, traction on high x, periodic in y and
/// z; level 1 in three boxes, level 2 in two.
pub fn hierarchy() -> (PatchHierarchy, FluidBc) {
    let g0 = Geometry::new([16, 16, 8], [0.0; 3], [1.0; 3], [false, true, true]);
    let r = IntVect::new(2, 2, 2);
    let l0 = PatchLevel::chopped(g0.clone(), [8, 8, 4], 2);
    let g1 = g0.refine(r);
    let l1 = PatchLevel::new(
        g1.clone(),
        vec![
            bx([0, 4, 0], [15, 15, 15]),
            bx([0, 16, 0], [15, 27, 15]),
            bx([16, 4, 0], [23, 27, 15]),
        ],
    );
    let g2 = g1.refine(r);
    let l2 = PatchLevel::new(
        g2,
        vec![bx([0, 12, 8], [15, 27, 23]), bx([16, 28, 8], [39, 43, 23])],
    );
    let bc = FluidBc {
        sides: [
            SideBc::Wall,
            SideBc::Traction {
                backflow: 0.0,
                full: true,
            },
            SideBc::Periodic,
            SideBc::Periodic,
            SideBc::Periodic,
            SideBc::Periodic,
        ],
    };
    (
        PatchHierarchy {
            levels: vec![l0, l1, l2],
            ratios: vec![r, r],
        },
        bc,
    )
}

/// The adjointness figure and the node counts.
#[derive(Clone, Debug)]
pub struct AdjointFigures {
    /// `|sum U.F - <u, g>_comp| / sum |U||F|`.
    pub adjoint_rel_err: f64,
    /// Nodes transferring on each level.
    pub per_level: [usize; 3],
    /// Of those, nodes with a kernel scale above 1.
    pub broadened: [usize; 3],
}

/// 600 nodes on [`hierarchy`]: a third anywhere, a third in level 1, a third in level 2,
/// with kernel widths of levels 0, 1, 2 and a non-integer leak-risk width `1.37 h_0`; random
/// forces and a random composite velocity.
pub fn adjoint_figures() -> AdjointFigures {
    let (hier, bc) = hierarchy();
    let h: Vec<[f64; 3]> = hier.levels.iter().map(|l| l.geom.dx).collect();
    let ib = LevelIb::new(hier, bc, Kernel::Ib4);
    let mut rng = Rng(0xdead_beef_cafe_f00d);
    let mut xs = Vec::new();
    let mut width = Vec::new();
    for n in 0..600 {
        // a third anywhere, a third in level 1 ([0, 0.75] x [0.125, 0.875] x z), a third in
        // the level-2 boxes D ([0, 0.25] x [0.1875, 0.4375]) and E ([0.25, 0.625] x
        // [0.4375, 0.6875]), both z in [0.25, 0.75]
        let (a, b, c) = (rng.uniform(), rng.uniform(), rng.uniform());
        let x = match n % 3 {
            0 => [a, b, c],
            1 => [0.75 * a, 0.125 + 0.75 * b, c],
            _ if n % 2 == 0 => [0.25 * a, 0.1875 + 0.25 * b, 0.25 + 0.5 * c],
            _ => [0.25 + 0.375 * a, 0.4375 + 0.25 * b, 0.25 + 0.5 * c],
        };
        let x = if n % 50 == 1 { [0.0, x[1], x[2]] } else { x };
        xs.push(x);
        width.push(match n % 5 {
            0 => h[0],
            1 | 2 => h[1],
            3 => h[2],
            _ => h[0].map(|v| 1.37 * v), // a leak-risk width, non-integer scale everywhere
        });
    }
    let place = ib.place(&xs, &width);
    let mut per_level = [0usize; 3];
    let mut broadened = [0usize; 3];
    for k in 0..xs.len() {
        let t = place.level[k] as usize;
        per_level[t] += 1;
        if place.scale[k].iter().any(|&s| s > 1.0) {
            broadened[t] += 1;
        }
    }
    let fs: Vec<[f64; 3]> = (0..xs.len())
        .map(|_| {
            [
                rng.uniform() - 0.5,
                rng.uniform() - 0.5,
                rng.uniform() - 0.5,
            ]
        })
        .collect();
    let adjoint_rel_err = adjoint_check(&ib, &place, &xs, &fs, hash01);
    AdjointFigures {
        adjoint_rel_err,
        per_level,
        broadened,
    }
}

/// Adjointness of level-aware spreading and interpolation, `|sum_k U_k . F_k - <u, g>_comp| /
/// sum_k |U_k| |F_k|`: `u` filled on the composite unknowns by `value(level, d, point)`
/// (copies made consistent by exchange, the known normal planes zeroed), averaged down,
/// interpolated; `g` spread from `fs`. For `bolus verify amr`.
pub fn adjoint_check(
    ib: &LevelIb,
    place: &Placement,
    xs: &[[f64; 3]],
    fs: &[[f64; 3]],
    mut value: impl FnMut(usize, usize, IntVect) -> f64,
) -> f64 {
    let mut u: Vec<FaceData> = ib
        .hierarchy
        .levels
        .iter()
        .map(|l| [0, 1, 2].map(|d| LevelData::new(l, Centring::Face(d), 0)))
        .collect();
    ib.for_each_unknown(|m, p, d, pt| {
        let v = value(m, d, pt);
        let a = u[m][d].patch_mut(p);
        let i = a.at(pt);
        a.data_mut()[i] = v;
    });
    for um in u.iter_mut() {
        for (d, ud) in um.iter_mut().enumerate() {
            ud.exchange();
            zero_dirichlet_planes(ud, &ib.bc, d);
        }
    }
    ib.average_down(&mut u);
    let uk = ib.interpolate(place, &u, xs);
    let g = ib.spread(place, xs, fs);
    let lhs: f64 = uk
        .iter()
        .zip(fs)
        .map(|(a, b)| a[0] * b[0] + a[1] * b[1] + a[2] * b[2])
        .sum();
    let norm: f64 = uk
        .iter()
        .zip(fs)
        .map(|(a, b)| {
            let na = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
            let nb = (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt();
            na * nb
        })
        .sum();
    (lhs - ib.composite_dot(&u, &g)).abs() / norm
}
