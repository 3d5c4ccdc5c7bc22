//! The course's Example 3: estimating the wrench at the tool of a 7-DoF (WAM-like) arm from its joint
//! torques in static conditions, F = (Jᵀ)†(τ − τ_g), near and away from a singularity.
//!
//! `cargo run --release -p dynamics --example wrench_estimation`

use dynamics::spatial::Force;
use dynamics::statics::{self, Damping};
use dynamics::{BuildOptions, Data, Model};
use nalgebra::{DVector, Vector3};

fn main() -> Result<(), dynamics::Error> {
    let model = Model::from_urdf_str(
        include_str!("../../robots/arms/arm_7dof.urdf"),
        BuildOptions::default(),
    )?;
    let mut data = Data::new(&model);
    let tool = model.frame_id("tool")?;
    let truth = Force::new(Vector3::new(5.0, -3.0, 10.0), Vector3::new(0.5, 0.2, -0.3));
    for (label, q) in [
        ("bent arm", vec![0.3, 0.8, -0.2, 1.4, 0.3, -0.6, 0.2]),
        ("stretched (singular)", vec![0.0; 7]),
    ] {
        dynamics::compute_generalized_gravity(&model, &mut data, &q)?;
        let tau_g = data.gravity.clone();
        dynamics::compute_joint_jacobians(&model, &mut data, &q)?;
        let j = statics::frame_jacobian_lwa(&model, &data, tool);
        let tau = statics::torques_with_gravity(&j, &tau_g, &truth);
        let (f, rep) = statics::estimate_contact_wrench(&j, &tau, &tau_g, &Damping::default());
        let err = (&f - DVector::from_column_slice(truth.to_vector().as_slice())).norm();
        println!("{label}: σ_min {:.2e}, condition {:.1e}, damping λ {:.3}, |F̂ − F| = {err:.2e}, residual {:.2e}", rep.sigma_min, rep.condition, rep.damping, rep.residual);
        println!("  F̂ = {:.4?}", f.as_slice());
    }
    Ok(())
}
