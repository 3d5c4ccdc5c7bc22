//! Articulated-Body Algorithm (Featherstone, RBDA §7.3): forward dynamics
//! `q̈ = M(q)⁻¹ (τ − C(q, v) v − g(q) + Σ Jᵢᵀ f_ext,i)` in O(n).
//!
//! Pass 1: twists, bias accelerations `c_i = v_i × S q̇`, `I^A_i = I_i`, `p^A_i = v_i ×* I_i v_i −
//! f_ext,i`. Pass 2 (leaves to root): `U = I^A S`, `D = Sᵀ U`, `u = τ − Sᵀ p^A`, then the parent
//! receives `I^a = I^A − U D⁻¹ Uᵀ` and `p^a = p^A + I^a c + U D⁻¹ u`. Pass 3 (root to leaves):
//! `a' = iXλ a_λ + c`, `q̈ = D⁻¹ (u − Uᵀ a')`, `a = a' + S q̈`, with `a_0 = −g`.

use crate::data::Data;
use crate::error::{check_vector, Error, Result};
use crate::joint::JointKind;
use crate::kinematics::{check_state, placements_unchecked};
use crate::model::Model;
use crate::rnea::ExternalForces;
use crate::spatial::{mat6_mul_motion, transform_inertia_matrix, Force, Motion};
use nalgebra::{Matrix6, Vector6};

/// ABA: `data.ddq = FD(q, v, τ, f_ext)`; f_ext per body in the body (LOCAL) frame.
pub fn aba(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
    fext: Option<&ExternalForces>,
) -> Result<()> {
    check_state(model, q, Some(v), None)?;
    check_vector("tau", tau, model.nv)?;
    if let Some(f) = fext {
        if f.len() != model.njoints() {
            return Err(Error::Dimension {
                what: "external forces",
                expected: model.njoints(),
                got: f.len(),
            });
        }
    }
    placements_unchecked(model, data, q);
    forward_pass(model, data, v, fext);
    backward_pass(model, data, tau);
    acceleration_pass(model, data);
    Ok(())
}

/// Pass 1 (root to leaves): twists, bias accelerations `c_i`, `I^A_i = I_i`,
/// `p^A_i = v_i ×* I_i v_i − f_ext,i`.
#[inline]
fn forward_pass(model: &Model, data: &mut Data, v: &[f64], fext: Option<&ExternalForces>) {
    for (i, j) in model.joints.iter().enumerate() {
        let nv = j.kind.nv();
        let vj = j.kind.motion(&v[j.idx_v..j.idx_v + nv]);
        let vi = match j.parent {
            Some(p) => data.li_m_i[i].act_inv_motion(&data.v[p]) + vj,
            None => vj,
        };
        data.c[i] = vi.cross(&vj);
        data.v[i] = vi;
        let inertia = &j.inertia;
        data.ia[i] = inertia.to_matrix();
        let mut pa = vi.cross_force(&inertia.mul_motion(&vi));
        if let Some(fe) = fext {
            pa = pa - fe[i];
        }
        data.pa[i] = pa.to_vector();
    }
}

/// Pass 2 (leaves to root): `U = I^A S`, `D = Sᵀ U`, `u = τ − Sᵀ p^A`, and the parent's
/// `I^a = I^A − U D⁻¹ Uᵀ`, `p^a = p^A + I^a c + U D⁻¹ u`.
#[inline]
fn backward_pass(model: &Model, data: &mut Data, tau: &[f64]) {
    for i in (0..model.njoints()).rev() {
        let j = &model.joints[i];
        let iv = j.idx_v;
        let ia = data.ia[i];
        let pa = data.pa[i];
        let (ia_parent, pa_parent) = match j.kind {
            JointKind::FreeFlyer => {
                // S = E: D = I^A, the articulated inertia passed on is zero, p^a = τ.
                let mut u = Vector6::zeros();
                for k in 0..6 {
                    u[k] = tau[iv + k] - pa[k];
                }
                data.u_col[iv] = u;
                (Matrix6::zeros(), u)
            }
            ref kind => {
                let s = kind.subspace(0).to_vector();
                let u_col = ia * s;
                let d = s.dot(&u_col) + j.armature;
                let d_inv = 1.0 / d;
                let u = tau[iv] - s.dot(&pa);
                data.u_col[iv] = u_col;
                data.d_inv[iv] = d_inv;
                data.u_bias[iv] = u;
                let ia_a = ia - u_col * u_col.transpose() * d_inv;
                let pa_a = pa + ia_a * data.c[i].to_vector() + u_col * (u * d_inv);
                (ia_a, pa_a)
            }
        };
        if let Some(p) = j.parent {
            let li = data.li_m_i[i];
            data.ia[p] += transform_inertia_matrix(&li, &ia_parent);
            data.pa[p] += li.act_force(&Force::from_vector(&pa_parent)).to_vector();
        }
    }
}

/// Pass 3 (root to leaves): `a' = iXλ a_λ + c`, `q̈ = D⁻¹ (u − Uᵀ a')`, `a = a' + S q̈`, with
/// `a_0 = −g`.
#[inline]
fn acceleration_pass(model: &Model, data: &mut Data) {
    let a0 = Motion::new(-model.gravity, nalgebra::Vector3::zeros());
    for (i, j) in model.joints.iter().enumerate() {
        let iv = j.idx_v;
        let li = data.li_m_i[i];
        let a_prime = match j.parent {
            Some(p) => li.act_inv_motion(&data.a_gf[p]),
            None => li.act_inv_motion(&a0),
        } + data.c[i];
        match j.kind {
            JointKind::FreeFlyer => {
                // I^A q̈ = τ − p^A − I^A a'.
                let rhs = data.u_col[iv] - mat6_mul_motion(&data.ia[i], &a_prime).to_vector();
                let qdd = data.ia[i]
                    .cholesky()
                    .map(|c| c.solve(&rhs))
                    .unwrap_or_else(|| Vector6::repeat(f64::NAN));
                data.ddq.as_mut_slice()[iv..iv + 6].copy_from_slice(qdd.as_slice());
                data.a_gf[i] = a_prime + Motion::from_vector(&qdd);
            }
            ref kind => {
                let qdd =
                    data.d_inv[iv] * (data.u_bias[iv] - data.u_col[iv].dot(&a_prime.to_vector()));
                data.ddq[iv] = qdd;
                data.a_gf[i] = a_prime + kind.subspace(0) * qdd;
            }
        }
    }
}
