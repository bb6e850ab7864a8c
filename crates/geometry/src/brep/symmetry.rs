//! A symmetry plane closing a half model: the plane (`x`, `y` or `z` = a value), the model's free
//! loops that lie on it — chained from its open edges, each edge a model-space curve — which become
//! holes in the plane's face, and the faces of a model handed back for sewing into a larger one.

use super::model::{EdgeId, FaceId, Model, OpenEdge};
use super::sew::{RawCoedge, RawFace, RawLoop};
use crate::nurbs::Curve;
use crate::{Point3, Vector3};

/// A coordinate plane: the points whose coordinate `axis` (0 = x, 1 = y, 2 = z) equals `value`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// 0, 1 or 2 for x, y or z.
    pub axis: usize,
    /// The coordinate's value on the plane.
    pub value: f64,
}

impl Plane {
    /// Parses `"y=0"`, `"z = -1.5"` (the axis letter in either case).
    pub fn parse(text: &str) -> Result<Plane, String> {
        let err = || format!("`{text}` is not a plane: write the axis and its value, e.g. \"y=0\" or \"z = -1.5\"");
        let (axis, value) = text.split_once('=').ok_or_else(err)?;
        let axis = match axis.trim().to_ascii_lowercase().as_str() {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            _ => return Err(err()),
        };
        let value: f64 = value.trim().parse().map_err(|_| err())?;
        if !value.is_finite() {
            return Err(err());
        }
        Ok(Plane { axis, value })
    }

    /// Signed distance of `p` from the plane (positive on the side of increasing coordinate).
    pub fn distance(&self, p: &Point3) -> f64 {
        p[self.axis] - self.value
    }

    /// The unit normal, towards increasing coordinate.
    pub fn normal(&self) -> Vector3 {
        let mut n = Vector3::zeros();
        n[self.axis] = 1.0;
        n
    }

    /// The plane as written in a case file (`y = 0`).
    pub fn name(&self) -> String {
        format!("{} = {}", ["x", "y", "z"][self.axis], self.value)
    }
}

/// Points of an open edge tested against the plane.
const PLANE_SAMPLES: usize = 16;

/// Pieces of the first Hermite fit of an edge with no model-space curve; doubled until the fit
/// lies within [`FIT_FRACTION`] of the sewing tolerance of the edge, at most [`MAX_FIT_PIECES`].
const FIRST_FIT_PIECES: usize = 16;
const MAX_FIT_PIECES: usize = 4096;
const FIT_FRACTION: f64 = 1e-2;

/// The free loops of a model on a plane, and the open edges that are not on it.
#[derive(Clone, Debug, Default)]
pub struct FreeLoops {
    /// Each loop's model-space curves in order, each running from where the previous one ends.
    pub loops: Vec<Vec<Curve>>,
    /// Open edges (one use) not lying on the plane within the sewing tolerance.
    pub off_plane: Vec<OpenEdge>,
    /// Edges used by more than two faces (on the plane or not).
    pub non_manifold: Vec<OpenEdge>,
    /// Where the edges on the plane do not chain into loops: a vertex met by other than two of them.
    pub branch_points: Vec<Point3>,
}

impl Model {
    /// Whether an edge lies on `plane`: its points, at [`PLANE_SAMPLES`] + 1 along it, within the
    /// sewing tolerance of it.
    pub fn edge_on(&self, edge: EdgeId, plane: &Plane) -> bool {
        let tol = self.tolerances.sew;
        (0..=PLANE_SAMPLES)
            .all(|k| plane.distance(&self.edge_point(edge, k as f64 / PLANE_SAMPLES as f64)).abs() <= tol)
    }

    /// The faces lying in `plane`: their surface's control net within the sewing tolerance of it
    /// (a planar face on a symmetry plane, such as a closed half wing's root cap).
    pub fn faces_on(&self, plane: &Plane) -> Vec<FaceId> {
        let tol = self.tolerances.sew;
        (0..self.faces.len())
            .filter(|&i| {
                let b = self.faces[i].surface.bbox();
                plane.distance(&b.min).abs() <= tol && plane.distance(&b.max).abs() <= tol
            })
            .map(|i| FaceId(i as u32))
            .collect()
    }

    /// The model's free loops on `plane`: its edges with one use that lie on the plane
    /// ([`Model::edge_on`]), chained at their shared vertices into closed loops (a hole each in
    /// the plane's face). Open edges off the plane and edges with more than two uses are returned
    /// for the caller to report; so are vertices where the chains branch or stop.
    pub fn free_loops_on(&self, plane: &Plane) -> FreeLoops {
        let mut out = FreeLoops::default();
        let mut on: Vec<EdgeId> = Vec::new();
        for o in self.open_edges() {
            if o.faces.len() > 2 {
                out.non_manifold.push(o);
            } else if self.edge_on(o.edge, plane) {
                on.push(o.edge);
            } else {
                out.off_plane.push(o);
            }
        }
        // Vertex → the (edge, end) pairs meeting it.
        let mut at: std::collections::BTreeMap<u32, Vec<(usize, usize)>> = Default::default();
        for (i, e) in on.iter().enumerate() {
            for end in 0..2 {
                at.entry(self.edges[e.index()].vertices[end].0).or_default().push((i, end));
            }
        }
        for (v, list) in &at {
            if list.len() != 2 {
                out.branch_points.push(self.vertices[*v as usize].point);
            }
        }
        if !out.branch_points.is_empty() {
            return out;
        }
        let mut used = vec![false; on.len()];
        for start in 0..on.len() {
            if used[start] {
                continue;
            }
            let mut curves = Vec::new();
            let (mut edge, mut forward) = (start, true);
            let first_vertex = self.edges[on[start].index()].vertices[0].0;
            loop {
                used[edge] = true;
                let c = self.edge_curve(on[edge]);
                curves.push(if forward { c } else { c.reversed() });
                let vs = self.edges[on[edge].index()].vertices;
                let end = if forward { vs[1].0 } else { vs[0].0 };
                if end == first_vertex {
                    break;
                }
                let Some(&(next, which)) = at[&end].iter().find(|(j, _)| !used[*j]) else { break };
                (edge, forward) = (next, which == 0);
            }
            out.loops.push(curves);
        }
        out
    }

    /// An edge's model-space curve from its first vertex to its second: the file's curve when it
    /// gave one (a closed edge's along its first use), else a C¹ cubic Hermite
    /// fit of its image on the first face using it, with the surface's exact tangents, refined
    /// until it lies within a hundredth of the sewing tolerance.
    pub fn edge_curve(&self, edge: EdgeId) -> Curve {
        let e = &self.edges[edge.index()];
        if let Some(c) = &e.curve {
            return self.oriented_edge_curve(edge, c).into_owned();
        }
        let (f, l, k) = e.uses[0];
        let face = &self.faces[f.index()];
        let ce = &face.loops[l].coedges[k];
        let pc = if ce.same_sense { ce.pcurve.clone() } else { ce.pcurve.reversed() };
        let (t0, t1) = pc.range();
        let image = |t: f64| {
            let (p, d, _) = pc.derivatives(t);
            let (x, su, sv) = face.surface.first_derivatives(p.x, p.y);
            (x, su * d.x + sv * d.y)
        };
        let mut n = FIRST_FIT_PIECES;
        loop {
            let ts: Vec<f64> = (0..=n).map(|i| t0 + (t1 - t0) * i as f64 / n as f64).collect();
            let (pts, tans): (Vec<Point3>, Vec<Vector3>) = ts.iter().map(|&t| image(t)).unzip();
            let Ok(fit) = Curve::hermite_with_tangents(&ts, &pts, &tans) else {
                return Curve::polyline(&pts).unwrap_or_else(|_| Curve::line(pts[0], pts[n]));
            };
            let worst = ts
                .windows(2)
                .map(|w| 0.5 * (w[0] + w[1]))
                .map(|t| (fit.point(t) - image(t).0).norm())
                .fold(0.0, f64::max);
            if worst <= FIT_FRACTION * self.tolerances.sew || n >= MAX_FIT_PIECES {
                return fit;
            }
            n *= 2;
        }
    }

    /// The faces for which `keep` holds, as raw faces to sew into another model: each coedge
    /// its parameter-space curve and its edge's model-space curve along the loop; tags as here.
    pub fn to_raw(&self, keep: impl Fn(FaceId) -> bool) -> Vec<RawFace> {
        let curve_of: Vec<Option<Curve>> = (0..self.edges.len())
            .map(|i| self.edges[i].curve.as_ref().map(|_| self.edge_curve(EdgeId(i as u32))))
            .collect();
        self.faces
            .iter()
            .enumerate()
            .filter(|(i, _)| keep(FaceId(*i as u32)))
            .map(|(_, f)| RawFace {
                surface: f.surface.clone(),
                loops: f
                    .loops
                    .iter()
                    .map(|l| RawLoop {
                        coedges: l
                            .coedges
                            .iter()
                            .map(|ce| RawCoedge {
                                pcurve: ce.pcurve.clone(),
                                curve: curve_of[ce.edge.index()].as_ref().map(|c| {
                                    if ce.same_sense {
                                        c.clone()
                                    } else {
                                        c.reversed()
                                    }
                                }),
                                edge: None,
                            })
                            .collect(),
                    })
                    .collect(),
                tag: f.tag,
                kind: f.kind.clone(),
                origin: f.origin.clone(),
            })
            .collect()
    }
}
