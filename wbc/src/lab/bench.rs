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

/// Random states `(q, v, a)` of a model, seeded.
struct RandomStates {
    q: Vec<DVector<f64>>,
    v: Vec<DVector<f64>>,
    a: Vec<DVector<f64>>,
}

impl RandomStates {
    fn new(model: &Model, n: usize) -> Self {
        let mut rng = rand::rngs::StdRng::seed_from_u64(0);
        let q = (0..n)
            .map(|_| dynamics::random_configuration(model, &mut rng))
            .collect();
        let mut random = || DVector::from_fn(model.nv, |_, _| rng.random_range(-1.0..1.0));
        let v = (0..n).map(|_| random()).collect();
        let a = (0..n).map(|_| random()).collect();
        RandomStates { q, v, a }
    }
}

/// Median ns of RNEA, CRBA, ABA, forward kinematics + all frame Jacobians, CoM Jacobian,
/// centroidal map, computeAllTerms and the Coriolis matrix, over `states` random states (the
/// states are valid configurations, so the algorithms' results are not checked here).
pub fn bench_dynamics(model: &Model, states: usize) -> BTreeMap<String, f64> {
    let st = RandomStates::new(model, states);
    let mut out = BTreeMap::new();
    rigid_body_timings(model, &st, &mut out);
    kinematic_timings(model, &st, &mut out);
    out
}

/// RNEA, CRBA, ABA and the nonlinear effects.
fn rigid_body_timings(model: &Model, st: &RandomStates, out: &mut BTreeMap<String, f64>) {
    let (n, reps) = (st.q.len(), 200);
    let mut data = Data::new(model);
    let (qs, vs, as_) = (&st.q, &st.v, &st.a);
    let mut time = |name: &str, f: &mut dyn FnMut(&mut Data, usize)| {
        out.insert(name.into(), median_ns(n, reps, |s| f(&mut data, s)));
    };
    time("rnea_ns", &mut |d, s| {
        let _ = dynamics::rnea(
            model,
            d,
            qs[s].as_slice(),
            vs[s].as_slice(),
            as_[s].as_slice(),
            None,
        );
    });
    time("crba_ns", &mut |d, s| {
        let _ = dynamics::crba(model, d, qs[s].as_slice());
    });
    time("aba_ns", &mut |d, s| {
        let _ = dynamics::aba(
            model,
            d,
            qs[s].as_slice(),
            vs[s].as_slice(),
            as_[s].as_slice(),
            None,
        );
    });
    time("nle_ns", &mut |d, s| {
        let _ = dynamics::nonlinear_effects(model, d, qs[s].as_slice(), vs[s].as_slice());
    });
}

/// Frame Jacobians, the CoM Jacobian, the centroidal map, computeAllTerms, the Coriolis matrix.
fn kinematic_timings(model: &Model, st: &RandomStates, out: &mut BTreeMap<String, f64>) {
    let (n, reps) = (st.q.len(), 200);
    let mut data = Data::new(model);
    let (qs, vs) = (&st.q, &st.v);
    let mut jac = Matrix6xX::zeros(model.nv);
    let nf = model.frames.len();
    out.insert(
        "fk_frames_jacobians_ns".into(),
        median_ns(n, reps / 4, |s| {
            let _ = dynamics::compute_joint_jacobians(model, &mut data, qs[s].as_slice());
            dynamics::update_frame_placements(model, &mut data);
            for f in 0..nf {
                let lwa = dynamics::ReferenceFrame::LocalWorldAligned;
                dynamics::frame_jacobian(model, &data, f, lwa, &mut jac);
            }
        }),
    );
    out.insert(
        "com_jacobian_ns".into(),
        median_ns(n, reps, |s| {
            let _ = dynamics::com::jacobian_center_of_mass(model, &mut data, qs[s].as_slice());
        }),
    );
    out.insert(
        "centroidal_map_ns".into(),
        median_ns(n, reps, |s| {
            let _ = dynamics::crba(model, &mut data, qs[s].as_slice());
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
        median_ns(n, reps, |s| {
            let _ =
                dynamics::compute_all_terms(model, &mut data, qs[s].as_slice(), vs[s].as_slice());
        }),
    );
    out.insert(
        "coriolis_ns".into(),
        median_ns(n, reps / 4, |s| {
            let _ = dynamics::compute_coriolis_matrix(
                model,
                &mut data,
                qs[s].as_slice(),
                vs[s].as_slice(),
            );
        }),
    );
}
