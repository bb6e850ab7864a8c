//! The few functions of the CGNS mid-level library (libcgns, Debian's `libcgns-dev`) that the
//! CGNS format uses, and the enumeration values they take (from `cgnslib.h`, CGNS 3.4 and 4.x
//! alike). `cgsize_t` is the library's: 64-bit where its `cgnstypes.h` says `CG_BUILD_64BIT`
//! (the build script reads it, cfg `cgsize64`), else 32-bit (Debian's build).

use std::ffi::{c_char, c_int, c_void};

#[cfg(cgsize64)]
pub type CgSize = i64;
#[cfg(not(cgsize64))]
pub type CgSize = i32;

pub const CG_MODE_READ: c_int = 0;
pub const CG_MODE_WRITE: c_int = 1;
pub const CG_FILE_HDF5: c_int = 2;

pub const UNSTRUCTURED: c_int = 3;
pub const REAL_DOUBLE: c_int = 4;
pub const POINT_RANGE: c_int = 4;
pub const ELEMENT_RANGE: c_int = 6;
pub const FACE_CENTER: c_int = 4;
pub const VERTEX: c_int = 2;

pub const TRI_3: c_int = 5;
pub const QUAD_4: c_int = 7;
pub const TETRA_4: c_int = 10;
pub const PYRA_5: c_int = 12;
pub const PENTA_6: c_int = 14;
pub const MIXED: c_int = 20;

/// DataClass_t: data in units the file does not state (the model's).
pub const NORMALIZED_BY_UNKNOWN_DIMENSIONAL: c_int = 4;

pub const BC_TYPE_USER_DEFINED: c_int = 1;
pub const BC_EXTRAPOLATE: c_int = 6;
pub const BC_FARFIELD: c_int = 7;
pub const BC_INFLOW_SUPERSONIC: c_int = 11;
pub const BC_SYMMETRY_PLANE: c_int = 16;
pub const BC_WALL_INVISCID: c_int = 21;
pub const BC_WALL_VISCOUS: c_int = 22;

#[link(name = "cgns")]
extern "C" {
    pub fn cg_open(filename: *const c_char, mode: c_int, fn_: *mut c_int) -> c_int;
    pub fn cg_close(fn_: c_int) -> c_int;
    pub fn cg_set_file_type(file_type: c_int) -> c_int;
    pub fn cg_get_error() -> *const c_char;
    pub fn cg_base_write(fn_: c_int, name: *const c_char, cell_dim: c_int, phys_dim: c_int, b: *mut c_int) -> c_int;
    pub fn cg_zone_write(
        fn_: c_int,
        b: c_int,
        name: *const c_char,
        size: *const CgSize,
        zone_type: c_int,
        z: *mut c_int,
    ) -> c_int;
    pub fn cg_coord_write(
        fn_: c_int,
        b: c_int,
        z: c_int,
        data_type: c_int,
        name: *const c_char,
        coord: *const c_void,
        c: *mut c_int,
    ) -> c_int;
    pub fn cg_section_write(
        fn_: c_int,
        b: c_int,
        z: c_int,
        name: *const c_char,
        element_type: c_int,
        start: CgSize,
        end: CgSize,
        nbndry: c_int,
        elements: *const CgSize,
        s: *mut c_int,
    ) -> c_int;
    pub fn cg_poly_section_write(
        fn_: c_int,
        b: c_int,
        z: c_int,
        name: *const c_char,
        element_type: c_int,
        start: CgSize,
        end: CgSize,
        nbndry: c_int,
        elements: *const CgSize,
        offsets: *const CgSize,
        s: *mut c_int,
    ) -> c_int;
    pub fn cg_boco_write(
        fn_: c_int,
        b: c_int,
        z: c_int,
        name: *const c_char,
        bc_type: c_int,
        point_set: c_int,
        npnts: CgSize,
        pnts: *const CgSize,
        bc: *mut c_int,
    ) -> c_int;
    pub fn cg_boco_gridlocation_write(fn_: c_int, b: c_int, z: c_int, bc: c_int, location: c_int) -> c_int;
    pub fn cg_family_write(fn_: c_int, b: c_int, name: *const c_char, f: *mut c_int) -> c_int;
    pub fn cg_fambc_write(fn_: c_int, b: c_int, f: c_int, name: *const c_char, bc_type: c_int, bc: *mut c_int)
        -> c_int;
    pub fn cg_gopath(fn_: c_int, path: *const c_char) -> c_int;
    pub fn cg_famname_write(name: *const c_char) -> c_int;
    pub fn cg_descriptor_write(name: *const c_char, text: *const c_char) -> c_int;
    pub fn cg_dataclass_write(dataclass: c_int) -> c_int;
    pub fn cg_exponents_write(data_type: c_int, exponents: *const c_void) -> c_int;

    pub fn cg_nbases(fn_: c_int, n: *mut c_int) -> c_int;
    pub fn cg_base_read(fn_: c_int, b: c_int, name: *mut c_char, cell_dim: *mut c_int, phys_dim: *mut c_int) -> c_int;
    pub fn cg_nzones(fn_: c_int, b: c_int, n: *mut c_int) -> c_int;
    pub fn cg_zone_type(fn_: c_int, b: c_int, z: c_int, zone_type: *mut c_int) -> c_int;
    pub fn cg_zone_read(fn_: c_int, b: c_int, z: c_int, name: *mut c_char, size: *mut CgSize) -> c_int;
    pub fn cg_coord_read(
        fn_: c_int,
        b: c_int,
        z: c_int,
        name: *const c_char,
        data_type: c_int,
        rmin: *const CgSize,
        rmax: *const CgSize,
        coord: *mut c_void,
    ) -> c_int;
    pub fn cg_nsections(fn_: c_int, b: c_int, z: c_int, n: *mut c_int) -> c_int;
    pub fn cg_section_read(
        fn_: c_int,
        b: c_int,
        z: c_int,
        s: c_int,
        name: *mut c_char,
        element_type: *mut c_int,
        start: *mut CgSize,
        end: *mut CgSize,
        nbndry: *mut c_int,
        parent_flag: *mut c_int,
    ) -> c_int;
    pub fn cg_ElementDataSize(fn_: c_int, b: c_int, z: c_int, s: c_int, size: *mut CgSize) -> c_int;
    pub fn cg_elements_read(
        fn_: c_int,
        b: c_int,
        z: c_int,
        s: c_int,
        elements: *mut CgSize,
        parent_data: *mut CgSize,
    ) -> c_int;
    pub fn cg_poly_elements_read(
        fn_: c_int,
        b: c_int,
        z: c_int,
        s: c_int,
        elements: *mut CgSize,
        offsets: *mut CgSize,
        parent_data: *mut CgSize,
    ) -> c_int;
    pub fn cg_nbocos(fn_: c_int, b: c_int, z: c_int, n: *mut c_int) -> c_int;
    pub fn cg_boco_info(
        fn_: c_int,
        b: c_int,
        z: c_int,
        bc: c_int,
        name: *mut c_char,
        bc_type: *mut c_int,
        point_set: *mut c_int,
        npnts: *mut CgSize,
        normal_index: *mut c_int,
        normal_list_size: *mut CgSize,
        normal_data_type: *mut c_int,
        ndataset: *mut c_int,
    ) -> c_int;
    pub fn cg_boco_read(fn_: c_int, b: c_int, z: c_int, bc: c_int, pnts: *mut CgSize, normals: *mut c_void) -> c_int;
    pub fn cg_boco_gridlocation_read(fn_: c_int, b: c_int, z: c_int, bc: c_int, location: *mut c_int) -> c_int;
    pub fn cg_famname_read(name: *mut c_char) -> c_int;
    pub fn cg_nfamilies(fn_: c_int, b: c_int, n: *mut c_int) -> c_int;
    pub fn cg_family_read(
        fn_: c_int,
        b: c_int,
        f: c_int,
        name: *mut c_char,
        nboco: *mut c_int,
        ngeos: *mut c_int,
    ) -> c_int;
    pub fn cg_ndescriptors(n: *mut c_int) -> c_int;
    pub fn cg_descriptor_read(k: c_int, name: *mut c_char, text: *mut *mut c_char) -> c_int;
    pub fn cg_free(data: *mut c_void) -> c_int;
}
