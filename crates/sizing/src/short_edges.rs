//! The spacing a model's short edges ask (the `proximity` defaults' second part, beside the thin
//! faces of [`crate::source::SurfaceSource::least_width`]).
//!
//! The surface grid cuts every model edge into at least one segment, so an edge of length L is
//! a triangle's side of length at most L. Where the field asks far more than L there — a 0.01
//! edge left between two fillets, where the spacing is 0.3 — the triangle on it is a needle
//! (a 0.01 base under 0.37 sides: 1.5°), and so is the tetrahedron on that triangle. An edge
//! shorter than [`SHORT`] times the field's spacing at its midpoint therefore gets a line source
//! along its chord with Δs₀ = L: the grid grades down to the edge and back out at the field's
//! growth, as a mesher whose surface spacing extends from its edges' would.

use geometry::brep::EdgeId;
use geometry::Model;

use crate::source::{LineSource, Source};
use crate::SizingField;

/// An edge is short when it is shorter than this fraction of the spacing h at its midpoint:
/// its one segment of length L under sides of the field's size makes an apex angle of
/// 2·asin(L/2h) — 41° at L = h/√2, where the fronts' own grading still shapes the triangle, and
/// 1.5° on the block's 0.0101 edge under h = 0.37.
pub const SHORT: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// The model's edges shorter than [`SHORT`] times `field`'s spacing at their midpoints, and no
/// shorter than `floor` (a sliver the sewing cannot tell from a point), with their lengths, in
/// edge order.
pub fn short_edges(model: &Model, field: &SizingField, floor: f64) -> Vec<(EdgeId, f64)> {
    model
        .edges
        .iter()
        .enumerate()
        .filter(|(_, e)| !e.degenerate && e.length >= floor)
        .filter_map(|(i, e)| {
            let id = EdgeId(i as u32);
            let mid = model.edge_point(id, 0.5);
            (e.length < SHORT * field.size(&mid).spacing).then_some((id, e.length))
        })
        .collect()
}

/// The line source of a short edge: its chord, Δs₀ = its length at both ends, strength 1.
pub fn edge_source(model: &Model, edge: EdgeId, length: f64) -> Source {
    let [a, b] = model.edges[edge.index()].vertices.map(|v| model.vertices[v.index()].point);
    let (a, b) = if a == b { (a, model.edge_point(edge, 0.5)) } else { (a, b) };
    Source::Line(LineSource { a, b, spacing: [length; 2], strength: [1.0; 2], stretch: None })
}

/// Lengths below this are slivers: two sewing tolerances, under which the sewing may merge a
/// feature's two sides (an edge's ends, a strip's two long edges), so the model cannot tell it
/// from a point or a line. Neither a short edge nor a thin face below it asks a spacing.
pub fn sliver(model: &Model) -> f64 {
    2.0 * model.tolerances.sew
}
