//! The coarse-fine ghost interpolation of [`super::interpolate_cf_ghosts`] as a cached linear
//! stencil (`docs/amr.md`, "Composite-grid operators and solver").

use super::cf_interp::{coarse_coord, orphan_copies, weight, COARSE_HALF};
use super::quad_fit::{basis, QuadFit};
use crate::data::{FArray, LevelData};
use crate::geom::{Centring, IBox, IntVect};
use crate::level::PatchLevel;
use rayon::prelude::*;

/// A sample of one ghost's fit: a fine point of the ghost's own patch or a coarse point.
#[derive(Clone, Copy)]
enum Src {
    Fine(usize),
    Coarse(u32, usize),
}

/// The samples of one ghost from one array, relative to a base offset in that array:
/// `sum_i w_i a[base + off_i]`. Sample positions are exact dyadic numbers relative to the
/// ghost, so every ghost with the same neighbourhood (strides, samples, window) computes
/// bit-identical weights and shares one pattern.
#[derive(Default, Debug, Clone)]
struct Patterns {
    /// `off[start[k]..start[k + 1]]`, `w[..]`: pattern `k`.
    start: Vec<usize>,
    off: Vec<i32>,
    w: Vec<f64>,
    index: std::collections::HashMap<Vec<(i32, u64)>, u32>,
}

impl Patterns {
    fn new() -> Self {
        Patterns {
            start: vec![0],
            ..Default::default()
        }
    }
    /// The id of the pattern `(offset, weight)` list `key` (weights as bits), added if new.
    fn intern(&mut self, key: &[(i32, u64)]) -> u32 {
        if let Some(&k) = self.index.get(key) {
            return k;
        }
        let k = (self.start.len() - 1) as u32;
        self.off.extend(key.iter().map(|&(o, _)| o));
        self.w.extend(key.iter().map(|&(_, b)| f64::from_bits(b)));
        self.start.push(self.off.len());
        self.index.insert(key.to_vec(), k);
        k
    }
    fn key(&self, k: u32) -> Vec<(i32, u64)> {
        let r = self.start[k as usize]..self.start[k as usize + 1];
        self.off[r.clone()]
            .iter()
            .zip(&self.w[r])
            .map(|(&o, w)| (o, w.to_bits()))
            .collect()
    }
    /// `v + sum_i w_i a[base + off_i]` over pattern `k`, added in the pattern's order.
    #[inline]
    fn dot(&self, mut v: f64, k: u32, a: &[f64], base: usize) -> f64 {
        let r = self.start[k as usize]..self.start[k as usize + 1];
        for (&o, &w) in self.off[r.clone()].iter().zip(&self.w[r]) {
            v += w * a[base.wrapping_add_signed(o as isize)];
        }
        v
    }
    fn heap_bytes(&self) -> usize {
        self.start.capacity() * 8
            + self.off.capacity() * 4
            + self.w.capacity() * 8
            + self.index.capacity() * 48
            + self.index.keys().map(|k| k.capacity() * 16).sum::<usize>()
    }
}

/// A run of a ghost's coarse samples in one coarse patch: pattern `pat` at `base` of patch `q`.
#[derive(Clone, Copy, Debug)]
struct CoarseRun {
    q: u32,
    pat: u32,
    base: usize,
}

/// The stencil of the ghosts of one fine patch.
#[derive(Default, Debug, Clone)]
struct PatchStencil {
    /// Linear offsets of the ghosts in the fine patch's array.
    ghosts: Vec<usize>,
    /// The fine samples of ghost `n`: pattern `fine[n]` at the ghost's own offset.
    fine: Vec<u32>,
    /// The coarse samples of ghost `n`: `coarse[coarse_start[n]..coarse_start[n + 1]]`, in
    /// sample order (a new run where the coarse patch changes).
    coarse_start: Vec<u32>,
    coarse: Vec<CoarseRun>,
    /// The first `n_face` ghosts are the face ghosts (outside the valid box in one direction,
    /// by one point): all a 7-point stencil reads ([`CfStencil::apply_faces`]). Among them
    /// the first `n_even` have an even index sum `i + j + k`. The first `n_near` are the
    /// ghosts within one point of the valid box (faces, then edges and corners of the first
    /// layer; [`CfStencil::apply_near`]).
    n_face: usize,
    n_even: usize,
    n_near: usize,
}

impl PatchStencil {
    fn coarse_runs(&self, n: usize) -> &[CoarseRun] {
        &self.coarse[self.coarse_start[n] as usize..self.coarse_start[n + 1] as usize]
    }
    /// The same stencil with the ghosts listed by `order` (a permutation of `0..ghosts`).
    fn permuted(
        &self,
        order: &[usize],
        n_face: usize,
        n_even: usize,
        n_near: usize,
    ) -> PatchStencil {
        let mut st = PatchStencil {
            n_face,
            n_even,
            n_near,
            ..Default::default()
        };
        st.coarse_start.push(0);
        for &n in order {
            st.ghosts.push(self.ghosts[n]);
            st.fine.push(self.fine[n]);
            st.coarse.extend_from_slice(self.coarse_runs(n));
            st.coarse_start.push(st.coarse.len() as u32);
        }
        st
    }
    /// Pattern ids mapped by `map` (a patch's own table into the stencil's).
    fn remap(&mut self, map: &[u32]) {
        self.fine.iter_mut().for_each(|k| *k = map[*k as usize]);
        self.coarse
            .iter_mut()
            .for_each(|r| r.pat = map[r.pat as usize]);
    }
    fn heap_bytes(&self) -> usize {
        self.ghosts.capacity() * 8
            + self.fine.capacity() * 4
            + self.coarse_start.capacity() * 4
            + self.coarse.capacity() * std::mem::size_of::<CoarseRun>()
    }
}

/// The coarse data a fill reads: none (homogeneous), the coarse level, or its precomputed
/// sums.
#[derive(Clone, Copy)]
enum Coarse<'a> {
    Zero,
    Data(&'a LevelData),
    Sums(&'a CoarseSums),
}

impl<'a> From<Option<&'a LevelData>> for Coarse<'a> {
    fn from(c: Option<&'a LevelData>) -> Self {
        c.map_or(Coarse::Zero, Coarse::Data)
    }
}

/// Per patch of the fine level, the coarse part of each face ghost
/// ([`CfStencil::coarse_face_sums`]).
#[derive(Clone, Debug, Default)]
pub struct CoarseSums(Vec<Vec<f64>>);

/// The coarse-fine ghost values of a fine layout as fixed weights:
/// `u_g = sum_f w_gf u_f + sum_c w_gc U_c` over the ghost's fine samples `f` (valid points of its
/// own patch) and coarse samples `c` (uncovered coarse points), with the weights
/// `w_i = omega_i a(x_i) . z` of the weighted least-squares quadratic that
/// [`super::interpolate_cf_ghosts`] fits (same samples, windows and `omega_i`). So
/// [`CfStencil::apply`] equals that fill to round-off, is exact for quadratics, and costs one
/// multiply-add per sample instead of a fit. The homogeneous form (coarse data zero) is the
/// coarse-fine condition of a correction whose coarse correction is zero.
#[derive(Debug, Clone)]
pub struct CfStencil {
    pub centring: Centring,
    pub ratio: IntVect,
    fine_ngrow: i64,
    coarse_ngrow: i64,
    patches: Vec<PatchStencil>,
    /// Every distinct sample pattern of the fine and coarse parts.
    patterns: Patterns,
    orphans: Vec<Vec<(usize, IntVect, IBox)>>,
}

impl CfStencil {
    /// The stencil for fine data on `fine` with `fine_ngrow` ghosts over coarse data on `coarse`
    /// with `coarse_ngrow` ghosts, both of centring `c`; same preconditions as
    /// [`super::interpolate_cf_ghosts`].
    ///
    /// # Panics
    /// When a ghost's samples do not determine a quadratic.
    pub fn build(
        fine: &PatchLevel,
        fine_ngrow: i64,
        coarse: &PatchLevel,
        coarse_ngrow: i64,
        ratio: IntVect,
        c: Centring,
    ) -> Self {
        debug_assert_eq!(coarse.geom.domain.refine(ratio), fine.geom.domain);
        let fine_shifts = fine.geom.periodic_shifts();
        let coarse_shifts = coarse.geom.periodic_shifts();
        let built = (0..fine.num_patches())
            .into_par_iter()
            .map(|p| {
                build_patch(
                    p,
                    fine,
                    fine_ngrow,
                    &fine_shifts,
                    coarse,
                    coarse_ngrow,
                    &coarse_shifts,
                    ratio,
                    c,
                )
            })
            .collect::<Vec<_>>();
        // one table of patterns for the whole level (patches of one size share them)
        let mut patterns = Patterns::new();
        let patches = built
            .into_iter()
            .map(|(mut st, local)| {
                let map: Vec<u32> = (0..local.start.len() as u32 - 1)
                    .map(|k| patterns.intern(&local.key(k)))
                    .collect();
                st.remap(&map);
                st
            })
            .collect();
        patterns.index = Default::default();
        CfStencil {
            centring: c,
            ratio,
            fine_ngrow,
            coarse_ngrow,
            patches,
            patterns,
            orphans: orphan_copies(fine, c, fine_ngrow, &fine_shifts),
        }
    }
    /// Bytes the stencil holds on the heap (capacities).
    pub fn heap_bytes(&self) -> usize {
        self.patches
            .iter()
            .map(PatchStencil::heap_bytes)
            .sum::<usize>()
            + self.patterns.heap_bytes()
            + self
                .orphans
                .iter()
                .map(|o| o.capacity() * std::mem::size_of::<(usize, IntVect, IBox)>())
                .sum::<usize>()
    }
    /// Number of distinct sample patterns.
    pub fn num_patterns(&self) -> usize {
        self.patterns.start.len() - 1
    }
    /// Number of ghost points the stencil fills.
    pub fn num_ghosts(&self) -> usize {
        self.patches.iter().map(|s| s.ghosts.len()).sum()
    }
    /// The fine terms of patch `p`: `(ghost offset, sample offset, weight)`, offsets in the
    /// patch's array.
    pub fn fine_terms(&self, p: usize) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        let s = &self.patches[p];
        let pt = &self.patterns;
        s.ghosts.iter().zip(&s.fine).flat_map(move |(&g, &k)| {
            let r = pt.start[k as usize]..pt.start[k as usize + 1];
            pt.off[r.clone()]
                .iter()
                .zip(&pt.w[r])
                .map(move |(&o, &w)| (g, g.wrapping_add_signed(o as isize), w))
        })
    }
    /// Fill the coarse-fine ghosts of `fine` (and the unowned interface faces from the patch
    /// holding them) as [`super::interpolate_cf_ghosts`] does; `coarse = None` is the
    /// homogeneous case (coarse data zero).
    pub fn apply(&self, fine: &mut LevelData, coarse: Option<&LevelData>) {
        self.apply_range(fine, Coarse::from(coarse), |s| 0..s.ghosts.len());
    }
    /// [`apply`](Self::apply) on the face ghosts alone: the ghosts one point outside the
    /// valid box across one of its faces, every ghost a 7-point stencil (Laplacian, face
    /// gradient) reads. Edge, corner and deeper ghosts keep their values.
    pub fn apply_faces(&self, fine: &mut LevelData, coarse: Option<&LevelData>) {
        self.apply_range(fine, Coarse::from(coarse), |s| 0..s.n_face);
    }
    /// [`apply`](Self::apply) on the ghosts within one point of the valid box (faces, edges
    /// and corners of the first layer): all that a 7-point stencil and
    /// [`super::restrict_to_points`] at ratio 2 read. Deeper ghosts keep their values.
    pub fn apply_near(&self, fine: &mut LevelData, coarse: Option<&LevelData>) {
        self.apply_range(fine, Coarse::from(coarse), |s| 0..s.n_near);
    }
    /// The coarse part `sum_c w_gc U_c` of every face ghost, per patch in ghost order: what
    /// [`apply_faces_from_sums`](Self::apply_faces_from_sums) adds while `coarse` stays fixed
    /// (the post-smoothing of a composite V-cycle), so the coarse samples are read once.
    pub fn coarse_face_sums(&self, coarse: &LevelData, sums: &mut CoarseSums) {
        assert_eq!(coarse.centring, self.centring);
        assert_eq!(coarse.ngrow(), self.coarse_ngrow);
        let ca = coarse.arrays();
        sums.0.resize(self.patches.len(), Vec::new());
        let pt = &self.patterns;
        sums.0
            .par_iter_mut()
            .zip(&self.patches)
            .for_each(|(out, s)| {
                out.clear();
                out.extend((0..s.n_face).map(|n| coarse_part(0.0, pt, s.coarse_runs(n), ca)));
            });
    }
    /// The face ghosts of index parity `parity` (`(i + j + k) mod 2`; `None`: all of them)
    /// from the fine samples plus precomputed coarse parts (`None`: homogeneous). A red-black
    /// sweep of one colour reads only the face ghosts of the other parity.
    pub fn apply_faces_from_sums(
        &self,
        fine: &mut LevelData,
        sums: Option<&CoarseSums>,
        parity: Option<usize>,
    ) {
        let coarse = sums.map_or(Coarse::Zero, Coarse::Sums);
        self.apply_range(fine, coarse, |s| match parity {
            None => 0..s.n_face,
            Some(0) => 0..s.n_even,
            Some(_) => s.n_even..s.n_face,
        });
    }
    fn apply_range(
        &self,
        fine: &mut LevelData,
        coarse: Coarse<'_>,
        range: impl Fn(&PatchStencil) -> std::ops::Range<usize> + Sync,
    ) {
        assert_eq!(fine.centring, self.centring);
        assert_eq!(fine.ngrow(), self.fine_ngrow);
        if let Coarse::Data(c) = coarse {
            assert_eq!(c.centring, self.centring);
            assert_eq!(c.ngrow(), self.coarse_ngrow);
        }
        if self.orphans.iter().any(|o| !o.is_empty()) {
            self.copy_orphans(fine);
        }
        let carr = match coarse {
            Coarse::Data(c) => Some(c.arrays()),
            _ => None,
        };
        let pt = &self.patterns;
        fine.arrays_mut()
            .par_iter_mut()
            .zip(&self.patches)
            .enumerate()
            .for_each(|(p, (a, s))| {
                let d = a.data_mut();
                let sums = match coarse {
                    Coarse::Sums(cs) => Some(&cs.0[p]),
                    _ => None,
                };
                for n in range(s) {
                    let g = s.ghosts[n];
                    let mut v = pt.dot(0.0, s.fine[n], d, g);
                    if let Some(ca) = carr {
                        v = coarse_part(v, pt, s.coarse_runs(n), ca);
                    }
                    if let Some(cs) = sums {
                        v += cs[n];
                    }
                    d[g] = v;
                }
            });
    }
    fn copy_orphans(&self, fine: &mut LevelData) {
        let bufs: Vec<Vec<f64>> = {
            let arrays = fine.arrays();
            self.orphans
                .par_iter()
                .map(|cs| {
                    let mut buf = Vec::new();
                    for (q, s, reg) in cs {
                        arrays[*q].pack(&reg.shift(-*s), &mut buf);
                    }
                    buf
                })
                .collect()
        };
        fine.arrays_mut()
            .par_iter_mut()
            .enumerate()
            .for_each(|(p, a)| {
                let mut off = 0;
                for (_, _, reg) in &self.orphans[p] {
                    off += a.unpack(reg, &bufs[p][off..]);
                }
            });
    }
}

/// `v + sum_c w_gc U_c` over a ghost's coarse runs, added in sample order.
#[inline]
fn coarse_part(mut v: f64, pt: &Patterns, runs: &[CoarseRun], ca: &[FArray]) -> f64 {
    for r in runs {
        v = pt.dot(v, r.pat, ca[r.q as usize].data(), r.base);
    }
    v
}

#[allow(clippy::too_many_arguments)]
fn build_patch(
    p: usize,
    fl: &PatchLevel,
    g: i64,
    fine_shifts: &[IntVect],
    cl: &PatchLevel,
    cng: i64,
    coarse_shifts: &[IntVect],
    r: IntVect,
    c: Centring,
) -> (PatchStencil, Patterns) {
    let valid = fl.valid(p, c);
    let gbox = valid.grow(g);
    let fdom = fl.domain(c);
    let mut todo = FArray::new(gbox, 0);
    let mut inside = gbox;
    for d in 0..3 {
        if !fl.geom.periodic[d] {
            inside.lo[d] = inside.lo[d].max(fdom.lo[d]);
            inside.hi[d] = inside.hi[d].min(fdom.hi[d]);
        }
    }
    todo.fill_region(&inside, 1.0);
    for b in fl.boxes() {
        for s in fine_shifts {
            todo.fill_region(&b.convert(c).shift(*s), 0.0);
        }
    }
    let mut st = PatchStencil::default();
    st.coarse_start.push(0);
    let mut local = Patterns::new();
    if todo.max_abs(&gbox) == 0.0 {
        return (st, local);
    }
    let mut key: Vec<(i32, u64)> = Vec::with_capacity(256);
    let mut cbox = gbox.coarsen(r).grow(COARSE_HALF + 1);
    cbox.centring = c;
    const NONE: u32 = u32::MAX;
    let mut src = vec![(NONE, 0usize); cbox.num_pts()];
    for owned_pass in [false, true] {
        for q in 0..cl.num_patches() {
            let v = if owned_pass {
                cl.owned(q, c)
            } else {
                vec![cl.valid(q, c)]
            };
            let qg = cl.valid(q, c).grow(cng);
            for (s, b) in coarse_shifts
                .iter()
                .flat_map(|s| v.iter().map(move |b| (s, b)))
            {
                let reg = cbox.intersect(&b.shift(*s));
                for pt in reg.iter() {
                    src[cbox.linear_index(pt)] = (q as u32, qg.linear_index(pt - *s));
                }
            }
        }
    }
    for b in fl.boxes() {
        let cb = b.coarsen(r).convert(c);
        for s in coarse_shifts {
            for pt in cbox.intersect(&cb.shift(*s)).iter() {
                src[cbox.linear_index(pt)].0 = NONE;
            }
        }
    }
    let node = [0, 1, 2].map(|d| c.is_node(d));
    let mut fit = QuadFit::new();
    let mut samples: Vec<([f64; 3], f64, Src)> = Vec::with_capacity(256);
    let mut alpha: Vec<f64> = Vec::with_capacity(256);
    let mut is_face: Vec<bool> = Vec::new();
    let mut near: Vec<bool> = Vec::new();
    let mut odd: Vec<bool> = Vec::new();
    for pt in gbox.iter() {
        if todo.get(pt[0], pt[1], pt[2]) == 0.0 {
            continue;
        }
        let xg = [0, 1, 2].map(|d| coarse_coord(pt[d], r[d], node[d]));
        let anchor = IntVect(xg.map(|x| (x + 0.5).floor() as i64));
        let mut z = None;
        for (ch, fh) in [(1, g), (COARSE_HALF, g + 1)] {
            fit.clear();
            samples.clear();
            let win =
                IBox::with_centring(anchor - IntVect::splat(ch), anchor + IntVect::splat(ch), c);
            for cp in win.iter() {
                let (q, i) = src[cbox.linear_index(cp)];
                if q == NONE {
                    continue;
                }
                let x = [0, 1, 2].map(|d| cp[d] as f64 - xg[d]);
                samples.push((x, weight(x), Src::Coarse(q, i)));
            }
            let fwin = IBox::with_centring(pt - IntVect::splat(fh), pt + IntVect::splat(fh), c)
                .intersect(&valid);
            for fp in fwin.iter() {
                let x = [0, 1, 2].map(|d| coarse_coord(fp[d], r[d], node[d]) - xg[d]);
                samples.push((x, weight(x), Src::Fine(gbox.linear_index(fp))));
            }
            for (x, w, _) in &samples {
                fit.add(*x, 0.0, *w);
            }
            z = fit.origin_dual();
            if z.is_some() {
                break;
            }
        }
        let z = z.unwrap_or_else(|| {
            panic!(
                "coarse-fine ghost {pt:?} ({c:?}) of fine patch {p} {:?}: samples do not \
                 determine a quadratic (is the fine level properly nested?)",
                fl.boxes()[p]
            )
        });
        let gi = gbox.linear_index(pt);
        st.ghosts.push(gi);
        // weights, then one step of refinement on the moment conditions
        // `sum_i alpha_i a(x_i) = e_0` (exactness for quadratics)
        alpha.clear();
        alpha.extend(
            samples
                .iter()
                .map(|(x, w, _)| fit.sample_weight(*x, *w, &z)),
        );
        let mut rho = [0.0; 10];
        rho[0] = 1.0;
        for ((x, _, _), a) in samples.iter().zip(&alpha) {
            for (r, b) in rho.iter_mut().zip(basis(*x)) {
                *r -= a * b;
            }
        }
        let dz = fit.normal_solve(rho);
        for ((x, w, _), a) in samples.iter().zip(alpha.iter_mut()) {
            *a += w * basis(*x).iter().zip(&dz).map(|(b, d)| b * d).sum::<f64>();
        }
        // the fine samples, relative to the ghost; the coarse ones in runs of one patch,
        // relative to each run's first sample (the order of the samples kept)
        key.clear();
        for ((_, _, s), &wt) in samples.iter().zip(&alpha) {
            if let Src::Fine(i) = *s {
                key.push((rel(i, gi), wt.to_bits()));
            }
        }
        st.fine.push(local.intern(&key));
        let mut run: Option<(u32, usize)> = None;
        key.clear();
        for ((_, _, s), &wt) in samples.iter().zip(&alpha) {
            let Src::Coarse(q, i) = *s else { continue };
            match run {
                Some((rq, base)) if rq == q => key.push((rel(i, base), wt.to_bits())),
                _ => {
                    if let Some((rq, base)) = run {
                        let pat = local.intern(&key);
                        st.coarse.push(CoarseRun { q: rq, pat, base });
                    }
                    run = Some((q, i));
                    key.clear();
                    key.push((0, wt.to_bits()));
                }
            }
        }
        if let Some((q, base)) = run {
            let pat = local.intern(&key);
            st.coarse.push(CoarseRun { q, pat, base });
        }
        st.coarse_start.push(st.coarse.len() as u32);
        is_face.push(face_ghost(&valid, pt));
        near.push(valid.grow(1).contains(pt));
        odd.push(pt.sum().rem_euclid(2) == 1);
    }
    let ng = st.ghosts.len();
    let order: Vec<usize> = (0..ng)
        .filter(|&n| is_face[n] && !odd[n])
        .chain((0..ng).filter(|&n| is_face[n] && odd[n]))
        .chain((0..ng).filter(|&n| !is_face[n] && near[n]))
        .chain((0..ng).filter(|&n| !is_face[n] && !near[n]))
        .collect();
    let n_face = is_face.iter().filter(|&&f| f).count();
    let n_even = (0..ng).filter(|&n| is_face[n] && !odd[n]).count();
    let n_near = near.iter().filter(|&&f| f).count();
    (st.permuted(&order, n_face, n_even, n_near), local)
}

/// `i - base` as a pattern offset.
fn rel(i: usize, base: usize) -> i32 {
    i32::try_from(i as i64 - base as i64).expect("a stencil offset beyond i32")
}

/// True when `pt` lies outside `valid` in exactly one direction, by one point.
fn face_ghost(valid: &IBox, pt: IntVect) -> bool {
    let out = [0, 1, 2].map(|d| (valid.lo[d] - pt[d]).max(pt[d] - valid.hi[d]).max(0));
    out.iter().sum::<i64>() == 1
}
