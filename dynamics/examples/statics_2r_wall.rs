//! The course's Example 1: the planar 2R arm (unit links) pushing a wall in x with 1 N, τ = Jᵀ[1, 0]ᵀ,
//! and its velocity/force ellipsoids, along an elbow sweep towards the q₂ = 0 singularity.
//!
//! `cargo run --release -p dynamics --example statics_2r_wall`

use dynamics::spatial::Force;
use dynamics::statics;
use dynamics::{BuildOptions, Data, Model};
use nalgebra::Vector3;

fn main() -> Result<(), dynamics::Error> {
    let model = Model::from_urdf_str(
        include_str!("../../robots/arms/arm_2r.urdf"),
        BuildOptions::default(),
    )?;
    let mut data = Data::new(&model);
    let ee = model.frame_id("ee")?;
    println!(
        "{:>6} {:>10} {:>10} {:>10} {:>10} {:>22} {:>22}",
        "q2", "tau1", "tau2", "det J", "w", "velocity semi-axes", "force semi-axes"
    );
    for q2 in [2.0, 1.5, 1.0, 0.5, 0.2, 0.05, 0.01] {
        let q = [0.3, q2];
        dynamics::compute_joint_jacobians(&model, &mut data, &q)?;
        let j6 = statics::frame_jacobian_lwa(&model, &data, ee);
        let tau = statics::torques_for_wrench(&j6, &Force::new(Vector3::x(), Vector3::zeros()));
        let j = j6.rows(0, 2).into_owned();
        let e = statics::ellipsoids(&j);
        println!(
            "{q2:>6.2} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>10.4}  {:>10.4} {:>10.4}",
            tau[0],
            tau[1],
            j.determinant(),
            e.manipulability,
            e.velocity_semi_axes[0],
            e.velocity_semi_axes[1],
            e.force_semi_axes[0],
            e.force_semi_axes[1]
        );
    }
    println!("closed form: τ = [−l₁s₁ − l₂s₁₂, −l₂s₁₂], det J = l₁l₂ s₂; force semi-axes = 1 / velocity semi-axes");
    Ok(())
}
