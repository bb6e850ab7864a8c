//! 1-D discretisation of the model's edges: each edge is cut into n segments of equal metric
//! length, n = max(1, round(L)), L = ∫ √(tᵀ M t) ds its metric length (the sizing field's
//! spacing and stretching on the curve). Each model vertex is one node; each edge's interior
//! nodes are shared by every face that uses it.

use geometry::{Model, Point3};
use rayon::prelude::*;
use sizing::SizingField;

use crate::SurfaceOptions;

/// The nodes of the model's edges.
#[derive(Clone, Debug, Default)]
pub struct EdgeNodes {
    /// Node coordinates: first the model's vertices (node i = vertex i), then edge interiors.
    pub points: Vec<Point3>,
    /// Per edge: its nodes from its first vertex to its second, with the fraction s ∈ [0, 1] of
    /// the edge's parameter at each.
    pub edges: Vec<Vec<(u32, f64)>>,
}

/// Discretise every edge of `model` in `field`'s metric, with
/// [`SurfaceOptions::edge_samples`] chords per edge for its metric length (edges in parallel;
/// the result does not depend on the thread count). An edge that would take more nodes than
/// [`SurfaceOptions::max_triangles`] is refused with [`crate::SurfaceError::TooLarge`] before
/// its nodes are made.
pub fn discretise(
    model: &Model,
    field: &SizingField,
    options: &SurfaceOptions,
) -> Result<EdgeNodes, crate::SurfaceError> {
    let (samples, max_nodes) = (options.edge_samples, options.max_triangles);
    let cuts: Vec<Vec<f64>> = (0..model.edges.len())
        .into_par_iter()
        .map(|e| {
            let edge = &model.edges[e];
            if edge.degenerate {
                return Ok(vec![0.0, 1.0]);
            }
            let id = geometry::brep::EdgeId(e as u32);
            let pts: Vec<Point3> = (0..=samples).map(|k| model.edge_point(id, k as f64 / samples as f64)).collect();
            let mut cum = vec![0.0];
            for w in pts.windows(2) {
                let mid = nalgebra::center(&w[0], &w[1]);
                let l = field.size(&mid).length(&(w[1] - w[0]));
                cum.push(cum.last().unwrap() + l);
            }
            let total = *cum.last().unwrap();
            // Refused before allocating: an edge cannot have more nodes than the budget.
            if !(total <= max_nodes as f64) {
                return Err(crate::SurfaceError::TooLarge {
                    place: format!("edge {} alone would take {total:.3e} nodes", e + 1),
                });
            }
            let closed = edge.vertices[0] == edge.vertices[1];
            let mut n = (total.round() as usize).max(1);
            if closed {
                n = n.max(3);
            }
            let mut s = vec![0.0];
            for j in 1..n {
                let target = total * j as f64 / n as f64;
                let k = cum.partition_point(|&c| c < target).clamp(1, samples);
                let (c0, c1) = (cum[k - 1], cum[k]);
                let f = if c1 > c0 { (target - c0) / (c1 - c0) } else { 0.0 };
                s.push((k as f64 - 1.0 + f) / samples as f64);
            }
            s.push(1.0);
            Ok(s)
        })
        .collect::<Result<_, _>>()?;
    let mut out = EdgeNodes { points: model.vertices.iter().map(|v| v.point).collect(), edges: Vec::new() };
    for (e, s) in cuts.into_iter().enumerate() {
        let edge = &model.edges[e];
        let id = geometry::brep::EdgeId(e as u32);
        let [v0, v1] = edge.vertices;
        let mut list = vec![(v0.0, 0.0)];
        if !edge.degenerate {
            for &f in &s[1..s.len() - 1] {
                list.push((out.points.len() as u32, f));
                out.points.push(model.edge_point(id, f));
            }
        }
        list.push((v1.0, 1.0));
        out.edges.push(list);
    }
    Ok(out)
}

/// Triangles the faces will take, predicted from their boundaries before any face is meshed:
/// per face 4/√3 · area / h̄², h̄ the mean spacing of its loops' edge nodes (an equilateral
/// triangle of edge h has area √3/4 · h²). Exact for a uniform spacing; a field finer inside a
/// face than on its boundary makes more. Faces without edges count 0.
pub fn predicted_triangles(model: &Model, nodes: &EdgeNodes) -> f64 {
    let mut total = 0.0;
    for face in &model.faces {
        let (mut length, mut segments) = (0.0, 0usize);
        for ce in face.loops.iter().flat_map(|l| l.coedges.iter()) {
            let list = &nodes.edges[ce.edge.index()];
            for w in list.windows(2) {
                length += (nodes.points[w[1].0 as usize] - nodes.points[w[0].0 as usize]).norm();
            }
            segments += list.len().saturating_sub(1);
        }
        if segments > 0 && length > 0.0 {
            let h = length / segments as f64;
            total += 4.0 / 3f64.sqrt() * face.area / (h * h);
        }
    }
    total
}
