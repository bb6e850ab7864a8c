//! Decoding IGES entities into sourcegrid geometry: curves (100, 102, 110, 126), surfaces (108,
//! 120, 128), and transformation matrices (124). Analytic entities become exact NURBS.

use std::f64::consts::PI;

use curvo::prelude::NurbsSurface3D;
use nalgebra::Matrix4;

use super::file::{Directory, IgesFile, Located, Param};
use super::IgesError;
use crate::nurbs::{Curve, Surface, MAX_CONTROL_POINTS};
use crate::{Point3, Vector3};

/// Deepest nesting of pointers followed (composite curves in composite curves, chained
/// transformations): deeper is treated as a cycle.
pub const MAX_DEPTH: usize = 64;

/// A decoded surface.
#[derive(Clone, Debug)]
pub enum SurfaceDef {
    /// A B-spline surface (128) or a surface of revolution (120) converted to NURBS.
    Nurbs {
        /// The surface.
        surface: Surface,
        /// True when the file's own parameter space equals ours (128), so its parameter-space
        /// trimming curves apply as given.
        native_parameters: bool,
    },
    /// An unbounded plane (108): unit normal and a point on it.
    Plane {
        /// Unit normal.
        normal: Vector3,
        /// A point of the plane.
        point: Point3,
    },
}

/// Reads entities of one file. Decoded curves are remembered by DE, so a curve used many times
/// (or a composite of composites that share members) is decoded once: the work is linear in the
/// file however its pointers fan out.
pub struct Decoder<'a> {
    pub file: &'a IgesFile,
    memo: std::cell::RefCell<std::collections::HashMap<i64, Vec<Curve>>>,
    busy: std::cell::RefCell<std::collections::HashSet<i64>>,
}

/// Most curve segments one model may hold (a bound on work and memory for hostile files).
pub const MAX_SEGMENTS: usize = 100_000;

/// Accessors for one entity's parameters with errors naming the entity and the line.
pub struct Params<'a> {
    pub list: Vec<Located>,
    pub d: &'a Directory,
}

impl Params<'_> {
    fn err(&self, i: usize, msg: String) -> IgesError {
        let line = self.list.get(i).or(self.list.last()).map_or(self.d.line, |l| l.line);
        IgesError::at(line, format!("entity {} at DE {}, parameter {}: {msg}", self.d.kind, self.d.de, i + 1))
    }

    /// Number of parameters.
    pub fn len(&self) -> usize {
        self.list.len()
    }

    /// Fail unless at least `n` parameters are present.
    pub fn need(&self, n: usize, what: &str) -> Result<(), IgesError> {
        if self.list.len() < n {
            Err(self.err(self.list.len(), format!("{what} needs {n} parameters, the entity has {}", self.list.len())))
        } else {
            Ok(())
        }
    }

    /// Integer parameter `i` (0-based, after the type number); `default` when omitted.
    pub fn int_or(&self, i: usize, default: i64, what: &str) -> Result<i64, IgesError> {
        match self.list.get(i).map(|l| &l.value) {
            None | Some(Param::Empty) => Ok(default),
            Some(Param::Int(v)) => Ok(*v),
            Some(Param::Real(v)) if v.fract() == 0.0 && v.abs() < 1e15 => Ok(*v as i64),
            Some(other) => Err(self.err(i, format!("{what} must be an integer, found {other:?}"))),
        }
    }

    /// Integer parameter that must be present.
    pub fn int(&self, i: usize, what: &str) -> Result<i64, IgesError> {
        if i >= self.list.len() {
            return Err(self.err(i, format!("{what} is missing")));
        }
        self.int_or(i, 0, what)
    }

    /// Real parameter `i`; `default` when omitted.
    pub fn real_or(&self, i: usize, default: f64, what: &str) -> Result<f64, IgesError> {
        match self.list.get(i).map(|l| &l.value) {
            None | Some(Param::Empty) => Ok(default),
            Some(Param::Int(v)) => Ok(*v as f64),
            Some(Param::Real(v)) => Ok(*v),
            Some(other) => Err(self.err(i, format!("{what} must be a number, found {other:?}"))),
        }
    }

    /// Real parameter that must be present.
    pub fn real(&self, i: usize, what: &str) -> Result<f64, IgesError> {
        if i >= self.list.len() {
            return Err(self.err(i, format!("{what} is missing")));
        }
        self.real_or(i, 0.0, what)
    }

    /// A point from three consecutive reals.
    pub fn point(&self, i: usize, what: &str) -> Result<Point3, IgesError> {
        Ok(Point3::new(self.real(i, what)?, self.real(i + 1, what)?, self.real(i + 2, what)?))
    }

    /// A count that must lie in 0..=max.
    pub fn count(&self, i: usize, max: usize, what: &str) -> Result<usize, IgesError> {
        let v = self.int(i, what)?;
        if v < 0 || v as u64 > max as u64 {
            return Err(self.err(i, format!("{what} is {v}; accepted range is 0..={max}")));
        }
        Ok(v as usize)
    }

    /// An error about parameter `i`.
    pub fn fail(&self, i: usize, msg: impl Into<String>) -> IgesError {
        self.err(i, msg.into())
    }
}

fn affine_from(r: [[f64; 3]; 3], t: [f64; 3]) -> Matrix4<f64> {
    Matrix4::new(
        r[0][0], r[0][1], r[0][2], t[0], r[1][0], r[1][1], r[1][2], t[1], r[2][0], r[2][1], r[2][2], t[2], 0.0, 0.0,
        0.0, 1.0,
    )
}

impl<'a> Decoder<'a> {
    /// A decoder of `file`.
    pub fn new(file: &'a IgesFile) -> Self {
        Decoder { file, memo: Default::default(), busy: Default::default() }
    }

    /// The directory entry and parameters of the entity at `de`.
    pub fn params(&self, de: i64, from: &Directory) -> Result<Params<'a>, IgesError> {
        let d = self.file.entry(de).ok_or_else(|| {
            IgesError::at(
                from.line,
                format!("entity {} at DE {} points to DE {de}, which does not exist", from.kind, from.de),
            )
        })?;
        Ok(Params { list: self.file.parameters(d)?, d })
    }

    /// The parameters of the entity at `de`, which must be of type `kind` (`what` names the
    /// pointer in the error).
    pub fn params_of(&self, de: i64, from: &Directory, kind: i64, what: &str) -> Result<Params<'a>, IgesError> {
        let p = self.params(de, from)?;
        if p.d.kind != kind {
            return Err(IgesError::at(
                from.line,
                format!(
                    "entity {} at DE {}: its {what} pointer {de} is an entity {}, not a {kind}",
                    from.kind, from.de, p.d.kind
                ),
            ));
        }
        Ok(p)
    }

    /// The full transformation of an entity: its own matrix composed with the chain of matrices
    /// that matrix refers to (x ↦ T_n(…T_1(x))).
    pub fn transform_of(&self, d: &Directory) -> Result<Option<Matrix4<f64>>, IgesError> {
        let mut m: Option<Matrix4<f64>> = None;
        let mut at = d.transform;
        let mut from = d;
        for _ in 0..MAX_DEPTH {
            if at == 0 {
                return Ok(m);
            }
            let p = self.params_of(at, from, 124, "transformation")?;
            p.need(12, "a transformation matrix (124)")?;
            let mut r = [[0.0; 3]; 3];
            let mut t = [0.0; 3];
            for (row, rr) in r.iter_mut().enumerate() {
                for (col, v) in rr.iter_mut().enumerate() {
                    *v = p.real(4 * row + col, "rotation entry")?;
                }
                t[row] = p.real(4 * row + 3, "translation entry")?;
            }
            let this = affine_from(r, t);
            m = Some(match m {
                None => this,
                Some(prev) => this * prev,
            });
            from = p.d;
            at = p.d.transform;
        }
        Err(IgesError::at(
            d.line,
            format!("entity {} at DE {}: transformation chain longer than {MAX_DEPTH} (a cycle?)", d.kind, d.de),
        ))
    }

    /// A model-space curve as a list of NURBS segments (a composite curve gives several),
    /// with transformations applied.
    pub fn curve(&self, de: i64, from: &Directory, depth: usize) -> Result<Vec<Curve>, IgesError> {
        if let Some(c) = self.memo.borrow().get(&de) {
            return Ok(c.clone());
        }
        if !self.busy.borrow_mut().insert(de) {
            return Err(IgesError::at(
                from.line,
                format!("entity {} at DE {}: curve DE {de} contains itself (through its members)", from.kind, from.de),
            ));
        }
        let result = self.curve_uncached(de, from, depth);
        self.busy.borrow_mut().remove(&de);
        let c = result?;
        if c.len() > MAX_SEGMENTS {
            return Err(IgesError::at(from.line, format!("curve DE {de} has more than {MAX_SEGMENTS} segments")));
        }
        self.memo.borrow_mut().insert(de, c.clone());
        Ok(c)
    }

    fn curve_uncached(&self, de: i64, from: &Directory, depth: usize) -> Result<Vec<Curve>, IgesError> {
        if depth > MAX_DEPTH {
            return Err(IgesError::at(from.line, format!("entity {} at DE {}: curves nested deeper than {MAX_DEPTH} (a composite curve that contains itself?)", from.kind, from.de)));
        }
        let p = self.params(de, from)?;
        let d = p.d;
        let mut segments = match d.kind {
            100 => vec![self.arc(&p)?],
            102 => {
                let n = p.count(0, p.len(), "number of curves")?;
                let mut out = Vec::new();
                for k in 0..n {
                    let ptr = p.int(1 + k, "curve pointer")?;
                    if ptr == d.de as i64 {
                        return Err(p.fail(1 + k, "a composite curve contains itself"));
                    }
                    out.extend(self.curve(ptr, d, depth + 1)?);
                    if out.len() > MAX_SEGMENTS {
                        return Err(p.fail(1 + k, format!("the composite curve has more than {MAX_SEGMENTS} segments")));
                    }
                }
                out
            }
            110 => {
                p.need(6, "a line (110)")?;
                let (a, b) = (p.point(0, "start point")?, p.point(3, "end point")?);
                if (a - b).norm() == 0.0 {
                    Vec::new()
                } else {
                    vec![Curve::line(a, b)]
                }
            }
            126 => vec![self.bspline_curve(&p)?],
            other => {
                return Err(IgesError::at(d.line, format!("entity {other} at DE {} is used as a curve, but sourcegrid reads curves of type 100, 102, 110 and 126", d.de)));
            }
        };
        // A composite's own matrix applies after those of its members.
        if let Some(m) = self.transform_of(d)? {
            segments = segments.iter().map(|c| c.transformed(&m)).collect();
        }
        if !segments.iter().all(Curve::is_finite) {
            return Err(IgesError::at(
                d.line,
                format!("entity {} at DE {}: its coordinates overflow (after its transformation)", d.kind, d.de),
            ));
        }
        Ok(segments)
    }

    fn arc(&self, p: &Params) -> Result<Curve, IgesError> {
        p.need(7, "a circular arc (100)")?;
        let zt = p.real(0, "ZT")?;
        let c = Point3::new(p.real(1, "center x")?, p.real(2, "center y")?, zt);
        let s = Point3::new(p.real(3, "start x")?, p.real(4, "start y")?, zt);
        let e = Point3::new(p.real(5, "end x")?, p.real(6, "end y")?, zt);
        let r = (s - c).norm();
        if !(r > 0.0) {
            return Err(p.fail(3, "arc start point coincides with its center (zero radius)"));
        }
        let a0 = (s.y - c.y).atan2(s.x - c.x);
        let mut a1 = (e.y - c.y).atan2(e.x - c.x);
        // Counter-clockwise from start to end; equal points make a full circle.
        let tol = 1e-12 * r.max(1.0);
        if (e - s).norm() <= tol {
            a1 = a0 + 2.0 * PI;
        }
        while a1 <= a0 {
            a1 += 2.0 * PI;
        }
        Curve::arc(c, Vector3::x(), Vector3::y(), r, a0, a1).map_err(|e| p.fail(0, e.to_string()))
    }

    fn bspline_curve(&self, p: &Params) -> Result<Curve, IgesError> {
        p.need(6, "a rational B-spline curve (126)")?;
        let k = p.count(0, MAX_CONTROL_POINTS, "upper index K")?;
        let m = p.count(1, crate::nurbs::MAX_DEGREE, "degree M")?;
        let n = k + 1;
        let nk = k + m + 2;
        let base = 6;
        let need = base + nk + n + 3 * n + 2;
        p.need(need, &format!("a B-spline curve with K = {k}, M = {m}"))?;
        let knots: Vec<f64> = (0..nk).map(|i| p.real(base + i, "knot")).collect::<Result<_, _>>()?;
        let wb = base + nk;
        let weights: Vec<f64> = (0..n).map(|i| p.real(wb + i, "weight")).collect::<Result<_, _>>()?;
        let cb = wb + n;
        let pts: Vec<Point3> = (0..n).map(|i| p.point(cb + 3 * i, "control point")).collect::<Result<_, _>>()?;
        let v0 = p.real(cb + 3 * n, "V0")?;
        let v1 = p.real(cb + 3 * n + 1, "V1")?;
        let (lo, hi) = (knots[m], knots[n]);
        // Some writers put V0, V1 slightly outside the knot domain: clamp them.
        let range = (v0.max(lo), v1.min(hi));
        Curve::from_raw(m, knots, &weights, &pts, Some(range))
            .map_err(|e| p.fail(0, format!("invalid B-spline curve: {e}")))
    }

    /// A surface, with its transformation applied.
    pub fn surface(&self, de: i64, from: &Directory) -> Result<SurfaceDef, IgesError> {
        let def = self.surface_unchecked(de, from)?;
        let ok = match &def {
            SurfaceDef::Nurbs { surface, .. } => surface.is_finite(),
            SurfaceDef::Plane { normal, point } => normal.iter().chain(point.coords.iter()).all(|c| c.is_finite()),
        };
        if !ok {
            let d = self.file.entry(de).map_or(from.line, |d| d.line);
            return Err(IgesError::at(
                d,
                format!("entity at DE {de}: its coordinates overflow (after its transformation)"),
            ));
        }
        Ok(def)
    }

    fn surface_unchecked(&self, de: i64, from: &Directory) -> Result<SurfaceDef, IgesError> {
        let p = self.params(de, from)?;
        let d = p.d;
        let m = self.transform_of(d)?;
        match d.kind {
            128 => {
                let s = self.bspline_surface(&p)?;
                Ok(SurfaceDef::Nurbs { surface: m.map_or(s.clone(), |m| s.transformed(&m)), native_parameters: true })
            }
            120 => {
                p.need(4, "a surface of revolution (120)")?;
                let axis = self.curve(p.int(0, "axis line")?, d, 1)?;
                let gen = self.curve(p.int(1, "generatrix")?, d, 1)?;
                let (sa, ta) = (p.real(2, "start angle")?, p.real(3, "terminate angle")?);
                let [axis] = axis.as_slice() else {
                    return Err(p.fail(0, "the axis must be a single line"));
                };
                let [profile] = gen.as_slice() else {
                    return Err(p.fail(1, format!("a generatrix of {} segments is not supported yet (only a single curve)", gen.len())));
                };
                let (k0, k1) = profile.nurbs().knots_domain();
                let (r0, r1) = profile.range();
                if (r0 - k0).abs() > 1e-12 * (k1 - k0) || (r1 - k1).abs() > 1e-12 * (k1 - k0) {
                    return Err(p.fail(1, "a generatrix used over part of its knot range (V0, V1) is not supported yet"));
                }
                let (a, b) = axis.ends();
                let dir = b - a;
                if dir.norm() == 0.0 || !(ta > sa) || ta - sa > 2.0 * PI + 1e-9 {
                    return Err(p.fail(2, format!("revolution from {sa} to {ta} about a {} axis is not a valid surface", if dir.norm() == 0.0 { "zero-length" } else { "given" })));
                }
                let s = NurbsSurface3D::try_revolve_by_start_end(profile.nurbs(), &a, &dir, sa, ta).map_err(|e| p.fail(0, e.to_string()))?;
                let s = Surface::from_nurbs(s);
                Ok(SurfaceDef::Nurbs { surface: m.map_or(s.clone(), |m| s.transformed(&m)), native_parameters: false })
            }
            108 => {
                p.need(4, "a plane (108)")?;
                let n = Vector3::new(p.real(0, "A")?, p.real(1, "B")?, p.real(2, "C")?);
                let dd = p.real(3, "D")?;
                let len = n.norm();
                if !(len > 0.0) {
                    return Err(p.fail(0, "plane normal (A, B, C) is zero"));
                }
                let (mut normal, mut point) = (n / len, Point3::from(n * (dd / (len * len))));
                if let Some(m) = m {
                    let q = m.transform_point(&point);
                    let r = m.fixed_view::<3, 3>(0, 0);
                    let nn = r.try_inverse().map(|ri| ri.transpose() * normal).unwrap_or(normal).normalize();
                    point = q;
                    normal = nn;
                }
                Ok(SurfaceDef::Plane { normal, point })
            }
            other => Err(IgesError::at(d.line, format!("entity {other} at DE {} is used as a surface, but sourcegrid reads surfaces of type 108, 120 and 128", d.de))),
        }
    }

    fn bspline_surface(&self, p: &Params) -> Result<Surface, IgesError> {
        p.need(9, "a rational B-spline surface (128)")?;
        let k1 = p.count(0, MAX_CONTROL_POINTS, "upper index K1")?;
        let k2 = p.count(1, MAX_CONTROL_POINTS, "upper index K2")?;
        let m1 = p.count(2, crate::nurbs::MAX_DEGREE, "degree M1")?;
        let m2 = p.count(3, crate::nurbs::MAX_DEGREE, "degree M2")?;
        let (nu, nv) = (k1 + 1, k2 + 1);
        if nu.saturating_mul(nv) > MAX_CONTROL_POINTS {
            return Err(p.fail(0, format!("{nu} × {nv} control points exceed the limit of {MAX_CONTROL_POINTS}")));
        }
        let (a, b) = (k1 + m1 + 2, k2 + m2 + 2);
        let base = 9;
        let need = base + a + b + nu * nv * 4 + 4;
        p.need(need, &format!("a B-spline surface with K1 = {k1}, K2 = {k2}, M1 = {m1}, M2 = {m2}"))?;
        let ku: Vec<f64> = (0..a).map(|i| p.real(base + i, "knot")).collect::<Result<_, _>>()?;
        let kv: Vec<f64> = (0..b).map(|i| p.real(base + a + i, "knot")).collect::<Result<_, _>>()?;
        let wb = base + a + b;
        let w: Vec<f64> = (0..nu * nv).map(|i| p.real(wb + i, "weight")).collect::<Result<_, _>>()?;
        let cb = wb + nu * nv;
        let pts: Vec<Point3> = (0..nu * nv).map(|i| p.point(cb + 3 * i, "control point")).collect::<Result<_, _>>()?;
        let db = cb + 3 * nu * nv;
        let dom = [p.real(db, "U0")?, p.real(db + 1, "U1")?, p.real(db + 2, "V0")?, p.real(db + 3, "V1")?];
        let s = Surface::from_raw((m1, m2), (ku, kv), (nu, nv), &w, &pts)
            .map_err(|e| p.fail(0, format!("invalid B-spline surface: {e}")))?;
        Ok(s.with_domain((dom[0], dom[1]), (dom[2], dom[3])))
    }
}
