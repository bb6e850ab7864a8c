//! Rational B-spline curves in model space (and in parameter space, with z = 0).

use curvo::prelude::{NurbsCurve3D, Transformable};
use nalgebra::{Matrix4, Point4};

use super::{breaks_inside, check_knots, NurbsError, MAX_CONTROL_POINTS};
use crate::quadrature::integrate_adaptive;
use crate::{Aabb, Point3, Vector3};

/// A rational B-spline curve restricted to the parameter range `[t0, t1]` (a sub-range of its
/// knot domain, as IGES entity 126 allows).
#[derive(Clone, Debug)]
pub struct Curve {
    nurbs: NurbsCurve3D<f64>,
    t0: f64,
    t1: f64,
}

impl Curve {
    /// A curve from raw B-spline data: `degree`, `knots` (length n + degree + 1), `weights` and
    /// Euclidean control `points` (n each), used over `range` (default: the knot domain). Every
    /// condition of a valid NURBS is checked; nothing here panics on bad data.
    pub fn from_raw(
        degree: usize,
        knots: Vec<f64>,
        weights: &[f64],
        points: &[Point3],
        range: Option<(f64, f64)>,
    ) -> Result<Curve, NurbsError> {
        let n = points.len();
        if n > MAX_CONTROL_POINTS {
            return Err(NurbsError::ControlPointCount { expected: MAX_CONTROL_POINTS, got: n });
        }
        check_knots(degree, n, &knots)?;
        if weights.len() != n {
            return Err(NurbsError::ControlPointCount { expected: n, got: weights.len() });
        }
        let mut cps = Vec::with_capacity(n);
        for (i, (p, &w)) in points.iter().zip(weights).enumerate() {
            if !(w > 0.0 && w.is_finite()) {
                return Err(NurbsError::Weight { index: i, value: w });
            }
            if !p.coords.iter().all(|c| c.is_finite()) {
                return Err(NurbsError::NotFinite(format!("control point {i}")));
            }
            let h = Point4::new(p.x * w, p.y * w, p.z * w, w);
            if !h.coords.iter().all(|c| c.is_finite()) {
                return Err(NurbsError::NotFinite(format!("weighted control point {i}")));
            }
            cps.push(h);
        }
        let (d0, d1) = (knots[degree], knots[n]);
        let (t0, t1) = range.unwrap_or((d0, d1));
        let slack = 1e-9 * (d1 - d0).abs().max(1.0);
        if !(t0.is_finite() && t1.is_finite()) || t0 >= t1 || t0 < d0 - slack || t1 > d1 + slack {
            return Err(NurbsError::Range(t0, t1, d0, d1));
        }
        let nurbs = NurbsCurve3D::new_unchecked(degree, cps, curvo::prelude::KnotVector::new(knots));
        Ok(Curve { nurbs, t0: t0.max(d0), t1: t1.min(d1) })
    }

    /// A curve over its whole knot domain.
    pub fn from_nurbs(nurbs: NurbsCurve3D<f64>) -> Curve {
        let (t0, t1) = nurbs.knots_domain();
        Curve { nurbs, t0, t1 }
    }

    /// The straight segment from `a` to `b`, parameter 0 → 1.
    pub fn line(a: Point3, b: Point3) -> Curve {
        Curve::from_raw(1, vec![0., 0., 1., 1.], &[1., 1.], &[a, b], None).expect("a segment is a valid NURBS")
    }

    /// A polyline through `points` (degree 1, chord-length parameter normalised to [0, 1]).
    pub fn polyline(points: &[Point3]) -> Result<Curve, NurbsError> {
        let n = points.len();
        let mut s = vec![0.0; n];
        for i in 1..n {
            s[i] = s[i - 1] + (points[i] - points[i - 1]).norm();
        }
        let total = s[n.max(1) - 1];
        if n < 2 || total <= 0.0 {
            return Err(NurbsError::EmptyDomain);
        }
        let mut knots = vec![0.0];
        knots.extend(s.iter().map(|v| v / total));
        knots.push(1.0);
        Curve::from_raw(1, knots, &vec![1.0; n], points, None)
    }

    /// The circular arc of `radius` about `center` in the plane spanned by the orthonormal
    /// `x_axis`, `y_axis`, from angle `a0` to `a1` (radians, counter-clockwise about x × y);
    /// exact (rational quadratic).
    pub fn arc(
        center: Point3,
        x_axis: Vector3,
        y_axis: Vector3,
        radius: f64,
        a0: f64,
        a1: f64,
    ) -> Result<Curve, NurbsError> {
        NurbsCurve3D::try_arc(&center, &x_axis, &y_axis, radius, a0, a1)
            .map(Curve::from_nurbs)
            .map_err(|e| NurbsError::Construction(e.to_string()))
    }

    /// Interpolating cubic (or lower, for few points) B-spline through `points`.
    pub fn interpolate(points: &[Point3]) -> Result<Curve, NurbsError> {
        use curvo::prelude::Interpolation;
        // Repeated points would give a zero chord-length step (and NaN knots).
        let pts = distinct(points);
        let degree = 3.min(pts.len().saturating_sub(1)).max(1);
        if pts.len() < 2 {
            return Err(NurbsError::TooFewControlPoints { degree, count: pts.len() });
        }
        if pts.len() == 2 {
            return Ok(Curve::line(pts[0], pts[1]));
        }
        // Global interpolation solves a dense system: beyond a few hundred points, go local.
        if pts.len() > 256 {
            return Curve::hermite(&pts);
        }
        NurbsCurve3D::interpolate(&pts, degree)
            .map(Curve::from_nurbs)
            .map_err(|e| NurbsError::Construction(e.to_string()))
    }

    /// A C¹ piecewise-cubic through `points` (Hermite segments with Bessel tangents, written as a
    /// B-spline of Bézier pieces: triple interior knots), chord-length parameterised on [0, 1]: node k sits at
    /// s_k = (Σ_{i≤k} |p_i − p_{i−1}|) / total. Local and O(n) — unlike global interpolation,
    /// which solves a dense system — and exact for straight lines.
    pub fn hermite(points: &[Point3]) -> Result<Curve, NurbsError> {
        let pts = distinct(points);
        let n = pts.len();
        if n < 2 {
            return Err(NurbsError::TooFewControlPoints { degree: 3, count: n });
        }
        if n == 2 {
            return Ok(Curve::line(pts[0], pts[1]));
        }
        let mut s = vec![0.0; n];
        for k in 1..n {
            s[k] = s[k - 1] + (pts[k] - pts[k - 1]).norm();
        }
        let total = s[n - 1];
        s.iter_mut().for_each(|v| *v /= total);
        let h: Vec<f64> = (0..n - 1).map(|k| s[k + 1] - s[k]).collect();
        let slope: Vec<Vector3> = (0..n - 1).map(|k| (pts[k + 1] - pts[k]) / h[k]).collect();
        // Bessel tangents inside; at the ends, those of the parabola through three nodes.
        let mut tan = vec![Vector3::zeros(); n];
        for k in 1..n - 1 {
            tan[k] = (slope[k - 1] * h[k] + slope[k] * h[k - 1]) / (h[k - 1] + h[k]);
        }
        tan[0] = slope[0] * 2.0 - tan[1];
        tan[n - 1] = slope[n - 2] * 2.0 - tan[n - 2];
        Curve::hermite_with_tangents(&s, &pts, &tan)
    }

    /// The C¹ piecewise-cubic with the given nodes `points[k]` at parameters `params[k]`
    /// (increasing) and derivatives `tangents[k]` there (cubic Hermite pieces written as a
    /// B-spline of Bézier pieces). With exact tangents it is fourth-order accurate.
    pub fn hermite_with_tangents(params: &[f64], points: &[Point3], tangents: &[Vector3]) -> Result<Curve, NurbsError> {
        let n = params.len();
        if n < 2 || points.len() != n || tangents.len() != n {
            return Err(NurbsError::TooFewControlPoints { degree: 3, count: n.min(points.len()).min(tangents.len()) });
        }
        if let Some(i) = (1..n).find(|&i| !(params[i] > params[i - 1])) {
            return Err(NurbsError::KnotsDecrease { index: i });
        }
        let mut cps = vec![points[0]];
        let mut knots = vec![params[0]; 4];
        for k in 0..n - 1 {
            let h = params[k + 1] - params[k];
            cps.push(points[k] + tangents[k] * (h / 3.0));
            cps.push(points[k + 1] - tangents[k + 1] * (h / 3.0));
            cps.push(points[k + 1]);
            if k + 1 < n - 1 {
                knots.extend([params[k + 1]; 3]);
            }
        }
        knots.extend([params[n - 1]; 4]);
        let w = vec![1.0; cps.len()];
        Curve::from_raw(3, knots, &w, &cps, None)
    }

    /// The underlying curvo curve (whole knot domain).
    pub fn nurbs(&self) -> &NurbsCurve3D<f64> {
        &self.nurbs
    }

    /// Polynomial degree.
    pub fn degree(&self) -> usize {
        self.nurbs.degree()
    }

    /// Parameter range in use.
    pub fn range(&self) -> (f64, f64) {
        (self.t0, self.t1)
    }

    /// Same curve, used over a sub-range `[a, b]` of its current range.
    pub fn restricted(&self, a: f64, b: f64) -> Curve {
        Curve { nurbs: self.nurbs.clone(), t0: a.max(self.t0), t1: b.min(self.t1) }
    }

    /// Knots strictly inside the range (where the curve may lose smoothness).
    pub fn breaks(&self) -> Vec<f64> {
        breaks_inside(self.nurbs.knots().as_slice(), self.t0, self.t1)
    }

    /// Point at parameter `t`.
    pub fn point(&self, t: f64) -> Point3 {
        self.nurbs.point_at(t)
    }

    /// Point, first and second derivatives at `t`.
    pub fn derivatives(&self, t: f64) -> (Point3, Vector3, Vector3) {
        let d = self.nurbs.rational_derivatives(t, 2);
        (Point3::from(d[0]), d[1], d[2])
    }

    /// First derivative at `t`.
    pub fn tangent(&self, t: f64) -> Vector3 {
        self.nurbs.rational_derivatives(t, 1)[1]
    }

    /// Start and end points of the range.
    pub fn ends(&self) -> (Point3, Point3) {
        (self.point(self.t0), self.point(self.t1))
    }

    /// Arc length between parameters `a` and `b` (adaptive Gauss–Legendre per knot span,
    /// relative accuracy ~1e-12).
    pub fn length_between(&self, a: f64, b: f64) -> f64 {
        let (lo, hi) = (a.min(b), a.max(b));
        let mut cuts = vec![lo];
        cuts.extend(breaks_inside(self.nurbs.knots().as_slice(), lo, hi));
        cuts.push(hi);
        let mut total = 0.0;
        for w in cuts.windows(2) {
            let chord = (self.point(w[1]) - self.point(w[0])).norm();
            let tol = 1e-13 * chord.max(1e-300);
            total += integrate_adaptive(w[0], w[1], &mut |t| self.tangent(t).norm(), tol, 24);
        }
        total
    }

    /// Arc length of the whole range.
    pub fn length(&self) -> f64 {
        self.length_between(self.t0, self.t1)
    }

    /// `n + 1` points at equal parameter steps over the range.
    pub fn sample(&self, n: usize) -> Vec<(f64, Point3)> {
        let n = n.max(1);
        (0..=n)
            .map(|i| {
                let t = self.t0 + (self.t1 - self.t0) * i as f64 / n as f64;
                (t, self.point(t))
            })
            .collect()
    }

    /// Parameters that sample the curve densely enough to follow it: `per_span` points in every
    /// knot span of the range, plus the ends.
    pub fn sample_parameters(&self, per_span: usize) -> Vec<f64> {
        let mut cuts = vec![self.t0];
        cuts.extend(self.breaks());
        cuts.push(self.t1);
        let per = per_span.max(1);
        let mut out = Vec::with_capacity(cuts.len() * per);
        for w in cuts.windows(2) {
            for k in 0..per {
                out.push(w[0] + (w[1] - w[0]) * k as f64 / per as f64);
            }
        }
        out.push(self.t1);
        out
    }

    /// The same point set traversed backwards: C'(t) = C(t₀ + t₁ − t) over the mirrored range.
    pub fn reversed(&self) -> Curve {
        let knots = self.nurbs.knots().as_slice();
        let (a, b) = (knots[0], knots[knots.len() - 1]);
        let rk: Vec<f64> = knots.iter().rev().map(|k| a + b - k).collect();
        let mut cps = self.nurbs.control_points().clone();
        cps.reverse();
        let nurbs = NurbsCurve3D::new_unchecked(self.degree(), cps, curvo::prelude::KnotVector::new(rk));
        Curve { nurbs, t0: a + b - self.t1, t1: a + b - self.t0 }
    }

    /// Bounding box of the control polygon (holds the curve: convex hull property).
    pub fn bbox(&self) -> Aabb {
        let pts: Vec<Point3> = self.nurbs.dehomogenized_control_points();
        Aabb::from_points(&pts)
    }

    /// True when every (homogeneous) control point is finite.
    pub fn is_finite(&self) -> bool {
        self.nurbs.control_points().iter().all(|p| p.coords.iter().all(|c| c.is_finite()))
    }

    /// The curve with every control point mapped by the affine map `m` (4 × 4, last row 0 0 0 1).
    pub fn transformed(&self, m: &Matrix4<f64>) -> Curve {
        let mut c = self.clone();
        c.nurbs.transform(m);
        c
    }
}

/// `points` without consecutive repeats.
fn distinct(points: &[Point3]) -> Vec<Point3> {
    let mut pts: Vec<Point3> = Vec::with_capacity(points.len());
    for p in points {
        if pts.last().is_none_or(|q: &Point3| (p - q).norm() > 0.0) {
            pts.push(*p);
        }
    }
    pts
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn arc_length_of_a_quarter_circle() {
        let c = Curve::arc(Point3::origin(), Vector3::x(), Vector3::y(), 2.0, 0.0, PI / 2.0).unwrap();
        assert!((c.length() - PI).abs() < 1e-10, "{}", c.length());
        let (a, b) = c.ends();
        assert!((a - Point3::new(2., 0., 0.)).norm() < 1e-12);
        assert!((b - Point3::new(0., 2., 0.)).norm() < 1e-12);
    }

    #[test]
    fn raw_curve_refuses_bad_data() {
        let p = [Point3::origin(), Point3::new(1., 0., 0.)];
        assert!(matches!(
            Curve::from_raw(1, vec![0., 0., 1., 1.], &[1., 0.], &p, None),
            Err(NurbsError::Weight { .. })
        ));
        assert!(matches!(
            Curve::from_raw(1, vec![0., 0., 1., 1.], &[1., 1.], &p, Some((0.5, 2.0))),
            Err(NurbsError::Range(..))
        ));
        assert!(Curve::from_raw(1, vec![0., 0., 1., 1.], &[1., 1.], &p, Some((0.25, 0.75))).is_ok());
    }

    #[test]
    fn hermite_passes_through_its_nodes_at_chord_parameters() {
        let pts: Vec<Point3> = (0..=12)
            .map(|k| {
                let a = k as f64 * 0.25;
                Point3::new(a.cos(), a.sin(), 0.1 * a)
            })
            .collect();
        let c = Curve::hermite(&pts).unwrap();
        let mut s = 0.0;
        let total: f64 = pts.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
        for k in 0..pts.len() {
            if k > 0 {
                s += (pts[k] - pts[k - 1]).norm();
            }
            assert!((c.point(s / total) - pts[k]).norm() < 1e-12);
        }
        // A helix of radius 1 sampled every h = 0.25 rad: the cubic stays within h³/64 of it.
        for (_, p) in c.sample(500) {
            let r = (p.x * p.x + p.y * p.y).sqrt();
            assert!((r - 1.0).abs() < 0.25f64.powi(3) / 64.0, "{r}");
        }
        let line = Curve::hermite(&[Point3::origin(), Point3::new(1., 0., 0.), Point3::new(3., 0., 0.)]).unwrap();
        assert!((line.point(0.5) - Point3::new(1.5, 0., 0.)).norm() < 1e-12);
    }

    #[test]
    fn reversal_swaps_the_ends() {
        let c = Curve::arc(Point3::origin(), Vector3::x(), Vector3::y(), 1.0, 0.0, 2.0).unwrap().restricted(0.1, 0.7);
        let r = c.reversed();
        let (a, b) = c.ends();
        let (ra, rb) = r.ends();
        assert!((a - rb).norm() < 1e-12 && (b - ra).norm() < 1e-12);
        assert!((c.length() - r.length()).abs() < 1e-12);
    }

    #[test]
    fn restricted_range_line_length() {
        let c = Curve::line(Point3::origin(), Point3::new(3., 4., 0.));
        assert!((c.length() - 5.0).abs() < 1e-12);
        assert!((c.restricted(0.2, 0.6).length() - 2.0).abs() < 1e-12);
    }
}
