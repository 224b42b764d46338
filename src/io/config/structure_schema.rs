//! The `[structure]` and `[ib]` tables of the schema, and their cross-checks against the
//! domain and boundaries (docs/config.md, "[structure]" and "[ib]").

use super::esophagus_schema::{esophagus_section, ESOPHAGUS_KEYS};
use super::reader::{array2, boolean, integer, quantity, string, Ctx, Range, Section};
use super::schema::{length, opt};
use super::*;
use crate::fiber::SpringLaw;
use crate::ib::{DeltaKernel, ALL_KERNELS};
use crate::io::units::{format, format_number, Kind};
use toml::Value;

/// A tube's periodicity against the domain's, and its extent against the domain's sides.
pub(super) fn structure_checks(cfg: &Config, s: &StructureSpec, errors: &mut Vec<KeyError>) {
    if let StructureSpec::Esophagus(e) = s {
        return esophagus_checks(cfg, e, errors);
    }
    let StructureSpec::Tube(t) = s else {
        return;
    };
    let sys = cfg.run.units;
    let len = |x: f64| format(x, Kind::Length, sys);
    let (lo, hi) = (cfg.domain.lo, cfg.domain.hi);
    let periodic = cfg.periodic();
    let lz = hi[2] - lo[2];
    let spec = &t.spec;
    let mut err = |key: &str, value: Option<String>, message: String| {
        errors.push(KeyError {
            key: key.into(),
            value,
            message,
        })
    };
    if spec.periodic_z {
        if !periodic[2] {
            err(
                "structure.periodic_z",
                Some("true".into()),
                format!(
                    "a z-periodic tube needs periodic z faces, but boundary.z_lo is {}",
                    cfg.boundary[4].kind_name()
                ),
            );
        } else if (spec.length - lz).abs() > 1e-9 * lz {
            err(
                "structure.length",
                Some(format_number(spec.length)),
                format!(
                    "a z-periodic tube must span the periodic domain: length must equal \
                     domain.hi[2] - domain.lo[2] = {}",
                    len(lz)
                ),
            );
        }
    } else if periodic[2] && spec.length >= lz {
        err(
            "structure.length",
            Some(format_number(spec.length)),
            format!(
                "must be < the periodic domain's z length {} (or set periodic_z = true with \
                 length = {})",
                len(lz),
                len(lz)
            ),
        );
    }
    // the outermost node radius, pre-dilated if asked
    let r_out = match spec.predilate_inner_radius {
        Some(ri) => crate::analytic::dilation::volume_preserving_radius(
            spec.outer_radius,
            spec.inner_radius,
            ri,
        ),
        None => spec.outer_radius,
    };
    let extent = [
        [t.center[0] - r_out, t.center[0] + r_out],
        [t.center[1] - r_out, t.center[1] + r_out],
        [t.z0, t.z0 + spec.length],
    ];
    for d in 0..3 {
        if periodic[d] {
            continue;
        }
        let tol = 1e-12 * (hi[d] - lo[d]);
        if extent[d][0] < lo[d] - tol || extent[d][1] > hi[d] + tol {
            let axis = ["x", "y", "z"][d];
            err(
                "structure",
                None,
                format!(
                    "the tube does not fit in the domain: its nodes span {axis} in [{}, {}] \
                     (outer radius {} about center = [{}, {}], z0 = {}, length = {}), but the \
                     domain's {axis} range is [{}, {}]",
                    len(extent[d][0]),
                    len(extent[d][1]),
                    len(r_out),
                    format_number(t.center[0]),
                    format_number(t.center[1]),
                    format_number(t.z0),
                    format_number(spec.length),
                    len(lo[d]),
                    len(hi[d])
                ),
            );
        }
    }
}

/// The esophagus at its widest (the bolus's wall, [`crate::model::esophagus::EsophagusSpec::max_outer_radius`]) and
/// its length against the domain's non-periodic sides, with a margin of two cells of level 0
/// for the kernel's support.
fn esophagus_checks(cfg: &Config, e: &EsophagusConfig, errors: &mut Vec<KeyError>) {
    let sys = cfg.run.units;
    let len = |x: f64| format(x, Kind::Length, sys);
    let (lo, hi) = (cfg.domain.lo, cfg.domain.hi);
    let periodic = cfg.periodic();
    let r = e.spec.max_outer_radius();
    let extent = [
        [e.center[0] - r, e.center[0] + r],
        [e.center[1] - r, e.center[1] + r],
        [e.z0, e.z0 + e.spec.length],
    ];
    for d in 0..3 {
        if periodic[d] {
            continue;
        }
        let h = (hi[d] - lo[d]) / cfg.domain.cells[d] as f64;
        if extent[d][0] < lo[d] + 2.0 * h || extent[d][1] > hi[d] - 2.0 * h {
            let axis = ["x", "y", "z"][d];
            errors.push(KeyError {
                key: "structure".into(),
                value: None,
                message: format!(
                    "the esophagus does not fit in the domain with two cells to spare: its \
                     nodes span {axis} in [{}, {}] (outer radius {} where the bolus is widest, \
                     center = [{}, {}], z0 = {}, length = {}), the domain's {axis} range is \
                     [{}, {}] with cells of {}",
                    len(extent[d][0]),
                    len(extent[d][1]),
                    len(r),
                    format_number(e.center[0]),
                    format_number(e.center[1]),
                    format_number(e.z0),
                    format_number(e.spec.length),
                    len(lo[d]),
                    len(hi[d]),
                    len(h)
                ),
            });
        }
    }
}

const TUBE_KEYS: [&str; 16] = [
    "kind",
    "inner_radius",
    "thickness",
    "length",
    "layers",
    "n_z",
    "modulus",
    "law",
    "radial_tension_only",
    "periodic_z",
    "hold_ends",
    "target_kappa",
    "target_eta",
    "predilate_inner_radius",
    "center",
    "z0",
];
const IBAMR_KEYS: [&str; 3] = ["kind", "files", "modulus"];

/// `[structure]`: `Some(None)` when absent, `None` when invalid.
pub(super) fn structure_section(
    ctx: &mut Ctx,
    v: Option<&Value>,
    dir: &Path,
    domain: Option<&Domain>,
    amr: Option<&AmrSection>,
) -> Option<Option<StructureSpec>> {
    let Some(v) = v else {
        return Some(None);
    };
    let Value::Table(t) = v else {
        Section::new(ctx, "structure", Some(v), &[]);
        return None;
    };
    const KINDS: &str = "\"tube\" (a generated fiber tube), \"esophagus\" (the five-layer \
                         esophagus of Kou et al. 2015) or \"ibamr\" (IBAMR structure files)";
    let kind = match t.get("kind") {
        None => {
            ctx.error(
                "structure.kind",
                None,
                format!("missing; required: {KINDS}"),
            );
            return None;
        }
        Some(k) => string(ctx, "structure.kind", k, KINDS)?,
    };
    match kind {
        "tube" => {
            let sec = Section::new(ctx, "structure", Some(v), &TUBE_KEYS);
            tube_section(ctx, &sec, domain).map(|t| Some(StructureSpec::Tube(t)))
        }
        "esophagus" => {
            let sec = Section::new(ctx, "structure", Some(v), &ESOPHAGUS_KEYS);
            esophagus_section(ctx, &sec, domain, amr).map(|e| Some(StructureSpec::Esophagus(e)))
        }
        "ibamr" => {
            let sec = Section::new(ctx, "structure", Some(v), &IBAMR_KEYS);
            ibamr_section(ctx, &sec, dir).map(Some)
        }
        _ => {
            ctx.error("structure.kind", t.get("kind"), format!("must be {KINDS}"));
            None
        }
    }
}

fn tube_section(ctx: &mut Ctx, sec: &Section, domain: Option<&Domain>) -> Option<TubeConfig> {
    let pos_length =
        |ctx: &mut Ctx, k: &str, v: &Value| quantity(ctx, k, v, Kind::Length, Range::POSITIVE);
    let flag = |ctx: &mut Ctx, k: &str| opt(ctx, sec, k, false, boolean);
    let inner_radius = opt(ctx, sec, "inner_radius", 1.0, pos_length);
    let thickness = sec
        .req(ctx, "thickness", "the wall thickness b - a, a length > 0")
        .and_then(|v| pos_length(ctx, &sec.key("thickness"), v));
    let tube_length = sec
        .req(ctx, "length", "the tube's length along z, a length > 0")
        .and_then(|v| pos_length(ctx, &sec.key("length"), v));
    let layers = sec
        .req(
            ctx,
            "layers",
            "[[rings, n_theta], ...] from the inside out, e.g. [[6, 64], [4, 128]]",
        )
        .and_then(|v| layers(ctx, &sec.key("layers"), v));
    let periodic_z = flag(ctx, "periodic_z");
    let n_z = sec
        .req(
            ctx,
            "n_z",
            "the number of cross-sections (node rings along z)",
        )
        .and_then(|v| {
            let key = sec.key("n_z");
            let min = if periodic_z == Some(true) { 3.0 } else { 4.0 };
            let what = if min == 3.0 {
                ""
            } else {
                " (3 when periodic_z)"
            };
            let n = integer(ctx, &key, v, Range::closed(min, 1e6));
            if n.is_none() && !what.is_empty() {
                if let Some(e) = ctx.errors.last_mut() {
                    e.message.push_str(what);
                }
            }
            n
        });
    let modulus = sec
        .req(
            ctx,
            "modulus",
            "the fibers' Young's modulus S, a pressure > 0",
        )
        .and_then(|v| quantity(ctx, &sec.key("modulus"), v, Kind::Pressure, Range::POSITIVE));
    let law = spring_law(ctx, sec);
    let radial_tension_only = flag(ctx, "radial_tension_only");
    let hold_ends = flag(ctx, "hold_ends");
    let held = hold_ends == Some(true);
    if held && periodic_z == Some(true) {
        ctx.error(
            &sec.key("hold_ends"),
            sec.get("hold_ends"),
            "a z-periodic tube (periodic_z = true) has no end faces to hold",
        );
    }
    let tether = |ctx: &mut Ctx, k: &str, kind: Kind, required: bool| match sec.get(k) {
        Some(v) if !held => {
            ctx.error(&sec.key(k), Some(v), "only used with hold_ends = true");
            None
        }
        Some(v) => quantity(ctx, &sec.key(k), v, kind, Range::NON_NEGATIVE),
        None if held && required => {
            ctx.error(
                &sec.key(k),
                None,
                "missing; required with hold_ends = true: the tether stiffness kappa of the \
                 end nodes (force per length, >= 0)",
            );
            None
        }
        None => Some(0.0),
    };
    let target_kappa = tether(ctx, "target_kappa", Kind::Stiffness, true);
    let target_eta = tether(ctx, "target_eta", Kind::Damping, false);
    let predilate = opt(ctx, sec, "predilate_inner_radius", None, |ctx, k, v| {
        pos_length(ctx, k, v).map(Some)
    });
    let center = opt(ctx, sec, "center", [0.0; 2], |ctx, k, v| {
        array2(ctx, k, v, "lengths (the axis's x and y)", length)
    });
    let z0 = opt(ctx, sec, "z0", domain.map_or(0.0, |d| d.lo[2]), length);
    let (a, thickness) = (inner_radius?, thickness?);
    Some(TubeConfig {
        spec: TubeSpec {
            inner_radius: a,
            outer_radius: a + thickness,
            length: tube_length?,
            layers: layers?,
            n_z: n_z? as usize,
            modulus: modulus?,
            periodic_z: periodic_z?,
            hold_ends: hold_ends?,
            predilate_inner_radius: predilate?,
        },
        options: TubeStructureOptions {
            law: law?,
            radial_tension_only: radial_tension_only?,
            target_kappa: target_kappa?,
            target_eta: target_eta?,
        },
        center: center?,
        z0: z0?,
    })
}

/// `law`: `"linear"` (the default) or `"appendix"`.
pub(super) fn spring_law(ctx: &mut Ctx, sec: &Section) -> Option<SpringLaw> {
    opt(ctx, sec, "law", SpringLaw::Linear, |ctx, k, v| {
        let what = "\"linear\" (paper eq. sp1) or \"appendix\" (the Appendix-A law)";
        let s = string(ctx, k, v, what)?;
        let law = SpringLaw::from_name(s);
        if law.is_none() {
            ctx.error(k, Some(v), format!("must be {what}"));
        }
        law
    })
}

/// `[[rings, n_theta], ...]`: at least 2 rings in all, `n_theta >= 3`, each group's `n_theta`
/// a multiple of the previous one's.
fn layers(ctx: &mut Ctx, key: &str, v: &Value) -> Option<Vec<(usize, usize)>> {
    const FORM: &str = "an array of [rings, n_theta] pairs of integers, inner group first, e.g. \
                        [[6, 64], [4, 128]]";
    let Value::Array(groups) = v else {
        ctx.error(key, Some(v), format!("must be {FORM}"));
        return None;
    };
    if groups.is_empty() {
        ctx.error(key, Some(v), format!("must be {FORM}"));
        return None;
    }
    let mut out = Vec::new();
    let mut ok = true;
    for (i, g) in groups.iter().enumerate() {
        let k = format!("{key}[{i}]");
        let Some([r, n]) = g
            .as_array()
            .and_then(|a| <&[Value; 2]>::try_from(a.as_slice()).ok())
        else {
            ctx.error(&k, Some(g), "must be [rings, n_theta], two integers");
            ok = false;
            continue;
        };
        let rings = integer(ctx, &format!("{k}[0]"), r, Range::closed(1.0, 1e6));
        let n_theta = integer(ctx, &format!("{k}[1]"), n, Range::closed(3.0, 1e7));
        match (rings, n_theta) {
            (Some(r), Some(n)) => out.push((r as usize, n as usize)),
            _ => ok = false,
        }
    }
    if !ok {
        return None;
    }
    for i in 1..out.len() {
        let (inner, outer) = (out[i - 1].1, out[i].1);
        if outer % inner != 0 {
            ctx.error(
                &format!("{key}[{i}][1]"),
                Some(&Value::Integer(outer as i64)),
                format!(
                    "must be a multiple of the previous group's n_theta = {inner} (radial \
                     springs cross the interface at the coarse angles)"
                ),
            );
            return None;
        }
    }
    let rings: usize = out.iter().map(|g| g.0).sum();
    if rings < 2 {
        ctx.error(
            key,
            Some(v),
            "must have at least 2 rings in all (the wall needs an inner and an outer ring)",
        );
        return None;
    }
    Some(out)
}

fn ibamr_section(ctx: &mut Ctx, sec: &Section, dir: &Path) -> Option<StructureSpec> {
    let files = sec
        .req(
            ctx,
            "files",
            "the path stem of the IBAMR files (stem.vertex, stem.spring, ...), relative to the \
             config's directory",
        )
        .and_then(|v| {
            let key = sec.key("files");
            let s = string(ctx, &key, v, "a path stem")?;
            if s.is_empty() {
                ctx.error(&key, Some(v), "must be a non-empty path stem");
                return None;
            }
            let path = dir.join(s);
            let mut vertex = path.clone().into_os_string();
            vertex.push(".vertex");
            if !Path::new(&vertex).is_file() {
                ctx.error(
                    &key,
                    Some(v),
                    format!(
                        "no vertex file {} (files is the stem of stem.vertex, stem.spring, \
                         stem.beam, stem.target, relative to the config's directory {})",
                        Path::new(&vertex).display(),
                        dir.display()
                    ),
                );
                return None;
            }
            Some(path)
        });
    let modulus = opt(ctx, sec, "modulus", None, |ctx, k, v| {
        quantity(ctx, k, v, Kind::Pressure, Range::POSITIVE).map(Some)
    });
    Some(StructureSpec::Ibamr {
        files: files?,
        modulus: modulus?,
    })
}

pub(super) fn ib_section(ctx: &mut Ctx, v: Option<&Value>) -> Option<IbSection> {
    let sec = Section::new(ctx, "ib", v, &["kernel", "node_tolerance"]);
    let names = ALL_KERNELS.map(|k| k.name()).join(", ");
    let kernel = opt(ctx, &sec, "kernel", Kernel::default(), |ctx, k, v| {
        let s = string(ctx, k, v, &names)?;
        let kernel = Kernel::from_name(s).ok();
        if kernel.is_none() {
            ctx.error(
                k,
                Some(v),
                format!("must be one of {names} (IBAMR's names)"),
            );
        }
        kernel
    });
    let node_tolerance = opt(ctx, &sec, "node_tolerance", 1.0, |ctx, k, v| {
        quantity(ctx, k, v, Kind::Dimensionless, Range::NON_NEGATIVE)
    });
    Some(IbSection {
        kernel: kernel?,
        node_tolerance: node_tolerance?,
    })
}
