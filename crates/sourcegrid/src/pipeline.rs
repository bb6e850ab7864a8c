//! The `mesh` pipeline: case → model → field → surface grid → layers and tetrahedra → checks →
//! files, one function per stage, returning the grid and its typed report. Each stage reports on standard error as it ends; a
//! stage that cannot go on writes what it has (the surface grid and `report.json`) for diagnosis
//! and says whether the input is to blame (exit 2) or sourcegrid (exit 1).

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::case::{self, Case};
use crate::error::{Failure, InputError};
use crate::{field, model, report};

/// Default limit of `mesh --max-triangles`.
pub const DEFAULT_MAX_TRIANGLES: usize = 20_000_000;
/// Default limit of `mesh --max-tetrahedra` (about 26 GB).
pub const DEFAULT_MAX_TETRAHEDRA: usize = 100_000_000;

/// Grid sizes `mesh` refuses to exceed.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    /// Surface triangles.
    pub triangles: usize,
    /// Tetrahedra.
    pub tetrahedra: usize,
}

impl Default for Limits {
    fn default() -> Limits {
        Limits { triangles: DEFAULT_MAX_TRIANGLES, tetrahedra: DEFAULT_MAX_TETRAHEDRA }
    }
}

/// What a `mesh` run takes beside its case file.
#[derive(Clone, Debug)]
pub struct MeshOptions {
    /// Where the files go (default `out/` beside the case).
    pub output: Option<PathBuf>,
    /// Stop after the surface grid.
    pub surface_only: bool,
    /// Grid sizes refused.
    pub limits: Limits,
    /// Write the case's grid files and report.json (the command line does; a library caller
    /// that takes the grid in memory need not).
    pub write_files: bool,
}

impl Default for MeshOptions {
    fn default() -> MeshOptions {
        MeshOptions { output: None, surface_only: false, limits: Limits::default(), write_files: true }
    }
}

/// A finished run: its grid, its report, and the folder its files and `report.json` are in.
pub struct Meshed {
    pub grid: mesh::VolumeMesh,
    pub report: report::Report,
    pub out: PathBuf,
}

/// `mesh`: every stage of the case's grid, then its files and report in the output folder.
/// Each stage's line goes to standard error as it ends.
pub fn mesh(case_path: &Path, options: &MeshOptions) -> Result<Meshed, Failure> {
    mesh_case(Case::load(case_path)?, options)
}

/// [`mesh`] of a case already read (from a file or from text, [`Case::parse`]).
pub fn mesh_case(case: Case, options: &MeshOptions) -> Result<Meshed, Failure> {
    let t0 = Instant::now();
    let model = geometry_stage(&case, t0, options.surface_only)?;
    let t1 = Instant::now();
    let field = sizing_stage(&case, &model, t1)?;
    let out = options.output.clone().unwrap_or_else(|| case.folder().join("out"));
    let t2 = Instant::now();
    let limits = &options.limits;
    let surface_options =
        surface::SurfaceOptions { max_triangles: limits.triangles, ..surface::SurfaceOptions::default() };
    let (grid, faces) = surface_stage(&case, &model, &field, &surface_options)?;
    let seconds = report::Spent {
        geometry: t1.duration_since(t0).as_secs_f64(),
        sizing: t2.duration_since(t1).as_secs_f64(),
        surface: t2.elapsed().as_secs_f64(),
    };
    tracing::info!(
        "surface grid: {} nodes, {} triangles, {:.2} s",
        grid.points.len(),
        grid.triangles.len(),
        seconds.surface
    );
    let mut rep = report::surface(&model, &field, &grid, &faces, seconds);
    for w in rep.faces.iter().filter_map(report::FaceLine::area_warning) {
        tracing::warn!("{w}");
    }
    let mut grid = mesh::VolumeMesh::tetrahedral(grid, Vec::new());
    let write_files = options.write_files;
    if !options.surface_only {
        let options = volume::VolumeOptions { max_tetrahedra: limits.tetrahedra, ..volume::VolumeOptions::default() };
        let out = write_files.then_some(out.as_path());
        let run = Run { case: &case, model: &model, field: &field, out, limits, surface_options, options };
        grid = run.volume_stage(grid, &faces, seconds, &mut rep)?;
    }
    if options.write_files {
        report::write_all(&case, &out, &grid, &mut rep)?;
        print_summary(&rep, &out);
    }
    Ok(Meshed { grid, report: rep, out })
}

/// The model of the case, summarised; refused when a volume grid is asked and its shells are not
/// closed.
fn geometry_stage(case: &Case, t0: Instant, surface_only: bool) -> Result<geometry::Model, Failure> {
    let model = model::build(case)?;
    let closed = model.shells.iter().filter(|s| s.closed).count();
    tracing::info!(
        "geometry: {} faces, {} edges, {} shells ({} closed), area {:.6e}, {:.2} s",
        model.faces.len(),
        model.edges.iter().filter(|e| !e.degenerate).count(),
        model.shells.len(),
        closed,
        model.area(),
        t0.elapsed().as_secs_f64()
    );
    for o in model.open_edges() {
        tracing::info!(
            "  open edge {} between faces {:?}, length {:.3e}",
            o.edge.0 + 1,
            o.faces.iter().map(|f| f.0 + 1).collect::<Vec<_>>(),
            o.length
        );
    }
    for n in &model.notes {
        tracing::info!("  note: {n}");
    }
    for t in geometry::brep::disagreeing_trims(&model) {
        let f = &model.faces[t.face.index()];
        tracing::warn!(
            "face {} ({}): its trims and its model-space edges bound different pieces of its surface — their vector areas differ by {:.3e}, {:.2e} of its area {:.6e} (more than {:.1e}; docs/geometry.md, trims checked two ways): a parameter-space trim recomputed wrongly, or an edge off the surface",
            t.face.0 + 1,
            f.origin,
            t.difference,
            t.relative,
            f.area,
            t.allowed / f.area
        );
    }
    if case.file.output.formats.iter().any(|f| f == "cgns") {
        mesh::format::check_cgns_names(model.tags.iter().map(|t| t.name.as_str()))
            .map_err(|why| Failure::Input(InputError::file(&case.path, format!("[output] formats: {why}"))))?;
    }
    if !surface_only {
        model::require_closed(case, &model)?;
    }
    Ok(model)
}

/// The sizing field of the case, summarised with its warnings.
fn sizing_stage(case: &Case, model: &geometry::Model, t1: Instant) -> Result<sizing::SizingField, Failure> {
    let (field, own) = field::build_reporting(case, model, None)?;
    for w in field.warnings() {
        tracing::warn!("{w}");
    }
    let own = own.summary(case.file.sizing.curvature_angle);
    tracing::info!(
        "sizing: {} sources ({} tables{own}), spacing in [{:.3e}, {:.3e}], bounding boxes `{}`, {:.2} s",
        field.sources().len(),
        case.file.sources.len(),
        field.bounds().min,
        field.bounds().max,
        field.mode(),
        t1.elapsed().as_secs_f64()
    );
    Ok(field)
}

/// The surface grid, with the limit on its triangles in `options`; a model that cannot be meshed
/// is bad input.
pub(crate) fn surface_stage(
    case: &Case,
    model: &geometry::Model,
    field: &sizing::SizingField,
    options: &surface::SurfaceOptions,
) -> Result<(mesh::SurfaceMesh, Vec<surface::FaceReport>), Failure> {
    let bar = crate::progress::Bar::faces(model.faces.len());
    let progress = |done: usize, _all: usize| bar.set(done);
    let result = surface::mesh(model, field, options, &progress);
    bar.finish();
    result.map_err(|e| match e {
        // The model cannot be meshed (an open loop, a zero-area face): bad input, exit 2.
        surface::SurfaceError::Geometry { .. } => Failure::Input(InputError::file(
            &case.path,
            format!("the geometry cannot be meshed: {e} (face numbers as `sourcegrid inspect` lists them)"),
        )),
        surface::SurfaceError::TooLarge { .. } => Failure::Input(InputError::file(
            &case.path,
            format!(
                "{e} ({} triangles, `--max-triangles`): check the sources' spacings and the sizing bounds",
                options.max_triangles
            ),
        )),
        _ => Failure::Internal { stage: "surface grid", message: e.to_string() },
    })
}

/// One line on the grid written: validity, unit edges, angles (in the metric too), dihedral
/// angles.
fn print_summary(rep: &report::Report, out: &Path) {
    let q = &rep.quality;
    let in_metric = match q.metric_angles {
        Some(m) => format!(" ({:.1}°–{:.1}° in the metric)", m.min_deg, m.max_deg),
        None => String::new(),
    };
    // Volume grids: the tetrahedra's dihedral angles too (in the metric on stretched fields).
    let dihedral = match (q.min_dihedral_deg, q.max_dihedral_deg) {
        (Some(lo), Some(hi)) => {
            let m = match q.metric_dihedral {
                // Where the stretching shears a corner of the domain, the boundary bounds them.
                Some(m) if m.boundary_wedge_min_deg < 15.0 => format!(
                    " ({:.1}°–{:.1}° in the metric; the boundary itself is as sharp as {:.1}° there and bounds {} \
                     of them below 15°)",
                    m.min_deg, m.max_deg, m.boundary_wedge_min_deg, m.tetrahedra_below_15_deg_in_boundary_wedges
                ),
                Some(m) => format!(" ({:.1}°–{:.1}° in the metric)", m.min_deg, m.max_deg),
                None => String::new(),
            };
            format!("; dihedral angles {lo:.1}°–{hi:.1}°{m}")
        }
        _ => String::new(),
    };
    tracing::info!(
        "valid: {}; {:.1} % of edges in [1/√2, √2] of the metric; angles {:.1}°–{:.1}°{in_metric}{dihedral}; written to {}",
        rep.valid,
        100.0 * q.metric_edge_length.map_or(0.0, |l| l.fraction_in_unit_range),
        q.min_angle_deg,
        q.max_angle_deg,
        out.display()
    );
}

/// What every volume step reads: the case, its model and field, the output folder, limits, the
/// surface stage's options (for the faces the layers slide along) and the volume stage's.
struct Run<'a> {
    case: &'a Case,
    model: &'a geometry::Model,
    field: &'a sizing::SizingField,
    /// Where the files go; None when the caller takes the grid in memory (no diagnosis files).
    out: Option<&'a Path>,
    limits: &'a Limits,
    surface_options: surface::SurfaceOptions,
    options: volume::VolumeOptions,
}

/// The volume stage's grid and reports.
type Volume = (mesh::VolumeMesh, volume::VolumeReport, Option<volume::LayeredReport>);

impl Run<'_> {
    /// Layers and tetrahedra on the surface grid `grid`, the user's dihedral bound, and their
    /// measures in `rep`.
    fn volume_stage(
        &self,
        grid: mesh::VolumeMesh,
        faces: &[surface::FaceReport],
        seconds: report::Spent,
        rep: &mut report::Report,
    ) -> Result<mesh::VolumeMesh, Failure> {
        self.refuse_broken_surface(&grid, rep)?;
        self.refuse_too_large(&grid, rep)?;
        let t3 = Instant::now();
        let (mut vgrid, vrep, layered) = self.tetrahedra(&grid, rep)?;
        let volume_seconds = t3.elapsed().as_secs_f64();
        print_volume(&vgrid, &vrep, layered.as_ref(), volume_seconds);
        let inviscid_from = vgrid.tets.len() - layered.as_ref().map_or(vgrid.tets.len(), |l| l.inviscid_tetrahedra);
        let bound = self.raise_to_bound(&mut vgrid, inviscid_from);
        let volume_seconds = volume_seconds + bound.as_ref().map_or(0.0, |b| b.seconds);
        if !vrep.merged.is_empty() || vrep.merged_on_edges > 0 || vrep.improve.boundary_moves > 0 {
            *rep = self.measure_boundary_again(&vgrid, &vrep, faces, seconds, rep);
        }
        report::volume(rep, self.field, &vgrid, &vrep, volume_seconds, inviscid_from);
        if let (Some(b), Some(i)) = (&bound, rep.improve.as_mut()) {
            i.dihedral_bound = Some(report::DihedralBound::of(b));
        }
        if let Some(l) = &layered {
            report::layers(rep, &vgrid, l, volume_seconds);
        }
        Ok(vgrid)
    }

    /// The surface grid and `rep` with `message` as the volume's error, written for diagnosis;
    /// the failure to return, naming where they are.
    fn stop(&self, grid: &mesh::VolumeMesh, rep: &mut report::Report, message: &str) -> Result<String, Failure> {
        rep.volume_error = Some(message.to_string());
        let Some(out) = self.out else { return Ok(String::new()) };
        report::write_all(self.case, out, grid, rep)?;
        Ok(format!("(the surface grid and report.json are in {})", out.display()))
    }

    /// No volume grid can have a surface grid that failed its checks: stop before the volume.
    fn refuse_broken_surface(&self, grid: &mesh::VolumeMesh, rep: &mut report::Report) -> Result<(), Failure> {
        let Some((message, input)) = surface_failure(self.model, &grid.surface, rep) else { return Ok(()) };
        let message = format!("{message} {}", self.stop(grid, rep, &message)?);
        Err(if input {
            Failure::Input(InputError::file(&self.case.path, message))
        } else {
            Failure::Internal { stage: "surface grid", message }
        })
    }

    /// The tetrahedra the field predicts for the progress bar, by the coarse quadrature of its
    /// metric volume (within tens of percent; docs/estimate.md); none off a terminal.
    fn predicted(&self, grid: &mesh::VolumeMesh) -> u64 {
        if !crate::progress::terminal() {
            return 0;
        }
        let mut oriented = grid.surface.clone();
        oriented.orient_as_domain();
        volume::estimate::estimate_with(&oriented, self.field, 16.0).tetrahedra
    }

    /// Refuse at once a field that asks for far more tetrahedra than the limit: the metric
    /// volume bounds it (docs/estimate.md); integrated only when a crude bound is over.
    fn refuse_too_large(&self, grid: &mesh::VolumeMesh, rep: &mut report::Report) -> Result<(), Failure> {
        let limit = self.limits.tetrahedra;
        let domain = geometry::Aabb::from_points(&grid.surface.points);
        let e = domain.max - domain.min;
        let crude = volume::estimate::TETS_PER_METRIC_VOLUME * e.x * e.y * e.z / self.field.bounds().min.powi(3);
        if crude <= limit as f64 {
            return Ok(());
        }
        let mut oriented = grid.surface.clone();
        oriented.orient_as_domain();
        // The coarse quadrature: a bound, not a count (within tens of percent).
        let e = volume::estimate::estimate_with(&oriented, self.field, 16.0);
        if e.tetrahedra as f64 <= 2.0 * limit as f64 {
            return Ok(());
        }
        rep.valid = false;
        let message = format!(
            "the sizing field asks for about {:.3e} tetrahedra, more than the limit of {limit} (`--max-tetrahedra`): check the sources' spacings and the sizing bounds",
            e.tetrahedra as f64
        );
        let message = format!("{message} {}", self.stop(grid, rep, &message)?);
        Err(Failure::Input(InputError::file(&self.case.path, message)))
    }

    /// The layers (when the case asks for them) and the tetrahedra. A domain that encloses no
    /// volume, or layers on no wall or sliding on a curved face, is bad input; a grid past the
    /// limit too; any other failure is sourcegrid's, with the surface grid written.
    fn tetrahedra(&self, grid: &mesh::VolumeMesh, rep: &mut report::Report) -> Result<Volume, Failure> {
        let (case, field) = (self.case, self.field);
        let bar = crate::progress::Bar::tetrahedra(self.predicted(grid));
        let progress = |made: usize, open: usize| {
            bar.set(made);
            // The bulk reports no front; the front its open faces.
            bar.message(if open == 0 { "Delaunay bulk".to_string() } else { format!("front, {open} faces open") });
        };
        let options = &self.options;
        let result = match &case.file.layers {
            None => volume::mesh(&grid.surface, field, options, &progress).map(|(g, r)| (g, r, None)),
            Some(section) => {
                let spec = layer_spec(case, self.model, section)?;
                let remesh = |f: u32, points: &[mesh::Point3], moved: &[(u32, u32)]| {
                    surface::remesh_face(self.model, f as usize, field, points, moved, &self.surface_options)
                        .map_err(|e| e.to_string())
                };
                tracing::info!(
                    "layers: first height {:e}, growth {}, at most {} layers of {}s on {} faces",
                    spec.first_height,
                    spec.growth,
                    spec.max_layers,
                    section.elements,
                    spec.walls.iter().filter(|&&w| w).count()
                );
                volume::mesh_layered(&grid.surface, field, &spec, &remesh, options, &progress)
                    .map(|(g, r)| (g, r.inviscid.clone(), Some(r)))
            }
        };
        bar.finish();
        match result {
            Ok(v) => Ok(v),
            Err(
                e @ (volume::VolumeError::NoVolume(_)
                | volume::VolumeError::Layers(volume::layers::LayerError::NoWall)
                | volume::VolumeError::Layers(volume::layers::LayerError::NotPlanar { .. })),
            ) => Err(Failure::Input(InputError::file(&case.path, e.to_string()))),
            Err(e) => {
                // For diagnosis: the surface grid and a report that says what failed.
                rep.valid = false;
                let where_ = self.stop(grid, rep, &e.to_string())?;
                if let volume::VolumeError::Front(volume::FrontError::TooLarge { .. }) = e {
                    let message = format!("{e} (`--max-tetrahedra`; {}", where_.trim_start_matches('('));
                    return Err(Failure::Input(InputError::file(&case.path, message)));
                }
                Err(Failure::Internal { stage: "volume grid", message: format!("{e} {where_}") })
            }
        }
    }

    /// The case's bound on the least dihedral angle, when it has one, on the inviscid
    /// tetrahedra (from `inviscid_from`).
    fn raise_to_bound(&self, vgrid: &mut mesh::VolumeMesh, inviscid_from: usize) -> Option<volume::BoundReport> {
        let bound = self.case.file.volume.min_dihedral?;
        let b = volume::raise_to_bound(vgrid, inviscid_from, self.field, bound, &self.options.improve);
        tracing::info!(
            "dihedral bound {}°: {} tetrahedra below it after the improvement, {} left, {:.2} s",
            b.bound_deg,
            b.below_before,
            b.below_after,
            b.seconds
        );
        if b.below_after > 0 {
            tracing::warn!(
                "{} tetrahedra stay below the dihedral bound of {}° ([volume] min_dihedral; report.json → improve.dihedral_bound): no reconnection, move or split raised them",
                b.below_after, b.bound_deg
            );
        }
        Some(b)
    }

    /// The surface report again, on the boundary the adaptation left (boundary nodes merged along
    /// their faces or slid in their planes), the first measures' seconds added.
    fn measure_boundary_again(
        &self,
        vgrid: &mesh::VolumeMesh,
        vrep: &volume::VolumeReport,
        faces: &[surface::FaceReport],
        seconds: report::Spent,
        before: &report::Report,
    ) -> report::Report {
        let mut faces = faces.to_vec();
        for f in faces.iter_mut() {
            f.triangles = 0;
        }
        for &f in &vgrid.surface.faces {
            faces[f as usize].triangles += 1;
        }
        for &f in &vrep.merged {
            let r = &mut faces[f as usize];
            r.interior_nodes = r.interior_nodes.saturating_sub(1);
        }
        let mut boundary = vgrid.surface.clone();
        boundary.compact();
        let mut rep = report::surface(self.model, self.field, &boundary, &faces, seconds);
        let (first, s) = (&before.seconds, &mut rep.seconds);
        s.checks += first.checks;
        s.measures += first.measures;
        s.total += first.checks + first.measures;
        rep
    }
}

/// The volume stage's lines: the layers' counts and stops, the grid's size, merged boundary
/// nodes, a dropped bulk.
fn print_volume(
    vgrid: &mesh::VolumeMesh,
    vrep: &volume::VolumeReport,
    layered: Option<&volume::LayeredReport>,
    seconds: f64,
) {
    if let Some(l) = layered {
        let s = &l.layers;
        tracing::info!(
            "layers: {} prisms, {} pyramids, {} tetrahedra in {:.2} s; {}–{} layers per wall node ({} of {} full, {} stopped by the spacing, {} by stretched tops, {} by proximity, {} with no direction, {} lowered for validity); {} faces triangulated again",
            l.viscous.0, l.viscous.1, l.viscous.2, l.layer_seconds, s.counts.0, s.counts.1, s.full, s.wall_nodes,
            s.by_spacing, s.by_stretching, s.by_proximity, s.invisible, s.by_validity, l.remeshed_faces
        );
    }
    let merged = if vrep.merged.is_empty() && vrep.merged_on_edges == 0 {
        String::new()
    } else {
        format!(
            "; {} boundary nodes merged inside faces and {} along model edges, {} boundary triangles left",
            vrep.merged.len(),
            vrep.merged_on_edges,
            vgrid.surface.triangles.len()
        )
    };
    tracing::info!(
        "volume grid: {} nodes, {} cells, {:.2} s ({} cavities re-meshed{merged})",
        vgrid.surface.points.len(),
        vgrid.cells(),
        seconds,
        vrep.front.cavities,
    );
    if let Some(why) = vrep.bulk.as_ref().and_then(|b| b.abandoned.as_ref()) {
        tracing::warn!("the Delaunay bulk was dropped and the region filled by the front alone: {why}");
    }
}

/// The layer request of a case: walls by model face, heights, kind of cells.
fn layer_spec(
    case: &Case,
    model: &geometry::Model,
    l: &case::LayersSection,
) -> Result<volume::layers::LayerSpec, Failure> {
    let mut walls = vec![false; model.faces.len()];
    let faces = field::faces(Some(&l.faces), model)
        .map_err(|(_, m)| case.error_at(&[case::Seg::Key("layers"), case::Seg::Key("faces")], m))?;
    for f in faces {
        walls[f.0 as usize] = true;
    }
    Ok(volume::layers::LayerSpec {
        walls,
        first_height: l.first_height,
        growth: l.growth_rate,
        max_layers: l.max_layers as usize,
        elements: if l.elements == "tet" { volume::layers::Elements::Tet } else { volume::layers::Elements::Prism },
    })
}

/// Why a surface grid that failed its checks (SPEC §6) cannot bound a volume grid, and whether
/// the input is to blame: triangles of two different shells that cross mean that the bodies
/// overlap (or one crosses the far field), or come closer than the surface spacing resolves —
/// the user's to mend (exit 2); a shell that crosses itself or is left open is the surface
/// mesher's failure (exit 1). None when the surface grid passed.
fn surface_failure(model: &geometry::Model, grid: &mesh::SurfaceMesh, rep: &report::Report) -> Option<(String, bool)> {
    if rep.valid {
        return None;
    }
    let shell_of = |face: u32| model.shells.iter().position(|sh| sh.faces.iter().any(|f| f.0 + 1 == face));
    if let Some(c) = rep.self_intersections.first() {
        let face = |k: usize| c.faces[k];
        let at = {
            let tri = grid.triangles[c.triangles[0] - 1].map(|v| grid.points[v as usize]);
            [0, 1, 2].map(|k| (tri[0][k] + tri[1][k] + tri[2][k]) / 3.0)
        };
        let (a, b) = (face(0), face(1));
        let shells = (shell_of(a), shell_of(b));
        let near = format!("near ({:.6e}, {:.6e}, {:.6e})", at[0], at[1], at[2]);
        if shells.0 != shells.1 {
            return Some((
                format!(
                    "the surface grid of face {a} crosses that of face {b} {near} (report.json lists the crossing pairs): \
                     they bound different bodies (or a body and the far field), so the bodies overlap, or come closer there than \
                     the surface spacing resolves — move them apart, or refine the gap with a source (face numbers as \
                     `sourcegrid inspect` lists them)"
                ),
                true,
            ));
        }
        return Some((format!("the surface grid crosses itself between faces {a} and {b} {near} (report.json lists the crossing pairs)"), false));
    }
    let defect = rep.defects.first().map_or("a defect", String::as_str);
    Some((format!("the surface grid is not closed: {defect}"), false))
}
