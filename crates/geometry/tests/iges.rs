//! The IGES reader: the public files in cad/ (counts, closed shells, areas against independent
//! values), files this project writes itself with known answers, and broken files.

use std::f64::consts::PI;
use std::path::PathBuf;

use geometry::brep::{face_area, sew};
use geometry::iges::{read, read_file, read_with, write_model, IgesWriter, Value};
use geometry::primitives::{cylinder_faces, sphere_faces, torus_faces, wing_faces, Naca4, WingSpec};
use geometry::tolerance::Tolerances;
use geometry::{Model, Point3, Tag};

fn areas(m: &Model) -> Vec<f64> {
    m.faces.iter().map(face_area).collect()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn rational_sphere_is_one_closed_face_of_area_four_pi_r2() {
    let imp = read_file(&testdata::cad("sphere-rational.igs")).unwrap();
    let m = &imp.model;
    m.validate().unwrap_or_else(|e| panic!("invalid topology: {e:?}"));
    assert_eq!(m.faces.len(), 1);
    assert_eq!(m.shells.len(), 1);
    assert!(m.shells[0].closed && m.shells[0].oriented);
    // The radius, measured on the surface (independently of the area integration).
    let s = &m.faces[0].surface;
    let ((u0, u1), (v0, v1)) = s.domain();
    let mut r: Vec<f64> = Vec::new();
    for i in 0..=20 {
        for j in 0..=20 {
            r.push(s.point(u0 + (u1 - u0) * i as f64 / 20.0, v0 + (v1 - v0) * j as f64 / 20.0).coords.norm());
        }
    }
    let radius = r[0];
    assert!(r.iter().all(|x| (x - radius).abs() < 1e-12), "not a sphere about the origin");
    assert!(rel(areas(m)[0], 4.0 * PI * radius * radius) < 1e-9, "{}", areas(m)[0]);
    assert!(rel(m.shells[0].volume, 4.0 / 3.0 * PI * radius.powi(3)) < 1e-9);
    assert_eq!(m.units, "MM");
    // Attribute entities are skipped and said so.
    assert!(m.notes.iter().any(|n| n.contains("314")), "{:?}", m.notes);
}

/// Per-face areas from an independent computation, in order of size: Open CASCADE's own IGES
/// reader and mass properties, stored in `cad/reference.json` by `cad/reference.py`.
fn occ_areas(name: &str) -> Vec<f64> {
    let mut a = testdata::reference(name).faces;
    a.sort_by(f64::total_cmp);
    a
}

#[test]
fn bounded_surface_cube_sews_into_a_closed_box() {
    let imp = read_file(&testdata::cad("cube-bounded-surfaces.igs")).unwrap();
    let m = &imp.model;
    m.validate().unwrap_or_else(|e| panic!("invalid topology: {e:?}"));
    assert_eq!((m.faces.len(), m.edges.len(), m.vertices.len()), (6, 12, 8));
    assert_eq!(m.shells.len(), 1);
    assert!(m.shells[0].closed && m.shells[0].oriented);
    let mut ours = areas(m);
    ours.sort_by(f64::total_cmp);
    let theirs = occ_areas("cube-bounded-surfaces.igs");
    assert_eq!(ours.len(), theirs.len());
    for (a, b) in ours.iter().zip(&theirs) {
        assert!(rel(*a, *b) < 1e-6, "face area {a} vs Open CASCADE {b}");
    }
}

#[test]
fn onera_m6_wing_symmetry_plane_and_far_field_form_one_closed_domain() {
    let imp = read_file(&testdata::cad("onera-m6-sharp-te.igs")).unwrap();
    let m = &imp.model;
    m.validate().unwrap_or_else(|e| panic!("invalid topology: {e:?}"));
    assert_eq!(m.faces.len(), 12);
    assert_eq!(m.shells.len(), 1, "wing, symmetry plane and far field must sew into one shell");
    assert!(m.shells[0].closed, "open edges: {:?}", m.open_edges());
    assert!(m.shells[0].oriented);
    let a = areas(m);
    // Far-field hemisphere of radius 100 (2πR², to the file's 10-digit π).
    let hemi = a.iter().copied().fold(0.0, f64::max);
    assert!(rel(hemi, 2.0 * PI * 1e4) < 1e-9, "{hemi}");
    // Symmetry plane: the half disk πR² minus the root section; the section area (≈ 0.685·t/c for
    // this family) is computed here by the shoelace formula on the wing's root curve, sampled
    // independently of the face integration.
    let plane = m.faces.iter().position(|f| f.kind == "plane" && face_area(f) > 1e3).unwrap();
    let pf = &m.faces[plane];
    let hole = &pf.loops[1];
    let mut pts: Vec<Point3> = Vec::new();
    for ce in &hole.coedges {
        for (_, q) in ce.pcurve.sample(20000) {
            pts.push(pf.surface.point(q.x, q.y));
        }
    }
    let section: f64 = (0..pts.len())
        .map(|i| {
            let (p, q) = (pts[i], pts[(i + 1) % pts.len()]);
            0.5 * (p.x * q.z - q.x * p.z)
        })
        .sum::<f64>()
        .abs();
    assert!((section - 0.0683).abs() < 0.002, "root section area {section}");
    assert!(rel(face_area(pf), PI * 1e4 - section) < 1e-9, "{} vs {}", face_area(pf), PI * 1e4 - section);
    // Planar faces against the shoelace area of their loops (sampled densely in the plane);
    // curved faces against Open CASCADE. OCC's own mass properties are not reliable below
    // ~1e-5 here: its symmetry-plane area exceeds the full disk πR² by 8e-6, and for the tip
    // faces of 1e-6 area it moves by 1e-4 with its tessellation; faces under 1e-3 are therefore
    // compared to 1e-4. (The file's parameter-space and model-space trimming curves themselves
    // agree to a few 1e-6 of the area: recomputing the pcurves by projection moves no curved face
    // by more than 4e-6.)
    for f in m.faces.iter().filter(|f| f.kind == "plane") {
        let n = f.surface.normal(0.5, 0.5).unwrap();
        let (e1, e2) = geometry::brep::plane_axes(&n);
        let mut shoelace = 0.0;
        for lp in &f.loops {
            let mut pts: Vec<Point3> = Vec::new();
            for ce in &lp.coedges {
                for (_, q) in ce.pcurve.sample(20000) {
                    pts.push(f.surface.point(q.x, q.y));
                }
            }
            shoelace += (0..pts.len())
                .map(|i| {
                    let (p, q) = (pts[i], pts[(i + 1) % pts.len()]);
                    0.5 * (p.coords.dot(&e1) * q.coords.dot(&e2) - q.coords.dot(&e1) * p.coords.dot(&e2))
                })
                .sum::<f64>();
        }
        assert!(
            rel(face_area(f), shoelace.abs()) < 1e-8,
            "{}: {} vs shoelace {}",
            f.origin,
            face_area(f),
            shoelace.abs()
        );
    }
    // Curved faces against OCC, to 1e-6 plus the file's own ambiguity: its parameter-space and
    // model-space trimming curves bound slightly different areas (measured by reading the file a
    // second time with every pcurve recomputed by projection; up to 4e-6 on the tip faces).
    let again = geometry::iges::read_file_with(
        &testdata::cad("onera-m6-sharp-te.igs"),
        geometry::iges::ReadOptions { reproject_trims: true, ..Default::default() },
    )
    .unwrap()
    .model;
    let mut ours: Vec<(f64, f64)> = m
        .faces
        .iter()
        .zip(&again.faces)
        .filter(|(f, _)| f.kind != "plane")
        .map(|(f, g)| (face_area(f), rel(face_area(f), face_area(g))))
        .collect();
    ours.sort_by(|a, b| a.0.total_cmp(&b.0));
    let occ = occ_areas("onera-m6-sharp-te.igs");
    // OCC's faces in order of size, without its three planes (the ones nearest ours).
    let planes: Vec<f64> = m.faces.iter().filter(|f| f.kind == "plane").map(face_area).collect();
    let mut theirs: Vec<f64> = occ.clone();
    for p in &planes {
        let k = theirs.iter().enumerate().min_by(|a, b| rel(*a.1, *p).total_cmp(&rel(*b.1, *p))).unwrap().0;
        theirs.remove(k);
    }
    assert_eq!(ours.len(), theirs.len());
    for ((x, ambiguity), y) in ours.iter().zip(&theirs) {
        // OCC's own surface integration is not better than ~2e-6 here: the mirror-image upper
        // and lower wing surfaces differ by 1.5e-6 in OCC (by 1.3e-8 in ours); for the tip faces
        // of 1e-6 area its value moves by 1e-4 with its tessellation.
        let occ_error = if *y > 1e-3 { 2e-6 } else { 1e-4 };
        assert!(
            rel(*x, *y) < 1e-6 + ambiguity + occ_error,
            "face area {x} vs Open CASCADE {y} (file ambiguity {ambiguity:.1e})"
        );
    }
    // Mirror symmetry of the wing (z → −z): each face's area equals its mirror's (the tiny
    // tip-closure faces excepted: the file is not symmetric there, in OCC either).
    let wing: Vec<f64> = m.faces.iter().map(face_area).filter(|a| *a < 10.0 && *a > 1e-3).collect();
    for a in &wing {
        let twin = wing.iter().filter(|b| *b != a).map(|b| rel(*b, *a)).fold(f64::INFINITY, f64::min);
        assert!(twin < 5e-6, "face of area {a} has no mirror image (nearest {twin:.1e})");
    }
    // The enclosed volume: hemisphere minus the half wing (a thin wing: under 0.1).
    let v = m.shells[0].volume;
    assert!(v < 2.0 / 3.0 * PI * 1e6 && v > 2.0 / 3.0 * PI * 1e6 - 0.1, "{v}");
}

fn sewn(faces: Vec<geometry::brep::RawFace>) -> Model {
    let size = geometry::brep::RawFace::extent(&faces).diagonal();
    sew(faces, vec![Tag::new("body", 0)], Tolerances::for_model(size, None), "model", Vec::new())
}

#[test]
fn models_written_as_iges_read_back_with_the_same_topology_area_and_volume() {
    let wing = WingSpec {
        section: Naca4::parse("2412").unwrap(),
        root_chord: 1.0,
        tip_chord: 0.5,
        span: 2.0,
        sweep_deg: 20.0,
        origin: [0.0; 3],
    };
    for (name, faces) in [
        ("sphere", sphere_faces(Point3::new(1., 2., 3.), 0.5, 0).unwrap()),
        ("torus", torus_faces(Point3::origin(), geometry::Vector3::z(), 2.0, 0.5, 0).unwrap()),
        ("cylinder", cylinder_faces(Point3::origin(), Point3::new(0., 0., 2.), 0.3, 0).unwrap()),
        ("wing", wing_faces(&wing, 0).unwrap()),
    ] {
        let m = sewn(faces);
        let text = write_model(&m);
        let back = read(&text).unwrap_or_else(|e| panic!("{name}: {e}")).model;
        back.validate().unwrap_or_else(|e| panic!("{name}: invalid topology after the round trip: {e:?}"));
        assert_eq!(back.faces.len(), m.faces.len(), "{name}");
        assert!(back.shells.iter().all(|s| s.closed && s.oriented), "{name}: {:?}", back.open_edges());
        let (a0, a1): (f64, f64) = (areas(&m).iter().sum(), areas(&back).iter().sum());
        assert!(rel(a1, a0) < 1e-9, "{name}: area {a1} vs {a0}");
        assert!(rel(back.shells[0].volume, m.shells[0].volume) < 1e-8, "{name}");
    }
}

/// A file exercising the analytic entities: a cylinder of radius 2 and height 3 made of a surface
/// of revolution (120: a 110 line about a 110 axis) and two planes (108) trimmed (144/142) by full
/// circles (100, one of them moved by a 124 and one given as a 102 of two half arcs).
fn analytic_cylinder() -> String {
    let mut w = IgesWriter::new("M", 1e-7);
    let r = |x: f64| Value::Real(x);
    let axis = w.add(110, 0, 0, vec![r(0.), r(0.), r(0.), r(0.), r(0.), r(1.)]);
    let gen = w.add(110, 0, 0, vec![r(2.), r(0.), r(0.), r(2.), r(0.), r(3.)]);
    let side = w.add(120, 0, 0, vec![axis.into(), gen.into(), r(0.), r(2.0 * PI)]);
    let bottom_plane = w.add(108, 0, 0, vec![r(0.), r(0.), r(1.), r(0.), 0.into(), r(0.), r(0.), r(0.), r(0.)]);
    let c0 = w.add(100, 0, 0, vec![r(0.), r(0.), r(0.), r(2.), r(0.), r(2.), r(0.)]);
    let on0 = w.add(142, 0, 0, vec![0.into(), bottom_plane.into(), 0.into(), c0.into(), 2.into()]);
    w.add(144, 0, 0, vec![bottom_plane.into(), 1.into(), 0.into(), on0.into()]);
    // Top: two half arcs at z = 0 in their own plane, lifted to z = 3 by a transformation.
    let lift =
        w.add(124, 0, 0, vec![r(1.), r(0.), r(0.), r(0.), r(0.), r(1.), r(0.), r(0.), r(0.), r(0.), r(1.), r(3.)]);
    let top_plane = w.add(108, 0, 0, vec![r(0.), r(0.), r(1.), r(3.), 0.into(), r(0.), r(0.), r(3.), r(0.)]);
    let h1 = w.add(100, 0, lift, vec![r(0.), r(0.), r(0.), r(2.), r(0.), r(-2.), r(0.)]);
    let h2 = w.add(100, 0, lift, vec![r(0.), r(0.), r(0.), r(-2.), r(0.), r(2.), r(0.)]);
    let comp = w.add(102, 0, 0, vec![2.into(), h1.into(), h2.into()]);
    let on1 = w.add(142, 0, 0, vec![0.into(), top_plane.into(), 0.into(), comp.into(), 2.into()]);
    w.add(144, 0, 0, vec![top_plane.into(), 1.into(), 0.into(), on1.into()]);
    let _ = side;
    w.finish()
}

#[test]
fn analytic_entities_become_exact_nurbs() {
    let m = read(&analytic_cylinder()).unwrap().model;
    assert_eq!(m.faces.len(), 3);
    assert_eq!(m.units, "M");
    assert!(m.shells[0].closed && m.shells[0].oriented, "{:?}", m.open_edges());
    let total: f64 = areas(&m).iter().sum();
    assert!(rel(total, 2.0 * PI * 2.0 * 3.0 + 2.0 * PI * 4.0) < 1e-9, "{total}");
    assert!(rel(m.shells[0].volume, PI * 4.0 * 3.0) < 1e-9);
}

fn error_of(text: &str) -> geometry::iges::IgesError {
    read(text).expect_err("the file must be refused")
}

#[test]
fn broken_files_are_refused_naming_the_line() {
    let good = analytic_cylinder();
    let lines: Vec<&str> = good.lines().collect();
    let section = |l: &str| l.chars().nth(72);
    // Truncated (a download cut short): no terminate record.
    let cut = lines[..lines.len() * 3 / 5].join("\n");
    let e = error_of(&cut);
    assert!(e.message.contains("truncated"), "{e}");
    // The last parameter records lost but the terminate record kept: the entity is cut off.
    let last_p = lines.iter().rposition(|l| section(l) == Some('P')).unwrap();
    let mut lost: Vec<&str> = lines.clone();
    lost.remove(last_p);
    let e = error_of(&lost.join("\n"));
    assert!(e.message.contains("cut off") || e.message.contains("outside the parameter section"), "{e}");
    assert!(e.line > 0);
    // A garbled number.
    let garbled = good.replacen("2.0000000000000000E0", "2.0.00000000000000E0", 1);
    let e = error_of(&garbled);
    assert!(e.message.contains("not a number"), "{e}");
    assert_eq!(e.line, garbled.lines().position(|l| l.contains("2.0.00000")).unwrap() + 1);
    // Not IGES at all.
    let e = error_of("solid cube\n  facet normal 0 0 1\nendsolid\n");
    assert!(e.message.contains("columns long"), "{e}");
    assert_eq!(e.line, 1);
    // A wrong section letter.
    let mut bad: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    bad[2].replace_range(72..73, "X");
    let e = error_of(&bad.join("\n"));
    assert_eq!(e.line, 3, "{e}");
    assert!(e.message.contains("column 73"));
    // A pointer to an entity that does not exist.
    let dangling = good.replacen("144,7,1,0,11;", "144,7,1,0,99;", 1);
    assert_ne!(dangling, good, "fixture changed: update the pointer edit");
    let e = error_of(&dangling);
    assert!(e.message.contains("DE 99,") || e.message.contains("DE 99 "), "{e}");
}

#[test]
fn hostile_counts_and_cycles_are_refused_before_allocating() {
    let r = |x: f64| Value::Real(x);
    // A B-spline surface that claims 10^12 control points.
    let mut w = IgesWriter::new("MM", 1e-6);
    w.add(
        128,
        0,
        0,
        vec![
            999_999.into(),
            999_999.into(),
            3.into(),
            3.into(),
            0.into(),
            0.into(),
            0.into(),
            0.into(),
            0.into(),
            r(0.),
        ],
    );
    let e = error_of(&w.finish());
    assert!(e.message.contains("exceed") || e.message.contains("accepted range"), "{e}");
    // A degree of a million.
    let mut w = IgesWriter::new("MM", 1e-6);
    w.add(
        128,
        0,
        0,
        vec![1.into(), 1.into(), 1_000_000.into(), 1.into(), 0.into(), 0.into(), 0.into(), 0.into(), 0.into()],
    );
    let e = error_of(&w.finish());
    assert!(e.message.contains("degree"), "{e}");
    // A knot vector that decreases.
    let mut w = IgesWriter::new("MM", 1e-6);
    let mut p: Vec<Value> =
        vec![1.into(), 1.into(), 1.into(), 1.into(), 0.into(), 0.into(), 0.into(), 0.into(), 0.into()];
    p.extend([0., 1., 0., 1.].map(r));
    p.extend([0., 0., 1., 1.].map(r));
    p.extend([1., 1., 1., 1.].map(r));
    p.extend([0., 0., 0., 1., 0., 0., 0., 1., 0., 1., 1., 0.].map(r));
    p.extend([0., 1., 0., 1.].map(r));
    w.add(128, 0, 0, p);
    let e = error_of(&w.finish());
    assert!(e.message.contains("decreases"), "{e}");
    // A composite curve that contains itself, used as a trimming curve.
    let mut w = IgesWriter::new("MM", 1e-6);
    let plane = w.add(108, 0, 0, vec![r(0.), r(0.), r(1.), r(0.), 0.into(), r(0.), r(0.), r(0.), r(0.)]);
    let comp = w.add(102, 0, 0, vec![1.into(), 3.into()]);
    let on = w.add(142, 0, 0, vec![0.into(), plane.into(), 0.into(), comp.into(), 2.into()]);
    w.add(144, 0, 0, vec![plane.into(), 1.into(), 0.into(), on.into()]);
    let e = error_of(&w.finish());
    assert!(e.message.contains("contains itself"), "{e}");
    // Transformations that refer to each other.
    let mut w = IgesWriter::new("MM", 1e-6);
    w.add(124, 0, 3, vec![r(1.), r(0.), r(0.), r(0.), r(0.), r(1.), r(0.), r(0.), r(0.), r(0.), r(1.), r(0.)]);
    w.add(124, 0, 1, vec![r(1.), r(0.), r(0.), r(0.), r(0.), r(1.), r(0.), r(0.), r(0.), r(0.), r(1.), r(0.)]);
    let line = w.add(110, 0, 1, vec![r(0.), r(0.), r(0.), r(1.), r(0.), r(0.)]);
    let gen = w.add(110, 0, 0, vec![r(1.), r(0.), r(0.), r(1.), r(0.), r(1.)]);
    w.add(120, 0, 0, vec![line.into(), gen.into(), r(0.), r(1.)]);
    let e = error_of(&w.finish());
    assert!(e.message.contains("cycle"), "{e}");
}

#[test]
fn mutated_files_never_panic() {
    // A small in-tree mutation harness (the fuzzing issue adds coverage-guided fuzzers): bytes
    // of real files replaced, deleted or duplicated must give a model or an error, never a panic.
    use proptest::prelude::*;
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
    let sphere = std::fs::read_to_string(testdata::cad("sphere-rational.igs")).unwrap();
    let cyl = analytic_cylinder();
    let mut runner = TestRunner::new_with_rng(
        Config { cases: 2000, ..Config::default() },
        TestRng::from_seed(RngAlgorithm::ChaCha, &[3; 32]),
    );
    let edits = prop::collection::vec(
        (0usize..100_000, 0u8..4, prop::sample::select(b"0123456789-+.,;HDE P\n".to_vec())),
        1..6,
    );
    let reached_faces = std::cell::Cell::new(0usize);
    runner
        .run(&(prop::bool::ANY, edits), |(which, edits)| {
            let mut bytes = if which { sphere.clone().into_bytes() } else { cyl.clone().into_bytes() };
            for (pos, op, ch) in edits {
                let at = pos % bytes.len().max(1);
                match op {
                    0 => {
                        bytes.remove(at);
                    }
                    1 => bytes.insert(at, ch),
                    2 => {
                        let end = (at + 80).min(bytes.len());
                        let piece: Vec<u8> = bytes[at..end].to_vec();
                        bytes.splice(at..at, piece);
                    }
                    _ if bytes[at] != b'\n' => bytes[at] = ch,
                    _ => {}
                }
            }
            let text = String::from_utf8_lossy(&bytes);
            if read(&text).is_ok() {
                reached_faces.set(reached_faces.get() + 1);
            }
            Ok(())
        })
        .unwrap();
    // The harness must reach the entity decoding and sewing, not only the record checks.
    assert!(
        reached_faces.get() > 100,
        "only {} of 2000 mutated files read through (143 when written)",
        reached_faces.get()
    );
}

/// Writes the IGES files of `tests/data` (inputs this project made with its own writer, kept in the
/// repository as seeds for the CLI tests and fuzzers): `SOURCEGRID_WRITE_FIXTURES=1 cargo test
/// -p sourcegrid-geometry --test iges write_fixtures`. Without the variable it checks that they
/// are still read with their known answers.
#[test]
fn write_fixtures() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let torus =
        write_model(&sewn(torus_faces(Point3::origin(), geometry::Vector3::new(0.0, 0.0, 1.0), 3.0, 1.0, 0).unwrap()));
    let cylinder = analytic_cylinder();
    let truncated: String = cylinder.lines().take(40).map(|l| format!("{l}\n")).collect();
    if std::env::var_os("SOURCEGRID_WRITE_FIXTURES").is_some() {
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("cylinder-analytic.igs"), &cylinder).unwrap();
        std::fs::write(dir.join("torus-nurbs.igs"), &torus).unwrap();
        std::fs::write(dir.join("truncated.igs"), &truncated).unwrap();
    }
    let m = read_file(&dir.join("cylinder-analytic.igs")).unwrap().model;
    assert!(rel(m.area(), 2.0 * PI * 2.0 * 3.0 + 2.0 * PI * 4.0) < 1e-9);
    let m = read_file(&dir.join("torus-nurbs.igs")).unwrap().model;
    assert!(rel(m.area(), 4.0 * PI * PI * 3.0) < 1e-9 && m.shells[0].closed);
    let e = read_file(&dir.join("truncated.igs")).unwrap_err();
    assert!(e.message.contains("truncated") && e.file.is_some(), "{e}");
}

/// A fuzz finding (crates/sourcegrid/src/fuzz.rs): the torus fixture with two parameter lines
/// swapped and a weight changed, whose face integrals once refined for minutes. Now bounded.
#[test]
fn fuzzed_torus_with_swapped_lines_is_read_in_bounded_time() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzz-torus-swapped-lines.igs");
    let t = std::time::Instant::now();
    let r = geometry::iges::read_file(&path);
    // Read or refused, it must not run on: minutes before the bisection budget.
    assert!(t.elapsed().as_secs_f64() < 120.0, "took {:?}", t.elapsed());
    if let Ok(imp) = r {
        assert!(imp.model.area().is_finite());
    }
}

/// Regressions from a review of hostile inputs (each of these once panicked, hung or gave wrong
/// geometry silently).
#[test]
fn reviewed_hostile_inputs() {
    let r = |x: f64| Value::Real(x);
    // A Hollerith count of 2⁶⁴ − 1 (overflowed the bound check).
    let mut w = IgesWriter::new("MM", 1e-6);
    w.add(144, 0, 0, vec![Value::Text("x".into())]);
    // Rewrite the record in place, keeping the fixed columns.
    let text: String = w
        .finish()
        .lines()
        .map(|l| {
            if l.contains("1Hx") {
                let data = l[..64].trim_end().replacen("1Hx", "18446744073709551615Hx", 1);
                assert!(data.len() <= 64);
                format!("{data:<64}{}\n", &l[64..])
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    let e = error_of(&text);
    assert!(e.message.contains("Hollerith"), "{e}");
    // Finite entries whose products overflow: a 1e300 transformation of a trimming curve.
    let mut w = IgesWriter::new("MM", 1e-6);
    let plane = w.add(108, 0, 0, vec![r(0.), r(0.), r(1.), r(0.), 0.into(), r(0.), r(0.), r(0.), r(0.)]);
    let big = w.add(
        124,
        0,
        0,
        vec![r(1e300), r(0.), r(0.), r(0.), r(0.), r(1e300), r(0.), r(0.), r(0.), r(0.), r(1.), r(0.)],
    );
    let c = w.add(100, 0, big, vec![r(0.), r(0.), r(0.), r(1e10), r(0.), r(1e10), r(0.)]);
    let on = w.add(142, 0, 0, vec![0.into(), plane.into(), 0.into(), c.into(), 2.into()]);
    w.add(144, 0, 0, vec![plane.into(), 1.into(), 0.into(), on.into()]);
    let e = error_of(&w.finish());
    assert!(e.message.contains("overflow"), "{e}");
    // Composites that each use the previous one twice: 2⁴⁰ segments from a 6 kB file.
    let mut w = IgesWriter::new("MM", 1e-6);
    let plane = w.add(108, 0, 0, vec![r(0.), r(0.), r(1.), r(0.), 0.into(), r(0.), r(0.), r(0.), r(0.)]);
    let mut prev = w.add(110, 0, 0, vec![r(0.), r(0.), r(0.), r(1.), r(0.), r(0.)]);
    for _ in 0..40 {
        prev = w.add(102, 0, 0, vec![2.into(), prev.into(), prev.into()]);
    }
    let on = w.add(142, 0, 0, vec![0.into(), plane.into(), 0.into(), prev.into(), 2.into()]);
    w.add(144, 0, 0, vec![plane.into(), 1.into(), 0.into(), on.into()]);
    let t = std::time::Instant::now();
    let e = error_of(&w.finish());
    assert!(e.message.contains("segments"), "{e}");
    assert!(t.elapsed().as_secs_f64() < 20.0, "took {:?}", t.elapsed());
    // A plane z = 0 trimmed by a circle at z = 0.5: projected onto the plane, and said so.
    let mut w = IgesWriter::new("MM", 1e-6);
    let plane = w.add(108, 0, 0, vec![r(0.), r(0.), r(1.), r(0.), 0.into(), r(0.), r(0.), r(0.), r(0.)]);
    let c = w.add(100, 0, 0, vec![r(0.5), r(0.), r(0.), r(1.), r(0.), r(1.), r(0.)]);
    let on = w.add(142, 0, 0, vec![0.into(), plane.into(), 0.into(), c.into(), 2.into()]);
    w.add(144, 0, 0, vec![plane.into(), 1.into(), 0.into(), on.into()]);
    let m = read(&w.finish()).unwrap().model;
    let z = m.faces[0].surface.point(0.5, 0.5).z;
    assert!(z.abs() < 1e-12, "the face must stay on its plane z = 0, found z = {z}");
    assert!(m.notes.iter().any(|n| n.contains("off its plane")), "{:?}", m.notes);
    assert!(rel(m.area(), PI) < 1e-9);
}

/// A cylinder side (120, radius 2, height 3) with a hole bounded by a 100-segment polyline
/// (126, degree 1) centred at angle `theta`.
fn cylinder_with_hole(theta: f64) -> f64 {
    let r = |x: f64| Value::Real(x);
    let mut w = IgesWriter::new("M", 1e-7);
    let axis = w.add(110, 0, 0, vec![r(0.), r(0.), r(0.), r(0.), r(0.), r(1.)]);
    let gen = w.add(110, 0, 0, vec![r(2.), r(0.), r(0.), r(2.), r(0.), r(3.)]);
    let side = w.add(120, 0, 0, vec![axis.into(), gen.into(), r(0.), r(2.0 * PI)]);
    let n = 100usize;
    let pts: Vec<[f64; 3]> = (0..=n)
        .map(|i| {
            let s = 2.0 * PI * i as f64 / n as f64;
            let th = theta + 0.25 * s.cos();
            [2.0 * th.cos(), 2.0 * th.sin(), 1.5 + 0.5 * s.sin()]
        })
        .collect();
    let mut g: Vec<Value> = vec![(n as i64).into(), 1.into(), 0.into(), 0.into(), 0.into(), 0.into()];
    g.push(r(0.0));
    g.extend((0..=n).map(|i| r(i as f64 / n as f64)));
    g.push(r(1.0));
    g.extend((0..=n).map(|_| r(1.0)));
    for p in &pts {
        g.extend(p.map(r));
    }
    g.extend([0., 1., 0., 0., 0.].map(r));
    let hole = w.add(126, 0, 0, g);
    let on = w.add(142, 0, 0, vec![0.into(), side.into(), 0.into(), hole.into(), 2.into()]);
    w.add(144, 0, 0, vec![side.into(), 0.into(), 1.into(), 0.into(), on.into()]);
    let m = read(&w.finish()).unwrap().model;
    m.faces[0].area
}

#[test]
fn a_hole_across_the_seam_of_a_periodic_surface() {
    // The same hole centred away from the seam and across it must remove the same area.
    let away = cylinder_with_hole(PI);
    let across = cylinder_with_hole(0.0);
    // (4·10⁻¹³ measured; 10⁻⁸ while the refinement shared its tolerance piece by piece.)
    assert!(rel(across, away) < 1e-11, "{across} vs {away}");
    // A circle of radius 0.5 (= 2 × 0.25 rad of arc, and 0.5 in z) on the unrolled side: the
    // polygon of 100 sides removes its area to ~7e-4 (2π²/3n²).
    let full = 2.0 * PI * 2.0 * 3.0;
    assert!(((full - away) - PI * 0.5 * 0.5).abs() < 1e-3 * PI * 0.25, "{away}");
}

/// A file whose 142s give parameter-space curves on their faces and model-space curves 1 % of
/// the radius off them (an exporter that recomputed one from the other): with PREF = 1 the
/// parameter-space curves are taken (the sphere's area 4πr², the shell closed, a note naming the
/// disagreement and PREF); with PREF = 0 the model-space curves are projected instead, as the
/// file does not rank them, and the note says so.
#[test]
fn the_preferred_trimming_representation_is_taken_where_the_two_disagree() {
    use geometry::iges::{write_model_with, WriteOptions};
    let r = 0.5;
    let m = sewn(sphere_faces(Point3::new(1., 2., 3.), r, 0).unwrap());
    let offset = [0.01 * r, -0.007 * r, 0.004 * r];
    let preferred =
        read(&write_model_with(&m, &WriteOptions { pref: 1, model_offset: offset, ..WriteOptions::default() }))
            .unwrap()
            .model;
    assert!(preferred.shells.iter().all(|s| s.closed && s.oriented), "{:?}", preferred.open_edges());
    let area: f64 = areas(&preferred).iter().sum();
    assert!(rel(area, 4.0 * PI * r * r) < 1e-9, "area {area}");
    assert!(preferred.notes.iter().any(|n| n.contains("PREF = 1") && n.contains("taken")), "{:?}", preferred.notes);
    let unranked =
        read(&write_model_with(&m, &WriteOptions { pref: 0, model_offset: offset, ..WriteOptions::default() }))
            .unwrap()
            .model;
    assert!(unranked.notes.iter().any(|n| n.contains("recomputed by projection")), "{:?}", unranked.notes);
    assert!(!unranked.notes.iter().any(|n| n.contains("PREF = 1")));
    // A PREF outside 0–3 is refused naming it.
    let bad = write_model_with(&m, &WriteOptions { pref: 7, ..WriteOptions::default() });
    let e = read(&bad).unwrap_err().to_string();
    assert!(e.contains("PREF is 7"), "{e}");
}

/// A planar face bounded by the polygon `pts` (straight edges), for boxes built by hand.
fn polygon_face(pts: &[[f64; 3]]) -> geometry::brep::RawFace {
    use geometry::brep::{planar_face, plane_axes};
    use geometry::nurbs::Curve;
    let p: Vec<Point3> = pts.iter().map(|a| Point3::new(a[0], a[1], a[2])).collect();
    let (e1, e2) = plane_axes(&(p[1] - p[0]).cross(&(p[2] - p[0])).normalize());
    let curves = (0..p.len()).map(|i| Curve::line(p[i], p[(i + 1) % p.len()])).collect();
    planar_face(p[0], e1, e2, vec![curves], 0, "plane", "polygon".into()).unwrap()
}

/// A unit box whose top back edge (y = 1, z = 1) an exporter split 0.01 from its corner: the
/// pieces are two model edges, 13 in all; the faces on both sides are 1 × 1.
fn split_edge_box() -> Model {
    let face = polygon_face;
    let split = [0.99, 1.0, 1.0];
    sewn(vec![
        face(&[[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.]]),
        face(&[[0., 0., 1.], [1., 0., 1.], [1., 1., 1.], split, [0., 1., 1.]]),
        face(&[[0., 0., 0.], [1., 0., 0.], [1., 0., 1.], [0., 0., 1.]]),
        face(&[[0., 1., 0.], [1., 1., 0.], [1., 1., 1.], split, [0., 1., 1.]]),
        face(&[[0., 0., 0.], [0., 1., 0.], [0., 1., 1.], [0., 0., 1.]]),
        face(&[[1., 0., 0.], [1., 1., 0.], [1., 1., 1.], [1., 0., 1.]]),
    ])
}

/// Two spheres of radius 0.5 whose closest points are 1e-3 apart, along a direction off their
/// parameter lines.
fn two_spheres_a_thousandth_apart() -> Model {
    let d = geometry::Vector3::new(1.0, 0.37, 0.21).normalize();
    let mut faces = sphere_faces(Point3::origin(), 0.5, 0).unwrap();
    faces.extend(sphere_faces(Point3::origin() + d * 1.001, 0.5, 0).unwrap());
    sewn(faces)
}

/// A closed cylinder (radius 0.5, length 3) whose caps' circles are not its side's rims: each
/// is 7e-5 of the radius larger and starts 3e-5 rad further round, as when an exporter writes
/// each face's own curve (the hemisphere–cylinder's far-field rim differs so). Sewn at 1e-12,
/// written as six edges that only a sewing tolerance above the file's own matches.
fn cylinder_with_own_rims() -> Model {
    use geometry::brep::{planar_face, plane_axes};
    use geometry::nurbs::Curve;
    let (a, b, r) = (Point3::origin(), Point3::new(0.0, 0.0, 3.0), 0.5);
    let mut faces = geometry::primitives::cylinder_faces(a, b, r, 0).unwrap();
    let (e1, e2) = plane_axes(&(b - a).normalize());
    let r2 = r * (1.0 + 7e-5);
    for (k, end) in [(1, a), (2, b)] {
        let circle = Curve::arc(end, e1, e2, r2, 3e-5, 3e-5 + 2.0 * PI).unwrap();
        faces[k] = planar_face(end, e1, e2, vec![vec![circle]], 0, "plane", "own rim".into()).unwrap();
    }
    let tags = vec![Tag::new("body", 0)];
    sew(faces, tags, Tolerances { sew: 1e-12, pcurve: 1e-12, model_size: 3.2 }, "model", Vec::new())
}

/// A unit box whose top is one degree-12 × 12 Bézier patch of the plane z = 1, parameterised
/// unevenly in u (x(u) from control abscissae −0.5 + i/6 + 0.05 sin i) and trimmed to the unit
/// square by one 144 whose loop runs along the domain's edges v = 0 and v = 1: a high-degree
/// patch whose trim touches the domain edge.
fn box_with_a_degree_12_top() -> Model {
    use geometry::brep::{RawCoedge, RawFace, RawLoop};
    use geometry::nurbs::{Curve, Surface};
    let xs: Vec<f64> = (0..13).map(|i| -0.5 + i as f64 / 6.0 + 0.05 * (i as f64).sin()).collect();
    let mut points = Vec::new();
    for j in 0..13 {
        points.extend(xs.iter().map(|&x| Point3::new(x, j as f64 / 12.0, 1.0)));
    }
    let knots = [vec![0.0; 13], vec![1.0; 13]].concat();
    let top = Surface::from_raw((12, 12), (knots.clone(), knots), (13, 13), &[1.0; 169], &points).unwrap();
    // u where x(u) = x₀ (x is increasing in u).
    let u_at = |x0: f64| {
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if top.point(mid, 0.5).x < x0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    };
    let (u0, u1) = (u_at(0.0), u_at(1.0));
    let uv = [(u0, 0.0), (u1, 0.0), (u1, 1.0), (u0, 1.0)];
    let xyz = [[0., 0., 1.], [1., 0., 1.], [1., 1., 1.], [0., 1., 1.]].map(|a| Point3::new(a[0], a[1], a[2]));
    let coedges = (0..4)
        .map(|k| RawCoedge {
            pcurve: Curve::line(
                Point3::new(uv[k].0, uv[k].1, 0.0),
                Point3::new(uv[(k + 1) % 4].0, uv[(k + 1) % 4].1, 0.0),
            ),
            curve: Some(Curve::line(xyz[k], xyz[(k + 1) % 4])),
            edge: None,
        })
        .collect();
    let top = RawFace {
        surface: top,
        loops: vec![RawLoop { coedges }],
        tag: 0,
        kind: "nurbs".into(),
        origin: "degree-12 top".into(),
    };
    let face = polygon_face;
    sewn(vec![
        face(&[[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.]]),
        top,
        face(&[[0., 0., 0.], [1., 0., 0.], [1., 0., 1.], [0., 0., 1.]]),
        face(&[[0., 1., 0.], [1., 1., 0.], [1., 1., 1.], [0., 1., 1.]]),
        face(&[[0., 0., 0.], [0., 1., 0.], [0., 1., 1.], [0., 0., 1.]]),
        face(&[[1., 0., 0.], [1., 1., 0.], [1., 1., 1.], [1., 0., 1.]]),
    ])
}

/// A closed wing (NACA 0012 thickened by 5e-4 x on each side, so its trailing edge is a flat
/// base 1e-3 of the chord high): root chord 1 at y = 0, tip chord 0.6 at y = 2, leading edge
/// swept 25°. Upper and lower surfaces are ruled between the root and tip sections, the base is
/// the planar trapezoid between their trailing edges, and flat caps close root and tip: nine
/// edges, the base's two long ones 1e-3 apart.
fn wing_with_a_blunt_base() -> Model {
    use geometry::brep::{planar_face, RawFace};
    use geometry::nurbs::{Curve, Surface};
    let naca = Naca4::parse("0012").unwrap();
    let (span, tip_chord, sweep) = (2.0, 0.6, 25f64.to_radians());
    let tip_le = Point3::new(span * sweep.tan(), span, 0.0);
    let section = |s: f64, le: Point3, chord: f64| {
        let pts: Vec<Point3> = (0..=48)
            .map(|i| {
                let x = 0.5 * (1.0 - (PI * i as f64 / 48.0).cos());
                le + geometry::Vector3::new(x, 0.0, s * (naca.thickness(x) + BLUNT_BASE / 2.0 * x)) * chord
            })
            .collect();
        Curve::interpolate(&pts).unwrap()
    };
    let mut faces = Vec::new();
    let mut caps = [Vec::new(), Vec::new()];
    for s in [1.0, -1.0] {
        let (root, tip) = (section(s, Point3::origin(), 1.0), section(s, tip_le, tip_chord));
        // Both sections are chord-length interpolations of similar point sets: the same knots.
        let knots = root.nurbs().knots().as_slice().to_vec();
        let points: Vec<Point3> = [&root, &tip]
            .iter()
            .flat_map(|c| c.nurbs().control_points().iter().map(|p| Point3::new(p.x, p.y, p.z)))
            .collect();
        let n = points.len() / 2;
        let surface =
            Surface::from_raw((root.degree(), 1), (knots, vec![0., 0., 1., 1.]), (n, 2), &vec![1.0; 2 * n], &points);
        let name = if s > 0.0 { "upper" } else { "lower" };
        faces.push(RawFace::untrimmed(surface.unwrap(), 0, "nurbs", format!("blunt wing {name}")));
        caps[0].push(root);
        caps[1].push(tip);
    }
    let te = |le: Point3, chord: f64, s: f64| le + geometry::Vector3::new(chord, 0.0, s * BLUNT_BASE / 2.0 * chord);
    let (ru, rl, tu, tl) = (
        te(Point3::origin(), 1.0, 1.0),
        te(Point3::origin(), 1.0, -1.0),
        te(tip_le, tip_chord, 1.0),
        te(tip_le, tip_chord, -1.0),
    );
    let along = geometry::Vector3::new(tu.x - ru.x, tu.y - ru.y, 0.0).normalize();
    let base = vec![Curve::line(ru, tu), Curve::line(tu, tl), Curve::line(tl, rl), Curve::line(rl, ru)];
    faces.push(
        planar_face(ru, along, geometry::Vector3::z(), vec![base], 0, "plane", "blunt wing base".into()).unwrap(),
    );
    for (cap, (le, (u, l))) in caps.into_iter().zip([(Point3::origin(), (ru, rl)), (tip_le, (tu, tl))]) {
        let lp = vec![cap[0].clone(), Curve::line(u, l), cap[1].reversed()];
        faces.push(
            planar_face(
                le,
                geometry::Vector3::x(),
                geometry::Vector3::z(),
                vec![lp],
                0,
                "plane",
                "blunt wing cap".into(),
            )
            .unwrap(),
        );
    }
    sewn(faces)
}

/// The blunt wing's area from its sections' equations, independently of the NURBS the file
/// holds: the base is a trapezoid, each cap is the section's area times its chord squared, and
/// each ruled side P(x, v) = (1 − v)·r(x) + v·(T + k·r(x)) (k the taper, T the tip's leading
/// edge) has |P_x × P_v| = ((1 − v) + v·k)·|r'(x) × (T + (k − 1)·r(x))|, whose v integral is
/// (1 + k)/2; the x integral is a 20 000-segment sum along the section. Checks, too, that the
/// model's three planes (the base and the caps, bilinear patches in the file) have their areas.
fn blunt_wing_area(m: &Model) -> f64 {
    let naca = Naca4::parse("0012").unwrap();
    let (k, t) = (0.6, geometry::Vector3::new(2.0 * 25f64.to_radians().tan(), 2.0, 0.0));
    let z = |x: f64| naca.thickness(x) + BLUNT_BASE / 2.0 * x;
    let n = 20_000;
    let x = |i: usize| 0.5 * (1.0 - (PI * i as f64 / n as f64).cos());
    let (mut section, mut side) = (0.0, 0.0);
    for i in 0..n {
        let (a, b) = (x(i), x(i + 1));
        let (ra, rb) = (geometry::Vector3::new(a, 0.0, z(a)), geometry::Vector3::new(b, 0.0, z(b)));
        section += 2.0 * 0.5 * (z(a) + z(b)) * (b - a);
        side += (rb - ra).cross(&(t + (k - 1.0) * 0.5 * (ra + rb))).norm() * (1.0 + k) / 2.0;
    }
    let te = |chord: f64, tip: f64| geometry::Vector3::new(tip * t.x + chord, tip * t.y, 0.0);
    let base = 0.5 * BLUNT_BASE * (1.0 + k) * (te(k, 1.0) - te(1.0, 0.0)).norm();
    let mut planes: Vec<f64> = m.faces.iter().filter(|f| f.surface.degree() == (1, 1)).map(|f| f.area).collect();
    planes.sort_by(f64::total_cmp);
    assert_eq!(planes.len(), 3, "{planes:?}");
    assert!(rel(planes[0], base) < 1e-9, "base {planes:?} against {base}");
    assert!(
        rel(planes[1], section * k * k) < 1e-5 && rel(planes[2], section) < 1e-5,
        "caps {planes:?} against {section}"
    );
    2.0 * side + base + section * (1.0 + k * k)
}

/// The blunt wing's base height, as a fraction of the chord.
const BLUNT_BASE: f64 = 1e-3;

/// The same box with PREF = 1: the file prefers its parameter-space curves, which close on each
/// face but do not meet the neighbouring faces' — the model would be open by 1e-2 along every
/// edge. The reader takes the model-space curves instead (they agree with the neighbours), says
/// so, and the box is closed with area 6.
#[test]
fn preferred_parameter_curves_that_leave_the_model_open_give_way_to_the_model_curves() {
    use geometry::iges::{write_model_with, WriteOptions};
    let m = sewn(geometry::primitives::box_faces(Point3::origin(), Point3::new(1., 1., 1.), 0).unwrap());
    let text = write_model_with(&m, &WriteOptions { pref: 1, pcurve_offset: [1e-2, -7e-3], ..WriteOptions::default() });
    let taken = read_with(&text, geometry::iges::ReadOptions { reproject_trims: false, sew_tolerance: None }).unwrap();
    let m = taken.model;
    assert!(m.shells.iter().all(|s| s.closed && s.oriented), "{:?}", m.notes);
    assert!(rel(m.area(), 6.0) < 1e-9, "area {}", m.area());
    assert!(m.notes.iter().any(|n| n.contains("every trim taken from its model-space curve")), "{:?}", m.notes);
}

/// A unit box written with every parameter-space trimming curve 1e-2 off in (u, v) and PREF = 0
/// (an exporter that recomputed them badly and ranks neither): the model-space curves are
/// right, and the reader must take them.
fn box_with_pcurves_off() -> String {
    use geometry::iges::{write_model_with, WriteOptions};
    let m = sewn(geometry::primitives::box_faces(Point3::origin(), Point3::new(1., 1., 1.), 0).unwrap());
    write_model_with(&m, &WriteOptions { pref: 0, pcurve_offset: [1e-2, -7e-3], ..WriteOptions::default() })
}

/// The corpus's generated hard cases (`cad/README.md`): written by this test when
/// `SOURCEGRID_WRITE_FIXTURES` is set, and otherwise checked to be what it writes, with their
/// topology and areas by hand.
#[test]
fn the_generated_corpus_files_are_what_their_builders_write() {
    let files = [
        ("split-edge-box.igs", split_edge_box()),
        ("two-spheres-gap.igs", two_spheres_a_thousandth_apart()),
        ("cylinder-own-rims.igs", cylinder_with_own_rims()),
        ("degree-12-top-box.igs", box_with_a_degree_12_top()),
        ("blunt-base-wing.igs", wing_with_a_blunt_base()),
    ];
    let texts = files.into_iter().map(|(name, m)| (name, write_model(&m)));
    for (name, text) in texts.chain([("box-pcurves-off.igs", box_with_pcurves_off())]) {
        let path = testdata::root().join("cad").join(name);
        if std::env::var_os("SOURCEGRID_WRITE_FIXTURES").is_some() {
            std::fs::write(&path, &text).unwrap();
        }
        assert_eq!(std::fs::read_to_string(&path).unwrap(), text, "{name} is not what its builder writes");
        let m = read_file(&path).unwrap().model;
        let (edges, area, off) = match name {
            "split-edge-box.igs" => (13, 6.0, 1e-9),
            "two-spheres-gap.igs" => (m.edges.len(), 2.0 * PI, 1e-9),
            "degree-12-top-box.igs" | "box-pcurves-off.igs" => (12, 6.0, 1e-9),
            "blunt-base-wing.igs" => (9, blunt_wing_area(&m), 1e-5),
            // Read at the file's own tolerance the rims stay apart: four open edges 3.5e-5
            // from their twins (the pipeline's tolerance search joins them, docs/geometry.md).
            // The caps are 1.4e-4 larger than πr² each.
            _ => (5, 2.0 * PI * 0.5 * 3.0 + 2.0 * PI * 0.25, 1e-4),
        };
        let closed = m.shells.iter().all(|s| s.closed && s.oriented);
        assert_eq!(closed, !name.starts_with("cylinder"), "{name}: {:?}", m.notes);
        assert_eq!(m.edges.len(), edges, "{name}: {:?}", m.notes);
        if name == "box-pcurves-off.igs" {
            assert!(m.notes.iter().any(|n| n.contains("recomputed by projection")), "{:?}", m.notes);
        }
        assert!(rel(m.area(), area) < off, "{name}: area {}", m.area());
    }
}
