//! `wbc.dynamics`: the rigid-body model and Pinocchio's algorithms on it, with Pinocchio's names
//! and conventions (q = [x y z qx qy qz qw, joints…] with a free flyer, the base twist in the base
//! frame, nv vectors in depth-first joint order, wrenches and twists as [linear; angular]).
//!
//! Each algorithm takes the model and a `Data` workspace, fills the workspace as its Rust
//! counterpart does, and returns its main result as a new array: `rnea` → τ, `crba` → M,
//! `aba` → q̈, `nle` → h(q, v).

use crate::convert::{self, Matrix, Vector};
use crate::errors::{self, ModelError};
use ::dynamics as rb;
use nalgebra::{DMatrix, DVector, Matrix6xX};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// A rigid-body model (`wbc.dynamics.Model`): joints, bodies' inertias and frames.
#[pyclass(name = "Model", module = "wbc.dynamics", frozen)]
#[derive(Clone)]
pub struct PyModel {
    /// The Rust model.
    pub inner: rb::Model,
}

/// A frame given by name or by index.
#[derive(FromPyObject)]
pub enum FrameRef {
    /// Frame index (`model.frame_id(name)`).
    Index(usize),
    /// Frame name.
    Name(String),
}

impl FrameRef {
    /// The frame's index in `model`, or a `ModelError` naming the unknown frame.
    pub fn id(&self, model: &rb::Model) -> PyResult<usize> {
        match self {
            FrameRef::Index(i) if *i < model.frames.len() => Ok(*i),
            FrameRef::Index(i) => Err(ModelError::new_err(format!(
                "frame index {i} out of range (the model has {} frames)",
                model.frames.len()
            ))),
            FrameRef::Name(n) => model.frame_id(n).map_err(errors::model),
        }
    }
}

/// Parses a reference-frame name: "local", "world" or "local_world_aligned" (Pinocchio's LOCAL,
/// WORLD, LOCAL_WORLD_ALIGNED).
pub fn reference_frame(name: &str) -> PyResult<rb::ReferenceFrame> {
    match name.to_ascii_lowercase().as_str() {
        "local" => Ok(rb::ReferenceFrame::Local),
        "world" => Ok(rb::ReferenceFrame::World),
        "local_world_aligned" | "lwa" => Ok(rb::ReferenceFrame::LocalWorldAligned),
        other => Err(ModelError::new_err(format!(
            "unknown reference frame '{other}' (local, world or local_world_aligned)"
        ))),
    }
}

#[pymethods]
impl PyModel {
    /// Builds the model of a URDF file; `free_flyer` adds a floating base (Pinocchio's
    /// `JointModelFreeFlyer` root).
    #[staticmethod]
    #[pyo3(signature = (path, free_flyer = true))]
    fn from_urdf(path: PathBuf, free_flyer: bool) -> PyResult<Self> {
        rb::Model::from_urdf_file(&path, free_flyer)
            .map(|inner| PyModel { inner })
            .map_err(errors::model)
    }

    /// Builds the model of a URDF document given as text.
    #[staticmethod]
    #[pyo3(signature = (text, free_flyer = true))]
    fn from_urdf_string(text: &str, free_flyer: bool) -> PyResult<Self> {
        rb::Model::from_urdf_str(
            text,
            rb::BuildOptions {
                floating_base: free_flyer,
            },
        )
        .map(|inner| PyModel { inner })
        .map_err(errors::model)
    }

    /// A new workspace for this model's algorithms.
    fn data(&self) -> PyData {
        PyData::new(&self.inner)
    }

    /// The robot's name (from the URDF).
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// Configuration dimension.
    #[getter]
    fn nq(&self) -> usize {
        self.inner.nq
    }

    /// Tangent (velocity) dimension.
    #[getter]
    fn nv(&self) -> usize {
        self.inner.nv
    }

    /// Number of moving joints (the free flyer counts as one).
    #[getter]
    fn njoints(&self) -> usize {
        self.inner.njoints()
    }

    /// Number of actuated joints (nv minus the base's 6 with a free flyer).
    #[getter]
    fn n_actuated(&self) -> usize {
        self.inner.n_actuated()
    }

    /// Whether the root is a free flyer.
    #[getter]
    fn has_free_flyer(&self) -> bool {
        self.inner.has_free_flyer()
    }

    /// Total mass (kg).
    #[getter]
    fn total_mass(&self) -> f64 {
        self.inner.total_mass()
    }

    /// Gravity in the world frame (m/s²).
    #[getter]
    fn gravity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::array1(py, self.inner.gravity.as_slice())
    }

    /// The actuated joints' names, in the order of q and v after the base.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner
            .actuated_joint_names()
            .into_iter()
            .map(String::from)
            .collect()
    }

    /// Every frame's name, by index.
    #[getter]
    fn frame_names(&self) -> Vec<String> {
        self.inner.frames.iter().map(|f| f.name.clone()).collect()
    }

    /// Lower and upper position limits of the actuated joints (two arrays).
    #[getter]
    fn position_limits<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let m = &self.inner;
        let n = m.n_actuated();
        let lo: Vec<f64> = (0..n).map(|i| m.actuated_joint(i).lower).collect();
        let hi: Vec<f64> = (0..n).map(|i| m.actuated_joint(i).upper).collect();
        (convert::array1(py, &lo), convert::array1(py, &hi))
    }

    /// Effort limits of the actuated joints (N·m or N).
    #[getter]
    fn effort_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let m = &self.inner;
        let e: Vec<f64> = (0..m.n_actuated())
            .map(|i| m.actuated_joint(i).effort_limit)
            .collect();
        convert::array1(py, &e)
    }

    /// The index of a frame by name (`ModelError` when unknown).
    fn frame_id(&self, name: &str) -> PyResult<usize> {
        self.inner.frame_id(name).map_err(errors::model)
    }

    /// The index in q of an actuated joint's coordinate.
    fn idx_q(&self, joint: &str) -> PyResult<usize> {
        let j = self.inner.joint_id(joint).map_err(errors::model)?;
        Ok(self.inner.joints[j].idx_q)
    }

    /// The index in v of an actuated joint's velocity.
    fn idx_v(&self, joint: &str) -> PyResult<usize> {
        let j = self.inner.joint_id(joint).map_err(errors::model)?;
        Ok(self.inner.joints[j].idx_v)
    }

    /// The neutral configuration (identity base, zero joints).
    fn neutral<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::array1(py, rb::neutral(&self.inner).as_slice())
    }

    /// `q ⊕ v`: integrates the tangent vector v (one unit of time) from q, on the manifold.
    fn integrate<'py>(
        &self,
        py: Python<'py>,
        q: Vector<'py>,
        v: Vector<'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut out = vec![0.0; self.inner.nq];
        rb::integrate(
            &self.inner,
            &convert::to_vec(&q),
            &convert::to_vec(&v),
            &mut out,
        )
        .map_err(errors::model)?;
        Ok(convert::array1(py, &out))
    }

    /// `q1 ⊖ q0`: the tangent vector that integrates q0 to q1.
    fn difference<'py>(
        &self,
        py: Python<'py>,
        q0: Vector<'py>,
        q1: Vector<'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut out = vec![0.0; self.inner.nv];
        rb::difference(
            &self.inner,
            &convert::to_vec(&q0),
            &convert::to_vec(&q1),
            &mut out,
        )
        .map_err(errors::model)?;
        Ok(convert::array1(py, &out))
    }

    fn __repr__(&self) -> String {
        format!(
            "Model('{}', nq={}, nv={}, mass={:.3} kg)",
            self.inner.name,
            self.inner.nq,
            self.inner.nv,
            self.inner.total_mass()
        )
    }
}

/// The workspace of the algorithms (`wbc.dynamics.Data`): what each one fills, read back as
/// arrays (`M`, `C`, `nle`, `g`, `tau`, `ddq`, `com`, `vcom`, `Jcom`, `Ag`, `hg`).
#[pyclass(name = "Data", module = "wbc.dynamics")]
pub struct PyData {
    /// The Rust workspace.
    pub inner: rb::Data,
    nv: usize,
    njoints: usize,
    nframes: usize,
}

impl PyData {
    /// A workspace for `model`.
    pub fn new(model: &rb::Model) -> Self {
        PyData {
            inner: rb::Data::new(model),
            nv: model.nv,
            njoints: model.njoints(),
            nframes: model.frames.len(),
        }
    }

    /// The workspace, after checking that it was made for `model` (a workspace of another model
    /// would index out of bounds).
    pub fn for_model(&mut self, model: &rb::Model) -> PyResult<&mut rb::Data> {
        if self.nv != model.nv
            || self.njoints != model.njoints()
            || self.nframes != model.frames.len()
        {
            return Err(ModelError::new_err(format!(
                "this Data was made for another model (nv {} vs {}): use model.data()",
                self.nv, model.nv
            )));
        }
        Ok(&mut self.inner)
    }
}

#[pymethods]
impl PyData {
    /// The joint-space inertia matrix M(q) (after `crba` or `compute_all_terms`).
    #[getter(M)]
    fn mass_matrix<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        convert::dmatrix(py, &self.inner.mass_matrix)
    }

    /// The Coriolis matrix C(q, v) (after `compute_coriolis_matrix`).
    #[getter(C)]
    fn coriolis<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        convert::dmatrix(py, &self.inner.coriolis)
    }

    /// The nonlinear effects h(q, v) = C(q, v) v + g(q).
    #[getter]
    fn nle<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::array1(py, self.inner.nle.as_slice())
    }

    /// The generalised gravity g(q).
    #[getter]
    fn g<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::array1(py, self.inner.gravity.as_slice())
    }

    /// The generalised forces of the last `rnea`.
    #[getter]
    fn tau<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::array1(py, self.inner.tau.as_slice())
    }

    /// The accelerations of the last `aba`.
    #[getter]
    fn ddq<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::array1(py, self.inner.ddq.as_slice())
    }

    /// The centre of mass (world).
    #[getter]
    fn com<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::array1(py, self.inner.com.as_slice())
    }

    /// The centre-of-mass velocity (world).
    #[getter]
    fn vcom<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::array1(py, self.inner.vcom.as_slice())
    }

    /// The CoM Jacobian (3 × nv).
    #[getter(Jcom)]
    fn jcom<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        convert::matrix3(py, &self.inner.jcom)
    }

    /// The centroidal momentum matrix A_g (6 × nv, rows [linear; angular]).
    #[getter(Ag)]
    fn ag<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        convert::matrix6(py, &self.inner.ag)
    }

    /// The centroidal momentum h_g = A_g v ([linear; angular]).
    #[getter]
    fn hg<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::array1(py, self.inner.hg.to_vector().as_slice())
    }
}

fn vec_of(v: &Vector<'_>) -> Vec<f64> {
    convert::to_vec(v)
}

/// RNEA: τ = M(q) a + C(q, v) v + g(q), the inverse dynamics (`data.tau`).
#[pyfunction]
fn rnea<'py>(
    py: Python<'py>,
    model: &PyModel,
    mut data: PyRefMut<'py, PyData>,
    q: Vector<'py>,
    v: Vector<'py>,
    a: Vector<'py>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let d = data.for_model(&model.inner)?;
    rb::rnea(&model.inner, d, &vec_of(&q), &vec_of(&v), &vec_of(&a), None)
        .map_err(errors::model)?;
    Ok(convert::array1(py, d.tau.as_slice()))
}

/// CRBA: the joint-space inertia matrix M(q), symmetric (`data.M`).
#[pyfunction]
fn crba<'py>(
    py: Python<'py>,
    model: &PyModel,
    mut data: PyRefMut<'py, PyData>,
    q: Vector<'py>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let d = data.for_model(&model.inner)?;
    rb::crba(&model.inner, d, &vec_of(&q)).map_err(errors::model)?;
    Ok(convert::dmatrix(py, &d.mass_matrix))
}

/// ABA: q̈ = M(q)⁻¹ (τ − C(q, v) v − g(q)), the forward dynamics (`data.ddq`).
#[pyfunction]
fn aba<'py>(
    py: Python<'py>,
    model: &PyModel,
    mut data: PyRefMut<'py, PyData>,
    q: Vector<'py>,
    v: Vector<'py>,
    tau: Vector<'py>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let d = data.for_model(&model.inner)?;
    rb::aba(
        &model.inner,
        d,
        &vec_of(&q),
        &vec_of(&v),
        &vec_of(&tau),
        None,
    )
    .map_err(errors::model)?;
    Ok(convert::array1(py, d.ddq.as_slice()))
}

/// The nonlinear effects h(q, v) = C(q, v) v + g(q) (`data.nle`; Pinocchio's
/// `nonLinearEffects`).
#[pyfunction]
fn nle<'py>(
    py: Python<'py>,
    model: &PyModel,
    mut data: PyRefMut<'py, PyData>,
    q: Vector<'py>,
    v: Vector<'py>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let d = data.for_model(&model.inner)?;
    rb::nonlinear_effects(&model.inner, d, &vec_of(&q), &vec_of(&v)).map_err(errors::model)?;
    Ok(convert::array1(py, d.nle.as_slice()))
}

/// The generalised gravity g(q) (`data.g`).
#[pyfunction]
fn compute_generalized_gravity<'py>(
    py: Python<'py>,
    model: &PyModel,
    mut data: PyRefMut<'py, PyData>,
    q: Vector<'py>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let d = data.for_model(&model.inner)?;
    rb::compute_generalized_gravity(&model.inner, d, &vec_of(&q)).map_err(errors::model)?;
    Ok(convert::array1(py, d.gravity.as_slice()))
}

/// Everything a control tick needs in one pass: placements, M, h, g, the joint Jacobians, the
/// CoM, its Jacobian and the centroidal momentum (Pinocchio's `computeAllTerms`).
#[pyfunction]
fn compute_all_terms<'py>(
    model: &PyModel,
    mut data: PyRefMut<'py, PyData>,
    q: Vector<'py>,
    v: Vector<'py>,
) -> PyResult<()> {
    let d = data.for_model(&model.inner)?;
    rb::compute_all_terms(&model.inner, d, &vec_of(&q), &vec_of(&v)).map_err(errors::model)
}

/// The Coriolis matrix C(q, v), with Ṁ − 2C skew-symmetric (`data.C`).
#[pyfunction]
fn compute_coriolis_matrix<'py>(
    py: Python<'py>,
    model: &PyModel,
    mut data: PyRefMut<'py, PyData>,
    q: Vector<'py>,
    v: Vector<'py>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let d = data.for_model(&model.inner)?;
    rb::compute_coriolis_matrix(&model.inner, d, &vec_of(&q), &vec_of(&v))
        .map_err(errors::model)?;
    Ok(convert::dmatrix(py, &d.coriolis))
}

/// Forward kinematics: body placements, and with v (and a) their twists (and accelerations);
/// also the frames' placements.
#[pyfunction]
#[pyo3(signature = (model, data, q, v = None, a = None))]
fn forward_kinematics<'py>(
    model: &PyModel,
    mut data: PyRefMut<'py, PyData>,
    q: Vector<'py>,
    v: Option<Vector<'py>>,
    a: Option<Vector<'py>>,
) -> PyResult<()> {
    let m = &model.inner;
    let d = data.for_model(m)?;
    let q = vec_of(&q);
    match v {
        None => rb::update_placements(m, d, &q).map_err(errors::model)?,
        Some(v) => {
            let a = a.map_or_else(|| vec![0.0; m.nv], |a| vec_of(&a));
            rb::forward_kinematics(m, d, &q, &vec_of(&v), &a).map_err(errors::model)?
        }
    }
    rb::update_frame_placements(m, d);
    Ok(())
}

/// The placement of a frame in the world as a 4 × 4 homogeneous matrix (after
/// `forward_kinematics`).
#[pyfunction]
fn frame_placement<'py>(
    py: Python<'py>,
    model: &PyModel,
    mut data: PyRefMut<'py, PyData>,
    frame: FrameRef,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let m = &model.inner;
    let id = frame.id(m)?;
    let d = data.for_model(m)?;
    let h = rb::kinematics::frame_placement_of(m, d, id).to_homogeneous();
    Ok(convert::array2(py, 4, 4, |i, j| h[(i, j)]))
}

/// The joint Jacobians (world) at q, which `get_frame_jacobian` reads.
#[pyfunction]
fn compute_joint_jacobians<'py>(
    model: &PyModel,
    mut data: PyRefMut<'py, PyData>,
    q: Vector<'py>,
) -> PyResult<()> {
    let d = data.for_model(&model.inner)?;
    rb::compute_joint_jacobians(&model.inner, d, &vec_of(&q)).map_err(errors::model)
}

/// A frame's 6 × nv Jacobian (rows [linear; angular]) in `reference` ("local", "world" or
/// "local_world_aligned"), from the joint Jacobians already computed.
#[pyfunction]
#[pyo3(signature = (model, data, frame, reference = "local_world_aligned"))]
fn get_frame_jacobian<'py>(
    py: Python<'py>,
    model: &PyModel,
    mut data: PyRefMut<'py, PyData>,
    frame: FrameRef,
    reference: &str,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let m = &model.inner;
    let (id, rf) = (frame.id(m)?, reference_frame(reference)?);
    let d = data.for_model(m)?;
    let mut j = Matrix6xX::zeros(m.nv);
    rb::frame_jacobian(m, d, id, rf, &mut j);
    Ok(convert::matrix6(py, &j))
}

/// A frame's 6 × nv Jacobian at q (Pinocchio's `computeFrameJacobian`): joint Jacobians, then
/// the frame's in `reference`.
#[pyfunction]
#[pyo3(signature = (model, data, q, frame, reference = "local_world_aligned"))]
fn compute_frame_jacobian<'py>(
    py: Python<'py>,
    model: &PyModel,
    mut data: PyRefMut<'py, PyData>,
    q: Vector<'py>,
    frame: FrameRef,
    reference: &str,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let m = &model.inner;
    let (id, rf) = (frame.id(m)?, reference_frame(reference)?);
    let d = data.for_model(m)?;
    rb::compute_joint_jacobians(m, d, &vec_of(&q)).map_err(errors::model)?;
    rb::update_frame_placements(m, d);
    let mut j = Matrix6xX::zeros(m.nv);
    rb::frame_jacobian(m, d, id, rf, &mut j);
    Ok(convert::matrix6(py, &j))
}

/// The centre of mass at q (`data.com`), and with v its velocity (`data.vcom`).
#[pyfunction]
#[pyo3(signature = (model, data, q, v = None))]
fn center_of_mass<'py>(
    py: Python<'py>,
    model: &PyModel,
    mut data: PyRefMut<'py, PyData>,
    q: Vector<'py>,
    v: Option<Vector<'py>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let m = &model.inner;
    let d = data.for_model(m)?;
    let q = vec_of(&q);
    match v {
        None => {
            rb::update_placements(m, d, &q).map_err(errors::model)?;
            rb::com::center_of_mass_position(m, d);
        }
        Some(v) => {
            rb::forward_kinematics(m, d, &q, &vec_of(&v), &vec![0.0; m.nv])
                .map_err(errors::model)?;
            rb::com::center_of_mass_from_kinematics(m, d);
        }
    }
    Ok(convert::array1(py, d.com.as_slice()))
}

/// The CoM Jacobian J_com(q), 3 × nv (`data.Jcom`), with `data.com`.
#[pyfunction]
fn jacobian_center_of_mass<'py>(
    py: Python<'py>,
    model: &PyModel,
    mut data: PyRefMut<'py, PyData>,
    q: Vector<'py>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let d = data.for_model(&model.inner)?;
    rb::com::jacobian_center_of_mass(&model.inner, d, &vec_of(&q)).map_err(errors::model)?;
    Ok(convert::matrix3(py, &d.jcom))
}

/// Kinetic energy ½ vᵀ M v (after `crba` or `compute_all_terms` at the same q, v).
#[pyfunction]
fn kinetic_energy(model: &PyModel, mut data: PyRefMut<'_, PyData>, v: Vector<'_>) -> PyResult<f64> {
    let v = DVector::from_vec(vec_of(&v));
    let d = data.for_model(&model.inner)?;
    if v.len() != model.inner.nv {
        return Err(ModelError::new_err(format!(
            "v: expected {} values, got {}",
            model.inner.nv,
            v.len()
        )));
    }
    Ok(0.5 * v.dot(&(&d.mass_matrix * &v)))
}

/// Potential energy −m gᵀ c (after a CoM computation).
#[pyfunction]
fn potential_energy(model: &PyModel, mut data: PyRefMut<'_, PyData>) -> PyResult<f64> {
    let d = data.for_model(&model.inner)?;
    Ok(rb::potential_energy(&model.inner, d))
}

fn wrench_of(w: &Vector<'_>) -> PyResult<rb::Force> {
    let a = w.as_array();
    if a.len() != 6 {
        return Err(ModelError::new_err(format!(
            "wrench: expected 6 values [f; m], got {}",
            a.len()
        )));
    }
    Ok(rb::Force::new(
        nalgebra::Vector3::new(a[0], a[1], a[2]),
        nalgebra::Vector3::new(a[3], a[4], a[5]),
    ))
}

fn jacobian_of(j: &Matrix<'_>) -> PyResult<DMatrix<f64>> {
    let m = convert::matrix(j);
    if m.nrows() != 6 {
        return Err(ModelError::new_err(format!(
            "jacobian: expected 6 rows [linear; angular], got {}",
            m.nrows()
        )));
    }
    Ok(m)
}

/// Statics, τ = Jᵀ F: the joint torques with which the robot exerts wrench F = [f; m] at a frame
/// whose LOCAL_WORLD_ALIGNED Jacobian is J (virtual work, τᵀδq = Fᵀδx).
#[pyfunction]
fn torques_for_wrench<'py>(
    py: Python<'py>,
    jacobian: Matrix<'py>,
    wrench: Vector<'py>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let tau = rb::statics::torques_for_wrench(&jacobian_of(&jacobian)?, &wrench_of(&wrench)?);
    Ok(convert::array1(py, tau.as_slice()))
}

/// The wrench that torques τ exert at the frame in static equilibrium, the least-squares
/// solution of Jᵀ F = τ, F = (J Jᵀ)⁻¹ J τ; `None` when J J ᵀ is singular.
#[pyfunction]
fn wrench_from_torques<'py>(
    py: Python<'py>,
    jacobian: Matrix<'py>,
    tau: Vector<'py>,
) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
    let j = jacobian_of(&jacobian)?;
    let tau = DVector::from_vec(vec_of(&tau));
    if tau.len() != j.ncols() {
        return Err(ModelError::new_err(format!(
            "tau: expected {} values (the Jacobian's columns), got {}",
            j.ncols(),
            tau.len()
        )));
    }
    Ok(rb::statics::wrench_from_torques(&j, &tau).map(|f| convert::array1(py, f.as_slice())))
}

/// The velocity and force ellipsoids of a Jacobian J (any rows): `axes` (columns, the
/// eigenvectors of J Jᵀ), `velocity_semi_axes` √λᵢ, `force_semi_axes` 1/√λᵢ and the
/// manipulability √det(J Jᵀ) — same axes, reciprocal lengths (the kinematics–statics duality).
#[pyfunction]
fn ellipsoids<'py>(py: Python<'py>, jacobian: Matrix<'py>) -> PyResult<Bound<'py, PyDict>> {
    let e = rb::statics::ellipsoids(&convert::matrix(&jacobian));
    let out = PyDict::new(py);
    out.set_item("axes", convert::dmatrix(py, &e.axes))?;
    out.set_item(
        "velocity_semi_axes",
        convert::array1(py, e.velocity_semi_axes.as_slice()),
    )?;
    out.set_item(
        "force_semi_axes",
        convert::array1(py, e.force_semi_axes.as_slice()),
    )?;
    out.set_item("manipulability", e.manipulability)?;
    Ok(out)
}

/// Contact wrench estimation from measured torques in static conditions: J_cᵀ F_c = τ_meas − τ_g
/// solved with the damped pseudo-inverse (damping rising below σ_min = `epsilon` up to
/// `lambda_max`). Returns (F_c, report dict: sigma_min, sigma_max, condition, damping, residual).
#[pyfunction]
#[pyo3(signature = (jc, tau_measured, tau_gravity, epsilon = 1e-2, lambda_max = 1e-1))]
fn estimate_contact_wrench<'py>(
    py: Python<'py>,
    jc: Matrix<'py>,
    tau_measured: Vector<'py>,
    tau_gravity: Vector<'py>,
    epsilon: f64,
    lambda_max: f64,
) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyDict>)> {
    let jc = convert::matrix(&jc);
    let (tm, tg) = (
        DVector::from_vec(vec_of(&tau_measured)),
        DVector::from_vec(vec_of(&tau_gravity)),
    );
    if tm.len() != jc.ncols() || tg.len() != jc.ncols() {
        return Err(ModelError::new_err(format!(
            "tau_measured and tau_gravity need {} values (the Jacobian's columns)",
            jc.ncols()
        )));
    }
    let damping = rb::statics::Damping {
        epsilon,
        lambda_max,
    };
    let (f, r) = rb::statics::estimate_contact_wrench(&jc, &tm, &tg, &damping);
    let report = PyDict::new(py);
    report.set_item("sigma_min", r.sigma_min)?;
    report.set_item("sigma_max", r.sigma_max)?;
    report.set_item("condition", r.condition)?;
    report.set_item("damping", r.damping)?;
    report.set_item("residual", r.residual)?;
    Ok((convert::array1(py, f.as_slice()), report))
}

/// Whether J is singular: its smallest singular value below `tol`.
#[pyfunction]
#[pyo3(signature = (jacobian, tol = 1e-6))]
fn is_singular(jacobian: Matrix<'_>, tol: f64) -> bool {
    rb::statics::is_singular(&convert::matrix(&jacobian), tol)
}

/// Adds the model, the workspace and the algorithms.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyModel>()?;
    m.add_class::<PyData>()?;
    m.add_function(wrap_pyfunction!(rnea, m)?)?;
    m.add_function(wrap_pyfunction!(crba, m)?)?;
    m.add_function(wrap_pyfunction!(aba, m)?)?;
    m.add_function(wrap_pyfunction!(nle, m)?)?;
    m.add_function(wrap_pyfunction!(compute_generalized_gravity, m)?)?;
    m.add_function(wrap_pyfunction!(compute_all_terms, m)?)?;
    m.add_function(wrap_pyfunction!(compute_coriolis_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(forward_kinematics, m)?)?;
    m.add_function(wrap_pyfunction!(frame_placement, m)?)?;
    m.add_function(wrap_pyfunction!(compute_joint_jacobians, m)?)?;
    m.add_function(wrap_pyfunction!(get_frame_jacobian, m)?)?;
    m.add_function(wrap_pyfunction!(compute_frame_jacobian, m)?)?;
    m.add_function(wrap_pyfunction!(center_of_mass, m)?)?;
    m.add_function(wrap_pyfunction!(jacobian_center_of_mass, m)?)?;
    m.add_function(wrap_pyfunction!(kinetic_energy, m)?)?;
    m.add_function(wrap_pyfunction!(potential_energy, m)?)?;
    m.add_function(wrap_pyfunction!(torques_for_wrench, m)?)?;
    m.add_function(wrap_pyfunction!(wrench_from_torques, m)?)?;
    m.add_function(wrap_pyfunction!(ellipsoids, m)?)?;
    m.add_function(wrap_pyfunction!(estimate_contact_wrench, m)?)?;
    m.add_function(wrap_pyfunction!(is_singular, m)?)?;
    Ok(())
}
