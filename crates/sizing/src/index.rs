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
use crate::size::Bounds;

/// Relative margin of the pruning test over rounding (see [`SourceIndex::min_spacing`]).
const PRUNE_MARGIN: f64 = 1e-12;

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
    /// `entries` in leaf order (contiguous for the leaf scans).
    sorted: Vec<Entry>,
}

impl SourceIndex {
    /// Build the tree (median splits along the longest axis of the boxes' centres).
    pub fn new(entries: Vec<Entry>) -> SourceIndex {
        let mut index =
            SourceIndex { nodes: Vec::new(), order: (0..entries.len() as u32).collect(), entries, sorted: Vec::new() };
        if !index.entries.is_empty() {
            let n = index.entries.len();
            index.build(0, n);
        }
        index.sorted = index.order.iter().map(|&i| index.entries[i as usize]).collect();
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

    /// The smallest `spacing(i, best)` over all sources (`spacing` may answer infinity for a
    /// source that cannot go below the current `best`), clamped to `bounds`, evaluating only the
    /// sources whose lower bound is below the best found: the search starts from Δs_max (a
    /// source that cannot go below it does not change the clamped answer) and stops once the
    /// best is ≤ Δs_min.
    pub fn min_spacing(
        &self,
        x: &Point3,
        growth: &Growth,
        bounds: Bounds,
        mut spacing: impl FnMut(usize, f64) -> f64,
    ) -> f64 {
        let floor = bounds.min;
        let mut best = bounds.max;
        if self.nodes.is_empty() {
            return best;
        }
        // lower_bound(ds0, a, d) < best ⟺ d < (best − ds0)·a/Γ: compare squared distances, no
        // square root per node.
        let gamma = growth.gamma;
        // The bound and the growth law round differently: prune only sources whose bound exceeds
        // the best by PRUNE_MARGIN, so that no source within rounding of the best is skipped.
        let prunes = |reach: &Aabb, ds0: f64, a: f64, best: f64| -> bool {
            let best = best * (1.0 + PRUNE_MARGIN);
            if ds0 >= best {
                return true;
            }
            if gamma == 0.0 {
                return false;
            }
            let reach_d = (best - ds0) * a / gamma;
            reach.distance_squared(x) >= reach_d * reach_d
        };
        // A balanced tree of depth D needs at most D + 1 stack slots; 64 covers any count.
        let mut stack = [0u32; 64];
        let mut top = 1usize;
        while top > 0 {
            top -= 1;
            let node = &self.nodes[stack[top] as usize];
            if prunes(&node.reach, node.ds0_min, node.a_max, best) {
                continue;
            }
            match node.kind {
                Kind::Leaf(lo, hi) => {
                    for k in lo as usize..hi as usize {
                        let e = &self.sorted[k];
                        if !prunes(&e.reach, e.ds0_min, e.a_max, best) {
                            best = best.min(spacing(self.order[k] as usize, best));
                            if best <= floor {
                                return best;
                            }
                        }
                    }
                }
                Kind::Inner(l, r) => {
                    // Nearer child on top of the stack.
                    let dl = self.nodes[l as usize].reach.distance_squared(x);
                    let dr = self.nodes[r as usize].reach.distance_squared(x);
                    let (near, far) = if dl <= dr { (l, r) } else { (r, l) };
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
