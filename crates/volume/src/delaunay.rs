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
//! Tetrahedra are stored as four nodes [v₀, v₁, v₂, v₃] of positive [`orient`] and four
//! neighbours, `adj[i]` across the face opposite vᵢ ([`FACES`]). Everything starts in one large
//! tetrahedron round the given box (its nodes are 0–3, [`Delaunay::SUPER`]); slots of removed
//! tetrahedra are used again, each with a generation count so that a caller's queue can tell a
//! slot it saw from a new tetrahedron in it.

use crate::predicates::{orient_sign, P};

/// The face opposite node i of a positive tetrahedron, turned so that node i lies on its
/// positive side (into the tetrahedron): `orient(face…, vᵢ) > 0`.
pub const FACES: [[usize; 3]; 4] = [[1, 3, 2], [0, 2, 3], [0, 3, 1], [0, 1, 2]];

/// No neighbour (the outside of the enclosing tetrahedron).
pub const NONE: u32 = u32::MAX;

/// A removed tetrahedron's slot.
const DEAD: u32 = u32::MAX;

/// An incremental Delaunay tetrahedralisation.
pub struct Delaunay {
    /// The nodes: the enclosing tetrahedron's four, then the inserted points in order.
    pub points: Vec<P>,
    tets: Vec<[u32; 4]>,
    adj: Vec<[u32; 4]>,
    generation: Vec<u32>,
    free: Vec<u32>,
    /// A live tetrahedron near the last insertion, where the next walk starts.
    last: u32,
    /// Tetrahedra made by the last insertion.
    created: Vec<u32>,
    // Scratch of an insertion: the cavity, its boundary and the stamps that mark both.
    stamp: Vec<u32>,
    round: u32,
    cavity: Vec<u32>,
    shell: Vec<([u32; 3], u32)>,
    edges: Vec<(u64, u32, u8)>,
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

#[inline]
fn edge_key(a: u32, b: u32) -> u64 {
    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
    ((lo as u64) << 32) | hi as u64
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
            points: v.to_vec(),
            tets: vec![[0, 1, 2, 3]],
            adj: vec![[NONE; 4]],
            generation: vec![0],
            free: Vec::new(),
            last: 0,
            created: vec![0],
            stamp: vec![0],
            round: 0,
            cavity: Vec::new(),
            shell: Vec::new(),
            edges: Vec::new(),
        }
    }

    /// The nodes of tetrahedron `t`, if it is live.
    #[inline]
    pub fn tet(&self, t: u32) -> Option<[u32; 4]> {
        let x = self.tets[t as usize];
        (x[0] != DEAD).then_some(x)
    }

    /// The neighbours of tetrahedron `t` ([`NONE`] outside the enclosing one).
    #[inline]
    pub fn neighbours(&self, t: u32) -> [u32; 4] {
        self.adj[t as usize]
    }

    /// The generation of slot `t`: it changes whenever the slot holds a new tetrahedron.
    #[inline]
    pub fn generation(&self, t: u32) -> u32 {
        self.generation[t as usize]
    }

    /// Number of slots (live and removed tetrahedra).
    pub fn slots(&self) -> usize {
        self.tets.len()
    }

    /// Every slot's nodes and neighbours (a removed tetrahedron's nodes are all `u32::MAX`).
    pub fn cells(&self) -> (&[[u32; 4]], &[[u32; 4]]) {
        (&self.tets, &self.adj)
    }

    /// Number of live tetrahedra.
    pub fn live_count(&self) -> usize {
        self.tets.len() - self.free.len()
    }

    /// The live tetrahedra's slots.
    pub fn live(&self) -> impl Iterator<Item = u32> + '_ {
        (0..self.tets.len() as u32).filter(|&t| self.tets[t as usize][0] != DEAD)
    }

    /// The tetrahedra the last insertion made.
    pub fn created(&self) -> &[u32] {
        &self.created
    }

    /// The live tetrahedron that holds x (closed), by a visibility walk from the last
    /// insertion's place. The face to leave by is tried from a rotating start, which keeps the
    /// walk from cycling on a Delaunay tetrahedralisation.
    pub fn locate(&self, x: &P) -> u32 {
        let mut t = self.last;
        let mut turn = 0usize;
        'walk: loop {
            let v = self.tets[t as usize];
            turn = turn.wrapping_add(1);
            for k in 0..4 {
                let i = (k + turn) % 4;
                let f = FACES[i].map(|j| &self.points[v[j] as usize]);
                if orient_sign(f[0], f[1], f[2], x) < 0 {
                    let n = self.adj[t as usize][i];
                    if n == NONE {
                        return t;
                    }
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
    /// joining x to their union's faces. Returns x's node.
    pub fn insert_in(&mut self, x: P, t: u32) -> Option<u32> {
        let v = self.tets[t as usize];
        if v[0] == DEAD || !self.holds(v, &x) {
            return None;
        }
        self.round = self.round.wrapping_add(1);
        if self.round == 0 {
            self.stamp.iter_mut().for_each(|s| *s = 0);
            self.round = 1;
        }
        let round = self.round;
        // The cavity: a walk over the tetrahedra whose spheres hold x, from t.
        self.cavity.clear();
        self.shell.clear();
        self.cavity.push(t);
        self.stamp[t as usize] = round;
        let mut k = 0;
        while k < self.cavity.len() {
            let c = self.cavity[k];
            k += 1;
            let cv = self.tets[c as usize];
            for (face, n) in FACES.iter().zip(self.adj[c as usize]) {
                let inside = n != NONE
                    && (self.stamp[n as usize] == round || {
                        let nv = self.tets[n as usize];
                        let joins = self.holds(nv, &x);
                        if joins {
                            self.stamp[n as usize] = round;
                            self.cavity.push(n);
                        }
                        joins
                    });
                if !inside {
                    self.shell.push((face.map(|j| cv[j]), n));
                }
            }
        }
        // The new node and the tetrahedra joining it to the cavity's faces.
        let p = self.points.len() as u32;
        self.points.push(x);
        for &c in &self.cavity {
            self.tets[c as usize] = [DEAD; 4];
            self.free.push(c);
        }
        self.created.clear();
        self.edges.clear();
        let shell = std::mem::take(&mut self.shell);
        for &(f, outer) in &shell {
            let slot = match self.free.pop() {
                Some(s) => s,
                None => {
                    self.tets.push([DEAD; 4]);
                    self.adj.push([NONE; 4]);
                    self.generation.push(0);
                    self.stamp.push(0);
                    (self.tets.len() - 1) as u32
                }
            };
            self.generation[slot as usize] = self.generation[slot as usize].wrapping_add(1);
            // f is turned into the cavity, where x lies: [f, x] is positive.
            self.tets[slot as usize] = [f[0], f[1], f[2], p];
            self.adj[slot as usize] = [NONE, NONE, NONE, outer];
            if outer != NONE {
                // The outer tetrahedron's slot across this face: opposite its node off the face.
                let ov = self.tets[outer as usize];
                let opposite = (0..4).find(|&j| !f.contains(&ov[j])).expect("the outer tetrahedron holds the face");
                self.adj[outer as usize][opposite] = slot;
            }
            // Across the three faces through x: the new tetrahedron on the same base edge.
            for (i, (a, b)) in [(0, (f[1], f[2])), (1, (f[2], f[0])), (2, (f[0], f[1]))] {
                let key = edge_key(a, b);
                if let Some(pos) = self.edges.iter().position(|e| e.0 == key) {
                    let (_, other, j) = self.edges.swap_remove(pos);
                    self.adj[slot as usize][i] = other;
                    self.adj[other as usize][j as usize] = slot;
                } else {
                    self.edges.push((key, slot, i as u8));
                }
            }
            self.created.push(slot);
        }
        self.shell = shell;
        debug_assert!(self.edges.is_empty(), "the cavity's boundary is closed");
        self.last = self.created[0];
        Some(p)
    }

    /// x lies strictly inside the circumsphere of the tetrahedron on nodes v.
    #[inline]
    fn holds(&self, v: [u32; 4], x: &P) -> bool {
        let q = v.map(|i| &self.points[i as usize]);
        in_sphere(q[0], q[1], q[2], q[3], x)
    }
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
            let q = v.map(|i| d.points[i as usize]);
            assert!(orient(&q[0], &q[1], &q[2], &q[3]) > 0.0);
            for (i, &n) in d.neighbours(t).iter().enumerate() {
                if n == NONE {
                    assert!(FACES[i].iter().all(|&j| v[j] < 4));
                    continue;
                }
                assert!(d.neighbours(n).contains(&t));
                let nv = d.tet(n).unwrap();
                assert!(FACES[i].iter().all(|&j| nv.contains(&v[j])));
            }
            if v.iter().all(|&x| x >= 4) {
                volume += orient(&q[0], &q[1], &q[2], &q[3]) / 6.0;
            }
            for (k, p) in d.points.iter().enumerate() {
                if !v.contains(&(k as u32)) {
                    assert!(!in_sphere(&q[0], &q[1], &q[2], &q[3], p), "node {k} in the sphere of {v:?}");
                }
            }
        }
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
