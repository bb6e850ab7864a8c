//! The sizing field of Pirzadeh (2010): sources, the growth law, the combination rules, the
//! anisotropic metric, the bounding-box auxiliary sources and a source index.
//!
//! * [`growth`] — eqs. (3)–(5), Δs(r) = Δs₀(1 + Γ/a)^η.
//! * [`source`] — point, line, sphere, cylinder/cone (solid or hollow, nine projection zones),
//!   surface (curvature eq. 7, corner values, cells across the shortest edge, Γ_s smoothing).
//! * [`size`] — the answer at a point (h, H, d, metric M) and the combination of eq. (6).
//! * [`bbox`] — the paper's bounding boxes (eqs. 8–9, Table 1): `paper`, `footpoint`, `direct`.
//! * [`index`] — a bounding-volume hierarchy that finds the minimum spacing without evaluating
//!   every source.
//! * [`nearest`] — a static point tree (the boxes' stored foot points).
//! * [`short_edges`] — the line sources that keep the grid's triangles shaped at the model's
//!   short edges.
//! * [`gap`] — the gap across the domain between a face and the faces it faces (proximity).
//! * [`field`] — [`SizingField`], all of it together.
//!
//! Reference: S. Z. Pirzadeh, "Advanced Unstructured Grid Generation for Complex Aerodynamic
//! Applications", AIAA Journal 48(5), 2010. Equation numbers in the docs are the paper's.
#![warn(missing_docs)]

pub mod bbox;
pub mod error;
pub mod field;
pub mod gap;
pub mod growth;
pub mod index;
pub mod nearest;
pub mod short_edges;
pub mod size;
pub mod source;

pub use bbox::BoxMode;
pub use error::SizingError;
pub use field::{SizingField, SizingParams, FRONT_RATIO};
pub use growth::Growth;
pub use size::{combine, Bounds, Contribution, Size, StretchWeights};
pub use source::{
    ConeSource, Direction, FaceWidths, LineSource, PointSource, Source, SphereSource, Stretch, SurfaceOptions,
    SurfaceSource,
};
