//! Coarse-fine ghost interpolation is exact for full quadratics in 3-D (ratios 2x2x2, 4x4x4,
//! 2x2x1; cell and face data; face, edge and corner ghosts of the fine boxes; one fine box on
//! the domain boundary), not for cubics, and leaves ghosts covered by another fine box holding
//! that box's valid data. Prints `cf_quadratic_err` per ratio and centring.

use bolus_amr::geom::{Centring, IBox, IntVect};
use bolus_amr::level::{Geometry, PatchLevel};
use bolus_amr::transfer::fill_fine_ghosts;
use bolus_amr::LevelData;
use std::sync::Arc;

const SENTINEL: f64 = -7.0e12;
const CENTRINGS: [Centring; 4] = [
    Centring::Cell,
    Centring::Face(0),
    Centring::Face(1),
    Centring::Face(2),
];

/// A polynomial: 10 quadratic coefficients plus an optional cubic part `k (x^3 + x y z)`.
#[derive(Clone, Copy)]
struct Poly {
    c: [f64; 10],
    cubic: f64,
}

impl Poly {
    fn random(seed: u64, cubic: f64) -> Self {
        let mut s = seed;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            2.0 * ((s >> 11) as f64 / (1u64 << 53) as f64) - 1.0
        };
        let c = [0; 10].map(|_| next());
        Poly { c, cubic }
    }
    fn eval(&self, x: [f64; 3]) -> f64 {
        let [a, b, z] = x;
        let c = &self.c;
        c[0] + c[1] * a
            + c[2] * b
            + c[3] * z
            + c[4] * a * a
            + c[5] * b * b
            + c[6] * z * z
            + c[7] * a * b
            + c[8] * b * z
            + c[9] * z * a
            + self.cubic * (a * a * a + a * b * z)
    }
}

/// A coarse level and fine boxes in coarse cells (refined by the ratio in `run`).
struct Layout {
    coarse: Arc<PatchLevel>,
    fine: Vec<IBox>,
}

fn cbox(lo: [i64; 3], hi: [i64; 3]) -> IBox {
    IBox::new(IntVect(lo), IntVect(hi))
}

/// Coarse 8x8x8 domain on `[0,1] x [-0.5,0.5] x [0.2,1.4]`, in two patches, and two abutting
/// fine boxes, offset in y and z so that their faces, edges and corners meet coarse cells
/// (convex and concave corners); box A touches the domain's low x side.
fn abutting() -> Layout {
    let g = Geometry::new([8, 8, 8], [0.0, -0.5, 0.2], [1.0, 0.5, 1.4], [false; 3]);
    Layout {
        coarse: PatchLevel::chopped(g, [8, 4, 8], 1),
        fine: vec![cbox([0, 2, 2], [3, 5, 4]), cbox([4, 3, 3], [5, 5, 5])],
    }
}

/// Periodic in y, coarse level in eight patches. Box C touches the high y side and box D the
/// low one (they abut through the periodic image), both one coarse cell from the low x side;
/// box E touches the physical low z side.
fn periodic_y() -> Layout {
    let g = Geometry::new(
        [8, 8, 8],
        [0.0, -0.5, 0.2],
        [1.0, 0.5, 1.4],
        [false, true, false],
    );
    Layout {
        coarse: PatchLevel::chopped(g, [4, 4, 4], 1),
        fine: vec![
            cbox([1, 6, 2], [2, 7, 4]),
            cbox([1, 0, 3], [2, 1, 5]),
            cbox([5, 3, 0], [6, 4, 1]),
        ],
    }
}

/// Minimal nesting: the coarse level is not the whole domain but only the two fine boxes of
/// [`abutting`] grown by one coarse cell (clipped to the domain), as a level 1 under a level 2.
fn minimally_nested() -> Layout {
    let a = abutting();
    let dom = a.coarse.geom.domain;
    let c0 = a.fine[0].grow(1).intersect(&dom);
    let c1 = a.fine[1].grow(1).intersect(&dom);
    let mut coarse = vec![c0];
    coarse.extend(bolus_amr::geom::difference_list(&c1, &[c0]));
    Layout {
        coarse: PatchLevel::new(a.coarse.geom.clone(), coarse),
        fine: a.fine,
    }
}

struct Outcome {
    /// max |error| / max |q| over interpolated ghosts, per class: face, edge, corner
    err: [f64; 3],
    count: [usize; 3],
    covered: usize,
}

/// `p` with its periodic directions wrapped into the level's domain.
fn wrap(p: IntVect, lay: &PatchLevel) -> IntVect {
    let g = &lay.geom;
    IntVect([0, 1, 2].map(|d| {
        if g.periodic[d] {
            g.domain.lo[d] + (p[d] - g.domain.lo[d]).rem_euclid(g.domain.len(d))
        } else {
            p[d]
        }
    }))
}

fn run(lay: &Layout, r: IntVect, c: Centring, poly: Poly, g: i64) -> Outcome {
    let cl = lay.coarse.clone();
    let fl = PatchLevel::new(
        cl.geom.refine(r),
        lay.fine.iter().map(|b| b.refine(r)).collect(),
    );
    let mut coarse = LevelData::new(&cl, c, 1);
    // coarse points in or on a fine box get garbage: the interpolation must not read them
    let covered: Vec<IBox> = fl.boxes().iter().map(|b| b.coarsen(r).convert(c)).collect();
    let mut qmax = 0.0f64;
    for p in 0..coarse.num_patches() {
        let v = cl.valid(p, c);
        let a = coarse.patch_mut(p);
        for pt in v.iter() {
            let q = poly.eval(cl.geom.position(pt, c));
            qmax = qmax.max(q.abs());
            let val = if covered.iter().any(|b| b.contains(wrap(pt, &cl))) {
                1e30
            } else {
                q
            };
            a.set(pt[0], pt[1], pt[2], val);
        }
    }
    let mut fine = LevelData::new(&fl, c, g);
    fine.set_val(SENTINEL);
    for p in 0..fine.num_patches() {
        let v = fl.valid(p, c);
        let a = fine.patch_mut(p);
        for pt in v.iter() {
            a.set(pt[0], pt[1], pt[2], poly.eval(fl.geom.position(pt, c)));
        }
    }
    fill_fine_ghosts(&mut fine, &coarse, r);

    let dom = fl.domain(c);
    let mut out = Outcome {
        err: [0.0; 3],
        count: [0; 3],
        covered: 0,
    };
    for p in 0..fine.num_patches() {
        let v = fl.valid(p, c);
        let a = fine.patch(p);
        for pt in a.gbox().iter() {
            if v.contains(pt) {
                continue;
            }
            let got = a.get(pt[0], pt[1], pt[2]);
            let w = wrap(pt, &fl);
            if !dom.contains(w) {
                assert_eq!(got, SENTINEL, "ghost {pt:?} beyond the domain was written");
                continue;
            }
            assert_ne!(
                got, SENTINEL,
                "ghost {pt:?} of patch {p} ({c:?}) not filled"
            );
            if let Some(q) = (0..fine.num_patches()).find(|&q| fl.valid(q, c).contains(w)) {
                let own = fine.patch(q).get(w[0], w[1], w[2]);
                assert_eq!(got, own, "covered ghost {pt:?} differs from patch {q}");
                out.covered += 1;
                continue;
            }
            let outside = (0..3)
                .filter(|&d| pt[d] < v.lo[d] || pt[d] > v.hi[d])
                .count();
            let e = (got - poly.eval(fl.geom.position(pt, c))).abs() / qmax;
            out.err[outside - 1] = out.err[outside - 1].max(e);
            out.count[outside - 1] += 1;
        }
    }
    out
}

const RATIOS: [[i64; 3]; 3] = [[2, 2, 2], [4, 4, 4], [2, 2, 1]];

#[test]
fn cf_interpolation_is_exact_for_quadratics_at_faces_edges_and_corners() {
    let mut worst = 0.0f64;
    for (n, r) in RATIOS.into_iter().enumerate() {
        for c in CENTRINGS {
            for g in [1, 2] {
                let o = run(
                    &abutting(),
                    IntVect(r),
                    c,
                    Poly::random(11 + n as u64, 0.0),
                    g,
                );
                assert!(
                    o.count.iter().all(|&k| k > 0),
                    "{r:?} {c:?} g={g}: face/edge/corner ghosts {:?}",
                    o.count
                );
                assert!(
                    o.covered > 0,
                    "{r:?} {c:?}: no ghost covered by the other box"
                );
                let e = o.err.iter().cloned().fold(0.0, f64::max);
                println!(
                    "cf_quadratic_err ratio {r:?} {c:?} g={g}: {e:.2e} (face {:.1e} edge {:.1e} \
                     corner {:.1e}; ghosts {:?}, covered {})",
                    o.err[0], o.err[1], o.err[2], o.count, o.covered
                );
                assert!(e <= 1e-12, "{r:?} {c:?} g={g}: cf_quadratic_err {e:e}");
                worst = worst.max(e);
            }
        }
    }
    println!("cf_quadratic_err (worst): {worst:.2e}");
}

#[test]
fn cf_interpolation_does_not_reproduce_a_cubic() {
    for (n, r) in RATIOS.into_iter().enumerate() {
        for c in CENTRINGS {
            let o = run(
                &abutting(),
                IntVect(r),
                c,
                Poly::random(5 + n as u64, 1.0),
                2,
            );
            let e = o.err.iter().cloned().fold(0.0, f64::max);
            println!("cubic error ratio {r:?} {c:?}: {e:.2e}");
            assert!(e > 1e-6, "{r:?} {c:?}: a cubic was reproduced ({e:e})");
        }
    }
}

/// A quadratic independent of y, so that it is periodic in y.
fn y_free(seed: u64) -> Poly {
    let mut p = Poly::random(seed, 0.0);
    for i in [2, 5, 7, 8] {
        p.c[i] = 0.0;
    }
    p
}

#[test]
fn cf_interpolation_is_exact_across_periodic_sides_and_with_one_cell_of_nesting() {
    for (n, r) in RATIOS.into_iter().enumerate() {
        for c in CENTRINGS {
            for g in [1, 2] {
                let o = run(&periodic_y(), IntVect(r), c, y_free(21 + n as u64), g);
                let e = o.err.iter().cloned().fold(0.0, f64::max);
                println!(
                    "periodic y: ratio {r:?} {c:?} g={g}: {e:.2e}, ghosts {:?}",
                    o.count
                );
                assert!(o.count.iter().all(|&k| k > 0) && o.covered > 0);
                assert!(e <= 1e-12, "periodic {r:?} {c:?} g={g}: {e:e}");
                let o = run(
                    &minimally_nested(),
                    IntVect(r),
                    c,
                    Poly::random(31 + n as u64, 0.0),
                    g,
                );
                let e = o.err.iter().cloned().fold(0.0, f64::max);
                println!(
                    "nesting 1: ratio {r:?} {c:?} g={g}: {e:.2e}, ghosts {:?}",
                    o.count
                );
                assert!(o.count.iter().all(|&k| k > 0) && o.covered > 0);
                assert!(e <= 1e-12, "nesting 1 {r:?} {c:?} g={g}: {e:e}");
            }
        }
    }
}

#[test]
fn cf_interpolation_is_the_same_on_one_and_two_threads() {
    let lay = abutting();
    for (r, c) in [([4, 4, 4], Centring::Face(0)), ([2, 2, 1], Centring::Cell)] {
        let r = IntVect(r);
        let cl = lay.coarse.clone();
        let fl = PatchLevel::new(
            cl.geom.refine(r),
            lay.fine.iter().map(|b| b.refine(r)).collect(),
        );
        let poly = Poly::random(3, 0.7);
        let mut coarse = LevelData::new(&cl, c, 0);
        for p in 0..coarse.num_patches() {
            for pt in cl.valid(p, c).iter() {
                let v = poly.eval(cl.geom.position(pt, c));
                coarse.patch_mut(p).set(pt[0], pt[1], pt[2], v);
            }
        }
        let mut fine = LevelData::new(&fl, c, 2);
        for p in 0..fine.num_patches() {
            for pt in fl.valid(p, c).iter() {
                let v = poly.eval(fl.geom.position(pt, c));
                fine.patch_mut(p).set(pt[0], pt[1], pt[2], v);
            }
        }
        let results: Vec<Vec<f64>> = [1, 2]
            .into_iter()
            .map(|t| {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(t)
                    .build()
                    .unwrap();
                let mut f = fine.clone();
                pool.install(|| fill_fine_ghosts(&mut f, &coarse, r));
                f.arrays().iter().flat_map(|a| a.data().to_vec()).collect()
            })
            .collect();
        assert!(
            results[0]
                .iter()
                .zip(&results[1])
                .all(|(a, b)| a.to_bits() == b.to_bits()),
            "{r:?} {c:?}: 1 and 2 threads differ"
        );
    }
}

/// Cost of one fill: a 32^3-cell fine box in a 32^3 coarse domain, ratio 2, ghost width 2.
/// `cargo test --release -p bolus-amr --test cf_interp -- --ignored --nocapture`
#[test]
#[ignore]
fn cf_interpolation_cost() {
    let g = Geometry::new([32; 3], [0.0; 3], [1.0; 3], [false; 3]);
    let cl = PatchLevel::chopped(g, [16; 3], 1);
    let r = IntVect::splat(2);
    let fl = PatchLevel::new(cl.geom.refine(r), vec![cbox([8; 3], [23; 3]).refine(r)]);
    for c in [Centring::Cell, Centring::Face(0)] {
        let coarse = LevelData::new(&cl, c, 0);
        let mut fine = LevelData::new(&fl, c, 2);
        let t = std::time::Instant::now();
        fill_fine_ghosts(&mut fine, &coarse, r);
        let dt = t.elapsed().as_secs_f64();
        let n = fine.patch(0).gbox().num_pts() - fl.valid(0, c).num_pts();
        println!(
            "{c:?}: {n} ghosts in {:.1} ms ({:.2} us each)",
            dt * 1e3,
            dt * 1e6 / n as f64
        );
    }
}
