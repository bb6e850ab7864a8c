//! The boundary's triangles while the adaptation merges boundary nodes: on a field stretched
//! past [`sizing::FRONT_RATIO`] the surface grid and the front are made with the ratio held
//! there, so the boundary's triangles are too short along the stretching; the adaptation then
//! collapses the short boundary edges too (MMG3D adapts its surface with its volume, Dobrzynski
//! & Frey 2008), and this module keeps the boundary's triangles, says which nodes may go and
//! which merges keep the boundary a surface of the model.
//!
//! A node may be merged into a neighbour along the boundary when it lies inside one model face:
//! its boundary triangles are all on that face and close a disk around it, and the face is
//! smooth there (the angles at the node sum to 360° within [`MAX_DEFECT`]: not a cone's apex).
//! A node on a model edge between two faces may go only along the edge, where the edge turns
//! less than [`MAX_TURN`] at it; corners, apices, open edges and kinks stay, so the faces'
//! loops keep their shape. A merged node's neighbour keeps its place, on the surface. A node
//! inside a face whose fan is planar may also slide in that plane ([`Boundary::slide_plane`]):
//! on a plane face (a symmetry plane, a far-field box) every point of the plane near the node
//! is on the face; nodes on curved faces do not move.
//!
//! A merge of `gone` into `keep` is taken (on top of the tetrahedra's own tests) when `keep`–
//! `gone` is a boundary edge of two triangles (of the face, or one on each face along a model
//! edge, the new segment then within [`MAX_TURN`] of the two it replaces), the boundary nodes
//! joined to both are exactly those triangles' third nodes (the link condition on the
//! boundary: with the tetrahedra's, it is Dey et al.'s condition on the grid closed by a vertex
//! at infinity), no triangle it makes is already a boundary triangle, and each one it makes
//! turns by less than [`MAX_TURN`] from the surface normals its nodes had before any merge.

use crate::predicates::P;
use crate::vector::{cross, dot, norm, sub};

/// A node inside a face may go when the angles at it sum to 2π within this (radians, 25°).
pub const MAX_DEFECT: f64 = 25.0 * std::f64::consts::PI / 180.0;

/// A triangle a merge makes may turn this far (radians, 25°) from the surface normals of its
/// nodes; a node on a model edge may go where the edge turns less than this at it (and the new
/// segment then turns less than this from the two it replaces).
pub const MAX_TURN: f64 = 25.0 * std::f64::consts::PI / 180.0;

/// A node's fan is planar when every node of it lies within this fraction of the fan's longest
/// edge from the plane through the node along its face normal (rounding only: a fan on a
/// plane face is planar to about 10⁻¹⁶, one on a curved face off by its chordal height).
pub const PLANAR: f64 = 1e-10;

/// What a boundary node may do.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    /// It stays: a corner of the model, an apex, an open edge.
    Fixed,
    /// Inside one face: it may merge into any neighbour on the face.
    Face,
    /// On a model edge between two faces, smooth there: it may merge into its neighbours along
    /// the edge.
    Curve,
}

/// The boundary of a tetrahedral grid whose boundary nodes are its first `fan.len()`.
pub(crate) struct Boundary {
    /// The triangles, turned out of the domain.
    pub tris: Vec<[u32; 3]>,
    /// False for a triangle a merge took away.
    pub alive: Vec<bool>,
    /// The model face of each triangle.
    face: Vec<u32>,
    /// The live triangles at each boundary node.
    fan: Vec<Vec<u32>>,
    kind: Vec<Kind>,
    /// The unit surface normal at each node on each of its faces, from its triangles before
    /// any merge.
    normal: Vec<Vec<(u32, P)>>,
    /// The model face of each node merged away from inside a face, in order.
    pub merged: Vec<u32>,
    /// Nodes merged away along model edges.
    pub merged_on_edges: usize,
}

/// The angle at a in triangle abc.
fn angle_at(a: &P, b: &P, c: &P) -> f64 {
    let (u, v) = (sub(b, a), sub(c, a));
    norm(&cross(&u, &v)).atan2(dot(&u, &v))
}

/// The angle between the directions of u and v.
fn turn(u: &P, v: &P) -> f64 {
    norm(&cross(u, v)).atan2(dot(u, v))
}

impl Boundary {
    /// The boundary of `tris` (on `points`, the first `nodes` of them on the boundary) with
    /// their model faces.
    pub fn new(points: &[P], nodes: usize, tris: &[[u32; 3]], face: &[u32]) -> Boundary {
        let mut fan: Vec<Vec<u32>> = vec![Vec::new(); nodes];
        for (t, x) in tris.iter().enumerate() {
            for &v in x {
                fan[v as usize].push(t as u32);
            }
        }
        let mut b = Boundary {
            tris: tris.to_vec(),
            alive: vec![true; tris.len()],
            face: face.to_vec(),
            fan,
            kind: vec![Kind::Fixed; nodes],
            normal: vec![Vec::new(); nodes],
            merged: Vec::new(),
            merged_on_edges: 0,
        };
        for v in 0..nodes as u32 {
            let mut sum = 0.0;
            let mut edges: Vec<u32> = Vec::new();
            let mut normal: Vec<(u32, P)> = Vec::new();
            for &t in &b.fan[v as usize] {
                let x = tris[t as usize];
                let [p0, p1, p2] = x.map(|i| points[i as usize]);
                let w = cross(&sub(&p1, &p0), &sub(&p2, &p0));
                match normal.iter_mut().find(|(f, _)| *f == face[t as usize]) {
                    Some((_, n)) => *n = [n[0] + w[0], n[1] + w[1], n[2] + w[2]],
                    None => normal.push((face[t as usize], w)),
                }
                let k = x.iter().position(|&i| i == v).unwrap_or(0);
                let (p, q) = (x[(k + 1) % 3], x[(k + 2) % 3]);
                sum += angle_at(&points[v as usize], &points[p as usize], &points[q as usize]);
                edges.extend([p, q]);
            }
            let flat = normal.iter().all(|(_, n)| norm(n) > 0.0);
            for (_, n) in normal.iter_mut() {
                let l = norm(n);
                *n = n.map(|c| c / l);
            }
            // A closed disk: every edge at v is in exactly two of its triangles.
            edges.sort_unstable();
            let closed = !edges.is_empty() && edges.chunks(2).all(|c| c.len() == 2 && c[0] == c[1]) && {
                let mut e = edges.clone();
                e.dedup();
                e.len() * 2 == edges.len()
            };
            let kind = if !closed || !flat {
                Kind::Fixed
            } else if normal.len() == 1 && (sum - 2.0 * std::f64::consts::PI).abs() < MAX_DEFECT {
                Kind::Face
            } else if normal.len() == 2 {
                match b.curve_neighbours(v)[..] {
                    [a, c] => {
                        let (pa, pv, pc) = (points[a as usize], points[v as usize], points[c as usize]);
                        if turn(&sub(&pv, &pa), &sub(&pc, &pv)) < MAX_TURN {
                            Kind::Curve
                        } else {
                            Kind::Fixed
                        }
                    }
                    _ => Kind::Fixed,
                }
            } else {
                Kind::Fixed
            };
            b.kind[v as usize] = kind;
            b.normal[v as usize] = normal;
        }
        b
    }

    /// The number of boundary nodes (the grid's first).
    pub fn nodes(&self) -> usize {
        self.fan.len()
    }

    /// Node v may be merged into a neighbour.
    pub fn movable(&self, v: u32) -> bool {
        self.kind.get(v as usize).is_some_and(|&k| k != Kind::Fixed)
    }

    /// The unit normal of the plane node v may slide in, with v's boundary neighbours: v is
    /// inside one face and its fan is planar ([`PLANAR`]); none otherwise. A move within the
    /// plane keeps v on the model's face while its fan's triangles keep their orientation,
    /// which the tetrahedra standing on them check (a triangle turned over in the plane turns
    /// its tetrahedron inside out).
    pub fn slide_plane(&self, points: &[P], v: u32) -> Option<(P, Vec<u32>)> {
        if self.kind.get(v as usize) != Some(&Kind::Face) {
            return None;
        }
        let n = self.normal[v as usize].first()?.1;
        let pv = points[v as usize];
        let around = self.neighbours(v);
        let (mut off, mut longest) = (0.0f64, 0.0f64);
        for &u in &around {
            let e = sub(&points[u as usize], &pv);
            off = off.max(dot(&e, &n).abs());
            longest = longest.max(norm(&e));
        }
        (longest > 0.0 && off <= PLANAR * longest).then_some((n, around))
    }

    /// The boundary nodes joined to v, sorted.
    fn neighbours(&self, v: u32) -> Vec<u32> {
        let mut n: Vec<u32> =
            self.fan[v as usize].iter().flat_map(|&t| self.tris[t as usize]).filter(|&u| u != v).collect();
        n.sort_unstable();
        n.dedup();
        n
    }

    /// The nodes joined to v by a model edge's segment (its two triangles on different
    /// faces), sorted.
    fn curve_neighbours(&self, v: u32) -> Vec<u32> {
        self.neighbours(v)
            .into_iter()
            .filter(|&u| {
                let mut faces = self.fan[v as usize]
                    .iter()
                    .filter(|&&t| self.tris[t as usize].contains(&u))
                    .map(|&t| self.face[t as usize]);
                let first = faces.next();
                faces.any(|f| Some(f) != first)
            })
            .collect()
    }

    /// The triangles (index, new nodes) that merging `gone` into `keep` changes, or none when
    /// the merge would not keep the boundary a surface of the model (see the module doc).
    pub fn merge_test(&self, points: &[P], keep: u32, gone: u32) -> Option<Vec<(u32, [u32; 3])>> {
        let kind = *self.kind.get(gone as usize)?;
        if kind == Kind::Fixed || keep as usize >= self.fan.len() {
            return None;
        }
        let fan = &self.fan[gone as usize];
        let on_edge: Vec<u32> = fan.iter().copied().filter(|&t| self.tris[t as usize].contains(&keep)).collect();
        if on_edge.len() != 2 {
            return None;
        }
        if kind == Kind::Face && on_edge.iter().any(|&t| self.face[t as usize] != self.face[fan[0] as usize]) {
            return None;
        }
        if kind == Kind::Curve {
            // Along the edge only, and where it turns little: the new segment keep–other
            // replaces keep–gone–other.
            let along = self.curve_neighbours(gone);
            let [a, c] = along[..] else { return None };
            let other = if a == keep {
                c
            } else if c == keep {
                a
            } else {
                return None;
            };
            let (pk, pg, po) = (points[keep as usize], points[gone as usize], points[other as usize]);
            let chord = sub(&po, &pk);
            if turn(&sub(&pg, &pk), &chord) >= MAX_TURN || turn(&chord, &sub(&po, &pg)) >= MAX_TURN {
                return None;
            }
            // And the edge still turns less than that at keep and at other where it is smooth
            // (repeated merges must not coarsen a curved edge past the bound).
            for (at, from_gone, p_at) in [(keep, true, pk), (other, false, po)] {
                if self.kind[at as usize] != Kind::Curve {
                    continue;
                }
                let Some(&beyond) = self.curve_neighbours(at).iter().find(|&&u| u != gone) else { continue };
                let pb = points[beyond as usize];
                // Along the edge: beyond → keep → other, or keep → other → beyond.
                let (inward, outward) = if from_gone { (sub(&p_at, &pb), chord) } else { (chord, sub(&pb, &p_at)) };
                if turn(&inward, &outward) >= MAX_TURN {
                    return None;
                }
            }
        }
        let third = |t: u32| self.tris[t as usize].iter().copied().find(|&u| u != keep && u != gone);
        let mut opposite = [third(on_edge[0])?, third(on_edge[1])?];
        opposite.sort_unstable();
        let nk = self.neighbours(keep);
        let common: Vec<u32> =
            self.neighbours(gone).into_iter().filter(|&u| u != keep && nk.binary_search(&u).is_ok()).collect();
        if common != opposite {
            return None;
        }
        let key = |x: [u32; 3]| {
            let mut k = x;
            k.sort_unstable();
            k
        };
        let existing: Vec<[u32; 3]> = self.fan[keep as usize].iter().map(|&t| key(self.tris[t as usize])).collect();
        let mut changed = Vec::new();
        for &t in fan {
            let x = self.tris[t as usize];
            if x.contains(&keep) {
                continue;
            }
            let q = x.map(|u| if u == gone { keep } else { u });
            if existing.contains(&key(q)) {
                return None;
            }
            let [a, b, c] = q.map(|i| points[i as usize]);
            let n = cross(&sub(&b, &a), &sub(&c, &a));
            let f = self.face[t as usize];
            let r = q.iter().fold([0.0; 3], |s, &i| {
                let m = self.normal[i as usize].iter().find(|(g, _)| *g == f).map_or([0.0; 3], |x| x.1);
                [s[0] + m[0], s[1] + m[1], s[2] + m[2]]
            });
            if !(dot(&n, &r) > MAX_TURN.cos() * norm(&n) * norm(&r)) {
                return None;
            }
            changed.push((t, q));
        }
        Some(changed)
    }

    /// Merge `gone` into `keep`, with the `changed` triangles of [`Boundary::merge_test`].
    pub fn merge(&mut self, keep: u32, gone: u32, changed: &[(u32, [u32; 3])]) {
        match (self.kind[gone as usize], self.fan[gone as usize].first()) {
            (Kind::Face, Some(&t)) => self.merged.push(self.face[t as usize]),
            _ => self.merged_on_edges += 1,
        }
        for &t in &self.fan[gone as usize].clone() {
            let x = self.tris[t as usize];
            if x.contains(&keep) {
                self.alive[t as usize] = false;
                for u in x {
                    if u != gone {
                        self.fan[u as usize].retain(|&s| s != t);
                    }
                }
            }
        }
        for &(t, q) in changed {
            self.tris[t as usize] = q;
            self.fan[keep as usize].push(t);
        }
        self.fan[gone as usize].clear();
    }
}
