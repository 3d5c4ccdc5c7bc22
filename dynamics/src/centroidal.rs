//! Centroidal dynamics (Orin, Goswami & Lee 2013; Pinocchio's `ccrba`): the centroidal momentum
//! matrix `A_g` with `h_g = A_g v = [m ċ; k_g]` (linear momentum and angular momentum about the CoM,
//! world axes), and its drift `Ȧ_g v`.
//!
//! Column k of joint i: `A_k = shift_c(oYcrb_i J_k)`, where the shift moves a momentum taken at the
//! world origin to the CoM: `n_c = n_O − c × f`. The drift is `ḣ_g` at q̈ = 0 without gravity,
//! `Σ_i oX*_i (I_i a_i + v_i ×* I_i v_i)` shifted to the CoM.

use crate::data::Data;
use crate::model::Model;
use crate::spatial::Force;
use nalgebra::Vector3;

/// `data.ag` and `data.hg` from `data.j`, `data.o_ycrb`, `data.com` and the joint velocities `v`.
pub fn centroidal_map_from_composites(model: &Model, data: &mut Data, v: &[f64]) {
    let c = data.com;
    for (i, j) in model.joints.iter().enumerate() {
        for k in j.idx_v..j.idx_v + j.kind.nv() {
            let h = data.o_ycrb[i].mul_vector(&data.j.as_slice()[6 * k..6 * k + 6]);
            let lin = Vector3::new(h[0], h[1], h[2]);
            let ang = Vector3::new(h[3], h[4], h[5]) - c.cross(&lin);
            let mut col = data.ag.column_mut(k);
            col.fixed_rows_mut::<3>(0).copy_from(&lin);
            col.fixed_rows_mut::<3>(3).copy_from(&ang);
        }
    }
    let h = &data.ag * nalgebra::DVectorView::from_slice(v, v.len());
    data.hg = Force::new(h.fixed_rows::<3>(0).into(), h.fixed_rows::<3>(3).into());
}

/// `data.dhg = Ȧ_g v` from forward kinematics with a = 0 (`data.v`, `data.a`) and `data.com`.
pub fn centroidal_drift_from_kinematics(model: &Model, data: &mut Data) {
    let mut total = Force::zero();
    for (i, j) in model.joints.iter().enumerate() {
        let inertia = &j.inertia;
        let (v, a) = (&data.v[i], &data.a[i]);
        let f = inertia.mul_motion(a) + v.cross_force(&inertia.mul_motion(v));
        total += data.o_m_i[i].act_force(&f);
    }
    let c = data.com;
    data.dhg = Force::new(total.linear, total.angular - c.cross(&total.linear));
}
