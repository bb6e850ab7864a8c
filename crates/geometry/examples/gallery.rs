//! Writes the IGES models of the gallery's cases that the primitives cannot make:
//! `ripple.igs` (paper Fig. 5), `capsule.igs` (the stand-in for the Apollo LAV of Figs. 12–13)
//! and `wing-body.igs` (the sonic-boom wing–body of Figs. 16–17).
//!
//! `cargo run -p sourcegrid-geometry --example gallery -- examples`
//!
//! **Ripple.** A plate spanning x ∈ [0, L], y ∈ [0, W], z ∈ [0, z(x)] with z(x) the cubic
//! B-spline whose control points sit at the Greville abscissae xᵢ of a clamped uniform knot
//! vector with heights z₀ + a·sin(2πxᵢ/λ) (so x is exactly linear in u, and the ripple crests
//! run along y). The top and the two long sides share that curve, the bottom its straight
//! shadow: every edge is the same B-spline on both of its faces. Faces are untrimmed NURBS
//! (entity 128), the far field a box of bilinear patches.
//!
//! **Capsule.** A body of revolution about x, flow from −x: a spherical heat shield of radius
//! Rₙ = 2.4 with its nose at the origin, a shoulder torus of radius r_s = 0.1 tangent to it where
//! the body is widest (radius 1), a back cone of half-angle 33° tangent to the shoulder, and a flat
//! apex disk of radius 0.2. Every profile piece is revolved exactly (rational quadratic around);
//! consecutive pieces share their circles. Far field: a box.
//!
//! **Wing–body.** A half model on the symmetry plane y = 0 without a boolean union: a
//! slab-sided fuselage (x ∈ [0, 10], half-width 0.5, z ∈ [−0.5, 0.5]) whose flat side y = 0.5
//! carries the root of a swept NACA 0012 wing (root chord 3 at x = 4, tip chord 1, span 4, 45°
//! leading-edge sweep) as a hole, so the wing's root section is an edge shared by the wing and
//! the fuselage side. The symmetry plane has the fuselage's section as a hole; the far field is
//! the half box y ≥ 0 that leaves room below the body for the boom's waves.

use geometry::brep::{sew, RawFace};
use geometry::primitives::box_faces;
use geometry::tolerance::Tolerances;
use geometry::{Point3, Surface, Tag, Vector3};

/// Length, width, base height, ripple amplitude and wavelength, cubic spans.
const L: f64 = 4.0;
const W: f64 = 2.0;
const Z0: f64 = 0.5;
const AMPLITUDE: f64 = 0.08;
const WAVELENGTH: f64 = 1.0;
const SPANS: usize = 48;

fn main() {
    let dir = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".into()));
    write(&dir.join("ripple.igs"), ripple(), &["ripple", "plate", "farfield"]);
    write(&dir.join("capsule.igs"), capsule(), &["shield", "shoulder", "backshell", "apex", "farfield"]);
    write(&dir.join("wing-body.igs"), wing_body(), &["fuselage", "wing", "symmetry", "farfield"]);
}

/// Sew `faces` (tags index `tags`), check every shell is closed, write IGES.
fn write(out: &std::path::Path, faces: Vec<RawFace>, tags: &[&str]) {
    let tags = tags.iter().map(|&name| Tag::new(name, 0)).collect();
    let tol = Tolerances::for_model(RawFace::extent(&faces).diagonal(), None);
    let model = sew(faces, tags, tol, "M", Vec::new());
    assert!(model.shells.iter().all(|s| s.closed), "{}: a shell is not closed", out.display());
    std::fs::write(out, geometry::iges::write_model(&model)).expect("the IGES file is written");
    eprintln!("{}: {} faces, {} shells", out.display(), model.faces.len(), model.shells.len());
}

/// The rippled plate (tags 0 top, 1 the rest) in its far-field box (tag 2).
fn ripple() -> Vec<RawFace> {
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
    all
}

/// The capsule (tags 0 shield, 1 shoulder, 2 back shell, 3 apex) in its far-field box (tag 4).
fn capsule() -> Vec<RawFace> {
    use geometry::Curve;
    use std::f64::consts::{FRAC_PI_2, PI};
    const NOSE: f64 = 2.4;
    const SHOULDER: f64 = 0.1;
    const RADIUS: f64 = 1.0;
    const HALF_ANGLE: f64 = 33.0;
    const APEX: f64 = 0.2;
    let (x, y) = (Vector3::x(), Vector3::y());
    // The shield ends at φ₁ where the shoulder's widest point has the body's radius:
    // (Rₙ − r_s) sin φ₁ + r_s = R.
    let phi1 = ((RADIUS - SHOULDER) / (NOSE - SHOULDER)).asin();
    let shield = Curve::arc(Point3::new(NOSE, 0.0, 0.0), -x, y, NOSE, 0.0, phi1).expect("shield arc");
    // The shoulder's centre: the shield's end point moved r_s back along the shield's normal.
    let p1 = Point3::new(NOSE - NOSE * phi1.cos(), NOSE * phi1.sin(), 0.0);
    let normal1 = Vector3::new(-phi1.cos(), phi1.sin(), 0.0);
    let c = p1 - normal1 * SHOULDER;
    let theta = HALF_ANGLE.to_radians();
    // Normal angles on the shoulder, from the back cone's (90° − θ) to the shield's (180° − φ₁).
    let shoulder = Curve::arc(c, x, y, SHOULDER, FRAC_PI_2 - theta, PI - phi1).expect("shoulder arc");
    let p2 = c + Vector3::new(theta.sin(), theta.cos(), 0.0) * SHOULDER;
    let run = (p2.y - APEX) / theta.sin();
    let p3 = p2 + Vector3::new(theta.cos(), -theta.sin(), 0.0) * run;
    let back = Curve::line(p2, p3);
    let revolve = |profile: &Curve, tag: usize, name: &str| {
        let s = Surface::revolve(profile, &Point3::origin(), &x, 2.0 * PI).expect("a surface of revolution");
        RawFace::untrimmed(s, tag, "revolution", name.into())
    };
    let rim = Curve::arc(Point3::new(p3.x, 0.0, 0.0), y, Vector3::z(), APEX, 0.0, 2.0 * PI).expect("apex rim");
    let apex = geometry::brep::planar_face(p3, y, Vector3::z(), vec![vec![rim]], 3, "plane", "apex".into())
        .expect("the apex disk");
    let mut all = vec![
        revolve(&shield, 0, "heat shield"),
        revolve(&shoulder, 1, "shoulder"),
        revolve(&back, 2, "back shell"),
        apex,
    ];
    all.extend(box_faces(Point3::new(-4.0, -4.0, -4.0), Point3::new(12.0, 4.0, 4.0), 4).expect("a box"));
    all
}

/// The half wing–body (tags 0 fuselage, 1 wing, 2 symmetry plane) in its half far-field box (3).
fn wing_body() -> Vec<RawFace> {
    use geometry::brep::planar_face;
    use geometry::primitives::{wing_faces, Naca4, WingSpec};
    use geometry::Curve;
    const LENGTH: f64 = 10.0;
    const HALF_WIDTH: f64 = 0.5;
    const HALF_HEIGHT: f64 = 0.5;
    let (lo, hi) = (Point3::new(0.0, 0.0, -HALF_HEIGHT), Point3::new(LENGTH, HALF_WIDTH, HALF_HEIGHT));
    // The fuselage: a box without its y = 0 side (the symmetry plane) and its y = W side (the
    // wing's root goes through it); box_faces lists x−, x+, y−, y+, z−, z+.
    let mut body = box_faces(lo, hi, 0).expect("a box");
    body.remove(3);
    body.remove(2);
    let spec = WingSpec {
        section: Naca4::parse("0012").expect("a NACA section"),
        root_chord: 3.0,
        tip_chord: 1.0,
        span: 4.0,
        sweep_deg: 45.0,
        origin: [4.0, HALF_WIDTH, 0.0],
    };
    let mut wing = wing_faces(&spec, 1).expect("a wing");
    // wing_faces lists upper, lower, root cap, tip cap: the root cap's loop becomes the hole.
    let root = wing.remove(2);
    let hole: Vec<Curve> = root.loops[0].coedges.iter().map(|c| c.curve.clone().expect("a model curve")).collect();
    let rectangle = |y: f64, a: (f64, f64), b: (f64, f64)| -> Vec<Curve> {
        let c = [(a.0, a.1), (b.0, a.1), (b.0, b.1), (a.0, b.1)].map(|(x, z)| Point3::new(x, y, z));
        (0..4).map(|k| Curve::line(c[k], c[(k + 1) % 4])).collect()
    };
    let section = rectangle(HALF_WIDTH, (0.0, -HALF_HEIGHT), (LENGTH, HALF_HEIGHT));
    let side = planar_face(
        Point3::new(0.0, HALF_WIDTH, 0.0),
        Vector3::x(),
        Vector3::z(),
        vec![section, hole],
        0,
        "plane",
        "fuselage side".into(),
    )
    .expect("the fuselage side");
    let (f0, f1) = (Point3::new(-6.0, 0.0, -16.0), Point3::new(26.0, 12.0, 8.0));
    let plane = planar_face(
        Point3::origin(),
        Vector3::x(),
        Vector3::z(),
        vec![rectangle(0.0, (f0.x, f0.z), (f1.x, f1.z)), rectangle(0.0, (0.0, -HALF_HEIGHT), (LENGTH, HALF_HEIGHT))],
        2,
        "plane",
        "symmetry plane".into(),
    )
    .expect("the symmetry plane");
    let mut farfield = box_faces(f0, f1, 3).expect("a box");
    farfield.remove(2);
    let mut all = body;
    all.push(side);
    all.extend(wing);
    all.push(plane);
    all.extend(farfield);
    all
}
