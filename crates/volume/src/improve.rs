//! Quality improvement of a tetrahedral grid, after the front (Freitag & Ollivier-Gooch 1997;
//! Shewchuk 2002; Klingner & Shewchuk 2007): local reconnection — 2-3 face swaps and edge
//! removal (the m tetrahedra around an interior edge replaced by the 2(m − 2) of the best
//! triangulation of its ring, found by dynamic programming) — and smoothing of interior nodes,
//! in passes over the poor tetrahedra only; under a flat tetrahedron whose nodes are all on the
//! boundary (none can move), an interior edge is split at a new node.
//!
//! The objective is the least sine of a tetrahedron's six dihedral angles (0 for a sliver or a
//! needle, sin 70.53° ≈ 0.943 for the regular one; negative when inverted): it sees both too
//! small and too large dihedral angles, which is what solvers feel. A change is taken only when
//! it raises the worst value of the tetrahedra it touches. Boundary nodes never move and
//! boundary faces are never swapped, so the boundary stays exactly the surface grid — except
//! in [`adapt_boundary`], for a boundary made at a lower ratio than the field's, where short
//! boundary edges inside a model face collapse too ([`crate::boundary`]). Every
//! tetrahedron a change makes is positive by the exact sign of `orient3d` (settled in floats
//! where the sign is sure: `predicates::positive`).
//!
//! On a stretched field the objective is measured after the metric map (the mean of the four
//! nodes' tensors, [`quality_in`]), and the grid is first adapted to the metric: edges shorter
//! than 1/√2 are collapsed (a free node merged into its neighbour, or both into the middle;
//! only under the link condition, so the grid stays a manifold) and edges longer than 1.5 split,
//! in rounds with the shape improvement between them (after MMG3D's local remeshing, Dobrzynski
//! & Frey 2008). The front grades its cells from the surface's, so without this it makes a
//! stretched field's cells far too short along the stretching (docs/volume.md).

use sizing::SizingField;

use crate::boundary::Boundary;
use crate::cavity::Seal;
use crate::metric::Tensor;
use crate::predicates::{positive, positive_volume6, EDGES, P};
use crate::tetmesh::{Tet, TetMesh};
use crate::vector::{cross, dot, sub};

/// Largest ring of an edge that edge removal handles (the size of its tables; a larger
/// [`ImproveOptions::max_ring`] is held to it).
const MAX_RING: usize = 7;

/// The improvement's thresholds (one tuning struct, after nasa/refine's): the defaults are the
/// values every test, example and benchmark of this repository runs with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImproveOptions {
    /// Tetrahedra with a least dihedral sine below this are worked on. Default sin 35°.
    pub poor: f64,
    /// Passes of reconnection + smoothing. Default 6.
    pub passes: usize,
    /// Largest ring of an edge that edge removal handles (at most 7). Default 7.
    pub max_ring: usize,
    /// Nodes whose worst tetrahedron stays below this after the tries get the compass search
    /// too (it moves nodes for shape alone, so it is kept to the few that need it); tetrahedra
    /// of fixed nodes below it get an interior edge split. Default sin 20°.
    pub bad: f64,
    /// The compass search's first step, × the mean edge around the node. Default 0.1.
    pub compass_step: f64,
    /// The compass search's rounds (the step halves each). Default 10.
    pub compass_rounds: usize,
    /// A change must raise the worst quality by at least this. Default 1e-6.
    pub gain: f64,
    /// Stretched fields: edges shorter than this in the metric are collapsed (the unit range's
    /// lower end). Default 1/√2.
    pub short: f64,
    /// ... unless a new edge would be longer than this in the metric (a little past the unit
    /// range's upper end, √2: held to √2 it refused 301 819 collapses on Fig. 10 against 41 213
    /// at 2; the splits at `split` mend the overshoot, and at 1.6 there is less of it to mend:
    /// 0.8–3 points more unit edges than at 2 on every stretched example, docs/volume.md).
    /// Default 1.6.
    pub long: f64,
    /// ... or a new tetrahedron's metric quality would fall below both the old worst and this.
    /// Default sin 20°.
    pub collapse_floor: f64,
    /// Edges longer than this in the metric are split. Default 1.5.
    pub split: f64,
    /// A merge along the boundary may not make an edge longer than this in the metric (the unit
    /// range's upper end: boundary edges are not split). Default √2.
    pub boundary_long: f64,
    /// Rounds of adaptation and shape improvement on stretched fields (each round's smoothing
    /// makes room for more collapses: the short edges fall from 30 % to 8 % over three on
    /// Fig. 10). Default 3.
    pub adapt_rounds: usize,
    /// Passes of collapses over the short edges (with splits of the long ones) in one round.
    /// Default 6.
    pub collapse_passes: usize,
    /// Rounds of [`raise_to`] over the tetrahedra still below the user's bound. Default 4.
    pub raise_rounds: usize,
    /// Grids of at least this many tetrahedra are improved in halves
    /// ([`improve_decomposed`]). Default 65 536.
    pub decompose_tets: usize,
}

impl Default for ImproveOptions {
    fn default() -> ImproveOptions {
        ImproveOptions {
            poor: 0.5736,
            passes: 6,
            max_ring: MAX_RING,
            bad: 0.342,
            compass_step: 0.1,
            compass_rounds: 10,
            gain: 1e-6,
            short: std::f64::consts::FRAC_1_SQRT_2,
            long: 1.6,
            collapse_floor: 0.342,
            split: 1.5,
            boundary_long: std::f64::consts::SQRT_2,
            adapt_rounds: 3,
            collapse_passes: 6,
            raise_rounds: 4,
            decompose_tets: 65_536,
        }
    }
}

/// What the improvement did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ImproveStats {
    /// 2-3 face swaps.
    pub face_swaps: usize,
    /// Edges removed (3-2, 4-4, 5-6, …).
    pub edge_removals: usize,
    /// Node moves.
    pub moves: usize,
    /// Interior edges split at a new node: under tetrahedra with every node on the boundary, and
    /// on stretched fields where they are long in the metric.
    pub edge_splits: usize,
    /// Edges collapsed because they were short in a stretched metric (a free node merged into
    /// its neighbour, or both moved to the middle).
    pub edge_collapses: usize,
    /// Of those, boundary edges: a boundary node merged into a neighbour on its face, or along
    /// its model edge ([`adapt_boundary`]).
    pub boundary_collapses: usize,
    /// Of the node moves, boundary nodes slid in their face's plane ([`adapt_boundary`]).
    pub boundary_moves: usize,
}

impl std::ops::AddAssign for ImproveStats {
    fn add_assign(&mut self, o: ImproveStats) {
        self.face_swaps += o.face_swaps;
        self.edge_removals += o.edge_removals;
        self.moves += o.moves;
        self.edge_splits += o.edge_splits;
        self.edge_collapses += o.edge_collapses;
        self.boundary_collapses += o.boundary_collapses;
        self.boundary_moves += o.boundary_moves;
    }
}

/// The least sine of the dihedral angles of (a, b, c, d): sin θ at edge ij = 3V·l_ij / (2 A A'),
/// A and A' the areas of the two faces that meet at the edge. Negative when not positive
/// (the exact sign decides).
pub fn quality(a: &P, b: &P, c: &P, d: &P) -> f64 {
    let Some(v6) = positive_volume6(a, b, c, d) else { return -1.0 }; // 6V
    let (ab, ac, ad) = (sub(b, a), sub(c, a), sub(d, a));
    let (bc, bd, cd) = (sub(c, b), sub(d, b), sub(d, c));
    // Squares throughout, one root at the end: f² = |2A|², l² = |e|².
    let area2_sq = |u: &P, w: &P| {
        let n = cross(u, w);
        dot(&n, &n)
    };
    let (fa, fb, fc, fd) = (area2_sq(&bc, &bd), area2_sq(&ac, &ad), area2_sq(&ab, &ad), area2_sq(&ab, &ac));
    // Edge ij lies on the two faces not opposite i or j: e.g. ab on the faces opposite c and d.
    // With f = 2A: sin θ = 3V l / (2 A A') = (v6/2) l / (2 (f/2)(f'/2)) = v6 · l / (f f').
    // One division: l_ab² / (f_c f_d) = l_ab² f_a f_b / Π with Π = f_a f_b f_c f_d (Π ~ h¹⁶:
    // no underflow above h ~ 1e-19).
    let s = [
        dot(&ab, &ab) * (fa * fb),
        dot(&ac, &ac) * (fa * fc),
        dot(&ad, &ad) * (fa * fd),
        dot(&bc, &bc) * (fb * fc),
        dot(&bd, &bd) * (fb * fd),
        dot(&cd, &cd) * (fc * fd),
    ];
    let all = (fa * fb) * (fc * fd);
    if !(all > 0.0) {
        return 0.0; // a face's area lost to rounding: flat as far as floats can tell
    }
    let least = s.iter().copied().fold(f64::INFINITY, f64::min);
    v6 * (least / all).sqrt()
}

/// [`quality`] after the metric map T of `m` (M = TᵀT): edges measured by eᵀMe, the faces'
/// doubled areas by nᵀ adj(M) n ([`Tensor::adjugate`]), the volume scaled by √det M — the
/// dihedral angles the tetrahedron has where the metric is Euclidean. With M = I it is
/// [`quality`].
pub fn quality_in(a: &P, b: &P, c: &P, d: &P, m: &Tensor) -> f64 {
    let Some(v6) = positive_volume6(a, b, c, d) else { return -1.0 };
    let v6 = v6 * m.det().sqrt();
    let adj = m.adjugate();
    let (ab, ac, ad) = (sub(b, a), sub(c, a), sub(d, a));
    let (bc, bd, cd) = (sub(c, b), sub(d, b), sub(d, c));
    let f2 = |u: &P, w: &P| adj.quad(&cross(u, w));
    let (fa, fb, fc, fd) = (f2(&bc, &bd), f2(&ac, &ad), f2(&ab, &ad), f2(&ab, &ac));
    let s = [
        m.quad(&ab) / (fc * fd),
        m.quad(&ac) / (fb * fd),
        m.quad(&ad) / (fb * fc),
        m.quad(&bc) / (fa * fd),
        m.quad(&bd) / (fa * fc),
        m.quad(&cd) / (fa * fb),
    ];
    v6 * s.iter().copied().fold(f64::INFINITY, f64::min).sqrt()
}

struct Grid<'a> {
    mesh: TetMesh,
    fixed: Vec<bool>,
    stats: ImproveStats,
    /// The metric at each node on a stretched field (empty when isotropic: shape is then
    /// measured in model space, where it is the same up to scale).
    metric: Vec<Tensor>,
    field: &'a SizingField,
    /// Each slot's quality as last computed, NaN where a change may have altered it
    /// (a new tetrahedron, a moved node's): the passes' scans over the whole grid read these
    /// ([`Grid::refresh`]) instead of computing every tetrahedron again.
    qual: Vec<f64>,
    /// Split an interior edge under a flat tetrahedron whose nodes are all fixed (off in a half
    /// of [`improve_decomposed`], where the nodes shared with the other half are fixed only
    /// until the closing pass).
    split_stuck: bool,
    /// Where the adaptation works on a stretched field (a mask of nodes: only edges with a node
    /// in it are collapsed or split; none: everywhere): the closing pass of
    /// [`improve_decomposed`] adapts at the shared nodes only. The shape passes always look at
    /// every poor tetrahedron.
    zone: Option<Vec<bool>>,
    /// Retrying only what may now succeed: a clock that ticks at every change; for each node
    /// the tick at which a tetrahedron holding it, or a neighbour's position, last changed;
    /// for each tetrahedron and node the tick of its last failed reconnection or smoothing. A
    /// failed try changes nothing and depends only on the tetrahedra at the nodes it looks at
    /// — the rings of the tetrahedron's edges and its face neighbours (all holding one of its
    /// nodes), a node's ball —, so until one of those nodes is touched the try fails again.
    clock: u64,
    touched: Vec<u64>,
    reconnect_failed: Vec<u64>,
    smooth_failed: Vec<u64>,
    /// The boundary's triangles, when the adaptation may merge boundary nodes
    /// ([`adapt_boundary`]; none: boundary nodes are fixed).
    boundary: Option<Boundary>,
    /// The thresholds.
    opts: ImproveOptions,
    /// Working lists kept between edits: an edit's old tetrahedra's nodes and its new handles.
    gone: Vec<[u32; 4]>,
    made: Vec<Tet>,
    /// A node's ball ranked by quality, worst first (smoothing's working list).
    ranked: Vec<(f64, Tet)>,
}

impl<'a> Grid<'a> {
    /// The grid of `tets` on `points`, the first `fixed` of them on the boundary.
    fn new(points: Vec<P>, tets: &[[u32; 4]], fixed: usize, field: &'a SizingField) -> Grid<'a> {
        Grid::of(TetMesh::new(points, tets), fixed, field)
    }

    /// The grid of `mesh`, its first `fixed` nodes on the boundary.
    fn of(mesh: TetMesh, fixed: usize, field: &'a SizingField) -> Grid<'a> {
        let n = mesh.node_count();
        let fixed = (0..n).map(|v| v < fixed).collect();
        let metric = if field.is_anisotropic() {
            use rayon::prelude::*;
            mesh.points.par_iter().map(|p| tensor_at(field, p)).collect()
        } else {
            Vec::new()
        };
        let qual = vec![f64::NAN; mesh.slots()];
        let tets_len = mesh.slots();
        Grid {
            mesh,
            fixed,
            stats: ImproveStats::default(),
            metric,
            field,
            qual,
            split_stuck: true,
            zone: None,
            clock: 1,
            touched: vec![1; n],
            reconnect_failed: vec![0; tets_len],
            smooth_failed: vec![0; n],
            boundary: None,
            opts: ImproveOptions::default(),
            gone: Vec::new(),
            made: Vec::new(),
            ranked: Vec::new(),
        }
    }

    /// A change at the nodes of `nodes`: a new tick for each of them.
    fn touch(&mut self, nodes: &[u32]) {
        for &v in nodes {
            self.touched[v as usize] = self.clock;
        }
    }

    /// Every node of v's ball is touched (v moved, or its metric changed).
    fn touch_ball(&mut self, v: u32) {
        self.clock += 1;
        for i in 0..self.mesh.ball(v).len() {
            let x = self.mesh.nodes(self.mesh.ball(v)[i]);
            self.touch(&x);
        }
    }

    /// The edge (any node list) has a node in the zone.
    fn in_zone(&self, nodes: &[u32]) -> bool {
        self.zone.as_ref().is_none_or(|z| nodes.iter().any(|&v| z.get(v as usize).copied().unwrap_or(false)))
    }

    /// Compute the qualities marked stale (in parallel: each is a function of its tetrahedron
    /// alone, so the values do not depend on the threads).
    fn refresh(&mut self) {
        use rayon::prelude::*;
        let stale: Vec<Tet> = self.mesh.live().filter(|&t| self.qual[t.index()].is_nan()).collect();
        let values: Vec<f64> = stale.par_iter().map(|&t| self.q_of(t)).collect();
        for (t, q) in stale.into_iter().zip(values) {
            self.qual[t.index()] = q;
        }
    }

    /// The tetrahedra of v's ball have changed (v moved, or its metric did): their qualities are
    /// stale and their nodes touched.
    fn stale(&mut self, v: u32) {
        for &t in self.mesh.ball(v) {
            self.qual[t.index()] = f64::NAN;
        }
        self.touch_ball(v);
    }

    /// The live tetrahedra whose quality is below `bound`, by the stored qualities.
    fn below(&mut self, bound: f64) -> Vec<Tet> {
        self.refresh();
        self.mesh.live().filter(|&t| self.qual[t.index()] < bound).collect()
    }

    fn q(&self, t: [u32; 4]) -> f64 {
        let p = t.map(|v| &self.mesh.points[v as usize]);
        if self.metric.is_empty() {
            quality(p[0], p[1], p[2], p[3])
        } else {
            let m = Tensor::mean(&t.map(|v| self.metric[v as usize]));
            quality_in(p[0], p[1], p[2], p[3], &m)
        }
    }

    /// A new node at x (free).
    fn push_node(&mut self, x: P) -> u32 {
        self.mesh.add_node(x);
        self.fixed.push(false);
        self.touched.push(self.clock);
        self.smooth_failed.push(0);
        if !self.metric.is_empty() {
            self.metric.push(tensor_at(self.field, &x));
        }
        self.mesh.node_count() as u32 - 1
    }

    /// Undo the last [`Grid::push_node`].
    fn pop_node(&mut self) {
        self.mesh.pop_node();
        self.fixed.pop();
        self.touched.pop();
        self.smooth_failed.pop();
        if !self.metric.is_empty() {
            self.metric.pop();
        }
    }

    /// The metric length of edge ab by the trapezoidal rule on its ends' metrics (as
    /// `sourcegrid check` measures it).
    fn metric_length(&self, a: u32, b: u32) -> f64 {
        let e = sub(&self.mesh.points[b as usize], &self.mesh.points[a as usize]);
        0.5 * (self.metric[a as usize].quad(&e).sqrt() + self.metric[b as usize].quad(&e).sqrt())
    }

    /// The nodes joined to v by an edge, sorted.
    fn neighbours(&self, v: u32) -> Vec<u32> {
        self.mesh.node_neighbours(v)
    }

    /// The faces opposite v in its tetrahedra, and their edges, as sorted node sets: the link
    /// of v.
    fn link(&self, v: u32) -> (Vec<[u32; 3]>, Vec<[u32; 2]>) {
        let mut faces = Vec::new();
        let mut edges = Vec::new();
        for &t in self.mesh.ball(v) {
            let x = self.mesh.nodes(t);
            let mut f = [0u32; 3];
            let mut k = 0;
            for u in x {
                if u != v {
                    f[k] = u;
                    k += 1;
                }
            }
            f.sort_unstable();
            faces.push(f);
            edges.extend([[f[0], f[1]], [f[0], f[2]], [f[1], f[2]]]);
        }
        faces.sort_unstable();
        edges.sort_unstable();
        edges.dedup();
        (faces, edges)
    }

    /// Collapse edge (keep, gone): the free node `gone` merges into `keep`, the tetrahedra
    /// around the edge vanish and the others of `gone` take `keep` in its place. Taken only when
    /// the link condition holds (Lk(keep) ∩ Lk(gone) = Lk(edge): the grid stays a manifold,
    /// Dey et al. 1999), every new tetrahedron is positive (exact `orient3d`), no new edge is
    /// longer than [`ImproveOptions::long`] in the metric, and the new worst quality is at least the lower of
    /// the old worst and [`ImproveOptions::collapse_floor`].
    ///
    /// A boundary `gone` may merge into `keep` when the grid has its [`Boundary`] and the
    /// boundary's own tests pass ([`Boundary::merge_test`]); its new edges to boundary nodes
    /// are then held to [`ImproveOptions::boundary_long`] (no split mends an overshoot on the boundary).
    fn collapse(&mut self, keep: u32, gone: u32) -> bool {
        let on_boundary = self.fixed[gone as usize];
        let changed = match (&self.boundary, on_boundary) {
            (_, false) => Vec::new(),
            (Some(b), true) => match b.merge_test(&self.mesh.points, keep, gone) {
                Some(c) => c,
                None => return false,
            },
            (None, true) => return false,
        };
        // New boundary edges are held to the unit range (no split mends them).
        let long =
            |u: u32| if on_boundary && self.fixed[u as usize] { self.opts.boundary_long } else { self.opts.long };
        let around = self.around(keep, gone);
        if around.is_empty() {
            return false;
        }
        // The link condition, on vertices, edges and faces.
        let mut ring: Vec<u32> =
            around.iter().flat_map(|&t| self.mesh.nodes(t)).filter(|&u| u != keep && u != gone).collect();
        ring.sort_unstable();
        ring.dedup();
        let (nk, ng) = (self.neighbours(keep), self.neighbours(gone));
        let common: Vec<u32> = nk.iter().copied().filter(|u| *u != gone && ng.binary_search(u).is_ok()).collect();
        if common != ring {
            return false;
        }
        let (fk, ek) = self.link(keep);
        let (fg, eg) = self.link(gone);
        if fk.iter().any(|f| fg.binary_search(f).is_ok()) {
            return false;
        }
        let mut ring_edges: Vec<[u32; 2]> = around
            .iter()
            .map(|&t| {
                let x = self.mesh.nodes(t);
                let mut e = [0u32; 2];
                let mut k = 0;
                for u in x {
                    if u != keep && u != gone {
                        e[k] = u;
                        k += 1;
                    }
                }
                e.sort_unstable();
                e
            })
            .collect();
        ring_edges.sort_unstable();
        if ek.iter().any(|e| eg.binary_search(e).is_ok() && ring_edges.binary_search(e).is_err()) {
            return false;
        }
        // New edges keep–u stay within the unit range's upper end.
        if ng.iter().any(|&u| u != keep && nk.binary_search(&u).is_err() && self.metric_length(keep, u) > long(u)) {
            return false;
        }
        let old: Vec<Tet> = self.mesh.ball(gone).to_vec();
        let new: Vec<[u32; 4]> = old
            .iter()
            .filter(|t| !around.contains(t))
            .map(|&t| self.mesh.nodes(t).map(|u| if u == gone { keep } else { u }))
            .collect();
        // A free `keep` may move to the edge's middle: both balls change then.
        let home = self.mesh.points[keep as usize];
        let mid = [0, 1, 2].map(|k| 0.5 * (home[k] + self.mesh.points[gone as usize][k]));
        let kept: Vec<Tet> = self.mesh.ball(keep).iter().copied().filter(|t| !around.contains(t)).collect();
        let old_q = old.iter().chain(&kept).map(|&t| self.q_stored(t)).fold(f64::INFINITY, f64::min);
        let mut best: Option<(f64, P)> = None;
        let places: &[P] = if self.fixed[keep as usize] { &[home] } else { &[mid, home] };
        for &x in places {
            self.mesh.points[keep as usize] = x;
            let q =
                new.iter().map(|&t| self.q(t)).chain(kept.iter().map(|&t| self.q_of(t))).fold(f64::INFINITY, f64::min);
            if q > 0.0 && q >= old_q.min(self.opts.collapse_floor) && best.is_none_or(|b| q > b.0) {
                best = Some((q, x));
            }
        }
        let Some((_, x)) = best else {
            self.mesh.points[keep as usize] = home;
            return false;
        };
        self.mesh.points[keep as usize] = x;
        // A boundary node merged away moves the region's boundary: an open cavity.
        if !self.apply(&old, &new, if on_boundary { Seal::Open } else { Seal::Closed }) {
            self.mesh.points[keep as usize] = home;
            return false;
        }
        if !self.metric.is_empty() {
            self.metric[keep as usize] = tensor_at(self.field, &x);
        }
        self.stale(keep);
        self.stats.edge_collapses += 1;
        if on_boundary {
            if let Some(b) = self.boundary.as_mut() {
                b.merge(keep, gone, &changed);
            }
            self.stats.boundary_collapses += 1;
        }
        true
    }

    /// Adapt to the metric: collapse the edges shorter than [`ImproveOptions::short`], shortest first, then split
    /// those longer than [`ImproveOptions::split`], in passes until a pass does neither. A stretched field asks
    /// for far fewer nodes than a front grading from an isotropic surface makes (docs/volume.md);
    /// this takes the surplus away (after Dobrzynski & Frey 2008, MMG3D's local operators).
    fn adapt(&mut self) {
        for _ in 0..self.opts.collapse_passes {
            // Shortest first; an edge between two boundary nodes cannot go, unless one of them
            // may merge along the boundary.
            let mut edges = self.metric_edges(|l| l < self.opts.short);
            edges.retain(|&(_, a, b)| {
                !(self.fixed[a as usize] && self.fixed[b as usize])
                    || self.boundary.as_ref().is_some_and(|x| x.movable(a) || x.movable(b))
            });
            edges.sort_by(|x, y| x.0.total_cmp(&y.0).then((x.1, x.2).cmp(&(y.1, y.2))));
            let before = self.stats.edge_collapses;
            for &(_, a, b) in &edges {
                if self.mesh.ball(a).is_empty()
                    || self.mesh.ball(b).is_empty()
                    || self.metric_length(a, b) >= self.opts.short
                {
                    continue;
                }
                if !self.collapse(a, b) {
                    self.collapse(b, a);
                }
            }
            let splits = self.split_long();
            if self.stats.edge_collapses == before && splits == 0 {
                break;
            }
        }
    }

    /// The edges of the live tetrahedra (in the zone) whose metric length passes `keep`, as
    /// (length, a, b) with a < b, in node order.
    fn metric_edges(&self, keep: impl Fn(f64) -> bool) -> Vec<(f64, u32, u32)> {
        let mut edges: Vec<(u32, u32)> = Vec::new();
        for x in self.mesh.live().map(|t| self.mesh.nodes(t)) {
            for (i, j) in EDGES {
                edges.push((x[i].min(x[j]), x[i].max(x[j])));
            }
        }
        edges.sort_unstable();
        edges.dedup();
        edges
            .into_iter()
            .filter(|&(a, b)| self.in_zone(&[a, b]))
            .map(|(a, b)| (self.metric_length(a, b), a, b))
            .filter(|e| keep(e.0))
            .collect()
    }

    /// Split the edges longer than [`ImproveOptions::split`] in the metric at their middles, longest first;
    /// only interior edges (their ring closed), each kept when its new worst quality is at
    /// least the lower of the old worst and [`ImproveOptions::collapse_floor`]. Returns how many.
    fn split_long(&mut self) -> usize {
        let mut edges = self.metric_edges(|l| l > self.opts.split);
        edges.sort_by(|x, y| y.0.total_cmp(&x.0).then((x.1, x.2).cmp(&(y.1, y.2))));
        let mut n = 0;
        for &(_, a, b) in &edges {
            if self.split_edge(a, b, Some(self.opts.collapse_floor)) {
                n += 1;
            }
        }
        n
    }

    fn q_of(&self, t: Tet) -> f64 {
        self.q(self.mesh.nodes(t))
    }

    /// [`Grid::q_of`] from the stored qualities where they are current: only where every node
    /// is at rest (not during a move's trials, when the stored values are of the old place).
    fn q_stored(&self, t: Tet) -> f64 {
        match self.qual.get(t.index()) {
            Some(q) if !q.is_nan() => *q,
            _ => self.q_of(t),
        }
    }

    /// Replace tetrahedra `old` by `new` in the same region, through the mesh's one edit
    /// ([`crate::cavity::Cavity`]): false, nothing changed, when the cavity is refused.
    fn replace(&mut self, old: &[Tet], new: &[[u32; 4]]) -> bool {
        self.apply(old, new, Seal::Closed)
    }

    /// Commit the cavity `old` → `new` sealed `seal` (false, nothing changed, when it is
    /// refused): the nodes of its old and new tetrahedra touched, the new slots' qualities stale.
    fn apply(&mut self, old: &[Tet], new: &[[u32; 4]], seal: Seal) -> bool {
        let (mut gone, mut made) = (std::mem::take(&mut self.gone), std::mem::take(&mut self.made));
        gone.clear();
        gone.extend(old.iter().map(|&t| self.mesh.nodes(t)));
        let done = self.mesh.commit_lists(old, new, seal, &mut made).is_ok();
        if done {
            self.clock += 1;
            for x in gone.iter().chain(new) {
                self.touch(x);
            }
            self.qual.resize(self.mesh.slots(), f64::NAN);
            self.reconnect_failed.resize(self.mesh.slots(), 0);
            for t in &made {
                self.qual[t.index()] = f64::NAN;
                self.reconnect_failed[t.index()] = 0;
            }
        }
        (self.gone, self.made) = (gone, made);
        done
    }

    /// The tetrahedra around edge ab.
    fn around(&self, a: u32, b: u32) -> Vec<Tet> {
        self.mesh.around(a, b)
    }

    /// The other tetrahedron on face f (any turn) of tetrahedron t (none on the boundary).
    fn across(&self, t: Tet, f: [u32; 3]) -> Option<Tet> {
        let x = self.mesh.nodes(t);
        let i = (0..4).find(|&i| !f.contains(&x[i]))?;
        self.mesh.neighbours(t)[i]
    }

    /// 2-3 swap of face f of t: the two tetrahedra on it become three around the segment
    /// joining their apices.
    fn swap_face(&mut self, t: Tet, f: [u32; 3]) -> bool {
        let Some(u) = self.across(t, f) else { return false };
        let tt = self.mesh.nodes(t);
        let tu = self.mesh.nodes(u);
        let d = *tt.iter().find(|v| !f.contains(v)).unwrap();
        let e = *tu.iter().find(|v| !f.contains(v)).unwrap();
        // Orient the face so that d is on its positive side.
        let [a, b, c] = f;
        let (a, b, c) = if positive(
            &self.mesh.points[a as usize],
            &self.mesh.points[b as usize],
            &self.mesh.points[c as usize],
            &self.mesh.points[d as usize],
        ) {
            (a, b, c)
        } else {
            (a, c, b)
        };
        let new = [[a, b, e, d], [b, c, e, d], [c, a, e, d]];
        let old_q = self.q_stored(t).min(self.q_stored(u));
        let new_q = new.iter().map(|&n| self.q(n)).fold(f64::INFINITY, f64::min);
        if new_q > old_q + self.opts.gain && self.replace(&[t, u], &new) {
            self.stats.face_swaps += 1;
            return true;
        }
        false
    }

    /// Remove edge ab: the tetrahedra around it become the best triangulation of its ring,
    /// each triangle joined to a and to b.
    fn remove_edge(&mut self, a: u32, b: u32) -> bool {
        // The tetrahedra around ab, at most a ring's worth (fixed arrays: this is tried on every
        // edge of every poor tetrahedron).
        let mut around = [Tet::new(0); MAX_RING];
        let mut m = 0;
        for &t in self.mesh.ball(a).iter().filter(|&&t| self.mesh.nodes(t).contains(&b)) {
            if m == MAX_RING {
                return false;
            }
            around[m] = t;
            m += 1;
        }
        if !(3..=self.opts.max_ring.min(MAX_RING)).contains(&m) {
            return false;
        }
        let around = &around[..m];
        // The ring, in the turn where [a, b, r_i, r_{i+1}] is positive.
        let mut next = [(0u32, 0u32); MAX_RING];
        for (k, &t) in around.iter().enumerate() {
            let x = self.mesh.nodes(t);
            let mut o = x.into_iter().filter(|&v| v != a && v != b);
            let (Some(u), Some(v)) = (o.next(), o.next()) else { return false };
            let p = |k: u32| &self.mesh.points[k as usize];
            next[k] = if positive(p(a), p(b), p(u), p(v)) { (u, v) } else { (v, u) };
        }
        let next = &next[..m];
        let mut ring = [0u32; MAX_RING];
        ring[0] = next[0].0;
        for len in 1..m {
            let last = ring[len - 1];
            let Some(&(_, v)) = next.iter().find(|(u, _)| *u == last) else { return false };
            if ring[..len].contains(&v) {
                return false;
            }
            ring[len] = v;
        }
        let ring = &ring[..m];
        if !next.iter().any(|&(u, v)| u == ring[m - 1] && v == ring[0]) {
            return false; // open ring: a boundary edge
        }
        let old_q = around.iter().map(|&t| self.q_stored(t)).fold(f64::INFINITY, f64::min);
        // Triangle (i, j, k), i < j < k in ring order, gives [r_i, r_j, r_k, b] and
        // [r_k, r_j, r_i, a].
        // The triangle's worst tetrahedron when both beat `floor`, else None (its value could
        // then not be taken).
        let tri_q = |i: usize, j: usize, k: usize, floor: f64| {
            let (ri, rj, rk) = (ring[i], ring[j], ring[k]);
            let q = self.q([ri, rj, rk, b]);
            if q <= floor {
                return None;
            }
            Some(q.min(self.q([rk, rj, ri, a])))
        };
        // best[i][j]: the best worst quality of the polygon r_i..r_j; split[i][j] its apex. A
        // split whose two sub-polygons already cannot beat the best so far, or the change's
        // bar (old_q + gain, which the whole ring must pass), is not evaluated: its value could
        // be neither the best nor above the bar, so the outcome is the same.
        let bar = old_q + self.opts.gain;
        let mut best = [[f64::INFINITY; MAX_RING]; MAX_RING];
        let mut split = [[0usize; MAX_RING]; MAX_RING];
        #[allow(clippy::needless_range_loop)] // best[i][k] and best[k][j]: the split index
        for len in 2..m {
            for i in 0..m - len {
                let j = i + len;
                let mut bq = f64::NEG_INFINITY;
                for k in i + 1..j {
                    let sub = best[i][k].min(best[k][j]);
                    if sub <= bq || sub <= bar {
                        continue;
                    }
                    let Some(t) = tri_q(i, k, j, bq.max(bar)) else { continue };
                    let v = sub.min(t);
                    if v > bq {
                        bq = v;
                        split[i][j] = k;
                    }
                }
                best[i][j] = bq;
            }
        }
        if !(best[0][m - 1] > bar) || best[0][m - 1] <= 0.0 {
            return false;
        }
        let mut new = Vec::with_capacity(2 * (m - 2));
        let mut stack = [(0usize, 0usize); MAX_RING];
        let mut top = 1;
        stack[0] = (0, m - 1);
        while top > 0 {
            top -= 1;
            let (i, j) = stack[top];
            if j < i + 2 {
                continue;
            }
            let k = split[i][j];
            let (ri, rk, rj) = (ring[i], ring[k], ring[j]);
            new.push([ri, rk, rj, b]);
            new.push([rj, rk, ri, a]);
            stack[top] = (i, k);
            stack[top + 1] = (k, j);
            top += 2;
        }
        if !self.replace(around, &new) {
            return false;
        }
        self.stats.edge_removals += 1;
        true
    }

    /// Reconnect around tetrahedron t: remove one of its edges or swap one of its faces when
    /// that raises the local worst quality.
    fn reconnect(&mut self, t: Tet) -> bool {
        let Some(x) = self.mesh.get(t) else { return false };
        for (i, j) in EDGES {
            if self.remove_edge(x[i], x[j]) {
                return true;
            }
        }
        for f in [[x[0], x[1], x[2]], [x[0], x[1], x[3]], [x[0], x[2], x[3]], [x[1], x[2], x[3]]] {
            if self.swap_face(t, f) {
                return true;
            }
        }
        false
    }

    /// True when the tetrahedra `around` edge ab close a ring about it (every face through ab
    /// shared by two of them): the edge is interior, not on the boundary.
    fn ring_closed(&self, a: u32, b: u32, around: &[Tet]) -> bool {
        let mut others: Vec<u32> =
            around.iter().flat_map(|&t| self.mesh.nodes(t).into_iter().filter(move |&v| v != a && v != b)).collect();
        others.sort_unstable();
        others.chunks(2).all(|c| c.len() == 2 && c[0] == c[1]) && others.windows(3).all(|w| w[0] != w[2])
    }

    /// Split interior edge ab at its middle, a new free node, and smooth that node: the cure for
    /// a flat tetrahedron whose four nodes are all on the boundary (two boundary faces meeting at
    /// an edge that no other tetrahedron holds, over a nearly flat part of the surface), which no
    /// move and no reconnection reaches. Kept only when the worst of the new tetrahedra beats the
    /// worst of the old ones; otherwise undone.
    fn split_edge(&mut self, a: u32, b: u32, floor: Option<f64>) -> bool {
        let around = self.around(a, b);
        if around.len() < 3 || !self.ring_closed(a, b, &around) {
            return false;
        }
        let old: Vec<[u32; 4]> = around.iter().map(|&t| self.mesh.nodes(t)).collect();
        let old_q = around.iter().map(|&t| self.q_stored(t)).fold(f64::INFINITY, f64::min);
        let (pa, pb) = (self.mesh.points[a as usize], self.mesh.points[b as usize]);
        let q = self.push_node([0, 1, 2].map(|k| 0.5 * (pa[k] + pb[k])));
        let halves: Vec<[u32; 4]> = old
            .iter()
            .flat_map(|x| [x.map(|v| if v == b { q } else { v }), x.map(|v| if v == a { q } else { v })])
            .collect();
        if !self.replace(&around, &halves) {
            self.pop_node();
            return false;
        }
        if floor.is_none() {
            self.smooth(q);
        }
        let new_q = self.mesh.ball(q).iter().map(|&t| self.q_of(t)).fold(f64::INFINITY, f64::min);
        let good = match floor {
            None => new_q > old_q + self.opts.gain,
            Some(f) => new_q >= old_q.min(f),
        };
        if good && new_q > 0.0 {
            self.stats.edge_splits += 1;
            return true;
        }
        let made = self.mesh.ball(q).to_vec();
        if !self.replace(&made, &old) {
            // The old tetrahedra cannot come back (never seen: they were positive and their
            // nodes have not moved): the split stays, valid if not better.
            self.stats.edge_splits += 1;
            return true;
        }
        self.pop_node();
        false
    }

    /// Move interior node v to where its worst tetrahedron is best: first among a few tries —
    /// the mean of its neighbours, the mean of the regular apices over its opposite faces, and
    /// steps towards them — then, if its worst is still below [`ImproveOptions::bad`], by a compass search from
    /// there (steps along ±x, ±y, ±z, halved when none helps: the worst quality is not smooth,
    /// so no gradient).
    fn smooth(&mut self, v: u32) -> bool {
        let mut ranked = std::mem::take(&mut self.ranked);
        let moved = self.smooth_ranked(v, &mut ranked);
        self.ranked = ranked;
        moved
    }

    /// [`Grid::smooth`] with a working list for v's ball ranked by quality.
    fn smooth_ranked(&mut self, v: u32, ranked: &mut Vec<(f64, Tet)>) -> bool {
        // A boundary node moves only within its face's plane, when it may ([`Boundary`]);
        // `along`: its boundary neighbours.
        let (plane, along) = match (self.fixed[v as usize], &self.boundary) {
            (false, _) => (None, Vec::new()),
            (true, Some(b)) if (v as usize) < b.nodes() => match b.slide_plane(&self.mesh.points, v) {
                Some((n, around)) => (Some(n), around),
                None => return false,
            },
            (true, _) => return false,
        };
        // The ball, worst tetrahedron first: a trial that fails most often fails there, so
        // `beats` stops after one or two qualities.
        ranked.clear();
        ranked.extend(self.mesh.ball(v).iter().map(|&t| (self.q_stored(t), t)));
        ranked.sort_unstable_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        let now = ranked.first().map_or(f64::INFINITY, |x| x.0);
        let worst_first = &ranked[..];
        // A boundary node's boundary edges must stay in the unit range, or no farther out than
        // they were (the tetrahedra's shape does not see size; the boundary's spacing is what
        // merges made).
        let misfit = |g: &Self| along.iter().map(|&u| g.metric_length(v, u).ln().abs()).fold(0.0, f64::max);
        let allowed = misfit(self).max(std::f64::consts::SQRT_2.ln());
        // The worst quality of the ball when it beats `bound`, None as soon as one tetrahedron
        // does not (a trial is only ever compared with the best so far).
        let beats = |g: &Self, bound: f64| {
            if misfit(g) > allowed {
                return None;
            }
            let mut w = f64::INFINITY;
            for &(_, t) in worst_first {
                let q = g.q_of(t);
                if q <= bound {
                    return None;
                }
                w = w.min(q);
            }
            Some(w)
        };
        let home = self.mesh.points[v as usize];
        let mut mean = [0.0; 3];
        let mut apex = [0.0; 3];
        let mut n = 0.0;
        let mut scale = 0.0;
        // The targets' sums in the ball's own order.
        for &t in self.mesh.ball(v) {
            let x = self.mesh.nodes(t);
            // The face opposite v, turned so that v is on its positive side.
            let k = x.iter().position(|&u| u == v).unwrap();
            let f = crate::predicates::inward_faces(x)[3 - k];
            let [a, b, c] = f.map(|u| self.mesh.points[u as usize]);
            let g = [0, 1, 2].map(|i| (a[i] + b[i] + c[i]) / 3.0);
            let nrm = cross(&sub(&b, &a), &sub(&c, &a));
            let nn = dot(&nrm, &nrm).sqrt();
            let edge = (dot(&sub(&b, &a), &sub(&b, &a)).sqrt()
                + dot(&sub(&c, &b), &sub(&c, &b)).sqrt()
                + dot(&sub(&a, &c), &sub(&a, &c)).sqrt())
                / 3.0;
            for i in 0..3 {
                apex[i] += g[i] + nrm[i] / nn * edge * (2.0f64 / 3.0).sqrt();
                mean[i] += g[i];
            }
            n += 1.0;
            scale += edge;
        }
        let (mean, apex) = (mean.map(|x| x / n), apex.map(|x| x / n));
        // x in v's plane: home + d − (d·n) n with d = x − home (on a plane normal to an axis
        // the coordinate along it stays home's, bit for bit).
        let onto = |x: P| match plane {
            None => x,
            Some(nrm) => {
                let d = sub(&x, &home);
                let h = dot(&d, &nrm);
                [0, 1, 2].map(|i| home[i] + (d[i] - h * nrm[i]))
            }
        };
        let mut best = (now, home);
        for target in [apex, mean] {
            for w in [1.0, 0.5, 0.25] {
                let x = onto([0, 1, 2].map(|i| home[i] + w * (target[i] - home[i])));
                self.mesh.points[v as usize] = x;
                if let Some(q) = beats(self, best.0 + self.opts.gain) {
                    best = (q, x);
                }
            }
        }
        let mut step = self.opts.compass_step * scale / n;
        let rounds = if best.0 < self.opts.bad { self.opts.compass_rounds } else { 0 };
        for _ in 0..rounds {
            let mut moved = false;
            for axis in 0..3 {
                for sign in [-1.0, 1.0] {
                    let mut x = best.1;
                    x[axis] += sign * step;
                    let x = onto(x);
                    self.mesh.points[v as usize] = x;
                    if let Some(q) = beats(self, best.0 + self.opts.gain) {
                        best = (q, x);
                        moved = true;
                    }
                }
            }
            if !moved {
                step *= 0.5;
            }
        }
        // The move itself goes through the mesh's edit, which checks the ball at the new place.
        self.mesh.points[v as usize] = home;
        if best.1 != home && self.mesh.move_node(v, best.1).is_ok() {
            self.stale(v);
            self.stats.moves += 1;
            self.stats.boundary_moves += usize::from(plane.is_some());
            return true;
        }
        false
    }
}

impl Grid<'_> {
    /// Passes of reconnection and smoothing over the poor tetrahedra, and splits under flat
    /// ones on boundary nodes alone, until a pass changes nothing.
    fn passes(&mut self) {
        for _ in 0..self.opts.passes {
            let mut changed = 0;
            let poor: Vec<Tet> = self.below(self.opts.poor);
            for &t in &poor {
                let Some(x) = self.mesh.get(t) else { continue };
                if x.iter().all(|&v| self.touched[v as usize] <= self.reconnect_failed[t.index()]) {
                    continue;
                }
                if self.q_stored(t) < self.opts.poor {
                    if self.reconnect(t) {
                        changed += 1;
                    } else {
                        self.reconnect_failed[t.index()] = self.clock;
                    }
                }
            }
            let poor: Vec<Tet> = self.below(self.opts.poor);
            let mut nodes: Vec<u32> = poor.iter().flat_map(|&t| self.mesh.nodes(t)).collect();
            nodes.sort_unstable();
            nodes.dedup();
            for v in nodes {
                if self.touched[v as usize] <= self.smooth_failed[v as usize] {
                    continue;
                }
                if self.smooth(v) {
                    changed += 1;
                } else {
                    self.smooth_failed[v as usize] = self.clock;
                }
            }
            // Flat tetrahedra with no free node: split one of their interior edges.
            let flat: Vec<Tet> = if self.split_stuck { self.below(self.opts.bad) } else { Vec::new() };
            let stuck: Vec<Tet> =
                flat.into_iter().filter(|&t| self.mesh.nodes(t).iter().all(|&v| self.fixed[v as usize])).collect();
            for t in stuck {
                let Some(x) = self.mesh.get(t) else { continue };
                if self.q_stored(t) >= self.opts.bad {
                    continue;
                }
                for (i, j) in EDGES {
                    if self.split_edge(x[i], x[j], None) {
                        changed += 1;
                        break;
                    }
                }
            }
            if changed == 0 {
                break;
            }
        }
    }
}

/// The metric tensor of the field at x.
fn tensor_at(field: &SizingField, x: &P) -> Tensor {
    Tensor::of(&field.size(&geometry::Point3::new(x[0], x[1], x[2])))
}

/// Improve the grid in place; nodes below `fixed` (the boundary) do not move. On a stretched
/// field, shape is measured in the metric and short edges are collapsed first. Edge splits
/// append nodes to `points`, collapses remove some: the result has no dead entries (nodes
/// below `fixed` keep their numbers).
pub fn improve(
    points: &mut Vec<P>,
    tets: &mut Vec<[u32; 4]>,
    fixed: usize,
    field: &SizingField,
    opts: &ImproveOptions,
) -> ImproveStats {
    let (mesh, stats) = improve_mesh(TetMesh::new(std::mem::take(points), tets), fixed, field, opts, true, None);
    (*points, *tets) = mesh.into_parts();
    stats
}

/// [`improve`] of a mesh, the splits under flat tetrahedra of fixed nodes on or off, the
/// adaptation everywhere or in a zone of nodes.
fn improve_mesh(
    mesh: TetMesh,
    fixed: usize,
    field: &SizingField,
    opts: &ImproveOptions,
    split_stuck: bool,
    zone: Option<Vec<bool>>,
) -> (TetMesh, ImproveStats) {
    let mut g = Grid::of(mesh, fixed, field);
    g.opts = *opts;
    g.split_stuck = split_stuck;
    g.zone = zone;
    if g.metric.is_empty() {
        g.passes();
    } else {
        // Stretched: adapt to the metric (collapses and splits), improve shape in it, and again
        // while the adaptation still finds work.
        for _ in 0..g.opts.adapt_rounds {
            let before = (g.stats.edge_collapses, g.stats.edge_splits);
            g.adapt();
            let changed = (g.stats.edge_collapses, g.stats.edge_splits) != before;
            g.passes();
            if !changed {
                break;
            }
        }
    }
    let stats = g.stats.clone();
    if stats.edge_collapses > 0 {
        // Number the nodes that are left in order; those below `fixed` are all left.
        g.mesh.compact_nodes(fixed);
    }
    (g.mesh, stats)
}

/// What [`raise_to`] did: the improvement's counters, and the tetrahedra below the bound
/// before and after.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RaiseStats {
    /// Changes made.
    pub stats: ImproveStats,
    /// Tetrahedra whose quality was below the bound at the start.
    pub below_before: usize,
    /// Those still below it at the end.
    pub below_after: usize,
}

/// Work on every tetrahedron whose quality ([`quality`], or [`quality_in`] on a stretched
/// field: the least dihedral sine) is below `bound` until it is not or nothing helps — the
/// user's bound on the least dihedral angle (VGRID regenerates its cells below 0.01–0.03°):
/// each one in turn gets a reconnection (edge removal, face swap), else its free nodes
/// smoothed, else one of its interior edges split at a new smoothed node, every change taken
/// only when it raises the local worst; then the shape passes round what changed; up to
/// [`ImproveOptions::raise_rounds`] rounds. Nodes below `fixed` do not move; split nodes are appended.
pub fn raise_to(
    points: &mut Vec<P>,
    tets: &mut Vec<[u32; 4]>,
    fixed: usize,
    field: &SizingField,
    bound: f64,
    opts: &ImproveOptions,
) -> RaiseStats {
    let mut g = Grid::new(std::mem::take(points), tets, fixed, field);
    g.opts = *opts;
    let below_before = g.below(bound).len();
    for _ in 0..g.opts.raise_rounds {
        let bad = g.below(bound);
        if bad.is_empty() {
            break;
        }
        let mut changed = 0;
        for t in bad {
            let Some(x) = g.mesh.get(t) else { continue };
            if g.q_stored(t) >= bound {
                continue;
            }
            if g.reconnect(t) {
                changed += 1;
                continue;
            }
            let mut moved = false;
            for v in x {
                moved |= g.smooth(v);
            }
            if moved {
                changed += 1;
                if g.q_of(t) >= bound {
                    continue;
                }
            }
            for (i, j) in EDGES {
                if g.split_edge(x[i], x[j], None) {
                    changed += 1;
                    break;
                }
            }
        }
        g.passes();
        if changed == 0 {
            break;
        }
    }
    let below_after = g.below(bound).len();
    let stats = g.stats.clone();
    (*points, *tets) = g.mesh.into_parts();
    RaiseStats { stats, below_before, below_after }
}

/// The boundary after [`adapt_boundary`].
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct AdaptedBoundary {
    /// The boundary triangles left, on the renumbered nodes, turned as they were.
    pub triangles: Vec<[u32; 3]>,
    /// The input triangle each one was (its model face and tag are that one's).
    pub origin: Vec<u32>,
    /// The boundary nodes left: they are the first nodes, in their order.
    pub nodes: usize,
    /// The model face of each boundary node merged away from inside a face, in order.
    pub merged: Vec<u32>,
    /// Boundary nodes merged away along model edges.
    pub merged_on_edges: usize,
}

/// Adapt a tetrahedral grid to a stretched field on its boundary too: the adaptation and shape
/// passes of [`improve`] at the boundary's nodes and their neighbours, where short boundary
/// edges also collapse — a boundary node inside a model face merged into a neighbour on the
/// face ([`crate::boundary`]). For grids whose boundary was made at a lower ratio than the
/// field's (the front's [`sizing::FRONT_RATIO`]).
///
/// The first `nodes` points are the boundary's, `triangles` (turned out of the domain) on
/// `faces` (their model faces) its triangles. Nodes that no tetrahedron holds any more are
/// dropped and the rest renumbered in order, so the boundary's nodes stay first. On an
/// isotropic field nothing changes.
pub fn adapt_boundary(
    points: &mut Vec<P>,
    tets: &mut Vec<[u32; 4]>,
    nodes: usize,
    triangles: &[[u32; 3]],
    faces: &[u32],
    field: &SizingField,
    opts: &ImproveOptions,
) -> (ImproveStats, AdaptedBoundary) {
    let unchanged = AdaptedBoundary {
        triangles: triangles.to_vec(),
        origin: (0..triangles.len() as u32).collect(),
        nodes,
        merged: Vec::new(),
        merged_on_edges: 0,
    };
    if !field.is_anisotropic() {
        return (ImproveStats::default(), unchanged);
    }
    let mut g = Grid::new(std::mem::take(points), tets, nodes, field);
    g.opts = *opts;
    g.boundary = Some(Boundary::new(&g.mesh.points, nodes, triangles, faces));
    let mut zone = vec![false; g.mesh.node_count()];
    for v in 0..nodes as u32 {
        zone[v as usize] = true;
        for u in g.neighbours(v) {
            zone[u as usize] = true;
        }
    }
    g.zone = Some(zone);
    for _ in 0..g.opts.adapt_rounds {
        let before = (g.stats.edge_collapses, g.stats.edge_splits);
        g.adapt();
        let changed = (g.stats.edge_collapses, g.stats.edge_splits) != before;
        g.passes();
        if !changed {
            break;
        }
    }
    let stats = g.stats.clone();
    let boundary = g.boundary.take().expect("set above");
    // Drop the nodes no tetrahedron holds, in order.
    let new_id = g.mesh.compact_nodes(0);
    let kept_boundary = new_id[..nodes].iter().filter(|v| v.is_some()).count();
    (*points, *tets) = g.mesh.into_parts();
    let mut adapted = AdaptedBoundary {
        nodes: kept_boundary,
        merged: boundary.merged.clone(),
        merged_on_edges: boundary.merged_on_edges,
        ..AdaptedBoundary::default()
    };
    for (t, x) in boundary.tris.iter().enumerate() {
        if boundary.alive[t] {
            adapted.triangles.push(x.map(|v| new_id[v as usize].expect("a live boundary triangle's nodes are kept")));
            adapted.origin.push(t as u32);
        }
    }
    (stats, adapted)
}

/// [`improve`] in two halves at once, then where they meet. The plane through the median of
/// the tetrahedra's centroids, across the axis along which they spread most, splits the grid;
/// each half (the tetrahedra whose centroid lies on its side) is improved as a grid of its own,
/// with the nodes it shares with the other half fixed as well as the boundary's — so both keep
/// their common faces, and neither changes anything the other sees — in parallel. Then the
/// whole grid has one more round of shape passes over its poor tetrahedra (cheap: the passes
/// retry only what a change may have mended; on a stretched field the adaptation there works
/// only at the shared nodes' edges, which the halves could not collapse or split). That
/// round is also why the halves' grids are better than the undivided one on stretched cases
/// (the wing–body's least metric dihedral 19.9° against 9.4° with the round limited to the
/// shared nodes' tetrahedra, docs/volume.md). Grids of fewer than
/// `min_tets` tetrahedra are improved as one. Each half's run depends only on its tetrahedra,
/// so the grid is the same whatever the number of threads. The nodes are numbered again: the
/// boundary's first (unchanged), then the shared ones, then each half's free nodes.
pub fn improve_decomposed(
    points: &mut Vec<P>,
    tets: &mut Vec<[u32; 4]>,
    fixed: usize,
    field: &SizingField,
    opts: &ImproveOptions,
) -> ImproveStats {
    if tets.len() < opts.decompose_tets.max(2) {
        return improve(points, tets, fixed, field, opts);
    }
    let centres: Vec<P> =
        tets.iter().map(|t| [0, 1, 2].map(|k| t.iter().map(|&v| points[v as usize][k]).sum::<f64>() / 4.0)).collect();
    let (axis, plane) = crate::vector::median_plane(&centres);
    // Which halves use each node: 1 the lower, 2 the upper, 3 both.
    let side: Vec<u8> = centres.iter().map(|c| if c[axis] < plane { 1 } else { 2 }).collect();
    let mut used = vec![0u8; points.len()];
    for (t, x) in tets.iter().enumerate() {
        for &v in x {
            used[v as usize] |= side[t];
        }
    }
    let held = |v: usize| v < fixed || used[v] == 3;
    // A half as a grid of its own: its held nodes first (in order), then its free ones.
    let half = |bit: u8| {
        let of: Vec<[u32; 4]> = tets.iter().zip(&side).filter(|(_, &s)| s == bit).map(|(t, _)| *t).collect();
        crate::tetmesh::part_of(points, &of, |v| held(v as usize))
    };
    let (lower, upper) = (half(1), half(2));
    let (held_of, global_of) = ([lower.held, upper.held], [lower.global, upper.global]);
    let ((lower, a), (upper, b)) = rayon::join(
        || improve_mesh(TetMesh::new(lower.points, &lower.tets), held_of[0], field, opts, false, None),
        || improve_mesh(TetMesh::new(upper.points, &upper.tets), held_of[1], field, opts, false, None),
    );
    // Number the nodes again: the boundary's, the shared ones, the lower half's free nodes, the
    // upper half's.
    let mut renumber = vec![u32::MAX; points.len()];
    let mut merged: Vec<P> = points[..fixed].to_vec();
    for (v, r) in renumber.iter_mut().enumerate() {
        if v < fixed {
            *r = v as u32;
        } else if used[v] == 3 {
            *r = merged.len() as u32;
            merged.push(points[v]);
        }
    }
    let shared = fixed..merged.len();
    let mut number: [Vec<u32>; 2] = Default::default();
    for (k, h) in [&lower, &upper].into_iter().enumerate() {
        let (held, base) = (held_of[k], merged.len() as u32);
        merged.extend_from_slice(&h.points[held..]);
        number[k] =
            (0..h.node_count() as u32)
                .map(|l| {
                    if (l as usize) < held {
                        renumber[global_of[k][l as usize] as usize]
                    } else {
                        base + l - held as u32
                    }
                })
                .collect();
    }
    let zone: Vec<bool> = (0..merged.len()).map(|v| shared.contains(&v)).collect();
    let whole = TetMesh::merge(merged, &[(&lower, &number[0]), (&upper, &number[1])]);
    let (whole, c) = improve_mesh(whole, fixed, field, opts, true, Some(zone));
    (*points, *tets) = whole.into_parts();
    let mut all = a;
    all += b;
    all += c;
    all
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cavity::Cavity;
    use crate::predicates::orient;

    #[test]
    fn quality_is_the_least_dihedral_sine() {
        // The regular tetrahedron: every dihedral angle is acos(1/3).
        let s = 1.0 / 2f64.sqrt();
        let (a, b, c, d) = ([1.0, 0.0, -s], [-1.0, 0.0, -s], [0.0, 1.0, s], [0.0, -1.0, s]);
        let (a, b) = if orient(&a, &b, &c, &d) > 0.0 { (a, b) } else { (b, a) };
        let q = quality(&a, &b, &c, &d);
        assert!((q - (1.0f64 / 3.0).acos().sin()).abs() < 1e-12, "{q}");
        // The corner tetrahedron: dihedral angles 90° (three) and acos(1/√3) (three).
        let q = quality(&[0.0; 3], &[1.0, 0.0, 0.0], &[0.0, 1.0, 0.0], &[0.0, 0.0, 1.0]);
        assert!((q - (1.0f64 / 3f64.sqrt()).acos().sin()).abs() < 1e-12, "{q}");
        // Inverted.
        assert_eq!(quality(&[0.0; 3], &[0.0, 1.0, 0.0], &[1.0, 0.0, 0.0], &[0.0, 0.0, 1.0]), -1.0);
    }

    /// A tetrahedron regular after the metric map (built by T⁻¹ from a regular one) has the
    /// regular quality in that metric, and a poor one in model space; the same in model space
    /// with the identity metric.
    #[test]
    fn metric_quality_is_the_quality_after_the_map() {
        use crate::metric::Map;
        use sizing::Size;
        let d = geometry::Vector3::new(1.0, 1.0, 0.0) / 2f64.sqrt();
        let size = Size { spacing: 0.1, secondary: 0.8, direction: d };
        let (map, m) = (Map::of(&size), Tensor::of(&size));
        let s = 1.0 / 2f64.sqrt();
        let regular = [[1.0, 0.0, -s], [-1.0, 0.0, -s], [0.0, 1.0, s], [0.0, -1.0, s]];
        let [a, b, c, e] = regular.map(|x| map.unmap(&x));
        let (a, b) = if orient(&a, &b, &c, &e) > 0.0 { (a, b) } else { (b, a) };
        let best = (1.0f64 / 3.0).acos().sin();
        assert!((quality_in(&a, &b, &c, &e, &m) - best).abs() < 1e-9, "{}", quality_in(&a, &b, &c, &e, &m));
        assert!(quality(&a, &b, &c, &e) < 0.3, "{}", quality(&a, &b, &c, &e));
        let id = Tensor([1.0, 1.0, 1.0, 0.0, 0.0, 0.0]);
        assert!((quality_in(&a, &b, &c, &e, &id) - quality(&a, &b, &c, &e)).abs() < 1e-12);
    }

    /// A pyramid over a nearly flat base quad (a valley of depth 1e-3 along p0–p3), cut by the
    /// base's flat tetrahedron p0 p1 p2 p3 and two tetrahedra to the apex: every node is on the
    /// boundary, so none can move; splitting the interior diagonal p1–p2 and lifting the new
    /// node inside mends it.
    #[test]
    fn a_flat_tetrahedron_on_boundary_nodes_is_split_away() {
        let points: Vec<P> =
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, -1e-3], [0.5, 0.5, 1.0]];
        let positive = |t: [u32; 4], p: &[P]| {
            let [a, b, c, d] = t.map(|v| p[v as usize]);
            if orient(&a, &b, &c, &d) > 0.0 {
                t
            } else {
                [t[1], t[0], t[2], t[3]]
            }
        };
        let tets: Vec<[u32; 4]> = [[0, 1, 2, 3], [0, 1, 2, 4], [1, 2, 3, 4]].map(|t| positive(t, &points)).to_vec();
        let volume = |p: &[P], t: &[[u32; 4]]| -> f64 {
            t.iter()
                .map(|x| {
                    let [a, b, c, d] = x.map(|v| p[v as usize]);
                    dot(&sub(&b, &a), &cross(&sub(&c, &a), &sub(&d, &a))) / 6.0
                })
                .sum()
        };
        let boundary = |t: &[[u32; 4]]| -> Vec<[u32; 3]> {
            let mut faces: Vec<[u32; 3]> = t
                .iter()
                .flat_map(|x| [[x[0], x[1], x[2]], [x[0], x[1], x[3]], [x[0], x[2], x[3]], [x[1], x[2], x[3]]])
                .map(|mut f| {
                    f.sort_unstable();
                    f
                })
                .collect();
            faces.sort_unstable();
            let mut once = Vec::new();
            for (k, f) in faces.iter().enumerate() {
                if (k == 0 || faces[k - 1] != *f) && faces.get(k + 1) != Some(f) {
                    once.push(*f);
                }
            }
            once
        };
        let (v0, b0) = (volume(&points, &tets), boundary(&tets));
        let worst = |p: &[P], t: &[[u32; 4]]| {
            t.iter().map(|x| x.map(|v| p[v as usize])).map(|[a, b, c, d]| quality(&a, &b, &c, &d)).fold(1.0, f64::min)
        };
        assert!(worst(&points, &tets) < 0.01);
        // (Edge removal would mend this one too — 3-2 on p1–p2 — so the split is called alone.)
        let field = uniform();
        let mut g = Grid::new(points, &tets, 5, &field);
        assert!(!g.split_edge(0, 1, None), "p0–p1 is on the boundary");
        assert!(g.split_edge(1, 2, None));
        assert_eq!(g.stats.edge_splits, 1);
        g.mesh.validate().unwrap();
        let (points, tets) = g.mesh.into_parts();
        assert_eq!((points.len(), tets.len()), (6, 6));
        // The same region: its volume and its boundary faces; every tetrahedron positive and
        // far from flat (the pyramid's own corners bound what is possible).
        assert!((volume(&points, &tets) - v0).abs() < 1e-12, "{} vs {v0}", volume(&points, &tets));
        assert_eq!(boundary(&tets), b0);
        assert!(worst(&points, &tets) > 0.2, "{}", worst(&points, &tets));
    }

    fn uniform() -> SizingField {
        SizingField::new(sizing::SizingParams::new(1.0, 1.0), Vec::new()).unwrap()
    }

    fn turned(p: &[P], t: [u32; 4]) -> [u32; 4] {
        crate::tetmesh::turned_positive(p, t)
    }

    fn volume_of(m: &TetMesh) -> f64 {
        m.volume()
    }

    fn boundary_of(m: &TetMesh) -> Vec<[u32; 3]> {
        m.boundary()
    }

    fn worst_of(g: &Grid) -> f64 {
        g.mesh.live().map(|t| g.q_of(t)).fold(f64::INFINITY, f64::min)
    }

    /// Triangle a b c on the unit circle in z = 0 (nodes 0–2), d = (0, 0, h) (3) and e below (4),
    /// as the two tetrahedra on abc.
    fn bipyramid(h: f64) -> (Vec<P>, Vec<[u32; 4]>) {
        let s = 3f64.sqrt() / 2.0;
        let p = vec![[1.0, 0.0, 0.0], [-0.5, s, 0.0], [-0.5, -s, 0.0], [0.0, 0.0, h], [0.0, 0.0, -h]];
        let t = vec![turned(&p, [0, 1, 2, 3]), turned(&p, [0, 1, 2, 4])];
        (p, t)
    }

    /// 2-3: the flat pair on abc becomes three tetrahedra about d–e; the tall pair stays (three
    /// needles about a long d–e would be worse). Taken exactly when the three's worst beats the
    /// two's.
    #[test]
    fn a_face_swap_is_taken_when_it_raises_the_worst() {
        let field = uniform();
        for (h, taken) in [(0.1, true), (1.6, false)] {
            let (p, t) = bipyramid(h);
            let three = [[0, 1, 3, 4], [1, 2, 3, 4], [2, 0, 3, 4]].map(|x| turned(&p, x));
            let q = |x: [u32; 4]| {
                let [a, b, c, d] = x.map(|v| p[v as usize]);
                quality(&a, &b, &c, &d)
            };
            let rule =
                three.iter().map(|&x| q(x)).fold(1.0, f64::min) > q(t[0]).min(q(t[1])) + ImproveOptions::default().gain;
            assert_eq!(rule, taken, "h = {h}");
            let mut g = Grid::new(p.clone(), &t, 5, &field);
            let (v0, b0, w0) = (volume_of(&g.mesh), boundary_of(&g.mesh), worst_of(&g));
            assert_eq!(g.swap_face(Tet::new(0), [0, 1, 2]), taken, "h = {h}");
            g.mesh.validate().unwrap();
            assert_eq!(g.mesh.live_count(), if taken { 3 } else { 2 });
            assert!((volume_of(&g.mesh) - v0).abs() < 1e-12);
            assert_eq!(boundary_of(&g.mesh), b0);
            assert!(worst_of(&g) >= w0);
        }
    }

    /// Edge removal on rings of 3 (the 3-2 swap) to 7: needles about a long edge a–b give way
    /// to the 2(m − 2) tetrahedra of the ring's triangulation, each joined to a and to b.
    #[test]
    fn edge_removal_replaces_rings_of_three_to_seven() {
        let field = uniform();
        for m in 3..=MAX_RING as u32 {
            let mut p: Vec<P> = (0..m)
                .map(|i| {
                    let t = std::f64::consts::TAU * i as f64 / m as f64;
                    [t.cos(), t.sin(), 0.0]
                })
                .collect();
            p.extend([[0.0, 0.0, -6.0], [0.0, 0.0, 6.0]]);
            let (a, b) = (m, m + 1);
            let t: Vec<[u32; 4]> = (0..m).map(|i| turned(&p, [i, (i + 1) % m, a, b])).collect();
            let mut g = Grid::new(p, &t, m as usize + 2, &field);
            let (v0, b0, w0) = (volume_of(&g.mesh), boundary_of(&g.mesh), worst_of(&g));
            assert!(g.remove_edge(a, b), "ring of {m}");
            g.mesh.validate().unwrap();
            assert_eq!(g.mesh.live_count(), 2 * (m as usize - 2), "ring of {m}");
            assert!(g.mesh.around(a, b).is_empty());
            assert!((volume_of(&g.mesh) - v0).abs() < 1e-9 * v0, "ring of {m}");
            assert_eq!(boundary_of(&g.mesh), b0, "ring of {m}");
            assert!(worst_of(&g) > w0 + ImproveOptions::default().gain, "ring of {m}: {} against {w0}", worst_of(&g));
        }
    }

    /// The three tetrahedra about d–e on the ring a b c: a and b share the neighbour c, but abc is
    /// no face, so merging b into a would fold two tetrahedra onto one (a c d e twice). The link
    /// condition refuses it, and the mesh's own edit would too.
    #[test]
    fn a_collapse_is_refused_where_the_link_condition_fails() {
        let field = uniform();
        let (p, _) = bipyramid(1.0);
        let t: Vec<[u32; 4]> = [[0, 1, 3, 4], [1, 2, 3, 4], [2, 0, 3, 4]].map(|x| turned(&p, x)).to_vec();
        let mut g = Grid::new(p, &t, 0, &field);
        g.metric = vec![Tensor([0.25, 0.25, 0.25, 0.0, 0.0, 0.0]); 5];
        let before = g.mesh.tets();
        assert!(!g.collapse(0, 1));
        assert_eq!(g.mesh.tets(), before);
        let folded: Vec<[u32; 4]> = g
            .mesh
            .ball(1)
            .iter()
            .filter(|&&x| !g.mesh.nodes(x).contains(&0))
            .map(|&x| g.mesh.nodes(x).map(|v| if v == 1 { 0 } else { v }))
            .collect();
        let cavity = Cavity::closed(g.mesh.ball(1).to_vec(), folded);
        assert!(g.mesh.check(&cavity).is_err());
        g.mesh.validate().unwrap();
    }

    /// The centre of an octahedron merged into a corner: its eight tetrahedra become the four
    /// about the axis through that corner — the same region, the centre unused.
    #[test]
    fn a_collapse_under_the_link_condition_re_fills_the_ball() {
        let field = uniform();
        let mut p: Vec<P> = vec![[1., 0., 0.], [-1., 0., 0.], [0., 1., 0.], [0., -1., 0.], [0., 0., 1.], [0., 0., -1.]];
        p.push([0.0, 0.0, 0.0]);
        let ring = [2u32, 4, 3, 5];
        let t: Vec<[u32; 4]> =
            (0..4).flat_map(|i| [0, 1].map(|pole| turned(&p, [6, pole, ring[i], ring[(i + 1) % 4]]))).collect();
        let mut g = Grid::new(p, &t, 6, &field);
        g.metric = vec![Tensor([0.25, 0.25, 0.25, 0.0, 0.0, 0.0]); 7];
        let (v0, b0) = (volume_of(&g.mesh), boundary_of(&g.mesh));
        assert!(g.collapse(0, 6));
        g.mesh.validate().unwrap();
        assert_eq!(g.mesh.live_count(), 4);
        assert!(g.mesh.ball(6).is_empty());
        assert!((volume_of(&g.mesh) - v0).abs() < 1e-12 && (v0 - 4.0 / 3.0).abs() < 1e-12);
        assert_eq!(boundary_of(&g.mesh), b0);
        assert_eq!(g.stats.edge_collapses, 1);
    }

    /// A free node near a corner of a dented octahedron (the −x corner pushed in to x = 0.3, so
    /// that the mean of its neighbours, x ≈ 0.22, lies outside the ball's kernel): smoothing moves
    /// it inside, raises the worst, and never inverts a tetrahedron.
    #[test]
    fn smoothing_raises_the_worst_and_never_inverts() {
        let field = uniform();
        let mut p: Vec<P> = vec![[1., 0., 0.], [0.3, 0., 0.], [0., 1., 0.], [0., -1., 0.], [0., 0., 1.], [0., 0., -1.]];
        p.push([0.95, 0.01, 0.02]);
        let ring = [2u32, 4, 3, 5];
        let t: Vec<[u32; 4]> =
            (0..4).flat_map(|i| [0, 1].map(|pole| turned(&p, [6, pole, ring[i], ring[(i + 1) % 4]]))).collect();
        let mut g = Grid::new(p, &t, 6, &field);
        g.mesh.validate().unwrap();
        let w0 = worst_of(&g);
        assert!(g.smooth(6));
        g.mesh.validate().unwrap();
        assert!(worst_of(&g) > w0 + ImproveOptions::default().gain, "{} against {w0}", worst_of(&g));
        let x = g.mesh.points[6];
        assert!(x[0] > 0.3 && x[0] < 1.0, "{x:?}");
        // Smoothing again from there keeps every tetrahedron positive.
        g.smooth(6);
        g.mesh.validate().unwrap();
    }
}
