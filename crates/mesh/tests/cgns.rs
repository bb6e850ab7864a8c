//! CGNS (cargo feature `cgns`): grids written through the CGNS library, checked by Debian's
//! cgns-convert tools — `cgnscheck` finds no error, `cgns_to_aflr3` reads them back to the same
//! node, cell and face counts and the same boundary ids as our UGRID of the same grid — and read
//! back by our reader to the grid that was written, tags, BC types and FUN3D numbers included.
#![cfg(feature = "cgns")]

use std::path::Path;
use std::process::Command;

use mesh::format::{self, Format};
use mesh::{Point3, SurfaceMesh, Tag, VolumeMesh};

fn corner(k: u32) -> Point3 {
    Point3::new((k & 1) as f64, ((k >> 1) & 1) as f64, ((k >> 2) & 1) as f64)
}

/// The unit cube as six tetrahedra round its diagonal 0–7, its twelve boundary triangles turned
/// out and tagged by side: x− and x+ far field (5000), y− and y+ viscous walls (4000), z−
/// symmetry (6663), z+ a number CGNS has no type for (7011).
fn kuhn_cube() -> VolumeMesh {
    let points: Vec<Point3> = (0..8).map(corner).collect();
    let mut tets = Vec::new();
    for [a, b] in [[1, 3], [3, 2], [2, 6], [6, 4], [4, 5], [5, 1]] {
        let [p, q, r, s] = [0u32, a, b, 7].map(corner);
        tets.push(if (q - p).cross(&(r - p)).dot(&(s - p)) > 0.0 { [0, a, b, 7] } else { [0, b, a, 7] });
    }
    let (mut triangles, mut tag_of) = (Vec::new(), Vec::new());
    for &[a, b, c, d] in &tets {
        for f in [[a, c, b], [a, b, d], [a, d, c], [b, c, d]] {
            if tets.iter().filter(|u| f.iter().all(|v| u.contains(v))).count() == 1 {
                let (axis, side) = (0..3)
                    .flat_map(|axis| [(axis, 0.0), (axis, 1.0)])
                    .find(|&(axis, side)| f.iter().all(|&v| corner(v)[axis] == side))
                    .expect("a boundary face lies on a side");
                triangles.push(f);
                tag_of.push(2 * axis as u32 + side as u32);
            }
        }
    }
    let tags = [("xmin", 5000), ("xmax", 5000), ("ymin", 4000), ("ymax", 4000), ("zmin", 6663), ("zmax", 7011)]
        .map(|(n, bc)| Tag { name: n.into(), bc })
        .to_vec();
    VolumeMesh::tetrahedral(SurfaceMesh { points, faces: tag_of.clone(), triangles, tag_of, tags }, tets)
}

/// The unit cube as two prisms over its bottom triangles (each turned to its top), and a
/// pyramid on the cube's side x = 1 (apex at x = 2): the bottom's two triangles and the other
/// three sides' quadrilaterals in one tag (a MIXED section), the top's two triangles and the
/// pyramid's four another. Volume 1 + 1/3.
fn mixed_box() -> VolumeMesh {
    let mut points: Vec<Point3> = (0..8).map(corner).collect();
    points.push(Point3::new(2.0, 0.5, 0.5));
    let triangles = vec![[0, 3, 1], [0, 2, 3], [4, 5, 7], [4, 7, 6], [1, 3, 8], [3, 7, 8], [7, 5, 8], [5, 1, 8]];
    let tag_of = vec![0, 0, 1, 1, 1, 1, 1, 1];
    let tags = vec![Tag { name: "wall".into(), bc: 4000 }, Tag { name: "roof".into(), bc: 5000 }];
    let mut grid =
        VolumeMesh::tetrahedral(SurfaceMesh { points, faces: tag_of.clone(), triangles, tag_of, tags }, Vec::new());
    grid.prisms = vec![[0, 1, 3, 4, 5, 7], [0, 3, 2, 4, 7, 6]];
    grid.pyramids = vec![[1, 3, 7, 5, 8]];
    grid.quads = vec![[0, 1, 5, 4], [3, 2, 6, 7], [2, 0, 4, 6]];
    grid.quad_faces = vec![0; 3];
    grid.quad_tag_of = vec![0; 3];
    assert!((grid.volume() - 4.0 / 3.0).abs() < 1e-12, "{}", grid.volume());
    grid
}

fn run(program: &str, args: &[&Path]) -> (bool, String) {
    let out = Command::new(program)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("{program}: {e} (Debian: apt install cgns-convert)"));
    (out.status.success(), format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr)))
}

/// Boundary faces as (tag name, nodes from the smallest, turn kept), sorted.
fn faces(grid: &VolumeMesh) -> Vec<(String, Vec<u32>)> {
    let s = &grid.surface;
    let turned = |c: &[u32]| {
        let r = (0..c.len()).min_by_key(|&r| c[r]).unwrap_or(0);
        (0..c.len()).map(|k| c[(r + k) % c.len()]).collect::<Vec<u32>>()
    };
    let mut v: Vec<(String, Vec<u32>)> = s
        .triangles
        .iter()
        .zip(&s.tag_of)
        .map(|(c, &t)| (s.tags[t as usize].name.clone(), turned(c)))
        .chain(grid.quads.iter().zip(&grid.quad_tag_of).map(|(c, &t)| (s.tags[t as usize].name.clone(), turned(c))))
        .collect();
    v.sort();
    v
}

#[test]
fn a_cgns_grid_reads_back_as_it_was_written() {
    for (name, grid) in [("kuhn", kuhn_cube()), ("mixed", mixed_box())] {
        let dir = testdata::Scratch::new(&format!("cgns-back-{name}"));
        let files = format::write(&grid, Format::Cgns, &dir, name).unwrap();
        assert_eq!(files, vec![dir.join(format!("{name}.cgns"))]);
        let back = format::read(&files[0]).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(back.surface.points, grid.surface.points, "{name}: coordinates to the bit");
        assert_eq!((&back.tets, &back.prisms, &back.pyramids), (&grid.tets, &grid.prisms, &grid.pyramids), "{name}");
        assert_eq!(faces(&back), faces(&grid), "{name}: boundary faces and their tags");
        assert_eq!(back.surface.tags, grid.surface.tags, "{name}: names and FUN3D numbers");
        assert!((back.volume() - grid.volume()).abs() < 1e-15, "{name}");
        assert!(std::fs::read_dir(&*dir).unwrap().all(|e| !e
            .unwrap()
            .file_name()
            .to_string_lossy()
            .ends_with(".part")));
    }
}

#[test]
fn cgnscheck_finds_no_error_and_cgns_to_aflr3_reads_the_counts_and_ids_of_our_ugrid() {
    for (name, grid) in [("kuhn", kuhn_cube()), ("mixed", mixed_box())] {
        let dir = testdata::Scratch::new(&format!("cgns-tools-{name}"));
        let cgns = format::write(&grid, Format::Cgns, &dir, name).unwrap().remove(0);
        let (ok, text) = run("cgnscheck", &[&cgns]);
        assert!(ok && !text.contains("ERROR"), "{name}: cgnscheck:\n{text}");
        // The Kuhn cube is a grid as the pipeline makes them: no warning either (its coordinates
        // carry a data class and their dimensions).
        assert!(name != "kuhn" || !text.contains("WARNING"), "{name}: cgnscheck:\n{text}");
        // cgns_to_aflr3 -f: an ASCII UGRID and its .mapbc, from the CGNS file alone.
        let (ugrid, mapbc) = (dir.join("theirs.ugrid"), dir.join("theirs.mapbc"));
        let (ok, text) = run("cgns_to_aflr3", &[Path::new("-f"), &cgns, &ugrid, &mapbc]);
        assert!(ok, "{name}: cgns_to_aflr3:\n{text}");
        let theirs = format::read(&ugrid).unwrap_or_else(|e| panic!("{name}: {e}"));
        let ours =
            format::read(&format::write(&grid, Format::from_name("ugrid").unwrap(), &dir, "ours").unwrap()[0]).unwrap();
        let counts = |g: &VolumeMesh| {
            (
                g.surface.points.len(),
                g.tets.len(),
                g.pyramids.len(),
                g.prisms.len(),
                g.surface.triangles.len(),
                g.quads.len(),
            )
        };
        assert_eq!(counts(&theirs), counts(&ours), "{name}");
        assert_eq!(theirs.surface.points, ours.surface.points, "{name}");
        assert!((theirs.volume() - ours.volume()).abs() < 1e-12, "{name}");
        // Its .mapbc names each boundary id by its BC: the same faces, turned the same way, under
        // the same names.
        assert_eq!(faces(&theirs), faces(&ours), "{name}: boundary faces and their names");
        // Its numbers are FUN3D's for far field and viscous walls (its own elsewhere).
        for (t, o) in theirs.surface.tags.iter().zip(&ours.surface.tags) {
            if [4000, 5000].contains(&o.bc) {
                assert_eq!(t, o, "{name}");
            }
        }
        eprintln!("{name}: cgns_to_aflr3's .mapbc:\n{}", std::fs::read_to_string(&mapbc).unwrap_or_default());
    }
}

/// The BC types and families as a reader other than ours lists them: `cgnscheck -v` prints each
/// family with its FamilyBC type, and each BC with its type, grid location and family.
#[test]
fn each_tag_is_a_bc_of_its_type_and_a_family_of_its_name() {
    let dir = testdata::Scratch::new("cgns-bcs");
    let cgns = format::write(&kuhn_cube(), Format::Cgns, &dir, "kuhn").unwrap().remove(0);
    let (ok, text) = run("cgnscheck", &[Path::new("-v"), &cgns]);
    assert!(ok, "{text}");
    // The lines of the block that `head` opens, up to the next `checking`.
    let block = |head: &str| -> Vec<String> {
        let lines: Vec<&str> = text.lines().collect();
        let at = lines.iter().position(|l| l.trim() == head).unwrap_or_else(|| panic!("no {head:?}:\n{text}"));
        lines[at + 1..]
            .iter()
            .take_while(|l| !l.trim_start().starts_with("checking"))
            .map(|l| l.trim().to_string())
            .collect()
    };
    for (tag, bc) in [
        ("xmin", "BCFarfield"),
        ("xmax", "BCFarfield"),
        ("ymin", "BCWallViscous"),
        ("ymax", "BCWallViscous"),
        ("zmin", "BCSymmetryPlane"),
        ("zmax", "UserDefined"),
    ] {
        let family = block(&format!("checking family \"{tag}\""));
        assert!(family.contains(&format!("BC Type={bc}")), "family {tag}: {family:?}");
        let boundary = block(&format!("checking BC \"{tag}\""));
        for want in [format!("BC Type={bc}"), "Grid Location=FaceCenter".into(), format!("Family=\"{tag}\"")] {
            assert!(boundary.contains(&want), "BC {tag}: {want} not in {boundary:?}");
        }
    }
}

/// A cut file and a file that is no CGNS are refused with the library's reason, not a crash.
#[test]
fn a_truncated_cgns_file_is_refused() {
    let dir = testdata::Scratch::new("cgns-cut");
    let cgns = format::write(&kuhn_cube(), Format::Cgns, &dir, "kuhn").unwrap().remove(0);
    let bytes = std::fs::read(&cgns).unwrap();
    for (k, cut) in [bytes.len() / 2, 200].into_iter().enumerate() {
        let p = dir.join(format!("cut{k}.cgns"));
        std::fs::write(&p, &bytes[..cut]).unwrap();
        let e = format::read(&p).unwrap_err();
        assert!(e.to_string().contains(&format!("cut{k}.cgns")), "{e}");
    }
    let p = dir.join("text.cgns");
    std::fs::write(&p, "not a CGNS file\n").unwrap();
    assert!(format::read(&p).is_err());
}
