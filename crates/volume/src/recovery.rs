//! The last rung of the front's closure ladder: a closed part of the front that the front's own
//! moves could not fill, tetrahedralised by the Delaunay kernel with its faces recovered
//! (George, Hecht & Saltel's boundary regeneration; TetGen keeps a given boundary the same way).
//!
//! 1. The part's nodes (and the Steiner points so far) are tetrahedralised ([`Delaunay`], exact).
//! 2. Every edge of the part's faces, then every face, is recovered: the tetrahedra in its way —
//!    those the open edge, or the open triangle, passes through — are re-triangulated as the
//!    cone from one of its nodes over their region's boundary, as one closed [`Cavity`] of the
//!    mesh. The cone is refused, nothing changed, when a tetrahedron of it would not be
//!    positive (exact `orient3d`) or when a node, a recovered edge or a recovered face of the
//!    region would be lost; a cone whose apex does not see a face of the region's boundary takes
//!    in the tetrahedron beyond that face and is tried again.
//! 3. What is still missing gets Steiner points, and the part is tetrahedralised again from 1:
//!    an edge the caller lets be split, at its midpoint; a face it lets be split (its edges in),
//!    at its centroid — the part's faces there split with it, as [`Filling::splits`] lists;
//!    any other face, a point in the region over it — the highest over its centroid whose
//!    tetrahedron on the face is clear of every other face of the part (exact tests). After the
//!    last round, a region star-shaped from one point (Schönhardt's prism, which no
//!    tetrahedralisation of its own nodes fills) is the cone from the deepest point of its
//!    kernel.
//! 4. The tetrahedra inside are those reached from the faces' inner sides without crossing a
//!    face of the part; reaching the enclosing tetrahedron's nodes means the part leaks, and
//!    nothing is returned.
//!
//! Every new tetrahedron is positive on the exact sign and the part's faces are faces of the
//! result, so the filling joins the mesh outside as any other open cavity does.

use std::collections::{HashMap, HashSet, VecDeque};

use crate::cavity::Cavity;
use crate::delaunay::Delaunay;
use crate::predicates::{orient_sign, segment_meets_triangle, tet_holds, EDGES, P};
use crate::tetmesh::{face, reversed, Tet, TetMesh};
use crate::vector::{cross, dist, dot, sub};

/// The limits of the recovery (one tuning struct).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RecoveryOptions {
    /// Rounds of Steiner points; each round tetrahedralises the part again.
    pub steiner_rounds: usize,
    /// A cone that its apex cannot see whole takes in more tetrahedra at most this many times.
    pub growth: usize,
}

impl Default for RecoveryOptions {
    fn default() -> RecoveryOptions {
        RecoveryOptions { steiner_rounds: 16, growth: 48 }
    }
}

/// A closed part of the front, filled.
#[derive(Clone, Debug, PartialEq)]
pub struct Filling {
    /// The Steiner points, numbered after the given points in this order.
    pub steiner: Vec<P>,
    /// The tetrahedra (positive) on the given points and the Steiner points.
    pub tets: Vec<[u32; 4]>,
    /// The edges and faces of the part split by Steiner points, in the order made: the
    /// filling's boundary is the part's faces split so.
    pub splits: Vec<Split>,
}

/// Why a part could not be filled (nothing is returned).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum RecoveryError {
    /// Faces are still missing after every round of Steiner points.
    #[error("{missing} of the part's {faces} faces could not be recovered")]
    Unrecovered {
        /// Faces missing.
        missing: usize,
        /// Faces of the part.
        faces: usize,
    },
    /// Node k of the part (its nodes in order, then the Steiner points) coincides with an
    /// earlier one.
    #[error("two nodes of the part coincide")]
    Coincident(usize),
    /// The faces do not bound a region: the inside reaches the enclosing tetrahedron.
    #[error("the part's faces do not enclose a region")]
    Leaks,
}

/// Fill the region that `faces` (on `points`, each turned into the region) bound — a closed
/// surface, which may touch itself at nodes and edges. `may_split` says of an edge or a face of
/// the part (its nodes) whether a Steiner point may be put on it: the filling's boundary is then
/// the faces with those splits made ([`Filling::splits`]), and the caller makes the same splits
/// on the other side.
pub fn fill(
    points: &[P],
    faces: &[[u32; 3]],
    may_split: &dyn Fn(&[u32]) -> bool,
    opts: &RecoveryOptions,
) -> Result<Filling, RecoveryError> {
    let mut w = Work::new(points, faces);
    let mut round = 0;
    loop {
        let mut r = match Recovery::new(&w.nodes, &w.part) {
            Ok(r) => r,
            Err(RecoveryError::Coincident(k)) if w.is_free(k) => {
                // A free Steiner point where a node is already: left out.
                w.drop_node(k);
                continue;
            }
            Err(e) => return Err(e),
        };
        let missing = r.recover(opts.growth);
        if missing.is_empty() {
            return Ok(w.filling(r.inside()?));
        }
        if round == opts.steiner_rounds || !w.add_steiner(&r, &missing, may_split, round) {
            let unrecovered = RecoveryError::Unrecovered { missing: missing.len(), faces: w.part.len() };
            return star(points, faces).ok_or(unrecovered);
        }
        round += 1;
    }
}

/// A part under way: its nodes in local numbers (the enclosing tetrahedron's four, then the
/// part's, then the Steiner points), its faces as split so far, and the splits.
struct Work<'a> {
    /// The caller's points.
    points: &'a [P],
    /// The part's nodes' numbers among them, in local order.
    ids: Vec<u32>,
    /// The places of local nodes 4, 5, ….
    nodes: Vec<P>,
    part: Vec<[u32; 3]>,
    splits: Vec<Split>,
}

impl<'a> Work<'a> {
    fn new(points: &'a [P], faces: &[[u32; 3]]) -> Work<'a> {
        let mut ids: Vec<u32> = faces.iter().flatten().copied().collect();
        ids.sort_unstable();
        ids.dedup();
        let local: HashMap<u32, u32> = ids.iter().enumerate().map(|(k, &g)| (g, 4 + k as u32)).collect();
        let part = faces.iter().map(|f| f.map(|v| local[&v])).collect();
        let nodes = ids.iter().map(|&g| points[g as usize]).collect();
        Work { points, ids, nodes, part, splits: Vec::new() }
    }

    /// Local node v's number among the caller's points, the Steiner points after them.
    fn global(&self, v: u32) -> u32 {
        let k = (v - 4) as usize;
        if k < self.ids.len() {
            self.ids[k]
        } else {
            (self.points.len() + k - self.ids.len()) as u32
        }
    }

    /// Node k (of `nodes`) is a Steiner point on no split: it may be left out.
    fn is_free(&self, k: usize) -> bool {
        k >= self.ids.len() && !self.splits.iter().any(|s| s.node() == 4 + k as u32)
    }

    /// Leave out free node k: the numbers after it move down by one.
    fn drop_node(&mut self, k: usize) {
        let gone = 4 + k as u32;
        self.nodes.remove(k);
        let down = |v: u32| if v > gone { v - 1 } else { v };
        for f in &mut self.part {
            *f = f.map(down);
        }
        for s in &mut self.splits {
            *s = s.map(down);
        }
    }

    /// Steiner points for what `r` is missing: each missing edge that may be split, at its
    /// midpoint; each missing face that may be split (its edges in), at its centroid; over
    /// every other missing face not split this round, a point inside the part. False when no
    /// point was added.
    fn add_steiner(
        &mut self,
        r: &Recovery,
        missing: &[usize],
        may_split: &dyn Fn(&[u32]) -> bool,
        round: usize,
    ) -> bool {
        let before = self.nodes.len();
        let global = |w: &Work, x: &[u32]| x.iter().map(|&v| w.global(v)).collect::<Vec<u32>>();
        let at = |v: u32| r.mesh.points[v as usize];
        let mut split_now = Vec::new();
        for (a, b) in r.edges.iter().copied().filter(|&e| !r.has_edge(e)) {
            if may_split(&global(self, &[a, b])) {
                split_now.push(pair(a, b));
                let s = 4 + self.nodes.len() as u32;
                self.nodes.push([0, 1, 2].map(|k| 0.5 * (at(a)[k] + at(b)[k])));
                self.part = split_edge(&self.part, a, b, s);
                self.splits.push(Split::Edge { ends: [a, b], node: s });
            }
        }
        let mut free = Vec::new();
        for &k in missing {
            let f = r.faces[k];
            let edges = [0, 1, 2].map(|j| pair(f[j], f[(j + 1) % 3]));
            if edges.iter().any(|e| split_now.contains(e)) {
                continue;
            }
            if edges.iter().all(|&e| r.has_edge(e)) && may_split(&global(self, &f)) {
                let s = 4 + self.nodes.len() as u32;
                self.nodes.push([0, 1, 2].map(|j| f.iter().map(|&v| at(v)[j]).sum::<f64>() / 3.0));
                self.part.retain(|&g| g != f);
                self.part.extend([[f[0], f[1], s], [f[1], f[2], s], [f[2], f[0], s]]);
                self.splits.push(Split::Face { nodes: f, node: s });
            } else {
                free.extend(r.steiner_over(f, round));
            }
        }
        self.nodes.extend(free);
        self.nodes.len() > before
    }

    /// The filling of tetrahedra `tets` (local numbers).
    fn filling(&self, tets: Vec<[u32; 4]>) -> Filling {
        Filling {
            steiner: self.nodes[self.ids.len()..].to_vec(),
            tets: tets.into_iter().map(|t| t.map(|v| self.global(v))).collect(),
            splits: self.splits.iter().map(|s| s.map(|v| self.global(v))).collect(),
        }
    }
}

/// A Steiner point put on an edge or a face of the part: the faces holding it are split there.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Split {
    /// Edge ab split at `node`: each face [a, b, c] (in some turn) becomes [a, node, c] and
    /// [node, b, c].
    Edge {
        /// The edge's nodes.
        ends: [u32; 2],
        /// The Steiner point.
        node: u32,
    },
    /// Face abc split at `node`: it becomes [a, b, node], [b, c, node] and [c, a, node].
    Face {
        /// The face's nodes, turned as in the part.
        nodes: [u32; 3],
        /// The Steiner point.
        node: u32,
    },
}

impl Split {
    /// The Steiner point.
    pub fn node(&self) -> u32 {
        match *self {
            Split::Edge { node, .. } | Split::Face { node, .. } => node,
        }
    }

    /// The split edge's or face's nodes.
    pub fn carrier(&self) -> &[u32] {
        match self {
            Split::Edge { ends, .. } => ends,
            Split::Face { nodes, .. } => nodes,
        }
    }

    /// Tetrahedron x holds the split edge or face.
    pub fn touches(&self, x: &[u32; 4]) -> bool {
        self.carrier().iter().all(|v| x.contains(v))
    }

    /// What replaces tetrahedron x, which holds the split edge or face: its faces that do not
    /// hold it, each joined to the Steiner point.
    pub fn cone(&self, x: [u32; 4]) -> impl Iterator<Item = [u32; 4]> + '_ {
        let s = self.node();
        (0..4)
            .map(move |i| face(x, i))
            .filter(|g| !self.carrier().iter().all(|v| g.contains(v)))
            .map(move |g| [g[0], g[1], g[2], s])
    }

    fn map(&self, f: impl Fn(u32) -> u32) -> Split {
        match *self {
            Split::Edge { ends, node } => Split::Edge { ends: ends.map(&f), node: f(node) },
            Split::Face { nodes, node } => Split::Face { nodes: nodes.map(&f), node: f(node) },
        }
    }
}

/// `faces` with edge ab split at s.
pub fn split_edge(faces: &[[u32; 3]], a: u32, b: u32, s: u32) -> Vec<[u32; 3]> {
    let mut out = Vec::with_capacity(faces.len() + 2);
    for &f in faces {
        let k = (0..3).find(|&k| pair(f[k], f[(k + 1) % 3]) == pair(a, b));
        match k {
            Some(k) => {
                let (u, v, w) = (f[k], f[(k + 1) % 3], f[(k + 2) % 3]);
                out.extend([[u, s, w], [s, v, w]]);
            }
            None => out.push(f),
        }
    }
    out
}

/// The point deepest inside the faces' positive half-spaces — the Chebyshev centre of the
/// region's kernel, max over x of min over faces of the signed distance — by projected
/// subgradient ascent from `start` (steps shrinking as 1/√k from half the mean edge). Only a
/// proposal: the caller checks the tetrahedra it makes exactly.
pub fn kernel_point(points: &[P], faces: &[[u32; 3]], start: P) -> P {
    let planes: Vec<(P, P)> = faces
        .iter()
        .map(|f| {
            let [a, b, c] = f.map(|v| points[v as usize]);
            let n = cross(&sub(&b, &a), &sub(&c, &a));
            let len = dot(&n, &n).sqrt().max(f64::MIN_POSITIVE);
            (a, n.map(|x| x / len))
        })
        .collect();
    let edge = faces
        .iter()
        .map(|f| {
            let [a, b, c] = f.map(|v| points[v as usize]);
            (dist(&a, &b) + dist(&b, &c) + dist(&c, &a)) / 3.0
        })
        .sum::<f64>()
        / faces.len() as f64;
    let depth = |x: &P| {
        planes.iter().enumerate().map(|(i, (p, n))| (dot(n, &sub(x, p)), i)).fold((f64::INFINITY, 0), |m, d| {
            if d.0 < m.0 {
                d
            } else {
                m
            }
        })
    };
    let (mut x, mut best) = (start, (depth(&start).0, start));
    for k in 1..=400 {
        let (d, i) = depth(&x);
        if d > best.0 {
            best = (d, x);
        }
        let step = 0.5 * edge / (k as f64).sqrt();
        let n = planes[i].1;
        x = [0, 1, 2].map(|j| x[j] + step * n[j]);
    }
    best.1
}

/// The cone from one Steiner point over every face, when the region is star-shaped from the
/// deepest point of its kernel ([`kernel_point`]): every face sees it on its positive side
/// (exact), so the cone covers the region once.
fn star(points: &[P], faces: &[[u32; 3]]) -> Option<Filling> {
    let nodes: Vec<u32> = faces.iter().flatten().copied().collect();
    let mean = [0, 1, 2].map(|k| nodes.iter().map(|&v| points[v as usize][k]).sum::<f64>() / nodes.len() as f64);
    let x = kernel_point(points, faces, mean);
    let sees = |f: &[u32; 3]| {
        let [a, b, c] = f.map(|v| &points[v as usize]);
        orient_sign(a, b, c, &x) > 0
    };
    if !faces.iter().all(sees) {
        return None;
    }
    let s = points.len() as u32;
    Some(Filling { steiner: vec![x], tets: faces.iter().map(|f| [f[0], f[1], f[2], s]).collect(), splits: Vec::new() })
}

/// A Delaunay tetrahedralisation of a part's nodes being made to hold the part's faces.
struct Recovery {
    mesh: TetMesh,
    /// The part's faces (local numbers, turned into the region).
    faces: Vec<[u32; 3]>,
    /// Their edges, each as (least, greatest), sorted.
    edges: Vec<(u32, u32)>,
    /// Their node sets, sorted.
    keys: HashSet<[u32; 3]>,
}

fn sorted3(mut f: [u32; 3]) -> [u32; 3] {
    f.sort_unstable();
    f
}

fn pair(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}

impl Recovery {
    /// The Delaunay tetrahedralisation of `nodes` (local numbers from 4).
    fn new(nodes: &[P], faces: &[[u32; 3]]) -> Result<Recovery, RecoveryError> {
        let (lo, hi) = nodes.iter().fold(([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]), |(lo, hi), p| {
            ([0, 1, 2].map(|k| lo[k].min(p[k])), [0, 1, 2].map(|k| hi[k].max(p[k])))
        });
        let mut dt = Delaunay::new(lo, hi);
        for (k, p) in nodes.iter().enumerate() {
            if dt.insert(*p) != Some(4 + k as u32) {
                return Err(RecoveryError::Coincident(k));
            }
        }
        let tets: Vec<[u32; 4]> = dt.live().filter_map(|t| dt.tet(t)).collect();
        let mesh = TetMesh::new(dt.points().to_vec(), &tets);
        let mut edges: Vec<(u32, u32)> =
            faces.iter().flat_map(|f| [pair(f[0], f[1]), pair(f[1], f[2]), pair(f[2], f[0])]).collect();
        edges.sort_unstable();
        edges.dedup();
        let keys = faces.iter().map(|&f| sorted3(f)).collect();
        Ok(Recovery { mesh, faces: faces.to_vec(), edges, keys })
    }

    fn has_edge(&self, (a, b): (u32, u32)) -> bool {
        self.mesh.ball(a).iter().any(|&t| self.mesh.nodes(t).contains(&b))
    }

    fn has_face(&self, f: [u32; 3]) -> bool {
        self.mesh.holder(f).is_some() || self.mesh.holder(reversed(f)).is_some()
    }

    /// Recover the edges, then the faces, pass after pass while one more is recovered: the
    /// faces still missing (indices into the part's faces).
    fn recover(&mut self, growth: usize) -> Vec<usize> {
        loop {
            let missing: Vec<(u32, u32)> = self.edges.iter().copied().filter(|&e| !self.has_edge(e)).collect();
            let before = missing.len();
            let mut recovered = 0;
            for (a, b) in missing {
                if self.has_edge((a, b)) || self.recover_edge(a, b, growth) {
                    recovered += 1;
                }
            }
            if recovered == 0 || recovered == before {
                break;
            }
        }
        loop {
            let missing: Vec<usize> = (0..self.faces.len()).filter(|&k| !self.has_face(self.faces[k])).collect();
            let mut recovered = 0;
            for &k in &missing {
                let f = self.faces[k];
                let edges_in = [pair(f[0], f[1]), pair(f[1], f[2]), pair(f[2], f[0])].iter().all(|&e| self.has_edge(e));
                if edges_in && (self.has_face(f) || self.recover_face(f, growth)) {
                    recovered += 1;
                }
            }
            if recovered == 0 || recovered == missing.len() {
                break;
            }
        }
        (0..self.faces.len()).filter(|&k| !self.has_face(self.faces[k])).collect()
    }

    /// Make ab an edge: the cone from a, or from b, over the tetrahedra the open segment ab
    /// passes through.
    fn recover_edge(&mut self, a: u32, b: u32, growth: usize) -> bool {
        let p = &self.mesh.points;
        let (pa, pb) = (p[a as usize], p[b as usize]);
        let in_way = |m: &TetMesh, t: Tet| {
            let x = m.nodes(t);
            (0..4).any(|i| {
                let f = face(x, i);
                segment_meets_triangle([&pa, &pb], [a, b], f.map(|v| &m.points[v as usize]), f)
            })
        };
        let seeds: Vec<Tet> = self.mesh.ball(a).to_vec();
        let way = self.reach(&seeds, in_way);
        self.cone_until(way, &[a, b], growth, |r| r.has_edge((a, b)))
    }

    /// Make face abc (whose edges are in) a face: the cone from one of its nodes over the
    /// tetrahedra the open triangle passes through (those with an edge that meets it).
    fn recover_face(&mut self, f: [u32; 3], growth: usize) -> bool {
        let tri = f.map(|v| self.mesh.points[v as usize]);
        let in_way = |m: &TetMesh, t: Tet| {
            let x = m.nodes(t);
            EDGES.iter().any(|&(i, j)| {
                let (u, v) = (x[i], x[j]);
                segment_meets_triangle(
                    [&m.points[u as usize], &m.points[v as usize]],
                    [u, v],
                    [&tri[0], &tri[1], &tri[2]],
                    f,
                )
            })
        };
        let seeds: Vec<Tet> = (0..3).flat_map(|k| self.mesh.around(f[k], f[(k + 1) % 3])).collect();
        let way = self.reach(&seeds, in_way);
        let want = f;
        self.cone_until(way, &f, growth, |r| r.has_face(want))
    }

    /// The tetrahedra among `seeds` for which `keep` holds, and those reached from them across
    /// faces for which it holds, in the order reached.
    fn reach(&self, seeds: &[Tet], keep: impl Fn(&TetMesh, Tet) -> bool) -> Vec<Tet> {
        let mut seen: HashSet<Tet> = HashSet::new();
        let mut out = Vec::new();
        let mut queue: VecDeque<Tet> = VecDeque::new();
        for &t in seeds {
            if seen.insert(t) && keep(&self.mesh, t) {
                queue.push_back(t);
            }
        }
        while let Some(t) = queue.pop_front() {
            out.push(t);
            for n in self.mesh.neighbours(t).into_iter().flatten() {
                if seen.insert(n) && keep(&self.mesh, n) {
                    queue.push_back(n);
                }
            }
        }
        out
    }

    /// Re-triangulate the region of `region` as a cone from one of `apexes` until `done` holds:
    /// each failed round takes in the tetrahedra beyond the faces the best apex did not see.
    fn cone_until(
        &mut self,
        mut region: Vec<Tet>,
        apexes: &[u32],
        growth: usize,
        done: impl Fn(&Recovery) -> bool,
    ) -> bool {
        if region.is_empty() {
            return false;
        }
        for _ in 0..=growth {
            let mut best: Option<Vec<Tet>> = None;
            for &v in apexes {
                match self.cone(&region, v) {
                    Ok(()) if done(self) => return true,
                    Ok(()) => return false,
                    Err(more) if !more.is_empty() && best.as_ref().is_none_or(|b| more.len() < b.len()) => {
                        best = Some(more)
                    }
                    Err(_) => {}
                }
            }
            let Some(more) = best else { return false };
            region.extend(more);
            region.sort_unstable();
            region.dedup();
        }
        false
    }

    /// The cone from node v over the boundary faces of `region`'s region that do not hold v,
    /// committed as one closed cavity when it keeps every node, recovered edge and recovered
    /// face of the region. Refused, nothing changed: the tetrahedra beyond the faces v does not
    /// see (empty when v sees them all but the cone was refused).
    fn cone(&mut self, region: &[Tet], v: u32) -> Result<(), Vec<Tet>> {
        let inside: HashSet<Tet> = region.iter().copied().collect();
        let p = &self.mesh.points;
        let mut new = Vec::new();
        let mut unseen = Vec::new();
        for &t in region {
            let x = self.mesh.nodes(t);
            for (i, n) in self.mesh.neighbours(t).into_iter().enumerate() {
                if n.is_some_and(|n| inside.contains(&n)) {
                    continue;
                }
                let f = face(x, i);
                if f.contains(&v) {
                    continue;
                }
                let q = f.map(|u| &p[u as usize]);
                if orient_sign(q[0], q[1], q[2], &p[v as usize]) > 0 {
                    new.push([f[0], f[1], f[2], v]);
                } else if let Some(n) = n.filter(|_| !self.keys.contains(&sorted3(f))) {
                    unseen.push(n);
                } else {
                    // A part's face (or the hull) that v does not see: no growth gets past it.
                    return Err(Vec::new());
                }
            }
        }
        if !unseen.is_empty() {
            return Err(unseen);
        }
        if !self.keeps(region, &new) {
            return Err(Vec::new());
        }
        match self.mesh.commit(&Cavity::closed(region.to_vec(), new)) {
            Ok(_) => Ok(()),
            Err(_) => Err(Vec::new()),
        }
    }

    /// The new tetrahedra keep every node, part edge and part face of the old ones.
    fn keeps(&self, old: &[Tet], new: &[[u32; 4]]) -> bool {
        let mut nodes: HashSet<u32> = HashSet::new();
        let mut edges: HashSet<(u32, u32)> = HashSet::new();
        let mut faces: HashSet<[u32; 3]> = HashSet::new();
        for x in new {
            nodes.extend(x);
            edges.extend(EDGES.iter().map(|&(i, j)| pair(x[i], x[j])));
            faces.extend((0..4).map(|i| sorted3(face(*x, i))));
        }
        old.iter().all(|&t| {
            let x = self.mesh.nodes(t);
            x.iter().all(|u| nodes.contains(u))
                && EDGES
                    .iter()
                    .map(|&(i, j)| pair(x[i], x[j]))
                    .all(|e| self.edges.binary_search(&e).is_err() || edges.contains(&e))
                && (0..4).map(|i| sorted3(face(x, i))).all(|k| !self.keys.contains(&k) || faces.contains(&k))
        })
    }

    /// A Steiner point over face f (turned into the region), for round `round` (from 0): over
    /// its centroid, at the regular tetrahedron's height halved `round` times, or lower by
    /// further halvings — the first whose tetrahedron on f is clear of every other face of the
    /// part.
    fn steiner_over(&self, f: [u32; 3], round: usize) -> Option<P> {
        let p = &self.mesh.points;
        let [a, b, c] = f.map(|v| p[v as usize]);
        let n = cross(&sub(&b, &a), &sub(&c, &a));
        let len = dot(&n, &n).sqrt();
        if !(len > 0.0) {
            return None;
        }
        let edge = (dist(&a, &b) + dist(&b, &c) + dist(&c, &a)) / 3.0;
        let g = [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0);
        let mut h = (2.0f64 / 3.0).sqrt() * edge * 0.5f64.powi(round.min(60) as i32);
        for _ in 0..24 {
            let x = [0, 1, 2].map(|k| g[k] + h * n[k] / len);
            if orient_sign(&a, &b, &c, &x) > 0 && self.clear(f, &x) {
                return Some(x);
            }
            h *= 0.5;
        }
        None
    }

    /// The tetrahedron of face f and point x meets no other face of the part but in f's nodes
    /// and edges, and holds no node of the part.
    fn clear(&self, f: [u32; 3], x: &P) -> bool {
        let p = &self.mesh.points;
        const NEW: u32 = u32::MAX;
        let tet = [f[0], f[1], f[2], NEW];
        let at = |v: u32| if v == NEW { x } else { &p[v as usize] };
        let tet_faces = [[f[0], f[1], f[2]], [f[0], f[1], NEW], [f[1], f[2], NEW], [f[2], f[0], NEW]];
        self.faces.iter().filter(|&&g| sorted3(g) != sorted3(f)).all(|&g| {
            let tri = g.map(|v| &p[v as usize]);
            let new_edges_clear = f.iter().all(|&u| !segment_meets_triangle([&p[u as usize], x], [u, NEW], tri, g));
            let edges_clear = (0..3).all(|k| {
                let (u, w) = (g[k], g[(k + 1) % 3]);
                tet_faces
                    .iter()
                    .all(|&t| !segment_meets_triangle([&p[u as usize], &p[w as usize]], [u, w], t.map(at), t))
            });
            let no_node = g
                .iter()
                .filter(|u| !tet.contains(u))
                .all(|&u| !tet_holds([at(tet[0]), at(tet[1]), at(tet[2]), x], &p[u as usize]));
            new_edges_clear && edges_clear && no_node
        })
    }

    /// The tetrahedra inside: those on the faces' inner sides and those reached from them
    /// across faces that are not the part's.
    fn inside(&self) -> Result<Vec<[u32; 4]>, RecoveryError> {
        let mut seeds = Vec::new();
        for &f in &self.faces {
            match self.mesh.holder(f) {
                Some((t, _)) => seeds.push(t),
                None => return Err(RecoveryError::Leaks),
            }
        }
        seeds.sort_unstable();
        seeds.dedup();
        let mut seen: HashSet<Tet> = seeds.iter().copied().collect();
        let mut queue: VecDeque<Tet> = seeds.into_iter().collect();
        let mut out = Vec::new();
        while let Some(t) = queue.pop_front() {
            let x = self.mesh.nodes(t);
            if x.iter().any(|v| Delaunay::SUPER.contains(v)) {
                return Err(RecoveryError::Leaks);
            }
            out.push(t);
            for (i, n) in self.mesh.neighbours(t).into_iter().enumerate() {
                let Some(n) = n else { return Err(RecoveryError::Leaks) };
                if !self.keys.contains(&sorted3(face(x, i))) && seen.insert(n) {
                    queue.push_back(n);
                }
            }
        }
        out.sort_unstable();
        Ok(out.into_iter().map(|t| self.mesh.nodes(t)).collect())
    }
}
