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

use crate::predicates::{orient_sign, P};
use crate::tetmesh::{face, reversed, rotated, Tet, TetMesh};

/// Whether a cavity keeps its region's boundary.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Seal {
    /// The new tetrahedra fill exactly the region of the old ones.
    Closed,
    /// The mesh's boundary may move: tetrahedra added against it or holes opened in it.
    Open,
    /// A closed cavity whose new tetrahedra are the old region's boundary faces, each joined to
    /// this node, in the order [`Cavity::star`] lists them (refine's `ref_cavity_replace`): a
    /// point inserted, a node moved or an edge split. Checked face for face against the
    /// boundary, without the general matching.
    Star(u32),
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

    /// Replace `old` by the tetrahedra that join `apex` to their region's boundary faces (each
    /// face turned into the region, so the new tetrahedron is [face, apex]), in the order of
    /// `old` and of [`crate::tetmesh::FACES`].
    pub fn star(mesh: &TetMesh, old: Vec<Tet>, apex: u32) -> Cavity {
        let mut sorted = old.clone();
        sorted.sort_unstable();
        let mut new = Vec::new();
        for &t in &old {
            let x = mesh.nodes(t);
            for (i, n) in mesh.neighbours(t).into_iter().enumerate() {
                if n.is_none_or(|n| sorted.binary_search(&n).is_err()) {
                    let f = face(x, i);
                    new.push([f[0], f[1], f[2], apex]);
                }
            }
        }
        Cavity { old, new, seal: Seal::Star(apex) }
    }
}

/// What a new tetrahedron's face is joined to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Partner {
    /// Face `.1` of the `.0`-th new tetrahedron.
    New(u32, u8),
    /// Face `.1` of a tetrahedron that stays.
    Kept(Tet, u8),
    /// Nothing: the mesh's boundary.
    Nothing,
}

/// The working lists of a cavity's check, kept between commits (no allocation per edit).
#[derive(Clone, Debug, Default)]
pub(crate) struct Scratch {
    /// `mark[t] == round`: slot t is in the cavity being checked.
    mark: Vec<u32>,
    round: u32,
    /// The old region's boundary faces, with what lies outside each.
    shell: Vec<([u32; 3], Partner)>,
    /// A star's new tetrahedra.
    star: Vec<[u32; 4]>,
    /// A star's apex faces whose partner is still to come: (edge a → b as a << 32 | b, new
    /// tetrahedron, face).
    open: Vec<(u64, u32, u8)>,
    /// The cavity's faces by key: the shell's, the new tetrahedra's, a star's apex faces.
    table: Table,
    plan: Vec<[Partner; 4]>,
}

impl Scratch {
    /// A new round of marks, for a mesh of `slots` slots (the marks cleared when the rounds wrap).
    fn next_round(&mut self, slots: usize) {
        self.round = self.round.wrapping_add(1);
        if self.round == 0 {
            self.mark.iter_mut().for_each(|m| *m = 0);
            self.table.clear();
            self.round = 1;
        }
        self.mark.resize(slots, 0);
    }
}

/// A scratch hash table of the cavity's faces: open addressing with linear probing,
/// at most half full, its entries of an older round empty — so a new round clears it.
#[derive(Clone, Debug, Default)]
struct Table {
    slots: Vec<Entry>,
    /// The part in use for this cavity: `mask + 1` slots (a power of two), so that a small
    /// cavity after a large one probes a small, cached part of the table.
    mask: usize,
}

#[derive(Clone, Copy, Debug)]
struct Entry {
    key: u128,
    round: u32,
    value: Partner,
}

/// A turned face's key: its nodes from the least (so one key for each turn).
#[inline]
fn face_key(f: [u32; 3]) -> u128 {
    let [a, b, c] = rotated(f).map(u128::from);
    a << 64 | b << 32 | c
}

/// The key of a face of the old region's boundary (apart from the new tetrahedra's keys).
const SHELL: u128 = 1 << 127;

impl Table {
    /// Room for `n` entries, at most half of the part in use.
    fn reserve(&mut self, n: usize) {
        let size = (2 * n).next_power_of_two().max(64);
        if self.slots.len() < size {
            self.slots.resize(size, Entry { key: 0, round: 0, value: Partner::Nothing });
        }
        self.mask = size - 1;
    }

    /// The entries of every round before `round` empty again (the rounds have wrapped).
    fn clear(&mut self) {
        self.slots.iter_mut().for_each(|e| e.round = 0);
    }

    /// The slot of `key` in this round, or the empty one where it would go.
    #[inline]
    fn find(&self, key: u128, round: u32) -> usize {
        let mask = self.mask;
        let h = (key as u64) ^ ((key >> 64) as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
        let mut i = (h.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 32) as usize & mask;
        while self.slots[i].round == round && self.slots[i].key != key {
            i = (i + 1) & mask;
        }
        i
    }

    /// The entry of `key` in this round.
    #[inline]
    fn get(&self, key: u128, round: u32) -> Option<Entry> {
        let e = self.slots[self.find(key, round)];
        (e.round == round).then_some(e)
    }

    /// Enter `key` with `value`: false, nothing changed, when it is there already.
    #[inline]
    fn insert(&mut self, key: u128, round: u32, value: Partner) -> bool {
        let i = self.find(key, round);
        if self.slots[i].round == round {
            return false;
        }
        self.slots[i] = Entry { key, round, value };
        true
    }
}

impl TetMesh {
    /// Check a cavity against the mesh (see the module's list) and work out each new face's
    /// neighbour into `s.plan`, in the order of the new tetrahedra and of
    /// [`crate::tetmesh::FACES`]. A star's new tetrahedra are its boundary's faces joined to the
    /// apex, worked out into `s.star` (and compared with `new` when it is given).
    fn plan(&self, old: &[Tet], new: Option<&[[u32; 4]]>, seal: Seal, s: &mut Scratch) -> Result<(), CavityError> {
        // Mark the old tetrahedra (a new round each time: no clearing).
        s.next_round(self.slots());
        for &t in old {
            if t.index() >= self.slots() || !self.is_live(t) || s.mark[t.index()] == s.round {
                return Err(CavityError::NotLive(t));
            }
            s.mark[t.index()] = s.round;
        }
        if let Seal::Star(apex) = seal {
            return self.plan_star(old, new, apex, s);
        }
        let new = new.unwrap_or_default();
        for &x in new {
            if !self.positive(x) {
                return Err(CavityError::NotPositive(x));
            }
        }
        let (mark, round) = (&s.mark, s.round);
        let is_old = |t: Tet| mark[t.index()] == round;
        // The old region's boundary: its faces turned into it, with the tetrahedron outside;
        // then the new faces, turned into their tetrahedra, none twice.
        s.table.reserve(4 * (old.len() + new.len()));
        let mut shell = 0usize;
        self.shell(old, mark, round, &mut s.shell);
        for &(f, outer) in &s.shell {
            s.table.insert(SHELL | face_key(f), round, outer);
            shell += 1;
        }
        for (k, &x) in new.iter().enumerate() {
            for i in 0..4 {
                let f = face(x, i);
                if !s.table.insert(face_key(f), round, Partner::New(k as u32, i as u8)) {
                    return Err(CavityError::Overlap(rotated(f)));
                }
            }
        }
        s.plan.clear();
        s.plan.resize(new.len(), [Partner::Nothing; 4]);
        let mut on_shell = 0usize;
        for (k, &x) in new.iter().enumerate() {
            for i in 0..4 {
                let f = face(x, i);
                let partner = if let Some(e) = s.table.get(face_key(reversed(f)), round) {
                    e.value
                } else if let Some(e) = s.table.get(SHELL | face_key(f), round) {
                    on_shell += 1;
                    e.value
                } else if seal == Seal::Closed || !self.balls {
                    // (An open cavity is checked against the mesh through its balls.)
                    return Err(CavityError::Unsealed);
                } else {
                    self.outside(rotated(f), &is_old)?
                };
                s.plan[k][i] = partner;
            }
        }
        if seal == Seal::Closed && on_shell != shell {
            return Err(CavityError::Unsealed);
        }
        Ok(())
    }

    /// [`TetMesh::plan`] of a [`Seal::Star`] cavity: the k-th new tetrahedron is the k-th
    /// boundary face of the old region joined to the apex (its face 3 is that face, joined to
    /// the tetrahedron outside), and its three faces through the apex pair with those of the
    /// boundary faces across each edge — every edge met twice, turned opposite ways.
    fn plan_star(&self, old: &[Tet], new: Option<&[[u32; 4]]>, apex: u32, s: &mut Scratch) -> Result<(), CavityError> {
        self.shell(old, &s.mark, s.round, &mut s.shell);
        self.plan_cone(new, apex, s)
    }

    /// The rest of [`TetMesh::plan_star`] once `s.shell` holds the region's boundary: the cone
    /// of the apex over it, checked positive and closed.
    fn plan_cone(&self, new: Option<&[[u32; 4]]>, apex: u32, s: &mut Scratch) -> Result<(), CavityError> {
        s.plan.clear();
        s.star.clear();
        for (k, &(f, outer)) in s.shell.iter().enumerate() {
            let x = [f[0], f[1], f[2], apex];
            if new.is_some_and(|n| n.get(k) != Some(&x)) {
                return Err(CavityError::Unsealed);
            }
            if !self.positive(x) {
                return Err(CavityError::NotPositive(x));
            }
            s.star.push(x);
            s.plan.push([Partner::Nothing, Partner::Nothing, Partner::Nothing, outer]);
        }
        if new.is_some_and(|n| n.len() != s.star.len()) {
            return Err(CavityError::Unsealed);
        }
        // The faces through the apex by their edge on the boundary: face i of [a, b, c, apex]
        // (i < 3) holds the edge of the other two base nodes, turned b → c; its partner holds
        // the same edge turned c → b. On a closed, consistently turned boundary every edge is
        // met once each way: an edge met twice the same way, or left open, is refused. (An edge
        // met four times — the region pinched there — is not left to this pairing: no apex lies
        // inside all four faces, so a cone over them was refused as not positive.) The open
        // edges are few at a time, as the boundary comes in the walk's order: a short list.
        s.open.clear();
        for (k, x) in s.star.iter().enumerate() {
            for i in 0..3 {
                let (a, b) = (u64::from(x[(i + 1) % 3]), u64::from(x[(i + 2) % 3]));
                let (ab, ba) = (a << 32 | b, b << 32 | a);
                match s.open.iter().position(|e| e.0 == ba || e.0 == ab) {
                    Some(at) if s.open[at].0 == ba => {
                        let (_, l, j) = s.open.swap_remove(at);
                        s.plan[k][i] = Partner::New(l, j);
                        s.plan[l as usize][j as usize] = Partner::New(k as u32, i as u8);
                    }
                    Some(_) => return Err(CavityError::Unsealed),
                    None => s.open.push((ab, k as u32, i as u8)),
                }
            }
        }
        if !s.open.is_empty() {
            return Err(CavityError::Unsealed);
        }
        Ok(())
    }

    /// The boundary of the region of `old` (marked `round` in `mark`) into `out`: each face
    /// turned into it, with what lies outside — the mesh's boundary or a face of a tetrahedron
    /// that stays — in the order of `old` and of [`crate::tetmesh::FACES`].
    fn shell(&self, old: &[Tet], mark: &[u32], round: u32, out: &mut Vec<([u32; 3], Partner)>) {
        out.clear();
        for &t in old {
            let x = self.nodes(t);
            let across = self.neighbours(t);
            for (i, n) in across.into_iter().enumerate() {
                let outer = match n {
                    None => Partner::Nothing,
                    Some(n) if mark[n.index()] == round => continue,
                    Some(n) => Partner::Kept(n, self.face_slot(n, face(x, i))),
                };
                out.push((face(x, i), outer));
            }
        }
    }

    /// The slot in tetrahedron n of its face on the nodes of f: the one opposite its node off f
    /// (read from its nodes, which a cavity's search has just looked at).
    #[inline]
    fn face_slot(&self, n: Tet, f: [u32; 3]) -> u8 {
        let y = self.nodes(n);
        (0..4).find(|&j| !f.contains(&y[j])).expect("neighbours share a face") as u8
    }

    /// The tetrahedron that stays and holds face f (turned into a new tetrahedron) from the
    /// other side, if any; an error when one holds it from the same side, or when the other
    /// side's tetrahedron already has a neighbour there.
    fn outside(&self, f: [u32; 3], is_old: &dyn Fn(Tet) -> bool) -> Result<Partner, CavityError> {
        // The face's tetrahedra are in the ball of each of its nodes: search the smallest (a new
        // node's, when the face has one).
        let v = *f.iter().min_by_key(|&&v| self.ball(v).len()).expect("three nodes");
        for &t in self.ball(v) {
            let x = self.nodes(t);
            if !f.iter().all(|u| x.contains(u)) || is_old(t) {
                continue;
            }
            // t holds f's nodes: its face opposite the fourth, turned one way or the other.
            let i = (0..4).find(|&i| !f.contains(&x[i])).expect("four distinct nodes");
            if rotated(face(x, i)) == f {
                return Err(CavityError::Overlap(f));
            }
            return match self.neighbours(t)[i] {
                Some(n) if !is_old(n) => Err(CavityError::Overlap(f)),
                _ => Ok(Partner::Kept(t, i as u8)),
            };
        }
        Ok(Partner::Nothing)
    }

    /// Check `cavity` and, when it passes, make the change: returns the new tetrahedra's
    /// handles in the order of `cavity.new`. Refused, the mesh is unchanged.
    pub fn commit(&mut self, cavity: &Cavity) -> Result<Vec<Tet>, CavityError> {
        let mut made = Vec::new();
        self.edit(&cavity.old, Some(&cavity.new), cavity.seal, &mut made).map(|()| made)
    }

    /// [`TetMesh::commit`] of the cavity `old` → `new` sealed `seal`, given as
    /// borrowed lists: the new tetrahedra's handles go into `made`, in the order of `new` (an
    /// operator's tries with no allocation per edit).
    pub fn commit_lists(
        &mut self,
        old: &[Tet],
        new: &[[u32; 4]],
        seal: Seal,
        made: &mut Vec<Tet>,
    ) -> Result<(), CavityError> {
        self.edit(old, Some(new), seal, made)
    }

    /// Commit the star cavity of `old` and `apex` ([`Cavity::star`]) without listing its new
    /// tetrahedra first: they are worked out from the boundary as it is checked (an insertion's
    /// one pass over the cavity's faces). Their handles go into `made`, in the boundary's order.
    pub fn commit_star(&mut self, old: &[Tet], apex: u32, made: &mut Vec<Tet>) -> Result<(), CavityError> {
        self.edit(old, None, Seal::Star(apex), made)
    }

    /// Plan, then change: the old slots freed, the new tetrahedra placed and joined.
    fn edit(
        &mut self,
        old: &[Tet],
        new: Option<&[[u32; 4]]>,
        seal: Seal,
        made: &mut Vec<Tet>,
    ) -> Result<(), CavityError> {
        made.clear();
        let mut s = std::mem::take(&mut self.scratch);
        let planned = self.plan(old, new, seal, &mut s);
        if planned.is_ok() {
            let new = if matches!(seal, Seal::Star(_)) { &s.star } else { new.unwrap_or_default() };
            self.change(old, new, seal, &s.plan, made);
        }
        self.scratch = s;
        planned
    }

    /// The change of a planned cavity: the old slots freed, the new tetrahedra placed and
    /// joined as `plan` says.
    fn change(&mut self, old: &[Tet], new: &[[u32; 4]], seal: Seal, plan: &[[Partner; 4]], made: &mut Vec<Tet>) {
        for &t in old {
            self.vacate(t, seal == Seal::Open);
        }
        made.extend(new.iter().map(|&x| self.place(x)));
        for (k, partners) in plan.iter().enumerate() {
            for (i, p) in partners.iter().enumerate() {
                match *p {
                    Partner::New(j, f) => self.join(made[k], i, made[j as usize], f as usize),
                    Partner::Kept(n, f) => self.join(made[k], i, n, f as usize),
                    Partner::Nothing => {}
                }
            }
        }
    }

    /// Grow the star cavity of `apex` from `seed` and commit it: seed and the tetrahedra reached
    /// from it across faces, each taken when `joins` holds for it, go into `old` in
    /// the order they are reached; the region's boundary is gathered in the same walk (a
    /// Bowyer–Watson insertion's one pass, refine's `ref_cavity_form_insert`), then checked and
    /// committed as [`TetMesh::commit_star`] does. The new tetrahedra's handles go into `made`.
    pub fn grow_star(
        &mut self,
        seed: Tet,
        apex: u32,
        mut joins: impl FnMut(&TetMesh, Tet) -> bool,
        old: &mut Vec<Tet>,
        made: &mut Vec<Tet>,
    ) -> Result<(), CavityError> {
        old.clear();
        made.clear();
        if seed.index() >= self.slots() || !self.is_live(seed) {
            return Err(CavityError::NotLive(seed));
        }
        let mut s = std::mem::take(&mut self.scratch);
        s.next_round(self.slots());
        s.mark[seed.index()] = s.round;
        old.push(seed);
        s.shell.clear();
        let mut k = 0;
        while k < old.len() {
            let t = old[k];
            k += 1;
            let x = self.nodes(t);
            for (i, n) in self.neighbours(t).into_iter().enumerate() {
                let outer = match n {
                    None => Partner::Nothing,
                    Some(n) if s.mark[n.index()] == s.round => continue,
                    Some(n) if joins(self, n) => {
                        s.mark[n.index()] = s.round;
                        old.push(n);
                        continue;
                    }
                    Some(n) => Partner::Kept(n, self.face_slot(n, face(x, i))),
                };
                s.shell.push((face(x, i), outer));
            }
        }
        let planned = self.plan_cone(None, apex, &mut s);
        if planned.is_ok() {
            self.change(old, &s.star, Seal::Star(apex), &s.plan, made);
        }
        self.scratch = s;
        planned
    }

    /// Move node v to x, the tetrahedra unchanged: checked as the star of v's ball from x
    /// would be (every tetrahedron of the ball positive with v at x, on the exact sign), and
    /// refused with v left where it was. Smoothing's one edit.
    pub fn move_node(&mut self, v: u32, x: P) -> Result<(), CavityError> {
        let home = std::mem::replace(&mut self.points[v as usize], x);
        let folded = self.ball(v).iter().map(|&t| self.nodes(t)).find(|&n| !self.positive(n));
        match folded {
            Some(n) => {
                self.points[v as usize] = home;
                Err(CavityError::NotPositive(n))
            }
            None => Ok(()),
        }
    }

    /// Four distinct nodes of positive orientation (exact).
    #[inline]
    fn positive(&self, x: [u32; 4]) -> bool {
        let p = x.map(|v| &self.points[v as usize]);
        !(0..4).any(|i| x[i + 1..].contains(&x[i])) && orient_sign(p[0], p[1], p[2], p[3]) > 0
    }

    /// [`TetMesh::commit`] without the change: would `cavity` be committed?
    pub fn check(&self, cavity: &Cavity) -> Result<(), CavityError> {
        self.plan(&cavity.old, Some(&cavity.new), cavity.seal, &mut Scratch::default())
    }
}
