//! Building the geometry model a case describes: a CAD file (IGES or STEP) and primitives, inside a
//! far field when one is given, with boundary tags; and the checks that need the model (face ids that exist, bodies inside the
//! far field).

use geometry::brep::{sew, RawFace};
use geometry::iges::{read_file_with, ReadOptions};
use geometry::primitives::{
    box_faces, cone_faces, cylinder_faces, sphere_faces, torus_faces, wing_faces, Naca4, WingSpec,
};
use geometry::tolerance::Tolerances;
use geometry::{Aabb, Model, Point3, Tag, Vector3};
use std::path::{Path, PathBuf};

use crate::case::{Case, FaceSelection, PrimitiveSpec, Seg};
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

/// A far field given by `size` made explicit round the bodies' box: centred on it, its radius
/// (sphere) or half-width (box) `size` times the box's largest side. Others as given.
fn sized_farfield(p: &PrimitiveSpec, bodies: &[(Vec<Seg>, Aabb)]) -> PrimitiveSpec {
    let Some(size) = p.size else { return p.clone() };
    let b = bodies.iter().fold(Aabb::empty(), |a, (_, b)| a.union(b));
    let c = nalgebra::center(&b.min, &b.max);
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

/// The model of `case`.
pub fn build(case: &Case) -> Result<Model, InputError> {
    use Seg::{Index as I, Key as K};
    let g = &case.file.geometry;
    let cad = match &g.file {
        Some(file) => {
            let path = case.folder().join(file);
            if !is_cad(&path) {
                return Err(case.error_at(&[K("geometry"), K("file")], format!("`{file}` is not a CAD file sourcegrid reads: give an IGES (.igs, .iges) or STEP (.stp, .step) file")));
            }
            let model = read_cad(&path, g.reproject_trims, g.sew_tolerance)?;
            if let Some(t) = g.sew_tolerance {
                let size = model.tolerances.model_size;
                if t > MAX_SEW_RELATIVE * size {
                    return Err(case.error_at(
                        &[K("geometry"), K("sew_tolerance")],
                        format!("sew_tolerance {t:e} is more than 1 % of the model's size ({size:.4e}): edges that far apart are not one edge (a face is missing, or the exponent is wrong)"),
                    ));
                }
            }
            Some(model)
        }
        None => None,
    };
    let built = if g.primitive.is_empty() && g.farfield.is_none() {
        None
    } else {
        let mut tags: Vec<Tag> = Vec::new();
        let mut tag_index = |name: String, bc: i32| -> usize {
            if let Some(k) = tags.iter().position(|t| t.name == name) {
                k
            } else {
                tags.push(Tag { name, bc });
                tags.len() - 1
            }
        };
        let mut faces = Vec::new();
        // The bodies (the CAD file's as one), for the check that they lie inside the far field.
        let mut bodies: Vec<(Vec<Seg>, Aabb)> = Vec::new();
        if let Some(m) = &cad {
            bodies.push((vec![K("geometry"), K("file")], m.bbox()));
        }
        for (i, p) in g.primitive.iter().enumerate() {
            let at = vec![K("geometry"), K("primitive"), I(i)];
            let t = tag_index(p.tag.clone().unwrap_or_else(|| "body".into()), p.bc.unwrap_or(BC_WALL));
            let f = primitive_faces(case, &at, p, t)?;
            bodies.push((at, f.iter().fold(Aabb::empty(), |b, f| b.union(&f.surface.bbox()))));
            faces.extend(f);
        }
        if let Some(p) = &g.farfield {
            let at = vec![K("geometry"), K("farfield")];
            let t = tag_index(p.tag.clone().unwrap_or_else(|| "farfield".into()), p.bc.unwrap_or(BC_FARFIELD));
            let p = &sized_farfield(p, &bodies);
            let f = primitive_faces(case, &at, p, t)?;
            let outer = f.iter().fold(Aabb::empty(), |b, f| b.union(&f.surface.bbox()));
            // A body must lie inside the far field (checked on boxes: a body poking out of it
            // leaves no valid domain).
            for (at, b) in &bodies {
                let inside = (0..3).all(|k| b.min[k] > outer.min[k] && b.max[k] < outer.max[k]);
                if !inside {
                    return Err(case.error_at(
                        at,
                        "this body is not inside the farfield: the domain is the farfield minus the bodies",
                    ));
                }
            }
            faces.extend(f);
        }
        let size = RawFace::extent(&faces).diagonal();
        Some(sew(faces, tags, Tolerances::for_model(size, None), "model", Vec::new()))
    };
    // The CAD file's faces first (numbered as `inspect` numbers the file's), then the built ones.
    let mut model = match (cad, built) {
        (Some(c), Some(b)) => c.with(b),
        (Some(m), None) | (None, Some(m)) => m,
        (None, None) => {
            return Err(case.error_at(&[K("geometry")], "no geometry: give a CAD `file`, primitives or a `farfield`"))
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
                model.tags.push(Tag { name: t.name.clone(), bc });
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
            FaceSelection::Named(name) if name == "all" || model.tags.iter().any(|t| &t.name == name) => Ok(()),
            FaceSelection::Named(name) => {
                let names: Vec<&str> = model.tags.iter().map(|t| t.name.as_str()).collect();
                Err(case.error_at(&at, format!("no face is tagged `{name}`; tags: {} (or \"all\")", names.join(", "))))
            }
            FaceSelection::Names(list) => {
                for (k, name) in list.iter().enumerate() {
                    if !model.tags.iter().any(|t| &t.name == name) {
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
        if let Some(sel) = &s.faces {
            check_selection(sel, vec![K("source"), I(i), K("faces")])?;
        }
    }
    if let Some(l) = &case.file.layers {
        check_selection(&l.faces, vec![K("layers"), K("faces")])?;
    }
    Ok(model)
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
    let p = |x: &Point3| format!("({:.6}, {:.6}, {:.6})", x.x, x.y, x.z);
    let mut lines = Vec::new();
    for (i, o) in open.iter().enumerate().take(LISTED_OPEN_EDGES) {
        let faces: Vec<String> = o.faces.iter().map(|f| (f.0 + 1).to_string()).collect();
        let uses =
            if o.faces.len() == 1 { format!("face {}", faces[0]) } else { format!("faces {}", faces.join(", ")) };
        let near = match gaps[i] {
            Some(g) => format!(", {g:.3e} from the nearest other open edge"),
            None => String::new(),
        };
        lines.push(format!(
            "edge {} of {uses}, from {} to {}, length {:.3e}{near}",
            o.edge.0 + 1,
            p(&o.ends[0]),
            p(&o.ends[1]),
            o.length
        ));
    }
    if open.len() > LISTED_OPEN_EDGES {
        lines.push(format!("and {} more", open.len() - LISTED_OPEN_EDGES));
    }
    // Gaps no wider than SMALL_GAP of the model: edges that meet only to a looser tolerance.
    let widest = gaps.iter().map(|g| g.unwrap_or(f64::INFINITY)).fold(0.0, f64::max);
    let hint = if case.file.geometry.file.is_some() && widest > 0.0 && widest <= SMALL_GAP * model.tolerances.model_size
    {
        format!(
            "; every open edge lies within {widest:.3e} of another, so a looser sewing tolerance joins them: `[geometry] sew_tolerance = {:.1e}`",
            2.0 * widest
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
