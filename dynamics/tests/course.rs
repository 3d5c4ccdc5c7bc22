//! The course notes' worked examples, each against its closed form at random states, and the
//! Lagrange formulation against CRBA / RNEA / the Coriolis matrix on every conformance robot.

use dynamics::lagrange::{self, Christoffel};
use dynamics::spatial::Force;
use dynamics::statics::{self, Damping};
use dynamics::{BuildOptions, Data, Model, Se3};
use nalgebra::{DMatrix, DVector, Vector3};
use rand::{Rng, SeedableRng};
use robots::course;

fn fixed(urdf: &str) -> Model {
    Model::from_urdf_str(
        urdf,
        BuildOptions {
            floating_base: false,
        },
    )
    .unwrap()
}

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / b.amax().max(1.0)
}

/// The planar 2R arm's 2 × 2 Jacobian (rows x, y of the end effector).
fn jacobian_2r(model: &Model, data: &mut Data, q: &[f64]) -> DMatrix<f64> {
    dynamics::compute_joint_jacobians(model, data, q).unwrap();
    let j = statics::frame_jacobian_lwa(model, data, model.frame_id("ee").unwrap());
    j.rows(0, 2).into_owned()
}

#[test]
fn two_link_arm_pushing_a_wall_in_x() {
    let model = fixed(course::ARM_2R_URDF);
    let mut data = Data::new(&model);
    let mut rng = rand::rngs::StdRng::seed_from_u64(1);
    let (l1, l2) = (1.0, 1.0);
    for _ in 0..100 {
        let q: [f64; 2] = [rng.random_range(-3.1..3.1), rng.random_range(-3.1..3.1)];
        let j = jacobian_2r(&model, &mut data, &q);
        let (s1, s12, c1, c12) = (
            q[0].sin(),
            (q[0] + q[1]).sin(),
            q[0].cos(),
            (q[0] + q[1]).cos(),
        );
        let closed = DMatrix::from_row_slice(
            2,
            2,
            &[-l1 * s1 - l2 * s12, -l2 * s12, l1 * c1 + l2 * c12, l2 * c12],
        );
        assert!(rel(&j, &closed) < 1e-12);
        // τ = Jᵀ [1, 0]ᵀ, through the 6-D statics API with F = (1, 0, 0) N.
        let j6 = statics::frame_jacobian_lwa(&model, &data, model.frame_id("ee").unwrap());
        let tau = statics::torques_for_wrench(&j6, &Force::new(Vector3::x(), Vector3::zeros()));
        assert!(
            (tau[0] - (-l1 * s1 - l2 * s12)).abs() < 1e-12 && (tau[1] - (-l2 * s12)).abs() < 1e-12
        );
        // det J = l1 l2 s2, and the manipulability is |det J|.
        assert!((j.determinant() - l1 * l2 * q[1].sin()).abs() < 1e-12);
        assert!(
            (statics::ellipsoids(&j).manipulability - (l1 * l2 * q[1].sin()).abs()).abs() < 1e-9
        );
    }
}

#[test]
fn two_link_arm_approaching_the_q2_zero_singularity() {
    let model = fixed(course::ARM_2R_URDF);
    let mut data = Data::new(&model);
    let d = Damping::default();
    let mut last_w = f64::INFINITY;
    for q2 in [0.5, 0.1, 1e-2, 1e-3, 1e-5, 0.0] {
        let j = jacobian_2r(&model, &mut data, &[0.3, q2]);
        let e = statics::ellipsoids(&j);
        assert!(
            e.manipulability <= last_w + 1e-15,
            "manipulability must shrink towards the singularity"
        );
        last_w = e.manipulability;
        // The force ellipsoid grows without bound along the singular direction (the arm can hold
        // any force along the stretched links), the velocity ellipsoid collapses.
        let smallest = e.velocity_semi_axes.min();
        assert!((smallest * e.force_semi_axes.max() - 1.0).abs() < 1e-6 || smallest == 0.0);
        if q2 <= 1e-5 {
            assert!(statics::is_singular(&j, 1e-4));
        }
        if q2 >= 0.1 {
            assert!(!statics::is_singular(&j, 1e-4));
        }
        // DLS steps stay finite and bounded; the damping switches on below ε.
        let sigma = j.clone().svd(false, false).singular_values.min();
        let lambda = statics::singularity_damping(sigma, &d);
        assert_eq!(lambda > 0.0, sigma < d.epsilon);
        let j6 = DMatrix::from_fn(6, 2, |r, c| if r < 2 { j[(r, c)] } else { 0.0 });
        let step = dynamics::ik::dls_step(
            &j6,
            &[0.1, 0.1, 0.0, 0.0, 0.0, 0.0],
            &[true, true, false, false, false, false],
            &d,
        );
        assert!(
            step.iter().all(|x| x.is_finite()) && step.norm() < 1e3,
            "q2 = {q2}: step {step}"
        );
    }
    // At q2 = 0 exactly det J = 0; √det of the rounded J Jᵀ is at the √ε level.
    assert!(last_w < 1e-7, "{last_w}");
}

#[test]
fn revolute_prismatic_arm_closed_form_from_both_formulations() {
    let mut model = fixed(course::RP_ARM_URDF);
    let g = 9.81;
    model.gravity = Vector3::new(0.0, -g, 0.0);
    let (m1, l1, i1, m2, i2) = course::RP_ARM_PARAMETERS;
    let mut data = Data::new(&model);
    let mut rng = rand::rngs::StdRng::seed_from_u64(2);
    for _ in 0..50 {
        let q: [f64; 2] = [rng.random_range(-3.0..3.0), rng.random_range(0.1..1.5)];
        let qd = [rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0)];
        let (s1, c1, d2) = (q[0].sin(), q[0].cos(), q[1]);
        let m_closed =
            DMatrix::from_row_slice(2, 2, &[m1 * l1 * l1 + i1 + m2 * d2 * d2 + i2, 0.0, 0.0, m2]);
        let g_closed = DVector::from_vec(vec![(m1 * l1 + m2 * d2) * g * c1, m2 * g * s1]);
        let b_closed = DMatrix::from_row_slice(2, 1, &[2.0 * m2 * d2, 0.0]);
        let c_closed = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, -m2 * d2, 0.0]);
        let v_closed = &b_closed * DVector::from_vec(vec![qd[0] * qd[1]])
            + &c_closed * DVector::from_vec(vec![qd[0] * qd[0], qd[1] * qd[1]]);
        // CRBA / RNEA.
        dynamics::crba(&model, &mut data, &q).unwrap();
        assert!(rel(&data.mass_matrix, &m_closed) < 1e-12, "CRBA M");
        dynamics::compute_generalized_gravity(&model, &mut data, &q).unwrap();
        assert!((&data.gravity - &g_closed).amax() < 1e-12, "RNEA G");
        dynamics::nonlinear_effects(&model, &mut data, &q, &qd).unwrap();
        let v_rnea = &data.nle - &g_closed;
        assert!((&v_rnea - &v_closed).amax() < 1e-12, "RNEA V");
        // Lagrange.
        assert!(
            rel(
                &lagrange::mass_matrix(&model, &mut data, &q).unwrap(),
                &m_closed
            ) < 1e-12,
            "Lagrange M"
        );
        assert!(
            (lagrange::gravity_vector(&model, &mut data, &q).unwrap() - &g_closed).amax() < 1e-12,
            "Lagrange G"
        );
        let ch = Christoffel::compute(&model, &mut data, &q).unwrap();
        assert!(rel(&ch.coriolis_b(), &b_closed) < 1e-12, "B(q)");
        assert!(rel(&ch.centrifugal_c(), &c_closed) < 1e-12, "C(q)");
        assert!((ch.v(&qd) - &v_closed).amax() < 1e-12, "V = B[q̇q̇] + C[q̇²]");
    }
}

#[test]
fn velocity_and_force_ellipsoids_are_dual() {
    let model = fixed(course::ARM_7DOF_URDF);
    let mut data = Data::new(&model);
    let mut rng = rand::rngs::StdRng::seed_from_u64(5);
    for _ in 0..20 {
        let q = dynamics::random_configuration(&model, &mut rng);
        dynamics::compute_joint_jacobians(&model, &mut data, q.as_slice()).unwrap();
        let j = statics::frame_jacobian_lwa(&model, &data, model.frame_id("tool").unwrap());
        let e = statics::ellipsoids(&j);
        // Same axes: each axis is an eigenvector of both J Jᵀ and (J Jᵀ)⁻¹; semi-axes reciprocal.
        let jjt = &j * j.transpose();
        for k in 0..6 {
            let a = e.axes.column(k);
            let lam = e.velocity_semi_axes[k].powi(2);
            assert!((&jjt * a - a * lam).amax() < 1e-9 * lam.max(1.0));
            assert!((e.velocity_semi_axes[k] * e.force_semi_axes[k] - 1.0).abs() < 1e-9);
        }
        // A unit joint-torque ball maps onto the force ellipsoid boundary: for τ with τᵀτ = 1 the
        // force F with Jᵀ F = τ satisfies Fᵀ J Jᵀ F = 1.
        let f = DVector::from_fn(6, |_, _| rng.random_range(-1.0..1.0));
        let tau = j.tr_mul(&f);
        let f_unit = &f / tau.norm();
        assert!(((f_unit.transpose() * &jjt * &f_unit)[(0, 0)] - 1.0).abs() < 1e-9);
    }
}

#[test]
fn wrench_estimation_recovers_a_known_wrench_on_the_7dof_arm() {
    let model = fixed(course::ARM_7DOF_URDF);
    let mut data = Data::new(&model);
    let tool = model.frame_id("tool").unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(8);
    let wrench = Force::new(Vector3::new(5.0, -3.0, 10.0), Vector3::new(0.5, 0.2, -0.3));
    // Away from singularities: exact recovery (no damping engaged).
    for _ in 0..20 {
        let q = dynamics::random_configuration(&model, &mut rng);
        dynamics::compute_generalized_gravity(&model, &mut data, q.as_slice()).unwrap();
        let tau_g = data.gravity.clone();
        dynamics::compute_joint_jacobians(&model, &mut data, q.as_slice()).unwrap();
        let j = statics::frame_jacobian_lwa(&model, &data, tool);
        // τ = τ_g + J_linᵀ F + J_rotᵀ M (the WAM example).
        let tau = statics::torques_with_gravity(&j, &tau_g, &wrench);
        let (f, report) = statics::estimate_contact_wrench(&j, &tau, &tau_g, &Damping::default());
        if report.sigma_min > 0.05 {
            assert_eq!(report.damping, 0.0);
            assert!(
                (f - DVector::from_column_slice(wrench.to_vector().as_slice())).amax() < 1e-9,
                "{report:?}"
            );
        }
        // The wrench that the torques exert (gravity removed) is the same wrench.
        let back = statics::wrench_from_torques(&j, &(&tau - &tau_g)).unwrap();
        if report.sigma_min > 0.05 {
            assert!(
                (back - DVector::from_column_slice(wrench.to_vector().as_slice())).amax() < 1e-9
            );
        }
    }
    // At the stretched-out singularity (all joints 0) the damped estimate stays finite; the error
    // is confined to the unobservable direction and bounded by |F|.
    let q = DVector::zeros(model.nv);
    dynamics::compute_generalized_gravity(&model, &mut data, q.as_slice()).unwrap();
    let tau_g = data.gravity.clone();
    dynamics::compute_joint_jacobians(&model, &mut data, q.as_slice()).unwrap();
    let j = statics::frame_jacobian_lwa(&model, &data, tool);
    let tau = statics::torques_with_gravity(&j, &tau_g, &wrench);
    let (f, report) = statics::estimate_contact_wrench(&j, &tau, &tau_g, &Damping::default());
    assert!(
        report.damping > 0.0 && report.sigma_min < 1e-9,
        "{report:?}"
    );
    assert!(f.iter().all(|x| x.is_finite()));
    let truth = DVector::from_column_slice(wrench.to_vector().as_slice());
    assert!(
        (&f - &truth).norm() <= truth.norm(),
        "error {}",
        (&f - &truth).norm()
    );
    // Damping biases each singular direction by σλ²/(σ² + λ²) ≤ λ/2 in torque space, so the
    // torques left unexplained are at most λ/2 · |F|.
    assert!(
        report.residual <= report.damping / 2.0 * truth.norm(),
        "{report:?}"
    );
}

#[test]
fn a_biped_estimates_its_foot_wrenches_from_joint_torques() {
    let robot = robots::Robot::builtin("biped").unwrap();
    let model = &robot.model;
    let mut data = Data::new(model);
    let q = robot.standing_configuration();
    dynamics::compute_generalized_gravity(model, &mut data, q.as_slice()).unwrap();
    let tau_g = data.gravity.clone();
    dynamics::compute_joint_jacobians(model, &mut data, q.as_slice()).unwrap();
    let off = model.actuated_offset();
    let na = model.n_actuated();
    // Stacked 6-D sole Jacobians, actuated columns (joint torques are what is measured).
    let mut jc = DMatrix::zeros(12, na);
    for (k, frame) in ["l_sole", "r_sole"].iter().enumerate() {
        let j = statics::frame_jacobian_lwa(model, &data, model.frame_id(frame).unwrap());
        jc.view_mut((6 * k, 0), (6, na))
            .copy_from(&j.columns(off, na));
    }
    let truth = DVector::from_vec(vec![
        2.0, -5.0, -240.0, 3.0, -1.0, 0.5, -1.0, 4.0, -236.0, -2.0, 0.8, -0.2,
    ]);
    let tau_g_act = tau_g.rows(off, na).into_owned();
    let tau = &tau_g_act + jc.tr_mul(&truth);
    let (f, report) = statics::estimate_contact_wrench(&jc, &tau, &tau_g_act, &Damping::default());
    assert_eq!(report.damping, 0.0, "{report:?}");
    assert!((&f - &truth).amax() < 1e-8 * truth.amax(), "{f} vs {truth}");
}

#[test]
fn lagrange_matches_crba_rnea_and_coriolis_on_every_conformance_robot() {
    for robot in robots::CONFORMANCE_ROBOTS {
        let (model, doc) =
            dynamics::conformance::load_model(&robots::robot_file(robot, "json")).unwrap();
        let mut data = Data::new(&model);
        for case in doc["cases"].as_array().unwrap().iter().take(6) {
            let (q, v, _) = dynamics::conformance::case_state(&model, &doc, case).unwrap();
            dynamics::crba(&model, &mut data, q.as_slice()).unwrap();
            let m = data.mass_matrix.clone();
            let ml = lagrange::mass_matrix(&model, &mut data, q.as_slice()).unwrap();
            assert!(rel(&ml, &m) < 1e-9, "{robot}: M {:e}", rel(&ml, &m));
            dynamics::compute_generalized_gravity(&model, &mut data, q.as_slice()).unwrap();
            let g = data.gravity.clone();
            let gl = lagrange::gravity_vector(&model, &mut data, q.as_slice()).unwrap();
            assert!((&gl - &g).amax() / g.amax().max(1.0) < 1e-9, "{robot}: G");
            if !model.has_free_flyer() {
                let ch = Christoffel::compute(&model, &mut data, q.as_slice()).unwrap();
                dynamics::compute_coriolis_matrix(&model, &mut data, q.as_slice(), v.as_slice())
                    .unwrap();
                let c = data.coriolis.clone();
                let cl = ch.coriolis_matrix(v.as_slice());
                assert!(
                    rel(&cl, &c) < 1e-9,
                    "{robot}: Christoffel C vs Coriolis {:e}",
                    rel(&cl, &c)
                );
                dynamics::nonlinear_effects(&model, &mut data, q.as_slice(), v.as_slice()).unwrap();
                let vv = &data.nle - &g;
                assert!(
                    (ch.v(v.as_slice()) - &vv).amax() / vv.amax().max(1.0) < 1e-9,
                    "{robot}: V"
                );
            }
        }
    }
}

#[test]
fn damped_least_squares_ik_reaches_a_reachable_pose_within_limits() {
    let model = fixed(course::ARM_7DOF_URDF);
    let mut data = Data::new(&model);
    let tool = model.frame_id("tool").unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(21);
    for _ in 0..10 {
        // A target the arm can reach: the pose at a random configuration.
        let q_goal = dynamics::random_configuration(&model, &mut rng);
        dynamics::update_placements(&model, &mut data, q_goal.as_slice()).unwrap();
        let target: Se3 = dynamics::kinematics::frame_placement_of(&model, &data, tool);
        let q0 = DVector::from_fn(model.nq, |i, _| {
            (q_goal[i] + rng.random_range(-0.3..0.3))
                .clamp(model.joints[i].lower, model.joints[i].upper)
        });
        let opts = dynamics::ik::IkOptions {
            max_iterations: 2000,
            ..Default::default()
        };
        let res =
            dynamics::ik::solve(&model, &mut data, tool, &target, q0.as_slice(), &opts).unwrap();
        assert!(
            res.converged,
            "error {} after {} iterations",
            res.error, res.iterations
        );
        for (i, j) in model.joints.iter().enumerate() {
            assert!(res.q[i] >= j.lower - 1e-12 && res.q[i] <= j.upper + 1e-12);
        }
    }
}
