//! `bolus plot` and a run's own plots (docs/plots.md): a run killed midway is plotted from the
//! steps it wrote; a NaN a plot needs fails the plot naming the file; a finished run ends with
//! its plots and `summary.md`.

mod common;

use common::{bolus, fresh_dir, text};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The steps of `dir/<prefix><step>.csv`, sorted.
fn steps(dir: &Path, prefix: &str) -> Vec<u64> {
    let mut v: Vec<u64> = std::fs::read_dir(dir)
        .map(|d| {
            d.filter_map(|e| {
                let n = e.ok()?.file_name().to_string_lossy().to_string();
                n.strip_prefix(prefix)?.strip_suffix(".csv")?.parse().ok()
            })
            .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// Width and height of a PNG (its IHDR chunk).
fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[1..4], b"PNG", "{} is not a PNG", path.display());
    let be = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
    (be(16), be(20))
}

#[test]
fn a_killed_run_is_plotted_from_the_steps_it_wrote() {
    let dir = fresh_dir("plot-killed");
    let out = dir.join("run");
    let mut child = Command::new(env!("CARGO_BIN_EXE_bolus"))
        .args(["run", "configs/esophagus-demo.toml", "-q", "--out"])
        .arg(&out)
        .args(["--set", "time.t_end=0.5", "--set", "output.every=100"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    // five profiles: t = 0.02 s, three manometry samples
    while steps(&out.join("profiles"), "profile_").len() < 5 {
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "the run wrote too little"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it was killed"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let written = steps(&out.join("profiles"), "profile_");
    assert!(
        *written.last().unwrap() < 9882,
        "the run finished: {written:?}"
    );

    let r = bolus(&["plot", out.to_str().unwrap()]);
    assert!(r.status.success(), "{}", text(&r.stderr));
    let plots = out.join("plots");
    // the default times are 0, 1/3, 2/3 and all of the last written time: the first and the
    // last written profiles are plotted, and nothing the run did not write
    for s in [written[0], *written.last().unwrap()] {
        let p = plots.join(format!("profile_{s:06}.png"));
        assert_eq!(png_size(&p), (1000, 900), "{}", p.display());
    }
    for e in std::fs::read_dir(&plots).unwrap() {
        let n = e.unwrap().file_name().to_string_lossy().to_string();
        if let Some(s) = n
            .strip_prefix("profile_")
            .and_then(|s| s.strip_suffix(".png"))
        {
            assert!(written.contains(&s.parse().unwrap()), "{n} was not written");
        }
    }
    assert_eq!(png_size(&plots.join("hrm.png")), (1100, 700));
    assert_eq!(png_size(&plots.join("bolus_volume.png")), (1000, 560));
    let planes = steps(&out.join("slices"), "plane_");
    let p = plots.join(format!("plane_{:06}.png", planes.last().unwrap()));
    assert_eq!(png_size(&p), (1200, 1000));
    let summary = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(summary.contains("distal contractile integral"), "{summary}");

    // a NaN pressure in a profile fails the plot, naming the file
    let victim = out
        .join("profiles")
        .join(format!("profile_{:06}.csv", written.last().unwrap()));
    let csv = std::fs::read_to_string(&victim).unwrap();
    let mut lines: Vec<String> = csv.lines().map(String::from).collect();
    let names: Vec<&str> = lines[1].split(',').collect();
    let j = names.iter().position(|n| *n == "pressure_mmhg").unwrap();
    let mut row: Vec<String> = lines[5].split(',').map(String::from).collect();
    row[j] = "NaN".into();
    lines[5] = row.join(",");
    std::fs::write(&victim, lines.join("\n")).unwrap();
    let r = bolus(&["plot", out.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(1));
    let err = text(&r.stderr);
    assert!(err.contains("profile_") && err.contains("NaN"), "{err}");
}

/// `bolus run` of the demo into `out` with `--set` of each of `sets`.
fn run_demo(out: &Path, sets: &[&str]) -> std::process::Output {
    let mut args = vec!["run", "configs/esophagus-demo.toml", "-q", "--out"];
    args.push(out.to_str().unwrap());
    for s in sets {
        args.extend(["--set", s]);
    }
    bolus(&args)
}

#[test]
fn a_finished_run_ends_with_its_plots_and_summary() {
    let dir = fresh_dir("plot-finished");
    let out = dir.join("run");
    let r = run_demo(&out, &["time.t_end=0.012", "output.every=100"]);
    assert!(r.status.success(), "{}", text(&r.stderr));
    let stdout = text(&r.stdout);
    assert!(stdout.contains("## Clinical figures"), "{stdout}");
    assert!(out.join("summary.md").exists());
    assert_eq!(png_size(&out.join("plots/hrm.png")), (1100, 700));
    // a compare pair's overlays: one per chosen time of A
    let made = bolus::plot::overlay_profiles(&out, &out, ["A", "B"], &dir.join("overlay")).unwrap();
    assert_eq!(made.len(), 4, "{made:?}");
    assert_eq!(png_size(&made[3]), (1000, 900));
    // output.plots = false makes none
    let out2 = dir.join("quiet");
    let r = run_demo(&out2, &["time.t_end=0.002", "output.plots=false"]);
    assert!(r.status.success(), "{}", text(&r.stderr));
    assert!(!out2.join("plots").exists() && !out2.join("summary.md").exists());
}
