//! Surface-grid generation rate (triangles per second), one core and all cores, for the
//! built-in NACA 0012 wing and the shared ONERA M6 wing, each at about 200 000 triangles.
//!
//! Run: `cargo bench -p sourcegrid-surface --bench surface` (each sample meshes the whole model:
//! ~10 samples of a few seconds per case and thread count).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use geometry::brep::{sew, RawFace};
use geometry::primitives::{wing_faces, Naca4, WingSpec};
use geometry::tolerance::Tolerances;
use geometry::{FaceId, Model, Tag};
use sizing::{Bounds, SizingField, SizingParams, Source, SurfaceOptions, SurfaceSource};

fn wing() -> Model {
    let spec = WingSpec {
        section: Naca4::parse("0012").unwrap(),
        root_chord: 1.0,
        tip_chord: 0.5,
        span: 3.0,
        sweep_deg: 20.0,
        origin: [0.0, 0.0, 0.0],
    };
    let faces = wing_faces(&spec, 0).unwrap();
    let size = RawFace::extent(&faces).diagonal();
    sew(faces, vec![Tag::new("wing", 4000)], Tolerances::for_model(size, None), "model", Vec::new())
}

fn m6() -> Model {
    let path = testdata::cad("onera-m6-sharp-te.igs");
    geometry::iges::read_file(&path).unwrap().model
}

/// Curvature sources (θ, and at most `uniform`) on the faces smaller than `big`, spacing in
/// [min, max].
fn field(m: &Model, theta: f64, uniform: f64, min: f64, max: f64, big: f64) -> SizingField {
    let opts = SurfaceOptions { curvature_angle: Some(theta), spacing: Some(uniform), ..SurfaceOptions::default() };
    let sources = (0..m.faces.len())
        .filter(|&f| m.faces[f].surface.bbox().diagonal() < big)
        .map(|f| {
            Source::Surface(Box::new(
                SurfaceSource::from_face(m, FaceId(f as u32), &opts, Bounds { min, max }).unwrap(),
            ))
        })
        .collect();
    let mut p = SizingParams::new(min, max);
    p.growth = 0.15;
    SizingField::new(p, sources).unwrap()
}

fn bench(c: &mut Criterion) {
    let cases = [
        ("wing", wing(), field(&wing(), 3.0, 0.012, 2e-3, 0.012, 1e9)),
        ("onera-m6", m6(), field(&m6(), 4.0, 0.005, 5e-4, 20.0, 10.0)),
    ];
    let mut g = c.benchmark_group("surface");
    g.sample_size(10);
    for (name, model, f) in &cases {
        let (grid, _) = surface::mesh(model, f, &surface::SurfaceOptions::default(), &|_, _| {}).unwrap();
        eprintln!("{name}: {} triangles", grid.triangles.len());
        g.throughput(Throughput::Elements(grid.triangles.len() as u64));
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            g.bench_function(format!("{name}/{threads}-thread"), |b| {
                b.iter(|| {
                    pool.install(|| {
                        surface::mesh(model, f, &surface::SurfaceOptions::default(), &|_, _| {})
                            .unwrap()
                            .0
                            .triangles
                            .len()
                    })
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
