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
