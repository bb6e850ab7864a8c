//! Planar faces bounded by model-space curves lying in their plane (the caps of primitives, and
//! IGES planes, entity 108, trimmed by entity 144).

use nalgebra::Matrix4;

use super::sew::{RawCoedge, RawFace, RawLoop};
use crate::nurbs::{Curve, Surface};
use crate::{Aabb, Point3, Vector3};

/// A planar face through `origin` with in-plane orthonormal axes `e1`, `e2`, bounded by `loops` of
/// model-space curves (each loop a closed chain). The surface is the bilinear patch covering the
/// loops' extent (enlarged by 1%); because the plane's parameterisation is affine, each trimming
/// curve's parameter-space image is exact: the same NURBS with its control points mapped into
/// (u, v). Returns `None` when the loops have no extent in the plane.
pub fn planar_face(
    origin: Point3,
    e1: Vector3,
    e2: Vector3,
    loops: Vec<Vec<Curve>>,
    tag: usize,
    kind: &str,
    origin_note: String,
) -> Option<RawFace> {
    let n = e1.cross(&e2);
    // Model → plane coordinates (s, t, distance along n).
    let to_plane = Matrix4::new(
        e1.x,
        e1.y,
        e1.z,
        -e1.dot(&origin.coords),
        e2.x,
        e2.y,
        e2.z,
        -e2.dot(&origin.coords),
        n.x,
        n.y,
        n.z,
        -n.dot(&origin.coords),
        0.0,
        0.0,
        0.0,
        1.0,
    );
    let mut ext = Aabb::empty();
    for l in &loops {
        for c in l {
            let b = c.transformed(&to_plane).bbox();
            ext = ext.union(&b);
        }
    }
    let (s0, s1, t0, t1) = (ext.min.x, ext.max.x, ext.min.y, ext.max.y);
    let (ds, dt) = (s1 - s0, t1 - t0);
    if !(ds > 0.0 && dt > 0.0) {
        return None;
    }
    let pad = 0.01 * ds.max(dt);
    let (s0, s1, t0, t1) = (s0 - pad, s1 + pad, t0 - pad, t1 + pad);
    let corner = |s: f64, t: f64| origin + e1 * s + e2 * t;
    let surface = Surface::bilinear(corner(s0, t0), corner(s1, t0), corner(s0, t1), corner(s1, t1));
    // Plane coordinates → patch parameters; the normal component is dropped.
    let to_uv = Matrix4::new(
        1.0 / (s1 - s0),
        0.0,
        0.0,
        -s0 / (s1 - s0),
        0.0,
        1.0 / (t1 - t0),
        0.0,
        -t0 / (t1 - t0),
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        1.0,
    ) * to_plane;
    let raw_loops = loops
        .into_iter()
        .map(|l| RawLoop {
            coedges: l
                .into_iter()
                .map(|c| RawCoedge { pcurve: c.transformed(&to_uv), curve: Some(c), edge: None })
                .collect(),
        })
        .collect();
    Some(RawFace { surface, loops: raw_loops, tag, kind: kind.to_string(), origin: origin_note })
}

/// Two unit vectors completing the unit `normal` to a right-handed frame (e1 × e2 = normal).
pub fn plane_axes(normal: &Vector3) -> (Vector3, Vector3) {
    let n = normal.normalize();
    let helper = if n.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    let e1 = helper.cross(&n).normalize();
    let e2 = n.cross(&e1);
    (e1, e2)
}
