//! Exact solve of one level of a tick by a primal–dual active-set method: a guess of which
//! inequalities hold with equality (warm-started from the last tick) turns the conic program into
//! an equality-constrained QP, solved in closed form on its KKT system; the guess is accepted only
//! when the solution satisfies every KKT condition of the full conic problem, so that it *is* the
//! problem's unique optimum (convex problem, positive-definite Hessian in y = [q̈ | F]). Otherwise
//! the guess is corrected and solved again, and after a few rounds the caller falls back to clarabel.
//!
//! τ is eliminated through the actuated rows of the dynamics, `τ = (M q̈ + h − J_cᵀF)_a` (its cost
//! is zero, so this is exact). What remains, over y:
//!
//! ```text
//! minimise   ½ yᵀ diag(H, w_F I) y + cᵀy
//! subject to (M q̈ + h − J_cᵀF)_u = 0,  J_c q̈ = r_c                       (always)
//!            W_j^{1/2} A_j q̈ = z_j*   for every earlier level j of a strict hierarchy   (always)
//!            active rows aᵢᵀ y = bᵢ of the inequalities aᵢᵀ y ≤ bᵢ                 (multiplier λᵢ ≥ 0)
//!            f_p = f_min n for a cone at its apex                   (−λ_p in the dual cone: −λ_n ≥ μ‖λ_t‖)
//!            uᵀ(t₁, t₂)ᵀ f_p − μ nᵀf_p ≤ 0 for a cone on its boundary, u = f_t/‖f_t‖      (λ ≥ 0)
//! ```
//!
//! KKT by the Schur complement of the block-diagonal Hessian (Cholesky `H = L Lᵀ` once per tick):
//! `S = E H⁻¹ Eᵀ`, `S λ = −b − E H⁻¹ c`, `y = −H⁻¹(c + Eᵀλ)`, with one step of iterative refinement
//! when the residual asks for it. `S = XᵀX + GᵀG` is a sum of Gram matrices, `X = L⁻¹E_qᵀ` and
//! `G = H_F^{-1/2}E_Fᵀ` (`kkt`). A point at its apex is not three rows `Q_p f_p = f_min e_n`: its
//! force is pinned there and its variables leave the system (its block of `H_F⁻¹` is zero, its
//! force moves the other rows' right-hand sides), and its multipliers follow from its
//! stationarity, `λ_p = −Q_p (H_p f_p + c_p + Σ_i λ_i E_i,pᵀ)` — the same KKT point, with `S`
//! smaller by three rows a point. Measured on Talos's three-level closed loop (`wbc bench-tick
//! --robot talos --push 100 --ticks 1500 --levels 3`), the slowest 1 % of ticks carry 12–18 such
//! rows beside 18–27 fixed ones. A cone on its boundary is the nonlinear case, `φ_p(f) = ‖f_t‖ − μ f_n
//! = 0`, taken by Newton's method on the KKT system (SQP): since φ is positively homogeneous, its
//! linearisation at the current force is the supporting half-space row `∇φᵀ f = ûᵀ f_t − μ f_n = 0`
//! (û = f_t/‖f_t‖), and the Lagrangian's curvature `ν ∇²φ = (ν/‖f_t‖) t⊥t⊥ᵀ` (t⊥ the tangent
//! orthogonal to û) enters the point's 3 × 3 force Hessian; rounds repeat until û agrees with the
//! solution's direction (quadratic convergence) and the curvature exerts no force there
//! (`κ t⊥ᵀf ≈ 0`), where the row's KKT conditions are the cone's.
//! ‖f_t‖ is taken as the radius the constraint gives, μ f_n (the same at the solution), and a cone
//! that has just reached its boundary starts with a stiff curvature ([`ENTRY_CURVATURE`]) until its
//! multiplier is known, so that its tangential force does not swing across on the first round.
//!
//! A strict hierarchy is solved level after level, each level by its own active set (warm-started
//! from the same level's last tick): level k holds every earlier level j at its optimal task
//! value `z_j*` ([`crate::formulation::LevelRows::value`]), which is unique because a level's
//! task residual is strictly convex in it — the rows the conic program holds too.
//!
//! The relaxed problem (an infeasible tick's, [`crate::formulation::Relaxation`]) is solved by
//! the same rounds with its slacks eliminated (`relaxed`): the contact motion becomes the cost
//! term `½ w_c ‖J_c q̈ − r_c‖²`, and each acceleration bound a soft bound whose guess is the
//! piece of `½ w_q dist(q̈_a, [lo, hi])²` the joint is on.

mod cones;
mod dual;
mod guess;
mod kkt;
mod relaxed;
mod rows;

pub use cones::ConeState;

use super::linalg::{cholesky, grow};
use super::{HqpSolver, SolveError, SolvePath, SolveReport};
use crate::formulation::{DecisionLayout, StackedProblem};
use dynamics::Model;

/// Largest number of corrected guesses before giving up (then clarabel decides). A guess that
/// repeats one of the same solve's earlier guesses ends the solve at once (a cycle: see
/// `guess_signature`), so this bounds the converging solves only. Measured on the stepping
/// trials (`wbc bench-tick --states stepping`): the biped's lift-off tick, whose guess changes
/// most, settles in 12 rounds and Talos's touchdown in 20, where at 10 they went to clarabel
/// (1.0 and 2.1 ms with its set-up for the new contact set).
pub const MAX_ROUNDS: usize = 24;
/// Most inequalities that become active in one round (the most violated first; see
/// `admit_entering` for the measurement behind 1).
pub const MAX_ENTERING: usize = 1;
/// Primal tolerance: a constraint may be violated by this much, relative to max(1, |bound|).
pub const PRIMAL_TOL: f64 = 1e-9;
/// Dual tolerance: a multiplier may have the wrong sign by this much, relative to max(1, max |λ|).
pub const DUAL_TOL: f64 = 1e-9;
/// Curvature a cone gets on its first round on the boundary, before its multiplier is known: stiff,
/// so that the tangential force stays along the chosen direction instead of swinging across.
pub const ENTRY_CURVATURE: f64 = 1.0;
/// A Schur-complement pivot below this share of its diagonal entry marks a row that depends on
/// the rows before it (see `cholesky_semidefinite`): measured on the biped's three-level
/// hierarchy, 1e-8 also dropped rows that were needed (its posture level then failed the
/// residual check on 849 of 1,000 ticks), 1e-10 none.
pub const DEPENDENT_PIVOT: f64 = 1e-10;
/// Most steps of iterative refinement of one KKT solve (taken while each at least halves the
/// residual).
pub const REFINEMENT_STEPS: usize = 3;
/// Largest accepted KKT residual (relative).
pub const KKT_TOL: f64 = 1e-9;
/// A KKT solve whose residuals are at most this (relative) is not refined further, on a level
/// whose optimum the later levels hold (its task value is their constraint), or whose guess has
/// active inequality rows (their multipliers' signs decide the next guess): a thousandth of
/// [`KKT_TOL`].
pub const REFINE_ABOVE_HELD: f64 = 1e-3 * KKT_TOL;
/// The same for the last level with no active inequality row, whose solution is the command:
/// a tenth of [`KKT_TOL`]. Measured on Talos's three levels (`wbc bench-tick --robot talos
/// --push 100 --levels 3`), the posture level's first solve leaves a primal residual of
/// 1e-12–2e-11 on every tick (its Hessian is the posture weights and the 1e-6 regulariser on
/// the base, whose inverse spans 1e6), and refining it to [`REFINE_ABOVE_HELD`] cost 2.6 µs of
/// the 77 µs tick. The other cases need the margin: a held level refined only to a tenth of
/// [`KKT_TOL`] left Talos's four levels (the torso level held by the posture level) 99.67 %
/// settled, not 100 %; a last level with active rows so refined sent 2 and 3 of the biped's
/// 1,200 three- and four-level ticks at 120 N to clarabel, not 1 (`wbc bench-tick --robot
/// biped --push 120 --ticks 1200 --levels 3|4`).
pub const REFINE_ABOVE_LAST: f64 = 0.1 * KKT_TOL;

/// Which side of a two-sided bound holds with equality.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Bound {
    /// Neither.
    Free,
    /// The upper bound.
    Upper,
    /// The lower bound.
    Lower,
}

/// What one KKT row is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Row {
    Base,
    Motion,
    Level,
    Torque(usize, f64),
    Qdd(usize, f64),
    Normal(usize, f64),
    Boundary(usize),
}

/// A guess: which side of each torque and acceleration bound and of each normal-force bound
/// holds with equality, each cone's state, and each boundary cone's Newton curvature.
#[derive(Clone, Debug, Default)]
struct Guess {
    torque: Vec<Bound>,
    qdd: Vec<Bound>,
    normal: Vec<Bound>,
    cone: Vec<ConeState>,
    curvature: Vec<f64>,
}

impl Guess {
    /// Room for `na` joints and `np` points (no allocation in `copy_from` after it).
    fn reserve(&mut self, na: usize, np: usize) {
        fn room<T>(v: &mut Vec<T>, n: usize) {
            if v.capacity() < n {
                v.reserve(n - v.len());
            }
        }
        room(&mut self.torque, na);
        room(&mut self.qdd, na);
        room(&mut self.normal, np);
        room(&mut self.cone, np);
        room(&mut self.curvature, np);
    }

    /// Becomes a copy of `other` (no allocation within the reserved room).
    fn copy_from(&mut self, other: &Guess) {
        fn copy<T: Copy>(to: &mut Vec<T>, from: &[T]) {
            to.clear();
            to.extend_from_slice(from);
        }
        copy(&mut self.torque, &other.torque);
        copy(&mut self.qdd, &other.qdd);
        copy(&mut self.normal, &other.normal);
        copy(&mut self.cone, &other.cone);
        copy(&mut self.curvature, &other.curvature);
    }

    /// Whether `other` was made for as many joints and points.
    fn same_shape(&self, other: &Guess) -> bool {
        self.torque.len() == other.torque.len() && self.cone.len() == other.cone.len()
    }
}

/// The result of an accepted solve.
#[derive(Clone, Copy, Debug)]
pub struct ActiveSetInfo {
    /// Number of active inequality rows at the solution (a point at its apex counts its three,
    /// `f = f_min n`, though its force is pinned rather than held by rows).
    pub active_rows: usize,
    /// Largest primal residual of the equality rows (relative).
    pub r_prim: f64,
    /// Largest stationarity residual (relative).
    pub r_dual: f64,
}

/// The active-set solver: the active set (kept between ticks as the next guess) and preallocated
/// work space.
#[derive(Clone, Debug, Default)]
pub struct ActiveSet {
    rounds: u32,
    /// Most rounds of the next solves (0: [`MAX_ROUNDS`]; see [`ActiveSet::set_round_limit`]).
    round_limit: usize,
    /// Rows every guess shares: the unactuated dynamics, the contact motion and the earlier
    /// levels' (set by `build_fixed_rows`).
    n_fixed: usize,
    /// Fixed rows already in place for the next solve, taken from the level before
    /// ([`ActiveSet::adopt_fixed_rows`]; 0: none).
    adopted_fixed: usize,
    /// The body of each force point the guess was made for (a new contact set resets it).
    point_body: Vec<usize>,
    /// The solution `x = [q̈ | F | τ]` of the last accepted solve.
    solution: Vec<f64>,
    /// The current guess (after an accepted solve, its active set: the next tick's guess).
    guess: Guess,
    /// The point states before a change of the contact set (see `adopt_shape`).
    prev_cone: Vec<ConeState>,
    prev_normal: Vec<Bound>,
    prev_curvature: Vec<f64>,
    /// Points the dual check moved off their apex this round: their force is still the apex's,
    /// so the primal check leaves them alone until the next round's solution.
    released: Vec<bool>,
    /// The guess [`ActiveSet::adopt_guess`] replaced.
    saved: Guess,
    /// Whether the last adopted guess did not settle (the controller then keeps this set's own
    /// guess until it goes stale: `Controller::solve_level_by_active_set`).
    pub(crate) adoption_failed: bool,
    /// Boundary cones whose Newton curvature still pulled their force this round
    /// (`curvature_vanishes`): their direction is re-aimed however small the turn.
    pulled: Vec<bool>,
    /// Violated inequalities queued to enter this round, with their scores.
    entering: Vec<(f64, guess::Entering)>,
    perp: Vec<[f64; 3]>,
    /// The multipliers of each point at its apex, in its frame (normal, t₁, t₂): implied by
    /// the point's stationarity, the point having no rows (`apex_multipliers`).
    apex_lambda: Vec<[f64; 3]>,
    /// Work space of the null directions in the rows' own metric (`dual::dependency_on_rows`).
    nullspace: dual::NullSpaceScratch,
    /// `apex_lambda` before a multiplier repair (`dual::repair_multipliers`).
    apex_saved: Vec<[f64; 3]>,
    /// The pinned force `f_min n` of each point at its apex (`build_active_rows`).
    apex_force: Vec<[f64; 3]>,
    /// The apex multipliers' change along each null direction of the rows
    /// (`dual::null_directions`).
    null_apex: Vec<[f64; 3]>,
    /// Each point's `α_p` of `H_p^{-1/2}` (`cones::hessian_sqrt_factors`, per factorisation).
    sqrt_alpha: Vec<f64>,
    rows: Vec<Row>,
    /// `G = H_F^{-1/2} E_Fᵀ`, a row per active row (the force part of `S = XᵀX + GᵀG`).
    g: Vec<f64>,
    s_fixed: Vec<f64>,
    chol: Vec<f64>,
    /// The envelopes of H's factor, S's and `base_gram`'s (`linalg::envelope`).
    chol_first: Vec<usize>,
    s_first: Vec<usize>,
    base_first: Vec<usize>,
    /// Each row's nonzero spans: of E's row, of X's, of its force part, of G's (`factor`).
    e_span: Vec<(usize, usize)>,
    x_span: Vec<(usize, usize)>,
    f_span: Vec<(usize, usize)>,
    g_span: Vec<(usize, usize)>,
    e: Vec<f64>,
    b: Vec<f64>,
    x: Vec<f64>,
    s: Vec<f64>,
    lambda: Vec<f64>,
    c: Vec<f64>,
    w: Vec<f64>,
    y: Vec<f64>,
    dy: Vec<f64>,
    dlambda: Vec<f64>,
    res_d: Vec<f64>,
    res_p: Vec<f64>,
    /// The rows the last factorisation found dependent on the rows before them.
    dependent: Vec<bool>,
    /// Each row's Schur-complement pivot relative to its diagonal entry (last factorisation).
    pivot_ratio: Vec<f64>,
    /// Null directions of the active rows (`dual::MAX_NULL_DIRECTIONS` × rows).
    null: Vec<f64>,
    /// `M_b M_bᵀ` of the unactuated dynamics rows' q̈ part, factorised, and a fit's coefficients
    /// (see `reduce_level_rows`).
    base_gram: Vec<f64>,
    base_coef: Vec<f64>,
    tmp: Vec<f64>,
    tau: Vec<f64>,
    /// `dual::polish_stationarity`'s copies of y and of two multiplier vectors.
    polish: Vec<f64>,
}

impl ActiveSet {
    /// Forgets the active set (every inequality inactive).
    pub fn reset(&mut self) {
        self.guess.torque.iter_mut().for_each(|b| *b = Bound::Free);
        self.guess.qdd.iter_mut().for_each(|b| *b = Bound::Free);
        self.guess.normal.iter_mut().for_each(|b| *b = Bound::Free);
        self.guess
            .cone
            .iter_mut()
            .for_each(|c| *c = ConeState::Interior);
        self.guess.curvature.iter_mut().for_each(|c| *c = 0.0);
    }

    /// Takes `other`'s guess — every bound's side, every cone's state and curvature — when both
    /// were made for the same contact set, keeping its own for [`ActiveSet::restore_guess`]
    /// (else keeps its own and returns false). A strict hierarchy's level k starts from level
    /// k − 1's solution of the same tick: what changed in the active set since the last tick (a
    /// cone reaching its boundary, a torque its limit) changed for every level alike, and each
    /// level would otherwise find it by its own rounds. A boundary cone takes the other's
    /// direction and curvature too: measured on Talos's three levels, keeping the level's own
    /// left 4.12 rounds per tick, against 3.43 with them taken.
    pub fn adopt_guess(&mut self, other: &ActiveSet) -> bool {
        if self.point_body != other.point_body || !self.guess.same_shape(&other.guess) {
            return false;
        }
        self.saved.copy_from(&self.guess);
        self.guess.copy_from(&other.guess);
        true
    }

    /// Takes `other`'s fixed rows as the first fixed rows of the next solve of `stack`:
    /// `other` solved the level before this one in the same tick, whose fixed rows (the
    /// unactuated dynamics, the contact motion, the levels before it, reduced:
    /// `build_fixed_rows`) are this level's but for that level's own rows, which the solve
    /// then writes and reduces alone. They are the rows built again, to the bit (the same rows
    /// of the same stack by the same arithmetic). Measured on Talos's three levels (`wbc
    /// bench-tick --robot talos --push 100 --levels 3`): building and reducing the posture
    /// level's fixed rows took 3.3 µs, the torso level's 2.6 µs, the first level's 0.7 µs.
    pub fn adopt_fixed_rows(&mut self, other: &ActiveSet, stack: &StackedProblem) {
        self.adopted_fixed = 0;
        let (n, ny) = (other.n_fixed, stack.layout.ny());
        if stack.layout.relaxed || other.rows.len() < n || other.e.len() < n * ny {
            return;
        }
        self.ensure(stack);
        self.e[..n * ny].copy_from_slice(&other.e[..n * ny]);
        self.b[..n].copy_from_slice(&other.b[..n]);
        self.rows.clear();
        self.rows.extend_from_slice(&other.rows[..n]);
        self.adopted_fixed = n;
    }

    /// Goes back to the guess the last [`ActiveSet::adopt_guess`] replaced; false (and nothing
    /// changed) when there is none of this set's shape.
    pub fn restore_guess(&mut self) -> bool {
        let fits = self.saved.same_shape(&self.guess);
        if fits {
            self.guess.copy_from(&self.saved);
        }
        fits
    }

    /// Limits the next solves to `rounds` rounds (at most [`MAX_ROUNDS`]; 0 restores it). For a
    /// problem expected not to settle, such as the hard problem of a tick after an infeasible
    /// one (`Controller`), so that it reaches clarabel's verdict without the futile rounds.
    pub fn set_round_limit(&mut self, rounds: usize) {
        self.round_limit = rounds.min(MAX_ROUNDS);
    }

    /// KKT solves (rounds) the last [`ActiveSet::solve_stack`] used, settled or not.
    pub fn rounds(&self) -> u32 {
        self.rounds
    }

    /// The solution's `[q̈ | F]` (valid after an accepted [`ActiveSet::solve_stack`]).
    pub fn y(&self) -> &[f64] {
        &self.y
    }

    /// The solution's torques (valid after an accepted [`ActiveSet::solve_stack`]).
    pub fn tau(&self) -> &[f64] {
        &self.tau
    }

    /// Grows the work space for `stack` (no allocation when it fits).
    pub(crate) fn ensure(&mut self, stack: &StackedProblem) {
        let d = stack.layout;
        let level_rows: usize = stack.earlier_levels().iter().map(|l| l.a.nrows()).sum();
        let n_fixed = d.actuated_offset + d.n_motion + level_rows;
        let max_rows = n_fixed + 2 * d.na + 3 * d.np;
        grow(&mut self.guess.torque, d.na, Bound::Free);
        grow(&mut self.guess.qdd, d.na, Bound::Free);
        grow(&mut self.guess.normal, d.np, Bound::Free);
        grow(&mut self.guess.cone, d.np, ConeState::Interior);
        grow(&mut self.guess.curvature, d.np, 0.0);
        grow(&mut self.released, d.np, false);
        grow(&mut self.pulled, d.np, false);
        self.saved.reserve(d.na, self.guess.cone.len());
        // The previous contact set may have had more points than this one (vectors only grow).
        let most_points = self.guess.cone.len().max(self.point_body.len());
        grow(&mut self.prev_cone, most_points, ConeState::Interior);
        grow(&mut self.prev_normal, most_points, Bound::Free);
        grow(&mut self.prev_curvature, most_points, 0.0);
        if self.point_body.capacity() < d.np {
            self.point_body.reserve(d.np - self.point_body.len());
        }
        let queue = 2 * d.na + 2 * d.np;
        if self.entering.capacity() < queue {
            self.entering.reserve(queue - self.entering.len());
        }
        grow(&mut self.perp, d.np, [0.0; 3]);
        grow(&mut self.sqrt_alpha, d.np, 0.0);
        grow(&mut self.apex_lambda, d.np, [0.0; 3]);
        grow(&mut self.apex_force, d.np, [0.0; 3]);
        grow(&mut self.apex_saved, d.np, [0.0; 3]);
        self.nullspace.ensure(max_rows, d.ny());
        grow(
            &mut self.null_apex,
            dual::MAX_NULL_DIRECTIONS * d.np,
            [0.0; 3],
        );
        grow(&mut self.g, max_rows * 3 * d.np, 0.0);
        if self.rows.capacity() < max_rows {
            self.rows.reserve(max_rows - self.rows.len());
        }
        grow(&mut self.chol, d.nv * d.nv, 0.0);
        grow(&mut self.chol_first, d.nv, 0);
        grow(&mut self.s_first, max_rows, 0);
        grow(&mut self.base_first, d.actuated_offset, 0);
        for v in [
            &mut self.e_span,
            &mut self.x_span,
            &mut self.f_span,
            &mut self.g_span,
        ] {
            grow(v, max_rows, (0, 0));
        }
        grow(&mut self.e, max_rows * d.ny(), 0.0);
        grow(&mut self.x, max_rows * d.nv, 0.0);
        grow(&mut self.s, max_rows * max_rows, 0.0);
        grow(&mut self.s_fixed, n_fixed * n_fixed, 0.0);
        for v in [
            &mut self.b,
            &mut self.lambda,
            &mut self.dlambda,
            &mut self.res_p,
        ] {
            grow(v, max_rows, 0.0);
        }
        grow(&mut self.dependent, max_rows, false);
        grow(&mut self.pivot_ratio, max_rows, 1.0);
        grow(
            &mut self.base_gram,
            d.actuated_offset * d.actuated_offset,
            0.0,
        );
        grow(&mut self.base_coef, d.actuated_offset, 0.0);
        grow(&mut self.null, dual::MAX_NULL_DIRECTIONS * max_rows, 0.0);
        for v in [
            &mut self.c,
            &mut self.w,
            &mut self.y,
            &mut self.dy,
            &mut self.res_d,
            &mut self.tmp,
        ] {
            grow(v, d.ny().max(max_rows), 0.0);
        }
        grow(&mut self.tau, d.na, 0.0);
        grow(&mut self.polish, d.ny() + 2 * max_rows + 3 * d.np, 0.0);
        grow(&mut self.solution, d.n(), 0.0);
    }

    /// Carries the guess over a change of the contact set (the bodies of the force points): a
    /// point that persists — the k-th point on the same body before and after — keeps its cone
    /// state, normal bound and curvature at its new index; a new point starts inactive. The
    /// torque and acceleration bounds keep theirs (the same joints). A contact made or broken
    /// thus costs the rounds of its own points, not those of the whole guess again.
    fn adopt_shape(&mut self, stack: &StackedProblem) {
        if self.point_body == stack.point_body {
            return;
        }
        let old = self.point_body.len();
        self.prev_cone[..old].copy_from_slice(&self.guess.cone[..old]);
        self.prev_normal[..old].copy_from_slice(&self.guess.normal[..old]);
        self.prev_curvature[..old].copy_from_slice(&self.guess.curvature[..old]);
        for (p, &body) in stack.point_body.iter().enumerate() {
            let k = stack.point_body[..p].iter().filter(|&&b| b == body).count();
            let before = (0..old).filter(|&q| self.point_body[q] == body).nth(k);
            (
                self.guess.cone[p],
                self.guess.normal[p],
                self.guess.curvature[p],
            ) = match before {
                Some(q) => (
                    self.prev_cone[q],
                    self.prev_normal[q],
                    self.prev_curvature[q],
                ),
                None => (ConeState::Interior, Bound::Free, 0.0),
            };
        }
        self.point_body.clear();
        self.point_body.extend_from_slice(&stack.point_body);
    }

    /// Factorises `H = L Lᵀ` and writes the linear cost `c = [g | −w_F share e_z]`; false when
    /// H is not numerically positive definite. For the relaxed problem, H and g are the
    /// penalised ones (`relaxed::penalised_cost`).
    fn prepare_cost(&mut self, d: DecisionLayout, stack: &StackedProblem) -> bool {
        let nv = d.nv;
        // Row i of H's lower triangle is the head of its column i (H is symmetric to the bit:
        // `InverseDynamics::prepare_level`), contiguous in nalgebra's column-major storage.
        for i in 0..nv {
            self.chol[i * nv..i * nv + i + 1]
                .copy_from_slice(&stack.hessian.column(i).as_slice()[..=i]);
        }
        self.c[..nv].copy_from_slice(stack.gradient.as_slice());
        if d.relaxed {
            self.add_slack_penalties(d, stack);
        }
        if !cholesky(&mut self.chol, nv, &mut self.chol_first) {
            return false;
        }
        for p in 0..d.np {
            self.c[nv + 3 * p] = 0.0;
            self.c[nv + 3 * p + 1] = 0.0;
            self.c[nv + 3 * p + 2] = -stack.force_weight * stack.force_share;
        }
        true
    }

    /// Solves the level of `stack` exactly, its earlier levels held at their task values: up to
    /// [`MAX_ROUNDS`] guesses, each an equality-constrained QP solved on its KKT system and
    /// accepted only when every KKT condition of the conic program holds. Allocates only when
    /// the problem grew.
    pub fn solve_stack(&mut self, stack: &StackedProblem) -> Result<ActiveSetInfo, SolveError> {
        let d = stack.layout;
        // Rows adopted for this solve only (a solve that stops before building its rows must
        // not leave them for the next tick's).
        let adopted = std::mem::take(&mut self.adopted_fixed);
        self.ensure(stack);
        self.adopt_shape(stack);
        self.rounds = 0;
        let positive_force_weight = stack.force_weight > 0.0;
        if !positive_force_weight
            || (d.relaxed && !relaxed::applies(stack))
            || !self.prepare_cost(d, stack)
        {
            return Err(SolveError::NotApplicable);
        }
        self.build_fixed_rows(d, stack, adopted);
        let mut seen = [0u64; MAX_ROUNDS];
        let limit = match self.round_limit {
            0 => MAX_ROUNDS,
            n => n,
        };
        for round in 1..=limit {
            self.rounds = round as u32;
            // The relaxed problem's soft joint bounds are terms of H: a round that changed
            // them factorises it again, and the fixed rows' X with it.
            if d.relaxed && round > 1 && !self.prepare_cost(d, stack) {
                return Err(SolveError::NotApplicable);
            }
            self.build_active_rows(d, stack);
            let m = self.rows.len();
            if !self.factor(d, stack.force_weight, round > 1 && !d.relaxed) {
                return Err(SolveError::Singular {
                    rounds: self.rounds,
                });
            }
            let (rp, rd) = self.solve_refined(d, stack);
            if !(rp <= KKT_TOL && rd <= KKT_TOL) {
                if self.release_inconsistent(d) {
                    continue;
                }
                return Err(SolveError::Inaccurate {
                    rounds: self.rounds,
                });
            }
            self.compute_tau(d, stack);
            if self.update_guess(d, stack) {
                let pinned = self.guess.cone[..d.np]
                    .iter()
                    .filter(|c| **c == ConeState::Apex)
                    .count();
                return Ok(ActiveSetInfo {
                    active_rows: m - self.n_fixed + 3 * pinned,
                    r_prim: rp,
                    r_dual: rd,
                });
            }
            let signature = self.guess_signature(d);
            if seen[..round - 1].contains(&signature) {
                break;
            }
            seen[round - 1] = signature;
        }
        Err(SolveError::NotSettled {
            rounds: self.rounds,
        })
    }

    /// A hash (FNV-1a) of the whole guess: every bound's side, every cone's state with its
    /// boundary direction and curvature to the bit. A round's guess is a function of the one
    /// before (the same rows, the same arithmetic), so a repeated signature is a cycle that no
    /// further round leaves, while a converging Newton iteration on a boundary cone changes
    /// its direction's bits every round.
    fn guess_signature(&self, d: DecisionLayout) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut eat = |x: u64| {
            h ^= x;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        };
        for b in self.guess.torque[..d.na]
            .iter()
            .chain(&self.guess.qdd[..d.na])
            .chain(&self.guess.normal[..d.np])
        {
            eat(*b as u64);
        }
        for p in 0..d.np {
            match self.guess.cone[p] {
                ConeState::Interior => eat(1),
                ConeState::Apex => eat(2),
                ConeState::Boundary(u) => {
                    eat(3);
                    eat(u[0].to_bits());
                    eat(u[1].to_bits());
                }
            }
            eat(self.guess.curvature[p].to_bits());
        }
        h
    }

    /// One KKT solve of the current guess, refined while the residual asks for it (and each
    /// step at least halves it); returns the relative primal and dual residuals.
    fn solve_refined(&mut self, d: DecisionLayout, stack: &StackedProblem) -> (f64, f64) {
        let m = self.rows.len();
        let (c, b) = (std::mem::take(&mut self.c), std::mem::take(&mut self.b));
        self.kkt_solve(d, stack.force_weight, &c, &b[..m], false);
        (self.c, self.b) = (c, b);
        let (mut rp, mut rd) = self.own_residuals(d, stack);
        let only_fixed_rows = self.rows.len() == self.n_fixed;
        let target = if stack.last_level && only_fixed_rows {
            REFINE_ABOVE_LAST
        } else {
            REFINE_ABOVE_HELD
        };
        for _ in 0..REFINEMENT_STEPS {
            if rp <= target && rd <= target {
                break;
            }
            self.refinement_step(d, stack.force_weight);
            let (rp_new, rd_new) = self.own_residuals(d, stack);
            let stalled = rp_new.max(rd_new) > 0.5 * rp.max(rd);
            (rp, rd) = (rp_new, rd_new);
            if stalled {
                break;
            }
        }
        (rp, rd)
    }
}

impl ActiveSet {
    /// The last accepted solution against every row of `problem` (`StackedProblem::violation`),
    /// or the violation as an error.
    pub fn check_violation(&self, problem: &StackedProblem) -> Result<(), SolveError> {
        let violation = problem.violation(&self.solution);
        if violation.acceptable() {
            Ok(())
        } else {
            Err(SolveError::Violated {
                violation,
                rounds: self.rounds,
            })
        }
    }
}

impl HqpSolver for ActiveSet {
    fn name(&self) -> &'static str {
        "active set"
    }

    /// Every level of a strict hierarchy, and the relaxed problem (its slacks eliminated:
    /// `relaxed`).
    fn accepts(&self, _problem: &StackedProblem) -> bool {
        true
    }

    fn solve(
        &mut self,
        _model: &Model,
        problem: &StackedProblem,
    ) -> Result<SolveReport, SolveError> {
        let info = self.solve_stack(problem)?;
        let l = problem.layout;
        self.solution[..l.ny()].copy_from_slice(&self.y[..l.ny()]);
        self.solution[l.tau()].copy_from_slice(&self.tau[..l.na]);
        if l.relaxed {
            self.write_slacks(l, problem);
        }
        // The check against the conic program's rows (dynamics with τ, bounds, cones, earlier
        // levels) guards the command. A level the later levels hold is checked by the caller
        // only if its solution becomes the command (a later level failing:
        // `Controller::solve`); otherwise the last level's check covers every hard row, and the
        // held level's KKT conditions, checked above, are what make its task value optimal.
        if problem.last_level {
            self.check_violation(problem)?;
        }
        Ok(SolveReport {
            path: SolvePath::ActiveSet,
            exact: true,
            rounds: self.rounds,
            active_rows: info.active_rows as u32,
            iterations: 0,
            r_prim: info.r_prim,
            r_dual: info.r_dual,
            objective: problem.objective(&self.y[l.qdd()], &self.y[l.forces()])
                + problem.slack_penalty(&self.solution),
            status: "active set",
        })
    }

    fn solution(&self) -> &[f64] {
        &self.solution[..]
    }

    fn warm_start(&mut self, problem: &StackedProblem, x: &[f64]) {
        self.guess_from(problem, x);
    }
}
