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
//! Nodes on the model's edges — shared with another face — never go, so the faces' loops keep
//! their nodes. Nothing moves: a merged node's neighbour keeps its place, on the surface.
//!
//! A merge of `gone` into `keep` is taken (on top of the tetrahedra's own tests) when `keep`–
//! `gone` is a boundary edge of two triangles of the face, the boundary nodes joined to both
//! are exactly those triangles' third nodes (the link condition on the boundary: with the
//! tetrahedra's, it is Dey et al.'s condition on the grid closed by a vertex at infinity), no
//! triangle it makes is already a boundary triangle, and each one it makes turns by less than
//! [`MAX_TURN`] from the surface normals its nodes had before any merge.

use crate::predicates::P;
use crate::vector::{cross, dot, norm, sub};

/// A node inside a face may go when the angles at it sum to 2π within this (radians, 25°).
pub const MAX_DEFECT: f64 = 25.0 * std::f64::consts::PI / 180.0;

/// A triangle a merge makes may turn this far (radians, 25°) from the surface normals of its
/// nodes.
pub const MAX_TURN: f64 = 25.0 * std::f64::consts::PI / 180.0;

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
    /// The node lies inside one face and may be merged into a neighbour.
    movable: Vec<bool>,
    /// The unit surface normal at each node, from its triangles before any merge.
    normal: Vec<P>,
    /// The model face of each node merged away, in order.
    pub merged: Vec<u32>,
}

/// The angle at a in triangle abc.
fn angle_at(a: &P, b: &P, c: &P) -> f64 {
    let (u, v) = (sub(b, a), sub(c, a));
    norm(&cross(&u, &v)).atan2(dot(&u, &v))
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
        let mut normal = vec![[0.0; 3]; nodes];
        let mut movable = vec![false; nodes];
        for v in 0..nodes {
            let mut n = [0.0; 3];
            let mut sum = 0.0;
            let mut edges: Vec<u32> = Vec::new();
            for &t in &fan[v] {
                let x = tris[t as usize];
                let [a, b, c] = x.map(|i| points[i as usize]);
                let w = cross(&sub(&b, &a), &sub(&c, &a));
                n = [n[0] + w[0], n[1] + w[1], n[2] + w[2]];
                let k = x.iter().position(|&i| i as usize == v).unwrap_or(0);
                let (p, q) = (x[(k + 1) % 3], x[(k + 2) % 3]);
                sum += angle_at(&points[v], &points[p as usize], &points[q as usize]);
                edges.extend([p, q]);
            }
            let l = norm(&n);
            if l > 0.0 {
                normal[v] = n.map(|c| c / l);
            }
            // A closed disk: every edge at v is in exactly two of its triangles.
            edges.sort_unstable();
            let closed = !edges.is_empty() && edges.chunks(2).all(|c| c.len() == 2 && c[0] == c[1]) && {
                let mut e = edges.clone();
                e.dedup();
                e.len() * 2 == edges.len()
            };
            let one_face = fan[v].iter().all(|&t| face[t as usize] == face[fan[v][0] as usize]);
            movable[v] = !fan[v].is_empty()
                && one_face
                && closed
                && l > 0.0
                && (sum - 2.0 * std::f64::consts::PI).abs() < MAX_DEFECT;
        }
        Boundary {
            tris: tris.to_vec(),
            alive: vec![true; tris.len()],
            face: face.to_vec(),
            fan,
            movable,
            normal,
            merged: Vec::new(),
        }
    }

    /// Node v lies inside one face and may be merged into a neighbour.
    pub fn movable(&self, v: u32) -> bool {
        self.movable.get(v as usize).copied().unwrap_or(false)
    }

    /// The boundary nodes joined to v, sorted.
    fn neighbours(&self, v: u32) -> Vec<u32> {
        let mut n: Vec<u32> =
            self.fan[v as usize].iter().flat_map(|&t| self.tris[t as usize]).filter(|&u| u != v).collect();
        n.sort_unstable();
        n.dedup();
        n
    }

    /// The triangles (index, new nodes) that merging `gone` into `keep` changes, or none when
    /// the merge would not keep the boundary a surface of the model (see the module doc).
    pub fn merge_test(&self, points: &[P], keep: u32, gone: u32) -> Option<Vec<(u32, [u32; 3])>> {
        if !self.movable(gone) || keep as usize >= self.fan.len() {
            return None;
        }
        let fan = &self.fan[gone as usize];
        let on_edge: Vec<u32> = fan.iter().copied().filter(|&t| self.tris[t as usize].contains(&keep)).collect();
        if on_edge.len() != 2 || on_edge.iter().any(|&t| self.face[t as usize] != self.face[fan[0] as usize]) {
            return None;
        }
        let third = |t: u32| *self.tris[t as usize].iter().find(|&&u| u != keep && u != gone).unwrap();
        let mut opposite = [third(on_edge[0]), third(on_edge[1])];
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
            let r = q.iter().fold([0.0; 3], |s, &i| {
                let m = self.normal[i as usize];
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
        if let Some(&t) = self.fan[gone as usize].first() {
            self.merged.push(self.face[t as usize]);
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
