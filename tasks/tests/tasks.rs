//! The tasks and bounds on their own: each task's cost terms against the generic formula, the
//! torque bounds' validation and clamping, the joint bounds' acceleration limits.

use dynamics::Data;
use nalgebra::{DVector, Vector3};
use rand::{Rng, SeedableRng};
use robots::Robot;
use tasks::{ActuationBounds, BoundsError, ComTask, FrameTask, JointBounds, PostureTask};

fn biped() -> Robot {
    Robot::builtin("biped").unwrap()
}

fn perturbed_state(
    robot: &Robot,
    q0: &DVector<f64>,
    seed: u64,
    scale: f64,
) -> (DVector<f64>, DVector<f64>) {
    let model = &robot.model;
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let dq = DVector::from_fn(model.nv, |_, _| rng.random_range(-scale..scale));
    let mut q = q0.clone();
    dynamics::integrate(model, q0.as_slice(), dq.as_slice(), q.as_mut_slice()).unwrap();
    let v = DVector::from_fn(model.nv, |_, _| rng.random_range(-4.0 * scale..4.0 * scale));
    (q, v)
}

/// A perturbed state of `robot` about `q0` with its dynamics terms computed, for a
/// [`tasks::TaskContext`] ([`Evaluated::ctx`]).
struct Evaluated {
    q: DVector<f64>,
    v: DVector<f64>,
    data: Data,
}

impl Evaluated {
    fn new(robot: &Robot, q0: &DVector<f64>, seed: u64, scale: f64) -> Evaluated {
        let (q, v) = perturbed_state(robot, q0, seed, scale);
        let mut data = Data::new(&robot.model);
        dynamics::compute_all_terms(&robot.model, &mut data, q.as_slice(), v.as_slice()).unwrap();
        Evaluated { q, v, data }
    }

    fn ctx<'a>(&'a self, model: &'a dynamics::Model) -> tasks::TaskContext<'a> {
        tasks::TaskContext {
            model,
            data: &self.data,
            q: self.q.as_slice(),
            v: self.v.as_slice(),
            time: 0.0,
        }
    }
}

#[test]
fn structured_cost_terms_equal_the_generic_formula() {
    // Each task's `add_to_cost` (a diagonal for the posture, sparse rank-1 rows for the others)
    // must add exactly w AᵀA to H's lower triangle (the upper one is the caller's) and −w Aᵀb;
    // each `residual_squared` (a selection for the posture) must be ‖A q̈ − b‖².
    let robot = biped();
    let model = &robot.model;
    let q0 = robot.standing_configuration();
    let state = Evaluated::new(&robot, &q0, 5, 0.05);
    let ctx = state.ctx(model);
    let torso = model.frame_id(&robot.config.torso_frame).unwrap();
    let mut list: Vec<Box<dyn tasks::Task>> = vec![
        Box::new(PostureTask::new(model, q0.as_slice(), 30.0)),
        Box::new(ComTask::new(model.nv, Vector3::new(0.01, 0.0, 0.7), 40.0)),
        Box::new(FrameTask::new(
            "torso",
            model,
            torso,
            [false, false, false, true, true, true],
            Vector3::zeros(),
            nalgebra::Matrix3::identity(),
            20.0,
        )),
    ];
    // A masked posture (TSID's setMask with weights): its rows are scaled, so the same formulas
    // must hold with the scaled A and b.
    let mut masked = PostureTask::new(model, q0.as_slice(), 30.0);
    let mask: Vec<f64> = (0..model.n_actuated())
        .map(|i| [0.0, 0.1, 1.0][i % 3])
        .collect();
    assert!(tasks::Task::set_mask(&mut masked, &mask));
    list.push(Box::new(masked));
    let mut com = ComTask::new(model.nv, Vector3::new(0.01, 0.0, 0.7), 40.0);
    assert!(!tasks::Task::set_mask(&mut com, &[1.0, 1.0]));
    assert!(!tasks::Task::set_mask(&mut com, &[1.0, 1.0, 2.0]));
    assert!(tasks::Task::set_mask(&mut com, &[1.0, 0.3, 0.0]));
    list.push(Box::new(com));
    for task in &mut list {
        task.update(&ctx);
        let (a, b) = (task.matrix(), task.vector());
        let w = 0.7;
        let mut h = nalgebra::DMatrix::from_element(model.nv, model.nv, 0.5);
        let mut g = DVector::from_element(model.nv, -0.25);
        let (h0, g0) = (h.clone(), g.clone());
        task.add_to_cost(w, &mut h, &mut g);
        let h_ref = h0 + a.transpose() * a * w;
        let g_ref = g0 - a.transpose() * b * w;
        assert!(
            (h.lower_triangle() - h_ref.lower_triangle()).amax() <= 1e-12 * h_ref.amax(),
            "{}",
            task.name()
        );
        assert!(
            (g - &g_ref).amax() <= 1e-12 * g_ref.amax().max(1.0),
            "{}",
            task.name()
        );
        // And `residual_squared` is ‖A q̈ − b‖².
        let qdd = DVector::from_fn(model.nv, |i, _| (i as f64 * 0.37).sin());
        let r_ref = (a * &qdd - b).norm_squared();
        let r = task.residual_squared(qdd.as_slice());
        assert!(
            (r - r_ref).abs() <= 1e-12 * r_ref.max(1.0),
            "{}: {r} against {r_ref}",
            task.name()
        );
    }
}

#[test]
fn a_posture_mask_weights_each_joints_cost_term_and_rejects_bad_masks() {
    // Row j of a mask m costs m_j (q̈_j − q̈_j*)², q̈_j* the unmasked row's target: the masked
    // task's residual is the unmasked one's, joint by joint, times m_j.
    let robot = biped();
    let model = &robot.model;
    let q0 = robot.standing_configuration();
    let state = Evaluated::new(&robot, &q0, 11, 0.05);
    let ctx = state.ctx(model);
    let na = model.n_actuated();
    let off = model.actuated_offset();
    let mut plain = PostureTask::new(model, q0.as_slice(), 30.0);
    let mut masked = PostureTask::new(model, q0.as_slice(), 30.0);
    use tasks::Task;
    // Bad masks leave the task as it was.
    assert!(!masked.set_mask(&vec![1.0; na + 1]));
    assert!(!masked.set_mask(&vec![1.5; na]));
    assert!(!masked.set_mask(&vec![f64::NAN; na]));
    assert!(!masked.set_mask(&vec![-0.1; na]));
    let mask: Vec<f64> = (0..na).map(|i| i as f64 / (na - 1) as f64).collect();
    assert!(masked.set_mask(&mask));
    plain.update(&ctx);
    masked.update(&ctx);
    for j in 0..na {
        let mut qdd = vec![0.0; model.nv];
        qdd[off + j] = 0.3;
        // Only joint j's row differs between the two vectors' residuals.
        let zero = vec![0.0; model.nv];
        let row = |t: &PostureTask, x: &[f64]| t.residual_squared(x);
        let plain_j = row(&plain, &qdd) - row(&plain, &zero);
        let masked_j = row(&masked, &qdd) - row(&masked, &zero);
        assert!(
            (masked_j - mask[j] * plain_j).abs() <= 1e-12 * plain_j.abs().max(1.0),
            "joint {j}: {masked_j} against {} × {plain_j}",
            mask[j]
        );
    }
    // All ones is the unmasked task, bit for bit.
    assert!(masked.set_mask(&vec![1.0; na]));
    masked.update(&ctx);
    assert_eq!(masked.matrix(), plain.matrix());
    assert_eq!(masked.vector(), plain.vector());
}

#[test]
fn torque_limits_are_validated_by_name_and_clamp_non_finite_torques_to_zero() {
    let robot = biped();
    let model = &robot.model;
    let mut bounds = ActuationBounds::from_model(model);
    let na = model.n_actuated();
    assert_eq!(bounds.limits().len(), na);
    for i in 0..na {
        assert_eq!(bounds.limits()[i], model.actuated_joint(i).effort_limit);
    }
    assert_eq!(
        bounds.set_limits(model, &[1.0]),
        Err(BoundsError::WrongLength {
            expected: na,
            got: 1
        })
    );
    let mut bad = vec![2.0; na];
    bad[3] = -1.0;
    let err = bounds.set_limits(model, &bad).unwrap_err();
    assert!(
        err.to_string().contains(&model.actuated_joint(3).name),
        "{err}"
    );
    bounds.set_limits(model, &vec![2.0; na]).unwrap();
    let mut tau = vec![0.5; na];
    tau[0] = 5.0;
    tau[1] = -5.0;
    tau[2] = f64::NAN;
    bounds.clamp(&mut tau);
    assert_eq!(&tau[..4], &[2.0, -2.0, 0.0, 0.5]);
}

#[test]
fn joint_bounds_admit_rest_and_brake_a_joint_towards_its_limit() {
    let robot = biped();
    let model = &robot.model;
    let bounds = JointBounds {
        dt: 1e-3,
        max_acceleration: 20.0,
    };
    let q0 = robot.standing_configuration();
    let na = model.n_actuated();
    let (mut lo, mut hi) = (vec![0.0; na], vec![0.0; na]);
    let report = bounds.fill(model, q0.as_slice(), &vec![0.0; model.nv], &mut lo, &mut hi);
    assert_eq!(report.conflicts, 0);
    for i in 0..na {
        assert!(
            lo[i] <= 0.0 && 0.0 <= hi[i],
            "joint {i}: [{}, {}]",
            lo[i],
            hi[i]
        );
    }
    // 1 cm before the upper limit at 1 rad/s: the braking distance v²/(2ā) = 2.5 cm is more than
    // is left, so the bound decelerates at more than ā.
    let i = (0..na)
        .find(|&i| model.actuated_joint(i).upper.is_finite())
        .unwrap();
    let j = model.actuated_joint(i);
    let mut q = q0.clone();
    q[j.idx_q] = j.upper - 0.01;
    let mut v = vec![0.0; model.nv];
    v[model.actuated_offset() + i] = 1.0;
    bounds.fill(model, q.as_slice(), &v, &mut lo, &mut hi);
    assert!(hi[i] < -20.0, "upper bound {} must brake", hi[i]);
    // Past viability the bound is the constant deceleration that stops at the limit,
    // v²/(2 gap) = 50 rad/s², not a return to viability within one period (~1000 rad/s²).
    assert!((hi[i] + 50.0).abs() < 1e-9, "upper bound {}", hi[i]);
    // A rolling foot's ankle (Alexander's, 0.43 rad from its limit at 4.86 rad/s):
    // 27.5 rad/s², against 740 for regaining viability in 1 ms.
    let (_, h, _) = bounds.joint(0.006, 4.86, -0.436, 0.436, 9.0);
    assert!((h + 4.86f64.powi(2) / (2.0 * 0.43)).abs() < 1e-9, "{h}");
}

/// One joint as the discrete-time double integrator the bounds assume, driven by the worst
/// admissible acceleration (always the upper bound, or always the lower one).
fn drive(
    bounds: &JointBounds,
    mut q: f64,
    mut v: f64,
    upper_side: bool,
    steps: usize,
) -> (f64, f64) {
    let (lower, upper, v_max) = (-1.0, 1.0, 3.0);
    let (mut q_min, mut q_max) = (q, q);
    for _ in 0..steps {
        let (lo, hi, _) = bounds.joint(q, v, lower, upper, v_max);
        assert!(lo <= hi, "swapped bounds at q={q}, v={v}: [{lo}, {hi}]");
        let a = if upper_side { hi } else { lo };
        let dt = bounds.dt;
        q += dt * v + 0.5 * dt * dt * a;
        v += dt * a;
        q_min = q_min.min(q);
        q_max = q_max.max(q);
    }
    (q_min, q_max)
}

proptest::proptest! {
    /// Viability (Del Prete 2018): from any state that can still stop before the limit with the
    /// assumed deceleration, pushing against the bound for 2 s never leaves [q_min, q_max]
    /// (to rounding); and the bounds are never swapped, even from states outside the limits.
    #[test]
    fn joint_bounds_are_viable_and_never_swapped(
        q in -1.0f64..1.0,
        v in -3.0f64..3.0,
        a_max in 5.0f64..200.0,
        upper_side: bool,
    ) {
        let bounds = JointBounds { dt: 1e-3, max_acceleration: a_max };
        let gap = if v > 0.0 { 1.0 - q } else { q + 1.0 };
        let viable = v * v <= 2.0 * a_max * gap;
        let (q_lo, q_hi) = drive(&bounds, q, v, upper_side, 2000);
        if viable {
            proptest::prop_assert!(q_hi <= 1.0 + 1e-9 && q_lo >= -1.0 - 1e-9, "left [-1, 1]: [{q_lo}, {q_hi}] from q={q}, v={v}");
        }
        // From outside the limits, at any speed, the bounds stay ordered.
        let _ = drive(&bounds, 1.0 + q.abs(), 4.0 * v, upper_side, 50);
        let _ = drive(&bounds, -1.0 - q.abs(), 4.0 * v, upper_side, 50);
    }
}

/// The contact rows hold the placement the foot had when the contact was made: at rest the
/// right-hand side is the Baumgarte stiffness times the error, `k_p (p* − p)` and
/// `−k_p log₃(R R*ᵀ)`, minus the drift (zero at rest), so a foot that crept is driven back.
#[test]
fn contact_rows_pull_a_crept_foot_back_to_where_the_contact_was_made() {
    let robot = biped();
    let model = &robot.model;
    let q0 = robot.standing_configuration();
    let frame = model.frame_id(&robot.config.contacts[0].frame).unwrap();
    let mut contact = tasks::Contact::new(
        model,
        "left",
        frame,
        tasks::ContactShape::Surface(robot.config.contacts[0].points()),
        0.8,
        1.0,
        1000.0,
    );
    let zero = vec![0.0; model.nv];
    let mut data = Data::new(model);
    dynamics::compute_all_terms(model, &mut data, q0.as_slice(), &zero).unwrap();
    let rest = contact.update(model, &data);
    assert!(rest.iter().all(|x| x.abs() < 1e-12), "{rest:?}");
    let (p0, r0) = contact.reference.unwrap();
    // Creep: the whole robot shifted by 3 mm and turned by 0.02 rad about z.
    let mut q = q0.clone();
    q[0] += 0.003;
    let yaw = nalgebra::UnitQuaternion::from_euler_angles(0.0, 0.0, 0.02)
        * nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            q0[6], q0[3], q0[4], q0[5],
        ));
    let c = yaw.quaternion().coords;
    q[3] = c[0];
    q[4] = c[1];
    q[5] = c[2];
    q[6] = c[3];
    dynamics::compute_all_terms(model, &mut data, q.as_slice(), &zero).unwrap();
    let rhs = contact.update(model, &data);
    let m = dynamics::kinematics::frame_placement_of(model, &data, frame);
    let ep = p0 - m.translation;
    let er = -dynamics::spatial::log3(&(m.rotation * r0.transpose()));
    assert!((er.z + 0.02).abs() < 1e-9, "yaw error {er}");
    for k in 0..3 {
        assert!(
            (rhs[k] - contact.kp * ep[k]).abs() < 1e-9,
            "row {k}: {rhs:?}"
        );
        assert!(
            (rhs[3 + k] - contact.kp * er[k]).abs() < 1e-9,
            "row {}: {rhs:?}",
            3 + k
        );
    }
    assert!(ep.norm() > 5e-4, "the foot crept: {ep}");
}

/// The biped turned by `angle` about the line through its left sole's front corners (world
/// axes), with velocity `v`: the sole rolls onto its front edge.
fn rolled_on_front_edge(robot: &Robot, angle: f64) -> (DVector<f64>, Vector3<f64>, Vector3<f64>) {
    let model = &robot.model;
    let q0 = robot.standing_configuration();
    let frame = model.frame_id(&robot.config.contacts[0].frame).unwrap();
    let mut data = Data::new(model);
    dynamics::update_placements(model, &mut data, q0.as_slice()).unwrap();
    let m = dynamics::kinematics::frame_placement_of(model, &data, frame);
    let pts = robot.config.contacts[0].points();
    let (front_l, front_r) = (m.act_point(&pts[0]), m.act_point(&pts[1]));
    let axis = (front_l - front_r).normalize();
    let rot = nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle);
    let base_p = Vector3::new(q0[0], q0[1], q0[2]);
    let base_r = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        q0[6], q0[3], q0[4], q0[5],
    ));
    let p = front_l + rot * (base_p - front_l);
    let r = nalgebra::UnitQuaternion::from_rotation_matrix(&rot) * base_r;
    let mut q = q0.clone();
    q[0] = p.x;
    q[1] = p.y;
    q[2] = p.z;
    let c = r.quaternion().coords;
    q[3] = c[0];
    q[4] = c[1];
    q[5] = c[2];
    q[6] = c[3];
    (q, (front_l + front_r) / 2.0, axis)
}

/// A sole rolled onto its front edge (its back corners 5.6 mm up, past the 1 mm lift height),
/// moving slowly:
/// its back corners lift, the support is the front edge, and the motion rows hold the edge's
/// midpoint — linear rows its Jacobian and drift `J̇_p v` (both checked by central differences
/// along a random velocity, O(ε²) = 10⁻⁸) — and the two rotations orthogonal to the edge; the
/// rotation about the edge has a zero row and is left to the flattening cost, `½ w (a·ω̇ − b)²`.
#[test]
fn a_sole_rolled_onto_its_front_edge_is_held_at_the_edge_and_free_to_roll_about_it() {
    use tasks::Support;
    let robot = biped();
    let model = &robot.model;
    let frame = model.frame_id(&robot.config.contacts[0].frame).unwrap();
    let pts = robot.config.contacts[0].points();
    let mut contact = tasks::Contact::new(
        model,
        "left",
        frame,
        tasks::ContactShape::Surface(pts.clone()),
        0.8,
        1.0,
        1000.0,
    );
    contact.kp = 0.0;
    contact.kd = 0.0;
    // On by default: a tilt of LIFT_TILT across the biped's 12 cm wide sole.
    let lift = tasks::support::LIFT_TILT * 0.12;
    assert!(
        (contact.lift_height - lift).abs() < 1e-15,
        "{} {lift}",
        contact.lift_height
    );
    let mut data = Data::new(model);
    let zero = vec![0.0; model.nv];
    let q0 = robot.standing_configuration();
    dynamics::compute_all_terms(model, &mut data, q0.as_slice(), &zero).unwrap();
    contact.update(model, &data);
    assert_eq!(contact.support(), Support::Flat);
    let length = (pts[0] - pts[2]).norm();
    let angle = 0.0056 / length;
    let (q, pivot_world, axis_world) = rolled_on_front_edge(&robot, angle);
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    // Slow enough that the front corners' look-ahead, `T |ḣ|`, stays under the lift height.
    let v = DVector::from_fn(model.nv, |_, _| rng.random_range(-0.05..0.05));
    dynamics::compute_all_terms(model, &mut data, q.as_slice(), v.as_slice()).unwrap();
    let rhs = contact.update(model, &data);
    let Support::Edge { pivot, axis } = contact.support() else {
        panic!("support {:?}", contact.support());
    };
    assert!(
        (pivot - (pts[0] + pts[1]) / 2.0).norm() < 1e-12,
        "pivot {pivot}"
    );
    assert!(axis.cross(&(pts[0] - pts[1])).norm() < 1e-9, "axis {axis}");
    assert!(!contact.is_lifted(0) && !contact.is_lifted(1));
    assert!(contact.is_lifted(2) && contact.is_lifted(3));
    // The pivot's position and velocity at q ⊕ t v, by the frame's placement and twist.
    let pivot_at = |t: f64, data: &mut Data| {
        let mut qt = q.clone();
        let dq = &v * t;
        dynamics::integrate(model, q.as_slice(), dq.as_slice(), qt.as_mut_slice()).unwrap();
        dynamics::compute_all_terms(model, data, qt.as_slice(), v.as_slice()).unwrap();
        let m = dynamics::kinematics::frame_placement_of(model, data, frame);
        let tw = dynamics::frame_velocity(
            model,
            data,
            frame,
            dynamics::ReferenceFrame::LocalWorldAligned,
        );
        let arm = m.rotation * pivot;
        (
            m.translation + arm,
            tw.linear + tw.angular.cross(&arm),
            tw.angular,
        )
    };
    let eps = 1e-5;
    let mut scratch = Data::new(model);
    let (p_plus, v_plus, _) = pivot_at(eps, &mut scratch);
    let (p_minus, v_minus, _) = pivot_at(-eps, &mut scratch);
    let (p_now, _, omega) = pivot_at(0.0, &mut scratch);
    assert!(
        (p_now - pivot_world).norm() < 1e-12,
        "pivot at {p_now} vs {pivot_world}"
    );
    let velocity = (p_plus - p_minus) / (2.0 * eps);
    let drift = (v_plus - v_minus) / (2.0 * eps);
    let rows = contact.motion_jacobian();
    let jv = rows * &v;
    for k in 0..3 {
        assert!(
            (jv[k] - velocity[k]).abs() < 1e-8,
            "row {k}: {} vs {}",
            jv[k],
            velocity[k]
        );
        assert!(
            (rhs[k] + drift[k]).abs() < 1e-6,
            "rhs {k}: {} vs {}",
            rhs[k],
            -drift[k]
        );
    }
    // Angular rows: the free axis's is zero; the other two are ω's components across the edge.
    assert!(rows.row(3).iter().all(|x| *x == 0.0) && rhs[3] == 0.0);
    let a = axis_world.normalize();
    let across = omega - a * a.dot(&omega);
    assert!(((jv[4].powi(2) + jv[5].powi(2)).sqrt() - across.norm()).abs() < 1e-9);
    // The flattening cost is the free rotation's: vᵀHv = w (a·ω)².
    let mut h = nalgebra::DMatrix::zeros(model.nv, model.nv);
    let mut g = DVector::zeros(model.nv);
    contact.add_roll_cost(&mut h, &mut g);
    // It writes H's lower triangle (as `Task::add_to_cost`): the whole H by symmetry.
    let mut h = h.lower_triangle();
    h.fill_upper_triangle_with_lower_triangle();
    let quad = v.dot(&(&h * &v));
    let expected = contact.roll_weight * a.dot(&omega).powi(2);
    assert!(
        (quad - expected).abs() < 1e-9 * expected.max(1.0),
        "{quad} vs {expected}"
    );
    // Back on the ground (below a quarter of the lift height), the sole is flat again.
    let (q_back, _, _) = rolled_on_front_edge(&robot, 0.0002 / length);
    dynamics::compute_all_terms(model, &mut data, q_back.as_slice(), &zero).unwrap();
    contact.update(model, &data);
    assert_eq!(contact.support(), Support::Flat);
    assert!(!contact.is_lifted(2) && !contact.is_lifted(3));
}

/// The support of a rectangle's corners (front-left, front-right, back-left, back-right) by
/// which have lifted: one corner lifted leaves three — flat; two adjacent, an edge; two
/// diagonal, the other diagonal; three, a corner; all four (a foot in the air) is held as made.
/// The lift height is a tilt of `LIFT_TILT` across the sole's least width: the short side of a
/// rectangle, a trapezoid's width across its long sides, a line of points' length, and the same
/// numbers for a sole whose normal is not the frame's z.
#[test]
fn a_soles_lift_height_is_its_lift_tilt_across_its_least_width() {
    use tasks::support::{lift_height, CORNER_SPAN, LIFT_TILT};
    let z = Vector3::z();
    let close = |a: f64, b: f64| (a - b).abs() < 1e-15;
    let rect: Vec<_> = [(0.1, 0.05), (0.1, -0.05), (-0.1, -0.05), (-0.1, 0.05)]
        .iter()
        .map(|&(x, y)| Vector3::new(x, y, -0.03))
        .collect();
    assert!(close(lift_height(&rect, &z), LIFT_TILT * 0.1));
    // G1's sole: 6 cm wide at the toe, 5 cm at the heel, 17 cm long. Its least width lies
    // across a long side: the distance from the far toe corner to the line of the other side.
    let g1: Vec<_> = [(-0.05, 0.025), (-0.05, -0.025), (0.12, 0.03), (0.12, -0.03)]
        .iter()
        .map(|&(x, y)| Vector3::new(x, y, -0.035))
        .collect();
    let side = Vector3::new(0.17, 0.005, 0.0).normalize();
    let r = Vector3::new(0.17, -0.055, 0.0);
    let across = (r - side * side.dot(&r)).norm();
    assert!(across < 0.06 && across > 0.05);
    assert!(close(lift_height(&g1, &z), LIFT_TILT * across));
    // Two points: the line's length; one point: the corner span.
    let line = [Vector3::new(0.1, 0.0, 0.0), Vector3::new(-0.1, 0.0, 0.0)];
    assert!(close(lift_height(&line, &z), LIFT_TILT * 0.2));
    assert!(close(lift_height(&line[..1], &z), LIFT_TILT * CORNER_SPAN));
    // The rectangle in a frame whose x axis is the sole's normal.
    let turned: Vec<_> = rect.iter().map(|p| Vector3::new(p.z, p.y, p.x)).collect();
    assert!(close(lift_height(&turned, &Vector3::x()), LIFT_TILT * 0.1));
}

#[test]
fn a_soles_support_follows_its_bearing_corners() {
    use tasks::Support;
    let c = [
        Vector3::new(0.1, 0.05, 0.0),
        Vector3::new(0.1, -0.05, 0.0),
        Vector3::new(-0.1, 0.05, 0.0),
        Vector3::new(-0.1, -0.05, 0.0),
    ];
    assert_eq!(Support::of(&c, 0), Support::Flat);
    assert_eq!(Support::of(&c, 0b0001), Support::Flat);
    assert_eq!(Support::of(&c, 0b1111), Support::Flat);
    let Support::Edge { pivot, axis } = Support::of(&c, 0b1100) else {
        panic!()
    };
    assert!((pivot - Vector3::new(0.1, 0.0, 0.0)).norm() < 1e-15 && axis.x.abs() < 1e-15);
    let Support::Edge { pivot, axis } = Support::of(&c, 0b0110) else {
        panic!()
    };
    assert!(pivot.norm() < 1e-15 && axis.cross(&(c[0] - c[3])).norm() < 1e-15);
    assert_eq!(Support::of(&c, 0b1110), Support::Corner { pivot: c[0] });
    // Hysteresis: a point lifts above h_l and bears again below h_l / 4 (LANDING_SHARE),
    // its rise looked ahead by its rate over LIFT_LOOKAHEAD (3 ms).
    let h = 1e-3;
    let still = |x: f64| (x, 0.0);
    let lifted =
        |prev, pts: [(f64, f64); 2]| tasks::support::update_lifted(prev, pts.into_iter(), h);
    let up = lifted(0, [still(1.1 * h), still(0.9 * h)]);
    assert_eq!(up, 0b01);
    // Rising at 0.1 m/s, 0.9 h_l counts as 1.2 h_l: lifted.
    assert_eq!(lifted(0, [still(0.0), (0.9 * h, 0.1)]), 0b10);
    assert_eq!(lifted(up, [(0.2 * h, 0.0), still(0.3 * h)]), 0b00);
    // A lifted point at rest bears again below h_l / 2 (REST_LANDING_SHARE): 0.45 h_l still
    // lands, 0.55 h_l does not; coming down at 0.02 m/s, 0.3 h_l is not at rest (0.3 + 1.0
    // over the 50 ms REST_LOOKAHEAD) and stays lifted (0.3 + 0.06 over LIFT_LOOKAHEAD).
    assert_eq!(lifted(up, [still(0.45 * h), still(0.0)]), 0b00);
    assert_eq!(lifted(up, [still(0.55 * h), still(0.0)]), 0b01);
    assert_eq!(lifted(up, [(0.3 * h, -0.02), still(0.0)]), 0b01);
}

#[test]
fn a_frame_tasks_feed_forward_enters_its_desired_acceleration() {
    // With a moving reference `(p, θ; v; a)` set through `set_reference`, the frame task's
    // right-hand side is `a + K_p e + K_d (v_ref − v_frame) − J̇v`: the same task with a zero
    // feed-forward plus exactly `a + K_d v_ref`.
    let robot = biped();
    let model = &robot.model;
    let q0 = robot.standing_configuration();
    let state = Evaluated::new(&robot, &q0, 9, 0.05);
    let ctx = state.ctx(model);
    let foot = model.frame_id("l_sole").unwrap();
    let (p, theta) = (Vector3::new(0.1, 0.2, 0.05), Vector3::new(0.02, -0.03, 0.1));
    let make = || {
        FrameTask::new(
            "swing",
            model,
            foot,
            [true; 6],
            p,
            dynamics::spatial::exp3(&theta),
            400.0,
        )
    };
    let (mut still, mut moving) = (make(), make());
    let vel = [0.3, -0.2, 0.5, 0.1, 0.0, -0.4];
    let acc = [2.0, 1.0, -3.0, 0.5, -0.5, 1.5];
    let reference = tasks::VectorReference {
        position: DVector::from_column_slice(&[p.x, p.y, p.z, theta.x, theta.y, theta.z]),
        velocity: DVector::from_column_slice(&vel),
        acceleration: DVector::from_column_slice(&acc),
    };
    use tasks::Task;
    assert!(moving.set_reference(&reference));
    assert!(!moving.set_reference(&tasks::VectorReference::constant(DVector::zeros(4))));
    still.update(&ctx);
    moving.update(&ctx);
    for k in 0..6 {
        let expected = still.vector()[k] + acc[k] + moving.kd * vel[k];
        assert!((moving.vector()[k] - expected).abs() < 1e-9, "row {k}");
    }
    assert_eq!(still.matrix(), moving.matrix());
}
