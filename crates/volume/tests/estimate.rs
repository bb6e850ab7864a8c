//! The estimate of a grid's size from the field alone: the metric volume ∫ √det M dV against
//! hand-computed integrals (a uniform spacing in a box, and in a box with a box-shaped hole),
//! and the predicted tetrahedron count against a grid the front really makes on a case that
//! was not among those the constant was measured on.

use geometry::brep::{sew, RawFace};
use geometry::primitives::{box_faces, sphere_faces};
use geometry::tolerance::Tolerances;
use geometry::{FaceId, Point3, Tag};
use mesh::{SurfaceMesh, Tag as MeshTag};
use sizing::{Bounds, BoxMode, SizingField, SizingParams, Source, SurfaceOptions, SurfaceSource};

/// The 12 triangles of the box [lo, hi], facing out.
fn box_triangles(lo: [f64; 3], hi: [f64; 3], mesh: &mut SurfaceMesh, tag: u32) {
    let base = mesh.points.len() as u32;
    for k in 0..8u32 {
        let c = |a: usize| if k >> a & 1 == 1 { hi[a] } else { lo[a] };
        mesh.points.push(Point3::new(c(0), c(1), c(2)));
    }
    // Each face as a quad of corner numbers (x = bit 0, y = bit 1, z = bit 2), counter-clockwise
    // seen from outside.
    for q in [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]] {
        for t in [[q[0], q[1], q[2]], [q[0], q[2], q[3]]] {
            mesh.triangles.push(t.map(|v| base + v));
            mesh.faces.push(tag);
            mesh.tag_of.push(tag);
        }
    }
}

fn uniform(h: f64) -> SizingField {
    SizingField::new(SizingParams::new(h, h), Vec::new()).unwrap()
}

#[test]
fn a_uniform_spacing_in_a_box_integrates_to_its_volume_over_h_cubed() {
    let mut m = SurfaceMesh { tags: vec![MeshTag { name: "box".into(), bc: 5000 }], ..SurfaceMesh::default() };
    box_triangles([0.0, 0.0, 0.0], [2.0, 1.0, 3.0], &mut m, 0);
    let e = volume::estimate::estimate(&m, &uniform(0.1));
    // V = 6, √det M = 1/h³ = 1000.
    assert!((e.volume - 6.0).abs() < 1e-9, "{}", e.volume);
    assert!((e.metric_volume - 6000.0).abs() < 1e-6, "{}", e.metric_volume);
    let tets = volume::estimate::TETS_PER_METRIC_VOLUME * 6000.0 + volume::estimate::TETS_PER_BOUNDARY_TRIANGLE * 12.0;
    assert_eq!(e.tetrahedra, tets.round() as u64);
}

#[test]
fn a_hole_is_left_out_of_the_integral() {
    let mut m = SurfaceMesh { tags: vec![MeshTag { name: "box".into(), bc: 5000 }], ..SurfaceMesh::default() };
    box_triangles([0.0, 0.0, 0.0], [2.0, 1.0, 3.0], &mut m, 0);
    // A hole [0.55, 1.45] × [0.3, 0.8] × [1.05, 2.0]: 0.9 × 0.5 × 0.95 = 0.4275, not aligned
    // with the octree's cells, so the parity test decides the cells it cuts.
    box_triangles([0.55, 0.3, 1.05], [1.45, 0.8, 2.0], &mut m, 0);
    let e = volume::estimate::estimate(&m, &uniform(0.05));
    let want = 6.0 - 0.4275;
    // Cells 4h = 0.2 wide straddle the hole's faces; Gauss points decide them: error within
    // a layer of cells, far less in the mean.
    assert!((e.volume - want).abs() < 0.01 * want, "{} vs {want}", e.volume);
    assert!((e.metric_volume - want / 0.05f64.powi(3)).abs() < 0.01 * want / 0.05f64.powi(3));
}

#[test]
fn the_predicted_count_is_within_15_percent_of_a_real_grid() {
    // An off-centre ball in a box, spacing 0.2 on it, growth 0.35: not a calibration case.
    let mut faces = sphere_faces(Point3::new(0.5, 0.0, 0.2), 0.8, 0).unwrap();
    faces.extend(box_faces(Point3::new(-3., -2.5, -3.), Point3::new(3.5, 3., 3.), 1).unwrap());
    let size = RawFace::extent(&faces).diagonal();
    let tags = vec![Tag::new("body", 4000), Tag::new("farfield", 5000)];
    let model = sew(faces, tags, Tolerances::for_model(size, None), "model", Vec::new());
    let opts = SurfaceOptions { spacing: Some(0.2), ..SurfaceOptions::default() };
    let bounds = Bounds { min: 0.05, max: 1.2 };
    let source = SurfaceSource::from_face(&model, FaceId(0), &opts, bounds).unwrap();
    let mut p = SizingParams::new(0.05, 1.2);
    p.growth = 0.35;
    p.bbox = BoxMode::Footpoint;
    let field = SizingField::new(p, vec![Source::Surface(Box::new(source))]).unwrap();
    let (surface, _) = surface::mesh(&model, &field, &surface::SurfaceOptions::default(), &|_, _| {}).unwrap();
    let mut oriented = surface.clone();
    oriented.orient_as_domain();
    let e = volume::estimate::estimate(&oriented, &field);
    let (grid, _) = volume::mesh(&surface, &field, &volume::VolumeOptions::default(), &|_, _| {}).unwrap();
    let (got, want) = (e.tetrahedra as f64, grid.tets.len() as f64);
    eprintln!(
        "estimate {got} tetrahedra, {} nodes, I = {}, {} triangles; grid {want}, {} nodes",
        e.nodes,
        e.metric_volume,
        surface.triangles.len(),
        grid.surface.points.len()
    );
    assert!((got - want).abs() < 0.15 * want, "estimate {got} vs {want}");
    let nodes = grid.surface.points.len() as f64;
    assert!((e.nodes as f64 - nodes).abs() < 0.15 * nodes, "nodes {} vs {nodes}", e.nodes);
}
