//! Joint models: the motion a joint allows, its configuration and tangent dimensions.
//!
//! Each joint's frame is its child body's frame. The joint transform `jMc(q)` maps the moved body into
//! the joint's rest frame; the body's placement in its parent is `λMi = jointPlacement · jMc(q)`.

use crate::spatial::{Motion, Se3};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// The kinds of joint the model supports.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum JointKind {
    /// Six-DoF free-flyer: q = [x, y, z, qx, qy, qz, qw], v = [v_lin; ω] in the body frame.
    FreeFlyer,
    /// Rotation by angle q about a unit `axis` of the joint frame (URDF revolute and continuous).
    Revolute {
        /// Unit rotation axis in the joint frame.
        axis: Vector3<f64>,
    },
    /// Translation by q along a unit `axis` of the joint frame.
    Prismatic {
        /// Unit translation axis in the joint frame.
        axis: Vector3<f64>,
    },
}

impl JointKind {
    /// Configuration dimension nq.
    pub fn nq(&self) -> usize {
        match self {
            JointKind::FreeFlyer => 7,
            _ => 1,
        }
    }

    /// Tangent dimension nv.
    pub fn nv(&self) -> usize {
        match self {
            JointKind::FreeFlyer => 6,
            _ => 1,
        }
    }

    /// The joint transform `jMc(q)` for this joint's slice of q.
    #[inline]
    pub fn transform(&self, q: &[f64]) -> Se3 {
        match self {
            JointKind::FreeFlyer => {
                let quat = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                    q[6], q[3], q[4], q[5],
                ));
                Se3::from_quaternion(&quat, Vector3::new(q[0], q[1], q[2]))
            }
            JointKind::Revolute { axis } => Se3::new(axis_angle(axis, q[0]), Vector3::zeros()),
            JointKind::Prismatic { axis } => Se3::new(Matrix3::identity(), axis * q[0]),
        }
    }

    /// The motion subspace column `S_k` (k < nv), in the child body frame.
    #[inline]
    pub fn subspace(&self, k: usize) -> Motion {
        match self {
            JointKind::FreeFlyer => {
                let mut m = Motion::zero();
                if k < 3 {
                    m.linear[k] = 1.0;
                } else {
                    m.angular[k - 3] = 1.0;
                }
                m
            }
            JointKind::Revolute { axis } => Motion::new(Vector3::zeros(), *axis),
            JointKind::Prismatic { axis } => Motion::new(*axis, Vector3::zeros()),
        }
    }

    /// The joint velocity `S v_j` for this joint's slice of v.
    #[inline]
    pub fn motion(&self, v: &[f64]) -> Motion {
        match self {
            JointKind::FreeFlyer => Motion::new(
                Vector3::new(v[0], v[1], v[2]),
                Vector3::new(v[3], v[4], v[5]),
            ),
            JointKind::Revolute { axis } => Motion::new(Vector3::zeros(), axis * v[0]),
            JointKind::Prismatic { axis } => Motion::new(axis * v[0], Vector3::zeros()),
        }
    }

    /// A short name of the kind, for reports.
    pub fn name(&self) -> &'static str {
        match self {
            JointKind::FreeFlyer => "free-flyer",
            JointKind::Revolute { .. } => "revolute",
            JointKind::Prismatic { .. } => "prismatic",
        }
    }
}

/// Rodrigues' rotation about a unit axis: `R = E + sin θ [a]× + (1 − cos θ)[a]×²`.
#[inline]
pub fn axis_angle(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    let ax = crate::spatial::skew(axis);
    Matrix3::identity() + ax * s + ax * ax * (1.0 - c)
}
