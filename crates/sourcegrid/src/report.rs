//! `report.json` (SPEC §5) and the grid files of a `mesh` run: counts, seconds per stage,
//! validity, quality (angles, metric edge lengths), counts per face; files in the formats the
//! case asks for, each written atomically.

use std::path::Path;

use geometry::Model;
use mesh::quality::{
    fraction_in_unit_range, metric_edge_lengths_at, metric_triangle_angles, triangle_angles, Distribution,
};
use mesh::SurfaceMesh;
use serde_json::{json, Value};
use sizing::SizingField;
use surface::FaceReport;

use crate::case::Case;
use crate::error::Failure;

/// Seconds per stage.
#[derive(Clone, Copy, Debug)]
pub struct Seconds {
    pub geometry: f64,
    pub sizing: f64,
    pub surface: f64,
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
    let below = mins.iter().filter(|&&m| m < 25.0).count();
    let mut quality = json!({
        "min_angle_deg": amin,
        "max_angle_deg": amax,
        "triangles_below_25_deg": below,
        "min_dihedral_deg": Value::Null,
        "max_dihedral_deg": Value::Null,
        "mean_ratio_min": Value::Null,
        "mean_ratio_mean": Value::Null,
        "metric_edge_length": Value::Null,
    });
    if let Some(field) = field {
        let sizes: Vec<sizing::Size> = {
            use rayon::prelude::*;
            grid.points.par_iter().map(|p| field.size(p)).collect()
        };
        let lengths = metric_edge_lengths_at(grid, |v, e| sizes[v as usize].length(e), |p, e| field.size(p).length(e));
        quality["metric_edge_length"] = distribution(lengths);
        // On a stretched field the model's angles say little: the metric's say whether the
        // triangles are stretched as asked.
        if field.is_anisotropic() {
            let (lo, hi, mins) = metric_triangle_angles(grid, |p| field.size(p).metric_root());
            quality["metric_angles"] = json!({
                "min_deg": lo,
                "max_deg": hi,
                "triangles_below_25_deg": mins.iter().filter(|&&m| m < 25.0).count(),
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
            .map(|(a, b)| json!({ "triangles": [a + 1, b + 1], "faces": [grid.faces[*a] + 1, grid.faces[*b] + 1] }))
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
    pub crossings: Vec<Value>,
    pub quality: Value,
    pub check_seconds: f64,
    pub measure_seconds: f64,
    pub least_angles: Vec<f64>,
}

/// The distribution of metric edge lengths as the report gives it.
fn distribution(lengths: Vec<f64>) -> Value {
    let fraction = fraction_in_unit_range(&lengths);
    let d = Distribution::of(lengths);
    json!({ "min": d.min, "p01": d.p01, "median": d.median, "p99": d.p99, "max": d.max,
            "fraction_in_unit_range": fraction })
}

/// The report of a surface grid.
pub fn surface(model: &Model, field: &SizingField, grid: &SurfaceMesh, faces: &[FaceReport], s: Seconds) -> Value {
    let shells: Vec<Vec<u32>> =
        model.shells.iter().filter(|sh| sh.closed).map(|sh| sh.faces.iter().map(|f| f.0).collect()).collect();
    let m = surface_measures(grid, &shells, Some(field));
    let mut face_min = vec![f64::INFINITY; model.faces.len()];
    for (t, a) in m.least_angles.iter().enumerate() {
        let f = grid.faces[t] as usize;
        face_min[f] = face_min[f].min(*a);
    }
    json!({
        "nodes": grid.points.len(),
        "triangles": grid.triangles.len(),
        "tetrahedra": 0,
        "prisms": 0,
        "seconds": { "geometry": s.geometry, "sizing": s.sizing, "surface": s.surface,
                     "checks": m.check_seconds, "measures": m.measure_seconds,
                     "total": s.geometry + s.sizing + s.surface + m.check_seconds + m.measure_seconds },
        "valid": m.valid,
        "defects": m.defects,
        "self_intersections": m.crossings,
        "quality": m.quality,
        "faces": faces.iter().enumerate().map(|(i, f)| json!({
            "id": i + 1, "triangles": f.triangles, "interior_nodes": f.interior_nodes, "swaps": f.swaps,
            "min_angle_deg": if face_min[i].is_finite() { json!(face_min[i]) } else { Value::Null },
        })).collect::<Vec<_>>(),
    })
}

/// Write the grid in the case's formats and the report into `out`. VGRID's set (`.cogsg`,
/// `.bc`, `.mapbc`) goes into `out/vgrid/` when a UGRID format is also asked for, since both
/// sets have a `.mapbc` of their own dialect.
pub fn write_all(case: &Case, out: &Path, grid: &mesh::VolumeMesh, report: &Value) -> Result<(), Failure> {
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
    let text = serde_json::to_string_pretty(report).map_err(|e| fail(e.to_string()))? + "\n";
    mesh::format::atomic(&out.join("report.json"), text.as_bytes()).map_err(|e| fail(e.to_string()))
}

/// Volume measures (SPEC §6): validity of every cell (positive — prisms and pyramids in every
/// decomposition —, faces shared from opposite sides, boundary = the triangles and
/// quadrilaterals), then dihedral angles, mean ratios and, with a field, the metric lengths of
/// the edges of the tetrahedra from `shapes_from` on (the inviscid part: the layers' cells are
/// flat by design and measured by [`layers`]). Returns (defects, quality additions, check
/// seconds, measure seconds).
pub fn volume_measures(
    grid: &mesh::VolumeMesh,
    field: Option<&SizingField>,
    shapes_from: usize,
) -> (Vec<mesh::check::TetDefect>, Value, f64, f64) {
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
    let mut q = json!({
        "min_dihedral_deg": dmin,
        "max_dihedral_deg": dmax,
        "tetrahedra_below_15_deg": mins.iter().filter(|&&m| m < 15.0).count(),
        "mean_ratio_min": ratios.iter().copied().fold(f64::INFINITY, f64::min),
        "mean_ratio_mean": ratios.iter().sum::<f64>() / n,
        "metric_edge_length": Value::Null,
    });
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
        q["metric_edge_length"] = distribution(lengths);
        // Stretched cells are thin in model space by design: their shape is seen in the metric.
        if field.is_anisotropic() {
            let (lo, hi, mins) = mesh::quality::tet_metric_dihedrals(grid, |v| sizes[v as usize].metric());
            q["metric_dihedral"] = json!({
                "min_deg": lo,
                "max_deg": hi,
                "tetrahedra_below_15_deg": mins.iter().filter(|&&m| m < 15.0).count(),
            });
        }
    }
    (defects, q, check_seconds, t.elapsed().as_secs_f64())
}

/// Add the volume grid to a surface report: counts, seconds, validity (SPEC §6) and quality
/// (dihedral angles, mean ratios, metric edge lengths of the tetrahedra's edges; the surface's
/// own distribution moves to `quality.surface_metric_edge_length`).
pub fn volume(
    rep: &mut Value,
    field: &SizingField,
    grid: &mesh::VolumeMesh,
    vr: &volume::VolumeReport,
    seconds: f64,
    inviscid_from: usize,
) {
    let (defects, vq, check_seconds, measure_seconds) = volume_measures(grid, Some(field), inviscid_from);
    let surface_valid = rep["valid"].as_bool().unwrap_or(false);
    rep["nodes"] = json!(grid.surface.points.len());
    rep["triangles"] = json!(grid.surface.triangles.len());
    rep["quadrilaterals"] = json!(grid.quads.len());
    rep["tetrahedra"] = json!(grid.tets.len());
    rep["prisms"] = json!(grid.prisms.len());
    rep["pyramids"] = json!(grid.pyramids.len());
    rep["valid"] = json!(surface_valid && defects.is_empty());
    if let Some(list) = rep["defects"].as_array_mut() {
        list.extend(defects.iter().map(|d| json!(d.to_string())));
    }
    let s = &mut rep["seconds"];
    s["volume"] = json!(seconds);
    s["checks"] = json!(s["checks"].as_f64().unwrap_or(0.0) + check_seconds);
    s["measures"] = json!(s["measures"].as_f64().unwrap_or(0.0) + measure_seconds);
    s["total"] = json!(s["total"].as_f64().unwrap_or(0.0) + seconds + check_seconds + measure_seconds);
    let q = &mut rep["quality"];
    q["surface_metric_edge_length"] = q["metric_edge_length"].take();
    if let (Some(q), Value::Object(add)) = (q.as_object_mut(), vq) {
        q.extend(add);
    }
    let f = &vr.front;
    rep["front"] = json!({
        "tetrahedra_made": f.made, "connected": f.connected, "demoted": f.demoted,
        "cavities": f.cavities, "tetrahedra_removed": f.removed, "pockets": f.pockets,
        "seconds": vr.seconds.0,
    });
    if let Some(b) = &vr.bulk {
        rep["bulk"] = json!({
            "tetrahedra": b.tetrahedra, "nodes_inserted": b.inserted, "tetrahedra_peeled": b.peeled,
            "faces": b.faces, "seconds": b.seconds, "retries": b.retries, "abandoned": b.abandoned,
        });
    }
    let i = &vr.improve;
    rep["improve"] = json!({
        "face_swaps": i.face_swaps, "edge_removals": i.edge_removals, "moves": i.moves,
        "edge_splits": i.edge_splits,
        "edge_collapses": i.edge_collapses,
        "boundary_collapses": i.boundary_collapses,
        "boundary_moves": i.boundary_moves,
        "seconds": vr.seconds.1,
    });
}

/// Add the viscous layers to a volume report (the paper's Tables 2–3 split: viscous and
/// inviscid counts and seconds), with the layer heights measured on the grid: along each wall
/// node's column, the height of layer k against the law δ₁gᵏ⁻¹.
pub fn layers(rep: &mut Value, grid: &mesh::VolumeMesh, l: &volume::LayeredReport, seconds: f64) {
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
    rep["layers"] = json!({
        "prisms": p, "pyramids": y, "tetrahedra": t,
        "inviscid_tetrahedra": l.inviscid_tetrahedra,
        "wall_nodes": s.wall_nodes,
        "layers_min": s.counts.0, "layers_max": s.counts.1,
        "nodes_full": s.full, "stopped_by_spacing": s.by_spacing,
        "stopped_by_stretching": s.by_stretching, "stopped_by_proximity": s.by_proximity,
        "no_direction": s.invisible, "lowered_by_grading": s.by_grading, "lowered_for_validity": s.by_validity,
        "validity_rounds": s.rounds,
        "faces_triangulated_again": l.remeshed_faces,
        "max_prism_aspect_ratio": aspect,
        "seconds": { "viscous": l.layer_seconds, "inviscid": inviscid_seconds, "volume": seconds },
        "cells_per_second": { "viscous": (p + y + t) as f64 / l.layer_seconds.max(1e-9),
                              "inviscid": l.inviscid_tetrahedra as f64 / inviscid_seconds.max(1e-9) },
    });
}
