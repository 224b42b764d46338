use super::*;
use crate::io::atomic::tests::TempDir;
use bolus_amr::{Geometry, IBox, IntVect};
use std::sync::Arc;
use vtkio::model::{Attribute, DataSet, IOBuffer, Vtk};

fn level(n: [i64; 3], lo: [f64; 3], hi: [f64; 3], boxes: Vec<IBox>) -> Arc<PatchLevel> {
    PatchLevel::new(Geometry::new(n, lo, hi, [false; 3]), boxes)
}

fn field(level: &Arc<PatchLevel>, c: Centring, f: impl Fn(IntVect) -> f64) -> LevelData {
    let mut ld = LevelData::new(level, c, 1);
    for p in 0..ld.num_patches() {
        let a = ld.patch_mut(p);
        a.fill(f64::NAN);
        for q in a.valid().iter() {
            a.set(q[0], q[1], q[2], f(q));
        }
    }
    ld
}

fn ijk(q: IntVect) -> f64 {
    (q[0] + 100 * q[1] + 10000 * q[2]) as f64
}

/// Face component `d` linear in the index: its two-face average is exactly representable.
fn lin(d: usize) -> impl Fn(IntVect) -> f64 {
    move |q| (q[0] + 2 * q[1] + 3 * q[2]) as f64 + 1000.0 * d as f64
}

struct Image {
    extent: [std::ops::RangeInclusive<i32>; 3],
    origin: [f32; 3],
    spacing: [f32; 3],
    cell: Vec<(String, usize, IOBuffer)>,
}

fn read_vti(path: &Path) -> Image {
    let vtk =
        Vtk::import(path).unwrap_or_else(|e| panic!("vtkio cannot read {}: {e}", path.display()));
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
    assert_eq!(pieces.len(), 1);
    let piece = pieces
        .into_iter()
        .next()
        .unwrap()
        .into_loaded_piece_data(None)
        .unwrap();
    assert_eq!(piece.extent, extent);
    let cell = piece
        .data
        .cell
        .into_iter()
        .map(|a| match a {
            Attribute::DataArray(d) => {
                let nc = d.num_comp();
                (d.name, nc, d.data)
            }
            Attribute::Field { .. } => panic!("unexpected field attribute"),
        })
        .collect();
    Image {
        extent: extent.into_ranges(),
        origin,
        spacing,
        cell,
    }
}

fn array<'i>(img: &'i Image, name: &str) -> &'i (String, usize, IOBuffer) {
    img.cell
        .iter()
        .find(|a| a.0 == name)
        .unwrap_or_else(|| panic!("no array {name}"))
}

fn f64s(b: &IOBuffer) -> Vec<f64> {
    match b {
        IOBuffer::F64(v) => v.clone(),
        other => panic!("expected Float64, got {:?}", other.scalar_type()),
    }
}

/// Level 0 of an anisotropic box `[0.1, 1.1] x [-0.2, 0.8] x [0, 0.5]` with 8x8x4 cells split
/// in two patches along x.
fn aniso_level() -> Arc<PatchLevel> {
    level(
        [8, 8, 4],
        [0.1, -0.2, 0.0],
        [1.1, 0.8, 0.5],
        vec![
            IBox::new(IntVect::new(0, 0, 0), IntVect::new(3, 7, 3)),
            IBox::new(IntVect::new(4, 0, 0), IntVect::new(7, 7, 3)),
        ],
    )
}

#[test]
fn vti_round_trip_extent_origin_spacing_fields() {
    let t = TempDir::new("vtk");
    let lv = aniso_level();
    let s = field(&lv, Centring::Cell, ijk);
    let ones = field(&lv, Centring::Cell, |_| 1.0);
    let u = [0, 1, 2].map(|d| field(&lv, Centring::Face(d), lin(d)));
    let out = LevelOutput::new(&lv)
        .scalar("ijk", &s)
        .scalar("one", &ones)
        .vector("u", [&u[0], &u[1], &u[2]]);
    let vthb = write_step(&t.0, "run", 7, &[out]).unwrap();
    assert_eq!(vthb, PathBuf::from("run_000007.vthb"));

    for (p, b) in lv.boxes().iter().enumerate() {
        let path = t.0.join(format!("run_000007/L0/b{p}.vti"));
        let img = read_vti(&path);
        assert_eq!(
            img.extent,
            [0, 1, 2].map(|d| b.lo[d] as i32..=(b.hi[d] + 1) as i32)
        );
        assert_eq!(img.origin, [0.1f32, -0.2, 0.0]);
        assert_eq!(img.spacing, [0.125f32, 0.125, 0.125]);
        let names: Vec<&str> = img.cell.iter().map(|a| a.0.as_str()).collect();
        assert_eq!(names, ["ijk", "one", "u", PATCH_ID, LEVEL]);

        let cells: Vec<IntVect> = b.iter().collect();
        let v = f64s(&array(&img, "ijk").2);
        assert_eq!(v, cells.iter().map(|&q| ijk(q)).collect::<Vec<_>>());
        let (_, nc, u) = array(&img, "u");
        assert_eq!(*nc, 3);
        let u = f64s(u);
        for (n, q) in cells.iter().enumerate() {
            for d in 0..3 {
                assert_eq!(
                    u[3 * n + d],
                    lin(d)(*q) + [1.0, 2.0, 3.0][d] / 2.0,
                    "cell {q:?} d {d}"
                );
            }
        }
        let (_, _, pid) = array(&img, PATCH_ID);
        assert_eq!(pid, &IOBuffer::I32(vec![p as i32; cells.len()]));
        assert_eq!(array(&img, LEVEL).2, IOBuffer::I32(vec![0; cells.len()]));

        // Full-precision origin/spacing in the file, not vtkio's f32.
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text.contains(r#"Origin="0.1 -0.2 0.0""#),
            "{}",
            &text[..300.min(text.len())]
        );
        assert!(text.contains(r#"Spacing="0.125 0.125 0.125""#));
        assert!(text.contains(r#"compressor="vtkZLibDataCompressor""#));
        assert!(text.contains(r#"byte_order="LittleEndian""#));
    }
}

#[test]
fn anisotropic_spacing_and_non_dyadic_origin_keep_f64_precision() {
    let t = TempDir::new("vtk");
    let lv = level(
        [3, 3, 6],
        [0.1, 0.2, 0.3],
        [0.4, 0.5, 1.5],
        vec![IBox::from_size([3, 3, 6])],
    );
    write_step(&t.0, "a", 0, &[LevelOutput::new(&lv)]).unwrap();
    let text = std::fs::read_to_string(t.0.join("a_000000/L0/b0.vti")).unwrap();
    let g = &lv.geom;
    let want = format!(
        r#"Origin="{:?} {:?} {:?}" Spacing="{:?} {:?} {:?}""#,
        g.prob_lo[0], g.prob_lo[1], g.prob_lo[2], g.dx[0], g.dx[1], g.dx[2]
    );
    assert!(text.contains(&want), "{want} not in {}", &text[..300]);
    assert_ne!(g.dx[2], g.dx[0]);
    let img = read_vti(&t.0.join("a_000000/L0/b0.vti"));
    assert_eq!(img.spacing, g.dx.map(|v| v as f32));
}

#[test]
fn every_compression_reads_back() {
    let lv = aniso_level();
    let s = field(&lv, Centring::Cell, ijk);
    for c in [
        Compression::None,
        Compression::Lz4,
        Compression::ZLib { level: 1 },
        Compression::ZLib { level: 9 },
    ] {
        let t = TempDir::new("vtk");
        let out = LevelOutput::new(&lv).scalar("ijk", &s);
        write_step_with(&t.0, "c", 1, &[out], &VtkOptions { compression: c }).unwrap();
        let img = read_vti(&t.0.join("c_000001/L0/b1.vti"));
        let want: Vec<f64> = lv.boxes()[1].iter().map(ijk).collect();
        assert_eq!(f64s(&array(&img, "ijk").2), want, "{c:?}");
    }
}

/// Attributes of the elements named `tag`, in document order, from a strict XML parse.
fn xml_elements(text: &str, tag: &str) -> Vec<std::collections::HashMap<String, String>> {
    use quick_xml::events::Event;
    let mut r = quick_xml::Reader::from_str(text);
    r.config_mut().check_end_names = true;
    let mut out = Vec::new();
    let mut depth = 0i32;
    loop {
        match r.read_event().expect("malformed XML") {
            Event::Start(e) => {
                depth += 1;
                if e.name().as_ref() == tag.as_bytes() {
                    out.push(attrs(&e));
                }
            }
            Event::Empty(e) if e.name().as_ref() == tag.as_bytes() => out.push(attrs(&e)),
            Event::End(_) => depth -= 1,
            Event::Eof => break,
            _ => {}
        }
    }
    assert_eq!(depth, 0, "unbalanced XML");
    out
}

fn attrs(e: &quick_xml::events::BytesStart) -> std::collections::HashMap<String, String> {
    e.attributes()
        .map(|a| {
            let a = a.unwrap();
            (
                String::from_utf8(a.key.as_ref().to_vec()).unwrap(),
                a.unescape_value().unwrap().into_owned(),
            )
        })
        .collect()
}

#[test]
fn vthb_lists_every_patch_of_every_level_with_boxes_and_spacing() {
    let t = TempDir::new("vtk");
    let l0 = aniso_level();
    let g1 = l0.geom.refine(IntVect::splat(2));
    let l1 = PatchLevel::new(
        g1,
        vec![
            IBox::new(IntVect::new(4, 4, 2), IntVect::new(7, 11, 5)),
            IBox::new(IntVect::new(8, 4, 2), IntVect::new(11, 11, 5)),
        ],
    );
    let vthb = write_step(
        &t.0,
        "run",
        3,
        &[LevelOutput::new(&l0), LevelOutput::new(&l1)],
    )
    .unwrap();
    let text = std::fs::read_to_string(t.0.join(&vthb)).unwrap();
    let amr = xml_elements(&text, "vtkOverlappingAMR");
    assert_eq!(amr.len(), 1);
    assert_eq!(amr[0]["origin"], "0.1 -0.2 0.0");
    let blocks = xml_elements(&text, "Block");
    assert_eq!(blocks.len(), 2);
    assert_eq!(blocks[0]["spacing"], "0.125 0.125 0.125");
    assert_eq!(blocks[1]["spacing"], "0.0625 0.0625 0.0625");
    let ds = xml_elements(&text, "DataSet");
    assert_eq!(ds.len(), 4);
    let want = [
        ("0", "0 3 0 7 0 3", "run_000003/L0/b0.vti"),
        ("1", "4 7 0 7 0 3", "run_000003/L0/b1.vti"),
        ("0", "4 7 4 11 2 5", "run_000003/L1/b0.vti"),
        ("1", "8 11 4 11 2 5", "run_000003/L1/b1.vti"),
    ];
    for (d, (index, amr_box, file)) in ds.iter().zip(want) {
        assert_eq!(
            (
                d["index"].as_str(),
                d["amr_box"].as_str(),
                d["file"].as_str()
            ),
            (index, amr_box, file)
        );
        let img = read_vti(&t.0.join(file));
        assert_eq!(
            array(&img, LEVEL).2.cast_into::<i32>().unwrap()[0],
            file.contains("L1") as i32
        );
    }
    // Every file parses as strict XML.
    for (_, _, file) in want {
        xml_elements(
            &std::fs::read_to_string(t.0.join(file)).unwrap(),
            "ImageData",
        );
    }
}

#[test]
fn pvd_written_by_series_is_well_formed_and_lists_steps() {
    let t = TempDir::new("vtk");
    let lv = aniso_level();
    let mut series = PvdSeries::new(t.0.join("run.pvd"));
    for (step, time) in [(0u64, 0.0), (10, 0.25)] {
        let f = write_step(&t.0, "run", step, &[LevelOutput::new(&lv)]).unwrap();
        series.push(time, f).unwrap();
    }
    let text = std::fs::read_to_string(t.0.join("run.pvd")).unwrap();
    assert_eq!(xml_elements(&text, "VTKFile")[0]["type"], "Collection");
    let ds = xml_elements(&text, "DataSet");
    let got: Vec<(&str, &str)> = ds
        .iter()
        .map(|d| (d["timestep"].as_str(), d["file"].as_str()))
        .collect();
    assert_eq!(
        got,
        [("0.0", "run_000000.vthb"), ("0.25", "run_000010.vthb")]
    );
    for (_, f) in got {
        assert!(t.0.join(f).is_file());
    }
}

#[test]
fn invalid_inputs_are_rejected_with_context() {
    let t = TempDir::new("vtk");
    let lv = aniso_level();
    let other = aniso_level();
    let c = field(&lv, Centring::Cell, ijk);
    let c_other = field(
        &level(
            [8, 8, 8],
            [0.0; 3],
            [1.0; 3],
            vec![IBox::from_size([8, 8, 8])],
        ),
        Centring::Cell,
        ijk,
    );
    let f = [0, 1, 2].map(|d| field(&lv, Centring::Face(d), lin(d)));
    let err = |outs: &[LevelOutput]| format!("{:#}", write_step(&t.0, "e", 0, outs).unwrap_err());

    assert!(err(&[]).contains("no levels"));
    assert!(err(&[LevelOutput::new(&lv).scalar("f", &f[0])]).contains("expected Cell"));
    assert!(err(&[LevelOutput::new(&lv).scalar(PATCH_ID, &c)]).contains("reserved"));
    assert!(err(&[LevelOutput::new(&lv)
        .scalar("a", &c)
        .vector("a", [&f[0], &f[1], &f[2]])])
    .contains("twice"));
    assert!(
        err(&[LevelOutput::new(&lv).vector("u", [&f[1], &f[0], &f[2]])])
            .contains("expected Face(0)")
    );
    assert!(err(&[LevelOutput::new(&lv).scalar("c", &c_other)]).contains("another level layout"));
    assert!(err(&[LevelOutput::new(&lv).scalar(TAGS, &c)]).contains("reserved"));
    // A level 1.5 times finer is no refinement.
    let g15 = Geometry::new([12, 12, 6], [0.1, -0.2, 0.0], [1.1, 0.8, 0.5], [false; 3]);
    let l15 = PatchLevel::new(g15, vec![IBox::from_size([12, 12, 6])]);
    assert!(err(&[LevelOutput::new(&lv), LevelOutput::new(&l15)]).contains("integer ratio"));
    let wide = bolus_amr::TagSet::new(IBox::from_size([9, 8, 4]));
    assert!(err(&[LevelOutput::new(&lv).tags(&wide)]).contains("leaves the level domain"));
    // An identical layout built separately is accepted.
    write_step(&t.0, "ok", 0, &[LevelOutput::new(&other).scalar("c", &c)]).unwrap();

    let shifted = level(
        [4, 4, 4],
        [0.3, 0.0, 0.0],
        [1.3, 1.0, 1.0],
        vec![IBox::from_size([4, 4, 4])],
    );
    assert!(err(&[LevelOutput::new(&lv), LevelOutput::new(&shifted)]).contains("origin"));
    assert!(format!(
        "{:#}",
        write_step(&t.0, "a/b", 0, &[LevelOutput::new(&lv)]).unwrap_err()
    )
    .contains("stem"));
}
