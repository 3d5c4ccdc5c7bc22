//! `wbc check-dynamics`: compares the dynamics against reference files produced with Pinocchio
//! (format: `tests/data/conformance/README.md`). Error per quantity and case:
//! `max |ours − ref| / max(1, max |ref|)`.

use dynamics::{
    compute_generalized_gravity, crba, forward_kinematics, frame_jacobian, nonlinear_effects, rnea,
    update_frame_placements, BuildOptions, Data, Model, ReferenceFrame,
};
use nalgebra::{DMatrix, DVector, Matrix6xX};
use serde_json::Value;
use std::path::Path;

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

fn err(msg: impl Into<String>) -> String {
    msg.into()
}

fn f64s(v: &Value, what: &str) -> Result<Vec<f64>, String> {
    v.as_array()
        .ok_or_else(|| err(format!("'{what}' is not an array")))?
        .iter()
        .map(|x| {
            x.as_f64()
                .ok_or_else(|| err(format!("'{what}' has a non-number")))
        })
        .collect()
}

fn matrix(v: &Value, what: &str) -> Result<DMatrix<f64>, String> {
    let rows = v
        .as_array()
        .ok_or_else(|| err(format!("'{what}' is not a matrix")))?;
    let data: Vec<Vec<f64>> = rows
        .iter()
        .map(|r| f64s(r, what))
        .collect::<Result<_, _>>()?;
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
    fn add(&mut self, name: &str, ours: &[f64], reference: &[f64]) -> Result<(), String> {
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
pub fn load_model(path: &Path) -> Result<(Model, Value), String> {
    let text =
        std::fs::read_to_string(path).map_err(|e| err(format!("{}: {e}", path.display())))?;
    let doc: Value =
        serde_json::from_str(&text).map_err(|e| err(format!("{}: {e}", path.display())))?;
    let urdf = doc["urdf"].as_str().ok_or("reference has no 'urdf'")?;
    let urdf_path = path.parent().unwrap_or(Path::new(".")).join(urdf);
    let floating = doc["floating_base"].as_bool().unwrap_or(false);
    let urdf_text = std::fs::read_to_string(&urdf_path)
        .map_err(|e| err(format!("{}: {e}", urdf_path.display())))?;
    let mut model = Model::from_urdf_str(
        &urdf_text,
        BuildOptions {
            floating_base: floating,
        },
    )
    .map_err(|e| err(format!("{}: {e}", urdf_path.display())))?;
    let g = f64s(&doc["gravity"], "gravity")?;
    if g.len() == 3 {
        model.gravity = nalgebra::Vector3::new(g[0], g[1], g[2]);
    }
    Ok((model, doc))
}

/// q, v and the map from the file's dof order to ours.
pub type CaseState = (DVector<f64>, DVector<f64>, Vec<usize>);

/// Builds q and v of a case in the model's order (joints mapped by name).
pub fn case_state(model: &Model, doc: &Value, case: &Value) -> Result<CaseState, String> {
    let mut q = dynamics::neutral(model);
    let mut v = DVector::zeros(model.nv);
    let names: Vec<&str> = doc["joints"]
        .as_array()
        .ok_or("no 'joints'")?
        .iter()
        .filter_map(|x| x.as_str())
        .collect();
    let offset = model.actuated_offset();
    // perm[file index] = our v index.
    let mut perm: Vec<usize> = (0..offset).collect();
    for name in &names {
        let j = &model.joints[model.joint_id(name).map_err(|e| e.to_string())?];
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
pub fn check_file(path: &Path) -> Result<FileReport, String> {
    let (model, doc) = load_model(path)?;
    let mut data = Data::new(&model);
    let mut tally = Tally {
        entries: Vec::new(),
    };
    let cases = doc["cases"].as_array().ok_or("no 'cases'")?;
    let frames: Vec<&str> = doc["frames"]
        .as_array()
        .map(|a| a.iter().filter_map(|x| x.as_str()).collect())
        .unwrap_or_default();
    let nv = model.nv;
    let file_order: Vec<String> = doc["joints"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|x| x.as_str().map(String::from))
                .collect()
        })
        .unwrap_or_default();
    let ours: Vec<String> = model
        .actuated_joint_names()
        .iter()
        .map(|s| s.to_string())
        .collect();
    if file_order != ours {
        return Err(err(format!(
            "joint order differs from the reference: ours {ours:?}"
        )));
    }
    for case in cases {
        let (q, v, perm) = case_state(&model, &doc, case)?;
        let (q, v) = (q.as_slice(), v.as_slice());
        let a = permute_vec(&perm, &f64s(&case["a"], "a")?);
        let tau_in = permute_vec(&perm, &f64s(&case["tau_in"], "tau_in")?);
        let mref = matrix(&case["M"], "M")?;
        let mref = DMatrix::from_fn(nv, nv, |i, j| mref[(i, j)]);
        crba(&model, &mut data, q).map_err(|e| e.to_string())?;
        // perm is the identity when the orders agree (checked above); compare directly.
        tally.add("M", data.mass_matrix.as_slice(), mref.as_slice())?;
        nonlinear_effects(&model, &mut data, q, v).map_err(|e| e.to_string())?;
        tally.add(
            "nle",
            data.nle.as_slice(),
            permute_vec(&perm, &f64s(&case["nle"], "nle")?).as_slice(),
        )?;
        compute_generalized_gravity(&model, &mut data, q).map_err(|e| e.to_string())?;
        tally.add(
            "g",
            data.gravity.as_slice(),
            permute_vec(&perm, &f64s(&case["g"], "g")?).as_slice(),
        )?;
        rnea(&model, &mut data, q, v, a.as_slice(), None).map_err(|e| e.to_string())?;
        tally.add(
            "tau_rnea",
            data.tau.as_slice(),
            permute_vec(&perm, &f64s(&case["tau_rnea"], "tau_rnea")?).as_slice(),
        )?;
        dynamics::aba(&model, &mut data, q, v, tau_in.as_slice(), None)
            .map_err(|e| e.to_string())?;
        tally.add(
            "ddq_aba",
            data.ddq.as_slice(),
            permute_vec(&perm, &f64s(&case["ddq_aba"], "ddq_aba")?).as_slice(),
        )?;
        forward_kinematics(&model, &mut data, q, v, a.as_slice()).map_err(|e| e.to_string())?;
        dynamics::com::center_of_mass_position(&model, &mut data);
        tally.add("com", data.com.as_slice(), &f64s(&case["com"], "com")?)?;
        update_frame_placements(&model, &mut data);
        dynamics::crba::crba(&model, &mut data, q).map_err(|e| e.to_string())?;
        let mut jac = Matrix6xX::zeros(nv);
        for name in &frames {
            let id = model.frame_id(name).map_err(|e| e.to_string())?;
            let pose = data.o_m_f[id].to_homogeneous();
            let pref = matrix(&case["frame_poses"][*name], "frame_poses")?;
            let pose_rows: Vec<f64> = (0..4)
                .flat_map(|i| (0..4).map(move |j| (i, j)))
                .map(|(i, j)| pose[(i, j)])
                .collect();
            let pref_rows: Vec<f64> = (0..4)
                .flat_map(|i| (0..4).map(move |j| (i, j)))
                .map(|(i, j)| pref[(i, j)])
                .collect();
            tally.add("frame_poses", &pose_rows, &pref_rows)?;
            frame_jacobian(
                &model,
                &data,
                id,
                ReferenceFrame::LocalWorldAligned,
                &mut jac,
            );
            let jref = matrix(&case["frame_jacobians"][*name], "frame_jacobians")?;
            let jref = DMatrix::from_fn(6, nv, |i, j| jref[(i, j)]);
            tally.add("frame_jacobians", jac.as_slice(), jref.as_slice())?;
        }
    }
    Ok(FileReport {
        robot: doc["robot"].as_str().unwrap_or("?").to_string(),
        cases: cases.len(),
        quantities: tally.entries,
    })
}
