//! Bounding-box auxiliary sources (paper "Bounding-Box Concept", eqs. 8–9, Table 1, Figs. 6–7).
//!
//! Each surface source gets an axis-aligned box (its extent enlarged by [`BOX_MARGIN`]); each
//! of the six box faces carries an m × m grid of values computed once from the source. A target
//! point inside the box queries the surface itself. Outside, its zone ξ = I + J + K (eqs. 8–9)
//! says whether it projects on a corner, an edge or a face of the box (Table 1) — equivalently,
//! its coordinates are clamped into the box — and the face values are interpolated there:
//!
//! * [`BoxMode::Paper`]: the nodes store the spacing the source gives at them (eq. 4) and the
//!   box face acts as a new source: Δs = Δs(h_box, a, |x − q|), q the projection on the box.
//! * [`BoxMode::Footpoint`] (ours): the nodes store the source's foot point f and its Δs₀ there;
//!   the growth is measured from the true surface point: Δs = Δs(Δs₀(f), a, |x − f|), f the
//!   stored foot point nearest to x (a small point tree per box).
//! * [`BoxMode::Direct`]: no boxes; every query projects on the surface (the reference).

use std::fmt;
use std::str::FromStr;

use geometry::{Aabb, Point3, Vector3};
use rayon::prelude::*;

use crate::growth::Growth;
use crate::nearest::PointTree;
use crate::size::Contribution;
use crate::source::SurfaceSource;

/// How surface sources are queried.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum BoxMode {
    /// The paper's bounding boxes: the box face is a new source.
    Paper,
    /// Bounding boxes that store the source's foot points (default).
    #[default]
    Footpoint,
    /// No boxes: project on the surface for every query.
    Direct,
}

impl BoxMode {
    /// The names the case file and the command line accept.
    pub const NAMES: [&'static str; 3] = ["paper", "footpoint", "direct"];
}

impl FromStr for BoxMode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "paper" => Ok(BoxMode::Paper),
            "footpoint" => Ok(BoxMode::Footpoint),
            "direct" => Ok(BoxMode::Direct),
            _ => Err(format!("`{s}` is not a bounding-box mode; accepted: paper, footpoint, direct")),
        }
    }
}

impl fmt::Display for BoxMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            BoxMode::Paper => "paper",
            BoxMode::Footpoint => "footpoint",
            BoxMode::Direct => "direct",
        })
    }
}

/// m of the m × m face grids when the case does not say (the paper's 20).
pub const DEFAULT_BOX_GRID: usize = 20;

/// The box is the source's extent enlarged on every side by this fraction of its diagonal
/// ("slightly enlarged"; it keeps the box faces off the surface, where the foot point changes
/// fastest).
pub const BOX_MARGIN: f64 = 0.05;

/// The zone ξ = I + J + K of a point relative to a box (eqs. 8–9): I = 100, 200, 300 for
/// x ≤ x_min, inside, x ≥ x_max; J = 10, 20, 30 for y; K = 1, 2, 3 for z. 222 is inside.
pub fn zone(b: &Aabb, x: &Point3) -> u16 {
    let digit = |k: usize| -> u16 {
        if x[k] <= b.min[k] {
            1
        } else if x[k] < b.max[k] {
            2
        } else {
            3
        }
    };
    100 * digit(0) + 10 * digit(1) + digit(2)
}

/// The box element a zone projects to (Table 1, with Fig. 7's labels: C1–C8 corners, E1–E12
/// edges, F1–F6 faces, "source" for 222). The paper's Table 1 gives E5 for both 123 and 213;
/// 213 (y ≤ y_min, z ≥ z_max) is the edge opposite E3 across the box height, E7.
pub fn element(zone: u16) -> &'static str {
    match zone {
        111 => "C1",
        311 => "C2",
        131 => "C3",
        331 => "C4",
        113 => "C5",
        313 => "C6",
        133 => "C7",
        333 => "C8",
        121 => "E1",
        321 => "E2",
        211 => "E3",
        231 => "E4",
        123 => "E5",
        323 => "E6",
        213 => "E7",
        233 => "E8",
        112 => "E9",
        312 => "E10",
        132 => "E11",
        332 => "E12",
        122 => "F1",
        322 => "F2",
        212 => "F3",
        232 => "F4",
        221 => "F5",
        223 => "F6",
        222 => "source",
        _ => "invalid zone",
    }
}

/// Values stored at one node of a box face.
#[derive(Clone, Copy, Debug, PartialEq)]
struct BoxNode {
    /// The source's foot point of the node.
    foot: Point3,
    /// Δs₀ at the foot point.
    ds0: f64,
    /// The spacing the source gives at the node (eq. 4), for the paper's variant.
    spacing: f64,
    /// ρ at the foot point.
    ratio: f64,
    /// d at the foot point.
    direction: Vector3,
}

/// The bounding box of one surface source with its six m × m face grids.
#[derive(Clone, Debug)]
pub struct SourceBox {
    aabb: Aabb,
    m: usize,
    /// Face f (axis f/2 at its min for even f, max for odd f), node (i, j) at f·m² + i + j·m,
    /// i along axis (f/2 + 1) mod 3, j along axis (f/2 + 2) mod 3.
    nodes: Vec<BoxNode>,
    /// Points of the surface for the footpoint variant: the distinct foot points of the nodes
    /// and samples of the surface, with the source's values there.
    feet: PointTree,
    /// Δs₀, ρ and d at each point of `feet`.
    foot_values: Vec<(f64, f64, Vector3)>,
    /// The smallest Δs₀ of `foot_values`.
    min_foot_spacing: f64,
    strength: f64,
}

impl SourceBox {
    /// Build the box of `source` with m × m face grids (the nodes are projected in parallel;
    /// the result does not depend on the thread count).
    pub fn build(source: &SurfaceSource, growth: &Growth, m: usize) -> SourceBox {
        let m = m.max(2);
        let ext = source.extent();
        let aabb = ext.inflated(BOX_MARGIN * ext.diagonal().max(f64::MIN_POSITIVE));
        let nodes = (0..6 * m * m)
            .into_par_iter()
            .map(|k| {
                let p = node_point(&aabb, m, k);
                let foot = source.foot(&p);
                let (ds0, ratio, direction) = source.at_foot(&foot);
                BoxNode {
                    foot: foot.point,
                    ds0,
                    spacing: growth.spacing(ds0, source.strength, foot.distance),
                    ratio,
                    direction,
                }
            })
            .collect::<Vec<BoxNode>>();
        // Candidate foot points: the nodes' feet (many nodes share one — an edge or a corner of
        // the surface) and samples of the surface, twice as dense as its Δs₀ grid (which cover
        // the parts of the surface whose feet the box grid samples sparsely, such as a concave
        // side seen from afar).
        let mut candidates: Vec<(Point3, (f64, f64, Vector3))> =
            nodes.iter().map(|n| (n.foot, (n.ds0, n.ratio, n.direction))).collect();
        candidates.extend(source.surface_samples(SAMPLE_REFINEMENT));
        let key = |p: &Point3| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
        let mut order: Vec<usize> = (0..candidates.len()).collect();
        order.sort_by_key(|&i| (key(&candidates[i].0), i));
        order.dedup_by_key(|i| key(&candidates[*i].0));
        let feet = PointTree::new(order.iter().map(|&i| candidates[i].0).collect());
        let foot_values: Vec<(f64, f64, Vector3)> = order.iter().map(|&i| candidates[i].1).collect();
        let min_foot_spacing = foot_values.iter().map(|v| v.0).fold(f64::INFINITY, f64::min);
        SourceBox { aabb, m, nodes, feet, foot_values, min_foot_spacing, strength: source.strength }
    }

    /// The box.
    pub fn aabb(&self) -> &Aabb {
        &self.aabb
    }

    /// True when x is inside the box (zone 222), where the surface itself is queried.
    pub fn contains(&self, x: &Point3) -> bool {
        (0..3).all(|k| x[k] > self.aabb.min[k] && x[k] < self.aabb.max[k])
    }

    /// The smallest spacing any query outside the box can start from.
    pub fn min_spacing(&self) -> f64 {
        self.nodes.iter().map(|n| n.ds0.min(n.spacing)).fold(f64::INFINITY, f64::min)
    }

    /// The contribution at x outside the box (Table 1's projection, then `mode`'s growth).
    pub fn contribution(&self, x: &Point3, mode: BoxMode, growth: &Growth) -> Contribution {
        // Project onto the box: clamping the coordinates lands on the corner, edge or face of
        // Table 1. The first axis on which x is outside picks the face grid; on an edge or a
        // corner the grids of the faces meeting there hold the same nodes and values.
        let mut q = *x;
        for k in 0..3 {
            q[k] = x[k].clamp(self.aabb.min[k], self.aabb.max[k]);
        }
        let axis = (0..3).find(|&k| x[k] <= self.aabb.min[k] || x[k] >= self.aabb.max[k]).unwrap_or(0);
        let face = 2 * axis + usize::from(x[axis] >= self.aabb.max[axis]);
        let (corners, w) = self.cell(face, &q);
        let mix = |f: &dyn Fn(&BoxNode) -> f64| -> f64 { (0..4).map(|k| w[k] * f(corners[k])).sum() };
        let ratio = mix(&|c| c.ratio);
        let mut direction = Vector3::zeros();
        for k in 0..4 {
            // Directions are sign-free: align before averaging.
            let d = corners[k].direction;
            direction += if d.dot(&corners[0].direction) < 0.0 { -d } else { d } * w[k];
        }
        let direction = if direction.norm() > 0.0 { direction.normalize() } else { direction };
        if mode == BoxMode::Paper {
            // The box face acts as a new source: its stored spacing is its Δs₀.
            let r = (x - q).norm();
            let primary = mix(&|c| c.spacing);
            return Contribution {
                distance: r,
                spacing: growth.spacing(primary, self.strength, r),
                primary,
                ratio,
                direction,
            };
        }
        // Footpoint: every point of the segment from x to its foot f has the foot f, and that
        // segment crosses the box surface: so f is the foot of a box-surface point, and the
        // stored foot point nearest to x stands for it. Each stored foot is a point of the
        // surface, so |x − f| ≥ r, and the distance is stationary at the true foot: a stored
        // foot δ from it costs O(δ²/r) in r.
        let Some((k, r)) = self.feet.nearest(x) else {
            return Contribution {
                distance: f64::INFINITY,
                spacing: f64::INFINITY,
                primary: f64::INFINITY,
                ratio: 1.0,
                direction,
            };
        };
        let (ds0, ratio, direction) = self.foot_values[k];
        Contribution { distance: r, spacing: growth.spacing(ds0, self.strength, r), primary: ds0, ratio, direction }
    }

    /// The footpoint spacing at x when it can be below `best` (infinity otherwise): only stored
    /// feet within (best − Δs₀,min)·a/Γ of x are searched (the growth law is at least linear).
    pub fn footpoint_below(&self, x: &Point3, growth: &Growth, best: f64) -> f64 {
        let reach = if growth.gamma > 0.0 {
            ((best * (1.0 + 1e-12) - self.min_foot_spacing) * self.strength / growth.gamma).max(0.0)
        } else {
            f64::INFINITY
        };
        match self.feet.nearest_within(x, reach) {
            Some((k, r)) => growth.spacing(self.foot_values[k].0, self.strength, r),
            None => f64::INFINITY,
        }
    }

    /// The four nodes of the cell of face `face` holding the box-surface point p, with their
    /// bilinear weights.
    fn cell(&self, face: usize, p: &Point3) -> ([&BoxNode; 4], [f64; 4]) {
        let axis = face / 2;
        let (a1, a2) = ((axis + 1) % 3, (axis + 2) % 3);
        let m = self.m;
        let at = |k: usize| -> (usize, f64) {
            let w = self.aabb.max[k] - self.aabb.min[k];
            let s =
                if w > 0.0 { ((p[k] - self.aabb.min[k]) / w * (m - 1) as f64).clamp(0.0, (m - 1) as f64) } else { 0.0 };
            let i = (s.floor() as usize).min(m - 2);
            (i, s - i as f64)
        };
        let (i, a) = at(a1);
        let (j, b) = at(a2);
        let base = face * m * m;
        let n = |i: usize, j: usize| &self.nodes[base + i + j * m];
        (
            [n(i, j), n(i + 1, j), n(i, j + 1), n(i + 1, j + 1)],
            [(1.0 - a) * (1.0 - b), a * (1.0 - b), (1.0 - a) * b, a * b],
        )
    }
}

/// Surface samples per Δs₀-grid cell and direction, for the footpoint variant's candidates.
const SAMPLE_REFINEMENT: usize = 1;

/// Model-space position of box node k.
fn node_point(b: &Aabb, m: usize, k: usize) -> Point3 {
    let face = k / (m * m);
    let (i, j) = ((k % (m * m)) % m, (k % (m * m)) / m);
    let axis = face / 2;
    let (a1, a2) = ((axis + 1) % 3, (axis + 2) % 3);
    let mut p = Point3::origin();
    p[axis] = if face.is_multiple_of(2) { b.min[axis] } else { b.max[axis] };
    p[a1] = b.min[a1] + (b.max[a1] - b.min[a1]) * i as f64 / (m - 1) as f64;
    p[a2] = b.min[a2] + (b.max[a2] - b.min[a2]) * j as f64 / (m - 1) as f64;
    p
}
