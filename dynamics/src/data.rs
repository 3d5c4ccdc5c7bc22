//! The mutable workspace of the algorithms (Pinocchio's `Data`): allocated once per model, reused by
//! every call, so that no algorithm allocates.

use crate::model::Model;
use crate::spatial::{Force, Motion, Se3, WorldInertia};
use nalgebra::{DMatrix, DVector, Matrix3xX, Matrix6, Matrix6xX, Vector3, Vector6};

/// Results and scratch space of every algorithm, sized for one [`Model`].
#[derive(Clone, Debug)]
pub struct Data {
    /// `λMi`: placement of body i in its parent (joint placement × joint transform).
    pub li_m_i: Vec<Se3>,
    /// `oMi`: placement of body i in the world.
    pub o_m_i: Vec<Se3>,
    /// `oMf`: placement of every frame in the world ([`crate::update_frame_placements`]).
    pub o_m_f: Vec<Se3>,
    /// Body twists, body frame.
    pub v: Vec<Motion>,
    /// Body spatial accelerations, body frame, without gravity.
    pub a: Vec<Motion>,
    /// Body spatial accelerations with the gravity offset `a_0 = −g` (RNEA).
    pub a_gf: Vec<Motion>,
    /// Body wrenches of RNEA, body frame.
    pub f: Vec<Force>,
    /// Composite rigid-body inertias in world axes at the world origin (CRBA, centroidal).
    pub o_ycrb: Vec<WorldInertia>,
    /// Joint Jacobian columns in the WORLD frame (6 × nv): `J_k = oMi · S_k`.
    pub j: Matrix6xX<f64>,
    /// Time derivative of `j` along the motion (6 × nv), for the Coriolis matrix.
    pub dj: Matrix6xX<f64>,
    /// Joint-space inertia matrix M(q) (CRBA; both triangles filled).
    pub mass_matrix: DMatrix<f64>,
    /// Coriolis matrix C(q, v) with Ṁ − 2C skew-symmetric.
    pub coriolis: DMatrix<f64>,
    /// Nonlinear effects `C(q, v) v + g(q)`.
    pub nle: DVector<f64>,
    /// Generalised gravity `g(q)`.
    pub gravity: DVector<f64>,
    /// Generalised forces of RNEA.
    pub tau: DVector<f64>,
    /// Accelerations of ABA.
    pub ddq: DVector<f64>,
    /// Centre of mass, world.
    pub com: Vector3<f64>,
    /// CoM velocity, world.
    pub vcom: Vector3<f64>,
    /// CoM acceleration, world (with the given a; the CoM drift when a = 0).
    pub acom: Vector3<f64>,
    /// CoM Jacobian (3 × nv).
    pub jcom: Matrix3xX<f64>,
    /// Subtree masses.
    pub subtree_mass: Vec<f64>,
    /// Subtree first mass moments `Σ m c` (world).
    pub subtree_mc: Vec<Vector3<f64>>,
    /// Centroidal momentum matrix `A_g` (6 × nv), [linear; angular] about the CoM, world axes.
    pub ag: Matrix6xX<f64>,
    /// Centroidal momentum `h_g = A_g v`.
    pub hg: Force,
    /// Centroidal momentum drift `Ȧ_g v`.
    pub dhg: Force,
    // ABA workspace
    pub(crate) ia: Vec<Matrix6<f64>>,
    pub(crate) pa: Vec<Vector6<f64>>,
    pub(crate) u_col: Vec<Vector6<f64>>,
    pub(crate) d_inv: Vec<f64>,
    pub(crate) u_bias: Vec<f64>,
    pub(crate) c: Vec<Motion>,
    pub(crate) tmp6: Matrix6xX<f64>,
    pub(crate) zero_nv: DVector<f64>,
}

impl Data {
    /// Allocates the workspace for `model`.
    pub fn new(model: &Model) -> Data {
        let n = model.njoints();
        let nv = model.nv;
        Data {
            li_m_i: vec![Se3::identity(); n],
            o_m_i: vec![Se3::identity(); n],
            o_m_f: vec![Se3::identity(); model.frames.len()],
            v: vec![Motion::zero(); n],
            a: vec![Motion::zero(); n],
            a_gf: vec![Motion::zero(); n],
            f: vec![Force::zero(); n],
            o_ycrb: vec![WorldInertia::default(); n],
            j: Matrix6xX::zeros(nv),
            dj: Matrix6xX::zeros(nv),
            mass_matrix: DMatrix::zeros(nv, nv),
            coriolis: DMatrix::zeros(nv, nv),
            nle: DVector::zeros(nv),
            gravity: DVector::zeros(nv),
            tau: DVector::zeros(nv),
            ddq: DVector::zeros(nv),
            com: Vector3::zeros(),
            vcom: Vector3::zeros(),
            acom: Vector3::zeros(),
            jcom: Matrix3xX::zeros(nv),
            subtree_mass: vec![0.0; n],
            subtree_mc: vec![Vector3::zeros(); n],
            ag: Matrix6xX::zeros(nv),
            hg: Force::zero(),
            dhg: Force::zero(),
            ia: vec![Matrix6::zeros(); n],
            pa: vec![Vector6::zeros(); n],
            u_col: vec![Vector6::zeros(); nv],
            d_inv: vec![0.0; nv],
            u_bias: vec![0.0; nv],
            c: vec![Motion::zero(); n],
            tmp6: Matrix6xX::zeros(nv),
            zero_nv: DVector::zeros(nv),
        }
    }

    /// Resizes for a model whose frame list grew (after [`Model::add_frame`]).
    pub fn sync_frames(&mut self, model: &Model) {
        self.o_m_f.resize(model.frames.len(), Se3::identity());
    }
}
