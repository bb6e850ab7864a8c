//! The mesh floor on hand-built meshes: neighbours and balls as built, the cavity edit's checks
//! (each refusal leaves the mesh as it was), slots used again, sub-meshes, and the validator
//! catching what it must.

use volume::cavity::{Cavity, CavityError};
use volume::predicates::P;
use volume::tetmesh::{turned_positive, Tet, TetMesh};

/// Triangle a b c in z = 0 (a, b, c = nodes 0, 1, 2), d above (3) and e below (4), at heights h.
fn bipyramid(h: f64) -> Vec<P> {
    let s = 3f64.sqrt() / 2.0;
    vec![[1.0, 0.0, 0.0], [-0.5, s, 0.0], [-0.5, -s, 0.0], [0.0, 0.0, h], [0.0, 0.0, -h]]
}

fn positive(p: &[P], t: [u32; 4]) -> [u32; 4] {
    turned_positive(p, t)
}

fn volume(m: &TetMesh) -> f64 {
    m.volume()
}

fn boundary(m: &TetMesh) -> Vec<[u32; 3]> {
    m.boundary()
}

fn two_tets() -> TetMesh {
    let p = bipyramid(0.8);
    let tets = [positive(&p, [0, 1, 2, 3]), positive(&p, [0, 1, 2, 4])];
    TetMesh::new(p, &tets)
}

#[test]
fn a_mesh_knows_its_neighbours_and_balls() {
    let m = two_tets();
    m.validate().unwrap();
    let (t0, t1) = (Tet::new(0), Tet::new(1));
    // They meet across the face opposite d in one and e in the other.
    let i0 = m.nodes(t0).iter().position(|&v| v == 3).unwrap();
    let i1 = m.nodes(t1).iter().position(|&v| v == 4).unwrap();
    assert_eq!(m.neighbours(t0)[i0], Some(t1));
    assert_eq!(m.neighbours(t1)[i1], Some(t0));
    assert_eq!(m.neighbours(t0).iter().flatten().count(), 1);
    assert_eq!(m.ball(0), &[t0, t1]);
    assert_eq!(m.ball(3), &[t0]);
    assert_eq!(m.around(0, 1), vec![t0, t1]);
    assert_eq!(boundary(&m).len(), 6);
}

/// The 2-3 swap as a closed cavity: the same region and boundary, three tetrahedra about d–e.
#[test]
fn a_closed_cavity_re_triangulates_the_same_region() {
    let mut m = two_tets();
    let (v0, b0) = (volume(&m), boundary(&m));
    let p = m.points.clone();
    let new = vec![positive(&p, [0, 1, 3, 4]), positive(&p, [1, 2, 3, 4]), positive(&p, [2, 0, 3, 4])];
    let made = m.commit(&Cavity::closed(vec![Tet::new(0), Tet::new(1)], new)).unwrap();
    assert_eq!(made.len(), 3);
    m.validate().unwrap();
    assert_eq!(m.live_count(), 3);
    assert!((volume(&m) - v0).abs() < 1e-12);
    assert_eq!(boundary(&m), b0);
    // The last slot freed is used first; the third is new.
    assert_eq!(made, vec![Tet::new(1), Tet::new(0), Tet::new(2)]);
    assert_eq!((m.generation(Tet::new(0)), m.generation(Tet::new(2))), (1, 1));
    assert_eq!(m.around(3, 4).len(), 3);
}

#[test]
fn a_refused_cavity_changes_nothing() {
    let mut m = two_tets();
    let p = m.points.clone();
    let before = (m.tets(), boundary(&m));
    let both = vec![Tet::new(0), Tet::new(1)];
    // Two of the three: a hole in the region.
    let short = vec![positive(&p, [0, 1, 3, 4]), positive(&p, [1, 2, 3, 4])];
    assert_eq!(m.commit(&Cavity::closed(both.clone(), short)), Err(CavityError::Unsealed));
    // An inverted one.
    let x = positive(&p, [0, 1, 3, 4]);
    let turned = vec![[x[1], x[0], x[2], x[3]], positive(&p, [1, 2, 3, 4]), positive(&p, [2, 0, 3, 4])];
    assert!(matches!(m.commit(&Cavity::closed(both.clone(), turned)), Err(CavityError::NotPositive(_))));
    // A tetrahedron named twice, or one that is not there.
    let twice = Cavity::closed(vec![Tet::new(0), Tet::new(0)], Vec::new());
    assert_eq!(m.commit(&twice), Err(CavityError::NotLive(Tet::new(0))));
    assert!(matches!(m.check(&Cavity::open(vec![Tet::new(7)], Vec::new())), Err(CavityError::NotLive(_))));
    // An open cavity that would put a second tetrahedron on the same side of a face.
    let again = Cavity::open(Vec::new(), vec![positive(&p, [0, 1, 2, 3])]);
    assert!(matches!(m.commit(&again), Err(CavityError::Overlap(_))));
    assert_eq!((m.tets(), boundary(&m)), before);
    m.validate().unwrap();
}

/// The front's edits: a tetrahedron built on a boundary face joins it; taking it out opens the
/// face again.
#[test]
fn an_open_cavity_moves_the_boundary() {
    let p = bipyramid(0.8);
    let mut m = TetMesh::new(p.clone(), &[positive(&p, [0, 1, 2, 3])]);
    let made = m.commit(&Cavity::open(Vec::new(), vec![positive(&p, [0, 1, 2, 4])])).unwrap();
    m.validate().unwrap();
    assert_eq!(m.neighbours(made[0]).iter().flatten().collect::<Vec<_>>(), vec![&Tet::new(0)]);
    m.commit(&Cavity::open(vec![Tet::new(0)], Vec::new())).unwrap();
    m.validate().unwrap();
    assert_eq!(m.live_count(), 1);
    assert!(m.neighbours(made[0]).iter().all(Option::is_none));
    assert_eq!(m.ball(3), &[] as &[Tet]);
}

#[test]
fn the_validator_sees_an_inverted_tetrahedron() {
    let mut m = two_tets();
    m.points[3] = [0.0, 0.0, -0.1]; // d through the face it stands on
    let err = m.validate().unwrap_err();
    assert!(err.contains("not positive"), "{err}");
}

/// A sub-mesh holds its tetrahedra's nodes, the chosen ones first, and maps them back.
#[test]
fn a_sub_mesh_numbers_its_nodes_on_its_own() {
    let mut m = two_tets();
    let p = m.points.clone();
    m.commit(&Cavity::closed(
        vec![Tet::new(0), Tet::new(1)],
        vec![positive(&p, [0, 1, 3, 4]), positive(&p, [1, 2, 3, 4]), positive(&p, [2, 0, 3, 4])],
    ))
    .unwrap();
    let one = m.around(2, 0).into_iter().find(|&t| !m.nodes(t).contains(&1)).unwrap();
    let sub = m.extract(&[one], |v| v == 4);
    sub.mesh.validate().unwrap();
    assert_eq!(sub.held, 1);
    assert_eq!(sub.global, vec![4, 0, 2, 3]);
    let back: Vec<u32> = sub.mesh.nodes(Tet::new(0)).map(|l| sub.global[l as usize]).to_vec();
    let mut want = m.nodes(one).to_vec();
    let mut got = back.clone();
    want.sort_unstable();
    got.sort_unstable();
    assert_eq!(got, want);
}

#[test]
fn unused_nodes_are_dropped_in_order() {
    let mut m = two_tets();
    let extra = m.add_node([5.0, 5.0, 5.0]);
    assert_eq!(extra, 5);
    m.commit(&Cavity::open(vec![Tet::new(0)], Vec::new())).unwrap();
    // Node 3 (d) is now unused, as is the extra one; node 1 is kept whatever.
    let map = m.compact_nodes(2);
    assert_eq!(map, vec![Some(0), Some(1), Some(2), None, Some(3), None]);
    m.validate().unwrap();
    assert_eq!(m.node_count(), 4);
}

/// A point inside the region coned to its boundary (the Delaunay insertion's and the split's
/// form); from outside the region's kernel the cone has inverted tetrahedra and is refused.
#[test]
fn a_star_cavity_cones_the_boundary_from_a_node() {
    let mut m = two_tets();
    let (v0, b0) = (volume(&m), boundary(&m));
    let inside = m.add_node([0.1, 0.05, 0.2]);
    let star = Cavity::star(&m, vec![Tet::new(0), Tet::new(1)], inside);
    assert_eq!(star.new.len(), 6);
    m.commit(&star).unwrap();
    m.validate().unwrap();
    assert!((volume(&m) - v0).abs() < 1e-12);
    assert_eq!(boundary(&m), b0);
    assert_eq!(m.ball(inside).len(), 6);
    let outside = m.add_node([0.0, 0.0, 2.0]);
    let all: Vec<Tet> = m.live().collect();
    let star = Cavity::star(&m, all, outside);
    assert!(matches!(m.commit(&star), Err(CavityError::NotPositive(_))));
    // A star whose tetrahedra are not its region's boundary coned is refused as unsealed.
    let mut wrong = Cavity::star(&m, m.ball(inside).to_vec(), inside);
    wrong.new.swap(0, 1);
    assert!(m.check(&wrong).is_err());
    m.validate().unwrap();
}

/// A mesh in order (the front's) puts every new tetrahedron in a new slot: the slots keep the
/// order the tetrahedra were made, the freed ones stay empty.
#[test]
fn a_mesh_in_order_does_not_reuse_slots() {
    let p = bipyramid(0.8);
    let mut m = TetMesh::new(p.clone(), &[positive(&p, [0, 1, 2, 3])]).in_order();
    m.commit(&Cavity::open(vec![Tet::new(0)], Vec::new())).unwrap();
    let made = m.commit(&Cavity::open(Vec::new(), vec![positive(&p, [0, 1, 2, 4])])).unwrap();
    assert_eq!(made, vec![Tet::new(1)]);
    assert_eq!((m.slots(), m.live_count()), (2, 1));
    m.validate().unwrap();
}

/// Two unit cubes side by side, each cut into the six tetrahedra about its main diagonal
/// (Kuhn's): 12 nodes, 12 tetrahedra, the cubes meeting in two triangles.
fn two_cubes() -> (Vec<P>, Vec<[u32; 4]>) {
    let node = |x: u32, y: u32, z: u32| x + 3 * (y + 2 * z);
    let p: Vec<P> = (0..12).map(|v| [(v % 3) as f64, ((v / 3) % 2) as f64, (v / 6) as f64]).collect();
    let mut tets = Vec::new();
    for cx in 0..2 {
        // The paths from corner 000 to 111 by unit steps, one tetrahedron each.
        for order in [[0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]] {
            let mut c = [cx, 0, 0];
            let mut t = vec![node(c[0], c[1], c[2])];
            for axis in order {
                c[axis] += 1;
                t.push(node(c[0], c[1], c[2]));
            }
            tets.push(positive(&p, [t[0], t[1], t[2], t[3]]));
        }
    }
    (p, tets)
}

/// The halves of a mesh, each numbered on its own, merged again are the mesh built whole: the
/// same tetrahedra in the same slots, the same neighbours (across the cubes' common face too)
/// and balls.
#[test]
fn merged_parts_are_the_mesh_built_whole() {
    let (p, tets) = two_cubes();
    let whole = TetMesh::new(p.clone(), &tets);
    whole.validate().unwrap();
    assert!((volume(&whole) - 2.0).abs() < 1e-12);
    assert_eq!(boundary(&whole).len(), 20);
    let halves: Vec<_> = [0..6, 6..12]
        .map(|r| whole.extract(&r.map(Tet::new).collect::<Vec<_>>(), |v| v % 3 == 1))
        .into_iter()
        .collect();
    // Each half is a cube alone: 12 boundary triangles, its common face among them.
    for h in &halves {
        h.mesh.validate().unwrap();
        assert_eq!(boundary(&h.mesh).len(), 12);
    }
    let parts: Vec<(&TetMesh, &[u32])> = halves.iter().map(|h| (&h.mesh, h.global.as_slice())).collect();
    let merged = TetMesh::merge(p, &parts);
    merged.validate().unwrap();
    assert_eq!(merged.live_count(), 12);
    for t in (0..12).map(Tet::new) {
        assert_eq!(merged.nodes(t), whole.nodes(t));
        assert_eq!(merged.neighbours(t), whole.neighbours(t));
    }
    for v in 0..12 {
        assert_eq!(merged.ball(v), whole.ball(v));
    }
    assert_eq!(boundary(&merged), boundary(&whole));
}

/// A star committed from its region and apex alone is the star listed first: the same
/// tetrahedra in the same slots, the same neighbours; from outside its region it is refused
/// and the mesh is left as it was.
#[test]
fn a_star_committed_from_its_boundary_is_the_listed_star() {
    let (p, tets) = two_cubes();
    let mut listed = TetMesh::new(p.clone(), &tets);
    let mut derived = TetMesh::new(p, &tets);
    let centre = [0.55, 0.45, 0.5];
    let (a, b) = (listed.add_node(centre), derived.add_node(centre));
    let old: Vec<Tet> = (0..6).map(Tet::new).collect();
    let star = Cavity::star(&listed, old.clone(), a);
    let made_listed = listed.commit(&star).unwrap();
    let mut made = Vec::new();
    derived.commit_star(&old, b, &mut made).unwrap();
    assert_eq!(made, made_listed);
    derived.validate().unwrap();
    assert_eq!(derived.live_count(), 6 + 12);
    for t in derived.live() {
        assert_eq!(derived.nodes(t), listed.nodes(t));
        assert_eq!(derived.neighbours(t), listed.neighbours(t));
    }
    assert!((volume(&derived) - 2.0).abs() < 1e-12);
    // The second cube's tetrahedra do not see a node in the first cube from inside.
    let before = (derived.tets(), derived.boundary());
    let second: Vec<Tet> = derived.live().filter(|&t| !derived.nodes(t).contains(&b)).collect();
    assert!(matches!(derived.commit_star(&second, b, &mut made), Err(CavityError::NotPositive(_))));
    assert_eq!((derived.tets(), derived.boundary()), before);
    derived.validate().unwrap();
}

/// A star grown from a seed takes exactly the tetrahedra reached through those that join (the
/// first cube's six, not the second's, which meet them across a face) and commits the same
/// star as the cavity listed whole; grown where the cone would fold, it is refused and the
/// mesh is left as it was.
#[test]
fn a_star_grown_from_a_seed_is_the_listed_star() {
    let (p, tets) = two_cubes();
    let mut listed = TetMesh::new(p.clone(), &tets);
    let mut grown = TetMesh::new(p, &tets);
    let centre = [0.55, 0.45, 0.5];
    let (a, b) = (listed.add_node(centre), grown.add_node(centre));
    let first_cube = |m: &TetMesh, t: Tet| m.nodes(t).iter().all(|&v| v % 3 != 2);
    let made_listed = listed.commit(&Cavity::star(&listed, (0..6).map(Tet::new).collect(), a)).unwrap();
    let (mut old, mut made) = (Vec::new(), Vec::new());
    grown.grow_star(Tet::new(0), b, first_cube, &mut old, &mut made).unwrap();
    let mut taken = old.clone();
    taken.sort_unstable();
    assert_eq!(taken, (0..6).map(Tet::new).collect::<Vec<_>>());
    assert_eq!(made.len(), 12);
    grown.validate().unwrap();
    let mut sorted = made.clone();
    sorted.sort_unstable();
    let mut sorted_listed = made_listed.clone();
    sorted_listed.sort_unstable();
    assert_eq!(sorted, sorted_listed);
    let nodes = |m: &TetMesh| {
        let mut x: Vec<[u32; 4]> = m.live().map(|t| m.nodes(t)).collect();
        x.sort_unstable();
        x
    };
    assert_eq!(nodes(&grown), nodes(&listed));
    assert!((volume(&grown) - 2.0).abs() < 1e-12);
    // The second cube grown from one of its tetrahedra, coned from the node inside the first:
    // its faces towards the first cube turn away from that node.
    let before = (grown.tets(), grown.boundary());
    let seed = grown.live().find(|&t| grown.nodes(t).iter().any(|&v| v % 3 == 2)).unwrap();
    let second = |m: &TetMesh, t: Tet| !m.nodes(t).contains(&b);
    assert!(matches!(grown.grow_star(seed, b, second, &mut old, &mut made), Err(CavityError::NotPositive(_))));
    assert_eq!((grown.tets(), grown.boundary()), before);
    grown.validate().unwrap();
}

/// A node moved within its ball's kernel is moved; moved through a face of its ball (the apex
/// of the bipyramid below the middle triangle) it is refused and left where it was.
#[test]
fn a_node_moves_only_where_its_ball_stays_positive() {
    let mut m = two_tets();
    let before = m.tets();
    m.move_node(3, [0.1, 0.0, 0.3]).unwrap();
    assert_eq!(m.points[3], [0.1, 0.0, 0.3]);
    assert_eq!(m.tets(), before);
    m.validate().unwrap();
    // Volume of the bipyramid: (1/3)·(3√3/4)·(0.3 + 0.8).
    assert!((volume(&m) - 3f64.sqrt() / 4.0 * 1.1).abs() < 1e-12);
    assert!(matches!(m.move_node(3, [0.0, 0.0, -0.2]), Err(CavityError::NotPositive(_))));
    assert_eq!(m.points[3], [0.1, 0.0, 0.3]);
    m.validate().unwrap();
}
