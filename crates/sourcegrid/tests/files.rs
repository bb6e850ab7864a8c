//! The grid files of a `mesh` run in every format (SPEC §7), read back by independent readers
//! — meshio (UGRID ASCII and binary, VTU, Gmsh 4.1 and 2.2, SU2, STL), the gmsh Python module
//! (.msh), Python's struct (VGRID's .cogsg and .bc) — with the counts, tags and coordinates the
//! report states; and `sourcegrid check` on each of them and on a grid Gmsh made.

mod common;

use std::path::{Path, PathBuf};

use common::{bin, independent, python, root};
use serde_json::Value;

/// A coarse sphere in a box with every format asked for, meshed once into `dir`; the box's
/// sides x− and x+ are the patches `inlet` and `outlet`, the other four `farfield`.
fn mesh_every_format(dir: &Path) -> Value {
    let case = std::fs::read_to_string(root().join("examples/sphere-in-box.toml"))
        .unwrap()
        .replace("tag = \"farfield\"", "tag = \"farfield\", tags = { xmin = \"inlet\", xmax = \"outlet\" }")
        .replace("spacing = 0.05", "spacing = 0.35")
        .replace("max_spacing = 0.8", "max_spacing = 1.6")
        .replace(
            "formats = [\"ugrid\", \"vtu\"]",
            "formats = [\"ugrid\", \"b8.ugrid\", \"lb8.ugrid\", \"cogsg\", \"vtu\", \"msh\", \"msh2\", \"su2\", \"stl\"]",
        );
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join("ball.toml"), case).unwrap();
    let out = bin().arg("mesh").arg(dir.join("ball.toml")).arg("-o").arg(dir.join("out")).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_str(&std::fs::read_to_string(dir.join("out/report.json")).unwrap()).unwrap()
}

fn check(path: &Path, case: Option<&Path>) -> Value {
    let mut cmd = bin();
    cmd.arg("check").arg(path);
    if let Some(c) = case {
        cmd.arg("--case").arg(c);
    }
    let out = cmd.output().unwrap();
    assert!(out.status.success(), "check {}: {}", path.display(), String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

fn close(a: &Value, b: &Value, tolerance: f64) -> bool {
    let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
    (a - b).abs() <= tolerance * (1.0 + a.abs())
}

#[test]
fn every_format_is_read_back_by_an_independent_reader_and_by_check() {
    let dir = testdata::Scratch::new("files");
    let rep = mesh_every_format(&dir);
    assert_eq!(rep["valid"], true);
    let out = dir.join("out");
    let (nodes, tris, tets) = (&rep["nodes"], &rep["triangles"], &rep["tetrahedra"]);
    assert!(tets.as_u64().unwrap() > 1000);
    // Nothing half-written left behind.
    for e in std::fs::read_dir(&out).unwrap() {
        assert!(!e.unwrap().file_name().to_string_lossy().ends_with(".part"));
    }
    // Every format read back by `check` (always) and by meshio, gmsh and a struct reader of our
    // own (the independent checks, when switched on).
    let reference = independent("read_grid.py", &out.join("ball.lb8.ugrid"));
    for name in ["ball.ugrid", "ball.b8.ugrid", "ball.lb8.ugrid", "ball.vtu", "ball.msh", "ball_v2.msh", "ball.su2"] {
        let c = check(&out.join(name), None);
        assert_eq!(c["valid"], true, "{name}: {}", c["defects"]);
        assert_eq!((&c["nodes"], &c["triangles"], &c["tetrahedra"]), (nodes, tris, tets), "{name}");
        assert_eq!(c["boundary_triangles_turned"], 0, "{name}: sourcegrid's triangles face out already");
        if name != "ball.vtu" {
            let names: Vec<&str> = c["tags"].as_array().unwrap().iter().map(|t| t["name"].as_str().unwrap()).collect();
            assert_eq!(names, ["sphere", "inlet", "outlet", "farfield"], "{name}");
        }
        let (Some(m), Some(reference)) = (independent("read_grid.py", &out.join(name)), &reference) else { continue };
        let sum = &reference["coordinate_sum"];
        assert_eq!(&m["points"], nodes, "{name}");
        assert_eq!(&m["cells"]["triangle"], tris, "{name}");
        assert_eq!(&m["cells"]["tetra"], tets, "{name}");
        // meshio reads ASCII UGRID coordinates as 4-byte floats; every other file to the bit.
        let tolerance = if name == "ball.ugrid" { 1e-5 } else { 1e-12 };
        for k in 0..3 {
            let (a, b) = (&m["coordinate_sum"][k], &sum[k]);
            assert!(close(a, b, tolerance), "{name}: {a} vs {b}");
        }
        // The four tags (sphere, inlet, outlet, far field) as the file's integer tags 1 to 4
        // (Gmsh's volume group is 5, VTU's tetrahedra carry 0).
        let t: Vec<i64> = m["tags"].as_array().unwrap().iter().map(|t| t.as_i64().unwrap()).collect();
        assert!((1..=4).all(|k| t.contains(&k)) && t.iter().all(|&x| (0..=5).contains(&x)), "{name}: {t:?}");
    }
    // The surface alone as STL.
    let c = check(&out.join("ball.stl"), None);
    assert_eq!(
        (c["valid"].clone(), &c["triangles"], c["tetrahedra"].clone()),
        (Value::Bool(true), tris, Value::from(0))
    );
    if let Some(m) = independent("read_grid.py", &out.join("ball.stl")) {
        assert_eq!(&m["cells"]["triangle"], tris);
    }
    // Gmsh itself reads both .msh versions with the physical groups named after the tags.
    for name in ["ball.msh", "ball_v2.msh"] {
        let Some(g) = independent("read_gmsh.py", &out.join(name)) else { continue };
        assert_eq!(&g["nodes"], nodes, "{name}");
        assert_eq!(&g["elements"]["2"]["2"], tris, "{name}: triangles");
        assert_eq!(&g["elements"]["3"]["4"], tets, "{name}: tetrahedra");
        let groups = serde_json::json!({"sphere": 2, "inlet": 2, "outlet": 2, "farfield": 2, "fluid": 3});
        assert_eq!(g["groups"], groups, "{name}");
    }
    // OpenFOAM's gmshToFoam makes each tag a patch by name — the box's x sides `inlet` and
    // `outlet` — with its triangles as faces, and checkMesh passes the grid.
    if let Some(f) = independent("foam_patches.py", &out.join("ball_v2.msh")) {
        let c = check(&out.join("ball_v2.msh"), None);
        let tags = c["tags"].as_array().unwrap();
        assert_eq!(f["patches"].as_object().unwrap().len(), tags.len(), "{f}");
        for t in tags {
            assert_eq!(f["patches"][t["name"].as_str().unwrap()], t["triangles"], "{f}");
        }
        assert_eq!((&f["cells"], &f["mesh_ok"]), (tets, &Value::Bool(true)), "{f}");
    }
    // VGRID's set (in vgrid/, since the UGRID .mapbc has the same name), by struct.
    let cogsg = out.join("vgrid/ball.cogsg");
    let c = check(&cogsg, None);
    assert_eq!(c["valid"], true, "{}", c["defects"]);
    assert_eq!((&c["nodes"], &c["tetrahedra"]), (nodes, tets));
    let (ball, vol) = (4.0 / 3.0 * std::f64::consts::PI, c["volume"].as_f64().unwrap());
    assert!(vol > 512.0 - ball && vol < 512.0 - 0.9 * ball, "{vol}");
    if let (Some(v), Some(reference)) = (independent("read_cogsg.py", &cogsg), &reference) {
        let h = v["header"].as_array().unwrap();
        assert_eq!((&h[1], &h[2], &h[4], &h[5]), (tets, nodes, &Value::from(0), &Value::from(0)));
        assert_eq!(&v["triangles"], tris);
        assert_eq!(v["boundary_nodes_first"], true);
        assert!(v["min_volume"].as_f64().unwrap() > 0.0);
        for k in 0..3 {
            assert!(close(&v["coordinate_sum"][k], &reference["coordinate_sum"][k], 1e-12));
        }
        let box_minus_ball = 512.0 - 4.0 / 3.0 * std::f64::consts::PI;
        let vol = v["volume"].as_f64().unwrap();
        assert!(vol > box_minus_ball && vol < 512.0 - 0.9 * 4.0 / 3.0 * std::f64::consts::PI, "{vol}");
    }
    // Pictures of grid files: a cut through the tetrahedra of a .msh, the boundary of a .su2.
    for (file, cut) in [("ball.msh", Some("z=0.1")), ("ball.su2", None)] {
        let png = dir.join(format!("{file}.png"));
        let mut cmd = bin();
        cmd.arg("render").arg(out.join(file)).arg("-o").arg(&png);
        if let Some(c) = cut {
            cmd.args(["--cut", c]);
        }
        let o = cmd.output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let bytes = std::fs::read(&png).unwrap();
        assert!(bytes.starts_with(b"\x89PNG") && bytes.len() > 10_000, "{file}");
    }
    let mapbc = std::fs::read_to_string(out.join("vgrid/ball.mapbc")).unwrap();
    for t in ["sphere", "inlet", "outlet", "farfield"] {
        assert!(mapbc.contains(t), "{t}: {mapbc}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn check_measures_a_grid_from_gmsh_against_a_case() {
    let dir = testdata::Scratch::new("peer");
    let grid = dir.join("peer.msh");
    let binary = dir.join("peer-binary.msh");
    // The grid comes from Gmsh itself, so this test needs the independent checks.
    if python("make_gmsh_grid.py", &[grid.as_os_str(), "0.4".as_ref(), binary.as_os_str()]).is_none() {
        return;
    }
    let g = independent("read_gmsh.py", &grid).unwrap();
    let case: PathBuf = root().join("examples/sphere-in-box.toml");
    let c = check(&grid, Some(&case));
    // The same grid written by Gmsh in binary (`-bin`): the same counts; the same volume and
    // angles to the 16 digits Gmsh's ASCII coordinates keep.
    assert!(std::fs::read(&binary).unwrap().windows(5).any(|w| w == b"4.1 1"), "not a binary .msh");
    let b = check(&binary, Some(&case));
    for key in ["valid", "nodes", "tetrahedra", "triangles", "boundary_triangles_turned"] {
        assert_eq!(b[key], c[key], "{key}: binary {} vs ASCII {}", b[key], c[key]);
    }
    let near = |x: &serde_json::Value, y: &serde_json::Value| {
        (x.as_f64().unwrap() - y.as_f64().unwrap()).abs() <= 1e-12 * y.as_f64().unwrap().abs().max(1.0)
    };
    assert!(near(&b["volume"], &c["volume"]), "{} vs {}", b["volume"], c["volume"]);
    for key in ["min_dihedral_deg", "max_dihedral_deg"] {
        assert!(near(&b["quality"][key], &c["quality"][key]), "{key}: {} vs {}", b["quality"][key], c["quality"][key]);
    }
    // Cut inside its $Nodes body, the binary file is bad input naming the file.
    let bytes = std::fs::read(&binary).unwrap();
    let at = bytes.windows(6).position(|w| w == b"$Nodes").unwrap() + 200;
    let cut = dir.join("cut.msh");
    std::fs::write(&cut, &bytes[..at]).unwrap();
    let out = bin().arg("check").arg(&cut).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("cut.msh") && (err.contains("the file ends") || err.contains("cannot hold")), "{err}");
    assert_eq!(c["valid"], true, "{}", c["defects"]);
    assert_eq!(c["nodes"], g["nodes"]);
    assert_eq!(c["tetrahedra"], g["elements"]["3"]["4"]);
    // Gmsh orients boundary triangles by its CAD surfaces: some face into the domain.
    assert!(c["boundary_triangles_turned"].as_u64().unwrap() > 0);
    // Box minus ball, within the chordal error of the sphere's triangles.
    let vol = c["volume"].as_f64().unwrap();
    let ball = 4.0 / 3.0 * std::f64::consts::PI;
    assert!(vol > 512.0 - ball && vol < 512.0 - 0.9 * ball, "{vol}");
    // Measured in the case's field: a spacing of 0.4 where the case asks 0.05 gives long edges.
    let q = &c["quality"];
    let median = q["metric_edge_length"]["median"].as_f64().unwrap();
    assert!(median > 1.5, "{median}");
    assert!(q["min_dihedral_deg"].as_f64().unwrap() > 0.0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_broken_grid_file_is_bad_input_with_its_line() {
    let dir = testdata::Scratch::new("broken");
    let p = dir.join("broken.ugrid");
    std::fs::write(&p, "3 1 0 0 0 0 0\n0 0 0\n1 0 zero\n0 1 0\n1 2 3\n1\n").unwrap();
    let out = bin().arg("check").arg(&p).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains(&format!("{}:3", p.display())) && err.contains("zero"), "{err}");
    let out = bin().arg("check").arg(dir.join("missing.su2")).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn one_and_two_threads_give_byte_identical_files() {
    let dir = testdata::Scratch::new("threads");
    mesh_every_format(&dir);
    let case = dir.join("ball.toml");
    let mut seen = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.join(format!("t{threads}"));
        let o = bin().arg("mesh").arg(&case).args(["--threads", threads]).arg("-o").arg(&out).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        seen.push(out);
    }
    let mut compared = 0;
    for e in std::fs::read_dir(&seen[0]).unwrap() {
        let name = e.unwrap().file_name();
        if name == "report.json" || seen[0].join(&name).is_dir() {
            continue; // the report holds seconds
        }
        let (a, b) = (std::fs::read(seen[0].join(&name)).unwrap(), std::fs::read(seen[1].join(&name)).unwrap());
        assert!(a == b, "{name:?} differs between 1 and 2 threads");
        compared += 1;
    }
    assert!(compared >= 9, "{compared} files compared");
    // And the report's counts and measures, all but the seconds and the memory. The memory: the
    // kernel's peak of the process, at least the grid's own arrays, per cell as it says.
    let report = |d: &Path| -> Value {
        let mut v: Value = serde_json::from_str(&std::fs::read_to_string(d.join("report.json")).unwrap()).unwrap();
        let cells = ["tetrahedra", "prisms", "pyramids"].map(|k| v[k].as_u64().unwrap_or(0)).iter().sum::<u64>();
        let m = v.as_object_mut().unwrap().remove("memory").expect("Linux reports the peak memory");
        let peak = m["peak_resident_bytes"].as_u64().unwrap();
        assert!(peak >= 16 * cells, "{m} for {cells} cells");
        let per = m["bytes_per_cell"].as_f64().unwrap();
        assert!((per - peak as f64 / cells as f64).abs() < 1e-9 * per, "{m} for {cells} cells");
        v.as_object_mut().unwrap().remove("seconds");
        for k in ["front", "improve"] {
            if let Some(o) = v[k].as_object_mut() {
                o.remove("seconds");
            }
        }
        v
    };
    assert_eq!(report(&seen[0]), report(&seen[1]));
    let _ = std::fs::remove_dir_all(&dir);
}
