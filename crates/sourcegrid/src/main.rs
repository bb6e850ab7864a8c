//! `sourcegrid`: source-controlled unstructured grids for aerodynamic CFD (Pirzadeh 2010).
//!
//! The binary owns the case file, the command line, progress and reports; the stages live in
//! the library crates (geometry → sizing → surface → volume → mesh files).

mod case;
mod check;
mod error;
mod field;
#[cfg(test)]
mod fuzz;
mod inspect;
mod model;
mod points;
mod render;
mod report;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use case::Case;
use error::{Failure, InputError};

#[derive(Parser)]
#[command(
    name = "sourcegrid",
    version,
    about = "Source-controlled unstructured grids for aerodynamic CFD (the method of Pirzadeh 2010, NASA VGRID)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Generate the grid of a case: surface grid, viscous layers, tetrahedra, files and report.
    Mesh {
        /// The case file (TOML).
        case: PathBuf,
        /// Output folder (default: `out/` beside the case).
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Stop after the surface grid.
        #[arg(long)]
        surface_only: bool,
        /// Worker threads (default: all cores).
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..=4096))]
        threads: Option<u32>,
        /// Refuse a surface grid of more triangles than this (memory stays bounded).
        #[arg(long, default_value_t = DEFAULT_MAX_TRIANGLES)]
        max_triangles: usize,
        /// Refuse a volume grid of more tetrahedra than this (0.26 GB per million).
        #[arg(long, default_value_t = DEFAULT_MAX_TETRAHEDRA)]
        max_tetrahedra: usize,
    },
    /// Evaluate the sizing field at points read from CSV (x,y,z); CSV to stdout.
    Size {
        /// The case file.
        case: PathBuf,
        /// Points, one `x,y,z` per line (a header line is allowed).
        #[arg(long)]
        points: PathBuf,
        /// Bounding-box variant for surface sources.
        #[arg(long, value_parser = ["paper", "footpoint", "direct"])]
        bbox: Option<String>,
    },
    /// Validity and quality of a grid file, as JSON (with a case: metric edge lengths too).
    Check {
        /// The grid file (.ugrid, .b8.ugrid, .lb8.ugrid, .cogsg, .vtu, .msh, .su2).
        mesh: PathBuf,
        /// Measure edge lengths in this case's sizing field.
        #[arg(long)]
        case: Option<PathBuf>,
    },
    /// Draw a case's geometry or sizing field, or a grid, as PNG.
    Render {
        /// A case file or a grid file.
        input: PathBuf,
        /// The PNG to write.
        #[arg(short, long)]
        output: PathBuf,
        /// A planar cut, e.g. `y=0`.
        #[arg(long)]
        cut: Option<String>,
        /// Draw a field on the cut (`spacing`).
        #[arg(long, value_parser = ["spacing"])]
        field: Option<String>,
        /// Plot the spacing along a segment `x0,y0,z0:x1,y1,z1` instead of a cut.
        #[arg(long)]
        line: Option<String>,
        /// View of a surface grid: iso, x, -x, y, -y, z, -z (the direction looked along).
        #[arg(long, default_value = "iso")]
        view: String,
        /// Magnify a cut through the volume grid about the grid's centre (or `--center`).
        #[arg(long, default_value_t = 1.0)]
        zoom: f64,
        /// The point `x,y,z` a zoomed cut is centred on (default: the grid's centre).
        #[arg(long)]
        center: Option<String>,
        /// With a grid file: the case it was made from, so that a cut through a stretched
        /// field's grid is coloured by the dihedral angles in the case's metric.
        #[arg(long)]
        case: Option<PathBuf>,
    },
    /// Predicted node and tetrahedron counts from the sizing field alone.
    Estimate {
        /// The case file.
        case: PathBuf,
    },
    /// The model of a case or of a CAD file (IGES, STEP), as JSON.
    Inspect {
        /// A case file (.toml), an IGES file (.igs, .iges) or a STEP file (.stp, .step).
        input: PathBuf,
    },
}

/// Default limit of `mesh --max-triangles`.
const DEFAULT_MAX_TRIANGLES: usize = 20_000_000;
/// Default limit of `mesh --max-tetrahedra` (about 26 GB).
const DEFAULT_MAX_TETRAHEDRA: usize = 100_000_000;

/// Grid sizes `mesh` refuses to exceed.
struct Limits {
    triangles: usize,
    tetrahedra: usize,
}

fn inspect(input: &Path) -> Result<(), Failure> {
    let json = if model::is_cad(input) {
        let model = model::read_cad(input, false, None)?;
        inspect::summary(&model, &input.display().to_string(), None)
    } else {
        let case = Case::load(input)?;
        let model = model::build(&case)?;
        inspect::summary(&model, &input.display().to_string(), Some(case.file.sources.len()))
    };
    print_out(
        &serde_json::to_string_pretty(&json)
            .map_err(|e| Failure::Internal { stage: "inspect", message: e.to_string() })?,
    );
    Ok(())
}

/// A report on standard output. A reader that closes early (`| head`) has what it asked for:
/// the rest is dropped without a panic.
pub(crate) fn print_out(text: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stdout().lock(), "{text}");
}

/// The layer request of a case: walls by model face, heights, kind of cells.
fn layer_spec(
    case: &Case,
    model: &geometry::Model,
    l: &case::LayersSection,
) -> Result<volume::layers::LayerSpec, Failure> {
    let mut walls = vec![false; model.faces.len()];
    let faces = field::faces(Some(&l.faces), model)
        .map_err(|(_, m)| case.error_at(&[case::Seg::Key("layers"), case::Seg::Key("faces")], m))?;
    for f in faces {
        walls[f.0 as usize] = true;
    }
    Ok(volume::layers::LayerSpec {
        walls,
        first_height: l.first_height,
        growth: l.growth_rate,
        max_layers: l.max_layers as usize,
        elements: if l.elements == "tet" { volume::layers::Elements::Tet } else { volume::layers::Elements::Prism },
    })
}

/// Why a surface grid that failed its checks (SPEC §6) cannot bound a volume grid, and whether
/// the input is to blame: triangles of two different shells that cross mean that the bodies
/// overlap (or one crosses the far field), or come closer than the surface spacing resolves —
/// the user's to mend (exit 2); a shell that crosses itself or is left open is the surface
/// mesher's failure (exit 1). None when the surface grid passed.
fn surface_failure(
    model: &geometry::Model,
    grid: &mesh::SurfaceMesh,
    rep: &serde_json::Value,
) -> Option<(String, bool)> {
    if rep["valid"] == true {
        return None;
    }
    let shell_of = |face: u64| model.shells.iter().position(|sh| sh.faces.iter().any(|f| f.0 as u64 + 1 == face));
    if let Some(c) = rep["self_intersections"].as_array().and_then(|c| c.first()) {
        let face = |k: usize| c["faces"][k].as_u64().unwrap_or(0);
        let at = c["triangles"][0].as_u64().map_or([f64::NAN; 3], |t| {
            let tri = grid.triangles[t as usize - 1].map(|v| grid.points[v as usize]);
            [0, 1, 2].map(|k| (tri[0][k] + tri[1][k] + tri[2][k]) / 3.0)
        });
        let (a, b) = (face(0), face(1));
        let shells = (shell_of(a), shell_of(b));
        let near = format!("near ({:.6e}, {:.6e}, {:.6e})", at[0], at[1], at[2]);
        if shells.0 != shells.1 {
            return Some((
                format!(
                    "the surface grid of face {a} crosses that of face {b} {near} (report.json lists the crossing pairs): \
                     they bound different bodies (or a body and the far field), so the bodies overlap, or come closer there than \
                     the surface spacing resolves — move them apart, or refine the gap with a source (face numbers as \
                     `sourcegrid inspect` lists them)"
                ),
                true,
            ));
        }
        return Some((format!("the surface grid crosses itself between faces {a} and {b} {near} (report.json lists the crossing pairs)"), false));
    }
    let defect = rep["defects"].as_array().and_then(|d| d.first()).and_then(|d| d.as_str()).unwrap_or("a defect");
    Some((format!("the surface grid is not closed: {defect}"), false))
}

fn mesh(case_path: &Path, output: Option<PathBuf>, surface_only: bool, limits: Limits) -> Result<(), Failure> {
    let t0 = std::time::Instant::now();
    let case = Case::load(case_path)?;
    let model = model::build(&case)?;
    let closed = model.shells.iter().filter(|s| s.closed).count();
    eprintln!(
        "geometry: {} faces, {} edges, {} shells ({} closed), area {:.6e}, {:.2} s",
        model.faces.len(),
        model.edges.iter().filter(|e| !e.degenerate).count(),
        model.shells.len(),
        closed,
        model.area(),
        t0.elapsed().as_secs_f64()
    );
    for o in model.open_edges() {
        eprintln!(
            "  open edge {} between faces {:?}, length {:.3e}",
            o.edge.0 + 1,
            o.faces.iter().map(|f| f.0 + 1).collect::<Vec<_>>(),
            o.length
        );
    }
    for n in &model.notes {
        eprintln!("  note: {n}");
    }
    if !surface_only {
        model::require_closed(&case, &model)?;
    }
    let t1 = std::time::Instant::now();
    let field = field::build(&case, &model, None)?;
    for w in field.warnings() {
        eprintln!("warning: {w}");
    }
    eprintln!(
        "sizing: {} sources ({} tables), spacing in [{:.3e}, {:.3e}], bounding boxes `{}`, {:.2} s",
        field.sources().len(),
        case.file.sources.len(),
        field.bounds().min,
        field.bounds().max,
        field.mode(),
        t1.elapsed().as_secs_f64()
    );
    let out = output.unwrap_or_else(|| case.folder().join("out"));
    let t2 = std::time::Instant::now();
    // Progress on a terminal only (quiet when stderr is a file or a pipe).
    let terminal = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let progress = |done: usize, all: usize| {
        if terminal {
            eprint!("\rsurface grid: {done}/{all} faces");
        }
    };
    let result = surface::mesh_model_limited(&model, &field, &progress, limits.triangles);
    if terminal {
        eprintln!();
    }
    let (grid, faces) = result.map_err(|e| match e {
        // The model cannot be meshed (an open loop, a zero-area face): bad input, exit 2.
        surface::SurfaceError::Geometry { .. } => Failure::Input(InputError::file(
            &case.path,
            format!("the geometry cannot be meshed: {e} (face numbers as `sourcegrid inspect` lists them)"),
        )),
        surface::SurfaceError::TooLarge { .. } => Failure::Input(InputError::file(
            &case.path,
            format!(
                "{e} ({} triangles, `--max-triangles`): check the sources' spacings and the sizing bounds",
                limits.triangles
            ),
        )),
        _ => Failure::Internal { stage: "surface grid", message: e.to_string() },
    })?;
    let surface_seconds = t2.elapsed().as_secs_f64();
    eprintln!(
        "surface grid: {} nodes, {} triangles, {:.2} s",
        grid.points.len(),
        grid.triangles.len(),
        surface_seconds
    );
    let seconds = report::Seconds {
        geometry: t1.duration_since(t0).as_secs_f64(),
        sizing: t2.duration_since(t1).as_secs_f64(),
        surface: surface_seconds,
    };
    let mut rep = report::surface(&model, &field, &grid, &faces, seconds);
    let mut grid = mesh::VolumeMesh::tetrahedral(grid, Vec::new());
    if !surface_only {
        if let Some((message, input)) = surface_failure(&model, &grid.surface, &rep) {
            // No volume grid can have this boundary: stop here, the surface grid and the
            // report (which lists the defects) written for diagnosis.
            rep["volume_error"] = serde_json::json!(message);
            report::write_all(&case, &out, &grid, &rep)?;
            let message = format!("{message} (the surface grid and report.json are in {})", out.display());
            return Err(if input {
                Failure::Input(InputError::file(&case.path, message))
            } else {
                Failure::Internal { stage: "surface grid", message }
            });
        }
        let t3 = std::time::Instant::now();
        let progress = |made: usize, open: usize| {
            if terminal {
                eprint!("\rvolume grid: {made} tetrahedra, {open} front faces   ");
            }
        };
        // Refuse at once a field that asks for far more tetrahedra than the limit: the metric
        // volume bounds it (docs/estimate.md); integrated only when a crude bound is over.
        let domain = geometry::Aabb::from_points(&grid.surface.points);
        let e = domain.max - domain.min;
        let crude = volume::estimate::TETS_PER_METRIC_VOLUME * e.x * e.y * e.z / field.bounds().min.powi(3);
        if crude > limits.tetrahedra as f64 {
            let mut oriented = grid.surface.clone();
            oriented.orient_as_domain();
            // The coarse quadrature: a bound, not a count (within tens of percent).
            let e = volume::estimate::estimate_with(&oriented, &field, 16.0);
            if e.tetrahedra as f64 > 2.0 * limits.tetrahedra as f64 {
                rep["valid"] = serde_json::json!(false);
                let message = format!(
                    "the sizing field asks for about {:.3e} tetrahedra, more than the limit of {} (`--max-tetrahedra`): check the sources' spacings and the sizing bounds",
                    e.tetrahedra as f64, limits.tetrahedra
                );
                rep["volume_error"] = serde_json::json!(message);
                report::write_all(&case, &out, &grid, &rep)?;
                return Err(Failure::Input(InputError::file(
                    &case.path,
                    format!("{message} (the surface grid and report.json are in {})", out.display()),
                )));
            }
        }
        let result = match &case.file.layers {
            None => volume::mesh_volume_limited(&grid.surface, &field, &progress, limits.tetrahedra)
                .map(|(g, r)| (g, r, None)),
            Some(section) => {
                let spec = layer_spec(&case, &model, section)?;
                let remesh = |f: u32, points: &[mesh::Point3], moved: &[(u32, u32)]| {
                    surface::remesh_face(&model, f as usize, &field, points, moved).map_err(|e| e.to_string())
                };
                eprintln!(
                    "layers: first height {:e}, growth {}, at most {} layers of {}s on {} faces",
                    spec.first_height,
                    spec.growth,
                    spec.max_layers,
                    section.elements,
                    spec.walls.iter().filter(|&&w| w).count()
                );
                volume::mesh_layered(&grid.surface, &field, &spec, &remesh, &progress, limits.tetrahedra)
                    .map(|(g, r)| (g, r.inviscid.clone(), Some(r)))
            }
        };
        if terminal {
            eprintln!();
        }
        let (vgrid, vrep, layered) = match result {
            Ok(v) => v,
            Err(
                e @ (volume::VolumeError::NoVolume(_)
                | volume::VolumeError::Layers(volume::layers::LayerError::NoWall)
                | volume::VolumeError::Layers(volume::layers::LayerError::NotPlanar { .. })),
            ) => return Err(Failure::Input(InputError::file(&case.path, e.to_string()))),
            Err(e) => {
                // For diagnosis: the surface grid and a report that says what failed.
                rep["valid"] = serde_json::json!(false);
                rep["volume_error"] = serde_json::json!(e.to_string());
                report::write_all(&case, &out, &grid, &rep)?;
                if let volume::VolumeError::Front(volume::FrontError::TooLarge { .. }) = e {
                    return Err(Failure::Input(InputError::file(
                        &case.path,
                        format!("{e} (`--max-tetrahedra`; the surface grid and report.json are in {})", out.display()),
                    )));
                }
                return Err(Failure::Internal {
                    stage: "volume grid",
                    message: format!("{e} (the surface grid and report.json are in {})", out.display()),
                });
            }
        };
        let volume_seconds = t3.elapsed().as_secs_f64();
        if let Some(l) = &layered {
            let s = &l.layers;
            eprintln!(
                "layers: {} prisms, {} pyramids, {} tetrahedra in {:.2} s; {}–{} layers per wall node ({} of {} full, {} stopped by the spacing, {} by stretched tops, {} by proximity, {} with no direction, {} lowered for validity); {} faces triangulated again",
                l.viscous.0, l.viscous.1, l.viscous.2, l.layer_seconds, s.counts.0, s.counts.1, s.full, s.wall_nodes,
                s.by_spacing, s.by_stretching, s.by_proximity, s.invisible, s.by_validity, l.remeshed_faces
            );
        }
        eprintln!(
            "volume grid: {} nodes, {} cells, {:.2} s ({} cavities re-meshed{})",
            vgrid.surface.points.len(),
            vgrid.cells(),
            volume_seconds,
            vrep.front.cavities,
            if vrep.merged.is_empty() && vrep.merged_on_edges == 0 {
                String::new()
            } else {
                format!(
                    "; {} boundary nodes merged inside faces and {} along model edges, {} boundary triangles left",
                    vrep.merged.len(),
                    vrep.merged_on_edges,
                    vgrid.surface.triangles.len()
                )
            }
        );
        if let Some(why) = vrep.bulk.as_ref().and_then(|b| b.abandoned.as_ref()) {
            eprintln!("warning: the Delaunay bulk was dropped and the region filled by the front alone: {why}");
        }
        let inviscid_from = vgrid.tets.len() - layered.as_ref().map_or(vgrid.tets.len(), |l| l.inviscid_tetrahedra);
        let mut vgrid = vgrid;
        let bound = case.file.volume.min_dihedral.map(|b| volume::raise_to_bound(&mut vgrid, inviscid_from, &field, b));
        if let Some(b) = &bound {
            eprintln!(
                "dihedral bound {}°: {} tetrahedra below it after the improvement, {} left, {:.2} s",
                b.bound_deg, b.below_before, b.below_after, b.seconds
            );
            if b.below_after > 0 {
                eprintln!(
                    "warning: {} tetrahedra stay below the dihedral bound of {}° ([volume] min_dihedral; report.json → improve.dihedral_bound): no reconnection, move or split raised them",
                    b.below_after, b.bound_deg
                );
            }
        }
        let volume_seconds = volume_seconds + bound.as_ref().map_or(0.0, |b| b.seconds);
        if !vrep.merged.is_empty() || vrep.merged_on_edges > 0 || vrep.improve.boundary_moves > 0 {
            // The adaptation merged boundary nodes along their faces or slid them in their
            // planes: the surface grid is the final boundary, measured again.
            let mut faces = faces.clone();
            for f in faces.iter_mut() {
                f.triangles = 0;
            }
            for &f in &vgrid.surface.faces {
                faces[f as usize].triangles += 1;
            }
            for &f in &vrep.merged {
                let r = &mut faces[f as usize];
                r.interior_nodes = r.interior_nodes.saturating_sub(1);
            }
            let mut boundary = vgrid.surface.clone();
            boundary.compact();
            let before = rep["seconds"].clone();
            rep = report::surface(&model, &field, &boundary, &faces, seconds);
            let spent = |k: &str| before[k].as_f64().unwrap_or(0.0);
            let s = &mut rep["seconds"];
            for k in ["checks", "measures"] {
                s[k] = serde_json::json!(spent(k) + s[k].as_f64().unwrap_or(0.0));
            }
            s["total"] = serde_json::json!(s["total"].as_f64().unwrap_or(0.0) + spent("checks") + spent("measures"));
        }
        report::volume(&mut rep, &field, &vgrid, &vrep, volume_seconds, inviscid_from);
        if let Some(b) = &bound {
            rep["improve"]["dihedral_bound"] = serde_json::json!({
                "bound_deg": b.bound_deg,
                "below_before": b.below_before,
                "below_after": b.below_after,
                "edge_removals": b.stats.edge_removals,
                "face_swaps": b.stats.face_swaps,
                "moves": b.stats.moves,
                "edge_splits": b.stats.edge_splits,
                "seconds": b.seconds,
            });
        }
        if let Some(l) = &layered {
            report::layers(&mut rep, &vgrid, l, volume_seconds);
        }
        grid = vgrid;
    }
    report::write_all(&case, &out, &grid, &rep)?;
    let q = &rep["quality"];
    let in_metric = match (q["metric_angles"]["min_deg"].as_f64(), q["metric_angles"]["max_deg"].as_f64()) {
        (Some(lo), Some(hi)) => format!(" ({lo:.1}°–{hi:.1}° in the metric)"),
        _ => String::new(),
    };
    // Volume grids: the tetrahedra's dihedral angles too (in the metric on stretched fields).
    let dihedral = match (q["min_dihedral_deg"].as_f64(), q["max_dihedral_deg"].as_f64()) {
        (Some(lo), Some(hi)) => {
            let m = match (q["metric_dihedral"]["min_deg"].as_f64(), q["metric_dihedral"]["max_deg"].as_f64()) {
                (Some(a), Some(b)) => format!(" ({a:.1}°–{b:.1}° in the metric)"),
                _ => String::new(),
            };
            format!("; dihedral angles {lo:.1}°–{hi:.1}°{m}")
        }
        _ => String::new(),
    };
    eprintln!(
        "valid: {}; {:.1} % of edges in [1/√2, √2] of the metric; angles {:.1}°–{:.1}°{in_metric}{dihedral}; written to {}",
        rep["valid"],
        100.0 * q["metric_edge_length"]["fraction_in_unit_range"].as_f64().unwrap_or(0.0),
        q["min_angle_deg"].as_f64().unwrap_or(0.0),
        q["max_angle_deg"].as_f64().unwrap_or(0.0),
        out.display()
    );
    Ok(())
}

/// `estimate`: the surface grid (made, since the domain is what it bounds), then the metric
/// volume of the domain and the counts it predicts, as JSON.
fn estimate(case_path: &Path) -> Result<(), Failure> {
    let t0 = std::time::Instant::now();
    let case = Case::load(case_path)?;
    let model = model::build(&case)?;
    let field = field::build(&case, &model, None)?;
    let (grid, _) = surface::mesh_model(&model, &field).map_err(|e| match e {
        surface::SurfaceError::Geometry { .. } => {
            Failure::Input(InputError::file(&case.path, format!("the geometry cannot be meshed: {e}")))
        }
        _ => Failure::Internal { stage: "surface grid", message: e.to_string() },
    })?;
    let mut grid = grid;
    let domain = grid.orient_as_domain();
    if !(domain > 0.0) {
        return Err(
            InputError::file(&case.path, "the surface grid encloses no volume: `estimate` needs a far field").into()
        );
    }
    let t1 = std::time::Instant::now();
    let e = volume::estimate::estimate(&grid, &field);
    let json = serde_json::json!({
        "nodes": e.nodes,
        "tetrahedra": e.tetrahedra,
        "triangles": grid.triangles.len(),
        "surface_nodes": grid.points.len(),
        "metric_volume": e.metric_volume,
        "volume": e.volume,
        "surface_grid_volume": domain,
        "cells": e.cells,
        "anisotropic": field.is_anisotropic(),
        "note": if field.is_anisotropic() {
            "stretched sources: this counts what the field asks; the adapted grids came 12-14 % below it in free space and 27-29 % below where the sources meet surfaces (docs/estimate.md)"
        } else {
            "fitted on isotropic grids: within a few percent on the examples (docs/estimate.md)"
        },
        "seconds": { "surface": t1.duration_since(t0).as_secs_f64(), "integral": t1.elapsed().as_secs_f64() },
    });
    print_out(
        &serde_json::to_string_pretty(&json)
            .map_err(|e| Failure::Internal { stage: "estimate", message: e.to_string() })?,
    );
    Ok(())
}

fn parse_point(s: &str) -> Option<geometry::Point3> {
    let v: Vec<f64> = s.split(',').map(|x| x.trim().parse::<f64>()).collect::<Result<_, _>>().ok()?;
    (v.len() == 3 && v.iter().all(|x| x.is_finite())).then(|| geometry::Point3::new(v[0], v[1], v[2]))
}

/// What `render` draws.
struct RenderOptions {
    cut: Option<String>,
    field_name: Option<String>,
    line: Option<String>,
    view: String,
    frame: Frame,
    case: Option<PathBuf>,
}

/// How a cut through a volume grid is framed: magnified `zoom` times about `center` (default:
/// the grid's centre).
#[derive(Clone, Copy)]
struct Frame {
    zoom: f64,
    center: Option<geometry::Point3>,
}

fn cut_text(cut: render::field::Cut) -> String {
    format!("{}={}", ["x", "y", "z"][cut.axis], cut.value)
}

/// Draw a cut through a volume grid, framed as `frame` says; on a stretched `field` the
/// tetrahedra are coloured by their dihedral angles in its metric (on an isotropic one those
/// are the model's angles).
fn save_cut(
    grid: &mesh::VolumeMesh,
    cut: render::field::Cut,
    frame: Frame,
    title: &str,
    output: &Path,
    field: Option<&sizing::SizingField>,
) -> Result<(), Failure> {
    let mut region = geometry::Aabb::from_points(&grid.surface.points);
    if frame.zoom > 1.0 || frame.center.is_some() {
        let c = frame.center.unwrap_or_else(|| nalgebra::center(&region.min, &region.max));
        let half = (region.max - region.min) / (2.0 * frame.zoom);
        region = geometry::Aabb { min: c - half, max: c + half };
    }
    let cells = if grid.is_mixed() {
        let n = |c: usize| if c >= 10_000 { format!("{}k", c / 1000) } else { c.to_string() };
        format!("{} tets, {} prisms, {} pyramids", n(grid.tets.len()), n(grid.prisms.len()), n(grid.pyramids.len()))
    } else {
        format!("{} tetrahedra", grid.tets.len())
    };
    let label = format!("{title}: {cells}, cut {}", cut_text(cut));
    let least = field.filter(|f| f.is_anisotropic()).map(|f| {
        use rayon::prelude::*;
        let metric: Vec<nalgebra::Matrix3<f64>> = grid.surface.points.par_iter().map(|p| f.size(p).metric()).collect();
        mesh::quality::tet_metric_dihedrals(grid, |v| metric[v as usize]).2
    });
    let shade = match &least {
        Some(least) => render::grid::Shade::Metric(least),
        None => render::grid::Shade::Model,
    };
    let c = render::grid::cut_picture(grid, cut, region, &label, shade);
    c.save(output).map_err(|m| Failure::Internal { stage: "render", message: m })
}

/// Pictures of a grid file: its boundary from a view, or a cut through its tetrahedra.
fn render_grid_file(
    input: &Path,
    output: &Path,
    cut: Option<&str>,
    view: &str,
    frame: Frame,
    case: Option<&Path>,
) -> Result<(), Failure> {
    let usage = |m: &str| Failure::Input(InputError::file(input, m.to_string()));
    let field = case.map(field::of_case_file).transpose()?;
    let grid = mesh::format::read(input).map_err(InputError::from)?;
    let title = input.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    if let Some(cut) = cut {
        let cut = render::field::Cut::parse(cut).map_err(|m| usage(&format!("--cut: {m}")))?;
        if grid.cells() == 0 {
            return Err(usage("--cut needs a volume grid; this file holds a surface only"));
        }
        return save_cut(&grid, cut, frame, &title, output, field.as_ref());
    }
    let view = render::grid::View::parse(view).map_err(|m| usage(&format!("--view: {m}")))?;
    let label = format!("{title}: {} triangles", grid.surface.triangles.len());
    let c = render::grid::picture(&grid.surface, view, |_| true, &label);
    c.save(output).map_err(|m| Failure::Internal { stage: "render", message: m })
}

fn render(input: &Path, output: &Path, o: RenderOptions) -> Result<(), Failure> {
    let RenderOptions { cut, field_name, line, view, frame, case } = o;
    let view = view.as_str();
    if !(frame.zoom.is_finite() && frame.zoom >= 1.0) {
        return Err(InputError::file(input, "--zoom must be a number ≥ 1").into());
    }
    if !input.is_file() {
        return Err(InputError::file(input, "the input file does not exist").into());
    }
    if input.extension().is_none_or(|e| e != "toml") {
        return render_grid_file(input, output, cut.as_deref(), view, frame, case.as_deref());
    }
    if case.is_some() {
        return Err(InputError::file(input, "--case goes with a grid file; a case file is its own case").into());
    }
    let case = Case::load(input)?;
    let model = model::build(&case)?;
    let usage = |m: &str| Failure::Input(InputError::file(input, m.to_string()));
    let title = input.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    if let Some(l) = line {
        let (a, b) = l
            .split_once(':')
            .and_then(|(a, b)| Some((parse_point(a)?, parse_point(b)?)))
            .ok_or_else(|| usage("--line takes two points `x0,y0,z0:x1,y1,z1`"))?;
        if !((b - a).norm() > 0.0) {
            return Err(usage("--line needs two different points"));
        }
        let field = field::build(&case, &model, None)?;
        let c = render::field::line_plot(&field, a, b, &title);
        return c.save(output).map_err(|m| Failure::Internal { stage: "render", message: m });
    }
    if field_name.is_none() {
        if let Some(cut) = cut {
            // A cut through the case's volume grid.
            let cut = render::field::Cut::parse(&cut).map_err(|m| usage(&format!("--cut: {m}")))?;
            let field = field::build(&case, &model, None)?;
            let (grid, _) = surface::mesh_model(&model, &field)
                .map_err(|e| Failure::Internal { stage: "surface grid", message: e.to_string() })?;
            let (vgrid, _) = volume::mesh_volume(&grid, &field, &|_, _| {})
                .map_err(|e| Failure::Internal { stage: "volume grid", message: e.to_string() })?;
            return save_cut(&vgrid, cut, frame, &title, output, Some(&field));
        }
        let view = render::grid::View::parse(view).map_err(|m| usage(&format!("--view: {m}")))?;
        let field = field::build(&case, &model, None)?;
        let (grid, _) = surface::mesh_model(&model, &field)
            .map_err(|e| Failure::Internal { stage: "surface grid", message: e.to_string() })?;
        // Leave out faces as large as the model (a far field, a symmetry plane) when there are others.
        let size = model.bbox().diagonal();
        let big: Vec<bool> = model.faces.iter().map(|f| f.surface.bbox().diagonal() > 0.5 * size).collect();
        let all_big = big.iter().all(|b| *b);
        let label = format!("{title}: {} triangles", grid.triangles.len());
        let c = render::grid::picture(&grid, view, |t| all_big || !big[grid.faces[t] as usize], &label);
        return c.save(output).map_err(|m| Failure::Internal { stage: "render", message: m });
    }
    let cut = render::field::Cut::parse(cut.as_deref().unwrap_or("z=0")).map_err(|m| usage(&format!("--cut: {m}")))?;
    let field = field::build(&case, &model, None)?;
    let mut region = model.bbox();
    if region.is_empty() {
        region = field.extent();
    }
    let region = region.inflated(0.02 * region.diagonal());
    let c = render::field::cut_picture(&field, cut, region, &title);
    c.save(output).map_err(|m| Failure::Internal { stage: "render", message: m })
}

fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Inspect { input } => inspect(&input),
        Command::Mesh { case, output, surface_only, threads, max_triangles, max_tetrahedra } => {
            if let Some(n) = threads {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n as usize)
                    .build_global()
                    .map_err(|e| Failure::Internal { stage: "threads", message: e.to_string() })?;
            }
            mesh(&case, output, surface_only, Limits { triangles: max_triangles, tetrahedra: max_tetrahedra })
        }
        Command::Size { case, points, bbox } => {
            let case = Case::load(&case)?;
            let model = model::build(&case)?;
            if !points.is_file() {
                return Err(InputError::file(&points, "the points file does not exist").into());
            }
            let mode = bbox.map(|b| b.parse().expect("clap checked the name"));
            let field = field::build(&case, &model, mode)?;
            for w in field.warnings() {
                eprintln!("warning: {w}");
            }
            points::size(&points, &field)?;
            Ok(())
        }
        Command::Estimate { case } => estimate(&case),
        Command::Check { mesh, case } => check::run(&mesh, case.as_deref()),
        Command::Render { input, output, cut, field, line, view, zoom, center, case } => {
            let center = match center.as_deref().map(|c| parse_point(c).ok_or(c)) {
                Some(Err(c)) => {
                    let e = InputError::file(&input, format!("--center takes a point `x,y,z`, not `{c}`"));
                    return Err(e.into());
                }
                Some(Ok(p)) => Some(p),
                None => None,
            };
            let o = RenderOptions { cut, field_name: field, line, view, frame: Frame { zoom, center }, case };
            render(&input, &output, o)
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("{f}");
            ExitCode::from(f.exit_code() as u8)
        }
    }
}
