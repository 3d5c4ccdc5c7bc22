//! One pass that fills everything a control tick needs (Pinocchio's `computeAllTerms`): placements,
//! twists, drifts (q̈ = 0), WORLD joint Jacobian columns, M, nle, CoM with its Jacobian and drift,
//! the centroidal momentum matrix and its drift. Allocation-free.

use crate::data::Data;
use crate::error::Result;
use crate::kinematics::{check_state, forward_kinematics_unchecked};
use crate::model::Model;

/// Fills `data` for state (q, v): `o_m_i`, `v`, `a` (at q̈ = 0, no gravity), `j`, `o_ycrb`,
/// `mass_matrix`, `nle`, `com`, `vcom`, `acom` (CoM drift), `jcom`, `ag`, `hg`, `dhg`.
pub fn compute_all_terms(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> Result<()> {
    check_state(model, q, Some(v), None)?;
    let zero = std::mem::take(&mut data.zero_nv);
    forward_kinematics_unchecked(model, data, q, v, zero.as_slice());
    crate::rnea::rnea_passes(model, data, v, zero.as_slice(), None, model.gravity);
    data.zero_nv = zero;
    std::mem::swap(&mut data.nle, &mut data.tau);
    crate::crba::crba_from_placements(model, data);
    crate::com::center_of_mass_from_kinematics(model, data);
    crate::com::jacobian_center_of_mass_from_columns(model, data);
    crate::centroidal::centroidal_map_from_composites(model, data, v);
    crate::centroidal::centroidal_drift_from_kinematics(model, data);
    Ok(())
}
