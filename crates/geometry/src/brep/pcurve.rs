//! Parameter-space curves of trimming loops: orientation, and construction by projection when a
//! file gives only the model-space curve.

use super::model::uv;
use crate::nurbs::{Curve, SurfaceProjector};
use crate::{Point3, Vector3};

/// Signed area enclosed by a loop of parameter-space curves (positive when counter-clockwise),
/// from ∮ u dv over dense samples.
pub fn loop_signed_area(curves: &[&Curve]) -> f64 {
    let mut pts = Vec::new();
    for c in curves {
        for t in c.sample_parameters(16) {
            pts.push(uv(c, t));
        }
    }
    let n = pts.len();
    (0..n)
        .map(|i| {
            let (a, b) = (pts[i], pts[(i + 1) % n]);
            0.5 * (a.x * b.y - b.x * a.y)
        })
        .sum()
}

/// The parameter-space curve of a model-space `curve` lying on the projector's surface: samples
/// of the curve are projected (marching from the previous foot point, so periodic surfaces are
/// unwrapped continuously) and interpolated by a cubic B-spline; the sampling doubles until every
/// mid-sample lies within `tol` of the curve. Returns the pcurve and the largest distance found
/// between the curve and the surface (which shows a curve that is not on the surface).
pub fn fit_pcurve(proj: &SurfaceProjector, curve: &Curve, tol: f64) -> Result<(Curve, f64), String> {
    let surface = proj.surface();
    let ((u0, u1), (v0, v1)) = surface.domain();
    let (pu, pv) = (u1 - u0, v1 - v0);
    let periodic = surface.periodic();
    let mut per_span = 4;
    loop {
        let ts = curve.sample_parameters(per_span);
        // Foot points: marching from the previous one (cheap, and continuous across seams); a
        // global search only for the first point or when marching loses the surface.
        let mut uvs: Vec<Point3> = Vec::with_capacity(ts.len());
        let mut dists: Vec<f64> = Vec::with_capacity(ts.len());
        let mut off_surface: f64 = 0.0;
        for &t in &ts {
            let x = curve.point(t);
            let best = match uvs.last() {
                Some(prev) => {
                    let local = proj.project_from(&x, prev.x, prev.y);
                    if local.distance <= tol.max(2.0 * off_surface) {
                        local
                    } else {
                        let global = proj.project(&x);
                        if global.distance < local.distance {
                            global
                        } else {
                            local
                        }
                    }
                }
                None => proj.project(&x),
            };
            off_surface = off_surface.max(best.distance);
            dists.push(best.distance);
            let (mut u, mut v) = (best.u, best.v);
            // Unwrap across a seam: keep the candidate nearest to the previous parameter.
            if let Some(prev) = uvs.last() {
                if periodic.0 {
                    u = [u - pu, u, u + pu]
                        .into_iter()
                        .min_by(|a, b| (a - prev.x).abs().total_cmp(&(b - prev.x).abs()))
                        .unwrap();
                }
                if periodic.1 {
                    v = [v - pv, v, v + pv]
                        .into_iter()
                        .min_by(|a, b| (a - prev.y).abs().total_cmp(&(b - prev.y).abs()))
                        .unwrap();
                }
            }
            uvs.push(Point3::new(u, v, 0.0));
        }
        // A start exactly on a seam: move it to the side the curve moves into.
        if uvs.len() > 1 {
            if periodic.0 && (uvs[1].x - uvs[0].x).abs() > 0.5 * pu {
                uvs[0].x += if uvs[1].x > uvs[0].x { pu } else { -pu };
            }
            if periodic.1 && (uvs[1].y - uvs[0].y).abs() > 0.5 * pv {
                uvs[0].y += if uvs[1].y > uvs[0].y { pv } else { -pv };
            }
        }
        // At a pole (a point where S_u or S_v vanishes) the collapsed parameter is arbitrary:
        // take it from the neighbouring sample, so the pcurve arrives at the pole along its
        // own direction instead of jumping.
        let n = uvs.len();
        for k in 0..n {
            let (_, su, sv) = surface.first_derivatives(uvs[k].x, uvs[k].y);
            let scale = su.norm().max(sv.norm());
            let nb = if k == 0 { 1.min(n - 1) } else { k - 1 };
            if nb == k {
                continue;
            }
            if su.norm() <= 1e-9 * scale {
                uvs[k].x = uvs[nb].x;
            } else if sv.norm() <= 1e-9 * scale {
                uvs[k].y = uvs[nb].y;
            }
        }
        // Tangents in (u, v): the curve's derivative mapped through the surface's Jacobian,
        // dC/dt = S_u du/dt + S_v dv/dt (least squares); where that is singular (a pole), the
        // finite difference of the neighbouring nodes. The pcurve then shares the curve's own
        // parameter, and Hermite interpolation is fourth-order accurate.
        let mut tans: Vec<Vector3> = Vec::with_capacity(n);
        for k in 0..n {
            let (_, su, sv) = surface.first_derivatives(uvs[k].x, uvs[k].y);
            let dc = curve.tangent(ts[k]);
            let j = nalgebra::Matrix2::new(su.dot(&su), su.dot(&sv), su.dot(&sv), sv.dot(&sv));
            let rhs = nalgebra::Vector2::new(su.dot(&dc), sv.dot(&dc));
            let scale = j.trace().max(1e-300);
            // The Jacobian maps the curve's tangent to the foot point's only for a curve on the
            // surface; off it (a chord of a curved face, say) use the nodes' differences.
            let on_surface = dists[k] <= tol;
            let solved = if on_surface && j.determinant() > 1e-10 * scale * scale { j.lu().solve(&rhs) } else { None };
            tans.push(match solved {
                Some(d) => Vector3::new(d.x, d.y, 0.0),
                None if k > 0 && k + 1 < n => {
                    let (h0, h1) = (ts[k] - ts[k - 1], ts[k + 1] - ts[k]);
                    let (s0, s1) = ((uvs[k] - uvs[k - 1]) / h0, (uvs[k + 1] - uvs[k]) / h1);
                    (s0 * h1 + s1 * h0) / (h0 + h1)
                }
                None => {
                    let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
                    (uvs[b] - uvs[a]) / (ts[b] - ts[a]).max(1e-300)
                }
            });
        }
        let pc = Curve::hermite_with_tangents(&ts, &uvs, &tans).map_err(|e| e.to_string())?;
        // Check the pcurve's image halfway between the nodes against the foot point of the curve
        // there: the interpolation error alone (a curve that lies off the surface by more than
        // the tolerance is reported through `off_surface`, and must not force refinement).
        let mut worst: f64 = 0.0;
        for k in 0..n.saturating_sub(1) {
            let t = 0.5 * (ts[k] + ts[k + 1]);
            let q = pc.point(t);
            let image = surface.point(q.x, q.y);
            let foot = proj.project_from(&curve.point(t), q.x, q.y);
            off_surface = off_surface.max(foot.distance);
            worst = worst.max((image - foot.point).norm());
        }
        if worst <= tol || per_span >= 128 {
            return Ok((pc, off_surface + worst));
        }
        per_span *= 2;
    }
}

/// Join consecutive parameter-space curves whose ends do not meet in (u, v) but do on the surface
/// (a point in model space, such as a pole, is a line in parameter space) by straight segments.
/// A gap on the surface is left open, for sewing to report.
pub fn close_in_parameter_space(coedges: &mut Vec<super::RawCoedge>, surface: &crate::Surface, tol: f64) {
    let n = coedges.len();
    if n == 0 {
        return;
    }
    let ext = coedges.iter().fold(crate::Aabb::empty(), |b, c| b.union(&c.pcurve.bbox())).diagonal().max(1e-300);
    let mut out = Vec::with_capacity(n + 2);
    for k in 0..n {
        let c = coedges[k].clone();
        let end = c.pcurve.ends().1;
        let next_start = coedges[(k + 1) % n].pcurve.ends().0;
        out.push(c);
        let on_surface = (surface.point(end.x, end.y) - surface.point(next_start.x, next_start.y)).norm();
        if (end - next_start).norm() > 1e-9 * ext && on_surface <= tol {
            out.push(super::RawCoedge {
                pcurve: Curve::line(Point3::new(end.x, end.y, 0.0), Point3::new(next_start.x, next_start.y, 0.0)),
                curve: None,
            });
        }
    }
    *coedges = out;
}
