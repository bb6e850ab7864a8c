//! The front's last resort on a face: a pocket it cannot close from its charts, triangulated in
//! the face's parameter plane by ear clipping.
//!
//! A pocket is a closed part of the front: a polygon of its nodes' (u, v), counter-clockwise
//! when it bounds the unmeshed part of the face. A simple polygon always has an ear (Meisters'
//! two-ears theorem): a corner a–b–c turning left whose triangle holds no other corner. Cutting
//! ears, the best shaped in model space first, triangulates it whole; the face's improvement
//! (swaps and smoothing) then repairs their shapes. Where the polygon is not simple in (u, v) —
//! the front crossed a seam, or the parameterisation folds — no ear is taken, and the front
//! reports what it could not close, as before.
//!
//! Orientation and containment are exact (`robust::orient2d` on the (u, v)).

use geometry::Point3;
use robust::{orient2d, Coord};

/// The triangles (corner indices into `uv`, counter-clockwise) of the simple polygon `uv`
/// (counter-clockwise), best shaped first by the model-space points `p`; None when `uv` is not
/// a simple counter-clockwise polygon.
pub fn clip(uv: &[Coord<f64>], p: &[Point3]) -> Option<Vec<[usize; 3]>> {
    let n = uv.len();
    if n < 3 || !simple(uv) || signed_area(uv) <= 0.0 {
        return None;
    }
    let mut ring: Vec<usize> = (0..n).collect();
    let mut out = Vec::with_capacity(n - 2);
    while ring.len() > 3 {
        let m = ring.len();
        let best = (0..m)
            .filter(|&i| is_ear(uv, &ring, i))
            .map(|i| (shape(p, ring[(i + m - 1) % m], ring[i], ring[(i + 1) % m]), i))
            .max_by(|x, y| x.0.total_cmp(&y.0).then(y.1.cmp(&x.1)))?;
        let i = best.1;
        out.push([ring[(i + m - 1) % m], ring[i], ring[(i + 1) % m]]);
        ring.remove(i);
    }
    if orient2d(uv[ring[0]], uv[ring[1]], uv[ring[2]]) <= 0.0 {
        return None;
    }
    out.push([ring[0], ring[1], ring[2]]);
    Some(out)
}

/// Corner i of `ring` turns left and its triangle holds no other corner of the ring (on its
/// boundary counts as inside: an ear may not touch the rest of the polygon).
fn is_ear(uv: &[Coord<f64>], ring: &[usize], i: usize) -> bool {
    let m = ring.len();
    let (a, b, c) = (ring[(i + m - 1) % m], ring[i], ring[(i + 1) % m]);
    if orient2d(uv[a], uv[b], uv[c]) <= 0.0 {
        return false;
    }
    ring.iter().all(|&v| {
        if v == a || v == b || v == c || uv[v] == uv[a] || uv[v] == uv[b] || uv[v] == uv[c] {
            return true;
        }
        let q = uv[v];
        !(orient2d(uv[a], uv[b], q) >= 0.0 && orient2d(uv[b], uv[c], q) >= 0.0 && orient2d(uv[c], uv[a], q) >= 0.0)
    })
}

/// No two sides of the polygon meet but consecutive ones at their shared corner (exact).
fn simple(uv: &[Coord<f64>]) -> bool {
    let n = uv.len();
    for i in 0..n {
        for j in i + 1..n {
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            let (a, b, c, d) = (uv[i], uv[(i + 1) % n], uv[j], uv[(j + 1) % n]);
            if adjacent {
                continue;
            }
            if segments_meet(a, b, c, d) {
                return false;
            }
        }
    }
    true
}

/// Closed segments a–b and c–d share a point.
fn segments_meet(a: Coord<f64>, b: Coord<f64>, c: Coord<f64>, d: Coord<f64>) -> bool {
    let (d1, d2) = (orient2d(a, b, c), orient2d(a, b, d));
    let (d3, d4) = (orient2d(c, d, a), orient2d(c, d, b));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0)) {
        return true;
    }
    let on = |p: Coord<f64>, q: Coord<f64>, x: Coord<f64>| {
        x.x >= p.x.min(q.x) && x.x <= p.x.max(q.x) && x.y >= p.y.min(q.y) && x.y <= p.y.max(q.y)
    };
    (d1 == 0.0 && on(a, b, c)) || (d2 == 0.0 && on(a, b, d)) || (d3 == 0.0 && on(c, d, a)) || (d4 == 0.0 && on(c, d, b))
}

/// Twice the signed area (shoelace).
fn signed_area(uv: &[Coord<f64>]) -> f64 {
    let n = uv.len();
    (0..n).map(|i| uv[i].x * uv[(i + 1) % n].y - uv[(i + 1) % n].x * uv[i].y).sum()
}

/// 4√3·area / Σ side² of the model-space triangle (1 equilateral, 0 flat).
fn shape(p: &[Point3], a: usize, b: usize, c: usize) -> f64 {
    let (x, y, z) = ((p[b] - p[a]).norm_squared(), (p[c] - p[b]).norm_squared(), (p[a] - p[c]).norm_squared());
    let area = 0.5 * (p[b] - p[a]).cross(&(p[c] - p[a])).norm();
    let sum = x + y + z;
    if sum > 0.0 {
        4.0 * 3f64.sqrt() * area / sum
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(x: f64, y: f64) -> Coord<f64> {
        Coord { x, y }
    }

    fn area(uv: &[Coord<f64>], t: &[usize; 3]) -> f64 {
        orient2d(uv[t[0]], uv[t[1]], uv[t[2]]) / 2.0
    }

    #[test]
    fn a_comb_is_cut_into_n_minus_2_positive_triangles_of_its_area() {
        // A comb: a base 0 ≤ x ≤ 7, 0 ≤ y ≤ 1 with three teeth up to y = 3 (x in [0,1], [3,4],
        // [6,7]); area 7 + 3·2 = 13. Hand-made non-convex polygon, counter-clockwise.
        let uv = vec![
            c(0., 0.),
            c(7., 0.),
            c(7., 3.),
            c(6., 3.),
            c(6., 1.),
            c(4., 1.),
            c(4., 3.),
            c(3., 3.),
            c(3., 1.),
            c(1., 1.),
            c(1., 3.),
            c(0., 3.),
        ];
        let p: Vec<Point3> = uv.iter().map(|q| Point3::new(q.x, q.y, 0.0)).collect();
        let t = clip(&uv, &p).expect("a simple polygon has a triangulation");
        assert_eq!(t.len(), uv.len() - 2);
        assert!(t.iter().all(|t| area(&uv, t) > 0.0));
        let total: f64 = t.iter().map(|t| area(&uv, t)).sum();
        assert!((total - 13.0).abs() < 1e-12, "{total}");
    }

    #[test]
    fn a_crossed_or_clockwise_polygon_is_refused() {
        let bow = [c(0., 0.), c(1., 1.), c(1., 0.), c(0., 1.)];
        let p: Vec<Point3> = bow.iter().map(|q| Point3::new(q.x, q.y, 0.0)).collect();
        assert_eq!(clip(&bow, &p), None);
        let cw = [c(0., 0.), c(0., 1.), c(1., 1.), c(1., 0.)];
        assert_eq!(clip(&cw, &p), None);
        // The counter-clockwise square: two triangles.
        let ccw = [c(0., 0.), c(1., 0.), c(1., 1.), c(0., 1.)];
        assert_eq!(clip(&ccw, &p).map(|t| t.len()), Some(2));
    }
}
