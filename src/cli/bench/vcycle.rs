//! The V-cycle cases of `bolus bench`: one V(2,2)-cycle of the pressure Poisson, and its split.

use super::min_med;
use bolus_amr::mg::{BcKind, HelmholtzOp, LevelOp, MgParams, Multigrid};
use bolus_amr::{Centring, Geometry, LevelData, PatchLevel};
use std::time::Instant;

/// Bytes per fine cell a V(2,2)-cycle must move if every pass streams its arrays once (8-byte
/// values): 8 half-sweeps reading `u, f` and writing `u` (24 each: red-black rows interleave,
/// so each half-sweep touches all of `u`), the residual (read `u, f`, write `r`: 24), the
/// restriction (read `r`: 8), the prolongation (read and write `u`: 16) and the convergence
/// check (a residual and its max-norm: 32) = 272 on the finest level, times 8/7 for the coarser
/// levels. Ghost traffic is left out. At the triad bandwidth this is the memory-bound floor.
pub const VCYCLE_BYTES_PER_CELL: f64 = 272.0 * 8.0 / 7.0;

/// The pressure Poisson of the fluid: cell-centred, `a = 0, b = 1`, Neumann walls, patches of
/// 32^3 on the cube `[-1, 1]^3`, with a rough zero-mean right side.
fn poisson(n: i64) -> (Multigrid<HelmholtzOp>, LevelData) {
    let geom = Geometry::new([n; 3], [-1.0; 3], [1.0; 3], [false; 3]);
    let level = PatchLevel::chopped(geom, [32; 3], 4);
    let op = HelmholtzOp::new(level, Centring::Cell, 0.0, 1.0, [BcKind::Neumann; 6]);
    let mg = Multigrid::new(op, MgParams::default());
    let mut f = mg.op().new_data();
    let mut s = 12345u64;
    for a in f.arrays_mut() {
        for v in a.data_mut() {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            *v = ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5;
        }
    }
    (mg, f)
}

/// ns per cell per V-cycle, timed over `solve_cycles(x, f, 4)` (so including the residual
/// max-norm after each cycle that a solver checks convergence with): (min, median, levels).
pub(super) fn vcycle(n: i64, quick: bool) -> (f64, f64, usize) {
    let (mut mg, f) = poisson(n);
    let mut x = mg.op().new_data();
    let cells = (n * n * n) as f64;
    let per = 4;
    let samples = match (quick, n >= 128) {
        (true, _) => 5,
        (false, true) => 8,
        (false, false) => 15,
    };
    mg.solve_cycles(&mut x, &f, 2); // warm-up
    let mut v = Vec::new();
    for _ in 0..samples {
        x.set_val(0.0);
        let t0 = Instant::now();
        mg.solve_cycles(&mut x, &f, per);
        v.push(t0.elapsed().as_secs_f64() * 1e9 / cells / per as f64);
    }
    let (lo, med) = min_med(v);
    (lo, med, mg.num_levels())
}

/// Time of the pieces of a V(2,2)-cycle on the finest level, in ns per fine cell per cycle:
/// 8 half-sweeps (each with a ghost fill), one residual (with a fill), one restriction and one
/// prolongation (with the coarse level's fill); `ghost_fill_x9` is the part of the 9 fine-level
/// fills; `coarser_levels` the rest of the cycle (the coarser levels and the bottom solve);
/// `check` the convergence check (a residual with its fill, and its max-norm).
pub(super) fn vcycle_split(n: i64, quick: bool) -> Vec<(&'static str, f64)> {
    let (mut mg, f) = poisson(n);
    let cells = (n * n * n) as f64;
    let reps = if quick { 3 } else { 5 };
    let time = |g: &mut dyn FnMut()| {
        g();
        let mut v = Vec::new();
        for _ in 0..reps {
            let t0 = Instant::now();
            g();
            v.push(t0.elapsed().as_secs_f64() * 1e9 / cells);
        }
        min_med(v).0
    };
    let mut u = mg.op().new_data();
    let mut r = mg.op().new_data();
    let ops = &mg.ops;
    let (op, cop) = (&ops[0], &ops[1]);
    let mut cf = cop.new_data();
    let smooth = time(&mut || op.smooth(&mut u, &f, 4));
    let fill = time(&mut || op.fill_ghosts(&mut u));
    let resid = time(&mut || op.residual(&mut u, &f, &mut r));
    let restrict = time(&mut || op.restrict(cop, &mut r, &mut cf));
    let prolong = time(&mut || op.prolong_add(cop, &mut cf, &mut u));
    let check = time(&mut || {
        op.residual(&mut u, &f, &mut r);
        std::hint::black_box(op.norm_inf(&r));
    });
    let mut x = mg.op().new_data();
    let total = time(&mut || {
        mg.solve_cycles(&mut x, &f, 4);
    }) / 4.0;
    // the fine level's fills: one before each of the 8 half-sweeps and one in the residual
    // (restriction of cell data needs none; the prolongation fills the coarse level)
    let fills = 9.0 * fill;
    let fine = smooth + resid + restrict + prolong;
    vec![
        ("smooth_4_sweeps", smooth - 8.0 * fill),
        ("residual", resid - fill),
        ("restrict", restrict),
        ("prolong", prolong),
        ("ghost_fill_x9", fills),
        ("coarser_levels", (total - fine - check).max(0.0)),
        ("check", check),
        ("cycle", total),
    ]
}
