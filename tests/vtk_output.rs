//! ParaView output through the public API: a two-level example, read back with vtkio and (the
//! `outside_reader_*` tests; in CI always, elsewhere when `$PYTHON` has `vtk`) with VTK
//! itself via `tests/python/read_vtk.py`.

use bolus::amr::{Centring, Geometry, IBox, IntVect, LevelData, PatchLevel};
use bolus::io::vtk::{write_step, LevelOutput, PvdSeries, LEVEL, PATCH_ID};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;

mod common;
use common::{fresh_dir, python};
use vtkio::model::{Attribute, DataSet, Vtk};

fn field(level: &Arc<PatchLevel>, c: Centring, f: impl Fn([f64; 3]) -> f64) -> LevelData {
    let mut ld = LevelData::new(level, c, 1);
    for p in 0..ld.num_patches() {
        let a = ld.patch_mut(p);
        for q in a.valid().iter() {
            a.set(q[0], q[1], q[2], f(level.geom.position(q, c)));
        }
    }
    ld
}

/// Level 0: `[0,1] x [0,1] x [0,2]`, 4x4x4 cells (dz = 2 dx) in two patches split along x.
/// Level 1: refined by 2, one box over coarse cells `[1,2]^3` (8 coarse cells, 64 fine).
fn two_levels() -> [Arc<PatchLevel>; 2] {
    let g0 = Geometry::new([4, 4, 4], [0.0; 3], [1.0, 1.0, 2.0], [false; 3]);
    let g1 = g0.refine(IntVect::splat(2));
    let l0 = PatchLevel::new(
        g0,
        vec![
            IBox::new(IntVect::new(0, 0, 0), IntVect::new(1, 3, 3)),
            IBox::new(IntVect::new(2, 0, 0), IntVect::new(3, 3, 3)),
        ],
    );
    let l1 = PatchLevel::new(g1, vec![IBox::new(IntVect::splat(2), IntVect::splat(5))]);
    [l0, l1]
}

/// Writes steps 0 and 1 (times 0 and 0.5) of the two-level example into `dir` with a
/// pressure-like `p = x + 10 y + 100 z + t` and velocity `u = (1 + x, 2 y, -z)` from faces.
/// Returns the `.pvd` path.
fn write_example(dir: &Path) -> PathBuf {
    let levels = two_levels();
    let mut series = PvdSeries::new(dir.join("two_level.pvd"));
    for (step, t) in [(0u64, 0.0), (1, 0.5)] {
        let data: Vec<(LevelData, [LevelData; 3])> = levels
            .iter()
            .map(|l| {
                let p = field(l, Centring::Cell, |x| x[0] + 10.0 * x[1] + 100.0 * x[2] + t);
                let u = [
                    field(l, Centring::Face(0), |x| 1.0 + x[0]),
                    field(l, Centring::Face(1), |x| 2.0 * x[1]),
                    field(l, Centring::Face(2), |x| -x[2]),
                ];
                (p, u)
            })
            .collect();
        let outs: Vec<LevelOutput> = levels
            .iter()
            .zip(&data)
            .map(|(l, (p, u))| {
                LevelOutput::new(l)
                    .scalar("p", p)
                    .vector("u", [&u[0], &u[1], &u[2]])
            })
            .collect();
        let f = write_step(dir, "two_level", step, &outs).unwrap();
        series.push(t, f).unwrap();
    }
    series.path().to_path_buf()
}

#[test]
fn two_level_example_reads_back_with_vtkio() {
    let dir = fresh_dir("vtk-two-level");
    let pvd = write_example(&dir);
    let pvd_text = std::fs::read_to_string(&pvd).unwrap();
    assert_eq!(pvd_text.matches("<DataSet ").count(), 2);
    let vthb = std::fs::read_to_string(dir.join("two_level_000001.vthb")).unwrap();
    assert!(vthb.contains(r#"<Block level="1" spacing="0.125 0.125 0.25">"#));
    assert!(vthb.contains(r#"amr_box="2 5 2 5 2 5" file="two_level_000001/L1/b0.vti""#));

    let vtk = Vtk::import(dir.join("two_level_000001/L1/b0.vti")).unwrap();
    let DataSet::ImageData {
        extent,
        origin,
        spacing,
        pieces,
        ..
    } = vtk.data
    else {
        panic!("not ImageData")
    };
    assert_eq!(extent.into_ranges(), [2..=6, 2..=6, 2..=6]);
    assert_eq!((origin, spacing), ([0.0; 3], [0.125, 0.125, 0.25]));
    let piece = pieces
        .into_iter()
        .next()
        .unwrap()
        .into_loaded_piece_data(None)
        .unwrap();
    let names: Vec<String> = piece
        .data
        .cell
        .iter()
        .map(|a| a.name().to_string())
        .collect();
    assert_eq!(names, ["p", "u", PATCH_ID, LEVEL]);
    let Attribute::DataArray(u) = &piece.data.cell[1] else {
        panic!()
    };
    let u: Vec<f64> = u.data.cast_into().unwrap();
    // First cell (2,2,2): centre (0.3125, 0.3125, 0.625).
    assert!(
        (u[0] - 1.3125).abs() < 1e-14
            && (u[1] - 0.625).abs() < 1e-14
            && (u[2] + 0.625).abs() < 1e-14
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// VTK itself (Python `vtk` wheel) loads the series: 2 levels, 3 blocks, 8 coarse cells
/// blanked. Needs `python3` with `pip install vtk` (`$PYTHON`; skipped outside CI without it); set `BOLUS_VTK_EXAMPLE_DIR` to keep the files
/// for ParaView.
#[test]
fn outside_reader_vtk_reads_two_level_example() {
    let Some(python) = python::python_with("vtkmodules.vtkIOXML") else {
        return;
    };
    let kept = std::env::var_os("BOLUS_VTK_EXAMPLE_DIR").map(PathBuf::from);
    let tmp;
    let dir: &Path = match &kept {
        Some(d) => {
            std::fs::create_dir_all(d).unwrap();
            d
        }
        None => {
            tmp = fresh_dir("vtk-python");
            &tmp
        }
    };
    let pvd = write_example(dir);
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/read_vtk.py");
    let out = Command::new(&python)
        .arg(&script)
        .arg(&pvd)
        .args([
            "--expect-levels",
            "2",
            "--expect-blocks",
            "3",
            "--expect-blanked",
            "8",
        ])
        .output()
        .expect("cannot run python3");
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "read_vtk.py failed");
    assert!(stdout.contains("levels=2 blocks=[2, 1] cells=[64, 64] blanked=8 visible=120"));
}

// ---- A three-level Navier–Stokes hierarchy through `HierarchyFields::outputs` ----

use bolus::amr::{PatchHierarchy, TagSet};
use bolus::fluid::NavierStokes;
use bolus::fluid::{FluidBc, FluidParams};
use bolus::io::vtk::{
    HierarchyFields, DIVERGENCE, FLUID_VELOCITY, HIDDEN_CELL, PRESSURE, TAGS, VTK_GHOST_TYPE,
};
use vtkio::model::IOBuffer;

/// The linear pressure-like field of the three-level test.
fn lin_p(x: [f64; 3]) -> f64 {
    1.0 + 2.0 * x[0] - 3.0 * x[1] + 5.0 * x[2]
}

/// Density of the three-level test: the written pressure is `RHO pi`, `pi` set to
/// [`lin_p`] `/ RHO`.
const RHO: f64 = 4.0;

/// Coarse levels start off by this much, so only cells `average_down` rewrote lose it.
const STALE: f64 = 1000.0;

/// Base `[0,1] x [0,1] x [0,1]` with 8x8x4 cells (`dz = 2 dx`) in two patches; level 1 over
/// coarse cells `[2,5]^2 x [0,3]`, level 2 over coarse cells `[3,4]^2 x [1,2]`, ratios `r`.
fn three_level_ns(r: [IntVect; 2]) -> NavierStokes {
    let g0 = Geometry::new([8, 8, 4], [0.0; 3], [1.0; 3], [false; 3]);
    let l0 = PatchLevel::new(
        g0.clone(),
        vec![
            IBox::new(IntVect::new(0, 0, 0), IntVect::new(3, 7, 3)),
            IBox::new(IntVect::new(4, 0, 0), IntVect::new(7, 7, 3)),
        ],
    );
    let g1 = g0.refine(r[0]);
    let c1 = IBox::new(IntVect::new(2, 2, 0), IntVect::new(5, 5, 3));
    let l1 = PatchLevel::new(g1.clone(), vec![c1.refine(r[0])]);
    let c2 = IBox::new(IntVect::new(3, 3, 1), IntVect::new(4, 4, 2));
    let l2 = PatchLevel::new(g1.refine(r[1]), vec![c2.refine(r[0]).refine(r[1])]);
    let hier = PatchHierarchy {
        levels: vec![l0, l1, l2],
        ratios: r.to_vec(),
    };
    let params = FluidParams {
        rho: RHO,
        ..FluidParams::default()
    };
    let mut ns = NavierStokes::new(hier, FluidBc::all_walls(), params);
    let n = ns.num_levels();
    for l in 0..n {
        let lev = ns.hier.levels[l].clone();
        let stale = if l + 1 < n { STALE } else { 0.0 };
        ns.pi[l] = field(&lev, Centring::Cell, |x| (lin_p(x) + stale) / RHO);
        for d in 0..3 {
            ns.u[l][d] = field(&lev, Centring::Face(d), move |x| {
                (d + 1) as f64 * x[d] + 0.5 * x[(d + 1) % 3] + stale
            });
        }
    }
    ns.average_down_all();
    ns
}

struct Vti {
    extent: [std::ops::RangeInclusive<i32>; 3],
    text: String,
    cell: Vec<(String, IOBuffer)>,
}

fn read_patch(path: &Path) -> Vti {
    let text = std::fs::read_to_string(path).unwrap();
    let vtk = Vtk::import(path).unwrap();
    let DataSet::ImageData { extent, pieces, .. } = vtk.data else {
        panic!("not ImageData")
    };
    let piece = pieces
        .into_iter()
        .next()
        .unwrap()
        .into_loaded_piece_data(None)
        .unwrap();
    let cell = piece
        .data
        .cell
        .into_iter()
        .map(|a| match a {
            Attribute::DataArray(d) => (d.name, d.data),
            Attribute::Field { .. } => panic!("field attribute"),
        })
        .collect();
    Vti {
        extent: extent.into_ranges(),
        text,
        cell,
    }
}

impl Vti {
    fn get(&self, name: &str) -> &IOBuffer {
        &self
            .cell
            .iter()
            .find(|a| a.0 == name)
            .unwrap_or_else(|| panic!("no array {name}"))
            .1
    }
    /// The value of the attribute `name` of the `<ImageData>` tag.
    fn image_attr(&self, name: &str) -> Vec<f64> {
        let tag = &self.text[self.text.find("<ImageData ").unwrap()..];
        let tag = &tag[..tag.find('>').unwrap()];
        let key = format!(" {name}=\"");
        let v = &tag[tag.find(&key).unwrap() + key.len()..];
        v[..v.find('"').unwrap()]
            .split(' ')
            .map(|x| x.parse().unwrap())
            .collect()
    }
}

/// `attr="..."` values of every `<tag ...>` start tag of `text`, in order.
fn attr_values(text: &str, tag: &str, attr: &str) -> Vec<String> {
    text.split(&format!("<{tag} "))
        .skip(1)
        .map(|el| {
            let el = &el[..el.find('>').unwrap()];
            let key = format!("{attr}=\"");
            let v = &el[el.find(&key).unwrap() + key.len()..];
            v[..v.find('"').unwrap()].to_string()
        })
        .collect()
}

/// The ratio cases of the three-level tests: name, ratios, coarse cells VTK must blank
/// (level 0 under level 1: 4x4x4 = 64 cells; level 1 under level 2: the 8 coarse cells of
/// level 2 times the level-1 ratio's product).
const THREE_LEVEL_CASES: [(&str, [IntVect; 2], usize); 3] = [
    ("r2", [IntVect([2, 2, 2]), IntVect([2, 2, 2])], 64 + 8 * 8),
    ("r4", [IntVect([4, 4, 4]), IntVect([2, 2, 2])], 64 + 8 * 64),
    ("r221", [IntVect([2, 2, 1]), IntVect([2, 2, 1])], 64 + 8 * 4),
];

/// VTK's own AMR reader loads the isotropic ratio-2 three-level case with the expected
/// levels, blocks and blanked (covered) cells. Needs `python3` with `vtk`.
///
/// Ratios 4 then 2 are not checked here: VTK blanks them correctly but its
/// `vtkOverlappingAMR::CheckValidity` fails (it compares every level with level 0's ratio;
/// docs/output.md, "Refinement ratios VTK accepts"; VTK 9.7.2). The anisotropic 2x2x1 case
/// goes through the `.vtm` fallback, read with vtkXMLMultiBlockDataReader: the visible cells
/// per level (`vtkImageData::IsCellVisible`, i.e. bolus's `vtkGhostType`) must be 256 - 64,
/// 256 - 32 and 128, which tile the domain exactly once.
#[test]
fn outside_reader_vtk_reads_three_level_hierarchies() {
    let Some(python) = python::python_with("vtkmodules.vtkIOXML") else {
        return;
    };
    {
        let (_, r, _) = THREE_LEVEL_CASES[2];
        let dir = fresh_dir("vtk-python-three-vtm");
        let ns = three_level_ns(r);
        let fields = HierarchyFields::new(&ns);
        let vtm = write_step(&dir, "h", 0, &fields.outputs(&ns, &[]).unwrap()).unwrap();
        let script = r#"
import sys
from vtkmodules.vtkIOXML import vtkXMLMultiBlockDataReader
r = vtkXMLMultiBlockDataReader(); r.SetFileName(sys.argv[1]); r.Update()
mb = r.GetOutput()
vis = []
for l in range(mb.GetNumberOfBlocks()):
    b = mb.GetBlock(l)
    vis.append(sum(sum(1 for c in range(b.GetBlock(p).GetNumberOfCells()) if b.GetBlock(p).IsCellVisible(c)) for p in range(b.GetNumberOfBlocks())))
print("visible", vis)
"#;
        let out = Command::new(&python)
            .args(["-c", script])
            .arg(dir.join(&vtm))
            .output()
            .expect("cannot run python3");
        let stdout = String::from_utf8_lossy(&out.stdout);
        println!(
            "r221 .vtm: {stdout}{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(out.status.success(), "python failed on the .vtm");
        assert!(stdout.contains("visible [192, 224, 128]"), "{stdout}");
        let _ = std::fs::remove_dir_all(&dir);
    }
    for (tag, r, blanked) in THREE_LEVEL_CASES.into_iter().take(1) {
        let dir = fresh_dir(&format!("vtk-python-three-{tag}"));
        let ns = three_level_ns(r);
        let fields = HierarchyFields::new(&ns);
        write_step(&dir, "h", 0, &fields.outputs(&ns, &[]).unwrap()).unwrap();
        let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/read_vtk.py");
        let out = Command::new(&python)
            .arg(&script)
            .arg(dir.join("h_000000.vthb"))
            .args(["--expect-levels", "3", "--expect-blocks", "4"])
            .args(["--expect-blanked", &blanked.to_string()])
            .output()
            .expect("cannot run python3");
        let stdout = String::from_utf8_lossy(&out.stdout);
        println!("{tag}: {stdout}{}", String::from_utf8_lossy(&out.stderr));
        assert!(out.status.success(), "read_vtk.py failed on {tag}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn three_level_hierarchy_boxes_spacing_levels_tags_and_averages_read_back() {
    for (tag, r, _) in THREE_LEVEL_CASES {
        let dir = fresh_dir(&format!("vtk-three-{tag}"));
        let ns = three_level_ns(r);
        // Level 0: tags on the cells level 1 covers, plus one more; level 1: one cell.
        let g = |l: usize| ns.hier.levels[l].geom.domain;
        let c1 = IBox::new(IntVect::new(2, 2, 0), IntVect::new(5, 5, 3));
        let mut t0 = TagSet::new(g(0));
        t0.set_box(&c1);
        t0.set(IntVect::new(7, 0, 0));
        let lo1 = ns.hier.levels[1].boxes()[0].lo;
        let t1 = TagSet::from_points(g(1), [lo1]);
        let fields = HierarchyFields::new(&ns);
        let outs = fields.outputs(&ns, &[Some(&t0), Some(&t1)]).unwrap();
        let index = write_step(&dir, "h", 4, &outs).unwrap();
        let anisotropic = tag == "r221";
        // 2x2x1: the .vthb plus the multiblock fallback the .pvd should list.
        let want_index = if anisotropic {
            "h_000004.vtm"
        } else {
            "h_000004.vthb"
        };
        assert_eq!(index, PathBuf::from(want_index), "{tag}");
        assert_eq!(dir.join("h_000004.vtm").exists(), anisotropic, "{tag}");
        if anisotropic {
            let vtm = std::fs::read_to_string(dir.join("h_000004.vtm")).unwrap();
            assert!(vtm.contains(r#"<VTKFile type="vtkMultiBlockDataSet""#));
            assert_eq!(
                attr_values(&vtm, "Block", "name"),
                ["level 0", "level 1", "level 2"]
            );
            assert_eq!(
                attr_values(&vtm, "DataSet", "file"),
                [
                    "h_000004/L0/b0.vti",
                    "h_000004/L0/b1.vti",
                    "h_000004/L1/b0.vti",
                    "h_000004/L2/b0.vti"
                ]
            );
        }

        let vthb = std::fs::read_to_string(dir.join("h_000004.vthb")).unwrap();
        let spacing = attr_values(&vthb, "Block", "spacing");
        let boxes = attr_values(&vthb, "DataSet", "amr_box");
        let files = attr_values(&vthb, "DataSet", "file");
        assert_eq!(spacing.len(), 3, "{tag}");
        assert_eq!(boxes.len(), 4, "{tag}");
        let base = [0.125, 0.125, 0.25];
        let mut block = 0;
        let mut total = [1i64; 3];
        let mut levels: Vec<Vec<Vti>> = Vec::new();
        for l in 0..3 {
            if l > 0 {
                total = [0, 1, 2].map(|d| total[d] * r[l - 1][d]);
            }
            let want: Vec<f64> = (0..3).map(|d| base[d] / total[d] as f64).collect();
            let got: Vec<f64> = spacing[l].split(' ').map(|v| v.parse().unwrap()).collect();
            for d in 0..3 {
                assert!((got[d] - want[d]).abs() < 1e-15, "{tag} level {l}: {got:?}");
            }
            let mut patches = Vec::new();
            for (p, b) in ns.hier.levels[l].boxes().iter().enumerate() {
                let amr_box = format!(
                    "{} {} {} {} {} {}",
                    b.lo[0], b.hi[0], b.lo[1], b.hi[1], b.lo[2], b.hi[2]
                );
                assert_eq!(boxes[block], amr_box, "{tag} level {l} patch {p}");
                assert_eq!(files[block], format!("h_000004/L{l}/b{p}.vti"));
                block += 1;
                let vti = read_patch(&dir.join(format!("h_000004/L{l}/b{p}.vti")));
                assert_eq!(
                    vti.extent,
                    [0, 1, 2].map(|d| b.lo[d] as i32..=(b.hi[d] + 1) as i32),
                    "{tag} level {l}"
                );
                let sp = vti.image_attr("Spacing");
                for d in 0..3 {
                    assert!((sp[d] - want[d]).abs() < 1e-15, "{tag} level {l}: {sp:?}");
                }
                assert_eq!(vti.image_attr("Origin"), [0.0; 3]);
                let n = b.num_pts();
                assert_eq!(vti.get(LEVEL), &IOBuffer::I32(vec![l as i32; n]));
                let names: Vec<&str> = vti.cell.iter().map(|a| a.0.as_str()).collect();
                let mut want_names = vec![PRESSURE, DIVERGENCE, FLUID_VELOCITY, PATCH_ID, LEVEL];
                if l < 2 {
                    want_names.push(TAGS);
                }
                if anisotropic {
                    want_names.push(VTK_GHOST_TYPE);
                }
                assert_eq!(names, want_names, "{tag} level {l}");
                patches.push(vti);
            }
            levels.push(patches);
        }
        // Tags: level 0 patch 0 holds coarse cells (2..=3, 2..=5, 0..=3) of c1 (32 cells)
        // and patch 1 the other 32 plus (7, 0, 0); level 1 exactly one cell, its first.
        let ones = |b: &IOBuffer| {
            b.cast_into::<u8>()
                .unwrap()
                .iter()
                .filter(|&&v| v == 1)
                .count()
        };
        assert_eq!(ones(levels[0][0].get(TAGS)), 32, "{tag}");
        assert_eq!(ones(levels[0][1].get(TAGS)), 33, "{tag}");
        if anisotropic {
            // Hidden: level 0 under level 1 (4x4x4 = 64 cells), level 1 under level 2 (8
            // coarse cells x 2x2x1 = 32), none on level 2.
            let hidden = |l: usize| -> usize {
                levels[l]
                    .iter()
                    .map(|v| {
                        let g = v.get(VTK_GHOST_TYPE).cast_into::<u8>().unwrap();
                        assert!(g.iter().all(|&x| x == 0 || x == HIDDEN_CELL));
                        g.iter().filter(|&&x| x == HIDDEN_CELL).count()
                    })
                    .sum()
            };
            assert_eq!([hidden(0), hidden(1), hidden(2)], [64, 32, 0]);
        }
        let t = levels[1][0].get(TAGS).cast_into::<u8>().unwrap();
        assert_eq!((t[0], ones(levels[1][0].get(TAGS))), (1, 1), "{tag}");

        // Covered coarse cells hold the mean of their children (read from the finer file)
        // and, the field being linear, its value at the coarse centre; the others kept the
        // stale offset.
        // Walls all round fix no pressure level: the writer removes the composite mean of
        // rho pi (a constant), which is added back here.
        let rho_pi: Vec<bolus_amr::LevelData> = ns
            .pi
            .iter()
            .map(|p| {
                let mut q = p.clone();
                q.scale(RHO);
                q
            })
            .collect();
        let shift = bolus_amr::composite::inner::composite_mean(ns.grid(), &rho_pi);
        assert!(
            shift.abs() > 1e-6,
            "the test's pressure has a mean to remove"
        );
        let held = |b: &IOBuffer| -> Vec<f64> {
            let v: Vec<f64> = b.cast_into().unwrap();
            v.into_iter().map(|x| x + shift).collect()
        };
        for l in 0..2 {
            let coarse = &ns.hier.levels[l];
            let fine = &ns.hier.levels[l + 1];
            let fbox = fine.boxes()[0];
            let fp = held(levels[l + 1][0].get(PRESSURE));
            let fidx = |q: IntVect| {
                let s = fbox.size();
                ((q[0] - fbox.lo[0]) + s[0] * ((q[1] - fbox.lo[1]) + s[1] * (q[2] - fbox.lo[2])))
                    as usize
            };
            let covered = fbox.coarsen(r[l]);
            let (mut n_cov, mut n_free, mut n_exact) = (0, 0, 0);
            for (p, b) in coarse.boxes().iter().enumerate() {
                let cp = held(levels[l][p].get(PRESSURE));
                for (k, q) in b.iter().enumerate() {
                    let exact = lin_p(coarse.geom.position(q, Centring::Cell));
                    if covered.contains(q) {
                        let kids = IBox::new(q, q).refine(r[l]);
                        let mean =
                            kids.iter().map(|c| fp[fidx(c)]).sum::<f64>() / kids.num_pts() as f64;
                        assert!((cp[k] - mean).abs() < 1e-12, "{tag} L{l} {q:?}");
                        // Children all exact (level 2, or level 1 under level 2): so is the
                        // mean, the field being linear.
                        let fresh = kids.iter().all(|c| {
                            (fp[fidx(c)] - lin_p(fine.geom.position(c, Centring::Cell))).abs()
                                < 1e-9
                        });
                        if fresh {
                            assert!((cp[k] - exact).abs() < 1e-12, "{tag} L{l} {q:?}");
                            n_exact += 1;
                        }
                        n_cov += 1;
                    } else {
                        assert!((cp[k] - exact - STALE).abs() < 1e-9, "{tag} L{l} {q:?}");
                        n_free += 1;
                    }
                }
            }
            assert_eq!(n_cov, covered.num_pts(), "{tag} L{l}");
            // Level 1 is wholly covered by exact level 2 cells; on level 0, exactly the 8
            // cells under level 2 (coarse [3,4]^2 x [1,2]) have only exact grandchildren.
            assert_eq!(n_exact, if l == 1 { n_cov } else { 8 }, "{tag} L{l}");
            assert_eq!(n_cov + n_free, coarse.num_cells());
        }
        // The velocity is the face mean: on the finest level, component 0 of the first cell
        // is 1 * x_centre + 0.5 * y_centre exactly (linear in x, constant across the cell).
        let f = &ns.hier.levels[2];
        let q = f.boxes()[0].lo;
        let x = f.geom.position(q, Centring::Cell);
        let u: Vec<f64> = levels[2][0].get(FLUID_VELOCITY).cast_into().unwrap();
        assert!(
            (u[0] - (x[0] + 0.5 * x[1])).abs() < 1e-13,
            "{tag}: {}",
            u[0]
        );
        assert!(
            (u[2] - (3.0 * x[2] + 0.5 * x[0])).abs() < 1e-13,
            "{tag}: {}",
            u[2]
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
