//! The gap across the domain from a face to the surfaces it faces — the proximity defaults'
//! third part, beside the thin faces ([`crate::source::SurfaceSource::least_width`]) and the
//! short edges ([`crate::short_edges`]): two bodies close together, a slat's cove, a slot in a
//! machined part. A gap narrower than the spacing would be crossed by one flat tetrahedron;
//! with [`CELLS`] across it, the grid has room for shaped ones.
//!
//! At a point p of face A, n its unit normal into the domain, the gap is the distance |q − p|
//! to the nearest point q of another face B (the trimmed face's closest point to p) with
//! - q in front of p: (q − p)·n ≥ cos 45°·|q − p|, and
//! - B facing back: n_B(q)·(p − q) ≥ cos 45°·|q − p|, n_B its normal into the domain,
//!
//! for the faces B that share no vertex with A (two sides of a corner, or of a fillet between
//! them, meet: they have an angle, not a gap) and whose surface's box comes within the reach.
//! A thin solid's two sides have their normals into the domain pointing apart, so a thin wall
//! is no gap; the domain is inside the closed shell of largest volume (the far field, or a
//! file's one shell that holds the body too) and outside every other closed shell.

use geometry::nurbs::SurfaceProjector;
use geometry::{Aabb, Model, Point3, Vector3};
use rstar::primitives::{GeomWithData, Rectangle};
use rstar::{RTree, AABB};

use crate::source::trim::{trimmed_foot, Trim};
use crate::source::{SurfaceGrid, SurfaceSource, MAX_GRID};

/// Cells across a gap: its width over this is the spacing it asks.
pub const CELLS: f64 = 2.0;

/// The facing tests' cosine: within 45°.
const FACING: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// One face, for the closest point on it and its normal into the domain.
struct Probe<'m> {
    projector: SurfaceProjector<'m>,
    trim: Option<Trim>,
    /// +1 when the domain lies on the side of S_u × S_v, −1 when on the other.
    side: f64,
    /// The surface's box (its control points': it holds the trimmed face).
    bbox: Aabb,
}

/// The faces of a model, for the gap at points of them.
pub struct Gaps<'m> {
    /// Per face; None for a face in no closed shell (it bounds no domain).
    probes: Vec<Option<Probe<'m>>>,
    /// Per face, the faces that share a vertex with it (itself included), sorted.
    neighbours: Vec<Vec<u32>>,
    /// The boxes of the faces that bound the domain, for the faces within a reach.
    boxes: RTree<GeomWithData<Rectangle<[f64; 3]>, usize>>,
    /// Gaps below this are slivers of the sewing ([`crate::short_edges::sliver`]).
    floor: f64,
}

impl<'m> Gaps<'m> {
    /// The faces of `model`, each with the side its domain lies on.
    pub fn new(model: &'m Model) -> Gaps<'m> {
        let closed: Vec<&geometry::brep::Shell> = model.shells.iter().filter(|s| s.closed && s.oriented).collect();
        let outer = closed.iter().enumerate().max_by(|a, b| a.1.volume.total_cmp(&b.1.volume)).map(|(i, _)| i);
        let mut side = vec![0.0; model.faces.len()];
        for (k, shell) in closed.iter().enumerate() {
            for f in &shell.faces {
                // Outward S_u × S_v when the face's sense is true; the domain is inside the
                // outer shell and outside the others.
                let outward = if model.faces[f.index()].sense { 1.0 } else { -1.0 };
                side[f.index()] = if Some(k) == outer { -outward } else { outward };
            }
        }
        let probes = model
            .faces
            .iter()
            .zip(&side)
            .map(|(f, &side)| {
                (side != 0.0).then(|| Probe {
                    projector: SurfaceProjector::new(&f.surface),
                    trim: Trim::of(&f.surface, &f.loops),
                    side,
                    bbox: f.surface.bbox(),
                })
            })
            .collect::<Vec<Option<Probe>>>();
        let boxes = probes
            .iter()
            .enumerate()
            .filter_map(|(b, probe)| {
                let bx = &probe.as_ref()?.bbox;
                let corner = |p: &Point3| [p.x, p.y, p.z];
                Some(GeomWithData::new(Rectangle::from_corners(corner(&bx.min), corner(&bx.max)), b))
            })
            .collect();
        Gaps {
            probes,
            neighbours: neighbours(model),
            boxes: RTree::bulk_load(boxes),
            floor: crate::short_edges::sliver(model),
        }
    }

    /// Whether face `face` bounds the domain (lies in a closed shell).
    pub fn bounds_domain(&self, face: usize) -> bool {
        self.probes.get(face).is_some_and(|p| p.is_some())
    }

    /// The unit normal of face `face` into the domain at (u, v); None for a face that bounds
    /// no domain, or at a point with no normal.
    pub fn normal(&self, face: usize, u: f64, v: f64) -> Option<Vector3> {
        let probe = self.probes.get(face)?.as_ref()?;
        let n = probe.projector.surface().normal(u, v)?;
        let len = n.norm();
        (len > 0.0 && len.is_finite()).then(|| n * (probe.side / len))
    }

    /// The gap at point `p` of face `face`, `n` the face's normal into the domain there, when
    /// it is below `reach` (and no sliver); infinite otherwise.
    pub fn at(&self, face: usize, p: &Point3, n: &Vector3, reach: f64) -> f64 {
        // The faces whose box comes within the reach, nearest box first: once a gap is found,
        // a box beyond it holds no nearer face.
        let around =
            AABB::from_corners([p.x - reach, p.y - reach, p.z - reach], [p.x + reach, p.y + reach, p.z + reach]);
        let mut near: Vec<(f64, usize)> = self
            .boxes
            .locate_in_envelope_intersecting(&around)
            .filter_map(|g| self.probes[g.data].as_ref().map(|probe| (probe.bbox.distance(p), g.data)))
            .filter(|&(d, b)| d < reach && self.neighbours[face].binary_search(&(b as u32)).is_err())
            .collect();
        near.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        let mut best = reach;
        for (boxed, b) in near {
            if boxed >= best {
                break;
            }
            let Some(probe) = &self.probes[b] else { continue };
            let Some((u, v, q, d)) = trimmed_foot(&probe.projector, probe.trim.as_ref(), p, best) else { continue };
            if d < self.floor {
                continue;
            }
            let dir = (q - p) / d;
            if dir.dot(n) < FACING {
                continue;
            }
            if self.normal(b, u, v).is_some_and(|nb| -dir.dot(&nb) >= FACING) {
                best = d;
            }
        }
        if best < reach {
            best
        } else {
            f64::INFINITY
        }
    }
}

/// Per face, the faces sharing a vertex with it (itself included), sorted.
fn neighbours(model: &Model) -> Vec<Vec<u32>> {
    let mut faces_of_vertex: Vec<Vec<u32>> = vec![Vec::new(); model.vertices.len()];
    let mut vertices_of_face: Vec<Vec<usize>> = vec![Vec::new(); model.faces.len()];
    for (f, face) in model.faces.iter().enumerate() {
        for c in face.loops.iter().flat_map(|l| &l.coedges) {
            for v in model.edges[c.edge.index()].vertices {
                faces_of_vertex[v.index()].push(f as u32);
                vertices_of_face[f].push(v.index());
            }
        }
    }
    vertices_of_face
        .iter()
        .enumerate()
        .map(|(f, vs)| {
            let mut out: Vec<u32> = vs.iter().flat_map(|&v| faces_of_vertex[v].iter().copied()).collect();
            out.push(f as u32);
            out.sort_unstable();
            out.dedup();
            out
        })
        .collect()
}

/// Lower `source`, the source of face `face`, to the spacing its gaps ask: at each grid node
/// inside the trims whose gap is below [`CELLS`] times `spacing` there (the field without the
/// gaps), Δs₀ = gap/[`CELLS`], then the Γ_s sweeps at `surface_growth`. Where the least gap is
/// below the grid's node spacing round it (two spheres nearly touching: the gap grows within a
/// cell), the cells of the band of rows and columns that have a gap (and one more each side)
/// are first split, adding up to [`MAX_GRID`] nodes a direction, and the fine nodes in the cells
/// round the gap are measured. Returns the least gap; None when no node has one.
pub fn lower_by_gaps(
    gaps: &Gaps,
    face: usize,
    source: &mut SurfaceSource,
    spacing: &dyn Fn(&Point3) -> f64,
    surface_growth: f64,
) -> Option<f64> {
    let coarse = node_gaps(gaps, face, source, spacing, &|_, _| true);
    let least = coarse.iter().copied().fold(f64::INFINITY, f64::min);
    if !least.is_finite() {
        return None;
    }
    let grid = source.grid();
    let (nu, nv) = (grid.us.len(), grid.vs.len());
    let k = (node_step(grid, &coarse) / least).ceil().max(1.0) as usize;
    let values = if k > 1 {
        // The band of cells with a gap at a corner, one more each side, split k times (at most
        // MAX_GRID more nodes a direction).
        let with_gap = |k: usize| coarse[k].is_finite();
        let (ku, su) = band(nu, k, &|i| (0..nv).any(|j| with_gap(i + j * nu)));
        let (kv, sv) = band(nv, k, &|j| (0..nu).any(|i| with_gap(i + j * nu)));
        // A fine node is measured when its coarse cell has a corner with a gap.
        let near = |i: usize, j: usize| {
            let (a, b) = (su[i].min(nu - 2), sv[j].min(nv - 2));
            [(a, b), (a + 1, b), (a, b + 1), (a + 1, b + 1)].iter().any(|&(x, y)| with_gap(x + y * nu))
        };
        source.refine(&ku, &kv);
        node_gaps(gaps, face, source, spacing, &near)
    } else {
        coarse
    };
    let least = values.iter().copied().fold(least, f64::min);
    let floor: Vec<f64> = values.iter().map(|g| g / CELLS).collect();
    source.lower(&floor, surface_growth);
    Some(least)
}

/// The split of the n − 1 cells of one direction: cells within one of a line `has` marks split
/// in up to `k` (as many as MAX_GRID more nodes allow), others in one. Returns the factors and,
/// per fine node, its coarse cell.
fn band(n: usize, k: usize, has: &dyn Fn(usize) -> bool) -> (Vec<usize>, Vec<usize>) {
    let cells = n.saturating_sub(1);
    let marked: Vec<bool> = (0..cells).map(|c| (c.saturating_sub(1)..(c + 3).min(n)).any(has)).collect();
    let count = marked.iter().filter(|&&m| m).count().max(1);
    let k = k.min(1 + MAX_GRID / count).max(1);
    let factors: Vec<usize> = marked.iter().map(|&m| if m { k } else { 1 }).collect();
    let mut cell_of: Vec<usize> = factors.iter().enumerate().flat_map(|(c, &f)| std::iter::repeat_n(c, f)).collect();
    cell_of.push(cells.max(1) - 1);
    (factors, cell_of)
}

/// The gap at each node (i, j) of `source`'s grid inside its trims for which `measure(i, j)`,
/// infinite elsewhere and where it is not below [`CELLS`] times `spacing`.
fn node_gaps(
    gaps: &Gaps,
    face: usize,
    source: &SurfaceSource,
    spacing: &dyn Fn(&Point3) -> f64,
    measure: &dyn Fn(usize, usize) -> bool,
) -> Vec<f64> {
    let grid = source.grid();
    let nu = grid.us.len();
    (0..grid.points.len())
        .map(|k| {
            let (i, j) = (k % nu, k / nu);
            let (u, v) = (grid.us[i], grid.vs[j]);
            if !measure(i, j) || !source.contains(u, v) {
                return f64::INFINITY;
            }
            let p = &grid.points[k];
            let Some(n) = gaps.normal(face, u, v) else { return f64::INFINITY };
            // The field is at most the node's own Δs₀: the gap below CELLS times that first,
            // then the field's own spacing asked only where there is one.
            let g = gaps.at(face, p, &n, CELLS * grid.spacing[k]);
            if g.is_finite() && g < CELLS * spacing(p) {
                g
            } else {
                f64::INFINITY
            }
        })
        .collect()
}

/// The longest distance from a node with a gap to its grid neighbours: the grid's resolution
/// where the gap is.
fn node_step(grid: &SurfaceGrid, gaps: &[f64]) -> f64 {
    let (nu, nv) = (grid.us.len(), grid.vs.len());
    let mut step: f64 = 0.0;
    for k in (0..gaps.len()).filter(|&k| gaps[k].is_finite()) {
        let (i, j) = (k % nu, k / nu);
        for (a, b) in [(i.wrapping_sub(1), j), (i + 1, j), (i, j.wrapping_sub(1)), (i, j + 1)] {
            if a < nu && b < nv {
                step = step.max((grid.points[k] - grid.points[a + b * nu]).norm());
            }
        }
    }
    step
}
