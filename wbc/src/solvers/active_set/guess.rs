//! The guess of the active set: taken from a full solution (after a clarabel solve), checked
//! against every KKT condition of the conic program, and corrected (violated constraints added,
//! wrong-sign multipliers dropped, boundary directions re-aimed) until it holds.

use super::dual::WEAK_PIVOT;
use super::{
    ActiveSet, Bound, ConeState, Row, DUAL_TOL, ENTRY_CURVATURE, KKT_TOL, MAX_ENTERING, PRIMAL_TOL,
};
use crate::formulation::{DecisionLayout, StackedProblem};
use nalgebra::Vector3;

/// How near its bound (relative to max(1, |bound|)) an interior-point solution's value starts
/// the guess active.
const GUESS_NEAR: f64 = 1e-6;
/// The same for the relaxed problem, whose scale (and with it clarabel's absolute accuracy) the
/// slack penalties 1e4 make larger: measured on the friction-starved biped at 2 % torque limits,
/// two limits the solution holds sat 3.2e-6 inside them, and at 1e-6 the guess missed them and
/// did not settle. A bound wrongly started active leaves in a round by its multiplier's sign.
const RELAXED_GUESS_NEAR: f64 = 1e-4;

/// Normal and tangential components `(n·f, [t₁·f, t₂·f])` of a point force.
fn components(frame: &[Vector3<f64>; 3], f: &[f64]) -> (f64, [f64; 2]) {
    let dot = |v: &Vector3<f64>| v.x * f[0] + v.y * f[1] + v.z * f[2];
    (dot(&frame[0]), [dot(&frame[1]), dot(&frame[2])])
}

/// Whether point p's normal-force bounds leave it no room, `f_max ≤ f_min` (a lifted point of a
/// rolling foot, or a contact whose break ramp has ended: both 0): its cone and bounds then admit
/// the apex `f = f_min n` only.
fn collapsed(stack: &StackedProblem, p: usize) -> bool {
    stack.fmax[p] <= stack.fmin[p]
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

impl ActiveSet {
    /// Sets the guess from a solution `x = [q̈ | F | τ]` of the full problem (after a clarabel
    /// solve): a bound or cone counts as active when within [`GUESS_NEAR`] (relative) of it,
    /// [`RELAXED_GUESS_NEAR`] for the relaxed problem (whose soft acceleration bounds are taken
    /// from their slacks' signs).
    pub fn guess_from(&mut self, stack: &StackedProblem, x: &[f64]) {
        let d = stack.layout;
        self.ensure(stack);
        self.adopt_shape(stack);
        let tol = if d.relaxed {
            RELAXED_GUESS_NEAR
        } else {
            GUESS_NEAR
        };
        let near = |a: f64, b: f64| (a - b).abs() <= tol * b.abs().max(1.0);
        for i in 0..d.na {
            let (t, lim) = (x[d.tau().start + i], stack.tau_max[i]);
            self.guess.torque[i] = side(near(t, lim), near(t, -lim));
            let a = x[d.actuated_dof(i)];
            self.guess.qdd[i] = if d.joint_limits && d.relaxed {
                // The soft bound's piece from the sign of its slack.
                let s = x[d.joint_slack().start + i];
                let at = tol * stack.qdd_hi[i].abs().max(stack.qdd_lo[i].abs()).max(1.0);
                side(s > at, s < -at)
            } else if d.joint_limits {
                side(near(a, stack.qdd_hi[i]), near(a, stack.qdd_lo[i]))
            } else {
                Bound::Free
            };
        }
        for p in 0..d.np {
            let (fn_, ft) = components(&stack.point_frames[p], &x[d.force(p)]);
            let ftn = ft[0].hypot(ft[1]);
            let scale = stack.fmax[p].abs().max(1.0);
            // The cone's apex sits at the minimum normal force: `‖f_t‖ ≤ μ (f_n − f_min)`.
            let lift = fn_ - stack.fmin[p];
            self.guess.cone[p] = if lift.abs() + ftn <= tol * scale {
                ConeState::Apex
            } else if ftn > 0.0 && stack.mu[p] * lift - ftn <= tol * scale {
                ConeState::Boundary([ft[0] / ftn, ft[1] / ftn])
            } else {
                ConeState::Interior
            };
            self.guess.curvature[p] = ENTRY_CURVATURE;
            self.guess.normal[p] = if self.guess.cone[p] == ConeState::Apex {
                Bound::Free
            } else {
                side(
                    near(fn_, stack.fmax[p]),
                    stack.fmin[p] > 0.0 && near(fn_, stack.fmin[p]),
                )
            };
        }
    }

    /// Checks every KKT condition of the full problem at the current solution; returns true when
    /// all hold, else corrects the guess and returns false.
    pub(super) fn update_guess(&mut self, d: DecisionLayout, stack: &StackedProblem) -> bool {
        // Before the multipliers update the curvatures for the next round.
        let curvature = self.curvature_vanishes(d);
        self.released[..d.np].fill(false);
        self.repair_multipliers(d, stack);
        let dual = self.check_multipliers(stack);
        let mut bounds = self.check_joint_bounds(d, stack);
        if d.relaxed && d.joint_limits {
            bounds &= self.check_soft_joint_bounds(d, stack);
        }
        let points = self.check_points(d, stack);
        self.admit_entering();
        dual && bounds && points && curvature
    }

    /// Whether the Newton curvature of every boundary cone exerts no force at the solution:
    /// `|κ_p t⊥ᵀf_p| ≤ KKT_TOL max(1, ‖c‖∞, ν_p)`, ν_p the cone row's multiplier (the pull is a
    /// term of stationarity beside `ν_p ∇φ_p`, and is judged against the largest term, as the
    /// KKT residual is). The term `κ t⊥t⊥ᵀ` is part of the KKT system's
    /// Hessian, not of the problem's, so the system's stationarity is the problem's only where it
    /// vanishes (at the solution f_t lies along û, t⊥ᵀf = 0). Otherwise it is a penalty: a
    /// cone that entered the boundary with the stiff [`ENTRY_CURVATURE`] and was settled within
    /// 1e-9 of its direction pulled its force by κ t⊥ᵀf ≈ 1e-8, which the force weight
    /// w_F = 1e-5 turns into a millinewton shift of the force split and an objective 1e-10 above
    /// the optimum. Another round, with the curvature from the multiplier, removes it.
    ///
    /// A cone whose curvature still pulls is marked (`pulled`), so that its direction follows
    /// the force however small the turn: a turn below the 1e-9 that counts as settled may
    /// still pull by more than the tolerance, and the unchanged guess would repeat (a cycle).
    fn curvature_vanishes(&mut self, d: DecisionLayout) -> bool {
        let scale = self.c[..d.ny()].iter().fold(1.0_f64, |a, v| a.max(v.abs()));
        let mut all = true;
        self.pulled[..d.np].fill(false);
        for j in self.n_fixed..self.rows.len() {
            let Row::Boundary(p) = self.rows[j] else {
                continue;
            };
            let (t, f) = (&self.perp[p], &self.y[d.force(p)]);
            let pull = self.guess.curvature[p] * (t[0] * f[0] + t[1] * f[1] + t[2] * f[2]);
            self.pulled[p] = pull.abs() > KKT_TOL * scale.max(self.lambda[j].abs());
            all &= !self.pulled[p];
        }
        all
    }

    /// A guess whose equality system is inconsistent: active inequality rows that depend on the
    /// rows before them and that the solution misses (`|E y − b|` above the primal tolerance)
    /// cannot hold with the others, so they are released. A fixed row that does depends on the
    /// forces pinned at apexes: the pinned points its dependency touches are released instead
    /// (`release_touched_points`). When no row is flagged dependent, a fixed row of the weakest
    /// pivot below [`WEAK_PIVOT`] stands for them: measured on Talos's three-level stress set
    /// (`wbc bench-tick --robot talos --states random --ticks 400 --levels 3`), a torso level
    /// whose adopted guess pinned six corners left the earlier level's wrench rows pivots of
    /// 2.5e-10 and 3.0e-9 of their diagonals (rank five on the two free corners), just above
    /// [`DEPENDENT_PIVOT`](super::DEPENDENT_PIVOT), and primal residuals of 1e-2; released, the
    /// level settles (99.25 → 99.5 % of the set's ticks settled on every level). Returns
    /// whether any was released.
    pub(super) fn release_inconsistent(&mut self, d: DecisionLayout) -> bool {
        let m = self.rows.len();
        let missed = |s: &Self, j: usize| s.res_p[j].abs() > PRIMAL_TOL * s.b[j].abs().max(1.0);
        let mut released = false;
        for j in 0..m {
            if !(self.dependent[j] && missed(self, j)) {
                continue;
            }
            if j >= self.n_fixed {
                self.release(self.rows[j]);
                released = true;
            } else {
                released |= self.release_touched_points(d, j);
            }
        }
        if released || (0..m).any(|j| self.dependent[j]) {
            return released;
        }
        let weakest =
            (0..self.n_fixed).min_by(|&a, &b| self.pivot_ratio[a].total_cmp(&self.pivot_ratio[b]));
        match weakest {
            Some(j) if self.pivot_ratio[j] < WEAK_PIVOT => self.release_touched_points(d, j),
            _ => false,
        }
    }

    /// Sends to the interior every pinned point whose columns the combination of rows that
    /// fixed row j depends on (`dual::dependency_on_rows`, the null directions' own) touches;
    /// whether any was. (The combination from `S`'s factor, `Lᵀn = L_jj e_j`, released the
    /// same points: the same shares on every active-set test and bench.)
    fn release_touched_points(&mut self, d: DecisionLayout, j: usize) -> bool {
        let (m, ny) = (self.rows.len(), d.ny());
        let mut n = std::mem::take(&mut self.null);
        self.scaled_row_gram(d, m);
        self.dependency_on_rows(j, m, &mut n[..m]);
        let mut released = false;
        for p in 0..d.np {
            if self.guess.cone[p] != ConeState::Apex {
                continue;
            }
            let k = d.nv + 3 * p;
            let touched = (0..m).any(|i| {
                n[i] != 0.0 && self.e[i * ny + k..i * ny + k + 3].iter().any(|v| *v != 0.0)
            });
            if touched {
                self.guess.cone[p] = ConeState::Interior;
                self.guess.curvature[p] = 0.0;
                released = true;
            }
        }
        self.null = n;
        released
    }

    /// Makes the inequality of an active row inactive: a bound freed, a cone to its interior.
    fn release(&mut self, row: Row) {
        match row {
            Row::Torque(i, _) => self.guess.torque[i] = Bound::Free,
            Row::Qdd(i, _) => self.guess.qdd[i] = Bound::Free,
            Row::Normal(p, _) => self.guess.normal[p] = Bound::Free,
            Row::Boundary(p) => {
                self.guess.cone[p] = ConeState::Interior;
                self.guess.curvature[p] = 0.0;
            }
            Row::Base | Row::Motion | Row::Level => {}
        }
    }

    /// The multipliers' scale for the dual tolerances: max(1, |λ_j|, the apex multipliers').
    pub(super) fn multiplier_scale(&self, np: usize) -> f64 {
        let rows = self.lambda[..self.rows.len()].iter();
        let apex = (0..np)
            .filter(|&p| self.guess.cone[p] == ConeState::Apex)
            .flat_map(|p| self.apex_lambda[p]);
        rows.copied()
            .chain(apex)
            .fold(1.0_f64, |a, v| a.max(v.abs()))
    }

    /// Multiplier signs of the active rows, and the dual-cone condition at an apex.
    fn check_multipliers(&mut self, stack: &StackedProblem) -> bool {
        let m = self.rows.len();
        let lmax = self.multiplier_scale(stack.layout.np);
        let dual_ok = |l: f64| l >= -DUAL_TOL * lmax;
        let mut ok = true;
        let mut worst_apex: Option<(usize, f64, [f64; 3])> = None;
        let mut j = 0;
        while j < m {
            let lambda = self.lambda[j];
            match self.rows[j] {
                Row::Base | Row::Motion | Row::Level => {}
                row @ (Row::Torque(..) | Row::Qdd(..) | Row::Normal(..) | Row::Boundary(_))
                    if !dual_ok(lambda) =>
                {
                    self.release(row)
                }
                Row::Torque(..) | Row::Qdd(..) | Row::Normal(..) => {
                    j += 1;
                    continue;
                }
                Row::Boundary(p) => {
                    // ν, for the Newton curvature ν/‖f_t‖ of the next round.
                    self.guess.curvature[p] = lambda.max(0.0);
                    j += 1;
                    continue;
                }
            }
            if !matches!(self.rows[j], Row::Base | Row::Motion | Row::Level) {
                ok = false;
            }
            j += 1;
        }
        for p in 0..stack.layout.np {
            // A collapsed point's feasible set is the apex alone, whose normal cone is all of
            // R³: every multiplier is valid there.
            if self.guess.cone[p] != ConeState::Apex || collapsed(stack, p) {
                continue;
            }
            let l = self.apex_lambda[p];
            let z = [-l[0], -l[1], -l[2]];
            let excess = stack.mu[p] * z[1].hypot(z[2]) - z[0];
            if excess > DUAL_TOL * lmax && worst_apex.is_none_or(|(_, e, _)| excess > e) {
                worst_apex = Some((p, excess, z));
            }
        }
        if let Some((p, _, z)) = worst_apex {
            self.leave_apex(p, stack.mu[p], z);
            ok = false;
        }
        ok
    }

    /// At an apex, `z = −λ` (normal, t₁, t₂) must lie in the dual cone `z_n ≥ μ ‖z_t‖`. The
    /// apex that misses it by most leaves (one per round, as one inequality enters per round:
    /// releasing every such apex at once swung a single-support biped's stance sole through
    /// 10-round cycles of boundary forces of ±3 kN), along −z projected on the cone: inside it
    /// when −z is, else on its boundary in the direction −z_t.
    fn leave_apex(&mut self, p: usize, mu: f64, z: [f64; 3]) {
        let zt = z[1].hypot(z[2]);
        self.released[p] = true;
        self.guess.cone[p] = if -z[0] * mu >= zt || zt == 0.0 {
            ConeState::Interior
        } else {
            ConeState::Boundary([-z[1] / zt, -z[2] / zt])
        };
        self.guess.curvature[p] = ENTRY_CURVATURE;
    }

    /// Primal feasibility of the torque and acceleration bounds: a violated inactive one is a
    /// candidate to enter, scored by its violation relative to max(1, |bound|).
    fn check_joint_bounds(&mut self, d: DecisionLayout, stack: &StackedProblem) -> bool {
        let tol = |bound: f64| PRIMAL_TOL * bound.abs().max(1.0);
        let excess = |v: f64, bound: f64| (v - bound) / bound.abs().max(1.0);
        let mut ok = true;
        for i in 0..d.na {
            let (t, lim) = (self.tau[i], stack.tau_max[i]);
            if t > lim + tol(lim) {
                ok &= self.enter(Entering::Torque(i, Bound::Upper), excess(t, lim));
            } else if t < -lim - tol(lim) {
                ok &= self.enter(Entering::Torque(i, Bound::Lower), excess(-t, lim));
            }
            if d.joint_limits && !d.relaxed {
                let (a, lo, hi) = (self.y[d.actuated_dof(i)], stack.qdd_lo[i], stack.qdd_hi[i]);
                if a > hi + tol(hi) {
                    ok &= self.enter(Entering::Qdd(i, Bound::Upper), excess(a, hi));
                } else if a < lo - tol(lo) {
                    ok &= self.enter(Entering::Qdd(i, Bound::Lower), excess(-a, -lo));
                }
            }
        }
        ok
    }

    /// A violated inequality: made active at once when it already was (on the other side), else
    /// queued to enter with its score; returns false (the guess changes).
    fn enter(&mut self, entering: Entering, score: f64) -> bool {
        let (bound, side) = match entering {
            Entering::Torque(i, side) => (&mut self.guess.torque[i], side),
            Entering::Qdd(i, side) => (&mut self.guess.qdd[i], side),
            Entering::Normal(p, side) => (&mut self.guess.normal[p], side),
            Entering::Cone(..) => {
                self.entering.push((score, entering));
                return false;
            }
        };
        if *bound != Bound::Free {
            *bound = side;
            return true;
        }
        self.entering.push((score, entering));
        false
    }

    /// Makes a queued inequality active.
    fn apply_entering(&mut self, entering: Entering) {
        match entering {
            Entering::Torque(i, side) => self.guess.torque[i] = side,
            Entering::Qdd(i, side) => self.guess.qdd[i] = side,
            Entering::Normal(p, side) => self.guess.normal[p] = side,
            Entering::Cone(p, state) => {
                self.guess.cone[p] = state;
                if state == ConeState::Apex {
                    self.guess.normal[p] = Bound::Free;
                }
                self.guess.curvature[p] = ENTRY_CURVATURE;
            }
        }
    }

    /// Makes the [`MAX_ENTERING`] most violated queued inequalities active. In a plain
    /// primal–dual active set all of them enter at once; from an unrelated guess (the stress
    /// set) its rounds then swung to 10–24 active torque limits, multipliers of 1e7–1e17 and
    /// KKT residuals the refinement could not bring below 1e-9, and Talos settled 89.5 % of the
    /// set (2 entering per round: 98.9 %; 1: 99.9 %; the closed loop settles 100 % with any).
    fn admit_entering(&mut self) {
        self.entering.sort_unstable_by(|a, b| b.0.total_cmp(&a.0));
        for k in 0..self.entering.len().min(MAX_ENTERING) {
            self.apply_entering(self.entering[k].1);
        }
        self.entering.clear();
    }

    /// Each point's cone and normal-force bounds.
    fn check_points(&mut self, d: DecisionLayout, stack: &StackedProblem) -> bool {
        let tol = |bound: f64| PRIMAL_TOL * bound.abs().max(1.0);
        let mut ok = true;
        for p in 0..d.np {
            if self.released[p] {
                continue;
            }
            if collapsed(stack, p) {
                // Its force is pinned at the apex, whatever the solution did (a new point starts
                // in the interior).
                if self.guess.cone[p] != ConeState::Apex {
                    self.apply_entering(Entering::Cone(p, ConeState::Apex));
                    ok = false;
                }
                continue;
            }
            let (fn_, ft) = components(&stack.point_frames[p], &self.y[d.force(p)]);
            let (fmin, fmax) = (stack.fmin[p], stack.fmax[p]);
            // The cone in the normal force above its apex, `f_n − f_min`: the apex `f = f_min n`
            // meets the lower bound, so the normal bounds do not apply there.
            match self.check_cone(p, fn_ - fmin, ft, stack.mu[p]) {
                CheckedCone::Settled => {}
                CheckedCone::Moved => ok = false,
                CheckedCone::ToApex | CheckedCone::Entering => {
                    ok = false;
                    continue;
                }
            }
            if self.guess.cone[p] == ConeState::Apex {
                continue;
            }
            let excess = |v: f64, bound: f64| (v - bound) / bound.abs().max(1.0);
            if fn_ > fmax + tol(fmax) {
                ok &= self.enter(Entering::Normal(p, Bound::Upper), excess(fn_, fmax));
            } else if fmin > 0.0 && fn_ < fmin - tol(fmin) {
                ok &= self.enter(Entering::Normal(p, Bound::Lower), excess(-fn_, -fmin));
            }
        }
        ok
    }

    /// The friction cone of point p at the force `(f_n, f_t)`, `lift = f_n − f_min` the normal
    /// force above the cone's apex: a boundary cone's Newton curvature and direction, an interior
    /// cone that the force left.
    fn check_cone(&mut self, p: usize, lift: f64, ft: [f64; 2], mu: f64) -> CheckedCone {
        let ftn = ft[0].hypot(ft[1]);
        let to_apex = |s: &mut Self| {
            s.guess.cone[p] = ConeState::Apex;
            s.guess.normal[p] = Bound::Free;
            CheckedCone::ToApex
        };
        match self.guess.cone[p] {
            ConeState::Apex => CheckedCone::Settled,
            ConeState::Boundary(u) => {
                // ν/‖f_t‖ taken at the radius the constraint gives, μ f_n: the same at the
                // solution, and the right curvature while f_t is still far off the cone.
                let radius = if mu * lift > 0.0 { mu * lift } else { ftn };
                if radius > 0.0 {
                    self.guess.curvature[p] /= radius;
                }
                // Through the apex (negative normal force, or a tangential force that turned
                // by more than a right angle), or at it (a lift within the primal tolerance, where
                // the curvature ν/‖f_t‖ would grow without bound: 1e13–1e18 on a strict
                // hierarchy's later levels, whose force split the earlier levels leave to the
                // regulariser): try the apex.
                let reversed = ft[0] * u[0] + ft[1] * u[1] < 0.0;
                if lift <= PRIMAL_TOL || reversed {
                    return to_apex(self);
                }
                if ftn > 0.0 {
                    let un = [ft[0] / ftn, ft[1] / ftn];
                    let turn = (un[0] - u[0]).hypot(un[1] - u[1]);
                    if turn > 1e-9 || (self.pulled[p] && turn > 0.0) {
                        self.guess.cone[p] = ConeState::Boundary(damped_turn(u, un));
                        return CheckedCone::Moved;
                    }
                }
                CheckedCone::Settled
            }
            ConeState::Interior => {
                let violation = ftn - mu * lift;
                if violation <= PRIMAL_TOL * lift.abs().max(1.0) {
                    return CheckedCone::Settled;
                }
                let score = violation / lift.abs().max(1.0);
                let state = if lift <= 0.0 || ftn == 0.0 {
                    ConeState::Apex
                } else {
                    ConeState::Boundary([ft[0] / ftn, ft[1] / ftn])
                };
                self.enter(Entering::Cone(p, state), score);
                CheckedCone::Entering
            }
        }
    }
}

/// What checking one cone did to the guess.
enum CheckedCone {
    /// Its state holds.
    Settled,
    /// It changed state or direction.
    Moved,
    /// It moved to the apex (its normal bounds no longer apply).
    ToApex,
    /// The force left the interior: the cone is queued to enter (boundary or apex).
    Entering,
}

/// An inequality queued to become active (see `ActiveSet::admit_entering`).
#[derive(Clone, Copy, Debug)]
pub(crate) enum Entering {
    Torque(usize, Bound),
    Qdd(usize, Bound),
    Normal(usize, Bound),
    Cone(usize, ConeState),
}

/// The new boundary direction `un` from `u`; a turn of more than 45° is damped to the bisector
/// (a Newton step from far away overshoots around the apex).
fn damped_turn(u: [f64; 2], un: [f64; 2]) -> [f64; 2] {
    if un[0] * u[0] + un[1] * u[1] < std::f64::consts::FRAC_1_SQRT_2 {
        let b = [un[0] + u[0], un[1] + u[1]];
        let nb = b[0].hypot(b[1]);
        [b[0] / nb, b[1] / nb]
    } else {
        un
    }
}
