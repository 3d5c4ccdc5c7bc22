//! Shared helpers of the cross-crate tests: the constraint oracle of a controller tick.

use dynamics::Data;
use nalgebra::Vector3;
use wbc::Controller;

/// Checks every constraint of the controller's last tick at (q, v) on its command, from the
/// dynamics recomputed here: the dynamics rows to 1e-6 relative, contact accelerations to 1e-6,
/// every friction cone, normal-force bound and torque limit to 1e-7, and (with joint limits on)
/// every actuated joint's acceleration within its viable bounds to 1e-7.
pub fn check_constraints(ctrl: &Controller, q: &[f64], v: &[f64]) -> Result<(), String> {
    let model = ctrl.model();
    let cmd = ctrl.command();
    let mut data = Data::new(model);
    dynamics::compute_all_terms(model, &mut data, q, v).unwrap();
    // Dynamics rows: M q̈ + nle = Sᵀτ + Σ J_pᵀ f_p.
    let mut rhs = data.nle.clone();
    rhs += &data.mass_matrix * &cmd.qdd;
    let off = model.actuated_offset();
    for i in 0..model.n_actuated() {
        rhs[off + i] -= cmd.tau[i];
    }
    let mut k = 0;
    let mut jac = nalgebra::Matrix6xX::zeros(model.nv);
    for c in ctrl.contacts() {
        dynamics::frame_jacobian(
            model,
            &data,
            c.frame,
            dynamics::ReferenceFrame::LocalWorldAligned,
            &mut jac,
        );
        let m = dynamics::kinematics::frame_placement_of(model, &data, c.frame);
        check_contact_motion(c, model, &data, &jac, &cmd.qdd)?;
        let (n, _, _) = c.normal_and_tangents(model, &data);
        for (pk, p) in c.local_points().iter().enumerate() {
            let f = cmd.forces[k];
            let r = m.rotation * p;
            for col in 0..model.nv {
                let lin = Vector3::new(jac[(0, col)], jac[(1, col)], jac[(2, col)]);
                let ang = Vector3::new(jac[(3, col)], jac[(4, col)], jac[(5, col)]);
                rhs[col] -= (lin - r.cross(&ang)).dot(&f);
            }
            let fnorm = f.dot(&n);
            let ft = (f - n * fnorm).norm();
            let scale = 1.0 + f.norm();
            // The cone's apex sits at the minimum normal force: ‖f_t‖ ≤ μ (f_n − f_min).
            let fmin = if c.is_lifted(pk) {
                0.0
            } else {
                c.fmin * c.ramp.scale
            };
            if ft > c.mu * (fnorm - fmin) + 1e-7 * scale {
                return Err(format!(
                    "{} point {pk}: friction cone violated {ft} > {} · ({fnorm} − {fmin})",
                    c.name, c.mu
                ));
            }
            // A lifted point of a rolling sole carries nothing.
            let fmax = if c.is_lifted(pk) {
                0.0
            } else {
                c.max_normal_force(pk)
            };
            if fnorm > fmax + 1e-7 * scale || fnorm < fmin - 1e-7 * scale {
                return Err(format!(
                    "{} point {pk}: normal force {fnorm} outside bounds",
                    c.name
                ));
            }
            k += 1;
        }
    }
    let scale = data.nle.amax().max(1.0);
    if rhs.amax() > 1e-6 * scale {
        return Err(format!(
            "dynamics rows residual {:e} (scale {scale})",
            rhs.amax()
        ));
    }
    for (i, t) in cmd.tau.iter().enumerate() {
        if t.abs() > ctrl.torque_limits()[i] * (1.0 + 1e-7) {
            return Err(format!("torque {i} = {t} above its limit"));
        }
    }
    check_joint_bounds(ctrl, q, v)
}

/// The motion rows of contact `c` at the command's q̈ (its frame Jacobian `jac`, LOCAL_WORLD_ALIGNED,
/// in `data`'s state) to 1e-6 (1 + ‖J̇v‖∞): flat, `J q̈ + J̇ v + k_d J v − k_p e = 0` with `e` the
/// frame's error from the placement the contact holds; rolling on an edge or a corner, the pivot's
/// acceleration `a + α × r + ω × (ω × r)`, velocity `v + ω × r` and error from its place at contact
/// (world arm r), and the rotation rows `α + k_d ω − k_p e_R` along the held axes only.
fn check_contact_motion(
    c: &tasks::Contact,
    model: &dynamics::Model,
    data: &Data,
    jac: &nalgebra::Matrix6xX<f64>,
    qdd: &nalgebra::DVector<f64>,
) -> Result<(), String> {
    use tasks::support::Support;
    let lwa = dynamics::ReferenceFrame::LocalWorldAligned;
    let m = dynamics::kinematics::frame_placement_of(model, data, c.frame);
    let drift = dynamics::frame_drift(model, data, c.frame, lwa).to_vector();
    let vel = dynamics::frame_velocity(model, data, c.frame, lwa).to_vector();
    let (_, t1, t2) = c.normal_and_tangents(model, data);
    let tol = 1e-6 * (1.0 + drift.amax());
    let (p0, r0) = c.reference.unwrap_or((m.translation, m.rotation));
    let ep = p0 - m.translation;
    let er = -dynamics::spatial::log3(&(m.rotation * r0.transpose()));
    let acc = jac * qdd + drift;
    let lin = |v: &nalgebra::Vector6<f64>| Vector3::new(v[0], v[1], v[2]);
    let ang = |v: &nalgebra::Vector6<f64>| Vector3::new(v[3], v[4], v[5]);
    let (alpha, omega) = (ang(&acc), ang(&vel));
    let rot = alpha + omega * c.kd - er * c.kp;
    let (trans, free) = match c.support() {
        Support::Flat => (lin(&acc) + lin(&vel) * c.kd - ep * c.kp, vec![]),
        Support::Edge { pivot, .. } | Support::Corner { pivot } => {
            let r = m.rotation * pivot;
            let a = lin(&acc) + alpha.cross(&r) + omega.cross(&omega.cross(&r));
            let v = lin(&vel) + omega.cross(&r);
            let e = p0 + r0 * pivot - (m.translation + r);
            let free = match c.support() {
                Support::Edge { axis, .. } => vec![m.rotation * axis],
                _ => vec![t1, t2],
            };
            (a + v * c.kd - e * c.kp, free)
        }
    };
    let held = free.iter().fold(rot, |h, a| h - a * a.dot(&rot));
    let residual = [trans.x, trans.y, trans.z, held.x, held.y, held.z];
    for (r, res) in residual.iter().enumerate().take(c.n_motion_rows()) {
        if res.abs() > tol {
            return Err(format!(
                "contact {} acceleration row {r} ({:?}): {res:e}",
                c.name,
                c.support()
            ));
        }
    }
    Ok(())
}

/// With joint limits on, every actuated joint's acceleration within its viable bounds to 1e-7.
fn check_joint_bounds(ctrl: &Controller, q: &[f64], v: &[f64]) -> Result<(), String> {
    if !ctrl.settings.joint_limits {
        return Ok(());
    }
    let model = ctrl.model();
    let cmd = ctrl.command();
    let off = model.actuated_offset();
    let na = model.n_actuated();
    let (mut lo, mut hi) = (vec![0.0; na], vec![0.0; na]);
    tasks::JointBounds {
        dt: ctrl.settings.dt,
        max_acceleration: ctrl.settings.joint_max_acceleration,
    }
    .fill(model, q, v, &mut lo, &mut hi);
    for i in 0..na {
        let a = cmd.qdd[off + i];
        let tol = |b: f64| 1e-7 * b.abs().max(1.0);
        if a > hi[i] + tol(hi[i]) || a < lo[i] - tol(lo[i]) {
            return Err(format!(
                "joint {i} acceleration {a} outside [{}, {}]",
                lo[i], hi[i]
            ));
        }
    }
    Ok(())
}
