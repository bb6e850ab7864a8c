//! Half models closed by `[geometry] symmetry`: an open half wing, written here as IGES, meshed
//! with its plane and an automatic far field; the wing–body example's faces alone (open on its
//! centre plane); the ONERA M6 wing's faces alone beside the whole file; and the refusals.

mod common;

use std::f64::consts::PI;
use std::path::Path;

use common::{bin, read_back, root};
use geometry::brep::{sew, RawFace};
use geometry::primitives::{wing_faces, Naca4, WingSpec};
use geometry::tolerance::Tolerances;
use serde_json::Value;

/// A NACA 0012 half wing of chord 1 and span 2 from y = 0, with or without its root cap, sewn.
fn half_wing(closed: bool) -> geometry::Model {
    let spec = WingSpec {
        section: Naca4::parse("0012").unwrap(),
        root_chord: 1.0,
        tip_chord: 0.6,
        span: 2.0,
        sweep_deg: 20.0,
        origin: [0.0; 3],
    };
    let mut faces = wing_faces(&spec, 0).unwrap();
    if !closed {
        faces.retain(|f| f.origin != "primitive wing root cap");
    }
    let tol = Tolerances::for_model(RawFace::extent(&faces).diagonal(), None);
    sew(faces, vec![geometry::Tag::new("wing", 4000)], tol, "M", Vec::new())
}

/// Write the open half wing as IGES into `dir`; the area of the root section it leaves open.
fn open_half_wing(dir: &Path) -> f64 {
    let open = half_wing(false);
    assert_eq!(open.open_edges().len(), 2, "the root is open");
    std::fs::write(dir.join("half-wing.igs"), geometry::iges::write_model(&open)).unwrap();
    let closed = half_wing(true);
    closed.faces.iter().find(|f| f.origin == "primitive wing root cap").unwrap().area
}

const SIZING: &str = "[sizing]\ngrowth = 0.3\nmin_spacing = 0.004\nmax_spacing = 20.0\n\
    [[source]]\nkind = \"surface\"\nfaces = \"wing\"\ncurvature_angle = 25.0\n";

/// Mesh `text` as `dir/<name>.toml`: the run succeeds, the report says valid, and the UGRID file
/// reads back valid (`read_back`). The case's path.
fn meshed(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let (out, case) = run(dir, &format!("{name}.toml"), text);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["valid"], true, "{}", report["defects"]);
    read_back(&dir.join(format!("{name}.ugrid")), &report);
    case
}

fn run(dir: &Path, case: &str, text: &str) -> (std::process::Output, std::path::PathBuf) {
    let path = dir.join(case);
    std::fs::write(&path, text).unwrap();
    (bin().arg("mesh").arg(&path).arg("-o").arg(dir).output().unwrap(), path)
}

fn inspect(case: &Path) -> Value {
    let out = bin().arg("inspect").arg(case).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

fn faces_tagged<'a>(model: &'a Value, tag: &str) -> Vec<&'a Value> {
    model["faces"].as_array().unwrap().iter().filter(|f| f["tag"] == tag).collect()
}

#[test]
fn an_open_half_wing_closes_on_its_symmetry_plane() {
    let dir = testdata::Scratch::new("symmetry-half-wing");
    let root_area = open_half_wing(&dir);
    let text = format!(
        "[geometry]\nfile = \"half-wing.igs\"\nsymmetry = \"y=0\"\nfarfield = {{ kind = \"sphere\", size = 30 }}\n\
         [[geometry.tag]]\nfaces = [1, 2, 3]\nname = \"wing\"\nbc = 4000\n{SIZING}\
         [output]\nformats = [\"ugrid\"]\n"
    );
    let case = meshed(&dir, "half-wing", &text);
    // The domain: one closed shell; the plane's face a disk of the sphere's radius (30 times the
    // wing's largest extent, its control net's 2 along y) with the root section cut out.
    let model = inspect(&case);
    assert_eq!(model["shells"].as_array().unwrap().len(), 1, "{}", model["shells"]);
    assert_eq!(model["shells"][0]["closed"], true);
    let sym = faces_tagged(&model, "symmetry");
    assert_eq!(sym.len(), 1);
    assert_eq!((sym[0]["bc"].as_i64(), sym[0]["loops"].as_u64()), (Some(6662), Some(2)));
    let box_ = half_wing(false).bbox();
    let r = 30.0 * (0..3).map(|k| box_.max[k] - box_.min[k]).fold(0.0, f64::max);
    let want = PI * r * r - root_area;
    let got = sym[0]["area"].as_f64().unwrap();
    assert!((got - want).abs() < 1e-6 * root_area, "symmetry face {got} vs πR² − root {want}");
    // The far field is the half sphere on the wing's side (y ≥ 0).
    let far = faces_tagged(&model, "farfield");
    assert_eq!(far.len(), 1);
    assert!(far[0]["bbox"]["min"][1].as_f64().unwrap() > -1e-9, "{}", far[0]["bbox"]);
    assert!((far[0]["area"].as_f64().unwrap() - 2.0 * PI * r * r).abs() < 1e-9 * r * r);
}

#[test]
fn the_wing_body_faces_alone_close_on_their_centre_plane() {
    // examples/wing-body.igs: fuselage 1–5 (open on y = 0 once its symmetry face 9 is left out),
    // wing 6–8; its own far field 10–14 is replaced by a box round the half body.
    let dir = testdata::Scratch::new("symmetry-wing-body");
    let file = root().join("examples/wing-body.igs");
    let text = format!(
        "[geometry]\nfile = {{ path = {file:?}, faces = [1, 2, 3, 4, 5, 6, 7, 8] }}\nsymmetry = \"y=0\"\n\
         farfield = {{ kind = \"box\", size = 3, tags = {{ xmin = \"inlet\", xmax = \"outlet\" }} }}\n\
         [[geometry.tag]]\nfaces = [1, 2, 3, 4, 5, 6, 7, 8]\nname = \"wing\"\nbc = 4000\n{SIZING}\
         [output]\nformats = [\"ugrid\", \"msh2\"]\n"
    );
    let case = meshed(&dir, "wing-body", &text);
    let model = inspect(&case);
    assert_eq!(model["shells"].as_array().unwrap().len(), 1);
    assert_eq!(model["shells"][0]["closed"], true);
    // Five box sides (the sixth is the plane), named: inlet, outlet and the defaults.
    let names: Vec<&str> = model["faces"].as_array().unwrap().iter().map(|f| f["tag"].as_str().unwrap()).collect();
    for t in ["inlet", "outlet", "farfield_ymax", "farfield_zmin", "farfield_zmax", "symmetry"] {
        assert_eq!(names.iter().filter(|n| **n == t).count(), 1, "{t}: {names:?}");
    }
    assert!(!names.contains(&"farfield_ymin"), "{names:?}");
    // The symmetry face has the fuselage's centre-line loop as its hole.
    assert_eq!(faces_tagged(&model, "symmetry")[0]["loops"], 2);
}

#[test]
fn an_open_model_off_the_plane_or_across_it_is_refused() {
    let dir = testdata::Scratch::new("symmetry-refused");
    open_half_wing(&dir);
    let case = |plane: &str| {
        format!(
            "[geometry]\nfile = \"half-wing.igs\"\nsymmetry = \"{plane}\"\nfarfield = {{ kind = \"sphere\", size = 30 }}\n{}",
            SIZING.replace("faces = \"wing\"", "faces = [1, 2, 3]")
        )
    };
    for (plane, words) in [
        ("y=0.5", &["geometry.file", "crosses the symmetry plane y = 0.5"][..]),
        ("x=-1", &["geometry.file", "open off the symmetry plane x = -1", "an edge of face 1 of half-wing.igs"][..]),
        ("w=0", &["geometry.symmetry", "is not a plane"][..]),
    ] {
        let (out, _) = run(&dir, "refused.toml", &case(plane));
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{plane}: {err}");
        for w in words {
            assert!(err.contains(w), "{plane}: `{w}` not in {err}");
        }
    }
    // Without `symmetry`: refused at once, the open root edges named, and the plane suggested.
    let start = std::time::Instant::now();
    let (out, _) = run(&dir, "open.toml", &case("y=0").replace("symmetry = \"y=0\"\n", ""));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(start.elapsed().as_secs_f64() < 10.0);
    for w in ["not closed", "2 open edge(s)", "edge ", "of face 1", "symmetry = \"y=0\""] {
        assert!(err.contains(w), "`{w}` not in {err}");
    }
    // No far field to cut.
    let (out, _) = run(&dir, "refused.toml", "[geometry]\nfile = \"half-wing.igs\"\nsymmetry = \"y=0\"\n");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("there is none"));
}

/// Wing triangles of a surface-only run of `case` (its faces `wing`, as the report lists them).
fn wing_triangles(dir: &Path, name: &str, text: &str, wing: std::ops::Range<usize>) -> u64 {
    let out_dir = dir.join(name);
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    let out = bin().arg("mesh").arg(&path).arg("-o").arg(&out_dir).arg("--surface-only").output().unwrap();
    assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
    let report: Value = serde_json::from_str(&std::fs::read_to_string(out_dir.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["valid"], true, "{name}");
    report["faces"].as_array().unwrap()[wing].iter().map(|f| f["triangles"].as_u64().unwrap()).sum()
}

#[test]
fn the_m6_wing_alone_on_its_plane_meshes_as_the_whole_file() {
    // The shared ONERA M6 STEP file: far field 1, symmetry 2, wing 3–12. Its wing faces alone,
    // closed by the plane and an automatic far field, against the file's own domain.
    let dir = testdata::Scratch::new("symmetry-m6");
    let file = testdata::cad("onera-m6-sharp-te.stp");
    let sizing = |wing: &str, base: &str| {
        format!(
            "[sizing]\ngrowth = 0.5\nmin_spacing = 0.002\nmax_spacing = 40.0\n\
             [[source]]\nkind = \"surface\"\nfaces = {wing}\ncurvature_angle = 40.0\n\
             [[source]]\nkind = \"surface\"\nfaces = {base}\ncells_across = 1\n"
        )
    };
    let whole = format!("[geometry]\nfile = {file:?}\n{}", sizing("[3, 4, 5, 6, 7, 8, 9, 10, 11, 12]", "[5, 6]"));
    let half = format!(
        "[geometry]\nfile = {{ path = {file:?}, faces = [3, 4, 5, 6, 7, 8, 9, 10, 11, 12] }}\nsymmetry = \"y=0\"\n\
         farfield = {{ kind = \"sphere\", size = 60 }}\n{}",
        sizing("[1, 2, 3, 4, 5, 6, 7, 8, 9, 10]", "[3, 4]")
    );
    let a = wing_triangles(&dir, "whole", &whole, 2..12);
    let b = wing_triangles(&dir, "half", &half, 0..10);
    let change = (b as f64 - a as f64).abs() / a as f64;
    assert!(change < 0.01, "wing triangles: {b} alone vs {a} in the whole file ({:.2} %)", 100.0 * change);
    let model = inspect(&dir.join("half.toml"));
    assert_eq!(model["faces"].as_array().unwrap().len(), 12, "ten wing faces, the far field, the plane");
    assert_eq!(faces_tagged(&model, "symmetry")[0]["loops"], 2, "the root cut out of the plane");
}

#[test]
fn several_files_are_one_domain_numbered_in_order() {
    let dir = testdata::Scratch::new("symmetry-files");
    let (sphere, m6) = (testdata::cad("sphere-rational.igs"), testdata::cad("onera-m6-sharp-te.igs"));
    let text = format!("[geometry]\nfile = [{sphere:?}, {{ path = {m6:?}, faces = [4, 3] }}]\n");
    let case = dir.join("files.toml");
    std::fs::write(&case, text).unwrap();
    let model = inspect(&case);
    let faces = model["faces"].as_array().unwrap();
    assert_eq!(faces.len(), 3);
    // Each file's default tags take its name: face 1 of each file stays its own patch.
    let tags: Vec<&str> = faces.iter().map(|f| f["tag"].as_str().unwrap()).collect();
    assert_eq!(tags, ["sphere-rational_face1", "onera-m6-sharp-te_face3", "onera-m6-sharp-te_face4"]);
    assert!((faces[0]["area"].as_f64().unwrap() - 4.0 * PI).abs() < 1e-9, "the unit sphere first");
    // The kept faces in the file's order (3 then 4, whatever the list's), with their areas.
    let whole = inspect(&m6);
    for (k, id) in [(1, 2), (2, 3)] {
        assert!((faces[k]["area"].as_f64().unwrap() - whole["faces"][id]["area"].as_f64().unwrap()).abs() < 1e-9);
    }
    // A face id past the file's is refused, naming the entry.
    std::fs::write(&case, format!("[geometry]\nfile = [{sphere:?}, {{ path = {m6:?}, faces = [3, 40] }}]\n")).unwrap();
    let out = bin().arg("inspect").arg(&case).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("geometry.file[2].faces[2]") && err.contains("face 40 does not exist"), "{err}");
}

#[test]
fn a_closed_half_body_leaves_its_face_on_the_plane_out() {
    let dir = testdata::Scratch::new("symmetry-closed");
    std::fs::write(dir.join("closed.igs"), geometry::iges::write_model(&half_wing(true))).unwrap();
    let root_area = open_half_wing(&dir);
    let far = "farfield = { kind = \"sphere\", center = [0.5, 0, 0], radius = 20 }";
    for (name, geometry) in [
        ("closed", format!("file = \"closed.igs\"\n{far}")),
        (
            "primitive",
            format!("{far}\n[[geometry.primitive]]\nkind = \"wing\"\nnaca = \"0012\"\nroot_chord = 1.0\ntip_chord = 0.6\nspan = 2.0\nsweep_deg = 20.0"),
        ),
    ] {
        let case = dir.join(format!("{name}.toml"));
        std::fs::write(&case, format!("[geometry]\nsymmetry = \"y=0\"\n{geometry}\n")).unwrap();
        let model = inspect(&case);
        assert_eq!(model["shells"].as_array().unwrap().len(), 1, "{name}: {}", model["shells"]);
        assert_eq!(model["shells"][0]["closed"], true, "{name}");
        assert_eq!(model["faces"].as_array().unwrap().len(), 5, "{name}: upper, lower, tip, far field, plane");
        let sym = faces_tagged(&model, "symmetry");
        let want = PI * 400.0 - root_area;
        assert!((sym[0]["area"].as_f64().unwrap() - want).abs() < 1e-6 * root_area, "{name}: {}", sym[0]["area"]);
        let notes = model["notes"].to_string();
        assert!(notes.contains("on the symmetry plane y = 0: left out"), "{name}: {notes}");
    }
}

#[test]
fn the_plane_takes_its_axis_bc_and_refuses_what_it_cuts_away() {
    let dir = testdata::Scratch::new("symmetry-bc");
    let case = dir.join("z.toml");
    // A sphere above z = 0: the plane's BC is FUN3D's z-symmetry, 6663.
    let body = "[[geometry.primitive]]\nkind = \"sphere\"\ncenter = [0, 0, 3]\nradius = 1.0\n";
    std::fs::write(&case, format!("[geometry]\nsymmetry = \"z=0\"\nfarfield = {{ kind = \"box\", size = 5 }}\n{body}"))
        .unwrap();
    let model = inspect(&case);
    assert_eq!(faces_tagged(&model, "symmetry")[0]["bc"], 6663);
    assert_eq!(model["faces"].as_array().unwrap().len(), 7, "sphere, five box sides, plane");
    // Naming the box side the plane replaces is refused, at the key.
    let text = format!("[geometry]\nsymmetry = \"z=0\"\nfarfield = {{ kind = \"box\", size = 5, tags = {{ zmin = \"floor\" }} }}\n{body}");
    std::fs::write(&case, text).unwrap();
    let out = bin().arg("inspect").arg(&case).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("geometry.farfield.tags") && err.contains("`zmin` is cut away"), "{err}");
    // A body whose edges lie on one side but whose face reaches across: the unit sphere (its
    // seam and poles on y = 0) against y = 0.5.
    let sphere = testdata::cad("sphere-rational.igs");
    let text =
        format!("[geometry]\nfile = {sphere:?}\nsymmetry = \"y=0.5\"\nfarfield = {{ kind = \"sphere\", size = 10 }}\n");
    std::fs::write(&case, text).unwrap();
    let out = bin().arg("inspect").arg(&case).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("crosses the symmetry plane y = 0.5"), "{err}");
}
