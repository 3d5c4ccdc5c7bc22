//! Torque limits as a bound of their own (TSID's `TaskActuationBounds`): `−τ_max ≤ τ ≤ τ_max`.

use dynamics::Model;
use thiserror::Error;

/// A set of torque limits that does not fit the model.
#[derive(Debug, Error, PartialEq)]
pub enum BoundsError {
    /// Wrong number of limits.
    #[error("torque limits: {got} values for {expected} actuated joints")]
    WrongLength {
        /// Actuated joints of the model.
        expected: usize,
        /// Values given.
        got: usize,
    },
    /// A limit that is not finite and positive.
    #[error("torque limit of joint '{joint}' is {value}: it must be finite and > 0")]
    NotPositive {
        /// The actuated joint's name.
        joint: String,
        /// The value given.
        value: f64,
    },
}

/// Symmetric torque limits of the actuated joints, `|τ_i| ≤ τ_max,i`.
#[derive(Clone, Debug, PartialEq)]
pub struct ActuationBounds {
    limits: Vec<f64>,
}

impl ActuationBounds {
    /// The URDF effort limits of the model's actuated joints.
    pub fn from_model(model: &Model) -> Self {
        ActuationBounds {
            limits: (0..model.n_actuated())
                .map(|i| model.actuated_joint(i).effort_limit)
                .collect(),
        }
    }

    /// Replaces the limits (one per actuated joint, each finite and > 0).
    pub fn set_limits(&mut self, model: &Model, limits: &[f64]) -> Result<(), BoundsError> {
        if limits.len() != self.limits.len() {
            return Err(BoundsError::WrongLength {
                expected: self.limits.len(),
                got: limits.len(),
            });
        }
        if let Some(i) = limits.iter().position(|l| !(l.is_finite() && *l > 0.0)) {
            return Err(BoundsError::NotPositive {
                joint: model.actuated_joint(i).name.clone(),
                value: limits[i],
            });
        }
        self.limits.copy_from_slice(limits);
        Ok(())
    }

    /// `τ_max`, one per actuated joint.
    pub fn limits(&self) -> &[f64] {
        &self.limits
    }

    /// Clamps a torque vector into the bounds (non-finite entries become 0).
    pub fn clamp(&self, tau: &mut [f64]) {
        for (t, l) in tau.iter_mut().zip(&self.limits) {
            *t = if t.is_finite() { t.clamp(-l, *l) } else { 0.0 };
        }
    }
}
