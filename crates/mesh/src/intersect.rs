//! Self-intersections of a surface grid: pairs of triangles that share no node and intersect,
//! decided by exact orientation tests (Shewchuk's `orient3d`/`orient2d`, the `robust` crate),
//! candidates are the pairs whose boxes overlap, found with an R-tree (`rstar`).
//!
//! Two triangles that are not coplanar intersect exactly when an edge of one meets the other;
//! coplanar ones when their edges cross or one holds a vertex of the other. Triangles sharing a
//! node are neighbours and are not tested (their overlaps are folds, which the orientation check
//! of [`crate::check`] sees across shared edges).

use robust::{orient2d, orient3d, Coord, Coord3D};
use rstar::primitives::{GeomWithData, Rectangle};
use rstar::{RTree, RTreeObject};

use crate::{Point3, SurfaceMesh};

fn c3(p: &Point3) -> Coord3D<f64> {
    Coord3D { x: p.x, y: p.y, z: p.z }
}

fn sign(x: f64) -> i8 {
    if x > 0.0 {
        1
    } else if x < 0.0 {
        -1
    } else {
        0
    }
}

/// Segment pq meets triangle abc (not coplanar with it).
fn segment_hits(p: &Point3, q: &Point3, a: &Point3, b: &Point3, c: &Point3) -> bool {
    let (sp, sq) = (sign(orient3d(c3(a), c3(b), c3(c), c3(p))), sign(orient3d(c3(a), c3(b), c3(c), c3(q))));
    if sp == sq {
        return false; // same side (or both in the plane: the coplanar case is elsewhere)
    }
    let s1 = sign(orient3d(c3(p), c3(q), c3(a), c3(b)));
    let s2 = sign(orient3d(c3(p), c3(q), c3(b), c3(c)));
    let s3 = sign(orient3d(c3(p), c3(q), c3(c), c3(a)));
    let pos = s1 >= 0 && s2 >= 0 && s3 >= 0;
    let neg = s1 <= 0 && s2 <= 0 && s3 <= 0;
    pos || neg
}

/// Coplanar triangles overlap (projected on the plane of the normal's largest component).
fn coplanar_overlap(t: [&Point3; 3], u: [&Point3; 3]) -> bool {
    let n = (t[1] - t[0]).cross(&(t[2] - t[0]));
    let k = n.iamax();
    let (i, j) = ((k + 1) % 3, (k + 2) % 3);
    let p = |x: &Point3| Coord { x: x[i], y: x[j] };
    let (tt, uu) = (t.map(p), u.map(p));
    let crosses = |a: Coord<f64>, b: Coord<f64>, c: Coord<f64>, d: Coord<f64>| {
        let (d1, d2) = (sign(orient2d(a, b, c)), sign(orient2d(a, b, d)));
        let (d3, d4) = (sign(orient2d(c, d, a)), sign(orient2d(c, d, b)));
        d1 * d2 < 0 && d3 * d4 < 0
    };
    for a in 0..3 {
        for b in 0..3 {
            if crosses(tt[a], tt[(a + 1) % 3], uu[b], uu[(b + 1) % 3]) {
                return true;
            }
        }
    }
    let inside = |tri: [Coord<f64>; 3], x: Coord<f64>| {
        let s = [orient2d(tri[0], tri[1], x), orient2d(tri[1], tri[2], x), orient2d(tri[2], tri[0], x)].map(sign);
        (s.iter().all(|&v| v > 0)) || (s.iter().all(|&v| v < 0))
    };
    inside(tt, uu[0]) || inside(uu, tt[0])
}

/// Triangles t and u (sharing no node) intersect.
pub fn triangles_intersect(t: [&Point3; 3], u: [&Point3; 3]) -> bool {
    let su = u.map(|x| sign(orient3d(c3(t[0]), c3(t[1]), c3(t[2]), c3(x))));
    if su.iter().all(|&s| s > 0) || su.iter().all(|&s| s < 0) {
        return false;
    }
    let st = t.map(|x| sign(orient3d(c3(u[0]), c3(u[1]), c3(u[2]), c3(x))));
    if st.iter().all(|&s| s > 0) || st.iter().all(|&s| s < 0) {
        return false;
    }
    if su.iter().all(|&s| s == 0) {
        return coplanar_overlap(t, u);
    }
    for k in 0..3 {
        if segment_hits(u[k], u[(k + 1) % 3], t[0], t[1], t[2]) || segment_hits(t[k], t[(k + 1) % 3], u[0], u[1], u[2])
        {
            return true;
        }
    }
    false
}

/// Pairs of triangles (t < u) of `mesh` that share no node and intersect, at most `limit`.
pub fn self_intersections(mesh: &SurfaceMesh, limit: usize) -> Vec<(usize, usize)> {
    let nt = mesh.triangles.len();
    if nt == 0 {
        return Vec::new();
    }
    let tri = |t: usize| mesh.triangles[t].map(|v| &mesh.points[v as usize]);
    let bbox = |t: usize| {
        let p = tri(t);
        let lo = [0, 1, 2].map(|k| p[0][k].min(p[1][k]).min(p[2][k]));
        let hi = [0, 1, 2].map(|k| p[0][k].max(p[1][k]).max(p[2][k]));
        Rectangle::from_corners(lo, hi)
    };
    let tree = RTree::bulk_load((0..nt).map(|t| GeomWithData::new(bbox(t), t as u32)).collect::<Vec<_>>());
    let mut found = Vec::new();
    for a in 0..nt {
        let env = bbox(a).envelope();
        let mut near: Vec<usize> =
            tree.locate_in_envelope_intersecting(&env).map(|g| g.data as usize).filter(|&b| b > a).collect();
        near.sort_unstable();
        let ta = mesh.triangles[a];
        for b in near {
            let tb = mesh.triangles[b];
            if ta.iter().any(|v| tb.contains(v)) {
                continue;
            }
            if triangles_intersect(tri(a), tri(b)) {
                found.push((a, b));
                if found.len() >= limit {
                    return found;
                }
            }
        }
    }
    found
}
