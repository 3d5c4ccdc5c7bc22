//! Damped-least-squares inverse kinematics (Wampler 1986; Nakamura & Hanafusa 1986).
//!
//! Each step solves `min ‖J Δq − e‖² + λ² ‖Δq‖²`, i.e. `Δq = Jᵀ (J Jᵀ + λ² E)⁻¹ e` (the pseudo-
//! inverse for redundant arms when λ = 0), λ rising near singularities as in
//! [`crate::statics::singularity_damping`]; the task error e is `[p* − p; log(R* Rᵀ)]` (world axes)
//! restricted to the masked rows, and joints are clamped to their limits after each step.

use crate::configuration::integrate;
use crate::data::Data;
use crate::error::Result;
use crate::model::Model;
use crate::spatial::Se3;
use crate::statics::{frame_jacobian_lwa, singularity_damping, Damping};
use nalgebra::{DMatrix, DVector};

/// Options of [`solve`].
#[derive(Clone, Copy, Debug)]
pub struct IkOptions {
    /// Rows of the task kept: 0–2 position, 3–5 orientation.
    pub mask: [bool; 6],
    /// Iteration limit.
    pub max_iterations: usize,
    /// Stop when the masked error norm is below this.
    pub tolerance: f64,
    /// Damping near singularities.
    pub damping: Damping,
    /// Largest step norm (rad or m).
    pub max_step: f64,
}

impl Default for IkOptions {
    fn default() -> Self {
        IkOptions {
            mask: [true; 6],
            max_iterations: 200,
            tolerance: 1e-10,
            damping: Damping::default(),
            max_step: 0.5,
        }
    }
}

/// Outcome of [`solve`].
#[derive(Clone, Debug)]
pub struct IkResult {
    /// Final configuration.
    pub q: DVector<f64>,
    /// Final masked error norm.
    pub error: f64,
    /// Iterations used.
    pub iterations: usize,
    /// Whether the tolerance was reached.
    pub converged: bool,
}

/// The task error `[p* − p; log(R* Rᵀ)]` of a frame (world axes).
pub fn frame_error(current: &Se3, target: &Se3) -> [f64; 6] {
    let dp = target.translation - current.translation;
    let dr = crate::spatial::log3(&(target.rotation * current.rotation.transpose()));
    [dp.x, dp.y, dp.z, dr.x, dr.y, dr.z]
}

/// One damped-least-squares step `Δq = Jᵀ (J Jᵀ + λ² E)⁻¹ e` on the masked rows. The singularity
/// damping is scaled by `min(1, ‖e‖ / e₀)`, `e₀ = 10⁻²` (Sugihara's error-dependent damping): robust
/// far from the goal, Gauss–Newton (quadratic) convergence close to it.
pub fn dls_step(
    jacobian: &DMatrix<f64>,
    error: &[f64; 6],
    mask: &[bool; 6],
    damping: &Damping,
) -> DVector<f64> {
    let rows: Vec<usize> = (0..6).filter(|&k| mask[k]).collect();
    let j = DMatrix::from_fn(rows.len(), jacobian.ncols(), |r, c| jacobian[(rows[r], c)]);
    let e = DVector::from_fn(rows.len(), |r, _| error[rows[r]]);
    let smin = j.clone().svd(false, false).singular_values.min();
    let lambda = singularity_damping(smin, damping) * (e.norm() / 1e-2).min(1.0).sqrt();
    let a = &j * j.transpose() + DMatrix::identity(rows.len(), rows.len()) * (lambda * lambda);
    match a.lu().solve(&e) {
        Some(y) => j.tr_mul(&y),
        None => DVector::zeros(jacobian.ncols()),
    }
}

/// Iterates DLS steps from `q0` until the frame reaches `target` (masked rows) or the limit.
pub fn solve(
    model: &Model,
    data: &mut Data,
    frame: usize,
    target: &Se3,
    q0: &[f64],
    options: &IkOptions,
) -> Result<IkResult> {
    let mut q = DVector::from_column_slice(q0);
    let mut next = q.clone();
    let masked = |e: &[f64; 6]| {
        (0..6)
            .filter(|&k| options.mask[k])
            .map(|k| e[k] * e[k])
            .sum::<f64>()
            .sqrt()
    };
    for it in 0..=options.max_iterations {
        crate::jacobian::compute_joint_jacobians(model, data, q.as_slice())?;
        let current = crate::kinematics::frame_placement_of(model, data, frame);
        let e = frame_error(&current, target);
        let err = masked(&e);
        if err < options.tolerance || it == options.max_iterations {
            return Ok(IkResult {
                q,
                error: err,
                iterations: it,
                converged: err < options.tolerance,
            });
        }
        let j = frame_jacobian_lwa(model, data, frame);
        let mut dq = dls_step(&j, &e, &options.mask, &options.damping);
        let n = dq.norm();
        if n > options.max_step {
            dq *= options.max_step / n;
        }
        integrate(model, q.as_slice(), dq.as_slice(), next.as_mut_slice())?;
        for jm in &model.joints {
            if !matches!(jm.kind, crate::joint::JointKind::FreeFlyer) {
                next[jm.idx_q] = next[jm.idx_q].clamp(jm.lower, jm.upper);
            }
        }
        std::mem::swap(&mut q, &mut next);
    }
    unreachable!("the loop returns at the last iteration")
}
