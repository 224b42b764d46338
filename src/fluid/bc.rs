//! Fluid boundary conditions as data, and the ghost fills they imply (docs/numerics.md).

use bolus_amr::geom::{Centring, IBox};
use bolus_amr::ghost::{BoundaryFill, Side};
use bolus_amr::mg::BcKind;
use bolus_amr::{FArray, Geometry, LevelData};
use std::sync::Arc;

/// Largest `nu dt / h_min^2` for which the lagged tangential coupling of a traction side is
/// stable (measured: 0.09 stable, 0.37 unstable on the duct; docs/numerics.md).
pub const TRACTION_NU_DT_H2_MAX: f64 = 0.1;

/// A prescribed boundary velocity `u_b(x, t)` (length/time).
pub trait VelocityProfile: Send + Sync {
    /// Point value at a boundary point (used for tangential components).
    fn velocity(&self, x: [f64; 3], t: f64) -> [f64; 3];
    /// Average of component `comp` over the axis-aligned face `[lo, hi]` (`lo[n] == hi[n]` in
    /// the normal direction): the normal flux per unit area. Default: 5 x 5 Gauss–Legendre.
    fn face_average(&self, comp: usize, lo: [f64; 3], hi: [f64; 3], t: f64) -> f64 {
        crate::analytic::quadrature::gauss_face_average(|x| self.velocity(x, t)[comp], lo, hi)
    }
}

/// A uniform velocity switched on over `ramp` (smooth `sin^2` ramp; 0 = at once).
pub struct UniformVelocity {
    pub value: [f64; 3],
    pub ramp: f64,
}

impl VelocityProfile for UniformVelocity {
    fn velocity(&self, _x: [f64; 3], t: f64) -> [f64; 3] {
        let s = ramp_factor(t, self.ramp);
        self.value.map(|v| v * s)
    }
    fn face_average(&self, comp: usize, _lo: [f64; 3], _hi: [f64; 3], t: f64) -> f64 {
        self.value[comp] * ramp_factor(t, self.ramp)
    }
}

/// `sin^2(pi t / (2 T))` for `t < T`, then 1.
pub fn ramp_factor(t: f64, ramp: f64) -> f64 {
    if ramp <= 0.0 || t >= ramp {
        1.0
    } else if t <= 0.0 {
        0.0
    } else {
        (0.5 * std::f64::consts::PI * t / ramp).sin().powi(2)
    }
}

/// Condition on one domain side.
#[derive(Clone)]
pub enum SideBc {
    /// No-slip, no-penetration wall.
    Wall,
    /// Prescribed velocity.
    Velocity(Arc<dyn VelocityProfile>),
    /// An open side with backflow stabilisation `beta`: zero traction
    /// `(-p I + 2 mu e(u)) n = beta rho min(u.n, 0) u` when `full`, the do-nothing condition
    /// `-p n + mu du/dn = beta rho min(u.n, 0) u` otherwise (docs/numerics.md, "Open sides").
    Traction {
        backflow: f64,
        full: bool,
    },
    Periodic,
}

impl std::fmt::Debug for SideBc {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SideBc::Wall => write!(f, "wall"),
            SideBc::Velocity(_) => write!(f, "velocity"),
            SideBc::Traction {
                backflow,
                full: true,
            } => write!(f, "traction(backflow={backflow})"),
            SideBc::Traction { backflow, .. } => write!(f, "open(backflow={backflow})"),
            SideBc::Periodic => write!(f, "periodic"),
        }
    }
}

/// Conditions on the six sides, indexed by [`Side::index`].
#[derive(Clone, Debug)]
pub struct FluidBc {
    pub sides: [SideBc; 6],
}

impl FluidBc {
    pub fn all_walls() -> Self {
        FluidBc {
            sides: std::array::from_fn(|_| SideBc::Wall),
        }
    }
    pub fn side(&self, s: Side) -> &SideBc {
        &self.sides[s.index()]
    }
    pub fn periodic(&self) -> [bool; 3] {
        [0, 1, 2].map(|d| matches!(self.sides[2 * d], SideBc::Periodic))
    }
    /// Homogeneous multigrid conditions of velocity component `comp`: on a traction side the
    /// normal component is extrapolated (zero second normal derivative), the tangential ones
    /// take a Neumann condition.
    pub fn velocity_kinds(&self, comp: usize) -> [BcKind; 6] {
        std::array::from_fn(|i| match &self.sides[i] {
            SideBc::Wall | SideBc::Velocity(_) => BcKind::Dirichlet,
            SideBc::Traction { .. } if i / 2 == comp => BcKind::Extrapolate,
            SideBc::Traction { .. } => BcKind::Neumann,
            SideBc::Periodic => BcKind::Periodic,
        })
    }
    /// Homogeneous multigrid conditions of the pressure increment.
    pub fn pressure_kinds(&self) -> [BcKind; 6] {
        self.sides.clone().map(|s| match s {
            SideBc::Wall | SideBc::Velocity(_) => BcKind::Neumann,
            SideBc::Traction { .. } => BcKind::Dirichlet,
            SideBc::Periodic => BcKind::Periodic,
        })
    }
    /// True when no side fixes the pressure level.
    pub fn pressure_singular(&self) -> bool {
        !self
            .sides
            .iter()
            .any(|s| matches!(s, SideBc::Traction { .. }))
    }
}

/// Mirror index of ghost `q` across `side` and its layer number `m` (0 = first ghost layer for
/// cells; 1 = first for nodes, whose plane 0 is the boundary).
#[inline]
fn mirror(q: i64, side: Side, node: bool, dom: &IBox) -> (i64, i64) {
    let (lo, hi) = (dom.lo[side.dir], dom.hi[side.dir]);
    match (side.high, node) {
        (false, false) => (2 * lo - 1 - q, lo - 1 - q),
        (true, false) => (2 * hi + 1 - q, q - hi - 1),
        (false, true) => (2 * lo - q, lo - q),
        (true, true) => (2 * hi - q, q - hi),
    }
}

/// `q` moved into `b` (ghost corners read the nearest stored value of another array).
#[inline]
fn clamp(q: bolus_amr::IntVect, b: &IBox) -> bolus_amr::IntVect {
    q.max(b.lo).min(b.hi)
}

/// The boundary plane index of a node-centred direction on `side`.
#[inline]
fn plane(side: Side, dom: &IBox) -> i64 {
    if side.high {
        dom.hi[side.dir]
    } else {
        dom.lo[side.dir]
    }
}

/// Set the boundary-plane values of component `comp` on wall and prescribed-velocity sides to
/// the face averages of the prescribed normal velocity at time `t`.
pub fn set_normal_planes(u: &mut LevelData, comp: usize, bc: &FluidBc, t: f64) {
    let c = Centring::Face(comp);
    let level = u.level.clone();
    let dom = level.domain(c);
    let g = &level.geom;
    for high in [false, true] {
        let side = Side { dir: comp, high };
        let prof = match bc.side(side) {
            SideBc::Wall => None,
            SideBc::Velocity(p) => Some(p.clone()),
            _ => continue,
        };
        let pl = plane(side, &dom);
        u.par_for_each(|_, owned, a| {
            for p in owned
                .iter()
                .filter(|r| r.lo[comp] <= pl && pl <= r.hi[comp])
                .flat_map(|r| r.with_plane(comp, pl).iter())
            {
                let v = match &prof {
                    None => 0.0,
                    Some(prof) => {
                        let x = g.position(p, c);
                        let mut lo = x;
                        let mut hi = x;
                        for d in (0..3).filter(|&d| d != comp) {
                            lo[d] = x[d] - 0.5 * g.dx[d];
                            hi[d] = x[d] + 0.5 * g.dx[d];
                        }
                        prof.face_average(comp, lo, hi, t)
                    }
                };
                let n = a.at(p);
                a.data_mut()[n] = v;
            }
        });
    }
}

/// What the tangential velocity faces beside a wall or prescribed-velocity side hold, which
/// decides their ghost (`docs/amr.md`, "Wall ghosts of the hierarchy fluid").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WallGhost {
    /// Point values at the face centres: the quadratic through the wall value `g` (at the
    /// face's tangential position) and the first two faces inside, `u(-1) = (8 g - 6 u0 + u1)/3`,
    /// `u(-2) = 8 g - 9 u0 + 2 u1`. It is the multigrid's homogeneous Dirichlet rule
    /// (`bolus_amr::mg::bc`), so the single-level fluid's implicit viscous solve uses it.
    Points,
    /// Face averages: the quadratic whose averages over the first two faces inside are `u0`,
    /// `u1` and whose wall value is `g`, averaged over the ghost faces:
    /// `u(-1) = 3 g - 5/2 u0 + 1/2 u1`, `u(-2) = 9 g - 21/2 u0 + 5/2 u1`, with `g` the wall value
    /// averaged along the face's other tangential direction (3-point Gauss). For face-averaged
    /// data the Laplacian's truncation error beside the side is then `O(h)`; the point rule
    /// leaves `O(1)` there (the averages differ from the point values by `h^2/24 u''`, which
    /// the rule weighs against `g` and divides by `h^2`). The hierarchy fluid (explicit
    /// viscosity) uses it.
    Averages,
}

/// Physical ghost fill of velocity component `comp` at time `t`; `all` is the whole velocity
/// (read for the traction conditions, whose ghost data come from the other components), and
/// `phi_corr = (phi, dt)` adds BCM's `dt d_tau phi` to tangential wall values.
pub struct VelocityGhosts<'a> {
    pub comp: usize,
    pub bc: &'a FluidBc,
    pub t: f64,
    pub nu: f64,
    pub others: [Option<&'a LevelData>; 3],
    pub phi_corr: Option<(&'a LevelData, f64)>,
    /// The tangential ghost rule on wall and prescribed-velocity sides.
    pub wall: WallGhost,
}

impl BoundaryFill for VelocityGhosts<'_> {
    fn fill(&self, p: usize, a: &mut FArray, region: &IBox, side: Side, g: &Geometry) {
        let d = self.comp;
        let n = side.dir;
        let c = Centring::Face(d);
        let dom = g.domain.convert(c);
        let node = n == d;
        let s = side.sign();
        let r = region.intersect(a.gbox());
        match self.bc.side(side) {
            SideBc::Periodic => {}
            SideBc::Wall | SideBc::Velocity(_) => {
                let prof = match self.bc.side(side) {
                    SideBc::Velocity(pr) => Some(pr),
                    _ => None,
                };
                for q in r.iter() {
                    let (mi, _) = mirror(q[n], side, node, &dom);
                    let mq = q.with(n, mi);
                    let gval = if node {
                        let pl = q.with(n, plane(side, &dom));
                        a.get(pl[0], pl[1], pl[2])
                    } else {
                        let mut xb = g.position(q, c);
                        xb[n] = if side.high {
                            g.prob_hi()[n]
                        } else {
                            g.prob_lo[n]
                        };
                        let mut v = prof.map_or(0.0, |pr| match self.wall {
                            WallGhost::Points => pr.velocity(xb, self.t)[d],
                            WallGhost::Averages => {
                                let e = 3 - n - d;
                                let a = 0.5 * g.dx[e] * 0.6f64.sqrt();
                                [(-a, 5.0), (0.0, 8.0), (a, 5.0)]
                                    .iter()
                                    .map(|&(o, w)| {
                                        let mut x = xb;
                                        x[e] += o;
                                        w * pr.velocity(x, self.t)[d]
                                    })
                                    .sum::<f64>()
                                    / 18.0
                            }
                        });
                        if let Some((phi, dt)) = self.phi_corr {
                            v += dt * tangential_phi_gradient(phi.patch(p), q, d, side, g);
                        }
                        v
                    };
                    let val = if node {
                        2.0 * gval - a.get(mq[0], mq[1], mq[2])
                    } else {
                        // the quadratic through the wall value and the first two faces inside
                        let (_, m) = mirror(q[n], side, false, &dom);
                        let inward = if side.high { -1 } else { 1 };
                        let f0 = q.with(n, if side.high { dom.hi[n] } else { dom.lo[n] });
                        let f1 = q.with(n, f0[n] + inward);
                        let (u0, u1) = (a.get(f0[0], f0[1], f0[2]), a.get(f1[0], f1[1], f1[2]));
                        match (self.wall, m == 0) {
                            (WallGhost::Points, true) => (8.0 * gval - 6.0 * u0 + u1) / 3.0,
                            (WallGhost::Points, false) => 8.0 * gval - 9.0 * u0 + 2.0 * u1,
                            (WallGhost::Averages, true) => 3.0 * gval - 2.5 * u0 + 0.5 * u1,
                            (WallGhost::Averages, false) => 9.0 * gval - 10.5 * u0 + 2.5 * u1,
                        }
                    };
                    a.set(q[0], q[1], q[2], val);
                }
            }
            SideBc::Traction { backflow, full } => {
                let h = g.dx[n];
                for q in r.iter() {
                    let (mi, m) = mirror(q[n], side, node, &dom);
                    let mq = q.with(n, mi);
                    let val = if node {
                        // zero second normal derivative (implicit in u_n, no lagged coupling)
                        let pl = q.with(n, plane(side, &dom));
                        let inner = pl.with(n, pl[n] - side.outward()[n]);
                        let (u0, u1) = (
                            a.get(pl[0], pl[1], pl[2]),
                            a.get(inner[0], inner[1], inner[2]),
                        );
                        u0 + m as f64 * (u0 - u1)
                    } else {
                        // outward derivative of the tangential component at the face plane
                        let un = self.others[n].expect("normal component").patch(p);
                        let pl = q.with(n, plane(side, &g.domain.convert(Centring::Face(n))));
                        let mut inner = *un.gbox();
                        inner.lo[d] += 1;
                        let pl = clamp(pl, &inner);
                        let b = pl - bolus_amr::IntVect::unit(d);
                        let (a0, a1) = (un.get(pl[0], pl[1], pl[2]), un.get(b[0], b[1], b[2]));
                        let unu = s * 0.5 * (a0 + a1);
                        let dtau_unu = s * (a0 - a1) / g.dx[d];
                        let first = q.with(n, if side.high { dom.hi[n] } else { dom.lo[n] });
                        let ut = a.get(first[0], first[1], first[2]);
                        // zero traction: d u_t/dn = -d u_n/d tau; do-nothing: d u_t/dn = 0
                        let cross = if *full { -dtau_unu } else { 0.0 };
                        let gnu = cross + backflow * unu.min(0.0) * ut / self.nu;
                        a.get(mq[0], mq[1], mq[2]) + (2 * m + 1) as f64 * h * gnu
                    };
                    a.set(q[0], q[1], q[2], val);
                }
            }
        }
    }
}

impl VelocityGhosts<'_> {
    /// `sum_{t != n} d u_t / d t` at the boundary-plane point `pl` (a face of direction `n`),
    /// with each `u_t` extrapolated linearly to the plane from the two cells inside.
    fn tangential_divergence(
        &self,
        p: usize,
        pl: bolus_amr::IntVect,
        n: usize,
        side: Side,
        g: &Geometry,
    ) -> f64 {
        // cell indices inside along n
        let (c0, c1) = if side.high {
            (pl[n] - 1, pl[n] - 2)
        } else {
            (pl[n], pl[n] + 1)
        };
        let mut div = 0.0;
        for t in (0..3).filter(|&t| t != n) {
            let ut = self.others[t].expect("tangential component").patch(p);
            let at = |ci: i64, off: i64| {
                let mut q = pl.with(n, ci);
                q[t] += off;
                ut.get(q[0], q[1], q[2])
            };
            let hi = 1.5 * at(c0, 1) - 0.5 * at(c1, 1);
            let lo = 1.5 * at(c0, 0) - 0.5 * at(c1, 0);
            div += (hi - lo) / g.dx[t];
        }
        div
    }
}

/// `d phi / d x_d` at the wall point of tangential ghost `q` (face of direction `d`), from the
/// first two cell rows inside `side`, extrapolated linearly to the wall.
fn tangential_phi_gradient(
    phi: &FArray,
    q: bolus_amr::IntVect,
    d: usize,
    side: Side,
    g: &Geometry,
) -> f64 {
    let n = side.dir;
    let dom = g.domain;
    let (r0, r1) = if side.high {
        (dom.hi[n], dom.hi[n] - 1)
    } else {
        (dom.lo[n], dom.lo[n] + 1)
    };
    let mut inner = *phi.gbox();
    inner.lo[d] += 1;
    let grad = |row: i64| {
        let a = clamp(q.with(n, row), &inner);
        let b = a - bolus_amr::IntVect::unit(d);
        (phi.get(a[0], a[1], a[2]) - phi.get(b[0], b[1], b[2])) / g.dx[d]
    };
    1.5 * grad(r0) - 0.5 * grad(r1)
}

/// Physical ghost fill of the kinematic pressure: even reflection on walls and velocity sides;
/// on traction sides odd reflection about `pi_b = 2 nu du_n/dn - beta min(u_nu, 0) u_nu`
/// (`nu du_n/dn` on a do-nothing side).
pub struct PressureGhosts<'a> {
    pub bc: &'a FluidBc,
    pub nu: f64,
    pub u: &'a [LevelData; 3],
}

impl BoundaryFill for PressureGhosts<'_> {
    fn fill(&self, p: usize, a: &mut FArray, region: &IBox, side: Side, g: &Geometry) {
        let n = side.dir;
        let dom = g.domain;
        let r = region.intersect(a.gbox());
        match self.bc.side(side) {
            SideBc::Periodic => {}
            SideBc::Wall | SideBc::Velocity(_) => {
                for q in r.iter() {
                    let (mi, _) = mirror(q[n], side, false, &dom);
                    let mq = q.with(n, mi);
                    let v = a.get(mq[0], mq[1], mq[2]);
                    a.set(q[0], q[1], q[2], v);
                }
            }
            SideBc::Traction { backflow, full } => {
                let fdom = dom.convert(Centring::Face(n));
                // the normal viscous stress: 2 nu du_n/dn (zero traction), nu du_n/dn (do-nothing)
                let stress = if *full { 2.0 } else { 1.0 } * self.nu;
                let vg = VelocityGhosts {
                    comp: n,
                    bc: self.bc,
                    t: 0.0,
                    nu: self.nu,
                    others: [Some(&self.u[0]), Some(&self.u[1]), Some(&self.u[2])],
                    phi_corr: None,
                    wall: WallGhost::Points,
                };
                let un = self.u[n].patch(p);
                for q in r.iter() {
                    let (mi, _) = mirror(q[n], side, false, &dom);
                    let pl = q.with(n, plane(side, &fdom));
                    let dudn = -vg.tangential_divergence(p, pl, n, side, g);
                    let unu = side.sign() * un.get(pl[0], pl[1], pl[2]);
                    let pib = stress * dudn - backflow * unu.min(0.0) * unu;
                    let mq = q.with(n, mi);
                    let v = 2.0 * pib - a.get(mq[0], mq[1], mq[2]);
                    a.set(q[0], q[1], q[2], v);
                }
            }
        }
    }
}

/// Physical ghosts of the three velocity components of one level at time `t` (each component's
/// traction ghosts read the others); `phi_corr = (phi, dt)` adds the BCM tangential correction;
/// `wall` the tangential rule on wall and prescribed-velocity sides.
pub fn fill_velocity_boundary(
    u: &mut [LevelData; 3],
    bc: &FluidBc,
    nu: f64,
    t: f64,
    phi_corr: Option<(&LevelData, f64)>,
    wall: WallGhost,
) {
    for d in 0..3 {
        let (before, rest) = u.split_at_mut(d);
        let (ud, after) = rest.split_first_mut().expect("three components");
        let mut others: [Option<&LevelData>; 3] = [None, None, None];
        for (e, v) in before.iter().enumerate() {
            others[e] = Some(v);
        }
        for (e, v) in after.iter().enumerate() {
            others[d + 1 + e] = Some(v);
        }
        ud.fill_boundary(&VelocityGhosts {
            comp: d,
            bc,
            t,
            nu,
            others,
            phi_corr,
            wall,
        });
    }
}

/// Every owned face of `u` set to the average of `prof`'s normal component over the face at
/// time `t`: the flux per area, so a divergence-free profile is discretely divergence-free.
pub fn set_face_averages(u: &mut [LevelData; 3], prof: &dyn VelocityProfile, t: f64) {
    let g = u[0].level.geom.clone();
    for (d, ud) in u.iter_mut().enumerate() {
        let c = Centring::Face(d);
        ud.par_for_each(|_, owned, a| {
            for p in owned.iter().flat_map(IBox::iter) {
                let x = g.position(p, c);
                let (mut lo, mut hi) = (x, x);
                for e in (0..3).filter(|&e| e != d) {
                    lo[e] -= 0.5 * g.dx[e];
                    hi[e] += 0.5 * g.dx[e];
                }
                let n = a.at(p);
                a.data_mut()[n] = prof.face_average(d, lo, hi, t);
            }
        });
    }
}
