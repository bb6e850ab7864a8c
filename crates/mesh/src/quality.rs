//! Quality of grids (SPEC §6): triangle angles, tetrahedron dihedral angles and mean ratios,
//! metric edge lengths; reported as distributions.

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

/// The angles of triangle (a, b, c) in a metric, degrees: those of the triangle mapped by its
/// root `root` = M^½ (under which metric lengths are Euclidean).
pub fn angles_in(root: &nalgebra::Matrix3<f64>, a: &Point3, b: &Point3, c: &Point3) -> [f64; 3] {
    let map = |p: &Point3| Point3::from(root * p.coords);
    angles(&map(a), &map(b), &map(c))
}

/// Angles of every triangle in the metric ([`angles_in`] with `root(centroid)`); the same
/// (min, max, per-triangle minimum) as [`triangle_angles`]. A triangle stretched as the metric
/// asks has its metric angles near 60°.
pub fn metric_triangle_angles(
    mesh: &SurfaceMesh,
    root: impl Fn(&Point3) -> nalgebra::Matrix3<f64> + Sync,
) -> (f64, f64, Vec<f64>) {
    use rayon::prelude::*;
    let per: Vec<(f64, f64)> = mesh
        .triangles
        .par_iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| mesh.points[i as usize]);
            let g = angles_in(&root(&Point3::from((a.coords + b.coords + c.coords) / 3.0)), &a, &b, &c);
            (g[0].min(g[1]).min(g[2]), g[0].max(g[1]).max(g[2]))
        })
        .collect();
    let lo = per.iter().map(|x| x.0).fold(f64::INFINITY, f64::min);
    let hi = per.iter().map(|x| x.1).fold(0.0, f64::max);
    (lo, hi, per.into_iter().map(|x| x.0).collect())
}

/// Metric lengths of every edge: L(e) by Simpson's rule on √(eᵀMe) at the ends and the midpoint,
/// with `length(p, e)` the metric length of vector e at point p (edges in parallel; the
/// order of the result is the order of [`SurfaceMesh::edges`]).
pub fn metric_edge_lengths(mesh: &SurfaceMesh, length: impl Fn(&Point3, &crate::Vector3) -> f64 + Sync) -> Vec<f64> {
    metric_edge_lengths_at(mesh, |v, e| length(&mesh.points[v as usize], e), &length)
}

/// [`metric_edge_lengths`] with the ends' lengths from `at_node(v, e)` — where the caller holds
/// the metric at each node, so that a node shared by six edges is queried once, not six times:
/// the same values when `at_node(v, e)` is `length(points[v], e)`.
pub fn metric_edge_lengths_at(
    mesh: &SurfaceMesh,
    at_node: impl Fn(u32, &crate::Vector3) -> f64 + Sync,
    length: impl Fn(&Point3, &crate::Vector3) -> f64 + Sync,
) -> Vec<f64> {
    use rayon::prelude::*;
    mesh.edges()
        .par_iter()
        .map(|&(a, b)| {
            let (p, q) = (&mesh.points[a as usize], &mesh.points[b as usize]);
            let e = q - p;
            (at_node(a, &e) + 4.0 * length(&nalgebra::center(p, q), &e) + at_node(b, &e)) / 6.0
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

/// Mean ratio η = 12 (3V)^{2/3} / Σ lᵢ² of the tetrahedron with edge vectors `e` from its
/// first node to the other three (SPEC §6): 1 for the regular tetrahedron, 0 when flat,
/// negative (−1) when inverted. Give the edges after a metric map to measure in a metric.
pub fn mean_ratio(e: [[f64; 3]; 3]) -> f64 {
    let v = crate::Vector3::from(e[0]).dot(&crate::Vector3::from(e[1]).cross(&crate::Vector3::from(e[2]))) / 6.0;
    if v <= 0.0 {
        return if v < 0.0 { -1.0 } else { 0.0 };
    }
    let d = |a: &[f64; 3], b: &[f64; 3]| (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2);
    let s = e.iter().map(|x| x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sum::<f64>()
        + d(&e[1], &e[0])
        + d(&e[2], &e[1])
        + d(&e[0], &e[2]);
    12.0 * (3.0 * v).powf(2.0 / 3.0) / s
}

/// The six dihedral angles of tetrahedron p, degrees: at each edge, the angle between the two
/// faces that meet there, measured inside.
pub fn dihedral_angles(p: &[Point3; 4]) -> [f64; 6] {
    const EDGES: [(usize, usize, usize, usize); 6] =
        [(0, 1, 2, 3), (0, 2, 1, 3), (0, 3, 1, 2), (1, 2, 0, 3), (1, 3, 0, 2), (2, 3, 0, 1)];
    EDGES.map(|(i, j, k, l)| {
        let u = (p[j] - p[i]).normalize();
        let vk = (p[k] - p[i]) - u * u.dot(&(p[k] - p[i]));
        let vl = (p[l] - p[i]) - u * u.dot(&(p[l] - p[i]));
        vk.cross(&vl).norm().atan2(vk.dot(&vl)).to_degrees()
    })
}

/// Shape of every tetrahedron of a grid: (min dihedral, max dihedral, per-tetrahedron minimum
/// dihedral, per-tetrahedron mean ratio), in parallel.
pub fn tet_shapes(mesh: &crate::VolumeMesh) -> (f64, f64, Vec<f64>, Vec<f64>) {
    use rayon::prelude::*;
    let per: Vec<(f64, f64, f64)> = (0..mesh.tets.len())
        .into_par_iter()
        .map(|t| {
            let p = mesh.tet_points(t);
            let d = dihedral_angles(&p);
            let lo = d.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = d.iter().copied().fold(0.0, f64::max);
            let e = [p[1] - p[0], p[2] - p[0], p[3] - p[0]].map(|v| [v.x, v.y, v.z]);
            (lo, hi, mean_ratio(e))
        })
        .collect();
    let lo = per.iter().map(|x| x.0).fold(f64::INFINITY, f64::min);
    let hi = per.iter().map(|x| x.1).fold(0.0, f64::max);
    (lo, hi, per.iter().map(|x| x.0).collect(), per.iter().map(|x| x.2).collect())
}

/// Dihedral angles of every tetrahedron in a metric: those of the tetrahedron mapped by M̄^½,
/// M̄ the mean of `metric(v)` at its four nodes (under which a tetrahedron the metric asks for is
/// regular). The same (min, max, per-tetrahedron minimum) as [`tet_shapes`] gives in model
/// space; on a stretched field the model-space angles of good cells are small by design.
pub fn tet_metric_dihedrals(
    mesh: &crate::VolumeMesh,
    metric: impl Fn(u32) -> nalgebra::Matrix3<f64> + Sync,
) -> (f64, f64, Vec<f64>) {
    use rayon::prelude::*;
    let per: Vec<(f64, f64)> = (0..mesh.tets.len())
        .into_par_iter()
        .map(|t| {
            let root = mean_metric_root(&mesh.tets[t], &metric);
            let p = mesh.tet_points(t).map(|x| Point3::from(root * x.coords));
            let d = dihedral_angles(&p);
            (d.iter().copied().fold(f64::INFINITY, f64::min), d.iter().copied().fold(0.0, f64::max))
        })
        .collect();
    let lo = per.iter().map(|x| x.0).fold(f64::INFINITY, f64::min);
    let hi = per.iter().map(|x| x.1).fold(0.0, f64::max);
    (lo, hi, per.into_iter().map(|x| x.0).collect())
}

/// M̄^½, M̄ the mean of `metric(v)` over a tetrahedron's nodes: the map under which
/// [`tet_metric_dihedrals`] measures it.
fn mean_metric_root(tet: &[u32; 4], metric: &impl Fn(u32) -> nalgebra::Matrix3<f64>) -> nalgebra::Matrix3<f64> {
    let m = tet.iter().map(|&v| metric(v)).sum::<nalgebra::Matrix3<f64>>() / 4.0;
    let eig = nalgebra::SymmetricEigen::new(m);
    eig.eigenvectors
        * nalgebra::Matrix3::from_diagonal(&eig.eigenvalues.map(|x| x.max(0.0).sqrt()))
        * eig.eigenvectors.transpose()
}

/// The domain's own angle at the boundary edges of each tetrahedron, in its metric (the map of
/// [`tet_metric_dihedrals`]): at an edge of two boundary triangles, the angle between them
/// through the domain. A tetrahedron on that edge lies in that wedge, so its metric dihedral
/// angle there is at most the wedge's, whatever the grid does inside: where a stretched field
/// shears a corner of the domain (a far-field box's edge across the stretching) no tetrahedron
/// on it can be better. The least over the tetrahedron's boundary edges; infinity for one
/// without any.
pub fn tet_metric_boundary_wedges(
    mesh: &crate::VolumeMesh,
    metric: impl Fn(u32) -> nalgebra::Matrix3<f64> + Sync,
) -> Vec<f64> {
    use rayon::prelude::*;
    let mut third: std::collections::HashMap<(u32, u32), Vec<u32>> = std::collections::HashMap::new();
    for t in &mesh.surface.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            third.entry((a.min(b), a.max(b))).or_default().push(t[(k + 2) % 3]);
        }
    }
    const EDGES: [(usize, usize); 6] = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];
    (0..mesh.tets.len())
        .into_par_iter()
        .map(|t| {
            let x = mesh.tets[t];
            let mut least = f64::INFINITY;
            let mut root = None;
            for (i, j) in EDGES {
                let Some(&[c1, c2]) = third.get(&(x[i].min(x[j]), x[i].max(x[j]))).map(Vec::as_slice) else { continue };
                let r = *root.get_or_insert_with(|| mean_metric_root(&x, &metric));
                let at = |v: u32| Point3::from(r * mesh.surface.points[v as usize].coords);
                // The centroid is strictly inside the tetrahedron, so on the domain's side.
                let inside = Point3::from(x.iter().map(|&v| at(v).coords).sum::<crate::Vector3>() / 4.0);
                least = least.min(wedge_angle(&at(x[i]), &at(x[j]), &at(c1), &at(c2), &inside));
            }
            least
        })
        .collect()
}

/// The angle at edge ab between the half-planes through c1 and c2, on the side of p (degrees).
fn wedge_angle(a: &Point3, b: &Point3, c1: &Point3, c2: &Point3, p: &Point3) -> f64 {
    let u = (b - a).normalize();
    let across = |q: &Point3| (q - a) - u * u.dot(&(q - a));
    let (v1, v2, w) = (across(c1), across(c2), across(p));
    let angle = |x: &crate::Vector3, y: &crate::Vector3| x.cross(y).norm().atan2(x.dot(y));
    let between = angle(&v1, &v2);
    // p inside the sector of `between` when its angles to both sides add up to it.
    if angle(&v1, &w) + angle(&w, &v2) <= between + 1e-9 {
        between.to_degrees()
    } else {
        360.0 - between.to_degrees()
    }
}

/// Metric lengths of every edge of a tetrahedral grid by the trapezoidal rule on the metric at
/// its two nodes, L(ab) = (√(eᵀM_a e) + √(eᵀM_b e))/2, with `length(v, e)` the metric length of
/// vector e at node v (order of [`crate::VolumeMesh::edges`]). One sizing query per node rather
/// than three per edge (a grid has about seven times more edges than nodes): on grids of millions
/// of cells with surface sources the measure would otherwise cost more than the meshing.
pub fn tet_metric_edge_lengths(
    mesh: &crate::VolumeMesh,
    length: impl Fn(u32, &crate::Vector3) -> f64 + Sync,
) -> Vec<f64> {
    use rayon::prelude::*;
    let pts = &mesh.surface.points;
    mesh.edges()
        .par_iter()
        .map(|&(a, b)| {
            let e = pts[b as usize] - pts[a as usize];
            0.5 * (length(a, &e) + length(b, &e))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tetrahedron regular after the map of a constant metric (built by M^-½ from the regular
    /// one) has every metric dihedral angle acos(1/3); in model space it is far from that.
    #[test]
    fn metric_dihedrals_of_a_tetrahedron_regular_in_the_metric() {
        // M = diag(1/h², 1/h², 1/H²) rotated: eigenvalues 100, 100, 1/4 about the axis (1, 1, 0)/√2.
        let d = crate::Vector3::new(1.0, 1.0, 0.0).normalize();
        let m = nalgebra::Matrix3::identity() * 100.0 + d * d.transpose() * (0.25 - 100.0);
        let inv_root = nalgebra::Matrix3::identity() * 0.1 + d * d.transpose() * (2.0 - 0.1);
        let s = 1.0 / 2f64.sqrt();
        let regular = [[1.0, 0.0, -s], [-1.0, 0.0, -s], [0.0, 1.0, s], [0.0, -1.0, s]];
        let points = regular.map(|x| Point3::from(inv_root * crate::Vector3::from(x))).to_vec();
        let surface = SurfaceMesh { points, ..SurfaceMesh::default() };
        let grid = crate::VolumeMesh::tetrahedral(surface, vec![[0, 1, 2, 3]]);
        let (lo, hi, _) = tet_metric_dihedrals(&grid, |_| m);
        let want = (1.0f64 / 3.0).acos().to_degrees();
        assert!((lo - want).abs() < 1e-9 && (hi - want).abs() < 1e-9, "{lo} {hi} vs {want}");
        let (lo, _, _, _) = tet_shapes(&grid);
        assert!(lo < 30.0, "{lo}");
    }

    /// A right-angled edge of a box (the far-field corner x = z = 1 of the unit cube), under
    /// the metric of a field stretched ρ = 20 times along d = (cos 30°, 0, −sin 30°): the map
    /// M^½ = A/h, A = I − (1 − 1/ρ) ddᵀ, takes the faces' directions away from the edge,
    /// f₁ = −z and f₂ = −x, to A f₁ and A f₂, both ⊥ the edge (along y ⊥ d). By hand: their
    /// cross product is det A in the xz-plane, 1/ρ, and their dot product
    /// (1 − 1/ρ)(1 + 1/ρ) sin 30° cos 30°, so tan θ = 1/((ρ − 1/ρ) sin 30° cos 30°): θ = 6.603°.
    /// At the edge x = 1, z = 0 the faces leave along +z and −x, and the wedge opens to 180° − θ.
    #[test]
    fn the_wedge_of_a_box_edge_sheared_by_a_stretched_metric() {
        let (rho, h) = (20.0f64, 0.5);
        let (s, c) = (0.5, 0.75f64.sqrt());
        let d = crate::Vector3::new(c, 0.0, -s);
        let a = nalgebra::Matrix3::identity() - d * d.transpose() * (1.0 - 1.0 / rho);
        let m = a * a / (h * h);
        let want = (1.0 / ((rho - 1.0 / rho) * s * c)).atan().to_degrees();
        assert!((want - 6.603).abs() < 1e-3, "{want}");
        // The tetrahedron (1,0,1) (1,1,1) (1,0,0.5) (0.5,0,1) on the edge, with the two boundary
        // triangles it has there, on the planes x = 1 and z = 1.
        let points = [[1.0, 0.0, 1.0], [1.0, 1.0, 1.0], [1.0, 0.0, 0.5], [0.5, 0.0, 1.0]].map(Point3::from).to_vec();
        let surface = SurfaceMesh { points, triangles: vec![[0, 1, 2], [0, 3, 1]], ..SurfaceMesh::default() };
        let grid = crate::VolumeMesh::tetrahedral(surface, vec![[0, 1, 2, 3]]);
        let wedge = tet_metric_boundary_wedges(&grid, |_| m);
        assert!((wedge[0] - want).abs() < 1e-9, "{} vs {want}", wedge[0]);
        let (lo, _, _) = tet_metric_dihedrals(&grid, |_| m);
        assert!(lo <= wedge[0] + 1e-9, "{lo} above the wedge's {}", wedge[0]);
        let points = [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [1.0, 0.0, 0.5], [0.5, 0.0, 0.0]].map(Point3::from).to_vec();
        let surface = SurfaceMesh { points, triangles: vec![[0, 2, 1], [0, 1, 3]], ..SurfaceMesh::default() };
        let grid = crate::VolumeMesh::tetrahedral(surface, vec![[0, 1, 2, 3]]);
        let wedge = tet_metric_boundary_wedges(&grid, |_| m);
        assert!((wedge[0] - (180.0 - want)).abs() < 1e-9, "{}", wedge[0]);
        // Outside a thin body (the domain on the reflex side of an 11.42° edge, as at a trailing
        // edge), a tetrahedron with one of its faces on the body: 360° − 2 atan 0.1.
        let points = [[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.1], [1.0, 0.0, -0.1], [-1.0, 0.0, 1.0]];
        let surface = SurfaceMesh {
            points: points.map(Point3::from).to_vec(),
            triangles: vec![[0, 2, 1], [0, 1, 3]],
            ..SurfaceMesh::default()
        };
        let grid = crate::VolumeMesh::tetrahedral(surface, vec![[0, 1, 2, 4]]);
        let wedge = tet_metric_boundary_wedges(&grid, |_| nalgebra::Matrix3::identity());
        assert!((wedge[0] - (360.0 - 2.0 * 0.1f64.atan().to_degrees())).abs() < 1e-9, "{}", wedge[0]);
        // A tetrahedron with no boundary edge has none.
        let grid = crate::VolumeMesh::tetrahedral(
            SurfaceMesh { triangles: vec![], ..grid.surface.clone() },
            vec![[0, 1, 2, 3]],
        );
        assert_eq!(tet_metric_boundary_wedges(&grid, |_| m), vec![f64::INFINITY]);
    }
}
