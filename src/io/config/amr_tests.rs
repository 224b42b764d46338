use super::*;

const DILATION: &str = include_str!("../../../configs/dilation_t02_level2.toml");

/// The dilation config on a cubic h = 0.2 base with `[amr]` appended; `overrides` as on the
/// command line.
fn amr_config(amr: &str, overrides: &[&str]) -> Result<Config, ConfigError> {
    let mut o = vec!["domain.cells=[20,20,50]".to_string()];
    o.extend(overrides.iter().map(|s| s.to_string()));
    Config::from_str(&format!("{DILATION}\n[amr]\n{amr}\n"), "test.toml", &o)
}

/// As [`amr_config`] with a viscosity small enough for any explicit bound.
fn with_amr(amr: &str) -> Result<Config, ConfigError> {
    amr_config(amr, &["fluid.viscosity=0.001"])
}

fn error_of(amr: &str) -> String {
    error_of_with(amr, &["fluid.viscosity=0.001"])
}

fn error_of_with(amr: &str, overrides: &[&str]) -> String {
    match amr_config(amr, overrides) {
        Ok(_) => panic!("config with [amr] {amr:?} was accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn without_amr_the_hierarchy_is_the_uniform_grid() {
    let c = Config::from_str(DILATION, "test.toml", &[]).unwrap();
    assert_eq!(c.amr, AmrSection::default());
    assert_eq!(c.finest_dx(), c.dx());
    // the stiffness rule 0.2 h sqrt(rho / S) on the level-0 h = 0.1
    assert!((c.dt() - 1e-4).abs() < 1e-16);
    // the adaptive dilation of docs/amr.md: h = 0.2 base, 2x2x1 to (0.1, 0.1, 0.2), nu = 1
    let c = amr_config("max_levels = 2\nratio = [2, 2, 1]", &[]).unwrap();
    assert!((c.dt() - 1e-4).abs() < 1e-16);
    assert!(
        (c.viscous_number() - 0.045).abs() < 1e-12,
        "{}",
        c.viscous_number()
    );
}

#[test]
fn two_by_two_by_one_levels_set_the_finest_spacing_and_the_time_step() {
    let c = with_amr("max_levels = 2\nratio = [2, 2, 1]").unwrap();
    assert_eq!(c.amr.ratios, vec![[2, 2, 1]]);
    let h = c.finest_dx();
    assert!(
        (h[0] - 0.1).abs() < 1e-15 && (h[2] - 0.2).abs() < 1e-15,
        "{h:?}"
    );
    // dt from the finest cells: 0.2 * 0.1 * sqrt(1 / 4e4)
    assert!((c.dt() - 1e-4).abs() < 1e-16, "{}", c.dt());
    let c = with_amr("max_levels = 3\nratios = [[2, 2, 1], [2, 2, 2]]").unwrap();
    assert_eq!(c.amr.total_ratio(2), [4, 4, 2]);
}

#[test]
fn fixed_boxes_are_read_and_checked() {
    let c = with_amr(
        "max_levels = 2\n[[amr.box]]\nlevel = 1\nlo = [-1.5, -1.5, 0]\nhi = [1.5, 1.5, 10]",
    )
    .unwrap();
    assert_eq!(
        c.amr.boxes,
        vec![FixedBox {
            level: 1,
            lo: [-1.5, -1.5, 0.0],
            hi: [1.5, 1.5, 10.0]
        }]
    );
    let e = error_of(
        "max_levels = 2\n[[amr.box]]\nlevel = 1\nlo = [-1.5, -1.5, 0]\nhi = [1.5, 1.5, 11]",
    );
    assert!(
        e.contains("amr.box[0]") && e.contains("leaves the domain"),
        "{e}"
    );
    let e = error_of("max_levels = 2\n[[amr.box]]\nlevel = 2\nlo = [0, 0, 0]\nhi = [1, 1, 1]");
    assert!(e.contains("amr.box[0].level") && e.contains("2"), "{e}");
}

#[test]
fn bad_amr_values_name_key_value_and_range() {
    for (amr, key, needle) in [
        ("max_levels = 7", "amr.max_levels", "7"),
        (
            "max_levels = 2\nratio = [3, 3, 3]",
            "amr.ratio[0]",
            "1, 2 or 4",
        ),
        (
            "max_levels = 2\nratio = [1, 1, 1]",
            "amr.ratio",
            "at least one direction",
        ),
        (
            "max_levels = 3\nratios = [[2, 2, 2]]",
            "amr.ratios",
            "max_levels - 1 = 2",
        ),
        ("efficiency = 0", "amr.efficiency", "0"),
        ("nesting_buffer = 0", "amr.nesting_buffer", "0"),
        (
            "blocking_factor = 4\nmax_box_size = [30, 32, 32]",
            "amr.max_box_size[0]",
            "multiple",
        ),
        (
            "max_levels = 2\nratio = [2, 2, 1]\nblocking_factor = 4\nmax_box_size = [32, 32, 52]",
            "amr.blocking_factor",
            "level 1's 50 cells along axis 2",
        ),
        (
            "regrid_displacement = 1.5",
            "amr.regrid_displacement",
            "1.5",
        ),
        ("max_level = 2", "amr.max_level", "unknown"),
    ] {
        let e = error_of(amr);
        assert!(e.contains(key) && e.contains(needle), "[amr] {amr:?}: {e}");
    }
}

#[test]
fn beyond_the_explicit_margin_only_ratios_above_2_are_refused() {
    // two 2x2x2 levels: h = 0.1 finest, dt = 1e-4 from stiffness, nu = 1:
    // nu dt sum 2/h^2 = 1e-4 * 600 = 0.06 > 0.05, which Crank–Nicolson runs
    let c = amr_config("max_levels = 2\nratio = [2, 2, 2]", &[]).unwrap();
    assert!(c.viscous_number() > super::EXPLICIT_VISCOUS_MAX);
    assert!(c.amr.crank_nicolson_possible());
    // ratio 4 has explicit viscosity only: refused, naming time.dt
    let e = error_of_with("max_levels = 2\nratio = [4, 4, 4]", &[]);
    assert!(
        e.contains("time.dt") && e.contains("explicit viscosity"),
        "{e}"
    );
}

#[test]
fn solver_viscous_is_read_and_checked() {
    use super::ViscousChoice;
    let c = amr_config("max_levels = 2\nratio = [2, 2, 2]", &[]).unwrap();
    assert_eq!(c.solver.viscous, ViscousChoice::Auto);
    for (name, want) in [
        ("crank-nicolson", ViscousChoice::CrankNicolson),
        ("explicit", ViscousChoice::Explicit),
    ] {
        let set = format!("solver.viscous=\"{name}\"");
        let c = amr_config("max_levels = 2\nratio = [2, 2, 2]", &[&set]).unwrap();
        assert_eq!(c.solver.viscous, want);
    }
    // an unknown name, explicit on one level, Crank–Nicolson on a ratio of 4: each refused
    // naming the key
    for (amr, set, needle) in [
        ("max_levels = 2", "solver.viscous=\"implicit\"", "must be"),
        (
            "max_levels = 1",
            "solver.viscous=\"explicit\"",
            "hierarchies only",
        ),
        (
            "max_levels = 2\nratio = [4, 4, 4]",
            "solver.viscous=\"crank-nicolson\"",
            "ratios of 1 and 2",
        ),
    ] {
        let e = error_of_with(amr, &["fluid.viscosity=0.001", set]);
        assert!(
            e.contains("solver.viscous") && e.contains(needle),
            "{amr} {set}: {e}"
        );
    }
}

#[test]
fn vorticity_and_lumen_tags_are_read_and_checked() {
    let c = with_amr("max_levels = 2\nvorticity_tag = 0.05\nlumen_cells = 4").unwrap();
    assert_eq!(c.amr.vorticity_tag, Some(0.05));
    assert_eq!(c.amr.lumen_cells, Some(4.0));
    assert_eq!(with_amr("max_levels = 2").unwrap().amr.vorticity_tag, None);
    let e = error_of("max_levels = 2\nvorticity_tag = 0");
    assert!(e.contains("amr.vorticity_tag") && e.contains("> 0"), "{e}");
    let e = error_of("max_levels = 2\nlumen_cells = 0.5");
    assert!(e.contains("amr.lumen_cells") && e.contains(">= 1"), "{e}");
}
