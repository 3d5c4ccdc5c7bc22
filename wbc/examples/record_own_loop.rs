//! Logging your own control loop to Rerun with the project's layout (feature `record`, no
//! simulator): a controller on your robot, your state estimate, and a [`Recorder`] that writes
//! each tick after `step` returned. Here the "robot" is the built-in biped's URDF, held at its
//! standing state while the CoM reference sways sideways.
//!
//! `cargo run --release -p wbc --no-default-features --features record --example record_own_loop`
//! then `rerun own_loop.rrd`.

use dynamics::{BuildOptions, Model};
use nalgebra::{DVector, Vector3};
use tasks::{ComTask, Contact, ContactShape, PostureTask, VectorReference};
use wbc::record::{Recorder, TickFrame};
use wbc::{Controller, Settings};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let urdf = include_str!("../../robots/biped/biped.urdf");
    let model = Model::from_urdf_str(
        urdf,
        BuildOptions {
            floating_base: true,
        },
    )?;
    let mut ctrl = Controller::new(model.clone(), Settings::default());
    let corners: Vec<_> = [(0.11, 0.06), (0.11, -0.06), (-0.11, 0.06), (-0.11, -0.06)]
        .iter()
        .map(|&(x, y)| Vector3::new(x, y, 0.0))
        .collect();
    for (name, frame) in [("left_foot", "l_sole"), ("right_foot", "r_sole")] {
        let shape = ContactShape::Surface(corners.clone());
        let contact = Contact::new(
            &model,
            name,
            model.frame_id(frame)?,
            shape,
            0.8,
            0.0,
            1500.0,
        );
        ctrl.add_contact(contact, 0.0)?;
    }
    let mut q = dynamics::neutral(&model);
    for (joint, angle) in [
        ("l_hip_pitch", -0.35),
        ("l_knee", 0.7),
        ("l_ankle_pitch", -0.35),
        ("r_hip_pitch", -0.35),
        ("r_knee", 0.7),
        ("r_ankle_pitch", -0.35),
    ] {
        q[model.joints[model.joint_id(joint)?].idx_q] = angle;
    }
    let mut data = dynamics::Data::new(&model);
    dynamics::update_placements(&model, &mut data, q.as_slice())?;
    let sole = dynamics::kinematics::frame_placement_of(&model, &data, model.frame_id("l_sole")?);
    q[2] = -sole.translation.z;
    let v = DVector::zeros(model.nv);
    dynamics::compute_all_terms(&model, &mut data, q.as_slice(), v.as_slice())?;
    let com0 = data.com;
    ctrl.add_task(Box::new(ComTask::new(model.nv, com0, 50.0)), 1.0)?;
    ctrl.add_task(Box::new(PostureTask::new(&model, q.as_slice(), 30.0)), 0.05)?;

    let mut recorder = Recorder::create("own_loop.rrd", &model, urdf)?;
    for tick in 0..2000 {
        let t = tick as f64 * 1e-3;
        // Your trajectory: a 2 cm lateral sway of the CoM at 0.5 Hz.
        let w = std::f64::consts::TAU * 0.5;
        let y = |s: f64| DVector::from_column_slice(&[0.0, s, 0.0]);
        let reference = VectorReference {
            position: DVector::from_column_slice(com0.as_slice()) + y(0.02 * (w * t).sin()),
            velocity: y(0.02 * w * (w * t).cos()),
            acceleration: y(-0.02 * w * w * (w * t).sin()),
        };
        ctrl.set_reference("com", &reference)?;
        // Your state estimate would go here; this example holds the standing state.
        ctrl.step(q.as_slice(), v.as_slice())?;
        // After the tick, outside the control path.
        recorder.log_tick(&TickFrame::of_controller(tick, t, &ctrl));
    }
    recorder.flush()?;
    println!(
        "wrote own_loop.rrd ({} ticks); view it with `rerun own_loop.rrd`",
        2000
    );
    Ok(())
}
