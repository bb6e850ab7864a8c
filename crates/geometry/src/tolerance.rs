//! Named tolerances. Every geometric tolerance in sourcegrid is relative to the size of the model
//! (the diagonal of its bounding box), so a model in millimetres and the same model in metres give
//! the same topology and the same grid.

/// Sewing: two boundary curves are one edge when they are closer than this fraction of the model
/// diagonal everywhere (or the file's own tolerance, whichever is larger).
pub const SEW_RELATIVE: f64 = 1e-6;

/// A boundary curve shorter than this fraction of the model diagonal is degenerate (a pole or a
/// collapsed side of a patch): it joins its end vertices instead of becoming an edge.
pub const DEGENERATE_RELATIVE: f64 = 1e-7;

/// A parameter-space trimming curve is accepted as given when its image on the surface lies this
/// close (fraction of the model diagonal) to the model-space curve; otherwise it is recomputed by
/// projection.
pub const PCURVE_RELATIVE: f64 = 1e-5;

/// The tolerances of one model, in model units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances {
    /// Diagonal of the model's bounding box (the length scale of all the others).
    pub model_size: f64,
    /// Distance under which two points or curves are the same (sewing).
    pub sew: f64,
    /// Length under which a boundary curve is degenerate.
    pub degenerate: f64,
    /// Largest accepted distance between a trimming curve's image and its model-space curve.
    pub pcurve: f64,
}

impl Tolerances {
    /// Tolerances for a model of diagonal `model_size`; `file_tolerance` (e.g. the IGES global
    /// section's resolution) raises the sewing tolerance when it is larger.
    pub fn for_model(model_size: f64, file_tolerance: Option<f64>) -> Self {
        let size = if model_size > 0.0 { model_size } else { 1.0 };
        let sew = (SEW_RELATIVE * size).max(file_tolerance.unwrap_or(0.0).min(1e-3 * size));
        Tolerances {
            model_size: size,
            sew,
            degenerate: (DEGENERATE_RELATIVE * size).min(sew),
            pcurve: (PCURVE_RELATIVE * size).max(sew),
        }
    }
}
