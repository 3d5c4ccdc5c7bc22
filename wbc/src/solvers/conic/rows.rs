//! The one writer of the conic program: every entry of `P`, `q`, `A` and `b`, in the row blocks
//! of [`DecisionLayout`](crate::formulation::DecisionLayout). The same calls build the sparsity
//! pattern (a [`ProgramSink`] that marks positions) and write each tick's values (one that stores
//! them), so the two cannot drift apart. An entry is written whenever it can be nonzero for the
//! problem's shape — `M` on ancestor pairs of dofs, a Jacobian on the dofs that support its body —
//! whatever its value this tick.
//!
//! ```text
//! rows                                  A                                   b
//! dynamics          [ M | −J_pᵀ … | −Sᵀ ]                                  −h
//! contact motion    [ J_c | 0 | 0 ]                                        r_c
//! force bounds      ±n_pᵀ on f_p                                           f_max, −f_min
//! joint bounds      ±1 on τ_i, ±1 on q̈_i                                   τ_max, q̈_hi, −q̈_lo
//! friction cone p   −[μ n_pᵀ; t₁ᵀ; t₂ᵀ] on f_p   (b − A x ∈ SOC(3))        0
//! level j < k       W_j^{1/2} A_j on q̈             (b − A x = 0)             z_j* = W_j^{1/2} A_j q̈_j*
//! cost              P = diag(H (upper), w_F I, 0),  q = [g | −w_F share e_z | 0]
//! relaxed           −1 on s_c in the motion rows, ∓1 on s_q in the q̈ rows, P += diag(w_c, w_q)
//! ```

use crate::formulation::StackedProblem;
use dynamics::Model;

/// Receives the conic program's entries.
pub trait ProgramSink {
    /// Entry `(r, c)` of the constraint matrix A.
    fn a(&mut self, r: usize, c: usize, v: f64);
    /// Entry r of the right-hand side b.
    fn b(&mut self, r: usize, v: f64);
    /// Entry `(r, c)`, `r ≤ c`, of the cost matrix P (upper triangle).
    fn p(&mut self, r: usize, c: usize, v: f64);
    /// Entry c of the linear cost q.
    fn q(&mut self, c: usize, v: f64);
}

/// Writes every entry of the program of `st`'s current level into `sink`.
pub fn write_program(model: &Model, st: &StackedProblem, sink: &mut impl ProgramSink) {
    write_dynamics(model, st, sink);
    write_motion(model, st, sink);
    write_force_bounds(st, sink);
    write_joint_bounds(st, sink);
    write_cones(st, sink);
    write_hierarchy(st, sink);
    write_cost(st, sink);
}

/// `M q̈ − Σ_p J_pᵀ f_p − Sᵀτ = −h`.
fn write_dynamics(model: &Model, st: &StackedProblem, sink: &mut impl ProgramSink) {
    let l = st.layout;
    for i in l.dynamics_rows() {
        // M is zero outside pairs of dofs on one path to the root: i and its ancestors.
        for &j in &model.supports[model.dof_joint[i]] {
            sink.a(i, j, st.mass_matrix[(i, j)]);
            sink.a(j, i, st.mass_matrix[(j, i)]);
        }
        sink.b(i, -st.nle[i]);
    }
    for i in 0..l.na {
        sink.a(l.actuated_dof(i), l.tau().start + i, -1.0);
    }
    for (p, jp) in st.point_jacobians.iter().enumerate() {
        let f = l.force(p).start;
        for &dof in &model.supports[st.point_body[p]] {
            for k in 0..3 {
                sink.a(dof, f + k, -jp[(k, dof)]);
            }
        }
    }
}

/// `J_c q̈ = r_c`.
fn write_motion(model: &Model, st: &StackedProblem, sink: &mut impl ProgramSink) {
    let l = st.layout;
    for (k, r) in l.motion_rows().enumerate() {
        for &dof in &model.supports[st.motion_body[k]] {
            sink.a(r, dof, st.motion_jacobian[(k, dof)]);
        }
        sink.b(r, st.motion_rhs[k]);
    }
    // Relaxed: J_c q̈ − s_c = r_c.
    for (r, s) in l.motion_rows().zip(l.motion_slack()) {
        sink.a(r, s, -1.0);
    }
}

/// `n·f_p ≤ f_max,p`, `−n·f_p ≤ −f_min,p`.
fn write_force_bounds(st: &StackedProblem, sink: &mut impl ProgramSink) {
    let l = st.layout;
    for p in 0..l.np {
        let (rows, f) = (l.force_bound_rows(p), l.force(p).start);
        let normal = st.point_frames[p][0];
        for k in 0..3 {
            sink.a(rows.start, f + k, normal[k]);
            sink.a(rows.start + 1, f + k, -normal[k]);
        }
        sink.b(rows.start, st.fmax[p]);
        sink.b(rows.start + 1, -st.fmin[p]);
    }
}

/// `±τ_i ≤ τ_max,i` and, with joint limits, `q̈_i ≤ q̈_hi`, `−q̈_i ≤ −q̈_lo`.
fn write_joint_bounds(st: &StackedProblem, sink: &mut impl ProgramSink) {
    let l = st.layout;
    for i in 0..l.na {
        let (r, t, a) = (
            l.joint_bound_rows(i).start,
            l.tau().start + i,
            l.actuated_dof(i),
        );
        sink.a(r, t, 1.0);
        sink.b(r, st.tau_max[i]);
        sink.a(r + 1, t, -1.0);
        sink.b(r + 1, st.tau_max[i]);
        if l.joint_limits {
            sink.a(r + 2, a, 1.0);
            sink.b(r + 2, st.qdd_hi[i]);
            sink.a(r + 3, a, -1.0);
            sink.b(r + 3, -st.qdd_lo[i]);
        }
    }
    // Relaxed: q̈_lo ≤ q̈_i − s_q,i ≤ q̈_hi.
    for (i, s) in l.joint_slack().enumerate() {
        let r = l.joint_bound_rows(i).start;
        sink.a(r + 2, s, -1.0);
        sink.a(r + 3, s, 1.0);
    }
}

/// `(μ (n·f − f_min), t₁·f, t₂·f) ∈ SOC(3)`: rows `−[μ nᵀ; t₁ᵀ; t₂ᵀ]`, b = `(−μ f_min, 0, 0)`
/// (the cone's apex at the minimum normal force; see [`StackedProblem::fmin`]).
fn write_cones(st: &StackedProblem, sink: &mut impl ProgramSink) {
    let l = st.layout;
    for p in 0..l.np {
        let (r, f) = (l.cone_rows(p).start, l.force(p).start);
        let [n, t1, t2] = st.point_frames[p];
        for k in 0..3 {
            sink.a(r, f + k, -st.mu[p] * n[k]);
            sink.a(r + 1, f + k, -t1[k]);
            sink.a(r + 2, f + k, -t2[k]);
            sink.b(r + k, 0.0);
        }
        sink.b(r, -st.mu[p] * st.fmin[p]);
    }
}

/// Earlier levels, held at their optimal task values: `W_j^{1/2} A_j q̈ = z_j*` (zero cone).
fn write_hierarchy(st: &StackedProblem, sink: &mut impl ProgramSink) {
    let mut r = st.layout.hierarchy_start();
    for level in st.earlier_levels() {
        for k in 0..level.a.nrows() {
            for c in st.layout.qdd() {
                sink.a(r + k, c, level.a[(k, c)]);
            }
            sink.b(r + k, level.value[k]);
        }
        r += level.a.nrows();
    }
}

/// `P = diag(H, w_F I, 0)` (upper triangle), `q = [g | −w_F share e_z | 0]`; τ has no cost.
fn write_cost(st: &StackedProblem, sink: &mut impl ProgramSink) {
    let l = st.layout;
    for j in l.qdd() {
        for i in 0..=j {
            sink.p(i, j, st.hessian[(i, j)]);
        }
        sink.q(j, st.gradient[j]);
    }
    for p in 0..l.np {
        let f = l.force(p).start;
        for k in 0..3 {
            sink.p(f + k, f + k, st.force_weight);
            sink.q(
                f + k,
                if k == 2 {
                    -st.force_weight * st.force_share
                } else {
                    0.0
                },
            );
        }
    }
    for t in l.tau() {
        sink.p(t, t, 0.0);
        sink.q(t, 0.0);
    }
    for (range, w) in [
        (l.motion_slack(), st.relaxation.motion_weight),
        (l.joint_slack(), st.relaxation.joint_weight),
    ] {
        for s in range {
            sink.p(s, s, w);
            sink.q(s, 0.0);
        }
    }
}
