//! The Delaunay tetrahedralisation, built one point at a time (Bowyer–Watson): the kernel of
//! the volume grid's core ([`crate::core`]).
//!
//! Every decision is taken on exact signs: a tetrahedron joins a point's cavity when the point
//! lies strictly inside its circumsphere (`insphere`, Shewchuk's adaptive predicate from the
//! `robust` crate), and the walk that locates a point crosses a face only when the point lies
//! strictly beyond it (`orient3d`). With exact signs the cavity of a point strictly inside some
//! circumsphere is star-shaped from it — for two tetrahedra T (in) and U (out) across a face, the
//! part of T's sphere beyond the face lies inside U's sphere when the pair is Delaunay — so every
//! new tetrahedron (a cavity face and the point) is positive, cospherical points included: a
//! tie (`insphere` = 0) leaves the tetrahedron out of the cavity.
//!
//! The tetrahedra live in a [`TetMesh`] (four nodes of positive [`orient`], four neighbours
//! across the faces of [`FACES`]), and an insertion is one closed [`Cavity`] of it: the
//! tetrahedra whose spheres hold the point out, the cone from the point over their boundary
//! in. Everything starts in one large tetrahedron round the given box (its nodes are 0–3,
//! [`Delaunay::SUPER`]); the mesh's generations let a caller's queue tell a slot it saw from a
//! new tetrahedron in it.

use crate::predicates::{orient_sign, P};
pub use crate::tetmesh::FACES;
use crate::tetmesh::{face, Tet, TetMesh};

/// An incremental Delaunay tetrahedralisation.
pub struct Delaunay {
    /// The tetrahedra; its nodes are the enclosing tetrahedron's four, then the inserted points
    /// in order.
    pub mesh: TetMesh,
    /// A live tetrahedron near the last insertion, where the next walk starts.
    last: Tet,
    /// Tetrahedra made by the last insertion.
    created: Vec<Tet>,
    /// The last insertion's cavity (a working list).
    cavity: Vec<Tet>,
}

#[inline]
fn c3(p: &P) -> robust::Coord3D<f64> {
    robust::Coord3D { x: p[0], y: p[1], z: p[2] }
}

/// x lies strictly inside the circumsphere of the positive tetrahedron (a, b, c, d) — exact.
/// (`robust`'s orientation is the opposite of [`crate::predicates::orient`], so its insphere
/// of one of our positive tetrahedra is negative inside.)
#[inline]
pub fn in_sphere(a: &P, b: &P, c: &P, d: &P, x: &P) -> bool {
    robust::insphere(c3(a), c3(b), c3(c), c3(d), c3(x)) < 0.0
}

/// The circumcentre of (a, b, c, d) and its radius, in floats (`None` for a flat one):
/// c = a + (|b′|²(c′ × d′) + |c′|²(d′ × b′) + |d′|²(b′ × c′)) / (2 b′·(c′ × d′)), primes
/// relative to a.
pub fn circumcentre(a: &P, b: &P, c: &P, d: &P) -> Option<(P, f64)> {
    use crate::vector::{cross, dot, sub};
    let (b1, c1, d1) = (sub(b, a), sub(c, a), sub(d, a));
    let det = 2.0 * dot(&b1, &cross(&c1, &d1));
    if det == 0.0 {
        return None;
    }
    let (x, y, z) = (cross(&c1, &d1), cross(&d1, &b1), cross(&b1, &c1));
    let (nb, nc, nd) = (dot(&b1, &b1), dot(&c1, &c1), dot(&d1, &d1));
    let o = [0, 1, 2].map(|k| (nb * x[k] + nc * y[k] + nd * z[k]) / det);
    let r = dot(&o, &o).sqrt();
    r.is_finite().then(|| ([a[0] + o[0], a[1] + o[1], a[2] + o[2]], r))
}

impl Delaunay {
    /// The enclosing tetrahedron's nodes.
    pub const SUPER: std::ops::Range<u32> = 0..4;

    /// An empty tetrahedralisation whose enclosing tetrahedron holds the box [lo, hi] with a
    /// margin of a thousand times its diagonal (so that its nodes stay out of every
    /// circumsphere of the points inside but the hull's).
    pub fn new(lo: P, hi: P) -> Delaunay {
        let centre = [0, 1, 2].map(|k| 0.5 * (lo[k] + hi[k]));
        let diag = crate::vector::dist(&lo, &hi).max(f64::MIN_POSITIVE.sqrt());
        let s = 1e3 * diag;
        // A regular-ish tetrahedron round the centre, turned positive below.
        let mut v = [
            [centre[0] + s, centre[1] + s, centre[2] + s],
            [centre[0] - s, centre[1] - s, centre[2] + s],
            [centre[0] - s, centre[1] + s, centre[2] - s],
            [centre[0] + s, centre[1] - s, centre[2] - s],
        ];
        if orient_sign(&v[0], &v[1], &v[2], &v[3]) < 0 {
            v.swap(2, 3);
        }
        Delaunay {
            mesh: TetMesh::without_balls(v.to_vec(), &[[0, 1, 2, 3]]),
            last: Tet::new(0),
            created: vec![Tet::new(0)],
            cavity: Vec::new(),
        }
    }

    /// The nodes.
    #[inline]
    pub fn points(&self) -> &[P] {
        &self.mesh.points
    }

    /// The nodes of tetrahedron `t`, if it is live.
    #[inline]
    pub fn tet(&self, t: Tet) -> Option<[u32; 4]> {
        self.mesh.get(t)
    }

    /// The neighbours of tetrahedron `t` (none outside the enclosing one).
    #[inline]
    pub fn neighbours(&self, t: Tet) -> [Option<Tet>; 4] {
        self.mesh.neighbours(t)
    }

    /// The generation of slot `t`: it changes whenever the slot holds a new tetrahedron.
    #[inline]
    pub fn generation(&self, t: Tet) -> u32 {
        self.mesh.generation(t)
    }

    /// Number of slots (live and removed tetrahedra).
    pub fn slots(&self) -> usize {
        self.mesh.slots()
    }

    /// Number of live tetrahedra.
    pub fn live_count(&self) -> usize {
        self.mesh.live_count()
    }

    /// The live tetrahedra's slots.
    pub fn live(&self) -> impl Iterator<Item = Tet> + '_ {
        self.mesh.live()
    }

    /// The tetrahedra the last insertion made.
    pub fn created(&self) -> &[Tet] {
        &self.created
    }

    /// The live tetrahedron that holds x (closed), by a visibility walk from the last
    /// insertion's place. The face to leave by is tried from a rotating start, which keeps the
    /// walk from cycling on a Delaunay tetrahedralisation.
    pub fn locate(&self, x: &P) -> Tet {
        let mut t = self.last;
        let mut turn = 0usize;
        'walk: loop {
            let v = self.mesh.nodes(t);
            turn = turn.wrapping_add(1);
            for k in 0..4 {
                let i = (k + turn) % 4;
                let f = face(v, i).map(|j| &self.mesh.points[j as usize]);
                if orient_sign(f[0], f[1], f[2], x) < 0 {
                    let Some(n) = self.mesh.neighbours(t)[i] else { return t };
                    t = n;
                    continue 'walk;
                }
            }
            return t;
        }
    }

    /// Insert x anywhere inside the enclosing tetrahedron: its node, or `None` when x is a node
    /// already (or lies on no circumsphere's inside, which only a node does).
    pub fn insert(&mut self, x: P) -> Option<u32> {
        let t = self.locate(&x);
        self.insert_in(x, t)
    }

    /// Insert x, which lies strictly inside the circumsphere of live tetrahedron `t` (else
    /// `None`, nothing changed): the tetrahedra whose circumspheres hold x are replaced by those
    /// joining x to their union's faces, as one closed cavity. Returns x's node.
    pub fn insert_in(&mut self, x: P, t: Tet) -> Option<u32> {
        if self.mesh.get(t).is_none() || !holds(&self.mesh, t, &x) {
            return None;
        }
        // The cavity: the tetrahedra whose spheres hold x, reached from t across faces; the new
        // node joined to its boundary's faces (each turned into the cavity, where x lies: [f, x]
        // is positive). With exact signs the cavity is star-shaped from x and the commit passes;
        // were it refused, x is left out.
        let p = self.mesh.add_node(x);
        let joins = |m: &TetMesh, n: Tet| holds(m, n, &x);
        if self.mesh.grow_star(t, p, joins, &mut self.cavity, &mut self.created).is_err() {
            debug_assert!(false, "a Delaunay cavity is star-shaped from its point");
            self.mesh.pop_node();
            return None;
        }
        self.last = self.created[0];
        Some(p)
    }
}

/// x lies strictly inside the circumsphere of tetrahedron t of `mesh`.
#[inline]
fn holds(mesh: &TetMesh, t: Tet, x: &P) -> bool {
    let q = mesh.nodes(t).map(|i| &mesh.points[i as usize]);
    in_sphere(q[0], q[1], q[2], q[3], x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::predicates::orient;

    #[test]
    fn faces_are_turned_into_the_tetrahedron() {
        let v = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        assert!(orient(&v[0], &v[1], &v[2], &v[3]) > 0.0);
        for (i, f) in FACES.iter().enumerate() {
            assert!(orient(&v[f[0]], &v[f[1]], &v[f[2]], &v[i]) > 0.0, "face {i}");
        }
        // The centroid is inside the circumsphere, a far point is not.
        assert!(in_sphere(&v[0], &v[1], &v[2], &v[3], &[0.25, 0.25, 0.25]));
        assert!(!in_sphere(&v[0], &v[1], &v[2], &v[3], &[2.0, 2.0, 2.0]));
        // The unit corner's circumcentre is (½, ½, ½), radius √3/2.
        let (c, r) = circumcentre(&v[0], &v[1], &v[2], &v[3]).unwrap();
        assert!(c.iter().all(|x| (x - 0.5).abs() < 1e-15) && (r - 0.75f64.sqrt()).abs() < 1e-15);
    }

    /// Every live tetrahedron is positive, neighbours are mutual and share a face, no node
    /// lies strictly inside a tetrahedron's circumsphere (brute force), and the tetrahedra of
    /// the points alone fill their hull when it is a box.
    fn assert_delaunay(pts: &[P], hull_volume: Option<f64>) {
        let mut d = Delaunay::new([0.0; 3], [1.0; 3]);
        let mut inserted = Vec::new();
        for p in pts {
            match d.insert(*p) {
                Some(_) => inserted.push(*p),
                None => assert!(inserted.contains(p), "{p:?} refused but new"),
            }
        }
        let mut volume = 0.0;
        for t in d.live().collect::<Vec<_>>() {
            let v = d.tet(t).unwrap();
            let q = v.map(|i| d.points()[i as usize]);
            assert!(orient(&q[0], &q[1], &q[2], &q[3]) > 0.0);
            for (i, &n) in d.neighbours(t).iter().enumerate() {
                let Some(n) = n else {
                    assert!(FACES[i].iter().all(|&j| v[j] < 4));
                    continue;
                };
                assert!(d.neighbours(n).contains(&Some(t)));
                let nv = d.tet(n).unwrap();
                assert!(FACES[i].iter().all(|&j| nv.contains(&v[j])));
            }
            if v.iter().all(|&x| x >= 4) {
                volume += orient(&q[0], &q[1], &q[2], &q[3]) / 6.0;
            }
            for (k, p) in d.points().iter().enumerate() {
                if !v.contains(&(k as u32)) {
                    assert!(!in_sphere(&q[0], &q[1], &q[2], &q[3], p), "node {k} in the sphere of {v:?}");
                }
            }
        }
        d.mesh.validate().unwrap();
        if let Some(h) = hull_volume {
            assert!((volume - h).abs() < 1e-12, "volume {volume} against {h}");
        }
    }

    #[test]
    fn the_tetrahedralisation_is_delaunay_and_consistent() {
        let mut seed = 12345u64;
        let mut rand = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let cloud: Vec<P> = (0..300).map(|_| [rand(), rand(), rand()]).collect();
        assert_delaunay(&cloud, None);
        // A lattice: every cube's corners cospherical, its faces coplanar; a node again.
        let mut lattice: Vec<P> =
            (0..125).map(|i| [(i % 5) as f64 * 0.25, ((i / 5) % 5) as f64 * 0.25, (i / 25) as f64 * 0.25]).collect();
        lattice.push(lattice[7]);
        assert_delaunay(&lattice, Some(1.0));
    }

    proptest::proptest! {
        /// Points on a coarse lattice (ties of every kind, repeats) in any order.
        #[test]
        fn any_lattice_points_give_a_delaunay_tetrahedralisation(
            pts in proptest::collection::vec((0u8..4, 0u8..4, 0u8..4), 1..40)
        ) {
            let pts: Vec<P> = pts.iter().map(|&(x, y, z)| [x as f64 / 3.0, y as f64 / 3.0, z as f64 / 3.0]).collect();
            assert_delaunay(&pts, None);
        }
    }
}
