//! From a robot (URDF + robot config) to the balance controller and the plant it stands on.

use crate::controller::{Controller, Settings};
use dynamics::Model;
use nalgebra::Vector3;
use robots::{ContactKind, Robot};
use sim::{ContactPoint, SimConfig, Simulator};
use tasks::{AngularMomentumTask, ComTask, Contact, ContactShape, FrameTask, PostureTask};

/// The balance controller of a robot config: its contacts, and the CoM, torso-orientation,
/// posture and angular-momentum tasks with the config's gains, holding the standing state.
///
/// Its tick has no wall-clock budget ([`Settings::tick_budget`] `None`, the default): a simulated experiment
/// must give the same result on any machine and under any load. Ticks over the control period are
/// still counted (`deadline_misses`), and the plant's `compute_latency` models what a real
/// overrun does; `wbc balance --tick-budget` turns the budget on.
pub fn balance_controller(
    robot: &Robot,
    q0: &[f64],
    dt: f64,
) -> Result<Controller, crate::ControlError> {
    let model = robot.model.clone();
    let g = robot.gains();
    let mut c = Controller::new(
        model.clone(),
        Settings {
            dt,
            force_weight: g.force_weight,
            ..Settings::default()
        },
    );
    for cc in &robot.config.contacts {
        let frame = model.frame_id(&cc.frame)?;
        let shape = match cc.kind {
            ContactKind::Surface => ContactShape::Surface(cc.points()),
            ContactKind::Point => ContactShape::Point,
        };
        c.add_contact(
            Contact::new(
                &model,
                &cc.name,
                frame,
                shape,
                cc.controller_friction(),
                cc.min_normal_force_for(model.total_mass() * -model.gravity.z),
                cc.max_normal_force,
            )
            .with_normal(cc.local_normal()),
            0.0,
        )?;
    }
    let mut data = dynamics::Data::new(&model);
    let v0 = vec![0.0; model.nv];
    dynamics::compute_all_terms(&model, &mut data, q0, &v0)?;
    let mut com = ComTask::new(model.nv, data.com, g.com_kp);
    com.kd = g.com_kd;
    c.add_task(Box::new(com), g.com_weight)?;
    let torso = model.frame_id(&robot.config.torso_frame)?;
    let m = dynamics::kinematics::frame_placement_of(&model, &data, torso);
    let mask = [false, false, false, true, true, true];
    c.add_task(
        Box::new(FrameTask::new(
            "torso",
            &model,
            torso,
            mask,
            m.translation,
            m.rotation,
            g.torso_kp,
        )),
        g.torso_weight,
    )?;
    c.add_task(
        Box::new(PostureTask::new(&model, q0, g.posture_kp)),
        g.posture_weight,
    )?;
    c.add_task(
        Box::new(AngularMomentumTask::new(model.nv, g.angular_momentum_kd)),
        g.angular_momentum_weight,
    )?;
    Ok(c)
}

/// The simulator's contact points: every point of every contact, in the controller's order.
pub fn contact_points(robot: &Robot) -> Result<Vec<ContactPoint>, sim::SimError> {
    let mut pts = Vec::new();
    for cc in &robot.config.contacts {
        for (k, p) in cc.points().iter().enumerate() {
            let mut cp =
                ContactPoint::at_frame(&robot.model, &format!("{}_{k}", cc.name), &cc.frame, *p)?;
            cp.friction = Some(cc.friction);
            pts.push(cp);
        }
    }
    Ok(pts)
}

/// A simulator of the robot standing at `q0` (zero velocity), the plant the model's twin.
pub fn simulator(
    robot: &Robot,
    q0: &[f64],
    config: SimConfig,
    friction: Option<f64>,
) -> Result<Simulator, sim::SimError> {
    plant_simulator(robot, robot.model.clone(), q0, config, friction)
}

/// A simulator of `model` (the robot's, or a perturbed copy: see [`super::plant`]) standing at
/// `q0` with the robot's contact points.
pub fn plant_simulator(
    robot: &Robot,
    model: Model,
    q0: &[f64],
    mut config: SimConfig,
    friction: Option<f64>,
) -> Result<Simulator, sim::SimError> {
    let mut points = contact_points(robot)?;
    if let Some(mu) = friction {
        config.ground.friction = mu;
        for p in &mut points {
            p.friction = Some(mu);
        }
    }
    config.min_base_height = 0.5 * q0[2];
    // Start at the contact law's static penetration, δ = (m g / (n k))^{2/3}, so that the first
    // ticks are not a drop onto the ground.
    let weight = model.total_mass() * (-model.gravity.z);
    let delta = (weight / (points.len().max(1) as f64 * config.contact.stiffness)).powf(2.0 / 3.0);
    let mut q = q0.to_vec();
    if model.has_free_flyer() {
        q[2] -= delta;
    }
    let probes = robots::contact_geometry::body_probes(&robot.urdf_text, &model);
    let mut s = Simulator::new(model, config, points)?;
    // Bodies are judged fallen by their collision geometry, not their origins.
    s.set_body_probes(probes);
    s.set_state(&q, &vec![0.0; robot.model.nv])?;
    Ok(s)
}

/// Contact points closer than this to the ground count as support (m): a foot that the controller
/// holds flat but momentarily unloads stays in the support polygon.
pub const SUPPORT_CLEARANCE: f64 = 2e-3;

/// World positions (x, y) of the contact points touching the ground or within
/// [`SUPPORT_CLEARANCE`] of it.
pub fn support_points(sim: &Simulator) -> Vec<nalgebra::Vector2<f64>> {
    let d = sim.data();
    let ground = sim.config.ground;
    sim.contact_points()
        .iter()
        .map(|p| d.o_m_i[p.body].act_point(&p.point))
        .filter(|w: &Vector3<f64>| ground.distance(w) < SUPPORT_CLEARANCE)
        .map(|w| nalgebra::Vector2::new(w.x, w.y))
        .collect()
}

/// Where a push on `frame` acts: the frame's body and its origin in that body.
pub fn push_target(robot: &Robot, frame: &str) -> Result<(usize, Vector3<f64>), super::LabError> {
    let fid = robot.model.frame_id(frame)?;
    let f = &robot.model.frames[fid];
    let body = f.parent.ok_or_else(|| super::LabError::Option {
        option: "--push-link",
        reason: format!("frame '{frame}' is fixed to the world"),
    })?;
    Ok((body, f.placement.translation))
}

/// A push of `force` (world, N) on the robot's torso frame from `start` for `duration` seconds.
pub fn torso_push(
    robot: &Robot,
    force: Vector3<f64>,
    start: f64,
    duration: f64,
) -> Result<sim::Push, super::LabError> {
    let (body, point) = push_target(robot, &robot.config.torso_frame)?;
    Ok(sim::Push {
        body,
        point,
        force,
        start,
        duration,
    })
}
