//! The fluid's part of a checkpoint (docs/checkpoints.md, "`NavierStokes`"): the hierarchy's
//! geometries and boxes, the velocity, pressure, explicit terms and pressure increment of every
//! level with their ghosts, the warm-start history, the clock and the last ghost fill. The rest
//! is rebuilt for the restored hierarchy from the config (`NavierStokes::new`).

use super::NavierStokes;
use crate::io::checkpoint::{restore_level, save_level, StateReader, StateWriter};
use anyhow::{bail, Result};
use bolus_amr::{Geometry, IBox, IntVect, PatchHierarchy, PatchLevel};

fn ints(v: [i64; 3]) -> [u64; 3] {
    v.map(|i| i as u64)
}

fn int3(v: &[u64]) -> IntVect {
    IntVect([v[0] as i64, v[1] as i64, v[2] as i64])
}

/// `hier` as arrays `<p>.levels`, `<p>.ratios` and per level `<p>.<l>.{geom,domain,boxes}`.
pub(crate) fn save_hierarchy(w: &mut StateWriter, p: &str, hier: &PatchHierarchy) {
    w.u64(&format!("{p}.levels"), hier.num_levels() as u64);
    let ratios: Vec<u64> = hier.ratios.iter().flat_map(|r| ints(r.0)).collect();
    w.u64s(&format!("{p}.ratios"), &ratios);
    for (l, lev) in hier.levels.iter().enumerate() {
        let g = &lev.geom;
        let geom: Vec<f64> = g.dx.iter().chain(&g.prob_lo).copied().collect();
        w.f64s(&format!("{p}.{l}.geom"), &geom);
        let mut dom: Vec<u64> = ints(g.domain.lo.0).into_iter().collect();
        dom.extend(ints(g.domain.hi.0));
        dom.extend(g.periodic.map(u64::from));
        w.u64s(&format!("{p}.{l}.domain"), &dom);
        let boxes: Vec<u64> = lev
            .boxes()
            .iter()
            .flat_map(|b| ints(b.lo.0).into_iter().chain(ints(b.hi.0)))
            .collect();
        w.u64s(&format!("{p}.{l}.boxes"), &boxes);
    }
}

/// The hierarchy [`save_hierarchy`] stored under `p`.
pub(crate) fn read_hierarchy(r: &StateReader, p: &str) -> Result<PatchHierarchy> {
    let n = r.u64(&format!("{p}.levels"))? as usize;
    if n == 0 {
        bail!("{p}.levels is 0: a hierarchy has a level");
    }
    let ratios = r.u64s_len(&format!("{p}.ratios"), 3 * (n - 1))?;
    let mut levels = Vec::with_capacity(n);
    for l in 0..n {
        let geom = r.f64s_len(&format!("{p}.{l}.geom"), 6)?;
        let dom = r.u64s_len(&format!("{p}.{l}.domain"), 9)?;
        let geom = Geometry {
            domain: IBox::new(int3(&dom[0..3]), int3(&dom[3..6])),
            dx: [geom[0], geom[1], geom[2]],
            prob_lo: [geom[3], geom[4], geom[5]],
            periodic: [dom[6] != 0, dom[7] != 0, dom[8] != 0],
        };
        let b = r.u64s(&format!("{p}.{l}.boxes"))?;
        if b.len() % 6 != 0 {
            bail!("{p}.{l}.boxes has {} values, not 6 per box", b.len());
        }
        let boxes: Vec<IBox> = b
            .chunks_exact(6)
            .map(|c| IBox::new(int3(&c[0..3]), int3(&c[3..6])))
            .collect();
        if let Some(bad) = boxes.iter().find(|b| !geom.domain.contains_box(b)) {
            bail!("{p}.{l}.boxes: box {bad:?} lies outside its level's domain");
        }
        levels.push(PatchLevel::new(geom, boxes));
    }
    Ok(PatchHierarchy {
        levels,
        ratios: ratios.chunks_exact(3).map(int3).collect(),
    })
}

/// Whether two hierarchies have the same geometries, boxes and ratios.
pub(crate) fn same_layout(a: &PatchHierarchy, b: &PatchHierarchy) -> bool {
    a.ratios == b.ratios
        && a.num_levels() == b.num_levels()
        && a.levels
            .iter()
            .zip(&b.levels)
            .all(|(x, y)| x.geom == y.geom && x.boxes() == y.boxes())
}

impl NavierStokes {
    /// Writes the state the next step reads under the prefix `p` (docs/checkpoints.md).
    pub fn save_state(&self, w: &mut StateWriter, p: &str) {
        save_hierarchy(w, &format!("{p}.hier"), &self.hier);
        w.f64(&format!("{p}.time"), self.time);
        w.u64(&format!("{p}.step"), self.step);
        let filled: Vec<u64> = match self.filled_at {
            Some((s, t)) => vec![s, t.to_bits()],
            None => Vec::new(),
        };
        w.u64s(&format!("{p}.filled_at"), &filled);
        for l in 0..self.num_levels() {
            for d in 0..3 {
                save_level(w, &format!("{p}.u.{l}.{d}"), &self.u[l][d]);
                save_level(w, &format!("{p}.e_old.{l}.{d}"), &self.e_old[l][d]);
                save_level(w, &format!("{p}.e_new.{l}.{d}"), &self.e_new[l][d]);
            }
            save_level(w, &format!("{p}.pi.{l}"), &self.pi[l]);
            save_level(w, &format!("{p}.phi.{l}"), &self.phi[l]);
        }
        self.guess.save_state(w, &format!("{p}.guess"));
    }

    /// Restores what [`save_state`](Self::save_state) wrote under `p`: the solver is rebuilt
    /// on the stored hierarchy when it differs from the current one (same `bc` and
    /// `params`), then every field is overwritten. Fails naming the array when one is
    /// missing or its length does not fit the layout.
    pub fn restore_state(&mut self, r: &StateReader, p: &str) -> Result<()> {
        let hier = read_hierarchy(r, &format!("{p}.hier"))?;
        if !same_layout(&hier, &self.hier) {
            if hier.levels[0].geom != self.hier.levels[0].geom {
                bail!("{p}.hier: level 0 differs from the config's [domain]");
            }
            *self = NavierStokes::new(hier, self.bc.clone(), self.params.clone());
        }
        self.time = r.f64(&format!("{p}.time"))?;
        self.step = r.u64(&format!("{p}.step"))?;
        let filled = r.u64s(&format!("{p}.filled_at"))?;
        self.filled_at = match filled.as_slice() {
            [] => None,
            [s, t] => Some((*s, f64::from_bits(*t))),
            _ => bail!("{p}.filled_at has {} values, not 0 or 2", filled.len()),
        };
        for l in 0..self.num_levels() {
            for d in 0..3 {
                restore_level(r, &format!("{p}.u.{l}.{d}"), &mut self.u[l][d])?;
                restore_level(r, &format!("{p}.e_old.{l}.{d}"), &mut self.e_old[l][d])?;
                restore_level(r, &format!("{p}.e_new.{l}.{d}"), &mut self.e_new[l][d])?;
            }
            restore_level(r, &format!("{p}.pi.{l}"), &mut self.pi[l])?;
            restore_level(r, &format!("{p}.phi.{l}"), &mut self.phi[l])?;
        }
        self.guess
            .restore_state(r, &format!("{p}.guess"), &self.phi)?;
        Ok(())
    }
}
