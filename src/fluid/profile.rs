//! Spatial patterns and time schedules of prescribed boundary velocities that need more than a
//! point formula: the paraboloid inflow of the tube-dilation problem (Kou et al. 2015,
//! section 3: `u.n = -u0 f(t) (1 - x^2 - y^2)` on the top face) with face averages that are
//! exact over every face cell, and the time factors `f(t)` a face can carry.

use crate::analytic::quadrature::gauss_legendre;
use std::f64::consts::PI;

/// The time factor `f(t)` multiplying a face's prescribed velocity.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Schedule {
    /// `f = 1`.
    #[default]
    Constant,
    /// Smooth start over `T` (time units): `f = (1 - cos(pi t / T)) / 2` for `0 < t < T`, 0
    /// before, 1 after.
    Ramp(f64),
    /// Smooth stop over `tau` (time units): `f = (1 + cos(pi t / tau)) / 2` for `0 <= t < tau`,
    /// 0 after. Decreasing from 1, it vanishes with zero slope at `tau` (the paper's inflation
    /// `f(t)` of the dilation problem, which the paper does not state; this is our choice).
    CosineDecay(f64),
}

impl Schedule {
    /// `f(t)` (dimensionless).
    pub fn factor(&self, t: f64) -> f64 {
        match *self {
            Schedule::Constant => 1.0,
            Schedule::Ramp(ramp) => {
                if t <= 0.0 {
                    0.0
                } else if t >= ramp {
                    1.0
                } else {
                    0.5 * (1.0 - (PI * t / ramp).cos())
                }
            }
            Schedule::CosineDecay(tau) => {
                if t <= 0.0 {
                    1.0
                } else if t >= tau {
                    0.0
                } else {
                    0.5 * (1.0 + (PI * t / tau).cos())
                }
            }
        }
    }

    /// `integral_0^t f(s) ds` (time units): the factor by which a face's flux per unit
    /// velocity scale integrates to an injected volume. `CosineDecay(tau)` gives `tau / 2`
    /// for `t >= tau`.
    pub fn integral(&self, t: f64) -> f64 {
        let t = t.max(0.0);
        match *self {
            Schedule::Constant => t,
            Schedule::Ramp(ramp) => {
                let s = t.min(ramp);
                0.5 * (s - ramp / PI * (PI * s / ramp).sin()) + (t - s)
            }
            Schedule::CosineDecay(tau) => {
                let s = t.min(tau);
                0.5 * (s + tau / PI * (PI * s / tau).sin())
            }
        }
    }
}

/// The paraboloid `q(s, r) = 1 - (s^2 + r^2) / R^2` inside the disk `s^2 + r^2 <= R^2` of radius
/// `R` about the origin, 0 outside (dimensionless; a face scales it by its peak velocity).
pub fn paraboloid(s: f64, r: f64, radius: f64) -> f64 {
    (1.0 - (s * s + r * r) / (radius * radius)).max(0.0)
}

/// `integral over ([lo0, hi0] x [lo1, hi1]) ∩ disk of q(s, r) ds dr` for the [`paraboloid`] of
/// radius `R` (coordinates relative to the disk's centre; area units).
///
/// Exact up to round-off: the inner integral over `r` is done in closed form,
/// `G(s) = (1 - s^2/R^2)(b - a) - (b^3 - a^3) / (3 R^2)` with `[a, b] = [lo1, hi1] ∩
/// [-c(s), c(s)]`, `c = sqrt(R^2 - s^2)`; the outer interval is cut where `c(s)` crosses
/// `|lo1|` or `|hi1|`, so that on each piece `a` and `b` are each a constant or `±c`; with
/// `s = R sin(theta)` each piece's integrand `G(s) R cos(theta)` is a trigonometric
/// polynomial of degree <= 4, integrated by 16-point Gauss–Legendre in `theta` (error far
/// below round-off). The whole disk gives `pi R^2 / 2`.
pub fn paraboloid_integral(lo: [f64; 2], hi: [f64; 2], radius: f64) -> f64 {
    let r = radius;
    let (sa, sb) = (lo[0].max(-r), hi[0].min(r));
    if !(sb > sa && hi[1] > lo[1] && r > 0.0) {
        return 0.0;
    }
    let mut cuts = vec![sa, sb];
    for y in [lo[1], hi[1]] {
        if y.abs() < r {
            let c = (r * r - y * y).sqrt();
            cuts.extend([-c, c].into_iter().filter(|&c| c > sa && c < sb));
        }
    }
    cuts.sort_by(f64::total_cmp);
    let (x, w) = gauss_legendre::<16>();
    let r2 = r * r;
    let mut total = 0.0;
    for piece in cuts.windows(2) {
        let th = [piece[0], piece[1]].map(|s| (s / r).clamp(-1.0, 1.0).asin());
        let (mid, half) = (0.5 * (th[0] + th[1]), 0.5 * (th[1] - th[0]));
        if half <= 0.0 {
            continue;
        }
        let mut sum = 0.0;
        for (xi, wi) in x.iter().zip(&w) {
            let theta = mid + half * xi;
            let (sn, cs) = theta.sin_cos();
            let (s, c) = (r * sn, r * cs);
            let (a, b) = (lo[1].max(-c), hi[1].min(c));
            if b > a {
                let g = (1.0 - s * s / r2) * (b - a) - (b * b * b - a * a * a) / (3.0 * r2);
                sum += wi * g * c;
            }
        }
        total += half * sum;
    }
    total
}

/// Average of the [`paraboloid`] over the rectangle `[lo, hi]` (dimensionless): the
/// [`paraboloid_integral`] over its area, or the point/segment value by Gauss–Legendre when
/// the rectangle is degenerate.
pub fn paraboloid_average(lo: [f64; 2], hi: [f64; 2], radius: f64) -> f64 {
    let area = (hi[0] - lo[0]) * (hi[1] - lo[1]);
    if area > 0.0 {
        paraboloid_integral(lo, hi, radius) / area
    } else {
        use crate::analytic::quadrature::{gauss_average_2d_with, Rect};
        gauss_average_2d_with::<16>(|p| paraboloid(p[0], p[1], radius), Rect::new(lo, hi))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_whole_disk_and_cut_cells_integrate_exactly() {
        let r = 0.7;
        let disk = PI * r * r / 2.0;
        let whole = paraboloid_integral([-1.0, -2.0], [3.0, 1.0], r);
        assert!((whole - disk).abs() <= 1e-14 * disk, "{whole} vs {disk}");
        // a quarter disk: the rectangle's corner at the centre
        let q = paraboloid_integral([0.0, 0.0], [1.0, 1.0], r);
        assert!((q - disk / 4.0).abs() <= 1e-14 * disk, "{q}");
        // a strip |r| <= y0 through the centre: the integral of q over |s| <= c(r) is
        // (4/3) c^3 / R^2, and int_0^y c^3 dt = y (5 R^2 - 2 y^2) c(y) / 8 + 3 R^4 asin(y/R) / 8
        let y0 = 0.3;
        let strip = paraboloid_integral([-5.0, -y0], [5.0, y0], r);
        let f = |y: f64| {
            let (r2, c) = (r * r, (r * r - y * y).sqrt());
            (4.0 / 3.0) / r2
                * (y * (5.0 * r2 - 2.0 * y * y) * c / 8.0 + 3.0 * r2 * r2 / 8.0 * (y / r).asin())
        };
        let want = 2.0 * f(y0);
        assert!((strip - want).abs() <= 1e-14 * want, "{strip} vs {want}");
        // outside the disk: nothing
        assert_eq!(paraboloid_integral([0.8, 0.0], [1.0, 1.0], r), 0.0);
    }

    #[test]
    fn many_cells_sum_to_the_disk_and_match_brute_force() {
        // 13 x 11 cells of an off-centre face: every kind of cut
        let r = 0.55;
        let (n0, n1) = (13, 11);
        let (lo, hi) = ([-0.63, -0.71], [0.77, 0.6]);
        let h = [(hi[0] - lo[0]) / n0 as f64, (hi[1] - lo[1]) / n1 as f64];
        let mut sum = 0.0;
        let mut worst: f64 = 0.0;
        for i in 0..n0 {
            for j in 0..n1 {
                let a = [lo[0] + i as f64 * h[0], lo[1] + j as f64 * h[1]];
                let b = [a[0] + h[0], a[1] + h[1]];
                let v = paraboloid_integral(a, b, r);
                sum += v;
                if (i + j) % 7 == 0 {
                    // midpoint rule on 400^2 points: O(h^2 / 400^2) plus the cut edge
                    let m = 400;
                    let mut bf = 0.0;
                    for p in 0..m {
                        for q in 0..m {
                            let s = a[0] + (p as f64 + 0.5) * h[0] / m as f64;
                            let t = a[1] + (q as f64 + 0.5) * h[1] / m as f64;
                            bf += paraboloid(s, t, r);
                        }
                    }
                    bf *= h[0] * h[1] / (m * m) as f64;
                    worst = worst.max((bf - v).abs() / (h[0] * h[1]));
                }
            }
        }
        let disk = PI * r * r / 2.0;
        assert!((sum - disk).abs() <= 1e-13 * disk, "{sum} vs {disk}");
        assert!(worst < 1e-5, "brute force differs by {worst}");
    }

    #[test]
    fn schedules() {
        let d = Schedule::CosineDecay(2.0);
        assert_eq!(d.factor(0.0), 1.0);
        assert!((d.factor(1.0) - 0.5).abs() < 1e-15);
        assert_eq!(d.factor(2.0), 0.0);
        assert_eq!(d.factor(5.0), 0.0);
        // zero slope at tau
        let slope = (d.factor(2.0 - 1e-6) - d.factor(2.0)) / 1e-6;
        assert!(slope.abs() < 1e-5, "{slope}");
        assert!((d.integral(3.0) - 1.0).abs() < 1e-15);
        let ramp = Schedule::Ramp(0.5);
        assert_eq!(ramp.factor(0.0), 0.0);
        assert!((ramp.factor(0.25) - 0.5).abs() < 1e-15);
        assert_eq!(ramp.factor(1.0), 1.0);
        assert!((ramp.integral(1.0) - 0.75).abs() < 1e-15);
        assert_eq!(Schedule::Constant.factor(7.0), 1.0);
        // integrals against the trapezoid rule
        for s in [d, ramp] {
            let n = 20000;
            let t = 1.3;
            let trap: f64 = (0..n)
                .map(|k| {
                    let (a, b) = (k as f64 * t / n as f64, (k + 1) as f64 * t / n as f64);
                    0.5 * (s.factor(a) + s.factor(b)) * (b - a)
                })
                .sum();
            assert!((trap - s.integral(t)).abs() < 1e-8, "{s:?}");
        }
    }
}
