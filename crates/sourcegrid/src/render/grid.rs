//! Pictures of a surface grid: triangles drawn back to front (painter's order) with flat
//! Lambert shading and their edges, seen from a chosen direction, far-field faces left out when
//! they would hide the body.

use geometry::{Point3, Vector3};
use mesh::SurfaceMesh;
use tiny_skia::{FillRule, Paint, PathBuilder, Stroke, Transform};

use super::canvas::{colormap, Canvas, BLACK};

/// A view: the direction the camera looks along, and the up direction on the picture.
#[derive(Clone, Copy, Debug)]
pub struct View {
    pub look: Vector3,
    pub up: Vector3,
}

impl View {
    /// `iso` (default), `x`, `y`, `z`, `-x`, `-y`, `-z` (looking along that axis).
    pub fn parse(s: &str) -> Result<View, String> {
        let v = |x: f64, y: f64, z: f64| Vector3::new(x, y, z);
        Ok(match s {
            "iso" => View { look: v(-1.0, -1.4, -0.9).normalize(), up: v(0.0, 0.0, 1.0) },
            "x" => View { look: v(1.0, 0.0, 0.0), up: v(0.0, 0.0, 1.0) },
            "-x" => View { look: v(-1.0, 0.0, 0.0), up: v(0.0, 0.0, 1.0) },
            "y" => View { look: v(0.0, 1.0, 0.0), up: v(0.0, 0.0, 1.0) },
            "-y" => View { look: v(0.0, -1.0, 0.0), up: v(0.0, 0.0, 1.0) },
            "z" => View { look: v(0.0, 0.0, 1.0), up: v(0.0, 1.0, 0.0) },
            "-z" => View { look: v(0.0, 0.0, -1.0), up: v(0.0, 1.0, 0.0) },
            other => return Err(format!("`{other}` is not a view; accepted: iso, x, -x, y, -y, z, -z")),
        })
    }
}

/// Draw the triangles of `mesh` for which `keep(triangle)` holds.
pub fn picture(mesh: &SurfaceMesh, view: View, keep: impl Fn(usize) -> bool, title: &str) -> Canvas {
    const SIZE: u32 = 1000;
    let right = view.look.cross(&view.up).normalize();
    let up = right.cross(&view.look).normalize();
    let tris: Vec<usize> = (0..mesh.triangles.len()).filter(|&t| keep(t)).collect();
    let mut lo = (f64::INFINITY, f64::INFINITY);
    let mut hi = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for &t in &tris {
        for &v in &mesh.triangles[t] {
            let p = mesh.points[v as usize].coords;
            let (x, y) = (p.dot(&right), p.dot(&up));
            lo = (lo.0.min(x), lo.1.min(y));
            hi = (hi.0.max(x), hi.1.max(y));
        }
    }
    let span = (hi.0 - lo.0).max(hi.1 - lo.1).max(1e-300);
    let margin = 40.0;
    let scale = (SIZE as f64 - 2.0 * margin) / span;
    let cx = 0.5 * (lo.0 + hi.0);
    let cy = 0.5 * (lo.1 + hi.1);
    let to_px = |p: &Point3| -> (f32, f32) {
        let (x, y) = (p.coords.dot(&right), p.coords.dot(&up));
        ((SIZE as f64 / 2.0 + (x - cx) * scale) as f32, (SIZE as f64 / 2.0 - (y - cy) * scale) as f32)
    };
    // Back to front.
    let mut order: Vec<(f64, usize)> = tris
        .iter()
        .map(|&t| {
            let c = mesh.triangles[t].iter().map(|&v| mesh.points[v as usize].coords).sum::<Vector3>() / 3.0;
            (-c.dot(&view.look), t)
        })
        .collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut c = Canvas::new(SIZE, SIZE);
    let light = (-view.look + up * 0.5 + right * 0.3).normalize();
    let stroke = Stroke { width: (0.6f32).max((scale * span / SIZE as f64 * 0.0) as f32), ..Stroke::default() };
    for &(_, t) in &order {
        let [a, b, d] = mesh.triangles[t].map(|v| mesh.points[v as usize]);
        let n = (b - a).cross(&(d - a));
        let n = if n.norm() > 0.0 { n.normalize() } else { n };
        let shade = 0.35 + 0.6 * n.dot(&light).abs();
        let base = (150.0 * shade, 180.0 * shade, 215.0 * shade);
        let mut pb = PathBuilder::new();
        let (pa, pb2, pd) = (to_px(&a), to_px(&b), to_px(&d));
        pb.move_to(pa.0, pa.1);
        pb.line_to(pb2.0, pb2.1);
        pb.line_to(pd.0, pd.1);
        pb.close();
        if let Some(path) = pb.finish() {
            let mut fill = Paint::default();
            fill.set_color_rgba8(base.0 as u8, base.1 as u8, base.2 as u8, 255);
            fill.anti_alias = true;
            c.pixmap.fill_path(&path, &fill, FillRule::Winding, Transform::identity(), None);
            let mut edge = Paint::default();
            edge.set_color_rgba8(25, 35, 60, 255);
            edge.anti_alias = true;
            c.pixmap.stroke_path(&path, &edge, &stroke, Transform::identity(), None);
        }
    }
    c.text(20.0, 14.0, title, 2.0, BLACK);
    c
}

/// Edges of each cell kind, by local node: tetrahedron, prism `[a, b, c, a′, b′, c′]`, pyramid
/// (base `abcd`, apex `e`).
const TET_EDGES: [(usize, usize); 6] = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];
const PRISM_EDGES: [(usize, usize); 9] = [(0, 1), (1, 2), (2, 0), (3, 4), (4, 5), (5, 3), (0, 3), (1, 4), (2, 5)];
const PYRAMID_EDGES: [(usize, usize); 8] = [(0, 1), (1, 2), (2, 3), (3, 0), (0, 4), (1, 4), (2, 4), (3, 4)];

/// Colour of the layer cells (prisms and pyramids) in a cut.
const LAYER: super::canvas::Rgb = super::canvas::Rgb(150, 200, 235);

/// How the tetrahedra of a cut are coloured: by their least dihedral angle (0°–70.5°, dark to
/// yellow) in model space, or in the sizing field's metric (where the cells of a stretched
/// field are regular when they are what it asks for).
pub enum Shade<'a> {
    /// The angles of the tetrahedra as they are.
    Model,
    /// Each tetrahedron's least dihedral angle in the metric, in degrees (one per tetrahedron).
    Metric(&'a [f64]),
}

/// A planar cut through a volume grid: each cell the plane crosses drawn as its section (a
/// convex polygon), tetrahedra coloured by their least dihedral angle as `shade` says,
/// prisms and pyramids of viscous layers light blue, framed on `region` (in the plane's two
/// axes).
pub fn cut_picture(
    grid: &mesh::VolumeMesh,
    cut: super::field::Cut,
    region: geometry::Aabb,
    title: &str,
    shade: Shade,
) -> Canvas {
    const SIZE: u32 = 1000;
    let (i, j) = cut.axes();
    let k = cut.axis;
    let span = (region.max[i] - region.min[i]).max(region.max[j] - region.min[j]).max(1e-300);
    let margin = 40.0;
    let scale = (SIZE as f64 - 2.0 * margin) / span;
    let (cx, cy) = (0.5 * (region.min[i] + region.max[i]), 0.5 * (region.min[j] + region.max[j]));
    let to_px = |x: f64, y: f64| -> (f32, f32) {
        ((SIZE as f64 / 2.0 + (x - cx) * scale) as f32, (SIZE as f64 / 2.0 - (y - cy) * scale) as f32)
    };
    // Whether a cell's box (in the plane's axes) meets the picture: a square of SIZE / scale.
    let half = 0.5 * SIZE as f64 / scale;
    let seen = |p: &[mesh::Point3]| {
        [(i, cx), (j, cy)].iter().all(|&(a, centre)| {
            let lo = p.iter().map(|q| q[a]).fold(f64::INFINITY, f64::min);
            let hi = p.iter().map(|q| q[a]).fold(f64::NEG_INFINITY, f64::max);
            lo <= centre + half && hi >= centre - half
        })
    };
    let pts = &grid.surface.points;
    let mut c = Canvas::new(SIZE, SIZE);
    let stroke = Stroke { width: 0.6, ..Stroke::default() };
    let mut draw = |nodes: &[u32], edges: &[(usize, usize)], colour: super::canvas::Rgb| {
        let p: Vec<mesh::Point3> = nodes.iter().map(|&v| pts[v as usize]).collect();
        let s: Vec<f64> = p.iter().map(|q| q[k] - cut.value).collect();
        if s.iter().all(|&x| x > 0.0) || s.iter().all(|&x| x < 0.0) || !seen(&p) {
            return;
        }
        // Where the plane crosses the cell's edges: the section's corners.
        let mut sec: Vec<(f64, f64)> = Vec::with_capacity(5);
        for &(a, b) in edges {
            if (s[a] > 0.0) != (s[b] > 0.0) {
                let w = s[a] / (s[a] - s[b]);
                let q = p[a] + (p[b] - p[a]) * w;
                sec.push((q[i], q[j]));
            }
        }
        if sec.len() < 3 {
            return;
        }
        let (mx, my) = sec.iter().fold((0.0, 0.0), |(x, y), q| (x + q.0, y + q.1));
        let (mx, my) = (mx / sec.len() as f64, my / sec.len() as f64);
        sec.sort_by(|a, b| (a.1 - my).atan2(a.0 - mx).total_cmp(&(b.1 - my).atan2(b.0 - mx)));
        let mut pb = PathBuilder::new();
        let first = to_px(sec[0].0, sec[0].1);
        pb.move_to(first.0, first.1);
        for q in &sec[1..] {
            let (x, y) = to_px(q.0, q.1);
            pb.line_to(x, y);
        }
        pb.close();
        if let Some(path) = pb.finish() {
            let mut fill = Paint::default();
            fill.set_color_rgba8(colour.0, colour.1, colour.2, 255);
            c.pixmap.fill_path(&path, &fill, FillRule::Winding, Transform::identity(), None);
            let mut edge = Paint::default();
            edge.set_color_rgba8(25, 35, 60, 255);
            edge.anti_alias = true;
            c.pixmap.stroke_path(&path, &edge, &stroke, Transform::identity(), None);
        }
    };
    for (t, tet) in grid.tets.iter().enumerate() {
        let least = match shade {
            Shade::Metric(least) => least[t],
            Shade::Model => {
                let d = mesh::quality::dihedral_angles(&tet.map(|v| pts[v as usize]));
                d.iter().copied().fold(f64::INFINITY, f64::min)
            }
        };
        draw(tet, &TET_EDGES, colormap((least / 70.53).clamp(0.0, 1.0)));
    }
    for prism in &grid.prisms {
        draw(prism, &PRISM_EDGES, LAYER);
    }
    for pyramid in &grid.pyramids {
        draw(pyramid, &PYRAMID_EDGES, LAYER);
    }
    c.rect(0.0, 0.0, SIZE as f32, 40.0, super::canvas::WHITE);
    c.rect(0.0, SIZE as f32 - 36.0, SIZE as f32, 36.0, super::canvas::WHITE);
    c.text(20.0, 14.0, title, 2.0, BLACK);
    let angle = match shade {
        Shade::Model => "least dihedral angle",
        Shade::Metric(_) => "least dihedral angle in the metric",
    };
    let legend = if grid.is_mixed() {
        format!("tetrahedra: {angle}, dark 0 deg .. yellow 70.5 deg; light blue: layer prisms, pyramids")
    } else {
        format!("colour: {angle}, dark 0 deg .. yellow 70.5 deg (regular)")
    };
    // As large as fits the width (the layered legend is long).
    let scale = (1.5f32).min((SIZE as f32 - 40.0) / Canvas::text_width(&legend, 1.0));
    c.text(20.0, SIZE as f32 - 26.0, &legend, scale, BLACK);
    c
}
