//! The spacing on stacks of planar cuts, sampled by the sizing field when the page is written:
//! for each axis, [`ViewOptions::positions`](super::ViewOptions) planes across the region at the
//! centres of equal slabs, each a raster of h at its pixels' centres, evaluated by the field or,
//! in blocks where the field is checked smooth, interpolated to about 0.2 % ([`BLOCK_TOLERANCE`]).
//!
//! The samples travel as 16-bit codes of log h over the range of all the cuts, so that the page's
//! colours and its readout agree across axes: code q stands for h = lo·(hi/lo)^(q/65535), which is
//! h to a relative 1.6·10⁻⁵ per decade of the range. Each raster row is sent as the differences
//! of neighbouring codes (PNG's "Sub" filter, modulo 2¹⁶), which a smooth field makes small and
//! zlib then packs tightly.

use geometry::{Aabb, Point3};
use rayon::prelude::*;
use serde::Serialize;
use sizing::SizingField;

use super::blob::{self, Blob};

/// Largest code of log h.
const LEVELS: f64 = 65535.0;

/// One axis's planes.
#[derive(Clone, Debug, Serialize)]
pub struct Stack {
    /// 0, 1, 2 for x, y, z.
    pub axis: usize,
    /// The in-plane axes (right, up).
    pub plane_axes: [usize; 2],
    /// The planes' positions along the axis.
    pub values: Vec<f64>,
    /// Raster width (along the first in-plane axis) and height.
    pub width: usize,
    pub height: usize,
    /// The raster's extent: [min, max] along each in-plane axis.
    pub extent: [[f64; 2]; 2],
    /// Least and largest h on each plane.
    pub min_spacing: Vec<f64>,
    pub max_spacing: Vec<f64>,
    /// The codes, plane after plane, row after row (from the least second coordinate up),
    /// Sub-filtered.
    pub codes: Blob,
}

/// All three stacks and the log range their codes span.
#[derive(Clone, Debug, Serialize)]
pub struct Cuts {
    /// h at code 0 and at code 65535.
    pub range: [f64; 2],
    pub stacks: Vec<Stack>,
}

/// The in-plane axes of a cut normal to `axis`.
pub fn plane_axes(axis: usize) -> [usize; 2] {
    match axis {
        0 => [1, 2],
        1 => [0, 2],
        _ => [0, 1],
    }
}

/// The side of a block of pixels that may be interpolated.
const BLOCK: usize = 4;

/// Largest difference in ln h between a block's bilinear interpolation from its corners and
/// the field at its check points for the block to be interpolated (0.2 % in h).
const BLOCK_TOLERANCE: f64 = 2e-3;

/// Every `step`th of `n` pixels along a side, and the last.
fn lattice(n: usize, step: usize) -> Vec<usize> {
    let mut v: Vec<usize> = (0..n).step_by(step).collect();
    if *v.last().expect("a raster has pixels") != n - 1 {
        v.push(n - 1);
    }
    v
}

/// The cell `[nodes[k], nodes[k + 1]]` holding pixel `i`, and the fraction of `i` in it.
fn cell_of(nodes: &[usize], i: usize) -> (usize, f64) {
    let k = (nodes.partition_point(|&n| n <= i).max(1) - 1).min(nodes.len() - 2);
    (k, (i - nodes[k]) as f64 / (nodes[k + 1] - nodes[k]) as f64)
}

/// The nodes in [lo, hi].
fn within(nodes: &[usize], lo: usize, hi: usize) -> &[usize] {
    &nodes[nodes.partition_point(|&n| n < lo)..nodes.partition_point(|&n| n <= hi)]
}

/// Bilinear interpolation of the corner values `c` (lower left, lower right, upper left, upper
/// right) at fractions (s, t).
fn bilinear(c: [f64; 4], s: f64, t: f64) -> f64 {
    (1.0 - t) * ((1.0 - s) * c[0] + s * c[1]) + t * ((1.0 - s) * c[2] + s * c[3])
}

/// h on a `width` × `height` raster whose pixel (i, j) is at `at(i, j)`.
///
/// ln h is evaluated on the lattice of every other pixel. A block of [`BLOCK`]² pixels whose
/// lattice points all agree with the bilinear interpolation of its corners to
/// [`BLOCK_TOLERANCE`] is filled by interpolating the lattice, cell by cell; any other block (a
/// source's edge, a crease where two sources meet, a clamp to the bounds, h small against the
/// block) is evaluated at every pixel.
fn raster(field: &SizingField, at: &(dyn Fn(usize, usize) -> Point3 + Sync), width: usize, height: usize) -> Vec<f64> {
    let ln_h = |i: usize, j: usize| field.spacing(&at(i, j)).ln();
    if width < 2 || height < 2 {
        return (0..width * height).map(|k| ln_h(k % width, k / width).exp()).collect();
    }
    let (li, lj) = (lattice(width, 2), lattice(height, 2));
    let (bi, bj) = (lattice(width, BLOCK), lattice(height, BLOCK));
    let fine: Vec<f64> = lj.par_iter().flat_map_iter(|&j| li.iter().map(move |&i| ln_h(i, j))).collect();
    let node = |i: usize, j: usize| {
        let (a, b) = (li.binary_search(&i).expect("on the lattice"), lj.binary_search(&j).expect("on the lattice"));
        fine[a + b * li.len()]
    };
    let rows: Vec<Vec<f64>> = (0..bj.len() - 1)
        .into_par_iter()
        .map(|b| {
            let (j0, j1) = (bj[b], bj[b + 1]);
            let j_end = if b + 2 == bj.len() { j1 + 1 } else { j1 };
            let mut out = vec![0.0; (j_end - j0) * width];
            for a in 0..bi.len() - 1 {
                let (i0, i1) = (bi[a], bi[a + 1]);
                let i_end = if a + 2 == bi.len() { i1 + 1 } else { i1 };
                let c = [node(i0, j0), node(i1, j0), node(i0, j1), node(i1, j1)];
                let frac = |x: usize, x0: usize, x1: usize| (x - x0) as f64 / (x1 - x0) as f64;
                let (ci, cj) = (within(&li, i0, i1), within(&lj, j0, j1));
                let smooth = cj.iter().all(|&j| {
                    ci.iter()
                        .all(|&i| (bilinear(c, frac(i, i0, i1), frac(j, j0, j1)) - node(i, j)).abs() <= BLOCK_TOLERANCE)
                });
                for j in j0..j_end {
                    for i in i0..i_end {
                        let v = if smooth {
                            let ((p, s), (q, t)) = (cell_of(&li, i), cell_of(&lj, j));
                            let (x0, x1, y0, y1) = (li[p], li[p + 1], lj[q], lj[q + 1]);
                            bilinear([node(x0, y0), node(x1, y0), node(x0, y1), node(x1, y1)], s, t)
                        } else if li.binary_search(&i).is_ok() && lj.binary_search(&j).is_ok() {
                            node(i, j)
                        } else {
                            ln_h(i, j)
                        };
                        out[(j - j0) * width + i] = v.exp();
                    }
                }
            }
            out
        })
        .collect();
    rows.concat()
}

/// h on one axis's planes through `region`: `positions` planes, the raster's longer side
/// `resolution` pixels (the shorter in proportion, at least 8).
fn sample(
    field: &SizingField,
    region: &Aabb,
    axis: usize,
    positions: usize,
    resolution: usize,
) -> (Vec<f64>, Vec<f64>, [usize; 2]) {
    let [a, b] = plane_axes(axis);
    let (wa, wb) = (region.max[a] - region.min[a], region.max[b] - region.min[b]);
    let long = wa.max(wb).max(f64::MIN_POSITIVE);
    let size = |w: f64| ((resolution as f64 * w / long).round() as usize).clamp(8, resolution);
    let (width, height) = (size(wa), size(wb));
    let centre = |k: usize, n: usize, lo: f64, w: f64| lo + w * (k as f64 + 0.5) / n as f64;
    let values: Vec<f64> =
        (0..positions).map(|k| centre(k, positions, region.min[axis], region.max[axis] - region.min[axis])).collect();
    let h: Vec<f64> = values
        .iter()
        .flat_map(|&value| {
            let at = |i: usize, j: usize| {
                let mut p = Point3::origin();
                p[axis] = value;
                p[a] = centre(i, width, region.min[a], wa);
                p[b] = centre(j, height, region.min[b], wb);
                p
            };
            raster(field, &at, width, height)
        })
        .collect();
    (values, h, [width, height])
}

/// The cuts of `field` through `region`.
pub fn cuts(field: &SizingField, region: &Aabb, positions: usize, resolution: usize) -> Cuts {
    let sampled: Vec<_> = (0..3).map(|axis| sample(field, region, axis, positions, resolution)).collect();
    let all = sampled.iter().flat_map(|s| s.1.iter().copied());
    let (lo, hi) = all.fold((f64::INFINITY, 0.0f64), |(lo, hi), h| (lo.min(h), hi.max(h)));
    let span = (hi / lo).ln();
    let code = |h: f64| if span > 0.0 { ((h / lo).ln() / span * LEVELS).round().clamp(0.0, LEVELS) as u16 } else { 0 };
    let stacks = sampled
        .into_iter()
        .enumerate()
        .map(|(axis, (values, h, [width, height]))| {
            let plane = width * height;
            let extreme = |f: fn(f64, f64) -> f64, start: f64| -> Vec<f64> {
                h.chunks(plane).map(|p| p.iter().copied().fold(start, f)).collect()
            };
            let mut codes: Vec<u16> = h.iter().map(|&v| code(v)).collect();
            for row in codes.chunks_mut(width) {
                for i in (1..row.len()).rev() {
                    row[i] = row[i].wrapping_sub(row[i - 1]);
                }
            }
            let [a, b] = plane_axes(axis);
            Stack {
                axis,
                plane_axes: [a, b],
                values,
                width,
                height,
                extent: [[region.min[a], region.max[a]], [region.min[b], region.max[b]]],
                min_spacing: extreme(f64::min, f64::INFINITY),
                max_spacing: extreme(f64::max, 0.0),
                codes: blob::u16s(&codes),
            }
        })
        .collect();
    Cuts { range: [lo, hi], stacks }
}
