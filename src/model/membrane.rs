//! Closed spring membranes for the AMR checks (docs/amr.md, "Verification"): a tensioned,
//! z-periodic cylinder whose node spacing varies around it, and a tensioned icosphere.
//!
//! Both carry their surface as triangles, for the node spacing (docs/ib.md, "Node spacing")
//! and for the enclosed volume.
use crate::fiber::{image_near, Spring, Structure};
use std::f64::consts::PI;

/// A structure with its surface triangles (node indices, counter-clockwise seen from outside).
#[derive(Clone, Debug)]
pub struct Membrane {
    pub structure: Structure,
    pub triangles: Vec<[usize; 3]>,
    /// Uniform spring tension `T` (force units) of the pre-stretched springs.
    pub tension: f64,
}

/// A circular cylinder of radius `radius` about the z axis through `center`, z-periodic with
/// period `lz`: `n_z` rings of `n_theta` nodes. Node `i` of a ring sits at the angle
/// `theta_i = phi_i + a sin(phi_i)`, `phi_i = 2 pi i / n_theta`, so the circumferential spacing
/// varies as `1 + a cos(phi)` (`0 <= a < 1`): dense on one side, sparse on the other, which
/// puts the two sides on different interaction levels.
///
/// Circumferential springs (linear, stiffness `k`) have rest lengths `l - T / k`, so every one
/// carries the same tension `T` at the initial lengths `l`; axial springs are at rest. A ring
/// of tension `T` and radius `R` is in equilibrium with a pressure jump `T / (R dz)` per unit
/// area (Laplace's law, `dz = lz / n_z` the spacing of the rings), so the exact flow is at
/// rest.
#[allow(clippy::too_many_arguments)]
pub fn tensioned_cylinder(
    center: [f64; 2],
    radius: f64,
    n_theta: usize,
    n_z: usize,
    lz: f64,
    a: f64,
    k: f64,
    tension: f64,
) -> Membrane {
    assert!((0.0..1.0).contains(&a) && n_theta >= 3 && n_z >= 3);
    let dz = lz / n_z as f64;
    let node = |i: usize, j: usize| j * n_theta + i % n_theta;
    let mut nodes = Vec::with_capacity(n_theta * n_z);
    for j in 0..n_z {
        for i in 0..n_theta {
            let phi = 2.0 * PI * i as f64 / n_theta as f64;
            let th = phi + a * phi.sin();
            nodes.push([
                center[0] + radius * th.cos(),
                center[1] + radius * th.sin(),
                (j as f64 + 0.5) * dz,
            ]);
        }
    }
    let period = [None, None, Some(lz)];
    let dist = |p: usize, q: usize| {
        let b = image_near(nodes[p], nodes[q], &period);
        let d = [0, 1, 2].map(|e| b[e] - nodes[p][e]);
        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
    };
    let mut springs = Vec::new();
    let mut triangles = Vec::new();
    let mut quads = Vec::new();
    for j in 0..n_z {
        for i in 0..n_theta {
            let (p, q) = (node(i, j), node(i + 1, j));
            let l = dist(p, q);
            assert!(
                l > tension / k,
                "tension {tension} too large for spring length {l}"
            );
            springs.push(Spring::new(p, q, k, l - tension / k));
            let up = node(i, (j + 1) % n_z);
            let mut axial = Spring::new(p, up, k, dist(p, up));
            axial.family = 1;
            springs.push(axial);
            let up1 = node(i + 1, (j + 1) % n_z);
            triangles.push([p, q, up1]);
            triangles.push([p, up1, up]);
            quads.push([p, q, up1, up]);
        }
    }
    Membrane {
        structure: Structure {
            nodes,
            springs,
            period,
            surface_cells: Some(quads),
            ..Structure::default()
        },
        triangles,
        tension,
    }
}

/// An icosphere of radius `radius` about `center`: the icosahedron with every edge split
/// `2^subdivisions` times, projected onto the sphere. Springs along every edge (linear,
/// stiffness `k`) are pre-stretched to the uniform tension `T` (rest length `l - T / k`).
pub fn tensioned_icosphere(
    center: [f64; 3],
    radius: f64,
    subdivisions: u32,
    k: f64,
    tension: f64,
) -> Membrane {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut verts: Vec<[f64; 3]> = vec![
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ];
    let mut tris: Vec<[usize; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    let unit = |v: [f64; 3]| {
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        v.map(|c| c / n)
    };
    for v in verts.iter_mut() {
        *v = unit(*v);
    }
    for _ in 0..subdivisions {
        let mut mid = std::collections::HashMap::new();
        let mut split = |a: usize, b: usize, verts: &mut Vec<[f64; 3]>| {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                let m = unit([0, 1, 2].map(|d| verts[a][d] + verts[b][d]));
                verts.push(m);
                verts.len() - 1
            })
        };
        let mut next = Vec::with_capacity(tris.len() * 4);
        for [a, b, c] in tris {
            let (ab, bc, ca) = (
                split(a, b, &mut verts),
                split(b, c, &mut verts),
                split(c, a, &mut verts),
            );
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        tris = next;
    }
    let nodes: Vec<[f64; 3]> = verts
        .iter()
        .map(|v| [0, 1, 2].map(|d| center[d] + radius * v[d]))
        .collect();
    let mut edges = std::collections::BTreeSet::new();
    for t in &tris {
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            edges.insert((a.min(b), a.max(b)));
        }
    }
    let springs = edges
        .into_iter()
        .map(|(a, b)| {
            let l = (0..3)
                .map(|d| (nodes[a][d] - nodes[b][d]).powi(2))
                .sum::<f64>()
                .sqrt();
            assert!(l > tension / k, "tension {tension} too large for edge {l}");
            Spring::new(a, b, k, l - tension / k)
        })
        .collect();
    Membrane {
        structure: Structure {
            nodes,
            springs,
            ..Structure::default()
        },
        triangles: tris,
        tension,
    }
}

/// Volume enclosed by the triangles at node positions `x` (length³): `sum_t (a . (b x c)) / 6`
/// over the triangles `(a, b, c)` oriented outward, exact for the polyhedron. Periodic
/// directions (`period`) use the minimum image of `b` and `c` relative to `a` and need an
/// `F = x / 3` free of the periodic coordinate, so a z-periodic membrane uses
/// `F = (x, y, 0) / 2` instead: `sum_t F(centroid) . A_t`.
pub fn enclosed_volume(x: &[[f64; 3]], triangles: &[[usize; 3]], period: &[Option<f64>; 3]) -> f64 {
    let z_periodic = period[2].is_some();
    let mut v = 0.0;
    for &[i, j, k] in triangles {
        let a = x[i];
        let b = image_near(a, x[j], period);
        let c = image_near(a, x[k], period);
        if z_periodic {
            let e1 = [0, 1, 2].map(|d| b[d] - a[d]);
            let e2 = [0, 1, 2].map(|d| c[d] - a[d]);
            let area = [
                0.5 * (e1[1] * e2[2] - e1[2] * e2[1]),
                0.5 * (e1[2] * e2[0] - e1[0] * e2[2]),
            ];
            let cx = (a[0] + b[0] + c[0]) / 3.0;
            let cy = (a[1] + b[1] + c[1]) / 3.0;
            v += 0.5 * (cx * area[0] + cy * area[1]);
        } else {
            v += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                + a[2] * (b[0] * c[1] - b[1] * c[0]))
                / 6.0;
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fiber::ForceCore;

    fn forces(m: &Membrane) -> Vec<[f64; 3]> {
        let mut core = ForceCore::new(&m.structure).unwrap();
        core.compute(&m.structure, &m.structure.nodes, None, 0.0)
            .unwrap();
        core.forces().to_vec()
    }

    #[test]
    fn the_cylinder_carries_a_uniform_tension_and_no_net_force() {
        let m = tensioned_cylinder([0.5, 0.5], 0.25, 64, 8, 0.25, 0.5, 1000.0, 2.0);
        let f = forces(&m);
        let net = [0, 1, 2].map(|d| f.iter().map(|v| v[d]).sum::<f64>());
        let scale = f.iter().map(|v| v[0].abs() + v[1].abs()).sum::<f64>();
        assert!(net.iter().all(|c| c.abs() <= 1e-12 * scale), "{net:?}");
        // every node is pulled toward the axis (pure circumferential tension), no axial force
        for (x, v) in m.structure.nodes.iter().zip(&f) {
            let r = [x[0] - 0.5, x[1] - 0.5];
            assert!(r[0] * v[0] + r[1] * v[1] < 0.0 && v[2].abs() <= 1e-12);
        }
        // the total inward force balances Laplace's pressure jump: sum |f| = 2 pi T n_z
        let total: f64 = f.iter().map(|v| (v[0] * v[0] + v[1] * v[1]).sqrt()).sum();
        let exact = 2.0 * PI * 2.0 * 8.0;
        assert!((total - exact).abs() <= 5e-3 * exact, "{total} vs {exact}");
    }

    #[test]
    fn enclosed_volumes_converge_to_the_exact_ones() {
        let cyl = tensioned_cylinder([0.1, -0.2], 0.5, 256, 4, 1.0, 0.3, 1.0, 0.0);
        let v = enclosed_volume(&cyl.structure.nodes, &cyl.triangles, &cyl.structure.period);
        let exact = PI * 0.25;
        // a 256-gon of radius 0.5: area (n/2) r^2 sin(2 pi / n) in theory for uniform angles;
        // the non-uniform polygon is within 1e-3 relative
        assert!((v - exact).abs() <= 1e-3 * exact, "{v} vs {exact}");
        let mut errs = Vec::new();
        for s in [2, 3, 4] {
            let sp = tensioned_icosphere([0.3, 0.2, -0.1], 0.4, s, 1.0, 0.0);
            let v = enclosed_volume(&sp.structure.nodes, &sp.triangles, &[None; 3]);
            let exact = 4.0 / 3.0 * PI * 0.4f64.powi(3);
            errs.push((v - exact).abs() / exact);
        }
        // an inscribed polyhedron: second order in the edge length (ratio about 4 per split)
        assert!(errs[0] < 0.05 && errs[1] / errs[2] > 3.5, "{errs:?}");
    }

    #[test]
    fn the_icosphere_has_no_net_force() {
        let m = tensioned_icosphere([0.0; 3], 1.0, 3, 10.0, 0.5);
        let f = forces(&m);
        let net = [0, 1, 2].map(|d| f.iter().map(|v| v[d]).sum::<f64>());
        let scale: f64 = f.iter().map(|v| v[0].abs() + v[1].abs() + v[2].abs()).sum();
        assert!(net.iter().all(|c| c.abs() <= 1e-12 * scale), "{net:?}");
        assert_eq!(m.structure.nodes.len(), 642);
    }
}
