//! `sourcegrid size` as SPEC §5 states it: the CSV header and columns, values against
//! hand-computed ones, the order of millions of rows kept through parallel blocks, and bad
//! points files or sources answered with exit status 2 naming the file and line.

use std::path::PathBuf;
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_sourcegrid"))
}

fn dir(name: &str) -> testdata::Scratch {
    testdata::Scratch::new(&format!("size-{name}"))
}

const HEADER: &str = "x,y,z,spacing,secondary_spacing,dx,dy,dz,m11,m12,m13,m22,m23,m33";

/// A box far field with a point, a line and a cylinder source; Γ = 0.1, Ω = 0.
const CASE: &str = r#"
[geometry]
farfield = { kind = "box", min = [-20, -20, -20], max = [20, 20, 20] }

[sizing]
growth = 0.1
min_spacing = 0.001
max_spacing = 2.0

[[source]]
kind = "point"
center = [10, 10, 10]
spacing = 0.05

[[source]]
kind = "line"
a = [-10, 0, 0]
b = [-10, 0, 10]
spacing = [0.1, 0.3]
strength = [1.0, 2.0]

[[source]]
kind = "cylinder"
end1 = [0, -10, 0]
end2 = [0, -10, 10]
radius = 1.0
spacing = 0.2
stretch = { ratio = 4.0, mode = "axial" }
"#;

fn run(case: &str, points: &str, extra: &[&str], name: &str) -> (Output, PathBuf) {
    let d = dir(name);
    let c = d.join("case.toml");
    std::fs::write(&c, case).unwrap();
    let p = d.join("points.csv");
    std::fs::write(&p, points).unwrap();
    let out = bin().arg("size").arg(&c).arg("--points").arg(&p).args(extra).output().unwrap();
    (out, p)
}

fn rows(out: &Output) -> Vec<Vec<f64>> {
    let text = String::from_utf8(out.stdout.clone()).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(HEADER));
    lines.map(|l| l.split(',').map(|v| v.parse::<f64>().unwrap()).collect()).collect()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs().max(1.0)
}

#[test]
fn values_and_columns() {
    // Far from the stretched cylinder the inverse-distance weights dilute its ratio; at its axis
    // (r = 0) it decides alone with the paper's weights.
    let paper = CASE.replace("max_spacing = 2.0", "max_spacing = 2.0\nstretch_weights = \"paper\"");
    let (out, _) = run(&paper, "x,y,z\n10,10,13\n-10,3,14\n0,-10,5\n", &[], "values");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r = rows(&out);
    assert_eq!(r.len(), 3);
    assert!(r.iter().all(|row| row.len() == 14));
    // (10,10,13): nearest is the point source, r = 3: 0.05 + 0.3.
    assert!(close(r[0][3], 0.35), "{:?}", r[0]);
    // (−10,3,14): beyond end B of the line, r = 5: 0.3 + 0.1·5/2 = 0.55.
    assert!(close(r[1][3], 0.55), "{:?}", r[1]);
    // On the cylinder's axis: h = 0.2, H = 0.8 along z; M = diag(25, 25, 1/0.64).
    let c = &r[2];
    assert!(close(c[3], 0.2) && close(c[4], 0.8), "{c:?}");
    assert_eq!((c[5], c[6], c[7]), (0.0, 0.0, 1.0));
    assert!(close(c[8], 25.0) && close(c[11], 25.0) && close(c[13], 1.0 / 0.64));
    assert!(c[9] == 0.0 && c[10] == 0.0 && c[12] == 0.0);
    // The point source's row: the cylinder (r ≈ 20.7) still votes: ratio between 1 and 4.
    assert!(r[0][4] > r[0][3] && r[0][4] < 4.0 * r[0][3]);
}

#[test]
fn the_smooth_weights_blend_every_source_by_distance_plus_spacing() {
    // On the cylinder's axis at (0, −10, 5) (the default weights): w = 1/(0 + 0.2) for the
    // cylinder (ρ = 4), 1/(√525 + 0.05) for the point source and 1/(√200 + 0.2) for the line
    // (its foot at t = ½, Δs₀ = 0.2 there), both isotropic: ρ̄ = (5·4 + w₂ + w₃)/(5 + w₂ + w₃).
    let (out, _) = run(CASE, "x,y,z\n0,-10,5\n", &[], "smooth");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let c = &rows(&out)[0];
    let (w2, w3) = (1.0 / (525f64.sqrt() + 0.05), 1.0 / (200f64.sqrt() + 0.2));
    let rho = (5.0 * 4.0 + w2 + w3) / (5.0 + w2 + w3);
    assert!(close(c[3], 0.2) && close(c[4], 0.2 * rho), "{c:?} vs ρ̄ = {rho}");
    assert_eq!((c[5], c[6], c[7]), (0.0, 0.0, 1.0));
    // A value other than the two is refused at its line.
    let bad = CASE.replace("max_spacing = 2.0", "max_spacing = 2.0\nstretch_weights = \"inverse\"");
    let (out, _) = run(&bad, "x,y,z\n0,0,0\n", &[], "bad-weights");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("case.toml:9") && err.contains("sizing.stretch_weights") && err.contains("\"smooth\""),
        "{err}"
    );
}

#[test]
fn many_points_keep_their_order() {
    // More rows than one parallel block (65 536): the output follows the input.
    let n = 150_000;
    let mut text = String::with_capacity(n * 20);
    for k in 0..n {
        text.push_str(&format!("{},{},{}\n", k as f64 * 1e-4 - 7.0, 0.5, -1.25));
    }
    let (out, _) = run(CASE, &text, &[], "order");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r = rows(&out);
    assert_eq!(r.len(), n);
    for (k, row) in r.iter().enumerate() {
        assert_eq!(row[0], k as f64 * 1e-4 - 7.0);
    }
}

fn refused(points: &str, line: usize, want: &str, name: &str) {
    let (out, p) = run(CASE, points, &[], name);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains(&format!("{}:{line}:", p.display())), "{err}");
    assert!(err.contains(want), "{err}");
    assert!(out.stdout.is_empty(), "nothing may be written for a bad points file");
}

#[test]
fn bad_points_are_refused_before_anything_is_written() {
    refused("x,y,z\n1,2,3\n1,2\n", 3, "three numbers", "short");
    refused("1,2,3\n4,abc,6\n", 2, "`abc` is not a finite number (y coordinate)", "garbled");
    refused("1,2,3\n4,5,nan\n", 2, "(z coordinate)", "nan");
    refused("1,2,3,4\n", 1, "found 4 field(s)", "long");
    let (out, _) = run(CASE, "\u{feff}\u{0}\u{1}", &[], "binary");
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn sources_the_field_cannot_take_are_bad_input() {
    let case = CASE.replace("mode = \"axial\"", "mode = \"spiral\"");
    let (out, _) = run(&case, "0,0,0\n", &[], "mode");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("source[3].stretch.mode"));
    // A surface source on a face that does not exist.
    let case = format!("{CASE}\n[[source]]\nkind = \"surface\"\nfaces = [7]\n");
    let (out, _) = run(&case, "0,0,0\n", &[], "face");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("face 7 does not exist"), "{err}");
}

#[test]
fn bounding_box_modes_on_a_surface_source() {
    let case = r#"
[geometry]
[[geometry.primitive]]
kind = "sphere"
center = [0, 0, 0]
radius = 1.0

[sizing]
growth = 0.2
min_spacing = 0.001
max_spacing = 5.0

[[source]]
kind = "surface"
faces = "all"
curvature_angle = 15.0
"#;
    // Curvature: Δs₀ = 2 sin(7.5°) on the unit sphere; at distance 2 from it: + 0.4.
    let expected = 2.0 * 7.5f64.to_radians().sin() + 0.2 * 2.0;
    for mode in ["direct", "footpoint", "paper"] {
        let (out, _) = run(case, "3,0,0\n0,0,-3\n", &["--bbox", mode], &format!("bbox-{mode}"));
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let r = rows(&out);
        let tol = if mode == "paper" { 0.05 } else { 2e-3 };
        for row in &r {
            assert!((row[3] - expected).abs() <= tol * expected, "{mode}: {} vs {expected}", row[3]);
        }
    }
}

#[test]
fn render_draws_the_field_on_a_cut_and_along_a_line() {
    let d = dir("render");
    let c = d.join("case.toml");
    std::fs::write(&c, CASE).unwrap();
    for (args, name) in
        [(vec!["--cut", "z=5", "--field", "spacing"], "cut.png"), (vec!["--line=-10,0,0:10,0,10"], "line.png")]
    {
        let png = d.join(name);
        let out = bin().arg("render").arg(&c).arg("-o").arg(&png).args(&args).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let bytes = std::fs::read(&png).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        assert!(!d.join(format!("{name}.part")).exists());
    }
    let out = bin()
        .arg("render")
        .arg(&c)
        .arg("-o")
        .arg(d.join("x.png"))
        .args(["--cut", "w=1", "--field", "spacing"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not an axis"));
}

#[test]
fn a_surface_source_given_as_nurbs_in_the_case_file() {
    // A flat 2 × 2 bilinear patch in z = 0 with Δs₀ = 0.1; Γ = 0.1: 2 above it, 0.3.
    let patch = r#"
[[source]]
kind = "surface"
spacing = 0.1
nurbs = { degree = [1, 1], count = [2, 2], knots_u = [0, 0, 1, 1], knots_v = [0, 0, 1, 1], points = [[-1, -1, 0], [1, -1, 0], [-1, 1, 0], [1, 1, 0]] }
"#;
    let case = format!("{CASE}{patch}");
    let (out, _) = run(&case, "0.2,0.3,2\n", &["--bbox", "direct"], "nurbs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(close(rows(&out)[0][3], 0.3), "{:?}", rows(&out)[0]);
    // Three control points for a 2 × 2 net: refused at the key.
    let bad = patch.replace("[-1, 1, 0], [1, 1, 0]]", "[-1, 1, 0]]");
    let (out, _) = run(&format!("{CASE}{bad}"), "0,0,0\n", &[], "nurbs-bad");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("source[4].nurbs") && err.contains("3 control points"), "{err}");
}
