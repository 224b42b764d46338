//! The schema: raw table → [`Config`], collecting every problem before giving up.

use super::reader::{array2, array3, boolean, integer, quantity, string, Ctx, Range, Section};
use super::structure_schema::{ib_section, structure_checks, structure_section};
use super::*;
use crate::fluid::profile::paraboloid_integral;
use crate::ib::DeltaKernel;
use crate::io::units::{convert_between, format, format_number, Kind, UnitSystem};
use toml::{Table, Value};

const TOP_KEYS: [&str; 11] = [
    "amr",
    "checkpoint",
    "run",
    "domain",
    "fluid",
    "time",
    "boundary",
    "output",
    "solver",
    "structure",
    "ib",
];

pub(super) fn resolve(table: Table, origin: &str, dir: &Path) -> Result<Config, ConfigError> {
    let mut ctx = Ctx {
        sys: None,
        errors: Vec::new(),
        warnings: Vec::new(),
    };
    let root = Value::Table(table);
    let top = Section::new(&mut ctx, "", Some(&root), &TOP_KEYS);
    let require = |ctx: &mut Ctx, k: &str| {
        if top.get(k).is_none() {
            ctx.error(k, None, format!("missing; required: the [{k}] table"));
        }
    };
    for k in ["run", "domain", "fluid", "time", "boundary"] {
        require(&mut ctx, k);
    }
    let run = run_section(&mut ctx, top.get("run"));
    ctx.sys = run.as_ref().map(|r| r.units);
    let domain = domain_section(&mut ctx, top.get("domain"));
    let fluid = fluid_section(&mut ctx, top.get("fluid"));
    let amr = super::amr_schema::amr_section(&mut ctx, top.get("amr"), domain.as_ref());
    let structure = structure_section(
        &mut ctx,
        top.get("structure"),
        dir,
        domain.as_ref(),
        amr.as_ref(),
    );
    let rule = match &structure {
        Some(None) => DtRule::Cfl,
        Some(Some(s)) if s.modulus().is_none() => DtRule::NeedsDt,
        _ => DtRule::Stiffness,
    };
    let time = time_section(&mut ctx, top.get("time"), rule);
    let boundary = boundary_section(&mut ctx, top.get("boundary"), domain.as_ref());
    let output = output_section(&mut ctx, top.get("output"), run.as_ref());
    let solver = solver_section(&mut ctx, top.get("solver"));
    let ib = ib_section(&mut ctx, top.get("ib"));
    let checkpoint = super::checkpoint_schema::checkpoint_section(&mut ctx, top.get("checkpoint"));
    if top.get("ib").is_some() && matches!(structure, Some(None)) {
        ctx.warn("[ib] has no effect without a [structure]");
    }

    match (
        run, domain, fluid, time, boundary, output, solver, structure, ib, amr, checkpoint,
    ) {
        (
            Some(run),
            Some(domain),
            Some(fluid),
            Some(time),
            Some(boundary),
            Some(output),
            Some(solver),
            Some(structure),
            Some(ib),
            Some(amr),
            Some(checkpoint),
        ) if ctx.errors.is_empty() => {
            let Value::Table(effective) = root else {
                unreachable!()
            };
            let cfg = Config {
                origin: origin.to_string(),
                run,
                domain,
                fluid,
                time,
                boundary,
                output,
                solver,
                structure,
                ib,
                amr,
                checkpoint,
                dir: dir.to_path_buf(),
                warnings: ctx.warnings,
                effective,
            };
            let mut cfg = cfg;
            let (errors, warnings) = cross_checks(&cfg);
            cfg.warnings.extend(warnings);
            if errors.is_empty() {
                Ok(cfg)
            } else {
                Err(ConfigError::Invalid {
                    origin: origin.to_string(),
                    errors,
                })
            }
        }
        _ => {
            debug_assert!(!ctx.errors.is_empty(), "a section failed without an error");
            Err(ConfigError::Invalid {
                origin: origin.to_string(),
                errors: ctx.errors,
            })
        }
    }
}

/// Checks that need the whole resolved run, giving errors and warnings: a traction face's
/// lagged tangential coupling is stable for `nu dt / h_min^2 <= TRACTION_NU_DT_H2_MAX`
/// (docs/numerics.md); the structure fits the domain and its periodicity; the kernel fits the
/// grid; a given `time.dt` above the stiffness rule is a warning.
fn cross_checks(cfg: &Config) -> (Vec<KeyError>, Vec<String>) {
    let mut errors = Vec::new();
    let mut warnings = Vec::new();
    if let Some(s) = &cfg.structure {
        structure_checks(cfg, s, &mut errors);
        if let (Some(dt), Some(limit)) = (cfg.time.dt, cfg.stiffness_dt()) {
            if dt > limit * (1.0 + 1e-12) {
                let sys = cfg.run.units;
                warnings.push(format!(
                    "time.dt = {} exceeds the stiffness rule 0.2 h_min sqrt(rho / S_max) = {} \
                     ({:.3} times it): the explicit IB step may go unstable",
                    format(dt, Kind::Time, sys),
                    format(limit, Kind::Time, sys),
                    dt / limit
                ));
            }
        }
        let w = cfg.ib.kernel.half_width();
        for d in 0..3 {
            if cfg.domain.cells[d] as f64 <= 2.0 * w {
                errors.push(KeyError {
                    key: "ib.kernel".into(),
                    value: Some(format!("\"{}\"", cfg.ib.kernel.name())),
                    message: format!(
                        "its support is {} cells wide, but domain.cells[{d}] = {}; use more \
                         cells or a narrower kernel",
                        2.0 * w,
                        cfg.domain.cells[d]
                    ),
                });
                break;
            }
        }
    }
    if cfg
        .boundary
        .iter()
        .any(|b| matches!(b, FaceBc::Traction { .. }))
    {
        let h = cfg.h_min_finest();
        let number = cfg.kinematic_viscosity() * cfg.dt() / (h * h);
        let limit = crate::fluid::bc::TRACTION_NU_DT_H2_MAX;
        if number > limit {
            let (key, given) = match cfg.dt_source() {
                DtSource::Config => ("time.dt", Some(format!("{}", cfg.dt()))),
                DtSource::Cfl => ("time.cfl", Some(format!("{}", cfg.time.cfl))),
                DtSource::Stiffness => ("time.dt", None),
            };
            errors.push(KeyError {
                key: key.to_string(),
                value: given,
                message: format!(
                    "with a traction face, nu dt / h_min^2 must be <= {limit} (it is {number:.3}); \
                     use dt <= {:.4e}",
                    limit * h * h / cfg.kinematic_viscosity()
                ),
            });
        }
    }
    let choice = cfg.solver.viscous;
    let vn = cfg.viscous_number();
    if choice == ViscousChoice::Explicit && cfg.amr.max_levels <= 1 {
        errors.push(KeyError {
            key: "solver.viscous".into(),
            value: Some("\"explicit\"".into()),
            message: "explicit viscosity runs on hierarchies only ([amr] max_levels > 1); a \
                      single level is Crank–Nicolson: use \"auto\" or \"crank-nicolson\""
                .into(),
        });
    }
    if choice == ViscousChoice::Explicit && vn > 0.5 {
        errors.push(KeyError {
            key: "solver.viscous".into(),
            value: Some("\"explicit\"".into()),
            message: format!(
                "explicit viscosity is unstable beyond nu dt sum_d 2 / h_d^2 = 1/2 (it is \
                 {vn:.3}): use \"auto\" or \"crank-nicolson\", or a smaller time.dt"
            ),
        });
    } else if choice == ViscousChoice::Explicit && vn > super::EXPLICIT_VISCOUS_MAX {
        warnings.push(format!(
            "solver.viscous = \"explicit\" at nu dt sum_d 2 / h_d^2 = {vn:.3}, beyond the \
             margin {} (stable to 1/2; \"auto\" would take Crank–Nicolson)",
            super::EXPLICIT_VISCOUS_MAX
        ));
    }
    if cfg.amr.max_levels > 1
        && choice == ViscousChoice::CrankNicolson
        && !cfg.amr.crank_nicolson_possible()
    {
        errors.push(KeyError {
            key: "solver.viscous".into(),
            value: Some("\"crank-nicolson\"".into()),
            message: "the composite Helmholtz takes refinement ratios of 1 and 2 only: use \
                      \"explicit\" or ratios of 2"
                .into(),
        });
    }
    if cfg.amr.max_levels > 1
        && choice == ViscousChoice::Auto
        && vn > super::EXPLICIT_VISCOUS_MAX
        && !cfg.amr.crank_nicolson_possible()
    {
        let nu = cfg.kinematic_viscosity();
        let s: f64 = cfg.finest_dx().iter().map(|h| 2.0 / (h * h)).sum();
        errors.push(KeyError {
            key: "time.dt".into(),
            value: Some(format!("{}", cfg.dt())),
            message: format!(
                "a hierarchy with a refinement ratio above 2 has explicit viscosity only (the \
                 composite Helmholtz takes ratios 1 and 2): nu dt sum_d 2 / h_d^2 on the finest \
                 level must be <= {} (it is {:.3}); use dt <= {:.4e}, ratios of 2, or fewer \
                 levels",
                super::EXPLICIT_VISCOUS_MAX,
                cfg.viscous_number(),
                super::EXPLICIT_VISCOUS_MAX / (nu * s)
            ),
        });
    }
    (errors, warnings)
}

/// Reads an optional key with `read`, or returns `default` when absent.
pub(super) fn opt<T>(
    ctx: &mut Ctx,
    sec: &Section,
    k: &str,
    default: T,
    read: impl FnOnce(&mut Ctx, &str, &Value) -> Option<T>,
) -> Option<T> {
    match sec.get(k) {
        None => Some(default),
        Some(v) => read(ctx, &sec.key(k), v),
    }
}

fn run_section(ctx: &mut Ctx, v: Option<&Value>) -> Option<RunSection> {
    let sec = Section::new(ctx, "run", v, &["name", "units", "description"]);
    v?;
    let name = sec.req(ctx, "name", "the run's name, a string").and_then(|v| {
        let key = sec.key("name");
        let s = string(ctx, &key, v, "the run's name")?;
        let ok = !s.is_empty()
            && s.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'))
            && !s.starts_with('.');
        if !ok {
            ctx.error(&key, Some(v), "must be non-empty letters, digits, '_', '-' or '.' (it names the output directory)");
            return None;
        }
        Some(s.to_string())
    });
    let names = UnitSystem::ALL.map(UnitSystem::name).join(", ");
    let units = sec
        .req(ctx, "units", &format!("one of {names}"))
        .and_then(|v| {
            let key = sec.key("units");
            let s = string(ctx, &key, v, &format!("one of {names}"))?;
            let u = UnitSystem::from_name(s);
            if u.is_none() {
                ctx.error(&key, Some(v), format!("must be one of {names}"));
            }
            u
        });
    let description = opt(ctx, &sec, "description", None, |ctx, key, v| {
        string(ctx, key, v, "free text").map(|s| Some(s.to_string()))
    });
    Some(RunSection {
        name: name?,
        units: units?,
        description: description?,
    })
}

pub(super) fn length(ctx: &mut Ctx, key: &str, v: &Value) -> Option<f64> {
    quantity(ctx, key, v, Kind::Length, Range::ANY)
}

fn domain_section(ctx: &mut Ctx, v: Option<&Value>) -> Option<Domain> {
    let sec = Section::new(
        ctx,
        "domain",
        v,
        &["lo", "hi", "cells", "max_box_size", "blocking_factor"],
    );
    v?;
    let lo = sec
        .req(ctx, "lo", "the low corner, 3 lengths")
        .and_then(|v| array3(ctx, &sec.key("lo"), v, "lengths", length));
    let hi = sec
        .req(ctx, "hi", "the high corner, 3 lengths")
        .and_then(|v| array3(ctx, &sec.key("hi"), v, "lengths", length));
    let cell_range = Range::closed(4.0, 65536.0);
    let cells = sec
        .req(ctx, "cells", "level-0 cells per direction, 3 integers >= 4")
        .and_then(|v| {
            array3(ctx, &sec.key("cells"), v, "integers >= 4", |ctx, k, v| {
                integer(ctx, k, v, cell_range)
            })
        });
    let box_range = Range::closed(4.0, 65536.0);
    let max_box_size = opt(ctx, &sec, "max_box_size", [32; 3], |ctx, key, v| match v {
        Value::Array(_) => array3(ctx, key, v, "integers >= 4", |ctx, k, v| {
            integer(ctx, k, v, box_range)
        }),
        _ => integer(ctx, key, v, box_range).map(|n| [n; 3]),
    });
    let blocking_factor = opt(ctx, &sec, "blocking_factor", 8, |ctx, key, v| {
        let b = integer(ctx, key, v, Range::closed(1.0, 65536.0))?;
        if b.count_ones() != 1 {
            ctx.error(key, Some(v), "must be a power of two (1, 2, 4, 8, ...)");
            return None;
        }
        Some(b)
    });
    let (lo, hi, cells, max_box_size, blocking_factor) =
        (lo?, hi?, cells?, max_box_size?, blocking_factor?);
    let mut ok = true;
    let sys = ctx.sys.unwrap_or(UnitSystem::Nondimensional);
    for d in 0..3 {
        if hi[d] <= lo[d] {
            let given = sec
                .get("hi")
                .and_then(|a| a.as_array())
                .map(|a| a[d].clone());
            ctx.error(
                &format!("domain.hi[{d}]"),
                given.as_ref(),
                format!(
                    "must be > domain.lo[{d}] = {}",
                    format(lo[d], Kind::Length, sys)
                ),
            );
            ok = false;
        }
        let bf = blocking_factor;
        if max_box_size[d] < bf {
            ctx.error(
                &format!("domain.max_box_size[{d}]"),
                Some(&Value::Integer(max_box_size[d])),
                format!("must be >= domain.blocking_factor = {bf}"),
            );
            ok = false;
        } else if max_box_size[d] % bf != 0 {
            ctx.warn(format!(
                "domain.max_box_size[{d}] = {} is not a multiple of domain.blocking_factor = {bf}: \
                 patches are at most {} cells along {}",
                max_box_size[d],
                max_box_size[d] / bf * bf,
                ["x", "y", "z"][d]
            ));
        }
        if cells[d] % bf != 0 {
            ctx.warn(format!(
                "domain.cells[{d}] = {} is not a multiple of domain.blocking_factor = {bf}: the last \
                 patch along {} is not blocked and multigrid coarsens fewer times there",
                cells[d],
                ["x", "y", "z"][d]
            ));
        }
    }
    ok.then_some(Domain {
        lo,
        hi,
        cells,
        max_box_size,
        blocking_factor,
    })
}

fn fluid_section(ctx: &mut Ctx, v: Option<&Value>) -> Option<Fluid> {
    let sec = Section::new(ctx, "fluid", v, &["density", "viscosity"]);
    v?;
    let density = sec
        .req(ctx, "density", "the fluid's mass density, > 0")
        .and_then(|v| quantity(ctx, "fluid.density", v, Kind::Density, Range::POSITIVE));
    let viscosity = sec
        .req(ctx, "viscosity", "the fluid's dynamic viscosity, > 0")
        .and_then(|v| quantity(ctx, "fluid.viscosity", v, Kind::Viscosity, Range::POSITIVE));
    Some(Fluid {
        density: density?,
        viscosity: viscosity?,
    })
}

/// Which time-step rule applies when `time.dt` is absent.
#[derive(Clone, Copy, PartialEq)]
enum DtRule {
    /// No structure: `cfl * min(dx) / velocity_scale`.
    Cfl,
    /// A structure with a modulus: the stiffness rule (and the CFL rule if `velocity_scale`).
    Stiffness,
    /// A structure without a modulus: `time.dt` is required.
    NeedsDt,
}

fn time_section(ctx: &mut Ctx, v: Option<&Value>, rule: DtRule) -> Option<Time> {
    let sec = Section::new(ctx, "time", v, &["t_end", "dt", "cfl", "velocity_scale"]);
    v?;
    let pos_time =
        |ctx: &mut Ctx, k: &str, v: &Value| quantity(ctx, k, v, Kind::Time, Range::POSITIVE);
    let t_end = sec
        .req(ctx, "t_end", "the end time, > 0")
        .and_then(|v| pos_time(ctx, "time.t_end", v));
    let dt = opt(ctx, &sec, "dt", None, |ctx, k, v| {
        pos_time(ctx, k, v).map(Some)
    });
    let cfl = opt(ctx, &sec, "cfl", 0.5, |ctx, k, v| {
        quantity(ctx, k, v, Kind::Dimensionless, Range::open_closed(0.0, 1.0))
    });
    let velocity_scale = opt(ctx, &sec, "velocity_scale", None, |ctx, k, v| {
        quantity(ctx, k, v, Kind::Velocity, Range::POSITIVE).map(Some)
    });
    if sec.get("dt").is_none() {
        if rule == DtRule::NeedsDt {
            ctx.error(
                "time.dt",
                None,
                "missing; required for a structure given by IBAMR files without \
                 structure.modulus (the stiffness rule dt = 0.2 h_min sqrt(rho / S_max) needs \
                 S_max): set time.dt or structure.modulus",
            );
            return None;
        }
        if rule == DtRule::Cfl && sec.get("velocity_scale").is_none() {
            ctx.error(
                "time.velocity_scale",
                None,
                "missing; required when time.dt is absent (dt = cfl * min(dx) / velocity_scale)",
            );
            return None;
        }
    }
    let (t_end, dt) = (t_end?, dt?);
    if let Some(dt) = dt {
        if dt > t_end {
            ctx.warn(format!(
                "time.dt = {dt} exceeds time.t_end = {t_end}: the run is one step"
            ));
        }
    }
    Some(Time {
        t_end,
        dt,
        cfl: cfl?,
        velocity_scale: velocity_scale?,
    })
}

const FACE_KINDS: &str = "\"wall\", \"traction\", \"open\", \"periodic\", or a table { kind = \
                          \"velocity\", ... }";

fn face(ctx: &mut Ctx, key: &str, v: &Value) -> Option<FaceBc> {
    let kind = match v {
        Value::String(s) => s.as_str(),
        Value::Table(t) => match t.get("kind") {
            Some(Value::String(s)) => s.as_str(),
            Some(k) => {
                ctx.error(
                    &format!("{key}.kind"),
                    Some(k),
                    format!("must be a string: {FACE_KINDS}"),
                );
                return None;
            }
            None => {
                ctx.error(
                    &format!("{key}.kind"),
                    None,
                    "missing; required: wall, traction, open, periodic or velocity",
                );
                return None;
            }
        },
        _ => {
            ctx.error(key, Some(v), format!("must be {FACE_KINDS}"));
            return None;
        }
    };
    let allowed: &[&str] = match kind {
        "wall" | "periodic" => &["kind"],
        "traction" | "open" => &["kind", "backflow"],
        "velocity" => &[
            "kind", "profile", "value", "mean", "peak", "radius", "center", "ramp", "schedule",
            "duration",
        ],
        _ => {
            let at = if v.is_table() {
                format!("{key}.kind")
            } else {
                key.to_string()
            };
            ctx.error(
                &at,
                Some(&Value::String(kind.into())),
                format!("unknown boundary kind; expected {FACE_KINDS}"),
            );
            return None;
        }
    };
    if kind == "velocity" && v.is_str() {
        ctx.error(
            key,
            Some(v),
            "a velocity face needs its value: { kind = \"velocity\", value = [u, v, w] } or \
             { kind = \"velocity\", profile = \"duct\", mean = U }",
        );
        return None;
    }
    let sec = Section::new(ctx, key, v.is_table().then_some(v), allowed);
    match kind {
        "wall" => Some(FaceBc::Wall),
        "periodic" => Some(FaceBc::Periodic),
        "traction" | "open" => opt(ctx, &sec, "backflow", 1.0, |ctx, k, v| {
            quantity(ctx, k, v, Kind::Dimensionless, Range::NON_NEGATIVE)
        })
        .map(|backflow| FaceBc::Traction {
            backflow,
            full: kind == "traction",
        }),
        _ => velocity_face(ctx, &sec),
    }
}

/// The velocity profiles and the keys each takes.
const PROFILE_KEYS: [(&str, &[&str]); 3] = [
    ("uniform", &["value"]),
    ("duct", &["mean"]),
    ("paraboloid", &["peak", "radius", "center"]),
];

fn velocity_face(ctx: &mut Ctx, sec: &Section) -> Option<FaceBc> {
    let schedule = schedule(ctx, sec);
    let names: Vec<String> = PROFILE_KEYS
        .iter()
        .map(|(p, _)| format!("\"{p}\""))
        .collect();
    let profile = opt(ctx, sec, "profile", "uniform".to_string(), |ctx, k, v| {
        let s = string(ctx, k, v, &names.join(", "))?;
        if !PROFILE_KEYS.iter().any(|(p, _)| *p == s) {
            ctx.error(
                k,
                Some(v),
                "must be \"uniform\" (with value = [u, v, w]), \"duct\" (with mean = U) or \
                 \"paraboloid\" (with peak = u0, radius = R, center = [a, b])",
            );
            return None;
        }
        Some(s.to_string())
    })?;
    let own = PROFILE_KEYS
        .iter()
        .find(|(p, _)| *p == profile)
        .map(|(_, k)| *k)
        .expect("a known profile");
    let mut foreign = false;
    for (_, keys) in PROFILE_KEYS {
        for k in keys.iter().filter(|k| !own.contains(k)) {
            if let Some(x) = sec.get(k) {
                ctx.error(
                    &sec.key(k),
                    Some(x),
                    format!(
                        "not used by profile \"{profile}\", which takes {}",
                        own.iter()
                            .map(|k| format!("`{k}`"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                );
                foreign = true;
            }
        }
    }
    let value = match profile.as_str() {
        "duct" => sec
            .req(
                ctx,
                "mean",
                "the mean normal velocity of the duct profile, positive into the domain",
            )
            .and_then(|v| quantity(ctx, &sec.key("mean"), v, Kind::Velocity, Range::ANY))
            .map(|mean| VelocitySpec::Duct { mean }),
        "paraboloid" => {
            let peak = sec
                .req(
                    ctx,
                    "peak",
                    "the normal velocity at the disk's centre, positive into the domain",
                )
                .and_then(|v| quantity(ctx, &sec.key("peak"), v, Kind::Velocity, Range::ANY));
            let radius = sec
                .req(ctx, "radius", "the radius of the inflow disk, a length > 0")
                .and_then(|v| quantity(ctx, &sec.key("radius"), v, Kind::Length, Range::POSITIVE));
            let center = opt(ctx, sec, "center", [0.0; 2], |ctx, k, v| {
                array2(
                    ctx,
                    k,
                    v,
                    "lengths (the face's tangential coordinates)",
                    length,
                )
            });
            Some(VelocitySpec::Paraboloid {
                peak: peak?,
                radius: radius?,
                center: center?,
            })
        }
        _ => sec
            .req(ctx, "value", "the velocity [u, v, w] on the face")
            .and_then(|v| {
                array3(ctx, &sec.key("value"), v, "velocities", |ctx, k, v| {
                    quantity(ctx, k, v, Kind::Velocity, Range::ANY)
                })
                .map(VelocitySpec::Uniform)
            }),
    };
    if foreign {
        return None;
    }
    Some(FaceBc::Velocity {
        value: value?,
        schedule: schedule?,
    })
}

/// The time factor of a velocity face: `ramp = T`, or `schedule = "cosine_decay"` with
/// `duration = tau`, or neither (constant).
fn schedule(ctx: &mut Ctx, sec: &Section) -> Option<Schedule> {
    let ramp = opt(ctx, sec, "ramp", None, |ctx, k, v| {
        quantity(ctx, k, v, Kind::Time, Range::POSITIVE).map(Some)
    });
    let duration = opt(ctx, sec, "duration", None, |ctx, k, v| {
        quantity(ctx, k, v, Kind::Time, Range::POSITIVE).map(Some)
    });
    let Some(v) = sec.get("schedule") else {
        if let Some(d) = sec.get("duration") {
            ctx.error(
                &sec.key("duration"),
                Some(d),
                "only used with schedule = \"cosine_decay\"",
            );
            return None;
        }
        return Some(ramp?.map_or(Schedule::Constant, Schedule::Ramp));
    };
    let key = sec.key("schedule");
    let name = string(ctx, &key, v, "\"cosine_decay\"")?;
    if name != "cosine_decay" {
        ctx.error(
            &key,
            Some(v),
            "must be \"cosine_decay\" (f = (1 + cos(pi t / duration)) / 2 until duration, then 0); \
             for a smooth start use ramp = T instead",
        );
        return None;
    }
    if let Some(r) = sec.get("ramp") {
        ctx.error(
            &sec.key("ramp"),
            Some(r),
            "cannot be combined with schedule = \"cosine_decay\"",
        );
        return None;
    }
    let duration = match duration? {
        Some(d) => d,
        None => {
            ctx.error(
                &sec.key("duration"),
                None,
                "missing; required with schedule = \"cosine_decay\": the time over which the \
                 velocity decays to 0",
            );
            return None;
        }
    };
    Some(Schedule::CosineDecay(duration))
}

fn boundary_section(
    ctx: &mut Ctx,
    v: Option<&Value>,
    domain: Option<&Domain>,
) -> Option<[FaceBc; 6]> {
    let sec = Section::new(ctx, "boundary", v, &FACE_NAMES);
    v?;
    let faces: Vec<Option<FaceBc>> = FACE_NAMES
        .iter()
        .map(|f| {
            let what = format!("{FACE_KINDS} for the {f} face");
            sec.req(ctx, f, &what)
                .and_then(|v| face(ctx, &sec.key(f), v))
        })
        .collect();
    let faces: [FaceBc; 6] = faces
        .into_iter()
        .collect::<Option<Vec<_>>>()?
        .try_into()
        .ok()?;
    let mut ok = true;
    for d in 0..3 {
        let (lo, hi) = (&faces[2 * d], &faces[2 * d + 1]);
        if (*lo == FaceBc::Periodic) != (*hi == FaceBc::Periodic) {
            let (p, other) = if *lo == FaceBc::Periodic {
                (2 * d, 2 * d + 1)
            } else {
                (2 * d + 1, 2 * d)
            };
            ctx.error(
                &sec.key(FACE_NAMES[other]),
                sec.get(FACE_NAMES[other]),
                format!(
                    "boundary.{} is periodic, so {} must be periodic too (periodic is set on both \
                     sides of a direction or neither)",
                    FACE_NAMES[p], FACE_NAMES[other]
                ),
            );
            ok = false;
        }
    }
    for (i, f) in faces.iter().enumerate() {
        if let FaceBc::Velocity {
            value: VelocitySpec::Duct { .. },
            ..
        } = f
        {
            let d = i / 2;
            for t in [(d + 1) % 3, (d + 2) % 3] {
                for side in [2 * t, 2 * t + 1] {
                    if faces[side] != FaceBc::Wall {
                        ctx.warn(format!(
                            "boundary.{} has a duct profile (zero on the face's edges) but \
                             boundary.{} is {}, not a wall",
                            FACE_NAMES[i],
                            FACE_NAMES[side],
                            faces[side].kind_name()
                        ));
                    }
                }
            }
        }
    }
    if let (true, Some(dom)) = (ok, domain) {
        check_net_flux(ctx, &faces, dom);
    }
    ok.then_some(faces)
}

/// With no open (traction) face, incompressibility needs zero net flux through the
/// prescribed-velocity faces, or the pressure equation has no solution.
fn check_net_flux(ctx: &mut Ctx, faces: &[FaceBc; 6], dom: &Domain) {
    if faces.iter().any(|f| matches!(f, FaceBc::Traction { .. })) {
        return;
    }
    // net inflow per distinct schedule: faces on different schedules must balance separately
    let mut groups: Vec<(Schedule, f64, f64)> = Vec::new();
    for (i, f) in faces.iter().enumerate() {
        let FaceBc::Velocity { value, schedule } = f else {
            continue;
        };
        let d = i / 2;
        let [t1, t2] = tangential_axes(d);
        let area = (dom.hi[t1] - dom.lo[t1]) * (dom.hi[t2] - dom.lo[t2]);
        let inward = if i % 2 == 0 { 1.0 } else { -1.0 };
        let q = match value {
            VelocitySpec::Uniform(u) => inward * u[d] * area,
            VelocitySpec::Duct { mean } => mean * area,
            VelocitySpec::Paraboloid {
                peak,
                radius,
                center,
            } => {
                let lo = [dom.lo[t1] - center[0], dom.lo[t2] - center[1]];
                let hi = [dom.hi[t1] - center[0], dom.hi[t2] - center[1]];
                peak * paraboloid_integral(lo, hi, *radius)
            }
        };
        match groups.iter_mut().find(|g| g.0 == *schedule) {
            Some(g) => {
                g.1 += q;
                g.2 += q.abs();
            }
            None => groups.push((*schedule, q, q.abs())),
        }
    }
    let Some(&(_, net, _)) = groups.iter().find(|g| g.1.abs() > 1e-12 * g.2) else {
        return;
    };
    let sys = ctx.sys.unwrap_or(UnitSystem::Nondimensional);
    let unit = match Kind::Volume.default_unit(sys) {
        "" => String::new(),
        u => format!(" {u}/s"),
    };
    let per = if groups.len() > 1 {
        " (faces on different time schedules must balance separately)"
    } else {
        ""
    };
    ctx.error(
        "boundary",
        None,
        format!(
            "no face is open (traction), so the prescribed velocities must carry zero net \
             flux, but {}{unit} flows in{per}; make a face \"traction\" or balance the inflow",
            format_number(net)
        ),
    );
}

fn output_section(ctx: &mut Ctx, v: Option<&Value>, run: Option<&RunSection>) -> Option<Output> {
    let sec = Section::new(
        ctx,
        "output",
        v,
        &[
            "dir",
            "every",
            "plots",
            "manometry_spacing",
            "manometry_interval",
            "series",
        ],
    );
    let default_dir = PathBuf::from("out").join(run.map_or("run", |r| r.name.as_str()));
    let dir = opt(ctx, &sec, "dir", default_dir, |ctx, k, v| {
        let s = string(ctx, k, v, "a directory path")?;
        if s.is_empty() {
            ctx.error(k, Some(v), "must be a non-empty path");
            return None;
        }
        Some(PathBuf::from(s))
    });
    let every = opt(ctx, &sec, "every", 0, |ctx, k, v| {
        integer(ctx, k, v, Range::at_least(0.0))
    });
    let plots = opt(ctx, &sec, "plots", true, boolean);
    // clinical defaults: sensors 1 cm apart sampled at 100 Hz (high-resolution manometry)
    let (spacing0, interval0) = match ctx.sys {
        Some(sys) if sys != UnitSystem::Nondimensional => (
            convert_between(10.0, Kind::Length, UnitSystem::MmGS, sys),
            convert_between(0.01, Kind::Time, UnitSystem::MmGS, sys),
        ),
        _ => (1.0, 0.01),
    };
    let spacing = opt(ctx, &sec, "manometry_spacing", spacing0, |ctx, k, v| {
        quantity(ctx, k, v, Kind::Length, Range::POSITIVE)
    });
    let interval = opt(ctx, &sec, "manometry_interval", interval0, |ctx, k, v| {
        quantity(ctx, k, v, Kind::Time, Range::POSITIVE)
    });
    let series = opt(
        ctx,
        &sec,
        "series",
        SeriesFormat::None,
        |ctx, k, v| match string(ctx, k, v, "\"none\" or \"hdf5\"")? {
            "none" => Some(SeriesFormat::None),
            "hdf5" if cfg!(feature = "hdf5") => Some(SeriesFormat::Hdf5),
            "hdf5" => {
                ctx.error(
                    k,
                    Some(v),
                    "this build has no HDF5: build with `cargo build --release --features hdf5` \
                     (needs `apt-get install -y libhdf5-dev pkg-config`), or use \"none\"",
                );
                None
            }
            _ => {
                ctx.error(k, Some(v), "must be \"none\" or \"hdf5\"");
                None
            }
        },
    );
    Some(Output {
        dir: dir?,
        every: every? as u64,
        plots: plots?,
        manometry_spacing: spacing?,
        manometry_interval: interval?,
        series: series?,
    })
}

fn solver_section(ctx: &mut Ctx, v: Option<&Value>) -> Option<Solver> {
    let sec = Section::new(
        ctx,
        "solver",
        v,
        &["tolerance", "max_cycles", "smoothing", "viscous"],
    );
    let tolerance = opt(ctx, &sec, "tolerance", 1e-10, |ctx, k, v| {
        quantity(
            ctx,
            k,
            v,
            Kind::Dimensionless,
            Range::open_closed(0.0, 1e-2),
        )
    });
    let max_cycles = opt(ctx, &sec, "max_cycles", 30, |ctx, k, v| {
        integer(ctx, k, v, Range::closed(1.0, 10000.0))
    });
    let smoothing = opt(ctx, &sec, "smoothing", [2, 2], |ctx, k, v| {
        let sweeps = Range::closed(1.0, 8.0);
        match v.as_array().map(Vec::as_slice) {
            Some([a, b]) => {
                let pre = integer(ctx, &format!("{k}[0]"), a, sweeps);
                let post = integer(ctx, &format!("{k}[1]"), b, sweeps);
                Some([pre?, post?])
            }
            _ => {
                ctx.error(
                    k,
                    Some(v),
                    "must be [pre, post], two integers in [1, 8] (red-black Gauss-Seidel sweeps)",
                );
                None
            }
        }
    });
    let viscous = opt(ctx, &sec, "viscous", ViscousChoice::Auto, |ctx, k, v| {
        let what = "\"auto\", \"crank-nicolson\" or \"explicit\" (docs/config.md, [solver])";
        let s = string(ctx, k, v, what)?;
        let c = ViscousChoice::from_name(s);
        if c.is_none() {
            ctx.error(k, Some(v), format!("must be {what}"));
        }
        c
    });
    let [pre, post] = smoothing?;
    Some(Solver {
        tolerance: tolerance?,
        max_cycles: max_cycles? as usize,
        pre: pre as usize,
        post: post as usize,
        viscous: viscous?,
    })
}
