//! The model's entities and their ids.

use crate::nurbs::{Curve, Surface};
use crate::tolerance::Tolerances;
use crate::{Aabb, Point2, Point3, Vector3};

macro_rules! id {
    ($name:ident, $what:literal) => {
        #[doc = concat!("Index of a ", $what, " in its [`Model`].")]
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub struct $name(pub u32);
        impl $name {
            /// The index as `usize`.
            pub fn index(self) -> usize {
                self.0 as usize
            }
        }
    };
}
id!(FaceId, "face");
id!(EdgeId, "edge");
id!(VertexId, "vertex");

/// A boundary-condition tag: a name and the solver's BC number.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Tag {
    /// Name written to `.mapbc` and used in case files (`faces = "wall"`).
    pub name: String,
    /// Solver boundary-condition number (e.g. FUN3D 4000 viscous wall, 5000 far field).
    pub bc: i32,
    /// The name of the set of tags this one belongs to, when it is one of several made from one
    /// thing (a box far field's six sides, `farfield_xmin` … in the group `farfield`): a face
    /// selection by the group's name selects them all.
    pub group: Option<String>,
}

impl Tag {
    /// A tag of its own (no group).
    pub fn new(name: impl Into<String>, bc: i32) -> Tag {
        Tag { name: name.into(), bc, group: None }
    }

    /// Whether a selection by `name` takes this tag: its own name or its group's.
    pub fn answers_to(&self, name: &str) -> bool {
        self.name == name || self.group.as_deref() == Some(name)
    }
}

/// A model vertex.
#[derive(Clone, Debug)]
pub struct Vertex {
    /// Position.
    pub point: Point3,
}

/// A model edge: a boundary curve shared by the faces that use it.
#[derive(Clone, Debug)]
pub struct Edge {
    /// Model-space curve from the file, when it gave one (else the first use's pcurve on its
    /// surface defines the edge).
    pub curve: Option<Curve>,
    /// Start and end vertex (equal for a closed edge).
    pub vertices: [VertexId; 2],
    /// The coedges using this edge, as (face, loop index, coedge index).
    pub uses: Vec<(FaceId, usize, usize)>,
    /// A collapsed boundary (pole or degenerate side): it needs no partner.
    pub degenerate: bool,
    /// Length in model space (0 when degenerate).
    pub length: f64,
}

/// One use of an edge by a face loop.
#[derive(Clone, Debug)]
pub struct Coedge {
    /// The edge.
    pub edge: EdgeId,
    /// True when the loop runs from the edge's first vertex to its second.
    pub same_sense: bool,
    /// The curve in the face's parameter space (x = u, y = v, z = 0), oriented along the loop.
    pub pcurve: Curve,
}

/// A closed loop of coedges in a face's parameter space; outer loops run counter-clockwise in
/// (u, v), holes clockwise.
#[derive(Clone, Debug, Default)]
pub struct Loop {
    /// The coedges in order.
    pub coedges: Vec<Coedge>,
}

/// A face: part of a surface bounded by loops.
#[derive(Clone, Debug)]
pub struct Face {
    /// The surface.
    pub surface: Surface,
    /// Loops; the first is the outer one.
    pub loops: Vec<Loop>,
    /// False when the face's outward normal is −S_u × S_v (set by shell orientation).
    pub sense: bool,
    /// Index into [`Model::tags`].
    pub tag: usize,
    /// Area of the trimmed face (computed once, when the model is sewn).
    pub area: f64,
    /// ∬ S_u × S_v du dv over the trimmed domain, its loops in their own turn (computed with
    /// the area): what [`crate::brep::trim_agreement`] checks the loops' model-space curves
    /// against.
    pub vector_area: Vector3,
    /// What the face came from ("plane", "nurbs", "revolution", "sphere", …).
    pub kind: String,
    /// Where it came from (e.g. "IGES 144 at DE 3", "primitive sphere #1").
    pub origin: String,
}

impl Face {
    /// Whether (u, v) lies in the face's trimmed domain: inside its outer loop and outside its
    /// holes, by the even–odd rule on its loops drawn with `per_coedge` points per coedge.
    pub fn contains_uv(&self, u: f64, v: f64, per_coedge: usize) -> bool {
        let n = per_coedge.max(2);
        let mut inside = false;
        for l in &self.loops {
            let pts: Vec<Point2> = l
                .coedges
                .iter()
                .flat_map(|c| {
                    let (t0, t1) = c.pcurve.range();
                    (0..n).map(move |k| uv(&c.pcurve, t0 + (t1 - t0) * k as f64 / n as f64))
                })
                .collect();
            let mut crossings = false;
            for k in 0..pts.len() {
                let (a, b) = (pts[k], pts[(k + 1) % pts.len()]);
                if (a.y > v) != (b.y > v) && u < a.x + (v - a.y) * (b.x - a.x) / (b.y - a.y) {
                    crossings = !crossings;
                }
            }
            inside ^= crossings;
        }
        inside
    }
}

/// A connected set of faces.
#[derive(Clone, Debug)]
pub struct Shell {
    /// Its faces.
    pub faces: Vec<FaceId>,
    /// Every non-degenerate edge of the shell has exactly two uses.
    pub closed: bool,
    /// The faces could be given one consistent orientation.
    pub oriented: bool,
    /// Enclosed volume (by the divergence theorem; meaningful when closed).
    pub volume: f64,
}

/// An edge with one use (a gap in a shell) or more than two (non-manifold).
#[derive(Clone, Debug)]
pub struct OpenEdge {
    /// The edge.
    pub edge: EdgeId,
    /// Faces using it.
    pub faces: Vec<FaceId>,
    /// End points.
    pub ends: [Point3; 2],
    /// Its length.
    pub length: f64,
}

/// A sewn boundary-representation model.
#[derive(Clone, Debug)]
pub struct Model {
    /// Faces.
    pub faces: Vec<Face>,
    /// Edges.
    pub edges: Vec<Edge>,
    /// Vertices.
    pub vertices: Vec<Vertex>,
    /// Shells.
    pub shells: Vec<Shell>,
    /// Tags referenced by faces.
    pub tags: Vec<Tag>,
    /// Length unit name (e.g. "MM", or "model" for primitives).
    pub units: String,
    /// The tolerances the model was sewn with.
    pub tolerances: Tolerances,
    /// Notes for the user (skipped entities, recomputed trimming curves, …).
    pub notes: Vec<String>,
}

impl Model {
    /// Bounding box of all faces (control nets).
    pub fn bbox(&self) -> Aabb {
        self.faces.iter().fold(Aabb::empty(), |b, f| b.union(&f.surface.bbox()))
    }

    /// Edges of closed-shell defects: used once, or more than twice.
    pub fn open_edges(&self) -> Vec<OpenEdge> {
        self.edges
            .iter()
            .enumerate()
            .filter(|(_, e)| !e.degenerate && e.uses.len() != 2)
            .map(|(i, e)| OpenEdge {
                edge: EdgeId(i as u32),
                faces: e.uses.iter().map(|u| u.0).collect(),
                ends: [self.vertices[e.vertices[0].index()].point, self.vertices[e.vertices[1].index()].point],
                length: e.length,
            })
            .collect()
    }

    /// For each of `open` (from [`Model::open_edges`]), the one-sided distance from its points
    /// to the nearest other open edge: the largest, over `samples` + 1 points along it, of the
    /// distance to the curves of the others — the nearest of their `segments`-piece polylines
    /// found first, then the curve near it — so that an edge matched by two shorter ones, or by
    /// one parameterised otherwise, measures its true gap. `None` when there is no other.
    pub fn open_edge_gaps(&self, open: &[OpenEdge], samples: usize, segments: usize) -> Vec<Option<f64>> {
        let (samples, segments) = (samples.max(1), segments.max(1));
        let lines: Vec<Vec<Point3>> = open
            .iter()
            .map(|o| (0..=segments).map(|k| self.edge_point(o.edge, k as f64 / segments as f64)).collect())
            .collect();
        let to_segment = |x: &Point3, a: &Point3, b: &Point3| {
            let d = b - a;
            let t = if d.norm_squared() > 0.0 { ((x - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0) } else { 0.0 };
            (x - (a + d * t)).norm()
        };
        let n = segments as f64;
        let gap = |i: usize| -> f64 {
            (0..=samples)
                .map(|k| self.edge_point(open[i].edge, k as f64 / samples as f64))
                .map(|x| {
                    let (j, k, _) = (0..open.len())
                        .filter(|&j| j != i)
                        .flat_map(|j| lines[j].windows(2).enumerate().map(move |(k, w)| (j, k, w)))
                        .map(|(j, k, w)| (j, k, to_segment(&x, &w[0], &w[1])))
                        .fold((0, 0, f64::INFINITY), |a, b| if b.2 < a.2 { b } else { a });
                    let (a, b) = (((k as f64 - 1.0) / n).max(0.0), ((k as f64 + 2.0) / n).min(1.0));
                    crate::minimize::golden_section(|s| (self.edge_point(open[j].edge, s) - x).norm(), a, b).1
                })
                .fold(0.0, f64::max)
        };
        (0..open.len()).map(|i| (open.len() > 1).then(|| gap(i))).collect()
    }

    /// Point on a coedge's curve in model space: S(pcurve(t)).
    pub fn coedge_point(&self, face: FaceId, coedge: &Coedge, t: f64) -> Point3 {
        let p = coedge.pcurve.point(t);
        self.faces[face.index()].surface.point(p.x, p.y)
    }

    /// Area of a face (trimmed), as computed by [`super::face_area`] when the model was sewn.
    pub fn face_area(&self, face: FaceId) -> f64 {
        self.faces[face.index()].area
    }

    /// The length of a face's loops (its edges' model-space lengths).
    pub fn face_perimeter(&self, face: FaceId) -> f64 {
        self.faces[face.index()].loops.iter().flat_map(|l| &l.coedges).map(|c| self.edges[c.edge.index()].length).sum()
    }

    /// Point of an edge at fraction `s` ∈ [0, 1] of its parameter range, running from its first
    /// vertex to its second: the file's model-space curve when it gave one, else the image on its
    /// surface of the first use's parameter-space curve (exact either way).
    pub fn edge_point(&self, edge: EdgeId, s: f64) -> Point3 {
        let e = &self.edges[edge.index()];
        let s = s.clamp(0.0, 1.0);
        if let Some(c) = &e.curve {
            let c = self.oriented_edge_curve(edge, c);
            let (t0, t1) = c.range();
            return c.point(t0 + s * (t1 - t0));
        }
        let Some(&(f, l, k)) = e.uses.first() else { return self.vertices[e.vertices[0].index()].point };
        let ce = &self.faces[f.index()].loops[l].coedges[k];
        let (t0, t1) = ce.pcurve.range();
        let t = if ce.same_sense { t0 + s * (t1 - t0) } else { t1 - s * (t1 - t0) };
        self.coedge_point(f, ce, t)
    }

    /// The model curve `c` of `edge` running from its first vertex to its second: turned when
    /// its end lies nearer the first vertex than its start. A closed edge's curve is kept as
    /// sewing stored it — along its first use — since both its ends are at the vertex and the
    /// comparison would be rounding.
    pub(crate) fn oriented_edge_curve<'c>(&self, edge: EdgeId, c: &'c Curve) -> std::borrow::Cow<'c, Curve> {
        let e = &self.edges[edge.index()];
        if e.vertices[0] == e.vertices[1] {
            return std::borrow::Cow::Borrowed(c);
        }
        let (t0, t1) = c.range();
        let v0 = self.vertices[e.vertices[0].index()].point;
        if (c.point(t0) - v0).norm() <= (c.point(t1) - v0).norm() {
            std::borrow::Cow::Borrowed(c)
        } else {
            std::borrow::Cow::Owned(c.reversed())
        }
    }

    /// Check the topology's invariants: every coedge starts and ends (on its surface) at its
    /// edge's vertices in its stated sense, consecutive coedges of a loop meet, and every edge's
    /// midpoint lies on each surface that uses it — all within the sewing tolerance (twice it for
    /// the midpoint, which involves a projection). Returns every violation found.
    pub fn validate(&self) -> Result<(), Vec<TopologyError>> {
        let tol = self.tolerances.sew;
        let mut errors = Vec::new();
        let vpt = |v: VertexId| self.vertices[v.index()].point;
        for (fi, f) in self.faces.iter().enumerate() {
            let face = FaceId(fi as u32);
            for (li, lp) in f.loops.iter().enumerate() {
                for (k, ce) in lp.coedges.iter().enumerate() {
                    let e = &self.edges[ce.edge.index()];
                    let (t0, t1) = ce.pcurve.range();
                    let (a, b) = (self.coedge_point(face, ce, t0), self.coedge_point(face, ce, t1));
                    let (va, vb) =
                        if ce.same_sense { (e.vertices[0], e.vertices[1]) } else { (e.vertices[1], e.vertices[0]) };
                    let gap = (a - vpt(va)).norm().max((b - vpt(vb)).norm());
                    if gap > tol {
                        errors.push(TopologyError::CoedgeOffVertex { face, loop_index: li, coedge: k, gap });
                    }
                    let next = &lp.coedges[(k + 1) % lp.coedges.len()];
                    let nv = if next.same_sense {
                        self.edges[next.edge.index()].vertices[0]
                    } else {
                        self.edges[next.edge.index()].vertices[1]
                    };
                    if nv != vb {
                        errors.push(TopologyError::LoopOpen { face, loop_index: li, coedge: k });
                    }
                }
            }
        }
        for (ei, e) in self.edges.iter().enumerate() {
            if e.degenerate {
                continue;
            }
            let m = self.edge_point(EdgeId(ei as u32), 0.5);
            for &(f, _, _) in &e.uses {
                let d = self.faces[f.index()].surface.closest_point(&m).distance;
                if d > 2.0 * tol {
                    errors.push(TopologyError::EdgeOffFace { edge: EdgeId(ei as u32), face: f, distance: d });
                }
            }
        }
        if errors.is_empty() {
            Ok(())
        } else {
            Err(errors)
        }
    }

    /// Total area of all faces.
    pub fn area(&self) -> f64 {
        self.faces.iter().map(|f| f.area).sum()
    }

    /// Faces carrying the tag named `name`, or a tag of the group `name`.
    pub fn faces_tagged(&self, name: &str) -> Vec<FaceId> {
        self.faces
            .iter()
            .enumerate()
            .filter(|(_, f)| self.tags[f.tag].answers_to(name))
            .map(|(i, _)| FaceId(i as u32))
            .collect()
    }
}

/// A violation of the model's invariants, found by [`Model::validate`].
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TopologyError {
    /// A coedge's image does not start or end at its edge's vertices.
    #[error("face {}, loop {}, coedge {}: its ends lie {gap:.3e} from its edge's vertices", face.0 + 1, loop_index + 1, coedge + 1)]
    CoedgeOffVertex {
        /// Face.
        face: FaceId,
        /// Loop index in the face.
        loop_index: usize,
        /// Coedge index in the loop.
        coedge: usize,
        /// Largest distance.
        gap: f64,
    },
    /// Consecutive coedges of a loop do not share a vertex.
    #[error("face {}, loop {}: coedge {} does not end where the next one starts", face.0 + 1, loop_index + 1, coedge + 1)]
    LoopOpen {
        /// Face.
        face: FaceId,
        /// Loop index.
        loop_index: usize,
        /// Coedge index.
        coedge: usize,
    },
    /// An edge does not lie on a face that uses it.
    #[error("edge {}: its midpoint lies {distance:.3e} from face {}", edge.0 + 1, face.0 + 1)]
    EdgeOffFace {
        /// Edge.
        edge: EdgeId,
        /// Face.
        face: FaceId,
        /// Distance.
        distance: f64,
    },
}

/// A point of a parameter-space curve as (u, v).
pub(crate) fn uv(c: &Curve, t: f64) -> Point2 {
    let p = c.point(t);
    Point2::new(p.x, p.y)
}

impl Model {
    /// The union of this model and `other`, whose geometry lies apart from it (a far field made
    /// around a CAD body): the other's faces, edges, vertices and shells follow this model's,
    /// renumbered, its tags merged by name (a tag of both keeps this model's BC, or the other's
    /// where this one has none, 0). The tolerances and units are this model's.
    pub fn with(mut self, other: Model) -> Model {
        let (nf, ne, nv) = (self.faces.len() as u32, self.edges.len() as u32, self.vertices.len() as u32);
        let tag_of: Vec<usize> = other
            .tags
            .iter()
            .map(|t| match self.tags.iter().position(|s| s.name == t.name) {
                Some(k) => {
                    if self.tags[k].bc == 0 {
                        self.tags[k].bc = t.bc;
                    }
                    k
                }
                None => {
                    self.tags.push(t.clone());
                    self.tags.len() - 1
                }
            })
            .collect();
        for mut f in other.faces {
            f.tag = tag_of[f.tag];
            for ce in f.loops.iter_mut().flat_map(|l| l.coedges.iter_mut()) {
                ce.edge = EdgeId(ce.edge.0 + ne);
            }
            self.faces.push(f);
        }
        for mut e in other.edges {
            e.vertices = e.vertices.map(|v| VertexId(v.0 + nv));
            for u in &mut e.uses {
                u.0 = FaceId(u.0 .0 + nf);
            }
            self.edges.push(e);
        }
        self.vertices.extend(other.vertices);
        for mut s in other.shells {
            s.faces = s.faces.iter().map(|f| FaceId(f.0 + nf)).collect();
            self.shells.push(s);
        }
        self.notes.extend(other.notes);
        self
    }
}
