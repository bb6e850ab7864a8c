//! `sourcegrid inspect`: the model as JSON (SPEC §5).

use geometry::{Aabb, Model};
use serde_json::{json, Value};

fn bbox(b: &Aabb) -> Value {
    json!({ "min": [b.min.x, b.min.y, b.min.z], "max": [b.max.x, b.max.y, b.max.z] })
}

/// The JSON summary of a model (`source`: where it came from).
pub fn summary(model: &Model, source: &str, sources: Option<usize>) -> Value {
    let mut total = 0.0;
    let trims: Vec<geometry::brep::TrimAgreement> = {
        use rayon::prelude::*;
        (0..model.faces.len() as u32)
            .into_par_iter()
            .map(|f| geometry::brep::trim_agreement(model, geometry::brep::FaceId(f)))
            .collect()
    };
    let faces: Vec<Value> = model
        .faces
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let a = f.area;
            total += a;
            let tag = &model.tags[f.tag];
            json!({
                "id": i + 1,
                "kind": f.kind,
                "origin": f.origin,
                "tag": tag.name,
                "bc": tag.bc,
                "degree": [f.surface.degree().0, f.surface.degree().1],
                "control_points": [f.surface.control_point_count().0, f.surface.control_point_count().1],
                "rational": f.surface.is_rational(),
                "loops": f.loops.len(),
                "area": a,
                "trims": { "relative_difference": trims[i].relative, "agree": !trims[i].disagrees() },
                "bbox": bbox(&f.surface.bbox()),
            })
        })
        .collect();
    let shells: Vec<Value> = model
        .shells
        .iter()
        .map(|s| {
            json!({
                "closed": s.closed,
                "oriented": s.oriented,
                "faces": s.faces.iter().map(|f| f.0 + 1).collect::<Vec<_>>(),
                "volume": if s.closed { json!(s.volume) } else { Value::Null },
            })
        })
        .collect();
    let open: Vec<Value> = model
        .open_edges()
        .iter()
        .map(|o| {
            json!({
                "edge": o.edge.0 + 1,
                "faces": o.faces.iter().map(|f| f.0 + 1).collect::<Vec<_>>(),
                "uses": o.faces.len(),
                "length": o.length,
                "from": [o.ends[0].x, o.ends[0].y, o.ends[0].z],
                "to": [o.ends[1].x, o.ends[1].y, o.ends[1].z],
            })
        })
        .collect();
    let tags: Vec<Value> = model
        .tags
        .iter()
        .enumerate()
        .map(|(k, t)| {
            json!({
                "name": t.name,
                "bc": t.bc,
                "group": t.group,
                "faces": model.faces.iter().enumerate().filter(|(_, f)| f.tag == k).map(|(i, _)| i + 1).collect::<Vec<_>>(),
            })
        })
        .collect();
    let mut v = json!({
        "source": source,
        "units": model.units,
        "faces": faces,
        "edges": model.edges.iter().filter(|e| !e.degenerate).count(),
        "degenerate_edges": model.edges.iter().filter(|e| e.degenerate).count(),
        "vertices": model.vertices.len(),
        "open_edges": open,
        "shells": shells,
        "area": total,
        "bbox": bbox(&model.bbox()),
        "tags": tags,
        "tolerance": { "model_size": model.tolerances.model_size, "sew": model.tolerances.sew },
        "notes": model.notes,
    });
    if let Some(n) = sources {
        v["sources"] = json!(n);
    }
    v
}
