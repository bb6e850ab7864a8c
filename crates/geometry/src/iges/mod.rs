//! IGES import.
