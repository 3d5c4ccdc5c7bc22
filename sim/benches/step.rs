//! Criterion benchmarks of the plant: one control period (two RKMK4 substeps with contacts) and a
//! 3 s standing trial of Talos (joint PD holding the half-sitting posture; controller excluded).

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{DVector, Vector3};
use sim::{ContactPoint, SimConfig, Simulator};

fn talos() -> (Simulator, DVector<f64>) {
    let model = dynamics::Model::from_urdf_file(robots::robot_file("talos", "urdf"), true).unwrap();
    let mut points = Vec::new();
    for (foot, frame) in [("l", "left_sole_link"), ("r", "right_sole_link")] {
        for (k, (x, y)) in [(0.1, 0.069), (0.1, -0.069), (-0.11, 0.069), (-0.11, -0.069)]
            .iter()
            .enumerate()
        {
            points.push(
                ContactPoint::at_frame(
                    &model,
                    &format!("{foot}{k}"),
                    frame,
                    Vector3::new(*x, *y, 0.0),
                )
                .unwrap(),
            );
        }
    }
    let mut q = dynamics::neutral(&model);
    for (j, val) in [
        ("leg_left_3_joint", -0.41),
        ("leg_left_4_joint", 0.86),
        ("leg_left_5_joint", -0.45),
        ("leg_right_3_joint", -0.41),
        ("leg_right_4_joint", 0.86),
        ("leg_right_5_joint", -0.45),
    ] {
        q[model.joints[model.joint_id(j).unwrap()].idx_q] = val;
    }
    let mut data = dynamics::Data::new(&model);
    dynamics::update_placements(&model, &mut data, q.as_slice()).unwrap();
    let sole = model.frame_id("left_sole_link").unwrap();
    q[2] = -dynamics::kinematics::frame_placement_of(&model, &data, sole)
        .translation
        .z;
    let nv = model.nv;
    let mut s = Simulator::new(model, SimConfig::default(), points).unwrap();
    s.set_state(q.as_slice(), &vec![0.0; nv]).unwrap();
    (s, q)
}

fn pd(sim: &Simulator, q0: &DVector<f64>, tau: &mut [f64]) {
    let m = sim.model();
    for (i, t) in tau.iter_mut().enumerate() {
        let j = m.actuated_joint(i);
        *t = 800.0 * (q0[j.idx_q] - sim.q()[j.idx_q]) - 20.0 * sim.v()[6 + i];
    }
}

fn bench(c: &mut Criterion) {
    let (mut sim, q0) = talos();
    let mut tau = vec![0.0; 32];
    c.bench_function("sim/talos_control_period", |b| {
        b.iter(|| {
            pd(&sim, &q0, &mut tau);
            sim.step(&tau).unwrap();
        })
    });
    let mut g = c.benchmark_group("sim");
    g.sample_size(10);
    g.bench_function("talos_3s_standing_trial", |b| {
        b.iter(|| {
            let (mut sim, q0) = talos();
            for _ in 0..3000 {
                pd(&sim, &q0, &mut tau);
                sim.step(&tau).unwrap();
            }
            sim.q()[2]
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
