use super::*;

const CAVITY: &str = include_str!("../../../configs/cavity.toml");
const DUCT: &str = include_str!("../../../configs/duct.toml");

pub(super) fn load(text: &str, overrides: &[&str]) -> Result<Config, ConfigError> {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Config::from_str(text, "test.toml", &o)
}

/// The single error's text for an invalid config.
pub(super) fn error_of(text: &str, overrides: &[&str]) -> String {
    match load(text, overrides) {
        Ok(_) => panic!("config was accepted"),
        Err(e) => e.to_string(),
    }
}

pub(super) fn replace(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "{from} not in config");
    text.replacen(from, to, 1)
}

#[test]
fn cavity_loads_and_resolves() {
    let c = load(CAVITY, &[]).unwrap();
    assert_eq!(c.run.name, "cavity");
    assert_eq!(c.run.units, UnitSystem::Cgs);
    // manometry defaults: 1 cm and 10 ms in the run's units; plots on
    assert_eq!(
        (c.output.manometry_spacing, c.output.manometry_interval),
        (1.0, 0.01)
    );
    assert!(c.output.plots);
    assert_eq!(c.domain.cells, [32, 32, 32]);
    assert_eq!(c.domain.hi, [1.0; 3]);
    assert_eq!(c.domain.max_box_size, [16; 3]);
    assert_eq!(c.fluid.density, 1.0);
    assert!((c.fluid.viscosity - 0.01).abs() < 1e-15);
    let re = c.fluid.density * 1.0 * 1.0 / c.fluid.viscosity;
    assert!((re - 100.0).abs() < 1e-9, "Re = {re}");
    assert_eq!(c.dt_source(), DtSource::Cfl);
    assert_eq!(c.dt(), 0.5 / 32.0);
    assert_eq!(c.num_steps(), 128);
    assert_eq!(
        c.boundary[5],
        FaceBc::Velocity {
            value: VelocitySpec::Uniform([1.0, 0.0, 0.0]),
            schedule: Schedule::Constant
        }
    );
    assert!(c.boundary[..5].iter().all(|f| *f == FaceBc::Wall));
    assert_eq!(c.output.every, 20);
    assert_eq!(c.periodic(), [false; 3]);
    assert!(c.warnings.is_empty(), "{:?}", c.warnings);
    let level = c.level();
    assert_eq!(level.num_patches(), 8);
    assert_eq!(level.num_cells(), 32768);
    assert_eq!(
        estimated_bytes(&level),
        8 * 20 * 20 * 20 * FLUID_FIELDS_PER_CELL as u64 * 8
    );
}

#[test]
fn builtin_default_is_the_esophagus_demo() {
    let c = Config::builtin_default(&[]).unwrap();
    assert_eq!(c.run.name, "esophagus-demo");
    assert!(c.structure.is_some());
    assert_eq!(c.origin, DEFAULT_CONFIG_ORIGIN);
}

#[test]
fn duct_loads_and_resolves() {
    let c = load(DUCT, &[]).unwrap();
    assert_eq!(c.run.units, UnitSystem::Nondimensional);
    assert_eq!(c.domain.cells, [192, 32, 32]);
    assert_eq!(c.domain.lo, [0.0, -0.5, -0.5]);
    assert_eq!(c.dt_source(), DtSource::Config);
    assert_eq!(c.num_steps(), 429);
    assert_eq!(
        c.boundary[0],
        FaceBc::Velocity {
            value: VelocitySpec::Duct { mean: 1.0 },
            schedule: Schedule::Constant
        }
    );
    assert_eq!(
        c.boundary[1],
        FaceBc::Traction {
            backflow: 1.0,
            full: true
        }
    );
    assert_eq!(c.output.dir, PathBuf::from("out/duct"));
    assert_eq!(c.level().num_patches(), 6);
    let centre = c.face_velocity(0, [0.0, 0.0, 0.0], 1.0).unwrap();
    assert!(
        (centre[0] - 0.07367135227 / 0.03514425374).abs() < 1e-6,
        "{centre:?}"
    );
    assert_eq!(c.face_velocity(0, [0.0, 0.5, 0.1], 1.0).unwrap(), [0.0; 3]);
    assert_eq!(c.face_velocity(1, [6.0, 0.0, 0.0], 1.0), None);
}

#[test]
fn duct_profile_has_unit_mean_and_the_series_peak() {
    for aspect in [1.0, 0.5, 3.0] {
        let n = 100;
        let mut sum = 0.0;
        for i in 0..n {
            for j in 0..n {
                let s = -1.0 + (2 * i + 1) as f64 / n as f64;
                let r = -1.0 + (2 * j + 1) as f64 / n as f64;
                sum += duct_profile(s, r, aspect);
            }
        }
        let mean = sum / (n * n) as f64;
        assert!((mean - 1.0).abs() < 3e-4, "aspect {aspect}: mean {mean}");
    }
    // Square duct: u_max / mean = (0.07367135227 G H^2 / mu) / (0.03514425374 G H^2 / mu).
    let peak = duct_profile(0.0, 0.0, 1.0);
    assert!((peak - 2.096255).abs() < 1e-5, "{peak}");
    assert!((duct_profile(0.3, -0.7, 2.0) - duct_profile(-0.3, 0.7, 2.0)).abs() < 1e-14);
}

#[test]
fn ramp_is_smooth_and_ends_at_one() {
    let ramp = Schedule::Ramp(0.1);
    assert_eq!(ramp.factor(-1.0), 0.0);
    assert!((ramp.factor(0.05) - 0.5).abs() < 1e-15);
    assert_eq!(ramp.factor(0.2), 1.0);
    let c = load(
        CAVITY,
        &[r#"boundary.z_hi={ kind = "velocity", value = [2, 0, 0], ramp = "0.1 s" }"#],
    )
    .unwrap();
    let u = c.face_velocity(5, [0.5, 0.5, 1.0], 0.05).unwrap();
    assert!((u[0] - 1.0).abs() < 1e-15, "{u:?}");
}

#[test]
fn overrides_apply() {
    let c = load(
        CAVITY,
        &[
            "fluid.viscosity=\"2 cP\"",
            "domain.cells=[64,64,64]",
            "time.dt=1e-4",
        ],
    )
    .unwrap();
    assert!((c.fluid.viscosity - 0.02).abs() < 1e-15);
    assert_eq!(c.domain.cells, [64; 3]);
    assert_eq!(c.dt(), 1e-4);
    assert_eq!(c.dt_source(), DtSource::Config);
    assert_eq!(c.num_steps(), 20000);
    let c = load(
        CAVITY,
        &[
            "fluid.viscosity=3 cP",
            "output.dir=elsewhere",
            "boundary.x_lo=traction",
            "time.dt=1e-3",
        ],
    )
    .unwrap();
    assert!((c.fluid.viscosity - 0.03).abs() < 1e-15);
    assert_eq!(c.output.dir, PathBuf::from("elsewhere"));
    assert_eq!(
        c.boundary[0],
        FaceBc::Traction {
            backflow: 1.0,
            full: true
        }
    );
    // the same override without a small enough dt breaks the traction stability limit
    let e = load(CAVITY, &["fluid.viscosity=3 cP", "boundary.x_lo=traction"]).unwrap_err();
    assert!(e.to_string().contains("time.cfl"), "{e}");
    assert!(c.effective_toml().contains("elsewhere"));
}

#[test]
fn unknown_key_names_the_key_value_and_allowed_keys() {
    let e = error_of(&replace(CAVITY, "viscosity = ", "viscosty = "), &[]);
    assert!(e.contains("fluid.viscosty = \"1 cP\": unknown key"), "{e}");
    assert!(e.contains("did you mean `viscosity`?"), "{e}");
    assert!(e.contains("density, viscosity"), "{e}");
    // Its companion: viscosity is now missing.
    assert!(e.contains("fluid.viscosity: missing"), "{e}");
}

#[test]
fn unknown_override_key_is_the_same_error_as_in_the_file() {
    let from_override = error_of(CAVITY, &["fluid.colour=2"]);
    let in_file = error_of(&replace(CAVITY, "[fluid]", "[fluid]\ncolour = 2"), &[]);
    assert_eq!(from_override, in_file);
    assert!(
        from_override.contains("fluid.colour = 2: unknown key"),
        "{from_override}"
    );
    let e = error_of(CAVITY, &["physics.gravity=1"]);
    assert!(e.contains("physics = { gravity = 1 }: unknown key"), "{e}");
}

#[test]
fn missing_required_key() {
    let e = error_of(&replace(CAVITY, "t_end = \"2 s\"", ""), &[]);
    assert_eq!(
        e,
        "test.toml: time.t_end: missing; required: the end time, > 0"
    );
    let e = error_of(&replace(CAVITY, "z_lo = \"wall\"", ""), &[]);
    assert!(e.contains("boundary.z_lo: missing"), "{e}");
    let e = error_of(&replace(CAVITY, "velocity_scale = \"1 cm/s\"", ""), &[]);
    assert!(
        e.contains("time.velocity_scale: missing; required when time.dt is absent"),
        "{e}"
    );
    assert!(load(
        &replace(CAVITY, "velocity_scale = \"1 cm/s\"", "dt = 0.01"),
        &[]
    )
    .is_ok());
}

#[test]
fn wrong_dimension() {
    let e = error_of(CAVITY, &["fluid.viscosity=\"1 mm\""]);
    assert_eq!(
        e,
        "test.toml: fluid.viscosity = \"1 mm\": expected a dynamic viscosity (M L^-1 T^-1), got 'mm' (L) \
         (a dynamic viscosity, default unit g/(cm s) in cgs)"
    );
    let e = error_of(CAVITY, &["domain.hi=[1, \"1 s\", 1]"]);
    assert!(
        e.contains("domain.hi[1] = \"1 s\": expected a length (L), got 's' (T)"),
        "{e}"
    );
}

#[test]
fn negative_viscosity() {
    let e = error_of(CAVITY, &["fluid.viscosity=\"-1 cP\""]);
    assert_eq!(
        e,
        "test.toml: fluid.viscosity = \"-1 cP\": must be > 0 (a dynamic viscosity, default unit g/(cm s) in cgs)"
    );
}

#[test]
fn mismatched_periodic_sides() {
    let e = error_of(CAVITY, &["boundary.y_lo=periodic"]);
    assert!(
        e.contains(
            "boundary.y_hi = \"wall\": boundary.y_lo is periodic, so y_hi must be periodic too"
        ),
        "{e}"
    );
    let c = load(
        CAVITY,
        &["boundary.y_lo=periodic", "boundary.y_hi=periodic"],
    )
    .unwrap();
    assert_eq!(c.periodic(), [false, true, false]);
    assert!(c.geometry().periodic[1]);
}

#[test]
fn units_in_a_nondimensional_run() {
    let e = error_of(DUCT, &["fluid.viscosity=\"1 cP\""]);
    assert!(
        e.contains("fluid.viscosity = \"1 cP\": the run is nondimensional"),
        "{e}"
    );
}

#[test]
fn range_and_type_errors_name_the_key() {
    let cases: &[(&str, &str)] = &[
        ("time.cfl=1.5", "time.cfl = 1.5: must be in (0, 1]"),
        (
            "domain.cells=[32, 32, 2]",
            "domain.cells[2] = 2: must be an integer in [4, 65536]",
        ),
        (
            "domain.cells=[32, 32.0, 32]",
            "domain.cells[1] = 32.0: must be an integer",
        ),
        (
            "domain.cells=[32, 32]",
            "domain.cells = [32, 32]: must be an array of 3",
        ),
        (
            "domain.blocking_factor=6",
            "domain.blocking_factor = 6: must be a power of two",
        ),
        (
            "domain.max_box_size=4",
            "domain.max_box_size[0] = 4: must be >= domain.blocking_factor = 8",
        ),
        (
            "domain.hi=[1, 1, -1]",
            "domain.hi[2] = -1: must be > domain.lo[2] = 0 cm",
        ),
        (
            "run.units=\"furlong\"",
            "run.units = \"furlong\": must be one of si, cgs, mm-g-s, nondimensional",
        ),
        ("run.name=\"a/b\"", "run.name = \"a/b\": must be non-empty"),
        (
            "solver.tolerance=0.1",
            "solver.tolerance = 0.1: must be in (0, 0.01]",
        ),
        (
            "solver.smoothing=[2, 9]",
            "solver.smoothing[1] = 9: must be an integer in [1, 8]",
        ),
        (
            "solver.max_cycles=0",
            "solver.max_cycles = 0: must be an integer in [1, 10000]",
        ),
        (
            "output.every=-1",
            "output.every = -1: must be an integer >= 0",
        ),
        (
            "output.manometry_spacing=\"0 mm\"",
            "output.manometry_spacing = \"0 mm\": must be > 0",
        ),
        (
            "output.manometry_interval=-1",
            "output.manometry_interval = -1: must be > 0",
        ),
        ("output.plots=1", "output.plots = 1: must be"),
        ("time.dt=\"0 s\"", "time.dt = \"0 s\": must be > 0"),
        (
            "boundary.x_lo=slip",
            "boundary.x_lo = \"slip\": unknown boundary kind",
        ),
        (
            "boundary.x_lo=velocity",
            "boundary.x_lo = \"velocity\": a velocity face needs its value",
        ),
        (
            "boundary.x_lo={ kind = \"traction\", backflow = -1 }",
            "boundary.x_lo.backflow = -1: must be >= 0",
        ),
        (
            "boundary.x_lo={ kind = \"wall\", ramp = 1 }",
            "boundary.x_lo.ramp = 1: unknown key; [boundary.x_lo] accepts: kind",
        ),
        (
            "boundary.x_lo={ kind = \"velocity\", profile = \"duct\", value = [1, 0, 0] }",
            "boundary.x_lo.value = [1, 0, 0]: not used by profile \"duct\"",
        ),
        ("fluid=3", "fluid = 3: must be a table"),
    ];
    for (o, want) in cases {
        let e = error_of(CAVITY, &[o]);
        assert!(e.contains(want), "--set {o}:\n  got  {e}\n  want {want}");
    }
}

#[test]
fn closed_box_needs_zero_net_flux() {
    let e = error_of(
        CAVITY,
        &["boundary.x_lo={ kind = \"velocity\", value = [\"1 cm/s\", 0, 0] }"],
    );
    assert!(e.contains("boundary: no face is open (traction)"), "{e}");
    assert!(e.contains("1 cm^3/s flows in"), "{e}");
    let balanced = [
        "boundary.x_lo={ kind = \"velocity\", value = [1, 0, 0] }",
        "boundary.x_hi={ kind = \"velocity\", value = [1, 0, 0] }",
    ];
    assert!(load(CAVITY, &balanced).is_ok());
}

#[test]
fn all_errors_are_reported_at_once() {
    let e = load(
        CAVITY,
        &["fluid.viscosity=-1", "time.cfl=2", "solver.oops=1"],
    )
    .unwrap_err();
    let keys: Vec<&str> = e.key_errors().iter().map(|k| k.key.as_str()).collect();
    assert_eq!(keys, ["fluid.viscosity", "time.cfl", "solver.oops"]);
    assert!(e.to_string().starts_with("test.toml: 3 errors:\n"), "{e}");
}

#[test]
fn syntax_and_override_errors() {
    let e = load("[run\nname = 1", &[]).unwrap_err();
    assert!(matches!(e, ConfigError::Syntax { .. }));
    assert!(e.to_string().contains("line 1"), "{e}");
    let e = load(CAVITY, &["boundary.x_lo.kind=wall"]).unwrap_err();
    assert!(matches!(e, ConfigError::Override { .. }), "{e}");
    let e = Config::from_file("/nonexistent/x.toml", &[]).unwrap_err();
    assert!(e.to_string().contains("/nonexistent/x.toml"), "{e}");
}

#[test]
fn blocking_warnings() {
    let c = load(
        CAVITY,
        &[
            "domain.cells=[30, 32, 32]",
            "domain.max_box_size=[12, 16, 16]",
        ],
    )
    .unwrap();
    assert_eq!(c.warnings.len(), 2, "{:?}", c.warnings);
    assert!(c
        .warnings
        .iter()
        .any(|w| w.contains("domain.cells[0] = 30 is not a multiple")));
    assert!(c
        .warnings
        .iter()
        .any(|w| w.contains("domain.max_box_size[0] = 12")));
}

#[test]
fn si_and_mm_g_s_runs_convert() {
    let si = load(CAVITY, &["run.units=si"]).unwrap();
    // Bare numbers are metres now; unit strings are converted.
    assert_eq!(si.domain.lo, [0.0; 3]);
    assert_eq!(si.domain.hi, [0.01; 3]);
    assert!((si.fluid.density - 1000.0).abs() < 1e-12);
    assert!((si.fluid.viscosity - 1e-3).abs() < 1e-18);
    let mm = load(CAVITY, &["run.units=mm-g-s"]).unwrap();
    assert_eq!(mm.domain.hi, [10.0; 3]);
    assert!((mm.fluid.viscosity - 1e-3).abs() < 1e-18);
    assert!((mm.dt() - 0.5 * (10.0 / 32.0) / 10.0).abs() < 1e-15);
}

#[test]
fn memory_estimate_counts_ghosted_points() {
    let c = load(DUCT, &[]).unwrap();
    let level = c.level();
    let per_patch = 36 * 36 * 36 * FLUID_FIELDS_PER_CELL as u64 * 8;
    assert_eq!(estimated_bytes(&level), 6 * per_patch);
}

const TUBE: &str = include_str!("../../../configs/tube_segment.toml");

#[test]
fn tube_segment_resolves_with_the_stiffness_dt() {
    let c = load(TUBE, &[]).unwrap();
    let Some(StructureSpec::Tube(t)) = &c.structure else {
        panic!("no tube")
    };
    assert_eq!(t.spec.layers, [(3, 64)]);
    assert_eq!(t.spec.n_z, 16);
    assert!((t.spec.outer_radius - 1.25).abs() < 1e-15);
    assert_eq!(t.spec.predilate_inner_radius, Some(1.1));
    assert!(t.spec.periodic_z && !t.spec.hold_ends);
    assert!(t.options.radial_tension_only);
    assert_eq!(t.options.law, crate::fiber::SpringLaw::Linear);
    assert_eq!((t.center, t.z0), ([0.0, 0.0], 0.0));
    assert_eq!(c.ib, IbSection::default());
    // 0.2 h sqrt(rho / S) = 0.2 * 0.25 / 200
    assert_eq!(c.dt_source(), DtSource::Stiffness);
    assert!((c.dt() - 2.5e-4).abs() < 1e-18, "{}", c.dt());
    assert_eq!(c.num_steps(), 200);
    assert!(c.warnings.is_empty(), "{:?}", c.warnings);
    // a given dt above the rule is a warning, not an error
    let c = load(TUBE, &["time.dt=1e-3"]).unwrap();
    assert_eq!(c.dt(), 1e-3);
    assert!(
        c.warnings
            .iter()
            .any(|w| w.contains("time.dt = 0.001 exceeds the stiffness rule")
                && w.contains("2.5e-4")),
        "{:?}",
        c.warnings
    );
    // a smaller CFL step wins
    let c = load(TUBE, &["time.velocity_scale=1000"]).unwrap();
    assert_eq!(c.dt_source(), DtSource::Cfl);
    assert!((c.dt() - 0.5 * 0.25 / 1000.0).abs() < 1e-18);
    // kernel and tolerance
    let c = load(TUBE, &["ib.kernel=\"IB_6\"", "ib.node_tolerance=0.5"]).unwrap();
    assert_eq!(c.ib.kernel, Kernel::Ib6);
    assert_eq!(c.ib.node_tolerance, 0.5);
    // hold_ends with tethers in units: a tube that is not periodic, in a walled z
    let held = load(
        TUBE,
        &[
            "boundary.z_lo=\"wall\"",
            "boundary.z_hi=\"wall\"",
            "structure.periodic_z=false",
            "structure.length=1.5",
            "structure.z0=0.25",
            "structure.hold_ends=true",
            "structure.target_kappa=300",
            "structure.target_eta=2",
        ],
    )
    .unwrap();
    let Some(StructureSpec::Tube(t)) = &held.structure else {
        panic!()
    };
    assert_eq!((t.options.target_kappa, t.options.target_eta), (300.0, 2.0));
    assert_eq!(t.z0, 0.25);
}

#[test]
fn bad_structure_keys_name_key_value_and_range() {
    let walled_z = ["boundary.z_lo=\"wall\"", "boundary.z_hi=\"wall\""];
    let cases: &[(&[&str], &str)] = &[
        (
            &["structure.thickness=-0.1"],
            "structure.thickness = -0.1: must be > 0 (a length, nondimensional)",
        ),
        (
            &["structure.layers=[[3, 64], [2, 100]]"],
            "structure.layers[1][1] = 100: must be a multiple of the previous group's n_theta = 64",
        ),
        (
            &["structure.layers=[[3, 2]]"],
            "structure.layers[0][1] = 2: must be an integer in [3, 1e7]",
        ),
        (
            &["structure.layers=[[1, 64]]"],
            "structure.layers = [[1, 64]]: must have at least 2 rings in all",
        ),
        (
            &["structure.layers=[3, 64]"],
            "structure.layers[0] = 3: must be [rings, n_theta], two integers",
        ),
        (
            &["structure.n_z=2"],
            "structure.n_z = 2: must be an integer in [3, 1e6]",
        ),
        (
            &[
                "structure.periodic_z=false",
                "structure.n_z=3",
                "structure.length=1",
            ],
            "structure.n_z = 3: must be an integer in [4, 1e6] (3 when periodic_z)",
        ),
        (
            &["structure.modulus=0"],
            "structure.modulus = 0: must be > 0 (a pressure, nondimensional)",
        ),
        (
            &["structure.law=\"hooke\""],
            "structure.law = \"hooke\": must be \"linear\" (paper eq. sp1) or \"appendix\"",
        ),
        (
            &["structure.kind=\"sphere\""],
            "structure.kind = \"sphere\": must be \"tube\" (a generated fiber tube), \"esophagus\" (the five-layer esophagus of Kou et al. 2015) or \"ibamr\"",
        ),
        (
            &["structure.files=\"tube\""],
            "structure.files = \"tube\": unknown key; [structure] accepts: kind, inner_radius",
        ),
        (
            &["structure.radial_tension_only=1"],
            "structure.radial_tension_only = 1: must be true or false",
        ),
        (
            &["structure.center=[1]"],
            "structure.center = [1]: must be an array of 2 lengths",
        ),
        (
            &["structure.length=3"],
            "structure.length = 3: a z-periodic tube must span the periodic domain: length must \
             equal domain.hi[2] - domain.lo[2] = 2",
        ),
        (
            &[walled_z[0], walled_z[1]],
            "structure.periodic_z = true: a z-periodic tube needs periodic z faces, but \
             boundary.z_lo is wall",
        ),
        (
            &["structure.hold_ends=true", "structure.target_kappa=1"],
            "structure.hold_ends = true: a z-periodic tube (periodic_z = true) has no end faces",
        ),
        (
            &["structure.target_eta=1"],
            "structure.target_eta = 1: only used with hold_ends = true",
        ),
        (
            &[
                walled_z[0],
                walled_z[1],
                "structure.periodic_z=false",
                "structure.hold_ends=true",
            ],
            "structure.target_kappa: missing; required with hold_ends = true",
        ),
        (
            &["structure.center=[1.5, 0]"],
            "structure: the tube does not fit in the domain: its nodes span x in [0.168",
        ),
        (
            &["structure.predilate_inner_radius=-1"],
            "structure.predilate_inner_radius = -1: must be > 0",
        ),
        (
            &["ib.kernel=\"IB_5\""],
            "ib.kernel = \"IB_5\": must be one of IB_4, IB_3, IB_6, PIECEWISE_LINEAR, BSPLINE_3",
        ),
        (
            &["ib.node_tolerance=-1"],
            "ib.node_tolerance = -1: must be >= 0 (a dimensionless number",
        ),
        (
            &["ib.node_tolerence=1"],
            "ib.node_tolerence = 1: unknown key; did you mean `node_tolerance`?",
        ),
        (
            &["domain.cells=[16, 16, 4]", "ib.kernel=\"IB_6\""],
            "ib.kernel = \"IB_6\": its support is 6 cells wide, but domain.cells[2] = 4",
        ),
    ];
    for (o, want) in cases {
        let e = error_of(TUBE, o);
        assert!(e.contains(want), "--set {o:?}:\n  got  {e}\n  want {want}");
    }
    // several problems at once, in order
    let e = load(
        TUBE,
        &[
            "structure.thickness=0",
            "structure.modulus=\"1 mm\"",
            "ib.kernel=3",
        ],
    )
    .unwrap_err();
    let keys: Vec<&str> = e.key_errors().iter().map(|k| k.key.as_str()).collect();
    assert_eq!(
        keys,
        ["structure.thickness", "structure.modulus", "ib.kernel"],
        "{e}"
    );
}

#[test]
fn ibamr_structures_resolve_against_the_config_directory() {
    let t = crate::io::atomic::tests::TempDir::new("cfg-ibamr");
    std::fs::create_dir_all(t.0.join("mesh")).unwrap();
    std::fs::write(t.0.join("mesh/ring.vertex"), "1\n0 0 1\n").unwrap();
    let (head, rest) = TUBE.split_once("[structure]").unwrap();
    let tail = rest.split_once("[ib]").unwrap().1;
    let text = format!("{head}[structure]\nkind = \"ibamr\"\nfiles = \"mesh/ring\"\n\n[ib]{tail}");
    let path = t.0.join("run.toml");
    std::fs::write(&path, &text).unwrap();
    // no modulus and no time.dt: time.dt is required
    let e = Config::from_file(&path, &[]).unwrap_err().to_string();
    assert!(
        e.contains("time.dt: missing; required for a structure given by IBAMR files without structure.modulus"),
        "{e}"
    );
    let c = Config::from_file(&path, &["time.dt=1e-4".into()]).unwrap();
    let Some(StructureSpec::Ibamr { files, modulus }) = &c.structure else {
        panic!()
    };
    assert_eq!(files, &t.0.join("mesh/ring"));
    assert_eq!(*modulus, None);
    assert_eq!(c.dt_source(), DtSource::Config);
    let c = Config::from_file(&path, &["structure.modulus=400".into()]).unwrap();
    assert!((c.dt() - 0.2 * 0.25 / 20.0).abs() < 1e-15, "{}", c.dt());
    let e = Config::from_file(&path, &["structure.files=\"mesh/none\"".into()])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("structure.files = \"mesh/none\": no vertex file") && e.contains("none.vertex"),
        "{e}"
    );
}

#[test]
fn paraboloid_faces_resolve_and_evaluate() {
    let face = r#"boundary.z_hi={ kind = "velocity", profile = "paraboloid", peak = 2, radius = 0.25, center = [0.5, 0.4], schedule = "cosine_decay", duration = 0.2 }"#;
    let open = ["boundary.z_lo=\"traction\"", "time.dt=0.005"];
    let c = load(CAVITY, &[face, open[0], open[1]]).unwrap();
    assert_eq!(
        c.boundary[5],
        FaceBc::Velocity {
            value: VelocitySpec::Paraboloid {
                peak: 2.0,
                radius: 0.25,
                center: [0.5, 0.4]
            },
            schedule: Schedule::CosineDecay(0.2)
        }
    );
    // into the domain through z_hi is -z; peak at the centre, f(0) = 1, f(tau/2) = 1/2
    let u = c.face_velocity(5, [0.5, 0.4, 1.0], 0.0).unwrap();
    assert_eq!(u, [0.0, 0.0, -2.0]);
    let u = c.face_velocity(5, [0.5 + 0.125, 0.4, 1.0], 0.1).unwrap();
    assert!((u[2] + 2.0 * 0.5 * 0.75).abs() < 1e-15, "{u:?}");
    assert_eq!(c.face_velocity(5, [0.5, 0.7, 1.0], 0.0).unwrap(), [0.0; 3]);
    assert_eq!(c.face_velocity(5, [0.5, 0.4, 1.0], 0.3).unwrap()[2], 0.0);
    // closed box: the paraboloid's flux pi R^2 u0 / 2 must balance
    let e = error_of(CAVITY, &[face]);
    let q = std::f64::consts::PI * 0.0625;
    assert!(
        e.contains(&format!(
            "{} cm^3/s flows in",
            crate::io::units::format_number(q)
        )),
        "{e}"
    );
    let cases: &[(&str, &str)] = &[
        (
            r#"boundary.z_hi={ kind = "velocity", profile = "paraboloid", peak = 1, radius = 0 }"#,
            "boundary.z_hi.radius = 0: must be > 0",
        ),
        (
            r#"boundary.z_hi={ kind = "velocity", profile = "paraboloid", radius = 1 }"#,
            "boundary.z_hi.peak: missing; required",
        ),
        (
            r#"boundary.z_hi={ kind = "velocity", profile = "paraboloid", peak = 1, radius = 1, mean = 1 }"#,
            "boundary.z_hi.mean = 1: not used by profile \"paraboloid\", which takes `peak`, `radius`, `center`",
        ),
        (
            r#"boundary.z_hi={ kind = "velocity", value = [0, 0, 0], schedule = "linear", duration = 1 }"#,
            "boundary.z_hi.schedule = \"linear\": must be \"cosine_decay\"",
        ),
        (
            r#"boundary.z_hi={ kind = "velocity", value = [0, 0, 0], schedule = "cosine_decay" }"#,
            "boundary.z_hi.duration: missing; required with schedule = \"cosine_decay\"",
        ),
        (
            r#"boundary.z_hi={ kind = "velocity", value = [0, 0, 0], duration = 1 }"#,
            "boundary.z_hi.duration = 1: only used with schedule = \"cosine_decay\"",
        ),
        (
            r#"boundary.z_hi={ kind = "velocity", value = [0, 0, 0], ramp = 1, schedule = "cosine_decay", duration = 1 }"#,
            "boundary.z_hi.ramp = 1: cannot be combined with schedule = \"cosine_decay\"",
        ),
        (
            r#"boundary.z_hi={ kind = "velocity", profile = "cone", value = [0, 0, 0] }"#,
            "boundary.z_hi.profile = \"cone\": must be \"uniform\"",
        ),
    ];
    for (o, want) in cases {
        let e = error_of(CAVITY, &[o, open[0], open[1]]);
        assert!(e.contains(want), "--set {o}:\n  got  {e}\n  want {want}");
    }
    // faces on different schedules must balance separately
    let both = [
        r#"boundary.x_lo={ kind = "velocity", value = [1, 0, 0], ramp = 1 }"#,
        r#"boundary.x_hi={ kind = "velocity", value = [1, 0, 0] }"#,
    ];
    let e = error_of(CAVITY, &both);
    assert!(e.contains("must balance separately"), "{e}");
}

#[test]
fn checkpoint_keys_resolve_and_bad_values_name_key_value_and_range() {
    let c = load(CAVITY, &[]).unwrap();
    assert_eq!(c.checkpoint, CheckpointSection::default());
    assert!(!c.checkpoint.after_step(10, 0.0, 1.0));
    let c = load(CAVITY, &["checkpoint.every=10", "checkpoint.keep=3"]).unwrap();
    assert_eq!(c.checkpoint.every, CheckpointEvery::Steps(10));
    assert_eq!(c.checkpoint.keep, 3);
    assert!(c.checkpoint.after_step(20, 0.0, 0.1) && !c.checkpoint.after_step(21, 0.0, 0.1));
    let out = std::path::Path::new("out/x");
    assert_eq!(c.checkpoint.dir_for(out), out.join("checkpoints"));
    let c = load(
        CAVITY,
        &["checkpoint.every_time=\"0.5 s\"", "checkpoint.dir=ck"],
    )
    .unwrap();
    assert_eq!(c.checkpoint.every, CheckpointEvery::Time(0.5));
    assert_eq!(c.checkpoint.dir_for(out), std::path::PathBuf::from("ck"));
    // the first step at or past each multiple of 0.5
    assert!(!c.checkpoint.after_step(3, 0.3, 0.45));
    assert!(c.checkpoint.after_step(4, 0.45, 0.6));
    assert!(c.checkpoint.after_step(5, 0.4, 0.5));
    assert!(!c.checkpoint.after_step(6, 0.5, 0.55));
    assert_eq!(
        error_of(CAVITY, &["checkpoint.keep=0"]),
        "test.toml: checkpoint.keep = 0: must be an integer >= 1"
    );
    assert_eq!(
        error_of(CAVITY, &["checkpoint.every=0"]),
        "test.toml: checkpoint.every = 0: must be an integer >= 1"
    );
    let e = error_of(CAVITY, &["checkpoint.every=5", "checkpoint.every_time=1"]);
    assert!(
        e.contains("checkpoint.every_time = 1: give checkpoint.every"),
        "{e}"
    );
    let e = load(CAVITY, &["checkpoint.format=\"hdf5\""]).map(|c| c.checkpoint.format);
    if cfg!(feature = "hdf5") {
        assert_eq!(e.unwrap(), CheckpointFormat::Hdf5);
    } else {
        let e = e.unwrap_err().to_string();
        assert!(
            e.contains("checkpoint.format = \"hdf5\": this build has no HDF5"),
            "{e}"
        );
        assert!(
            e.contains("--features hdf5") && e.contains("libhdf5-dev"),
            "{e}"
        );
    }
    let e = error_of(CAVITY, &["checkpoint.evry=5"]);
    assert!(e.contains("did you mean `every`?"), "{e}");
}

#[test]
fn output_series_is_none_or_hdf5_and_hdf5_needs_the_feature() {
    assert_eq!(load(CAVITY, &[]).unwrap().output.series, SeriesFormat::None);
    let e = load(CAVITY, &["output.series=\"hdf5\""]).map(|c| c.output.series);
    if cfg!(feature = "hdf5") {
        assert_eq!(e.unwrap(), SeriesFormat::Hdf5);
    } else {
        let e = e.unwrap_err().to_string();
        assert!(
            e.contains("output.series = \"hdf5\": this build has no HDF5"),
            "{e}"
        );
        assert!(
            e.contains("--features hdf5") && e.contains("libhdf5-dev"),
            "{e}"
        );
    }
    let e = error_of(CAVITY, &["output.series=\"csv\""]);
    assert!(
        e.contains("output.series = \"csv\": must be \"none\" or \"hdf5\""),
        "{e}"
    );
}
