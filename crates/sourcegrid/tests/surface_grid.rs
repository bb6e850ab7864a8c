//! `sourcegrid mesh --surface-only` as a user meets it: the files of SPEC §7 that exist so far
//! (`.vtu`, `.ugrid` + `.mapbc`, `.stl`) and `report.json`, read back by hand and by an
//! independent reader (meshio, when the independent checks run), with identical counts,
//! coordinates and tags.

mod common;

use common::{bin, root};

#[test]
fn surface_files_read_back_by_meshio() {
    let out_dir = testdata::Scratch::new("surface");
    let case_text = std::fs::read_to_string(root().join("examples/sphere-in-box.toml"))
        .unwrap()
        .replace("formats = [\"ugrid\", \"vtu\"]", "formats = [\"ugrid\", \"vtu\", \"stl\"]");
    std::fs::create_dir_all(&out_dir).unwrap();
    let case = out_dir.join("sphere.toml");
    std::fs::write(&case, case_text).unwrap();
    let out = bin().arg("mesh").arg(&case).arg("--surface-only").arg("-o").arg(&out_dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["valid"], true, "{report}");
    let (nodes, tris) = (report["nodes"].as_u64().unwrap(), report["triangles"].as_u64().unwrap());
    assert!(tris > 1000, "{tris}");
    // Closed surface: Euler characteristic 2 per sphere-like shell (the sphere and the box).
    assert_eq!(nodes as i64 - (3 * tris / 2) as i64 + tris as i64, 4);
    for key in ["min_angle_deg", "metric_edge_length"] {
        assert!(!report["quality"][key].is_null(), "{key}");
    }
    let frac = report["quality"]["metric_edge_length"]["fraction_in_unit_range"].as_f64().unwrap();
    assert!(frac >= 0.95, "{frac}");
    // Our own reading of the .ugrid (ASCII: header, coordinates, triangles, surface ids).
    let text = std::fs::read_to_string(out_dir.join("sphere.ugrid")).unwrap();
    let mut words = text.split_whitespace();
    let header: Vec<u64> = (0..7).map(|_| words.next().unwrap().parse().unwrap()).collect();
    assert_eq!(header, vec![nodes, tris, 0, 0, 0, 0, 0]);
    let mut sum = [0.0f64; 3];
    for _ in 0..nodes {
        for s in &mut sum {
            *s += words.next().unwrap().parse::<f64>().unwrap();
        }
    }
    for name in ["sphere.vtu", "sphere.ugrid"] {
        let Some(m) = common::independent("read_grid.py", &out_dir.join(name)) else { continue };
        assert_eq!(m["points"].as_u64(), Some(nodes), "{name}: {m}");
        assert_eq!(m["cells"]["triangle"].as_u64(), Some(tris), "{name}: {m}");
        // meshio reads ASCII .ugrid coordinates as float32.
        let tol = if name.ends_with("ugrid") { 1e-3 } else { 1e-9 };
        for k in 0..3 {
            let c = m["coordinate_sum"][k].as_f64().unwrap();
            assert!((c - sum[k]).abs() <= tol * (1.0 + sum[k].abs()), "{name}: coordinate sum {c} vs {}", sum[k]);
        }
    }
    // Surface ids: tags 1 (sphere) and 2 (far field), named in the .mapbc.
    if let Some(m) = common::independent("read_grid.py", &out_dir.join("sphere.ugrid")) {
        assert_eq!(m["tags"], serde_json::json!([1, 2]));
    }
    let mapbc = std::fs::read_to_string(out_dir.join("sphere.mapbc")).unwrap();
    assert_eq!(mapbc.lines().collect::<Vec<_>>(), vec!["2", "1 4000 sphere", "2 5000 farfield"]);
    let stl = std::fs::read_to_string(out_dir.join("sphere.stl")).unwrap();
    assert_eq!(stl.matches("facet normal").count() as u64, tris);
    // Nothing half-written is left behind.
    for e in std::fs::read_dir(&out_dir).unwrap() {
        let p = e.unwrap().path();
        assert!(!p.to_string_lossy().ends_with(".part"), "{}", p.display());
    }
}

/// Paper Fig. 5 (`examples/ripple.toml`): a curvature source on a rippled top, stretched 6×
/// along the crests (the surface's v = y). Its triangles are long along y — the longest edge of
/// every one within 30° of y, where isotropic triangles point anywhere — and the top holds about
/// 6× fewer of them than with the same source unstretched (the metric's area per triangle is
/// √3/4·hH: H = 6h where the stretched source decides, less near the plate's isotropic sides).
#[test]
fn rippled_surface_is_refined_across_the_crests_only() {
    let out_dir = testdata::Scratch::new("ripple");
    std::fs::copy(root().join("examples/ripple.igs"), out_dir.join("ripple.igs")).unwrap();
    let text = std::fs::read_to_string(root().join("examples/ripple.toml")).unwrap();
    let plain = text.replace("stretch = { ratio = 6.0, along = \"v\" }", "");
    assert_ne!(plain, text, "the example's stretching line changed");
    let mut measured = Vec::new();
    for (name, case_text) in [("stretched", text), ("isotropic", plain)] {
        let case = out_dir.join(format!("{name}.toml"));
        std::fs::write(&case, case_text).unwrap();
        let out_sub = out_dir.join(name);
        let out = bin().arg("mesh").arg(&case).arg("--surface-only").arg("-o").arg(&out_sub).output().unwrap();
        assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out_sub.join("report.json")).unwrap()).unwrap();
        assert_eq!(report["valid"], true, "{name}: {report}");
        let unit = report["quality"]["metric_edge_length"]["fraction_in_unit_range"].as_f64().unwrap();
        assert!(unit >= 0.9, "{name}: {unit} of edges in the unit range");
        let grid = mesh::format::read(&out_sub.join(format!("{name}.ugrid"))).unwrap().surface; // names: .mapbc
        let ripple = grid.tags.iter().position(|t| t.name == "ripple").unwrap() as u32;
        let top: Vec<usize> = (0..grid.triangles.len()).filter(|&t| grid.tag_of[t] == ripple).collect();
        let along_y = top
            .iter()
            .filter(|&&t| {
                let p = grid.triangles[t].map(|v| grid.points[v as usize]);
                let e = (0..3).map(|k| p[(k + 1) % 3] - p[k]).max_by(|a, b| a.norm().total_cmp(&b.norm())).unwrap();
                e.y.abs() > 30f64.to_radians().cos() * e.norm()
            })
            .count();
        measured.push((top.len() as f64, along_y as f64 / top.len() as f64));
    }
    let [(stretched, aligned), (isotropic, random)] = [measured[0], measured[1]];
    assert!(aligned >= 0.9, "{aligned} of the stretched top's triangles along y");
    assert!(random < 0.6, "{random} of the isotropic top's triangles along y");
    let ratio = isotropic / stretched;
    assert!((4.0..=7.0).contains(&ratio), "{isotropic} isotropic vs {stretched} stretched triangles: {ratio:.2}");
    let _ = std::fs::remove_dir_all(&out_dir);
}

/// `mesh --surface-only` of `case` into `out`: a valid grid, whose sizing line says `said` when
/// `proximity` is on and not otherwise. Its report.
fn surface_only(case: &std::path::Path, out: &std::path::Path, said: &str, proximity: bool) -> serde_json::Value {
    let run = bin().arg("mesh").arg(case).arg("--surface-only").arg("-o").arg(out).output().unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    assert_eq!(stderr.contains(said), proximity, "{stderr}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["valid"], true);
    report
}

/// `cad/split-edge-box.igs`: a unit box whose top back edge an exporter split 0.01 from its
/// corner (the pieces are two model edges; the faces on both sides are 1 × 1, so neither is
/// thin). The 0.01 piece is one segment of the surface grid, and the field's 0.1 spacing would
/// put a needle on it on both faces. With `[sizing] proximity` (the default) the piece is a
/// short edge: a line source of Δs₀ = 0.01 on it, and every triangle has angles of 20° or more.
/// With `proximity = false` the needles are back, below 10°.
#[test]
fn a_short_edge_the_file_split_off_gets_its_own_spacing() {
    let dir = testdata::Scratch::new("short-edge");
    std::fs::copy(testdata::cad("split-edge-box.igs"), dir.join("split.igs")).unwrap();
    let mut least = Vec::new();
    for proximity in [true, false] {
        let case = dir.join(format!("case-{proximity}.toml"));
        std::fs::write(
            &case,
            format!(
                "[geometry]\nfile = \"split.igs\"\nfarfield = {{ kind = \"box\", size = 3 }}\n[sizing]\nmax_spacing = 0.1\nproximity = {proximity}\n"
            ),
        )
        .unwrap();
        let report = surface_only(
            &case,
            &dir.join(format!("out-{proximity}")),
            "1 short edge(s) sized by their length",
            proximity,
        );
        least.push(report["quality"]["min_angle_deg"].as_f64().unwrap());
    }
    eprintln!("least surface angles with and without proximity: {least:?}");
    assert!(least[0] >= 20.0 && least[1] < 10.0, "least angles with and without proximity: {least:?}");
}

/// `cad/blunt-base-wing.igs`: a wing whose trailing edge is a flat base 1e-3 of the chord high
/// (6e-4 at the tip), with a minimal case — the file and a far field. With `[sizing] proximity`
/// (the default) the base is a thin face sized by its width, and its triangles, one row across,
/// have angles of 15° or more; without it the curvature spacing (2e-2 and up) lays needles of
/// well under 1° across the base.
#[test]
fn a_blunt_trailing_edge_base_gets_one_row_of_well_shaped_triangles() {
    let dir = testdata::Scratch::new("blunt-base");
    std::fs::copy(testdata::cad("blunt-base-wing.igs"), dir.join("wing.igs")).unwrap();
    let mut least = Vec::new();
    for proximity in [true, false] {
        let case = dir.join(format!("case-{proximity}.toml"));
        let text = format!(
            "[geometry]\nfile = \"wing.igs\"\nfarfield = {{ kind = \"box\", size = 3 }}\n[sizing]\nproximity = {proximity}\n"
        );
        std::fs::write(&case, text).unwrap();
        let report =
            surface_only(&case, &dir.join(format!("out-{proximity}")), "thin face(s) sized by their width", proximity);
        assert!(report["area"]["covered_difference"].as_f64().unwrap().abs() < 1e-5, "{}", report["area"]);
        least.push(report["quality"]["min_angle_deg"].as_f64().unwrap());
    }
    eprintln!("least surface angles with and without proximity: {least:?}");
    assert!(least[0] >= 15.0 && least[1] < 1.0, "least angles with and without proximity: {least:?}");
}

/// `cad/cylinder-own-rims.igs`: a closed cylinder whose caps' circles are 7e-5 of the radius
/// larger than its side's rims and start 3e-5 rad further round, written with a file tolerance
/// of 1e-12. Read at that tolerance it is open; the tolerance search sews it at twice the widest
/// gap (3.5e-5), says so naming the four edges, and the grid covers the model's area.
#[test]
fn rims_given_twice_as_slightly_different_circles_are_sewn() {
    let dir = testdata::Scratch::new("own-rims");
    std::fs::copy(testdata::cad("cylinder-own-rims.igs"), dir.join("rims.igs")).unwrap();
    let case = dir.join("case.toml");
    std::fs::write(&case, "[geometry]\nfile = \"rims.igs\"\nfarfield = { kind = \"box\", size = 3 }\n").unwrap();
    let out = bin().arg("mesh").arg(&case).arg("--surface-only").arg("-o").arg(dir.join("out")).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("4 open edges joined") && stderr.contains("0 left open"), "{stderr}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/report.json")).unwrap()).unwrap();
    assert_eq!(report["valid"], true);
    let off = report["area"]["covered_difference"].as_f64().unwrap();
    assert!(off.abs() < 1e-4, "covered area off by {off}");
}
