//! The refinement hierarchy of a run: from the config's `[amr]`, the structure's node spacing
//! and its interaction levels (docs/amr.md, "Hierarchy of a run").

use crate::fiber::Structure;
use crate::ib::interaction::leak_risk;
use crate::ib::{interaction_levels, node_spacing, surface_groups, tag_interaction_levels};
use crate::ib::{Interaction, Kernel, Layers, LevelRule, RegridStrategy};
use crate::io::config::{Config, InteractionLevel};
use crate::model::TubeMesh;
use anyhow::{Context, Result};
use bolus_amr::regrid::{build_hierarchy, tag_buffer, HierarchyParams};
use bolus_amr::{
    ClusterParams, Geometry, IBox, IntVect, LevelData, PatchHierarchy, PatchLevel, TagSet,
};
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
    /// `[amr] vorticity_tag` (velocity): tag where `|curl u| h >= ` it.
    pub vorticity_tag: Option<f64>,
    /// `[amr] lumen_cells`: tag a tube's lumen where its gap spans fewer cells.
    pub lumen_cells: Option<f64>,
    /// The tube's mesh and axis (x, y) the lumen tags read (set by the run; `None`: no tube).
    pub tube: Option<(TubeMesh, [f64; 2])>,
    /// `[amr] interaction_level`: the node-density rule or every node on the finest level.
    pub interaction_level: InteractionLevel,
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
            vorticity_tag: a.vorticity_tag,
            lumen_cells: a.lumen_cells,
            tube: None,
            interaction_level: a.interaction_level,
        })
    }

    /// The node-density rule alone (no fixed boxes, flow or lumen tags) over the level
    /// geometries `geoms` (base first, each refining the previous by `ratio`), clustering
    /// `cluster`, nesting buffer 1, regridding at half a finest cell, kernel `kernel`.
    pub fn node_rule(
        geoms: Vec<Geometry>,
        ratio: IntVect,
        cluster: ClusterParams,
        kernel: Kernel,
    ) -> AmrRule {
        let max_levels = geoms.len();
        AmrRule {
            params: HierarchyParams {
                max_levels,
                ratios: vec![ratio; max_levels.saturating_sub(1)],
                cluster,
                nesting_buffer: 1,
                fixed_boxes: Vec::new(),
            },
            geoms,
            kernel,
            tag_nodes: true,
            regrid_displacement: 0.5,
            vorticity_tag: None,
            lumen_cells: None,
            tube: None,
            interaction_level: InteractionLevel::Spacing,
        }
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

    /// The interaction of nodes at `x` (previous levels `prev` for the hysteresis). On one
    /// level (no `[amr]`) every node spreads at scale 1 over the level's cells, the uniform
    /// IB's kernel, with the leak flag still set where the nodes are sparser than half a cell:
    /// the widened kernel of a flagged node is the remedy of the `[amr]` rule, which refines
    /// instead where it can (`docs/ib.md`, "Interaction level").
    ///
    /// With `interaction_level = "finest"` every node is on the finest level at scale 1 (its
    /// width that level's cell), the one-level treatment on the finest cells: the leak flag
    /// marks a node sparser than half a finest cell (`h_f[d] < 2 s_d`), and nothing widens.
    pub fn interaction(&self, s: &Structure, x: &[[f64; 3]], prev: Option<&[u8]>) -> Interaction {
        if self.interaction_level == InteractionLevel::Finest {
            let h = self.geoms.last().expect("a rule has levels").dx;
            let rule = LevelRule::default();
            return Interaction {
                level: vec![(self.geoms.len() - 1) as u8; x.len()],
                leak: node_spacing(s, x)
                    .iter()
                    .map(|sp| leak_risk(&h, sp, &rule))
                    .collect(),
                width: vec![h; x.len()],
            };
        }
        let mut inter = self.interaction_rule(s, x, prev);
        if let [g] = self.geoms.as_slice() {
            inter.width.iter_mut().for_each(|w| *w = g.dx);
        }
        inter
    }

    /// The interaction by the rule of `crate::ib::interaction` alone, on one level too: a node
    /// sparser than half a cell there gets the widened kernel of its leak flag
    /// ([`interaction`](Self::interaction) keeps scale 1 on one level). The one-level
    /// references of `bolus verify amr`'s ring ("the same ring on one level with the rule's
    /// kernel widths") use it.
    pub fn interaction_rule(
        &self,
        s: &Structure,
        x: &[[f64; 3]],
        prev: Option<&[u8]>,
    ) -> Interaction {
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
    /// support half-width of the tag buffer, docs/amr.md "Regrid trigger and tag buffer", is
    /// already in the support box).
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
        self.build_with(base, x, inter, delta, None)
    }

    /// [`build`](Self::build) with the optional tags of `[amr] vorticity_tag` (from `u`, the
    /// current hierarchy's velocity with its ghosts filled) and `[amr] lumen_cells` (from
    /// [`AmrRule::tube`]), each grown by the same displacement buffer.
    pub fn build_with(
        &self,
        base: Arc<PatchLevel>,
        x: &[[f64; 3]],
        inter: &Interaction,
        delta: [f64; 3],
        u: Option<&[[LevelData; 3]]>,
    ) -> (PatchHierarchy, Vec<TagSet>) {
        let mut tags = self.tags(x, inter, delta);
        let nl = self.geoms.len();
        let coarse = &self.geoms[..nl - 1];
        let mut extra: Vec<Vec<TagSet>> = Vec::new();
        if let (Some(v), Some(u)) = (self.vorticity_tag, u) {
            extra.push(crate::fluid::vorticity::vorticity_tags(u, coarse, v));
        }
        if let (Some(k), Some((mesh, center))) = (self.lumen_cells, &self.tube) {
            extra.push(crate::model::lumen::lumen_gap_tags(
                mesh, x, *center, coarse, k,
            ));
        }
        for set in extra {
            for (l, e) in set.iter().enumerate() {
                let b = tag_buffer([0.0; 3], delta, self.geoms[l].dx);
                let grown = e.grow(b);
                for p in grown.iter() {
                    tags[l].set(p);
                }
            }
        }
        (build_hierarchy(base, &tags, &self.params), tags)
    }
}

impl RegridStrategy for AmrRule {
    fn finest_spacing(&self) -> [f64; 3] {
        self.geoms.last().expect("a rule has levels").dx
    }
    fn regrid_displacement(&self) -> f64 {
        self.regrid_displacement
    }
    fn interaction(&self, s: &Structure, x: &[[f64; 3]], prev: Option<&[u8]>) -> Interaction {
        AmrRule::interaction(self, s, x, prev)
    }
    fn max_displacement(&self, step_displacement: f64) -> [f64; 3] {
        AmrRule::max_displacement(self, step_displacement)
    }
    fn regrid(
        &self,
        base: Arc<PatchLevel>,
        x: &[[f64; 3]],
        inter: &Interaction,
        delta: [f64; 3],
        u: Option<&[[LevelData; 3]]>,
    ) -> (PatchHierarchy, Vec<TagSet>) {
        self.build_with(base, x, inter, delta, u)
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
    let (structure, mesh) = match &cfg.structure {
        Some(spec) => {
            let (s, m, _) = super::ib::config_structure(spec).context("building the structure")?;
            (Some(s), m)
        }
        None => (None, None),
    };
    initial_hierarchy_of(cfg, structure.as_ref(), mesh.as_ref())
}

/// The axis (x, y) of the config's tube or esophagus, if its structure is one.
pub fn tube_axis(cfg: &Config) -> Option<[f64; 2]> {
    match &cfg.structure {
        Some(crate::io::config::StructureSpec::Tube(t)) => Some(t.center),
        Some(crate::io::config::StructureSpec::Esophagus(e)) => Some(e.center),
        _ => None,
    }
}

/// [`initial_hierarchy`] for the already built `structure` of `cfg` (nodes at their t = 0
/// positions; `None` for a fluid-only run; `mesh` its tube mesh, if any, for
/// `[amr] lumen_cells`).
pub fn initial_hierarchy_of(
    cfg: &Config,
    structure: Option<&Structure>,
    mesh: Option<&TubeMesh>,
) -> Result<AmrSetup> {
    let mut rule = AmrRule::of(cfg)?;
    rule.tube = mesh.cloned().zip(tube_axis(cfg));
    let base = cfg.level();
    let (interaction, nodes, tags, hierarchy) = match structure {
        Some(s) => {
            let inter = rule.interaction(s, &s.nodes, None);
            let delta = rule.max_displacement(0.0);
            let (h, tags) = rule.build_with(base, &s.nodes, &inter, delta, None);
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper's level-2 tube (4 x 128 nodes) on the h = 0.2 base asks for no fine level by
    /// the node rule (docs/amr.md, "Directions a hierarchy does not refine"); with
    /// `lumen_cells = 12` its lumen (gap 2.16, 10.8 cells of 0.2) is refined at t = 0, and the
    /// fine level holds the axis at mid-length.
    #[test]
    fn lumen_cells_refine_a_lumen_the_nodes_do_not_ask_for() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/configs/dilation_t02_level2_amr.toml"
        );
        let set = |extra: &[&str]| {
            let mut o = vec!["structure.layers=[[4, 128]]".to_string()];
            o.extend(extra.iter().map(|s| s.to_string()));
            Config::from_file(path, &o).expect("config")
        };
        let plain = initial_hierarchy(&set(&[])).expect("hierarchy");
        assert_eq!(plain.hierarchy.num_levels(), 1);
        let lumen = initial_hierarchy(&set(&["amr.lumen_cells=12"])).expect("hierarchy");
        assert_eq!(lumen.hierarchy.num_levels(), 2);
        let fine = &lumen.hierarchy.levels[1];
        let g = &fine.geom;
        let axis = IntVect(std::array::from_fn(|d| {
            g.domain.lo[d] + (([0.0, 0.0, 5.0][d] - g.prob_lo[d]) / g.dx[d]).floor() as i64
        }));
        assert!(
            fine.boxes().iter().any(|b| b.contains(axis)),
            "axis not refined"
        );
    }

    /// With `interaction_level = "finest"` the same tube, whose nodes the rule keeps on the
    /// base, interacts on level 1: every node at the fine cells' width, and the fine level
    /// covers every node's kernel support (its cell grown by the IB_4 half-width 2, plus one
    /// for the face stencils).
    #[test]
    fn finest_interaction_puts_every_node_on_the_finest_level() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/configs/dilation_t02_level2_amr.toml"
        );
        let sets = [
            "structure.layers=[[4, 128]]".to_string(),
            "amr.interaction_level=\"finest\"".to_string(),
        ];
        let cfg = Config::from_file(path, &sets).expect("config");
        let setup = initial_hierarchy(&cfg).expect("hierarchy");
        assert_eq!(setup.hierarchy.num_levels(), 2);
        let inter = setup.interaction.expect("a structure");
        let g = &setup.hierarchy.levels[1].geom;
        assert!(inter.level.iter().all(|&l| l == 1));
        assert!(inter.width.iter().all(|w| *w == g.dx));
        let boxes = setup.hierarchy.levels[1].boxes();
        for x in &setup.nodes {
            let c = IntVect(std::array::from_fn(|d| {
                g.domain.lo[d] + ((x[d] - g.prob_lo[d]) / g.dx[d]).floor() as i64
            }));
            let sup = IBox::new(c, c).grow(3).intersect(&g.domain);
            let covered: usize = boxes.iter().map(|b| b.intersect(&sup).num_pts()).sum();
            assert_eq!(
                covered,
                sup.num_pts(),
                "support of the node at {x:?} not on level 1"
            );
        }
        let e = Config::from_file(path, &["amr.interaction_level=\"coarsest\"".to_string()])
            .expect_err("a bad value");
        let msg = format!("{e}");
        assert!(
            msg.contains("amr.interaction_level") && msg.contains("\"finest\""),
            "{msg}"
        );
    }
}
