//! Exact orientation and intersection tests of the volume front (Shewchuk's adaptive
//! predicates, the `robust` crate). Every decision "does this tetrahedron cross the front" is
//! taken here, on the exact signs, never on a tolerance.
//!
//! Entities are given by node index as well as position, so that touching at a shared node
//! (always allowed) is told apart from touching anywhere else (never allowed). Degenerate
//! configurations — coplanar segments, a node exactly on a face — count as intersections: a
//! rejected candidate only sends the front to another one, an accepted wrong one breaks the
//! grid.

use robust::{orient2d, orient3d, Coord, Coord3D};

use crate::vector::{cross, dot, sub};

/// A point as the predicates take it.
pub type P = [f64; 3];

#[inline]
fn c3(p: &P) -> Coord3D<f64> {
    Coord3D { x: p[0], y: p[1], z: p[2] }
}

#[inline]
fn sign(x: f64) -> i8 {
    (x > 0.0) as i8 - (x < 0.0) as i8
}

/// Six times the signed volume of (a, b, c, d) with an exact sign: positive when d lies on the
/// side of the normal (b − a) × (c − a).
#[inline]
pub fn orient(a: &P, b: &P, c: &P, d: &P) -> f64 {
    -orient3d(c3(a), c3(b), c3(c), c3(d))
}

/// Six times the signed volume in floats, (b − a)·((c − a) × (d − a)), with whether its sign
/// is exact: the rounding of the three differences, the cross and the dot products stays below
/// 7ε times the permanent Σ|·| of the determinant's terms (ε = 2⁻⁵³; Shewchuk 1997, the static
/// bound of `orient3d`'s first stage), which is at most |b − a|₁|c − a|₁|d − a|₁ — so a value
/// beyond [`FILTER`] times that product has the exact sign.
#[inline]
fn volume6(a: &P, b: &P, c: &P, d: &P) -> (f64, bool) {
    let (ab, ac, ad) = (sub(b, a), sub(c, a), sub(d, a));
    let v = dot(&ab, &cross(&ac, &ad));
    let norm1 = |e: &P| e[0].abs() + e[1].abs() + e[2].abs();
    (v, v.abs() > FILTER * norm1(&ab) * norm1(&ac) * norm1(&ad))
}

/// The float filter's bound on a volume's relative rounding: 10⁻¹⁴ ≈ 90ε, over 12× the 7ε
/// the rounding can reach.
const FILTER: f64 = 1e-14;

/// [`orient`] is positive: settled by [`volume6`] in floats where its sign is sure, by the
/// exact predicate otherwise (the same answer either way, at a fraction of the cost).
#[inline]
pub fn positive(a: &P, b: &P, c: &P, d: &P) -> bool {
    orient_sign(a, b, c, d) > 0
}

/// The float six-fold volume (b − a)·((c − a) × (d − a)) when [`orient`] is positive (the
/// exact sign decides), else `None`: for measures that need the volume after the test.
#[inline]
pub fn positive_volume6(a: &P, b: &P, c: &P, d: &P) -> Option<f64> {
    match volume6(a, b, c, d) {
        (v, true) => (v > 0.0).then_some(v),
        (v, false) => (orient(a, b, c, d) > 0.0).then_some(v),
    }
}

/// The exact sign of [`orient`] (from [`volume6`] where its sign is sure).
#[inline]
pub fn orient_sign(a: &P, b: &P, c: &P, d: &P) -> i8 {
    match volume6(a, b, c, d) {
        (v, true) => sign(v),
        _ => sign(orient(a, b, c, d)),
    }
}

/// A tetrahedron's six edges, as pairs of its node slots.
pub const EDGES: [(usize, usize); 6] = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];

/// The faces of a positive tetrahedron [a, b, c, d], each oriented so that the fourth node is
/// on its positive side (inward), opposite d, c, b and a in turn.
#[inline]
pub fn inward_faces(t: [u32; 4]) -> [[u32; 3]; 4] {
    let [a, b, c, d] = t;
    [[a, b, c], [a, d, b], [a, c, d], [b, d, c]]
}

/// Segment (p, q), nodes `ends`, meets triangle `tri` (nodes `tri_ids`) anywhere but at shared
/// nodes. A segment that is an edge of the triangle does not meet it.
pub fn segment_meets_triangle(seg: [&P; 2], ends: [u32; 2], tri: [&P; 3], tri_ids: [u32; 3]) -> bool {
    let shared = [tri_ids.contains(&ends[0]), tri_ids.contains(&ends[1])];
    if shared[0] && shared[1] {
        return false;
    }
    // A shared node is in the plane: its sign is known to be zero (and the exact zero is the
    // slowest case of the adaptive predicate).
    let sp = if shared[0] { 0 } else { orient_sign(tri[0], tri[1], tri[2], seg[0]) };
    let sq = if shared[1] { 0 } else { orient_sign(tri[0], tri[1], tri[2], seg[1]) };
    if sp == sq && sp != 0 {
        return false;
    }
    if sp == 0 && sq == 0 {
        return coplanar_segment_meets(seg, shared, tri);
    }
    // One end in the plane at a shared node, the other off it: they touch at that node only.
    if (sp == 0 && shared[0]) || (sq == 0 && shared[1]) {
        return false;
    }
    let s1 = sign(orient3d(c3(seg[0]), c3(seg[1]), c3(tri[0]), c3(tri[1])));
    let s2 = sign(orient3d(c3(seg[0]), c3(seg[1]), c3(tri[1]), c3(tri[2])));
    let s3 = sign(orient3d(c3(seg[0]), c3(seg[1]), c3(tri[2]), c3(tri[0])));
    (s1 >= 0 && s2 >= 0 && s3 >= 0) || (s1 <= 0 && s2 <= 0 && s3 <= 0)
}

/// Project on the coordinate plane most nearly parallel to the triangle (exact incidences are
/// kept: the projection is a coordinate drop).
fn project(tri: [&P; 3]) -> impl Fn(&P) -> Coord<f64> {
    let u = [tri[1][0] - tri[0][0], tri[1][1] - tri[0][1], tri[1][2] - tri[0][2]];
    let v = [tri[2][0] - tri[0][0], tri[2][1] - tri[0][1], tri[2][2] - tri[0][2]];
    let n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
    let k = if n[0].abs() >= n[1].abs() && n[0].abs() >= n[2].abs() {
        0
    } else if n[1].abs() >= n[2].abs() {
        1
    } else {
        2
    };
    let (i, j) = ((k + 1) % 3, (k + 2) % 3);
    move |p: &P| Coord { x: p[i], y: p[j] }
}

fn o2(a: Coord<f64>, b: Coord<f64>, c: Coord<f64>) -> i8 {
    sign(orient2d(a, b, c))
}

/// Closed 2-D segments ab and cd share a point.
fn segments_meet(a: Coord<f64>, b: Coord<f64>, c: Coord<f64>, d: Coord<f64>) -> bool {
    let (d1, d2, d3, d4) = (o2(a, b, c), o2(a, b, d), o2(c, d, a), o2(c, d, b));
    if d1 * d2 < 0 && d3 * d4 < 0 {
        return true;
    }
    let on = |p: Coord<f64>, q: Coord<f64>, x: Coord<f64>| {
        x.x >= p.x.min(q.x) && x.x <= p.x.max(q.x) && x.y >= p.y.min(q.y) && x.y <= p.y.max(q.y)
    };
    (d1 == 0 && on(a, b, c)) || (d2 == 0 && on(a, b, d)) || (d3 == 0 && on(c, d, a)) || (d4 == 0 && on(c, d, b))
}

/// Closed 2-D triangle holds x.
fn triangle_holds(t: [Coord<f64>; 3], x: Coord<f64>) -> bool {
    let s = [o2(t[0], t[1], x), o2(t[1], t[2], x), o2(t[2], t[0], x)];
    s.iter().all(|&v| v >= 0) || s.iter().all(|&v| v <= 0)
}

fn coplanar_segment_meets(seg: [&P; 2], shared: [bool; 2], tri: [&P; 3]) -> bool {
    let pr = project(tri);
    let t = tri.map(&pr);
    let (p, q) = (pr(seg[0]), pr(seg[1]));
    if shared[0] || shared[1] {
        // The segment leaves a node of the triangle: it meets the triangle when it heads into
        // the closed wedge of the triangle at that node.
        let (apex, other) = if shared[0] { (p, q) } else { (q, p) };
        let k = (0..3).find(|&k| t[k].x == apex.x && t[k].y == apex.y);
        let Some(k) = k else { return true };
        let (mut b, mut c) = (t[(k + 1) % 3], t[(k + 2) % 3]);
        if o2(apex, b, c) < 0 {
            std::mem::swap(&mut b, &mut c);
        }
        return o2(apex, b, other) >= 0 && o2(apex, c, other) <= 0;
    }
    triangle_holds(t, p) || triangle_holds(t, q) || (0..3).any(|k| segments_meet(p, q, t[k], t[(k + 1) % 3]))
}

/// Node x lies in the closed positive tetrahedron `tet` (given by its four points).
pub fn tet_holds(tet: [&P; 4], x: &P) -> bool {
    let [a, b, c, d] = tet;
    orient_sign(a, b, c, x) >= 0
        && orient_sign(a, d, b, x) >= 0
        && orient_sign(a, c, d, x) >= 0
        && orient_sign(b, d, c, x) >= 0
}

/// Exact: a plane through a face of one of them leaves the other strictly on its far side but
/// for nodes they share, so tetrahedron `tet` (nodes `tet_ids`, positive) and triangle `tri`
/// (nodes `tri_ids`, not degenerate) meet at most in a shared node or a shared edge — the
/// contacts the front allows. False says nothing: the full tests decide.
///
/// Either the triangle's plane, with every node of the tetrahedron that is not the triangle's
/// strictly on one side (the tetrahedron then meets the plane only in shared nodes, which span a
/// node or an edge of both); or a face plane of the tetrahedron with every node of the triangle
/// strictly outside, except nodes of that face (the triangle then meets the closed tetrahedron
/// only in those, again a shared node or edge).
pub fn apart(tet: [&P; 4], tet_ids: [u32; 4], tri: [&P; 3], tri_ids: [u32; 3]) -> bool {
    let mut side = 0i8;
    let by_tri_plane = (0..4).filter(|&i| !tri_ids.contains(&tet_ids[i])).all(|i| {
        let s = orient_sign(tri[0], tri[1], tri[2], tet[i]);
        let same = s != 0 && (side == 0 || s == side);
        side = s;
        same
    });
    if by_tri_plane {
        return true;
    }
    inward_faces([0, 1, 2, 3]).iter().any(|f| {
        let f_ids = f.map(|i| tet_ids[i as usize]);
        let [a, b, c] = f.map(|i| tet[i as usize]);
        (0..3).all(|j| {
            f_ids.contains(&tri_ids[j]) || (!tet_ids.contains(&tri_ids[j]) && orient_sign(a, b, c, tri[j]) < 0)
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vector::{cross, sub};
    use proptest::prelude::*;

    const O: P = [0.0, 0.0, 0.0];
    const X: P = [1.0, 0.0, 0.0];
    const Y: P = [0.0, 1.0, 0.0];
    const Z: P = [0.0, 0.0, 1.0];

    #[test]
    fn orientation_sign_convention() {
        assert!(orient(&O, &X, &Y, &Z) > 0.0);
        assert!(orient(&O, &Y, &X, &Z) < 0.0);
        assert_eq!(orient(&O, &X, &Y, &[0.3, 0.3, 0.0]), 0.0);
        // Inward faces of a positive tetrahedron have the opposite node on their positive side.
        let pts = [O, X, Y, Z];
        for (f, opp) in inward_faces([0, 1, 2, 3]).iter().zip([3, 2, 1, 0]) {
            assert!(orient(&pts[f[0] as usize], &pts[f[1] as usize], &pts[f[2] as usize], &pts[opp]) > 0.0);
        }
    }

    #[test]
    fn segments_and_triangles() {
        let tri = [&O, &X, &Y];
        let ids = [0, 1, 2];
        // Through the interior.
        assert!(segment_meets_triangle([&[0.2, 0.2, -1.0], &[0.2, 0.2, 1.0]], [7, 8], tri, ids));
        // Beside it.
        assert!(!segment_meets_triangle([&[0.8, 0.8, -1.0], &[0.8, 0.8, 1.0]], [7, 8], tri, ids));
        // Through an edge (closed test: counts).
        assert!(segment_meets_triangle([&[0.5, 0.0, -1.0], &[0.5, 0.0, 1.0]], [7, 8], tri, ids));
        // From a shared node out of the plane: touches only there.
        assert!(!segment_meets_triangle([&O, &Z], [0, 9], tri, ids));
        // An edge of the triangle.
        assert!(!segment_meets_triangle([&O, &X], [0, 1], tri, ids));
        // Ending on the face at a node it does not share: meets.
        assert!(segment_meets_triangle([&[0.2, 0.2, 0.0], &Z], [7, 9], tri, ids));
        // Coplanar, from a shared node into the triangle, and away from it.
        assert!(segment_meets_triangle([&O, &[0.3, 0.3, 0.0]], [0, 7], tri, ids));
        assert!(!segment_meets_triangle([&O, &[-0.3, -0.3, 0.0]], [0, 7], tri, ids));
        // Coplanar, no shared node, crossing and apart.
        assert!(segment_meets_triangle([&[-1.0, 0.3, 0.0], &[1.0, 0.3, 0.0]], [7, 8], tri, ids));
        assert!(!segment_meets_triangle([&[-1.0, 2.0, 0.0], &[2.0, 2.0, 0.0]], [7, 8], tri, ids));
    }

    #[test]
    fn tetrahedron_holds_points() {
        let t = [&O, &X, &Y, &Z];
        assert!(tet_holds(t, &[0.1, 0.1, 0.1]));
        assert!(tet_holds(t, &[0.0, 0.2, 0.2]), "on a face counts");
        assert!(!tet_holds(t, &[0.5, 0.5, 0.5]));
    }

    /// The full contact test, independent of `apart`: an edge of either crosses the other
    /// (anywhere but shared nodes), or a triangle node that is not the tetrahedron's lies in it.
    fn meets(tet: [&P; 4], tet_ids: [u32; 4], tri: [&P; 3], tri_ids: [u32; 3]) -> bool {
        let pairs = EDGES;
        let tet_edges = pairs
            .iter()
            .any(|&(i, j)| segment_meets_triangle([tet[i], tet[j]], [tet_ids[i], tet_ids[j]], tri, tri_ids));
        let tri_edges = (0..3).any(|s| {
            let (i, j) = (s, (s + 1) % 3);
            inward_faces([0, 1, 2, 3]).iter().any(|f| {
                let fp = f.map(|k| tet[k as usize]);
                let fi = f.map(|k| tet_ids[k as usize]);
                segment_meets_triangle([tri[i], tri[j]], [tri_ids[i], tri_ids[j]], fp, fi)
            })
        });
        let inside = (0..3).any(|s| !tet_ids.contains(&tri_ids[s]) && tet_holds(tet, tri[s]));
        tet_edges || tri_edges || inside
    }

    const T: [P; 4] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    const IDS: [u32; 4] = [0, 1, 2, 3];

    fn tet() -> [&'static P; 4] {
        [&T[0], &T[1], &T[2], &T[3]]
    }

    #[test]
    fn apart_sees_the_contacts_the_front_allows() {
        assert!(orient(&T[0], &T[1], &T[2], &T[3]) > 0.0);
        // Beyond the base plane z = 0, sharing node 0: apart.
        let (u, w) = ([2.0, 2.0, -1.0], [-1.0, 2.0, -1.0]);
        assert!(apart(tet(), IDS, [&T[0], &u, &w], [0, 10, 11]));
        // Folded outward about the shared edge 0–1: apart.
        let u = [0.5, -1.0, 0.5];
        assert!(apart(tet(), IDS, [&T[0], &T[1], &u], [0, 1, 10]));
        // Folded into the tetrahedron about that edge: not apart, and it does meet.
        let u = [0.3, 0.3, 0.3];
        assert!(!apart(tet(), IDS, [&T[0], &T[1], &u], [0, 1, 10]));
        assert!(meets(tet(), IDS, [&T[0], &T[1], &u], [0, 1, 10]));
        // Through the middle: not apart.
        let (a, b, c) = ([-1.0, -1.0, 0.2], [3.0, -1.0, 0.2], [-1.0, 3.0, 0.2]);
        assert!(!apart(tet(), IDS, [&a, &b, &c], [10, 11, 12]));
        assert!(meets(tet(), IDS, [&a, &b, &c], [10, 11, 12]));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(4096))]

        /// The filtered test answers as the exact one: on a lattice (zero volumes throughout),
        /// and near it (a node moved by a few units in the last place, volumes of either sign
        /// far below the rounding of the coordinates).
        #[test]
        fn positive_is_the_exact_sign(
            t in proptest::array::uniform4(proptest::array::uniform3(-3i32..=3)),
            nudge in proptest::array::uniform3(-4i64..=4),
            scale in prop_oneof![Just(1.0), Just(1e-9), Just(1e9), Just(0.1)],
            offset in prop_oneof![Just(0.0), Just(1e6), Just(-3.7)],
        ) {
            let mut t = t.map(|p| p.map(|x| f64::from(x) * scale + offset));
            for k in 0..3 {
                t[3][k] += nudge[k] as f64 * f64::EPSILON * t[3][k].abs().max(f64::MIN_POSITIVE);
            }
            let [a, b, c, d] = &t;
            prop_assert_eq!(positive(a, b, c, d), orient(a, b, c, d) > 0.0);
            prop_assert_eq!(orient_sign(a, b, c, d), sign(orient(a, b, c, d)));
            prop_assert_eq!(positive_volume6(a, b, c, d).is_some(), orient(a, b, c, d) > 0.0);
            let (v, sure) = volume6(a, b, c, d);
            if sure {
                prop_assert_eq!(v > 0.0, orient(a, b, c, d) > 0.0);
            }
        }

        /// On a small integer lattice (many coplanar and collinear cases, all exact in floats):
        /// whenever `apart` says apart, the full test finds no contact. (Draws that make no
        /// tetrahedron or no triangle pass without a test.)
        #[test]
        fn apart_never_hides_a_contact(
            t in proptest::array::uniform4(proptest::array::uniform3(-2i32..=2)),
            tri in proptest::array::uniform3((0u32..7, proptest::array::uniform3(-2i32..=2))),
        ) {
            let mut t = t.map(|p| p.map(f64::from));
            let o = orient(&t[0], &t[1], &t[2], &t[3]);
            if o == 0.0 {
                return Ok(());
            }
            if o < 0.0 {
                t.swap(0, 1);
            }
            // A triangle node is one of the tetrahedron's (choice < 4) or its own.
            let ids = [0, 1, 2].map(|s| if tri[s].0 < 4 { tri[s].0 } else { 10 + s as u32 });
            if ids[0] == ids[1] || ids[1] == ids[2] || ids[0] == ids[2] {
                return Ok(());
            }
            if ids.iter().filter(|&&v| v < 4).count() >= 3 {
                return Ok(());
            }
            let pts = [0, 1, 2].map(|s| if ids[s] < 4 { t[ids[s] as usize] } else { tri[s].1.map(f64::from) });
            let n = cross(&sub(&pts[1], &pts[0]), &sub(&pts[2], &pts[0]));
            if n == [0.0; 3] {
                return Ok(());
            }
            let tet = [&t[0], &t[1], &t[2], &t[3]];
            let tri = [&pts[0], &pts[1], &pts[2]];
            if apart(tet, IDS, tri, ids) {
                prop_assert!(!meets(tet, IDS, tri, ids), "apart, yet they meet: {t:?} {pts:?} {ids:?}");
            }
        }
    }
}
