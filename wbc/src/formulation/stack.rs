//! The stacked problem of one tick (TSID's `HQPData`): everything a solver reads, filled once per
//! tick by [`crate::formulation::InverseDynamics`] from the dynamics, the contacts, the bounds and
//! the tasks of the level being solved. Every solver ([`crate::solvers`]) consumes it, so they all
//! solve the same problem.
//!
//! ```text
//! minimise   ½ q̈ᵀ H q̈ + gᵀ q̈ + ½ w_F ‖F − F_ref‖²          H = Σ_t w_t A_tᵀA_t + ε I,  g = −Σ_t w_t A_tᵀ b_t
//! subject to M q̈ + h = Sᵀτ + Σ_p J_pᵀ f_p                  (h = nle)
//!            J_c q̈ = r_c                                     (contact motion rows)
//!            f_min,p ≤ n_pᵀ f_p ≤ f_max,p,  ‖(t₁, t₂)ᵀ f_p‖ ≤ μ_p n_pᵀ f_p
//!            |τ| ≤ τ_max,  q̈_lo ≤ q̈_a ≤ q̈_hi
//!            W_j^{1/2} A_j q̈ = z_j*                          for every earlier level j
//! ```
//!
//! A strict hierarchy keeps each earlier level j optimal. Its task residual
//! `‖W_j^{1/2}(A_j q̈ − b_j)‖` is strictly convex in the task value `z_j = W_j^{1/2} A_j q̈`, so
//! over the (convex) feasible set the optimal `z_j` is unique: "level j stays optimal" is the
//! linear equality `z_j = z_j*` ([`LevelRows::value`]), the same rows for the active set and the
//! conic program. The second-order-cone epigraph `‖z_j − W_j^{1/2} b_j‖ ≤ r_j* + ε` (this
//! project's form before, and the usual one for a conic solver) is the same set only for an
//! unregularised level. A level is solved with the regulariser `ε‖q̈‖² + w_F‖F − F_ref‖²`, so its
//! `r_j*` exceeds the least residual by O(ε), and the epigraph's ball admits task values O(√ε)
//! away from `z_j*` — a freedom the later levels used: on Talos standing (1,000 closed-loop ticks,
//! a 0.6 N push) the posture level's residual came out 1.6 % lower than under the linear rows,
//! whatever the epigraph's slack (1e-6 to 1e-8), while the earlier levels' residuals stayed
//! within that slack. The
//! linear rows pin `z_j` within O(ε) of the true optimum and need no slack (the epigraph needed
//! ε = 1e-6 max(1, r_j*) for the interior-point tolerance).

use super::{DecisionLayout, Relaxation};
use nalgebra::{DMatrix, DVector, Vector3};

/// The rows of one earlier priority level, kept at its optimum by the levels after it.
#[derive(Clone, Debug)]
pub struct LevelRows {
    /// `W^{1/2} A` of the level's tasks, stacked (d × nv).
    pub a: DMatrix<f64>,
    /// `W^{1/2} b` (d).
    pub b: DVector<f64>,
    /// The level's optimal task value `z* = W^{1/2} A q̈*` (d), held by the later levels' rows.
    pub value: DVector<f64>,
}

/// The per-tick data of the whole-body program, in preallocated buffers.
#[derive(Clone, Debug)]
pub struct StackedProblem {
    /// Index ranges of the decision vector and the row blocks.
    pub layout: DecisionLayout,
    /// Joint-space inertia `M(q)` (nv × nv).
    pub mass_matrix: DMatrix<f64>,
    /// Nonlinear effects `h = C(q, v) v + g(q)` (nv).
    pub nle: DVector<f64>,
    /// Contact motion rows `J_c`, contacts in order: the first `layout.n_motion` rows (× nv;
    /// the buffer keeps the most rows any contact set had, so a contact switch allocates
    /// nothing).
    pub motion_jacobian: DMatrix<f64>,
    /// Their right-hand side `r_c = −J̇_c v − k_d J_c v` (the first `layout.n_motion` entries).
    pub motion_rhs: DVector<f64>,
    /// The moving body (joint index) behind each motion row: the row is zero outside its
    /// supporting dofs.
    pub motion_body: Vec<usize>,
    /// Linear (LOCAL_WORLD_ALIGNED) Jacobian of each force point (3 × nv).
    pub point_jacobians: Vec<DMatrix<f64>>,
    /// The moving body each force point is attached to.
    pub point_body: Vec<usize>,
    /// Each point's contact frame: normal, first and second tangent (world).
    pub point_frames: Vec<[Vector3<f64>; 3]>,
    /// Each point's friction coefficient.
    pub mu: Vec<f64>,
    /// Each point's lower normal-force bound now (`ramp · f_min`), also the apex of its friction
    /// cone, `‖f_t‖ ≤ μ (n·f − f_min)`.
    pub fmin: Vec<f64>,
    /// Each point's upper normal-force bound now (see [`tasks::Contact::max_normal_force`]).
    pub fmax: Vec<f64>,
    /// Torque limit of each actuated joint, `|τ_i| ≤ τ_max,i`.
    pub tau_max: DVector<f64>,
    /// Lower acceleration bound of each actuated joint (joint limits).
    pub qdd_lo: DVector<f64>,
    /// Upper acceleration bound of each actuated joint.
    pub qdd_hi: DVector<f64>,
    /// Joints whose velocity bound conflicted with the position bound this tick and was dropped
    /// (see [`tasks::JointBounds`]).
    pub joint_bound_conflicts: u32,
    /// Cost Hessian over q̈ of the level being solved, `H` (nv × nv, symmetric, full).
    pub hessian: DMatrix<f64>,
    /// Cost gradient over q̈, `g`.
    pub gradient: DVector<f64>,
    /// Force-regulariser weight `w_F`.
    pub force_weight: f64,
    /// Each point's reference normal load along world z, `m g / n_points`.
    pub force_share: f64,
    /// The level being solved (0 the highest).
    pub level: usize,
    /// Whether no level follows it: its solution is the command (the active set checks it
    /// against every row), where an earlier level's optimum is held by the levels after it (its
    /// KKT solve is refined further, [`crate::solvers::active_set::REFINE_ABOVE_HELD`], and it
    /// is checked only if a later level fails: `Controller`). The relaxed problem's level is
    /// always the last.
    pub last_level: bool,
    /// The earlier levels' rows (`hierarchy[j]` for j < `level`; longer buffers are kept).
    pub hierarchy: Vec<LevelRows>,
    /// The slack penalties, read when `layout.relaxed`.
    pub relaxation: Relaxation,
    /// Point Jacobians of points gone, kept so that points coming back allocate nothing (see
    /// [`StackedProblem::resize_contacts`]).
    spare_points: Vec<DMatrix<f64>>,
}

impl StackedProblem {
    /// Empty buffers for `nv` velocities and `na` actuated joints.
    pub fn new(nv: usize, na: usize) -> Self {
        StackedProblem {
            layout: DecisionLayout {
                nv,
                na,
                actuated_offset: nv - na,
                ..Default::default()
            },
            mass_matrix: DMatrix::zeros(nv, nv),
            nle: DVector::zeros(nv),
            motion_jacobian: DMatrix::zeros(0, nv),
            motion_rhs: DVector::zeros(0),
            motion_body: Vec::new(),
            point_jacobians: Vec::new(),
            point_body: Vec::new(),
            point_frames: Vec::new(),
            mu: Vec::new(),
            fmin: Vec::new(),
            fmax: Vec::new(),
            tau_max: DVector::zeros(na),
            qdd_lo: DVector::zeros(na),
            qdd_hi: DVector::zeros(na),
            joint_bound_conflicts: 0,
            hessian: DMatrix::zeros(nv, nv),
            gradient: DVector::zeros(nv),
            force_weight: 0.0,
            force_share: 0.0,
            level: 0,
            last_level: true,
            hierarchy: Vec::new(),
            relaxation: Relaxation::default(),
            spare_points: Vec::new(),
        }
    }

    /// Number of force points.
    pub fn n_points(&self) -> usize {
        self.layout.np
    }

    /// The earlier levels this level must keep optimal.
    pub fn earlier_levels(&self) -> &[LevelRows] {
        &self.hierarchy[..self.level]
    }

    /// Resizes the contact buffers for `np` points and `n_motion` motion rows. No allocation
    /// unless the contact set is larger than every one before: the motion rows are the first
    /// `n_motion` of a buffer that only grows, and the Jacobians of points gone are kept aside
    /// and taken back (a stepping robot goes from double to single support and back every
    /// step).
    pub(crate) fn resize_contacts(&mut self, np: usize, n_motion: usize) {
        let nv = self.layout.nv;
        if self.motion_jacobian.nrows() < n_motion {
            self.motion_jacobian = DMatrix::zeros(n_motion, nv);
            self.motion_rhs = DVector::zeros(n_motion);
        }
        self.motion_body.resize(n_motion, 0);
        if self.point_jacobians.len() != np {
            while self.point_jacobians.len() > np {
                if let Some(j) = self.point_jacobians.pop() {
                    self.spare_points.push(j);
                }
            }
            // Room to keep every Jacobian made aside, reserved when more are made (no later
            // push allocates).
            let made = np.max(self.point_jacobians.len() + self.spare_points.len());
            if self.spare_points.capacity() < made {
                self.spare_points.reserve(made - self.spare_points.len());
            }
            while self.point_jacobians.len() < np {
                let j = self
                    .spare_points
                    .pop()
                    .unwrap_or_else(|| DMatrix::zeros(3, nv));
                self.point_jacobians.push(j);
            }
            self.point_body.resize(np, 0);
            self.point_frames.resize(np, [Vector3::zeros(); 3]);
            self.mu.resize(np, 0.0);
            self.fmin.resize(np, 0.0);
            self.fmax.resize(np, 0.0);
        }
        self.layout.np = np;
        self.layout.n_motion = n_motion;
    }

    /// The cost of a decision vector's q̈ and force parts (without the constant term):
    /// `½ q̈ᵀHq̈ + gᵀq̈ + ½ w_F ‖F‖² − w_F share Σ f_z`.
    pub fn objective(&self, qdd: &[f64], forces: &[f64]) -> f64 {
        let mut c = 0.0;
        let n = self.hessian.nrows().min(qdd.len());
        for (i, qi) in qdd.iter().enumerate().take(n) {
            // Row i of H is its column i (H is symmetric), contiguous.
            let hq = crate::solvers::linalg::dot(self.hessian.column(i).as_slice(), &qdd[..n]);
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
