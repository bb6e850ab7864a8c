//! The advancing front of one face (Peraire et al. 1987; Löhner & Parikh 1988), on the surface.
//!
//! The front starts as the face's boundary — its loops' edge nodes, directed so that the face
//! lies to the left seen along the surface normal S_u × S_v (outer loops counter-clockwise in
//! (u, v), holes clockwise), with the two copies of a seam cancelling. A face with no boundary
//! left (a whole sphere or torus) starts from one seed triangle.
//!
//! Each step takes the shortest front edge ab, sets up the chart of its midpoint m (tangent plane
//! with axes e₁ = ab/|ab|, e₂ = n × e₁ towards the face), and places the ideal apex
//! c* = m + e₂·√(δ² − |ab|²/4) with δ the local spacing (clamped to [`FrontOptions::grading`]
//! times |ab| so that the triangle stays well shaped), projected on the surface. A front node
//! near c* is preferred to a new node. A candidate is accepted when, in the chart, c is left of
//! ab, the new edges cross no front edge, no front node lies inside abc, and the 3-D triangle
//! agrees with the surface normal. The front then loses ab and gains or cancels ac and cb. An
//! edge that finds no candidate is retried later with a wider search; the face fails (with its
//! position) when nothing advances. Every threshold is a field of [`FrontOptions`].

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use geometry::nurbs::SurfaceProjector;
use geometry::{Aabb, Model, Point3, Surface, Vector3};
use nalgebra::{Matrix2, Vector2};
use robust::{orient2d, Coord};
use rstar::primitives::{GeomWithData, Rectangle};
use rstar::{RTree, AABB};
use sizing::SizingField;

use crate::edges::EdgeNodes;
use crate::{SurfaceError, SurfaceOptions};

/// A triangulated face: its local nodes (with the global id of boundary nodes) and triangles
/// (counter-clockwise about S_u × S_v).
#[derive(Clone, Debug, Default)]
pub struct FaceGrid {
    /// Local node coordinates.
    pub points: Vec<Point3>,
    /// Global node of each local node (None: created inside the face).
    pub global: Vec<Option<u32>>,
    /// Triangles in local nodes.
    pub triangles: Vec<[u32; 3]>,
    /// Edge swaps made by the improvement's rounds.
    pub swaps: usize,
    /// The area of the surface its triangles cover ([`crate::covered`]), against their own flat
    /// area that falls short of it by the chordal deficit.
    pub covered: crate::covered::Covered,
}

/// The front's thresholds (one tuning struct): the defaults are the values every test,
/// example and benchmark of this repository runs with. Distances in δ are fractions of the
/// metric side asked of the triangle (1 clamped by [`FrontOptions::grading`]), measured in the
/// metric of the field at the base edge's midpoint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrontOptions {
    /// The side δ asked of a triangle (metric units) is 1 kept within these factors of its base
    /// edge's metric length ℓ, so that the triangle stays shaped and the grid grades by at most
    /// this much per row. The first must not exceed the second. Default (0.6, 1.6).
    pub grading: (f64, f64),
    /// Front edges and nodes are searched within (this + the base edge's failures)·δ of the base
    /// edge's midpoint, at the metric's longest spacing, plus the edge's length: a failure
    /// widens the search. Default 2.
    pub reach: f64,
    /// Front nodes within this many δ of the ideal apex are tried first, nearest first.
    /// Default 0.7.
    pub near_apex: f64,
    /// The ideal apex, projected on the surface from the base edge's parameters, is projected
    /// afresh when that lands farther than this many δ from it, and is a candidate only within
    /// this many δ. Default 0.5.
    pub projection: f64,
    /// A new node is tried only while the base edge has failed fewer than this many times; after
    /// that only existing front nodes are. Default 3.
    pub new_node_fails: u8,
    /// A new node must lie farther than this many δ from every nearby front node. Default 0.5.
    pub node_clearance: f64,
    /// A new node must lie farther than this many δ from every nearby front edge. Default 0.35.
    pub edge_clearance: f64,
    /// A triangle is accepted only when the cosine of the angle between its normal and the
    /// base edge's surface normal exceeds this. Default 0.3 (within about 73°).
    pub facing: f64,
    /// Front edges whose nodes' normals make a cosine below this with the base edge's normal
    /// are not in its chart (the far side of a thin or closed surface); edges turned less stay
    /// in as obstacles. Default −0.1 (about 96°: past a right angle, since blocking a candidate
    /// is safe and overlooking an edge is not).
    pub normal_filter: f64,
    /// Attempts per front edge before it is given up (the face fails when nothing advances).
    /// Default 6.
    pub max_fails: u8,
    /// A face is refused when the surface normal turns across one of its boundary segments by
    /// more than the angle of this cosine: as the turn nears 180° no chart of the segment holds
    /// both of its ends' tangent planes (a semicircle's chord, its normals opposite, runs along
    /// them). Default −0.94 (about 160°: a circle of three segments, 120° each, still meshes).
    pub coarse_turn: f64,
    /// Triangles a face draws at a time from the model's shared budget
    /// ([`crate::SurfaceOptions::max_triangles`]): one atomic update per this many triangles,
    /// and the budget's granularity per face. Default 1024.
    pub budget_step: usize,
    /// A face stops with [`SurfaceError::Stuck`] at this many times the triangles its area
    /// holds at its shortest front edge (or at the field's Δs_min, where a model edge is shorter
    /// still), and 64 a front edge, plus 10 000 (a front that passes through itself keeps making
    /// triangles over the same area). Default 16.
    pub runaway: f64,
    /// A pole of the parameterisation is an apex (it gets a fan of triangles first, since a
    /// chart cannot see around it) when the normals at eight points round it make a cosine
    /// below this with the first of them. Default 0.95 (about 18°).
    pub apex_turn: f64,
    /// An apex's fan grows rings one spacing apart until a ring has at least this many nodes:
    /// beyond it a front edge's chart sees a small enough part of the way round. Default 16.
    pub rim_nodes: usize,
}

impl Default for FrontOptions {
    fn default() -> FrontOptions {
        FrontOptions {
            grading: (0.6, 1.6),
            reach: 2.0,
            near_apex: 0.7,
            projection: 0.5,
            new_node_fails: 3,
            node_clearance: 0.5,
            edge_clearance: 0.35,
            facing: 0.3,
            normal_filter: -0.1,
            max_fails: 6,
            coarse_turn: -0.94,
            budget_step: 1024,
            runaway: 16.0,
            apex_turn: 0.95,
            rim_nodes: 16,
        }
    }
}

type EdgeBox = GeomWithData<Rectangle<[f64; 3]>, u32>;

pub(crate) struct Node {
    pub p: Point3,
    pub u: f64,
    pub v: f64,
    pub n: Vector3,
    pub global: Option<u32>,
}

struct FrontEdge {
    a: u32,
    b: u32,
    alive: bool,
    fails: u8,
}

/// Unit normal of the surface at (u, v) (a nudge inside the domain at a pole).
pub(crate) fn normal_at(s: &Surface, u: f64, v: f64) -> Vector3 {
    let ((u0, u1), (v0, v1)) = s.domain();
    let (uc, vc) = (0.5 * (u0 + u1), 0.5 * (v0 + v1));
    for nudge in [0.0, 1e-6, 1e-4, 1e-2] {
        if let Some(n) = s.normal(u + (uc - u) * nudge, v + (vc - v) * nudge) {
            if n.iter().all(|c| c.is_finite()) && n.norm() > 0.0 {
                return n.normalize();
            }
        }
    }
    Vector3::z()
}

/// The refusal of a face whose boundary is too coarse for its curvature: the first segment
/// over which the normal turns past [`FrontOptions::coarse_turn`], its ends and the turn.
fn coarse_segment(front: &Front) -> Option<String> {
    let mut edges: Vec<(u32, u32)> = front.map.keys().copied().collect();
    edges.sort_unstable();
    edges.into_iter().find_map(|(a, b)| {
        let (na, nb) = (&front.nodes[a as usize], &front.nodes[b as usize]);
        let turn = na.n.dot(&nb.n);
        (turn < front.opts.coarse_turn).then(|| {
            format!(
                "a boundary segment from ({:.6e}, {:.6e}, {:.6e}) to ({:.6e}, {:.6e}, {:.6e}), {:.4e} long, spans a turn of the surface normal of {:.0}°: the spacing there is too coarse for the face's curvature — give its faces a curvature source (`[[source]] kind = \"surface\"`, `curvature_angle = 15`) or a smaller `[sizing] max_spacing`",
                na.p.x,
                na.p.y,
                na.p.z,
                nb.p.x,
                nb.p.y,
                nb.p.z,
                (nb.p - na.p).norm(),
                turn.clamp(-1.0, 1.0).acos().to_degrees()
            )
        })
    })
}

/// Why a front stopped early.
enum Stop {
    /// Edges left (count) and where.
    Stuck(usize, Point3),
    /// The model's triangle budget ran out.
    Budget,
}

/// The model's triangle budget, shared by the faces meshed in parallel, and whether the stage
/// has already failed on some face (the others then stop: the grid will not be made).
#[derive(Debug)]
pub struct Budget {
    left: AtomicUsize,
    failed: AtomicBool,
}

impl Budget {
    /// A budget of `triangles`.
    pub fn new(triangles: usize) -> Budget {
        Budget { left: AtomicUsize::new(triangles), failed: AtomicBool::new(false) }
    }

    /// Take `n`; false when the budget does not hold them or the stage has failed.
    fn draw(&self, n: usize) -> bool {
        !self.failed() && self.left.fetch_update(Ordering::Relaxed, Ordering::Relaxed, |b| b.checked_sub(n)).is_ok()
    }

    /// The stage has failed on a face.
    pub fn fail(&self) {
        self.failed.store(true, Ordering::Relaxed);
    }

    fn failed(&self) -> bool {
        self.failed.load(Ordering::Relaxed)
    }
}

pub(crate) struct Front<'a> {
    pub surface: &'a Surface,
    pub proj: SurfaceProjector<'a>,
    pub field: &'a SizingField,
    pub nodes: Vec<Node>,
    edges: Vec<FrontEdge>,
    map: HashMap<(u32, u32), u32>,
    tree: RTree<EdgeBox>,
    heap: BinaryHeap<Reverse<(u8, u64, u32)>>,
    pub triangles: Vec<[u32; 3]>,
    /// The thresholds.
    opts: FrontOptions,
}

impl<'a> Front<'a> {
    fn new(surface: &'a Surface, field: &'a SizingField, opts: FrontOptions) -> Self {
        Front {
            surface,
            proj: SurfaceProjector::new(surface),
            field,
            opts,
            nodes: Vec::new(),
            edges: Vec::new(),
            map: HashMap::new(),
            tree: RTree::new(),
            heap: BinaryHeap::new(),
            triangles: Vec::new(),
        }
    }

    fn add_node(&mut self, p: Point3, global: Option<u32>, guess: Option<(f64, f64)>) -> u32 {
        let f = match guess {
            Some((u, v)) => self.proj.project_from(&p, u, v),
            None => self.proj.project(&p),
        };
        let n = normal_at(self.surface, f.u, f.v);
        // Boundary nodes keep their exact position; new nodes lie on the surface.
        let p = if global.is_some() { p } else { f.point };
        self.nodes.push(Node { p, u: f.u, v: f.v, n, global });
        (self.nodes.len() - 1) as u32
    }

    fn edge_box(&self, k: u32) -> EdgeBox {
        let e = &self.edges[k as usize];
        let (p, q) = (self.nodes[e.a as usize].p, self.nodes[e.b as usize].p);
        GeomWithData::new(
            Rectangle::from_corners(
                [p.x.min(q.x), p.y.min(q.y), p.z.min(q.z)],
                [p.x.max(q.x), p.y.max(q.y), p.z.max(q.z)],
            ),
            k,
        )
    }

    /// Add the front edge a→b, or cancel b→a when it is on the front.
    fn push_edge(&mut self, a: u32, b: u32) {
        if a == b {
            return;
        }
        if let Some(&k) = self.map.get(&(b, a)) {
            self.kill(k);
            return;
        }
        let k = self.edges.len() as u32;
        self.edges.push(FrontEdge { a, b, alive: true, fails: 0 });
        self.map.insert((a, b), k);
        let bx = self.edge_box(k);
        self.tree.insert(bx);
        self.queue(k);
    }

    fn queue(&mut self, k: u32) {
        let e = &self.edges[k as usize];
        let len = (self.nodes[e.a as usize].p - self.nodes[e.b as usize].p).norm();
        self.heap.push(Reverse((e.fails, len.to_bits(), k)));
    }

    fn kill(&mut self, k: u32) {
        let bx = self.edge_box(k);
        let e = &mut self.edges[k as usize];
        e.alive = false;
        self.map.remove(&(e.a, e.b));
        self.tree.remove(&bx);
    }

    fn alive(&self) -> usize {
        self.map.len()
    }

    /// Run the front until it is empty or stuck, or the model's triangle budget (shared by
    /// every face, drawn from in steps of [`FrontOptions::budget_step`]) runs out.
    fn run(&mut self, max_triangles: usize, budget: &Budget) -> Result<(), Stop> {
        // Each step either makes a triangle or counts a failure of one edge: a front that keeps
        // growing without closing (it cannot happen on a valid face) stops at the budget.
        let max_steps = 64 * (self.edges.len() + 1000) + 50_000_000;
        let mut steps = 0usize;
        while let Some(Reverse((fails, _, k))) = self.heap.pop() {
            steps += 1;
            if steps > max_steps || self.triangles.len() > max_triangles {
                break;
            }
            // Another face has failed: stop here too.
            if steps.is_multiple_of(4096) && budget.failed() {
                return Err(Stop::Budget);
            }

            let e = &self.edges[k as usize];
            if !e.alive || e.fails != fails {
                continue;
            }
            let (a, b) = (e.a, e.b);
            if let Some(c) = self.advance(a, b, fails) {
                let step = self.opts.budget_step;
                if self.triangles.len().is_multiple_of(step) && !budget.draw(step) {
                    return Err(Stop::Budget);
                }
                self.kill(k);
                self.triangles.push([a, b, c]);
                self.push_edge(a, c);
                self.push_edge(c, b);
            } else {
                let e = &mut self.edges[k as usize];
                e.fails += 1;
                if e.fails < self.opts.max_fails {
                    self.queue(k);
                }
            }
        }
        if self.alive() > 0 && self.triangles.len() <= max_triangles {
            self.close_pockets();
        }
        if self.alive() == 0 {
            Ok(())
        } else {
            let k = *self.map.values().min().unwrap();
            Err(Stop::Stuck(self.alive(), self.nodes[self.edges[k as usize].a as usize].p))
        }
    }

    /// The last resort ([`crate::ears`]): each pocket left on the front — a cycle of its
    /// edges — cut into triangles in the parameter plane where it is a simple polygon there.
    /// Pockets that are not (or a front that is not a set of cycles) stay open.
    fn close_pockets(&mut self) {
        let mut next: HashMap<u32, (u32, u32)> = HashMap::new();
        for (&(a, b), &k) in &self.map {
            if next.insert(a, (b, k)).is_some() {
                return; // Two front edges leave one node: a pinched front.
            }
        }
        let mut starts: Vec<u32> = next.keys().copied().collect();
        starts.sort_unstable();
        let mut done: std::collections::HashSet<u32> = std::collections::HashSet::new();
        for s in starts {
            if done.contains(&s) {
                continue;
            }
            let (mut cycle, mut edges, mut v) = (Vec::new(), Vec::new(), s);
            while let Some(&(w, k)) = next.get(&v) {
                if !done.insert(v) {
                    break;
                }
                cycle.push(v);
                edges.push(k);
                v = w;
            }
            if v != s {
                continue;
            }
            let uv: Vec<Coord<f64>> =
                cycle.iter().map(|&v| Coord { x: self.nodes[v as usize].u, y: self.nodes[v as usize].v }).collect();
            let p: Vec<Point3> = cycle.iter().map(|&v| self.nodes[v as usize].p).collect();
            // The unmeshed side is on the left of the front's edges: counter-clockwise in (u, v)
            // where S_u × S_v is the nodes' normal, which `normal_at` makes it.
            if let Some(tris) = crate::ears::clip(&uv, &p) {
                for k in edges {
                    self.kill(k);
                }
                self.triangles.extend(tris.iter().map(|t| t.map(|i| cycle[i])));
            }
        }
    }

    /// The front edges within `reach` of m (other than a–b, and facing the chart's normal n
    /// within a right angle), sorted, and their nodes other than a and b.
    fn near_front(&self, a: u32, b: u32, m: &Point3, n: &Vector3, reach: f64) -> (Vec<(u32, u32)>, Vec<u32>) {
        let env = AABB::from_corners([m.x - reach, m.y - reach, m.z - reach], [m.x + reach, m.y + reach, m.z + reach]);
        let mut near: Vec<(u32, u32)> = Vec::new();
        for bx in self.tree.locate_in_envelope_intersecting(&env) {
            let e = &self.edges[bx.data as usize];
            if (e.a, e.b) == (a, b) {
                continue;
            }
            // The other side of a thin or closed surface is not in this chart; edges turned by
            // less than a right angle stay in it (as obstacles, even if distorted: blocking a
            // candidate is safe, overlooking an edge is not).
            let filter = self.opts.normal_filter;
            if self.nodes[e.a as usize].n.dot(n) < filter || self.nodes[e.b as usize].n.dot(n) < filter {
                continue;
            }
            near.push((e.a, e.b));
        }
        near.sort_unstable();
        let mut verts: Vec<u32> = near.iter().flat_map(|&(p, q)| [p, q]).filter(|&v| v != a && v != b).collect();
        verts.sort_unstable();
        verts.dedup();
        (near, verts)
    }

    /// The apex of a triangle on front edge a→b: an existing node or a new one.
    fn advance(&mut self, a: u32, b: u32, fails: u8) -> Option<u32> {
        let (pa, pb) = (self.nodes[a as usize].p, self.nodes[b as usize].p);
        let ab = pb - pa;
        let len = ab.norm();
        let m = nalgebra::center(&pa, &pb);
        let mut n = self.nodes[a as usize].n + self.nodes[b as usize].n;
        if n.norm() < 1e-12 {
            n = self.nodes[a as usize].n;
        }
        let n = n.normalize();
        let e1 = (ab - n * n.dot(&ab)).normalize();
        if !e1.iter().all(|c| c.is_finite()) {
            // The edge runs along the normal: no chart holds it (a segment across a turn of
            // the surface that [`coarse_segment`] lets through). No apex from here.
            return None;
        }
        let e2 = n.cross(&e1);
        let chart = |p: &Point3| -> Coord<f64> {
            let d = p - m;
            Coord { x: d.dot(&e1), y: d.dot(&e2) }
        };
        let (ca, cb) = (chart(&pa), chart(&pb));
        // The metric at m, M = RᵀR with R = M^½, and its restriction to the chart,
        // G = [Re₁ Re₂]ᵀ[Re₁ Re₂]. Distances below are metric lengths |R(p − q)|; the ideal apex
        // makes abc equilateral in G: at metric height √(δ² − ℓ²/4) from the middle of ab, along
        // the G-unit vector G-orthogonal to ab on its left (rot90(G·w) for w = b − a).
        let size = self.field.size(&m);
        let root = size.metric_root();
        let (r1, r2) = (root * e1, root * e2);
        let g = Matrix2::new(r1.dot(&r1), r1.dot(&r2), r1.dot(&r2), r2.dot(&r2));
        let w = Vector2::new(cb.x - ca.x, cb.y - ca.y);
        let ell = w.dot(&(g * w)).sqrt();
        let gw = g * w;
        let across = Vector2::new(-gw.y, gw.x);
        let across = across / across.dot(&(g * across)).sqrt();
        let opts = self.opts;
        // δ, the metric side asked (1), clamped to the grading's factors of ℓ so that the
        // triangle stays shaped.
        let delta = 1f64.clamp(opts.grading.0 * ell, opts.grading.1 * ell);
        let height = (delta * delta - 0.25 * ell * ell).max(0.0).sqrt();
        let apex = Vector2::new(0.5 * (ca.x + cb.x), 0.5 * (ca.y + cb.y)) + across * height;
        let ideal = m + e1 * apex.x + e2 * apex.y;
        let metric = |d: Vector3| size.length(&d);
        let to_metric = |p: &Point3| Point3::from(root * (p - m));
        // Nearby front edges and nodes: within the search's metric reach, in model units at the
        // metric's longest spacing.
        let longest = size.spacing.max(size.secondary);
        let reach = (opts.reach + fails as f64) * delta * longest + len;
        let (near, verts) = self.near_front(a, b, &m, &n, reach);
        let valid = |c: Coord<f64>, pc: &Point3, cid: Option<u32>, nodes: &[Node]| -> bool {
            if orient2d(ca, cb, c) <= 0.0 {
                return false;
            }
            let tn = (pb - pa).cross(&(pc - pa));
            if tn.dot(&n) <= opts.facing * tn.norm() {
                return false;
            }
            for &(p, q) in &near {
                let shares = |x: u32| Some(x) == cid || x == a || x == b;
                let (cp, cq) = (chart(&nodes[p as usize].p), chart(&nodes[q as usize].p));
                // New edges a–c and c–b against front edge p–q.
                for (s, t, sid) in [(ca, c, a), (c, cb, b)] {
                    let touching = p == sid || q == sid || Some(p) == cid || Some(q) == cid;
                    if !touching && crosses(s, t, cp, cq) {
                        return false;
                    }
                    if touching && !(shares(p) && shares(q)) {
                        // Sharing one end: the other end must not lie on the new edge.
                        let other = if p == sid || Some(p) == cid { cq } else { cp };
                        if on_segment(s, t, other) {
                            return false;
                        }
                    }
                }
            }
            for &v in &verts {
                if Some(v) == cid {
                    continue;
                }
                let cv = chart(&nodes[v as usize].p);
                if orient2d(ca, cb, cv) > 0.0 && orient2d(cb, c, cv) > 0.0 && orient2d(c, ca, cv) > 0.0 {
                    return false;
                }
                // Nor on a new edge (a T-junction).
                if on_segment(ca, c, cv) || on_segment(c, cb, cv) {
                    return false;
                }
            }
            true
        };
        // Shape in the metric: 4√3·area / Σ side², 1 for an equilateral triangle.
        let (qa, qb) = (to_metric(&pa), to_metric(&pb));
        let quality = |pc: &Point3| -> f64 {
            let qc = to_metric(pc);
            let (x, y, z) = ((qb - qa).norm_squared(), (qc - qb).norm_squared(), (qa - qc).norm_squared());
            let area = (qb - qa).cross(&(qc - qa)).norm() * 0.5;
            4.0 * 3f64.sqrt() * area / (x + y + z)
        };
        // 1. Front nodes near the ideal point, nearest first.
        let mut close: Vec<(f64, u32)> = verts
            .iter()
            .map(|&v| (metric(self.nodes[v as usize].p - ideal), v))
            .filter(|(d, _)| *d < opts.near_apex * delta)
            .collect();
        close.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        for &(_, v) in &close {
            let pv = self.nodes[v as usize].p;
            if valid(chart(&pv), &pv, Some(v), &self.nodes) {
                return Some(v);
            }
        }
        // 2. A new node at the ideal point, on the surface, not too near the front.
        let (ua, va) = (self.nodes[a as usize].u, self.nodes[a as usize].v);
        let mut f = self.proj.project_from(&ideal, ua, va);
        if metric(f.point - ideal) > opts.projection * delta {
            f = self.proj.project(&ideal);
        }
        let pc = f.point;
        if metric(pc - ideal) < opts.projection * delta && fails < opts.new_node_fails {
            let cc = chart(&pc);
            let qc = to_metric(&pc);
            let clear = verts.iter().all(|&v| metric(self.nodes[v as usize].p - pc) > opts.node_clearance * delta)
                && near.iter().all(|&(p, q)| {
                    let (qp, qq) = (to_metric(&self.nodes[p as usize].p), to_metric(&self.nodes[q as usize].p));
                    Aabb::segment_distance(&qc, &qp, &qq) > opts.edge_clearance * delta
                });
            if clear && valid(cc, &pc, None, &self.nodes) {
                let nn = normal_at(self.surface, f.u, f.v);
                self.nodes.push(Node { p: pc, u: f.u, v: f.v, n: nn, global: None });
                return Some((self.nodes.len() - 1) as u32);
            }
        }
        // 3. Any front node, best triangle first.
        let mut all: Vec<(f64, u32)> = verts.iter().map(|&v| (-quality(&self.nodes[v as usize].p), v)).collect();
        all.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        for &(_, v) in &all {
            let pv = self.nodes[v as usize].p;
            if valid(chart(&pv), &pv, Some(v), &self.nodes) {
                return Some(v);
            }
        }
        None
    }
}

/// A node within this fraction of an edge's length from it lies on it: chart coordinates are
/// projections, so nodes collinear in model space (a straight boundary's) are collinear in the
/// chart only up to rounding, and an exact test would let a new edge run through one.
const ON_SEGMENT: f64 = 1e-9;

/// Proper crossing of segments s–t and p–q (exact orientation tests on the chart coordinates).
fn crosses(s: Coord<f64>, t: Coord<f64>, p: Coord<f64>, q: Coord<f64>) -> bool {
    let (d1, d2) = (orient2d(s, t, p), orient2d(s, t, q));
    let (d3, d4) = (orient2d(p, q, s), orient2d(p, q, t));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0)) {
        return true;
    }
    // Touching or collinear overlaps count as crossing too.
    (d1 == 0.0 && on_segment(s, t, p))
        || (d2 == 0.0 && on_segment(s, t, q))
        || (d3 == 0.0 && on_segment(p, q, s))
        || (d4 == 0.0 && on_segment(p, q, t))
}

/// x lies on segment s–t (collinear and between the ends, ends excluded).
fn on_segment(s: Coord<f64>, t: Coord<f64>, x: Coord<f64>) -> bool {
    let len2 = (t.x - s.x).powi(2) + (t.y - s.y).powi(2);
    // |orient2d| is twice the triangle's area: the node's distance from the line times the
    // length.
    if orient2d(s, t, x).abs() > ON_SEGMENT * len2 {
        return false;
    }
    let dot = (x.x - s.x) * (t.x - s.x) + (x.y - s.y) * (t.y - s.y);
    dot > 0.0 && dot < len2
}

/// Triangulate face `f` of `model` from its loops' `nodes`, drawing its triangles from
/// `budget`, with the front's and the improvement's thresholds of `options`.
pub fn mesh_face(
    model: &Model,
    f: usize,
    nodes: &EdgeNodes,
    field: &SizingField,
    budget: &Budget,
    options: &SurfaceOptions,
) -> Result<FaceGrid, SurfaceError> {
    let face = &model.faces[f];
    let mut front = Front::new(&face.surface, field, options.front);
    let mut local: HashMap<u32, u32> = HashMap::new();
    let size = model.bbox().diagonal();
    if !(face.area > 1e-14 * size * size) {
        return Err(SurfaceError::Geometry {
            face: f + 1,
            message: format!("the face has zero area ({:e})", face.area),
        });
    }
    // The loops as cycles of global nodes; consecutive coedges must meet.
    let mut cycles: Vec<Vec<u32>> = Vec::new();
    for (li, l) in face.loops.iter().enumerate() {
        let mut cycle: Vec<u32> = Vec::new();
        for (ci, c) in l.coedges.iter().enumerate() {
            let list = &nodes.edges[c.edge.index()];
            let seq: Vec<u32> = if c.same_sense {
                list.iter().map(|x| x.0).collect()
            } else {
                list.iter().rev().map(|x| x.0).collect()
            };
            if let (Some(&last), Some(&first)) = (cycle.last(), seq.first()) {
                if last != first {
                    let p = nodes.points[last as usize];
                    return Err(SurfaceError::Geometry {
                        face: f + 1,
                        message: format!(
                            "loop {} is open: coedge {} does not start where coedge {ci} ends, at ({:.6e}, {:.6e}, {:.6e})",
                            li + 1,
                            ci + 1,
                            p.x,
                            p.y,
                            p.z
                        ),
                    });
                }
            }
            for id in seq {
                if cycle.last() != Some(&id) {
                    cycle.push(id);
                }
            }
        }
        if cycle.len() > 1 && cycle.first() == cycle.last() {
            cycle.pop();
        } else if cycle.len() > 1 {
            return Err(SurfaceError::Geometry {
                face: f + 1,
                message: format!("loop {} is open: it does not end where it starts", li + 1),
            });
        }
        if cycle.len() < 2 && !l.coedges.iter().all(|c| model.edges[c.edge.index()].degenerate) {
            return Err(SurfaceError::Geometry {
                face: f + 1,
                message: format!("loop {} has fewer than two nodes", li + 1),
            });
        }
        cycles.push(cycle);
    }
    for cycle in &cycles {
        for &g in cycle {
            if let std::collections::hash_map::Entry::Vacant(slot) = local.entry(g) {
                slot.insert(front.add_node(nodes.points[g as usize], Some(g), None));
            }
        }
    }
    for cycle in &cycles {
        let n = cycle.len();
        if n < 2 {
            continue;
        }
        for i in 0..n {
            let (a, b) = (local[&cycle[i]], local[&cycle[(i + 1) % n]]);
            front.push_edge(a, b);
        }
    }
    // Apices (poles where the normal turns, like a cone's tip) get a fan of triangles first: the
    // charts of the front cannot see around them.
    for l in &face.loops {
        for c in &l.coedges {
            let e = &model.edges[c.edge.index()];
            if e.degenerate {
                let apex = local[&e.vertices[0].0];
                apex_fan(&mut front, apex, &c.pcurve);
            }
        }
    }
    if front.alive() == 0 {
        seed(&mut front);
    }
    if let Some(message) = coarse_segment(&front) {
        return Err(SurfaceError::Geometry { face: f + 1, message });
    }
    // A front that passes through itself keeps making triangles over the same area: stop it at
    // `runaway` times the count the face's area allows at its shortest front edge, or at the
    // field's least spacing Δs_min where an edge of the model is shorter still (triangles below
    // Δs_min only grade away from such edges: 64 a front edge), plus 10 000.
    let shortest = front
        .map
        .keys()
        .map(|&(a, b)| (front.nodes[a as usize].p - front.nodes[b as usize].p).norm())
        .fold(f64::INFINITY, f64::min);
    let h = shortest.max(field.bounds().min);
    let max_triangles = if h.is_finite() && h > 0.0 {
        let graded = 64 * front.alive();
        (options.front.runaway * face.area / (0.433 * h * h)).min(1e9) as usize + graded + 10_000
    } else {
        usize::MAX
    };
    front.run(max_triangles, budget).map_err(|s| match s {
        Stop::Stuck(open, p) => SurfaceError::Stuck { face: f + 1, open, x: p.x, y: p.y, z: p.z },
        Stop::Budget => SurfaceError::TooLarge { place: format!("the budget ran out on face {}", f + 1) },
    })?;
    let mut grid = FaceGrid {
        points: front.nodes.iter().map(|n| n.p).collect(),
        global: front.nodes.iter().map(|n| n.global).collect(),
        triangles: std::mem::take(&mut front.triangles),
        swaps: 0,
        covered: Default::default(),
    };
    grid.swaps = crate::improve::improve(&mut front, &mut grid, &options.improve);
    grid.covered = crate::covered::covered(model, &front, &grid.triangles, &crate::covered::rims(face, nodes, &local));
    Ok(grid)
}

/// A side of the parameter domain is a pole when all of it lies within this many local
/// spacings of the apex (it is one point, to the surface's own accuracy).
const POLE: f64 = 1e-3;

/// If the pole along `pcurve` (a collapsed side of the parameter domain) is an apex — the normal
/// turns around it — surround it by a fan of triangles at one local spacing and put the fan's
/// rim on the front.
fn apex_fan(front: &mut Front, apex: u32, pcurve: &geometry::Curve) {
    let (t0, t1) = pcurve.range();
    let (q0, q1) = (pcurve.point(t0), pcurve.point(t1));
    let ((_, _), (v0, v1)) = front.surface.domain();
    let ((du0, du1), _) = front.surface.domain();
    // A pole is a side v = const (u varies along the pcurve).
    if (q0.y - q1.y).abs() > 1e-9 * (v1 - v0) || (q0.x - q1.x).abs() < 1e-9 * (du1 - du0) {
        return;
    }
    let vp = q0.y;
    let inward = if (vp - v0).abs() < (vp - v1).abs() { 1.0 } else { -1.0 };
    let pa = front.nodes[apex as usize].p;
    // A pole collapses the whole side to the apex: a collapsed edge elsewhere (a sliver edge of
    // the file on a cylinder's side, its pcurve a short piece of v = const) is no pole, and the
    // fan's rings round the full u range would cross the face.
    let h = front.field.size(&pa).spacing;
    if (0..=16).any(|i| (front.surface.point(du0 + (du1 - du0) * i as f64 / 16.0, vp) - pa).norm() > POLE * h) {
        return;
    }
    // The fan's rings go all the way round: a face that is a sector of the cone (its pole's
    // pcurve spans part of u, edges from the apex bound the rest) would be crossed by them.
    if (q1.x - q0.x).abs() < (1.0 - 1e-6) * (du1 - du0) {
        return;
    }
    let normals: Vec<Vector3> = (0..8)
        .map(|i| normal_at(front.surface, du0 + (du1 - du0) * (i as f64 + 0.5) / 8.0, vp + inward * 1e-3 * (v1 - v0)))
        .collect();
    let turns = normals.iter().any(|n| n.dot(&normals[0]) < front.opts.apex_turn);
    if !turns {
        return;
    }
    // Rings at distances h, 2h, … from the apex (h the spacing there), each with about
    // circumference/h nodes, until a ring has `rim_nodes`: beyond it a front edge's chart sees a
    // small enough part of the way around. The rings are joined by strips of triangles.
    let mean_distance = |front: &Front, dv: f64| -> f64 {
        (0..8)
            .map(|i| (front.surface.point(du0 + (du1 - du0) * i as f64 / 8.0, vp + inward * dv) - pa).norm())
            .sum::<f64>()
            / 8.0
    };
    let half = 0.5 * (v1 - v0);
    let mut rings: Vec<Vec<u32>> = vec![vec![apex]];
    for j in 1..=64 {
        let target = h * j as f64;
        if mean_distance(front, half) < 1.5 * target {
            break;
        }
        let (mut lo, mut hi) = (0.0, half);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if mean_distance(front, mid) < target {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let v = vp + inward * 0.5 * (lo + hi);
        let circumference: f64 = (0..64)
            .map(|i| {
                let a = front.surface.point(du0 + (du1 - du0) * i as f64 / 64.0, v);
                let b = front.surface.point(du0 + (du1 - du0) * (i + 1) as f64 / 64.0, v);
                (b - a).norm()
            })
            .sum();
        let k = ((circumference / h).round() as usize).clamp(3, 256);
        let ring: Vec<u32> = (0..k)
            .map(|i| {
                let u = du0 + (du1 - du0) * i as f64 / k as f64;
                let p = front.surface.point(u, v);
                front.add_node(p, None, Some((u, v)))
            })
            .collect();
        rings.push(ring);
        if k >= front.opts.rim_nodes {
            break;
        }
    }
    if rings.len() < 2 {
        return;
    }
    // Orientation: the patch must face like the surface.
    let r1 = &rings[1];
    let (p1, p2) = (front.nodes[r1[0] as usize].p, front.nodes[r1[1] as usize].p);
    let n = front.nodes[r1[0] as usize].n + front.nodes[r1[1] as usize].n;
    let forward = (p1 - pa).cross(&(p2 - pa)).dot(&n) > 0.0;
    let mut tris: Vec<[u32; 3]> = Vec::new();
    for w in rings.windows(2) {
        let (inner, outer) = (&w[0], &w[1]);
        let (ni, no) = (inner.len(), outer.len());
        // Walk both rings by their fraction of a turn, joining the nearer next node.
        let (mut i, mut o) = (0usize, 0usize);
        while i < ni || o < no {
            let fi = (i + 1) as f64 / ni as f64;
            let fo = (o + 1) as f64 / no as f64;
            let (a, b) = (inner[i % ni], outer[o % no]);
            if o < no && (i >= ni || fo <= fi) {
                let c = outer[(o + 1) % no];
                tris.push([a, b, c]);
                o += 1;
            } else {
                let c = inner[(i + 1) % ni];
                if ni > 1 {
                    tris.push([a, b, c]);
                }
                i += 1;
            }
        }
    }
    for t in tris {
        let t = if forward { t } else { [t[0], t[2], t[1]] };
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            continue;
        }
        front.triangles.push(t);
        front.push_edge(t[1], t[0]);
        front.push_edge(t[2], t[1]);
        front.push_edge(t[0], t[2]);
    }
}

/// A seed triangle for a face without boundary, at the middle of its parameter domain.
fn seed(front: &mut Front) {
    let ((u0, u1), (v0, v1)) = front.surface.domain();
    let (u, v) = (0.5 * (u0 + u1) + 0.013 * (u1 - u0), 0.5 * (v0 + v1) + 0.011 * (v1 - v0));
    let (p, su, _) = front.surface.first_derivatives(u, v);
    let n = normal_at(front.surface, u, v);
    let e1 = (su - n * n.dot(&su)).normalize();
    let e2 = n.cross(&e1);
    let h = front.field.size(&p).spacing;
    let a = front.add_node(p, None, Some((u, v)));
    let b = front.add_node(p + e1 * h, None, Some((u, v)));
    let c = front.add_node(p + (e1 * 0.5 + e2 * (0.75f64).sqrt()) * h, None, Some((u, v)));
    front.triangles.push([a, b, c]);
    front.push_edge(b, a);
    front.push_edge(c, b);
    front.push_edge(a, c);
}

#[cfg(test)]
mod tests {
    use super::Budget;

    #[test]
    fn a_budget_gives_what_it_holds_and_nothing_once_the_stage_failed() {
        let b = Budget::new(10);
        assert!(b.draw(4) && b.draw(6));
        assert!(!b.draw(1), "spent");
        let b = Budget::new(10);
        assert!(b.draw(3));
        b.fail();
        assert!(b.failed() && !b.draw(1), "failed elsewhere");
    }
}
