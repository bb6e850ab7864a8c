//! Primitives sewn into models: topology counts, closed shells, and areas and volumes against
//! the closed-form values.

use std::f64::consts::PI;

use geometry::brep::{face_area, sew, RawFace};
use geometry::primitives::{
    box_faces, cone_faces, cylinder_faces, sphere_faces, torus_faces, wing_faces, Naca4, WingSpec,
};
use geometry::tolerance::Tolerances;
use geometry::{Model, Point3, Tag, Vector3};

fn model(faces: Vec<RawFace>) -> Model {
    let size = RawFace::extent(&faces).diagonal();
    let m = sew(faces, vec![Tag::new("body", 4000)], Tolerances::for_model(size, None), "model", Vec::new());
    m.validate().unwrap_or_else(|e| panic!("invalid topology: {e:?}"));
    m
}

fn area(m: &Model) -> f64 {
    m.faces.iter().map(face_area).sum()
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs()
}

#[test]
fn box_is_six_faces_twelve_edges_eight_vertices() {
    let m = model(box_faces(Point3::new(-1., 0., 2.), Point3::new(2., 1., 4.), 0).unwrap());
    assert_eq!((m.faces.len(), m.edges.len(), m.vertices.len()), (6, 12, 8));
    assert_eq!(m.shells.len(), 1);
    assert!(m.shells[0].closed && m.shells[0].oriented);
    assert!(close(area(&m), 2.0 * (3.0 * 1.0 + 3.0 * 2.0 + 1.0 * 2.0), 1e-12));
    assert!(close(m.shells[0].volume, 6.0, 1e-12), "{}", m.shells[0].volume);
}

#[test]
fn sphere_has_a_seam_and_two_poles() {
    let r = 1.7;
    let m = model(sphere_faces(Point3::new(0.5, 0.5, -3.0), r, 0).unwrap());
    assert_eq!(m.faces.len(), 1);
    // The seam is one edge used twice by the same face; the poles are degenerate.
    let real: Vec<_> = m.edges.iter().filter(|e| !e.degenerate).collect();
    assert_eq!(real.len(), 1);
    assert_eq!(real[0].uses.len(), 2);
    assert_eq!(m.edges.iter().filter(|e| e.degenerate).count(), 2);
    assert!(m.shells[0].closed && m.shells[0].oriented);
    assert!(close(area(&m), 4.0 * PI * r * r, 1e-9), "{}", area(&m));
    assert!(close(m.shells[0].volume, 4.0 / 3.0 * PI * r.powi(3), 1e-9));
}

#[test]
fn torus_area_and_volume() {
    let (big, small) = (2.0, 0.5);
    let m = model(torus_faces(Point3::origin(), Vector3::new(0., 1., 1.), big, small, 0).unwrap());
    assert!(m.shells[0].closed && m.shells[0].oriented);
    assert_eq!(m.edges.iter().filter(|e| !e.degenerate).count(), 2);
    assert!(close(area(&m), 4.0 * PI * PI * big * small, 1e-9), "{}", area(&m));
    assert!(close(m.shells[0].volume, 2.0 * PI * PI * big * small * small, 1e-9));
}

#[test]
fn cylinder_and_cone_with_trimmed_caps() {
    let (r, h) = (0.4, 3.0);
    let m = model(cylinder_faces(Point3::new(1., 2., 3.), Point3::new(1., 2. + h, 3.), r, 0).unwrap());
    assert_eq!(m.faces.len(), 3);
    assert!(m.shells[0].closed && m.shells[0].oriented, "{:?}", m.open_edges());
    assert!(close(area(&m), 2.0 * PI * r * h + 2.0 * PI * r * r, 1e-9), "{}", area(&m));
    assert!(close(m.shells[0].volume, PI * r * r * h, 1e-9));

    let (r1, r2, h) = (1.0, 0.25, 2.0);
    let m = model(cone_faces(Point3::origin(), Point3::new(h, 0., 0.), r1, r2, 0).unwrap());
    let slant = ((r1 - r2).powi(2) + h * h).sqrt();
    assert!(m.shells[0].closed && m.shells[0].oriented);
    assert!(close(area(&m), PI * (r1 + r2) * slant + PI * (r1 * r1 + r2 * r2), 1e-9));
    assert!(close(m.shells[0].volume, PI * h / 3.0 * (r1 * r1 + r1 * r2 + r2 * r2), 1e-9));

    // A pointed cone: the apex is a degenerate side, no cap there.
    let m = model(cone_faces(Point3::origin(), Point3::new(0., 0., 1.), 0.5, 0.0, 0).unwrap());
    assert_eq!(m.faces.len(), 2);
    assert!(m.shells[0].closed);
    assert!(close(m.shells[0].volume, PI * 0.25 / 3.0, 1e-9));
}

#[test]
fn wing_is_a_closed_solid_with_the_naca_section_area() {
    let spec = WingSpec {
        section: Naca4::parse("0012").unwrap(),
        root_chord: 1.0,
        tip_chord: 1.0,
        span: 2.0,
        sweep_deg: 0.0,
        origin: [0.0; 3],
    };
    let m = model(wing_faces(&spec, 0).unwrap());
    assert_eq!(m.faces.len(), 4);
    assert!(m.shells[0].closed && m.shells[0].oriented, "{:?}", m.open_edges());
    // Untapered, unswept: volume = span × section area. The NACA 00xx section area is
    // 0.685 t c² (Abbott & von Doenhoff; 0.68464 t for the closed trailing edge, by quadrature of
    // the thickness law below).
    let n = 200_000;
    let t = Naca4::parse("0012").unwrap();
    let sec: f64 = (0..n).map(|i| 2.0 * t.thickness((i as f64 + 0.5) / n as f64) / n as f64).sum();
    assert!(close(m.shells[0].volume, 2.0 * sec, 1e-4), "{} vs {}", m.shells[0].volume, 2.0 * sec);

    let tapered = WingSpec { root_chord: 2.0, tip_chord: 0.8, span: 3.0, sweep_deg: 30.0, ..spec };
    let m = model(wing_faces(&tapered, 0).unwrap());
    assert!(m.shells[0].closed && m.shells[0].oriented);
    assert_eq!((m.edges.iter().filter(|e| !e.degenerate).count(), m.vertices.len()), (6, 4));
}

#[test]
fn what_does_not_close_is_reported_not_guessed() {
    // A box without its top: the four edges around the hole have one use each.
    let mut faces = box_faces(Point3::origin(), Point3::new(1., 1., 1.), 0).unwrap();
    faces.pop();
    let m = model(faces);
    assert!(!m.shells[0].closed);
    let open = m.open_edges();
    assert_eq!(open.len(), 4);
    assert!(open.iter().all(|o| o.faces.len() == 1 && o.ends.iter().all(|p| (p.z - 1.0).abs() < 1e-12)));
    assert!(m.notes.iter().any(|n| n.contains("not closed")));

    // The top moved up by 1e-3 (far above the 1.7e-6 sewing tolerance): not sewn on a guess.
    let mut faces = box_faces(Point3::origin(), Point3::new(1., 1., 1.), 0).unwrap();
    let top = faces.pop().unwrap();
    let lift = nalgebra::Matrix4::new_translation(&Vector3::new(0.0, 0.0, 1e-3));
    faces.push(RawFace { surface: top.surface.transformed(&lift), ..top });
    let m = sew(faces, vec![Tag::new("body", 0)], Tolerances::for_model(3f64.sqrt(), None), "model", Vec::new());
    assert!(m.shells.iter().all(|s| !s.closed));
    assert_eq!(m.open_edges().len(), 8);
}

#[test]
fn a_body_far_from_the_origin_keeps_its_area_and_volume() {
    // A fuzz finding: a torus at x = −2³¹ took seconds to integrate, its derivatives losing the
    // digits the quadrature's tolerance asks (the control points' common offset cancels in each
    // difference), and its volume summed from terms 10⁷ times the shell's. Each face moved to
    // its own centre and its shell's volume summed about the shell, a ball of radius 1 at 10⁷
    // keeps 4π and 4π/3 to the precision its control points carry (ε·10⁷ ≈ 2e-9).
    let m = model(sphere_faces(Point3::new(-1e7, 3e6, 0.0), 1.0, 0).unwrap());
    assert!(close(area(&m), 4.0 * PI, 1e-7), "{}", area(&m));
    assert!(close(m.shells[0].volume, 4.0 / 3.0 * PI, 1e-7), "{}", m.shells[0].volume);
    let m = model(torus_faces(Point3::new(-2147483648.0, 0.0, 0.0), Vector3::z(), 3.0, 1.0, 0).unwrap());
    assert!(close(area(&m), 4.0 * PI * PI * 3.0, 1e-6), "{}", area(&m));
    assert!(close(m.shells[0].volume, 2.0 * PI * PI * 3.0, 1e-6), "{}", m.shells[0].volume);
}
