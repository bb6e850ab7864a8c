//! The 3D advancing front (Peraire et al. 1988; Löhner & Parikh 1988; Pirzadeh's VGRID): from
//! the closed surface grid, tetrahedra are built one front face at a time, smallest first, each
//! as near as possible to the regular tetrahedron of the metric at that face, until the front is
//! empty.
//!
//! One step, for the front face abc of class k:
//! 1. the ideal point p* over the centroid, at the height that gives unit metric edges (the
//!    regular height √(1 − r̄²) after the metric map, with the target edge kept within a factor
//!    of the face's own edges so that the grid grades smoothly);
//! 2. candidates: front nodes near p* (those within half an edge first), then p* itself, then
//!    the other near nodes by the shape of the tetrahedron they make;
//! 3. the first candidate whose tetrahedron is positive, shaped above the class's threshold,
//!    crosses no front face (exact predicates, [`crate::predicates`]), holds no front node, and —
//!    for a new point — keeps clear of the front, is taken.
//!
//! A face with no acceptable candidate is queued again with a higher class (wider search, lower
//! threshold). Past the last class, [`Generator::open_cavity`] removes the tetrahedra around the
//! face (one layer more each time the same place is stuck again), and the front re-meshes the
//! cavity — the closure ladder of docs/volume.md.
//!
//! A large front is first advanced in halves ([`decomposed`], [`Generator::split_run`]): two
//! generators on the two sides of a plane, in parallel, each taking only the steps whose query
//! stays strictly on its side, then merged; the slab between them is split again or finished
//! as one.

use sizing::{Size, SizingField};

use std::sync::atomic::{AtomicUsize, Ordering};

use crate::cavity::{Cavity, CavityError, Seal};
use crate::front::{key, Added, Front, Near};
use crate::metric::Map;
use crate::predicates::{apart, inward_faces, positive, segment_meets_triangle, tet_holds, P};
use crate::recovery::Split;
use crate::tetmesh::{Tet, TetMesh};
use crate::vector::{cross, dist, dot, point_triangle_distance, sub};
use mesh::quality::mean_ratio;

/// One failure class of the front.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Class {
    /// The least shape of a tetrahedron taken (mean ratio after the metric map).
    pub shape: f64,
    /// The least shape of each face it opens (4√3A/Σl² after the map).
    pub face_shape: f64,
    /// The search radius for existing nodes, in target edges.
    pub radius: f64,
    /// The least clearance of a new point from the front, in target edges.
    pub clearance: f64,
}

/// The front's thresholds (one tuning struct): the defaults are the values every test,
/// example and benchmark of this repository runs with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrontOptions {
    /// The failure classes, tried in turn; past the last, closure. The last classes take poor
    /// tetrahedra rather than none (the front's end game); the improvement repairs them.
    pub classes: [Class; 5],
    /// Heights of the new point tried, as fractions of the ideal one (more in higher classes:
    /// class k tries the first 2k + 1).
    pub heights: [f64; 5],
    /// A pocket (closed part of the front) is filled from one point when it has at most this
    /// many faces. Default 96.
    pub pocket_faces: usize,
    /// The least mean ratio of a tetrahedron that fills a pocket: any positive one (a pocket
    /// that is itself a flat tetrahedron has only a sliver to give; the improvement removes
    /// it). Default 0.
    pub pocket_shape: f64,
    /// Target edge (metric units) kept within these factors of the face's mean edge: the front
    /// grades at most by this much per layer. Default (0.6, 1.6).
    pub grading: (f64, f64),
    /// How many times one place may be re-opened, each time one layer wider, before the front
    /// gives up there. Default 24.
    pub max_reopen: u8,
    /// A re-opened place is the ball of this many local spacings h about the stuck face that
    /// first opened it; a later stuck face in the ball re-opens the same place, one layer
    /// wider. The ball does not grow with the cavities: when it took their reach, the ring of a
    /// wide cavity (a few h per layer) swallowed the distinct failures of its own re-meshing,
    /// each then opened wider still — a cone in a torus (issue #5's unseen-geometry check) went
    /// to cavities of 190 000 tetrahedra and stopped; with the fixed ball it closes, at most 3
    /// layers wide. Default 2.
    pub place_radius: f64,
    /// At most this many candidate nodes beyond half an edge of the ideal point are tried, the
    /// best shaped first. A long metric ball that reaches a dense part of the front holds tens
    /// of thousands (the wing–body at ratio 20: 35 715 against 50 374 front faces), each
    /// costing a full contact test; the documented grids checked (Fig. 10, ripple, cone,
    /// wing–body, sphere-in-box) are the same with and without the bound. Default 1024.
    pub far_candidates: usize,
    /// Past this many faces in a step's query, each candidate tetrahedron queries the index
    /// for its own box. Default 256.
    pub own_query: usize,
    /// Fronts of at least this many faces are advanced in halves ([`decomposed`]); smaller ones
    /// run as one. Default 4096.
    pub decompose_faces: usize,
    /// A place re-opened this many times is closed by recovery instead ([`crate::recovery`]):
    /// the closed part of the front there filled by the Delaunay kernel with its faces
    /// recovered. Default 6.
    pub recover_after: u8,
    /// Recovery takes parts of at most this many faces. Default 20 000.
    pub recovery_faces: usize,
    /// Before recovery the tetrahedra with a node within this many local spacings of the place
    /// are removed (the front's cascade of small cells there goes with them), the ball doubling
    /// each time the part cannot be filled. Default 2.
    pub recovery_radius: f64,
    /// At most this many balls are tried. Default 3.
    pub recovery_clears: u32,
    /// The recovery's limits.
    pub recovery: crate::recovery::RecoveryOptions,
    /// The closure's budget: over the whole run it may spend this much work per boundary face
    /// (and [`FrontOptions::closure_least`] at least), a unit of work being a tetrahedron it
    /// removes (a cavity's, a cleared ball's) or a front face it hands to the recovery; past
    /// it the front stops at the place it is closing ([`FrontError::Overrun`]) rather than
    /// re-meshing it for minutes.
    /// The closure that removes most of this repository's tests, examples and corpus removes
    /// 0.34 tetrahedra a face (the blunt-based wing, docs/corpus.md). A work count,
    /// not a clock, so that the same input stops at the same place on every machine. Default 4.
    pub closure_work: f64,
    /// The closure's budget on a small grid. Default 20 000.
    pub closure_least: usize,
}

impl Default for FrontOptions {
    fn default() -> FrontOptions {
        let class = |shape, face_shape, radius, clearance| Class { shape, face_shape, radius, clearance };
        FrontOptions {
            classes: [
                class(0.30, 0.30, 1.2, 0.45),
                class(0.15, 0.20, 1.6, 0.35),
                class(0.05, 0.12, 2.2, 0.25),
                class(5e-3, 0.06, 3.0, 0.15),
                class(1e-6, 0.02, 3.0, 0.10),
            ],
            heights: [1.0, 0.75, 0.55, 0.4, 0.3],
            pocket_faces: 96,
            pocket_shape: 0.0,
            grading: (0.6, 1.6),
            max_reopen: 24,
            place_radius: 2.0,
            far_candidates: 1024,
            own_query: 256,
            decompose_faces: 4096,
            recover_after: 6,
            recovery_faces: 20_000,
            recovery_radius: 2.0,
            recovery_clears: 3,
            recovery: Default::default(),
            closure_work: 4.0,
            closure_least: 20_000,
        }
    }
}

/// Counters of what the front did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct FrontStats {
    /// Tetrahedra made (including those later removed by closure).
    pub made: usize,
    /// Tetrahedra that connected to an existing node.
    pub connected: usize,
    /// Faces queued again with a higher class.
    pub demoted: usize,
    /// Cavities opened by closure.
    pub cavities: usize,
    /// Tetrahedra removed by closure.
    pub removed: usize,
    /// Pockets filled from one point.
    pub pockets: usize,
    /// Parts of the front closed by recovery ([`crate::recovery`]).
    pub recovered: usize,
    /// Steiner points the recovery added.
    pub steiner: usize,
    /// Of those, the ones on front faces and edges, split on the meshed side too.
    pub splits: usize,
}

/// Why the front stopped.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FrontError {
    /// A place that kept failing after every remedy.
    #[error("the front cannot close near ({x:.6e}, {y:.6e}, {z:.6e}): {open} faces still open after {cavities} cavities re-meshed")]
    Stuck {
        /// Where.
        x: f64,
        /// Where.
        y: f64,
        /// Where.
        z: f64,
        /// Front faces left.
        open: usize,
        /// Cavities opened on the way.
        cavities: usize,
    },
    /// The closure spent its budget ([`FrontOptions::closure_work`]) and was closing this place.
    #[error("the front's closure spent its budget near ({x:.6e}, {y:.6e}, {z:.6e}): {spent} tetrahedra removed and front faces recovered against {budget} allowed, after {cavities} cavities re-meshed")]
    Overrun {
        /// Where.
        x: f64,
        /// Where.
        y: f64,
        /// Where.
        z: f64,
        /// The work spent.
        spent: usize,
        /// The budget.
        budget: usize,
        /// Cavities opened on the way.
        cavities: usize,
    },
    /// The front's mesh refused an edit the front's own tests had passed (a bug, not the
    /// input's fault).
    #[error("internal error: the front's mesh refused an edit ({0})")]
    Inconsistent(String),
    /// The grid would hold more tetrahedra than the limit allows.
    #[error("the sizing field asks for more than {limit} tetrahedra (the limit)")]
    TooLarge {
        /// The limit.
        limit: usize,
    },
}

impl FrontError {
    /// The place the front was closing when it stopped there.
    pub fn place(&self) -> Option<[f64; 3]> {
        match *self {
            FrontError::Stuck { x, y, z, .. } | FrontError::Overrun { x, y, z, .. } => Some([x, y, z]),
            _ => None,
        }
    }
}

/// The advancing-front state.
pub struct Generator<'a> {
    /// The tetrahedra made so far, on the boundary's nodes and the new ones.
    pub(crate) mesh: TetMesh,
    /// The spacing h at each node when the field is isotropic (empty otherwise): one sizing
    /// query per node instead of one per attempt, as VGRID's nodal spacing.
    spacing: Vec<f64>,
    front: Front,
    field: &'a SizingField,
    /// Places re-opened by closure: (centre, radius [`FrontOptions::place_radius`]·h, times).
    reopened: Vec<(P, f64, u8)>,
    pub(crate) stats: FrontStats,
    near: Vec<Near>,
    /// The half-space this generator keeps to, when the front is decomposed ([`decomposed`]).
    side: Option<Side>,
    /// The face under way was deferred: its query reaches past `side`.
    deferred: bool,
    cand: Vec<(f64, u32)>,
    /// `seen[v] == stamp`: node v is already a candidate of the current attempt.
    seen: Vec<u32>,
    stamp: u32,
    /// The thresholds.
    opts: FrontOptions,
    /// The handles of an edit's new tetrahedra (a working list).
    made: Vec<Tet>,
    /// Nodes numbered below are the front's first (the region's boundary and the bulk's):
    /// closure by recovery puts no Steiner point on an edge or face of theirs alone, whose
    /// other side is not this mesh's to split.
    fixed: usize,
    /// The closure's work spent (tetrahedra removed, front faces handed to the recovery) and
    /// its budget ([`FrontOptions::closure_work`]).
    closure: (usize, usize),
}

/// The planes of a positive tetrahedron's faces as (a point, the outward normal).
fn outward_planes(t: [&P; 4]) -> [(P, P); 4] {
    let [a, b, c, d] = t;
    // Reverses of the inward faces [a,b,c], [a,d,b], [a,c,d], [b,d,c].
    [[a, c, b], [a, b, d], [a, d, c], [b, c, d]].map(|[p, q, r]| (*p, cross(&sub(q, p), &sub(r, p))))
}

/// The tetrahedron's nodes (indices 0–3) on each plane of [`outward_planes`].
const PLANE_NODES: [[usize; 3]; 4] = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];

/// A float filter before the exact tests: one face plane of the tetrahedron (nodes `tet_ids`)
/// has the triangle (nodes `tri_ids`) wholly and clearly outside it, but for nodes of that
/// face, which lie on it — so they meet at most in those shared nodes, a contact the front
/// allows (the float form of [`apart`]'s second test). The margin (10⁻¹⁰ relative) is far
/// above the rounding of the plane's evaluation; anything nearer goes to the exact predicates.
fn separated(planes: &[(P, P); 4], tet_ids: [u32; 4], tri: [&P; 3], tri_ids: [u32; 3]) -> bool {
    planes.iter().zip(PLANE_NODES).any(|((p, n), on)| {
        let scale = n[0].abs() + n[1].abs() + n[2].abs();
        let mut outside = 0;
        let clear = tri.iter().zip(tri_ids).all(|(v, id)| {
            if on.iter().any(|&i| tet_ids[i] == id) {
                return true;
            }
            if tet_ids.contains(&id) {
                return false;
            }
            let d = sub(v, p);
            outside += 1;
            dot(n, &d) > 1e-10 * scale * (d[0].abs() + d[1].abs() + d[2].abs())
        });
        // (A triangle on the face's own nodes is that face, not apart from it.)
        clear && outside > 0
    })
}

/// A half-space x_axis < plane (`below`) or x_axis > plane: a generator of a decomposed front
/// advances only the faces whose whole query box — every face, node and new point its step
/// could meet — lies strictly inside it, so that two generators on the two sides never see
/// each other's faces or nodes.
#[derive(Clone, Copy, Debug)]
struct Side {
    axis: usize,
    plane: f64,
    below: bool,
}

impl Side {
    fn holds(&self, lo: &P, hi: &P) -> bool {
        if self.below {
            hi[self.axis] < self.plane
        } else {
            lo[self.axis] > self.plane
        }
    }
}

/// The advancing front from boundary triangles `faces` (unmeshed side positive) on `points`,
/// decomposed while the front has at least [`FrontOptions::decompose_faces`] faces
/// ([`Generator::split_run`]: two
/// halves advanced apart, in parallel, up to the slab between them), then finished as one
/// (with closure). Each half's run depends only on its faces, so the grid is the same whatever
/// the number of threads. `progress(tetrahedra, open faces)` is called now and then.
pub fn decomposed<'a>(
    points: Vec<P>,
    faces: &[[u32; 3]],
    field: &'a SizingField,
    progress: &(dyn Fn(usize, usize) + Sync),
    max_tetrahedra: usize,
    opts: &FrontOptions,
) -> Result<Generator<'a>, FrontError> {
    let mut g = Generator::new(points, faces, field, opts);
    while g.front.len() >= opts.decompose_faces.max(2) {
        let (made, open) = (g.stats.made, g.front.len());
        g.split_run(progress, max_tetrahedra)?;
        // A slab thinner than the steps' reach: the halves could take little of it.
        if 4 * (g.stats.made - made) < open {
            break;
        }
    }
    g.run_limited(progress, max_tetrahedra)?;
    Ok(g)
}

/// The faces opposite the base, as they join the front: [a, b, q], [b, c, q], [c, a, q].
#[inline]
fn side_faces([a, b, c]: [u32; 3], q: u32) -> [[u32; 3]; 3] {
    [[a, b, q], [b, c, q], [c, a, q]]
}

/// f and g are the same oriented triangle.
#[inline]
fn same_turn(f: [u32; 3], g: [u32; 3]) -> bool {
    (0..3).any(|r| f[r] == g[0] && f[(r + 1) % 3] == g[1] && f[(r + 2) % 3] == g[2])
}

impl<'a> Generator<'a> {
    /// A front from boundary triangles `faces` (unmeshed side positive) on `points`.
    pub fn new(points: Vec<P>, faces: &[[u32; 3]], field: &'a SizingField, opts: &FrontOptions) -> Generator<'a> {
        let spacing = if field.is_anisotropic() {
            Vec::new()
        } else {
            use rayon::prelude::*;
            points.par_iter().map(|p| field.spacing(&geometry::Point3::new(p[0], p[1], p[2]))).collect()
        };
        let mut g = Generator::bare(points, spacing, field, None, *opts);
        let budget = (opts.closure_work * faces.len() as f64).min(usize::MAX as f64) as usize;
        g.closure.1 = budget.max(opts.closure_least);
        for f in faces {
            g.front.add(*f, 0, &g.mesh.points);
        }
        g
    }

    /// Advance the front in two halves apart: the plane through the median of the live faces'
    /// centroids, across the axis along which they spread most, splits it; each half (the
    /// faces that reach its side; a face across the plane goes to both) is advanced by its own
    /// generator on a copy of the nodes, in parallel, taking only the steps whose query lies
    /// strictly on its side (`Side`), so the two never meet. Their nodes and tetrahedra are
    /// then appended to this one's (the first half's new nodes, then the second's) and the
    /// front becomes the faces both left, each once: the slab between the halves.
    pub fn split_run(
        &mut self,
        progress: &(dyn Fn(usize, usize) + Sync),
        max_tetrahedra: usize,
    ) -> Result<(), FrontError> {
        let faces: Vec<([u32; 3], u8)> = self.front.live().map(|f| (f.nodes, f.class)).collect();
        let centres: Vec<P> = faces
            .iter()
            .map(|(f, _)| [0, 1, 2].map(|k| f.iter().map(|&v| self.mesh.points[v as usize][k]).sum::<f64>() / 3.0))
            .collect();
        let (axis, plane) = crate::vector::median_plane(&centres);
        let points = &self.mesh.points;
        let reaches = |f: &[u32; 3], below: bool| {
            f.iter().any(|&v| if below { points[v as usize][axis] <= plane } else { points[v as usize][axis] >= plane })
        };
        let part = |below: bool| -> Generator<'a> {
            let mut g = Generator::bare(
                points.clone(),
                self.spacing.clone(),
                self.field,
                Some(Side { axis, plane, below }),
                self.opts,
            );
            for (f, class) in faces.iter().filter(|(f, _)| reaches(f, below)) {
                g.front.add(*f, *class, &g.mesh.points);
            }
            g
        };
        let (mut a, mut b) = (part(true), part(false));
        // Progress of the two together.
        let base = self.stats.made - self.stats.removed;
        let made = [AtomicUsize::new(0), AtomicUsize::new(0)];
        let open = [AtomicUsize::new(0), AtomicUsize::new(0)];
        let report = |k: usize, m: usize, o: usize| {
            made[k].store(m, Ordering::Relaxed);
            open[k].store(o, Ordering::Relaxed);
            progress(
                base + made[0].load(Ordering::Relaxed) + made[1].load(Ordering::Relaxed),
                open[0].load(Ordering::Relaxed) + open[1].load(Ordering::Relaxed),
            );
        };
        let limit = max_tetrahedra.saturating_sub(base);
        let (ra, rb) = rayon::join(
            || a.run_limited(&|m, o| report(0, m, o), limit),
            || b.run_limited(&|m, o| report(1, m, o), limit),
        );
        ra?;
        rb?;
        if a.stats.made + b.stats.made > limit {
            return Err(FrontError::TooLarge { limit: max_tetrahedra });
        }
        let n = self.mesh.node_count();
        let offset = (a.mesh.node_count() - n) as u32;
        for &x in a.mesh.points[n..].iter().chain(&b.mesh.points[n..]) {
            self.mesh.add_node(x);
        }
        if !self.spacing.is_empty() {
            self.spacing.extend_from_slice(&a.spacing[n..]);
            self.spacing.extend_from_slice(&b.spacing[n..]);
        }
        self.seen.resize(self.mesh.node_count(), 0);
        // The halves' tetrahedra join this mesh as one open cavity (checked as any edit).
        let shift = |t: [u32; 4], by: u32| t.map(|v| if (v as usize) < n { v } else { v + by });
        let both: Vec<[u32; 4]> = a
            .mesh
            .live()
            .map(|t| shift(a.mesh.nodes(t), 0))
            .chain(b.mesh.live().map(|t| shift(b.mesh.nodes(t), offset)))
            .collect();
        self.mesh.commit(&Cavity::open(Vec::new(), both)).map_err(|e| self.internal(e))?;
        for part in [&a, &b] {
            let s = &part.stats;
            self.stats.made += s.made;
            self.stats.connected += s.connected;
            self.stats.demoted += s.demoted;
        }
        let left: Vec<([u32; 3], u8)> = a
            .front
            .live()
            .map(|f| (f.nodes, f.class))
            .chain(b.front.live().map(|f| (f.nodes.map(|v| if (v as usize) < n { v } else { v + offset }), f.class)))
            .collect();
        self.front = Front::around(&self.mesh.points);
        for (nodes, class) in left {
            // A face across the plane was given to both halves and left by both.
            if self.front.find(nodes).is_some_and(|id| same_turn(self.front.face(id).nodes, nodes)) {
                continue;
            }
            self.front.add(nodes, class, &self.mesh.points);
        }
        Ok(())
    }

    /// No tetrahedron and an empty front on `points` (with their spacings, when isotropic).
    fn bare(
        points: Vec<P>,
        spacing: Vec<f64>,
        field: &'a SizingField,
        side: Option<Side>,
        opts: FrontOptions,
    ) -> Generator<'a> {
        let n = points.len();
        let front = Front::around(&points);
        Generator {
            mesh: TetMesh::new(points, &[]).in_order(),
            spacing,
            front,
            field,
            reopened: Vec::new(),
            stats: FrontStats::default(),
            near: Vec::new(),
            cand: Vec::new(),
            seen: vec![0; n],
            stamp: 0,
            side,
            deferred: false,
            opts,
            made: Vec::new(),
            fixed: n,
            closure: (0, usize::MAX),
        }
    }

    /// Run until the front is empty. `progress(tetrahedra, open faces)` is called now and then.
    pub fn run(&mut self, progress: &dyn Fn(usize, usize)) -> Result<(), FrontError> {
        self.run_limited(progress, usize::MAX)
    }

    /// [`Generator::run`] that stops with [`FrontError::TooLarge`] once the grid holds more
    /// than `max_tetrahedra` (memory stays bounded whatever the field asks).
    pub fn run_limited(&mut self, progress: &dyn Fn(usize, usize), max_tetrahedra: usize) -> Result<(), FrontError> {
        let mut steps = 0usize;
        while let Some(id) = self.front.pop() {
            steps += 1;
            if steps.is_multiple_of(4096) {
                progress(self.stats.made - self.stats.removed, self.front.len());
                if self.stats.made - self.stats.removed > max_tetrahedra {
                    return Err(FrontError::TooLarge { limit: max_tetrahedra });
                }
            }
            let f = *self.front.face(id);
            self.deferred = false;
            if self.advance(id, f.nodes, f.class as usize) {
                continue;
            }
            if self.deferred {
                // It stays on the front, out of the queue: the merged run takes it.
                continue;
            }
            if (f.class as usize) + 1 < self.opts.classes.len() {
                self.front.demote(id, &self.mesh.points);
                self.stats.demoted += 1;
            } else if self.side.is_some() {
                // Closure waits for the merged run, which sees both halves.
                continue;
            } else {
                if !self.fill_pocket(id) {
                    self.open_cavity(f.nodes)?;
                }
            }
        }
        Ok(())
    }

    /// Try to build a tetrahedron on front face `id`; true when one was built.
    fn advance(&mut self, id: u32, base: [u32; 3], class: usize) -> bool {
        let Class { shape: threshold, face_shape: face_threshold, radius, clearance } = self.opts.classes[class];
        let [pa, pb, pc] = base.map(|v| self.mesh.points[v as usize]);
        let g = [0, 1, 2].map(|k| (pa[k] + pb[k] + pc[k]) / 3.0);
        let size = if self.spacing.is_empty() {
            self.field.size(&geometry::Point3::new(g[0], g[1], g[2]))
        } else {
            Size::isotropic(base.iter().map(|&v| self.spacing[v as usize]).sum::<f64>() / 3.0)
        };
        // Grade the metric from the face: each principal spacing within `grading` of the face's
        // mean edge, so that a stretching the surface grid does not follow yet (a stretched
        // source at an isotropic surface) is reached over a few layers, not in one.
        let mean_phys = (dist(&pa, &pb) + dist(&pb, &pc) + dist(&pc, &pa)) / 3.0;
        let grade = |x: f64| x.clamp(self.opts.grading.0 * mean_phys, self.opts.grading.1 * mean_phys);
        let size = if class + 2 < self.opts.classes.len() {
            Size { spacing: grade(size.spacing), secondary: grade(size.secondary), direction: size.direction }
        } else {
            // The last classes are the end game: without stretching, where closing is easiest.
            Size::isotropic(grade(size.spacing))
        };
        let map = Map::of(&size);
        // The face after the metric map, about its centroid.
        let e = [sub(&pa, &g), sub(&pb, &g), sub(&pc, &g)].map(|x| map.map(&x));
        let n = cross(&sub(&e[1], &e[0]), &sub(&e[2], &e[0]));
        let nn = dot(&n, &n).sqrt();
        if !(nn > 0.0) {
            return false;
        }
        let n = n.map(|x| x / nn);
        let edges = [sub(&e[1], &e[0]), sub(&e[2], &e[1]), sub(&e[0], &e[2])];
        let mean_edge = edges.iter().map(|x| dot(x, x).sqrt()).sum::<f64>() / 3.0;
        let target = 1.0f64.clamp(self.opts.grading.0 * mean_edge, self.opts.grading.1 * mean_edge);
        let r2 = e.iter().map(|x| dot(x, x)).sum::<f64>() / 3.0;
        let height = (target * target - r2).max(0.25 * mean_edge * mean_edge).sqrt();
        let ideal = {
            let up = map.unmap(&n.map(|x| x * height));
            [0, 1, 2].map(|k| g[k] + up[k])
        };
        // Every front face any candidate tetrahedron or new point could meet, in one query.
        // A candidate node lies in the metric ball of radius `radius · target` about the ideal
        // point, whose box is ideal ± reach (per axis); its tetrahedron lies in the box of the
        // base and that box. A new point lies on the segment from the centroid to the ideal
        // point and must keep `clear` from the front: the box of g ± clear and ideal ± clear.
        let reach = [0, 1, 2].map(|k| radius * target * map.extent(k));
        let clear = clearance * target * map.shortest();
        let lo = [0, 1, 2].map(|k| pa[k].min(pb[k]).min(pc[k]).min(ideal[k] - reach[k].max(clear)).min(g[k] - clear));
        let hi = [0, 1, 2].map(|k| pa[k].max(pb[k]).max(pc[k]).max(ideal[k] + reach[k].max(clear)).max(g[k] + clear));
        if self.side.is_some_and(|s| !s.holds(&lo, &hi)) {
            self.deferred = true;
            return false;
        }
        let mut near = std::mem::take(&mut self.near);
        self.front.near_faces(lo, hi, &mut near);
        // Candidates: front nodes near the ideal point on the unmeshed side of the face.
        let mut cand = std::mem::take(&mut self.cand);
        cand.clear();
        self.stamp += 1;
        let normal = cross(&sub(&pb, &pa), &sub(&pc, &pa));
        for f in &near {
            for v in f.nodes {
                if base.contains(&v) || self.seen[v as usize] == self.stamp {
                    continue;
                }
                self.seen[v as usize] = self.stamp;
                let q = self.mesh.points[v as usize];
                let d = map.map(&sub(&q, &ideal));
                // The side of the face by floats: only a filter, `tet_fits` decides exactly.
                if dot(&d, &d) > (radius * target) * (radius * target) || dot(&normal, &sub(&q, &pa)) <= 0.0 {
                    continue;
                }
                let eta = mean_ratio([sub(&pb, &pa), sub(&pc, &pa), sub(&q, &pa)].map(|x| map.map(&x)));
                if eta < threshold {
                    continue;
                }
                cand.push((eta, v));
            }
        }
        // Nodes within half an edge of the ideal point first (by shape), then the ideal point,
        // then the rest by shape.
        let close = |v: u32| {
            let d = map.map(&sub(&self.mesh.points[v as usize], &ideal));
            dot(&d, &d) < 0.25 * target * target
        };
        cand.sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)));
        // (None: the ideal point.)
        let mut order: Vec<Option<u32>> = cand.iter().filter(|c| close(c.1)).map(|c| Some(c.1)).collect();
        let n_close = order.len();
        order.push(None);
        order.extend(cand.iter().filter(|c| !close(c.1)).map(|c| Some(c.1)).take(self.opts.far_candidates));
        self.cand = cand;
        let mut built = false;
        for &v in &order {
            let Some(v) = v else {
                // A new point only where no front node is about as good.
                if n_close > 0 && class == 0 {
                    continue;
                }
                // Lower points after the ideal one from the second class on: a flat pocket
                // takes a lower tetrahedron.
                let heights = self.opts.heights;
                for &f in &heights[..(1 + 2 * class).min(heights.len())] {
                    let x = [0, 1, 2].map(|k| g[k] + f * (ideal[k] - g[k]));
                    if self.opens_good_faces(base, None, &x, &map, face_threshold)
                        && self.new_point_fits(&near, base, &x, clear)
                        && self.tet_fits(&near, id, base, None, &x)
                    {
                        let q = self.add_node(x);
                        if self.build(id, base, q) {
                            built = true;
                            break;
                        }
                    }
                }
                if built {
                    break;
                }
                continue;
            };
            let q = self.mesh.points[v as usize];
            if self.opens_good_faces(base, Some(v), &q, &map, face_threshold)
                && self.tet_fits(&near, id, base, Some(v), &q)
                && self.build(id, base, v)
            {
                self.stats.connected += 1;
                built = true;
                break;
            }
        }
        self.near = near;
        built
    }

    /// The apex q of a tetrahedron under test as a node id: its own, or for a point not yet a
    /// node (None) the id it would get — no node has it, so the exact tests' rules on shared
    /// nodes hold as for any other point.
    fn apex_id(&self, q: Option<u32>) -> u32 {
        q.unwrap_or(self.mesh.node_count() as u32)
    }

    /// Every face the tetrahedron (base, q at x) would open — not close — has a shape
    /// 4√3A/Σl² (after the metric map; 1 for the equilateral triangle) of at least `least`:
    /// a front of thin faces leaves only slivers to build on.
    fn opens_good_faces(&self, base: [u32; 3], q: Option<u32>, x: &P, map: &Map, least: f64) -> bool {
        let shape = |t: [P; 3]| {
            let (u, v, w) = (map.map(&sub(&t[1], &t[0])), map.map(&sub(&t[2], &t[0])), map.map(&sub(&t[2], &t[1])));
            let n = cross(&u, &v);
            2.0 * 3f64.sqrt() * dot(&n, &n).sqrt() / (dot(&u, &u) + dot(&v, &v) + dot(&w, &w))
        };
        // A thin base (a sliver of the surface grid) cannot open good faces: ask at most half
        // its own shape of them.
        let least = least.min(0.5 * shape(base.map(|v| self.mesh.points[v as usize])));
        side_faces(base, self.apex_id(q)).iter().all(|s| {
            if q.is_some() && self.front.find(*s).is_some() {
                return true;
            }
            shape(s.map(|v| self.points_or(v, x))) >= least
        })
    }

    /// The new point x keeps `clear` from every front face near it (`near`: a superset of
    /// the faces whose boxes come within `clear`).
    fn new_point_fits(&self, near: &[Near], base: [u32; 3], x: &P, clear: f64) -> bool {
        let (lo, hi) = (x.map(|c| c - clear), x.map(|c| c + clear));
        near.iter().all(|face| {
            if face.nodes == base || !face.meets(&lo, &hi) {
                return true;
            }
            let [a, b, c] = face.nodes.map(|v| &self.mesh.points[v as usize]);
            point_triangle_distance(x, a, b, c) >= clear
        })
    }

    /// Tetrahedron (base, q) — q a node, or None for a new point at x — is positive, and meets the front only
    /// where it should: along the base and along faces it closes.
    /// `near`: a superset of the front faces whose boxes meet the tetrahedron's.
    fn tet_fits(&self, near: &[Near], base_id: u32, base: [u32; 3], apex: Option<u32>, x: &P) -> bool {
        let [pa, pb, pc] = base.map(|v| self.mesh.points[v as usize]);
        if !positive(&pa, &pb, &pc, x) {
            return false;
        }
        let q = self.apex_id(apex);
        let sides = side_faces(base, q);
        // A side face already on the front must be there the other way round (it closes);
        // the same way round it would put the tetrahedron on the meshed side.
        if apex.is_some() {
            for s in &sides {
                if let Some(f) = self.front.find(*s) {
                    if same_turn(self.front.face(f).nodes, *s) {
                        return false;
                    }
                }
            }
        }
        let lo = [0, 1, 2].map(|k| pa[k].min(pb[k]).min(pc[k]).min(x[k]));
        let hi = [0, 1, 2].map(|k| pa[k].max(pb[k]).max(pc[k]).max(x[k]));
        let side_keys = sides.map(key);
        let tet = [&pa, &pb, &pc, x];
        let tet_ids = [base[0], base[1], base[2], q];
        let planes = outward_planes(tet);
        // Where the step's query holds many faces (a stretched metric's long ball), ask the
        // index for the tetrahedron's own box instead of scanning them all: the same faces pass
        // the box test either way, so the answer is the same.
        let mut own = Vec::new();
        let near = if near.len() > self.opts.own_query {
            self.front.near_faces(lo, hi, &mut own);
            &own
        } else {
            near
        };
        near.iter().all(|face| {
            if face.id == base_id || !face.meets(&lo, &hi) {
                return true;
            }
            let fnodes = face.nodes;
            if side_keys.contains(&key(fnodes)) {
                return true;
            }
            let fp = fnodes.map(|v| &self.mesh.points[v as usize]);
            if separated(&planes, tet_ids, fp, fnodes) {
                return true;
            }
            if apart(tet, tet_ids, fp, fnodes) {
                return true;
            }
            // New edges q–a, q–b, q–c against the front face.
            for (k, v) in base.iter().enumerate() {
                if segment_meets_triangle([x, tet[k]], [q, *v], fp, fnodes) {
                    return false;
                }
            }
            // The front face's edges against the new faces.
            for s in 0..3 {
                let (u, w) = (fnodes[s], fnodes[(s + 1) % 3]);
                for side in &sides {
                    let sp = [&self.points_or(side[0], x), &self.points_or(side[1], x), &self.points_or(side[2], x)];
                    if segment_meets_triangle([fp[s], fp[(s + 1) % 3]], [u, w], [sp[0], sp[1], sp[2]], *side) {
                        return false;
                    }
                }
            }
            // Its nodes not of the tetrahedron must lie outside it.
            for (s, v) in fnodes.iter().enumerate() {
                if !base.contains(v) && *v != q && tet_holds(tet, fp[s]) {
                    return false;
                }
            }
            true
        })
    }

    /// A new node at x.
    fn add_node(&mut self, x: P) -> u32 {
        self.seen.push(0);
        if !self.spacing.is_empty() {
            self.spacing.push(self.spacing_at(&x));
        }
        self.mesh.add_node(x)
    }

    /// The field's primary spacing at x.
    fn spacing_at(&self, x: &P) -> f64 {
        self.field.spacing(&geometry::Point3::new(x[0], x[1], x[2]))
    }

    /// The primary spacing at node v.
    fn spacing_of(&self, v: u32) -> f64 {
        match self.spacing.get(v as usize) {
            Some(h) => *h,
            None => self.spacing_at(&self.mesh.points[v as usize]),
        }
    }

    /// Node v's place, or x for the id of a point not yet a node ([`Generator::apex_id`]).
    #[inline]
    fn points_or(&self, v: u32, x: &P) -> P {
        self.mesh.points.get(v as usize).copied().unwrap_or(*x)
    }

    /// Add tetrahedron (base, q) through the mesh's edit: the base leaves the front, its three
    /// side faces join or close. False, nothing changed, when the edit refuses it (the front's
    /// own tests passed it, so only an inconsistency would).
    fn build(&mut self, base_id: u32, base: [u32; 3], q: u32) -> bool {
        let tet = [base[0], base[1], base[2], q];
        if self.mesh.commit_lists(&[], &[tet], Seal::Open, &mut self.made).is_err() {
            return false;
        }
        self.front.remove(base_id);
        for s in side_faces(base, q) {
            self.front.add(s, 0, &self.mesh.points);
        }
        self.stats.made += 1;
        true
    }

    /// Remove tetrahedra `tets` through the mesh's edit: their faces join the front facing
    /// into the hole, or close against front faces that faced them.
    fn remove_tets(&mut self, tets: Vec<Tet>) -> Result<(), FrontError> {
        for &t in &tets {
            for f in inward_faces(self.mesh.nodes(t)) {
                match self.front.find(f) {
                    Some(id) => self.front.remove(id),
                    None => {
                        let added = self.front.add(f, 0, &self.mesh.points);
                        debug_assert!(matches!(added, Added::Opened(_)));
                    }
                }
            }
        }
        self.stats.removed += tets.len();
        self.closure.0 += tets.len();
        self.mesh.commit(&Cavity::open(tets, Vec::new())).map(|_| ()).map_err(|e| self.internal(e))
    }

    /// The front's mesh refused an edit that the front's own tests passed.
    fn internal(&self, e: CavityError) -> FrontError {
        FrontError::Inconsistent(e.to_string())
    }

    /// Closure: remove the tetrahedra around a stuck face — those touching its nodes, and one
    /// layer more for each earlier re-opening of the same place — so that the front re-meshes
    /// the cavity with room to move. Places are remembered by position (re-meshing makes new
    /// nodes), as a ball of [`FrontOptions::place_radius`] local spacings.
    fn open_cavity(&mut self, face: [u32; 3]) -> Result<(), FrontError> {
        let p = face.map(|v| self.mesh.points[v as usize]);
        let c = [0, 1, 2].map(|k| (p[0][k] + p[1][k] + p[2][k]) / 3.0);
        let h = self.spacing_at(&c);
        let place = self.reopened.iter().position(|(x, r, _)| {
            let d = sub(x, &c);
            dot(&d, &d) <= r * r
        });
        let layers = place.map_or(0, |i| self.reopened[i].2);
        let (spent, budget) = self.closure;
        if spent > budget {
            let cavities = self.stats.cavities;
            return Err(FrontError::Overrun { x: c[0], y: c[1], z: c[2], spent, budget, cavities });
        }
        if layers >= self.opts.recover_after && self.recover_part(face)? {
            return Ok(());
        }
        if layers >= self.opts.max_reopen {
            return Err(FrontError::Stuck {
                x: c[0],
                y: c[1],
                z: c[2],
                open: self.front.len(),
                cavities: self.stats.cavities,
            });
        }
        // Nodes of the cavity: the face's, widened by `layers` rings through tetrahedra and
        // front faces.
        let mut nodes: Vec<u32> = face.to_vec();
        let mut tets: Vec<Tet> = Vec::new();
        for ring in 0..=layers + 4 {
            tets = nodes.iter().flat_map(|&v| self.mesh.ball(v).iter().copied()).collect();
            tets.sort_unstable();
            tets.dedup();
            if ring >= layers && !tets.is_empty() {
                break;
            }
            let mut more: Vec<u32> = tets.iter().flat_map(|&t| self.mesh.nodes(t)).collect();
            more.extend(self.front_neighbours(&nodes));
            more.sort_unstable();
            more.dedup();
            nodes = more;
        }
        if tets.is_empty() {
            return Err(FrontError::Stuck {
                x: c[0],
                y: c[1],
                z: c[2],
                open: self.front.len(),
                cavities: self.stats.cavities,
            });
        }
        match place {
            Some(i) => self.reopened[i].2 += 1,
            None => self.reopened.push((c, self.opts.place_radius * h, 1)),
        }
        self.remove_tets(tets)?;
        self.stats.cavities += 1;
        Ok(())
    }

    /// Closure by recovery: the closed part of the front through `face` — with every part that
    /// comes within its box, since one may lie inside another — filled by
    /// [`crate::recovery::fill`] and joined to the mesh as one open cavity. False, nothing
    /// changed, when the part is larger than [`FrontOptions::recovery_faces`] or cannot be
    /// filled.
    fn recover_part(&mut self, face: [u32; 3]) -> Result<bool, FrontError> {
        let p = face.map(|v| self.mesh.points[v as usize]);
        let c = [0, 1, 2].map(|k| (p[0][k] + p[1][k] + p[2][k]) / 3.0);
        let h = self.spacing_at(&c);
        let mut start = face;
        for k in 0..self.opts.recovery_clears {
            let radius = self.opts.recovery_radius * h * f64::from(1u32 << k);
            self.clear_ball(&c, radius)?;
            // The stuck face, or a face left in the cleared ball.
            let Some(id) = self.front.find(start).or_else(|| self.front_face_near(&c, radius)) else {
                return Ok(false);
            };
            start = self.front.face(id).nodes;
            let Some(part) = self.closed_part(id) else { return Ok(false) };
            let faces: Vec<[u32; 3]> = part.iter().map(|&f| self.front.face(f).nodes).collect();
            self.closure.0 += faces.len();
            let fixed = self.fixed;
            let may_split = |nodes: &[u32]| nodes.iter().any(|&v| v as usize >= fixed);
            let Ok(filling) = crate::recovery::fill(&self.mesh.points, &faces, &may_split, &self.opts.recovery) else {
                continue;
            };
            if !self.splits_hold(&filling) {
                continue;
            }
            self.stats.steiner += filling.steiner.len();
            for x in filling.steiner {
                self.add_node(x);
            }
            for &f in &part {
                self.front.remove(f);
            }
            for split in &filling.splits {
                self.split_behind(split)?;
            }
            self.stats.splits += filling.splits.len();
            self.mesh.commit(&Cavity::open(Vec::new(), filling.tets.clone())).map_err(|e| self.internal(e))?;
            self.stats.made += filling.tets.len();
            self.stats.recovered += 1;
            return Ok(true);
        }
        Ok(false)
    }

    /// The recovery's splits can be made on the meshed side: each tetrahedron they make
    /// ([`Split::cone`]), worked out in order on a copy of the tetrahedra they touch, is
    /// positive (exact) — checked before anything changes.
    fn splits_hold(&self, filling: &crate::recovery::Filling) -> bool {
        let n = self.mesh.node_count();
        let at = |v: u32| if (v as usize) < n { self.mesh.points[v as usize] } else { filling.steiner[v as usize - n] };
        let mut local: Vec<[u32; 4]> = Vec::new();
        for split in &filling.splits {
            let c = split.carrier();
            if c.iter().all(|&v| (v as usize) < n) {
                local.extend(self.mesh.ball(c[0]).iter().map(|&t| self.mesh.nodes(t)).filter(|x| split.touches(x)));
            }
        }
        local.sort_unstable();
        local.dedup();
        for split in &filling.splits {
            let (hit, mut keep): (Vec<[u32; 4]>, Vec<[u32; 4]>) = local.into_iter().partition(|x| split.touches(x));
            if hit.is_empty() {
                return false;
            }
            for t in hit.into_iter().flat_map(|x| split.cone(x)) {
                let q = t.map(at);
                if crate::predicates::orient_sign(&q[0], &q[1], &q[2], &q[3]) <= 0 {
                    return false;
                }
                keep.push(t);
            }
            local = keep;
        }
        true
    }

    /// Make a split of the recovery's on the meshed side: the tetrahedra that hold the split
    /// edge, or the one behind the split face, each replaced by its [`Split::cone`].
    fn split_behind(&mut self, split: &Split) -> Result<(), FrontError> {
        let old: Vec<Tet> = match *split {
            Split::Edge { ends: [a, b], .. } => self.mesh.around(a, b),
            Split::Face { nodes, .. } => {
                self.mesh.holder(crate::tetmesh::reversed(nodes)).map(|(t, _)| t).into_iter().collect()
            }
        };
        let new: Vec<[u32; 4]> = old.iter().flat_map(|&t| split.cone(self.mesh.nodes(t))).collect();
        self.stats.made += new.len();
        self.stats.removed += old.len();
        self.mesh.commit(&Cavity::open(old, new)).map(|_| ()).map_err(|e| self.internal(e))
    }

    /// Remove every tetrahedron with a node within `radius` of x: the front's own nodes there
    /// go, and the part to recover is bounded by the boundary and by faces made farther away.
    fn clear_ball(&mut self, x: &P, radius: f64) -> Result<(), FrontError> {
        let r2 = radius * radius;
        let mut tets: Vec<Tet> = (0..self.mesh.node_count() as u32)
            .filter(|&v| {
                let d = sub(&self.mesh.points[v as usize], x);
                dot(&d, &d) <= r2
            })
            .flat_map(|v| self.mesh.ball(v).to_vec())
            .collect();
        tets.sort_unstable();
        tets.dedup();
        if tets.is_empty() {
            return Ok(());
        }
        self.stats.cavities += 1;
        self.remove_tets(tets)
    }

    /// A live front face whose box meets the ball of `radius` about x.
    fn front_face_near(&self, x: &P, radius: f64) -> Option<u32> {
        let mut near = Vec::new();
        self.front.near(x.map(|c| c - radius), x.map(|c| c + radius), &mut near);
        near.first().copied()
    }

    /// The front faces joined to `start` across edges, with every face whose box meets the
    /// box of those and the faces joined to it, again and again: None past
    /// [`FrontOptions::recovery_faces`].
    fn closed_part(&mut self, start: u32) -> Option<Vec<u32>> {
        let mut part = vec![start];
        let mut inside: std::collections::HashSet<u32> = part.iter().copied().collect();
        let mut near = Vec::new();
        let mut i = 0;
        loop {
            while i < part.len() {
                if part.len() > self.opts.recovery_faces {
                    return None;
                }
                let n = self.front.face(part[i]).nodes;
                let (lo, hi) = crate::front::bbox(n.map(|v| &self.mesh.points[v as usize]));
                self.front.near(lo, hi, &mut near);
                for &g in &near {
                    let m = self.front.face(g).nodes;
                    if n.iter().filter(|v| m.contains(v)).count() >= 2 && inside.insert(g) {
                        part.push(g);
                    }
                }
                i += 1;
            }
            // Parts within the box: their faces and those joined to them.
            let (lo, hi) = part.iter().fold(([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]), |(lo, hi), &f| {
                let (a, b) = crate::front::bbox(self.front.face(f).nodes.map(|v| &self.mesh.points[v as usize]));
                ([0, 1, 2].map(|k| lo[k].min(a[k])), [0, 1, 2].map(|k| hi[k].max(b[k])))
            });
            self.front.near(lo, hi, &mut near);
            let before = part.len();
            part.extend(near.iter().copied().filter(|g| inside.insert(*g)));
            if part.len() == before {
                break;
            }
        }
        part.sort_unstable();
        Some(part)
    }

    /// Closure by a pocket: when the stuck face belongs to a small closed part of the front,
    /// fill it with the tetrahedra from one point that sees every face of it — a new point at
    /// the pocket's centre, or one of its nodes — whichever gives the best worst shape.
    fn fill_pocket(&mut self, start: u32) -> bool {
        let Some(pocket) = self.pocket(start) else { return false };
        let faces: Vec<[u32; 3]> = pocket.iter().map(|&f| self.front.face(f).nodes).collect();
        let mut nodes: Vec<u32> = faces.iter().flatten().copied().collect();
        nodes.sort_unstable();
        nodes.dedup();
        let shape = |x: &P, apex: Option<u32>| -> f64 {
            let mut worst = f64::INFINITY;
            for f in &faces {
                if apex.is_some_and(|a| f.contains(&a)) {
                    continue;
                }
                let [a, b, c] = f.map(|v| self.mesh.points[v as usize]);
                if !positive(&a, &b, &c, x) {
                    return -1.0;
                }
                worst = worst.min(mean_ratio([sub(&b, &a), sub(&c, &a), sub(x, &a)]));
            }
            worst
        };
        let mean =
            [0, 1, 2].map(|k| nodes.iter().map(|&v| self.mesh.points[v as usize][k]).sum::<f64>() / nodes.len() as f64);
        // The mean of the nodes may lie outside the pocket's kernel (a twisted pocket, like
        // Schönhardt's polyhedron): then look for the kernel's deepest point.
        let centre = if shape(&mean, None) > 0.0 {
            mean
        } else {
            crate::recovery::kernel_point(&self.mesh.points, &faces, mean)
        };
        let mut best = (shape(&centre, None), None);
        for &v in &nodes {
            let q = shape(&self.mesh.points[v as usize], Some(v));
            if q > best.0 {
                best = (q, Some(v));
            }
        }
        if !(best.0 > self.opts.pocket_shape) {
            return self.fill_pocket_greedily(&nodes);
        }
        let x = best.1.map_or(centre, |v| self.mesh.points[v as usize]);
        let (lo, hi) = nodes.iter().fold(([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]), |(lo, hi), &v| {
            let p = self.mesh.points[v as usize];
            ([0, 1, 2].map(|k| lo[k].min(p[k])), [0, 1, 2].map(|k| hi[k].max(p[k])))
        });
        let mut near = std::mem::take(&mut self.near);
        self.front.near_faces(lo, hi, &mut near);
        let fits = pocket
            .iter()
            .zip(&faces)
            .all(|(f, n)| best.1.is_some_and(|v| n.contains(&v)) || self.tet_fits(&near, *f, *n, best.1, &x));
        self.near = near;
        if !fits {
            return false;
        }
        let apex = match best.1 {
            Some(v) => v,
            None => self.add_node(centre),
        };
        for (f, nodes) in pocket.iter().zip(&faces) {
            if !nodes.contains(&apex) && self.front.face(*f).alive {
                // A refusal leaves the face on the front, to be met again.
                let _ = self.build(*f, *nodes, apex);
            }
        }
        self.stats.pockets += 1;
        true
    }

    /// A pocket that no one point sees whole (a fold of the front): fill it one tetrahedron at
    /// a time, each time the best positive one on its faces and nodes that fits, until it is
    /// closed. Every tetrahedron only uses the pocket's nodes, so what is left is always the
    /// rest of the pocket. False (with nothing built) when no first tetrahedron fits.
    fn fill_pocket_greedily(&mut self, nodes: &[u32]) -> bool {
        let (lo, hi) = nodes.iter().fold(([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]), |(lo, hi), &v| {
            let p = self.mesh.points[v as usize];
            ([0, 1, 2].map(|k| lo[k].min(p[k])), [0, 1, 2].map(|k| hi[k].max(p[k])))
        });
        let mut near = std::mem::take(&mut self.near);
        let mut built = 0;
        for _ in 0..4 * self.opts.pocket_faces {
            self.front.near_faces(lo, hi, &mut near);
            let faces: Vec<u32> =
                near.iter().filter(|f| f.nodes.iter().all(|v| nodes.contains(v))).map(|f| f.id).collect();
            if faces.is_empty() {
                break;
            }
            let mut best: Vec<(f64, u32, u32)> = Vec::new();
            for &f in &faces {
                let n = self.front.face(f).nodes;
                let [a, b, c] = n.map(|v| self.mesh.points[v as usize]);
                for &v in nodes {
                    if n.contains(&v) {
                        continue;
                    }
                    let q = self.mesh.points[v as usize];
                    let eta = mean_ratio([sub(&b, &a), sub(&c, &a), sub(&q, &a)]);
                    if eta > 0.0 {
                        best.push((eta, f, v));
                    }
                }
            }
            best.sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)).then(x.2.cmp(&y.2)));
            let pick = best.iter().find(|&&(_, f, v)| {
                let n = self.front.face(f).nodes;
                self.tet_fits(&near, f, n, Some(v), &self.mesh.points[v as usize])
            });
            let Some(&(_, f, v)) = pick else { break };
            let n = self.front.face(f).nodes;
            if !self.build(f, n, v) {
                break;
            }
            built += 1;
        }
        self.near = near;
        if built > 0 {
            self.stats.pockets += 1;
        }
        built > 0
    }

    /// The closed part of the front through face `start` when it has at most
    /// [`FrontOptions::pocket_faces`] faces: faces joined across edges, every edge used twice.
    fn pocket(&mut self, start: u32) -> Option<Vec<u32>> {
        let nodes = self.front.face(start).nodes;
        let p = nodes.map(|v| self.mesh.points[v as usize]);
        let c = [0, 1, 2].map(|k| (p[0][k] + p[1][k] + p[2][k]) / 3.0);
        let mut reach =
            [0, 1, 2].map(|k| (p[k][0] - c[0]).abs().max((p[k][1] - c[1]).abs()).max((p[k][2] - c[2]).abs()));
        reach.sort_by(f64::total_cmp);
        let mut reach = 2.0 * reach[2];
        let mut near = Vec::new();
        for _ in 0..4 {
            self.front.near(c.map(|x| x - reach), c.map(|x| x + reach), &mut near);
            let mut by_edge: std::collections::HashMap<(u32, u32), Vec<u32>> = std::collections::HashMap::new();
            for &f in &near {
                let n = self.front.face(f).nodes;
                for k in 0..3 {
                    let (a, b) = (n[k], n[(k + 1) % 3]);
                    by_edge.entry((a.min(b), a.max(b))).or_default().push(f);
                }
            }
            let mut seen = vec![start];
            let mut open = false;
            let mut i = 0;
            while i < seen.len() && seen.len() <= self.opts.pocket_faces {
                let n = self.front.face(seen[i]).nodes;
                for k in 0..3 {
                    let (a, b) = (n[k], n[(k + 1) % 3]);
                    let users = &by_edge[&(a.min(b), a.max(b))];
                    if users.len() != 2 {
                        open = true;
                        break;
                    }
                    for &u in users {
                        if !seen.contains(&u) {
                            seen.push(u);
                        }
                    }
                }
                if open {
                    break;
                }
                i += 1;
            }
            if seen.len() > self.opts.pocket_faces {
                return None;
            }
            if !open {
                seen.sort_unstable();
                return Some(seen);
            }
            reach *= 2.0;
        }
        None
    }

    /// The given nodes and the nodes of front faces near them.
    fn front_neighbours(&mut self, nodes: &[u32]) -> Vec<u32> {
        let mut out = nodes.to_vec();
        let mut near = std::mem::take(&mut self.near);
        for &v in nodes {
            let p = self.mesh.points[v as usize];
            let h = self.spacing_of(v);
            self.front.near_faces(p.map(|c| c - h), p.map(|c| c + h), &mut near);
            for f in &near {
                out.extend(f.nodes);
            }
        }
        self.near = near;
        out.sort_unstable();
        out.dedup();
        out
    }

    /// The grid made: live tetrahedra, and the points (unused ones dropped; the first
    /// `boundary` keep their numbers).
    /// The others are numbered in the order the tetrahedra, in slot order, first name them.
    pub fn finish(self, boundary: usize) -> (Vec<P>, Vec<[u32; 4]>, FrontStats) {
        let (all, tets) = self.mesh.into_parts();
        let mut map: Vec<Option<u32>> = (0..all.len()).map(|v| (v < boundary).then_some(v as u32)).collect();
        let mut points: Vec<P> = all[..boundary].to_vec();
        let tets = tets
            .iter()
            .map(|t| {
                t.map(|v| {
                    *map[v as usize].get_or_insert_with(|| {
                        points.push(all[v as usize]);
                        points.len() as u32 - 1
                    })
                })
            })
            .collect();
        (points, tets, self.stats)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::predicates::orient;

    /// The float filter agrees with the exact test where it answers: a triangle hinged on an
    /// edge or a node of the tetrahedron and folded away from it is apart; folded into it, or
    /// holding the opposite node, or being one of its faces, it is not said to be.
    #[test]
    fn separated_allows_shared_nodes_only_on_the_plane_of_their_face() {
        let (o, x, y, z) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
        let tet = [&o, &x, &y, &z];
        assert!(orient(&o, &x, &y, &z) > 0.0);
        let ids = [10, 11, 12, 13];
        let planes = outward_planes(tet);
        // Below the face o, x, y (z < 0), hinged on the edge o–x.
        let below = [0.3, 0.4, -0.2];
        assert!(separated(&planes, ids, [&o, &x, &below], [10, 11, 99]));
        assert!(apart(tet, ids, [&o, &x, &below], [10, 11, 99]));
        // Hinged on o only.
        let below2 = [0.5, -0.1, -0.3];
        assert!(separated(&planes, ids, [&o, &below2, &below], [10, 98, 99]));
        // Folded into the tetrahedron: not apart.
        let inside = [0.2, 0.2, 0.2];
        assert!(!separated(&planes, ids, [&o, &x, &inside], [10, 11, 99]));
        assert!(!apart(tet, ids, [&o, &x, &inside], [10, 11, 99]));
        // Holding the opposite node z, or being the face o, x, y itself.
        assert!(!separated(&planes, ids, [&o, &x, &z], [10, 11, 13]));
        assert!(!separated(&planes, ids, [&o, &y, &x], [10, 12, 11]));
        // A node on the plane but not shared (another id): not clearly outside.
        let on_plane = [0.3, 0.3, 0.0];
        assert!(!separated(&planes, ids, [&o, &x, &on_plane], [10, 11, 99]));
    }
}
