//! Isolines of a field sampled on a rectilinear grid by marching squares: in every grid cell
//! the level's crossings of the four edges, each found by linear interpolation along its
//! edge, are joined in pairs (two crossings: one segment; four, a saddle: the pairs around the
//! cell's corners in order). Segments on a cell edge shared by two cells agree, so the
//! isoline is continuous; it is the isoline of the bilinear interpolant to within the cell.

/// Segments of the isoline `f = level` of `f(i, j)` sampled at `(xs[i], ys[j])`.
pub fn isoline(
    xs: &[f64],
    ys: &[f64],
    f: impl Fn(usize, usize) -> f64,
    level: f64,
) -> Vec<[(f64, f64); 2]> {
    let mut out = Vec::new();
    for i in 1..xs.len() {
        for j in 1..ys.len() {
            // corners counter-clockwise from (i-1, j-1)
            let c = [(i - 1, j - 1), (i, j - 1), (i, j), (i - 1, j)];
            let v = c.map(|(a, b)| f(a, b) - level);
            if v.iter().any(|x| x.is_nan()) {
                continue;
            }
            let mut pts = Vec::with_capacity(4);
            for e in 0..4 {
                let (a, b) = (e, (e + 1) % 4);
                if (v[a] < 0.0) != (v[b] < 0.0) {
                    let w = v[a] / (v[a] - v[b]);
                    let (pa, pb) = ((xs[c[a].0], ys[c[a].1]), (xs[c[b].0], ys[c[b].1]));
                    pts.push((pa.0 + w * (pb.0 - pa.0), pa.1 + w * (pb.1 - pa.1)));
                }
            }
            for pair in pts.chunks_exact(2) {
                out.push([pair[0], pair[1]]);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_isoline_of_a_paraboloid_is_its_circle_to_second_order() {
        // f = x² + y², level 1: every segment end lies on the unit circle up to the linear
        // interpolation's error along an edge, h²/4 at most for f'' = 2 (|f'| >= 1.4 there)
        let mut errs = Vec::new();
        for n in [20, 40] {
            let h = 4.0 / n as f64;
            let g: Vec<f64> = (0..=n).map(|i| -2.0 + i as f64 * h).collect();
            let segs = isoline(&g, &g, |i, j| g[i] * g[i] + g[j] * g[j], 1.0);
            assert!(segs.len() >= n);
            let err = segs
                .iter()
                .flatten()
                .map(|p| ((p.0 * p.0 + p.1 * p.1).sqrt() - 1.0).abs())
                .fold(0.0, f64::max);
            assert!(err <= h * h / 4.0, "n {n}: {err}");
            errs.push(err);
        }
        assert!(errs[0] / errs[1] > 3.0, "{errs:?}");
    }
}
