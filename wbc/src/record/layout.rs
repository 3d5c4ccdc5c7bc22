//! The recording's default layout (blueprint) and the names of its plot series.

use dynamics::Model;

/// Scale of force arrows (m per N).
pub const FORCE_SCALE: f64 = 0.002;
/// Scale of the push arrow (m per N).
pub const PUSH_SCALE: f64 = 0.005;

/// The default layout: the 3-D scene on the left, the QP, torque, tracking, prediction and
/// energy plots in a grid on the right.
pub fn default_layout() -> rerun::blueprint::Blueprint {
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

/// The series names of each multi-series plot.
pub fn series_names(model: &Model) -> Vec<(&'static str, Vec<String>)> {
    let joints = model.actuated_joint_names();
    vec![
        (
            "plots/torque/applied",
            joints.iter().map(|j| format!("{j} (N·m)")).collect(),
        ),
        (
            "plots/torque/utilisation",
            joints.iter().map(|j| format!("{j} |τ|/limit")).collect(),
        ),
        (
            "plots/qp/time_us",
            vec!["solve (µs)".into(), "assembly (µs)".into()],
        ),
        (
            "plots/qp/iterations",
            vec![
                "clarabel iterations".into(),
                "active-set rounds".into(),
                "active inequality rows".into(),
            ],
        ),
        (
            "plots/energy",
            vec!["kinetic (J)".into(), "potential (J)".into()],
        ),
        (
            "plots/prediction/qdd",
            if model.has_free_flyer() {
                vec![
                    "base linear q̈ error RMS (m/s²)".into(),
                    "base angular q̈ error RMS (rad/s²)".into(),
                    "joint q̈ error RMS (rad/s²)".into(),
                ]
            } else {
                vec!["joint q̈ error RMS (rad/s²)".into()]
            },
        ),
    ]
}
