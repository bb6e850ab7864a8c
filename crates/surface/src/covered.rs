//! The area of the surface a face's triangles cover, free of the chordal deficit of their flat
//! area: the measure that checks a face's trims against its grid, whatever the spacing.
//!
//! A triangle inscribed in a smooth surface falls short of the surface over it by a series in
//! h² (h its size), and a chord of a smooth loop short of its arc likewise. Each triangle is
//! split in four at its sides' middles, and each of those in four again: a side's middle is the
//! point on the model edge for a piece of the face's loops, else the chord's midpoint projected
//! on the surface (Newton from the side's first corner's parameters; from the whole surface when
//! that foot lands farther off than the side is long — across a seam, near a pole). With A₀, A₁, A₂
//! the flat areas of the 1, 4 and 16 triangles, Romberg's table
//!
//! ```text
//! R₁ = A₁ + (A₁ − A₀)/3,   R₂ = A₂ + (A₂ − A₁)/3,   R = R₂ + (R₂ − R₁)/15
//! ```
//!
//! removes the h² and h⁴ terms. |R₂ − R₁|/15 is what the last step changed, summed over the
//! face with signs dropped: the measure's own uncertainty, large on a face too coarse for its
//! curvature, where the series does not hold.

use std::collections::HashMap;

use geometry::brep::EdgeId;
use geometry::{Model, Point3};

use crate::edges::EdgeNodes;
use crate::front::Front;

/// A face's covered area and the uncertainty of its extrapolation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Covered {
    /// The area of the surface the triangles cover (Romberg's R).
    pub area: f64,
    /// Σ |R₂ − R₁|/15 over the triangles.
    pub uncertainty: f64,
}

/// A triangle's side on a piece of the face's loops: its model edge and the edge's parameter
/// fractions at the side's first and second corner.
type Rim = Option<(EdgeId, f64, f64)>;

/// The face's loop segments by their local nodes (the smaller first), each with its model edge
/// and the edge's fractions at the two nodes in that order. Two segments of one pair of nodes
/// (two one-segment edges that close a loop) have none: they are projected like interior sides.
pub(crate) type Rims = HashMap<(u32, u32), Rim>;

/// The loop segments of `face`, in the face's local node numbers `local`.
pub(crate) fn rims(face: &geometry::brep::Face, nodes: &EdgeNodes, local: &HashMap<u32, u32>) -> Rims {
    let mut rims = Rims::new();
    for c in face.loops.iter().flat_map(|l| &l.coedges) {
        for w in nodes.edges[c.edge.index()].windows(2) {
            let (a, b) = (local[&w[0].0], local[&w[1].0]);
            if a == b {
                continue;
            }
            let rim = if a < b { (c.edge, w[0].1, w[1].1) } else { (c.edge, w[1].1, w[0].1) };
            rims.entry((a.min(b), a.max(b)))
                .and_modify(|x| {
                    if *x != Some(rim) {
                        *x = None;
                    }
                })
                .or_insert(Some(rim));
        }
    }
    rims
}

/// A point of a refined triangle: its place and parameters.
#[derive(Clone, Copy)]
struct Corner {
    p: Point3,
    u: f64,
    v: f64,
}

/// The covered area of `triangles` (of `front`'s nodes) on face `model`'s loops `rims`. Each
/// triangle is refined on the grid of its barycentric quarters: P(i, j) stands at
/// c₀ + (i/4)(c₁ − c₀) + (j/4)(c₂ − c₀) before it is put on the surface, so the corners are
/// P(0, 0), P(4, 0), P(0, 4), the sides' middles P(2, 0), P(2, 2), P(0, 2) (level 1) and every
/// other point the middle of two level-1 points (level 2). A side's three points are shared with
/// the triangle across it (computed once, by the side's nodes).
pub(crate) fn covered(model: &Model, front: &Front, triangles: &[[u32; 3]], rims: &Rims) -> Covered {
    let corner = |i: u32| {
        let n = &front.nodes[i as usize];
        Corner { p: n.p, u: n.u, v: n.v }
    };
    let mut sides: HashMap<(u32, u32), [Corner; 3]> = HashMap::new();
    let mut side = |i: u32, j: u32| -> [Corner; 3] {
        let key = (i.min(j), i.max(j));
        let q = *sides.entry(key).or_insert_with(|| {
            let (a, b) = (corner(key.0), corner(key.1));
            let rim = rims.get(&key).copied().flatten();
            let half = |s0: f64, s1: f64| rim.map(|(e, r0, r1)| (e, r0 + s0 * (r1 - r0), r0 + s1 * (r1 - r0)));
            let m = middle(model, front, &a, &b, half(0.0, 1.0));
            [middle(model, front, &a, &m, half(0.0, 0.5)), m, middle(model, front, &m, &b, half(0.5, 1.0))]
        });
        if i < j {
            q
        } else {
            [q[2], q[1], q[0]]
        }
    };
    let mut total = Covered::default();
    for &[a, b, c] in triangles {
        let mut g = [[None; 5]; 5];
        let [ca, cb, cc] = [a, b, c].map(corner);
        (g[0][0], g[4][0], g[0][4]) = (Some(ca), Some(cb), Some(cc));
        for (k, [ab, bc, ca]) in (1..4).zip(transpose([side(a, b), side(b, c), side(c, a)])) {
            (g[k][0], g[4 - k][k], g[0][4 - k]) = (Some(ab), Some(bc), Some(ca));
        }
        let at = |g: &[[Option<Corner>; 5]; 5], i: usize, j: usize| g[i][j].expect("a refined point");
        g[1][1] = Some(middle(model, front, &at(&g, 2, 0), &at(&g, 0, 2), None));
        g[2][1] = Some(middle(model, front, &at(&g, 2, 0), &at(&g, 2, 2), None));
        g[1][2] = Some(middle(model, front, &at(&g, 2, 2), &at(&g, 0, 2), None));
        let [a0, a1, a2] = [4, 2, 1].map(|step| flat_sum(&g, step));
        let (r1, r2) = (a1 + (a1 - a0) / 3.0, a2 + (a2 - a1) / 3.0);
        total.area += r2 + (r2 - r1) / 15.0;
        total.uncertainty += (r2 - r1).abs() / 15.0;
    }
    total
}

/// The three sides' k-th points as rows by k.
fn transpose(s: [[Corner; 3]; 3]) -> [[Corner; 3]; 3] {
    [0, 1, 2].map(|k| [s[0][k], s[1][k], s[2][k]])
}

/// The flat area of the triangles of the sub-grid of points P(i, j) with i, j multiples of
/// `step` (4: the triangle; 2: its four; 1: its sixteen).
fn flat_sum(g: &[[Option<Corner>; 5]; 5], step: usize) -> f64 {
    let p = |i: usize, j: usize| g[i][j].map_or(Point3::origin(), |c| c.p);
    let flat = |a: Point3, b: Point3, c: Point3| 0.5 * (b - a).cross(&(c - a)).norm();
    let mut sum = 0.0;
    for i in (0..4).step_by(step) {
        for j in (0..4 - i).step_by(step) {
            sum += flat(p(i, j), p(i + step, j), p(i, j + step));
            if i + j + step < 4 {
                sum += flat(p(i + step, j), p(i + step, j + step), p(i, j + step));
            }
        }
    }
    sum
}

/// The middle of side a–b on the surface: on its model edge when it is a rim. The foot is
/// Newton's from a's parameters, from b's when that one lands off (a pole's parameters are
/// any along its side, and Newton from them may stop short), from the whole surface when both
/// land farther off than the side is long (across a seam).
fn middle(model: &Model, front: &Front, a: &Corner, b: &Corner, rim: Rim) -> Corner {
    let chord = Point3::from((a.p.coords + b.p.coords) * 0.5);
    let x = rim.map_or(chord, |(e, s0, s1)| model.edge_point(e, 0.5 * (s0 + s1)));
    let length = (a.p - b.p).norm();
    let mut f = front.proj.project_from(&x, a.u, a.v);
    if f.distance > OFF * length {
        let g = front.proj.project_from(&x, b.u, b.v);
        if g.distance < f.distance {
            f = g;
        }
    }
    if !(f.distance <= length) {
        f = front.proj.project(&x);
    }
    // A rim's middle is the edge's point itself; the foot gives its parameters.
    Corner { p: if rim.is_some() { x } else { f.point }, u: f.u, v: f.v }
}

/// A foot farther than this fraction of the side from the point projected is tried again from
/// the side's other end: a chord's middle lies at its sagitta from the surface, 0.033 of the
/// chord on an arc of 15°, and a rim's middle on it.
const OFF: f64 = 0.05;
