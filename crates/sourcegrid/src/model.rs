//! Building the geometry model a case describes: a CAD file (IGES or STEP) and primitives, inside a
//! far field when one is given, with boundary tags; and the checks that need the model (face ids that exist, bodies inside the
//! far field).

use geometry::brep::{sew, OpenEdge, Plane, RawFace};
use geometry::iges::{read_file_with, ReadOptions};
use geometry::primitives::{
    box_faces, cone_faces, cylinder_faces, half_box_faces, half_sphere_faces, sphere_faces, torus_faces, wing_faces,
    HalfTags, Naca4, Side, WingSpec,
};
use geometry::tolerance::Tolerances;
use geometry::{Aabb, Model, Point3, Tag, Vector3};
use std::path::{Path, PathBuf};

use crate::case::{CadEntry, Case, FaceSelection, PrimitiveSpec, Seg, SourceSpec, SurfaceSpec, BOX_SIDES};
use crate::error::InputError;

/// Default BC numbers (FUN3D's): viscous wall for bodies, far field for the outer boundary.
pub const BC_WALL: i32 = 4000;
/// FUN3D far-field (Riemann) boundary.
pub const BC_FARFIELD: i32 = 5000;

fn primitive_faces(case: &Case, at: &[Seg], p: &PrimitiveSpec, tag: usize) -> Result<Vec<RawFace>, InputError> {
    let pt = |v: Option<[f64; 3]>| Point3::from(v.unwrap_or([0.0; 3]));
    let r = p.radius.map(|r| r.ends()).unwrap_or([0.0; 2]);
    let result = match p.kind.as_str() {
        "sphere" => sphere_faces(pt(p.center), r[0], tag),
        "torus" => torus_faces(
            pt(p.center),
            Vector3::from(p.axis.unwrap_or([0.0, 0.0, 1.0])),
            p.major_radius.unwrap_or(0.0),
            p.minor_radius.unwrap_or(0.0),
            tag,
        ),
        "box" => box_faces(pt(p.min), pt(p.max), tag),
        "cylinder" => cylinder_faces(pt(p.end1), pt(p.end2), r[0], tag),
        "cone" => cone_faces(pt(p.end1), pt(p.end2), r[0], r[1], tag),
        "wing" => {
            let section = Naca4::parse(p.naca.as_deref().unwrap_or("")).map_err(|e| {
                let key: Vec<Seg> = at.iter().cloned().chain([Seg::Key("naca")]).collect();
                case.error_at(&key, e.to_string())
            })?;
            let root = p.root_chord.unwrap_or(0.0);
            let spec = WingSpec {
                section,
                root_chord: root,
                tip_chord: p.tip_chord.unwrap_or(root),
                span: p.span.unwrap_or(0.0),
                sweep_deg: p.sweep_deg.unwrap_or(0.0),
                origin: p.origin.unwrap_or([0.0; 3]),
            };
            wing_faces(&spec, tag)
        }
        _ => unreachable!("kinds are checked when the case is loaded"),
    };
    result.map_err(|e| case.error_at(at, e.to_string()))
}

/// The CAD formats read, by extension: IGES or STEP.
fn cad_kind(path: &Path) -> Option<&'static str> {
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("igs" | "iges") => Some("iges"),
        Some("stp" | "step" | "p21") => Some("step"),
        _ => None,
    }
}

/// Whether `path` names a CAD file (IGES or STEP, by its extension).
pub fn is_cad(path: &Path) -> bool {
    cad_kind(path).is_some()
}

/// The sewn model of a CAD file: IGES (`reproject_trims` recomputes its trimming curves) or STEP,
/// sewn to `sew_tolerance` when given (else the file's own).
pub fn read_cad(path: &Path, reproject_trims: bool, sew_tolerance: Option<f64>) -> Result<Model, InputError> {
    let error = |file: Option<PathBuf>, line: usize, message: String| InputError {
        file: file.unwrap_or(path.to_path_buf()),
        line,
        column: 0,
        key: String::new(),
        message,
        snippet: None,
    };
    match cad_kind(path) {
        Some("step") => geometry::step::read_file_with(path, geometry::step::ReadOptions { sew_tolerance })
            .map(|imp| imp.model)
            .map_err(|e| {
                let at = e.id.map(|i| format!("#{i}: ")).unwrap_or_default();
                error(e.file, e.line, format!("{at}{}", e.message))
            }),
        _ => read_file_with(path, ReadOptions { reproject_trims, sew_tolerance })
            .map(|imp| imp.model)
            .map_err(|e| error(e.file, e.line, e.message)),
    }
}

/// Tags of a domain being built, merged by name (a tag given twice keeps the first non-zero BC).
#[derive(Default)]
struct TagList(Vec<Tag>);

impl TagList {
    fn index(&mut self, tag: Tag) -> usize {
        match self.0.iter().position(|t| t.name == tag.name) {
            Some(k) => {
                if self.0[k].bc == 0 {
                    self.0[k].bc = tag.bc;
                }
                k
            }
            None => {
                self.0.push(tag);
                self.0.len() - 1
            }
        }
    }
}

/// A body of the domain: a CAD file's model (or the primitives' faces, sewn), where the case
/// writes it, and for each of its faces the number its file gives it.
struct Part {
    at: Vec<Seg>,
    /// The file's path as the case gives it, or "the primitives".
    label: String,
    model: Model,
    file_ids: Vec<usize>,
}

impl Part {
    /// `face N of FILE`, by the file's numbering.
    fn face(&self, f: geometry::FaceId) -> String {
        format!("face {} of {}", self.file_ids[f.index()], self.label)
    }

    /// This part with only the faces for which `keep` holds, sewn again on their own.
    fn keeping(self, keep: impl Fn(geometry::FaceId) -> bool) -> Part {
        let m = &self.model;
        let kept: Vec<usize> =
            (0..m.faces.len()).filter(|&i| keep(geometry::FaceId(i as u32))).map(|i| self.file_ids[i]).collect();
        let raw = m.to_raw(keep);
        let model = sew(raw, m.tags.clone(), m.tolerances, &m.units, m.notes.clone());
        Part { model, file_ids: kept, ..self }
    }
}

/// One CAD file of the case, sewn; with `faces`, only those faces (sewn again on their own).
fn read_part(case: &Case, entry: &CadEntry) -> Result<Part, InputError> {
    use Seg::{Index as I, Key as K};
    let g = &case.file.geometry;
    let path = case.folder().join(entry.path);
    if !is_cad(&path) {
        return Err(case.error_at(
            &entry.path_at(),
            format!(
                "`{}` is not a CAD file sourcegrid reads: give an IGES (.igs, .iges) or STEP (.stp, .step) file",
                entry.path
            ),
        ));
    }
    let mut model = read_cad(&path, g.reproject_trims, g.sew_tolerance)?;
    if g.sew_tolerance.is_none() {
        if let Some(looser) = looser_sewing(&model) {
            let again = read_cad(&path, g.reproject_trims, Some(looser.tolerance))?;
            if let Some(note) = looser.note(&model, &again, entry.path) {
                model = again;
                model.notes.push(note);
            }
        }
    }
    if let Some(t) = g.sew_tolerance {
        let size = model.tolerances.model_size;
        if t > MAX_SEW_RELATIVE * size {
            return Err(case.error_at(
                &[K("geometry"), K("sew_tolerance")],
                format!("sew_tolerance {t:e} is more than 1 % of the model's size ({size:.4e}): edges that far apart are not one edge (a face is missing, or the exponent is wrong)"),
            ));
        }
    }
    let file_ids = (1..=model.faces.len()).collect();
    let part = Part { at: entry.at.clone(), label: entry.path.to_string(), model, file_ids };
    let Some(ids) = entry.faces else { return Ok(part) };
    let mut keep = vec![false; part.model.faces.len()];
    for (k, &id) in ids.iter().enumerate() {
        if id as usize > keep.len() {
            let at: Vec<Seg> = entry.at.iter().cloned().chain([K("faces"), I(k)]).collect();
            return Err(
                case.error_at(&at, format!("face {id} does not exist: {} has faces 1 to {}", entry.path, keep.len()))
            );
        }
        keep[id as usize - 1] = true;
    }
    Ok(part.keeping(|f| keep[f.index()]))
}

/// Several files name their faces' tags alike (`face1`, … by default): each file's default tags
/// take its name (`wing_face1`), so that faces of different files stay apart.
fn distinct_default_tags(parts: &mut [Part]) {
    if parts.len() < 2 {
        return;
    }
    for p in parts {
        let stem = Path::new(&p.label).file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        for t in &mut p.model.tags {
            let default =
                t.name.strip_prefix("face").is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()));
            if default {
                t.name = format!("{stem}_{}", t.name);
            }
        }
    }
}

/// The far field's tags, one per box side (x−, x+, y−, y+, z−, z+; a sphere's one tag six
/// times), all in the group `tag` (default `farfield`). A side named in `tags` takes that name;
/// the others the `tag` when it is given, else `farfield_xmin` … — so a box far field reaches a
/// solver as six named patches unless its one `tag` asks for one.
fn farfield_tags(p: &PrimitiveSpec, tags: &mut TagList) -> [usize; 6] {
    let base = p.tag.clone().unwrap_or_else(|| "farfield".into());
    let bc = p.bc.unwrap_or(BC_FARFIELD);
    if p.kind != "box" {
        return [tags.index(Tag::new(base, bc)); 6];
    }
    BOX_SIDES.map(|side| {
        let name = match (p.tags.as_ref().and_then(|t| t.get(side)), &p.tag) {
            (Some(name), _) => name.clone(),
            (None, Some(tag)) => tag.clone(),
            (None, None) => format!("{base}_{side}"),
        };
        let group = (name != base).then(|| base.clone());
        tags.index(Tag { name, bc, group })
    })
}

/// A far field given by `size` made explicit round the bodies' box: centred on it (on the
/// symmetry plane when there is one), its radius (sphere) or half-width (box) `size` times the
/// box's largest side. Others as given.
fn sized_farfield(p: &PrimitiveSpec, bodies: &[(Vec<Seg>, Aabb)], plane: Option<&Plane>) -> PrimitiveSpec {
    let Some(size) = p.size else { return p.clone() };
    let b = bodies.iter().fold(Aabb::empty(), |a, (_, b)| a.union(b));
    let mut c = nalgebra::center(&b.min, &b.max);
    if let Some(plane) = plane {
        c[plane.axis] = plane.value;
    }
    let h = size * (0..3).map(|k| b.max[k] - b.min[k]).fold(0.0, f64::max);
    let mut out = p.clone();
    match p.kind.as_str() {
        "sphere" => {
            out.center = Some(c.into());
            out.radius = Some(crate::case::OneOrTwo::One(h));
        }
        _ => {
            out.min = Some([c.x - h, c.y - h, c.z - h]);
            out.max = Some([c.x + h, c.y + h, c.z + h]);
        }
    }
    out
}

/// A body must lie inside the far field (checked on boxes: a body poking out of it leaves no
/// valid domain); on a symmetry plane's side it may touch the plane.
fn check_inside(
    case: &Case,
    bodies: &[(Vec<Seg>, Aabb)],
    outer: &Aabb,
    cut: Option<(&Plane, Side)>,
) -> Result<(), InputError> {
    for (at, b) in bodies {
        let inside = (0..3).all(|k| match cut {
            Some((plane, Side::Above)) if plane.axis == k => b.max[k] < outer.max[k],
            Some((plane, Side::Below)) if plane.axis == k => b.min[k] > outer.min[k],
            _ => b.min[k] > outer.min[k] && b.max[k] < outer.max[k],
        });
        if !inside {
            return Err(
                case.error_at(at, "this body is not inside the farfield: the domain is the farfield minus the bodies")
            );
        }
    }
    Ok(())
}

/// The model of `case`.
pub fn build(case: &Case) -> Result<Model, InputError> {
    use Seg::{Index as I, Key as K};
    let g = &case.file.geometry;
    let entries = g.files();
    let mut parts = Vec::new();
    for e in &entries {
        parts.push(read_part(case, e)?);
    }
    distinct_default_tags(&mut parts);
    // The bodies, for the checks that they lie inside the far field and on one side of a plane.
    let mut bodies: Vec<(Vec<Seg>, Aabb)> = parts.iter().map(|p| (p.at.clone(), p.model.bbox())).collect();
    let mut tags = TagList::default();
    let mut faces = Vec::new();
    for (i, p) in g.primitive.iter().enumerate() {
        let at = vec![K("geometry"), K("primitive"), I(i)];
        let t = tags.index(Tag::new(p.tag.clone().unwrap_or_else(|| "body".into()), p.bc.unwrap_or(BC_WALL)));
        let f = primitive_faces(case, &at, p, t)?;
        bodies.push((at, RawFace::extent(&f)));
        faces.extend(f);
    }
    let mut model = match g.symmetry_plane() {
        Some(plane) => symmetric_domain(case, &plane, parts, faces, tags, &bodies)?,
        None => {
            if let Some(p) = &g.farfield {
                let at = vec![K("geometry"), K("farfield")];
                let sides = farfield_tags(p, &mut tags);
                let mut f = primitive_faces(case, &at, &sized_farfield(p, &bodies, None), sides[0])?;
                if p.kind == "box" {
                    f.iter_mut().zip(sides).for_each(|(f, t)| f.tag = t);
                }
                check_inside(case, &bodies, &RawFace::extent(&f), None)?;
                faces.extend(f);
            }
            // The CAD files' faces first (numbered as `inspect` numbers the files'), then the built
            // ones: the parts lie apart, so each keeps its own sewing.
            let built = (!faces.is_empty()).then(|| {
                let size = RawFace::extent(&faces).diagonal();
                sew(faces, tags.0, Tolerances::for_model(size, None), "model", Vec::new())
            });
            match parts.into_iter().map(|p| p.model).chain(built).reduce(Model::with) {
                Some(m) => m,
                None => {
                    return Err(
                        case.error_at(&[K("geometry")], "no geometry: give a CAD `file`, primitives or a `farfield`")
                    )
                }
            }
        }
    };
    // [[geometry.tag]]: rename faces by id.
    for (i, t) in g.tag.iter().enumerate() {
        for (k, &id) in t.faces.iter().enumerate() {
            if id as usize > model.faces.len() {
                return Err(case.error_at(
                    &[K("geometry"), K("tag"), I(i), K("faces"), I(k)],
                    format!("face {id} does not exist: the model has faces 1 to {}", model.faces.len()),
                ));
            }
        }
        let bc = t.bc.unwrap_or(0);
        let idx = match model.tags.iter().position(|x| x.name == t.name) {
            Some(k) => {
                if t.bc.is_some() {
                    model.tags[k].bc = bc;
                }
                k
            }
            None => {
                model.tags.push(Tag::new(t.name.clone(), bc));
                model.tags.len() - 1
            }
        };
        for &id in &t.faces {
            model.faces[id as usize - 1].tag = idx;
        }
    }
    // Drop tags no face uses any more (IGES files start with one per face).
    let used: Vec<bool> = (0..model.tags.len()).map(|k| model.faces.iter().any(|f| f.tag == k)).collect();
    let mut remap = vec![usize::MAX; model.tags.len()];
    let mut kept = Vec::new();
    for (k, t) in model.tags.iter().enumerate() {
        if used[k] {
            remap[k] = kept.len();
            kept.push(t.clone());
        }
    }
    model.tags = kept;
    for f in &mut model.faces {
        f.tag = remap[f.tag];
    }
    // Face selections of sources and layers.
    let check_selection = |sel: &FaceSelection, at: Vec<Seg>| -> Result<(), InputError> {
        match sel {
            FaceSelection::Ids(ids) => {
                for (k, &id) in ids.iter().enumerate() {
                    if id as usize > model.faces.len() {
                        let mut key = at.clone();
                        key.push(I(k));
                        return Err(case.error_at(
                            &key,
                            format!("face {id} does not exist: the model has faces 1 to {}", model.faces.len()),
                        ));
                    }
                }
                Ok(())
            }
            FaceSelection::Named(name) if name == "all" || model.tags.iter().any(|t| t.answers_to(name)) => Ok(()),
            FaceSelection::Named(name) => {
                let names: Vec<&str> = model.tags.iter().map(|t| t.name.as_str()).collect();
                Err(case.error_at(&at, format!("no face is tagged `{name}`; tags: {} (or \"all\")", names.join(", "))))
            }
            FaceSelection::Names(list) => {
                for (k, name) in list.iter().enumerate() {
                    if !model.tags.iter().any(|t| t.answers_to(name)) {
                        let names: Vec<&str> = model.tags.iter().map(|t| t.name.as_str()).collect();
                        let mut key = at.clone();
                        key.push(I(k));
                        return Err(
                            case.error_at(&key, format!("no face is tagged `{name}`; tags: {}", names.join(", ")))
                        );
                    }
                }
                Ok(())
            }
        }
    };
    for (i, s) in case.file.sources.iter().enumerate() {
        if let SourceSpec::Surface(SurfaceSpec { faces: Some(sel), .. }) = s {
            check_selection(sel, vec![K("source"), I(i), K("faces")])?;
        }
    }
    if let Some(l) = &case.file.layers {
        check_selection(&l.faces, vec![K("layers"), K("faces")])?;
    }
    Ok(model)
}

/// FUN3D's symmetry BCs: 6661 for a plane x = const, 6662 for y, 6663 for z.
pub fn bc_symmetry(plane: &Plane) -> i32 {
    6661 + plane.axis as i32
}

/// Points of each edge tested against the symmetry plane's other side, and the (u, v) grid of
/// each face reaching across the plane whose points in the face are tested.
const EDGE_SAMPLES: usize = 8;
const FACE_SAMPLES: usize = 8;

/// The first point of `part` beyond `plane` on the other side from `side` by more than `tol`:
/// on an edge, or inside a face whose surface reaches across (its points on an (u, v) grid that
/// lie in the trimmed face).
fn point_across(part: &Part, plane: &Plane, side: Side, tol: f64) -> Option<Point3> {
    let m = &part.model;
    let beyond = |p: &Point3| plane.distance(p) * side.sign() < -tol;
    let on_edges = (0..m.edges.len()).flat_map(|e| {
        (0..=EDGE_SAMPLES).map(move |k| m.edge_point(geometry::brep::EdgeId(e as u32), k as f64 / EDGE_SAMPLES as f64))
    });
    if let Some(p) = on_edges.into_iter().find(|p| beyond(p)) {
        return Some(p);
    }
    for f in &m.faces {
        let b = f.surface.bbox();
        if !beyond(&b.min) && !beyond(&b.max) {
            continue;
        }
        let ((u0, u1), (v0, v1)) = f.surface.domain();
        for i in 0..FACE_SAMPLES {
            for j in 0..FACE_SAMPLES {
                let (u, v) = (
                    u0 + (u1 - u0) * (i as f64 + 0.5) / FACE_SAMPLES as f64,
                    v0 + (v1 - v0) * (j as f64 + 0.5) / FACE_SAMPLES as f64,
                );
                let p = f.surface.point(u, v);
                if beyond(&p) && f.contains_uv(u, v, 16) {
                    return Some(p);
                }
            }
        }
    }
    None
}

/// The side of `plane` the bodies lie on: their boxes' centre's side; every part's edges and
/// faces must lie within the sewing tolerance `tol` of that side. Without bodies, the side above
/// the plane.
fn side_of(
    case: &Case,
    plane: &Plane,
    parts: &[Part],
    bodies: &[(Vec<Seg>, Aabb)],
    tol: f64,
) -> Result<Side, InputError> {
    if bodies.is_empty() {
        return Ok(Side::Above);
    }
    let all = bodies.iter().fold(Aabb::empty(), |a, (_, b)| a.union(b));
    let side = if plane.distance(&nalgebra::center(&all.min, &all.max)) >= 0.0 { Side::Above } else { Side::Below };
    for p in parts {
        if let Some(x) = point_across(p, plane, side, tol) {
            return Err(case.error_at(
                &p.at,
                format!(
                    "this body crosses the symmetry plane {}: it reaches ({:.6}, {:.6}, {:.6}) on the other side, and a half model lies on one side of its plane",
                    plane.name(),
                    x.x,
                    x.y,
                    x.z
                ),
            ));
        }
    }
    Ok(side)
}

/// The part without its faces lying in the plane (a closed half body's root cap): the plane's
/// face takes their place, their loops becoming free loops on it. Each is said in a note.
fn without_faces_on(part: Part, plane: &Plane) -> Part {
    let on = part.model.faces_on(plane);
    if on.is_empty() {
        return part;
    }
    let said: Vec<String> = on.iter().map(|&f| part.face(f)).collect();
    let mut out = part.keeping(|f| !on.contains(&f));
    out.model.notes.push(format!(
        "{} lie(s) on the symmetry plane {}: left out, the plane's face takes their place",
        said.join(", "),
        plane.name()
    ));
    out
}

/// The free loops of `part` on the plane, or the refusal naming what keeps them from closing it.
fn loops_on(case: &Case, part: &Part, plane: &Plane) -> Result<Vec<Vec<geometry::Curve>>, InputError> {
    let m = &part.model;
    let free = m.free_loops_on(plane);
    let tol = m.tolerances.sew;
    let refuse = |what: String| case.error_at(&part.at, what);
    if !free.non_manifold.is_empty() {
        let lines = open_edge_lines(&free.non_manifold, &vec![None; free.non_manifold.len()], &|f| part.face(f), false);
        return Err(refuse(format!(
            "{} edge(s) are used by more than two faces, so the model bounds no domain (a face given twice?): {}",
            free.non_manifold.len(),
            lines.join("; ")
        )));
    }
    if !free.off_plane.is_empty() {
        let lines = open_edge_lines(&free.off_plane, &vec![None; free.off_plane.len()], &|f| part.face(f), false);
        return Err(refuse(format!(
            "the model is open off the symmetry plane {}: {} open edge(s) do not lie on it (sewing tolerance {tol:.3e}): {}",
            plane.name(),
            free.off_plane.len(),
            lines.join("; ")
        )));
    }
    if let Some(p) = free.branch_points.first() {
        return Err(refuse(format!(
            "the model's open edges on the symmetry plane {} do not form closed loops: at ({:.6}, {:.6}, {:.6}) other than two of them meet",
            plane.name(),
            p.x,
            p.y,
            p.z
        )));
    }
    Ok(free.loops)
}

/// A half model closed by its symmetry plane: the far field cut by the plane, the plane's face
/// with every body's free loops on it cut out, and the bodies' faces, all sewn into one model
/// (the bodies touch the plane's face, so they are sewn again with it, to the largest of their
/// sewing tolerances). The primitives are sewn as one more body first.
fn symmetric_domain(
    case: &Case,
    plane: &Plane,
    mut parts: Vec<Part>,
    faces: Vec<RawFace>,
    mut tags: TagList,
    bodies: &[(Vec<Seg>, Aabb)],
) -> Result<Model, InputError> {
    use Seg::Key as K;
    let g = &case.file.geometry;
    let files = parts.len();
    if !faces.is_empty() {
        let size = RawFace::extent(&faces).diagonal();
        let model = sew(faces, tags.0.clone(), Tolerances::for_model(size, None), "model", Vec::new());
        let file_ids = (1..=model.faces.len()).collect();
        parts.push(Part { at: vec![K("geometry"), K("primitive")], label: "the primitives".into(), model, file_ids });
    }
    let sew_tol = parts.iter().map(|p| p.model.tolerances.sew).fold(0.0, f64::max);
    let extent = bodies.iter().fold(Aabb::empty(), |a, (_, b)| a.union(b)).diagonal();
    let side = side_of(case, plane, &parts, bodies, if sew_tol > 0.0 { sew_tol } else { 1e-9 * extent })?;
    let parts: Vec<Part> = parts.into_iter().map(|p| without_faces_on(p, plane)).collect();
    let mut holes = Vec::new();
    for p in &parts {
        holes.extend(loops_on(case, p, plane)?);
    }
    let Some(p) = &g.farfield else {
        return Err(case.error_at(
            &[K("geometry"), K("symmetry")],
            "a symmetry plane cuts the far field in half, and there is none",
        ));
    };
    let at = vec![K("geometry"), K("farfield")];
    // The box side the plane replaces takes no name.
    let cut = BOX_SIDES[side.cut_box_side(plane)];
    if p.kind == "box" && p.tags.as_ref().is_some_and(|t| t.contains_key(cut)) {
        return Err(case.error_at(
            &[K("geometry"), K("farfield"), K("tags")],
            format!(
                "the side `{cut}` is cut away by the symmetry plane {} (the plane's face replaces it): name the others",
                plane.name()
            ),
        ));
    }
    let half =
        HalfTags { sides: farfield_tags(p, &mut tags), plane: tags.index(Tag::new("symmetry", bc_symmetry(plane))) };
    let p = sized_farfield(p, bodies, Some(plane));
    let pt = |v: Option<[f64; 3]>| Point3::from(v.unwrap_or([0.0; 3]));
    let far = match p.kind.as_str() {
        "sphere" => {
            let r = p.radius.map(|r| r.ends()[0]).unwrap_or(0.0);
            half_sphere_faces(pt(p.center), r, plane, side, &holes, half)
        }
        _ => half_box_faces(pt(p.min), pt(p.max), plane, side, &holes, half),
    }
    .map_err(|e| case.error_at(&at, e.to_string()))?;
    check_inside(case, bodies, &RawFace::extent(&far), Some((plane, side)))?;
    let mut raw = Vec::new();
    let mut notes = Vec::new();
    for part in &parts {
        let m = &part.model;
        let map: Vec<usize> = m.tags.iter().map(|t| tags.index(t.clone())).collect();
        raw.extend(m.to_raw(|_| true).into_iter().map(|mut f| {
            f.tag = map[f.tag];
            f
        }));
        notes.extend(m.notes.iter().cloned());
    }
    raw.extend(far);
    let (tolerances, units) = match parts.first().filter(|_| files > 0) {
        Some(p) => (p.model.tolerances.with_sew(Some(sew_tol)), p.model.units.clone()),
        None => (Tolerances::for_model(RawFace::extent(&raw).diagonal(), None), "model".to_string()),
    };
    Ok(sew(raw, tags.0, tolerances, &units, notes))
}

/// A looser sewing of a file whose edges do not meet to its own tolerance: when every open
/// edge lies within [`SMALL_GAP`] of the model size of another, twice the widest gap.
struct LooserSewing {
    tolerance: f64,
    widest: f64,
    /// The open edges' numbers and gaps before.
    open: Vec<(usize, f64)>,
}

/// The looser sewing that may close `model`, if its open edges are all small gaps.
fn looser_sewing(model: &Model) -> Option<LooserSewing> {
    let open = model.open_edges();
    if open.is_empty() || open.len() > MAX_GAP_EDGES {
        return None;
    }
    let gaps = model.open_edge_gaps(&open, GAP_SAMPLES, GAP_SEGMENTS);
    let gaps: Vec<f64> = gaps.into_iter().collect::<Option<_>>()?;
    let widest = gaps.iter().copied().fold(0.0, f64::max);
    let size = model.tolerances.model_size;
    (widest > 0.0 && widest <= SMALL_GAP * size).then(|| LooserSewing {
        tolerance: (2.0 * widest).max(model.tolerances.sew),
        widest,
        open: open.iter().zip(&gaps).map(|(o, &g)| (o.edge.0 as usize + 1, g)).collect(),
    })
}

impl LooserSewing {
    /// The note on the sewing taken, when `again` (sewn looser) has fewer open edges than
    /// `first`: the tolerances, the widest gap closed and the edges joined.
    fn note(&self, first: &Model, again: &Model, file: &str) -> Option<String> {
        let left = again.open_edges().len();
        if left >= self.open.len() {
            return None;
        }
        let edges: Vec<String> = self.open.iter().map(|(e, g)| format!("{e} ({g:.2e})")).collect();
        Some(format!(
            "{file}: its edges do not all meet to its own sewing tolerance {:.3e}; sewn again at {:.3e} (twice the widest gap, {:.3e}, within {SMALL_GAP:e} of the model size; `[geometry] sew_tolerance` overrides): {} open edges joined — edges (gap) {} — {left} left open",
            first.tolerances.sew,
            self.tolerance,
            self.widest,
            self.open.len() - left,
            edges.join(", ")
        ))
    }
}

/// The largest `sew_tolerance` taken, as a fraction of the model size.
const MAX_SEW_RELATIVE: f64 = 1e-2;

/// Open edges a refusal lists one by one (the rest are counted).
const LISTED_OPEN_EDGES: usize = 8;

/// The widest gap between open edges (fraction of the model size) that a sewing tolerance is
/// suggested for; wider ones are missing faces, not loose edges.
const SMALL_GAP: f64 = 1e-3;

/// Points of an open edge measured for its gap to the others, and the segments each other open
/// edge is drawn with to find its nearest part (the distance is then to the curve itself).
const GAP_SAMPLES: usize = 8;
const GAP_SEGMENTS: usize = 64;

/// Beyond this many open edges their gaps are not measured (a bag of faces, not a few loose
/// edges: the message lists them without).
const MAX_GAP_EDGES: usize = 400;

/// One line per open edge (the first [`LISTED_OPEN_EDGES`], then a count): its number, faces,
/// ends, length and, when measured, its gap to the nearest other open edge.
fn open_edge_lines(
    open: &[OpenEdge],
    gaps: &[Option<f64>],
    face: &dyn Fn(geometry::FaceId) -> String,
    numbered: bool,
) -> Vec<String> {
    let p = |x: &Point3| format!("({:.6}, {:.6}, {:.6})", x.x, x.y, x.z);
    let mut lines = Vec::new();
    for (i, o) in open.iter().enumerate().take(LISTED_OPEN_EDGES) {
        let uses: Vec<String> = o.faces.iter().map(|&f| face(f)).collect();
        let uses = uses.join(", ");
        let near = match gaps[i] {
            Some(g) => format!(", {g:.3e} from the nearest other open edge"),
            None => String::new(),
        };
        lines.push(format!(
            "{} of {uses}, from {} to {}, length {:.3e}{near}",
            if numbered { format!("edge {}", o.edge.0 + 1) } else { "an edge".to_string() },
            p(&o.ends[0]),
            p(&o.ends[1]),
            o.length
        ));
    }
    if open.len() > LISTED_OPEN_EDGES {
        lines.push(format!("and {} more", open.len() - LISTED_OPEN_EDGES));
    }
    lines
}

/// The coordinate plane all of `open` lie on (within the sewing tolerance, at five points each),
/// when there is one: a half model given without its symmetry plane.
fn common_plane(model: &Model, open: &[OpenEdge]) -> Option<Plane> {
    let tol = model.tolerances.sew;
    let first = open.first()?.ends[0];
    (0..3).find_map(|axis| {
        let value = if first[axis].abs() <= tol { 0.0 } else { first[axis] };
        let plane = Plane { axis, value };
        let on = open
            .iter()
            .all(|o| (0..=4).all(|k| plane.distance(&model.edge_point(o.edge, k as f64 / 4.0)).abs() <= tol));
        on.then_some(plane)
    })
}

/// A grid's domain needs a closed boundary: a model with open edges (used by one face, or by
/// more than two) is refused before any grid is made, each edge named with its faces, its ends
/// and its length, and the gap to the nearest other open edge (gaps within a few sewing
/// tolerances are a file whose edges do not meet to its own tolerance; large ones a missing
/// face). Without this the surface stage meshes the open boundary and the volume front runs
/// for minutes before it fails.
pub fn require_closed(case: &Case, model: &Model) -> Result<(), InputError> {
    let open = model.open_edges();
    if open.is_empty() {
        return Ok(());
    }
    let gaps = if open.len() <= MAX_GAP_EDGES {
        model.open_edge_gaps(&open, GAP_SAMPLES, GAP_SEGMENTS)
    } else {
        vec![None; open.len()]
    };
    let lines = open_edge_lines(&open, &gaps, &|f| format!("face {}", f.0 + 1), true);
    // Gaps no wider than SMALL_GAP of the model: edges that meet only to a looser tolerance.
    let widest = gaps.iter().map(|g| g.unwrap_or(f64::INFINITY)).fold(0.0, f64::max);
    let hint = if case.file.geometry.file.is_some() && widest > 0.0 && widest <= SMALL_GAP * model.tolerances.model_size
    {
        format!(
            "; every open edge lies within {widest:.3e} of another, so a looser sewing tolerance joins them: `[geometry] sew_tolerance = {:.1e}`",
            2.0 * widest
        )
    } else if let Some(plane) = common_plane(model, &open).filter(|_| case.file.geometry.symmetry.is_none()) {
        let text = format!("{}={}", ["x", "y", "z"][plane.axis], plane.value);
        format!(
            "; every open edge lies on the plane {}: a half model closes on its symmetry plane with `[geometry] symmetry = \"{text}\"` and a `farfield`",
            plane.name()
        )
    } else {
        String::new()
    };
    let at = if case.file.geometry.file.is_some() {
        vec![Seg::Key("geometry"), Seg::Key("file")]
    } else {
        vec![Seg::Key("geometry")]
    };
    Err(case.error_at(
        &at,
        format!(
            "the model is not closed, so it bounds no domain to mesh: {} open edge(s) (sewing tolerance {:.3e}): {} \
             (edge and face numbers as `sourcegrid inspect` lists them; a face missing from the file, or edges that do not meet to its tolerance){hint}",
            open.len(),
            model.tolerances.sew,
            lines.join("; ")
        ),
    ))
}
