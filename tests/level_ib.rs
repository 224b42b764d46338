//! Level-aware IB (docs/ib.md, "Level-aware IB"): node spacing from surface cells,
//! interaction levels with hysteresis and layer uniformity, tags, and the adjointness of
//! level-aware spreading and interpolation on a three-level hierarchy.

use bolus::fiber::Structure;
use bolus::fluid::{FluidBc, SideBc};
use bolus::ib::interaction::{interaction_levels, raw_level, Interaction, Layers, LevelRule};
use bolus::ib::level_aware::LevelIb;
use bolus::ib::spacing::{node_spacing, surface_spacing};
use bolus::ib::tagging::tag_interaction_levels;
use bolus::ib::{DeltaKernel, Kernel, Stencil1};
use bolus::model::tube::{generate_tube, TubeSpec};
use bolus::rng::Rng;
use bolus::verify::amr::adjoint::{adjoint_check, adjoint_figures, hash01, hierarchy};
use bolus_amr::geom::{IBox, IntVect};
use bolus_amr::{Geometry, PatchHierarchy, PatchLevel};
use std::f64::consts::PI;

#[test]
fn tube_spacing_is_the_circumferential_and_axial_projection() {
    for periodic in [false, true] {
        let mut spec = TubeSpec::paper(0.5, &[(2, 12), (2, 24)]);
        spec.n_z = 8;
        spec.length = 2.0;
        spec.periodic_z = periodic;
        let mesh = generate_tube(&spec).unwrap();
        let s = Structure::from(&mesh);
        s.validate().unwrap();
        let sp = node_spacing(&s, &s.nodes);
        let mut worst = 0.0f64;
        for (k, sk) in sp.iter().enumerate() {
            let [i, j, _] = mesh.node_site(k);
            let nt = mesh.ring_n_theta[i];
            let r = mesh.ring_radius[i];
            let th = |j: usize| 2.0 * PI * (j % nt) as f64 / nt as f64;
            let (t0, tm, tp) = (th(j), th(j + nt - 1), th(j + 1));
            let want = [
                r * ((tp.cos() - t0.cos()).abs()).max((t0.cos() - tm.cos()).abs()),
                r * ((tp.sin() - t0.sin()).abs()).max((t0.sin() - tm.sin()).abs()),
                mesh.dz,
            ];
            for d in 0..3 {
                worst = worst.max((sk[d] - want[d]).abs());
            }
        }
        println!("tube spacing, periodic {periodic}: max |s - exact| = {worst:e}");
        assert!(
            worst <= 1e-12,
            "periodic {periodic}: max |s - exact| = {worst:e}"
        );
    }
}

#[test]
fn sheared_quad_long_diagonal_sets_the_spacing() {
    let x = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.625, 0.75, 0.25],
        [0.625, 0.75, 0.25],
    ];
    let s = surface_spacing(&x, &[[0, 1, 2, 3]], &[None; 3]);
    for sk in &s {
        // edges project to 1 and 0.625 in x; the long diagonal 0-2 to 1.625
        assert_eq!(*sk, [1.625, 0.75, 0.25]);
    }
    // a triangle repeats its last node
    let t = surface_spacing(&x, &[[0, 1, 3, 3]], &[None; 3]);
    assert_eq!(t[0], [1.0, 0.75, 0.25]);
}

/// `h_l = (4, 4, 8) / 2^l`; the spacing binds in x (`s = (a, 0.1, 0.1)`).
fn levels3() -> Vec<[f64; 3]> {
    vec![[4.0, 4.0, 8.0], [2.0, 2.0, 4.0], [1.0, 1.0, 2.0]]
}

#[test]
fn interaction_levels_hysteresis_at_the_thresholds() {
    let h = levels3();
    let rule = LevelRule::default();
    let lv = |a: f64, prev: Option<u8>| raw_level(&h, &[a, 0.1, 0.1], prev, &rule);
    // no history: finest with h >= 2 s
    assert_eq!(lv(1.0, None), (1, false));
    assert_eq!(lv(0.5, None), (2, false));
    assert_eq!(lv(2.0, None), (0, false));
    assert_eq!(lv(2.01, None), (0, true));
    // finer only at h >= 2.2 s: level 2 has h = 1
    assert_eq!(lv(0.47, Some(1)), (1, false)); // 1 < 1.034
    assert_eq!(lv(0.45, Some(1)), (2, false)); // 1 >= 0.99
    assert_eq!(lv(0.95, Some(0)), (0, false)); // level 1: 2 < 2.09
    assert_eq!(lv(0.9, Some(0)), (1, false)); // 2 >= 1.98, level 2: 1 < 1.98
    assert_eq!(lv(0.4, Some(0)), (2, false)); // straight to the finest with the margin
                                              // coarser only at h < 1.8 s
    assert_eq!(lv(0.54, Some(2)), (2, false)); // 1 >= 0.972
    assert_eq!(lv(0.56, Some(2)), (1, false)); // 1 < 1.008: to the nominal level
    assert_eq!(lv(1.05, Some(1)), (1, false)); // 2 >= 1.89 (nominal would be 0)
    assert_eq!(lv(1.12, Some(1)), (0, false)); // 2 < 2.016
    assert_eq!(lv(2.1, Some(2)), (0, true));
    // leak: level 0, kernel scale 2 s / h_0 in the failing direction
    let x = vec![[0.0; 3], [50.0, 0.0, 0.0]];
    let inter = interaction_levels(
        &[[2.5, 0.1, 5.0], [1.0, 0.1, 0.1]],
        &h,
        None,
        Layers {
            x: &x,
            period: &[None; 3],
            groups: &[0, 1],
        },
        Kernel::Ib4,
        &rule,
    );
    assert_eq!(inter.level, vec![0, 1]);
    assert_eq!(inter.leak, vec![true, false]);
    assert_eq!(inter.width[0], [5.0, 4.0, 10.0]);
    assert_eq!(inter.width[1], [2.0, 2.0, 4.0]);
}

#[test]
fn interaction_levels_are_uniform_along_a_layer_within_a_kernel_width() {
    // h_l = 1, 0.5, 0.25; IB_4 (w = 2): a level-0 node reaches |dx| < 2
    let h = vec![[1.0; 3], [0.5; 3], [0.25; 3]];
    let n = 41;
    let mut x: Vec<[f64; 3]> = (0..n).map(|k| [0.25 * k as f64, 0.0, 0.0]).collect();
    let mut s = vec![[0.1; 3]; n];
    s[20] = [0.45, 0.1, 0.1]; // raw level 0 at x = 5
    let mut groups = vec![0u32; n];
    // a node of another layer beside it keeps its own level
    x.push([5.0, 0.01, 0.0]);
    s.push([0.1; 3]);
    groups.push(1);
    let inter = interaction_levels(
        &s,
        &h,
        None,
        Layers {
            x: &x,
            period: &[None; 3],
            groups: &groups,
        },
        Kernel::Ib4,
        &LevelRule::default(),
    );
    for (k, xk) in x.iter().enumerate().take(n) {
        let want = if (13..=27).contains(&k) { 0 } else { 2 };
        assert_eq!(inter.level[k], want, "node {k} at x = {}", xk[0]);
    }
    assert_eq!(inter.level[n], 2);
    // periodic: the reach wraps (period 10.25, node 0 at distance 0.25 from node 40)
    let mut s2 = vec![[0.1; 3]; n];
    s2[0] = [0.45, 0.1, 0.1];
    let inter = interaction_levels(
        &s2,
        &h,
        None,
        Layers {
            x: &x[..n],
            period: &[Some(0.25 * n as f64), None, None],
            groups: &groups[..n],
        },
        Kernel::Ib4,
        &LevelRule::default(),
    );
    for k in 0..n {
        let dist = (0.25 * k as f64).min(0.25 * (n - k) as f64);
        let want = if dist < 2.0 { 0 } else { 2 };
        assert_eq!(inter.level[k], want, "periodic node {k}");
    }
}

#[test]
fn broadened_ib4_keeps_its_identities_on_the_finer_lattice() {
    let k = Kernel::Ib4;
    let mut rng = Rng(0x1234_5678_9abc_def1);
    let (mut e0, mut e1, mut e2) = (0.0f64, 0.0f64, 0.0f64);
    for scale in [2.0, 4.0] {
        for _ in 0..2000 {
            let t = rng.uniform() * 40.0 - 20.0;
            let st = Stencil1::new(&k, t, scale);
            let (mut s0, mut s1, mut s2) = (0.0, 0.0, 0.0);
            for (m, w) in st.weights().iter().enumerate() {
                let r = (st.i0 + m as i64) as f64 - t;
                s0 += w;
                s1 += w * r;
                s2 += w * w;
            }
            e0 = e0.max((s0 - 1.0).abs());
            e1 = e1.max(s1.abs());
            // each of the `scale` sub-lattices carries 3/8 / scale^2
            e2 = e2.max((s2 - 0.375 / scale).abs());
        }
    }
    println!("IB_4 at scales 2, 4: sum {e0:e}, first moment {e1:e}, sum of squares {e2:e}");
    assert!(e0 <= 1e-14, "sum: {e0:e}");
    assert!(e1 <= 1e-14, "first moment: {e1:e}");
    assert!(e2 <= 1e-14, "sum of squares: {e2:e}");
    assert!(k.half_width() == 2.0);
}

fn bx(lo: [i64; 3], hi: [i64; 3]) -> IBox {
    IBox::new(IntVect(lo), IntVect(hi))
}

/// 16 x 16 x 8 cells on the unit cube (dz = 2 dx), x low wall, x high traction, y and z
/// periodic; level 1 three boxes (one on the wall, touching both z sides), level 2 two boxes.
#[test]
fn level_aware_transfer_is_adjoint_with_the_composite_weights() {
    let f = adjoint_figures();
    let (per_level, broadened, err) = (f.per_level, f.broadened, f.adjoint_rel_err);
    assert!(
        per_level.iter().all(|&c| c >= 30),
        "per level {per_level:?}"
    );
    assert!(
        broadened[1] >= 10 && broadened[2] >= 10,
        "broadened {broadened:?}"
    );
    println!("adjoint_rel_err {err:e}, nodes per level {per_level:?}, broadened {broadened:?}");
    assert!(err <= 1e-12, "adjoint_rel_err {err:e}");
}

#[test]
fn placement_keeps_supports_off_coarse_fine_interfaces() {
    let (hier, bc) = hierarchy();
    let h: Vec<[f64; 3]> = hier.levels.iter().map(|l| l.geom.dx).collect();
    let ib = LevelIb::new(hier.clone(), bc, Kernel::Ib4);
    // level-2 box D is y in [0.1875, 0.4375], x in [0, 0.25], z in [0.25, 0.75]
    let xs = [
        [0.1, 0.30, 0.5], // inside D: level 2
        [0.1, 0.19, 0.5], // 0.0025 inside D's y side: support crosses it, level 1
        [0.0, 0.30, 0.5], // on the wall inside D: support clipped there, level 2
        [0.1, 0.30, 0.5], // inside D, width h_0 (scale 4 on level 2 does not fit): 1
        [0.9, 0.9, 0.1],  // outside every refined box: 0
    ];
    let width = [h[2], h[2], h[2], h[0], h[2]];
    let place = ib.place(&xs, &width);
    assert_eq!(place.level, vec![2, 1, 2, 1, 0]);
    assert_eq!(place.scale[3], [2.0, 2.0, 2.0]);
    assert_eq!(place.scale[1], [1.0; 3]);
    // every placed node's stencil cells (both sides of each face) lie in its level's boxes
    let mut rng = Rng(77);
    let xs: Vec<[f64; 3]> = (0..400)
        .map(|_| [0.4 * rng.uniform(), 0.5 * rng.uniform(), rng.uniform()])
        .collect();
    let width: Vec<[f64; 3]> = (0..400).map(|k| h[k % 3]).collect();
    let place = ib.place(&xs, &width);
    for (k, &x) in xs.iter().enumerate() {
        let t = place.level[k] as usize;
        if t == 0 {
            continue;
        }
        let lev = &hier.levels[t];
        let g = &lev.geom;
        for d in 0..3 {
            let mut lo = [0i64; 3];
            let mut hi = [0i64; 3];
            for e in 0..3 {
                let off = if e == d { 0.0 } else { 0.5 };
                let st = Stencil1::new(&Kernel::Ib4, x[e] / g.dx[e] - off, place.scale[k][e]);
                lo[e] = st.i0 - i64::from(e == d);
                hi[e] = st.i0 + st.n as i64 - 1;
            }
            for c in bx(lo, hi).iter() {
                let mut w = c;
                let mut inside = true;
                for e in 0..3 {
                    let n = g.domain.len(e);
                    if g.periodic[e] {
                        w[e] = w[e].rem_euclid(n);
                    } else if w[e] < 0 || w[e] >= n {
                        inside = false;
                    }
                }
                if inside {
                    assert!(
                        lev.boxes().iter().any(|b| b.contains(w)),
                        "node {k} on level {t}: support cell {c:?} outside the level"
                    );
                }
            }
        }
    }
}

#[test]
fn tags_cover_every_support_on_every_coarser_level() {
    let g0 = Geometry::new([16, 16, 8], [0.0; 3], [1.0; 3], [false, true, true]);
    let r = IntVect::new(2, 2, 2);
    let geoms = vec![g0.clone(), g0.refine(r), g0.refine(r).refine(r)];
    let h: Vec<[f64; 3]> = geoms.iter().map(|g| g.dx).collect();
    let mut rng = Rng(4242);
    let n = 300;
    let xs: Vec<[f64; 3]> = (0..n)
        .map(|_| [rng.uniform(), rng.uniform(), rng.uniform()])
        .collect();
    let level: Vec<u8> = (0..n).map(|k| (k % 3) as u8).collect();
    let inter = Interaction {
        width: level.iter().map(|&l| h[l as usize]).collect(),
        leak: vec![false; n],
        level,
    };
    let w = Kernel::Ib4.half_width();
    for buffer in [[0i64; 3], [1, 2, 1]] {
        let tags = tag_interaction_levels(&geoms, &xs, &inter, Kernel::Ib4, &[buffer; 2]);
        assert_eq!(tags.len(), 2);
        let mut checked = 0;
        for (k, &lk) in inter.level.iter().enumerate() {
            for (l, t) in tags.iter().enumerate().take(lk as usize) {
                let g = &geoms[l];
                // cells meeting the open support (X - w ell, X + w ell), periodic y, z
                let rng_d = |d: usize| -> Vec<i64> {
                    let (xk, a, hd) = (xs[k][d], w * inter.width[k][d], g.dx[d]);
                    let lo = ((xk - a) / hd).floor() as i64 - 1;
                    let hi = ((xk + a) / hd).ceil() as i64 + 1;
                    (lo..=hi)
                        .filter(|&i| (i + 1) as f64 * hd > xk - a && (i as f64) * hd < xk + a)
                        .collect()
                };
                for i in rng_d(0) {
                    for j in rng_d(1) {
                        for kk in rng_d(2) {
                            if i < 0 || i >= g.domain.len(0) {
                                continue;
                            }
                            let c = IntVect::new(
                                i,
                                j.rem_euclid(g.domain.len(1)),
                                kk.rem_euclid(g.domain.len(2)),
                            );
                            assert!(t.get(c), "node {k} level {l}: cell {c:?} untagged");
                            checked += 1;
                        }
                    }
                }
            }
        }
        assert!(checked > 1000, "{checked}");
    }
    // one node: exactly its support cells grown by the buffer, nothing else
    let one = Interaction {
        level: vec![2],
        leak: vec![false],
        width: vec![h[2]],
    };
    let x = [[0.53, 0.51, 0.55]];
    let tags = tag_interaction_levels(&geoms, &x, &one, Kernel::Ib4, &[[1, 2, 1]; 2]);
    // level 1, h = (1/32, 1/32, 1/16), support half-width (1/32, 1/32, 1/16): cells x 15..17
    // (16.96 -+ 1), y 15..17 (16.32 -+ 1), z 7..9 (8.8 -+ 1), grown by (1, 2, 1)
    assert_eq!(tags[1].count(), 5 * 7 * 5);
    assert_eq!(tags[1].bounding_box(), bx([14, 13, 6], [18, 19, 10]));
    // level 0, h = (1/16, 1/16, 1/8): cells x 7..8 (8.48 -+ 0.5), y 7..8, z 3..4, grown
    assert_eq!(tags[0].count(), 4 * 6 * 4);
    assert_eq!(tags[0].bounding_box(), bx([6, 5, 2], [9, 10, 5]));
}

/// The whole chain on a z-periodic tube: spacing, interaction levels, tags, Berger-Rigoutsos
/// boxes, placement and the adjointness on the hierarchy built from the tags.
#[test]
fn tube_levels_from_tags_place_every_node_on_its_interaction_level() {
    use bolus::ib::spacing::surface_groups;
    use bolus_amr::{berger_rigoutsos, ClusterParams};
    let spec = TubeSpec {
        inner_radius: 0.25,
        outer_radius: 0.35,
        length: 1.0,
        layers: vec![(2, 96), (2, 192), (2, 384)],
        n_z: 64,
        modulus: 1.0,
        periodic_z: true,
        hold_ends: false,
        predilate_inner_radius: None,
    };
    let mesh = generate_tube(&spec).unwrap();
    let s = Structure::from(&mesh);
    let g0 = Geometry::new(
        [16, 16, 8],
        [-0.5, -0.5, 0.0],
        [0.5, 0.5, 1.0],
        [false, false, true],
    );
    let r = IntVect::new(2, 2, 2);
    let geoms = vec![g0.clone(), g0.refine(r), g0.refine(r).refine(r)];
    let h: Vec<[f64; 3]> = geoms.iter().map(|g| g.dx).collect();
    let sp = node_spacing(&s, &s.nodes);
    let groups = surface_groups(s.n_nodes(), s.surface_cells.as_ref().unwrap());
    assert_eq!(
        *groups.iter().max().unwrap(),
        5,
        "one group per ring surface"
    );
    let inter = interaction_levels(
        &sp,
        &h,
        None,
        Layers {
            x: &s.nodes,
            period: &s.period,
            groups: &groups,
        },
        Kernel::Ib4,
        &LevelRule::default(),
    );
    assert!(inter.leak.iter().all(|&l| !l));
    let mut count = [0usize; 3];
    for &l in &inter.level {
        count[l as usize] += 1;
    }
    assert!(
        count.iter().all(|&c| c > 1000),
        "interaction levels {count:?}"
    );
    let tags = tag_interaction_levels(&geoms, &s.nodes, &inter, Kernel::Ib4, &[[2, 2, 2]; 2]);
    let params = ClusterParams::new(0.7, [2, 2, 2], [16, 16, 16]);
    let b1: Vec<IBox> = berger_rigoutsos(&tags[0], &params)
        .iter()
        .map(|b| b.refine(r))
        .collect();
    let b2: Vec<IBox> = berger_rigoutsos(&tags[1], &params)
        .iter()
        .map(|b| b.refine(r))
        .collect();
    let l1 = PatchLevel::new(geoms[1].clone(), b1.clone());
    let rule1 = bolus_amr::NestingRule::new(r, 1, geoms[1].domain).with_periodic(g0.periodic);
    assert!(rule1.is_nested(&b2, &b1), "level 2 not nested in level 1");
    let hier = PatchHierarchy {
        levels: vec![
            PatchLevel::chopped(g0, [8, 8, 8], 2),
            l1,
            PatchLevel::new(geoms[2].clone(), b2),
        ],
        ratios: vec![r, r],
    };
    let bc = FluidBc {
        sides: [
            SideBc::Wall,
            SideBc::Wall,
            SideBc::Wall,
            SideBc::Traction {
                backflow: 0.0,
                full: true,
            },
            SideBc::Periodic,
            SideBc::Periodic,
        ],
    };
    let ib = LevelIb::new(hier, bc, Kernel::Ib4);
    let place = ib.place(&s.nodes, &inter.width);
    // the tags suffice: every node transfers on its interaction level or finer, with the
    // kernel scaled to its interaction level's cell size
    let mut pairs = std::collections::BTreeMap::new();
    for k in 0..s.n_nodes() {
        let (li, lt) = (inter.level[k] as usize, place.level[k] as usize);
        *pairs.entry((li, lt)).or_insert(0usize) += 1;
        assert!(lt >= li, "node {k}: interaction level {li}, placed on {lt}");
        let want: [f64; 3] = std::array::from_fn(|d| h[li][d] / h[lt][d]);
        assert_eq!(place.scale[k], want, "node {k}");
    }
    println!("(interaction, transfer) level counts: {pairs:?}");
    let mut rng = Rng(99);
    let fs: Vec<[f64; 3]> = (0..s.n_nodes())
        .map(|_| {
            [
                rng.uniform() - 0.5,
                rng.uniform() - 0.5,
                rng.uniform() - 0.5,
            ]
        })
        .collect();
    let t0 = std::time::Instant::now();
    let g = ib.spread(&place, &s.nodes, &fs);
    let t_spread = t0.elapsed().as_secs_f64();
    let t0 = std::time::Instant::now();
    let _ = ib.interpolate(&place, &g, &s.nodes);
    let t_interp = t0.elapsed().as_secs_f64();
    println!("tube: spread {t_spread:.3} s, interpolate {t_interp:.3} s (not a benchmark)");
    let err = adjoint_check(&ib, &place, &s.nodes, &fs, hash01);
    println!(
        "tube: {} nodes, interaction levels {count:?}, boxes {:?}, adjoint_rel_err {err:e}",
        s.n_nodes(),
        ib.hierarchy
            .levels
            .iter()
            .map(|l| l.num_patches())
            .collect::<Vec<_>>()
    );
    assert!(err <= 1e-12, "adjoint_rel_err {err:e}");
}

/// Interpolation from every level, broadened or not, reproduces a velocity field linear in
/// the directions tangential to each component's faces (IB_4's zero first moment; the
/// restriction onto covered faces averages tangential children symmetrically), and a fully
/// linear field on the finest level. Where a coarse node reads a covered face on a
/// coarse-fine interface plane, the restriction folds the missing side's hat weight onto the
/// plane (`plane_weight`), which moves its centre by `(r - 1)/4` fine cells in the normal
/// direction: the error of a fully linear field there is at most `h_{m+1} / 4 |du_d/dx_d|`.
#[test]
fn level_aware_interpolation_is_exact_for_linear_fields() {
    use bolus::ib::level_aware::FaceData;
    use bolus_amr::geom::Centring;
    use bolus_amr::LevelData;
    let (hier, bc) = hierarchy();
    let h: Vec<[f64; 3]> = hier.levels.iter().map(|l| l.geom.dx).collect();
    let ib = LevelIb::new(hier, bc, Kernel::Ib4);
    let coef = [
        [0.3, 1.0, -2.0, 0.5],
        [-1.2, 0.25, 0.75, -1.5],
        [2.0, -0.5, 1.25, 0.125],
    ];
    // `normal`: whether u_d varies along x_d too
    let lin = |d: usize, x: [f64; 3], normal: bool| {
        let mut v = coef[d][0];
        for e in 0..3 {
            if e != d || normal {
                v += coef[d][e + 1] * x[e];
            }
        }
        v
    };
    let field = |normal: bool| -> Vec<FaceData> {
        let mut u: Vec<FaceData> = ib
            .hierarchy
            .levels
            .iter()
            .map(|l| {
                [0, 1, 2].map(|d| {
                    let mut ud = LevelData::new(l, Centring::Face(d), 0);
                    for p in 0..l.num_patches() {
                        let a = ud.patch_mut(p);
                        for pt in l.valid(p, Centring::Face(d)).iter() {
                            let x = l.geom.position(pt, Centring::Face(d));
                            a.set(pt[0], pt[1], pt[2], lin(d, x, normal));
                        }
                    }
                    ud
                })
            })
            .collect();
        ib.average_down(&mut u);
        u
    };
    let mut rng = Rng(31337);
    // supports clear of the wall, the traction side and the periodic seams
    let xs: Vec<[f64; 3]> = (0..300)
        .map(|n| match n % 2 {
            0 => [
                0.25 + 0.5 * rng.uniform(),
                0.25 + 0.5 * rng.uniform(),
                0.35 + 0.3 * rng.uniform(),
            ],
            _ => [
                0.28 + 0.32 * rng.uniform(),
                0.45 + 0.22 * rng.uniform(),
                0.35 + 0.3 * rng.uniform(),
            ],
        })
        .collect();
    let width: Vec<[f64; 3]> = (0..xs.len()).map(|k| h[k % 3]).collect();
    let place = ib.place(&xs, &width);
    let mut seen = [[false; 2]; 3];
    for k in 0..xs.len() {
        seen[place.level[k] as usize][usize::from(place.scale[k][0] > 1.0)] = true;
    }
    assert!(
        seen[0][0] && seen[1][0] && seen[1][1] && seen[2][0] && seen[2][1],
        "levels and scales covered: {seen:?}"
    );
    let finest = (ib.hierarchy.num_levels() - 1) as u8;
    // worst error of the tangential field (all nodes), the full field on the finest level,
    // and the full field elsewhere
    let mut worst = [0.0f64; 3];
    for normal in [false, true] {
        let uk = ib.interpolate(&place, &field(normal), &xs);
        for (k, (x, v)) in xs.iter().zip(&uk).enumerate() {
            for (d, vd) in v.iter().enumerate() {
                let e = (vd - lin(d, *x, normal)).abs();
                let slot = match (normal, place.level[k] == finest) {
                    (false, _) => 0,
                    (true, true) => 1,
                    (true, false) => 2,
                };
                worst[slot] = worst[slot].max(e);
            }
        }
    }
    // the fold on level m's interface with level m + 1 moves by a quarter of a level-(m+1)
    // cell: level 1's is the widest
    let fold = (0..3)
        .map(|d| h[1][d] / 4.0 * coef[d][d + 1].abs())
        .fold(0.0, f64::max);
    println!(
        "tangentially linear field: max |U - u(X)| = {:e}; linear field: finest level {:e}, \
         coarser levels {:e} (fold bound {fold:e})",
        worst[0], worst[1], worst[2]
    );
    assert!(worst[0] <= 1e-13, "tangentially linear: {:e}", worst[0]);
    assert!(worst[1] <= 1e-13, "linear, finest level: {:e}", worst[1]);
    assert!(
        worst[2] <= fold,
        "linear, coarser levels: {:e} > {fold:e}",
        worst[2]
    );
}

/// The composite weights of the level-aware transfer against the composite solver's
/// (`bolus_amr::composite::inner::face_weights`), face by face (each face summed over its
/// copies): equal everywhere except on the non-periodic physical sides, where the transfer
/// keeps the single-level `dV` and the solver uses the half cell `dV/2`.
#[test]
fn composite_weights_match_the_solver_except_on_physical_sides() {
    use bolus_amr::composite::inner::face_weights;
    use bolus_amr::composite::CompositeGrid;
    use std::collections::HashMap;
    let (hier, bc) = hierarchy();
    let ib = LevelIb::new(hier.clone(), bc, Kernel::Ib4);
    let grid = CompositeGrid::new(hier.clone());
    let total = |w: &[bolus::ib::level_aware::FaceData]| {
        let mut m: HashMap<(usize, usize, IntVect), f64> = HashMap::new();
        for (l, wl) in w.iter().enumerate() {
            let g = &hier.levels[l].geom;
            for (d, wd) in wl.iter().enumerate() {
                for a in wd.arrays() {
                    for pt in a.valid().iter() {
                        let mut q = pt;
                        for e in 0..3 {
                            if g.periodic[e] {
                                q[e] = q[e].rem_euclid(g.domain.len(e));
                            }
                        }
                        *m.entry((l, d, q)).or_insert(0.0) += a.get(pt[0], pt[1], pt[2]);
                    }
                }
            }
        }
        m
    };
    let mine = total(&ib.face_weights());
    let theirs = total(&face_weights(&grid));
    assert_eq!(mine.len(), theirs.len());
    let (mut sides, mut cf) = (0, 0);
    for (key, &w) in &mine {
        let (l, d, pt) = *key;
        let g = &hier.levels[l].geom;
        let on_side = !g.periodic[d] && (pt[d] == 0 || pt[d] == g.domain.len(d));
        let want = if on_side {
            2.0 * theirs[key]
        } else {
            theirs[key]
        };
        assert!(
            (w - want).abs() <= 1e-15 * g.cell_volume(),
            "level {l} Face({d}) {pt:?}: {w} vs solver {}",
            theirs[key]
        );
        sides += usize::from(on_side && w > 0.0);
        cf += usize::from(l > 0 && w > 1.01 * g.cell_volume());
    }
    assert!(sides > 100 && cf > 100, "{sides} side faces, {cf} CF faces");
}

/// A 2x2x1 hierarchy: a direction no level refines does not hold a node on level 0, but its
/// under-resolution there is still the leak flag with the kernel broadened in it alone (the
/// paper's tube: axial spacing 10/99 against h_z = 0.2).
#[test]
fn an_unrefined_direction_does_not_hold_nodes_on_level_0() {
    let h = [[0.2, 0.2, 0.2], [0.1, 0.1, 0.2], [0.05, 0.05, 0.2]];
    let rule = LevelRule::default();
    let s = [0.04, 0.03, 10.0 / 99.0];
    // x, y pass on level 1 (0.1 >= 0.08), not on 2; z fails everywhere but is never refined
    assert_eq!(raw_level(&h, &s, None, &rule), (1, true));
    // refined directions still decide: x at 0.06 fails level 1 (0.1 < 0.12)
    assert_eq!(raw_level(&h, &[0.06, 0.03, 0.05], None, &rule), (0, false));
    let x = vec![[0.0; 3]];
    let inter = interaction_levels(
        &[s],
        &h,
        None,
        Layers {
            x: &x,
            period: &[None; 3],
            groups: &[0],
        },
        Kernel::Ib4,
        &rule,
    );
    assert_eq!((inter.level[0], inter.leak[0]), (1, true));
    let w = inter.width[0];
    assert_eq!([w[0], w[1]], [0.1, 0.1]);
    assert!((w[2] - 2.0 * 10.0 / 99.0).abs() < 1e-15, "{w:?}");
}

/// Node positions are unwrapped: a node any number of periods away tags the same cells as
/// its image in the domain (a membrane carried twice across the seam).
#[test]
fn tags_of_a_node_periods_away_are_those_of_its_image() {
    let g = Geometry::new([16; 3], [0.0; 3], [1.0; 3], [true, false, true]);
    let geoms = vec![g.clone(), g.refine(IntVect::splat(2))];
    let inter = Interaction {
        level: vec![1],
        leak: vec![false],
        width: vec![[1.0 / 32.0; 3]],
    };
    let tags = |x: [f64; 3]| {
        let t = tag_interaction_levels(&geoms, &[x], &inter, Kernel::Ib4, &[[1, 1, 1]]);
        t[0].iter().collect::<Vec<_>>()
    };
    let home = tags([0.99, 0.5, 0.02]);
    assert!(!home.is_empty());
    for shift in [-2.0, 1.0, 2.0, 3.0] {
        assert_eq!(
            tags([0.99 + shift, 0.5, 0.02 + shift]),
            home,
            "shift {shift}"
        );
    }
}
