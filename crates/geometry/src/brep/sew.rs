//! Sewing: building shared edges, vertices and shells from faces that only know their own
//! boundaries (IGES files carry no topology).
//!
//! 1. Every loop is oriented (outer counter-clockwise in (u, v), holes clockwise; the loop with
//!    the largest parameter area is the outer one).
//! 2. Boundary curves shorter than the sewing tolerance are degenerate (poles, collapsed sides).
//! 3. Curve ends closer than the tolerance become one vertex.
//! 4. A curve passing through a vertex (within tolerance) is split there, so that a long edge of
//!    one face meets the several shorter edges of its neighbours.
//! 5. Pieces with the same end vertices that coincide (their points lie within the matching
//!    tolerance of each other) become one edge.
//! 6. Faces joined by edges form shells; a shell is closed when each of its edges has exactly two
//!    uses, and is oriented consistently (each edge traversed once each way) with its normals
//!    pointing out of the volume it encloses.
//!
//! A source with topology (STEP) names the edge of each coedge ([`FileEdge`]): uses of one edge
//! share their vertices and are one edge without a geometric match or a split (steps 3–5).
//! What does not match is left open and reported by [`Model::open_edges`]; nothing is merged on a
//! guess. [`sew`] is these steps in order, one function each.

use std::collections::HashMap;

use super::model::{Coedge, Edge, EdgeId, Face, FaceId, Loop, Model, Shell, Tag, Vertex, VertexId};
use super::pcurve::loop_signed_area;
use crate::nurbs::{Curve, Surface};
use crate::tolerance::Tolerances;
use crate::{Point3, Vector3};

/// One boundary curve of a face before sewing.
#[derive(Clone, Debug)]
pub struct RawCoedge {
    /// Curve in the face's parameter space (x = u, y = v), oriented along the loop.
    pub pcurve: Curve,
    /// The model-space curve it stands for, same orientation, when the source has one.
    pub curve: Option<Curve>,
    /// The edge the source says it uses, when the source has topology (STEP).
    pub edge: Option<FileEdge>,
}

/// A source's own edge: coedges with one key are uses of one edge, and `forward` says which
/// way each runs along it. Sewing takes such edges as the file gives them — their uses are
/// shared without a geometric match and are not split at other vertices — wherever the file
/// shares them (two uses or more); an edge the file uses once is sewn like any other curve.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FileEdge {
    /// (body instance, the file's edge id).
    pub key: (u32, u64),
    /// True when the coedge runs from the edge's start to its end.
    pub forward: bool,
}

/// A closed chain of boundary curves.
#[derive(Clone, Debug, Default)]
pub struct RawLoop {
    /// Curves in order (each one's end is the next one's start).
    pub coedges: Vec<RawCoedge>,
}

/// A face before sewing.
#[derive(Clone, Debug)]
pub struct RawFace {
    /// Surface.
    pub surface: Surface,
    /// Loops in any order (the outer one is found by area).
    pub loops: Vec<RawLoop>,
    /// Index into the tag list given to [`sew`].
    pub tag: usize,
    /// Kind name for reports.
    pub kind: String,
    /// Origin for reports.
    pub origin: String,
}

impl RawFace {
    /// The box holding all `faces` (their control nets): the model size tolerances derive from.
    pub fn extent(faces: &[RawFace]) -> crate::Aabb {
        faces.iter().fold(crate::Aabb::empty(), |b, f| b.union(&f.surface.bbox()))
    }

    /// A face covering the whole domain of `surface`: one loop of the four iso-parameter sides.
    pub fn untrimmed(surface: Surface, tag: usize, kind: &str, origin: String) -> RawFace {
        let ((u0, u1), (v0, v1)) = surface.domain();
        let c = [(u0, v0), (u1, v0), (u1, v1), (u0, v1)];
        let coedges = (0..4)
            .map(|k| {
                let (a, b) = (c[k], c[(k + 1) % 4]);
                RawCoedge {
                    pcurve: Curve::line(Point3::new(a.0, a.1, 0.0), Point3::new(b.0, b.1, 0.0)),
                    curve: None,
                    edge: None,
                }
            })
            .collect();
        RawFace { surface, loops: vec![RawLoop { coedges }], tag, kind: kind.to_string(), origin }
    }
}

/// A boundary piece during sewing.
struct Piece {
    face: usize,
    pcurve: Curve,
    curve: Option<Curve>,
    edge: Option<FileEdge>,
    samples: Vec<(f64, Point3)>,
    length: f64,
    degenerate: bool,
    ends: [usize; 2],
}

fn image(surface: &Surface, pc: &Curve, t: f64) -> Point3 {
    let p = pc.point(t);
    surface.point(p.x, p.y)
}

/// Closest point of the image S(pcurve(t)) of a piece to `x`: nearest sample, then golden-section
/// search between the neighbouring samples. Returns (t, distance).
fn closest_on_piece(surface: &Surface, p: &Piece, x: &Point3) -> (f64, f64) {
    let s = &p.samples;
    let k =
        (0..s.len()).min_by(|&a, &b| (s[a].1 - x).norm_squared().total_cmp(&(s[b].1 - x).norm_squared())).unwrap_or(0);
    let (a, b) = (s[k.saturating_sub(1)].0, s[(k + 1).min(s.len() - 1)].0);
    let (t, d) = crate::minimize::golden_section(|t| (image(surface, &p.pcurve, t) - x).norm(), a, b);
    (t, d.min(s[k].1.coords.metric_distance(&x.coords)))
}

fn make_piece(
    surface: &Surface,
    face: usize,
    pcurve: Curve,
    curve: Option<Curve>,
    edge: Option<FileEdge>,
    tol: &Tolerances,
) -> Piece {
    let mut ts = pcurve.sample_parameters(8);
    if ts.len() < 17 {
        let (t0, t1) = pcurve.range();
        ts = (0..=16).map(|i| t0 + (t1 - t0) * i as f64 / 16.0).collect();
    }
    let samples: Vec<(f64, Point3)> = ts.iter().map(|&t| (t, image(surface, &pcurve, t))).collect();
    let length: f64 = samples.windows(2).map(|w| (w[1].1 - w[0].1).norm()).sum();
    Piece { face, pcurve, curve, edge, samples, length, degenerate: length <= tol.sew, ends: [0, 0] }
}

/// Vertices (other than its own ends) lying within the sewing tolerance of a piece's interior,
/// as (parameter, vertex) sorted along the piece.
fn interior_vertices(p: &Piece, surface: &Surface, vertices: &[Vertex], tol: &Tolerances) -> Vec<(f64, usize)> {
    let mut cuts: Vec<(f64, usize)> = Vec::new();
    if p.degenerate {
        return cuts;
    }
    let bbox = crate::Aabb::from_points(p.samples.iter().map(|s| &s.1)).inflated(0.05 * p.length + tol.sew);
    let (first, last) = (p.samples[0].1, p.samples[p.samples.len() - 1].1);
    let (t0, t1) = p.pcurve.range();
    for (vi, v) in vertices.iter().enumerate() {
        if p.ends.contains(&vi) || bbox.distance(&v.point) > 0.0 {
            continue;
        }
        let (t, d) = closest_on_piece(surface, p, &v.point);
        if d <= tol.sew && t > t0 && t < t1 {
            let x = image(surface, &p.pcurve, t);
            if (x - first).norm() > tol.sew && (x - last).norm() > tol.sew {
                cuts.push((t, vi));
            }
        }
    }
    cuts.sort_by(|a, b| a.0.total_cmp(&b.0));
    cuts
}

/// The edge a piece stands for (before its uses are listed).
fn edge_of(p: &Piece) -> Edge {
    Edge {
        curve: p.curve.clone(),
        vertices: [VertexId(p.ends[0] as u32), VertexId(p.ends[1] as u32)],
        uses: Vec::new(),
        degenerate: false,
        length: p.length,
    }
}

/// The file edges that pieces share (two uses or more), each with its pieces in order.
fn shared_edges(pieces: &[Piece]) -> std::collections::BTreeMap<(u32, u64), Vec<usize>> {
    let mut by_key: std::collections::BTreeMap<(u32, u64), Vec<usize>> = Default::default();
    for (i, p) in pieces.iter().enumerate() {
        if let Some(e) = p.edge {
            by_key.entry(e.key).or_default().push(i);
        }
    }
    by_key.retain(|_, m| m.len() > 1);
    by_key
}

struct UnionFind(Vec<usize>);
impl UnionFind {
    fn new(n: usize) -> Self {
        UnionFind((0..n).collect())
    }
    fn find(&mut self, mut i: usize) -> usize {
        while self.0[i] != i {
            self.0[i] = self.0[self.0[i]];
            i = self.0[i];
        }
        i
    }
    fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            self.0[ra.max(rb)] = ra.min(rb);
        }
    }
}

/// Sew `faces` into a model with the given tolerances. Tags are indexed by `RawFace::tag`.
pub fn sew(mut faces: Vec<RawFace>, tags: Vec<Tag>, tol: Tolerances, units: &str, mut notes: Vec<String>) -> Model {
    orient_loops(&mut faces);
    let mut pieces = Pieces::of(&faces, &tol);
    let vertices = join_ends(&mut pieces.all, &tol, &mut notes);
    let pieces = split_at_vertices(pieces, &faces, &vertices, &tol);
    let open_loops = open_loops(&pieces, &tol, &mut notes);
    let matched = match_edges(&pieces.all, &faces, &tol);
    let (mut model_faces, edges) = assemble_faces(faces, &pieces, matched);
    let mut shells = shells_of(&mut model_faces, &edges, &open_loops);
    integrate_shells(&mut model_faces, &mut shells);
    let open = edges.iter().filter(|e| !e.degenerate && e.uses.len() != 2).count();
    if open > 0 {
        notes.push(format!(
            "{open} edge(s) have one use or more than two: the model is not closed there (see open_edges)"
        ));
    }
    Model { faces: model_faces, edges, vertices, shells, tags, units: units.to_string(), tolerances: tol, notes }
}

/// Step 1: Each face's loops oriented: the one of largest parameter area is the outer one,
/// counter-clockwise in (u, v), first; the holes clockwise.
fn orient_loops(faces: &mut [RawFace]) {
    for f in faces.iter_mut() {
        let mut with_area: Vec<(f64, RawLoop)> = f
            .loops
            .drain(..)
            .map(|l| {
                let a = loop_signed_area(&l.coedges.iter().map(|c| &c.pcurve).collect::<Vec<_>>());
                (a, l)
            })
            .collect();
        with_area.sort_by(|a, b| b.0.abs().total_cmp(&a.0.abs()));
        for (k, (a, mut l)) in with_area.into_iter().enumerate() {
            let want_ccw = k == 0;
            if (a > 0.0) != want_ccw {
                l.coedges.reverse();
                for c in &mut l.coedges {
                    c.pcurve = c.pcurve.reversed();
                    c.curve = c.curve.as_ref().map(Curve::reversed);
                    if let Some(e) = &mut c.edge {
                        e.forward = !e.forward;
                    }
                }
            }
            f.loops.push(l);
        }
    }
}

/// The boundary pieces of every face, and which pieces make each loop, in order.
struct Pieces {
    all: Vec<Piece>,
    /// Face → loop → the loop's pieces (indices into `all`).
    loops: Vec<Vec<Vec<usize>>>,
}

impl Pieces {
    /// Step 2: One piece per coedge.
    fn of(faces: &[RawFace], tol: &Tolerances) -> Pieces {
        let mut pieces: Vec<Piece> = Vec::new();
        let mut loop_pieces: Vec<Vec<Vec<usize>>> = Vec::new();
        for (fi, f) in faces.iter().enumerate() {
            let mut lps = Vec::new();
            for l in &f.loops {
                let mut ids = Vec::new();
                for c in &l.coedges {
                    ids.push(pieces.len());
                    pieces.push(make_piece(&f.surface, fi, c.pcurve.clone(), c.curve.clone(), c.edge, tol));
                }
                lps.push(ids);
            }
            loop_pieces.push(lps);
        }
        Pieces { all: pieces, loops: loop_pieces }
    }
}

/// Step 3: The vertices: all piece ends within the sewing tolerance clustered (hash grid), and the
/// ends of a file's shared edge joined as the file says; each piece's `ends` set. A cluster
/// wider than the tolerance is noted.
fn join_ends(pieces: &mut [Piece], tol: &Tolerances, notes: &mut Vec<String>) -> Vec<Vertex> {
    let mut ends: Vec<Point3> = Vec::new();
    for p in pieces.iter() {
        ends.push(p.samples[0].1);
        ends.push(p.samples[p.samples.len() - 1].1);
    }
    let cell = 2.0 * tol.sew;
    let key = |p: &Point3| ((p.x / cell).floor() as i64, (p.y / cell).floor() as i64, (p.z / cell).floor() as i64);
    let mut grid: HashMap<(i64, i64, i64), Vec<usize>> = HashMap::new();
    let mut uf = UnionFind::new(ends.len());
    for (i, p) in ends.iter().enumerate() {
        let (kx, ky, kz) = key(p);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(list) = grid.get(&(kx + dx, ky + dy, kz + dz)) {
                        for &j in list {
                            if (ends[j] - p).norm() <= tol.sew {
                                uf.union(i, j);
                            }
                        }
                    }
                }
            }
        }
        grid.entry((kx, ky, kz)).or_default().push(i);
    }
    // A file's shared edge joins its uses' ends: start with start where they run the same way.
    let shared = shared_edges(pieces);
    for members in shared.values() {
        let a = members[0];
        for &b in &members[1..] {
            let same = pieces[a].edge.map(|e| e.forward) == pieces[b].edge.map(|e| e.forward);
            let (b0, b1) = if same { (2 * b, 2 * b + 1) } else { (2 * b + 1, 2 * b) };
            uf.union(2 * a, b0);
            uf.union(2 * a + 1, b1);
        }
    }
    let mut vertex_of_root: HashMap<usize, usize> = HashMap::new();
    let mut vertices: Vec<Vertex> = Vec::new();
    let end_vertex: Vec<usize> = (0..ends.len())
        .map(|i| {
            let r = uf.find(i);
            *vertex_of_root.entry(r).or_insert_with(|| {
                vertices.push(Vertex { point: ends[r] });
                vertices.len() - 1
            })
        })
        .collect();
    for (k, p) in pieces.iter_mut().enumerate() {
        p.ends = [end_vertex[2 * k], end_vertex[2 * k + 1]];
    }
    // Clustering is transitive: a chain of points each within the tolerance of the next can span
    // more. Say so rather than hide it.
    let mut spread = vec![0.0f64; vertices.len()];
    for (i, p) in ends.iter().enumerate() {
        let v = end_vertex[i];
        spread[v] = spread[v].max((p - vertices[v].point).norm());
    }
    for (v, s) in spread.iter().enumerate() {
        if *s > tol.sew {
            let p = vertices[v].point;
            notes.push(format!(
                "vertex at ({:.6}, {:.6}, {:.6}) joins curve ends up to {s:.3e} apart, more than the sewing tolerance {:.3e} (a chain of near points)",
                p.x, p.y, p.z, tol.sew
            ));
        }
    }
    vertices
}

/// Step 4: Pieces split at the vertices that lie on their interior (within the sewing tolerance), so
/// that a long edge of one face meets the shorter edges of its neighbours. A file's shared edge
/// is not split: the file says what meets it.
fn split_at_vertices(pieces: Pieces, faces: &[RawFace], vertices: &[Vertex], tol: &Tolerances) -> Pieces {
    let Pieces { all: pieces, loops: loop_pieces } = pieces;
    let shared = shared_edges(&pieces);
    let is_shared = |p: &Piece| p.edge.is_some_and(|e| shared.contains_key(&e.key));
    let cuts_of: Vec<Vec<(f64, usize)>> = pieces
        .iter()
        .map(|p| if is_shared(p) { Vec::new() } else { interior_vertices(p, &faces[p.face].surface, vertices, tol) })
        .collect();
    let mut place = vec![(0, 0); pieces.len()];
    for (fi, f) in loop_pieces.iter().enumerate() {
        for (li, ids) in f.iter().enumerate() {
            for &pi in ids {
                place[pi] = (fi, li);
            }
        }
    }
    let mut split_pieces: Vec<Piece> = Vec::new();
    let mut new_loop_pieces: Vec<Vec<Vec<usize>>> =
        loop_pieces.iter().map(|f| f.iter().map(|_| Vec::new()).collect()).collect();
    // Pieces were created loop by loop in order, so walking them by index keeps loop order.
    for (pi, (p, cuts)) in pieces.into_iter().zip(cuts_of).enumerate() {
        let (fi, li) = place[pi];
        let surface = &faces[fi].surface;
        if cuts.is_empty() {
            new_loop_pieces[fi][li].push(split_pieces.len());
            split_pieces.push(p);
            continue;
        }
        let (t0, t1) = p.pcurve.range();
        let mut bounds = vec![(t0, p.ends[0])];
        bounds.extend(cuts.iter().copied());
        bounds.push((t1, p.ends[1]));
        // The model-space curve (same direction as the pcurve) is re-cut at the foot points of
        // the split vertices, searched forward from the previous cut so that a closed curve
        // cannot hand back its complementary arc.
        let mut prev_cut = p.curve.as_ref().map(|c| c.range().0);
        let nb = bounds.len();
        for (k, w) in bounds.windows(2).enumerate() {
            let sub = p.pcurve.restricted(w[0].0, w[1].0);
            let sub_curve = p.curve.as_ref().map(|c| {
                let (c0, c1) = c.range();
                let a = prev_cut.unwrap_or(c0);
                let b = if k + 2 == nb {
                    c1
                } else {
                    let guess = c0 + (c1 - c0) * (w[1].0 - t0) / (t1 - t0);
                    c.closest_point_near(&image(surface, &p.pcurve, w[1].0), guess, a, c1).t
                };
                prev_cut = Some(b);
                c.restricted(a, b)
            });
            let mut np = make_piece(surface, fi, sub, sub_curve, None, tol);
            np.ends = [w[0].1, w[1].1];
            new_loop_pieces[fi][li].push(split_pieces.len());
            split_pieces.push(np);
        }
    }
    Pieces { all: split_pieces, loops: new_loop_pieces }
}

/// The loops that do not close (a piece ends at a vertex other than where the next starts),
/// as (face, loop), each gap noted.
fn open_loops(pieces: &Pieces, tol: &Tolerances, notes: &mut Vec<String>) -> Vec<(usize, usize)> {
    let (loop_pieces, pieces) = (&pieces.loops, &pieces.all);
    let mut open_loops: Vec<(usize, usize)> = Vec::new();
    for (fi, f) in loop_pieces.iter().enumerate() {
        for (li, ids) in f.iter().enumerate() {
            for k in 0..ids.len() {
                let (a, b) = (&pieces[ids[k]], &pieces[ids[(k + 1) % ids.len()]]);
                if a.ends[1] != b.ends[0] {
                    let (p, q) = (a.samples[a.samples.len() - 1].1, b.samples[0].1);
                    notes.push(format!(
                        "face {}, loop {}: the loop is open between ({:.6}, {:.6}, {:.6}) and ({:.6}, {:.6}, {:.6}), a gap of {:.3e} (sewing tolerance {:.3e})",
                        fi + 1,
                        li + 1,
                        p.x,
                        p.y,
                        p.z,
                        q.x,
                        q.y,
                        q.z,
                        (p - q).norm(),
                        tol.sew
                    ));
                    open_loops.push((fi, li));
                }
            }
        }
    }
    open_loops
}

/// Edges as matched: the edges, each piece's edge, and whether each runs along its edge.
struct Matched {
    edges: Vec<Edge>,
    edge_of_piece: Vec<usize>,
    same_sense: Vec<bool>,
}

/// Step 5: Pieces matched into edges: a file's shared edges as it gives them; other pieces with the
/// same end vertices whose points lie within the matching tolerance of each other; each
/// degenerate piece an edge of its own. Lengths are the model-space curves' arc lengths.
fn match_edges(pieces: &[Piece], faces: &[RawFace], tol: &Tolerances) -> Matched {
    let match_tol = (10.0 * tol.sew).max(tol.pcurve);
    let mut edge_of_piece = vec![usize::MAX; pieces.len()];
    let mut same_sense = vec![true; pieces.len()];
    let mut edges: Vec<Edge> = Vec::new();
    // The file's shared edges as it gives them (split pieces carry no file edge).
    for members in shared_edges(pieces).values() {
        let live: Vec<usize> = members.iter().copied().filter(|&i| !pieces[i].degenerate).collect();
        let Some(&a) = live.first() else { continue };
        let pa = &pieces[a];
        let e = edges.len();
        edges.push(edge_of(pa));
        for &b in &live {
            edge_of_piece[b] = e;
            same_sense[b] = pieces[b].edge.map(|x| x.forward) == pa.edge.map(|x| x.forward);
        }
    }
    let mut groups: HashMap<(usize, usize), Vec<usize>> = HashMap::new();
    for (i, p) in pieces.iter().enumerate() {
        if !p.degenerate && edge_of_piece[i] == usize::MAX {
            groups.entry((p.ends[0].min(p.ends[1]), p.ends[0].max(p.ends[1]))).or_default().push(i);
        }
    }
    let mut group_keys: Vec<_> = groups.keys().copied().collect();
    group_keys.sort();
    let probe = |p: &Piece, frac: f64| p.samples[((p.samples.len() - 1) as f64 * frac).round() as usize].1;
    for key in group_keys {
        let members = &groups[&key];
        for (a_idx, &a) in members.iter().enumerate() {
            if edge_of_piece[a] != usize::MAX {
                continue;
            }
            let e = edges.len();
            let pa = &pieces[a];
            edges.push(edge_of(pa));
            edge_of_piece[a] = e;
            for &b in &members[a_idx + 1..] {
                if edge_of_piece[b] != usize::MAX {
                    continue;
                }
                let pb = &pieces[b];
                let sb = &faces[pb.face].surface;
                // Both ways, at five points each: one curve may cover only part of the other.
                let sa = &faces[pa.face].surface;
                let probes = [0.1, 0.25, 0.5, 0.75, 0.9];
                let coincide = probes.iter().all(|&fr| closest_on_piece(sb, pb, &probe(pa, fr)).1 <= match_tol)
                    && probes.iter().all(|&fr| closest_on_piece(sa, pa, &probe(pb, fr)).1 <= match_tol);
                if coincide {
                    edge_of_piece[b] = e;
                    same_sense[b] = if pa.ends[0] != pa.ends[1] {
                        pb.ends[0] == pa.ends[0]
                    } else {
                        // A closed edge: compare the direction at a quarter of the way.
                        (probe(pb, 0.25) - probe(pa, 0.25)).norm() < (probe(pb, 0.75) - probe(pa, 0.25)).norm()
                    };
                }
            }
        }
    }
    for (i, p) in pieces.iter().enumerate() {
        if p.degenerate {
            edge_of_piece[i] = edges.len();
            edges.push(Edge {
                curve: None,
                vertices: [VertexId(p.ends[0] as u32), VertexId(p.ends[0] as u32)],
                uses: Vec::new(),
                degenerate: true,
                length: 0.0,
            });
        }
    }

    // An edge's length is its model-space curve's arc length where it has one (the samples of
    // its image may be few: an iso-line's pcurve is one segment), else its samples' chords.
    {
        use rayon::prelude::*;
        edges.par_iter_mut().for_each(|e| {
            if let Some(c) = &e.curve {
                e.length = c.length();
            }
        });
    }
    Matched { edges, edge_of_piece, same_sense }
}

/// Step 6: The model's faces, their loops of coedges on the matched edges, and the edges' uses.
fn assemble_faces(faces: Vec<RawFace>, pieces: &Pieces, matched: Matched) -> (Vec<Face>, Vec<Edge>) {
    let Matched { mut edges, edge_of_piece, same_sense } = matched;
    let (loop_pieces, pieces) = (&pieces.loops, &pieces.all);
    let mut model_faces: Vec<Face> = Vec::new();
    for (fi, f) in faces.into_iter().enumerate() {
        let mut loops = Vec::new();
        for (li, ids) in loop_pieces[fi].iter().enumerate() {
            let mut lp = Loop::default();
            for (ci, &pi) in ids.iter().enumerate() {
                let e = edge_of_piece[pi];
                edges[e].uses.push((FaceId(fi as u32), li, ci));
                lp.coedges.push(Coedge {
                    edge: EdgeId(e as u32),
                    same_sense: same_sense[pi],
                    pcurve: pieces[pi].pcurve.clone(),
                });
            }
            loops.push(lp);
        }
        model_faces.push(Face {
            surface: f.surface,
            loops,
            sense: true,
            tag: f.tag,
            area: 0.0,
            vector_area: crate::Vector3::zeros(),
            kind: f.kind,
            origin: f.origin,
        });
    }
    (model_faces, edges)
}

/// Step 7: Shells (faces joined by edges), each closed when every edge has two uses and its loops
/// close, and oriented breadth-first so that each edge of two uses runs once each way.
fn shells_of(model_faces: &mut [Face], edges: &[Edge], open_loops: &[(usize, usize)]) -> Vec<Shell> {
    let nf = model_faces.len();
    let mut fuf = UnionFind::new(nf);
    for e in edges {
        for w in e.uses.windows(2) {
            fuf.union(w[0].0.index(), w[1].0.index());
        }
    }
    let mut shell_of_root: HashMap<usize, usize> = HashMap::new();
    let mut shells: Vec<Shell> = Vec::new();
    for fi in 0..nf {
        let r = fuf.find(fi);
        let s = *shell_of_root.entry(r).or_insert_with(|| {
            shells.push(Shell { faces: Vec::new(), closed: true, oriented: true, volume: 0.0 });
            shells.len() - 1
        });
        shells[s].faces.push(FaceId(fi as u32));
    }
    let shell_of_face: Vec<usize> = (0..nf).map(|fi| shell_of_root[&fuf.find(fi)]).collect();
    for e in edges {
        if !e.degenerate && e.uses.len() != 2 {
            if let Some(u) = e.uses.first() {
                shells[shell_of_face[u.0.index()]].closed = false;
            }
        }
    }
    for &(fi, _) in open_loops {
        shells[shell_of_face[fi]].closed = false;
    }
    // Breadth-first orientation: an edge with two uses must be traversed once each way.
    let mut assigned = vec![false; nf];
    let mut adjacency: Vec<Vec<(usize, bool, bool)>> = vec![Vec::new(); nf];
    for e in edges {
        if e.uses.len() == 2 {
            let (a, b) = (e.uses[0], e.uses[1]);
            let sa = model_faces[a.0.index()].loops[a.1].coedges[a.2].same_sense;
            let sb = model_faces[b.0.index()].loops[b.1].coedges[b.2].same_sense;
            adjacency[a.0.index()].push((b.0.index(), sa, sb));
            adjacency[b.0.index()].push((a.0.index(), sb, sa));
        }
    }
    for start in 0..nf {
        if assigned[start] {
            continue;
        }
        assigned[start] = true;
        let mut queue = std::collections::VecDeque::from([start]);
        while let Some(f) = queue.pop_front() {
            for &(g, sf, sg) in &adjacency[f] {
                // Effective direction of a use = same_sense xor (face flipped).
                let ef = sf == model_faces[f].sense;
                let want_g_sense = if ef { !sg } else { sg };
                if f == g {
                    if (sf == model_faces[f].sense) == (sg == model_faces[f].sense) {
                        shells[shell_of_face[f]].oriented = false;
                    }
                    continue;
                }
                if !assigned[g] {
                    assigned[g] = true;
                    model_faces[g].sense = want_g_sense;
                    queue.push_back(g);
                } else if model_faces[g].sense != want_g_sense {
                    shells[shell_of_face[f]].oriented = false;
                }
            }
        }
    }
    shells
}

/// Areas and enclosed volumes: one integration per face, each face's volume term about the
/// point of its shell's box nearest the coordinates' origin (the origin itself for a shell
/// around or beside it, a point on the shell's box for one far away: the terms then keep the
/// shell's size and their sum the volume's digits). A closed, oriented shell of negative
/// volume is turned out.
fn integrate_shells(model_faces: &mut [Face], shells: &mut [Shell]) {
    let mut centre = vec![Point3::origin(); model_faces.len()];
    for s in shells.iter() {
        let mut b = crate::Aabb::empty();
        for f in &s.faces {
            b = b.union(&model_faces[f.index()].surface.bbox());
        }
        for f in &s.faces {
            centre[f.index()] = Point3::from(Vector3::zeros().sup(&b.min.coords).inf(&b.max.coords));
        }
    }
    // Each face's integral alone, in parallel (the same values whatever the thread count).
    let integrals: Vec<super::integrate::FaceIntegrals> = {
        use rayon::prelude::*;
        model_faces.par_iter().zip(centre.par_iter()).map(|(f, c)| super::integrate::face_integrals(f, c)).collect()
    };
    for (f, i) in model_faces.iter_mut().zip(&integrals) {
        f.area = i.area;
        f.vector_area = i.vector_area;
    }
    for s in shells.iter_mut() {
        let v: f64 = s
            .faces
            .iter()
            .map(|f| {
                let t = integrals[f.index()].volume;
                if model_faces[f.index()].sense {
                    t
                } else {
                    -t
                }
            })
            .sum();
        if v < 0.0 && s.closed && s.oriented {
            for f in &s.faces {
                model_faces[f.index()].sense = !model_faces[f.index()].sense;
            }
        }
        s.volume = v.abs();
    }
}
