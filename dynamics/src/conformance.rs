//! Conformance against reference files computed with Pinocchio (format: `robots/CONFORMANCE.md`;
//! the files sit beside their URDFs in `robots/`), as Pinocchio's `unittest/` compares against
//! its own references. Error per quantity and case: `max |ours − ref| / max(1, max |ref|)`.
//! `wbc check-dynamics` prints these reports.

use crate::{
    compute_generalized_gravity, crba, forward_kinematics, frame_jacobian, nonlinear_effects, rnea,
    update_frame_placements, BuildOptions, Data, Model, ReferenceFrame,
};
use nalgebra::{DMatrix, DVector, Matrix6xX};
use serde_json::Value;
use std::path::Path;
use thiserror::Error;

/// Why a reference file could not be compared.
#[derive(Debug, Error)]
pub enum ConformanceError {
    /// A file could not be read.
    #[error("{path}: {reason}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's reason.
        reason: String,
    },
    /// The reference is not valid JSON.
    #[error("{path}: {reason}")]
    Json {
        /// The file.
        path: String,
        /// The parser's reason.
        reason: String,
    },
    /// The reference lacks a field or has one of the wrong shape.
    #[error("reference file: {0}")]
    Format(String),
    /// The reference's URDF does not build.
    #[error("{path}: {source}")]
    Model {
        /// The URDF file.
        path: String,
        /// The parser's error.
        source: crate::Error,
    },
    /// A dynamics call failed on a case (a bad state in the file, an unknown frame or joint).
    #[error(transparent)]
    Dynamics(#[from] crate::Error),
}

type Result<T> = std::result::Result<T, ConformanceError>;

/// The quantities compared per case, in report order.
pub const QUANTITIES: [&str; 8] = [
    "M",
    "nle",
    "g",
    "tau_rnea",
    "ddq_aba",
    "com",
    "frame_poses",
    "frame_jacobians",
];

/// Largest errors of one quantity over all cases of a file.
#[derive(Clone, Debug)]
pub struct QuantityError {
    /// Quantity name (M, nle, g, tau_rnea, ddq_aba, com, frame_poses, frame_jacobians).
    pub quantity: String,
    /// Largest absolute error.
    pub max_abs: f64,
    /// Largest relative error as defined above.
    pub max_rel: f64,
}

/// The comparison of one reference file.
#[derive(Clone, Debug)]
pub struct FileReport {
    /// Robot name.
    pub robot: String,
    /// Number of cases compared.
    pub cases: usize,
    /// Per-quantity errors.
    pub quantities: Vec<QuantityError>,
}

impl FileReport {
    /// Largest relative error of any quantity.
    pub fn worst(&self) -> f64 {
        self.quantities
            .iter()
            .map(|q| q.max_rel)
            .fold(0.0, f64::max)
    }
}

fn err(msg: impl Into<String>) -> ConformanceError {
    ConformanceError::Format(msg.into())
}

fn f64s(v: &Value, what: &str) -> Result<Vec<f64>> {
    v.as_array()
        .ok_or_else(|| err(format!("'{what}' is not an array")))?
        .iter()
        .map(|x| {
            x.as_f64()
                .ok_or_else(|| err(format!("'{what}' has a non-number")))
        })
        .collect()
}

fn matrix(v: &Value, what: &str) -> Result<DMatrix<f64>> {
    let rows = v
        .as_array()
        .ok_or_else(|| err(format!("'{what}' is not a matrix")))?;
    let data: Vec<Vec<f64>> = rows.iter().map(|r| f64s(r, what)).collect::<Result<_>>()?;
    let (nr, nc) = (data.len(), data.first().map_or(0, |r| r.len()));
    if data.iter().any(|r| r.len() != nc) {
        return Err(err(format!("'{what}' is ragged")));
    }
    Ok(DMatrix::from_fn(nr, nc, |i, j| data[i][j]))
}

struct Tally {
    entries: Vec<QuantityError>,
}

impl Tally {
    fn add(&mut self, name: &str, ours: &[f64], reference: &[f64]) -> Result<()> {
        if ours.len() != reference.len() {
            return Err(err(format!(
                "{name}: {} values, reference has {}",
                ours.len(),
                reference.len()
            )));
        }
        let abs = ours
            .iter()
            .zip(reference)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let scale = reference.iter().map(|x| x.abs()).fold(1.0, f64::max);
        let rel = abs / scale;
        match self.entries.iter_mut().find(|e| e.quantity == name) {
            Some(e) => {
                e.max_abs = e.max_abs.max(abs);
                e.max_rel = e.max_rel.max(rel);
            }
            None => self.entries.push(QuantityError {
                quantity: name.to_string(),
                max_abs: abs,
                max_rel: rel,
            }),
        }
        Ok(())
    }
}

/// Loads the model of a reference file (the URDF beside it), gravity set from the file.
pub fn load_model(path: &Path) -> Result<(Model, Value)> {
    let io = |p: &Path, e: std::io::Error| ConformanceError::Io {
        path: p.display().to_string(),
        reason: e.to_string(),
    };
    let text = std::fs::read_to_string(path).map_err(|e| io(path, e))?;
    let doc: Value = serde_json::from_str(&text).map_err(|e| ConformanceError::Json {
        path: path.display().to_string(),
        reason: e.to_string(),
    })?;
    let urdf = doc["urdf"]
        .as_str()
        .ok_or_else(|| err("reference has no 'urdf'"))?;
    let urdf_path = path.parent().unwrap_or(Path::new(".")).join(urdf);
    let floating = doc["floating_base"].as_bool().unwrap_or(false);
    let urdf_text = std::fs::read_to_string(&urdf_path).map_err(|e| io(&urdf_path, e))?;
    let mut model = Model::from_urdf_str(
        &urdf_text,
        BuildOptions {
            floating_base: floating,
        },
    )
    .map_err(|source| ConformanceError::Model {
        path: urdf_path.display().to_string(),
        source,
    })?;
    let g = f64s(&doc["gravity"], "gravity")?;
    if g.len() == 3 {
        model.gravity = nalgebra::Vector3::new(g[0], g[1], g[2]);
    }
    Ok((model, doc))
}

/// q, v and the map from the file's dof order to ours.
pub type CaseState = (DVector<f64>, DVector<f64>, Vec<usize>);

/// Builds q and v of a case in the model's order (joints mapped by name).
pub fn case_state(model: &Model, doc: &Value, case: &Value) -> Result<CaseState> {
    let mut q = crate::neutral(model);
    let mut v = DVector::zeros(model.nv);
    let names: Vec<&str> = doc["joints"]
        .as_array()
        .ok_or_else(|| err("no 'joints'"))?
        .iter()
        .filter_map(|x| x.as_str())
        .collect();
    let offset = model.actuated_offset();
    // perm[file index] = our v index.
    let mut perm: Vec<usize> = (0..offset).collect();
    for name in &names {
        let j = &model.joints[model.joint_id(name)?];
        q[j.idx_q] = case["q"][*name]
            .as_f64()
            .ok_or_else(|| err(format!("case has no q for {name}")))?;
        v[j.idx_v] = case["v"][*name]
            .as_f64()
            .ok_or_else(|| err(format!("case has no v for {name}")))?;
        perm.push(j.idx_v);
    }
    if perm.len() != model.nv {
        return Err(err(format!(
            "reference lists {} dofs, model has {}",
            perm.len(),
            model.nv
        )));
    }
    if model.has_free_flyer() {
        let pose = f64s(&case["base_pose"], "base_pose")?;
        let twist = f64s(&case["base_velocity"], "base_velocity")?;
        q.as_mut_slice()[0..7].copy_from_slice(&pose);
        v.as_mut_slice()[0..6].copy_from_slice(&twist);
    }
    Ok((q, v, perm))
}

fn permute_vec(perm: &[usize], file: &[f64]) -> DVector<f64> {
    let mut out = DVector::zeros(file.len());
    for (k, &p) in perm.iter().enumerate() {
        out[p] = file[k];
    }
    out
}

/// Compares every quantity of every case of one reference file.
pub fn check_file(path: &Path) -> Result<FileReport> {
    let (model, doc) = load_model(path)?;
    let mut data = Data::new(&model);
    let mut tally = Tally {
        entries: Vec::new(),
    };
    let cases = doc["cases"].as_array().ok_or_else(|| err("no 'cases'"))?;
    let frames: Vec<&str> = doc["frames"]
        .as_array()
        .map(|a| a.iter().filter_map(|x| x.as_str()).collect())
        .unwrap_or_default();
    let file_order: Vec<&str> = doc["joints"]
        .as_array()
        .map(|a| a.iter().filter_map(|x| x.as_str()).collect())
        .unwrap_or_default();
    let ours = model.actuated_joint_names();
    if file_order != ours {
        return Err(err(format!(
            "joint order differs from the reference: ours {ours:?}"
        )));
    }
    for case in cases {
        check_case(&model, &mut data, &doc, case, &frames, &mut tally)?;
    }
    Ok(FileReport {
        robot: doc["robot"].as_str().unwrap_or("?").to_string(),
        cases: cases.len(),
        quantities: tally.entries,
    })
}

/// Compares one case: M, nle, g, RNEA, ABA, CoM, frame placements and Jacobians.
fn check_case(
    model: &Model,
    data: &mut Data,
    doc: &Value,
    case: &Value,
    frames: &[&str],
    tally: &mut Tally,
) -> Result<()> {
    let nv = model.nv;
    let (q, v, perm) = case_state(model, doc, case)?;
    let (q, v) = (q.as_slice(), v.as_slice());
    let vector =
        |key: &str| -> Result<DVector<f64>> { Ok(permute_vec(&perm, &f64s(&case[key], key)?)) };
    let (a, tau_in) = (vector("a")?, vector("tau_in")?);
    let mref = matrix(&case["M"], "M")?;
    if mref.shape() != (nv, nv) {
        return Err(err("M is not nv × nv"));
    }
    crba(model, data, q)?;
    // perm is the identity when the orders agree (checked by the caller); compare directly.
    tally.add("M", data.mass_matrix.as_slice(), mref.as_slice())?;
    nonlinear_effects(model, data, q, v)?;
    tally.add("nle", data.nle.as_slice(), vector("nle")?.as_slice())?;
    compute_generalized_gravity(model, data, q)?;
    tally.add("g", data.gravity.as_slice(), vector("g")?.as_slice())?;
    rnea(model, data, q, v, a.as_slice(), None)?;
    tally.add(
        "tau_rnea",
        data.tau.as_slice(),
        vector("tau_rnea")?.as_slice(),
    )?;
    crate::aba(model, data, q, v, tau_in.as_slice(), None)?;
    tally.add(
        "ddq_aba",
        data.ddq.as_slice(),
        vector("ddq_aba")?.as_slice(),
    )?;
    forward_kinematics(model, data, q, v, a.as_slice())?;
    crate::com::center_of_mass_position(model, data);
    tally.add("com", data.com.as_slice(), &f64s(&case["com"], "com")?)?;
    update_frame_placements(model, data);
    crba(model, data, q)?;
    let mut jac = Matrix6xX::zeros(nv);
    let row_major =
        |m: &nalgebra::Matrix4<f64>| -> Vec<f64> { (0..16).map(|k| m[(k / 4, k % 4)]).collect() };
    for name in frames {
        let id = model.frame_id(name)?;
        let pose = data.o_m_f[id].to_homogeneous();
        let pref = matrix(&case["frame_poses"][*name], "frame_poses")?;
        if pref.shape() != (4, 4) {
            return Err(err(format!("frame_poses['{name}'] is not 4 × 4")));
        }
        let pref = nalgebra::Matrix4::from_fn(|i, j| pref[(i, j)]);
        tally.add("frame_poses", &row_major(&pose), &row_major(&pref))?;
        frame_jacobian(model, data, id, ReferenceFrame::LocalWorldAligned, &mut jac);
        let jref = matrix(&case["frame_jacobians"][*name], "frame_jacobians")?;
        if jref.shape() != (6, nv) {
            return Err(err(format!("frame_jacobians['{name}'] is not 6 × nv")));
        }
        tally.add("frame_jacobians", jac.as_slice(), jref.as_slice())?;
    }
    Ok(())
}
