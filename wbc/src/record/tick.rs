//! Logging one tick: the scene (links, CoM, capture point, support polygon, forces, push) and the
//! plots (QP, torques, task errors, plant versus prediction, energy).

use super::layout::{FORCE_SCALE, PUSH_SCALE};
use super::scene::{quat, v3};
use super::Recorder;
use crate::contact_wrench::{foot_wrench, wrench_error};
use crate::controller::Controller;
use crate::SolvePath;
use dynamics::Data;
use nalgebra::{Vector2, Vector3};

/// What the plant did over the last control period: a simulator's state or a robot's
/// measurements.
#[derive(Clone, Copy, Debug)]
pub struct PlantFrame<'a> {
    /// The plant's kinematics (after forward kinematics of its state): link transforms and energy.
    pub data: &'a Data,
    /// World position of each contact point, in the controller's point order.
    pub contact_points: &'a [Vector3<f64>],
    /// Mean force of each contact point over the period (world, N).
    pub contact_forces: &'a [Vector3<f64>],
    /// Torques the actuators applied (N·m).
    pub tau_applied: &'a [f64],
    /// Mean generalised acceleration over the period.
    pub qdd: &'a [f64],
    /// The push being applied, `(point, force)` in world coordinates.
    pub push: Option<(Vector3<f64>, Vector3<f64>)>,
}

/// One tick to log: the controller after its step, the balance quantities, and the plant if
/// there is one.
#[derive(Clone, Copy)]
pub struct TickFrame<'a> {
    /// Tick index (the `tick` timeline).
    pub tick: usize,
    /// Time (s, the `sim_time` timeline).
    pub time: f64,
    /// The controller after [`Controller::step`] (its command, data, tasks and contacts).
    pub controller: &'a Controller,
    /// The capture point `ξ = c + ċ/ω` on the ground, if computed.
    pub capture_point: Option<Vector2<f64>>,
    /// The support polygon (convex, counter-clockwise), possibly empty.
    pub support_polygon: &'a [Vector2<f64>],
    /// The plant, if there is one.
    pub plant: Option<PlantFrame<'a>>,
}

impl<'a> TickFrame<'a> {
    /// A frame from the controller alone (a user's own loop on a real robot): links and forces
    /// from the controller's state, the capture point from its CoM, no plant.
    pub fn of_controller(tick: usize, time: f64, controller: &'a Controller) -> Self {
        let d = controller.data();
        let g = -controller.model().gravity.z;
        let omega = (g / d.com.z.max(1e-3)).sqrt();
        TickFrame {
            tick,
            time,
            controller,
            capture_point: Some(Vector2::new(
                d.com.x + d.vcom.x / omega,
                d.com.y + d.vcom.y / omega,
            )),
            support_polygon: &[],
            plant: None,
        }
    }
}

impl Recorder {
    /// Logs one tick (after the controller returned: never inside the control path). Logging
    /// errors (a closed viewer) are ignored here; [`Recorder::flush`] reports them.
    pub fn log_tick(&mut self, frame: &TickFrame) {
        self.rec.set_time_sequence("tick", frame.tick as i64);
        self.rec.set_duration_secs("sim_time", frame.time);
        if !self.framed {
            self.frame_the_robot(frame);
        }
        self.log_scene(frame);
        self.log_contacts(frame);
        self.log_qp(frame);
        self.log_torques(frame);
        self.log_tracking(frame);
        self.log_prediction_and_energy(frame);
    }

    /// At the first tick: the layout again, its 3-D eye framing the robot's links and its support
    /// polygon as they stand ([`super::Eye::framing`]).
    fn frame_the_robot(&mut self, frame: &TickFrame) {
        let ctrl = frame.controller;
        let d = frame.plant.map_or(ctrl.data(), |p| p.data);
        let mut points: Vec<[f64; 3]> = self
            .link_frames
            .iter()
            .map(|(fid, _)| {
                let t = dynamics::kinematics::frame_placement_of(ctrl.model(), d, *fid).translation;
                [t.x, t.y, t.z]
            })
            .collect();
        points.extend(frame.support_polygon.iter().map(|p| [p.x, p.y, 0.0]));
        if let Some(eye) = super::Eye::framing(&points) {
            let _ = super::layout::send_default_layout(&self.rec, Some(&eye));
            self.framed = true;
        }
    }

    /// Link transforms, CoM, capture point, support polygon and push.
    fn log_scene(&self, frame: &TickFrame) {
        let (rec, ctrl) = (&self.rec, frame.controller);
        let model = ctrl.model();
        let d = frame.plant.map_or(ctrl.data(), |p| p.data);
        for (fid, ent) in &self.link_frames {
            let m = dynamics::kinematics::frame_placement_of(model, d, *fid);
            let _ = rec.log(
                ent.as_str(),
                &rerun::Transform3D::from_translation_rotation(
                    v3(&m.translation),
                    quat(&m.rotation),
                ),
            );
        }
        let _ = rec.log(
            "world/com",
            &rerun::Points3D::new([v3(&ctrl.data().com)])
                .with_radii([0.02])
                .with_colors([rerun::Color::from_rgb(255, 40, 40)]),
        );
        if let Some(xi) = frame.capture_point {
            let _ = rec.log(
                "world/capture_point",
                &rerun::Points3D::new([[xi.x as f32, xi.y as f32, 0.0]])
                    .with_radii([0.015])
                    .with_colors([rerun::Color::from_rgb(40, 200, 40)]),
            );
        }
        if frame.support_polygon.len() >= 3 {
            let mut strip: Vec<[f32; 3]> = frame
                .support_polygon
                .iter()
                .map(|p| [p.x as f32, p.y as f32, 0.001])
                .collect();
            strip.push(strip[0]);
            let _ = rec.log("world/support_polygon", &rerun::LineStrips3D::new([strip]));
        }
        match frame.plant.and_then(|p| p.push) {
            Some((point, force)) => {
                let _ = rec.log(
                    "world/push",
                    &rerun::Arrows3D::from_vectors([v3(&(force * PUSH_SCALE))])
                        .with_origins([v3(&(point - force * PUSH_SCALE))])
                        .with_colors([rerun::Color::from_rgb(255, 0, 255)]),
                );
            }
            None => {
                let _ = rec.log("world/push", &rerun::Clear::flat());
            }
        }
    }

    /// QP force arrows at each contact point (`world/contacts/<contact>_<k>`, grey on a point the
    /// rolling support counts as lifted) and the plant's (`world/contacts_sim/...`); each sole's
    /// number of bearing points (`plots/support/<contact>`, [`tasks::support`]).
    fn log_contacts(&self, frame: &TickFrame) {
        let (rec, ctrl) = (&self.rec, frame.controller);
        let (model, d) = (ctrl.model(), ctrl.data());
        let forces = &ctrl.command().forces;
        let mut p = 0;
        for c in ctrl.contacts() {
            let bearing = (0..c.n_points()).filter(|&k| !c.is_lifted(k)).count();
            let _ = rec.log(
                format!("plots/support/{}", c.name),
                &rerun::Scalars::single(bearing as f64),
            );
            let placement = dynamics::kinematics::frame_placement_of(model, d, c.frame);
            for (k, local) in c.local_points().iter().enumerate() {
                let name = format!("{}_{k}", c.name);
                let origin = frame
                    .plant
                    .and_then(|pl| pl.contact_points.get(p).copied())
                    .unwrap_or_else(|| placement.act_point(local));
                if let Some(f) = forces.get(p) {
                    let _ = rec.log(
                        format!("world/contacts/{name}"),
                        &rerun::Arrows3D::from_vectors([v3(&(f * FORCE_SCALE))])
                            .with_origins([v3(&origin)])
                            .with_colors([if c.is_lifted(k) {
                                rerun::Color::from_rgb(150, 150, 150)
                            } else {
                                rerun::Color::from_rgb(60, 120, 255)
                            }]),
                    );
                }
                if let Some(fs) = frame.plant.and_then(|pl| pl.contact_forces.get(p)) {
                    let _ = rec.log(
                        format!("world/contacts_sim/{name}"),
                        &rerun::Arrows3D::from_vectors([v3(&(fs * FORCE_SCALE))])
                            .with_origins([v3(&origin)])
                            .with_colors([rerun::Color::from_rgb(255, 160, 0)]),
                    );
                }
                p += 1;
            }
        }
    }

    /// Solve time (and each priority level's, with more than one), iterations and rounds,
    /// objective, path.
    fn log_qp(&self, frame: &TickFrame) {
        let rec = &self.rec;
        let cmd = frame.controller.command();
        let s = &cmd.stats;
        let _ = rec.log(
            "plots/qp/time_us",
            &rerun::Scalars::new([s.solve_us, s.assemble_us]),
        );
        let levels = frame
            .controller
            .n_levels()
            .min(crate::controller::TIMED_LEVELS);
        if levels > 1 {
            let _ = rec.log(
                "plots/qp/level_time_us",
                &rerun::Scalars::new(s.level_us[..levels].iter().copied()),
            );
        }
        let _ = rec.log(
            "plots/qp/iterations",
            &rerun::Scalars::new([
                s.iterations as f64,
                s.active_set_rounds as f64,
                s.active_rows as f64,
            ]),
        );
        let _ = rec.log("plots/qp/objective", &rerun::Scalars::single(s.objective));
        let path = match (cmd.status.is_solved(), s.path) {
            (true, SolvePath::ActiveSet) => 0.0,
            (true, _) => 1.0,
            (false, _) => 2.0,
        };
        let _ = rec.log("plots/qp/status", &rerun::Scalars::single(path));
    }

    /// Applied torques (the plant's, else the command's) and their share of the limits.
    fn log_torques(&self, frame: &TickFrame) {
        let ctrl = frame.controller;
        let tau = frame
            .plant
            .map_or(ctrl.command().tau.as_slice(), |p| p.tau_applied);
        // One entity per plot, several series each (the viewer draws one view per entity).
        let _ = self.rec.log(
            "plots/torque/applied",
            &rerun::Scalars::new(tau.iter().copied()),
        );
        let lim = ctrl.torque_limits();
        let _ = self.rec.log(
            "plots/torque/utilisation",
            &rerun::Scalars::new(tau.iter().zip(lim).map(|(t, l)| t.abs() / l)),
        );
    }

    /// The norm of every task's error (series named on the first tick).
    fn log_tracking(&mut self, frame: &TickFrame) {
        let tasks = frame.controller.tasks();
        if !self.tracking_named {
            let names: Vec<String> = tasks
                .iter()
                .map(|e| format!("{} error", e.task.name()))
                .collect();
            let _ = self.rec.log_static(
                "plots/tracking",
                &rerun::SeriesLines::new().with_names(names),
            );
            // The per-foot prediction plots (the scene knew only the model, not the contacts).
            for c in frame.controller.contacts() {
                let _ = self.rec.log_static(
                    format!("plots/prediction/foot/{}", c.name),
                    &rerun::SeriesLines::new().with_names([
                        "net force error (N)",
                        "moment error (N·m)",
                        "CoP error (m)",
                    ]),
                );
            }
            self.tracking_named = true;
        }
        let errs: Vec<f64> = tasks.iter().map(|e| e.task.error().norm()).collect();
        let _ = self.rec.log("plots/tracking", &rerun::Scalars::new(errs));
    }

    /// Plant versus prediction (with a plant) and the energy: the q̈ error RMS of the base's
    /// linear (m/s²) and angular (rad/s²) coordinates and of the joints, apart (one RMS over
    /// all would mix units), and each foot's net-force (N), moment (N·m) and CoP (m) error.
    fn log_prediction_and_energy(&self, frame: &TickFrame) {
        let ctrl = frame.controller;
        let model = ctrl.model();
        let cmd = ctrl.command();
        if let Some(p) = frame.plant {
            let rms = |r: std::ops::Range<usize>| {
                let n = r.len().max(1) as f64;
                (r.map(|k| (p.qdd.get(k).copied().unwrap_or(0.0) - cmd.qdd[k]).powi(2))
                    .sum::<f64>()
                    / n)
                    .sqrt()
            };
            let nv = model.nv;
            let off = model.actuated_offset();
            let groups = if model.has_free_flyer() {
                vec![rms(0..3), rms(3..6), rms(off..nv)]
            } else {
                vec![rms(off..nv)]
            };
            let _ = self
                .rec
                .log("plots/prediction/qdd", &rerun::Scalars::new(groups));
            let mut start = 0;
            for c in ctrl.contacts() {
                let r = start..start + c.local_points().len();
                start = r.end;
                if r.end > p.contact_points.len() || r.end > cmd.forces.len() {
                    continue;
                }
                let a = foot_wrench(&p.contact_points[r.clone()], &p.contact_forces[r.clone()]);
                let b = foot_wrench(&p.contact_points[r.clone()], &cmd.forces[r]);
                let (ef, em, ec) = wrench_error(&a, &b);
                let _ = self.rec.log(
                    format!("plots/prediction/foot/{}", c.name),
                    &rerun::Scalars::new([ef, em, ec.unwrap_or(f64::NAN)]),
                );
            }
        }
        let d = frame.plant.map_or(ctrl.data(), |p| p.data);
        let (ke, pe) = (
            dynamics::kinetic_energy(model, d),
            dynamics::potential_energy(model, d),
        );
        let _ = self.rec.log("plots/energy", &rerun::Scalars::new([ke, pe]));
    }
}
