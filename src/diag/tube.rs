//! The exact inner pressure of a dilated tube and the end-of-run figures of a tube run (any `[structure] kind = "tube"`): what
//! `bolus run` reports in its summary and `bolus compare` sets side by side.

use super::section::{Section, SectionState};
use crate::analytic::dilation::TubeDilation;
use crate::fiber::SpringLaw;
use crate::io::config::TubeConfig;
use serde::{Deserialize, Serialize};

/// The exact inner pressure of `law` for the tube `d` at deformed inner radius `ri`.
pub fn exact_pressure(law: SpringLaw, d: &TubeDilation, ri: f64) -> f64 {
    match law {
        SpringLaw::Linear => d.linear_pressure(ri),
        SpringLaw::Appendix => d.appendix_pressure(ri),
    }
}

/// Where a tube run is measured and against what: the mid-section window (the middle fifth
/// of the tube, `0.4 l <= z - z0 <= 0.6 l`, or the whole period of a z-periodic tube), the
/// exact plane-strain states of its rest radii and modulus, and its spring law.
#[derive(Clone, Copy, Debug)]
pub struct TubeCase {
    pub section: Section,
    pub dilation: TubeDilation,
    pub law: SpringLaw,
}

impl TubeCase {
    /// The case of the tube `t` of a config.
    pub fn of(t: &TubeConfig) -> TubeCase {
        let (spec, z0, l) = (&t.spec, t.z0, t.spec.length);
        let window = if spec.periodic_z {
            [z0, z0 + l]
        } else {
            [z0 + 0.4 * l, z0 + 0.6 * l]
        };
        TubeCase {
            section: Section {
                center: t.center,
                rest_inner: spec.inner_radius,
                window,
            },
            dilation: TubeDilation {
                rest_inner: spec.inner_radius,
                thickness: spec.outer_radius - spec.inner_radius,
                modulus: spec.modulus,
            },
            law: t.options.law,
        }
    }

    /// The figures of the measured `state`, with the lumen volume `lumen0` at t = 0, `lumen`
    /// now and the volume `inflow` injected since t = 0 (length³).
    pub fn figures(
        &self,
        state: &SectionState,
        lumen0: f64,
        lumen: f64,
        inflow: f64,
    ) -> TubeFigures {
        let p_exact = exact_pressure(
            self.law,
            &self.dilation,
            self.section.rest_inner + state.u_ri,
        );
        TubeFigures {
            u_ri: state.u_ri,
            p_inner: state.p_inner,
            p_exact,
            p_rel_err: (state.p_inner - p_exact).abs() / p_exact,
            balance_err: state.balance_err,
            lumen0,
            lumen,
            leaked: inflow - (lumen - lumen0),
            lumen_change_pct: 100.0 * (lumen - lumen0) / lumen0,
        }
    }
}

/// A tube's mid-section figures at one time (docs/dilation.md).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
pub struct TubeFigures {
    /// `U(r_i)`: mean inner-ring radius in the window minus the rest inner radius (length).
    pub u_ri: f64,
    /// Inner pressure: mean pressure inside minus outside (pressure units).
    pub p_inner: f64,
    /// The exact steady inner pressure of the run's spring law at the measured inner radius.
    pub p_exact: f64,
    /// `|p_inner - p_exact| / p_exact`.
    pub p_rel_err: f64,
    /// Mid-plane force balance `|p_line - hoop| / hoop`.
    pub balance_err: f64,
    /// Lumen volume at t = 0 and at the end (length³).
    pub lumen0: f64,
    pub lumen: f64,
    /// Volume leaked through the wall: `inflow - (lumen - lumen0)` (length³).
    pub leaked: f64,
    /// `100 (lumen - lumen0) / lumen0`.
    pub lumen_change_pct: f64,
}

impl std::fmt::Display for TubeFigures {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "tube mid-section: U(r_i) = {:.5}, P_inner = {:.2} (exact {:.2}, rel. error {:.2e}), \
             force balance error {:.2e}; lumen volume {:.5} -> {:.5} ({:+.4} %), leaked {:.3e}",
            self.u_ri,
            self.p_inner,
            self.p_exact,
            self.p_rel_err,
            self.balance_err,
            self.lumen0,
            self.lumen,
            self.lumen_change_pct,
            self.leaked
        )
    }
}
