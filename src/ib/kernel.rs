//! Regularised delta kernels (the 1-D weight functions of docs/ib.md) and their fixed-size
//! 1-D stencils.

/// Largest number of lattice points a 1-D stencil may hold (`ceil(2 w s) <= MAX_STENCIL`).
pub const MAX_STENCIL: usize = 32;

/// A 1-D immersed-boundary weight function `phi(r)`, `r` in grid units, zero for
/// `|r| >= half_width()`. The 3-D delta is the tensor product
/// `phi(x / (s_x h_x)) phi(y / (s_y h_y)) phi(z / (s_z h_z)) / (s_x h_x s_y h_y s_z h_z)`.
pub trait DeltaKernel: Send + Sync {
    /// The kernel's name as in IBAMR input files (`IB_4`, ...).
    fn name(&self) -> &'static str;
    /// Support half-width in grid units.
    fn half_width(&self) -> f64;
    /// The weight function.
    fn phi(&self, r: f64) -> f64;
}

/// The kernels bolus knows, by their IBAMR names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Kernel {
    /// Peskin's 4-point kernel (the default).
    #[default]
    Ib4,
    /// Roma–Peskin 3-point kernel.
    Ib3,
    /// Bao–Kaiser–Kaye–Peskin 6-point kernel (C^3, `K = 59/60 - sqrt(29)/20`).
    Ib6,
    /// Hat function.
    PiecewiseLinear,
    /// Cubic B-spline.
    Bspline3,
}

/// All kernels, in the order the verification reports them.
pub const ALL_KERNELS: [Kernel; 5] = [
    Kernel::Ib4,
    Kernel::Ib3,
    Kernel::Ib6,
    Kernel::PiecewiseLinear,
    Kernel::Bspline3,
];

impl Kernel {
    /// The kernel of an IBAMR name (`IB_4`, `IB_3`, `IB_6`, `PIECEWISE_LINEAR`, `BSPLINE_3`).
    pub fn from_name(name: &str) -> Result<Kernel, UnknownKernel> {
        ALL_KERNELS
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| UnknownKernel(name.to_string()))
    }
}

/// A kernel name that is none of IBAMR's.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("unknown delta kernel '{0}'; known: IB_4, IB_3, IB_6, PIECEWISE_LINEAR, BSPLINE_3")]
pub struct UnknownKernel(pub String);

/// `K` of the new 6-point kernel: the smallest value keeping it non-negative, which also makes
/// it three times continuously differentiable.
fn ib6_k() -> f64 {
    59.0 / 60.0 - 29f64.sqrt() / 20.0
}

/// The six weights of the 6-point kernel at `r in (0, 1]`: `phi(r - 3), ..., phi(r + 2)`.
fn ib6_weights(r: f64) -> [f64; 6] {
    let k = ib6_k();
    let r2 = r * r;
    let r3 = r2 * r;
    let alpha = 28.0;
    let beta = 9.0 / 4.0 - 1.5 * (k + r2) + (22.0 / 3.0 - 7.0 * k) * r - 7.0 / 3.0 * r3;
    let gamma = 0.25
        * ((161.0 / 36.0 - 59.0 / 6.0 * k + 5.0 * k * k) * 0.5 * r2
            + (-109.0 / 24.0 + 5.0 * k) / 3.0 * r2 * r2
            + 5.0 / 18.0 * r3 * r3);
    let disc = (beta * beta - 4.0 * alpha * gamma).max(0.0);
    let pm3 = (-beta + (1.5 - k).signum() * disc.sqrt()) / (2.0 * alpha);
    let pm2 = -3.0 * pm3 - 1.0 / 16.0 + (k + r2) / 8.0 + (3.0 * k - 1.0) * r / 12.0 + r3 / 12.0;
    let pm1 = 2.0 * pm3 + 0.25 + (4.0 - 3.0 * k) * r / 6.0 - r3 / 6.0;
    let p0 = 2.0 * pm3 + 5.0 / 8.0 - (k + r2) / 4.0;
    let pp1 = -3.0 * pm3 + 0.25 - (4.0 - 3.0 * k) * r / 6.0 + r3 / 6.0;
    let pp2 = pm3 - 1.0 / 16.0 + (k + r2) / 8.0 - (3.0 * k - 1.0) * r / 12.0 - r3 / 12.0;
    [pm3, pm2, pm1, p0, pp1, pp2]
}

impl DeltaKernel for Kernel {
    fn name(&self) -> &'static str {
        match self {
            Kernel::Ib4 => "IB_4",
            Kernel::Ib3 => "IB_3",
            Kernel::Ib6 => "IB_6",
            Kernel::PiecewiseLinear => "PIECEWISE_LINEAR",
            Kernel::Bspline3 => "BSPLINE_3",
        }
    }
    fn half_width(&self) -> f64 {
        match self {
            Kernel::Ib4 | Kernel::Bspline3 => 2.0,
            Kernel::Ib3 => 1.5,
            Kernel::Ib6 => 3.0,
            Kernel::PiecewiseLinear => 1.0,
        }
    }
    fn phi(&self, r: f64) -> f64 {
        let a = r.abs();
        match self {
            Kernel::PiecewiseLinear => (1.0 - a).max(0.0),
            Kernel::Ib3 => {
                if a < 0.5 {
                    (1.0 + (1.0 - 3.0 * a * a).sqrt()) / 3.0
                } else if a < 1.5 {
                    let b = 1.0 - a;
                    (5.0 - 3.0 * a - (1.0 - 3.0 * b * b).max(0.0).sqrt()) / 6.0
                } else {
                    0.0
                }
            }
            Kernel::Ib4 => {
                if a < 1.0 {
                    (3.0 - 2.0 * a + (1.0 + 4.0 * a - 4.0 * a * a).sqrt()) / 8.0
                } else if a < 2.0 {
                    (5.0 - 2.0 * a - (-7.0 + 12.0 * a - 4.0 * a * a).max(0.0).sqrt()) / 8.0
                } else {
                    0.0
                }
            }
            Kernel::Bspline3 => {
                if a < 1.0 {
                    2.0 / 3.0 - a * a + 0.5 * a * a * a
                } else if a < 2.0 {
                    let b = 2.0 - a;
                    b * b * b / 6.0
                } else {
                    0.0
                }
            }
            Kernel::Ib6 => {
                if a >= 3.0 {
                    return 0.0;
                }
                // a in (j, j + 1]: a = (a - j) + j, weight of offset j from the r-in-(0,1] table
                // phi(r + m) for m = -3..=2 (evaluated at the even-symmetric |r|)
                if a == 0.0 {
                    return ib6_weights(1.0)[2];
                }
                let j = a.ceil() - 1.0; // a in (j, j + 1]
                let r = a - j; // in (0, 1]
                               // phi(a) = phi(r + j): index m = j in the table [m = -3..=2] is 3 + j
                ib6_weights(r)[3 + j as usize]
            }
        }
    }
}

/// A 1-D stencil: weights `w[m]` at lattice points `i0 + m`, `m < n`, for a point at continuous
/// index `t`: `w[m] = phi((i0 + m - t) / s) / s`.
#[derive(Clone, Copy, Debug)]
pub struct Stencil1 {
    pub i0: i64,
    pub n: usize,
    pub w: [f64; MAX_STENCIL],
}

impl Stencil1 {
    /// The first point `i0` and the count `n` of the lattice points with `|i - t| < w s`.
    #[inline]
    pub fn span(k: &impl DeltaKernel, t: f64, s: f64) -> (i64, usize) {
        let reach = k.half_width() * s;
        let i0 = (t - reach).floor() as i64 + 1;
        let last = (t + reach).ceil() as i64 - 1;
        (i0, (last - i0 + 1).max(0) as usize)
    }
    /// The lattice points with `|i - t| < w s` and their weights.
    #[inline]
    pub fn new(k: &impl DeltaKernel, t: f64, s: f64) -> Stencil1 {
        let (i0, n) = Stencil1::span(k, t, s);
        assert!(
            n <= MAX_STENCIL,
            "kernel stencil {n} > {MAX_STENCIL} points"
        );
        let mut w = [0.0; MAX_STENCIL];
        for (m, wm) in w.iter_mut().enumerate().take(n) {
            *wm = k.phi(((i0 + m as i64) as f64 - t) / s) / s;
        }
        Stencil1 { i0, n, w }
    }
    /// The active weights.
    #[inline]
    pub fn weights(&self) -> &[f64] {
        &self.w[..self.n]
    }
}

/// The four `IB_4` weights at scale 1 of a point at continuous index `t`, with one square root
/// (the two branches of `phi` share it): with `i = floor(t)`, `r = t - i` in `[0, 1)` and
/// `q = sqrt(1 + 4r - 4r^2)`,
///
/// ```text
/// phi(i - 1 - t) = (3 - 2r - q)/8     phi(i - t)     = (3 - 2r + q)/8
/// phi(i + 1 - t) = (1 + 2r + q)/8     phi(i + 2 - t) = (1 + 2r - q)/8
/// ```
///
/// Returns `(i - 1, w)`: the same points as [`Stencil1::new`] (which drops the last, zero,
/// weight when `t` is an integer), the weights equal to `phi`'s to round-off.
#[inline(always)]
pub fn ib4_weights(t: f64) -> (i64, [f64; 4]) {
    let i = super::floor_i64(t);
    let r = t - i as f64;
    let q = (1.0 + 4.0 * r * (1.0 - r)).sqrt();
    let a = 3.0 - 2.0 * r;
    let b = 1.0 + 2.0 * r;
    (
        i - 1,
        [
            0.125 * (a - q),
            0.125 * (a + q),
            0.125 * (b + q),
            0.125 * (b - q),
        ],
    )
}

/// Ghost width a level's arrays need for kernel `k` with scale `s` (docs/ib.md): the largest
/// of the [`support_reach`]es.
pub fn ghost_width(k: &impl DeltaKernel, s: [f64; 3]) -> i64 {
    s.iter().map(|&s| support_reach(k, s)).max().unwrap_or(1)
}

/// `ceil(w s) + 1` cells (`w` the half width of `k`, `s` its scale in one direction): a
/// node's support cells in that direction lie within this many cells of the node's cell, with
/// one cell to spare (`ceil(w s)` is sharp; `level_aware` tests it).
pub fn support_reach(k: &impl DeltaKernel, s: f64) -> i64 {
    (k.half_width() * s).ceil() as i64 + 1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for k in ALL_KERNELS {
            assert_eq!(Kernel::from_name(k.name()).unwrap(), k);
        }
        assert!(Kernel::from_name("IB_5").is_err());
    }

    #[test]
    fn ib4_closed_form_is_phi() {
        let k = Kernel::Ib4;
        let mut st = 0x2545f4914f6cdd1du64;
        for n in 0..10_000 {
            let t = if n < 8 {
                [0.0, 1.0, -3.0, 7.5, 0.25, -0.5, 41.0, 1e-17][n]
            } else {
                st ^= st << 13;
                st ^= st >> 7;
                st ^= st << 17;
                (st >> 11) as f64 / (1u64 << 53) as f64 * 100.0 - 50.0
            };
            let (i0, w) = ib4_weights(t);
            let old = Stencil1::new(&k, t, 1.0);
            assert_eq!(i0, old.i0, "t {t}");
            for (m, wm) in w.iter().enumerate() {
                let p = k.phi((i0 + m as i64) as f64 - t);
                assert!((wm - p).abs() <= 2e-16, "t {t} m {m}: {wm} vs {p}");
            }
            let sum: f64 = w.iter().sum();
            let even = w[0] + w[2];
            let sq: f64 = w.iter().map(|v| v * v).sum();
            assert!(
                (sum - 1.0).abs() < 1e-15 && (even - 0.5).abs() < 1e-15,
                "t {t}"
            );
            assert!((sq - 0.375).abs() < 1e-15, "t {t}: {sq}");
        }
    }

    #[test]
    fn weights_sum_to_one() {
        for k in ALL_KERNELS {
            for t in [0.0, 0.1, 0.5, 0.77, 3.999] {
                for s in [1.0, 2.0, 3.0] {
                    let st = Stencil1::new(&k, t, s);
                    let sum: f64 = st.weights().iter().sum();
                    assert!((sum - 1.0).abs() < 1e-13, "{} t {t} s {s}: {sum}", k.name());
                }
            }
        }
    }
}
