//! Criterion benchmarks of the dynamics algorithms on Talos (nv 38) and Solo-12 (nv 18).

use criterion::{criterion_group, criterion_main, Criterion};
use dynamics::{Data, Model, ReferenceFrame};
use nalgebra::{DVector, Matrix6xX};
use rand::{Rng, SeedableRng};
use std::hint::black_box;

fn robot(name: &str) -> Model {
    Model::from_urdf_file(robots::robot_file(name, "urdf"), true).expect("conformance URDF")
}

fn bench(c: &mut Criterion) {
    for name in ["talos", "solo12"] {
        let model = robot(name);
        let mut data = Data::new(&model);
        let mut rng = rand::rngs::StdRng::seed_from_u64(1);
        let q = dynamics::random_configuration(&model, &mut rng);
        let v = DVector::from_fn(model.nv, |_, _| rng.random_range(-1.0..1.0));
        let a = DVector::from_fn(model.nv, |_, _| rng.random_range(-1.0..1.0));
        let (q, v, a) = (q.as_slice(), v.as_slice(), a.as_slice());
        let mut g = c.benchmark_group(name);
        g.bench_function("rnea", |b| {
            b.iter(|| dynamics::rnea(&model, &mut data, black_box(q), v, a, None).unwrap())
        });
        g.bench_function("crba", |b| {
            b.iter(|| dynamics::crba(&model, &mut data, black_box(q)).unwrap())
        });
        g.bench_function("aba", |b| {
            b.iter(|| dynamics::aba(&model, &mut data, black_box(q), v, a, None).unwrap())
        });
        let mut jac = Matrix6xX::zeros(model.nv);
        g.bench_function("fk_all_frame_jacobians", |b| {
            b.iter(|| {
                dynamics::compute_joint_jacobians(&model, &mut data, black_box(q)).unwrap();
                dynamics::update_frame_placements(&model, &mut data);
                for f in 0..model.frames.len() {
                    dynamics::frame_jacobian(
                        &model,
                        &data,
                        f,
                        ReferenceFrame::LocalWorldAligned,
                        &mut jac,
                    );
                }
            })
        });
        g.bench_function("com_jacobian", |b| {
            b.iter(|| {
                dynamics::com::jacobian_center_of_mass(&model, &mut data, black_box(q)).unwrap()
            })
        });
        g.bench_function("centroidal_map", |b| {
            b.iter(|| {
                dynamics::crba(&model, &mut data, black_box(q)).unwrap();
                dynamics::com::center_of_mass_position(&model, &mut data);
                dynamics::centroidal::centroidal_map_from_composites(&model, &mut data, v);
            })
        });
        g.bench_function("compute_all_terms", |b| {
            b.iter(|| dynamics::compute_all_terms(&model, &mut data, black_box(q), v).unwrap())
        });
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
