//! The geometry kernel of sourcegrid: rational B-spline curves and surfaces, the boundary
//! representation (faces, loops, edges, vertices, shells) built from them, primitives, and the
//! IGES and STEP readers.
//!
//! Data flows one way through sourcegrid — geometry → sizing → surface → volume → files — and this
//! crate is the first stage: it depends on no other sourcegrid crate.
//!
//! * [`nurbs`] — evaluation, derivatives, principal curvatures, arc length, closest point.
//! * [`brep`] — the model: faces with trimming loops, shared edges, sewing, shell checks, areas.
//! * [`primitives`] — box, sphere, torus, cylinder, cone, NACA 4-digit wing, as exact NURBS.
//! * [`iges`] — IGES 5.3 import (entities 100–144).
//! * [`step`] — STEP (ISO 10303-21) import of AP203/AP214/AP242 B-reps.
//! * [`tolerance`] — the named tolerances, all relative to the model size.
//!
//! B-spline basics (basis functions, derivatives of rational surfaces, circle and revolution
//! constructors) come from the `curvo` crate; what it lacks for meshing — curvatures, a robust
//! closest-point projection, trimmed-domain integration, topology — is written here.
#![warn(missing_docs)]

pub mod aabb;
pub mod brep;
pub mod iges;
pub mod minimize;
pub mod nurbs;
pub mod primitives;
pub mod quadrature;
pub mod step;
pub mod tolerance;

pub use aabb::Aabb;
pub use brep::{Face, FaceId, Model, Shell, Tag};
pub use nurbs::{Curve, Surface};

/// A point in model space.
pub type Point3 = nalgebra::Point3<f64>;
/// A vector in model space.
pub type Vector3 = nalgebra::Vector3<f64>;
/// A point in a face's parameter space (u, v).
pub type Point2 = nalgebra::Point2<f64>;
/// A vector in a face's parameter space.
pub type Vector2 = nalgebra::Vector2<f64>;
