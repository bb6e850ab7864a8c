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
}
