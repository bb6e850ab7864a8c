//! A face's trims checked two ways: the vector area its parameter-space domain bounds on the
//! surface against the one its loops bound in model space.
//!
//! For a domain D of a surface S bounded by the loop ∂D (in its own turn), Stokes' theorem gives
//!
//! ```text
//! ∬_D S_u × S_v du dv  =  ½ ∮_{S(∂D)} (x − c) × dx        (any point c)
//! ```
//!
//! The left side is integrated over the parameter-space trims when the model is sewn
//! ([`Face::vector_area`](super::Face::vector_area)); the right one here, along each coedge's
//! model-space curve ([`Model::edge_point`]) — the file's own curve where it gave one, never
//! the trim. When the trims and the model-space curves bound the same piece of the surface the
//! two agree to quadrature; a trim that cuts a different piece (curves recomputed wrongly, a
//! loop missing, a hole taken for the outside) moves the left side by up to the area it gains
//! or loses. A seam's two uses run along one curve both ways and cancel, as its two trims bound
//! the domain on both sides of the seam; a pole's edge has no length.
//!
//! The loop integral is the polygon's ½ Σ (xᵢ − c) × (xᵢ₊₁ − c) on n and 2n points per coedge,
//! extrapolated (Richardson: the polygon's error goes as 1/n²), n doubled from 16 until two
//! extrapolations agree to a sixteenth of what the check allows.

use super::model::{FaceId, Model};
use crate::Vector3;

/// A face's two vector areas differ by more than this fraction of its area: its trims do not
/// bound the piece of surface its model-space curves do (issue #28's bar for the two area
/// measures).
pub const TRIM_AGREEMENT: f64 = 1e-4;

/// The model-space curves may lie this many trimming tolerances ([`Tolerances::pcurve`]) from
/// the trims' images and be the same edge; over a loop of perimeter P that moves the vector area
/// by up to about P times the distance, so a difference below this many tolerances times the
/// perimeter says nothing.
///
/// [`Tolerances::pcurve`]: crate::tolerance::Tolerances::pcurve
pub const TRIM_AGREEMENT_TOLERANCES: f64 = 2.0;

/// Points per coedge at most (2¹²) in the loop integral.
const MAX_POINTS: usize = 1 << 12;

/// One face's two vector areas compared.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrimAgreement {
    /// The face.
    pub face: FaceId,
    /// |∬ S_u × S_v − ½ ∮ x × dx|, in area units.
    pub difference: f64,
    /// The difference as a fraction of the face's area.
    pub relative: f64,
    /// What the difference may be: [`TRIM_AGREEMENT`] of the area, or
    /// [`TRIM_AGREEMENT_TOLERANCES`] trimming tolerances times the perimeter, whichever is larger.
    pub allowed: f64,
}

impl TrimAgreement {
    /// The trims and the model-space curves bound different pieces of the surface.
    pub fn disagrees(&self) -> bool {
        !(self.difference <= self.allowed)
    }
}

/// What two measures of a face's area (by its trims, and by its model-space edges) may differ
/// by and say nothing of the trims: [`TRIM_AGREEMENT`] of the area, or
/// [`TRIM_AGREEMENT_TOLERANCES`] trimming tolerances `pcurve_tolerance` times the perimeter,
/// whichever is larger.
pub fn area_tolerance(area: f64, perimeter: f64, pcurve_tolerance: f64) -> f64 {
    (TRIM_AGREEMENT * area).max(TRIM_AGREEMENT_TOLERANCES * pcurve_tolerance * perimeter)
}

/// The check of one face.
pub fn trim_agreement(model: &Model, face: FaceId) -> TrimAgreement {
    let f = &model.faces[face.index()];
    let allowed = area_tolerance(f.area, model.face_perimeter(face), model.tolerances.pcurve);
    let loops = loop_vector_area(model, face, allowed / 16.0);
    let difference = (f.vector_area - loops).norm();
    let relative = if f.area > 0.0 { difference / f.area } else { 0.0 };
    TrimAgreement { face, difference, relative, allowed }
}

/// The faces whose trims and model-space curves disagree, in face order (each face checked
/// alone, in parallel: the same answer on any thread count).
pub fn disagreeing_trims(model: &Model) -> Vec<TrimAgreement> {
    use rayon::prelude::*;
    (0..model.faces.len() as u32)
        .into_par_iter()
        .map(|f| trim_agreement(model, FaceId(f)))
        .filter(|a| a.disagrees())
        .collect()
}

/// ½ ∮ (x − c) × dx over the face's loops along their model-space curves, to within about
/// `tolerance`.
fn loop_vector_area(model: &Model, face: FaceId, tolerance: f64) -> Vector3 {
    let b = model.faces[face.index()].surface.bbox();
    let c = nalgebra::center(&b.min, &b.max);
    let polygon = |n: usize| -> Vector3 {
        let mut sum = Vector3::zeros();
        for l in &model.faces[face.index()].loops {
            let mut points = Vec::with_capacity(l.coedges.len() * (n + 1));
            for ce in &l.coedges {
                let edge = &model.edges[ce.edge.index()];
                if edge.degenerate {
                    continue;
                }
                points.extend((0..=n).map(|j| {
                    let s = j as f64 / n as f64;
                    model.edge_point(ce.edge, if ce.same_sense { s } else { 1.0 - s }) - c
                }));
            }
            for (i, p) in points.iter().enumerate() {
                sum += p.cross(&points[(i + 1) % points.len()]);
            }
        }
        0.5 * sum
    };
    let (mut n, mut coarse) = (16, polygon(16));
    let mut last: Option<Vector3> = None;
    loop {
        let fine = polygon(2 * n);
        let estimate = fine + (fine - coarse) / 3.0;
        if last.is_some_and(|e| (estimate - e).norm() <= tolerance) || 2 * n >= MAX_POINTS {
            return estimate;
        }
        (n, coarse, last) = (2 * n, fine, Some(estimate));
    }
}
