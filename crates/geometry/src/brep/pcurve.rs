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
        // A curve along an iso-line of the surface (a cylinder's rulings and circles, a cone's,
        // a torus's or a sphere's meridians and parallels) has the straight segment between its
        // ends as its exact parameter-space image: one piece, where an interpolant needs many.
        if per_span == 4 {
            if let Some(line) = iso_line(proj, curve, &ts, &uvs, tol) {
                return Ok((line, off_surface));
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

/// The segment from the first foot point to the last, on the iso-line u = const (or v = const)
/// they share, when the curve lies on that iso-line: every sample's foot point and every
/// mid-sample's has the iso-line's parameter to within `tol` in model space (|S(c, v_k) − C(t_k)|
/// ≤ tol), and the other parameter runs strictly one way. The segment keeps the curve's own
/// parameter range, so that a parameter of one is near the same point of the other.
fn iso_line(proj: &SurfaceProjector, curve: &Curve, ts: &[f64], uvs: &[Point3], tol: f64) -> Option<Curve> {
    let surface = proj.surface();
    let n = uvs.len();
    if n < 2 {
        return None;
    }
    let (a, b) = (uvs[0], uvs[n - 1]);
    let on = |fixed_u: bool, c: f64, uv: &Point3, x: &Point3| {
        let q = if fixed_u { surface.point(c, uv.y) } else { surface.point(uv.x, c) };
        (q - x).norm() <= tol
    };
    let monotone = |fixed_u: bool| {
        let along = |p: &Point3| if fixed_u { p.y } else { p.x };
        let s = (along(&b) - along(&a)).signum();
        s != 0.0 && uvs.windows(2).all(|w| (along(&w[1]) - along(&w[0])) * s > 0.0)
    };
    let fixed_u = [true, false].into_iter().find(|&fu| {
        let c = if fu { a.x } else { a.y };
        monotone(fu) && uvs.iter().zip(ts).all(|(uv, &t)| on(fu, c, uv, &curve.point(t)))
    })?;
    let c = if fixed_u { a.x } else { a.y };
    let (t0, t1) = curve.range();
    let end = |p: &Point3| if fixed_u { Point3::new(c, p.y, 0.0) } else { Point3::new(p.x, c, 0.0) };
    let line = Curve::from_raw(1, vec![t0, t0, t1, t1], &[1.0, 1.0], &[end(&a), end(&b)], None).ok()?;
    // Between the samples: the curve's foot points there stay on the iso-line too.
    for w in ts.windows(2) {
        let t = 0.5 * (w[0] + w[1]);
        let x = curve.point(t);
        let q = line.point(t);
        let foot = proj.project_from(&x, q.x, q.y);
        if !on(fixed_u, c, &Point3::new(foot.u, foot.v, 0.0), &x) {
            return None;
        }
    }
    Some(line)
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
                edge: None,
            });
        }
    }
    *coedges = out;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives::cylinder_faces;

    /// A cylinder of radius 2 about z from z = 0 to z = 3 (its side surface).
    fn side() -> crate::Surface {
        cylinder_faces(Point3::origin(), Point3::new(0.0, 0.0, 3.0), 2.0, 0).unwrap().remove(0).surface
    }

    #[test]
    fn a_circle_and_a_ruling_of_a_cylinder_are_segments_in_its_parameters() {
        let s = side();
        let proj = SurfaceProjector::new(&s);
        let x = Vector3::x();
        let circle = Curve::arc(Point3::new(0.0, 0.0, 1.2), x, Vector3::y(), 2.0, 0.3, 2.9).unwrap();
        let ruling = Curve::line(Point3::new(0.0, 2.0, 0.5), Point3::new(0.0, 2.0, 2.5));
        for c in [circle, ruling] {
            let (pc, off) = fit_pcurve(&proj, &c, 1e-9).unwrap();
            assert!(off < 1e-9, "{off}");
            assert_eq!((pc.degree(), pc.breaks().len()), (1, 0), "a segment");
            assert_eq!(pc.range(), c.range());
            for (t, e) in [(c.range().0, c.ends().0), (c.range().1, c.ends().1)] {
                let q = pc.point(t);
                assert!((s.point(q.x, q.y) - e).norm() < 1e-9, "the ends meet the curve's");
            }
            for k in 0..=10 {
                let t = c.range().0 + (c.range().1 - c.range().0) * k as f64 / 10.0;
                // The segment's image is the curve (traced at its own pace): each of its
                // points lies on the curve, and its ends are the curve's.
                let q = pc.point(t);
                let x = s.point(q.x, q.y);
                let near = c.closest_point(&x);
                assert!((c.point(near.t) - x).norm() < 1e-9, "off the curve at {t}");
            }
        }
    }

    #[test]
    fn a_helix_is_not_taken_for_an_iso_line() {
        let s = side();
        let proj = SurfaceProjector::new(&s);
        let pts: Vec<Point3> = (0..=12)
            .map(|k| k as f64 * 0.2)
            .map(|a| Point3::new(2.0 * a.cos(), 2.0 * a.sin(), 0.5 + 0.4 * a))
            .collect();
        let helix = Curve::interpolate(&pts).unwrap();
        let (pc, _) = fit_pcurve(&proj, &helix, 1e-6).unwrap();
        assert!(pc.degree() > 1 || !pc.breaks().is_empty(), "a helix is no segment");
    }
}
