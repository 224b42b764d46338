//! The `[amr]` part of `bolus check`: the t = 0 hierarchy and the time-step cost
//! (docs/running.md, "Checking an AMR config").

use crate::driver::amr::{initial_hierarchy, AmrSetup};
use crate::driver::bc::fluid_bc;
use crate::ib::LevelIb;
use crate::io::config::Config;
use crate::io::units::{format, format_number, Kind, UnitSystem};
use bolus_amr::PatchHierarchy;
use std::fmt::Write as _;
use std::sync::Arc;

/// One printed line: label (padded to 10 by the caller) and text.
pub type Line = (String, String);

/// The t = 0 hierarchy as `bolus check` prints it: the patch hierarchy, and per node (when
/// the run has a structure) its interaction level, leak flag and transfer level.
pub struct HierarchyView<'a> {
    pub hier: &'a PatchHierarchy,
    /// Interaction level of each node (`Interaction::level`).
    pub interaction_level: Option<&'a [u8]>,
    /// Leak-risk flag of each node (`Interaction::leak`).
    pub leak: Option<&'a [bool]>,
    /// Transfer level of each node (`Placement::level`).
    pub transfer_level: Option<&'a [u8]>,
}

/// The t = 0 hierarchy of a config ([`initial_hierarchy`]) with the transfer level of each
/// node (`LevelIb::place` with the nodes' kernel widths).
pub struct InitialHierarchy {
    pub setup: AmrSetup,
    /// `Placement::level` of each node (`None` without a structure).
    pub transfer_level: Option<Vec<u8>>,
}

impl InitialHierarchy {
    pub fn build(cfg: &Config) -> anyhow::Result<Self> {
        let setup = initial_hierarchy(cfg)?;
        let transfer_level = setup.interaction.as_ref().map(|inter| {
            let bc = fluid_bc(&Arc::new(cfg.clone()));
            let ib = LevelIb::new(setup.hierarchy.clone(), bc, cfg.ib.kernel);
            ib.place(&setup.nodes, &inter.width).level
        });
        Ok(InitialHierarchy {
            setup,
            transfer_level,
        })
    }

    pub fn view(&self) -> HierarchyView<'_> {
        let inter = self.setup.interaction.as_ref();
        HierarchyView {
            hier: &self.setup.hierarchy,
            interaction_level: inter.map(|i| i.level.as_slice()),
            leak: inter.map(|i| i.leak.as_slice()),
            transfer_level: self.transfer_level.as_deref(),
        }
    }
}

fn v3(v: [f64; 3], sys: UnitSystem) -> String {
    let n: Vec<String> = v.iter().map(|x| format_number(*x)).collect();
    match Kind::Length.default_unit(sys) {
        "" => format!("[{}]", n.join(", ")),
        u => format!("[{}] {u}", n.join(", ")),
    }
}

fn ratio_text(r: [i64; 3]) -> String {
    format!("{}x{}x{}", r[0], r[1], r[2])
}

fn percent(x: f64) -> String {
    format!("{}%", format_number((1000.0 * x).round() / 10.0))
}

/// The lines of the `[amr]` section as `(label, text)` (printed `label text`, label padded to
/// 10 like `check::summary`), or none for a one-level config.
///
/// Always: levels and ratios, every level's spacing, dt (from the finest level, one step for
/// all levels: docs/amr.md) and the steps to `t_end`, and the uniform grid at the finest
/// spacing with its cell-steps (cells x steps). With `view` (the hierarchy `initial_hierarchy`
/// builds) also per level: boxes, cells, the fraction of the level's domain its patches
/// cover, the nodes interacting / transferring there and those at leak risk, its cell-steps
/// and their share of the hierarchy's total, and the total against the uniform grid.
pub fn amr_lines(cfg: &Config, view: Option<&HierarchyView>) -> Vec<Line> {
    let a = &cfg.amr;
    let mut out = Vec::new();
    if a.max_levels <= 1 {
        return out;
    }
    let sys = cfg.run.units;
    let mut line = |label: &str, text: String| out.push((label.to_string(), text));
    let ratios: Vec<String> = a.ratios.iter().map(|r| ratio_text(*r)).collect();
    let h = cfg.finest_dx();
    line(
        "amr",
        format!(
            "{} levels, ratios {}; finest spacing dx {}, dy {}, dz {}",
            a.max_levels,
            ratios.join(", "),
            format(h[0], Kind::Length, sys),
            format(h[1], Kind::Length, sys),
            format(h[2], Kind::Length, sys)
        ),
    );
    let steps = cfg.num_steps();
    line(
        "",
        format!(
            "dt {} from the finest level (one step for all levels), {steps} steps to t_end {}",
            format(cfg.dt(), Kind::Time, sys),
            format(cfg.time.t_end, Kind::Time, sys)
        ),
    );
    let fine_n: [i64; 3] = {
        let r = a.total_ratio(a.max_levels - 1);
        [0, 1, 2].map(|d| cfg.domain.cells[d] * r[d])
    };
    let uniform_cells: i64 = fine_n.iter().product();
    let uniform_cs = uniform_cells as u128 * steps as u128;
    let base_dx = cfg.dx();
    match view {
        None => {
            for l in 0..a.max_levels {
                let r = a.total_ratio(l);
                let dx = [0, 1, 2].map(|d| base_dx[d] / r[d] as f64);
                let ratio = if l == 0 {
                    "base".to_string()
                } else {
                    format!("ratio {}", ratio_text(a.ratios[l - 1]))
                };
                line(
                    &format!("L{l}"),
                    format!("{ratio}, spacing {}", v3(dx, sys)),
                );
            }
            line(
                "",
                "(boxes and cells of the finer levels need the t = 0 hierarchy: not built here)"
                    .to_string(),
            );
        }
        Some(v) => {
            let hier = v.hier;
            let per_level = |lv: Option<&[u8]>, l: usize| {
                lv.map(|x| x.iter().filter(|&&k| k as usize == l).count())
            };
            let total_cells = hier.num_cells() as f64;
            for (l, lev) in hier.levels.iter().enumerate() {
                let ratio = if l == 0 {
                    "base".to_string()
                } else {
                    format!("ratio {}", ratio_text(hier.ratios[l - 1].0))
                };
                let cells = lev.num_cells();
                let covered = cells as f64 / lev.geom.domain.num_pts() as f64;
                let mut text = format!(
                    "{ratio}, spacing {}, {} boxes, {cells} cells, covering {} of the domain",
                    v3(lev.geom.dx, sys),
                    lev.num_patches(),
                    percent(covered)
                );
                if let Some(n) = per_level(v.interaction_level, l) {
                    let _ = write!(text, "; {n} nodes interact here");
                }
                if let Some(n) = per_level(v.transfer_level, l) {
                    let _ = write!(text, ", {n} transfer here");
                }
                if let (Some(il), Some(leak)) = (v.interaction_level, v.leak) {
                    let n = il
                        .iter()
                        .zip(leak)
                        .filter(|(&k, &b)| b && k as usize == l)
                        .count();
                    let _ = write!(text, ", {n} at leak risk");
                }
                line(&format!("L{l}"), text);
                let cs = cells as u128 * steps as u128;
                line(
                    "",
                    format!(
                        "{cs} cell-steps ({} of the total)",
                        percent(cells as f64 / total_cells)
                    ),
                );
            }
            let (built, max) = (hier.num_levels(), a.max_levels);
            if built + 1 == max {
                line(
                    "",
                    format!("level {built} is empty at t = 0 (nothing tagged)"),
                );
            } else if built < max {
                line(
                    "",
                    format!(
                        "levels {built} to {} are empty at t = 0 (nothing tagged)",
                        max - 1
                    ),
                );
            }
            let total_cs = hier.num_cells() as u128 * steps as u128;
            line(
                "cost",
                format!(
                    "{total_cs} cell-steps over all levels, {} of the uniform grid's",
                    percent(total_cs as f64 / uniform_cs as f64)
                ),
            );
        }
    }
    line(
        if view.is_some() { "" } else { "cost" },
        format!(
            "uniform grid at the finest spacing: {} x {} x {} = {uniform_cells} cells, \
             {uniform_cs} cell-steps",
            fine_n[0], fine_n[1], fine_n[2]
        ),
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use bolus_amr::{IBox, IntVect, PatchLevel};

    #[test]
    fn hierarchy_lines_count_boxes_cells_nodes_and_cost() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/configs/dilation_t02_level2_amr.toml"
        );
        let cfg = Config::from_file(std::path::Path::new(path), &[]).unwrap();
        let base = cfg.level();
        let r = IntVect::new(2, 2, 1);
        // Level 1 over base cells [10, 29]^2 x [0, 49]: 40 x 40 x 50 = 80000 fine cells in
        // two boxes, a quarter of the level's 80 x 80 x 50 domain.
        let fine = PatchLevel::new(
            base.geom.refine(r),
            vec![
                IBox::new(IntVect::new(20, 20, 0), IntVect::new(39, 59, 49)),
                IBox::new(IntVect::new(40, 20, 0), IntVect::new(59, 59, 49)),
            ],
        );
        let hier = PatchHierarchy {
            levels: vec![base, fine],
            ratios: vec![r],
        };
        let il = [1u8, 1, 0, 1];
        let leak = [false, false, true, false];
        let tl = [1u8, 0, 0, 1];
        let view = HierarchyView {
            hier: &hier,
            interaction_level: Some(&il),
            leak: Some(&leak),
            transfer_level: Some(&tl),
        };
        let lines = amr_lines(&cfg, Some(&view));
        let text: Vec<String> = lines.iter().map(|(l, t)| format!("{l:<10} {t}")).collect();
        let want = [
            "L0         base, spacing [0.2, 0.2, 0.2], 4 boxes, 80000 cells, covering 100% of \
             the domain; 1 nodes interact here, 2 transfer here, 1 at leak risk",
            "           40000000 cell-steps (50% of the total)",
            "L1         ratio 2x2x1, spacing [0.1, 0.1, 0.2], 2 boxes, 80000 cells, covering \
             25% of the domain; 3 nodes interact here, 2 transfer here, 0 at leak risk",
            "           40000000 cell-steps (50% of the total)",
            "cost       80000000 cell-steps over all levels, 50% of the uniform grid's",
            "           uniform grid at the finest spacing: 80 x 80 x 50 = 320000 cells, \
             160000000 cell-steps",
        ];
        assert_eq!(&text[2..], want, "{text:#?}");
        // Without the hierarchy: the config-derived lines only.
        let text: Vec<String> = amr_lines(&cfg, None)
            .iter()
            .map(|(l, t)| format!("{l:<10} {t}"))
            .collect();
        assert_eq!(
            &text[2..],
            [
                "L0         base, spacing [0.2, 0.2, 0.2]",
                "L1         ratio 2x2x1, spacing [0.1, 0.1, 0.2]",
                "           (boxes and cells of the finer levels need the t = 0 hierarchy: not \
                 built here)",
                "cost       uniform grid at the finest spacing: 80 x 80 x 50 = 320000 cells, \
                 160000000 cell-steps",
            ]
        );
        // One level: nothing.
        let mut one = cfg.clone();
        one.amr = Default::default();
        assert!(amr_lines(&one, None).is_empty());
    }
}
