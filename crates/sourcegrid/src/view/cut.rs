//! The spacing on stacks of planar cuts, sampled by the sizing field when the page is written:
//! for each axis, [`ViewOptions::positions`](super::ViewOptions) planes across the region at the
//! centres of equal slabs, each a raster of h at its pixels' centres, evaluated by the field or,
//! in blocks where the field is smooth, interpolated to 0.2 % ([`BLOCK_TOLERANCE`]).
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

/// Largest difference in ln h between a block's interpolation at its centre and the field's
/// value there for the block to be interpolated (0.2 % in h).
const BLOCK_TOLERANCE: f64 = 2e-3;

/// The node pixels of blocks along a raster side of `n` pixels: every [`BLOCK`]th and the last.
fn block_nodes(n: usize) -> Vec<usize> {
    let mut v: Vec<usize> = (0..n).step_by(BLOCK).collect();
    if *v.last().expect("a raster has pixels") != n - 1 {
        v.push(n - 1);
    }
    v
}

/// h on a `width` × `height` raster whose pixel (i, j) is at `at(i, j)`. h is evaluated at
/// the block nodes; a block is filled by bilinear interpolation of ln h where that matches the
/// field at its centre to [`BLOCK_TOLERANCE`], and evaluated at every pixel elsewhere (near a
/// source's edge, or where h is small against the block).
fn raster(field: &SizingField, at: &(dyn Fn(usize, usize) -> Point3 + Sync), width: usize, height: usize) -> Vec<f64> {
    let ln_h = |i: usize, j: usize| field.spacing(&at(i, j)).ln();
    if width < 2 || height < 2 {
        return (0..width * height).map(|k| ln_h(k % width, k / width).exp()).collect();
    }
    let (ni, nj) = (block_nodes(width), block_nodes(height));
    let nodes: Vec<f64> = nj.par_iter().flat_map_iter(|&j| ni.iter().map(move |&i| ln_h(i, j))).collect();
    let node = |a: usize, b: usize| nodes[a + b * ni.len()];
    let rows: Vec<Vec<f64>> = (0..nj.len() - 1)
        .into_par_iter()
        .map(|b| {
            let (j0, j1) = (nj[b], nj[b + 1]);
            let rows = if b + 2 == nj.len() { j1 + 1 - j0 } else { j1 - j0 };
            let mut out = vec![0.0; rows * width];
            for a in 0..ni.len() - 1 {
                let (i0, i1) = (ni[a], ni[a + 1]);
                let cols = if a + 2 == ni.len() { i1 + 1 - i0 } else { i1 - i0 };
                let c = [node(a, b), node(a + 1, b), node(a, b + 1), node(a + 1, b + 1)];
                let lerp = |i: usize, j: usize| {
                    let (s, t) = ((i - i0) as f64 / (i1 - i0) as f64, (j - j0) as f64 / (j1 - j0) as f64);
                    (1.0 - t) * ((1.0 - s) * c[0] + s * c[1]) + t * ((1.0 - s) * c[2] + s * c[3])
                };
                let (ic, jc) = ((i0 + i1) / 2, (j0 + j1) / 2);
                let smooth = (lerp(ic, jc) - ln_h(ic, jc)).abs() <= BLOCK_TOLERANCE;
                for j in j0..j0 + rows {
                    for i in i0..i0 + cols {
                        let v = if smooth { lerp(i, j) } else { ln_h(i, j) };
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

/// h of code `q` in a range (the page's formula, for tests).
pub fn spacing_of(range: [f64; 2], q: u16) -> f64 {
    range[0] * (range[1] / range[0]).powf(q as f64 / LEVELS)
}

/// A stack's codes as h, Sub filter undone (what the page computes, for tests).
pub fn decoded(range: [f64; 2], stack: &Stack) -> Vec<f64> {
    let bytes = blob::decode(&stack.codes);
    let mut q: Vec<u16> = bytes.chunks_exact(2).map(|b| u16::from_le_bytes([b[0], b[1]])).collect();
    for row in q.chunks_mut(stack.width) {
        for i in 1..row.len() {
            row[i] = row[i].wrapping_add(row[i - 1]);
        }
    }
    q.into_iter().map(|q| spacing_of(range, q)).collect()
}
