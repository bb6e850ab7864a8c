//! STEP topology into the B-rep: the faces of every shell (CLOSED_SHELL, OPEN_SHELL — of a
//! MANIFOLD_SOLID_BREP, BREP_WITH_VOIDS or SHELL_BASED_SURFACE_MODEL), each ADVANCED_FACE or
//! FACE_SURFACE with its FACE_OUTER_BOUND / FACE_BOUND loops (with their orientation), each
//! EDGE_LOOP's ORIENTED_EDGEs and each EDGE_CURVE between its VERTEX_POINTs (with its
//! same_sense). Each body comes once per placement ([`super::assembly`]); a file without
//! shells gives its faces as they come.
//!
//! Each edge's model-space curve is made once and shared by the faces that use it; its
//! parameter-space image on each face is found by projection onto that face's NURBS patch
//! (`brep::fit_pcurve`), planes getting exact ones from their affine parameterisation. The faces
//! are then sewn as IGES faces are, so that the model's topology is checked the same way.

use std::collections::{BTreeSet, HashMap};

use nalgebra::Matrix4;
use rayon::prelude::*;

use super::assembly::{self, Body};
use super::geometry::{FaceSurface, Sense};
use super::part21::{Instance, Value};
use super::{Context, Reader, StepError};
use crate::brep::{close_in_parameter_space, fit_pcurve, planar_face, sew, FileEdge, RawCoedge, RawFace, RawLoop};
use crate::nurbs::{Curve, SurfaceProjector};
use crate::tolerance::Tolerances;
use crate::{Aabb, Model, Point3, Tag, Vector3};

/// Samples per curve for the extent of a face (its patch and the model size).
const SAMPLES: usize = 16;

/// A face as made (none when its loops enclose nothing) with its reader notes.
type MadeFace = (Option<RawFace>, Vec<String>);

/// A loop's curve in model space, with the file's edge it runs along and whether it runs from
/// the edge's start to its end (none for a POLY_LOOP's sides).
type LoopCurve = (Curve, Option<(u64, bool)>);

/// The model of the file: its bodies' faces, placed where the assembly puts them, and sewn.
pub fn model(
    r: &Reader,
    mut bodies: Vec<Body>,
    context: &Context,
    options: &super::ReadOptions,
) -> Result<Model, StepError> {
    let uses = face_uses(r, &bodies)?;
    if bodies.is_empty() {
        bodies.push(Body { shells: Vec::new(), placement: None, name: None });
    }
    if uses.is_empty() {
        return Err(StepError::at(
            0,
            None,
            "the file has no face (ADVANCED_FACE or FACE_SURFACE) that sourcegrid reads",
        ));
    }
    // Every face's loops in model space first (once per face, however often it is placed): the
    // model size, and the tolerances, come from them where the bodies are.
    let mut edges: HashMap<(u64, bool), Curve> = HashMap::new();
    let mut loops: Vec<(u64, Vec<Vec<LoopCurve>>)> = Vec::new();
    let mut slot: HashMap<u64, usize> = HashMap::new();
    let mut bbox = Aabb::empty();
    for &(f, b) in &uses {
        if let std::collections::hash_map::Entry::Vacant(e) = slot.entry(f) {
            e.insert(loops.len());
            loops.push((f, face_loops(r, f, &mut edges)?));
        }
        for (c, _) in loops[slot[&f]].1.iter().flatten() {
            bbox = bbox.union(&placed_curve(c, bodies[b].placement.as_ref()).bbox());
        }
    }
    let tol = Tolerances::for_model(bbox.diagonal(), context.uncertainty).with_sew(options.sew_tolerance);
    // The faces' patches and trimming curves in parallel; their faults and notes in the file's
    // order, so that any thread count gives the same model and the same first fault.
    let made: Vec<Result<MadeFace, StepError>> = loops
        .into_par_iter()
        .map(|(f, loops)| {
            let mut notes = Vec::new();
            face(r, r.get(f)?, loops, &tol, &mut notes).map(|face| (face, notes))
        })
        .collect();
    let mut faces = Vec::with_capacity(made.len());
    let mut notes = Vec::new();
    for m in made {
        let (face, more) = m?;
        notes.extend(more);
        faces.push(face);
    }
    // Each use of a face, placed; tagged by its body's name in an assembly (bodies of more than
    // one name, or one placed more than once), else by its number.
    let names: BTreeSet<&str> = bodies.iter().filter_map(|b| b.name.as_deref()).collect();
    let placed = bodies.iter().filter(|b| b.placement.is_some() && b.name.is_some()).count();
    let by_name = names.len() > 1 || placed > names.len();
    let (mut raw, mut tags) = (Vec::with_capacity(uses.len()), Vec::<Tag>::new());
    for &(f, b) in &uses {
        let Some(face) = &faces[slot[&f]] else { continue };
        let mut face = placed_face(face, bodies[b].placement.as_ref());
        // The file's edges are shared within one placed body, not between two placements.
        for ce in face.loops.iter_mut().flat_map(|l| l.coedges.iter_mut()) {
            if let Some(e) = &mut ce.edge {
                e.key.0 = b as u32;
            }
        }
        let name = match &bodies[b].name {
            Some(p) if by_name => assembly::tag_name(p),
            _ if by_name => "body".to_string(),
            _ => format!("face{}", raw.len() + 1),
        };
        face.tag = tags.iter().position(|t| t.name == name).unwrap_or_else(|| {
            tags.push(Tag::new(name, 0));
            tags.len() - 1
        });
        if let Some(p) = &bodies[b].name {
            face.origin = format!("{} of {}", face.origin, p);
        }
        raw.push(face);
    }
    Ok(sew(raw, tags, tol, &context.units, notes))
}

/// The faces of every body's shells, in body order, as (face id, body index): each face once
/// per body (a face that two shells of one body share is one face). A file without shells gives
/// its faces as they come, where they are defined.
fn face_uses(r: &Reader, bodies: &[Body]) -> Result<Vec<(u64, usize)>, StepError> {
    let mut out = Vec::new();
    for (b, body) in bodies.iter().enumerate() {
        let mut seen = BTreeSet::new();
        for &s in &body.shells {
            let inst = r.get(s)?;
            let shell = inst
                .record("CLOSED_SHELL")
                .or_else(|| inst.record("OPEN_SHELL"))
                .ok_or_else(|| r.fail(inst, "a body's shell must be a CLOSED_SHELL or an OPEN_SHELL"))?;
            for id in r.references(inst, r.param(inst, shell, 1)?, "cfs_faces")? {
                if seen.insert(id) {
                    out.push((id, b));
                }
            }
        }
    }
    if bodies.is_empty() {
        for inst in &r.exchange().instances {
            if inst.record("ADVANCED_FACE").is_some() || inst.record("FACE_SURFACE").is_some() {
                out.push((inst.id, 0));
            }
        }
    }
    Ok(out)
}

/// The face record of `inst`: ADVANCED_FACE or FACE_SURFACE (name, bounds, geometry, same_sense).
fn face_record<'b>(r: &Reader, inst: &'b Instance) -> Result<&'b super::part21::Record, StepError> {
    inst.record("ADVANCED_FACE")
        .or_else(|| inst.record("FACE_SURFACE"))
        .ok_or_else(|| r.fail(inst, "a shell's face must be an ADVANCED_FACE or a FACE_SURFACE"))
}

/// The loops of face `id` as model-space curves in loop order (a FACE_BOUND with orientation
/// .F. reversed). VERTEX_LOOPs (a pole, an apex) bound nothing and are left out.
fn face_loops(r: &Reader, id: u64, edges: &mut HashMap<(u64, bool), Curve>) -> Result<Vec<Vec<LoopCurve>>, StepError> {
    let inst = r.get(id)?;
    let rec = face_record(r, inst)?;
    let mut out = Vec::new();
    for b in r.references(inst, r.param(inst, rec, 1)?, "bounds")? {
        let bound = r.get(b)?;
        let br = bound
            .record("FACE_OUTER_BOUND")
            .or_else(|| bound.record("FACE_BOUND"))
            .ok_or_else(|| r.fail(bound, "a face's bound must be a FACE_BOUND or FACE_OUTER_BOUND"))?;
        let lp = r.get(r.reference(bound, r.param(bound, br, 1)?, "bound")?)?;
        let forward = r.boolean(bound, r.param(bound, br, 2)?, "orientation")?;
        let mut curves = if let Some(el) = lp.record("EDGE_LOOP") {
            let mut cs = Vec::new();
            for oe in r.references(lp, r.param(lp, el, 1)?, "edge_list")? {
                cs.push(oriented_edge(r, r.get(oe)?, edges)?);
            }
            cs
        } else if let Some(pl) = lp.record("POLY_LOOP") {
            let pts = r.references(lp, r.param(lp, pl, 1)?, "polygon")?;
            let pts = pts.iter().map(|&p| r.point(p)).collect::<Result<Vec<_>, _>>()?;
            (0..pts.len()).map(|k| (Curve::line(pts[k], pts[(k + 1) % pts.len()]), None)).collect()
        } else if lp.record("VERTEX_LOOP").is_some() {
            continue;
        } else {
            return Err(r.fail(lp, "a face bound's loop must be an EDGE_LOOP, POLY_LOOP or VERTEX_LOOP"));
        };
        if !forward {
            curves = curves.iter().rev().map(|(c, e)| (c.reversed(), e.map(|(id, f)| (id, !f)))).collect();
        }
        if curves.is_empty() {
            return Err(r.fail(lp, "an empty loop"));
        }
        out.push(curves);
    }
    if out.is_empty() {
        return Err(r.fail(inst, "the face has no loop that bounds it"));
    }
    Ok(out)
}

/// ORIENTED_EDGE (name, *, *, edge_element, orientation): its edge's curve, reversed when the
/// orientation is .F., with the edge and the orientation.
fn oriented_edge(r: &Reader, inst: &Instance, edges: &mut HashMap<(u64, bool), Curve>) -> Result<LoopCurve, StepError> {
    let rec = r.record(inst, "ORIENTED_EDGE")?;
    let edge = r.reference(inst, r.param(inst, rec, 3)?, "edge_element")?;
    let forward = r.boolean(inst, r.param(inst, rec, 4)?, "orientation")?;
    if let Some(c) = edges.get(&(edge, forward)) {
        return Ok((c.clone(), Some((edge, forward))));
    }
    let c = edge_curve(r, r.get(edge)?)?;
    let c = if forward { c } else { c.reversed() };
    edges.insert((edge, forward), c.clone());
    Ok((c, Some((edge, forward))))
}

/// EDGE_CURVE (name, start, end, geometry, same_sense): the geometry's piece from the start
/// vertex to the end vertex — along the curve's parameter when same_sense, against it otherwise.
fn edge_curve(r: &Reader, inst: &Instance) -> Result<Curve, StepError> {
    let rec = r.record(inst, "EDGE_CURVE")?;
    let vertex = |k: usize| -> Result<Point3, StepError> {
        let v = r.get(r.reference(inst, r.param(inst, rec, k)?, "edge vertex")?)?;
        let vr = r.record(v, "VERTEX_POINT")?;
        r.point(r.reference(v, r.param(v, vr, 1)?, "vertex_geometry")?)
    };
    let (a, b) = (vertex(1)?, vertex(2)?);
    let geometry = r.reference(inst, r.param(inst, rec, 3)?, "edge_geometry")?;
    let same_sense = r.boolean(inst, r.param(inst, rec, 4)?, "same_sense")?;
    let g = underlying(r, r.get(geometry)?)?;
    if g.records[0].name == "LINE" {
        // Read (and so checked) like any curve; the edge is its piece between the vertices.
        r.curve(g.id, 0)?;
        return Ok(Curve::line(a, b));
    }
    let (from, to) = if same_sense { (a, b) } else { (b, a) };
    if let Some(piece) = r.conic_piece(g, &from, &to)? {
        return Ok(if same_sense { piece } else { piece.reversed() });
    }
    let c = r.curve(geometry, 0)?;
    let (t0, t1) = c.range();
    let ta = c.closest_point(&from).t;
    let mut tb = c.closest_point(&to).t;
    let closed = (c.point(t0) - c.point(t1)).norm() <= 1e-9 * (1.0 + c.bbox().diagonal());
    // A closed curve's end vertex at its start: the piece runs to the end of the range.
    if closed && tb <= ta + 1e-12 * (t1 - t0) {
        if (tb - t0).abs() <= 1e-9 * (t1 - t0) || (from - to).norm() <= 1e-12 * (1.0 + c.bbox().diagonal()) {
            tb = t1;
        } else {
            return Err(r.fail(
                inst,
                "the edge runs across its closed curve's start; sourcegrid reads such edges only from start to end",
            ));
        }
    }
    if !(tb > ta) {
        return Err(r.fail(inst, "the edge's vertices are not in the order of its curve's parameter (same_sense)"));
    }
    let piece = if ta > t0 || tb < t1 { c.restricted(ta, tb) } else { c };
    Ok(if same_sense { piece } else { piece.reversed() })
}

/// The curve under SURFACE_CURVE, SEAM_CURVE and TRIMMED_CURVE wrappers.
fn underlying<'a>(r: &Reader<'a>, mut inst: &'a Instance) -> Result<&'a Instance, StepError> {
    for _ in 0..super::MAX_DEPTH {
        let rec = &inst.records[0];
        if !matches!(rec.name.as_str(), "SURFACE_CURVE" | "SEAM_CURVE" | "TRIMMED_CURVE" | "INTERSECTION_CURVE") {
            return Ok(inst);
        }
        inst = r.get(r.reference(inst, r.param(inst, rec, 1)?, "basis curve")?)?;
    }
    Err(r.fail(inst, "curves nested too deep (a reference cycle?)"))
}

/// The raw face of `inst` from its model-space loops (tag 0: [`model`] numbers the faces);
/// `None` (with a note) for a face whose loops enclose nothing.
fn face(
    r: &Reader,
    inst: &Instance,
    loops: Vec<Vec<LoopCurve>>,
    tol: &Tolerances,
    notes: &mut Vec<String>,
) -> Result<Option<RawFace>, StepError> {
    let file_edge = |e: Option<(u64, bool)>| e.map(|(id, forward)| FileEdge { key: (0, id), forward });
    let ids: Vec<Vec<Option<FileEdge>>> =
        loops.iter().map(|l| l.iter().map(|(_, e)| file_edge(*e)).collect()).collect();
    let loops: Vec<Vec<Curve>> = loops.into_iter().map(|l| l.into_iter().map(|(c, _)| c).collect()).collect();
    let rec = face_record(r, inst)?;
    let geometry = r.reference(inst, r.param(inst, rec, 2)?, "face_geometry")?;
    let what = format!("STEP face #{}", inst.id);
    let on_face = |e: StepError| StepError { message: format!("{} (of face #{})", e.message, inst.id), ..e };
    let boundary: Vec<Point3> =
        loops.iter().flatten().flat_map(|c| c.sample(SAMPLES).into_iter().map(|(_, p)| p)).collect();
    // The loops' directions at those samples, and the face's same_sense: the face lies to the
    // left of its loops seen from its normal's side, which decides the side of an analytic
    // surface its patch covers where the boundary alone does not (a hemisphere bounded by a
    // great circle through the poles).
    let tangents: Vec<Vector3> =
        loops.iter().flatten().flat_map(|c| c.sample(SAMPLES).into_iter().map(|(t, _)| c.tangent(t))).collect();
    let same_sense = r.boolean(inst, r.param(inst, rec, 3)?, "same_sense")?;
    let sense = Sense { tangents: &tangents, same_sense };
    let kind = surface_kind(r, geometry, 0)?;
    match r.face_surface(geometry, &boundary, Some(sense), 0).map_err(on_face)? {
        FaceSurface::Plane(f) => {
            let off = boundary.iter().map(|p| (p - f.o).dot(&f.z).abs()).fold(0.0, f64::max);
            if off > tol.pcurve {
                notes.push(format!("{what}: its loops lie up to {off:.3e} off its plane; projected onto the plane"));
            }
            let mut face = planar_face(f.o, f.x, f.y, loops, 0, "plane", what.clone());
            for (l, ids) in face.iter_mut().flat_map(|f| f.loops.iter_mut()).zip(&ids) {
                for (ce, id) in l.coedges.iter_mut().zip(ids) {
                    ce.edge = *id;
                }
            }
            if face.is_none() {
                notes.push(format!("{what}: its loops enclose no area; face skipped"));
            }
            Ok(face)
        }
        FaceSurface::Nurbs(surface) => {
            // A B-spline surface is made with the file's own parameters, in which its PCURVEs
            // are written (an analytic surface's patch has parameters of its own).
            let bspline = r.get(geometry)?.records.iter().any(|x| x.name.starts_with("B_SPLINE_SURFACE"));
            let proj = SurfaceProjector::new(&surface);
            let fit_tol = (1e-2 * tol.sew).max(1e-12 * tol.model_size);
            let mut raw_loops = Vec::with_capacity(loops.len());
            for (l, ids) in loops.into_iter().zip(&ids) {
                let mut coedges: Vec<RawCoedge> = Vec::with_capacity(l.len());
                for (c, id) in l.into_iter().zip(ids) {
                    let given = match (id, bspline) {
                        (Some(e), true) => file_pcurve(r, e.key.1, geometry, &surface, &c, tol.pcurve),
                        _ => None,
                    };
                    let (pc, off) = match given {
                        Some(found) => found,
                        None => fit_pcurve(&proj, &c, fit_tol).map_err(|e| r.fail(inst, e))?,
                    };
                    if off > tol.pcurve {
                        notes.push(format!("{what}: an edge lies up to {off:.3e} from the face's surface"));
                    }
                    let pc = match (coedges.first(), coedges.last()) {
                        (Some(first), Some(prev)) => {
                            following(pc, prev.pcurve.ends().1, first.pcurve.ends().0, &surface, tol.sew)
                        }
                        _ => pc,
                    };
                    coedges.push(RawCoedge { pcurve: pc, curve: Some(c), edge: *id });
                }
                if winds_round(&coedges, &surface) {
                    return Err(r.fail(
                        inst,
                        "a loop of the face goes once round its closed surface and does not close in parameter space (a face between two full circles, or a cap round a pole, written without a seam edge); sourcegrid reads such faces with their seam edge",
                    ));
                }
                close_in_parameter_space(&mut coedges, &surface, tol.sew);
                raw_loops.push(RawLoop { coedges });
            }
            Ok(Some(RawFace { surface, loops: raw_loops, tag: 0, kind: kind.into(), origin: what }))
        }
    }
}

/// The file's parameter-space curve of `edge` on the surface `surface_id` — the PCURVE of its
/// SURFACE_CURVE (or SEAM_CURVE, once on the surface) whose basis surface that is — cut to the
/// piece from the start of `curve` to its end, with the largest distance found between its image
/// and the curve. `None` where the file gives none, where the edge is closed (its ends do not
/// say which way round), where it is not one the reader reads, or where the image lies farther
/// than `tol` from the curve: the curve is then projected, as for any edge.
fn file_pcurve(
    r: &Reader,
    edge: u64,
    surface_id: u64,
    surface: &crate::Surface,
    curve: &Curve,
    tol: f64,
) -> Option<(Curve, f64)> {
    let Some(Value::Ref(g)) = r.get(edge).ok()?.record("EDGE_CURVE")?.params.get(3) else { return None };
    let rec = &r.get(*g).ok()?.records[0];
    if !matches!(rec.name.as_str(), "SURFACE_CURVE" | "SEAM_CURVE") {
        return None;
    }
    let Some(Value::List(associated)) = rec.params.get(2) else { return None };
    let mut on_face = Vec::new();
    for a in associated {
        let Value::Ref(a) = a else { continue };
        let Some(pr) = r.get(*a).ok()?.record("PCURVE") else { continue };
        if pr.params.get(1) != Some(&Value::Ref(surface_id)) {
            continue;
        }
        let Some(Value::Ref(rep)) = pr.params.get(2) else { return None };
        let Some(Value::List(items)) = r.get(*rep).ok()?.record("DEFINITIONAL_REPRESENTATION")?.params.get(1) else {
            return None;
        };
        let Some(Value::Ref(item)) = items.first() else { return None };
        let c = r.curve(*item, 0).ok()?;
        // A LINE is unbounded; the reader's is one unit of its vector long.
        let c = if r.get(*item).ok()?.records[0].name == "LINE" { across_domain(&c, surface) } else { c };
        on_face.push(c);
    }
    let [pc] = on_face.as_slice() else { return None };
    let (start, end) = curve.ends();
    if (start - end).norm() <= tol {
        return None;
    }
    let (t0, t1) = pc.range();
    let image = |t: f64| on_patch(surface, &pc.point(t));
    let nearest = |x: &Point3| {
        let n = 64;
        let k = (0..=n)
            .min_by(|&a, &b| {
                let at = |k: usize| t0 + (t1 - t0) * k as f64 / n as f64;
                (image(at(a)) - x).norm().total_cmp(&(image(at(b)) - x).norm())
            })
            .unwrap_or(0);
        let h = (t1 - t0) / n as f64;
        let lo = (t0 + h * k as f64 - h).max(t0);
        let hi = (t0 + h * k as f64 + h).min(t1);
        crate::minimize::golden_section(|t| (image(t) - x).norm(), lo, hi)
    };
    let ((sa, da), (sb, db)) = (nearest(&start), nearest(&end));
    if !(da <= tol && db <= tol && (sa - sb).abs() > 1e-12 * (t1 - t0)) {
        return None;
    }
    let piece = pc.restricted(sa.min(sb), sa.max(sb));
    let piece = if sa < sb { piece } else { piece.reversed() };
    let mut off: f64 = 0.0;
    for (t, _) in piece.sample(32) {
        let x = on_patch(surface, &piece.point(t));
        if !x.coords.iter().all(|c| c.is_finite()) {
            return None;
        }
        off = off.max((curve.point(curve.closest_point(&x).t) - x).norm());
    }
    (off <= tol).then_some((piece, off)) // a NaN distance is no match either
}

/// S(u, v) of a file's parameter-space point within the patch's domain, to 1 % of its size (a
/// trim may run a little past it); a point farther out, or not finite, has no image: infinite
/// coordinates, to which no distance is small (a patch is not evaluated far outside its knots,
/// where its basis overflows).
fn on_patch(surface: &crate::Surface, q: &Point3) -> Point3 {
    let ((u0, u1), (v0, v1)) = surface.domain();
    let slack = 1e-2 * ((u1 - u0) + (v1 - v0));
    let inside = q.x >= u0 - slack && q.x <= u1 + slack && q.y >= v0 - slack && q.y <= v1 + slack;
    if !inside {
        return Point3::new(f64::INFINITY, f64::INFINITY, f64::INFINITY);
    }
    surface.point(q.x, q.y)
}

/// The parameter-space line through segment `c`, long enough to cross the patch's domain.
fn across_domain(c: &Curve, surface: &crate::Surface) -> Curve {
    let ((u0, u1), (v0, v1)) = surface.domain();
    let (a, b) = c.ends();
    let d = b - a;
    let centre = Point3::new(0.5 * (u0 + u1), 0.5 * (v0 + v1), 0.0);
    let reach = (Vector3::new(u1 - u0, v1 - v0, 0.0).norm() + (a - centre).norm()) / d.norm().max(1e-300);
    Curve::line(a - d * reach, a + d * reach)
}

/// The periods of a closed patch's parameters (0 where it is not closed).
fn periods(surface: &crate::Surface) -> (f64, f64) {
    let ((u0, u1), (v0, v1)) = surface.domain();
    let (pu, pv) = surface.periodic();
    (if pu { u1 - u0 } else { 0.0 }, if pv { v1 - v0 } else { 0.0 })
}

/// A pcurve moved by whole periods of a closed patch so that it starts where the loop's
/// previous one ends: a seam edge, used twice by its face, is at u = 0 on one use and at one
/// period on the other, and projection alone cannot tell which. Where the previous one ends at
/// a pole (the iso-line there collapses to a point: a cone's apex, a sphere's pole) the loop
/// runs along the collapsed side, so that parameter is free; it is then taken nearest the loop's
/// start, which closes a seam loop round an apex.
fn following(pc: Curve, previous_end: Point3, loop_start: Point3, surface: &crate::Surface, tol: f64) -> Curve {
    let (pu, pv) = periods(surface);
    let start = pc.ends().0;
    let shift = |d: f64, p: f64| if p > 0.0 { (d / p).round() * p } else { 0.0 };
    let at = |u: f64, v: f64| surface.point(u, v);
    let (e, ex) = (previous_end, at(previous_end.x, previous_end.y));
    let pole_u = pu > 0.0 && (at(e.x + 0.5 * pu, e.y) - ex).norm() <= tol;
    let pole_v = pv > 0.0 && (at(e.x, e.y + 0.5 * pv) - ex).norm() <= tol;
    let du = shift(if pole_u { loop_start.x } else { e.x } - start.x, pu);
    let dv = shift(if pole_v { loop_start.y } else { e.y } - start.y, pv);
    if du == 0.0 && dv == 0.0 {
        return pc;
    }
    pc.transformed(&nalgebra::Translation3::new(du, dv, 0.0).to_homogeneous())
}

/// A loop whose parameter-space image ends a whole period from where it starts: it goes round
/// the closed patch (a full circle bounding a face with no seam edge).
fn winds_round(coedges: &[RawCoedge], surface: &crate::Surface) -> bool {
    let (Some(first), Some(last)) = (coedges.first(), coedges.last()) else { return false };
    let (a, b) = (first.pcurve.ends().0, last.pcurve.ends().1);
    let (pu, pv) = periods(surface);
    (pu > 0.0 && (b.x - a.x).abs() > 0.5 * pu) || (pv > 0.0 && (b.y - a.y).abs() > 0.5 * pv)
}

/// A curve where its body is placed.
fn placed_curve(c: &Curve, placement: Option<&Matrix4<f64>>) -> Curve {
    placement.map_or_else(|| c.clone(), |m| c.transformed(m))
}

/// A face where its body is placed: the surface and the model-space curves move, the
/// parameter-space curves stay (a rigid motion keeps each point's parameters).
fn placed_face(face: &RawFace, placement: Option<&Matrix4<f64>>) -> RawFace {
    let mut out = face.clone();
    if let Some(m) = placement {
        out.surface = face.surface.transformed(m);
        for ce in out.loops.iter_mut().flat_map(|l| l.coedges.iter_mut()) {
            ce.curve = ce.curve.as_ref().map(|c| c.transformed(m));
        }
    }
    out
}

/// The kind name a face's surface is reported by.
fn surface_kind(r: &Reader, id: u64, depth: usize) -> Result<&'static str, StepError> {
    let inst = r.get(id)?;
    if depth > super::MAX_DEPTH {
        return Err(r.fail(inst, "surfaces nested too deep (a reference cycle?)"));
    }
    Ok(match inst.records[0].name.as_str() {
        "PLANE" => "plane",
        "CYLINDRICAL_SURFACE" => "cylinder",
        "CONICAL_SURFACE" => "cone",
        "SPHERICAL_SURFACE" => "sphere",
        "TOROIDAL_SURFACE" => "torus",
        "SURFACE_OF_REVOLUTION" => "revolution",
        "SURFACE_OF_LINEAR_EXTRUSION" => "extrusion",
        "RECTANGULAR_TRIMMED_SURFACE" => match r.param(inst, &inst.records[0], 1)? {
            Value::Ref(b) => return surface_kind(r, *b, depth + 1),
            _ => "nurbs",
        },
        _ => "nurbs",
    })
}
