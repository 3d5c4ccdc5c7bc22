//! The disturbance observer (`wbc::estimation`): exact on the course notes' 2R arm pushing a wall,
//! and, in the closed loop on the biped, an estimate of the push the controller counters.

use dynamics::{Data, Model};
use nalgebra::{DMatrix, DVector, Vector3};
use robots::Robot;
use wbc::estimation::{MomentumObserver, ObserverError};
use wbc::lab::trial::{run_trial, TickObserver, TrialOptions, TrialTick};

/// The 2R arm of the course notes (links of 1 m and 1 kg, horizontal) with a force `F_e` at its
/// tip that it does not know of, `τ_ext = J_linᵀ F_e`, integrated for `ticks` periods with the
/// observer's own discretisation (explicit Euler on `M v̇ = τ + τ_ext − h`). Returns the largest
/// gap between the estimate and the first-order filter of the true `τ_ext`
/// (`e_k = e_{k−1} + (1 − e^{−KΔt}) (τ_ext,k − e_{k−1})`), relative to ‖τ_ext‖, and the last
/// estimate with the tip's planar Jacobian.
fn arm_with_a_tip_force(
    tau: impl Fn(&DMatrix<f64>) -> DVector<f64>,
    wall: Vector3<f64>,
    ticks: usize,
) -> (f64, DVector<f64>, DMatrix<f64>) {
    let model = Model::from_urdf_file(robots::robot_file("arm_2r", "urdf"), false).unwrap();
    let tip = model.frame_id("ee").unwrap();
    let (mut data, mut aba_data) = (Data::new(&model), Data::new(&model));
    let (dt, gain): (f64, f64) = (1e-3, 100.0);
    let alpha = 1.0 - (-gain * dt).exp();
    let mut q = DVector::from_vec(vec![0.4, 1.1]);
    let mut v = DVector::from_vec(vec![0.0, 0.0]);
    let mut obs = MomentumObserver::new(model.nv, gain).unwrap();
    let mut filtered = DVector::zeros(2);
    let mut worst = 0.0f64;
    let mut last = (DVector::zeros(2), DMatrix::zeros(2, 2));
    for k in 0..=ticks {
        dynamics::compute_all_terms(&model, &mut data, q.as_slice(), v.as_slice()).unwrap();
        let j_xy = dynamics::statics::frame_jacobian_lwa(&model, &data, tip)
            .rows(0, 2)
            .into_owned();
        let tau_ext = j_xy.tr_mul(&DVector::from_column_slice(&wall.as_slice()[..2]));
        let tau_k = tau(&j_xy);
        let total = &tau_k + &tau_ext;
        let (qs, vs) = (q.as_slice(), v.as_slice());
        dynamics::aba(&model, &mut aba_data, qs, vs, total.as_slice(), None).unwrap();
        let v_next = &v + &aba_data.ddq * dt;
        let mut q_next = q.clone();
        let step = &v_next * dt;
        dynamics::configuration::integrate(&model, qs, step.as_slice(), q_next.as_mut_slice())
            .unwrap();
        if k == 0 {
            // The first update only records the velocity.
            obs.update(&data, vs, tau_k.as_slice(), dt).unwrap();
        }
        let r = obs
            .update(&data, v_next.as_slice(), tau_k.as_slice(), dt)
            .unwrap()
            .clone();
        filtered += (&tau_ext - &filtered) * alpha;
        worst = worst.max((&r - &filtered).norm() / tau_ext.norm());
        last = (r, j_xy);
        q = q_next;
        v = v_next;
    }
    (worst, last.0, last.1)
}

/// Moving under torques of its own, the arm's residual is the tip force's `τ_ext` exactly, so the
/// estimate is its first-order filter to rounding.
#[test]
fn the_observer_is_the_first_order_filter_of_the_unknown_force_on_a_moving_2r_arm() {
    let tau = |_: &DMatrix<f64>| DVector::from_vec(vec![0.7, -0.3]);
    let (worst, _, _) = arm_with_a_tip_force(tau, Vector3::new(-4.0, 1.5, 0.0), 300);
    assert!(worst < 1e-9, "estimate off its filter by {worst:e}");
}

/// The course notes' 2R arm pushing a wall: the motors hold the wall's force,
/// `τ = −J_linᵀ F_e`, and the arm stays still. After ten time constants the estimate is `τ_ext` to
/// `e^{−10}` = 4.5e-5, and statics recovers the wall's force from it, `F̂ = (J Jᵀ)⁻¹ J r`, to the
/// same share.
#[test]
fn the_observer_recovers_the_force_of_the_wall_the_2r_arm_pushes() {
    let wall = Vector3::new(-4.0, 1.5, 0.0);
    let hold = |j: &DMatrix<f64>| -j.tr_mul(&DVector::from_column_slice(&wall.as_slice()[..2]));
    let (worst, r, j_xy) = arm_with_a_tip_force(hold, wall, 100);
    assert!(worst < 1e-9, "estimate off its filter by {worst:e}");
    let f = dynamics::statics::wrench_from_torques(&j_xy, &r).unwrap();
    let err = (Vector3::new(f[0], f[1], 0.0) - wall).norm() / wall.norm();
    assert!(err < 1e-4, "wall force off by {err:e}");
}

#[test]
fn the_observer_rejects_bad_gains_and_inputs_of_the_wrong_length() {
    for k in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            MomentumObserver::new(2, k),
            Err(ObserverError::BadGain(_))
        ));
    }
    let model = Model::from_urdf_file(robots::robot_file("arm_2r", "urdf"), false).unwrap();
    let data = Data::new(&model);
    let mut obs = MomentumObserver::new(2, 100.0).unwrap();
    assert!(matches!(
        obs.update(&data, &[0.0; 3], &[0.0; 2], 1e-3),
        Err(ObserverError::Dimension { what: "v", .. })
    ));
    assert!(matches!(
        obs.update(&data, &[0.0; 2], &[0.0; 1], 1e-3),
        Err(ObserverError::Dimension {
            what: "tau_known",
            ..
        })
    ));
    // A blown-up velocity leaves the estimate as it was: finite.
    obs.update(&data, &[0.0; 2], &[0.0; 2], 1e-3).unwrap();
    let r = obs
        .update(&data, &[f64::NAN, 0.0], &[0.0; 2], 1e-3)
        .unwrap();
    assert!(r.iter().all(|x| x.is_finite()));
}

/// Watches the controller's external-force estimate against the push's generalised force on the
/// controller's model at the plant's state, `τ_push = RNEA(q, v, 0) − RNEA(q, v, 0, f_push)`.
struct PushWatch {
    /// Largest ‖r‖ before the push (N or N·m).
    before: f64,
    /// Relative error ‖r − τ_push‖ / ‖τ_push‖ in the push's second half.
    during: Vec<f64>,
    /// Push start and duration.
    window: (f64, f64),
}

impl TickObserver for PushWatch {
    fn observe(&mut self, t: &TrialTick) {
        let r = t.controller.external_force();
        let (start, duration) = self.window;
        // The estimate at the start of the tick was made from the period that just ended.
        let time = t.time - 1e-3;
        if time > 0.3 && time < start {
            self.before = self.before.max(r.norm());
        }
        if time > start + 0.5 * duration && time < start + duration - 2e-3 {
            let model = t.controller.model();
            let mut d = Data::new(model);
            let (q, v) = (t.plant.q(), t.plant.v());
            let a = vec![0.0; model.nv];
            dynamics::rnea(model, &mut d, q.as_slice(), v.as_slice(), &a, None).unwrap();
            let free = d.tau.clone();
            let mut fext = vec![dynamics::spatial::Force::zero(); model.njoints()];
            for p in t.plant.pushes() {
                let fl = d.o_m_i[p.body].rotation.tr_mul(&p.force);
                fext[p.body] = dynamics::spatial::Force::new(fl, p.point.cross(&fl));
            }
            dynamics::rnea(model, &mut d, q.as_slice(), v.as_slice(), &a, Some(&fext)).unwrap();
            let tau_push = free - &d.tau;
            self.during.push((r - &tau_push).norm() / tau_push.norm());
        }
    }
}

/// On the biped's twin plant, standing, the estimate is zero to 10⁻⁴ of the weight (measured:
/// 2·10⁻⁵ N); in the second half of a 150 N push, 5 time constants and more after it started, it is
/// the push's generalised force to 3 % (the filter's lag e^{−5} = 0.7 % and the motion; measured
/// 0.9 %). Without the observer the gap would be 100 %.
#[test]
fn in_the_closed_loop_the_observer_estimates_the_push_on_the_biped() {
    let robot = Robot::builtin("biped").unwrap();
    let opts = TrialOptions {
        push_force: Vector3::new(150.0, 0.0, 0.0),
        push_start: 0.5,
        duration: 0.7,
        ..Default::default()
    };
    let mut watch = PushWatch {
        before: 0.0,
        during: Vec::new(),
        window: (opts.push_start, opts.push_duration),
    };
    let s = run_trial(&robot, &opts, Some(&mut watch)).unwrap();
    assert!(s.survived);
    let weight = robot.model.total_mass() * 9.81;
    assert!(
        watch.before < 1e-4 * weight,
        "standing estimate {} N against a weight of {weight} N",
        watch.before
    );
    assert!(!watch.during.is_empty());
    let worst = watch.during.iter().cloned().fold(0.0, f64::max);
    assert!(worst < 0.03, "push estimate off by {worst}");
}
