//! Shared helpers for the integration tests: paths to the test data and a generator of random
//! kinematic trees written as URDF (so that the parser is exercised too).

use dynamics::Data;
use nalgebra::Vector3;
use std::fmt::Write;
use std::path::PathBuf;
use wbc::Controller;

/// The folder of the copied Pinocchio conformance files.
pub fn conformance_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/conformance")
}

/// One link of a random tree.
#[derive(Clone, Debug)]
pub struct RandomLink {
    /// Index of the parent link (< own index).
    pub parent: usize,
    /// 0 revolute, 1 continuous, 2 prismatic, 3 fixed.
    pub joint_type: u8,
    /// Joint axis (any non-zero direction).
    pub axis: [f64; 3],
    /// Joint origin xyz.
    pub xyz: [f64; 3],
    /// Joint origin rpy.
    pub rpy: [f64; 3],
    /// Link mass (> 0).
    pub mass: f64,
    /// Second moments of the mass distribution along the principal axes (> 0); the inertia
    /// `diag(sy+sz, sx+sz, sx+sy)` then satisfies the triangle inequality.
    pub second_moments: [f64; 3],
    /// Rotation (rpy) of the principal axes.
    pub inertia_rpy: [f64; 3],
    /// Centre of mass.
    pub com: [f64; 3],
}

/// Writes a random tree as URDF. Link 0 is the root; joint k connects `links[k].parent` to link k.
pub fn random_tree_urdf(links: &[RandomLink]) -> String {
    let mut s = String::from("<robot name=\"random\">\n");
    for (k, l) in links.iter().enumerate() {
        let [sx, sy, sz] = l.second_moments;
        let _ = writeln!(
            s,
            "<link name=\"l{k}\"><inertial><origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/><mass value=\"{}\"/>\
             <inertia ixx=\"{}\" ixy=\"0\" ixz=\"0\" iyy=\"{}\" iyz=\"0\" izz=\"{}\"/></inertial></link>",
            l.com[0], l.com[1], l.com[2], l.inertia_rpy[0], l.inertia_rpy[1], l.inertia_rpy[2], l.mass,
            sy + sz, sx + sz, sx + sy
        );
        if k > 0 {
            let ty = ["revolute", "continuous", "prismatic", "fixed"][l.joint_type as usize % 4];
            let _ = writeln!(
                s,
                "<joint name=\"j{k}\" type=\"{ty}\"><parent link=\"l{}\"/><child link=\"l{k}\"/>\
                 <origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/><axis xyz=\"{} {} {}\"/>\
                 <limit lower=\"-2\" upper=\"2\" effort=\"50\" velocity=\"5\"/></joint>",
                l.parent,
                l.xyz[0],
                l.xyz[1],
                l.xyz[2],
                l.rpy[0],
                l.rpy[1],
                l.rpy[2],
                l.axis[0],
                l.axis[1],
                l.axis[2]
            );
        }
    }
    s.push_str("</robot>\n");
    s
}

/// proptest strategies for random trees.
pub mod strategies {
    use super::RandomLink;
    use proptest::prelude::*;

    fn v3(r: f64) -> impl Strategy<Value = [f64; 3]> {
        [-r..r, -r..r, -r..r]
    }

    fn axis() -> impl Strategy<Value = [f64; 3]> {
        v3(1.0).prop_filter("non-zero axis", |a| {
            a.iter().map(|x| x * x).sum::<f64>() > 0.05
        })
    }

    /// A random link whose parent is among the first `k` links.
    pub fn link(k: usize) -> impl Strategy<Value = RandomLink> {
        (
            0..k,
            0u8..4,
            axis(),
            v3(0.4),
            v3(3.2),
            0.1f64..5.0,
            [0.001f64..0.2, 0.001f64..0.2, 0.001f64..0.2],
            v3(3.2),
            v3(0.2),
        )
            .prop_map(
                |(parent, joint_type, axis, xyz, rpy, mass, second_moments, inertia_rpy, com)| {
                    RandomLink {
                        parent,
                        joint_type,
                        axis,
                        xyz,
                        rpy,
                        mass,
                        second_moments,
                        inertia_rpy,
                        com,
                    }
                },
            )
    }

    /// A random tree of 2 to `max` links (the root first); depth and branching follow from the
    /// random parents.
    pub fn tree(max: usize) -> impl Strategy<Value = Vec<RandomLink>> {
        (2..=max).prop_flat_map(|n| {
            let links: Vec<_> = (0..n).map(|k| link(k.max(1)).boxed()).collect();
            links
        })
    }
}

/// Checks every constraint of the controller's last tick at (q, v) on its command, from the
/// dynamics recomputed here: the dynamics rows to 1e-6 relative, contact accelerations to 1e-6,
/// every friction cone, normal-force bound and torque limit to 1e-7.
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
        // Contact acceleration rows: J q̈ + J̇ v + k_d J v = 0.
        let drift = dynamics::frame_drift(
            model,
            &data,
            c.frame,
            dynamics::ReferenceFrame::LocalWorldAligned,
        )
        .to_vector();
        let vel = dynamics::frame_velocity(
            model,
            &data,
            c.frame,
            dynamics::ReferenceFrame::LocalWorldAligned,
        )
        .to_vector();
        let acc = &jac * &cmd.qdd + drift + vel * c.kd;
        for r in 0..c.n_motion_rows() {
            if acc[r].abs() > 1e-6 * (1.0 + drift.amax()) {
                return Err(format!(
                    "contact {} acceleration row {r}: {:e}",
                    c.name, acc[r]
                ));
            }
        }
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
            if ft > c.mu * fnorm + 1e-7 * scale {
                return Err(format!(
                    "{} point {pk}: friction cone violated {ft} > {} · {fnorm}",
                    c.name, c.mu
                ));
            }
            let fmax = c.max_normal_force(pk);
            if fnorm > fmax + 1e-7 * scale || fnorm < c.fmin * c.ramp.scale - 1e-7 * scale {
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
    Ok(())
}
