//! Axis-aligned bounding boxes.

use crate::Point3;

/// An axis-aligned box `[min, max]`; empty when `min > max` on any axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Lower corner.
    pub min: Point3,
    /// Upper corner.
    pub max: Point3,
}

impl Aabb {
    /// The empty box, identity of [`Aabb::union`].
    pub fn empty() -> Self {
        Aabb {
            min: Point3::new(f64::INFINITY, f64::INFINITY, f64::INFINITY),
            max: Point3::new(f64::NEG_INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY),
        }
    }

    /// The smallest box holding all `points`.
    pub fn from_points<'a>(points: impl IntoIterator<Item = &'a Point3>) -> Self {
        let mut b = Self::empty();
        for p in points {
            b.grow(p);
        }
        b
    }

    /// Enlarge the box to hold `p`.
    pub fn grow(&mut self, p: &Point3) {
        for k in 0..3 {
            self.min[k] = self.min[k].min(p[k]);
            self.max[k] = self.max[k].max(p[k]);
        }
    }

    /// The smallest box holding both.
    pub fn union(&self, other: &Aabb) -> Aabb {
        let mut b = *self;
        b.grow(&other.min);
        b.grow(&other.max);
        b
    }

    /// True when the box holds no point.
    pub fn is_empty(&self) -> bool {
        (0..3).any(|k| self.min[k] > self.max[k])
    }

    /// Length of the diagonal (0 for an empty box).
    pub fn diagonal(&self) -> f64 {
        if self.is_empty() {
            0.0
        } else {
            (self.max - self.min).norm()
        }
    }

    /// The box enlarged by `d` on every side.
    pub fn inflated(&self, d: f64) -> Aabb {
        let e = crate::Vector3::new(d, d, d);
        Aabb { min: self.min - e, max: self.max + e }
    }

    /// Euclidean distance from `p` to the box (0 inside).
    pub fn distance(&self, p: &Point3) -> f64 {
        self.distance_squared(p).sqrt()
    }

    /// Squared distance from `p` to the box (0 inside): for comparisons without a square root.
    #[inline]
    pub fn distance_squared(&self, p: &Point3) -> f64 {
        let mut s = 0.0;
        for k in 0..3 {
            let d = (self.min[k] - p[k]).max(p[k] - self.max[k]).max(0.0);
            s += d * d;
        }
        s
    }

    /// Distance from `x` to the segment a–b.
    pub fn segment_distance(x: &Point3, a: &Point3, b: &Point3) -> f64 {
        let e = b - a;
        let l2 = e.norm_squared();
        let s = if l2 > 0.0 { ((x - a).dot(&e) / l2).clamp(0.0, 1.0) } else { 0.0 };
        (x - (a + e * s)).norm()
    }
}
