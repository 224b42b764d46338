//! Plots of a run's files (docs/plots.md), made by `bolus plot OUTDIR` and at the end of a
//! run (`output.plots`), into `OUTDIR/plots`:
//!
//! - `bolus_volume.png`: the bolus volume, the volume out through the lower end and the
//!   leaked volume against time, and (dashed) the bolus's own fluid below the lower end and in
//!   the lumen by its tracers, as volumes of the initial bolus;
//! - `profile_<step>.png` at the chosen times: CSA of the lumen, of every layer and of the
//!   muscle against the sections' current heights (the lumen's for the lumen, IM and OM, the
//!   muscle's for IF, CM, LM and the muscle: the mucosa slides along the muscle), and the
//!   centreline pressure (mmHg) against z, with the contraction segment and the bolus's head
//!   and tail marked (the paper's Figs. 8, 12, 17);
//! - `hrm.png`: the simulated manometry, pressure against time and sensor height (viridis,
//!   linear between sensors), isobars at 20 and 30 mmHg, the bolus's head and tail;
//! - `plane_<step>.png` at the chosen times: `u_z` and `p` in the plane y = axis with the
//!   lumen and the outer wall (the paper's Figs. 5-6);
//!
//! and, for a `bolus compare` pair, `compare_<step>.png`: both runs' CSA and pressure
//! overlaid ([`overlay_profiles`]).

pub mod chart;
pub mod contour;
pub mod font;
pub mod map;
pub mod read;
pub mod report;

use crate::diag::clinical::{CFV_ISOBAR_MMHG, DCI_ISOBAR_MMHG};
use crate::diag::manometry::Manometry;
use anyhow::{Context, Result};
use chart::{panels_png, Marker, Panel, Series, PALETTE};
use map::{maps_png, Isoline, MapPanel, Rect, Scale};
use plotters::style::RGBColor;
use read::{RunFiles, StepFile};
use std::path::{Path, PathBuf};

/// The profiles nearest to `times` (default: 0, 1/3, 2/3 and all of the last profile's
/// time), each once, by step.
pub fn chosen_profiles<'a>(profiles: &'a [StepFile], times: Option<&[f64]>) -> Vec<&'a StepFile> {
    let Some(last) = profiles.last() else {
        return Vec::new();
    };
    let default: Vec<f64> = [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0]
        .iter()
        .map(|f| f * last.time)
        .collect();
    let mut out: Vec<&StepFile> = times
        .unwrap_or(&default)
        .iter()
        .filter_map(|&t| {
            profiles
                .iter()
                .min_by(|a, b| (a.time - t).abs().total_cmp(&(b.time - t).abs()))
        })
        .collect();
    out.sort_by_key(|f| f.step);
    out.dedup_by_key(|f| f.step);
    out
}

/// Every plot of the run `files` into `<its dir>/plots`, at the chosen `times` (default
/// [`chosen_profiles`]); returns the files made.
pub fn plot_run(files: &RunFiles, times: Option<&[f64]>) -> Result<Vec<PathBuf>> {
    let out = files.dir.join("plots");
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let name = files.name.clone();
    let mut made = Vec::new();
    if let Some(p) = volume_plot(files, &name, &out)? {
        made.push(p);
    }
    for f in chosen_profiles(&files.profiles, times) {
        let path = out.join(format!("profile_{:06}.png", f.step));
        let panels = profile_panels(files, f, &name, None)?;
        let title = format!("{name}: t = {:.3} s", f.time);
        panels_png(&path, &title, &panels, (1000, 900))?;
        made.push(path);
    }
    if let Some(m) = files.manometry.as_ref().filter(|m| m.len() >= 2) {
        let path = out.join("hrm.png");
        let front = report::run_clinical(files)
            .map(|c| c.cfv_isobar)
            .filter(|&l| l != CFV_ISOBAR_MMHG);
        hrm_plot(m, &name, &files.length_unit, front, &path)?;
        made.push(path);
    }
    for f in chosen_profiles(&files.planes, times) {
        let path = out.join(format!("plane_{:06}.png", f.step));
        plane_plot(files, f, &name, &path)?;
        made.push(path);
    }
    Ok(made)
}

/// The run's name: the `<name>.effective.toml` in `dir`, else the directory's name.
pub fn run_name(dir: &Path) -> String {
    std::fs::read_dir(dir)
        .ok()
        .and_then(|entries| {
            entries.filter_map(|e| e.ok()).find_map(|e| {
                let n = e.file_name().to_string_lossy().to_string();
                n.strip_suffix(".effective.toml").map(str::to_string)
            })
        })
        .unwrap_or_else(|| {
            dir.file_name()
                .map_or("run".into(), |n| n.to_string_lossy().into())
        })
}

/// `bolus_volume.png` of an esophagus run (`None` for a run without a bolus).
fn volume_plot(files: &RunFiles, name: &str, out: &Path) -> Result<Option<PathBuf>> {
    let h = &files.history;
    let (Some(t), Some(v)) = (h.col("time"), h.col("bolus_volume")) else {
        return Ok(None);
    };
    let u = &files.length_unit;
    let v0 = v.first().copied().unwrap_or(f64::NAN);
    let mut series = vec![Series {
        name: "bolus (lumen excess over rest)".into(),
        points: t.iter().copied().zip(v).collect(),
        color: PALETTE[0],
        dashed: false,
    }];
    for (col, label, c) in [
        (
            "end_outflow_volume",
            "out through the lower end",
            PALETTE[5],
        ),
        ("leaked_volume", "leaked through the mucosa", PALETTE[4]),
    ] {
        if let Some(y) = h.col(col) {
            series.push(Series {
                name: label.into(),
                points: t.iter().copied().zip(y).collect(),
                color: c,
                dashed: false,
            });
        }
    }
    // the bolus's own fluid by its tracers (docs/esophagus.md, "Bolus tracers"), as volumes
    // of the initial bolus
    for (col, label, c) in [
        (
            "bolus_tracers_out",
            "bolus's fluid below the lower end (tracers)",
            PALETTE[5],
        ),
        (
            "bolus_tracers_in_lumen",
            "bolus's fluid in the lumen (tracers)",
            PALETTE[0],
        ),
    ] {
        if let Some(y) = h.col(col) {
            series.push(Series {
                name: label.into(),
                points: t.iter().copied().zip(y.iter().map(|f| f * v0)).collect(),
                color: c,
                dashed: true,
            });
        }
    }
    let panel = Panel {
        title: "bolus volume".into(),
        x_label: "t (s)".into(),
        y_label: format!("volume ({u}³)"),
        series,
        ..Default::default()
    };
    let path = out.join("bolus_volume.png");
    panels_png(&path, name, &[panel], (1000, 560))?;
    Ok(Some(path))
}

/// A profile column, with the file named in the error.
fn column(f: &StepFile, name: &str) -> Result<Vec<f64>> {
    f.table
        .col(name)
        .with_context(|| format!("profile of step {}: no column {name}", f.step))
}

/// The CSA and pressure panels of profile `f`; with `other` (a second run's profile and the
/// two runs' names) both runs, the second dashed.
pub fn profile_panels(
    files: &RunFiles,
    f: &StepFile,
    name: &str,
    other: Option<(&RunFiles, &StepFile, &str)>,
) -> Result<Vec<Panel>> {
    let u = files.length_unit.clone();
    let mut csa = Panel {
        title: "cross-sectional area".into(),
        x_label: format!("z ({u})"),
        y_label: format!("CSA ({u}²)"),
        ..Default::default()
    };
    let mut pressure = Panel {
        title: "centreline pressure (relative to the ambient)".into(),
        x_label: format!("z ({u})"),
        y_label: "p (mmHg)".into(),
        ..Default::default()
    };
    let runs: Vec<(&RunFiles, &StepFile, &str, bool)> = std::iter::once((files, f, name, false))
        .chain(other.map(|(r, g, n)| (r, g, n, true)))
        .collect();
    let overlay = runs.len() > 1;
    for (run, g, n, dashed) in runs {
        let z = column(g, "z")?;
        let tag = |s: &str| {
            if overlay {
                format!("{s} ({n})")
            } else {
                s.to_string()
            }
        };
        let layers: Vec<String> = g
            .table
            .names
            .iter()
            .filter(|c| c.ends_with("_csa") && *c != "lumen_csa" && *c != "muscle_csa")
            .cloned()
            .collect();
        let mut cols = vec![("lumen_csa".to_string(), "lumen (bolus)".to_string())];
        if !overlay {
            cols.extend(
                layers
                    .iter()
                    .map(|l| (l.clone(), l.trim_end_matches("_csa").to_string())),
            );
        }
        cols.push(("muscle_csa".into(), "muscle (CM + LM)".into()));
        // the mucosa slides along the muscle: the lumen and the mucosa's layers are drawn at
        // the sections' lumen heights, the IF and the muscle at the muscle's
        let zm = g.table.col("z_muscle").unwrap_or_else(|| z.clone());
        for (i, (col, label)) in cols.iter().enumerate() {
            let at = if ["lumen_csa", "IM_csa", "OM_csa"].contains(&col.as_str()) {
                &z
            } else {
                &zm
            };
            csa.series.push(Series {
                name: tag(label),
                points: at.iter().copied().zip(column(g, col)?).collect(),
                color: PALETTE[(i + if dashed { 4 } else { 0 }) % PALETTE.len()],
                dashed,
            });
        }
        // the centreline pressure is a field of z: in height order
        let mut pz: Vec<(f64, f64)> = z.iter().copied().zip(column(g, "pressure_mmhg")?).collect();
        pz.sort_by(|a, b| a.0.total_cmp(&b.0));
        pressure.series.push(Series {
            name: tag("centreline"),
            points: pz,
            color: PALETTE[if dashed { 4 } else { 0 }],
            dashed,
        });
        if !dashed {
            let marks = markers(run, g.step);
            csa.markers = marks.clone();
            pressure.markers = marks;
        }
    }
    Ok(vec![csa, pressure])
}

/// The contraction segment's ends and the bolus's head and tail in the history row of `step`.
fn markers(files: &RunFiles, step: u64) -> Vec<Marker> {
    let h = &files.history;
    let Some(row) = h
        .col("step")
        .and_then(|s| s.iter().position(|&x| x as u64 == step))
    else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for (col, label, c) in [
        ("segment_lo_z", "contraction segment", RGBColor(213, 94, 0)),
        ("segment_hi_z", "", RGBColor(213, 94, 0)),
        ("bolus_tail_z", "bolus tail", RGBColor(0, 114, 178)),
        ("bolus_head_z", "bolus head", RGBColor(0, 158, 115)),
    ] {
        if let Some(v) = h.col(col) {
            out.push(Marker {
                name: label.into(),
                x: v[row],
                color: c,
            });
        }
    }
    out
}

/// Rows between two sensors in the manometry map.
const HRM_SUBROWS: usize = 8;

/// `hrm.png` of record `m`, with the isobars at 20 and 30 mmHg and at `front` (the isobar the
/// front velocity was taken at, when not 30 mmHg).
pub fn hrm_plot(
    m: &Manometry,
    name: &str,
    unit: &str,
    front: Option<f64>,
    path: &Path,
) -> Result<()> {
    let ns = m.z.len();
    // heights: the sensors and HRM_SUBROWS - 1 linear in between
    let mut zs = Vec::new();
    for s in 0..ns.saturating_sub(1) {
        for r in 0..HRM_SUBROWS {
            zs.push(m.z[s] + (m.z[s + 1] - m.z[s]) * r as f64 / HRM_SUBROWS as f64);
        }
    }
    zs.push(m.z[ns - 1]);
    let value = |n: usize, j: usize| -> f64 {
        let p = m.pressures(n);
        let s = (j / HRM_SUBROWS).min(ns - 1);
        if s == ns - 1 {
            return p[s];
        }
        let w = (j % HRM_SUBROWS) as f64 / HRM_SUBROWS as f64;
        (1.0 - w) * p[s] + w * p[s + 1]
    };
    let mut rects = Vec::new();
    for n in 0..m.len() {
        let t0 = if n == 0 {
            m.t[0]
        } else {
            0.5 * (m.t[n - 1] + m.t[n])
        };
        let t1 = if n + 1 == m.len() {
            m.t[n]
        } else {
            0.5 * (m.t[n] + m.t[n + 1])
        };
        for j in 0..zs.len() {
            let z0 = if j == 0 {
                zs[0]
            } else {
                0.5 * (zs[j - 1] + zs[j])
            };
            let z1 = if j + 1 == zs.len() {
                zs[j]
            } else {
                0.5 * (zs[j] + zs[j + 1])
            };
            rects.push(Rect {
                x: [t0, t1],
                y: [z0, z1],
                value: value(n, j),
            });
        }
    }
    let (lo, hi) = chart::padded_range(m.p.iter().copied(), &format!("{}", path.display()))?;
    let scale = Scale::Viridis { lo, hi };
    let isolines = [
        Some((DCI_ISOBAR_MMHG, RGBColor(255, 255, 255))),
        Some((CFV_ISOBAR_MMHG, RGBColor(230, 30, 30))),
        front.map(|l| (l, RGBColor(255, 120, 200))),
    ]
    .iter()
    .flatten()
    .map(|&(level, color)| Isoline {
        name: format!("{} mmHg", crate::io::units::format_number(level)),
        segments: contour::isoline(&m.t, &zs, value, level),
        color,
    })
    .collect();
    let path_of = |v: &[f64]| -> Vec<(f64, f64)> {
        m.t.iter()
            .copied()
            .zip(v.iter().copied())
            .filter(|p| p.1.is_finite())
            .collect()
    };
    let overlay = vec![
        Series {
            name: "bolus tail".into(),
            points: path_of(&m.tail),
            color: RGBColor(86, 180, 233),
            dashed: false,
        },
        Series {
            name: "bolus head".into(),
            points: path_of(&m.head),
            color: RGBColor(0, 158, 115),
            dashed: false,
        },
    ];
    let panel = MapPanel {
        title: format!("simulated manometry: {ns} sensors on the axis"),
        x_label: "t (s)".into(),
        y_label: format!("sensor height z ({unit}; proximal up)"),
        value_label: "p (mmHg)".into(),
        rects,
        scale,
        isolines,
        overlay,
    };
    maps_png(path, name, &[panel], (1100, 700))
}

/// `plane_<step>.png`: `u_z` and `p` in the plane through the axis, with the lumen and the
/// outer wall of the profile of the same step (when written).
fn plane_plot(files: &RunFiles, f: &StepFile, name: &str, path: &Path) -> Result<()> {
    let cells = RunFiles::plane_cells(f)?;
    let u = &files.length_unit;
    let rects = |v: &dyn Fn(&crate::diag::plane::PlaneCell) -> f64| -> Vec<Rect> {
        cells
            .iter()
            .map(|c| Rect {
                x: [c.x - 0.5 * c.dx, c.x + 0.5 * c.dx],
                y: [c.z - 0.5 * c.dz, c.z + 0.5 * c.dz],
                value: v(c),
            })
            .collect()
    };
    let axis = f
        .table
        .comments
        .first()
        .and_then(|c| c.split("axis x = ").nth(1))
        .and_then(|s| s.split(';').next())
        .and_then(|s| s.trim().parse::<f64>().ok())
        .unwrap_or(0.0);
    let mut overlay = Vec::new();
    if let Some(p) = files.profiles.iter().find(|p| p.step == f.step) {
        let z = column(p, "z")?;
        let lumen = column(p, "lumen_csa")?;
        let layers: Vec<Vec<f64>> = p
            .table
            .names
            .iter()
            .filter(|c| c.ends_with("_csa") && *c != "lumen_csa" && *c != "muscle_csa")
            .map(|c| column(p, c))
            .collect::<Result<_>>()?;
        let outer: Vec<f64> = (0..z.len())
            .map(|k| lumen[k] + layers.iter().map(|l| l[k]).sum::<f64>())
            .collect();
        for (area, label, color) in [
            (&lumen, "lumen", RGBColor(0, 0, 0)),
            (&outer, "outer wall", RGBColor(90, 90, 90)),
        ] {
            for side in [-1.0, 1.0] {
                overlay.push(Series {
                    name: if side < 0.0 {
                        label.into()
                    } else {
                        String::new()
                    },
                    points: z
                        .iter()
                        .zip(area.iter())
                        .map(|(&z, &a)| {
                            (axis + side * (a.max(0.0) / std::f64::consts::PI).sqrt(), z)
                        })
                        .collect(),
                    color,
                    dashed: false,
                });
            }
        }
    }
    let uz = MapPanel {
        title: "axial velocity u_z".into(),
        x_label: format!("x ({u})"),
        y_label: format!("z ({u})"),
        value_label: format!("u_z ({u}/s)"),
        rects: rects(&|c| c.uz),
        scale: Scale::diverging(
            cells.iter().map(|c| c.uz),
            &format!("{}: u_z", path.display()),
        )?,
        isolines: Vec::new(),
        overlay: overlay.clone(),
    };
    let p = MapPanel {
        title: "pressure p".into(),
        value_label: "p (Pa)".into(),
        rects: rects(&|c| c.p),
        scale: Scale::diverging(cells.iter().map(|c| c.p), &format!("{}: p", path.display()))?,
        overlay,
        ..uz.clone()
    };
    let title = format!("{name}: plane y = axis, t = {:.3} s", f.time);
    maps_png(path, &title, &[uz, p], (1200, 1000))
}

/// `compare_<step>.png` in `out` for the runs in `a` and `b` (named `names`): both runs' CSA
/// and pressure at the chosen times of `a`, each against `b`'s profile nearest in time.
pub fn overlay_profiles(a: &Path, b: &Path, names: [&str; 2], out: &Path) -> Result<Vec<PathBuf>> {
    let (fa, fb) = (RunFiles::read(a)?, RunFiles::read(b)?);
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let mut made = Vec::new();
    for f in chosen_profiles(&fa.profiles, None) {
        let Some(g) = chosen_profiles(&fb.profiles, Some(&[f.time]))
            .into_iter()
            .next()
        else {
            continue;
        };
        let panels = profile_panels(&fa, f, names[0], Some((&fb, g, names[1])))?;
        let path = out.join(format!("compare_{:06}.png", f.step));
        let title = format!(
            "{} (solid) and {} (dashed): t = {:.3} s / {:.3} s",
            names[0], names[1], f.time, g.time
        );
        panels_png(&path, &title, &panels, (1000, 900))?;
        made.push(path);
    }
    Ok(made)
}

/// What `bolus plot` and a run's end make of the run in `dir`: every plot ([`plot_run`]) and,
/// for an esophagus run, `dir/summary.md` ([`report::summary_md`]), written atomically;
/// returns the plots and the summary's text.
pub fn finish(dir: &Path, times: Option<&[f64]>) -> Result<(Vec<PathBuf>, Option<String>)> {
    let files = RunFiles::read(dir)?;
    let plots = plot_run(&files, times)?;
    if !matches!(
        files.config.structure,
        Some(crate::io::config::StructureSpec::Esophagus(_))
    ) {
        return Ok((plots, None));
    }
    let text = report::summary_md(&files, &plots);
    crate::io::atomic::write_atomic(&dir.join("summary.md"), text.as_bytes())
        .with_context(|| format!("writing {}", dir.join("summary.md").display()))?;
    Ok((plots, Some(text)))
}
