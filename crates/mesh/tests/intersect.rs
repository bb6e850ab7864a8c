//! Triangle–triangle intersection against configurations decided by hand.

use mesh::intersect::{self_intersections, triangles_intersect};
use mesh::{Point3, SurfaceMesh};

fn p(x: f64, y: f64, z: f64) -> Point3 {
    Point3::new(x, y, z)
}

#[test]
fn configurations() {
    let t = [p(0., 0., 0.), p(1., 0., 0.), p(0., 1., 0.)];
    let tr = |u: [Point3; 3]| triangles_intersect([&t[0], &t[1], &t[2]], [&u[0], &u[1], &u[2]]);
    // Piercing the middle.
    assert!(tr([p(0.2, 0.2, -1.), p(0.3, 0.2, 1.), p(0.2, 0.3, 1.)]));
    // Above, apart.
    assert!(!tr([p(0.2, 0.2, 0.1), p(0.3, 0.2, 1.), p(0.2, 0.3, 1.)]));
    // Crossing the plane outside the triangle.
    assert!(!tr([p(2., 2., -1.), p(3., 2., 1.), p(2., 3., 1.)]));
    // Coplanar overlap and coplanar apart.
    assert!(tr([p(0.1, 0.1, 0.), p(2., 0.1, 0.), p(0.1, 2., 0.)]));
    assert!(!tr([p(2., 2., 0.), p(3., 2., 0.), p(2., 3., 0.)]));
    // Coplanar, one inside the other.
    assert!(tr([p(0.1, 0.1, 0.), p(0.2, 0.1, 0.), p(0.1, 0.2, 0.)]));
    // Touching at a point of an edge (a vertex on the other's edge) counts.
    assert!(tr([p(0.5, 0.0, 0.), p(0.5, -1., 1.), p(0.5, -1., -1.)]));
}

#[test]
fn a_folded_pair_in_a_mesh_is_found() {
    // Two far-apart triangles, then a third crossing the first.
    let mesh = SurfaceMesh {
        points: vec![
            p(0., 0., 0.),
            p(1., 0., 0.),
            p(0., 1., 0.),
            p(5., 5., 5.),
            p(6., 5., 5.),
            p(5., 6., 5.),
            p(0.2, 0.2, -1.),
            p(0.3, 0.2, 1.),
            p(0.2, 0.3, 1.),
        ],
        triangles: vec![[0, 1, 2], [3, 4, 5], [6, 7, 8]],
        faces: vec![0, 0, 0],
        tag_of: vec![0, 0, 0],
        tags: Vec::new(),
    };
    assert_eq!(self_intersections(&mesh, 10), vec![(0, 2)]);
}
