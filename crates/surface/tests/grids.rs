//! Surface grids of primitives and of the shared IGES files, checked the way SPEC §6 states:
//! closed, manifold, consistently oriented shells; nodes on their faces; area close to the
//! model's; metric edge lengths and angles against the bounds of the surface-grid issue; the
//! same grid whatever the thread count.

use std::collections::HashSet;
use std::path::PathBuf;

use geometry::brep::{sew, RawFace};
use geometry::primitives::{box_faces, cone_faces, cylinder_faces, sphere_faces, torus_faces};
use geometry::tolerance::Tolerances;
use geometry::{FaceId, Model, Point3, Tag, Vector3};
use mesh::quality::{fraction_in_unit_range, metric_edge_lengths, triangle_angles};
use mesh::SurfaceMesh;
use sizing::{Bounds, BoxMode, SizingField, SizingParams, Source, SurfaceOptions, SurfaceSource};

fn model(faces: Vec<RawFace>) -> Model {
    let size = RawFace::extent(&faces).diagonal();
    let tags = vec![Tag::new("body", 4000), Tag::new("farfield", 5000)];
    sew(faces, tags, Tolerances::for_model(size, None), "model", Vec::new())
}

fn shared(name: &str) -> PathBuf {
    testdata::cad(name)
}

/// Curvature-based surface sources on `faces`, with the given bounds and growth.
fn field(m: &Model, faces: &[usize], theta: f64, min: f64, max: f64, growth: f64) -> SizingField {
    let opts = SurfaceOptions { curvature_angle: Some(theta), ..SurfaceOptions::default() };
    let sources = faces
        .iter()
        .map(|&f| {
            Source::Surface(Box::new(
                SurfaceSource::from_face(m, FaceId(f as u32), &opts, Bounds { min, max }).unwrap(),
            ))
        })
        .collect();
    let mut p = SizingParams::new(min, max);
    p.growth = growth;
    p.bbox = BoxMode::Footpoint;
    SizingField::new(p, sources).unwrap()
}

struct Measures {
    unit: f64,
    min_angle: f64,
}

/// Mesh and check everything that must always hold; return the measures with bounds.
fn check(m: &Model, f: &SizingField, name: &str) -> (SurfaceMesh, Measures) {
    let (grid, _) =
        surface::mesh(m, f, &surface::SurfaceOptions::default(), &|_, _| {}).unwrap_or_else(|e| panic!("{name}: {e}"));
    let shells: Vec<Vec<u32>> =
        m.shells.iter().filter(|s| s.closed).map(|s| s.faces.iter().map(|f| f.0).collect()).collect();
    assert!(!shells.is_empty(), "{name}: no closed shell");
    let defects = mesh::check::closed_shells(&grid, &shells);
    assert!(defects.is_empty(), "{name}: {:?}", &defects[..defects.len().min(5)]);
    let crossings = mesh::intersect::self_intersections(&grid, 10);
    assert!(crossings.is_empty(), "{name}: triangles cross: {crossings:?}");
    // Every node of a face's triangles lies on that face's surface.
    let size = m.bbox().diagonal();
    for (fi, face) in m.faces.iter().enumerate() {
        let proj = geometry::nurbs::SurfaceProjector::new(&face.surface);
        let mut seen = std::collections::HashSet::new();
        for (t, tri) in grid.triangles.iter().enumerate() {
            if grid.faces[t] as usize != fi {
                continue;
            }
            for &v in tri {
                if seen.insert(v) {
                    let d = proj.project(&grid.points[v as usize]).distance;
                    assert!(d <= 1e-6 * size, "{name}: node {v} is {d:.3e} off face {}", fi + 1);
                }
            }
        }
    }
    // The triangulated area is the model's, to the chordal error.
    let area: f64 = (0..grid.triangles.len()).map(|t| 0.5 * grid.normal(t).norm()).sum();
    let rel = (area - m.area()).abs() / m.area();
    assert!(rel < 0.01, "{name}: grid area {area} vs model {} ({rel:.2e})", m.area());
    let lengths = metric_edge_lengths(&grid, |p, e| f.size(p).length(e));
    let (min_angle, _, _) = triangle_angles(&grid);
    let unit = fraction_in_unit_range(&lengths);
    eprintln!(
        "{name}: {} triangles, {:.1} % of edges in [1/√2, √2], min angle {min_angle:.1}°",
        grid.triangles.len(),
        100.0 * unit
    );
    (grid, Measures { unit, min_angle })
}

#[test]
fn sphere_in_a_box() {
    let mut faces = sphere_faces(Point3::origin(), 1.0, 0).unwrap();
    faces.extend(box_faces(Point3::new(-4., -4., -4.), Point3::new(4., 4., 4.), 1).unwrap());
    let m = model(faces);
    let f = field(&m, &[0], 10.0, 0.01, 0.8, 0.15);
    let (_, q) = check(&m, &f, "sphere in a box");
    assert!(q.unit >= 0.95 && q.min_angle >= 25.0, "{:.3} {:.1}", q.unit, q.min_angle);
}

#[test]
fn torus_and_sphere() {
    let mut faces = torus_faces(Point3::origin(), Vector3::z(), 2.0, 0.6, 0).unwrap();
    faces.extend(sphere_faces(Point3::new(3.4, 0.0, 0.0), 0.4, 0).unwrap());
    let m = model(faces);
    let all: Vec<usize> = (0..m.faces.len()).collect();
    let f = field(&m, &all, 12.0, 0.01, 0.5, 0.2);
    let (grid, q) = check(&m, &f, "torus and sphere");
    assert!(q.unit >= 0.95 && q.min_angle >= 25.0, "{:.3} {:.1}", q.unit, q.min_angle);
    // Paper Fig. 4: finer on the small sphere (curvature 1/0.4) than on the torus (largest
    // principal curvature 1/0.6 everywhere on it, so eq. 7 gives one spacing there).
    let mean_edge = |keep: &dyn Fn(&Point3) -> bool| {
        let e: Vec<f64> = grid
            .edges()
            .iter()
            .filter(|(a, b)| keep(&grid.points[*a as usize]) && keep(&grid.points[*b as usize]))
            .map(|(a, b)| (grid.points[*a as usize] - grid.points[*b as usize]).norm())
            .collect();
        e.iter().sum::<f64>() / e.len() as f64
    };
    let small = mean_edge(&|p| (p - Point3::new(3.4, 0.0, 0.0)).norm() < 0.41);
    let torus = mean_edge(&|p| p.x < 0.0);
    let ratio = small / torus;
    assert!((ratio - 0.4 / 0.6).abs() < 0.1, "small sphere {small} vs torus {torus}: {ratio}");
}

#[test]
fn cylinder_and_cone() {
    let m = model(cylinder_faces(Point3::new(0., 0., 0.), Point3::new(0., 0., 3.), 0.5, 0).unwrap());
    let all: Vec<usize> = (0..m.faces.len()).collect();
    let f = field(&m, &all, 10.0, 0.02, 0.3, 0.2);
    check(&m, &f, "cylinder");
    // A cone with a tip: the apex gets its patch of rings.
    let m = model(cone_faces(Point3::new(0., 0., 0.), Point3::new(2., 0., 0.), 0.5, 0.0, 0).unwrap());
    let all: Vec<usize> = (0..m.faces.len()).collect();
    let f = field(&m, &all, 15.0, 0.01, 0.3, 0.2);
    check(&m, &f, "cone");
}

#[test]
fn shared_iges_sphere_cube_and_onera_m6() {
    for (name, theta, min, max, unit_bound, angle_bound) in [
        ("sphere-rational.igs", 10.0, 1e-3f64, 10.0f64, 0.95, 25.0),
        ("cube-bounded-surfaces.igs", 10.0, 1e-3, 10.0, 0.95, 25.0),
        ("onera-m6-sharp-te.igs", 15.0, 5e-4, 20.0, 0.95, 0.0),
    ] {
        let m = geometry::iges::read_file(&shared(name)).unwrap().model;
        let all: Vec<usize> = (0..m.faces.len()).collect();
        let size = m.bbox().diagonal();
        let f = field(&m, &all, theta, min * size.min(1.0), max.min(0.1 * size), 0.2);
        let (_, q) = check(&m, &f, name);
        assert!(q.unit >= unit_bound, "{name}: {:.3}", q.unit);
        assert!(q.min_angle >= angle_bound, "{name}: {:.1}°", q.min_angle);
    }
}

#[test]
fn the_same_grid_whatever_the_thread_count() {
    let mut faces = torus_faces(Point3::origin(), Vector3::z(), 2.0, 0.6, 0).unwrap();
    faces.extend(box_faces(Point3::new(-4., -4., -4.), Point3::new(4., 4., 4.), 1).unwrap());
    let m = model(faces);
    let f = field(&m, &[0], 12.0, 0.02, 0.6, 0.2);
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| surface::mesh(&m, &f, &surface::SurfaceOptions::default(), &|_, _| {}))
    };
    let (a, _) = run(1).unwrap();
    let (b, _) = run(2).unwrap();
    assert_eq!(a, b);
}

/// The sphere in a box of [`sphere_in_a_box`], for the options' tests.
fn sphere_in_box() -> (Model, SizingField) {
    let mut faces = sphere_faces(Point3::origin(), 1.0, 0).unwrap();
    faces.extend(box_faces(Point3::new(-4., -4., -4.), Point3::new(4., 4., 4.), 1).unwrap());
    let m = model(faces);
    let f = field(&m, &[0], 10.0, 0.01, 0.8, 0.15);
    (m, f)
}

type Grid = (SurfaceMesh, Vec<surface::FaceReport>);

fn mesh_with(m: &Model, f: &SizingField, opts: &surface::SurfaceOptions) -> Result<Grid, surface::SurfaceError> {
    surface::mesh(m, f, opts, &|_, _| {})
}

/// `max_triangles` bounds the grid: below the grid's count the stage stops, refused before any
/// face is meshed when the edges' prediction is past `prediction_margin` times the budget and
/// by the budget itself otherwise; a budget the faces' draws fit in gives the same grid.
#[test]
fn the_triangle_budget_and_the_prediction_margin() {
    let (m, f) = sphere_in_box();
    let defaults = surface::SurfaceOptions::default();
    let (grid, faces) = mesh_with(&m, &f, &defaults).unwrap();
    let n = grid.triangles.len();
    let nodes = surface::edges::discretise(&m, &f, &defaults).unwrap();
    let predicted = surface::edges::predicted_triangles(&m, &nodes);
    assert!(predicted > 0.5 * n as f64 && predicted < 2.0 * n as f64, "{predicted} for {n}");
    let budget = n / 2;
    let too_large = |margin: f64| {
        let opts = surface::SurfaceOptions { max_triangles: budget, prediction_margin: margin, ..defaults };
        match mesh_with(&m, &f, &opts) {
            Err(surface::SurfaceError::TooLarge { place }) => place,
            other => panic!("margin {margin}: {:?}", other.map(|(g, _)| g.triangles.len())),
        }
    };
    // The prediction is twice the budget: refused at once under a margin of 1, by the budget
    // while meshing under one of 4 (and under the default 10).
    let at_once = too_large(1.0);
    assert!(at_once.contains("the edges' spacing implies"), "{at_once}");
    for margin in [4.0, defaults.prediction_margin] {
        let later = too_large(margin);
        assert!(later.contains("the budget ran out on face"), "{later}");
    }
    // Each face draws at most one step past its own triangles.
    let fits = n + defaults.front.budget_step * faces.len();
    let (bounded, _) = mesh_with(&m, &f, &surface::SurfaceOptions { max_triangles: fits, ..defaults }).unwrap();
    assert_eq!(bounded, grid);
}

/// The improvement's rounds and sweeps at 0 leave the front's grid: no swap, no node moved —
/// the same triangle and node counts and the same boundary nodes as the improved grid, its
/// interior nodes elsewhere and its least angle lower.
#[test]
fn no_improvement_leaves_the_fronts_grid() {
    let (m, f) = sphere_in_box();
    let defaults = surface::SurfaceOptions::default();
    let (improved, faces) = mesh_with(&m, &f, &defaults).unwrap();
    assert!(faces.iter().map(|r| r.swaps).sum::<usize>() > 0);
    let off = surface::improve::ImproveOptions { rounds: 0, swap_sweeps: 0, ..defaults.improve };
    let (raw, raw_faces) = mesh_with(&m, &f, &surface::SurfaceOptions { improve: off, ..defaults }).unwrap();
    assert!(raw_faces.iter().all(|r| r.swaps == 0));
    assert_eq!(raw.triangles.len(), improved.triangles.len());
    assert_eq!(raw.points.len(), improved.points.len());
    // Nodes by position (the grid numbers them by first use, which swaps change): the same
    // edge nodes, and most interior ones elsewhere.
    let key = |p: &Point3| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
    let places = |g: &SurfaceMesh| g.points.iter().map(key).collect::<HashSet<_>>();
    let (raw_at, improved_at) = (places(&raw), places(&improved));
    let edge_at: HashSet<_> = surface::edges::discretise(&m, &f, &defaults).unwrap().points.iter().map(key).collect();
    let raw_edges: HashSet<_> = raw_at.intersection(&edge_at).collect();
    let improved_edges: HashSet<_> = improved_at.intersection(&edge_at).collect();
    assert!(!raw_edges.is_empty());
    assert_eq!(raw_edges, improved_edges);
    let interior = raw.points.len() - raw_edges.len();
    let moved = raw_at.difference(&improved_at).count();
    assert!(moved > interior / 2, "{moved} of {interior} interior nodes moved");
    let (raw_angle, improved_angle) = (triangle_angles(&raw).0, triangle_angles(&improved).0);
    assert!(raw_angle < improved_angle, "{raw_angle:.2}° unimproved, {improved_angle:.2}° improved");
}

#[test]
fn an_open_loop_is_refused_naming_the_face() {
    // A square patch whose loop has only three of its four sides.
    let s = geometry::Surface::bilinear(
        Point3::new(0., 0., 0.),
        Point3::new(1., 0., 0.),
        Point3::new(0., 1., 0.),
        Point3::new(1., 1., 0.),
    );
    let mut face = RawFace::untrimmed(s, 0, "plane", "test".into());
    face.loops[0].coedges.pop();
    let m = model(vec![face]);
    let f = field(&m, &[0], 10.0, 0.01, 0.2, 0.2);
    let err = surface::mesh(&m, &f, &surface::SurfaceOptions::default(), &|_, _| {}).unwrap_err();
    assert!(matches!(err, surface::SurfaceError::Geometry { face: 1, .. }), "{err}");
    assert!(err.to_string().contains("face 1") && err.to_string().contains("open"), "{err}");
}

/// Paper Figs. 5 and 10f: a stretched field gives triangles stretched along its direction. One
/// point source stretched 6× along d = (2, 1, 0)/√5 and h clamped to 0.1 make the field
/// uniform: h = 0.1 across d, H = 0.6 along it, everywhere. On the box's top and bottom faces
/// (d in their plane) a triangle equilateral in the metric has model area √3/4·hH, so the face
/// holds about A/(0.433·hH) of them, 6× fewer than isotropic, each with its longest edge near d.
#[test]
fn stretched_field_gives_triangles_stretched_along_it() {
    use sizing::{Direction, PointSource, Stretch};
    let m = model(box_faces(Point3::new(0., 0., 0.), Point3::new(3., 2., 1.), 1).unwrap());
    let d = Vector3::new(2.0, 1.0, 0.0).normalize();
    let (h, ratio) = (0.1, 6.0);
    let stretch = Some(Stretch { ratio, direction: Direction::Fixed(d) });
    let source = Source::Point(PointSource { center: Point3::new(1.5, 1.0, 0.5), spacing: h, strength: 1.0, stretch });
    let f = SizingField::new(SizingParams::new(h, h), vec![source]).unwrap();
    let s = f.size(&Point3::new(0.0, 2.0, 1.0));
    assert!((s.spacing - h).abs() < 1e-12 && (s.secondary - ratio * h).abs() < 1e-12, "{s:?}");
    let (grid, q) = check(&m, &f, "stretched box");
    assert!(q.unit >= 0.95, "{:.3} of edges in the unit range", q.unit);
    // Angles in the metric (the points mapped by M^½, under which the field is isotropic).
    let (metric_min, _, _) = mesh::quality::metric_triangle_angles(&grid, |p| f.size(p).metric_root());
    assert!(metric_min >= 20.0, "metric min angle {metric_min:.1}°");
    // Top and bottom: counts and alignment.
    let normal_z: Vec<usize> =
        (0..grid.triangles.len()).filter(|&t| grid.normal(t).normalize().z.abs() > 0.99).collect();
    let expected = 2.0 * 6.0 / (0.25 * 3f64.sqrt() * h * ratio * h);
    let count = normal_z.len() as f64;
    assert!((count / expected - 1.0).abs() < 0.2, "{count} triangles on top and bottom, {expected:.0} expected");
    let aligned = normal_z
        .iter()
        .filter(|&&t| {
            let p = grid.triangles[t].map(|v| grid.points[v as usize]);
            let longest = (0..3).map(|k| p[(k + 1) % 3] - p[k]).max_by(|a, b| a.norm().total_cmp(&b.norm())).unwrap();
            longest.normalize().dot(&d).abs() > 30f64.to_radians().cos()
        })
        .count();
    assert!(aligned as f64 >= 0.9 * count, "{aligned} of {count} triangles have their longest edge within 30° of d");
}

/// The block's faces (CATIA V5, via STEP; cad/Block.stp) that its collapsed edges broke: face
/// 249, a cylinder's side with two zero-length sliver edges along v = const, each taken for a
/// pole whose fan of rings round the whole u range crossed the face (refused as "too coarse for
/// its curvature"); and face 478, a 346° sector of a cone whose apex is a true pole, where the
/// fan's rings went round the missing 14° too and the front stopped. Each meshes at a uniform
/// spacing to its own area, within the chords' deficit.
#[test]
fn collapsed_edges_that_are_no_full_pole_get_no_fan() {
    let m = geometry::step::read_file(&testdata::cad("Block.stp")).unwrap().model;
    let opts = surface::SurfaceOptions::default();
    for (f, h, tolerance) in [(248, 0.4, 1e-3), (477, 0.1, 5e-3)] {
        let degenerate =
            m.faces[f].loops.iter().flat_map(|l| &l.coedges).filter(|c| m.edges[c.edge.index()].degenerate);
        assert!(degenerate.count() >= 1, "cad/Block.stp changed");
        let field = SizingField::new(SizingParams::new(h, h), Vec::new()).unwrap();
        let nodes = surface::edges::discretise(&m, &field, &opts).unwrap();
        let g = surface::front::mesh_face(&m, f, &nodes, &field, &surface::front::Budget::new(usize::MAX), &opts)
            .unwrap_or_else(|e| panic!("{e}"));
        let area: f64 = g
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|v| g.points[v as usize]);
                0.5 * (b - a).cross(&(c - a)).norm()
            })
            .sum();
        let want = m.faces[f].area;
        assert!((area - want).abs() < tolerance * want, "face {}: grid {area} against the face's {want}", f + 1);
    }
}

/// The area the triangles cover is the surface's, to 1e-5 at 30° and 1e-6 at 15°, while their
/// flat area falls short of it by the chordal deficit, about four times less at half the angle: by
/// hand, a sphere of radius 1 (4π), a torus of radii 2 and 0.6 (4π²·2·0.6) and a closed
/// cylinder of radius 0.5 and length 3 (2π·0.5·3 + 2·π·0.25).
#[test]
fn the_covered_area_is_the_surfaces_and_the_flat_area_falls_short_by_the_chords() {
    use std::f64::consts::PI;
    let cases = [
        ("sphere", sphere_faces(Point3::origin(), 1.0, 0).unwrap(), 4.0 * PI),
        ("torus", torus_faces(Point3::origin(), Vector3::z(), 2.0, 0.6, 0).unwrap(), 4.0 * PI * PI * 2.0 * 0.6),
        (
            "cylinder",
            cylinder_faces(Point3::origin(), Point3::new(0., 0., 3.), 0.5, 0).unwrap(),
            2.0 * PI * 0.5 * 3.0 + 2.0 * PI * 0.25,
        ),
    ];
    for (name, faces, exact) in cases {
        let m = model(faces);
        let all: Vec<usize> = (0..m.faces.len()).collect();
        let mut deficits = Vec::new();
        for theta in [30.0, 15.0] {
            let f = field(&m, &all, theta, 1e-3, 10.0, 0.2);
            let (grid, reports) = surface::mesh(&m, &f, &surface::SurfaceOptions::default(), &|_, _| {}).unwrap();
            let flat: f64 = (0..grid.triangles.len()).map(|t| 0.5 * grid.normal(t).norm()).sum();
            let covered: f64 = reports.iter().map(|r| r.covered_area).sum();
            let deficit = (exact - flat) / exact;
            assert!(deficit > 0.0, "{name} at {theta}°: flat {flat} against {exact}");
            // Romberg's table on the 1, 4 and 16 triangles leaves terms in h⁶: under 1e-5 of
            // the area at 30° (the sphere's 2.1e-6 the most), 1e-6 at 15°, each within the
            // uncertainty the faces report.
            let off = (covered - exact).abs() / exact;
            let uncertainty: f64 = reports.iter().map(|r| r.covered_uncertainty).sum::<f64>() / exact;
            eprintln!("{name} at {theta}°: flat area short by {deficit:.2e}, covered area off by {off:.2e} (uncertainty {uncertainty:.2e})");
            let bar = if theta > 20.0 { 1e-5 } else { 1e-6 };
            assert!(
                off < bar && off <= uncertainty,
                "{name} at {theta}°: covered {covered} against {exact} ({off:.2e}, uncertainty {uncertainty:.2e})"
            );
            deficits.push(deficit);
        }
        // Half the angle, half the spacing: a quarter of the deficit (h² in eq. 7's Δs).
        let ratio = deficits[0] / deficits[1];
        assert!((2.5..6.0).contains(&ratio), "{name}: deficits {deficits:?}");
    }
}
