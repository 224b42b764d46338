//! Where Berger–Rigoutsos cuts a box along one direction, read off that direction's signature.
//!
//! `sig[i]` is the number of tags in plane `lo + i` of the tight box (first and last entries
//! non-zero). A cut `at` splits the box into `[.., at - 1]` and `[at, ..]`. Every function
//! considers only positions in `[amin, amax]`, the cuts the caller admits (both parts long
//! enough), and breaks ties towards the centre of the signature, then the lower position, so
//! the choice is a pure function of the signature.

/// A Laplacian sign change counts as an inflection only when its jump exceeds this (AMReX's
/// `CUT_THRESH`): a jump of 2 is the smallest possible and is as likely noise as an edge.
pub(crate) const INFLECTION_THRESHOLD: i64 = 2;

/// Distance of a cut at offset `i` from the centre of a signature of length `len`, doubled
/// so that it is an integer: 0 for a perfect bisection.
#[inline]
pub(crate) fn centre_distance(i: i64, len: i64) -> i64 {
    (2 * i - len).abs()
}

/// The hole (plane without tags) nearest the centre with `at` in `[amin, amax]`, as
/// `(at, centre_distance)`. Cutting at a hole puts it in the upper part, whose tight box then
/// drops it.
pub(crate) fn hole(sig: &[i64], lo: i64, amin: i64, amax: i64) -> Option<(i64, i64)> {
    let len = sig.len() as i64;
    let mut best: Option<(i64, i64)> = None;
    for (i, &s) in sig.iter().enumerate() {
        let (i, at) = (i as i64, lo + i as i64);
        if s != 0 || at < amin || at > amax {
            continue;
        }
        let c = centre_distance(i, len);
        if !matches!(best, Some((_, bc)) if bc <= c) {
            best = Some((at, c));
        }
    }
    best
}

/// The strongest inflection of the signature with `at` in `[amin, amax]`, as
/// `(at, strength, centre_distance)`.
///
/// With the discrete Laplacian `lap[i] = sig[i+1] - 2 sig[i] + sig[i-1]` (`1 <= i <= len-2`),
/// offset `i` (`2 <= i <= len-2`) is an inflection when `lap[i-1]` and `lap[i]` have strictly
/// opposite signs; its strength is `|lap[i] - lap[i-1]|`, and only strengths above
/// [`INFLECTION_THRESHOLD`] count. The Laplacian is formed on the fly: no allocation.
pub(crate) fn inflection(sig: &[i64], lo: i64, amin: i64, amax: i64) -> Option<(i64, i64, i64)> {
    let n = sig.len();
    if n < 4 {
        return None;
    }
    let lap = |i: usize| sig[i + 1] - 2 * sig[i] + sig[i - 1];
    let mut best: Option<(i64, i64, i64)> = None;
    let mut prev = lap(1);
    for i in 2..=n - 2 {
        let cur = lap(i);
        let at = lo + i as i64;
        if prev.signum() * cur.signum() < 0 && at >= amin && at <= amax {
            let strength = (cur - prev).abs();
            let c = centre_distance(i as i64, n as i64);
            let beaten = matches!(best, Some((_, bs, bc)) if (bs, -bc) >= (strength, -c));
            if strength > INFLECTION_THRESHOLD && !beaten {
                best = Some((at, strength, c));
            }
        }
        prev = cur;
    }
    best
}

/// The first cut of an even chop of `len` planes starting at `lo` into `ceil(len / max)`
/// parts (the first part one plane longer when the division is not exact), kept in
/// `[amin, amax]`.
pub(crate) fn even(lo: i64, len: i64, max: i64, amin: i64, amax: i64) -> i64 {
    let parts = (len + max - 1) / max;
    let first = (len + parts - 1) / parts;
    (lo + first).clamp(amin, amax)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hole_nearest_the_centre_wins() {
        let s = [3, 0, 2, 2, 0, 0, 4, 1];
        assert_eq!(hole(&s, 10, 11, 17), Some((14, 0)));
        assert_eq!(hole(&s, 10, 11, 13), Some((11, 6)));
        assert_eq!(hole(&s, 10, 16, 17), None);
    }

    #[test]
    fn inflection_at_the_edge_of_a_step() {
        // A high plateau then a low one: lap = [_, 0, -4, 4, 0, _], sign change between
        // offsets 2 and 3, so the upper part starts at offset 3.
        let s = [5, 5, 5, 1, 1, 1];
        assert_eq!(inflection(&s, 0, 1, 5), Some((3, 8, 0)));
        assert_eq!(inflection(&s, 0, 4, 5), None);
        // A linear ramp has no inflection; a jump of 2 is below the threshold.
        assert_eq!(inflection(&[1, 2, 3, 4, 5, 6], 0, 1, 5), None);
        assert_eq!(inflection(&[2, 2, 1, 1, 1, 1], 0, 1, 5), None);
    }

    #[test]
    fn even_chop_matches_the_chop_of_boxlist() {
        assert_eq!(even(0, 10, 4, 1, 9), 4); // 10 = 4 + 3 + 3
        assert_eq!(even(5, 8, 4, 6, 12), 9); // 8 = 4 + 4
        assert_eq!(even(0, 5, 4, 2, 3), 3); // 5 = 3 + 2
    }
}
