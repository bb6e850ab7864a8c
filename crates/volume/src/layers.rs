//! Advancing layers (Pirzadeh, AIAA J 32(8) 1994 and 34(1) 1996): thin cells marched from the
//! wall faces of the surface grid, layer by layer, before the inviscid front fills the rest.
//!
//! **Directions.** Each wall node marches along one fixed unit direction n: the angle-weighted
//! mean of its wall triangles' inward normals, pulled towards the "most normal" direction
//! (maximising the smallest dot product with them; Aubry & Löhner 2008) and smoothed over its
//! neighbours. A node where a wall meets a non-wall face (a symmetry plane) marches *in* that
//! face, which must be planar: n is projected on the plane (on the line of two planes), so the
//! layers slide along it.
//!
//! **Heights (the growth law).** Layer k has height δₖ = δ₁·gᵏ⁻¹ (first height δ₁, growth rate g)
//! and level k lies at zₖ = Σⱼ≤ₖ δⱼ = δ₁(gᵏ − 1)/(g − 1) along n: the law holds exactly where a
//! node is not stopped.
//!
//! **Stops.** A node's thickness T is the smallest of: z at the layer count limit; z at the last
//! layer whose height does not exceed the local spacing along n, s = 1/√(nᵀMn) at the layer's base,
//! nor the shortest top edge of the node's column below it (aspect ratio ≈ 1 at the top, so the
//! inviscid tetrahedra start at the right size); z at the last layer whose top edges have grown
//! or shrunk by at most [`LayerOptions::lateral`] against the wall's (convex edges of small radius such as a
//! leading edge fan the columns out and stretch the top faces, concave corners squeeze them);
//! [`LayerOptions::proximity`] × the distance along n to the nearest other surface triangle (facing walls
//! leave a gap between their layers); 0 where n cannot see all its wall triangles
//! ([`LayerOptions::min_visibility`]). Neighbours' thicknesses then differ by at most [`LayerOptions::slope`] × their
//! distance, so the layers' top is a gentle surface. A node's layer count is the largest k with
//! zₖ ≤ T.
//!
//! **Cells.** Over each wall triangle, the cell of layer k joins level k − 1 to level k of its
//! three nodes: a prism when all three march that far, a pyramid when two do (apex at the
//! stopped node), a tetrahedron when one does. A cell is valid when every tetrahedron of every
//! decomposition of it is positive (exact predicates); a node of an invalid cell is stopped
//! below it, and the stops are graded again, until every cell is valid and the top surface
//! crosses neither itself nor the rest of the surface grid.
//!
//! In tetrahedral mode each prism and pyramid is cut into tetrahedra, every quadrilateral
//! split by the diagonal through its smallest node number (Dompierre et al. 1999), so that
//! neighbours agree.

use std::collections::{BTreeMap, BTreeSet};

use mesh::volume::{prism_decompositions, pyramid_decompositions, split_prism, split_pyramid};
use mesh::{Point3, SurfaceMesh, Vector3};
use rayon::prelude::*;
use rstar::primitives::{GeomWithData, Rectangle};
use rstar::{RTree, AABB};
use sizing::SizingField;

use crate::predicates::{orient_sign, P};

/// The layers' thresholds (one tuning struct beside the user's [`LayerSpec`]): the defaults are
/// the values every test, example and benchmark of this repository runs with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LayerOptions {
    /// Smallest dot product of a marching direction with the inward normals of its node's wall
    /// triangles: below it the node gets no layers (a cusp such as a sharp trailing edge with
    /// no room for one direction). Default 0.1 (cos 84°).
    pub min_visibility: f64,
    /// Fraction of the distance along n to the nearest other surface that a node's layers may
    /// fill: two facing walls keep a gap of at least 1 − 2·proximity of their distance.
    /// Default 0.45.
    pub proximity: f64,
    /// Largest factor by which a column's top edges may grow (or, inverted, shrink) against the
    /// same edges on the wall: beyond it the top faces, the inviscid front, are too stretched
    /// for the front (convex edges of small radius grow them, concave corners shrink them).
    /// Default 2.
    pub lateral: f64,
    /// Largest difference of two neighbours' layer thicknesses per unit of their distance.
    /// Default 0.5.
    pub slope: f64,
    /// Largest angle (radians) between a face's triangle normals for the face to count as
    /// planar, so that layers may slide along it. Default 1e-6.
    pub planar_angle: f64,
    /// Rounds of stopping and re-grading before the layers give up (each round stops nodes
    /// lower). Default 60.
    pub max_rounds: usize,
}

impl Default for LayerOptions {
    fn default() -> LayerOptions {
        LayerOptions {
            min_visibility: 0.1,
            proximity: 0.45,
            lateral: 2.0,
            slope: 0.5,
            planar_angle: 1e-6,
            max_rounds: 60,
        }
    }
}

/// The kind of the layer cells.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Elements {
    /// Prisms (pyramids and tetrahedra where layer counts change).
    Prism,
    /// Tetrahedra only (each prism and pyramid cut).
    Tet,
}

/// What the layers are asked for.
#[derive(Clone, Debug, PartialEq)]
pub struct LayerSpec {
    /// Per model face (0-based, as the surface grid's `faces` numbers them): the face is a wall.
    pub walls: Vec<bool>,
    /// δ₁, the first layer's height.
    pub first_height: f64,
    /// g, the ratio of consecutive heights.
    pub growth: f64,
    /// The largest layer count.
    pub max_layers: usize,
    /// The cells' kind.
    pub elements: Elements,
}

impl LayerSpec {
    /// zₖ: the distance of level k from the wall.
    pub fn level(&self, k: usize) -> f64 {
        if self.growth == 1.0 {
            self.first_height * k as f64
        } else {
            self.first_height * (self.growth.powi(k as i32) - 1.0) / (self.growth - 1.0)
        }
    }

    /// δₖ: the height of layer k (k ≥ 1).
    pub fn height(&self, k: usize) -> f64 {
        self.first_height * self.growth.powi(k as i32 - 1)
    }

    /// The largest k ≤ the count limit with zₖ ≤ t.
    pub fn count_within(&self, t: f64) -> usize {
        let mut k = 0;
        while k < self.max_layers && self.level(k + 1) <= t * (1.0 + 1e-12) {
            k += 1;
        }
        k
    }
}

/// Why layers could not be grown.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LayerError {
    /// No triangle carries a wall tag.
    #[error("no surface triangle is on a wall face: [layers] faces selects none of the meshed faces")]
    NoWall,
    /// A wall meets a face along which the layers cannot slide.
    #[error("the layers would slide along face {face}, which is not planar (normals {angle_deg:.3e}° apart): layers meet only planar faces (symmetry planes); make face {face} a wall too, or keep it away from the walls")]
    NotPlanar {
        /// The face (1-based, as `sourcegrid inspect` lists them).
        face: usize,
        /// The largest angle between its triangles' normals.
        angle_deg: f64,
    },
    /// The stops did not settle.
    #[error("the layers could not be made valid after {rounds} rounds of stopping ({cells} cells still invalid, near ({x:.6e}, {y:.6e}, {z:.6e}))")]
    Unsettled {
        /// Rounds made.
        rounds: usize,
        /// Invalid cells left.
        cells: usize,
        /// Where one of them is.
        x: f64,
        /// y.
        y: f64,
        /// z.
        z: f64,
    },
}

/// Why nodes stopped below the count limit, counted over wall nodes (a node counts once, under
/// its tightest stop before grading).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LayerStats {
    /// Wall nodes.
    pub wall_nodes: usize,
    /// Nodes that reached the count limit.
    pub full: usize,
    /// Nodes stopped where the layer height reached the local spacing.
    pub by_spacing: usize,
    /// Nodes stopped where a top edge would have grown or shrunk by more than [`LayerOptions::lateral`].
    pub by_stretching: usize,
    /// Nodes stopped by a facing surface.
    pub by_proximity: usize,
    /// Nodes with no direction that sees all their wall triangles.
    pub invisible: usize,
    /// Nodes lowered by grading (beyond their own stop).
    pub by_grading: usize,
    /// Nodes lowered because a cell was invalid or the top crossed the surface.
    pub by_validity: usize,
    /// Rounds of the validity loop.
    pub rounds: usize,
    /// Smallest and largest layer count over wall nodes.
    pub counts: (usize, usize),
}

/// A boundary face of the layers on a face the layers slide along, turned out of the domain.
#[derive(Clone, Debug, PartialEq)]
pub struct Side {
    /// Its nodes.
    pub nodes: SideNodes,
    /// The model face (0-based) and the tag.
    pub face: u32,
    /// Tag index.
    pub tag: u32,
}

/// The nodes of a [`Side`]: a triangle where one node of the column's edge has stopped
/// growing, else a quadrilateral.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SideNodes {
    /// Three nodes.
    Triangle([u32; 3]),
    /// Four nodes, in turn.
    Quad([u32; 4]),
}

/// The layers grown on a surface grid.
#[derive(Clone, Debug, Default)]
pub struct Layers {
    /// All nodes: the surface grid's, then the layer nodes column by column.
    pub points: Vec<Point3>,
    /// Prisms [a, b, c, a′, b′, c′]: (a, b, c) turned towards (a′, b′, c′) (the VTK/UGRID order).
    pub prisms: Vec<[u32; 6]>,
    /// Pyramids [a, b, c, d, e]: base abcd turned towards the apex e.
    pub pyramids: Vec<[u32; 5]>,
    /// Positive tetrahedra.
    pub tets: Vec<[u32; 4]>,
    /// Per surface node: its layer count (0 off the walls).
    pub count: Vec<usize>,
    /// Per surface node: its column (level k ≥ 1 is `column[i][k - 1]`).
    pub column: Vec<Vec<u32>>,
    /// Per surface triangle: the face the inviscid front starts from, turned out of the domain
    /// (the triangle itself off the walls, its top on them).
    pub top: Vec<[u32; 3]>,
    /// The layers' faces on the faces they slide along.
    pub sides: Vec<Side>,
    /// Faces the layers slide along, with the wall nodes of each that moved: (face, [(surface
    /// node, its top node)]). Their triangles must be remade to meet the moved nodes.
    pub slides: Vec<(u32, Vec<(u32, u32)>)>,
    /// Per surface node: its marching direction (zero off the walls).
    pub direction: Vec<Vector3>,
    /// Counters.
    pub stats: LayerStats,
}

impl Layers {
    /// The top node of surface node i (i itself when it has no layers).
    pub fn top_of(&self, i: usize) -> u32 {
        self.column[i].last().copied().unwrap_or(i as u32)
    }
}

fn p(x: &Point3) -> P {
    [x.x, x.y, x.z]
}

/// Node → incident triangles, as compressed rows.
fn incidence(n: usize, tris: &[[u32; 3]]) -> (Vec<usize>, Vec<u32>) {
    let mut start = vec![0usize; n + 1];
    for t in tris {
        for &v in t {
            start[v as usize + 1] += 1;
        }
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut at = start.clone();
    let mut list = vec![0u32; start[n]];
    for (k, t) in tris.iter().enumerate() {
        for &v in t {
            list[at[v as usize]] = k as u32;
            at[v as usize] += 1;
        }
    }
    (start, list)
}

/// Grow layers on the wall triangles of `surface` (oriented as the domain's boundary, normals
/// out of the domain: [`SurfaceMesh::orient_as_domain`]).
pub fn grow(
    surface: &SurfaceMesh,
    field: &SizingField,
    spec: &LayerSpec,
    opts: &LayerOptions,
) -> Result<Layers, LayerError> {
    let walls = Walls::new(surface, spec, opts)?;
    let direction = walls.directions();
    let mut stats = LayerStats { wall_nodes: walls.wall_node.iter().filter(|&&w| w).count(), ..LayerStats::default() };
    let own = walls.own_stops(field, &direction);
    let mut thickness = walls.proximity(&direction, &own);
    for (i, stop) in own.iter().enumerate() {
        let Some((t_own, why)) = *stop else { continue };
        match why {
            Stop::Invisible => stats.invisible += 1,
            _ if thickness[i] < t_own => stats.by_proximity += 1,
            Stop::Spacing => stats.by_spacing += 1,
            Stop::Stretching => stats.by_stretching += 1,
            Stop::Full => stats.full += 1,
        }
    }
    let own_thickness = thickness.clone();
    grade(surface, &walls.neighbours, &mut thickness, opts.slope);
    stats.by_grading =
        (0..surface.points.len()).filter(|&i| walls.wall_node[i] && thickness[i] < own_thickness[i]).count();
    let count = walls.settle(&direction, thickness, &mut stats)?;
    Ok(walls.assemble(direction, count, stats))
}

/// Why a wall node's own layers stop (before proximity and grading).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Stop {
    /// At the layer count limit.
    Full,
    /// The next layer would be taller than the local spacing or the top edges.
    Spacing,
    /// Its direction cannot see all its wall triangles ([`LayerOptions::min_visibility`]): no layers.
    Invisible,
    /// The next layer's top edges would grow or shrink past [`LayerOptions::lateral`].
    Stretching,
}

/// The surface grid as the layers see it: each node's triangles, the inward normals, the wall
/// nodes, the planes of the faces the layers slide along and each wall node's wall neighbours.
struct Walls<'a> {
    surface: &'a SurfaceMesh,
    spec: &'a LayerSpec,
    opts: &'a LayerOptions,
    start: Vec<usize>,
    list: Vec<u32>,
    inward: Vec<Vector3>,
    wall_node: Vec<bool>,
    slide_faces: BTreeSet<u32>,
    plane: BTreeMap<u32, Vector3>,
    neighbours: Vec<Vec<u32>>,
}

impl<'a> Walls<'a> {
    /// The walls of `spec` on `surface`; refused when there is none, or when a face the layers
    /// would slide along is not planar.
    fn new(surface: &'a SurfaceMesh, spec: &'a LayerSpec, opts: &'a LayerOptions) -> Result<Walls<'a>, LayerError> {
        let n = surface.points.len();
        let tris = &surface.triangles;
        let is_wall = |t: usize| spec.walls.get(surface.faces[t] as usize).copied().unwrap_or(false);
        if !(0..tris.len()).any(is_wall) {
            return Err(LayerError::NoWall);
        }
        let (start, list) = incidence(n, tris);
        // Inward unit normals (into the domain).
        let inward: Vec<Vector3> = (0..tris.len()).map(|t| -surface.normal(t).normalize()).collect();
        let mut w = Walls {
            surface,
            spec,
            opts,
            start,
            list,
            inward,
            wall_node: Vec::new(),
            slide_faces: BTreeSet::new(),
            plane: BTreeMap::new(),
            neighbours: vec![Vec::new(); n],
        };
        w.wall_node = (0..n).map(|i| w.around(i).any(|t| w.is_wall(t))).collect();
        // Planes of the faces the layers slide along.
        let slides: Vec<u32> = (0..n)
            .filter(|&i| w.wall_node[i])
            .flat_map(|i| w.around(i).filter(|&t| !w.is_wall(t)).map(|t| surface.faces[t]))
            .collect();
        w.slide_faces.extend(slides);
        for &f in &w.slide_faces {
            let of_face: Vec<usize> = (0..tris.len()).filter(|&t| surface.faces[t] == f).collect();
            let c = of_face.iter().map(|&t| surface.normal(t)).sum::<Vector3>().normalize();
            let worst = of_face.iter().map(|&t| w.inward[t].dot(&-c).clamp(-1.0, 1.0).acos()).fold(0.0, f64::max);
            if !(worst <= opts.planar_angle) {
                return Err(LayerError::NotPlanar { face: f as usize + 1, angle_deg: worst.to_degrees() });
            }
            w.plane.insert(f, c);
        }
        // Wall neighbours.
        for t in (0..tris.len()).filter(|&t| is_wall(t)) {
            let tri = tris[t];
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                w.neighbours[a as usize].push(b);
                w.neighbours[b as usize].push(a);
            }
        }
        for nb in &mut w.neighbours {
            nb.sort_unstable();
            nb.dedup();
        }
        Ok(w)
    }

    fn is_wall(&self, t: usize) -> bool {
        self.spec.walls.get(self.surface.faces[t] as usize).copied().unwrap_or(false)
    }

    /// The triangles at node i.
    fn around(&self, i: usize) -> impl Iterator<Item = usize> + '_ {
        self.list[self.start[i]..self.start[i + 1]].iter().map(|&t| t as usize)
    }

    /// The angle of triangle t at node i.
    fn angle_at(&self, t: usize, i: usize) -> f64 {
        let (pts, tri) = (&self.surface.points, self.surface.triangles[t]);
        let k = tri.iter().position(|&v| v as usize == i).unwrap_or(0);
        let a = pts[tri[k] as usize];
        let (b, c) = (pts[tri[(k + 1) % 3] as usize], pts[tri[(k + 2) % 3] as usize]);
        (b - a).angle(&(c - a))
    }

    /// The least dot product of d with node i's wall normals.
    fn visibility(&self, i: usize, d: &Vector3) -> f64 {
        self.around(i).filter(|&t| self.is_wall(t)).map(|t| self.inward[t].dot(d)).fold(1.0, f64::min)
    }

    /// d held to node i's slide planes (projected on one, along the line of two), unit.
    fn constrain(&self, i: usize, d: Vector3) -> Vector3 {
        let mut planes: Vec<Vector3> = Vec::new();
        for t in self.around(i).filter(|&t| !self.is_wall(t)) {
            let c = self.plane[&self.surface.faces[t]];
            if !planes.iter().any(|q| q.cross(&c).norm() < 1e-9) {
                planes.push(c);
            }
        }
        let mut d = d;
        match planes.len() {
            0 => {}
            1 => d -= planes[0] * planes[0].dot(&d),
            _ => {
                let line = planes[0].cross(&planes[1]);
                d = line * line.dot(&d).signum();
            }
        }
        d.try_normalize(1e-300).unwrap_or_else(Vector3::zeros)
    }

    /// Marching directions: the angle-weighted mean of the wall normals, pulled towards the most
    /// normal direction, then smoothed over the wall neighbours where that costs no visibility.
    fn directions(&self) -> Vec<Vector3> {
        let n = self.surface.points.len();
        let mut direction: Vec<Vector3> = (0..n).into_par_iter().map(|i| self.most_normal(i)).collect();
        for _ in 0..5 {
            let next: Vec<Vector3> = (0..n)
                .into_par_iter()
                .map(|i| {
                    let d = direction[i];
                    if !self.wall_node[i] || self.neighbours[i].is_empty() {
                        return d;
                    }
                    let mean: Vector3 = self.neighbours[i].iter().map(|&j| direction[j as usize]).sum();
                    let e = self.constrain(i, d + mean / self.neighbours[i].len() as f64);
                    if self.visibility(i, &e) >= self.visibility(i, &d).min(0.5) {
                        e
                    } else {
                        d
                    }
                })
                .collect();
            direction = next;
        }
        direction
    }

    /// Node i's direction before smoothing (zero off the walls).
    fn most_normal(&self, i: usize) -> Vector3 {
        if !self.wall_node[i] {
            return Vector3::zeros();
        }
        let walls = || self.around(i).filter(|&t| self.is_wall(t));
        let mut d = Vector3::zeros();
        for t in walls() {
            d += self.inward[t] * self.angle_at(t, i);
        }
        let mut d = d.try_normalize(1e-300).unwrap_or(self.inward[walls().next().unwrap_or(0)]);
        // Most normal: weight each normal by how badly the current direction sees it.
        for _ in 0..20 {
            let mut e = Vector3::zeros();
            for t in walls() {
                let c = self.inward[t].dot(&d).max(0.05);
                e += self.inward[t] * (self.angle_at(t, i) / (c * c));
            }
            match e.try_normalize(1e-300) {
                Some(e) if self.visibility(i, &e) >= self.visibility(i, &d) => d = e,
                _ => break,
            }
        }
        self.constrain(i, d)
    }

    /// Each wall node's own thickness and why it stops there (none off the walls).
    fn own_stops(&self, field: &SizingField, direction: &[Vector3]) -> Vec<Option<(f64, Stop)>> {
        (0..self.surface.points.len())
            .into_par_iter()
            .map(|i| self.wall_node[i].then(|| self.own_stop(i, field, direction)))
            .collect()
    }

    /// Wall node i's own stop: the layer count limit, the spacing or the top edges' growth.
    fn own_stop(&self, i: usize, field: &SizingField, direction: &[Vector3]) -> (f64, Stop) {
        let (spec, pts) = (self.spec, &self.surface.points);
        let d = direction[i];
        if d == Vector3::zeros() || self.visibility(i, &d) < self.opts.min_visibility {
            return (0.0, Stop::Invisible);
        }
        let x = pts[i];
        // Lateral: the top edges at level k, against the same edges on the wall (ratio in
        // [1/lateral, lateral]); the shortest bounds the next layer's height (aspect ≈ 1).
        let lateral = |k: usize| -> Option<f64> {
            let z = spec.level(k);
            let mut shortest = f64::INFINITY;
            for &j in &self.neighbours[i] {
                let j = j as usize;
                let wall = (x - pts[j]).norm();
                let top = (x + d * z - pts[j] - direction[j] * z).norm();
                if !(top <= self.opts.lateral * wall && top * self.opts.lateral >= wall) {
                    return None;
                }
                shortest = shortest.min(top);
            }
            Some(shortest)
        };
        // Spacing: layer k + 1 fits while δₖ₊₁ ≤ s(base of layer k + 1) and δₖ₊₁ ≤ the shortest
        // top edge of layer k; the top may not stretch beyond `lateral`. The spacing grows away
        // from the wall, so a spacing queried lower down is a lower bound: the field is queried
        // again only when δₖ₊₁ passes it.
        let spacing = |k: usize| 1.0 / field.size(&(x + d * spec.level(k))).length(&d);
        let mut s = spacing(0);
        for k in 0..spec.max_layers {
            let Some(edge) = lateral(k + 1) else { return (spec.level(k), Stop::Stretching) };
            let h = spec.height(k + 1);
            if h > s {
                s = spacing(k);
            }
            if h > s.min(edge) {
                return (spec.level(k), Stop::Spacing);
            }
        }
        (spec.level(spec.max_layers), Stop::Full)
    }

    /// The thicknesses held to [`LayerOptions::proximity`] × the distance along n to the nearest other surface
    /// triangle (0 off the walls and where the node has no layers).
    fn proximity(&self, direction: &[Vector3], own: &[Option<(f64, Stop)>]) -> Vec<f64> {
        let (surface, tris) = (self.surface, &self.surface.triangles);
        let tree = RTree::bulk_load(
            (0..tris.len())
                .map(|t| {
                    let q = tris[t].map(|v| p(&surface.points[v as usize]));
                    let lo = [0, 1, 2].map(|k| q[0][k].min(q[1][k]).min(q[2][k]));
                    let hi = [0, 1, 2].map(|k| q[0][k].max(q[1][k]).max(q[2][k]));
                    GeomWithData::new(Rectangle::from_corners(lo, hi), t as u32)
                })
                .collect::<Vec<_>>(),
        );
        (0..surface.points.len())
            .into_par_iter()
            .map(|i| {
                let Some((t_own, why)) = own[i] else { return 0.0 };
                if t_own <= 0.0 || why == Stop::Invisible {
                    return t_own;
                }
                let (x, d) = (surface.points[i], direction[i]);
                let y = x + d * (t_own / self.opts.proximity);
                let env = AABB::from_corners(p(&x.inf(&y)), p(&x.sup(&y)));
                let mut nearest = f64::INFINITY;
                for g in tree.locate_in_envelope_intersecting(&env) {
                    let t = g.data as usize;
                    let tri = tris[t];
                    let own_slide = !self.is_wall(t)
                        && self.plane.contains_key(&surface.faces[t])
                        && self.around(i).any(|s| surface.faces[s] == surface.faces[t]);
                    if tri.contains(&(i as u32)) || own_slide {
                        continue;
                    }
                    if let Some(s) = ray_triangle(&x, &d, &tri.map(|v| surface.points[v as usize])) {
                        nearest = nearest.min(s);
                    }
                }
                t_own.min(self.opts.proximity * nearest)
            })
            .collect()
    }

    /// The layer counts: from the graded thicknesses, a node of an invalid cell (or of a top
    /// that crosses the surface or another top) stopped lower and the stops graded again, until
    /// every cell is valid ([`LayerOptions::max_rounds`] at most).
    fn settle(
        &self,
        direction: &[Vector3],
        mut thickness: Vec<f64>,
        stats: &mut LayerStats,
    ) -> Result<Vec<usize>, LayerError> {
        let (surface, spec) = (self.surface, self.spec);
        let n = surface.points.len();
        let counts = |thickness: &[f64]| -> Vec<usize> {
            (0..n).map(|i| if self.wall_node[i] { spec.count_within(thickness[i]) } else { 0 }).collect()
        };
        let mut count = counts(&thickness);
        let mut lowered: BTreeSet<usize> = BTreeSet::new();
        let mut rounds = 0;
        loop {
            let bad = self.invalid_cells(direction, &count);
            let is_wall = |t: usize| self.is_wall(t);
            let crossing = if bad.is_empty() {
                top_crossings(surface, &count, direction, spec, &self.plane, &is_wall)
            } else {
                Vec::new()
            };
            if bad.is_empty() && crossing.is_empty() {
                break;
            }
            rounds += 1;
            if rounds > self.opts.max_rounds {
                let i = bad.first().map(|b| b.0).or(crossing.first().copied()).unwrap_or(0);
                let x = surface.points[i];
                return Err(LayerError::Unsettled {
                    rounds,
                    cells: bad.len() + crossing.len(),
                    x: x.x,
                    y: x.y,
                    z: x.z,
                });
            }
            for &(i, k) in &bad {
                thickness[i] = thickness[i].min(spec.level(k - 1));
                lowered.insert(i);
            }
            for &i in &crossing {
                thickness[i] = thickness[i].min(spec.level(count[i] / 2));
                lowered.insert(i);
            }
            grade(surface, &self.neighbours, &mut thickness, self.opts.slope);
            count = counts(&thickness);
        }
        stats.by_validity = lowered.len();
        stats.rounds = rounds;
        let walls: Vec<usize> = (0..n).filter(|&i| self.wall_node[i]).map(|i| count[i]).collect();
        stats.counts = (walls.iter().copied().min().unwrap_or(0), walls.iter().copied().max().unwrap_or(0));
        Ok(count)
    }

    /// The cells that are not valid at these counts, as (node, level it must stay below) for
    /// each moving node of the lowest invalid cell over each wall triangle.
    fn invalid_cells(&self, direction: &[Vector3], count: &[usize]) -> Vec<(usize, usize)> {
        let (surface, spec) = (self.surface, self.spec);
        let at = |i: usize, k: usize| surface.points[i] + direction[i] * spec.level(k.min(count[i]));
        let wall_tris: Vec<usize> = (0..surface.triangles.len()).filter(|&t| self.is_wall(t)).collect();
        wall_tris
            .par_iter()
            .flat_map_iter(|&t| {
                let [a, b, c] = surface.triangles[t];
                let base = [a as usize, c as usize, b as usize];
                let top = base.iter().map(|&i| count[i]).max().unwrap_or(0);
                let mut bad = Vec::new();
                for k in 1..=top {
                    let lo = base.map(|i| p(&at(i, k - 1)));
                    let hi = base.map(|i| p(&at(i, k)));
                    let moving = base.map(|i| count[i] >= k);
                    if !cell_valid(&lo, &hi, moving) {
                        bad.extend(base.iter().zip(moving).filter(|m| m.1).map(|(&i, _)| (i, k)));
                        break;
                    }
                }
                bad
            })
            .collect()
    }

    /// The layers at these counts: the nodes column by column, the cells, the inviscid front's
    /// faces, the sides on slide faces and the moved nodes of each slide face.
    fn assemble(&self, direction: Vec<Vector3>, count: Vec<usize>, stats: LayerStats) -> Layers {
        let (surface, spec, tris) = (self.surface, self.spec, &self.surface.triangles);
        let n = surface.points.len();
        let mut points = surface.points.clone();
        let mut column: Vec<Vec<u32>> = vec![Vec::new(); n];
        for i in 0..n {
            for k in 1..=count[i] {
                column[i].push(points.len() as u32);
                points.push(surface.points[i] + direction[i] * spec.level(k));
            }
        }
        let id = |i: usize, k: usize| if k.min(count[i]) == 0 { i as u32 } else { column[i][k.min(count[i]) - 1] };
        let mut layers = Layers { count: count.clone(), direction, stats, ..Layers::default() };
        let wall_tris: Vec<usize> = (0..tris.len()).filter(|&t| self.is_wall(t)).collect();
        for &t in &wall_tris {
            let [a, b, c] = tris[t];
            let base = [a as usize, c as usize, b as usize];
            let top = base.iter().map(|&i| count[i]).max().unwrap_or(0);
            for k in 1..=top {
                let moving = base.map(|i| count[i] >= k);
                match cell(base.map(|i| id(i, k - 1)), base.map(|i| id(i, k)), moving) {
                    Cell::Prism(c) => layers.prisms.push(c),
                    Cell::Pyramid(c) => layers.pyramids.push(c),
                    Cell::Tet(c) => layers.tets.push(c),
                }
            }
        }
        // The inviscid front's faces.
        layers.top = tris
            .iter()
            .enumerate()
            .map(|(t, &tri)| if self.is_wall(t) { tri.map(|v| id(v as usize, usize::MAX)) } else { tri })
            .collect();
        layers.sides = self.sides(&wall_tris, &count, &id);
        for &f in &self.slide_faces {
            let mut moved: BTreeSet<(u32, u32)> = BTreeSet::new();
            for t in (0..tris.len()).filter(|&t| surface.faces[t] == f) {
                for &v in tris[t].iter().filter(|&&v| count[v as usize] > 0) {
                    moved.insert((v, id(v as usize, usize::MAX)));
                }
            }
            if !moved.is_empty() {
                layers.slides.push((f, moved.into_iter().collect()));
            }
        }
        layers.column = column;
        layers.points = points;
        if spec.elements == Elements::Tet {
            let mut tets = std::mem::take(&mut layers.tets);
            tets.extend(std::mem::take(&mut layers.prisms).into_iter().flat_map(split_prism));
            tets.extend(std::mem::take(&mut layers.pyramids).into_iter().flat_map(split_pyramid));
            layers.tets = tets;
        }
        layers
    }

    /// The sides of the layer columns that lie in slide faces (over each wall edge shared with a
    /// non-wall triangle), turned out of the domain; `id(i, k)` is node i's level-k node.
    fn sides(&self, wall_tris: &[usize], count: &[usize], id: &dyn Fn(usize, usize) -> u32) -> Vec<Side> {
        let (surface, tris) = (self.surface, &self.surface.triangles);
        let mut edge_owner: BTreeMap<(u32, u32), usize> = BTreeMap::new();
        for (t, tri) in tris.iter().enumerate() {
            for k in 0..3 {
                edge_owner.insert((tri[k], tri[(k + 1) % 3]), t);
            }
        }
        let mut sides = Vec::new();
        for &t in wall_tris {
            let tri = tris[t];
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                let Some(&s) = edge_owner.get(&(b, a)) else { continue };
                if self.is_wall(s) {
                    continue;
                }
                // The wall triangle turns a→b out of the domain; its layer column's side over ab
                // lies in the slide face: turned out of the domain it runs a, b, b′, a′ reversed.
                let (ia, ib) = (a as usize, b as usize);
                for lv in 1..=count[ia].max(count[ib]) {
                    let (a0, b0, a1, b1) = (id(ia, lv - 1), id(ib, lv - 1), id(ia, lv), id(ib, lv));
                    let nodes = if a1 == a0 {
                        SideNodes::Triangle([a0, b1, b0])
                    } else if b1 == b0 {
                        SideNodes::Triangle([a0, a1, b0])
                    } else {
                        SideNodes::Quad([a0, a1, b1, b0])
                    };
                    sides.push(Side { nodes, face: surface.faces[s], tag: surface.tag_of[s] });
                }
            }
        }
        sides
    }
}

/// Thickness grading: Tᵢ ≤ Tⱼ + slope·|xᵢ − xⱼ| over wall neighbours (a shortest-path sweep from
/// the thinnest nodes up, so the result is the largest graded field under the stops).
fn grade(surface: &SurfaceMesh, neighbours: &[Vec<u32>], thickness: &mut [f64], slope: f64) {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    let mut heap: BinaryHeap<Reverse<(u64, u32)>> = BinaryHeap::new();
    for (i, nb) in neighbours.iter().enumerate() {
        if !nb.is_empty() {
            heap.push(Reverse((thickness[i].to_bits(), i as u32)));
        }
    }
    while let Some(Reverse((bits, i))) = heap.pop() {
        let t = f64::from_bits(bits);
        if t > thickness[i as usize] {
            continue;
        }
        for &j in &neighbours[i as usize] {
            let limit = t + slope * (surface.points[i as usize] - surface.points[j as usize]).norm();
            if limit < thickness[j as usize] {
                thickness[j as usize] = limit;
                heap.push(Reverse((limit.to_bits(), j)));
            }
        }
    }
}

/// The distance s > 0 along unit d from x to triangle q, if the ray meets it (Möller & Trumbore
/// 1997; a distance for the proximity stop, not a topological decision).
fn ray_triangle(x: &Point3, d: &Vector3, q: &[Point3; 3]) -> Option<f64> {
    let (e1, e2) = (q[1] - q[0], q[2] - q[0]);
    let h = d.cross(&e2);
    let det = e1.dot(&h);
    if det.abs() <= 1e-12 * e1.norm() * e2.norm() {
        return None;
    }
    let s = x - q[0];
    let u = s.dot(&h) / det;
    if !(-1e-9..=1.0 + 1e-9).contains(&u) {
        return None;
    }
    let qv = s.cross(&e1);
    let v = d.dot(&qv) / det;
    if v < -1e-9 || u + v > 1.0 + 1e-9 {
        return None;
    }
    let t = e2.dot(&qv) / det;
    (t > 0.0).then_some(t)
}

/// A layer cell between two levels of a wall triangle's base (p₀, p₁, p₂), turned towards the
/// layers, and its upper level (q₀, q₁, q₂); `moving[m]`: node m goes up (else qₘ = pₘ).
enum Cell {
    Prism([u32; 6]),
    Pyramid([u32; 5]),
    Tet([u32; 4]),
}

fn cell(lo: [u32; 3], hi: [u32; 3], moving: [bool; 3]) -> Cell {
    let up = moving.iter().filter(|&&m| m).count();
    // Rotate so the odd node out comes where the formulas want it.
    let r = match up {
        2 => (0..3).find(|&m| !moving[m]).map(|m| (m + 1) % 3).unwrap_or(0),
        1 => (0..3).find(|&m| moving[m]).unwrap_or(0),
        _ => 0,
    };
    let (p, q) = ([lo[r], lo[(r + 1) % 3], lo[(r + 2) % 3]], [hi[r], hi[(r + 1) % 3], hi[(r + 2) % 3]]);
    match up {
        3 => Cell::Prism([p[0], p[1], p[2], q[0], q[1], q[2]]),
        // p₂ stopped: base quad p₀ q₀ q₁ p₁ turned towards the apex p₂.
        2 => Cell::Pyramid([p[0], q[0], q[1], p[1], p[2]]),
        _ => Cell::Tet([p[0], p[1], p[2], q[0]]),
    }
}

/// Every tetrahedron of every decomposition of the cell is positive (exact signs).
fn cell_valid(lo: &[P; 3], hi: &[P; 3], moving: [bool; 3]) -> bool {
    let ids = [0u32, 1, 2];
    let pts = |v: u32| if v < 3 { &lo[v as usize] } else { &hi[v as usize - 3] };
    let positive = |t: &[u32; 4]| orient_sign(pts(t[0]), pts(t[1]), pts(t[2]), pts(t[3])) > 0;
    match cell(ids, ids.map(|v| v + 3), moving) {
        Cell::Prism(c) => prism_decompositions(c).iter().all(positive),
        Cell::Pyramid(c) => pyramid_decompositions(c).iter().all(positive),
        Cell::Tet(t) => positive(&t),
    }
}

/// Wall nodes whose top crosses the rest of the surface or another top.
fn top_crossings(
    surface: &SurfaceMesh,
    count: &[usize],
    direction: &[Vector3],
    spec: &LayerSpec,
    plane: &BTreeMap<u32, Vector3>,
    is_wall: &dyn Fn(usize) -> bool,
) -> Vec<usize> {
    // One surface: the walls, the tops that moved, and the faces the layers do not slide along.
    let n = surface.points.len();
    let mut points = surface.points.clone();
    let mut top = vec![u32::MAX; n];
    for i in 0..n {
        if count[i] > 0 {
            top[i] = points.len() as u32;
            points.push(surface.points[i] + direction[i] * spec.level(count[i]));
        }
    }
    let mut check = SurfaceMesh { points, ..SurfaceMesh::default() };
    let mut owner: Vec<Option<[u32; 3]>> = Vec::new();
    for (t, tri) in surface.triangles.iter().enumerate() {
        if is_wall(t) {
            check.triangles.push(*tri);
            owner.push(None);
            if tri.iter().any(|&v| count[v as usize] > 0) {
                check.triangles.push(tri.map(|v| if top[v as usize] == u32::MAX { v } else { top[v as usize] }));
                owner.push(Some(*tri));
            }
        } else if !plane.contains_key(&surface.faces[t]) {
            check.triangles.push(*tri);
            owner.push(None);
        }
    }
    let mut out: BTreeSet<usize> = BTreeSet::new();
    for (a, b) in mesh::intersect::self_intersections(&check, 10_000) {
        for o in [owner[a], owner[b]].into_iter().flatten() {
            for v in o {
                if count[v as usize] > 0 {
                    out.insert(v as usize);
                }
            }
        }
    }
    out.into_iter().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_prism() -> [P; 6] {
        [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.0, 1.0, 1.0]]
    }

    fn volume(t: &[u32; 4], x: &[P]) -> f64 {
        crate::predicates::orient(&x[t[0] as usize], &x[t[1] as usize], &x[t[2] as usize], &x[t[3] as usize]) / 6.0
    }

    #[test]
    fn every_decomposition_of_a_right_prism_is_positive_and_fills_it() {
        let x = unit_prism();
        let all = prism_decompositions([0, 1, 2, 3, 4, 5]);
        assert_eq!(all.len(), 36);
        for d in all.chunks(3) {
            let v: f64 = d.iter().map(|t| volume(t, &x)).sum();
            assert!(d.iter().all(|t| volume(t, &x) > 0.0));
            // The prism's volume: half the unit square times height 1.
            assert!((v - 0.5).abs() < 1e-15, "{v}");
        }
    }

    #[test]
    fn split_prism_uses_the_smallest_node_on_each_quad() {
        // Renumber the unit prism so the smallest node sits anywhere; every split fills it.
        for perm in [[5, 0, 3, 1, 4, 2], [2, 4, 1, 3, 0, 5], [0, 1, 2, 3, 4, 5]] {
            let x0 = unit_prism();
            let mut x = [[0.0; 3]; 6];
            for (k, &v) in perm.iter().enumerate() {
                x[v] = x0[k];
            }
            let c = perm.map(|v| v as u32);
            let tets = split_prism(c);
            let v: f64 = tets.iter().map(|t| volume(t, &x)).sum();
            assert!(tets.iter().all(|t| volume(t, &x) > 0.0));
            assert!((v - 0.5).abs() < 1e-15);
            // Each quad's diagonal is through its smallest node: the diagonal's edge appears.
            let [p0, p1, p2, q0, q1, q2] = c;
            for quad in [[p0, p1, q1, q0], [p1, p2, q2, q1], [p2, p0, q0, q2]] {
                let m = (0..4).min_by_key(|&k| quad[k]).unwrap();
                let (a, b) = (quad[m], quad[(m + 2) % 4]);
                assert!(tets.iter().any(|t| t.contains(&a) && t.contains(&b)), "{quad:?}");
            }
        }
    }

    #[test]
    fn collapsed_cells_are_positive() {
        let x = unit_prism();
        let lo = [x[0], x[1], x[2]];
        for moving in
            [[true, true, false], [false, true, true], [true, false, true], [true, false, false], [false, false, true]]
        {
            let hi = [0, 1, 2].map(|m| if moving[m] { x[m + 3] } else { x[m] });
            assert!(cell_valid(&lo, &hi, moving), "{moving:?}");
        }
        // An upper level below the base is invalid.
        let hi = [[0.0, 0.0, -1.0], [1.0, 0.0, 1.0], [0.0, 1.0, 1.0]];
        assert!(!cell_valid(&lo, &hi, [true; 3]));
    }

    #[test]
    fn the_growth_law_sums() {
        let s =
            LayerSpec { walls: vec![true], first_height: 1e-5, growth: 1.2, max_layers: 30, elements: Elements::Prism };
        // z₃ = δ₁(1 + g + g²) by hand.
        assert!((s.level(3) - 1e-5 * (1.0 + 1.2 + 1.44)).abs() < 1e-18);
        assert!((s.height(3) - 1.44e-5).abs() < 1e-18);
        assert_eq!(s.count_within(s.level(7)), 7);
        assert_eq!(s.count_within(s.level(7) * 0.999), 6);
        assert_eq!(s.count_within(1.0), 30);
    }
}
