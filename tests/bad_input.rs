//! Bad input never panics (issue 17 item 7; docs/input-errors.md): property tests over 10^4
//! generated bad inputs per reader, mutated from the shipped files and random, each of which
//! must come back as `Ok` or as an `Err` that names its origin (the file, or the `--set`
//! argument) and for the IBAMR readers the line, never as a panic (proptest reports a panic
//! as a failing case, shrunk).
//!
//! Readers: the config loader and validator (`Config::from_str`, TOML text of the shipped
//! `configs/*.toml` mutated), `--set KEY=VALUE` overrides on the shipped cavity, and the
//! IBAMR structure readers (`parse_vertex`, `parse_springs`, `parse_beams`, `parse_targets`).
//! Checkpoints are another engineer's (not covered here).

use bolus::io::config::Config;
use bolus::io::ibamr::{
    format_beams, format_springs, format_targets, format_vertex, parse_beams, parse_springs,
    parse_targets, parse_vertex, IbamrError,
};
use proptest::prelude::*;
use std::path::Path;

/// 10^4 cases per property (the count), no persisted failure files.
fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 10_000,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// The shipped configs' texts, read once.
fn shipped() -> &'static [(String, String)] {
    use std::sync::OnceLock;
    static TEXTS: OnceLock<Vec<(String, String)>> = OnceLock::new();
    TEXTS.get_or_init(|| {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs");
        let mut v: Vec<(String, String)> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .map(|p| {
                let name = p.file_name().unwrap().to_string_lossy().into_owned();
                (name, std::fs::read_to_string(&p).unwrap())
            })
            .collect();
        v.sort();
        assert!(v.len() >= 10, "{} shipped configs", v.len());
        v
    })
}

/// A TOML value, well- or ill-formed: numbers of every size and sign (NaN and infinities
/// included), strings with and without units, arrays of odd lengths and element types,
/// inline tables, booleans, dates and raw junk.
fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<i64>().prop_map(|v| v.to_string()),
        any::<f64>().prop_map(|v| format!("{v:e}")),
        prop_oneof![
            Just("nan"),
            Just("inf"),
            Just("-inf"),
            Just("-0.0"),
            Just("0")
        ]
        .prop_map(String::from),
        "\"[-0-9a-z /^.]{0,12}\"",
        "\"-?[0-9]{1,3}(\\.[0-9]+)? (cm|mm|m|s|ms|cP|g/cm\\^3|cm/s|kPa|furlong)\"",
        prop::collection::vec(any::<i32>(), 0..5).prop_map(|v| format!("{v:?}")),
        prop::collection::vec(any::<f64>(), 0..5)
            .prop_map(|v| format!("{v:?}").replace("NaN", "nan")),
        prop::collection::vec("\"[a-z]{0,5}\"", 0..4).prop_map(|v| format!("[{}]", v.join(", "))),
        "\\{ ?[a-z_]{1,8} = -?[0-9]{1,4} ?\\}",
        Just("true".to_string()),
        Just("1979-05-27T07:32:00Z".to_string()),
        Just("[[1, 2], [3, 4]]".to_string()),
        "\\PC{0,12}",
    ]
}

/// One mutation of a config's lines.
#[derive(Clone, Debug)]
enum Mutation {
    Delete(usize),
    Duplicate(usize),
    /// The value of a `key = value` line (or the whole line) replaced.
    ReplaceValue(usize, String),
    /// A new `key = value` line, the key taken from another line or made up.
    Insert(usize, String, String),
    /// Raw bytes (lossily UTF-8) spliced into a line.
    Bytes(usize, usize, Vec<u8>),
    /// The text cut at a fraction of its length.
    Truncate(f64),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        1 => any::<usize>().prop_map(Mutation::Delete),
        1 => any::<usize>().prop_map(Mutation::Duplicate),
        4 => (any::<usize>(), value()).prop_map(|(i, v)| Mutation::ReplaceValue(i, v)),
        1 => (any::<usize>(), "[a-z_]{1,12}(\\.[a-z_]{1,8})?", value())
            .prop_map(|(i, k, v)| Mutation::Insert(i, k, v)),
        1 => (any::<usize>(), any::<usize>(), prop::collection::vec(any::<u8>(), 1..8))
            .prop_map(|(i, j, b)| Mutation::Bytes(i, j, b)),
        1 => (0.0..1.0f64).prop_map(Mutation::Truncate),
    ]
}

fn apply(text: &str, muts: &[Mutation]) -> String {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    for m in muts {
        let n = lines.len().max(1);
        match m {
            Mutation::Delete(i) if !lines.is_empty() => {
                lines.remove(i % n);
            }
            Mutation::Duplicate(i) if !lines.is_empty() => {
                let l = lines[i % n].clone();
                lines.insert(i % n, l);
            }
            Mutation::ReplaceValue(i, v) if !lines.is_empty() => {
                let l = &mut lines[i % n];
                *l = match l.split_once('=') {
                    Some((k, _)) => format!("{k}= {v}"),
                    None => v.clone(),
                };
            }
            Mutation::Insert(i, k, v) => {
                let at = i % (lines.len() + 1);
                lines.insert(at, format!("{k} = {v}"));
            }
            Mutation::Bytes(i, j, b) if !lines.is_empty() => {
                let l = &mut lines[i % n];
                let mut cut = j % (l.len() + 1);
                while !l.is_char_boundary(cut) {
                    cut -= 1;
                }
                l.insert_str(cut, &String::from_utf8_lossy(b));
            }
            Mutation::Truncate(f) => {
                let text = lines.join("\n");
                let mut cut = (text.len() as f64 * f) as usize;
                while !text.is_char_boundary(cut) {
                    cut -= 1;
                }
                lines = text[..cut].lines().map(String::from).collect();
            }
            _ => {}
        }
    }
    lines.join("\n")
}

/// The origin the mutated texts are loaded under.
const ORIGIN: &str = "mutated.toml";

proptest! {
    #![proptest_config(config())]

    /// (a) A shipped config with one to four mutations: loaded and validated, never a panic;
    /// an error names the file it came from.
    #[test]
    fn mutated_configs_never_panic(
        which in any::<usize>(),
        muts in prop::collection::vec(mutation(), 1..5),
    ) {
        let texts = shipped();
        let (name, text) = &texts[which % texts.len()];
        let bad = apply(text, &muts);
        if let Err(e) = Config::from_str(&bad, ORIGIN, &[]) {
            let msg = e.to_string();
            prop_assert!(msg.starts_with(ORIGIN), "{name}: {msg}");
            prop_assert!(msg.len() > ORIGIN.len() + 2, "{name}: says nothing: {msg}");
        }
    }

    /// (a) Random text (printable and not) as a config: never a panic, errors name the file.
    #[test]
    fn random_config_text_never_panics(text in "\\PC{0,200}|(\\[[a-z]{1,8}\\]\n([a-z_]{1,10} = [-0-9a-z\".\\[\\], ]{0,16}\n){0,6}){0,4}") {
        if let Err(e) = Config::from_str(&text, ORIGIN, &[]) {
            prop_assert!(e.to_string().starts_with(ORIGIN), "{e}");
        }
    }
}

/// Keys of the schema and near misses, for the overrides.
fn key() -> impl Strategy<Value = String> {
    let known = [
        "run.name",
        "run.units",
        "domain.lo",
        "domain.hi",
        "domain.cells",
        "domain.max_box_size",
        "domain.blocking_factor",
        "fluid.density",
        "fluid.viscosity",
        "time.t_end",
        "time.dt",
        "time.cfl",
        "time.velocity_scale",
        "boundary.x_lo",
        "boundary.z_hi",
        "boundary.z_hi.value",
        "output.dir",
        "output.every",
        "solver.tolerance",
        "solver.max_cycles",
        "solver.smoothing",
        "structure.kind",
        "structure.modulus",
        "structure.layers",
        "ib.kernel",
        "amr.max_levels",
        "amr.box",
    ];
    prop_oneof![
        3 => prop::sample::select(known.to_vec()).prop_map(String::from),
        1 => "[a-z_]{1,10}(\\.[a-z_]{1,10}){0,3}",
        1 => "\\PC{0,16}",
    ]
}

proptest! {
    #![proptest_config(config())]

    /// (b) `--set KEY=VALUE` with schema keys and random ones, TOML values and junk (and
    /// arguments with no `=`) on the shipped cavity: never a panic; an error names the
    /// `--set` argument or the config.
    #[test]
    fn random_overrides_never_panic(
        sets in prop::collection::vec(
            prop_oneof![
                4 => (key(), value()).prop_map(|(k, v)| format!("{k}={v}")),
                1 => "\\PC{0,24}",
            ],
            1..4,
        ),
    ) {
        let cavity = &shipped().iter().find(|(n, _)| n == "cavity.toml").unwrap().1;
        if let Err(e) = Config::from_str(cavity, "cavity.toml", &sets) {
            let msg = e.to_string();
            prop_assert!(
                msg.starts_with("--set ") || msg.starts_with("cavity.toml: "),
                "{msg}"
            );
        }
    }
}

/// A small valid structure's IBAMR texts: a ring of 8 nodes with springs, beams, targets.
fn ring_files() -> [String; 4] {
    use bolus::fiber::{Beam, Spring, Target};
    let n = 8;
    let nodes: Vec<[f64; 3]> = (0..n)
        .map(|k| {
            let a = k as f64 * std::f64::consts::TAU / n as f64;
            [a.cos(), a.sin(), 0.5]
        })
        .collect();
    let springs: Vec<Spring> = (0..n)
        .map(|k| Spring::new(k, (k + 1) % n, 10.0, 0.7))
        .collect();
    let beams: Vec<Beam> = (0..n)
        .map(|k| Beam::new(k, (k + 1) % n, (k + 2) % n, 0.5))
        .collect();
    let targets: Vec<Target> = (0..3)
        .map(|k| Target {
            node: k,
            x0: nodes[k],
            kappa: 100.0,
            eta: 1.0,
        })
        .collect();
    [
        format_vertex(&nodes),
        format_springs(&springs),
        format_beams(&beams),
        format_targets(&targets),
    ]
}

/// One IBAMR token, valid or not.
fn token() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<i64>().prop_map(|v| v.to_string()),
        (-20i64..20).prop_map(|v| v.to_string()),
        any::<f64>().prop_map(|v| v.to_string()),
        prop_oneof![
            Just("nan"),
            Just("inf"),
            Just("-1"),
            Just("1e999"),
            Just("0x10"),
            Just("#"),
            Just("%c")
        ]
        .prop_map(String::from),
        "[a-z.+-]{1,6}",
        "\\PC{1,6}",
    ]
}

/// A mutation of a line-oriented IBAMR file.
fn ibamr_text(base: String) -> impl Strategy<Value = String> {
    let edit = prop_oneof![
        (any::<usize>(), any::<usize>(), token()).prop_map(|(l, f, t)| (0u8, l, f, t)),
        (any::<usize>(), any::<usize>(), token()).prop_map(|(l, f, t)| (1u8, l, f, t)),
        (any::<usize>(), any::<usize>(), token()).prop_map(|(l, f, t)| (2u8, l, f, t)),
        (any::<usize>(), any::<usize>(), token()).prop_map(|(l, f, t)| (3u8, l, f, t)),
    ];
    let mutated = (Just(base), prop::collection::vec(edit, 1..5)).prop_map(|(base, edits)| {
        let mut lines: Vec<Vec<String>> = base
            .lines()
            .map(|l| l.split_whitespace().map(String::from).collect())
            .collect();
        for (op, l, f, t) in edits {
            let nl = lines.len();
            match op {
                // replace a field
                0 if nl > 0 => {
                    let line = &mut lines[l % nl];
                    if !line.is_empty() {
                        let k = f % line.len();
                        line[k] = t;
                    } else {
                        line.push(t);
                    }
                }
                // drop a field
                1 if nl > 0 => {
                    let line = &mut lines[l % nl];
                    if !line.is_empty() {
                        let k = f % line.len();
                        line.remove(k);
                    }
                }
                // add a field
                2 if nl > 0 => lines[l % nl].push(t),
                // drop or duplicate a line, or truncate the file
                _ if nl > 0 => match f % 3 {
                    0 => {
                        lines.remove(l % nl);
                    }
                    1 => {
                        let c = lines[l % nl].clone();
                        lines.insert(l % nl, c);
                    }
                    _ => lines.truncate(l % nl),
                },
                _ => lines.push(vec![t]),
            }
        }
        lines
            .iter()
            .map(|l| l.join(" "))
            .collect::<Vec<_>>()
            .join("\n")
    });
    prop_oneof![4 => mutated, 1 => "\\PC{0,80}", 1 => "[0-9 .e\n-]{0,80}"]
}

/// An IBAMR error must name `file` and a line within the text (the count line of an empty
/// file is line 1).
fn check_ibamr(
    r: Result<impl Sized, IbamrError>,
    file: &str,
    text: &str,
) -> Result<(), TestCaseError> {
    if let Err(e) = r {
        let msg = e.to_string();
        prop_assert!(msg.starts_with(&format!("{file}:")), "{msg}");
        let line = e.line().expect("a parse error has a line");
        prop_assert!(
            line >= 1 && line <= text.lines().count().max(1),
            "line {line}: {msg}"
        );
        prop_assert!(msg.starts_with(&format!("{file}:{line}: ")), "{msg}");
    }
    Ok(())
}

proptest! {
    #![proptest_config(config())]

    /// (c) Mutated and random `.vertex` texts.
    #[test]
    fn bad_vertex_files_never_panic(text in ibamr_text(ring_files()[0].clone())) {
        check_ibamr(parse_vertex(&text, "m.vertex"), "m.vertex", &text)?;
    }

    /// (c) Mutated and random `.spring` texts, for 8 nodes.
    #[test]
    fn bad_spring_files_never_panic(text in ibamr_text(ring_files()[1].clone())) {
        check_ibamr(parse_springs(&text, "m.spring", 8), "m.spring", &text)?;
    }

    /// (c) Mutated and random `.beam` texts, for 8 nodes.
    #[test]
    fn bad_beam_files_never_panic(text in ibamr_text(ring_files()[2].clone())) {
        check_ibamr(parse_beams(&text, "m.beam", 8), "m.beam", &text)?;
    }

    /// (c) Mutated and random `.target` texts, for the ring's 8 nodes.
    #[test]
    fn bad_target_files_never_panic(text in ibamr_text(ring_files()[3].clone())) {
        let nodes = parse_vertex(&ring_files()[0], "ring.vertex").unwrap();
        check_ibamr(parse_targets(&text, "m.target", &nodes), "m.target", &text)?;
    }
}

/// The corpus directory of hand-made bad files.
fn corpus(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/bad_inputs")
        .join(name)
}

/// Each hand-made bad config of `tests/bad_inputs/` and the exact error the loader gives
/// (`bolus check` and `bolus run` print it after `error: `, exit 2).
#[test]
fn the_bad_config_corpus_gives_these_errors() {
    let cases: [(&str, &str); 8] = [
        ("negative_viscosity.toml", "fluid.viscosity = \"-1 cP\": must be > 0 (a dynamic viscosity, default unit g/(cm s) in cgs)"),
        ("unknown_key.toml", "fluid.densty = 2: unknown key; did you mean `density`? [fluid] accepts: density, viscosity"),
        ("wrong_type.toml", "domain.cells = \"sixteen\": must be an array of 3 integers >= 4 (x, y, z)"),
        ("bad_array_length.toml", "domain.cells = [16, 16]: must be an array of 3 integers >= 4 (x, y, z)"),
        ("wrong_unit.toml", "fluid.viscosity = \"1 furlong\": unknown unit 'furlong' in 'furlong' (a dynamic viscosity, default unit g/(cm s) in cgs)"),
        ("unpaired_periodic.toml", "boundary.x_hi = \"wall\": boundary.x_lo is periodic, so x_hi must be periodic too (periodic is set on both sides of a direction or neither)"),
        ("truncated.toml", "TOML parse error at line 12, column 12\n   |\n12 | viscosity =\n   |            ^\nstring values must be quoted, expected literal string"),
        ("unterminated_string.toml", "TOML parse error at line 15, column 13\n   |\n15 | t_end = \"1 s\n   |             ^\ninvalid basic string, expected `\"`"),
    ];
    for (file, expected) in cases {
        let path = corpus(file);
        let e = Config::from_file(&path, &[]).expect_err(file);
        assert_eq!(
            e.to_string(),
            format!("{}: {expected}", path.display()),
            "{file}"
        );
    }
}

/// Each hand-made bad IBAMR file of `tests/bad_inputs/` and the exact error: file, line,
/// what is wrong.
#[test]
fn the_bad_ibamr_corpus_gives_these_errors() {
    let nodes = 3;
    let read = |f: &str| std::fs::read_to_string(corpus(f)).unwrap();
    let err = |r: Result<(), IbamrError>| r.expect_err("bad").to_string();
    let cases: [(&str, String, &str); 8] = [
        ("too_few_columns.vertex", err(parse_vertex(&read("too_few_columns.vertex"), "too_few_columns.vertex").map(|_| ())), "too_few_columns.vertex:3: missing field: missing z"),
        ("non_numeric.vertex", err(parse_vertex(&read("non_numeric.vertex"), "non_numeric.vertex").map(|_| ())), "non_numeric.vertex:3: not a number: y `zero` is not a finite number"),
        ("truncated.vertex", err(parse_vertex(&read("truncated.vertex"), "truncated.vertex").map(|_| ())), "truncated.vertex:1: wrong count: declares 4 entries but 2 follow"),
        ("ring.spring", err(parse_springs(&read("ring.spring"), "ring.spring", nodes).map(|_| ())), "ring.spring:3: index out of range: second node index 3 is out of range (0..3)"),
        ("negative_rest_length.spring", err(parse_springs(&read("negative_rest_length.spring"), "negative_rest_length.spring", nodes).map(|_| ())), "negative_rest_length.spring:2: negative value: rest length -1 is negative"),
        ("unknown_force_function.spring", err(parse_springs(&read("unknown_force_function.spring"), "unknown_force_function.spring", nodes).map(|_| ())), "unknown_force_function.spring:2: unknown force function index: force function index 7 (bolus knows 0 linear, 1 appendix, 2 linear tension-only, 3 appendix tension-only)"),
        ("beam_missing_curvature.beam", err(parse_beams(&read("beam_missing_curvature.beam"), "beam_missing_curvature.beam", nodes).map(|_| ())), "beam_missing_curvature.beam:2: missing field: missing curvature z"),
        ("extra_field.target", err(parse_targets(&read("extra_field.target"), "extra_field.target", &[[0.0; 3]; 3]).map(|_| ())), "extra_field.target:2: unexpected extra field: unexpected field `6`"),
    ];
    for (file, got, expected) in cases {
        assert_eq!(got, expected, "{file}");
    }
}

/// "Nothing is written": `bolus run` on a bad config exits 2 and on a config whose IBAMR
/// spring file is bad exits 1, each with its error, and neither creates the output directory.
#[test]
fn a_bad_input_run_writes_nothing() {
    let tmp = std::env::temp_dir().join(format!("bolus-bad-input-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).unwrap();
    for (file, code, says) in [
        (
            "negative_viscosity.toml",
            2,
            "fluid.viscosity = \"-1 cP\": must be > 0",
        ),
        ("wrong_type.toml", 2, "domain.cells = \"sixteen\""),
        (
            "truncated.toml",
            2,
            "TOML parse error at line 12, column 12",
        ),
        (
            "bad_spring_run.toml",
            1,
            "ring.spring:3: index out of range: second node index 3 is out of range (0..3)",
        ),
    ] {
        let out = tmp.join(file.trim_end_matches(".toml"));
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_bolus"))
            .args(["run", "-q", "--out"])
            .arg(&out)
            .arg(corpus(file))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(code), "{file}: {stderr}");
        assert!(stderr.contains(says), "{file}: {stderr}");
        assert!(!out.exists(), "{file}: {} was created", out.display());
    }
    assert_eq!(std::fs::read_dir(&tmp).unwrap().count(), 0);
    std::fs::remove_dir_all(&tmp).unwrap();
}
