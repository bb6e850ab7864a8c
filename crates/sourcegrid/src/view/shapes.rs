//! The sources as shapes a viewer draws: triangle meshes of their regions, outlines and the
//! stretching directions as double-headed arrows.
//!
//! A volume source is drawn as its region at distance 0 (the solid cylinder, cone or sphere, the
//! hollow ones with their inner wall). A point or line source has no extent of its own; it is
//! drawn by two level sets of its own spacing law (eqs. 4–5): the **core**, where its spacing is
//! at most [`CORE_FACTOR`]·Δs₀, and the **reach**, where it is below the field's Δs_max — past
//! the reach the source no longer sizes anything. A line source's level sets are capsules, discs
//! of the radius interpolated along the segment between hemispheres at its ends (the distance
//! of SPEC §2 is to the projection clamped to the ends). A surface source is drawn as the cells
//! of its structured parameter grid that lie inside the face's trims, outlined.

use geometry::{Point3, Vector3};
use sizing::{ConeSource, Growth, Source, SurfaceSource};

/// The core of a point or line source: where its spacing is at most this multiple of Δs₀.
pub const CORE_FACTOR: f64 = 2.0;

/// Segments around a surface of revolution.
const AROUND: usize = 32;
/// Segments along a quarter circle of a profile.
const QUARTER: usize = 6;

/// What a part of a source's drawing stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    /// The source's own region (distance 0): a volume source's solid, a surface source's patch.
    Region,
    /// Where a point or line source's spacing is at most [`CORE_FACTOR`]·Δs₀.
    Core,
    /// Where a point or line source's spacing is below Δs_max.
    Reach,
}

/// A triangle mesh, in single precision (what the page draws).
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct Mesh {
    /// What it stands for.
    pub role: Option<Role>,
    /// Vertex coordinates, x y z per vertex.
    pub positions: Vec<f32>,
    /// Vertex indices, three per triangle.
    pub triangles: Vec<u32>,
}

/// A source's drawing.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct Drawing {
    /// Its surfaces.
    pub meshes: Vec<Mesh>,
    /// Outline segments, two points (six numbers) each.
    pub outline: Vec<f32>,
    /// Stretching arrows, two points each (sign-free: heads at both ends).
    pub arrows: Vec<f32>,
    /// The core's and the reach's radii at each end (point and line sources).
    pub radii: Option<[[f64; 2]; 2]>,
}

impl Drawing {
    /// Add `other`'s parts (a surface table over several faces draws each face).
    pub fn extend(&mut self, other: Drawing) {
        self.meshes.extend(other.meshes);
        self.outline.extend(other.outline);
        self.arrows.extend(other.arrows);
        self.radii = self.radii.or(other.radii);
    }

    /// The bounding box of its meshes, as (min, max).
    pub fn bounds(&self) -> Option<(Point3, Point3)> {
        let pts = self.meshes.iter().flat_map(|m| m.positions.chunks_exact(3));
        let pts: Vec<Point3> = pts.map(|p| Point3::new(p[0] as f64, p[1] as f64, p[2] as f64)).collect();
        (!pts.is_empty()).then(|| {
            let b = geometry::Aabb::from_points(&pts);
            (b.min, b.max)
        })
    }
}

/// The distance at which a source of spacing `ds0` and strength `a` reaches spacing `target`
/// under `growth` (0 when `target` ≤ Δs₀; at most `cap`). The law is increasing in r, so
/// bisection finds it to 10⁻⁹ of the bracket.
pub fn level_radius(growth: &Growth, ds0: f64, a: f64, target: f64, cap: f64) -> f64 {
    if target <= ds0 {
        return 0.0;
    }
    if growth.spacing(ds0, a, cap) <= target {
        return cap;
    }
    let (mut lo, mut hi) = (0.0, cap);
    while hi - lo > 1e-9 * cap {
        let mid = 0.5 * (lo + hi);
        if growth.spacing(ds0, a, mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The drawing of `source`: `growth` and `max_spacing` are the field's, `cap` the largest
/// radius drawn (the reach of a source past the whole domain is drawn at the domain's size).
pub fn draw(source: &Source, growth: &Growth, max_spacing: f64, cap: f64) -> Drawing {
    let mut d = match source {
        Source::Point(p) => {
            let r = |target: f64| level_radius(growth, p.spacing, p.strength, target, cap);
            let (core, reach) = (r(CORE_FACTOR * p.spacing), r(max_spacing));
            let mut d = Drawing { radii: Some([[core, core], [reach, reach]]), ..Drawing::default() };
            for (role, radius) in [(Role::Core, core), (Role::Reach, reach)] {
                d.meshes.push(with_role(role, revolve(&p.center, &Vector3::z(), &sphere_profile(radius))));
            }
            d
        }
        Source::Line(l) => {
            let r = |end: usize, target: f64| level_radius(growth, l.spacing[end], l.strength[end], target, cap);
            let core = [r(0, CORE_FACTOR * l.spacing[0]), r(1, CORE_FACTOR * l.spacing[1])];
            let reach = [r(0, max_spacing), r(1, max_spacing)];
            let axis = l.b - l.a;
            let mut d = Drawing { radii: Some([core, reach]), ..Drawing::default() };
            for (role, radii) in [(Role::Core, core), (Role::Reach, reach)] {
                d.meshes.push(with_role(role, revolve(&l.a, &axis, &capsule_profile(axis.norm(), radii))));
            }
            push_segment(&mut d.outline, &l.a, &l.b);
            d
        }
        Source::Sphere(s) => {
            let mut d = Drawing::default();
            d.meshes.push(with_role(Role::Region, revolve(&s.center, &Vector3::z(), &sphere_profile(s.radius))));
            if s.inner_radius > 0.0 {
                let inner = sphere_profile(s.inner_radius);
                d.meshes.push(with_role(Role::Region, revolve(&s.center, &Vector3::z(), &inner)));
            }
            d
        }
        Source::Cone(c) => cone(c),
        Source::Surface(s) => patch(s),
    };
    d.arrows = arrows(source, growth, &d);
    d
}

fn with_role(role: Role, mut m: Mesh) -> Mesh {
    m.role = Some(role);
    m
}

fn push_point(out: &mut Vec<f32>, p: &Point3) {
    out.extend([p.x as f32, p.y as f32, p.z as f32]);
}

fn push_segment(out: &mut Vec<f32>, a: &Point3, b: &Point3) {
    push_point(out, a);
    push_point(out, b);
}

/// A profile of a surface of revolution: (axial coordinate, radius) pairs from one end of the
/// axis to the other, radius 0 at a closed end.
type Profile = Vec<(f64, f64)>;

/// A sphere of `radius` centred at axial coordinate 0: a half circle from −r to r.
fn sphere_profile(radius: f64) -> Profile {
    (0..=2 * QUARTER)
        .map(|k| {
            let t = std::f64::consts::PI * (1.0 - k as f64 / (2 * QUARTER) as f64);
            (radius * t.cos(), radius * t.sin())
        })
        .collect()
}

/// A capsule along an axis of `length`: a hemisphere of `radii[0]` behind 0, the radius linear
/// to `radii[1]` at `length`, a hemisphere beyond.
fn capsule_profile(length: f64, radii: [f64; 2]) -> Profile {
    use std::f64::consts::{FRAC_PI_2, PI};
    let angle = |k: usize| FRAC_PI_2 * k as f64 / QUARTER as f64;
    let back = (0..=QUARTER).map(|k| (PI - angle(k), 0.0, radii[0]));
    let front = (0..=QUARTER).map(|k| (FRAC_PI_2 - angle(k), length, radii[1]));
    back.chain(front).map(|(t, centre, r)| (centre + r * t.cos(), r * t.sin())).collect()
}

/// Revolve `profile` about the axis through `origin` along `axis` (its axial coordinates in
/// units of length along the unit axis).
fn revolve(origin: &Point3, axis: &Vector3, profile: &Profile) -> Mesh {
    let z = if axis.norm() > 0.0 { axis.normalize() } else { Vector3::z() };
    let helper = if z.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    let x = z.cross(&helper).normalize();
    let y = z.cross(&x);
    let mut m = Mesh::default();
    for &(s, r) in profile {
        for k in 0..AROUND {
            let phi = std::f64::consts::TAU * k as f64 / AROUND as f64;
            push_point(&mut m.positions, &(origin + z * s + (x * phi.cos() + y * phi.sin()) * r));
        }
    }
    let n = AROUND as u32;
    for i in 0..profile.len().saturating_sub(1) as u32 {
        for k in 0..n {
            let (a, b) = (i * n + k, i * n + (k + 1) % n);
            m.triangles.extend([a, b, b + n, a, b + n, a + n]);
        }
    }
    m
}

/// A cylinder or cone source: its outer wall with the end discs, its inner wall when hollow,
/// the end circles and four generators as the outline.
fn cone(c: &ConeSource) -> Drawing {
    let axis = c.end2 - c.end1;
    let l = axis.norm();
    let [r1, r2] = c.radius;
    let [i1, i2] = c.inner_radius;
    let hollow = i1 > 0.0 || i2 > 0.0;
    let outer: Profile = if hollow {
        vec![(0.0, i1), (0.0, r1), (l, r2), (l, i2)]
    } else {
        vec![(0.0, 0.0), (0.0, r1), (l, r2), (l, 0.0)]
    };
    let mut d = Drawing::default();
    d.meshes.push(with_role(Role::Region, revolve(&c.end1, &axis, &outer)));
    if hollow {
        d.meshes.push(with_role(Role::Region, revolve(&c.end1, &axis, &vec![(l, i2), (0.0, i1)])));
    }
    let m = revolve(&c.end1, &axis, &vec![(0.0, r1), (l, r2), (0.0, i1), (l, i2)]);
    let at = |ring: usize, k: usize| {
        let p = &m.positions[3 * (ring * AROUND + k % AROUND)..][..3];
        Point3::new(p[0] as f64, p[1] as f64, p[2] as f64)
    };
    let rings = if hollow { 4 } else { 2 };
    for ring in 0..rings {
        for k in 0..AROUND {
            push_segment(&mut d.outline, &at(ring, k), &at(ring, k + 1));
        }
    }
    for k in (0..AROUND).step_by(AROUND / 4) {
        push_segment(&mut d.outline, &at(0, k), &at(1, k));
    }
    d
}

/// A surface source: the cells of its parameter grid inside the face's trims, and the edges
/// between such a cell and one outside (or the grid's border) as its outline.
fn patch(s: &SurfaceSource) -> Drawing {
    let g = s.grid();
    let (nu, nv) = (g.us.len(), g.vs.len());
    let inside = |i: usize, j: usize| {
        i < nu - 1 && j < nv - 1 && s.contains(0.5 * (g.us[i] + g.us[i + 1]), 0.5 * (g.vs[j] + g.vs[j + 1]))
    };
    let mut m = Mesh { role: Some(Role::Region), ..Mesh::default() };
    for p in &g.points {
        push_point(&mut m.positions, p);
    }
    let node = |i: usize, j: usize| (i + j * nu) as u32;
    let mut d = Drawing::default();
    let point = |i: usize, j: usize| g.points[i + j * nu];
    for j in 0..nv.saturating_sub(1) {
        for i in 0..nu.saturating_sub(1) {
            if !inside(i, j) {
                continue;
            }
            let [a, b, c, e] = [node(i, j), node(i + 1, j), node(i + 1, j + 1), node(i, j + 1)];
            m.triangles.extend([a, b, c, a, c, e]);
            if j == 0 || !inside(i, j - 1) {
                push_segment(&mut d.outline, &point(i, j), &point(i + 1, j));
            }
            if !inside(i, j + 1) {
                push_segment(&mut d.outline, &point(i, j + 1), &point(i + 1, j + 1));
            }
            if i == 0 || !inside(i - 1, j) {
                push_segment(&mut d.outline, &point(i, j), &point(i, j + 1));
            }
            if !inside(i + 1, j) {
                push_segment(&mut d.outline, &point(i + 1, j), &point(i + 1, j + 1));
            }
        }
    }
    d.meshes.push(m);
    d
}

/// Arrows along the stretching direction the source itself gives at up to 12 of its drawing's
/// vertices (spread over them), each a tenth of the drawing's size long. None when isotropic.
fn arrows(source: &Source, growth: &Growth, d: &Drawing) -> Vec<f32> {
    let (Some(_), Some((lo, hi))) = (source.stretch(), d.bounds()) else { return Vec::new() };
    let region = d.meshes.iter().find(|m| m.role != Some(Role::Reach));
    let Some(m) = region else { return Vec::new() };
    let n = m.positions.len() / 3;
    let half = 0.05 * (hi - lo).norm();
    let mut out = Vec::new();
    for k in 0..n.min(12) {
        let p = &m.positions[3 * (k * n / n.min(12))..][..3];
        let x = Point3::new(p[0] as f64, p[1] as f64, p[2] as f64);
        let c = source.contribution(&x, growth);
        if c.ratio > 1.0 && c.direction.norm() > 0.0 {
            let u = c.direction.normalize() * half;
            push_segment(&mut out, &(x - u), &(x + u));
        }
    }
    out
}
