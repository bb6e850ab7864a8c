//! The answer of the sizing field at a point: primary spacing h, secondary spacing H along a
//! direction d, and the metric tensor M = ddᵀ/H² + (I − ddᵀ)/h² (SPEC §2 "Metric").
//!
//! Also the combination of the sources' contributions: the minimum for h (clamped to
//! [Δs_min, Δs_max]) and the inverse-distance weighting of eq. (6) for the stretching.

use geometry::Vector3;
use nalgebra::Matrix3;

/// Sizing at one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Size {
    /// h, the primary spacing (across the stretching, or in every direction when isotropic).
    pub spacing: f64,
    /// H, the spacing along `direction` (equal to `spacing` when isotropic).
    pub secondary: f64,
    /// d, the unit stretching direction; zero when isotropic.
    pub direction: Vector3,
}

impl Size {
    /// An isotropic size h.
    pub fn isotropic(h: f64) -> Size {
        Size { spacing: h, secondary: h, direction: Vector3::zeros() }
    }

    /// True when there is no stretching direction.
    pub fn is_isotropic(&self) -> bool {
        self.direction == Vector3::zeros()
    }

    /// M = ddᵀ/H² + (I − ddᵀ)/h².
    pub fn metric(&self) -> Matrix3<f64> {
        let h2 = 1.0 / (self.spacing * self.spacing);
        let dd = self.direction * self.direction.transpose();
        let big = 1.0 / (self.secondary * self.secondary);
        Matrix3::identity() * h2 + dd * (big - h2)
    }

    /// M^½ = ddᵀ/H + (I − ddᵀ)/h: the map to the space where this metric is Euclidean
    /// (|M^½ e| = √(eᵀMe), the metric length of e).
    pub fn metric_root(&self) -> Matrix3<f64> {
        let dd = self.direction * self.direction.transpose();
        Matrix3::identity() / self.spacing + dd * (1.0 / self.secondary - 1.0 / self.spacing)
    }

    /// √det M = 1/(h² H): metric volume per unit of model volume (a regular tetrahedron of
    /// metric edge 1 has model volume √2/12 · h²H).
    pub fn density(&self) -> f64 {
        1.0 / (self.spacing * self.spacing * self.secondary)
    }

    /// The metric length of a vector e at this point, √(eᵀMe).
    pub fn length(&self, e: &Vector3) -> f64 {
        let along = self.direction.dot(e);
        let across2 = (e.norm_squared() - along * along).max(0.0);
        (across2 / (self.spacing * self.spacing) + along * along / (self.secondary * self.secondary)).sqrt()
    }
}

/// What one source says at a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contribution {
    /// rᵢ, the shortest distance from the point to the source (0 inside a volume source).
    pub distance: f64,
    /// Δsᵢ(rᵢ), the source's spacing grown to the point (eq. 4).
    pub spacing: f64,
    /// Δs₀ᵢ, the source's own primary spacing at its point nearest to x (a line's, cylinder's
    /// or cone's interpolated there; a surface source's at the foot point).
    pub primary: f64,
    /// ρᵢ = ΔS₀ᵢ/Δs₀ᵢ (1 for an isotropic source).
    pub ratio: f64,
    /// dᵢ, the unit stretching direction (zero for an isotropic source).
    pub direction: Vector3,
}

/// Bounds on the primary spacing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// Δs_min.
    pub min: f64,
    /// Δs_max.
    pub max: f64,
}

impl Bounds {
    /// clamp(h, Δs_min, Δs_max).
    #[inline]
    pub fn clamp(&self, h: f64) -> f64 {
        h.max(self.min).min(self.max)
    }
}

/// How eq. (6) weighs the sources' stretching (SPEC §2, `[sizing] stretch_weights`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum StretchWeights {
    /// wᵢ = 1/(rᵢ + Δs₀ᵢ): eq. (6) where rᵢ ≫ Δs₀ᵢ, continuous everywhere, overlapping sources
    /// blended by their spacings.
    #[default]
    Smooth,
    /// wᵢ = 1/rᵢ, the paper's for rᵢ > 0; a source at rᵢ = 0 decides alone (several: their
    /// average with equal weights).
    Paper,
}

impl std::str::FromStr for StretchWeights {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "smooth" => Ok(StretchWeights::Smooth),
            "paper" => Ok(StretchWeights::Paper),
            other => Err(format!("stretch_weights must be \"smooth\" or \"paper\" (got \"{other}\")")),
        }
    }
}

/// Combine contributions (SPEC §2 "Combination"):
/// h = clamp(minᵢ Δsᵢ); ρ̄ = Σwᵢρᵢ/Σwᵢ with the `weights` wᵢ (eq. 6); d = the principal
/// eigenvector of Σwᵢ(ρᵢ − 1)dᵢdᵢᵀ; H = ρ̄·h.
pub fn combine(contributions: &[Contribution], bounds: Bounds, weights: StretchWeights) -> Size {
    let mut acc = Accumulator::new(weights);
    for c in contributions {
        acc.add(c);
    }
    acc.finish(bounds)
}

/// Weighted sums of eq. (6) over one class of sources.
#[derive(Clone, Copy, Debug)]
struct Sums {
    count: usize,
    w: f64,
    wr: f64,
    tensor: Matrix3<f64>,
    voters: usize,
    single: Vector3,
}

impl Sums {
    const ZERO: Sums = Sums {
        count: 0,
        w: 0.0,
        wr: 0.0,
        tensor: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        voters: 0,
        single: Vector3::new(0.0, 0.0, 0.0),
    };

    fn add(&mut self, w: f64, c: &Contribution) {
        self.count += 1;
        self.w += w;
        self.wr += w * c.ratio;
        if c.ratio != 1.0 && c.direction != Vector3::zeros() {
            self.tensor += c.direction * c.direction.transpose() * (w * (c.ratio - 1.0));
            self.voters += 1;
            self.single = c.direction;
        }
    }
}

/// The combination of eq. (6) accumulated one contribution at a time (no allocation per query).
#[derive(Clone, Copy, Debug)]
pub struct Accumulator {
    weights: StretchWeights,
    h: f64,
    /// `Paper`: the sources at distance 0 (they decide alone).
    at_zero: Sums,
    /// The others (`Smooth`: all), weighted.
    away: Sums,
}

impl Accumulator {
    /// No contribution yet.
    pub fn new(weights: StretchWeights) -> Self {
        Accumulator { weights, h: f64::INFINITY, at_zero: Sums::ZERO, away: Sums::ZERO }
    }

    /// Add one source's contribution.
    #[inline]
    pub fn add(&mut self, c: &Contribution) {
        self.h = self.h.min(c.spacing);
        if !c.distance.is_finite() {
            return;
        }
        match self.weights {
            StretchWeights::Smooth => self.away.add(1.0 / (c.distance + c.primary), c),
            StretchWeights::Paper if c.distance <= 0.0 => self.at_zero.add(1.0, c),
            StretchWeights::Paper => self.away.add(1.0 / c.distance, c),
        }
    }

    /// The size: h clamped to the bounds, the averaged stretching.
    pub fn finish(&self, bounds: Bounds) -> Size {
        let h = bounds.clamp(self.h);
        let s = if self.at_zero.count > 0 { &self.at_zero } else { &self.away };
        if s.voters == 0 || !(s.w > 0.0) {
            return Size::isotropic(h);
        }
        let ratio = s.wr / s.w;
        let direction = if s.voters == 1 { s.single } else { principal_direction(&s.tensor) };
        if direction == Vector3::zeros() || ratio == 1.0 {
            return Size::isotropic(h);
        }
        Size { spacing: h, secondary: ratio * h, direction: canonical(direction) }
    }
}

/// The unit eigenvector of the eigenvalue of largest magnitude of a symmetric matrix (zero when
/// the matrix is zero).
fn principal_direction(t: &Matrix3<f64>) -> Vector3 {
    let eig = t.symmetric_eigen();
    let mut k = 0;
    for i in 1..3 {
        if eig.eigenvalues[i].abs() > eig.eigenvalues[k].abs() {
            k = i;
        }
    }
    if eig.eigenvalues[k] == 0.0 {
        return Vector3::zeros();
    }
    eig.eigenvectors.column(k).normalize()
}

/// A direction is sign-free: report the one whose largest component is positive.
fn canonical(d: Vector3) -> Vector3 {
    let k = d.iamax();
    if d[k] < 0.0 {
        -d
    } else {
        d
    }
}
