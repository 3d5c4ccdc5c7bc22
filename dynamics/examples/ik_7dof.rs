//! Damped-least-squares inverse kinematics on the 7-DoF arm: reach a pose, with joint limits.
//!
//! `cargo run --release -p dynamics --example ik_7dof`

use dynamics::ik::{self, IkOptions};
use dynamics::{BuildOptions, Data, Model};

fn main() -> Result<(), dynamics::Error> {
    let model = Model::from_urdf_str(
        include_str!("../../robots/arms/arm_7dof.urdf"),
        BuildOptions::default(),
    )?;
    let mut data = Data::new(&model);
    let tool = model.frame_id("tool")?;
    let goal = [0.5, 0.9, -0.3, 1.2, 0.2, -0.4, 0.3];
    dynamics::update_placements(&model, &mut data, &goal)?;
    let target = dynamics::kinematics::frame_placement_of(&model, &data, tool);
    let res = ik::solve(
        &model,
        &mut data,
        tool,
        &target,
        &[0.0, 0.3, 0.0, 0.5, 0.0, 0.0, 0.0],
        &IkOptions {
            max_iterations: 500,
            ..Default::default()
        },
    )?;
    println!(
        "converged {} in {} iterations, error {:.2e}",
        res.converged, res.iterations, res.error
    );
    println!("q = {:.4?}", res.q.as_slice());
    Ok(())
}
