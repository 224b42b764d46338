//! Initial guess of the pressure-increment solve from the last two increments
//! (docs/numerics.md, "Initial guess of the projection").

use bolus_amr::LevelData;

/// The start times of the last two solves and the older increment.
///
/// The projection of the step `[t, t + dt]` solves for `phi^n = dt (pi^{n+1/2} - pi^{n-1/2})`,
/// about `dt^2 dp/dt`: smooth in time when `p` is. With the last increment `phi^{n-1}` (the
/// warm start) the guess is off by `phi^n - phi^{n-1} = O(dt^3)`; with the linear
/// extrapolation `2 phi^{n-1} - phi^{n-2}` by `O(dt^4)`, used when the last two solves were of
/// the steps `[t - dt, t]` and `[t - 2 dt, t - dt]` (same `dt`, consecutive). Otherwise
/// (first steps, a repeated first step, a changed `dt`, after [`reset`](Self::reset)) the
/// guess is the warm start. The guess only changes where the solver starts, not what it
/// converges to.
#[derive(Clone, Default)]
pub struct IncrementGuess {
    /// `(t, dt)` of the solve whose result the caller's `phi` holds.
    last: Option<(f64, f64)>,
    /// `(t, dt)` of the solve before it, and its result.
    older: Option<(f64, f64)>,
    phi_older: Vec<LevelData>,
}

impl IncrementGuess {
    /// Before the solve of the step `[t, t + dt]`, with the last solve's result in `phi`: set
    /// `phi` to the initial guess and remember the last result. Returns whether it
    /// extrapolated.
    pub fn apply(&mut self, phi: &mut [LevelData], t: f64, dt: f64) -> bool {
        let follows = |s: Option<(f64, f64)>, k: f64| {
            s.is_some_and(|(ts, dts)| {
                (dts - dt).abs() <= 1e-12 * dt && (ts - (t - k * dt)).abs() <= 1e-9 * dt
            })
        };
        let extrapolate = follows(self.last, 1.0)
            && follows(self.older, 2.0)
            && self.phi_older.len() == phi.len();
        if self.phi_older.len() != phi.len() {
            self.phi_older = phi.to_vec();
        } else {
            for (o, p) in self.phi_older.iter_mut().zip(phi.iter_mut()) {
                if extrapolate {
                    // (o, p) <- (p, 2 p - o)
                    o.axpby(-1.0, 2.0, p);
                    std::mem::swap(o, p);
                } else {
                    o.assign(p);
                }
            }
        }
        self.older = self.last;
        self.last = Some((t, dt));
        extrapolate
    }
    /// Forget the history (the caller's `phi` was replaced: a regrid, a reset to zero).
    pub fn reset(&mut self) {
        *self = IncrementGuess::default();
    }
    /// Writes `last`, `older` (`(t, dt)` bit patterns, empty when absent) and `phi_older`
    /// (its level count, then each level with ghosts) under `p`.
    pub fn save_state(&self, w: &mut crate::io::checkpoint::StateWriter, p: &str) {
        let pair = |s: Option<(f64, f64)>| match s {
            Some((t, dt)) => vec![t.to_bits(), dt.to_bits()],
            None => Vec::new(),
        };
        w.u64s(&format!("{p}.last"), &pair(self.last));
        w.u64s(&format!("{p}.older"), &pair(self.older));
        w.u64(
            &format!("{p}.phi_older.levels"),
            self.phi_older.len() as u64,
        );
        for (l, f) in self.phi_older.iter().enumerate() {
            crate::io::checkpoint::save_level(w, &format!("{p}.phi_older.{l}"), f);
        }
    }
    /// Restores what [`save_state`](Self::save_state) wrote under `p`; `phi` is the solver's
    /// increment on the restored layout (the shape of `phi_older`).
    pub fn restore_state(
        &mut self,
        r: &crate::io::checkpoint::StateReader,
        p: &str,
        phi: &[LevelData],
    ) -> anyhow::Result<()> {
        let pair = |name: &str| -> anyhow::Result<Option<(f64, f64)>> {
            match r.u64s(name)?.as_slice() {
                [] => Ok(None),
                [t, dt] => Ok(Some((f64::from_bits(*t), f64::from_bits(*dt)))),
                v => anyhow::bail!("{name} has {} values, not 0 or 2", v.len()),
            }
        };
        self.last = pair(&format!("{p}.last"))?;
        self.older = pair(&format!("{p}.older"))?;
        let n = r.u64(&format!("{p}.phi_older.levels"))? as usize;
        if n != 0 && n != phi.len() {
            anyhow::bail!(
                "{p}.phi_older.levels is {n}, the hierarchy has {} levels",
                phi.len()
            );
        }
        self.phi_older = phi[..n].to_vec();
        for (l, f) in self.phi_older.iter_mut().enumerate() {
            crate::io::checkpoint::restore_level(r, &format!("{p}.phi_older.{l}"), f)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bolus_amr::{Centring, Geometry, IBox, IntVect, PatchLevel};

    /// Two patches of cell data holding `phi(t, x) = sin(t) (1 + x_0)`.
    fn field(level: &std::sync::Arc<PatchLevel>, t: f64) -> LevelData {
        let mut a = LevelData::new(level, Centring::Cell, 1);
        a.par_for_each(|_, _, f| {
            let b = *f.valid();
            for q in b.grow(1).iter() {
                let n = f.at(q);
                f.data_mut()[n] = t.sin() * (1.0 + q[0] as f64);
            }
        });
        a
    }

    fn level() -> std::sync::Arc<PatchLevel> {
        let g = Geometry::new([8, 4, 4], [0.0; 3], [1.0; 3], [false; 3]);
        let b = |lo: i64, hi: i64| IBox::new(IntVect::new(lo, 0, 0), IntVect::new(hi, 3, 3));
        PatchLevel::new(g, vec![b(0, 3), b(4, 7)])
    }

    /// Max error of the guess for the step at `t = 1` after solves of the steps at `1 - 2 dt`
    /// and `1 - dt` that returned the exact increments `phi(t)`; `consecutive = false`
    /// solves the step at `1 - dt` twice (a repeated first step). Also whether it
    /// extrapolated.
    fn guess_err(dt: f64, consecutive: bool) -> (f64, bool) {
        let l = level();
        let mut g = IncrementGuess::default();
        let t2 = if consecutive {
            1.0 - 2.0 * dt
        } else {
            1.0 - dt
        };
        let mut phi = field(&l, 0.0);
        for t in [t2, 1.0 - dt] {
            assert!(!g.apply(std::slice::from_mut(&mut phi), t, dt));
            phi = field(&l, t);
        }
        let ex = g.apply(std::slice::from_mut(&mut phi), 1.0, dt);
        phi.axpby(1.0, -1.0, &field(&l, 1.0));
        (phi.max_abs(), ex)
    }

    #[test]
    fn extrapolated_guess_is_second_order_in_dt_warm_start_first() {
        let (e1, x1) = guess_err(0.02, true);
        let (e2, x2) = guess_err(0.01, true);
        assert!(x1 && x2, "consecutive steps of one dt extrapolate");
        let order = (e1 / e2).log2();
        assert!((order - 2.0).abs() < 0.05, "extrapolation order {order}");
        // the guess error 2 sin(1 - dt) - sin(1 - 2 dt) - sin(1) = dt^2 sin(1) + O(dt^3), times
        // the largest factor 1 + x_0 = 8 on the valid cells (`max_abs` reads those)
        let want = 0.01f64.powi(2) * 1f64.sin() * 8.0;
        assert!((e2 - want).abs() < 0.02 * want, "error {e2} against {want}");
        let (w1, y1) = guess_err(0.02, false);
        let (w2, y2) = guess_err(0.01, false);
        assert!(!y1 && !y2, "a repeated step is not extrapolated");
        let order = (w1 / w2).log2();
        assert!((order - 1.0).abs() < 0.05, "warm-start order {order}");
    }

    #[test]
    fn a_changed_dt_or_a_reset_falls_back_to_the_warm_start() {
        let l = level();
        let mut g = IncrementGuess::default();
        let mut phi = field(&l, 0.0);
        g.apply(std::slice::from_mut(&mut phi), 0.0, 0.1);
        g.apply(std::slice::from_mut(&mut phi), 0.1, 0.1);
        // dt halves: the last two solves do not follow a step of 0.05
        let before = phi.clone();
        assert!(!g.apply(std::slice::from_mut(&mut phi), 0.2, 0.05));
        phi.axpby(1.0, -1.0, &before);
        assert_eq!(phi.max_abs(), 0.0, "the warm start leaves phi as it is");
        let mut g = IncrementGuess::default();
        g.apply(std::slice::from_mut(&mut phi), 0.0, 0.1);
        g.apply(std::slice::from_mut(&mut phi), 0.1, 0.1);
        g.reset();
        assert!(!g.apply(std::slice::from_mut(&mut phi), 0.2, 0.1));
    }
}
