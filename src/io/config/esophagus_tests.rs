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
    assert_eq!(e.spec.outlet, None);
    let c = load(
        ESOPHAGUS,
        &[
            "structure.outlet.radius=\"2 mm\"",
            "structure.outlet.length=\"0.5 cm\"",
        ],
    )
    .unwrap();
    let Some(StructureSpec::Esophagus(o)) = &c.structure else {
        panic!("not an esophagus")
    };
    let outlet = o.spec.outlet.unwrap();
    assert_eq!((outlet.radius, outlet.length), (2.0, 5.0));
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

/// `n_theta = "auto"`: the power of two keeping the layer's nodes within h/2 where the bolus
/// is widest, computed here from the geometry, not from the code's helper.
#[test]
fn auto_n_theta_sizes_each_layer_for_the_dilated_state() {
    let all: Vec<String> = ["IM", "OM", "IF", "CM", "LM"]
        .iter()
        .map(|l| format!("structure.layers.{l}.n_theta=\"auto\""))
        .collect();
    let load_all = |v: &[String]| {
        let r: Vec<&str> = v.iter().map(String::as_str).collect();
        load(ESOPHAGUS, &r)
    };
    let c = load_all(&all).unwrap();
    let Some(StructureSpec::Esophagus(e)) = &c.structure else {
        panic!()
    };
    // h = 15 mm / 30 = 0.5 mm; the bolus 200 mm^3 over 10 mm: R_max^2 - a^2 = 2 V / (pi l)
    let open = 2.0 * 200.0 / (std::f64::consts::PI * 10.0);
    // outermost own rings at rest (paper radii and dr): IM 0.5, OM 3.1, IF 3.8, CM 4.4, LM 5.3
    for (l, r) in [0.5f64, 3.1, 3.8, 4.4, 5.3].iter().enumerate() {
        let n = e.spec.layers[l].n_theta;
        let spacing = |n: usize| 2.0 * std::f64::consts::PI * (r * r + open).sqrt() / n as f64;
        assert!(n.is_power_of_two(), "{l}: {n}");
        assert!(spacing(n) <= 0.25 + 1e-12, "{l}: {n} too sparse");
        assert!(n == 8 || spacing(n / 2) > 0.25, "{l}: {n} more than needed");
    }
    // the IM at 0.5 mm: 4 pi sqrt(0.25 + 12.73) / 0.5 = 90.6 -> 128
    assert_eq!(e.spec.layers[0].n_theta, 128);
    // an adaptive grid sizes for its finest cells: h = 0.25 mm doubles the IM's
    let mut amr = all.clone();
    amr.extend([
        "amr.max_levels=2".to_string(),
        "amr.ratio=[2, 2, 1]".to_string(),
    ]);
    let c = load_all(&amr).unwrap();
    let Some(StructureSpec::Esophagus(e)) = &c.structure else {
        panic!()
    };
    assert_eq!(e.spec.layers[0].n_theta, 256);
    // "auto" beside an explicit count that neither divides nor is a multiple of it
    let e = error_of(
        ESOPHAGUS,
        &[
            "structure.layers.IM.n_theta=\"auto\"",
            "structure.layers.OM.n_theta=96",
        ],
    );
    assert!(
        e.contains("structure.layers.OM.n_theta") && e.contains("128"),
        "{e}"
    );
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
    // an open lower end: its radius above the lumen's, its length inside the tube
    let e = error_of(
        ESOPHAGUS,
        &[
            "structure.outlet.radius=\"0.2 mm\"",
            "structure.outlet.length=4",
        ],
    );
    assert!(
        e.contains("structure.outlet.radius") && e.contains("> 0.3"),
        "{e}"
    );
    let e = error_of(
        ESOPHAGUS,
        &[
            "structure.outlet.radius=2",
            "structure.outlet.length=\"3 cm\"",
        ],
    );
    assert!(
        e.contains("structure.outlet.length") && e.contains("(0, 20]"),
        "{e}"
    );
    let e = error_of(ESOPHAGUS, &["structure.outlet.radius=2"]);
    assert!(
        e.contains("structure.outlet.length") && e.contains("missing"),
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
