//! The pipeline called as a library, as the Python module calls it: a case file in; the grid,
//! its typed report and the same report in `report.json` out.

use sourcegrid::pipeline::{mesh, MeshOptions};

const CASE: &str = r#"
[geometry]
farfield = { kind = "box", min = [-2, -2, -2], max = [2, 2, 2], tag = "farfield" }

[[geometry.primitive]]
kind = "sphere"
center = [0, 0, 0]
radius = 1.0
tag = "sphere"

[sizing]
growth = 0.3
max_spacing = 0.6

[[source]]
kind = "surface"
faces = "sphere"
spacing = 0.2

[output]
formats = ["ugrid"]
"#;

#[test]
fn the_pipeline_returns_the_grid_and_the_report_it_writes() {
    let dir = testdata::Scratch::new("pipeline");
    let case = dir.join("ball.toml");
    std::fs::write(&case, CASE).unwrap();
    let options = MeshOptions { output: Some(dir.join("out")), ..MeshOptions::default() };
    let run = mesh(&case, &options).unwrap();
    let r = &run.report;
    assert!(r.valid, "{:?}", r.defects);
    assert_eq!(r.tetrahedra, run.grid.tets.len());
    assert_eq!(r.nodes, run.grid.surface.points.len());
    assert_eq!(r.triangles, run.grid.surface.triangles.len());
    assert!(r.front.is_some() && r.improve.is_some() && r.layers.is_none());
    // The nodes lie on the sphere and its triangles inside it: the grid holds the box less a
    // polyhedron inscribed in the ball, a little more than 64 − 4π/3, by less than the ball's
    // shortfall at this chord (1 − cos of the half-angle an edge subtends: about 0.5 %).
    let exact = 64.0 - 4.0 * std::f64::consts::PI / 3.0;
    let v = run.grid.volume();
    assert!(v > exact && v - exact < 0.02 * (4.0 * std::f64::consts::PI / 3.0), "volume {v} against {exact}");
    // The model's trimmed area by hand: the box's six sides and the sphere; the grid's a
    // little less (its triangles are inscribed in the sphere), by under 1 % here.
    let model_area = 6.0 * 16.0 + 4.0 * std::f64::consts::PI;
    assert!((r.area.model - model_area).abs() < 1e-6 * model_area, "{} against {model_area}", r.area.model);
    assert!(r.area.grid < r.area.model && r.area.relative_difference > -0.01, "{:?}", r.area);
    let sphere = r.faces.iter().find(|f| (f.model_area - 4.0 * std::f64::consts::PI).abs() < 1e-6).unwrap();
    assert!(sphere.area < sphere.model_area && sphere.area > 0.99 * sphere.model_area);
    // The area the triangles cover on the sphere is its area, to far less than their deficit.
    let deficit = sphere.model_area - sphere.area;
    assert!((sphere.covered_area - sphere.model_area).abs() < 0.05 * deficit, "{sphere:?}");
    assert!(r.area.covered_difference.abs() < 0.05 * r.area.relative_difference.abs(), "{:?}", r.area);
    assert!(r.faces.iter().all(|f| f.area_warning().is_none()));
    // report.json is this report.
    let text = std::fs::read_to_string(run.out.join("report.json")).unwrap();
    let disk: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(disk["tetrahedra"].as_u64(), Some(run.grid.tets.len() as u64));
    assert_eq!(disk, serde_json::from_str::<serde_json::Value>(&r.to_json()).unwrap());
    for key in ["front", "improve", "quadrilaterals", "pyramids"] {
        assert!(disk.get(key).is_some(), "{key} in a volume grid's report");
    }
    assert!(disk["quality"]["surface_metric_edge_length"]["fraction_in_unit_range"].as_f64().unwrap() > 0.5);
    assert!(disk["quality"]["min_dihedral_deg"].as_f64().unwrap() > 5.0);
    // A surface grid's report has no volume keys.
    let surface = MeshOptions { output: Some(dir.join("surface")), surface_only: true, ..MeshOptions::default() };
    let run = mesh(&case, &surface).unwrap();
    assert_eq!(run.report.tetrahedra, 0);
    let disk: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.out.join("report.json")).unwrap()).unwrap();
    for key in ["front", "improve", "quadrilaterals", "pyramids", "layers", "volume_error"] {
        assert!(disk.get(key).is_none(), "{key} in a surface grid's report");
    }
    assert!(disk["quality"]["min_dihedral_deg"].is_null());
}

/// A bad case is refused by the library as by the command: an input failure naming the key.
#[test]
fn the_pipeline_refuses_a_bad_case_as_input() {
    let dir = testdata::Scratch::new("pipeline-bad");
    let case = dir.join("bad.toml");
    std::fs::write(&case, CASE.replace("spacing = 0.2", "spacing = -0.2")).unwrap();
    let Err(failure) = mesh(&case, &MeshOptions { output: Some(dir.join("out")), ..MeshOptions::default() }) else {
        panic!("a negative spacing was taken");
    };
    assert_eq!(failure.exit_code(), 2);
    let message = failure.to_string();
    assert!(message.contains("bad.toml") && message.contains("spacing"), "{message}");
    assert!(!dir.join("out").exists(), "files written for a refused case");
}

/// The area warning's rule, by hand, on the area the triangles cover: 1e-4 of the area, or the
/// trimming tolerance's share over the perimeter, or the measure's own uncertainty, whichever
/// is largest. A face 1.2e-3 short is named; one 5e-5 short is not; one 1e-3 short whose
/// coarse triangles make the measure uncertain by 2e-3 is not; a face with area and no
/// triangles is; the triangles' flat area (short by their chordal deficit) is not judged.
#[test]
fn a_face_whose_grid_misses_its_area_is_named() {
    use sourcegrid::report::FaceLine;
    let line = |triangles, covered_area, uncertainty| FaceLine {
        id: 7,
        triangles,
        interior_nodes: 0,
        swaps: 0,
        min_angle_deg: None,
        area: 0.8,
        covered_area,
        covered_uncertainty: uncertainty,
        model_area: 1.0,
        allowed_difference: FaceLine::allowed(1.0, 4.0, 1e-6, uncertainty),
    };
    assert_eq!(FaceLine::allowed(1.0, 4.0, 1e-6, 0.0), 1e-4);
    assert_eq!(FaceLine::allowed(1.0, 4.0, 1e-4, 0.0), 8e-4);
    let w = line(100, 0.9988, 1e-6).area_warning().expect("1.2e-3 short");
    assert!(w.contains("face 7") && w.contains("-1.20e-3"), "{w}");
    assert!(line(100, 0.99995, 1e-6).area_warning().is_none());
    assert!(line(13, 0.999, 2e-3).area_warning().is_none());
    assert!(line(0, 0.0, 0.0).area_warning().is_some());
}
