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
//! boundary faces are never swapped, so the boundary stays exactly the surface grid. Every
//! tetrahedron a change makes is positive by the exact `orient3d`.

use crate::predicates::{orient, P};
use crate::vector::{cross, dot, sub};

/// Tetrahedra with a least dihedral sine below this are worked on (sin 35°).
const POOR: f64 = 0.5736;

/// Passes of reconnection + smoothing.
const PASSES: usize = 6;

/// Largest ring of an edge that edge removal handles.
const MAX_RING: usize = 7;

/// Nodes whose worst tetrahedron stays below this (sin 20°) after the tries get the compass
/// search too (it moves nodes for shape alone, so it is kept to the few that need it).
const BAD: f64 = 0.342;

/// The compass search of the smoothing: first step (× the mean edge around the node) and rounds.
const COMPASS_STEP: f64 = 0.1;
const COMPASS_ROUNDS: usize = 10;

/// A change must raise the worst quality by at least this.
const GAIN: f64 = 1e-6;

/// What the improvement did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ImproveStats {
    /// 2-3 face swaps.
    pub face_swaps: usize,
    /// Edges removed (3-2, 4-4, 5-6, …).
    pub edge_removals: usize,
    /// Node moves.
    pub moves: usize,
    /// Interior edges split (at a new node, then smoothed) under tetrahedra with every node on
    /// the boundary.
    pub edge_splits: usize,
}

/// The least sine of the dihedral angles of (a, b, c, d): sin θ at edge ij = 3V·l_ij / (2 A A'),
/// A and A' the areas of the two faces that meet at the edge. Negative when not positive
/// (the exact sign decides).
pub fn quality(a: &P, b: &P, c: &P, d: &P) -> f64 {
    if orient(a, b, c, d) <= 0.0 {
        return -1.0;
    }
    let (ab, ac, ad) = (sub(b, a), sub(c, a), sub(d, a));
    let v6 = dot(&ab, &cross(&ac, &ad)); // 6V
    let (bc, bd, cd) = (sub(c, b), sub(d, b), sub(d, c));
    // Squares throughout, one root at the end: f² = |2A|², l² = |e|².
    let area2_sq = |u: &P, w: &P| {
        let n = cross(u, w);
        dot(&n, &n)
    };
    let (fa, fb, fc, fd) = (area2_sq(&bc, &bd), area2_sq(&ac, &ad), area2_sq(&ab, &ad), area2_sq(&ab, &ac));
    // Edge ij lies on the two faces not opposite i or j: e.g. ab on the faces opposite c and d.
    // With f = 2A: sin θ = 3V l / (2 A A') = (v6/2) l / (2 (f/2)(f'/2)) = v6 · l / (f f').
    let s = [
        dot(&ab, &ab) / (fc * fd),
        dot(&ac, &ac) / (fb * fd),
        dot(&ad, &ad) / (fb * fc),
        dot(&bc, &bc) / (fa * fd),
        dot(&bd, &bd) / (fa * fc),
        dot(&cd, &cd) / (fa * fb),
    ];
    v6 * s.iter().copied().fold(f64::INFINITY, f64::min).sqrt()
}

struct Grid<'a> {
    points: &'a mut Vec<P>,
    tets: &'a mut Vec<[u32; 4]>,
    ball: Vec<Vec<u32>>,
    fixed: Vec<bool>,
    free: Vec<u32>,
    stats: ImproveStats,
}

const DEAD: u32 = u32::MAX;

impl<'a> Grid<'a> {
    /// The grid of `tets` on `points`, the first `fixed` of them on the boundary.
    fn new(points: &'a mut Vec<P>, tets: &'a mut Vec<[u32; 4]>, fixed: usize) -> Grid<'a> {
        let n = points.len();
        let mut ball = vec![Vec::new(); n];
        for (t, x) in tets.iter().enumerate() {
            for v in x {
                ball[*v as usize].push(t as u32);
            }
        }
        let fixed = (0..n).map(|v| v < fixed).collect();
        Grid { points, tets, ball, fixed, free: Vec::new(), stats: ImproveStats::default() }
    }

    fn q(&self, t: [u32; 4]) -> f64 {
        let p = t.map(|v| &self.points[v as usize]);
        quality(p[0], p[1], p[2], p[3])
    }

    fn q_of(&self, t: u32) -> f64 {
        self.q(self.tets[t as usize])
    }

    /// Replace tetrahedra `old` by `new`.
    fn replace(&mut self, old: &[u32], new: &[[u32; 4]]) {
        for &t in old {
            for v in self.tets[t as usize] {
                self.ball[v as usize].retain(|&x| x != t);
            }
            self.tets[t as usize] = [DEAD; 4];
            self.free.push(t);
        }
        for n in new {
            let t = match self.free.pop() {
                Some(t) => {
                    self.tets[t as usize] = *n;
                    t
                }
                None => {
                    self.tets.push(*n);
                    self.tets.len() as u32 - 1
                }
            };
            for v in n {
                self.ball[*v as usize].push(t);
            }
        }
    }

    /// The tetrahedra around edge ab.
    fn around(&self, a: u32, b: u32) -> Vec<u32> {
        self.ball[a as usize].iter().copied().filter(|&t| self.tets[t as usize].contains(&b)).collect()
    }

    /// The other tetrahedron on face f of tetrahedron t (none on the boundary).
    fn across(&self, t: u32, f: [u32; 3]) -> Option<u32> {
        self.ball[f[0] as usize].iter().copied().find(|&u| {
            u != t && {
                let x = self.tets[u as usize];
                x.contains(&f[1]) && x.contains(&f[2])
            }
        })
    }

    /// 2-3 swap of face f of t: the two tetrahedra on it become three around the segment
    /// joining their apices.
    fn swap_face(&mut self, t: u32, f: [u32; 3]) -> bool {
        let Some(u) = self.across(t, f) else { return false };
        let tt = self.tets[t as usize];
        let tu = self.tets[u as usize];
        let d = *tt.iter().find(|v| !f.contains(v)).unwrap();
        let e = *tu.iter().find(|v| !f.contains(v)).unwrap();
        // Orient the face so that d is on its positive side.
        let [a, b, c] = f;
        let (a, b, c) = if orient(
            &self.points[a as usize],
            &self.points[b as usize],
            &self.points[c as usize],
            &self.points[d as usize],
        ) > 0.0
        {
            (a, b, c)
        } else {
            (a, c, b)
        };
        let new = [[a, b, e, d], [b, c, e, d], [c, a, e, d]];
        let old_q = self.q_of(t).min(self.q_of(u));
        let new_q = new.iter().map(|&n| self.q(n)).fold(f64::INFINITY, f64::min);
        if new_q > old_q + GAIN {
            self.replace(&[t, u], &new);
            self.stats.face_swaps += 1;
            return true;
        }
        false
    }

    /// Remove edge ab: the tetrahedra around it become the best triangulation of its ring,
    /// each triangle joined to a and to b.
    fn remove_edge(&mut self, a: u32, b: u32) -> bool {
        let around = self.around(a, b);
        let m = around.len();
        if !(3..=MAX_RING).contains(&m) {
            return false;
        }
        // The ring, in the turn where [a, b, r_i, r_{i+1}] is positive.
        let mut next = Vec::with_capacity(m);
        for &t in &around {
            let x = self.tets[t as usize];
            let o: Vec<u32> = x.iter().copied().filter(|&v| v != a && v != b).collect();
            let (u, v) = (o[0], o[1]);
            let p = |k: u32| &self.points[k as usize];
            if orient(p(a), p(b), p(u), p(v)) > 0.0 {
                next.push((u, v));
            } else {
                next.push((v, u));
            }
        }
        let mut ring = vec![next[0].0];
        while ring.len() < m {
            let last = *ring.last().unwrap();
            let Some(&(_, v)) = next.iter().find(|(u, _)| *u == last) else { return false };
            if ring.contains(&v) {
                return false;
            }
            ring.push(v);
        }
        let last = *ring.last().unwrap();
        if !next.iter().any(|&(u, v)| u == last && v == ring[0]) {
            return false; // open ring: a boundary edge
        }
        let old_q = around.iter().map(|&t| self.q_of(t)).fold(f64::INFINITY, f64::min);
        // Triangle (i, j, k), i < j < k in ring order, gives [r_i, r_j, r_k, b] and
        // [r_k, r_j, r_i, a].
        let tri_q = |i: usize, j: usize, k: usize| {
            let (ri, rj, rk) = (ring[i], ring[j], ring[k]);
            self.q([ri, rj, rk, b]).min(self.q([rk, rj, ri, a]))
        };
        // best[i][j]: the best worst quality of the polygon r_i..r_j; split[i][j] its apex.
        let mut best = [[f64::INFINITY; MAX_RING]; MAX_RING];
        let mut split = [[0usize; MAX_RING]; MAX_RING];
        #[allow(clippy::needless_range_loop)] // best[i][k] and best[k][j]: the split index
        for len in 2..m {
            for i in 0..m - len {
                let j = i + len;
                let mut bq = f64::NEG_INFINITY;
                for k in i + 1..j {
                    let v = best[i][k].min(best[k][j]).min(tri_q(i, k, j));
                    if v > bq {
                        bq = v;
                        split[i][j] = k;
                    }
                }
                best[i][j] = bq;
            }
        }
        if !(best[0][m - 1] > old_q + GAIN) || best[0][m - 1] <= 0.0 {
            return false;
        }
        let mut new = Vec::with_capacity(2 * (m - 2));
        let mut stack = vec![(0usize, m - 1)];
        while let Some((i, j)) = stack.pop() {
            if j < i + 2 {
                continue;
            }
            let k = split[i][j];
            let (ri, rk, rj) = (ring[i], ring[k], ring[j]);
            new.push([ri, rk, rj, b]);
            new.push([rj, rk, ri, a]);
            stack.push((i, k));
            stack.push((k, j));
        }
        self.replace(&around, &new);
        self.stats.edge_removals += 1;
        true
    }

    /// Reconnect around tetrahedron t: remove one of its edges or swap one of its faces when
    /// that raises the local worst quality.
    fn reconnect(&mut self, t: u32) -> bool {
        let x = self.tets[t as usize];
        if x[0] == DEAD {
            return false;
        }
        for (i, j) in [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)] {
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
    fn ring_closed(&self, a: u32, b: u32, around: &[u32]) -> bool {
        let mut others: Vec<u32> =
            around.iter().flat_map(|&t| self.tets[t as usize].into_iter().filter(move |&v| v != a && v != b)).collect();
        others.sort_unstable();
        others.chunks(2).all(|c| c.len() == 2 && c[0] == c[1]) && others.windows(3).all(|w| w[0] != w[2])
    }

    /// Split interior edge ab at its middle, a new free node, and smooth that node: the cure for
    /// a flat tetrahedron whose four nodes are all on the boundary (two boundary faces meeting at
    /// an edge that no other tetrahedron holds, over a nearly flat part of the surface), which no
    /// move and no reconnection reaches. Kept only when the worst of the new tetrahedra beats the
    /// worst of the old ones; otherwise undone.
    fn split_edge(&mut self, a: u32, b: u32) -> bool {
        let around = self.around(a, b);
        if around.len() < 3 || !self.ring_closed(a, b, &around) {
            return false;
        }
        let old: Vec<[u32; 4]> = around.iter().map(|&t| self.tets[t as usize]).collect();
        let old_q = around.iter().map(|&t| self.q_of(t)).fold(f64::INFINITY, f64::min);
        let (pa, pb) = (self.points[a as usize], self.points[b as usize]);
        let q = self.points.len() as u32;
        self.points.push([0, 1, 2].map(|k| 0.5 * (pa[k] + pb[k])));
        self.ball.push(Vec::new());
        self.fixed.push(false);
        let halves: Vec<[u32; 4]> = old
            .iter()
            .flat_map(|x| [x.map(|v| if v == b { q } else { v }), x.map(|v| if v == a { q } else { v })])
            .collect();
        self.replace(&around, &halves);
        self.smooth(q);
        let new_q = self.ball[q as usize].iter().map(|&t| self.q_of(t)).fold(f64::INFINITY, f64::min);
        if new_q > old_q + GAIN && new_q > 0.0 {
            self.stats.edge_splits += 1;
            return true;
        }
        let made = self.ball[q as usize].clone();
        self.replace(&made, &old);
        self.points.pop();
        self.ball.pop();
        self.fixed.pop();
        false
    }

    /// Move interior node v to where its worst tetrahedron is best: first among a few tries —
    /// the mean of its neighbours, the mean of the regular apices over its opposite faces, and
    /// steps towards them — then, if its worst is still below [`BAD`], by a compass search from
    /// there (steps along ±x, ±y, ±z, halved when none helps: the worst quality is not smooth,
    /// so no gradient).
    fn smooth(&mut self, v: u32) -> bool {
        if self.fixed[v as usize] {
            return false;
        }
        let ball = self.ball[v as usize].clone();
        let worst = |g: &Self| ball.iter().map(|&t| g.q_of(t)).fold(f64::INFINITY, f64::min);
        let now = worst(self);
        let home = self.points[v as usize];
        let mut mean = [0.0; 3];
        let mut apex = [0.0; 3];
        let mut n = 0.0;
        let mut scale = 0.0;
        for &t in &ball {
            let x = self.tets[t as usize];
            // The face opposite v, turned so that v is on its positive side.
            let k = x.iter().position(|&u| u == v).unwrap();
            let f = crate::predicates::inward_faces(x)[3 - k];
            let [a, b, c] = f.map(|u| self.points[u as usize]);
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
        let mut best = (now, home);
        for target in [apex, mean] {
            for w in [1.0, 0.5, 0.25] {
                let x = [0, 1, 2].map(|i| home[i] + w * (target[i] - home[i]));
                self.points[v as usize] = x;
                let q = worst(self);
                if q > best.0 + GAIN {
                    best = (q, x);
                }
            }
        }
        let mut step = COMPASS_STEP * scale / n;
        let rounds = if best.0 < BAD { COMPASS_ROUNDS } else { 0 };
        for _ in 0..rounds {
            let mut moved = false;
            for axis in 0..3 {
                for sign in [-1.0, 1.0] {
                    let mut x = best.1;
                    x[axis] += sign * step;
                    self.points[v as usize] = x;
                    let q = worst(self);
                    if q > best.0 + GAIN {
                        best = (q, x);
                        moved = true;
                    }
                }
            }
            if !moved {
                step *= 0.5;
            }
        }
        self.points[v as usize] = best.1;
        if best.1 != home {
            self.stats.moves += 1;
            return true;
        }
        false
    }
}

/// Improve the grid in place; nodes below `fixed` (the boundary) do not move. Edge splits
/// append nodes to `points`; the result has no dead entries.
pub fn improve(points: &mut Vec<P>, tets: &mut Vec<[u32; 4]>, fixed: usize) -> ImproveStats {
    let mut g = Grid::new(points, tets, fixed);
    for _ in 0..PASSES {
        let mut changed = 0;
        let poor: Vec<u32> =
            (0..g.tets.len() as u32).filter(|&t| g.tets[t as usize][0] != DEAD && g.q_of(t) < POOR).collect();
        for &t in &poor {
            if g.tets[t as usize][0] != DEAD && g.q_of(t) < POOR && g.reconnect(t) {
                changed += 1;
            }
        }
        let mut nodes: Vec<u32> = (0..g.tets.len() as u32)
            .filter(|&t| g.tets[t as usize][0] != DEAD && g.q_of(t) < POOR)
            .flat_map(|t| g.tets[t as usize])
            .collect();
        nodes.sort_unstable();
        nodes.dedup();
        for v in nodes {
            if g.smooth(v) {
                changed += 1;
            }
        }
        // Flat tetrahedra with no free node: split one of their interior edges.
        let stuck: Vec<u32> = (0..g.tets.len() as u32)
            .filter(|&t| {
                let x = g.tets[t as usize];
                x[0] != DEAD && x.iter().all(|&v| g.fixed[v as usize]) && g.q_of(t) < BAD
            })
            .collect();
        for t in stuck {
            let x = g.tets[t as usize];
            if x[0] == DEAD || g.q_of(t) >= BAD {
                continue;
            }
            for (i, j) in [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)] {
                if g.split_edge(x[i], x[j]) {
                    changed += 1;
                    break;
                }
            }
        }
        if changed == 0 {
            break;
        }
    }
    let stats = g.stats.clone();
    g.tets.retain(|x| x[0] != DEAD);
    stats
}

#[cfg(test)]
mod tests {
    use super::*;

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

    /// A pyramid over a nearly flat base quad (a valley of depth 1e-3 along p0–p3), cut by the
    /// base's flat tetrahedron p0 p1 p2 p3 and two tetrahedra to the apex: every node is on the
    /// boundary, so none can move; splitting the interior diagonal p1–p2 and lifting the new
    /// node inside mends it.
    #[test]
    fn a_flat_tetrahedron_on_boundary_nodes_is_split_away() {
        let mut points: Vec<P> =
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, -1e-3], [0.5, 0.5, 1.0]];
        let positive = |t: [u32; 4], p: &[P]| {
            let [a, b, c, d] = t.map(|v| p[v as usize]);
            if orient(&a, &b, &c, &d) > 0.0 {
                t
            } else {
                [t[1], t[0], t[2], t[3]]
            }
        };
        let mut tets: Vec<[u32; 4]> = [[0, 1, 2, 3], [0, 1, 2, 4], [1, 2, 3, 4]].map(|t| positive(t, &points)).to_vec();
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
        {
            let mut g = Grid::new(&mut points, &mut tets, 5);
            assert!(!g.split_edge(0, 1), "p0–p1 is on the boundary");
            assert!(g.split_edge(1, 2));
            assert_eq!(g.stats.edge_splits, 1);
        }
        assert_eq!((points.len(), tets.len()), (6, 6));
        // The same region: its volume and its boundary faces; every tetrahedron positive and
        // far from flat (the pyramid's own corners bound what is possible).
        assert!((volume(&points, &tets) - v0).abs() < 1e-12, "{} vs {v0}", volume(&points, &tets));
        assert_eq!(boundary(&tets), b0);
        assert!(worst(&points, &tets) > 0.2, "{}", worst(&points, &tets));
    }
}
