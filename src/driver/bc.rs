//! The config's boundary conditions as the fluid solver's [`FluidBc`], and the initial velocity.

use crate::fluid::profile::paraboloid_average;
use crate::fluid::{FluidBc, Schedule, SideBc, VelocityProfile};
use crate::io::config::{tangential_axes, Config, FaceBc, VelocitySpec};
use std::collections::HashMap;
use std::sync::{Arc, RwLock};

/// The prescribed velocity of one config face, [`Config::face_velocity`] including its time
/// factor.
///
/// Every velocity the config can describe is a fixed spatial pattern
/// ([`Config::face_pattern`]) times the schedule's factor `f(t)`, so the duct pattern is cached
/// per point and per face: its series costs ~1000 terms per evaluation and the ghost fills ask
/// for the same boundary points every step. Face averages: a uniform value is its own
/// average; a duct profile uses the 5 x 5 Gauss–Legendre rule; a paraboloid is integrated
/// exactly over the face cell's intersection with its disk
/// ([`crate::fluid::profile::paraboloid_integral`]).
pub struct FaceVelocity {
    cfg: Arc<Config>,
    face: usize,
    schedule: Schedule,
    uniform: Option<[f64; 3]>,
    points: RwLock<HashMap<[u64; 3], [f64; 3]>>,
    averages: RwLock<HashMap<(usize, [u64; 6]), f64>>,
}

fn bits<const N: usize>(x: [f64; N]) -> [u64; N] {
    x.map(f64::to_bits)
}

impl FaceVelocity {
    /// The profile of `face` (index `2 * dir + high`), which must be a velocity face of `cfg`.
    pub fn new(cfg: Arc<Config>, face: usize) -> Self {
        let FaceBc::Velocity { value, schedule } = &cfg.boundary[face] else {
            panic!("face {face} is not a velocity face");
        };
        let uniform = match value {
            VelocitySpec::Uniform(u) => Some(*u),
            _ => None,
        };
        FaceVelocity {
            schedule: *schedule,
            uniform,
            face,
            cfg,
            points: RwLock::default(),
            averages: RwLock::default(),
        }
    }

    /// The time factor `f(t)` of the face's schedule (1 without one).
    pub fn factor(&self, t: f64) -> f64 {
        self.schedule.factor(t)
    }

    fn spec(&self) -> &VelocitySpec {
        match &self.cfg.boundary[self.face] {
            FaceBc::Velocity { value, .. } => value,
            _ => unreachable!("checked in new"),
        }
    }

    /// The config's velocity pattern at `x` (time factor 1; duct values cached).
    fn pattern(&self, x: [f64; 3]) -> [f64; 3] {
        if let Some(u) = self.uniform {
            return u;
        }
        if !matches!(self.spec(), VelocitySpec::Duct { .. }) {
            return self
                .cfg
                .face_pattern(self.face, x)
                .expect("a velocity face");
        }
        let key = bits(x);
        if let Some(v) = self.points.read().expect("cache lock").get(&key) {
            return *v;
        }
        let v = self
            .cfg
            .face_pattern(self.face, x)
            .expect("a velocity face");
        self.points.write().expect("cache lock").insert(key, v);
        v
    }
}

impl VelocityProfile for FaceVelocity {
    fn velocity(&self, x: [f64; 3], t: f64) -> [f64; 3] {
        let s = self.factor(t);
        self.pattern(x).map(|v| v * s)
    }
    fn face_average(&self, comp: usize, lo: [f64; 3], hi: [f64; 3], t: f64) -> f64 {
        let s = self.factor(t);
        if let Some(u) = self.uniform {
            return u[comp] * s;
        }
        let d = self.face / 2;
        if let VelocitySpec::Paraboloid {
            peak,
            radius,
            center,
        } = self.spec()
        {
            if comp != d {
                return 0.0;
            }
            let [t1, t2] = tangential_axes(d);
            let inward = if self.face % 2 == 0 { 1.0 } else { -1.0 };
            let a = [lo[t1] - center[0], lo[t2] - center[1]];
            let b = [hi[t1] - center[0], hi[t2] - center[1]];
            return inward * peak * s * paraboloid_average(a, b, *radius);
        }
        let key = (comp, bits([lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]]));
        if let Some(v) = self.averages.read().expect("cache lock").get(&key) {
            return v * s;
        }
        let v = crate::analytic::quadrature::gauss_face_average(|x| self.pattern(x)[comp], lo, hi);
        self.averages.write().expect("cache lock").insert(key, v);
        v * s
    }
}

/// The fluid solver's boundary conditions for `cfg`; velocity faces become [`FaceVelocity`].
pub fn fluid_bc(cfg: &Arc<Config>) -> FluidBc {
    FluidBc {
        sides: std::array::from_fn(|face| match &cfg.boundary[face] {
            FaceBc::Wall => SideBc::Wall,
            FaceBc::Periodic => SideBc::Periodic,
            FaceBc::Traction { backflow, full } => SideBc::Traction {
                backflow: *backflow,
                full: *full,
            },
            FaceBc::Velocity { .. } => {
                SideBc::Velocity(Arc::new(FaceVelocity::new(cfg.clone(), face)))
            }
        }),
    }
}

/// The initial velocity: a duct-profile inflow face's profile extruded along its normal
/// through the whole domain (at `t = 0`, so a ramped inflow starts from rest), else rest.
pub enum Initial {
    Rest,
    /// The profile of `bc.sides[face]` with the normal coordinate moved onto the face.
    Extruded {
        face: usize,
        plane: f64,
        profile: Arc<dyn VelocityProfile>,
    },
}

impl Initial {
    /// The initial condition of `cfg` with boundary conditions `bc` (from [`fluid_bc`]).
    ///
    /// Extrusion is chosen only when it is a divergence-free field compatible with every
    /// boundary: the first duct-profile face whose opposite face is traction or velocity and
    /// whose four side faces are walls (the profile vanishes on the face's edges).
    pub fn of(cfg: &Config, bc: &FluidBc) -> Initial {
        for face in 0..6 {
            let FaceBc::Velocity {
                value: VelocitySpec::Duct { .. },
                ..
            } = cfg.boundary[face]
            else {
                continue;
            };
            let d = face / 2;
            let opposite = &cfg.boundary[face ^ 1];
            let open = matches!(opposite, FaceBc::Traction { .. } | FaceBc::Velocity { .. });
            let walls = (0..6)
                .filter(|f| f / 2 != d)
                .all(|f| cfg.boundary[f] == FaceBc::Wall);
            if !(open && walls) {
                continue;
            }
            let SideBc::Velocity(profile) = &bc.sides[face] else {
                continue;
            };
            let plane = if face % 2 == 0 {
                cfg.domain.lo[d]
            } else {
                cfg.domain.hi[d]
            };
            return Initial::Extruded {
                face,
                plane,
                profile: profile.clone(),
            };
        }
        Initial::Rest
    }

    /// One line for the log.
    pub fn describe(&self) -> String {
        match self {
            Initial::Rest => "rest".into(),
            Initial::Extruded { face, .. } => format!(
                "the {} inflow profile extruded along the domain",
                crate::io::config::FACE_NAMES[*face]
            ),
        }
    }
}

impl VelocityProfile for Initial {
    fn velocity(&self, x: [f64; 3], t: f64) -> [f64; 3] {
        match self {
            Initial::Rest => [0.0; 3],
            Initial::Extruded {
                face,
                plane,
                profile,
            } => {
                let mut x = x;
                x[face / 2] = *plane;
                profile.velocity(x, t)
            }
        }
    }
    fn face_average(&self, comp: usize, lo: [f64; 3], hi: [f64; 3], t: f64) -> f64 {
        match self {
            Initial::Rest => 0.0,
            Initial::Extruded {
                face,
                plane,
                profile,
            } => {
                let d = face / 2;
                if comp != d {
                    // the duct profile is normal to its face
                    return 0.0;
                }
                let (mut lo, mut hi) = (lo, hi);
                lo[d] = *plane;
                hi[d] = *plane;
                profile.face_average(comp, lo, hi, t)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn duct(overrides: &[&str]) -> Arc<Config> {
        let text =
            std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/configs/duct.toml"))
                .unwrap();
        let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        Arc::new(Config::from_str(&text, "duct.toml", &o).unwrap())
    }

    #[test]
    fn face_velocity_is_the_configs_including_the_ramp() {
        let cfg = duct(&["boundary.x_lo.ramp=0.5"]);
        let fv = FaceVelocity::new(cfg.clone(), 0);
        for &t in &[0.0, 0.1, 0.25, 0.5, 2.0] {
            for &x in &[[0.0, 0.1, -0.2], [0.0, 0.0, 0.0], [0.0, 0.49, 0.3]] {
                let want = cfg.face_velocity(0, x, t).unwrap();
                // twice: computed, then cached
                for _ in 0..2 {
                    let got = fv.velocity(x, t);
                    for d in 0..3 {
                        assert!((got[d] - want[d]).abs() <= 1e-15 * (1.0 + want[d].abs()));
                    }
                }
            }
        }
        // the face average over the whole inlet is the mean, 1
        let avg = fv.face_average(0, [0.0, -0.5, -0.5], [0.0, 0.5, 0.5], 1.0);
        assert!((avg - 1.0).abs() < 1e-3, "{avg}");
    }

    /// The paraboloid inflow through the top face, as the solver's boundary plane holds it
    /// after `setup`: the face values summed over the plane times the face area is the exact
    /// flux `u0 f(t) pi R^2 / 2`, although the disk's edge cuts many face cells.
    #[test]
    fn paraboloid_boundary_plane_carries_the_exact_flux() {
        let text =
            std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/configs/cavity.toml"))
                .unwrap();
        let (u0, r, tau) = (3.0, 0.3, 0.4);
        let face = format!(
            "boundary.z_hi={{ kind = \"velocity\", profile = \"paraboloid\", peak = {u0}, \
             radius = {r}, center = [0.47, 0.52], schedule = \"cosine_decay\", duration = {tau} }}"
        );
        let o: Vec<String> = [
            face.as_str(),
            "boundary.z_lo=\"traction\"",
            "time.dt=0.005",
            "domain.cells=[24,20,16]",
            "domain.max_box_size=8",
        ]
        .map(String::from)
        .to_vec();
        let cfg = Config::from_str(&text, "cavity.toml", &o).unwrap();
        let (mut ns, _) = crate::driver::setup(&cfg).unwrap();
        let g = ns.hier.levels[0].geom.clone();
        let exact =
            |t: f64| u0 * Schedule::CosineDecay(tau).factor(t) * std::f64::consts::PI * r * r / 2.0;
        for t in [0.0, 0.1, 0.3] {
            crate::fluid::bc::set_normal_planes(&mut ns.u[0][2], 2, &ns.bc, t);
            let top = g.domain.hi[2] + 1;
            let mut sum = 0.0;
            let uz = &ns.u[0][2];
            for p in 0..uz.num_patches() {
                let a = uz.patch(p);
                let v = *a.valid();
                if v.hi[2] != top {
                    continue;
                }
                for i in v.lo[0]..=v.hi[0] {
                    for j in v.lo[1]..=v.hi[1] {
                        sum += a.get(i, j, top);
                    }
                }
            }
            // flux into the domain through z_hi is -u_z
            let flux = -sum * g.dx[0] * g.dx[1];
            let want = exact(t);
            assert!(
                (flux - want).abs() <= 1e-12 * want,
                "t = {t}: flux {flux} vs {want}"
            );
        }
        // and the total over the face of FaceVelocity's averages, on a finer face
        let fv = FaceVelocity::new(Arc::new(cfg), 5);
        let n = 64;
        let h = 1.0 / n as f64;
        let mut q = 0.0;
        for i in 0..n {
            for j in 0..n {
                let lo = [i as f64 * h, j as f64 * h, 1.0];
                let hi = [lo[0] + h, lo[1] + h, 1.0];
                q -= fv.face_average(2, lo, hi, 0.2) * h * h;
                assert_eq!(fv.face_average(0, lo, hi, 0.2), 0.0);
            }
        }
        assert!((q - exact(0.2)).abs() <= 1e-12 * exact(0.2), "{q}");
    }

    #[test]
    fn a_duct_inflow_starts_extruded_and_discretely_divergence_free() {
        let cfg = duct(&["domain.cells=[16,8,8]", "domain.max_box_size=8"]);
        let bc = fluid_bc(&cfg);
        let init = Initial::of(&cfg, &bc);
        assert!(matches!(init, Initial::Extruded { face: 0, .. }));
        let mut ns = crate::fluid::NavierStokes::on_level(cfg.level(), bc, Default::default());
        ns.set_velocity(&init, 0.0);
        assert!(ns.u[0][0].max_abs() > 1.5);
        assert_eq!(ns.u[0][1].max_abs(), 0.0);
        assert!(ns.max_rel_div() < 1e-14, "{}", ns.max_rel_div());
        // a ramped inflow starts from rest; so does a duct whose sides are not all walls
        let ramped = duct(&["boundary.x_lo.ramp=1"]);
        let init = Initial::of(&ramped, &fluid_bc(&ramped));
        assert_eq!(
            init.face_average(0, [1.0, 0.0, 0.0], [1.0, 0.1, 0.1], 0.0),
            0.0
        );
        let open = duct(&["boundary.y_lo=\"periodic\"", "boundary.y_hi=\"periodic\""]);
        assert!(matches!(
            Initial::of(&open, &fluid_bc(&open)),
            Initial::Rest
        ));
    }
}
