//! `sourcegrid mesh` with `[layers]`: viscous layers grown from walls, read back by `check` and,
//! when the independent checks run, by meshio + numpy (`common`'s switch): every cell positive at
//! all its corners, the faces with one cell exactly the boundary triangles and quadrilaterals,
//! the volume of the domain, and the layer columns following δ₁·gᵏ⁻¹ (measured here on the
//! files, and by `measure_layers.py`).

mod common;

use common::bin;
use serde_json::Value;

/// Mesh a case text in a fresh folder; the folder and the report.
fn mesh(name: &str, text: &str) -> (testdata::Scratch, Value) {
    let dir = testdata::Scratch::new(&format!("layers-{name}"));
    let case = dir.join(format!("{name}.toml"));
    std::fs::write(&case, text).unwrap();
    let out = bin().arg("mesh").arg(&case).arg("-o").arg(&dir).output().unwrap();
    assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
    let report: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["valid"], true, "{name}: {}", report["defects"]);
    // Where the Delaunay bulk is made, the front closes the gap to it (no fallback).
    assert!(report["bulk"]["abandoned"].is_null(), "{name}: {}", report["bulk"]);
    (dir, report)
}

/// The files read back (UGRID, VTU, and SU2 and Gmsh 4.1 when written), by `check` and the
/// independent reader; the volume.
fn read_back(dir: &std::path::Path, name: &str, report: &Value) -> f64 {
    let mut volume = 0.0;
    for ext in ["ugrid", "vtu", "su2", "msh"] {
        let file = dir.join(format!("{name}.{ext}"));
        if ext != "ugrid" && ext != "vtu" && !file.exists() {
            continue;
        }
        volume = common::read_back(&file, report)["volume"].as_f64().unwrap();
    }
    volume
}

/// The layer columns of `name.vtu` (see `common::columns`).
fn columns(dir: &std::path::Path, name: &str, first: &str, growth: &str) -> Value {
    common::columns(&dir.join(format!("{name}.vtu")), first, growth)
}

const BALL_IN_BOX: &str = "[geometry]
farfield = { kind = \"box\", min = [-4, -4, -4], max = [4, 4, 4], tag = \"farfield\" }
[[geometry.primitive]]
kind = \"sphere\"
center = [0, 0, 0]
radius = 1.0
tag = \"ball\"
[sizing]
growth = 0.3
min_spacing = 0.001
max_spacing = 0.8
[[source]]
kind = \"surface\"
faces = \"ball\"
spacing = 0.2
";

/// The `[sizing]`, surface `[[source]]` on `body` and `[layers]` on `walls` (δ₁ 1e-3, g 1.2,
/// `layers` layers) that the primitive cases below share.
fn sized_with_layers(body: &str, spacing: f64, max_spacing: f64, walls: &str, layers: usize) -> String {
    format!(
        "[sizing]\ngrowth = 0.3\nmin_spacing = 0.001\nmax_spacing = {max_spacing}\n\
         [[source]]\nkind = \"surface\"\nfaces = \"{body}\"\nspacing = {spacing}\n\
         [layers]\nfaces = \"{walls}\"\nfirst_height = 1e-3\ngrowth_rate = 1.2\nmax_layers = {layers}\n"
    )
}

#[test]
fn sphere_grows_prisms_by_the_law() {
    // 25 layers from 1e-3 by 1.2: the stack is 1e-3·(1.2²⁵ − 1)/0.2 = 0.47 thick, far below the
    // distance to the box, and its last layer (0.079) below the spacing 0.2 there: no stop.
    let text =
        format!("{BALL_IN_BOX}[layers]\nfaces = \"ball\"\nfirst_height = 1e-3\ngrowth_rate = 1.2\nmax_layers = 25\n[output]\nformats = [\"ugrid\", \"vtu\", \"su2\"]\n");
    let (dir, report) = mesh("ball", &text);
    let v = read_back(&dir, "ball", &report);
    // Box minus the ball, to the chordal error of the ball's triangles (h ≤ 0.2√2).
    let exact = 512.0 - 4.0 / 3.0 * std::f64::consts::PI;
    assert!(v > exact && v - exact < 0.04 * 4.0 * std::f64::consts::PI, "{v} vs {exact}");
    let c = columns(&dir, "ball", "1e-3", "1.2");
    let walls = report["layers"]["wall_nodes"].as_u64().unwrap();
    assert_eq!(c["columns"], walls, "{c}");
    assert_eq!(c["min_segments"], 25, "{c}");
    assert_eq!(c["max_segments"], 25, "{c}");
    assert!(c["max_relative_error"].as_f64().unwrap() < 0.01, "{c}");
    // Every wall triangle carries a full stack of prisms; the layers' top is the inviscid front.
    let wall_triangles = 2 * walls - 4; // a closed genus-0 triangulation: T = 2V − 4
    assert_eq!(report["prisms"], 25 * wall_triangles, "{}", report["layers"]);
    assert_eq!(report["layers"]["nodes_full"], walls);
}

#[test]
fn binary_vtu_from_another_writer_is_checked_alike() {
    // meshio's binary VTU (base64, zlib or not, 4- or 8-byte headers) of a layered grid: `check`
    // reads the same cells and volume as from our ASCII file.
    let text =
        format!("{BALL_IN_BOX}[layers]\nfaces = \"ball\"\nfirst_height = 1e-3\ngrowth_rate = 1.2\nmax_layers = 8\n");
    let (dir, report) = mesh("ballbin", &text);
    let check = |file: &std::path::Path| -> Value {
        let out = bin().arg("check").arg(file).output().unwrap();
        assert!(out.status.success(), "{}: {}", file.display(), String::from_utf8_lossy(&out.stderr));
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let ours = check(&dir.join("ballbin.vtu"));
    for mode in ["zlib", "raw", "raw64"] {
        let file = dir.join(format!("ballbin-{mode}.vtu"));
        // meshio writes the files, so this part needs the independent checks.
        if common::python("rewrite_vtu.py", &[dir.join("ballbin.vtu").as_os_str(), file.as_os_str(), mode.as_ref()])
            .is_none()
        {
            return;
        }
        let theirs = check(&file);
        assert_eq!(theirs["valid"], true, "{mode}: {theirs}");
        for key in ["nodes", "tetrahedra", "prisms", "pyramids", "triangles"] {
            assert_eq!(theirs[key], ours[key], "{mode} {key}");
        }
        assert_eq!(theirs["prisms"], report["prisms"]);
        let (a, b) = (theirs["volume"].as_f64().unwrap(), ours["volume"].as_f64().unwrap());
        assert!((a - b).abs() < 1e-9 * b, "{mode}: {a} vs {b}");
    }
}

#[test]
fn sphere_layers_as_tetrahedra() {
    // VGRID's form: each layer prism cut into three tetrahedra.
    let text = format!(
        "{BALL_IN_BOX}[layers]\nfaces = \"ball\"\nfirst_height = 1e-3\ngrowth_rate = 1.2\nmax_layers = 10\nelements = \"tet\"\n[output]\nformats = [\"ugrid\", \"vtu\", \"su2\"]\n"
    );
    let (dir, report) = mesh("balltet", &text);
    assert_eq!(report["prisms"], 0);
    assert_eq!(report["pyramids"], 0);
    assert_eq!(report["quadrilaterals"], 0);
    let walls = report["layers"]["wall_nodes"].as_u64().unwrap();
    let viscous = 3 * 10 * (2 * walls - 4);
    assert_eq!(report["layers"]["tetrahedra"], viscous, "{}", report["layers"]);
    assert_eq!(
        report["tetrahedra"].as_u64().unwrap(),
        viscous + report["layers"]["inviscid_tetrahedra"].as_u64().unwrap()
    );
    read_back(&dir, "balltet", &report);
    if let Some(m) = common::independent("read_grid.py", &dir.join("balltet.su2")) {
        assert_eq!(m["cells"]["tetra"], report["tetrahedra"], "{m}");
    }
}

#[test]
fn box_corners_grow_inwards_without_folding() {
    // Walls on the inside of a box: three concave faces meet at each corner, where the columns
    // must not cross (the grid's validity and the read-back are the test).
    let geometry = "[geometry]
farfield = { kind = \"box\", min = [-2, -2, -2], max = [2, 2, 2], tag = \"box\" }
[[geometry.primitive]]
kind = \"sphere\"
center = [0, 0, 0]
radius = 0.5
tag = \"ball\"
";
    let text = format!("{geometry}{}", sized_with_layers("ball", 0.15, 0.5, "box", 20));
    let (dir, report) = mesh("corner", &text);
    let v = read_back(&dir, "corner", &report);
    let exact = 64.0 - 4.0 / 3.0 * std::f64::consts::PI * 0.125;
    assert!(v > exact && v - exact < 0.05, "{v} vs {exact}");
    let c = columns(&dir, "corner", "1e-3", "1.2");
    assert_eq!(c["columns"], report["layers"]["wall_nodes"], "{c}");
    assert!(c["max_relative_error"].as_f64().unwrap() < 0.01, "{c}");
}

#[test]
fn cylinder_with_sharp_cap_edges() {
    // Convex right-angled edges where the caps meet the side.
    let geometry = "[geometry]
farfield = { kind = \"box\", min = [-4, -4, -4], max = [4, 4, 4], tag = \"farfield\" }
[[geometry.primitive]]
kind = \"cylinder\"
end1 = [0, 0, -1]
end2 = [0, 0, 1]
radius = 0.5
tag = \"cyl\"
";
    let text = format!("{geometry}{}", sized_with_layers("cyl", 0.15, 0.8, "cyl", 20));
    let (dir, report) = mesh("cyl", &text);
    let v = read_back(&dir, "cyl", &report);
    let exact = 512.0 - std::f64::consts::PI * 0.25 * 2.0;
    assert!(v > exact && v - exact < 0.05, "{v} vs {exact}");
    let c = columns(&dir, "cyl", "1e-3", "1.2");
    assert!(c["max_relative_error"].as_f64().unwrap() < 0.01, "{c}");
}

#[test]
fn wing_layers_at_its_sharp_trailing_edge() {
    // The wing example (NACA 0012, first height 1e-5 chord, growth 1.2, 40 layers) made coarse
    // for the test: Γ 0.5, curvature angle 40°, no line source. Columns stop where their top
    // would stretch (leading edge and tip, small radius) or reach the spacing, 30–40 layers.
    let text = std::fs::read_to_string(common::root().join("examples/wing.toml")).unwrap();
    let line = text.find("[[source]]\nkind = \"line\"").expect("the example's line source");
    let layers = text.find("[layers]").expect("the example's layers");
    let text = format!("{}{}", &text[..line], &text[layers..])
        .replace("growth = 0.1", "growth = 0.5")
        .replace("curvature_angle = 10.0", "curvature_angle = 40.0");
    assert!(text.contains("first_height = 1e-5") && text.contains("max_layers = 40"), "the example changed");
    let (dir, report) = mesh("wing", &text);
    read_back(&dir, "wing", &report);
    let c = columns(&dir, "wing", "1e-5", "1.2");
    assert_eq!(c["columns"], report["layers"]["wall_nodes"], "{c}");
    assert!(c["max_relative_error"].as_f64().unwrap() < 0.01, "{c}");
    assert_eq!(c["max_segments"], 40, "{c}");
    assert!(c["min_segments"].as_u64().unwrap() >= 20, "{c}");
    let l = &report["layers"];
    assert!(l["stopped_by_stretching"].as_u64().unwrap() > 0, "{l}");
    // A cut through the layers at the trailing edge (x = 1.099 at y = 1, chord 0.917): the
    // prisms are drawn in their light blue, around the wing's section (white inside).
    let png = dir.join("te.png");
    let out = bin()
        .arg("render")
        .arg(dir.join("wing.vtu"))
        .args(["--cut", "y=1", "--center", "1.05,1,0", "--zoom", "120", "-o"])
        .arg(&png)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let pix = tiny_skia::Pixmap::load_png(&png).unwrap();
    let layer = (0..pix.height())
        .flat_map(|y| (0..pix.width()).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let p = pix.pixel(x, y).unwrap();
            (p.red(), p.green(), p.blue()) == (150, 200, 235)
        })
        .count();
    assert!(layer > 20_000, "{layer} layer pixels");
}

/// A half model on a symmetry plane z = 0, written as IGES (trimmed surfaces, the plane with
/// the body's base as a hole): the half box [−4, 4]² × [0, 4] and the body's faces, which are
/// `body`. Returns the case text (walls on the body, layers sliding on the plane) for `name`.
fn half_model(dir: &std::path::Path, name: &str, body: Vec<geometry::brep::RawFace>, base: geometry::Curve) -> String {
    use geometry::brep::{planar_face, sew};
    use geometry::{Point3, Vector3};
    let mut faces =
        geometry::primitives::box_faces(Point3::new(-4.0, -4.0, 0.0), Point3::new(4.0, 4.0, 4.0), 2).unwrap();
    faces.remove(4); // z−: the symmetry plane replaces it
    let c = |x: f64, y: f64| Point3::new(x, y, 0.0);
    let square = vec![
        geometry::Curve::line(c(-4.0, -4.0), c(4.0, -4.0)),
        geometry::Curve::line(c(4.0, -4.0), c(4.0, 4.0)),
        geometry::Curve::line(c(4.0, 4.0), c(-4.0, 4.0)),
        geometry::Curve::line(c(-4.0, 4.0), c(-4.0, -4.0)),
    ];
    faces.push(
        planar_face(c(0.0, 0.0), Vector3::x(), Vector3::y(), vec![square, vec![base]], 1, "plane", "symmetry".into())
            .unwrap(),
    );
    faces.extend(body);
    let tags = ["body", "symmetry", "farfield"].map(|n| geometry::Tag::new(n, 0)).to_vec();
    let tol = geometry::tolerance::Tolerances::for_model(geometry::brep::RawFace::extent(&faces).diagonal(), None);
    let model = sew(faces, tags, tol, "M", Vec::new());
    assert!(model.shells.iter().all(|s| s.closed), "the half model is not closed");
    let iges = dir.join(format!("{name}.igs"));
    std::fs::write(&iges, geometry::iges::write_model(&model)).unwrap();
    let ids = |tag: usize| -> Vec<usize> {
        model.faces.iter().enumerate().filter(|(_, f)| f.tag == tag).map(|(k, _)| k + 1).collect()
    };
    format!(
        "[geometry]\nfile = \"{name}.igs\"\n\
         [[geometry.tag]]\nfaces = {:?}\nname = \"body\"\nbc = 4000\n\
         [[geometry.tag]]\nfaces = {:?}\nname = \"symmetry\"\nbc = 6662\n\
         [[geometry.tag]]\nfaces = {:?}\nname = \"farfield\"\nbc = 5000\n\
         {}[output]\nformats = [\"ugrid\", \"vtu\", \"msh\"{}]\n",
        ids(0),
        ids(1),
        ids(2),
        sized_with_layers("body", 0.12, 0.8, "body", 20),
        if cfg!(feature = "cgns") { ", \"cgns\"" } else { "" }
    )
}

/// The half model's CGNS file (cargo feature `cgns`): Debian's `cgnscheck` finds no error;
/// `check` reads it to the report's counts and the UGRID's volume; `cgns_to_aflr3` turns it into
/// a UGRID of the same counts; the symmetry plane's triangles and layer sides come back as one
/// tag (a MIXED section) with its FUN3D number.
#[cfg(feature = "cgns")]
fn cgns_checks(dir: &std::path::Path, name: &str, report: &Value, ugrid: &mesh::VolumeMesh) {
    let file = dir.join(format!("{name}.cgns"));
    let run = |program: &str, args: &[&std::path::Path]| {
        let out = std::process::Command::new(program).args(args).output().unwrap_or_else(|e| panic!("{program}: {e}"));
        let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
        assert!(out.status.success() && !text.contains("ERROR"), "{program}: {text}");
    };
    run("cgnscheck", &[&file]);
    let counts = |file: &std::path::Path| {
        let out = bin().arg("check").arg(file).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let c: Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(c["valid"], true, "{}: {}", file.display(), c["defects"]);
        for key in ["nodes", "tetrahedra", "prisms", "pyramids", "triangles", "quadrilaterals"] {
            assert_eq!(c[key], report[key], "{} {key}", file.display());
        }
        c["volume"].as_f64().unwrap()
    };
    let ours = counts(&file);
    assert!((ours - ugrid.volume()).abs() <= 1e-12 * ours.abs(), "{ours} against {}", ugrid.volume());
    let theirs = dir.join("theirs.ugrid");
    run("cgns_to_aflr3", &[std::path::Path::new("-f"), &file, &theirs, &dir.join("theirs.mapbc")]);
    counts(&theirs);
    let grid = mesh::format::read(&file).unwrap();
    let sym = grid.surface.tags.iter().position(|t| t.name == "symmetry").expect("the symmetry tag");
    assert_eq!(grid.surface.tags[sym].bc, 6662);
    assert_eq!(grid.quad_tag_of.iter().filter(|&&t| t as usize == sym).count(), ugrid.quads.len());
    assert!(grid.surface.tag_of.iter().any(|&t| t as usize == sym), "no triangles on the plane");
}

/// Mesh a half model: valid, read back, the volume, the columns, and the layers slid along the
/// plane (the plane triangulated again, quadrilateral sides on it, every column of a node on
/// the plane staying in it).
fn half_model_case(name: &str, body: Vec<geometry::brep::RawFace>, base: geometry::Curve, exact: f64) {
    let dir = testdata::Scratch::new(&format!("layers-{name}"));
    let text = half_model(&dir, name, body, base);
    let case = dir.join(format!("{name}.toml"));
    std::fs::write(&case, text).unwrap();
    let out = bin().arg("mesh").arg(&case).arg("-o").arg(&dir).output().unwrap();
    assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
    let report: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["valid"], true, "{name}: {}", report["defects"]);
    assert_eq!(report["layers"]["faces_triangulated_again"], 1, "{}", report["layers"]);
    assert!(report["quadrilaterals"].as_u64().unwrap() > 0, "no layer sides on the plane");
    let v = read_back(&dir, name, &report);
    assert!((v - exact).abs() < 0.05, "{name}: volume {v} vs {exact}");
    let c = columns(&dir, name, "1e-3", "1.2");
    assert!(c["max_relative_error"].as_f64().unwrap() < 0.01, "{c}");
    assert_eq!(c["max_segments"], 20, "{c}");
    // Every node of the symmetry plane's triangles and quadrilaterals lies on z = 0: the layers
    // slid in it, and it was triangulated again around their feet.
    let grid = mesh::format::read(&dir.join(format!("{name}.ugrid"))).unwrap();
    let sym = grid.surface.tags.iter().position(|t| t.name == "symmetry").expect("the symmetry tag");
    let on_plane: Vec<u32> = (grid.surface.triangles.iter().zip(&grid.surface.tag_of))
        .filter(|(_, &t)| t as usize == sym)
        .flat_map(|(f, _)| f.to_vec())
        .chain(
            grid.quads.iter().zip(&grid.quad_tag_of).filter(|(_, &t)| t as usize == sym).flat_map(|(q, _)| q.to_vec()),
        )
        .collect();
    assert!(on_plane.iter().all(|&v| grid.surface.points[v as usize].z == 0.0), "a node left the plane");
    let sides = grid.quad_tag_of.iter().filter(|&&t| t as usize == sym).count();
    assert_eq!(sides, grid.quads.len(), "layer sides off the plane");
    #[cfg(feature = "cgns")]
    cgns_checks(&dir, name, &report, &grid);
    // Gmsh itself reads the .msh: its counts, and its scaled Jacobian positive on every cell.
    let Some(g) = common::independent("read_gmsh.py", &dir.join(format!("{name}.msh"))) else { return };
    assert_eq!(g["elements"]["3"]["6"], report["prisms"], "{g}");
    assert_eq!(g["elements"]["2"]["3"], report["quadrilaterals"], "{g}");
    for (ty, sj) in g["min_scaled_jacobian"].as_object().unwrap() {
        assert!(sj.as_f64().unwrap() > 0.0, "Gmsh type {ty}: minSJ {sj}");
    }
}

#[test]
fn hemisphere_on_a_symmetry_plane() {
    // A ball of radius 1 cut by z = 0: the quarter arc from the equator to the pole, turned
    // about z; the layers meet the plane at a right angle and slide along it.
    use geometry::{Curve, Point3, Surface, Vector3};
    let arc = Curve::arc(Point3::origin(), Vector3::x(), Vector3::z(), 1.0, 0.0, std::f64::consts::FRAC_PI_2).unwrap();
    let dome = Surface::revolve(&arc, &Point3::origin(), &Vector3::z(), 2.0 * std::f64::consts::PI).unwrap();
    let body = vec![geometry::brep::RawFace::untrimmed(dome, 0, "sphere", "hemisphere".into())];
    let base = Curve::arc(Point3::origin(), Vector3::x(), Vector3::y(), 1.0, 0.0, 2.0 * std::f64::consts::PI).unwrap();
    half_model_case("hemisphere", body, base, 256.0 - 2.0 / 3.0 * std::f64::consts::PI);
}

#[test]
fn cylinder_standing_on_a_symmetry_plane() {
    // A cylinder of radius 0.5 from z = 0 to z = 1 with a flat top: its side meets the plane at
    // a right angle (layers slide), its top edge is a convex right angle.
    use geometry::{Curve, Point3, Surface, Vector3};
    let side = Curve::line(Point3::new(0.5, 0.0, 0.0), Point3::new(0.5, 0.0, 1.0));
    let wall = Surface::revolve(&side, &Point3::origin(), &Vector3::z(), 2.0 * std::f64::consts::PI).unwrap();
    let top = Curve::arc(Point3::new(0.0, 0.0, 1.0), Vector3::x(), Vector3::y(), 0.5, 0.0, 2.0 * std::f64::consts::PI)
        .unwrap();
    let cap = geometry::brep::planar_face(
        Point3::new(0.0, 0.0, 1.0),
        Vector3::x(),
        Vector3::y(),
        vec![vec![top]],
        0,
        "plane",
        "cap".into(),
    )
    .unwrap();
    let body = vec![geometry::brep::RawFace::untrimmed(wall, 0, "cylinder", "side".into()), cap];
    let base = Curve::arc(Point3::origin(), Vector3::x(), Vector3::y(), 0.5, 0.0, 2.0 * std::f64::consts::PI).unwrap();
    half_model_case("standing-cylinder", body, base, 256.0 - std::f64::consts::PI * 0.25);
}

#[test]
fn torus_and_sphere_walls_named_as_a_list() {
    // The torus-and-sphere example (paper Fig. 4) with layers on both bodies, selected as a
    // list of tag names; the two walls face each other across a gap of 0.7.
    let text = std::fs::read_to_string(common::root().join("examples/torus-sphere.toml")).unwrap().replace(
        "surface_growth = 0.2",
        "surface_growth = 0.2\n[layers]\nfaces = [\"torus\", \"sphere\"]\nfirst_height = 1e-4\ngrowth_rate = 1.25\nmax_layers = 30\n",
    );
    assert!(text.contains("[layers]"), "the example changed");
    let (dir, report) = mesh("torus", &text);
    read_back(&dir, "torus", &report);
    let c = columns(&dir, "torus", "1e-4", "1.25");
    assert_eq!(c["columns"], report["layers"]["wall_nodes"], "{c}");
    assert!(c["max_relative_error"].as_f64().unwrap() < 0.01, "{c}");
}

#[test]
fn layered_files_are_the_same_on_one_and_two_threads() {
    // Layers, the plane triangulated again around their feet, the inviscid front: byte-identical
    // files whatever the thread count.
    use geometry::{Curve, Point3, Surface, Vector3};
    let dir = testdata::Scratch::new("layers-threads");
    let arc = Curve::arc(Point3::origin(), Vector3::x(), Vector3::z(), 1.0, 0.0, std::f64::consts::FRAC_PI_2).unwrap();
    let dome = Surface::revolve(&arc, &Point3::origin(), &Vector3::z(), 2.0 * std::f64::consts::PI).unwrap();
    let body = vec![geometry::brep::RawFace::untrimmed(dome, 0, "sphere", "hemisphere".into())];
    let base = Curve::arc(Point3::origin(), Vector3::x(), Vector3::y(), 1.0, 0.0, 2.0 * std::f64::consts::PI).unwrap();
    let case = dir.join("dome.toml");
    std::fs::write(&case, half_model(&dir, "dome", body, base)).unwrap();
    let mut outs = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.join(format!("t{threads}"));
        let o = bin().arg("mesh").arg(&case).args(["--threads", threads]).arg("-o").arg(&out).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        outs.push(out);
    }
    for name in ["dome.ugrid", "dome.vtu", "dome.msh"] {
        let (a, b) = (std::fs::read(outs[0].join(name)).unwrap(), std::fs::read(outs[1].join(name)).unwrap());
        assert!(a == b, "{name} differs between 1 and 2 threads");
    }
}
