//! The hierarchy builder closes one-cell gaps between a fine box and a wall or another box
//! (`build_hierarchy`, step 4): a coarse cell in such a gap slows the composite multigrid,
//! and with gaps on every side the solve diverges (docs/amr.md, "Known limitations").

use bolus_amr::cluster::{ClusterParams, TagSet};
use bolus_amr::composite::checks::poisson_rate;
use bolus_amr::composite::CompositeParams;
use bolus_amr::regrid::{build_hierarchy, HierarchyParams};
use bolus_amr::{Geometry, IBox, IntVect, PatchHierarchy, PatchLevel};

fn params(efficiency: f64) -> HierarchyParams {
    HierarchyParams {
        max_levels: 2,
        ratios: vec![IntVect::splat(2)],
        cluster: ClusterParams::new(efficiency, [2; 3], [16; 3]),
        nesting_buffer: 1,
        fixed_boxes: Vec::new(),
    }
}

/// Level 1 of the hierarchy built on an 8^3 base (walls) from level-0 tags `boxes`, and
/// whether it covers coarse cell `probe`, with the multigrid cycles of a random composite
/// Poisson solve on it (tolerance 1e-10).
fn build(boxes: &[IBox], efficiency: f64, probe: IntVect) -> (PatchHierarchy, bool, usize, bool) {
    let g = Geometry::new([8; 3], [0.0; 3], [1.0; 3], [false; 3]);
    let base = PatchLevel::chopped(g.clone(), [8; 3], 2);
    let mut tags = TagSet::new(g.domain);
    for b in boxes {
        tags.set_box(b);
    }
    let h = build_hierarchy(base, &[tags], &params(efficiency));
    let r = IntVect::splat(2);
    let covered = h.levels[1]
        .boxes()
        .iter()
        .any(|b| b.coarsen(r).contains(probe));
    let st = poisson_rate(
        h.clone(),
        CompositeParams {
            tol: 1e-10,
            ..CompositeParams::default()
        },
    );
    (h, covered, st.cycles, st.converged)
}

fn bx(lo: [i64; 3], hi: [i64; 3]) -> IBox {
    IBox::new(IntVect(lo), IntVect(hi))
}

#[test]
fn a_fine_box_one_cell_from_the_walls_is_grown_to_them() {
    // tags [1, 6]^3: one coarse cell from every wall
    let (h, covered, cycles, converged) = build(&[bx([1; 3], [6; 3])], 0.7, IntVect::new(0, 3, 3));
    println!("level 1 {:?}: {cycles} cycles", h.levels[1].boxes());
    assert!(covered, "the wall cell (0, 3, 3) is not refined");
    assert!(
        converged && cycles <= 12,
        "{cycles} cycles, converged {converged}"
    );
}

#[test]
fn a_one_cell_gap_between_two_boxes_is_filled() {
    // tags x in [2, 3] and [5, 5] (efficiency 0.9 keeps them apart): the gap x = 4
    let (h, covered, cycles, converged) = build(
        &[bx([2, 2, 2], [3, 5, 5]), bx([5, 2, 2], [5, 5, 5])],
        0.9,
        IntVect::new(4, 3, 3),
    );
    println!("level 1 {:?}: {cycles} cycles", h.levels[1].boxes());
    assert!(covered, "the gap cell (4, 3, 3) is not refined");
    assert!(
        converged && cycles <= 12,
        "{cycles} cycles, converged {converged}"
    );
}
