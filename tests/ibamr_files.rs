//! IBAMR structure files: write-then-read round trips and clear errors for malformed files.
use std::path::PathBuf;

use bolus::fiber::{Beam, Spring, SpringLaw, Structure, Target};
use bolus::io::ibamr::{
    parse_beams, parse_springs, parse_targets, parse_vertex, read_structure, write_structure,
    IbamrError, IbamrErrorKind,
};

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("bolus-ibamr-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn sample() -> Structure {
    // Awkward floats on purpose: they must come back bit for bit.
    let nodes: Vec<[f64; 3]> = (0..7)
        .map(|k| {
            let t = k as f64;
            [0.1 * t + 1e-9, (t * 0.7).sin() * 1e7, -1.0 / (3.0 + t)]
        })
        .collect();
    let springs = vec![
        Spring::new(0, 1, 2.5, 0.1),
        Spring::new(1, 2, 1.0 / 3.0, 0.2).with_law(SpringLaw::Appendix),
        Spring::new(2, 3, 1e-12, 0.3).with_tension_only(true),
        Spring::new(6, 5, 4e20, 0.0)
            .with_law(SpringLaw::Appendix)
            .with_tension_only(true),
    ];
    let mut bent = Beam::new(3, 4, 5, 0.125);
    bent.curvature = [0.0, -2.5e-3, 1.0 / 7.0];
    let beams = vec![Beam::new(0, 1, 2, 7.0), bent];
    let targets = vec![
        Target {
            node: 0,
            x0: nodes[0],
            kappa: 1e4,
            eta: 0.0,
        },
        Target {
            node: 6,
            x0: nodes[6],
            kappa: 3.5,
            eta: 0.01,
        },
    ];
    Structure {
        nodes,
        springs,
        beams,
        targets,
        ..Default::default()
    }
}

#[test]
fn round_trip_gives_the_same_structure() {
    let d = tmp_dir("roundtrip");
    let base = d.join("tube");
    let s = sample();
    let written = write_structure(&base, &s).unwrap();
    assert_eq!(written.len(), 4);
    let back = read_structure(&base).unwrap();
    assert_eq!(back, s);
    // Writing a structure without beams/targets removes the stale files.
    let mut s2 = s.clone();
    s2.beams.clear();
    s2.targets.clear();
    write_structure(&base, &s2).unwrap();
    assert!(!d.join("tube.beam").exists());
    assert_eq!(read_structure(&base).unwrap(), s2);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn reads_comments_blank_lines_and_optional_fields() {
    let vertex = "% made by hand\n3 # nodes\n\n0 0 0\n1.0 0 0 ! first\n2e0 0 0\n";
    let nodes = parse_vertex(vertex, "h.vertex").unwrap();
    assert_eq!(nodes, vec![[0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]]);
    let springs =
        parse_springs("2\n0 1 5.0 1.0\n1 2 5.0 1.0 1 # appendix\n", "h.spring", 3).unwrap();
    assert_eq!(springs[0], Spring::new(0, 1, 5.0, 1.0));
    assert_eq!(springs[1].law, SpringLaw::Appendix);
    let beams = parse_beams("1\n0 1 2 3.0\n", "h.beam", 3).unwrap();
    assert_eq!(beams, vec![Beam::new(0, 1, 2, 3.0)]);
    let targets = parse_targets("1\n2 10.0\n", "h.target", &nodes).unwrap();
    assert_eq!(
        targets,
        vec![Target {
            node: 2,
            x0: [2.0, 0.0, 0.0],
            kappa: 10.0,
            eta: 0.0
        }]
    );
}

/// Asserts a parse error of `kind` on `line`, with the file name and line in its message.
fn expect(
    r: Result<impl std::fmt::Debug, IbamrError>,
    file: &str,
    line: usize,
    kind: IbamrErrorKind,
) {
    let e = r.expect_err("malformed file accepted");
    assert_eq!(e.kind(), Some(kind), "{e}");
    assert_eq!(e.line(), Some(line), "{e}");
    let msg = e.to_string();
    assert!(msg.starts_with(&format!("{file}:{line}: ")), "{msg}");
    assert!(msg.contains(&kind.to_string()), "{msg}");
}

#[test]
fn malformed_vertex_files() {
    use IbamrErrorKind::*;
    expect(
        parse_vertex("3\n0 0 0\n1 1 1\n", "a.vertex"),
        "a.vertex",
        1,
        WrongCount,
    );
    expect(
        parse_vertex("1\n0 0 0\n1 1 1\n", "a.vertex"),
        "a.vertex",
        3,
        WrongCount,
    );
    expect(
        parse_vertex("# only a comment\n", "a.vertex"),
        "a.vertex",
        1,
        WrongCount,
    );
    expect(parse_vertex("-1\n", "a.vertex"), "a.vertex", 1, WrongCount);
    expect(parse_vertex("two\n", "a.vertex"), "a.vertex", 1, NotANumber);
    expect(
        parse_vertex("2\n0 0 0\n\n1 x 1\n", "a.vertex"),
        "a.vertex",
        4,
        NotANumber,
    );
    expect(
        parse_vertex("1\n0 0 nan\n", "a.vertex"),
        "a.vertex",
        2,
        NotANumber,
    );
    expect(
        parse_vertex("1\n0 0\n", "a.vertex"),
        "a.vertex",
        2,
        MissingField,
    );
    expect(
        parse_vertex("1\n0 0 0 0\n", "a.vertex"),
        "a.vertex",
        2,
        ExtraField,
    );
}

#[test]
fn malformed_spring_files() {
    use IbamrErrorKind::*;
    let f = "b.spring";
    expect(parse_springs("1\n0 3 1 1\n", f, 3), f, 2, IndexOutOfRange);
    expect(parse_springs("1\n-1 2 1 1\n", f, 3), f, 2, IndexOutOfRange);
    expect(parse_springs("1\n0 1.5 1 1\n", f, 3), f, 2, NotANumber);
    expect(
        parse_springs("2\n0 1 1 1\n0 2 1 -0.5\n", f, 3),
        f,
        3,
        Negative,
    );
    expect(parse_springs("1\n0 1 -1 1\n", f, 3), f, 2, Negative);
    expect(parse_springs("1\n0 1 1\n", f, 3), f, 2, MissingField);
    expect(
        parse_springs("1\n0 1 1 1 7\n", f, 3),
        f,
        2,
        UnknownForceFunction,
    );
    expect(parse_springs("1\n0 1 1 1 0 9.0\n", f, 3), f, 2, ExtraField);
    expect(parse_springs("2\n0 1 1 1\n", f, 3), f, 1, WrongCount);
}

#[test]
fn malformed_beam_and_target_files() {
    use IbamrErrorKind::*;
    let f = "c.beam";
    expect(parse_beams("1\n0 1 9 1\n", f, 3), f, 2, IndexOutOfRange);
    expect(parse_beams("1\n0 1 2\n", f, 3), f, 2, MissingField);
    expect(
        parse_beams("1\n0 1 2 1 0.5 0.5\n", f, 3),
        f,
        2,
        MissingField,
    );
    expect(parse_beams("1\n0 1 2 -1\n", f, 3), f, 2, Negative);
    let nodes = [[0.0; 3]; 2];
    let f = "d.target";
    expect(parse_targets("1\n2 1\n", f, &nodes), f, 2, IndexOutOfRange);
    expect(parse_targets("1\n1 1 -0.1\n", f, &nodes), f, 2, Negative);
    expect(parse_targets("1\n1\n", f, &nodes), f, 2, MissingField);
    expect(parse_targets("1\n1 1e3 0 4\n", f, &nodes), f, 2, ExtraField);
}

#[test]
fn read_structure_names_the_file() {
    let d = tmp_dir("names");
    let base = d.join("s");
    std::fs::write(d.join("s.vertex"), "2\n0 0 0\n1 0 0\n").unwrap();
    std::fs::write(d.join("s.spring"), "1\n0 2 1 1\n").unwrap();
    let e = read_structure(&base).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("s.spring:2: index out of range"), "{msg}");
    assert!(read_structure(&d.join("missing")).is_err());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn write_refuses_unrepresentable_targets() {
    let d = tmp_dir("refuse");
    let mut s = sample();
    s.targets[0].x0 = [9.0, 9.0, 9.0];
    assert!(matches!(
        write_structure(&d.join("t"), &s),
        Err(IbamrError::NotRepresentable { .. })
    ));
    assert!(
        !d.join("t.vertex").exists(),
        "nothing written before the check"
    );
    let _ = std::fs::remove_dir_all(&d);
}
