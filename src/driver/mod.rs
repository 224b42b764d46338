//! The simulation driver behind `bolus run`: a validated [`Config`] in, a fluid or
//! immersed-boundary run with its output directory out. See `docs/running.md`.
//!
//! [`run`] picks the problem: [`fluid_run`] without a `[structure]`, [`ib::ib_run`] with one.
//! Both run on the config's t = 0 hierarchy ([`amr`]; a uniform grid is its one level), map
//! the faces' conditions onto the solver's ([`bc::fluid_bc`]), set the initial velocity
//! ([`bc::Initial`]), and hand a [`Simulation`] to one shared loop that steps to `time.t_end`, watches every step for instability
//! ([`monitor::Watch`]), writes VTK steps, a `.pvd` series and `history.csv`
//! ([`output::RunOutput`]) and prints progress.

pub mod amr;
pub mod bc;
pub mod fluid;
pub mod ib;
pub mod manometry;
pub mod monitor;
pub mod observe;
pub mod output;
pub mod peak_memory;
pub mod restart;
pub mod summary;

pub use fluid::{fluid_run, setup};
pub use ib::{esophagus_geometry, ib_run, ib_setup, IbCase};

use crate::fluid::NavierStokes;
use crate::fluid::{FluidParams, ViscousScheme};
use crate::ib::IbIntegrator;
use crate::io::atomic::write_atomic;
use crate::io::checkpoint::{StateReader, StateWriter};
use crate::io::config::Config;
use crate::io::units::{format, Kind};
use crate::io::vtk::StructureFrame;
use anyhow::{bail, Context, Result};
use bolus_amr::mg::MgParams;
use observe::Observer;
use output::RunOutput;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
pub use summary::{PhaseSeconds, RunSummary, StructureSummary};

/// The solver parameters of `cfg`: density, viscosity and the multigrid settings (shared by the
/// pressure and the three velocity Helmholtz solves), and the viscous scheme of a hierarchy
/// (`[solver] viscous`; `auto`: explicit within its margin `nu dt sum_d 2 / h_d^2 <=
/// EXPLICIT_VISCOUS_MAX` on the finest level, no Helmholtz solves, Crank–Nicolson beyond it:
/// `docs/amr.md`, "Crank–Nicolson viscosity on the hierarchy"); the rest are the solver's
/// defaults.
pub fn fluid_params(cfg: &Config) -> FluidParams {
    use crate::io::config::{ViscousChoice, EXPLICIT_VISCOUS_MAX};
    let within = cfg.viscous_number() <= EXPLICIT_VISCOUS_MAX;
    let viscous = match cfg.solver.viscous {
        ViscousChoice::Auto if cfg.amr.max_levels > 1 && within => ViscousScheme::Explicit,
        ViscousChoice::Explicit => ViscousScheme::Explicit,
        ViscousChoice::Auto | ViscousChoice::CrankNicolson => ViscousScheme::CrankNicolson,
    };
    FluidParams {
        viscous,
        rho: cfg.fluid.density,
        mu: cfg.fluid.viscosity,
        mg: MgParams {
            tol: cfg.solver.tolerance,
            max_cycles: cfg.solver.max_cycles,
            pre: cfg.solver.pre,
            post: cfg.solver.post,
            ..MgParams::default()
        },
        ..FluidParams::default()
    }
}

/// Whether step `k` of `n` is written for `output.every = every` (step 0 is the initial state).
pub fn is_output_step(k: u64, n: u64, every: u64) -> bool {
    k == n || (every > 0 && k % every == 0)
}

/// The time step of step `k` (1-based) of `n` that starts at `t`: `dt`, except that the last
/// step ends exactly on `t_end`.
fn step_dt(k: u64, n: u64, t: f64, dt: f64, t_end: f64) -> f64 {
    if k < n {
        return dt;
    }
    let rest = t_end - t;
    if (rest - dt).abs() <= 1e-9 * dt || rest <= 0.0 {
        dt
    } else {
        rest
    }
}

/// How progress is shown: off (`--quiet`), an `indicatif` bar when stderr is a terminal, else
/// a line on stderr about every [`PROGRESS_INTERVAL`] and at the last step
/// ([`progress_line`]).
enum ProgressMode {
    Off,
    Bar(indicatif::ProgressBar),
    Lines,
}

/// The interval between progress lines when stderr is not a terminal.
const PROGRESS_INTERVAL: Duration = Duration::from_secs(2);

/// Progress of a run: step/n, simulated time, steps/s, ETA, dt and CFL.
struct Progress {
    mode: ProgressMode,
    start: Instant,
    last: Instant,
}

impl Progress {
    /// Off unless `enabled`; a bar of `n` steps when stderr is a terminal, lines otherwise.
    fn new(enabled: bool, n: u64) -> Self {
        use std::io::IsTerminal;
        let now = Instant::now();
        let mode = match (enabled, std::io::stderr().is_terminal()) {
            (false, _) => ProgressMode::Off,
            (true, false) => ProgressMode::Lines,
            (true, true) => {
                let bar = indicatif::ProgressBar::with_draw_target(
                    Some(n),
                    indicatif::ProgressDrawTarget::stderr(),
                );
                let style =
                    indicatif::ProgressStyle::with_template("{wide_bar} step {pos}/{len}  {msg}")
                        .expect("a valid template");
                bar.set_style(style);
                ProgressMode::Bar(bar)
            }
        };
        Progress {
            mode,
            start: now,
            last: now,
        }
    }
    /// After step `k` of `n` (of length `dt`), at time `t` with CFL number `cfl`.
    fn tick(&mut self, cfg: &Config, k: u64, n: u64, t: f64, dt: f64, cfl: f64) {
        let now = Instant::now();
        let elapsed = (now - self.start).as_secs_f64();
        match &self.mode {
            ProgressMode::Off => {}
            ProgressMode::Bar(bar) => {
                bar.set_position(k);
                bar.set_message(progress_fields(cfg, k, n, t, dt, cfl, elapsed));
                if k == n {
                    bar.finish();
                }
            }
            ProgressMode::Lines => {
                if now - self.last < PROGRESS_INTERVAL && k < n {
                    return;
                }
                self.last = now;
                eprintln!("{}", progress_line(cfg, k, n, t, dt, cfl, elapsed));
            }
        }
    }
    /// Prints `line` on stderr above the bar (when progress is on).
    fn println(&self, line: &str) {
        match &self.mode {
            ProgressMode::Off => {}
            ProgressMode::Bar(bar) => bar.println(line),
            ProgressMode::Lines => eprintln!("{line}"),
        }
    }
}

/// The figures of a progress report after step `k` of `n`, `elapsed` seconds into the
/// stepping: `t = T (P%)  dt = DT  CFL C  R steps/s  ETA E`.
fn progress_fields(
    cfg: &Config,
    k: u64,
    n: u64,
    t: f64,
    dt: f64,
    cfl: f64,
    elapsed: f64,
) -> String {
    let sys = cfg.run.units;
    let rate = k as f64 / elapsed.max(1e-9);
    let eta = (n - k) as f64 / rate.max(1e-12);
    format!(
        "t = {}  ({:.0}%)  dt = {}  CFL {cfl:.3}  {rate:.1} steps/s  ETA {}",
        format(t, Kind::Time, sys),
        100.0 * k as f64 / n as f64,
        format(dt, Kind::Time, sys),
        hms(eta)
    )
}

/// A progress line (stderr not a terminal):
/// `step K/N  t = T (P%)  dt = DT  CFL C  R steps/s  ETA E`.
fn progress_line(cfg: &Config, k: u64, n: u64, t: f64, dt: f64, cfl: f64, elapsed: f64) -> String {
    format!(
        "step {k}/{n}  {}",
        progress_fields(cfg, k, n, t, dt, cfl, elapsed)
    )
}

fn hms(s: f64) -> String {
    let s = s.round() as u64;
    if s >= 3600 {
        format!("{}h{:02}m{:02}s", s / 3600, s / 60 % 60, s % 60)
    } else if s >= 60 {
        format!("{}m{:02}s", s / 60, s % 60)
    } else {
        format!("{s}s")
    }
}

/// Runs the validated `cfg` into `out`: an IB run ([`ib::ib_run`]) when it has a
/// `[structure]`, else a fluid run ([`fluid_run`]), each on one level or on the `[amr]`
/// hierarchy. Writes `<out>/summary.json` ([`RunSummary::to_json`]) at the end.
pub fn run(cfg: &Config, out: &Path, progress: bool) -> Result<RunSummary> {
    run_from(cfg, out, progress, None)
}

/// [`run`], continued from the checkpoint `restart` names (a file, or the latest in a
/// directory; docs/checkpoints.md) when given: validated and checked against `cfg` before
/// anything is written, then stepped from its step to `time.t_end`.
pub fn run_from(
    cfg: &Config,
    out: &Path,
    progress: bool,
    restart: Option<&Path>,
) -> Result<RunSummary> {
    let state = restart.map(|p| restart::load(p, cfg)).transpose()?;
    let summary = match cfg.structure.is_some() {
        true => ib::ib_run_from(cfg, out, progress, state.as_ref()),
        false => fluid::fluid_run_from(cfg, out, progress, state.as_ref()),
    }?;
    let path = out.join("summary.json");
    let text = serde_json::to_string_pretty(&summary.to_json())? + "\n";
    write_atomic(&path, text.as_bytes()).with_context(|| format!("writing {}", path.display()))?;
    Ok(summary)
}

/// A function called after every accepted step `k` of `n` (its output and checkpoint
/// written) of the runs on this thread: [`with_step_probe`].
type StepProbe = Box<dyn FnMut(u64, u64)>;

thread_local! {
    static STEP_PROBE: std::cell::RefCell<Option<StepProbe>> = const { std::cell::RefCell::new(None) };
}

/// Runs `f` with `probe(k, n)` called after every accepted step `k` of `n` of every run it
/// starts on this thread (after the step's output and checkpoint), then removes it: how
/// `bolus bench --only long-run` reads the memory in the middle of a run.
pub fn with_step_probe<R>(probe: impl FnMut(u64, u64) + 'static, f: impl FnOnce() -> R) -> R {
    STEP_PROBE.with(|p| *p.borrow_mut() = Some(Box::new(probe)));
    let r = f();
    STEP_PROBE.with(|p| *p.borrow_mut() = None);
    r
}

/// One step's figures for the shared loop.
pub struct StepReport {
    /// The fluid step's figures.
    pub fluid: FluidFigures,
    /// The step's IB figures (IB runs only).
    pub ib: Option<observe::IbFigures>,
    /// The regrid log line when the step ended with a regrid
    /// ([`crate::io::regrid_log::regrid_summary`]).
    pub regrid: Option<String>,
}

/// What the loop reads of one fluid step.
#[derive(Clone, Copy, Debug, Default)]
pub struct FluidFigures {
    /// `dt sum_d max |u_d| / h_d` after the step (finest spacing).
    pub cfl: f64,
    /// `max |D u| h_min / max |u|` after the projection (composite on a hierarchy).
    pub max_rel_div: f64,
    /// Pressure V-cycles.
    pub pressure_cycles: usize,
    /// Most V-cycles of one velocity Helmholtz solve (0 with explicit viscosity).
    pub helmholtz_cycles: usize,
    /// Solves that stopped above their tolerance.
    pub unconverged: u64,
}

/// Why a step was not accepted.
pub(crate) enum StepFailure {
    /// The state is no longer finite (the loop reports it like the watch's non-finite stop).
    NonFinite,
    /// Any other reason, e.g. a node leaving the domain.
    Error(anyhow::Error),
}

/// What the shared run loop ([`run_loop`]) drives: a fluid alone or a fluid with a structure,
/// on one level or a hierarchy.
pub(crate) trait Simulation {
    fn fluid(&self) -> &NavierStokes;
    fn fluid_mut(&mut self) -> &mut NavierStokes;
    /// The IB integrator (IB runs only).
    fn ib(&self) -> Option<&IbIntegrator> {
        None
    }
    /// The log line of the t = 0 hierarchy (runs with `[amr]` only).
    fn initial_regrid(&self) -> Option<String> {
        None
    }
    /// Advances by `dt`.
    fn advance(&mut self, dt: f64) -> std::result::Result<StepReport, StepFailure>;
    /// Writes the current (finite) state's files as output step `step`
    /// ([`RunOutput::write`]); returns the structure frame written and its elastic energy
    /// (IB runs), which the observers read.
    fn write(&mut self, output: &mut RunOutput, step: u64)
        -> Result<Option<(StructureFrame, f64)>>;
    /// Writes the state the next step reads ([`NavierStokes::save_state`],
    /// [`IbIntegrator::save_state`]).
    fn save_state(&self, w: &mut StateWriter);
    /// Restores what [`Simulation::save_state`] wrote into the simulation built from the
    /// config at t = 0.
    fn restore_state(&mut self, r: &StateReader) -> Result<()>;
    /// Drops the scratch kept between steps (IB runs: [`IbIntegrator::release_scratch`])
    /// before an output or checkpoint, whose transient buffers then take its pages instead
    /// of adding to the peak; the next step makes it again, with the same results.
    fn release_scratch(&mut self) {}
}

/// What the shared loop measured.
pub(crate) struct LoopTotals {
    pub steps: u64,
    pub step_seconds: f64,
    /// Wall time of the output steps ([`emit`]: files and history rows), seconds.
    pub output_seconds: f64,
    /// Sum over the steps of the cells of all levels (before each step).
    pub cell_steps: u64,
    pub regrids: usize,
    pub max_rel_div: f64,
    pub final_max_rel_div: f64,
    pub max_cfl: f64,
    pub max_node_cfl: f64,
    pub unconverged: u64,
    pub outputs: usize,
    pub pvd: PathBuf,
}

impl LoopTotals {
    pub(crate) fn summary(
        &self,
        sim: &dyn Simulation,
        start: Instant,
        structure: Option<StructureSummary>,
        tube: Option<crate::diag::TubeFigures>,
        phases: Option<PhaseSeconds>,
    ) -> RunSummary {
        let level_cells = level_cells(sim.fluid());
        RunSummary {
            steps: self.steps,
            cells: level_cells.iter().sum(),
            level_cells,
            cell_steps: self.cell_steps,
            regrids: self.regrids,
            time: sim.fluid().time,
            wall_seconds: start.elapsed().as_secs_f64(),
            step_seconds: self.step_seconds,
            output_seconds: self.output_seconds,
            ns_per_cell_step: self.step_seconds * 1e9 / self.cell_steps.max(1) as f64,
            peak_memory_bytes: peak_memory::peak_resident_bytes(),
            threads: rayon::current_num_threads(),
            final_max_rel_div: self.final_max_rel_div,
            max_rel_div: self.max_rel_div,
            max_cfl: self.max_cfl,
            unconverged_solves: self.unconverged,
            outputs: self.outputs,
            pvd: self.pvd.clone(),
            structure,
            tube,
            phases,
            esophagus: None,
        }
    }
}

/// Output step `step` (the last step's length `h`, the run's `dt`): the state's files, then
/// the history row of the loop and of every observer.
fn emit(
    sim: &mut dyn Simulation,
    output: &mut RunOutput,
    observers: &mut [&mut dyn Observer],
    step: u64,
    h: f64,
    dt: f64,
    start: Instant,
) -> Result<()> {
    let frame = sim.write(output, step)?;
    let now = FluidFigures {
        cfl: sim.fluid().cfl(dt),
        max_rel_div: sim.fluid_mut().max_rel_div(),
        ..FluidFigures::default()
    };
    let view = observe::OutputView {
        fluid: sim.fluid(),
        ib: sim.ib(),
        frame: frame.as_ref().map(|(f, e)| (f, *e)),
        now,
        dt,
        step,
    };
    let mut row = vec![
        observe::Cell::Count(step),
        observe::Cell::Real(sim.fluid().time),
        observe::Cell::Real(h),
        observe::Cell::Seconds(start.elapsed().as_secs_f64()),
    ];
    for o in observers.iter_mut() {
        o.row(&view, &mut row);
        if let Some(s) = output.series()? {
            o.series(&view, s)
                .with_context(|| format!("writing {}", s.path().display()))?;
        }
        o.files(&view)
            .with_context(|| format!("writing the diagnostics of output step {step}"))?;
    }
    output.push_row(row)
}

/// Cells of each level of `ns`, coarsest first (covered coarse cells included).
fn level_cells(ns: &NavierStokes) -> Vec<u64> {
    ns.hier
        .levels
        .iter()
        .map(|l| l.num_cells() as u64)
        .collect()
}

/// The loop shared by fluid and IB runs, on one level or a hierarchy: writes the effective
/// config, the initial output (when `output.every > 0`), then `Config::num_steps()` steps of
/// `Config::dt()` (the last one shortened onto `t_end`), each checked by [`monitor::Watch`]
/// and shown to every observer, with output steps, one `history.csv` row per output step
/// (the loop's [`output::LOOP_COLUMNS`], then each observer's columns in the order given),
/// progress lines and one log line per regrid (stderr when `progress`, and
/// `<out>/regrids.log`). With `restart`, everything is first restored from that checkpoint
/// and the loop continues after its step, writing no initial output; with `[checkpoint]`,
/// a checkpoint follows the steps it names ([`restart`]).
#[allow(clippy::too_many_arguments)]
pub(crate) fn run_loop(
    cfg: &Config,
    out: &Path,
    progress: bool,
    sim: &mut dyn Simulation,
    observers: &mut [&mut dyn Observer],
    initial: &str,
    start: Instant,
    restart: Option<&StateReader>,
) -> Result<LoopTotals> {
    let stem = cfg.run.name.as_str();
    let sys = cfg.run.units;
    write_atomic(
        &out.join(format!("{stem}.effective.toml")),
        cfg.effective_toml().as_bytes(),
    )
    .with_context(|| format!("writing into the output directory {}", out.display()))?;

    let (n, dt, t_end, every) = (cfg.num_steps(), cfg.dt(), cfg.time.t_end, cfg.output.every);
    if progress {
        eprintln!(
            "running {n} steps of dt = {} to t_end = {}, starting from {initial}",
            format(dt, Kind::Time, sys),
            format(t_end, Kind::Time, sys)
        );
    }
    let mut columns = output::LOOP_COLUMNS.to_vec();
    let mut units = output::LOOP_UNITS.to_vec();
    for o in observers.iter() {
        assert_eq!(o.columns().len(), o.units().len(), "a unit per column");
        columns.extend_from_slice(o.columns());
        units.extend_from_slice(o.units());
    }
    let mut output = RunOutput::new(out, stem, columns);
    if cfg.output.series == crate::io::config::SeriesFormat::Hdf5 {
        output = output.with_series(units, sys);
    }
    let resumed = match restart {
        Some(r) => Some(restart::restore(r, sim, observers, &mut output)?),
        None => None,
    };
    if let (None, Some(line)) = (&resumed, sim.initial_regrid()) {
        output.log_regrid(&line)?;
        if progress {
            eprintln!("{line}");
        }
    }
    let mut output_seconds = 0.0;
    if every > 0 && resumed.is_none() {
        let t0 = Instant::now();
        emit(sim, &mut output, observers, 0, 0.0, dt, start)?;
        output_seconds += t0.elapsed().as_secs_f64();
    }

    let mut watch = monitor::Watch::default();
    let mut progress_line = Progress::new(progress, n);
    let (mut step_seconds, mut max_rel_div, mut max_cfl, mut unconverged) = (0.0, 0.0, 0.0, 0);
    let (mut cell_steps, mut regrids) = (0u64, 0usize);
    let mut max_node_cfl: f64 = 0.0;
    let mut last_good = (sim.fluid().max_velocity(), sim.fluid().cfl(dt));
    let (mut first, mut start) = (1, start);
    if let Some((c, w)) = resumed {
        (first, watch) = (c.step + 1, w);
        (step_seconds, output_seconds) = (c.step_seconds, c.output_seconds);
        (cell_steps, regrids, unconverged) = (c.cell_steps, c.regrids, c.unconverged);
        (max_rel_div, max_cfl, max_node_cfl) = (c.max_rel_div, c.max_cfl, c.max_node_cfl);
        last_good = c.last_good;
        let wall = Duration::from_secs_f64(c.wall_seconds);
        start = start.checked_sub(wall).unwrap_or(start);
        if progress {
            eprintln!(
                "restarted from the checkpoint of step {} (t = {})",
                c.step,
                format(sim.fluid().time, Kind::Time, sys)
            );
        }
    }
    // the setup's temporaries (structure generation, the initial output) leave free pages
    crate::malloc::release_free_pages();
    for k in first..=n {
        let t_before = sim.fluid().time;
        let h = step_dt(k, n, sim.fluid().time, dt, t_end);
        cell_steps += level_cells(sim.fluid()).iter().sum::<u64>();
        let t0 = Instant::now();
        let report = sim.advance(h);
        step_seconds += t0.elapsed().as_secs_f64();
        let stop = |what: String, output: &RunOutput, time: f64| {
            let mut msg = format!(
                "run stopped at step {k} of {n} (t = {}): {what}",
                format(time, Kind::Time, sys)
            );
            msg += &match output.last {
                Some((s, t)) => format!(
                    ". The last good output is step {s} (t = {}) in {}",
                    format(t, Kind::Time, sys),
                    output.pvd_path().display()
                ),
                None => ". No output was written (output.every = 0 writes only the last step)"
                    .to_string(),
            };
            msg
        };
        let report = match report {
            Ok(r) => Some(r),
            Err(StepFailure::NonFinite) => None,
            Err(StepFailure::Error(e)) => {
                bail!(stop(format!("{e:#}"), &output, sim.fluid().time))
            }
        };
        let cfl = report.as_ref().map_or(f64::NAN, |r| r.fluid.cfl);
        let finite = report.is_some() && sim.fluid().is_finite();
        let sample = monitor::Sample {
            finite,
            cfl,
            node_cfl: report.as_ref().and_then(|r| r.ib).map(|f| f.node_cfl),
        };
        if let Err(alarm) = watch.check(&sample) {
            let umax = sim.fluid().max_velocity();
            let mut what = format!(
                "{alarm}{} (max velocity {}, CFL {:.4})",
                monitor::site(&*sim, &alarm, report.as_ref(), sys),
                format(umax, Kind::Velocity, sys),
                cfl
            );
            if !finite {
                what += &format!(
                    "; the step before had max velocity {}, CFL {:.4}",
                    format(last_good.0, Kind::Velocity, sys),
                    last_good.1
                );
            }
            let mut msg = stop(what, &output, sim.fluid().time);
            let now = format(dt, Kind::Time, sys);
            msg += &match (&cfg.structure, cfg.stiffness_dt()) {
                (None, _) => format!(". Reduce time.dt (now {now}) or time.cfl"),
                (Some(_), Some(rule)) => format!(
                    ". Reduce time.dt (now {now}; the stiffness rule 0.2 h_min sqrt(rho / S_max) \
                     gives {})",
                    format(rule, Kind::Time, sys)
                ),
                (Some(_), None) => format!(". Reduce time.dt (now {now})"),
            };
            bail!(msg);
        }
        let report = report.expect("a finite step has figures");
        let st = report.fluid;
        last_good = (sim.fluid().max_velocity(), st.cfl);
        if let Some(line) = &report.regrid {
            regrids += 1;
            output.log_regrid(line)?;
            progress_line.println(line);
        }
        unconverged += st.unconverged;
        if let Some(ib) = report.ib {
            max_node_cfl = max_node_cfl.max(ib.node_cfl);
        }
        max_rel_div = f64::max(max_rel_div, st.max_rel_div);
        max_cfl = f64::max(max_cfl, st.cfl);
        let view = observe::StepView {
            fluid: sim.fluid(),
            ib: sim.ib(),
            report: &report,
            dt: h,
        };
        for o in observers.iter_mut() {
            o.step(&view);
        }
        if is_output_step(k, n, every) {
            let t0 = Instant::now();
            sim.release_scratch();
            emit(sim, &mut output, observers, k, h, dt, start)?;
            crate::malloc::release_free_pages();
            output_seconds += t0.elapsed().as_secs_f64();
        }
        if cfg.checkpoint.after_step(k, t_before, sim.fluid().time) {
            let c = restart::LoopCounters {
                step: k,
                cell_steps,
                regrids,
                unconverged,
                max_rel_div,
                max_cfl,
                max_node_cfl,
                last_good,
                step_seconds,
                output_seconds,
                wall_seconds: start.elapsed().as_secs_f64(),
            };
            sim.release_scratch();
            let (path, bytes, secs) =
                restart::write(cfg, out, sim, observers, &output, &watch, &c)?;
            crate::malloc::release_free_pages();
            if progress {
                eprintln!(
                    "checkpoint {}: {bytes} bytes in {secs:.3} s",
                    path.display()
                );
            }
        }
        progress_line.tick(cfg, k, n, sim.fluid().time, h, st.cfl);
        STEP_PROBE.with(|p| {
            if let Some(p) = p.borrow_mut().as_mut() {
                p(k, n);
            }
        });
    }
    Ok(LoopTotals {
        steps: n,
        step_seconds,
        output_seconds,
        cell_steps,
        regrids,
        max_rel_div,
        final_max_rel_div: sim.fluid_mut().max_rel_div(),
        max_cfl,
        max_node_cfl,
        unconverged,
        outputs: output.written(),
        pvd: output.pvd_path().to_path_buf(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn output_steps() {
        let w: Vec<u64> = (0..=10).filter(|&k| is_output_step(k, 10, 4)).collect();
        assert_eq!(w, [0, 4, 8, 10]);
        let w: Vec<u64> = (1..=10).filter(|&k| is_output_step(k, 10, 0)).collect();
        assert_eq!(w, [10]);
    }

    #[test]
    fn last_step_lands_on_t_end() {
        assert_eq!(step_dt(3, 4, 0.3, 0.1, 0.35), 0.1);
        assert!((step_dt(4, 4, 0.3, 0.1, 0.35) - 0.05).abs() < 1e-15);
        // a float-rounded remainder keeps the exact dt (no Helmholtz rebuild)
        assert_eq!(step_dt(4, 4, 0.30000000000000004, 0.1, 0.4), 0.1);
    }

    #[test]
    fn a_progress_line_has_step_time_dt_cfl_rate_and_eta() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/cavity.toml");
        let cfg = Config::from_file(&path, &[]).unwrap();
        // 64 of 128 steps in 12.8 s: 5 steps/s, 64 more take 12.8 s
        assert_eq!(
            progress_line(&cfg, 64, 128, 1.0, 0.015625, 0.6984, 12.8),
            "step 64/128  t = 1 s  (50%)  dt = 0.015625 s  CFL 0.698  5.0 steps/s  ETA 13s"
        );
    }

    #[test]
    fn hms_formats() {
        assert_eq!(hms(5.2), "5s");
        assert_eq!(hms(125.0), "2m05s");
        assert_eq!(hms(3725.0), "1h02m05s");
    }
}
