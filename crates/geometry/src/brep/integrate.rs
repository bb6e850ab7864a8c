//! Integrals over trimmed faces, by Green's theorem in parameter space.
//!
//! For a face whose domain D is bounded by loops (outer counter-clockwise, holes clockwise),
//!
//! ```text
//! ∬_D f(u, v) du dv = ∮_∂D F(u, v) dv,      F(u, v) = ∫_{u₀}^{u} f(s, v) ds
//! ```
//!
//! (Green: ∮ M dv = ∬ ∂M/∂u). The inner integral runs knot span by knot span with Gauss–Legendre
//! rules; the outer one follows each trimming curve with adaptive quadrature. With the integrand
//! |S_u × S_v| this is the face's area, exact up to quadrature error (≈1e-10 relative) for any trim.
//! When the u direction has more knot spans than v, the roles swap (∬ f = −∮ G du).
//! Area, enclosed-volume term and vector area come out of one pass, on the surface moved to its
//! own centre: a face far from the coordinates' origin keeps its derivatives' digits (their
//! control points' common offset cancels in every difference otherwise).

use std::cell::Cell;

use super::model::{Face, Loop};
use crate::quadrature::gauss8;
use crate::{Point3, Vector3};

/// Area of the trimmed face.
pub fn face_area(face: &Face) -> f64 {
    face_integrals(face, &Point3::origin()).0
}

/// The face's contribution to the enclosed volume of its shell, about `origin`:
/// (1/3) ∬ (S − origin)·n dA with n the outward normal (sign from `face.sense`). Summed over a
/// closed shell it is the enclosed volume, whatever the origin; an origin near the shell keeps
/// the terms as small as the shell (far from it they grow with the distance and their sum loses
/// the digits that the volume needs).
pub fn face_volume_term(face: &Face, origin: &Point3) -> f64 {
    let v = face_integrals(face, origin).1;
    if face.sense {
        v
    } else {
        -v
    }
}

/// (area, (1/3)∬ (S − origin)·(S_u × S_v) du dv) of a face, in one pass.
///
/// The surface is moved to its own box's centre c first, so that its derivatives keep their
/// digits wherever it lies, and with the vector area N = ∬ n dA from the same pass
/// (1/3)∬ (S − origin)·n dA = (1/3)∬ (S − c)·n dA + (1/3)(c − origin)·N.
pub fn face_integrals(face: &Face, origin: &Point3) -> (f64, f64) {
    let b = face.surface.bbox();
    let c = nalgebra::center(&b.min, &b.max);
    let local = face.surface.transformed(&nalgebra::Translation3::from(-c.coords).to_homogeneous());
    let r = integrate(&local, &face.loops, (b.max - b.min).norm(), &|p: &Point3, su: &Vector3, sv: &Vector3| {
        let n = su.cross(sv);
        [n.norm(), p.coords.dot(&n) / 3.0, n.x, n.y, n.z]
    });
    let vector_area = Vector3::new(r[2], r[3], r[4]);
    (r[0].abs(), r[1] + (c - origin).dot(&vector_area) / 3.0)
}

/// The integrands' components: area, volume term about the face's centre, vector area.
const K: usize = 5;
type Pair = [f64; K];
type Integrand<'a> = dyn Fn(&Point3, &Vector3, &Vector3) -> Pair + 'a;

fn add(a: Pair, b: Pair) -> Pair {
    std::array::from_fn(|k| a[k] + b[k])
}

/// 8-point Gauss–Legendre of a vector-valued function.
fn gauss_pair(a: f64, b: f64, f: &mut dyn FnMut(f64) -> Pair) -> Pair {
    let (x, w) = gauss8();
    let (h, c) = (0.5 * (b - a), 0.5 * (a + b));
    let mut s = [0.0; K];
    for (xi, wi) in x.iter().zip(w) {
        let v = f(c + h * xi);
        for k in 0..K {
            s[k] += wi * v[k];
        }
    }
    s.map(|v| v * h)
}

/// Surface evaluations one face's refinement may spend (a garbled face's integrand may never
/// meet the tolerance). The shared files' faces need up to 280 k; a hole of 100 segments across
/// a cylinder's seam (the IGES tests) 8.3 M. About 3 s at worst (a garbled fuzz input: 3.1 s),
/// the same bound as the 16 384 bisections it replaces.
const MAX_EVALUATIONS: u64 = 1 << 24;

/// Boundary pieces (spans of the trimming curves) one face is integrated over, and knot spans
/// one inner integral crosses: beyond these, every k-th break is kept (the shared files' faces
/// have at most 708 pieces; a garbled curve may claim tens of thousands of knots).
const MAX_PIECES: usize = 1024;
const MAX_INNER_SPANS: usize = 256;

/// Every k-th of `breaks` so that at most `max` are left.
fn thinned(breaks: Vec<f64>, max: usize) -> Vec<f64> {
    if breaks.len() <= max {
        return breaks;
    }
    let k = breaks.len().div_ceil(max);
    breaks.into_iter().step_by(k).collect()
}

/// Adaptive bisection until both components agree between levels within `tol`, at most
/// `depth` levels deep and until `spent` reaches [`MAX_EVALUATIONS`].
fn adaptive_pair(
    a: f64,
    b: f64,
    whole: Pair,
    f: &mut dyn FnMut(f64) -> Pair,
    tol: Pair,
    depth: u32,
    spent: &Cell<u64>,
) -> Pair {
    let m = 0.5 * (a + b);
    let left = gauss_pair(a, m, f);
    let right = gauss_pair(m, b, f);
    let both = add(left, right);
    let converged = (0..K).all(|k| (both[k] - whole[k]).abs() <= tol[k]);
    // A non-finite integrand cannot converge: stop refining (the face is reported by its area).
    if depth == 0 || spent.get() > MAX_EVALUATIONS || converged || !both.iter().all(|v| v.is_finite()) {
        return both;
    }
    let half = tol.map(|t| 0.5 * t);
    add(adaptive_pair(a, m, left, f, half, depth - 1, spent), adaptive_pair(m, b, right, f, half, depth - 1, spent))
}

/// The integrals of `f` over the trimmed domain; `size` is the face's extent (it scales the
/// tolerances of the components that may cancel to nothing: the volume term and the vector
/// area are asked to area × size and area).
fn integrate(s: &crate::Surface, loops: &[Loop], size: f64, f: &Integrand) -> Pair {
    let ((u0, _), (v0, _)) = s.domain();
    let (bu, bv) = s.breaks();
    let along_u = bu.len() <= bv.len();
    let spent = Cell::new(0u64);
    // Inner integral F (along u) or G (along v), span by span, two 8-point rules per span.
    let inner = |u: f64, v: f64| -> Pair {
        let (a, b) = if along_u { (u0, u) } else { (v0, v) };
        let (lo, hi) = (a.min(b), a.max(b));
        let mut cuts = vec![lo];
        // Knots (of the neighbouring periods too, where a loop is unwrapped across a seam).
        cuts.extend(thinned(s.breaks_between(along_u, lo, hi), MAX_INNER_SPANS));
        cuts.push(hi);
        spent.set(spent.get() + 16 * (cuts.len() as u64 - 1));
        let mut sum = [0.0; K];
        for w in cuts.windows(2) {
            let m = 0.5 * (w[0] + w[1]);
            for (x0, x1) in [(w[0], m), (m, w[1])] {
                sum = add(
                    sum,
                    gauss_pair(x0, x1, &mut |t| {
                        let (uu, vv) = if along_u { (t, v) } else { (u, t) };
                        let (p, su, sv) = s.first_derivatives(uu, vv);
                        f(&p, &su, &sv)
                    }),
                );
            }
        }
        if b < a {
            sum.map(|v| -v)
        } else {
            sum
        }
    };
    let outer = |c: &crate::nurbs::Curve, t: f64| -> Pair {
        let (p, d, _) = c.derivatives(t);
        let g = inner(p.x, p.y);
        let w = if along_u { d.y } else { -d.x };
        g.map(|v| v * w)
    };
    // Pieces of the boundary between knots of the trimming curves, with a first estimate each;
    // the tolerance is relative to the whole face (a piece along an iso-line contributes nothing
    // and must not drive the refinement).
    // Loops from files are closed only to their tolerance: the straight segment across each gap
    // between consecutive curves is part of the boundary too (without it, Green's theorem loses
    // gap × F, which is not small where F is large).
    let mut gaps: Vec<crate::nurbs::Curve> = Vec::new();
    for lp in loops {
        let n = lp.coedges.len();
        for k in 0..n {
            let end = lp.coedges[k].pcurve.ends().1;
            let next = lp.coedges[(k + 1) % n].pcurve.ends().0;
            if end != next {
                gaps.push(crate::nurbs::Curve::line(end, next));
            }
        }
    }
    let mut pieces: Vec<(&crate::nurbs::Curve, f64, f64, Pair)> = Vec::new();
    let mut scale = [0.0f64; K];
    let curves: Vec<&crate::nurbs::Curve> =
        loops.iter().flat_map(|lp| lp.coedges.iter().map(|ce| &ce.pcurve)).chain(gaps.iter()).collect();
    let curve_count = curves.len().max(1);
    for c in curves {
        let (t0, t1) = c.range();
        let mut cuts = vec![t0];
        cuts.extend(thinned(c.breaks(), (MAX_PIECES / curve_count).max(1)));
        cuts.push(t1);
        for w in cuts.windows(2) {
            let est = gauss_pair(w[0], w[1], &mut |t| outer(c, t));
            for k in 0..K {
                scale[k] += est[k].abs();
            }
            pieces.push((c, w[0], w[1], est));
        }
    }
    // The error budget is shared among the pieces.
    let share = 1e-12 / pieces.len().max(1) as f64;
    // Each component to its own scale, but the volume term (about the face's centre) at least
    // to area × size and the vector area at least to the area: those may cancel to nothing,
    // and rounding then sets their digits, not the quadrature.
    let floor = [0.0, scale[0] * size, scale[0], scale[0], scale[0]];
    let tol: Pair = std::array::from_fn(|k| share * scale[k].max(floor[k]).max(1e-300));
    let mut total = [0.0; K];
    spent.set(0);
    for (c, a, b, est) in pieces {
        total = add(total, adaptive_pair(a, b, est, &mut |t| outer(c, t), tol, 14, &spent));
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::brep::model::{Coedge, EdgeId};
    use crate::nurbs::Curve;
    use crate::Surface;

    #[test]
    fn thinned_keeps_at_most_max_breaks_from_the_first() {
        let b: Vec<f64> = (0..10_000).map(|k| k as f64).collect();
        let t = thinned(b.clone(), 1024);
        assert!(t.len() <= 1024 && t.len() > 512, "{}", t.len());
        assert_eq!(t[0], 0.0);
        assert!(t.windows(2).all(|w| w[1] - w[0] == 10.0));
        assert_eq!(thinned(b[..100].to_vec(), 1024).len(), 100);
    }

    /// The unit square of a plane, its bottom side a polyline of 20 000 segments (a trimming
    /// curve claiming as many knot spans, as a garbled file may): the area stays 1 and the
    /// integrand is evaluated a bounded number of times (the fuzz input that took 7 s made
    /// 15 364 boundary pieces).
    #[test]
    fn a_trimming_curve_of_many_spans_costs_a_bounded_work() {
        let s = Surface::bilinear(
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
            Point3::new(1.0, 1.0, 0.0),
        );
        let n = 20_000;
        let bottom: Vec<Point3> = (0..=n).map(|k| Point3::new(k as f64 / n as f64, 0.0, 0.0)).collect();
        let c = |a: (f64, f64), b: (f64, f64)| Curve::line(Point3::new(a.0, a.1, 0.0), Point3::new(b.0, b.1, 0.0));
        let pcurves = [
            Curve::polyline(&bottom).unwrap(),
            c((1.0, 0.0), (1.0, 1.0)),
            c((1.0, 1.0), (0.0, 1.0)),
            c((0.0, 1.0), (0.0, 0.0)),
        ];
        assert!(pcurves[0].breaks().len() >= n - 1);
        let coedges = pcurves.into_iter().map(|pcurve| Coedge { edge: EdgeId(0), same_sense: true, pcurve }).collect();
        let loops = [Loop { coedges }];
        let calls = Cell::new(0u64);
        let r = integrate(&s, &loops, 1.0, &|_p: &Point3, su: &Vector3, sv: &Vector3| {
            calls.set(calls.get() + 1);
            let n = su.cross(sv);
            [n.norm(), 0.0, n.x, n.y, n.z]
        });
        assert!((r[0] - 1.0).abs() < 1e-9, "area {}", r[0]);
        // First estimates: at most MAX_PIECES + 3 pieces × 8 points × one span's 16 points;
        // then the refinement's budget.
        let bound = (MAX_PIECES as u64 + 3) * 8 * 16 + MAX_EVALUATIONS + 64 * 16;
        assert!(calls.get() <= bound, "{} evaluations", calls.get());
    }
}
