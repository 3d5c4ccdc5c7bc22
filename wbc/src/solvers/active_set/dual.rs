//! Multipliers of a degenerate guess. When the active rows `E` are linearly dependent on the
//! free variables, the KKT system fixes `y` but not `λ`: every `λ + Σ t_k n_k` with `Eᵀn_k = 0`
//! there satisfies stationarity `H y + c + Eᵀλ = 0` as well, the multipliers of the points
//! pinned at their apex moving with it (`λ_p = −Q_p r_p`, `kkt::apex_multipliers`, by
//! `−Q_p Σ_i t n_i E_i,pᵀ`), and the guess is optimal when *one* of them has the right signs
//! (an inequality's `λ ≥ 0`, an apex's `−λ_p` in the dual cone). The factorisation picks one
//! member of the family, and checking that one alone rejects optimal guesses. On a strict
//! hierarchy's later levels the earlier levels pin the centroidal momentum rate, and with it
//! the total contact wrench (through the unactuated dynamics); with the other points at their
//! apex, the two loaded corners of one sole then leave the moment about the line through
//! those two unproduced, the earlier levels' wrench rows are dependent on those corners'
//! forces, and the dual check released an apex that the optimum keeps, then cycled (1.1 % of
//! Talos's three-level closed-loop ticks, each then paying clarabel's 1.7 ms per level).
//!
//! So before the dual check, for each row the factorisation of `S` found dependent or nearly so
//! (a pivot below [`WEAK_PIVOT`] of its diagonal: with `H⁻¹` spanning 1e5–1e6, rounding leaves
//! exactly dependent rows pivots of 1e-7–1e-6 rather than zero), the combination of every other
//! row that comes nearest to it in the rows' own metric is computed
//! (`dependency_on_rows`) and kept only when `Eᵀn` vanishes to rounding on the free variables
//! ([`NULL_TOL`]) and it moves a signed multiplier. Along each in turn, the smallest shift `t`
//! that makes every sign hold is taken from the interval where they do (`sign_interval`, in
//! closed form), else the one that maximises the smallest dual slack (concave in `t`: golden
//! section). The moved multipliers are kept only when the signs then hold and stationarity,
//! recomputed on the rows, still does to [`KKT_TOL`] (if need be after one step of iterative
//! refinement, which takes out the shift's rounding); the full KKT check that follows decides on
//! them, as on any.

// The kernels index rows as the formulas do.
#![allow(clippy::needless_range_loop)]

use super::cones::apex_multipliers_for;
use super::{ActiveSet, ConeState, DEPENDENT_PIVOT, DUAL_TOL, KKT_TOL};
use crate::formulation::{DecisionLayout, StackedProblem};
use crate::solvers::linalg::{backward, cholesky_semidefinite, dot, forward};

/// A Schur-complement pivot below this share of its diagonal entry makes its row a candidate
/// dependency (its null direction is then checked on the rows themselves, [`NULL_TOL`]).
pub const WEAK_PIVOT: f64 = 1e-4;
/// `n` is a null direction of `Eᵀ` when `‖Eᵀn‖∞ ≤ NULL_TOL Σ_j |n_j| ‖E_j‖∞` (rounding).
/// Measured over the candidates of the biped's and Talos's three- and four-level closed loops
/// and Talos's stress set (`wbc bench-tick --levels 3|4`, 1,500 ticks each): the rows the factor
/// found dependent leave 1e-15–1e-6 (Talos's up to 1e-9; of the biped's four levels' 255, 65 in
/// 1e-9–1e-8 and 9 above), the weak rows that are not, 1e-13–1e-8 and then from 1e-6 on. At
/// 1e-10 the directions of half the dependent rows were rejected for their rounding, and the
/// dual check released an apex the optimum keeps: Talos's three levels cycled on 2 ticks of
/// 1,500 (1.7–2.1 ms each with clarabel), the biped's three and four levels on 4.3 % and 5.3 %.
/// A direction that is not quite null costs nothing but the try: the shifted multipliers are
/// kept only when stationarity still holds to [`KKT_TOL`].
pub const NULL_TOL: f64 = 1e-8;
/// Most null directions searched per round.
pub const MAX_NULL_DIRECTIONS: usize = 4;
/// Golden-section and bisection steps per direction (0.618 and 0.5 per step: 1e-13 and 1e-19
/// of the bracket).
const SEARCH_STEPS: usize = 64;
/// Sweeps over the directions (block-coordinate ascent of the concave slack).
const SWEEPS: usize = 2;

impl ActiveSet {
    /// Moves the multipliers along the null directions of the active rows so that their signs
    /// hold, when some member of the family has them (see the module documentation); leaves
    /// them as they are when the signs already hold or no such member is found.
    pub(super) fn repair_multipliers(&mut self, d: DecisionLayout, stack: &StackedProblem) {
        let (m, np) = (self.rows.len(), d.np);
        let lmax = self.multiplier_scale(np);
        let tol = DUAL_TOL * lmax;
        if self.dual_slack(stack, None, 0.0) >= -tol {
            return;
        }
        let directions = self.null_directions(d, stack, m);
        if directions == 0 {
            return;
        }
        // The factorisation's λ, kept in the solve's scratch (rewritten by the next solve).
        self.dlambda[..m].copy_from_slice(&self.lambda[..m]);
        self.apex_saved[..np].copy_from_slice(&self.apex_lambda[..np]);
        for _ in 0..SWEEPS {
            for k in 0..directions {
                let t = self.best_shift(stack, k, m);
                let n = &self.null[k * m..(k + 1) * m];
                for (l, nj) in self.lambda[..m].iter_mut().zip(n) {
                    *l += t * nj;
                }
                let dz = &self.null_apex[k * np..(k + 1) * np];
                for (l, dl) in self.apex_lambda[..np].iter_mut().zip(dz) {
                    for i in 0..3 {
                        l[i] += t * dl[i];
                    }
                }
            }
            if self.dual_slack(stack, None, 0.0) >= -tol {
                let (_, rd) = self.own_residuals(d, stack);
                if rd <= KKT_TOL || self.polish_stationarity(d, stack, m) {
                    return;
                }
                break;
            }
        }
        // No member found: the dual check releases as before, from the factorisation's λ.
        self.lambda[..m].copy_from_slice(&self.dlambda[..m]);
        self.apex_lambda[..np].copy_from_slice(&self.apex_saved[..np]);
    }

    /// After a shift along null directions: stationarity's residual `r_d = t Eᵀn` (the
    /// directions' rounding, times the shift) taken out by one step of iterative refinement of
    /// the KKT system (the same factors). Kept, with τ recomputed, when both residuals then hold
    /// to [`KKT_TOL`] and the multipliers' signs still do; else the solution and the
    /// multipliers are restored. Measured on Talos's three-level push recovery (`wbc bench-tick
    /// --robot talos --push 100 --ticks 1500 --levels 3`): on one of the posture level's cycling
    /// ticks (t = 0.404–0.411 s) the repaired multipliers held their signs and left
    /// stationarity at 1.02e-9, just over the tolerance, which sent the guess round a cycle of
    /// five and the level to clarabel; after the step, 8.8e-15 and 5.0e-15 with the signs
    /// holding, and the tick settles (99.80 → 99.87 % of the ticks settled on every level).
    fn polish_stationarity(&mut self, d: DecisionLayout, stack: &StackedProblem, m: usize) -> bool {
        let (ny, np) = (d.ny(), d.np);
        let lmax = self.multiplier_scale(np);
        // Kept: y, the shifted λ and the factorisation's (in `dlambda`, which the solve reuses),
        // and the shifted apex multipliers.
        let mut keep = std::mem::take(&mut self.polish);
        keep[..ny].copy_from_slice(&self.y[..ny]);
        keep[ny..ny + m].copy_from_slice(&self.lambda[..m]);
        keep[ny + m..ny + 2 * m].copy_from_slice(&self.dlambda[..m]);
        let apex = ny + 2 * m;
        for p in 0..np {
            keep[apex + 3 * p..apex + 3 * p + 3].copy_from_slice(&self.apex_lambda[p]);
        }
        self.refinement_step(d, stack.force_weight);
        let (rp, rd) = self.own_residuals(d, stack);
        let held =
            rp <= KKT_TOL && rd <= KKT_TOL && self.dual_slack(stack, None, 0.0) >= -DUAL_TOL * lmax;
        if held {
            self.compute_tau(d, stack);
        } else {
            self.y[..ny].copy_from_slice(&keep[..ny]);
            self.lambda[..m].copy_from_slice(&keep[ny..ny + m]);
            for p in 0..np {
                self.apex_lambda[p].copy_from_slice(&keep[apex + 3 * p..apex + 3 * p + 3]);
            }
        }
        self.dlambda[..m].copy_from_slice(&keep[ny + m..ny + 2 * m]);
        self.polish = keep;
        held
    }

    /// Fills `null` with up to [`MAX_NULL_DIRECTIONS`] null directions of `Eᵀ` on the free
    /// variables, one per dependent or weak row of the factor, each checked on the rows; and
    /// `null_apex` with each direction's change of the apex multipliers, `−Q_p Σ_i n_i E_i,pᵀ`
    /// (the pinned points' columns are not rows' to cancel: their multipliers absorb them).
    /// A fixed row's direction counts only when it moves a signed multiplier (an inequality's
    /// or an apex's); returns their number.
    fn null_directions(&mut self, d: DecisionLayout, stack: &StackedProblem, m: usize) -> usize {
        let (ny, np) = (d.ny(), d.np);
        let mut count = 0;
        self.scaled_row_gram(d, m);
        for j in 0..m {
            if count == MAX_NULL_DIRECTIONS {
                break;
            }
            if !(self.dependent[j] || self.pivot_ratio[j] < WEAK_PIVOT) {
                continue;
            }
            let mut n = std::mem::take(&mut self.null);
            let nk = &mut n[count * m..(count + 1) * m];
            self.dependency_on_rows(j, m, nk);
            // Eᵀn = 0 to rounding, on the rows themselves.
            let r = &mut self.tmp[..ny];
            r.fill(0.0);
            let mut scale = 0.0;
            for i in 0..m {
                if nk[i] != 0.0 {
                    let row = &self.e[i * ny..(i + 1) * ny];
                    let emax = row.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
                    scale += nk[i].abs() * emax;
                    for (rk, ek) in r.iter_mut().zip(row) {
                        *rk += nk[i] * ek;
                    }
                }
            }
            // An inequality row's multiplier it moves (the fixed rows' have no sign).
            let mut signed = (self.n_fixed..m).any(|i| nk[i] != 0.0);
            for p in 0..np {
                let dz = &mut self.null_apex[count * np + p];
                *dz = [0.0; 3];
                if self.guess.cone[p] != ConeState::Apex {
                    continue;
                }
                let k = d.nv + 3 * p;
                let rp = &mut r[k..k + 3];
                *dz = apex_multipliers_for(&stack.point_frames[p], rp);
                signed |= dz.iter().any(|v| *v != 0.0);
                rp.fill(0.0);
            }
            self.null = n;
            let residual = self.tmp[..ny].iter().fold(0.0_f64, |a, v| a.max(v.abs()));
            if signed && residual <= NULL_TOL * scale {
                count += 1;
            }
        }
        count
    }

    /// The active rows scaled to unit ∞-norm (`Ê_i`, the pinned points' columns left out: their
    /// multipliers absorb them) and their Gram matrix, for [`ActiveSet::dependency_on_rows`].
    pub(super) fn scaled_row_gram(&mut self, d: DecisionLayout, m: usize) {
        let ny = d.ny();
        let nr = &mut self.nullspace;
        for i in 0..m {
            let row = &mut nr.rows[i * ny..(i + 1) * ny];
            row.copy_from_slice(&self.e[i * ny..(i + 1) * ny]);
            for p in 0..d.np {
                if self.guess.cone[p] == ConeState::Apex {
                    row[d.nv + 3 * p..d.nv + 3 * p + 3].fill(0.0);
                }
            }
            let emax = row.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
            nr.scale[i] = if emax > 0.0 { 1.0 / emax } else { 0.0 };
            let s = nr.scale[i];
            row.iter_mut().for_each(|v| *v *= s);
        }
        for a in 0..m {
            for b in 0..=a {
                let g = dot(
                    &nr.rows[a * ny..(a + 1) * ny],
                    &nr.rows[b * ny..(b + 1) * ny],
                );
                nr.gram_all[a * m + b] = g;
                nr.gram_all[b * m + a] = g;
            }
        }
    }

    /// The combination `n` of the active rows, `n_j = 1`, that comes nearest to vanishing on the
    /// free variables in the rows' own metric: `n_{≠j}` minimises `‖Σ_{i≠j} n_i Ê_i + Ê_j‖₂`
    /// over every other row (normal equations on [`ActiveSet::scaled_row_gram`], their factor
    /// semidefinite so that rows dependent among themselves drop out). The factor of `S` flags
    /// the row, but the combination that factor gives (`Lᵀn = L_jj e_j`, of the rows before it,
    /// in `H⁻¹`'s metric) is not the one to shift the multipliers along: measured on the biped's
    /// posture level with six points at their apex, the earlier levels' six wrench rows have rank five
    /// on the two loaded corners' forces (the moment about the line through them), `S` flags
    /// the fourth, and its combination through `S`'s weak pivots (1e-5–1e-8, from `H⁻¹`'s 1e6
    /// span) left `‖Eᵀn‖` at 6e-5 of its terms, the least-squares one over the rows before it
    /// 1.5e-5, and over all the others rounding.
    pub(super) fn dependency_on_rows(&mut self, j: usize, m: usize, n: &mut [f64]) {
        let nr = &mut self.nullspace;
        let k = m - 1;
        n[..m].fill(0.0);
        n[j] = 1.0;
        if k == 0 || nr.scale[j] == 0.0 {
            return;
        }
        // The others in order, j last: the Gram of the others and their products with row j.
        let other = |i: usize| if i < j { i } else { i + 1 };
        for a in 0..k {
            for b in 0..=a {
                nr.gram[a * k + b] = nr.gram_all[other(a) * m + other(b)];
            }
            nr.rhs[a] = -nr.gram_all[other(a) * m + j];
        }
        if cholesky_semidefinite(
            &mut nr.gram[..k * k],
            k,
            DEPENDENT_PIVOT,
            &mut nr.dependent,
            &mut nr.pivot,
            &mut nr.first,
        )
        .is_none()
        {
            return;
        }
        forward(&nr.gram[..k * k], k, &nr.first, &mut nr.rhs[..k]);
        backward(&nr.gram[..k * k], k, &nr.first, &mut nr.rhs[..k]);
        for a in 0..k {
            // Σ n'_i s_i E_i + s_j E_j ≈ 0, divided by s_j.
            n[other(a)] = if nr.dependent[a] {
                0.0
            } else {
                nr.rhs[a] * nr.scale[other(a)] / nr.scale[j]
            };
        }
    }

    /// The shift `t` along null direction k: the smallest that makes the smallest dual slack
    /// non-negative when one does (the end of [`ActiveSet::sign_interval`] nearest 0), else the
    /// one that maximises it (golden section on a bracket of 100 times the multipliers' size),
    /// else 0.
    fn best_shift(&self, stack: &StackedProblem, k: usize, m: usize) -> f64 {
        let np = stack.layout.np;
        let n = &self.null[k * m..(k + 1) * m];
        let dz = &self.null_apex[k * np..(k + 1) * np];
        let nmax = n
            .iter()
            .chain(dz.iter().flatten())
            .fold(0.0_f64, |a, v| a.max(v.abs()));
        let lmax = self.multiplier_scale(np);
        if nmax == 0.0 {
            return 0.0;
        }
        if let Some((lo, hi)) = self.sign_interval(stack, k) {
            return if lo > 0.0 {
                lo
            } else if hi < 0.0 {
                hi
            } else {
                0.0
            };
        }
        let slack = |t: f64| self.dual_slack(stack, Some(k), t);
        let phi = 0.5 * (5.0_f64.sqrt() - 1.0);
        let (mut a, mut b) = (-100.0 * lmax / nmax, 100.0 * lmax / nmax);
        let (mut x1, mut x2) = (b - phi * (b - a), a + phi * (b - a));
        let (mut f1, mut f2) = (slack(x1), slack(x2));
        for _ in 0..SEARCH_STEPS {
            if f1 < f2 {
                a = x1;
                (x1, f1) = (x2, f2);
                x2 = a + phi * (b - a);
                f2 = slack(x2);
            } else {
                b = x2;
                (x2, f2) = (x1, f1);
                x1 = b - phi * (b - a);
                f1 = slack(x1);
            }
        }
        let t = 0.5 * (a + b);
        let (f0, ft) = (slack(0.0), slack(t));
        if ft <= f0 {
            return 0.0;
        }
        if ft < 0.0 {
            return t;
        }
        // The slack, concave, crosses zero between 0 and t: the smallest shift that makes the
        // signs hold (stationarity moves by t Eᵀn, which rounding leaves nonzero), by bisection.
        let (mut lo, mut hi) = (0.0, t);
        for _ in 0..SEARCH_STEPS {
            let mid = 0.5 * (lo + hi);
            if slack(mid) >= 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        hi
    }

    /// The shifts `t` at which every signed multiplier of direction k holds its sign: the
    /// intersection of each inequality row's half-line `λ_j + t n_j ≥ 0` and each apex's
    /// [`dual_cone_interval`]; `None` when it is empty (or a single point). The closed form of
    /// what the golden section of [`ActiveSet::best_shift`] searches for (≈ 260 evaluations of
    /// the slack, each a pass over the rows), in one pass: measured on Talos's three-level closed
    /// loop, the same shifts, rounds and settled share, and a p99 of 179–191 µs against 187–197
    /// µs (`wbc bench-tick --robot talos --push 100 --ticks 1500 --levels 3`, alternated).
    fn sign_interval(&self, stack: &StackedProblem, k: usize) -> Option<(f64, f64)> {
        let (m, np) = (self.rows.len(), stack.layout.np);
        let n = &self.null[k * m..(k + 1) * m];
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        for j in self.n_fixed..m {
            let (l, dl) = (self.lambda[j], n[j]);
            if dl > 0.0 {
                lo = lo.max(-l / dl);
            } else if dl < 0.0 {
                hi = hi.min(-l / dl);
            } else if l < 0.0 {
                return None;
            }
        }
        for p in 0..np {
            if self.guess.cone[p] == ConeState::Apex && stack.fmax[p] > stack.fmin[p] {
                let (l, dl) = (self.apex_lambda[p], self.null_apex[k * np + p]);
                let z0 = [-l[0], -l[1], -l[2]];
                let dz = [-dl[0], -dl[1], -dl[2]];
                let (a, b) = dual_cone_interval(z0, dz, stack.mu[p])?;
                (lo, hi) = (lo.max(a), hi.min(b));
            }
        }
        (lo < hi).then_some((lo, hi))
    }

    /// The smallest dual slack of the signed multipliers moved by `t` along direction k (none:
    /// as they are): an inequality row's `λ_j`, an apex's `z_n − μ‖z_t‖` with `z = −λ_p` (a
    /// collapsed point's apex admits every multiplier and is skipped).
    fn dual_slack(&self, stack: &StackedProblem, k: Option<usize>, t: f64) -> f64 {
        let (m, np) = (self.rows.len(), stack.layout.np);
        let n = k.map(|k| &self.null[k * m..(k + 1) * m]);
        let mut slack = f64::INFINITY;
        for j in self.n_fixed..m {
            slack = slack.min(self.lambda[j] + n.map_or(0.0, |n| t * n[j]));
        }
        for p in 0..np {
            if self.guess.cone[p] == ConeState::Apex && stack.fmax[p] > stack.fmin[p] {
                let (l, dl) = (
                    self.apex_lambda[p],
                    k.map_or([0.0; 3], |k| self.null_apex[k * np + p]),
                );
                let z = [0, 1, 2].map(|i| -(l[i] + t * dl[i]));
                slack = slack.min(z[0] - stack.mu[p] * z[1].hypot(z[2]));
            }
        }
        slack
    }
}

/// The shifts `t` that put `z(t) = z₀ + t Δz` (normal, t₁, t₂) in the cone `z_n ≥ μ‖z_t‖`: an
/// interval, the cone being convex. Its slack `h(t) = z_n(t) − μ‖z_t(t)‖` vanishes only where
/// `g(t) = z_n(t)² − μ²‖z_t(t)‖²`, a quadratic, does, so the interval's finite ends are roots of g,
/// and between and beyond them the sign of h is that of one sample; `None` when no piece is in
/// the cone (a line that only touches it, at one point, included).
pub fn dual_cone_interval(z0: [f64; 3], dz: [f64; 3], mu: f64) -> Option<(f64, f64)> {
    let m2 = mu * mu;
    // g(t) = qa t² + 2 qb t + qc.
    let qa = dz[0] * dz[0] - m2 * (dz[1] * dz[1] + dz[2] * dz[2]);
    let qb = z0[0] * dz[0] - m2 * (z0[1] * dz[1] + z0[2] * dz[2]);
    let qc = z0[0] * z0[0] - m2 * (z0[1] * z0[1] + z0[2] * z0[2]);
    let mut roots = [0.0; 2];
    let mut k = 0;
    if qa != 0.0 {
        let disc = qb * qb - qa * qc;
        if disc >= 0.0 {
            // The stable pair: q = −(qb + sign(qb)√disc), roots q/qa and qc/q.
            let q = -(qb + qb.signum() * disc.sqrt());
            roots[0] = q / qa;
            k = 1;
            if q != 0.0 {
                roots[1] = qc / q;
                k = 2;
            }
        }
    } else if qb != 0.0 {
        roots[0] = -qc / (2.0 * qb);
        k = 1;
    }
    let roots = &mut roots[..k];
    roots.sort_by(f64::total_cmp);
    let inside = |t: f64| {
        let zn = z0[0] + t * dz[0];
        zn >= mu * (z0[1] + t * dz[1]).hypot(z0[2] + t * dz[2])
    };
    // The pieces between consecutive ends, each judged by a point inside it.
    let mut ends = [f64::NEG_INFINITY; 4];
    ends[1..=k].copy_from_slice(roots);
    ends[k + 1] = f64::INFINITY;
    let sample = |a: f64, b: f64| match (a.is_finite(), b.is_finite()) {
        (true, true) => 0.5 * (a + b),
        (true, false) => a + a.abs().max(1.0),
        (false, true) => b - b.abs().max(1.0),
        (false, false) => 0.0,
    };
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for w in ends[..k + 2].windows(2) {
        if w[0] < w[1] && inside(sample(w[0], w[1])) {
            lo = lo.min(w[0]);
            hi = hi.max(w[1]);
        }
    }
    (lo < hi).then_some((lo, hi))
}

/// Work space of [`ActiveSet::dependency_on_rows`]: the scaled rows, their Gram matrix and
/// its factor's flags, the right-hand side, each row's scale.
#[derive(Clone, Debug, Default)]
pub(super) struct NullSpaceScratch {
    rows: Vec<f64>,
    gram_all: Vec<f64>,
    gram: Vec<f64>,
    rhs: Vec<f64>,
    scale: Vec<f64>,
    dependent: Vec<bool>,
    pivot: Vec<f64>,
    first: Vec<usize>,
}

impl NullSpaceScratch {
    /// Room for `rows` rows of `ny` entries (no allocation after it).
    pub(super) fn ensure(&mut self, rows: usize, ny: usize) {
        use crate::solvers::linalg::grow;
        grow(&mut self.rows, rows * ny, 0.0);
        grow(&mut self.gram_all, rows * rows, 0.0);
        grow(&mut self.gram, rows * rows, 0.0);
        grow(&mut self.rhs, rows, 0.0);
        grow(&mut self.scale, rows, 0.0);
        grow(&mut self.dependent, rows, false);
        grow(&mut self.pivot, rows, 0.0);
        grow(&mut self.first, rows, 0);
    }
}

#[cfg(test)]
mod tests {
    use super::dual_cone_interval;
    use proptest::prelude::*;

    fn slack(z0: [f64; 3], dz: [f64; 3], mu: f64, t: f64) -> f64 {
        let z = [z0[0] + t * dz[0], z0[1] + t * dz[1], z0[2] + t * dz[2]];
        z[0] - mu * z[1].hypot(z[2])
    }

    proptest! {
        /// The interval is where the slack is non-negative: zero at its finite ends, non-negative
        /// inside, negative outside; with none, negative on a grid across the roots' scale.
        #[test]
        fn the_dual_cone_interval_is_where_the_slack_holds(
            z0 in prop::array::uniform3(-1.0..1.0_f64),
            dz in prop::array::uniform3(-1.0..1.0_f64),
            mu in 0.1..1.5_f64,
        ) {
            let scale = 1.0 + z0.iter().chain(&dz).fold(0.0_f64, |a, v| a.max(v.abs()));
            let grid = |f: &dyn Fn(f64)| {
                for i in -400..=400 {
                    f(f64::from(i) * 0.05);
                }
            };
            match dual_cone_interval(z0, dz, mu) {
                Some((lo, hi)) => {
                    prop_assert!(lo < hi);
                    for end in [lo, hi].into_iter().filter(|e| e.is_finite()) {
                        // The slack's rounding at a root: its terms times the end's size.
                        let tol = 1e-9 * scale * (1.0 + end.abs());
                        prop_assert!(slack(z0, dz, mu, end).abs() <= tol,
                            "end {end}: slack {}", slack(z0, dz, mu, end));
                    }
                    grid(&|t| {
                        let s = slack(z0, dz, mu, t);
                        if t > lo + 1e-6 && t < hi - 1e-6 {
                            assert!(s >= -1e-12, "t {t} inside [{lo}, {hi}]: slack {s}");
                        } else if t < lo - 1e-6 || t > hi + 1e-6 {
                            assert!(s < 1e-12, "t {t} outside [{lo}, {hi}]: slack {s}");
                        }
                    });
                }
                None => grid(&|t| {
                    let s = slack(z0, dz, mu, t);
                    assert!(s <= 1e-9, "t {t}: slack {s} with no interval");
                }),
            }
        }
    }

    #[test]
    fn a_line_through_the_cone_s_axis_enters_it_at_the_apex_side_root() {
        // z(t) = (t, 0.3, 0): in the cone μ = 1 from t = 0.3 on.
        let (lo, hi) = dual_cone_interval([0.0, 0.3, 0.0], [1.0, 0.0, 0.0], 1.0).unwrap();
        assert!((lo - 0.3).abs() < 1e-15 && hi == f64::INFINITY, "{lo} {hi}");
        // Outside the cone for every t: z(t) = (−1, t, 0).
        assert!(dual_cone_interval([-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], 0.5).is_none());
        // Across it: z(t) = (1, t, 0), μ = 0.5, inside for |t| ≤ 2.
        let (lo, hi) = dual_cone_interval([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], 0.5).unwrap();
        assert!(
            (lo + 2.0).abs() < 1e-15 && (hi - 2.0).abs() < 1e-15,
            "{lo} {hi}"
        );
    }
}
