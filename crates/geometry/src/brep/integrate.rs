//! Integrals over trimmed faces, by Green's theorem in parameter space.
//!
//! For a face whose domain D is bounded by loops (outer counter-clockwise, holes clockwise),
//!
//! ```text
//! ∬_D f(u, v) du dv = ∮_∂D F(u, v) dv,      F(u, v) = ∫_{u₀}^{u} f(s, v) ds
//! ```
//!
//! (Green: ∮ M dv = ∬ ∂M/∂u). The inner integral runs knot span by knot span with Gauss–Legendre
//! rules; the outer one follows each trimming curve with globally adaptive Gauss–Kronrod
//! quadrature (the piece of largest error bisected first, one tolerance for the whole boundary). With the integrand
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
    face_integrals(face, &Point3::origin()).area
}

/// A face's integrals over its trimmed domain D, from one pass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FaceIntegrals {
    /// ∬_D |S_u × S_v| du dv.
    pub area: f64,
    /// (1/3)∬_D (S − origin)·(S_u × S_v) du dv.
    pub volume: f64,
    /// ∬_D S_u × S_v du dv, D bounded by the loops in their own turn (outer counter-clockwise):
    /// the vector area along the surface's own normal.
    pub vector_area: Vector3,
}

/// The face's contribution to the enclosed volume of its shell, about `origin`:
/// (1/3) ∬ (S − origin)·n dA with n the outward normal (sign from `face.sense`). Summed over a
/// closed shell it is the enclosed volume, whatever the origin; an origin near the shell keeps
/// the terms as small as the shell (far from it they grow with the distance and their sum loses
/// the digits that the volume needs).
pub fn face_volume_term(face: &Face, origin: &Point3) -> f64 {
    let v = face_integrals(face, origin).volume;
    if face.sense {
        v
    } else {
        -v
    }
}

/// Area, volume term about `origin` and vector area of a face, in one pass.
///
/// The surface is moved to its own box's centre c first, so that its derivatives keep their
/// digits wherever it lies, and with the vector area N = ∬ n dA from the same pass
/// (1/3)∬ (S − origin)·n dA = (1/3)∬ (S − c)·n dA + (1/3)(c − origin)·N.
pub fn face_integrals(face: &Face, origin: &Point3) -> FaceIntegrals {
    let b = face.surface.bbox();
    let c = nalgebra::center(&b.min, &b.max);
    let local = face.surface.transformed(&nalgebra::Translation3::from(-c.coords).to_homogeneous());
    let r = integrate(&local, &face.loops, (b.max - b.min).norm(), &|p: &Point3, su: &Vector3, sv: &Vector3| {
        let n = su.cross(sv);
        [n.norm(), p.coords.dot(&n) / 3.0, n.x, n.y, n.z]
    });
    let vector_area = Vector3::new(r[2], r[3], r[4]);
    FaceIntegrals { area: r[0].abs(), volume: r[1] + (c - origin).dot(&vector_area) / 3.0, vector_area }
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
/// meet the tolerance): the refinement stops there with what it has, the error spread evenly by
/// the global queue. A hole of 100 segments across a cylinder's seam (the IGES tests) reaches
/// 4·10⁻¹³ with it; the shared files' faces need at most 205 k. About 0.6 s at worst.
const MAX_EVALUATIONS: u64 = 1 << 21;

/// Boundary pieces (spans of the trimming curves) one face is integrated over, and knot spans
/// one inner integral crosses: beyond these, every k-th break is kept. Real files stay below
/// (the shared files' faces have at most 708 pieces, the seam test's 1 605); a garbled curve
/// may claim tens of thousands of knots, and each piece costs a first estimate outside the
/// refinement's budget.
const MAX_PIECES: usize = 2048;
const MAX_INNER_SPANS: usize = 256;

/// Bisections of one boundary piece at most: below 2⁻³⁰ of its length a piece is not split
/// again (its integrand is not smooth there at any scale).
const MAX_DEPTH: u8 = 30;

/// Every k-th of `breaks` so that at most `max` are left.
fn thinned(breaks: Vec<f64>, max: usize) -> Vec<f64> {
    if breaks.len() <= max {
        return breaks;
    }
    let k = breaks.len().div_ceil(max);
    breaks.into_iter().step_by(k).collect()
}

/// The 15-point Kronrod nodes on [0, 1] (the positive half; x = 0 last) and weights, and the
/// weights of the 7-point Gauss rule on the odd-indexed nodes (Kronrod 1965; the values of
/// QUADPACK's QK15).
const KRONROD_X: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
const KRONROD_W: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_8,
];
const GAUSS7_W: [f64; 4] =
    [0.129_484_966_168_869_7, 0.279_705_391_489_276_7, 0.381_830_050_505_118_9, 0.417_959_183_673_469_4];

/// One interval of a boundary piece: its 15-point Kronrod value and error estimate.
struct Interval {
    curve: usize,
    a: f64,
    b: f64,
    depth: u8,
    value: Pair,
    error: Pair,
}

/// The Gauss–Kronrod 7–15 rule on [a, b]: the Kronrod value, and QUADPACK's error estimate
/// from its difference d to the Gauss value, e = r·min(1, (200 d / r)^1.5) with r = ∫|f − mean|
/// (the difference overstates the error of a smooth integrand by orders; the power brings it
/// near the true one, and a rough integrand keeps e ≈ d). A non-finite integrand, or an
/// interval bisected `MAX_DEPTH` times, reports no error: it is not refined.
fn kronrod(curve: usize, a: f64, b: f64, depth: u8, f: &mut dyn FnMut(usize, f64) -> Pair) -> Interval {
    let (h, c) = (0.5 * (b - a), 0.5 * (a + b));
    let mut values = [[0.0; K]; 15];
    for (i, x) in KRONROD_X.iter().enumerate() {
        values[i] = f(curve, c - h * x);
        if i < 7 {
            values[14 - i] = f(curve, c + h * x);
        }
    }
    let weight = |i: usize| KRONROD_W[i.min(14 - i)];
    let gauss = |i: usize| if i.min(14 - i) % 2 == 1 { GAUSS7_W[i.min(14 - i) / 2] } else { 0.0 };
    let mut value = [0.0; K];
    let mut error = [0.0; K];
    for k in 0..K {
        let (mut kv, mut gv) = (0.0, 0.0);
        for (i, v) in values.iter().enumerate() {
            kv += weight(i) * v[k];
            gv += gauss(i) * v[k];
        }
        let mean = 0.5 * kv;
        let asc: f64 = values.iter().enumerate().map(|(i, v)| weight(i) * (v[k] - mean).abs()).sum::<f64>() * h.abs();
        let d = ((kv - gv) * h).abs();
        value[k] = kv * h;
        let e = if asc > 0.0 { asc * (200.0 * d / asc).powf(1.5).min(1.0) } else { d };
        error[k] = if e.is_finite() && depth < MAX_DEPTH { e } else { 0.0 };
    }
    Interval { curve, a, b, depth, value, error }
}

/// Globally adaptive quadrature (QUADPACK's QAG with the 7–15 rule): the interval of largest
/// error, relative to each component's tolerance, is bisected until the estimates' sum is
/// within `tol` for every component, or the budget of [`MAX_EVALUATIONS`] is spent. One
/// tolerance for the whole boundary, spent where the error is: with a share of it per piece,
/// refined depth first, the seam test's faces took 2²⁴ evaluations to agree to 10⁻⁸; this way
/// 2²¹ give 4·10⁻¹³, and a budget that runs out leaves the error even, not the last pieces
/// unrefined.
fn adaptive_sum(
    mut intervals: Vec<Interval>,
    f: &mut dyn FnMut(usize, f64) -> Pair,
    tol: Pair,
    spent: &Cell<u64>,
) -> Pair {
    // The priority of an interval: its largest error relative to the component's tolerance.
    let weight = |e: &Pair| (0..K).map(|k| e[k] / tol[k]).fold(0.0, f64::max);
    let mut queue = std::collections::BinaryHeap::new();
    let mut total_error = [0.0; K];
    for (k, i) in intervals.iter().enumerate() {
        total_error = add(total_error, i.error);
        queue.push((Priority(weight(&i.error)), std::cmp::Reverse(k)));
    }
    let mut leaf = vec![true; intervals.len()];
    while (0..K).any(|k| total_error[k] > tol[k]) && spent.get() <= MAX_EVALUATIONS {
        let Some((Priority(w), std::cmp::Reverse(worst))) = queue.pop() else { break };
        if !(w > 0.0) {
            break;
        }
        let (curve, a, b, depth, error) = {
            let i = &intervals[worst];
            (i.curve, i.a, i.b, i.depth, i.error)
        };
        leaf[worst] = false;
        let m = 0.5 * (a + b);
        total_error = add(total_error, error.map(|e| -e));
        for (x0, x1) in [(a, m), (m, b)] {
            let child = kronrod(curve, x0, x1, depth + 1, f);
            total_error = add(total_error, child.error);
            queue.push((Priority(weight(&child.error)), std::cmp::Reverse(intervals.len())));
            intervals.push(child);
            leaf.push(true);
        }
    }
    intervals.iter().zip(&leaf).filter(|(_, &l)| l).fold([0.0; K], |s, (i, _)| add(s, i.value))
}

/// A total order on the error weights (finite by construction), for the queue.
#[derive(Clone, Copy, PartialEq)]
struct Priority(f64);

impl Eq for Priority {}

impl PartialOrd for Priority {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Priority {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// Parameters where a trimming curve crosses a knot line of the surface (of the neighbouring
/// periods too): the integrand is only piecewise smooth in (u, v), kinked there, and a boundary
/// piece cut at the kinks meets the tolerance with its first rule where one across them needs
/// many bisections. Found from sign changes between samples, then bisected to rounding.
fn crossings(s: &crate::Surface, c: &crate::nurbs::Curve) -> Vec<f64> {
    let ts = c.sample_parameters(8);
    let pts: Vec<Point3> = ts.iter().map(|&t| c.point(t)).collect();
    let b = c.bbox();
    let mut out = Vec::new();
    for (axis, along_u) in [(0usize, true), (1, false)] {
        for k in s.breaks_between(along_u, b.min[axis], b.max[axis]) {
            for (w, p) in ts.windows(2).zip(pts.windows(2)) {
                if (p[0][axis] - k) * (p[1][axis] - k) >= 0.0 {
                    continue;
                }
                let (mut lo, mut hi) = (w[0], w[1]);
                let below = p[0][axis] < k;
                for _ in 0..60 {
                    let m = 0.5 * (lo + hi);
                    if (c.point(m)[axis] < k) == below {
                        lo = m;
                    } else {
                        hi = m;
                    }
                }
                out.push(0.5 * (lo + hi));
            }
        }
    }
    out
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
        let line = s.iso_line(along_u, if along_u { v } else { u });
        let mut sum = [0.0; K];
        for w in cuts.windows(2) {
            let m = 0.5 * (w[0] + w[1]);
            for (x0, x1) in [(w[0], m), (m, w[1])] {
                sum = add(
                    sum,
                    gauss_pair(x0, x1, &mut |t| {
                        let (p, su, sv) = line.first_derivatives(t);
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
    let mut pieces: Vec<Interval> = Vec::new();
    let mut scale = [0.0f64; K];
    let curves: Vec<&crate::nurbs::Curve> =
        loops.iter().flat_map(|lp| lp.coedges.iter().map(|ce| &ce.pcurve)).chain(gaps.iter()).collect();
    let curve_count = curves.len().max(1);
    let mut f = |i: usize, t: f64| outer(curves[i], t);
    for (i, c) in curves.iter().enumerate() {
        let (t0, t1) = c.range();
        let mut breaks = c.breaks();
        breaks.extend(crossings(s, c));
        breaks.sort_by(f64::total_cmp);
        breaks.dedup();
        let mut cuts = vec![t0];
        cuts.extend(thinned(breaks, (MAX_PIECES / curve_count).max(1)));
        cuts.push(t1);
        for w in cuts.windows(2) {
            let piece = kronrod(i, w[0], w[1], 0, &mut f);
            for (s, v) in scale.iter_mut().zip(piece.value) {
                *s += v.abs();
            }
            pieces.push(piece);
        }
    }
    // Each component to its own scale, but the volume term (about the face's centre) at least
    // to area × size and the vector area at least to the area: those may cancel to nothing,
    // and rounding then sets their digits, not the quadrature.
    let floor = [0.0, scale[0] * size, scale[0], scale[0], scale[0]];
    let tol: Pair = std::array::from_fn(|k| 1e-12 * scale[k].max(floor[k]).max(1e-300));
    // The refinement's budget counts from here (the first estimates are bounded by the pieces).
    spent.set(0);
    adaptive_sum(pieces, &mut f, tol, &spent)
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

    /// ∫₋₁¹ √|t| dt = 4/3 over 3 000 pieces, the singular one in the middle: the global queue
    /// refines there alone, past the 14 levels a piece could take before, and meets the
    /// tolerance (the other components, polynomials, are exact on every piece at once).
    #[test]
    fn global_refinement_spends_where_the_error_is() {
        let n = 3000;
        let calls = Cell::new(0u64);
        let mut f = |_: usize, t: f64| -> Pair {
            calls.set(calls.get() + 1);
            [t.abs().sqrt(), 0.0, 1.0, t, t * t]
        };
        let pieces: Vec<Interval> = (0..n)
            .map(|i| {
                let (a, b) = (-1.0 + 2.0 * i as f64 / n as f64, -1.0 + 2.0 * (i + 1) as f64 / n as f64);
                kronrod(0, a, b, 0, &mut f)
            })
            .collect();
        assert_eq!(calls.get(), 3000 * 15);
        let tol = [1e-12; K];
        let spent = Cell::new(0u64);
        let r = adaptive_sum(pieces, &mut f, tol, &spent);
        assert!((r[0] - 4.0 / 3.0).abs() < 1e-12, "{}", r[0] - 4.0 / 3.0);
        assert!((r[2] - 2.0).abs() < 1e-13 && r[3].abs() < 1e-13 && (r[4] - 2.0 / 3.0).abs() < 1e-13, "{r:?}");
        // The first rule on every piece, then the singular pieces' refinement alone.
        assert!(calls.get() < 3000 * 15 + 2_000, "{} evaluations", calls.get());
    }

    /// The rule's error estimate: far below the Gauss–Kronrod difference on a smooth integrand
    /// (e^t on [0, 1], where both rules are exact to round-off), the difference itself where the
    /// integrand has a kink inside the interval.
    #[test]
    fn the_error_estimate_follows_the_integrands_smoothness() {
        let smooth = kronrod(0, 0.0, 1.0, 0, &mut |_, t| [t.exp(); K]);
        assert!((smooth.value[0] - (1f64.exp() - 1.0)).abs() < 1e-15);
        assert!(smooth.error[0] < 1e-15, "{:e}", smooth.error[0]);
        let kink = kronrod(0, 0.0, 1.0, 0, &mut |_, t| [(t - 0.3).abs(); K]);
        let exact = 0.5 * (0.09 + 0.49);
        let true_error = (kink.value[0] - exact).abs();
        assert!(kink.error[0] >= true_error && kink.error[0] > 1e-5, "{:e} vs {:e}", kink.error[0], true_error);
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
        // First rules: at most MAX_PIECES + 3 pieces × 15 points × one span's 16 points; then
        // the refinement's budget (and its last bisection).
        let bound = (MAX_PIECES as u64 + 3) * 15 * 16 + MAX_EVALUATIONS + 30 * 16;
        assert!(calls.get() <= bound, "{} evaluations", calls.get());
    }
}
