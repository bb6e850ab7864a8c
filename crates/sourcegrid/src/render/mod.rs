//! Pictures made by sourcegrid itself (PNG, no GPU or display): the sizing field on a planar cut
//! and along a line. Grid pictures follow with the surface and volume grids.

pub mod canvas;
pub mod field;
pub mod grid;
