//! The gap across the domain (`sizing::gap`), against hand values: two boxes face to face, a
//! thin slab (a solid, no gap), two spheres nearly touching (the least gap found between the
//! grid's first nodes), and the faces of a corner (neighbours, no gap).

use geometry::brep::{sew, RawFace};
use geometry::primitives::{box_faces, sphere_faces};
use geometry::tolerance::Tolerances;
use geometry::{FaceId, Model, Point3, Tag, Vector3};
use sizing::gap::{lower_by_gaps, Gaps, CELLS};
use sizing::{Bounds, SurfaceOptions, SurfaceSource};

/// The bodies' faces in a far-field box from −4 to 4.
fn in_far_field(mut faces: Vec<RawFace>) -> Model {
    faces.extend(box_faces(Point3::new(-4., -4., -4.), Point3::new(4., 4., 4.), 1).unwrap());
    let size = RawFace::extent(&faces).diagonal();
    let tags = vec![Tag::new("body", 4000), Tag::new("farfield", 5000)];
    sew(faces, tags, Tolerances::for_model(size, None), "model", Vec::new())
}

fn face_at(m: &Model, p: &Point3) -> usize {
    (0..m.faces.len())
        .min_by(|&a, &b| {
            let d = |f: usize| geometry::nurbs::SurfaceProjector::new(&m.faces[f].surface).project(p).distance;
            d(a).total_cmp(&d(b))
        })
        .unwrap()
}

#[test]
fn two_boxes_face_to_face_have_their_gap_and_a_slab_has_none() {
    let mut faces = box_faces(Point3::new(0., 0., 0.), Point3::new(1., 1., 1.), 0).unwrap();
    faces.extend(box_faces(Point3::new(1.001, 0., 0.), Point3::new(2.001, 1., 1.), 0).unwrap());
    let m = in_far_field(faces);
    let gaps = Gaps::new(&m);
    let p = Point3::new(1.0, 0.3, 0.6);
    let a = face_at(&m, &p);
    let n = Vector3::x(); // out of the first box: into the domain
    let g = gaps.at(a, &p, &n, 1.0);
    assert!((g - 1e-3).abs() < 1e-12, "gap {g}");
    // Below the reach only; and facing away (the normal turned) there is none.
    assert!(gaps.at(a, &p, &n, 0.9e-3).is_infinite());
    assert!(gaps.at(a, &p, &(-n), 1.0).is_infinite());
    // The box's top sees the far field's top 3 away, and nothing of the other box (a corner
    // neighbour is no gap: the top shares vertices with the x+ side only in its own box).
    let top = Point3::new(0.5, 0.5, 1.0);
    let t = face_at(&m, &top);
    assert!((gaps.at(t, &top, &Vector3::z(), 10.0) - 3.0).abs() < 1e-9);
    // A slab 1e-3 thick: its two sides face apart across the solid.
    let m = in_far_field(box_faces(Point3::new(0., 0., 0.), Point3::new(1., 1., 1e-3), 0).unwrap());
    let gaps = Gaps::new(&m);
    let top = Point3::new(0.5, 0.5, 1e-3);
    let t = face_at(&m, &top);
    let n = gaps.normal(t, 0.5, 0.5).unwrap();
    assert!((n - Vector3::z()).norm() < 1e-12 || (n + Vector3::z()).norm() < 1e-12);
    assert!(gaps.at(t, &top, &Vector3::z(), 1.0).is_infinite());
    assert!(gaps.at(t, &top, &Vector3::z(), 10.0) > 3.0 - 1e-3 - 1e-9);
}

/// Two spheres of radius 0.5 whose centres lie 1.001 apart along a direction off every grid
/// line: the gap is 1e-3 at their closest points and 1e-3 + ρ²/R·… beside them. The sphere's
/// source, lowered by its gaps, asks gap/2 there: within 10 % of 5e-4 once its grid is refined
/// round the gap, where its first nodes alone lie a tenth of the radius off it.
#[test]
fn nearly_touching_spheres_get_half_their_least_gap() {
    let d = Vector3::new(1.0, 0.37, 0.21).normalize();
    let c2 = Point3::origin() + d * 1.001;
    let mut faces = sphere_faces(Point3::origin(), 0.5, 0).unwrap();
    faces.extend(sphere_faces(c2, 0.5, 0).unwrap());
    let m = in_far_field(faces);
    let gaps = Gaps::new(&m);
    let bounds = Bounds { min: 1e-5, max: 1.0 };
    let opts = SurfaceOptions { curvature_angle: Some(15.0), ..SurfaceOptions::default() };
    let mut src = SurfaceSource::from_face(&m, FaceId(0), &opts, bounds).unwrap();
    let coarse = src.min_spacing();
    let least = lower_by_gaps(&gaps, 0, &mut src, &|_| 0.13, opts.surface_growth).expect("a gap");
    assert!((least - 1e-3).abs() < 1e-4, "least gap {least}");
    let contact = Point3::origin() + d * 0.5;
    let foot = src.foot(&contact);
    let h = src.grid().interpolate(foot.u, foot.v);
    assert!((h - 1e-3 / CELLS).abs() < 0.1 * 1e-3 / CELLS, "Δs₀ {h} at the contact (curvature alone {coarse})");
    // Far from the contact the sphere keeps its curvature spacing.
    let back = src.foot(&(Point3::origin() - d * 0.5));
    let behind = src.grid().interpolate(back.u, back.v);
    assert!((behind - coarse).abs() < 1e-3 * coarse, "Δs₀ {behind} behind, {coarse} before");
}
