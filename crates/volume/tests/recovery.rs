//! The closure by recovery ([`volume::recovery`]): closed surfaces filled by the Delaunay
//! kernel with their faces recovered, each checked against what it must be — every tetrahedron
//! positive on the exact sign, the filling's boundary exactly the given faces, and its volume the
//! one the faces enclose (the divergence theorem over the faces, computed apart).

use std::collections::HashMap;

use volume::predicates::{orient, orient_sign, P};
use volume::recovery::{fill, split_edge, Filling, RecoveryOptions, Split};
use volume::tetmesh::rotated;

/// The region's volume from its faces (turned into it): −Σ a·(b × c)/6.
fn enclosed(p: &[P], faces: &[[u32; 3]]) -> f64 {
    -faces
        .iter()
        .map(|f| {
            let [a, b, c] = f.map(|v| p[v as usize]);
            let bc = [b[1] * c[2] - b[2] * c[1], b[2] * c[0] - b[0] * c[2], b[0] * c[1] - b[1] * c[0]];
            a[0] * bc[0] + a[1] * bc[1] + a[2] * bc[2]
        })
        .sum::<f64>()
        / 6.0
}

/// The part's faces with the filling's splits made, in order.
fn split(faces: &[[u32; 3]], splits: &[Split]) -> Vec<[u32; 3]> {
    let mut faces = faces.to_vec();
    for s in splits {
        match *s {
            Split::Edge { ends: [a, b], node } => faces = split_edge(&faces, a, b, node),
            Split::Face { nodes: [a, b, c], node } => {
                let k = faces.iter().position(|&f| rotated(f) == rotated([a, b, c])).expect("a face of the part");
                faces.swap_remove(k);
                faces.extend([[a, b, node], [b, c, node], [c, a, node]]);
            }
        }
    }
    faces
}

/// The filling is valid for the part `faces` on `p`: every tetrahedron positive, no face held
/// twice from one side, the boundary the part's faces (split as the filling says). Returns its
/// volume.
fn check(p: &[P], faces: &[[u32; 3]], filling: &Filling) -> f64 {
    let at = |v: u32| if (v as usize) < p.len() { p[v as usize] } else { filling.steiner[v as usize - p.len()] };
    let mut volume = 0.0;
    // Each face turned into its tetrahedron ([a, b, c] of [a, b, c, d] has d on its positive side).
    let mut held: HashMap<[u32; 3], usize> = HashMap::new();
    for t in &filling.tets {
        let q = t.map(at);
        assert!(orient_sign(&q[0], &q[1], &q[2], &q[3]) > 0, "{t:?} is not positive");
        volume += orient(&q[0], &q[1], &q[2], &q[3]) / 6.0;
        let [a, b, c, d] = *t;
        for f in [[a, b, c], [a, d, b], [a, c, d], [b, d, c]] {
            *held.entry(rotated(f)).or_default() += 1;
        }
    }
    assert!(held.values().all(|&n| n == 1), "a face is held twice from the same side");
    let boundary: Vec<[u32; 3]> =
        held.keys().copied().filter(|&[a, b, c]| !held.contains_key(&rotated([a, c, b]))).collect();
    let mut want: Vec<[u32; 3]> = split(faces, &filling.splits).iter().map(|&f| rotated(f)).collect();
    let mut got = boundary;
    want.sort_unstable();
    got.sort_unstable();
    assert_eq!(got, want, "the filling's boundary is the part's faces");
    volume
}

/// Fill with splits allowed (`split`) or not, and check the filling: its volume is the region's.
fn fills_with(p: &[P], faces: &[[u32; 3]], split: bool) -> Filling {
    let may_split = move |_: &[u32]| split;
    let filling = fill(p, faces, &may_split, &RecoveryOptions::default()).expect("filled");
    if !split {
        assert!(filling.splits.is_empty());
    }
    let volume = check(p, faces, &filling);
    // The splits move the boundary by rounding only.
    let want = enclosed(p, faces);
    assert!((volume - want).abs() <= 1e-12 * want.abs(), "volume {volume} against {want}");
    filling
}

fn fills(p: &[P], faces: &[[u32; 3]]) -> Filling {
    fills_with(p, faces, false)
}

/// The lattice box [0, 1] × [0, t] × [0, 1] of n × 1 × n cells, its boundary squares split in
/// two: outward normals, or turned into the box when `inward`.
fn lattice_box(n: u32, t: f64, inward: bool) -> (Vec<P>, Vec<[u32; 3]>) {
    let id = |i: u32, j: u32, k: u32| (i * 2 + j) * (n + 1) + k;
    let mut p = Vec::new();
    for i in 0..=n {
        for j in 0..=1 {
            for k in 0..=n {
                p.push([f64::from(i) / f64::from(n), f64::from(j) * t, f64::from(k) / f64::from(n)]);
            }
        }
    }
    let mut faces = Vec::new();
    // The quads below are listed turned into the box.
    let mut quad = |q: [u32; 4], keep: bool| {
        let [a, b, c, d] = if keep { q } else { [q[0], q[3], q[2], q[1]] };
        faces.push([a, b, c]);
        faces.push([a, c, d]);
    };
    for i in 0..n {
        for k in 0..n {
            // y = 0 (outward −y) and y = t.
            quad([id(i, 0, k), id(i, 0, k + 1), id(i + 1, 0, k + 1), id(i + 1, 0, k)], inward);
            quad([id(i, 1, k), id(i + 1, 1, k), id(i + 1, 1, k + 1), id(i, 1, k + 1)], inward);
        }
    }
    for k in 0..n {
        // x = 0 and x = 1: the thin strips.
        quad([id(0, 0, k), id(0, 1, k), id(0, 1, k + 1), id(0, 0, k + 1)], inward);
        quad([id(n, 0, k), id(n, 0, k + 1), id(n, 1, k + 1), id(n, 1, k)], inward);
    }
    for i in 0..n {
        // z = 0 and z = 1.
        quad([id(i, 0, 0), id(i + 1, 0, 0), id(i + 1, 1, 0), id(i, 1, 0)], inward);
        quad([id(i, 0, n), id(i, 1, n), id(i + 1, 1, n), id(i + 1, 0, n)], inward);
    }
    (p, faces)
}

#[test]
fn a_box_is_filled_with_its_faces_kept() {
    let (p, f) = lattice_box(3, 1.0, true);
    assert!((enclosed(&p, &f) - 1.0).abs() < 1e-14, "the box's faces are turned into it");
    fills(&p, &f);
}

#[test]
fn a_slab_of_needles_is_filled() {
    // Strips 1/6 long and 1e-4 wide: triangles of 0.07°, as a blunt base meshed coarsely.
    let (p, f) = lattice_box(6, 1e-4, true);
    fills(&p, &f);
}

#[test]
fn the_shell_between_two_boxes_is_filled() {
    let (mut p, mut f) = lattice_box(2, 1.0, true);
    for x in &mut p {
        *x = x.map(|c| 4.0 * c - 2.0);
    }
    let (q, g) = lattice_box(2, 1.0, false);
    let n = p.len() as u32;
    p.extend(q.iter().map(|x| x.map(|c| c * 0.8 - 0.4)));
    f.extend(g.iter().map(|t| t.map(|v| v + n)));
    let volume = enclosed(&p, &f);
    assert!((volume - (64.0 - 0.512)).abs() < 1e-12);
    fills(&p, &f);
}

#[test]
fn a_star_shaped_bumpy_sphere_is_filled() {
    // A geodesic sphere (the octahedron split four times) with a radius 1 + 0.35 sin 3φ cos 2θ.
    let mut p: Vec<P> = vec![[1., 0., 0.], [-1., 0., 0.], [0., 1., 0.], [0., -1., 0.], [0., 0., 1.], [0., 0., -1.]];
    let mut f: Vec<[u32; 3]> =
        vec![[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]];
    for _ in 0..4 {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut split = |a: u32, b: u32, p: &mut Vec<P>| {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                let m = [0, 1, 2].map(|k| 0.5 * (p[a as usize][k] + p[b as usize][k]));
                let r = (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]).sqrt();
                p.push(m.map(|c| c / r));
                p.len() as u32 - 1
            })
        };
        f = f
            .iter()
            .flat_map(|&[a, b, c]| {
                let (ab, bc, ca) = (split(a, b, &mut p), split(b, c, &mut p), split(c, a, &mut p));
                [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]
            })
            .collect();
    }
    for x in &mut p {
        let (theta, phi) = (x[2].acos(), x[1].atan2(x[0]));
        let r = 1.0 + 0.35 * (3.0 * phi).sin() * (2.0 * theta).cos();
        *x = x.map(|c| c * r);
    }
    // Outward as made: turned into the sphere.
    let f: Vec<[u32; 3]> = f.iter().map(|&[a, b, c]| [a, c, b]).collect();
    assert!(enclosed(&p, &f) > 1.0);
    fills(&p, &f);
}

#[test]
fn schonhardts_twisted_prism_is_filled_with_a_steiner_point() {
    // The prism's top turned by 30°, each side split along the diagonal that folds in: no
    // tetrahedralisation of its six nodes alone exists.
    let turn = std::f64::consts::PI / 6.0;
    let at = |k: u32, top: bool| {
        let a = 2.0 * std::f64::consts::PI * f64::from(k % 3) / 3.0 + if top { turn } else { 0.0 };
        [a.cos(), a.sin(), if top { 1.0 } else { 0.0 }]
    };
    let p: Vec<P> = (0..3).map(|k| at(k, false)).chain((0..3).map(|k| at(k, true))).collect();
    let mut f: Vec<[u32; 3]> = vec![[0, 1, 2], [3, 5, 4]];
    for k in 0..3u32 {
        let (a0, a1, b0, b1) = (k, (k + 1) % 3, 3 + k, 3 + (k + 1) % 3);
        // The diagonal nearer the axis folds in.
        let r = |u: u32, v: u32| {
            let m = [0, 1].map(|j| 0.5 * (p[u as usize][j] + p[v as usize][j]));
            m[0] * m[0] + m[1] * m[1]
        };
        if r(a0, b1) < r(a1, b0) {
            f.extend([[a0, b1, a1], [a0, b0, b1]]);
        } else {
            f.extend([[a0, b0, a1], [a1, b0, b1]]);
        }
    }
    // Turned into the prism: the axis point sees every face.
    let centre = [0.0, 0.0, 0.5];
    let f: Vec<[u32; 3]> = f
        .iter()
        .map(|&t| {
            let q = t.map(|v| p[v as usize]);
            if orient(&q[0], &q[1], &q[2], &centre) > 0.0 {
                t
            } else {
                [t[0], t[2], t[1]]
            }
        })
        .collect();
    let filling = fills(&p, &f);
    assert!(!filling.steiner.is_empty(), "Schönhardt's prism needs a Steiner point");
}

/// The boundary of the union of the filled cells of an n × n × n lattice whose cells measure
/// `size` along the axes: each square between a filled cell and an empty one (or the outside)
/// split in two along the diagonal `diagonals` picks, turned into the filled cell.
///
/// Each node moves by up to `jitter` of the least cell size along each axis, in a direction
/// drawn from `seed`: a lattice's nodes are as cospherical as they come, and the moved ones are
/// in general position, as the front's are.
fn voxels(
    n: u32,
    filled: &[bool],
    size: [f64; 3],
    diagonals: &[bool],
    jitter: f64,
    seed: u64,
) -> (Vec<P>, Vec<[u32; 3]>) {
    let node = |i: u32, j: u32, k: u32| (i * (n + 1) + j) * (n + 1) + k;
    let least = size.iter().copied().fold(f64::INFINITY, f64::min);
    let mut state = seed | 1;
    let mut draw = || {
        // xorshift64*: a number in [−1, 1).
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        (state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    };
    let mut p = Vec::new();
    for i in 0..=n {
        for j in 0..=n {
            for k in 0..=n {
                let x = [f64::from(i) * size[0], f64::from(j) * size[1], f64::from(k) * size[2]];
                p.push(x.map(|c| c + jitter * least * draw()));
            }
        }
    }
    let full = |c: [i64; 3]| {
        c.iter().all(|&x| (0..i64::from(n)).contains(&x))
            && filled[((c[0] * i64::from(n) + c[1]) * i64::from(n) + c[2]) as usize]
    };
    let mut faces = Vec::new();
    let mut squares = 0usize;
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let c = [i, j, k].map(i64::from);
                if !full(c) {
                    continue;
                }
                for axis in 0..3 {
                    for high in [false, true] {
                        let mut d = c;
                        d[axis] += if high { 1 } else { -1 };
                        if full(d) {
                            continue;
                        }
                        // The square's corners in turn round the axis, from the cell's corner.
                        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                        let mut corner = [i, j, k];
                        if high {
                            corner[axis] += 1;
                        }
                        let at = |du: u32, dv: u32| {
                            let mut x = corner;
                            x[u] += du;
                            x[v] += dv;
                            node(x[0], x[1], x[2])
                        };
                        let q = [at(0, 0), at(1, 0), at(1, 1), at(0, 1)];
                        // Turned into the cell: u × v points along +axis, into the cell from its low side.
                        let q = if high { [q[0], q[3], q[2], q[1]] } else { q };
                        if diagonals[squares % diagonals.len()] {
                            faces.extend([[q[0], q[1], q[2]], [q[0], q[2], q[3]]]);
                        } else {
                            faces.extend([[q[0], q[1], q[3]], [q[1], q[2], q[3]]]);
                        }
                        squares += 1;
                    }
                }
            }
        }
    }
    (p, faces)
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(48))]
    /// Unions of lattice cells, their nodes moved a little — folds, holes, shapes touching
    /// themselves along an edge or at a node, cells of 1 by 1e-3 (needle triangles) — are
    /// filled, their faces split where the recovery needs it.
    #[test]
    fn any_union_of_lattice_cells_is_filled(
        filled in proptest::collection::vec(proptest::bool::ANY, 27),
        size in proptest::array::uniform3(proptest::sample::select(vec![1.0, 0.37, 1e-3])),
        diagonals in proptest::collection::vec(proptest::bool::ANY, 1..16),
        seed in proptest::num::u64::ANY,
    ) {
        proptest::prop_assume!(filled.iter().any(|&f| f));
        let (p, f) = voxels(3, &filled, size, &diagonals, 0.05, seed);
        fills_with(&p, &f, true);
    }
}
