//! The local linear map of the sizing metric, T with M = TᵀT (Peraire, Peiró & Morgan 1992):
//! T e = (I − ddᵀ) e / h + (d·e) d / H for the size (h, H, d) of SPEC §2. A tetrahedron that is
//! regular with unit edges after T is the one the metric asks for; distances and shape are
//! measured after T, intersections in model space.

use sizing::Size;

use crate::predicates::P;
use crate::vector::dot;

/// T (and T⁻¹) at one place.
#[derive(Clone, Copy, Debug)]
pub struct Map {
    d: P,
    h: f64,
    big_h: f64,
}

impl Map {
    /// The map of a size.
    pub fn of(size: &Size) -> Map {
        let d = [size.direction.x, size.direction.y, size.direction.z];
        Map { d, h: size.spacing, big_h: size.secondary }
    }

    /// The shortest: min(h, H).
    pub fn shortest(&self) -> f64 {
        self.h.min(self.big_h)
    }

    /// Half the width along axis k of the box around the unit metric ball {e : |Te| ≤ 1}:
    /// √((M⁻¹)ₖₖ) = √(h² + (H² − h²) dₖ²), with M⁻¹ = h²(I − ddᵀ) + H²ddᵀ.
    pub fn extent(&self, k: usize) -> f64 {
        (self.h * self.h + (self.big_h * self.big_h - self.h * self.h) * self.d[k] * self.d[k]).sqrt()
    }

    /// T e.
    #[inline]
    pub fn map(&self, e: &P) -> P {
        let s = dot(&self.d, e) * (1.0 / self.big_h - 1.0 / self.h);
        [0, 1, 2].map(|k| e[k] / self.h + s * self.d[k])
    }

    /// T⁻¹ e.
    #[inline]
    pub fn unmap(&self, e: &P) -> P {
        let s = dot(&self.d, e) * (self.big_h - self.h);
        [0, 1, 2].map(|k| e[k] * self.h + s * self.d[k])
    }
}

/// The metric M itself, symmetric: [m₀₀, m₁₁, m₂₂, m₀₁, m₀₂, m₁₂]. Where a map at one place
/// is not enough (a tetrahedron's quality from its four nodes' sizes), tensors are averaged.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tensor(pub [f64; 6]);

impl Tensor {
    /// M = (I − ddᵀ)/h² + ddᵀ/H² of a size: [`Size::metric`]'s six entries, evaluated here
    /// without the 3 × 3 product (taking them from `Size::metric` rounds differently and moves
    /// the stretched grids of docs/volume.md by a few tetrahedra).
    pub fn of(size: &Size) -> Tensor {
        let d = [size.direction.x, size.direction.y, size.direction.z];
        let (a, b) = (1.0 / (size.spacing * size.spacing), 1.0 / (size.secondary * size.secondary));
        let c = b - a;
        Tensor([
            a + c * d[0] * d[0],
            a + c * d[1] * d[1],
            a + c * d[2] * d[2],
            c * d[0] * d[1],
            c * d[0] * d[2],
            c * d[1] * d[2],
        ])
    }

    /// eᵀ M e: the squared metric length of e.
    #[inline]
    pub fn quad(&self, e: &P) -> f64 {
        let m = &self.0;
        m[0] * e[0] * e[0]
            + m[1] * e[1] * e[1]
            + m[2] * e[2] * e[2]
            + 2.0 * (m[3] * e[0] * e[1] + m[4] * e[0] * e[2] + m[5] * e[1] * e[2])
    }

    /// det M.
    pub fn det(&self) -> f64 {
        let [a, b, c, d, e, f] = self.0;
        a * (b * c - f * f) - d * (d * c - f * e) + e * (d * f - b * e)
    }

    /// The adjugate det(M)·M⁻¹ (symmetric): for T with M = TᵀT, |Tu × Tv|² = nᵀ adj(M) n with
    /// n = u × v, so areas after the map need no root of M.
    pub fn adjugate(&self) -> Tensor {
        let [a, b, c, d, e, f] = self.0;
        Tensor([b * c - f * f, a * c - e * e, a * b - d * d, e * f - d * c, d * f - b * e, d * e - a * f])
    }

    /// The mean of some tensors.
    pub fn mean(ms: &[Tensor]) -> Tensor {
        let n = ms.len() as f64;
        Tensor(std::array::from_fn(|k| ms.iter().map(|m| m.0[k]).sum::<f64>() / n))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use geometry::Vector3;

    #[test]
    fn map_is_the_metric_root_and_unmap_its_inverse() {
        let d = Vector3::new(1.0, 2.0, 2.0) / 3.0;
        let size = Size { spacing: 0.1, secondary: 0.8, direction: d };
        let m = Map::of(&size);
        let e = [0.3, -0.2, 0.5];
        let te = m.map(&e);
        // |Te|² = eᵀMe.
        let ev = Vector3::new(e[0], e[1], e[2]);
        let len = size.length(&ev);
        assert!((dot(&te, &te).sqrt() - len).abs() < 1e-12 * len);
        let back = m.unmap(&te);
        for k in 0..3 {
            assert!((back[k] - e[k]).abs() < 1e-14);
        }
        // The box of the unit metric ball: no unit metric vector reaches past it, and the
        // ellipsoid touches it (at M⁻¹eₖ/√(M⁻¹)ₖₖ).
        for k in 0..3 {
            let mut e = [0.0; 3];
            e[k] = 1.0;
            let minv = m.unmap(&m.unmap(&e)); // T⁻¹T⁻ᵀ = M⁻¹ (T symmetric)
            let touch = minv.map(|x| x / minv[k].sqrt());
            let t = m.map(&touch);
            assert!((dot(&t, &t) - 1.0).abs() < 1e-12);
            assert!((touch[k] - m.extent(k)).abs() < 1e-12);
        }
        // Along d a unit metric step is H long; across it, h.
        let along = m.unmap(&[d.x, d.y, d.z]);
        assert!((dot(&along, &along).sqrt() - 0.8).abs() < 1e-12);
    }

    #[test]
    fn tensor_is_the_map_squared() {
        let d = Vector3::new(2.0, -1.0, 2.0) / 3.0;
        let size = Size { spacing: 0.2, secondary: 1.4, direction: d };
        let (m, t) = (Map::of(&size), Tensor::of(&size));
        let (u, v) = ([0.3, -0.2, 0.5], [-0.1, 0.7, 0.2]);
        let tu = m.map(&u);
        assert!((t.quad(&u) - dot(&tu, &tu)).abs() < 1e-12 * dot(&tu, &tu));
        // det M = 1/(h⁴H²), the eigenvalues 1/h², 1/h², 1/H².
        let det = 1.0 / (0.2f64.powi(4) * 1.4 * 1.4);
        assert!((t.det() - det).abs() < 1e-12 * det);
        // |Tu × Tv|² = nᵀ adj(M) n.
        let tv = m.map(&v);
        let c = crate::vector::cross(&tu, &tv);
        let n = crate::vector::cross(&u, &v);
        let want = dot(&c, &c);
        assert!((t.adjugate().quad(&n) - want).abs() < 1e-12 * want);
    }
}
