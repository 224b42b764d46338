//! The linear ghost fill interpolation reads near physical boundaries, and its transpose,
//! which spreading applies (docs/ib.md, "Boundaries").
//!
//! Each ghost point `q` beyond a side is a combination `sum_j c_j u(src_j)` of at most two
//! points inside the domain along that side's direction ([`ghost_rule`]). Interpolation fills
//! ghosts with it direction by direction (x, y, z, each over the full ghost extent of the other
//! directions, as `LevelData::fill_boundary` does); spreading undoes it in the reverse order,
//! adding `c_j g(q)` to `g(src_j)` and clearing `g(q)` ([`transpose_boundary`]).

use crate::fluid::{FluidBc, SideBc};
use bolus_amr::geom::{Centring, IBox};
use bolus_amr::ghost::{outside_region, BoundaryFill, Side};
use bolus_amr::{FArray, Geometry, IntVect, LevelData};

/// Coefficients `(L0, L1)` of the quadratic through the zero wall value and the first two cell
/// values, at ghost layer `m` (0 = first): the point `x = -1 - m` in cell units, the wall at
/// `-1/2`, the cells at 0 and 1. `m = 0`: `(-2, 1/3)`, `m = 1`: `(-9, 2)`.
#[inline]
pub fn quadratic_ghost(m: i64) -> (f64, f64) {
    let x = -1.0 - m as f64;
    (-2.0 * (x + 0.5) * (x - 1.0), 2.0 / 3.0 * x * (x + 0.5))
}

/// The sources and coefficients of ghost point `q` (in Face(`comp`) centring, beyond `side`
/// of `dom`, the domain in that centring). Returns the number of terms used (0 for periodic).
#[inline]
pub fn ghost_rule(
    bc: &FluidBc,
    comp: usize,
    side: Side,
    q: IntVect,
    dom: &IBox,
) -> ([(IntVect, f64); 2], usize) {
    let n = side.dir;
    let node = n == comp;
    let inward = if side.high { -1 } else { 1 };
    let first = if side.high { dom.hi[n] } else { dom.lo[n] };
    let m = (first - q[n]) * inward; // node: 1 = first ghost; cell: 1 = first ghost
    let z = (IntVect::ZERO, 0.0);
    match bc.side(side) {
        SideBc::Periodic => ([z, z], 0),
        SideBc::Wall | SideBc::Velocity(_) => {
            if node {
                // odd reflection about the known plane: u(P - m) = 2 u(P) - u(P + m)
                (
                    [
                        (q.with(n, first + m * inward), -1.0),
                        (q.with(n, first), 2.0),
                    ],
                    2,
                )
            } else {
                let (l0, l1) = quadratic_ghost(m - 1);
                ([(q.with(n, first), l0), (q.with(n, first + inward), l1)], 2)
            }
        }
        SideBc::Traction { .. } => {
            if node {
                // zero second normal derivative: u(P - m) = (1 + m) u(P) - m u(P + 1)
                let mf = m as f64;
                (
                    [
                        (q.with(n, first), 1.0 + mf),
                        (q.with(n, first + inward), -mf),
                    ],
                    2,
                )
            } else {
                // even reflection (homogeneous Neumann)
                ([(q.with(n, first + (m - 1) * inward), 1.0), z], 1)
            }
        }
    }
}

/// The boundary fill of interpolation, for component `comp` (a `BoundaryFill`).
pub struct IbGhostFill<'a> {
    pub bc: &'a FluidBc,
    pub comp: usize,
}

/// The rule of [`ghost_rule`] for the plane `q[n] = qn` beyond `side`, as offsets in `a`'s
/// storage: every ghost of the plane reads the same points along `n` (its sources differ from
/// it only in the `n` coordinate), so `v(i) = sum_t c_t v(i + off_t)` for each of its points.
fn plane_rule(
    a: &FArray,
    bc: &FluidBc,
    comp: usize,
    side: Side,
    q: IntVect,
    dom: &IBox,
) -> ([(isize, f64); 2], usize) {
    let n = side.dir;
    let stride = a.strides()[n] as isize;
    let (src, cnt) = ghost_rule(bc, comp, side, q, dom);
    (src.map(|(s, c)| ((s[n] - q[n]) as isize * stride, c)), cnt)
}

/// Calls `f(data, i)` with the storage index `i` of every point of `plane` (a box in `a`'s
/// `gbox`), x fastest.
#[inline]
fn for_plane_points(a: &mut FArray, plane: &IBox, mut f: impl FnMut(&mut [f64], usize)) {
    let nx = plane.len(0) as usize;
    let [_, sy, sz] = a.strides();
    let i0 = a.idx(plane.lo[0], plane.lo[1], plane.lo[2]);
    let data = a.data_mut();
    for k in 0..plane.len(2) as usize {
        for j in 0..plane.len(1) as usize {
            let row = i0 + j * sy + k * sz;
            for i in row..row + nx {
                f(data, i);
            }
        }
    }
}

impl BoundaryFill for IbGhostFill<'_> {
    /// Plane by plane along the side's normal: the rule is computed once per plane and applied
    /// to its points by storage offsets (the same values as [`ghost_rule`] point by point).
    fn fill(&self, _p: usize, a: &mut FArray, region: &IBox, side: Side, g: &Geometry) {
        let dom = g.domain.convert(Centring::Face(self.comp));
        let r = region.intersect(a.gbox());
        if r.is_empty() {
            return;
        }
        let n = side.dir;
        for qn in r.lo[n]..=r.hi[n] {
            let mut plane = r;
            plane.lo[n] = qn;
            plane.hi[n] = qn;
            let (terms, cnt) = plane_rule(a, self.bc, self.comp, side, plane.lo, &dom);
            let terms = &terms[..cnt];
            for_plane_points(a, &plane, |data, i| {
                let mut v = 0.0;
                for &(off, c) in terms {
                    v += c * data[(i as isize + off) as usize];
                }
                data[i] = v;
            });
        }
    }
}

/// The transpose of [`IbGhostFill`] applied through `fill_boundary` on one patch array: sides
/// in the reverse order (z high, z low, ..., x low), each ghost's value added to its sources
/// with the rule's coefficients, then cleared. Plane by plane along each side's normal, with
/// the planes in increasing order: every source receives its contributions in the order of the
/// point-by-point loop (ghosts of one column, increasing along the normal), so the sums are
/// the same bit for bit.
pub fn transpose_boundary(a: &mut FArray, bc: &FluidBc, comp: usize, g: &Geometry) {
    let dom = g.domain.convert(Centring::Face(comp));
    for d in (0..3).rev() {
        if g.periodic[d] {
            continue;
        }
        for high in [true, false] {
            let side = Side { dir: d, high };
            let r = outside_region(a.gbox(), &dom, side).intersect(a.gbox());
            if r.is_empty() {
                continue;
            }
            for qn in r.lo[d]..=r.hi[d] {
                let mut plane = r;
                plane.lo[d] = qn;
                plane.hi[d] = qn;
                let (terms, cnt) = plane_rule(a, bc, comp, side, plane.lo, &dom);
                let terms = &terms[..cnt];
                for_plane_points(a, &plane, |data, iq| {
                    let v = data[iq];
                    if v != 0.0 {
                        for &(off, c) in terms {
                            data[(iq as isize + off) as usize] += c * v;
                        }
                        data[iq] = 0.0;
                    }
                });
            }
        }
    }
}

/// The known (Dirichlet) normal planes of component `comp`: the wall and prescribed-velocity
/// sides normal to `comp`, as face boxes of the domain in Face(`comp`) centring.
pub fn dirichlet_planes(bc: &FluidBc, comp: usize, g: &Geometry) -> Vec<IBox> {
    let dom = g.domain.convert(Centring::Face(comp));
    [false, true]
        .into_iter()
        .filter_map(|high| {
            let side = Side { dir: comp, high };
            match bc.side(side) {
                SideBc::Wall | SideBc::Velocity(_) => {
                    let mut b = dom;
                    let pl = if high { dom.hi[comp] } else { dom.lo[comp] };
                    b.lo[comp] = pl;
                    b.hi[comp] = pl;
                    Some(b)
                }
                _ => None,
            }
        })
        .collect()
}

/// Set component `comp`'s known normal planes to zero on every patch (ghost extent included):
/// the homogeneous data of the unknown space, and where spreading drops its force.
pub fn zero_dirichlet_planes(u: &mut LevelData, bc: &FluidBc, comp: usize) {
    let planes = dirichlet_planes(bc, comp, &u.level.geom);
    u.par_for_each(|_, _, a| {
        for pl in &planes {
            let mut b = *pl;
            for e in (0..3).filter(|&e| e != comp) {
                b.lo[e] = a.gbox().lo[e];
                b.hi[e] = a.gbox().hi[e];
            }
            a.fill_region(&b, 0.0);
        }
    });
}
