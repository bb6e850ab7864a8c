//! Every grid format written and read back: a unit cube cut into six tetrahedra around its
//! diagonal (Kuhn), its twelve boundary triangles tagged by the cube's six faces. What is read
//! must be the grid that was written — the same coordinates to the bit, the same tetrahedra,
//! the same tagged triangles — and its volume the cube's, 1. Broken files are refused with
//! the line (text formats) and what is wrong.

use mesh::format::{self, Format, NAMES};
use mesh::{Point3, SurfaceMesh, Tag, VolumeMesh};

/// The corner `k` of the unit cube: x = bit 0, y = bit 1, z = bit 2.
fn corner(k: u32) -> Point3 {
    Point3::new((k & 1) as f64, ((k >> 1) & 1) as f64, ((k >> 2) & 1) as f64)
}

/// The cube, hand-made: six tetrahedra 0-a-b-7 around the diagonal 0–7, each positive; the
/// boundary triangles (faces used once) out of the cube, tagged x-, x+, y-, y+, z-, z+.
fn cube() -> VolumeMesh {
    // Coordinates scaled and shifted so that they are not all short decimals.
    let points: Vec<Point3> = (0..8).map(|k| corner(k) * 0.7 + nalgebra::Vector3::new(0.1, -0.3, 1.0 / 3.0)).collect();
    let mut tets = Vec::new();
    for [a, b] in [[1, 3], [3, 2], [2, 6], [6, 4], [4, 5], [5, 1]] {
        let t = [0u32, a, b, 7];
        let [p, q, r, s] = t.map(corner);
        let positive = (q - p).cross(&(r - p)).dot(&(s - p)) > 0.0;
        tets.push(if positive { t } else { [0, b, a, 7] });
    }
    let mut triangles = Vec::new();
    let mut tag_of = Vec::new();
    for t in &tets {
        let [a, b, c, d] = *t;
        for f in [[a, c, b], [a, b, d], [a, d, c], [b, c, d]] {
            let mut key = f;
            key.sort_unstable();
            let shared = tets.iter().filter(|u| key.iter().all(|v| u.contains(v))).count();
            if shared == 1 {
                // The face lies on a cube face: the coordinate all three corners share.
                let (axis, side) = (0..3)
                    .flat_map(|axis| [(axis, 0.0), (axis, 1.0)])
                    .find(|&(axis, side)| f.iter().all(|&v| corner(v)[axis] == side))
                    .expect("a boundary face lies on a cube face");
                triangles.push(f);
                tag_of.push(2 * axis as u32 + side as u32);
            }
        }
    }
    assert_eq!(triangles.len(), 12);
    let tags = ["x-", "x+", "y-", "y+", "z-", "z+"]
        .iter()
        .enumerate()
        .map(|(k, n)| Tag { name: n.to_string(), bc: [5000, 4000, 3000][k / 2] })
        .collect();
    VolumeMesh::tetrahedral(SurfaceMesh { points, faces: tag_of.clone(), triangles, tag_of, tags }, tets)
}

/// Triangles as (tag name, nodes turned so the smallest comes first), sorted: the same set in
/// any order and any rotation, orientation kept.
fn tagged(grid: &VolumeMesh) -> Vec<(String, [u32; 3])> {
    let s = &grid.surface;
    let mut v: Vec<(String, [u32; 3])> = s
        .triangles
        .iter()
        .zip(&s.tag_of)
        .map(|(t, &g)| {
            let r = (0..3).min_by_key(|&r| t[r]).unwrap();
            (s.tags[g as usize].name.clone(), [t[r], t[(r + 1) % 3], t[(r + 2) % 3]])
        })
        .collect();
    v.sort();
    v
}

fn folder(name: &str) -> testdata::Scratch {
    testdata::Scratch::new(&format!("formats-{name}"))
}

#[test]
fn every_volume_format_reads_back_the_grid_it_wrote() {
    let grid = cube();
    let dir = folder("roundtrip");
    // CGNS has its own tests (tests/cgns.rs), with the cargo feature `cgns`.
    for name in NAMES.iter().filter(|n| !["stl", "cgns"].contains(n)) {
        let f = Format::from_name(name).unwrap();
        let files = format::write(&grid, f, &dir, "cube").unwrap();
        let back = format::read(&files[0]).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(back.surface.points, grid.surface.points, "{name}: coordinates to the bit");
        assert_eq!(back.tets, grid.tets, "{name}");
        assert!((back.volume() - 0.7f64.powi(3)).abs() < 1e-15, "{name}: volume {}", back.volume());
        if *name == "vtu" {
            // VTU keeps the tag numbers, not the names.
            let mut want = tagged(&grid);
            for (n, _) in want.iter_mut() {
                let k = ["x-", "x+", "y-", "y+", "z-", "z+"].iter().position(|x| x == n).unwrap();
                *n = format!("tag {}", k + 1);
            }
            want.sort();
            assert_eq!(tagged(&back), want, "{name}");
        } else {
            assert_eq!(tagged(&back), tagged(&grid), "{name}: triangles and their tags");
        }
        if name.ends_with("ugrid") {
            let bcs: Vec<i32> = back.surface.tags.iter().map(|t| t.bc).collect();
            assert_eq!(bcs, [5000, 5000, 4000, 4000, 3000, 3000], "{name}: FUN3D numbers from the .mapbc");
        }
        if *name == "cogsg" {
            // USM3D's numbers: far field 3, viscous wall 4, inviscid surface 5.
            let bcs: Vec<i32> = back.surface.tags.iter().map(|t| t.bc).collect();
            assert_eq!(bcs, [3, 3, 4, 4, 5, 5]);
        }
        assert!(
            std::fs::read_dir(&dir).unwrap().all(|e| !e.unwrap().file_name().to_string_lossy().ends_with(".part")),
            "no temporary file left"
        );
    }
}

#[test]
fn stl_reads_back_the_boundary() {
    let grid = cube();
    let dir = folder("stl");
    let files = format::write(&grid, Format::Stl, &dir, "cube").unwrap();
    let back = format::read(&files[0]).unwrap();
    assert!(back.tets.is_empty());
    assert_eq!(back.surface.points.len(), 8, "corners merged");
    let coords = |g: &VolumeMesh| {
        let mut v: Vec<(String, [[u64; 3]; 3])> = g
            .surface
            .triangles
            .iter()
            .zip(&g.surface.tag_of)
            .map(|(t, &k)| {
                let c = t.map(|v| g.surface.points[v as usize].coords.map(f64::to_bits).into());
                let r = (0..3).min_by_key(|&r| c[r]).unwrap();
                (g.surface.tags[k as usize].name.clone(), [c[r], c[(r + 1) % 3], c[(r + 2) % 3]])
            })
            .collect();
        v.sort();
        v
    };
    assert_eq!(coords(&back), coords(&grid));
}

#[test]
fn a_cogsg_without_its_bc_file_takes_the_tetrahedra_s_free_faces() {
    let grid = cube();
    let dir = folder("cogsg-alone");
    let files = format::write(&grid, Format::Cogsg, &dir, "cube").unwrap();
    std::fs::remove_file(dir.join("cube.bc")).unwrap();
    let back = format::read(&files[0]).unwrap();
    // The triangles as sorted node sets, in order.
    let sets = |g: &VolumeMesh| {
        let mut v: Vec<[u32; 3]> = g.surface.triangles.iter().map(|t| mesh::volume::face_key(*t)).collect();
        v.sort_unstable();
        v
    };
    let (got, want) = (sets(&back), sets(&grid));
    assert_eq!(got, want);
}

/// Write `text` as `name` in a fresh folder and read it.
fn read_text(name: &str, text: &[u8]) -> Result<VolumeMesh, format::ReadError> {
    let dir = folder(&format!("bad-{}", name.replace('.', "-")));
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    format::read(&p)
}

#[test]
fn truncated_files_are_refused_in_every_format() {
    let grid = cube();
    let dir = folder("truncated");
    // A CGNS file is read through its library, from a path (tests/cgns.rs truncates one).
    for name in NAMES.iter().filter(|n| **n != "cgns") {
        let f = Format::from_name(name).unwrap();
        let files = format::write(&grid, f, &dir, "cube").unwrap();
        let bytes = std::fs::read(&files[0]).unwrap();
        for mut cut in [bytes.len() / 3, bytes.len() * 2 / 3, bytes.len() - 9] {
            // An STL cut right after one of its solids is a complete STL: cut inside the line.
            let last_line = |cut: usize| {
                let head = bytes[..cut].strip_suffix(b"\n").unwrap_or(&bytes[..cut]);
                head.split(|&c| c == b'\n').next_back().unwrap_or(b"").starts_with(b"endsolid")
            };
            while last_line(cut) {
                cut -= 1;
            }
            let file = files[0].file_name().unwrap().to_string_lossy().into_owned();
            let e = read_text(&file, &bytes[..cut]).err();
            assert!(e.is_some(), "{name} cut at {cut} of {} bytes was accepted", bytes.len());
        }
    }
}

#[test]
fn hostile_counts_are_refused_before_allocating() {
    // 10¹² nodes claimed in a file of a few bytes; 2·10⁹ tetrahedra; a negative count.
    for (name, text, want) in [
        ("a.ugrid", &b"1000000000000 0 0 0 0 0 0\n0 0 0\n"[..], "cannot hold"),
        ("b.ugrid", b"4 0 0 2000000000 0 0 0\n", "cannot hold"),
        ("c.ugrid", b"-4 0 0 0 0 0 0\n", "negative"),
        ("d.su2", b"NDIME= 3\nNELEM= 99999999999\n", "cannot hold"),
        ("e.msh", b"$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n123456789012\n1 0 0 0\n", "cannot hold"),
    ] {
        let e = read_text(name, text).expect_err(name);
        assert!(e.message.contains(want), "{name}: {e}");
    }
}

#[test]
fn a_garbled_value_is_named_with_its_line() {
    let grid = cube();
    let dir = folder("garbled");
    for (name, line) in [("ugrid", 5), ("msh", 30), ("msh2", 12), ("su2", 4), ("vtu", 8)] {
        let files = format::write(&grid, Format::from_name(name).unwrap(), &dir, "cube").unwrap();
        let text = std::fs::read_to_string(&files[0]).unwrap();
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        // Replace the line's first number by a word.
        let l = &mut lines[line - 1];
        let first = l.split_whitespace().next().unwrap().to_string();
        *l = l.replacen(&first, "x1y", 1);
        let file = files[0].file_name().unwrap().to_string_lossy().into_owned();
        let e = read_text(&file, lines.join("\n").as_bytes()).expect_err(name);
        assert_eq!(e.line, Some(line), "{name}: {e}");
        assert!(e.to_string().contains(&format!("{file}:{line}:")), "{e}");
    }
}

#[test]
fn out_of_range_nodes_and_unread_cells_are_named() {
    let e = read_text("n.ugrid", b"3 1 0 0 0 0 0\n0 0 0\n1 0 0\n0 1 0\n1 2 4\n1\n").unwrap_err();
    assert!(e.message.contains("node 4 is not in 1..=3"), "{e}");
    let e = read_text("h.ugrid", b"8 0 0 0 0 0 1\n").unwrap_err();
    assert!(e.message.contains("1 hexahedra"), "{e}");
    let e = read_text("b.msh", b"$MeshFormat\n4.1 1 8\n").unwrap_err();
    assert!(e.message.contains("binary"), "{e}");
    let e = read_text("x.grid", b"").unwrap_err();
    assert!(e.message.contains("unknown grid format"), "{e}");
}

/// The unit cube as two prisms over the bottom triangles 0-1-3 and 0-3-2 (each turned towards
/// its top, node k + 4 above node k), bounded by four triangles (z−, z+) and four
/// quadrilaterals (the sides), all turned out of the cube.
fn prism_cube() -> VolumeMesh {
    let points: Vec<Point3> = (0..8).map(corner).collect();
    let triangles = vec![[0, 3, 1], [0, 2, 3], [4, 5, 7], [4, 7, 6]];
    let tag_of = vec![0, 0, 1, 1];
    let tags = ["bottom", "top", "sides"].iter().map(|n| Tag { name: n.to_string(), bc: 3000 }).collect();
    let mut grid =
        VolumeMesh::tetrahedral(SurfaceMesh { points, faces: tag_of.clone(), triangles, tag_of, tags }, Vec::new());
    grid.prisms = vec![[0, 1, 3, 4, 5, 7], [0, 3, 2, 4, 7, 6]];
    grid.quads = vec![[0, 1, 5, 4], [1, 3, 7, 5], [3, 2, 6, 7], [2, 0, 4, 6]];
    grid.quad_faces = vec![2; 4];
    grid.quad_tag_of = vec![2; 4];
    grid
}

#[test]
fn prisms_and_quadrilaterals_round_trip_where_the_format_holds_them() {
    let grid = prism_cube();
    assert!((grid.volume() - 1.0).abs() < 1e-12, "{}", grid.volume());
    for name in ["ugrid", "b8.ugrid", "lb8.ugrid", "vtu", "su2", "msh", "msh2"] {
        let dir = folder(&format!("prisms-{name}"));
        let files = format::write(&grid, Format::from_name(name).unwrap(), &dir, "cube").unwrap();
        let back = format::read(&files[0]).unwrap();
        assert_eq!(back.prisms, grid.prisms, "{name}");
        assert_eq!(back.quads, grid.quads, "{name}");
        assert_eq!(back.surface.points, grid.surface.points, "{name}");
        assert_eq!(back.surface.triangles, grid.surface.triangles, "{name}");
        let quad_tags: Vec<&str> =
            back.quad_tag_of.iter().map(|&t| back.surface.tags[t as usize].name.as_str()).collect();
        // VTU holds tag numbers (the written third tag is 3); UGRID's .mapbc, SU2's markers and
        // Gmsh's physical names hold the names.
        let expected = if name == "vtu" { "tag 3" } else { "sides" };
        assert_eq!(quad_tags, vec![expected; 4], "{name}");
        assert!((back.volume() - 1.0).abs() < 1e-12, "{name}: {}", back.volume());
        let _ = std::fs::remove_dir_all(&dir);
    }
    // VGRID's set is tetrahedral by design.
    let dir = folder("prisms-cogsg");
    let e = format::write(&grid, Format::Cogsg, &dir, "cube").unwrap_err();
    assert!(e.to_string().contains("prism"), "{e}");
    assert!(std::fs::read_dir(&dir).unwrap().next().is_none(), "a refused grid left a file");
    let _ = std::fs::remove_dir_all(&dir);
}
