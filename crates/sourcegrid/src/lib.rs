//! sourcegrid as a library: the `mesh` pipeline ([`pipeline::mesh`]: case file → model →
//! sizing field → surface grid → layers and tetrahedra → checks → files) returning a typed
//! [`report::Report`] (what `report.json` holds), and the parts the other commands share —
//! the case file ([`case`]), the model ([`model`]), the field ([`field`]), the measures of a
//! grid file ([`check`]), the pictures ([`render`]). The `sourcegrid` binary parses the
//! command line and maps a [`error::Failure`] to its exit status; a Python module calls the
//! same pipeline.

pub mod case;
pub mod check;
pub mod error;
pub mod field;
#[cfg(test)]
mod fuzz;
pub mod inspect;
pub mod log;
pub mod model;
pub mod pipeline;
pub mod points;
pub mod progress;
pub mod render;
pub mod report;
pub mod view;

/// A report on standard output. A reader that closes early (`| head`) has what it asked for:
/// the rest is dropped without a panic.
pub fn print_out(text: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stdout().lock(), "{text}");
}
