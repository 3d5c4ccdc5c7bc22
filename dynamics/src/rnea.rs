//! Recursive Newton–Euler (Featherstone, RBDA §5.3): inverse dynamics `τ = M(q) a + C(q, v) v + g(q)
//! − Σ Jᵢᵀ f_ext,i`, and from it the nonlinear effects and the gravity vector.
//!
//! Forward pass: `a_i = iXλ a_λ + S q̈ + v_i × S q̇` with `a_0 = −g`; `f_i = I_i a_i + v_i ×* I_i v_i −
//! f_ext,i`. Backward pass: `τ_i = S_iᵀ f_i`, `f_λ += λX*i f_i`.

use crate::data::Data;
use crate::error::{Error, Result};
use crate::joint::JointKind;
use crate::kinematics::{check_state, placements_unchecked};
use crate::model::Model;
use crate::spatial::{Force, Motion};

/// Writes `Sᵀ f` for joint kind `kind` into `out` (length nv of the joint).
#[inline]
pub(crate) fn project_force(kind: &JointKind, f: &Force, out: &mut [f64]) {
    match kind {
        JointKind::FreeFlyer => {
            out[0..3].copy_from_slice(f.linear.as_slice());
            out[3..6].copy_from_slice(f.angular.as_slice());
        }
        JointKind::Revolute { axis } => out[0] = axis.dot(&f.angular),
        JointKind::Prismatic { axis } => out[0] = axis.dot(&f.linear),
    }
}

/// External wrenches per body (joint index), each expressed in that body's (LOCAL) frame.
pub type ExternalForces = [Force];

fn check_fext(model: &Model, fext: Option<&ExternalForces>) -> Result<()> {
    if let Some(f) = fext {
        if f.len() != model.njoints() {
            return Err(Error::Dimension {
                what: "external forces",
                expected: model.njoints(),
                got: f.len(),
            });
        }
        if let Some(index) = f.iter().position(|w| {
            !(w.linear
                .iter()
                .chain(w.angular.iter())
                .all(|x| x.is_finite()))
        }) {
            return Err(Error::NonFinite {
                what: "external forces",
                index,
            });
        }
    }
    Ok(())
}

/// RNEA: `data.tau = RNEA(q, v, a, f_ext)`. Also leaves body twists `data.v`, accelerations with
/// the gravity offset `data.a_gf` and body wrenches `data.f`.
pub fn rnea(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    fext: Option<&ExternalForces>,
) -> Result<()> {
    check_state(model, q, Some(v), Some(a))?;
    check_fext(model, fext)?;
    placements_unchecked(model, data, q);
    rnea_passes(model, data, v, a, fext, model.gravity);
    Ok(())
}

/// The two RNEA passes from precomputed placements, with gravity `g` (zero to get the bias without
/// gravity). Result in `data.tau`.
pub(crate) fn rnea_passes(
    model: &Model,
    data: &mut Data,
    v: &[f64],
    a: &[f64],
    fext: Option<&ExternalForces>,
    g: nalgebra::Vector3<f64>,
) {
    let a0 = Motion::new(-g, nalgebra::Vector3::zeros());
    for (i, j) in model.joints.iter().enumerate() {
        let nv = j.kind.nv();
        let vj = j.kind.motion(&v[j.idx_v..j.idx_v + nv]);
        let aj = j.kind.motion(&a[j.idx_v..j.idx_v + nv]);
        let li = &data.li_m_i[i];
        let (vp, ap) = match j.parent {
            Some(p) => (
                li.act_inv_motion(&data.v[p]),
                li.act_inv_motion(&data.a_gf[p]),
            ),
            None => (Motion::zero(), li.act_inv_motion(&a0)),
        };
        let vi = vp + vj;
        let ai = ap + aj + vi.cross(&vj);
        let inertia = &j.inertia;
        let mut fi = inertia.mul_motion(&ai) + vi.cross_force(&inertia.mul_motion(&vi));
        if let Some(fe) = fext {
            fi = fi - fe[i];
        }
        data.v[i] = vi;
        data.a_gf[i] = ai;
        data.f[i] = fi;
    }
    for i in (0..model.njoints()).rev() {
        let j = &model.joints[i];
        let fi = data.f[i];
        project_force(
            &j.kind,
            &fi,
            &mut data.tau.as_mut_slice()[j.idx_v..j.idx_v + j.kind.nv()],
        );
        if j.kind.nv() == 1 {
            data.tau[j.idx_v] += j.armature * a[j.idx_v];
        }
        if let Some(p) = j.parent {
            let fp = data.li_m_i[i].act_force(&fi);
            data.f[p] += fp;
        }
    }
}

/// Nonlinear effects `data.nle = C(q, v) v + g(q)` (RNEA with a = 0).
pub fn nonlinear_effects(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> Result<()> {
    check_state(model, q, Some(v), None)?;
    placements_unchecked(model, data, q);
    let zero = std::mem::take(&mut data.zero_nv);
    rnea_passes(model, data, v, zero.as_slice(), None, model.gravity);
    data.zero_nv = zero;
    std::mem::swap(&mut data.nle, &mut data.tau);
    Ok(())
}

/// Generalised gravity `data.gravity = g(q)` (RNEA with v = a = 0).
pub fn compute_generalized_gravity(model: &Model, data: &mut Data, q: &[f64]) -> Result<()> {
    check_state(model, q, None, None)?;
    placements_unchecked(model, data, q);
    let zero = std::mem::take(&mut data.zero_nv);
    rnea_passes(
        model,
        data,
        zero.as_slice(),
        zero.as_slice(),
        None,
        model.gravity,
    );
    data.zero_nv = zero;
    std::mem::swap(&mut data.gravity, &mut data.tau);
    Ok(())
}
