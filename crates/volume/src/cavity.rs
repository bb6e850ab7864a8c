//! The one edit of a [`TetMesh`]: a cavity — tetrahedra out, tetrahedra in — collected by an
//! operator, checked, then committed (after nasa/refine's `ref_cavity`: every operator forms
//! its cavity and one routine replaces it).
//!
//! The check, before anything changes:
//! * every tetrahedron taken out is live and named once;
//! * every tetrahedron put in has four distinct nodes and is positive (exact `orient3d`);
//! * no face is held twice from the same side, within the new tetrahedra or against the mesh
//!   left (the mesh stays a manifold);
//! * for a [`Seal::Closed`] cavity (every improvement operator, every Delaunay insertion) the
//!   new tetrahedra's boundary is exactly the old ones' — face for face, turned the same way —
//!   so the change is a re-triangulation of the same region; a [`Seal::Open`] cavity (the
//!   front's tetrahedra and its closure's re-opened holes) may move the mesh's boundary.
//!
//! The commit frees the old slots (last freed, first used again), places the new tetrahedra and
//! joins every face to its neighbour: another new tetrahedron, the one outside the old region
//! across the same face, or — for an open cavity — whatever live tetrahedron holds it turned
//! the other way.

use crate::predicates::orient_sign;
use crate::tetmesh::{face, reversed, rotated, Tet, TetMesh};

/// Whether a cavity keeps its region's boundary.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Seal {
    /// The new tetrahedra fill exactly the region of the old ones.
    Closed,
    /// The mesh's boundary may move: tetrahedra added against it or holes opened in it.
    Open,
}

/// A local change of a [`TetMesh`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Cavity {
    /// The tetrahedra taken out.
    pub old: Vec<Tet>,
    /// The tetrahedra put in, on the mesh's nodes.
    pub new: Vec<[u32; 4]>,
    /// Whether the region's boundary is kept.
    pub seal: Seal,
}

/// Why a cavity was refused (nothing changed).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CavityError {
    /// A tetrahedron to take out is not live, or is named twice.
    #[error("{0:?} is not a live tetrahedron, or is named twice")]
    NotLive(Tet),
    /// A new tetrahedron is flat, inverted or repeats a node.
    #[error("the new tetrahedron {0:?} is not positive")]
    NotPositive([u32; 4]),
    /// A face would be held twice from the same side.
    #[error("face {0:?} would be held twice from the same side")]
    Overlap([u32; 3]),
    /// A closed cavity's new tetrahedra do not have the old ones' boundary.
    #[error("the new tetrahedra do not fill the old ones' region (their boundaries differ)")]
    Unsealed,
}

impl Cavity {
    /// Replace `old` by `new` within the same region.
    pub fn closed(old: Vec<Tet>, new: Vec<[u32; 4]>) -> Cavity {
        Cavity { old, new, seal: Seal::Closed }
    }

    /// Take `old` out and put `new` in, the mesh's boundary moving.
    pub fn open(old: Vec<Tet>, new: Vec<[u32; 4]>) -> Cavity {
        Cavity { old, new, seal: Seal::Open }
    }
}

/// What a new tetrahedron's face is joined to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Partner {
    /// The k-th new tetrahedron.
    New(u32),
    /// A tetrahedron that stays.
    Kept(Tet),
    /// Nothing: the mesh's boundary.
    Nothing,
}

impl TetMesh {
    /// Check `cavity` against the mesh (see the module's list) and work out each new face's
    /// neighbour, in the order of `cavity.new` and [`crate::tetmesh::FACES`].
    fn plan(&self, cavity: &Cavity) -> Result<Vec<[Partner; 4]>, CavityError> {
        let mut old = cavity.old.clone();
        old.sort_unstable();
        if let Some(&t) = cavity.old.iter().find(|&&t| t.index() >= self.slots() || !self.is_live(t)) {
            return Err(CavityError::NotLive(t));
        }
        if let Some(w) = old.windows(2).find(|w| w[0] == w[1]) {
            return Err(CavityError::NotLive(w[0]));
        }
        let is_old = |t: Tet| old.binary_search(&t).is_ok();
        for &x in &cavity.new {
            let p = x.map(|v| &self.points[v as usize]);
            if (0..4).any(|i| x[i + 1..].contains(&x[i])) || orient_sign(p[0], p[1], p[2], p[3]) <= 0 {
                return Err(CavityError::NotPositive(x));
            }
        }
        // The old region's boundary: its faces turned into it, with the tetrahedron outside.
        let mut shell: Vec<([u32; 3], Option<Tet>)> = Vec::new();
        for &t in &cavity.old {
            let x = self.nodes(t);
            for (i, n) in self.neighbours(t).into_iter().enumerate() {
                if n.is_none_or(|n| !is_old(n)) {
                    shell.push((rotated(face(x, i)), n));
                }
            }
        }
        shell.sort_unstable();
        // The new faces, turned into their tetrahedra.
        let mut faces: Vec<([u32; 3], u32, u8)> = Vec::with_capacity(4 * cavity.new.len());
        for (k, &x) in cavity.new.iter().enumerate() {
            faces.extend((0..4).map(|i| (rotated(face(x, i)), k as u32, i as u8)));
        }
        faces.sort_unstable();
        if let Some(w) = faces.windows(2).find(|w| w[0].0 == w[1].0) {
            return Err(CavityError::Overlap(w[0].0));
        }
        let mut plan = vec![[Partner::Nothing; 4]; cavity.new.len()];
        let mut on_shell = 0usize;
        for &(f, k, i) in &faces {
            let back = rotated(reversed(f));
            let partner = if let Ok(j) = faces.binary_search_by(|e| e.0.cmp(&back)) {
                Partner::New(faces[j].1)
            } else if let Ok(j) = shell.binary_search_by(|e| e.0.cmp(&f)) {
                on_shell += 1;
                shell[j].1.map_or(Partner::Nothing, Partner::Kept)
            } else if cavity.seal == Seal::Closed {
                return Err(CavityError::Unsealed);
            } else {
                self.outside(f, &is_old)?
            };
            plan[k as usize][i as usize] = partner;
        }
        if cavity.seal == Seal::Closed && on_shell != shell.len() {
            return Err(CavityError::Unsealed);
        }
        Ok(plan)
    }

    /// The tetrahedron that stays and holds face f (turned into a new tetrahedron) from the
    /// other side, if any; an error when one holds it from the same side, or when the other
    /// side's tetrahedron already has a neighbour there.
    fn outside(&self, f: [u32; 3], is_old: &dyn Fn(Tet) -> bool) -> Result<Partner, CavityError> {
        let back = rotated(reversed(f));
        for &t in self.ball(f[0]) {
            if is_old(t) {
                continue;
            }
            let x = self.nodes(t);
            for i in 0..4 {
                let g = rotated(face(x, i));
                if g == f {
                    return Err(CavityError::Overlap(f));
                }
                if g == back {
                    return match self.neighbours(t)[i] {
                        Some(n) if !is_old(n) => Err(CavityError::Overlap(f)),
                        _ => Ok(Partner::Kept(t)),
                    };
                }
            }
        }
        Ok(Partner::Nothing)
    }

    /// Check `cavity` and, when it passes, make the change: returns the new tetrahedra's
    /// handles in the order of `cavity.new`. Refused, the mesh is unchanged.
    pub fn commit(&mut self, cavity: &Cavity) -> Result<Vec<Tet>, CavityError> {
        let plan = self.plan(cavity)?;
        for &t in &cavity.old {
            self.vacate(t);
        }
        let made: Vec<Tet> = cavity.new.iter().map(|&x| self.place(x)).collect();
        for (k, partners) in plan.iter().enumerate() {
            for (i, p) in partners.iter().enumerate() {
                match *p {
                    Partner::New(j) => self.link(made[k], i, Some(made[j as usize])),
                    Partner::Kept(n) => self.link(made[k], i, Some(n)),
                    Partner::Nothing => {}
                }
            }
        }
        Ok(made)
    }

    /// [`TetMesh::check`]: would `cavity` be committed?
    pub fn check(&self, cavity: &Cavity) -> Result<(), CavityError> {
        self.plan(cavity).map(|_| ())
    }
}
