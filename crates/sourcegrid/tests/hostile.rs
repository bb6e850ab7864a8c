//! Broken and hostile inputs through the binary (issue #8): every one is answered with exit
//! status 2 and a message naming the file (and the line, where the file has lines), quickly and
//! in little memory — measured from the kernel's resource usage of that run alone
//! (`common::measured`). The bounds are the issue's: a second (of CPU time, which a loaded machine
//! does not stretch; the wall clock gets a generous 5 s) and 200 MB.

mod common;

use std::path::Path;

use common::{bin, measured, root};
use geometry::iges::{IgesWriter, Value};

/// Peak memory allowed per broken input (MB).
const MEMORY_MB: f64 = 200.0;
/// CPU time allowed per broken input (s).
const CPU_SECONDS: f64 = 1.0;
/// Wall-clock time allowed per broken input (s): the CPU bound stretched by a busy machine
/// (the tests run beside each other).
const SECONDS: f64 = 5.0;

struct Run {
    status: i64,
    stderr: String,
}

/// Run `sourcegrid ARGS` measured; check status 2, time and memory; return the message.
fn refused(args: &[&std::ffi::OsStr], file: &Path, line: Option<usize>) -> Run {
    let mut cmd = bin();
    cmd.args(args);
    let m = measured(cmd);
    let r = Run { status: m.status as i64, stderr: m.stderr };
    let name = file.display().to_string();
    assert_eq!(r.status, 2, "{name}: {}", r.stderr);
    let want = match line {
        Some(l) => format!("{name}:{l}"),
        None => name.clone(),
    };
    assert!(r.stderr.contains(&want), "{name}: the message must name {want}: {}", r.stderr);
    assert!(!r.stderr.contains("panicked"), "{}", r.stderr);
    let (s, mb, cpu) = (m.seconds, m.max_rss_mb, m.cpu_seconds);
    if std::env::var_os("SOURCEGRID_SHOW_COST").is_some() {
        eprintln!("{name}: {cpu:.3} s CPU, {s:.3} s, {mb:.0} MB");
    }
    assert!(cpu < CPU_SECONDS, "{name}: {cpu:.2} s of CPU");
    assert!(s < SECONDS, "{name}: {s:.2} s");
    assert!(mb < MEMORY_MB, "{name}: {mb:.0} MB");
    r
}

fn folder(name: &str) -> testdata::Scratch {
    testdata::Scratch::new(&format!("hostile-{name}"))
}

#[test]
fn broken_case_files() {
    let dir = folder("cases");
    let good = std::fs::read_to_string(root().join("examples/sphere-in-box.toml")).unwrap();
    let cases: Vec<(&str, String, Option<usize>, &str)> = vec![
        // Truncated inside a table: the TOML parser names the place.
        ("truncated.toml", good[..good.find("radius = 1.0").unwrap() + 8].to_string(), None, "error"),
        // A string where a number goes.
        ("type.toml", good.replace("spacing = 0.05", "spacing = \"fine\""), Some(21), "spacing"),
        // A spacing of 1e-300.
        ("tiny.toml", good.replace("spacing = 0.05", "spacing = 1e-300"), Some(21), "1e-300"),
        // An unknown output format.
        ("format.toml", good.replace("\"vtu\"]", "\"vtk\"]"), Some(24), "not an output format"),
        // A far field reaching 1e308 (a fuzz finding: it once took minutes to build).
        ("huge.toml", good.replace("min = [-4, -4, -4]", "min = [-4, -4, -1e308]"), Some(5), "magnitude"),
        // A cone whose radius is 1e-320 beside its length 2 (a fuzz finding: minutes to build).
        (
            "thin.toml",
            std::fs::read_to_string(root().join("examples/cone.toml"))
                .unwrap()
                .replace("radius = [0.5, 0.0]", "radius = [1e-320, 0.0]"),
            Some(9),
            "degenerate",
        ),
        // Garbage bytes.
        ("binary.toml", "\u{0}\u{1}\u{2}garbage\u{fffd}\n[[[".to_string(), None, "error"),
    ];
    for (name, text, line, want) in cases {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        let r = refused(&["mesh".as_ref(), p.as_os_str(), "-o".as_ref(), dir.join("out").as_os_str()], &p, line);
        assert!(r.stderr.contains(want), "{name}: {}", r.stderr);
        assert!(!dir.join("out").exists(), "{name}: nothing written for a bad case");
    }
}

#[test]
fn a_spacing_far_too_fine_for_the_model_is_refused_before_meshing() {
    let dir = folder("fine");
    let good = std::fs::read_to_string(root().join("examples/sphere-in-box.toml")).unwrap();
    // 1e-5 on a unit sphere: about 10¹¹ triangles.
    let p = dir.join("fine.toml");
    std::fs::write(
        &p,
        good.replace("spacing = 0.05", "spacing = 1e-5").replace("min_spacing = 0.01", "min_spacing = 1e-6"),
    )
    .unwrap();
    let r = refused(&["mesh".as_ref(), p.as_os_str(), "-o".as_ref(), dir.join("out").as_os_str()], &p, None);
    assert!(r.stderr.contains("--max-triangles") && r.stderr.contains("e11"), "{}", r.stderr);
    // A volume over the tetrahedron limit: refused after the surface grid, which is kept.
    let p = dir.join("ball.toml");
    std::fs::write(&p, &good).unwrap();
    let out =
        bin().arg("mesh").arg(&p).args(["--max-tetrahedra", "20000", "-o"]).arg(dir.join("out")).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("--max-tetrahedra") && err.contains("about"), "{err}");
    let rep: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/report.json")).unwrap()).unwrap();
    assert_eq!(rep["valid"], false);
    assert!(rep["volume_error"].as_str().unwrap().contains("tetrahedra"));
    assert!(dir.join("out/ball.vtu").is_file(), "the surface grid is written for diagnosis");
}

/// Two bodies that overlap: their surface grids cross, and no volume grid can have that
/// boundary. `mesh` says which faces cross and where, exit 2, before the volume stage (which
/// used to advance out through the crossing without end); the surface grid and the report are
/// written for diagnosis, the report saying invalid.
#[test]
fn overlapping_bodies_are_refused_before_the_volume() {
    let dir = folder("overlap");
    let p = dir.join("overlap.toml");
    // Centres 1.0 apart, radii 0.8 and 0.3: the balls overlap by 0.1.
    std::fs::write(
        &p,
        "[geometry]\nfarfield = { kind = \"box\", min = [-3, -3, -3], max = [3, 3, 3] }\n\
         [[geometry.primitive]]\nkind = \"sphere\"\ncenter = [0, 0, 0]\nradius = 0.8\n\
         [[geometry.primitive]]\nkind = \"sphere\"\ncenter = [0.6, 0.0, 0.8]\nradius = 0.3\n\
         [sizing]\ngrowth = 0.3\nmin_spacing = 0.01\nmax_spacing = 1.0\n\
         [[source]]\nkind = \"surface\"\nfaces = \"all\"\ncurvature_angle = 20.0\n",
    )
    .unwrap();
    let out = dir.join("out");
    let r = refused(&["mesh".as_ref(), p.as_os_str(), "-o".as_ref(), out.as_os_str()], &p, None);
    // Faces as `inspect` numbers them: the spheres first, then the far field.
    assert!(r.stderr.contains("face 1 crosses that of face 2"), "{}", r.stderr);
    assert!(r.stderr.contains("overlap"), "{}", r.stderr);
    let rep: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(rep["valid"], false);
    assert_eq!(rep["tetrahedra"], 0);
    assert!(!rep["self_intersections"].as_array().unwrap().is_empty(), "{rep}");
}

#[test]
fn hostile_iges_files() {
    let dir = folder("iges");
    let r = |x: f64| Value::Real(x);
    let mut files: Vec<(&str, String, &str)> = Vec::new();
    // 10¹² control points claimed.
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
    files.push(("points.igs", w.finish(), "DE 1"));
    // A degree of 10⁶.
    let mut w = IgesWriter::new("MM", 1e-6);
    w.add(
        128,
        0,
        0,
        vec![1.into(), 1.into(), 1_000_000.into(), 1.into(), 0.into(), 0.into(), 0.into(), 0.into(), 0.into()],
    );
    files.push(("degree.igs", w.finish(), "degree"));
    // A composite curve that contains itself.
    let mut w = IgesWriter::new("MM", 1e-6);
    let plane = w.add(108, 0, 0, vec![r(0.), r(0.), r(1.), r(0.), 0.into(), r(0.), r(0.), r(0.), r(0.)]);
    let comp = w.add(102, 0, 0, vec![1.into(), 3.into()]);
    let on = w.add(142, 0, 0, vec![0.into(), plane.into(), 0.into(), comp.into(), 2.into()]);
    w.add(144, 0, 0, vec![plane.into(), 1.into(), 0.into(), on.into()]);
    files.push(("cycle.igs", w.finish(), "contains itself"));
    // The shared sphere, truncated.
    let sphere = std::fs::read_to_string(testdata::cad("sphere-rational.igs")).unwrap();
    files.push(("truncated.igs", sphere[..sphere.len() / 2].to_string(), "error"));
    for (name, text, want) in files {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        let run = refused(&["inspect".as_ref(), p.as_os_str()], &p, None);
        assert!(run.stderr.contains(want), "{name}: {}", run.stderr);
        // A line number follows the file name.
        let after = &run.stderr[run.stderr.find(&p.display().to_string()).unwrap() + p.display().to_string().len()..];
        assert!(
            after.starts_with(':') && after[1..].starts_with(|c: char| c.is_ascii_digit()),
            "{name}: {}",
            run.stderr
        );
    }
}

#[test]
fn hostile_step_files() {
    let dir = folder("step");
    let head = "ISO-10303-21;\nHEADER;\nFILE_SCHEMA(('AUTOMOTIVE_DESIGN'));\nENDSEC;\nDATA;\n";
    let tail = "ENDSEC;\nEND-ISO-10303-21;\n";
    let face = "#20=VERTEX_POINT('',#1);\n#21=VERTEX_POINT('',#2);\n#22=EDGE_CURVE('',#20,#21,#10,.T.);\n#23=ORIENTED_EDGE('',*,*,#22,.T.);\n#24=EDGE_LOOP('',(#23));\n#25=FACE_BOUND('',#24,.T.);\n#26=ADVANCED_FACE('',(#25),#30,.T.);\n#1=CARTESIAN_POINT('',(0.,0.,0.));\n#2=CARTESIAN_POINT('',(1.,0.,0.));\n";
    let block = std::fs::read_to_string(testdata::cad("hemisph-cyl.stp")).unwrap();
    let files: Vec<(&str, String, &str)> = vec![
        // A curve that is its own basis.
        ("cycle.stp", format!("{head}{face}#10=TRIMMED_CURVE('',#10,(),(),.T.,.UNSPECIFIED.);\n{tail}"), "#"),
        // A reference to nothing.
        ("dangling.stp", format!("{head}{face}#10=LINE('',#1,#99);\n{tail}"), "#99"),
        // 10¹² knots claimed.
        (
            "knots.stp",
            format!("{head}{face}#10=B_SPLINE_CURVE_WITH_KNOTS('',1,(#1,#2),.UNSPECIFIED.,.F.,.F.,(1000000000000,2),(0.,1.),.UNSPECIFIED.);\n{tail}"),
            "#10",
        ),
        // A degree of 10⁶.
        (
            "degree.stp",
            format!("{head}{face}#10=B_SPLINE_CURVE_WITH_KNOTS('',1000000,(#1,#2),.UNSPECIFIED.,.F.,.F.,(2,2),(0.,1.),.UNSPECIFIED.);\n{tail}"),
            "degree",
        ),
        // A surface sourcegrid does not read, named with its face.
        ("offset.stp", format!("{head}{face}#10=LINE('',#1,#11);\n#11=VECTOR('',#12,1.);\n#12=DIRECTION('',(1.,0.,0.));\n#30=OFFSET_SURFACE('',#31,1.,.F.);\n{tail}"), "OFFSET_SURFACE"),
        // A public file cut in half, and garbled.
        ("truncated.stp", block[..block.len() / 2].to_string(), "error"),
        ("garbled.stp", block.replacen("ADVANCED_FACE('',(", "ADVANCED_FACE('',((", 1), "error"),
    ];
    for (name, text, want) in files {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        let run = refused(&["inspect".as_ref(), p.as_os_str()], &p, None);
        assert!(run.stderr.contains(want), "{name}: {}", run.stderr);
        // A line number and an instance follow the file name.
        let shown = p.display().to_string();
        let after = &run.stderr[run.stderr.find(&shown).unwrap() + shown.len()..];
        assert!(
            after.starts_with(':') && after[1..].starts_with(|c: char| c.is_ascii_digit()),
            "{name}: {}",
            run.stderr
        );
        assert!(after.contains(": #"), "{name}: the message must name the instance: {}", run.stderr);
    }
}

#[test]
fn broken_points_and_grid_files() {
    let dir = folder("files");
    let case = root().join("examples/sphere-in-box.toml");
    let p = dir.join("points.csv");
    std::fs::write(&p, "x,y,z\n0,0,0\n1,2,three\n").unwrap();
    let r = refused(&["size".as_ref(), case.as_os_str(), "--points".as_ref(), p.as_os_str()], &p, Some(3));
    assert!(r.stderr.contains("three"), "{}", r.stderr);
    let grids: Vec<(&str, &[u8], Option<usize>)> = vec![
        ("claims.ugrid", b"1000000000000 0 0 0 0 0 0\n0 0 0\n", Some(1)),
        ("claims.b8.ugrid", &[0x7f, 0xff, 0xff, 0xff, 0, 0, 0, 0][..], None),
        ("garbled.msh", b"$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n2\n1 0 0 0\n2 0 zero 0\n$EndNodes\n", Some(7)),
        ("truncated.su2", b"NDIME= 3\nNELEM= 4\n10 0 1 2 3 0\n", Some(2)),
        ("empty.vtu", b"", Some(1)),
        (
            "garbled.vtu",
            b"<VTKFile type=\"UnstructuredGrid\" compressor=\"vtkZLibDataCompressor\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\"1\" NumberOfCells=\"0\">\n<Points>\n<DataArray type=\"Float64\" format=\"binary\">\nAQAAAACAAAAYAAAA!!!!\n</DataArray>\n</Points>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n",
            Some(5),
        ),
        (
            // A zlib block claiming 2³¹ bytes from 10, for 10¹² points: refused before allocating.
            "inflated.vtu",
            b"<VTKFile type=\"UnstructuredGrid\" compressor=\"vtkZLibDataCompressor\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\"1000000000000\" NumberOfCells=\"0\">\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"binary\">\nAQAAAAAAAIAAAACACgAAAA==MDEyMzQ1Njc4OQ==\n</DataArray>\n</Points>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n",
            Some(5),
        ),
        ("short.cogsg", &[0, 0, 0, 32, 255, 255, 255, 255][..], None),
        ("bad.stl", b"solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\n", Some(6)),
    ];
    for (name, bytes, line) in grids {
        let p = dir.join(name);
        std::fs::write(&p, bytes).unwrap();
        refused(&["check".as_ref(), p.as_os_str()], &p, line);
    }
}

/// The public hemisphere-cylinder (cad/hemisph-cyl.igs) without curvature sizing — the file, a
/// growth and `[sizing] curvature = false` — spaces its unit-radius nose at the field's largest
/// spacing, so one boundary segment spans a semicircle, its ends' normals opposite. The surface
/// stage refused nothing and its front divided by a zero chart vector (a panic); the face is now
/// refused in milliseconds, named with the segment and the turn. The minimal case itself (the
/// file and the growth) sizes the faces by their curvature by default, and meshes.
#[test]
fn a_boundary_too_coarse_for_its_curvature_is_refused_not_a_panic() {
    let dir = testdata::Scratch::new("coarse-boundary");
    let igs = dir.join("hemisph-cyl.igs");
    std::fs::copy(testdata::cad("hemisph-cyl.igs"), &igs).unwrap();
    let case = dir.join("coarse.toml");
    std::fs::write(&case, "[geometry]\nfile = \"hemisph-cyl.igs\"\n[sizing]\ngrowth = 0.3\ncurvature = false\n")
        .unwrap();
    let out = dir.join("out");
    let r = refused(
        &["mesh".as_ref(), case.as_os_str(), "--surface-only".as_ref(), "-o".as_ref(), out.as_os_str()],
        &case,
        None,
    );
    for want in ["face 4", "spans a turn of the surface normal of 180°", "curvature_angle"] {
        assert!(r.stderr.contains(want), "no `{want}` in: {}", r.stderr);
    }
    assert!(!out.exists(), "files written for a refused face");
    std::fs::write(&case, "[geometry]\nfile = \"hemisph-cyl.igs\"\n[sizing]\ngrowth = 0.3\n").unwrap();
    let m = measured({
        let mut cmd = bin();
        cmd.args([
            std::ffi::OsStr::new("mesh"),
            case.as_os_str(),
            "--surface-only".as_ref(),
            "-o".as_ref(),
            out.as_os_str(),
        ]);
        cmd
    });
    assert_eq!(m.status, 0, "{}", m.stderr);
    assert!(m.stderr.contains("valid: true"), "{}", m.stderr);
}

/// `formats = ["cgns"]`: a build without the cargo feature `cgns` refuses it when the case is
/// read, naming the key; a build with it refuses a tag that cannot name a CGNS boundary (more
/// than 32 characters) after the model is read, before any meshing. Nothing is written.
#[test]
fn cgns_output_that_cannot_be_written_is_refused_before_meshing() {
    let dir = folder("cgns");
    let good = std::fs::read_to_string(root().join("examples/sphere-in-box.toml")).unwrap();
    let asked = good.replace("formats = [\"ugrid\", \"vtu\"]", "formats = [\"ugrid\", \"cgns\"]");
    assert_ne!(asked, good);
    let (text, line, want) = if cfg!(feature = "cgns") {
        let long = "a_sphere_whose_name_is_longer_than_cgns_allows";
        let text = asked
            .replace("tag = \"sphere\"", &format!("tag = \"{long}\""))
            .replace("faces = \"sphere\"", &format!("faces = \"{long}\""));
        (text, None, "32 characters")
    } else {
        (asked, Some(24), "--features cgns")
    };
    let p = dir.join("cgns.toml");
    std::fs::write(&p, text).unwrap();
    let r = refused(&["mesh".as_ref(), p.as_os_str(), "-o".as_ref(), dir.join("out").as_os_str()], &p, line);
    assert!(r.stderr.contains(want), "{}", r.stderr);
    assert!(!dir.join("out").exists(), "nothing written for a refused case");
}
