//! Improvement of a face's triangles: edge swaps that raise the smaller of the two triangles'
//! minimum angles, then smoothing of the interior nodes towards their neighbours' centroid,
//! projected back on the surface, kept only where no triangle folds. Boundary nodes never move.
//!
//! Angles are measured in the metric: on a stretched field the points are mapped by M^½ (the
//! mean of the nodes' roots) first, so that a triangle equilateral in the metric — a needle in
//! the model — is kept as good. On an isotropic field M^½ is a scaling and angles are the model's.

use std::collections::{HashMap, HashSet};

use geometry::Point3;
use nalgebra::Matrix3;

use crate::front::{normal_at, FaceGrid, Front};

/// The improvement's thresholds (one tuning struct): the defaults are the values every test,
/// example and benchmark of this repository runs with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImproveOptions {
    /// Rounds of a swap pass then a smoothing pass, fewer when a swap pass changes nothing; a
    /// last swap pass follows them. Default 3.
    pub rounds: usize,
    /// Sweeps over the edges in a swap pass, fewer when a sweep swaps nothing (an edge's two
    /// triangles are swapped at most once a sweep). Default 4.
    pub swap_sweeps: usize,
    /// A swap is made when it raises the smaller minimum angle of the edge's two triangles by
    /// more than this (degrees, in the metric). Default 1e-9: a gain within rounding is none.
    pub swap_gain: f64,
    /// A swap's new triangles must face like the surface: the cosine of the angle between a
    /// new triangle's normal and the sum of its nodes' surface normals must exceed this.
    /// Default 0.5 (within 60°).
    pub swap_facing: f64,
    /// A smoothed node's move is undone where an incident triangle's normal makes a cosine of at
    /// most this with the node's surface normal (the triangle folds). Default 0.3 (about 73°,
    /// the front's own acceptance, [`crate::front::FrontOptions::facing`]).
    pub smooth_facing: f64,
    /// A smoothed node's move is undone where its worst incident angle (degrees, in the metric)
    /// falls below the lower of its old value and this. Default 20: a move that lowers the worst
    /// angle is kept while it stays at 20° or more.
    pub smooth_floor: f64,
}

impl Default for ImproveOptions {
    fn default() -> ImproveOptions {
        ImproveOptions {
            rounds: 3,
            swap_sweeps: 4,
            swap_gain: 1e-9,
            swap_facing: 0.5,
            smooth_facing: 0.3,
            smooth_floor: 20.0,
        }
    }
}

/// Smallest angle of triangle abc (degrees), in the metric of `root` when the field has one.
fn min_angle(root: Option<&Matrix3<f64>>, a: &Point3, b: &Point3, c: &Point3) -> f64 {
    let g = match root {
        None => mesh::quality::angles(a, b, c),
        Some(r) => mesh::quality::angles_in(r, a, b, c),
    };
    g[0].min(g[1]).min(g[2])
}

/// M^½ at each node, or none when the field is isotropic.
struct Roots(Option<Vec<Matrix3<f64>>>);

impl Roots {
    fn new(front: &Front) -> Roots {
        Roots(
            front
                .field
                .is_anisotropic()
                .then(|| front.nodes.iter().map(|n| front.field.size(&n.p).metric_root()).collect()),
        )
    }

    /// The mean root of `nodes` (none when isotropic: the model's angles are the metric's).
    fn mean(&self, nodes: &[u32]) -> Option<Matrix3<f64>> {
        self.0.as_ref().map(|r| nodes.iter().map(|&v| r[v as usize]).sum::<Matrix3<f64>>() / nodes.len() as f64)
    }
}

/// Improve `grid` (the triangles of `front`) with the thresholds of `opts`; returns the number
/// of swaps of its rounds.
pub(crate) fn improve(front: &mut Front, grid: &mut FaceGrid, opts: &ImproveOptions) -> usize {
    // One sizing query per node for all the passes (smoothing moves nodes by a fraction of an
    // edge: the metric there is the one of their first place, to first order).
    let roots = Roots::new(front);
    let mut swaps = 0;
    for _ in 0..opts.rounds {
        let s = swap_pass(front, grid, &roots, opts);
        swaps += s;
        smooth_pass(front, grid, &roots, opts);
        if s == 0 {
            break;
        }
    }
    swap_pass(front, grid, &roots, opts);
    swaps
}

fn swap_pass(front: &Front, grid: &mut FaceGrid, roots: &Roots, opts: &ImproveOptions) -> usize {
    let mut count = 0;
    for _ in 0..opts.swap_sweeps {
        let mut edge_tris: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
        for (t, tri) in grid.triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                edge_tris.entry((a.min(b), a.max(b))).or_default().push(t);
            }
        }
        let mut keys: Vec<_> = edge_tris.iter().filter(|(_, v)| v.len() == 2).map(|(k, _)| *k).collect();
        keys.sort_unstable();
        let mut touched = vec![false; grid.triangles.len()];
        let mut made: HashSet<(u32, u32)> = HashSet::new();
        let mut changed = 0;
        for (a, b) in keys {
            let ts = &edge_tris[&(a, b)];
            let (t1, t2) = (ts[0], ts[1]);
            if touched[t1] || touched[t2] {
                continue;
            }
            let opp = |t: usize| *grid.triangles[t].iter().find(|&&v| v != a && v != b).unwrap();
            let (c, d) = (opp(t1), opp(t2));
            // c–d must not be an edge already (it is around a node of degree 3: the swap would
            // lay a second pair of triangles over the same nodes).
            if c == d || edge_tris.contains_key(&(c.min(d), c.max(d))) || made.contains(&(c.min(d), c.max(d))) {
                continue;
            }
            // Orient: t1 = (x, y, c) with x→y its direction along the edge.
            let tri = grid.triangles[t1];
            let k = (0..3).find(|&k| tri[k] != a && tri[k] != b).unwrap();
            let (x, y) = (tri[(k + 1) % 3], tri[(k + 2) % 3]);
            let p = |i: u32| front.nodes[i as usize].p;
            let r = roots.mean(&[x, y, c, d]);
            let angle = |i: u32, j: u32, k: u32| min_angle(r.as_ref(), &p(i), &p(j), &p(k));
            let before = angle(x, y, c).min(angle(y, x, d));
            let after = angle(c, x, d).min(angle(d, y, c));
            if after <= before + opts.swap_gain {
                continue;
            }
            // The new triangles must face like the surface.
            let ok = |q: [u32; 3]| {
                let (pa, pb, pc) = (p(q[0]), p(q[1]), p(q[2]));
                let tn = (pb - pa).cross(&(pc - pa));
                let n = front.nodes[q[0] as usize].n + front.nodes[q[1] as usize].n + front.nodes[q[2] as usize].n;
                tn.dot(&n) > opts.swap_facing * tn.norm() * n.norm()
            };
            let (n1, n2) = ([c, x, d], [d, y, c]);
            if ok(n1) && ok(n2) {
                grid.triangles[t1] = n1;
                grid.triangles[t2] = n2;
                touched[t1] = true;
                touched[t2] = true;
                made.insert((c.min(d), c.max(d)));
                changed += 1;
            }
        }
        count += changed;
        if changed == 0 {
            break;
        }
    }
    count
}

fn smooth_pass(front: &mut Front, grid: &mut FaceGrid, roots: &Roots, opts: &ImproveOptions) {
    let n = front.nodes.len();
    let mut neighbours: Vec<Vec<u32>> = vec![Vec::new(); n];
    let mut incident: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (t, tri) in grid.triangles.iter().enumerate() {
        for k in 0..3 {
            neighbours[tri[k] as usize].push(tri[(k + 1) % 3]);
            incident[tri[k] as usize].push(t);
        }
    }
    for i in 0..n {
        if front.nodes[i].global.is_some() || neighbours[i].is_empty() {
            continue;
        }
        let mut c = nalgebra::Vector3::zeros();
        for &j in &neighbours[i] {
            c += front.nodes[j as usize].p.coords;
        }
        let target = geometry::Point3::from(c / neighbours[i].len() as f64);
        let f = front.proj.project_from(&target, front.nodes[i].u, front.nodes[i].v);
        let old = (front.nodes[i].p, front.nodes[i].u, front.nodes[i].v);
        let worst = |front: &Front| -> f64 {
            incident[i]
                .iter()
                .map(|&t| {
                    let tri = grid.triangles[t];
                    let [a, b, c] = tri.map(|v| front.nodes[v as usize].p);
                    let tn = (b - a).cross(&(c - a));
                    if tn.dot(&front.nodes[i].n) <= opts.smooth_facing * tn.norm() {
                        -1.0
                    } else {
                        min_angle(roots.mean(&tri).as_ref(), &a, &b, &c)
                    }
                })
                .fold(f64::INFINITY, f64::min)
        };
        let before = worst(front);
        front.nodes[i].p = f.point;
        front.nodes[i].u = f.u;
        front.nodes[i].v = f.v;
        if worst(front) < before.min(opts.smooth_floor) {
            (front.nodes[i].p, front.nodes[i].u, front.nodes[i].v) = old;
        } else {
            front.nodes[i].n = normal_at(front.surface, f.u, f.v);
            grid.points[i] = f.point;
        }
    }
}
