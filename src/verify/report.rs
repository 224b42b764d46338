//! The report of one verification, and the rule every report obeys: a figure that is NaN or
//! infinite fails it (issue 16, "NaN cannot pass").
//!
//! Two things would otherwise let a broken run print a passing report: `serde_json` writes a
//! non-finite `f64` as `null`, and `f64::max`/`f64::min` drop a NaN. Hence:
//! - every figure goes into a [`Figures`] through [`Figures::put`], which takes only
//!   [`Figure`] values (numbers, bools, strings, options, lists and nested [`Figures`]), and
//!   records the path of each `f64` in them that is not finite (`cycles_to_1e-10[3].rate`);
//! - a [`Report`] is made only by [`Report::new`], which sets `pass = false` and appends
//!   `figure NAME is NaN: fails` to the text for each such figure;
//! - reductions that make figures use [`nan_max`] and [`nan_min`], which keep a NaN once seen.
//!
//! A deliberate `null` (a figure this run does not judge, such as `peak_in_contraction` of
//! `bolus verify esophagus --quick`) is an `Option` that is `None`: it is written as `null`
//! and fails nothing, while a NaN number always fails.

use serde_json::{Map, Value};

pub(crate) use crate::ib::integrator::nan_max;

/// `min` that keeps a NaN once seen (the mirror of [`nan_max`]).
pub(crate) fn nan_min(m: f64, v: f64) -> f64 {
    if m.is_nan() || v.is_nan() {
        f64::NAN
    } else {
        m.min(v)
    }
}

/// A non-finite number found in a figure: its path and its value.
type NonFinite = (String, f64);

/// A value a report may hold as a figure.
pub trait Figure {
    /// The JSON value; the path (under `path`) and value of every non-finite number in it are
    /// pushed on `bad`.
    fn to_json(&self, path: &str, bad: &mut Vec<NonFinite>) -> Value;
}

impl Figure for f64 {
    fn to_json(&self, path: &str, bad: &mut Vec<NonFinite>) -> Value {
        if !self.is_finite() {
            bad.push((path.to_string(), *self));
        }
        Value::from(*self)
    }
}

macro_rules! exact_figure {
    ($($t:ty),*) => {$(
        impl Figure for $t {
            fn to_json(&self, _: &str, _: &mut Vec<NonFinite>) -> Value {
                Value::from(*self)
            }
        }
    )*};
}
exact_figure!(bool, i32, i64, u8, u32, u64, usize);

impl Figure for str {
    fn to_json(&self, _: &str, _: &mut Vec<NonFinite>) -> Value {
        Value::from(self)
    }
}

impl Figure for String {
    fn to_json(&self, _: &str, _: &mut Vec<NonFinite>) -> Value {
        Value::from(self.as_str())
    }
}

impl<T: Figure + ?Sized> Figure for &T {
    fn to_json(&self, path: &str, bad: &mut Vec<NonFinite>) -> Value {
        (**self).to_json(path, bad)
    }
}

/// `None` is a deliberate `null`: a figure not measured or not judged in this run.
impl<T: Figure> Figure for Option<T> {
    fn to_json(&self, path: &str, bad: &mut Vec<NonFinite>) -> Value {
        self.as_ref().map_or(Value::Null, |v| v.to_json(path, bad))
    }
}

impl<T: Figure> Figure for [T] {
    fn to_json(&self, path: &str, bad: &mut Vec<NonFinite>) -> Value {
        let items = self.iter().enumerate();
        Value::Array(
            items
                .map(|(i, v)| v.to_json(&format!("{path}[{i}]"), bad))
                .collect(),
        )
    }
}

impl<T: Figure, const N: usize> Figure for [T; N] {
    fn to_json(&self, path: &str, bad: &mut Vec<NonFinite>) -> Value {
        self.as_slice().to_json(path, bad)
    }
}

impl<T: Figure> Figure for Vec<T> {
    fn to_json(&self, path: &str, bad: &mut Vec<NonFinite>) -> Value {
        self.as_slice().to_json(path, bad)
    }
}

/// A nested object (a row of a table): its non-finite numbers under `path.name`.
impl Figure for Figures {
    fn to_json(&self, path: &str, bad: &mut Vec<NonFinite>) -> Value {
        bad.extend(self.bad.iter().map(|(p, v)| (format!("{path}.{p}"), *v)));
        Value::Object(self.map.clone())
    }
}

/// The figures of a report (or of one row of its tables), by name, with the non-finite
/// numbers among them.
#[derive(Debug, Clone, Default)]
pub struct Figures {
    map: Map<String, Value>,
    bad: Vec<NonFinite>,
}

impl Figures {
    pub fn new() -> Self {
        Self::default()
    }
    /// Figure `name` is `v` (replacing an earlier one of that name).
    pub fn put(&mut self, name: &str, v: impl Figure) -> &mut Self {
        self.bad.retain(|(p, _)| !is_under(p, name));
        let json = v.to_json(name, &mut self.bad);
        self.map.insert(name.to_string(), json);
        self
    }
    /// The paths and values of the non-finite numbers, in the order they were put.
    pub fn non_finite(&self) -> &[(String, f64)] {
        &self.bad
    }
}

/// Whether `path` is figure `name` or a part of it (`name[..]`, `name.`).
fn is_under(path: &str, name: &str) -> bool {
    path.strip_prefix(name)
        .is_some_and(|rest| rest.is_empty() || rest.starts_with(['[', '.']))
}

/// The outcome of one verification: `figures` are the numbers the issue names, under those
/// names; `text` is the human-readable table. Made by [`Report::new`] only.
#[derive(Debug, Clone)]
pub struct Report {
    pub name: String,
    pub pass: bool,
    pub figures: Map<String, Value>,
    pub text: String,
    /// The figures' non-finite numbers (paths and values); private, so that every report is
    /// made by [`Report::new`].
    non_finite: Vec<NonFinite>,
}

impl Report {
    /// The report of verification `name`: `pass` as the module judged it, unless a figure is
    /// not finite; then it fails, and `text` gets a line `figure PATH is NaN: fails` (or
    /// `inf`, `-inf`) per such number.
    pub fn new(name: &str, pass: bool, figures: Figures, mut text: String) -> Report {
        let Figures { map, bad } = figures;
        if !bad.is_empty() && !text.is_empty() && !text.ends_with('\n') {
            text.push('\n');
        }
        for (path, v) in &bad {
            text += &format!("figure {path} is {v}: fails\n");
        }
        Report {
            name: name.to_string(),
            pass: pass && bad.is_empty(),
            figures: map,
            text,
            non_finite: bad,
        }
    }
    /// The paths and values of the figures' non-finite numbers (each fails the report).
    pub fn non_finite(&self) -> &[(String, f64)] {
        &self.non_finite
    }
    /// The numeric figure `name`; panics when it is missing or not a number (for tests and
    /// tools that read a report).
    pub fn figure(&self, name: &str) -> f64 {
        self.figures
            .get(name)
            .and_then(|v| v.as_f64())
            .unwrap_or_else(|| panic!("{}: figure {name} missing or not a number", self.name))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn passing(fig: Figures) -> Report {
        Report::new("test", true, fig, "table\n".into())
    }

    #[test]
    fn finite_figures_pass_unchanged() {
        let mut fig = Figures::new();
        fig.put("order_u_linf", 1.9).put("cycles", 11usize);
        fig.put("rows", vec![[0.5, 0.25]]).put("law", "linear");
        fig.put("peak", None::<bool>).put("judged", true);
        let r = passing(fig);
        assert!(r.pass, "{}", r.text);
        assert!(r.non_finite().is_empty());
        assert_eq!(r.text, "table\n");
        assert_eq!(r.figure("order_u_linf"), 1.9);
        assert_eq!(r.figures["rows"][0][1], 0.25);
        assert!(r.figures["peak"].is_null());
    }

    #[test]
    fn a_nan_figure_fails_and_is_named() {
        let mut fig = Figures::new();
        fig.put("order_u_l2", 2.0).put("order_u_linf", f64::NAN);
        let r = passing(fig);
        assert!(!r.pass);
        assert_eq!(r.non_finite().len(), 1);
        assert_eq!(r.non_finite()[0].0, "order_u_linf");
        assert!(
            r.text.contains("figure order_u_linf is NaN: fails"),
            "{}",
            r.text
        );
        assert!(!r.text.contains("order_u_l2 is"), "{}", r.text);
    }

    #[test]
    fn an_infinite_figure_fails_and_is_named() {
        let mut fig = Figures::new();
        fig.put("max_rel_div", f64::INFINITY);
        fig.put("order", f64::NEG_INFINITY);
        let r = Report::new("test", true, fig, "no newline".into());
        assert!(!r.pass);
        assert!(
            r.text
                .contains("no newline\nfigure max_rel_div is inf: fails\n"),
            "{}",
            r.text
        );
        assert!(r.text.contains("figure order is -inf: fails"), "{}", r.text);
    }

    #[test]
    fn nested_non_finite_numbers_fail_with_their_path() {
        let mut row = Figures::new();
        row.put("n", 32i64).put("rate", f64::NAN);
        let mut fig = Figures::new();
        fig.put("rows", vec![Figures::new(), row]);
        fig.put("errors", [1e-3, f64::INFINITY]);
        fig.put("even_odd_err", Some(f64::NAN));
        let r = passing(fig);
        assert!(!r.pass);
        for line in [
            "figure rows[1].rate is NaN: fails",
            "figure errors[1] is inf: fails",
            "figure even_odd_err is NaN: fails",
        ] {
            assert!(r.text.contains(line), "{line}: {}", r.text);
        }
    }

    #[test]
    fn a_replaced_figure_is_judged_by_its_last_value() {
        let mut fig = Figures::new();
        fig.put("rate", f64::NAN)
            .put("rate_aniso", f64::NAN)
            .put("rate", 0.1);
        assert_eq!(fig.non_finite().len(), 1);
        assert_eq!(fig.non_finite()[0].0, "rate_aniso");
    }

    #[test]
    fn reductions_keep_a_nan() {
        let v = [0.1, f64::NAN, 0.3];
        assert!(v.iter().copied().fold(0.0, nan_max).is_nan());
        assert!(v.iter().copied().fold(f64::INFINITY, nan_min).is_nan());
        let w = [0.1, 0.3, 0.2];
        assert_eq!(w.iter().copied().fold(0.0, nan_max), 0.3);
        assert_eq!(w.iter().copied().fold(f64::INFINITY, nan_min), 0.1);
        // what they replace: a NaN-dropping fold would pass
        assert_eq!(v.iter().copied().fold(0.0, f64::max), 0.3);
    }
}
