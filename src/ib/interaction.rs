//! Interaction levels: the level whose cell size each node talks to the fluid at (docs/ib.md,
//! "Interaction level").
//!
//! With `h_l[d]` the cell size of level `l` (coarsest 0) and `s_d` the node spacing
//! ([`crate::ib::spacing`]), `ok(l, f)` means `h_l[d] >= f s_d` in every direction `d` that
//! some level up to `l` refines (cells at least `f` node spacings wide); a direction with
//! `h_l[d] = h_0[d]` passes, since it is no finer than on level 0 (a 2x2x1 hierarchy over a
//! tube whose axial node spacing is half the axial cell size). Since `h_l` shrinks with `l`,
//! `ok` holds on `0..=L*(f)` for some `L*(f)`.
//!
//! 1. Raw level (hysteresis, relative to the previous assignment `P`; none: `L*(2)`):
//!    - `!ok(P, 1.8)`: coarser, to `L*(2)` (level 0 if none);
//!    - else `ok(P + 1, 2.2)`: finer, to `L*(2.2)`;
//!    - else `P`.
//! 2. Leak risk: `h_0[d] < 2 s_d` in some direction (level 0 fails strictly, whatever the
//!    raw level). The kernel scale is `sigma_d = max(1, 2 s_d / h_0[d])`, above 1 only in the
//!    failing directions, which are level 0's or unrefined ones (a refined direction that
//!    passes on level `L > 0` passes on 0); otherwise `sigma = 1`.
//! 3. Uniformity along a layer: node `k` takes the coarsest raw level among the nodes `j` of
//!    its group (`groups[j] == groups[k]`, `k` included) whose kernel support reaches it,
//!    `|X_j,d - X_k,d| < w h_{L_j}[d] sigma_j,d` in every `d` (`w` the kernel's half-width,
//!    minimum image), one pass over the raw levels (not iterated). So the two nodes of any
//!    element shorter than the coarser support half-width spread with the same kernel.
//!
//! The node's kernel width is then `ell_d = h_L[d] sigma_d` (length units): the transfer
//! spreads it over `ell_d / h_T[d]` cells of whatever level `T` it lands on.

use super::kernel::{DeltaKernel, Kernel};
use rayon::prelude::*;
use std::collections::HashMap;

/// The thresholds, in cell sizes per node spacing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LevelRule {
    /// Nominal `h >= nominal s` (2).
    pub nominal: f64,
    /// Move finer only when the finer level has `h >= finer s` (2.2).
    pub finer: f64,
    /// Move coarser only when the current level has `h < coarser s` (1.8).
    pub coarser: f64,
}

impl Default for LevelRule {
    fn default() -> Self {
        LevelRule {
            nominal: 2.0,
            finer: 2.2,
            coarser: 1.8,
        }
    }
}

/// Per-node interaction data, for the transfer and the output.
#[derive(Clone, Debug, PartialEq)]
pub struct Interaction {
    /// Interaction level (after the uniformity rule).
    pub level: Vec<u8>,
    /// Leak risk: even level 0 has `h_0[d] < 2 s_d` in some `d`.
    pub leak: Vec<bool>,
    /// Kernel width `ell_d = h_level[d] sigma_d` (length units).
    pub width: Vec<[f64; 3]>,
}

fn ok(h: &[f64; 3], s: &[f64; 3], f: f64) -> bool {
    (0..3).all(|d| h[d] >= f * s[d])
}

/// `ok` on level `l` of `h`, where a direction that no level up to `l` refines (`h_l[d] =
/// h_0[d]`) always passes: the criterion guards against cells finer than the node spacing,
/// and such a direction is no finer than on level 0 (whose failure is the leak flag). A
/// 2x2x1 hierarchy over a tube whose axial node spacing is at half the axial cell size is
/// the case: without it no node could ever leave level 0.
fn level_ok(h: &[[f64; 3]], l: usize, s: &[f64; 3], f: f64) -> bool {
    (0..3).all(|d| h[l][d] >= f * s[d] || h[l][d] == h[0][d])
}

/// `L*(f)`: the finest level with `ok(l, f)`, or `None`.
fn finest_ok(h: &[[f64; 3]], s: &[f64; 3], f: f64) -> Option<usize> {
    (0..h.len()).rev().find(|&l| level_ok(h, l, s, f))
}

/// Leak risk of a node of spacing `s` on cells `h` (step 2 of the module docs): cells
/// narrower than `rule.nominal` node spacings in some direction, so fluid passes between the
/// nodes.
pub fn leak_risk(h: &[f64; 3], s: &[f64; 3], rule: &LevelRule) -> bool {
    !ok(h, s, rule.nominal)
}

/// Steps 1 and 2 of the module docs for one node: `(raw level, leak)`.
pub fn raw_level(h: &[[f64; 3]], s: &[f64; 3], prev: Option<u8>, rule: &LevelRule) -> (u8, bool) {
    assert!(!h.is_empty(), "no levels");
    let nominal = finest_ok(h, s, rule.nominal);
    let level = match prev.map(|p| (p as usize).min(h.len() - 1)) {
        None => nominal.unwrap_or(0),
        Some(p) if !level_ok(h, p, s, rule.coarser) => nominal.unwrap_or(0),
        Some(p) if p + 1 < h.len() && level_ok(h, p + 1, s, rule.finer) => {
            finest_ok(h, s, rule.finer).unwrap_or(p)
        }
        Some(p) => p,
    };
    (level as u8, leak_risk(&h[0], s, rule))
}

/// Where the nodes are, for the uniformity rule.
#[derive(Clone, Copy, Debug)]
pub struct Layers<'a> {
    /// Node positions (length units).
    pub x: &'a [[f64; 3]],
    /// Periods of the structure (minimum image), as `Structure::period`.
    pub period: &'a [Option<f64>; 3],
    /// Uniformity group of each node (e.g. [`crate::ib::spacing::surface_groups`]).
    pub groups: &'a [u32],
}

/// The interaction of every node (module docs): spacings `s`, cell sizes `h` per level,
/// previous levels `prev` (hysteresis; `None` at the first assignment), node layout
/// `layers`, kernel `kernel`.
pub fn interaction_levels(
    s: &[[f64; 3]],
    h: &[[f64; 3]],
    prev: Option<&[u8]>,
    layers: Layers<'_>,
    kernel: Kernel,
    rule: &LevelRule,
) -> Interaction {
    let Layers { x, period, groups } = layers;
    let n = s.len();
    assert!(
        x.len() == n && groups.len() == n,
        "one position and group per node"
    );
    if let Some(p) = prev {
        assert_eq!(p.len(), n, "one previous level per node");
    }
    let w = kernel.half_width();
    let raw: Vec<(u8, bool)> = (0..n)
        .into_par_iter()
        .map(|k| raw_level(h, &s[k], prev.map(|p| p[k]), rule))
        .collect();
    let sigma = |k: usize| -> [f64; 3] {
        if raw[k].1 {
            std::array::from_fn(|d| (2.0 * s[k][d] / h[0][d]).max(1.0))
        } else {
            [1.0; 3]
        }
    };
    let reach: Vec<[f64; 3]> = (0..n)
        .map(|k| {
            let sg = sigma(k);
            std::array::from_fn(|d| w * h[raw[k].0 as usize][d] * sg[d])
        })
        .collect();
    // spatial hash of the nodes, bins at least the largest reach wide (periodic directions:
    // a whole number of bins per period)
    let big: [f64; 3] =
        std::array::from_fn(|d| reach.iter().map(|r| r[d]).fold(f64::MIN_POSITIVE, f64::max));
    let nbins: [Option<i64>; 3] =
        std::array::from_fn(|d| period[d].map(|p| ((p / big[d]).floor() as i64).max(1)));
    let bin_w: [f64; 3] = std::array::from_fn(|d| match (period[d], nbins[d]) {
        (Some(p), Some(nb)) => p / nb as f64,
        _ => big[d],
    });
    let bin_of = |y: [f64; 3]| -> [i64; 3] {
        std::array::from_fn(|d| {
            let b = (y[d] / bin_w[d]).floor() as i64;
            nbins[d].map_or(b, |nb| b.rem_euclid(nb))
        })
    };
    let mut bins: HashMap<(u32, [i64; 3]), Vec<usize>> = HashMap::new();
    for k in 0..n {
        bins.entry((groups[k], bin_of(x[k]))).or_default().push(k);
    }
    let offsets = |d: usize| -> Vec<i64> {
        match nbins[d] {
            Some(nb) if nb < 3 => (0..nb).collect(),
            _ => vec![-1, 0, 1],
        }
    };
    let (ox, oy, oz) = (offsets(0), offsets(1), offsets(2));
    let level: Vec<u8> = (0..n)
        .into_par_iter()
        .map(|k| {
            let b = bin_of(x[k]);
            let mut lv = raw[k].0;
            for &i in &ox {
                for &j in &oy {
                    for &l in &oz {
                        let off = [i, j, l];
                        let nb: [i64; 3] = std::array::from_fn(|d| match nbins[d] {
                            Some(m) if m < 3 => off[d],
                            Some(m) => (b[d] + off[d]).rem_euclid(m),
                            None => b[d] + off[d],
                        });
                        let Some(list) = bins.get(&(groups[k], nb)) else {
                            continue;
                        };
                        for &jn in list {
                            if raw[jn].0 >= lv {
                                continue;
                            }
                            let y = crate::fiber::image_near(x[k], x[jn], period);
                            if (0..3).all(|d| (y[d] - x[k][d]).abs() < reach[jn][d]) {
                                lv = raw[jn].0;
                            }
                        }
                    }
                }
            }
            lv
        })
        .collect();
    let width = (0..n)
        .map(|k| {
            let sg = sigma(k);
            std::array::from_fn(|d| h[level[k] as usize][d] * sg[d])
        })
        .collect();
    Interaction {
        level,
        leak: raw.iter().map(|r| r.1).collect(),
        width,
    }
}
