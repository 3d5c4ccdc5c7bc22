//! How far the CoP can go along a push direction when the torque limits and the friction cones
//! count too: the reach of the torque-limited 0-step bound.
//!
//! The pendulum bound of [`super::bounds`] lets the CoP reach any point of the support polygon.
//! A robot reaches the points near a single foot only if that leg can carry the weight, and the
//! decelerating force with it: a quadruped pushed on its diagonal needs most of its weight on one
//! leg, whose knee or thigh may not hold it. At the standing start (q₀, v = 0), with the CoP at
//! distance d along u from the CoM's ground point, the linear inverted pendulum decelerates the
//! CoM at `a = −ω² d u`. Holding the posture while the whole robot translates at `a` (joint
//! accelerations zero, `q̈ = [Rᵀ a; 0; 0]`), the contact forces f_p must satisfy
//!
//! ```text
//! (M q̈ + g − Σ_p J_pᵀ f_p)_base = 0                  Newton–Euler of the whole robot
//! |(M q̈ + g − Σ_p J_pᵀ f_p)_i| ≤ τ_max,i             every actuated joint's torque limit
//! ‖(f_p,x, f_p,y)‖ ≤ μ_p f_p,z                        the ground's friction (flat ground)
//! ```
//!
//! all linear in (f, d) but the cones: one second-order-cone program, maximise d, solved by
//! clarabel. The base rows hold the moment about the CoM at zero, so the CoP is where the forces'
//! resultant meets the ground and d never exceeds the polygon's distance; the torque and friction
//! rows can only shorten it. This is a yardstick at the start of the push, where the pendulum's
//! deceleration is largest: a posture that changes during the recovery, and the arms' and
//! trunk's angular momentum, are not counted (as they are not in the pendulum bound).

use crate::solvers::conic::dense_to_csc;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::{DMatrix, Matrix6xX, Vector2, Vector3};
use robots::Robot;

/// The largest CoP distance from the CoM's ground point along unit `u` that the torque limits and
/// the friction cones allow at the standing start of `model` (the robot's or the plant's
/// perturbed copy); `None` when the standing state cannot be computed or the
/// program does not solve (the robot cannot even stand within its limits).
pub fn actuated_reach(robot: &Robot, model: &dynamics::Model, u: &Vector2<f64>) -> Option<f64> {
    let q0 = robot.standing_configuration();
    let mut data = dynamics::Data::new(model);
    let v0 = vec![0.0; model.nv];
    // At rest `nle = g(q₀)`, the generalised gravity.
    dynamics::compute_all_terms(model, &mut data, q0.as_slice(), &v0).ok()?;
    let g = -model.gravity.z;
    if data.com.z <= 0.0 || g <= 0.0 {
        return None;
    }
    let omega2 = g / data.com.z;
    let off = model.actuated_offset();
    if off != 6 {
        // A fixed base has no support polygon to reach across.
        return None;
    }
    // Contact points: world Jacobians and friction coefficients.
    let mut jacobians: Vec<DMatrix<f64>> = Vec::new();
    let mut mu = Vec::new();
    let mut jf = Matrix6xX::zeros(model.nv);
    for cc in &robot.config.contacts {
        let f = model.frame_id(&cc.frame).ok()?;
        dynamics::jacobian::frame_jacobian(
            model,
            &data,
            f,
            dynamics::jacobian::ReferenceFrame::LocalWorldAligned,
            &mut jf,
        );
        let placement = dynamics::kinematics::frame_placement_of(model, &data, f);
        for p in cc.points() {
            let mut jp = DMatrix::zeros(3, model.nv);
            let arm = placement.rotation * p;
            dynamics::jacobian::point_jacobian_from_frame(&jf, &arm, &mut jp);
            jacobians.push(jp);
            mu.push(cc.friction);
        }
    }
    let np = jacobians.len();
    if np == 0 {
        return None;
    }
    // q̈ per unit d: the base's linear acceleration −ω² u in the base frame.
    let base_rotation = dynamics::kinematics::frame_placement_of(
        model,
        &data,
        model.frame_id(&model.joints[0].link).ok()?,
    )
    .rotation;
    let a_local = base_rotation.transpose() * Vector3::new(-omega2 * u.x, -omega2 * u.y, 0.0);
    // M q̈ per unit d.
    let m_qdd: Vec<f64> = (0..model.nv)
        .map(|i| (0..3).map(|k| data.mass_matrix[(i, k)] * a_local[k]).sum())
        .collect();
    // Decision x = [f_0 … f_{np−1} | d]; rows in clarabel's form A x + s = b. Row i of the
    // generalised force `τ_i(f, d) = m_qdd_i d + g_i − Σ_p J_p,iᵀ f_p` has the coefficients
    // `[−J_p,iᵀ … | m_qdd_i]` on x.
    let n = 3 * np + 1;
    let limited: Vec<usize> = (0..model.n_actuated())
        .filter(|&a| model.actuated_joint(a).effort_limit.is_finite())
        .collect();
    let (n_zero, n_nonneg) = (6, 2 * limited.len() + 1);
    let mut a = DMatrix::zeros(n_zero + n_nonneg + 3 * np, n);
    let mut b = vec![0.0; a.nrows()];
    let tau_row = |a: &mut DMatrix<f64>, r: usize, i: usize, sign: f64| {
        for (p, jp) in jacobians.iter().enumerate() {
            for k in 0..3 {
                a[(r, 3 * p + k)] = -sign * jp[(k, i)];
            }
        }
        a[(r, 3 * np)] = sign * m_qdd[i];
    };
    // Zero cone (A x = b): the base rows τ_i(f, d) = 0.
    for (i, b_i) in b.iter_mut().enumerate().take(n_zero) {
        tau_row(&mut a, i, i, 1.0);
        *b_i = -data.nle[i];
    }
    // Nonnegative (A x ≤ b): ±τ_i ≤ τ_max,i, and d ≥ 0.
    let mut r = n_zero;
    for &j in &limited {
        let (i, limit) = (off + j, model.actuated_joint(j).effort_limit);
        for sign in [1.0, -1.0] {
            tau_row(&mut a, r, i, sign);
            b[r] = limit - sign * data.nle[i];
            r += 1;
        }
    }
    a[(r, 3 * np)] = -1.0;
    r += 1;
    // Friction cones: (μ f_z, f_x, f_y) ∈ SOC(3), i.e. A = −[μ e_z; e_x; e_y], b = 0.
    for (p, m) in mu.iter().enumerate() {
        a[(r, 3 * p + 2)] = -m;
        a[(r + 1, 3 * p)] = -1.0;
        a[(r + 2, 3 * p + 1)] = -1.0;
        r += 3;
    }
    let mut cones = vec![
        SupportedConeT::ZeroConeT(n_zero),
        SupportedConeT::NonnegativeConeT(n_nonneg),
    ];
    cones.extend((0..np).map(|_| SupportedConeT::SecondOrderConeT(3)));
    // Maximise d, with a tiny force regulariser so that the optimum is unique (units: N⁻² against
    // metres; 1e-9 moves d by far less than a micrometre).
    let mut p = DMatrix::zeros(n, n);
    for c in 0..3 * np {
        p[(c, c)] = 1e-9;
    }
    let mut q = vec![0.0; n];
    q[3 * np] = -1.0;
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(100)
        .build()
        .ok()?;
    let mut solver = DefaultSolver::new(
        &dense_to_csc(&p),
        &q,
        &dense_to_csc(&a),
        &b,
        &cones,
        settings,
    )
    .ok()?;
    solver.solve();
    let sol = &solver.solution;
    match sol.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Some(sol.x[3 * np].max(0.0)),
        _ => None,
    }
}
