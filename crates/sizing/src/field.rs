//! The sizing field: all sources of a case, combined (SPEC §2). Answers a [`Size`] (h, H, d and
//! the metric) at any point; cheap to share between threads.

use geometry::{Aabb, Point3};
use rayon::prelude::*;

use crate::bbox::{BoxMode, SourceBox, DEFAULT_BOX_GRID};
use crate::growth::Growth;
use crate::index::{Entry, SourceIndex};
use crate::size::{Accumulator, Bounds, Contribution, Size, StretchWeights};
use crate::source::Source;
use crate::SizingError;

/// The global parameters of the field (the case file's `[sizing]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SizingParams {
    /// Γ (default 0.1).
    pub growth: f64,
    /// Ω (default 0; the paper uses 0–0.2).
    pub exp_growth: f64,
    /// Δs_min.
    pub min_spacing: f64,
    /// Δs_max.
    pub max_spacing: f64,
    /// Δs̄; None: ½(smallest Δs₀ of all sources + Δs_max) (SPEC §2).
    pub mean_spacing: Option<f64>,
    /// How surface sources are queried.
    pub bbox: BoxMode,
    /// m of the m × m box face grids.
    pub bbox_grid: usize,
    /// How eq. (6) weighs the stretching.
    pub stretch_weights: StretchWeights,
}

impl SizingParams {
    /// Defaults for spacing bounds [min, max]: Γ = 0.1, Ω = 0, footpoint boxes of 20 × 20,
    /// smooth stretch weights.
    pub fn new(min_spacing: f64, max_spacing: f64) -> Self {
        SizingParams {
            growth: 0.1,
            exp_growth: 0.0,
            min_spacing,
            max_spacing,
            mean_spacing: None,
            bbox: BoxMode::Footpoint,
            bbox_grid: DEFAULT_BOX_GRID,
            stretch_weights: StretchWeights::Smooth,
        }
    }

    /// The clamp on the primary spacing.
    pub fn bounds(&self) -> Bounds {
        Bounds { min: self.min_spacing, max: self.max_spacing }
    }
}

/// The largest stretching ratio sourcegrid's advancing fronts are given (the surface grid's
/// and the volume's): past it the volume front does not close on the needle triangles it meets
/// (docs/volume.md), so on a field that asks for more both are made in
/// [`SizingField::with_ratio_at_most`] this, and the volume grid is adapted to the whole field
/// after its front. The boundary, which the adaptation does not move, keeps this ratio.
pub const FRONT_RATIO: f64 = 8.0;

/// The sizing field of a case.
#[derive(Clone, Debug)]
pub struct SizingField {
    growth: Growth,
    bounds: Bounds,
    mode: BoxMode,
    sources: Vec<Source>,
    /// The bounding box of each surface source (None for other kinds, or in `direct` mode).
    boxes: Vec<Option<SourceBox>>,
    /// For the spacing of the field's own mode.
    index: SourceIndex,
    /// For `direct` queries when the field's mode uses boxes.
    direct_index: SourceIndex,
    stretched: bool,
    warnings: Vec<String>,
    /// The parameters it was built from (for [`SizingField::with_ratio_at_most`]).
    params: SizingParams,
}

impl SizingField {
    /// Check the parameters and sources, build the surface sources' boxes (in parallel) and the
    /// source index.
    pub fn new(params: SizingParams, mut sources: Vec<Source>) -> Result<SizingField, SizingError> {
        let positive = |name: &str, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(SizingError::Parameter(format!("{name} must be positive and finite (got {v})")))
            }
        };
        positive("max_spacing", params.max_spacing)?;
        positive("min_spacing", params.min_spacing)?;
        if params.min_spacing > params.max_spacing {
            return Err(SizingError::Parameter(format!(
                "min_spacing {} exceeds max_spacing {}",
                params.min_spacing, params.max_spacing
            )));
        }
        if !(params.growth >= 0.0 && params.growth.is_finite()) {
            return Err(SizingError::Parameter(format!("growth Γ must be ≥ 0 (got {})", params.growth)));
        }
        if !(params.exp_growth >= 0.0 && params.exp_growth.is_finite()) {
            return Err(SizingError::Parameter(format!("exp_growth Ω must be ≥ 0 (got {})", params.exp_growth)));
        }
        let mut warnings = Vec::new();
        for (i, s) in sources.iter_mut().enumerate() {
            warnings.extend(s.prepare(i)?);
        }
        let smallest = sources.iter().map(Source::min_spacing).fold(f64::INFINITY, f64::min);
        let mean_spacing = match params.mean_spacing {
            Some(m) => {
                positive("mean_spacing", m)?;
                m
            }
            None if smallest.is_finite() => 0.5 * (smallest + params.max_spacing),
            None => params.max_spacing,
        };
        let growth = Growth { gamma: params.growth, omega: params.exp_growth, mean_spacing };
        let boxes: Vec<Option<SourceBox>> = if params.bbox == BoxMode::Direct {
            vec![None; sources.len()]
        } else {
            sources
                .par_iter()
                .map(|s| match s {
                    Source::Surface(s) => Some(SourceBox::build(s, &growth, params.bbox_grid)),
                    _ => None,
                })
                .collect()
        };
        let entries = |with_boxes: bool| -> Vec<Entry> {
            sources
                .iter()
                .zip(&boxes)
                .map(|(s, b)| {
                    let mut reach = s.bounds();
                    let mut ds0_min = s.min_spacing();
                    if let (true, Some(b)) = (with_boxes, b) {
                        reach = reach.union(b.aabb());
                        ds0_min = ds0_min.min(b.min_spacing());
                    }
                    Entry { reach, ds0_min, a_max: s.max_strength() }
                })
                .collect()
        };
        let index = SourceIndex::new(entries(true));
        let direct_index = SourceIndex::new(entries(false));
        let stretched = sources.iter().any(|s| s.stretch().is_some_and(|st| st.ratio != 1.0));
        Ok(SizingField {
            growth,
            bounds: params.bounds(),
            mode: params.bbox,
            sources,
            boxes,
            index,
            direct_index,
            stretched,
            warnings,
            params,
        })
    }

    /// The same field with every source's stretching held to at most `cap` (a ratio ρ > cap
    /// becomes cap, ρ < 1/cap becomes 1/cap), or None when no source stretches beyond it: the
    /// field the advancing fronts are given on strongly stretched cases, the grid being adapted
    /// to the full field afterwards.
    pub fn with_ratio_at_most(&self, cap: f64) -> Option<SizingField> {
        let beyond = |r: f64| r > cap || r < 1.0 / cap;
        if !self.sources.iter().any(|s| s.stretch().is_some_and(|st| beyond(st.ratio))) {
            return None;
        }
        let mut sources = self.sources.clone();
        for s in &mut sources {
            if let Some(st) = s.stretch_mut() {
                st.ratio = st.ratio.clamp(1.0 / cap, cap);
            }
        }
        // The sources were checked when this field was built; held ratios stay valid.
        SizingField::new(self.params, sources).ok()
    }

    /// The growth parameters in use (with Δs̄ resolved).
    pub fn growth(&self) -> &Growth {
        &self.growth
    }

    /// [Δs_min, Δs_max].
    pub fn bounds(&self) -> Bounds {
        self.bounds
    }

    /// The mode surface sources are queried in.
    pub fn mode(&self) -> BoxMode {
        self.mode
    }

    /// The sources.
    pub fn sources(&self) -> &[Source] {
        &self.sources
    }

    /// The bounding box of source `i`, when it is a surface source and boxes are built.
    pub fn source_box(&self, i: usize) -> Option<&SourceBox> {
        self.boxes.get(i).and_then(|b| b.as_ref())
    }

    /// Warnings from building the field (eq. 10 clamps), naming the sources.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// True when some source stretches.
    pub fn is_anisotropic(&self) -> bool {
        self.stretched
    }

    /// The box of all sources' reach (empty without sources).
    pub fn extent(&self) -> Aabb {
        self.sources.iter().fold(Aabb::empty(), |b, s| b.union(&s.bounds()))
    }

    /// The size at x in the field's mode.
    pub fn size(&self, x: &Point3) -> Size {
        self.size_in(x, self.mode)
    }

    /// The size at x with surface sources queried in `mode` (`paper` or `footpoint` fall back
    /// to `direct` when the field was built without boxes).
    pub fn size_in(&self, x: &Point3, mode: BoxMode) -> Size {
        if self.stretched {
            // Eq. (6) weighs every source by 1/r: all of them take part.
            return self.size_exhaustive(x, mode);
        }
        Size::isotropic(self.spacing_in(x, mode))
    }

    /// The primary spacing h at x: `size(x).spacing`, bit for bit, found through the source
    /// index whether the field is stretched or not (h is the least of the sources' spacings,
    /// clamped; eq. (6)'s weighting of every source decides the stretching alone).
    pub fn spacing(&self, x: &Point3) -> f64 {
        self.spacing_in(x, self.mode)
    }

    /// h at x with surface sources queried in `mode`, through the index.
    fn spacing_in(&self, x: &Point3, mode: BoxMode) -> f64 {
        let index = if mode == BoxMode::Direct { &self.direct_index } else { &self.index };
        let h = index.min_spacing(x, &self.growth, self.bounds, |i, best| self.spacing_below(i, x, mode, best));
        self.bounds.clamp(h)
    }

    /// The size at x from every source, without the index (the reference the index is tested
    /// against).
    pub fn size_exhaustive(&self, x: &Point3, mode: BoxMode) -> Size {
        let mut acc = Accumulator::new(self.params.stretch_weights);
        for i in 0..self.sources.len() {
            acc.add(&self.contribution(i, x, mode));
        }
        acc.finish(self.bounds)
    }

    /// Source i's spacing at x when it may be below `best` (else possibly infinity): a box in
    /// footpoint mode searches its stored feet only within the distance that could still win.
    fn spacing_below(&self, i: usize, x: &Point3, mode: BoxMode, best: f64) -> f64 {
        if mode == BoxMode::Footpoint {
            if let Some(b) = &self.boxes[i] {
                if !b.contains(x) {
                    return b.footpoint_below(x, &self.growth, best);
                }
            }
        }
        self.contribution(i, x, mode).spacing
    }

    /// What source i says at x, surface sources queried in `mode`.
    pub fn contribution(&self, i: usize, x: &Point3, mode: BoxMode) -> Contribution {
        if mode != BoxMode::Direct {
            if let Some(b) = &self.boxes[i] {
                if !b.contains(x) {
                    return b.contribution(x, mode, &self.growth);
                }
            }
        }
        self.sources[i].contribution(x, &self.growth)
    }
}
