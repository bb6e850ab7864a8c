//! `report.json` (SPEC §5) and the grid files of a `mesh` run: counts, seconds per stage,
//! validity, quality (angles, metric edge lengths), counts per face; files in the formats the
//! case asks for, each written atomically.

use std::path::Path;

use geometry::Model;
use mesh::quality::{
    fraction_in_unit_range, metric_edge_lengths_at, metric_triangle_angles, triangle_angles, Distribution,
};
use mesh::SurfaceMesh;
use serde::Serialize;
use sizing::SizingField;
use surface::FaceReport;

use crate::case::Case;
use crate::error::Failure;

/// Skip a key that today's report leaves out when it does not apply.
fn absent<T>(x: &Option<T>) -> bool {
    x.is_none()
}

/// `report.json` of a `mesh` run (SPEC §5): what the pipeline returns, written with its keys
/// in order. Keys of the volume and the layers are absent from a surface grid's report.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Report {
    pub nodes: usize,
    pub triangles: usize,
    #[serde(skip_serializing_if = "absent")]
    pub quadrilaterals: Option<usize>,
    pub tetrahedra: usize,
    pub prisms: usize,
    #[serde(skip_serializing_if = "absent")]
    pub pyramids: Option<usize>,
    pub seconds: Seconds,
    pub valid: bool,
    /// The first defects found (closure of the shells, then the cells').
    pub defects: Vec<String>,
    pub self_intersections: Vec<Crossing>,
    pub quality: Quality,
    /// The surface grid's area against the model's trimmed area (a check of the trims).
    pub area: AreaLine,
    pub faces: Vec<FaceLine>,
    #[serde(skip_serializing_if = "absent")]
    pub front: Option<FrontLine>,
    #[serde(skip_serializing_if = "absent")]
    pub bulk: Option<BulkLine>,
    #[serde(skip_serializing_if = "absent")]
    pub improve: Option<ImproveLine>,
    #[serde(skip_serializing_if = "absent")]
    pub layers: Option<LayersLine>,
    /// Why the volume stage stopped (the surface grid is written beside the report).
    #[serde(skip_serializing_if = "absent")]
    pub volume_error: Option<String>,
    /// The run's peak resident memory, once its grid files are written (where the system says).
    #[serde(skip_serializing_if = "absent")]
    pub memory: Option<MemoryLine>,
}

/// Peak resident memory of the process, from the kernel's high-water mark.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct MemoryLine {
    pub peak_resident_bytes: u64,
    /// Per cell (tetrahedra, prisms and pyramids; triangles for a surface grid).
    pub bytes_per_cell: f64,
}

impl MemoryLine {
    /// The peak so far (Linux: `VmHWM` of /proc/self/status), per cell of `grid`; None where the
    /// system does not say.
    pub fn now(grid: &mesh::VolumeMesh) -> Option<MemoryLine> {
        let status = std::fs::read_to_string("/proc/self/status").ok()?;
        let kb: u64 =
            status.lines().find_map(|l| l.strip_prefix("VmHWM:"))?.trim().strip_suffix("kB")?.trim().parse().ok()?;
        let cells = grid.tets.len() + grid.prisms.len() + grid.pyramids.len();
        let cells = if cells == 0 { grid.surface.triangles.len() } else { cells };
        let bytes = kb * 1024;
        Some(MemoryLine { peak_resident_bytes: bytes, bytes_per_cell: bytes as f64 / cells.max(1) as f64 })
    }
}

/// Seconds of the stages before the surface grid's measures.
#[derive(Clone, Copy, Debug)]
pub struct Spent {
    pub geometry: f64,
    pub sizing: f64,
    pub surface: f64,
}

/// Seconds per stage, the checks and measures, and their total.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Seconds {
    pub geometry: f64,
    pub sizing: f64,
    pub surface: f64,
    #[serde(skip_serializing_if = "absent")]
    pub volume: Option<f64>,
    pub checks: f64,
    pub measures: f64,
    pub total: f64,
}

/// Two surface triangles that cross (1-based), and their model faces (1-based).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Crossing {
    pub triangles: [usize; 2],
    pub faces: [u32; 2],
}

/// A distribution of metric edge lengths, with the fraction in [1/√2, √2].
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Lengths {
    pub min: f64,
    pub p01: f64,
    pub median: f64,
    pub p99: f64,
    pub max: f64,
    pub fraction_in_unit_range: f64,
}

/// The triangles' angles in the metric (stretched fields).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct MetricAngles {
    pub min_deg: f64,
    pub max_deg: f64,
    pub triangles_below_25_deg: usize,
}

/// The tetrahedra's dihedral angles in the metric (stretched fields).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct MetricDihedrals {
    pub min_deg: f64,
    pub max_deg: f64,
    pub tetrahedra_below_15_deg: usize,
    /// The domain's own least angle at a boundary edge, in the metric of a tetrahedron on it
    /// (`mesh::quality::tet_metric_boundary_wedges`): no tetrahedron there can have more.
    pub boundary_wedge_min_deg: f64,
    /// Of `tetrahedra_below_15_deg`, those on a boundary edge whose wedge is below 15° in their
    /// metric: the boundary decides them, not the grid inside.
    pub tetrahedra_below_15_deg_in_boundary_wedges: usize,
}

/// The grid's quality: the surface's angles and metric lengths, and with a volume grid its
/// tetrahedra's (the surface's lengths then under `surface_metric_edge_length`).
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Quality {
    pub min_angle_deg: f64,
    pub max_angle_deg: f64,
    pub triangles_below_25_deg: usize,
    #[serde(skip_serializing_if = "absent")]
    pub metric_angles: Option<MetricAngles>,
    pub min_dihedral_deg: Option<f64>,
    pub max_dihedral_deg: Option<f64>,
    #[serde(skip_serializing_if = "absent")]
    pub tetrahedra_below_15_deg: Option<usize>,
    pub mean_ratio_min: Option<f64>,
    pub mean_ratio_mean: Option<f64>,
    pub metric_edge_length: Option<Lengths>,
    #[serde(skip_serializing_if = "absent")]
    pub surface_metric_edge_length: Option<Option<Lengths>>,
    #[serde(skip_serializing_if = "absent")]
    pub metric_dihedral: Option<MetricDihedrals>,
}

/// The tetrahedra's measures ([`volume_measures`]).
#[derive(Clone, Copy, Debug)]
pub struct VolumeQuality {
    pub min_dihedral_deg: f64,
    pub max_dihedral_deg: f64,
    pub tetrahedra_below_15_deg: usize,
    pub mean_ratio_min: f64,
    pub mean_ratio_mean: f64,
    pub metric_edge_length: Option<Lengths>,
    pub metric_dihedral: Option<MetricDihedrals>,
}

impl Quality {
    /// The surface's quality with the tetrahedra's: the surface's metric lengths move to
    /// `surface_metric_edge_length`.
    pub fn with_volume(mut self, v: VolumeQuality) -> Quality {
        self.surface_metric_edge_length = Some(self.metric_edge_length.take());
        self.min_dihedral_deg = Some(v.min_dihedral_deg);
        self.max_dihedral_deg = Some(v.max_dihedral_deg);
        self.tetrahedra_below_15_deg = Some(v.tetrahedra_below_15_deg);
        self.mean_ratio_min = Some(v.mean_ratio_min);
        self.mean_ratio_mean = Some(v.mean_ratio_mean);
        self.metric_edge_length = v.metric_edge_length;
        self.metric_dihedral = v.metric_dihedral;
        self
    }
}

/// A model face's line (ids 1-based).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct FaceLine {
    pub id: usize,
    pub triangles: usize,
    pub interior_nodes: usize,
    pub swaps: usize,
    pub min_angle_deg: Option<f64>,
    /// The face's triangles' (flat) area.
    pub area: f64,
    /// The area of the surface its triangles cover (free of the chordal deficit).
    pub covered_area: f64,
    /// How far the covered area's extrapolation may be off (`surface::covered`).
    pub covered_uncertainty: f64,
    /// The model face's trimmed area (its integral over the trimmed parameter domain).
    pub model_area: f64,
    /// The difference between covered and trimmed area the check allows ([`FaceLine::allowed`]).
    pub allowed_difference: f64,
}

/// The surface grid's total area against the model's.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct AreaLine {
    /// The triangles' flat area.
    pub grid: f64,
    /// The area of the surface the triangles cover.
    pub covered: f64,
    /// The model's trimmed area.
    pub model: f64,
    /// (grid − model) / model: the trims' error and the chordal deficit of the spacing.
    pub relative_difference: f64,
    /// (covered − model) / model: the trims' error alone (and the chords of curved loops).
    pub covered_difference: f64,
}

impl FaceLine {
    /// What the covered area may differ from the trimmed one by and say nothing of the trim:
    /// [`geometry::brep::area_tolerance`]: 1e-4 of the area, or two trimming tolerances
    /// times the face's perimeter (the grid's boundary nodes lie on the model edges, which may
    /// lie that far from the trims' images); or the covered area's own uncertainty, large only
    /// on a face too coarse for its curvature — whichever is largest. Past it, the difference is
    /// a trim's (a loop taken the wrong way, parameter curves off their model curves) or a part
    /// of the face left unmeshed.
    pub fn allowed(model_area: f64, perimeter: f64, pcurve_tolerance: f64, uncertainty: f64) -> f64 {
        geometry::brep::area_tolerance(model_area, perimeter, pcurve_tolerance).max(uncertainty)
    }

    /// The warning on this face's area, when its grid covers an area that differs from the
    /// model's by more than [`FaceLine::allowed_difference`].
    pub fn area_warning(&self) -> Option<String> {
        let d = (self.covered_area - self.model_area) / self.model_area;
        let off = !((self.covered_area - self.model_area).abs() <= self.allowed_difference);
        (self.model_area > 0.0 && off).then(|| {
            format!(
                "face {}: its surface grid covers an area {:.6e} of the surface, {:+.2e} from the model's trimmed area {:.6e} (more than the {:.1e} the check allows; a wrong trim, or a part of the face not meshed; `sourcegrid inspect` lists its loops)",
                self.id,
                self.covered_area,
                d,
                self.model_area,
                self.allowed_difference / self.model_area
            )
        })
    }
}

/// The advancing front's counts.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct FrontLine {
    pub tetrahedra_made: usize,
    pub connected: usize,
    pub demoted: usize,
    pub cavities: usize,
    pub tetrahedra_removed: usize,
    pub pockets: usize,
    pub recovered: usize,
    pub steiner_points: usize,
    pub seconds: f64,
}

/// The Delaunay bulk's counts.
#[derive(Clone, Debug, Serialize)]
pub struct BulkLine {
    pub tetrahedra: usize,
    pub nodes_inserted: usize,
    pub tetrahedra_peeled: usize,
    pub faces: usize,
    pub seconds: f64,
    pub retries: usize,
    pub abandoned: Option<String>,
}

/// The improvement's counts.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct ImproveLine {
    pub face_swaps: usize,
    pub edge_removals: usize,
    pub moves: usize,
    pub edge_splits: usize,
    pub edge_collapses: usize,
    pub boundary_collapses: usize,
    pub boundary_moves: usize,
    pub seconds: f64,
    #[serde(skip_serializing_if = "absent")]
    pub dihedral_bound: Option<DihedralBound>,
}

/// The work on tetrahedra below the case's dihedral bound.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct DihedralBound {
    pub bound_deg: f64,
    pub below_before: usize,
    pub below_after: usize,
    pub edge_removals: usize,
    pub face_swaps: usize,
    pub moves: usize,
    pub edge_splits: usize,
    pub seconds: f64,
}

impl DihedralBound {
    /// The line of the volume stage's bound report.
    pub fn of(b: &volume::BoundReport) -> DihedralBound {
        DihedralBound {
            bound_deg: b.bound_deg,
            below_before: b.below_before,
            below_after: b.below_after,
            edge_removals: b.stats.edge_removals,
            face_swaps: b.stats.face_swaps,
            moves: b.stats.moves,
            edge_splits: b.stats.edge_splits,
            seconds: b.seconds,
        }
    }
}

/// The viscous layers' counts, stops and seconds (the paper's Tables 2–3 split).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct LayersLine {
    pub prisms: usize,
    pub pyramids: usize,
    pub tetrahedra: usize,
    pub inviscid_tetrahedra: usize,
    pub wall_nodes: usize,
    pub layers_min: usize,
    pub layers_max: usize,
    pub nodes_full: usize,
    pub stopped_by_spacing: usize,
    pub stopped_by_stretching: usize,
    pub stopped_by_proximity: usize,
    pub no_direction: usize,
    pub lowered_by_grading: usize,
    pub lowered_for_validity: usize,
    pub validity_rounds: usize,
    pub faces_triangulated_again: usize,
    pub max_prism_aspect_ratio: f64,
    pub seconds: LayerSeconds,
    pub cells_per_second: LayerRates,
}

/// Seconds of the layers, of the tetrahedra beyond them, and of the whole volume stage.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct LayerSeconds {
    pub viscous: f64,
    pub inviscid: f64,
    pub volume: f64,
}

/// Cells made per second, in the layers and beyond them.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct LayerRates {
    pub viscous: f64,
    pub inviscid: f64,
}

impl Report {
    /// The report as JSON text, its keys in order (as every report is written).
    pub fn to_json(&self) -> String {
        // Through a value: its maps keep their keys sorted.
        let value = serde_json::to_value(self).expect("a report is plain data");
        serde_json::to_string_pretty(&value).expect("a value prints") + "\n"
    }
}

/// Surface measures: validity of the shells (`shells`: lists of 0-based model faces that must
/// be closed), self-intersections, triangle angles and, with a field, the metric lengths of the
/// triangles' edges.
pub fn surface_measures(grid: &SurfaceMesh, shells: &[Vec<u32>], field: Option<&SizingField>) -> SurfaceMeasures {
    let t = std::time::Instant::now();
    let defects = mesh::check::closed_shells(grid, shells);
    let crossings = mesh::intersect::self_intersections(grid, 100);
    let check_seconds = t.elapsed().as_secs_f64();
    let t = std::time::Instant::now();
    let (amin, amax, mins) = triangle_angles(grid);
    let mut quality = Quality {
        min_angle_deg: amin,
        max_angle_deg: amax,
        triangles_below_25_deg: mins.iter().filter(|&&m| m < 25.0).count(),
        ..Quality::default()
    };
    if let Some(field) = field {
        let sizes: Vec<sizing::Size> = {
            use rayon::prelude::*;
            grid.points.par_iter().map(|p| field.size(p)).collect()
        };
        let lengths = metric_edge_lengths_at(grid, |v, e| sizes[v as usize].length(e), |p, e| field.size(p).length(e));
        quality.metric_edge_length = Some(distribution(lengths));
        // On a stretched field the model's angles say little: the metric's say whether the
        // triangles are stretched as asked.
        if field.is_anisotropic() {
            let (lo, hi, mins) = metric_triangle_angles(grid, |p| field.size(p).metric_root());
            quality.metric_angles = Some(MetricAngles {
                min_deg: lo,
                max_deg: hi,
                triangles_below_25_deg: mins.iter().filter(|&&m| m < 25.0).count(),
            });
        }
    }
    let measure_seconds = t.elapsed().as_secs_f64();
    SurfaceMeasures {
        valid: defects.is_empty() && crossings.is_empty(),
        defects: defects.iter().take(20).map(|d| d.to_string()).collect(),
        crossings: crossings
            .iter()
            .take(20)
            .map(|&(a, b)| Crossing { triangles: [a + 1, b + 1], faces: [grid.faces[a] + 1, grid.faces[b] + 1] })
            .collect(),
        quality,
        check_seconds,
        measure_seconds,
        least_angles: mins,
    }
}

/// What [`surface_measures`] finds.
pub struct SurfaceMeasures {
    pub valid: bool,
    pub defects: Vec<String>,
    pub crossings: Vec<Crossing>,
    pub quality: Quality,
    pub check_seconds: f64,
    pub measure_seconds: f64,
    pub least_angles: Vec<f64>,
}

/// The distribution of metric edge lengths as the report gives it.
fn distribution(lengths: Vec<f64>) -> Lengths {
    let fraction_in_unit_range = fraction_in_unit_range(&lengths);
    let d = Distribution::of(lengths);
    Lengths { min: d.min, p01: d.p01, median: d.median, p99: d.p99, max: d.max, fraction_in_unit_range }
}

/// The report of a surface grid.
pub fn surface(model: &Model, field: &SizingField, grid: &SurfaceMesh, faces: &[FaceReport], s: Spent) -> Report {
    let shells: Vec<Vec<u32>> =
        model.shells.iter().filter(|sh| sh.closed).map(|sh| sh.faces.iter().map(|f| f.0).collect()).collect();
    let m = surface_measures(grid, &shells, Some(field));
    let mut face_min = vec![f64::INFINITY; model.faces.len()];
    let mut face_area = vec![0.0; model.faces.len()];
    for (t, a) in m.least_angles.iter().enumerate() {
        let f = grid.faces[t] as usize;
        face_min[f] = face_min[f].min(*a);
        let [p, q, r] = grid.triangles[t].map(|v| grid.points[v as usize]);
        face_area[f] += 0.5 * (q - p).cross(&(r - p)).norm();
    }
    let faces: Vec<FaceLine> = faces
        .iter()
        .enumerate()
        .map(|(i, f)| FaceLine {
            id: i + 1,
            triangles: f.triangles,
            interior_nodes: f.interior_nodes,
            swaps: f.swaps,
            min_angle_deg: face_min[i].is_finite().then_some(face_min[i]),
            area: face_area[i],
            covered_area: f.covered_area,
            covered_uncertainty: f.covered_uncertainty,
            model_area: model.faces[i].area,
            allowed_difference: FaceLine::allowed(
                model.faces[i].area,
                model.face_perimeter(geometry::FaceId(i as u32)),
                model.tolerances.pcurve,
                f.covered_uncertainty,
            ),
        })
        .collect();
    let (grid_area, model_area) = (face_area.iter().sum::<f64>(), model.area());
    let covered: f64 = faces.iter().map(|f| f.covered_area).sum();
    let area = AreaLine {
        grid: grid_area,
        covered,
        model: model_area,
        relative_difference: (grid_area - model_area) / model_area,
        covered_difference: (covered - model_area) / model_area,
    };
    Report {
        nodes: grid.points.len(),
        triangles: grid.triangles.len(),
        seconds: Seconds {
            geometry: s.geometry,
            sizing: s.sizing,
            surface: s.surface,
            volume: None,
            checks: m.check_seconds,
            measures: m.measure_seconds,
            total: s.geometry + s.sizing + s.surface + m.check_seconds + m.measure_seconds,
        },
        valid: m.valid,
        defects: m.defects,
        self_intersections: m.crossings,
        quality: m.quality,
        area,
        faces,
        ..Report::default()
    }
}

/// Write the grid in the case's formats and then the report into `out`, with the peak memory
/// so far (`Report::memory`). VGRID's set (`.cogsg`, `.bc`, `.mapbc`) goes into `out/vgrid/`
/// when a UGRID format is also asked for, since both sets have a `.mapbc` of their own dialect.
pub fn write_all(case: &Case, out: &Path, grid: &mesh::VolumeMesh, report: &mut Report) -> Result<(), Failure> {
    use mesh::format::Format;
    let fail = |m: String| Failure::Internal { stage: "writing files", message: m };
    std::fs::create_dir_all(out).map_err(|e| fail(format!("cannot create {}: {e}", out.display())))?;
    let stem = case.path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "grid".into());
    let formats: Vec<Format> = case
        .file
        .output
        .formats
        .iter()
        .map(|f| Format::from_name(f).expect("the case loader checked the names"))
        .collect();
    let ugrid = formats.iter().any(|f| matches!(f, Format::Ugrid(_)));
    for f in formats {
        let dir = if f == Format::Cogsg && ugrid { out.join("vgrid") } else { out.to_path_buf() };
        std::fs::create_dir_all(&dir).map_err(|e| fail(format!("cannot create {}: {e}", dir.display())))?;
        mesh::format::write(grid, f, &dir, &stem).map_err(|e| fail(e.to_string()))?;
    }
    report.memory = MemoryLine::now(grid);
    mesh::format::atomic(&out.join("report.json"), report.to_json().as_bytes()).map_err(|e| fail(e.to_string()))
}

/// Volume measures (SPEC §6): validity of every cell (positive — prisms and pyramids in every
/// decomposition —, faces shared from opposite sides, boundary = the triangles and
/// quadrilaterals), then dihedral angles, mean ratios and, with a field, the metric lengths of
/// the edges of the tetrahedra from `shapes_from` on (the inviscid part: the layers' cells are
/// flat by design and measured by [`layers`]). Returns (defects, quality, check seconds,
/// measure seconds).
pub fn volume_measures(
    grid: &mesh::VolumeMesh,
    field: Option<&SizingField>,
    shapes_from: usize,
) -> (Vec<mesh::check::TetDefect>, VolumeQuality, f64, f64) {
    let t = std::time::Instant::now();
    let defects = mesh::check::cells(grid, 20);
    let check_seconds = t.elapsed().as_secs_f64();
    let t = std::time::Instant::now();
    let part;
    let grid = if shapes_from == 0 && !grid.is_mixed() {
        grid
    } else {
        let points = mesh::SurfaceMesh { points: grid.surface.points.clone(), ..mesh::SurfaceMesh::default() };
        part = mesh::VolumeMesh::tetrahedral(points, grid.tets[shapes_from.min(grid.tets.len())..].to_vec());
        &part
    };
    let (dmin, dmax, mins, ratios) = mesh::quality::tet_shapes(grid);
    let n = ratios.len().max(1) as f64;
    let mut q = VolumeQuality {
        min_dihedral_deg: dmin,
        max_dihedral_deg: dmax,
        tetrahedra_below_15_deg: mins.iter().filter(|&&m| m < 15.0).count(),
        mean_ratio_min: ratios.iter().copied().fold(f64::INFINITY, f64::min),
        mean_ratio_mean: ratios.iter().sum::<f64>() / n,
        metric_edge_length: None,
        metric_dihedral: None,
    };
    if let Some(field) = field {
        // The field at the measured tetrahedra's nodes only: beside layers most nodes are the
        // layers' own, near the wall, where a surface source's query is a closest point on
        // its NURBS faces (on the M6 example 41 s of queries, most of them for nodes whose
        // sizes were never read).
        let mut used = vec![false; grid.surface.points.len()];
        grid.tets.iter().flatten().for_each(|&v| used[v as usize] = true);
        let sizes: Vec<sizing::Size> = {
            use rayon::prelude::*;
            let unread = sizing::Size::isotropic(1.0);
            grid.surface.points.par_iter().zip(&used).map(|(p, &u)| if u { field.size(p) } else { unread }).collect()
        };
        let lengths = mesh::quality::tet_metric_edge_lengths(grid, |v, e| sizes[v as usize].length(e));
        q.metric_edge_length = Some(distribution(lengths));
        // Stretched cells are thin in model space by design: their shape is seen in the metric.
        if field.is_anisotropic() {
            let metric = |v: u32| sizes[v as usize].metric();
            let (lo, hi, mins) = mesh::quality::tet_metric_dihedrals(grid, metric);
            let wedges = mesh::quality::tet_metric_boundary_wedges(grid, metric);
            q.metric_dihedral = Some(MetricDihedrals {
                min_deg: lo,
                max_deg: hi,
                tetrahedra_below_15_deg: mins.iter().filter(|&&m| m < 15.0).count(),
                boundary_wedge_min_deg: wedges.iter().copied().fold(180.0, f64::min),
                tetrahedra_below_15_deg_in_boundary_wedges: wedges.iter().filter(|&&w| w < 15.0).count(),
            });
        }
    }
    (defects, q, check_seconds, t.elapsed().as_secs_f64())
}

/// Add the volume grid to a surface report: counts, seconds, validity (SPEC §6) and quality
/// (dihedral angles, mean ratios, metric edge lengths of the tetrahedra's edges; the surface's
/// own distribution moves to `quality.surface_metric_edge_length`).
pub fn volume(
    rep: &mut Report,
    field: &SizingField,
    grid: &mesh::VolumeMesh,
    vr: &volume::VolumeReport,
    seconds: f64,
    inviscid_from: usize,
) {
    let (defects, vq, check_seconds, measure_seconds) = volume_measures(grid, Some(field), inviscid_from);
    rep.nodes = grid.surface.points.len();
    rep.triangles = grid.surface.triangles.len();
    rep.quadrilaterals = Some(grid.quads.len());
    rep.tetrahedra = grid.tets.len();
    rep.prisms = grid.prisms.len();
    rep.pyramids = Some(grid.pyramids.len());
    rep.valid &= defects.is_empty();
    rep.defects.extend(defects.iter().map(|d| d.to_string()));
    let s = &mut rep.seconds;
    s.volume = Some(seconds);
    s.checks += check_seconds;
    s.measures += measure_seconds;
    s.total += seconds + check_seconds + measure_seconds;
    rep.quality = rep.quality.with_volume(vq);
    let f = &vr.front;
    rep.front = Some(FrontLine {
        tetrahedra_made: f.made,
        connected: f.connected,
        demoted: f.demoted,
        cavities: f.cavities,
        tetrahedra_removed: f.removed,
        pockets: f.pockets,
        recovered: f.recovered,
        steiner_points: f.steiner,
        seconds: vr.seconds.0,
    });
    rep.bulk = vr.bulk.as_ref().map(|b| BulkLine {
        tetrahedra: b.tetrahedra,
        nodes_inserted: b.inserted,
        tetrahedra_peeled: b.peeled,
        faces: b.faces,
        seconds: b.seconds,
        retries: b.retries,
        abandoned: b.abandoned.clone(),
    });
    let i = &vr.improve;
    rep.improve = Some(ImproveLine {
        face_swaps: i.face_swaps,
        edge_removals: i.edge_removals,
        moves: i.moves,
        edge_splits: i.edge_splits,
        edge_collapses: i.edge_collapses,
        boundary_collapses: i.boundary_collapses,
        boundary_moves: i.boundary_moves,
        seconds: vr.seconds.1,
        dihedral_bound: None,
    });
}

/// Add the viscous layers to a volume report (the paper's Tables 2–3 split: viscous and
/// inviscid counts and seconds), with the layer heights measured on the grid: along each wall
/// node's column, the height of layer k against the law δ₁gᵏ⁻¹.
pub fn layers(rep: &mut Report, grid: &mesh::VolumeMesh, l: &volume::LayeredReport, seconds: f64) {
    let s = &l.layers;
    let inviscid_seconds =
        l.inviscid.seconds.0 + l.inviscid.seconds.1 + l.inviscid.bulk.as_ref().map_or(0.0, |b| b.seconds);
    let (p, y, t) = l.viscous;
    // Aspect ratio of the prisms: longest base edge over the height of the column edges.
    let pts = &grid.surface.points;
    let mut aspect: f64 = 0.0;
    for c in &grid.prisms {
        let h = (0..3).map(|k| (pts[c[k + 3] as usize] - pts[c[k] as usize]).norm()).fold(f64::INFINITY, f64::min);
        let b = (0..3).map(|k| (pts[c[(k + 1) % 3] as usize] - pts[c[k] as usize]).norm()).fold(0.0, f64::max);
        aspect = aspect.max(b / h);
    }
    rep.layers = Some(LayersLine {
        prisms: p,
        pyramids: y,
        tetrahedra: t,
        inviscid_tetrahedra: l.inviscid_tetrahedra,
        wall_nodes: s.wall_nodes,
        layers_min: s.counts.0,
        layers_max: s.counts.1,
        nodes_full: s.full,
        stopped_by_spacing: s.by_spacing,
        stopped_by_stretching: s.by_stretching,
        stopped_by_proximity: s.by_proximity,
        no_direction: s.invisible,
        lowered_by_grading: s.by_grading,
        lowered_for_validity: s.by_validity,
        validity_rounds: s.rounds,
        faces_triangulated_again: l.remeshed_faces,
        max_prism_aspect_ratio: aspect,
        seconds: LayerSeconds { viscous: l.layer_seconds, inviscid: inviscid_seconds, volume: seconds },
        cells_per_second: LayerRates {
            viscous: (p + y + t) as f64 / l.layer_seconds.max(1e-9),
            inviscid: l.inviscid_tetrahedra as f64 / inviscid_seconds.max(1e-9),
        },
    });
}
