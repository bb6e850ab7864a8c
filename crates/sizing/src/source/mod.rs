//! Sources (SPEC §2; the paper's "Point/Line Sources", "Surface Sources" and "Volume Sources"):
//! the shapes that prescribe a spacing, each with its exact shortest distance to a target point,
//! the parameters interpolated at the foot point, and its stretching.

mod line;
mod point;
mod surface;
pub(crate) mod trim;
mod volume;
mod width;

pub use line::LineSource;
pub use point::PointSource;
pub use surface::{
    FaceWidths, SurfaceFoot, SurfaceGrid, SurfaceOptions, SurfaceSource, DEFAULT_CURVATURE_ANGLE,
    DEFAULT_SURFACE_GROWTH, MAX_GRID, MIN_GRID,
};
pub use volume::{ConeSource, SphereSource};

use geometry::{Aabb, Point3, Vector3};

use crate::growth::Growth;
use crate::size::Contribution;
use crate::SizingError;

/// Which way a source stretches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Direction {
    /// A fixed direction (normalised when the source is built).
    Fixed(Vector3),
    /// Along a line source or the axis of a cylinder/cone.
    Axial,
    /// Along the cone's surface generator in the meridional plane through the point.
    Tangential,
    /// Around the axis (axis × radial direction); the ratio falls to 1 on the axis.
    Circumferential,
    /// Along a surface source's u tangent at the foot point.
    U,
    /// Along a surface source's v tangent at the foot point.
    V,
}

impl Direction {
    fn name(&self) -> &'static str {
        match self {
            Direction::Fixed(_) => "a fixed direction",
            Direction::Axial => "axial",
            Direction::Tangential => "tangential",
            Direction::Circumferential => "circumferential",
            Direction::U => "along u",
            Direction::V => "along v",
        }
    }
}

/// Anisotropic stretching of a source: ΔS₀ = ratio · Δs₀ along `direction`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stretch {
    /// ρ = ΔS₀/Δs₀ (> 0; > 1 stretches, < 1 compresses along the direction).
    pub ratio: f64,
    /// The direction, or how to find it.
    pub direction: Direction,
}

/// One source of any kind.
#[derive(Clone, Debug)]
pub enum Source {
    /// A point.
    Point(PointSource),
    /// A segment A–B.
    Line(LineSource),
    /// A solid or hollow sphere.
    Sphere(SphereSource),
    /// A solid or hollow cylinder or cone (a cylinder is a cone with equal end radii).
    Cone(ConeSource),
    /// A NURBS surface (a model face or any surface) with spacing from curvature, corner values
    /// or its shortest edge.
    Surface(Box<SurfaceSource>),
}

impl Source {
    /// The kind, as the case file names it.
    pub fn kind(&self) -> &'static str {
        match self {
            Source::Point(_) => "point",
            Source::Line(_) => "line",
            Source::Sphere(_) => "sphere",
            Source::Cone(c) if c.is_cylinder() => "cylinder",
            Source::Cone(_) => "cone",
            Source::Surface(_) => "surface",
        }
    }

    /// What the source says at `x` (direct evaluation: surface sources project onto the surface).
    pub fn contribution(&self, x: &Point3, growth: &Growth) -> Contribution {
        match self {
            Source::Point(s) => s.contribution(x, growth),
            Source::Line(s) => s.contribution(x, growth),
            Source::Sphere(s) => s.contribution(x, growth),
            Source::Cone(s) => s.contribution(x, growth),
            Source::Surface(s) => s.contribution(x, growth),
        }
    }

    /// The region at distance 0 from the source (a box holding it).
    pub fn bounds(&self) -> Aabb {
        match self {
            Source::Point(s) => Aabb::from_points([&s.center]),
            Source::Line(s) => Aabb::from_points([&s.a, &s.b]),
            Source::Sphere(s) => s.bounds(),
            Source::Cone(s) => s.bounds(),
            Source::Surface(s) => s.bounds(),
        }
    }

    /// The smallest Δs₀ anywhere on the source.
    pub fn min_spacing(&self) -> f64 {
        match self {
            Source::Point(s) => s.spacing,
            Source::Line(s) => s.spacing[0].min(s.spacing[1]),
            Source::Sphere(s) => s.spacing,
            Source::Cone(s) => s.spacing[0].min(s.spacing[1]),
            Source::Surface(s) => s.min_spacing(),
        }
    }

    /// The largest strength a anywhere on the source.
    pub fn max_strength(&self) -> f64 {
        match self {
            Source::Point(s) => s.strength,
            Source::Line(s) => s.strength[0].max(s.strength[1]),
            Source::Sphere(s) => s.strength,
            Source::Cone(s) => s.strength[0].max(s.strength[1]),
            Source::Surface(s) => s.strength,
        }
    }

    /// The stretching, if any.
    pub fn stretch(&self) -> Option<&Stretch> {
        match self {
            Source::Point(s) => s.stretch.as_ref(),
            Source::Line(s) => s.stretch.as_ref(),
            Source::Sphere(s) => s.stretch.as_ref(),
            Source::Cone(s) => s.stretch.as_ref(),
            Source::Surface(s) => s.stretch.as_ref(),
        }
    }

    /// The stretching, to change.
    pub(crate) fn stretch_mut(&mut self) -> Option<&mut Stretch> {
        match self {
            Source::Point(s) => s.stretch.as_mut(),
            Source::Line(s) => s.stretch.as_mut(),
            Source::Sphere(s) => s.stretch.as_mut(),
            Source::Cone(s) => s.stretch.as_mut(),
            Source::Surface(s) => s.stretch.as_mut(),
        }
    }

    /// Check the parameters; normalise directions; clamp a circumferential ratio by eq. (10)
    /// (returning a warning). `index` is the source's 0-based position, used in messages.
    pub(crate) fn prepare(&mut self, index: usize) -> Result<Vec<String>, SizingError> {
        let bad = |what: String| SizingError::Source { index: index + 1, message: what };
        let positive = |name: &str, v: f64| -> Result<(), SizingError> {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(bad(format!("{name} must be positive and finite (got {v})")))
            }
        };
        let finite = |name: &str, p: &Point3| -> Result<(), SizingError> {
            if p.iter().all(|c| c.is_finite()) {
                Ok(())
            } else {
                Err(bad(format!("{name} must be finite")))
            }
        };
        let kind = self.kind();
        let allowed: &[&str] = match self {
            Source::Point(s) => {
                finite("center", &s.center)?;
                positive("spacing", s.spacing)?;
                positive("strength", s.strength)?;
                &["a fixed direction"]
            }
            Source::Line(s) => {
                finite("a", &s.a)?;
                finite("b", &s.b)?;
                if !((s.b - s.a).norm() > 0.0) {
                    return Err(bad("a line source needs two different end points".into()));
                }
                for k in 0..2 {
                    positive("spacing", s.spacing[k])?;
                    positive("strength", s.strength[k])?;
                }
                &["a fixed direction", "axial"]
            }
            Source::Sphere(s) => {
                finite("center", &s.center)?;
                positive("radius", s.radius)?;
                positive("spacing", s.spacing)?;
                positive("strength", s.strength)?;
                if !(s.inner_radius >= 0.0 && s.inner_radius < s.radius) {
                    return Err(bad(format!("inner radius {} must lie in [0, {})", s.inner_radius, s.radius)));
                }
                &["a fixed direction"]
            }
            Source::Cone(s) => {
                s.check().map_err(bad)?;
                &["a fixed direction", "axial", "tangential", "circumferential"]
            }
            Source::Surface(s) => {
                positive("strength", s.strength)?;
                &["a fixed direction", "along u", "along v"]
            }
        };
        let mut warnings = Vec::new();
        let stretch = match self {
            Source::Point(s) => &mut s.stretch,
            Source::Line(s) => &mut s.stretch,
            Source::Sphere(s) => &mut s.stretch,
            Source::Cone(s) => &mut s.stretch,
            Source::Surface(s) => &mut s.stretch,
        };
        if let Some(st) = stretch {
            positive("stretch ratio", st.ratio)?;
            if !allowed.contains(&st.direction.name()) {
                return Err(bad(format!(
                    "a {kind} source cannot stretch {}; it takes {}",
                    st.direction.name(),
                    allowed.join(", ")
                )));
            }
            if let Direction::Fixed(d) = &mut st.direction {
                let n = d.norm();
                if !(n > 0.0 && n.is_finite()) {
                    return Err(bad("the stretching direction must be a finite, non-zero vector".into()));
                }
                *d /= n;
            }
        }
        if let Source::Cone(c) = self {
            if let Some(w) = c.limit_circumferential() {
                warnings.push(format!("source {}: {w}", index + 1));
            }
        }
        if let Source::Surface(s) = self {
            if let Some(w) = s.curvature_limit() {
                warnings.push(format!("source {}: {w}", index + 1));
            }
        }
        Ok(warnings)
    }
}

/// What a source of one spacing `ds0` and strength `a` everywhere, stretched in a fixed
/// direction (or not at all), says at distance `r` (a point source, a sphere).
pub(crate) fn uniform_contribution(
    r: f64,
    ds0: f64,
    a: f64,
    stretch: &Option<Stretch>,
    growth: &Growth,
) -> Contribution {
    let (ratio, direction) = fixed_stretch(stretch);
    Contribution { distance: r, spacing: growth.spacing(ds0, a, r), primary: ds0, ratio, direction }
}

/// The stretching part of a contribution for a fixed direction (or none).
pub(crate) fn fixed_stretch(stretch: &Option<Stretch>) -> (f64, Vector3) {
    match stretch {
        Some(Stretch { ratio, direction: Direction::Fixed(d) }) => (*ratio, *d),
        _ => (1.0, Vector3::zeros()),
    }
}
