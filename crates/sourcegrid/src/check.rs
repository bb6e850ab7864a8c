//! `sourcegrid check`: a grid file's validity and quality as JSON (SPEC §5–6), measured by
//! the same functions as `mesh`'s own report, so that a grid from another tool (Gmsh, AFLR3)
//! is measured against a case's sources exactly as sourcegrid's grids are.
//!
//! A grid with tetrahedra has its boundary triangles turned to face out of the domain first
//! (other tools orient them by their CAD surfaces; the count turned is reported): validity is
//! about the cells and the boundary's nodes, not a file's orientation convention.

use std::path::Path;

use serde_json::{json, Value};

use crate::error::{Failure, InputError};
use crate::{field, report};

/// Read `grid_path`, measure it (with the sizing field of `case` when given) and print JSON.
pub fn run(grid_path: &Path, case: Option<&Path>) -> Result<(), Failure> {
    let field = case.map(field::of_case_file).transpose()?;
    if !grid_path.is_file() {
        return Err(InputError::file(grid_path, "the grid file does not exist").into());
    }
    let t0 = std::time::Instant::now();
    let mut grid = mesh::format::read(grid_path).map_err(InputError::from)?;
    let read_seconds = t0.elapsed().as_secs_f64();
    let turned = grid.orient_boundary_by_tets();
    let all_tags: Vec<u32> = (0..grid.surface.tags.len() as u32).collect();
    let shells = if grid.surface.triangles.is_empty() { Vec::new() } else { vec![all_tags] };
    let s = if grid.quads.is_empty() {
        report::surface_measures(&grid.surface, &shells, field.as_ref())
    } else {
        // The boundary is the triangles and the layers' quadrilaterals: closed as the two
        // together (the quadrilaterals split), measured as the triangles alone.
        let mut s = report::surface_measures(&grid.surface, &[], field.as_ref());
        let defects = mesh::check::closed_shells(&grid.decomposed().surface, &shells);
        s.valid &= defects.is_empty();
        s.defects = defects.iter().take(20).map(|d| d.to_string()).collect();
        s
    };
    let mut quality = s.quality;
    let mut defects = s.defects;
    let mut valid = s.valid;
    let mut seconds = json!({ "read": read_seconds, "checks": s.check_seconds, "measures": s.measure_seconds });
    if grid.cells() > 0 {
        let (tet_defects, vq, check_seconds, measure_seconds) = report::volume_measures(&grid, field.as_ref(), 0);
        valid &= tet_defects.is_empty();
        defects.extend(tet_defects.iter().map(|d| d.to_string()));
        quality = quality.with_volume(vq);
        seconds["checks"] = json!(s.check_seconds + check_seconds);
        seconds["measures"] = json!(s.measure_seconds + measure_seconds);
    }
    let mut per_tag = vec![0usize; grid.surface.tags.len()];
    for &t in &grid.surface.tag_of {
        per_tag[t as usize] += 1;
    }
    let out = json!({
        "file": grid_path.display().to_string(),
        "nodes": grid.surface.points.len(),
        "triangles": grid.surface.triangles.len(),
        "quadrilaterals": grid.quads.len(),
        "tetrahedra": grid.tets.len(),
        "prisms": grid.prisms.len(),
        "pyramids": grid.pyramids.len(),
        "volume": if grid.cells() == 0 { Value::Null } else { json!(grid.volume()) },
        "tags": grid.surface.tags.iter().zip(&per_tag).enumerate().map(|(k, (t, n))| json!({
            "index": k + 1, "name": t.name, "bc": t.bc, "triangles": n,
        })).collect::<Vec<_>>(),
        "valid": valid,
        "defects": defects,
        "self_intersections": s.crossings,
        "boundary_triangles_turned": turned,
        "quality": quality,
        "seconds": seconds,
    });
    let text =
        serde_json::to_string_pretty(&out).map_err(|e| Failure::Internal { stage: "check", message: e.to_string() })?;
    crate::print_out(&text);
    Ok(())
}
