//! Closest-point projection onto the ONERA M6 wing's B-spline faces (degree 5, the
//! file vendored in cad/): random points within one root chord of the wing, each projected onto
//! every wing face — the query a surface source makes for every point of the field.
//!
//! Run: `cargo bench -p sourcegrid-geometry --bench projection`. Besides criterion's timing it
//! prints a robustness comparison with curvo's own `find_closest_parameter` (skip it with
//! `SOURCEGRID_NO_SURVEY=1`).

use std::time::Instant;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use geometry::nurbs::SurfaceProjector;
use geometry::{Point3, Surface};

fn wing_surfaces() -> Vec<Surface> {
    let path = testdata::cad("onera-m6-sharp-te.igs");
    let m = geometry::iges::read_file(&path).unwrap().model;
    m.faces.iter().filter(|f| f.kind == "nurbs").map(|f| f.surface.clone()).collect()
}

/// Deterministic points in the wing's box grown by one chord (a small LCG: no extra crate).
fn points(n: usize, surfaces: &[Surface]) -> Vec<Point3> {
    let b = surfaces.iter().fold(geometry::Aabb::empty(), |b, s| b.union(&s.bbox())).inflated(1.0);
    let mut state: u64 = 0x2545F4914F6CDD1D;
    let mut next = || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| {
            Point3::new(
                b.min.x + next() * (b.max.x - b.min.x),
                b.min.y + next() * (b.max.y - b.min.y),
                b.min.z + next() * (b.max.z - b.min.z),
            )
        })
        .collect()
}

fn survey(surfaces: &[Surface], pts: &[Point3]) {
    let projectors: Vec<SurfaceProjector> = surfaces.iter().map(SurfaceProjector::new).collect();
    let t = Instant::now();
    let ours: Vec<f64> = pts.iter().flat_map(|x| projectors.iter().map(move |p| p.project(x).distance)).collect();
    let ours_s = t.elapsed().as_secs_f64();
    let sample: Vec<&Point3> = pts.iter().take(200).collect();
    let t = Instant::now();
    let mut worse = 0;
    let mut failed = 0;
    let mut n = 0;
    for (i, x) in sample.iter().enumerate() {
        for (k, s) in surfaces.iter().enumerate() {
            n += 1;
            match s.nurbs().find_closest_parameter(x, None) {
                Ok((u, v)) => {
                    let d = (s.point(u, v) - *x).norm();
                    if d > ours[i * surfaces.len() + k] * (1.0 + 1e-9) + 1e-12 {
                        worse += 1;
                    }
                }
                Err(_) => failed += 1,
            }
        }
    }
    let curvo_s = t.elapsed().as_secs_f64();
    eprintln!(
        "survey: sourcegrid {:.0} projections/s; curvo find_closest_parameter {:.0} projections/s, farther than sourcegrid's in {worse} of {n}, failed in {failed}",
        ours.len() as f64 / ours_s,
        n as f64 / curvo_s
    );
}

fn bench(c: &mut Criterion) {
    let surfaces = wing_surfaces();
    let pts = points(1000, &surfaces);
    if std::env::var_os("SOURCEGRID_NO_SURVEY").is_none() {
        survey(&surfaces, &pts);
    }
    let mut g = c.benchmark_group("m6_projection");
    g.throughput(Throughput::Elements((pts.len() * surfaces.len()) as u64));
    g.sample_size(10);
    g.bench_function("project 1000 points onto each wing face", |b| {
        let projectors: Vec<SurfaceProjector> = surfaces.iter().map(SurfaceProjector::new).collect();
        b.iter(|| {
            let mut s = 0.0;
            for x in &pts {
                for p in &projectors {
                    s += p.project(x).distance;
                }
            }
            s
        })
    });
    g.bench_function("build projectors for the wing faces", |b| {
        b.iter(|| surfaces.iter().map(SurfaceProjector::new).map(|p| p.sample_count()).sum::<usize>())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
