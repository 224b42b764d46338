//! Mid-section measurements of a tube (docs/verification.md, "Dilation"): the inner
//! displacement `U(r_i)`, the inner pressure, and the pressure/fiber force balance across the
//! plane `y = c_y`, from the IB integrator on one level or a hierarchy ([`measure_tube`] over
//! any [`PressureCells`]).
use super::pressure_cells::PressureCells;
use crate::fiber::{image_near, spring_tension, stiffness_factor, Structure};
use crate::ib::DeltaKernel;
use crate::ib::IbIntegrator;
use crate::model::convert::FAMILY_CIRCUMFERENTIAL;
use crate::model::TubeMesh;

/// Where and how to measure.
#[derive(Clone, Copy, Debug)]
pub struct Section {
    /// Tube axis (x, y).
    pub center: [f64; 2],
    /// Rest inner radius `R_i`.
    pub rest_inner: f64,
    /// The mid-section window `[z_lo, z_hi]`: sections and cells whose z lies inside.
    pub window: [f64; 2],
}

/// What the window shows.
#[derive(Clone, Copy, Debug, Default)]
pub struct SectionState {
    /// `U(r_i) = mean_k |X_k - c| - R_i` over the inner-ring nodes in the window.
    pub u_ri: f64,
    /// Mean radius of the outer-ring nodes in the window.
    pub r_outer: f64,
    /// Inner pressure `P = mean p(inside) - mean p(outside)`: cells with `rho < r_i - w`
    /// against cells with `rho > r_o + w`, `w` the kernel half-width in x.
    pub p_inner: f64,
    /// `int (p - p_out) dx` along the line `y = c_y` (mean of the two cell rows beside it),
    /// averaged over the window's cells: force per length.
    pub p_line: f64,
    /// Fiber force per length across the half-plane cut `y = c_y`:
    /// `sum_springs T |d_y| / l` over circumferential springs crossing it, per section,
    /// divided by `dz` (`2 sum_j T_j cos(dθ/2) / dz`; docs/dilation.md, "Measurements").
    pub hoop: f64,
    /// `|p_line - hoop| / hoop`.
    pub balance_err: f64,
}

/// The structure side of a measurement: node positions (unwrapped), the structure and the
/// rest length of each spring at the measured time.
#[derive(Clone, Copy)]
pub struct TubeNodes<'a> {
    pub x: &'a [[f64; 3]],
    pub structure: &'a Structure,
    pub rest: &'a [f64],
}

/// Measures `it`'s current state: the composite pressure (each cell from the finest level
/// covering it); the exclusion width `w` is the widest node kernel's support half-width in x
/// (`half_width * max_k ell_x,k`; on one level `half_width * h`).
pub fn measure(it: &IbIntegrator, mesh: &TubeMesh, sec: &Section) -> SectionState {
    let nodes = TubeNodes {
        x: &it.x,
        structure: &it.structure,
        rest: it.core.rest_lengths(),
    };
    let ell = it
        .interaction
        .width
        .iter()
        .map(|w| w[0])
        .fold(0.0, f64::max);
    let w = it.transfer.kernel.half_width() * ell;
    measure_tube(nodes, &it.fluid, mesh, sec, w)
}

/// The mid-section figures of `nodes` over the pressure `p` ([`SectionState`]); `w` (length)
/// is the band beside the wall excluded from the inner and outer pressure means.
///
/// The line integral `p_line` sums `(p - p_out) dx dz` over the two cell rows beside
/// `y = c_y` in the window, divided by twice the window's cell length in z; on a composite grid
/// each point of the cut is read from the finest level covering it (the cut must lie on a
/// cell face of every level).
pub fn measure_tube(
    nodes: TubeNodes,
    p: &dyn PressureCells,
    mesh: &TubeMesh,
    sec: &Section,
    w: f64,
) -> SectionState {
    let [cx, cy] = sec.center;
    let inside = |z: f64| z >= sec.window[0] && z <= sec.window[1];
    let rho = |x: &[f64; 3]| ((x[0] - cx).powi(2) + (x[1] - cy).powi(2)).sqrt();
    // structure: inner and outer ring radii over the window's sections
    let sections: Vec<usize> = (0..mesh.n_z)
        .filter(|&k| inside(mesh.reference[k * mesh.nodes_per_section][2]))
        .collect();
    assert!(
        !sections.is_empty(),
        "no tube section inside the window {:?}",
        sec.window
    );
    let ring_mean = |ring: usize| {
        let (off, n) = (mesh.ring_offset[ring], mesh.ring_n_theta[ring]);
        let s: f64 = sections
            .iter()
            .flat_map(|&k| (0..n).map(move |j| k * mesh.nodes_per_section + off + j))
            .map(|i| rho(&nodes.x[i]))
            .sum();
        s / (n * sections.len()) as f64
    };
    let r_i = ring_mean(0);
    let r_o = ring_mean(mesh.ring_n_theta.len() - 1);
    // fiber force across y = c_y: circumferential springs whose nodes lie on both sides
    let period = nodes.structure.period;
    let mut hoop = 0.0;
    let in_window: Vec<bool> = (0..mesh.n_z).map(|k| sections.contains(&k)).collect();
    for (s, sp) in nodes.structure.springs.iter().enumerate() {
        if sp.family != FAMILY_CIRCUMFERENTIAL || !in_window[sp.i / mesh.nodes_per_section] {
            continue;
        }
        let a = nodes.x[sp.i];
        let b = image_near(a, nodes.x[sp.j], &period);
        if (a[1] >= cy) == (b[1] >= cy) {
            continue;
        }
        let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let rest = nodes.rest[s];
        let factor = stiffness_factor(&nodes.structure.rest_laws, sp, rest);
        hoop += spring_tension(sp, rest, factor, l) * d[1].abs() / l;
    }
    hoop /= sections.len() as f64 * mesh.dz;
    // fluid: inner and outer mean pressure
    let (mut pin, mut nin, mut pout, mut nout) = (0.0, 0usize, 0.0, 0usize);
    p.for_each_cell(&mut |x, _, v| {
        if !inside(x[2]) {
            return;
        }
        let r = rho(&x);
        if r < r_i - w {
            pin += v;
            nin += 1;
        } else if r > r_o + w {
            pout += v;
            nout += 1;
        }
    });
    assert!(
        nin > 0 && nout > 0,
        "no cells inside or outside the tube in the window"
    );
    let (pin, pout) = (pin / nin as f64, pout / nout as f64);
    // the line integral across y = c_y over the two cell rows beside it
    let (mut line, mut area) = (0.0, 0.0);
    p.for_each_cell(&mut |x, dx, v| {
        if !inside(x[2]) || (x[1] - cy).abs() >= dx[1] {
            return;
        }
        let faces = (x[1] - cy) / dx[1] + 0.5;
        assert!(
            (faces - faces.round()).abs() < 1e-9,
            "the cut y = {cy} must lie on a cell face"
        );
        line += (v - pout) * dx[0] * dx[2];
        area += dx[0] * dx[2];
    });
    // area = 2 rows x the domain's x extent x the window's cell length in z
    let p_line = line * p.x_extent() / area;
    SectionState {
        u_ri: r_i - sec.rest_inner,
        r_outer: r_o,
        p_inner: pin - pout,
        p_line,
        hoop,
        balance_err: (p_line - hoop).abs() / hoop,
    }
}

/// The steady-state residual of the paper's relaxation (docs/verification.md, "The paper's
/// protocol: inflation, then relaxation", which stops below 1e-3): the inertial
/// term against the pressure term, `rho max|u^{n+1} - u^n| / dt` over `max |G p|` (`p = rho
/// pi`, `pi` the solver's kinematic pressure), over every level, with `u_old` the velocity
/// (per level) before the last step of length `dt`. `G p` is taken on the faces between two
/// cells of the same patch (every face but the patch-boundary ones).
pub fn momentum_residual(it: &IbIntegrator, u_old: &[[bolus_amr::LevelData; 3]], dt: f64) -> f64 {
    let ns = &it.fluid;
    let mut du: f64 = 0.0;
    for (u, o) in ns.u.iter().flatten().zip(u_old.iter().flatten()) {
        for q in 0..u.num_patches() {
            let (a, b) = (u.patch(q), o.patch(q));
            for c in u.owned_points(q) {
                du = du.max((a.get(c[0], c[1], c[2]) - b.get(c[0], c[1], c[2])).abs());
            }
        }
    }
    let dudt = du / dt;
    let mut gp: f64 = 0.0;
    for p in &ns.pi {
        let g = &p.level.geom;
        for q in 0..p.num_patches() {
            let a = p.patch(q);
            let b = p.owned(q)[0];
            for c in b.iter() {
                for d in 0..3 {
                    let mut m = [c[0], c[1], c[2]];
                    m[d] -= 1;
                    if m[d] < b.lo[d] {
                        continue;
                    }
                    let v = (a.get(c[0], c[1], c[2]) - a.get(m[0], m[1], m[2])) / g.dx[d];
                    gp = gp.max(v.abs());
                }
            }
        }
    }
    // rho du/dt against G p = rho G pi: rho cancels
    dudt / gp
}
