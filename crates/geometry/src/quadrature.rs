//! Gauss–Legendre quadrature, used for arc lengths and for integrals over trimmed faces.

use std::sync::OnceLock;

/// Nodes and weights of the `n`-point Gauss–Legendre rule on [-1, 1], computed by Newton's method
/// on the Legendre polynomial P_n (accurate to round-off for n ≤ 64).
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n.div_ceil(2) {
        // Initial guess (Tricomi), then Newton.
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            let pn = if n == 1 { z } else { p1 };
            let pn1 = if n == 1 { 1.0 } else { p0 };
            dp = n as f64 * (z * pn - pn1) / (z * z - 1.0);
            let dz = pn / dp;
            z -= dz;
            if dz.abs() < 1e-16 {
                break;
            }
        }
        x[i] = -z;
        x[n - 1 - i] = z;
        let wi = 2.0 / ((1.0 - z * z) * dp * dp);
        w[i] = wi;
        w[n - 1 - i] = wi;
    }
    (x, w)
}

/// The 8-point rule, computed once.
pub fn gauss8() -> &'static (Vec<f64>, Vec<f64>) {
    static G: OnceLock<(Vec<f64>, Vec<f64>)> = OnceLock::new();
    G.get_or_init(|| gauss_legendre(8))
}

/// ∫ₐᵇ f with the 8-point rule.
pub fn integrate8(a: f64, b: f64, mut f: impl FnMut(f64) -> f64) -> f64 {
    let (x, w) = gauss8();
    let (h, c) = (0.5 * (b - a), 0.5 * (a + b));
    x.iter().zip(w).map(|(xi, wi)| wi * f(c + h * xi)).sum::<f64>() * h
}

/// ∫ₐᵇ f by adaptive bisection of the 8-point rule until two levels agree to `rel_tol` (relative to
/// `scale`, an estimate of the integral's magnitude) or `depth` halvings.
pub fn integrate_adaptive(a: f64, b: f64, f: &mut dyn FnMut(f64) -> f64, tol: f64, depth: u32) -> f64 {
    let whole = integrate8(a, b, &mut *f);
    adaptive_step(a, b, whole, f, tol, depth)
}

fn adaptive_step(a: f64, b: f64, whole: f64, f: &mut dyn FnMut(f64) -> f64, tol: f64, depth: u32) -> f64 {
    let m = 0.5 * (a + b);
    let left = integrate8(a, m, &mut *f);
    let right = integrate8(m, b, &mut *f);
    let both = left + right;
    if depth == 0 || (both - whole).abs() <= tol {
        return both;
    }
    adaptive_step(a, m, left, f, 0.5 * tol, depth - 1) + adaptive_step(m, b, right, f, 0.5 * tol, depth - 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rule_integrates_polynomials_exactly() {
        // An n-point rule is exact for degree 2n − 1: ∫₋₁¹ x^14 = 2/15.
        let (x, w) = gauss_legendre(8);
        let s: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(14)).sum();
        assert!((s - 2.0 / 15.0).abs() < 1e-14);
        assert!((w.iter().sum::<f64>() - 2.0).abs() < 1e-14);
    }

    #[test]
    fn adaptive_handles_a_kink() {
        // ∫₋₁² |x| dx = 1/2 + 2 = 2.5
        let v = integrate_adaptive(-1.0, 2.0, &mut |x: f64| x.abs(), 1e-12, 30);
        assert!((v - 2.5).abs() < 1e-10, "{v}");
    }
}
