//! The `kind = "esophagus"` section: the paper's cases as defaults, overrides, and errors that
//! name the key.

use super::tests::{error_of, load, replace};
use super::*;

/// A short case-1 esophagus in mm-g-s, every layer at its defaults but the length.
const ESOPHAGUS: &str = r#"
[run]
name = "eso"
units = "mm-g-s"
[domain]
lo = ["-7.5 mm", "-7.5 mm", "-5 mm"]
hi = ["7.5 mm", "7.5 mm", "25 mm"]
cells = [30, 30, 30]
[fluid]
density = "1 g/cm^3"
viscosity = "10 cP"
[time]
t_end = "1 ms"
[boundary]
x_lo = "traction"
x_hi = "traction"
y_lo = "traction"
y_hi = "traction"
z_lo = "traction"
z_hi = "traction"
[structure]
kind = "esophagus"
length = "20 mm"
z0 = 0
target_kappa = "5000 g/s^2"
[structure.bolus]
volume = "0.2 mL"
length = "10 mm"
z_bottom = "8 mm"
"#;

#[test]
fn an_esophagus_takes_the_papers_case_and_overrides() {
    let c = load(ESOPHAGUS, &[]).unwrap();
    let Some(StructureSpec::Esophagus(e)) = &c.structure else {
        panic!("not an esophagus")
    };
    assert_eq!(e.case, 1);
    let names: Vec<&str> = e.spec.layers.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(names, ["IM", "OM", "IF", "CM", "LM"]);
    // Pa is the mm-g-s pressure unit: the muscle's 4 kPa is 4000, the IF's 0.0004 kPa 0.4
    assert_eq!(e.spec.layers[3].moduli.circumferential, 4000.0);
    assert_eq!(e.spec.layers[2].moduli.radial, 0.4);
    assert_eq!(e.spec.layers[2].moduli.axial, 0.0);
    let cm = e.spec.muscles.cm.unwrap();
    assert_eq!(cm.wave.speed, 100.0);
    assert_eq!(cm.wave.length, 20.0);
    // 0.2 mL in mm^3
    assert!((e.spec.bolus.unwrap().volume - 200.0).abs() < 1e-12);
    // S_max sets the stiffness dt; the active strain (the default) stiffens the CM's active
    // springs by 1/(1 - 0.6): 0.2 * 0.5 mm * sqrt(1e-3 / 10000)
    assert_eq!(cm.strain, crate::fiber::ActiveStrain::Active);
    assert!((c.dt() - 0.2 * 0.5 * (1e-3f64 / 10000.0).sqrt()).abs() < 1e-15);
    let r = load(
        ESOPHAGUS,
        &[
            "structure.cm.strain=\"reference\"",
            "structure.lm.strain=\"reference\"",
        ],
    )
    .unwrap();
    assert!((r.dt() - 0.2 * 0.5 * (1e-3f64 / 4000.0).sqrt()).abs() < 1e-15);
    let Some(StructureSpec::Esophagus(er)) = &r.structure else {
        panic!()
    };
    assert_eq!(
        er.spec.muscles.cm.unwrap().strain,
        crate::fiber::ActiveStrain::Reference
    );
    // case 2 is Gaussian with lambda 10 mm; a key overrides a case default
    let c2 = load(ESOPHAGUS, &["structure.case=2", "structure.cm.a0=0.4"]).unwrap();
    let Some(StructureSpec::Esophagus(e2)) = &c2.structure else {
        panic!()
    };
    assert_eq!(
        e2.spec.muscles.cm.unwrap().profile,
        crate::fiber::ActivationProfile::Gaussian {
            a0: 0.4,
            lambda: 10.0
        }
    );
    // case 3: helical mucosa, radial ten times weaker
    let c3 = load(ESOPHAGUS, &["structure.case=3"]).unwrap();
    let Some(StructureSpec::Esophagus(e3)) = &c3.structure else {
        panic!()
    };
    assert_eq!(e3.spec.layers[0].moduli.helical, 4000.0);
    assert_eq!(e3.spec.layers[0].moduli.radial, 400.0);
    assert_eq!(e3.spec.layers[1].moduli.circumferential, 0.0);
}

#[test]
fn esophagus_errors_name_the_key() {
    let e = error_of(ESOPHAGUS, &["structure.cm.a0=1.2"]);
    assert!(e.contains("structure.cm.a0") && e.contains("[0, 1)"), "{e}");
    let e = error_of(ESOPHAGUS, &["structure.layers.CM.n_theta=100"]);
    assert!(
        e.contains("structure.layers.CM.n_theta") && e.contains("128"),
        "{e}"
    );
    let e = error_of(ESOPHAGUS, &["structure.layers.XX.dr=1"]);
    assert!(
        e.contains("structure.layers.XX") && e.contains("IM, OM, IF, CM, LM"),
        "{e}"
    );
    let e = error_of(ESOPHAGUS, &["structure.bolus.z_bottom=15"]);
    assert!(
        e.contains("structure.bolus.z_bottom") && e.contains("<= the tube's length"),
        "{e}"
    );
    let e = error_of(ESOPHAGUS, &["structure.lm.strain=\"passive\""]);
    assert!(
        e.contains("structure.lm.strain") && e.contains("\"active\", \"active-rest\" or"),
        "{e}"
    );
    let e = error_of(ESOPHAGUS, &["structure.case=4"]);
    assert!(e.contains("structure.case") && e.contains("[1, 3]"), "{e}");
    let e = error_of(ESOPHAGUS, &["structure.cm.profile=\"gaussian\""]);
    assert!(
        e.contains("structure.cm.lambda") && e.contains("missing"),
        "{e}"
    );
    // the bolus's wall outside the box
    let e = error_of(ESOPHAGUS, &["structure.bolus.volume=\"1 mL\""]);
    assert!(e.contains("does not fit in the domain"), "{e}");
    let e = error_of(
        &replace(
            ESOPHAGUS,
            "units = \"mm-g-s\"",
            "units = \"nondimensional\"",
        ),
        &[],
    );
    assert!(e.contains("run.units"), "{e}");
}
