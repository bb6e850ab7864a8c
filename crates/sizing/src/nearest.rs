//! A static tree of points for nearest-neighbour queries (the stored foot points of a bounding
//! box). Median splits along the widest axis, leaves of a few points, each node with its box;
//! the search descends the nearer child first and skips nodes farther than the best found.

use geometry::{Aabb, Point3};

const LEAF: usize = 8;

#[derive(Clone, Debug)]
struct Node {
    bounds: Aabb,
    /// Leaf: range of `order`; inner: (left, right) children.
    leaf: bool,
    a: u32,
    b: u32,
}

/// Points with a nearest-point query.
#[derive(Clone, Debug, Default)]
pub struct PointTree {
    points: Vec<Point3>,
    order: Vec<u32>,
    nodes: Vec<Node>,
}

impl PointTree {
    /// A tree of `points` (their indices are what [`PointTree::nearest`] returns).
    pub fn new(points: Vec<Point3>) -> PointTree {
        let mut t = PointTree { order: (0..points.len() as u32).collect(), points, nodes: Vec::new() };
        if !t.points.is_empty() {
            let n = t.points.len();
            t.build(0, n);
        }
        t
    }

    fn build(&mut self, lo: usize, hi: usize) -> u32 {
        let bounds = Aabb::from_points(self.order[lo..hi].iter().map(|&i| &self.points[i as usize]));
        let id = self.nodes.len() as u32;
        self.nodes.push(Node { bounds, leaf: true, a: lo as u32, b: hi as u32 });
        if hi - lo > LEAF {
            let e = bounds.max - bounds.min;
            let axis = if e.x >= e.y && e.x >= e.z {
                0
            } else if e.y >= e.z {
                1
            } else {
                2
            };
            let mid = (lo + hi) / 2;
            let pts = &self.points;
            self.order[lo..hi].select_nth_unstable_by(mid - lo, |a, b| {
                pts[*a as usize][axis].total_cmp(&pts[*b as usize][axis]).then(a.cmp(b))
            });
            let l = self.build(lo, mid);
            let r = self.build(mid, hi);
            let n = &mut self.nodes[id as usize];
            (n.leaf, n.a, n.b) = (false, l, r);
        }
        id
    }

    /// The index of the point nearest to x and its distance (None when empty). Ties go to the
    /// lowest index, so the answer does not depend on the tree's shape.
    pub fn nearest(&self, x: &Point3) -> Option<(usize, f64)> {
        self.nearest_within(x, f64::INFINITY)
    }

    /// The nearest point within distance `radius` of x (None when there is none).
    pub fn nearest_within(&self, x: &Point3, radius: f64) -> Option<(usize, f64)> {
        if self.nodes.is_empty() {
            return None;
        }
        let mut best = (u32::MAX, if radius.is_finite() { radius * radius } else { f64::INFINITY });
        let mut stack = [(0u32, 0.0f64); 64];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let (id, d2) = stack[top];
            if d2 > best.1 {
                continue;
            }
            let n = &self.nodes[id as usize];
            if n.leaf {
                for &i in &self.order[n.a as usize..n.b as usize] {
                    let d = (self.points[i as usize] - x).norm_squared();
                    if d < best.1 || (d == best.1 && i < best.0) {
                        best = (i, d);
                    }
                }
            } else {
                let (l, r) = (n.a, n.b);
                let dl = self.nodes[l as usize].bounds.distance_squared(x);
                let dr = self.nodes[r as usize].bounds.distance_squared(x);
                let (near, far) = if dl <= dr { ((l, dl), (r, dr)) } else { ((r, dr), (l, dl)) };
                stack[top] = far;
                stack[top + 1] = near;
                top += 2;
            }
        }
        (best.0 != u32::MAX).then(|| (best.0 as usize, best.1.sqrt()))
    }

    /// The indices of the points within distance `radius` of x (closed), into `out`, sorted.
    pub fn within(&self, x: &Point3, radius: f64, out: &mut Vec<usize>) {
        out.clear();
        if self.nodes.is_empty() {
            return;
        }
        let r2 = radius * radius;
        let mut stack = vec![0u32];
        while let Some(id) = stack.pop() {
            let n = &self.nodes[id as usize];
            if n.bounds.distance_squared(x) > r2 {
                continue;
            }
            if n.leaf {
                out.extend(
                    self.order[n.a as usize..n.b as usize]
                        .iter()
                        .filter(|&&i| (self.points[i as usize] - x).norm_squared() <= r2)
                        .map(|&i| i as usize),
                );
            } else {
                stack.extend([n.a, n.b]);
            }
        }
        out.sort_unstable();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    proptest::proptest! {
        /// The points within a radius are exactly those a scan finds, sorted; the nearest is
        /// the scan's least distance, ties to the lowest index.
        #[test]
        fn queries_find_what_a_scan_finds(
            coords in proptest::collection::vec(proptest::array::uniform3(-10.0f64..10.0), 0..200),
            x in proptest::array::uniform3(-12.0f64..12.0),
            radius in 0.0f64..8.0,
        ) {
            let points: Vec<Point3> = coords.iter().map(|c| Point3::new(c[0], c[1], c[2])).collect();
            let tree = PointTree::new(points.clone());
            let x = Point3::new(x[0], x[1], x[2]);
            let mut found = Vec::new();
            tree.within(&x, radius, &mut found);
            let scan: Vec<usize> = (0..points.len()).filter(|&i| (points[i] - x).norm() <= radius).collect();
            proptest::prop_assert_eq!(found, scan);
            let nearest = (0..points.len()).min_by(|&a, &b| (points[a] - x).norm().total_cmp(&(points[b] - x).norm()));
            proptest::prop_assert_eq!(tree.nearest(&x).map(|n| n.0), nearest);
        }
    }
}
