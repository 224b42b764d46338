//! IB runs from a config: `ib_setup` on the shipped tube segment, its structure frame written
//! as `.vtp` and read back with vtkio (counts, the spring laws' tensions, strains, ids), and
//! `bolus run` of the segment (a `.pvd` of grid and structure parts, IB history columns) and
//! of a much too stiff variant that stops with the divergence message and keeps its output.

use bolus::driver::ib::structure_frame;
use bolus::driver::ib_setup;
use bolus::fiber::{image_near, SpringLaw};
use bolus::io::config::Config;
use bolus::io::vtk::{write_structure_step, VtkOptions};
use bolus::model::convert::{FAMILY_AXIAL, FAMILY_CIRCUMFERENTIAL, FAMILY_RADIAL};
use std::path::{Path, PathBuf};
use vtkio::model::{Attribute, DataSet, Vtk};
mod common;

use common::{bolus, fresh_dir, history, text};

const SEGMENT: &str = "configs/tube_segment.toml";

fn segment(overrides: &[&str]) -> Config {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Config::from_file(Path::new(env!("CARGO_MANIFEST_DIR")).join(SEGMENT), &o).unwrap()
}

/// A `.vtp` read with vtkio: points, line connectivity, named f64 / i32 arrays.
struct Vtp {
    points: Vec<[f64; 3]>,
    lines: Vec<[usize; 2]>,
    point: Vec<(String, Vec<f64>)>,
    cell: Vec<(String, Vec<f64>)>,
}

impl Vtp {
    fn read(path: &Path) -> Vtp {
        let vtk = Vtk::import(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let DataSet::PolyData { pieces, .. } = vtk.data else {
            panic!("not PolyData")
        };
        let piece = pieces
            .into_iter()
            .next()
            .unwrap()
            .into_loaded_piece_data(None)
            .unwrap();
        let p: Vec<f64> = piece.points.cast_into().unwrap();
        let (conn, offsets) = piece.lines.expect("lines").into_xml();
        assert_eq!(offsets.len() * 2, conn.len(), "two points per line");
        let arrays = |a: &[Attribute]| -> Vec<(String, Vec<f64>)> {
            a.iter()
                .map(|a| match a {
                    Attribute::DataArray(d) => (d.name.clone(), d.data.cast_into().unwrap()),
                    _ => panic!("field data"),
                })
                .collect()
        };
        Vtp {
            points: p.chunks(3).map(|c| [c[0], c[1], c[2]]).collect(),
            lines: conn
                .chunks(2)
                .map(|c| [c[0] as usize, c[1] as usize])
                .collect(),
            point: arrays(&piece.data.point),
            cell: arrays(&piece.data.cell),
        }
    }
    fn cell(&self, name: &str) -> &[f64] {
        &self.cell.iter().find(|(n, _)| n == name).expect(name).1
    }
    fn point(&self, name: &str) -> &[f64] {
        &self.point.iter().find(|(n, _)| n == name).expect(name).1
    }
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

#[test]
fn the_segment_frame_reads_back_with_the_spring_laws() {
    for law in [SpringLaw::Linear, SpringLaw::Appendix] {
        let cfg = segment(&[&format!("structure.law=\"{}\"", law.name())]);
        let mut case = ib_setup(&cfg).unwrap();
        assert_eq!(case.dt, 2.5e-4);
        let mesh = case.tube.clone().expect("a tube");
        assert_eq!(mesh.nodes.len(), 3 * 64 * 16);
        assert_eq!(case.integrator.x, mesh.nodes);
        let (frame, energy) = structure_frame(&mut case.integrator).unwrap();
        let dir = fresh_dir(law.name());
        let rel = write_structure_step(&dir, "seg", 7, &frame, &VtkOptions::default()).unwrap();
        assert_eq!(rel, PathBuf::from("seg_000007.vtp"));
        let vtp = Vtp::read(&dir.join(&rel));
        std::fs::remove_dir_all(&dir).unwrap();

        let s = &case.integrator.structure;
        assert_eq!(vtp.points.len(), 3072);
        assert_eq!(vtp.lines.len(), s.springs.len());
        // 3 rings x 64 x 16: radial 2 x 64, circumferential 3 x 64, axial 3 x 64 per section
        assert_eq!(s.springs.len(), (2 + 3 + 3) * 64 * 16);
        assert_eq!(vtp.points, case.integrator.x, "positions in full precision");
        assert_eq!(vtp.point("force").len(), 3 * 3072);
        assert_eq!(vtp.point("velocity"), vec![0.0; 3 * 3072], "fluid at rest");
        let tension = vtp.cell("tension");
        let strain = vtp.cell("strain");
        let (family, layer) = (vtp.cell("family"), vtp.cell("layer"));
        let (mut e_sum, mut wrapped, mut inner_hoop) = (0.0, 0, 0);
        for (e, sp) in s.springs.iter().enumerate() {
            assert_eq!(vtp.lines[e], [sp.i, sp.j]);
            assert_eq!(family[e], f64::from(sp.family));
            assert_eq!(layer[e], 0.0);
            let (xi, xj) = (vtp.points[sp.i], vtp.points[sp.j]);
            let l = dist(xi, image_near(xi, xj, &s.period));
            let (k, r) = (sp.stiffness, sp.rest_length);
            let stretched = l >= r || !sp.tension_only;
            let want = match (stretched, law) {
                (false, _) => 0.0,
                (true, SpringLaw::Linear) => k * (l - r),
                (true, SpringLaw::Appendix) => k * r * r * (l - r) / (l * l),
            };
            assert!(
                (tension[e] - want).abs() <= 1e-12 * k * r,
                "spring {e}: {} vs {want}",
                tension[e]
            );
            assert!((strain[e] - (l / r - 1.0)).abs() < 1e-13, "strain {e}");
            if stretched {
                e_sum += match law {
                    SpringLaw::Linear => 0.5 * k * (l - r).powi(2),
                    SpringLaw::Appendix => k * r * r * ((l / r).ln() + r / l - 1.0),
                };
            }
            if sp.family == FAMILY_AXIAL && (xi[2] - xj[2]).abs() > 1.0 {
                // the wrapping axial springs of the z-periodic segment: minimum image, at rest
                wrapped += 1;
                assert!(
                    tension[e].abs() <= 1e-12 * k * r,
                    "wrap {e}: {}",
                    tension[e]
                );
            }
            if sp.family == FAMILY_CIRCUMFERENTIAL && sp.i < 64 {
                // the inner ring of section 0, pre-dilated 1 -> 1.1: hoop strain 0.1
                inner_hoop += 1;
                assert!((strain[e] - 0.1).abs() < 1e-12, "hoop {e}: {}", strain[e]);
                assert!(tension[e] > 0.0);
            }
            if sp.family == FAMILY_RADIAL {
                assert!(sp.tension_only && strain[e] < 0.0 && tension[e] == 0.0);
            }
        }
        assert_eq!(wrapped, 3 * 64);
        assert_eq!(inner_hoop, 64);
        // beams are straight in the pre-dilated tube: the energy is the springs'
        assert!(
            (energy - e_sum).abs() <= 1e-10 * e_sum,
            "{law:?}: energy {energy} vs {e_sum}"
        );
    }
}

/// `(timestep, part, file)` of every `<DataSet>` of a `.pvd`, each file checked to exist.
fn pvd_parts(pvd: &Path) -> Vec<(f64, u32, String)> {
    let xml = std::fs::read_to_string(pvd).unwrap();
    let mut reader = quick_xml::Reader::from_str(&xml);
    let mut out = Vec::new();
    loop {
        match reader.read_event().expect("well-formed .pvd") {
            quick_xml::events::Event::Empty(e) if e.name().as_ref() == b"DataSet" => {
                let get = |k: &[u8]| {
                    let a = e.try_get_attribute(k).unwrap().expect("attribute");
                    a.unescape_value().unwrap().into_owned()
                };
                let file = get(b"file");
                assert!(
                    pvd.parent().unwrap().join(&file).is_file(),
                    "{file} missing"
                );
                out.push((
                    get(b"timestep").parse().unwrap(),
                    get(b"part").parse().unwrap(),
                    file,
                ));
            }
            quick_xml::events::Event::Eof => break,
            _ => {}
        }
    }
    out
}

#[test]
fn bolus_run_of_the_segment_writes_grid_and_structure_parts() {
    let out = fresh_dir("ibrun-segment");
    let o = bolus(&[
        "run",
        SEGMENT,
        "--out",
        out.to_str().unwrap(),
        "--set",
        "time.t_end=0.005",
        "--set",
        "output.every=10",
        "-q",
    ]);
    let (stdout, stderr) = (text(&o.stdout), text(&o.stderr));
    assert_eq!(o.status.code(), Some(0), "stderr: {stderr}");
    assert!(stdout.contains("done: 20 steps on 2048 cells"), "{stdout}");
    assert!(
        stdout.contains("structure: 3072 nodes, 8192 springs, 3072 beams, 0 targets"),
        "{stdout}"
    );
    assert!(stdout.contains("ns per node-step"), "{stdout}");
    let parts = pvd_parts(&out.join("tube_segment.pvd"));
    let want: Vec<(u64, u32, &str)> = [0, 10, 20]
        .into_iter()
        .flat_map(|k| [(k, 0, "vthb"), (k, 1, "vtp")])
        .collect();
    assert_eq!(parts.len(), want.len(), "{parts:?}");
    for ((t, part, file), (k, wpart, ext)) in parts.iter().zip(&want) {
        assert_eq!(*part, *wpart);
        assert_eq!(*file, format!("tube_segment_{k:06}.{ext}"));
        assert!((t - *k as f64 * 2.5e-4).abs() < 1e-15, "{t} at step {k}");
    }
    let vtp = Vtp::read(&out.join("tube_segment_000020.vtp"));
    assert_eq!((vtp.points.len(), vtp.lines.len()), (3072, 8192));
    let (header, rows) = history(&out);
    assert_eq!(
        header[8..],
        [
            "elastic_energy",
            "max_node_speed",
            "node_cfl",
            "max_force",
            "lumen_volume",
            "inflow_volume"
        ]
    );
    assert_eq!(rows.len(), 3);
    // the lumen starts as the inscribed 64-gon prism of radius 1.1 over the period 2, and no
    // volume is injected (no velocity face)
    let prism = 0.5 * 64.0 * 1.1f64.powi(2) * (2.0 * std::f64::consts::PI / 64.0).sin() * 2.0;
    assert!(
        (rows[0][12] - prism).abs() <= 1e-12 * prism,
        "lumen {:?}",
        rows[0]
    );
    for r in &rows {
        assert_eq!(r[13], 0.0, "inflow {r:?}");
        // a pre-dilated segment near equilibrium keeps its lumen to IB leakage, far below 1 %
        assert!((r[12] - prism).abs() <= 1e-2 * prism, "lumen {r:?}");
        // the pre-dilated tube's hoop energy, nearly at equilibrium
        assert!(r[8] > 400.0 && r[8] < 500.0, "energy {r:?}");
        assert!(r[11] > 0.0, "max force {r:?}");
    }
    assert_eq!(rows[0][9], 0.0, "at rest at step 0");
    assert!(
        rows[2][9] > 0.0 && rows[2][10] < 0.01,
        "node speed, node CFL {:?}",
        rows[2]
    );
    // VTK itself (tests/python/read_vtk.py; skipped outside CI without the wheel)
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/read_vtk.py");
    if let Some(py) = common::python::python_with("vtkmodules.vtkIOXML") {
        let r = std::process::Command::new(&py)
            .arg(&script)
            .arg(out.join("tube_segment.pvd"))
            .args(["--expect-levels", "1", "--expect-blocks", "4"])
            .args(["--expect-points", "3072", "--expect-lines", "8192"])
            .output()
            .unwrap();
        let stdout = text(&r.stdout);
        assert!(r.status.success(), "{stdout}\n{}", text(&r.stderr));
        assert_eq!(stdout.matches("part 1: ").count(), 3, "{stdout}");
        assert!(stdout.contains("OK"));
    }
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn a_much_too_large_dt_stops_naming_step_time_velocity_cfl_and_keeps_its_output() {
    let out = fresh_dir("ibrun-diverge");
    // S = 4e6 at dt = 2e-3: 80 times the stiffness rule (2.5e-5)
    let o = bolus(&[
        "run",
        SEGMENT,
        "--out",
        out.to_str().unwrap(),
        "--set",
        "structure.modulus=4e6",
        "--set",
        "time.dt=2e-3",
        "--set",
        "time.t_end=0.1",
        "--set",
        "output.every=1",
        "-q",
    ]);
    let (stdout, stderr) = (text(&o.stdout), text(&o.stderr));
    assert_eq!(
        o.status.code(),
        Some(1),
        "stdout: {stdout}\nstderr: {stderr}"
    );
    assert!(
        stdout.contains("warning    time.dt = 0.002 exceeds the stiffness rule"),
        "{stdout}"
    );
    let msg = stderr.lines().find(|l| l.starts_with("error: ")).unwrap();
    for word in [
        "run stopped at step ",
        "(t = ",
        "max velocity ",
        "CFL ",
        "The last good output is step ",
        "the stiffness rule 0.2 h_min sqrt(rho / S_max) gives 2.5e-5",
    ] {
        assert!(msg.contains(word), "{word:?} not in: {msg}");
    }
    let failed: u64 = msg["error: run stopped at step ".len()..]
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((1..50).contains(&failed), "{msg}");
    // every step before the failing one is listed with both parts; the failing one is not
    let parts = pvd_parts(&out.join("tube_segment.pvd"));
    assert_eq!(parts.len() as u64, 2 * failed, "{parts:?}");
    assert!(msg.contains(&format!("last good output is step {}", failed - 1)));
    let (_, rows) = history(&out);
    assert_eq!(rows.len() as u64, failed);
    assert!(!out.join(format!("tube_segment_{failed:06}.vtp")).exists());
    assert!(!out.join(format!("tube_segment_{failed:06}.vthb")).exists());
    let last = Vtp::read(&out.join(format!("tube_segment_{:06}.vtp", failed - 1)));
    assert!(last.points.iter().flatten().all(|v| v.is_finite()));
    std::fs::remove_dir_all(&out).unwrap();
}

/// A contracting ring given as IBAMR files beside its config: `files` resolves against the
/// config's directory, `ib_setup` reads them, a run steps and writes both parts; a malformed
/// spring file is an error naming the file and the line.
#[test]
fn an_ibamr_structure_runs_from_files_beside_the_config() {
    use bolus::fiber::{Spring, Structure};
    let dir = fresh_dir("ibrun-ibamr");
    let (n, r) = (48usize, 0.6);
    let chord = 2.0 * r * (std::f64::consts::PI / n as f64).sin();
    let mut s = Structure::default();
    for k in 0..n {
        let th = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
        s.nodes.push([r * th.cos(), r * th.sin(), 1.0]);
        s.springs
            .push(Spring::new(k, (k + 1) % n, 50.0, 0.8 * chord));
    }
    std::fs::create_dir_all(dir.join("mesh")).unwrap();
    bolus::io::ibamr::write_structure(&dir.join("mesh/ring"), &s).unwrap();
    let seg = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(SEGMENT)).unwrap();
    let (head, rest) = seg.split_once("[structure]").unwrap();
    let tail = rest.split_once("[ib]").unwrap().1;
    let text = format!("{head}[structure]\nkind = \"ibamr\"\nfiles = \"mesh/ring\"\n\n[ib]{tail}");
    let path = dir.join("ring.toml");
    std::fs::write(&path, text).unwrap();
    let o = [
        "time.dt=1e-3".to_string(),
        "time.t_end=0.01".into(),
        "output.every=5".into(),
    ];
    let cfg = Config::from_file(&path, &o).unwrap();
    let case = ib_setup(&cfg).unwrap();
    assert!(case.tube.is_none());
    assert_eq!(case.integrator.structure.springs, s.springs);
    assert_eq!(case.integrator.x, s.nodes);

    let out = dir.join("out");
    let summary = bolus::driver::run(&cfg, &out, false).unwrap();
    let st = summary.structure.expect("an IB run");
    assert_eq!(
        (summary.steps, st.nodes, st.springs, st.beams),
        (10, 48, 48, 0)
    );
    let parts = pvd_parts(&out.join("tube_segment.pvd"));
    assert_eq!(
        parts.len(),
        6,
        "steps 0, 5, 10 with two parts each: {parts:?}"
    );
    let last = Vtp::read(&out.join("tube_segment_000010.vtp"));
    let mean_r = last
        .points
        .iter()
        .map(|p| (p[0] * p[0] + p[1] * p[1]).sqrt())
        .sum::<f64>()
        / n as f64;
    // measured 0.599954 (viscosity 1 slows it)
    assert!(mean_r < r - 2e-5, "the stretched ring contracts: {mean_r}");
    assert!(last.cell("tension").iter().all(|&t| t > 0.0));

    std::fs::write(dir.join("mesh/ring.spring"), "2\n0 1 5 0.1\n").unwrap();
    let e = format!("{:#}", ib_setup(&cfg).err().expect("malformed spring file"));
    assert!(e.contains("mesh/ring.spring:1: wrong count"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}
