//! The `[amr]` table: the refinement hierarchy (docs/config.md, "[amr]").

use super::reader::{array3, boolean, integer, quantity, string, Ctx, Range, Section};
use super::schema::{length, opt};
use super::*;
use crate::io::units::Kind;
use toml::Value;

/// Largest number of levels (base included) a config may ask for.
pub const MAX_LEVELS: usize = 6;
/// The explicit-viscosity bound `nu dt sum_d 2 / h_d^2` on the finest level that a
/// hierarchy run must meet (a tenth of explicit AB2 viscosity's stability limit 1/2;
/// docs/amr.md, "Time step on the hierarchy").
pub const EXPLICIT_VISCOUS_MAX: f64 = 0.05;

/// A fixed refinement box: the physical region `[lo, hi]` is covered by level `level` (and so
/// by every level between 1 and `level`).
#[derive(Clone, Debug, PartialEq)]
pub struct FixedBox {
    pub level: usize,
    pub lo: [f64; 3],
    pub hi: [f64; 3],
}

/// `[amr]`: the hierarchy's shape, clustering and regridding. One level (the default) is the
/// uniform grid.
#[derive(Clone, Debug, PartialEq)]
pub struct AmrSection {
    /// Levels including the base, `1..=MAX_LEVELS`.
    pub max_levels: usize,
    /// Refinement ratio per direction from level `l` to `l + 1`, one per finer level.
    pub ratios: Vec<[i64; 3]>,
    /// Berger–Rigoutsos efficiency threshold: tagged cells over box cells, in (0, 1].
    pub efficiency: f64,
    /// Fine boxes are aligned to this many cells of their own level.
    pub blocking_factor: i64,
    /// Largest fine box, cells per direction.
    pub max_box_size: [i64; 3],
    /// Proper nesting: coarse cells of level `l` around level `l + 1`, at least 1.
    pub nesting_buffer: i64,
    /// Refine where the structure's nodes request their interaction level.
    pub tag_nodes: bool,
    /// Regrid when a node has moved this fraction of a finest cell since the last regrid.
    pub regrid_displacement: f64,
    /// Tag the cells of level `l` where `|curl u| max_d h_l[d]` reaches this velocity (the
    /// rotation's velocity difference across a cell); `None`: no vorticity tags.
    pub vorticity_tag: Option<f64>,
    /// Tag the lumen of a tube where its narrowest gap spans fewer than this many cells of a
    /// level; `None`: no lumen tags.
    pub lumen_cells: Option<f64>,
    /// Which level each node talks to the fluid on (`interaction_level`).
    pub interaction_level: InteractionLevel,
    pub boxes: Vec<FixedBox>,
}

/// `[amr] interaction_level`: the level a structure's node spreads and interpolates on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum InteractionLevel {
    /// The node-density rule: the finest level whose cells are at least two node spacings
    /// wide, with hysteresis and layer uniformity (docs/ib.md, "Interaction level").
    #[default]
    Spacing,
    /// Every node on the finest level at the kernel's own width, as on a uniform grid of the
    /// finest cells; the hierarchy refines wherever the nodes are (IBAMR's convention).
    Finest,
}

impl Default for AmrSection {
    fn default() -> Self {
        AmrSection {
            max_levels: 1,
            ratios: Vec::new(),
            efficiency: 0.7,
            blocking_factor: 2,
            max_box_size: [32; 3],
            nesting_buffer: 1,
            tag_nodes: true,
            regrid_displacement: 0.5,
            vorticity_tag: None,
            lumen_cells: None,
            interaction_level: InteractionLevel::Spacing,
            boxes: Vec::new(),
        }
    }
}

impl AmrSection {
    /// Whether the hierarchy's viscosity can be Crank–Nicolson: every ratio is 1 or 2 per
    /// direction (the composite Helmholtz's, `docs/amr.md`).
    pub fn crank_nicolson_possible(&self) -> bool {
        self.ratios.iter().flatten().all(|&r| r <= 2)
    }
    /// The product of the ratios from level 0 to level `l`, per direction.
    pub fn total_ratio(&self, l: usize) -> [i64; 3] {
        self.ratios[..l]
            .iter()
            .fold([1; 3], |acc, r| [0, 1, 2].map(|d| acc[d] * r[d]))
    }
}

const KEYS: [&str; 13] = [
    "max_levels",
    "ratio",
    "ratios",
    "efficiency",
    "blocking_factor",
    "max_box_size",
    "nesting_buffer",
    "tag_nodes",
    "regrid_displacement",
    "vorticity_tag",
    "lumen_cells",
    "interaction_level",
    "box",
];

/// A refinement ratio: 1, 2 or 4 per direction, not all 1.
fn ratio(ctx: &mut Ctx, key: &str, v: &Value) -> Option<[i64; 3]> {
    let r = array3(ctx, key, v, "integers 1, 2 or 4", |ctx, k, e| {
        let n = integer(ctx, k, e, Range::closed(1.0, 4.0))?;
        if n == 3 {
            ctx.error(k, Some(e), "must be 1, 2 or 4");
            return None;
        }
        Some(n)
    })?;
    if r == [1; 3] {
        ctx.error(
            key,
            Some(v),
            "must refine at least one direction (e.g. [2, 2, 2] or [2, 2, 1])",
        );
        return None;
    }
    Some(r)
}

pub(super) fn amr_section(
    ctx: &mut Ctx,
    v: Option<&Value>,
    domain: Option<&Domain>,
) -> Option<AmrSection> {
    let sec = Section::new(ctx, "amr", v, &KEYS);
    let d = AmrSection::default();
    let max_levels = opt(ctx, &sec, "max_levels", 1, |ctx, k, v| {
        integer(ctx, k, v, Range::closed(1.0, MAX_LEVELS as f64)).map(|n| n as usize)
    });
    let one = opt(ctx, &sec, "ratio", None, |ctx, k, v| {
        ratio(ctx, k, v).map(Some)
    });
    let many = opt(ctx, &sec, "ratios", None, |ctx, k, v| {
        let Value::Array(a) = v else {
            ctx.error(
                k,
                Some(v),
                "must be an array of ratios, one per finer level, e.g. [[2, 2, 1], [2, 2, 2]]",
            );
            return None;
        };
        let rs: Vec<_> = a
            .iter()
            .enumerate()
            .map(|(i, e)| ratio(ctx, &format!("{k}[{i}]"), e))
            .collect();
        rs.into_iter().collect::<Option<Vec<_>>>().map(Some)
    });
    let efficiency = opt(ctx, &sec, "efficiency", d.efficiency, |ctx, k, v| {
        quantity(ctx, k, v, Kind::Dimensionless, Range::open_closed(0.0, 1.0))
    });
    let blocking_factor = opt(
        ctx,
        &sec,
        "blocking_factor",
        d.blocking_factor,
        |ctx, k, v| integer(ctx, k, v, Range::at_least(1.0)),
    );
    let max_box_size = opt(ctx, &sec, "max_box_size", d.max_box_size, |ctx, k, v| {
        array3(ctx, k, v, "integers >= 1", |ctx, k, e| {
            integer(ctx, k, e, Range::at_least(1.0))
        })
    });
    let nesting_buffer = opt(
        ctx,
        &sec,
        "nesting_buffer",
        d.nesting_buffer,
        |ctx, k, v| integer(ctx, k, v, Range::at_least(1.0)),
    );
    let tag_nodes = opt(ctx, &sec, "tag_nodes", d.tag_nodes, boolean);
    let regrid_displacement = opt(
        ctx,
        &sec,
        "regrid_displacement",
        d.regrid_displacement,
        |ctx, k, v| quantity(ctx, k, v, Kind::Dimensionless, Range::open_closed(0.0, 1.0)),
    );
    let vorticity_tag = opt(ctx, &sec, "vorticity_tag", None, |ctx, k, v| {
        quantity(ctx, k, v, Kind::Velocity, Range::POSITIVE).map(Some)
    });
    let lumen_cells = opt(ctx, &sec, "lumen_cells", None, |ctx, k, v| {
        quantity(ctx, k, v, Kind::Dimensionless, Range::at_least(1.0)).map(Some)
    });
    let interaction_level = opt(
        ctx,
        &sec,
        "interaction_level",
        d.interaction_level,
        |ctx, k, v| match string(ctx, k, v, "\"spacing\" or \"finest\"")? {
            "spacing" => Some(InteractionLevel::Spacing),
            "finest" => Some(InteractionLevel::Finest),
            _ => {
                ctx.error(k, Some(v), "must be \"spacing\" or \"finest\"");
                None
            }
        },
    );
    let (max_levels, one, many) = (max_levels?, one?, many?);
    let ratios = match (one, many) {
        (Some(_), Some(_)) => {
            ctx.error(
                "amr.ratios",
                sec.get("ratios"),
                "give either amr.ratio (every level) or amr.ratios (one per finer level), not both",
            );
            return None;
        }
        (None, Some(rs)) => {
            if rs.len() != max_levels - 1 {
                ctx.error(
                    "amr.ratios",
                    sec.get("ratios"),
                    format!(
                        "must have max_levels - 1 = {} entries, one per finer level",
                        max_levels - 1
                    ),
                );
                return None;
            }
            rs
        }
        (r, None) => vec![r.unwrap_or([2; 3]); max_levels - 1],
    };
    let boxes = match sec.get("box") {
        None => Vec::new(),
        Some(v) => fixed_boxes(ctx, v, max_levels, domain)?,
    };
    let blocking_factor = blocking_factor?;
    let max_box_size = max_box_size?;
    if let Some(d) = (0..3).find(|&d| max_box_size[d] % blocking_factor != 0) {
        ctx.error(
            &format!("amr.max_box_size[{d}]"),
            None,
            format!(
                "{} must be a multiple of amr.blocking_factor = {blocking_factor}",
                max_box_size[d]
            ),
        );
        return None;
    }
    // every finer level's domain must be a union of whole blocks (the nesting and
    // clustering align boxes to blocks of the level's own cells)
    if let Some(dom) = domain {
        let mut r = [1i64; 3];
        for (l, ratio) in ratios.iter().enumerate() {
            r = [0, 1, 2].map(|d| r[d] * ratio[d]);
            if let Some(d) = (0..3).find(|&d| (dom.cells[d] * r[d]) % blocking_factor != 0) {
                ctx.error(
                    "amr.blocking_factor",
                    sec.get("blocking_factor"),
                    format!(
                        "{blocking_factor} does not divide level {}'s {} cells along axis {d} \
                         (domain.cells[{d}] = {} times the ratios {}): use a divisor of it",
                        l + 1,
                        dom.cells[d] * r[d],
                        dom.cells[d],
                        r[d]
                    ),
                );
                return None;
            }
        }
    }
    Some(AmrSection {
        max_levels,
        ratios,
        efficiency: efficiency?,
        blocking_factor,
        max_box_size,
        nesting_buffer: nesting_buffer?,
        tag_nodes: tag_nodes?,
        regrid_displacement: regrid_displacement?,
        vorticity_tag: vorticity_tag?,
        lumen_cells: lumen_cells?,
        interaction_level: interaction_level?,
        boxes,
    })
}

/// `[[amr.box]]`: `level` (1 to max_levels - 1), `lo` and `hi` (lengths) inside the domain.
fn fixed_boxes(
    ctx: &mut Ctx,
    v: &Value,
    max_levels: usize,
    domain: Option<&Domain>,
) -> Option<Vec<FixedBox>> {
    let Value::Array(items) = v else {
        ctx.error(
            "amr.box",
            Some(v),
            "must be an array of tables ([[amr.box]] with level, lo, hi)",
        );
        return None;
    };
    let mut out = Vec::new();
    let mut ok = true;
    for (i, item) in items.iter().enumerate() {
        let path = format!("amr.box[{i}]");
        let sec = Section::new(ctx, &path, Some(item), &["level", "lo", "hi"]);
        let level = sec
            .req(
                ctx,
                "level",
                "the level that covers the box, 1 to max_levels - 1",
            )
            .and_then(|v| {
                if max_levels < 2 {
                    ctx.error(
                        &sec.key("level"),
                        Some(v),
                        "a refinement box needs amr.max_levels >= 2",
                    );
                    return None;
                }
                integer(
                    ctx,
                    &sec.key("level"),
                    v,
                    Range::closed(1.0, (max_levels - 1) as f64),
                )
                .map(|n| n as usize)
            });
        let corner = |ctx: &mut Ctx, k: &str| {
            sec.req(ctx, k, "a point [x, y, z] (lengths)")
                .and_then(|v| array3(ctx, &sec.key(k), v, "lengths", length))
        };
        let (lo, hi) = (corner(ctx, "lo"), corner(ctx, "hi"));
        match (level, lo, hi) {
            (Some(level), Some(lo), Some(hi)) => {
                if let Some(d) = (0..3).find(|&d| lo[d] >= hi[d]) {
                    ctx.error(
                        &format!("{path}.hi[{d}]"),
                        None,
                        format!("must exceed lo[{d}] = {}", lo[d]),
                    );
                    ok = false;
                } else if let Some(dom) = domain {
                    if let Some(d) = (0..3).find(|&d| lo[d] < dom.lo[d] || hi[d] > dom.hi[d]) {
                        ctx.error(
                            &path,
                            None,
                            format!(
                                "[{}, {}] along axis {d} leaves the domain [{}, {}]",
                                lo[d], hi[d], dom.lo[d], dom.hi[d]
                            ),
                        );
                        ok = false;
                    }
                }
                out.push(FixedBox { level, lo, hi });
            }
            _ => ok = false,
        }
    }
    ok.then_some(out)
}
