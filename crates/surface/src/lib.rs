//! Surface grids: 1D discretisation of model edges in the metric, and the 2D advancing front in
//! each face's parameter space.
//!
//! Not yet implemented: this crate is filled by the surface-grid issue (#4).
