//! Exact steady states of the fiber-tube dilation problem (Kou et al. 2015, section 3 and
//! Appendix A; docs/tube.md, "Exact steady states").
//!
//! Plane strain, incompressible: a material ring at rest radius `R` sits, once the tube is
//! dilated so that its inner radius is `r_i`, at
//!
//! ```text
//! r(R) = sqrt(R² - R_i² + r_i²)          (inverse: R(r) = sqrt(r² - r_i² + R_i²))
//! r_o  = r(R_o) = sqrt(R_o² - R_i² + r_i²)
//! ```
//!
//! which keeps the area of every annulus. Radial fibers slack (Appendix A's `S_r = 0`), the
//! circumferential stretch is `λ = r/R`, and the inner pressure is `P = ∫_{r_i}^{r_o} σ_θθ/r dr`:
//!
//! - `appendix` law (`σ_θθ = S (1 - 1/λ)`, the paper's Appendix A):
//!   `P = S [ ln((r_i + R_i)/(r_o + R_o)) + R_o/r_o - R_i/r_i + ln(r_o/r_i) ]`;
//! - `linear` law (`σ_θθ = S λ (λ - 1)`, Cauchy stress of the paper's stated spring
//!   `F = S A (l - L)/L` with volume-preserving patches):
//!   `P_net = S [ ln(R_o/R_i) + ln((r_i + R_i)/(r_o + R_o)) ]`.
//!
//! The closed form printed in the paper (its eqs. P_Ur / PInner_expression) has sign errors;
//! the `appendix` form above reproduces every `P_analytic` of its Tables 1 and 2 from the
//! tabulated `U(r_i)`, where `U(r_i)` is the radial *displacement* of the inner surface, so
//! `r_i = R_i + U(r_i)` (paper text below eq. P_Ur). See `docs/tube.md`.

/// Plane-strain dilation of the tube `R_i <= R <= R_o` (rest radii) with modulus `S`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TubeDilation {
    /// Inner radius at rest, `R_i` (1 in the paper's nondimensionalisation).
    pub rest_inner: f64,
    /// Wall thickness at rest, `T`, so `R_o = R_i + T`.
    pub thickness: f64,
    /// Fiber Young's modulus `S` (4e4 in the paper).
    pub modulus: f64,
}

impl TubeDilation {
    /// The paper's tube: `R_i = 1`, thickness `T`, `S = 4e4`.
    pub fn paper(thickness: f64) -> Self {
        Self {
            rest_inner: 1.0,
            thickness,
            modulus: 4.0e4,
        }
    }

    /// Outer radius at rest, `R_o = R_i + T`.
    pub fn rest_outer(&self) -> f64 {
        self.rest_inner + self.thickness
    }

    /// Deformed inner radius from the measured inner displacement: `r_i = R_i + U(r_i)`.
    pub fn inner_radius_from_displacement(&self, u_ri: f64) -> f64 {
        self.rest_inner + u_ri
    }

    /// Volume-preserving map `R -> r(R) = sqrt(R² - R_i² + r_i²)` for deformed inner radius
    /// `r_i`; used to start a tube pre-dilated.
    pub fn deformed_radius(&self, rest_radius: f64, inner_radius: f64) -> f64 {
        volume_preserving_radius(rest_radius, self.rest_inner, inner_radius)
    }

    /// Deformed outer radius `r_o = sqrt(R_o² - R_i² + r_i²)`.
    pub fn outer_radius(&self, inner_radius: f64) -> f64 {
        self.deformed_radius(self.rest_outer(), inner_radius)
    }

    /// Inner pressure of the `appendix` law (`σ_θθ = S (1 - 1/λ)`) at deformed inner radius
    /// `r_i`.
    pub fn appendix_pressure(&self, inner_radius: f64) -> f64 {
        let (ri_rest, ro_rest) = (self.rest_inner, self.rest_outer());
        let ri = inner_radius;
        let ro = self.outer_radius(ri);
        self.modulus
            * (((ri + ri_rest) / (ro + ro_rest)).ln() + ro_rest / ro - ri_rest / ri
                + (ro / ri).ln())
    }

    /// Inner pressure of the `linear` law (`σ_θθ = S λ (λ - 1)`) at deformed inner radius
    /// `r_i`.
    pub fn linear_pressure(&self, inner_radius: f64) -> f64 {
        let (ri_rest, ro_rest) = (self.rest_inner, self.rest_outer());
        let ri = inner_radius;
        let ro = self.outer_radius(ri);
        self.modulus * ((ro_rest / ri_rest).ln() + ((ri + ri_rest) / (ro + ro_rest)).ln())
    }

    /// Fiber hoop force per unit tube length carried by one wall cut, `H = ∫_{r_i}^{r_o} σ̄_θθ dr`
    /// (deviatoric fiber stress only), `linear` law. Plane-strain equilibrium puts the wall
    /// pressure `p_e` on top of the lumen's: `H = P r_i + ∫ p_e dr`, so the mid-plane force
    /// balance (docs/dilation.md, "Measurements") reads `∫ p(x, 0, z) dx = 2 H` (both sides of
    /// the tube).
    /// With `C = r_i² - R_i²`, `σ̄ dr = S (λ - 1) dR`.
    pub fn linear_hoop_force(&self, inner_radius: f64) -> f64 {
        let (ri0, ro0) = (self.rest_inner, self.rest_outer());
        let ri = inner_radius;
        let ro = self.outer_radius(ri);
        let c = ri * ri - ri0 * ri0;
        // F(R) = ∫ sqrt(R² + C)/R dR
        let f = |big_r: f64, r: f64| {
            if c >= 0.0 {
                let q = c.sqrt();
                r - q * ((q + r) / big_r).ln()
            } else {
                let q = (-c).sqrt();
                r - q * (q / big_r).acos()
            }
        };
        self.modulus * (f(ro0, ro) - f(ri0, ri) - (ro0 - ri0))
    }

    /// [`Self::linear_hoop_force`] for the `appendix` law: `σ̄ dr = S (R/r - R²/r²) dR`.
    pub fn appendix_hoop_force(&self, inner_radius: f64) -> f64 {
        let (ri0, ro0) = (self.rest_inner, self.rest_outer());
        let ri = inner_radius;
        let ro = self.outer_radius(ri);
        let c = ri * ri - ri0 * ri0;
        // G(R) = ∫ R²/(R² + C) dR
        let g = |big_r: f64| {
            if c >= 0.0 {
                let q = c.sqrt();
                if q == 0.0 {
                    big_r
                } else {
                    big_r - q * (big_r / q).atan()
                }
            } else {
                let q = (-c).sqrt();
                big_r + 0.5 * q * ((big_r - q) / (big_r + q)).ln()
            }
        };
        self.modulus * ((ro - ri) - (g(ro0) - g(ri0)))
    }
}

/// Volume-preserving plane-strain map `R -> sqrt(R² - R_i² + r_i²)`: the deformed radius of
/// the material ring at rest radius `R` when the inner surface moves from `R_i` to `r_i`.
pub fn volume_preserving_radius(rest_radius: f64, rest_inner: f64, inner_radius: f64) -> f64 {
    (rest_radius * rest_radius - rest_inner * rest_inner + inner_radius * inner_radius).sqrt()
}

/// One row of the paper's Table 1 or Table 2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperDilationRow {
    /// Which table of Kou et al. (2015): 1 (thickness study) or 2 (dilation levels, T = 0.2).
    pub table: u8,
    /// Wall thickness `T` (`R_i = 1`).
    pub thickness: f64,
    /// Table 2's "Dilation level" (1-4; not an AMR level). Table 1 rows have `None` (its
    /// T = 0.2 row has the same `U(r_i)` and pressures as Table 2's level 2).
    pub dilation_level: Option<u8>,
    /// Lagrangian mesh per cross-section as `(rings, N_theta)` groups, inner first; N_z = 100.
    /// Table 2 does not restate it: its rows take Table 1's T = 0.2 mesh (paper text).
    pub layers: &'static [(usize, usize)],
    /// Eulerian grid `N x N x 50` (Table 2 rows: Table 1's T = 0.2 value).
    pub n: usize,
    /// Measured radial displacement of the inner surface, `U(r_i)` (`r_i = 1 + U`).
    pub u_ri: f64,
    /// The paper's measured inner pressure.
    pub p_numerical: f64,
    /// The paper's analytic inner pressure (appendix law), as printed.
    pub p_analytic: f64,
}

const T02_MESH: &[(usize, usize)] = &[(4, 128)];
const T05_MESH: &[(usize, usize)] = &[(10, 128)];
const T1_MESH: &[(usize, usize)] = &[(6, 64), (4, 128)];

/// Tables 1 and 2 of Kou et al., J. Comput. Phys. 2015 (transcribed from
/// `paper/kou-2015-esophageal-transport.tex`, tables `table_thickness` and `table_level`).
/// Table 2's level 4 `P_analytic` is printed with one digit fewer (840.9) than the others.
pub const PAPER_TABLES: [PaperDilationRow; 7] = [
    PaperDilationRow {
        table: 1,
        thickness: 0.2,
        dilation_level: None,
        layers: T02_MESH,
        n: 40,
        u_ri: 0.07989,
        p_numerical: 399.4,
        p_analytic: 403.14,
    },
    PaperDilationRow {
        table: 1,
        thickness: 0.5,
        dilation_level: None,
        layers: T05_MESH,
        n: 40,
        u_ri: 0.07410,
        p_numerical: 699.9,
        p_analytic: 710.78,
    },
    PaperDilationRow {
        table: 1,
        thickness: 1.0,
        dilation_level: None,
        layers: T1_MESH,
        n: 20,
        u_ri: 0.07313,
        p_numerical: 961.4,
        p_analytic: 972.30,
    },
    PaperDilationRow {
        table: 2,
        thickness: 0.2,
        dilation_level: Some(1),
        layers: T02_MESH,
        n: 40,
        u_ri: 0.02827,
        p_numerical: 159.7,
        p_analytic: 161.24,
    },
    PaperDilationRow {
        table: 2,
        thickness: 0.2,
        dilation_level: Some(2),
        layers: T02_MESH,
        n: 40,
        u_ri: 0.07989,
        p_numerical: 399.4,
        p_analytic: 403.14,
    },
    PaperDilationRow {
        table: 2,
        thickness: 0.2,
        dilation_level: Some(3),
        layers: T02_MESH,
        n: 40,
        u_ri: 0.15658,
        p_numerical: 652.7,
        p_analytic: 663.85,
    },
    PaperDilationRow {
        table: 2,
        thickness: 0.2,
        dilation_level: Some(4),
        layers: T02_MESH,
        n: 40,
        u_ri: 0.23483,
        p_numerical: 805.2,
        p_analytic: 840.9,
    },
];

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn appendix_law_reproduces_every_paper_p_analytic() {
        for row in PAPER_TABLES {
            let d = TubeDilation::paper(row.thickness);
            let p = d.appendix_pressure(d.inner_radius_from_displacement(row.u_ri));
            assert!(
                rel(p, row.p_analytic) < 1e-4,
                "table {} T={} U={}: {p} vs {}",
                row.table,
                row.thickness,
                row.u_ri,
                row.p_analytic
            );
        }
    }

    /// The six rows of docs/tube.md, "Exact steady states": (T, U(r_i), appendix P to two
    /// decimals, linear P_net to two decimals), from the paper's measured U (Table 2 level 4
    /// to one more digit than printed).
    const EXACT_ROWS: [(f64, f64, f64, f64); 6] = [
        (0.2, 0.02827, 161.24, 169.07),
        (0.2, 0.07989, 403.14, 459.76),
        (0.2, 0.15658, 663.85, 852.96),
        (0.2, 0.23483, 840.94, 1212.63),
        (0.5, 0.07410, 710.78, 789.00),
        (1.0, 0.07313, 972.30, 1062.75),
    ];

    #[test]
    fn appendix_law_matches_design_digits() {
        for (t, u, want, _) in EXACT_ROWS {
            let p = TubeDilation::paper(t).appendix_pressure(1.0 + u);
            assert!((p - want).abs() <= 0.005, "T={t} U={u}: {p} vs {want}");
        }
    }

    #[test]
    fn linear_law_matches_design_p_net() {
        for (t, u, _, want) in EXACT_ROWS {
            let p = TubeDilation::paper(t).linear_pressure(1.0 + u);
            assert!((p - want).abs() <= 0.005, "T={t} U={u}: {p} vs {want}");
        }
    }

    /// Both closed forms against a direct quadrature of `∫_{r_i}^{r_o} σ_θθ(r)/r dr`.
    #[test]
    fn closed_forms_match_quadrature() {
        let d = TubeDilation::paper(0.5);
        let ri = 1.12;
        let ro = d.outer_radius(ri);
        let n = 20_000;
        let h = (ro - ri) / n as f64;
        let (mut pa, mut pl) = (0.0, 0.0);
        for k in 0..n {
            // midpoint rule
            let r = ri + (k as f64 + 0.5) * h;
            let big_r = volume_preserving_radius(r, ri, d.rest_inner);
            let lam = r / big_r;
            pa += d.modulus * (1.0 - 1.0 / lam) / r * h;
            pl += d.modulus * lam * (lam - 1.0) / r * h;
        }
        assert!(rel(d.appendix_pressure(ri), pa) < 1e-7);
        assert!(rel(d.linear_pressure(ri), pl) < 1e-7);
    }

    /// Hoop forces against quadrature of `∫ σ̄_θθ dr`, dilated and contracted.
    #[test]
    fn hoop_forces_match_quadrature() {
        for (t, ri) in [(0.2, 1.07989), (1.0, 1.3), (0.5, 0.95)] {
            let d = TubeDilation::paper(t);
            let ro = d.outer_radius(ri);
            let n = 20_000;
            let h = (ro - ri) / n as f64;
            let (mut ha, mut hl) = (0.0, 0.0);
            for k in 0..n {
                let r = ri + (k as f64 + 0.5) * h;
                let lam = r / volume_preserving_radius(r, ri, d.rest_inner);
                ha += d.modulus * (1.0 - 1.0 / lam) * h;
                hl += d.modulus * lam * (lam - 1.0) * h;
            }
            assert!(rel(d.appendix_hoop_force(ri), ha) < 1e-7, "T={t} ri={ri}");
            assert!(rel(d.linear_hoop_force(ri), hl) < 1e-7, "T={t} ri={ri}");
        }
        let d = TubeDilation::paper(0.2);
        assert_eq!(d.appendix_hoop_force(1.0), 0.0);
        assert!(d.linear_hoop_force(1.0).abs() < 1e-9);
    }

    #[test]
    fn map_preserves_annulus_area_and_is_identity_at_rest() {
        let d = TubeDilation::paper(1.0);
        assert!((d.deformed_radius(1.7, 1.0) - 1.7).abs() < 1e-15);
        let ri = 1.3;
        let (r1, r2) = (d.deformed_radius(1.25, ri), d.deformed_radius(1.5, ri));
        assert!(rel(r2 * r2 - r1 * r1, 1.5f64.powi(2) - 1.25f64.powi(2)) < 1e-13);
        assert_eq!(d.appendix_pressure(1.0), 0.0);
        assert!(d.linear_pressure(1.0).abs() < 1e-10);
    }
}
