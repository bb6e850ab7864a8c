//! Quality of a surface grid: triangle angles and metric edge lengths (SPEC §6), reported as
//! distributions.

use crate::{Point3, SurfaceMesh};

/// The angles of triangle (a, b, c), degrees.
pub fn angles(a: &Point3, b: &Point3, c: &Point3) -> [f64; 3] {
    let ang = |p: &Point3, q: &Point3, r: &Point3| -> f64 {
        let (u, v) = (q - p, r - p);
        u.cross(&v).norm().atan2(u.dot(&v)).to_degrees()
    };
    [ang(a, b, c), ang(b, c, a), ang(c, a, b)]
}

/// A distribution summary.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Distribution {
    /// Smallest value.
    pub min: f64,
    /// 1st percentile.
    pub p01: f64,
    /// Median.
    pub median: f64,
    /// 99th percentile.
    pub p99: f64,
    /// Largest value.
    pub max: f64,
}

impl Distribution {
    /// Of `values` (sorted here). All zero when empty.
    pub fn of(mut values: Vec<f64>) -> Distribution {
        if values.is_empty() {
            return Distribution::default();
        }
        values.sort_by(f64::total_cmp);
        let at = |q: f64| values[((values.len() - 1) as f64 * q).round() as usize];
        Distribution { min: values[0], p01: at(0.01), median: at(0.5), p99: at(0.99), max: values[values.len() - 1] }
    }
}

/// Angles of every triangle: (min over the grid, max over the grid, per-triangle minimum angles).
pub fn triangle_angles(mesh: &SurfaceMesh) -> (f64, f64, Vec<f64>) {
    let mut lo = f64::INFINITY;
    let mut hi = 0.0f64;
    let mut mins = Vec::with_capacity(mesh.triangles.len());
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| mesh.points[i as usize]);
        let g = angles(&a, &b, &c);
        let m = g[0].min(g[1]).min(g[2]);
        lo = lo.min(m);
        hi = hi.max(g[0].max(g[1]).max(g[2]));
        mins.push(m);
    }
    (lo, hi, mins)
}

/// Metric lengths of every edge: L(e) by Simpson's rule on √(eᵀMe) at the ends and the midpoint,
/// with `length(p, e)` the metric length of vector e at point p (edges in parallel; the
/// order of the result is the order of [`SurfaceMesh::edges`]).
pub fn metric_edge_lengths(mesh: &SurfaceMesh, length: impl Fn(&Point3, &crate::Vector3) -> f64 + Sync) -> Vec<f64> {
    use rayon::prelude::*;
    mesh.edges()
        .par_iter()
        .map(|&(a, b)| {
            let (p, q) = (mesh.points[a as usize], mesh.points[b as usize]);
            let e = q - p;
            let m = nalgebra::center(&p, &q);
            (length(&p, &e) + 4.0 * length(&m, &e) + length(&q, &e)) / 6.0
        })
        .collect()
}

/// The fraction of `lengths` within [1/√2, √2] (the unit-mesh criterion).
pub fn fraction_in_unit_range(lengths: &[f64]) -> f64 {
    if lengths.is_empty() {
        return 0.0;
    }
    let lo = std::f64::consts::FRAC_1_SQRT_2;
    let hi = std::f64::consts::SQRT_2;
    lengths.iter().filter(|&&l| (lo..=hi).contains(&l)).count() as f64 / lengths.len() as f64
}
