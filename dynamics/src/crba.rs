//! Composite Rigid-Body Algorithm (Featherstone, RBDA §6.2), in world axes as Pinocchio does:
//! `oYcrb_i = Σ_{k ∈ subtree(i)} oY_k`, and for dofs `d ≤ k` on one path to the root
//! `M[d, k] = J_dᵀ · oYcrb_{joint(k)} · J_k` with `J` the WORLD joint Jacobian columns.

use crate::data::Data;
use crate::error::Result;
use crate::kinematics::{check_state, placements_unchecked};
use crate::model::Model;
use crate::spatial::Motion;

/// WORLD-frame joint Jacobian columns `J_k = oMi · S_k` from the current placements.
pub(crate) fn joint_jacobian_columns(model: &Model, data: &mut Data) {
    for (i, j) in model.joints.iter().enumerate() {
        for k in 0..j.kind.nv() {
            let col = data.o_m_i[i].act_motion(&j.kind.subspace(k)).to_vector();
            data.j.set_column(j.idx_v + k, &col);
        }
    }
}

/// Composite inertias `oYcrb` from the current placements.
pub(crate) fn composite_inertias(model: &Model, data: &mut Data) {
    for (i, j) in model.joints.iter().enumerate() {
        data.o_ycrb[i] = crate::spatial::WorldInertia::from_body(&j.inertia, &data.o_m_i[i]);
    }
    for i in (0..model.njoints()).rev() {
        if let Some(p) = model.joints[i].parent {
            let yi = data.o_ycrb[i];
            data.o_ycrb[p] += yi;
        }
    }
}

/// `data.mass_matrix = M(q)`, both triangles. Also leaves `data.j` and `data.o_ycrb`.
pub fn crba(model: &Model, data: &mut Data, q: &[f64]) -> Result<()> {
    check_state(model, q, None, None)?;
    placements_unchecked(model, data, q);
    crba_from_placements(model, data);
    Ok(())
}

pub(crate) fn crba_from_placements(model: &Model, data: &mut Data) {
    joint_jacobian_columns(model, data);
    composite_inertias(model, data);
    let nv = model.nv;
    let j = data.j.as_slice();
    let m = data.mass_matrix.as_mut_slice();
    for (i, jm) in model.joints.iter().enumerate() {
        let support = &model.supports[i];
        let y = &data.o_ycrb[i];
        for k in jm.idx_v..jm.idx_v + jm.kind.nv() {
            let col: &[f64; 6] = j[6 * k..6 * k + 6].try_into().expect("6 rows");
            let f = y.mul_vector(col);
            for &d in support.iter().take_while(|&&d| d <= k) {
                let jd = &j[6 * d..6 * d + 6];
                let v = jd[0] * f[0]
                    + jd[1] * f[1]
                    + jd[2] * f[2]
                    + jd[3] * f[3]
                    + jd[4] * f[4]
                    + jd[5] * f[5];
                // Column-major: (d, k) at k·nv + d.
                m[k * nv + d] = v;
                m[d * nv + k] = v;
            }
            if jm.kind.nv() == 1 {
                m[jm.idx_v * nv + jm.idx_v] += jm.armature;
            }
        }
    }
}

/// Kinetic energy `½ Σ v_iᵀ I_i v_i` from the body twists in `data.v` (equals `½ vᵀ M v`).
pub fn kinetic_energy(model: &Model, data: &Data) -> f64 {
    model
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| j.inertia.kinetic_energy(&data.v[i]))
        .sum()
}

/// Potential energy `−Σ m_i gᵀ c_i` from the current placements.
pub fn potential_energy(model: &Model, data: &Data) -> f64 {
    model
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| {
            -j.inertia.mass
                * model
                    .gravity
                    .dot(&data.o_m_i[i].act_point(&j.inertia.lever))
        })
        .sum()
}

/// A body's twist in world axes at the world origin.
pub fn world_twist(data: &Data, i: usize) -> Motion {
    data.o_m_i[i].act_motion(&data.v[i])
}
