//! The command line as a user meets it: `inspect` JSON on the shared IGES files and the examples,
//! `mesh` on every example, and bad input answered with exit status 2 and a message naming the
//! file, the line and the key.

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_sourcegrid"))
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn inspect(path: &Path) -> serde_json::Value {
    let out = bin().arg("inspect").arg(path).output().unwrap();
    assert!(out.status.success(), "inspect {} failed: {}", path.display(), String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("inspect prints JSON")
}

#[test]
fn inspect_reports_the_shared_iges_files() {
    for (name, faces, closed_shells) in
        [("sphere-rational.igs", 1, 1), ("cube-bounded-surfaces.igs", 6, 1), ("onera-m6-sharp-te.igs", 12, 1)]
    {
        let v = inspect(&testdata::cad(name));
        assert_eq!(v["faces"].as_array().unwrap().len(), faces, "{name}");
        let shells = v["shells"].as_array().unwrap();
        assert_eq!(shells.iter().filter(|s| s["closed"] == true).count(), closed_shells, "{name}");
        assert!(v["area"].as_f64().unwrap() > 0.0);
        assert!(v["units"].is_string());
        for f in v["faces"].as_array().unwrap() {
            for key in ["id", "kind", "area", "bbox", "degree", "tag"] {
                assert!(!f[key].is_null(), "{name}: face lacks `{key}`");
            }
        }
        assert!(v["edges"].as_u64().unwrap() > 0);
    }
    let v = inspect(&testdata::cad("sphere-rational.igs"));
    assert!((v["area"].as_f64().unwrap() - 4.0 * std::f64::consts::PI).abs() < 1e-9);
}

#[test]
fn inspect_of_a_case_gives_its_primitives_and_tags() {
    let v = inspect(&root().join("examples/sphere-in-box.toml"));
    // Box (6 planes) + sphere (1 face): area 6·8² + 4π.
    assert_eq!(v["faces"].as_array().unwrap().len(), 7);
    assert!((v["area"].as_f64().unwrap() - (384.0 + 4.0 * std::f64::consts::PI)).abs() < 1e-9);
    let tags: Vec<&str> = v["tags"].as_array().unwrap().iter().map(|t| t["name"].as_str().unwrap()).collect();
    assert_eq!(tags, ["sphere", "farfield"]);
    assert_eq!(v["tags"][1]["bc"], 5000);
    assert_eq!(v["sources"], 1);
    let shells = v["shells"].as_array().unwrap();
    assert_eq!(shells.len(), 2);
    assert!(shells.iter().all(|s| s["closed"] == true && s["oriented"] == true));
}

/// Every example's model is built, sewn closed and oriented (`inspect`), and its sizing field
/// built (the library's `field::of_case_file`); the examples' grids are made by the volume,
/// layer and view tests.
#[test]
fn every_example_runs_the_geometry_stage() {
    for entry in std::fs::read_dir(root().join("examples")).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_some_and(|e| e == "toml") {
            let j = inspect(&p);
            let shells = j["shells"].as_array().unwrap();
            assert!(!shells.is_empty(), "{}: {j}", p.display());
            assert!(shells.iter().all(|s| s["closed"] == true && s["oriented"] == true), "{}: {shells:?}", p.display());
            assert_eq!(j["open_edges"].as_array().map(Vec::len), Some(0), "{}", p.display());
            let field = sourcegrid::field::of_case_file(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            assert!(field.sources().len() >= j["sources"].as_u64().unwrap() as usize, "{}", p.display());
        }
    }
}

/// Run `args` on a case file holding `text`; expect exit status 2 and a message with
/// `file:line:` and every one of `wants`.
fn refused(text: &str, line: usize, wants: &[&str]) {
    let dir = testdata::Scratch::new(&format!("bad-{}", line));
    let path = dir.join(format!("case{}.toml", wants.join("").len()));
    std::fs::write(&path, text).unwrap();
    let out = bin().arg("inspect").arg(&path).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "expected exit 2 for:\n{text}\ngot {:?}: {err}", out.status.code());
    let at = format!("{}:{line}:", path.display());
    assert!(err.contains(&at), "expected `{at}` in: {err}");
    for w in wants {
        assert!(err.contains(w), "expected `{w}` in: {err}");
    }
    assert!(out.stdout.is_empty(), "nothing may be printed on stdout for bad input");
}

const SPHERE: &str = "[geometry]\nfarfield = { kind = \"box\", min = [-4, -4, -4], max = [4, 4, 4] }\n[[geometry.primitive]]\nkind = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1.0\n";

#[test]
fn bad_case_files_name_the_line_and_the_key() {
    refused(&format!("{SPHERE}[sizing]\ngrowht = 0.1\n"), 8, &["unknown field `growht`", "growth"]);
    let sew = |v: &str| SPHERE.replacen("[geometry]\n", &format!("[geometry]\nsew_tolerance = {v}\n"), 1);
    refused(&sew("-1e-4"), 2, &["geometry.sew_tolerance", "positive"]);
    refused(&sew("1e-4"), 2, &["geometry.sew_tolerance", "CAD file"]);
    let body = "[[geometry.primitive]]\nkind = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1.0\n";
    refused(
        &format!("[geometry]\nfarfield = {{ kind = \"sphere\", size = 10, center = [0, 0, 0] }}\n{body}"),
        2,
        &["geometry.farfield.center", "either `size`"],
    );
    refused(
        &format!("[geometry]\nfarfield = {{ kind = \"torus\", size = 10 }}\n{body}"),
        2,
        &["geometry.farfield.kind", "\"sphere\" or a \"box\""],
    );
    refused(
        &format!("[geometry]\nfarfield = {{ kind = \"box\", size = -1 }}\n{body}"),
        2,
        &["geometry.farfield.size", "positive"],
    );
    refused("[geometry]\nfarfield = { kind = \"box\", size = 10 }\n", 2, &["geometry.farfield.size", "there are none"]);
    refused(
        &format!("[geometry]\nfarfield = {{ kind = \"sphere\", size = 10, span = 3.0 }}\n{body}"),
        2,
        &["geometry.farfield.span", "does not apply to a sphere far field placed by `size`"],
    );
    // The symmetry key's own refusals, located.
    refused(
        &format!("[geometry]\nsymmetry = \"q=1\"\nfarfield = {{ kind = \"box\", size = 5 }}\n{body}"),
        2,
        &["geometry.symmetry", "is not a plane"],
    );
    refused(
        &format!("[geometry]\nsymmetry = \"y=0\"\nfarfield = {{ kind = \"cylinder\", end1 = [0, 0, 0], end2 = [1, 0, 0], radius = 9.0 }}\n{body}"),
        3,
        &["geometry.farfield.kind", "cuts a \"sphere\" or a \"box\""],
    );
    refused(
        &format!("[geometry]\nfarfield = {{ kind = \"sphere\", size = 10, tags = {{ xmin = \"inlet\" }} }}\n{body}"),
        2,
        &["geometry.farfield.tags", "box far field"],
    );
    refused(
        &format!("[geometry]\nfarfield = {{ kind = \"box\", size = 10, tags = {{ front = \"inlet\" }} }}\n{body}"),
        2,
        &["geometry.farfield.tags", "`front` is not a side"],
    );
    refused("[geometry]\nfile = []\n", 2, &["geometry.file", "names no file"]);
    refused("[geometry]\nfile = 3\n", 2, &["expected a file path, a table"]);
    refused("[geometry]\nfile = [\"a.igs\", { faces = [1] }]\n", 2, &["missing field `path`"]);
    refused("[geometry]\nfile = { path = \"a.igs\", faces = [\"wing\"] }\n", 2, &["`faces` lists face ids"]);
    refused(
        "[geometry]\nfile = { path = \"x.igs\", faces = [1], colour = 2 }\n",
        2,
        &["unknown field `colour`, expected `path` or `faces`"],
    );
    refused(&format!("{SPHERE}[sizing]\ngrowth = \"fast\"\n"), 8, &["`growth`", "invalid type", "expected a number"]);
    refused(&format!("{SPHERE}[sizing]\ngrowth = -0.1\n"), 8, &["sizing.growth", "positive"]);
    refused(&format!("{SPHERE}[sizing]\ngrowth = 0\n"), 8, &["sizing.growth"]);
    refused(
        &format!("{SPHERE}[sizing]\nmin_spacing = 2.0\nmax_spacing = 1.0\n"),
        8,
        &["min_spacing", "larger than max_spacing"],
    );
    refused(&format!("{SPHERE}[sizing]\nexp_growth = 0.5\n"), 8, &["exp_growth", "[0, 0.2]"]);
    refused(&format!("{SPHERE}[sizing]\nbbox = \"fancy\"\n"), 8, &["sizing.bbox", "footpoint"]);
    refused(&format!("{SPHERE}[volume]\nmin_dihedral = 75.0\n"), 8, &["volume.min_dihedral", "(0, 60]", "70.5"]);
    refused(&format!("{SPHERE}[volume]\nmin_dihedral = -1\n"), 8, &["volume.min_dihedral"]);
    refused(&format!("{SPHERE}[volume]\nmin_dihral = 15\n"), 8, &["unknown field `min_dihral`", "min_dihedral"]);
    refused(
        &format!("{SPHERE}[[source]]\nkind = \"point\"\ncenter = [0, 0, 2]\nspacing = -0.05\n"),
        10,
        &["source[1].spacing", "positive"],
    );
    refused(
        &format!("{SPHERE}[[source]]\nkind = \"point\"\ncenter = [0, 0, 2]\nspacing = 1e-300\n"),
        10,
        &["source[1].spacing", "smallest"],
    );
    refused(&format!("{SPHERE}[[source]]\nkind = \"blob\"\n"), 8, &["source[1].kind", "point, line, sphere"]);
    refused(
        &format!("{SPHERE}[[source]]\nkind = \"point\"\ncenter = [0, 0, 2]\nradius = 1.0\nspacing = 0.1\n"),
        10,
        &["source[1].radius", "does not apply"],
    );
    refused(
        &format!(
            "{SPHERE}[[source]]\nkind = \"cone\"\nend1 = [1, 1, 1]\nend2 = [1, 1, 1]\nradius = [1, 0]\nspacing = 0.1\n"
        ),
        10,
        &["source[1].end2", "zero length"],
    );
    refused(&format!("{SPHERE}[[source]]\nkind = \"point\"\ncenter = [0, 0, 2]\nspacing = 0.1\nstretch = {{ ratio = 0.0, direction = [1, 0, 0] }}\n"), 11, &["source[1].stretch.ratio", "positive"]);
    refused(
        &format!("{SPHERE}[[source]]\nkind = \"surface\"\nfaces = [3, 99]\nspacing = 0.1\n"),
        9,
        &["source[1].faces[2]", "face 99 does not exist", "1 to 7"],
    );
    refused(
        &format!("{SPHERE}[[source]]\nkind = \"surface\"\nfaces = \"wing\"\nspacing = 0.1\n"),
        9,
        &["no face is tagged `wing`"],
    );
    refused(&format!("{SPHERE}[[source]]\nkind = \"sphere\"\ncenter = [0, 0, 2]\nradius = 1.0\ninner_radius = 2.0\nspacing = 0.1\n"), 11, &["inner_radius"]);
    refused(
        &format!("{SPHERE}[output]\nformats = [\"ugrid\", \"fluent\"]\n"),
        8,
        &["output.formats[2]", "`fluent` is not an output format"],
    );
    refused(&format!("{SPHERE}[layers]\nfaces = \"all\"\nfirst_height = -1e-5\n"), 9, &["layers.first_height"]);
    refused(&format!("{SPHERE}[layers]\nfaces = [0]\nfirst_height = 1e-5\n"), 8, &["layers.faces[1]", "start at 1"]);
    refused(
        &format!("{SPHERE}[layers]\nfaces = [\"body\", \"wing\"]\nfirst_height = 1e-5\n"),
        8,
        &["layers.faces[2]", "no face is tagged `wing`"],
    );
    refused(
        &format!("{SPHERE}[layers]\nfaces = \"all\"\nfirst_height = 1e-5\n[output]\nformats = [\"vtu\", \"cogsg\"]\n"),
        11,
        &[
            "output.formats[2]",
            "`cogsg` cannot hold the prism layers",
            "ugrid, b8.ugrid, lb8.ugrid, vtu, msh, msh2, su2",
        ],
    );
    refused(
        "[geometry]\n[[geometry.primitive]]\nkind = \"sphere\"\ncenter = [nan, 0, 0]\nradius = 1.0\n",
        4,
        &["center", "finite"],
    );
    refused("[geometry]\nfile = \"missing.igs\"\n", 2, &["geometry.file", "does not exist"]);
    refused("[geometry]\nfarfield = { kind = \"box\", min = [-1, -1, -1], max = [1, 1, 1] }\n[[geometry.primitive]]\nkind = \"sphere\"\ncenter = [0, 0, 0]\nradius = 3.0\n", 3, &["not inside the farfield"]);
    refused(
        "[geometry]\n[[geometry.primitive]]\nkind = \"wing\"\nnaca = \"12\"\nroot_chord = 1.0\nspan = 2.0\n",
        4,
        &["geometry.primitive[1].naca", "NACA 4-digit"],
    );
    refused("[geometry]\n[[geometry.primitive]]\nkind = \"torus\"\ncenter = [0, 0, 0]\nmajor_radius = 1.0\nminor_radius = 2.0\n", 2, &["smaller than major_radius"]);
    refused("[geometry\nfile = 1\n", 1, &["unclosed table"]);
    refused("[sizing]\ngrowth = 0.1\n", 1, &["missing field `geometry`"]);
}

#[test]
fn bad_iges_files_are_refused_naming_the_line() {
    let dir = testdata::Scratch::new("bad-iges");
    let good = std::fs::read_to_string(testdata::cad("sphere-rational.igs")).unwrap();
    let lines: Vec<&str> = good.lines().collect();
    let truncated = dir.join("truncated.igs");
    std::fs::write(&truncated, lines[..lines.len() / 2].join("\n")).unwrap();
    let garbled = dir.join("garbled.igs");
    let g: Vec<String> = lines
        .iter()
        .enumerate()
        .map(
            |(i, l)| {
                if i == lines.len() - 10 && l.len() >= 10 {
                    format!("1.2.3.4.5.{}", &l[10..])
                } else {
                    l.to_string()
                }
            },
        )
        .collect();
    std::fs::write(&garbled, g.join("\n")).unwrap();
    for (path, want) in [(&truncated, "truncated"), (&garbled, "not a number")] {
        let out = bin().arg("inspect").arg(path).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(want), "{err}");
        assert!(err.contains(&format!("{}:", path.display())), "{err}");
    }
    let out = bin().arg("inspect").arg(&garbled).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(&format!(":{}:", lines.len() - 9)), "the garbled line is {}: {err}", lines.len() - 9);
}

#[test]
fn estimate_predicts_counts_after_checking_input() {
    let case = root().join("examples/sphere-in-box.toml");
    let out = bin().args(["estimate"]).arg(&case).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // The domain is the box minus the ball (to the surface grid's chordal error), and the
    // predicted counts are positive and consistent (nodes fewer than tetrahedra).
    let vol = v["volume"].as_f64().unwrap();
    let exact = 512.0 - 4.0 / 3.0 * std::f64::consts::PI;
    assert!((vol - exact).abs() < 0.005 * exact, "{vol}");
    let (n, t) = (v["nodes"].as_u64().unwrap(), v["tetrahedra"].as_u64().unwrap());
    assert!(n > 0 && t > 4 * n, "{n} nodes, {t} tetrahedra");
    // Bad input still comes first, with status 2.
    let out = bin().args(["estimate", "no-such-case.toml"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let out = bin().args(["mesh", "--threads", "0"]).arg(&case).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "a usage error is bad input");
}

#[test]
fn the_projects_own_iges_fixtures() {
    let data = root().join("crates/geometry/tests/data");
    let v = inspect(&data.join("cylinder-analytic.igs"));
    // A cylinder of radius 2 and height 3 (120 + two 108 trimmed by 100 arcs).
    let want = 2.0 * std::f64::consts::PI * 2.0 * 3.0 + 2.0 * std::f64::consts::PI * 4.0;
    assert!((v["area"].as_f64().unwrap() - want).abs() < 1e-9 * want);
    assert_eq!(v["units"], "M");
    let out = bin().arg("inspect").arg(data.join("truncated.igs")).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("truncated.igs:"));
}

/// A model whose faces do not close a domain is refused at once (exit 2, before any grid): the
/// cylinder of cad/seam-cylinder-in-box.stp without its caps leaves its two circles open, each
/// named with its face, ends and length, and 3 (the height) from the other. Nothing is written;
/// `--surface-only` still meshes its faces.
#[test]
fn an_open_model_is_refused_before_any_grid_naming_its_open_edges() {
    let dir = testdata::Scratch::new("open-model");
    let text = std::fs::read_to_string(testdata::cad("seam-cylinder-in-box.stp")).unwrap();
    let shell = text.lines().find(|l| l.contains("CLOSED_SHELL('',(#") && l.matches('#').count() == 4).unwrap();
    let side = shell.split("(#").nth(1).unwrap().split(',').next().unwrap();
    let id = &shell[..shell.find('=').unwrap()];
    let open = text.replace(shell, &format!("{id}=OPEN_SHELL('',(#{side}));"));
    std::fs::write(dir.join("open.stp"), open).unwrap();
    std::fs::write(
        dir.join("open.toml"),
        "[geometry]\nfile = \"open.stp\"\n[sizing]\ngrowth = 0.5\nmin_spacing = 0.1\nmax_spacing = 4.0\n",
    )
    .unwrap();
    let out_dir = dir.join("out");
    let t = std::time::Instant::now();
    let out = bin().arg("mesh").arg(dir.join("open.toml")).arg("-o").arg(&out_dir).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(t.elapsed().as_secs_f64() < 10.0);
    for want in [
        "open.toml:2:",
        "not closed",
        "2 open edge(s)",
        "of face 1,",
        "length 1.257e1",
        "3.000e0 from the nearest other open edge",
    ] {
        assert!(err.contains(want), "no `{want}` in: {err}");
    }
    assert!(!out_dir.exists(), "files written for a refused model");
    // A surface grid alone may be made of an open model.
    let out =
        bin().arg("mesh").arg(dir.join("open.toml")).arg("--surface-only").arg("-o").arg(&out_dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

/// A file whose edges do not meet to its own tolerance: cad/seam-cylinder-in-box.stp with its
/// top cap a gap above the side's top circle, on its own circle starting a quarter turn further
/// (so that the two circles' points do not pair up). A gap of 1e-4 (within 1e-3 of the model
/// size) is sewn again at twice the gap, said in a note, and meshes to a valid grid; a
/// `sew_tolerance` too small for it overrides, and the refusal names the gap and the
/// tolerance that joins it; with that key the model closes too. A gap of 0.05 (past 1e-3 of
/// the model) is a missing face: refused, not sewn.
#[test]
fn a_gap_wider_than_the_files_tolerance_is_sewn_again_or_named() {
    let dir = testdata::Scratch::new("gap-model");
    let text = std::fs::read_to_string(testdata::cad("seam-cylinder-in-box.stp")).unwrap();
    let (cap_edge, cap_origin) = ("#52=ORIENTED_EDGE('',*,*,#25,.T.);", "#55=CARTESIAN_POINT('',(0.0,0.0,3.0));");
    assert!(text.contains(cap_edge) && text.contains(cap_origin), "cad/seam-cylinder-in-box.stp changed");
    let lifted = |z: &str| {
        text.replace(cap_edge, "#52=ORIENTED_EDGE('',*,*,#9102,.T.);")
            .replace(cap_origin, &format!("#55=CARTESIAN_POINT('',(0.0,0.0,{z}));"))
            .replace(
                "ENDSEC;\nEND-ISO",
                &format!("#9100=CARTESIAN_POINT('',(0.0,2.0,{z}));\n#9101=VERTEX_POINT('',#9100);\n#9105=DIRECTION('',(0.0,1.0,0.0));\n#9103=AXIS2_PLACEMENT_3D('',#55,#20,#9105);\n#9104=CIRCLE('',#9103,2.0);\n#9102=EDGE_CURVE('',#9101,#9101,#9104,.T.);\nENDSEC;\nEND-ISO"),
            )
    };
    std::fs::write(dir.join("gap.stp"), lifted("3.0001")).unwrap();
    let case = |extra: &str| {
        format!(
            "[geometry]\nfile = \"gap.stp\"\n{extra}\n[[geometry.tag]]\nfaces = [1, 2, 3]\nname = \"body\"\nbc = 4000\n[sizing]\ngrowth = 0.5\nmin_spacing = 0.1\nmax_spacing = 4.0\n[[source]]\nkind = \"surface\"\nfaces = \"body\"\ncurvature_angle = 15.0\n"
        )
    };
    let run = |extra: &str| {
        std::fs::write(dir.join("gap.toml"), case(extra)).unwrap();
        let out = bin().arg("mesh").arg(dir.join("gap.toml")).arg("-o").arg(dir.join("out")).output().unwrap();
        (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
    };
    let (code, err) = run("");
    assert_eq!(code, Some(0), "{err}");
    for want in ["sewn again at 2.000e-4", "widest gap, 1.000e-4", "2 open edges joined", "0 left open", "valid: true"]
    {
        assert!(err.contains(want), "no `{want}` in: {err}");
    }
    let (code, err) = run("sew_tolerance = 5.0e-5");
    assert_eq!(code, Some(2), "{err}");
    assert!(!err.contains("sewn again"), "{err}");
    for want in ["2 open edge(s)", "1.000e-4 from the nearest other open edge", "sew_tolerance = 2.0e-4"] {
        assert!(err.contains(want), "no `{want}` in: {err}");
    }
    let (code, err) = run("sew_tolerance = 2.0e-4");
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("2 shells (2 closed)") && err.contains("valid: true"), "{err}");
    std::fs::write(dir.join("gap.stp"), lifted("3.05")).unwrap();
    let (code, err) = run("");
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("2 open edge(s)") && !err.contains("sewn again"), "{err}");
}

/// `--log-level` and `RUST_LOG`: at `warn` the stages' summary lines go and the warnings stay
/// (the same `warning: …` lines as at `info`); `RUST_LOG=warn` does the same without the flag;
/// at `error` a successful run prints nothing. The case (a box of 8 cells a side) asks for a
/// least dihedral angle of 60°, which no grid reaches: the run warns how many stay below.
#[test]
fn the_log_level_keeps_the_warnings_and_drops_the_summary_lines() {
    let dir = testdata::Scratch::new("log-level");
    let case = dir.join("case.toml");
    std::fs::write(
        &case,
        "[geometry]\nfarfield = { kind = \"box\", min = [-1, -1, -1], max = [1, 1, 1] }\n\
         [sizing]\nmax_spacing = 0.25\n[volume]\nmin_dihedral = 60\n",
    )
    .unwrap();
    let run = |level: Option<&str>, env: Option<&str>| {
        let mut cmd = bin();
        cmd.arg("mesh").arg(&case).arg("-o").arg(dir.join("out"));
        if let Some(l) = level {
            cmd.arg("--log-level").arg(l);
        }
        cmd.env_remove("RUST_LOG");
        if let Some(e) = env {
            cmd.env("RUST_LOG", e);
        }
        let out = cmd.output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let info = run(None, None);
    assert!(info.contains("volume grid: ") && info.contains("valid: true"), "{info}");
    let warnings: Vec<&str> = info.lines().filter(|l| l.starts_with("warning: ")).collect();
    assert!(!warnings.is_empty(), "the case must warn: {info}");
    for quiet in [run(Some("warn"), None), run(None, Some("warn"))] {
        assert_eq!(quiet.lines().collect::<Vec<_>>(), warnings, "{quiet}");
    }
    assert_eq!(run(Some("error"), None), "");
    // The flag wins over RUST_LOG: every line again (their seconds differ from run to run).
    let heads = |t: &str| t.lines().map(|l| l.split(':').next().unwrap_or("").to_string()).collect::<Vec<_>>();
    assert_eq!(heads(&run(Some("info"), Some("error"))), heads(&info));
}
