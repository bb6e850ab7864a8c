//! Half models closed by a symmetry plane: the free loops found on the plane, and the far fields
//! cut by it, against closed-form areas and volumes (the root section's area by Green's theorem on
//! its curves, independent of the face integrator).

use std::f64::consts::PI;

use geometry::brep::{sew, Plane, RawFace};
use geometry::primitives::{half_box_faces, half_sphere_faces, wing_faces, HalfTags, Naca4, Side, WingSpec};
use geometry::quadrature::integrate8;
use geometry::tolerance::Tolerances;
use geometry::{Curve, Model, Point3, Tag};

const Y0: Plane = Plane { axis: 1, value: 0.0 };

fn tags() -> Vec<Tag> {
    ["wing", "farfield", "symmetry"].iter().map(|n| Tag::new(n.to_string(), 0)).collect()
}

const HALF: HalfTags = HalfTags { sides: [1; 6], plane: 2 };

fn sewn(faces: Vec<RawFace>, size: f64) -> Model {
    let m = sew(faces, tags(), Tolerances::for_model(size, None), "model", Vec::new());
    m.validate().unwrap_or_else(|e| panic!("invalid topology: {e:?}"));
    m
}

/// A NACA 0012 wing of chord 1 from y = 0 to y = 2, with (closed) or without its root cap.
fn wing(closed: bool) -> Model {
    let spec = WingSpec {
        section: Naca4::parse("0012").unwrap(),
        root_chord: 1.0,
        tip_chord: 0.6,
        span: 2.0,
        sweep_deg: 20.0,
        origin: [0.0; 3],
    };
    let mut faces = wing_faces(&spec, 0).unwrap();
    assert_eq!(faces[2].origin, "primitive wing root cap");
    if !closed {
        faces.remove(2);
    }
    sewn(faces, 3.0)
}

/// |½ ∮ (z dx − x dz)| over a loop of curves in the plane y = 0: the area it encloses.
fn green_area(lp: &[Curve]) -> f64 {
    let mut sum = 0.0;
    for c in lp {
        let (t0, t1) = c.range();
        let b: Vec<f64> = [t0].into_iter().chain(c.breaks()).chain([t1]).collect();
        for w in b.windows(2) {
            sum += integrate8(w[0], w[1], |t| {
                let (p, d, _) = c.derivatives(t);
                0.5 * (p.z * d.x - p.x * d.z)
            });
        }
    }
    sum.abs()
}

fn face_tagged(m: &Model, name: &str) -> usize {
    let f = m.faces_tagged(name);
    assert_eq!(f.len(), 1, "{name}");
    f[0].index()
}

#[test]
fn planes_parse() {
    assert_eq!(Plane::parse("y=0"), Ok(Plane { axis: 1, value: 0.0 }));
    assert_eq!(Plane::parse(" Z = -1.5 "), Ok(Plane { axis: 2, value: -1.5 }));
    for bad in ["y", "w=0", "y=", "y=zero", "y=inf", "=1"] {
        assert!(Plane::parse(bad).is_err(), "{bad}");
    }
}

#[test]
fn an_open_root_is_one_free_loop_on_the_plane() {
    let open = wing(false);
    let free = open.free_loops_on(&Y0);
    assert!(free.off_plane.is_empty() && free.branch_points.is_empty(), "{free:?}");
    assert_eq!(free.loops.len(), 1);
    let lp = &free.loops[0];
    assert_eq!(lp.len(), 2, "upper and lower root edges");
    // Each curve starts where the previous one ends, and lies on the plane.
    for k in 0..lp.len() {
        let (a, b) = (lp[k].ends().1, lp[(k + 1) % lp.len()].ends().0);
        assert!((a - b).norm() < 1e-12, "{a} {b}");
        for (_, p) in lp[k].sample(64) {
            assert!(p.y.abs() < 1e-12, "{p}");
        }
    }
    // The fitted curves (the wing's faces carry no model-space curves) enclose the root cap's area.
    let closed = wing(true);
    let cap = closed.faces.iter().find(|f| f.origin == "primitive wing root cap").unwrap().area;
    assert!((green_area(lp) - cap).abs() < 1e-9 * cap, "{} vs {cap}", green_area(lp));
    // The NACA 0012 section of chord 1 (closed trailing edge): 10 t (0.2969·2/3 − 0.1260/2 −
    // 0.3516/3 + 0.2843/4 − 0.1036/5) = 0.680883 t, to the sections' interpolation.
    assert!((cap - 0.680_883 * 0.12).abs() < 1e-4 * cap, "{cap}");
}

#[test]
fn an_edge_off_the_plane_is_reported() {
    let open = wing(false);
    let free = open.free_loops_on(&Plane { axis: 1, value: 0.5 });
    assert!(free.loops.is_empty());
    assert_eq!(free.off_plane.len(), 2);
}

#[test]
fn a_hemisphere_closes_the_half_wing() {
    let open = wing(false);
    let holes = open.free_loops_on(&Y0).loops;
    let root = green_area(&holes[0]);
    let r = 30.0;
    let mut faces = open.to_raw(|_| true);
    faces.extend(half_sphere_faces(Point3::new(0.5, 0.0, 0.0), r, &Y0, Side::Above, &holes, HALF).unwrap());
    let m = sewn(faces, 3.0);
    assert!(m.open_edges().is_empty(), "{:?}", m.open_edges());
    assert_eq!(m.shells.len(), 1);
    assert!(m.shells[0].closed && m.shells[0].oriented);
    let sym = &m.faces[face_tagged(&m, "symmetry")];
    assert_eq!(sym.loops.len(), 2, "the disk and the root hole");
    let want = PI * r * r - root;
    assert!((sym.area - want).abs() < 1e-6 * root, "symmetry face {} vs {want}", sym.area);
    let wing_volume = wing(true).shells[0].volume;
    let want = 2.0 / 3.0 * PI * r.powi(3) - wing_volume;
    assert!((m.shells[0].volume - want).abs() < 1e-9 * want, "{} vs {want}", m.shells[0].volume);
}

#[test]
fn a_sphere_off_the_plane_keeps_the_cap_on_the_wing_side() {
    let open = wing(false);
    let holes = open.free_loops_on(&Y0).loops;
    let root = green_area(&holes[0]);
    let (r, h) = (20.0, 5.0);
    // The centre 5 above the plane: the kept cap is R + h high; its disk has radius² R² − h².
    let mut faces = open.to_raw(|_| true);
    faces.extend(half_sphere_faces(Point3::new(0.0, h, 1.0), r, &Y0, Side::Above, &holes, HALF).unwrap());
    let m = sewn(faces, 3.0);
    assert!(m.shells.len() == 1 && m.shells[0].closed && m.shells[0].oriented, "{:?}", m.open_edges());
    let sym = &m.faces[face_tagged(&m, "symmetry")];
    let want = PI * (r * r - h * h) - root;
    assert!((sym.area - want).abs() < 1e-6 * root, "{} vs {want}", sym.area);
    let a = r + h;
    let cap = PI * a * a * (3.0 * r - a) / 3.0;
    let want = cap - wing(true).shells[0].volume;
    assert!((m.shells[0].volume - want).abs() < 1e-9 * want, "{} vs {want}", m.shells[0].volume);
    // A plane that misses the sphere is refused.
    let e = half_sphere_faces(Point3::new(0.0, 25.0, 0.0), r, &Y0, Side::Above, &holes, HALF).unwrap_err();
    assert!(e.to_string().contains("does not cut"), "{e}");
}

#[test]
fn a_half_box_has_five_sides_and_the_plane() {
    let open = wing(false);
    let holes = open.free_loops_on(&Y0).loops;
    let root = green_area(&holes[0]);
    let (min, max) = (Point3::new(-10.0, -8.0, -6.0), Point3::new(12.0, 9.0, 7.0));
    let sides = HalfTags { sides: [3, 4, 5, 6, 7, 8], plane: 2 };
    let mut names = tags();
    names.extend(["xmin", "xmax", "ymin", "ymax", "zmin", "zmax"].iter().map(|n| Tag::new(n.to_string(), 0)));
    let mut faces = open.to_raw(|_| true);
    faces.extend(half_box_faces(min, max, &Y0, Side::Above, &holes, sides).unwrap());
    let m = sew(faces, names, Tolerances::for_model(3.0, None), "model", Vec::new());
    m.validate().unwrap();
    assert!(m.shells.len() == 1 && m.shells[0].closed && m.shells[0].oriented, "{:?}", m.open_edges());
    assert!(m.faces_tagged("ymin").is_empty(), "the side on the plane is the symmetry face");
    let sym = &m.faces[face_tagged(&m, "symmetry")];
    assert!((sym.area - (22.0 * 13.0 - root)).abs() < 1e-6 * root, "{}", sym.area);
    assert!((m.faces[face_tagged(&m, "ymax")].area - 22.0 * 13.0).abs() < 1e-9);
    assert!((m.faces[face_tagged(&m, "xmin")].area - 9.0 * 13.0).abs() < 1e-9, "the x sides are cut to y ≥ 0");
    let want = 22.0 * 9.0 * 13.0 - wing(true).shells[0].volume;
    assert!((m.shells[0].volume - want).abs() < 1e-9 * want);
    // The part below the plane is kept by Side::Below (no wing there: the rectangle has no hole).
    let below = half_box_faces(min, max, &Y0, Side::Below, &[], sides).unwrap();
    let m = sew(
        below,
        tags().into_iter().chain((0..6).map(|k| Tag::new(k.to_string(), 0))).collect(),
        Tolerances::for_model(30.0, None),
        "model",
        Vec::new(),
    );
    assert!(m.shells[0].closed && (m.shells[0].volume - 22.0 * 8.0 * 13.0).abs() < 1e-9);
}

/// The cap y ≥ 0 of a sphere of radius `r` about (cx, 0, 0): one face whose rim, on y = 0, is a
/// closed edge; with `rim` its model-space curve (a full circle, either way round).
fn dome(cx: f64, r: f64, rim: Option<bool>) -> Vec<RawFace> {
    let centre = Point3::new(cx, 0.0, 0.0);
    let mut f = half_sphere_faces(centre, r, &Y0, Side::Above, &[], HalfTags { sides: [0; 6], plane: 0 }).unwrap();
    f.truncate(1);
    if let Some(forward) = rim {
        let surface = f[0].surface.clone();
        for ce in &mut f[0].loops[0].coedges {
            let (t0, t1) = ce.pcurve.range();
            let image = |t: f64| {
                let p = ce.pcurve.point(t);
                surface.point(p.x, p.y)
            };
            let (a, b) = (image(t0), image(t0 + 0.25 * (t1 - t0)));
            if a.y.abs() < 1e-12 && b.y.abs() < 1e-12 && (a - b).norm() > 1e-6 {
                // The circle from `a` along the coedge: written forward, or backward and reversed
                // (as a file's reversed oriented edge gives it: its ends a rounding apart).
                let x = (a - centre).normalize();
                let q = b - centre;
                let y = (q - x * q.dot(&x)).normalize();
                ce.curve = Some(if forward {
                    Curve::arc(centre, x, y, r, 0.0, 2.0 * PI).unwrap()
                } else {
                    Curve::arc(centre, x, -y, r, 0.0, 2.0 * PI).unwrap().reversed()
                });
            }
        }
    }
    f
}

#[test]
fn a_closed_edge_keeps_the_direction_of_its_first_use() {
    for rim in [None, Some(true), Some(false)] {
        let body = sew(dome(0.0, 0.5, rim), tags(), Tolerances::for_model(1.0, None), "model", Vec::new());
        let again = sew(body.to_raw(|_| true), tags(), body.tolerances, "model", Vec::new());
        for m in [&body, &again] {
            for (i, e) in m.edges.iter().enumerate().filter(|(_, e)| !e.degenerate) {
                let (f, l, k) = e.uses[0];
                let ce = &m.faces[f.index()].loops[l].coedges[k];
                let (t0, t1) = ce.pcurve.range();
                let t = if ce.same_sense { t0 + 0.3 * (t1 - t0) } else { t1 - 0.3 * (t1 - t0) };
                let along = m.coedge_point(f, ce, t);
                let edge = geometry::brep::EdgeId(i as u32);
                assert!((m.edge_point(edge, 0.3) - along).norm() < 1e-9, "{rim:?}: edge {i}");
                let c = m.edge_curve(edge);
                let (c0, c1) = c.range();
                assert!((c.point(c0 + 0.3 * (c1 - c0)) - along).norm() < 1e-9, "{rim:?}: edge {i}");
            }
        }
    }
}

#[test]
fn loops_of_one_closed_edge_are_holes_and_must_lie_inside_the_cut() {
    // Two domes on the plane: their rims, one closed edge each, are two holes.
    let mut raw = dome(-2.0, 0.5, None);
    raw.extend(dome(2.0, 0.7, Some(false)));
    let body = sew(raw, tags(), Tolerances::for_model(5.0, None), "model", Vec::new());
    let holes = body.free_loops_on(&Y0).loops;
    assert_eq!(holes.iter().map(Vec::len).collect::<Vec<_>>(), [1, 1]);
    let mut faces = body.to_raw(|_| true);
    faces.extend(half_sphere_faces(Point3::origin(), 10.0, &Y0, Side::Above, &holes, HALF).unwrap());
    let m = sewn(faces, 5.0);
    assert!(m.shells.len() == 1 && m.shells[0].closed && m.shells[0].oriented, "{:?}", m.open_edges());
    let sym = &m.faces[face_tagged(&m, "symmetry")];
    let want = PI * (100.0 - 0.25 - 0.49);
    assert!((sym.area - want).abs() < 1e-9 * want, "{} vs {want}", sym.area);
    let want = 2.0 / 3.0 * PI * (1000.0 - 0.125 - 0.343);
    assert!((m.shells[0].volume - want).abs() < 1e-9 * want, "{}", m.shells[0].volume);
    // A centre 8 above the plane cuts a circle of radius 6: a hole at x ∈ [7, 8] lies outside it.
    let outside = sew(dome(7.5, 0.5, None), tags(), Tolerances::for_model(1.0, None), "model", Vec::new());
    let holes = outside.free_loops_on(&Y0).loops;
    let e = half_sphere_faces(Point3::new(0.0, 8.0, 0.0), 10.0, &Y0, Side::Above, &holes, HALF).unwrap_err();
    assert!(e.to_string().contains("outside the far field's cut circle (radius 6.000000"), "{e}");
    let e = half_box_faces(Point3::new(-7.0, -1.0, -1.0), Point3::new(7.7, 1.0, 1.0), &Y0, Side::Above, &holes, HALF)
        .unwrap_err();
    assert!(e.to_string().contains("outside the far-field box's side"), "{e}");
}
