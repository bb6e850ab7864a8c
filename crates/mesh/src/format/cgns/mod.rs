//! CGNS/HDF5 (SPEC §7), through the CGNS library (Debian's `libcgns-dev`; cargo feature `cgns`).
//!
//! One base `sourcegrid` (cell and physical dimension 3; 2 for a surface grid) and one
//! unstructured zone `sourcegrid_zone`:
//! - `GridCoordinates`: CoordinateX, Y, Z in double precision;
//! - element sections, numbered on from 1: `tetrahedra` (TETRA_4), `pyramids` (PYRA_5),
//!   `prisms` (PENTA_6), then one section per tag named as the tag, of its boundary triangles
//!   (TRI_3), quadrilaterals (QUAD_4), or both (MIXED, with its ElementStartOffset) — our node
//!   orders are CGNS's (a
//!   tetrahedron's first face turned to its fourth node, a prism's first triangle to its second,
//!   a pyramid's base to its apex: `mesh::volume`);
//! - `ZoneBC`: per tag a BC_t of the tag's name over its section's elements (PointRange,
//!   GridLocation FaceCenter), its BCType from the tag's FUN3D number ([`bc_type`]) and a
//!   FamilyName; per tag a Family_t of the same name with that FamilyBC and the FUN3D number in a
//!   Descriptor `FUN3D_BC`, so that the number comes back exactly.
//!
//! The library holds global state (its open files, `cg_gopath`'s position): every call goes
//! through one lock. It writes to a path, so the file is made as `NAME.part` and renamed when
//! closed, as every format is.
//!
//! The reader takes one unstructured zone of those element types; its BCs at face centres (a
//! range or a list of element numbers) or at vertices (the boundary faces whose nodes are all
//! in the list) give the tags, named by their family where they have one; a boundary face no BC
//! takes gets the tag of its section's name.

mod ffi;

use std::collections::HashMap;
use std::ffi::{c_char, c_int, CStr, CString};
use std::path::Path;
use std::sync::Mutex;

use ffi::CgSize;

use super::{Bad, Parts};
use crate::{Tag, VolumeMesh};

/// The one lock on the CGNS library.
static LIBRARY: Mutex<()> = Mutex::new(());

/// The lock on the library, HDF5's file locking turned off first (unless the environment says
/// otherwise): HDF5 opens files without close-on-exec, so a child process another thread starts
/// while a file is open inherits its lock and keeps the file locked until it exits — a file
/// written here then failed to open, in cgnscheck or here, while any such child ran. sourcegrid
/// opens each file once, under this lock.
fn library() -> std::sync::MutexGuard<'static, ()> {
    static UNLOCKED: std::sync::Once = std::sync::Once::new();
    UNLOCKED.call_once(|| {
        if std::env::var_os("HDF5_USE_FILE_LOCKING").is_none() {
            std::env::set_var("HDF5_USE_FILE_LOCKING", "FALSE");
        }
    });
    LIBRARY.lock().unwrap_or_else(|e| e.into_inner())
}

/// The base's and the zone's names (a tag may not take them).
const BASE: &str = "sourcegrid";
const ZONE: &str = "sourcegrid_zone";

/// The CGNS BCType of a FUN3D boundary-condition number: 5000 far field → BCFarfield, 4000
/// viscous wall → BCWallViscous, 3000 tangency → BCWallInviscid, 6661–6663 symmetry →
/// BCSymmetryPlane, 5026 extrapolation → BCExtrapolate, 5050 freestream → BCInflowSupersonic;
/// any other → BCTypeUserDefined.
pub fn bc_type(fun3d: i32) -> c_int {
    match fun3d {
        5000 => ffi::BC_FARFIELD,
        4000 => ffi::BC_WALL_VISCOUS,
        3000 => ffi::BC_WALL_INVISCID,
        6661..=6663 => ffi::BC_SYMMETRY_PLANE,
        5026 => ffi::BC_EXTRAPOLATE,
        5050 => ffi::BC_INFLOW_SUPERSONIC,
        _ => ffi::BC_TYPE_USER_DEFINED,
    }
}

/// The FUN3D number of a BCType, where a file gives no `FUN3D_BC` descriptor (a symmetry plane
/// is taken as y = const, 6662, the half models' usual plane; an unknown type as 0).
fn fun3d_of(bc: c_int) -> i32 {
    match bc {
        ffi::BC_FARFIELD => 5000,
        ffi::BC_WALL_VISCOUS | 20 | 23 | 24 => 4000,
        ffi::BC_WALL_INVISCID => 3000,
        ffi::BC_SYMMETRY_PLANE => 6662,
        ffi::BC_EXTRAPOLATE => 5026,
        ffi::BC_INFLOW_SUPERSONIC => 5050,
        _ => 0,
    }
}

/// The library's last error, as text.
fn last_error() -> String {
    // SAFETY: cg_get_error returns a pointer to the library's static, NUL-terminated message.
    unsafe { CStr::from_ptr(ffi::cg_get_error()) }.to_string_lossy().into_owned()
}

/// A call's status as a result, with what the call was doing.
fn ok(status: c_int, what: &str) -> Result<(), String> {
    if status == 0 {
        Ok(())
    } else {
        Err(format!("{what}: {}", last_error()))
    }
}

fn c_name(s: &str) -> Result<CString, String> {
    CString::new(s).map_err(|_| format!("the name {s:?} holds a NUL byte"))
}

/// A count or node number as the library's cgsize_t.
fn size(n: usize) -> Result<CgSize, String> {
    CgSize::try_from(n).map_err(|_| {
        format!("{n} is more than the CGNS library's {}-bit cgsize_t holds", 8 * std::mem::size_of::<CgSize>())
    })
}

/// Write `grid` as CGNS to `path` (through `path.part`, renamed when complete).
pub fn write(path: &Path, grid: &VolumeMesh) -> std::io::Result<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".part");
    let tmp = std::path::PathBuf::from(tmp);
    let result = {
        let _lock = library();
        write_file(&tmp, grid)
    };
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(std::io::Error::other(e));
    }
    std::fs::rename(&tmp, path)
}

/// An open CGNS file, closed when dropped.
struct File(c_int);

impl File {
    fn open(path: &Path, mode: c_int) -> Result<File, String> {
        let name = c_name(&path.to_string_lossy())?;
        let mut f = 0;
        // SAFETY: a NUL-terminated path and a valid out pointer; the caller holds the lock.
        ok(unsafe { ffi::cg_open(name.as_ptr(), mode, &mut f) }, "cannot open")?;
        Ok(File(f))
    }

    fn close(self) -> Result<(), String> {
        let f = self.0;
        std::mem::forget(self);
        // SAFETY: a file this handle opened.
        ok(unsafe { ffi::cg_close(f) }, "cannot close")
    }
}

impl Drop for File {
    fn drop(&mut self) {
        // SAFETY: a file this handle opened and did not close.
        unsafe { ffi::cg_close(self.0) };
    }
}

/// The tags' names, checked ([`super::check_cgns_names`]), as C strings.
fn checked_names(tags: &[Tag]) -> Result<Vec<CString>, String> {
    super::check_cgns_names(tags.iter().map(|t| t.name.as_str()))?;
    tags.iter().map(|t| c_name(&t.name)).collect()
}

fn write_file(path: &Path, grid: &VolumeMesh) -> Result<(), String> {
    let names = checked_names(&grid.surface.tags)?;
    let points = &grid.surface.points;
    let cells = grid.cells();
    let dim: c_int = if cells > 0 { 3 } else { 2 };
    // SAFETY (this function's calls): NUL-terminated names, buffers of the lengths the library
    // reads (counts checked against cgsize_t), out pointers to locals; the lock is held.
    ok(unsafe { ffi::cg_set_file_type(ffi::CG_FILE_HDF5) }, "cannot choose HDF5")?;
    let file = File::open(path, ffi::CG_MODE_WRITE)?;
    let f = file.0;
    let (base, zone) = (c_name(BASE)?, c_name(ZONE)?);
    let (mut b, mut z) = (0, 0);
    ok(unsafe { ffi::cg_base_write(f, base.as_ptr(), dim, 3, &mut b) }, "cannot write the base")?;
    let faces = grid.surface.triangles.len() + grid.quads.len();
    let zone_size = [size(points.len())?, size(if cells > 0 { cells } else { faces })?, 0];
    ok(
        unsafe { ffi::cg_zone_write(f, b, zone.as_ptr(), zone_size.as_ptr(), ffi::UNSTRUCTURED, &mut z) },
        "cannot write the zone",
    )?;
    for (k, axis) in ["CoordinateX", "CoordinateY", "CoordinateZ"].iter().enumerate() {
        let values: Vec<f64> = points.iter().map(|p| p[k]).collect();
        let name = c_name(axis)?;
        let mut c = 0;
        let status =
            unsafe { ffi::cg_coord_write(f, b, z, ffi::REAL_DOUBLE, name.as_ptr(), values.as_ptr().cast(), &mut c) };
        ok(status, "cannot write the coordinates")?;
        // A length (exponents of mass, length, time, temperature, angle) in the model's units,
        // which the file does not name.
        let at = c_name(&format!("/{BASE}/{ZONE}/GridCoordinates/{axis}"))?;
        ok(unsafe { ffi::cg_gopath(f, at.as_ptr()) }, "cannot reach the coordinates")?;
        let class = unsafe { ffi::cg_dataclass_write(ffi::NORMALIZED_BY_UNKNOWN_DIMENSIONAL) };
        ok(class, "cannot write the coordinates' data class")?;
        let length = [0.0f64, 1.0, 0.0, 0.0, 0.0];
        let exponents = unsafe { ffi::cg_exponents_write(ffi::REAL_DOUBLE, length.as_ptr().cast()) };
        ok(exponents, "cannot write the coordinates' dimensions")?;
    }
    let mut next: CgSize = 1;
    let mut section = |name: &CStr, kind: c_int, count: usize, data: Vec<CgSize>| -> Result<(CgSize, CgSize), String> {
        let (start, end) = (next, next + size(count)? - 1);
        let mut s = 0;
        let status = if kind == ffi::MIXED {
            // Each element's type code, then its nodes; the offsets of each element's start.
            let mut offsets = vec![0 as CgSize];
            let mut at = 0usize;
            while at < data.len() {
                at += 1 + if data[at] == ffi::TRI_3 as CgSize { 3 } else { 4 };
                offsets.push(size(at)?);
            }
            unsafe {
                ffi::cg_poly_section_write(
                    f,
                    b,
                    z,
                    name.as_ptr(),
                    kind,
                    start,
                    end,
                    0,
                    data.as_ptr(),
                    offsets.as_ptr(),
                    &mut s,
                )
            }
        } else {
            unsafe { ffi::cg_section_write(f, b, z, name.as_ptr(), kind, start, end, 0, data.as_ptr(), &mut s) }
        };
        ok(status, &format!("cannot write the section {name:?}"))?;
        next = end + 1;
        Ok((start, end))
    };
    let nodes = |c: &[u32]| -> Vec<CgSize> { c.iter().map(|&v| v as CgSize + 1).collect() };
    let flat = |cells: &mut dyn Iterator<Item = Vec<CgSize>>| -> Vec<CgSize> { cells.flatten().collect() };
    for (name, kind, count, data) in [
        ("tetrahedra", ffi::TETRA_4, grid.tets.len(), flat(&mut grid.tets.iter().map(|c| nodes(c)))),
        ("pyramids", ffi::PYRA_5, grid.pyramids.len(), flat(&mut grid.pyramids.iter().map(|c| nodes(c)))),
        ("prisms", ffi::PENTA_6, grid.prisms.len(), flat(&mut grid.prisms.iter().map(|c| nodes(c)))),
    ] {
        if count > 0 {
            section(&c_name(name)?, kind, count, data)?;
        }
    }
    let mut ranges = Vec::new();
    for (k, name) in names.iter().enumerate() {
        let tris: Vec<&[u32; 3]> = grid
            .surface
            .triangles
            .iter()
            .zip(&grid.surface.tag_of)
            .filter(|(_, &t)| t as usize == k)
            .map(|(c, _)| c)
            .collect();
        let quads: Vec<&[u32; 4]> =
            grid.quads.iter().zip(&grid.quad_tag_of).filter(|(_, &t)| t as usize == k).map(|(c, _)| c).collect();
        let range = match (tris.is_empty(), quads.is_empty()) {
            (true, true) => None,
            (false, true) => {
                Some(section(name, ffi::TRI_3, tris.len(), flat(&mut tris.iter().map(|c| nodes(&c[..]))))?)
            }
            (true, false) => {
                Some(section(name, ffi::QUAD_4, quads.len(), flat(&mut quads.iter().map(|c| nodes(&c[..]))))?)
            }
            (false, false) => {
                let mixed = tris
                    .iter()
                    .map(|c| [vec![ffi::TRI_3 as CgSize], nodes(&c[..])].concat())
                    .chain(quads.iter().map(|c| [vec![ffi::QUAD_4 as CgSize], nodes(&c[..])].concat()));
                Some(section(name, ffi::MIXED, tris.len() + quads.len(), mixed.flatten().collect())?)
            }
        };
        ranges.push(range);
    }
    for ((tag, name), range) in grid.surface.tags.iter().zip(&names).zip(&ranges) {
        write_family(f, b, tag, name)?;
        let Some((start, end)) = *range else { continue };
        if dim < 3 {
            continue;
        }
        let mut bc = 0;
        let points = [start, end];
        let status = unsafe {
            ffi::cg_boco_write(f, b, z, name.as_ptr(), bc_type(tag.bc), ffi::POINT_RANGE, 2, points.as_ptr(), &mut bc)
        };
        ok(status, &format!("cannot write the BC {:?}", tag.name))?;
        ok(unsafe { ffi::cg_boco_gridlocation_write(f, b, z, bc, ffi::FACE_CENTER) }, "cannot write a BC's location")?;
        let at = c_name(&format!("/{BASE}/{ZONE}/ZoneBC/{}", tag.name))?;
        ok(unsafe { ffi::cg_gopath(f, at.as_ptr()) }, "cannot reach a BC")?;
        ok(unsafe { ffi::cg_famname_write(name.as_ptr()) }, "cannot write a BC's family name")?;
    }
    file.close()
}

/// The tag's Family_t: its FamilyBC and its FUN3D number as the descriptor `FUN3D_BC`.
fn write_family(f: c_int, b: c_int, tag: &Tag, name: &CStr) -> Result<(), String> {
    let (mut fam, mut fambc) = (0, 0);
    let bc_name = c_name("FamBC")?;
    // SAFETY: as in `write_file`.
    ok(unsafe { ffi::cg_family_write(f, b, name.as_ptr(), &mut fam) }, "cannot write a family")?;
    ok(
        unsafe { ffi::cg_fambc_write(f, b, fam, bc_name.as_ptr(), bc_type(tag.bc), &mut fambc) },
        "cannot write a family's BC",
    )?;
    let at = c_name(&format!("/{BASE}/{}", tag.name))?;
    ok(unsafe { ffi::cg_gopath(f, at.as_ptr()) }, "cannot reach a family")?;
    let (key, value) = (c_name("FUN3D_BC")?, c_name(&tag.bc.to_string())?);
    ok(unsafe { ffi::cg_descriptor_write(key.as_ptr(), value.as_ptr()) }, "cannot write a family's FUN3D number")
}

/// Read a CGNS file.
pub fn read(path: &Path) -> Result<VolumeMesh, Bad> {
    let _lock = library();
    read_file(path).map_err(Bad::new)
}

/// A name buffer for the library (it writes at most 32 characters and a NUL).
fn name_buffer() -> [c_char; 64] {
    [0; 64]
}

fn from_buffer(b: &[c_char]) -> String {
    // SAFETY: the buffer is zeroed and the library NUL-terminates what it writes in it.
    unsafe { CStr::from_ptr(b.as_ptr()) }.to_string_lossy().into_owned()
}

/// An element of a section: its kind and index in the parts' list of that kind.
#[derive(Clone, Copy)]
enum Element {
    Cell,
    Triangle(usize),
    Quad(usize),
}

fn read_file(path: &Path) -> Result<VolumeMesh, String> {
    // SAFETY (this function's calls): out pointers to locals, buffers sized from the library's
    // own counts; the lock is held.
    let file = File::open(path, ffi::CG_MODE_READ)?;
    let f = file.0;
    let (mut nbases, mut nzones, mut zone_type) = (0, 0, 0);
    ok(unsafe { ffi::cg_nbases(f, &mut nbases) }, "cannot count the bases")?;
    if nbases < 1 {
        return Err("no CGNS base".into());
    }
    let (b, mut cell_dim, mut phys_dim) = (1, 0, 0);
    let mut base_name = name_buffer();
    ok(
        unsafe { ffi::cg_base_read(f, b, base_name.as_mut_ptr(), &mut cell_dim, &mut phys_dim) },
        "cannot read the base",
    )?;
    ok(unsafe { ffi::cg_nzones(f, b, &mut nzones) }, "cannot count the zones")?;
    if nzones != 1 || phys_dim != 3 {
        return Err(format!("{nzones} zones in {phys_dim} dimensions: one three-dimensional zone is read"));
    }
    let z = 1;
    ok(unsafe { ffi::cg_zone_type(f, b, z, &mut zone_type) }, "cannot read the zone type")?;
    if zone_type != ffi::UNSTRUCTURED {
        return Err("the zone is structured: an unstructured zone is read".into());
    }
    let mut zone_size: [CgSize; 9] = [0; 9];
    let mut zone_name = name_buffer();
    ok(unsafe { ffi::cg_zone_read(f, b, z, zone_name.as_mut_ptr(), zone_size.as_mut_ptr()) }, "cannot read the zone")?;
    let n = usize::try_from(zone_size[0]).map_err(|_| "a negative node count".to_string())?;
    let mut coords = [Vec::new(), Vec::new(), Vec::new()];
    for (k, axis) in ["CoordinateX", "CoordinateY", "CoordinateZ"].iter().enumerate() {
        coords[k] = vec![0.0f64; n];
        let (name, lo, hi) = (c_name(axis)?, [1 as CgSize], [zone_size[0]]);
        let status = unsafe {
            ffi::cg_coord_read(
                f,
                b,
                z,
                name.as_ptr(),
                ffi::REAL_DOUBLE,
                lo.as_ptr(),
                hi.as_ptr(),
                coords[k].as_mut_ptr().cast(),
            )
        };
        ok(status, &format!("cannot read {axis}"))?;
    }
    let mut parts = Parts {
        points: (0..n).map(|i| crate::Point3::new(coords[0][i], coords[1][i], coords[2][i])).collect(),
        ..Parts::default()
    };
    let sections = read_sections(f, b, z, n, &mut parts)?;
    let tags = read_bcs(f, b, z, &sections, &parts)?;
    file.close()?;
    assemble(parts, tags)
}

/// What the sections say beyond the cells and faces: each element number's kind, and the name
/// of each boundary face's section.
struct Sections {
    elements: HashMap<i64, Element>,
    /// Per triangle.
    triangles: Vec<String>,
    /// Per quadrilateral.
    quads: Vec<String>,
}

/// Every section's elements into `parts`.
fn read_sections(f: c_int, b: c_int, z: c_int, n: usize, parts: &mut Parts) -> Result<Sections, String> {
    let mut nsections = 0;
    // SAFETY: as in `read_file`.
    ok(unsafe { ffi::cg_nsections(f, b, z, &mut nsections) }, "cannot count the sections")?;
    let mut elements = HashMap::new();
    let (mut tri_section, mut quad_section) = (Vec::new(), Vec::new());
    for s in 1..=nsections {
        let mut name = name_buffer();
        let (mut kind, mut start, mut end, mut nbndry, mut parent) = (0, 0, 0, 0, 0);
        let status = unsafe {
            ffi::cg_section_read(
                f,
                b,
                z,
                s,
                name.as_mut_ptr(),
                &mut kind,
                &mut start,
                &mut end,
                &mut nbndry,
                &mut parent,
            )
        };
        ok(status, "cannot read a section")?;
        let name = from_buffer(&name);
        let mut data_size: CgSize = 0;
        ok(unsafe { ffi::cg_ElementDataSize(f, b, z, s, &mut data_size) }, "cannot size a section")?;
        let mut data = vec![0 as CgSize; usize::try_from(data_size).map_err(|_| "a negative section size")?];
        let status = if kind == ffi::MIXED {
            let count =
                usize::try_from(end - start + 1).map_err(|_| format!("the section {name:?} has no elements"))?;
            let mut offsets = vec![0 as CgSize; count + 1];
            unsafe {
                ffi::cg_poly_elements_read(f, b, z, s, data.as_mut_ptr(), offsets.as_mut_ptr(), std::ptr::null_mut())
            }
        } else {
            unsafe { ffi::cg_elements_read(f, b, z, s, data.as_mut_ptr(), std::ptr::null_mut()) }
        };
        ok(status, &format!("cannot read the section {name:?}"))?;
        let node = |v: CgSize| -> Result<u32, String> {
            (v >= 1 && (v as usize) <= n)
                .then(|| v as u32 - 1)
                .ok_or_else(|| format!("the section {name:?} names node {v} of {n}"))
        };
        let mut at = 0usize;
        for e in start..=end {
            let k = if kind == ffi::MIXED {
                at += 1;
                *data.get(at - 1).ok_or_else(|| format!("the section {name:?} ends early"))? as c_int
            } else {
                kind
            };
            let count = match k {
                ffi::TRI_3 => 3,
                ffi::QUAD_4 | ffi::TETRA_4 => 4,
                ffi::PYRA_5 => 5,
                ffi::PENTA_6 => 6,
                _ => {
                    return Err(format!(
                        "the section {name:?} holds elements of CGNS type {k}: TRI_3, QUAD_4, TETRA_4, PYRA_5, PENTA_6 and MIXED of them are read"
                    ))
                }
            };
            let c: Vec<u32> = data
                .get(at..at + count)
                .ok_or_else(|| format!("the section {name:?} ends early"))?
                .iter()
                .map(|&v| node(v))
                .collect::<Result<_, _>>()?;
            at += count;
            let element = match k {
                ffi::TRI_3 => {
                    parts.triangles.push([c[0], c[1], c[2]]);
                    tri_section.push(name.clone());
                    Element::Triangle(parts.triangles.len() - 1)
                }
                ffi::QUAD_4 => {
                    parts.quads.push([c[0], c[1], c[2], c[3]]);
                    quad_section.push(name.clone());
                    Element::Quad(parts.quads.len() - 1)
                }
                ffi::TETRA_4 => {
                    parts.tets.push([c[0], c[1], c[2], c[3]]);
                    Element::Cell
                }
                ffi::PYRA_5 => {
                    parts.pyramids.push([c[0], c[1], c[2], c[3], c[4]]);
                    Element::Cell
                }
                _ => {
                    parts.prisms.push([c[0], c[1], c[2], c[3], c[4], c[5]]);
                    Element::Cell
                }
            };
            elements.insert(e as i64, element);
        }
    }
    Ok(Sections { elements, triangles: tri_section, quads: quad_section })
}

/// The tag (name, FUN3D number) of each boundary face, triangles first: from the BCs, and for a
/// face no BC takes, its section's name.
fn read_bcs(f: c_int, b: c_int, z: c_int, sections: &Sections, parts: &Parts) -> Result<Vec<Tag>, String> {
    let (nt, nq) = (parts.triangles.len(), parts.quads.len());
    let mut tag: Vec<Option<Tag>> = vec![None; nt + nq];
    let families = read_families(f, b)?;
    let zone_bc = format!("/{}/{}/ZoneBC", base_name(f, b)?, zone_name(f, b, z)?);
    let mut nbocos = 0;
    // SAFETY: as in `read_file`.
    ok(unsafe { ffi::cg_nbocos(f, b, z, &mut nbocos) }, "cannot count the BCs")?;
    for bc in 1..=nbocos {
        let mut name = name_buffer();
        let (mut bc_type, mut point_set, mut npnts, mut normal_index, mut normal_size, mut normal_type, mut ndataset) =
            (0, 0, 0 as CgSize, [0 as c_int; 3], 0 as CgSize, 0, 0);
        let status = unsafe {
            ffi::cg_boco_info(
                f,
                b,
                z,
                bc,
                name.as_mut_ptr(),
                &mut bc_type,
                &mut point_set,
                &mut npnts,
                normal_index.as_mut_ptr(),
                &mut normal_size,
                &mut normal_type,
                &mut ndataset,
            )
        };
        ok(status, "cannot read a BC")?;
        let name = from_buffer(&name);
        let mut points = vec![0 as CgSize; usize::try_from(npnts).map_err(|_| "a negative BC size")?];
        ok(
            unsafe { ffi::cg_boco_read(f, b, z, bc, points.as_mut_ptr(), std::ptr::null_mut()) },
            "cannot read a BC's points",
        )?;
        let mut location = 0;
        ok(unsafe { ffi::cg_boco_gridlocation_read(f, b, z, bc, &mut location) }, "cannot read a BC's location")?;
        let family = {
            let at = c_name(&format!("{zone_bc}/{name}"))?;
            let mut fam = name_buffer();
            let found = unsafe { ffi::cg_gopath(f, at.as_ptr()) } == 0
                && unsafe { ffi::cg_famname_read(fam.as_mut_ptr()) } == 0;
            found.then(|| from_buffer(&fam))
        };
        let number =
            family.as_ref().and_then(|n| families.get(n).copied().flatten()).unwrap_or_else(|| fun3d_of(bc_type));
        let t = Tag { name: family.unwrap_or(name.clone()), bc: number };
        let range = matches!(point_set, ffi::POINT_RANGE | ffi::ELEMENT_RANGE);
        let listed: Vec<i64> = if range && points.len() == 2 {
            (points[0] as i64..=points[1] as i64).collect()
        } else {
            points.iter().map(|&p| p as i64).collect()
        };
        if location == ffi::VERTEX {
            // At vertices: the boundary faces whose nodes are all listed.
            let set: std::collections::HashSet<u32> = listed.iter().map(|&v| (v - 1) as u32).collect();
            let faces = parts.triangles.iter().map(|c| &c[..]).chain(parts.quads.iter().map(|c| &c[..]));
            for (k, c) in faces.enumerate() {
                if c.iter().all(|v| set.contains(v)) {
                    tag[k] = Some(t.clone());
                }
            }
            continue;
        }
        for e in listed {
            match sections.elements.get(&e) {
                Some(Element::Triangle(i)) => tag[*i] = Some(t.clone()),
                Some(Element::Quad(i)) => tag[nt + *i] = Some(t.clone()),
                _ => return Err(format!("the BC {name:?} names element {e}, which is no boundary face")),
            }
        }
    }
    let section_name = |k: usize| if k < nt { sections.triangles[k].clone() } else { sections.quads[k - nt].clone() };
    Ok(tag.into_iter().enumerate().map(|(k, t)| t.unwrap_or_else(|| Tag { name: section_name(k), bc: 0 })).collect())
}

fn base_name(f: c_int, b: c_int) -> Result<String, String> {
    let mut name = name_buffer();
    let (mut cell, mut phys) = (0, 0);
    // SAFETY: as in `read_file`.
    ok(unsafe { ffi::cg_base_read(f, b, name.as_mut_ptr(), &mut cell, &mut phys) }, "cannot read the base")?;
    Ok(from_buffer(&name))
}

fn zone_name(f: c_int, b: c_int, z: c_int) -> Result<String, String> {
    let mut name = name_buffer();
    let mut zone_size: [CgSize; 9] = [0; 9];
    // SAFETY: as in `read_file`.
    ok(unsafe { ffi::cg_zone_read(f, b, z, name.as_mut_ptr(), zone_size.as_mut_ptr()) }, "cannot read the zone")?;
    Ok(from_buffer(&name))
}

/// The base's families, each with its `FUN3D_BC` number when it has one.
fn read_families(f: c_int, b: c_int) -> Result<HashMap<String, Option<i32>>, String> {
    let mut n = 0;
    let mut out = HashMap::new();
    let base = base_name(f, b)?;
    // SAFETY: as in `read_file`; the descriptor text the library allocates is freed by cg_free.
    ok(unsafe { ffi::cg_nfamilies(f, b, &mut n) }, "cannot count the families")?;
    for k in 1..=n {
        let mut name = name_buffer();
        let (mut nboco, mut ngeos) = (0, 0);
        ok(unsafe { ffi::cg_family_read(f, b, k, name.as_mut_ptr(), &mut nboco, &mut ngeos) }, "cannot read a family")?;
        let name = from_buffer(&name);
        let at = c_name(&format!("/{base}/{name}"))?;
        let mut number = None;
        let mut nd = 0;
        if unsafe { ffi::cg_gopath(f, at.as_ptr()) } == 0 && unsafe { ffi::cg_ndescriptors(&mut nd) } == 0 {
            for d in 1..=nd {
                let mut key = name_buffer();
                let mut text: *mut c_char = std::ptr::null_mut();
                if unsafe { ffi::cg_descriptor_read(d, key.as_mut_ptr(), &mut text) } != 0 || text.is_null() {
                    continue;
                }
                let value = unsafe { CStr::from_ptr(text) }.to_string_lossy().into_owned();
                unsafe { ffi::cg_free(text.cast()) };
                if from_buffer(&key) == "FUN3D_BC" {
                    number = value.trim().parse().ok();
                }
            }
        }
        out.insert(name, number);
    }
    Ok(out)
}

/// The grid of the parts, its tags in the order they first appear.
fn assemble(parts: Parts, tags: Vec<Tag>) -> Result<VolumeMesh, String> {
    let mut index: HashMap<(String, i32), i64> = HashMap::new();
    let mut distinct: Vec<Tag> = Vec::new();
    let mut parts = parts;
    parts.ids = tags
        .iter()
        .map(|t| {
            *index.entry((t.name.clone(), t.bc)).or_insert_with(|| {
                distinct.push(t.clone());
                distinct.len() as i64
            })
        })
        .collect();
    let (mut grid, ids) = super::assemble_mixed(parts, &|id| super::id_name(id)).map_err(|b| b.message)?;
    grid.surface.tags = ids.iter().map(|&id| distinct[(id - 1) as usize].clone()).collect();
    Ok(grid)
}
