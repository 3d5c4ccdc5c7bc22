//! Time integration of the plant: RKMK4 (classical Runge–Kutta on the configuration manifold with
//! the `dexp⁻¹` correction of the free-flyer's stage velocities) or semi-implicit Euler.

use crate::simulator::Simulator;
use crate::SimError;
use nalgebra::{DVector, Vector3};

/// The time integrator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Integrator {
    /// Semi-implicit (symplectic) Euler: `v⁺ = v + h q̈(q, v)`, `q⁺ = q ⊕ h v⁺`. First order.
    SemiImplicitEuler,
    /// Classical fourth-order Runge–Kutta on the configuration manifold (stages by `q ⊕ c v`).
    RungeKutta4,
}

/// Preallocated integrator stages.
#[derive(Default)]
pub(crate) struct Workspace {
    pub(crate) a: [DVector<f64>; 4],
    pub(crate) v: [DVector<f64>; 4],
    pub(crate) k: [DVector<f64>; 4],
    pub(crate) f: [Vec<Vector3<f64>>; 4],
    pub(crate) q_stage: DVector<f64>,
    pub(crate) dv: DVector<f64>,
}

/// Runge–Kutta–Munthe-Kaas correction of the free-flyer's stage velocity: with `M(t) = M₀ exp(Θ(t))`
/// and body twist V, `Θ̇ = dexp⁻¹_{−Θ}(V) = V + ½ [Θ, V] + 1/12 [Θ, [Θ, V]] + O(Θ³)` (the bracket of
/// twists is the motion cross product). Applied to the first six entries (the root free-flyer).
fn dexp_inv_correction(theta: &DVector<f64>, v: &DVector<f64>, out: &mut DVector<f64>) {
    use dynamics::spatial::Motion;
    let th = Motion::new(
        Vector3::new(theta[0], theta[1], theta[2]),
        Vector3::new(theta[3], theta[4], theta[5]),
    );
    let vv = Motion::new(
        Vector3::new(v[0], v[1], v[2]),
        Vector3::new(v[3], v[4], v[5]),
    );
    let b1 = th.cross(&vv);
    let b2 = th.cross(&b1);
    let k = vv + b1 * 0.5 + b2 * (1.0 / 12.0);
    out.as_mut_slice()[0..6].copy_from_slice(k.to_vector().as_slice());
}

impl Simulator {
    /// One integration substep of length h with the torques in `tau_full`.
    pub(crate) fn substep(&mut self, h: f64) -> Result<(), SimError> {
        match self.config.integrator {
            Integrator::SemiImplicitEuler => {
                let mut ws = std::mem::take(&mut self.ws);
                self.dynamics_at(self.t, None, &mut ws.a[0], &mut ws.f[0], true)?;
                for (s, f) in self.states.iter_mut().zip(&ws.f[0]) {
                    s.force = *f;
                }
                self.v.axpy(h, &ws.a[0], 1.0);
                self.dv.copy_from(&self.v);
                self.dv *= h;
                dynamics::integrate(
                    &self.model,
                    self.q.as_slice(),
                    self.dv.as_slice(),
                    self.q_next.as_mut_slice(),
                )?;
                std::mem::swap(&mut self.q, &mut self.q_next);
                self.ws = ws;
            }
            Integrator::RungeKutta4 => {
                let mut ws = std::mem::take(&mut self.ws);
                // Stage 1 at (q, v) commits the contact bookkeeping (anchors, touch-down).
                self.dynamics_at(self.t, None, &mut ws.a[0], &mut ws.f[0], true)?;
                ws.v[0].copy_from(&self.v);
                ws.k[0].copy_from(&self.v);
                for k in 1..4 {
                    let c = if k == 3 { h } else { 0.5 * h };
                    // Stage k: Θ_k = c K_{k−1}, q_k = q ⊕ Θ_k, v_k = v + c a_{k−1}.
                    ws.dv.copy_from(&ws.k[k - 1]);
                    ws.dv *= c;
                    dynamics::integrate(
                        &self.model,
                        self.q.as_slice(),
                        ws.dv.as_slice(),
                        ws.q_stage.as_mut_slice(),
                    )?;
                    ws.v[k].copy_from(&self.v);
                    let (prev, rest) = ws.a.split_at_mut(k);
                    ws.v[k].axpy(c, &prev[k - 1], 1.0);
                    self.stage_states.copy_from_slice(&self.states);
                    self.dynamics_at(
                        self.t + c,
                        Some((&ws.q_stage, &ws.v[k])),
                        &mut rest[0],
                        &mut ws.f[k],
                        false,
                    )?;
                    let (kv, kk) = (&ws.v[k], &mut ws.k[k]);
                    kk.copy_from(kv);
                    if self.model.has_free_flyer() {
                        dexp_inv_correction(&ws.dv, kv, kk);
                    }
                }
                // RKMK4: q⁺ = q ⊕ h/6 (K₁ + 2K₂ + 2K₃ + K₄), v⁺ = v + h/6 (a₁ + 2a₂ + 2a₃ + a₄).
                ws.dv.as_mut_slice().fill(0.0);
                for (k, w) in [1.0, 2.0, 2.0, 1.0].iter().enumerate() {
                    ws.dv.axpy(w * h / 6.0, &ws.k[k], 1.0);
                    self.v.axpy(w * h / 6.0, &ws.a[k], 1.0);
                }
                for (i, s) in self.states.iter_mut().enumerate() {
                    s.force = (ws.f[0][i] + ws.f[1][i] * 2.0 + ws.f[2][i] * 2.0 + ws.f[3][i]) / 6.0;
                }
                dynamics::integrate(
                    &self.model,
                    self.q.as_slice(),
                    ws.dv.as_slice(),
                    self.q_next.as_mut_slice(),
                )?;
                std::mem::swap(&mut self.q, &mut self.q_next);
                self.ws = ws;
            }
        }
        self.dv.as_mut_slice().fill(0.0);
        // Within the period; `step_with_latency` sets the period's end exactly (periods run × T),
        // so no rounding accumulates over a run.
        self.t += h;
        Ok(())
    }
}
