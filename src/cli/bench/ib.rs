//! The immersed-boundary case of `bolus bench`: the explicit midpoint step of the paper's
//! T = 0.2 dilation tube (Kou et al. 2015 §3; docs/dilation.md) at N = 40, split by phase
//! ([`IbTimers`]), with ns per node per call of spreading and interpolation.

use super::min_med;
use crate::ib::IbIntegrator;
use crate::ib::IbTimers;
use crate::verify::dilation::ConfigCase;
use serde_json::{json, Value};
use std::time::{Duration, Instant};

/// The T = 0.2, N = 40 dilation problem, pre-dilated, exactly as `bolus run
/// configs/dilation_t02_level2.toml` and `bolus verify dilation` build it: the tube
/// `1 <= r <= 1.2`, `0 <= z <= 10`, 4 rings x 128 nodes x 100 sections (51 200 nodes),
/// `linear` springs (radial tension-only), in `[-2, 2]^2 x [0, 10]` with 40 x 40 x 50 cells
/// (`h = 0.1, 0.1, 0.2`; 4 patches of 20 x 20 x 50), `rho = mu = 1`, traction on the four
/// lateral faces, walls at `z = 0, 10`, `IB_4`. Returns the integrator and the stiffness
/// `dt` (`= 1e-4`).
pub fn dilation_tube() -> anyhow::Result<(IbIntegrator, f64)> {
    let built = ConfigCase::new("dilation_t02_level2", Vec::new()).build()?;
    Ok((built.case.integrator, built.case.dt))
}

/// Per-step figures of the timed steps: min and median over steps of each phase.
pub(super) struct IbBench {
    pub(super) nodes: usize,
    pub(super) cells: usize,
    pub(super) patches: usize,
    pub(super) dt: f64,
    pub(super) steps: usize,
    /// `(name, min ms, median ms)` per step: total, force, bin (2 calls), spread, fluid,
    /// interp (3 calls), other.
    pub(super) phases: Vec<(&'static str, f64, f64)>,
    /// ns per node per call, (min, median) over steps: spread and interpolation of binned
    /// nodes, and one binning.
    pub(super) spread_ns_per_node: (f64, f64),
    pub(super) interp_ns_per_node: (f64, f64),
    pub(super) bin_ns_per_node: (f64, f64),
}

/// Build [`dilation_tube`], take `warm` steps (the fluid's first step is special), then time
/// `steps` steps one by one.
pub(super) fn ib_step(quick: bool) -> anyhow::Result<IbBench> {
    let (mut ib, dt) = dilation_tube()?;
    let (warm, steps) = if quick { (1, 3) } else { (2, 8) };
    for _ in 0..warm {
        ib.step(dt)?;
    }
    let mut per: Vec<IbTimers> = Vec::new();
    for _ in 0..steps {
        ib.timers.reset();
        ib.step(dt)?;
        per.push(ib.timers);
    }
    let nodes = ib.x.len();
    let ms = |f: &dyn Fn(&IbTimers) -> Duration| {
        min_med(per.iter().map(|t| f(t).as_secs_f64() * 1e3).collect())
    };
    let phase = |name, f: &dyn Fn(&IbTimers) -> Duration| {
        let (lo, med) = ms(f);
        (name, lo, med)
    };
    let phases = vec![
        phase("total", &|t| t.total),
        phase("force", &|t| t.force),
        phase("bin", &|t| t.bin),
        phase("spread", &|t| t.spread),
        phase("fluid", &|t| t.fluid),
        phase("interp", &|t| t.interp),
        phase("other", &|t| t.other()),
    ];
    let per_node = |f: &dyn Fn(&IbTimers) -> (Duration, u64)| {
        min_med(
            per.iter()
                .map(|t| {
                    let (d, calls) = f(t);
                    d.as_secs_f64() * 1e9 / (calls as f64 * nodes as f64)
                })
                .collect(),
        )
    };
    Ok(IbBench {
        nodes,
        cells: ib.fluid.hier.num_cells(),
        patches: ib.fluid.hier.levels[0].num_patches(),
        dt,
        steps,
        phases,
        spread_ns_per_node: per_node(&|t| (t.spread, t.spread_calls)),
        interp_ns_per_node: per_node(&|t| (t.interp, t.interp_calls)),
        bin_ns_per_node: per_node(&|t| (t.bin, t.bin_calls)),
    })
}

/// Spreading and interpolation alone, at the tube's nodes after one step (with that step's
/// forces and velocity), ns per node per call, (min, median) over repeats.
pub(super) struct TransferBench {
    pub(super) nodes: usize,
    /// `spread` and `interpolate`, placement and binning included.
    pub(super) spread: (f64, f64),
    pub(super) interp: (f64, f64),
    /// The parts: `place` with `bin`, `spread_binned`, `interpolate_binned`.
    pub(super) bin: (f64, f64),
    pub(super) spread_binned: (f64, f64),
    pub(super) interp_binned: (f64, f64),
}

pub(super) fn ib_transfer(quick: bool) -> anyhow::Result<TransferBench> {
    let (mut ib, dt) = dilation_tube()?;
    ib.step(dt)?;
    let reps = if quick { 5 } else { 15 };
    let xs = ib.x.clone();
    let fs = ib.core.forces().to_vec();
    let n = xs.len() as f64;
    let time = |f: &mut dyn FnMut()| {
        f();
        let v = (0..reps)
            .map(|_| {
                let t0 = Instant::now();
                f();
                t0.elapsed().as_secs_f64() * 1e9 / n
            })
            .collect();
        min_med(v)
    };
    let tr = &ib.transfer;
    let u = &ib.fluid.u;
    let width = &ib.interaction.width;
    let spread = time(&mut || {
        let place = tr.place(&xs, width);
        std::hint::black_box(tr.spread(&place, &xs, &fs));
    });
    let interp = time(&mut || {
        let place = tr.place(&xs, width);
        std::hint::black_box(tr.interpolate(&place, u, &xs));
    });
    let place = tr.place(&xs, width);
    let bins = tr.bin(&place, &xs);
    let bin = time(&mut || {
        let place = tr.place(&xs, width);
        std::hint::black_box(tr.bin(&place, &xs));
    });
    let spread_binned = time(&mut || {
        std::hint::black_box(tr.spread_binned(&place, &bins, &fs));
    });
    let interp_binned = time(&mut || {
        std::hint::black_box(tr.interpolate_binned(&place, &bins, u));
    });
    Ok(TransferBench {
        nodes: xs.len(),
        spread,
        interp,
        bin,
        spread_binned,
        interp_binned,
    })
}

impl TransferBench {
    pub(super) fn json(&self, threads: usize) -> Value {
        let f = |(lo, med): (f64, f64)| json!({"ns_per_node": lo, "ns_per_node_median": med});
        json!({
            "threads": threads,
            "nodes": self.nodes,
            "spread": f(self.spread),
            "interpolate": f(self.interp),
            "bin_nodes": f(self.bin),
            "spread_binned": f(self.spread_binned),
            "interpolate_binned": f(self.interp_binned),
        })
    }

    pub(super) fn print(&self, threads: usize) {
        let f = |(lo, med): (f64, f64)| format!("{lo:.1} (median {med:.1})");
        println!(
            "transfer dilation T=0.2 N=40 ({} nodes) threads {threads}: ns/node/call spread {}, interpolate {}; of which bin_nodes {}, spread_binned {}, interpolate_binned {}",
            self.nodes,
            f(self.spread),
            f(self.interp),
            f(self.bin),
            f(self.spread_binned),
            f(self.interp_binned)
        );
    }
}

impl IbBench {
    pub(super) fn json(&self, threads: usize) -> Value {
        let ph: serde_json::Map<String, Value> = self
            .phases
            .iter()
            .map(|(k, lo, med)| (k.to_string(), json!({"ms": lo, "ms_median": med})))
            .collect();
        json!({
            "case": "dilation T=0.2 N=40 pre-dilated, IB_4",
            "threads": threads,
            "nodes": self.nodes,
            "cells": self.cells,
            "patches": self.patches,
            "dt": self.dt,
            "steps_timed": self.steps,
            "ms_per_step": Value::Object(ph),
            "spread_ns_per_node": self.spread_ns_per_node.0,
            "spread_ns_per_node_median": self.spread_ns_per_node.1,
            "interp_ns_per_node": self.interp_ns_per_node.0,
            "interp_ns_per_node_median": self.interp_ns_per_node.1,
            "bin_ns_per_node": self.bin_ns_per_node.0,
            "bin_ns_per_node_median": self.bin_ns_per_node.1,
        })
    }

    pub(super) fn print(&self, threads: usize) {
        let total = self.phases[0].1;
        let parts: Vec<String> = self.phases[1..]
            .iter()
            .map(|(k, lo, med)| format!("{k} {lo:.1} ({med:.1})"))
            .collect();
        println!(
            "ib     dilation T=0.2 N=40 ({} nodes, {} cells, {} patches, dt {:.1e}) threads {threads}: {total:.1} ms/step (median {:.1}); ms/step min (median): {}",
            self.nodes,
            self.cells,
            self.patches,
            self.dt,
            self.phases[0].2,
            parts.join(", ")
        );
        println!(
            "  ns/node/call threads {threads}: spread {:.1} (median {:.1}), interpolate {:.1} (median {:.1}), binning {:.1} (median {:.1}; 2 per step, shared by the spread and 2 of the 3 interpolations); target <= 250 on 1 thread",
            self.spread_ns_per_node.0,
            self.spread_ns_per_node.1,
            self.interp_ns_per_node.0,
            self.interp_ns_per_node.1,
            self.bin_ns_per_node.0,
            self.bin_ns_per_node.1
        );
    }
}
