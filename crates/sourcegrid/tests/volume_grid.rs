//! `sourcegrid mesh` as a user meets it, with the volume grid: the `.ugrid` and `.vtu` files
//! read back by `check` and, when the independent checks run, by meshio + numpy (see `common`):
//! counts as the report says, every tetrahedron positive, the faces with one tetrahedron exactly
//! the boundary triangles (turned out of the domain), the volume that of the domain.

mod common;

use common::{bin, root};

/// `sourcegrid mesh` on `examples/NAME.toml` (its IGES copied beside it) with the case text
/// changed by `edits` (each must apply, so that a changed example fails here, not silently):
/// the output folder and the report, which must say valid.
fn mesh_example(name: &str, edits: &[(&str, &str)]) -> (testdata::Scratch, serde_json::Value) {
    mesh_example_in(name, name, edits)
}

/// [`mesh_example`] in the scratch folder `scratch` (tests of one example that run at once
/// must not share a folder).
fn mesh_example_in(scratch: &str, name: &str, edits: &[(&str, &str)]) -> (testdata::Scratch, serde_json::Value) {
    let out_dir = testdata::Scratch::new(scratch);
    std::fs::copy(root().join(format!("examples/{name}.igs")), out_dir.join(format!("{name}.igs"))).unwrap();
    let text = edited(&format!("examples/{name}.toml"), edits);
    let case = out_dir.join(format!("{name}.toml"));
    std::fs::write(&case, text).unwrap();
    let out = bin().arg("mesh").arg(&case).arg("-o").arg(&out_dir).output().unwrap();
    assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["valid"], true, "{name}: {report}");
    // Where the Delaunay bulk is made, the front closes the gap to it (no fallback).
    assert!(report["bulk"]["abandoned"].is_null(), "{name}: {}", report["bulk"]);
    (out_dir, report)
}

/// `file` read back by `check` and the independent reader (see `common::read_back`); `check`'s
/// measures.
fn read_back(file: &std::path::Path, report: &serde_json::Value) -> serde_json::Value {
    common::read_back(file, report)
}

#[test]
fn volume_files_read_back_by_check_and_meshio() {
    let out_dir = testdata::Scratch::new("volume");
    // The sphere-in-box example, coarser (Δs₀ 0.2 on the sphere, Γ 0.3) to keep the test short.
    let case_text = std::fs::read_to_string(root().join("examples/sphere-in-box.toml"))
        .unwrap()
        .replace("growth = 0.15", "growth = 0.3")
        .replace("spacing = 0.05", "spacing = 0.2");
    std::fs::create_dir_all(&out_dir).unwrap();
    let case = out_dir.join("sphere.toml");
    std::fs::write(&case, case_text).unwrap();
    let out = bin().arg("mesh").arg(&case).arg("-o").arg(&out_dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["valid"], true, "{report}");
    let q = &report["quality"];
    for key in ["min_dihedral_deg", "max_dihedral_deg", "mean_ratio_min", "mean_ratio_mean"] {
        assert!(q[key].is_number(), "{key}: {q}");
    }
    assert!(q["min_dihedral_deg"].as_f64().unwrap() >= 15.0, "{q}");
    let tets = report["tetrahedra"].as_u64().unwrap();
    assert!(tets > 5000, "{tets}");
    let exact = 512.0 - 4.0 / 3.0 * std::f64::consts::PI;
    for file in ["sphere.ugrid", "sphere.vtu"] {
        let m = read_back(&out_dir.join(file), &report);
        // Box minus the ball, to the chordal error of the sphere's triangles (h ≤ 0.2√2).
        let v = m["volume"].as_f64().unwrap();
        assert!(v > exact && v - exact < 0.04 * 4.0 * std::f64::consts::PI, "{file}: {v} vs {exact}");
    }
    // A cut through the volume grid: the sections are drawn (edge strokes cover part of the
    // picture) and the ball is a hole in the middle (background white there).
    let png = out_dir.join("cut.png");
    let out = bin().arg("render").arg(&case).args(["--cut", "z=0.01", "-o"]).arg(&png).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let pix = tiny_skia::Pixmap::load_png(&png).unwrap();
    let at = |x: u32, y: u32| pix.pixel(x, y).unwrap();
    let white = |p: tiny_skia::PremultipliedColorU8| p.red() > 250 && p.green() > 250 && p.blue() > 250;
    let (w, h) = (pix.width(), pix.height());
    assert!(white(at(w / 2, h / 2)), "the ball is not meshed");
    let inked = (0..h)
        .step_by(4)
        .flat_map(|y| (0..w).step_by(4).map(move |x| (x, y)))
        .filter(|&(x, y)| !white(at(x, y)))
        .count();
    assert!(inked * 16 > (w * h / 2) as usize, "{inked} of {} sampled pixels drawn", w * h / 16);
}

#[test]
fn onera_m6_in_its_far_field() {
    // The public ONERA M6 IGES (wing, symmetry plane, far-field half sphere of radius 100) with
    // the example's tags and sources, coarser (θ = 20°, Γ = 0.3) to keep the test short.
    let out_dir = testdata::Scratch::new("m6");
    let iges = testdata::cad("onera-m6-sharp-te.igs");
    let case_text = std::fs::read_to_string(root().join("examples/onera-m6.toml"))
        .unwrap()
        .replace("\"../cad/onera-m6-sharp-te.igs\"", &format!("{:?}", iges.display().to_string()))
        .replace("growth = 0.15", "growth = 0.3")
        .replace("curvature_angle = 10.0", "curvature_angle = 20.0");
    assert!(case_text.contains(&iges.display().to_string()), "the example's geometry line changed");
    let case = out_dir.join("m6.toml");
    std::fs::write(&case, case_text).unwrap();
    let out = bin().arg("mesh").arg(&case).arg("-o").arg(&out_dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["valid"], true, "{}", report["defects"]);
    // The example resolves the blunt trailing edge's base (one cell across it): no needle
    // triangles there, so the tetrahedra reach the shape bound of issue #5 everywhere, on the
    // layers' top as well (6.1° without that source in the full example).
    let q = &report["quality"];
    assert!(q["min_dihedral_deg"].as_f64().unwrap() >= 15.0, "{q}");
    // The example grows prism layers on the wing (first height 1e-5, growth 1.2, 30 layers);
    // both files are read back, the layer columns measured from the double-precision VTU
    // (meshio reads ASCII UGRID coordinates as float32, too coarse for 1e-5 heights).
    for file in ["m6.ugrid", "m6.vtu"] {
        read_back(&out_dir.join(file), &report);
    }
    let wall_nodes = report["layers"]["wall_nodes"].as_u64().unwrap();
    assert!(report["prisms"].as_u64().unwrap() > 20 * 2 * wall_nodes, "{}", report["layers"]);
    let columns = common::columns(&out_dir.join("m6.vtu"), "1e-5", "1.2");
    assert_eq!(columns["max_segments"], 30, "{columns}");
    assert!(columns["columns"].as_u64().unwrap() + 10 > wall_nodes, "{columns} of {wall_nodes} wall nodes");
    assert!(columns["max_relative_error"].as_f64().unwrap() < 0.01, "{columns}");
    let m = read_back(&out_dir.join("m6.vtu"), &report);
    // Half a ball of radius 100 (the wing's own volume is below 0.1): the inscribed far field
    // loses at most h²/4r per unit area, h ≤ √2·20.
    let v = m["volume"].as_f64().unwrap();
    let exact = 2.0 / 3.0 * std::f64::consts::PI * 1e6;
    let chordal = 800.0 / 400.0 * 2.0 * std::f64::consts::PI * 1e4;
    assert!(v < exact && exact - v < chordal, "{v} vs {exact} ± {chordal}");
}

/// The gallery's capsule (`examples/capsule.toml`, coarser: θ = 25°, wake spacing 0.15 → 0.6,
/// Γ = 0.3): valid as meshio reads it, the domain's volume that of the box minus the body of
/// revolution (π∫r²dx over the profile, computed here from the shapes' definitions), the count
/// within 15 % of `estimate`, the least dihedral at least 15°.
#[test]
fn capsule_with_its_wake() {
    let (out_dir, report) = mesh_example(
        "capsule",
        &[
            ("curvature_angle = 12.0", "curvature_angle = 25.0"),
            ("spacing = [0.06, 0.3]", "spacing = [0.15, 0.6]"),
            ("growth = 0.15", "growth = 0.3"),
        ],
    );
    let case = out_dir.join("capsule.toml");
    let q = &report["quality"];
    assert!(q["min_dihedral_deg"].as_f64().unwrap() >= 15.0, "{q}");
    assert!(q["metric_edge_length"]["fraction_in_unit_range"].as_f64().unwrap() >= 0.85, "{q}");
    let tets = report["tetrahedra"].as_f64().unwrap();
    let est = bin().arg("estimate").arg(&case).output().unwrap();
    assert!(est.status.success(), "{}", String::from_utf8_lossy(&est.stderr));
    let est: serde_json::Value = serde_json::from_slice(&est.stdout).unwrap();
    let predicted = est["tetrahedra"].as_f64().unwrap();
    assert!((predicted / tets - 1.0).abs() < 0.15, "estimate {predicted} vs {tets} tetrahedra");
    // The profile (examples/capsule.toml's comment, the geometry example's constants): shield
    // radius 2.4 from the nose at x = 0, shoulder radius 0.1 tangent to it where r = 1, back
    // cone of 33° down to r = 0.2.
    let (rn, rs, big_r, theta, apex) = (2.4f64, 0.1f64, 1.0f64, 33f64.to_radians(), 0.2f64);
    let phi = ((big_r - rs) / (rn - rs)).asin();
    let (cx, cy) = (rn - (rn - rs) * phi.cos(), (rn - rs) * phi.sin());
    let (x1, x2) = (rn * (1.0 - phi.cos()), cx + rs * theta.sin());
    let r2 = cy + rs * theta.cos();
    let x3 = x2 + (r2 - apex) / theta.tan();
    let r = |x: f64| -> f64 {
        if x <= x1 {
            (rn * rn - (rn - x) * (rn - x)).max(0.0).sqrt()
        } else if x <= x2 {
            cy + (rs * rs - (x - cx) * (x - cx)).max(0.0).sqrt()
        } else {
            r2 + (apex - r2) * (x - x2) / (x3 - x2)
        }
    };
    // π∫r²dx by the midpoint rule on a fine grid of each piece.
    let piece = |a: f64, b: f64| -> f64 {
        let n = 20_000;
        (0..n).map(|i| r(a + (b - a) * (i as f64 + 0.5) / n as f64).powi(2)).sum::<f64>() * (b - a) / n as f64
    };
    let body = std::f64::consts::PI * (piece(0.0, x1) + piece(x1, x2) + piece(x2, x3));
    let exact = 16.0 * 8.0 * 8.0 - body;
    for file in ["capsule.ugrid", "capsule.vtu"] {
        let m = read_back(&out_dir.join(file), &report);
        // The body's inscribed polyhedron: the domain is larger than exact by at most a few
        // percent of the body (chordal error at θ = 25°: (1 − cos 12.5°) ≈ 2.4 % of each radius).
        let v = m["volume"].as_f64().unwrap();
        assert!(v > exact && v - exact < 0.05 * body, "{file}: {v} vs {exact} (body {body})");
    }
    let _ = std::fs::remove_dir_all(&out_dir);
}

/// The ripple (`examples/ripple.toml`, paper Fig. 5) in its box: near the ripple's inflection
/// lines two surface triangles are almost coplanar, and the front closed the edge between them
/// with one flat tetrahedron of four boundary nodes (0.03°) that no move or reconnection could
/// mend; the improvement now splits an interior edge under it. Valid as meshio reads it, and no
/// tetrahedron below 12°.
#[test]
fn ripple_volume_grid_has_no_flat_tetrahedra() {
    let (out_dir, report) = mesh_example("ripple", &[]);
    // Stretched 6× along the ripple: shape is judged in the metric, and the edges have the
    // metric's unit length (the issue asks 80 % on stretched cases).
    let q = &report["quality"];
    assert!(q["metric_dihedral"]["min_deg"].as_f64().unwrap() >= 12.0, "{q}");
    assert!(q["metric_edge_length"]["fraction_in_unit_range"].as_f64().unwrap() >= 0.85, "{q}");
    read_back(&out_dir.join("ripple.vtu"), &report);
    let _ = std::fs::remove_dir_all(&out_dir);
}

/// `sourcegrid mesh` on the case `text`, written as `dir/NAME.toml`, on `threads` threads into
/// `dir/NAME-THREADS`: the `.ugrid` written and the report, which must say valid.
fn mesh_text(dir: &std::path::Path, name: &str, text: &str, threads: &str) -> (std::path::PathBuf, serde_json::Value) {
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    let out = dir.join(format!("{name}-{threads}"));
    let o = bin().arg("mesh").arg(&path).args(["--threads", threads]).arg("-o").arg(&out).output().unwrap();
    assert!(o.status.success(), "{name}: {}", String::from_utf8_lossy(&o.stderr));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["valid"], true, "{name}: {report}");
    (out.join(format!("{name}.ugrid")), report)
}

/// `examples/wing-body.toml` at the tests' coarser size.
const WING_BODY_COARSER: [(&str, &str); 4] = [
    ("spacing = [0.15, 0.4]", "spacing = [0.3, 0.8]"),
    ("spacing = 0.12", "spacing = 0.2"),
    ("curvature_angle = 12.0", "curvature_angle = 20.0"),
    ("growth = 0.2", "growth = 0.3"),
];

/// The wing–body's wave direction, (cos 30°, 0, −sin 30°).
fn mach_direction() -> mesh::Vector3 {
    mesh::Vector3::new(30f64.to_radians().cos(), 0.0, -30f64.to_radians().sin())
}

/// x lies within one of the wing–body's three Mach-angle cylinders (radius 1 about the case's
/// segments).
fn in_mach_cylinders(x: &mesh::Point3) -> bool {
    [(0.0, 13.86), (4.0, 17.86), (10.0, 23.86)].iter().any(|&(x0, x1)| {
        let (a, b) = (mesh::Point3::new(x0, 0.0, -1.0), mesh::Point3::new(x1, 0.0, -9.0));
        let ab = b - a;
        let s = ((x - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
        (x - (a + ab * s)).norm() < 1.0
    })
}

/// The gallery's wing–body (`examples/wing-body.toml`, paper Figs. 16–17), coarser (Mach-angle
/// sources 0.3 → 0.8, fuselage 0.2, θ = 20°, Γ = 0.3): valid as meshio reads it, and the
/// symmetry plane's triangles inside the Mach-angle cylinders stretched along the wave
/// direction (cos 30°, 0, −sin 30°) — Fig. 17's triangulation of the symmetry plane.
#[test]
fn wing_body_with_mach_angle_sources() {
    let (out_dir, report) = mesh_example("wing-body", &WING_BODY_COARSER);
    let q = &report["quality"];
    assert!(q["metric_dihedral"]["min_deg"].as_f64().unwrap() >= 10.0, "{q}");
    assert!(q["metric_edge_length"]["fraction_in_unit_range"].as_f64().unwrap() >= 0.85, "{q}");
    read_back(&out_dir.join("wing-body.vtu"), &report);
    // The symmetry plane (tag "symmetry"): triangles whose centroid is within a Mach-angle
    // cylinder (radius 1 about the segments of the case) and the direction of their longest edge.
    let grid = mesh::format::read(&out_dir.join("wing-body.ugrid")).unwrap().surface; // names from the .mapbc
    let symmetry = grid.tags.iter().position(|t| t.name == "symmetry").unwrap() as u32;
    let d = mach_direction();
    let inside = in_mach_cylinders;
    let (mut n, mut along) = (0, 0);
    for (t, tri) in grid.triangles.iter().enumerate() {
        let p = tri.map(|v| grid.points[v as usize]);
        let c = mesh::Point3::from((p[0].coords + p[1].coords + p[2].coords) / 3.0);
        if grid.tag_of[t] != symmetry || !inside(&c) {
            continue;
        }
        n += 1;
        let e = (0..3).map(|k| p[(k + 1) % 3] - p[k]).max_by(|a, b| a.norm().total_cmp(&b.norm())).unwrap();
        if e.dot(&d).abs() > 30f64.to_radians().cos() * e.norm() {
            along += 1;
        }
    }
    assert!(n > 100, "{n} symmetry-plane triangles in the Mach-angle sources");
    assert!(along as f64 >= 0.8 * n as f64, "{along} of {n} along the Mach direction");
    let _ = std::fs::remove_dir_all(&out_dir);
}

/// The wing–body at the paper's own ratio, 20 (the test's coarser sizes as above): the surface
/// grid and the front are made with the sources' stretching held to 8 (`FRONT_RATIO`), at
/// which the front closes, and the adaptation takes the tetrahedra to the whole field. Valid as
/// meshio reads it, ≥ 85 % unit edges in the ratio-20 metric, and the tetrahedra inside the
/// Mach-angle cylinders stretched beyond what a grid of ratio 8 holds: the 90th percentile of
/// their extent along the wave direction over their extent across it above 10 (at ratio 8 it
/// is 7.6; a tetrahedron regular in the metric of ratio ρ has 0.71–1.41 ρ, as each extent of a
/// regular tetrahedron lies within [1/√2, 1] of its edge).
#[test]
fn wing_body_at_the_papers_ratio_of_20() {
    let edits: Vec<(&str, &str)> = WING_BODY_COARSER.into_iter().chain([("ratio = 8.0", "ratio = 20.0")]).collect();
    let (out_dir, report) = mesh_example_in("wing-body-ratio20", "wing-body", &edits);
    let q = &report["quality"];
    assert!(q["metric_edge_length"]["fraction_in_unit_range"].as_f64().unwrap() >= 0.85, "{q}");
    read_back(&out_dir.join("wing-body.vtu"), &report);
    let grid = mesh::format::read(&out_dir.join("wing-body.ugrid")).unwrap();
    let d = mach_direction();
    let (e2, e3) = (mesh::Vector3::y(), d.cross(&mesh::Vector3::y()));
    let mut ratios: Vec<f64> = (0..grid.tets.len())
        .filter_map(|t| {
            let p = grid.tet_points(t);
            let c = mesh::Point3::from((p[0].coords + p[1].coords + p[2].coords + p[3].coords) / 4.0);
            let inside = in_mach_cylinders(&c);
            let extent = |v: &mesh::Vector3| {
                let x = p.map(|q| q.coords.dot(v));
                x.iter().copied().fold(f64::NEG_INFINITY, f64::max) - x.iter().copied().fold(f64::INFINITY, f64::min)
            };
            inside.then(|| extent(&d) / extent(&e2).max(extent(&e3)))
        })
        .collect();
    assert!(ratios.len() > 500, "{} tetrahedra in the Mach-angle sources", ratios.len());
    ratios.sort_by(f64::total_cmp);
    let p90 = ratios[ratios.len() * 9 / 10];
    assert!(p90 > 10.0, "90th percentile of the stretching in the Mach-angle sources: {p90}");
    // The boundary follows: the symmetry plane's nodes inside faces were merged along it, and
    // the file's boundary is the reported surface grid.
    assert!(report["improve"]["boundary_collapses"].as_u64().unwrap() > 0, "{}", report["improve"]);
    assert_eq!(report["triangles"].as_u64().unwrap() as usize, grid.surface.triangles.len());
    let s = &grid.surface;
    let mut edges: Vec<(u32, u32)> = s
        .triangles
        .iter()
        .filter(|t| {
            let q = t.map(|v| s.points[v as usize]);
            q.iter().all(|p| p.y.abs() < 1e-9)
                && in_mach_cylinders(&mesh::Point3::from((q[0].coords + q[1].coords + q[2].coords) / 3.0))
        })
        .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
        .map(|(a, b)| (a.min(b), a.max(b)))
        .collect();
    edges.sort_unstable();
    edges.dedup();
    let lengths = metric_lengths(&out_dir.join("wing-body.toml"), &s.points, &edges);
    let short = lengths.iter().filter(|&&l| l < std::f64::consts::FRAC_1_SQRT_2).count() as f64 / lengths.len() as f64;
    // The surface grid at ratio 8 has 61 % of them short in the ratio-20 field; 24 % when written.
    assert!(lengths.len() > 100 && short < 0.4, "{} edges, {short} short", lengths.len());
}

/// The metric lengths of `edges` in a case's field, from `sourcegrid size` at their middles
/// (the metric there: m11, m12, m13, m22, m23, m33).
fn metric_lengths(case: &std::path::Path, points: &[mesh::Point3], edges: &[(u32, u32)]) -> Vec<f64> {
    let csv = case.with_extension("middles.csv");
    let mut text = String::from("x,y,z\n");
    for &(a, b) in edges {
        let m = nalgebra::center(&points[a as usize], &points[b as usize]);
        text += &format!("{:e},{:e},{:e}\n", m.x, m.y, m.z);
    }
    std::fs::write(&csv, text).unwrap();
    let out = bin().arg("size").arg(case).arg("--points").arg(&csv).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    text.lines()
        .skip(1)
        .zip(edges)
        .map(|(line, &(a, b))| {
            let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
            let m = nalgebra::Matrix3::new(v[8], v[9], v[10], v[9], v[11], v[12], v[10], v[12], v[13]);
            let e = points[b as usize] - points[a as usize];
            e.dot(&(m * e)).sqrt()
        })
        .collect()
}

/// The least and the greatest dihedral angle of a tetrahedron, degrees, from its coordinates
/// alone: at edge ij the angle between the other two nodes projected on the plane normal to it.
fn dihedral_range(p: &[mesh::Point3; 4]) -> (f64, f64) {
    let (mut lo, mut hi) = (180.0f64, 0.0f64);
    for (i, j, k, l) in [(0, 1, 2, 3), (0, 2, 1, 3), (0, 3, 1, 2), (1, 2, 0, 3), (1, 3, 0, 2), (2, 3, 0, 1)] {
        let e = (p[j] - p[i]).normalize();
        let off = |m: usize| {
            let r = p[m] - p[i];
            r - e * e.dot(&r)
        };
        let (u, w) = (off(k), off(l));
        let a = (u.dot(&w) / (u.norm() * w.norm())).clamp(-1.0, 1.0).acos().to_degrees();
        lo = lo.min(a);
        hi = hi.max(a);
    }
    (lo, hi)
}

/// `[volume] min_dihedral`: the tetrahedra below the user's bound after the improvement are
/// worked on again. Sphere-in-box at a coarse size with a bound of 27°, above what the
/// improvement reaches by itself: the grid stays valid, the report's counts before and after
/// are those of the grid made without the bound and of the grid made with it (counted here
/// from the files' coordinates: least dihedral below the bound or greatest above 180° less
/// it), and most of them are raised.
#[test]
fn a_dihedral_bound_raises_the_tetrahedra_below_it() {
    let dir = testdata::Scratch::new("dihedral-bound");
    let case = |bound: &str| {
        format!(
            "[geometry]\nfarfield = {{ kind = \"box\", min = [-4, -4, -4], max = [4, 4, 4], tag = \"farfield\" }}\n\
             [[geometry.primitive]]\nkind = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1.0\ntag = \"sphere\"\n\
             [sizing]\ngrowth = 0.3\nmin_spacing = 0.01\nmax_spacing = 1.0\n\
             [[source]]\nkind = \"surface\"\nfaces = \"sphere\"\nspacing = 0.1\n{bound}\n[output]\nformats = [\"ugrid\"]\n"
        )
    };
    let bound = 27.0;
    let run = |name: &str, text: &str| -> (usize, serde_json::Value) {
        let (grid, report) = mesh_text(&dir, name, text, "2");
        let grid = mesh::format::read(&grid).unwrap();
        let below = (0..grid.tets.len())
            .filter(|&t| {
                let (lo, hi) = dihedral_range(&grid.tet_points(t));
                lo < bound || hi > 180.0 - bound
            })
            .count();
        (below, report)
    };
    let (before, _) = run("free", &case(""));
    let (after, report) = run("bound", &case(&format!("[volume]\nmin_dihedral = {bound}")));
    let b = &report["improve"]["dihedral_bound"];
    assert_eq!(b["bound_deg"].as_f64(), Some(bound), "{b}");
    assert!(before > 10, "{before} tetrahedra below {bound}° without the bound");
    assert_eq!(b["below_before"].as_u64(), Some(before as u64), "{b}");
    assert!(after.abs_diff(b["below_after"].as_u64().unwrap() as usize) <= 1, "{after} counted, {b}");
    assert!(after * 3 < before, "{after} of {before} left below {bound}°");
}

/// Paper Fig. 10 at a small size (`docs/cases/fig10-cone-*.toml` with twice the spacing): a
/// conical source in free space, isotropic and stretched tangentially 8×. The stretched grid
/// is adapted to the metric: valid, ≥ 85 % unit edges (the issue asks 80 % on stretched cases),
/// least dihedral ≥ 15° in the metric, several times fewer tetrahedra than the isotropic grid at
/// the same primary spacing (the paper: 8.4×), within 15 % of what `estimate` predicts; and
/// the same bytes on one thread and two.
#[test]
fn a_stretched_cone_source_in_free_space() {
    let dir = testdata::Scratch::new("fig10");
    let case = |stretch: &str| {
        format!(
            "[geometry]\nfarfield = {{ kind = \"box\", min = [-3, -5, -5], max = [15, 5, 5], tag = \"farfield\" }}\n\
             [sizing]\ngrowth = 0.2\nmin_spacing = 0.02\nmax_spacing = 3.0\n\
             [[source]]\nkind = \"cone\"\nend1 = [0, 0, 0]\nend2 = [10, 0, 0]\nradius = [0.3, 2.5]\n\
             spacing = [0.16, 0.6]\n{stretch}\n[output]\nformats = [\"ugrid\"]\n"
        )
    };
    let run = |name: &str, text: &str, threads: &str| mesh_text(&dir, name, text, threads);
    let (_, iso) = run("iso", &case(""), "1");
    let stretched = case("stretch = { ratio = 8.0, mode = \"tangential\" }");
    let (one, r) = run("tangential", &stretched, "1");
    let (two, _) = run("tangential", &stretched, "2");
    assert!(std::fs::read(&one).unwrap() == std::fs::read(&two).unwrap(), "1 and 2 threads differ");
    let q = &r["quality"];
    assert!(q["metric_edge_length"]["fraction_in_unit_range"].as_f64().unwrap() >= 0.85, "{q}");
    assert!(q["metric_dihedral"]["min_deg"].as_f64().unwrap() >= 15.0, "{q}");
    let (n_iso, n) = (iso["tetrahedra"].as_f64().unwrap(), r["tetrahedra"].as_f64().unwrap());
    assert!(n_iso >= 4.0 * n, "{n_iso} isotropic against {n} stretched");
    let est = bin().arg("estimate").arg(dir.join("tangential.toml")).output().unwrap();
    let est: serde_json::Value = serde_json::from_slice(&est.stdout).unwrap();
    let predicted = est["tetrahedra"].as_f64().unwrap();
    assert!((n - predicted).abs() <= 0.15 * n, "{n} made, {predicted} predicted");
    read_back(&one, &r);
    // A cut through the stretched grid coloured in the case's metric is brighter (larger least
    // dihedral angles: viridis's green rises with the value) than the same cut coloured by the
    // model-space angles of its needles.
    let green = |extra: &[&std::ffi::OsStr], name: &str| {
        let png = dir.join(name);
        let out = bin().arg("render").arg(&one).args(extra).args(["--cut", "z=0.01", "-o"]).arg(&png).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let pix = tiny_skia::Pixmap::load_png(&png).unwrap();
        let inked: Vec<u32> = pix
            .pixels()
            .iter()
            .filter(|p| {
                let white = p.red() > 250 && p.green() > 250 && p.blue() > 250;
                let stroke = p.red() < 40 && p.green() < 50 && p.blue() < 75; // edges, text
                !white && !stroke
            })
            .map(|p| p.green() as u32)
            .collect();
        assert!(inked.len() > 10_000, "{name}: {} coloured pixels", inked.len());
        inked.iter().sum::<u32>() as f64 / inked.len() as f64
    };
    let case_file = dir.join("tangential.toml");
    let in_metric = green(&["--case".as_ref(), case_file.as_os_str()], "metric.png");
    let in_model = green(&[], "model.png");
    assert!(in_metric > in_model + 20.0, "mean green {in_metric} in the metric, {in_model} in the model");
}

/// A case made for none of the examples (issue #5's check on unseen geometry): a torus whose
/// axis is skewed, a cone standing in its hole along the same axis with a tip of radius 0.1,
/// a sphere far field and a hollow sphere source. Before the closure's places stopped growing
/// with their cavities (`generate::PLACE_RADIUS`), the front re-opened one place ever wider
/// here — cavities of 190 000 tetrahedra — and stopped near the cone's tip. Valid as meshio
/// reads it, and the volume that of the sphere minus the torus and the cone.
/// The repository's file `path` with `edits` applied (each must apply, so that a changed case
/// fails here, not silently).
fn edited(path: &str, edits: &[(&str, &str)]) -> String {
    let mut text = std::fs::read_to_string(root().join(path)).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "{path} no longer has `{from}`");
        text = text.replace(from, to);
    }
    text
}

/// Stretched sources made for none of the examples, at twice their spacing
/// (`docs/cases/wake-cone-ratio40.toml`, `docs/cases/torus-circumferential.toml`): a wake cone
/// stretched 40× behind a sphere with an isotropic cylinder ending inside it, where the
/// smooth weights of eq. (6) blend the ratio from 1 to 40; and a torus inside a cylinder
/// stretched around its axis. Both valid with a least metric dihedral angle ≥ 10°, and
/// `estimate` within 15 % of the tetrahedra made (by the stretched fit, which neither case
/// is in).
#[test]
fn stretched_sources_made_for_no_example() {
    let dir = testdata::Scratch::new("stretched-elsewhere");
    let coarser = [("curvature_angle = 15.0", "curvature_angle = 25.0")];
    let wake = edited(
        "docs/cases/wake-cone-ratio40.toml",
        &[coarser[0], ("spacing = 0.08", "spacing = 0.16"), ("spacing = [0.05, 0.3]", "spacing = [0.1, 0.6]")],
    );
    let torus = edited(
        "docs/cases/torus-circumferential.toml",
        &[coarser[0], ("spacing = 0.15", "spacing = 0.3"), ("ratio = 6.0", "ratio = 3.5")],
    );
    for (name, text, unit) in [("wake", wake, 0.78), ("torus", torus, 0.9)] {
        let (_, r) = mesh_text(&dir, name, &text, "2");
        let q = &r["quality"];
        assert!(q["metric_dihedral"]["min_deg"].as_f64().unwrap() >= 10.0, "{name}: {q}");
        assert!(q["metric_edge_length"]["fraction_in_unit_range"].as_f64().unwrap() >= unit, "{name}: {q}");
        let est = bin().arg("estimate").arg(dir.join(format!("{name}.toml"))).output().unwrap();
        let predicted =
            serde_json::from_slice::<serde_json::Value>(&est.stdout).unwrap()["tetrahedra"].as_f64().unwrap();
        let made = r["tetrahedra"].as_f64().unwrap();
        assert!((made - predicted).abs() <= 0.15 * made, "{name}: {made} made, {predicted} predicted");
    }
}

#[test]
fn a_cone_in_a_skewed_torus_closes() {
    let dir = testdata::Scratch::new("cone-in-torus");
    let case = dir.join("cone-in-torus.toml");
    std::fs::write(
        &case,
        "[geometry]\nfarfield = { kind = \"sphere\", center = [0, 0, 0], radius = 6.0, tag = \"farfield\" }\n\
         [[geometry.primitive]]\nkind = \"torus\"\ncenter = [0.3, -0.2, 0.1]\naxis = [1, 2, 3]\n\
         major_radius = 1.5\nminor_radius = 0.25\ntag = \"ring\"\n\
         [[geometry.primitive]]\nkind = \"cone\"\nend1 = [0.3, -0.2, 0.1]\nend2 = [1.3, 1.8, 3.1]\n\
         radius = [0.6, 0.1]\ntag = \"cone\"\n\
         [sizing]\ngrowth = 0.25\nmin_spacing = 0.005\nmax_spacing = 1.0\n\
         [[source]]\nkind = \"surface\"\nfaces = \"all\"\ncurvature_angle = 12.0\n\
         [[source]]\nkind = \"sphere\"\ncenter = [0, 0, 0]\nradius = 3.0\ninner_radius = 2.5\nspacing = 0.2\n\
         [output]\nformats = [\"ugrid\"]\n",
    )
    .unwrap();
    let out = bin().arg("mesh").arg(&case).arg("-o").arg(&dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["valid"], true, "{report}");
    assert!(report["quality"]["min_dihedral_deg"].as_f64().unwrap() >= 15.0, "{report}");
    let m = read_back(&dir.join("cone-in-torus.ugrid"), &report);
    // Sphere 4/3 π 6³, torus 2π² R r², cone (π/3) L (r₁² + r₁r₂ + r₂²) with L = √14; the
    // chords of the curved surfaces cut a little off the sphere (edges up to about 1 on radius
    // 6: a loss of about 3ρ²/4R² ≈ 0.7 % for triangles of circumradius ρ ≈ 0.6) and add to
    // the bodies.
    let pi = std::f64::consts::PI;
    let exact = 4.0 / 3.0 * pi * 216.0 - 2.0 * pi * pi * 1.5 * 0.0625 - pi / 3.0 * 14f64.sqrt() * (0.36 + 0.06 + 0.01);
    let volume = m["volume"].as_f64().unwrap();
    assert!((volume - exact).abs() < 0.015 * exact, "volume {volume}, exact {exact}");
}

#[test]
fn the_step_hemisphere_cylinder_meshes_to_a_valid_grid() {
    // `examples/hemisphere-cylinder.toml` on the UGAWG STEP file: a body on the symmetry plane
    // inside a far-field quarter sphere of radius 100, closed by an outflow plane.
    let out_dir = testdata::Scratch::new("step-hc");
    let step = testdata::cad("hemisph-cyl.stp");
    let text = std::fs::read_to_string(root().join("examples/hemisphere-cylinder.toml")).unwrap();
    assert!(text.contains("\"../cad/hemisph-cyl.stp\""), "the example's geometry line changed");
    let case = out_dir.join("hc.toml");
    std::fs::write(&case, text.replace("\"../cad/hemisph-cyl.stp\"", &format!("{:?}", step.display().to_string())))
        .unwrap();
    let out = bin().arg("mesh").arg(&case).arg("-o").arg(&out_dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["valid"], true, "{}", report["defects"]);
    assert!(report["quality"]["min_dihedral_deg"].as_f64().unwrap() >= 15.0, "{}", report["quality"]);
    for file in ["hc.ugrid", "hc.su2"] {
        let c = read_back(&out_dir.join(file), &report);
        let tags: Vec<&str> = c["tags"].as_array().unwrap().iter().map(|t| t["name"].as_str().unwrap()).collect();
        for want in ["body", "farfield", "symmetry", "outflow"] {
            assert!(tags.contains(&want), "{file}: tags {tags:?}");
        }
        // The domain (Open CASCADE's solid volume) less what the far field's chords cut off,
        // at most h²/4R per unit of its area with h ≤ √2·20 and R = 100.
        let v = c["volume"].as_f64().unwrap();
        let exact = testdata::reference("hemisph-cyl.stp").solid_volumes[0];
        let chordal = 800.0 / 400.0 * 31415.9;
        assert!(v < exact && exact - v < chordal, "{file}: {v} vs {exact} ± {chordal}");
    }
}

/// The M6 as STEP and as IGES, meshed by one case with curvature sources only (issue #28): the
/// blunt trailing edge's base, 0.0032–0.0057 wide, is sized by its width (`[sizing] proximity`,
/// on by default), so both grids are valid with no surface angle and no dihedral angle below
/// 10° (1.5° and 5.8° on the base's needles without it). Their surface grids agree within 3 %:
/// the models are one (tests/step.rs in the geometry crate), but the thin faces' sources sit on
/// each file's surfaces, parameterised differently (2.5 % apart on this case; the far field's
/// default curvature sizing, off here, parts them further); the tetrahedra within 5 % (4.1 %):
/// the volume front's count moves by 2.4 % on this case when the growth moves by 1e-5, so no
/// closer agreement of two models can be seen in it.
#[test]
fn the_m6_as_step_and_as_iges_mesh_alike() {
    let dir = testdata::Scratch::new("m6-step-iges");
    let mut counts = Vec::new();
    for file in ["onera-m6-sharp-te.stp", "onera-m6-sharp-te.igs"] {
        let case = dir.join(format!("{file}.toml"));
        std::fs::write(
            &case,
            format!(
                "[geometry]\nfile = {:?}\n[sizing]\ngrowth = 0.5\nmin_spacing = 0.0005\nmax_spacing = 40.0\ncurvature = false\n\
                 [[source]]\nkind = \"surface\"\nfaces = [3, 4, 5, 6, 7, 8, 9, 10, 11, 12]\ncurvature_angle = 40.0\n",
                testdata::cad(file).display().to_string()
            ),
        )
        .unwrap();
        let out_dir = dir.join(file.replace('.', "-"));
        let out = bin().arg("mesh").arg(&case).arg("-o").arg(&out_dir).output().unwrap();
        assert!(out.status.success(), "{file}: {}", String::from_utf8_lossy(&out.stderr));
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out_dir.join("report.json")).unwrap()).unwrap();
        assert_eq!(report["valid"], true, "{file}: {}", report["defects"]);
        let q = &report["quality"];
        assert!(q["min_angle_deg"].as_f64().unwrap() >= 10.0, "{file}: {q}");
        assert!(q["min_dihedral_deg"].as_f64().unwrap() >= 10.0, "{file}: {q}");
        counts.push((report["triangles"].as_f64().unwrap(), report["tetrahedra"].as_f64().unwrap()));
    }
    let change = |a: f64, b: f64| (a - b).abs() / b;
    let ((ts, vs), (ti, vi)) = (counts[0], counts[1]);
    assert!(change(ts, ti) < 0.03, "triangles: STEP {ts}, IGES {ti}");
    assert!(change(vs, vi) < 0.05, "tetrahedra: STEP {vs}, IGES {vi}");
}

/// The M6 with every default sizing turned off: Δs_min = Δs_max/100 leaves the 0.0005-wide
/// blunt base in needles of 0.06°, the front cannot close round the tip's trailing edge, and
/// closure by recovery (the Delaunay kernel with the faces recovered, docs/volume.md) fills the
/// place: a valid grid whose boundary is the surface grid, where the front alone stopped with an
/// internal error after 24 re-opened cavities.
#[test]
fn needles_at_the_m6_tip_are_closed_by_recovery() {
    let dir = testdata::Scratch::new("m6-needles");
    let case = dir.join("case.toml");
    std::fs::write(
        &case,
        format!(
            "[geometry]\nfile = {:?}\n[sizing]\nproximity = false\ncurvature = false\n",
            testdata::cad("onera-m6-sharp-te.igs").display().to_string()
        ),
    )
    .unwrap();
    let out = bin().arg("mesh").arg(&case).arg("-o").arg(dir.join("out")).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/report.json")).unwrap()).unwrap();
    assert_eq!(report["valid"], true, "{}", report["defects"]);
    let q = &report["quality"];
    assert!(q["min_angle_deg"].as_f64().unwrap() < 0.1, "the surface has its needles: {q}");
    assert!(report["front"]["recovered"].as_u64().unwrap() >= 1, "{}", report["front"]);
}

/// A full cylinder whose side face closes through its seam edge, inside a box: as one STEP file
/// (cad/seam-cylinder-in-box.stp); as the cylinder alone in its file with the box a far field
/// of the case; and inside a box and a sphere placed round it by `size`. Each a valid grid of
/// the far field less the cylinder, its volume above the exact one by at most the chords' cut of
/// the cylinder (24 or more sides at θ = 15°: 1.2 %), below it by the sphere's chords.
#[test]
fn a_step_cylinder_with_a_seam_edge_meshes_to_a_valid_grid() {
    let out_dir = testdata::Scratch::new("step-seam");
    let text = std::fs::read_to_string(testdata::cad("seam-cylinder-in-box.stp")).unwrap();
    // The cylinder alone: the box's solid and shell taken out of the file.
    let alone: String = text
        .lines()
        .filter(|l| !(l.contains("MANIFOLD_SOLID_BREP('',#") || l.contains("CLOSED_SHELL")) || l.contains("#61"))
        .map(|l| format!("{l}\n"))
        .collect();
    let alone = alone.replace("(#62,#212)", "(#62)");
    assert!(!alone.contains("#211=") && alone.contains("(#62)"), "cad/seam-cylinder-in-box.stp changed");
    std::fs::write(out_dir.join("cylinder.stp"), &alone).unwrap();
    let sizing = "[[geometry.tag]]\nfaces = [1, 2, 3]\nname = \"body\"\nbc = 4000\n[sizing]\ngrowth = 0.5\nmin_spacing = 0.1\nmax_spacing = 4.0\n[[source]]\nkind = \"surface\"\nfaces = \"body\"\ncurvature_angle = 15.0\n";
    let cylinder = std::f64::consts::PI * 4.0 * 3.0;
    // The case, and the domain's exact volume and how far above it the grid's may be: the
    // cylinder's chords (1.2 % of it); for the sphere far field also its own chords, h²/4R of
    // its area per unit (h ≤ √2·4, R = 20).
    let far = |farfield: &str| format!("[geometry]\nfile = \"cylinder.stp\"\nfarfield = {farfield}\n{sizing}");
    // `size` counts from the bodies' box as `inspect` gives it (their control nets', which hold
    // them: the cylinder's patch reaches 2 % past its faces).
    let inspect = bin().arg("inspect").arg(out_dir.join("cylinder.stp")).output().unwrap();
    let model: serde_json::Value = serde_json::from_slice(&inspect.stdout).unwrap();
    let (lo, hi) = (&model["bbox"]["min"], &model["bbox"]["max"]);
    let extent = (0..3).map(|k| hi[k].as_f64().unwrap() - lo[k].as_f64().unwrap()).fold(0.0, f64::max);
    assert!((extent - 4.0).abs() < 0.2, "extent {extent}");
    let (half, radius) = (2.0 * extent, 5.0 * extent);
    let sphere_chords = 32.0 / (4.0 * radius) * 4.0 * std::f64::consts::PI * radius * radius;
    let cases = [
        (
            format!(
                "[geometry]\nfile = {:?}\n{sizing}",
                testdata::cad("seam-cylinder-in-box.stp").display().to_string()
            ),
            8000.0 - cylinder,
            0.0,
        ),
        (far("{ kind = \"box\", min = [-10, -10, -10], max = [10, 10, 10] }"), 8000.0 - cylinder, 0.0),
        // Placed by size round the cylinder's box: half-width 2 × its extent, radius 5 ×.
        (far("{ kind = \"box\", size = 2 }"), (2.0 * half).powi(3) - cylinder, 0.0),
        (
            far("{ kind = \"sphere\", size = 5 }"),
            4.0 / 3.0 * std::f64::consts::PI * radius.powi(3) - cylinder,
            sphere_chords,
        ),
    ];
    for (k, (text, exact, below)) in cases.iter().enumerate() {
        let case = out_dir.join(format!("seam{k}.toml"));
        std::fs::write(&case, text).unwrap();
        let out = bin().arg("mesh").arg(&case).arg("-o").arg(&out_dir).output().unwrap();
        assert!(out.status.success(), "case {k}: {}", String::from_utf8_lossy(&out.stderr));
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out_dir.join("report.json")).unwrap()).unwrap();
        assert_eq!(report["valid"], true, "case {k}: {}", report["defects"]);
        let c = read_back(&out_dir.join(format!("seam{k}.ugrid")), &report);
        let v = c["volume"].as_f64().unwrap();
        assert!(v > exact - below && v - exact < 0.012 * cylinder, "case {k}: volume {v} against {exact}");
        let tags: Vec<&str> = c["tags"].as_array().unwrap().iter().map(|t| t["name"].as_str().unwrap()).collect();
        assert!(tags.contains(&"body"), "case {k}: tags {tags:?}");
    }
}

/// Two spheres of radius 0.5 whose closest points are 1e-3 apart, along a direction off the
/// spheres' parameter lines, meshed with a minimal case (the bodies and a far field): `[sizing]
/// proximity` finds the gap, gives it two cells across (grid nodes strictly inside it at the
/// contact, where one flat tetrahedron would otherwise span it) and the grid has no tetrahedron
/// below 10°.
#[test]
fn two_spheres_a_thousandth_apart_get_two_cells_across_their_gap() {
    let dir = testdata::Scratch::new("gap-spheres");
    let d = mesh::Vector3::new(1.0, 0.37, 0.21).normalize();
    let c2 = mesh::Point3::origin() + d * 1.001;
    let text = format!(
        "[geometry]\nfarfield = {{ kind = \"box\", min = [-3, -3, -3], max = [4, 4, 4], tag = \"farfield\" }}\n\
         [[geometry.primitive]]\nkind = \"sphere\"\ncenter = [0, 0, 0]\nradius = 0.5\ntag = \"a\"\n\
         [[geometry.primitive]]\nkind = \"sphere\"\ncenter = [{}, {}, {}]\nradius = 0.5\ntag = \"b\"\n",
        c2.x, c2.y, c2.z
    );
    let path = dir.join("gap.toml");
    std::fs::write(&path, text).unwrap();
    let out = dir.join("out");
    let o = bin().arg("mesh").arg(&path).arg("-o").arg(&out).output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(stderr.contains("2 face(s) sized by the gap"), "{stderr}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["valid"], true);
    let dihedral = report["quality"]["min_dihedral_deg"].as_f64().unwrap();
    assert!(dihedral >= 10.0, "least dihedral {dihedral}°");
    let grid = mesh::format::read(&out.join("gap.ugrid")).unwrap();
    let contact = mesh::Point3::origin() + d * 0.5005;
    let inside = grid.surface.points.iter().filter(|x| {
        let (da, db) = ((*x - mesh::Point3::origin()).norm() - 0.5, (*x - c2).norm() - 0.5);
        da > 1e-4 && db > 1e-4 && da + db < 1.1e-3 && (*x - contact).norm() < 0.01
    });
    assert!(inside.count() >= 1, "no node inside the gap at the contact");
}
