//! Predicted grid size from the sizing field alone, without meshing the volume: the metric
//! volume of the domain, I = ∫_Ω √det M dV (SPEC §2: √det M = 1/(h²H)), and from it the
//! tetrahedron and node counts of a unit grid.
//!
//! A regular tetrahedron of metric edge 1 has metric volume √2/12, so a grid of regular unit
//! tetrahedra would hold 6√2 · I ≈ 8.49 I of them. Ours hold
//! N = [`TETS_PER_METRIC_VOLUME`] · I + [`TETS_PER_BOUNDARY_TRIANGLE`] · F (F the surface
//! grid's triangles): slightly more than regular in the bulk (edges spread over [1/√2, √2],
//! mean ratio below 1), and a few more per boundary triangle where the front leaves the
//! surface. Both constants are a least-squares fit on four example grids; docs/estimate.md
//! gives the fit and the error on cases outside it. On a stretched field the grid is adapted
//! to the metric, which collapses the short edges the front leaves at the surface, so there
//! N = [`TETS_PER_METRIC_VOLUME_STRETCHED`] · I with no boundary term (a fit on the stretched
//! examples). Nodes: the surface grid's plus one per [`TETS_PER_INTERIOR_NODE`] tetrahedra.
//!
//! The integral runs on an octree over the domain's box: a cell is split while it is larger
//! than [`CELLS_PER_SPACING`] times the least spacing at its eight Gauss points; a leaf adds
//! the 2×2×2 Gauss rule of √det M over its points inside the domain (ray parity against the
//! surface grid, exact sides with ties broken one way, triangles binned in the ray's normal
//! plane).

use mesh::SurfaceMesh;
use rayon::prelude::*;
use sizing::SizingField;

use crate::predicates::P;

/// Tetrahedra per unit of metric volume in our unit grids (6√2 ≈ 8.49 for regular ones).
pub const TETS_PER_METRIC_VOLUME: f64 = 9.19;

/// Tetrahedra per unit of metric volume in our grids adapted to a stretched field, the
/// boundary included (least squares through the origin on four stretched examples,
/// docs/estimate.md).
pub const TETS_PER_METRIC_VOLUME_STRETCHED: f64 = 9.43;

/// Tetrahedra added per boundary triangle.
pub const TETS_PER_BOUNDARY_TRIANGLE: f64 = 4.24;

/// Tetrahedra per interior node in our grids.
pub const TETS_PER_INTERIOR_NODE: f64 = 6.2;

/// A leaf cell's edge, in units of the least spacing in it.
pub const CELLS_PER_SPACING: f64 = 4.0;

/// Deepest octree level (cells 2⁻²⁰ of the domain's box).
const MAX_DEPTH: u32 = 20;

/// What the estimate finds.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    /// I = ∫ √det M dV over the domain.
    pub metric_volume: f64,
    /// The domain's volume by the same quadrature (a check against the surface grid's).
    pub volume: f64,
    /// Predicted tetrahedra.
    pub tetrahedra: u64,
    /// Predicted nodes.
    pub nodes: u64,
    /// Octree leaves integrated.
    pub cells: usize,
}

/// Ray parity against a triangulation: rays along +x, triangles binned by their (y, z) boxes.
struct Inside<'a> {
    mesh: &'a SurfaceMesh,
    lo: [f64; 2],
    step: [f64; 2],
    n: usize,
    bins: Vec<Vec<u32>>,
}

impl<'a> Inside<'a> {
    fn new(mesh: &'a SurfaceMesh) -> Inside<'a> {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in &mesh.points {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k + 1]);
                hi[k] = hi[k].max(p[k + 1]);
            }
        }
        let n = ((mesh.triangles.len() as f64).sqrt() as usize).clamp(1, 2048);
        let step = [0, 1].map(|k| ((hi[k] - lo[k]) / n as f64).max(f64::MIN_POSITIVE));
        let mut bins = vec![Vec::new(); n * n];
        let bin = |x: f64, k: usize| (((x - lo[k]) / step[k]) as usize).min(n - 1);
        for (t, tri) in mesh.triangles.iter().enumerate() {
            let ps = tri.map(|v| mesh.points[v as usize]);
            let (a, b) = (
                [0, 1].map(|k| bin(ps.iter().map(|p| p[k + 1]).fold(f64::INFINITY, f64::min), k)),
                [0, 1].map(|k| bin(ps.iter().map(|p| p[k + 1]).fold(f64::NEG_INFINITY, f64::max), k)),
            );
            for i in a[0]..=b[0] {
                for j in a[1]..=b[1] {
                    bins[i * n + j].push(t as u32);
                }
            }
        }
        Inside { mesh, lo, step, n, bins }
    }

    /// Whether x is inside the domain: an odd number of triangles crossed by the ray from x
    /// along +x.
    fn contains(&self, x: &P) -> bool {
        let (y, z) = (x[1], x[2]);
        let (i, j) = ((y - self.lo[0]) / self.step[0], (z - self.lo[1]) / self.step[1]);
        if !(0.0..self.n as f64).contains(&i) || !(0.0..self.n as f64).contains(&j) {
            return false;
        }
        let mut crossings = 0;
        let r = robust::Coord { x: y, y: z };
        for &t in &self.bins[i as usize * self.n + j as usize] {
            let p = self.mesh.triangles[t as usize].map(|v| self.mesh.points[v as usize]);
            let q = p.map(|a| robust::Coord { x: a.y, y: a.z });
            // The side of each edge (exact), ties broken as if (y, z) moved by (ε, ε²): every
            // ray meets exactly one of two triangles that share an edge it passes through.
            let side = |a: &robust::Coord<f64>, b: &robust::Coord<f64>| {
                let s = robust::orient2d(*a, *b, r);
                if s != 0.0 {
                    s > 0.0
                } else if b.y != a.y {
                    b.y < a.y
                } else {
                    b.x > a.x
                }
            };
            let s = [side(&q[0], &q[1]), side(&q[1], &q[2]), side(&q[2], &q[0])];
            if s[0] != s[1] || s[1] != s[2] || robust::orient2d(q[0], q[1], q[2]) == 0.0 {
                continue;
            }
            // Where the ray meets the triangle's plane.
            let [a, b, c] = p;
            let d = (b.y - a.y) * (c.z - a.z) - (c.y - a.y) * (b.z - a.z);
            let u = ((y - a.y) * (c.z - a.z) - (c.y - a.y) * (z - a.z)) / d;
            let v = ((b.y - a.y) * (z - a.z) - (y - a.y) * (b.z - a.z)) / d;
            if a.x + u * (b.x - a.x) + v * (c.x - a.x) > x[0] {
                crossings += 1;
            }
        }
        crossings % 2 == 1
    }
}

/// Estimate the tetrahedra and nodes of the volume grid the surface grid and the field give.
pub fn estimate(surface: &SurfaceMesh, field: &SizingField) -> Estimate {
    estimate_with(surface, field, CELLS_PER_SPACING)
}

/// [`estimate`] with leaf cells up to `cells_per_spacing` times the least spacing in them:
/// coarser and faster (a quick bound before meshing uses 16: 64× fewer cells, within tens of
/// percent).
pub fn estimate_with(surface: &SurfaceMesh, field: &SizingField, cells_per_spacing: f64) -> Estimate {
    let inside = Inside::new(surface);
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in &surface.points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    // Shift the box by an odd fraction so Gauss points do not fall on grid planes of the model.
    let g = 0.5 - 0.5 / 3f64.sqrt();
    let mut cells = vec![(lo, [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]], 0u32)];
    let (mut metric_volume, mut volume, mut leaves) = (0.0, 0.0, 0);
    while !cells.is_empty() {
        // Each cell: its 8 Gauss points, the sizes there, split or integrate.
        let results: Vec<(f64, f64, bool)> = cells
            .par_iter()
            .map(|(o, e, depth)| {
                let w = e[0] * e[1] * e[2] / 8.0;
                let (mut m, mut v, mut least) = (0.0, 0.0, f64::INFINITY);
                for k in 0..8 {
                    let x: P = [0, 1, 2].map(|a| o[a] + e[a] * if k >> a & 1 == 1 { 1.0 - g } else { g });
                    let s = field.size(&geometry::Point3::new(x[0], x[1], x[2]));
                    least = least.min(s.spacing);
                    if inside.contains(&x) {
                        m += w * s.density();
                        v += w;
                    }
                }
                let split = *depth < MAX_DEPTH && e.iter().copied().fold(0.0, f64::max) > cells_per_spacing * least;
                (m, v, split)
            })
            .collect();
        let mut next = Vec::new();
        for ((o, e, depth), (m, v, split)) in cells.iter().zip(results) {
            if split {
                let h = e.map(|x| x / 2.0);
                for k in 0..8 {
                    let c = [0, 1, 2].map(|a| o[a] + if k >> a & 1 == 1 { h[a] } else { 0.0 });
                    next.push((c, h, depth + 1));
                }
            } else {
                metric_volume += m;
                volume += v;
                leaves += 1;
            }
        }
        cells = next;
    }
    let tetrahedra = if field.is_anisotropic() {
        TETS_PER_METRIC_VOLUME_STRETCHED * metric_volume
    } else {
        TETS_PER_METRIC_VOLUME * metric_volume + TETS_PER_BOUNDARY_TRIANGLE * surface.triangles.len() as f64
    };
    let nodes = surface.points.len() as f64 + tetrahedra / TETS_PER_INTERIOR_NODE;
    Estimate {
        metric_volume,
        volume,
        tetrahedra: tetrahedra.round() as u64,
        nodes: nodes.round() as u64,
        cells: leaves,
    }
}
