//! The trims checked two ways (`brep::trims`): a face's vector area from its parameter-space
//! trims against the one its model-space edges bound, on faces with known answers and on every
//! vendored file.

use geometry::brep::{disagreeing_trims, sew, trim_agreement, FaceId, RawFace, TRIM_AGREEMENT};
use geometry::tolerance::Tolerances;
use geometry::{Curve, Point3, Tag};

fn sewn(faces: Vec<RawFace>) -> geometry::Model {
    let size = RawFace::extent(&faces).diagonal();
    sew(faces, vec![Tag::new("body", 0)], Tolerances::for_model(size, None), "model", Vec::new())
}

/// A planar face bounded by the polygon `pts`, its straight edges the model-space curves.
fn polygon_face(pts: &[[f64; 3]]) -> RawFace {
    use geometry::brep::{planar_face, plane_axes};
    let p: Vec<Point3> = pts.iter().map(|a| Point3::new(a[0], a[1], a[2])).collect();
    let (e1, e2) = plane_axes(&(p[1] - p[0]).cross(&(p[2] - p[0])).normalize());
    let curves = (0..p.len()).map(|i| Curve::line(p[i], p[(i + 1) % p.len()])).collect();
    planar_face(p[0], e1, e2, vec![curves], 0, "plane", "polygon".into()).unwrap()
}

/// A unit box whose top face's first trim is not straight: a parabola with the edge's end
/// points that bows δ into the face at its middle (a quadratic Bézier whose middle control
/// point is 2δ in), its model-space edge left straight. The trims lose the parabolic segment,
/// (2/3)·δ·1 of area, and the vector areas (both along z) differ by as much. (Sewing compares
/// the trims' images, so the bowed edge stays open; the check names the face that opens it.)
fn box_with_a_bowed_trim(delta: f64) -> (geometry::Model, usize) {
    let face = polygon_face;
    let mut faces = vec![
        face(&[[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.]]),
        face(&[[0., 0., 1.], [1., 0., 1.], [1., 1., 1.], [0., 1., 1.]]),
        face(&[[0., 0., 0.], [1., 0., 0.], [1., 0., 1.], [0., 0., 1.]]),
        face(&[[0., 1., 0.], [1., 1., 0.], [1., 1., 1.], [0., 1., 1.]]),
        face(&[[0., 0., 0.], [0., 1., 0.], [0., 1., 1.], [0., 0., 1.]]),
        face(&[[1., 0., 0.], [1., 1., 0.], [1., 1., 1.], [1., 0., 1.]]),
    ];
    let top = 1;
    let coedges = &mut faces[top].loops[0].coedges;
    let uv: Vec<Point3> = coedges.iter().map(|c| c.pcurve.point(c.pcurve.range().0)).collect();
    let centre = uv.iter().fold(Point3::origin(), |s, p| s + p.coords / uv.len() as f64);
    let (a, b) = (uv[0], uv[1]);
    let mid = nalgebra::center(&a, &b);
    let inward = (centre - mid).normalize();
    // The plane's (u, v) are model lengths over the edge's length in them.
    let bow = [a, mid + 2.0 * delta * (b - a).norm() * inward, b];
    coedges[0].pcurve = Curve::from_raw(2, vec![0., 0., 0., 1., 1., 1.], &[1.0; 3], &bow, None).unwrap();
    (sewn(faces), top)
}

#[test]
fn a_trim_bowed_a_thousandth_off_its_edge_is_caught_and_one_bowed_a_hundred_thousandth_is_not() {
    let (m, top) = box_with_a_bowed_trim(3e-3);
    let bad = disagreeing_trims(&m);
    assert_eq!(bad.iter().map(|t| t.face.index()).collect::<Vec<_>>(), vec![top], "{bad:?}");
    let expected = 2.0 / 3.0 * 3e-3;
    assert!((bad[0].difference - expected).abs() < 1e-9, "{:?} against {expected}", bad[0]);
    assert!((m.faces[top].area - (1.0 - expected)).abs() < 1e-9, "area {}", m.faces[top].area);
    // Under the bar: 2/3 · 1e-5 of the area, and under the tolerance floor (2 × 1.7e-5 × 4).
    let (m, top) = box_with_a_bowed_trim(1e-5);
    assert!(disagreeing_trims(&m).is_empty());
    let t = trim_agreement(&m, FaceId(top as u32));
    assert!((t.difference - 2.0 / 3.0 * 1e-5).abs() < 1e-10, "{t:?}");
    assert!(t.allowed >= TRIM_AGREEMENT * m.faces[top].area, "{t:?}");
}

/// A sphere's single face (seam and poles) and a torus's (two seams) bound no vector area, both
/// ways; a cylinder's caps are ±πr² along the axis.
#[test]
fn seams_and_poles_cancel_in_the_loop_integral() {
    use geometry::primitives::{cylinder_faces, sphere_faces, torus_faces};
    let o = Point3::origin();
    let mut faces = sphere_faces(o, 1.0, 0).unwrap();
    faces.extend(torus_faces(Point3::new(5.0, 0.0, 0.0), geometry::Vector3::z(), 1.5, 0.5, 0).unwrap());
    faces.extend(cylinder_faces(Point3::new(0.0, 5.0, 0.0), Point3::new(0.0, 5.0, 2.0), 0.5, 0).unwrap());
    let m = sewn(faces);
    for (f, face) in m.faces.iter().enumerate() {
        let t = trim_agreement(&m, FaceId(f as u32));
        assert!(t.relative < 1e-6, "face {f} ({}): {t:?}", face.origin);
        let axial = face.vector_area.z.abs() / face.area;
        if face.origin.contains("cap") {
            assert!((axial - 1.0).abs() < 1e-9, "face {f} ({}): {:?}", face.origin, face.vector_area);
        } else {
            assert!(face.vector_area.norm() < 1e-9 * face.area, "face {f} ({}): {:?}", face.origin, face.vector_area);
        }
    }
}

/// Every vendored file's trims agree with its edges.
#[test]
fn the_vendored_files_trims_agree_with_their_edges() {
    for name in [
        "sphere-rational.igs",
        "cube-bounded-surfaces.igs",
        "hemisph-cyl.igs",
        "onera-m6-sharp-te.igs",
        "hemisph-cyl.stp",
        "onera-m6-sharp-te.stp",
        "cube_filet.stp",
        "nested-assembly.stp",
        "seam-cylinder-in-box.stp",
        "blunt-base-wing.igs",
        "box-pcurves-off.igs",
        "degree-12-top-box.igs",
        "split-edge-box.igs",
        "two-spheres-gap.igs",
        "cylinder-own-rims.igs",
        "Block.stp",
    ] {
        let path = testdata::cad(name);
        let m = if name.ends_with(".stp") {
            geometry::step::read_file(&path).unwrap().model
        } else {
            geometry::iges::read_file(&path).unwrap().model
        };
        let bad = disagreeing_trims(&m);
        assert!(bad.is_empty(), "{name}: {bad:?}");
    }
}
