//! The run config: one TOML file per run, validated before any work.
//!
//! Two layers: the raw layer is the TOML table as given (after `--set` overrides, see
//! [`overrides`]), read by a schema walker that reports every unknown key, missing key, wrong
//! type, wrong unit and out-of-range value with its dotted key; the resolved layer is
//! [`Config`], plain `f64`s in the run's [`UnitSystem`]. The schema with default units and
//! ranges is documented in `docs/config.md`.

mod amr_schema;
mod checkpoint_schema;
mod esophagus_schema;
pub mod overrides;
mod reader;
mod schema;
mod structure_schema;

use crate::fluid::profile::paraboloid;
pub use crate::fluid::Schedule;
use crate::ib::Kernel;
use crate::io::units::UnitSystem;
use crate::model::{TubeSpec, TubeStructureOptions};
pub use amr_schema::{AmrSection, FixedBox, InteractionLevel, EXPLICIT_VISCOUS_MAX};
use bolus_amr::{Geometry, PatchLevel};
pub use checkpoint_schema::{CheckpointEvery, CheckpointFormat, CheckpointSection};
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The built-in default run, the esophagus demo (`configs/esophagus-demo.toml`), used by
/// `bolus run` without a config and judged by `bolus verify esophagus`.
pub const DEFAULT_CONFIG_TOML: &str = include_str!("../../../configs/esophagus-demo.toml");
/// The origin name of [`DEFAULT_CONFIG_TOML`] in messages.
pub const DEFAULT_CONFIG_ORIGIN: &str = "configs/esophagus-demo.toml (built in)";

/// Face names in [`Config::boundary`] order: index `2 * dir + high`.
pub const FACE_NAMES: [&str; 6] = ["x_lo", "x_hi", "y_lo", "y_hi", "z_lo", "z_hi"];

/// Number of f64 fields per cell the fluid solver holds on a level, for the memory estimate:
/// 3 velocity + 2 x 3 convection histories (Adams-Bashforth) + 3 momentum right-hand side +
/// pressure, pressure increment and divergence (15, `NavierStokes`), 4 multigrid hierarchies
/// of 3 arrays each over all their levels (about 14), and the copy of the velocity kept
/// during the first step (3). `bolus bench` measures 368 bytes/cell for 128^3 in 32^3 patches
/// (docs/performance.md); this estimate gives 334 there (exchange buffers not counted).
pub const FLUID_FIELDS_PER_CELL: usize = 32;
/// Ghost width of every fluid field, in cells, assumed by [`estimated_bytes`].
pub const GHOST_WIDTH: i64 = 2;

/// Memory of the fluid fields on `level`, bytes: sum over patches of
/// [`FLUID_FIELDS_PER_CELL`] x 8 x (patch cells grown by [`GHOST_WIDTH`] on every side).
/// Face-centred fields are counted as cell-centred (one point per cell), so this is a lower
/// bound by about 3/n for patches of n cells a side.
pub fn estimated_bytes(level: &PatchLevel) -> u64 {
    level
        .boxes()
        .iter()
        .map(|b| b.grow(GHOST_WIDTH).num_pts() as u64 * FLUID_FIELDS_PER_CELL as u64 * 8)
        .sum()
}

/// One problem with one key.
#[derive(Clone, Debug, PartialEq)]
pub struct KeyError {
    /// Dotted key, e.g. `fluid.viscosity` or `domain.cells[2]`.
    pub key: String,
    /// The value given, in TOML spelling (`None` when the key is missing).
    pub value: Option<String>,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl fmt::Display for KeyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.value {
            Some(v) => write!(f, "{} = {}: {}", self.key, v, self.message),
            None => write!(f, "{}: {}", self.key, self.message),
        }
    }
}

/// Why a config was rejected.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("cannot read config {}: {source}", .path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The text is not valid TOML (the message carries line and column).
    #[error("{origin}: {message}")]
    Syntax { origin: String, message: String },
    /// A `--set` argument is malformed.
    #[error("--set {text}: {message}")]
    Override { text: String, message: String },
    /// The TOML is valid but breaks the schema; every problem found is listed.
    #[error("{}", invalid_message(.origin, .errors))]
    Invalid {
        origin: String,
        errors: Vec<KeyError>,
    },
}

fn invalid_message(origin: &str, errors: &[KeyError]) -> String {
    match errors {
        [one] => format!("{origin}: {one}"),
        many => {
            let lines: Vec<String> = many.iter().map(|e| format!("  {e}")).collect();
            format!("{origin}: {} errors:\n{}", many.len(), lines.join("\n"))
        }
    }
}

impl ConfigError {
    /// The per-key problems (empty for I/O, syntax and override errors).
    pub fn key_errors(&self) -> &[KeyError] {
        match self {
            ConfigError::Invalid { errors, .. } => errors,
            _ => &[],
        }
    }
}

/// `[run]`
#[derive(Clone, Debug, PartialEq)]
pub struct RunSection {
    /// Run name: letters, digits, `_`, `-`, `.`; names the default output directory.
    pub name: String,
    /// The system every resolved value is in.
    pub units: UnitSystem,
    /// Free text, optional.
    pub description: Option<String>,
}

/// `[domain]`: the level-0 grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Domain {
    /// Low corner, length units.
    pub lo: [f64; 3],
    /// High corner, length units; `hi > lo` per direction.
    pub hi: [f64; 3],
    /// Level-0 cells per direction (>= 4).
    pub cells: [i64; 3],
    /// Largest patch per direction, cells.
    pub max_box_size: [i64; 3],
    /// Patch boundaries fall on multiples of this (a power of two).
    pub blocking_factor: i64,
}

/// `[fluid]`
#[derive(Clone, Debug, PartialEq)]
pub struct Fluid {
    /// Mass density rho (> 0).
    pub density: f64,
    /// Dynamic viscosity mu (> 0).
    pub viscosity: f64,
}

/// `[time]`
#[derive(Clone, Debug, PartialEq)]
pub struct Time {
    /// Simulated end time (> 0).
    pub t_end: f64,
    /// Fixed time step when given (> 0).
    pub dt: Option<f64>,
    /// Target CFL number in (0, 1]; sets dt with `velocity_scale` when `dt` is absent.
    pub cfl: f64,
    /// Expected maximum speed (> 0); required when `dt` is absent.
    pub velocity_scale: Option<f64>,
}

/// A prescribed velocity on a face.
#[derive(Clone, Debug, PartialEq)]
pub enum VelocitySpec {
    /// The same velocity vector (x, y, z components in the domain's axes) on the whole face.
    Uniform([f64; 3]),
    /// Fully developed flow of a rectangular duct spanning the face: normal velocity only,
    /// zero on the face's edges, with mean `mean` (positive into the domain).
    Duct { mean: f64 },
    /// Normal velocity into the domain `peak (1 - rho^2 / radius^2)` for `rho <= radius`, 0
    /// outside, tangential velocity 0; `rho` is the distance from `center` in the face plane,
    /// `center` given in the face's two tangential coordinates in increasing axis order
    /// (`[y, z]` on an x face, `[x, z]` on a y face, `[x, y]` on a z face). Flux
    /// `peak pi radius^2 / 2` when the disk lies inside the face.
    Paraboloid {
        peak: f64,
        radius: f64,
        center: [f64; 2],
    },
}

/// The two tangential directions of a face normal to `d`, in increasing order (the order of
/// [`VelocitySpec::Paraboloid`]'s `center`).
pub fn tangential_axes(d: usize) -> [usize; 2] {
    match d {
        0 => [1, 2],
        1 => [0, 2],
        _ => [0, 1],
    }
}

/// The boundary condition of one face of the domain.
#[derive(Clone, Debug, PartialEq)]
pub enum FaceBc {
    /// No-slip, no-penetration wall at rest.
    Wall,
    /// Open face: zero traction (`full`, `"traction"`) or the do-nothing condition
    /// `-p n + mu du/dn = 0` (`"open"`); `backflow` is the stabilisation coefficient
    /// beta >= 0 of the `-beta rho min(u.n, 0) u` inflow term.
    Traction { backflow: f64, full: bool },
    /// Periodic (set on both faces of a direction).
    Periodic,
    /// Prescribed velocity: the pattern `value` times the time factor `schedule.factor(t)`
    /// (`ramp = T` is [`Schedule::Ramp`], `schedule = "cosine_decay"` with `duration = tau`
    /// is [`Schedule::CosineDecay`]).
    Velocity {
        value: VelocitySpec,
        schedule: Schedule,
    },
}

impl FaceBc {
    /// `wall`, `traction`, `open`, `periodic` or `velocity`.
    pub fn kind_name(&self) -> &'static str {
        match self {
            FaceBc::Wall => "wall",
            FaceBc::Traction { full: true, .. } => "traction",
            FaceBc::Traction { .. } => "open",
            FaceBc::Periodic => "periodic",
            FaceBc::Velocity { .. } => "velocity",
        }
    }
}

/// `[output]`
#[derive(Clone, Debug, PartialEq)]
pub struct Output {
    /// Output directory (relative paths are relative to the working directory).
    pub dir: PathBuf,
    /// Steps between outputs; 0 writes only the last step.
    pub every: u64,
    /// Whether a run ends by making its plots (`bolus plot`, docs/plots.md).
    pub plots: bool,
    /// Distance between the simulated manometry's sensors along the axis (length; an
    /// esophagus run's `manometry.csv`, docs/manometry.md).
    pub manometry_spacing: f64,
    /// Time between manometry samples (time).
    pub manometry_interval: f64,
    /// The time series file (`OUTDIR/series.h5`, docs/output.md, "Time series").
    pub series: SeriesFormat,
}

/// `[output] series`: whether a run also writes its history, profiles and manometry as one
/// HDF5 file (docs/output.md, "Time series (`series.h5`)").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SeriesFormat {
    /// No series file (the CSV files only).
    #[default]
    None,
    /// `OUTDIR/series.h5` (builds with the cargo feature `hdf5` only).
    Hdf5,
}

/// `[solver] viscous`: how a hierarchy advances the viscous term (docs/amr.md, "Time step on
/// the hierarchy").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ViscousChoice {
    /// Explicit within the margin `nu dt sum_d 2 / h_d^2 <= EXPLICIT_VISCOUS_MAX`,
    /// Crank–Nicolson beyond it; a single level is always Crank–Nicolson.
    #[default]
    Auto,
    /// Crank–Nicolson on every level (ratios of at most 2).
    CrankNicolson,
    /// Explicit (Adams–Bashforth) on every level: hierarchies only, stable to 1/2.
    Explicit,
}

impl ViscousChoice {
    /// The config's name of the choice.
    pub fn name(self) -> &'static str {
        match self {
            ViscousChoice::Auto => "auto",
            ViscousChoice::CrankNicolson => "crank-nicolson",
            ViscousChoice::Explicit => "explicit",
        }
    }
    /// The choice of a config name.
    pub fn from_name(s: &str) -> Option<Self> {
        [
            ViscousChoice::Auto,
            ViscousChoice::CrankNicolson,
            ViscousChoice::Explicit,
        ]
        .into_iter()
        .find(|c| c.name() == s)
    }
}

/// `[solver]`: the multigrid settings and the viscous scheme.
#[derive(Clone, Debug, PartialEq)]
pub struct Solver {
    /// Stop when the residual norm falls below this times the initial one.
    pub tolerance: f64,
    /// Maximum V-cycles per solve.
    pub max_cycles: usize,
    /// Red-black Gauss-Seidel sweeps before restriction.
    pub pre: usize,
    /// Red-black Gauss-Seidel sweeps after prolongation.
    pub post: usize,
    /// The viscous scheme of a hierarchy.
    pub viscous: ViscousChoice,
}

/// Where [`Config::dt`] comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DtSource {
    /// `time.dt`.
    Config,
    /// `time.cfl * min(dx) / time.velocity_scale`.
    Cfl,
    /// The explicit-IB stiffness rule `0.2 h_min sqrt(rho / S_max)` of the structure
    /// ([`crate::ib::stiffness_dt`]; docs/ib.md, "Time integration").
    Stiffness,
}

/// `[structure] kind = "tube"`: a generated fiber tube (docs/tube.md) placed in the domain.
#[derive(Clone, Debug, PartialEq)]
pub struct TubeConfig {
    /// The generator's input (reference tube about the z axis, `0 <= z <= length`).
    pub spec: TubeSpec,
    /// Spring law, radial tension-only flag and target tether parameters.
    pub options: TubeStructureOptions,
    /// Position of the tube's axis in the x-y plane (length units).
    pub center: [f64; 2],
    /// z of the tube's first cross-section (length units); the reference tube is shifted by
    /// `[center[0], center[1], z0]`.
    pub z0: f64,
}

/// `[structure] kind = "esophagus"`: the paper's esophagus (docs/esophagus.md).
#[derive(Clone, Debug, PartialEq)]
pub struct EsophagusConfig {
    /// The paper's case whose defaults the keys override (1, 2 or 3).
    pub case: u8,
    /// The generator's input in the run's units (tube about the z axis, bottom end at 0).
    pub spec: crate::model::esophagus::EsophagusSpec,
    /// Spring law, radial tension-only flag, the top end's tethers.
    pub options: crate::model::esophagus::EsophagusStructureOptions,
    /// Position of the axis in the x-y plane.
    pub center: [f64; 2],
    /// z of the bottom end.
    pub z0: f64,
}

/// `[structure]`: the immersed structure of an IB run.
#[derive(Clone, Debug, PartialEq)]
pub enum StructureSpec {
    /// A generated tube.
    Tube(TubeConfig),
    /// The generated esophagus.
    Esophagus(EsophagusConfig),
    /// IBAMR structure files `files.vertex` (required), `files.spring`, `files.beam`,
    /// `files.target` (each optional); `files` resolved against the config's directory.
    /// `modulus` (a pressure) is the `S_max` of the time-step rule; without it `time.dt` is
    /// required.
    Ibamr {
        files: PathBuf,
        modulus: Option<f64>,
    },
}

impl StructureSpec {
    /// The largest fiber modulus `S_max` (pressure units), if known.
    pub fn modulus(&self) -> Option<f64> {
        match self {
            StructureSpec::Tube(t) => Some(t.spec.modulus),
            StructureSpec::Esophagus(e) => Some(e.spec.max_effective_modulus()),
            StructureSpec::Ibamr { modulus, .. } => *modulus,
        }
    }

    /// `tube`, `esophagus` or `ibamr`.
    pub fn kind_name(&self) -> &'static str {
        match self {
            StructureSpec::Tube(_) => "tube",
            StructureSpec::Esophagus(_) => "esophagus",
            StructureSpec::Ibamr { .. } => "ibamr",
        }
    }
}

/// `[ib]`: the fluid-structure transfer.
#[derive(Clone, Debug, PartialEq)]
pub struct IbSection {
    /// Delta kernel (IBAMR name in the config; `IB_4` by default).
    pub kernel: Kernel,
    /// How far (in cells of the level) a node may lie outside a non-periodic side before the
    /// run stops; nodes within it are clamped onto the side for spreading and interpolation.
    pub node_tolerance: f64,
}

impl Default for IbSection {
    fn default() -> Self {
        IbSection {
            kernel: Kernel::default(),
            node_tolerance: 1.0,
        }
    }
}

/// A validated run; every number is in the run's unit system `run.units`.
#[derive(Clone, Debug)]
pub struct Config {
    /// Where it came from (file path or the built-in name), for messages.
    pub origin: String,
    pub run: RunSection,
    pub domain: Domain,
    pub fluid: Fluid,
    pub time: Time,
    /// Per face, index `2 * dir + high` (see [`FACE_NAMES`]).
    pub boundary: [FaceBc; 6],
    pub output: Output,
    pub solver: Solver,
    /// The immersed structure; `None` for a fluid-only run.
    pub structure: Option<StructureSpec>,
    /// Transfer settings (defaults when `[ib]` is absent).
    pub ib: IbSection,
    /// The refinement hierarchy (one level when `[amr]` is absent).
    pub amr: AmrSection,
    /// When checkpoints are written (never when `[checkpoint]` is absent).
    pub checkpoint: CheckpointSection,
    /// Directory relative structure files are resolved against: the config file's directory
    /// ([`Config::from_file`]), else the working directory (`.`).
    pub dir: PathBuf,
    /// Legal but questionable settings (e.g. cells not a multiple of the blocking factor).
    pub warnings: Vec<String>,
    /// The raw table after overrides, as validated (empty for a config built in code).
    pub effective: toml::Table,
}

impl Config {
    /// Parses, applies `overrides` (`key=value`, see [`overrides::apply`]) and validates.
    /// `origin` names the text in messages.
    pub fn from_str(text: &str, origin: &str, overrides: &[String]) -> Result<Config, ConfigError> {
        Config::from_str_in(text, origin, Path::new("."), overrides)
    }

    /// [`Config::from_str`] with relative structure files resolved against `dir`.
    pub fn from_str_in(
        text: &str,
        origin: &str,
        dir: &Path,
        overrides: &[String],
    ) -> Result<Config, ConfigError> {
        let mut table: toml::Table = toml::from_str(text).map_err(|e| ConfigError::Syntax {
            origin: origin.to_string(),
            message: e.to_string().trim_end().to_string(),
        })?;
        for o in overrides {
            overrides::apply(&mut table, o)?;
        }
        schema::resolve(table, origin, dir)
    }

    /// [`Config::from_str`] on the contents of `path`.
    pub fn from_file(path: impl AsRef<Path>, overrides: &[String]) -> Result<Config, ConfigError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        Config::from_str_in(&text, &path.display().to_string(), dir, overrides)
    }

    /// The built-in default run ([`DEFAULT_CONFIG_TOML`]) with `overrides`.
    pub fn builtin_default(overrides: &[String]) -> Result<Config, ConfigError> {
        Config::from_str(DEFAULT_CONFIG_TOML, DEFAULT_CONFIG_ORIGIN, overrides)
    }

    /// The validated TOML (file plus overrides), e.g. to store beside the output.
    pub fn effective_toml(&self) -> String {
        toml::to_string(&self.effective).unwrap_or_default()
    }

    /// The boundary condition of face (`dir`, `high`).
    pub fn face(&self, dir: usize, high: bool) -> &FaceBc {
        &self.boundary[2 * dir + usize::from(high)]
    }

    /// Periodicity per direction (both faces periodic).
    pub fn periodic(&self) -> [bool; 3] {
        [0, 1, 2].map(|d| self.boundary[2 * d] == FaceBc::Periodic)
    }

    /// Level-0 cell size per direction, length units.
    pub fn dx(&self) -> [f64; 3] {
        [0, 1, 2].map(|d| (self.domain.hi[d] - self.domain.lo[d]) / self.domain.cells[d] as f64)
    }

    /// Level-0 geometry (periodic flags from the boundary).
    pub fn geometry(&self) -> Geometry {
        Geometry::new(
            self.domain.cells,
            self.domain.lo,
            self.domain.hi,
            self.periodic(),
        )
    }

    /// Level 0 chopped into patches of at most `max_box_size` with cuts on multiples of
    /// `blocking_factor`.
    pub fn level(&self) -> Arc<PatchLevel> {
        PatchLevel::chopped(
            self.geometry(),
            self.domain.max_box_size,
            self.domain.blocking_factor,
        )
    }

    /// Smallest level-0 cell size, length units.
    pub fn h_min(&self) -> f64 {
        self.dx().into_iter().fold(f64::INFINITY, f64::min)
    }

    /// Cell size per direction of the finest level `[amr]` allows (level 0 without it).
    pub fn finest_dx(&self) -> [f64; 3] {
        let r = self.amr.total_ratio(self.amr.max_levels - 1);
        let h = self.dx();
        [0, 1, 2].map(|d| h[d] / r[d] as f64)
    }

    /// Smallest cell size of the finest allowed level: the time step's length scale (one time
    /// step for all levels; docs/amr.md, "Time step on the hierarchy").
    pub fn h_min_finest(&self) -> f64 {
        self.finest_dx().into_iter().fold(f64::INFINITY, f64::min)
    }

    /// The stiffness limit `0.2 h_min sqrt(rho / S_max)` of the structure (time units;
    /// docs/ib.md, "Time integration"), when there is a structure with a known modulus.
    pub fn stiffness_dt(&self) -> Option<f64> {
        let s = self.structure.as_ref()?.modulus()?;
        Some(crate::ib::stiffness_dt(
            self.h_min_finest(),
            self.fluid.density,
            s,
        ))
    }

    /// The CFL time step `cfl * min(dx) / velocity_scale`, when `velocity_scale` is given.
    fn cfl_dt(&self) -> Option<f64> {
        self.time
            .velocity_scale
            .map(|u| self.time.cfl * self.h_min_finest() / u)
    }

    /// Time step: `time.dt` when given; otherwise the smaller of the structure's stiffness
    /// limit ([`Config::stiffness_dt`]) and the CFL step `cfl * min(dx) / velocity_scale`,
    /// whichever are defined (validation guarantees one is).
    pub fn dt(&self) -> f64 {
        if let Some(dt) = self.time.dt {
            return dt;
        }
        match (self.stiffness_dt(), self.cfl_dt()) {
            (Some(a), Some(b)) => a.min(b),
            (Some(a), None) | (None, Some(a)) => a,
            (None, None) => unreachable!("validation requires a time-step rule"),
        }
    }

    pub fn dt_source(&self) -> DtSource {
        if self.time.dt.is_some() {
            return DtSource::Config;
        }
        match (self.stiffness_dt(), self.cfl_dt()) {
            (Some(a), Some(b)) if b < a => DtSource::Cfl,
            (Some(_), _) => DtSource::Stiffness,
            _ => DtSource::Cfl,
        }
    }

    /// Steps to reach `t_end`: `ceil(t_end / dt)`, where a ratio within 1e-9 of an integer
    /// counts as that integer (so `t_end = 2`, `dt = 0.01` is 200 steps, not 201). The last
    /// step may overshoot `t_end` by less than `dt`.
    pub fn num_steps(&self) -> u64 {
        let r = self.time.t_end / self.dt();
        let n = if (r - r.round()).abs() <= 1e-9 * r.max(1.0) {
            r.round()
        } else {
            r.ceil()
        };
        (n as u64).max(1)
    }

    /// Kinematic viscosity mu / rho.
    pub fn kinematic_viscosity(&self) -> f64 {
        self.fluid.viscosity / self.fluid.density
    }

    /// The explicit-viscosity stability number `nu dt sum_d 2 / h_d^2` on the finest allowed level (explicit
    /// AB2 viscosity is allowed up to 0.05; docs/amr.md, "Time step on the hierarchy").
    pub fn viscous_number(&self) -> f64 {
        let h = self.finest_dx();
        self.kinematic_viscosity() * self.dt() * h.iter().map(|h| 2.0 / (h * h)).sum::<f64>()
    }

    /// Prescribed velocity on face `face` (index `2 * dir + high`) at position `x` and time
    /// `t`: [`Config::face_pattern`] times the face's `schedule.factor(t)`; `None` unless the
    /// face is a velocity face.
    pub fn face_velocity(&self, face: usize, x: [f64; 3], t: f64) -> Option<[f64; 3]> {
        let FaceBc::Velocity { schedule, .. } = &self.boundary[face] else {
            return None;
        };
        let f = schedule.factor(t);
        self.face_pattern(face, x).map(|u| u.map(|c| f * c))
    }

    /// The spatial pattern of velocity face `face` at `x` (the velocity at time factor 1);
    /// `None` unless the face is a velocity face.
    pub fn face_pattern(&self, face: usize, x: [f64; 3]) -> Option<[f64; 3]> {
        let FaceBc::Velocity { value, .. } = &self.boundary[face] else {
            return None;
        };
        let d = face / 2;
        let inward = if face % 2 == 0 { 1.0 } else { -1.0 };
        Some(match value {
            VelocitySpec::Uniform(u) => *u,
            VelocitySpec::Duct { mean } => {
                let (d1, d2) = ((d + 1) % 3, (d + 2) % 3);
                let lo = self.domain.lo;
                let hi = self.domain.hi;
                let s = |k: usize| (2.0 * x[k] - lo[k] - hi[k]) / (hi[k] - lo[k]);
                let aspect = (hi[d2] - lo[d2]) / (hi[d1] - lo[d1]);
                let mut u = [0.0; 3];
                u[d] = inward * mean * duct_profile(s(d1), s(d2), aspect);
                u
            }
            VelocitySpec::Paraboloid {
                peak,
                radius,
                center,
            } => {
                let [t1, t2] = tangential_axes(d);
                let mut u = [0.0; 3];
                u[d] = inward * peak * paraboloid(x[t1] - center[0], x[t2] - center[1], *radius);
                u
            }
        })
    }
}

/// Fully developed (Poiseuille) velocity in a rectangular duct relative to its mean, at
/// normalised coordinates `s, r` in [-1, 1] across the two sides, for a cross-section of
/// aspect `side_r / side_s`. Series solution (White, Viscous Fluid Flow, eq. 3-48), 1000
/// terms; 0 on the walls.
pub fn duct_profile(s: f64, r: f64, aspect: f64) -> f64 {
    use std::f64::consts::PI;
    if s.abs() >= 1.0 || r.abs() >= 1.0 {
        return 0.0;
    }
    // Half-widths a (along s) and b (along r), a = 1.
    let b = aspect;
    let (y, z) = (s, r * b);
    let mut sum = 0.0;
    let mut flux = 0.0;
    for k in 0..1000 {
        let n = (2 * k + 1) as f64;
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        let q = n * PI / 2.0;
        // cosh(q z) / cosh(q b) without overflow.
        let ratio = (q * (z.abs() - b)).exp() * (1.0 + (-2.0 * q * z.abs()).exp())
            / (1.0 + (-2.0 * q * b).exp());
        sum += sign / (n * n * n) * (1.0 - ratio) * (q * y).cos();
        flux += (q * b).tanh() / n.powi(5);
    }
    // u = 16 a^2 G / (mu pi^3) sum; mean = a^2 G / (3 mu) (1 - 192 a / (pi^5 b) flux).
    let mean = (1.0 - 192.0 / (PI.powi(5) * b) * flux) / 3.0;
    16.0 / PI.powi(3) * sum / mean
}

/// `name (origin, NxNxN cells, units)`, for log lines.
impl fmt::Display for Config {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let c = self.domain.cells;
        write!(
            f,
            "{} ({}, {}x{}x{} cells, {})",
            self.run.name, self.origin, c[0], c[1], c[2], self.run.units
        )
    }
}

#[cfg(test)]
mod amr_tests;
#[cfg(test)]
mod esophagus_tests;
#[cfg(test)]
mod tests;
