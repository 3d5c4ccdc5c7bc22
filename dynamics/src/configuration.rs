//! The configuration space: `q ⊕ v` (integrate), `q₁ ⊖ q₀` (difference), neutral and random
//! configurations, normalisation. The free-flyer lives on SE(3): `M' = M · exp6(v)`, v in the body
//! frame (Pinocchio's convention); 1-DoF joints are Euclidean.

use crate::error::{check_vector, Error, Result};
use crate::joint::JointKind;
use crate::model::Model;
use crate::spatial::{exp6, log6, Motion, Se3};
use nalgebra::{DVector, Quaternion, UnitQuaternion, Vector3};
use rand::Rng;

fn ff_placement(q: &[f64]) -> Se3 {
    JointKind::FreeFlyer.transform(q)
}

fn write_ff(m: &Se3, out: &mut [f64]) {
    let quat = m.quaternion();
    out[0..3].copy_from_slice(m.translation.as_slice());
    out[3] = quat.i;
    out[4] = quat.j;
    out[5] = quat.k;
    out[6] = quat.w;
}

/// `q ⊕ v`: the configuration reached from `q` by following velocity `v` for unit time.
pub fn integrate(model: &Model, q: &[f64], v: &[f64], out: &mut [f64]) -> Result<()> {
    check_vector("q", q, model.nq)?;
    check_vector("v", v, model.nv)?;
    if out.len() != model.nq {
        return Err(Error::Dimension {
            what: "output q",
            expected: model.nq,
            got: out.len(),
        });
    }
    for j in &model.joints {
        let (iq, iv) = (j.idx_q, j.idx_v);
        match j.kind {
            JointKind::FreeFlyer => {
                let m = ff_placement(&q[iq..iq + 7]);
                let nu = Motion::new(
                    Vector3::new(v[iv], v[iv + 1], v[iv + 2]),
                    Vector3::new(v[iv + 3], v[iv + 4], v[iv + 5]),
                );
                write_ff(&(m * exp6(&nu)), &mut out[iq..iq + 7]);
            }
            _ => out[iq] = q[iq] + v[iv],
        }
    }
    Ok(())
}

/// `q₁ ⊖ q₀`: the velocity that takes `q0` to `q1` in unit time (`integrate(q0, difference(q0, q1)) = q1`).
pub fn difference(model: &Model, q0: &[f64], q1: &[f64], out: &mut [f64]) -> Result<()> {
    check_vector("q0", q0, model.nq)?;
    check_vector("q1", q1, model.nq)?;
    if out.len() != model.nv {
        return Err(Error::Dimension {
            what: "output v",
            expected: model.nv,
            got: out.len(),
        });
    }
    for j in &model.joints {
        let (iq, iv) = (j.idx_q, j.idx_v);
        match j.kind {
            JointKind::FreeFlyer => {
                let m0 = ff_placement(&q0[iq..iq + 7]);
                let m1 = ff_placement(&q1[iq..iq + 7]);
                let nu = log6(&(m0.inverse() * m1));
                out[iv..iv + 3].copy_from_slice(nu.linear.as_slice());
                out[iv + 3..iv + 6].copy_from_slice(nu.angular.as_slice());
            }
            _ => out[iv] = q1[iq] - q0[iq],
        }
    }
    Ok(())
}

/// The neutral configuration: joints at 0, the free-flyer at the identity.
pub fn neutral(model: &Model) -> DVector<f64> {
    let mut q = DVector::zeros(model.nq);
    for j in &model.joints {
        if j.kind == JointKind::FreeFlyer {
            q[j.idx_q + 6] = 1.0;
        }
    }
    q
}

/// A random configuration: each joint uniform within its limits (`[−π, π]` where a limit is
/// infinite), the free-flyer uniform in `[−1, 1]³` with a uniformly random orientation.
pub fn random_configuration<R: Rng>(model: &Model, rng: &mut R) -> DVector<f64> {
    let mut q = DVector::zeros(model.nq);
    for j in &model.joints {
        let iq = j.idx_q;
        match j.kind {
            JointKind::FreeFlyer => {
                for k in 0..3 {
                    q[iq + k] = rng.random_range(-1.0..1.0);
                }
                // Shoemake's uniform unit quaternion.
                let (u1, u2, u3): (f64, f64, f64) = (rng.random(), rng.random(), rng.random());
                let tau = std::f64::consts::TAU;
                let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
                q[iq + 3] = a * (tau * u2).sin();
                q[iq + 4] = a * (tau * u2).cos();
                q[iq + 5] = b * (tau * u3).sin();
                q[iq + 6] = b * (tau * u3).cos();
            }
            _ => {
                let pi = std::f64::consts::PI;
                let lo = if j.lower.is_finite() { j.lower } else { -pi };
                let hi = if j.upper.is_finite() { j.upper } else { pi };
                q[iq] = if hi > lo {
                    rng.random_range(lo..hi)
                } else {
                    lo
                };
            }
        }
    }
    q
}

/// Normalises the free-flyer quaternion in place. Fails on a zero or non-finite quaternion.
pub fn normalize(model: &Model, q: &mut [f64]) -> Result<()> {
    check_vector("q", q, model.nq)?;
    for j in &model.joints {
        if j.kind == JointKind::FreeFlyer {
            let iq = j.idx_q + 3;
            let n = (q[iq..iq + 4].iter().map(|x| x * x).sum::<f64>()).sqrt();
            if n < 1e-12 {
                return Err(Error::NonFinite {
                    what: "base quaternion (zero norm)",
                    index: iq,
                });
            }
            q[iq..iq + 4].iter_mut().for_each(|x| *x /= n);
        }
    }
    Ok(())
}

/// Writes a free-flyer base pose (world position and orientation) into `q`.
pub fn set_base_pose(model: &Model, q: &mut [f64], pose: &Se3) {
    if let Some(j) = model
        .joints
        .first()
        .filter(|j| j.kind == JointKind::FreeFlyer)
    {
        write_ff(pose, &mut q[j.idx_q..j.idx_q + 7]);
    }
}

/// The base orientation quaternion `[qx, qy, qz, qw]` of q as a unit quaternion.
pub fn base_quaternion(q: &[f64]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(q[6], q[3], q[4], q[5]))
}
