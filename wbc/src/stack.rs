//! The stacked problem of one tick (TSID's `HQPData`): everything the solvers read, filled once per
//! tick from the dynamics, the contacts and the tasks. Both the conic assembly ([`crate::qp`]) and
//! the exact active-set solve ([`crate::active_set`]) consume it, so they solve the same problem.
//!
//! ```text
//! minimise   ½ q̈ᵀ H q̈ + gᵀ q̈ + ½ w_F ‖F − F_ref‖²          H = Σ_t w_t A_tᵀA_t + ε I,  g = −Σ_t w_t A_tᵀ b_t
//! subject to M q̈ + h = Sᵀτ + Σ_p J_pᵀ f_p                  (h = nle)
//!            J_c q̈ = r_c                                     (contact motion rows)
//!            f_min,p ≤ n_pᵀ f_p ≤ f_max,p,  ‖(t₁, t₂)ᵀ f_p‖ ≤ μ_p n_pᵀ f_p
//!            |τ| ≤ τ_max,  q̈_lo ≤ q̈_a ≤ q̈_hi
//! ```

use dynamics::{Data, Model};
use nalgebra::{DMatrix, DVector, Vector3};
use tasks::Contact;

/// The per-tick data of the whole-body QP, in preallocated buffers.
#[derive(Clone, Debug)]
pub struct StackedProblem {
    /// Contact motion rows `J_c` (n_motion × nv), contacts in order.
    pub motion_jacobian: DMatrix<f64>,
    /// Their right-hand side `r_c = −J̇_c v − k_d J_c v`.
    pub motion_rhs: DVector<f64>,
    /// Linear (LOCAL_WORLD_ALIGNED) Jacobian of each force point (3 × nv).
    pub point_jacobians: Vec<DMatrix<f64>>,
    /// Each point's contact frame: normal, first and second tangent (world).
    pub point_frames: Vec<[Vector3<f64>; 3]>,
    /// Each point's friction coefficient.
    pub mu: Vec<f64>,
    /// Each point's lower normal-force bound now (`ramp · f_min`).
    pub fmin: Vec<f64>,
    /// Each point's upper normal-force bound now (see [`Contact::max_normal_force`]).
    pub fmax: Vec<f64>,
    /// Lower acceleration bound of each actuated joint (viable joint limits).
    pub qdd_lo: DVector<f64>,
    /// Upper acceleration bound of each actuated joint.
    pub qdd_hi: DVector<f64>,
    /// Cost Hessian over q̈ of the level being solved, `H` (nv × nv, symmetric, full).
    pub hessian: DMatrix<f64>,
    /// Cost gradient over q̈, `g`.
    pub gradient: DVector<f64>,
    /// Force-regulariser weight `w_F`.
    pub force_weight: f64,
    /// Each point's reference normal load along world z, `m g / n_points`.
    pub force_share: f64,
}

impl StackedProblem {
    /// Empty buffers for `nv` velocities and `na` actuated joints.
    pub fn new(nv: usize, na: usize) -> Self {
        StackedProblem {
            motion_jacobian: DMatrix::zeros(0, nv),
            motion_rhs: DVector::zeros(0),
            point_jacobians: Vec::new(),
            point_frames: Vec::new(),
            mu: Vec::new(),
            fmin: Vec::new(),
            fmax: Vec::new(),
            qdd_lo: DVector::zeros(na),
            qdd_hi: DVector::zeros(na),
            hessian: DMatrix::zeros(nv, nv),
            gradient: DVector::zeros(nv),
            force_weight: 0.0,
            force_share: 0.0,
        }
    }

    /// Number of force points.
    pub fn n_points(&self) -> usize {
        self.mu.len()
    }

    /// Fills the contact part: each contact's motion rows (after [`Contact::update`]), each point's
    /// Jacobian `J_p = J_lin − [p − o]× J_ang` (o the frame origin), frame, μ and force bounds.
    /// Resizes only when the contact set's shape changes.
    pub fn fill_contacts(&mut self, model: &Model, data: &Data, contacts: &mut [Contact]) {
        let nv = model.nv;
        let n_motion: usize = contacts.iter().map(|c| c.n_motion_rows()).sum();
        let np: usize = contacts.iter().map(|c| c.n_points()).sum();
        if self.motion_jacobian.nrows() != n_motion {
            self.motion_jacobian = DMatrix::zeros(n_motion, nv);
            self.motion_rhs = DVector::zeros(n_motion);
        }
        if self.point_jacobians.len() != np {
            self.point_jacobians.resize(np, DMatrix::zeros(3, nv));
            self.point_frames.resize(np, [Vector3::zeros(); 3]);
            self.mu.resize(np, 0.0);
            self.fmin.resize(np, 0.0);
            self.fmax.resize(np, 0.0);
        }
        let mut r = 0;
        let mut p = 0;
        for c in contacts.iter_mut() {
            let rhs = c.update(model, data);
            let jf = c.frame_jacobian();
            for k in 0..c.n_motion_rows() {
                for col in 0..nv {
                    self.motion_jacobian[(r + k, col)] = jf[(k, col)];
                }
                self.motion_rhs[r + k] = rhs[k];
            }
            r += c.n_motion_rows();
            // The frame's placement once per contact: each point's lever arm is R p_local.
            let rotation = dynamics::kinematics::frame_placement_of(model, data, c.frame).rotation;
            let (n, t1, t2) = c.normal_and_tangents(model, data);
            for (k, local) in c.local_points().iter().enumerate() {
                let arm = rotation * local;
                let jp = &mut self.point_jacobians[p];
                for col in 0..nv {
                    let lin = Vector3::new(jf[(0, col)], jf[(1, col)], jf[(2, col)]);
                    let ang = Vector3::new(jf[(3, col)], jf[(4, col)], jf[(5, col)]);
                    let v = lin - arm.cross(&ang);
                    jp[(0, col)] = v.x;
                    jp[(1, col)] = v.y;
                    jp[(2, col)] = v.z;
                }
                self.point_frames[p] = [n, t1, t2];
                self.mu[p] = c.mu;
                self.fmin[p] = c.fmin * c.ramp.scale;
                self.fmax[p] = c.max_normal_force(k);
                p += 1;
            }
        }
    }

    /// Fills the acceleration bounds that keep each actuated joint within its velocity limit after
    /// `horizon` and within its position limits over it (a constant acceleration a from (q, v):
    /// `q + v h + a h²/2 ≤ q_max`); `±1e4` when a joint has no limit.
    pub fn fill_joint_bounds(&mut self, model: &Model, q: &[f64], v: &[f64], horizon: f64) {
        let off = model.actuated_offset();
        let h = horizon;
        for i in 0..model.n_actuated() {
            let j = &model.joints[model.dof_joint[off + i]];
            let (qi, vi) = (q[j.idx_q], v[off + i]);
            let big: f64 = 1e4;
            let mut hi = big.min((j.velocity_limit - vi) / h);
            let mut lo = (-big).max((-j.velocity_limit - vi) / h);
            if j.upper.is_finite() {
                hi = hi.min(2.0 * (j.upper - qi - vi * h) / (h * h));
            }
            if j.lower.is_finite() {
                lo = lo.max(2.0 * (j.lower - qi - vi * h) / (h * h));
            }
            if lo > hi {
                std::mem::swap(&mut lo, &mut hi);
            }
            self.qdd_lo[i] = lo;
            self.qdd_hi[i] = hi;
        }
    }

    /// Force regulariser: weight `w_F` and reference share `m g / n_points` along world z.
    pub fn set_force_regulariser(&mut self, model: &Model, weight: f64) {
        let np = self.n_points();
        self.force_weight = weight;
        self.force_share = if np > 0 {
            model.total_mass() * (-model.gravity.z) / np as f64
        } else {
            0.0
        };
    }

    /// The cost of a full decision vector's q̈ and force parts (without the constant term):
    /// `½ q̈ᵀHq̈ + gᵀq̈ + ½ w_F ‖F‖² − w_F share Σ f_z`.
    pub fn objective(&self, qdd: &[f64], forces: &[f64]) -> f64 {
        let mut c = 0.0;
        for (i, qi) in qdd.iter().enumerate() {
            let hq: f64 = qdd
                .iter()
                .enumerate()
                .map(|(j, qj)| self.hessian[(i, j)] * qj)
                .sum();
            c += qi * (0.5 * hq + self.gradient[i]);
        }
        for (k, f) in forces.iter().enumerate() {
            c += 0.5 * self.force_weight * f * f;
            if k % 3 == 2 {
                c -= self.force_weight * self.force_share * f;
            }
        }
        c
    }
}
