//! `[structure] kind = "esophagus"`: the paper's five-layer esophagus with its case's defaults,
//! every radius, spacing, modulus, activation parameter and the bolus a key
//! (docs/config.md, "[structure] kind = \"esophagus\""; docs/esophagus.md).

use super::reader::{array2, boolean, integer, quantity, string, Ctx, Range, Section};
use super::schema::{length, opt};
use super::structure_schema::spring_law;
use super::{AmrSection, Domain, EsophagusConfig};
use crate::fiber::activation::{ActivationProfile, ActivationWave, ActiveStrain, MuscleActivation};
use crate::io::units::{convert_between, Kind, UnitSystem};
use crate::model::esophagus::{
    paper_case, BolusSpec, EsophagusStructureOptions, OutletSpec, PAPER_LAYERS,
};
use toml::Value;

pub(super) const ESOPHAGUS_KEYS: [&str; 18] = [
    "kind",
    "case",
    "length",
    "dz",
    "helix_angle",
    "law",
    "radial_tension_only",
    "hold_top",
    "hold_bottom",
    "target_kappa",
    "target_eta",
    "center",
    "z0",
    "layers",
    "bolus",
    "outlet",
    "cm",
    "lm",
];
const LAYER_KEYS: [&str; 8] = [
    "inner_radius",
    "outer_radius",
    "dr",
    "n_theta",
    "radial",
    "circumferential",
    "axial",
    "beam",
];
const HELICAL_KEY: &str = "helical";
const MUSCLE_KEYS: [&str; 8] = [
    "profile", "a0", "speed", "segment", "t0", "lambda", "start", "strain",
];

/// Reads the esophagus section `sec`; defaults are the paper's case (`case`, 1 by default)
/// converted from mm, g, s to the run's unit system.
pub(super) fn esophagus_section(
    ctx: &mut Ctx,
    sec: &Section,
    domain: Option<&Domain>,
    amr: Option<&AmrSection>,
) -> Option<EsophagusConfig> {
    let sys = ctx.sys?;
    if sys == UnitSystem::Nondimensional {
        ctx.error(
            "run.units",
            Some(&Value::String("nondimensional".into())),
            "an esophagus has physical defaults (mm, kPa, cP): set run.units to \"mm-g-s\", \
             \"cgs\" or \"si\"",
        );
        return None;
    }
    let case = opt(ctx, sec, "case", 1, |ctx, k, v| {
        integer(ctx, k, v, Range::closed(1.0, 3.0))
    })?;
    let mut spec = paper_case(case as u8).expect("case in 1..=3");
    // the paper's mm-g-s values in the run's units
    let conv = |x: f64, kind: Kind| convert_between(x, kind, UnitSystem::MmGS, sys);
    spec.length = conv(spec.length, Kind::Length);
    spec.dz = conv(spec.dz, Kind::Length);
    for l in &mut spec.layers {
        l.inner_radius = conv(l.inner_radius, Kind::Length);
        l.outer_radius = conv(l.outer_radius, Kind::Length);
        l.dr = conv(l.dr, Kind::Length);
        let m = &mut l.moduli;
        for s in [
            &mut m.radial,
            &mut m.circumferential,
            &mut m.axial,
            &mut m.beam,
            &mut m.helical,
        ] {
            *s = conv(*s, Kind::Pressure);
        }
    }
    for m in [&mut spec.muscles.cm, &mut spec.muscles.lm]
        .into_iter()
        .flatten()
    {
        m.wave.speed = conv(m.wave.speed, Kind::Velocity);
        m.wave.segment = conv(m.wave.segment, Kind::Length);
        if let ActivationProfile::Gaussian { lambda, .. } = &mut m.profile {
            *lambda = conv(*lambda, Kind::Length);
        }
    }
    let pos_length =
        |ctx: &mut Ctx, k: &str, v: &Value| quantity(ctx, k, v, Kind::Length, Range::POSITIVE);
    let mut ok = true;
    if let Some(v) = sec.get("length") {
        set(
            pos_length(ctx, &sec.key("length"), v),
            &mut spec.length,
            &mut ok,
        );
    }
    if let Some(v) = sec.get("dz") {
        set(pos_length(ctx, &sec.key("dz"), v), &mut spec.dz, &mut ok);
    }
    if let Some(v) = sec.get("helix_angle") {
        let deg = quantity(
            ctx,
            &sec.key("helix_angle"),
            v,
            Kind::Dimensionless,
            Range {
                lo: Some((0.0, false)),
                hi: Some((90.0, false)),
            },
        );
        let mut a = spec.helix_angle.to_degrees();
        set(deg, &mut a, &mut ok);
        spec.helix_angle = a.to_radians();
    }
    // layers: [structure.layers.IM] ... ; an inner_radius only on the first (the lumen)
    let layers_sec = Section::new(ctx, &sec.key("layers"), sec.get("layers"), &PAPER_LAYERS);
    let mut prev_outer = None;
    let mut auto_n_theta = Vec::new();
    for (li, layer) in spec.layers.iter_mut().enumerate() {
        let name = layer.name.clone();
        let mut keys: Vec<&str> = LAYER_KEYS.to_vec();
        keys.push(HELICAL_KEY);
        if li > 0 {
            keys.retain(|k| *k != "inner_radius");
        }
        let ls = Section::new(ctx, &layers_sec.key(&name), layers_sec.get(&name), &keys);
        if let Some(b) = prev_outer {
            layer.inner_radius = b;
        }
        for (key, slot) in [
            ("inner_radius", &mut layer.inner_radius),
            ("outer_radius", &mut layer.outer_radius),
            ("dr", &mut layer.dr),
        ] {
            if let Some(v) = ls.get(key) {
                let x = pos_length(ctx, &ls.key(key), v);
                match x {
                    Some(x) => *slot = x,
                    None => ok = false,
                }
            }
        }
        if layer.outer_radius <= layer.inner_radius {
            ctx.error(
                &ls.key("outer_radius"),
                ls.get("outer_radius"),
                format!(
                    "must be > the layer's inner radius {} (the previous layer's outer radius)",
                    layer.inner_radius
                ),
            );
            ok = false;
        }
        prev_outer = Some(layer.outer_radius);
        match ls.get("n_theta") {
            Some(Value::String(a)) if a == "auto" => auto_n_theta.push(li),
            Some(v @ Value::String(_)) => {
                ctx.error(
                    &ls.key("n_theta"),
                    Some(v),
                    "must be an integer in [3, 1e6] or \"auto\" (sized for the bolus's widest)",
                );
                ok = false;
            }
            Some(v) => match integer(ctx, &ls.key("n_theta"), v, Range::closed(3.0, 1e6)) {
                Some(n) => layer.n_theta = n as usize,
                None => ok = false,
            },
            None => {}
        }
        let m = &mut layer.moduli;
        let axial_given = ls.get("axial").is_some();
        for (key, slot) in [
            ("radial", &mut m.radial),
            ("circumferential", &mut m.circumferential),
            ("axial", &mut m.axial),
            ("beam", &mut m.beam),
            ("helical", &mut m.helical),
        ] {
            if let Some(v) = ls.get(key) {
                match quantity(ctx, &ls.key(key), v, Kind::Pressure, Range::NON_NEGATIVE) {
                    Some(x) => *slot = x,
                    None => ok = false,
                }
            }
        }
        // beams bend with the axial fibers unless given
        if axial_given && ls.get("beam").is_none() && m.helical == 0.0 {
            m.beam = m.axial;
        }
    }
    // muscles
    let tube_length = spec.length;
    for (name, layer) in [("cm", 3usize), ("lm", 4usize)] {
        let ms = Section::new(ctx, &sec.key(name), sec.get(name), &MUSCLE_KEYS);
        let default = if name == "cm" {
            spec.muscles.cm
        } else {
            spec.muscles.lm
        };
        let law = muscle(ctx, &ms, default, tube_length, layer == 3);
        match law {
            Some(l) if name == "cm" => spec.muscles.cm = l,
            Some(l) => spec.muscles.lm = l,
            None => ok = false,
        }
    }
    // bolus
    if let Some(v) = sec.get("bolus") {
        let bs = Section::new(
            ctx,
            &sec.key("bolus"),
            Some(v),
            &["volume", "length", "z_bottom"],
        );
        let volume = bs
            .req(
                ctx,
                "volume",
                "the volume added to the resting lumen, e.g. \"1 mL\"",
            )
            .and_then(|v| quantity(ctx, &bs.key("volume"), v, Kind::Volume, Range::NON_NEGATIVE));
        let blen = bs
            .req(ctx, "length", "the bolus's axial extent, a length > 0")
            .and_then(|v| pos_length(ctx, &bs.key("length"), v));
        let z_bottom = bs
            .req(
                ctx,
                "z_bottom",
                "the reference height of the bolus's lower end above the tube's bottom end",
            )
            .and_then(|v| {
                quantity(
                    ctx,
                    &bs.key("z_bottom"),
                    v,
                    Kind::Length,
                    Range::NON_NEGATIVE,
                )
            });
        match (volume, blen, z_bottom) {
            (Some(volume), Some(length), Some(z_bottom)) => {
                if z_bottom + length > spec.length * (1.0 + 1e-12) {
                    ctx.error(
                        &bs.key("z_bottom"),
                        bs.get("z_bottom"),
                        format!(
                            "z_bottom + length = {} must be <= the tube's length {}",
                            z_bottom + length,
                            spec.length
                        ),
                    );
                    ok = false;
                }
                spec.bolus = Some(BolusSpec {
                    volume,
                    length,
                    z_bottom,
                });
            }
            _ => ok = false,
        }
    }
    // an open lower end
    if let Some(v) = sec.get("outlet") {
        let os = Section::new(ctx, &sec.key("outlet"), Some(v), &["radius", "length"]);
        let a = spec.lumen_radius();
        let radius = os
            .req(
                ctx,
                "radius",
                "the lumen's rest radius at the bottom end, a length > the lumen radius",
            )
            .and_then(|v| {
                quantity(
                    ctx,
                    &os.key("radius"),
                    v,
                    Kind::Length,
                    Range {
                        lo: Some((a, false)),
                        hi: None,
                    },
                )
            });
        let olen = os
            .req(
                ctx,
                "length",
                "the opening's axial extent from the bottom end, a length in (0, tube length]",
            )
            .and_then(|v| {
                quantity(
                    ctx,
                    &os.key("length"),
                    v,
                    Kind::Length,
                    Range::open_closed(0.0, spec.length),
                )
            });
        match (radius, olen) {
            (Some(radius), Some(length)) => spec.outlet = Some(OutletSpec { radius, length }),
            _ => ok = false,
        }
    }
    // n_theta = "auto": sized for the bolus's widest on the finest cells
    if !auto_n_theta.is_empty() {
        match finest_xy_cell(domain, amr) {
            Some(h) => {
                for &l in &auto_n_theta {
                    spec.layers[l].n_theta = spec.n_theta_for_dilation(l, h);
                }
            }
            None => ok = false, // the domain or [amr] is invalid, reported there
        }
    }
    for (i, w) in spec.layers.windows(2).enumerate() {
        let (p, q) = (w[0].n_theta, w[1].n_theta);
        if p.max(q) % p.min(q) != 0 {
            ctx.error(
                &layers_sec.key(&format!("{}.n_theta", w[1].name)),
                Some(&Value::Integer(q as i64)),
                format!(
                    "must be a multiple or a divisor of layer {}'s n_theta = {p} (radial springs \
                     cross the interface at the coarser ring's angles)",
                    spec.layers[i].name
                ),
            );
            ok = false;
        }
    }
    let law = spring_law(ctx, sec);
    let radial_tension_only = opt(ctx, sec, "radial_tension_only", true, boolean);
    let hold_top = opt(ctx, sec, "hold_top", true, boolean);
    let hold_bottom = opt(ctx, sec, "hold_bottom", false, boolean);
    let held = hold_top == Some(true) || hold_bottom == Some(true);
    for k in ["target_kappa", "target_eta"] {
        if let (Some(v), Some(false), Some(false)) = (sec.get(k), hold_top, hold_bottom) {
            ctx.error(
                &sec.key(k),
                Some(v),
                "only used with hold_top or hold_bottom = true",
            );
            ok = false;
        }
    }
    let target_kappa = match (sec.get("target_kappa"), held) {
        (Some(_), false) => Some(0.0), // reported above
        (Some(v), true) => quantity(
            ctx,
            &sec.key("target_kappa"),
            v,
            Kind::Stiffness,
            Range::POSITIVE,
        ),
        (None, true) => {
            ctx.error(
                &sec.key("target_kappa"),
                None,
                "missing; required with hold_top = true (the default) or hold_bottom = true: \
                 the tether stiffness kappa of the held end's nodes, a force per length > 0",
            );
            None
        }
        (None, false) => Some(0.0),
    };
    let target_eta = opt(ctx, sec, "target_eta", 0.0, |ctx, k, v| {
        quantity(ctx, k, v, Kind::Damping, Range::NON_NEGATIVE)
    });
    let center = opt(ctx, sec, "center", [0.0; 2], |ctx, k, v| {
        array2(ctx, k, v, "lengths (the axis's x and y)", length)
    });
    let z0 = opt(ctx, sec, "z0", domain.map_or(0.0, |d| d.lo[2]), length);
    if spec.dz > spec.length / 3.0 {
        ctx.error(
            &sec.key("dz"),
            sec.get("dz"),
            format!("must be <= length / 3 = {}", spec.length / 3.0),
        );
        ok = false;
    }
    spec.hold_top = hold_top?;
    spec.hold_bottom = hold_bottom?;
    if !ok {
        return None;
    }
    Some(EsophagusConfig {
        case: case as u8,
        spec,
        options: EsophagusStructureOptions {
            law: law?,
            radial_tension_only: radial_tension_only?,
            target_kappa: target_kappa?,
            target_eta: target_eta?,
        },
        center: center?,
        z0: z0?,
    })
}

/// `[structure.cm]` / `[structure.lm]`: `profile = "uniform" | "gaussian" | "off"`, `a0` in
/// [0, 1), `speed` > 0, `segment` > 0, `t0`, `lambda` > 0 (gaussian), `start` in (0, L] (the
/// reference height where the wave's front starts at `t0`, the paper's `L` by default),
/// `strain = "active" | "reference"` ([`ActiveStrain`]); defaults the case's.
/// `Some(None)`: switched off; `None`: invalid.
fn muscle(
    ctx: &mut Ctx,
    ms: &Section,
    default: Option<MuscleActivation>,
    tube_length: f64,
    circular: bool,
) -> Option<Option<MuscleActivation>> {
    let mut law = default?;
    law.wave.length = tube_length;
    const PROFILES: &str = "\"uniform\", \"gaussian\" or \"off\"";
    let profile = opt(ctx, ms, "profile", None, |ctx, k, v| {
        let s = string(ctx, k, v, PROFILES)?;
        match s {
            "uniform" | "gaussian" | "off" => Some(Some(s.to_string())),
            _ => {
                ctx.error(k, Some(v), format!("must be {PROFILES}"));
                None
            }
        }
    })?;
    if profile.as_deref() == Some("off") {
        return Some(None);
    }
    const STRAINS: &str = "\"active\", \"active-rest\" or \"reference\"";
    let strain = opt(ctx, ms, "strain", None, |ctx, k, v| {
        match string(ctx, k, v, STRAINS)? {
            "active" => Some(Some(ActiveStrain::Active)),
            "active-rest" => Some(Some(ActiveStrain::ActiveRest)),
            "reference" => Some(Some(ActiveStrain::Reference)),
            _ => {
                ctx.error(k, Some(v), format!("must be {STRAINS}"));
                None
            }
        }
    })?;
    if let Some(strain) = strain {
        law.strain = strain;
    }
    let (mut a0, mut lambda) = match law.profile {
        ActivationProfile::Uniform { a0 } => (a0, None),
        ActivationProfile::Gaussian { a0, lambda } => (a0, Some(lambda)),
    };
    let mut ok = true;
    if let Some(v) = ms.get("a0") {
        match quantity(
            ctx,
            &ms.key("a0"),
            v,
            Kind::Dimensionless,
            Range {
                lo: Some((0.0, true)),
                hi: Some((1.0, false)),
            },
        ) {
            Some(x) => a0 = x,
            None => ok = false,
        }
    }
    let mut wave: ActivationWave = law.wave;
    for (key, slot, kind, range) in [
        ("speed", &mut wave.speed, Kind::Velocity, Range::POSITIVE),
        ("segment", &mut wave.segment, Kind::Length, Range::POSITIVE),
        ("t0", &mut wave.t0, Kind::Time, Range::ANY),
    ] {
        if let Some(v) = ms.get(key) {
            match quantity(ctx, &ms.key(key), v, kind, range) {
                Some(x) => *slot = x,
                None => ok = false,
            }
        }
    }
    if let Some(v) = ms.get("start") {
        match quantity(
            ctx,
            &ms.key("start"),
            v,
            Kind::Length,
            Range::open_closed(0.0, tube_length),
        ) {
            Some(x) => wave.length = x,
            None => ok = false,
        }
    }
    let gaussian = match profile.as_deref() {
        Some(p) => p == "gaussian",
        None => lambda.is_some(),
    };
    if let Some(v) = ms.get("lambda") {
        if !gaussian {
            ctx.error(
                &ms.key("lambda"),
                Some(v),
                "only used with profile = \"gaussian\"",
            );
            ok = false;
        } else {
            match quantity(ctx, &ms.key("lambda"), v, Kind::Length, Range::POSITIVE) {
                Some(x) => lambda = Some(x),
                None => ok = false,
            }
        }
    }
    if gaussian && lambda.is_none() {
        ctx.error(
            &ms.key("lambda"),
            None,
            format!(
                "missing; required with profile = \"gaussian\": the Gaussian's width, a length \
                 > 0 (the paper's case 2: 10 mm) for the {} muscle",
                if circular { "circular" } else { "longitudinal" }
            ),
        );
        ok = false;
    }
    if !ok {
        return None;
    }
    law.wave = wave;
    law.profile = match (gaussian, lambda) {
        (true, Some(lambda)) => ActivationProfile::Gaussian { a0, lambda },
        _ => ActivationProfile::Uniform { a0 },
    };
    Some(Some(law))
}

/// `*slot = x` when read, else marks the section invalid.
fn set(x: Option<f64>, slot: &mut f64, ok: &mut bool) {
    match x {
        Some(x) => *slot = x,
        None => *ok = false,
    }
}

/// The finest level's larger x-y cell size, `max(dx, dy) / ratio` (the `h` of
/// [`crate::model::esophagus::EsophagusSpec::n_theta_for_dilation`] and `bolus check`'s
/// sizing).
fn finest_xy_cell(domain: Option<&Domain>, amr: Option<&AmrSection>) -> Option<f64> {
    let (d, a) = (domain?, amr?);
    let ratio = a.total_ratio(a.max_levels.saturating_sub(1));
    let h = |k: usize| (d.hi[k] - d.lo[k]) / d.cells[k] as f64 / ratio[k] as f64;
    Some(h(0).max(h(1)))
}
