//! `bolus verify NAME|all`: run verification problems and report pass/fail.

use crate::verify::{self, Report};
use clap::Args;
use serde_json::{Map, Value};

/// Run a verification problem (or all of them) and report its figures
///
/// Checks: multigrid, divergence, ethier-steinman, duct, kernels, dilation, amr, esophagus;
/// `bolus verify all` runs them in order. Studies, run by name only (several full runs,
/// tens of minutes, no CI-sized twin): cases (the paper's three cases on the demo's grid).
/// Exits 0 when every check passes, 1 when one fails, 2 when NAME is unknown or a check
/// cannot run.
#[derive(Debug, Args)]
pub struct VerifyArgs {
    /// A verification name, or `all`.
    pub name: String,
    /// The CI-sized variant (coarser grids, fewer steps).
    #[arg(long)]
    pub quick: bool,
    /// Print exactly one JSON object on stdout: {"name", "pass", ...figures} (for `all`:
    /// {"name": "all", "pass", "checks": [...]}).
    #[arg(long)]
    pub json: bool,
}

/// The JSON object of one report: `name`, `pass`, then the figures as top-level fields.
pub fn report_json(r: &Report) -> Value {
    let mut m = Map::new();
    m.insert("name".into(), Value::String(r.name.clone()));
    m.insert("pass".into(), Value::Bool(r.pass));
    for (k, v) in &r.figures {
        if k != "name" && k != "pass" {
            m.insert(k.clone(), v.clone());
        }
    }
    Value::Object(m)
}

fn error_json(name: &str, e: &anyhow::Error) -> Value {
    let mut m = Map::new();
    m.insert("name".into(), Value::String(name.into()));
    m.insert("pass".into(), Value::Bool(false));
    m.insert("error".into(), Value::String(format!("{e:#}")));
    Value::Object(m)
}

pub fn main(args: VerifyArgs) -> i32 {
    if args.name == "all" {
        return all(&args);
    }
    match verify::run(&args.name, args.quick) {
        Ok(r) => {
            if args.json {
                println!("{}", report_json(&r));
            } else {
                print_text(&r);
            }
            if r.pass {
                0
            } else {
                super::EXIT_FAILURE
            }
        }
        Err(e) => {
            if args.json {
                println!("{}", error_json(&args.name, &e));
            }
            super::report_error(&format!("{e:#}"));
            super::EXIT_INVALID
        }
    }
}

fn print_text(r: &Report) {
    print!("{}", r.text);
    if !r.text.is_empty() && !r.text.ends_with('\n') {
        println!();
    }
    println!("{} {}", if r.pass { "PASS" } else { "FAIL" }, r.name);
}

fn all(args: &VerifyArgs) -> i32 {
    let names = verify::names();
    let mut checks = Vec::new();
    let mut passed = 0;
    let mut errored = false;
    for name in names {
        match verify::run(name, args.quick) {
            Ok(r) => {
                passed += usize::from(r.pass);
                if !args.json {
                    print_text(&r);
                }
                checks.push(report_json(&r));
            }
            Err(e) => {
                errored = true;
                super::report_error(&format!("{name}: {e:#}"));
                if !args.json {
                    println!("FAIL {name} (error)");
                }
                checks.push(error_json(name, &e));
            }
        }
    }
    // An empty registry is not a pass: nothing was verified.
    let pass = !names.is_empty() && passed == names.len();
    if names.is_empty() {
        super::report_error(&"no verifications are registered (bolus::verify::names() is empty)");
    }
    if args.json {
        let mut m = Map::new();
        m.insert("name".into(), Value::String("all".into()));
        m.insert("pass".into(), Value::Bool(pass));
        m.insert("checks".into(), Value::Array(checks));
        println!("{}", Value::Object(m));
    } else {
        println!(
            "{} all: {passed}/{} passed",
            if pass { "PASS" } else { "FAIL" },
            names.len()
        );
    }
    match (pass, errored) {
        (true, _) => 0,
        (false, true) => super::EXIT_INVALID,
        (false, false) => super::EXIT_FAILURE,
    }
}
