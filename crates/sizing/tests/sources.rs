//! Every source kind against hand-computed values, in every projection zone; the growth law
//! against its closed forms; the combination of eq. (6).

use geometry::{Point3, Vector3};
use proptest::prelude::*;
use sizing::bbox::{element, zone};
use sizing::{
    combine, Bounds, BoxMode, ConeSource, Contribution, Direction, Growth, LineSource, PointSource, SizingField,
    SizingParams, Source, SphereSource, Stretch, StretchWeights,
};

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-300)
}

fn p(x: f64, y: f64, z: f64) -> Point3 {
    Point3::new(x, y, z)
}

/// A field of one source with wide bounds, Γ = 0.1, Ω = 0.
fn field(s: Source) -> SizingField {
    let mut params = SizingParams::new(1e-9, 1e9);
    params.mean_spacing = Some(1.0);
    SizingField::new(params, vec![s]).unwrap()
}

// ---- growth law (eqs. 4–5) ----

#[test]
fn growth_at_zero_is_the_prescribed_spacing() {
    for (gamma, omega, a, ds0) in [(0.1, 0.0, 1.0, 0.05), (0.3, 0.2, 2.5, 1e-4), (0.05, 0.1, 0.3, 7.0)] {
        let g = Growth { gamma, omega, mean_spacing: 0.7 };
        assert_eq!(g.spacing(ds0, a, 0.0), ds0);
    }
}

#[test]
fn growth_without_omega_is_linear() {
    for (gamma, a, ds0, r) in [(0.1, 1.0, 0.05, 3.0), (0.25, 2.0, 1e-3, 0.123), (0.07, 0.5, 10.0, 1e4)] {
        let g = Growth { gamma, omega: 0.0, mean_spacing: 1.0 };
        let expected = ds0 + gamma * r / a;
        assert!(close(g.spacing(ds0, a, r), expected, 1e-12), "{} vs {expected}", g.spacing(ds0, a, r));
    }
}

#[test]
fn growth_matches_equation_4_with_omega() {
    // Δs₀(1 + Γ/a)^η with η of eq. (5), written out.
    let (gamma, omega, mean, a, ds0, r) = (0.1, 0.15, 0.5, 1.3, 0.02, 2.0);
    let g = Growth { gamma, omega, mean_spacing: mean };
    let eta = (1.0 + r / mean * omega) * (1.0 + r * gamma / (ds0 * a)).ln() / (1.0 + gamma / a).ln();
    let expected = ds0 * (1.0 + gamma / a).powf(eta);
    assert!(close(g.spacing(ds0, a, r), expected, 1e-12));
    assert!(close(g.eta(ds0, a, r), eta, 1e-12));
    // Exponential growth is faster than linear.
    assert!(g.spacing(ds0, a, r) > ds0 + gamma * r / a);
}

proptest! {
    #[test]
    fn growth_is_increasing_and_above_its_lower_bound(
        gamma in 0.01f64..0.5, omega in 0.0f64..0.2, a in 0.2f64..5.0, ds0 in 1e-4f64..10.0,
        r1 in 0.0f64..100.0, dr in 1e-6f64..100.0,
    ) {
        let g = Growth { gamma, omega, mean_spacing: 1.0 };
        let (s1, s2) = (g.spacing(ds0, a, r1), g.spacing(ds0, a, r1 + dr));
        prop_assert!(s2 > s1, "not increasing: {} then {}", s1, s2);
        prop_assert!(g.lower_bound(ds0, a, r1) <= s1 * (1.0 + 1e-12));
    }
}

// ---- point and line ----

#[test]
fn point_source() {
    let f = field(Source::Point(PointSource { center: p(1., 2., 3.), spacing: 0.1, strength: 1.0, stretch: None }));
    assert!(close(f.spacing(&p(4., 6., 3.)), 0.1 + 0.1 * 5.0, 1e-12));
    assert_eq!(f.spacing(&p(1., 2., 3.)), 0.1);
}

#[test]
fn line_source_interpolates_and_clamps() {
    let f = field(Source::Line(LineSource {
        a: p(0., 0., 0.),
        b: p(10., 0., 0.),
        spacing: [0.1, 0.3],
        strength: [1.0, 2.0],
        stretch: None,
    }));
    // Middle: t = ½, r = 5, Δs₀ = 0.2, a = 1.5.
    assert!(close(f.spacing(&p(5., 3., 4.)), 0.2 + 0.1 * 5.0 / 1.5, 1e-12));
    // Beyond A: distance to A.
    assert!(close(f.spacing(&p(-3., 4., 0.)), 0.1 + 0.5, 1e-12));
    // Beyond B: distance to B, B's values.
    assert!(close(f.spacing(&p(13., 0., 4.)), 0.3 + 0.1 * 5.0 / 2.0, 1e-12));
    // On the line.
    assert!(close(f.spacing(&p(2.5, 0., 0.)), 0.15, 1e-12));
}

// ---- sphere ----

#[test]
fn hollow_sphere_zones() {
    let f = field(Source::Sphere(SphereSource {
        center: p(0., 0., 0.),
        radius: 2.0,
        inner_radius: 1.0,
        spacing: 0.05,
        strength: 1.0,
        stretch: None,
    }));
    assert!(close(f.spacing(&p(5., 0., 0.)), 0.05 + 0.3, 1e-12)); // outside
    assert_eq!(f.spacing(&p(0., 1.5, 0.)), 0.05); // in the shell
    assert_eq!(f.spacing(&p(0., 0., 2.0)), 0.05); // on the outer wall
    assert!(close(f.spacing(&p(0., 0., 0.25)), 0.05 + 0.075, 1e-12)); // in the hole
    assert!(close(f.spacing(&p(0., 0., 0.)), 0.05 + 0.1, 1e-12)); // at the centre
}

// ---- cone: the nine zones of Fig. 9 ----

/// Cone along z from (0,0,0) to (0,0,10), outer radii 1 → 3, inner 0.5 → 1, Δs₀ 0.1 → 0.2.
fn cone() -> ConeSource {
    ConeSource::new(p(0., 0., 0.), p(0., 0., 10.), [1.0, 3.0], [0.5, 1.0], [0.1, 0.2])
}

/// Model-space point at axial t and radius ρ, at azimuth 30°.
fn meridional(t: f64, rho: f64) -> Point3 {
    let phi = 30f64.to_radians();
    p(rho * phi.cos(), rho * phi.sin(), t)
}

#[test]
fn cone_zones() {
    let f = field(Source::Cone(cone()));
    let ds0 = |t: f64| 0.1 + 0.1 * t / 10.0;
    // 1. Inside the wall at mid-length (outer 2, inner 0.75).
    assert_eq!(f.spacing(&meridional(5.0, 1.5)), ds0(5.0));
    // 2. Outside the outer wall: 2 along the wall's outward normal from its mid point (5, 2).
    let n = Vector3::new(-2.0, 10.0, 0.0) / 104f64.sqrt();
    let q = (5.0 + 2.0 * n.x, 2.0 + 2.0 * n.y);
    assert!(close(f.spacing(&meridional(q.0, q.1)), ds0(5.0) + 0.1 * 2.0, 1e-12));
    // 3. In the hole: 0.5 from the inner wall's mid point (5, 0.75), towards the axis.
    let n = Vector3::new(0.5, -10.0, 0.0) / 100.25f64.sqrt();
    let q = (5.0 + 0.5 * n.x, 0.75 + 0.5 * n.y);
    assert!(close(f.spacing(&meridional(q.0, q.1)), ds0(5.0) + 0.1 * 0.5, 1e-12));
    // 4. On the axis, in the hole: distance to the inner wall's line |(5,−0.5) × (10,0.5)|/|(10,0.5)|.
    let len = 100.25f64.sqrt();
    let r = (10.0 * 0.5 + 0.5 * 5.0) / len;
    let t_foot = (5.0 * 10.0 - 0.5 * 0.5) / len * (10.0 / len);
    assert!(close(f.spacing(&p(0., 0., 5.)), ds0(t_foot) + 0.1 * r, 1e-12));
    // 5. Beyond end 1, between the radii: straight down to the end disc.
    assert!(close(f.spacing(&meridional(-2.0, 0.8)), ds0(0.0) + 0.1 * 2.0, 1e-12));
    // 6. Beyond end 2, between the radii.
    assert!(close(f.spacing(&meridional(13.0, 2.0)), ds0(10.0) + 0.1 * 3.0, 1e-12));
    // 7. Beyond the outer corner of end 2, (10, 3) + 5·(0.6, 0.8).
    assert!(close(f.spacing(&meridional(13.0, 7.0)), ds0(10.0) + 0.1 * 5.0, 1e-12));
    // 8. Beyond the inner corner of end 1, (0, 0.5) + 0.5·(−0.6, −0.8).
    assert!(close(f.spacing(&meridional(-0.3, 0.1)), ds0(0.0) + 0.1 * 0.5, 1e-12));
    // 9. Beyond the outer corner of end 1, (0, 1) + 2·(−0.8, 0.6).
    assert!(close(f.spacing(&meridional(-1.6, 2.2)), ds0(0.0) + 0.1 * 2.0, 1e-12));
}

#[test]
fn solid_cylinder_on_its_axis_beyond_an_end() {
    let c = ConeSource::new(p(0., 0., 0.), p(10., 0., 0.), [1.0, 1.0], [0.0, 0.0], [0.2, 0.2]);
    let f = field(Source::Cone(c));
    assert!(close(f.spacing(&p(-2., 0., 0.)), 0.2 + 0.2, 1e-12));
    assert_eq!(f.spacing(&p(4., 0., 0.)), 0.2); // on the axis, inside
    assert_eq!(f.spacing(&p(4., 0., 0.99)), 0.2);
    assert!(close(f.spacing(&p(4., 0., 3.0)), 0.2 + 0.2, 1e-12)); // outside the wall
}

// ---- stretching modes ----

fn stretched(mut c: ConeSource, ratio: f64, direction: Direction) -> SizingField {
    c.stretch = Some(Stretch { ratio, direction });
    field(Source::Cone(c))
}

#[test]
fn axial_and_tangential_directions() {
    let f = stretched(cone(), 4.0, Direction::Axial);
    let s = f.size(&meridional(5.0, 1.5));
    assert!((s.direction - Vector3::z()).norm() < 1e-12);
    assert!(close(s.secondary, 4.0 * s.spacing, 1e-12));
    let f = stretched(cone(), 4.0, Direction::Tangential);
    let s = f.size(&p(1.5, 0., 5.));
    // The outer generator in the plane y = 0: (R₂ − R₁, 0, L) = (2, 0, 10).
    let g = Vector3::new(2.0, 0.0, 10.0).normalize();
    assert!((s.direction - g).norm() < 1e-12, "{:?}", s.direction);
}

#[test]
fn a_ratio_held_to_a_cap_is_the_field_of_that_ratio() {
    // Axial ratio 20 held to 8: at every point the size of the field built with ratio 8, and
    // the direction kept; compression below 1/8 held to 1/8; nothing to hold at ratio 8.
    let f20 = stretched(cone(), 20.0, Direction::Axial);
    let f8 = stretched(cone(), 8.0, Direction::Axial);
    let held = f20.with_ratio_at_most(8.0).expect("ratio 20 is beyond 8");
    for x in [meridional(5.0, 1.5), p(0.3, -0.2, 2.0), p(4.0, 4.0, 12.0)] {
        let (a, b) = (held.size(&x), f8.size(&x));
        assert_eq!((a.spacing, a.secondary), (b.spacing, b.secondary), "{x}");
        assert!((a.direction - b.direction).norm() < 1e-15);
    }
    assert!(close(held.size(&meridional(5.0, 1.5)).secondary / f20.size(&meridional(5.0, 1.5)).spacing, 8.0, 1e-12));
    assert!(f8.with_ratio_at_most(8.0).is_none());
    let squeezed = stretched(cone(), 0.05, Direction::Axial).with_ratio_at_most(8.0).unwrap();
    let s = squeezed.size(&meridional(5.0, 1.5));
    assert!(close(s.secondary / s.spacing, 1.0 / 8.0, 1e-12) || close(s.spacing / s.secondary, 1.0 / 8.0, 1e-12));
    assert!(f20.is_anisotropic() && held.is_anisotropic());
}

#[test]
fn circumferential_ratio_falls_to_one_on_the_axis() {
    let c = ConeSource::new(p(0., 0., 0.), p(0., 0., 10.), [2.0, 2.0], [0.0, 0.0], [0.1, 0.1]);
    let f = stretched(c.clone(), 3.0, Direction::Circumferential);
    assert!(f.warnings().is_empty(), "{:?}", f.warnings());
    // Half the outer radius: ratio 1 + (3 − 1)/2 = 2, direction z × x = y.
    let s = f.size(&p(1.0, 0.0, 5.0));
    assert!(close(s.secondary / s.spacing, 2.0, 1e-12));
    assert!((s.direction - Vector3::y()).norm() < 1e-12);
    // At the outer radius and beyond: the full ratio.
    assert!(close(f.size(&p(0.0, 2.0, 5.0)).secondary / 0.1, 3.0, 1e-12));
    // On the axis: isotropic.
    assert!(f.size(&p(0.0, 0.0, 5.0)).is_isotropic());
    // Eq. (10): ΔS₀ ≤ √(Δs₀(R_o − Δs₀/4)) = √(0.1·1.975); a ratio of 10 is clamped with a warning.
    let f = stretched(c, 10.0, Direction::Circumferential);
    assert_eq!(f.warnings().len(), 1);
    assert!(f.warnings()[0].contains("eq. 10"), "{}", f.warnings()[0]);
    let s = f.size(&p(0.0, 2.0, 5.0));
    assert!(close(s.secondary, (0.1f64 * 1.975).sqrt(), 1e-12), "{}", s.secondary);
}

#[test]
fn stretching_is_refused_where_it_has_no_meaning() {
    let mut s = PointSource { center: p(0., 0., 0.), spacing: 0.1, strength: 1.0, stretch: None };
    s.stretch = Some(Stretch { ratio: 2.0, direction: Direction::Axial });
    let e = SizingField::new(SizingParams::new(1e-3, 1.0), vec![Source::Point(s)]).unwrap_err();
    assert!(e.to_string().contains("cannot stretch axial"), "{e}");
    let c = ConeSource::new(p(0., 0., 0.), p(0., 0., 0.), [1.0, 1.0], [0.0, 0.0], [0.1, 0.1]);
    let e = SizingField::new(SizingParams::new(1e-3, 1.0), vec![Source::Cone(c)]).unwrap_err();
    assert!(e.to_string().contains("zero length"), "{e}");
}

// ---- combination (eq. 6) ----

/// A contribution at distance r of a source with Δs₀ = 0.1 grown linearly (h = 0.1 + r).
fn at(r: f64, ratio: f64, d: Vector3) -> Contribution {
    Contribution { distance: r, spacing: 0.1 + r, primary: 0.1, ratio, direction: d }
}

const WIDE: Bounds = Bounds { min: 0.0, max: 10.0 };

#[test]
fn the_papers_weights_are_inverse_distances_and_a_source_at_zero_decides_alone() {
    let w = StretchWeights::Paper;
    // Weights 1/1 and 1/3: ρ̄ = (1·4 + ⅓·2)/(1 + ⅓) = 3.5; Σw(ρ−1)ddᵀ = diag(3, ⅓, 0): d = x.
    let s = combine(&[at(1.0, 4.0, Vector3::x()), at(3.0, 2.0, Vector3::y())], WIDE, w);
    assert!(close(s.spacing, 1.1, 1e-15));
    assert!(close(s.secondary, 3.5 * 1.1, 1e-12));
    assert!((s.direction - Vector3::x()).norm() < 1e-12);
    // An isotropic source nearby dilutes the ratio but does not vote for the direction:
    // weights 1, ½: ρ̄ = (4 + ½)/(1.5) = 3.
    let s = combine(&[at(1.0, 4.0, Vector3::x()), at(2.0, 1.0, Vector3::zeros())], WIDE, w);
    assert!(close(s.secondary / s.spacing, 3.0, 1e-12));
    // A source at r = 0 decides alone; two at r = 0 are averaged with equal weights.
    let s = combine(&[at(0.0, 1.0, Vector3::zeros()), at(2.0, 5.0, Vector3::y())], WIDE, w);
    assert!(s.is_isotropic());
    let s = combine(&[at(0.0, 1.0, Vector3::zeros()), at(0.0, 5.0, Vector3::y()), at(1.0, 9.0, Vector3::x())], WIDE, w);
    assert!(close(s.secondary / s.spacing, 3.0, 1e-12) && (s.direction - Vector3::y()).norm() < 1e-12);
    // Clamping acts on h only.
    let s = combine(&[at(0.0, 5.0, Vector3::y())], Bounds { min: 0.5, max: 10.0 }, w);
    assert_eq!((s.spacing, s.secondary), (0.5, 2.5));
}

#[test]
fn the_smooth_weights_are_one_over_distance_plus_spacing_and_continuous_at_zero() {
    let w = StretchWeights::Smooth;
    // wᵢ = 1/(rᵢ + Δs₀ᵢ) = 1/1.1 and 1/3.1.
    let s = combine(&[at(1.0, 4.0, Vector3::x()), at(3.0, 2.0, Vector3::y())], WIDE, w);
    let rho = (4.0 / 1.1 + 2.0 / 3.1) / (1.0 / 1.1 + 1.0 / 3.1);
    assert!(close(s.secondary / s.spacing, rho, 1e-12), "{} vs {rho}", s.secondary / s.spacing);
    assert!((s.direction - Vector3::x()).norm() < 1e-12);
    // A source at r = 0 weighs 1/Δs₀ = 10, the other 1/2.1: both count.
    let s = combine(&[at(0.0, 1.0, Vector3::zeros()), at(2.0, 5.0, Vector3::y())], WIDE, w);
    let rho = (10.0 + 5.0 / 2.1) / (10.0 + 1.0 / 2.1);
    assert!(close(s.secondary / s.spacing, rho, 1e-12) && (s.direction - Vector3::y()).norm() < 1e-12);
    // Far from both sources the weights are eq. (6)'s 1/r to O(Δs₀/r).
    let far = |w| combine(&[at(1e4, 4.0, Vector3::x()), at(3e4, 2.0, Vector3::y())], WIDE, w);
    let (smooth, paper) = (far(w), far(StretchWeights::Paper));
    assert!(close(smooth.secondary / smooth.spacing, paper.secondary / paper.spacing, 1e-5));
    // Continuous where one source's distance reaches 0 inside another (the paper's rule jumps
    // there: from the two sources' average, 3, to the stretched one alone, 5).
    let near = |r: f64, w| combine(&[at(r, 1.0, Vector3::zeros()), at(0.0, 5.0, Vector3::y())], WIDE, w);
    let ratio = |s: sizing::Size| s.secondary / s.spacing;
    assert!((ratio(near(0.0, w)) - ratio(near(1e-9, w))).abs() < 1e-8);
    let paper = |r| ratio(near(r, StretchWeights::Paper));
    assert!(close(paper(0.0), 3.0, 1e-12) && close(paper(1e-9), 5.0, 1e-12));
}

#[test]
fn metric_of_a_stretched_size() {
    let s = sizing::Size { spacing: 0.5, secondary: 2.0, direction: Vector3::new(0.6, 0.8, 0.0) };
    let m = s.metric();
    let d = s.direction;
    // Along d: 1/H²; across: 1/h².
    assert!(close((d.transpose() * m * d)[0], 0.25, 1e-12));
    let e = Vector3::new(-0.8, 0.6, 0.0);
    assert!(close((e.transpose() * m * e)[0], 4.0, 1e-12));
    assert!(close(s.length(&(d * 2.0)), 1.0, 1e-12));
    assert!(close(s.length(&Vector3::z()), 2.0, 1e-12));
    // M^½ squared is M, and maps d to d/H, e to e/h.
    let r = s.metric_root();
    assert!((r * r - m).norm() < 1e-12);
    assert!(((r * d) - d * 0.5).norm() < 1e-12);
    assert!(((r * e) - e * 2.0).norm() < 1e-12);
}

#[test]
fn minimum_of_sources_clamped_to_bounds() {
    let pt =
        |x: f64, h: f64| Source::Point(PointSource { center: p(x, 0., 0.), spacing: h, strength: 1.0, stretch: None });
    let mut params = SizingParams::new(0.05, 0.4);
    params.mean_spacing = Some(1.0);
    let f = SizingField::new(params, vec![pt(0.0, 0.01), pt(10.0, 0.2)]).unwrap();
    assert_eq!(f.spacing(&p(0., 0., 0.)), 0.05); // below Δs_min
    assert!(close(f.spacing(&p(9., 0., 0.)), 0.3, 1e-12)); // the nearer source wins: 0.2 + 0.1
    assert_eq!(f.spacing(&p(5., 100., 0.)), 0.4); // above Δs_max
}

// ---- bounding-box zones (eqs. 8–9, Table 1) ----

#[test]
fn twenty_seven_zones_and_their_elements() {
    let b = geometry::Aabb { min: p(0., 0., 0.), max: p(1., 2., 3.) };
    let mut seen = std::collections::BTreeSet::new();
    for x in [-1.0, 0.5, 2.0] {
        for y in [-1.0, 1.0, 3.0] {
            for z in [-1.0, 1.5, 4.0] {
                let xi = zone(&b, &p(x, y, z));
                seen.insert(element(xi));
            }
        }
    }
    assert_eq!(seen.len(), 27, "{seen:?}");
    assert_eq!(zone(&b, &p(0.5, 1.0, 1.5)), 222);
    assert_eq!(zone(&b, &p(0.0, 1.0, 1.5)), 122); // on the face x = x_min: "≤"
    assert_eq!(element(111), "C1");
    assert_eq!(element(333), "C8");
    assert_eq!(element(232), "F4");
    assert_eq!(BoxMode::NAMES.len(), 3);
}

/// The field of `sources` with `weights` (Γ = 0.1, Ω = 0, Δs in [10⁻³, 10]).
fn weighed(sources: Vec<Source>, weights: StretchWeights) -> SizingField {
    let mut params = SizingParams::new(1e-3, 10.0);
    params.stretch_weights = weights;
    SizingField::new(params, sources).unwrap()
}

fn stretch(ratio: f64, direction: Direction) -> Option<Stretch> {
    Some(Stretch { ratio, direction })
}

#[test]
fn inside_two_overlapping_spheres_each_weighs_by_its_spacing() {
    // A (Δs₀ 0.1, ρ 4 along x) and B (Δs₀ 0.2, ρ 2 along y) overlap; (0.75, 0, 0) is inside both.
    let sphere = |x: f64, spacing: f64, st| {
        Source::Sphere(SphereSource {
            center: p(x, 0., 0.),
            radius: 1.0,
            inner_radius: 0.0,
            spacing,
            strength: 1.0,
            stretch: st,
        })
    };
    let sources = || {
        vec![
            sphere(0.0, 0.1, stretch(4.0, Direction::Fixed(Vector3::x()))),
            sphere(1.5, 0.2, stretch(2.0, Direction::Fixed(Vector3::y()))),
        ]
    };
    let x = p(0.75, 0., 0.);
    // Smooth: w = 1/0.1 and 1/0.2: ρ̄ = (10·4 + 5·2)/15 = 10/3; Σw(ρ−1)ddᵀ = diag(30, 5, 0): d = x.
    let s = weighed(sources(), StretchWeights::Smooth).size(&x);
    assert!(close(s.spacing, 0.1, 1e-15) && close(s.secondary, 0.1 * 10.0 / 3.0, 1e-12), "{s:?}");
    assert!((s.direction - Vector3::x()).norm() < 1e-12);
    // Paper: both at r = 0, averaged: ρ̄ = 3.
    let s = weighed(sources(), StretchWeights::Paper).size(&x);
    assert!(close(s.secondary, 0.3, 1e-12) && (s.direction - Vector3::x()).norm() < 1e-12, "{s:?}");
}

#[test]
fn an_isotropic_cylinder_ending_inside_a_stretched_one_blends_without_a_jump() {
    // The fuselage's case: an isotropic cylinder along x (Δs₀ 0.12, radius 0.5) ends at the
    // origin, inside a cylinder along z stretched 8× axially (Δs₀ 0.15, radius 2).
    let sources = || {
        let body = ConeSource::new(p(-5., 0., 0.), p(0., 0., 0.), [0.5, 0.5], [0.0, 0.0], [0.12, 0.12]);
        let mut wave = ConeSource::new(p(0., 0., -3.), p(0., 0., 3.), [2.0, 2.0], [0.0, 0.0], [0.15, 0.15]);
        wave.stretch = stretch(8.0, Direction::Axial);
        vec![Source::Cone(body), Source::Cone(wave)]
    };
    let (smooth, paper) = (weighed(sources(), StretchWeights::Smooth), weighed(sources(), StretchWeights::Paper));
    let ratio = |f: &SizingField, x: f64| {
        let s = f.size(&p(x, 0., 0.));
        assert!((s.direction - Vector3::z()).norm() < 1e-12, "{s:?}");
        s.secondary / s.spacing
    };
    // Inside both (x = −0.25): w = 1/0.12 and 1/0.15 (smooth); equal weights (paper).
    let inside = (1.0 / 0.12 + 8.0 / 0.15) / (1.0 / 0.12 + 1.0 / 0.15);
    assert!(close(ratio(&smooth, -0.25), inside, 1e-12));
    assert!(close(ratio(&paper, -0.25), 4.5, 1e-12));
    // 0.25 past the body's end: w = 1/(0.25 + 0.12) and 1/0.15; the paper's: the wave alone.
    let past = (1.0 / 0.37 + 8.0 / 0.15) / (1.0 / 0.37 + 1.0 / 0.15);
    assert!(close(ratio(&smooth, 0.25), past, 1e-12));
    assert!(close(ratio(&paper, 0.25), 8.0, 1e-12));
    // Across the end itself: continuous with smooth weights, a jump of 3.5 with the paper's.
    assert!((ratio(&smooth, -1e-9) - ratio(&smooth, 1e-9)).abs() < 1e-6);
    assert!((ratio(&paper, 1e-9) - ratio(&paper, -1e-9) - 3.5).abs() < 1e-9);
}

#[test]
fn a_circumferential_cylinder_and_a_point_source_in_it() {
    // A cylinder along z (radius 2, Δs₀ 0.2) stretched 2× round its axis: at (1, 0, 0), half way
    // out, ρ = 1 + (2 − 1)·½ = 1.5 along z × x = y. An isotropic point source (Δs₀ 0.05) at
    // (0, 1, 0), √2 away, does not vote for the direction but dilutes the ratio (smooth:
    // w = 1/(√2 + 0.05) against the cylinder's 1/0.2), not at all with the paper's weights.
    let sources = || {
        let mut c = ConeSource::new(p(0., 0., -1.), p(0., 0., 1.), [2.0, 2.0], [0.0, 0.0], [0.2, 0.2]);
        c.stretch = stretch(2.0, Direction::Circumferential);
        let point = PointSource { center: p(0., 1., 0.), spacing: 0.05, strength: 1.0, stretch: None };
        vec![Source::Cone(c), Source::Point(point)]
    };
    let x = p(1., 0., 0.);
    let h = 0.05 + 0.1 * 2f64.sqrt();
    let w = 1.0 / (2f64.sqrt() + 0.05);
    for (weights, rho) in [(StretchWeights::Smooth, (5.0 * 1.5 + w) / (5.0 + w)), (StretchWeights::Paper, 1.5)] {
        let s = weighed(sources(), weights).size(&x);
        assert!(close(s.spacing, h, 1e-12), "{weights:?}: {s:?}");
        assert!(close(s.secondary / s.spacing, rho, 1e-12), "{weights:?}: {} vs {rho}", s.secondary / s.spacing);
        assert!((s.direction - Vector3::y()).norm() < 1e-12, "{weights:?}: {s:?}");
    }
}
