//! Surface sources (paper "Surface Sources", Figs. 3–5): a NURBS surface — a model face or any
//! surface — carrying Δs₀ on an n_u × n_v structured parameter grid.
//!
//! At each grid node Δs₀ is the minimum of the active options (SPEC §2):
//! 1. curvature, Δs₀ = 2 sin(θ/2)/κ_max (eq. 7), clamped to [Δs_min, Δs_max];
//! 2. the user's values at the four parameter corners, bilinear inside;
//! 3. L_min/n, the shortest boundary edge over the number of cells across it;
//! 4. a uniform `spacing`;
//! 5. (model faces) w/n, the face's width at the nearest boundary point over the number of cells
//!    across it ([`super::width`]), clamped to [Δs_min, Δs_max].
//!
//! Then the values are smoothed: sweeps in ±u and ±v limit each node to its neighbour's value
//! plus Γ_s times their distance, until nothing changes. A query projects x on the surface
//! (closest point, inside the trims for a trimmed face), interpolates Δs₀ bilinearly at the foot
//! point and applies the growth law with r = the distance. A stretching along u, v or a fixed
//! direction d is held, under the curvature option, to the curvature along d as well
//! (ρΔs₀ ≤ 2 sin(θ/2)/|κ_d|: [`SurfaceSource::at_foot`]).

use geometry::brep::Loop;
use geometry::nurbs::{FundamentalForms, SurfaceProjector};
use geometry::{Aabb, FaceId, Model, Point3, Surface, Vector3};

use super::trim::Trim;
use super::width::Width;
use super::{Direction, Stretch};
use crate::growth::Growth;
use crate::size::{Bounds, Contribution};
use crate::SizingError;

/// Fewest grid nodes per parameter direction (the paper's 20).
pub const MIN_GRID: usize = 20;
/// Most grid nodes per parameter direction chosen automatically.
pub const MAX_GRID: usize = 200;
/// Default angular resolution θ of eq. (7), degrees.
pub const DEFAULT_CURVATURE_ANGLE: f64 = 15.0;
/// Default surface growth rate Γ_s.
pub const DEFAULT_SURFACE_GROWTH: f64 = 0.2;

/// How a surface source sets Δs₀ on its grid.
#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceOptions {
    /// θ of eq. (7) in degrees (option 1); None: off.
    pub curvature_angle: Option<f64>,
    /// Δs₀ at the parameter corners (u₀,v₀), (u₁,v₀), (u₀,v₁), (u₁,v₁) (option 2).
    pub corner_spacing: Option<[f64; 4]>,
    /// n of option 3: Δs₀ = L_min/n.
    pub cells_across: Option<f64>,
    /// A uniform Δs₀.
    pub spacing: Option<f64>,
    /// n of option 5: Δs₀ = w/n, w the face's width (model faces only; ignored on a surface).
    pub width_cells: Option<f64>,
    /// Γ_s of the smoothing sweeps.
    pub surface_growth: f64,
    /// n_u × n_v; None: chosen from the surface (at least 20 × 20).
    pub grid: Option<(usize, usize)>,
}

impl Default for SurfaceOptions {
    /// Curvature-based sizing at θ = 15°, Γ_s = 0.2 (the paper's Fig. 4 set-up).
    fn default() -> Self {
        SurfaceOptions {
            curvature_angle: Some(DEFAULT_CURVATURE_ANGLE),
            corner_spacing: None,
            cells_across: None,
            spacing: None,
            width_cells: None,
            surface_growth: DEFAULT_SURFACE_GROWTH,
            grid: None,
        }
    }
}

/// Δs₀ on the structured parameter grid of a surface source.
#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceGrid {
    /// Node parameters in u (increasing).
    pub us: Vec<f64>,
    /// Node parameters in v (increasing).
    pub vs: Vec<f64>,
    /// Δs₀ at node (i, j), index i + j·n_u.
    pub spacing: Vec<f64>,
    /// S(u_i, v_j).
    pub points: Vec<Point3>,
    /// 2 sin(θ/2) of eq. (7) when the curvature option is on: the stretched spacing along a
    /// tangent t is then held to 2 sin(θ/2)/|κ_t| as well, κ_t the normal curvature along t.
    pub chord_factor: Option<f64>,
}

impl SurfaceGrid {
    /// The smallest Δs₀ on the grid.
    pub fn min_spacing(&self) -> f64 {
        self.spacing.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// Δs₀ at (u, v), bilinear in the cell holding it.
    pub fn interpolate(&self, u: f64, v: f64) -> f64 {
        let (i, a) = locate(&self.us, u);
        let (j, b) = locate(&self.vs, v);
        let nu = self.us.len();
        let s = |i: usize, j: usize| self.spacing[i + j * nu];
        (1.0 - a) * (1.0 - b) * s(i, j)
            + a * (1.0 - b) * s(i + 1, j)
            + (1.0 - a) * b * s(i, j + 1)
            + a * b * s(i + 1, j + 1)
    }
}

/// The cell [xs[i], xs[i+1]] holding t and the fraction of t in it.
fn locate(xs: &[f64], t: f64) -> (usize, f64) {
    let n = xs.len();
    let i = (xs.partition_point(|&x| x <= t).max(1) - 1).min(n - 2);
    let w = xs[i + 1] - xs[i];
    let a = if w > 0.0 { ((t - xs[i]) / w).clamp(0.0, 1.0) } else { 0.0 };
    (i, a)
}

/// The foot point of a query on a surface source.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceFoot {
    /// Parameters of the foot point.
    pub u: f64,
    /// Parameters of the foot point.
    pub v: f64,
    /// The foot point.
    pub point: Point3,
    /// Its distance to the query.
    pub distance: f64,
}

/// A model face's widths along its boundary, measured once ([`SurfaceSource::widths`]) and read
/// by the thin-face option of its source ([`SurfaceSource::from_face_with_widths`]).
#[derive(Clone, Debug)]
pub struct FaceWidths(Width);

impl FaceWidths {
    /// The least width.
    pub fn least(&self) -> f64 {
        self.0.least()
    }
}

/// A surface source.
#[derive(Clone, Debug)]
pub struct SurfaceSource {
    projector: SurfaceProjector<'static>,
    trim: Option<Trim>,
    grid: SurfaceGrid,
    thin: Option<Thin>,
    bounds: Aabb,
    extent: Aabb,
    /// a.
    pub strength: f64,
    /// Optional stretching along u, v or a fixed direction.
    pub stretch: Option<Stretch>,
}

impl SurfaceSource {
    /// A source on a face of a model (trimmed faces are measured inside their loops); option 3
    /// uses the face's shortest edge.
    pub fn from_face(
        model: &Model,
        face: FaceId,
        options: &SurfaceOptions,
        bounds: Bounds,
    ) -> Result<SurfaceSource, SizingError> {
        // A width past Δs_max times the cells across it asks nothing.
        let widths = match options.width_cells {
            Some(cells) => Self::widths(model, face, bounds.max * cells.max(1.0)),
            None => None,
        };
        Self::from_face_with_widths(model, face, options, bounds, widths)
    }

    /// [`SurfaceSource::from_face`] with the face's widths measured already ([`FaceWidths`];
    /// option 5 reads them when `options.width_cells` is set).
    pub fn from_face_with_widths(
        model: &Model,
        face: FaceId,
        options: &SurfaceOptions,
        bounds: Bounds,
        widths: Option<FaceWidths>,
    ) -> Result<SurfaceSource, SizingError> {
        let f = model.faces.get(face.index()).ok_or(SizingError::NoFace(face.index() + 1))?;
        let shortest = shortest_edge(model, &f.loops);
        let trim = Trim::of(&f.surface, &f.loops);
        let width = options.width_cells.and(widths).map(|w| w.0);
        Self::build(f.surface.clone(), trim, shortest, width, options, bounds)
    }

    /// The widths of a model face ([`super::width`]) below `reach`, None when it has none.
    pub fn widths(model: &Model, face: FaceId, reach: f64) -> Option<FaceWidths> {
        let f = model.faces.get(face.index())?;
        let trim = Trim::of(&f.surface, &f.loops);
        // Widths below a sliver are not counted.
        Width::of(model, &f.loops, trim.as_ref(), crate::short_edges::sliver(model), reach).map(FaceWidths)
    }

    /// The least width of a model face ([`super::width`]) below `reach`, None when it has
    /// none: what the thin-face option asks at the least, before any source is built (the
    /// field's default Δs_min never clamps it).
    pub fn least_width(model: &Model, face: FaceId, reach: f64) -> Option<f64> {
        Self::widths(model, face, reach).map(|w| w.least())
    }

    /// A source on any surface (its whole parameter domain); option 3 uses the shortest of its
    /// four boundary curves (ignoring collapsed ones).
    pub fn from_surface(
        surface: Surface,
        options: &SurfaceOptions,
        bounds: Bounds,
    ) -> Result<SurfaceSource, SizingError> {
        let ((u0, u1), (v0, v1)) = surface.domain();
        let size = surface.bbox().diagonal();
        let mut shortest = f64::INFINITY;
        for (along_u, fixed) in [(true, v0), (true, v1), (false, u0), (false, u1)] {
            let l = iso_length(&surface, along_u, fixed, 256);
            if l > 1e-9 * size {
                shortest = shortest.min(l);
            }
        }
        Self::build(surface, None, shortest, None, options, bounds)
    }

    fn build(
        surface: Surface,
        trim: Option<Trim>,
        shortest_edge: f64,
        width: Option<Width>,
        options: &SurfaceOptions,
        bounds: Bounds,
    ) -> Result<SurfaceSource, SizingError> {
        if !surface.is_finite() {
            return Err(SizingError::Surface("the surface has non-finite control points or weights".into()));
        }
        let bbox = surface.bbox();
        let grid = spacing_grid(&surface, shortest_edge, width.as_ref(), options, bounds)?;
        let thin = match (width, options.width_cells) {
            (Some(width), Some(cells)) => Some(Thin { width, cells, bounds }),
            _ => None,
        };
        let projector = SurfaceProjector::owned(surface);
        // The extent of the face itself: its sample points inside the trims and its boundary.
        let mut extent = Aabb::empty();
        match &trim {
            None => projector.samples().iter().for_each(|p| extent.grow(p)),
            Some(t) => {
                t.boundary_points().for_each(|p| extent.grow(p));
                for (k, p) in grid.points.iter().enumerate() {
                    let (u, v) = (grid.us[k % grid.us.len()], grid.vs[k / grid.us.len()]);
                    if t.contains(u, v) {
                        extent.grow(p);
                    }
                }
            }
        }
        Ok(SurfaceSource { projector, trim, grid, thin, bounds: bbox, extent, strength: 1.0, stretch: None })
    }

    /// The surface.
    pub fn surface(&self) -> &Surface {
        self.projector.surface()
    }

    /// The Δs₀ grid.
    pub fn grid(&self) -> &SurfaceGrid {
        &self.grid
    }

    /// Whether (u, v) lies inside the face's trims (always, on an untrimmed surface).
    pub fn contains(&self, u: f64, v: f64) -> bool {
        self.trim.as_ref().is_none_or(|t| t.contains(u, v))
    }

    /// The same source on a finer grid: cell i in u split in `ku[i]` (at least 1), cell j in v
    /// in `kv[j]`. The new nodes take the bilinear value of the cell they fall in, which is what
    /// a query read there before, so the field does not change; a lowering
    /// ([`SurfaceSource::lower`]) then has the finer nodes.
    pub fn refine(&mut self, ku: &[usize], kv: &[usize]) {
        let us = split_cells(&self.grid.us, &|c| ku.get(c).copied().unwrap_or(1));
        let vs = split_cells(&self.grid.vs, &|c| kv.get(c).copied().unwrap_or(1));
        let mut spacing = Vec::with_capacity(us.len() * vs.len());
        let mut points = Vec::with_capacity(us.len() * vs.len());
        for &v in &vs {
            for &u in &us {
                spacing.push(self.grid.interpolate(u, v));
                points.push(self.surface().point(u, v));
            }
        }
        self.grid = SurfaceGrid { us, vs, spacing, points, chord_factor: self.grid.chord_factor };
    }

    /// Lower Δs₀ at each grid node to `floor[node]` where that is less (nodes in the grid's
    /// order, i + j·n_u), then smooth the grid again at Γ_s = `surface_growth`.
    pub fn lower(&mut self, floor: &[f64], surface_growth: f64) {
        for (h, f) in self.grid.spacing.iter_mut().zip(floor) {
            *h = h.min(*f);
        }
        let (nu, nv) = (self.grid.us.len(), self.grid.vs.len());
        smooth(&mut self.grid.spacing, &self.grid.points, nu, nv, surface_growth);
    }

    /// The least Δs₀ of the source: its grid's, or less where option 5 asks it at a foot point.
    pub fn min_spacing(&self) -> f64 {
        self.thin.as_ref().map_or(self.grid.min_spacing(), |t| t.least().min(self.grid.min_spacing()))
    }

    /// A box holding the whole source (the surface's control net).
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// The extent of the source (sampled; the bounding box of the paper's acceleration encloses
    /// it with a margin).
    pub fn extent(&self) -> Aabb {
        self.extent
    }

    /// The closest point of the source to x (inside the trims of a trimmed face).
    pub fn foot(&self, x: &Point3) -> SurfaceFoot {
        match super::trim::trimmed_foot(&self.projector, self.trim.as_ref(), x, f64::INFINITY) {
            Some((u, v, point, distance)) => SurfaceFoot { u, v, point, distance },
            // A foot at no finite distance (a non-finite query): the surface's own answer.
            None => {
                let p = self.projector.project(x);
                SurfaceFoot { u: p.u, v: p.v, point: p.point, distance: p.distance }
            }
        }
    }

    /// Points of the source (inside its trims) on its Δs₀ grid refined `k` times per cell, with
    /// Δs₀, ρ and d there.
    pub fn surface_samples(&self, k: usize) -> Vec<(Point3, (f64, f64, Vector3))> {
        let (us, vs) = (split_cells(&self.grid.us, &|_| k), split_cells(&self.grid.vs, &|_| k));
        let mut out = Vec::with_capacity(us.len() * vs.len());
        for &v in &vs {
            for &u in &us {
                if self.trim.as_ref().is_some_and(|t| !t.contains(u, v)) {
                    continue;
                }
                let point = self.surface().point(u, v);
                let (ds0, ratio, d) = self.at_foot(&SurfaceFoot { u, v, point, distance: 0.0 });
                out.push((point, (ds0, ratio, d)));
            }
        }
        out
    }

    /// Δs₀ at a foot point and the stretching there (ρ, d). With the curvature option on, the
    /// stretched spacing ρΔs₀ is held to the curvature's own bound along d, eq. (7) with the
    /// normal curvature κ_d = II(d, d)/I(d, d) in place of κ_max (so ρ ≥ 1 still): a triangle
    /// stretched along a direction in which the face curves as much as across it cannot follow
    /// the face (a sphere stretched 4× along u at θ = 10° has its stretched spacing near its
    /// radius, and no surface grid), while along a straight direction — the ripple's crests,
    /// a cylinder's axis — κ_d = 0 and the ratio stands.
    pub fn at_foot(&self, foot: &SurfaceFoot) -> (f64, f64, Vector3) {
        let ds0 = self.grid.interpolate(foot.u, foot.v);
        let ds0 = self.thin.as_ref().map_or(ds0, |t| ds0.min(t.spacing(&foot.point)));
        let Some(Stretch { ratio, direction }) = self.stretch else { return (ds0, 1.0, Vector3::zeros()) };
        // One evaluation: the second derivatives only when the curvature bounds the ratio.
        let (su, sv, forms) = match self.grid.chord_factor {
            Some(_) => {
                let d = self.surface().derivatives(foot.u, foot.v);
                (d.su, d.sv, FundamentalForms::of(&d))
            }
            None => {
                let (_, su, sv) = self.surface().first_derivatives(foot.u, foot.v);
                (su, sv, None)
            }
        };
        let d = match direction {
            Direction::Fixed(d) => d,
            _ => {
                let t = if direction == Direction::V { sv } else { su };
                let n = t.norm();
                if !(n > 0.0 && n.is_finite()) {
                    return (ds0, 1.0, Vector3::zeros());
                }
                t / n
            }
        };
        (ds0, ratio.min(self.curvature_ratio(forms.as_ref(), su, sv, direction, ds0)), d)
    }

    /// The largest ratio the curvature allows along `direction` over Δs₀, from the fundamental
    /// forms and tangents at the foot (at least 1; infinite without the curvature option, on a
    /// straight direction, or where the forms are undefined).
    fn curvature_ratio(
        &self,
        forms: Option<&FundamentalForms>,
        su: Vector3,
        sv: Vector3,
        direction: Direction,
        ds0: f64,
    ) -> f64 {
        let (Some(c), Some(f)) = (self.grid.chord_factor, forms) else { return f64::INFINITY };
        // The tangent as (du, dv): S_u, S_v, or a fixed direction's part in the tangent plane,
        // from I·(du, dv) = (d·S_u, d·S_v).
        let (du, dv) = match direction {
            Direction::U => (1.0, 0.0),
            Direction::V => (0.0, 1.0),
            Direction::Fixed(d) => {
                let (a, b) = (d.dot(&su), d.dot(&sv));
                let det = f.e * f.g - f.f * f.f;
                ((f.g * a - f.f * b) / det, (f.e * b - f.f * a) / det)
            }
            _ => return f64::INFINITY,
        };
        let first = f.e * du * du + 2.0 * f.f * du * dv + f.g * dv * dv;
        let second = f.l * du * du + 2.0 * f.m * du * dv + f.n * dv * dv;
        let kappa = (second / first).abs();
        if !(kappa > 0.0 && kappa.is_finite() && first > 0.0) {
            return f64::INFINITY;
        }
        (c / kappa / ds0).max(1.0)
    }

    /// A warning when the curvature holds the stretching below the ratio asked somewhere on the
    /// source's grid: the least ratio allowed there and how many grid nodes are held.
    pub(crate) fn curvature_limit(&self) -> Option<String> {
        let st = self.stretch.as_ref()?;
        let (nu, mut held, mut least) = (self.grid.us.len(), 0usize, st.ratio);
        let mut nodes = 0usize;
        for (j, &v) in self.grid.vs.iter().enumerate() {
            for (i, &u) in self.grid.us.iter().enumerate() {
                if self.trim.as_ref().is_some_and(|t| !t.contains(u, v)) {
                    continue;
                }
                nodes += 1;
                let d = self.surface().derivatives(u, v);
                let forms = FundamentalForms::of(&d);
                let r = self.curvature_ratio(forms.as_ref(), d.su, d.sv, st.direction, self.grid.spacing[i + j * nu]);
                if r < 0.99 * st.ratio {
                    held += 1;
                    least = least.min(r);
                }
            }
        }
        (held > 0).then(|| {
            format!(
                "the stretching {} (ratio {}) is held by the surface's curvature along it to ratio {:.2} at least, at {held} of {nodes} grid nodes (eq. 7 along the stretching: a triangle stretched further could not follow the surface)",
                st.direction.name(),
                st.ratio,
                least
            )
        })
    }

    pub(crate) fn contribution(&self, x: &Point3, growth: &Growth) -> Contribution {
        let foot = self.foot(x);
        let (ds0, ratio, direction) = self.at_foot(&foot);
        Contribution {
            distance: foot.distance,
            spacing: growth.spacing(ds0, self.strength, foot.distance),
            primary: ds0,
            ratio,
            direction,
        }
    }
}

/// Option 5 at a query: the width at the foot point itself, which a strip lying across the
/// parameter grid's cells (a swept trailing edge's base on a plane patch) would lose between the
/// grid's nodes.
#[derive(Clone, Debug)]
struct Thin {
    width: Width,
    cells: f64,
    bounds: Bounds,
}

impl Thin {
    /// Δs₀ = w/n at the foot point p, clamped (infinite where p is not within a width of the
    /// boundary).
    fn spacing(&self, p: &Point3) -> f64 {
        let w = self.width.at(p);
        if w.is_finite() {
            self.bounds.clamp(w / self.cells)
        } else {
            f64::INFINITY
        }
    }

    /// The least Δs₀ it gives.
    fn least(&self) -> f64 {
        self.bounds.clamp(self.width.least() / self.cells)
    }
}

/// Grid parameters `xs` with cell c split in `k(c)` equal steps (at least one).
fn split_cells(xs: &[f64], k: &dyn Fn(usize) -> usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(xs.len());
    for (c, w) in xs.windows(2).enumerate() {
        let n = k(c).max(1);
        out.extend((0..n).map(|i| w[0] + (w[1] - w[0]) * i as f64 / n as f64));
    }
    out.extend(xs.last());
    out
}

/// The shortest non-degenerate edge of a face's loops.
fn shortest_edge(model: &Model, loops: &[Loop]) -> f64 {
    loops
        .iter()
        .flat_map(|l| l.coedges.iter())
        .map(|c| &model.edges[c.edge.index()])
        .filter(|e| !e.degenerate)
        .map(|e| e.length)
        .fold(f64::INFINITY, f64::min)
}

/// Length of the iso-parameter line at `fixed` (v when `along_u`), by `n` chords.
fn iso_length(surface: &Surface, along_u: bool, fixed: f64, n: usize) -> f64 {
    cumulative_length(surface, along_u, fixed, n).last().copied().unwrap_or(0.0)
}

/// Cumulative chord length along an iso-parameter line, at n + 1 equally spaced parameters.
fn cumulative_length(surface: &Surface, along_u: bool, fixed: f64, n: usize) -> Vec<f64> {
    let ((u0, u1), (v0, v1)) = surface.domain();
    let at = |s: f64| {
        if along_u {
            surface.point(u0 + (u1 - u0) * s, fixed)
        } else {
            surface.point(fixed, v0 + (v1 - v0) * s)
        }
    };
    let mut out = vec![0.0];
    let mut prev = at(0.0);
    for k in 1..=n {
        let p = at(k as f64 / n as f64);
        out.push(out[k - 1] + (p - prev).norm());
        prev = p;
    }
    out
}

/// Node parameters along one direction: equal steps of the arc length averaged over three
/// iso-lines (so that the grid is even in model space), or equal parameter steps when the lines
/// are collapsed. Also returns the average line length.
fn node_parameters(
    surface: &Surface,
    along_u: bool,
    count: Option<usize>,
    spans: usize,
    other_length: f64,
) -> (Vec<f64>, f64) {
    const CHORDS: usize = 256;
    let ((u0, u1), (v0, v1)) = surface.domain();
    let ((lo, hi), (c, d)) = if along_u { ((u0, u1), (v0, v1)) } else { ((v0, v1), (u0, u1)) };
    let mut avg = vec![0.0; CHORDS + 1];
    for f in [0.25, 0.5, 0.75] {
        let l = cumulative_length(surface, along_u, c + (d - c) * f, CHORDS);
        for (s, x) in avg.iter_mut().zip(l) {
            *s += x / 3.0;
        }
    }
    let total = avg[CHORDS];
    let n = count.unwrap_or_else(|| {
        let aspect = if other_length > 0.0 { total / other_length } else { 1.0 };
        ((MIN_GRID as f64 * aspect.max(1.0)).round() as usize).max(2 * spans + 1).clamp(MIN_GRID, MAX_GRID)
    });
    let n = n.max(2);
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        let target = total * k as f64 / (n - 1) as f64;
        let t = if total > 0.0 {
            let i = avg.partition_point(|&x| x < target).clamp(1, CHORDS);
            let (l0, l1) = (avg[i - 1], avg[i]);
            let frac = if l1 > l0 { (target - l0) / (l1 - l0) } else { 0.0 };
            (i as f64 - 1.0 + frac) / CHORDS as f64
        } else {
            k as f64 / (n - 1) as f64
        };
        out.push(lo + (hi - lo) * t.clamp(0.0, 1.0));
    }
    out[0] = lo;
    out[n - 1] = hi;
    (out, total)
}

/// The Δs₀ grid of a surface source.
fn spacing_grid(
    surface: &Surface,
    shortest_edge: f64,
    width: Option<&Width>,
    options: &SurfaceOptions,
    bounds: Bounds,
) -> Result<SurfaceGrid, SizingError> {
    let (bu, bv) = surface.breaks();
    let lu = iso_length(surface, true, 0.5 * (surface.domain().1 .0 + surface.domain().1 .1), 64);
    let lv = iso_length(surface, false, 0.5 * (surface.domain().0 .0 + surface.domain().0 .1), 64);
    let (us, _) = node_parameters(surface, true, options.grid.map(|g| g.0), bu.len() + 1, lv);
    let (vs, _) = node_parameters(surface, false, options.grid.map(|g| g.1), bv.len() + 1, lu);
    let (nu, nv) = (us.len(), vs.len());
    let ((u0, u1), (v0, v1)) = surface.domain();
    let mut points = Vec::with_capacity(nu * nv);
    let mut spacing = Vec::with_capacity(nu * nv);
    let any_option = options.curvature_angle.is_some()
        || options.corner_spacing.is_some()
        || options.cells_across.is_some()
        || options.spacing.is_some()
        || options.width_cells.is_some();
    let curvature_angle = if any_option { options.curvature_angle } else { Some(DEFAULT_CURVATURE_ANGLE) };
    if let Some(theta) = curvature_angle {
        if !(theta > 0.0 && theta < 180.0) {
            return Err(SizingError::Surface(format!("curvature angle θ = {theta}° must lie in (0°, 180°)")));
        }
    }
    let option3 = match options.cells_across {
        Some(n) if n >= 1.0 && n.is_finite() => {
            if !shortest_edge.is_finite() {
                return Err(SizingError::Surface("cells_across needs a boundary edge, and this face has none".into()));
            }
            Some(shortest_edge / n)
        }
        Some(n) => return Err(SizingError::Surface(format!("cells_across must be at least 1 (got {n})"))),
        None => None,
    };
    let option5 = match (options.width_cells, width) {
        (Some(n), Some(w)) if n >= 1.0 && n.is_finite() => Some((n, w)),
        (Some(n), _) if !(n >= 1.0 && n.is_finite()) => {
            return Err(SizingError::Surface(format!("the cells across a face's width must be at least 1 (got {n})")))
        }
        _ => None,
    };
    for &v in &vs {
        for &u in &us {
            points.push(surface.point(u, v));
            let mut h = f64::INFINITY;
            if let Some(theta) = curvature_angle {
                let kappa = max_curvature(surface, u, v);
                let c = 2.0 * (0.5 * theta.to_radians()).sin() / kappa; // eq. (7)
                h = h.min(bounds.clamp(c));
            }
            if let Some(c) = options.corner_spacing {
                let s = if u1 > u0 { (u - u0) / (u1 - u0) } else { 0.0 };
                let t = if v1 > v0 { (v - v0) / (v1 - v0) } else { 0.0 };
                h = h.min((1.0 - s) * (1.0 - t) * c[0] + s * (1.0 - t) * c[1] + (1.0 - s) * t * c[2] + s * t * c[3]);
            }
            if let Some(c) = option3 {
                h = h.min(c);
            }
            if let Some(c) = options.spacing {
                h = h.min(c);
            }
            if let Some((n, w)) = option5 {
                h = h.min(bounds.clamp(w.at(points.last().expect("pushed above")) / n));
            }
            if !h.is_finite() {
                h = bounds.max;
            }
            if !(h > 0.0) {
                return Err(SizingError::Surface(format!("the spacing on the surface is not positive ({h})")));
            }
            spacing.push(h);
        }
    }
    smooth(&mut spacing, &points, nu, nv, options.surface_growth);
    let chord_factor = curvature_angle.map(|theta| 2.0 * (0.5 * theta.to_radians()).sin());
    Ok(SurfaceGrid { us, vs, spacing, points, chord_factor })
}

/// κ_max at (u, v); at a degenerate point (a pole) the curvature of a point nudged into the
/// domain. Infinite curvature is never returned; 0 means flat.
fn max_curvature(surface: &Surface, u: f64, v: f64) -> f64 {
    let ((u0, u1), (v0, v1)) = surface.domain();
    let (uc, vc) = (0.5 * (u0 + u1), 0.5 * (v0 + v1));
    for nudge in [0.0, 1e-3, 1e-2, 1e-1] {
        let (uu, vv) = (u + (uc - u) * nudge, v + (vc - v) * nudge);
        if let Some(k) = surface.principal_curvatures(uu, vv) {
            let k = k.max_abs();
            if k.is_finite() {
                return k;
            }
        }
    }
    0.0
}

/// The smoothing sweeps: h_i ≤ h_j + Γ_s·|P_i − P_j| for grid neighbours, by alternating
/// directional sweeps until no value changes (each sweep is a pass of a monotone scheme, so it
/// terminates; the bound keeps hostile input finite).
fn smooth(h: &mut [f64], p: &[Point3], nu: usize, nv: usize, gamma_s: f64) {
    let idx = |i: usize, j: usize| i + j * nu;
    let relax = |h: &mut [f64], a: usize, b: usize| -> bool {
        let limit = h[b] + gamma_s * (p[a] - p[b]).norm();
        if limit < h[a] {
            h[a] = limit;
            true
        } else {
            false
        }
    };
    for _ in 0..4 * (nu + nv) {
        let mut changed = false;
        for j in 0..nv {
            for i in 1..nu {
                changed |= relax(h, idx(i, j), idx(i - 1, j));
            }
            for i in (0..nu - 1).rev() {
                changed |= relax(h, idx(i, j), idx(i + 1, j));
            }
        }
        for i in 0..nu {
            for j in 1..nv {
                changed |= relax(h, idx(i, j), idx(i, j - 1));
            }
            for j in (0..nv - 1).rev() {
                changed |= relax(h, idx(i, j), idx(i, j + 1));
            }
        }
        if !changed {
            break;
        }
    }
}
