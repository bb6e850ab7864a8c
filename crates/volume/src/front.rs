//! The front: the oriented triangles that separate the meshed region from the unmeshed one.
//!
//! A front face [a, b, c] has the unmeshed region on its positive side (see
//! [`crate::predicates::orient`]). Faces are found by their node set (a hash map), by place (an
//! octree of their boxes, [`crate::boxtree`]) and by turn (a heap on (class, size), smallest first, after Löhner &
//! Parikh 1988). A face that fails is queued again with a higher class; the class is carried by
//! the face so that a reopened region starts afresh.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

use crate::boxtree::BoxTree;
use crate::predicates::P;

/// A face of the front.
#[derive(Clone, Copy, Debug)]
pub struct Face {
    /// Nodes, the unmeshed side positive.
    pub nodes: [u32; 3],
    /// Failure class (0: never failed).
    pub class: u8,
    /// Still on the front.
    pub alive: bool,
}

/// A live face found by place: its id, nodes and box.
#[derive(Clone, Copy, Debug)]
pub struct Near {
    /// The face's id.
    pub id: u32,
    /// Its nodes, the unmeshed side positive.
    pub nodes: [u32; 3],
    /// Its box: lowest corner.
    pub lo: P,
    /// Its box: highest corner.
    pub hi: P,
}

impl Near {
    /// Its box meets the box [lo, hi].
    #[inline]
    pub fn meets(&self, lo: &P, hi: &P) -> bool {
        (0..3).all(|k| self.lo[k] <= hi[k] && self.hi[k] >= lo[k])
    }
}

/// The node set of a face as a key.
#[inline]
pub fn key(mut f: [u32; 3]) -> [u32; 3] {
    f.sort_unstable();
    f
}

/// What adding a face did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Added {
    /// A new front face.
    Opened(u32),
    /// The same face was on the front the other way round: both sides are meshed now, it left.
    Closed,
}

/// The front.
pub struct Front {
    faces: Vec<Face>,
    by_nodes: HashMap<[u32; 3], u32>,
    tree: BoxTree<[u32; 3]>,
    heap: BinaryHeap<Reverse<(u8, u64, u32)>>,
    live: usize,
}

/// The box of a triangle: lowest and highest corners.
pub fn bbox(p: [&P; 3]) -> (P, P) {
    let lo = [0, 1, 2].map(|k| p[0][k].min(p[1][k]).min(p[2][k]));
    let hi = [0, 1, 2].map(|k| p[0][k].max(p[1][k]).max(p[2][k]));
    (lo, hi)
}

fn area2(p: [&P; 3]) -> f64 {
    let u = [p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]];
    let v = [p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]];
    let n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
    n[0] * n[0] + n[1] * n[1] + n[2] * n[2]
}

impl Front {
    /// An empty front for a region whose nodes lie about `points` (the index's root cube holds
    /// them; faces beyond it are found all the same).
    pub fn around(points: &[P]) -> Front {
        Front {
            faces: Vec::new(),
            by_nodes: HashMap::new(),
            tree: BoxTree::around(points),
            heap: BinaryHeap::new(),
            live: 0,
        }
    }

    /// Faces on the front now.
    pub fn len(&self) -> usize {
        self.live
    }

    /// No face left: the region is meshed.
    pub fn is_empty(&self) -> bool {
        self.live == 0
    }

    /// The faces on the front now, in the order they joined it.
    pub fn live(&self) -> impl Iterator<Item = &Face> {
        self.faces.iter().filter(|f| f.alive)
    }

    /// Face `id`.
    pub fn face(&self, id: u32) -> &Face {
        &self.faces[id as usize]
    }

    /// The live face on these nodes (either orientation).
    pub fn find(&self, nodes: [u32; 3]) -> Option<u32> {
        self.by_nodes.get(&key(nodes)).copied()
    }

    /// Add face `nodes` (unmeshed side positive) with a class, or close it if it is there
    /// already (then it must be there the other way round).
    pub fn add(&mut self, nodes: [u32; 3], class: u8, points: &[P]) -> Added {
        if let Some(id) = self.find(nodes) {
            self.remove(id);
            return Added::Closed;
        }
        let id = self.faces.len() as u32;
        let p = nodes.map(|v| &points[v as usize]);
        let (lo, hi) = bbox(p);
        self.faces.push(Face { nodes, class, alive: true });
        self.by_nodes.insert(key(nodes), id);
        self.tree.insert(id, lo, hi, nodes);
        self.heap.push(Reverse((class, area2(p).to_bits(), id)));
        self.live += 1;
        Added::Opened(id)
    }

    /// Take face `id` off the front.
    pub fn remove(&mut self, id: u32) {
        let f = &mut self.faces[id as usize];
        debug_assert!(f.alive);
        f.alive = false;
        let nodes = f.nodes;
        self.by_nodes.remove(&key(nodes));
        self.live -= 1;
        self.tree.remove(id);
    }

    /// Queue face `id` again with a higher class.
    pub fn demote(&mut self, id: u32, points: &[P]) {
        let f = &mut self.faces[id as usize];
        f.class = f.class.saturating_add(1);
        let p = f.nodes.map(|v| &points[v as usize]);
        self.heap.push(Reverse((f.class, area2(p).to_bits(), id)));
    }

    /// The next face to advance: the smallest of the lowest class.
    pub fn pop(&mut self) -> Option<u32> {
        while let Some(Reverse((class, _, id))) = self.heap.pop() {
            let f = &self.faces[id as usize];
            if f.alive && f.class == class {
                return Some(id);
            }
        }
        None
    }

    /// Live faces whose boxes meet the box [lo, hi], in a deterministic order.
    pub fn near(&self, lo: P, hi: P, out: &mut Vec<u32>) {
        out.clear();
        self.tree.near(&lo, &hi, out);
        out.sort_unstable();
    }

    /// The faces of [`Front::near`] with their nodes and boxes, read from the index itself (the
    /// steps scan them many times, and the faces' own records lie all over memory), in the
    /// index's order — not sorted: a deterministic order still (the index's shape follows from
    /// the sequence of additions and removals), and the generator's uses of them depend only on
    /// the set (every test is over all of them, and candidates are sorted by shape and id).
    pub fn near_faces(&self, lo: P, hi: P, out: &mut Vec<Near>) {
        out.clear();
        self.tree.visit(&lo, &hi, |id, lo, hi, nodes| out.push(Near { id, nodes: *nodes, lo: *lo, hi: *hi }));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Whatever has been added and removed, `near` returns exactly the live faces whose boxes
    /// meet the query, as a scan of all faces finds them.
    #[test]
    fn near_finds_the_live_faces() {
        // A row of small triangles along x, one per unit, on distinct nodes.
        let n = 12_288;
        let points: Vec<P> = (0..n)
            .flat_map(|i| {
                let x = i as f64;
                [[x, 0.0, 0.0], [x + 0.5, 0.0, 0.0], [x, 0.5, 0.25]]
            })
            .collect();
        let mut front = Front::around(&points);
        for i in 0..n as u32 {
            assert_eq!(front.add([3 * i, 3 * i + 1, 3 * i + 2], 0, &points), Added::Opened(i));
        }
        // Remove two of every three, then close some of the rest by adding them reversed.
        for i in (0..n as u32).filter(|i| i % 3 != 0) {
            front.remove(i);
        }
        for i in (0..n as u32).filter(|i| i % 9 == 0) {
            assert_eq!(front.add([3 * i + 1, 3 * i, 3 * i + 2], 0, &points), Added::Closed);
        }
        assert_eq!(front.len(), (0..n).filter(|i| i % 3 == 0 && i % 9 != 0).count());
        let mut got = Vec::new();
        for (lo, hi) in [([-1.0, -1.0, -1.0], [1e9, 1.0, 1.0]), ([100.2, 0.1, 0.0], [130.0, 0.2, 0.3])] {
            front.near(lo, hi, &mut got);
            let want: Vec<u32> = (0..n as u32)
                .filter(|&i| {
                    let f = front.face(i);
                    let (a, b) = bbox(f.nodes.map(|v| &points[v as usize]));
                    f.alive && (0..3).all(|k| a[k] <= hi[k] && b[k] >= lo[k])
                })
                .collect();
            assert!(!want.is_empty());
            assert_eq!(got, want);
            let mut faces = Vec::new();
            front.near_faces(lo, hi, &mut faces);
            faces.sort_unstable_by_key(|n| n.id);
            assert!(faces.iter().map(|n| n.id).eq(want.iter().copied()));
            assert!(faces.iter().all(|n| {
                n.nodes == front.face(n.id).nodes && (n.lo, n.hi) == bbox(n.nodes.map(|v| &points[v as usize]))
            }));
        }
    }
}
