//! Writes the IGES model of the paper's Fig. 5 case: a plate whose top is a rippled NURBS
//! surface, inside a far-field box.
//!
//! `cargo run -p sourcegrid-geometry --example ripple -- examples/ripple.igs`
//!
//! The plate spans x ∈ [0, L], y ∈ [0, W], z ∈ [0, z(x)] with z(x) the cubic B-spline whose
//! control points sit at the Greville abscissae xᵢ of a clamped uniform knot vector with heights
//! z₀ + a·sin(2πxᵢ/λ) (so x is exactly linear in u, and the ripple crests run along y). The top
//! and the two long sides share that curve, the bottom its straight shadow: every edge is the
//! same B-spline on both of its faces. Faces are untrimmed NURBS (entity 128), the far field a
//! box of bilinear patches.

use geometry::brep::{sew, RawFace};
use geometry::primitives::box_faces;
use geometry::tolerance::Tolerances;
use geometry::{Point3, Surface, Tag};

/// Length, width, base height, ripple amplitude and wavelength, cubic spans.
const L: f64 = 4.0;
const W: f64 = 2.0;
const Z0: f64 = 0.5;
const AMPLITUDE: f64 = 0.08;
const WAVELENGTH: f64 = 1.0;
const SPANS: usize = 48;

fn main() {
    let out = std::env::args().nth(1).unwrap_or_else(|| "ripple.igs".into());
    let degree = 3;
    let n = SPANS + degree;
    let mut knots = vec![0.0; degree + 1];
    knots.extend((1..SPANS).map(|k| k as f64 / SPANS as f64));
    knots.extend(vec![1.0; degree + 1]);
    // Greville abscissae: the mean of each control point's `degree` interior knots.
    let x: Vec<f64> = (0..n).map(|i| L * knots[i + 1..=i + degree].iter().sum::<f64>() / degree as f64).collect();
    let z: Vec<f64> = x.iter().map(|&x| Z0 + AMPLITUDE * (2.0 * std::f64::consts::PI * x / WAVELENGTH).sin()).collect();
    // A (3, 1) surface between two rows of control points (u fastest, as IGES stores them).
    let ruled = |row0: &dyn Fn(usize) -> Point3, row1: &dyn Fn(usize) -> Point3| -> Surface {
        let points: Vec<Point3> = (0..n).map(row0).chain((0..n).map(row1)).collect();
        Surface::from_raw((degree, 1), (knots.clone(), vec![0.0, 0.0, 1.0, 1.0]), (n, 2), &vec![1.0; 2 * n], &points)
            .expect("a valid B-spline surface")
    };
    let bilinear = |p: [Point3; 4]| -> Surface {
        let k = vec![0.0, 0.0, 1.0, 1.0];
        Surface::from_raw((1, 1), (k.clone(), k), (2, 2), &[1.0; 4], &p).expect("a valid bilinear patch")
    };
    let (top_z0, top_z1) = (z[0], z[n - 1]);
    let faces = vec![
        RawFace::untrimmed(
            ruled(&|i| Point3::new(x[i], 0.0, z[i]), &|i| Point3::new(x[i], W, z[i])),
            0,
            "bspline",
            "ripple top".into(),
        ),
        RawFace::untrimmed(
            ruled(&|i| Point3::new(x[i], 0.0, 0.0), &|i| Point3::new(x[i], W, 0.0)),
            1,
            "bspline",
            "bottom".into(),
        ),
        RawFace::untrimmed(
            ruled(&|i| Point3::new(x[i], 0.0, 0.0), &|i| Point3::new(x[i], 0.0, z[i])),
            1,
            "bspline",
            "side y = 0".into(),
        ),
        RawFace::untrimmed(
            ruled(&|i| Point3::new(x[i], W, 0.0), &|i| Point3::new(x[i], W, z[i])),
            1,
            "bspline",
            "side y = W".into(),
        ),
        RawFace::untrimmed(
            bilinear([
                Point3::new(0.0, 0.0, 0.0),
                Point3::new(0.0, W, 0.0),
                Point3::new(0.0, 0.0, top_z0),
                Point3::new(0.0, W, top_z0),
            ]),
            1,
            "bspline",
            "end x = 0".into(),
        ),
        RawFace::untrimmed(
            bilinear([
                Point3::new(L, 0.0, 0.0),
                Point3::new(L, W, 0.0),
                Point3::new(L, 0.0, top_z1),
                Point3::new(L, W, top_z1),
            ]),
            1,
            "bspline",
            "end x = L".into(),
        ),
    ];
    let mut all = faces;
    all.extend(box_faces(Point3::new(-2.0, -2.0, -2.0), Point3::new(L + 2.0, W + 2.0, 3.0), 2).expect("a box"));
    let tags = ["ripple", "plate", "farfield"].map(|name| Tag { name: name.into(), bc: 0 }).to_vec();
    let tol = Tolerances::for_model(RawFace::extent(&all).diagonal(), None);
    let model = sew(all, tags, tol, "M", Vec::new());
    assert!(model.shells.iter().all(|s| s.closed), "the plate or the box is not closed");
    std::fs::write(&out, geometry::iges::write_model(&model)).expect("the IGES file is written");
    eprintln!("{out}: {} faces, {} shells", model.faces.len(), model.shells.len());
}
