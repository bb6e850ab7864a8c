//! The growth law of the paper (eqs. 4–5): how a source's spacing Δs₀ grows with the distance r
//! from it.
//!
//! ```text
//! Δs(r) = Δs₀ · (1 + Γ/a)^η ,   η = (1 + Ω·r/Δs̄) · ln(1 + r·Γ/(Δs₀·a)) / ln(1 + Γ/a)      (4), (5)
//! ```
//!
//! Since (1 + Γ/a)^η = exp(η · ln(1 + Γ/a)), the law is evaluated as
//! Δs₀ · exp(φ · ln(1 + rΓ/(Δs₀a))) with φ = 1 + Ω·r/Δs̄ (eq. 3): the two logarithms of eq. (5)
//! cancel, which keeps it exact at r = 0 (Δs = Δs₀) and, for Ω = 0, equal to Δs₀ + Γ·r/a (the
//! geometric series of eq. 1 summed) to rounding.

/// The global growth parameters: Γ, Ω and Δs̄.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Growth {
    /// Γ, the geometric growth rate (0.1 = 10 % per cell).
    pub gamma: f64,
    /// Ω, the exponential growth factor (0 to 0.2 in the paper).
    pub omega: f64,
    /// Δs̄, the characteristic length of eq. (3).
    pub mean_spacing: f64,
}

impl Growth {
    /// Δs(r) of a source with spacing `ds0` and strength `a` at distance `r` ≥ 0 (eqs. 4–5).
    #[inline]
    pub fn spacing(&self, ds0: f64, a: f64, r: f64) -> f64 {
        let phi = 1.0 + self.omega * r / self.mean_spacing; // eq. (3)
        let x = r * self.gamma / (ds0 * a);
        if phi == 1.0 {
            // Ω = 0 (or r = 0): the linear law, exactly.
            return ds0 * (1.0 + x);
        }
        ds0 * (phi * x.ln_1p()).exp()
    }

    /// The exponent η of eq. (5) (for documentation and tests; [`Growth::spacing`] does not need
    /// it).
    pub fn eta(&self, ds0: f64, a: f64, r: f64) -> f64 {
        (1.0 + r * self.omega / self.mean_spacing) * (r * self.gamma / (ds0 * a)).ln_1p() / (self.gamma / a).ln_1p()
    }

    /// A lower bound of Δs(r) over every source with spacing ≥ `ds0_min` and strength ≤ `a_max`
    /// at distance ≥ `r`: Δs₀(1 + x)^φ ≥ Δs₀(1 + x) = Δs₀ + rΓ/a because φ ≥ 1 (Ω ≥ 0). The
    /// source index prunes with it.
    #[inline]
    pub fn lower_bound(&self, ds0_min: f64, a_max: f64, r: f64) -> f64 {
        ds0_min + r * self.gamma / a_max
    }
}
