//! Named tolerances. Every geometric tolerance in sourcegrid is relative to the size of the model
//! (the diagonal of its bounding box), so a model in millimetres and the same model in metres give
//! the same topology and the same grid.

/// Sewing: two boundary curves are one edge when they are closer than this fraction of the model
/// diagonal everywhere (unless the file states its own tolerance).
pub const SEW_RELATIVE: f64 = 1e-6;

/// A parameter-space trimming curve is accepted as given when its image on the surface lies this
/// close (fraction of the model diagonal) to the model-space curve; otherwise it is recomputed by
/// projection.
pub const PCURVE_RELATIVE: f64 = 1e-5;

/// The tolerances of one model, in model units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances {
    /// Diagonal of the model's bounding box (the length scale of all the others).
    pub model_size: f64,
    /// Distance under which two points or curves are the same (sewing); a boundary curve shorter
    /// than this is degenerate (a pole or a collapsed side) and joins its ends into one vertex.
    pub sew: f64,
    /// Largest accepted distance between a trimming curve's image and its model-space curve.
    pub pcurve: f64,
}

impl Tolerances {
    /// Tolerances for a model of diagonal `model_size`. A file's own tolerance (the IGES global
    /// section's resolution), when given, is the sewing tolerance — a far field a hundred chords
    /// away must not coarsen the sewing of a wing's tip — kept within [1e-9, 1e-4] of the model
    /// size; without one, [`SEW_RELATIVE`] of the size.
    pub fn for_model(model_size: f64, file_tolerance: Option<f64>) -> Self {
        let size = if model_size > 0.0 { model_size } else { 1.0 };
        let sew = match file_tolerance {
            Some(t) if t > 0.0 => t.clamp(1e-9 * size, 1e-4 * size),
            _ => SEW_RELATIVE * size,
        };
        Tolerances { model_size: size, sew, pcurve: (PCURVE_RELATIVE * size).min(10.0 * sew).max(sew) }
    }

    /// These tolerances with the sewing tolerance the user gives, when given (a file whose edges
    /// do not meet to its own tolerance); the trimming-curve tolerance follows it as in
    /// [`Tolerances::for_model`].
    pub fn with_sew(self, given: Option<f64>) -> Self {
        match given {
            Some(sew) if sew > 0.0 && sew.is_finite() => {
                Tolerances { sew, pcurve: (PCURVE_RELATIVE * self.model_size).min(10.0 * sew).max(sew), ..self }
            }
            _ => self,
        }
    }
}
