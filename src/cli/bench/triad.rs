//! The triad case of `bolus bench`: the memory bandwidth the other figures are read against.

use super::min_med;
use rayon::prelude::*;
use std::time::Instant;

/// `a = b + s c` over three arrays of `mib` MiB; GB/s counting 24 bytes per element.
pub(super) fn triad(mib: usize, reps: usize) -> (f64, f64) {
    let n = mib * (1 << 20) / 8;
    let chunk = 1 << 16;
    // one NUMA node here, so first touch by one thread is fine; the first repeat is discarded
    let mk = |v: f64| vec![v; n];
    let (mut a, b, c) = (mk(0.0), mk(1.0), mk(2.0));
    let s = 3.0;
    let mut rates = Vec::new();
    for _ in 0..reps + 1 {
        let t0 = Instant::now();
        a.par_chunks_mut(chunk)
            .zip(b.par_chunks(chunk))
            .zip(c.par_chunks(chunk))
            .for_each(|((a, b), c)| {
                for ((a, b), c) in a.iter_mut().zip(b).zip(c) {
                    *a = b + s * c;
                }
            });
        let dt = t0.elapsed().as_secs_f64();
        rates.push(24.0 * n as f64 / dt / 1e9);
    }
    std::hint::black_box(&a);
    rates.remove(0);
    let (lo, med) = min_med(rates.iter().map(|r| -r).collect());
    (-lo, -med)
}
