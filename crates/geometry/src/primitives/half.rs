//! Far fields cut by a symmetry plane: the part of a sphere or a box on one side of the plane,
//! closed by the plane's face, with the half model's free loops cut out of it as holes.

use std::f64::consts::PI;

use super::solids::box_faces;
use super::{positive, PrimitiveError};
use crate::brep::{planar_face, plane_axes, Plane, RawFace};
use crate::nurbs::{Curve, Surface};
use crate::{Point3, Vector3};

/// Which side of a plane is kept: the points whose coordinate is above the plane's value, or below.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// Coordinate ≥ the plane's value.
    Above,
    /// Coordinate ≤ the plane's value.
    Below,
}

impl Side {
    /// +1 above, −1 below.
    pub fn sign(self) -> f64 {
        match self {
            Side::Above => 1.0,
            Side::Below => -1.0,
        }
    }

    /// The index (x−, x+, y−, y+, z−, z+) of the box side that `plane` replaces when this side
    /// is kept: the kept part's lower side on the plane's axis above it, its upper side below.
    pub fn cut_box_side(self, plane: &Plane) -> usize {
        2 * plane.axis + usize::from(self == Side::Below)
    }
}

/// Tag indices of a cut far field: its curved or box faces, and the plane's face.
#[derive(Clone, Copy, Debug)]
pub struct HalfTags {
    /// The box's six sides in the order x−, x+, y−, y+, z−, z+ (a sphere uses the first).
    pub sides: [usize; 6],
    /// The symmetry face.
    pub plane: usize,
}

fn degenerate(e: impl ToString) -> PrimitiveError {
    PrimitiveError::Degenerate(e.to_string())
}

/// The plane's face: `outer` with `holes` cut out, in the plane's axes `e1`, `e2`.
fn plane_face(
    plane: &Plane,
    origin: Point3,
    (e1, e2): (Vector3, Vector3),
    outer: Vec<Curve>,
    holes: &[Vec<Curve>],
    tag: usize,
) -> Result<RawFace, PrimitiveError> {
    let mut loops = vec![outer];
    loops.extend(holes.iter().cloned());
    planar_face(origin, e1, e2, loops, tag, "plane", format!("symmetry plane {}", plane.name()))
        .ok_or_else(|| degenerate("the symmetry face has no extent"))
}

/// Points of each hole curve checked to lie inside the plane's face.
const HOLE_SAMPLES: usize = 32;

/// Every hole's points must lie strictly inside the plane's face (`inside`), or the face would
/// not be a face with holes.
fn holes_inside(holes: &[Vec<Curve>], inside: impl Fn(&Point3) -> bool, what: &str) -> Result<(), PrimitiveError> {
    for c in holes.iter().flatten() {
        if let Some((_, p)) = c.sample(HOLE_SAMPLES).into_iter().find(|(_, p)| !inside(p)) {
            return Err(degenerate(format!(
                "the model's loop on the symmetry plane reaches ({:.6}, {:.6}, {:.6}), outside {what}: the far field must hold the body's section on the plane",
                p.x, p.y, p.z
            )));
        }
    }
    Ok(())
}

/// The sphere of `radius` about `center` cut by `plane`, the cap on `side` kept: a surface of
/// revolution about the plane's normal (the meridian arc from the pole to the cut circle, exact)
/// and the disk of the cut circle with `holes` cut out of it. The plane must cut the sphere.
pub fn half_sphere_faces(
    center: Point3,
    radius: f64,
    plane: &Plane,
    side: Side,
    holes: &[Vec<Curve>],
    tags: HalfTags,
) -> Result<Vec<RawFace>, PrimitiveError> {
    positive("sphere radius", radius)?;
    let n = plane.normal() * side.sign();
    // Height of the centre above the plane on the kept side, and the cut circle's radius.
    let h = plane.distance(&center) * side.sign();
    if h.abs() >= radius {
        return Err(degenerate(format!(
            "the symmetry plane {} does not cut the far-field sphere (its centre lies {:.6} from the plane, its radius is {radius})",
            plane.name(),
            h.abs()
        )));
    }
    let rho = (radius * radius - h * h).sqrt();
    let foot = center - n * h;
    let what =
        format!("the far field's cut circle (radius {rho:.6} about ({:.6}, {:.6}, {:.6}))", foot.x, foot.y, foot.z);
    holes_inside(holes, |p| (p - foot).norm() < rho, &what)?;
    let (e1, e2) = plane_axes(&n);
    // In the (e1, n) half plane about the centre: from the cut circle (angle atan2(−h, ρ)) to the pole.
    let meridian = Curve::arc(center, e1, n, radius, (-h).atan2(rho), PI / 2.0).map_err(degenerate)?;
    let cap = Surface::revolve(&meridian, &center, &n, 2.0 * PI).map_err(degenerate)?;
    let circle = Curve::arc(foot, e1, e2, rho, 0.0, 2.0 * PI).map_err(degenerate)?;
    Ok(vec![
        RawFace::untrimmed(cap, tags.sides[0], "sphere", "far-field sphere cut by the symmetry plane".into()),
        plane_face(plane, foot, (e1, e2), vec![circle], holes, tags.plane)?,
    ])
}

/// The box [min, max] cut by `plane`, the part on `side` kept: its five other sides (each with its
/// own tag) and the plane's rectangle with `holes` cut out of it. The plane must cut the box.
pub fn half_box_faces(
    min: Point3,
    max: Point3,
    plane: &Plane,
    side: Side,
    holes: &[Vec<Curve>],
    tags: HalfTags,
) -> Result<Vec<RawFace>, PrimitiveError> {
    let k = plane.axis;
    if !(min[k] < plane.value && plane.value < max[k]) {
        return Err(degenerate(format!(
            "the symmetry plane {} does not cut the far-field box (from {} to {} along its axis)",
            plane.name(),
            min[k],
            max[k]
        )));
    }
    let (mut lo, mut hi) = (min, max);
    match side {
        Side::Above => lo[k] = plane.value,
        Side::Below => hi[k] = plane.value,
    }
    let cut = side.cut_box_side(plane);
    let mut faces = Vec::new();
    for (i, mut f) in box_faces(lo, hi, 0)?.into_iter().enumerate() {
        if i != cut {
            f.tag = tags.sides[i];
            faces.push(f);
        }
    }
    let (i, j) = ((k + 1) % 3, (k + 2) % 3);
    let inside = |p: &Point3| lo[i] < p[i] && p[i] < hi[i] && lo[j] < p[j] && p[j] < hi[j];
    holes_inside(holes, inside, "the far-field box's side on the plane")?;
    let corner = |a: f64, b: f64| {
        let mut p = lo;
        p[i] = a;
        p[j] = b;
        p[k] = plane.value;
        p
    };
    let c = [corner(lo[i], lo[j]), corner(hi[i], lo[j]), corner(hi[i], hi[j]), corner(lo[i], hi[j])];
    let rectangle = (0..4).map(|q| Curve::line(c[q], c[(q + 1) % 4])).collect();
    let (mut e1, mut e2) = (Vector3::zeros(), Vector3::zeros());
    e1[i] = 1.0;
    e2[j] = 1.0;
    faces.push(plane_face(plane, c[0], (e1, e2), rectangle, holes, tags.plane)?);
    Ok(faces)
}
