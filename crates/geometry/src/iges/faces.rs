//! Faces from IGES: trimmed surfaces (144, with curves on surfaces 142), bounded surfaces (143,
//! with boundaries 141), and untrimmed surfaces.
//!
//! A trimming loop's parameter-space curves are used as the file gives them when the surface's
//! parameterisation is the file's own (entity 128) and their image lies on the model-space curve,
//! or, when the two disagree, where the 142 prefers them (PREF = 1) and they close on the
//! surface; otherwise (surfaces of revolution, whose NURBS parameters differ from IGES's angle,
//! or parameter curves that disagree with a model curve the file does not rank below them) they
//! are recomputed by projecting the model-space curve onto the surface. Planes get exact
//! parameter curves by an affine map.

use super::entity::{Decoder, Params, SurfaceDef};
use super::file::Directory;
use super::IgesError;
use crate::brep::{close_in_parameter_space, fit_pcurve, planar_face, plane_axes, RawCoedge, RawFace, RawLoop};
use crate::nurbs::{Curve, SurfaceProjector};
use crate::tolerance::Tolerances;

/// A trimming loop as the file gives it.
struct IgesLoop {
    /// Model-space segments in loop order.
    model: Vec<Curve>,
    /// Parameter-space segments in loop order, when given.
    param: Option<Vec<Curve>>,
    /// The file prefers the parameter-space curves (a 142's PREF = 1).
    param_preferred: bool,
}

/// The widest gap, on the surface, between one parameter-space segment's end and the next one's
/// start (the last's end and the first's start included): how far the chain is from closing.
fn chain_gap(param: &[Curve], surface: &crate::nurbs::Surface) -> f64 {
    let at = |c: &Curve, end: bool| {
        let (t0, t1) = c.range();
        let q = c.point(if end { t1 } else { t0 });
        surface.point(q.x, q.y)
    };
    (0..param.len())
        .map(|i| (at(&param[i], true) - at(&param[(i + 1) % param.len()], false)).norm())
        .fold(0.0, |w: f64, d| if d.is_nan() { f64::NAN } else { w.max(d) })
}

pub struct FaceReader<'a> {
    pub dec: Decoder<'a>,
    pub tol: Tolerances,
    pub notes: Vec<String>,
    pub options: super::ReadOptions,
    /// Loops whose parameter-space curves were taken because the file prefers them (PREF = 1)
    /// though their model-space curves lie off them.
    pub preferred_over_model: usize,
}

fn flat(c: &Curve) -> Curve {
    let m = nalgebra::Matrix4::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    c.transformed(&m)
}

impl FaceReader<'_> {
    /// Loop of a curve on a parametric surface (142).
    fn curve_on_surface(&self, de: i64, from: &Directory) -> Result<IgesLoop, IgesError> {
        let p = self.dec.params_of(de, from, 142, "trimming curve")?;
        p.need(5, "a curve on a parametric surface (142)")?;
        let (b, c) = (p.int(2, "parameter curve pointer")?, p.int(3, "model curve pointer")?);
        let pref = p.int_or(4, 0, "preferred representation PREF")?;
        if !(0..=3).contains(&pref) {
            return Err(p.fail(
                4,
                format!("PREF is {pref}; accepted values are 0 (unspecified), 1 (parameter space), 2 (model space), 3 (either)"),
            ));
        }
        let model = if c != 0 { self.dec.curve(c, p.d, 1)? } else { Vec::new() };
        let param = if b != 0 { Some(self.dec.curve(b, p.d, 1)?.iter().map(flat).collect()) } else { None };
        if model.is_empty() && param.is_none() {
            return Err(p.fail(2, "the curve has neither a parameter-space nor a model-space definition"));
        }
        Ok(IgesLoop { model, param, param_preferred: pref == 1 })
    }

    /// Loop of a boundary entity (141).
    fn boundary(&self, de: i64, from: &Directory) -> Result<IgesLoop, IgesError> {
        let p = self.dec.params_of(de, from, 141, "boundary")?;
        p.need(4, "a boundary (141)")?;
        let n = p.count(3, p.len(), "number of curves")?;
        let mut model = Vec::new();
        let mut param = Vec::new();
        let mut have_param = true;
        let mut i = 4;
        for _ in 0..n {
            let crv = p.int(i, "model curve pointer")?;
            let sense = p.int_or(i + 1, 1, "sense")?;
            let k = p.count(i + 2, p.len(), "number of parameter curves")?;
            let mut segs = self.dec.curve(crv, p.d, 1)?;
            let mut psegs = Vec::new();
            for j in 0..k {
                psegs.extend(self.dec.curve(p.int(i + 3 + j, "parameter curve pointer")?, p.d, 1)?.iter().map(flat));
            }
            if sense == 2 {
                segs = segs.iter().rev().map(Curve::reversed).collect();
                psegs = psegs.iter().rev().map(Curve::reversed).collect();
            } else if sense != 1 {
                return Err(p.fail(i + 1, format!("sense is {sense}; accepted values are 1 (agrees) and 2 (reversed)")));
            }
            have_param &= k > 0;
            model.extend(segs);
            param.extend(psegs);
            i += 3 + k;
        }
        Ok(IgesLoop { model, param: have_param.then_some(param), param_preferred: false })
    }

    /// Turn file loops into raw loops on `surface`.
    ///
    /// Exporters disagree on whether a boundary's parameter curves follow the loop or their model
    /// curve, so each chain is oriented by connectivity: every segment is turned to start where
    /// the previous one ends.
    fn loops_on(
        &mut self,
        what: &str,
        proj: &SurfaceProjector,
        native: bool,
        loops: Vec<IgesLoop>,
    ) -> Result<Vec<RawLoop>, String> {
        let surface = proj.surface();
        let mut out = Vec::new();
        let fit_tol = (1e-2 * self.tol.sew).max(1e-12 * self.tol.model_size);
        for mut l in loops {
            orient_chain(&mut l.model);
            if let Some(p) = l.param.as_mut() {
                orient_chain(p);
            }
            let mut coedges: Vec<RawCoedge> = Vec::new();
            let mut usable = false;
            if let (true, Some(param)) = (native && !self.options.reproject_trims, &l.param) {
                // Verify the given parameter curves against the model curve.
                let mut worst: f64 = 0.0;
                if !l.model.is_empty() {
                    for pc in param {
                        for (_, q) in pc.sample(16) {
                            let x = surface.point(q.x, q.y);
                            let d = l.model.iter().map(|c| c.closest_point(&x).distance).fold(f64::INFINITY, f64::min);
                            worst = if d.is_nan() { f64::NAN } else { worst.max(d) };
                        }
                    }
                }
                let closes = || chain_gap(param, surface) <= self.tol.sew;
                if worst <= self.tol.pcurve && !worst.is_nan() {
                    usable = true;
                } else if l.param_preferred && closes() {
                    usable = true;
                    self.preferred_over_model += 1;
                    self.notes.push(format!("{what}: model-space trimming curves lie {worst:.3e} from the parameter-space ones, which the file prefers (PREF = 1) and which close on the surface: taken"));
                } else {
                    self.notes.push(format!("{what}: parameter-space trimming curves lie {worst:.3e} from their model-space curves; recomputed by projection"));
                }
                if usable {
                    coedges =
                        param.iter().map(|pc| RawCoedge { pcurve: pc.clone(), curve: None, edge: None }).collect();
                }
            }
            if !usable {
                if l.model.is_empty() {
                    return Err(
                        "a trimming curve has no model-space definition and its parameter-space one cannot be used"
                            .into(),
                    );
                }
                for c in &l.model {
                    let (pc, off) = fit_pcurve(proj, c, fit_tol)?;
                    if off > self.tol.pcurve {
                        self.notes.push(format!("{what}: a trimming curve lies up to {off:.3e} from its surface"));
                    }
                    coedges.push(RawCoedge { pcurve: pc, curve: Some(c.clone()), edge: None });
                }
            }
            close_in_parameter_space(&mut coedges, surface, self.tol.sew);
            out.push(RawLoop { coedges });
        }
        Ok(out)
    }

    /// A face from a trimmed (144) or bounded (143) surface entity.
    pub fn trimmed(&mut self, d: &Directory, tag: usize) -> Result<Option<RawFace>, IgesError> {
        let p: Params = self.dec.params(d.de as i64, d)?;
        let (surface_ptr, loops) = if d.kind == 144 {
            p.need(4, "a trimmed surface (144)")?;
            let n1 = p.int(1, "outer boundary flag N1")?;
            let n2 = p.count(2, p.len(), "number of inner boundaries N2")?;
            let mut loops = Vec::new();
            if n1 == 1 {
                loops.push(Some(self.curve_on_surface(p.int(3, "outer boundary pointer")?, d)?));
            } else if n1 == 0 {
                loops.push(None);
            } else {
                return Err(p.fail(1, format!("N1 is {n1}; accepted values are 0 (the surface's own boundary) and 1")));
            }
            for k in 0..n2 {
                loops.push(Some(self.curve_on_surface(p.int(4 + k, "inner boundary pointer")?, d)?));
            }
            (p.int(0, "surface pointer")?, loops)
        } else {
            p.need(3, "a bounded surface (143)")?;
            let n = p.count(2, p.len(), "number of boundaries")?;
            let mut loops = Vec::new();
            for k in 0..n {
                loops.push(Some(self.boundary(p.int(3 + k, "boundary pointer")?, d)?));
            }
            (p.int(1, "surface pointer")?, loops)
        };
        let what = format!("IGES {} at DE {}", d.kind, d.de);
        if loops.is_empty() {
            return Err(IgesError::at(d.line, format!("{what}: a bounded surface with no boundary")));
        }
        match self.dec.surface(surface_ptr, d)? {
            SurfaceDef::Plane { normal, point } => {
                if loops.iter().any(|l| l.is_none()) {
                    return Err(IgesError::at(
                        d.line,
                        format!("{what}: a plane has no boundary of its own; it needs a trimming curve"),
                    ));
                }
                let (e1, e2) = plane_axes(&normal);
                let model_loops: Vec<Vec<Curve>> = loops.into_iter().flatten().map(|l| l.model).collect();
                if model_loops.iter().any(|l| l.is_empty()) {
                    return Err(IgesError::at(
                        d.line,
                        format!("{what}: a trimming curve of a plane has no model-space definition"),
                    ));
                }
                // Keep the plane's origin near the face.
                // Origin: the foot on the plane of the first curve's start (keeps the patch near the
                // face). Curves off the plane are projected onto it; say so when they are far.
                let first = model_loops[0][0].point(model_loops[0][0].range().0);
                let origin = first - normal * normal.dot(&(first - point));
                let off = model_loops
                    .iter()
                    .flatten()
                    .flat_map(|c| c.sample(16))
                    .map(|(_, x)| normal.dot(&(x - point)).abs())
                    .fold(0.0, f64::max);
                if off > self.tol.pcurve {
                    self.notes.push(format!(
                        "{what}: its trimming curves lie up to {off:.3e} off its plane; projected onto the plane"
                    ));
                }
                let f = planar_face(origin, e1, e2, model_loops, tag, "plane", what.clone());
                if f.is_none() {
                    self.notes.push(format!("{what}: the trimming curves enclose no area; face skipped"));
                }
                Ok(f)
            }
            SurfaceDef::Nurbs { surface, native_parameters } => {
                let proj = SurfaceProjector::new(&surface);
                let mut raw_loops = Vec::new();
                let mut file_loops = Vec::new();
                for l in loops {
                    match l {
                        None => raw_loops.extend(RawFace::untrimmed(surface.clone(), tag, "", String::new()).loops),
                        Some(l) => file_loops.push(l),
                    }
                }
                let more = self
                    .loops_on(&what, &proj, native_parameters, file_loops)
                    .map_err(|e| IgesError::at(d.line, format!("{what}: {e}")))?;
                raw_loops.extend(more);
                // Trimming curves that run more than a whole parameter range outside their
                // surface (a garbled file) are refused: nothing to heal, and integrals over them
                // would cross the surface's periods without end.
                let ((u0, u1), (v0, v1)) = surface.domain();
                let (du, dv) = (u1 - u0, v1 - v0);
                for c in raw_loops.iter().flat_map(|l| l.coedges.iter()) {
                    let b = c.pcurve.bbox();
                    let inside = b.min.x >= u0 - du && b.max.x <= u1 + du && b.min.y >= v0 - dv && b.max.y <= v1 + dv;
                    let finite =
                        b.min.x.is_finite() && b.max.x.is_finite() && b.min.y.is_finite() && b.max.y.is_finite();
                    if !(inside && finite) {
                        return Err(IgesError::at(
                            d.line,
                            format!(
                                "{what}: a trimming curve runs outside its surface's parameter domain [{u0}, {u1}] × [{v0}, {v1}] (its box: [{:.6e}, {:.6e}] × [{:.6e}, {:.6e}])",
                                b.min.x, b.max.x, b.min.y, b.max.y
                            ),
                        ));
                    }
                }
                let kind = if native_parameters { "nurbs" } else { "revolution" };
                Ok(Some(RawFace { surface: surface.clone(), loops: raw_loops, tag, kind: kind.into(), origin: what }))
            }
        }
    }

    /// A face covering a whole untrimmed surface (128 or 120 not used by a trimmed surface).
    pub fn untrimmed(&mut self, d: &Directory, tag: usize) -> Result<Option<RawFace>, IgesError> {
        let what = format!("IGES {} at DE {}", d.kind, d.de);
        match self.dec.surface(d.de as i64, d)? {
            SurfaceDef::Nurbs { surface, native_parameters } => {
                let kind = if native_parameters { "nurbs" } else { "revolution" };
                Ok(Some(RawFace::untrimmed(surface, tag, kind, what)))
            }
            SurfaceDef::Plane { .. } => {
                self.notes.push(format!("{what}: an unbounded plane not used by a trimmed surface; skipped"));
                Ok(None)
            }
        }
    }
}

/// Turn the segments of a closed chain so that each starts where the previous one ends (the
/// first keeps its direction unless only its reversal connects to the second).
fn orient_chain(segs: &mut [Curve]) {
    let n = segs.len();
    if n < 2 {
        return;
    }
    let gap = |a: &Curve, b: &Curve| (a.ends().1 - b.ends().0).norm().min((a.ends().1 - b.ends().1).norm());
    let rev_first = gap(&segs[0].reversed(), &segs[1]) < gap(&segs[0], &segs[1]);
    if rev_first {
        segs[0] = segs[0].reversed();
    }
    for k in 1..n {
        let end = segs[k - 1].ends().1;
        let (a, b) = segs[k].ends();
        if (b - end).norm() < (a - end).norm() {
            segs[k] = segs[k].reversed();
        }
    }
}
