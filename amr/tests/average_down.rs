//! Averaging down: exact for fields linear in the averaged directions (the children's mean
//! position is the parent's), for cells and faces and ratios 2, 4 and 2x2x1; every copy of a
//! shared coarse face and its periodic image is written; points not under a fine box keep
//! their values. The periodic-in-x level puts a fine box on x = 0: the coarse patch on the high
//! x side holds the face x = 8, its image, which must receive the same average.

use bolus_amr::geom::{Centring, IBox, IntVect};
use bolus_amr::level::{Geometry, PatchLevel};
use bolus_amr::transfer::{average_down, restrict_to_points};
use bolus_amr::LevelData;

const CENTRINGS: [Centring; 4] = [
    Centring::Cell,
    Centring::Face(0),
    Centring::Face(1),
    Centring::Face(2),
];
const UNTOUCHED: f64 = 123.0;

fn linear(x: [f64; 3]) -> f64 {
    0.3 + 1.7 * x[0] - 0.9 * x[1] + 2.3 * x[2]
}

/// Worst error of the averaged coarse values against the linear field, and the number of
/// coarse points written, on a periodic-in-x 8x8x8 coarse level of four patches.
fn run(ratio: IntVect, c: Centring) -> (f64, usize) {
    run_with(ratio, c, linear, average_down)
}

/// A cubic in each direction (with a mixed term).
fn cubic(x: [f64; 3]) -> f64 {
    0.3 + x[0].powi(3) - 0.7 * x[1].powi(3) + 1.1 * x[2].powi(3) + 0.5 * x[0] * x[0] * x[1] * x[2]
}

/// [`run`] for any field (fine ghosts filled with it too) and transfer.
fn run_with(
    ratio: IntVect,
    c: Centring,
    field: fn([f64; 3]) -> f64,
    transfer: fn(&LevelData, &mut LevelData, IntVect),
) -> (f64, usize) {
    let g0 = Geometry::new([8, 8, 8], [0.0; 3], [1.0, 1.0, 2.0], [true, false, false]);
    let coarse = PatchLevel::chopped(g0.clone(), [4, 4, 8], 2);
    // one fine box on the periodic low side, one interior, touching each other in y
    let fine_boxes = [
        IBox::new(IntVect::new(0, 0, 2), IntVect::new(1, 3, 5)),
        IBox::new(IntVect::new(0, 4, 2), IntVect::new(5, 5, 3)),
    ];
    let fine = PatchLevel::new(
        g0.refine(ratio),
        fine_boxes.iter().map(|b| b.refine(ratio)).collect(),
    );
    let mut f = LevelData::new(&fine, c, 1);
    for p in 0..f.num_patches() {
        let a = f.patch_mut(p);
        for q in a.gbox().iter() {
            let i = a.at(q);
            a.data_mut()[i] = field(fine.geom.position(q, c));
        }
    }
    let mut cd = LevelData::new(&coarse, c, 1);
    cd.set_val(UNTOUCHED);
    transfer(&f, &mut cd, ratio);
    let n = g0.domain.size();
    let (mut err, mut written) = (0.0f64, 0);
    for p in 0..cd.num_patches() {
        let a = cd.patch(p);
        for q in a.valid().iter() {
            let v = a.get(q[0], q[1], q[2]);
            // under a fine box, directly or as the periodic image of the low x face
            let covered = [IntVect::ZERO, IntVect::new(n[0], 0, 0)].iter().any(|s| {
                fine_boxes
                    .iter()
                    .any(|b| b.shift(*s).convert(c).contains(q))
            });
            if covered {
                let mut x = g0.position(q, c);
                if q[0] == n[0] {
                    x[0] -= 1.0;
                }
                err = err.max((v - field(x)).abs());
                written += 1;
            } else {
                assert_eq!(
                    v, UNTOUCHED,
                    "{c:?} point {q:?} outside the fine boxes changed"
                );
            }
        }
    }
    (err, written)
}

#[test]
fn average_down_is_exact_for_linear_fields() {
    for ratio in [
        IntVect::new(2, 2, 2),
        IntVect::new(4, 4, 4),
        IntVect::new(2, 2, 1),
    ] {
        for c in CENTRINGS {
            let (err, written) = run(ratio, c);
            println!("ratio {ratio:?} {c:?}: linear err {err:.2e} over {written} points");
            assert!(written > 0);
            assert!(err <= 1e-13, "ratio {ratio:?} {c:?}: err {err:e}");
        }
    }
}

/// The point-value restriction reproduces fields cubic in each direction at the coarse points
/// (cubic Lagrange weights on the four nearest fine points; the fine ghosts hold the field).
#[test]
fn restrict_to_points_is_exact_for_cubics() {
    for ratio in [
        IntVect::new(2, 2, 2),
        IntVect::new(4, 4, 4),
        IntVect::new(2, 2, 1),
    ] {
        for c in CENTRINGS {
            let (err, written) = run_with(ratio, c, cubic, restrict_to_points);
            println!("ratio {ratio:?} {c:?}: cubic err {err:.2e} over {written} points");
            assert!(written > 0);
            assert!(err <= 1e-12, "ratio {ratio:?} {c:?}: err {err:e}");
        }
    }
}
