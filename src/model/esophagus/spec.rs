//! What the esophagus generator builds: layers with radii, Lagrangian spacings and a modulus
//! per fiber family, the mucosa's fiber arrangement, and the initial bolus (docs/esophagus.md,
//! "The model"). Lengths in the run's length unit, moduli in its pressure unit; the paper's
//! values ([`EsophagusSpec::paper`]) are in mm, g, s (pressure in Pa).

use crate::fiber::activation::MuscleActivation;

/// Fiber families of one layer: Young's modulus `S` per family (pressure units); a family with
/// modulus 0 has no elements (the IF layer: radial fibers only).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LayerModuli {
    /// Radial springs (between rings).
    pub radial: f64,
    /// Circumferential springs (around a ring).
    pub circumferential: f64,
    /// Axial springs (along z on a ring).
    pub axial: f64,
    /// Axial beams, `c_b = S I / A` (the axial fibers' bending).
    pub beam: f64,
    /// Each of the two helical families (case 3's mucosa), 0 elsewhere.
    pub helical: f64,
}

impl LayerModuli {
    /// Radial, circumferential and axial fibers of moduli `(s_r, s_c, s_a)`, beams with the
    /// axial modulus, no helices.
    pub fn orthogonal(s_r: f64, s_c: f64, s_a: f64) -> Self {
        LayerModuli {
            radial: s_r,
            circumferential: s_c,
            axial: s_a,
            beam: s_a,
            helical: 0.0,
        }
    }

    /// Two helical families of modulus `s_h` joined by radial springs of modulus `s_r`; no
    /// circumferential or axial springs; beams with the helices' modulus.
    pub fn helical(s_h: f64, s_r: f64) -> Self {
        LayerModuli {
            radial: s_r,
            circumferential: 0.0,
            axial: 0.0,
            beam: s_h,
            helical: s_h,
        }
    }

    /// The largest modulus (the stiffness rule's `S_max`).
    pub fn max(&self) -> f64 {
        [
            self.radial,
            self.circumferential,
            self.axial,
            self.beam,
            self.helical,
        ]
        .into_iter()
        .fold(0.0, f64::max)
    }
}

/// One layer of the wall, `inner_radius <= r <= outer_radius` at rest.
#[derive(Clone, Debug, PartialEq)]
pub struct LayerSpec {
    /// Short name (`IM`, `OM`, `IF`, `CM`, `LM`), used in diagnostics and ParaView.
    pub name: String,
    /// Inner radius at rest (the previous layer's outer radius).
    pub inner_radius: f64,
    /// Outer radius at rest.
    pub outer_radius: f64,
    /// Target radial node spacing `dr`: the layer gets `round((b - a)/dr)` ring intervals.
    pub dr: f64,
    /// Nodes around each of the layer's rings, `N_θ`.
    pub n_theta: usize,
    /// Moduli of the layer's fiber families.
    pub moduli: LayerModuli,
}

impl LayerSpec {
    /// Number of ring intervals across the layer, at least 1.
    pub fn intervals(&self) -> usize {
        (((self.outer_radius - self.inner_radius) / self.dr).round() as usize).max(1)
    }

    /// Rest radius of the layer's outermost own ring, its sparsest with its `N_θ`: the next
    /// layer owns the interface ring; the last layer (`last`) owns the outer wall.
    pub fn outer_own_ring(&self, last: bool) -> f64 {
        let (a, b, m) = (self.inner_radius, self.outer_radius, self.intervals());
        if last {
            b
        } else {
            a + (m - 1) as f64 * (b - a) / m as f64
        }
    }
}

/// The initial bolus: the lumen opened over `[z_bottom, z_bottom + length]` (reference
/// heights above the tube's bottom end) to the radius
/// `R_b(z)^2 = a^2 + (R_max^2 - a^2) sin^2(pi (z - z_bottom) / length)`, `a` the lumen
/// radius at rest, with `R_max` chosen so the opened lumen holds `volume` more than at rest:
/// `pi (R_max^2 - a^2) length / 2 = volume` (docs/esophagus.md, "The initial bolus").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BolusSpec {
    /// Volume added to the resting lumen (length³; 1 mL = 1000 mm³).
    pub volume: f64,
    /// Axial extent of the bolus.
    pub length: f64,
    /// Reference height of the bolus's lower end above the tube's bottom end.
    pub z_bottom: f64,
}

impl BolusSpec {
    /// The bolus's largest radius `R_max` for a lumen of rest radius `a`.
    pub fn max_radius(&self, a: f64) -> f64 {
        (a * a + 2.0 * self.volume / (std::f64::consts::PI * self.length)).sqrt()
    }

    /// `R_b(z)^2 - a^2 >= 0`: how much the plane-strain map opens the lumen at height `z`.
    pub fn opening(&self, a: f64, z: f64) -> f64 {
        let s = (z - self.z_bottom) / self.length;
        if !(0.0..=1.0).contains(&s) {
            return 0.0;
        }
        let rm = self.max_radius(a);
        (rm * rm - a * a) * (std::f64::consts::PI * s).sin().powi(2)
    }

    /// Reference height of the bolus's centre.
    pub fn centre(&self) -> f64 {
        self.z_bottom + 0.5 * self.length
    }
}

/// An open lower end (a relaxed lower sphincter): the tube's rest geometry near its bottom
/// end is the plane-strain map `r -> sqrt(r² + c(z))` of the cylinder, with
/// `c(z) = (R_o² - a²) cos²(π z / (2 ℓ))` for `z < ℓ` and 0 above, so the lumen's rest
/// radius rises smoothly from `a` at `z = ℓ` to `R_o` at the bottom end `z = 0`. The map keeps
/// every annulus's area at every height, so the wall's volume, and every patch's, is the
/// cylinder's (docs/esophagus.md, "The open lower end").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutletSpec {
    /// The lumen's rest radius `R_o` at the bottom end (> the lumen radius `a`).
    pub radius: f64,
    /// The axial extent `ℓ` of the opening, from the bottom end.
    pub length: f64,
}

impl OutletSpec {
    /// `c(z) >= 0`, the rest geometry's opening at reference height `z` for a lumen of rest
    /// radius `a`.
    pub fn opening(&self, a: f64, z: f64) -> f64 {
        if !(0.0..self.length).contains(&z) {
            return 0.0;
        }
        let w = (0.5 * std::f64::consts::PI * z / self.length).cos();
        (self.radius * self.radius - a * a) * w * w
    }
}

/// The circular muscle's contraction and the longitudinal muscle's shortening (DESIGN §1.5):
/// the CM layer's circumferential springs and the LM layer's axial springs take these
/// rest-length laws (heights measured from the tube's bottom end).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MuscleSpec {
    /// CM contraction, on the CM's circumferential springs.
    pub cm: Option<MuscleActivation>,
    /// LM shortening, on the LM's axial springs.
    pub lm: Option<MuscleActivation>,
    /// Index of the CM layer in [`EsophagusSpec::layers`].
    pub cm_layer: usize,
    /// Index of the LM layer.
    pub lm_layer: usize,
}

/// The whole esophagus: layers from the lumen out, length, axial spacing, helix angle,
/// bolus, muscles.
#[derive(Clone, Debug, PartialEq)]
pub struct EsophagusSpec {
    /// Tube length `L` (bottom end at reference height 0, top end at `L`).
    pub length: f64,
    /// Layers from the inside out; layer 0's inner radius is the lumen radius at rest.
    pub layers: Vec<LayerSpec>,
    /// Axial node spacing `dz` of every ring (`N_z = round(L/dz) + 1` sections).
    pub dz: f64,
    /// Helix angle of case 3's mucosal fibers against the tube axis, radians (`0 < α < π/2`).
    pub helix_angle: f64,
    /// Hold every node of the top section (`z = L`) by a target point.
    pub hold_top: bool,
    /// Hold every node of the bottom section (`z = 0`) by a target point too (the paper's
    /// lower end is free).
    pub hold_bottom: bool,
    /// The initial bolus, if any.
    pub bolus: Option<BolusSpec>,
    /// An open lower end, if any (the paper's tube is a cylinder: `None`).
    pub outlet: Option<OutletSpec>,
    /// Muscle activation.
    pub muscles: MuscleSpec,
}

/// Names of the paper's five layers, inside out.
pub const PAPER_LAYERS: [&str; 5] = ["IM", "OM", "IF", "CM", "LM"];

impl EsophagusSpec {
    /// Kou et al. (2015), case 1, in mm, g, s (moduli in Pa): layers IM 0.3-0.7, OM 0.7-3.5, IF 3.5-4.1,
    /// CM 4.1-4.7, LM 4.7-5.3 with Table 5's `dr` and `N_θ` (64 in the mucosa, 128 outside),
    /// muscle fibers 4 kPa, IF radial 0.4 Pa, mucosa 4 / 4 / 40 Pa
    /// (radial / circumferential / axial); `dz = 0.4` (Table 5's IM spacing, here on every
    /// layer); no bolus or activation (see [`crate::model::esophagus::paper_case`]).
    pub fn paper() -> Self {
        let muscle = LayerModuli::orthogonal(4000.0, 4000.0, 4000.0);
        let mucosa = LayerModuli::orthogonal(4.0, 4.0, 40.0);
        let layer = |name: &str, a: f64, b: f64, dr: f64, n_theta: usize, moduli| LayerSpec {
            name: name.into(),
            inner_radius: a,
            outer_radius: b,
            dr,
            n_theta,
            moduli,
        };
        EsophagusSpec {
            length: 240.0,
            layers: vec![
                layer("IM", 0.3, 0.7, 0.2, 64, mucosa),
                layer("OM", 0.7, 3.5, 0.4, 64, mucosa),
                layer(
                    "IF",
                    3.5,
                    4.1,
                    0.3,
                    128,
                    LayerModuli::orthogonal(0.4, 0.0, 0.0),
                ),
                layer("CM", 4.1, 4.7, 0.3, 128, muscle),
                layer("LM", 4.7, 5.3, 0.2, 128, muscle),
            ],
            dz: 0.4,
            helix_angle: std::f64::consts::FRAC_PI_4,
            hold_top: true,
            hold_bottom: false,
            bolus: None,
            outlet: None,
            muscles: MuscleSpec {
                cm: None,
                lm: None,
                cm_layer: 3,
                lm_layer: 4,
            },
        }
    }

    /// Lumen radius at rest (layer 0's inner radius).
    pub fn lumen_radius(&self) -> f64 {
        self.layers[0].inner_radius
    }

    /// Where the bolus is widest, the radius of a ring at rest radius `r` (the plane-strain
    /// map `r -> sqrt(r² + R_max² - a²)`); `r` without a bolus.
    pub fn dilated_radius(&self, r: f64) -> f64 {
        let a = self.lumen_radius();
        let open = self.bolus.map_or(0.0, |b| b.max_radius(a).powi(2) - a * a);
        (r * r + open).sqrt()
    }

    /// The fewest nodes around layer `l` that keep them at most `h/2` apart where the bolus is
    /// widest: `ceil(4 π R / h)`, `R` the dilated radius of the layer's outermost own ring.
    pub fn min_n_theta_at_bolus(&self, l: usize, h: f64) -> usize {
        let last = l + 1 == self.layers.len();
        let r = self.dilated_radius(self.layers[l].outer_own_ring(last));
        (4.0 * std::f64::consts::PI * r / h).ceil() as usize
    }

    /// [`min_n_theta_at_bolus`](Self::min_n_theta_at_bolus) rounded up to a power of two (so
    /// that any two such layers' counts divide each other), at least 8.
    pub fn n_theta_for_dilation(&self, l: usize, h: f64) -> usize {
        self.min_n_theta_at_bolus(l, h).max(8).next_power_of_two()
    }

    /// Outer radius at rest.
    pub fn outer_radius(&self) -> f64 {
        self.layers.last().map_or(0.0, |l| l.outer_radius)
    }

    /// The largest modulus of any family (the stiffness rule's `S_max`).
    pub fn max_modulus(&self) -> f64 {
        self.layers
            .iter()
            .map(|l| l.moduli.max())
            .fold(0.0, f64::max)
    }

    /// The largest modulus a spring acts with: [`max_modulus`](Self::max_modulus) times the
    /// muscles' largest factor on the spring constant (`1/(1 - a0)` when the active strain is
    /// measured from the active rest length), for the stiffness time-step rule.
    pub fn max_effective_modulus(&self) -> f64 {
        let factor = [self.muscles.cm, self.muscles.lm]
            .iter()
            .flatten()
            .map(|m| m.max_stiffness_factor())
            .fold(1.0, f64::max);
        self.max_modulus() * factor
    }

    /// Number of axial sections `N_z`.
    pub fn n_z(&self) -> usize {
        (self.length / self.dz).round() as usize + 1
    }

    /// The rest geometry's opening `c(z)` at reference height `z` ([`OutletSpec::opening`];
    /// 0 without an outlet): a ring of cylinder radius `r` stands at `sqrt(r² + c(z))`.
    pub fn rest_opening(&self, z: f64) -> f64 {
        self.outlet
            .map_or(0.0, |o| o.opening(self.lumen_radius(), z))
    }

    /// Outer radius of the wall where it is widest: where the bolus is widest (the
    /// incompressible wall moved by the plane-strain map) or at an open lower end, or the
    /// resting outer radius without either.
    pub fn max_outer_radius(&self) -> f64 {
        let (a, b) = (self.lumen_radius(), self.outer_radius());
        let bolus = self
            .bolus
            .map_or(0.0, |bolus| bolus.max_radius(a).powi(2) - a * a);
        let outlet = self.outlet.map_or(0.0, |o| o.radius * o.radius - a * a);
        (b * b + bolus.max(outlet)).sqrt()
    }
}
