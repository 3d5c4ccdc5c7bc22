//! `wbc ellipsoids`: the 2R arm's velocity and force ellipsoids across its workspace, as a Rerun
//! recording — the course's kinematics–statics duality as a picture. The velocity ellipsoid (blue)
//! has semi-axes `√λ_i` of `J Jᵀ`; the force ellipsoid (red) has the same axes and semi-axes
//! `1/√λ_i`; both flatten and stretch as the elbow straightens (q₂ → 0, det J = l₁ l₂ sin q₂ → 0).

use super::{rerun_error, RecordError};
use dynamics::statics;
use dynamics::{Data, Model};

/// Writes the sweep of `steps` elbow angles from 2.6 rad down to 0.05 rad of the course's 2R arm
/// (`model`, with frames `ee` and `link2`) to `path`.
pub fn record_2r_ellipsoids(model: &Model, path: &str, steps: usize) -> Result<(), RecordError> {
    let mut data = Data::new(model);
    let ee = model.frame_id("ee")?;
    let elbow = model.frame_id("link2")?;
    std::fs::File::create(path).map_err(|e| RecordError::Unwritable {
        path: path.to_string(),
        reason: e.to_string(),
    })?;
    let rec = rerun::RecordingStreamBuilder::new("wbc_ellipsoids")
        .save(path)
        .map_err(|e| rerun_error(path, e))?;
    let log = |r: Result<(), rerun::RecordingStreamError>| r.map_err(|e| rerun_error(path, e));
    log(rec.log_static("world", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP()))?;
    for k in 0..steps {
        let q2 = 2.6 - (2.6 - 0.05) * k as f64 / (steps.max(2) - 1) as f64;
        let q = [0.4, q2];
        rec.set_time_sequence("step", k as i64);
        dynamics::compute_joint_jacobians(model, &mut data, &q)?;
        let j6 = statics::frame_jacobian_lwa(model, &data, ee);
        let j = j6.rows(0, 2).into_owned();
        let e = statics::ellipsoids(&j);
        let p_ee = dynamics::kinematics::frame_placement_of(model, &data, ee).translation;
        let p_el = dynamics::kinematics::frame_placement_of(model, &data, elbow).translation;
        let strip = vec![
            [0.0f32, 0.0, 0.0],
            [p_el.x as f32, p_el.y as f32, 0.0],
            [p_ee.x as f32, p_ee.y as f32, 0.0],
        ];
        log(rec.log(
            "world/arm",
            &rerun::LineStrips3D::new([strip]).with_radii([0.02]),
        ))?;
        // Principal axis angle in the plane (eigenvector of the first semi-axis).
        let angle = e.axes[(1, 0)].atan2(e.axes[(0, 0)]);
        let quat = nalgebra::UnitQuaternion::from_euler_angles(0.0, 0.0, angle);
        let rq = rerun::Quaternion::from_xyzw([
            quat.i as f32,
            quat.j as f32,
            quat.k as f32,
            quat.w as f32,
        ]);
        let c = [p_ee.x as f32, p_ee.y as f32, 0.0];
        let (v0, v1) = (
            e.velocity_semi_axes[0] as f32 * 0.3,
            e.velocity_semi_axes[1] as f32 * 0.3,
        );
        let (f0, f1) = (
            (e.force_semi_axes[0] as f32 * 0.3).min(3.0),
            (e.force_semi_axes[1] as f32 * 0.3).min(3.0),
        );
        log(rec.log(
            "world/velocity_ellipsoid",
            &rerun::Ellipsoids3D::from_centers_and_half_sizes([c], [[v0, v1, 0.005]])
                .with_quaternions([rq])
                .with_colors([rerun::Color::from_rgb(40, 90, 255)]),
        ))?;
        log(rec.log(
            "world/force_ellipsoid",
            &rerun::Ellipsoids3D::from_centers_and_half_sizes([c], [[f0, f1, 0.005]])
                .with_quaternions([rq])
                .with_colors([rerun::Color::from_rgb(230, 40, 40)]),
        ))?;
        log(rec.log(
            "plots/manipulability",
            &rerun::Scalars::single(e.manipulability),
        ))?;
        log(rec.log("plots/det_J", &rerun::Scalars::single(j.determinant())))?;
        log(rec.log("plots/elbow_q2", &rerun::Scalars::single(q2)))?;
    }
    rec.flush_blocking().map_err(|e| rerun_error(path, e))?;
    Ok(())
}
