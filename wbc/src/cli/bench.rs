//! `wbc bench-dynamics`: median wall-clock nanoseconds per algorithm over random states, for
//! scripts that put them beside Pinocchio's (criterion benches are in `dynamics/benches`).

use dynamics::{Data, Model};
use nalgebra::{DVector, Matrix6xX};
use rand::{Rng, SeedableRng};
use std::collections::BTreeMap;
use std::time::Instant;

fn median_ns<F: FnMut(usize)>(states: usize, reps: usize, mut f: F) -> f64 {
    let mut samples = Vec::with_capacity(states);
    for s in 0..states {
        f(s); // warm
        let t = Instant::now();
        for _ in 0..reps {
            f(s);
        }
        samples.push(t.elapsed().as_nanos() as f64 / reps as f64);
    }
    samples.sort_by(f64::total_cmp);
    samples[samples.len() / 2]
}

/// Median ns of RNEA, CRBA, ABA, forward kinematics + all frame Jacobians, CoM Jacobian,
/// centroidal map, computeAllTerms and the Coriolis matrix, over `states` random states.
pub fn bench_dynamics(model: &Model, states: usize) -> BTreeMap<String, f64> {
    let mut rng = rand::rngs::StdRng::seed_from_u64(0);
    let nv = model.nv;
    let qs: Vec<DVector<f64>> = (0..states)
        .map(|_| dynamics::random_configuration(model, &mut rng))
        .collect();
    let vs: Vec<DVector<f64>> = (0..states)
        .map(|_| DVector::from_fn(nv, |_, _| rng.random_range(-1.0..1.0)))
        .collect();
    let as_: Vec<DVector<f64>> = (0..states)
        .map(|_| DVector::from_fn(nv, |_, _| rng.random_range(-1.0..1.0)))
        .collect();
    let mut data = Data::new(model);
    let reps = 200;
    let mut out = BTreeMap::new();
    out.insert(
        "rnea_ns".into(),
        median_ns(states, reps, |s| {
            dynamics::rnea(
                model,
                &mut data,
                qs[s].as_slice(),
                vs[s].as_slice(),
                as_[s].as_slice(),
                None,
            )
            .unwrap()
        }),
    );
    out.insert(
        "crba_ns".into(),
        median_ns(states, reps, |s| {
            dynamics::crba(model, &mut data, qs[s].as_slice()).unwrap()
        }),
    );
    out.insert(
        "aba_ns".into(),
        median_ns(states, reps, |s| {
            dynamics::aba(
                model,
                &mut data,
                qs[s].as_slice(),
                vs[s].as_slice(),
                as_[s].as_slice(),
                None,
            )
            .unwrap()
        }),
    );
    out.insert(
        "nle_ns".into(),
        median_ns(states, reps, |s| {
            dynamics::nonlinear_effects(model, &mut data, qs[s].as_slice(), vs[s].as_slice())
                .unwrap()
        }),
    );
    let mut jac = Matrix6xX::zeros(nv);
    let nf = model.frames.len();
    out.insert(
        "fk_frames_jacobians_ns".into(),
        median_ns(states, reps / 4, |s| {
            dynamics::compute_joint_jacobians(model, &mut data, qs[s].as_slice()).unwrap();
            dynamics::update_frame_placements(model, &mut data);
            for f in 0..nf {
                dynamics::frame_jacobian(
                    model,
                    &data,
                    f,
                    dynamics::ReferenceFrame::LocalWorldAligned,
                    &mut jac,
                );
            }
        }),
    );
    out.insert(
        "com_jacobian_ns".into(),
        median_ns(states, reps, |s| {
            dynamics::com::jacobian_center_of_mass(model, &mut data, qs[s].as_slice()).unwrap()
        }),
    );
    out.insert(
        "centroidal_map_ns".into(),
        median_ns(states, reps, |s| {
            dynamics::crba(model, &mut data, qs[s].as_slice()).unwrap();
            dynamics::com::center_of_mass_position(model, &mut data);
            dynamics::centroidal::centroidal_map_from_composites(
                model,
                &mut data,
                vs[s].as_slice(),
            );
        }),
    );
    out.insert(
        "compute_all_terms_ns".into(),
        median_ns(states, reps, |s| {
            dynamics::compute_all_terms(model, &mut data, qs[s].as_slice(), vs[s].as_slice())
                .unwrap()
        }),
    );
    out.insert(
        "coriolis_ns".into(),
        median_ns(states, reps / 4, |s| {
            dynamics::compute_coriolis_matrix(model, &mut data, qs[s].as_slice(), vs[s].as_slice())
                .unwrap()
        }),
    );
    out
}
