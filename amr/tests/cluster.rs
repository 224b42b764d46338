//! Property tests of regridding's index-space half: tag sets, Berger–Rigoutsos clustering and
//! proper nesting, on random blobs, scattered tags and thin cylindrical shells (the IB case).

use bolus_amr::cluster::{berger_rigoutsos, sort_boxes, ClusterParams, NestingRule, TagSet};
use bolus_amr::geom::{IBox, IntVect};
use proptest::prelude::*;
use std::sync::OnceLock;

/// Tag shapes, in units relative to the domain so that any domain can hold them.
#[derive(Clone, Debug)]
enum Shape {
    /// Ellipsoids: centre in [0, 1)^3 of the domain, semi-axes in cells.
    Blobs(Vec<([f64; 3], [f64; 3])>),
    /// Single cells at fractional positions.
    Scattered(Vec<[f64; 3]>),
    /// The surface of a cylinder along `axis`: centre (fractions, the two other directions),
    /// radius in cells, half-thickness in cells, axial extent as fractions.
    Shell {
        axis: usize,
        centre: [f64; 2],
        radius: f64,
        half_thickness: f64,
        extent: [f64; 2],
    },
}

fn shape() -> impl Strategy<Value = Shape> {
    let frac = || prop::array::uniform3(0.0f64..1.0);
    prop_oneof![
        prop::collection::vec((frac(), prop::array::uniform3(0.5f64..7.0)), 1..5)
            .prop_map(Shape::Blobs),
        prop::collection::vec(frac(), 1..60).prop_map(Shape::Scattered),
        (
            0usize..3,
            prop::array::uniform2(0.2f64..0.8),
            2.0f64..14.0,
            0.5f64..1.2,
            (0.0f64..0.5, 0.5f64..1.0)
        )
            .prop_map(
                |(axis, centre, radius, half_thickness, (a, b))| Shape::Shell {
                    axis,
                    centre,
                    radius,
                    half_thickness,
                    extent: [a, b],
                }
            ),
    ]
}

/// The tags of `shape` on `domain` (at least one: the cell nearest the first feature).
fn tags_of(shape: &Shape, domain: IBox) -> TagSet {
    let s = domain.size();
    let at = |f: [f64; 3]| {
        IntVect([0, 1, 2].map(|d| domain.lo[d] + ((f[d] * s[d] as f64) as i64).min(s[d] - 1)))
    };
    let mut t = TagSet::new(domain);
    match shape {
        Shape::Blobs(blobs) => {
            for (c, r) in blobs {
                let c = at(*c);
                t.set(c);
                for p in domain.iter() {
                    let q: f64 = (0..3).map(|d| ((p[d] - c[d]) as f64 / r[d]).powi(2)).sum();
                    if q <= 1.0 {
                        t.set(p);
                    }
                }
            }
        }
        Shape::Scattered(pts) => pts.iter().for_each(|&f| t.set(at(f))),
        Shape::Shell {
            axis,
            centre,
            radius,
            half_thickness,
            extent,
        } => {
            let (a, b) = ((axis + 1) % 3, (axis + 2) % 3);
            let ca = domain.lo[a] as f64 + centre[0] * s[a] as f64;
            let cb = domain.lo[b] as f64 + centre[1] * s[b] as f64;
            let z0 = domain.lo[*axis] + (extent[0] * s[*axis] as f64) as i64;
            let z1 = domain.lo[*axis] + (extent[1] * s[*axis] as f64) as i64;
            for p in domain.iter().filter(|p| p[*axis] >= z0 && p[*axis] <= z1) {
                let r =
                    ((p[a] as f64 + 0.5 - ca).powi(2) + (p[b] as f64 + 0.5 - cb).powi(2)).sqrt();
                if (r - radius).abs() <= *half_thickness {
                    t.set(p);
                }
            }
            if t.is_empty() {
                t.set(at([0.5; 3]));
            }
        }
    }
    t
}

/// A domain of 8..=40 cells per direction (multiples of 8, so that every blocking factor of
/// 1, 2, 4, 8 divides it) with its low corner at a multiple of 8, negative included.
fn domain() -> impl Strategy<Value = IBox> {
    (
        prop::array::uniform3(-2i64..=1),
        prop::array::uniform3(1i64..=5),
    )
        .prop_map(|(lo, n)| {
            let lo = IntVect(lo) * 8;
            IBox::new(lo, lo + IntVect(n) * 8 - IntVect::ONE)
        })
}

/// Valid parameters: blocking factors 1/2/4/8 mixed per direction, a maximum of 1..=6 blocks
/// plus a partial block, a minimum of 1..=3 blocks where the maximum leaves room.
fn params() -> impl Strategy<Value = ClusterParams> {
    (
        0.5f64..0.95,
        prop::array::uniform3(0u32..4),
        prop::array::uniform3(1i64..=6),
        prop::array::uniform3(0i64..8),
        prop::array::uniform3(1i64..=3),
    )
        .prop_map(|(eff, bexp, maxb, extra, minb)| {
            let bf = bexp.map(|e| 1i64 << e);
            let mut p = ClusterParams::new(
                eff,
                bf,
                [0, 1, 2].map(|d| maxb[d] * bf[d] + extra[d] % bf[d]),
            );
            p.min_box_size = [0, 1, 2].map(|d| minb[d].min((maxb[d] + 1) / 2) * bf[d]);
            p
        })
}

fn pool(n: usize) -> &'static rayon::ThreadPool {
    static POOLS: OnceLock<[rayon::ThreadPool; 2]> = OnceLock::new();
    let pools = POOLS.get_or_init(|| {
        [1, 2].map(|k| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(k)
                .build()
                .unwrap()
        })
    });
    &pools[n - 1]
}

/// Every guarantee of `berger_rigoutsos` for one tag set and its boxes.
fn check_clustering(tags: &TagSet, p: &ClusterParams, boxes: &[IBox]) -> Result<(), TestCaseError> {
    let dom = tags.domain();
    let bf = IntVect(p.blocking_factor);
    let blocks = tags.coarsen(bf);
    for (n, b) in boxes.iter().enumerate() {
        prop_assert!(
            dom.contains_box(b) && !b.is_empty(),
            "box {b:?} not in {dom:?}"
        );
        for d in 0..3 {
            let f = p.blocking_factor[d];
            prop_assert!(
                b.lo[d].rem_euclid(f) == 0 && (b.hi[d] + 1).rem_euclid(f) == 0,
                "box {b:?} not aligned to {bf:?}"
            );
            prop_assert!(b.len(d) <= p.max_box_size[d], "box {b:?} longer than max");
            prop_assert!(
                b.len(d) >= p.min_box_size[d].min(dom.len(d)),
                "box {b:?} shorter than min {:?}",
                p.min_box_size
            );
        }
        for o in &boxes[n + 1..] {
            prop_assert!(!b.intersects(o), "boxes {b:?} and {o:?} overlap");
        }
        // Efficiency in blocks, or at minimum size: shorter than 2 min in every direction.
        let bb = b.coarsen(bf);
        let efficient = p.efficient(blocks.count_in(&bb), bb.num_pts());
        let minimum = (0..3).all(|d| b.len(d) < 2 * p.min_box_size[d]);
        prop_assert!(
            efficient || minimum,
            "box {b:?}: {} of {} blocks tagged, below {} and not at minimum size",
            blocks.count_in(&bb),
            bb.num_pts(),
            p.efficiency
        );
    }
    let mut covered = TagSet::new(dom);
    boxes.iter().for_each(|b| covered.set_box(b));
    for t in tags.iter() {
        prop_assert!(covered.get(t), "tag {t:?} not covered");
    }
    let mut sorted = boxes.to_vec();
    sort_boxes(&mut sorted);
    prop_assert_eq!(&sorted, boxes, "boxes not sorted");
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(160))]

    #[test]
    fn clustering_covers_disjoint_aligned_bounded_efficient_sorted(
        dom in domain(), shape in shape(), p in params()
    ) {
        let tags = tags_of(&shape, dom);
        let boxes = berger_rigoutsos(&tags, &p);
        check_clustering(&tags, &p, &boxes)?;
    }

    #[test]
    fn clustering_is_the_same_for_one_and_two_threads(
        dom in domain(), shape in shape(), p in params()
    ) {
        let tags = tags_of(&shape, dom);
        let first = berger_rigoutsos(&tags, &p);
        prop_assert_eq!(&first, &berger_rigoutsos(&tags, &p));
        prop_assert_eq!(&first, &pool(1).install(|| berger_rigoutsos(&tags, &p)));
        prop_assert_eq!(&first, &pool(2).install(|| berger_rigoutsos(&tags, &p)));
    }
}

/// A tag set of random scattered points on a small domain (negative corner included).
fn small_tags() -> impl Strategy<Value = TagSet> {
    (
        prop::array::uniform3(-5i64..=3),
        prop::array::uniform3(1i64..=70),
    )
        .prop_flat_map(|(lo, n)| {
            let lo = IntVect(lo);
            let dom = IBox::new(
                lo,
                lo + IntVect([n[0], n[1] % 9 + 1, n[2] % 7 + 1]) - IntVect::ONE,
            );
            let s = dom.size();
            (
                Just(dom),
                prop::collection::vec(
                    (0..s[0], 0..s[1], 0..s[2]).prop_map(|(i, j, k)| IntVect::new(i, j, k)),
                    0..30,
                ),
            )
        })
        .prop_map(|(dom, off)| TagSet::from_points(dom, off.into_iter().map(|o| dom.lo + o)))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn grow_and_coarsen_match_their_definitions(
        t in small_tags(), n in prop::array::uniform3(0i64..=4), r in prop::array::uniform3(1i64..=4)
    ) {
        let dom = t.domain();
        let g = t.grow(n);
        for p in dom.iter() {
            let near = IBox::new(p - IntVect(n), p + IntVect(n)).iter().any(|q| t.get(q));
            prop_assert_eq!(g.get(p), near, "grow at {:?}", p);
        }
        let r = IntVect(r);
        let c = t.coarsen(r);
        prop_assert_eq!(c.domain(), dom.coarsen(r));
        for q in c.domain().iter() {
            let any = IBox::new(q, q).refine(r).iter().any(|p| t.get(p));
            prop_assert_eq!(c.get(q), any, "coarsen at {:?}", q);
        }
        let want = t.iter().fold(IBox::empty(), |b, p| {
            if b.is_empty() { IBox::new(p, p) } else { IBox::new(b.lo.min(p), b.hi.max(p)) }
        });
        prop_assert_eq!(t.bounding_box(), want);
        prop_assert_eq!(t.count(), t.iter().count());
    }
}

fn ratio() -> impl Strategy<Value = IntVect> {
    prop_oneof![
        Just(IntVect::new(2, 2, 2)),
        Just(IntVect::new(4, 4, 4)),
        Just(IntVect::new(2, 2, 1)),
    ]
}

/// The coarse cells where fine cells may lie, straight from the definition.
fn brute_region(rule: &NestingRule, coarse: &[IBox]) -> TagSet {
    let dom = rule.domain;
    let mut covered = TagSet::new(dom);
    coarse.iter().for_each(|b| covered.set_box(b));
    let mut region = TagSet::new(dom);
    for c in covered.iter() {
        let ok = IBox::new(c, c).grow(rule.buffer).iter().all(|q| {
            let mut q = q;
            for d in 0..3 {
                if q[d] < dom.lo[d] || q[d] > dom.hi[d] {
                    if !rule.periodic[d] {
                        return true;
                    }
                    q[d] = dom.lo[d] + (q[d] - dom.lo[d]).rem_euclid(dom.len(d));
                }
            }
            covered.get(q)
        });
        if ok {
            region.set(c);
        }
    }
    region
}

/// Random boxes (overlaps allowed) inside `dom`.
fn boxes_in(dom: IBox, n: std::ops::Range<usize>) -> impl Strategy<Value = Vec<IBox>> {
    let s = dom.size();
    prop::collection::vec(
        (
            prop::array::uniform3(0.0f64..1.0),
            prop::array::uniform3(0.0f64..1.0),
        ),
        n,
    )
    .prop_map(move |v| {
        v.into_iter()
            .map(|(a, b)| {
                let lo = IntVect([0, 1, 2].map(|d| dom.lo[d] + (a[d] * s[d] as f64) as i64));
                let hi = IntVect(
                    [0, 1, 2].map(|d| (lo[d] + (b[d] * 0.7 * s[d] as f64) as i64).min(dom.hi[d])),
                );
                IBox::new(lo, hi)
            })
            .collect()
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn nesting_region_and_predicate_match_the_definition(
        (rule, coarse, fine) in (
            prop::array::uniform3(-4i64..=4), prop::array::uniform3(3i64..=9), ratio(),
            1i64..=2, prop::array::uniform3(any::<bool>()),
        ).prop_flat_map(|(lo, n, r, buf, per)| {
            let dom = IBox::new(IntVect(lo), IntVect(lo) + IntVect(n) - IntVect::ONE);
            let rule = NestingRule::new(r, buf, dom).with_periodic(per);
            (Just(rule), boxes_in(dom, 1..5), boxes_in(dom.refine(r), 1..4))
        })
    ) {
        let region = rule.region(&coarse);
        let brute = brute_region(&rule, &coarse);
        let cells: usize = region.iter().map(IBox::num_pts).sum();
        prop_assert_eq!(cells, brute.count());
        for (n, b) in region.iter().enumerate() {
            prop_assert_eq!(brute.count_in(b), b.num_pts(), "region box {:?} not in brute region", b);
            prop_assert!(region[n + 1..].iter().all(|o| !o.intersects(b)));
        }
        for f in &fine {
            let want = f.coarsen(rule.ratio).iter().all(|c| brute.get(c));
            prop_assert_eq!(rule.is_nested(&[*f], &coarse), want, "fine box {:?}", f);
        }
        if !rule.periodic.contains(&true) {
            prop_assert_eq!(
                bolus_amr::properly_nested(&fine, &coarse, rule.ratio, rule.buffer, &rule.domain),
                fine.iter().all(|f| rule.is_nested(&[*f], &coarse))
            );
        }
    }

    #[test]
    fn clipped_clusters_are_properly_nested_aligned_and_maximal(
        cdom in (prop::array::uniform3(-1i64..=1), prop::array::uniform3(1i64..=2))
            .prop_map(|(lo, n)| {
                let lo = IntVect(lo) * 8;
                IBox::new(lo, lo + IntVect(n) * 8 - IntVect::ONE)
            }),
        r in ratio(), buffer in 1i64..=2, per in prop::array::uniform3(any::<bool>()),
        coarse_shape in shape(), coarse_p in params(), fine_shape in shape(), fine_p in params(),
    ) {
        // A random coarse level: the clustering of random coarse tags.
        let coarse = berger_rigoutsos(&tags_of(&coarse_shape, cdom), &coarse_p);
        let rule = NestingRule::new(r, buffer, cdom).with_periodic(per);
        let fdom = cdom.refine(r);
        let fine_tags = tags_of(&fine_shape, fdom);
        let fine = berger_rigoutsos(&fine_tags, &fine_p);
        let bf = fine_p.blocking_factor;
        let clipped = rule.clip(&fine, &coarse, bf);
        prop_assert!(rule.is_nested(&clipped, &coarse));
        let mut sorted = clipped.clone();
        sort_boxes(&mut sorted);
        prop_assert_eq!(&sorted, &clipped);
        // Aligned, disjoint, inside the proposed boxes, and made of exactly the allowed
        // blocks of the proposed boxes: a block is allowed when all its coarse parents are in
        // the nesting region.
        let brute = brute_region(&rule, &coarse);
        let bfv = IntVect(bf);
        let allowed = |blk: IntVect| {
            IBox::new(blk, blk).refine(bfv).coarsen(r).iter().all(|c| brute.get(c))
        };
        for (n, c) in clipped.iter().enumerate() {
            prop_assert!(c.coarsenable(bfv), "clipped box {:?} not aligned to {:?}", c, bf);
            prop_assert!(clipped[n + 1..].iter().all(|o| !o.intersects(c)));
            prop_assert!(fine.iter().any(|f| f.contains_box(c)));
            prop_assert!(c.coarsen(bfv).iter().all(allowed));
        }
        let kept: usize = fine
            .iter()
            .flat_map(|f| f.coarsen(bfv).iter())
            .filter(|&blk| allowed(blk))
            .count();
        let got: usize = clipped.iter().map(|c| c.coarsen(bfv).num_pts()).sum();
        prop_assert_eq!(got, kept, "clipping dropped allowed blocks");
    }
}

#[test]
fn thin_cylindrical_shell_at_128_cubed_is_the_same_on_one_and_two_threads() {
    // Large enough for the parallel signature path (>= 2^20 blocks at blocking factor 1).
    let dom = IBox::from_size([128, 128, 128]);
    let shell = Shape::Shell {
        axis: 2,
        centre: [0.5, 0.5],
        radius: 40.0,
        half_thickness: 0.8,
        extent: [0.05, 0.95],
    };
    let tags = tags_of(&shell, dom).grow([1, 1, 1]);
    for p in [
        ClusterParams::new(0.7, [1, 1, 1], [64, 64, 64]),
        ClusterParams::new(0.7, [4, 4, 8], [32, 32, 64]),
    ] {
        let one = pool(1).install(|| berger_rigoutsos(&tags, &p));
        let two = pool(2).install(|| berger_rigoutsos(&tags, &p));
        assert_eq!(one, two);
        check_clustering(&tags, &p, &one).unwrap();
    }
}

/// The timing quoted in `docs/amr.md`: run with
/// `cargo test --release -p bolus-amr --test cluster -- --ignored --nocapture`.
#[test]
#[ignore]
fn time_thin_cylindrical_shell_at_256_cubed() {
    let dom = IBox::from_size([256, 256, 256]);
    let shell = Shape::Shell {
        axis: 2,
        centre: [0.5, 0.5],
        radius: 80.0,
        half_thickness: 0.8,
        extent: [0.0, 1.0],
    };
    let tags = tags_of(&shell, dom).grow([2, 2, 2]);
    for p in [
        ClusterParams::new(0.7, [8, 8, 8], [64, 64, 64]),
        ClusterParams::new(0.7, [4, 4, 4], [64, 64, 64]),
        ClusterParams::new(0.7, [1, 1, 1], [64, 64, 64]),
    ] {
        let _ = berger_rigoutsos(&tags, &p);
        let n = 5;
        let t0 = std::time::Instant::now();
        let mut boxes = Vec::new();
        for _ in 0..n {
            boxes = berger_rigoutsos(&tags, &p);
        }
        let dt = t0.elapsed().as_secs_f64() / n as f64;
        let cells: usize = boxes.iter().map(IBox::num_pts).sum();
        println!(
            "256^3 shell, {} tags, bf {:?}: {:.1} ms, {} boxes, {} cells ({:.3} of tags/cells), {} threads",
            tags.count(),
            p.blocking_factor,
            dt * 1e3,
            boxes.len(),
            cells,
            tags.count() as f64 / cells as f64,
            rayon::current_num_threads()
        );
        check_clustering(&tags, &p, &boxes).unwrap();
    }
}
