//! Point sources: r = |x − c|.

use geometry::Point3;

use super::{uniform_contribution, Stretch};
use crate::growth::Growth;
use crate::size::Contribution;

/// A point source.
#[derive(Clone, Debug, PartialEq)]
pub struct PointSource {
    /// Its position.
    pub center: Point3,
    /// Δs₀.
    pub spacing: f64,
    /// a.
    pub strength: f64,
    /// Optional stretching along a fixed direction.
    pub stretch: Option<Stretch>,
}

impl PointSource {
    pub(crate) fn contribution(&self, x: &Point3, growth: &Growth) -> Contribution {
        uniform_contribution((x - self.center).norm(), self.spacing, self.strength, &self.stretch, growth)
    }
}
