//! The dilation runs: a tube in a box, built programmatically (the configs in `configs/`
//! describe the same cases for `bolus run`).
use super::measure::{measure, Section, SectionState};
use crate::analytic::dilation::TubeDilation;
use crate::fiber::SpringLaw;
use crate::fluid::{FluidBc, FluidParams, NavierStokes, SideBc};
use crate::ib::{stiffness_dt, DeltaKernel, IbIntegrator, Kernel};
use crate::model::{generate_tube, lumen_volume, tube_structure, TubeMesh, TubeSpec, TubeStructureOptions};
use bolus_amr::{Geometry, PatchLevel};

/// One pre-dilated dilation run.
#[derive(Clone, Debug)]
pub struct DilationCase {
    /// Wall thickness `T`.
    pub thickness: f64,
    /// Lagrangian `(rings, N_θ)` groups.
    pub layers: Vec<(usize, usize)>,
    /// Sections `N_z` (rings along z).
    pub n_z: usize,
    /// Tube (and box) length along z.
    pub length: f64,
    /// Box half-width: `[-w, w]²`.
    pub half_width: f64,
    /// Cells across x and y.
    pub n: i64,
    /// Cells along z.
    pub nz: i64,
    pub law: SpringLaw,
    pub radial_tension_only: bool,
    /// Deformed inner radius of the pre-dilated start.
    pub predilate: Option<f64>,
    pub periodic_z: bool,
    pub kernel: Kernel,
}

impl DilationCase {
    /// The box geometry.
    pub fn geometry(&self) -> Geometry {
        let w = self.half_width;
        Geometry::new(
            [self.n, self.n, self.nz],
            [-w, -w, 0.0],
            [w, w, self.length],
            [false, false, self.periodic_z],
        )
    }

    /// The explicit stiffness dt of DESIGN §4.1 for `S = 4e4`, `rho = 1`.
    pub fn dt(&self) -> f64 {
        let g = self.geometry();
        stiffness_dt(g.dx.iter().copied().fold(f64::MAX, f64::min), 1.0, 4.0e4)
    }

    /// Fluid at rest, traction on the lateral faces, walls (or periodic) in z.
    pub fn build(&self) -> anyhow::Result<(IbIntegrator, TubeMesh)> {
        let geom = self.geometry();
        let level = PatchLevel::chopped(geom, [32; 3], 4);
        let mut sides: [SideBc; 6] = std::array::from_fn(|_| SideBc::Traction { backflow: 1.0 });
        for s in &mut sides[4..] {
            *s = if self.periodic_z {
                SideBc::Periodic
            } else {
                SideBc::Wall
            };
        }
        let params = FluidParams {
            rho: 1.0,
            mu: 1.0,
            ..FluidParams::default()
        };
        let ns = NavierStokes::new(level, FluidBc { sides }, params);
        let mut spec = TubeSpec::paper(self.thickness, &self.layers);
        spec.n_z = self.n_z;
        spec.length = self.length;
        spec.periodic_z = self.periodic_z;
        spec.predilate_inner_radius = self.predilate;
        let mesh = generate_tube(&spec)?;
        let opts = TubeStructureOptions {
            law: self.law,
            radial_tension_only: self.radial_tension_only,
            ..Default::default()
        };
        let s = tube_structure(&mesh, &opts);
        Ok((IbIntegrator::new(ns, s, self.kernel)?, mesh))
    }
}

/// One sample of a running dilation.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    pub time: f64,
    pub state: SectionState,
    /// Inner pressure of the run's law at the measured `r_i = R_i + U(r_i)`.
    pub p_exact: f64,
    /// `|P_num - P_exact| / P_exact`.
    pub rel_err: f64,
    /// Lumen volume (length³).
    pub lumen: f64,
}

/// A finished run: every sample, the wall time and the step count.
#[derive(Clone, Debug)]
pub struct RunRecord {
    pub samples: Vec<Sample>,
    pub steps: u64,
    pub dt: f64,
    pub wall_seconds: f64,
    pub nodes: usize,
    pub cells: usize,
    /// Lumen volume at t = 0.
    pub lumen0: f64,
}

impl RunRecord {
    /// The last sample.
    pub fn last(&self) -> &Sample {
        self.samples.last().expect("a run has samples")
    }

    /// The worst `rel_err` and `balance_err` over the samples at or after `t0`.
    pub fn worst_after(&self, t0: f64) -> (f64, f64) {
        self.samples
            .iter()
            .filter(|s| s.time >= t0 - 1e-12)
            .fold((0.0f64, 0.0f64), |(a, b), s| {
                (a.max(s.rel_err), b.max(s.state.balance_err))
            })
    }
}

/// The exact inner pressure of `law` for the tube of thickness `t` at inner radius `ri`.
pub fn exact_pressure(law: SpringLaw, thickness: f64, ri: f64) -> f64 {
    let d = TubeDilation::paper(thickness);
    match law {
        SpringLaw::Linear => d.linear_pressure(ri),
        SpringLaw::Appendix => d.appendix_pressure(ri),
    }
}

/// How long to run and what to compare against.
#[derive(Clone, Copy, Debug)]
pub struct RunPlan {
    /// The law whose exact state the samples are compared with.
    pub law: SpringLaw,
    /// Wall thickness `T` of the exact state.
    pub thickness: f64,
    pub dt: f64,
    pub t_end: f64,
    /// Measure every this many steps (and at the end).
    pub every: u64,
}

/// Steps `it` to `plan.t_end`, measuring the mid-section every `plan.every` steps (and at the
/// end). Errors (divergence, node leaving the domain) end the run with the message.
pub fn run_case(
    it: &mut IbIntegrator,
    mesh: &TubeMesh,
    sec: &Section,
    plan: &RunPlan,
) -> anyhow::Result<RunRecord> {
    let RunPlan {
        law,
        thickness,
        dt,
        t_end,
        every,
    } = *plan;
    let start = std::time::Instant::now();
    let hw = it.transfer.kernel.half_width();
    let lumen0 = lumen_volume(mesh, &it.x, sec.center);
    let steps = (t_end / dt - 1e-9).ceil() as u64;
    let mut samples = Vec::new();
    for s in 1..=steps {
        it.step(dt)?;
        if s % every == 0 || s == steps {
            let state = measure(it, mesh, sec, hw);
            let p_exact = exact_pressure(law, thickness, sec.rest_inner + state.u_ri);
            samples.push(Sample {
                time: it.time,
                state,
                p_exact,
                rel_err: (state.p_inner - p_exact).abs() / p_exact,
                lumen: lumen_volume(mesh, &it.x, sec.center),
            });
        }
    }
    Ok(RunRecord {
        samples,
        steps,
        dt,
        wall_seconds: start.elapsed().as_secs_f64(),
        nodes: it.x.len(),
        cells: it.fluid.level.geom.domain.num_pts() as usize,
        lumen0,
    })
}
