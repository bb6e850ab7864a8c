//! The Delaunay bulk of a sphere in a box, checked against what it promises, by brute force and
//! the analytic domain: its tetrahedra positive, inside the domain and clear of the boundary
//! (each inside the balls round its nodes that no boundary face reaches), sized to the field
//! (circumradius at most α times the mean spacing at the nodes), its boundary a closed,
//! consistently turned manifold; and the whole grid made with it valid and like the front's.

use geometry::brep::{sew, RawFace};
use geometry::primitives::{box_faces, sphere_faces};
use geometry::tolerance::Tolerances;
use geometry::{FaceId, Model, Point3, Tag};
use mesh::quality::{fraction_in_unit_range, tet_metric_edge_lengths, tet_shapes};
use sizing::{Bounds, BoxMode, SizingField, SizingParams, Source, SurfaceOptions, SurfaceSource};
use std::collections::HashMap;
use volume::bulk::{self, ALPHA};
use volume::delaunay::circumcentre;
use volume::predicates::{orient, P};
use volume::vector::{dist, point_triangle_distance};

fn sphere_in_box() -> (Model, SizingField) {
    let mut faces = sphere_faces(Point3::origin(), 1.0, 0).unwrap();
    faces.extend(box_faces(Point3::new(-3., -3., -3.), Point3::new(3., 3., 3.), 1).unwrap());
    let size = RawFace::extent(&faces).diagonal();
    let tags = vec![Tag::new("body", 4000), Tag::new("farfield", 5000)];
    let m = sew(faces, tags, Tolerances::for_model(size, None), "model", Vec::new());
    let opts = SurfaceOptions { curvature_angle: None, spacing: Some(0.1), ..SurfaceOptions::default() };
    let src = SurfaceSource::from_face(&m, FaceId(0), &opts, Bounds { min: 0.05, max: 0.8 }).unwrap();
    let mut p = SizingParams::new(0.05, 0.8);
    p.growth = 0.3;
    p.bbox = BoxMode::Footpoint;
    let f = SizingField::new(p, vec![Source::Surface(Box::new(src))]).unwrap();
    (m, f)
}

#[test]
fn the_bulk_keeps_its_promises() {
    let (m, f) = sphere_in_box();
    let (mut surface, _) = surface::mesh(&m, &f, &surface::SurfaceOptions::default(), &|_, _| {}).unwrap();
    surface.orient_as_domain();
    let points: Vec<P> = surface.points.iter().map(|p| [p.x, p.y, p.z]).collect();
    let b = bulk::build(&points, &surface.triangles, &f, usize::MAX, &|_| {}).unwrap();
    assert!(b.tets.len() > 10_000, "{} tetrahedra", b.tets.len());
    let tris: Vec<[P; 3]> = surface.triangles.iter().map(|t| t.map(|v| points[v as usize])).collect();
    let distance =
        |x: &P| tris.iter().map(|t| point_triangle_distance(x, &t[0], &t[1], &t[2])).fold(f64::INFINITY, f64::min);
    let near: Vec<f64> = b.points.iter().map(distance).collect();
    let h = |x: &P| f.spacing(&Point3::new(x[0], x[1], x[2]));
    let mut volume = 0.0;
    for t in &b.tets {
        let q = t.map(|v| b.points[v as usize]);
        let v6 = orient(&q[0], &q[1], &q[2], &q[3]);
        assert!(v6 > 0.0, "{t:?}");
        volume += v6 / 6.0;
        // In the domain: outside the ball, inside the box.
        for x in &q {
            assert!(dist(x, &[0.0; 3]) > 1.0 && x.iter().all(|c| c.abs() < 3.0), "{x:?}");
        }
        // Clear of the boundary: each node farther from every boundary face than the
        // tetrahedron is long.
        let longest =
            (0..4).flat_map(|i| (i + 1..4).map(move |j| (i, j))).map(|(i, j)| dist(&q[i], &q[j])).fold(0.0, f64::max);
        assert!(t.iter().all(|&v| near[v as usize] > longest), "{t:?} meets the boundary");
        // Sized: the circumradius within α of the mean spacing at the nodes.
        let (_, r) = circumcentre(&q[0], &q[1], &q[2], &q[3]).unwrap();
        let hbar = q.iter().map(h).sum::<f64>() / 4.0;
        assert!(r <= ALPHA * hbar * (1.0 + 1e-9), "R {r} against αh̄ {}", ALPHA * hbar);
    }
    let domain = 216.0 - 4.0 / 3.0 * std::f64::consts::PI;
    // Inside the domain, less its gap (about three spacings deep, and the spacing reaches 0.8 at
    // the walls).
    assert!(volume < domain && volume > 0.1 * domain, "bulk {volume} of {domain}");
    assert_closed_and_turned_in(&b);
    // Less a ball round a node near the bulk's boundary: nothing left in it, and still closed.
    let centre = b.points[0];
    let smaller = b.without_near(&centre, 0.5);
    assert!(smaller.tets.len() < b.tets.len() && !smaller.tets.is_empty());
    assert!(smaller.points.iter().all(|p| dist(p, &centre) > 0.5));
    assert_closed_and_turned_in(&smaller);
    // The boundary's nodes come first.
    assert!(b.faces.iter().flatten().all(|&v| (v as usize) < b.interface));
    // The same input, the same bulk.
    let again = bulk::build(&points, &surface.triangles, &f, usize::MAX, &|_| {}).unwrap();
    assert_eq!((again.points, again.tets, again.faces), (b.points, b.tets, b.faces));
    // A limit below its size is an error, not a grid.
    assert!(bulk::build(&points, &surface.triangles, &f, 1000, &|_| {}).is_err());
}

/// The whole grid with the bulk and without it (the front alone): both valid, of the domain's
/// volume to rounding; the bulk's counts within 15 % of the front's; both conforming (the front
/// alone reaches 88 % on this coarse grid, as in grids.rs; with the bulk, 90 %).
#[test]
fn the_grid_with_the_bulk_is_valid_and_like_the_fronts() {
    let (m, f) = sphere_in_box();
    let (surface, _) = surface::mesh(&m, &f, &surface::SurfaceOptions::default(), &|_, _| {}).unwrap();
    let mut counts = Vec::new();
    for bulk_faces in [volume::VolumeOptions::default().bulk_faces, usize::MAX] {
        let options = volume::VolumeOptions { bulk_faces, ..volume::VolumeOptions::default() };
        let (grid, report) = volume::mesh(&surface, &f, &options, &|_, _| {}).unwrap();
        assert_eq!(report.bulk.is_some(), bulk_faces != usize::MAX);
        assert!(report.bulk.as_ref().is_none_or(|b| b.abandoned.is_none()), "{:?}", report.bulk);
        let defects = mesh::check::tetrahedra(&grid, 10);
        assert!(defects.is_empty(), "{defects:?}");
        let (v, enclosed) = (grid.volume(), grid.enclosed_volume());
        assert!((v - enclosed).abs() <= 1e-9 * enclosed, "tetrahedra {v} vs boundary {enclosed}");
        let sizes: Vec<sizing::Size> = grid.surface.points.iter().map(|p| f.size(p)).collect();
        let unit = fraction_in_unit_range(&tet_metric_edge_lengths(&grid, |v, e| sizes[v as usize].length(e)));
        let (min_dihedral, _, _, _) = tet_shapes(&grid);
        eprintln!(
            "bulk from {bulk_faces}: {} tetrahedra, {:.1} % unit, {min_dihedral:.1}°, {:?}",
            grid.tets.len(),
            100.0 * unit,
            report.bulk
        );
        assert!(unit >= if bulk_faces == usize::MAX { 0.88 } else { 0.9 }, "{unit}");
        assert!(min_dihedral >= 15.0, "{min_dihedral}");
        counts.push(grid.tets.len() as f64);
    }
    assert!((counts[0] / counts[1] - 1.0).abs() < 0.15, "{counts:?}");
}

/// The bulk's boundary: every directed edge once, its reverse once (closed, manifold, turned
/// the same way); every face turned into the bulk (its tetrahedron's fourth node on its positive
/// side); each tetrahedron's neighbours share its faces.
fn assert_closed_and_turned_in(b: &bulk::Bulk) {
    let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
    for f in &b.faces {
        for e in 0..3 {
            *directed.entry((f[e], f[(e + 1) % 3])).or_default() += 1;
        }
    }
    for (&(a, c), &n) in &directed {
        assert_eq!(n, 1, "edge {a}–{c} in {n} faces the same way");
        assert_eq!(directed.get(&(c, a)), Some(&1), "edge {a}–{c} open");
    }
    let mut owner: HashMap<[u32; 3], u32> = HashMap::new();
    for t in &b.tets {
        for (f, o) in [
            ([t[1], t[2], t[3]], t[0]),
            ([t[0], t[2], t[3]], t[1]),
            ([t[0], t[1], t[3]], t[2]),
            ([t[0], t[1], t[2]], t[3]),
        ] {
            let mut k = f;
            k.sort_unstable();
            owner.insert(k, o);
        }
    }
    for f in &b.faces {
        let mut k = *f;
        k.sort_unstable();
        let o = owner[&k];
        let q = f.map(|v| b.points[v as usize]);
        assert!(orient(&q[0], &q[1], &q[2], &b.points[o as usize]) > 0.0, "face {f:?} turned out");
    }
    for (t, n) in b.tets.iter().zip(&b.neighbours) {
        for (i, &m) in n.iter().enumerate() {
            if let Some(m) = m {
                let face: Vec<u32> = (0..4).filter(|&j| j != i).map(|j| t[j]).collect();
                assert!(face.iter().all(|v| b.tets[m as usize].contains(v)), "neighbour {m} of {t:?}");
            }
        }
    }
}
