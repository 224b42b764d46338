//! The memory case of `bolus bench`: peak resident growth of a fluid-only run in a fresh process.

use crate::fluid::FluidParams;
use crate::verify::ethier_steinman;
use serde_json::{json, Value};

use crate::driver::peak_memory::status_kib;

/// Build the n^3 Ethier–Steinman problem (one level), take two steps (the first is special),
/// and report the resident-set growth.
pub(super) fn memory_child(n: i64) -> Value {
    let rss0 = status_kib("VmRSS:").unwrap_or(f64::NAN) * 1024.0;
    let (mut ns, _es, _steps, dt) = ethier_steinman::setup(n, 32, FluidParams::default());
    let after_setup = status_kib("VmRSS:").unwrap_or(f64::NAN) * 1024.0;
    ns.step(dt, None);
    ns.step(dt, None);
    let hwm = status_kib("VmHWM:").unwrap_or(f64::NAN) * 1024.0;
    let cells = (n * n * n) as f64;
    json!({
        "n": n,
        "cells": cells,
        "rss_start_bytes": rss0,
        "rss_after_setup_bytes": after_setup,
        "hwm_bytes": hwm,
        "peak_bytes_per_cell": (hwm - rss0) / cells,
        "setup_bytes_per_cell": (after_setup - rss0) / cells,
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
