//! Point arithmetic on the plain `[f64; 3]` points of the volume stage (the predicates' type):
//! the few operations the front, the metric map and the improvement share.

use crate::predicates::P;

/// a − b.
#[inline]
pub fn sub(a: &P, b: &P) -> P {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// a · b.
#[inline]
pub fn dot(a: &P, b: &P) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// a × b.
#[inline]
pub fn cross(a: &P, b: &P) -> P {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// |a|.
pub fn norm(a: &P) -> f64 {
    dot(a, a).sqrt()
}

/// |a − b|.
#[inline]
pub fn dist(a: &P, b: &P) -> f64 {
    let d = sub(a, b);
    dot(&d, &d).sqrt()
}

/// The plane the decompositions split at: the axis along which `centres` spread most (largest
/// variance; the first such axis on ties) and their median along it (the element at half the
/// count, as `select_nth_unstable` orders them).
pub fn median_plane(centres: &[P]) -> (usize, f64) {
    let n = centres.len() as f64;
    let spread = |k: usize| {
        let mean = centres.iter().map(|c| c[k]).sum::<f64>() / n;
        centres.iter().map(|c| (c[k] - mean) * (c[k] - mean)).sum::<f64>()
    };
    let axis = (0..3).fold(0, |best, k| if spread(k) > spread(best) { k } else { best });
    let mut along: Vec<f64> = centres.iter().map(|c| c[axis]).collect();
    let mid = along.len() / 2;
    (axis, *along.select_nth_unstable_by(mid, f64::total_cmp).1)
}

/// Distance from x to triangle abc.
pub fn point_triangle_distance(x: &P, a: &P, b: &P, c: &P) -> f64 {
    // Ericson, Real-Time Collision Detection §5.1.5: the closest point by Voronoi regions.
    let (ab, ac, ax) = (sub(b, a), sub(c, a), sub(x, a));
    let (d1, d2) = (dot(&ab, &ax), dot(&ac, &ax));
    let closest = |p: P| {
        let d = sub(x, &p);
        dot(&d, &d).sqrt()
    };
    if d1 <= 0.0 && d2 <= 0.0 {
        return closest(*a);
    }
    let bx = sub(x, b);
    let (d3, d4) = (dot(&ab, &bx), dot(&ac, &bx));
    if d3 >= 0.0 && d4 <= d3 {
        return closest(*b);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let t = d1 / (d1 - d3);
        return closest([0, 1, 2].map(|k| a[k] + t * ab[k]));
    }
    let cx = sub(x, c);
    let (d5, d6) = (dot(&ab, &cx), dot(&ac, &cx));
    if d6 >= 0.0 && d5 <= d6 {
        return closest(*c);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let t = d2 / (d2 - d6);
        return closest([0, 1, 2].map(|k| a[k] + t * ac[k]));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return closest([0, 1, 2].map(|k| b[k] + t * (c[k] - b[k])));
    }
    let n = cross(&ab, &ac);
    (dot(&ax, &n) / dot(&n, &n).sqrt()).abs()
}
