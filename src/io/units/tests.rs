//! Unit parsing and conversion tests.
use super::*;
use UnitSystem::*;

fn q(text: &str, kind: Kind, sys: UnitSystem) -> f64 {
    parse_quantity(text, kind, sys).unwrap_or_else(|e| panic!("{text}: {e}"))
}
fn close(a: f64, b: f64) {
    assert!((a - b).abs() <= 1e-13 * b.abs().max(1e-300), "{a} != {b}");
}

#[test]
fn brief_examples_convert_exactly() {
    close(q("0.2 mm", Kind::Length, Si), 2e-4);
    close(q("0.2 mm", Kind::Length, Cgs), 0.02);
    close(q("0.2 mm", Kind::Length, MmGS), 0.2);
    close(q("10 cP", Kind::Viscosity, Si), 0.01);
    close(q("10 cP", Kind::Viscosity, Cgs), 0.1);
    close(q("10 cP", Kind::Viscosity, MmGS), 0.01);
    close(q("4 kPa", Kind::Pressure, Si), 4000.0);
    close(q("4 kPa", Kind::Pressure, Cgs), 40000.0);
    close(q("4 kPa", Kind::Pressure, MmGS), 4000.0);
    close(q("1 g/cm^3", Kind::Density, Si), 1000.0);
    close(q("1 g/cm^3", Kind::Density, Cgs), 1.0);
    close(q("1 g/cm^3", Kind::Density, MmGS), 1e-3);
    close(q("20 us", Kind::Time, Si), 2e-5);
    close(q("20 µs", Kind::Time, Si), 2e-5);
    close(q("40 mmHg", Kind::Pressure, Si), 40.0 * 133.322387415);
    close(q("40 mmHg", Kind::Pressure, Si), 5332.8954966);
    close(q("40 mmHg", Kind::Pressure, Cgs), 53328.954966);
    close(q("1 cm/s", Kind::Velocity, Si), 0.01);
    close(q("1 cm/s", Kind::Velocity, MmGS), 10.0);
    close(q("1e-3 Pa s", Kind::Viscosity, Si), 1e-3);
    close(q("1e-3 Pa s", Kind::Viscosity, Cgs), 1e-2);
    close(q("1e-3 Pa*s", Kind::Viscosity, Cgs), 1e-2);
    close(q("0.1 s", Kind::Time, Cgs), 0.1);
    close(q("5 mL", Kind::Volume, Si), 5e-6);
    close(q("5 mL", Kind::Volume, Cgs), 5.0);
    close(q("5 mL", Kind::Volume, MmGS), 5000.0);
}

#[test]
fn named_units_and_grammar() {
    close(q("1 P", Kind::Viscosity, Cgs), 1.0);
    close(q("1 dyn/cm^2", Kind::Pressure, Si), 0.1);
    close(q("1 N/m^2", Kind::Pressure, Si), 1.0);
    close(q("1 J/m^3", Kind::Pressure, Si), 1.0);
    close(q("2 min", Kind::Time, Si), 120.0);
    close(q("1 h", Kind::Time, Si), 3600.0);
    close(q("50 Hz", Kind::Frequency, Si), 50.0);
    close(q("1 L", Kind::Volume, Si), 1e-3);
    close(q("1 cc", Kind::Volume, Cgs), 1.0);
    close(q("10 cmH2O", Kind::Pressure, Si), 980.665);
    close(q("1 g/(cm s)", Kind::Viscosity, Si), 0.1);
    close(q("1 g cm^-1 s^-1", Kind::Viscosity, Si), 0.1);
    close(q("1 g*cm^(-1)*s^-1", Kind::Viscosity, Si), 0.1);
    close(q("1 g/cm/s", Kind::Viscosity, Si), 0.1);
    close(q("1 kg m^-3", Kind::Density, Cgs), 1e-3);
    close(q("3 1/s", Kind::Frequency, Si), 3.0);
    close(q("2 N/m", Kind::Stiffness, Cgs), 2000.0);
    close(q("2 dyn/cm", Kind::Stiffness, Si), 2e-3);
    close(q("2 N/m", Kind::Stiffness, MmGS), 2000.0);
    close(q("1 N s/m", Kind::Damping, Cgs), 1000.0);
    close(q("1 dyn s/cm", Kind::Damping, Si), 1e-3);
    close(q("1 cm^2/s", Kind::KinematicViscosity, Si), 1e-4);
    close(q("1 mm/m", Kind::Dimensionless, Si), 1e-3);
    close(q("2.5e+2 um", Kind::Length, MmGS), 0.25);
    close(q("-3 mm", Kind::Length, Cgs), -0.3);
    close(q(".5", Kind::Length, Cgs), 0.5);
    close(q("1mm", Kind::Length, Si), 1e-3);
    close(q("7", Kind::Pressure, Nondimensional), 7.0);
}

#[test]
fn errors_say_what_was_expected() {
    let e = parse_quantity("1 mm", Kind::Pressure, Si).unwrap_err();
    assert_eq!(
        e.to_string(),
        "expected a pressure (M L^-1 T^-2), got 'mm' (L)"
    );
    let e = parse_quantity("1 cP", Kind::Length, Cgs).unwrap_err();
    assert_eq!(
        e.to_string(),
        "expected a length (L), got 'cP' (M L^-1 T^-1)"
    );
    let e = parse_quantity("1 furlong", Kind::Length, Cgs).unwrap_err();
    assert!(matches!(e, UnitError::UnknownUnit { ref symbol, .. } if symbol == "furlong"));
    let e = parse_quantity("1 cm", Kind::Length, Nondimensional).unwrap_err();
    assert!(matches!(e, UnitError::UnitInNondimensional { .. }), "{e}");
    let e = parse_quantity("1 g/cm s", Kind::Viscosity, Cgs).unwrap_err();
    assert!(e.to_string().contains("ambiguous"), "{e}");
    assert!(matches!(
        parse_quantity("cm", Kind::Length, Cgs),
        Err(UnitError::NoNumber { .. })
    ));
    assert!(matches!(
        parse_quantity("1 cm^", Kind::Length, Cgs),
        Err(UnitError::Syntax { .. })
    ));
    assert!(matches!(
        parse_quantity("1 (cm", Kind::Length, Cgs),
        Err(UnitError::Syntax { .. })
    ));
    assert!(matches!(
        parse_quantity("1e999 cm", Kind::Length, Cgs),
        Err(UnitError::NotFinite { .. })
    ));
    assert!(matches!(
        parse_quantity("1 cm)", Kind::Length, Cgs),
        Err(UnitError::Syntax { .. })
    ));
}

#[test]
fn min_is_minutes_and_prefixes_bind_before_powers() {
    close(q("1 min", Kind::Time, Si), 60.0);
    close(q("1 ms", Kind::Time, Si), 1e-3);
    close(q("1 cm^3", Kind::Volume, Si), 1e-6);
    close(q("1 Ms", Kind::Time, Si), 1e6);
    close(q("1 MPa", Kind::Pressure, Si), 1e6);
    close(q("1 mPa s", Kind::Viscosity, Si), 1e-3);
}

#[test]
fn format_round_trips_in_every_system() {
    let kinds = [
        Kind::Length,
        Kind::Time,
        Kind::Mass,
        Kind::Velocity,
        Kind::Density,
        Kind::Viscosity,
        Kind::KinematicViscosity,
        Kind::Pressure,
        Kind::Volume,
        Kind::Frequency,
        Kind::Stiffness,
        Kind::Damping,
        Kind::Dimensionless,
    ];
    for sys in UnitSystem::ALL {
        for kind in kinds {
            for v in [0.0123456, 1.0, 3.5e-7, 2.0e8, -42.0] {
                let s = format(v, kind, sys);
                let back = q(&s, kind, sys);
                assert!(
                    (back - v).abs() <= 1e-5 * v.abs(),
                    "{kind:?} {sys}: {s} -> {back}"
                );
            }
        }
    }
    assert_eq!(format(0.01, Kind::Viscosity, Cgs), "0.01 g/(cm s)");
    assert_eq!(format(1e-10, Kind::Dimensionless, Cgs), "1e-10");
    assert_eq!(format(1.0 / 3.0, Kind::Length, Si), "0.333333 m");
    assert_eq!(format(32.0, Kind::Length, Nondimensional), "32");
}

#[test]
fn mm_g_s_pressure_is_pascal() {
    close(convert_between(1.0, Kind::Pressure, MmGS, Si), 1.0);
    close(convert_between(1.0, Kind::Viscosity, MmGS, Si), 1.0);
    close(convert_between(1.0, Kind::Viscosity, Cgs, Si), 0.1);
}
