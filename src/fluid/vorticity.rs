//! Vorticity at cell centres on the MAC grid, and refinement tags where it is large
//! (`[amr] vorticity_tag`; docs/amr.md, "Hierarchy of a run", item 4).

use bolus_amr::{Centring, Geometry, LevelData, TagSet};

/// `|curl u|` (1/time) at the valid cell centres of every patch of one level, from face
/// velocities `u` with one filled ghost layer: each component is averaged to the cell centre
/// from its two faces, `u_c = (u(f) + u(f + e_d)) / 2`, and differentiated centrally,
/// `d_e u_c = (u_c(i + e_e) - u_c(i - e_e)) / (2 h_e)`; second order in `h`.
pub fn vorticity_magnitude(u: &[LevelData; 3]) -> LevelData {
    let level = u[0].level.clone();
    let h = level.geom.dx;
    let mut out = LevelData::new(&level, Centring::Cell, 0);
    out.par_for_each(|p, _, o| {
        let v = *o.valid();
        let a = [0, 1, 2].map(|d| u[d].patch(p));
        // component d at the centre of cell q
        let centre = |d: usize, q: bolus_amr::IntVect| {
            let e = bolus_amr::IntVect::unit(d);
            0.5 * (a[d].data()[a[d].at(q)] + a[d].data()[a[d].at(q + e)])
        };
        // d_e of component d at the centre of cell q
        let grad = |d: usize, e: usize, q: bolus_amr::IntVect| {
            let s = bolus_amr::IntVect::unit(e);
            (centre(d, q + s) - centre(d, q - s)) / (2.0 * h[e])
        };
        for q in v.iter() {
            let w = [
                grad(2, 1, q) - grad(1, 2, q),
                grad(0, 2, q) - grad(2, 0, q),
                grad(1, 0, q) - grad(0, 1, q),
            ];
            let i = o.at(q);
            o.data_mut()[i] = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
        }
    });
    out
}

/// Tags on the levels of `geoms` (each level's whole domain; a run's `AmrRule::geoms` minus
/// the finest): the valid cells of `u[l]` (one ghost filled) with `|curl u| h_l >= velocity`,
/// `h_l = max_d h_l[d]`: the rotation's velocity difference across a cell reaches
/// `velocity` (length/time). A level `u` does not have gets no tags.
pub fn vorticity_tags(u: &[[LevelData; 3]], geoms: &[Geometry], velocity: f64) -> Vec<TagSet> {
    geoms
        .iter()
        .enumerate()
        .map(|(l, g)| {
            let mut t = TagSet::new(g.domain);
            if let Some(ul) = u.get(l) {
                assert_eq!(ul[0].level.geom.domain, g.domain, "level {l} geometry");
                let threshold = velocity / g.dx.iter().copied().fold(0.0, f64::max);
                let w = vorticity_magnitude(ul);
                for p in 0..w.num_patches() {
                    let a = w.patch(p);
                    for q in a.valid().iter() {
                        if a.get(q[0], q[1], q[2]) >= threshold {
                            t.set(q);
                        }
                    }
                }
            }
            t
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use bolus_amr::PatchLevel;

    /// Face values of `f` (component d at its face centres) on the periodic unit cube `n^3` in
    /// 4 patches, ghosts exchanged.
    fn faces(n: i64, f: impl Fn(usize, [f64; 3]) -> f64) -> [LevelData; 3] {
        let g = Geometry::new([n; 3], [0.0; 3], [1.0; 3], [true; 3]);
        let level = PatchLevel::chopped(g.clone(), [n / 2, n / 2, n], 2);
        [0, 1, 2].map(|d| {
            let c = Centring::Face(d);
            let mut u = LevelData::new(&level, c, 1);
            for p in 0..u.num_patches() {
                let a = u.patch_mut(p);
                for q in a.valid().iter() {
                    let i = a.at(q);
                    a.data_mut()[i] = f(d, g.position(q, c));
                }
            }
            u.exchange();
            u
        })
    }

    fn max_error(n: i64) -> f64 {
        use std::f64::consts::PI;
        // u = (sin 2 pi y, sin 2 pi z, sin 2 pi x): curl u = -2 pi (cos 2 pi z, cos 2 pi x, cos 2 pi y)
        let u = faces(n, |d, x| (2.0 * PI * x[(d + 1) % 3]).sin());
        let w = vorticity_magnitude(&u);
        let g = &w.level.geom;
        let mut err = 0.0f64;
        for p in 0..w.num_patches() {
            let a = w.patch(p);
            for q in a.valid().iter() {
                let x = g.position(q, Centring::Cell);
                let c = [2, 0, 1].map(|e| 2.0 * PI * (2.0 * PI * x[e]).cos());
                let exact = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
                err = err.max((a.get(q[0], q[1], q[2]) - exact).abs());
            }
        }
        err
    }

    /// Exact for a rigid rotation (`|curl u| = 2 Omega`), second order for a smooth field,
    /// and the tags are the cells above the threshold.
    #[test]
    fn vorticity_is_exact_for_rotation_and_second_order() {
        let omega = 1.5;
        // a rotation is not periodic: check the interior cells only
        let u = faces(8, |d, x| match d {
            0 => -omega * (x[1] - 0.5),
            1 => omega * (x[0] - 0.5),
            _ => 0.0,
        });
        let w = vorticity_magnitude(&u);
        for p in 0..w.num_patches() {
            let a = w.patch(p);
            for q in a.valid().iter() {
                if (1..7).contains(&q[0]) && (1..7).contains(&q[1]) {
                    assert!((a.get(q[0], q[1], q[2]) - 2.0 * omega).abs() < 1e-12);
                }
            }
        }
        let (e16, e32) = (max_error(16), max_error(32));
        let order = (e16 / e32).log2();
        println!("|curl u| error {e16:.3e} -> {e32:.3e}, order {order:.2}");
        assert!(order >= 1.9, "order {order}");
        let geoms = [u[0].level.geom.clone()];
        let h = 1.0 / 8.0;
        let t = vorticity_tags(std::slice::from_ref(&u), &geoms, (2.0 * omega - 1e-9) * h);
        let interior = (1..7).count().pow(2) * 8;
        assert!(t[0].count() >= interior, "tags {}", t[0].count());
        let none = vorticity_tags(std::slice::from_ref(&u), &geoms, (2.0 * omega + 1e-6) * h);
        let edge_max = none[0].count();
        assert!(edge_max < interior, "tags above the threshold {edge_max}");
    }
}
