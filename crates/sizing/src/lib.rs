//! The sizing field of Pirzadeh (2010): sources, the growth law (eqs. 4–5), the combination
//! rules (eq. 6), the anisotropic metric and the bounding-box auxiliary sources (eqs. 8–9).
//!
//! Not yet implemented: this crate is filled by the sizing-field issue (#3). The case file's
//! `[[source]]` tables are already parsed and validated by the `sourcegrid` binary.
