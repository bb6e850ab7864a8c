//! The front's index by place: an octree of boxes that changes one box at a time.
//!
//! The front adds and removes a few faces at every step and asks for the faces near every step,
//! so its index must be cheap to change. An R-tree (`rstar`, with R* insertion) was half of the
//! front's time: choosing a subtree and reinserting on every insertion, condensing (or, lazily,
//! bulk loading again) on removal. Here a cell's place is fixed instead, as in a loose octree:
//!
//! * a box of extent e (its largest side) lives in the deepest cell, of side s, with s ≥ 2e
//!   (`SPREAD`), that holds the box's centre;
//! * each cell keeps the union of every box ever put below it (it only grows, so it stays a
//!   superset of what is there) and the number of boxes below it now;
//! * a query visits the cells whose union meets the query box and that hold something;
//! * a box is taken out of its cell's list in O(1) (swap with the last), and the counts on its
//!   path are lowered.
//!
//! Boxes too large for the cells below the root's first levels go to an R-tree (`rstar`)
//! instead (`FIRST_DEPTH`): near the root a cell would hold every large face of a region.
//!
//! The cells' places depend only on the root cube and the boxes, and a query returns the same
//! set whatever the history of additions and removals; [`BoxTree::near`]'s callers sort it.

use std::collections::HashMap;

use rstar::primitives::{GeomWithData, Rectangle};
use rstar::{RTree, AABB};

use crate::predicates::P;

/// No child.
const NONE: u32 = u32::MAX;

/// A box of extent e goes in the deepest cell of side at least SPREAD · e: a few front faces per
/// cell, scanned as a list, rather than a deeper tree of cells holding one or two. On
/// sphere-in-box a query visits 20 cells and scans 330 boxes for the 78 it finds at 2; 41 cells
/// and 170 boxes at 1; 12 cells and 920 boxes at 4; 7 and 2 700 at 8. 1, 2 and 4 took the same
/// time, within the machine's noise.
const SPREAD: f64 = 2.0;

/// Boxes that would live above this depth (extent more than the root's side / (2^depth ·
/// SPREAD)) go to an R-tree instead: a cell near the root would hold every large face of a
/// region and every query there would scan them all. On the wing–body with Mach-angle sources
/// stretched 20×, the symmetry plane's needles (6–17 long in a 48 root) sat in the root's cells
/// and the scans took 71 % of the run; an R-tree bounds them tightly. Isotropic grids have few
/// such faces (the far field's largest).
const FIRST_DEPTH: u32 = 3;

/// Deepest level of cells; a box smaller than the root's side / 2^MAX_DEPTH stays at this depth.
const MAX_DEPTH: u32 = 40;

#[derive(Clone, Debug)]
struct Cell<T> {
    /// Lowest corner of the cell.
    corner: P,
    /// Side of the cell.
    side: f64,
    /// The children, by octant (bit k set: the upper half along axis k).
    children: [u32; 8],
    /// The parent (NONE for the root).
    parent: u32,
    /// Union of every box ever put in this cell or below it.
    lo: P,
    hi: P,
    /// Boxes in this cell or below it now.
    count: u32,
    /// The boxes held in this cell, with their ids and data.
    items: Vec<Item<T>>,
}

/// A box held in a cell with its id and the caller's data (kept in the cell's list itself: a
/// query hands it over without going back to a table).
#[derive(Clone, Copy, Debug)]
struct Item<T> {
    lo: P,
    hi: P,
    id: u32,
    data: T,
}

impl<T> Cell<T> {
    fn new(corner: P, side: f64, parent: u32) -> Cell<T> {
        Cell {
            corner,
            side,
            children: [NONE; 8],
            parent,
            lo: [f64::INFINITY; 3],
            hi: [f64::NEG_INFINITY; 3],
            count: 0,
            items: Vec::new(),
        }
    }
}

/// An octree of axis-aligned boxes, each with an id (ids are small integers: the tree keeps a
/// table indexed by id) and a small datum `T` handed back by the queries.
#[derive(Clone, Debug)]
pub struct BoxTree<T> {
    cells: Vec<Cell<T>>,
    /// For each id: its cell and its position in the cell's list (NONE: not in the tree; BIG:
    /// in `big`).
    place: Vec<(u32, u32)>,
    /// The large boxes (see `FIRST_DEPTH`), with their items by id.
    big: RTree<GeomWithData<Rectangle<P>, u32>>,
    big_items: HashMap<u32, Item<T>>,
}

/// The cell of a box held in `big`.
const BIG: u32 = u32::MAX - 1;

impl<T: Copy> BoxTree<T> {
    /// An empty tree whose root is the cube of side `side` at `corner`. Boxes outside it are
    /// held (and found) all the same, in the root.
    pub fn new(corner: P, side: f64) -> BoxTree<T> {
        let side = if side > 0.0 && side.is_finite() { side } else { 1.0 };
        BoxTree {
            cells: vec![Cell::new(corner, side, NONE)],
            place: Vec::new(),
            big: RTree::new(),
            big_items: HashMap::new(),
        }
    }

    /// An empty tree whose root cube holds the points (widened by a tenth on each side).
    pub fn around(points: &[P]) -> BoxTree<T> {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in points {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        if points.is_empty() {
            return BoxTree::new([0.0; 3], 1.0);
        }
        let side = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max) * 1.2;
        let side = if side > 0.0 { side } else { 1.0 };
        BoxTree::new([0, 1, 2].map(|k| 0.5 * (lo[k] + hi[k]) - 0.5 * side), side)
    }

    /// Put box [lo, hi] in the tree under `id` (which must not be in it), with `data`.
    pub fn insert(&mut self, id: u32, lo: P, hi: P, data: T) {
        let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
        let centre = [0, 1, 2].map(|k| 0.5 * (lo[k] + hi[k]));
        let i = id as usize;
        if self.place.len() <= i {
            self.place.resize(i + 1, (NONE, NONE));
        }
        debug_assert_eq!(self.place[i].0, NONE, "box {id} is in the tree already");
        let first = self.cells[0].side / f64::from(1u32 << FIRST_DEPTH);
        if !(SPREAD * extent <= first) {
            self.big.insert(GeomWithData::new(Rectangle::from_corners(lo, hi), id));
            self.big_items.insert(id, Item { lo, hi, id, data });
            self.place[i] = (BIG, 0);
            return;
        }
        let mut c = 0u32;
        let mut depth = 0;
        loop {
            let cell = &mut self.cells[c as usize];
            cell.count += 1;
            for k in 0..3 {
                cell.lo[k] = cell.lo[k].min(lo[k]);
                cell.hi[k] = cell.hi[k].max(hi[k]);
            }
            let half = 0.5 * cell.side;
            // Go down while the child's side still covers the box and the centre is inside.
            let inside = (0..3).all(|k| centre[k] >= cell.corner[k] && centre[k] <= cell.corner[k] + cell.side);
            if depth >= MAX_DEPTH || !(SPREAD * extent <= half) || !inside {
                break;
            }
            let octant = (0..3).fold(0usize, |o, k| o | (((centre[k] >= cell.corner[k] + half) as usize) << k));
            let next = cell.children[octant];
            let next = if next == NONE {
                let corner = [0, 1, 2].map(|k| cell.corner[k] + if octant >> k & 1 == 1 { half } else { 0.0 });
                let n = self.cells.len() as u32;
                self.cells[c as usize].children[octant] = n;
                self.cells.push(Cell::new(corner, half, c));
                n
            } else {
                next
            };
            c = next;
            depth += 1;
        }
        let items = &mut self.cells[c as usize].items;
        self.place[i] = (c, items.len() as u32);
        items.push(Item { lo, hi, id, data });
    }

    /// Take box `id` out of the tree (if it is there).
    pub fn remove(&mut self, id: u32) {
        let Some(&(c, slot)) = self.place.get(id as usize) else { return };
        if c == NONE {
            return;
        }
        if c == BIG {
            let item = self.big_items.remove(&id).expect("a large box has its item");
            self.big.remove(&GeomWithData::new(Rectangle::from_corners(item.lo, item.hi), id));
            self.place[id as usize] = (NONE, NONE);
            return;
        }
        let items = &mut self.cells[c as usize].items;
        items.swap_remove(slot as usize);
        if let Some(moved) = items.get(slot as usize) {
            self.place[moved.id as usize].1 = slot;
        }
        self.place[id as usize] = (NONE, NONE);
        let mut c = c;
        while c != NONE {
            let cell = &mut self.cells[c as usize];
            cell.count -= 1;
            c = cell.parent;
        }
    }

    /// Append to `out` the ids of the boxes that meet [lo, hi] (closed boxes: touching counts),
    /// in no particular order.
    pub fn near(&self, lo: &P, hi: &P, out: &mut Vec<u32>) {
        self.visit(lo, hi, |id, _, _, _| out.push(id));
    }

    /// Call `f(id, lo, hi, data)` for every box that meets [lo, hi] (closed boxes: touching
    /// counts), in no particular order.
    pub fn visit(&self, lo: &P, hi: &P, mut f: impl FnMut(u32, &P, &P, &T)) {
        let meets = |a: &P, b: &P| (0..3).all(|k| a[k] <= hi[k] && b[k] >= lo[k]);
        if !self.big_items.is_empty() {
            for e in self.big.locate_in_envelope_intersecting(&AABB::from_corners(*lo, *hi)) {
                let i = &self.big_items[&e.data];
                f(i.id, &i.lo, &i.hi, &i.data);
            }
        }
        let root = &self.cells[0];
        if root.count == 0 || !meets(&root.lo, &root.hi) {
            return;
        }
        // Depth first: the stack holds at most 7 cells per level below the one popped, so a
        // fixed array does (no allocation per query).
        let mut stack = [0u32; 7 * MAX_DEPTH as usize + 8];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let c = stack[top];
            let cell = &self.cells[c as usize];
            for i in &cell.items {
                if meets(&i.lo, &i.hi) {
                    f(i.id, &i.lo, &i.hi, &i.data);
                }
            }
            for &n in &cell.children {
                if n != NONE {
                    let child = &self.cells[n as usize];
                    if child.count > 0 && meets(&child.lo, &child.hi) {
                        stack[top] = n;
                        top += 1;
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator (xorshift), so the test needs no crate.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// Boxes of sizes over four decades, some outside the root cube, added and removed in a
    /// random order: every query finds exactly the boxes a scan of the live ones finds.
    #[test]
    fn near_finds_what_a_scan_finds_through_additions_and_removals() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let mut tree = BoxTree::new([0.0; 3], 10.0);
        let mut data = Vec::new();
        let mut live: Vec<Option<(P, P)>> = Vec::new();
        let mut checked = 0;
        for round in 0..6000 {
            if rng.next() < 0.65 || live.iter().all(|b| b.is_none()) {
                // Sizes from 10⁻³ to 10, centres from −2 to 12 (outside the root now and then).
                let size = 10f64.powf(-3.0 + 4.0 * rng.next());
                let c = [0, 1, 2].map(|_| -2.0 + 14.0 * rng.next());
                let e = [0, 1, 2].map(|_| size * rng.next());
                let (lo, hi) = ([0, 1, 2].map(|k| c[k] - e[k]), [0, 1, 2].map(|k| c[k] + e[k]));
                tree.insert(live.len() as u32, lo, hi, 3 * live.len());
                live.push(Some((lo, hi)));
            } else {
                let i = (rng.next() * live.len() as f64) as usize;
                if live[i].take().is_some() {
                    tree.remove(i as u32);
                }
            }
            if round % 50 == 0 {
                let size = 10f64.powf(-2.0 + 3.0 * rng.next());
                let c = [0, 1, 2].map(|_| -1.0 + 12.0 * rng.next());
                let (lo, hi) = ([0, 1, 2].map(|k| c[k] - size), [0, 1, 2].map(|k| c[k] + size));
                let mut got = Vec::new();
                tree.near(&lo, &hi, &mut got);
                got.sort_unstable();
                // The data come back with their ids.
                data.clear();
                tree.visit(&lo, &hi, |id, _, _, &d| data.push((id, d)));
                data.sort_unstable();
                assert!(data.iter().map(|&(id, _)| id).eq(got.iter().copied()));
                assert!(data.iter().all(|&(id, d)| d == 3 * id as usize));
                let want: Vec<u32> = (0..live.len() as u32)
                    .filter(|&i| live[i as usize].is_some_and(|(a, b)| (0..3).all(|k| a[k] <= hi[k] && b[k] >= lo[k])))
                    .collect();
                checked += want.len();
                assert_eq!(got, want, "query {lo:?}–{hi:?} at round {round}");
            }
        }
        assert!(checked > 100, "the queries found too little to test: {checked}");
    }

    /// A box exactly touching the query counts, as for the front's closed boxes.
    #[test]
    fn touching_boxes_are_found() {
        let mut tree = BoxTree::new([0.0; 3], 4.0);
        tree.insert(7, [1.0, 1.0, 1.0], [2.0, 2.0, 2.0], ());
        let mut got = Vec::new();
        tree.near(&[2.0, 0.0, 0.0], &[3.0, 3.0, 3.0], &mut got);
        assert_eq!(got, vec![7]);
        got.clear();
        tree.near(&[2.0 + 1e-12, 0.0, 0.0], &[3.0, 3.0, 3.0], &mut got);
        assert!(got.is_empty());
        tree.remove(7);
        tree.near(&[0.0; 3], &[4.0; 3], &mut got);
        assert!(got.is_empty());
    }
}
