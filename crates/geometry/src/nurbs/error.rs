//! Errors in the definition of a curve or surface (from a file or a constructor).

use thiserror::Error;

/// Why a set of B-spline data does not define a valid curve or surface.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum NurbsError {
    /// The degree is zero or larger than [`super::MAX_DEGREE`].
    #[error("degree {0} is outside the accepted range 1..={max}", max = super::MAX_DEGREE)]
    Degree(usize),
    /// Fewer control points than degree + 1.
    #[error("{count} control points are too few for degree {degree} (need at least degree + 1)")]
    TooFewControlPoints {
        /// The degree.
        degree: usize,
        /// The control point count.
        count: usize,
    },
    /// Knot vector length is not n + p + 1.
    #[error("knot vector has {got} values, expected {expected} (control points + degree + 1)")]
    KnotCount {
        /// n + p + 1.
        expected: usize,
        /// What was given.
        got: usize,
    },
    /// A knot is smaller than the one before it.
    #[error("knot vector decreases at index {index}")]
    KnotsDecrease {
        /// Index of the offending knot.
        index: usize,
    },
    /// A knot repeats more than degree + 1 times.
    #[error("knot at index {index} repeats more than degree + 1 = {} times", degree + 1)]
    KnotMultiplicity {
        /// Index where the run becomes too long.
        index: usize,
        /// The degree.
        degree: usize,
    },
    /// The parametric domain has zero length.
    #[error("the knot vector spans an empty parameter domain")]
    EmptyDomain,
    /// A weight is zero or negative.
    #[error("weight {index} is {value}; weights must be positive")]
    Weight {
        /// Index of the weight.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A value is NaN or infinite.
    #[error("{0} is not a finite number")]
    NotFinite(String),
    /// The requested parameter range is outside the knot domain or empty.
    #[error("parameter range [{0}, {1}] is empty or outside the knot domain [{2}, {3}]")]
    Range(f64, f64, f64, f64),
    /// Control point array has the wrong size.
    #[error("expected {expected} control points, got {got}")]
    ControlPointCount {
        /// What the degree and knots imply.
        expected: usize,
        /// What was given.
        got: usize,
    },
    /// A constructor of curvo refused its input.
    #[error("{0}")]
    Construction(String),
}
