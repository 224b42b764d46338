//! Regridding: hierarchies built from random tags, the divergence-preserving face transfer,
//! the quadratic cell transfer, the load distribution, and a moving sphere shell regridded
//! whenever the trigger fires.

use bolus_amr::cluster::{ClusterParams, NestingRule, TagSet};
use bolus_amr::data::LevelData;
use bolus_amr::geom::{Centring, IBox, IntVect};
use bolus_amr::level::{Geometry, PatchHierarchy, PatchLevel};
use bolus_amr::regrid::{
    build_hierarchy, cell_of, distribute, imbalance, loads, regrid_cell_data, regrid_cells,
    regrid_face_data, regrid_faces, tag_buffer, tag_nodes, work_estimate, HierarchyParams,
    RegridTrigger,
};
use bolus_amr::transfer::average_down;
use proptest::prelude::*;
use std::sync::{Arc, OnceLock};

fn pool(n: usize) -> &'static rayon::ThreadPool {
    static POOLS: OnceLock<[rayon::ThreadPool; 2]> = OnceLock::new();
    &POOLS.get_or_init(|| {
        [1, 2].map(|t| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .expect("pool")
        })
    })[n - 1]
}

fn b(lo: [i64; 3], hi: [i64; 3]) -> IBox {
    IBox::new(IntVect(lo), IntVect(hi))
}

/// A value in [-1, 1) from a seed and a point, the same whichever patch asks.
fn hash(seed: u64, d: usize, p: IntVect) -> f64 {
    let mut s = seed ^ (d as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    for v in p.0 {
        s = (s ^ v as u64)
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        s ^= s >> 29;
    }
    (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// Sets every valid point of `a` to `f(position)`.
fn set_fn(a: &mut LevelData, f: impl Fn([f64; 3]) -> f64) {
    let level = a.level.clone();
    let c = a.centring;
    for p in 0..a.num_patches() {
        let v = level.valid(p, c);
        let arr = a.patch_mut(p);
        for q in v.iter() {
            arr.set(q[0], q[1], q[2], f(level.geom.position(q, c)));
        }
    }
}

fn set_hash(a: &mut LevelData, seed: u64, d: usize) {
    let level = a.level.clone();
    for p in 0..a.num_patches() {
        let v = level.valid(p, a.centring);
        let arr = a.patch_mut(p);
        for q in v.iter() {
            arr.set(q[0], q[1], q[2], hash(seed, d, q));
        }
    }
}

/// The value at `q` from whichever patch of `a` holds it in its valid region.
fn value_at(a: &LevelData, q: IntVect) -> Option<f64> {
    (0..a.num_patches())
        .find(|&p| a.level.valid(p, a.centring).contains(q))
        .map(|p| a.patch(p).get(q[0], q[1], q[2]))
}

// ---------------------------------------------------------------- hierarchy building

#[derive(Clone, Debug)]
struct Case {
    ratios: [IntVect; 2],
    mult: [i64; 3],
    buffer: i64,
    periodic: [bool; 3],
    efficiency: f64,
    blobs: [Vec<([f64; 3], [f64; 3])>; 2],
    fixed: Option<([f64; 3], [i64; 3])>,
}

fn ratio_pair() -> impl Strategy<Value = [IntVect; 2]> {
    prop_oneof![
        Just([IntVect::splat(2), IntVect::splat(2)]),
        Just([IntVect::splat(4), IntVect::splat(2)]),
        Just([IntVect::splat(2), IntVect::splat(4)]),
        Just([IntVect::new(2, 2, 1), IntVect::new(2, 2, 1)]),
    ]
}

fn blobs() -> impl Strategy<Value = Vec<([f64; 3], [f64; 3])>> {
    prop::collection::vec(
        (
            prop::array::uniform3(0.0f64..1.0),
            prop::array::uniform3(0.3f64..3.0),
        ),
        0..4,
    )
}

fn case() -> impl Strategy<Value = Case> {
    (
        ratio_pair(),
        prop::array::uniform3(1i64..3),
        1i64..3,
        prop::array::uniform3(prop::bool::weighted(0.3)),
        0.5f64..0.9,
        blobs(),
        blobs(),
        prop::option::of((
            prop::array::uniform3(0.0f64..0.8),
            prop::array::uniform3(1i64..4),
        )),
    )
        .prop_map(
            |(ratios, mult, buffer, periodic, efficiency, b0, b1, fixed)| Case {
                ratios,
                mult,
                buffer,
                periodic,
                efficiency,
                blobs: [b0, b1],
                fixed,
            },
        )
}

/// Ellipsoid blobs on `domain`: centres as fractions, semi-axes in cells of level 0 scaled
/// to the level by `scale`.
fn blob_tags(blobs: &[([f64; 3], [f64; 3])], domain: IBox, scale: [f64; 3]) -> TagSet {
    let mut t = TagSet::new(domain);
    let s = domain.size();
    for (c, ax) in blobs {
        let cc = [0, 1, 2].map(|d| domain.lo[d] as f64 + c[d] * s[d] as f64);
        let a = [0, 1, 2].map(|d| ax[d] * scale[d]);
        for q in domain.iter() {
            let r2: f64 = (0..3)
                .map(|d| ((q[d] as f64 + 0.5 - cc[d]) / a[d]).powi(2))
                .sum();
            if r2 <= 1.0 {
                t.set(q);
            }
        }
        t.set(IntVect([0, 1, 2].map(|d| (cc[d] as i64).min(domain.hi[d]))));
    }
    t
}

struct Built {
    params: HierarchyParams,
    tags: Vec<TagSet>,
    base: Arc<PatchLevel>,
}

fn setup(c: &Case) -> Built {
    let n = [16, 16, if c.ratios[0][2] == 1 { 8 } else { 16 }];
    let geom = Geometry::new(n, [0.0; 3], [1.0, 1.0, 0.5], c.periodic);
    let base = PatchLevel::chopped(geom.clone(), [8; 3], 4);
    let bf = [0, 1, 2].map(|d| c.ratios[0][d].max(c.ratios[1][d]) * c.mult[d]);
    let params = HierarchyParams {
        max_levels: 3,
        ratios: c.ratios.to_vec(),
        cluster: ClusterParams::new(c.efficiency, bf, [0, 1, 2].map(|d| 4 * bf[d])),
        nesting_buffer: c.buffer,
        fixed_boxes: c
            .fixed
            .map(|(f, len)| {
                let lo = IntVect([0, 1, 2].map(|d| (f[d] * n[d] as f64) as i64));
                vec![vec![IBox::new(lo, lo + IntVect(len) - IntVect::ONE)]]
            })
            .unwrap_or_default(),
    };
    let d1 = geom.domain.refine(c.ratios[0]);
    let tags = vec![
        blob_tags(&c.blobs[0], geom.domain, [1.0; 3]),
        blob_tags(&c.blobs[1], d1, [0, 1, 2].map(|d| c.ratios[0][d] as f64)),
    ];
    Built { params, tags, base }
}

fn union_tags(boxes: &[IBox], domain: IBox) -> TagSet {
    let mut t = TagSet::new(domain);
    for x in boxes {
        t.set_box(x);
    }
    t
}

/// Every guarantee of `build_hierarchy` on one case; returns the number of levels.
fn check_hierarchy(bt: &Built, h: &PatchHierarchy) -> usize {
    let p = &bt.params;
    let bf = p.cluster.blocking_factor;
    assert!(Arc::ptr_eq(&h.levels[0], &bt.base));
    for l in 0..p.max_levels - 1 {
        let mut want = bt.tags[l].clone();
        for fb in p.fixed_boxes.get(l).into_iter().flatten() {
            want.set_box(fb);
        }
        if want.is_empty() && l + 1 >= h.num_levels() {
            continue;
        }
        assert!(
            l + 1 < h.num_levels(),
            "level {} missing for {} tags",
            l + 1,
            want.count()
        );
        let fine = &h.levels[l + 1];
        let r = h.ratios[l];
        assert_eq!(r, p.ratios[l]);
        let cover = union_tags(fine.boxes(), fine.geom.domain);
        for t in want.iter() {
            let f = IBox::new(t, t).refine(r);
            assert_eq!(
                cover.count_in(&f),
                f.num_pts(),
                "tag {t:?} of level {l} not refined"
            );
        }
        let bx = fine.boxes();
        for (i, x) in bx.iter().enumerate() {
            for (d, &bfd) in bf.iter().enumerate() {
                assert_eq!(x.lo[d].rem_euclid(bfd), 0, "{x:?} not aligned");
                assert_eq!((x.hi[d] + 1).rem_euclid(bfd), 0, "{x:?} not aligned");
                assert!(x.len(d) <= p.cluster.max_box_size[d], "{x:?} too long");
            }
            for y in &bx[i + 1..] {
                assert!(!x.intersects(y), "{x:?} and {y:?} overlap");
            }
        }
        let coarse = &h.levels[l];
        let rule = NestingRule::new(r, p.nesting_buffer, coarse.geom.domain)
            .with_periodic(coarse.geom.periodic);
        assert!(
            rule.is_nested(bx, coarse.boxes()),
            "level {} not nested",
            l + 1
        );
    }
    h.num_levels()
}

fn boxes_of(h: &PatchHierarchy) -> Vec<Vec<IBox>> {
    h.levels.iter().map(|l| l.boxes().to_vec()).collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]
    #[test]
    fn built_hierarchies_cover_tags_aligned_disjoint_nested_same_on_one_and_two_threads(c in case()) {
        let bt = setup(&c);
        let h1 = pool(1).install(|| build_hierarchy(bt.base.clone(), &bt.tags, &bt.params));
        let h2 = pool(2).install(|| build_hierarchy(bt.base.clone(), &bt.tags, &bt.params));
        check_hierarchy(&bt, &h1);
        prop_assert_eq!(boxes_of(&h1), boxes_of(&h2));
    }
}

/// A level-1 blob far from every level-0 tag makes level 1 grow (by the added tags) so that
/// level 2 nests, at every ratio.
#[test]
fn a_fine_request_alone_builds_the_coarser_level_around_it() {
    for ratios in [
        [IntVect::splat(2), IntVect::splat(2)],
        [IntVect::splat(4), IntVect::splat(2)],
        [IntVect::new(2, 2, 1), IntVect::new(2, 2, 1)],
    ] {
        let c = Case {
            ratios,
            mult: [1; 3],
            buffer: 2,
            periodic: [false; 3],
            efficiency: 0.7,
            blobs: [vec![], vec![([0.5, 0.5, 0.5], [1.0; 3])]],
            fixed: None,
        };
        let bt = setup(&c);
        let h = build_hierarchy(bt.base.clone(), &bt.tags, &bt.params);
        assert_eq!(check_hierarchy(&bt, &h), 3, "{ratios:?}");
        // level 1 holds level 2's parents grown by the buffer (2 cells of level 1), at least
        let need: usize = h.levels[2]
            .boxes()
            .iter()
            .map(|x| x.coarsen(ratios[1]).grow(2).num_pts())
            .max()
            .unwrap();
        assert!(h.levels[1].num_cells() >= need);
    }
}

/// A base that covers only part of the domain (a fixed coarser level, as when regridding
/// above some level): every tag inside the allowed region is refined, the rest is not, and
/// the levels nest in the base.
#[test]
fn a_partial_base_limits_the_hierarchy_to_its_allowed_region() {
    let r = IntVect::splat(2);
    let geom = Geometry::new([16; 3], [0.0; 3], [1.0; 3], [false; 3]);
    let base = PatchLevel::new(
        geom.clone(),
        vec![b([0, 0, 0], [11, 15, 15]), b([12, 0, 0], [15, 7, 15])],
    );
    let params = HierarchyParams {
        max_levels: 3,
        ratios: vec![r; 2],
        cluster: ClusterParams::new(0.7, [4; 3], [16; 3]),
        nesting_buffer: 1,
        fixed_boxes: Vec::new(),
    };
    let d1 = geom.domain.refine(r);
    // blobs across the base's edge at i = 12 and its notch j >= 8
    let tags = vec![
        blob_tags(&[([0.75, 0.45, 0.5], [3.0; 3])], geom.domain, [1.0; 3]),
        blob_tags(&[([0.7, 0.5, 0.3], [2.5; 3])], d1, [2.0; 3]),
    ];
    let h = build_hierarchy(base.clone(), &tags, &params);
    assert_eq!(h.num_levels(), 3);
    let rule = |l: usize| NestingRule::new(r, 1, h.levels[l].geom.domain);
    let a1 = rule(0).fine_region(base.boxes(), [4; 3]);
    let a2 = rule(1).fine_region(&a1, [4; 3]);
    for (l, a) in [(0, &a1), (1, &a2)] {
        let fine = &h.levels[l + 1];
        assert!(
            rule(l).is_nested(fine.boxes(), h.levels[l].boxes()),
            "level {}",
            l + 1
        );
        let allowed = union_tags(a, fine.geom.domain);
        let cover = union_tags(fine.boxes(), fine.geom.domain);
        let (mut inside, mut outside) = (0, 0);
        for t in tags[l].iter() {
            let f = IBox::new(t, t).refine(r);
            if allowed.count_in(&f) == f.num_pts() {
                assert_eq!(cover.count_in(&f), f.num_pts(), "tag {t:?} of level {l}");
                inside += 1;
            } else {
                assert_eq!(
                    cover.count_in(&f),
                    0,
                    "tag {t:?} of level {l} outside the region"
                );
                outside += 1;
            }
        }
        assert!(inside > 0 && outside > 0, "level {l}: {inside} {outside}");
    }
}

// ---------------------------------------------------------------- face transfer

fn coarse_geom() -> Geometry {
    Geometry::new([8, 8, 8], [0.0, -0.5, 0.2], [1.0, 0.5, 1.4], [false; 3])
}

/// The fine boxes of the tests (in coarse cells): one on the low x side, one abutting it.
fn fine_boxes(r: IntVect) -> Vec<IBox> {
    vec![
        b([0, 2, 2], [3, 5, 4]).refine(r),
        b([4, 3, 3], [5, 5, 5]).refine(r),
    ]
}

const RATIOS: [IntVect; 3] = [IntVect([2, 2, 2]), IntVect([4, 4, 4]), IntVect([2, 2, 1])];

fn coarse_faces(level: &Arc<PatchLevel>) -> [LevelData; 3] {
    [0, 1, 2].map(|d| LevelData::new(level, Centring::Face(d), 1))
}

/// Max over fine cells of `|D_f - D_c|`, `D` the MAC divergence, and the scale
/// `max_c sum_d (|U_hi| + |U_lo|) / H_d`; only cells whose parent `keep` accepts.
fn divergence_error(
    fine: &[LevelData; 3],
    coarse: &[LevelData; 3],
    r: IntVect,
    keep: impl Fn(IntVect) -> bool,
) -> (f64, f64, usize) {
    let (hf, hc) = (fine[0].level.geom.dx, coarse[0].level.geom.dx);
    let (mut err, mut scale, mut n) = (0.0f64, 0.0f64, 0);
    for bx in fine[0].level.boxes() {
        for q in bx.iter() {
            let cq = q.floor_div(r);
            if !keep(cq) {
                continue;
            }
            let (mut df, mut dc, mut s) = (0.0, 0.0, 0.0);
            for d in 0..3 {
                let e = IntVect::unit(d);
                df += (value_at(&fine[d], q + e).unwrap() - value_at(&fine[d], q).unwrap()) / hf[d];
                let (hi, lo) = (
                    value_at(&coarse[d], cq + e).unwrap(),
                    value_at(&coarse[d], cq).unwrap(),
                );
                dc += (hi - lo) / hc[d];
                s += (hi.abs() + lo.abs()) / hc[d];
            }
            err = err.max((df - dc).abs());
            scale = scale.max(s);
            n += 1;
        }
    }
    (err, scale, n)
}

/// Max over coarse faces covered by the fine level of `|mean of the fine faces - U|`.
fn flux_error(fine: &[LevelData; 3], coarse: &[LevelData; 3], r: IntVect) -> f64 {
    let mut err = 0.0f64;
    for d in 0..3 {
        for bx in fine[0].level.boxes() {
            for cq in bx.coarsen(r).convert(Centring::Face(d)).iter() {
                let mut span = r;
                span[d] = 1;
                let base = cq.scale(r);
                let fs = IBox::new(base, base + span - IntVect::ONE);
                let mean: f64 = fs
                    .iter()
                    .map(|f| value_at(&fine[d], f).unwrap())
                    .sum::<f64>()
                    / fs.num_pts() as f64;
                err = err.max((mean - value_at(&coarse[d], cq).unwrap()).abs());
            }
        }
    }
    err
}

#[test]
fn face_transfer_preserves_every_fine_divergence_and_every_coarse_flux() {
    for r in RATIOS {
        let cl = PatchLevel::chopped(coarse_geom(), [4, 8, 8], 1);
        let mut uc = coarse_faces(&cl);
        for (d, u) in uc.iter_mut().enumerate() {
            set_hash(u, 7, d);
        }
        let fl = PatchLevel::new(coarse_geom().refine(r), fine_boxes(r));
        let uf = regrid_face_data(None, [&uc[0], &uc[1], &uc[2]], &fl, r, 1);
        let (err, scale, n) = divergence_error(&uf, &uc, r, |_| true);
        let ferr = flux_error(&uf, &uc, r);
        println!(
            "face_divfree {r:?}: div err / scale = {:.1e} over {n} cells, flux err = {ferr:.1e}",
            err / scale
        );
        assert!(n > 0 && scale > 1.0);
        assert!(
            err <= 1e-12 * scale,
            "{r:?}: divergence error {err} of {scale}"
        );
        assert!(ferr <= 1e-12, "{r:?}: flux error {ferr}");
        // averaging the new fine faces down returns the coarse faces (fluxes preserved)
        let mut back = [0, 1, 2].map(|d| uc[d].clone());
        for d in 0..3 {
            average_down(&uf[d], &mut back[d], r);
            for p in 0..cl.num_patches() {
                for q in cl.valid(p, Centring::Face(d)).iter() {
                    let (x, y) = (
                        back[d].patch(p).get(q[0], q[1], q[2]),
                        uc[d].patch(p).get(q[0], q[1], q[2]),
                    );
                    assert!(
                        (x - y).abs() <= 1e-12,
                        "{r:?} face {q:?} normal {d}: {x} vs {y}"
                    );
                }
            }
        }
        // thread independence, bit for bit
        let ua = pool(1).install(|| regrid_face_data(None, [&uc[0], &uc[1], &uc[2]], &fl, r, 1));
        let ub = pool(2).install(|| regrid_face_data(None, [&uc[0], &uc[1], &uc[2]], &fl, r, 1));
        for d in 0..3 {
            for p in 0..fl.num_patches() {
                assert_eq!(ua[d].patch(p).data(), ub[d].patch(p).data());
            }
        }
    }
}

/// An affine divergence-free field `u_d = a_d + sum_e B_de x_e`, `trace B = 0`.
const A: [f64; 3] = [0.3, -0.7, 0.2];
const B: [[f64; 3]; 3] = [[0.9, -0.4, 0.6], [0.5, -1.3, 0.8], [-0.7, 0.35, 0.4]];

fn affine(d: usize, x: [f64; 3]) -> f64 {
    A[d] + (0..3).map(|e| B[d][e] * x[e]).sum::<f64>()
}

fn max_face_error(u: &[LevelData; 3], f: impl Fn(usize, [f64; 3]) -> f64) -> (f64, f64) {
    let (mut err, mut mx) = (0.0f64, 0.0f64);
    for (d, ud) in u.iter().enumerate() {
        let level = &ud.level;
        for p in 0..ud.num_patches() {
            for q in level.valid(p, ud.centring).iter() {
                let x = f(d, level.geom.position(q, ud.centring));
                err = err.max((ud.patch(p).get(q[0], q[1], q[2]) - x).abs());
                mx = mx.max(x.abs());
            }
        }
    }
    (err, mx)
}

#[test]
fn face_transfer_reproduces_an_affine_divergence_free_field_and_not_a_quadratic() {
    assert!((B[0][0] + B[1][1] + B[2][2]).abs() < 1e-15);
    for r in RATIOS {
        let cl = PatchLevel::chopped(coarse_geom(), [4, 4, 8], 1);
        let mut uc = coarse_faces(&cl);
        for (d, u) in uc.iter_mut().enumerate() {
            set_fn(u, |x| affine(d, x));
        }
        let fl = PatchLevel::new(coarse_geom().refine(r), fine_boxes(r));
        let uf = regrid_face_data(None, [&uc[0], &uc[1], &uc[2]], &fl, r, 1);
        let (err, mx) = max_face_error(&uf, affine);
        println!("face_divfree {r:?}: affine err / max = {:.1e}", err / mx);
        assert!(err <= 1e-12 * mx, "{r:?}: affine error {err} of {mx}");
        // a divergence-free quadratic is not reproduced: the check can fail
        let quad = |d: usize, x: [f64; 3]| match d {
            0 => x[1] * x[1],
            1 => x[2] * x[2],
            _ => x[0] * x[0],
        };
        for (d, u) in uc.iter_mut().enumerate() {
            set_fn(u, |x| quad(d, x));
        }
        let uf = regrid_face_data(None, [&uc[0], &uc[1], &uc[2]], &fl, r, 1);
        let (qerr, qmx) = max_face_error(&uf, quad);
        println!(
            "face_divfree {r:?}: quadratic err / max = {:.1e}",
            qerr / qmx
        );
        assert!(qerr > 1e-6 * qmx, "{r:?}: quadratic reproduced?");
    }
}

#[test]
fn face_transfer_copies_old_fine_faces_bit_for_bit() {
    for r in RATIOS {
        let cl = PatchLevel::chopped(coarse_geom(), [8, 4, 8], 1);
        let mut uc = coarse_faces(&cl);
        for (d, u) in uc.iter_mut().enumerate() {
            set_hash(u, 11, d);
        }
        let old_level = PatchLevel::new(
            coarse_geom().refine(r),
            vec![b([0, 2, 2], [3, 5, 4]).refine(r)],
        );
        let mut old = [0, 1, 2].map(|d| LevelData::new(&old_level, Centring::Face(d), 1));
        for (d, u) in old.iter_mut().enumerate() {
            set_hash(u, 13, d);
        }
        let new_level = PatchLevel::new(
            coarse_geom().refine(r),
            vec![
                b([2, 2, 2], [5, 5, 4]).refine(r),
                b([2, 2, 5], [5, 5, 6]).refine(r),
            ],
        );
        let uf = regrid_face_data(
            Some([&old[0], &old[1], &old[2]]),
            [&uc[0], &uc[1], &uc[2]],
            &new_level,
            r,
            1,
        );
        let old_c = b([0, 2, 2], [3, 5, 4]);
        let mut copied = 0;
        for d in 0..3 {
            for p in 0..new_level.num_patches() {
                for q in new_level.valid(p, Centring::Face(d)).iter() {
                    if let Some(v) = value_at(&old[d], q) {
                        assert_eq!(uf[d].patch(p).get(q[0], q[1], q[2]).to_bits(), v.to_bits());
                        copied += 1;
                    }
                }
            }
        }
        assert!(copied > 0);
        // away from the old data (no face of the parent is old) the parent's divergence holds
        let (err, scale, n) = divergence_error(&uf, &uc, r, |c| !old_c.grow(1).contains(c));
        assert!(n > 0 && err <= 1e-12 * scale, "{r:?}: {err} of {scale}");
        // next to old data, the fine cells of a parent share one divergence (its boundary flux)
        let hf = new_level.geom.dx;
        for cq in b([4, 2, 2], [4, 5, 4]).iter() {
            let divs: Vec<f64> = IBox::new(cq, cq)
                .refine(r)
                .iter()
                .map(|q| {
                    (0..3)
                        .map(|d| {
                            let e = IntVect::unit(d);
                            (value_at(&uf[d], q + e).unwrap() - value_at(&uf[d], q).unwrap())
                                / hf[d]
                        })
                        .sum()
                })
                .collect();
            let s = divs
                .iter()
                .fold(0.0f64, |m, v| m.max(v.abs()))
                .max(1.0 / hf[0]);
            for v in &divs {
                assert!((v - divs[0]).abs() <= 1e-12 * s, "{r:?} {cq:?}: {divs:?}");
            }
        }
    }
}

// ---------------------------------------------------------------- cell transfer

fn quadratic(x: [f64; 3]) -> f64 {
    let (a, b, c) = (x[0], x[1], x[2]);
    0.3 - 0.8 * a + 0.5 * b + 0.9 * c + 0.7 * a * a - 0.6 * b * b + 0.4 * c * c + 0.95 * a * b
        - 0.35 * b * c
        + 0.55 * c * a
}

fn max_cell_error(u: &LevelData, f: impl Fn([f64; 3]) -> f64) -> (f64, f64) {
    let (mut err, mut mx) = (0.0f64, 0.0f64);
    for p in 0..u.num_patches() {
        for q in u.level.valid(p, Centring::Cell).iter() {
            let x = f(u.level.geom.position(q, Centring::Cell));
            err = err.max((u.patch(p).get(q[0], q[1], q[2]) - x).abs());
            mx = mx.max(x.abs());
        }
    }
    (err, mx)
}

#[test]
fn cell_transfer_is_exact_for_quadratics_and_copies_old_data_bit_for_bit() {
    for r in RATIOS {
        let cl = PatchLevel::chopped(coarse_geom(), [4, 8, 4], 1);
        let mut uc = LevelData::new(&cl, Centring::Cell, 1);
        set_fn(&mut uc, quadratic);
        // a box touching the low x and high z physical sides (one-sided stencils there)
        let mut boxes = fine_boxes(r);
        boxes.push(b([0, 6, 6], [1, 7, 7]).refine(r));
        let fl = PatchLevel::new(coarse_geom().refine(r), boxes);
        let uf = regrid_cell_data(None, &uc, &fl, r, 1);
        let (err, mx) = max_cell_error(&uf, quadratic);
        println!("cell {r:?}: quadratic err / max = {:.1e}", err / mx);
        assert!(err <= 1e-12 * mx, "{r:?}: {err} of {mx}");
        let cubic = |x: [f64; 3]| quadratic(x) + x[0].powi(3) + x[0] * x[1] * x[2];
        set_fn(&mut uc, cubic);
        let uf = regrid_cell_data(None, &uc, &fl, r, 1);
        let (cerr, cmx) = max_cell_error(&uf, cubic);
        println!("cell {r:?}: cubic err / max = {:.1e}", cerr / cmx);
        assert!(cerr > 1e-6 * cmx, "{r:?}: cubic reproduced?");
        let ua = pool(1).install(|| regrid_cell_data(None, &uc, &fl, r, 1));
        let ub = pool(2).install(|| regrid_cell_data(None, &uc, &fl, r, 1));
        for p in 0..fl.num_patches() {
            assert_eq!(ua.patch(p).data(), ub.patch(p).data());
        }
        // old data: random, copied exactly where the old level held it
        let old_level = PatchLevel::new(
            coarse_geom().refine(r),
            vec![b([0, 2, 2], [3, 5, 4]).refine(r)],
        );
        let mut old = LevelData::new(&old_level, Centring::Cell, 1);
        set_hash(&mut old, 5, 0);
        set_fn(&mut uc, quadratic);
        let uf = regrid_cell_data(Some(&old), &uc, &fl, r, 1);
        let (mut copied, mut interp) = (0, 0);
        for p in 0..fl.num_patches() {
            for q in fl.valid(p, Centring::Cell).iter() {
                let v = uf.patch(p).get(q[0], q[1], q[2]);
                match value_at(&old, q) {
                    Some(o) => {
                        assert_eq!(v.to_bits(), o.to_bits());
                        copied += 1;
                    }
                    None => {
                        let x = quadratic(fl.geom.position(q, Centring::Cell));
                        assert!((v - x).abs() <= 1e-12 * mx);
                        interp += 1;
                    }
                }
            }
        }
        assert!(copied > 0 && interp > 0);
    }
}

// ---------------------------------------------------------------- whole hierarchy

/// A three-level hierarchy around a blob at `c` (fractions of the unit cube).
fn blob_hierarchy(base: &Arc<PatchLevel>, c: [f64; 3], r: IntVect) -> PatchHierarchy {
    let params = HierarchyParams {
        max_levels: 3,
        ratios: vec![r; 2],
        cluster: ClusterParams::new(
            0.7,
            [0, 1, 2].map(|d| 2 * r[d]),
            [0, 1, 2].map(|d| 8 * r[d]),
        ),
        nesting_buffer: 1,
        fixed_boxes: Vec::new(),
    };
    let d0 = base.geom.domain;
    let d1 = d0.refine(r);
    let t0 = blob_tags(&[(c, [3.0; 3])], d0, [1.0; 3]);
    let t1 = blob_tags(&[(c, [1.5; 3])], d1, [0, 1, 2].map(|d| r[d] as f64));
    let h = build_hierarchy(base.clone(), &[t0, t1], &params);
    assert_eq!(h.num_levels(), 3);
    h
}

#[test]
fn a_field_moved_onto_a_new_hierarchy_stays_exact_and_averaged_down() {
    for r in [IntVect::splat(2), IntVect::new(2, 2, 1)] {
        let geom = Geometry::new([16, 16, 16], [0.0; 3], [1.0; 3], [false; 3]);
        let base = PatchLevel::chopped(geom, [8; 3], 4);
        let h1 = blob_hierarchy(&base, [0.4, 0.45, 0.5], r);
        let h2 = blob_hierarchy(&base, [0.55, 0.5, 0.45], r);
        assert_ne!(boxes_of(&h1), boxes_of(&h2));
        let old_c: Vec<LevelData> = h1
            .levels
            .iter()
            .map(|l| {
                let mut a = LevelData::new(l, Centring::Cell, 1);
                set_fn(&mut a, quadratic);
                a
            })
            .collect();
        let old_f: Vec<[LevelData; 3]> = h1
            .levels
            .iter()
            .map(|l| {
                let mut u = coarse_faces(l);
                for (d, ud) in u.iter_mut().enumerate() {
                    set_fn(ud, |x| affine(d, x));
                }
                u
            })
            .collect();
        let nc = regrid_cells(&old_c, &h2, 1);
        let nf = regrid_faces(&old_f, &h2, 1);
        assert_eq!((nc.len(), nf.len()), (3, 3));
        for (l, u) in nf.iter().enumerate() {
            let (err, mx) = max_face_error(u, affine);
            assert!(err <= 1e-12 * mx, "{r:?} level {l}: faces {err}");
        }
        // cells: point values where no finer level lies, the mean of the children where one does
        for l in 0..3 {
            let lev = &h2.levels[l];
            let finer =
                (l < 2).then(|| union_tags(h2.levels[l + 1].boxes(), h2.levels[l + 1].geom.domain));
            let (mut covered, mut free) = (0, 0);
            for p in 0..lev.num_patches() {
                for q in lev.valid(p, Centring::Cell).iter() {
                    let v = nc[l].patch(p).get(q[0], q[1], q[2]);
                    let kids =
                        IBox::new(q, q).refine(if l < 2 { h2.ratios[l] } else { IntVect::ONE });
                    if finer.as_ref().is_some_and(|f| f.get(kids.lo)) {
                        let mean = kids
                            .iter()
                            .map(|k| value_at(&nc[l + 1], k).unwrap())
                            .sum::<f64>()
                            / kids.num_pts() as f64;
                        assert!(
                            (v - mean).abs() <= 1e-12,
                            "{r:?} level {l} {q:?}: {v} vs mean {mean}"
                        );
                        covered += 1;
                    } else {
                        let x = quadratic(lev.geom.position(q, Centring::Cell));
                        assert!((v - x).abs() <= 1e-12, "{r:?} level {l} {q:?}: {v} vs {x}");
                        free += 1;
                    }
                }
            }
            assert!(free > 0 && (l == 2 || covered > 0), "{r:?} level {l}");
        }
    }
}

// ---------------------------------------------------------------- distribution

/// The optimal makespan by brute force over all assignments (small instances only).
fn optimum(work: &[f64], n: usize) -> f64 {
    let m = work.len();
    let mut best = f64::INFINITY;
    let mut assign = vec![0usize; m];
    loop {
        let mut l = vec![0.0; n];
        for (a, w) in assign.iter().zip(work) {
            l[*a] += w;
        }
        best = best.min(l.iter().copied().fold(0.0, f64::max));
        let mut i = 0;
        while i < m {
            assign[i] += 1;
            if assign[i] < n {
                break;
            }
            assign[i] = 0;
            i += 1;
        }
        if i == m {
            return best;
        }
    }
}

fn random_boxes(sizes: &[[i64; 3]]) -> Vec<IBox> {
    sizes
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let lo = IntVect::new(
                (i as i64 % 5) * 16,
                (i as i64 / 5 % 5) * 16,
                (i as i64 / 25) * 16,
            );
            IBox::new(lo, lo + IntVect(*s) - IntVect::ONE)
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]
    #[test]
    fn distribution_meets_the_greedy_and_lpt_bounds_and_is_deterministic(
        sizes in prop::collection::vec(prop::array::uniform3(1i64..16), 1..40),
        nodes in prop::collection::vec(prop::array::uniform3(0i64..80), 0..200),
        c_node in 0.0f64..20.0,
        n in 1usize..6,
    ) {
        let boxes = random_boxes(&sizes);
        let cells: Vec<IntVect> = nodes.iter().map(|v| IntVect(*v)).collect();
        let work = work_estimate(&boxes, &cells, c_node);
        for (x, w) in boxes.iter().zip(&work) {
            let k = cells.iter().filter(|c| x.contains(**c)).count();
            prop_assert!((w - (x.num_pts() as f64 + c_node * k as f64)).abs() < 1e-9);
        }
        let owner = distribute(&boxes, &work, n);
        prop_assert!(owner.iter().all(|&o| o < n));
        let l = loads(&owner, &work, n);
        let total: f64 = work.iter().sum();
        let mean = total / n as f64;
        let wmax = work.iter().copied().fold(0.0, f64::max);
        let lmax = l.iter().copied().fold(0.0, f64::max);
        prop_assert!(lmax <= mean + (1.0 - 1.0 / n as f64) * wmax + 1e-9 * total);
        prop_assert!((imbalance(&owner, &work, n) - lmax / mean).abs() < 1e-12);
        if boxes.len() <= 8 && n <= 3 {
            let opt = optimum(&work, n);
            prop_assert!(lmax <= (4.0 / 3.0 - 1.0 / (3.0 * n as f64)) * opt * (1.0 + 1e-12),
                "LPT {} opt {}", lmax, opt);
        }
        let o1 = pool(1).install(|| distribute(&boxes, &work, n));
        let o2 = pool(2).install(|| distribute(&boxes, &work, n));
        prop_assert_eq!(&o1, &owner);
        prop_assert_eq!(&o2, &owner);
    }
}

/// Graham's tight LPT instance: 2n + 1 jobs, LPT gives `(4/3 - 1/(3n)) opt`.
#[test]
fn lpt_reaches_its_bound_on_grahams_instance() {
    let n = 3;
    let work = [5.0, 5.0, 4.0, 4.0, 3.0, 3.0, 3.0];
    let boxes = random_boxes(&[[1, 1, 1]; 7]);
    let owner = distribute(&boxes, &work, n);
    let lmax = loads(&owner, &work, n).into_iter().fold(0.0, f64::max);
    assert_eq!(lmax, 11.0);
    assert_eq!(optimum(&work, n), 9.0);
    assert!((lmax / 9.0 - (4.0 / 3.0 - 1.0 / 9.0)).abs() < 1e-15);
}

// ---------------------------------------------------------------- moving shell

/// Points on a sphere (Fibonacci lattice).
fn sphere(n: usize, c: [f64; 3], radius: f64) -> Vec<[f64; 3]> {
    let ga = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let s = (1.0 - z * z).sqrt();
            let t = ga * i as f64;
            [
                c[0] + radius * s * t.cos(),
                c[1] + radius * s * t.sin(),
                c[2] + radius * z,
            ]
        })
        .collect()
}

#[test]
fn moving_sphere_shell_stays_covered_and_regrids_when_the_trigger_says() {
    let geom = Geometry::new([32; 3], [0.0; 3], [1.0; 3], [false; 3]);
    let base = PatchLevel::chopped(geom.clone(), [16; 3], 8);
    let r = IntVect::splat(2);
    let params = HierarchyParams {
        max_levels: 2,
        ratios: vec![r],
        cluster: ClusterParams::new(0.7, [4; 3], [32; 3]),
        nesting_buffer: 1,
        fixed_boxes: Vec::new(),
    };
    let fine_h = geom.refine(r).dx;
    let step = [0.0027, 0.001, 0.0];
    // a 4-point kernel on level 1: half-width 2 fine cells = 1 cell of level 0; a node moves at
    // most half a fine cell plus one step before the regrid that follows
    let travel = [0, 1, 2].map(|d| 0.5 * fine_h[d] + step[d]);
    let buffer = tag_buffer([1.0; 3], travel, geom.dx);
    assert_eq!(buffer, [2, 2, 2]);
    let regrid = |x: &[[f64; 3]]| {
        let mut t = TagSet::new(geom.domain);
        tag_nodes(&mut t, &geom, x, buffer);
        build_hierarchy(base.clone(), &[t], &params)
    };
    let mut x = sphere(3000, [0.3, 0.45, 0.5], 0.2);
    let mut levels = vec![1usize; x.len()];
    let mut h = regrid(&x);
    let mut trig = RegridTrigger::new(&x, &levels);
    // data carried through every regrid: exact fields stay exact (copy + interpolation)
    let cell0 = LevelData::new(&h.levels[0], Centring::Cell, 1);
    let mut uc0 = cell0.clone();
    set_fn(&mut uc0, quadratic);
    let mut vc = coarse_faces(&h.levels[0]);
    for (d, u) in vc.iter_mut().enumerate() {
        set_fn(u, |p| affine(d, p));
    }
    let mut uf = regrid_cell_data(None, &uc0, &h.levels[1], r, 1);
    let mut vf = regrid_face_data(None, [&vc[0], &vc[1], &vc[2]], &h.levels[1], r, 1);
    let (mut regrids, mut max_cell_err, mut max_face_err) = (Vec::new(), 0.0f64, 0.0f64);
    let (mut expected, mut last) = (Vec::new(), 0);
    for s in 1..=100 {
        // the rule by hand: x moves farthest; ten nodes change level at step 49
        if (s - last) as f64 * step[0] > 0.5 * fine_h[0] || s == 49 {
            expected.push(s);
            last = s;
        }
        if s == 49 {
            levels[..10].fill(2);
        }
        for p in x.iter_mut() {
            for d in 0..3 {
                p[d] += step[d];
            }
        }
        if trig.needs_regrid(&x, &levels, fine_h) {
            let nh = regrid(&x);
            uf = regrid_cell_data(Some(&uf), &uc0, &nh.levels[1], r, 1);
            vf = regrid_face_data(
                Some([&vf[0], &vf[1], &vf[2]]),
                [&vc[0], &vc[1], &vc[2]],
                &nh.levels[1],
                r,
                1,
            );
            max_cell_err = max_cell_err.max(max_cell_error(&uf, quadratic).0);
            max_face_err = max_face_err.max(max_face_error(&vf, affine).0);
            h = nh;
            trig.mark(&x, &levels);
            regrids.push(s);
        }
        // every node's kernel support (2 fine cells each way) lies in level 1
        let fine = &h.levels[1];
        let cover = union_tags(fine.boxes(), fine.geom.domain);
        for p in &x {
            let lo = cell_of(&fine.geom, [0, 1, 2].map(|d| p[d] - 2.0 * fine_h[d]));
            let hi = cell_of(&fine.geom, [0, 1, 2].map(|d| p[d] + 2.0 * fine_h[d]));
            let s = IBox::new(lo, hi);
            assert_eq!(
                cover.count_in(&s),
                s.num_pts(),
                "support of {p:?} leaves level 1"
            );
        }
    }
    // 3 steps of 0.0027 exceed half a fine cell (0.0078125), 2 do not: 16 regrids to step
    // 48, one at 49 (level change), 17 more from 52 to 100
    println!(
        "moving shell: {} regrids, {} boxes at the end, cell err {max_cell_err:.1e}, face err {max_face_err:.1e}",
        regrids.len(),
        h.levels[1].num_patches()
    );
    assert_eq!(expected.len(), 34);
    assert_eq!(regrids, expected);
    assert!(max_cell_err <= 1e-12 && max_face_err <= 1e-12);
}

// ---------------------------------------------------------------- cost (ignored by default)

fn best_of<T>(n: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..n {
        let t = std::time::Instant::now();
        let v = f();
        best = best.min(t.elapsed().as_secs_f64());
        out = Some(v);
    }
    (best, out.expect("n >= 1"))
}

/// Times of `build_hierarchy` for a sphere shell on a 64^3 base (3 levels, ratio 2) and of
/// the cell and face transfers onto a fine level over 16^3 coarse cells, 1 and 2 threads.
#[test]
#[ignore]
fn regrid_cost() {
    let geom = Geometry::new([64; 3], [0.0; 3], [1.0; 3], [false; 3]);
    let base = PatchLevel::chopped(geom.clone(), [32; 3], 8);
    let params = HierarchyParams {
        max_levels: 3,
        ratios: vec![IntVect::splat(2); 2],
        cluster: ClusterParams::new(0.7, [8; 3], [32; 3]),
        nesting_buffer: 1,
        fixed_boxes: Vec::new(),
    };
    let x = sphere(20000, [0.5; 3], 0.3);
    let mut t0 = TagSet::new(geom.domain);
    tag_nodes(&mut t0, &geom, &x, [2; 3]);
    let g1 = geom.refine(IntVect::splat(2));
    let mut t1 = TagSet::new(g1.domain);
    tag_nodes(&mut t1, &g1, &x, [2; 3]);
    for threads in [1, 2] {
        let (t, h) = best_of(3, || {
            pool(threads)
                .install(|| build_hierarchy(base.clone(), &[t0.clone(), t1.clone()], &params))
        });
        println!(
            "build_hierarchy 64^3 shell, {threads} thread(s): {:.1} ms, boxes {:?}, cells {:?}",
            t * 1e3,
            h.levels.iter().map(|l| l.num_patches()).collect::<Vec<_>>(),
            h.levels.iter().map(|l| l.num_cells()).collect::<Vec<_>>()
        );
    }
    let cgeom = Geometry::new([32; 3], [0.0; 3], [1.0; 3], [false; 3]);
    let cl = PatchLevel::chopped(cgeom.clone(), [16; 3], 8);
    let mut uc = LevelData::new(&cl, Centring::Cell, 1);
    set_fn(&mut uc, quadratic);
    let mut vc = coarse_faces(&cl);
    for (d, u) in vc.iter_mut().enumerate() {
        set_hash(u, 3, d);
    }
    for r in RATIOS {
        let fl = PatchLevel::new(
            cgeom.refine(r),
            bolus_amr::geom::chop(&[b([8; 3], [23; 3]).refine(r)], [32; 3], 8),
        );
        let cells = fl.num_cells();
        for threads in [1, 2] {
            let (tc, _) = best_of(3, || {
                pool(threads).install(|| regrid_cell_data(None, &uc, &fl, r, 1))
            });
            let (tf, _) = best_of(3, || {
                pool(threads)
                    .install(|| regrid_face_data(None, [&vc[0], &vc[1], &vc[2]], &fl, r, 1))
            });
            println!(
                "ratio {r:?}, {cells} fine cells in {} patches, {threads} thread(s): cell {:.1} ms ({:.0} ns/cell), face {:.1} ms ({:.0} ns/cell)",
                fl.num_patches(),
                tc * 1e3,
                tc * 1e9 / cells as f64,
                tf * 1e3,
                tf * 1e9 / cells as f64
            );
        }
    }
}
