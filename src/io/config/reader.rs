//! The raw layer: reading typed values out of a TOML table while recording, per dotted key,
//! every problem found (unknown keys, missing keys, wrong types, units, ranges).

use super::KeyError;
use crate::io::units::{parse_quantity, Kind, UnitSystem};
use toml::{Table, Value};

/// An allowed interval for a number, printed in messages as `> 0`, `in (0, 1]`, ...
#[derive(Clone, Copy, Debug)]
pub(crate) struct Range {
    pub lo: Option<(f64, bool)>,
    pub hi: Option<(f64, bool)>,
}

impl Range {
    pub const ANY: Range = Range { lo: None, hi: None };
    pub const POSITIVE: Range = Range {
        lo: Some((0.0, false)),
        hi: None,
    };
    pub const NON_NEGATIVE: Range = Range {
        lo: Some((0.0, true)),
        hi: None,
    };

    /// `(lo, hi]`
    pub fn open_closed(lo: f64, hi: f64) -> Range {
        Range {
            lo: Some((lo, false)),
            hi: Some((hi, true)),
        }
    }
    pub fn at_least(lo: f64) -> Range {
        Range {
            lo: Some((lo, true)),
            hi: None,
        }
    }
    pub fn closed(lo: f64, hi: f64) -> Range {
        Range {
            lo: Some((lo, true)),
            hi: Some((hi, true)),
        }
    }
    pub fn contains(&self, x: f64) -> bool {
        let lo_ok = match self.lo {
            None => true,
            Some((l, true)) => x >= l,
            Some((l, false)) => x > l,
        };
        let hi_ok = match self.hi {
            None => true,
            Some((h, true)) => x <= h,
            Some((h, false)) => x < h,
        };
        lo_ok && hi_ok
    }
    pub fn describe(&self) -> String {
        use crate::io::units::format_number as n;
        match (self.lo, self.hi) {
            (None, None) => "any value".into(),
            (Some((l, inc)), None) => format!("{} {}", if inc { ">=" } else { ">" }, n(l)),
            (None, Some((h, inc))) => format!("{} {}", if inc { "<=" } else { "<" }, n(h)),
            (Some((l, li)), Some((h, hi))) => format!(
                "in {}{}, {}{}",
                if li { "[" } else { "(" },
                n(l),
                n(h),
                if hi { "]" } else { ")" }
            ),
        }
    }
}

/// Collects errors while the resolved config is assembled.
pub(crate) struct Ctx {
    /// `None` when `run.units` itself is invalid: quantities are then not checked (that error
    /// is already reported).
    pub sys: Option<UnitSystem>,
    pub errors: Vec<KeyError>,
    pub warnings: Vec<String>,
}

impl Ctx {
    pub fn error(&mut self, key: &str, value: Option<&Value>, message: impl Into<String>) {
        self.errors.push(KeyError {
            key: key.to_string(),
            value: value.map(render),
            message: message.into(),
        });
    }
    pub fn warn(&mut self, message: impl Into<String>) {
        self.warnings.push(message.into());
    }
}

/// The TOML spelling of a value, as quoted in messages.
pub(crate) fn render(v: &Value) -> String {
    match v {
        Value::Table(t) => {
            let inner: Vec<String> = t
                .iter()
                .map(|(k, v)| format!("{k} = {}", render(v)))
                .collect();
            format!("{{ {} }}", inner.join(", "))
        }
        Value::Array(a) => {
            let inner: Vec<String> = a.iter().map(render).collect();
            format!("[{}]", inner.join(", "))
        }
        other => other.to_string(),
    }
}

fn type_name(v: &Value) -> &'static str {
    match v {
        Value::String(_) => "a string",
        Value::Integer(_) => "an integer",
        Value::Float(_) => "a float",
        Value::Boolean(_) => "a boolean",
        Value::Datetime(_) => "a datetime",
        Value::Array(_) => "an array",
        Value::Table(_) => "a table",
    }
}

/// Levenshtein distance, for "did you mean" hints.
fn distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1];
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != *cb);
            cur.push(sub.min(prev[j + 1] + 1).min(cur[j] + 1));
        }
        prev = cur;
    }
    prev[b.len()]
}

/// One table of the config with its dotted path; unknown keys are reported on creation.
pub(crate) struct Section<'a> {
    pub path: String,
    table: Option<&'a Table>,
}

impl<'a> Section<'a> {
    /// `value` is the section's value (`None`: absent, which is fine when all its keys are
    /// optional); `allowed` its keys.
    pub fn new(ctx: &mut Ctx, path: &str, value: Option<&'a Value>, allowed: &[&str]) -> Self {
        let table = match value {
            None => None,
            Some(Value::Table(t)) => Some(t),
            Some(v) => {
                ctx.error(
                    path,
                    Some(v),
                    format!("must be a table, got {}", type_name(v)),
                );
                None
            }
        };
        if let Some(t) = table {
            for (k, v) in t {
                if !allowed.contains(&k.as_str()) {
                    let key = join(path, k);
                    let hint = allowed
                        .iter()
                        .filter(|a| distance(a, k) <= 2)
                        .min_by_key(|a| distance(a, k))
                        .map(|a| format!("did you mean `{a}`? "))
                        .unwrap_or_default();
                    let place = if path.is_empty() {
                        "the top level".to_string()
                    } else {
                        format!("[{path}]")
                    };
                    ctx.error(
                        &key,
                        Some(v),
                        format!("unknown key; {hint}{place} accepts: {}", allowed.join(", ")),
                    );
                }
            }
        }
        Section {
            path: path.to_string(),
            table,
        }
    }
    pub fn key(&self, k: &str) -> String {
        join(&self.path, k)
    }
    pub fn get(&self, k: &str) -> Option<&'a Value> {
        self.table.and_then(|t| t.get(k))
    }
    /// The value of a required key; reports it missing (with `what` it should be) otherwise.
    pub fn req(&self, ctx: &mut Ctx, k: &str, what: &str) -> Option<&'a Value> {
        let v = self.get(k);
        if v.is_none() {
            ctx.error(&self.key(k), None, format!("missing; required: {what}"));
        }
        v
    }
}

pub(crate) fn join(path: &str, k: &str) -> String {
    if path.is_empty() {
        k.to_string()
    } else {
        format!("{path}.{k}")
    }
}

/// A quantity of `kind` in the run's unit system, within `range`.
pub(crate) fn quantity(
    ctx: &mut Ctx,
    key: &str,
    v: &Value,
    kind: Kind,
    range: Range,
) -> Option<f64> {
    let sys = ctx.sys?;
    let x = match v {
        Value::Integer(i) => *i as f64,
        Value::Float(f) if f.is_finite() => *f,
        Value::String(s) => match parse_quantity(s, kind, sys) {
            Ok(x) => x,
            Err(e) => {
                ctx.error(key, Some(v), format!("{e} ({})", kind.describe(sys)));
                return None;
            }
        },
        _ => {
            let form = if sys == UnitSystem::Nondimensional || kind == Kind::Dimensionless {
                "a number".to_string()
            } else {
                "a number or a \"<number> <unit>\" string".to_string()
            };
            ctx.error(
                key,
                Some(v),
                format!("expected {form} ({})", kind.describe(sys)),
            );
            return None;
        }
    };
    if !range.contains(x) {
        ctx.error(
            key,
            Some(v),
            format!("must be {} ({})", range.describe(), kind.describe(sys)),
        );
        return None;
    }
    Some(x)
}

/// A TOML integer within `range`.
pub(crate) fn integer(ctx: &mut Ctx, key: &str, v: &Value, range: Range) -> Option<i64> {
    let i = match v {
        Value::Integer(i) => *i,
        _ => {
            ctx.error(
                key,
                Some(v),
                format!("must be an integer {}", range.describe()),
            );
            return None;
        }
    };
    if !range.contains(i as f64) {
        ctx.error(
            key,
            Some(v),
            format!("must be an integer {}", range.describe()),
        );
        return None;
    }
    Some(i)
}

pub(crate) fn string<'v>(ctx: &mut Ctx, key: &str, v: &'v Value, what: &str) -> Option<&'v str> {
    match v {
        Value::String(s) => Some(s),
        _ => {
            ctx.error(key, Some(v), format!("must be a string ({what})"));
            None
        }
    }
}

/// Exactly three elements, each read by `elem` with key `key[i]`.
pub(crate) fn array3<T: Copy + Default>(
    ctx: &mut Ctx,
    key: &str,
    v: &Value,
    what: &str,
    mut elem: impl FnMut(&mut Ctx, &str, &Value) -> Option<T>,
) -> Option<[T; 3]> {
    let a = match v {
        Value::Array(a) if a.len() == 3 => a,
        _ => {
            ctx.error(
                key,
                Some(v),
                format!("must be an array of 3 {what} (x, y, z)"),
            );
            return None;
        }
    };
    let mut out = [T::default(); 3];
    let mut ok = true;
    for (d, e) in a.iter().enumerate() {
        match elem(ctx, &format!("{key}[{d}]"), e) {
            Some(x) => out[d] = x,
            None => ok = false,
        }
    }
    ok.then_some(out)
}

/// Exactly two elements, each read by `elem` with key `key[i]`.
pub(crate) fn array2<T: Copy + Default>(
    ctx: &mut Ctx,
    key: &str,
    v: &Value,
    what: &str,
    mut elem: impl FnMut(&mut Ctx, &str, &Value) -> Option<T>,
) -> Option<[T; 2]> {
    let a = match v {
        Value::Array(a) if a.len() == 2 => a,
        _ => {
            ctx.error(key, Some(v), format!("must be an array of 2 {what}"));
            return None;
        }
    };
    let mut out = [T::default(); 2];
    let mut ok = true;
    for (d, e) in a.iter().enumerate() {
        match elem(ctx, &format!("{key}[{d}]"), e) {
            Some(x) => out[d] = x,
            None => ok = false,
        }
    }
    ok.then_some(out)
}

/// A TOML boolean.
pub(crate) fn boolean(ctx: &mut Ctx, key: &str, v: &Value) -> Option<bool> {
    match v {
        Value::Boolean(b) => Some(*b),
        _ => {
            ctx.error(key, Some(v), "must be true or false");
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_describe_themselves() {
        assert_eq!(Range::POSITIVE.describe(), "> 0");
        assert_eq!(Range::open_closed(0.0, 1.0).describe(), "in (0, 1]");
        assert_eq!(Range::closed(1.0, 8.0).describe(), "in [1, 8]");
        assert!(!Range::POSITIVE.contains(0.0));
        assert!(Range::open_closed(0.0, 1.0).contains(1.0));
    }

    #[test]
    fn edit_distance() {
        assert_eq!(distance("viscosty", "viscosity"), 1);
        assert_eq!(distance("abc", "abc"), 0);
        assert_eq!(distance("", "ab"), 2);
    }
}
