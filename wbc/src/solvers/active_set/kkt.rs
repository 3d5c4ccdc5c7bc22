//! The KKT system of one guess by the Schur complement of the block-diagonal Hessian:
//! `S = E H⁻¹ Eᵀ`, `S λ = −b − E H⁻¹ c`, `y = −H⁻¹(c + Eᵀλ)`; residuals; τ from the solution.

// The kernels index rows and columns as the formulas do.
#![allow(clippy::needless_range_loop)]

use super::cones::{
    apex_multipliers_for, apply_force_hessian_inverse, apply_force_hessian_inverse_sqrt,
    hessian_sqrt_factors,
};
use super::{ActiveSet, ConeState, Row, DEPENDENT_PIVOT};
use crate::formulation::{DecisionLayout, StackedProblem};
use crate::solvers::linalg::{
    axpy, backward, cholesky_semidefinite, dot, forward, forward_many, gram_row, lanes, span,
    span_dot,
};

impl ActiveSet {
    /// `X = L⁻¹ E_qᵀ`, `G = H_F^{-1/2} E_Fᵀ` and the Schur complement `S = XᵀX + GᵀG`
    /// (`= E H⁻¹ Eᵀ`), factorised: both parts Gram matrices (`linalg::gram_row`).
    /// With `reuse_fixed`, the fixed rows' `X` and their block of `XᵀX` (kept in `s_fixed`) are
    /// those of the tick's first round: only the active rows' are computed again, and every
    /// row's `G` (which a boundary cone's curvature changes).
    pub(super) fn factor(&mut self, d: DecisionLayout, wf: f64, reuse_fixed: bool) -> bool {
        let (nv, ny, m, nf) = (d.nv, d.ny(), self.rows.len(), d.ny() - d.nv);
        let n_fixed = self.n_fixed;
        let first = if reuse_fixed { n_fixed } else { 0 };
        // The active rows on q̈ (torque and acceleration bounds) come first; the point rows after
        // them are on the forces alone, and their X is zero.
        let q_end = n_fixed
            + self.rows[n_fixed..]
                .iter()
                .take_while(|r| matches!(r, Row::Torque(..) | Row::Qdd(..)))
                .count();
        for j in first..q_end {
            self.x[j * nv..(j + 1) * nv].copy_from_slice(&self.e[j * ny..j * ny + nv]);
        }
        forward_many(
            &self.chol,
            nv,
            &self.chol_first,
            &mut self.x[first * nv..q_end * nv],
            q_end - first,
        );
        self.row_spans(d, wf, first, q_end);
        if !reuse_fixed {
            for i in 0..n_fixed {
                let out = &mut self.s_fixed[i * n_fixed..i * n_fixed + i + 1];
                gram_row(&self.x, nv, &self.x_span, i, 0..i + 1, out);
            }
        }
        for i in 0..m {
            let row = &mut self.s[i * m..i * m + i + 1];
            if i < n_fixed {
                row.copy_from_slice(&self.s_fixed[i * n_fixed..i * n_fixed + i + 1]);
            } else {
                gram_row(&self.x, nv, &self.x_span, i, 0..i + 1, row);
            }
            let (lo, hi) = self.g_span[i];
            if lo < hi {
                let gg = &mut self.tmp[..i + 1];
                gram_row(&self.g, nf, &self.g_span, i, 0..i + 1, gg);
                for (sj, g) in row.iter_mut().zip(gg.iter()) {
                    *sj += g;
                }
            }
        }
        // A row that depends on the rows before it constrains nothing new: a zero row (the free
        // rotation of a rolling contact, `tasks::support`), or, in a strict hierarchy, an
        // earlier level's row or an active bound once the earlier levels and the contacts pin
        // q̈ (the biped's two fixed feet and its CoM and angular-momentum level leave no
        // freedom in q̈ for the torso level). Its pivot is made 1 and its multiplier is the part
        // of its right-hand side the other rows do not explain — zero when it is consistent;
        // when it is not, the primal residual shows it and an active inequality so marked is
        // released (`release_inconsistent`).
        cholesky_semidefinite(
            &mut self.s[..m * m],
            m,
            DEPENDENT_PIVOT,
            &mut self.dependent,
            &mut self.pivot_ratio,
            &mut self.s_first,
        )
        .is_some()
    }

    /// Each row's nonzero spans (`linalg::span`), and `G = H_F^{-1/2} E_Fᵀ`: the span of X_j from
    /// row `first` on (empty for the force-only rows from `q_end` on, whose X is not computed),
    /// and, for the rows new to this level's solve (all on its first round, the active ones
    /// after), the span of E_j (for the solves and residuals until the rows change), of its force
    /// part and of G_j (the point blocks of that, H_F being block diagonal). G_j is computed on
    /// its points alone, for every row (a boundary cone's curvature changes it). A motion row has
    /// no force part, a cone row no q̈ part: [`Self::factor`] skips their products.
    fn row_spans(&mut self, d: DecisionLayout, wf: f64, first: usize, q_end: usize) {
        let (nv, ny, m, nf) = (d.nv, d.ny(), self.rows.len(), d.ny() - d.nv);
        for j in first..m {
            self.x_span[j] = if j < q_end {
                span(&self.x[j * nv..(j + 1) * nv])
            } else {
                (0, 0)
            };
            self.e_span[j] = span(&self.e[j * ny..(j + 1) * ny]);
            let (lo, hi) = span(&self.e[j * ny + nv..(j + 1) * ny]);
            self.f_span[j] = (lo, hi);
            self.g_span[j] = if lo < hi {
                lanes(lo / 3 * 3, hi.div_ceil(3) * 3, nf)
            } else {
                (0, 0)
            };
        }
        hessian_sqrt_factors(
            wf,
            &self.guess.cone[..d.np],
            &self.guess.curvature[..d.np],
            &mut self.sqrt_alpha[..d.np],
        );
        for j in 0..m {
            let (zlo, zhi) = self.g_span[j];
            if zlo >= zhi {
                continue;
            }
            // The points the row touches, and the lanes' ends beyond them (zeros).
            let (p0, p1) = (self.f_span[j].0 / 3, self.f_span[j].1.div_ceil(3));
            let gj = &mut self.g[j * nf..(j + 1) * nf];
            gj.fill(0.0);
            let ej = &self.e[j * ny + nv..(j + 1) * ny];
            gj[3 * p0..3 * p1].copy_from_slice(&ej[3 * p0..3 * p1]);
            apply_force_hessian_inverse_sqrt(
                wf,
                &self.guess.cone[p0..p1],
                &self.sqrt_alpha[p0..p1],
                &self.perp[p0..p1],
                &mut gj[3 * p0..3 * p1],
            );
        }
    }

    /// Solves `H y + Eᵀλ = −c`, `E y = b` with the factorisations; writes `(y, λ)`, or adds the
    /// solution to them when `accumulate`.
    pub(super) fn kkt_solve(
        &mut self,
        d: DecisionLayout,
        wf: f64,
        c: &[f64],
        b: &[f64],
        accumulate: bool,
    ) {
        let (nv, ny, m) = (d.nv, d.ny(), self.rows.len());
        // w = H⁻¹ c.
        self.w[..nv].copy_from_slice(&c[..nv]);
        forward(&self.chol, nv, &self.chol_first, &mut self.w[..nv]);
        backward(&self.chol, nv, &self.chol_first, &mut self.w[..nv]);
        self.w[nv..ny].copy_from_slice(&c[nv..ny]);
        apply_force_hessian_inverse(
            wf,
            &self.guess.cone,
            &self.guess.curvature,
            &self.perp,
            &mut self.w[nv..ny],
        );
        // A point at its apex has its force pinned, f_p = f_min n: −w_p = f_p enters the
        // right-hand side below and is the solution's force (a correction's is zero).
        if !accumulate {
            for p in 0..d.np {
                if self.guess.cone[p] == ConeState::Apex {
                    let f = self.apex_force[p];
                    self.w[nv + 3 * p..nv + 3 * p + 3].copy_from_slice(&[-f[0], -f[1], -f[2]]);
                }
            }
        }
        // S λ = −b − E w.
        let lam = &mut self.dlambda[..m];
        for j in 0..m {
            let ej = &self.e[j * ny..(j + 1) * ny];
            lam[j] = -b[j] - span_dot(ej, self.e_span[j], &self.w[..ny], (0, ny));
        }
        forward(&self.s[..m * m], m, &self.s_first, lam);
        backward(&self.s[..m * m], m, &self.s_first, lam);
        // y = −w − H⁻¹ Eᵀ λ: q̈ part −w − L⁻ᵀ (X λ), force part −w − H_F⁻¹ (E_Fᵀ λ) (below).
        let t = &mut self.tmp[..nv];
        t.fill(0.0);
        for j in 0..m {
            let (lo, hi) = self.x_span[j];
            axpy(lam[j], &self.x[j * nv + lo..j * nv + hi], &mut t[lo..hi]);
        }
        backward(&self.chol, nv, &self.chol_first, t);
        let dy = &mut self.dy[..ny];
        for k in 0..nv {
            dy[k] = -self.w[k] - t[k];
        }
        for k in nv..ny {
            dy[k] = -self.w[k];
        }
        // Force part: −w − H_F⁻¹ (E_Fᵀ λ).
        let tf = &mut self.tmp[nv..ny];
        tf.fill(0.0);
        for j in 0..m {
            let (lo, hi) = self.f_span[j];
            axpy(
                lam[j],
                &self.e[j * ny + nv + lo..j * ny + nv + hi],
                &mut tf[lo..hi],
            );
        }
        apply_force_hessian_inverse(wf, &self.guess.cone, &self.guess.curvature, &self.perp, tf);
        for (dk, tk) in dy[nv..ny].iter_mut().zip(tf.iter()) {
            *dk -= tk;
        }
        if accumulate {
            axpy(1.0, dy, &mut self.y[..ny]);
            axpy(1.0, lam, &mut self.lambda[..m]);
        } else {
            self.y[..ny].copy_from_slice(dy);
            self.lambda[..m].copy_from_slice(lam);
        }
    }

    /// One step of iterative refinement: the KKT system solved again with the residuals
    /// `(res_d, −res_p)` of the last [`ActiveSet::residuals`] as its right-hand side, the
    /// correction added to `(y, λ)`.
    pub(super) fn refinement_step(&mut self, d: DecisionLayout, wf: f64) {
        let m = self.rows.len();
        let (rd, mut rp) = (
            std::mem::take(&mut self.res_d),
            std::mem::take(&mut self.res_p),
        );
        rp[..m].iter_mut().for_each(|r| *r = -*r);
        self.kkt_solve(d, wf, &rd, &rp[..m], true);
        self.res_d = rd;
        self.res_p = rp;
    }

    /// [`ActiveSet::residuals`] against the guess's own cost `c` and right-hand side `b`.
    pub(super) fn own_residuals(
        &mut self,
        d: DecisionLayout,
        stack: &StackedProblem,
    ) -> (f64, f64) {
        let m = self.rows.len();
        let (c, b) = (std::mem::take(&mut self.c), std::mem::take(&mut self.b));
        let r = self.residuals(d, stack, &c, &b[..m]);
        (self.c, self.b) = (c, b);
        r
    }

    /// KKT residuals into `res_d = H y + c + Eᵀλ` and `res_p = E y − b`; returns their largest
    /// entries relative to max(1, ‖b‖∞) and max(1, ‖c‖∞) — for the relaxed problem also
    /// relative to its penalty term's largest entry (below).
    pub(super) fn residuals(
        &mut self,
        d: DecisionLayout,
        stack: &StackedProblem,
        c: &[f64],
        b: &[f64],
    ) -> (f64, f64) {
        let (nv, ny, m) = (d.nv, d.ny(), self.rows.len());
        let y = &self.y[..ny];
        for i in 0..nv {
            // Row i of H is its column i (H is symmetric), contiguous.
            self.res_d[i] = c[i] + dot(stack.hessian.column(i).as_slice(), &y[..nv]);
        }
        for k in nv..ny {
            self.res_d[k] = c[k] + stack.force_weight * y[k];
        }
        for p in 0..d.np {
            if let ConeState::Boundary(_) = self.guess.cone[p] {
                let (t, f) = (&self.perp[p], &y[nv + 3 * p..nv + 3 * p + 3]);
                let s = self.guess.curvature[p] * (t[0] * f[0] + t[1] * f[1] + t[2] * f[2]);
                for l in 0..3 {
                    self.res_d[nv + 3 * p + l] += s * t[l];
                }
            }
        }
        let mut rp: f64 = 0.0;
        for j in 0..m {
            let row = &self.e[j * ny..(j + 1) * ny];
            let (lo, hi) = self.e_span[j];
            axpy(self.lambda[j], &row[lo..hi], &mut self.res_d[lo..hi]);
            self.res_p[j] = span_dot(row, (lo, hi), y, (0, ny)) - b[j];
            rp = rp.max(self.res_p[j].abs());
        }
        self.apex_multipliers(d, stack);
        // The relaxed problem's penalty w_c J_cᵀJ_c q̈ is the cost term that stands for the hard
        // problem's contact-motion rows, 1e4 × the contact acceleration: its rounding is judged
        // against its own size (clarabel scales its dual residual by max(‖q‖, ‖Px‖, ‖Aᵀz‖)
        // likewise). Measured: without it the starved stance's stationarity stalled at 1.3e-9.
        let penalty = if d.relaxed {
            self.add_penalty_curvature(d, stack)
        } else {
            0.0
        };
        let rd = self.res_d[..ny].iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        let scale_b = b.iter().fold(1.0_f64, |a, v| a.max(v.abs()));
        let scale_c = c[..ny].iter().fold(penalty.max(1.0), |a, v| a.max(v.abs()));
        (rp / scale_b, rd / scale_c)
    }

    /// The multipliers of the points at their apex, from their stationarity: a pinned point's
    /// rows would be its frame `Q_p = [n; t₁; t₂]` (orthonormal), so `Q_pᵀλ_p = −r_p` with `r_p`
    /// the point's part of `H y + c + Eᵀλ` over the other rows, `λ_p = −Q_p r_p`, and the
    /// point's stationarity residual is zero (written so).
    fn apex_multipliers(&mut self, d: DecisionLayout, stack: &StackedProblem) {
        for p in 0..d.np {
            if self.guess.cone[p] != ConeState::Apex {
                continue;
            }
            let k = d.nv + 3 * p;
            let r = &mut self.res_d[k..k + 3];
            self.apex_lambda[p] = apex_multipliers_for(&stack.point_frames[p], r);
            r.fill(0.0);
        }
    }

    /// `τ = (M q̈ + h − J_cᵀ F)_a`: each joint's `h_k + M_k q̈`, then each point's
    /// `J_p,kᵀ f_p` subtracted in the points' order (its Jacobian's column k, three contiguous
    /// entries).
    pub(super) fn compute_tau(&mut self, d: DecisionLayout, stack: &StackedProblem) {
        let (nv, na, offset) = (d.nv, d.na, d.actuated_offset);
        let y = &self.y;
        let tau = &mut self.tau[..na];
        for (i, t) in tau.iter_mut().enumerate() {
            let k = offset + i;
            // Row k of M is its column k (M is symmetric), contiguous.
            *t = stack.nle[k] + dot(stack.mass_matrix.column(k).as_slice(), &y[..nv]);
        }
        for (p, jp) in stack.point_jacobians.iter().enumerate() {
            let f = &y[nv + 3 * p..nv + 3 * p + 3];
            let (columns, _) = jp.as_slice()[3 * offset..3 * nv].as_chunks::<3>();
            for (t, j) in tau.iter_mut().zip(columns) {
                *t -= j[0] * f[0] + j[1] * f[1] + j[2] * f[2];
            }
        }
    }
}
