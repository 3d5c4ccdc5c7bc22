//! Forward kinematics: body placements, twists and spatial accelerations (body frames), and frame
//! placements. `v_i = iXλ v_λ + S_i q̇_i`, `a_i = iXλ a_λ + S_i q̈_i + v_i × S_i q̇_i`.

use crate::data::Data;
use crate::error::{check_vector, Error, Result};
use crate::joint::JointKind;
use crate::model::Model;
use crate::spatial::{Motion, Se3};

/// Checks q (length, finite, unit-able quaternion) and optional v and a.
pub fn check_state(model: &Model, q: &[f64], v: Option<&[f64]>, a: Option<&[f64]>) -> Result<()> {
    check_vector("q", q, model.nq)?;
    if let Some(v) = v {
        check_vector("v", v, model.nv)?;
    }
    if let Some(a) = a {
        check_vector("a", a, model.nv)?;
    }
    for j in &model.joints {
        if j.kind == JointKind::FreeFlyer {
            let n: f64 = q[j.idx_q + 3..j.idx_q + 7].iter().map(|x| x * x).sum();
            if n < 1e-12 {
                return Err(Error::NonFinite {
                    what: "base quaternion (zero norm)",
                    index: j.idx_q + 3,
                });
            }
        }
    }
    Ok(())
}

/// Placements `λMi` and `oMi` of every body for configuration q.
pub fn update_placements(model: &Model, data: &mut Data, q: &[f64]) -> Result<()> {
    check_state(model, q, None, None)?;
    placements_unchecked(model, data, q);
    Ok(())
}

pub(crate) fn placements_unchecked(model: &Model, data: &mut Data, q: &[f64]) {
    for (i, j) in model.joints.iter().enumerate() {
        let li = j.placement * j.kind.transform(&q[j.idx_q..j.idx_q + j.kind.nq()]);
        data.o_m_i[i] = match j.parent {
            Some(p) => data.o_m_i[p] * li,
            None => li,
        };
        data.li_m_i[i] = li;
    }
}

/// Placements, body twists and spatial accelerations (without gravity) for (q, v, a).
pub fn forward_kinematics(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
) -> Result<()> {
    check_state(model, q, Some(v), Some(a))?;
    forward_kinematics_unchecked(model, data, q, v, a);
    Ok(())
}

pub(crate) fn forward_kinematics_unchecked(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
) {
    placements_unchecked(model, data, q);
    for (i, j) in model.joints.iter().enumerate() {
        let nv = j.kind.nv();
        let vj = j.kind.motion(&v[j.idx_v..j.idx_v + nv]);
        let aj = j.kind.motion(&a[j.idx_v..j.idx_v + nv]);
        let li = &data.li_m_i[i];
        let (vp, ap) = match j.parent {
            Some(p) => (li.act_inv_motion(&data.v[p]), li.act_inv_motion(&data.a[p])),
            None => (Motion::zero(), Motion::zero()),
        };
        let vi = vp + vj;
        data.a[i] = ap + aj + vi.cross(&vj);
        data.v[i] = vi;
    }
}

/// World placements `oMf = oMi · iMf` of every frame (after the body placements are computed).
pub fn update_frame_placements(model: &Model, data: &mut Data) {
    data.sync_frames(model);
    for k in 0..model.frames.len() {
        data.o_m_f[k] = frame_placement_of(model, data, k);
    }
}

/// World placement of one frame from the current body placements.
pub fn frame_placement_of(model: &Model, data: &Data, frame: usize) -> Se3 {
    let f = &model.frames[frame];
    match f.parent {
        Some(b) => data.o_m_i[b] * f.placement,
        None => f.placement,
    }
}

/// The twist of a frame in its own (LOCAL) frame, from the body twists.
pub fn frame_velocity_local(model: &Model, data: &Data, frame: usize) -> Motion {
    let f = &model.frames[frame];
    match f.parent {
        Some(b) => f.placement.act_inv_motion(&data.v[b]),
        None => Motion::zero(),
    }
}

/// The spatial acceleration of a frame in its own (LOCAL) frame, from the body accelerations.
pub fn frame_acceleration_local(model: &Model, data: &Data, frame: usize) -> Motion {
    let f = &model.frames[frame];
    match f.parent {
        Some(b) => f.placement.act_inv_motion(&data.a[b]),
        None => Motion::zero(),
    }
}
