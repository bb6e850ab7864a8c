//! Line sources A–B (paper Fig. 2): r is the distance to the projection of x on the segment,
//! clamped to its ends; Δs₀, a and ΔS₀ vary linearly from A to B with the projection's parameter.

use geometry::Point3;

use super::{Direction, Stretch};
use crate::growth::Growth;
use crate::size::Contribution;

/// A line source.
#[derive(Clone, Debug, PartialEq)]
pub struct LineSource {
    /// End A.
    pub a: Point3,
    /// End B.
    pub b: Point3,
    /// Δs₀ at A and at B.
    pub spacing: [f64; 2],
    /// a at A and at B.
    pub strength: [f64; 2],
    /// Optional stretching: along the line (`Axial`) or a fixed direction.
    pub stretch: Option<Stretch>,
}

impl LineSource {
    /// The foot parameter t ∈ [0, 1] of x and the foot point A + t(B − A).
    pub fn foot(&self, x: &Point3) -> (f64, Point3) {
        let ab = self.b - self.a;
        let t = ((x - self.a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
        (t, self.a + ab * t)
    }

    pub(crate) fn contribution(&self, x: &Point3, growth: &Growth) -> Contribution {
        let (t, foot) = self.foot(x);
        let lerp = |v: [f64; 2]| v[0] + (v[1] - v[0]) * t;
        let r = (x - foot).norm();
        let primary = lerp(self.spacing);
        let spacing = growth.spacing(primary, lerp(self.strength), r);
        let (ratio, direction) = match self.stretch {
            Some(Stretch { ratio, direction: Direction::Fixed(d) }) => (ratio, d),
            Some(Stretch { ratio, .. }) => (ratio, (self.b - self.a).normalize()),
            None => (1.0, geometry::Vector3::zeros()),
        };
        Contribution { distance: r, spacing, primary, ratio, direction }
    }
}
