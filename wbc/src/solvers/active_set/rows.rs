//! The rows of the KKT system: the fixed ones (unactuated dynamics, contact motion, the earlier
//! levels' task values) and those of the guessed active inequalities (τ eliminated through the
//! actuated dynamics rows).

// The rows are written entry by entry as the formulas index them.
#![allow(clippy::needless_range_loop)]

use super::{ActiveSet, Bound, ConeState, Row};
use crate::formulation::{DecisionLayout, StackedProblem};
use crate::solvers::linalg::{axpy, backward, cholesky, dot, forward};

impl ActiveSet {
    /// Writes the rows every guess shares, the unactuated dynamics, the contact motion and each
    /// earlier level's `W^{1/2} A q̈ = z*`, into `e` (row-major, ny per row).
    /// The first `adopted` rows, when they are the ones taken from the level before
    /// ([`ActiveSet::adopt_fixed_rows`]), are kept: only that level's own rows are written
    /// after them.
    pub(super) fn build_fixed_rows(
        &mut self,
        d: DecisionLayout,
        stack: &StackedProblem,
        adopted: usize,
    ) {
        let levels = stack.earlier_levels();
        if let Some((last, before)) = levels.split_last() {
            let held: usize = before.iter().map(|l| l.a.nrows()).sum();
            if !d.relaxed && adopted == d.actuated_offset + d.n_motion + held {
                self.rows.truncate(adopted);
                let mut r = adopted;
                for k in 0..last.a.nrows() {
                    let (a, b) = (last.a.row(k), last.value[k]);
                    self.push_qdd_row(d, &mut r, |col| a[col], b, Row::Level);
                }
                self.n_fixed = r;
                self.reduce_level_rows(d, adopted);
                return;
            }
        }
        self.rows.clear();
        let mut r = 0;
        // Unactuated dynamics rows: (M q̈ − J_cᵀ F)_k = −h_k.
        for k in 0..d.actuated_offset {
            let row = self.row_mut(d, r);
            dynamics_row(row, d, stack, k, 1.0);
            self.b[r] = -stack.nle[k];
            self.rows.push(Row::Base);
            r += 1;
        }
        // The relaxed problem's contact motion is a cost term (`relaxed`), not a row.
        for k in 0..if d.relaxed { 0 } else { d.n_motion } {
            let (a, b) = (stack.motion_jacobian.row(k), stack.motion_rhs[k]);
            self.push_qdd_row(d, &mut r, |col| a[col], b, Row::Motion);
        }
        let first_level = r;
        for level in stack.earlier_levels() {
            for k in 0..level.a.nrows() {
                let (a, b) = (level.a.row(k), level.value[k]);
                self.push_qdd_row(d, &mut r, |col| a[col], b, Row::Level);
            }
        }
        self.n_fixed = r;
        self.reduce_level_rows(d, first_level);
    }

    /// Takes from each earlier level's row its part along the unactuated dynamics rows:
    /// `e ← e − Σ_k c_k e_k`, `b ← b − Σ_k c_k b_k`, with `c` the least-squares fit of the
    /// row's q̈ part by theirs (`(M_b M_bᵀ) c = M_b a`, M_b the unactuated rows of M). With the
    /// dynamics rows held this is the same constraint. A CoM or centroidal-momentum row is
    /// such a combination (`A_G = X M_b`: measured, its q̈ part falls from 1 to 1e-16), so it
    /// becomes the total contact wrench it pins, a row on the forces alone, instead of a q̈ row
    /// that equals that wrench only through cancellations in `H⁻¹`, whose q̈ block spans the
    /// 1e-6 regularisation's 1e6.
    fn reduce_level_rows(&mut self, d: DecisionLayout, first_level: usize) {
        let (nb, nv, ny) = (d.actuated_offset, d.nv, d.ny());
        if nb == 0 || first_level == self.n_fixed {
            return;
        }
        let g = &mut self.base_gram[..nb * nb];
        for i in 0..nb {
            for j in 0..=i {
                g[i * nb + j] = dot(&self.e[i * ny..i * ny + nv], &self.e[j * ny..j * ny + nv]);
            }
        }
        if !cholesky(g, nb, &mut self.base_first) {
            return;
        }
        for r in first_level..self.n_fixed {
            let c = &mut self.base_coef[..nb];
            for (k, ck) in c.iter_mut().enumerate() {
                *ck = dot(&self.e[k * ny..k * ny + nv], &self.e[r * ny..r * ny + nv]);
            }
            forward(&self.base_gram[..nb * nb], nb, &self.base_first, c);
            backward(&self.base_gram[..nb * nb], nb, &self.base_first, c);
            let (base, level) = self.e.split_at_mut(r * ny);
            let row = &mut level[..ny];
            for k in 0..nb {
                let ck = self.base_coef[k];
                axpy(-ck, &base[k * ny..(k + 1) * ny], row);
                self.b[r] -= ck * self.b[k];
            }
        }
    }

    /// Writes row `r` over q̈ alone, `aᵀq̈ = b` (`a(col)` its entries, zero on the forces), and
    /// advances `r`.
    fn push_qdd_row(
        &mut self,
        d: DecisionLayout,
        r: &mut usize,
        a: impl Fn(usize) -> f64,
        b: f64,
        kind: Row,
    ) {
        let row = self.row_mut(d, *r);
        row.fill(0.0);
        for col in 0..d.nv {
            row[col] = a(col);
        }
        self.b[*r] = b;
        self.rows.push(kind);
        *r += 1;
    }

    /// Appends the rows of the current guess's active inequalities after the fixed ones (a point
    /// at its apex has none: its force is pinned instead).
    pub(super) fn build_active_rows(&mut self, d: DecisionLayout, stack: &StackedProblem) {
        let n_fixed = self.n_fixed;
        self.rows.truncate(n_fixed);
        let mut r = n_fixed;
        for i in 0..d.na {
            let sign = match self.guess.torque[i] {
                Bound::Free => continue,
                Bound::Upper => 1.0,
                Bound::Lower => -1.0,
            };
            let row = self.row_mut(d, r);
            dynamics_row(row, d, stack, d.actuated_offset + i, sign);
            self.b[r] = stack.tau_max[i] - sign * stack.nle[d.actuated_offset + i];
            self.rows.push(Row::Torque(i, sign));
            r += 1;
        }
        // The relaxed problem's acceleration bounds are soft: cost terms (`relaxed`), not rows.
        for i in 0..if d.relaxed { 0 } else { d.na } {
            let (sign, bound) = match self.guess.qdd[i] {
                Bound::Free => continue,
                Bound::Upper => (1.0, stack.qdd_hi[i]),
                Bound::Lower => (-1.0, -stack.qdd_lo[i]),
            };
            let row = self.row_mut(d, r);
            row.fill(0.0);
            row[d.actuated_offset + i] = sign;
            self.b[r] = bound;
            self.rows.push(Row::Qdd(i, sign));
            r += 1;
        }
        for p in 0..d.np {
            let [n, t1, t2] = stack.point_frames[p];
            let f0 = d.nv + 3 * p;
            match self.guess.cone[p] {
                // The apex, f = f_min n, is no row: the point's force is pinned there in the
                // KKT solve (`kkt_solve`), and its multipliers follow from its stationarity.
                ConeState::Apex => {
                    let f = n * stack.fmin[p];
                    self.apex_force[p] = [f.x, f.y, f.z];
                    continue;
                }
                ConeState::Boundary(u) => {
                    let a = t1 * u[0] + t2 * u[1] - n * stack.mu[p];
                    let perp = t2 * u[0] - t1 * u[1];
                    self.perp[p] = [perp.x, perp.y, perp.z];
                    let row = self.row_mut(d, r);
                    row.fill(0.0);
                    row[f0..f0 + 3].copy_from_slice(a.as_slice());
                    // ‖f_t‖ = μ (n·f − f_min) along u.
                    self.b[r] = -stack.mu[p] * stack.fmin[p];
                    self.rows.push(Row::Boundary(p));
                    r += 1;
                }
                ConeState::Interior => {}
            }
            let (sign, bound) = match self.guess.normal[p] {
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

    fn row_mut(&mut self, d: DecisionLayout, r: usize) -> &mut [f64] {
        &mut self.e[r * d.ny()..(r + 1) * d.ny()]
    }
}

/// Row `sign · [M_k | −J_{p,k}ᵀ …]` of the dynamics (row k of `M q̈ − J_cᵀF`).
fn dynamics_row(row: &mut [f64], d: DecisionLayout, stack: &StackedProblem, k: usize, sign: f64) {
    for col in 0..d.nv {
        row[col] = sign * stack.mass_matrix[(k, col)];
    }
    for (p, jp) in stack.point_jacobians.iter().enumerate() {
        for l in 0..3 {
            row[d.nv + 3 * p + l] = -sign * jp[(l, k)];
        }
    }
}
