//! `sourcegrid view`: a case's model, sources and sizing field — and a grid of it, when given — as
//! one self-contained HTML page drawn with WebGL 2 ([`page`]).
//!
//! The page holds its data and its code inline and fetches nothing. What it shows is computed
//! here, in Rust, when the page is written: the model's faces as a triangulation with its tags
//! (the case's own surface grid, or the given grid's boundary), each `[[source]]` table as
//! [`shapes`], the spacing on [`cut`] planes sampled by the field itself, and the grid's boundary
//! edges and the cells that cross the cut planes. The page only draws and reads back.

pub mod blob;
pub mod cut;
pub mod shapes;

use std::path::Path;

use geometry::{Aabb, Model};
use mesh::{SurfaceMesh, VolumeMesh};
use serde::Serialize;
use sizing::SizingField;

use crate::case::{Case, Seg};
use crate::error::{Failure, InputError};
use blob::Blob;

/// How much the page holds.
#[derive(Clone, Copy, Debug)]
pub struct ViewOptions {
    /// Cut planes per axis (odd, so that one is at the middle of the region: often a plane
    /// the sources are placed on).
    pub positions: usize,
    /// Pixels along the longer side of a cut's raster.
    pub resolution: usize,
    /// The most grid cells the page holds for its cuts (the cells crossing a cut plane; past
    /// it the page shows the grid's boundary only, and says so).
    pub max_cells: usize,
}

impl Default for ViewOptions {
    fn default() -> Self {
        ViewOptions { positions: 33, resolution: 256, max_cells: 2_000_000 }
    }
}

/// The tags' colours (pastel, so that the sources' saturated colours stand out over them), in
/// the order of the tags; the page and its tests share them.
pub const PALETTE: [[u8; 3]; 10] = [
    [161, 201, 244],
    [255, 180, 130],
    [141, 229, 161],
    [255, 159, 155],
    [208, 187, 255],
    [222, 187, 155],
    [250, 176, 228],
    [207, 207, 207],
    [255, 254, 163],
    [185, 242, 240],
];

/// A boundary tag as the page lists it.
#[derive(Clone, Debug, Serialize)]
pub struct TagView {
    pub name: String,
    pub bc: i32,
    pub color: [u8; 3],
    pub triangles: usize,
    /// Shown when the page opens: all but the tags as large as the model (a far field, a
    /// symmetry plane), which would hide the rest, unless every tag is.
    pub shown: bool,
}

/// The tags of `surface`, with their colours and triangle counts; those whose triangles span
/// more than half of `size` (the model's diagonal) start hidden when others do not.
fn tags(surface: &SurfaceMesh, size: f64) -> Vec<TagView> {
    let mut boxes = vec![Aabb::empty(); surface.tags.len()];
    let mut counts = vec![0; surface.tags.len()];
    for (t, &tag) in surface.triangles.iter().zip(&surface.tag_of) {
        counts[tag as usize] += 1;
        for &v in t {
            boxes[tag as usize].grow(&surface.points[v as usize]);
        }
    }
    let big: Vec<bool> = boxes.iter().map(|b| !b.is_empty() && b.diagonal() > 0.5 * size).collect();
    let all_big = big.iter().zip(&counts).all(|(b, &n)| *b || n == 0);
    surface
        .tags
        .iter()
        .enumerate()
        .map(|(k, t)| TagView {
            name: t.name.clone(),
            bc: t.bc,
            color: PALETTE[k % PALETTE.len()],
            triangles: counts[k],
            shown: all_big || !big[k],
        })
        .collect()
}

/// A `[[source]]` table as the page shows it.
#[derive(Clone, Debug, Serialize)]
pub struct SourceView {
    /// `kind = "…"`.
    pub kind: &'static str,
    /// `name`, when given.
    pub name: Option<String>,
    /// The line of its `[[source]]` header in the case file (1-based).
    pub line: usize,
    /// The table's text, as written.
    pub text: String,
    /// Least Δs₀ and largest strength over the table's sources.
    pub spacing: f64,
    pub strength: f64,
    /// The stretch ratio, when stretched.
    pub ratio: Option<f64>,
    /// What is drawn.
    pub drawing: shapes::Drawing,
}

/// The model's faces, triangulated: the given grid's boundary (its positions are then all the
/// grid's nodes), or the case's own surface grid.
#[derive(Clone, Debug, Serialize)]
pub struct Faces {
    pub positions: Blob,
    pub triangles: Blob,
    /// The tag of each triangle.
    pub tags: Blob,
    pub count: usize,
}

/// A grid's cells as the page cuts them (their nodes are the faces' positions: the grid's
/// boundary is the faces drawn).
#[derive(Clone, Debug, Serialize)]
pub struct GridView {
    /// The file's name.
    pub name: String,
    /// The cells crossing a cut plane, by type.
    pub tets: Blob,
    pub prisms: Blob,
    pub pyramids: Blob,
    /// Cells in the grid, and cells held (0 when past [`ViewOptions::max_cells`]).
    pub cells: usize,
    pub cells_held: usize,
}

/// Everything the page shows.
#[derive(Clone, Debug, Serialize)]
pub struct Scene {
    /// The case file's name.
    pub title: String,
    /// The domain's extent, (min, max).
    pub bounds: [[f64; 3]; 2],
    /// What the page frames: the tags shown and the sources' regions and cores.
    pub focus: [[f64; 3]; 2],
    pub model_faces: usize,
    pub tags: Vec<TagView>,
    pub faces: Faces,
    pub sources: Vec<SourceView>,
    pub cuts: cut::Cuts,
    pub grid: Option<GridView>,
}

/// The header line (1-based) and the text of `[[source]]` table `i`: from its header to the
/// line before the next table header, trailing blank and comment lines left out.
fn table_block(case: &Case, i: usize) -> (usize, String) {
    use Seg::{Index as I, Key as K};
    let lines: Vec<&str> = case.text.lines().collect();
    let kind_line = case.line_of(&[K("source"), I(i), K("kind")]).unwrap_or(0);
    let is_header = |l: &str| l.trim_start().starts_with('[');
    let start = (0..=kind_line.min(lines.len().saturating_sub(1)))
        .rev()
        .find(|&k| is_header(lines[k]))
        .filter(|&k| lines[k].trim_start().starts_with("[[source]]"))
        .unwrap_or(kind_line);
    let mut end = (start + 1..lines.len()).find(|&k| is_header(lines[k])).unwrap_or(lines.len());
    while end > start + 1 && (lines[end - 1].trim().is_empty() || lines[end - 1].trim_start().starts_with('#')) {
        end -= 1;
    }
    (start + 1, lines[start.min(lines.len())..end.max(start).min(lines.len())].join("\n"))
}

/// How far the cuts reach past what the page frames, in units of its diagonal (on each side,
/// within the domain): the sources' surroundings, at a resolution a far field would dilute.
pub const FOCUS_MARGIN: f64 = 0.5;

/// The box of the triangles of the tags shown and of the sources' drawings but their reaches.
fn focus(surface: &SurfaceMesh, tags: &[TagView], sources: &[SourceView]) -> Option<Aabb> {
    let mut b = Aabb::empty();
    for (t, &tag) in surface.triangles.iter().zip(&surface.tag_of) {
        if tags[tag as usize].shown {
            t.iter().for_each(|&v| b.grow(&surface.points[v as usize]));
        }
    }
    for m in sources.iter().flat_map(|s| &s.drawing.meshes).filter(|m| m.role != Some(shapes::Role::Reach)) {
        for p in m.positions.chunks_exact(3) {
            b.grow(&geometry::Point3::new(p[0] as f64, p[1] as f64, p[2] as f64));
        }
    }
    (!b.is_empty()).then_some(b)
}

/// `b` within `within`.
fn clip(b: &Aabb, within: &Aabb) -> Aabb {
    let mut out = *b;
    for k in 0..3 {
        out.min[k] = b.min[k].max(within.min[k]);
        out.max[k] = b.max[k].min(within.max[k]);
    }
    if out.is_empty() {
        *within
    } else {
        out
    }
}

/// The `[[source]]` tables, each drawn from the field's sources it made (`table_of[k]`: the
/// table of the field's source k).
fn sources(case: &Case, field: &SizingField, table_of: &[usize], cap: f64) -> Vec<SourceView> {
    let growth = field.growth();
    let max = field.bounds().max;
    (0..case.file.sources.len())
        .map(|i| {
            let (line, text) = table_block(case, i);
            let spec = &case.file.sources[i];
            let own: Vec<&sizing::Source> =
                table_of.iter().zip(field.sources()).filter(|(t, _)| **t == i).map(|(_, s)| s).collect();
            let mut drawing = shapes::Drawing::default();
            for s in &own {
                drawing.extend(shapes::draw(s, growth, max, cap));
            }
            SourceView {
                kind: spec.kind().name,
                name: spec.common().name.clone(),
                line,
                text,
                spacing: own.iter().map(|s| s.min_spacing()).fold(f64::INFINITY, f64::min),
                strength: own.iter().map(|s| s.max_strength()).fold(0.0, f64::max),
                ratio: own.iter().find_map(|s| s.stretch().map(|st| st.ratio)),
                drawing,
            }
        })
        .collect()
}

fn faces(surface: &SurfaceMesh) -> Faces {
    let positions: Vec<f32> = surface.points.iter().flat_map(|p| [p.x as f32, p.y as f32, p.z as f32]).collect();
    let triangles: Vec<u32> = surface.triangles.iter().flatten().copied().collect();
    let tags: Vec<u16> = surface.tag_of.iter().map(|&t| t as u16).collect();
    Faces {
        positions: blob::f32s(&positions),
        triangles: blob::u32s(&triangles),
        tags: blob::u16s(&tags),
        count: surface.triangles.len(),
    }
}

/// Whether a cell spanning `[lo, hi]` along `axis` crosses one of the stack's planes.
fn crosses(values: &[f64], lo: f64, hi: f64) -> bool {
    let k = values.partition_point(|&v| v < lo);
    k < values.len() && values[k] <= hi
}

/// The cells of `grid` that cross a plane of `cuts` (none past `max_cells`), flattened.
fn cut_cells<const N: usize>(grid: &VolumeMesh, cells: &[[u32; N]], cuts: &cut::Cuts) -> Vec<u32> {
    let p = &grid.surface.points;
    cells
        .iter()
        .filter(|c| {
            cuts.stacks.iter().any(|s| {
                let x = c.iter().map(|&v| p[v as usize][s.axis]);
                let (lo, hi) = x.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
                crosses(&s.values, lo, hi)
            })
        })
        .flatten()
        .copied()
        .collect()
}

fn grid_view(name: String, grid: &VolumeMesh, cuts: &cut::Cuts, max_cells: usize) -> GridView {
    let mut tets = cut_cells(grid, &grid.tets, cuts);
    let mut prisms = cut_cells(grid, &grid.prisms, cuts);
    let mut pyramids = cut_cells(grid, &grid.pyramids, cuts);
    let mut held = tets.len() / 4 + prisms.len() / 6 + pyramids.len() / 5;
    if held > max_cells {
        (tets, prisms, pyramids, held) = (Vec::new(), Vec::new(), Vec::new(), 0);
    }
    GridView {
        name,
        tets: blob::u32s(&tets),
        prisms: blob::u32s(&prisms),
        pyramids: blob::u32s(&pyramids),
        cells: grid.cells(),
        cells_held: held,
    }
}

/// The scene of `case`: its `model`, `field` (whose first sources came from the tables
/// `table_of` names), the model's faces as `surface`, and a `grid` (with its file's name).
pub fn scene(
    case: &Case,
    model: &Model,
    field: &SizingField,
    table_of: &[usize],
    surface: &SurfaceMesh,
    grid: Option<(String, &VolumeMesh)>,
    options: &ViewOptions,
) -> Scene {
    let mut domain = model.bbox();
    if domain.is_empty() {
        domain = Aabb::from_points(&surface.points);
    }
    let domain = domain.inflated(0.02 * domain.diagonal());
    let tags = tags(surface, model.bbox().diagonal());
    let sources = sources(case, field, table_of, 2.0 * domain.diagonal());
    let focus = focus(surface, &tags, &sources).unwrap_or(domain);
    let region = clip(&focus.inflated(FOCUS_MARGIN * focus.diagonal()), &domain);
    let start = std::time::Instant::now();
    let cuts = cut::cuts(field, &region, options.positions, options.resolution);
    tracing::debug!("view: the cuts sampled in {:.2} s", start.elapsed().as_secs_f64());
    Scene {
        title: case.path.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default(),
        bounds: [domain.min.into(), domain.max.into()],
        focus: [focus.min.into(), focus.max.into()],
        model_faces: model.faces.len(),
        tags,
        faces: faces(surface),
        sources,
        grid: grid.map(|(name, g)| grid_view(name, g, &cuts, options.max_cells)),
        cuts,
    }
}

/// The page's template and its code.
const TEMPLATE: &str = include_str!("page.html");
const VIEWER: &str = include_str!("viewer.js");

/// The page of `scene`: the template with its title, the scene as JSON (with `</` written
/// `<\/`, so that no text of the case closes the script element) and the viewer's code inline.
pub fn page(scene: &Scene) -> String {
    let json = serde_json::to_string(scene).expect("the scene serialises").replace("</", "<\\/");
    let title = html_text(&scene.title);
    let mut out = String::with_capacity(json.len() + TEMPLATE.len() + VIEWER.len());
    let mut rest = TEMPLATE;
    while let Some(at) = rest.find("{{") {
        let end = rest[at..].find("}}").map(|e| at + e + 2).expect("the template closes its placeholders");
        out.push_str(&rest[..at]);
        out.push_str(match &rest[at..end] {
            "{{TITLE}}" => &title,
            "{{SCENE}}" => &json,
            "{{VIEWER}}" => VIEWER,
            other => panic!("the template has an unknown placeholder {other}"),
        });
        rest = &rest[end..];
    }
    out.push_str(rest);
    out
}

fn html_text(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// `sourcegrid view CASE [-g GRID] -o PAGE`.
pub fn run(case_path: &Path, grid_path: Option<&Path>, output: &Path) -> Result<(), Failure> {
    let folder = output.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if !folder.is_dir() {
        return Err(InputError::file(output, "the folder of the page to write does not exist").into());
    }
    if let Some(g) = grid_path.filter(|g| !g.is_file()) {
        return Err(InputError::file(g, "the grid file does not exist").into());
    }
    let case = Case::load(case_path)?;
    let model = crate::model::build(&case)?;
    let (field, defaults) = crate::field::build_reporting(&case, &model, None)?;
    let grid = grid_path.map(mesh::format::read).transpose().map_err(InputError::from)?;
    let start = std::time::Instant::now();
    let meshed;
    let surface = match &grid {
        Some(g) => &g.surface,
        None => {
            meshed = crate::pipeline::surface_stage(&case, &model, &field, &surface::SurfaceOptions::default())?.0;
            &meshed
        }
    };
    tracing::debug!("view: the faces triangulated in {:.2} s", start.elapsed().as_secs_f64());
    let name = |p: &Path| p.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let grid = grid.as_ref().map(|g| (name(grid_path.expect("a grid was read")), g));
    let scene = scene(&case, &model, &field, &defaults.table_of, surface, grid, &ViewOptions::default());
    mesh::format::atomic(output, page(&scene).as_bytes())
        .map_err(|e| Failure::Input(InputError::file(output, format!("cannot write the page: {}", e.source))))
}
