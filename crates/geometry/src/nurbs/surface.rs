//! Rational B-spline surfaces: evaluation, derivatives, fundamental forms, principal curvatures.

use curvo::prelude::{NurbsSurface3D, Transformable};
use nalgebra::{Matrix4, Point4};

use super::{breaks_inside, check_knots, NurbsError, MAX_CONTROL_POINTS};
use crate::{Aabb, Point3, Vector3};

/// A rational B-spline surface S(u, v) over its knot domain.
#[derive(Clone, Debug)]
pub struct Surface {
    nurbs: NurbsSurface3D<f64>,
    u_range: (f64, f64),
    v_range: (f64, f64),
    /// Whether the surface closes on itself across its u and v domain ends (a seam): there,
    /// parameters outside the domain are wrapped by the period, so that a trimming curve
    /// unwrapped across the seam evaluates on the surface.
    periodic: (bool, bool),
}

/// An iso-parameter line of a [`Surface`] ([`Surface::iso_line`]).
pub struct IsoLine<'s> {
    line: super::eval::IsoLine<'s>,
    surface: &'s Surface,
    along_u: bool,
}

impl IsoLine<'_> {
    /// S, S_u and S_v at parameter t along the line (wrapped as [`Surface::wrap`] does).
    pub fn first_derivatives(&self, t: f64) -> (Point3, Vector3, Vector3) {
        let t = if self.along_u { self.surface.wrap(t, 0.0).0 } else { self.surface.wrap(0.0, t).1 };
        let (p, along, across) = self.line.first_derivatives(t);
        let (su, sv) = if self.along_u { (along, across) } else { (across, along) };
        (Point3::from(p), su, sv)
    }
}

/// The point and its partial derivatives up to second order at (u, v).
#[derive(Clone, Copy, Debug)]
pub struct SurfaceDerivatives {
    /// S
    pub point: Point3,
    /// ∂S/∂u
    pub su: Vector3,
    /// ∂S/∂v
    pub sv: Vector3,
    /// ∂²S/∂u²
    pub suu: Vector3,
    /// ∂²S/∂u∂v
    pub suv: Vector3,
    /// ∂²S/∂v²
    pub svv: Vector3,
}

/// Coefficients of the first (E, F, G) and second (L, M, N) fundamental forms, with the unit
/// normal n = (S_u × S_v)/|S_u × S_v| they refer to.
#[derive(Clone, Copy, Debug)]
pub struct FundamentalForms {
    /// E = S_u·S_u
    pub e: f64,
    /// F = S_u·S_v
    pub f: f64,
    /// G = S_v·S_v
    pub g: f64,
    /// L = S_uu·n
    pub l: f64,
    /// M = S_uv·n
    pub m: f64,
    /// N = S_vv·n
    pub n: f64,
    /// Unit normal.
    pub normal: Vector3,
}

/// Principal curvatures κ₁ ≥ κ₂ (signed, with respect to the normal S_u × S_v) and their
/// directions in model space.
#[derive(Clone, Copy, Debug)]
pub struct PrincipalCurvatures {
    /// Larger principal curvature.
    pub k1: f64,
    /// Smaller principal curvature.
    pub k2: f64,
    /// Unit direction of κ₁.
    pub d1: Vector3,
    /// Unit direction of κ₂.
    pub d2: Vector3,
}

impl PrincipalCurvatures {
    /// The largest curvature magnitude max(|κ₁|, |κ₂|) (what eq. 7 of the paper uses).
    pub fn max_abs(&self) -> f64 {
        self.k1.abs().max(self.k2.abs())
    }
    /// Gaussian curvature K = κ₁κ₂.
    pub fn gaussian(&self) -> f64 {
        self.k1 * self.k2
    }
    /// Mean curvature H = (κ₁ + κ₂)/2.
    pub fn mean(&self) -> f64 {
        0.5 * (self.k1 + self.k2)
    }
}

impl Surface {
    /// A surface from raw data: degrees, knot vectors, weights and Euclidean control points in
    /// u-fastest order (point (i, j) at index i + j·n_u, as IGES entity 128 stores them).
    pub fn from_raw(
        degree: (usize, usize),
        knots: (Vec<f64>, Vec<f64>),
        count: (usize, usize),
        weights: &[f64],
        points: &[Point3],
    ) -> Result<Surface, NurbsError> {
        let (nu, nv) = count;
        if nu > MAX_CONTROL_POINTS || nv > MAX_CONTROL_POINTS || nu.saturating_mul(nv) > MAX_CONTROL_POINTS {
            return Err(NurbsError::ControlPointCount { expected: MAX_CONTROL_POINTS, got: nu.saturating_mul(nv) });
        }
        check_knots(degree.0, nu, &knots.0)?;
        check_knots(degree.1, nv, &knots.1)?;
        if points.len() != nu * nv || weights.len() != nu * nv {
            return Err(NurbsError::ControlPointCount { expected: nu * nv, got: points.len().min(weights.len()) });
        }
        let mut cps = vec![Vec::with_capacity(nv); nu];
        for j in 0..nv {
            for (i, row) in cps.iter_mut().enumerate() {
                let k = i + j * nu;
                let (p, w) = (points[k], weights[k]);
                if !(w > 0.0 && w.is_finite()) {
                    return Err(NurbsError::Weight { index: k, value: w });
                }
                if !p.coords.iter().all(|c| c.is_finite()) {
                    return Err(NurbsError::NotFinite(format!("control point {k}")));
                }
                let h = Point4::new(p.x * w, p.y * w, p.z * w, w);
                if !h.coords.iter().all(|c| c.is_finite()) {
                    return Err(NurbsError::NotFinite(format!("weighted control point {k}")));
                }
                row.push(h);
            }
        }
        Ok(Surface::from_nurbs(NurbsSurface3D::new(degree.0, degree.1, knots.0, knots.1, cps)))
    }

    /// The surface swept by `profile` turning `angle` radians about the line through `center`
    /// along `axis` (exact: rational quadratic around).
    pub fn revolve(profile: &super::Curve, center: &Point3, axis: &Vector3, angle: f64) -> Result<Surface, NurbsError> {
        NurbsSurface3D::try_revolve(profile.nurbs(), center, axis, angle)
            .map(Surface::from_nurbs)
            .map_err(|e| NurbsError::Construction(e.to_string()))
    }

    /// Wrap a curvo surface (whole knot domain).
    pub fn from_nurbs(nurbs: NurbsSurface3D<f64>) -> Surface {
        let (u_range, v_range) = nurbs.knots_domain();
        let mut s = Surface { nurbs, u_range, v_range, periodic: (false, false) };
        s.detect_periodicity();
        s
    }

    fn detect_periodicity(&mut self) {
        self.periodic = (false, false);
        let (gu, gv) = self.closure_gaps();
        let size = self.bbox().diagonal().max(1e-300);
        self.periodic = (gu <= 1e-9 * size, gv <= 1e-9 * size);
    }

    /// Whether the surface closes on itself in u and in v (a seam).
    pub fn periodic(&self) -> (bool, bool) {
        self.periodic
    }

    /// (u, v) with a periodic direction's parameter wrapped into the domain.
    pub fn wrap(&self, u: f64, v: f64) -> (f64, f64) {
        let w = |t: f64, (a, b): (f64, f64), on: bool| {
            if on && (t < a || t > b) {
                a + (t - a).rem_euclid(b - a)
            } else {
                t
            }
        };
        (w(u, self.u_range, self.periodic.0), w(v, self.v_range, self.periodic.1))
    }

    /// Knots strictly inside (lo, hi) along u (`along_u`) or v, including, on a periodic surface,
    /// the knots and domain ends of the neighbouring periods (where the parameter is unwrapped).
    pub fn breaks_between(&self, along_u: bool, lo: f64, hi: f64) -> Vec<f64> {
        let (range, knots, periodic) = if along_u {
            (self.u_range, self.nurbs.u_knots().as_slice(), self.periodic.0)
        } else {
            (self.v_range, self.nurbs.v_knots().as_slice(), self.periodic.1)
        };
        let mut base: Vec<f64> = knots.iter().copied().filter(|&k| k > range.0 && k < range.1).collect();
        base.dedup();
        if !periodic {
            return base.into_iter().filter(|&k| k > lo && k < hi).collect();
        }
        base.push(range.0);
        let p = range.1 - range.0;
        let (k0, k1) = (((lo - range.0) / p).floor() as i64 - 1, ((hi - range.0) / p).ceil() as i64 + 1);
        let mut out = Vec::new();
        for k in k0.max(-64)..=k1.min(64) {
            out.extend(base.iter().map(|b| b + k as f64 * p).filter(|&t| t > lo && t < hi));
        }
        out.sort_by(f64::total_cmp);
        out.dedup();
        out
    }

    /// The bilinear patch through four corners: S(0,0) = p00, S(1,0) = p10, S(0,1) = p01,
    /// S(1,1) = p11.
    pub fn bilinear(p00: Point3, p10: Point3, p01: Point3, p11: Point3) -> Surface {
        let k = vec![0., 0., 1., 1.];
        Surface::from_raw((1, 1), (k.clone(), k), (2, 2), &[1.0; 4], &[p00, p10, p01, p11])
            .expect("bilinear patch is valid")
    }

    /// The same surface used over the sub-domain [u0, u1] × [v0, v1] (clamped to the knot
    /// domain; an empty or invalid request keeps the knot domain).
    pub fn with_domain(mut self, u: (f64, f64), v: (f64, f64)) -> Surface {
        let ((a, b), (c, d)) = self.nurbs.knots_domain();
        let (u0, u1) = (u.0.max(a), u.1.min(b));
        let (v0, v1) = (v.0.max(c), v.1.min(d));
        if u0 < u1 && v0 < v1 {
            self.u_range = (u0, u1);
            self.v_range = (v0, v1);
            self.detect_periodicity();
        }
        self
    }

    /// The underlying curvo surface.
    pub fn nurbs(&self) -> &NurbsSurface3D<f64> {
        &self.nurbs
    }

    /// Degrees (u, v).
    pub fn degree(&self) -> (usize, usize) {
        (self.nurbs.u_degree(), self.nurbs.v_degree())
    }

    /// Control point counts (u, v).
    pub fn control_point_count(&self) -> (usize, usize) {
        let cp = self.nurbs.control_points();
        (cp.len(), cp.first().map_or(0, |r| r.len()))
    }

    /// True when some weight differs from the others.
    pub fn is_rational(&self) -> bool {
        let cp = self.nurbs.control_points();
        let w0 = cp[0][0].w;
        cp.iter().flatten().any(|p| (p.w - w0).abs() > 1e-14 * w0.abs())
    }

    /// Parameter domain ((u0, u1), (v0, v1)).
    pub fn domain(&self) -> ((f64, f64), (f64, f64)) {
        (self.u_range, self.v_range)
    }

    /// Distinct interior knots in u and in v.
    pub fn breaks(&self) -> (Vec<f64>, Vec<f64>) {
        (
            breaks_inside(self.nurbs.u_knots().as_slice(), self.u_range.0, self.u_range.1),
            breaks_inside(self.nurbs.v_knots().as_slice(), self.v_range.0, self.v_range.1),
        )
    }

    /// S(u, v); far outside the knots, where the weights' sum vanishes, every coordinate NaN
    /// (no point, and no panic).
    pub fn point(&self, u: f64, v: f64) -> Point3 {
        let (u, v) = self.wrap(u, v);
        super::eval::projected(&self.nurbs.point(u, v).coords)
    }

    /// S_u and S_v at (u, v) with the point.
    pub fn first_derivatives(&self, u: f64, v: f64) -> (Point3, Vector3, Vector3) {
        let d = self.eval(u, v, 1);
        (super::eval::as_point(&d[0]), d[1], d[2])
    }

    /// Point and all partial derivatives up to second order.
    pub fn derivatives(&self, u: f64, v: f64) -> SurfaceDerivatives {
        let d = self.eval(u, v, 2);
        SurfaceDerivatives { point: super::eval::as_point(&d[0]), su: d[1], sv: d[2], suu: d[3], suv: d[4], svv: d[5] }
    }

    /// The same derivatives from curvo (the reference the fast evaluation is tested against).
    pub fn derivatives_curvo(&self, u: f64, v: f64) -> SurfaceDerivatives {
        let d = self.nurbs.rational_derivatives(u, v, 2);
        SurfaceDerivatives {
            point: Point3::from(d[0][0]),
            su: d[1][0],
            sv: d[0][1],
            suu: d[2][0],
            suv: d[1][1],
            svv: d[0][2],
        }
    }

    /// The iso-parameter line at `fixed` of the other parameter, along u when `along_u`: the
    /// point and first derivatives at any parameter along it for one basis evaluation each.
    pub fn iso_line(&self, along_u: bool, fixed: f64) -> IsoLine<'_> {
        let (u, v) = if along_u { self.wrap(0.0, fixed) } else { self.wrap(fixed, 0.0) };
        let n = &self.nurbs;
        let line = super::eval::IsoLine::new(
            n.control_points(),
            n.u_knots().as_slice(),
            n.v_knots().as_slice(),
            n.u_degree(),
            n.v_degree(),
            along_u,
            if along_u { v } else { u },
        );
        IsoLine { line, surface: self, along_u }
    }

    fn eval(&self, u: f64, v: f64, order: usize) -> [Vector3; 6] {
        let (u, v) = self.wrap(u, v);
        let n = &self.nurbs;
        super::eval::surface_derivatives(
            n.control_points(),
            n.u_knots().as_slice(),
            n.v_knots().as_slice(),
            n.u_degree(),
            n.v_degree(),
            u,
            v,
            order,
        )
    }

    /// Unit normal (S_u × S_v)/|S_u × S_v|, or `None` where the parameterisation degenerates
    /// (a pole, a collapsed side).
    pub fn normal(&self, u: f64, v: f64) -> Option<Vector3> {
        let (_, su, sv) = self.first_derivatives(u, v);
        let n = su.cross(&sv);
        let scale = su.norm_squared() + sv.norm_squared();
        (n.norm() > 1e-12 * scale && scale > 0.0).then(|| n.normalize())
    }

    /// First and second fundamental forms at (u, v); `None` where the normal is undefined.
    pub fn fundamental_forms(&self, u: f64, v: f64) -> Option<FundamentalForms> {
        FundamentalForms::of(&self.derivatives(u, v))
    }

    /// Principal curvatures at (u, v) from the shape operator I⁻¹·II; `None` at a degenerate
    /// point of the parameterisation.
    pub fn principal_curvatures(&self, u: f64, v: f64) -> Option<PrincipalCurvatures> {
        let d = self.derivatives(u, v);
        let f = forms(&d)?;
        let det1 = f.e * f.g - f.f * f.f;
        // K = (LN − M²)/(EG − F²),  H = (EN − 2FM + GL) / 2(EG − F²)
        let k = (f.l * f.n - f.m * f.m) / det1;
        let h = (f.e * f.n - 2.0 * f.f * f.m + f.g * f.l) / (2.0 * det1);
        let disc = (h * h - k).max(0.0).sqrt();
        let (k1, k2) = (h + disc, h - disc);
        // Principal direction of κ: (L − κE) du + (M − κF) dv = 0 (or the second row when the
        // first vanishes); in model space S_u du + S_v dv.
        let dir = |kappa: f64| -> Vector3 {
            let (a, b) = (f.l - kappa * f.e, f.m - kappa * f.f);
            let (c, e) = (f.m - kappa * f.f, f.n - kappa * f.g);
            let (du, dv) = if a.abs() + b.abs() >= c.abs() + e.abs() { (-b, a) } else { (-e, c) };
            let t = d.su * du + d.sv * dv;
            if t.norm() > 0.0 {
                t.normalize()
            } else {
                d.su.normalize()
            }
        };
        let d1 = if disc > 1e-12 * h.abs().max(1e-300) { dir(k1) } else { d.su.normalize() };
        let d2 = f.normal.cross(&d1).normalize();
        Some(PrincipalCurvatures { k1, k2, d1, d2 })
    }

    /// Bounding box of the control net (holds the surface).
    pub fn bbox(&self) -> Aabb {
        let pts = self.nurbs.dehomogenized_control_points();
        Aabb::from_points(pts.iter().flatten())
    }

    /// True when every (homogeneous) control point is finite.
    pub fn is_finite(&self) -> bool {
        self.nurbs.control_points().iter().flatten().all(|p| p.coords.iter().all(|c| c.is_finite()))
    }

    /// The surface with every control point mapped by the affine map `m`.
    pub fn transformed(&self, m: &Matrix4<f64>) -> Surface {
        let mut s = self.clone();
        s.nurbs.transform(m);
        s
    }

    /// Largest distance between S(u₀, v) and S(u₁, v) over samples of v (and the same for v):
    /// `(gap_u, gap_v)`. A gap below the model tolerance means the surface closes on itself in that
    /// direction (a seam).
    pub fn closure_gaps(&self) -> (f64, f64) {
        let ((u0, u1), (v0, v1)) = self.domain();
        let n = 16;
        let mut gu: f64 = 0.0;
        let mut gv: f64 = 0.0;
        for k in 0..=n {
            let s = k as f64 / n as f64;
            let v = v0 + (v1 - v0) * s;
            let u = u0 + (u1 - u0) * s;
            gu = gu.max((self.point(u0, v) - self.point(u1, v)).norm());
            gv = gv.max((self.point(u, v0) - self.point(u, v1)).norm());
        }
        (gu, gv)
    }
}

impl FundamentalForms {
    /// The forms from derivatives already evaluated; `None` where the normal is undefined.
    pub fn of(d: &SurfaceDerivatives) -> Option<FundamentalForms> {
        forms(d)
    }
}

fn forms(d: &SurfaceDerivatives) -> Option<FundamentalForms> {
    let cross = d.su.cross(&d.sv);
    let scale = d.su.norm_squared() + d.sv.norm_squared();
    if cross.norm() <= 1e-10 * scale || cross.norm().is_nan() {
        return None;
    }
    let n = cross.normalize();
    Some(FundamentalForms {
        e: d.su.dot(&d.su),
        f: d.su.dot(&d.sv),
        g: d.sv.dot(&d.sv),
        l: d.suu.dot(&n),
        m: d.suv.dot(&n),
        n: d.svv.dot(&n),
        normal: n,
    })
}
