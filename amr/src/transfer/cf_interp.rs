//! Coarse-fine ghost interpolation, exact for quadratic fields (`docs/amr.md`,
//! "Coarse-fine ghost interpolation").

use super::quad_fit::QuadFit;
use crate::cluster::NestingRule;
use crate::data::{FArray, LevelData};
use crate::geom::{difference_list, IBox, IntVect};
use crate::level::PatchLevel;
use rayon::prelude::*;

/// Half-width, in coarse points, of the wide coarse window around the anchor (the coarse
/// point nearest the ghost point); the narrow one is 1.
pub(super) const COARSE_HALF: i64 = 2;

/// Position of point `i` of centring `c` along `d`, in coarse index units of the same
/// centring: cell `(i + 1/2)/r - 1/2`, node `i / r`. A coarse point `I` sits at `I`.
#[inline]
pub(super) fn coarse_coord(i: i64, r: i64, node: bool) -> f64 {
    if node {
        i as f64 / r as f64
    } else {
        (i as f64 + 0.5) / r as f64 - 0.5
    }
}

/// Weight `(1 + |x|^2)^-2` of a sample at offset `x` (coarse index units) from the ghost point.
#[inline]
pub(super) fn weight(x: [f64; 3]) -> f64 {
    let d2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
    1.0 / ((1.0 + d2) * (1.0 + d2))
}

/// Fill the coarse-fine ghost points of `fine` from `coarse` and `fine`'s own valid data.
///
/// `fine` lives on a level whose geometry is `coarse`'s refined by `ratio`, properly nested
/// in the coarse level with a buffer of one coarse cell (`NestingRule`, debug-asserted); both
/// data have the same centring.
/// Coarse points that the coarse level does not hold are simply not sampled (one coarse cell
/// of proper nesting is enough, as the tests show). A coarse point on a face shared by two
/// coarse patches is read from its owner.
///
/// The points filled are exactly the ghost points of each fine patch that lie inside the domain
/// (periodic directions: anywhere, read through their images) and in no fine patch's valid
/// region (those are the exchange's; the ones that no patch owns, faces on a patch's high side
/// at a coarse-fine interface, are copied here from the patch that holds them). Each one gets
/// `u_g = q(x_g)`, where `q` is the full quadratic
/// `c0 + c1 x + c2 y + c3 z + c4 x^2 + c5 y^2 + c6 z^2 + c7 xy + c8 yz + c9 zx` that minimises
/// `sum_i w_i (q(x_i) - u_i)^2` over the samples `i`:
/// - coarse points within `h_c` of the anchor (the coarse point nearest `x_g`) that the coarse
///   level holds, lie inside
///   the domain (or are periodic images) and are not in or on the boundary of any fine box
///   (`fine_box.coarsen(r)` in the data's centring), so that every sample is a point value;
/// - the patch's own valid fine points within `h_f` fine points of the ghost point per
///   direction;
///
/// with positions in coarse index units relative to `x_g`, `w_i = (1 + |x_i - x_g|^2)^-2`, and
/// the window half-widths `(h_c, h_f) = (1, g)`, or `(2, g + 1)` when the first window's
/// samples do not determine a quadratic (`g` the ghost width). Data are point values at cell
/// or face centres, never averages.
///
/// Invariant: when coarse and fine valid data are point values of one quadratic (at cell or
/// face centres), every filled ghost equals that quadratic at its own point to round-off.
///
/// # Panics
/// When a ghost point's samples do not determine a quadratic (nesting too thin), naming it.
pub fn interpolate_cf_ghosts(fine: &mut LevelData, coarse: &LevelData, ratio: IntVect) {
    let c = fine.centring;
    assert_eq!(c, coarse.centring, "coarse and fine centrings differ");
    let fl = fine.level.clone();
    let cl = coarse.level.clone();
    debug_assert_eq!(cl.geom.domain.refine(ratio), fl.geom.domain);
    debug_assert!(
        NestingRule::new(ratio, 1, cl.geom.domain)
            .with_periodic(cl.geom.periodic)
            .is_nested(fl.boxes(), cl.boxes()),
        "fine level not properly nested (one coarse cell) in the coarse level"
    );
    let g = fine.ngrow();
    let fine_shifts = fl.geom.periodic_shifts();
    let coarse_shifts = cl.geom.periodic_shifts();
    let fdom = fl.domain(c);
    let fine_boxes = fl.boxes();
    let coarse_arrays = coarse.arrays();
    let orphans = orphan_copies(&fl, c, g, &fine_shifts);
    let bufs: Vec<Vec<f64>> = {
        let arrays = fine.arrays();
        orphans
            .par_iter()
            .map(|cs| {
                let mut buf = Vec::new();
                for (q, s, reg) in cs {
                    arrays[*q].pack(&reg.shift(-*s), &mut buf);
                }
                buf
            })
            .collect()
    };
    fine.arrays_mut()
        .par_iter_mut()
        .enumerate()
        .for_each(|(p, a)| {
            let mut off = 0;
            for (_, _, reg) in &orphans[p] {
                off += a.unpack(reg, &bufs[p][off..]);
            }
            fill_patch(
                p,
                a,
                &fl,
                fine_boxes,
                &fine_shifts,
                &cl,
                coarse_arrays,
                &coarse_shifts,
                &fdom,
                ratio,
                g,
            )
        });
}

/// [`LevelData::exchange`] then [`interpolate_cf_ghosts`]: afterwards every ghost point of
/// `fine` inside the domain holds either the valid value of the fine patch whose valid region
/// holds it (its owner, or for an unowned face on a coarse-fine interface the one patch that
/// holds it) or the quadratic coarse-fine interpolant. Ghosts beyond physical sides are left to the boundary
/// fill.
pub fn fill_fine_ghosts(fine: &mut LevelData, coarse: &LevelData, ratio: IntVect) {
    fine.exchange();
    interpolate_cf_ghosts(fine, coarse, ratio);
}

/// For each fine patch `p`, the ghost points that lie in another patch's valid region (or a
/// periodic image of it) but that no patch owns, as `(q, shift, region)`: the value is patch
/// `q`'s at `region - shift`. These are face (or node) points on a patch's high side where no
/// patch lies beyond (a coarse-fine interface), which the same-level exchange does not fill
/// because `PatchLevel::owned` gives them to nobody.
pub(super) fn orphan_copies(
    fl: &PatchLevel,
    c: crate::geom::Centring,
    g: i64,
    shifts: &[IntVect],
) -> Vec<Vec<(usize, IntVect, IBox)>> {
    let n = fl.num_patches();
    if c == crate::geom::Centring::Cell {
        // a cell patch owns all its valid cells
        return vec![Vec::new(); n];
    }
    let owned: Vec<IBox> = shifts
        .iter()
        .flat_map(|s| (0..n).map(move |q| (q, *s)))
        .flat_map(|(q, s)| fl.owned(q, c).into_iter().map(move |b| b.shift(s)))
        .collect();
    (0..n)
        .map(|p| {
            let gb = fl.valid(p, c).grow(g);
            let mut v = Vec::new();
            for q in 0..n {
                for s in shifts {
                    if q == p && *s == IntVect::ZERO {
                        continue;
                    }
                    let reg = gb.intersect(&fl.valid(q, c).shift(*s));
                    if reg.is_empty() {
                        continue;
                    }
                    let near: Vec<IBox> = owned
                        .iter()
                        .filter(|o| o.intersects(&reg))
                        .copied()
                        .collect();
                    for piece in difference_list(&reg, &near) {
                        v.push((q, *s, piece));
                    }
                }
            }
            v
        })
        .collect()
}

#[allow(clippy::too_many_arguments)]
fn fill_patch(
    p: usize,
    a: &mut FArray,
    fl: &PatchLevel,
    fine_boxes: &[IBox],
    fine_shifts: &[IntVect],
    cl: &PatchLevel,
    coarse_arrays: &[FArray],
    coarse_shifts: &[IntVect],
    fdom: &IBox,
    r: IntVect,
    g: i64,
) {
    let c = a.valid().centring;
    let gbox = *a.gbox();
    let valid = *a.valid();
    // ghost points to fill: in the domain (periodic directions unbounded), in no fine valid box
    let mut todo = FArray::new(gbox, 0);
    let mut inside = gbox;
    for d in 0..3 {
        if !fl.geom.periodic[d] {
            inside.lo[d] = inside.lo[d].max(fdom.lo[d]);
            inside.hi[d] = inside.hi[d].min(fdom.hi[d]);
        }
    }
    todo.fill_region(&inside, 1.0);
    for b in fine_boxes {
        for s in fine_shifts {
            todo.fill_region(&b.convert(c).shift(*s), 0.0);
        }
    }
    if todo.max_abs(&gbox) == 0.0 {
        return;
    }
    // coarse values and availability on the coarse window of the ghost box
    let mut cbox = gbox.coarsen(r).grow(COARSE_HALF + 1);
    cbox.centring = c;
    let mut cval = FArray::new(cbox, 0);
    let mut cok = FArray::new(cbox, 0);
    // every held point, then the owned ones again so that an owner's value wins on a shared
    // face (an unowned face at the edge of the coarse level keeps its one holder's value)
    for owned_pass in [false, true] {
        for (q, ca) in coarse_arrays.iter().enumerate() {
            let v = if owned_pass {
                cl.owned(q, c)
            } else {
                vec![cl.valid(q, c)]
            };
            for (s, b) in coarse_shifts
                .iter()
                .flat_map(|s| v.iter().map(move |b| (s, b)))
            {
                let reg = cbox.intersect(&b.shift(*s));
                if !reg.is_empty() {
                    cval.copy_shifted(ca, &reg.shift(-*s), *s);
                    cok.fill_region(&reg, 1.0);
                }
            }
        }
    }
    for b in fine_boxes {
        let cb = b.coarsen(r).convert(c);
        for s in coarse_shifts {
            cok.fill_region(&cb.shift(*s), 0.0);
        }
    }
    let node = [0, 1, 2].map(|d| c.is_node(d));
    let mut fit = QuadFit::new();
    for pt in gbox.iter() {
        if todo.get(pt[0], pt[1], pt[2]) == 0.0 {
            continue;
        }
        let xg = [0, 1, 2].map(|d| coarse_coord(pt[d], r[d], node[d]));
        let anchor = IntVect(xg.map(|x| (x + 0.5).floor() as i64));
        let mut fitted = None;
        for (ch, fh) in [(1, g), (COARSE_HALF, g + 1)] {
            fit.clear();
            let win =
                IBox::with_centring(anchor - IntVect::splat(ch), anchor + IntVect::splat(ch), c);
            for k in win.lo[2]..=win.hi[2] {
                for j in win.lo[1]..=win.hi[1] {
                    for i in win.lo[0]..=win.hi[0] {
                        if cok.get(i, j, k) == 0.0 {
                            continue;
                        }
                        let x = [i as f64 - xg[0], j as f64 - xg[1], k as f64 - xg[2]];
                        fit.add(x, cval.get(i, j, k), weight(x));
                    }
                }
            }
            let fwin = IBox::with_centring(pt - IntVect::splat(fh), pt + IntVect::splat(fh), c)
                .intersect(&valid);
            for k in fwin.lo[2]..=fwin.hi[2] {
                for j in fwin.lo[1]..=fwin.hi[1] {
                    for i in fwin.lo[0]..=fwin.hi[0] {
                        let x = [
                            coarse_coord(i, r[0], node[0]) - xg[0],
                            coarse_coord(j, r[1], node[1]) - xg[1],
                            coarse_coord(k, r[2], node[2]) - xg[2],
                        ];
                        fit.add(x, a.get(i, j, k), weight(x));
                    }
                }
            }
            fitted = fit.value_at_origin();
            if fitted.is_some() {
                break;
            }
        }
        let v = fitted.unwrap_or_else(|| {
            panic!(
                "coarse-fine ghost {pt:?} ({c:?}) of fine patch {p} {:?}: samples do not \
                 determine a quadratic (is the fine level properly nested?)",
                fl.boxes()[p]
            )
        });
        a.set(pt[0], pt[1], pt[2], v);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coarse_coordinates_of_fine_points() {
        // fine cell 0 of ratio 2 is a quarter coarse cell below the centre of coarse cell 0
        assert_eq!(coarse_coord(0, 2, false), -0.25);
        assert_eq!(coarse_coord(3, 4, false), 0.375);
        assert_eq!(coarse_coord(6, 4, true), 1.5);
    }
}
