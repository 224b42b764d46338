//! The refinement hierarchy of a run: from the config's `[amr]`, the structure's node spacing
//! and its interaction levels (docs/amr.md, "Hierarchy of a run").

use crate::fiber::Structure;
use crate::ib::{interaction_levels, node_spacing, surface_groups, tag_interaction_levels};
use crate::ib::{Interaction, Kernel, Layers, LevelRule};
use crate::io::config::Config;
use anyhow::{Context, Result};
use bolus_amr::regrid::{build_hierarchy, tag_buffer, HierarchyParams};
use bolus_amr::{ClusterParams, Geometry, IBox, IntVect, PatchHierarchy, PatchLevel, TagSet};
use std::sync::Arc;

/// How a run refines: the hierarchy parameters, the geometry of every level `[amr]` allows,
/// and the regrid rule.
#[derive(Clone, Debug)]
pub struct AmrRule {
    pub params: HierarchyParams,
    /// `geoms[l]`: the whole domain at level `l`'s spacing, `l = 0..max_levels`.
    pub geoms: Vec<Geometry>,
    pub kernel: Kernel,
    /// Refine where nodes request their interaction level.
    pub tag_nodes: bool,
    /// Regrid when a node moved this fraction of a finest cell (`[amr] regrid_displacement`).
    pub regrid_displacement: f64,
}

impl AmrRule {
    /// The rule of `cfg` (`[amr]`; one level without it). Fixed boxes become tags on every
    /// level below theirs.
    pub fn of(cfg: &Config) -> Result<AmrRule> {
        let a = &cfg.amr;
        let base = cfg.geometry();
        let mut geoms = vec![base.clone()];
        for r in &a.ratios {
            let g = geoms.last().expect("base").refine(IntVect(*r));
            geoms.push(g);
        }
        let mut fixed: Vec<Vec<IBox>> = vec![Vec::new(); a.max_levels.saturating_sub(1)];
        for b in &a.boxes {
            for (m, list) in fixed.iter_mut().enumerate().take(b.level) {
                list.push(physical_cells(&geoms[m], b.lo, b.hi));
            }
        }
        let params = HierarchyParams {
            max_levels: a.max_levels,
            ratios: a.ratios.iter().map(|r| IntVect(*r)).collect(),
            cluster: ClusterParams::new(a.efficiency, [a.blocking_factor; 3], a.max_box_size),
            nesting_buffer: a.nesting_buffer,
            fixed_boxes: fixed,
        };
        params
            .validate()
            .map_err(|e| anyhow::anyhow!("[amr]: {e}"))?;
        Ok(AmrRule {
            params,
            geoms,
            kernel: cfg.ib.kernel,
            tag_nodes: a.tag_nodes,
            regrid_displacement: a.regrid_displacement,
        })
    }

    /// Cell sizes of every allowed level.
    pub fn spacings(&self) -> Vec<[f64; 3]> {
        self.geoms.iter().map(|g| g.dx).collect()
    }

    /// The farthest a node may move before the next regrid (length per direction): the
    /// regrid displacement of a finest cell plus one step's `max |U| dt` beyond it.
    pub fn max_displacement(&self, step_displacement: f64) -> [f64; 3] {
        let h = self.geoms.last().expect("levels").dx;
        h.map(|h| self.regrid_displacement * h + step_displacement)
    }

    /// The interaction of nodes at `x` (previous levels `prev` for the hysteresis).
    pub fn interaction(&self, s: &Structure, x: &[[f64; 3]], prev: Option<&[u8]>) -> Interaction {
        let spacing = node_spacing(s, x);
        let groups = match &s.surface_cells {
            Some(cells) => surface_groups(x.len(), cells),
            None => vec![0; x.len()],
        };
        interaction_levels(
            &spacing,
            &self.spacings(),
            prev,
            Layers {
                x,
                period: &s.period,
                groups: &groups,
            },
            self.kernel,
            &LevelRule::default(),
        )
    }

    /// Tags on levels `0..max_levels - 1` from the nodes: every cell under a node's scaled
    /// support on each level coarser than its interaction level, grown by
    /// `ceil(delta_d / h_d)` cells for the displacement `delta` before the next regrid (the
    /// support half-width of DESIGN's buffer is already in the support box).
    pub fn tags(&self, x: &[[f64; 3]], inter: &Interaction, delta: [f64; 3]) -> Vec<TagSet> {
        let nl = self.geoms.len();
        if !self.tag_nodes {
            return self.geoms[..nl - 1]
                .iter()
                .map(|g| TagSet::new(g.domain))
                .collect();
        }
        let buffer: Vec<[i64; 3]> = self.geoms[..nl - 1]
            .iter()
            .map(|g| tag_buffer([0.0; 3], delta, g.dx))
            .collect();
        tag_interaction_levels(&self.geoms, x, inter, self.kernel, &buffer)
    }

    /// The hierarchy over `base` for nodes at `x` with interaction `inter`.
    pub fn build(
        &self,
        base: Arc<PatchLevel>,
        x: &[[f64; 3]],
        inter: &Interaction,
        delta: [f64; 3],
    ) -> (PatchHierarchy, Vec<TagSet>) {
        let tags = self.tags(x, inter, delta);
        (build_hierarchy(base, &tags, &self.params), tags)
    }
}

/// The cells of `g` meeting the physical box `[lo, hi]` (clipped to the domain).
fn physical_cells(g: &Geometry, lo: [f64; 3], hi: [f64; 3]) -> IBox {
    let a = IntVect(std::array::from_fn(|d| {
        ((lo[d] - g.prob_lo[d]) / g.dx[d] + 1e-9).floor() as i64
    }));
    let b = IntVect(std::array::from_fn(|d| {
        ((hi[d] - g.prob_lo[d]) / g.dx[d] - 1e-9).ceil() as i64 - 1
    }));
    IBox::new(a, b).intersect(&g.domain)
}

/// The hierarchy a run would start from, with what produced it.
pub struct AmrSetup {
    pub rule: AmrRule,
    pub hierarchy: PatchHierarchy,
    /// Per-node interaction at t = 0 (`None` without a structure).
    pub interaction: Option<Interaction>,
    /// Tags of levels `0..max_levels - 1`.
    pub tags: Vec<TagSet>,
    /// Nodes at t = 0 (empty without a structure).
    pub nodes: Vec<[f64; 3]>,
}

/// The t = 0 hierarchy of `cfg`: level 0 from `[domain]`, finer levels from the structure's
/// interaction levels (fluid at rest, so the buffer is the regrid displacement alone) and
/// the fixed boxes.
pub fn initial_hierarchy(cfg: &Config) -> Result<AmrSetup> {
    let structure = match &cfg.structure {
        Some(spec) => Some(
            super::ib::config_structure(spec)
                .context("building the structure")?
                .0,
        ),
        None => None,
    };
    initial_hierarchy_of(cfg, structure.as_ref())
}

/// [`initial_hierarchy`] for the already built `structure` of `cfg` (nodes at their t = 0
/// positions; `None` for a fluid-only run).
pub fn initial_hierarchy_of(cfg: &Config, structure: Option<&Structure>) -> Result<AmrSetup> {
    let rule = AmrRule::of(cfg)?;
    let base = cfg.level();
    let (interaction, nodes, tags, hierarchy) = match structure {
        Some(s) => {
            let inter = rule.interaction(s, &s.nodes, None);
            let delta = rule.max_displacement(0.0);
            let (h, tags) = rule.build(base, &s.nodes, &inter, delta);
            (Some(inter), s.nodes.clone(), tags, h)
        }
        None => {
            let nl = rule.geoms.len();
            let tags: Vec<TagSet> = rule.geoms[..nl - 1]
                .iter()
                .map(|g| TagSet::new(g.domain))
                .collect();
            let h = build_hierarchy(base, &tags, &rule.params);
            (None, Vec::new(), tags, h)
        }
    };
    Ok(AmrSetup {
        rule,
        hierarchy,
        interaction,
        tags,
        nodes,
    })
}
