//! The source index (SPEC §2 "Beyond the paper"): a bounding-volume hierarchy over the sources,
//! so that the minimum spacing at a point is found without evaluating every source.
//!
//! Each source i has a box Bᵢ holding every point it measures its distance from, its smallest
//! spacing Δs₀,min and its largest strength a_max. Since the growth law is increasing in r and
//! Δs(r) ≥ Δs₀ + rΓ/a ([`Growth::lower_bound`]), no source under a node of the tree can give
//! less than Δs₀,min(node) + dist(x, B(node))·Γ/a_max(node); a node whose bound is not below the
//! best spacing found so far is skipped. The answer is the same minimum as evaluating every
//! source: only sources that cannot be smaller are left out.

use geometry::{Aabb, Point3};

use crate::growth::Growth;

/// Sources per leaf.
const LEAF: usize = 4;

/// What the index knows about one source.
#[derive(Clone, Copy, Debug)]
pub struct Entry {
    /// A box holding every point the source measures distance from.
    pub reach: Aabb,
    /// Its smallest spacing.
    pub ds0_min: f64,
    /// Its largest strength.
    pub a_max: f64,
}

#[derive(Clone, Debug)]
struct Node {
    reach: Aabb,
    ds0_min: f64,
    a_max: f64,
    /// Leaf: range of `order`; inner: children indices.
    kind: Kind,
}

#[derive(Clone, Copy, Debug)]
enum Kind {
    Leaf(u32, u32),
    Inner(u32, u32),
}

/// A bounding-volume hierarchy of sources.
#[derive(Clone, Debug, Default)]
pub struct SourceIndex {
    nodes: Vec<Node>,
    /// Source numbers in leaf order.
    order: Vec<u32>,
    entries: Vec<Entry>,
}

impl SourceIndex {
    /// Build the tree (median splits along the longest axis of the boxes' centres).
    pub fn new(entries: Vec<Entry>) -> SourceIndex {
        let mut index = SourceIndex { nodes: Vec::new(), order: (0..entries.len() as u32).collect(), entries };
        if !index.entries.is_empty() {
            let n = index.entries.len();
            index.build(0, n);
        }
        index
    }

    fn build(&mut self, lo: usize, hi: usize) -> u32 {
        let mut reach = Aabb::empty();
        let mut centres = Aabb::empty();
        let (mut ds0_min, mut a_max) = (f64::INFINITY, 0.0f64);
        for &i in &self.order[lo..hi] {
            let e = &self.entries[i as usize];
            reach = reach.union(&e.reach);
            centres.grow(&center(&e.reach));
            ds0_min = ds0_min.min(e.ds0_min);
            a_max = a_max.max(e.a_max);
        }
        let id = self.nodes.len() as u32;
        self.nodes.push(Node { reach, ds0_min, a_max, kind: Kind::Leaf(lo as u32, hi as u32) });
        if hi - lo > LEAF {
            let ext = centres.max - centres.min;
            let axis = if ext.x >= ext.y && ext.x >= ext.z {
                0
            } else if ext.y >= ext.z {
                1
            } else {
                2
            };
            let mid = (lo + hi) / 2;
            let entries = &self.entries;
            self.order[lo..hi].select_nth_unstable_by(mid - lo, |a, b| {
                let (ca, cb) = (center(&entries[*a as usize].reach)[axis], center(&entries[*b as usize].reach)[axis]);
                ca.total_cmp(&cb).then(a.cmp(b))
            });
            let left = self.build(lo, mid);
            let right = self.build(mid, hi);
            self.nodes[id as usize].kind = Kind::Inner(left, right);
        }
        id
    }

    /// The smallest `spacing(i)` over all sources, evaluating only those whose lower bound is
    /// below the best found; stops early once the best is ≤ `floor` (the clamp Δs_min makes any
    /// smaller value equal). Infinity when there are no sources.
    pub fn min_spacing(&self, x: &Point3, growth: &Growth, floor: f64, mut spacing: impl FnMut(usize) -> f64) -> f64 {
        let mut best = f64::INFINITY;
        if self.nodes.is_empty() {
            return best;
        }
        let bound = |reach: &Aabb, ds0: f64, a: f64| growth.lower_bound(ds0, a, reach.distance(x));
        // A balanced tree of depth D needs at most D + 1 stack slots; 64 covers any count.
        let mut stack = [(0u32, 0.0f64); 64];
        let mut top = 0usize;
        let root = &self.nodes[0];
        stack[0] = (0, bound(&root.reach, root.ds0_min, root.a_max));
        top += 1;
        while top > 0 {
            top -= 1;
            let (id, lb) = stack[top];
            if lb >= best {
                continue;
            }
            match self.nodes[id as usize].kind {
                Kind::Leaf(lo, hi) => {
                    for &i in &self.order[lo as usize..hi as usize] {
                        let e = &self.entries[i as usize];
                        if bound(&e.reach, e.ds0_min, e.a_max) < best {
                            best = best.min(spacing(i as usize));
                            if best <= floor {
                                return best;
                            }
                        }
                    }
                }
                Kind::Inner(l, r) => {
                    let (nl, nr) = (&self.nodes[l as usize], &self.nodes[r as usize]);
                    let bl = bound(&nl.reach, nl.ds0_min, nl.a_max);
                    let br = bound(&nr.reach, nr.ds0_min, nr.a_max);
                    // Nearer child on top of the stack.
                    let (near, far) = if bl <= br { ((l, bl), (r, br)) } else { ((r, br), (l, bl)) };
                    stack[top] = far;
                    stack[top + 1] = near;
                    top += 2;
                }
            }
        }
        best
    }
}

fn center(b: &Aabb) -> Point3 {
    nalgebra::center(&b.min, &b.max)
}
