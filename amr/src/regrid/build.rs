//! Building a properly nested hierarchy from tags, finest level first (AMReX's
//! `MakeNewGrids`).

use super::params::HierarchyParams;
use crate::cluster::{berger_rigoutsos, sort_boxes, NestingRule, TagSet};
use crate::geom::{IBox, IntVect};
use crate::level::{Geometry, PatchHierarchy, PatchLevel};
use std::sync::Arc;

/// The images inside `domain` of the cell box `b`: `b` clipped to the domain in physical
/// directions, and `b` shifted by `{-n, 0, n}` periods and clipped in periodic ones.
pub(crate) fn images_in_domain(b: &IBox, domain: &IBox, periodic: [bool; 3]) -> Vec<IBox> {
    let n = domain.size();
    let mut out = Vec::new();
    let range = |d: usize| if periodic[d] { -1..=1 } else { 0..=0 };
    for sk in range(2) {
        for sj in range(1) {
            for si in range(0) {
                let s = IntVect::new(si * n[0], sj * n[1], sk * n[2]);
                let c = b.shift(s).intersect(domain);
                if !c.is_empty() {
                    out.push(c);
                }
            }
        }
    }
    out
}

/// The cells of `domain` outside `boxes` (level-`l` cells) that sit in a one-cell gap: in
/// some direction `d`, both neighbours `c - e_d` and `c + e_d` are covered by `boxes` or lie
/// beyond a non-periodic side of the domain, and at least one of them is covered (periodic
/// directions wrap). Only cells `mask` allows are returned.
///
/// A coarse cell between a fine box and a wall, or between two fine boxes, slows the
/// composite multigrid (18 cycles instead of 9 for one such side on an 8^3 base) and with
/// gaps on every side it diverges (`docs/amr.md`, "Known limitations"); the builder closes
/// them.
fn thin_gaps(boxes: &[IBox], domain: &IBox, periodic: [bool; 3], mask: &TagSet) -> TagSet {
    let mut cover = TagSet::new(*domain);
    for b in boxes {
        for im in images_in_domain(b, domain, periodic) {
            cover.set_box(&im);
        }
    }
    let n = domain.size();
    // Some(true): covered, Some(false): open, None: beyond a physical side
    let state = |mut c: IntVect| -> Option<bool> {
        for d in 0..3 {
            if c[d] < domain.lo[d] || c[d] > domain.hi[d] {
                if !periodic[d] {
                    return None;
                }
                c[d] = domain.lo[d] + (c[d] - domain.lo[d]).rem_euclid(n[d]);
            }
        }
        Some(cover.get(c))
    };
    let mut gaps = TagSet::new(*domain);
    for c in domain.iter() {
        if cover.get(c) || !mask.get(c) {
            continue;
        }
        let thin = (0..3).any(|d| {
            let (a, b) = (state(c - IntVect::unit(d)), state(c + IntVect::unit(d)));
            a != Some(false) && b != Some(false) && (a == Some(true) || b == Some(true))
        });
        if thin {
            gaps.set(c);
        }
    }
    gaps
}

/// The hierarchy over `base` (level 0, kept as it is) that refines the tags.
///
/// `tags_per_level[l]` lives on the domain of level `l` (the base's domain refined by
/// `ratios[0..l]`) and requests level `l + 1`; missing entries mean no tags. The caller has
/// already grown the tags by the tag buffer ([`tag_buffer`](super::tag_buffer())).
///
/// Algorithm, for `l = max_levels - 2` down to 0 (finest first):
/// 1. the *allowed region* `A_{l+1}` of level `l + 1` is the nesting region
///    ([`NestingRule::fine_region`], in blocks of the blocking factor) of the base boxes for
///    `l = 0`, and of `A_l` for `l > 0`: the cells level `l + 1` could hold if every coarser
///    level filled its own allowed region;
/// 2. the tags of level `l` are the given ones, plus the fixed boxes, plus the cells that make
///    level `l + 1` nest the already built level `l + 2`: `coarsen_{r_l}(N)`,
///    `N = coarsen_{r_{l+1}}(B_{l+2}) grown by the buffer` (periodic images wrapped,
///    clipped at physical sides);
/// 3. the tags are restricted to `A_{l+1}` coarsened by `r_l`;
/// 4. Berger–Rigoutsos clusters them in cells of level `l` (sizes divided by `r_l`); cells in a
///    one-cell gap between the boxes and a physical side or another box ([`thin_gaps`]) are
///    tagged and the clustering repeated (up to three passes); the boxes are refined by `r_l`
///    and clipped to `A_{l+1}`.
///
/// Since `B_{l+2} ⊆ A_{l+2}`, every parent's buffer box lies in `A_{l+1}`, so step 3 keeps the
/// nesting tags, the clustering covers them, and the clipping, working on whole blocks that
/// are unions of level-`l` cells, keeps them: level `l + 1` contains `N`, which is proper
/// nesting of `B_{l+2}` with `nesting_buffer` cells of level `l + 1`. Every given tag inside
/// `A_{l+1}` (all of them when the base covers the domain) is covered by level `l + 1`. The
/// hierarchy ends at the first level without boxes. Berger–Rigoutsos is independent of the
/// thread count and the rest is sequential, so the result is too.
///
/// # Panics
/// When `params` fails [`HierarchyParams::validate`], a tag domain is not its level's domain,
/// or a level's domain is not a union of whole blocks.
pub fn build_hierarchy(
    base: Arc<PatchLevel>,
    tags_per_level: &[TagSet],
    params: &HierarchyParams,
) -> PatchHierarchy {
    if let Err(e) = params.validate() {
        panic!("invalid hierarchy parameters: {e}");
    }
    let nl = params.max_levels;
    let bf = params.cluster.blocking_factor;
    let mut geoms: Vec<Geometry> = vec![base.geom.clone()];
    for l in 0..nl - 1 {
        let g = geoms[l].refine(params.ratios[l]);
        geoms.push(g);
    }
    let rule = |l: usize| {
        NestingRule::new(params.ratios[l], params.nesting_buffer, geoms[l].domain)
            .with_periodic(geoms[l].periodic)
    };
    // allowed[l]: where level l's boxes may lie (allowed[0] = the base boxes)
    let mut allowed: Vec<Vec<IBox>> = vec![base.boxes().to_vec()];
    for l in 0..nl - 1 {
        let a = rule(l).fine_region(&allowed[l], bf);
        allowed.push(a);
    }
    let mut boxes: Vec<Vec<IBox>> = vec![Vec::new(); nl];
    boxes[0] = base.boxes().to_vec();
    for l in (0..nl - 1).rev() {
        let r = params.ratios[l];
        let dom = geoms[l].domain;
        let mut tags = match tags_per_level.get(l) {
            Some(t) => {
                assert_eq!(
                    t.domain(),
                    dom,
                    "tags of level {l} must live on the level's domain"
                );
                t.clone()
            }
            None => TagSet::new(dom),
        };
        for b in params.fixed_boxes.get(l).into_iter().flatten() {
            tags.set_box(b);
        }
        if l + 2 < nl {
            let r1 = params.ratios[l + 1];
            let dom1 = geoms[l + 1].domain;
            for b in &boxes[l + 2] {
                let need = b.coarsen(r1).grow(params.nesting_buffer);
                for n in images_in_domain(&need, &dom1, geoms[l + 1].periodic) {
                    tags.set_box(&n.coarsen(r));
                }
            }
        }
        let mut mask = TagSet::new(dom);
        for a in &allowed[l + 1] {
            mask.set_box(&a.coarsen(r));
        }
        tags.retain(&mask);
        let cp = params.coarse_cluster(r);
        let mut coarse_boxes = berger_rigoutsos(&tags, &cp);
        // close one-cell gaps (a few passes: a new box may open another)
        for _ in 0..3 {
            let gaps = thin_gaps(&coarse_boxes, &dom, geoms[l].periodic, &mask);
            if gaps.is_empty() {
                break;
            }
            for b in &coarse_boxes {
                tags.set_box(b);
            }
            for c in gaps.iter() {
                tags.set(c);
            }
            coarse_boxes = berger_rigoutsos(&tags, &cp);
        }
        let proposed: Vec<IBox> = coarse_boxes.iter().map(|b| b.refine(r)).collect();
        let mut fine = rule(l).clip(&proposed, &allowed[l], bf);
        sort_boxes(&mut fine);
        boxes[l + 1] = fine;
    }
    let mut h = PatchHierarchy::single(base);
    for l in 1..nl {
        if boxes[l].is_empty() {
            break;
        }
        h.levels.push(PatchLevel::new(
            geoms[l].clone(),
            std::mem::take(&mut boxes[l]),
        ));
        h.ratios.push(params.ratios[l - 1]);
    }
    h
}
