//! Weighted least-squares fit of a full 3-D quadratic, evaluated at the origin.

/// Number of coefficients of a full quadratic in three variables.
const NC: usize = 10;

/// Streaming weighted least-squares fit of the full quadratic
/// `q(x) = c0 + c1 x + c2 y + c3 z + c4 x^2 + c5 y^2 + c6 z^2 + c7 xy + c8 yz + c9 zx`
/// to samples `(x_i, u_i)` with weights `w_i`, minimising `sum_i w_i (q(x_i) - u_i)^2`.
/// Rows are folded one at a time by Givens rotations into an upper-triangular `R` and
/// `Q^T u` (no normal equations, so the conditioning is that of the weighted design matrix
/// itself), in a fixed order: the result is a pure function of the sample sequence. No heap
/// storage.
///
/// Invariant: when the samples are unisolvent for quadratics and `u_i = q(x_i)` for some
/// quadratic `q`, [`QuadFit::value_at_origin`] returns `q(0)` to round-off.
#[derive(Clone, Debug)]
pub struct QuadFit {
    r: [[f64; NC]; NC],
    qtb: [f64; NC],
}

impl Default for QuadFit {
    fn default() -> Self {
        Self::new()
    }
}

impl QuadFit {
    pub fn new() -> Self {
        QuadFit {
            r: [[0.0; NC]; NC],
            qtb: [0.0; NC],
        }
    }
    /// Forget every sample.
    pub fn clear(&mut self) {
        self.r = [[0.0; NC]; NC];
        self.qtb = [0.0; NC];
    }
    /// Add the sample `u` at `x` (relative to the evaluation point) with weight `w > 0`.
    #[inline]
    pub fn add(&mut self, x: [f64; 3], u: f64, w: f64) {
        let s = w.sqrt();
        let [a, b, c] = x;
        let mut row = basis([a, b, c]).map(|v| v * s);
        let mut rhs = u * s;
        for i in 0..NC {
            let xi = row[i];
            if xi == 0.0 {
                continue;
            }
            let ri = self.r[i][i];
            let h = ri.hypot(xi);
            let (cs, sn) = (ri / h, xi / h);
            self.r[i][i] = h;
            for (rij, xj) in self.r[i][i + 1..].iter_mut().zip(&mut row[i + 1..]) {
                let (rj, x) = (*rij, *xj);
                *rij = cs * rj + sn * x;
                *xj = cs * x - sn * rj;
            }
            let (bi, xb) = (self.qtb[i], rhs);
            self.qtb[i] = cs * bi + sn * xb;
            rhs = cs * xb - sn * bi;
        }
    }
    /// The fitted `q(0) = c0`, or `None` when the samples do not determine a quadratic
    /// (a diagonal entry of `R` below `1e-10` times the largest).
    pub fn value_at_origin(&self) -> Option<f64> {
        let rmax = (0..NC).map(|i| self.r[i][i].abs()).fold(0.0, f64::max);
        if (0..NC).any(|i| self.r[i][i].abs() <= 1e-10 * rmax) || rmax == 0.0 {
            return None;
        }
        let mut c = [0.0; NC];
        for i in (0..NC).rev() {
            let s: f64 = self.r[i][i + 1..]
                .iter()
                .zip(&c[i + 1..])
                .map(|(r, c)| r * c)
                .sum();
            c[i] = (self.qtb[i] - s) / self.r[i][i];
        }
        Some(c[0])
    }
    /// The vector `y = R^-T e_0` of the samples added so far (their values are not used), or
    /// `None` under the rank test of [`QuadFit::value_at_origin`]. The fitted `q(0)` is linear
    /// in the samples, `q(0) = sum_i alpha_i u_i`, with `alpha_i` from
    /// [`QuadFit::sample_weight`]: these are the weights of a cached stencil.
    pub fn origin_dual(&self) -> Option<[f64; NC]> {
        let rmax = (0..NC).map(|i| self.r[i][i].abs()).fold(0.0, f64::max);
        if (0..NC).any(|i| self.r[i][i].abs() <= 1e-10 * rmax) || rmax == 0.0 {
            return None;
        }
        let mut e0 = [0.0; NC];
        e0[0] = 1.0;
        Some(self.solve_transposed(e0))
    }
    /// `alpha = sqrt(w) q . y` for a sample at `x` with weight `w` already added, where
    /// `q = R^-T sqrt(w) a(x)` is the sample's row of the orthogonal factor (so the weight
    /// carries the conditioning of `R` once, not twice) and `y` is [`QuadFit::origin_dual`].
    pub fn sample_weight(&self, x: [f64; 3], w: f64, y: &[f64; NC]) -> f64 {
        let s = w.sqrt();
        let q = self.solve_transposed(basis(x).map(|v| v * s));
        s * q.iter().zip(y).map(|(a, b)| a * b).sum::<f64>()
    }
    /// `v = (A^T W A)^-1 b = R^-1 R^-T b` (for refining stencil weights: a correction `dv` to
    /// the moment error `b` changes sample `i`'s weight by `w_i a(x_i) . dv`).
    pub fn normal_solve(&self, b: [f64; NC]) -> [f64; NC] {
        let y = self.solve_transposed(b);
        let mut v = [0.0; NC];
        for i in (0..NC).rev() {
            let s: f64 = self.r[i][i + 1..]
                .iter()
                .zip(&v[i + 1..])
                .map(|(r, z)| r * z)
                .sum();
            v[i] = (y[i] - s) / self.r[i][i];
        }
        v
    }
    /// Forward substitution `R^T v = b`.
    fn solve_transposed(&self, b: [f64; NC]) -> [f64; NC] {
        let mut v = [0.0; NC];
        for i in 0..NC {
            let s: f64 = (0..i).map(|k| self.r[k][i] * v[k]).sum();
            v[i] = (b[i] - s) / self.r[i][i];
        }
        v
    }
}

/// The quadratic basis `(1, x, y, z, x^2, y^2, z^2, xy, yz, zx)` at `x`, in [`QuadFit`]'s order.
#[inline]
pub fn basis(x: [f64; 3]) -> [f64; NC] {
    let [a, b, c] = x;
    [1.0, a, b, c, a * a, b * b, c * c, a * b, b * c, c * a]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quadratic_is_recovered_and_rank_deficiency_is_detected() {
        let q = |x: [f64; 3]| {
            1.5 - 0.3 * x[0] + 0.7 * x[1] + 0.2 * x[2] + 0.9 * x[0] * x[0] - 0.4 * x[1] * x[1]
                + 0.1 * x[2] * x[2]
                + 0.6 * x[0] * x[1]
                - 0.8 * x[1] * x[2]
                + 0.5 * x[2] * x[0]
        };
        let mut f = QuadFit::new();
        for k in -1..=1 {
            for j in -1..=1 {
                for i in 0..=2 {
                    let x = [i as f64 + 0.25, j as f64 - 0.5, k as f64];
                    f.add(x, q(x), 1.0 / (1.0 + i as f64));
                }
            }
        }
        assert!((f.value_at_origin().unwrap() - 1.5).abs() < 1e-13);
        // two planes in x cannot fix the x^2 coefficient
        let mut g = QuadFit::new();
        for k in -1..=1 {
            for j in -1..=1 {
                for i in 0..=1 {
                    let x = [i as f64, j as f64, k as f64];
                    g.add(x, q(x), 1.0);
                }
            }
        }
        assert!(g.value_at_origin().is_none());
    }
}
