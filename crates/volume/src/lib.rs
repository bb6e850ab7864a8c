//! Volume grids: advancing layers (viscous) and the 3D advancing front (inviscid), with front
//! closure and quality improvement.
//!
//! Not yet implemented: this crate is filled by the volume-grid (#5) and layers (#6) issues.
