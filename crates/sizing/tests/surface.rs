//! Surface sources: the curvature option on a sphere (Δs₀ = 2 sin(θ/2)·R everywhere on it), the
//! other options, trimmed faces, and the bounding boxes against direct queries on the shared
//! ONERA M6 wing and a torus.

use geometry::brep::{sew, RawFace};
use geometry::primitives::{box_faces, cone_faces, cylinder_faces, sphere_faces, torus_faces};
use geometry::tolerance::Tolerances;
use geometry::{FaceId, Model, Point3, Surface, Tag, Vector3};
use sizing::{BoxMode, Direction, SizingField, SizingParams, Source, Stretch, SurfaceOptions, SurfaceSource};

fn model(faces: Vec<RawFace>) -> Model {
    let size = RawFace::extent(&faces).diagonal();
    sew(faces, vec![Tag::new("body", 4000)], Tolerances::for_model(size, None), "model", Vec::new())
}

/// A deterministic pseudo-random sequence in [0, 1).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn unit(&mut self) -> Vector3 {
        loop {
            let v = Vector3::new(2.0 * self.next() - 1.0, 2.0 * self.next() - 1.0, 2.0 * self.next() - 1.0);
            if v.norm() > 0.1 && v.norm() < 1.0 {
                return v.normalize();
            }
        }
    }
}

fn params(min: f64, max: f64, mode: BoxMode) -> SizingParams {
    let mut p = SizingParams::new(min, max);
    p.mean_spacing = Some(1.0);
    p.bbox = mode;
    p
}

fn curvature(theta: f64) -> SurfaceOptions {
    SurfaceOptions { curvature_angle: Some(theta), ..SurfaceOptions::default() }
}

#[test]
fn curvature_spacing_on_a_sphere_is_two_sin_half_theta_r() {
    let (c, r) = (Point3::new(0.3, -0.2, 1.0), 2.0);
    let m = model(sphere_faces(c, r, 0).unwrap());
    for theta in [15.0f64, 7.5] {
        let expected = 2.0 * (0.5 * theta.to_radians()).sin() * r;
        let src = SurfaceSource::from_face(&m, FaceId(0), &curvature(theta), sizing::Bounds { min: 1e-6, max: 10.0 })
            .unwrap();
        // Every grid node, poles included (the pole rows take the curvature 10⁻³ of the domain
        // inside, where the first fundamental form is nearly singular: 10⁻⁷).
        for h in &src.grid().spacing {
            assert!((h / expected - 1.0).abs() < 1e-7, "node Δs₀ {h} vs {expected}");
        }
        let f = SizingField::new(params(1e-6, 10.0, BoxMode::Direct), vec![Source::Surface(Box::new(src))]).unwrap();
        let mut rng = Lcg(7);
        for _ in 0..200 {
            let d = rng.unit();
            let on = c + d * r;
            let h = f.spacing(&on);
            assert!((h / expected - 1.0).abs() < 1e-7, "Δs on the sphere {h} vs {expected} at {on}");
            // Off the surface: the growth law from the foot point, r = distance to the sphere.
            let off = c + d * (r + 0.7);
            let h = f.spacing(&off);
            assert!((h / (expected + 0.1 * 0.7) - 1.0).abs() < 1e-7, "{h}");
            let inside = c + d * (r - 0.5);
            assert!((f.spacing(&inside) / (expected + 0.05) - 1.0).abs() < 1e-7);
        }
    }
}

#[test]
fn corner_values_are_bilinear_and_cells_across_use_the_shortest_edge() {
    // A flat 4 × 1 patch: corners 0.1, 0.3, 0.1, 0.3 along u; no smoothing effect (growth 10).
    let s = Surface::bilinear(
        Point3::new(0., 0., 0.),
        Point3::new(4., 0., 0.),
        Point3::new(0., 1., 0.),
        Point3::new(4., 1., 0.),
    );
    let opts = SurfaceOptions {
        curvature_angle: None,
        corner_spacing: Some([0.1, 0.3, 0.1, 0.3]),
        surface_growth: 10.0,
        ..SurfaceOptions::default()
    };
    let src = SurfaceSource::from_surface(s.clone(), &opts, sizing::Bounds { min: 1e-6, max: 10.0 }).unwrap();
    let f = SizingField::new(params(1e-6, 10.0, BoxMode::Direct), vec![Source::Surface(Box::new(src))]).unwrap();
    let ((u0, u1), _) = s.domain();
    for k in 0..=10 {
        let x = 4.0 * k as f64 / 10.0;
        let s_par = x / 4.0;
        let _ = (u0, u1);
        let expected = 0.1 + 0.2 * s_par;
        let h = f.spacing(&Point3::new(x, 0.5, 0.0));
        assert!((h - expected).abs() < 1e-9, "at x = {x}: {h} vs {expected}");
        // Above the patch: r = 2.
        let h = f.spacing(&Point3::new(x, 0.5, 2.0));
        assert!((h - expected - 0.2).abs() < 1e-9);
    }
    // Option 3: 4 cells across the shortest edge (1.0): 0.25, blended by the minimum.
    let opts = SurfaceOptions { cells_across: Some(4.0), ..opts };
    let src = SurfaceSource::from_surface(s, &opts, sizing::Bounds { min: 1e-6, max: 10.0 }).unwrap();
    let h = src.grid().interpolate(0.99, 0.5);
    assert!((h - 0.25).abs() < 1e-9, "{h}");
    assert!((src.grid().interpolate(0.0, 0.5) - 0.1).abs() < 1e-9);
}

#[test]
fn smoothing_limits_the_growth_on_the_surface() {
    // Corner spacing jumps from 0.01 to 1 across a 1 × 1 patch; Γ_s = 0.2 limits each node to
    // its neighbour + 0.2·distance, so Δs₀ ≤ 0.01 + 0.2·(distance along the grid).
    let s = Surface::bilinear(
        Point3::new(0., 0., 0.),
        Point3::new(1., 0., 0.),
        Point3::new(0., 1., 0.),
        Point3::new(1., 1., 0.),
    );
    let opts = SurfaceOptions {
        curvature_angle: None,
        corner_spacing: Some([0.01, 1.0, 1.0, 1.0]),
        surface_growth: 0.2,
        grid: Some((21, 21)),
        ..SurfaceOptions::default()
    };
    let src = SurfaceSource::from_surface(s, &opts, sizing::Bounds { min: 1e-6, max: 10.0 }).unwrap();
    let g = src.grid();
    assert_eq!(g.spacing[0], 0.01);
    for (k, h) in g.spacing.iter().enumerate() {
        let (i, j) = (k % 21, k / 21);
        let manhattan = (i + j) as f64 / 20.0;
        assert!(*h <= 0.01 + 0.2 * manhattan + 1e-12, "node ({i},{j}) = {h}");
        // And neighbours never differ by more than Γ_s·distance.
        if i > 0 {
            assert!((h - g.spacing[k - 1]).abs() <= 0.2 / 20.0 + 1e-12);
        }
    }
    // Along the edge v = 0 the limit is reached exactly: 0.01 + 0.2·x.
    assert!((g.spacing[10] - (0.01 + 0.2 * 0.5)).abs() < 1e-12);
}

#[test]
fn trimmed_cap_is_measured_inside_its_loop() {
    // The cone's flat caps are trimmed planes: beside a cap, the distance is to its circular edge,
    // not to the (larger) plane.
    let m = model(cone_faces(Point3::new(0., 0., 0.), Point3::new(0., 0., 2.), 1.0, 0.5, 0).unwrap());
    let cap = m.faces.iter().position(|f| f.kind == "plane" && f.surface.point(0.5, 0.5).z < 1e-9);
    let cap = FaceId(cap.expect("a cap at z = 0") as u32);
    let opts = SurfaceOptions { curvature_angle: None, spacing: Some(0.1), ..SurfaceOptions::default() };
    let src = SurfaceSource::from_face(&m, cap, &opts, sizing::Bounds { min: 1e-6, max: 10.0 }).unwrap();
    // A point in the cap's plane, 3 from the centre: 2 from the rim.
    let foot = src.foot(&Point3::new(3.0, 0.0, 0.0));
    assert!((foot.distance - 2.0).abs() < 1e-6, "{}", foot.distance);
    // Below the cap's centre: straight down.
    let foot = src.foot(&Point3::new(0.2, 0.1, -1.5));
    assert!((foot.distance - 1.5).abs() < 1e-9, "{}", foot.distance);
}

#[test]
fn stretching_along_u_follows_the_tangent() {
    // A uniform spacing, not the curvature option: nothing holds the ratio.
    let m = model(sphere_faces(Point3::origin(), 1.0, 0).unwrap());
    let uniform = SurfaceOptions { curvature_angle: None, spacing: Some(0.1), ..SurfaceOptions::default() };
    let mut src = SurfaceSource::from_face(&m, FaceId(0), &uniform, sizing::Bounds { min: 1e-6, max: 10.0 }).unwrap();
    src.stretch = Some(Stretch { ratio: 5.0, direction: Direction::U });
    let f = SizingField::new(params(1e-6, 10.0, BoxMode::Direct), vec![Source::Surface(Box::new(src))]).unwrap();
    assert!(f.warnings().is_empty(), "{:?}", f.warnings());
    let x = Point3::new(0.0, 1.0, 0.0) * 1.0;
    let s = f.size(&x);
    // On the equator the u (longitude) tangent at (0, 1, 0) is ±x.
    assert!((s.direction.x.abs() - 1.0).abs() < 1e-9, "{:?}", s.direction);
    assert!((s.secondary / s.spacing - 5.0).abs() < 1e-12);
}

/// With the curvature option, the stretched spacing along d is held to eq. (7) with the normal
/// curvature along d: on a sphere (κ_d = κ_max = 1/R in every direction) the ratio falls to 1,
/// with a warning; on a cylinder stretched along its axis (κ = 0 there) the ratio stands; a
/// fixed direction at 60° to the cylinder's axis has κ_d = sin²60°/R (Euler), so the ratio is
/// held to 1/sin²60° = 4/3 where 5 was asked.
#[test]
fn curvature_holds_the_stretching_along_a_curved_direction() {
    let bounds = sizing::Bounds { min: 1e-6, max: 10.0 };
    let field = |m: &Model, face: u32, direction: Direction| {
        let mut src = SurfaceSource::from_face(m, FaceId(face), &curvature(15.0), bounds).unwrap();
        src.stretch = Some(Stretch { ratio: 5.0, direction });
        SizingField::new(params(1e-6, 10.0, BoxMode::Direct), vec![Source::Surface(Box::new(src))]).unwrap()
    };
    let sphere = model(sphere_faces(Point3::origin(), 1.0, 0).unwrap());
    let f = field(&sphere, 0, Direction::U);
    let s = f.size(&Point3::new(0.0, 1.0, 0.0));
    assert!((s.secondary / s.spacing - 1.0).abs() < 1e-6, "{s:?}");
    assert!(f.warnings().len() == 1 && f.warnings()[0].contains("curvature"), "{:?}", f.warnings());
    // A cylinder of radius 0.5 along z: its side is the face whose grid points all lie at
    // radius 0.5.
    let cyl = model(
        geometry::primitives::cylinder_faces(Point3::new(0.0, 0.0, -1.0), Point3::new(0.0, 0.0, 1.0), 0.5, 0).unwrap(),
    );
    let side = (0..cyl.faces.len() as u32)
        .find(|&i| {
            let src = SurfaceSource::from_face(&cyl, FaceId(i), &curvature(15.0), bounds).unwrap();
            src.grid().points.iter().all(|p| ((p.x * p.x + p.y * p.y).sqrt() - 0.5).abs() < 1e-9)
        })
        .unwrap();
    let x = Point3::new(0.5, 0.0, 0.2);
    let axial = field(&cyl, side, Direction::Fixed(Vector3::z()));
    let s = axial.size(&x);
    assert!((s.secondary / s.spacing - 5.0).abs() < 1e-9, "{s:?}");
    assert!(axial.warnings().is_empty(), "{:?}", axial.warnings());
    let (c, sn) = (60f64.to_radians().cos(), 60f64.to_radians().sin());
    let slanted = field(&cyl, side, Direction::Fixed(Vector3::new(0.0, sn, c)));
    let s = slanted.size(&x);
    assert!((s.secondary / s.spacing - 1.0 / (sn * sn)).abs() < 1e-6, "{s:?}");
}

/// 99th percentile of |footpoint − direct|/direct and of |paper − direct|/direct over points
/// outside every box.
fn box_errors(sources: Vec<Source>, region: (Point3, Point3), count: usize) -> (f64, f64, usize) {
    let f = SizingField::new(params(1e-9, 1e9, BoxMode::Footpoint), sources).unwrap();
    let mut rng = Lcg(11);
    let (lo, hi) = region;
    let mut errs_foot = Vec::new();
    let mut errs_paper = Vec::new();
    let boxes: Vec<_> = (0..f.sources().len()).filter_map(|i| f.source_box(i)).collect();
    while errs_foot.len() < count {
        let x = Point3::new(
            lo.x + (hi.x - lo.x) * rng.next(),
            lo.y + (hi.y - lo.y) * rng.next(),
            lo.z + (hi.z - lo.z) * rng.next(),
        );
        if boxes.iter().any(|b| b.contains(&x)) {
            continue;
        }
        let d = f.size_in(&x, BoxMode::Direct).spacing;
        errs_foot.push((f.size_in(&x, BoxMode::Footpoint).spacing - d).abs() / d);
        errs_paper.push((f.size_in(&x, BoxMode::Paper).spacing - d).abs() / d);
    }
    let p99 = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[(v.len() * 99) / 100]
    };
    (p99(errs_foot), p99(errs_paper), boxes.len())
}

fn curvature_sources(m: &Model, faces: impl Iterator<Item = usize>, min: f64, max: f64) -> Vec<Source> {
    faces
        .map(|i| {
            let s =
                SurfaceSource::from_face(m, FaceId(i as u32), &curvature(15.0), sizing::Bounds { min, max }).unwrap();
            Source::Surface(Box::new(s))
        })
        .collect()
}

#[test]
fn footpoint_boxes_agree_with_direct_queries_on_the_onera_m6_wing() {
    let import = geometry::iges::read_file(&testdata::cad("onera-m6-sharp-te.igs")).unwrap();
    let m = import.model;
    // The wing's faces (not the far-field sphere and symmetry plane, which enclose everything).
    let wing: Vec<usize> = (0..m.faces.len()).filter(|&i| m.faces[i].surface.bbox().diagonal() < 10.0).collect();
    assert!(wing.len() >= 8, "{wing:?}");
    let b = wing.iter().fold(geometry::Aabb::empty(), |b, &i| b.union(&m.faces[i].surface.bbox()));
    let pad = Vector3::repeat(b.diagonal());
    let sources = curvature_sources(&m, wing.into_iter(), 1e-3, 0.2);
    let (foot, paper, n) = box_errors(sources, (b.min - pad, b.max + pad), 1500);
    eprintln!("ONERA M6, {n} boxes: p99 relative error footpoint {foot:.2e}, paper {paper:.2e}");
    assert!(foot < 0.01, "footpoint p99 error {foot}");
}

#[test]
fn footpoint_boxes_agree_with_direct_queries_on_a_torus() {
    let m = model(torus_faces(Point3::origin(), Vector3::new(0.2, 0.1, 1.0), 2.0, 0.6, 0).unwrap());
    let b = m.bbox();
    let pad = Vector3::repeat(0.5 * b.diagonal());
    let sources = curvature_sources(&m, 0..m.faces.len(), 1e-3, 1.0);
    let (foot, paper, n) = box_errors(sources, (b.min - pad, b.max + pad), 1500);
    eprintln!("torus, {n} boxes: p99 relative error footpoint {foot:.2e}, paper {paper:.2e}");
    assert!(foot < 0.01, "footpoint p99 error {foot}");
}

#[test]
fn the_index_gives_the_exhaustive_answer_with_boxes() {
    // Surface sources queried through the index (which lets a footpoint box stop searching
    // beyond the distance that could win) equal the evaluation of every source, in each mode.
    let m = model(torus_faces(Point3::origin(), Vector3::new(0.0, 0.3, 1.0), 2.0, 0.6, 0).unwrap());
    let mut sources = curvature_sources(&m, 0..m.faces.len(), 1e-3, 0.5);
    let s2 = model(sphere_faces(Point3::new(3.5, 0.0, 0.0), 0.4, 0).unwrap());
    sources.extend(curvature_sources(&s2, 0..1, 1e-3, 0.5));
    let f = SizingField::new(params(1e-3, 0.5, BoxMode::Footpoint), sources).unwrap();
    let mut rng = Lcg(5);
    for _ in 0..400 {
        let x = Point3::new(12.0 * rng.next() - 6.0, 12.0 * rng.next() - 6.0, 8.0 * rng.next() - 4.0);
        for mode in [BoxMode::Direct, BoxMode::Paper, BoxMode::Footpoint] {
            let fast = f.size_in(&x, mode).spacing;
            let all = f.size_exhaustive(&x, mode).spacing;
            assert_eq!(fast.to_bits(), all.to_bits(), "{mode} at {x}: {fast} vs {all}");
        }
    }
}

/// The thin-face option's source on face `f`: its width alone, one cell across.
fn width_source(m: &Model, f: usize) -> SurfaceSource {
    let opts = SurfaceOptions { curvature_angle: None, width_cells: Some(1.0), ..SurfaceOptions::default() };
    SurfaceSource::from_face(m, FaceId(f as u32), &opts, sizing::Bounds { min: 1e-6, max: 10.0 }).unwrap()
}

#[test]
fn a_slab_s_sides_are_as_wide_as_it_is_thick() {
    // A 4 × 1 × 0.01 slab: each side face is a strip 0.01 across (its long edges share no
    // vertex); the top and bottom are 1 across (4 along).
    let m = model(box_faces(Point3::new(0., 0., 0.), Point3::new(4., 1., 0.01), 0).unwrap());
    for (f, face) in m.faces.iter().enumerate() {
        let w =
            SurfaceSource::least_width(&m, FaceId(f as u32), f64::INFINITY).expect("every side of a box has a width");
        let expected = if face.origin.ends_with("z-") || face.origin.ends_with("z+") { 1.0 } else { 0.01 };
        assert!((w - expected).abs() < 1e-9, "{}: width {w}, expected {expected}", face.origin);
    }
    // The strip's source: Δs₀ = 0.01 in its middle, far from its short ends.
    let side = m.faces.iter().position(|f| f.origin.ends_with("y-")).unwrap();
    let src = width_source(&m, side);
    let h = src.grid().interpolate(0.5, 0.5);
    assert!((h - 0.01).abs() < 1e-9, "{h}");
}

/// A strip is a width from two sewing tolerances across ([`sizing::short_edges::sliver`]): a
/// slab 4 × 1 × t of a file whose tolerance is 1e-4 has sides t wide at t = 3e-4 (a chamfer strip
/// of the machined block is 3.7 of its file's tolerances across) and none at t = 1.5e-4, where
/// the sewing could merge the strip's two long edges.
#[test]
fn a_strip_a_few_sewing_tolerances_across_has_its_width() {
    for (t, counted) in [(3e-4, true), (1.5e-4, false)] {
        let faces = box_faces(Point3::new(0., 0., 0.), Point3::new(4., 1., t), 0).unwrap();
        let size = RawFace::extent(&faces).diagonal();
        let m = sew(faces, vec![Tag::new("body", 4000)], Tolerances::for_model(size, Some(1e-4)), "model", Vec::new());
        assert_eq!(sizing::short_edges::sliver(&m), 2e-4);
        let side = m.faces.iter().position(|f| f.origin.ends_with("y-")).unwrap();
        let w = SurfaceSource::least_width(&m, FaceId(side as u32), f64::INFINITY);
        if counted {
            assert!(w.is_some_and(|w| (w - t).abs() < 1e-12), "{t}: {w:?}");
        } else {
            assert!(w.is_none_or(|w| w >= 1.0 - 1e-9), "{t}: {w:?}");
        }
    }
}

#[test]
fn a_thin_drum_s_wall_has_its_height_and_its_caps_no_width() {
    // A cylinder of radius 1 and height 0.02: the wall's two rims share no vertex (the seam
    // joins them), so it is 0.02 across; a cap is bounded by one round edge, a corner-free
    // boundary with nothing across it.
    let m = model(cylinder_faces(Point3::new(0., 0., 0.), Point3::new(0., 0., 0.02), 1.0, 0).unwrap());
    for (f, face) in m.faces.iter().enumerate() {
        let w = SurfaceSource::least_width(&m, FaceId(f as u32), f64::INFINITY);
        if face.kind == "plane" {
            assert_eq!(w, None, "{}", face.origin);
        } else {
            let w = w.expect("the wall has a width");
            assert!((w - 0.02).abs() < 1e-6, "{}: {w}", face.origin);
        }
    }
}

#[test]
fn a_hole_does_not_make_its_face_thin_and_a_blunt_base_is_as_wide_as_it_is() {
    // The shared ONERA M6: the symmetry plane (face 2) holds the wing root as a hole 0.1 chord
    // thick, but is 99 wide round it (to its rim, radius 100); each half of the blunt trailing
    // edge's base (faces 5, 6) is a strip as wide as its end edges: 0.0057 at the root, 0.0032
    // at the tip (the edges' lengths in the file).
    let import = geometry::iges::read_file(&testdata::cad("onera-m6-sharp-te.igs")).unwrap();
    let m = import.model;
    let plane = SurfaceSource::least_width(&m, FaceId(1), f64::INFINITY).expect("the plane has a width");
    assert!(plane > 50.0, "the symmetry plane measured {plane} across");
    for f in [4, 5] {
        let ends: Vec<f64> = m.faces[f]
            .loops
            .iter()
            .flat_map(|l| l.coedges.iter())
            .map(|c| m.edges[c.edge.index()].length)
            .filter(|l| *l < 0.01)
            .collect();
        let tip = ends.iter().copied().fold(f64::INFINITY, f64::min);
        let w = SurfaceSource::least_width(&m, FaceId(f as u32), f64::INFINITY).unwrap();
        assert!(w <= tip * (1.0 + 1e-6) && w >= 0.9 * tip, "face {}: width {w}, tip edge {tip}", f + 1);
    }
}
