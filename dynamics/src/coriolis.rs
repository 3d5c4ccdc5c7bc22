//! The Coriolis matrix C(q, v) with `C v = nle − g` and `Ṁ − 2C` skew-symmetric (Echeandia &
//! Wensing, "Numerical methods to compute the Coriolis matrix and Christoffel symbols for rigid-body
//! systems", 2021). In world axes, per body i with world inertia `Y_i`, twist `v_i` and momentum
//! `h_i = Y_i v_i`:
//!
//! `B_i = ½ [(v_i ×*) Y_i + (h_i ×̄*) − Y_i (v_i ×)]`,  `C = Σ_i J_iᵀ (Y_i J̇_i + B_i J_i)`,
//!
//! where `(h ×̄*) w = w ×* h` and `J̇_k = v_{joint(k)} × J_k`. Then `B_i + B_iᵀ = Ẏ_i`, hence
//! `C + Cᵀ = Ṁ`.

use crate::data::Data;
use crate::error::Result;
use crate::kinematics::{check_state, forward_kinematics_unchecked};
use crate::model::Model;
use crate::spatial::{skew, Force, Motion};
use nalgebra::Matrix6;

fn force_bar_cross_matrix(h: &Force) -> Matrix6<f64> {
    // w ×* h = [w_ang × h_lin; w_ang × h_ang + w_lin × h_lin] = [−[h_lin]× w_ang; −[h_ang]× w_ang − [h_lin]× w_lin]
    let mut x = Matrix6::zeros();
    let fl = skew(&h.linear);
    let fa = skew(&h.angular);
    x.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-fl));
    x.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-fl));
    x.fixed_view_mut::<3, 3>(3, 3).copy_from(&(-fa));
    x
}

/// `data.coriolis = C(q, v)`.
pub fn compute_coriolis_matrix(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> Result<()> {
    check_state(model, q, Some(v), None)?;
    let zero = std::mem::take(&mut data.zero_nv);
    forward_kinematics_unchecked(model, data, q, v, zero.as_slice());
    data.zero_nv = zero;
    crate::crba::joint_jacobian_columns(model, data);
    // World twists and Jacobian derivatives.
    for (i, j) in model.joints.iter().enumerate() {
        let vw = data.o_m_i[i].act_motion(&data.v[i]);
        for k in j.idx_v..j.idx_v + j.kind.nv() {
            let col = Motion::from_vector(&data.j.column(k).into());
            data.dj.set_column(k, &vw.cross(&col).to_vector());
        }
    }
    data.coriolis.as_mut_slice().fill(0.0);
    for (i, j) in model.joints.iter().enumerate() {
        let vw = data.o_m_i[i].act_motion(&data.v[i]);
        let y = j.inertia.transformed(&data.o_m_i[i]).to_matrix();
        let h = Force::from_vector(&(y * vw.to_vector()));
        let b = (vw.cross_force_matrix() * y + force_bar_cross_matrix(&h) - y * vw.cross_matrix())
            * 0.5;
        let support = &model.supports[i];
        for &k in support {
            let t = y * data.dj.column(k) + b * data.j.column(k);
            data.tmp6.set_column(k, &t);
        }
        for &d in support {
            for &k in support {
                data.coriolis[(d, k)] += data.j.column(d).dot(&data.tmp6.column(k));
            }
        }
    }
    Ok(())
}
