//! Exact solve of a single-level tick by a primal–dual active-set method: a guess of which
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
//!            active rows aᵢᵀ y = bᵢ of the inequalities aᵢᵀ y ≤ bᵢ                 (multiplier λᵢ ≥ 0)
//!            f_p = 0 for a cone at its apex                         (−λ_p in the dual cone: −λ_n ≥ μ‖λ_t‖)
//!            uᵀ(t₁, t₂)ᵀ f_p − μ nᵀf_p ≤ 0 for a cone on its boundary, u = f_t/‖f_t‖      (λ ≥ 0)
//! ```
//!
//! KKT by the Schur complement of the block-diagonal Hessian (Cholesky `H = L Lᵀ` once per tick):
//! `S = E H⁻¹ Eᵀ`, `S λ = −b − E H⁻¹ c`, `y = −H⁻¹(c + Eᵀλ)`, with one step of iterative refinement
//! when the residual asks for it. A cone on its boundary is the nonlinear case, `φ_p(f) = ‖f_t‖ − μ f_n
//! = 0`, taken by Newton's method on the KKT system (SQP): since φ is positively homogeneous, its
//! linearisation at the current force is the supporting half-space row `∇φᵀ f = ûᵀ f_t − μ f_n = 0`
//! (û = f_t/‖f_t‖), and the Lagrangian's curvature `ν ∇²φ = (ν/‖f_t‖) t⊥t⊥ᵀ` (t⊥ the tangent
//! orthogonal to û) enters the point's 3 × 3 force Hessian; rounds repeat until û agrees with the
//! solution's direction (quadratic convergence), where the row's KKT conditions are the cone's.
//! ‖f_t‖ is taken as the radius the constraint gives, μ f_n (the same at the solution), and a cone
//! that has just reached its boundary starts with a stiff curvature ([`ENTRY_CURVATURE`]) until its
//! multiplier is known, so that its tangential force does not swing across on the first round.

// The kernels below index rows and columns as the formulas in these docs do.
#![allow(clippy::needless_range_loop)]

use crate::stack::StackedProblem;
use dynamics::{Data, Model};

/// Largest number of corrected guesses before giving up (then clarabel decides).
pub const MAX_ROUNDS: usize = 10;
/// Primal tolerance: a constraint may be violated by this much, relative to max(1, |bound|).
pub const PRIMAL_TOL: f64 = 1e-9;
/// Dual tolerance: a multiplier may have the wrong sign by this much, relative to max(1, max |λ|).
pub const DUAL_TOL: f64 = 1e-9;
/// Curvature a cone gets on its first round on the boundary, before its multiplier is known: stiff,
/// so that the tangential force stays along the chosen direction instead of swinging across.
pub const ENTRY_CURVATURE: f64 = 1.0;
/// Largest accepted KKT residual (relative).
pub const KKT_TOL: f64 = 1e-9;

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

/// Where a point force sits in its friction cone.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ConeState {
    /// Strictly inside (the cone constraint is inactive).
    Interior,
    /// At the apex: `f_p = 0`.
    Apex,
    /// On the boundary `‖f_t‖ = μ f_n`, tangential force along the unit vector `u` (in (t₁, t₂)).
    Boundary([f64; 2]),
}

/// What one KKT row is.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Row {
    Base,
    Motion,
    Torque(usize, f64),
    Qdd(usize, f64),
    Normal(usize, f64),
    Apex(usize),
    Boundary(usize),
}

/// The result of an accepted solve.
#[derive(Clone, Copy, Debug)]
pub struct ActiveSetInfo {
    /// Number of active inequality rows at the solution.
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
    torque: Vec<Bound>,
    qdd: Vec<Bound>,
    normal: Vec<Bound>,
    cone: Vec<ConeState>,
    curvature: Vec<f64>,
    perp: Vec<[f64; 3]>,
    rows: Vec<Row>,
    hf_e: Vec<f64>,
    s_fixed: Vec<f64>,
    chol: Vec<f64>,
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
    tmp: Vec<f64>,
    mq: Vec<f64>,
    tau: Vec<f64>,
}

/// The problem's dimensions.
#[derive(Clone, Copy, Debug)]
struct Dims {
    nv: usize,
    na: usize,
    off: usize,
    np: usize,
    ny: usize,
    n_motion: usize,
}

impl ActiveSet {
    /// Forgets the active set (every inequality inactive), for a new contact set.
    pub fn reset(&mut self) {
        self.torque.iter_mut().for_each(|b| *b = Bound::Free);
        self.qdd.iter_mut().for_each(|b| *b = Bound::Free);
        self.normal.iter_mut().for_each(|b| *b = Bound::Free);
        self.cone.iter_mut().for_each(|c| *c = ConeState::Interior);
        self.curvature.iter_mut().for_each(|c| *c = 0.0);
    }

    /// KKT solves (rounds) the last [`ActiveSet::solve`] used, settled or not.
    pub fn rounds(&self) -> u32 {
        self.rounds
    }

    /// The solution's `[q̈ | F]` (valid after an accepted [`ActiveSet::solve`]).
    pub fn y(&self) -> &[f64] {
        &self.y
    }

    /// The solution's torques (valid after an accepted [`ActiveSet::solve`]).
    pub fn tau(&self) -> &[f64] {
        &self.tau
    }

    /// The cone states of the last solve (or guess), per point.
    pub fn cones(&self) -> &[ConeState] {
        &self.cone
    }

    fn dims(model: &Model, stack: &StackedProblem) -> Dims {
        let np = stack.n_points();
        Dims {
            nv: model.nv,
            na: model.n_actuated(),
            off: model.actuated_offset(),
            np,
            ny: model.nv + 3 * np,
            n_motion: stack.motion_jacobian.nrows(),
        }
    }

    fn ensure(&mut self, d: Dims) {
        let max_rows = d.off + d.n_motion + 2 * d.na + 3 * d.np;
        grow(&mut self.torque, d.na, Bound::Free);
        grow(&mut self.qdd, d.na, Bound::Free);
        grow(&mut self.normal, d.np, Bound::Free);
        grow(&mut self.cone, d.np, ConeState::Interior);
        grow(&mut self.curvature, d.np, 0.0);
        grow(&mut self.perp, d.np, [0.0; 3]);
        grow(&mut self.hf_e, max_rows * 3 * d.np, 0.0);
        if self.rows.capacity() < max_rows {
            self.rows.reserve(max_rows - self.rows.len());
        }
        grow(&mut self.chol, d.nv * d.nv, 0.0);
        grow(&mut self.e, max_rows * d.ny, 0.0);
        grow(&mut self.x, max_rows * d.nv, 0.0);
        grow(&mut self.s, max_rows * max_rows, 0.0);
        grow(&mut self.s_fixed, (d.off + d.n_motion).pow(2), 0.0);
        for v in [
            &mut self.b,
            &mut self.lambda,
            &mut self.dlambda,
            &mut self.res_p,
        ] {
            grow(v, max_rows, 0.0);
        }
        for v in [
            &mut self.c,
            &mut self.w,
            &mut self.y,
            &mut self.dy,
            &mut self.res_d,
            &mut self.tmp,
        ] {
            grow(v, d.ny.max(max_rows), 0.0);
        }
        grow(&mut self.mq, d.nv, 0.0);
        grow(&mut self.tau, d.na, 0.0);
    }

    /// Sets the guess from a solution `x = [q̈ | F | τ]` of the full problem (after a clarabel
    /// solve): a bound or cone counts as active when within `1e-6` (relative) of it.
    pub fn guess_from(
        &mut self,
        model: &Model,
        stack: &StackedProblem,
        torque_limit: &[f64],
        joint_limits: bool,
        x: &[f64],
    ) {
        let d = Self::dims(model, stack);
        self.ensure(d);
        let near = |a: f64, b: f64| (a - b).abs() <= 1e-6 * b.abs().max(1.0);
        for i in 0..d.na {
            let t = x[d.ny + i];
            self.torque[i] = side(near(t, torque_limit[i]), near(t, -torque_limit[i]));
            let a = x[d.off + i];
            self.qdd[i] = if joint_limits {
                side(near(a, stack.qdd_hi[i]), near(a, stack.qdd_lo[i]))
            } else {
                Bound::Free
            };
        }
        for p in 0..d.np {
            let f = &x[d.nv + 3 * p..d.nv + 3 * p + 3];
            let [n, t1, t2] = &stack.point_frames[p];
            let dot = |v: &nalgebra::Vector3<f64>| v.x * f[0] + v.y * f[1] + v.z * f[2];
            let (fn_, ft) = (dot(n), [dot(t1), dot(t2)]);
            let ftn = ft[0].hypot(ft[1]);
            let scale = stack.fmax[p].abs().max(1.0);
            self.cone[p] = if fn_.abs() + ftn <= 1e-6 * scale && stack.fmin[p] <= 0.0 {
                ConeState::Apex
            } else if ftn > 0.0 && stack.mu[p] * fn_ - ftn <= 1e-6 * scale {
                ConeState::Boundary([ft[0] / ftn, ft[1] / ftn])
            } else {
                ConeState::Interior
            };
            self.curvature[p] = ENTRY_CURVATURE;
            self.normal[p] = if self.cone[p] == ConeState::Apex {
                Bound::Free
            } else {
                side(
                    near(fn_, stack.fmax[p]),
                    stack.fmin[p] > 0.0 && near(fn_, stack.fmin[p]),
                )
            };
        }
    }

    /// Solves the single-level problem of `stack` exactly, or returns `None` (no active set found
    /// within [`MAX_ROUNDS`], a singular KKT system, or an inaccurate solve): the caller then runs
    /// clarabel. Reads `data.mass_matrix` and `data.nle`; allocates only when the problem grew.
    pub fn solve(
        &mut self,
        model: &Model,
        data: &Data,
        stack: &StackedProblem,
        torque_limit: &[f64],
        joint_limits: bool,
    ) -> Option<ActiveSetInfo> {
        let d = Self::dims(model, stack);
        self.ensure(d);
        if stack.force_weight.is_nan() || stack.force_weight <= 0.0 {
            return None;
        }
        // H = L Lᵀ (row-major lower triangle).
        let nv = d.nv;
        for i in 0..nv {
            for j in 0..=i {
                self.chol[i * nv + j] = stack.hessian[(i, j)];
            }
        }
        if !cholesky(&mut self.chol, nv) {
            return None;
        }
        // Linear cost c = [g | −w_F share e_z].
        self.c[..nv].copy_from_slice(stack.gradient.as_slice());
        for p in 0..d.np {
            self.c[nv + 3 * p] = 0.0;
            self.c[nv + 3 * p + 1] = 0.0;
            self.c[nv + 3 * p + 2] = -stack.force_weight * stack.force_share;
        }
        self.build_fixed_rows(d, data, stack);
        self.rounds = 0;
        for round in 1..=MAX_ROUNDS {
            self.rounds = round as u32;
            self.build_active_rows(d, data, stack, torque_limit);
            let m = self.rows.len();
            if m > d.ny || !self.factor(d, stack.force_weight, round > 1) {
                return None;
            }
            // Solve, then refine once if the residual asks for it.
            let (c, b) = (std::mem::take(&mut self.c), std::mem::take(&mut self.b));
            self.kkt_solve(d, stack.force_weight, &c, &b[..m], false);
            let (mut rp, mut rd) = self.residuals(d, stack, &c, &b[..m]);
            if rp > KKT_TOL * 1e-3 || rd > KKT_TOL * 1e-3 {
                let (rd_v, mut rp_v) = (
                    std::mem::take(&mut self.res_d),
                    std::mem::take(&mut self.res_p),
                );
                rp_v[..m].iter_mut().for_each(|r| *r = -*r);
                self.kkt_solve(d, stack.force_weight, &rd_v, &rp_v[..m], true);
                self.res_d = rd_v;
                self.res_p = rp_v;
                (rp, rd) = self.residuals(d, stack, &c, &b[..m]);
            }
            self.c = c;
            self.b = b;
            if !(rp <= KKT_TOL && rd <= KKT_TOL) {
                return None;
            }
            self.compute_tau(d, data, stack);
            if self.update_guess(d, stack, torque_limit, joint_limits) {
                let active_rows = m - d.off - d.n_motion;
                return Some(ActiveSetInfo {
                    active_rows,
                    r_prim: rp,
                    r_dual: rd,
                });
            }
        }
        None
    }

    /// Writes the rows every guess shares, the unactuated dynamics and the contact motion, into
    /// `e` (row-major, ny per row).
    fn build_fixed_rows(&mut self, d: Dims, data: &Data, stack: &StackedProblem) {
        self.rows.clear();
        let mut r = 0;
        // Unactuated dynamics rows: (M q̈ − J_cᵀ F)_k = −h_k.
        for k in 0..d.off {
            let row = self.row_mut(d, r);
            dynamics_row(row, d, data, stack, k, 1.0);
            self.b[r] = -data.nle[k];
            self.rows.push(Row::Base);
            r += 1;
        }
        for k in 0..d.n_motion {
            let row = self.row_mut(d, r);
            row.fill(0.0);
            for col in 0..d.nv {
                row[col] = stack.motion_jacobian[(k, col)];
            }
            self.b[r] = stack.motion_rhs[k];
            self.rows.push(Row::Motion);
            r += 1;
        }
    }

    /// Appends the rows of the current guess's active inequalities after the fixed ones.
    fn build_active_rows(
        &mut self,
        d: Dims,
        data: &Data,
        stack: &StackedProblem,
        torque_limit: &[f64],
    ) {
        let n_fixed = d.off + d.n_motion;
        self.rows.truncate(n_fixed);
        let mut r = n_fixed;
        for i in 0..d.na {
            let sign = match self.torque[i] {
                Bound::Free => continue,
                Bound::Upper => 1.0,
                Bound::Lower => -1.0,
            };
            let row = self.row_mut(d, r);
            dynamics_row(row, d, data, stack, d.off + i, sign);
            self.b[r] = torque_limit[i] - sign * data.nle[d.off + i];
            self.rows.push(Row::Torque(i, sign));
            r += 1;
        }
        for i in 0..d.na {
            let (sign, bound) = match self.qdd[i] {
                Bound::Free => continue,
                Bound::Upper => (1.0, stack.qdd_hi[i]),
                Bound::Lower => (-1.0, -stack.qdd_lo[i]),
            };
            let row = self.row_mut(d, r);
            row.fill(0.0);
            row[d.off + i] = sign;
            self.b[r] = bound;
            self.rows.push(Row::Qdd(i, sign));
            r += 1;
        }
        for p in 0..d.np {
            let [n, t1, t2] = stack.point_frames[p];
            let f0 = d.nv + 3 * p;
            match self.cone[p] {
                ConeState::Apex => {
                    for axis in [n, t1, t2] {
                        let row = self.row_mut(d, r);
                        row.fill(0.0);
                        row[f0..f0 + 3].copy_from_slice(axis.as_slice());
                        self.b[r] = 0.0;
                        self.rows.push(Row::Apex(p));
                        r += 1;
                    }
                    continue;
                }
                ConeState::Boundary(u) => {
                    let a = t1 * u[0] + t2 * u[1] - n * stack.mu[p];
                    let perp = t2 * u[0] - t1 * u[1];
                    self.perp[p] = [perp.x, perp.y, perp.z];
                    let row = self.row_mut(d, r);
                    row.fill(0.0);
                    row[f0..f0 + 3].copy_from_slice(a.as_slice());
                    self.b[r] = 0.0;
                    self.rows.push(Row::Boundary(p));
                    r += 1;
                }
                ConeState::Interior => {}
            }
            let (sign, bound) = match self.normal[p] {
                Bound::Free => continue,
                Bound::Upper => (1.0, stack.fmax[p]),
                Bound::Lower => (-1.0, -stack.fmin[p]),
            };
            let row = self.row_mut(d, r);
            row.fill(0.0);
            for l in 0..3 {
                row[f0 + l] = sign * n[l];
            }
            self.b[r] = bound;
            self.rows.push(Row::Normal(p, sign));
            r += 1;
        }
    }

    fn row_mut(&mut self, d: Dims, r: usize) -> &mut [f64] {
        &mut self.e[r * d.ny..(r + 1) * d.ny]
    }

    /// `X = L⁻¹ E_qᵀ`, `Z = H_F⁻¹ E_Fᵀ` and the Schur complement `S = XᵀX + E_F Z`, factorised.
    /// With `reuse_fixed`, the fixed rows' `X` and their block of `XᵀX` (kept in `s_fixed`) are
    /// those of the tick's first round: only the active rows' are computed again, and `Z` (which
    /// a boundary cone's curvature changes).
    fn factor(&mut self, d: Dims, wf: f64, reuse_fixed: bool) -> bool {
        let (nv, ny, m, nf) = (d.nv, d.ny, self.rows.len(), d.ny - d.nv);
        let n_fixed = d.off + d.n_motion;
        let first = if reuse_fixed { n_fixed } else { 0 };
        for j in first..m {
            let xj = &mut self.x[j * nv..(j + 1) * nv];
            xj.copy_from_slice(&self.e[j * ny..j * ny + nv]);
            forward(&self.chol, nv, xj);
        }
        for j in 0..m {
            let zj = &mut self.hf_e[j * nf..(j + 1) * nf];
            zj.copy_from_slice(&self.e[j * ny + nv..(j + 1) * ny]);
            apply_force_hessian_inverse(wf, &self.cone, &self.curvature, &self.perp, zj);
        }
        if !reuse_fixed {
            for i in 0..n_fixed {
                for j in 0..=i {
                    let xi = &self.x[i * nv..(i + 1) * nv];
                    let xj = &self.x[j * nv..(j + 1) * nv];
                    self.s_fixed[i * n_fixed + j] = dot(xi, xj);
                }
            }
        }
        for i in 0..m {
            for j in 0..=i {
                let ei = &self.e[i * ny + nv..(i + 1) * ny];
                let zj = &self.hf_e[j * nf..(j + 1) * nf];
                let xx = if i < n_fixed {
                    self.s_fixed[i * n_fixed + j]
                } else {
                    dot(&self.x[i * nv..(i + 1) * nv], &self.x[j * nv..(j + 1) * nv])
                };
                self.s[i * m + j] = xx + dot(ei, zj);
            }
        }
        cholesky(&mut self.s[..m * m], m)
    }

    /// Solves `H y + Eᵀλ = −c`, `E y = b` with the factorisations; writes `(y, λ)`, or adds the
    /// solution to them when `accumulate`.
    fn kkt_solve(&mut self, d: Dims, wf: f64, c: &[f64], b: &[f64], accumulate: bool) {
        let (nv, ny, m) = (d.nv, d.ny, self.rows.len());
        // w = H⁻¹ c.
        self.w[..nv].copy_from_slice(&c[..nv]);
        forward(&self.chol, nv, &mut self.w[..nv]);
        backward(&self.chol, nv, &mut self.w[..nv]);
        self.w[nv..ny].copy_from_slice(&c[nv..ny]);
        apply_force_hessian_inverse(
            wf,
            &self.cone,
            &self.curvature,
            &self.perp,
            &mut self.w[nv..ny],
        );
        // S λ = −b − E w.
        let lam = &mut self.dlambda[..m];
        for j in 0..m {
            lam[j] = -b[j] - dot(&self.e[j * ny..(j + 1) * ny], &self.w[..ny]);
        }
        forward(&self.s[..m * m], m, lam);
        backward(&self.s[..m * m], m, lam);
        // y = −w − H⁻¹ Eᵀ λ: q̈ part −w − L⁻ᵀ (X λ), force part −w − E_Fᵀ λ / w_F.
        let t = &mut self.tmp[..nv];
        t.fill(0.0);
        for j in 0..m {
            axpy(lam[j], &self.x[j * nv..(j + 1) * nv], t);
        }
        backward(&self.chol, nv, t);
        let dy = &mut self.dy[..ny];
        for k in 0..nv {
            dy[k] = -self.w[k] - t[k];
        }
        for k in nv..ny {
            dy[k] = -self.w[k];
        }
        let nf = ny - nv;
        for j in 0..m {
            axpy(-lam[j], &self.hf_e[j * nf..(j + 1) * nf], &mut dy[nv..]);
        }
        if accumulate {
            axpy(1.0, dy, &mut self.y[..ny]);
            axpy(1.0, lam, &mut self.lambda[..m]);
        } else {
            self.y[..ny].copy_from_slice(dy);
            self.lambda[..m].copy_from_slice(lam);
        }
    }

    /// KKT residuals into `res_d = H y + c + Eᵀλ` and `res_p = E y − b`; returns their largest
    /// entries relative to max(1, ‖b‖∞) and max(1, ‖c‖∞).
    fn residuals(&mut self, d: Dims, stack: &StackedProblem, c: &[f64], b: &[f64]) -> (f64, f64) {
        let (nv, ny, m) = (d.nv, d.ny, self.rows.len());
        let y = &self.y[..ny];
        for i in 0..nv {
            let mut s = c[i];
            for j in 0..nv {
                s += stack.hessian[(i, j)] * y[j];
            }
            self.res_d[i] = s;
        }
        for k in nv..ny {
            self.res_d[k] = c[k] + stack.force_weight * y[k];
        }
        for p in 0..d.np {
            if let ConeState::Boundary(_) = self.cone[p] {
                let (t, f) = (&self.perp[p], &y[nv + 3 * p..nv + 3 * p + 3]);
                let s = self.curvature[p] * (t[0] * f[0] + t[1] * f[1] + t[2] * f[2]);
                for l in 0..3 {
                    self.res_d[nv + 3 * p + l] += s * t[l];
                }
            }
        }
        let mut rp: f64 = 0.0;
        for j in 0..m {
            let row = &self.e[j * ny..(j + 1) * ny];
            axpy(self.lambda[j], row, &mut self.res_d[..ny]);
            self.res_p[j] = dot(row, y) - b[j];
            rp = rp.max(self.res_p[j].abs());
        }
        let rd = self.res_d[..ny].iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        let scale_b = b.iter().fold(1.0_f64, |a, v| a.max(v.abs()));
        let scale_c = c[..ny].iter().fold(1.0_f64, |a, v| a.max(v.abs()));
        (rp / scale_b, rd / scale_c)
    }

    /// `τ = (M q̈ + h − J_cᵀ F)_a`.
    fn compute_tau(&mut self, d: Dims, data: &Data, stack: &StackedProblem) {
        let nv = d.nv;
        let y = &self.y;
        for i in 0..d.na {
            let k = d.off + i;
            let mut t = data.nle[k];
            for j in 0..nv {
                t += data.mass_matrix[(k, j)] * y[j];
            }
            for (p, jp) in stack.point_jacobians.iter().enumerate() {
                let f = &y[nv + 3 * p..nv + 3 * p + 3];
                t -= jp[(0, k)] * f[0] + jp[(1, k)] * f[1] + jp[(2, k)] * f[2];
            }
            self.tau[i] = t;
        }
    }

    /// Checks every KKT condition of the full problem at the current solution; returns true when
    /// all hold, else corrects the guess (adds violated constraints, drops wrong-sign multipliers,
    /// re-aims boundary cones) and returns false.
    fn update_guess(
        &mut self,
        d: Dims,
        stack: &StackedProblem,
        torque_limit: &[f64],
        joint_limits: bool,
    ) -> bool {
        let m = self.rows.len();
        let lmax = self.lambda[..m].iter().fold(1.0_f64, |a, v| a.max(v.abs()));
        let dual_ok = |l: f64| l >= -DUAL_TOL * lmax;
        let mut ok = true;
        // Active rows: multiplier signs (and, for cones, the dual-cone condition).
        let mut j = 0;
        while j < m {
            match self.rows[j] {
                Row::Base | Row::Motion => {}
                Row::Torque(i, _) => {
                    if !dual_ok(self.lambda[j]) {
                        self.torque[i] = Bound::Free;
                        ok = false;
                    }
                }
                Row::Qdd(i, _) => {
                    if !dual_ok(self.lambda[j]) {
                        self.qdd[i] = Bound::Free;
                        ok = false;
                    }
                }
                Row::Normal(p, _) => {
                    if !dual_ok(self.lambda[j]) {
                        self.normal[p] = Bound::Free;
                        ok = false;
                    }
                }
                Row::Apex(p) => {
                    // z = −λ (normal, t₁, t₂) must lie in the dual cone z_n ≥ μ ‖z_t‖.
                    let (zn, z1, z2) = (-self.lambda[j], -self.lambda[j + 1], -self.lambda[j + 2]);
                    let zt = z1.hypot(z2);
                    if zn < stack.mu[p] * zt - DUAL_TOL * lmax {
                        // The force leaves the apex along −z projected on the cone: inside it
                        // when −z is, else on its boundary in the direction −z_t.
                        self.cone[p] = if -zn * stack.mu[p] >= zt || zt == 0.0 {
                            ConeState::Interior
                        } else {
                            ConeState::Boundary([-z1 / zt, -z2 / zt])
                        };
                        self.curvature[p] = ENTRY_CURVATURE;
                        ok = false;
                    }
                    j += 2;
                }
                Row::Boundary(p) => {
                    if !dual_ok(self.lambda[j]) {
                        self.cone[p] = ConeState::Interior;
                        self.curvature[p] = 0.0;
                        ok = false;
                    } else {
                        // ν, for the Newton curvature ν/‖f_t‖ of the next round.
                        self.curvature[p] = self.lambda[j].max(0.0);
                    }
                }
            }
            j += 1;
        }
        // Primal feasibility of every inequality; inactive ones that are violated become active.
        let tol = |bound: f64| PRIMAL_TOL * bound.abs().max(1.0);
        for i in 0..d.na {
            let (t, lim) = (self.tau[i], torque_limit[i]);
            if t > lim + tol(lim) {
                ok &= self.torque[i] != Bound::Free;
                self.torque[i] = Bound::Upper;
            } else if t < -lim - tol(lim) {
                ok &= self.torque[i] != Bound::Free;
                self.torque[i] = Bound::Lower;
            }
            if joint_limits {
                let (a, lo, hi) = (self.y[d.off + i], stack.qdd_lo[i], stack.qdd_hi[i]);
                if a > hi + tol(hi) {
                    ok &= self.qdd[i] != Bound::Free;
                    self.qdd[i] = Bound::Upper;
                } else if a < lo - tol(lo) {
                    ok &= self.qdd[i] != Bound::Free;
                    self.qdd[i] = Bound::Lower;
                }
            }
        }
        for p in 0..d.np {
            let f = &self.y[d.nv + 3 * p..d.nv + 3 * p + 3];
            let [n, t1, t2] = &stack.point_frames[p];
            let dot3 = |v: &nalgebra::Vector3<f64>| v.x * f[0] + v.y * f[1] + v.z * f[2];
            let (fn_, ft) = (dot3(n), [dot3(t1), dot3(t2)]);
            let ftn = ft[0].hypot(ft[1]);
            let (fmin, fmax, mu) = (stack.fmin[p], stack.fmax[p], stack.mu[p]);
            let apex_allowed = fmin <= 0.0;
            match self.cone[p] {
                ConeState::Apex => continue,
                ConeState::Boundary(u) => {
                    // ν/‖f_t‖ taken at the radius the constraint gives, μ f_n: the same at the
                    // solution, and the right curvature while f_t is still far off the cone.
                    let radius = if mu * fn_ > 0.0 { mu * fn_ } else { ftn };
                    if radius > 0.0 {
                        self.curvature[p] /= radius;
                    }
                    // Through the apex (negative normal force, or a tangential force that turned
                    // by more than a right angle): try the apex.
                    let reversed = ft[0] * u[0] + ft[1] * u[1] < 0.0;
                    if (fn_ < 0.0 || reversed) && apex_allowed {
                        self.cone[p] = ConeState::Apex;
                        self.normal[p] = Bound::Free;
                        ok = false;
                        continue;
                    }
                    if ftn > 0.0 {
                        let mut un = [ft[0] / ftn, ft[1] / ftn];
                        if (un[0] - u[0]).hypot(un[1] - u[1]) > 1e-9 {
                            // A turn of more than 45° is damped to the bisector (a Newton step
                            // from far away overshoots around the apex).
                            if un[0] * u[0] + un[1] * u[1] < std::f64::consts::FRAC_1_SQRT_2 {
                                let b = [un[0] + u[0], un[1] + u[1]];
                                let nb = b[0].hypot(b[1]);
                                un = [b[0] / nb, b[1] / nb];
                            }
                            self.cone[p] = ConeState::Boundary(un);
                            ok = false;
                        }
                    }
                }
                ConeState::Interior => {
                    if ftn - mu * fn_ > tol(fn_) {
                        ok = false;
                        if fn_ <= 0.0 && apex_allowed {
                            self.cone[p] = ConeState::Apex;
                            self.normal[p] = Bound::Free;
                            continue;
                        } else if ftn > 0.0 {
                            self.cone[p] = ConeState::Boundary([ft[0] / ftn, ft[1] / ftn]);
                            self.curvature[p] = ENTRY_CURVATURE;
                        }
                    }
                }
            }
            if fn_ > fmax + tol(fmax) {
                ok &= self.normal[p] != Bound::Free;
                self.normal[p] = Bound::Upper;
            } else if fmin > 0.0 && fn_ < fmin - tol(fmin) {
                ok &= self.normal[p] != Bound::Free;
                self.normal[p] = Bound::Lower;
            }
        }
        ok
    }
}

/// Row `sign · [M_k | −J_{p,k}ᵀ …]` of the dynamics (row k of `M q̈ − J_cᵀF`).
fn dynamics_row(
    row: &mut [f64],
    d: Dims,
    data: &Data,
    stack: &StackedProblem,
    k: usize,
    sign: f64,
) {
    for col in 0..d.nv {
        row[col] = sign * data.mass_matrix[(k, col)];
    }
    for (p, jp) in stack.point_jacobians.iter().enumerate() {
        for l in 0..3 {
            row[d.nv + 3 * p + l] = -sign * jp[(l, k)];
        }
    }
}

/// Applies the inverse of the force block of the Hessian in place: per point
/// `H_p = w_F I + κ_p t⊥t⊥ᵀ` on a boundary cone (κ_p = ν_p/‖f_t‖), `w_F I` otherwise; by
/// Sherman–Morrison `H_p⁻¹ = (I − κ/(w_F + κ) t⊥t⊥ᵀ) / w_F`.
fn apply_force_hessian_inverse(
    wf: f64,
    cone: &[ConeState],
    curvature: &[f64],
    perp: &[[f64; 3]],
    v: &mut [f64],
) {
    for (p, f) in v.chunks_exact_mut(3).enumerate() {
        if let ConeState::Boundary(_) = cone[p] {
            let k = curvature[p];
            if k > 0.0 {
                let t = &perp[p];
                let s = k / (wf + k) * (t[0] * f[0] + t[1] * f[1] + t[2] * f[2]);
                for l in 0..3 {
                    f[l] -= s * t[l];
                }
            }
        }
        for x in f.iter_mut() {
            *x /= wf;
        }
    }
}

fn side(upper: bool, lower: bool) -> Bound {
    if upper {
        Bound::Upper
    } else if lower {
        Bound::Lower
    } else {
        Bound::Free
    }
}

fn grow<T: Clone>(v: &mut Vec<T>, n: usize, value: T) {
    if v.len() < n {
        v.resize(n, value);
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += alpha * xi;
    }
}

/// In-place Cholesky `A = L Lᵀ` of a row-major n × n matrix (lower triangle read and written).
/// Fails on a pivot below `1e-13` of its diagonal entry (numerically singular).
fn cholesky(a: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let diag = a[j * n + j];
        let d = diag - dot(&a[j * n..j * n + j], &a[j * n..j * n + j]);
        if !(d > 1e-13 * diag.abs() && d.is_finite()) {
            return false;
        }
        let ljj = d.sqrt();
        a[j * n + j] = ljj;
        for i in j + 1..n {
            let s = a[i * n + j] - dot(&a[i * n..i * n + j], &a[j * n..j * n + j]);
            a[i * n + j] = s / ljj;
        }
    }
    true
}

/// Solves `L x = b` in place (L row-major lower).
fn forward(l: &[f64], n: usize, b: &mut [f64]) {
    for i in 0..n {
        let s = dot(&l[i * n..i * n + i], &b[..i]);
        b[i] = (b[i] - s) / l[i * n + i];
    }
}

/// Solves `Lᵀ x = b` in place (L row-major lower).
fn backward(l: &[f64], n: usize, b: &mut [f64]) {
    for i in (0..n).rev() {
        b[i] /= l[i * n + i];
        let bi = b[i];
        axpy(-bi, &l[i * n..i * n + i], &mut b[..i]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_solves_a_spd_system() {
        let n = 5;
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                a[i * n + j] = 1.0 / (1.0 + i as f64 + j as f64) + if i == j { 1.0 } else { 0.0 };
            }
        }
        let full = a.clone();
        assert!(cholesky(&mut a, n));
        let mut x: Vec<f64> = (0..n).map(|i| i as f64 - 2.0).collect();
        let b = x.clone();
        forward(&a, n, &mut x);
        backward(&a, n, &mut x);
        for i in 0..n {
            let r: f64 = (0..n).map(|j| full[i * n + j] * x[j]).sum();
            assert!((r - b[i]).abs() < 1e-12);
        }
        let mut singular = vec![1.0, 1.0, 1.0, 1.0];
        assert!(!cholesky(&mut singular, 2));
    }
}
