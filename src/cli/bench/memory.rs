//! The memory case of `bolus bench`: peak resident growth of a fluid-only run in a fresh process.

use crate::fluid::FluidParams;
use crate::verify::ethier_steinman;
use bolus_amr::mg::{HelmholtzOp, LevelOp, Multigrid};
use bolus_amr::{Centring, LevelData};
use serde_json::{json, Map, Value};

use crate::driver::peak_memory::status_kib;

/// Bytes of the arrays of `d` (ghosts included).
fn bytes_of(d: &LevelData) -> f64 {
    d.arrays().iter().map(|a| a.data().len() * 8).sum::<usize>() as f64
}

/// Bytes of a multigrid hierarchy's per-level x, b, r and the 6 BiCGStab vectors.
fn hierarchy_bytes(mg: &Multigrid<HelmholtzOp>) -> f64 {
    let lv: f64 = mg.ops.iter().map(|o| 3.0 * bytes_of(&o.new_data())).sum();
    lv + 6.0 * bytes_of(&mg.ops.last().expect("a level").new_data())
}

/// Build the n^3 Ethier–Steinman problem, take two steps (the first is special), and report the
/// resident-set growth; also a model: the arrays the NavierStokes and its hierarchies hold.
pub(super) fn memory_child(n: i64) -> Value {
    let rss0 = status_kib("VmRSS:").unwrap_or(f64::NAN) * 1024.0;
    let (mut ns, _es, _steps, dt) = ethier_steinman::setup(n, 32, FluidParams::default());
    let after_setup = status_kib("VmRSS:").unwrap_or(f64::NAN) * 1024.0;
    ns.step(dt, None);
    ns.step(dt, None);
    let hwm = status_kib("VmHWM:").unwrap_or(f64::NAN) * 1024.0;
    let cells = (n * n * n) as f64;
    // model: count the arrays by building the same layouts
    let level = ns.level.clone();
    let face2: f64 = (0..3)
        .map(|d| bytes_of(&LevelData::new(&level, Centring::Face(d), 2)))
        .sum();
    let cell1 = bytes_of(&LevelData::new(&level, Centring::Cell, 1));
    let pois = Multigrid::new(
        HelmholtzOp::new(
            level.clone(),
            Centring::Cell,
            0.0,
            1.0,
            ns.bc.pressure_kinds(),
        ),
        ns.params.mg.clone(),
    );
    let helm: f64 = (0..3)
        .map(|d| {
            let op = HelmholtzOp::new(
                level.clone(),
                Centring::Face(d),
                1.0,
                0.5,
                ns.bc.velocity_kinds(d),
            );
            hierarchy_bytes(&Multigrid::new(op, ns.params.mg.clone()))
        })
        .sum();
    let mut br = Map::new();
    br.insert(
        "u, n_old, n_new, rhs (4 x 3 face arrays, 2 ghosts)".into(),
        json!(4.0 * face2 / cells),
    );
    br.insert(
        "pi, phi, div (3 cell arrays, 1 ghost)".into(),
        json!(3.0 * cell1 / cells),
    );
    br.insert(
        "pressure multigrid (x, b, r per level + bottom)".into(),
        json!(hierarchy_bytes(&pois) / cells),
    );
    br.insert("3 Helmholtz multigrids".into(), json!(helm / cells));
    br.insert(
        "first-step copy of u (transient)".into(),
        json!(face2 / cells),
    );
    let model = (5.0 * face2 + 3.0 * cell1 + hierarchy_bytes(&pois) + helm) / cells;
    json!({
        "n": n,
        "cells": cells,
        "rss_start_bytes": rss0,
        "rss_after_setup_bytes": after_setup,
        "hwm_bytes": hwm,
        "peak_bytes_per_cell": (hwm - rss0) / cells,
        "setup_bytes_per_cell": (after_setup - rss0) / cells,
        "model_bytes_per_cell": model,
        "model_breakdown": Value::Object(br),
    })
}

/// Run [`memory_child`] in a fresh process of this executable and parse its JSON.
pub(super) fn memory_spawn(n: i64) -> anyhow::Result<Value> {
    let exe = std::env::current_exe()?;
    let out = std::process::Command::new(exe)
        .args(["bench", "--memory-child", &n.to_string()])
        .output()?;
    anyhow::ensure!(
        out.status.success(),
        "memory child failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    Ok(serde_json::from_slice(&out.stdout)?)
}
