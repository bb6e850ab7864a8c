//! Built-in primitives as exact NURBS faces ready for sewing: box, sphere, torus, cylinder, cone,
//! and a straight-tapered wing through NACA 4-digit sections.
//!
//! Each constructor returns the [`RawFace`](crate::brep::RawFace)s of one closed shell, all carrying
//! the tag index given; [`crate::brep::sew`] turns them (with other shells) into a model. Circles
//! are exact rational quadratics; the wing's sections are cubic interpolants of the NACA formulas
//! (the NACA thickness law has a √x term no NURBS reproduces exactly).

mod half;
mod naca;
mod solids;

pub use half::{half_box_faces, half_sphere_faces, HalfTags, Side};
pub use naca::{Naca4, WingSpec};
pub use solids::{box_faces, cone_faces, cylinder_faces, sphere_faces, torus_faces, wing_faces};

use thiserror::Error;

/// Why a primitive cannot be built.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum PrimitiveError {
    /// A length that must be positive is not.
    #[error("{what} must be positive and finite (got {value})")]
    NotPositive {
        /// Which parameter.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// Two points that must differ coincide.
    #[error("{0}")]
    Degenerate(String),
    /// An airfoil designation that is not NACA 4-digit.
    #[error("`{0}` is not a NACA 4-digit designation (four digits such as \"0012\" or \"2412\")")]
    Naca(String),
}

pub(crate) fn positive(what: &'static str, value: f64) -> Result<f64, PrimitiveError> {
    if value > 0.0 && value.is_finite() {
        Ok(value)
    } else {
        Err(PrimitiveError::NotPositive { what, value })
    }
}
