//! A robot's 1 kHz control loop using the controller library alone (`default-features = false`:
//! no simulator, no Rerun): build the model and the controller once, then call `step` every tick
//! with the measured state and send `tau` to the motors.
//!
//! `cargo run --release -p wbc --no-default-features --example control_loop`

use dynamics::{BuildOptions, Model};
use nalgebra::{DVector, Vector3};
use tasks::{AngularMomentumTask, ComTask, Contact, ContactShape, PostureTask};
use wbc::{Controller, Settings};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // Set-up (allocates): the model, the contacts, the tasks.
    let urdf = include_str!("../../robots/biped/biped.urdf");
    let model = Model::from_urdf_str(
        urdf,
        BuildOptions {
            floating_base: true,
        },
    )?;
    let mut ctrl = Controller::new(model.clone(), Settings::default());
    let corners = vec![
        Vector3::new(0.11, 0.06, 0.0),
        Vector3::new(0.11, -0.06, 0.0),
        Vector3::new(-0.11, 0.06, 0.0),
        Vector3::new(-0.11, -0.06, 0.0),
    ];
    for (name, frame) in [("left_foot", "l_sole"), ("right_foot", "r_sole")] {
        let contact = Contact::new(
            &model,
            name,
            model.frame_id(frame)?,
            ContactShape::Surface(corners.clone()),
            0.8,
            0.0,
            1500.0,
        );
        ctrl.add_contact(contact, 0.0)?;
    }
    // The state the estimator would give: here a standing posture with the soles on z = 0.
    let mut q = dynamics::neutral(&model);
    for (joint, value) in [
        ("l_hip_pitch", -0.35),
        ("l_knee", 0.7),
        ("l_ankle_pitch", -0.35),
        ("r_hip_pitch", -0.35),
        ("r_knee", 0.7),
        ("r_ankle_pitch", -0.35),
    ] {
        q[model.joints[model.joint_id(joint)?].idx_q] = value;
    }
    let mut data = dynamics::Data::new(&model);
    dynamics::update_placements(&model, &mut data, q.as_slice())?;
    let sole = dynamics::kinematics::frame_placement_of(&model, &data, model.frame_id("l_sole")?);
    q[2] = -sole.translation.z;
    let v = DVector::zeros(model.nv);
    dynamics::compute_all_terms(&model, &mut data, q.as_slice(), v.as_slice())?;
    ctrl.add_task(
        Box::new(ComTask::new(
            model.nv,
            data.com + Vector3::new(0.0, 0.02, 0.0),
            50.0,
        )),
        1.0,
    )?;
    ctrl.add_task(Box::new(PostureTask::new(&model, q.as_slice(), 30.0)), 0.05)?;
    ctrl.add_task(Box::new(AngularMomentumTask::new(model.nv, 5.0)), 0.05)?;

    // The loop (allocation-free after the first tick): state in, torques out.
    for tick in 0..5 {
        let cmd = ctrl.step(q.as_slice(), v.as_slice())?;
        println!(
            "tick {tick}: {:?} by {:?} ({} active-set rounds, {} clarabel iterations), {:.0} µs; \
             τ_knee = {:+.2} N·m, Σf_z = {:.1} N",
            cmd.status,
            cmd.stats.path,
            cmd.stats.active_set_rounds,
            cmd.stats.iterations,
            cmd.stats.assemble_us + cmd.stats.solve_us,
            cmd.tau[3],
            cmd.forces.iter().map(|f| f.z).sum::<f64>()
        );
    }
    Ok(())
}
