//! Rational B-spline curves and surfaces.
//!
//! [`Curve`] and [`Surface`] wrap curvo's homogeneous-coordinate NURBS with the range actually
//! used, and add what a mesher needs: derivatives as plain vectors, principal curvatures from the
//! fundamental forms, arc length, and a closest-point projection that cannot return a local minimum
//! worse than its best sampled candidate ([`SurfaceProjector`]). Parameter-space curves (trimming
//! curves) are [`Curve`]s with z = 0.
//!
//! References: Piegl & Tiller, *The NURBS Book* (2nd ed.): A2.1 span search, A4.4 rational surface
//! derivatives (in curvo); do Carmo, *Differential Geometry of Curves and Surfaces*, §3-3 (shape
//! operator).

mod curve;
mod error;
mod eval;
mod projection;
mod surface;

pub use curve::Curve;
pub use error::NurbsError;
pub use projection::{CurveProjection, SurfaceProjection, SurfaceProjector};
pub use surface::{FundamentalForms, IsoLine, PrincipalCurvatures, Surface, SurfaceDerivatives};

/// Largest degree accepted from a file. Degrees above ~25 are numerically meaningless; a file
/// claiming more is refused before anything is allocated.
pub const MAX_DEGREE: usize = 32;

/// Largest number of control points in one direction accepted from a file.
pub const MAX_CONTROL_POINTS: usize = 1 << 20;

/// Checks a knot vector for `n` control points of degree `p`: its length is n + p + 1, every knot
/// is finite, knots never decrease, no interior knot repeats more than p + 1 times, and the
/// domain [t_p, t_n] is not empty.
pub fn check_knots(p: usize, n: usize, knots: &[f64]) -> Result<(), NurbsError> {
    if p == 0 || p > MAX_DEGREE {
        return Err(NurbsError::Degree(p));
    }
    if n < p + 1 {
        return Err(NurbsError::TooFewControlPoints { degree: p, count: n });
    }
    if knots.len() != n + p + 1 {
        return Err(NurbsError::KnotCount { expected: n + p + 1, got: knots.len() });
    }
    if let Some(i) = knots.iter().position(|k| !k.is_finite()) {
        return Err(NurbsError::NotFinite(format!("knot {i}")));
    }
    for i in 1..knots.len() {
        if knots[i] < knots[i - 1] {
            return Err(NurbsError::KnotsDecrease { index: i });
        }
    }
    let mut run = 1;
    for i in 1..knots.len() {
        run = if knots[i] == knots[i - 1] { run + 1 } else { 1 };
        if run > p + 1 {
            return Err(NurbsError::KnotMultiplicity { index: i, degree: p });
        }
    }
    if knots[n] <= knots[p] {
        return Err(NurbsError::EmptyDomain);
    }
    Ok(())
}

/// The distinct knot values of `knots` that lie strictly inside (a, b), in increasing order: the
/// places where a curve or surface may lose smoothness.
pub(crate) fn breaks_inside(knots: &[f64], a: f64, b: f64) -> Vec<f64> {
    let (lo, hi) = (a.min(b), a.max(b));
    let mut out: Vec<f64> = knots.iter().copied().filter(|&k| k > lo && k < hi).collect();
    out.dedup();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn knot_checks_name_the_fault() {
        assert!(check_knots(2, 3, &[0., 0., 0., 1., 1., 1.]).is_ok());
        assert_eq!(check_knots(2, 3, &[0., 0., 1., 0.5, 1., 1.]), Err(NurbsError::KnotsDecrease { index: 3 }));
        assert_eq!(check_knots(2, 3, &[0., 0., 0., 1., 1.]), Err(NurbsError::KnotCount { expected: 6, got: 5 }));
        assert_eq!(check_knots(0, 3, &[0., 1., 2.]), Err(NurbsError::Degree(0)));
        assert_eq!(check_knots(1, 3, &[0., 0., 0., 0., 1.]), Err(NurbsError::KnotMultiplicity { index: 2, degree: 1 }));
        assert_eq!(check_knots(1, 2, &[0., 0., 0., 0.]), Err(NurbsError::KnotMultiplicity { index: 2, degree: 1 }));
        assert!(matches!(check_knots(1, 2, &[0., f64::NAN, 1., 1.]), Err(NurbsError::NotFinite(_))));
    }

    #[test]
    fn breaks_are_distinct_and_interior() {
        assert_eq!(breaks_inside(&[0., 0., 0.25, 0.5, 0.5, 1., 1.], 0.0, 1.0), vec![0.25, 0.5]);
    }
}
