//! Fast evaluation of a rational surface and its derivatives up to second order, without
//! allocation: the closest-point search and the face integrals call it millions of times.
//!
//! Piegl & Tiller, *The NURBS Book*: A2.1 (span), A2.3 (basis function derivatives), A3.6
//! (B-spline surface derivatives, here in homogeneous coordinates), A4.4 (rational derivatives).
//! Agrees with curvo's `rational_derivatives` to round-off (tested).

use nalgebra::Point4;

use super::MAX_DEGREE;
use crate::{Point3, Vector3};

const M: usize = MAX_DEGREE + 1;

/// A2.1: the knot span index i with knots[i] ≤ t < knots[i+1], for n + 1 control points of degree
/// p (the last span holds the end of the domain; parameters outside are clamped).
pub(crate) fn find_span(knots: &[f64], n: usize, p: usize, t: f64) -> usize {
    if t >= knots[n + 1] {
        return n;
    }
    if t <= knots[p] {
        return p;
    }
    let (mut lo, mut hi) = (p, n + 1);
    let mut mid = (lo + hi) / 2;
    while t < knots[mid] || t >= knots[mid + 1] {
        if t < knots[mid] {
            hi = mid;
        } else {
            lo = mid;
        }
        mid = (lo + hi) / 2;
    }
    mid
}

/// A2.3: the non-zero basis functions N_{span−p+j,p}(t) and their derivatives up to `order`
/// (at most 2), `ders[k][j]` for k = 0, 1, 2 (the rows above `order` zero).
pub(crate) fn basis_derivatives<const N: usize>(
    knots: &[f64],
    span: usize,
    p: usize,
    t: f64,
    order: usize,
    ders: &mut [[f64; N]; 3],
) {
    let mut ndu = [[0.0f64; N]; N];
    let mut left = [0.0f64; N];
    let mut right = [0.0f64; N];
    ndu[0][0] = 1.0;
    for j in 1..=p {
        left[j] = t - knots[span + 1 - j];
        right[j] = knots[span + j] - t;
        let mut saved = 0.0;
        for r in 0..j {
            ndu[j][r] = right[r + 1] + left[j - r];
            let temp = if ndu[j][r] != 0.0 { ndu[r][j - 1] / ndu[j][r] } else { 0.0 };
            ndu[r][j] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
        }
        ndu[j][j] = saved;
    }
    for j in 0..=p {
        ders[0][j] = ndu[j][p];
    }
    let nd = order.min(2).min(p);
    let mut a = [[0.0f64; N]; 2];
    for r in 0..=p {
        let (mut s1, mut s2) = (0usize, 1usize);
        a[0][0] = 1.0;
        for k in 1..=nd {
            let mut d = 0.0;
            let rk = r as isize - k as isize;
            let pk = p - k;
            if r >= k {
                a[s2][0] = a[s1][0] / ndu[pk + 1][rk as usize];
                d = a[s2][0] * ndu[rk as usize][pk];
            }
            let j1 = if rk >= -1 { 1 } else { (-rk) as usize };
            let j2 = if (r as isize - 1) <= pk as isize { k - 1 } else { p - r };
            for j in j1..=j2 {
                let idx = (rk + j as isize) as usize;
                a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][idx];
                d += a[s2][j] * ndu[idx][pk];
            }
            if r <= pk {
                a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
                d += a[s2][k] * ndu[r][pk];
            }
            ders[k][r] = d;
            std::mem::swap(&mut s1, &mut s2);
        }
    }
    let mut f = p as f64;
    for (k, row) in ders.iter_mut().enumerate().take(nd + 1).skip(1) {
        for d in row.iter_mut().take(p + 1) {
            *d *= f;
        }
        f *= (p - k) as f64;
    }
    for row in ders.iter_mut().skip(nd + 1) {
        *row = [0.0; N];
    }
}

/// Point and derivatives S, S_u, S_v, S_uu, S_uv, S_vv of the rational surface with control
/// points `cp[i][j]` (homogeneous, i along u), knots `ku`, `kv`, degrees `p`, `q`, at (u, v).
#[allow(clippy::too_many_arguments)]
pub(crate) fn surface_derivatives(
    cp: &[Vec<Point4<f64>>],
    ku: &[f64],
    kv: &[f64],
    p: usize,
    q: usize,
    u: f64,
    v: f64,
    order: usize,
) -> [Vector3; 6] {
    // Small fixed arrays for the usual degrees (their zeroing dominates otherwise).
    if p.max(q) < SMALL {
        surface_derivatives_n::<SMALL>(cp, ku, kv, p, q, u, v, order)
    } else {
        surface_derivatives_n::<M>(cp, ku, kv, p, q, u, v, order)
    }
}

const SMALL: usize = 8;

#[allow(clippy::too_many_arguments)]
fn surface_derivatives_n<const N: usize>(
    cp: &[Vec<Point4<f64>>],
    ku: &[f64],
    kv: &[f64],
    p: usize,
    q: usize,
    u: f64,
    v: f64,
    order: usize,
) -> [Vector3; 6] {
    let (n, m) = (cp.len() - 1, cp[0].len() - 1);
    let su = find_span(ku, n, p, u);
    let sv = find_span(kv, m, q, v);
    let mut nu = [[0.0; N]; 3];
    let mut nv = [[0.0; N]; 3];
    basis_derivatives::<N>(ku, su, p, u, order, &mut nu);
    basis_derivatives::<N>(kv, sv, q, v, order, &mut nv);
    // Homogeneous derivatives A^{(k,l)} (with w as 4th component), k + l ≤ order.
    let mut h = [[0.0f64; 4]; 6]; // (0,0) (1,0) (0,1) (2,0) (1,1) (0,2)
    let combos: [(usize, usize); 6] = [(0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2)];
    let count = if order >= 2 { 6 } else { 3 };
    for i in 0..=p {
        let row = &cp[su - p + i];
        // Temp along v for this row: T^{(l)} = Σ_j N_j^{(l)}(v) P_ij, l = 0, 1, 2.
        let mut t = [[0.0f64; 4]; 3];
        for j in 0..=q {
            let c = row[sv - q + j];
            for (l, tl) in t.iter_mut().enumerate() {
                let b = nv[l][j];
                tl[0] += b * c.x;
                tl[1] += b * c.y;
                tl[2] += b * c.z;
                tl[3] += b * c.w;
            }
        }
        for (c, &(k, l)) in combos.iter().enumerate().take(count) {
            let b = nu[k][i];
            for x in 0..4 {
                h[c][x] += b * t[l][x];
            }
        }
    }
    // A4.4: S^{(k,l)} = (A^{(k,l)} − Σ binomials · w^{(i,j)} S^{(k−i,l−j)}) / w.
    let a = |c: usize| Vector3::new(h[c][0], h[c][1], h[c][2]);
    let w = |c: usize| h[c][3];
    let w0 = w(0);
    let s = a(0) / w0;
    let s_u = (a(1) - s * w(1)) / w0;
    let s_v = (a(2) - s * w(2)) / w0;
    if count < 6 {
        return [s, s_u, s_v, Vector3::zeros(), Vector3::zeros(), Vector3::zeros()];
    }
    let s_uu = (a(3) - s_u * (2.0 * w(1)) - s * w(3)) / w0;
    let s_uv = (a(4) - s_v * w(1) - s_u * w(2) - s * w(4)) / w0;
    let s_vv = (a(5) - s_v * (2.0 * w(2)) - s * w(5)) / w0;
    [s, s_u, s_v, s_uu, s_uv, s_vv]
}

/// One iso-parameter line of a rational surface: its control net collapsed along the fixed
/// parameter, with the net of the derivative across the line, so that each point along the
/// line costs one basis evaluation (the face integrals' inner integrals run along such lines).
pub(crate) struct IsoLine<'s> {
    knots: &'s [f64],
    degree: usize,
    /// Σ_j N_j(fixed) P_ij: the line's homogeneous control points.
    points: Vec<Point4<f64>>,
    /// Σ_j N_j'(fixed) P_ij: those of the derivative across it.
    across: Vec<Point4<f64>>,
}

impl<'s> IsoLine<'s> {
    /// The line of `cp` (rows along u) at `fixed` of the other parameter: along u (fixed v,
    /// knots `kv`, degree `q`) when `along_u`, else along v (fixed u, knots `ku`, degree `p`).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        cp: &[Vec<Point4<f64>>],
        ku: &'s [f64],
        kv: &'s [f64],
        p: usize,
        q: usize,
        along_u: bool,
        fixed: f64,
    ) -> IsoLine<'s> {
        let (n, m) = (cp.len() - 1, cp[0].len() - 1);
        let (fk, fd, fcount) = if along_u { (kv, q, m) } else { (ku, p, n) };
        let span = find_span(fk, fcount, fd, fixed);
        let b = first_basis(fk, span, fd, fixed);
        let count = if along_u { n + 1 } else { m + 1 };
        let (mut points, mut across) = (vec![Point4::origin(); count], vec![Point4::origin(); count]);
        for k in 0..count {
            let (mut a, mut d) = (nalgebra::Vector4::zeros(), nalgebra::Vector4::zeros());
            for j in 0..=fd {
                let c = if along_u { cp[k][span - fd + j] } else { cp[span - fd + j][k] };
                a += c.coords * b[0][j];
                d += c.coords * b[1][j];
            }
            points[k] = Point4::from(a);
            across[k] = Point4::from(d);
        }
        let (knots, degree) = if along_u { (ku, p) } else { (kv, q) };
        IsoLine { knots, degree, points, across }
    }

    /// S, ∂S/∂t along the line and ∂S/∂s across it, at t.
    pub(crate) fn first_derivatives(&self, t: f64) -> (Vector3, Vector3, Vector3) {
        let (p, last) = (self.degree, self.points.len() - 1);
        let span = find_span(self.knots, last, p, t);
        let b = first_basis(self.knots, span, p, t);
        let (mut a, mut at, mut ac) =
            (nalgebra::Vector4::zeros(), nalgebra::Vector4::zeros(), nalgebra::Vector4::zeros());
        let first = span - p;
        for (i, (n, dn)) in b[0].iter().zip(&b[1]).take(p + 1).enumerate() {
            let (c, d) = (self.points[first + i].coords, self.across[first + i].coords);
            a += c * *n;
            at += c * *dn;
            ac += d * *n;
        }
        let s = a.xyz() / a.w;
        (s, (at.xyz() - s * at.w) / a.w, (ac.xyz() - s * ac.w) / a.w)
    }
}

/// The basis functions and their first derivatives at t ([`basis_derivatives`] of order 1), in
/// arrays of the maximal degree (filled up to `p`), computed in small ones for the usual degrees.
fn first_basis(knots: &[f64], span: usize, p: usize, t: f64) -> [[f64; M]; 2] {
    let mut out = [[0.0; M]; 2];
    if p < SMALL {
        let mut b = [[0.0; SMALL]; 3];
        basis_derivatives::<SMALL>(knots, span, p, t, 1, &mut b);
        for k in 0..2 {
            out[k][..SMALL].copy_from_slice(&b[k]);
        }
    } else {
        let mut b = [[0.0; M]; 3];
        basis_derivatives::<M>(knots, span, p, t, 1, &mut b);
        out.copy_from_slice(&b[..2]);
    }
    out
}

/// The point of [`surface_derivatives`] as a point.
pub(crate) fn as_point(v: &Vector3) -> Point3 {
    Point3::from(*v)
}

/// The point of homogeneous coordinates (wx, wy, wz, w): (x, y, z) as curvo divides them, or
/// NaN coordinates where w = 0 (curvo's own surface `point_at` panics there).
pub(crate) fn projected(h: &nalgebra::Vector4<f64>) -> crate::Point3 {
    let w = h[3];
    if w != 0.0 {
        crate::Point3::new(h[0] / w, h[1] / w, h[2] / w)
    } else {
        crate::Point3::new(f64::NAN, f64::NAN, f64::NAN)
    }
}
