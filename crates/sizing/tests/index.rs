//! The source index returns exactly the minimum of evaluating every source, on random cases of
//! every analytic kind (and with surface sources, in each bounding-box mode).

use geometry::{Point3, Vector3};
use proptest::prelude::*;
use sizing::{
    BoxMode, ConeSource, Direction, LineSource, PointSource, SizingField, SizingParams, Source, SphereSource, Stretch,
};

fn point() -> impl Strategy<Value = Point3> {
    (-10.0f64..10.0, -10.0f64..10.0, -10.0f64..10.0).prop_map(|(x, y, z)| Point3::new(x, y, z))
}

fn source() -> impl Strategy<Value = Source> {
    let spacing = 0.01f64..1.0;
    let strength = 0.3f64..3.0;
    prop_oneof![
        (point(), spacing.clone(), strength.clone()).prop_map(|(c, h, a)| Source::Point(PointSource {
            center: c,
            spacing: h,
            strength: a,
            stretch: None
        })),
        (point(), point(), spacing.clone(), spacing.clone(), strength.clone(), strength.clone()).prop_filter_map(
            "distinct ends",
            |(a, b, h1, h2, a1, a2)| ((b - a).norm() > 1e-3).then_some(Source::Line(LineSource {
                a,
                b,
                spacing: [h1, h2],
                strength: [a1, a2],
                stretch: None
            }))
        ),
        (point(), 0.1f64..3.0, 0.0f64..0.9, spacing.clone(), strength.clone()).prop_map(|(c, r, f, h, a)| {
            Source::Sphere(SphereSource {
                center: c,
                radius: r,
                inner_radius: f * r,
                spacing: h,
                strength: a,
                stretch: None,
            })
        }),
        (point(), point(), 0.0f64..3.0, 0.1f64..3.0, 0.0f64..0.9, spacing.clone(), spacing, strength).prop_filter_map(
            "distinct ends",
            |(e1, e2, r1, r2, f, h1, h2, a)| ((e2 - e1).norm() > 1e-3).then(|| {
                let mut c = ConeSource::new(e1, e2, [r1, r2], [f * r1, f * r2], [h1, h2]);
                c.strength = [a, a];
                Source::Cone(c)
            })
        ),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn index_equals_every_source(
        sources in prop::collection::vec(source(), 1..60),
        queries in prop::collection::vec(point(), 50),
        gamma in 0.02f64..0.4, omega in 0.0f64..0.2,
    ) {
        let mut params = SizingParams::new(1e-4, 5.0);
        params.growth = gamma;
        params.exp_growth = omega;
        let f = SizingField::new(params, sources).unwrap();
        for x in queries {
            let fast = f.size(&x);
            let all = f.size_exhaustive(&x, BoxMode::Direct);
            prop_assert_eq!(fast.spacing.to_bits(), all.spacing.to_bits(), "at {}: {} vs {}", x, fast.spacing, all.spacing);
        }
    }

    #[test]
    fn the_spacing_of_a_stretched_field_is_the_index_minimum(
        mut sources in prop::collection::vec(source(), 1..40),
        queries in prop::collection::vec(point(), 50),
        ratio in 1.5f64..50.0,
    ) {
        // One stretched source makes eq. (6) weigh every source; h is still their least
        // spacing, which `spacing` finds through the index.
        sources.push(Source::Point(PointSource {
            center: Point3::new(1.0, 2.0, 3.0),
            spacing: 0.2,
            strength: 1.0,
            stretch: Some(Stretch { ratio, direction: Direction::Fixed(Vector3::new(1.0, 1.0, 0.0)) }),
        }));
        let f = SizingField::new(SizingParams::new(1e-4, 5.0), sources).unwrap();
        prop_assert!(f.is_anisotropic());
        for x in queries {
            let h = f.spacing(&x);
            let all = f.size_exhaustive(&x, BoxMode::Footpoint).spacing;
            prop_assert_eq!(h.to_bits(), all.to_bits(), "at {}: {} vs {}", x, h, all);
        }
    }
}

#[test]
fn stretched_fields_weigh_every_source() {
    // With one stretched source, eq. (6) needs every source's distance: the answer is the
    // exhaustive one, and far from the stretched source its ratio is diluted.
    let mut sources: Vec<Source> = (0..20)
        .map(|k| {
            Source::Point(PointSource {
                center: Point3::new(k as f64, 0.0, 0.0),
                spacing: 0.1,
                strength: 1.0,
                stretch: None,
            })
        })
        .collect();
    sources.push(Source::Point(PointSource {
        center: Point3::new(0.0, 5.0, 0.0),
        spacing: 0.1,
        strength: 1.0,
        stretch: Some(Stretch { ratio: 10.0, direction: Direction::Fixed(Vector3::new(0.0, 0.0, 2.0)) }),
    }));
    let f = SizingField::new(SizingParams::new(1e-3, 1.0), sources).unwrap();
    assert!(f.is_anisotropic());
    let x = Point3::new(3.3, 2.0, 0.7);
    let s = f.size(&x);
    assert_eq!(s, f.size_exhaustive(&x, BoxMode::Footpoint));
    assert!((s.direction - Vector3::z()).norm() < 1e-12);
    assert!(s.secondary / s.spacing > 1.0 && s.secondary / s.spacing < 10.0);
}
