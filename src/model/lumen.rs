//! The lumen of a tube: the volume enclosed by its inner surface (ring 0), from the
//! Lagrangian nodes alone. Used for the leakage figure (docs/ib.md, "Leakage").
//!
//! The inner surface is the triangulated sheet through the ring-0 nodes: each quad between
//! angles `j, j+1` and sections `k, k+1` is split into two triangles. With the field
//! `F = (x - c_x, y - c_y, 0) / 2` (`div F = 1`, c the tube axis), the divergence theorem
//! gives the enclosed volume as `V = sum_triangles F(centroid) . A_tri`, `A_tri` the
//! outward area vector (exact for a linear field on a flat triangle). `F` has no z
//! component, so the end caps contribute nothing when they are horizontal — true for a tube
//! whose end sections sit on the walls `z = 0` and `z = l` (their nodes do not move in z) —
//! and a z-periodic tube needs no caps at all (its last section joins the first through the
//! minimum image).
use super::tube::TubeMesh;
use crate::fiber::image_near;

/// Volume enclosed by the inner surface of `mesh` with nodes at `x` (unwrapped positions,
/// the same order as `mesh.nodes`), axis through `center` (x, y) along z. Length³.
pub fn lumen_volume(mesh: &TubeMesh, x: &[[f64; 3]], center: [f64; 2]) -> f64 {
    let nt = mesh.ring_n_theta[0];
    let off = mesh.ring_offset[0];
    let period = [None, None, mesh.periodic_z.then_some(mesh.length)];
    let n_bands = if mesh.periodic_z {
        mesh.n_z
    } else {
        mesh.n_z - 1
    };
    let node = |k: usize, j: usize| (k % mesh.n_z) * mesh.nodes_per_section + off + j % nt;
    (0..n_bands)
        .map(|k| {
            let mut v = 0.0;
            for j in 0..nt {
                let a = x[node(k, j)];
                let b = image_near(a, x[node(k, j + 1)], &period);
                let c = image_near(a, x[node(k + 1, j + 1)], &period);
                let d = image_near(a, x[node(k + 1, j)], &period);
                v += flux(a, b, c, center) + flux(a, c, d, center);
            }
            v
        })
        .sum()
}

/// `F(centroid) . A` for the triangle `(p, q, r)`, `A = (q - p) x (r - p) / 2`, with
/// `F = (x - c_x, y - c_y, 0) / 2`. The ring-0 ordering (angle increasing, then z) makes `A`
/// point away from the axis.
fn flux(p: [f64; 3], q: [f64; 3], r: [f64; 3], c: [f64; 2]) -> f64 {
    let u = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
    let w = [r[0] - p[0], r[1] - p[1], r[2] - p[2]];
    let ax = 0.5 * (u[1] * w[2] - u[2] * w[1]);
    let ay = 0.5 * (u[2] * w[0] - u[0] * w[2]);
    let gx = (p[0] + q[0] + r[0]) / 3.0 - c[0];
    let gy = (p[1] + q[1] + r[1]) / 3.0 - c[1];
    0.5 * (gx * ax + gy * ay)
}

/// Tags from the lumen's narrowest gap (`[amr] lumen_cells`; docs/amr.md, "Hierarchy of a
/// run", item 4): per cross-section `k` of `mesh` (nodes at `x`, axis through `center`), the
/// gap is `g_k = 2 min_j rho_j` over its inner-ring nodes (`rho` the distance to the axis).
/// On each level `l` of `geoms` whose cells are too coarse for it, `g_k < cells max(h_x,
/// h_y)`, the level-`l` cells inside the lumen there are tagged: cell centres with `rho <
/// mean_j rho_j` and `z` within half a section spacing of the section's mean `z` (periodic
/// directions wrapped). So the next level holds at least `cells` cells across the gap.
pub fn lumen_gap_tags(
    mesh: &TubeMesh,
    x: &[[f64; 3]],
    center: [f64; 2],
    geoms: &[bolus_amr::Geometry],
    cells: f64,
) -> Vec<bolus_amr::TagSet> {
    use bolus_amr::{Centring, IntVect, TagSet};
    let nt = mesh.ring_n_theta[0];
    let off = mesh.ring_offset[0];
    let dz = mesh.dz;
    let rho = |p: &[f64; 3]| ((p[0] - center[0]).powi(2) + (p[1] - center[1]).powi(2)).sqrt();
    // per section: (gap, mean radius, mean z)
    let sections: Vec<(f64, f64, f64)> = (0..mesh.n_z)
        .map(|k| {
            let (mut rmin, mut rsum, mut zsum) = (f64::INFINITY, 0.0, 0.0);
            for p in (0..nt).map(|j| &x[k * mesh.nodes_per_section + off + j]) {
                let r = rho(p);
                rmin = rmin.min(r);
                rsum += r;
                zsum += p[2];
            }
            (2.0 * rmin, rsum / nt as f64, zsum / nt as f64)
        })
        .collect();
    geoms
        .iter()
        .map(|g| {
            let mut t = TagSet::new(g.domain);
            let h = g.dx[0].max(g.dx[1]);
            let index = |v: f64, d: usize| (v - g.prob_lo[d]) / g.dx[d];
            for &(gap, rmean, zk) in &sections {
                if gap >= cells * h {
                    continue;
                }
                let lo = IntVect::new(
                    index(center[0] - rmean, 0).floor() as i64,
                    index(center[1] - rmean, 1).floor() as i64,
                    index(zk - 0.5 * dz, 2).floor() as i64,
                );
                let hi = IntVect::new(
                    index(center[0] + rmean, 0).ceil() as i64,
                    index(center[1] + rmean, 1).ceil() as i64,
                    index(zk + 0.5 * dz, 2).ceil() as i64,
                );
                for q in bolus_amr::IBox::new(lo, hi).iter() {
                    let c = g.position(q, Centring::Cell);
                    if (c[2] - zk).abs() > 0.5 * dz || rho(&c) >= rmean {
                        continue;
                    }
                    if let Some(w) = g.wrap_cell(q) {
                        t.set(w);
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
    use crate::model::tube::{generate_tube, TubeSpec};
    use std::f64::consts::PI;

    /// The inscribed polygon prism: `V = N/2 r² sin(2π/N) l` exactly, for the reference and a
    /// pre-dilated tube, open or z-periodic, and for a tube shifted off the origin.
    #[test]
    fn lumen_of_a_polygonal_tube_is_the_prism_volume() {
        for periodic in [false, true] {
            for ri in [None, Some(1.15)] {
                let mut spec = TubeSpec::paper(0.2, &[(4, 64)]);
                spec.n_z = 12;
                spec.length = 3.0;
                spec.periodic_z = periodic;
                spec.predilate_inner_radius = ri;
                let mesh = generate_tube(&spec).unwrap();
                let r = ri.unwrap_or(1.0);
                let n = 64.0;
                let exact = 0.5 * n * r * r * (2.0 * PI / n).sin() * spec.length;
                let c = [0.3, -0.7];
                let x: Vec<[f64; 3]> = mesh
                    .nodes
                    .iter()
                    .map(|p| [p[0] + c[0], p[1] + c[1], p[2]])
                    .collect();
                let v = lumen_volume(&mesh, &x, c);
                // open tube: the last section is at z = l; periodic: N_z dz = l
                assert!(
                    (v - exact).abs() <= 1e-12 * exact,
                    "periodic {periodic}, r_i {ri:?}: {v} vs {exact}"
                );
            }
        }
    }

    /// A bulge: the trapezoid rule along z of the polygon areas, checked on a section-wise
    /// radius `r_k = 1 + 0.1 sin(π z_k / l)` (each band is a frustum-like polyhedron whose
    /// volume the triangulation gives exactly as `dz (A_k + A_{k+1} + sqrt-free cross term)/3`
    /// for similar polygons: `dz s (r_k² + r_k r_{k+1} + r_{k+1}²)/3` with `s = N sin(2π/N)/2`).
    #[test]
    fn lumen_of_a_bulge_sums_the_frusta() {
        let mut spec = TubeSpec::paper(0.2, &[(4, 32)]);
        spec.n_z = 21;
        spec.length = 2.0;
        let mesh = generate_tube(&spec).unwrap();
        let rad = |z: f64| 1.0 + 0.1 * (PI * z / spec.length).sin();
        let x: Vec<[f64; 3]> = mesh
            .nodes
            .iter()
            .map(|p| {
                let s = rad(p[2]);
                [p[0] * s, p[1] * s, p[2]]
            })
            .collect();
        let s = 0.5 * 32.0 * (2.0 * PI / 32.0).sin();
        let exact: f64 = (0..spec.n_z - 1)
            .map(|k| {
                let (a, b) = (rad(k as f64 * mesh.dz), rad((k + 1) as f64 * mesh.dz));
                mesh.dz * s * (a * a + a * b + b * b) / 3.0
            })
            .sum();
        let v = lumen_volume(&mesh, &x, [0.0, 0.0]);
        assert!((v - exact).abs() <= 1e-12 * exact, "{v} vs {exact}");
    }

    /// A tube of inner radius 1 on levels of cell size 0.5 and 0.25: with 5 cells required
    /// across the gap (2), the 0.5 level (4 cells across) tags the lumen, every tagged centre
    /// inside it, and the 0.25 level (8 across) tags nothing; narrowing one section's ring to
    /// radius 0.5 tags that section on the 0.25 level too, and only there.
    #[test]
    fn lumen_gap_tags_where_the_cells_are_too_coarse() {
        let spec = TubeSpec {
            inner_radius: 1.0,
            outer_radius: 1.2,
            length: 4.0,
            layers: vec![(2, 16)],
            n_z: 9,
            modulus: 1.0,
            periodic_z: false,
            hold_ends: false,
            predilate_inner_radius: None,
        };
        let mut mesh = generate_tube(&spec).expect("tube");
        mesh.translate([2.0, 2.0, 0.0]);
        let g0 = bolus_amr::Geometry::new([8, 8, 8], [0.0; 3], [4.0; 3], [false; 3]);
        let g1 = g0.refine(bolus_amr::IntVect::splat(2));
        let x = mesh.nodes.clone();
        let t = lumen_gap_tags(&mesh, &x, [2.0, 2.0], &[g0.clone(), g1.clone()], 5.0);
        assert!(
            t[0].count() > 0 && t[1].count() == 0,
            "{} {}",
            t[0].count(),
            t[1].count()
        );
        for q in t[0].iter() {
            let c = g0.position(q, bolus_amr::Centring::Cell);
            assert!(((c[0] - 2.0).powi(2) + (c[1] - 2.0).powi(2)).sqrt() < 1.0);
        }
        let mut y = x.clone();
        let k = 4;
        for j in 0..mesh.ring_n_theta[0] {
            let p = &mut y[k * mesh.nodes_per_section + mesh.ring_offset[0] + j];
            p[0] = 2.0 + 0.5 * (p[0] - 2.0);
            p[1] = 2.0 + 0.5 * (p[1] - 2.0);
        }
        let t = lumen_gap_tags(&mesh, &y, [2.0, 2.0], &[g0, g1.clone()], 5.0);
        assert!(t[1].count() > 0);
        for q in t[1].iter() {
            let c = g1.position(q, bolus_amr::Centring::Cell);
            assert!((c[2] - 2.0).abs() <= 0.25 + 1e-12, "z {}", c[2]);
        }
    }
}
