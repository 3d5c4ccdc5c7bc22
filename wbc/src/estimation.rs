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
//! The controller takes the estimate as the external generalised force of its dynamics rows
//! ([`crate::Controller::set_external_force`]): `M q̈ + h − τ_ext = Sᵀτ + J_cᵀF`, so a push is
//! countered by the contact forces as soon as it is seen, not after the CoM has moved. Not `r`
//! itself: [`BodyWrench`] explains it as one wrench on the body where pushes land (the torso),
//! `F̂ = (J Jᵀ)⁻¹ J r`, `τ_ext = Jᵀ F̂`. What `r` holds besides — the joints' unmodelled inertia
//! and friction — is left to feedback: fed forward with the filter's lag, 0.05 kg·m² of
//! unmodelled armature made the biped's sideways recoveries fall (2 of 8 directions recovered at
//! 0.75 of the bound, against 8 of 8 with the projection).

use dynamics::{Data, Model, ReferenceFrame};
use nalgebra::{DVector, Matrix6, Matrix6xX, Vector6};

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

/// The generalised force of one wrench on a frame that best explains a residual: `F̂ = (J Jᵀ)⁻¹ J r`
/// (least squares of `Jᵀ F = r`, the course notes' wrench from joint torques), `τ = Jᵀ F̂`, with `J`
/// the frame's LOCAL_WORLD_ALIGNED Jacobian, so `F̂` is the force at the frame's origin and the
/// moment about it, in world axes. Allocates at construction only.
#[derive(Clone, Debug)]
pub struct BodyWrench {
    frame: usize,
    jacobian: Matrix6xX<f64>,
    wrench: Vector6<f64>,
    projected: DVector<f64>,
}

impl BodyWrench {
    /// The projection onto wrenches on `frame` (an index of `model`'s frames) of a model with
    /// `nv` velocity coordinates.
    pub fn new(model: &Model, frame: usize) -> Self {
        BodyWrench {
            frame,
            jacobian: Matrix6xX::zeros(model.nv),
            wrench: Vector6::zeros(),
            projected: DVector::zeros(model.nv),
        }
    }

    /// The last wrench `F̂ = [f; m]` (world axes, at the frame's origin).
    pub fn wrench(&self) -> &Vector6<f64> {
        &self.wrench
    }

    /// Projects `r` (nv) with the Jacobian of `data` (needs `data.j`, e.g. after
    /// [`dynamics::compute_all_terms`]); returns `Jᵀ F̂`. When `J Jᵀ` is singular (a frame fixed
    /// to the world) the wrench is zero.
    pub fn project(&mut self, model: &Model, data: &Data, r: &DVector<f64>) -> &DVector<f64> {
        dynamics::frame_jacobian(
            model,
            data,
            self.frame,
            ReferenceFrame::LocalWorldAligned,
            &mut self.jacobian,
        );
        let j = &self.jacobian;
        let mut jjt = Matrix6::zeros();
        let mut jr = Vector6::zeros();
        for c in 0..j.ncols() {
            let col = j.column(c);
            if col.iter().all(|x| *x == 0.0) {
                continue;
            }
            jjt += col * col.transpose();
            jr += col * r[c];
        }
        self.wrench = jjt.cholesky().map_or(Vector6::zeros(), |ch| ch.solve(&jr));
        self.projected
            .gemv_tr(1.0, &self.jacobian, &self.wrench, 0.0);
        &self.projected
    }
}
