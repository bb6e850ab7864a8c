//! IGES import (IGES 5.3, fixed-format ASCII).
//!
//! Entities read: 100 circular arc, 102 composite curve, 108 plane, 110 line, 116 point (skipped:
//! not geometry of a face), 120 surface of revolution, 124 transformation matrix, 126 rational
//! B-spline curve, 128 rational B-spline surface, 141 boundary, 142 curve on a parametric surface,
//! 143 bounded surface, 144 trimmed surface. Analytic entities become exact NURBS. Other entities
//! (attributes such as 314 colour, 402 associativity, 406 property) are skipped with a note.
//! Lengths are kept in the file's units (reported as `units`); the global section's resolution
//! sets the sewing tolerance.
//!
//! Every fault in the file is an [`IgesError`] naming the line; limits on counts, degrees and
//! nesting are checked before anything is allocated.

mod entity;
mod faces;
mod file;
mod write;

use std::collections::{BTreeMap, HashSet};
use std::path::{Path, PathBuf};

pub use entity::MAX_DEPTH;
pub use file::{Global, MAX_RECORDS};
pub use write::{write_model, write_model_with, IgesWriter, Value, WriteOptions};

use crate::brep::{sew, RawFace};
use crate::tolerance::Tolerances;
use crate::{Aabb, Model, Tag};

/// A fault in an IGES file, at a line (1-based; 0 when it concerns the whole file).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{}{}: {message}", file.as_ref().map(|f| f.display().to_string()).unwrap_or_else(|| "<iges>".into()), if *line > 0 { format!(":{line}") } else { String::new() })]
pub struct IgesError {
    /// The file, when known.
    pub file: Option<PathBuf>,
    /// The line.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

impl IgesError {
    pub(crate) fn at(line: usize, message: impl Into<String>) -> Self {
        IgesError { file: None, line, message: message.into() }
    }
}

/// Largest IGES file read (bytes).
pub const MAX_FILE_BYTES: u64 = 2 << 30;

/// The result of an import.
#[derive(Debug)]
pub struct Import {
    /// The sewn model.
    pub model: Model,
    /// The global section.
    pub global: Global,
    /// Entities skipped, by type: (type, count).
    pub skipped: BTreeMap<i64, usize>,
}

fn entity_name(kind: i64) -> &'static str {
    match kind {
        106 => "copious data",
        112 => "parametric spline curve",
        114 => "parametric spline surface",
        116 => "point",
        118 => "ruled surface",
        122 => "tabulated cylinder",
        186 => "manifold solid B-rep",
        308 => "subfigure definition",
        314 => "colour definition",
        402 => "associativity instance",
        406 => "property",
        408 => "singular subfigure instance",
        410 => "view",
        502 => "vertex list",
        504 => "edge list",
        508 => "loop",
        510 => "face",
        514 => "shell",
        _ => "entity",
    }
}

/// Choices of the reader.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ReadOptions {
    /// Recompute every trimming curve's parameter-space image by projecting its model-space
    /// curve, even where the file gives a usable one (for files whose parameter curves are poor).
    pub reproject_trims: bool,
    /// The sewing tolerance, in model units, instead of the file's (or the default).
    pub sew_tolerance: Option<f64>,
}

/// Read and sew an IGES file.
pub fn read_file(path: &Path) -> Result<Import, IgesError> {
    read_file_with(path, ReadOptions::default())
}

/// Read and sew an IGES file with options.
pub fn read_file_with(path: &Path, options: ReadOptions) -> Result<Import, IgesError> {
    let with_file = |mut e: IgesError| {
        e.file = Some(path.to_path_buf());
        e
    };
    let meta = std::fs::metadata(path).map_err(|e| with_file(IgesError::at(0, format!("cannot read: {e}"))))?;
    if meta.len() > MAX_FILE_BYTES {
        return Err(with_file(IgesError::at(
            0,
            format!("file is {} bytes, more than the limit of {MAX_FILE_BYTES}", meta.len()),
        )));
    }
    let bytes = std::fs::read(path).map_err(|e| with_file(IgesError::at(0, format!("cannot read: {e}"))))?;
    let text = String::from_utf8_lossy(&bytes);
    read_with(&text, options).map_err(with_file)
}

/// Read and sew IGES text.
pub fn read(text: &str) -> Result<Import, IgesError> {
    read_with(text, ReadOptions::default())
}

/// Read and sew IGES text with options.
///
/// Where the parameter-space trimming curves the file prefers (PREF = 1, taken though their
/// model-space curves lie off them) leave the model open, the file is read again with every
/// trim projected from its model-space curve, and that reading is kept when it leaves fewer
/// edges open: the representation that agrees with the neighbouring faces is the right one.
pub fn read_with(text: &str, options: ReadOptions) -> Result<Import, IgesError> {
    let (first, preferred) = read_once(text, options)?;
    let open = first.model.open_edges().len();
    if open == 0 || preferred == 0 || options.reproject_trims {
        return Ok(first);
    }
    let (mut again, _) = read_once(text, ReadOptions { reproject_trims: true, ..options })?;
    let open_again = again.model.open_edges().len();
    if open_again >= open {
        return Ok(first);
    }
    again.model.notes.push(format!(
        "the parameter-space trimming curves the file prefers (PREF = 1) leave {open} edge(s) open, its model-space curves {open_again}: every trim taken from its model-space curve"
    ));
    Ok(again)
}

/// One reading of the file with `options` (see [`read_with`]), and how many loops it took by
/// their preferred parameter-space curves against their model-space ones.
fn read_once(text: &str, options: ReadOptions) -> Result<(Import, usize), IgesError> {
    let file = file::IgesFile::parse(text)?;
    // Surfaces used by trimmed/bounded surfaces are not faces by themselves.
    let mut used_surfaces: HashSet<usize> = HashSet::new();
    let dec = entity::Decoder::new(&file);
    for d in &file.directory {
        if d.kind == 143 || d.kind == 144 {
            let p = dec.params(d.de as i64, d)?;
            let idx = if d.kind == 144 { 0 } else { 1 };
            if let Some(file::Param::Int(s)) = p.list.get(idx).map(|l| &l.value) {
                used_surfaces.insert(*s as usize);
            }
        }
    }
    let mut reader = faces::FaceReader {
        dec: entity::Decoder::new(&file),
        tol: Tolerances::for_model(1.0, None),
        notes: Vec::new(),
        options,
        preferred_over_model: 0,
    };
    // Model size first (from the surfaces' control nets), for the tolerances.
    let mut bbox = Aabb::empty();
    for d in &file.directory {
        if matches!(d.kind, 128 | 120) {
            if let Ok(entity::SurfaceDef::Nurbs { surface, .. }) = reader.dec.surface(d.de as i64, d) {
                bbox = bbox.union(&surface.bbox());
            }
        }
    }
    // The model size is that of the geometry; the global section's "maximum coordinate" is only
    // a claim (the cube file states 1e7 for a cube of 500).
    let size = if bbox.is_empty() { file.global.max_coordinate.unwrap_or(1.0) } else { bbox.diagonal() };
    let tol = Tolerances::for_model(size, file.global.resolution).with_sew(options.sew_tolerance);
    reader.tol = tol;
    let mut faces: Vec<RawFace> = Vec::new();
    let mut skipped: BTreeMap<i64, usize> = BTreeMap::new();
    for d in &file.directory {
        let face = match d.kind {
            143 | 144 => reader.trimmed(d, 0)?,
            128 | 120 | 108 if !used_surfaces.contains(&d.de) => {
                if d.kind == 108 {
                    // A plane by itself bounds nothing.
                    reader.notes.push(format!(
                        "IGES 108 at DE {}: an unbounded plane not used by a trimmed surface; skipped",
                        d.de
                    ));
                    None
                } else {
                    reader.untrimmed(d, 0)?
                }
            }
            100 | 102 | 110 | 124 | 126 | 128 | 120 | 108 | 141 | 142 => None,
            other => {
                *skipped.entry(other).or_default() += 1;
                None
            }
        };
        if let Some(mut f) = face {
            f.tag = faces.len();
            faces.push(f);
        }
    }
    let preferred = reader.preferred_over_model;
    let mut notes = reader.notes;
    for (k, n) in &skipped {
        notes.push(format!("skipped {n} entit{} of type {k} ({})", if *n == 1 { "y" } else { "ies" }, entity_name(*k)));
    }
    if faces.is_empty() {
        return Err(IgesError::at(
            0,
            "the file defines no surface that sourcegrid reads (entities 128, 120, 143, 144)",
        ));
    }
    let tags = (0..faces.len()).map(|i| Tag::new(format!("face{}", i + 1), 0)).collect();
    let model = sew(faces, tags, tol, &file.global.units, notes);
    Ok((Import { model, global: file.global, skipped }, preferred))
}
