//! The energy-based (Lagrange) formulation of the course, an independent cross-check of CRBA, RNEA
//! and the Coriolis matrix.
//!
//! - `K = ½ q̇ᵀ M q̇` with `M = Σ_i (m_i J_{v_i}ᵀ J_{v_i} + J_{ω_i}ᵀ I_{C_i} J_{ω_i})`, `J_{v_i}` the
//!   Jacobian of body i's centre of mass and `J_{ω_i}` of its angular velocity (world axes).
//! - `U = Σ_i −m_i gᵀ p_{C_i}`, `G = ∂U/∂q = −Σ_i J_{v_i}ᵀ m_i g`.
//! - Christoffel symbols `b_ijk = ½ (m_ijk + m_ikj − m_jki)`, `m_ijk = ∂m_ij/∂q_k`, and
//!   `V(q, q̇) = B(q)[q̇q̇] + C(q)[q̇²]` with `B` holding `2 b_i,jk` (j < k) and `C` holding `b_i,jj`.
//!
//! `∂M/∂q_k` is exact, from `∂J_j/∂q_k = J_k × J_j` (k an ancestor of j, WORLD columns) and
//! `∂Y_i/∂q_k = (J_k ×*) Y_i − Y_i (J_k ×)` for the world spatial inertia `Y_i`. The Christoffel
//! symbols need Euclidean coordinates: they are defined for fixed-base models (no free-flyer).

use crate::data::Data;
use crate::error::{Error, Result};
use crate::model::Model;
use crate::spatial::Motion;
use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Vector3};

fn world_columns(model: &Model, data: &mut Data, q: &[f64]) -> Result<()> {
    crate::jacobian::compute_joint_jacobians(model, data, q)
}

/// Body i's CoM linear Jacobian (3 × nv) and angular Jacobian (3 × nv), world axes.
fn body_jacobians(model: &Model, data: &Data, i: usize) -> (DMatrix<f64>, DMatrix<f64>) {
    let nv = model.nv;
    let c = data.o_m_i[i].act_point(&model.joints[i].inertia.lever);
    let mut jv = DMatrix::zeros(3, nv);
    let mut jw = DMatrix::zeros(3, nv);
    for &d in &model.supports[i] {
        let col = data.j.column(d);
        let lin = Vector3::new(col[0], col[1], col[2]);
        let ang = Vector3::new(col[3], col[4], col[5]);
        let v = lin - c.cross(&ang);
        for r in 0..3 {
            jv[(r, d)] = v[r];
            jw[(r, d)] = ang[r];
        }
    }
    (jv, jw)
}

/// `M = Σ_i (m_i J_{v_i}ᵀ J_{v_i} + J_{ω_i}ᵀ I_{C_i} J_{ω_i})`.
pub fn mass_matrix(model: &Model, data: &mut Data, q: &[f64]) -> Result<DMatrix<f64>> {
    world_columns(model, data, q)?;
    let mut m = DMatrix::zeros(model.nv, model.nv);
    for (i, j) in model.joints.iter().enumerate() {
        let (jv, jw) = body_jacobians(model, data, i);
        let r = data.o_m_i[i].rotation;
        let ic: Matrix3<f64> = r * j.inertia.rotational * r.transpose();
        let ic = DMatrix::from_column_slice(3, 3, ic.as_slice());
        m += jv.tr_mul(&jv) * j.inertia.mass + jw.tr_mul(&(ic * &jw));
    }
    Ok(m)
}

/// `G = −Σ_i J_{v_i}ᵀ m_i g`.
pub fn gravity_vector(model: &Model, data: &mut Data, q: &[f64]) -> Result<DVector<f64>> {
    world_columns(model, data, q)?;
    let g = DVector::from_column_slice(model.gravity.as_slice());
    let mut out = DVector::zeros(model.nv);
    for (i, j) in model.joints.iter().enumerate() {
        let (jv, _) = body_jacobians(model, data, i);
        out -= jv.tr_mul(&g) * j.inertia.mass;
    }
    Ok(out)
}

/// `∂M/∂q_k` for every k (a vector of nv matrices), exact. Fixed-base models only.
pub fn mass_matrix_derivatives(
    model: &Model,
    data: &mut Data,
    q: &[f64],
) -> Result<Vec<DMatrix<f64>>> {
    if model.has_free_flyer() {
        return Err(Error::UnsupportedJoint {
            joint: "root_joint".into(),
            kind: "free-flyer (Christoffel symbols need Euclidean coordinates)".into(),
        });
    }
    world_columns(model, data, q)?;
    let nv = model.nv;
    let col = |d: usize| Motion::from_vector(&data.j.column(d).into());
    let mut dm = vec![DMatrix::zeros(nv, nv); nv];
    for (i, j) in model.joints.iter().enumerate() {
        let y: Matrix6<f64> = j.inertia.transformed(&data.o_m_i[i]).to_matrix();
        let support = &model.supports[i];
        for &k in support {
            let sk = col(k);
            let dy = sk.cross_force_matrix() * y - y * sk.cross_matrix();
            for &a in support {
                for &b in support {
                    let ja = col(a).to_vector();
                    let jb = col(b).to_vector();
                    // ∂J_a/∂q_k = J_k × J_a when k precedes a on the path (k < a), else 0.
                    let dja = if k < a {
                        sk.cross(&col(a)).to_vector()
                    } else {
                        nalgebra::Vector6::zeros()
                    };
                    let djb = if k < b {
                        sk.cross(&col(b)).to_vector()
                    } else {
                        nalgebra::Vector6::zeros()
                    };
                    dm[k][(a, b)] += dja.dot(&(y * jb)) + ja.dot(&(dy * jb)) + ja.dot(&(y * djb));
                }
            }
        }
    }
    Ok(dm)
}

/// Christoffel symbols of the first kind `b_ijk = ½ (m_ijk + m_ikj − m_jki)`.
#[derive(Clone, Debug)]
pub struct Christoffel {
    n: usize,
    b: Vec<f64>,
}

impl Christoffel {
    /// From the derivatives `∂M/∂q_k`.
    pub fn from_derivatives(dm: &[DMatrix<f64>]) -> Christoffel {
        let n = dm.len();
        let mut b = vec![0.0; n * n * n];
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    b[(i * n + j) * n + k] = 0.5 * (dm[k][(i, j)] + dm[j][(i, k)] - dm[i][(j, k)]);
                }
            }
        }
        Christoffel { n, b }
    }

    /// For configuration q of a fixed-base model.
    pub fn compute(model: &Model, data: &mut Data, q: &[f64]) -> Result<Christoffel> {
        Ok(Self::from_derivatives(&mass_matrix_derivatives(
            model, data, q,
        )?))
    }

    /// `b_ijk`.
    pub fn get(&self, i: usize, j: usize, k: usize) -> f64 {
        self.b[(i * self.n + j) * self.n + k]
    }

    /// The course's `B(q)`: n × n(n−1)/2, column (j, k) for j < k holds `2 b_i,jk` (multiplies `q̇_j q̇_k`).
    pub fn coriolis_b(&self) -> DMatrix<f64> {
        let n = self.n;
        let mut out = DMatrix::zeros(n, n * (n - 1) / 2);
        let mut c = 0;
        for j in 0..n {
            for k in j + 1..n {
                for i in 0..n {
                    out[(i, c)] = 2.0 * self.get(i, j, k);
                }
                c += 1;
            }
        }
        out
    }

    /// The course's `C(q)`: n × n, `C_ij = b_i,jj` (multiplies `q̇_j²`).
    pub fn centrifugal_c(&self) -> DMatrix<f64> {
        DMatrix::from_fn(self.n, self.n, |i, j| self.get(i, j, j))
    }

    /// `V(q, q̇) = B(q)[q̇q̇] + C(q)[q̇²]`, the centrifugal and Coriolis vector.
    pub fn v(&self, qd: &[f64]) -> DVector<f64> {
        let n = self.n;
        let mut prods = Vec::with_capacity(n * (n - 1) / 2);
        for j in 0..n {
            for k in j + 1..n {
                prods.push(qd[j] * qd[k]);
            }
        }
        let squares = DVector::from_fn(n, |j, _| qd[j] * qd[j]);
        self.coriolis_b() * DVector::from_vec(prods) + self.centrifugal_c() * squares
    }

    /// The Coriolis matrix in the Christoffel form, `C(q, q̇)_ij = Σ_k b_ijk q̇_k` (Ṁ − 2C skew).
    pub fn coriolis_matrix(&self, qd: &[f64]) -> DMatrix<f64> {
        let n = self.n;
        DMatrix::from_fn(n, n, |i, j| (0..n).map(|k| self.get(i, j, k) * qd[k]).sum())
    }
}
