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

use clarabel::algebra::CscMatrix;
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
            let arm = placement.rotation * p;
            let mut jp = DMatrix::zeros(3, model.nv);
            for c in 0..model.nv {
                let lin = Vector3::new(jf[(0, c)], jf[(1, c)], jf[(2, c)]);
                let ang = Vector3::new(jf[(3, c)], jf[(4, c)], jf[(5, c)]);
                let v = lin - arm.cross(&ang);
                jp.set_column(c, &v);
            }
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
    // Decision x = [f_0 … f_{np−1} | d]; rows in clarabel's form A x + s = b.
    let n = 3 * np + 1;
    let mut rows: Vec<(Vec<(usize, f64)>, f64)> = Vec::new();
    // Generalised force row i of the torque `τ_i(f, d) = m_qdd_i d + g_i − Σ J_p,iᵀ f_p`: its
    // coefficients on x, and g_i.
    let tau_row = |i: usize| -> Vec<(usize, f64)> {
        let mut r: Vec<(usize, f64)> = Vec::new();
        for (p, jp) in jacobians.iter().enumerate() {
            for k in 0..3 {
                r.push((3 * p + k, -jp[(k, i)]));
            }
        }
        r.push((3 * np, m_qdd[i]));
        r
    };
    // Zero cone (A x = b): the base rows τ_i(f, d) = 0, i.e. −Σ J_p,iᵀ f_p + m_qdd_i d = −g_i.
    for i in 0..6 {
        rows.push((tau_row(i), -data.nle[i]));
    }
    let n_zero = rows.len();
    // Nonnegative: ±τ_i ≤ τ_max,i, and d ≥ 0.
    for a in 0..model.n_actuated() {
        let limit = model.actuated_joint(a).effort_limit;
        if !limit.is_finite() {
            continue;
        }
        let i = off + a;
        let r = tau_row(i);
        rows.push((r.clone(), limit - data.nle[i]));
        rows.push((
            r.into_iter().map(|(c, v)| (c, -v)).collect(),
            limit + data.nle[i],
        ));
    }
    rows.push((vec![(3 * np, -1.0)], 0.0));
    let n_nonneg = rows.len() - n_zero;
    // Friction cones: (μ f_z, f_x, f_y) ∈ SOC(3), i.e. A = −[μ e_z; e_x; e_y], b = 0.
    for (p, m) in mu.iter().enumerate() {
        rows.push((vec![(3 * p + 2, -m)], 0.0));
        rows.push((vec![(3 * p, -1.0)], 0.0));
        rows.push((vec![(3 * p + 1, -1.0)], 0.0));
    }
    let mut cones = vec![
        SupportedConeT::ZeroConeT(n_zero),
        SupportedConeT::NonnegativeConeT(n_nonneg),
    ];
    cones.extend((0..np).map(|_| SupportedConeT::SecondOrderConeT(3)));
    let a = csc(rows.len(), n, rows.iter().map(|(r, _)| r.as_slice()));
    let b: Vec<f64> = rows.iter().map(|(_, b)| *b).collect();
    // Maximise d, with a tiny force regulariser so that the optimum is unique (units: N⁻² against
    // metres; 1e-9 moves d by far less than a micrometre).
    let regulariser: Vec<Vec<(usize, f64)>> = (0..n)
        .map(|c| if c < 3 * np { vec![(c, 1e-9)] } else { vec![] })
        .collect();
    let p = csc(n, n, regulariser.iter().map(Vec::as_slice));
    let mut q = vec![0.0; n];
    q[3 * np] = -1.0;
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(100)
        .build()
        .ok()?;
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings).ok()?;
    solver.solve();
    let sol = &solver.solution;
    match sol.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Some(sol.x[3 * np].max(0.0)),
        _ => None,
    }
}

/// A `rows × cols` CSC matrix from its rows (column index, value), for `P` (upper triangle as
/// given) or `A`.
fn csc<'a>(
    nrows: usize,
    ncols: usize,
    rows: impl Iterator<Item = &'a [(usize, f64)]>,
) -> CscMatrix<f64> {
    let mut columns: Vec<Vec<(usize, f64)>> = vec![Vec::new(); ncols];
    for (r, row) in rows.enumerate() {
        for &(c, v) in row {
            if v != 0.0 {
                columns[c].push((r, v));
            }
        }
    }
    let mut colptr = Vec::with_capacity(ncols + 1);
    let (mut rowval, mut nzval) = (Vec::new(), Vec::new());
    colptr.push(0);
    for col in &mut columns {
        col.sort_by_key(|e| e.0);
        for &(r, v) in col.iter() {
            rowval.push(r);
            nzval.push(v);
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(nrows, ncols, colptr, rowval, nzval)
}
