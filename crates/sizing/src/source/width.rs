//! The width of a model face: how far it is across, at points of its boundary — the thin-face
//! option of surface sources (SPEC §2, issue #28's proximity sizing; AFLR4's and Pointwise's
//! "the curvature option's twin").
//!
//! The width at a boundary point p is the distance from p to the nearest point q of the face's
//! boundary on an edge that shares no vertex with p's edge, counted only when the chord p–q
//! crosses the face: the midpoint of their parameters lies inside the loops. So a strip (a blunt
//! trailing edge's base) gets its breadth all along it, while the boundary seen across a hole (a
//! wing root in a symmetry plane) and the two sides of a corner do not count: a sharp corner has
//! no width, it has an angle, and no spacing makes that angle larger.
//!
//! A grid node of the source takes the width of the nearest boundary sample, when it lies within
//! that width of it.

use geometry::brep::Loop;
use geometry::{Model, Point2, Point3, Vector3};

use super::trim::Trim;
use crate::nearest::PointTree;

/// Boundary samples per edge, evenly in its parameter: the width is measured to the samples'
/// chords, so they need only follow the edge's shape.
const SAMPLES_PER_EDGE: usize = 64;

/// A chord counts as across the face when it makes at least 45° with the boundary at its start:
/// |cos| ≤ this.
const ACROSS: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// A chord's midpoint lies at least this fraction of its length from the boundary.
const CLEAR: f64 = 0.25;

/// One boundary sample: where it is, on which edge, its (u, v), and its width.
#[derive(Clone, Copy, Debug)]
struct Sample {
    point: Point3,
    uv: Point2,
    edge: usize,
    width: f64,
}

/// The widths of a face along its boundary.
#[derive(Clone, Debug)]
pub(crate) struct Width {
    samples: Vec<Sample>,
    /// The samples' points, for the nearest one to a query.
    tree: PointTree,
}

impl Width {
    /// The widths of a face — `loops`, `trim` its trimmed region — of `model`, those below
    /// `reach` (a width past it asks nothing of the grid: its spacing would be larger than the
    /// field's largest); a width below `floor` (a sliver the sewing tolerance cannot tell from
    /// a line) is not counted. None when no boundary point has a width.
    ///
    /// Each sample's candidates are the chords with a sample within `reach` and a chord's
    /// length of it, nearest first; the first that passes the tests below is its width.
    pub(crate) fn of(model: &Model, loops: &[Loop], trim: Option<&Trim>, floor: f64, reach: f64) -> Option<Width> {
        let mut samples = sampled(model, loops);
        let tree = PointTree::new(samples.iter().map(|s| s.point).collect());
        let longest = samples
            .windows(2)
            .filter(|w| w[0].edge == w[1].edge)
            .map(|w| (w[1].point - w[0].point).norm())
            .fold(0.0, f64::max);
        let touches = |a: usize, b: usize| {
            let (va, vb) = (model.edges[a].vertices, model.edges[b].vertices);
            a == b || va.iter().any(|v| vb.contains(v))
        };
        let inside = |uv: Point2| trim.is_none_or(|t| t.contains(uv.x, uv.y));
        let chords = Chords { samples: &samples, tree: &tree, longest };
        let widths: Vec<f64> = (0..samples.len())
            .map(|i| {
                let p = &samples[i];
                let tangent = tangent(&samples, i);
                // (distance, chord start, place along the chord)
                let mut candidates: Vec<(f64, usize, f64)> = chords
                    .near(&p.point, reach)
                    .into_iter()
                    .filter(|&j| !touches(p.edge, samples[j].edge))
                    .map(|j| {
                        let (s, q) = nearest_on(&p.point, &samples[j].point, &samples[j + 1].point);
                        ((q - p.point).norm(), j, s)
                    })
                    .filter(|&(d, _, _)| d < reach && d >= floor)
                    .collect();
                candidates.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                candidates
                    .into_iter()
                    .find(|&(d, j, s)| {
                        let (q0, q1) = (&samples[j], &samples[j + 1]);
                        let q = q0.point + (q1.point - q0.point) * s;
                        let chord = q - p.point;
                        // Across the face: off the boundary's own direction at p, and through
                        // the face — the chord's midpoint inside the loops in (u, v), not in a
                        // hole, and clear of the boundary (a chord along a third edge, the side
                        // of a rectangular hole between its top and bottom, measures that edge).
                        if chord.dot(&tangent).abs() > ACROSS * d {
                            return false;
                        }
                        let quv = q0.uv + (q1.uv - q0.uv) * s;
                        let mid = nalgebra::center(&p.point, &q);
                        inside(Point2::new(0.5 * (p.uv.x + quv.x), 0.5 * (p.uv.y + quv.y)))
                            && !chords.any_within(&mid, CLEAR * d)
                    })
                    .map_or(f64::INFINITY, |(d, _, _)| d)
            })
            .collect();
        for (s, w) in samples.iter_mut().zip(widths) {
            s.width = w;
        }
        samples.iter().any(|s| s.width.is_finite()).then_some(Width { samples, tree })
    }

    /// The width at the boundary point nearest x (between the samples of the chords beside
    /// the sample nearest x), when x lies within it of that point (a point further in is where
    /// the face is wider); infinite otherwise.
    pub(crate) fn at(&self, x: &Point3) -> f64 {
        let Some((i, _)) = self.tree.nearest(x) else { return f64::INFINITY };
        let mut best = (f64::INFINITY, f64::INFINITY);
        for j in [i.wrapping_sub(1), i] {
            let (Some(a), Some(b)) = (self.samples.get(j), self.samples.get(j.wrapping_add(1))) else { continue };
            if a.edge != b.edge {
                continue;
            }
            let (s, q) = nearest_on(x, &a.point, &b.point);
            let d = (x - q).norm();
            if d < best.0 {
                let w = if a.width.is_finite() && b.width.is_finite() {
                    (1.0 - s) * a.width + s * b.width
                } else {
                    a.width.min(b.width)
                };
                best = (d, w);
            }
        }
        if best.0 <= best.1 {
            best.1
        } else {
            f64::INFINITY
        }
    }

    /// The least width.
    pub(crate) fn least(&self) -> f64 {
        self.samples.iter().map(|s| s.width).fold(f64::INFINITY, f64::min)
    }
}

/// The face's boundary samples, edge by edge (degenerate edges left out): each at the same
/// fraction of its edge's model-space curve (what the surface grid follows, where a file's
/// trimming curve may stray from it) and of the trimming curve (for its (u, v)).
fn sampled(model: &Model, loops: &[Loop]) -> Vec<Sample> {
    let mut samples = Vec::new();
    for c in loops.iter().flat_map(|l| l.coedges.iter()) {
        if model.edges[c.edge.index()].degenerate {
            continue;
        }
        let (t0, t1) = c.pcurve.range();
        for k in 0..SAMPLES_PER_EDGE {
            let f = k as f64 / (SAMPLES_PER_EDGE - 1) as f64;
            let uv = c.pcurve.point(t0 + f * (t1 - t0));
            let point = model.edge_point(c.edge, if c.same_sense { f } else { 1.0 - f });
            samples.push(Sample { point, uv: Point2::new(uv.x, uv.y), edge: c.edge.index(), width: f64::INFINITY });
        }
    }
    samples
}

/// The unit tangent of the boundary at sample i (by its neighbours on the same edge).
fn tangent(samples: &[Sample], i: usize) -> Vector3 {
    let edge = samples[i].edge;
    let before = if i > 0 && samples[i - 1].edge == edge { i - 1 } else { i };
    let after = if i + 1 < samples.len() && samples[i + 1].edge == edge { i + 1 } else { i };
    let t = samples[after].point - samples[before].point;
    let n = t.norm();
    if n > 0.0 {
        t / n
    } else {
        Vector3::zeros()
    }
}

/// The point of segment a–b nearest x, and its place s ∈ [0, 1] along it.
fn nearest_on(x: &Point3, a: &Point3, b: &Point3) -> (f64, Point3) {
    let e = b - a;
    let l2 = e.norm_squared();
    let s = if l2 > 0.0 { ((x - a).dot(&e) / l2).clamp(0.0, 1.0) } else { 0.0 };
    (s, a + e * s)
}

/// The boundary's chords (consecutive samples of one edge), found by place.
struct Chords<'a> {
    samples: &'a [Sample],
    tree: &'a PointTree,
    /// The longest chord.
    longest: f64,
}

impl Chords<'_> {
    /// The chords (by their first sample) that may come within `radius` of x: those with a
    /// sample within `radius` and the longest chord of it. Sorted.
    fn near(&self, x: &Point3, radius: f64) -> Vec<usize> {
        let mut found = Vec::new();
        self.tree.within(x, radius + self.longest, &mut found);
        let mut out: Vec<usize> = found
            .iter()
            .flat_map(|&j| [j.wrapping_sub(1), j])
            .filter(|&j| j < self.samples.len().saturating_sub(1) && self.samples[j].edge == self.samples[j + 1].edge)
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Some chord passes strictly within `radius` of x.
    fn any_within(&self, x: &Point3, radius: f64) -> bool {
        self.near(x, radius).into_iter().any(|j| {
            let q = nearest_on(x, &self.samples[j].point, &self.samples[j + 1].point).1;
            (x - q).norm() < radius
        })
    }
}
