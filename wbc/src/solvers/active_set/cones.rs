//! Friction-cone states of the active set and the force block of the Hessian: a cone on its
//! boundary is linearised along its tangential direction and carries the Lagrangian's curvature.

// The kernels index rows and columns as the formulas do.
#![allow(clippy::needless_range_loop)]

/// Where a point force sits in its friction cone.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ConeState {
    /// Strictly inside (the cone constraint is inactive).
    Interior,
    /// At the apex, `f_p = f_min n`: the force pinned there (no rows; its multipliers implied).
    Apex,
    /// On the boundary `‖f_t‖ = μ f_n`, tangential force along the unit vector `u` (in (t₁, t₂)).
    Boundary([f64; 2]),
}

/// The multipliers of a point pinned at its apex that balance `r`, its block of stationarity
/// over the other rows: its rows would be its frame `Q_p = [n; t₁; t₂]` (orthonormal), so
/// `Q_pᵀλ_p = −r` gives `λ_p = −Q_p r` (normal, t₁, t₂).
pub(super) fn apex_multipliers_for(frame: &[nalgebra::Vector3<f64>; 3], r: &[f64]) -> [f64; 3] {
    frame.map(|a| -(a.x * r[0] + a.y * r[1] + a.z * r[2]))
}

/// Applies the inverse of the force block of the Hessian in place: per point
/// `H_p = w_F I + κ_p t⊥t⊥ᵀ` on a boundary cone (κ_p = ν_p/‖f_t‖), `w_F I` otherwise; by
/// Sherman–Morrison `H_p⁻¹ = (I − κ/(w_F + κ) t⊥t⊥ᵀ) / w_F`. A point at its apex has its force
/// pinned (no free variable): its block of the inverse is zero.
pub(super) fn apply_force_hessian_inverse(
    wf: f64,
    cone: &[ConeState],
    curvature: &[f64],
    perp: &[[f64; 3]],
    v: &mut [f64],
) {
    for (p, f) in v.chunks_exact_mut(3).enumerate() {
        if cone[p] == ConeState::Apex {
            f.fill(0.0);
            continue;
        }
        if let ConeState::Boundary(_) = cone[p] {
            let k = curvature[p];
            if k > 0.0 {
                shrink_along(f, &perp[p], k / (wf + k));
            }
        }
        for x in f.iter_mut() {
            *x /= wf;
        }
    }
}

/// The factor `α_p` of [`apply_force_hessian_inverse_sqrt`] for each point, `1 − √(w_F/(w_F +
/// κ_p))` on a boundary cone with κ_p > 0, else 0: computed once per factorisation, not once
/// per row and point.
pub(super) fn hessian_sqrt_factors(
    wf: f64,
    cone: &[ConeState],
    curvature: &[f64],
    alpha: &mut [f64],
) {
    for ((a, c), k) in alpha.iter_mut().zip(cone).zip(curvature) {
        *a = match c {
            ConeState::Boundary(_) if *k > 0.0 => 1.0 - (wf / (wf + k)).sqrt(),
            _ => 0.0,
        };
    }
}

/// Applies `H_p^{-1/2}`, the symmetric square root of [`apply_force_hessian_inverse`]'s matrix,
/// in place: `(I − α_p t⊥t⊥ᵀ)/√w_F` with `(1 − α_p)² = w_F/(w_F + κ_p)` (t⊥ a unit vector, so
/// the square is `(I − κ/(w_F + κ) t⊥t⊥ᵀ)/w_F`; `alpha` from [`hessian_sqrt_factors`]). The
/// Schur complement's force part is then the Gram matrix `GᵀG` of `G = H_F^{-1/2} E_Fᵀ`. An
/// apex point's block is zero, as its inverse's is.
pub(super) fn apply_force_hessian_inverse_sqrt(
    wf: f64,
    cone: &[ConeState],
    alpha: &[f64],
    perp: &[[f64; 3]],
    v: &mut [f64],
) {
    let scale = 1.0 / wf.sqrt();
    for (p, f) in v.chunks_exact_mut(3).enumerate() {
        if cone[p] == ConeState::Apex {
            f.fill(0.0);
            continue;
        }
        if alpha[p] != 0.0 {
            shrink_along(f, &perp[p], alpha[p]);
        }
        for x in f.iter_mut() {
            *x *= scale;
        }
    }
}

/// `f ← (I − a t tᵀ) f` for a point's force `f` and direction `t`: the boundary cone's part of
/// `H_p⁻¹` and of `H_p^{-1/2}`.
fn shrink_along(f: &mut [f64], t: &[f64; 3], a: f64) {
    let s = a * (t[0] * f[0] + t[1] * f[1] + t[2] * f[2]);
    for l in 0..3 {
        f[l] -= s * t[l];
    }
}
