//! Volume sources (paper Figs. 8–10): spheres, cylinders and cones, solid (Rᵢ = 0) or hollow
//! (Rᵢ > 0).
//!
//! A cone (or cylinder) is a solid of revolution, so the closest point of x lies in the
//! meridional half-plane through x. In that plane, with t the axial coordinate from end 1 and ρ
//! the radial distance, the source is the trapezoid
//!
//! ```text
//! (0, Rᵢ₁) — (L, Rᵢ₂) — (L, R₂) — (0, R₁)
//! ```
//!
//! and the paper's nine projection zones (Fig. 9) are: inside (r = 0), the four sides (outer
//! wall, inner wall — the hole —, end 1, end 2) and the four corners. The exact distance is the
//! 2-D distance from (t, ρ) to the trapezoid, found by projecting on its four sides.

use geometry::{Aabb, Point3, Vector3};

use super::{uniform_contribution, Direction, Stretch};
use crate::growth::Growth;
use crate::size::Contribution;

/// A sphere source: r = 0 between `inner_radius` and `radius`, grows outside and in the hole.
#[derive(Clone, Debug, PartialEq)]
pub struct SphereSource {
    /// Centre.
    pub center: Point3,
    /// Outer radius R_o.
    pub radius: f64,
    /// Inner radius Rᵢ (0: solid).
    pub inner_radius: f64,
    /// Δs₀.
    pub spacing: f64,
    /// a.
    pub strength: f64,
    /// Optional stretching along a fixed direction.
    pub stretch: Option<Stretch>,
}

impl SphereSource {
    pub(crate) fn bounds(&self) -> Aabb {
        let r = Vector3::repeat(self.radius);
        Aabb { min: self.center - r, max: self.center + r }
    }

    /// The shortest distance from x to the source.
    pub fn distance(&self, x: &Point3) -> f64 {
        let d = (x - self.center).norm();
        if d > self.radius {
            d - self.radius
        } else if d < self.inner_radius {
            self.inner_radius - d
        } else {
            0.0
        }
    }

    pub(crate) fn contribution(&self, x: &Point3, growth: &Growth) -> Contribution {
        uniform_contribution(self.distance(x), self.spacing, self.strength, &self.stretch, growth)
    }
}

/// A cylinder or cone source from `end1` to `end2`.
#[derive(Clone, Debug, PartialEq)]
pub struct ConeSource {
    /// Centre of end 1.
    pub end1: Point3,
    /// Centre of end 2.
    pub end2: Point3,
    /// Outer radius at each end (a cylinder has equal radii; a cone may have 0 at one end).
    pub radius: [f64; 2],
    /// Inner radius at each end (0 for a solid source).
    pub inner_radius: [f64; 2],
    /// Δs₀ at each end, linear along the axis.
    pub spacing: [f64; 2],
    /// a at each end, linear along the axis.
    pub strength: [f64; 2],
    /// Optional stretching.
    pub stretch: Option<Stretch>,
    /// The stretch ratio at each end after the limit of eq. (10) (circumferential only; filled
    /// when the field is built).
    pub(crate) ratio_ends: [f64; 2],
}

/// Where x lies relative to a cone source, in its meridional half-plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConeFoot {
    /// Shortest distance from x to the source.
    pub distance: f64,
    /// Axial parameter of the foot point, in [0, 1] (0 at end 1).
    pub t: f64,
    /// Radial distance of x from the axis.
    pub rho: f64,
    /// Unit radial direction at x (zero on the axis).
    pub radial: Vector3,
    /// True when the nearest wall is the inner one (x in or near the hole).
    pub inner: bool,
}

impl ConeSource {
    /// A source with the given geometry and spacing, isotropic, strength 1.
    pub fn new(end1: Point3, end2: Point3, radius: [f64; 2], inner_radius: [f64; 2], spacing: [f64; 2]) -> Self {
        ConeSource {
            end1,
            end2,
            radius,
            inner_radius,
            spacing,
            strength: [1.0, 1.0],
            stretch: None,
            ratio_ends: [1.0, 1.0],
        }
    }

    /// True when both radii are equal.
    pub fn is_cylinder(&self) -> bool {
        self.radius[0] == self.radius[1]
    }

    pub(crate) fn check(&self) -> Result<(), String> {
        if !self.end1.iter().chain(self.end2.iter()).all(|c| c.is_finite()) {
            return Err("end1 and end2 must be finite".into());
        }
        if !((self.end2 - self.end1).norm() > 0.0) {
            return Err("the source has zero length: end1 and end2 coincide".into());
        }
        let [r1, r2] = self.radius;
        if !(r1 >= 0.0 && r2 >= 0.0 && r1.max(r2) > 0.0 && r1.is_finite() && r2.is_finite()) {
            return Err(format!("radii ({r1}, {r2}) must be ≥ 0 and not both 0"));
        }
        for k in 0..2 {
            let ri = self.inner_radius[k];
            if !(ri >= 0.0 && ri <= self.radius[k]) {
                return Err(format!("inner radius {ri} at end {} must lie in [0, {}]", k + 1, self.radius[k]));
            }
            for (name, v) in [("spacing", self.spacing[k]), ("strength", self.strength[k])] {
                if !(v > 0.0 && v.is_finite()) {
                    return Err(format!("{name} at end {} must be positive and finite (got {v})", k + 1));
                }
            }
        }
        if self.inner_radius[0] >= self.radius[0] && self.inner_radius[1] >= self.radius[1] {
            return Err("the inner radius equals the outer radius at both ends: the source is empty".into());
        }
        Ok(())
    }

    /// Apply eq. (10), ΔS₀ ≤ √(Δs₀(R_o − Δs₀/4)), at each end of a circumferential stretching;
    /// returns a warning when the request was clamped.
    pub(crate) fn limit_circumferential(&mut self) -> Option<String> {
        let Stretch { ratio, direction } = self.stretch?;
        self.ratio_ends = [ratio, ratio];
        if direction != Direction::Circumferential {
            return None;
        }
        let mut clamped = Vec::new();
        for k in 0..2 {
            let ds0 = self.spacing[k];
            let bound = (ds0 * (self.radius[k] - 0.25 * ds0)).max(0.0).sqrt(); // eq. (10)
            let wanted = ratio * ds0;
            if wanted > bound {
                let limited = (bound / ds0).max(1.0_f64.min(ratio));
                self.ratio_ends[k] = limited;
                clamped.push(format!(
                    "at end {}: ΔS₀ = {wanted} exceeds √(Δs₀(R_o − Δs₀/4)) = {bound} (eq. 10), ratio limited to {limited}",
                    k + 1
                ));
            }
        }
        if clamped.is_empty() {
            None
        } else {
            Some(format!("circumferential stretching clamped {}", clamped.join("; ")))
        }
    }

    pub(crate) fn bounds(&self) -> Aabb {
        // The box of the two end discs: a disc of radius R with unit normal v spans
        // R·√(1 − v_k²) along axis k.
        let v = (self.end2 - self.end1).normalize();
        let mut b = Aabb::empty();
        for (c, r) in [(self.end1, self.radius[0]), (self.end2, self.radius[1])] {
            let e = Vector3::from_fn(|k, _| r * (1.0 - v[k] * v[k]).max(0.0).sqrt());
            b.grow(&(c - e));
            b.grow(&(c + e));
        }
        b
    }

    /// The meridional coordinates of x and its shortest distance to the source (all nine
    /// zones).
    pub fn foot(&self, x: &Point3) -> ConeFoot {
        let axis = self.end2 - self.end1;
        let len = axis.norm();
        let v = axis / len;
        let d = x - self.end1;
        let t = d.dot(&v);
        let radial_vec = d - v * t;
        let rho = radial_vec.norm();
        let radial = if rho > 1e-14 * len { radial_vec / rho } else { Vector3::zeros() };
        let [r1, r2] = self.radius;
        let [i1, i2] = self.inner_radius;
        let s = t / len;
        let inside_axially = (0.0..=1.0).contains(&s);
        let outer_at = r1 + (r2 - r1) * s.clamp(0.0, 1.0);
        let inner_at = i1 + (i2 - i1) * s.clamp(0.0, 1.0);
        if inside_axially && rho <= outer_at && rho >= inner_at {
            let inner = inner_at > 0.0 && rho - inner_at < outer_at - rho;
            return ConeFoot { distance: 0.0, t: s, rho, radial, inner };
        }
        // Outside: the nearest of the four sides of the trapezoid.
        let q = (t, rho);
        let sides = [
            ((0.0, i1), (len, i2), true),  // inner wall (the axis for a solid source)
            ((len, i2), (len, r2), false), // end 2
            ((len, r2), (0.0, r1), false), // outer wall
            ((0.0, r1), (0.0, i1), false), // end 1
        ];
        let mut best = (f64::INFINITY, 0.0, false);
        for (a, b, inner) in sides {
            let (dist, foot_t) = segment_distance(q, a, b);
            if dist < best.0 {
                best = (dist, foot_t, inner);
            }
        }
        ConeFoot { distance: best.0, t: (best.1 / len).clamp(0.0, 1.0), rho, radial, inner: best.2 && i1.max(i2) > 0.0 }
    }

    pub(crate) fn contribution(&self, x: &Point3, growth: &Growth) -> Contribution {
        let f = self.foot(x);
        let lerp = |v: [f64; 2]| v[0] + (v[1] - v[0]) * f.t;
        let primary = lerp(self.spacing);
        let spacing = growth.spacing(primary, lerp(self.strength), f.distance);
        let (ratio, direction) = self.stretching(&f);
        Contribution { distance: f.distance, spacing, primary, ratio, direction }
    }

    /// ρ and d at x (SPEC §2 "Stretching modes").
    fn stretching(&self, f: &ConeFoot) -> (f64, Vector3) {
        let Some(st) = self.stretch else {
            return (1.0, Vector3::zeros());
        };
        let v = (self.end2 - self.end1).normalize();
        let len = (self.end2 - self.end1).norm();
        let ratio = self.ratio_ends[0] + (self.ratio_ends[1] - self.ratio_ends[0]) * f.t;
        match st.direction {
            Direction::Fixed(d) => (st.ratio, d),
            Direction::Axial | Direction::U | Direction::V => (ratio, v),
            Direction::Tangential => {
                if f.radial == Vector3::zeros() {
                    return (ratio, v);
                }
                let [a, b] = if f.inner { self.inner_radius } else { self.radius };
                ((ratio), (v * len + f.radial * (b - a)).normalize())
            }
            Direction::Circumferential => {
                if f.radial == Vector3::zeros() {
                    return (1.0, Vector3::zeros());
                }
                let outer = self.radius[0] + (self.radius[1] - self.radius[0]) * f.t;
                let fraction = if outer > 0.0 { (f.rho / outer).min(1.0) } else { 1.0 };
                (1.0 + (ratio - 1.0) * fraction, v.cross(&f.radial))
            }
        }
    }
}

/// Distance from q to the segment a–b in the (t, ρ) plane, and the t coordinate of the foot.
fn segment_distance(q: (f64, f64), a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    let (ex, ey) = (b.0 - a.0, b.1 - a.1);
    let len2 = ex * ex + ey * ey;
    let s = if len2 > 0.0 { (((q.0 - a.0) * ex + (q.1 - a.1) * ey) / len2).clamp(0.0, 1.0) } else { 0.0 };
    let (fx, fy) = (a.0 + ex * s, a.1 + ey * s);
    (((q.0 - fx).powi(2) + (q.1 - fy).powi(2)).sqrt(), fx)
}
