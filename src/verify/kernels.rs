//! `bolus verify kernels`: delta-kernel moment identities, and spreading/interpolation
//! adjointness on a level of patches with every kind of physical boundary (docs/ib.md).

use super::multigrid::random_fill;
use super::{nan_max, nan_min, Figures, Report};
use crate::fluid::{FluidBc, SideBc, UniformVelocity};
use crate::ib::{DeltaKernel, Kernel, LevelIb, Stencil1, ALL_KERNELS};
use bolus_amr::geom::Centring;
use bolus_amr::{Geometry, LevelData, PatchHierarchy, PatchLevel};
use std::sync::Arc;

/// Deterministic uniform numbers in [0, 1).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Moment sums of one kernel over random shifts.
#[derive(Clone, Debug, Default)]
pub struct Moments {
    /// `max |sum_i w_i - 1|` at scale 1 and 2.
    pub sum_err: f64,
    /// `max |sum_i (i - t) w_i|` (in units of the scaled width) at scale 1 and 2.
    pub first_moment_err: f64,
    /// `max |sum_{i even} w_i - 1/2|` (and odd), scale 1; `None` for kernels without it.
    pub even_odd_err: Option<f64>,
    pub sum_sq_min: f64,
    pub sum_sq_max: f64,
    /// The known constant sum of squares (IB_3: 1/2, IB_4: 3/8), if the kernel has one.
    pub sum_sq_exact: Option<f64>,
    /// Range of the second moment `sum (i - t)^2 w_i` (scale 1).
    pub m2_min: f64,
    pub m2_max: f64,
    /// The known constant second moment (IB_6: `K`, BSPLINE_3: 1/3), if any.
    pub m2_exact: Option<f64>,
    /// `max |sum (i - t)^3 w_i|` (scale 1); zero for IB_6 and BSPLINE_3.
    pub m3_abs_max: f64,
}

impl Moments {
    /// Worst error among the identities the kernel satisfies.
    pub fn worst(&self) -> f64 {
        let mut w = nan_max(self.sum_err, self.first_moment_err);
        if let Some(e) = self.even_odd_err {
            w = nan_max(w, e);
        }
        if let Some(c) = self.sum_sq_exact {
            w = nan_max(w, (self.sum_sq_min - c).abs());
            w = nan_max(w, (self.sum_sq_max - c).abs());
        }
        if let Some(c) = self.m2_exact {
            w = nan_max(w, (self.m2_min - c).abs());
            w = nan_max(w, (self.m2_max - c).abs());
            w = nan_max(w, self.m3_abs_max);
        }
        w
    }
}

/// The moment sums of kernel `k` over `n` random shifts.
pub fn moments(k: Kernel, n: usize) -> Moments {
    let mut rng = Lcg(42);
    let mut m = Moments {
        sum_sq_min: f64::INFINITY,
        sum_sq_max: f64::NEG_INFINITY,
        even_odd_err: matches!(k, Kernel::Ib4 | Kernel::Ib6).then_some(0.0),
        sum_sq_exact: match k {
            Kernel::Ib4 => Some(3.0 / 8.0),
            Kernel::Ib3 => Some(0.5),
            _ => None,
        },
        m2_min: f64::INFINITY,
        m2_max: f64::NEG_INFINITY,
        m2_exact: match k {
            Kernel::Ib6 => Some(59.0 / 60.0 - 29f64.sqrt() / 20.0),
            Kernel::Bspline3 => Some(1.0 / 3.0),
            _ => None,
        },
        ..Moments::default()
    };
    for _ in 0..n {
        let t = 10.0 * rng.next();
        for s in [1.0, 2.0] {
            let st = Stencil1::new(&k, t, s);
            let (mut sum, mut m1, mut even, mut sq) = (0.0, 0.0, 0.0, 0.0);
            let (mut m2, mut m3) = (0.0, 0.0);
            for (j, w) in st.weights().iter().enumerate() {
                let i = st.i0 + j as i64;
                sum += w;
                m1 += (i as f64 - t) / s * w;
                if i.rem_euclid(2) == 0 {
                    even += w;
                }
                sq += w * w;
                let r = i as f64 - t;
                m2 += r * r * w;
                m3 += r * r * r * w;
            }
            m.sum_err = nan_max(m.sum_err, (sum - 1.0).abs());
            m.first_moment_err = nan_max(m.first_moment_err, m1.abs());
            if s == 1.0 {
                if let Some(e) = m.even_odd_err.as_mut() {
                    *e = nan_max(nan_max(*e, (even - 0.5).abs()), (sum - even - 0.5).abs());
                }
                m.sum_sq_min = nan_min(m.sum_sq_min, sq);
                m.sum_sq_max = nan_max(m.sum_sq_max, sq);
                m.m2_min = nan_min(m.m2_min, m2);
                m.m2_max = nan_max(m.m2_max, m2);
                m.m3_abs_max = nan_max(m.m3_abs_max, m3.abs());
            }
        }
    }
    m
}

/// The boundary conditions of the adjointness case: x low wall, x high traction, y periodic,
/// z low prescribed velocity, z high wall.
pub fn mixed_bc() -> FluidBc {
    FluidBc {
        sides: [
            SideBc::Wall,
            SideBc::Traction {
                backflow: 1.0,
                full: true,
            },
            SideBc::Periodic,
            SideBc::Periodic,
            SideBc::Velocity(Arc::new(UniformVelocity {
                value: [0.3, -0.2, 1.0],
                ramp: 0.0,
            })),
            SideBc::Wall,
        ],
    }
}

/// The 16 x 16 x 8 level of the adjointness case (dx = dy = 1, dz = 2), as one patch
/// (`split = false`) or eight 8 x 8 x 4 patches.
pub fn mixed_level(split: bool) -> Arc<PatchLevel> {
    let bc = mixed_bc();
    let geom = Geometry::new([16, 16, 8], [0.0; 3], [16.0; 3], bc.periodic());
    let mb = if split { [8, 8, 4] } else { [16, 16, 8] };
    PatchLevel::chopped(geom, mb, 4)
}

/// Random nodes: `n_inner` anywhere, and for every side 12 within two cells of it (four of
/// them exactly on it, some also near a second side), with random forces.
pub fn random_nodes(g: &Geometry, n_inner: usize, seed: u64) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let mut rng = Lcg(seed);
    let hi = g.prob_hi();
    let mut xs = Vec::new();
    for _ in 0..n_inner {
        xs.push([0, 1, 2].map(|d| g.prob_lo[d] + rng.next() * (hi[d] - g.prob_lo[d])));
    }
    for d in 0..3 {
        for high in [false, true] {
            for j in 0..12 {
                let mut x = [0, 1, 2].map(|e| g.prob_lo[e] + rng.next() * (hi[e] - g.prob_lo[e]));
                let dist = if j < 4 {
                    0.0
                } else {
                    2.0 * g.dx[d] * rng.next()
                };
                x[d] = if high {
                    hi[d] - dist
                } else {
                    g.prob_lo[d] + dist
                };
                if j % 3 == 0 {
                    // near a second side too (an edge)
                    let e = (d + 1) % 3;
                    x[e] = g.prob_lo[e] + 1.5 * g.dx[e] * rng.next();
                }
                xs.push(x);
            }
        }
    }
    let fs = xs
        .iter()
        .map(|_| [0, 1, 2].map(|_| rng.next() - 0.5))
        .collect();
    (xs, fs)
}

/// Results of one spread/interpolate pair on random data.
pub struct Pair {
    pub u: Vec<[f64; 3]>,
    pub g: [LevelData; 3],
    pub adjoint_rel_err: f64,
    /// `max |U_n|` over nodes exactly on a wall or velocity plane, over `max |u|`.
    pub on_wall_normal: f64,
}

/// Interpolate a random face field and spread random forces with `ib` on its one level,
/// every node's kernel over `scale[d] h_d`.
pub fn pair(ib: &LevelIb, scale: [f64; 3], n_inner: usize) -> Pair {
    let level = &ib.hierarchy.levels[0];
    let g = &level.geom;
    let mut u: [LevelData; 3] =
        std::array::from_fn(|d| LevelData::new(level, Centring::Face(d), 1));
    for (d, ud) in u.iter_mut().enumerate() {
        // the same values on owned points for any patch layout: fill a one-patch copy
        let one = PatchLevel::new(g.clone(), vec![g.domain]);
        let mut f = LevelData::new(&one, Centring::Face(d), 0);
        random_fill(&mut f, 100 + d as u64);
        ud.copy_from_layout(&f);
        ud.exchange();
    }
    let (xs, fs) = random_nodes(g, n_inner, 7);
    let width = vec![std::array::from_fn(|d| scale[d] * g.dx[d]); xs.len()];
    let place = ib.place(&xs, &width);
    let mut u = vec![u];
    let uk = ib.interpolate(&place, &u, &xs);
    let u = u.swap_remove(0);
    // the spread density on the layout of `u` (the transfer's own arrays carry the kernel's
    // ghost width)
    let spread = ib.spread(&place, &xs, &fs).swap_remove(0);
    let gs: [LevelData; 3] = std::array::from_fn(|d| {
        let mut g = u[d].like();
        g.copy_from_layout(&spread[d]);
        g
    });
    let lhs: f64 = uk
        .iter()
        .zip(&fs)
        .map(|(a, b)| a[0] * b[0] + a[1] * b[1] + a[2] * b[2])
        .sum();
    let rhs: f64 = (0..3).map(|d| gs[d].dot(&u[d])).sum::<f64>() * g.cell_volume();
    let norm = |a: &[f64; 3]| (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    let denom: f64 = uk.iter().zip(&fs).map(|(a, b)| norm(a) * norm(b)).sum();
    let hi = g.prob_hi();
    let umax = u.iter().map(LevelData::max_abs).fold(0.0, nan_max);
    let mut on_wall = 0.0f64;
    for (x, uv) in xs.iter().zip(&uk) {
        for d in 0..3 {
            for (high, plane) in [(false, g.prob_lo[d]), (true, hi[d])] {
                let side = bolus_amr::Side { dir: d, high };
                let known = matches!(ib.bc.side(side), SideBc::Wall | SideBc::Velocity(_));
                if known && x[d] == plane {
                    on_wall = nan_max(on_wall, uv[d].abs() / umax);
                }
            }
        }
    }
    Pair {
        u: uk,
        g: gs,
        adjoint_rel_err: (lhs - rhs).abs() / denom,
        on_wall_normal: on_wall,
    }
}

/// `max |a - b|` of two pairs' node velocities and of their spread fields (on `a`'s layout),
/// each relative to the largest value.
pub fn pair_diff(a: &Pair, b: &Pair) -> f64 {
    let umax = a.u.iter().flatten().map(|v| v.abs()).fold(0.0, nan_max);
    let du =
        a.u.iter()
            .flatten()
            .zip(b.u.iter().flatten())
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, nan_max);
    let mut worst = du / umax;
    for d in 0..3 {
        let mut bg = a.g[d].like();
        bg.copy_from_layout(&b.g[d]);
        let gmax = a.g[d].max_abs();
        let mut diff = a.g[d].clone();
        diff.axpby(1.0, -1.0, &bg);
        worst = nan_max(worst, diff.max_abs() / gmax);
    }
    worst
}

/// `f` run on a pool of `n` threads.
fn with_threads<T: Send>(n: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .expect("thread pool")
        .install(f)
}

/// `bolus verify kernels`.
pub fn report(quick: bool) -> Report {
    let (n_shifts, n_inner) = if quick { (2000, 100) } else { (100_000, 1000) };
    let mut fig = Figures::new();
    let mut kfig = Figures::new();
    let mut text = String::from(
        "delta kernels: moments over random shifts (scale 1 and 2)\n\
         kernel              sum-1     1st mom   even/odd  sum sq [min, max]                    2nd mom [min, max]   |3rd mom|\n",
    );
    let mut max_moment = 0.0f64;
    for k in ALL_KERNELS {
        let m = moments(k, n_shifts);
        max_moment = nan_max(max_moment, m.worst());
        text += &format!(
            "{:<18} {:9.1e} {:9.1e} {:>9} [{:.15}, {:.15}] [{:.6}, {:.6}] {:.1e}\n",
            k.name(),
            m.sum_err,
            m.first_moment_err,
            m.even_odd_err.map_or("-".into(), |e| format!("{e:.1e}")),
            m.sum_sq_min,
            m.sum_sq_max,
            m.m2_min,
            m.m2_max,
            m.m3_abs_max
        );
        let mut row = Figures::new();
        row.put("half_width", k.half_width())
            .put("sum_err", m.sum_err)
            .put("first_moment_err", m.first_moment_err)
            .put("even_odd_err", m.even_odd_err)
            .put("sum_sq_min", m.sum_sq_min)
            .put("sum_sq_max", m.sum_sq_max)
            .put("sum_sq_exact", m.sum_sq_exact)
            .put("second_moment_min", m.m2_min)
            .put("second_moment_max", m.m2_max)
            .put("second_moment_exact", m.m2_exact)
            .put("third_moment_abs_max", m.m3_abs_max);
        kfig.put(k.name(), row);
    }
    text += "\nspreading/interpolation on 16x16x8 cells, dz = 2 dx, 8 patches;\n\
             x: wall | traction, y: periodic, z: velocity | wall\n\
             kernel (scale)          adjoint rel err  1 vs 8 patches  1 vs 2 threads  U_n on wall\n";
    let bc = mixed_bc();
    let split = mixed_level(true);
    let whole = mixed_level(false);
    let mut cases: Vec<(Kernel, [f64; 3])> = ALL_KERNELS.iter().map(|&k| (k, [1.0; 3])).collect();
    cases.push((Kernel::Ib4, [2.0, 1.5, 1.0]));
    let (mut adj, mut split_diff, mut thread_diff, mut on_wall) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut cfig = Vec::new();
    for (k, s) in cases {
        let ib8 = LevelIb::new(PatchHierarchy::single(split.clone()), bc.clone(), k);
        let ib1 = LevelIb::new(PatchHierarchy::single(whole.clone()), bc.clone(), k);
        let a = with_threads(2, || pair(&ib8, s, n_inner));
        let b = with_threads(1, || pair(&ib8, s, n_inner));
        let c = with_threads(2, || pair(&ib1, s, n_inner));
        let td = pair_diff(&a, &b);
        let sd = pair_diff(&a, &c);
        let e = nan_max(a.adjoint_rel_err, c.adjoint_rel_err);
        adj = nan_max(adj, e);
        split_diff = nan_max(split_diff, sd);
        thread_diff = nan_max(thread_diff, td);
        on_wall = nan_max(on_wall, a.on_wall_normal);
        text += &format!(
            "{:<16} {:<9} {:14.2e} {:15.2e} {:15.2e} {:12.2e}\n",
            k.name(),
            format!("{s:?}"),
            e,
            sd,
            td,
            a.on_wall_normal
        );
        let mut row = Figures::new();
        row.put("kernel", k.name())
            .put("scale", s)
            .put("adjoint_rel_err", e)
            .put("patch_split_max_diff", sd)
            .put("thread_max_diff", td);
        cfig.push(row);
    }
    fig.put("adjoint_rel_err", adj)
        .put("patch_split_max_diff", split_diff)
        .put("thread_max_diff", thread_diff)
        .put("max_moment_err", max_moment)
        .put("wall_normal_velocity_rel", on_wall)
        .put("kernels", kfig)
        .put("cases", cfig);
    let pass = adj <= 1e-12
        && thread_diff == 0.0
        && split_diff <= 1e-14
        && max_moment <= 1e-12
        && on_wall <= 1e-14;
    text += "\nlimits: adjoint <= 1e-12, 1 vs 8 patches <= 1e-14 (relative), threads == 0, \
             moments <= 1e-12, U_n on a wall <= 1e-14 max|u|\n";
    Report::new("kernels", pass, fig, text)
}
