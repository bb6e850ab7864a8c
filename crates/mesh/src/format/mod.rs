//! Grid files (SPEC §7): the formats sourcegrid writes and reads back, and the atomic write
//! every file goes through.
//!
//! A grid on file is a [`VolumeMesh`]: all nodes, the boundary triangles with their tags, the
//! tetrahedra (none for a surface grid). Tags are numbered 1, 2, … in every format (tag `k` of
//! [`crate::SurfaceMesh::tags`] is id `k + 1`); boundary triangles face out of the domain and
//! tetrahedra are positive in the VTK/UGRID order.
//!
//! * [`ugrid`] — AFLR3 UGRID, ASCII `.ugrid`, `.b8.ugrid` (big-endian), `.lb8.ugrid`
//!   (little-endian), with the FUN3D `.mapbc`.
//! * [`cogsg`] — VGRID/USM3D `.cogsg` (big-endian Fortran records) with `.bc` and `.mapbc`.
//! * [`vtu`] — ParaView XML, ASCII.
//! * [`gmsh`] — Gmsh `.msh` 4.1 and 2.2, ASCII, physical groups = tags.
//! * [`su2`] — SU2 native, markers = tags.
//! * [`stl`] — ASCII STL, one solid per tag (surface only).
//! * `cgns` — CGNS/HDF5 with a BC and a family per tag, through the CGNS library (cargo feature
//!   `cgns`; a build without it refuses the format by name).
//!
//! Readers never trust a count before checking it against the file's size, and answer bad
//! input with a [`ReadError`] naming the file and line (never a panic).

#[cfg(feature = "cgns")]
pub mod cgns;
pub mod cogsg;
pub mod gmsh;
pub mod stl;
pub mod su2;
pub mod ugrid;
pub mod vtu;

mod mapbc;
mod values;
mod vtk_binary;

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::{Point3, SurfaceMesh, Tag, VolumeMesh};

pub use values::Bad;

/// A file format sourcegrid writes (SPEC §7).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// AFLR3 UGRID (`.ugrid`, `.b8.ugrid`, `.lb8.ugrid`) + `.mapbc`.
    Ugrid(ugrid::Encoding),
    /// VGRID's `.cogsg` + `.bc` + `.mapbc`.
    Cogsg,
    /// ParaView `.vtu`.
    Vtu,
    /// Gmsh `.msh` 4.1.
    Msh,
    /// Gmsh 2.2 in `<name>_v2.msh`.
    Msh2,
    /// SU2 `.su2`.
    Su2,
    /// ASCII `.stl` (the boundary only).
    Stl,
    /// CGNS/HDF5 `.cgns` (a build with the cargo feature `cgns`).
    Cgns,
}

/// Every format's name as the case file's `[output] formats` spells it.
pub const NAMES: [&str; 10] = ["ugrid", "b8.ugrid", "lb8.ugrid", "cogsg", "vtu", "msh", "msh2", "su2", "stl", "cgns"];

impl Format {
    /// The format holds prisms, pyramids and boundary quadrilaterals (all but VGRID's `.cogsg`,
    /// tetrahedral by design; STL takes the surface, its quadrilaterals split).
    pub fn holds_mixed(self) -> bool {
        !matches!(self, Format::Cogsg)
    }

    /// This build writes and reads the format (CGNS needs the cargo feature `cgns`).
    pub fn available(self) -> bool {
        self != Format::Cgns || cfg!(feature = "cgns")
    }

    /// Why this build cannot write or read the format, when it cannot.
    pub fn unavailable(self) -> Option<String> {
        (!self.available()).then(|| {
            "this sourcegrid was built without CGNS: build it with `--features cgns` (it needs the CGNS library, Debian's libcgns-dev)".to_string()
        })
    }

    /// The format of a case file's name (one of [`NAMES`]).
    pub fn from_name(name: &str) -> Option<Format> {
        use ugrid::Encoding::*;
        Some(match name {
            "ugrid" => Format::Ugrid(Ascii),
            "b8.ugrid" => Format::Ugrid(B8),
            "lb8.ugrid" => Format::Ugrid(Lb8),
            "cogsg" => Format::Cogsg,
            "vtu" => Format::Vtu,
            "msh" => Format::Msh,
            "msh2" => Format::Msh2,
            "su2" => Format::Su2,
            "stl" => Format::Stl,
            "cgns" => Format::Cgns,
            _ => return None,
        })
    }

    /// The format a file name says (its suffix); `.msh` is read as 4.1 or 2.2 by its header.
    pub fn from_path(path: &Path) -> Option<Format> {
        use ugrid::Encoding::*;
        let name = path.file_name()?.to_str()?.to_ascii_lowercase();
        let ends = |s: &str| name.ends_with(s);
        Some(if ends(".lb8.ugrid") {
            Format::Ugrid(Lb8)
        } else if ends(".b8.ugrid") {
            Format::Ugrid(B8)
        } else if ends(".ugrid") {
            Format::Ugrid(Ascii)
        } else if ends(".cogsg") {
            Format::Cogsg
        } else if ends(".vtu") {
            Format::Vtu
        } else if ends(".msh") {
            Format::Msh
        } else if ends(".su2") {
            Format::Su2
        } else if ends(".stl") {
            Format::Stl
        } else if ends(".cgns") {
            Format::Cgns
        } else {
            return None;
        })
    }
}

/// A write failure, naming the file.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {path}: {source}")]
pub struct WriteError {
    /// The file.
    pub path: PathBuf,
    /// Why.
    pub source: std::io::Error,
}

/// A file that cannot be read as a grid: the file, the line (text formats) and what is wrong.
#[derive(Debug, thiserror::Error)]
pub struct ReadError {
    /// The file.
    pub path: PathBuf,
    /// The 1-based line, when the format has lines.
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl std::fmt::Display for ReadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.line {
            Some(l) => write!(f, "{}:{l}: {}", self.path.display(), self.message),
            None => write!(f, "{}: {}", self.path.display(), self.message),
        }
    }
}

/// Write a file atomically: `write` fills `NAME.part`, which is renamed to `NAME` only when
/// complete, so an interrupted or failed run never leaves a file that looks finished.
pub fn atomic_with(path: &Path, write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) -> Result<(), WriteError> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".part");
    let tmp = PathBuf::from(tmp);
    let err = |source| WriteError { path: path.to_path_buf(), source };
    let result = (|| {
        let mut f = BufWriter::with_capacity(1 << 20, std::fs::File::create(&tmp)?);
        write(&mut f)?;
        f.flush()?;
        f.into_inner().map_err(|e| e.into_error())?.sync_all()
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(err(e));
    }
    std::fs::rename(&tmp, path).map_err(err)
}

/// Write `bytes` to `path` atomically.
pub fn atomic(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    atomic_with(path, |w| w.write_all(bytes))
}

/// Write a grid in `format` into `dir` as `stem.*` (every file the format has, each atomic).
/// Returns the files written, the grid file first.
pub fn write(grid: &VolumeMesh, format: Format, dir: &Path, stem: &str) -> Result<Vec<PathBuf>, WriteError> {
    let path = |suffix: &str| dir.join(format!("{stem}{suffix}"));
    if grid.is_mixed() && !format.holds_mixed() {
        return Err(WriteError {
            path: path(""),
            source: std::io::Error::other(format!(
                "{format:?} files hold tetrahedra only here: write prism layers in another format, or ask [layers] elements = \"tet\""
            )),
        });
    }
    let mut files = Vec::new();
    let mut one = |p: PathBuf, f: &dyn Fn(&mut dyn Write) -> std::io::Result<()>| -> Result<(), WriteError> {
        atomic_with(&p, f)?;
        files.push(p);
        Ok(())
    };
    match format {
        Format::Ugrid(enc) => {
            one(path(enc.suffix()), &|w| ugrid::write(w, grid, enc))?;
            one(path(".mapbc"), &|w| mapbc::write_fun3d(w, &grid.surface.tags))?;
        }
        Format::Cogsg => {
            let g = cogsg::boundary_first(grid);
            one(path(".cogsg"), &|w| cogsg::write(w, &g))?;
            one(path(".bc"), &|w| cogsg::write_bc(w, &g))?;
            one(path(".mapbc"), &|w| mapbc::write_vgrid(w, &grid.surface.tags))?;
        }
        Format::Vtu => one(path(".vtu"), &|w| vtu::write(w, grid))?,
        Format::Msh => one(path(".msh"), &|w| gmsh::write_41(w, grid))?,
        Format::Msh2 => one(path("_v2.msh"), &|w| gmsh::write_22(w, grid))?,
        Format::Su2 => one(path(".su2"), &|w| su2::write(w, grid))?,
        Format::Stl => one(path(".stl"), &|w| stl::write(w, &grid.decomposed().surface))?,
        Format::Cgns => {
            let p = path(".cgns");
            write_cgns(&p, grid).map_err(|source| WriteError { path: p.clone(), source })?;
            files.push(p);
        }
    }
    Ok(files)
}

/// The names CGNS takes for the tags' boundaries and families: 1 to 32 characters without
/// '/', distinct, and not the base's (`sourcegrid`) or the zone's (`sourcegrid_zone`). The first
/// that is not, with why.
pub fn check_cgns_names<'a>(names: impl IntoIterator<Item = &'a str>) -> Result<(), String> {
    let mut seen = std::collections::HashSet::new();
    for n in names {
        if n.is_empty() || n.len() > 32 || n.contains('/') || n == "sourcegrid" || n == "sourcegrid_zone" {
            return Err(format!(
                "the tag {n:?} cannot name a CGNS boundary: CGNS names are 1 to 32 characters without '/', and not \"sourcegrid\" or \"sourcegrid_zone\""
            ));
        }
        if !seen.insert(n) {
            return Err(format!("two tags are named {n:?}: CGNS boundaries need distinct names"));
        }
    }
    Ok(())
}

/// CGNS through the library (it writes to a path, atomically as the others: `cgns::write`).
fn write_cgns(path: &Path, grid: &VolumeMesh) -> std::io::Result<()> {
    #[cfg(feature = "cgns")]
    return cgns::write(path, grid);
    #[cfg(not(feature = "cgns"))]
    {
        let _ = (path, grid);
        Err(std::io::Error::other(Format::Cgns.unavailable().unwrap_or_default()))
    }
}

/// Largest grid file read (bytes); bigger files are refused before reading.
pub const MAX_FILE_BYTES: u64 = 64 << 30;

/// Read a grid file in any format sourcegrid writes (by its suffix; Gmsh `.msh` 4.1 or 2.2 by
/// its header). Tags come from the file (with names from a `.mapbc` beside it when there is
/// one); a grid's model faces are its tags.
pub fn read(path: &Path) -> Result<VolumeMesh, ReadError> {
    let fail = |line, message: String| ReadError { path: path.to_path_buf(), line, message };
    let format = Format::from_path(path).ok_or_else(|| {
        fail(
            None,
            "unknown grid format: the name must end in .ugrid, .b8.ugrid, .lb8.ugrid, .cogsg, .vtu, .msh, .su2, .stl or .cgns"
                .into(),
        )
    })?;
    if let Some(why) = format.unavailable() {
        return Err(fail(None, why));
    }
    let size = std::fs::metadata(path).map_err(|e| fail(None, format!("cannot read: {e}")))?.len();
    if size > MAX_FILE_BYTES {
        return Err(fail(None, format!("{size} bytes: larger than the {MAX_FILE_BYTES}-byte limit for grid files")));
    }
    #[cfg(feature = "cgns")]
    if format == Format::Cgns {
        let mut grid = cgns::read(path).map_err(|b| fail(b.line, b.message))?;
        grid.surface.faces.clone_from(&grid.surface.tag_of);
        grid.quad_faces.clone_from(&grid.quad_tag_of);
        return Ok(grid);
    }
    let bytes = std::fs::read(path).map_err(|e| fail(None, format!("cannot read: {e}")))?;
    let at = |b: Bad| fail(b.line, b.message);
    let beside = |suffix: &str| -> Option<PathBuf> {
        let name = path.file_name()?.to_str()?;
        let stem = [".lb8.ugrid", ".b8.ugrid", ".ugrid", ".cogsg"].iter().find_map(|s| {
            name.len().checked_sub(s.len()).filter(|&n| name[n..].eq_ignore_ascii_case(s)).map(|n| &name[..n])
        })?;
        let p = path.with_file_name(format!("{stem}{suffix}"));
        p.is_file().then_some(p)
    };
    let names = |ids: &[i64]| -> Result<Vec<Tag>, ReadError> {
        match beside(".mapbc") {
            Some(m) => {
                let text =
                    std::fs::read(&m).map_err(|e| ReadError { path: m.clone(), line: None, message: e.to_string() })?;
                let map =
                    mapbc::read(&text).map_err(|b| ReadError { path: m.clone(), line: b.line, message: b.message })?;
                Ok(ids.iter().map(|&id| map.get(&id).cloned().unwrap_or_else(|| unnamed(id))).collect())
            }
            None => Ok(ids.iter().map(|&id| unnamed(id)).collect()),
        }
    };
    let mut grid = match format {
        Format::Ugrid(enc) => {
            let (grid, ids) = ugrid::read(&bytes, enc).map_err(at)?;
            let mut grid = grid;
            grid.surface.tags = names(&ids)?;
            grid
        }
        Format::Cogsg => {
            let (points, tets) = cogsg::read(&bytes).map_err(at)?;
            let (triangles, ids) = match beside(".bc") {
                Some(bc) => {
                    let text = std::fs::read(&bc).map_err(|e| ReadError {
                        path: bc.clone(),
                        line: None,
                        message: e.to_string(),
                    })?;
                    cogsg::read_bc(&text, points.len()).map_err(|b| ReadError {
                        path: bc.clone(),
                        line: b.line,
                        message: b.message,
                    })?
                }
                None => (boundary_of(&tets), Vec::new()),
            };
            let (tag_of, ids) = if ids.is_empty() { (vec![0; triangles.len()], vec![1]) } else { tag_indices(&ids) };
            let tags = names(&ids)?;
            VolumeMesh::tetrahedral(SurfaceMesh { points, faces: tag_of.clone(), triangles, tag_of, tags }, tets)
        }
        Format::Vtu => vtu::read(&bytes).map_err(at)?,
        Format::Msh | Format::Msh2 => gmsh::read(&bytes).map_err(at)?,
        Format::Su2 => su2::read(&bytes).map_err(at)?,
        Format::Stl => stl::read(&bytes).map_err(at)?,
        Format::Cgns => return Err(fail(None, "CGNS is read through its library, from the file".into())),
    };
    grid.surface.faces.clone_from(&grid.surface.tag_of);
    grid.quad_faces.clone_from(&grid.quad_tag_of);
    Ok(grid)
}

/// Parse the bytes of one grid file (no companion files: a `.cogsg` gets the free faces of
/// its tetrahedra as boundary, UGRID unnamed tags) — what [`read`] does after opening the
/// file, and what the fuzz harness drives.
pub fn parse(format: Format, bytes: &[u8]) -> Result<VolumeMesh, Bad> {
    let mut grid = match format {
        Format::Ugrid(enc) => ugrid::read(bytes, enc)?.0,
        Format::Cogsg => {
            let (points, tets) = cogsg::read(bytes)?;
            let triangles = boundary_of(&tets);
            let n = triangles.len();
            assemble(points, triangles, &vec![1; n], tets, &id_name)?.0
        }
        Format::Vtu => vtu::read(bytes)?,
        Format::Msh | Format::Msh2 => gmsh::read(bytes)?,
        Format::Su2 => su2::read(bytes)?,
        Format::Stl => stl::read(bytes)?,
        Format::Cgns => return Err(Bad::new("CGNS is read through its library, from a file")),
    };
    grid.surface.faces.clone_from(&grid.surface.tag_of);
    grid.quad_faces.clone_from(&grid.quad_tag_of);
    Ok(grid)
}

/// A tag known only by its id.
fn unnamed(id: i64) -> Tag {
    Tag { name: id_name(id), bc: 0 }
}

/// The faces of `tets` that belong to one tetrahedron only, turned out of the grid.
fn boundary_of(tets: &[[u32; 4]]) -> Vec<[u32; 3]> {
    let mut faces: Vec<([u32; 3], [u32; 3])> = Vec::with_capacity(4 * tets.len());
    for &tet in tets {
        faces.extend(crate::volume::outward_faces(tet).map(|f| (crate::volume::face_key(f), f)));
    }
    faces.sort_unstable();
    let mut out = Vec::new();
    let mut i = 0;
    while i < faces.len() {
        let mut j = i + 1;
        while j < faces.len() && faces[j].0 == faces[i].0 {
            j += 1;
        }
        if j - i == 1 {
            out.push(faces[i].1);
        }
        i = j;
    }
    out
}

/// File ids per triangle → (0-based tag index per triangle, the distinct ids in increasing
/// order).
fn tag_indices(ids: &[i64]) -> (Vec<u32>, Vec<i64>) {
    let mut distinct = ids.to_vec();
    distinct.sort_unstable();
    distinct.dedup();
    let index = ids.iter().map(|id| distinct.binary_search(id).unwrap_or(0) as u32).collect();
    (index, distinct)
}

/// Check the node indices of cells (0-based) against the node count.
fn check_nodes<const N: usize>(cells: &[[u32; N]], nodes: usize, what: &str) -> Result<(), Bad> {
    match cells.iter().position(|c| c.iter().any(|&v| v as usize >= nodes)) {
        Some(k) => Err(Bad::new(format!("{what} {} uses a node beyond the {nodes} nodes", k + 1))),
        None => Ok(()),
    }
}

/// A grid from its parts, with one tag per distinct per-triangle file id (in increasing
/// order), named by `name`; returns the grid and those ids.
fn assemble(
    points: Vec<Point3>,
    triangles: Vec<[u32; 3]>,
    ids: &[i64],
    tets: Vec<[u32; 4]>,
    name: &dyn Fn(i64) -> String,
) -> Result<(VolumeMesh, Vec<i64>), Bad> {
    assemble_mixed(Parts { points, triangles, ids: ids.to_vec(), tets, ..Parts::default() }, name)
}

/// The parts of a mixed grid as a file holds them: `ids` per triangle, then per quadrilateral.
#[derive(Default)]
pub(crate) struct Parts {
    pub points: Vec<Point3>,
    pub triangles: Vec<[u32; 3]>,
    pub quads: Vec<[u32; 4]>,
    pub ids: Vec<i64>,
    pub tets: Vec<[u32; 4]>,
    pub pyramids: Vec<[u32; 5]>,
    pub prisms: Vec<[u32; 6]>,
}

/// [`assemble`] for a grid with quadrilaterals, pyramids and prisms (`ids` hold the triangles'
/// first, then the quadrilaterals').
pub(crate) fn assemble_mixed(parts: Parts, name: &dyn Fn(i64) -> String) -> Result<(VolumeMesh, Vec<i64>), Bad> {
    let Parts { points, triangles, quads, ids, tets, pyramids, prisms } = parts;
    let tris = triangles.len();
    let n = points.len();
    check_nodes(&triangles, n, "triangle")?;
    check_nodes(&quads, n, "quadrilateral")?;
    check_nodes(&tets, n, "tetrahedron")?;
    check_nodes(&pyramids, n, "pyramid")?;
    check_nodes(&prisms, n, "prism")?;
    let (mut tag_of, distinct) = tag_indices(&ids);
    let quad_tag_of = tag_of.split_off(tris.min(tag_of.len()));
    let tags = distinct.iter().map(|&id| Tag { name: name(id), bc: 0 }).collect();
    let grid = VolumeMesh {
        surface: SurfaceMesh { points, faces: tag_of.clone(), triangles, tag_of, tags },
        tets,
        prisms,
        pyramids,
        quads,
        quad_faces: quad_tag_of.clone(),
        quad_tag_of,
    };
    Ok((grid, distinct))
}

/// The name of a tag known only by its id.
fn id_name(id: i64) -> String {
    format!("tag {id}")
}
