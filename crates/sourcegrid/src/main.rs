//! `sourcegrid`: source-controlled unstructured grids for aerodynamic CFD (Pirzadeh 2010).
//!
//! The binary parses the command line, calls the library (`mesh` is
//! [`sourcegrid::pipeline::mesh`]) and maps a failure to its exit status: 2 for bad input, 1
//! for sourcegrid's own.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use sourcegrid::case::Case;
use sourcegrid::error::{Failure, InputError};
use sourcegrid::pipeline::{self, Limits, MeshOptions, DEFAULT_MAX_TETRAHEDRA, DEFAULT_MAX_TRIANGLES};
use sourcegrid::{check, field, inspect, model, points, print_out, render};

#[derive(Parser)]
#[command(
    name = "sourcegrid",
    version,
    about = "Source-controlled unstructured grids for aerodynamic CFD (the method of Pirzadeh 2010, NASA VGRID)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// What to print as it works: error, warn, info (default) or debug (`RUST_LOG` otherwise).
    #[arg(long, global = true, value_parser = sourcegrid::log::LEVELS)]
    log_level: Option<String>,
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
    /// A case's model, sources and spacing (and a grid) as one self-contained 3D HTML page.
    View {
        /// The case file.
        case: PathBuf,
        /// A grid of the case (any format `check` reads), drawn with the model.
        #[arg(short, long)]
        grid: Option<PathBuf>,
        /// The HTML page to write.
        #[arg(short, long)]
        output: PathBuf,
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

/// `estimate`: the surface grid (made, since the domain is what it bounds), then the metric
/// volume of the domain and the counts it predicts, as JSON.
fn estimate(case_path: &Path) -> Result<(), Failure> {
    let t0 = std::time::Instant::now();
    let case = Case::load(case_path)?;
    let model = model::build(&case)?;
    let field = field::build(&case, &model, None)?;
    let (grid, _) =
        surface::mesh(&model, &field, &surface::SurfaceOptions::default(), &|_, _| {}).map_err(|e| match e {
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
            "stretched sources: fitted on the adapted grids of stretched examples, within 10 % on them and on five others (docs/estimate.md)"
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
            let (grid, _) = surface::mesh(&model, &field, &surface::SurfaceOptions::default(), &|_, _| {})
                .map_err(|e| Failure::Internal { stage: "surface grid", message: e.to_string() })?;
            let (vgrid, _) = volume::mesh(&grid, &field, &volume::VolumeOptions::default(), &|_, _| {})
                .map_err(|e| Failure::Internal { stage: "volume grid", message: e.to_string() })?;
            return save_cut(&vgrid, cut, frame, &title, output, Some(&field));
        }
        let view = render::grid::View::parse(view).map_err(|m| usage(&format!("--view: {m}")))?;
        let field = field::build(&case, &model, None)?;
        let (grid, _) = surface::mesh(&model, &field, &surface::SurfaceOptions::default(), &|_, _| {})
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
            let limits = Limits { triangles: max_triangles, tetrahedra: max_tetrahedra };
            pipeline::mesh(&case, &MeshOptions { output, surface_only, limits, write_files: true }).map(|_| ())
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
                tracing::warn!("{w}");
            }
            points::size(&points, &field)?;
            Ok(())
        }
        Command::Estimate { case } => estimate(&case),
        Command::View { case, grid, output } => sourcegrid::view::run(&case, grid.as_deref(), &output),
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
    sourcegrid::log::init(cli.log_level.as_deref());
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("{f}");
            ExitCode::from(f.exit_code() as u8)
        }
    }
}
