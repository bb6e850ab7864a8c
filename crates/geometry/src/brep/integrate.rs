//! Integrals over trimmed faces, by Green's theorem in parameter space.
//!
//! For a face whose domain D is bounded by loops (outer counter-clockwise, holes clockwise),
//!
//! ```text
//! ∬_D f(u, v) du dv = ∮_∂D F(u, v) dv,      F(u, v) = ∫_{u₀}^{u} f(s, v) ds
//! ```
//!
//! (Green: ∮ M dv = ∬ ∂M/∂u). The inner integral runs knot span by knot span with Gauss–Legendre
//! rules; the outer one follows each trimming curve with adaptive quadrature. With the integrand
//! |S_u × S_v| this is the face's area, exact up to quadrature error (≈1e-10 relative) for any trim.
//! When the u direction has more knot spans than v, the roles swap (∬ f = −∮ G du).

use super::model::Face;
use crate::quadrature::{integrate8, integrate_adaptive};
use crate::{Point3, Vector3};

/// Area of the trimmed face.
pub fn face_area(face: &Face) -> f64 {
    integrate(face, &|_, su: &Vector3, sv: &Vector3| su.cross(sv).norm()).abs()
}

/// The face's contribution to the enclosed volume of its shell: (1/3) ∬ S·n dA with n the
/// outward normal (sign from `face.sense`). Summed over a closed shell it is the enclosed volume.
pub fn face_volume_term(face: &Face) -> f64 {
    let v = integrate(face, &|p: &Point3, su: &Vector3, sv: &Vector3| {
        p.coords.dot(&su.cross(sv)) / 3.0
    });
    if face.sense {
        v
    } else {
        -v
    }
}

type Integrand<'a> = dyn Fn(&Point3, &Vector3, &Vector3) -> f64 + 'a;

fn integrate(face: &Face, f: &Integrand) -> f64 {
    let s = &face.surface;
    let ((u0, _), (v0, _)) = s.domain();
    let (bu, bv) = s.breaks();
    let along_u = bu.len() <= bv.len();
    // Inner integral F (along u) or G (along v), span by span, two 8-point rules per span.
    let inner = |u: f64, v: f64| -> f64 {
        let (a, b, breaks) = if along_u { (u0, u, &bu) } else { (v0, v, &bv) };
        let (lo, hi) = (a.min(b), a.max(b));
        let mut cuts = vec![lo];
        cuts.extend(breaks.iter().copied().filter(|&k| k > lo && k < hi));
        cuts.push(hi);
        let mut sum = 0.0;
        for w in cuts.windows(2) {
            let m = 0.5 * (w[0] + w[1]);
            for (x0, x1) in [(w[0], m), (m, w[1])] {
                sum += integrate8(x0, x1, |t| {
                    let (uu, vv) = if along_u { (t, v) } else { (u, t) };
                    let (p, su, sv) = s.first_derivatives(uu, vv);
                    f(&p, &su, &sv)
                });
            }
        }
        if b < a {
            -sum
        } else {
            sum
        }
    };
    let mut total = 0.0;
    for lp in &face.loops {
        for ce in &lp.coedges {
            let c = &ce.pcurve;
            let (t0, t1) = c.range();
            let mut cuts = vec![t0];
            cuts.extend(c.breaks());
            cuts.push(t1);
            for w in cuts.windows(2) {
                let mut g = |t: f64| {
                    let (p, d, _) = c.derivatives(t);
                    if along_u {
                        inner(p.x, p.y) * d.y
                    } else {
                        -inner(p.x, p.y) * d.x
                    }
                };
                let scale = integrate8(w[0], w[1], &mut g).abs().max(1e-300);
                total += integrate_adaptive(w[0], w[1], &mut g, 1e-11 * scale, 12);
            }
        }
    }
    total
}
