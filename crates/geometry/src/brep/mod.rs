//! The boundary representation: faces (a surface and its trimming loops in parameter space),
//! edges shared between faces, vertices, and shells.
//!
//! Models are built from [`RawFace`]s — a surface with loops of parameter-space curves, each
//! optionally with the model-space curve it stands for — by [`sew`], which finds the vertices,
//! splits boundary curves at them, merges coincident curves into shared edges, groups faces into
//! shells, orients them, and reports (never guesses) what stays open.

mod integrate;
mod model;
mod pcurve;
mod planar;
mod sew;
mod symmetry;
mod trims;

pub use integrate::{face_area, face_integrals, face_volume_term, FaceIntegrals};
pub use model::{
    Coedge, Edge, EdgeId, Face, FaceId, Loop, Model, OpenEdge, Shell, Tag, TopologyError, Vertex, VertexId,
};
pub use pcurve::{close_in_parameter_space, fit_pcurve, loop_signed_area};
pub use planar::{planar_face, plane_axes};
pub use sew::{sew, FileEdge, RawCoedge, RawFace, RawLoop};
pub use symmetry::{FreeLoops, Plane};
pub use trims::{
    area_tolerance, disagreeing_trims, trim_agreement, TrimAgreement, TRIM_AGREEMENT, TRIM_AGREEMENT_TOLERANCES,
};
