//! Statics and the kinematics–statics duality (course notes "Statics & Dynamics").
//!
//! With `ẋ = J q̇` (J a LOCAL_WORLD_ALIGNED frame Jacobian, rows [linear; angular]), the principle of
//! virtual work `τᵀ δq = Fᵀ δx` gives `τ = Jᵀ F` in static equilibrium, F the wrench the robot exerts
//! on the environment at the frame. The environment's reaction is `F_e = −F`. With gravity the
//! motors must also hold the robot up: `τ = τ_g + J_linᵀ F + J_rotᵀ M` (the WAM example).

use crate::data::Data;
use crate::jacobian::{frame_jacobian, ReferenceFrame};
use crate::model::Model;
use crate::spatial::Force;
use nalgebra::{DMatrix, DVector, Matrix6xX};

/// The frame's LOCAL_WORLD_ALIGNED Jacobian as a dense 6 × nv matrix (needs `data.j`).
pub fn frame_jacobian_lwa(model: &Model, data: &Data, frame: usize) -> DMatrix<f64> {
    let mut j = Matrix6xX::zeros(model.nv);
    frame_jacobian(
        model,
        data,
        frame,
        ReferenceFrame::LocalWorldAligned,
        &mut j,
    );
    DMatrix::from_column_slice(6, model.nv, j.as_slice())
}

/// `τ = Jᵀ F`: the joint torques with which the robot exerts wrench `F = [f; m]` (world axes, at the
/// frame origin) in static equilibrium, gravity aside.
pub fn torques_for_wrench(jacobian: &DMatrix<f64>, wrench: &Force) -> DVector<f64> {
    jacobian.tr_mul(&DVector::from_column_slice(wrench.to_vector().as_slice()))
}

/// `τ = −Jᵀ F_e`: the torques that balance a wrench `F_e` applied by the environment (`F = −F_e`).
pub fn torques_balancing_wrench(jacobian: &DMatrix<f64>, env_wrench: &Force) -> DVector<f64> {
    -torques_for_wrench(jacobian, env_wrench)
}

/// `τ = τ_g + J_linᵀ F + J_rotᵀ M`: the torques that hold the robot against gravity while it exerts
/// force F and moment M at the frame.
pub fn torques_with_gravity(
    jacobian: &DMatrix<f64>,
    gravity_torques: &DVector<f64>,
    wrench: &Force,
) -> DVector<f64> {
    gravity_torques + torques_for_wrench(jacobian, wrench)
}

/// The wrench that torques τ exert at a frame in static equilibrium: the least-squares solution of
/// `Jᵀ F = τ`, `F = (J Jᵀ)⁻¹ J τ` (exact when J has full row rank and τ lies in the range of Jᵀ).
pub fn wrench_from_torques(jacobian: &DMatrix<f64>, tau: &DVector<f64>) -> Option<DVector<f64>> {
    let jjt = jacobian * jacobian.transpose();
    jjt.cholesky().map(|c| c.solve(&(jacobian * tau)))
}

/// How well-conditioned a wrench estimate was.
#[derive(Clone, Debug)]
pub struct EstimateReport {
    /// Smallest singular value of `J_c` (the stacked contact Jacobian).
    pub sigma_min: f64,
    /// Largest singular value.
    pub sigma_max: f64,
    /// Condition number `σ_max / σ_min`.
    pub condition: f64,
    /// Damping λ used.
    pub damping: f64,
    /// Residual `‖J_cᵀ F − (τ − τ_g)‖` (non-zero when τ is not fully explained by contacts).
    pub residual: f64,
}

/// Options of the damped pseudo-inverse.
#[derive(Clone, Copy, Debug)]
pub struct Damping {
    /// Singular-value threshold ε below which damping starts.
    pub epsilon: f64,
    /// Largest damping λ_max (reached at σ_min = 0).
    pub lambda_max: f64,
}

impl Default for Damping {
    fn default() -> Self {
        Damping {
            epsilon: 1e-2,
            lambda_max: 1e-1,
        }
    }
}

/// Damping that rises near singularities (Nakamura & Hanafusa 1986; Chiaverini 1997):
/// `λ² = 0` for `σ_min ≥ ε`, else `λ² = (1 − (σ_min/ε)²) λ_max²`.
pub fn singularity_damping(sigma_min: f64, d: &Damping) -> f64 {
    if sigma_min >= d.epsilon {
        0.0
    } else {
        ((1.0 - (sigma_min / d.epsilon).powi(2)) * d.lambda_max * d.lambda_max).sqrt()
    }
}

/// Contact wrench estimation from measured torques in static conditions (course Example 3):
/// `J_cᵀ F_c = τ_meas − τ_g` solved as `F_c = (J_c J_cᵀ + λ² E)⁻¹ J_c (τ_meas − τ_g)`, the damped
/// pseudo-inverse `(J_cᵀ)†`; `J_c` may stack several contacts (rows), e.g. both feet of a biped.
/// F_c is the wrench the robot exerts on the environment (the ground reaction is −F_c).
pub fn estimate_contact_wrench(
    jc: &DMatrix<f64>,
    tau_measured: &DVector<f64>,
    tau_gravity: &DVector<f64>,
    damping: &Damping,
) -> (DVector<f64>, EstimateReport) {
    let rhs = tau_measured - tau_gravity;
    let svd = jc.clone().svd(false, false);
    let (smin, smax) = (svd.singular_values.min(), svd.singular_values.max());
    let lambda = singularity_damping(smin, damping);
    let m = jc.nrows();
    let a = jc * jc.transpose() + DMatrix::identity(m, m) * (lambda * lambda);
    let f = a
        .clone()
        .lu()
        .solve(&(jc * &rhs))
        .unwrap_or_else(|| DVector::zeros(m));
    let residual = (jc.tr_mul(&f) - &rhs).norm();
    (
        f,
        EstimateReport {
            sigma_min: smin,
            sigma_max: smax,
            condition: if smin > 0.0 {
                smax / smin
            } else {
                f64::INFINITY
            },
            damping: lambda,
            residual,
        },
    )
}

/// Principal axes and semi-axes of the velocity and force ellipsoids of a task Jacobian.
#[derive(Clone, Debug)]
pub struct Ellipsoids {
    /// Principal axes (columns), shared by both ellipsoids: eigenvectors of `J Jᵀ`.
    pub axes: DMatrix<f64>,
    /// Velocity ellipsoid semi-axes `√λ_i` (image of `q̇ᵀq̇ = 1`, i.e. `τᵀτ = 1` by duality).
    pub velocity_semi_axes: DVector<f64>,
    /// Force ellipsoid semi-axes `1/√λ_i` (the set `Fᵀ J Jᵀ F = 1`).
    pub force_semi_axes: DVector<f64>,
    /// Manipulability `w = √det(J Jᵀ)` (`|det J|` for a square J).
    pub manipulability: f64,
}

/// Velocity and force ellipsoids of J: `ẋᵀ (J Jᵀ)⁻¹ ẋ = 1` and `Fᵀ (J Jᵀ) F = 1`; same axes,
/// reciprocal semi-axes — the kinematics–statics duality.
pub fn ellipsoids(jacobian: &DMatrix<f64>) -> Ellipsoids {
    let jjt = jacobian * jacobian.transpose();
    let eig = jjt.clone().symmetric_eigen();
    let lam = eig.eigenvalues.map(|l| l.max(0.0));
    Ellipsoids {
        axes: eig.eigenvectors,
        velocity_semi_axes: lam.map(f64::sqrt),
        force_semi_axes: lam.map(|l| {
            if l > 0.0 {
                1.0 / l.sqrt()
            } else {
                f64::INFINITY
            }
        }),
        manipulability: jjt.determinant().max(0.0).sqrt(),
    }
}

/// Whether J is singular to tolerance `tol` on its smallest singular value.
pub fn is_singular(jacobian: &DMatrix<f64>, tol: f64) -> bool {
    jacobian.clone().svd(false, false).singular_values.min() < tol
}
