//! Repeated pairs of `bolus compare --repeat N`: the pair runs N times interleaved, A, B, A,
//! B, ...; repeat i gives the ratios `wall_A,i / wall_B,i` and `step_A,i / step_B,i`, whose
//! median and range are [`Spread`]s. The later repeats must give the same physics figures:
//! [`physics_difference`] is the largest relative difference found (`repeat_max_rel_diff`, 0
//! when every repeat is identical).

use crate::driver::RunSummary;
use crate::verify::{nan_max, nan_min};
use serde_json::Value;

/// Wall time and stepping time (inside the solver's steps, output excluded) of one run,
/// seconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Times {
    pub wall: f64,
    pub stepping: f64,
}

impl Times {
    pub fn of(s: &RunSummary) -> Times {
        Times {
            wall: s.wall_seconds,
            stepping: s.step_seconds,
        }
    }
}

/// Median and range of per-repeat ratios. Any NaN ratio (or none at all) makes all three
/// NaN, so a criterion on them fails.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spread {
    /// The middle ratio (N odd) or the mean of the two middle ones (N even).
    pub median: f64,
    pub min: f64,
    pub max: f64,
}

impl Spread {
    pub fn of(x: &[f64]) -> Spread {
        let nan = Spread {
            median: f64::NAN,
            min: f64::NAN,
            max: f64::NAN,
        };
        if x.is_empty() || x.iter().any(|v| v.is_nan()) {
            return nan;
        }
        let mut sorted = x.to_vec();
        sorted.sort_by(f64::total_cmp);
        let n = sorted.len();
        let median = if n % 2 == 1 {
            sorted[n / 2]
        } else {
            0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
        };
        Spread {
            median,
            min: x.iter().copied().fold(f64::INFINITY, nan_min),
            max: x.iter().copied().fold(f64::NEG_INFINITY, nan_max),
        }
    }
}

/// Summary fields that time or size a run rather than describe its physics: they may differ
/// between repeats.
const TIMING_FIELDS: [&str; 8] = [
    "wall_seconds",
    "step_seconds",
    "output_seconds",
    "ns_per_cell_step",
    "peak_memory_bytes",
    "phases",
    "pvd",
    "ns_per_node_step",
];

/// The largest relative difference `|x - y| / max(|x|, |y|)` between the physics figures of
/// two summaries of one config (every field but [`TIMING_FIELDS`], nested ones included),
/// and the figure's path; `(0, None)` when they are identical. A figure present in one only,
/// a different count of entries or a different non-number is an infinite difference.
pub fn physics_difference(x: &RunSummary, y: &RunSummary) -> (f64, Option<String>) {
    fn walk(x: &Value, y: &Value, path: &str, worst: &mut (f64, Option<String>)) {
        let note = |worst: &mut (f64, Option<String>), d: f64| {
            if exceeds(d, worst.0) {
                *worst = (d, Some(path.to_string()));
            }
        };
        match (x, y) {
            (Value::Number(a), Value::Number(b)) if a != b => {
                let (a, b) = (
                    a.as_f64().unwrap_or(f64::NAN),
                    b.as_f64().unwrap_or(f64::NAN),
                );
                note(worst, (a - b).abs() / a.abs().max(b.abs()));
            }
            (Value::Object(a), Value::Object(b)) => {
                for (k, va) in a {
                    if TIMING_FIELDS.contains(&k.as_str()) {
                        continue;
                    }
                    let sub = if path.is_empty() {
                        k.clone()
                    } else {
                        format!("{path}.{k}")
                    };
                    match b.get(k) {
                        Some(vb) => walk(va, vb, &sub, worst),
                        None => walk(va, &Value::Null, &sub, worst),
                    }
                }
                if b.keys().any(|k| !a.contains_key(k)) {
                    note(worst, f64::INFINITY);
                }
            }
            (Value::Array(a), Value::Array(b)) if a.len() == b.len() => {
                for (i, (va, vb)) in a.iter().zip(b).enumerate() {
                    walk(va, vb, &format!("{path}[{i}]"), worst);
                }
            }
            (a, b) if a != b => note(worst, f64::INFINITY),
            _ => {}
        }
    }
    let mut worst = (0.0, None);
    walk(&x.to_json(), &y.to_json(), "", &mut worst);
    worst
}

/// Whether difference `d` is worse than `worst` (a NaN is worse than any number).
pub fn exceeds(d: f64, worst: f64) -> bool {
    d > worst || (d.is_nan() && !worst.is_nan())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_is_the_median_and_range_of_odd_and_even_counts() {
        let s = Spread::of(&[1.8, 1.6, 1.7]);
        assert_eq!((s.median, s.min, s.max), (1.7, 1.6, 1.8));
        let s = Spread::of(&[1.9, 1.6, 1.7, 1.5]);
        assert_eq!((s.min, s.max), (1.5, 1.9));
        assert!((s.median - 1.65).abs() < 1e-15);
        let one = Spread::of(&[1.55]);
        assert_eq!((one.median, one.min, one.max), (1.55, 1.55, 1.55));
        // a NaN anywhere (first, middle, last) or no ratio at all makes every figure NaN
        for x in [
            &[f64::NAN, 1.6, 1.7][..],
            &[1.6, f64::NAN, 1.7],
            &[1.6, 1.7, f64::NAN, 1.8],
            &[],
        ] {
            let s = Spread::of(x);
            assert!(
                s.median.is_nan() && s.min.is_nan() && s.max.is_nan(),
                "{x:?}"
            );
        }
    }
}
