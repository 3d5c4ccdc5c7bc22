//! Centre of mass, its velocity, acceleration, Jacobian and drift.
//! `c = Σ m_i c_i / m`, `J_c = Σ m_i J_{c_i} / m`, computed per dof from subtree masses:
//! column k of joint i is `(m_sub,i v_O + ω × Σ_sub m c) / m` for the WORLD column `[v_O; ω]`.

use crate::data::Data;
use crate::model::Model;
use nalgebra::Vector3;

/// CoM position, velocity and acceleration (world) from forward kinematics (`data.v`, `data.a`);
/// with a = 0, `data.acom` is the CoM drift `J̇_c v`. Also fills the subtree masses and moments.
pub fn center_of_mass_from_kinematics(model: &Model, data: &mut Data) {
    let mut mc = Vector3::zeros();
    let mut mv = Vector3::zeros();
    let mut ma = Vector3::zeros();
    let mut mass = 0.0;
    for (i, j) in model.joints.iter().enumerate() {
        let inertia = &j.inertia;
        let m = inertia.mass;
        let o = &data.o_m_i[i];
        let c_local = inertia.lever;
        let v = &data.v[i];
        let a = &data.a[i];
        let vel_local = v.linear + v.angular.cross(&c_local);
        let acc_local = a.linear + a.angular.cross(&c_local) + v.angular.cross(&vel_local);
        let cw = o.act_point(&c_local);
        data.subtree_mass[i] = m;
        data.subtree_mc[i] = cw * m;
        mc += cw * m;
        mv += o.rotation * vel_local * m;
        ma += o.rotation * acc_local * m;
        mass += m;
    }
    accumulate_subtrees(model, data);
    let inv = if mass > 0.0 { 1.0 / mass } else { 0.0 };
    data.com = mc * inv;
    data.vcom = mv * inv;
    data.acom = ma * inv;
}

fn accumulate_subtrees(model: &Model, data: &mut Data) {
    for i in (0..model.njoints()).rev() {
        if let Some(p) = model.joints[i].parent {
            let (m, mc) = (data.subtree_mass[i], data.subtree_mc[i]);
            data.subtree_mass[p] += m;
            data.subtree_mc[p] += mc;
        }
    }
}

/// CoM from the current body placements only (`data.com`).
pub fn center_of_mass_position(model: &Model, data: &mut Data) {
    let mut mc = Vector3::zeros();
    let mut mass = 0.0;
    for (i, j) in model.joints.iter().enumerate() {
        let cw = data.o_m_i[i].act_point(&j.inertia.lever);
        data.subtree_mass[i] = j.inertia.mass;
        data.subtree_mc[i] = cw * j.inertia.mass;
        mc += cw * j.inertia.mass;
        mass += j.inertia.mass;
    }
    accumulate_subtrees(model, data);
    data.com = if mass > 0.0 {
        mc / mass
    } else {
        Vector3::zeros()
    };
}

/// CoM Jacobian `data.jcom` (3 × nv) from `data.j` and the subtree masses (call
/// [`center_of_mass_position`] or [`center_of_mass_from_kinematics`] first).
pub fn jacobian_center_of_mass_from_columns(model: &Model, data: &mut Data) {
    let mass = model.total_mass();
    let inv = if mass > 0.0 { 1.0 / mass } else { 0.0 };
    for (i, j) in model.joints.iter().enumerate() {
        let ms = data.subtree_mass[i];
        let mcs = data.subtree_mc[i];
        for k in j.idx_v..j.idx_v + j.kind.nv() {
            let c = data.j.column(k);
            let lin = Vector3::new(c[0], c[1], c[2]);
            let ang = Vector3::new(c[3], c[4], c[5]);
            let col = (lin * ms + ang.cross(&mcs)) * inv;
            data.jcom.set_column(k, &col);
        }
    }
}

/// CoM position and Jacobian for configuration q.
pub fn jacobian_center_of_mass(model: &Model, data: &mut Data, q: &[f64]) -> crate::Result<()> {
    crate::jacobian::compute_joint_jacobians(model, data, q)?;
    center_of_mass_position(model, data);
    jacobian_center_of_mass_from_columns(model, data);
    Ok(())
}
