//! The stability watch (`driver::monitor`, docs/running.md, "The stability watch") tried both
//! ways through the `bolus` binary: healthy transients run to their end (an impulsive lid, a
//! ramped and an impulsive inflow, a tube released from pre-dilation, also at 20 times the
//! stiffness rule's step, where it is still stable), and provoked instabilities stop within a
//! few steps of their onset with a message naming the quantity, where it peaks and the step.

mod common;

use common::{bolus, fresh_dir, history, text};
use std::path::Path;
use std::process::Output;

const SEGMENT: &str = "configs/tube_segment.toml";

fn run(config: &str, out: &Path, sets: &[&str]) -> Output {
    let mut args = vec!["run", config, "-q", "--out", out.to_str().unwrap()];
    for s in sets {
        args.extend(["--set", s]);
    }
    bolus(&args)
}

/// A run that must reach its end: exit 0 and `summary.json` with `steps` steps.
fn assert_runs_to_the_end(o: &Output, out: &Path, steps: u64) {
    assert_eq!(
        o.status.code(),
        Some(0),
        "stdout: {}\nstderr: {}",
        text(&o.stdout),
        text(&o.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["steps"].as_u64(), Some(steps), "{summary}");
}

/// The `error: run stopped at step K ...` line of a stopped run and its K.
fn stop(o: &Output) -> (String, u64) {
    let stderr = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "stderr: {stderr}");
    let msg = stderr
        .lines()
        .find(|l| l.starts_with("error: run stopped at step "))
        .unwrap_or_else(|| panic!("{stderr}"))
        .to_string();
    let k = msg["error: run stopped at step ".len()..]
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    (msg, k)
}

/// The quasi-2D cavity (64 x 8 x 64 cells, periodic y, Re 100, cfl 0.5), which the
/// old "grew for 10 consecutive steps" rule stopped at step 40 (CFL 0.6562 -> 0.6683, 0.18 %
/// per step): it runs on, to 128 steps (t = 1 s, CFL about 0.69).
#[test]
fn the_quasi_2d_cavity_with_an_impulsive_lid_keeps_running() {
    let out = fresh_dir("watch-cavity");
    let o = run(
        "configs/cavity.toml",
        &out,
        &[
            "domain.cells=[64,8,64]",
            "domain.hi=[\"1 cm\",\"0.125 cm\",\"1 cm\"]",
            "boundary.y_lo=periodic",
            "boundary.y_hi=periodic",
            "time.t_end=1 s",
            "output.every=0",
        ],
    );
    assert_runs_to_the_end(&o, &out, 128);
    std::fs::remove_dir_all(&out).unwrap();
}

/// A duct whose inflow ramps up over 10 steps (`ramp = 0.3`, dt 0.03) and one whose inflow
/// starts at full speed: the CFL number rises 3.9x, 2.1x, 1.6x, ... a step from rest (falling
/// factors, algebraic growth) to 0.58 and settles at 0.50; neither is stopped.
#[test]
fn ramped_and_impulsive_inflows_keep_running() {
    for (tag, inlet) in [
        (
            "ramped",
            "boundary.x_lo={kind=\"velocity\", profile=\"duct\", mean=1, ramp=0.3}",
        ),
        (
            "impulsive",
            "boundary.x_lo={kind=\"velocity\", profile=\"duct\", mean=1}",
        ),
    ] {
        let out = fresh_dir(&format!("watch-duct-{tag}"));
        let o = run(
            "configs/duct.toml",
            &out,
            &[
                "domain.cells=[48,8,8]",
                "time.dt=0.03",
                "time.t_end=1.5",
                "output.every=10",
                inlet,
            ],
        );
        assert_runs_to_the_end(&o, &out, 50);
        let (header, rows) = history(&out);
        let cfl = header.iter().position(|h| h == "cfl").unwrap();
        let largest = rows.iter().map(|r| r[cfl]).fold(0.0, f64::max);
        // the watch had something to watch: the inflow reaches CFL 0.5 and more
        assert!(largest > 0.5, "{tag}: largest CFL {largest}");
        std::fs::remove_dir_all(&out).unwrap();
    }
}

/// The pre-dilated tube segment released (shipped config, 200 steps of the stiffness rule),
/// and the same tube 100 times stiffer at 20 times its stiffness rule's step (a warning, and
/// still stable: its CFL number wobbles between 1e-3 and 1e-2 for 400 steps).
#[test]
fn a_tube_released_from_pre_dilation_keeps_running() {
    let out = fresh_dir("watch-tube");
    let o = run(SEGMENT, &out, &["output.every=0"]);
    assert_runs_to_the_end(&o, &out, 200);
    let o = run(
        SEGMENT,
        &out,
        &[
            "structure.modulus=4e6",
            "time.dt=5e-4",
            "time.t_end=0.2",
            "output.every=0",
        ],
    );
    assert!(
        text(&o.stdout).contains("warning    time.dt = 5e-4 exceeds the stiffness rule"),
        "{}",
        text(&o.stdout)
    );
    assert_runs_to_the_end(&o, &out, 400);
    std::fs::remove_dir_all(&out).unwrap();
}

/// A lid cavity on 16^3 at a fixed dt = 0.08 s (dt / h = 1.28): the CFL number passes 1 in
/// the first steps; the run stops at the first step above 1, naming the CFL number, the face
/// velocity that sets it (level, patch, face, position) and the step, and keeps the steps
/// before it.
#[test]
fn a_cfl_above_one_stops_at_the_step_it_happens() {
    let out = fresh_dir("watch-cfl");
    let o = run(
        "configs/cavity.toml",
        &out,
        &[
            "domain.cells=[16,16,16]",
            "time.dt=0.08",
            "time.t_end=4",
            "output.every=1",
        ],
    );
    let (msg, k) = stop(&o);
    for word in [
        "the CFL number exceeds 1 (",
        "at level 0, patch ",
        "-face (",
        "position [",
        " cm",
        "max velocity ",
        &format!("The last good output is step {}", k - 1),
        "Reduce time.dt",
    ] {
        assert!(msg.contains(word), "{word:?} not in: {msg}");
    }
    // the onset: every written step (all before k) is at most 1, step k is above
    let (header, rows) = history(&out);
    let cfl = header.iter().position(|h| h == "cfl").unwrap();
    assert_eq!(rows.len() as u64, k, "one row per good step 0..k-1");
    assert!(rows.iter().all(|r| r[cfl] <= 1.0), "{rows:?}");
    assert!(k <= 5, "{msg}");
    std::fs::remove_dir_all(&out).unwrap();
}

/// The tube 100 times stiffer at 80 times its stiffness rule's step (S = 4e6, dt = 2e-3):
/// unstable from the first step (the CFL number grows 1.5x, 5.6x, 15x a step); stopped
/// within four steps, by the CFL limit, with the stiffness rule in the message.
#[test]
fn dt_far_above_the_stiffness_limit_stops_within_a_few_steps() {
    let out = fresh_dir("watch-stiff80");
    let o = run(
        SEGMENT,
        &out,
        &[
            "structure.modulus=4e6",
            "time.dt=2e-3",
            "time.t_end=0.1",
            "output.every=0",
        ],
    );
    let (msg, k) = stop(&o);
    assert!(k <= 5, "{msg}");
    for word in [
        "the CFL number exceeds 1 (",
        "at level 0, patch ",
        "the stiffness rule 0.2 h_min sqrt(rho / S_max) gives 2.5e-5",
    ] {
        assert!(msg.contains(word), "{word:?} not in: {msg}");
    }
    std::fs::remove_dir_all(&out).unwrap();
}

/// The same tube at 30 times the rule (dt = 7.5e-4): the CFL number wobbles around 1e-2 for
/// about 120 steps, then an unstable mode takes over and grows 20 % a step; unwatched, the
/// CFL number passes 1 at step 148. The growth rule stops it while the CFL number is still
/// near 1e-2, within 12 steps of the trough the growth started from.
#[test]
fn slower_geometric_growth_is_stopped_long_before_the_cfl_limit() {
    let out = fresh_dir("watch-stiff30");
    let o = run(
        SEGMENT,
        &out,
        &[
            "structure.modulus=4e6",
            "time.dt=7.5e-4",
            "time.t_end=0.2",
            "output.every=1",
        ],
    );
    let (msg, k) = stop(&o);
    for word in [
        "the CFL number grew geometrically for 6 steps",
        "not slowing down",
        "at level 0, patch ",
        "the stiffness rule",
    ] {
        assert!(msg.contains(word), "{word:?} not in: {msg}");
    }
    let (header, rows) = history(&out);
    let cfl = header.iter().position(|h| h == "cfl").unwrap();
    let c: Vec<f64> = rows.iter().map(|r| r[cfl]).collect();
    assert_eq!(c.len() as u64, k);
    // the trough the growth started from, among the 20 steps before the stop
    let from = c.len() - 20;
    let trough = (from..c.len())
        .min_by(|&a, &b| c[a].total_cmp(&c[b]))
        .unwrap();
    assert!(k - (trough as u64) <= 12, "trough at {trough}, stop at {k}");
    assert!(k > 100, "stopped in the healthy wobble: {msg}");
    // caught two orders of magnitude below the limit
    assert!(c[c.len() - 1] < 0.1, "{:?}", &c[from..]);
    std::fs::remove_dir_all(&out).unwrap();
}
