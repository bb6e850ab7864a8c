//! The sizing field of a case: the case file's `[sizing]` and `[[source]]` tables turned into
//! the `sizing` crate's parameters and sources, with the defaults of SPEC §2 resolved against the
//! model, and the library's complaints mapped back to the case file's line and key.

use geometry::brep::EdgeId;
use geometry::{FaceId, Model, Point3, Surface, Vector3};
use sizing::{
    BoxMode, Direction, SizingError, SizingField, SizingParams, Source, Stretch, SurfaceOptions, SurfaceSource,
};

use crate::case::{Case, FaceSelection, Seg, SourceSpec, StretchSpec, SurfaceSpec};
use crate::error::InputError;

/// Δs_max when the case does not set it: a tenth of the model's diagonal.
pub const DEFAULT_MAX_FRACTION: f64 = 0.1;
/// Δs_min when the case does not set it: 10⁻³ of the model's diagonal, or the smallest spacing
/// a source prescribes if that is smaller (a prescribed spacing is never clamped by a default).
pub const DEFAULT_MIN_FRACTION: f64 = 1e-3;

fn p3(a: [f64; 3]) -> Point3 {
    Point3::new(a[0], a[1], a[2])
}

/// The sizing field of the case file at `path` (its model built for it): for the commands that
/// measure or draw a grid in a case's metric (`check --case`, `render --case`).
pub fn of_case_file(path: &std::path::Path) -> Result<SizingField, crate::error::Failure> {
    of_case(&Case::load(path)?)
}

/// The sizing field of `case` (its model built for it).
pub fn of_case(case: &Case) -> Result<SizingField, crate::error::Failure> {
    let model = crate::model::build(case)?;
    Ok(build(case, &model, None)?)
}

/// Build the sizing field of `case` on `model`, queried in `mode` (None: the case's choice).
pub fn build(case: &Case, model: &Model, mode: Option<BoxMode>) -> Result<SizingField, InputError> {
    build_reporting(case, model, mode).map(|(field, _)| field)
}

/// What the field's defaults sized on their own: the faces `[sizing] proximity` sized by their
/// width (with their least widths) and the edges by their length, and the faces `[sizing]
/// curvature` sized by their curvature.
#[derive(Clone, Debug, Default)]
pub struct Defaults {
    /// Thin faces and their least widths.
    pub thin: Vec<(FaceId, f64)>,
    /// Curved faces no surface table names.
    pub curved: Vec<FaceId>,
    /// Short edges (`[sizing] proximity`) and their lengths.
    pub short: Vec<(EdgeId, f64)>,
    /// Faces with a gap across the domain (`[sizing] proximity`) and their least gaps.
    pub gaps: Vec<(FaceId, f64)>,
    /// The `[[source]]` table (0-based) of each of the field's first sources: the tables' own,
    /// which come before the defaults'.
    pub table_of: Vec<usize>,
}

impl Defaults {
    /// What they sized, for the `sizing:` line (empty when nothing): `, N thin face(s) … , M
    /// face(s) by their curvature at θ°`.
    pub fn summary(&self, curvature_angle: f64) -> String {
        let mut out = String::new();
        if let Some(&(face, width)) = self.thin.iter().min_by(|a, b| a.1.total_cmp(&b.1)) {
            out += &format!(
                ", {} thin face(s) sized by their width (`[sizing] proximity`; the narrowest, face {}, {width:.3e})",
                self.thin.len(),
                face.index() + 1
            );
        }
        if let Some(&(edge, length)) = self.short.iter().min_by(|a, b| a.1.total_cmp(&b.1)) {
            out += &format!(
                ", {} short edge(s) sized by their length (`[sizing] proximity`; the shortest, edge {}, {length:.3e})",
                self.short.len(),
                edge.index() + 1
            );
        }
        if let Some(&(face, gap)) = self.gaps.iter().min_by(|a, b| a.1.total_cmp(&b.1)) {
            out += &format!(
                ", {} face(s) sized by the gap to the faces across (`[sizing] proximity`; the narrowest, face {}, {gap:.3e})",
                self.gaps.len(),
                face.index() + 1
            );
        }
        if !self.curved.is_empty() {
            out += &format!(
                ", {} face(s) by their curvature at {curvature_angle}° (`[sizing] curvature`)",
                self.curved.len()
            );
        }
        out
    }
}

/// [`build`], with what its defaults sized.
pub fn build_reporting(
    case: &Case,
    model: &Model,
    mode: Option<BoxMode>,
) -> Result<(SizingField, Defaults), InputError> {
    use Seg::{Index as I, Key as K};
    let s = &case.file.sizing;
    let size = model.bbox().diagonal().max(f64::MIN_POSITIVE);
    let prescribed = case
        .file
        .sources
        .iter()
        .flat_map(|src| {
            let mut v: Vec<f64> = src.common().spacing.map(|x| x.ends().to_vec()).unwrap_or_default();
            if let SourceSpec::Surface(s) = src {
                v.extend(s.corner_spacing.iter().flatten());
            }
            v
        })
        .fold(f64::INFINITY, f64::min);
    let max_spacing = s.max_spacing.unwrap_or(DEFAULT_MAX_FRACTION * size);
    let widths = if s.proximity { thin_faces(model, max_spacing) } else { Vec::new() };
    let thin: Vec<(FaceId, f64)> = widths.iter().map(|(f, w)| (*f, w.least())).collect();
    let narrowest = thin.iter().map(|t| t.1).fold(f64::INFINITY, f64::min);
    let min_spacing =
        s.min_spacing.unwrap_or((DEFAULT_MIN_FRACTION * size).min(prescribed).min(narrowest).min(max_spacing));
    let bbox = match mode {
        Some(m) => m,
        None => match &s.bbox {
            Some(name) => name.parse().map_err(|e: String| case.error_at(&[K("sizing"), K("bbox")], e))?,
            None => BoxMode::Footpoint,
        },
    };
    let mut params = SizingParams::new(min_spacing, max_spacing);
    params.growth = s.growth;
    params.exp_growth = s.exp_growth;
    params.mean_spacing = s.mean_spacing;
    params.bbox = bbox;
    if let Some(m) = s.bbox_grid {
        params.bbox_grid = m as usize;
    }
    if let Some(w) = &s.stretch_weights {
        params.stretch_weights =
            w.parse().map_err(|e: String| case.error_at(&[K("sizing"), K("stretch_weights")], e))?;
    }
    let bounds = params.bounds();
    let mut sources = Vec::new();
    // Source numbers of the library (one per surface face) → index of the [[source]] table.
    let mut table_of = Vec::new();
    for (i, spec) in case.file.sources.iter().enumerate() {
        let at = |k: &'static str| vec![K("source"), I(i), K(k)];
        for src in convert(spec, model, bounds).map_err(|(key, e)| case.error_at(&at(key), e))? {
            sources.push(src);
            table_of.push(i);
        }
    }
    // The faces' own sources after the tables' (numbered past them: a library complaint about
    // one names the face, not a table).
    let (own, curved) = face_sources(case, model, widths, bounds)?;
    let (own, short, gaps) = if s.proximity {
        let direct = SizingParams { bbox: BoxMode::Direct, ..params };
        let p = proximity(case, model, direct, &sources, own, &table_of)?;
        (p.own, p.short, p.gaps)
    } else {
        (own, Vec::new(), Vec::new())
    };
    if s.min_spacing.is_none() {
        let least = short.iter().map(|e| e.1).chain(gaps.iter().map(|g| g.1 / sizing::gap::CELLS));
        params.min_spacing = least.fold(params.min_spacing, f64::min);
    }
    sources.extend(own.into_iter().map(|(_, src)| Source::Surface(Box::new(src))));
    sources.extend(short.iter().map(|&(e, l)| sizing::short_edges::edge_source(model, e, l)));
    let field = field_of(case, params, sources, &table_of)?;
    Ok((field, Defaults { thin, curved, short, gaps, table_of }))
}

/// The faces' own sources, by face.
type FaceSources = Vec<(FaceId, SurfaceSource)>;

/// What [`proximity`] gives.
struct Proximity {
    /// The faces' sources, lowered to their gaps.
    own: FaceSources,
    /// The short edges and their lengths.
    short: Vec<(EdgeId, f64)>,
    /// The faces with a gap and their least gaps.
    gaps: Vec<(FaceId, f64)>,
}

/// What `[sizing] proximity` measures against the field of the tables' `sources` and the
/// faces' `own` (queried directly: no boxes are built for it): the short edges with their
/// lengths; the faces' sources lowered to their gaps, in face order (a face with a gap and no
/// source of its own gets one, from Δs_max); the faces with a gap, with the least.
fn proximity(
    case: &Case,
    model: &Model,
    direct: SizingParams,
    sources: &[Source],
    own: FaceSources,
    table_of: &[usize],
) -> Result<Proximity, InputError> {
    use rayon::prelude::*;
    let bounds = direct.bounds();
    let mut all = sources.to_vec();
    all.extend(own.iter().map(|(_, src)| Source::Surface(Box::new(src.clone()))));
    let field = field_of(case, direct, all, table_of)?;
    let short = sizing::short_edges::short_edges(model, &field, sizing::short_edges::sliver(model));
    let gaps = sizing::gap::Gaps::new(model);
    let mut by_face: Vec<Option<SurfaceSource>> = (0..model.faces.len()).map(|_| None).collect();
    for (f, src) in own {
        by_face[f.index()] = Some(src);
    }
    let blank = SurfaceOptions { curvature_angle: None, spacing: Some(bounds.max), ..SurfaceOptions::default() };
    let growth = SurfaceOptions::default().surface_growth;
    let lowered: Vec<Option<(SurfaceSource, Option<f64>)>> = by_face
        .into_par_iter()
        .enumerate()
        .map(|(i, src)| {
            let had = src.is_some();
            // A face that bounds no domain has no gap; one whose blank source cannot be built
            // (a degenerate surface the stages refuse on their own) is left as it was.
            let mut src = match src {
                Some(src) => src,
                None if gaps.bounds_domain(i) => {
                    SurfaceSource::from_face(model, FaceId(i as u32), &blank, bounds).ok()?
                }
                None => return None,
            };
            let gap = sizing::gap::lower_by_gaps(&gaps, i, &mut src, &|p| field.size(p).spacing, growth);
            (had || gap.is_some()).then_some((src, gap))
        })
        .collect();
    let mut own = Vec::new();
    let mut gapped = Vec::new();
    for (i, l) in lowered.into_iter().enumerate() {
        if let Some((src, gap)) = l {
            own.push((FaceId(i as u32), src));
            gapped.extend(gap.map(|g| (FaceId(i as u32), g)));
        }
    }
    Ok(Proximity { own, short, gaps: gapped })
}

/// The field of `params` and `sources`, a library complaint mapped to the case file's key
/// (`table_of`: the `[[source]]` table of each library source that came from one).
fn field_of(
    case: &Case,
    params: SizingParams,
    sources: Vec<Source>,
    table_of: &[usize],
) -> Result<SizingField, InputError> {
    use Seg::{Index as I, Key as K};
    SizingField::new(params, sources).map_err(|e| match e {
        SizingError::Source { index, message } if index <= table_of.len() => {
            case.error_at(&[K("source"), I(table_of[index - 1])], message)
        }
        SizingError::Source { message, .. } => case.error_at(&[K("sizing")], message),
        SizingError::Parameter(m) => case.error_at(&[K("sizing")], m),
        other => case.error_at(&[K("source")], other.to_string()),
    })
}

/// The faces whose width ([`SurfaceSource::widths`]) is below Δs_max somewhere, with their
/// widths: the only ones the thin-face sizing can change.
fn thin_faces(model: &Model, max_spacing: f64) -> Vec<(FaceId, sizing::FaceWidths)> {
    use rayon::prelude::*;
    (0..model.faces.len())
        .into_par_iter()
        .map(|i| FaceId(i as u32))
        .filter_map(|f| SurfaceSource::widths(model, f, max_spacing).map(|w| (f, w)))
        .collect()
}

/// The faces' own sources (SPEC §2 defaults): on each face no `[[source]]` table names,
/// curvature at `[sizing] curvature_angle` (eq. 7) unless `curvature = false`; on each thin face,
/// its width, one cell across. A source that cannot ask less than Δs_max anywhere (a plane's
/// curvature) is left out. Returns them and the curved faces they size.
fn face_sources(
    case: &Case,
    model: &Model,
    thin: Vec<(FaceId, sizing::FaceWidths)>,
    bounds: sizing::Bounds,
) -> Result<(FaceSources, Vec<FaceId>), InputError> {
    let s = &case.file.sizing;
    let mut named = vec![false; model.faces.len()];
    for spec in &case.file.sources {
        if let SourceSpec::Surface(t) = spec {
            for f in faces(t.faces.as_ref(), model).unwrap_or_default() {
                named[f.index()] = true;
            }
        }
    }
    let mut widths: Vec<Option<sizing::FaceWidths>> = (0..model.faces.len()).map(|_| None).collect();
    for (f, w) in thin {
        widths[f.index()] = Some(w);
    }
    // Each face's source, in parallel and in face order.
    use rayon::prelude::*;
    let built: Vec<Result<Option<(SurfaceSource, bool)>, InputError>> = named
        .into_par_iter()
        .zip(widths)
        .enumerate()
        .map(|(i, (named, widths))| {
            let face = FaceId(i as u32);
            let curvature = (s.curvature && !named).then_some(s.curvature_angle);
            let width = widths.is_some().then_some(1.0);
            if curvature.is_none() && width.is_none() {
                return Ok(None);
            }
            let options =
                SurfaceOptions { curvature_angle: curvature, width_cells: width, ..SurfaceOptions::default() };
            let src = SurfaceSource::from_face_with_widths(model, face, &options, bounds, widths)
                .map_err(|e| case.error_at(&[Seg::Key("sizing")], format!("face {}: {e}", i + 1)))?;
            let curved = curvature.is_some() && src.grid().min_spacing() < bounds.max;
            Ok((src.min_spacing() < bounds.max).then_some((src, curved)))
        })
        .collect();
    let (mut out, mut curved) = (Vec::new(), Vec::new());
    for (i, b) in built.into_iter().enumerate() {
        if let Some((src, is_curved)) = b? {
            if is_curved {
                curved.push(FaceId(i as u32));
            }
            out.push((FaceId(i as u32), src));
        }
    }
    Ok((out, curved))
}

type Fault = (&'static str, String);

/// A source's stretching in the field's terms (its direction checked given, or its kind's
/// default).
fn stretch(spec: &SourceSpec) -> Result<Option<Stretch>, Fault> {
    let Some(StretchSpec { ratio, direction, mode, along }) = &spec.common().stretch else { return Ok(None) };
    let direction = if let Some(d) = direction {
        Direction::Fixed(Vector3::new(d[0], d[1], d[2]))
    } else if let Some(a) = along {
        if a == "v" {
            Direction::V
        } else {
            Direction::U
        }
    } else {
        match mode.as_deref().or(spec.kind().default_mode) {
            Some("axial") => Direction::Axial,
            Some("tangential") => Direction::Tangential,
            Some("circumferential") => Direction::Circumferential,
            Some(other) => return Err(("stretch", format!("`{other}` is not a stretching mode"))),
            None => return Err(("stretch", "stretching needs a direction".into())),
        }
    };
    Ok(Some(Stretch { ratio: *ratio, direction }))
}

/// The library sources of one `[[source]]` table (a surface source gives one per face).
fn convert(spec: &SourceSpec, model: &Model, bounds: sizing::Bounds) -> Result<Vec<Source>, Fault> {
    let stretch = stretch(spec)?;
    Ok(match spec {
        SourceSpec::Point(s) => vec![s.source(stretch)],
        SourceSpec::Line(s) => vec![s.source(stretch)],
        SourceSpec::Sphere(s) => vec![s.source(stretch)],
        SourceSpec::Cylinder(s) | SourceSpec::Cone(s) => vec![s.source(stretch)],
        SourceSpec::Surface(s) => surface_sources(s, stretch, model, bounds)?,
    })
}

/// A surface source's sources: one on its NURBS surface, or one per model face it selects.
fn surface_sources(
    spec: &SurfaceSpec,
    stretch: Option<Stretch>,
    model: &Model,
    bounds: sizing::Bounds,
) -> Result<Vec<Source>, Fault> {
    let options = spec.options();
    let strength = spec.common.strength()[0];
    let mut out = Vec::new();
    let mut add = |mut s: SurfaceSource| {
        s.strength = strength;
        s.stretch = stretch;
        out.push(Source::Surface(Box::new(s)));
    };
    if let Some(n) = &spec.nurbs {
        let surface = nurbs_surface(n).map_err(|e| ("nurbs", e))?;
        add(SurfaceSource::from_surface(surface, &options, bounds).map_err(|e| ("nurbs", e.to_string()))?);
    } else {
        for id in faces(spec.faces.as_ref(), model)? {
            add(SurfaceSource::from_face(model, id, &options, bounds).map_err(|e| ("faces", e.to_string()))?);
        }
    }
    Ok(out)
}

/// The faces a selection names (the case loader has checked it names some).
pub(crate) fn faces(sel: Option<&FaceSelection>, model: &Model) -> Result<Vec<FaceId>, Fault> {
    match sel {
        None => Err(("faces", "a surface source needs `faces`".into())),
        Some(FaceSelection::Named(n)) if n == "all" => Ok((0..model.faces.len() as u32).map(FaceId).collect()),
        Some(FaceSelection::Named(n)) => tagged(model, n),
        Some(FaceSelection::Names(names)) => {
            let mut all = Vec::new();
            for n in names {
                all.extend(tagged(model, n)?);
            }
            all.sort_unstable_by_key(|f| f.0);
            all.dedup();
            Ok(all)
        }
        Some(FaceSelection::Ids(ids)) => ids
            .iter()
            .map(|&id| {
                if id >= 1 && (id as usize) <= model.faces.len() {
                    Ok(FaceId(id as u32 - 1))
                } else {
                    Err(("faces", format!("face {id} does not exist: the model has faces 1 to {}", model.faces.len())))
                }
            })
            .collect(),
    }
}

/// The faces tagged `name` (some, or an error naming the tags there are).
fn tagged(model: &Model, name: &str) -> Result<Vec<FaceId>, Fault> {
    let f = model.faces_tagged(name);
    if f.is_empty() {
        let names: Vec<&str> = model.tags.iter().map(|t| t.name.as_str()).collect();
        return Err(("faces", format!("no face is tagged `{name}`; tags: {}, or \"all\"", names.join(", "))));
    }
    Ok(f)
}

fn nurbs_surface(n: &crate::case::NurbsSpec) -> Result<Surface, String> {
    let count = n.count[0].saturating_mul(n.count[1]);
    if n.points.len() != count {
        return Err(format!(
            "{} control points given, count = [{}, {}] needs {count}",
            n.points.len(),
            n.count[0],
            n.count[1]
        ));
    }
    let weights = n.weights.clone().unwrap_or_else(|| vec![1.0; count]);
    if weights.len() != count {
        return Err(format!("{} weights given for {count} control points", weights.len()));
    }
    let points: Vec<Point3> = n.points.iter().map(|&p| p3(p)).collect();
    Surface::from_raw(
        (n.degree[0], n.degree[1]),
        (n.knots_u.clone(), n.knots_v.clone()),
        (n.count[0], n.count[1]),
        &weights,
        &points,
    )
    .map_err(|e| e.to_string())
}
