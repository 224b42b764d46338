//! The esophagus's diagnostics (docs/esophagus.md, "Diagnostics"): per tube section the
//! cross-sectional area (CSA) of the lumen (the bolus) and of every layer, the muscle CSA
//! (CM + LM), the centreline pressure relative to the ambient; and the bolus's volume,
//! centroid, head and tail, the pressure maximum and the contraction segment.
//!
//! - CSA of ring `i` at section `k`: the shoelace area of its nodes projected on the x-y
//!   plane about the axis, `A = 1/2 Σ_j (x_j y_{j+1} - x_{j+1} y_j)`; a layer's CSA is the
//!   area of its outer bounding ring minus its inner one's.
//! - The section's height `z_k`: the mean z of its ring-0 (lumen) nodes.
//! - Centreline pressure at `z`: the composite cell pressure interpolated to `(c_x, c_y, z)`
//!   with the tent weights `Π_d max(0, 1 - |x_d - c_d| / h_d)` over the composite cells,
//!   normalised by their sum (the trilinear interpolant on a uniform grid).
//! - Ambient pressure: the mean over the composite cells farther than `r_ambient` from the
//!   axis within the tube's z range, `r_ambient` = the wall's largest outer radius at t = 0
//!   plus two cells of the coarsest level (outside the tube and its kernel support); 0 when no
//!   cell qualifies.
//! - Bolus: the lumen CSA's excess over its rest value `A_0` (the ring-0 polygon at rest),
//!   `e_k = max(A_k - A_0, 0)`; volume `Σ e_k Δz_k` (trapezoid in the current heights),
//!   centroid `Σ z_k e_k Δz_k / Σ e_k Δz_k`; head and tail: the lowest and highest `z` of the
//!   connected run of sections around the largest excess where `e_k >= 5 %` of it.
//! - The body: the sections at or above the open lower end's outlet (`z_ref >= ℓ`, the
//!   `[structure.outlet]` length; every section without one). Its bolus volume is the same
//!   sum over the body's sections: the outlet's wide rest lumen (a relaxed lower sphincter)
//!   breathes with the bolus's pressure before any bolus arrives (docs/esophagus.md, "Bolus
//!   volume"), which is the outlet's elasticity, not bolus.

use super::PressureCells;
use crate::model::esophagus::{EsophagusMesh, EsophagusSpec};

/// 1 mmHg in Pa.
pub const MMHG_PA: f64 = crate::io::units::MMHG_PA;

/// What the diagnostics need of an esophagus: its mesh (translated like the structure), axis,
/// spec and the ambient radius.
#[derive(Clone, Debug)]
pub struct EsophagusGeometry {
    /// The generated mesh, nodes where the structure's are at t = 0.
    pub mesh: EsophagusMesh,
    /// Axis (x, y).
    pub center: [f64; 2],
    /// The generator's input (muscles, bolus, length).
    pub spec: EsophagusSpec,
    /// Cells farther than this from the axis are ambient.
    pub r_ambient: f64,
    /// Rest CSA of the lumen at every section (ring 0 at the reference positions; larger
    /// over an open lower end).
    pub lumen_rest_area: Vec<f64>,
    /// Bottom end's z (the reference tube's z = 0).
    pub z0: f64,
    /// The pressure maximum is sought over the sections at least this far (reference height)
    /// from either end: the ends are boundaries (the held top end with the fluid above it,
    /// the free bottom end).
    pub end_margin: f64,
}

/// One section's row of the profile.
#[derive(Clone, Debug, PartialEq)]
pub struct ProfileRow {
    /// Section index.
    pub k: usize,
    /// Reference height above the bottom end.
    pub z_ref: f64,
    /// Current height (mean z of the section's lumen nodes).
    pub z: f64,
    /// Current height of the section's muscle (mean z of the CM layer's first ring's nodes):
    /// the mucosa slides along the muscle, so a section's lumen and muscle can be millimetres
    /// apart in z; the activation acts at this height.
    pub z_muscle: f64,
    /// Lumen CSA (length²).
    pub lumen: f64,
    /// CSA of every layer, inside out.
    pub layers: Vec<f64>,
    /// CSA of CM + LM.
    pub muscle: f64,
    /// Centreline pressure at `z` minus the ambient (pressure units).
    pub pressure: f64,
    /// The muscles' reduction ratio `a(z_ref, t)` (CM, LM).
    pub activation: [f64; 2],
}

/// The profile along the tube at one time.
#[derive(Clone, Debug, PartialEq)]
pub struct Profile {
    /// Time.
    pub time: f64,
    /// Ambient pressure subtracted (pressure units).
    pub ambient: f64,
    /// One row per section, bottom to top.
    pub rows: Vec<ProfileRow>,
}

/// The scalar figures of a profile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BolusFigures {
    /// Volume of the lumen's excess over rest (length³).
    pub volume: f64,
    /// The same over the body's sections (above the outlet; length³).
    pub body_volume: f64,
    /// Centroid z of the excess (NaN without a bolus).
    pub centroid: f64,
    /// Lowest z of the bolus (its head: it moves down).
    pub head: f64,
    /// Highest z of the bolus (its tail).
    pub tail: f64,
    /// Whether the bolus's head has reached the tube's lower end (the lowest section).
    pub at_lower_end: bool,
    /// Whether the bolus's head has reached the body's lowest section (the outlet's top; the
    /// tube's lowest section without an outlet).
    pub at_body_end: bool,
    /// z of the largest centreline pressure over the tube.
    pub p_max_z: f64,
    /// The largest centreline pressure (relative to ambient).
    pub p_max: f64,
    /// Current z of the contraction segment's ends (CM law), the segment clipped to the tube
    /// (NaN when off or wholly outside).
    pub segment: [f64; 2],
}

impl EsophagusGeometry {
    /// The geometry of `mesh` (already translated to the run's axis `center` and bottom `z0`),
    /// with `h0` the coarsest level's largest x-y cell size.
    pub fn new(
        mesh: EsophagusMesh,
        spec: EsophagusSpec,
        center: [f64; 2],
        z0: f64,
        h0: f64,
    ) -> Self {
        let t = &mesh.tube;
        let lumen_rest_area = (0..t.n_z)
            .map(|k| ring_area(t, &t.reference, 0, k, center))
            .collect();
        let r_ambient = spec.max_outer_radius() + 2.0 * h0;
        EsophagusGeometry {
            mesh,
            center,
            spec,
            r_ambient,
            lumen_rest_area,
            z0,
            end_margin: 0.0,
        }
    }

    /// The profile of nodes `x` and the composite pressure `p` at time `t`.
    pub fn profile(&self, x: &[[f64; 3]], p: &dyn PressureCells, t: f64) -> Profile {
        let tube = &self.mesh.tube;
        let n_layers = self.mesh.layer_names.len();
        let bounds: Vec<(usize, usize)> = (0..n_layers)
            .map(|l| {
                let r = self.mesh.layer_rings(l);
                (*r.start(), *r.end())
            })
            .collect();
        let ring_z = |i: usize| -> Vec<f64> {
            let nt = tube.ring_n_theta[i];
            (0..tube.n_z)
                .map(|k| {
                    let base = k * tube.nodes_per_section + tube.ring_offset[i];
                    x[base..base + nt].iter().map(|p| p[2]).sum::<f64>() / nt as f64
                })
                .collect()
        };
        let z = ring_z(0);
        let cm_ring = bounds
            .get(self.spec.muscles.cm_layer)
            .map_or(0, |&(inner, _)| inner);
        let z_muscle = ring_z(cm_ring);
        let ambient = self.ambient(p);
        let pressure = centreline_pressure(p, self.center, &z);
        let (cm, lm) = (self.spec.muscles.cm, self.spec.muscles.lm);
        let (cm_l, lm_l) = (self.spec.muscles.cm_layer, self.spec.muscles.lm_layer);
        let rows = (0..tube.n_z)
            .map(|k| {
                let area = |i: usize| ring_area(tube, x, i, k, self.center);
                let layers: Vec<f64> = bounds.iter().map(|&(a, b)| area(b) - area(a)).collect();
                let z_ref = k as f64 * tube.dz;
                ProfileRow {
                    k,
                    z_ref,
                    z: z[k],
                    z_muscle: z_muscle[k],
                    lumen: area(0),
                    muscle: layers.get(cm_l).copied().unwrap_or(0.0)
                        + layers.get(lm_l).copied().unwrap_or(0.0),
                    layers,
                    pressure: pressure[k] - ambient,
                    activation: [
                        cm.map_or(0.0, |m| m.reduction(z_ref, t)),
                        lm.map_or(0.0, |m| m.reduction(z_ref, t)),
                    ],
                }
            })
            .collect();
        Profile {
            time: t,
            ambient,
            rows,
        }
    }

    /// Mean pressure of the composite cells beyond `r_ambient` within the tube's z range.
    fn ambient(&self, p: &dyn PressureCells) -> f64 {
        let (z_lo, z_hi) = (self.z0, self.z0 + self.spec.length);
        let (mut sum, mut vol) = (0.0, 0.0);
        let r2 = self.r_ambient * self.r_ambient;
        p.for_each_cell(&mut |c, dx, pc| {
            let (ux, uy) = (c[0] - self.center[0], c[1] - self.center[1]);
            if ux * ux + uy * uy > r2 && c[2] >= z_lo && c[2] <= z_hi {
                let v = dx[0] * dx[1] * dx[2];
                sum += v * pc;
                vol += v;
            }
        });
        if vol > 0.0 {
            sum / vol
        } else {
            0.0
        }
    }

    /// Index of the body's lowest section: the first with `z_ref >= ℓ` (the outlet's length;
    /// 0 without an outlet).
    pub fn body_lowest_section(&self) -> usize {
        let l = self.spec.outlet.map_or(0.0, |o| o.length);
        let t = &self.mesh.tube;
        (0..t.n_z)
            .find(|&k| k as f64 * t.dz >= l - 1e-9 * t.dz)
            .unwrap_or(0)
    }

    /// The bolus, pressure and segment figures of `profile`.
    pub fn figures(&self, profile: &Profile) -> BolusFigures {
        let rows = &profile.rows;
        let n = rows.len();
        let excess: Vec<f64> = rows
            .iter()
            .zip(&self.lumen_rest_area)
            .map(|(r, rest)| (r.lumen - rest).max(0.0))
            .collect();
        let dz = |k: usize| {
            let lo = rows[k.saturating_sub(1)].z;
            let hi = rows[(k + 1).min(n - 1)].z;
            0.5 * (hi - lo)
        };
        let body_lo = self.body_lowest_section();
        let (mut vol, mut mom, mut body) = (0.0, 0.0, 0.0);
        for k in 0..n {
            vol += excess[k] * dz(k);
            mom += rows[k].z * excess[k] * dz(k);
            if k >= body_lo {
                body += excess[k] * dz(k);
            }
        }
        let (kmax, emax) =
            excess
                .iter()
                .enumerate()
                .fold((0, 0.0), |m, (k, &e)| if e > m.1 { (k, e) } else { m });
        let (mut head, mut tail) = (f64::NAN, f64::NAN);
        if emax > 0.0 {
            let thr = 0.05 * emax;
            let (mut lo, mut hi) = (kmax, kmax);
            while lo > 0 && excess[lo - 1] >= thr {
                lo -= 1;
            }
            while hi + 1 < n && excess[hi + 1] >= thr {
                hi += 1;
            }
            head = rows[lo].z;
            tail = rows[hi].z;
        }
        let (lo, hi) = (self.end_margin, self.spec.length - self.end_margin);
        let (p_max_z, p_max) = rows.iter().filter(|r| r.z_ref >= lo && r.z_ref <= hi).fold(
            (f64::NAN, f64::NEG_INFINITY),
            |m, r| {
                if r.pressure > m.1 {
                    (r.z, r.pressure)
                } else {
                    m
                }
            },
        );
        let segment = match self.spec.muscles.cm {
            Some(m) => {
                let lo = m.wave.length - m.wave.speed * (profile.time - m.wave.t0);
                let hi = lo + m.wave.segment;
                let (zr_lo, zr_hi) = (lo.max(0.0), hi.min(m.wave.length));
                if zr_lo >= zr_hi {
                    [f64::NAN; 2]
                } else {
                    [current_z(rows, zr_lo), current_z(rows, zr_hi)]
                }
            }
            None => [f64::NAN; 2],
        };
        BolusFigures {
            volume: vol,
            centroid: if vol > 0.0 { mom / vol } else { f64::NAN },
            head,
            tail,
            at_lower_end: head <= rows[0].z,
            body_volume: body,
            at_body_end: head <= rows[body_lo.min(n - 1)].z,
            p_max_z,
            p_max,
            segment,
        }
    }
}

/// `max_i |V_i - V_0| / V_0` over the volumes `v` of a window (the caller cuts it where the
/// bolus arrives); 0 for an empty window, and NaN when a volume is NaN, which no bound
/// accepts. The one reduction behind the bolus-volume figure of `bolus verify esophagus`,
/// `bolus compare` and a run's summary.
pub fn max_rel_change(v: &[f64]) -> f64 {
    let Some(&v0) = v.first() else {
        return 0.0;
    };
    v.iter()
        .map(|x| ((x - v0) / v0).abs())
        .fold(0.0, crate::ib::integrator::nan_max)
}

/// The muscle's current z at reference height `z_ref`, linear between sections; NaN outside
/// the tube.
fn current_z(rows: &[ProfileRow], z_ref: f64) -> f64 {
    let n = rows.len();
    if n < 2 || z_ref < rows[0].z_ref || z_ref > rows[n - 1].z_ref {
        return f64::NAN;
    }
    let k = rows.partition_point(|r| r.z_ref <= z_ref).clamp(1, n - 1);
    let (a, b) = (&rows[k - 1], &rows[k]);
    let s = (z_ref - a.z_ref) / (b.z_ref - a.z_ref);
    a.z_muscle + s * (b.z_muscle - a.z_muscle)
}

/// Shoelace area of ring `i`'s nodes at section `k` about `center`, projected on x-y.
pub fn ring_area(
    t: &crate::model::TubeMesh,
    x: &[[f64; 3]],
    i: usize,
    k: usize,
    center: [f64; 2],
) -> f64 {
    let nt = t.ring_n_theta[i];
    let base = k * t.nodes_per_section + t.ring_offset[i];
    let ring = &x[base..base + nt];
    let mut a = 0.0;
    for j in 0..nt {
        let p = ring[j];
        let q = ring[(j + 1) % nt];
        a += (p[0] - center[0]) * (q[1] - center[1]) - (q[0] - center[0]) * (p[1] - center[1]);
    }
    0.5 * a
}

/// The composite pressure at `(center, z)` for every `z` of `zs` (in any order): tent-weighted
/// over the composite cells, NaN where no cell reaches.
pub fn centreline_pressure(p: &dyn PressureCells, center: [f64; 2], zs: &[f64]) -> Vec<f64> {
    if zs.windows(2).any(|w| w[1] < w[0]) {
        // a folded lumen (sections out of order in z): sample sorted, return in order
        let mut order: Vec<usize> = (0..zs.len()).collect();
        order.sort_by(|&a, &b| zs[a].total_cmp(&zs[b]));
        let sorted: Vec<f64> = order.iter().map(|&i| zs[i]).collect();
        let ps = centreline_pressure(p, center, &sorted);
        let mut out = vec![f64::NAN; zs.len()];
        for (k, &i) in order.iter().enumerate() {
            out[i] = ps[k];
        }
        return out;
    }
    let mut sum = vec![0.0; zs.len()];
    let mut wsum = vec![0.0; zs.len()];
    p.for_each_cell(&mut |c, dx, pc| {
        let wx = 1.0 - (c[0] - center[0]).abs() / dx[0];
        let wy = 1.0 - (c[1] - center[1]).abs() / dx[1];
        if wx <= 0.0 || wy <= 0.0 {
            return;
        }
        let lo = zs.partition_point(|&z| z <= c[2] - dx[2]);
        for (s, &z) in zs.iter().enumerate().skip(lo) {
            let wz = 1.0 - (z - c[2]).abs() / dx[2];
            if z >= c[2] + dx[2] {
                break;
            }
            if wz > 0.0 {
                let w = wx * wy * wz;
                sum[s] += w * pc;
                wsum[s] += w;
            }
        }
    });
    sum.iter()
        .zip(&wsum)
        .map(|(s, w)| if *w > 0.0 { s / w } else { f64::NAN })
        .collect()
}

/// One column of a profile: its name (the CSV header's), unit and one value per section.
#[derive(Clone, Debug, PartialEq)]
pub struct ProfileColumn {
    pub name: String,
    pub unit: crate::io::series::Unit,
    pub values: Vec<f64>,
}

impl Profile {
    /// The columns after `k` of [`Profile::csv`] (`z_ref, z, z_muscle, lumen_csa,
    /// <layer>_csa..., muscle_csa, pressure_pa, pressure_mmhg, cm_activation,
    /// lm_activation`): lengths and areas in the run's units, the pressure in Pa and mmHg
    /// when `pa_per_unit` converts the run's pressure unit to Pa.
    pub fn columns(&self, layer_names: &[String], pa_per_unit: f64) -> Vec<ProfileColumn> {
        use crate::io::series::Unit;
        let col = |name: &str, unit: Unit, f: &dyn Fn(&ProfileRow) -> f64| ProfileColumn {
            name: name.to_string(),
            unit,
            values: self.rows.iter().map(f).collect(),
        };
        let mut v = vec![
            col("z_ref", Unit::Length, &|r| r.z_ref),
            col("z", Unit::Length, &|r| r.z),
            col("z_muscle", Unit::Length, &|r| r.z_muscle),
            col("lumen_csa", Unit::Area, &|r| r.lumen),
        ];
        for (i, n) in layer_names.iter().enumerate() {
            v.push(col(&format!("{n}_csa"), Unit::Area, &|r| r.layers[i]));
        }
        v.extend([
            col("muscle_csa", Unit::Area, &|r| r.muscle),
            col("pressure_pa", Unit::Pa, &|r| r.pressure * pa_per_unit),
            col("pressure_mmhg", Unit::MmHg, &|r| {
                r.pressure * pa_per_unit / MMHG_PA
            }),
            col("cm_activation", Unit::Dimensionless, &|r| r.activation[0]),
            col("lm_activation", Unit::Dimensionless, &|r| r.activation[1]),
        ]);
        v
    }

    /// The section indices `k` of the rows.
    pub fn sections(&self) -> Vec<u64> {
        self.rows.iter().map(|r| r.k as u64).collect()
    }

    /// The CSV text: a comment line with the time and ambient pressure, a header, one row a
    /// section (`k`, then the [`Profile::columns`]).
    pub fn csv(&self, layer_names: &[String], pa_per_unit: f64) -> String {
        self.csv_of(&self.columns(layer_names, pa_per_unit), pa_per_unit)
    }

    /// [`Profile::csv`] of its `columns`, already computed.
    pub fn csv_of(&self, columns: &[ProfileColumn], pa_per_unit: f64) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "# t = {:e}; pressure relative to the ambient {:e} Pa (mean beyond the wall)",
            self.time,
            self.ambient * pa_per_unit
        );
        s.push('k');
        for c in columns {
            let _ = write!(s, ",{}", c.name);
        }
        s.push('\n');
        for (i, r) in self.rows.iter().enumerate() {
            let _ = write!(s, "{}", r.k);
            for c in columns {
                let _ = write!(s, ",{:e}", c.values[i]);
            }
            s.push('\n');
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::esophagus::{generate_esophagus, paper_case, BolusSpec, OutletSpec};

    /// A pressure field `p(x)` on cubes of side `h` over a box.
    struct Field<F: Fn([f64; 3]) -> f64> {
        h: f64,
        n: [i64; 3],
        lo: [f64; 3],
        f: F,
    }

    impl<F: Fn([f64; 3]) -> f64> PressureCells for Field<F> {
        fn for_each_cell(&self, g: &mut dyn FnMut([f64; 3], [f64; 3], f64)) {
            for i in 0..self.n[0] {
                for j in 0..self.n[1] {
                    for k in 0..self.n[2] {
                        let c = [
                            self.lo[0] + (i as f64 + 0.5) * self.h,
                            self.lo[1] + (j as f64 + 0.5) * self.h,
                            self.lo[2] + (k as f64 + 0.5) * self.h,
                        ];
                        g(c, [self.h; 3], (self.f)(c));
                    }
                }
            }
        }
        fn x_extent(&self) -> f64 {
            self.n[0] as f64 * self.h
        }
    }

    #[test]
    fn the_centreline_pressure_is_exact_for_a_linear_field() {
        let f = Field {
            h: 0.5,
            n: [12, 12, 40],
            lo: [-3.0, -3.0, 0.0],
            f: |c: [f64; 3]| 2.0 + 0.3 * c[0] - 0.2 * c[1] + 1.5 * c[2],
        };
        let zs: Vec<f64> = (1..38).map(|k| 0.3 + 0.5 * k as f64).collect();
        let p = centreline_pressure(&f, [0.1, -0.2], &zs);
        for (z, p) in zs.iter().zip(&p) {
            let exact = 2.0 + 0.03 + 0.04 + 1.5 * z;
            assert!((p - exact).abs() < 1e-12, "z {z}: {p} vs {exact}");
        }
    }

    #[test]
    fn the_centreline_pressure_of_a_folded_lumen_keeps_each_heights_value() {
        let f = Field {
            h: 0.5,
            n: [12, 12, 40],
            lo: [-3.0, -3.0, 0.0],
            f: |c: [f64; 3]| 1.5 * c[2],
        };
        let zs = [3.2, 7.9, 5.1, 12.0, 9.3];
        let p = centreline_pressure(&f, [0.0, 0.0], &zs);
        for (z, p) in zs.iter().zip(&p) {
            assert!((p - 1.5 * z).abs() < 1e-12, "z {z}: {p}");
        }
    }

    #[test]
    fn csa_of_the_layers_at_rest_and_of_the_bolus() {
        let mut spec = paper_case(1).unwrap();
        spec.length = 10.0;
        spec.dz = 0.5;
        let bolus = BolusSpec {
            volume: 30.0,
            length: 5.0,
            z_bottom: 2.0,
        };
        spec.bolus = Some(bolus);
        let mesh = generate_esophagus(&spec).unwrap();
        let geo = EsophagusGeometry::new(mesh.clone(), spec.clone(), [0.0, 0.0], 0.0, 0.5);
        let zero = Field {
            h: 0.5,
            n: [4, 4, 4],
            lo: [-1.0, -1.0, 0.0],
            f: |_| 0.0,
        };
        let prof = geo.profile(&mesh.tube.nodes, &zero, 0.0);
        let poly = |n: usize, r: f64| {
            0.5 * n as f64 * r * r * (2.0 * std::f64::consts::PI / n as f64).sin()
        };
        for row in &prof.rows {
            // plane strain: every layer keeps its polygonal rest area at every section
            for (l, a) in row.layers.iter().enumerate() {
                let [ra, rb] = mesh.layer_radii[l];
                let rings = mesh.layer_rings(l);
                let (na, nb) = (
                    mesh.tube.ring_n_theta[*rings.start()],
                    mesh.tube.ring_n_theta[*rings.end()],
                );
                let open = bolus.opening(0.3, row.z_ref);
                let rest = poly(nb, (rb * rb + open).sqrt()) - poly(na, (ra * ra + open).sqrt());
                assert!(
                    (a - rest).abs() < 1e-9,
                    "layer {l} at {}: {a} vs {rest}",
                    row.z_ref
                );
            }
        }
        let fig = geo.figures(&prof);
        // the excess's centroid is the bump's centre; its volume the asked one within the
        // 64-gon's deficit (1.6e-3) and the trapezoid over 0.5 mm sections
        assert!(
            (fig.centroid - bolus.centre()).abs() < 1e-9,
            "{}",
            fig.centroid
        );
        assert!((fig.volume - 30.0).abs() / 30.0 < 5e-3, "{}", fig.volume);
        assert!(fig.head >= 2.0 && fig.head < 3.0 && fig.tail > 6.0 && fig.tail <= 7.0);
    }

    #[test]
    fn the_body_volume_leaves_out_the_outlet() {
        let mut spec = paper_case(1).unwrap();
        spec.length = 12.0;
        spec.dz = 0.5;
        spec.outlet = Some(OutletSpec {
            radius: 0.9,
            length: 2.0,
        });
        let zero = Field {
            h: 0.5,
            n: [4, 4, 4],
            lo: [-1.0, -1.0, 0.0],
            f: |_| 0.0,
        };
        let at = |z_bottom: f64| {
            let mut spec = spec.clone();
            spec.bolus = Some(BolusSpec {
                volume: 30.0,
                length: 5.0,
                z_bottom,
            });
            let mesh = generate_esophagus(&spec).unwrap();
            let geo = EsophagusGeometry::new(mesh.clone(), spec, [0.0, 0.0], 0.0, 0.5);
            assert_eq!(geo.body_lowest_section(), 4);
            (geo, mesh.tube.nodes)
        };
        // a bolus wholly in the body: the same volume; then the outlet's sections (z < 2 mm)
        // dilated by 20 %: the tube's volume grows, the body's does not
        let (geo, mut x) = at(4.0);
        let f = geo.figures(&geo.profile(&x, &zero, 0.0));
        assert!((f.body_volume - f.volume).abs() < 1e-12 && !f.at_body_end);
        for p in x.iter_mut().filter(|p| p[2] < 1.9) {
            p[0] *= 1.2;
            p[1] *= 1.2;
        }
        let g = geo.figures(&geo.profile(&x, &zero, 0.0));
        assert!(g.volume > f.volume + 1.0, "{} vs {}", g.volume, f.volume);
        assert!((g.body_volume - f.body_volume).abs() < 1e-12);
        // a bolus whose head is in the outlet: at the body's end, not at the tube's
        let (geo, x) = at(0.5);
        let f = geo.figures(&geo.profile(&x, &zero, 0.0));
        assert!(f.at_body_end && !f.at_lower_end, "{f:?}");
        assert!(f.body_volume < f.volume - 1.0, "{f:?}");
    }
}
