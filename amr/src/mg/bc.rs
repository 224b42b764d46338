//! Homogeneous boundary conditions of the multigrid operators.

use crate::data::FArray;
use crate::geom::{Centring, IBox};
use crate::ghost::{BoundaryFill, Side};
use crate::level::Geometry;

/// Kind of a domain side for a multigrid unknown.
///
/// For a cell-centred direction the boundary lies half a cell beyond the last unknown; for a
/// node-centred direction it lies on a node plane: under `Dirichlet` that plane is not an
/// unknown (it holds the known value, zero for corrections), under `Neumann` it is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BcKind {
    Dirichlet,
    Neumann,
    /// Zero second normal derivative: linear extrapolation through the last two unknowns (an
    /// outflow condition; the boundary plane of a node direction is an unknown).
    Extrapolate,
    Periodic,
    /// Dirichlet for data that are averages over the cells (faces) of a cell direction: the
    /// ghost is the quadratic whose averages over the first two cells are the unknowns and
    /// whose wall value is given, averaged over the ghost cells (the hierarchy fluid's
    /// `WallGhost::Averages`). A node direction is as under `Dirichlet`.
    DirichletAverages,
}

impl BcKind {
    /// `Dirichlet` or `DirichletAverages`: the boundary value is given (a node plane on the
    /// side is not an unknown).
    pub fn is_dirichlet(self) -> bool {
        matches!(self, BcKind::Dirichlet | BcKind::DirichletAverages)
    }
}

/// Ghost fill for the homogeneous conditions.
///
/// Node direction: odd (Dirichlet) or even (Neumann) reflection about the boundary node,
/// `u(-m) = ∓u(m)`. Cell direction, Neumann: even reflection `u(-1-m) = u(m)` (zero centred
/// normal derivative). Cell direction, Dirichlet: the quadratic through the wall value 0 and
/// the first two unknowns, `u(-1) = -2 u(0) + u(1)/3`, `u(-2) = -9 u(0) + 2 u(1)`, so the
/// boundary closure has an O(h) local truncation error rather than O(1). Cell direction,
/// DirichletAverages: `u(-1) = -5/2 u(0) + 1/2 u(1)`, `u(-2) = -21/2 u(0) + 5/2 u(1)` (the
/// averages quadratic with wall value 0). Extrapolate (either
/// centring): `u(ghost) = u(0) + k (u(0) - u(1))`, `k` the distance in points from the last
/// unknown `u(0)`.
pub struct HomogeneousFill {
    pub centring: Centring,
    pub bc: [BcKind; 6],
    /// Domain box in `centring`.
    pub domain: IBox,
}

impl BoundaryFill for HomogeneousFill {
    fn fill(&self, _p: usize, arr: &mut FArray, region: &IBox, side: Side, _geom: &Geometry) {
        let d = side.dir;
        let kind = self.bc[side.index()];
        let sign = match kind {
            BcKind::Dirichlet | BcKind::DirichletAverages => -1.0,
            BcKind::Neumann | BcKind::Extrapolate => 1.0,
            BcKind::Periodic => return,
        };
        let node = self.centring.is_node(d);
        let (blo, bhi) = (self.domain.lo[d], self.domain.hi[d]);
        let r = region.intersect(arr.gbox());
        if r.is_empty() {
            return;
        }
        // inward unit step and the first unknown plane on this side
        let (inward, first) = match (side.high, node) {
            (false, _) => (1, blo),
            (true, _) => (-1, bhi),
        };
        let s = arr.strides()[d] as isize;
        // plane by plane: each ghost plane `g` is a combination of one or two unknown planes,
        // applied row by row (the same per-point formulas as before)
        for g in r.lo[d]..=r.hi[d] {
            let (qa, qb, rule) = if kind == BcKind::Extrapolate {
                let k = (first - g) * inward; // distance in points from the last unknown
                (first, first + inward, Rule::Extrapolate(k as f64))
            } else if node {
                // mirror about the boundary node plane
                (2 * first - g, 2 * first - g, Rule::Scale(sign))
            } else if kind == BcKind::Dirichlet {
                // quadratic through the zero wall value and the first two unknowns
                let m = (first - g) * inward; // 1 = first ghost layer
                (first, first + inward, Rule::Quadratic(m == 1))
            } else if kind == BcKind::DirichletAverages {
                // quadratic with wall value 0 and the first two cell averages
                let m = (first - g) * inward;
                (first, first + inward, Rule::Averages(m == 1))
            } else {
                let q = 2 * first - inward - g;
                (q, q, Rule::Copy)
            };
            let mut plane = r;
            plane.lo[d] = g;
            plane.hi[d] = g;
            let (oa, ob) = ((qa - g) as isize * s, (qb - g) as isize * s);
            let rows = PlaneRows {
                base: arr.idx(plane.lo[0], plane.lo[1], plane.lo[2]),
                // one plane: a single point per row when the plane is normal to x
                nx: plane.len(0) as usize,
                ny: plane.len(1) as usize,
                nz: plane.len(2) as usize,
                sy: arr.strides()[1],
                sz: arr.strides()[2],
                oa,
                ob,
            };
            let data = arr.data_mut();
            match rule {
                Rule::Scale(c) => rows.apply(data, |u0, _| c * u0),
                Rule::Copy => rows.apply(data, |u0, _| u0),
                Rule::Quadratic(true) => rows.apply(data, |u0, u1| -2.0 * u0 + u1 / 3.0),
                Rule::Quadratic(false) => rows.apply(data, |u0, u1| -9.0 * u0 + 2.0 * u1),
                Rule::Averages(true) => rows.apply(data, |u0, u1| -2.5 * u0 + 0.5 * u1),
                Rule::Averages(false) => rows.apply(data, |u0, u1| -10.5 * u0 + 2.5 * u1),
                Rule::Extrapolate(k) => rows.apply(data, |u0, u1| u0 + k * (u0 - u1)),
            }
        }
    }
}

/// The rows of one ghost plane and the offsets of its two source planes.
struct PlaneRows {
    base: usize,
    nx: usize,
    ny: usize,
    nz: usize,
    sy: usize,
    sz: usize,
    oa: isize,
    ob: isize,
}

impl PlaneRows {
    /// `u(n) = rule(u(n + oa), u(n + ob))` at every point of the plane.
    #[inline(always)]
    fn apply(&self, data: &mut [f64], rule: impl Fn(f64, f64) -> f64) {
        for kc in 0..self.nz {
            let mut n = self.base + kc * self.sz;
            for _ in 0..self.ny {
                let (na, nb) = (
                    n.wrapping_add_signed(self.oa),
                    n.wrapping_add_signed(self.ob),
                );
                if self.nx == 1 {
                    // the planes normal to x: one point per row
                    data[n] = rule(data[na], data[nb]);
                } else {
                    for m in 0..self.nx {
                        data[n + m] = rule(data[na + m], data[nb + m]);
                    }
                }
                n += self.sy;
            }
        }
    }
}

/// How a ghost plane is formed from its source planes `u0` (and `u1`).
#[derive(Clone, Copy)]
enum Rule {
    Scale(f64),
    Copy,
    /// Cell Dirichlet: first ghost layer (true) or the second.
    Quadratic(bool),
    /// Cell DirichletAverages: first ghost layer (true) or the second.
    Averages(bool),
    /// `u0 + k (u0 - u1)`.
    Extrapolate(f64),
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::LevelData;
    use crate::geom::IntVect;
    use crate::level::PatchLevel;

    /// Two ghost layers on every side, cell and face data, every kind: each ghost equals the
    /// per-point rule of the type docs applied to the values inside (the x planes were once
    /// written two points a row, past the array's end on the high side).
    #[test]
    fn two_ghost_layers_follow_the_point_rules() {
        let g = Geometry::new([6, 5, 4], [0.0; 3], [1.0; 3], [false; 3]);
        let lev = PatchLevel::chopped(g, [3, 5, 4], 1);
        for c in [Centring::Cell, Centring::Face(0)] {
            for kind in [
                BcKind::Dirichlet,
                BcKind::Neumann,
                BcKind::Extrapolate,
                BcKind::DirichletAverages,
            ] {
                let dom = lev.domain(c);
                let f = HomogeneousFill {
                    centring: c,
                    bc: [kind; 6],
                    domain: dom,
                };
                let mut u = LevelData::new(&lev, c, 2);
                let val = |p: IntVect| (p[0] * 7 + p[1] * 3 + p[2] * 5) as f64 * 0.1 + 1.0;
                u.par_for_each(|_, _, a| {
                    for p in a.valid().iter() {
                        a.set(p[0], p[1], p[2], val(p));
                    }
                });
                u.fill_boundary(&f);
                for a in u.arrays() {
                    for p in a.gbox().iter() {
                        let out: Vec<usize> = (0..3)
                            .filter(|&d| p[d] < dom.lo[d] || p[d] > dom.hi[d])
                            .collect();
                        if out.len() != 1
                            || !(0..3).all(|d| {
                                out[0] == d || a.valid().lo[d] <= p[d] && p[d] <= a.valid().hi[d]
                            })
                        {
                            continue;
                        }
                        let d = out[0];
                        let (first, inward) = if p[d] < dom.lo[d] {
                            (dom.lo[d], 1)
                        } else {
                            (dom.hi[d], -1)
                        };
                        let m = (first - p[d]) * inward;
                        let at = |i: i64| val(p.with(d, i));
                        let want = match (kind, c.is_node(d)) {
                            (BcKind::Extrapolate, _) => {
                                at(first) + m as f64 * (at(first) - at(first + inward))
                            }
                            (BcKind::Dirichlet, true) => -at(first + m * inward),
                            (BcKind::Neumann, true) => at(first + m * inward),
                            (BcKind::Dirichlet, false) if m == 1 => {
                                -2.0 * at(first) + at(first + inward) / 3.0
                            }
                            (BcKind::Dirichlet, false) => {
                                -9.0 * at(first) + 2.0 * at(first + inward)
                            }
                            (BcKind::DirichletAverages, true) => -at(first + m * inward),
                            (BcKind::DirichletAverages, false) if m == 1 => {
                                -2.5 * at(first) + 0.5 * at(first + inward)
                            }
                            (BcKind::DirichletAverages, false) => {
                                -10.5 * at(first) + 2.5 * at(first + inward)
                            }
                            _ => at(first + (m - 1) * inward),
                        };
                        let got = a.get(p[0], p[1], p[2]);
                        assert!(
                            (got - want).abs() < 1e-12,
                            "{c:?} {kind:?} {p:?}: {got} vs {want}"
                        );
                    }
                }
            }
        }
    }

    /// The DirichletAverages ghosts are the averages over the ghost cells of the quadratic
    /// `q(x) = alpha x + beta x^2` (wall at 0, wall value 0) whose averages over the first two
    /// cells are the unknowns: exact for every such quadratic, where the point rule of
    /// `Dirichlet` is off by `O(1)` of the data.
    #[test]
    fn dirichlet_averages_ghosts_are_the_averages_of_the_wall_quadratic() {
        let avg = |alpha: f64, beta: f64, a: f64| {
            // mean of alpha x + beta x^2 over [a, a + 1]
            alpha * (a + 0.5) + beta * (a * a + a + 1.0 / 3.0)
        };
        for (alpha, beta) in [(1.0, 0.0), (0.3, -2.0), (-1.5, 0.7)] {
            let (u0, u1) = (avg(alpha, beta, 0.0), avg(alpha, beta, 1.0));
            let g1 = -2.5 * u0 + 0.5 * u1;
            let g2 = -10.5 * u0 + 2.5 * u1;
            assert!((g1 - avg(alpha, beta, -1.0)).abs() < 1e-14);
            assert!((g2 - avg(alpha, beta, -2.0)).abs() < 1e-14);
            let point = -2.0 * u0 + u1 / 3.0;
            if beta != 0.0 {
                assert!((point - avg(alpha, beta, -1.0)).abs() > 1e-3);
            }
        }
    }
}
