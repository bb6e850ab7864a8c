//! The Delaunay bulk: the tetrahedra away from the boundary, made by Delaunay refinement under
//! the sizing field, so that the advancing front only fills the gap between the boundary and
//! the bulk (as Netgen and AFLR keep the front for the layers near the walls and closure).
//!
//! 1. The boundary's nodes are tetrahedralised ([`Delaunay`], in Morton order), each moved by
//!    [`JITTER`] of its spacing in a direction drawn from its number. A surface grid's nodes
//!    are as cospherical as it gets (a sphere's all lie on one sphere, a plane's grid has
//!    cocircular quads), and every such tie sends the insphere predicate to exact arithmetic:
//!    the bench's 10 758 boundary nodes took 0.87 s unmoved, 0.06 s moved. The boundary
//!    nodes are only scaffolding — no tetrahedron of the bulk holds one, and the distances and
//!    the inside test below use the true faces — so where they sit to a thousandth of the
//!    spacing changes nothing that is promised.
//! 2. Refinement: a tetrahedron whose circumradius R exceeds [`ALPHA`] h̄ (h̄ the mean spacing
//!    at its nodes) gets its circumcentre c inserted — when c lies inside the domain at least
//!    [`GAP`] h̄ from the boundary. Each new node is then at least R > αh̄ from every other (its
//!    sphere was empty) and, when refinement stops, every tetrahedron of interior nodes has
//!    R ≤ αh̄, so its edges are at most 2αh̄: the spacing is held between αh and 2αh.
//! 3. The bulk: the tetrahedra of interior nodes with R ≤ αh̄ whose longest edge is shorter
//!    than every node's distance to the boundary (the tetrahedron is inside the balls round its
//!    nodes that the boundary does not reach, so it meets no boundary face), less those at
//!    which its boundary would not be a manifold (an edge of more than two faces, a node whose
//!    faces make more than one fan) — the front needs a closed surface to advance from.
//!
//! "Inside the domain" is decided without tolerance: c is in the region of a node v when
//! |c − v| is less than v's distance to the boundary (or c's own), as the segment between them
//! then meets no boundary face; a candidate no interior node vouches for this way (the first
//! ones, among the boundary's nodes) is tested by the parity of the boundary faces a ray from it
//! crosses, each crossing decided on exact signs and the ray turned when it grazes an edge.
//!
//! Isotropic fields only: the refinement measures circumradii in space, not in a metric.

use std::collections::{HashMap, VecDeque};

use rstar::{RTree, RTreeObject, AABB};
use sizing::SizingField;

use crate::delaunay::{circumcentre, Delaunay, FACES};
use crate::predicates::{orient_sign, P};
use crate::tetmesh::Tet;
use crate::vector::{dist, point_triangle_distance};

/// A tetrahedron whose circumradius exceeds `ALPHA` times the mean spacing at its nodes is
/// refined. Edges end between α and 2α of the spacing; 0.62 gives the front's density (about
/// as many tetrahedra as the front makes for the same field, docs/volume.md).
pub const ALPHA: f64 = 0.76;

/// New nodes keep at least `GAP` spacings from the boundary: the front's room between the
/// boundary and the bulk.
pub const GAP: f64 = 1.5;

/// The boundary's nodes enter the scaffolding triangulation moved by up to this fraction of
/// their spacing (in each coordinate), to break the ties of cospherical surface nodes.
pub const JITTER: f64 = 1e-3;

/// Distances to the boundary are measured out to `REACH` spacings (a lower bound beyond).
const REACH: f64 = 3.0;

/// A ball free of the boundary is trusted to hold a point only this far inside its radius
/// (relative): far above the rounding of the distances compared (a few ulps).
const MARGIN: f64 = 1.0 + 1e-9;

/// What the bulk is: its nodes (those on its boundary first), its tetrahedra (positive) and
/// its boundary faces, turned into it.
#[derive(Clone, Debug, Default)]
pub struct Bulk {
    /// The nodes of the bulk's tetrahedra, the `interface` ones first.
    pub points: Vec<P>,
    /// Number of nodes on the bulk's boundary (the first of `points`).
    pub interface: usize,
    /// The tetrahedra, on `points`.
    pub tets: Vec<[u32; 4]>,
    /// Each tetrahedron's neighbours in `tets` across the faces opposite its nodes (none
    /// outside the bulk).
    pub neighbours: Vec<[Option<u32>; 4]>,
    /// The bulk's boundary faces, on `points`, turned into the bulk.
    pub faces: Vec<[u32; 3]>,
    /// Nodes inserted by the refinement (some end outside the bulk, in the front's gap).
    pub inserted: usize,
    /// Tetrahedra dropped so that the bulk's boundary is a manifold.
    pub peeled: usize,
}

/// A boundary face in the index.
struct Face {
    p: [P; 3],
    envelope: AABB<[f64; 3]>,
}

impl Face {
    fn new(p: [P; 3]) -> Face {
        let lo = [0, 1, 2].map(|k| p[0][k].min(p[1][k]).min(p[2][k]));
        let hi = [0, 1, 2].map(|k| p[0][k].max(p[1][k]).max(p[2][k]));
        Face { p, envelope: AABB::from_corners(lo, hi) }
    }
}

impl RTreeObject for Face {
    type Envelope = AABB<[f64; 3]>;
    fn envelope(&self) -> Self::Envelope {
        self.envelope
    }
}

/// The boundary: distances to it and the parity of a ray's crossings.
struct Boundary {
    tree: RTree<Face>,
    lo: P,
    hi: P,
}

impl Boundary {
    /// The distance from x to the boundary where it is less than `s`, else `s`: the faces
    /// whose boxes reach the cube of half-side s round x, measured (a small query where a
    /// nearest-face search would scan wide: the field's growth keeps every node within a few
    /// spacings of some boundary).
    fn distance_within(&self, x: &P, s: f64) -> f64 {
        let lo = [x[0] - s, x[1] - s, x[2] - s];
        let hi = [x[0] + s, x[1] + s, x[2] + s];
        // A face whose box is no nearer than the best so far cannot be nearer itself: its
        // triangle is not measured (the same minimum).
        let mut best = s;
        for f in self.tree.locate_in_envelope_intersecting(&AABB::from_corners(lo, hi)) {
            let (l, u) = (f.envelope.lower(), f.envelope.upper());
            let gap2: f64 = (0..3).map(|k| (l[k] - x[k]).max(x[k] - u[k]).max(0.0).powi(2)).sum();
            if gap2 < best * best {
                best = best.min(point_triangle_distance(x, &f.p[0], &f.p[1], &f.p[2]));
            }
        }
        best
    }

    /// x (off the boundary) lies inside the region: a ray from it leaves the region once more
    /// than it enters (winding number 1, the faces being turned out of the region — the side
    /// the front fills, also where shells nest). The ray is turned until it crosses every face
    /// it meets cleanly.
    fn encloses(&self, x: &P) -> Option<bool> {
        let reach = 2.0 * dist(&self.lo, &self.hi) + 1.0;
        for turn in 0..8 {
            let (s, t) = (0.0137 * turn as f64, -0.0291 * turn as f64);
            let far = [self.hi[0] + reach, x[1] + s * reach, x[2] + t * reach];
            let lo = [x[0].min(far[0]), x[1].min(far[1]), x[2].min(far[2])];
            let hi = [x[0].max(far[0]), x[1].max(far[1]), x[2].max(far[2])];
            let winding: Option<i64> = self
                .tree
                .locate_in_envelope_intersecting(&AABB::from_corners(lo, hi))
                .map(|f| crossing(x, &far, &f.p))
                .sum();
            if let Some(w) = winding {
                return Some(w == 1);
            }
        }
        None
    }
}

/// Segment xy crosses triangle abc at one interior point, from its negative side to its
/// positive side (+1: out of the region, the faces being turned out of it) or back (−1), misses
/// it (0), or grazes its edges or nodes (`None`) — exact. Neither end lies on the triangle (x
/// is off the boundary, y beyond its box).
fn crossing(x: &P, y: &P, [a, b, c]: &[P; 3]) -> Option<i64> {
    let (sx, sy) = (orient_sign(a, b, c, x), orient_sign(a, b, c, y));
    if sx == 0 && sy == 0 {
        // In the triangle's plane: it may run through it.
        return None;
    }
    if sx == 0 || sy == 0 || sx == sy {
        // An end on the plane but off the triangle: the segment touches the plane only there.
        return Some(0);
    }
    let s = [orient_sign(x, y, a, b), orient_sign(x, y, b, c), orient_sign(x, y, c, a)];
    if s.iter().all(|&v| v > 0) || s.iter().all(|&v| v < 0) {
        Some(if sx < 0 { 1 } else { -1 })
    } else if s.iter().any(|&v| v > 0) && s.iter().any(|&v| v < 0) {
        Some(0)
    } else {
        None
    }
}

/// Node kinds of the refinement.
const SUPER: u8 = 0;
const ON_BOUNDARY: u8 = 1;
const INTERIOR: u8 = 2;

/// The bulk of the region that `faces` (on `points`, turned out of the region) bound, refined
/// to the field's spacing; `Err(max_tetrahedra)` once the tetrahedralisation would hold more.
/// `progress(tetrahedra)` is called now and then.
pub fn build(
    points: &[P],
    faces: &[[u32; 3]],
    field: &SizingField,
    max_tetrahedra: usize,
    progress: &dyn Fn(usize),
) -> Result<Bulk, usize> {
    let spacing_at = |x: &P| field.spacing(&geometry::Point3::new(x[0], x[1], x[2]));
    let mut used = vec![false; points.len()];
    faces.iter().flatten().for_each(|&v| used[v as usize] = true);
    let nodes: Vec<usize> = (0..points.len()).filter(|&v| used[v]).collect();
    if nodes.is_empty() {
        return Ok(Bulk::default());
    }
    let mut lo = points[nodes[0]];
    let mut hi = lo;
    for &v in &nodes {
        for k in 0..3 {
            lo[k] = lo[k].min(points[v][k]);
            hi[k] = hi[k].max(points[v][k]);
        }
    }
    let boundary = Boundary {
        tree: RTree::bulk_load(faces.iter().map(|f| Face::new(f.map(|v| points[v as usize]))).collect()),
        lo,
        hi,
    };
    // 1. The boundary's nodes, in Morton order (each walk then starts near its point).
    let morton = |x: &P| {
        let q = [0, 1, 2].map(|k| (((x[k] - lo[k]) / (hi[k] - lo[k]).max(1e-300)) * 1023.0) as u64);
        (0..10).fold(0u64, |m, b| {
            m | ((q[0] >> b & 1) << (3 * b)) | ((q[1] >> b & 1) << (3 * b + 1)) | ((q[2] >> b & 1) << (3 * b + 2))
        })
    };
    let mut order = nodes.clone();
    order.sort_by_key(|&v| (morton(&points[v]), v));
    // The boundary nodes' spacings at once, in parallel (a closest point on a NURBS face each,
    // for a surface source): the same values in the same order whatever the threads.
    let boundary_h: Vec<f64> = {
        use rayon::prelude::*;
        order.par_iter().map(|&v| spacing_at(&points[v])).collect()
    };
    let mut dt = Delaunay::new(lo, hi);
    let mut kind = vec![SUPER; 4];
    let mut h = vec![f64::INFINITY; 4];
    let mut d = vec![0.0; 4];
    for (&v, &hv) in order.iter().zip(&boundary_h) {
        if dt.insert(jittered(&points[v], v as u64, JITTER * hv)).is_some() {
            kind.push(ON_BOUNDARY);
            h.push(hv);
            d.push(0.0);
        }
    }
    // 2. Refinement by circumcentres, first in, first out.
    let mut queue: VecDeque<(Tet, u32)> = dt.live().map(|t| (t, dt.generation(t))).collect();
    let mut inserted = 0usize;
    while let Some((t, gen)) = queue.pop_front() {
        if dt.generation(t) != gen {
            continue;
        }
        let Some(v) = dt.tet(t) else { continue };
        if v.iter().any(|&x| kind[x as usize] == SUPER) {
            continue;
        }
        let q = v.map(|x| dt.points()[x as usize]);
        let Some((c, r)) = circumcentre(&q[0], &q[1], &q[2], &q[3]) else { continue };
        let hbar = v.iter().map(|&x| h[x as usize]).sum::<f64>() / 4.0;
        if r <= ALPHA * hbar {
            continue;
        }
        // Far enough from the boundary: at least GAP h̄ — by the bound d(c) ≥ d(v) − |c − v|
        // from the nodes' distances (themselves bounds) where it settles it, else by the index.
        let reach = v.iter().map(|&x| d[x as usize]).fold(0.0, f64::max);
        let dc = if reach - r >= GAP * hbar { reach - r } else { boundary.distance_within(&c, REACH * hbar) };
        if dc < GAP * hbar {
            continue;
        }
        // Inside: vouched for by an interior node whose boundary-free ball holds c or lies in
        // c's, else by the ray.
        let vouched =
            v.iter().any(|&x| kind[x as usize] == INTERIOR && (d[x as usize] > r * MARGIN || dc > r * MARGIN));
        if !vouched && boundary.encloses(&c) != Some(true) {
            continue;
        }
        if dt.insert_in(c, t).is_none() {
            continue;
        }
        inserted += 1;
        if dt.slots() > max_tetrahedra {
            return Err(max_tetrahedra);
        }
        if inserted.is_multiple_of(16_384) {
            progress(dt.live_count());
        }
        kind.push(INTERIOR);
        h.push(spacing_at(&c));
        d.push(dc);
        queue.extend(dt.created().iter().map(|&n| (n, dt.generation(n))));
    }
    // 3. The bulk's tetrahedra.
    let mut in_bulk = vec![false; dt.slots()];
    let mut exact = vec![false; dt.points().len()];
    for t in dt.live() {
        let v = dt.tet(t).expect("live");
        if v.iter().any(|&x| kind[x as usize] != INTERIOR) {
            continue;
        }
        let q = v.map(|x| dt.points()[x as usize]);
        let Some((_, r)) = circumcentre(&q[0], &q[1], &q[2], &q[3]) else { continue };
        let hbar = v.iter().map(|&x| h[x as usize]).sum::<f64>() / 4.0;
        let longest =
            (0..4).flat_map(|i| (i + 1..4).map(move |j| (i, j))).map(|(i, j)| dist(&q[i], &q[j])).fold(0.0, f64::max);
        if r > ALPHA * hbar {
            continue;
        }
        // The nodes' distances are lower bounds: measured where they do not settle it.
        for &x in &v {
            if d[x as usize] <= longest * MARGIN && !exact[x as usize] {
                d[x as usize] = boundary.distance_within(&dt.points()[x as usize], 2.0 * longest);
                exact[x as usize] = true;
            }
        }
        in_bulk[t.index()] = v.iter().all(|&x| longest * MARGIN < d[x as usize]);
    }
    // The live tetrahedra in slot order, their neighbours as indices among them.
    let live: Vec<Tet> = dt.live().collect();
    let mut index = vec![None; dt.slots()];
    for (k, t) in live.iter().enumerate() {
        index[t.index()] = Some(k as u32);
    }
    let tets: Vec<[u32; 4]> = live.iter().map(|&t| dt.mesh.nodes(t)).collect();
    let adj: Vec<[Option<u32>; 4]> =
        live.iter().map(|&t| dt.neighbours(t).map(|n| n.and_then(|n| index[n.index()]))).collect();
    let mut in_bulk: Vec<bool> = live.iter().map(|t| in_bulk[t.index()]).collect();
    let cells = Cells { points: dt.points(), tets: &tets, adj: &adj };
    let peeled = peel(&cells, &mut in_bulk);
    Ok(assemble(&cells, &in_bulk, inserted, peeled))
}

/// x moved by up to `size` along each axis, the offsets drawn from `seed` (SplitMix64): the
/// same point for the same seed, whatever the order or the threads.
fn jittered(x: &P, seed: u64, size: f64) -> P {
    let mut z = seed;
    [0, 1, 2].map(|k| {
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut r = z;
        r = (r ^ (r >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        r = (r ^ (r >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        r ^= r >> 31;
        // 53 bits to [-1, 1).
        let u = (r >> 11) as f64 / (1u64 << 52) as f64 - 1.0;
        x[k] + size * u
    })
}

/// Tetrahedra with their neighbours (`adj[t][i]` across the face opposite node i, none
/// outside): the Delaunay tetrahedralisation's, or a bulk's.
struct Cells<'a> {
    points: &'a [P],
    tets: &'a [[u32; 4]],
    adj: &'a [[Option<u32>; 4]],
}

/// The bulk of the kept tetrahedra: its nodes (those on its boundary first), tetrahedra,
/// neighbours and boundary faces, numbered on their own.
fn assemble(cells: &Cells, keep: &[bool], inserted: usize, peeled: usize) -> Bulk {
    let kept = |t: Option<u32>| t.is_some_and(|t| keep[t as usize]);
    let mut faces_out: Vec<[u32; 3]> = Vec::new();
    let mut index = vec![None; cells.tets.len()];
    let mut tets_out: Vec<[u32; 4]> = Vec::new();
    for t in 0..cells.tets.len() {
        if !keep[t] {
            continue;
        }
        index[t] = Some(tets_out.len() as u32);
        let v = cells.tets[t];
        tets_out.push(v);
        for (i, &n) in cells.adj[t].iter().enumerate() {
            if !kept(n) {
                faces_out.push(FACES[i].map(|j| v[j]));
            }
        }
    }
    let neighbours = (0..cells.tets.len())
        .filter(|&t| keep[t])
        .map(|t| cells.adj[t].map(|n| n.filter(|&n| keep[n as usize]).and_then(|n| index[n as usize])))
        .collect();
    let mut local = vec![u32::MAX; cells.points.len()];
    let mut out_points = Vec::new();
    for &v in faces_out.iter().flatten() {
        if local[v as usize] == u32::MAX {
            local[v as usize] = out_points.len() as u32;
            out_points.push(cells.points[v as usize]);
        }
    }
    let interface = out_points.len();
    for &v in tets_out.iter().flatten() {
        if local[v as usize] == u32::MAX {
            local[v as usize] = out_points.len() as u32;
            out_points.push(cells.points[v as usize]);
        }
    }
    Bulk {
        points: out_points,
        interface,
        tets: tets_out.iter().map(|t| t.map(|v| local[v as usize])).collect(),
        neighbours,
        faces: faces_out.iter().map(|f| f.map(|v| local[v as usize])).collect(),
        inserted,
        peeled,
    }
}

impl Bulk {
    /// The bulk less its tetrahedra with a node within `radius` of `centre` (peeled again to a
    /// manifold boundary): more room for the front where it could not close the gap.
    pub fn without_near(&self, centre: &P, radius: f64) -> Bulk {
        let mut keep: Vec<bool> =
            self.tets.iter().map(|t| t.iter().all(|&v| dist(&self.points[v as usize], centre) > radius)).collect();
        let cells = Cells { points: &self.points, tets: &self.tets, adj: &self.neighbours };
        let peeled = peel(&cells, &mut keep);
        assemble(&cells, &keep, self.inserted, self.peeled + peeled)
    }
}

/// Drop the bulk's tetrahedra at its boundary's non-manifold edges (more than two faces) and
/// nodes (faces in more than one fan), until there are none. Returns how many were dropped.
fn peel(cells: &Cells, in_bulk: &mut [bool]) -> usize {
    let mut dropped = 0;
    loop {
        // The boundary faces as (owner, nodes).
        let mut faces: Vec<(u32, [u32; 3])> = Vec::new();
        for t in 0..cells.tets.len() {
            if !in_bulk[t] {
                continue;
            }
            let v = cells.tets[t];
            for (i, &n) in cells.adj[t].iter().enumerate() {
                if n.is_none_or(|n| !in_bulk[n as usize]) {
                    faces.push((t as u32, FACES[i].map(|j| v[j])));
                }
            }
        }
        let key = |a: u32, b: u32| if a < b { (a, b) } else { (b, a) };
        let mut by_edge: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
        for (k, (_, f)) in faces.iter().enumerate() {
            for e in 0..3 {
                by_edge.entry(key(f[e], f[(e + 1) % 3])).or_default().push(k);
            }
        }
        let mut drop = vec![false; faces.len()];
        for ks in by_edge.values() {
            if ks.len() > 2 {
                ks.iter().for_each(|&k| drop[k] = true);
            }
        }
        // Fans: at each node, faces joined through the edges at it.
        let mut by_node: HashMap<u32, Vec<usize>> = HashMap::new();
        for (k, (_, f)) in faces.iter().enumerate() {
            f.iter().for_each(|&v| by_node.entry(v).or_default().push(k));
        }
        for (&v, ks) in &by_node {
            let mut parent: Vec<usize> = (0..ks.len()).collect();
            fn root(p: &mut [usize], mut i: usize) -> usize {
                while p[i] != i {
                    p[i] = p[p[i]];
                    i = p[i];
                }
                i
            }
            let mut seen: HashMap<u32, usize> = HashMap::new();
            for (a, &k) in ks.iter().enumerate() {
                for &w in &faces[k].1 {
                    if w == v {
                        continue;
                    }
                    if let Some(&b) = seen.get(&w) {
                        let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
                        parent[ra] = rb;
                    } else {
                        seen.insert(w, a);
                    }
                }
            }
            let fans = (0..ks.len()).filter(|&a| root(&mut parent, a) == a).count();
            if fans > 1 {
                ks.iter().for_each(|&k| drop[k] = true);
            }
        }
        let mut any = false;
        for (k, &(t, _)) in faces.iter().enumerate() {
            if drop[k] && in_bulk[t as usize] {
                in_bulk[t as usize] = false;
                dropped += 1;
                any = true;
            }
        }
        if !any {
            return dropped;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 12 triangles of the box [lo, hi], turned outward (`out`) or inward.
    fn box_faces(lo: P, hi: P, out: bool) -> Vec<[P; 3]> {
        use crate::vector::{cross, dot, sub};
        let corner = |i: usize| [0, 1, 2].map(|k| if i >> k & 1 == 1 { hi[k] } else { lo[k] });
        let centre = [0, 1, 2].map(|k| 0.5 * (lo[k] + hi[k]));
        // Each side as four corners in turn (bits: x, y, z), split along a diagonal.
        let sides = [[0, 2, 6, 4], [1, 3, 7, 5], [0, 1, 5, 4], [2, 3, 7, 6], [0, 1, 3, 2], [4, 5, 7, 6]];
        let mut faces = Vec::new();
        for q in sides {
            for t in [[q[0], q[1], q[2]], [q[0], q[2], q[3]]] {
                let mut f = t.map(corner);
                let n = cross(&sub(&f[1], &f[0]), &sub(&f[2], &f[0]));
                if (dot(&n, &sub(&f[0], &centre)) > 0.0) != out {
                    f.swap(1, 2);
                }
                faces.push(f);
            }
        }
        faces
    }

    fn boundary(faces: Vec<[P; 3]>) -> Boundary {
        let lo = [-2.0; 3];
        let hi = [2.0; 3];
        Boundary { tree: RTree::bulk_load(faces.into_iter().map(Face::new).collect()), lo, hi }
    }

    /// Inside is where a ray leaves once more than it enters: inside a box (also when the ray
    /// runs along a face's diagonal and must be turned), not outside it, not in a hole turned
    /// into itself, and the faces' turn decides — the same box turned inward encloses nothing.
    #[test]
    fn winding_decides_inside() {
        let mut faces = box_faces([-1.0; 3], [1.0; 3], true);
        let b = boundary(faces.clone());
        assert_eq!(b.encloses(&[0.0, 0.0, 0.0]), Some(true));
        // Its +x ray meets x = 1 on the diagonal between the side's two triangles.
        assert_eq!(b.encloses(&[0.0, 0.5, 0.5]), Some(true));
        assert_eq!(b.encloses(&[0.0, 1.5, 0.0]), Some(false));
        assert_eq!(b.encloses(&[-1.5, 0.0, 0.0]), Some(false));
        let inward = boundary(box_faces([-1.0; 3], [1.0; 3], false));
        assert_eq!(inward.encloses(&[0.0, 0.0, 0.0]), Some(false));
        // A hole [−0.5, 0.5]³ turned out of the region (into the hole).
        faces.extend(box_faces([-0.5; 3], [0.5; 3], false));
        let holed = boundary(faces);
        assert_eq!(holed.encloses(&[0.0, 0.1, 0.2]), Some(false));
        assert_eq!(holed.encloses(&[0.75, 0.1, 0.2]), Some(true));
        assert_eq!(holed.encloses(&[-0.75, 0.0, 0.0]), Some(true));
    }
}
