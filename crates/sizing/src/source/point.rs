//! Point sources: r = |x − c|.

use geometry::Point3;

use super::{fixed_stretch, Stretch};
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
        let r = (x - self.center).norm();
        let (ratio, direction) = fixed_stretch(&self.stretch);
        Contribution {
            distance: r,
            spacing: growth.spacing(self.spacing, self.strength, r),
            primary: self.spacing,
            ratio,
            direction,
        }
    }
}
