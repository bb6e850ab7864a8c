//! The trimmed region of a model face, for surface sources on faces: whether a foot point (u, v)
//! lies inside the face's loops, and the nearest point of the face's boundary when it does not.
//!
//! The closest point of a trimmed face is the surface's closest point when that lies inside the
//! loops; otherwise it is taken on the boundary (the loops' images on the surface). This misses
//! only an interior local minimum of the distance that is not the surface's global one — a
//! face folding back towards the point inside its trims — which the sizing field accepts.

use geometry::brep::Loop;
use geometry::{Aabb, Curve, Point2, Point3, Surface};

/// Samples per knot span of a trimming curve.
const SAMPLES_PER_SPAN: usize = 8;

/// Golden-section iterations refining the nearest boundary point (the bracket shrinks to
/// 0.618³⁰ ≈ 5·10⁻⁷ of two sample intervals).
const REFINE_ITERATIONS: usize = 30;

/// A loop's trimming curves with their samples.
#[derive(Clone, Debug)]
struct Piece {
    pcurve: Curve,
    /// (t, S(c(t))) along the curve.
    samples: Vec<(f64, Point3)>,
}

/// The trimmed region of a face.
#[derive(Clone, Debug)]
pub(crate) struct Trim {
    /// Sampled loops in (u, v).
    polygons: Vec<Vec<Point2>>,
    /// Periods of the surface in u and v (0 when not periodic).
    periods: (f64, f64),
    pieces: Vec<Piece>,
}

/// The closest point of a face — its surface, inside `trim` when it has one — to x, as
/// (u, v, point, distance), when it is nearer than `within`: the surface's foot first (the
/// trimmed face's is no nearer), then the boundary's nearest point when that foot is outside the
/// trims. Misses only an interior local minimum that is not the surface's global one.
pub(crate) fn trimmed_foot(
    projector: &geometry::nurbs::SurfaceProjector,
    trim: Option<&Trim>,
    x: &Point3,
    within: f64,
) -> Option<(f64, f64, Point3, f64)> {
    let p = projector.project(x);
    if !(p.distance < within) {
        return None;
    }
    let foot = match trim {
        Some(t) if !t.contains(p.u, p.v) => t.nearest_on_boundary(projector.surface(), x),
        _ => (p.u, p.v, p.point, p.distance),
    };
    (foot.3 < within).then_some(foot)
}

impl Trim {
    /// The trim of a face with `loops` on `surface`, or None when the loops are the natural
    /// boundary of the parameter domain (one loop enclosing the whole domain).
    pub(crate) fn of(surface: &Surface, loops: &[Loop]) -> Option<Trim> {
        let mut polygons = Vec::new();
        let mut pieces = Vec::new();
        for l in loops {
            let mut poly = Vec::new();
            for c in &l.coedges {
                let ts = c.pcurve.sample_parameters(SAMPLES_PER_SPAN);
                let mut samples = Vec::with_capacity(ts.len());
                for &t in &ts {
                    let p = c.pcurve.point(t);
                    poly.push(Point2::new(p.x, p.y));
                    samples.push((t, surface.point(p.x, p.y)));
                }
                pieces.push(Piece { pcurve: c.pcurve.clone(), samples });
            }
            polygons.push(poly);
        }
        let ((u0, u1), (v0, v1)) = surface.domain();
        let domain = (u1 - u0) * (v1 - v0);
        if polygons.len() == 1 && (signed_area(&polygons[0]).abs() - domain).abs() <= 1e-6 * domain {
            return None;
        }
        let (pu, pv) = surface.periodic();
        let periods = (if pu { u1 - u0 } else { 0.0 }, if pv { v1 - v0 } else { 0.0 });
        Some(Trim { polygons, periods, pieces })
    }

    /// The sampled boundary points in model space.
    pub(crate) fn boundary_points(&self) -> impl Iterator<Item = &Point3> {
        self.pieces.iter().flat_map(|p| p.samples.iter().map(|s| &s.1))
    }

    /// True when (u, v) lies inside the loops (even–odd rule; periodic shifts tried).
    pub(crate) fn contains(&self, u: f64, v: f64) -> bool {
        let shifts = |p: f64| if p > 0.0 { vec![0.0, -p, p] } else { vec![0.0] };
        for du in shifts(self.periods.0) {
            for dv in shifts(self.periods.1) {
                let q = Point2::new(u + du, v + dv);
                let mut inside = false;
                for poly in &self.polygons {
                    if crossings(poly, &q) {
                        inside = !inside;
                    }
                }
                if inside {
                    return true;
                }
            }
        }
        false
    }

    /// The nearest boundary point of the face to x: (u, v, point, distance).
    pub(crate) fn nearest_on_boundary(&self, surface: &Surface, x: &Point3) -> (f64, f64, Point3, f64) {
        let mut best = (usize::MAX, 0usize, f64::INFINITY);
        for (i, piece) in self.pieces.iter().enumerate() {
            for (k, w) in piece.samples.windows(2).enumerate() {
                let d = Aabb::segment_distance(x, &w[0].1, &w[1].1);
                if d < best.2 {
                    best = (i, k, d);
                }
            }
        }
        let piece = &self.pieces[best.0];
        let k = best.1;
        let lo = piece.samples[k.saturating_sub(1)].0;
        let hi = piece.samples[(k + 2).min(piece.samples.len() - 1)].0;
        let at = |t: f64| {
            let p = piece.pcurve.point(t);
            let s = surface.point(p.x, p.y);
            (p.x, p.y, s, (s - x).norm())
        };
        // Golden-section search on the distance in [lo, hi].
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let (mut a, mut b) = (lo, hi);
        let mut c = b - g * (b - a);
        let mut d = a + g * (b - a);
        let (mut fc, mut fd) = (at(c).3, at(d).3);
        for _ in 0..REFINE_ITERATIONS {
            if fc < fd {
                b = d;
                d = c;
                fd = fc;
                c = b - g * (b - a);
                fc = at(c).3;
            } else {
                a = c;
                c = d;
                fc = fd;
                d = a + g * (b - a);
                fd = at(d).3;
            }
        }
        let mut result = at(0.5 * (a + b));
        // Never worse than the best sample point.
        for &(t, p) in &piece.samples[k..=(k + 1).min(piece.samples.len() - 1)] {
            if (p - x).norm() < result.3 {
                result = at(t);
            }
        }
        result
    }
}

fn signed_area(poly: &[Point2]) -> f64 {
    let n = poly.len();
    (0..n).map(|i| 0.5 * (poly[i].x * poly[(i + 1) % n].y - poly[(i + 1) % n].x * poly[i].y)).sum()
}

/// Odd number of crossings of the ray from q towards +u.
fn crossings(poly: &[Point2], q: &Point2) -> bool {
    let n = poly.len();
    let mut odd = false;
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a.y > q.y) != (b.y > q.y) {
            let x = a.x + (q.y - a.y) / (b.y - a.y) * (b.x - a.x);
            if x > q.x {
                odd = !odd;
            }
        }
    }
    odd
}
