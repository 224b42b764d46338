//! The figures `bolus verify esophagus` judges a transport run by (docs/esophagus.md,
//! "Verification"), computed from the samples of one run; pure functions of the samples, so
//! each is tested on a made-up history it must accept and one it must reject.

use crate::ib::integrator::nan_max;

/// One output time of an esophagus run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub time: f64,
    /// The bolus's volume (the lumen's excess over rest, length³).
    pub volume: f64,
    /// The same over the body, above an open lower end's outlet
    /// ([`crate::diag::esophagus::BolusFigures::body_volume`]).
    pub body_volume: f64,
    /// Centroid, head (lowest) and tail (highest) z of the bolus.
    pub centroid: f64,
    pub head: f64,
    pub tail: f64,
    /// z of the centreline pressure maximum.
    pub p_max_z: f64,
    /// The CM contraction segment's current ends (NaN when not on the tube).
    pub segment: [f64; 2],
    /// Whether the bolus's head has reached the tube's lower end
    /// ([`crate::diag::esophagus::BolusFigures::at_lower_end`]).
    pub at_lower_end: bool,
    /// Whether it has reached the body's lowest section (the outlet's top)
    /// ([`crate::diag::esophagus::BolusFigures::at_body_end`]).
    pub at_body_end: bool,
    /// The watched segment: lumen CSA at the watched height, its rest CSA, the CM reduction
    /// ratio and the muscle CSA there.
    pub watch_lumen: f64,
    pub watch_rest: f64,
    pub watch_activation: f64,
    pub watch_muscle: f64,
    /// Volume that crossed the lumen's wall since t = 0 (length³, positive: lost).
    pub leaked: f64,
    /// Where the initial bolus's fluid is ([`crate::diag::BolusTracers`]).
    pub tracers: crate::diag::TracerShares,
}

/// The index of the first sample whose bolus reached the lower end, or the number of samples
/// when none did.
pub fn reach_index(s: &[Sample]) -> usize {
    s.iter().position(|x| x.at_lower_end).unwrap_or(s.len())
}

/// The index of the first sample whose bolus reached the body's lower end, or the number of
/// samples when none did: the end of the conservation window.
pub fn body_reach_index(s: &[Sample]) -> usize {
    s.iter().position(|x| x.at_body_end).unwrap_or(s.len())
}

/// `max |V(t) - V(0)| / V(0)` of the body's volume over the samples before `end` (NaN
/// propagates: a NaN volume makes the figure NaN, which no bound accepts).
pub fn max_rel_volume_change(s: &[Sample], end: usize) -> f64 {
    max_rel_change(s, end, |x| x.body_volume)
}

/// The same of the whole tube's volume (the outlet's breathing included; reported).
pub fn tube_volume_max_rel_change(s: &[Sample], end: usize) -> f64 {
    max_rel_change(s, end, |x| x.volume)
}

fn max_rel_change(s: &[Sample], end: usize, v: fn(&Sample) -> f64) -> f64 {
    let vols: Vec<f64> = s[..end.max(1)].iter().map(v).collect();
    crate::diag::esophagus::max_rel_change(&vols)
}

/// `max |leaked| / V_bolus(0)` over the samples before `end`.
pub fn max_rel_leak(s: &[Sample], end: usize) -> f64 {
    let v0 = s[0].volume;
    s[..end.max(1)]
        .iter()
        .map(|x| (x.leaked / v0).abs())
        .fold(0.0, nan_max)
}

/// The bolus speed over the wave speed: `-slope / c` with `slope` the least-squares slope of
/// the centroid's z against time over the samples in `[from, end)` (the bolus moves down, the
/// wave at `c > 0` down). NaN with fewer than two samples.
pub fn speed_ratio(s: &[Sample], from: usize, end: usize, c: f64) -> f64 {
    let w = &s[from.min(end)..end];
    if w.len() < 2 {
        return f64::NAN;
    }
    let n = w.len() as f64;
    let tm = w.iter().map(|x| x.time).sum::<f64>() / n;
    let zm = w.iter().map(|x| x.centroid).sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for x in w {
        sxy += (x.time - tm) * (x.centroid - zm);
        sxx += (x.time - tm) * (x.time - tm);
    }
    -(sxy / sxx) / c
}

/// The first sample with the contraction on the tube (its segment's ends finite): from then
/// on the wave drives the bolus.
pub fn wave_on_index(s: &[Sample]) -> usize {
    s.iter()
        .position(|x| x.segment[0].is_finite())
        .unwrap_or(s.len())
}

/// The first sample at or after `t_full`, the time the whole contraction segment is on the
/// tube (`t0 + dL / c`): from then on the contraction is established. Before it the segment
/// is still entering the tube, shorter than `dL`, and the bolus is squeezed mostly by its own
/// stretched wall, so its pressure can be largest inside it; the paper's "peak pressure at
/// the contraction region" is a statement about the running transport.
pub fn established_index(s: &[Sample], t_full: f64) -> usize {
    s.iter()
        .position(|x| x.time >= t_full * (1.0 - 1e-9))
        .unwrap_or(s.len())
}

/// Whether at every sample in `[from, end)` the pressure maximum lies inside the contraction
/// segment (within `tol`) and behind (above) the bolus's tail (within `tol`). Samples with no
/// segment on the tube fail. Returns the verdict and the number of samples judged.
pub fn peak_in_contraction(s: &[Sample], from: usize, end: usize, tol: f64) -> (bool, usize) {
    let w = &s[from.min(end)..end];
    let ok = w.iter().all(|x| {
        let [lo, hi] = x.segment;
        lo.is_finite()
            && x.p_max_z >= lo - tol
            && x.p_max_z <= hi + tol
            && x.p_max_z >= x.tail - tol
    });
    (ok && !w.is_empty(), w.len())
}

/// The four stages of the watched segment, in order (the paper's §5.1): **rest** (no
/// activation, lumen excess at most 10 % of the segment's largest), **dilation** (no
/// activation, excess at least half the largest), **contraction** (activated, excess at most
/// 25 % of the largest) and **relaxation** (activation over, excess at most 25 %). The
/// largest excess must be at least `min_peak` (the bolus really passed). Returns the verdict
/// and the sample index of each stage found.
pub fn four_stages(s: &[Sample], min_peak: f64) -> (bool, [Option<usize>; 4]) {
    let ex: Vec<f64> = s.iter().map(|x| x.watch_lumen - x.watch_rest).collect();
    let peak = ex.iter().copied().fold(0.0, nan_max);
    let mut found = [None; 4];
    if peak.is_nan() || peak < min_peak {
        return (false, found);
    }
    let mut stage = 0;
    for (i, x) in s.iter().enumerate() {
        let active = x.watch_activation > 0.0;
        let e = ex[i];
        let hit = match stage {
            0 => !active && e <= 0.1 * peak,
            1 => !active && e >= 0.5 * peak,
            2 => active && e <= 0.25 * peak,
            3 => !active && e <= 0.25 * peak,
            _ => false,
        };
        if hit {
            found[stage] = Some(i);
            stage += 1;
            if stage == 4 {
                break;
            }
        }
    }
    (stage == 4, found)
}

/// The share of the initial bolus's fluid (its tracers) below the tube's lower end at the
/// last sample: the bolus emptied.
pub fn emptied_fraction(s: &[Sample]) -> f64 {
    s[s.len() - 1].tracers.out
}

/// `1 - V(end) / V(0)`: the share of the lumen's excess volume gone by the last sample (the
/// emptied fraction as long as no other fluid enters the lumen).
pub fn lumen_emptied_fraction(s: &[Sample]) -> f64 {
    let (v0, v1) = (s[0].volume, s[s.len() - 1].volume);
    1.0 - v1 / v0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A bolus of volume 100 moving down at `v` from z = 40 in a tube whose lower end is at 0,
    /// a wave at 100 with its segment 20 long whose lower end sits 5 behind the centroid; the
    /// watched section at z = 20.
    fn history(v: f64, back_flow: bool) -> Vec<Sample> {
        (0..=50)
            .map(|i| {
                let t = 0.01 * i as f64;
                let c = 40.0 - v * t;
                let seg_lo = c + 5.0;
                let at_watch = (c - 20.0).abs() < 6.0;
                let passed = c < 14.0;
                let active = (20.0 >= seg_lo) && (20.0 <= seg_lo + 20.0);
                let excess = if at_watch {
                    10.0
                } else if passed && back_flow {
                    8.0
                } else {
                    0.0
                };
                let volume = if c - 5.0 < 0.0 {
                    100.0 * (c / 5.0).max(0.0)
                } else {
                    100.0
                };
                Sample {
                    time: t,
                    volume,
                    body_volume: volume,
                    centroid: c,
                    head: (c - 5.0).max(0.0),
                    tail: c + 5.0,
                    p_max_z: seg_lo + 2.0,
                    segment: [seg_lo, seg_lo + 20.0],
                    at_lower_end: c - 5.0 <= 0.0,
                    at_body_end: c - 5.0 <= 0.0,
                    watch_lumen: 0.3 + excess,
                    watch_rest: 0.3,
                    watch_activation: if active { 0.6 } else { 0.0 },
                    watch_muscle: 35.0,
                    leaked: 0.1 * t,
                    tracers: crate::diag::TracerShares {
                        out: 1.0 - volume / 100.0,
                        in_lumen: volume / 100.0,
                        elsewhere: 0.0,
                    },
                }
            })
            .collect()
    }

    #[test]
    fn a_bolus_at_the_wave_speed_passes_and_one_that_flows_back_fails() {
        let s = history(100.0, false);
        let end = reach_index(&s);
        assert_eq!(end, 35, "head at the end when the centroid is at 5");
        assert!(max_rel_volume_change(&s, end) < 1e-12);
        let ratio = speed_ratio(&s, wave_on_index(&s), end, 100.0);
        assert!((ratio - 1.0).abs() < 1e-12, "{ratio}");
        assert!(peak_in_contraction(&s, 0, end, 0.1).0);
        let (ok, found) = four_stages(&s, 5.0);
        assert!(ok, "{found:?}");
        assert!(emptied_fraction(&s) > 0.99);
        assert!(lumen_emptied_fraction(&s) > 0.99);

        let b = history(100.0, true);
        assert!(
            !four_stages(&b, 5.0).0,
            "the lumen refilled behind the wave"
        );
        assert!(
            !four_stages(&s, 20.0).0,
            "a segment the bolus hardly dilated"
        );
    }

    #[test]
    fn a_slow_bolus_and_a_misplaced_peak_are_caught() {
        let s = history(60.0, false);
        let end = reach_index(&s);
        let ratio = speed_ratio(&s, 0, end, 100.0);
        assert!((ratio - 0.6).abs() < 1e-12, "{ratio}");
        let mut m = s.clone();
        m[3].p_max_z = m[3].tail - 3.0;
        assert!(
            !peak_in_contraction(&m, 0, end, 1.0).0,
            "peak inside the bolus"
        );
        m[3].p_max_z = f64::NAN;
        assert!(!peak_in_contraction(&m, 0, end, 1.0).0, "NaN fails");
        // before the contraction is established the peak may sit inside the bolus; from
        // then on it may not
        let mut c = s.clone();
        for x in &mut c[..4] {
            x.p_max_z = x.centroid;
        }
        let from = established_index(&c, 0.04);
        assert_eq!(from, 4);
        assert!(peak_in_contraction(&c, from, end, 1.0).0);
        c[from].p_max_z = c[from].centroid;
        assert!(
            !peak_in_contraction(&c, from, end, 1.0).0,
            "peak once established"
        );
        assert_eq!(established_index(&c, 1.0), c.len(), "never established");
        assert!(
            !peak_in_contraction(&c, c.len(), end, 1.0).0,
            "nothing judged fails"
        );
        let mut v = s.clone();
        v[4].body_volume = f64::NAN;
        assert!(max_rel_volume_change(&v, end).is_nan());
        v[4].body_volume = 98.0;
        assert!((max_rel_volume_change(&v, end) - 0.02).abs() < 1e-12);
        // the conservation window ends at the body's lower end: a loss after it is not judged
        for x in &mut v[10..] {
            x.at_body_end = true;
            x.body_volume = 50.0;
        }
        assert_eq!(body_reach_index(&v), 10);
        assert!((max_rel_volume_change(&v, body_reach_index(&v)) - 0.02).abs() < 1e-12);
        assert!((max_rel_volume_change(&v, end) - 0.5).abs() < 1e-12);
    }
}
