//! The dilation runs: each is a shipped config (`configs/dilation_*.toml`, embedded in the
//! binary) plus `--set`-style overrides (the spring law, the grid of a quick or refinement
//! run), built by [`crate::driver::ib_setup`] exactly as `bolus run` builds it.
use crate::analytic::dilation::TubeDilation;
use crate::diag::{exact_pressure, measure, Section, SectionState, TubeCase};
use crate::driver::{ib_setup, IbCase};
use crate::fiber::SpringLaw;
use crate::ib::IbIntegrator;
use crate::io::config::{Config, StructureSpec};
use crate::model::{lumen_volume, TubeMesh};
use crate::verify::nan_max;
use anyhow::Context;

/// A shipped config and the overrides of one run.
#[derive(Clone, Debug)]
pub struct ConfigCase {
    /// The config's name in `configs/` (without `.toml`).
    pub name: &'static str,
    /// Its text.
    pub text: &'static str,
    /// `key=value` overrides, as `bolus run --set`.
    pub overrides: Vec<String>,
}

/// The shipped dilation configs, by name.
pub fn config_text(name: &str) -> Option<&'static str> {
    Some(match name {
        "dilation_t02_level1" => include_str!("../../../configs/dilation_t02_level1.toml"),
        "dilation_t02_level2" => include_str!("../../../configs/dilation_t02_level2.toml"),
        "dilation_t02_level3" => include_str!("../../../configs/dilation_t02_level3.toml"),
        "dilation_t02_level4" => include_str!("../../../configs/dilation_t02_level4.toml"),
        "dilation_t05" => include_str!("../../../configs/dilation_t05.toml"),
        "dilation_t1" => include_str!("../../../configs/dilation_t1.toml"),
        "dilation_segment" => include_str!("../../../configs/dilation_segment.toml"),
        "dilation_inflation" => include_str!("../../../configs/dilation_inflation.toml"),
        _ => return None,
    })
}

/// A built case: the validated config, the coupled problem, its tube and where to measure.
pub struct Built {
    pub config: Config,
    pub case: IbCase,
    pub mesh: TubeMesh,
    pub section: Section,
    /// The tube's exact plane-strain states (rest radii and modulus of the config).
    pub dilation: TubeDilation,
    /// The spring law of every spring.
    pub law: SpringLaw,
}

impl ConfigCase {
    /// The shipped config `name` with `overrides`.
    pub fn new(name: &'static str, overrides: Vec<String>) -> Self {
        let text = config_text(name).unwrap_or_else(|| panic!("no shipped config {name}"));
        ConfigCase {
            name,
            text,
            overrides,
        }
    }

    /// Validates the config and builds the problem. The mid-section window is the middle
    /// fifth of the tube (`0.4 l <= z - z0 <= 0.6 l`), or the whole period of a z-periodic
    /// tube.
    pub fn build(&self) -> anyhow::Result<Built> {
        let origin = format!("configs/{}.toml (built in)", self.name);
        let config = Config::from_str(self.text, &origin, &self.overrides)?;
        let Some(StructureSpec::Tube(tube)) = &config.structure else {
            anyhow::bail!("{origin}: a dilation case needs [structure] kind = \"tube\"");
        };
        let tc = TubeCase::of(tube);
        let case = ib_setup(&config)?;
        let mesh = case.tube.clone().context("a tube case has a mesh")?;
        Ok(Built {
            section: tc.section,
            dilation: tc.dilation,
            law: tc.law,
            config,
            case,
            mesh,
        })
    }
}

impl Built {
    /// Runs to the config's `time.t_end` with its `dt`, sampling every `sample_dt`.
    pub fn run(&mut self, sample_dt: f64) -> anyhow::Result<RunRecord> {
        let dt = self.case.dt;
        let plan = RunPlan {
            law: self.law,
            dilation: self.dilation,
            dt,
            t_end: self.config.time.t_end,
            every: ((sample_dt / dt).round() as u64).max(1),
        };
        run_case(&mut self.case.integrator, &self.mesh, &self.section, &plan)
    }

    /// Cells across x.
    pub fn cells_across(&self) -> i64 {
        self.config.domain.cells[0]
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
                (nan_max(a, s.rel_err), nan_max(b, s.state.balance_err))
            })
    }
}

/// How long to run and what to compare against.
#[derive(Clone, Copy, Debug)]
pub struct RunPlan {
    /// The law whose exact state the samples are compared with.
    pub law: SpringLaw,
    /// The tube of the exact state.
    pub dilation: TubeDilation,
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
        dilation,
        dt,
        t_end,
        every,
    } = *plan;
    let start = std::time::Instant::now();
    let lumen0 = lumen_volume(mesh, &it.x, sec.center);
    let steps = (t_end / dt - 1e-9).ceil() as u64;
    let mut samples = Vec::new();
    for s in 1..=steps {
        it.step(dt)?;
        if s % every == 0 || s == steps {
            let state = measure(it, mesh, sec);
            let p_exact = exact_pressure(law, &dilation, sec.rest_inner + state.u_ri);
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
        cells: it.fluid.hier.levels.iter().map(|l| l.num_cells()).sum(),
        lumen0,
    })
}
