//! STEP geometry as exact NURBS: points, directions and placements, the curves of edges (LINE,
//! CIRCLE, ELLIPSE, B_SPLINE_CURVE_WITH_KNOTS and its rational complex form, TRIMMED_CURVE,
//! POLYLINE, SURFACE_CURVE / SEAM_CURVE) and the surfaces of faces (PLANE, CYLINDRICAL_,
//! CONICAL_, SPHERICAL_, TOROIDAL_SURFACE, SURFACE_OF_REVOLUTION, SURFACE_OF_LINEAR_EXTRUSION,
//! B_SPLINE_SURFACE_WITH_KNOTS and its rational form, RECTANGULAR_TRIMMED_SURFACE).
//!
//! STEP's analytic surfaces are unbounded (a cylinder is infinite, a sphere has no seam of ours),
//! so each is made as a NURBS patch covering the face that uses it: its angular range is the
//! complement of the largest angular gap between the face's boundary points (a face is never in
//! the gap its own boundary leaves open), its axial range their extent, both with a margin of
//! [`MARGIN`]. The trimming curves are then found by projection onto that patch.

use std::f64::consts::PI;

use super::part21::{Instance, Value};
use super::{Reader, StepError};
use crate::nurbs::{Curve, Surface};
use crate::{Point3, Vector3};

/// The largest coordinate magnitude read (in the file's length unit), as the case file's
/// lengths: beyond it a model's patches and distances would overflow.
pub const MAX_COORDINATE: f64 = 1e12;

/// The margin by which an analytic surface's patch exceeds its face, as a fraction of the
/// face's extent in each parameter.
pub const MARGIN: f64 = 0.02;

/// A right-handed frame: origin, x, y and z axes (orthonormal).
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    /// Origin.
    pub o: Point3,
    /// Reference direction.
    pub x: Vector3,
    /// z × x.
    pub y: Vector3,
    /// Axis.
    pub z: Vector3,
}

impl Frame {
    /// The frame's angle of `p` about its axis, in (−π, π].
    pub fn angle(&self, p: &Point3) -> f64 {
        let d = p - self.o;
        d.dot(&self.y).atan2(d.dot(&self.x))
    }

    /// The unit radial direction at angle `a`.
    pub fn radial(&self, a: f64) -> Vector3 {
        self.x * a.cos() + self.y * a.sin()
    }
}

/// The orientation of a face's boundary samples: the loops' tangents at them (the face on
/// their left, seen from the face's normal) and whether the face's normal is the surface's
/// (ADVANCED_FACE same_sense).
#[derive(Clone, Copy)]
pub struct Sense<'s> {
    /// The loop's direction at each boundary sample.
    pub tangents: &'s [Vector3],
    /// The face's normal is the surface's.
    pub same_sense: bool,
}

/// A face's orientation with the surface's normal as a function of the point.
type Orientation<'s> = (Sense<'s>, &'s dyn Fn(&Point3) -> Vector3);

/// A face's surface, as the mapping hands it on.
pub enum FaceSurface {
    /// A plane: its frame (the loops are planar curves).
    Plane(Frame),
    /// Any other surface, made as a NURBS patch.
    Nurbs(Surface),
}

impl Reader<'_> {
    /// CARTESIAN_POINT: 3 coordinates (a 2-D point gets z = 0), in the file's length unit.
    pub fn point(&self, id: u64) -> Result<Point3, StepError> {
        let (inst, c) = self.triple(id, "CARTESIAN_POINT", "coordinates")?;
        if c.iter().any(|x| !(x.abs() <= MAX_COORDINATE)) {
            return Err(self.fail(inst, format!("a coordinate beyond ±{MAX_COORDINATE:e} (or not finite)")));
        }
        Ok(Point3::from(c))
    }

    /// DIRECTION, normalised.
    pub fn direction(&self, id: u64) -> Result<Vector3, StepError> {
        let (inst, v) = self.triple(id, "DIRECTION", "direction ratios")?;
        let n = v.norm();
        if !(n > 0.0 && n.is_finite()) {
            return Err(self.fail(inst, "a direction of zero length"));
        }
        Ok(v / n)
    }

    /// The 1 to 3 numbers of a CARTESIAN_POINT or DIRECTION (`name`), missing ones 0.
    fn triple(&self, id: u64, name: &str, what: &str) -> Result<(&Instance, Vector3), StepError> {
        let inst = self.get(id)?;
        let r = self.record(inst, name)?;
        let c = self.reals(inst, self.param(inst, r, 1)?, what)?;
        if c.is_empty() || c.len() > 3 {
            return Err(self.fail(inst, format!("{name} has {} {what}; 1 to 3 are read", c.len())));
        }
        Ok((inst, Vector3::new(c[0], c.get(1).copied().unwrap_or(0.0), c.get(2).copied().unwrap_or(0.0))))
    }

    fn optional_direction(&self, v: &Value) -> Result<Option<Vector3>, StepError> {
        match v {
            Value::Unset => Ok(None),
            Value::Ref(id) => self.direction(*id).map(Some),
            _ => Ok(None),
        }
    }

    /// AXIS2_PLACEMENT_3D (or _2D, in its plane) as a frame. A missing axis is z; a missing or
    /// parallel reference direction is x, or y where the axis is along x (ISO 10303-42's
    /// `first_proj_axis`, with its degenerate −x case given y as well).
    pub fn frame(&self, id: u64) -> Result<Frame, StepError> {
        let inst = self.get(id)?;
        let (o, z, x) = if let Some(r) = inst.record("AXIS2_PLACEMENT_3D") {
            let o = self.point(self.reference(inst, self.param(inst, r, 1)?, "location")?)?;
            let z = self.optional_direction(self.param(inst, r, 2)?)?.unwrap_or(Vector3::z());
            (o, z, self.optional_direction(self.param(inst, r, 3)?)?)
        } else if let Some(r) = inst.record("AXIS2_PLACEMENT_2D") {
            let o = self.point(self.reference(inst, self.param(inst, r, 1)?, "location")?)?;
            (o, Vector3::z(), self.optional_direction(self.param(inst, r, 2)?)?)
        } else if let Some(r) = inst.record("AXIS1_PLACEMENT") {
            let o = self.point(self.reference(inst, self.param(inst, r, 1)?, "location")?)?;
            (o, self.optional_direction(self.param(inst, r, 2)?)?.unwrap_or(Vector3::z()), None)
        } else {
            return Err(self.fail(inst, format!("{} is not a placement (AXIS2_PLACEMENT_3D)", inst.type_name())));
        };
        let along_x = z.x.abs() > 1.0 - 1e-12;
        let mut x = x.unwrap_or(if along_x { Vector3::y() } else { Vector3::x() });
        x -= z * z.dot(&x);
        if x.norm() < 1e-12 {
            x = if along_x { Vector3::y() } else { Vector3::x() };
            x -= z * z.dot(&x);
        }
        let x = x.normalize();
        Ok(Frame { o, x, y: z.cross(&x), z })
    }

    /// The model-space curve of an edge geometry, over its whole natural range (a LINE from its
    /// point one unit of its vector on; a circle or ellipse once round from its x axis).
    pub fn curve(&self, id: u64, depth: usize) -> Result<Curve, StepError> {
        let inst = self.get(id)?;
        if depth > super::MAX_DEPTH {
            return Err(self.fail(inst, format!("curves nested deeper than {} (a reference cycle?)", super::MAX_DEPTH)));
        }
        let name = inst.records[0].name.as_str();
        let c = match name {
            "LINE" => {
                let r = &inst.records[0];
                let p = self.point(self.reference(inst, self.param(inst, r, 1)?, "point")?)?;
                let v = self.get(self.reference(inst, self.param(inst, r, 2)?, "direction vector")?)?;
                let vr = self.record(v, "VECTOR")?;
                let d = self.direction(self.reference(v, self.param(v, vr, 1)?, "orientation")?)?;
                let m = self.real(v, self.param(v, vr, 2)?, "magnitude")?;
                Curve::line(p, p + d * if m > 0.0 { m } else { 1.0 })
            }
            "CIRCLE" => {
                let r = &inst.records[0];
                let f = self.frame(self.reference(inst, self.param(inst, r, 1)?, "position")?)?;
                let radius = self.positive_length(inst, self.param(inst, r, 2)?, "radius")?;
                Curve::arc(f.o, f.x, f.y, radius, 0.0, 2.0 * PI).map_err(|e| self.fail(inst, e.to_string()))?
            }
            "ELLIPSE" => {
                let r = &inst.records[0];
                let f = self.frame(self.reference(inst, self.param(inst, r, 1)?, "position")?)?;
                let a = self.positive_length(inst, self.param(inst, r, 2)?, "semi_axis_1")?;
                let b = self.positive_length(inst, self.param(inst, r, 3)?, "semi_axis_2")?;
                conic_arc(&f, a, b, 0.0, 2.0 * PI).map_err(|e| self.fail(inst, e.to_string()))?
            }
            "POLYLINE" => {
                let r = &inst.records[0];
                let ids = self.references(inst, self.param(inst, r, 1)?, "points")?;
                let pts = ids.iter().map(|&p| self.point(p)).collect::<Result<Vec<_>, _>>()?;
                Curve::polyline(&pts).map_err(|e| self.fail(inst, e.to_string()))?
            }
            "SURFACE_CURVE" | "SEAM_CURVE" | "INTERSECTION_CURVE" => {
                let r = &inst.records[0];
                self.curve(self.reference(inst, self.param(inst, r, 1)?, "curve_3d")?, depth + 1)?
            }
            "TRIMMED_CURVE" => {
                // The edge's vertices bound it: the basis curve is enough.
                let r = &inst.records[0];
                self.curve(self.reference(inst, self.param(inst, r, 1)?, "basis_curve")?, depth + 1)?
            }
            "B_SPLINE_CURVE_WITH_KNOTS" => self.bspline_curve(inst)?,
            _ if inst.record("B_SPLINE_CURVE").is_some() => self.bspline_curve(inst)?,
            _ => {
                return Err(self.fail(
                    inst,
                    format!("the curve {} is not read (LINE, CIRCLE, ELLIPSE, POLYLINE, B_SPLINE_CURVE_WITH_KNOTS, TRIMMED_CURVE, SURFACE_CURVE and SEAM_CURVE are)", inst.type_name()),
                ))
            }
        };
        if !c.is_finite() {
            return Err(self.fail(inst, "the curve is not finite"));
        }
        Ok(c)
    }

    /// The piece of a CIRCLE or ELLIPSE `inst` from `from` to `to` along its parameter
    /// (counter-clockwise about its axis), once round when the two are one point; `None` for
    /// other curves. A conic's piece may cross the curve's own start, which a restriction of the
    /// curve to a parameter interval could not give.
    pub fn conic_piece(&self, inst: &Instance, from: &Point3, to: &Point3) -> Result<Option<Curve>, StepError> {
        let r = &inst.records[0];
        let (f, a, b) = match r.name.as_str() {
            "CIRCLE" => {
                let f = self.frame(self.reference(inst, self.param(inst, r, 1)?, "position")?)?;
                let radius = self.positive_length(inst, self.param(inst, r, 2)?, "radius")?;
                (f, radius, radius)
            }
            "ELLIPSE" => {
                let f = self.frame(self.reference(inst, self.param(inst, r, 1)?, "position")?)?;
                let a = self.positive_length(inst, self.param(inst, r, 2)?, "semi_axis_1")?;
                (f, a, self.positive_length(inst, self.param(inst, r, 3)?, "semi_axis_2")?)
            }
            _ => return Ok(None),
        };
        let angle = |p: &Point3| {
            let d = p - f.o;
            (d.dot(&f.y) / b).atan2(d.dot(&f.x) / a)
        };
        let t0 = angle(from);
        let mut t1 = angle(to);
        while t1 <= t0 + 1e-12 {
            t1 += 2.0 * PI;
        }
        conic_arc(&f, a, b, t0, t1).map(Some).map_err(|e| self.fail(inst, e.to_string()))
    }

    /// B_SPLINE_CURVE_WITH_KNOTS, simple, or complex with B_SPLINE_CURVE and
    /// RATIONAL_B_SPLINE_CURVE.
    fn bspline_curve(&self, inst: &Instance) -> Result<Curve, StepError> {
        let (degree, points, mults, knots, weights) = if let Some(b) = inst.record("B_SPLINE_CURVE") {
            let k = self.record(inst, "B_SPLINE_CURVE_WITH_KNOTS")?;
            let w = inst.record("RATIONAL_B_SPLINE_CURVE").map(|w| self.param(inst, w, 0)).transpose()?;
            (self.param(inst, b, 0)?, self.param(inst, b, 1)?, self.param(inst, k, 0)?, self.param(inst, k, 1)?, w)
        } else {
            let r = &inst.records[0];
            (self.param(inst, r, 1)?, self.param(inst, r, 2)?, self.param(inst, r, 6)?, self.param(inst, r, 7)?, None)
        };
        let degree = self.count(inst, degree, "degree", 1, crate::nurbs::MAX_DEGREE)?;
        let ids = self.references(inst, points, "control points")?;
        let knots = self.knot_vector(inst, mults, knots, degree, ids.len())?;
        let pts = ids.iter().map(|&p| self.point(p)).collect::<Result<Vec<_>, _>>()?;
        let w = match weights {
            Some(w) => Some(self.reals(inst, w, "weights")?),
            None => None,
        };
        if w.as_ref().is_some_and(|w| w.len() != pts.len()) {
            return Err(self.fail(inst, "the weights do not match the control points"));
        }
        Curve::from_raw(degree, knots, w.as_deref().unwrap_or(&vec![1.0; pts.len()]), &pts, None)
            .map_err(|e| self.fail(inst, e.to_string()))
    }

    /// A knot vector from distinct knots and their multiplicities, checked to hold
    /// `count + degree + 1` knots before it is made.
    fn knot_vector(
        &self,
        inst: &Instance,
        mults: &Value,
        knots: &Value,
        degree: usize,
        count: usize,
    ) -> Result<Vec<f64>, StepError> {
        let m = self.reals(inst, mults, "knot multiplicities")?;
        let k = self.reals(inst, knots, "knots")?;
        if m.len() != k.len() {
            return Err(self.fail(inst, format!("{} knot multiplicities for {} knots", m.len(), k.len())));
        }
        let want = count + degree + 1;
        let mut total = 0.0;
        for &x in &m {
            if !(x >= 1.0 && x.fract() == 0.0) {
                return Err(self.fail(inst, format!("a knot multiplicity of {x}")));
            }
            total += x;
        }
        if total != want as f64 {
            return Err(self.fail(
                inst,
                format!("the multiplicities sum to {total}, but {count} control points of degree {degree} need {want} knots"),
            ));
        }
        Ok(m.iter().zip(&k).flat_map(|(&n, &x)| std::iter::repeat_n(x, n as usize)).collect())
    }

    /// B_SPLINE_SURFACE_WITH_KNOTS, simple, or complex with B_SPLINE_SURFACE and
    /// RATIONAL_B_SPLINE_SURFACE.
    fn bspline_surface(&self, inst: &Instance) -> Result<Surface, StepError> {
        let (du, dv, points, mu, mv, ku, kv, weights) = if let Some(b) = inst.record("B_SPLINE_SURFACE") {
            let k = self.record(inst, "B_SPLINE_SURFACE_WITH_KNOTS")?;
            let w = inst.record("RATIONAL_B_SPLINE_SURFACE").map(|w| self.param(inst, w, 0)).transpose()?;
            let p = |r, i| self.param(inst, r, i);
            (p(b, 0)?, p(b, 1)?, p(b, 2)?, p(k, 0)?, p(k, 1)?, p(k, 2)?, p(k, 3)?, w)
        } else {
            let r = &inst.records[0];
            let p = |i| self.param(inst, r, i);
            (p(1)?, p(2)?, p(3)?, p(8)?, p(9)?, p(10)?, p(11)?, None)
        };
        let du = self.count(inst, du, "u_degree", 1, crate::nurbs::MAX_DEGREE)?;
        let dv = self.count(inst, dv, "v_degree", 1, crate::nurbs::MAX_DEGREE)?;
        let Value::List(rows) = points else {
            return Err(self.fail(inst, "the control points are not a list of lists"));
        };
        let nu = rows.len();
        let grid =
            rows.iter().map(|row| self.references(inst, row, "control points")).collect::<Result<Vec<_>, _>>()?;
        let nv = grid.first().map_or(0, Vec::len);
        if grid.iter().any(|r| r.len() != nv) || nu < 2 || nv < 2 {
            return Err(self.fail(inst, "the control points are not a rectangular grid of at least 2 × 2"));
        }
        if nu.saturating_mul(nv) > crate::nurbs::MAX_CONTROL_POINTS {
            return Err(self.fail(inst, format!("{nu} × {nv} control points, more than the limit")));
        }
        let knots_u = self.knot_vector(inst, mu, ku, du, nu)?;
        let knots_v = self.knot_vector(inst, mv, kv, dv, nv)?;
        // STEP lists the points row by row in u; `from_raw` takes them u fastest.
        let mut pts = Vec::with_capacity(nu * nv);
        for j in 0..nv {
            for row in &grid {
                pts.push(self.point(row[j])?);
            }
        }
        let mut w = vec![1.0; nu * nv];
        if let Some(wv) = weights {
            let Value::List(wrows) = wv else { return Err(self.fail(inst, "the weights are not a list of lists")) };
            let wgrid = wrows.iter().map(|r| self.reals(inst, r, "weights")).collect::<Result<Vec<_>, _>>()?;
            if wgrid.len() != nu || wgrid.iter().any(|r| r.len() != nv) {
                return Err(self.fail(inst, "the weights do not match the control points"));
            }
            for j in 0..nv {
                for (i, row) in wgrid.iter().enumerate() {
                    w[i + j * nu] = row[j];
                }
            }
        }
        Surface::from_raw((du, dv), (knots_u, knots_v), (nu, nv), &w, &pts).map_err(|e| self.fail(inst, e.to_string()))
    }

    /// The surface `id` as a face's surface, made to cover the points `boundary` of its face.
    pub fn face_surface(
        &self,
        id: u64,
        boundary: &[Point3],
        sense: Option<Sense>,
        depth: usize,
    ) -> Result<FaceSurface, StepError> {
        let inst = self.get(id)?;
        if depth > super::MAX_DEPTH {
            return Err(self.fail(inst, "surfaces nested too deep (a reference cycle?)"));
        }
        let r = &inst.records[0];
        let frame = |k: usize| -> Result<Frame, StepError> {
            self.frame(self.reference(inst, self.param(inst, r, k)?, "position")?)
        };
        let fail = |e: crate::nurbs::NurbsError| self.fail(inst, e.to_string());
        let s = match r.name.as_str() {
            "PLANE" => return Ok(FaceSurface::Plane(frame(1)?)),
            "CYLINDRICAL_SURFACE" => {
                let f = frame(1)?;
                let radius = self.positive_length(inst, self.param(inst, r, 2)?, "radius")?;
                let normal = |p: &Point3| {
                    let d = p - f.o;
                    d - f.z * d.dot(&f.z)
                };
                revolved(&f, boundary, oriented(sense, &normal), |a, (h0, h1)| {
                    Ok(Curve::line(f.o + f.radial(a) * radius + f.z * h0, f.o + f.radial(a) * radius + f.z * h1))
                })
                .map_err(fail)?
            }
            "CONICAL_SURFACE" => {
                let f = frame(1)?;
                let radius = self.length(inst, self.param(inst, r, 2)?, "radius")?;
                let half = self.real(inst, self.param(inst, r, 3)?, "semi_angle")? * self.angle_scale;
                if !(half.abs() > 0.0 && half.abs() < 0.5 * PI) {
                    return Err(self.fail(inst, format!("a semi-angle of {half} radians")));
                }
                let at = |a: f64, h: f64| f.o + f.radial(a) * (radius + h * half.tan()) + f.z * h;
                // σ_u × σ_v of STEP's cone: away from the axis, tilted back by the semi-angle.
                let normal = |p: &Point3| {
                    let d = p - f.o;
                    let radial = d - f.z * d.dot(&f.z);
                    radial.normalize() * half.cos() - f.z * half.sin()
                };
                // The patch stops at the apex (h = −R/tan α): past it the generatrix would sweep
                // the other nappe, where |S_u × S_v| has a kink the face integrals do not see.
                let apex = -radius / half.tan();
                let nappe = |(h0, h1): (f64, f64)| {
                    if 0.5 * (h0 + h1) >= apex {
                        (h0.max(apex), h1)
                    } else {
                        (h0, h1.min(apex))
                    }
                };
                revolved(&f, boundary, oriented(sense, &normal), |a, h| {
                    let (h0, h1) = nappe(h);
                    Ok(Curve::line(at(a, h0), at(a, h1)))
                })
                .map_err(fail)?
            }
            "SPHERICAL_SURFACE" => {
                let f = frame(1)?;
                let radius = self.positive_length(inst, self.param(inst, r, 2)?, "radius")?;
                let normal = |p: &Point3| p - f.o;
                revolved(&f, boundary, oriented(sense, &normal), |a, _| {
                    Curve::arc(f.o, f.radial(a), f.z, radius, -0.5 * PI, 0.5 * PI)
                })
                .map_err(fail)?
            }
            "TOROIDAL_SURFACE" => {
                let f = frame(1)?;
                let major = self.positive_length(inst, self.param(inst, r, 2)?, "major_radius")?;
                let minor = self.positive_length(inst, self.param(inst, r, 3)?, "minor_radius")?;
                // The tube's angle φ of each boundary point, in the meridian plane through it.
                let phis: Vec<f64> = boundary
                    .iter()
                    .map(|p| {
                        let d = p - f.o;
                        let h = d.dot(&f.z);
                        let rho = (d - f.z * h).norm();
                        h.atan2(rho - major)
                    })
                    .collect();
                let (p0, p1) = angular_range(&phis, None);
                let normal = |p: &Point3| {
                    let d = p - f.o;
                    let radial = d - f.z * d.dot(&f.z);
                    p - (f.o + radial.normalize() * major)
                };
                revolved(&f, boundary, oriented(sense, &normal), |a, _| Curve::arc(f.o + f.radial(a) * major, f.radial(a), f.z, minor, p0, p1))
                    .map_err(fail)?
            }
            "SURFACE_OF_REVOLUTION" => {
                let profile = self.curve(self.reference(inst, self.param(inst, r, 1)?, "swept_curve")?, depth + 1)?;
                let f = frame(2)?;
                let start = f.angle(&profile.point(0.5 * (profile.range().0 + profile.range().1)));
                revolved(&f, boundary, None, |a, _| {
                    let rot = nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(f.z), a - start);
                    let m = nalgebra::Translation3::from(f.o.coords)
                        * rot
                        * nalgebra::Translation3::from(-f.o.coords);
                    Ok(profile.transformed(&m.to_homogeneous()))
                })
                .map_err(fail)?
            }
            "SURFACE_OF_LINEAR_EXTRUSION" => {
                let swept = self.curve(self.reference(inst, self.param(inst, r, 1)?, "swept_curve")?, depth + 1)?;
                let v = self.get(self.reference(inst, self.param(inst, r, 2)?, "extrusion_axis")?)?;
                let vr = self.record(v, "VECTOR")?;
                let d = self.direction(self.reference(v, self.param(v, vr, 1)?, "orientation")?)?;
                extruded(&swept, &d, boundary).map_err(fail)?
            }
            "RECTANGULAR_TRIMMED_SURFACE" => {
                // The face's loops bound it: the basis surface is enough.
                let basis = self.reference(inst, self.param(inst, r, 1)?, "basis_surface")?;
                // One parameter against the basis's turns the normal round.
                let usense = self.boolean(inst, self.param(inst, r, 6)?, "usense")?;
                let vsense = self.boolean(inst, self.param(inst, r, 7)?, "vsense")?;
                let sense = sense.map(|s| Sense { same_sense: s.same_sense == (usense == vsense), ..s });
                return self.face_surface(basis, boundary, sense, depth + 1);
            }
            "B_SPLINE_SURFACE_WITH_KNOTS" => self.bspline_surface(inst)?,
            _ if inst.record("B_SPLINE_SURFACE").is_some() => self.bspline_surface(inst)?,
            _ => {
                return Err(self.fail(
                    inst,
                    format!(
                        "the surface {} is not read (PLANE, CYLINDRICAL_, CONICAL_, SPHERICAL_, TOROIDAL_SURFACE, SURFACE_OF_REVOLUTION, SURFACE_OF_LINEAR_EXTRUSION, B_SPLINE_SURFACE_WITH_KNOTS and RECTANGULAR_TRIMMED_SURFACE are)",
                        inst.type_name()
                    ),
                ))
            }
        };
        if !s.is_finite() {
            return Err(self.fail(inst, "the surface is not finite"));
        }
        Ok(FaceSurface::Nurbs(s))
    }
}

/// The arc of the ellipse of semi-axes `a` (along the frame's x) and `b` (along y) from
/// parameter angle `t0` to `t1`: the unit circle's exact arc under the affine map.
fn conic_arc(f: &Frame, a: f64, b: f64, t0: f64, t1: f64) -> Result<Curve, crate::nurbs::NurbsError> {
    let unit = Curve::arc(Point3::origin(), Vector3::x(), Vector3::y(), 1.0, t0, t1)?;
    let (x, y) = (f.x * a, f.y * b);
    #[rustfmt::skip]
    let m = nalgebra::Matrix4::new(
        x.x, y.x, f.z.x, f.o.x,
        x.y, y.y, f.z.y, f.o.y,
        x.z, y.z, f.z.z, f.o.z,
        0.0, 0.0, 0.0, 1.0,
    );
    Ok(unit.transformed(&m))
}

/// The angular range covering `angles` (radians): the complement of the largest gap between
/// them on the circle, widened by [`MARGIN`] of its span on each side (at most once round).
/// With `sides` (for each angle, the component along increasing angle of the unit direction
/// into the face there), the gap is the largest one the face turns away from at both ends —
/// the boundary of a face may leave gaps the face covers (a hemisphere bounded by a meridian
/// circle leaves two equal ones, a sphere less a slice its largest) —, and the largest gap
/// when none is.
/// Returns (start, end) with end > start.
pub fn angular_range(angles: &[f64], sides: Option<&[f64]>) -> (f64, f64) {
    let mut a: Vec<(f64, f64)> =
        angles.iter().enumerate().map(|(i, x)| (x.rem_euclid(2.0 * PI), sides.map_or(0.0, |s| s[i]))).collect();
    if a.is_empty() {
        return (0.0, 2.0 * PI);
    }
    a.sort_by(|x, y| x.0.total_cmp(&y.0));
    let n = a.len();
    // Gap k runs from a[k] to a[k + 1] (the last one round to a[0] + 2π).
    let gap_of = |k: usize| if k + 1 < n { a[k + 1].0 - a[k].0 } else { a[0].0 + 2.0 * PI - a[n - 1].0 };
    // How clearly the face turns away from gap k: into decreasing angles at its start, into
    // increasing ones at its end, summed over the samples at those angles (a meridian's).
    let window = 1e-9;
    let away = |k: usize| {
        let (start, end) = (a[k].0, a[(k + 1) % n].0);
        let near = |x: f64, y: f64| {
            let d = (x - y).rem_euclid(2.0 * PI);
            d.min(2.0 * PI - d) <= window
        };
        a.iter().filter(|s| near(s.0, start)).map(|s| -s.1).sum::<f64>()
            + a.iter().filter(|s| near(s.0, end)).map(|s| s.1).sum::<f64>()
    };
    let mut best: Option<(bool, f64, usize)> = None;
    // The wrap-around gap first: of equal gaps, the first found is kept.
    for k in std::iter::once(n - 1).chain(0..n - 1) {
        let g = gap_of(k);
        if g <= window {
            continue;
        }
        let key = (sides.is_some() && away(k) > 0.5, g, k);
        if best.is_none_or(|b| (key.0, key.1) > (b.0, b.1)) {
            best = Some(key);
        }
    }
    let Some((_, gap, k)) = best else { return (a[0].0 - PI, a[0].0 + PI) };
    let after = a[(k + 1) % n].0;
    let span = 2.0 * PI - gap;
    let pad = (MARGIN * span).min(0.5 * gap);
    if span + 2.0 * pad >= 2.0 * PI - 1e-9 || gap < 1e-3 {
        // Once round: the seam in the middle of the gap.
        let start = after - 0.5 * gap;
        return (start, start + 2.0 * PI);
    }
    (after - pad, after + span + pad)
}

/// The surface normal of an oriented face as a function of the point, with the loops'
/// tangents: `Some` when both are known.
fn oriented<'s>(sense: Option<Sense<'s>>, normal: &'s dyn Fn(&Point3) -> Vector3) -> Option<Orientation<'s>> {
    sense.map(|s| (s, normal))
}

/// The axial range of `boundary` along the frame's axis, with [`MARGIN`].
fn axial_range(f: &Frame, boundary: &[Point3]) -> (f64, f64) {
    let h: Vec<f64> = boundary.iter().map(|p| (p - f.o).dot(&f.z)).collect();
    let (lo, hi) = h.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
    let pad = MARGIN * (hi - lo).max(1e-9 * (1.0 + lo.abs().max(hi.abs())));
    (lo - pad, hi + pad)
}

/// A surface of revolution about the frame's axis covering `boundary`: `profile(a, (h0, h1))`
/// gives the generatrix at angle a (and the axial range h0..h1 where it needs one); it is swept
/// counter-clockwise about z over the boundary's angular range. With the face's orientation
/// (the loops' tangents at the boundary samples and the surface's normal), the range is the
/// side the face lies on ([`angular_range`]).
fn revolved(
    f: &Frame,
    boundary: &[Point3],
    sense: Option<Orientation>,
    profile: impl Fn(f64, (f64, f64)) -> Result<Curve, crate::nurbs::NurbsError>,
) -> Result<Surface, crate::nurbs::NurbsError> {
    // Points on the axis (a pole, an apex) have no angle: they are left out of the range.
    let radius = |p: &Point3| {
        let d = p - f.o;
        (d - f.z * d.dot(&f.z)).norm()
    };
    let largest = boundary.iter().map(radius).fold(0.0, f64::max);
    let off_axis: Vec<usize> = (0..boundary.len()).filter(|&k| radius(&boundary[k]) > ON_AXIS * largest).collect();
    let angles: Vec<f64> = off_axis.iter().map(|&k| f.angle(&boundary[k])).collect();
    let sides: Option<Vec<f64>> = sense.map(|(s, normal)| {
        off_axis
            .iter()
            .map(|&k| (&boundary[k], &s.tangents[k]))
            .zip(&angles)
            .map(|((p, t), &a)| {
                let n = normal(p) * if s.same_sense { 1.0 } else { -1.0 };
                // The unit direction into the face, along increasing angle.
                let w = n.cross(t);
                let len = w.norm();
                if len > 0.0 {
                    w.dot(&f.z.cross(&f.radial(a))) / len
                } else {
                    0.0
                }
            })
            .collect()
    });
    let (a0, a1) =
        if goes_round(&angles) { (angles[0], angles[0] + 2.0 * PI) } else { angular_range(&angles, sides.as_deref()) };
    let generatrix = profile(a0, axial_range(f, boundary))?;
    Surface::revolve(&generatrix, &f.o, &f.z, a1 - a0)
}

/// True when the boundary samples, in their order along the loops, turn once round the axis
/// somewhere: a full circle of the boundary (a seam face's, whose loop runs round and back).
/// Consecutive samples are taken to be less than half a turn apart.
fn goes_round(angles: &[f64]) -> bool {
    let (mut turned, mut lo, mut hi) = (0.0f64, 0.0f64, 0.0f64);
    for w in angles.windows(2) {
        let d = (w[1] - w[0] + PI).rem_euclid(2.0 * PI) - PI;
        turned += d;
        lo = lo.min(turned);
        hi = hi.max(turned);
    }
    hi - lo >= 2.0 * PI - 1e-6
}

/// A boundary point nearer the axis than this fraction of the farthest one is on it (its angle
/// is round-off).
const ON_AXIS: f64 = 1e-9;

/// The surface swept by `curve` along the unit direction `d`, over the range of `boundary`
/// along d (degree 1 in v).
fn extruded(curve: &Curve, d: &Vector3, boundary: &[Point3]) -> Result<Surface, crate::nurbs::NurbsError> {
    let n = curve.nurbs();
    let pts = n.dehomogenized_control_points();
    let w = n.weights();
    let (c_lo, c_hi) = pts
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.coords.dot(d)), b.max(p.coords.dot(d))));
    let (b_lo, b_hi) = boundary
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.coords.dot(d)), b.max(p.coords.dot(d))));
    let (s0, s1) = (b_lo - c_hi, b_hi - c_lo);
    let pad = MARGIN * (s1 - s0).max(1e-9);
    let (s0, s1) = (s0 - pad, s1 + pad);
    let m = pts.len();
    let mut all = Vec::with_capacity(2 * m);
    let mut weights = Vec::with_capacity(2 * m);
    for s in [s0, s1] {
        for (p, &wt) in pts.iter().zip(&w) {
            all.push(p + d * s);
            weights.push(wt);
        }
    }
    let knots_u: Vec<f64> = n.knots().to_vec();
    Surface::from_raw((n.degree(), 1), (knots_u, vec![0.0, 0.0, 1.0, 1.0]), (m, 2), &weights, &all)
}
