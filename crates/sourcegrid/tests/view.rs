//! `sourcegrid view` through the binary: the page's data read back from the page itself (its
//! JSON, its arrays inflated here with base64 and flate2) against hand-computed values — the
//! sources' lines and shapes, the spacing on every cut pixel against the growth law, a grid's cut
//! cells against the grid file — bad input refused with nothing written, and (with the
//! independent checks on) three pages driven in headless Chromium by
//! `tests/independent/browse_view.py`.

mod common;

use std::io::Read;
use std::path::{Path, PathBuf};

use base64::Engine;
use common::{bin, python, root};
use serde_json::Value;

/// Write the page of `case` (with `grid`) to `page`; its scene.
fn view(case: &Path, grid: Option<&Path>, page: &Path) -> Value {
    let mut cmd = bin();
    cmd.arg("view").arg(case).arg("-o").arg(page);
    if let Some(g) = grid {
        cmd.arg("-g").arg(g);
    }
    let out = cmd.output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    scene(&std::fs::read_to_string(page).unwrap())
}

/// The scene JSON inside a page.
fn scene(html: &str) -> Value {
    let open = r#"<script type="application/json" id="scene">"#;
    let start = html.find(open).expect("the page holds its scene") + open.len();
    let end = start + html[start..].find("</script>").unwrap();
    serde_json::from_str(&html[start..end]).unwrap()
}

/// A blob's bytes: base64, then zlib.
fn bytes(blob: &Value) -> Vec<u8> {
    let packed = base64::engine::general_purpose::STANDARD.decode(blob["data"].as_str().unwrap()).unwrap();
    let mut out = Vec::new();
    flate2::read::ZlibDecoder::new(&packed[..]).read_to_end(&mut out).unwrap();
    out
}

fn f32s(blob: &Value) -> Vec<f32> {
    bytes(blob).chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect()
}

fn u32s(blob: &Value) -> Vec<u32> {
    bytes(blob).chunks_exact(4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect()
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

/// A stack's spacing at every pixel: codes Sub-filtered per row, h = lo·(hi/lo)^(q/65535).
fn stack_spacing(range: &Value, stack: &Value) -> Vec<f64> {
    let width = stack["width"].as_u64().unwrap() as usize;
    let mut q: Vec<u16> = bytes(&stack["codes"]).chunks_exact(2).map(|b| u16::from_le_bytes([b[0], b[1]])).collect();
    for row in q.chunks_mut(width) {
        for i in 1..row.len() {
            row[i] = row[i].wrapping_add(row[i - 1]);
        }
    }
    let (lo, hi) = (num(&range[0]), num(&range[1]));
    q.into_iter().map(|q| lo * (hi / lo).powf(q as f64 / 65535.0)).collect()
}

/// The lines (1-based) of the `[[source]]` headers of a case file and the kinds below them,
/// read from its text.
fn tables(text: &str) -> Vec<(String, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (k, l) in lines.iter().enumerate() {
        if l.trim() == "[[source]]" {
            let kind = lines[k + 1..]
                .iter()
                .take_while(|l| !l.trim_start().starts_with('['))
                .find_map(|l| l.trim().strip_prefix("kind = \""))
                .map(|s| s.trim_end_matches('"').to_string())
                .unwrap();
            out.push((kind, k + 1));
        }
    }
    out
}

/// One point source of spacing 0.1 in a box, linear growth Γ = 0.2 (Ω = 0), Δs_max = 1: its
/// spacing at distance r is 0.1 + 0.2 r (eq. 4 with a = 1), up to 1; a stretched cylinder, a
/// line and a hollow sphere far from the point.
const CASE: &str = "\
[geometry]
farfield = { kind = \"box\", min = [-6, -6, -6], max = [6, 6, 6] }

[sizing]
growth = 0.2
exp_growth = 0.0
min_spacing = 0.01
max_spacing = 1.0

# the point
[[source]]
kind = \"point\"
center = [0.5, 0.25, -0.5]
spacing = 0.1
# the wake
[[source]]
name = \"wake\"
kind = \"cylinder\"
end1 = [1, 2, 3]
end2 = [5, 2, 3]
radius = 0.5
spacing = 0.3
stretch = { ratio = 4.0, mode = \"axial\" }

[[source]]
kind = \"line\"
a = [-4, -4, 4]
b = [-2, -4, 4]
spacing = [0.2, 0.4]

[[source]]
kind = \"sphere\"
center = [-4, 4, -4]
radius = 1.5
inner_radius = 0.8
spacing = 0.5
";

fn mesh_vertices(source: &Value) -> Vec<Vec<[f64; 3]>> {
    let meshes = source["drawing"]["meshes"].as_array().unwrap();
    meshes
        .iter()
        .map(|m| m["positions"].as_array().unwrap().chunks(3).map(|p| [num(&p[0]), num(&p[1]), num(&p[2])]).collect())
        .collect()
}

#[test]
fn the_page_holds_every_source_table_at_its_line_drawn_to_its_shape() {
    let dir = testdata::Scratch::new("view-sources");
    let case = dir.join("sources.toml");
    std::fs::write(&case, CASE).unwrap();
    let page = dir.join("sources.html");
    let s = view(&case, None, &page);
    let html = std::fs::read_to_string(&page).unwrap();
    for attr in ["src=\"http", "href=\"http", "src='http", "href='http", "<link", "import("] {
        assert!(!html.contains(attr), "the page must fetch nothing: {attr}");
    }
    let got: Vec<(String, usize)> = s["sources"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| (v["kind"].as_str().unwrap().to_string(), v["line"].as_u64().unwrap() as usize))
        .collect();
    let want: Vec<(String, usize)> = [("point", 11), ("cylinder", 16), ("line", 25), ("sphere", 31)]
        .iter()
        .map(|(k, l)| (k.to_string(), *l))
        .collect();
    assert_eq!(got, want);
    assert_eq!(tables(CASE), want, "the test's own reading of its case");
    assert_eq!(s["sources"][1]["name"], "wake");
    assert!(s["sources"][0]["text"].as_str().unwrap().starts_with("[[source]]\nkind = \"point\""));
    assert!(
        !s["sources"][0]["text"].as_str().unwrap().contains("# the wake"),
        "a comment after a table is not its text"
    );

    // The point's core: 0.1 + 0.2 r = 2 · 0.1 at r = 0.5; its reach: 0.1 + 0.2 r = 1 at r = 4.5.
    let radii = &s["sources"][0]["drawing"]["radii"];
    for (k, want) in [(0, 0.5), (1, 4.5)] {
        assert!((num(&radii[k][0]) - want).abs() < 1e-6, "radius {k}: {radii}");
    }
    let centre = [0.5, 0.25, -0.5];
    for (mesh, r) in mesh_vertices(&s["sources"][0]).iter().zip([0.5, 4.5]) {
        for p in mesh {
            let d = ((p[0] - centre[0]).powi(2) + (p[1] - centre[1]).powi(2) + (p[2] - centre[2]).powi(2)).sqrt();
            assert!((d - r).abs() < 1e-5 * r.max(1.0), "a point source's sphere of radius {r}: {d}");
        }
    }
    // The cylinder's vertices are on its axis or at its radius, between its ends; its arrows run
    // along the axis.
    for p in &mesh_vertices(&s["sources"][1])[0] {
        let rho = ((p[1] - 2.0).powi(2) + (p[2] - 3.0).powi(2)).sqrt();
        assert!(rho < 1e-5 || (rho - 0.5).abs() < 1e-5, "radius {rho}");
        assert!((1.0 - 1e-5..=5.0 + 1e-5).contains(&p[0]), "x {}", p[0]);
    }
    let arrows: Vec<f64> = s["sources"][1]["drawing"]["arrows"].as_array().unwrap().iter().map(num).collect();
    assert!(!arrows.is_empty());
    for a in arrows.chunks(6) {
        assert!((a[1] - a[4]).abs() < 1e-5 && (a[2] - a[5]).abs() < 1e-5 && (a[3] - a[0]).abs() > 0.1, "{a:?}");
    }
    assert!(s["sources"][0]["drawing"]["arrows"].as_array().unwrap().is_empty(), "an isotropic source has no arrows");
    // The hollow sphere: its outer and inner walls.
    let walls = mesh_vertices(&s["sources"][3]);
    assert_eq!(walls.len(), 2);
    for (wall, r) in walls.iter().zip([1.5, 0.8]) {
        for p in wall {
            let d = ((p[0] + 4.0).powi(2) + (p[1] - 4.0).powi(2) + (p[2] + 4.0).powi(2)).sqrt();
            assert!((d - r).abs() < 1e-5, "sphere wall {r}: {d}");
        }
    }
}

#[test]
fn every_cut_pixel_holds_the_growth_laws_spacing() {
    let dir = testdata::Scratch::new("view-cuts");
    let case = dir.join("point.toml");
    let text: String = CASE.split("[[source]]\nname").next().unwrap().to_string();
    std::fs::write(&case, &text).unwrap();
    let s = view(&case, None, &dir.join("point.html"));
    let centre = [0.5, 0.25, -0.5];
    let (mut pixels, mut worst) = (0, 0.0f64);
    for stack in s["cuts"]["stacks"].as_array().unwrap() {
        let h = stack_spacing(&s["cuts"]["range"], stack);
        let (w, ht) = (stack["width"].as_u64().unwrap() as usize, stack["height"].as_u64().unwrap() as usize);
        let axis = stack["axis"].as_u64().unwrap() as usize;
        let [a, b] = [0, 1].map(|k| stack["plane_axes"][k].as_u64().unwrap() as usize);
        let e = &stack["extent"];
        let values: Vec<f64> = stack["values"].as_array().unwrap().iter().map(num).collect();
        assert_eq!(values.len(), 33);
        assert_eq!(h.len(), values.len() * w * ht);
        for (k, &value) in values.iter().enumerate() {
            for j in 0..ht {
                for i in 0..w {
                    let mut x = [0.0; 3];
                    x[axis] = value;
                    x[a] = num(&e[0][0]) + (num(&e[0][1]) - num(&e[0][0])) * (i as f64 + 0.5) / w as f64;
                    x[b] = num(&e[1][0]) + (num(&e[1][1]) - num(&e[1][0])) * (j as f64 + 0.5) / ht as f64;
                    let r = (0..3).map(|d| (x[d] - centre[d]).powi(2)).sum::<f64>().sqrt();
                    let want = (0.1 + 0.2 * r).min(1.0);
                    let got = h[(k * ht + j) * w + i];
                    let e = (got / want - 1.0).abs();
                    assert!(e < 5e-3, "{x:?}: {got} vs the law's {want}");
                    worst = worst.max(e);
                    pixels += 1;
                }
            }
        }
        let least = num(&stack["min_spacing"][values.len() / 2]);
        assert!(least >= 0.1 * (1.0 - 1e-9), "{least}");
    }
    assert!(pixels > 3 * 33 * 200 * 200, "{pixels} pixels");
    eprintln!("{pixels} pixels, the largest relative difference {worst:.2e}");
}

/// A small grid of a sphere in a box (meshed once per test run).
fn small_grid(dir: &Path) -> (PathBuf, PathBuf) {
    let case = dir.join("small.toml");
    std::fs::write(
        &case,
        "[geometry]\nfarfield = { kind = \"box\", min = [-2, -2, -2], max = [2, 2, 2] }\n\
         [[geometry.primitive]]\nkind = \"sphere\"\ncenter = [0, 0, 0]\nradius = 0.6\ntag = \"ball\"\n\
         [sizing]\nmax_spacing = 0.7\n\
         [[source]]\nkind = \"surface\"\nfaces = \"ball\"\nspacing = 0.1\n\
         [output]\nformats = [\"ugrid\"]\n",
    )
    .unwrap();
    let out = bin().arg("mesh").arg(&case).arg("-o").arg(dir.join("out")).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    (case, dir.join("out/small.ugrid"))
}

#[test]
fn a_grid_given_is_drawn_by_its_boundary_and_cut_by_every_plane_it_crosses() {
    let dir = testdata::Scratch::new("view-grid");
    let (case, ugrid) = small_grid(&dir);
    let s = view(&case, Some(&ugrid), &dir.join("small.html"));
    let grid = mesh::format::read(&ugrid).unwrap();
    assert_eq!(s["faces"]["count"].as_u64().unwrap() as usize, grid.surface.triangles.len());
    let g = &s["grid"];
    assert_eq!(g["cells"].as_u64().unwrap() as usize, grid.tets.len());
    let positions = f32s(&s["faces"]["positions"]);
    assert_eq!(positions.len(), 3 * grid.surface.points.len());
    let held = u32s(&g["tets"]);
    let planes: Vec<(usize, Vec<f64>)> = s["cuts"]["stacks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|st| (st["axis"].as_u64().unwrap() as usize, st["values"].as_array().unwrap().iter().map(num).collect()))
        .collect();
    let crosses = |t: &[u32; 4]| {
        planes.iter().any(|(axis, values)| {
            let x: Vec<f64> = t.iter().map(|&v| grid.surface.points[v as usize][*axis]).collect();
            let (lo, hi) =
                (x.iter().copied().fold(f64::INFINITY, f64::min), x.iter().copied().fold(f64::MIN, f64::max));
            values.iter().any(|&v| lo <= v && v <= hi)
        })
    };
    let want: Vec<u32> = grid.tets.iter().filter(|t| crosses(t)).flatten().copied().collect();
    assert!(!want.is_empty() && want.len() < 4 * grid.tets.len(), "{} of {}", want.len() / 4, grid.tets.len());
    assert_eq!(held, want, "the page holds exactly the tetrahedra crossing a plane, in the grid's order");
    assert_eq!(g["cells_held"].as_u64().unwrap() as usize, want.len() / 4);
}

#[test]
fn bad_input_to_view_is_refused_with_nothing_written() {
    let dir = testdata::Scratch::new("view-bad");
    let case = dir.join("ok.toml");
    std::fs::write(&case, CASE).unwrap();
    let refused = |args: &[&std::ffi::OsStr], names: &str, page: &Path| {
        let out = bin().arg("view").args(args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(names), "{args:?}: the message must name {names}: {err}");
        assert!(!page.exists(), "{args:?}: nothing may be written");
    };
    let missing = dir.join("no/such/folder/page.html");
    refused(&[case.as_os_str(), "-o".as_ref(), missing.as_os_str()], &missing.display().to_string(), &missing);
    let page = dir.join("page.html");
    let no_grid = dir.join("none.ugrid");
    refused(
        &[case.as_os_str(), "-g".as_ref(), no_grid.as_os_str(), "-o".as_ref(), page.as_os_str()],
        &no_grid.display().to_string(),
        &page,
    );
    let garbled = dir.join("garbled.ugrid");
    std::fs::write(&garbled, "3 1 0 0 0 0 0\nnot numbers\n").unwrap();
    refused(
        &[case.as_os_str(), "-g".as_ref(), garbled.as_os_str(), "-o".as_ref(), page.as_os_str()],
        &garbled.display().to_string(),
        &page,
    );
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, CASE.replace("spacing = 0.3", "spacing = -0.3")).unwrap();
    refused(&[bad.as_os_str(), "-o".as_ref(), page.as_os_str()], &format!("{}:22", bad.display()), &page);
}

/// The colours of the tags a page opens with, and what the browser must find.
fn expected(case: &Path, scene: &Value) -> Value {
    let text = std::fs::read_to_string(case).unwrap();
    let sources: Vec<Value> =
        tables(&text).into_iter().map(|(kind, line)| serde_json::json!({ "kind": kind, "line": line })).collect();
    let shown: Vec<Value> = scene["tags"].as_array().unwrap().iter().filter(|t| t["shown"] == true).cloned().collect();
    serde_json::json!({ "sources": sources, "faces": scene["model_faces"], "shown_tags": shown })
}

#[test]
fn three_pages_draw_and_answer_in_headless_chromium() {
    let dir = testdata::Scratch::new("view-browser");
    let (small, ugrid) = small_grid(&dir);
    let pages = [
        (root().join("docs/cases/sources.toml"), None),
        (root().join("examples/wing-body.toml"), None),
        (small, Some(ugrid)),
    ];
    for (case, grid) in pages {
        let stem = case.file_stem().unwrap().to_string_lossy().into_owned();
        let page = dir.join(format!("{stem}.html"));
        let s = view(&case, grid.as_deref(), &page);
        let want = dir.join(format!("{stem}.json"));
        std::fs::write(&want, expected(&case, &s).to_string()).unwrap();
        let shot = dir.join(format!("{stem}.png"));
        let Some(out) = python("browse_view.py", &[page.as_os_str(), want.as_os_str(), shot.as_os_str()]) else {
            return;
        };
        let r: Value = serde_json::from_slice(&out).unwrap();
        let sources = s["sources"].as_array().unwrap().len();
        assert_eq!(r["clicked"].as_array().unwrap().len(), sources, "{stem}: every source clicked: {r}");
        eprintln!("{stem}: ready in {:.2} s in the browser", num(&r["ready_seconds"]));
    }
}
