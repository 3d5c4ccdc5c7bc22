//! Rerun recordings (layout of DESIGN.md): timelines `sim_time` and `tick`; `world/robot/<link>`
//! transforms with the URDF's visual primitives; `world/com`, `world/capture_point`,
//! `world/support_polygon`; `world/contacts/<point>` (QP) and `world/contacts_sim/<point>` (plant)
//! force arrows; `world/push`; time series under `plots/`.

use crate::controller::{Command, Controller};
use dynamics::Model;
use nalgebra::{Vector2, Vector3};
use sim::Simulator;

/// Scale of force arrows (m per N).
const FORCE_SCALE: f32 = 0.002;

/// The default layout (blueprint): the 3-D scene on the left, the QP, torque, tracking, prediction
/// and energy plots in a grid on the right.
fn default_layout() -> rerun::blueprint::Blueprint {
    use rerun::blueprint::{
        Blueprint, ContainerLike, Grid, Horizontal, Spatial3DView, TimeSeriesView,
    };
    let plot = |name: &str, origin: &str| -> ContainerLike {
        TimeSeriesView::new(name).with_origin(origin).into()
    };
    let plots = Grid::new([
        plot("QP time (µs)", "/plots/qp/time_us"),
        plot("QP iterations and active set", "/plots/qp/iterations"),
        plot(
            "QP path (0 active set, 1 clarabel, 2 fallback)",
            "/plots/qp/status",
        ),
        plot("joint torques (N·m)", "/plots/torque/applied"),
        plot("torque / limit", "/plots/torque/utilisation"),
        plot("task errors", "/plots/tracking"),
        plot("plant vs prediction", "/plots/prediction"),
        plot("energy (J)", "/plots/energy"),
    ])
    .with_grid_columns(2);
    let scene: ContainerLike = Spatial3DView::new("robot, CoM, capture point, forces")
        .with_origin("/world")
        .into();
    Blueprint::new(Horizontal::new([scene, plots.into()]).with_column_shares([0.5, 0.5]))
}

/// A recording being written.
pub struct Recorder {
    rec: rerun::RecordingStream,
    path: String,
    link_frames: Vec<(usize, String)>,
    point_names: Vec<String>,
    tracking_named: bool,
}

fn quat(r: &nalgebra::Matrix3<f64>) -> rerun::Quaternion {
    let q = nalgebra::UnitQuaternion::from_rotation_matrix(
        &nalgebra::Rotation3::from_matrix_unchecked(*r),
    );
    rerun::Quaternion::from_xyzw([q.i as f32, q.j as f32, q.k as f32, q.w as f32])
}

fn v3(v: &Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

impl Recorder {
    /// Opens `path` for writing (fails at once on an unwritable path) and logs the static scene:
    /// the robot's visual geometry from its URDF.
    pub fn create(
        path: &str,
        model: &Model,
        urdf_text: &str,
        point_names: Vec<String>,
    ) -> Result<Recorder, String> {
        // Fail before the run on an unwritable path.
        std::fs::File::create(path).map_err(|e| format!("cannot write recording '{path}': {e}"))?;
        let rec = rerun::RecordingStreamBuilder::new("wbc")
            .save(path)
            .map_err(|e| format!("cannot write recording '{path}': {e}"))?;
        Self::with_stream(rec, path.to_string(), model, urdf_text, point_names)
    }

    /// Streams to a viewer: spawned (`spawn`) or a running one at `addr`.
    pub fn live(
        spawn: bool,
        addr: Option<&str>,
        model: &Model,
        urdf_text: &str,
        point_names: Vec<String>,
    ) -> Result<Recorder, String> {
        let b = rerun::RecordingStreamBuilder::new("wbc");
        let rec = if spawn {
            b.spawn().map_err(|e| format!("cannot spawn the Rerun viewer (is `rerun` installed? pip install rerun-sdk==0.36.3): {e}"))?
        } else {
            let url = addr
                .unwrap_or("rerun+http://127.0.0.1:9876/proxy")
                .to_string();
            b.connect_grpc_opts(url)
                .map_err(|e| format!("cannot connect to the viewer: {e}"))?
        };
        Self::with_stream(
            rec,
            if spawn {
                "viewer".into()
            } else {
                addr.unwrap_or("127.0.0.1:9876").into()
            },
            model,
            urdf_text,
            point_names,
        )
    }

    fn with_stream(
        rec: rerun::RecordingStream,
        path: String,
        model: &Model,
        urdf_text: &str,
        point_names: Vec<String>,
    ) -> Result<Recorder, String> {
        let mut link_frames = Vec::new();
        let robot = urdf_rs::read_from_string(urdf_text).map_err(|e| e.to_string())?;
        let log = |r: Result<(), rerun::RecordingStreamError>| r.map_err(|e| e.to_string());
        log(rec.log_static("world", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP()))?;
        log(default_layout().send(&rec, rerun::blueprint::BlueprintActivation::default()))?;
        for link in &robot.links {
            let Ok(fid) = model.frame_id(&link.name) else {
                continue;
            };
            let base = format!("world/robot/{}", link.name);
            for (k, vis) in link.visual.iter().enumerate() {
                let ent = format!("{base}/visual_{k}");
                let o = &vis.origin;
                let r =
                    dynamics::spatial::rpy_to_matrix(&Vector3::new(o.rpy[0], o.rpy[1], o.rpy[2]));
                let t = [o.xyz[0] as f32, o.xyz[1] as f32, o.xyz[2] as f32];
                log(rec.log_static(
                    ent.as_str(),
                    &rerun::Transform3D::from_translation_rotation(t, quat(&r)),
                ))?;
                let color = vis
                    .material
                    .as_ref()
                    .and_then(|m| m.color.as_ref())
                    .map(|c| {
                        rerun::Color::from_unmultiplied_rgba(
                            (c.rgba[0] * 255.0) as u8,
                            (c.rgba[1] * 255.0) as u8,
                            (c.rgba[2] * 255.0) as u8,
                            255,
                        )
                    })
                    .unwrap_or(rerun::Color::from_rgb(160, 160, 170));
                let res = match &vis.geometry {
                    urdf_rs::Geometry::Box { size } => rec.log_static(
                        ent.as_str(),
                        &rerun::Boxes3D::from_half_sizes([[
                            size[0] as f32 / 2.0,
                            size[1] as f32 / 2.0,
                            size[2] as f32 / 2.0,
                        ]])
                        .with_colors([color])
                        .with_fill_mode(rerun::FillMode::Solid),
                    ),
                    urdf_rs::Geometry::Cylinder { radius, length }
                    | urdf_rs::Geometry::Capsule { radius, length } => rec.log_static(
                        ent.as_str(),
                        &rerun::Cylinders3D::from_lengths_and_radii(
                            [*length as f32],
                            [*radius as f32],
                        )
                        .with_colors([color]),
                    ),
                    urdf_rs::Geometry::Sphere { radius } => rec.log_static(
                        ent.as_str(),
                        &rerun::Ellipsoids3D::from_radii([*radius as f32])
                            .with_colors([color])
                            .with_fill_mode(rerun::FillMode::Solid),
                    ),
                    urdf_rs::Geometry::Mesh { .. } => Ok(()),
                };
                log(res)?;
            }
            link_frames.push((fid, base));
        }
        let series = |ent: &str, names: Vec<String>| {
            rec.log_static(ent, &rerun::SeriesLines::new().with_names(names))
        };
        let joints: Vec<String> = model
            .actuated_joint_names()
            .iter()
            .map(|s| s.to_string())
            .collect();
        log(series(
            "plots/torque/applied",
            joints.iter().map(|j| format!("{j} (N·m)")).collect(),
        ))?;
        log(series(
            "plots/torque/utilisation",
            joints.iter().map(|j| format!("{j} |τ|/limit")).collect(),
        ))?;
        log(series(
            "plots/qp/time_us",
            vec!["solve (µs)".into(), "assembly (µs)".into()],
        ))?;
        log(series(
            "plots/qp/iterations",
            vec![
                "clarabel iterations".into(),
                "active-set rounds".into(),
                "active inequality rows".into(),
            ],
        ))?;
        log(series(
            "plots/energy",
            vec!["kinetic (J)".into(), "potential (J)".into()],
        ))?;
        log(series(
            "plots/prediction",
            vec!["‖q̈_plant − q̈_QP‖".into(), "‖F_plant − F_QP‖ (N)".into()],
        ))?;
        Ok(Recorder {
            rec,
            path,
            link_frames,
            point_names,
            tracking_named: false,
        })
    }

    /// Where the recording goes.
    pub fn path(&self) -> &str {
        &self.path
    }

    /// Logs one tick (after the controller returned: never inside the control path).
    #[allow(clippy::too_many_arguments)]
    pub fn log_tick(
        &mut self,
        tick: usize,
        t: f64,
        ctrl: &Controller,
        cmd: &Command,
        plant: &Simulator,
        hull: &[Vector2<f64>],
        xi: &Vector2<f64>,
        _mass: f64,
    ) {
        let rec = &self.rec;
        rec.set_time_sequence("tick", tick as i64);
        rec.set_duration_secs("sim_time", t);
        let model = plant.model();
        let d = plant.data();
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
        let cd = ctrl.data();
        let _ = rec.log(
            "world/com",
            &rerun::Points3D::new([v3(&cd.com)])
                .with_radii([0.02])
                .with_colors([rerun::Color::from_rgb(255, 40, 40)]),
        );
        let _ = rec.log(
            "world/capture_point",
            &rerun::Points3D::new([[xi.x as f32, xi.y as f32, 0.0]])
                .with_radii([0.015])
                .with_colors([rerun::Color::from_rgb(40, 200, 40)]),
        );
        if hull.len() >= 3 {
            let mut strip: Vec<[f32; 3]> = hull
                .iter()
                .map(|p| [p.x as f32, p.y as f32, 0.001])
                .collect();
            strip.push(strip[0]);
            let _ = rec.log("world/support_polygon", &rerun::LineStrips3D::new([strip]));
        }
        let sim_points = plant.contact_points();
        for (k, name) in self.point_names.iter().enumerate() {
            let Some(p) = sim_points.get(k) else { continue };
            let origin = d.o_m_i[p.body].act_point(&p.point);
            if let Some(f) = cmd.forces.get(k) {
                let _ = rec.log(
                    format!("world/contacts/{name}"),
                    &rerun::Arrows3D::from_vectors([v3(&(f * FORCE_SCALE as f64))])
                        .with_origins([v3(&origin)])
                        .with_colors([rerun::Color::from_rgb(60, 120, 255)]),
                );
            }
            let fs = plant.mean_contact_forces()[k];
            let _ = rec.log(
                format!("world/contacts_sim/{name}"),
                &rerun::Arrows3D::from_vectors([v3(&(fs * FORCE_SCALE as f64))])
                    .with_origins([v3(&origin)])
                    .with_colors([rerun::Color::from_rgb(255, 160, 0)]),
            );
        }
        let active: Vec<_> = plant.pushes().iter().filter(|p| p.active(t)).collect();
        if let Some(p) = active.first() {
            let o = d.o_m_i[p.body].act_point(&p.point);
            let _ = rec.log(
                "world/push",
                &rerun::Arrows3D::from_vectors([v3(&(p.force * 0.005))])
                    .with_origins([v3(&(o - p.force * 0.005))])
                    .with_colors([rerun::Color::from_rgb(255, 0, 255)]),
            );
        } else {
            let _ = rec.log("world/push", &rerun::Clear::flat());
        }
        let s = &cmd.stats;
        let _ = rec.log(
            "plots/qp/time_us",
            &rerun::Scalars::new([s.solve_us, s.assemble_us]),
        );
        let _ = rec.log(
            "plots/qp/iterations",
            &rerun::Scalars::new([
                s.iterations as f64,
                s.active_set_rounds as f64,
                s.active_rows as f64,
            ]),
        );
        let _ = rec.log("plots/qp/objective", &rerun::Scalars::single(s.objective));
        let _ = rec.log(
            "plots/qp/status",
            &rerun::Scalars::single(match (cmd.status.is_solved(), s.path) {
                (true, crate::SolvePath::ActiveSet) => 0.0,
                (true, _) => 1.0,
                (false, _) => 2.0,
            }),
        );
        // One entity per plot, several series each (the viewer draws one view per entity).
        let tau = plant.last_report().tau_applied.as_slice();
        let _ = rec.log(
            "plots/torque/applied",
            &rerun::Scalars::new(tau.iter().copied()),
        );
        let lim = ctrl.torque_limits();
        let _ = rec.log(
            "plots/torque/utilisation",
            &rerun::Scalars::new(tau.iter().zip(lim.iter()).map(|(t, l)| t.abs() / l)),
        );
        if !self.tracking_named {
            let names: Vec<String> = ctrl
                .tasks()
                .iter()
                .map(|e| format!("{} error", e.task.name()))
                .collect();
            let _ = rec.log_static(
                "plots/tracking",
                &rerun::SeriesLines::new().with_names(names),
            );
            self.tracking_named = true;
        }
        let errs: Vec<f64> = ctrl.tasks().iter().map(|e| e.task.error().norm()).collect();
        let _ = rec.log("plots/tracking", &rerun::Scalars::new(errs));
        let rep = plant.last_report();
        let e_qdd = (&rep.qdd_mean - &cmd.qdd).norm();
        let e_f: f64 = plant
            .mean_contact_forces()
            .iter()
            .zip(&cmd.forces)
            .map(|(a, b)| (a - b).norm_squared())
            .sum::<f64>()
            .sqrt();
        let _ = rec.log("plots/prediction", &rerun::Scalars::new([e_qdd, e_f]));
        let (ke, pe) = (
            dynamics::kinetic_energy(model, d),
            dynamics::potential_energy(model, d),
        );
        let _ = rec.log("plots/energy", &rerun::Scalars::new([ke, pe]));
    }

    /// Flushes everything written so far to the sink; an error means the recording is incomplete
    /// (for example a full disk): what was written before it still decodes.
    pub fn flush(&self) -> Result<(), String> {
        self.rec
            .flush_blocking()
            .map_err(|e| format!("recording '{}' is incomplete: {e}", self.path))
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        let _ = self.rec.flush_blocking();
    }
}
