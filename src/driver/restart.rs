//! Checkpoints in the run loop (docs/checkpoints.md): what the loop adds to the state
//! holders' arrays (its own counters, the watch), writing one after a step, and restoring all
//! of it before the first step of a restart.

use super::monitor::Watch;
use super::observe::Observer;
use super::output::RunOutput;
use super::Simulation;
use crate::io::checkpoint::{self, StateReader, StateWriter};
use crate::io::config::Config;
use anyhow::{Context, Result};
use std::path::Path;
use std::time::Instant;

/// The loop's running figures of the steps so far (the summary's), saved with the state.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct LoopCounters {
    pub step: u64,
    pub cell_steps: u64,
    pub regrids: usize,
    pub unconverged: u64,
    pub max_rel_div: f64,
    pub max_cfl: f64,
    pub max_node_cfl: f64,
    /// Max velocity and CFL after the last accepted step.
    pub last_good: (f64, f64),
    /// Wall time of the steps, of the output steps and of the run so far (`timing.*`: not
    /// part of the bit-for-bit state).
    pub step_seconds: f64,
    pub output_seconds: f64,
    pub wall_seconds: f64,
}

impl LoopCounters {
    fn save(&self, w: &mut StateWriter) {
        w.u64("loop.step", self.step);
        w.u64s(
            "loop.counters",
            &[self.cell_steps, self.regrids as u64, self.unconverged],
        );
        w.f64s(
            "loop.figures",
            &[
                self.max_rel_div,
                self.max_cfl,
                self.max_node_cfl,
                self.last_good.0,
                self.last_good.1,
            ],
        );
        w.f64s(
            "timing.seconds",
            &[self.step_seconds, self.output_seconds, self.wall_seconds],
        );
    }
    fn restore(r: &StateReader) -> Result<Self> {
        let c = r.u64s_len("loop.counters", 3)?;
        let f = r.f64s_len("loop.figures", 5)?;
        let s = r.f64s_len("timing.seconds", 3)?;
        Ok(LoopCounters {
            step: r.u64("loop.step")?,
            cell_steps: c[0],
            regrids: c[1] as usize,
            unconverged: c[2],
            max_rel_div: f[0],
            max_cfl: f[1],
            max_node_cfl: f[2],
            last_good: (f[3], f[4]),
            step_seconds: s[0],
            output_seconds: s[1],
            wall_seconds: s[2],
        })
    }
}

/// Writes the checkpoint after step `c.step` of the run `cfg` into its checkpoint directory
/// (of the output `out`), keeping `checkpoint.keep`; returns the file, its bytes and the
/// seconds it took.
pub(crate) fn write(
    cfg: &Config,
    out: &Path,
    sim: &dyn Simulation,
    observers: &[&mut dyn Observer],
    output: &RunOutput,
    watch: &Watch,
    c: &LoopCounters,
) -> Result<(std::path::PathBuf, u64, f64)> {
    let t0 = Instant::now();
    let dir = cfg.checkpoint.dir_for(out);
    let (path, bytes) = checkpoint::write(
        &dir,
        c.step,
        sim.fluid().time,
        &cfg.effective_toml(),
        cfg.checkpoint.keep,
        cfg.checkpoint.format,
        |w| {
            c.save(w);
            let (cfl, node_cfl) = watch.state();
            w.f64s("loop.watch.cfl", cfl);
            w.f64s("loop.watch.node_cfl", node_cfl);
            sim.save_state(w);
            for (i, o) in observers.iter().enumerate() {
                o.save(w, &format!("obs.{i}"));
            }
            output.save_state(w);
        },
    )
    .with_context(|| format!("writing the checkpoint of step {}", c.step))?;
    Ok((path, bytes, t0.elapsed().as_secs_f64()))
}

/// Restores the whole run of the checkpoint `r`: the simulation, every observer (in the
/// order given, as saved), the output's series and history, the watch; returns the loop's
/// counters (`step` is the checkpoint's).
pub(crate) fn restore(
    r: &StateReader,
    sim: &mut dyn Simulation,
    observers: &mut [&mut dyn Observer],
    output: &mut RunOutput,
) -> Result<(LoopCounters, Watch)> {
    let c = LoopCounters::restore(r)?;
    sim.restore_state(r)?;
    for (i, o) in observers.iter_mut().enumerate() {
        o.restore(r, &format!("obs.{i}"))?;
    }
    output.restore_state(r)?;
    let watch = Watch::from_state(r.f64s("loop.watch.cfl")?, r.f64s("loop.watch.node_cfl")?);
    Ok((c, watch))
}

/// Reads the checkpoint `path` names (a file, or the latest in a directory) and checks that
/// `cfg` may continue it: format, code version, and the physics keys of the config
/// ([`checkpoint::compat`]). Errors name the file.
pub fn load(path: &Path, cfg: &Config) -> Result<StateReader> {
    let file = checkpoint::resolve(path)?;
    let r = checkpoint::read(&file)?;
    checkpoint::compat::check(&r.config, cfg)
        .with_context(|| format!("restarting from {}", file.display()))?;
    Ok(r)
}
