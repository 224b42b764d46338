//! `bolus check CONFIG`: validate a config and print the resolved run.

use super::check_amr::{amr_lines, HierarchyView};
use crate::ib::DeltaKernel;
use crate::io::config::{
    estimated_bytes, Config, DtSource, FaceBc, Schedule, StructureSpec, VelocitySpec, FACE_NAMES,
    FLUID_FIELDS_PER_CELL, GHOST_WIDTH,
};
use crate::io::units::{format, format_number, Kind, UnitSystem};
use clap::Args;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Validate a config and print the resolved run
///
/// Prints the unit system, grid, level-0 patches, boundary conditions, time step, stability
/// numbers and a memory estimate; with `[amr]`, the hierarchy the run would start from and its
/// cost. Nothing is run or written. Exits 0 when the config is valid, 2 (with `error: ...` on
/// stderr) when it is not, 1 when the t = 0 hierarchy cannot be built.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The run config (TOML).
    pub config: PathBuf,
    /// Override a config key before validation, e.g. --set fluid.viscosity="2 cP"
    /// --set domain.cells=[64,64,64]. The value is read as TOML, else as a string.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

pub fn main(args: CheckArgs) -> i32 {
    match Config::from_file(&args.config, &args.set) {
        Ok(cfg) => {
            if cfg.amr.max_levels <= 1 {
                print!("{}", summary(&cfg));
                return 0;
            }
            match super::check_amr::InitialHierarchy::build(&cfg) {
                Ok(h) => {
                    print!("{}", summary_with(&cfg, Some(&h.view())));
                    0
                }
                Err(e) => {
                    print!("{}", summary(&cfg));
                    eprintln!("error: building the t = 0 hierarchy: {e:#}");
                    1
                }
            }
        }
        Err(e) => {
            super::report_error(&e);
            super::EXIT_INVALID
        }
    }
}

fn vec3(v: [f64; 3], kind: Kind, sys: UnitSystem) -> String {
    let n: Vec<String> = v.iter().map(|x| format_number(*x)).collect();
    match kind.default_unit(sys) {
        "" => format!("[{}]", n.join(", ")),
        u => format!("[{}] {u}", n.join(", ")),
    }
}

fn face_text(bc: &FaceBc, sys: UnitSystem) -> String {
    match bc {
        FaceBc::Wall => "wall (no slip)".into(),
        FaceBc::Periodic => "periodic".into(),
        FaceBc::Traction {
            backflow,
            full: true,
        } => {
            format!(
                "traction (zero traction, backflow beta = {})",
                format_number(*backflow)
            )
        }
        FaceBc::Traction { backflow, .. } => {
            format!(
                "open (do-nothing: -p n + mu du/dn = 0, backflow beta = {})",
                format_number(*backflow)
            )
        }
        FaceBc::Velocity { value, schedule } => {
            let v = match value {
                VelocitySpec::Uniform(u) => format!("velocity {}", vec3(*u, Kind::Velocity, sys)),
                VelocitySpec::Duct { mean } => {
                    format!(
                        "velocity, duct profile with mean {} (into the domain)",
                        format(*mean, Kind::Velocity, sys)
                    )
                }
                VelocitySpec::Paraboloid {
                    peak,
                    radius,
                    center,
                } => format!(
                    "velocity, paraboloid with peak {} (into the domain), radius {} about {}",
                    format(*peak, Kind::Velocity, sys),
                    format(*radius, Kind::Length, sys),
                    vec2(*center, Kind::Length, sys)
                ),
            };
            match schedule {
                Schedule::Constant => v,
                Schedule::Ramp(r) => format!("{v}, ramped over {}", format(*r, Kind::Time, sys)),
                Schedule::CosineDecay(tau) => format!(
                    "{v}, times (1 + cos(pi t / tau)) / 2 until tau = {}, then 0",
                    format(*tau, Kind::Time, sys)
                ),
            }
        }
    }
}

fn structure_text(st: &StructureSpec, sys: UnitSystem) -> String {
    match st {
        StructureSpec::Tube(t) => {
            let sp = &t.spec;
            let layers: Vec<String> = sp
                .layers
                .iter()
                .map(|(r, n)| format!("{r} x {n}"))
                .collect();
            let per_section: usize = sp.layers.iter().map(|(r, n)| r * n).sum();
            let mut text = format!(
                "tube, radius {} to {}, length {}, rings x n_theta {}, n_z {}: {} nodes; \
                 modulus {}, {} springs{}; axis at {}, z from {}",
                format(sp.inner_radius, Kind::Length, sys),
                format(sp.outer_radius, Kind::Length, sys),
                format(sp.length, Kind::Length, sys),
                layers.join(" + "),
                sp.n_z,
                per_section * sp.n_z,
                format(sp.modulus, Kind::Pressure, sys),
                t.options.law.name(),
                if t.options.radial_tension_only {
                    " (radial tension only)"
                } else {
                    ""
                },
                vec2(t.center, Kind::Length, sys),
                format(t.z0, Kind::Length, sys),
            );
            if sp.periodic_z {
                text += ", z-periodic";
            }
            if sp.hold_ends {
                text += &format!(
                    ", ends held (kappa {}, eta {})",
                    format(t.options.target_kappa, Kind::Stiffness, sys),
                    format(t.options.target_eta, Kind::Damping, sys)
                );
            }
            if let Some(ri) = sp.predilate_inner_radius {
                text += &format!(
                    ", pre-dilated to inner radius {}",
                    format(ri, Kind::Length, sys)
                );
            }
            text
        }
        StructureSpec::Esophagus(e) => {
            let sp = &e.spec;
            let rings: usize = sp.layers.iter().map(|l| l.intervals()).sum::<usize>() + 1;
            let per_section: usize = sp
                .layers
                .iter()
                .map(|l| l.intervals() * l.n_theta)
                .sum::<usize>()
                + sp.layers.last().map_or(0, |l| l.n_theta);
            let len = |x: f64| format(x, Kind::Length, sys);
            let muscle = |m: &Option<crate::fiber::MuscleActivation>| match m {
                None => "off".to_string(),
                Some(m) => {
                    let profile = match m.profile {
                        crate::fiber::ActivationProfile::Uniform { a0 } => {
                            format!("uniform a0 {}", format_number(a0))
                        }
                        crate::fiber::ActivationProfile::Gaussian { a0, lambda } => {
                            format!("gaussian a0 {}, lambda {}", format_number(a0), len(lambda))
                        }
                    };
                    format!(
                        "{profile}, c {}, dL {}, t0 {}",
                        format(m.wave.speed, Kind::Velocity, sys),
                        len(m.wave.segment),
                        format(m.wave.t0, Kind::Time, sys)
                    )
                }
            };
            let mut text = format!(
                "esophagus (case {}), lumen radius {}, outer radius {}, length {}, {} rings, \
                 {} nodes a section, n_z {}: {} nodes; {} springs{}; axis at {}, bottom at z = \
                 {}; CM {}; LM {}",
                e.case,
                len(sp.lumen_radius()),
                len(sp.outer_radius()),
                len(sp.length),
                rings,
                per_section,
                sp.n_z(),
                per_section * sp.n_z(),
                e.options.law.name(),
                if e.options.radial_tension_only {
                    " (radial tension only)"
                } else {
                    ""
                },
                vec2(e.center, Kind::Length, sys),
                len(e.z0),
                muscle(&sp.muscles.cm),
                muscle(&sp.muscles.lm),
            );
            if let Some(b) = sp.bolus {
                text += &format!(
                    "; bolus {} over z in [{}, {}] of the tube, widest radius {}",
                    format(b.volume, Kind::Volume, sys),
                    len(b.z_bottom),
                    len(b.z_bottom + b.length),
                    len(b.max_radius(sp.lumen_radius()))
                );
            }
            if let Some(o) = sp.outlet {
                text += &format!(
                    "; lower end open to a lumen radius {} over z in [0, {}]",
                    len(o.radius),
                    len(o.length)
                );
            }
            if sp.hold_top || sp.hold_bottom {
                let ends = match (sp.hold_top, sp.hold_bottom) {
                    (true, true) => "both ends",
                    (true, false) => "top end",
                    _ => "bottom end",
                };
                text += &format!(
                    "; {ends} held (kappa {}, eta {})",
                    format(e.options.target_kappa, Kind::Stiffness, sys),
                    format(e.options.target_eta, Kind::Damping, sys)
                );
            }
            text
        }
        StructureSpec::Ibamr { files, modulus } => {
            let m = match modulus {
                Some(m) => format!("modulus {}", format(*m, Kind::Pressure, sys)),
                None => "no modulus given".to_string(),
            };
            format!(
                "IBAMR files {}.vertex (and .spring, .beam, .target if present), {m}",
                files.display()
            )
        }
    }
}

/// Per layer of the esophagus, the circumferential node spacing `2 pi r / N_theta` of its
/// sparsest (outer) ring at rest and where the bolus is widest (the plane-strain map moves
/// `r` to `sqrt(r^2 + R^2 - a^2)`), against the finest x-y cell size `h` of the config; a
/// layer sparser than `h / 2` there is marked (docs/esophagus.md, "Node sizing").
pub fn esophagus_sizing(cfg: &Config, e: &crate::io::config::EsophagusConfig) -> Vec<String> {
    let sys = cfg.run.units;
    let len = |x: f64| format(x, Kind::Length, sys);
    let dx = cfg.dx();
    let ratio = cfg.amr.total_ratio(cfg.amr.max_levels.saturating_sub(1));
    let h = (dx[0] / ratio[0] as f64).max(dx[1] / ratio[1] as f64);
    let mut out = vec![format!(
        "node spacing around each layer's outer ring, at rest and where the bolus is widest \
         (finest x-y cells {}; nodes sparser than h/2 = {} let fluid through)",
        len(h),
        len(0.5 * h)
    )];
    for (l, layer) in e.spec.layers.iter().enumerate() {
        // the sparsest ring with the layer's N_theta: its outermost own ring
        let r = layer.outer_own_ring(l + 1 == e.spec.layers.len());
        let r_open = e.spec.dilated_radius(r);
        let n = layer.n_theta as f64;
        let s_rest = 2.0 * std::f64::consts::PI * r / n;
        let s_open = 2.0 * std::f64::consts::PI * r_open / n;
        let verdict = if s_open > 0.5 * h {
            let need = e.spec.min_n_theta_at_bolus(l, h);
            format!("WARNING: sparser than h/2 at the bolus (n_theta >= {need} would not be)")
        } else {
            "ok".to_string()
        };
        out.push(format!(
            "{:<3} n_theta {:>4}: {} at rest, {} at the bolus: {verdict}",
            layer.name,
            layer.n_theta,
            len(s_rest),
            len(s_open)
        ));
    }
    out
}

fn vec2(v: [f64; 2], kind: Kind, sys: UnitSystem) -> String {
    let n: Vec<String> = v.iter().map(|x| format_number(*x)).collect();
    match kind.default_unit(sys) {
        "" => format!("[{}]", n.join(", ")),
        u => format!("[{}] {u}", n.join(", ")),
    }
}

fn size_text(b: &bolus_amr::IBox) -> String {
    format!("{}x{}x{}", b.len(0), b.len(1), b.len(2))
}

/// The resolved run as printed by `bolus run` before it starts: [`summary_with`] without the
/// t = 0 hierarchy.
pub fn summary(cfg: &Config) -> String {
    summary_with(cfg, None)
}

/// The resolved run as printed by `bolus check`; with `[amr]`, also the levels and the
/// time-step cost (`check_amr::amr_lines`), with the t = 0 hierarchy `view` when given.
pub fn summary_with(cfg: &Config, view: Option<&HierarchyView>) -> String {
    let sys = cfg.run.units;
    let mut s = String::new();
    let mut line = |label: &str, text: String| {
        let _ = writeln!(s, "{label:<10} {text}");
    };
    let name = match &cfg.run.description {
        Some(d) => format!("{} ({d})", cfg.run.name),
        None => cfg.run.name.clone(),
    };
    line("run", name);
    line("config", cfg.origin.clone());
    let units = match sys.base_si() {
        Some(_) => format!(
            "{sys} (length {}, mass {}, time {})",
            Kind::Length.default_unit(sys),
            Kind::Mass.default_unit(sys),
            Kind::Time.default_unit(sys)
        ),
        None => format!("{sys}"),
    };
    line("units", units);
    let d = &cfg.domain;
    line(
        "domain",
        format!(
            "lo {}, hi {}",
            vec3(d.lo, Kind::Length, sys),
            vec3(d.hi, Kind::Length, sys)
        ),
    );
    let total: i64 = d.cells.iter().product();
    line(
        "cells",
        format!("{} x {} x {} = {total}", d.cells[0], d.cells[1], d.cells[2]),
    );
    let h = cfg.dx();
    let hmin = h.iter().cloned().fold(f64::INFINITY, f64::min);
    let hmax = h.iter().cloned().fold(0.0, f64::max);
    line(
        "spacing",
        format!(
            "dx {}, dy {}, dz {}; cell aspect ratio {}",
            format(h[0], Kind::Length, sys),
            format(h[1], Kind::Length, sys),
            format(h[2], Kind::Length, sys),
            format_number(hmax / hmin)
        ),
    );
    let level = cfg.level();
    let boxes = level.boxes();
    let smallest = boxes
        .iter()
        .min_by_key(|b| b.num_pts())
        .expect("a level has patches");
    let largest = boxes
        .iter()
        .max_by_key(|b| b.num_pts())
        .expect("a level has patches");
    let mbs = d.max_box_size;
    line(
        "level 0",
        format!(
            "{} patches, {} to {} cells each, {} cells (max box {}x{}x{}, blocking factor {})",
            level.num_patches(),
            size_text(smallest),
            size_text(largest),
            level.num_cells(),
            mbs[0],
            mbs[1],
            mbs[2],
            d.blocking_factor
        ),
    );
    for (i, bc) in cfg.boundary.iter().enumerate() {
        let label = if i == 0 { "boundary" } else { "" };
        line(
            label,
            format!("{:<5} {}", FACE_NAMES[i], face_text(bc, sys)),
        );
    }
    if let Some(st) = &cfg.structure {
        line("structure", structure_text(st, sys));
        if let StructureSpec::Esophagus(e) = st {
            for (i, text) in esophagus_sizing(cfg, e).into_iter().enumerate() {
                line(if i == 0 { "sizing" } else { "" }, text);
            }
        }
        line(
            "ib",
            format!(
                "kernel {}, nodes may lie up to {} cells outside a non-periodic side",
                cfg.ib.kernel.name(),
                format_number(cfg.ib.node_tolerance)
            ),
        );
    }
    let nu = cfg.kinematic_viscosity();
    line(
        "fluid",
        format!(
            "density {}, viscosity {} (nu = {})",
            format(cfg.fluid.density, Kind::Density, sys),
            format(cfg.fluid.viscosity, Kind::Viscosity, sys),
            format(nu, Kind::KinematicViscosity, sys)
        ),
    );
    let dt = cfg.dt();
    let t = &cfg.time;
    let source = match cfg.dt_source() {
        DtSource::Config => match cfg.stiffness_dt() {
            Some(limit) => format!(
                "from time.dt; the stiffness rule gives {}",
                format(limit, Kind::Time, sys)
            ),
            None => "from time.dt".to_string(),
        },
        DtSource::Stiffness => format!(
            "= 0.2 h_min sqrt(rho / S_max), the stiffness rule, S_max {}",
            format(
                cfg.structure
                    .as_ref()
                    .and_then(StructureSpec::modulus)
                    .unwrap_or(f64::NAN),
                Kind::Pressure,
                sys
            )
        ),
        DtSource::Cfl => format!(
            "= cfl {} x min(dx) / velocity_scale {}",
            format_number(t.cfl),
            format(t.velocity_scale.unwrap_or(f64::NAN), Kind::Velocity, sys)
        ),
    };
    line(
        "time",
        format!("dt {} ({source})", format(dt, Kind::Time, sys)),
    );
    line(
        "",
        format!(
            "t_end {}, {} steps",
            format(t.t_end, Kind::Time, sys),
            cfg.num_steps()
        ),
    );
    if let Some(u) = t.velocity_scale {
        line(
            "",
            format!(
                "CFL {} and cell Reynolds number {} at velocity_scale {}",
                format_number(u * dt / hmin),
                format_number(u * hmax / nu),
                format(u, Kind::Velocity, sys)
            ),
        );
    }
    let vn = cfg.viscous_number();
    use crate::io::config::EXPLICIT_VISCOUS_MAX;
    let scheme = match crate::driver::fluid_params(cfg).viscous {
        crate::fluid::ViscousScheme::Explicit => "explicit viscosity",
        crate::fluid::ViscousScheme::CrankNicolson => "Crank-Nicolson viscosity",
    };
    let verdict = if vn <= EXPLICIT_VISCOUS_MAX {
        format!("<= {EXPLICIT_VISCOUS_MAX}, the explicit margin: {scheme}")
    } else {
        format!("> {EXPLICIT_VISCOUS_MAX}, beyond the explicit margin: {scheme}")
    };
    line(
        "",
        format!(
            "viscous number nu dt sum(2/h^2) = {} ({verdict})",
            format_number(vn)
        ),
    );
    let sv = &cfg.solver;
    line(
        "solver",
        format!(
            "multigrid to relative residual {}, at most {} V({},{}) cycles",
            format_number(sv.tolerance),
            sv.max_cycles,
            sv.pre,
            sv.post
        ),
    );
    let every = match cfg.output.every {
        0 => "the last step only".to_string(),
        n => format!("every {n} steps"),
    };
    line("output", format!("{}, {every}", cfg.output.dir.display()));
    let bytes = estimated_bytes(&level);
    line(
        "memory",
        format!(
            "{:.2} MiB fluid fields ({} bytes/cell: {FLUID_FIELDS_PER_CELL} f64 fields, {GHOST_WIDTH} ghost cells)",
            bytes as f64 / (1024.0 * 1024.0),
            format_number(bytes as f64 / level.num_cells() as f64)
        ),
    );
    for (label, text) in amr_lines(cfg, view) {
        line(&label, text);
    }
    for w in &cfg.warnings {
        line("warning", w.clone());
    }
    s
}
