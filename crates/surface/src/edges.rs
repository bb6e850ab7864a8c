//! 1-D discretisation of the model's edges: each edge is cut into n segments of equal metric
//! length, n = max(1, round(L)), L = ∫ √(tᵀ M t) ds its metric length (the sizing field's
//! spacing and stretching on the curve). Each model vertex is one node; each edge's interior
//! nodes are shared by every face that uses it.

use geometry::{Model, Point3};
use rayon::prelude::*;
use sizing::SizingField;

/// Chords per edge for the metric-length integral.
const SAMPLES: usize = 256;

/// The nodes of the model's edges.
#[derive(Clone, Debug, Default)]
pub struct EdgeNodes {
    /// Node coordinates: first the model's vertices (node i = vertex i), then edge interiors.
    pub points: Vec<Point3>,
    /// Per edge: its nodes from its first vertex to its second, with the fraction s ∈ [0, 1] of
    /// the edge's parameter at each.
    pub edges: Vec<Vec<(u32, f64)>>,
}

/// Discretise every edge of `model` in `field`'s metric (edges in parallel; the result does not
/// depend on the thread count).
pub fn discretise(model: &Model, field: &SizingField) -> EdgeNodes {
    let cuts: Vec<Vec<f64>> = (0..model.edges.len())
        .into_par_iter()
        .map(|e| {
            let edge = &model.edges[e];
            if edge.degenerate {
                return vec![0.0, 1.0];
            }
            let id = geometry::brep::EdgeId(e as u32);
            let pts: Vec<Point3> = (0..=SAMPLES).map(|k| model.edge_point(id, k as f64 / SAMPLES as f64)).collect();
            let mut cum = vec![0.0];
            for w in pts.windows(2) {
                let mid = nalgebra::center(&w[0], &w[1]);
                let l = field.size(&mid).length(&(w[1] - w[0]));
                cum.push(cum.last().unwrap() + l);
            }
            let total = *cum.last().unwrap();
            let closed = edge.vertices[0] == edge.vertices[1];
            let mut n = (total.round() as usize).max(1);
            if closed {
                n = n.max(3);
            }
            let mut s = vec![0.0];
            for j in 1..n {
                let target = total * j as f64 / n as f64;
                let k = cum.partition_point(|&c| c < target).clamp(1, SAMPLES);
                let (c0, c1) = (cum[k - 1], cum[k]);
                let f = if c1 > c0 { (target - c0) / (c1 - c0) } else { 0.0 };
                s.push((k as f64 - 1.0 + f) / SAMPLES as f64);
            }
            s.push(1.0);
            s
        })
        .collect();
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
    out
}
