//! Surface and volume grid data, quality and validity measures, and the readers and writers of
//! mesh formats (UGRID, cogsg, VTU, Gmsh, SU2, STL).
//!
//! Not yet implemented: this crate is filled by the surface-grid (#4) and file-format (#7) issues.
