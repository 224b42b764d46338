//! Delta kernels, spreading/interpolation adjointness, and the boundary fill of the IB transfer
//! (the CI twin of `bolus verify kernels`).

use bolus::fluid::bc::VelocityGhosts;
use bolus::fluid::FluidBc;
use bolus::ib::boundary::{ghost_rule, transpose_boundary, zero_dirichlet_planes, IbGhostFill};
use bolus::ib::{DeltaKernel, Kernel, LevelIb, Placement, ALL_KERNELS};
use bolus::verify::{self, kernels};
use bolus_amr::geom::Centring;
use bolus_amr::ghost::{outside_region, Side};
use bolus_amr::{Geometry, LevelData, PatchLevel};

#[test]
fn verify_kernels_quick_figures() {
    let r = verify::run("kernels", true).unwrap();
    eprintln!("{}", r.text);
    assert!(r.figure("adjoint_rel_err") <= 1e-12, "{}", r.text);
    assert_eq!(r.figure("thread_max_diff"), 0.0, "{}", r.text);
    assert!(r.figure("patch_split_max_diff") <= 1e-14, "{}", r.text);
    assert!(r.figure("max_moment_err") <= 1e-12, "{}", r.text);
    assert!(r.figure("wall_normal_velocity_rel") <= 1e-14, "{}", r.text);
    let ib4 = &r.figures["kernels"]["IB_4"];
    assert!((ib4["sum_sq_min"].as_f64().unwrap() - 0.375).abs() < 1e-13);
    assert!((ib4["sum_sq_max"].as_f64().unwrap() - 0.375).abs() < 1e-13);
    let ib3 = &r.figures["kernels"]["IB_3"];
    assert!((ib3["sum_sq_max"].as_f64().unwrap() - 0.5).abs() < 1e-13);
    // the 6-point kernel's sum of squares is a constant too
    let ib6 = &r.figures["kernels"]["IB_6"];
    let (a, b) = (
        ib6["sum_sq_min"].as_f64().unwrap(),
        ib6["sum_sq_max"].as_f64().unwrap(),
    );
    assert!(b - a < 1e-13, "IB_6 sum of squares varies: {a} {b}");
    assert!(r.pass, "{}", r.text);
}

#[test]
fn kernel_names_and_values() {
    for k in ALL_KERNELS {
        assert_eq!(Kernel::from_name(k.name()).unwrap(), k);
        assert_eq!(k.phi(k.half_width()), 0.0, "{}", k.name());
        for r in [0.1, 0.7, 1.3, 2.2] {
            assert_eq!(k.phi(r), k.phi(-r), "{} not even", k.name());
        }
    }
    assert_eq!(Kernel::default(), Kernel::Ib4);
    assert!(Kernel::from_name("IB_7").is_err());
    // Peskin 4-point: phi(0) = 1/2, phi(1) = 1/4
    assert!((Kernel::Ib4.phi(0.0) - 0.5).abs() < 1e-15);
    assert!((Kernel::Ib4.phi(1.0) - 0.25).abs() < 1e-15);
    // cubic B-spline: phi(0) = 2/3, phi(1) = 1/6
    assert!((Kernel::Bspline3.phi(0.0) - 2.0 / 3.0).abs() < 1e-15);
    assert!((Kernel::Bspline3.phi(1.0) - 1.0 / 6.0).abs() < 1e-15);
}

/// On walls the interpolation's ghosts (first two layers) are the fluid's own homogeneous
/// ghosts: normal odd reflection about the zero plane, tangential quadratic.
#[test]
fn ghost_fill_matches_fluid_walls() {
    let bc = FluidBc::all_walls();
    let geom = Geometry::new([8, 8, 4], [0.0; 3], [1.0, 1.0, 1.0], [false; 3]);
    let level = PatchLevel::chopped(geom, [4, 4, 4], 4);
    for comp in 0..3 {
        let mut a = LevelData::new(&level, Centring::Face(comp), 2);
        kernels_fill(&mut a, comp as u64);
        zero_dirichlet_planes(&mut a, &bc, comp);
        let mut b = a.clone();
        a.fill_ghosts(&IbGhostFill { bc: &bc, comp });
        b.fill_ghosts(&VelocityGhosts {
            comp,
            bc: &bc,
            t: 0.0,
            nu: 1.0,
            others: [None; 3],
            phi_corr: None,
            wall: bolus::fluid::bc::WallGhost::Points,
        });
        for (pa, pb) in a.arrays().iter().zip(b.arrays()) {
            for (x, y) in pa.data().iter().zip(pb.data()) {
                assert!(
                    (x - y).abs() <= 1e-13 * (1.0 + y.abs()),
                    "comp {comp}: {x} vs {y}"
                );
            }
        }
    }
}

fn kernels_fill(a: &mut LevelData, seed: u64) {
    bolus::verify::multigrid::random_fill(a, seed);
    a.exchange();
}

/// The level-aware transfer on the one-level hierarchy of `level`, and the placement of `xs`
/// at kernel scale 1.
fn one_level(
    level: &std::sync::Arc<bolus_amr::PatchLevel>,
    bc: bolus::fluid::FluidBc,
    k: Kernel,
    xs: &[[f64; 3]],
) -> (LevelIb, Placement) {
    let ib = LevelIb::new(bolus_amr::PatchHierarchy::single(level.clone()), bc, k);
    let place = ib.place(xs, &vec![level.geom.dx; xs.len()]);
    (ib, place)
}

/// A constant force density spread from a uniform lattice of nodes integrates to the total
/// force, and interpolating a constant field away from walls returns it.
#[test]
fn spread_conserves_force_interior() {
    let bc = kernels::mixed_bc();
    let level = kernels::mixed_level(true);
    let xs = vec![[8.3, 7.1, 8.9], [5.0, 0.2, 9.0]];
    let fs = vec![[1.0, -2.0, 0.5], [0.25, 0.5, -1.0]];
    let (ib, place) = one_level(&level, bc, Kernel::Ib4, &xs);
    let g = ib.spread(&place, &xs, &fs).swap_remove(0);
    let vol = level.geom.cell_volume();
    for d in 0..3 {
        let total: f64 = fs.iter().map(|f| f[d]).sum();
        assert!((g[d].sum() * vol - total).abs() < 1e-13, "component {d}");
    }
    let mut u: [LevelData; 3] =
        std::array::from_fn(|d| LevelData::new(&level, Centring::Face(d), 1));
    for (d, ud) in u.iter_mut().enumerate() {
        ud.set_val(d as f64 + 1.0);
    }
    let uk = ib.interpolate(&place, &[u], &xs);
    for uv in &uk {
        for (d, v) in uv.iter().enumerate() {
            assert!((v - (d as f64 + 1.0)).abs() < 1e-13, "{uk:?}");
        }
    }
}

/// A normal force on a node lying on a wall spreads to nothing (the adjoint of interpolating
/// a zero normal velocity there); a tangential one is kept.
#[test]
fn normal_force_on_wall_node_is_dropped() {
    let bc = kernels::mixed_bc();
    let level = kernels::mixed_level(true);
    for k in ALL_KERNELS {
        // x low is a wall: the node sits on its plane
        let xs = vec![[0.0, 5.3, 7.7]];
        let (ib, place) = one_level(&level, bc.clone(), k, &xs);
        let g = ib.spread(&place, &xs, &[[1.0, 0.0, 0.0]]).swap_remove(0);
        assert!(g[0].max_abs() < 1e-15, "{}: {}", k.name(), g[0].max_abs());
        let g = ib.spread(&place, &xs, &[[0.0, 1.0, 0.0]]).swap_remove(0);
        assert!(g[1].max_abs() > 1e-3, "{}", k.name());
    }
}

/// The plane-by-plane boundary fill of interpolation gives, bit for bit, the point-by-point
/// rule (`ghost_rule` at every ghost, x, y, z in turn over the full extent of the others), and
/// its transpose the point-by-point transpose, on every kind of side.
#[test]
fn plane_boundary_fill_matches_pointwise_rule() {
    let bc = kernels::mixed_bc();
    let level = kernels::mixed_level(true);
    let g = &level.geom;
    for comp in 0..3 {
        let dom = g.domain.convert(Centring::Face(comp));
        let mut a = LevelData::new(&level, Centring::Face(comp), 3);
        kernels_fill(&mut a, 7 + comp as u64);
        let mut b = a.clone();
        a.fill_boundary(&IbGhostFill { bc: &bc, comp });
        // the reference, point by point
        for arr in b.arrays_mut() {
            for d in 0..3 {
                if g.periodic[d] {
                    continue;
                }
                for high in [false, true] {
                    let side = Side { dir: d, high };
                    let r = outside_region(arr.gbox(), &dom, side).intersect(arr.gbox());
                    for q in r.iter() {
                        let (src, n) = ghost_rule(&bc, comp, side, q, &dom);
                        let mut v = 0.0;
                        for (sp, c) in &src[..n] {
                            v += c * arr.data()[arr.at(*sp)];
                        }
                        let i = arr.at(q);
                        arr.data_mut()[i] = v;
                    }
                }
            }
        }
        for (pa, pb) in a.arrays().iter().zip(b.arrays()) {
            assert!(
                pa.data()
                    .iter()
                    .zip(pb.data())
                    .all(|(x, y)| x.to_bits() == y.to_bits()),
                "fill, comp {comp}"
            );
        }
        // the transpose on random data with ghosts
        let mut a = LevelData::new(&level, Centring::Face(comp), 3);
        bolus::verify::multigrid::random_fill(&mut a, 99 + comp as u64);
        let mut b = a.clone();
        for arr in a.arrays_mut() {
            transpose_boundary(arr, &bc, comp, g);
        }
        for arr in b.arrays_mut() {
            for d in (0..3).rev() {
                if g.periodic[d] {
                    continue;
                }
                for high in [true, false] {
                    let side = Side { dir: d, high };
                    let r = outside_region(arr.gbox(), &dom, side).intersect(arr.gbox());
                    for q in r.iter() {
                        let iq = arr.at(q);
                        let v = arr.data()[iq];
                        if v == 0.0 {
                            continue;
                        }
                        let (src, n) = ghost_rule(&bc, comp, side, q, &dom);
                        for (sp, c) in &src[..n] {
                            let is = arr.at(*sp);
                            arr.data_mut()[is] += c * v;
                        }
                        arr.data_mut()[iq] = 0.0;
                    }
                }
            }
        }
        for (pa, pb) in a.arrays().iter().zip(b.arrays()) {
            assert!(
                pa.data()
                    .iter()
                    .zip(pb.data())
                    .all(|(x, y)| x.to_bits() == y.to_bits()),
                "transpose, comp {comp}"
            );
        }
    }
}

/// `LevelIb::bin` on one level: every node once, in the patch owning its cell, at its
/// position in the domain, in node order within the patch; `spread`/`interpolate` equal their
/// binned forms bit for bit.
#[test]
fn bins_cover_every_node_in_its_patch() {
    let bc = kernels::mixed_bc();
    let level = kernels::mixed_level(true);
    let (xs, fs) = kernels::random_nodes(&level.geom, 3000, 5);
    let (ib, place) = one_level(&level, bc, Kernel::Ib4, &xs);
    let bins = ib.bin(&place, &xs);
    assert_eq!(bins.by_patch.len(), 1);
    assert_eq!(bins.by_patch[0].len(), level.num_patches());
    let mut seen = vec![false; xs.len()];
    for (p, nodes) in bins.by_patch[0].iter().enumerate() {
        let b = level.boxes()[p];
        let mut last = None;
        for &k in nodes {
            let (k, y) = (k as usize, bins.position(k as usize));
            assert!(!seen[k], "node {k} twice");
            seen[k] = true;
            let (yl, c) = bolus::ib::locate(&level.geom, xs[k]);
            assert_eq!(y, yl);
            assert!(b.contains(c), "node {k} in patch {p}");
            assert!(last.map_or(true, |l| k > l), "not in node order");
            last = Some(k);
        }
    }
    assert!(seen.iter().all(|&s| s));
    let g1 = ib.spread(&place, &xs, &fs);
    let g2 = ib.spread_binned(&place, &bins, &fs);
    for d in 0..3 {
        for (a, b) in g1[0][d].arrays().iter().zip(g2[0][d].arrays()) {
            assert_eq!(a.data(), b.data());
        }
    }
    assert_eq!(
        ib.interpolate(&place, &g1, &xs),
        ib.interpolate_binned(&place, &bins, &g1)
    );
    // buffers reused from another node set (more nodes, other patches) bin and place as
    // fresh ones
    let (ys, _) = kernels::random_nodes(&level.geom, 4500, 9);
    let mut reused = ib.bin(&ib.place(&ys, &vec![level.geom.dx; ys.len()]), &ys);
    let mut reused_place = ib.place(&ys, &vec![level.geom.dx; ys.len()]);
    ib.place_into(&xs, &vec![level.geom.dx; xs.len()], &mut reused_place);
    assert_eq!(reused_place, place);
    ib.bin_into(&place, &xs, &mut reused);
    assert_eq!(reused, bins);
    let mut u = vec![[f64::NAN; 3]; 7];
    ib.interpolate_binned_into(&place, &reused, &g1, &mut u);
    assert_eq!(u, ib.interpolate_binned(&place, &bins, &g1));
}
