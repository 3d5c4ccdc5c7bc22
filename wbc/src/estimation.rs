//! External-force estimation: the generalised-momentum disturbance observer (De Luca & Mattone,
//! "Sensorless robot collision detection and hybrid force/motion control", ICRA 2005; for
//! floating-base robots with foot force sensing, e.g. Flacco et al., Humanoids 2012).
//!
//! The generalised momentum `p = M(q) v` obeys `ṗ = τ_known + τ_ext − h(q, v) + Ṁ v`, where
//! `τ_known = Sᵀτ + Σ J_iᵀ f_i` is every force the robot knows (its torques, its measured contact
//! forces) and `τ_ext` the rest: a push, a load, the model's errors. Over one control period,
//! explicit Euler on `M v̇ = τ_known + τ_ext − h` gives the instantaneous residual
//!
//! `ρ_k = M_{k−1} (v_k − v_{k−1}) / Δt + h_{k−1} − τ_known,k−1`,
//!
//! and the observer is its first-order filter, `r_k = r_{k−1} + (1 − e^{−K Δt}) (ρ_k − r_{k−1})`:
//! in continuous time `ṙ = K (τ_ext − r)`, so `r` follows a step of `τ_ext` with time constant
//! `1/K` and without differentiating the configuration. The course notes' contact-force
//! estimate from joint torques is its static case: `F̂ = (Jᵀ)⁺ r` for a force at a known frame
//! ([`dynamics::statics::estimate_contact_wrench`]).
//!
//! The controller takes `r` as the external generalised force of its dynamics rows
//! ([`crate::Controller::set_external_force`]): `M q̈ + h − r = Sᵀτ + J_cᵀF`, so a push is
//! countered by the contact forces as soon as it is seen, not after the CoM has moved.

use dynamics::Data;
use nalgebra::DVector;

/// The default observer gain `K` (1/s): a time constant of 10 ms, ten control periods at 1 kHz.
pub const DEFAULT_OBSERVER_GAIN: f64 = 100.0;

/// The generalised-momentum observer of the external generalised force `τ_ext` (nv). Allocates
/// at construction only.
#[derive(Clone, Debug)]
pub struct MomentumObserver {
    gain: f64,
    estimate: DVector<f64>,
    v_prev: DVector<f64>,
    residual: DVector<f64>,
    primed: bool,
}

/// Errors of the observer's input.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ObserverError {
    /// A gain that is not finite and positive.
    #[error("observer gain {0} must be finite and > 0 (1/s)")]
    BadGain(f64),
    /// An input of the wrong length.
    #[error("observer input '{what}': expected {expected} entries, got {got}")]
    Dimension {
        /// Which input.
        what: &'static str,
        /// Its expected length (nv).
        expected: usize,
        /// The given length.
        got: usize,
    },
}

impl MomentumObserver {
    /// An observer of a robot with `nv` velocity coordinates and gain `K` (1/s).
    pub fn new(nv: usize, gain: f64) -> Result<Self, ObserverError> {
        if !(gain.is_finite() && gain > 0.0) {
            return Err(ObserverError::BadGain(gain));
        }
        Ok(MomentumObserver {
            gain,
            estimate: DVector::zeros(nv),
            v_prev: DVector::zeros(nv),
            residual: DVector::zeros(nv),
            primed: false,
        })
    }

    /// The gain `K` (1/s).
    pub fn gain(&self) -> f64 {
        self.gain
    }

    /// The estimate `r ≈ τ_ext` (nv).
    pub fn estimate(&self) -> &DVector<f64> {
        &self.estimate
    }

    /// Forgets the history: the next [`MomentumObserver::update`] only records its velocity.
    pub fn reset(&mut self) {
        self.estimate.fill(0.0);
        self.primed = false;
    }

    /// One period: `data` holds `M` and `h` at the previous sample `(q_{k−1}, v_{k−1})` (the
    /// controller's data of its last tick), `v` is the new velocity `v_k`, `tau_known` the known
    /// generalised force applied over the period (`Sᵀτ + Σ J_iᵀ f_i`), `dt` the period. The first
    /// call after construction or [`MomentumObserver::reset`] only records `v`. A non-finite
    /// residual (a blown-up state) is skipped, the estimate kept.
    pub fn update(
        &mut self,
        data: &Data,
        v: &[f64],
        tau_known: &[f64],
        dt: f64,
    ) -> Result<&DVector<f64>, ObserverError> {
        let nv = self.estimate.len();
        for (what, got) in [
            ("v", v.len()),
            ("tau_known", tau_known.len()),
            ("data", data.nle.len()),
        ] {
            if got != nv {
                return Err(ObserverError::Dimension {
                    what,
                    expected: nv,
                    got,
                });
            }
        }
        if !(self.primed && dt.is_finite() && dt > 0.0) {
            self.v_prev.as_mut_slice().copy_from_slice(v);
            self.primed = true;
            return Ok(&self.estimate);
        }
        // ρ = M (v − v_prev)/Δt + h − τ_known, with v_prev replaced by Δv/Δt in place.
        for (p, &x) in self.v_prev.iter_mut().zip(v) {
            *p = (x - *p) / dt;
        }
        self.residual
            .gemv(1.0, &data.mass_matrix, &self.v_prev, 0.0);
        for ((r, h), t) in self.residual.iter_mut().zip(data.nle.iter()).zip(tau_known) {
            *r += h - t;
        }
        if self.residual.iter().all(|x| x.is_finite()) {
            let alpha = -(-self.gain * dt).exp_m1();
            for (e, r) in self.estimate.iter_mut().zip(self.residual.iter()) {
                *e += alpha * (r - *e);
            }
        }
        self.v_prev.as_mut_slice().copy_from_slice(v);
        Ok(&self.estimate)
    }
}
