//! Closest-point projection onto curves and surfaces.
//!
//! A surface is sampled once on a parameter grid (a few points per knot span); the samples are
//! grouped in blocks with bounding boxes, so the nearest sample of a query is found exactly by
//! branch and bound. Bounded Newton iterations on |S(u, v) − x|² then start from the nearest
//! sample and from the nearest sample of a different region; the better result wins, and a result
//! worse than the best sample is never returned (the sample itself is returned instead).

use std::borrow::Cow;

use super::{Curve, Surface};
use crate::{Aabb, Point3};

/// The foot point of a projection onto a surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceProjection {
    /// Parameter u of the foot point.
    pub u: f64,
    /// Parameter v of the foot point.
    pub v: f64,
    /// S(u, v).
    pub point: Point3,
    /// |S(u, v) − x|.
    pub distance: f64,
}

/// The foot point of a projection onto a curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurveProjection {
    /// Parameter of the foot point.
    pub t: f64,
    /// C(t).
    pub point: Point3,
    /// |C(t) − x|.
    pub distance: f64,
}

const BLOCK: usize = 4;

/// Newton starts from local minima of the sampled distance, at most.
const MAX_STARTS: usize = 4;

/// The least turn of the normal across a knot line (radians, as the sine) that makes it a
/// crease for the projection's starts; a G¹ join (the rational sphere's double knots) turns by
/// rounding only.
const CREASE: f64 = 1e-6;

/// Newton starts from the nearest samples (besides the local minima).
const NEAREST_STARTS: usize = 2;

/// A block of samples: its box and its index ranges in u and v.
type Block = (Aabb, (usize, usize), (usize, usize));

/// Precomputed samples of one surface for repeated closest-point queries.
#[derive(Clone, Debug)]
pub struct SurfaceProjector<'a> {
    surface: Cow<'a, Surface>,
    us: Vec<f64>,
    vs: Vec<f64>,
    /// Sample points, index i + j·us.len().
    points: Vec<Point3>,
    /// Blocks of BLOCK × BLOCK samples: (box, i range, j range).
    blocks: Vec<Block>,
    periodic: (bool, bool),
    size: f64,
    /// Samples at a degenerate point of the parameterisation (a pole: a whole row or column of
    /// samples at one point), which are poor Newton starts.
    collapsed: Vec<bool>,
    /// Knot-span boundaries in u and v (domain ends included).
    cuts: (Vec<f64>, Vec<f64>),
}

fn with_ends(a: f64, breaks: &[f64], b: f64) -> Vec<f64> {
    let mut c = vec![a];
    c.extend_from_slice(breaks);
    c.push(b);
    c
}

/// Index of the knot span [c_i, c_{i+1}] holding t (the last span holds the end).
fn span_of(cuts: &[f64], t: f64) -> usize {
    let n = cuts.len() - 1;
    (cuts.partition_point(|&c| c <= t).max(1) - 1).min(n - 1)
}

fn grid_parameters(range: (f64, f64), breaks: &[f64], degree: usize) -> Vec<f64> {
    // At least 16 samples per direction and 3 per knot span, more for high degrees.
    let spans = breaks.len() + 1;
    let per = 48usize.div_ceil(spans).clamp(3, 12.max(degree + 3));
    let mut cuts = vec![range.0];
    cuts.extend_from_slice(breaks);
    cuts.push(range.1);
    let mut out = Vec::new();
    for w in cuts.windows(2) {
        for k in 0..per {
            out.push(w[0] + (w[1] - w[0]) * k as f64 / per as f64);
        }
    }
    out.push(range.1);
    out
}

impl<'a> SurfaceProjector<'a> {
    /// Sample `surface` for projection.
    pub fn new(surface: &'a Surface) -> Self {
        Self::build(Cow::Borrowed(surface))
    }

    /// A projector that owns its surface (for structures that keep projectors, such as the
    /// sizing field's surface sources).
    pub fn owned(surface: Surface) -> SurfaceProjector<'static> {
        SurfaceProjector::build(Cow::Owned(surface))
    }

    fn build(surface: Cow<'a, Surface>) -> Self {
        let ((u0, u1), (v0, v1)) = surface.domain();
        let (bu, bv) = surface.breaks();
        let (du, dv) = surface.degree();
        let us = grid_parameters((u0, u1), &bu, du);
        let vs = grid_parameters((v0, v1), &bv, dv);
        let mut points = Vec::with_capacity(us.len() * vs.len());
        for &v in &vs {
            for &u in &us {
                points.push(surface.point(u, v));
            }
        }
        let (nu, nv) = (us.len(), vs.len());
        let mut blocks = Vec::new();
        let mut j = 0;
        while j < nv {
            let j1 = (j + BLOCK).min(nv);
            let mut i = 0;
            while i < nu {
                let i1 = (i + BLOCK).min(nu);
                let mut b = Aabb::empty();
                for jj in j..j1 {
                    for ii in i..i1 {
                        b.grow(&points[ii + jj * nu]);
                    }
                }
                blocks.push((b, (i, i1), (j, j1)));
                i = i1;
            }
            j = j1;
        }
        let size = surface.bbox().diagonal().max(1e-300);
        let mut collapsed = vec![false; points.len()];
        for j in 0..nv {
            if (1..nu).all(|i| (points[i + j * nu] - points[j * nu]).norm() <= 1e-12 * size) {
                (0..nu).for_each(|i| collapsed[i + j * nu] = true);
            }
        }
        for i in 0..nu {
            if (1..nv).all(|j| (points[i + j * nu] - points[i]).norm() <= 1e-12 * size) {
                (0..nv).for_each(|j| collapsed[i + j * nu] = true);
            }
        }
        let periodic = surface.periodic();
        SurfaceProjector {
            surface,
            us,
            vs,
            points,
            blocks,
            periodic,
            size,
            collapsed,
            cuts: (with_ends(u0, &bu, u1), with_ends(v0, &bv, v1)),
        }
    }

    /// The surface this projector samples.
    pub fn surface(&self) -> &Surface {
        &self.surface
    }

    /// The sample points (for tests and diagnostics).
    pub fn samples(&self) -> &[Point3] {
        &self.points
    }

    /// Number of samples.
    pub fn sample_count(&self) -> usize {
        self.points.len()
    }

    /// The nearest sample (exact, by branch and bound over the blocks) as (index, squared
    /// distance), and the Newton starts: the local minima of the sampled distance among the
    /// visited samples, nearest first, at most `MAX_STARTS`. Samples at a pole are never starts
    /// (the direction of descent is undefined there); their neighbours are.
    fn starts(&self, x: &Point3) -> ((usize, f64), Vec<(usize, f64)>) {
        let mut order: Vec<(f64, usize)> = self.blocks.iter().enumerate().map(|(k, b)| (b.0.distance(x), k)).collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0));
        // The samples' squared distances, infinite where not visited: a buffer kept per thread
        // (all infinite between calls: the visited entries are reset on the way out) instead of
        // a fresh one of every sample per query.
        thread_local! {
            static DIST: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
        }
        DIST.with(|cell| {
            let mut dist = cell.borrow_mut();
            if dist.len() < self.points.len() {
                dist.resize(self.points.len(), f64::INFINITY);
            }
            let mut visited: Vec<usize> = Vec::new();
            let found = self.starts_with(x, &order, &mut dist, &mut visited);
            for &i in &visited {
                dist[i] = f64::INFINITY;
            }
            found
        })
    }

    /// [`Self::starts`] on the blocks in `order`, with `dist` all infinite on entry (the
    /// samples it measures are listed in `visited`).
    fn starts_with(
        &self,
        x: &Point3,
        order: &[(f64, usize)],
        dist: &mut [f64],
        visited: &mut Vec<usize>,
    ) -> ((usize, f64), Vec<(usize, f64)>) {
        let (nu, nv) = (self.us.len(), self.vs.len());
        // Sample 0 until a nearer one is found (every distance may overflow on a hostile
        // surface: the answer is then sample 0 at an infinite distance, never an index past
        // the samples).
        let mut best = (0, f64::INFINITY);
        // Pruning uses the nearest usable (non-pole) sample, so that the neighbourhood of a pole
        // is searched even when the pole itself is the nearest sample.
        let mut best_usable = f64::INFINITY;
        for &(bd, k) in order {
            if bd * bd > best_usable {
                break;
            }
            let (_, (i0, i1), (j0, j1)) = self.blocks[k];
            for j in j0..j1 {
                for i in i0..i1 {
                    let idx = i + j * nu;
                    let d2 = (self.points[idx] - x).norm_squared();
                    dist[idx] = d2;
                    visited.push(idx);
                    if d2 < best.1 {
                        best = (idx, d2);
                    }
                    if !self.collapsed[idx] {
                        best_usable = best_usable.min(d2);
                    }
                }
            }
        }
        let is_local_min = |idx: usize| {
            let (i, j) = ((idx % nu) as i64, (idx / nu) as i64);
            let d = dist[idx];
            for (di, dj) in [(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)] {
                let (ii, jj) = (i + di, j + dj);
                if ii < 0 || jj < 0 || ii as usize >= nu || jj as usize >= nv {
                    continue;
                }
                let k = ii as usize + jj as usize * nu;
                if !self.collapsed[k] && dist[k] < d {
                    return false;
                }
            }
            true
        };
        let usable: Vec<usize> = visited.iter().copied().filter(|&i| !self.collapsed[i]).collect();
        let mut cands: Vec<(usize, f64)> =
            usable.iter().copied().filter(|&i| is_local_min(i)).map(|i| (i, dist[i])).collect();
        // The nearest usable samples start too: near a boundary the sampled distance may have no
        // local minimum in the basin of the true one. Only the first few are needed: selected
        // (by distance, then number: a total order, so the same ones), then sorted.
        let mut nearest = usable;
        let by_distance = |a: &usize, b: &usize| dist[*a].total_cmp(&dist[*b]).then(a.cmp(b));
        if nearest.len() > NEAREST_STARTS {
            nearest.select_nth_unstable_by(NEAREST_STARTS - 1, by_distance);
            nearest.truncate(NEAREST_STARTS);
        }
        nearest.sort_by(by_distance);
        cands.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        cands.truncate(MAX_STARTS);
        for &i in nearest.iter().take(NEAREST_STARTS) {
            if !cands.iter().any(|c| c.0 == i) {
                cands.push((i, dist[i]));
            }
        }
        cands.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        (best, cands)
    }

    /// Closest point of the surface to `x`.
    pub fn project(&self, x: &Point3) -> SurfaceProjection {
        let nu = self.us.len();
        if !x.coords.iter().all(|c| c.is_finite()) {
            let ((u, _), (v, _)) = self.surface.domain();
            return SurfaceProjection { u, v, point: self.points[0], distance: f64::NAN };
        }
        let ((best_idx, best_d2), starts) = self.starts(x);
        let mut result: Option<SurfaceProjection> = None;
        let mut ran: Vec<usize> = Vec::with_capacity(starts.len());
        for &(idx, d2) in &starts {
            // A start only matters when its sample could still beat the current result, and
            // when it is not a neighbour of a sample already started from (the same basin) —
            // unless a crease of the surface runs between them: across a knot line where the
            // surface is only C⁰, the neighbour's basin is another one.
            if let Some(r) = &result {
                if d2.sqrt() > 1.5 * r.distance + 1e-12 * self.size {
                    continue;
                }
            }
            let near = |o: &usize| {
                (o % nu).abs_diff(idx % nu) <= 1 && (o / nu).abs_diff(idx / nu) <= 1 && !self.crease_between(*o, idx)
            };
            if ran.iter().any(near) {
                continue;
            }
            ran.push(idx);
            let p = self.newton(x, self.us[idx % nu], self.vs[idx / nu]);
            if result.as_ref().is_none_or(|r| p.distance < r.distance) {
                result = Some(p);
            }
        }
        let sample_distance = best_d2.sqrt();
        match result {
            Some(r) if r.distance <= sample_distance => r,
            _ => {
                let (u, v) = (self.us[best_idx % nu], self.vs[best_idx / nu]);
                SurfaceProjection { u, v, point: self.points[best_idx], distance: sample_distance }
            }
        }
    }

    /// A crease (the normal turning by more than [`CREASE`] radians) on an interior knot line
    /// between samples a and b, or through either: the one-sided normals just before and after
    /// each such line, at the samples' mean other parameter. A degenerate normal (a pole) is no
    /// crease.
    fn crease_between(&self, a: usize, b: usize) -> bool {
        let nu = self.us.len();
        let (ua, ub, va, vb) = (self.us[a % nu], self.us[b % nu], self.vs[a / nu], self.vs[b / nu]);
        let turns = |p: (f64, f64), q: (f64, f64)| {
            let (dp, dq) = (self.surface.derivatives(p.0, p.1), self.surface.derivatives(q.0, q.1));
            let (np, nq) = (dp.su.cross(&dp.sv), dq.su.cross(&dq.sv));
            let scale = np.norm() * nq.norm();
            scale > 0.0 && (np.cross(&nq).norm() > CREASE * scale || np.dot(&nq) < 0.0)
        };
        // Just before and just after each interior knot line in [s, t] (1e-9 of the domain).
        let lines = |cuts: &[f64], s: f64, t: f64| -> Vec<(f64, f64)> {
            let (lo, hi, e) = (s.min(t), s.max(t), 1e-9 * (cuts[cuts.len() - 1] - cuts[0]));
            cuts[1..cuts.len() - 1].iter().filter(|&&c| c >= lo && c <= hi).map(|&c| (c - e, c + e)).collect()
        };
        let (mu, mv) = (0.5 * (ua + ub), 0.5 * (va + vb));
        lines(&self.cuts.0, ua, ub).into_iter().any(|(l, r)| turns((l, mv), (r, mv)))
            || lines(&self.cuts.1, va, vb).into_iter().any(|(l, r)| turns((mu, l), (mu, r)))
    }

    /// Projection of `x` starting Newton from a given parameter guess (for marching along a curve,
    /// where the previous foot point is the best start). Never worse than the guess itself.
    pub fn project_from(&self, x: &Point3, u: f64, v: f64) -> SurfaceProjection {
        self.newton(x, u, v)
    }

    /// Newton within one knot span at a time (the surface is smooth there; across a span boundary
    /// it may only be C⁰, as at the crease of a degree-1 patch): when the minimum of a span lies on
    /// a boundary shared with a neighbouring span (or on a seam), the search continues there while
    /// the distance decreases.
    fn newton(&self, x: &Point3, u: f64, v: f64) -> SurfaceProjection {
        let (cu, cv) = &self.cuts;
        // A start on a knot line belongs to the spans on both sides of it.
        let sides = |cuts: &[f64], t: f64| -> Vec<usize> {
            let i = span_of(cuts, t);
            if t <= cuts[i] && i > 0 {
                vec![i - 1, i]
            } else if t >= cuts[i + 1] && i + 2 < cuts.len() {
                vec![i, i + 1]
            } else {
                vec![i]
            }
        };
        let (mut iu, mut iv) = (span_of(cu, u), span_of(cv, v));
        let mut best: Option<SurfaceProjection> = None;
        for &su in &sides(cu, u) {
            for &sv in &sides(cv, v) {
                let p = self.newton_in_span(x, u, v, (cu[su], cu[su + 1]), (cv[sv], cv[sv + 1]));
                if best.is_none_or(|b| p.distance < b.distance) {
                    best = Some(p);
                    (iu, iv) = (su, sv);
                }
            }
        }
        let mut best = best.expect("a span holds the start");
        for _ in 0..16 {
            let step = |i: usize, t: f64, cuts: &[f64], periodic: bool| -> Option<(usize, f64)> {
                let last = cuts.len() - 2;
                // The span search stops a hair inside its span (see `newton_in_span`).
                let e = 1e-11 * (cuts[i + 1] - cuts[i]);
                if t <= cuts[i] + e {
                    if i > 0 {
                        Some((i - 1, t))
                    } else if periodic {
                        Some((last, cuts[last + 1]))
                    } else {
                        None
                    }
                } else if t >= cuts[i + 1] - e {
                    if i < last {
                        Some((i + 1, t))
                    } else if periodic {
                        Some((0, cuts[0]))
                    } else {
                        None
                    }
                } else {
                    None
                }
            };
            let nu = step(iu, best.u, cu, self.periodic.0);
            let nv = step(iv, best.v, cv, self.periodic.1);
            if nu.is_none() && nv.is_none() {
                break;
            }
            let (ju, su) = nu.unwrap_or((iu, best.u));
            let (jv, sv) = nv.unwrap_or((iv, best.v));
            let cand = self.newton_in_span(x, su, sv, (cu[ju], cu[ju + 1]), (cv[jv], cv[jv + 1]));
            if cand.distance < best.distance * (1.0 - 4.0 * f64::EPSILON) {
                best = cand;
                iu = ju;
                iv = jv;
            } else {
                break;
            }
        }
        best
    }

    /// Bounded, damped Newton iterations on f(u, v) = ½|S(u, v) − x|² inside the box
    /// [ub.0, ub.1] × [vb.0, vb.1], with an active set for the bounds.
    fn newton_in_span(&self, x: &Point3, u: f64, v: f64, ub: (f64, f64), vb: (f64, f64)) -> SurfaceProjection {
        let s = &*self.surface;
        let ((da, db), (dc, dd)) = s.domain();
        let (du, dv) = (db - da, dd - dc);
        // At an interior knot the derivatives belong to the span on its right; keep the search a
        // hair inside its own span so that it sees this span's derivatives (1e-12 of the span).
        let inside = |(lo, hi): (f64, f64), (a, b): (f64, f64)| {
            let e = 1e-12 * (hi - lo);
            (if lo > a { lo + e } else { lo }, if hi < b { hi - e } else { hi })
        };
        let ((u0, u1), (v0, v1)) = (inside(ub, (da, db)), inside(vb, (dc, dd)));
        let (mut u, mut v) = (u.clamp(u0, u1), v.clamp(v0, v1));
        let mut d = s.derivatives(u, v);
        let mut r = d.point - x;
        let mut f = r.norm_squared();
        // Gradient measured as the cosines between r and the tangents: the first-order condition
        // that stays meaningful when f itself no longer changes in floating point.
        let cosines = |r: &crate::Vector3, d: &super::SurfaceDerivatives| {
            let rn = r.norm().max(1e-300);
            (r.dot(&d.su).abs() / (rn * d.su.norm()).max(1e-300))
                .max(r.dot(&d.sv).abs() / (rn * d.sv.norm()).max(1e-300))
        };
        let mut c = cosines(&r, &d);
        for _ in 0..50 {
            if f.sqrt() < 1e-15 * self.size || c < 1e-14 {
                break;
            }
            let g = nalgebra::Vector2::new(r.dot(&d.su), r.dot(&d.sv));
            let jtj = nalgebra::Matrix2::new(d.su.dot(&d.su), d.su.dot(&d.sv), d.su.dot(&d.sv), d.sv.dot(&d.sv));
            let hess = jtj + nalgebra::Matrix2::new(r.dot(&d.suu), r.dot(&d.suv), r.dot(&d.suv), r.dot(&d.svv));
            // Full Newton where the Hessian is positive definite, damped Gauss–Newton elsewhere
            // (far from a concave side, or near a pole where S_u → 0).
            let h = if hess[(0, 0)] > 0.0 && hess.determinant() > 1e-14 * (jtj.trace().powi(2)) {
                hess
            } else {
                jtj + nalgebra::Matrix2::identity() * (1e-9 * jtj.trace() + 1e-300)
            };
            let Some(mut step) = h.lu().solve(&(-g)) else {
                break;
            };
            // Active set: a parameter on its bound whose step leaves the domain is held there and
            // the other one solved alone (the minimum lies on that side of the patch).
            let at_u = (u <= u0 && g.x > 0.0) || (u >= u1 && g.x < 0.0);
            let at_v = (v <= v0 && g.y > 0.0) || (v >= v1 && g.y < 0.0);
            match (at_u, at_v) {
                (true, true) => break,
                (true, false) => step = nalgebra::Vector2::new(0.0, -g.y / h[(1, 1)].max(1e-300)),
                (false, true) => step = nalgebra::Vector2::new(-g.x / h[(0, 0)].max(1e-300), 0.0),
                _ => {}
            }
            let mut lambda = 1.0;
            let mut accepted = false;
            for _ in 0..16 {
                let nu_ = (u + lambda * step.x).clamp(u0, u1);
                let nv_ = (v + lambda * step.y).clamp(v0, v1);
                let nd = s.derivatives(nu_, nv_);
                let nr = nd.point - x;
                let nf = nr.norm_squared();
                let nc = cosines(&nr, &nd);
                // Accept a decrease of f, or — where f is flat to round-off — a step that does not
                // raise f beyond round-off and improves the first-order condition.
                let flat = nf <= f * (1.0 + 8.0 * f64::EPSILON) && nc < c;
                if nf < f || flat {
                    let moved = (nu_ - u).abs() / du + (nv_ - v).abs() / dv;
                    u = nu_;
                    v = nv_;
                    d = nd;
                    r = nr;
                    f = nf;
                    c = nc;
                    accepted = moved > 1e-16;
                    break;
                }
                lambda *= 0.5;
            }
            if !accepted {
                break;
            }
        }
        SurfaceProjection { u, v, point: d.point, distance: f.sqrt() }
    }
}

impl Surface {
    /// Closest point to `x` (builds a [`SurfaceProjector`] each call: use one for many queries).
    pub fn closest_point(&self, x: &Point3) -> SurfaceProjection {
        SurfaceProjector::new(self).project(x)
    }
}

impl Curve {
    /// Closest point of the curve (over its range) to `x`: nearest of dense samples, then bounded
    /// Newton on ½|C(t) − x|²; never worse than the nearest sample.
    pub fn closest_point(&self, x: &Point3) -> CurveProjection {
        let ts = self.sample_parameters(8.max(2 * self.degree()));
        let (mut t, mut best) = (ts[0], f64::INFINITY);
        for &s in &ts {
            let d = (self.point(s) - x).norm_squared();
            if d < best {
                best = d;
                t = s;
            }
        }
        let (t0, t1) = self.range();
        self.newton_in(x, t, t0, t1)
    }

    /// Closest point to `x` over the parameter interval [lo, hi] by bounded Newton from `guess`
    /// (for a point known to lie near that part of the curve).
    pub fn closest_point_near(&self, x: &Point3, guess: f64, lo: f64, hi: f64) -> CurveProjection {
        let (t0, t1) = self.range();
        let (lo, hi) = (lo.max(t0), hi.min(t1));
        self.newton_in(x, guess.clamp(lo, hi), lo, hi)
    }

    fn newton_in(&self, x: &Point3, mut t: f64, t0: f64, t1: f64) -> CurveProjection {
        let (mut p, mut d1, mut d2) = self.derivatives(t);
        let mut f = (p - x).norm_squared();
        for _ in 0..40 {
            let r = p - x;
            let g = r.dot(&d1);
            let h = d1.dot(&d1) + r.dot(&d2);
            let h = if h > 0.0 { h } else { d1.dot(&d1) + 1e-300 };
            let step = -g / h;
            let mut lambda = 1.0;
            let mut moved = false;
            for _ in 0..12 {
                let nt = (t + lambda * step).clamp(t0, t1);
                let (np, n1, n2) = self.derivatives(nt);
                let nf = (np - x).norm_squared();
                if nf <= f {
                    moved = (nt - t).abs() > 1e-15 * (t1 - t0) && nf < f;
                    t = nt;
                    p = np;
                    d1 = n1;
                    d2 = n2;
                    f = nf;
                    break;
                }
                lambda *= 0.5;
            }
            if !moved {
                break;
            }
        }
        CurveProjection { t, point: p, distance: f.sqrt() }
    }
}
