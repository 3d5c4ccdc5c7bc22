//! Frame Jacobians and their drift `J̇ v`. The reference frame is always named:
//! - [`ReferenceFrame::World`]: spatial velocity at the world origin, world axes;
//! - [`ReferenceFrame::Local`]: the frame's own twist in its own axes;
//! - [`ReferenceFrame::LocalWorldAligned`]: velocity of the frame origin and angular velocity, in
//!   world axes (the default of the controller: `[ṗ; ω] = J v`).

use crate::data::Data;
use crate::kinematics::{frame_acceleration_local, frame_placement_of, frame_velocity_local};
use crate::model::Model;
use crate::spatial::Motion;
use nalgebra::{Dim, Dyn, Matrix, Matrix6xX, StorageMut, Vector3, Vector6};

/// In which frame a Jacobian or a frame velocity/acceleration is expressed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReferenceFrame {
    /// World axes, at the world origin.
    World,
    /// The frame's own axes, at its origin.
    Local,
    /// World axes, at the frame's origin.
    LocalWorldAligned,
}

/// Writes the 6 × nv Jacobian of `frame` in `reference` into `out` (rows [linear; angular]).
/// Needs the WORLD joint Jacobian columns of [`compute_joint_jacobians`] (or any algorithm that fills
/// `data.j`: CRBA, [`crate::compute_all_terms`]).
pub fn frame_jacobian(
    model: &Model,
    data: &Data,
    frame: usize,
    reference: ReferenceFrame,
    out: &mut Matrix6xX<f64>,
) {
    // A slice memset: nalgebra's element-wise `fill` is several times slower here.
    out.as_mut_slice().fill(0.0);
    let Some(body) = model.frames[frame].parent else {
        return;
    };
    let o_m_f = frame_placement_of(model, data, frame);
    let p = o_m_f.translation;
    let r = o_m_f.rotation;
    let j = data.j.as_slice();
    let o = out.as_mut_slice();
    for &d in &model.supports[body] {
        let c = &j[6 * d..6 * d + 6];
        let lin = Vector3::new(c[0], c[1], c[2]);
        let ang = Vector3::new(c[3], c[4], c[5]);
        let (l, a) = match reference {
            ReferenceFrame::World => (lin, ang),
            ReferenceFrame::LocalWorldAligned => (lin - p.cross(&ang), ang),
            ReferenceFrame::Local => (r.tr_mul(&(lin - p.cross(&ang))), r.tr_mul(&ang)),
        };
        let dst = &mut o[6 * d..6 * d + 6];
        dst[..3].copy_from_slice(l.as_slice());
        dst[3..].copy_from_slice(a.as_slice());
    }
}

/// The 3 × nv Jacobian of a point rigidly attached to a frame, from the frame's
/// [`ReferenceFrame::LocalWorldAligned`] Jacobian `frame` and the point's offset `arm` from the
/// frame origin in world axes: the point moves at `ṗ + ω × arm`, so `J_p = J_lin − [arm]× J_ang`.
/// Writes the first three rows of `out` (3 × nv, or a view of three rows of a larger matrix) in
/// place, without allocating.
pub fn point_jacobian_from_frame<R: Dim, S: StorageMut<f64, R, Dyn>>(
    frame: &Matrix6xX<f64>,
    arm: &Vector3<f64>,
    out: &mut Matrix<f64, R, Dyn, S>,
) {
    for col in 0..frame.ncols() {
        let lin = Vector3::new(frame[(0, col)], frame[(1, col)], frame[(2, col)]);
        let ang = Vector3::new(frame[(3, col)], frame[(4, col)], frame[(5, col)]);
        let v = lin - arm.cross(&ang);
        out[(0, col)] = v.x;
        out[(1, col)] = v.y;
        out[(2, col)] = v.z;
    }
}

/// `J v` of a frame in `reference` (its velocity), from the body twists of forward kinematics.
pub fn frame_velocity(
    model: &Model,
    data: &Data,
    frame: usize,
    reference: ReferenceFrame,
) -> Motion {
    let v = frame_velocity_local(model, data, frame);
    express(model, data, frame, reference, &v)
}

fn express(
    model: &Model,
    data: &Data,
    frame: usize,
    reference: ReferenceFrame,
    local: &Motion,
) -> Motion {
    let m = frame_placement_of(model, data, frame);
    match reference {
        ReferenceFrame::Local => *local,
        ReferenceFrame::World => m.act_motion(local),
        ReferenceFrame::LocalWorldAligned => {
            Motion::new(m.rotation * local.linear, m.rotation * local.angular)
        }
    }
}

/// The drift `J̇ v` of a frame in `reference`: its acceleration when q̈ = 0. Needs forward kinematics
/// with a = 0 (`data.v`, `data.a`). For LOCAL and WORLD this is the spatial acceleration; for
/// LOCAL_WORLD_ALIGNED the classical one, `[R (a_lin + ω × v_lin); R a_ang]`, so that
/// `[p̈; ω̇] = J q̈ + J̇ v` holds exactly.
pub fn frame_drift(model: &Model, data: &Data, frame: usize, reference: ReferenceFrame) -> Motion {
    let a = frame_acceleration_local(model, data, frame);
    match reference {
        ReferenceFrame::LocalWorldAligned => {
            let v = frame_velocity_local(model, data, frame);
            let r = frame_placement_of(model, data, frame).rotation;
            Motion::new(r * (a.linear + v.angular.cross(&v.linear)), r * a.angular)
        }
        _ => express(model, data, frame, reference, &a),
    }
}

/// Classical acceleration `[p̈; ω̇]` (world axes) of a frame from `data.v` and `data.a`.
pub fn frame_classical_acceleration(model: &Model, data: &Data, frame: usize) -> Motion {
    frame_drift(model, data, frame, ReferenceFrame::LocalWorldAligned)
}

/// Fills the WORLD joint Jacobian columns `data.j` and the body placements for q.
pub fn compute_joint_jacobians(model: &Model, data: &mut Data, q: &[f64]) -> crate::Result<()> {
    crate::kinematics::update_placements(model, data, q)?;
    crate::crba::joint_jacobian_columns(model, data);
    Ok(())
}

/// The 6-vector of a WORLD-frame Jacobian column `d`.
pub fn joint_jacobian_column(data: &Data, d: usize) -> Vector6<f64> {
    data.j.column(d).into()
}
