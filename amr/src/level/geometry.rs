//! Physical geometry of a level: domain box, spacing, origin and periodicity.

use crate::geom::{Centring, IBox, IntVect};

/// Maps the cell index box `domain` onto the physical box `[prob_lo, prob_lo + n dx]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Geometry {
    /// Cell-centred box of the whole domain at this level's resolution.
    pub domain: IBox,
    /// Cell size per direction (length units of the run).
    pub dx: [f64; 3],
    /// Physical position of the low corner of cell `domain.lo`.
    pub prob_lo: [f64; 3],
    pub periodic: [bool; 3],
}

impl Geometry {
    pub fn new(n: [i64; 3], prob_lo: [f64; 3], prob_hi: [f64; 3], periodic: [bool; 3]) -> Self {
        let dx = [0, 1, 2].map(|d| (prob_hi[d] - prob_lo[d]) / n[d] as f64);
        Geometry {
            domain: IBox::from_size(n),
            dx,
            prob_lo,
            periodic,
        }
    }
    /// Physical coordinate of point `i` along `d` for a given centring.
    #[inline]
    pub fn coord(&self, d: usize, i: i64, c: Centring) -> f64 {
        self.prob_lo[d] + ((i - self.domain.lo[d]) as f64 + c.offset(d)) * self.dx[d]
    }
    /// Physical position of a point.
    pub fn position(&self, p: IntVect, c: Centring) -> [f64; 3] {
        [0, 1, 2].map(|d| self.coord(d, p[d], c))
    }
    /// The smallest cell spacing `min_d h_d` (length units).
    pub fn h_min(&self) -> f64 {
        self.dx.iter().copied().fold(f64::INFINITY, f64::min)
    }
    pub fn prob_hi(&self) -> [f64; 3] {
        [0, 1, 2].map(|d| self.prob_lo[d] + self.domain.len(d) as f64 * self.dx[d])
    }
    pub fn cell_volume(&self) -> f64 {
        self.dx[0] * self.dx[1] * self.dx[2]
    }
    /// The geometry of the level refined (`r > 1`) or coarsened by `r` per direction.
    pub fn refine(&self, r: IntVect) -> Geometry {
        Geometry {
            domain: self.domain.refine(r),
            dx: [0, 1, 2].map(|d| self.dx[d] / r[d] as f64),
            prob_lo: self.prob_lo,
            periodic: self.periodic,
        }
    }
    pub fn coarsen(&self, r: IntVect) -> Geometry {
        Geometry {
            domain: self.domain.coarsen(r),
            dx: [0, 1, 2].map(|d| self.dx[d] * r[d] as f64),
            prob_lo: self.prob_lo,
            periodic: self.periodic,
        }
    }
    /// The periodic image shifts (index units): `{-n_d, 0, n_d}` in every periodic direction
    /// `d` combined, the zero shift first, then in the order `x`, `y`, `z`.
    pub fn periodic_shifts(&self) -> Vec<IntVect> {
        let mut s = vec![IntVect::ZERO];
        for d in 0..3 {
            if self.periodic[d] {
                let n = self.period(d);
                for v in s.clone() {
                    s.push(v.with(d, v[d] - n));
                    s.push(v.with(d, v[d] + n));
                }
            }
        }
        s
    }
    /// Cell `c` moved into the domain through the periodic directions; `None` when it lies
    /// beyond a non-periodic side.
    pub fn wrap_cell(&self, mut c: IntVect) -> Option<IntVect> {
        for d in 0..3 {
            let (lo, n) = (self.domain.lo[d], self.domain.len(d));
            if self.periodic[d] {
                c[d] = lo + (c[d] - lo).rem_euclid(n);
            } else if c[d] < lo || c[d] >= lo + n {
                return None;
            }
        }
        Some(c)
    }
    /// Period of the domain in index units of the given centring (cells and nodes alike).
    pub fn period(&self, d: usize) -> i64 {
        self.domain.len(d)
    }
}
