//! Parameter-space curves of trimming loops: orientation, and construction by projection when a
//! file gives only the model-space curve.

use super::model::uv;
use crate::nurbs::{Curve, SurfaceProjector};
use crate::Point3;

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
pub fn fit_pcurve(
    proj: &SurfaceProjector,
    curve: &Curve,
    tol: f64,
) -> Result<(Curve, f64), String> {
    let surface = proj.surface();
    let ((u0, u1), (v0, v1)) = surface.domain();
    let (pu, pv) = (u1 - u0, v1 - v0);
    let (gap_u, gap_v) = surface.closure_gaps();
    let periodic = (gap_u <= tol, gap_v <= tol);
    let mut per_span = 8;
    loop {
        let ts = curve.sample_parameters(per_span);
        let mut uvs: Vec<Point3> = Vec::with_capacity(ts.len());
        let mut off_surface: f64 = 0.0;
        for (k, &t) in ts.iter().enumerate() {
            let x = curve.point(t);
            let global = proj.project(&x);
            let mut best = global;
            if let Some(prev) = uvs.last() {
                let local = proj.project_from(&x, prev.x, prev.y);
                if local.distance <= global.distance + tol {
                    best = local;
                }
            }
            off_surface = off_surface.max(best.distance);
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
            } else if k == 0 && ts.len() > 1 {
                // A start exactly on a seam: choose the side the curve moves into.
                let next = proj.project(&curve.point(ts[1]));
                if periodic.0 && (next.u - u).abs() > 0.5 * pu {
                    u = if next.u > u { u + pu } else { u - pu };
                }
                if periodic.1 && (next.v - v).abs() > 0.5 * pv {
                    v = if next.v > v { v + pv } else { v - pv };
                }
            }
            uvs.push(Point3::new(u, v, 0.0));
        }
        // At a pole (a point where S_u or S_v vanishes) the collapsed parameter is arbitrary:
        // take it from the neighbouring sample, so the pcurve arrives at the pole along its
        // own direction instead of jumping.
        let n = uvs.len();
        for k in 0..n {
            let (u, v) = (uvs[k].x, uvs[k].y);
            let (_, su, sv) = surface.first_derivatives(u, v);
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
        // Drop repeated parameter points (a curve through a pole maps many points to one).
        uvs.dedup_by(|a, b| (a.x - b.x).abs() < 1e-14 * pu && (a.y - b.y).abs() < 1e-14 * pv);
        let pc = if curve.degree() == 1 && ts.len() == 2 || uvs.len() < 4 {
            Curve::polyline(&uvs).map_err(|e| e.to_string())?
        } else {
            Curve::interpolate(&uvs).map_err(|e| e.to_string())?
        };
        // Check the image of the pcurve against the curve between the samples.
        let mut worst: f64 = 0.0;
        for (t, p) in pc.sample(4 * uvs.len()) {
            let _ = t;
            let x = surface.point(p.x, p.y);
            worst = worst.max(curve.closest_point(&x).distance);
        }
        if worst <= tol || per_span >= 256 {
            return Ok((pc, off_surface.max(worst)));
        }
        per_span *= 2;
    }
}
