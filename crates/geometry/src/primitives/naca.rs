//! NACA 4-digit sections (Abbott & von Doenhoff, *Theory of Wing Sections*, §6.4), with the
//! closed-trailing-edge thickness coefficient (−0.1036) so that a wing has a sharp trailing edge.

use super::PrimitiveError;

/// A NACA 4-digit section "mptt": maximum camber m (fraction of chord) at p (tenths of chord),
/// thickness t (fraction of chord).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Naca4 {
    /// Maximum camber / chord.
    pub m: f64,
    /// Position of maximum camber / chord.
    pub p: f64,
    /// Thickness / chord.
    pub t: f64,
}

/// A straight-tapered wing: span along +y from `origin` (the root leading edge), chord along +x.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WingSpec {
    /// Section.
    pub section: Naca4,
    /// Root chord.
    pub root_chord: f64,
    /// Tip chord.
    pub tip_chord: f64,
    /// Span (root to tip).
    pub span: f64,
    /// Leading-edge sweep, degrees.
    pub sweep_deg: f64,
    /// Root leading edge.
    pub origin: [f64; 3],
}

impl Naca4 {
    /// Parse "0012", "2412", "NACA 4415".
    pub fn parse(s: &str) -> Result<Naca4, PrimitiveError> {
        let d: String = s.trim().trim_start_matches(['N', 'A', 'C', 'a', 'c', ' ']).to_string();
        if d.len() != 4 || !d.chars().all(|c| c.is_ascii_digit()) {
            return Err(PrimitiveError::Naca(s.to_string()));
        }
        let v: Vec<f64> = d.chars().map(|c| c.to_digit(10).unwrap() as f64).collect();
        let t = (10.0 * v[2] + v[3]) / 100.0;
        if t == 0.0 || (v[0] > 0.0) != (v[1] > 0.0) {
            return Err(PrimitiveError::Naca(s.to_string()));
        }
        Ok(Naca4 { m: v[0] / 100.0, p: v[1] / 10.0, t })
    }

    /// Half thickness at x ∈ [0, 1] (closed trailing edge: y_t(1) = 0).
    pub fn thickness(&self, x: f64) -> f64 {
        5.0 * self.t * (0.2969 * x.sqrt() - 0.1260 * x - 0.3516 * x * x + 0.2843 * x.powi(3) - 0.1036 * x.powi(4))
    }

    /// Camber line height and slope at x.
    pub fn camber(&self, x: f64) -> (f64, f64) {
        let (m, p) = (self.m, self.p);
        if m == 0.0 {
            (0.0, 0.0)
        } else if x < p {
            (m / (p * p) * (2.0 * p * x - x * x), 2.0 * m / (p * p) * (p - x))
        } else {
            (
                m / ((1.0 - p) * (1.0 - p)) * (1.0 - 2.0 * p + 2.0 * p * x - x * x),
                2.0 * m / ((1.0 - p) * (1.0 - p)) * (p - x),
            )
        }
    }

    /// Points (x, z) of the upper (`upper = true`) or lower surface from the leading edge to the
    /// trailing edge, unit chord, `n + 1` points with cosine spacing.
    pub fn side(&self, upper: bool, n: usize) -> Vec<(f64, f64)> {
        (0..=n)
            .map(|i| {
                let beta = std::f64::consts::PI * i as f64 / n as f64;
                let x = 0.5 * (1.0 - beta.cos());
                let yt = self.thickness(x);
                let (yc, slope) = self.camber(x);
                let th = slope.atan();
                let s = if upper { 1.0 } else { -1.0 };
                (x - s * yt * th.sin(), yc + s * yt * th.cos())
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn naca0012_thickness_is_twelve_percent() {
        let s = Naca4::parse("0012").unwrap();
        // Maximum thickness of the 4-digit family sits at x = 0.3.
        let tmax = (0..=1000).map(|i| 2.0 * s.thickness(i as f64 / 1000.0)).fold(0.0, f64::max);
        assert!((tmax - 0.12).abs() < 2e-4, "{tmax}");
        assert!(s.thickness(1.0).abs() < 1e-12);
        assert!(Naca4::parse("12").is_err() && Naca4::parse("2012").is_err() && Naca4::parse("abcd").is_err());
        let c = Naca4::parse("NACA 2412").unwrap();
        assert_eq!((c.m, c.p, c.t), (0.02, 0.4, 0.12));
    }
}
