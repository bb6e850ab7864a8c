//! The tetrahedral mesh that the volume operators edit: nodes, tetrahedra in slots with a free
//! list, each node's ball (the tetrahedra that hold it) and each tetrahedron's four face
//! neighbours, with [`TetMesh::validate`] beside it.
//!
//! A tetrahedron is four nodes [v₀, v₁, v₂, v₃] of positive [`crate::predicates::orient`]; its
//! face i is the one opposite vᵢ, listed by [`FACES`] turned into the tetrahedron (vᵢ on its
//! positive side), and `neighbours(t)[i]` is the tetrahedron across it (none on the mesh's
//! boundary, which for the front is the front). Handles are [`Tet`]s; a removed tetrahedron's
//! slot is used again, and its generation ([`TetMesh::generation`]) changes, so that a queue of
//! handles can tell a slot it saw from a new tetrahedron in it.
//!
//! The mesh changes only through [`TetMesh::commit`] of a [`crate::cavity::Cavity`]: the
//! checks, the balls and the neighbours are kept in one place for every operator.

use std::num::NonZeroU32;

use crate::predicates::{orient_sign, P};

/// A tetrahedron's handle in a [`TetMesh`]: its slot. `Option<Tet>` is as small as a `u32`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Tet(NonZeroU32);

impl Tet {
    /// The handle of slot `i`.
    #[inline]
    pub fn new(i: usize) -> Tet {
        Tet(NonZeroU32::new(i as u32 + 1).expect("fewer than 2³² − 1 slots"))
    }

    /// The slot.
    #[inline]
    pub fn index(self) -> usize {
        self.0.get() as usize - 1
    }
}

/// Face i of a tetrahedron (opposite its node i), as node slots turned into the tetrahedron:
/// `orient(face…, vᵢ) > 0`.
pub const FACES: [[usize; 3]; 4] = [[1, 3, 2], [0, 2, 3], [0, 3, 1], [0, 1, 2]];

/// The nodes of a removed tetrahedron's slot (never a node: meshes hold fewer than 2³² − 1).
const DEAD: [u32; 4] = [u32::MAX; 4];

/// Face i of the tetrahedron on nodes `v`, turned into it.
#[inline]
pub fn face(v: [u32; 4], i: usize) -> [u32; 3] {
    FACES[i].map(|j| v[j])
}

/// The tetrahedron on nodes t turned positive (its first two nodes swapped when it is not).
pub fn turned_positive(points: &[P], t: [u32; 4]) -> [u32; 4] {
    let [a, b, c, d] = t.map(|v| &points[v as usize]);
    if orient_sign(a, b, c, d) > 0 {
        t
    } else {
        [t[1], t[0], t[2], t[3]]
    }
}

/// The face turned the other way.
#[inline]
pub fn reversed([a, b, c]: [u32; 3]) -> [u32; 3] {
    [a, c, b]
}

/// A turned face rotated to start at its least node: two turned faces are the same face seen
/// from the same side exactly when these are equal.
#[inline]
pub fn rotated([a, b, c]: [u32; 3]) -> [u32; 3] {
    if a < b && a < c {
        [a, b, c]
    } else if b < c {
        [b, c, a]
    } else {
        [c, a, b]
    }
}

/// Every tetrahedron's face neighbours: the faces bucketed by their least node (a counting
/// sort), each bucket sorted by the other two, and equal faces paired. Sequential and in slot
/// order, so the result is the mesh's alone.
fn neighbours_of(node_count: usize, tets: &[[u32; 4]]) -> Vec<[Option<Tet>; 4]> {
    let sorted = |x: [u32; 4], i: usize| {
        let mut f = face(x, i);
        f.sort_unstable();
        f
    };
    let mut start = vec![0usize; node_count + 1];
    for &x in tets {
        for i in 0..4 {
            start[sorted(x, i)[0] as usize + 1] += 1;
        }
    }
    for v in 0..node_count {
        start[v + 1] += start[v];
    }
    // (the other two nodes, the tetrahedron, the face), by least node.
    let mut entries = vec![(0u64, Tet::new(0), 0u8); start[node_count]];
    let mut next = start.clone();
    for (t, &x) in tets.iter().enumerate() {
        for i in 0..4 {
            let f = sorted(x, i);
            entries[next[f[0] as usize]] = ((u64::from(f[1]) << 32) | u64::from(f[2]), Tet::new(t), i as u8);
            next[f[0] as usize] += 1;
        }
    }
    let mut adj = vec![[None; 4]; tets.len()];
    for v in 0..node_count {
        pair_faces(&mut entries[start[v]..start[v + 1]], &mut adj);
    }
    adj
}

/// Sort `faces` (a face's key, its tetrahedron, its slot there) and join each two with the same
/// key as neighbours, both ways.
fn pair_faces<K: Copy + Ord>(faces: &mut [(K, Tet, u8)], adj: &mut [[Option<Tet>; 4]]) {
    faces.sort_unstable();
    for w in faces.windows(2).filter(|w| w[0].0 == w[1].0) {
        let ((_, t, i), (_, u, j)) = (w[0], w[1]);
        adj[t.index()][i as usize] = Some(u);
        adj[u.index()][j as usize] = Some(t);
    }
}

/// Each node's ball: the tetrahedra that hold it, in slot order (counted first, so that each
/// list is allocated once at its size).
fn balls_of(node_count: usize, tets: &[[u32; 4]]) -> Vec<Vec<Tet>> {
    let mut count = vec![0u32; node_count];
    tets.iter().flatten().for_each(|&v| count[v as usize] += 1);
    let mut ball: Vec<Vec<Tet>> = count.iter().map(|&c| Vec::with_capacity(c as usize)).collect();
    for (t, x) in tets.iter().enumerate() {
        for &v in x {
            ball[v as usize].push(Tet::new(t));
        }
    }
    ball
}

/// The nodes, tetrahedra, balls and face neighbours of a tetrahedral mesh.
#[derive(Clone, Debug, Default)]
pub struct TetMesh {
    /// The nodes' positions. Moving a node changes no combinatorics; whether its tetrahedra stay
    /// positive is the mover's test (and [`TetMesh::validate`]'s).
    pub points: Vec<P>,
    cells: Vec<[u32; 4]>,
    adj: Vec<[Option<Tet>; 4]>,
    generation: Vec<u32>,
    free: Vec<Tet>,
    ball: Vec<Vec<Tet>>,
    /// Whether the balls are kept ([`TetMesh::without_balls`]: not, for a Delaunay
    /// tetrahedralisation, which walks the neighbours alone).
    pub(crate) balls: bool,
    /// Whether freed slots are used again ([`TetMesh::in_order`]: not, for the front).
    reuse: bool,
    pub(crate) scratch: crate::cavity::Scratch,
}

impl TetMesh {
    /// The mesh of `tets` on `points`: tetrahedron k in slot k, each ball in slot order, the
    /// neighbours found through the balls.
    pub fn new(points: Vec<P>, tets: &[[u32; 4]]) -> TetMesh {
        let ball = balls_of(points.len(), tets);
        let adj = neighbours_of(points.len(), tets);
        let generation = vec![0; tets.len()];
        let free = Vec::new();
        let cells = tets.to_vec();
        TetMesh { points, cells, adj, generation, free, ball, balls: true, reuse: true, scratch: Default::default() }
    }

    /// The mesh with every new tetrahedron in a new slot: the slots are then in the order the
    /// tetrahedra were made (the front's, so that the grid's numbering follows its advance and
    /// the improvement meets neighbours together), freed slots staying empty.
    pub fn in_order(mut self) -> TetMesh {
        self.reuse = false;
        self
    }

    /// [`TetMesh::new`] that keeps no balls: only closed cavities may then be committed, and
    /// [`TetMesh::ball`] and what uses it (edges, node neighbours) are not to be asked.
    pub fn without_balls(points: Vec<P>, tets: &[[u32; 4]]) -> TetMesh {
        let mut m = TetMesh::new(points, tets);
        m.ball = Vec::new();
        m.balls = false;
        m
    }

    /// Number of nodes.
    #[inline]
    pub fn node_count(&self) -> usize {
        self.points.len()
    }

    /// Number of slots (live and free).
    #[inline]
    pub fn slots(&self) -> usize {
        self.cells.len()
    }

    /// Number of live tetrahedra.
    #[inline]
    pub fn live_count(&self) -> usize {
        self.cells.len() - self.free.len()
    }

    /// Slot `t` holds a tetrahedron.
    #[inline]
    pub fn is_live(&self, t: Tet) -> bool {
        self.cells[t.index()] != DEAD
    }

    /// The nodes of live tetrahedron `t`.
    #[inline]
    pub fn nodes(&self, t: Tet) -> [u32; 4] {
        debug_assert!(self.is_live(t), "{t:?} is live");
        self.cells[t.index()]
    }

    /// The nodes of `t` when it is live.
    #[inline]
    pub fn get(&self, t: Tet) -> Option<[u32; 4]> {
        let x = self.cells[t.index()];
        (x != DEAD).then_some(x)
    }

    /// The generation of slot `t`: it changes whenever the slot holds a new tetrahedron.
    #[inline]
    pub fn generation(&self, t: Tet) -> u32 {
        self.generation[t.index()]
    }

    /// The tetrahedra across the faces of `t` ([`FACES`] order).
    #[inline]
    pub fn neighbours(&self, t: Tet) -> [Option<Tet>; 4] {
        self.adj[t.index()]
    }

    /// The tetrahedra that hold node v, in the order they were made.
    #[inline]
    pub fn ball(&self, v: u32) -> &[Tet] {
        debug_assert!(self.balls, "the mesh keeps its balls");
        &self.ball[v as usize]
    }

    /// The live tetrahedra, in slot order.
    pub fn live(&self) -> impl Iterator<Item = Tet> + '_ {
        (0..self.cells.len()).filter(|&t| self.cells[t] != DEAD).map(Tet::new)
    }

    /// The tetrahedra around edge ab, in the order of a's ball.
    pub fn around(&self, a: u32, b: u32) -> Vec<Tet> {
        self.ball(a).iter().copied().filter(|&t| self.cells[t.index()].contains(&b)).collect()
    }

    /// The live tetrahedron that holds face f turned into it, and the face's slot there.
    pub fn holder(&self, f: [u32; 3]) -> Option<(Tet, usize)> {
        let want = rotated(f);
        self.ball(f[0]).iter().find_map(|&t| {
            let x = self.cells[t.index()];
            (0..4).find(|&i| rotated(face(x, i)) == want).map(|i| (t, i))
        })
    }

    /// The nodes joined to v by an edge, sorted.
    pub fn node_neighbours(&self, v: u32) -> Vec<u32> {
        let mut n: Vec<u32> = self.ball(v).iter().flat_map(|&t| self.cells[t.index()]).filter(|&u| u != v).collect();
        n.sort_unstable();
        n.dedup();
        n
    }

    /// A new node at x, in no tetrahedron yet.
    pub fn add_node(&mut self, x: P) -> u32 {
        self.points.push(x);
        if self.balls {
            self.ball.push(Vec::new());
        }
        self.points.len() as u32 - 1
    }

    /// Drop the last node, which no tetrahedron holds.
    pub fn pop_node(&mut self) {
        debug_assert!(!self.balls || self.ball.last().is_some_and(Vec::is_empty), "the last node is unused");
        self.points.pop();
        self.ball.pop();
    }

    /// A slot for tetrahedron x: the last freed one (unless [`TetMesh::in_order`]), else a new
    /// one.
    pub(crate) fn place(&mut self, x: [u32; 4]) -> Tet {
        let reused = if self.reuse { self.free.pop() } else { None };
        let t = match reused {
            Some(t) => t,
            None => {
                self.cells.push(DEAD);
                self.adj.push([None; 4]);
                self.generation.push(0);
                Tet::new(self.cells.len() - 1)
            }
        };
        let i = t.index();
        self.cells[i] = x;
        self.adj[i] = [None; 4];
        self.generation[i] = self.generation[i].wrapping_add(1);
        if self.balls {
            for v in x {
                self.ball[v as usize].push(t);
            }
        }
        t
    }

    /// Empty slot t: out of its nodes' balls, and with `unlink` out of its neighbours' lists
    /// (a sealed cavity's commit joins every one of those faces again, so it need not).
    pub(crate) fn vacate(&mut self, t: Tet, unlink: bool) {
        let i = t.index();
        let x = self.cells[i];
        if self.balls {
            for v in x {
                self.ball[v as usize].retain(|&u| u != t);
            }
        }
        for n in self.adj[i].into_iter().flatten().filter(|_| unlink) {
            for s in self.adj[n.index()].iter_mut() {
                if *s == Some(t) {
                    *s = None;
                }
            }
        }
        self.cells[i] = DEAD;
        self.adj[i] = [None; 4];
        self.free.push(t);
    }

    /// Join face i of t and face j of n (both ways).
    #[inline]
    pub(crate) fn join(&mut self, t: Tet, i: usize, n: Tet, j: usize) {
        self.adj[t.index()][i] = Some(n);
        self.adj[n.index()][j] = Some(t);
    }

    /// The sum of the live tetrahedra's volumes (exact signs, float magnitudes).
    pub fn volume(&self) -> f64 {
        self.live()
            .map(|t| {
                let [a, b, c, d] = self.nodes(t).map(|v| &self.points[v as usize]);
                crate::predicates::orient(a, b, c, d) / 6.0
            })
            .sum()
    }

    /// The faces without a neighbour (the mesh's boundary), turned into the mesh, [`rotated`]
    /// and sorted.
    pub fn boundary(&self) -> Vec<[u32; 3]> {
        let mut out: Vec<[u32; 3]> = self
            .live()
            .flat_map(|t| {
                (0..4).filter(move |&i| self.adj[t.index()][i].is_none()).map(move |i| rotated(face(self.nodes(t), i)))
            })
            .collect();
        out.sort_unstable();
        out
    }

    /// The live tetrahedra in slot order and the nodes, for the files.
    pub fn into_parts(self) -> (Vec<P>, Vec<[u32; 4]>) {
        let tets = self.cells.into_iter().filter(|x| *x != DEAD).collect();
        (self.points, tets)
    }

    /// The live tetrahedra in slot order.
    pub fn tets(&self) -> Vec<[u32; 4]> {
        self.cells.iter().copied().filter(|x| *x != DEAD).collect()
    }

    /// The mesh less the nodes no tetrahedron holds (the first `keep` are kept whatever), the
    /// others numbered again in order; returns each old node's new number (`None`: dropped).
    pub fn compact_nodes(&mut self, keep: usize) -> Vec<Option<u32>> {
        assert!(self.balls, "a node's use is read from its ball");
        let mut new_id = vec![None; self.points.len()];
        let mut kept = 0usize;
        for (v, id) in new_id.iter_mut().enumerate() {
            if v < keep || !self.ball[v].is_empty() {
                *id = Some(kept as u32);
                self.points[kept] = self.points[v];
                self.ball.swap(kept, v);
                kept += 1;
            }
        }
        self.points.truncate(kept);
        self.ball.truncate(kept);
        for x in self.cells.iter_mut().filter(|x| **x != DEAD) {
            *x = x.map(|v| new_id[v as usize].expect("a held node is kept"));
        }
        new_id
    }

    /// The sub-mesh of the tetrahedra `tets` (in that order), numbered as [`part_of`] does.
    pub fn extract(&self, tets: &[Tet], first: impl Fn(u32) -> bool) -> SubMesh {
        let cells: Vec<[u32; 4]> = tets.iter().map(|&t| self.nodes(t)).collect();
        let part = part_of(&self.points, &cells, first);
        SubMesh { mesh: TetMesh::new(part.points, &part.tets), global: part.global, held: part.held }
    }

    /// The mesh of the parts' live tetrahedra (part after part, each in slot order) on `points`,
    /// part k's node l being node `number[k][l]`: the parts' own neighbours kept, and their faces
    /// without one matched across the parts — the decomposed passes' halves joined again
    /// without matching every face.
    pub fn merge(points: Vec<P>, parts: &[(&TetMesh, &[u32])]) -> TetMesh {
        let mut cells = Vec::new();
        let mut adj = Vec::new();
        // (the face's sorted nodes, the new tetrahedron, the face) of the faces without a
        // neighbour in their part.
        let mut open: Vec<([u32; 3], Tet, u8)> = Vec::new();
        for &(part, number) in parts {
            let base = cells.len();
            let mut slot = vec![None; part.slots()];
            for (k, t) in part.live().enumerate() {
                slot[t.index()] = Some(Tet::new(base + k));
            }
            for t in part.live() {
                let x = part.nodes(t).map(|v| number[v as usize]);
                let n = part.neighbours(t).map(|n| n.and_then(|n| slot[n.index()]));
                for i in (0..4).filter(|&i| n[i].is_none()) {
                    let mut f = face(x, i);
                    f.sort_unstable();
                    open.push((f, Tet::new(cells.len()), i as u8));
                }
                cells.push(x);
                adj.push(n);
            }
        }
        pair_faces(&mut open, &mut adj);
        let ball = balls_of(points.len(), &cells);
        let generation = vec![0; cells.len()];
        TetMesh {
            points,
            cells,
            adj,
            generation,
            free: Vec::new(),
            ball,
            balls: true,
            reuse: true,
            scratch: Default::default(),
        }
    }

    /// Check the combinatorics and the geometry: every ball lists exactly the live tetrahedra
    /// that hold its node; every face's neighbour holds the same face turned the other way and
    /// names this tetrahedron back; a face without a neighbour is held by no other tetrahedron;
    /// every tetrahedron has four distinct nodes and is positive (exact `orient3d`).
    pub fn validate(&self) -> Result<(), String> {
        for t in self.live() {
            let x = self.nodes(t);
            if x.iter().any(|&v| v as usize >= self.points.len()) {
                return Err(format!("{t:?} {x:?} names a node past the last ({})", self.points.len()));
            }
            if (0..4).any(|i| x[i + 1..].contains(&x[i])) {
                return Err(format!("{t:?} {x:?} repeats a node"));
            }
            let p = x.map(|v| &self.points[v as usize]);
            if orient_sign(p[0], p[1], p[2], p[3]) <= 0 {
                return Err(format!("{t:?} {x:?} is not positive"));
            }
            for v in x.into_iter().filter(|_| self.balls) {
                if !self.ball[v as usize].contains(&t) {
                    return Err(format!("the ball of node {v} misses {t:?}"));
                }
            }
            for i in 0..4 {
                self.validate_face(t, i)?;
            }
        }
        for (v, b) in self.ball.iter().enumerate() {
            if let Some(t) = b.iter().find(|&&t| !self.is_live(t) || !self.cells[t.index()].contains(&(v as u32))) {
                return Err(format!("the ball of node {v} lists {t:?}, which does not hold it"));
            }
        }
        Ok(())
    }

    fn validate_face(&self, t: Tet, i: usize) -> Result<(), String> {
        let f = face(self.nodes(t), i);
        let back = rotated(reversed(f));
        match self.adj[t.index()][i] {
            Some(n) if !self.is_live(n) => Err(format!("{t:?} face {i} has a removed neighbour {n:?}")),
            Some(n) => {
                let y = self.nodes(n);
                match (0..4).find(|&j| rotated(face(y, j)) == back) {
                    Some(j) if self.adj[n.index()][j] == Some(t) => Ok(()),
                    Some(_) => Err(format!("{n:?} does not name {t:?} back across face {f:?}")),
                    None => Err(format!("{t:?} face {f:?}: the neighbour {n:?} {y:?} does not hold it turned back")),
                }
            }
            None if !self.balls => Ok(()),
            None => {
                let other = self.ball(f[0]).iter().find(|&&u| {
                    u != t && {
                        let y = self.cells[u.index()];
                        f.iter().all(|v| y.contains(v))
                    }
                });
                match other {
                    Some(u) => Err(format!("{t:?} face {f:?} has no neighbour but {u:?} holds it")),
                    None => Ok(()),
                }
            }
        }
    }
}

/// Tetrahedra `tets` (on `points`) as a grid of their own: [`part_of`].
#[derive(Clone, Debug, Default)]
pub struct Part {
    /// Its nodes' positions.
    pub points: Vec<P>,
    /// Its tetrahedra, on its own nodes.
    pub tets: Vec<[u32; 4]>,
    /// Each of its nodes' number in the whole.
    pub global: Vec<u32>,
    /// How many of its nodes came first.
    pub held: usize,
}

/// The tetrahedra `tets` on `points` numbered on their own: their nodes, those `first` says
/// first and then the others, each group in node order (the decomposed passes' halves).
pub fn part_of(points: &[P], tets: &[[u32; 4]], first: impl Fn(u32) -> bool) -> Part {
    let mut used = vec![false; points.len()];
    tets.iter().flatten().for_each(|&v| used[v as usize] = true);
    let mut global: Vec<u32> = (0..points.len() as u32).filter(|&v| used[v as usize] && first(v)).collect();
    let held = global.len();
    global.extend((0..points.len() as u32).filter(|&v| used[v as usize] && !first(v)));
    let mut local = vec![u32::MAX; points.len()];
    for (l, &g) in global.iter().enumerate() {
        local[g as usize] = l as u32;
    }
    Part {
        points: global.iter().map(|&g| points[g as usize]).collect(),
        tets: tets.iter().map(|t| t.map(|v| local[v as usize])).collect(),
        global,
        held,
    }
}

/// A part of a [`TetMesh`] as a mesh of its own: [`TetMesh::extract`].
#[derive(Clone, Debug, Default)]
pub struct SubMesh {
    /// The part.
    pub mesh: TetMesh,
    /// Each of its nodes' number in the whole.
    pub global: Vec<u32>,
    /// How many of its nodes came first (the `first` of [`TetMesh::extract`]).
    pub held: usize,
}
