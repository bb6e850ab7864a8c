//! Sizing-field queries per second.
//!
//! * `analytic/N`: N isotropic analytic sources (points, lines, spheres, cylinders, cones at
//!   random in a 20³ box) queried at random points — one core; `analytic-parallel/N` answers a
//!   block of 2¹⁶ points with rayon on all cores.
//! * `surface/MODE`: curvature-based surface sources on the ONERA M6 wing of cad/,
//!   its two main faces split into 4 × 3 patches each (32 sources), queried at random points
//!   within three root chords, with boxes `direct`, `paper` and `footpoint`.
//!
//! Run: `cargo bench -p sourcegrid-sizing --bench queries`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use geometry::{FaceId, Point3};
use rayon::prelude::*;
use sizing::{
    Bounds, BoxMode, ConeSource, LineSource, PointSource, SizingField, SizingParams, Source, SphereSource,
    SurfaceOptions, SurfaceSource,
};

struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn point(&mut self, half: f64) -> Point3 {
        Point3::new(
            half * (2.0 * self.next() - 1.0),
            half * (2.0 * self.next() - 1.0),
            half * (2.0 * self.next() - 1.0),
        )
    }
}

fn analytic_sources(n: usize) -> Vec<Source> {
    let mut rng = Lcg(42);
    (0..n)
        .map(|k| {
            let h = 0.01 + 0.2 * rng.next();
            let c = rng.point(10.0);
            match k % 5 {
                0 => Source::Point(PointSource { center: c, spacing: h, strength: 1.0, stretch: None }),
                1 => Source::Line(LineSource {
                    a: c,
                    b: c + rng.point(1.0).coords,
                    spacing: [h, 2.0 * h],
                    strength: [1.0, 1.5],
                    stretch: None,
                }),
                2 => Source::Sphere(SphereSource {
                    center: c,
                    radius: 0.5 * rng.next() + 0.1,
                    inner_radius: 0.0,
                    spacing: h,
                    strength: 1.0,
                    stretch: None,
                }),
                3 => Source::Cone(ConeSource::new(c, c + rng.point(1.0).coords, [0.3, 0.3], [0.0, 0.0], [h, h])),
                _ => Source::Cone(ConeSource::new(c, c + rng.point(1.0).coords, [0.5, 0.1], [0.1, 0.0], [h, 2.0 * h])),
            }
        })
        .collect()
}

fn analytic(c: &mut Criterion) {
    let mut g = c.benchmark_group("analytic");
    for n in [10, 100, 1000] {
        let f = SizingField::new(SizingParams::new(1e-3, 2.0), analytic_sources(n)).unwrap();
        let mut rng = Lcg(7);
        let pts: Vec<Point3> = (0..4096).map(|_| rng.point(12.0)).collect();
        g.throughput(Throughput::Elements(pts.len() as u64));
        g.bench_with_input(BenchmarkId::from_parameter(n), &pts, |b, pts| {
            b.iter(|| pts.iter().map(|x| f.spacing(x)).sum::<f64>())
        });
    }
    g.finish();
    let mut g = c.benchmark_group("analytic-parallel");
    g.sample_size(10);
    for n in [10, 1000] {
        let f = SizingField::new(SizingParams::new(1e-3, 2.0), analytic_sources(n)).unwrap();
        let mut rng = Lcg(8);
        let pts: Vec<Point3> = (0..1 << 16).map(|_| rng.point(12.0)).collect();
        g.throughput(Throughput::Elements(pts.len() as u64));
        g.bench_with_input(BenchmarkId::from_parameter(n), &pts, |b, pts| {
            b.iter(|| pts.par_iter().map(|x| f.spacing(x)).sum::<f64>())
        });
    }
    g.finish();
}

fn m6_sources() -> Vec<Source> {
    let path = testdata::cad("onera-m6-sharp-te.igs");
    let m = geometry::iges::read_file(&path).unwrap().model;
    let bounds = Bounds { min: 1e-3, max: 0.2 };
    let opts = SurfaceOptions::default();
    let mut out = Vec::new();
    for (i, f) in m.faces.iter().enumerate() {
        if f.surface.bbox().diagonal() > 10.0 {
            continue; // far field and symmetry plane
        }
        if f.area > 0.5 {
            // The main wing surfaces: 4 × 3 sub-patches each.
            let ((u0, u1), (v0, v1)) = f.surface.domain();
            for a in 0..4 {
                for b in 0..3 {
                    let u = (u0 + (u1 - u0) * a as f64 / 4.0, u0 + (u1 - u0) * (a + 1) as f64 / 4.0);
                    let v = (v0 + (v1 - v0) * b as f64 / 3.0, v0 + (v1 - v0) * (b + 1) as f64 / 3.0);
                    let s = SurfaceSource::from_surface(f.surface.clone().with_domain(u, v), &opts, bounds).unwrap();
                    out.push(Source::Surface(Box::new(s)));
                }
            }
        } else {
            let s = SurfaceSource::from_face(&m, FaceId(i as u32), &opts, bounds).unwrap();
            out.push(Source::Surface(Box::new(s)));
        }
    }
    out
}

fn surface(c: &mut Criterion) {
    let sources = m6_sources();
    assert!(sources.len() >= 24, "{} sources", sources.len());
    let mut params = SizingParams::new(1e-3, 0.2);
    params.bbox = BoxMode::Footpoint;
    let f = SizingField::new(params, sources).unwrap();
    let mut rng = Lcg(9);
    // Random points around the wing (centre (0.7, 0.74, 0), within three root chords).
    let pts: Vec<Point3> = (0..256).map(|_| Point3::new(0.7, 0.74, 0.0) + rng.point(2.4).coords).collect();
    let mut g = c.benchmark_group("surface");
    g.throughput(Throughput::Elements(pts.len() as u64));
    g.sample_size(10);
    for mode in [BoxMode::Direct, BoxMode::Paper, BoxMode::Footpoint] {
        g.bench_with_input(BenchmarkId::from_parameter(mode), &pts, |b, pts| {
            b.iter(|| pts.iter().map(|x| f.size_in(x, mode).spacing).sum::<f64>())
        });
    }
    g.finish();
}

criterion_group!(benches, analytic, surface);
criterion_main!(benches);
