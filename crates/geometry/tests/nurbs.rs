//! Property and analytic tests of the NURBS kernel: evaluation, projection, curvature.

use geometry::nurbs::{Curve, Surface, SurfaceProjector};
use geometry::primitives::{cylinder_faces, sphere_faces, torus_faces};
use geometry::{Point3, Vector3};
use proptest::prelude::*;

/// A clamped knot vector for `n` control points of degree `p`, with distinct interior knots
/// jittered around uniform positions by `jitter` ∈ (−1, 1).
fn knots(p: usize, n: usize, jitter: &[f64]) -> Vec<f64> {
    let m = n - p - 1;
    let mut k = vec![0.0; p + 1];
    k.extend((0..m).map(|i| (i as f64 + 1.0 + 0.4 * jitter[i]) / (m as f64 + 1.0)));
    k.extend(vec![1.0; p + 1]);
    k
}

prop_compose! {
    fn random_surface()(pu in 1usize..=4, pv in 1usize..=4, extra_u in 0usize..4, extra_v in 0usize..4)
        (pu in Just(pu), pv in Just(pv), nu in Just(pu + 1 + extra_u), nv in Just(pv + 1 + extra_v),
         iu in prop::collection::vec(-1.0f64..1.0, 4), iv in prop::collection::vec(-1.0f64..1.0, 4),
         bumps in prop::collection::vec(-0.4f64..0.4, 64), w in prop::collection::vec(0.5f64..2.0, 64))
        -> Surface {
        // A gently curved sheet over [0, 1]² with random heights and weights: the kind of patch a
        // CAD exporter writes (no folds).
        let mut pts = Vec::new();
        let mut ws = Vec::new();
        for j in 0..nv {
            for i in 0..nu {
                let k = (i + j * nu) % 64;
                pts.push(Point3::new(i as f64 / (nu - 1) as f64, j as f64 / (nv - 1) as f64, bumps[k]));
                ws.push(w[k]);
            }
        }
        Surface::from_raw((pu, pv), (knots(pu, nu, &iu), knots(pv, nv, &iv)), (nu, nv), &ws, &pts).unwrap()
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn fast_derivatives_equal_curvos(s in random_surface(), a in 0.0f64..=1.0, b in 0.0f64..=1.0, end in 0u8..6) {
        // Hit the domain's ends and corners too.
        let (a, b) = match end { 0 => (0.0, b), 1 => (1.0, b), 2 => (a, 1.0), 3 => (1.0, 1.0), _ => (a, b) };
        let (x, y) = (s.derivatives(a, b), s.derivatives_curvo(a, b));
        let scale = 1.0 + y.suu.norm() + y.svv.norm() + y.suv.norm();
        for (p, q) in [(x.point.coords, y.point.coords), (x.su, y.su), (x.sv, y.sv), (x.suu, y.suu), (x.suv, y.suv), (x.svv, y.svv)] {
            prop_assert!((p - q).norm() <= 1e-10 * scale, "{p:?} vs {q:?} at ({a}, {b})");
        }
    }

    #[test]
    fn iso_lines_give_curvos_first_derivatives(s in random_surface(), a in 0.0f64..=1.0, b in 0.0f64..=1.0, along_u: bool, end in 0u8..4) {
        let (a, b) = match end { 0 => (0.0, b), 1 => (a, 1.0), _ => (a, b) };
        let y = s.derivatives_curvo(a, b);
        let line = if along_u { s.iso_line(true, b) } else { s.iso_line(false, a) };
        let (p, su, sv) = line.first_derivatives(if along_u { a } else { b });
        let scale = 1.0 + y.su.norm() + y.sv.norm();
        for (x, q) in [(p.coords, y.point.coords), (su, y.su), (sv, y.sv)] {
            prop_assert!((x - q).norm() <= 1e-10 * scale, "{x:?} vs {q:?} at ({a}, {b}), along u {along_u}");
        }
    }

    #[test]
    fn projection_of_a_surface_point_returns_it(s in random_surface(), a in 0.0f64..=1.0, b in 0.0f64..=1.0) {
        let x = s.point(a, b);
        let proj = SurfaceProjector::new(&s).project(&x);
        prop_assert!(proj.distance < 1e-9, "distance {} at ({a}, {b}) -> ({}, {})", proj.distance, proj.u, proj.v);
        prop_assert!((s.point(proj.u, proj.v) - x).norm() < 1e-9);
    }

    #[test]
    fn projection_is_never_worse_than_its_best_sample(s in random_surface(), x in prop::array::uniform3(-0.5f64..1.5)) {
        // The contract: the result is never a local minimum worse than the best sampled candidate.
        let x = Point3::from(x);
        let pj = SurfaceProjector::new(&s);
        let proj = pj.project(&x);
        let best = pj.samples().iter().map(|p| (p - x).norm()).fold(f64::INFINITY, f64::min);
        prop_assert!(proj.distance <= best, "projection {} vs best sample {}", proj.distance, best);
        prop_assert!(((s.point(proj.u, proj.v) - x).norm() - proj.distance).abs() < 1e-12);
    }

    #[test]
    fn sphere_curvature_is_one_over_r(r in 0.01f64..100.0, a in 0.0f64..=1.0, b in 0.001f64..0.999) {
        let f = &sphere_faces(Point3::new(1.0, -2.0, 0.5), r, 0).unwrap()[0];
        let ((u0, u1), (v0, v1)) = f.surface.domain();
        let k = f.surface.principal_curvatures(u0 + a * (u1 - u0), v0 + b * (v1 - v0)).unwrap();
        // Near the poles the parameterisation degenerates and the shape operator loses digits.
        prop_assert!((k.k1.abs() - 1.0 / r).abs() < 1e-6 / r && (k.k2.abs() - 1.0 / r).abs() < 1e-6 / r, "{} {} vs {}", k.k1, k.k2, 1.0 / r);
    }

    #[test]
    fn cylinder_curvatures_are_one_over_r_and_zero(r in 0.01f64..100.0, a in 0.0f64..=1.0, b in 0.0f64..=1.0) {
        let f = &cylinder_faces(Point3::origin(), Point3::new(0.3, 0.4, 2.0), r, 0).unwrap()[0];
        let ((u0, u1), (v0, v1)) = f.surface.domain();
        let k = f.surface.principal_curvatures(u0 + a * (u1 - u0), v0 + b * (v1 - v0)).unwrap();
        let (big, small) = if k.k1.abs() > k.k2.abs() { (k.k1, k.k2) } else { (k.k2, k.k1) };
        prop_assert!((big.abs() - 1.0 / r).abs() < 1e-8 / r && small.abs() < 1e-8 / r, "{} {}", k.k1, k.k2);
    }

    #[test]
    fn projection_onto_a_sphere_is_radial(x in prop::array::uniform3(-5.0f64..5.0)) {
        let x = Point3::from(x);
        prop_assume!(x.coords.norm() > 1e-3);
        let f = &sphere_faces(Point3::origin(), 2.0, 0).unwrap()[0];
        let p = f.surface.closest_point(&x);
        let exact = Point3::from(x.coords.normalize() * 2.0);
        prop_assert!((p.point - exact).norm() < 1e-8, "{:?} vs {:?}", p.point, exact);
        prop_assert!((p.distance - (x.coords.norm() - 2.0).abs()).abs() < 1e-8);
    }
}

#[test]
fn torus_curvatures_match_the_analytic_ones() {
    // On a torus (R, r) at the point whose tube angle is φ (φ = 0 outermost), the principal
    // curvatures are 1/r and cos φ/(R + r cos φ).
    let (big_r, r) = (3.0, 1.0);
    let f = &torus_faces(Point3::origin(), Vector3::z(), big_r, r, 0).unwrap()[0];
    let ((u0, u1), (v0, v1)) = f.surface.domain();
    for i in 0..20 {
        for j in 0..20 {
            let (u, v) = (u0 + (u1 - u0) * (i as f64 + 0.5) / 20.0, v0 + (v1 - v0) * (j as f64 + 0.5) / 20.0);
            let p = f.surface.point(u, v);
            let rho = (p.x * p.x + p.y * p.y).sqrt();
            let cos_phi = (rho - big_r) / r;
            let k = f.surface.principal_curvatures(u, v).unwrap();
            let mut got = [k.k1.abs(), k.k2.abs()];
            let mut want = [1.0 / r, (cos_phi / (big_r + r * cos_phi)).abs()];
            got.sort_by(f64::total_cmp);
            want.sort_by(f64::total_cmp);
            assert!((got[0] - want[0]).abs() < 1e-9 && (got[1] - want[1]).abs() < 1e-9, "{got:?} vs {want:?}");
            // Gaussian curvature sign: positive outside (cos φ > 0), negative in the hole.
            assert_eq!(k.gaussian() > 0.0, cos_phi > 0.0);
        }
    }
}

#[test]
fn curve_projection_and_length() {
    let c = Curve::arc(Point3::origin(), Vector3::x(), Vector3::y(), 3.0, 0.0, std::f64::consts::PI).unwrap();
    let p = c.closest_point(&Point3::new(0.0, 10.0, 4.0));
    assert!((p.point - Point3::new(0.0, 3.0, 0.0)).norm() < 1e-9);
    // Beyond the end the foot is the end point.
    let q = c.closest_point(&Point3::new(5.0, -1.0, 0.0));
    assert!((q.point - Point3::new(3.0, 0.0, 0.0)).norm() < 1e-9);
    assert!((c.length() - 3.0 * std::f64::consts::PI).abs() < 1e-9);
}

#[test]
fn projection_rarely_loses_to_a_dense_grid() {
    // Beyond the contract, a measure of robustness: against brute force over a 201 × 201 grid of
    // parameters on 1000 random patches and points, the projection may lose (be farther than the
    // grid's best by more than 1e-9) only where the sampled distance has no minimum in the true
    // basin. Measured: 3 in 1000 at the time of writing; the bound is 1%.
    use proptest::strategy::{Strategy, ValueTree};
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
    let mut runner = TestRunner::new_with_rng(Config::default(), TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]));
    let strategy = (random_surface(), prop::array::uniform3(-0.5f64..1.5));
    let mut lost = 0;
    let n = 1000;
    for _ in 0..n {
        let (s, x) = strategy.new_tree(&mut runner).unwrap().current();
        let x = Point3::from(x);
        let proj = SurfaceProjector::new(&s).project(&x);
        let mut best = f64::INFINITY;
        for i in 0..=200 {
            for j in 0..=200 {
                best = best.min((s.point(i as f64 / 200.0, j as f64 / 200.0) - x).norm());
            }
        }
        if proj.distance > best + 1e-9 {
            lost += 1;
        }
    }
    eprintln!("projection lost to the dense grid in {lost} of {n} cases");
    assert!(lost * 100 <= n, "{lost} of {n}");
}

#[test]
fn fast_derivatives_of_high_degree_equal_curvos() {
    // Degrees 9 × 12 take the evaluator's large-array path.
    let (p, q, nu, nv) = (9usize, 12usize, 14usize, 15usize);
    let mut pts = Vec::new();
    let mut ws = Vec::new();
    for j in 0..nv {
        for i in 0..nu {
            let h = ((i * 7 + j * 13) % 11) as f64 / 11.0 - 0.5;
            pts.push(Point3::new(i as f64 / (nu - 1) as f64, j as f64 / (nv - 1) as f64, 0.3 * h));
            ws.push(1.0 + 0.5 * ((i + 2 * j) % 3) as f64);
        }
    }
    let s = Surface::from_raw(
        (p, q),
        (knots(p, nu, &[0.3, -0.2, 0.5, 0.0]), knots(q, nv, &[0.1, 0.4])),
        (nu, nv),
        &ws,
        &pts,
    )
    .unwrap();
    for k in 0..=20 {
        let (a, b) = (k as f64 / 20.0, (k as f64 * 0.37) % 1.0);
        let (x, y) = (s.derivatives(a, b), s.derivatives_curvo(a, b));
        let scale = 1.0 + y.suu.norm() + y.svv.norm() + y.suv.norm();
        for (p, q) in [
            (x.point.coords, y.point.coords),
            (x.su, y.su),
            (x.sv, y.sv),
            (x.suu, y.suu),
            (x.suv, y.suv),
            (x.svv, y.svv),
        ] {
            assert!((p - q).norm() <= 1e-10 * scale, "{p:?} vs {q:?} at ({a}, {b})");
        }
    }
}

/// Found by `projection_of_a_surface_point_returns_it` in CI: a rational bilinear patch (C⁰
/// across its knot lines, weights 0.5–1.7) whose point at (0.9037, 0.3157), just below the knot
/// line v = 0.328, was projected to a local minimum 0.0226 away in the span above it.
#[test]
fn projection_finds_a_point_beside_a_knot_line_of_a_bilinear_patch() {
    // Homogeneous control points [wx, wy, wz, w], u-major as the failure printed them.
    let h: [[[f64; 4]; 5]; 4] = [
        [
            [0.0, 0.0, 0.0, 0.5],
            [0.0, 0.125, 0.0, 0.5],
            [0.0, 0.25, 0.0, 0.5],
            [0.0, 0.375, 0.0, 0.5],
            [0.0, 0.5, 0.0, 0.5],
        ],
        [
            [1.0 / 6.0, 0.0, 0.0, 0.5],
            [1.0 / 6.0, 0.125, 0.0, 0.5],
            [1.0 / 6.0, 0.25, 0.0, 0.5],
            [1.0 / 6.0, 0.375, 0.0, 0.5],
            [1.0 / 6.0, 0.5, 0.0, 0.5],
        ],
        [
            [1.0 / 3.0, 0.0, 0.0, 0.5],
            [1.0 / 3.0, 0.125, -0.16701346598589134, 0.5],
            [1.0 / 3.0, 0.25, 0.0, 0.5],
            [1.0 / 3.0, 0.375, 0.0, 0.5],
            [1.0 / 3.0, 0.5, 0.0, 0.5],
        ],
        [
            [1.6974069107727445, 0.0, 0.6066081403773959, 1.6974069107727445],
            [1.2722754859625114, 0.31806887149062785, -0.2512668536607716, 1.2722754859625114],
            [0.5, 0.25, 0.1330457648515844, 0.5],
            [0.5, 0.375, 0.0, 0.5],
            [0.5, 0.5, 0.0, 0.5],
        ],
    ];
    let (nu, nv) = (4, 5);
    let mut pts = Vec::new();
    let mut ws = Vec::new();
    for j in 0..nv {
        for row in h.iter().take(nu) {
            let [x, y, z, w] = row[j];
            pts.push(Point3::new(x / w, y / w, z / w));
            ws.push(w);
        }
    }
    let uk = vec![0.0, 0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0, 1.0];
    let vk = vec![0.0, 0.0, 0.3279934706261374, 0.5, 0.75, 1.0, 1.0];
    let s = Surface::from_raw((1, 1), (uk, vk), (nu, nv), &ws, &pts).unwrap();
    let x = s.point(0.9036954041033599, 0.3157171776892567);
    let proj = SurfaceProjector::new(&s).project(&x);
    assert!(proj.distance < 1e-9, "distance {} -> ({}, {})", proj.distance, proj.u, proj.v);
}

#[test]
fn projection_onto_a_surface_whose_distances_overflow_does_not_panic() {
    // Every sample's squared distance overflows to infinity: the answer is a sample of the
    // surface at an infinite (or undefined) distance, not an index past the samples.
    let big = 1e300;
    let s = Surface::bilinear(
        Point3::new(-big, -big, big),
        Point3::new(big, -big, big),
        Point3::new(-big, big, big),
        Point3::new(big, big, big),
    );
    let p = SurfaceProjector::new(&s).project(&Point3::origin());
    assert!(!(p.distance < 1e300), "{}", p.distance);
}
