//! Progress of `bolus run` when stderr is not a terminal (captured): periodic lines with the
//! step, simulated time, dt, CFL, steps/s and ETA, always one at the last step; `--quiet` and
//! `-q` silence them (docs/running.md, "Progress and summary").

mod common;

use common::{bolus, fresh_dir, text};

fn cavity(out: &std::path::Path, quiet: Option<&str>) -> (String, String) {
    let mut args = vec![
        "run",
        "configs/cavity.toml",
        "--out",
        out.to_str().unwrap(),
        "--set",
        "domain.cells=[8,8,8]",
        "--set",
        "time.t_end=0.5 s",
        "--set",
        "output.every=0",
    ];
    args.extend(quiet);
    let o = bolus(&args);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    (text(&o.stdout), text(&o.stderr))
}

#[test]
fn a_captured_run_prints_progress_lines_with_every_field() {
    let out = fresh_dir("progress-lines");
    let (_, stderr) = cavity(&out, None);
    // 8^3: dt = 0.5 x (1/8) / 1 = 0.0625 s, 8 steps to 0.5 s; the last step always reports
    let last = stderr
        .lines()
        .find(|l| l.starts_with("step 8/8  "))
        .unwrap_or_else(|| panic!("no last progress line in: {stderr}"));
    let fields: Vec<&str> = last.split("  ").collect();
    assert_eq!(fields[0], "step 8/8", "{last}");
    assert_eq!(fields[1], "t = 0.5 s", "{last}");
    assert_eq!(fields[2], "(100%)", "{last}");
    assert_eq!(fields[3], "dt = 0.0625 s", "{last}");
    assert!(fields[4].starts_with("CFL 0."), "{last}");
    assert!(fields[5].ends_with(" steps/s"), "{last}");
    let rate: f64 = fields[5].trim_end_matches(" steps/s").parse().unwrap();
    assert!(rate > 0.0, "{last}");
    assert_eq!(fields[6], "ETA 0s", "{last}");
    // no terminal bar escape codes in captured output
    assert!(!stderr.contains('\u{1b}'), "{stderr:?}");
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn quiet_silences_progress() {
    for flag in ["--quiet", "-q"] {
        let out = fresh_dir("progress-quiet");
        let (stdout, stderr) = cavity(&out, Some(flag));
        assert!(!stderr.contains("step "), "{flag}: {stderr}");
        assert!(!stderr.contains("running "), "{flag}: {stderr}");
        // the summary still goes to stdout
        assert!(stdout.contains("done: 8 steps"), "{flag}: {stdout}");
        std::fs::remove_dir_all(&out).unwrap();
    }
}
