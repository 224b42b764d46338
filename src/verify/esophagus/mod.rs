//! `bolus verify esophagus`: the demo's transport judged by the figures
//! (docs/esophagus.md, "Verification"): the shipped `configs/esophagus-demo.toml` (embedded),
//! run as `bolus run` builds it, sampled every output step of the config.
//!
//! - `bolus_volume_max_rel_change`: `max |V - V(0)| / V(0)` until the bolus's head reaches the
//!   body's lower end, `V` the lumen's excess over rest in the body (above an open lower
//!   end's outlet; docs/esophagus.md, "Bolus volume"); `tube_volume_max_rel_change`, the same
//!   of the whole tube until the head reaches its lower end, is reported;
//! - `leak_max_rel`: the volume that crossed the lumen's wall ([`crate::diag::EndCaps`]) over
//!   `V(0)`, largest over the same samples;
//! - `bolus_speed_over_wave_speed`: the centroid's least-squares speed from the first sample
//!   with the contraction on the tube to the head's arrival, over the wave speed;
//! - `peak_in_contraction`: at every sample from the whole CM segment's being on the tube
//!   (`t0 + dL / c`) to the head's arrival, the centreline pressure maximum inside the CM
//!   segment and above the bolus's tail (one level-0 cell of slack in z);
//! - `four_stages`: rest, dilation, contraction, relaxation of the lumen at the height midway
//!   between the lower end and the bolus's initial head ([`figures::four_stages`]);
//! - `emptied_fraction`: the share of the bolus's tracers ([`crate::diag::BolusTracers`]) below
//!   the tube's lower end at `t_end`; `lumen_emptied_fraction`, `1 - V(t_end) / V(0)`, reported.
pub mod figures;

use super::{Figures, Report};
use crate::diag::esophagus::EsophagusGeometry;
use crate::diag::{BolusTracers, EndCaps, Lumen};
use crate::driver::{esophagus_geometry, ib_setup};
use crate::io::config::{Config, StructureSpec};
use anyhow::Context;
use figures::Sample;
use std::fmt::Write;

/// The demo's config text (`configs/esophagus-demo.toml`, the default run).
pub const DEMO: &str = crate::io::config::DEFAULT_CONFIG_TOML;

/// Bounds of the demo's figures (docs/esophagus.md, "Verification").
pub const MAX_VOLUME_REL_CHANGE: f64 = 0.01;
/// The bolus must keep up with the wave: its speed over the wave's at least this.
pub const MIN_SPEED_RATIO: f64 = 0.7;
/// Share of the bolus that must have left the lower end by `t_end`.
pub const MIN_EMPTIED: f64 = 0.8;

/// End of the CI-sized (`--quick`) run: the demo's first 0.15 s, the bolus carried down but
/// not yet at the lower end (the window of the regression tests).
pub const QUICK_T_END: f64 = 0.15;

/// The overrides of the CI-sized run: the demo cut at [`QUICK_T_END`], sampled every 250
/// steps.
pub fn overrides(quick: bool) -> Vec<String> {
    if quick {
        vec![
            format!("time.t_end={QUICK_T_END}"),
            "output.every=250".into(),
        ]
    } else {
        Vec::new()
    }
}

/// One run of the demo, sampled.
pub struct Run {
    pub samples: Vec<Sample>,
    /// The bolus's tracers: how many, and the fluid volume they stand for (length³).
    pub tracers: usize,
    pub tracer_volume: f64,
    /// Wave speed of the CM contraction (length/time).
    pub wave_speed: f64,
    /// When the whole CM segment is on the tube, `t0 + dL / c`.
    pub wave_full_time: f64,
    /// Level-0 z cell size (the slack of the pressure-peak test).
    pub dz_cell: f64,
    pub steps: u64,
    pub wall_seconds: f64,
    pub nodes: usize,
    pub cells: usize,
}

/// Runs `config` (an esophagus with a bolus) to `time.t_end`, sampling every
/// `output.every` steps and at the end.
pub fn run(config: &Config) -> anyhow::Result<Run> {
    let start = std::time::Instant::now();
    let Some(StructureSpec::Esophagus(e)) = &config.structure else {
        anyhow::bail!("verify esophagus needs [structure] kind = \"esophagus\"");
    };
    let spec = e.spec.clone();
    let bolus = spec
        .bolus
        .context("verify esophagus needs [structure.bolus]")?;
    let cm = spec
        .muscles
        .cm
        .context("verify esophagus needs the CM contraction on")?;
    let mut case = ib_setup(config)?;
    let mesh = case
        .esophagus
        .take()
        .context("an esophagus case has a mesh")?;
    let geometry = esophagus_geometry(config, mesh).context("an esophagus geometry")?;
    let it = &mut case.integrator;
    let tube = &geometry.mesh.tube;
    let lumen = Lumen::new(tube, e.center, &it.x, 0.0);
    let mut caps = EndCaps::new(tube, it)?;
    let spacing = crate::diag::tracers::SPACING_CELLS
        * config.dx().iter().copied().fold(f64::INFINITY, f64::min);
    let mut tracers = BolusTracers::new(tube, &geometry.lumen_rest_area, e.center, it, spacing)?;
    let watch_z = e.z0 + 0.5 * bolus.z_bottom;
    let dt = case.dt;
    let steps = (config.time.t_end / dt - 1e-9).ceil() as u64;
    let every = config.output.every.max(1);
    let mut samples = vec![sample(&geometry, it, &lumen, &caps, &tracers, watch_z)];
    for s in 1..=steps {
        it.step(dt)?;
        caps.advance(it, dt)?;
        tracers.advance(it, dt)?;
        if s % every == 0 || s == steps {
            samples.push(sample(&geometry, it, &lumen, &caps, &tracers, watch_z));
        }
    }
    Ok(Run {
        samples,
        tracers: tracers.x.len(),
        tracer_volume: tracers.volume(),
        wave_speed: cm.wave.speed,
        wave_full_time: cm.wave.t0 + cm.wave.segment / cm.wave.speed,
        dz_cell: config.dx()[2],
        steps,
        wall_seconds: start.elapsed().as_secs_f64(),
        nodes: it.x.len(),
        cells: it.fluid.hier.levels.iter().map(|l| l.num_cells()).sum(),
    })
}

fn sample(
    geo: &EsophagusGeometry,
    it: &crate::ib::IbIntegrator,
    lumen: &Lumen,
    caps: &EndCaps,
    tracers: &BolusTracers,
    watch_z: f64,
) -> Sample {
    let prof = geo.profile(&it.x, &it.fluid, it.time);
    let f = geo.figures(&prof);
    let rows = &prof.rows;
    let by = |z: f64, key: fn(&crate::diag::esophagus::ProfileRow) -> f64| {
        rows.iter()
            .position(|r| key(r) >= z)
            .unwrap_or(rows.len() - 1)
    };
    let kl = by(watch_z, |r| r.z);
    let km = by(watch_z, |r| r.z_muscle);
    let volume = lumen.columns(&it.x).volume;
    Sample {
        time: it.time,
        volume: f.volume,
        body_volume: f.body_volume,
        centroid: f.centroid,
        head: f.head,
        tail: f.tail,
        p_max_z: f.p_max_z,
        segment: f.segment,
        at_lower_end: f.at_lower_end,
        at_body_end: f.at_body_end,
        watch_lumen: rows[kl].lumen,
        watch_rest: geo.lumen_rest_area[kl],
        watch_activation: rows[km].activation[0],
        watch_muscle: rows[km].muscle,
        leaked: -(volume - lumen.volume0) - caps.outflow,
        tracers: tracers.shares(&it.x),
    }
}

/// The figures of a finished run, with the verdict. A `partial` run (the quick one, cut
/// before the bolus reaches the lower end) is judged on the volume, the speed and the
/// pressure peak only (the peak when it reaches the established contraction, else `null`);
/// its stages and emptying are reported, not judged. A stage not found has a `null` time, a
/// bolus that did not reach the lower end a `null` `t_reach_lower_end`.
pub fn judge(r: &Run, partial: bool) -> (bool, Figures, String) {
    use figures::*;
    let s = &r.samples;
    let tol = r.dz_cell;
    let end = reach_index(s);
    let body_end = body_reach_index(s);
    let vol = max_rel_volume_change(s, body_end);
    let leak = max_rel_leak(s, body_end);
    let ratio = speed_ratio(s, wave_on_index(s), end, r.wave_speed);
    let (peak, judged) = peak_in_contraction(s, established_index(s, r.wave_full_time), end, tol);
    // the watched section must open by at least 30 % of the initial bolus's mean excess CSA
    let min_peak = 0.3 * s[0].volume / (s[0].tail - s[0].head);
    let (stages, found) = four_stages(s, min_peak);
    let emptied = emptied_fraction(s);
    let lumen_emptied = lumen_emptied_fraction(s);
    let last = s[s.len() - 1].tracers;
    // a partial run may end before the contraction is established: its peak is then not
    // judged (reported as null)
    let peak_judged = judged > 0 || !partial;
    let pass = vol <= MAX_VOLUME_REL_CHANGE
        && ratio >= MIN_SPEED_RATIO
        && (peak || !peak_judged)
        && (partial || (stages && emptied >= MIN_EMPTIED));
    let t = |i: Option<usize>| i.map_or(f64::NAN, |i| s[i].time);
    let t_reach = s.get(body_end).map_or(f64::NAN, |x| x.time);
    let mut fig = Figures::new();
    fig.put("bolus_volume_max_rel_change", vol)
        .put("leak_max_rel", leak)
        .put("bolus_speed_over_wave_speed", ratio)
        .put("peak_in_contraction", peak_judged.then_some(peak))
        .put("peak_samples_judged", judged)
        .put("four_stages", stages)
        .put("stage_times", found.map(|i| i.map(|i| s[i].time)))
        .put("emptied_fraction", emptied)
        .put("lumen_emptied_fraction", lumen_emptied)
        .put("tracers", r.tracers)
        .put("tracer_volume", r.tracer_volume)
        .put("tracers_in_lumen", last.in_lumen)
        .put("tracers_elsewhere", last.elsewhere)
        .put("partial", partial)
        .put("t_reach_lower_end", s.get(end).map(|x| x.time))
        .put("t_reach_body_end", s.get(body_end).map(|x| x.time))
        .put(
            "tube_volume_max_rel_change",
            tube_volume_max_rel_change(s, end),
        )
        .put("bolus_volume_initial", s[0].volume)
        .put("steps", r.steps)
        .put("wall_seconds", r.wall_seconds)
        .put("nodes", r.nodes)
        .put("cells", r.cells);
    let mut text = String::new();
    let _ = writeln!(
        text,
        "esophagus demo: {} nodes, {} cells, {} steps, {:.1} s",
        r.nodes, r.cells, r.steps, r.wall_seconds
    );
    let _ = writeln!(
        text,
        "{:>8} {:>9} {:>9} {:>8} {:>8} {:>8} {:>8} {:>8} {:>9} {:>7} {:>7}",
        "t",
        "volume",
        "centroid",
        "head",
        "tail",
        "p_max_z",
        "seg_lo",
        "seg_hi",
        "leaked",
        "tr_out",
        "tr_lum"
    );
    for x in s {
        let _ = writeln!(
            text,
            "{:>8.4} {:>9.3} {:>9.3} {:>8.3} {:>8.3} {:>8.3} {:>8.3} {:>8.3} {:>9.3} {:>7.3} {:>7.3}",
            x.time,
            x.volume,
            x.centroid,
            x.head,
            x.tail,
            x.p_max_z,
            x.segment[0],
            x.segment[1],
            x.leaked,
            x.tracers.out,
            x.tracers.in_lumen
        );
    }
    let _ = writeln!(
        text,
        "bolus volume (body) max rel change {vol:.4} (<= {MAX_VOLUME_REL_CHANGE}) until the head \
         reaches the body's lower end, t = {t_reach:.3}; leak max {leak:.4} of the bolus"
    );
    let _ = writeln!(
        text,
        "bolus speed / wave speed {ratio:.3} (>= {MIN_SPEED_RATIO}); pressure peak in the \
         contraction behind the tail: {} ({judged} samples from t = {:.3})",
        if peak_judged {
            peak.to_string()
        } else {
            "not judged".to_string()
        },
        r.wave_full_time
    );
    let _ = writeln!(
        text,
        "four stages: {stages} (at t = {:.3}, {:.3}, {:.3}, {:.3}); emptied {emptied:.3} (>= {MIN_EMPTIED}) \
         of the bolus's tracers below the lower end, {:.3} in the lumen, {:.3} elsewhere; \
         the lumen's excess volume down by {lumen_emptied:.3}",
        t(found[0]),
        t(found[1]),
        t(found[2]),
        t(found[3]),
        last.in_lumen,
        last.elsewhere
    );
    (pass, fig, text)
}

/// `bolus verify esophagus [--quick]`.
pub fn report(quick: bool) -> anyhow::Result<super::Report> {
    let origin = "configs/esophagus-demo.toml (built in)";
    let config = Config::from_str(DEMO, origin, &overrides(quick))?;
    let r = run(&config)?;
    let (pass, figures, mut text) = judge(&r, quick);
    if quick {
        text.push_str(
            "quick: the demo's first 0.15 s; four stages and emptying reported, not judged\n",
        );
    }
    Ok(Report::new("esophagus", pass, figures, text))
}
