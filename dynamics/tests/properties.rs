//! Algebraic identities of the dynamics over random kinematic trees and random states.

use dynamics::{
    aba, compute_all_terms, compute_coriolis_matrix, compute_generalized_gravity, crba, difference,
    frame_drift, frame_jacobian, integrate, nonlinear_effects, rnea, update_frame_placements,
    BuildOptions, Data, Model, ReferenceFrame,
};
mod support;
use nalgebra::{DMatrix, DVector, Matrix6xX, Vector3};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use support::{random_tree_urdf, strategies, RandomLink};

fn build(links: &[RandomLink], floating: bool) -> Model {
    Model::from_urdf_str(
        &random_tree_urdf(links),
        BuildOptions {
            floating_base: floating,
        },
    )
    .expect("valid random tree")
}

fn state(model: &Model, seed: u64) -> (DVector<f64>, DVector<f64>, DVector<f64>) {
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let q = dynamics::random_configuration(model, &mut rng);
    let v = DVector::from_fn(model.nv, |_, _| rng.random_range(-1.5..1.5));
    let a = DVector::from_fn(model.nv, |_, _| rng.random_range(-3.0..3.0));
    (q, v, a)
}

fn rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().chain(a).map(|x| x.abs()).fold(1.0, f64::max);
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / scale
}

fn step(model: &Model, q: &DVector<f64>, v: &DVector<f64>, h: f64) -> DVector<f64> {
    let mut out = DVector::zeros(model.nq);
    integrate(model, q.as_slice(), (v * h).as_slice(), out.as_mut_slice()).unwrap();
    out
}

fn mass_matrix(model: &Model, data: &mut Data, q: &DVector<f64>) -> DMatrix<f64> {
    crba(model, data, q.as_slice()).unwrap();
    data.mass_matrix.clone()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, .. ProptestConfig::default() })]

    #[test]
    fn mass_matrix_is_symmetric_positive_definite(links in strategies::tree(8), floating: bool, seed: u64) {
        let model = build(&links, floating);
        prop_assume!(model.nv > 0);
        let mut data = Data::new(&model);
        let (q, _, _) = state(&model, seed);
        let m = mass_matrix(&model, &mut data, &q);
        prop_assert!(rel((&m - m.transpose()).as_slice(), &vec![0.0; m.len()]) < 1e-12);
        prop_assert!(m.clone().cholesky().is_some(), "M not positive definite: {m}");
    }

    #[test]
    fn rnea_inverts_aba(links in strategies::tree(8), floating: bool, seed: u64) {
        let model = build(&links, floating);
        prop_assume!(model.nv > 0);
        let mut data = Data::new(&model);
        let (q, v, a) = state(&model, seed);
        let tau = DVector::from_fn(model.nv, |i, _| a[i] * 3.0);
        aba(&model, &mut data, q.as_slice(), v.as_slice(), tau.as_slice(), None).unwrap();
        let qdd = data.ddq.clone();
        rnea(&model, &mut data, q.as_slice(), v.as_slice(), qdd.as_slice(), None).unwrap();
        prop_assert!(rel(data.tau.as_slice(), tau.as_slice()) < 1e-9, "{} vs {}", data.tau, tau);
    }

    #[test]
    fn rnea_is_m_a_plus_nle_and_gravity_is_rnea_at_rest(links in strategies::tree(8), floating: bool, seed: u64) {
        let model = build(&links, floating);
        prop_assume!(model.nv > 0);
        let mut data = Data::new(&model);
        let (q, v, a) = state(&model, seed);
        let m = mass_matrix(&model, &mut data, &q);
        nonlinear_effects(&model, &mut data, q.as_slice(), v.as_slice()).unwrap();
        let expected = &m * &a + &data.nle;
        rnea(&model, &mut data, q.as_slice(), v.as_slice(), a.as_slice(), None).unwrap();
        prop_assert!(rel(data.tau.as_slice(), expected.as_slice()) < 1e-10);
        let zero = DVector::zeros(model.nv);
        rnea(&model, &mut data, q.as_slice(), zero.as_slice(), zero.as_slice(), None).unwrap();
        let tau0 = data.tau.clone();
        compute_generalized_gravity(&model, &mut data, q.as_slice()).unwrap();
        prop_assert!(rel(data.gravity.as_slice(), tau0.as_slice()) < 1e-12);
    }

    #[test]
    fn armature_enters_crba_rnea_and_aba_alike(links in strategies::tree(8), floating: bool, seed: u64) {
        let bare = build(&links, floating);
        prop_assume!(bare.nv > 0);
        let mut model = bare.clone();
        for (k, j) in model.joints.iter_mut().enumerate() {
            if j.kind.nv() == 1 {
                j.armature = 0.01 + 0.05 * ((seed.wrapping_add(k as u64) % 7) as f64);
            }
        }
        let mut data = Data::new(&model);
        let (q, v, a) = state(&model, seed);
        // M(armature) = M(0) + diag(armature).
        let m = mass_matrix(&model, &mut data, &q);
        let m0 = mass_matrix(&bare, &mut Data::new(&bare), &q);
        let mut diag = DMatrix::zeros(model.nv, model.nv);
        for j in &model.joints {
            if j.kind.nv() == 1 {
                diag[(j.idx_v, j.idx_v)] = j.armature;
            }
        }
        prop_assert!(rel((&m - &m0 - &diag).as_slice(), &vec![0.0; m.len()]) < 1e-12);
        // RNEA = M a + nle (armature does not change nle), and RNEA inverts ABA.
        nonlinear_effects(&model, &mut data, q.as_slice(), v.as_slice()).unwrap();
        let expected = &m * &a + &data.nle;
        rnea(&model, &mut data, q.as_slice(), v.as_slice(), a.as_slice(), None).unwrap();
        prop_assert!(rel(data.tau.as_slice(), expected.as_slice()) < 1e-10);
        let tau = data.tau.clone();
        aba(&model, &mut data, q.as_slice(), v.as_slice(), tau.as_slice(), None).unwrap();
        prop_assert!(rel(data.ddq.as_slice(), a.as_slice()) < 1e-9, "{} vs {}", data.ddq, a);
    }

    #[test]
    fn kinetic_energy_is_half_vt_m_v(links in strategies::tree(8), floating: bool, seed: u64) {
        let model = build(&links, floating);
        prop_assume!(model.nv > 0);
        let mut data = Data::new(&model);
        let (q, v, a) = state(&model, seed);
        let m = mass_matrix(&model, &mut data, &q);
        dynamics::forward_kinematics(&model, &mut data, q.as_slice(), v.as_slice(), a.as_slice()).unwrap();
        let ke = dynamics::kinetic_energy(&model, &data);
        let expected = 0.5 * v.dot(&(&m * &v));
        prop_assert!((ke - expected).abs() <= 1e-10 * expected.abs().max(1.0));
    }

    #[test]
    fn coriolis_gives_nle_and_mdot_minus_2c_is_skew(links in strategies::tree(7), floating: bool, seed: u64) {
        let model = build(&links, floating);
        prop_assume!(model.nv > 0);
        let mut data = Data::new(&model);
        let (q, v, _) = state(&model, seed);
        compute_coriolis_matrix(&model, &mut data, q.as_slice(), v.as_slice()).unwrap();
        let c = data.coriolis.clone();
        nonlinear_effects(&model, &mut data, q.as_slice(), v.as_slice()).unwrap();
        let nle = data.nle.clone();
        compute_generalized_gravity(&model, &mut data, q.as_slice()).unwrap();
        let cv = &c * &v;
        prop_assert!(rel(cv.as_slice(), (&nle - &data.gravity).as_slice()) < 1e-10);
        // Ṁ along q(t) = q ⊕ t v by central differences (error O(h²) ≈ 1e-10 for h = 1e-5).
        let h = 1e-5;
        let mdot = (mass_matrix(&model, &mut data, &step(&model, &q, &v, h)) - mass_matrix(&model, &mut data, &step(&model, &q, &v, -h))) / (2.0 * h);
        let s = &mdot - &c * 2.0;
        let skew_err = rel((&s + s.transpose()).as_slice(), &vec![0.0; s.len()]);
        prop_assert!(skew_err < 1e-6, "Ṁ − 2C not skew: {skew_err:e}");
        prop_assert!(rel(mdot.as_slice(), (&c + c.transpose()).as_slice()) < 1e-6);
    }

    #[test]
    fn jacobians_and_drifts_match_finite_differences(links in strategies::tree(8), floating: bool, seed: u64) {
        let model = build(&links, floating);
        prop_assume!(model.nv > 0);
        let mut data = Data::new(&model);
        let (q, v, _) = state(&model, seed);
        let h = 1e-6;
        let (qp, qm) = (step(&model, &q, &v, h), step(&model, &q, &v, -h));
        let frame = model.frames.len() - 1;
        let mut jac = Matrix6xX::zeros(model.nv);
        let place = |data: &mut Data, q: &DVector<f64>| {
            compute_all_terms(&model, data, q.as_slice(), v.as_slice()).unwrap();
            update_frame_placements(&model, data);
            (data.o_m_f[frame], data.com)
        };
        let (mp, cp) = place(&mut data, &qp);
        let (mm, cm) = place(&mut data, &qm);
        compute_all_terms(&model, &mut data, q.as_slice(), v.as_slice()).unwrap();
        frame_jacobian(&model, &data, frame, ReferenceFrame::LocalWorldAligned, &mut jac);
        let jv = &jac * &v;
        let dp = (mp.translation - mm.translation) / (2.0 * h);
        // vee of the skew part of R₊R₋ᵀ is sin θ · axis = θ · axis + O(θ³) (acos-based angles lose
        // precision at θ ≈ 1e-6).
        let r = mp.rotation * mm.rotation.transpose();
        let dr = Vector3::new(r[(2, 1)] - r[(1, 2)], r[(0, 2)] - r[(2, 0)], r[(1, 0)] - r[(0, 1)]) / (4.0 * h);
        prop_assert!(rel(jv.fixed_rows::<3>(0).as_slice(), dp.as_slice()) < 1e-6);
        prop_assert!(rel(jv.fixed_rows::<3>(3).as_slice(), dr.as_slice()) < 1e-6);
        let dc = (cp - cm) / (2.0 * h);
        prop_assert!(rel((&data.jcom * &v).as_slice(), dc.as_slice()) < 1e-6);
        // Drifts: d/dt (J v) along q ⊕ t v (q̈ = 0), by central differences of J v.
        let jv_at = |data: &mut Data, q: &DVector<f64>, jac: &mut Matrix6xX<f64>| {
            compute_all_terms(&model, data, q.as_slice(), v.as_slice()).unwrap();
            frame_jacobian(&model, data, frame, ReferenceFrame::LocalWorldAligned, jac);
            (&*jac * &v, &data.jcom * &v)
        };
        let h = 1e-5;
        let (qp, qm) = (step(&model, &q, &v, h), step(&model, &q, &v, -h));
        let (jp, cp) = jv_at(&mut data, &qp, &mut jac);
        let (jm, cm) = jv_at(&mut data, &qm, &mut jac);
        compute_all_terms(&model, &mut data, q.as_slice(), v.as_slice()).unwrap();
        let drift = frame_drift(&model, &data, frame, ReferenceFrame::LocalWorldAligned).to_vector();
        prop_assert!(rel(drift.as_slice(), ((jp - jm) / (2.0 * h)).as_slice()) < 1e-6);
        prop_assert!(rel(data.acom.as_slice(), ((cp - cm) / (2.0 * h)).as_slice()) < 1e-6);
    }

    #[test]
    fn centroidal_momentum_is_sum_of_body_momenta_about_com(links in strategies::tree(8), floating: bool, seed: u64) {
        let model = build(&links, floating);
        prop_assume!(model.nv > 0);
        let mut data = Data::new(&model);
        let (q, v, _) = state(&model, seed);
        compute_all_terms(&model, &mut data, q.as_slice(), v.as_slice()).unwrap();
        let (mut lin, mut ang) = (Vector3::zeros(), Vector3::zeros());
        for (i, j) in model.joints.iter().enumerate() {
            let h = data.o_m_i[i].act_force(&j.inertia.mul_motion(&data.v[i]));
            lin += h.linear;
            ang += h.moment_about(&data.com);
        }
        let hg = &data.ag * &v;
        prop_assert!(rel(hg.fixed_rows::<3>(0).as_slice(), lin.as_slice()) < 1e-10);
        prop_assert!(rel(hg.fixed_rows::<3>(3).as_slice(), ang.as_slice()) < 1e-10);
        prop_assert!(rel(data.hg.linear.as_slice(), lin.as_slice()) < 1e-10);
        // Centroidal drift: d/dt h_g along q ⊕ t v, central differences.
        let h = 1e-5;
        let mut hg_at = |q: &DVector<f64>| {
            compute_all_terms(&model, &mut data, q.as_slice(), v.as_slice()).unwrap();
            data.hg.to_vector()
        };
        let fd = (hg_at(&step(&model, &q, &v, h)) - hg_at(&step(&model, &q, &v, -h))) / (2.0 * h);
        compute_all_terms(&model, &mut data, q.as_slice(), v.as_slice()).unwrap();
        prop_assert!(rel(data.dhg.to_vector().as_slice(), fd.as_slice()) < 1e-6);
    }

    #[test]
    fn integrate_and_difference_round_trip(links in strategies::tree(5), seed: u64) {
        let model = build(&links, true);
        let (q0, v, _) = state(&model, seed);
        let q1 = step(&model, &q0, &v, 1.0);
        let mut d = DVector::zeros(model.nv);
        difference(&model, q0.as_slice(), q1.as_slice(), d.as_mut_slice()).unwrap();
        prop_assert!(rel(d.as_slice(), v.as_slice()) < 1e-9, "{d} vs {v}");
    }
}

#[test]
fn wrong_length_and_non_finite_states_are_errors() {
    let model = Model::from_urdf_file(robots::robot_file("solo12", "urdf"), true).unwrap();
    let mut data = Data::new(&model);
    let q = dynamics::neutral(&model);
    let v = DVector::zeros(model.nv);
    let short = DVector::zeros(model.nv - 1);
    assert!(matches!(
        rnea(
            &model,
            &mut data,
            q.as_slice(),
            v.as_slice(),
            short.as_slice(),
            None
        ),
        Err(dynamics::Error::Dimension { what: "a", .. })
    ));
    let mut bad = v.clone();
    bad[3] = f64::NAN;
    assert!(matches!(
        aba(
            &model,
            &mut data,
            q.as_slice(),
            bad.as_slice(),
            v.as_slice(),
            None
        ),
        Err(dynamics::Error::NonFinite {
            what: "v",
            index: 3
        })
    ));
    let mut zero_quat = q.clone();
    zero_quat[6] = 0.0;
    assert!(crba(&model, &mut data, zero_quat.as_slice()).is_err());
}
