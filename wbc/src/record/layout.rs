//! The recording's default layout (blueprint) and the names of its plot series.

use dynamics::Model;

/// Scale of force arrows (m per N).
pub const FORCE_SCALE: f64 = 0.002;
/// Scale of the push arrow (m per N).
pub const PUSH_SCALE: f64 = 0.005;

/// The plots of the default layout: (title, origin).
const PLOTS: [(&str, &str); 9] = [
    ("QP time (µs)", "/plots/qp/time_us"),
    ("QP iterations and active set", "/plots/qp/iterations"),
    (
        "QP path (0 active set, 1 clarabel, 2 fallback)",
        "/plots/qp/status",
    ),
    ("joint torques (N·m)", "/plots/torque/applied"),
    ("torque / limit", "/plots/torque/utilisation"),
    ("task errors", "/plots/tracking"),
    ("plant vs prediction", "/plots/prediction"),
    ("energy (J)", "/plots/energy"),
    (
        "bearing points per sole (fewer: rolling on an edge or corner)",
        "/plots/support",
    ),
];

/// Where the 3-D view's eye starts (world, m): an orbital eye at `position` looking at
/// `look_target`, z up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Eye {
    /// The eye's position.
    pub position: [f32; 3],
    /// The point it looks at and orbits around.
    pub look_target: [f32; 3],
}

impl Eye {
    /// The eye that frames `points` (the robot's link origins and its support polygon): it looks
    /// at the centre `c` of their bounding box from the front-right and above, along
    /// `d = (1.0, −1.2, 0.55)/‖·‖`, at the distance `2.2 r + 0.3 m` (r the box's half-diagonal),
    /// which keeps a sphere of radius r inside the viewer's 3-D field of view with a margin.
    pub fn framing(points: &[[f64; 3]]) -> Option<Eye> {
        let finite: Vec<&[f64; 3]> = points
            .iter()
            .filter(|p| p.iter().all(|x| x.is_finite()))
            .collect();
        if finite.is_empty() {
            return None;
        }
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in &finite {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let c: [f64; 3] = std::array::from_fn(|k| 0.5 * (lo[k] + hi[k]));
        let r = (0..3)
            .map(|k| (0.5 * (hi[k] - lo[k])).powi(2))
            .sum::<f64>()
            .sqrt();
        let d = [1.0, -1.2, 0.55];
        let n = d.iter().map(|x| x * x).sum::<f64>().sqrt();
        let dist = 2.2 * r + 0.3;
        Some(Eye {
            position: std::array::from_fn(|k| (c[k] + dist * d[k] / n) as f32),
            look_target: c.map(|x| x as f32),
        })
    }
}

/// A blueprint id (`container/<id>`, `view/<id>`): a fixed UUID per part of the layout, so that
/// every recording has the same layout ids.
fn part_id(k: u128) -> (String, rerun::external::re_sdk_types::datatypes::Uuid) {
    let v = 0x7762_6300_0000_4000_8000_0000_0000_0000_u128 | k;
    let b = v.to_be_bytes();
    let hex: String = b.iter().map(|x| format!("{x:02x}")).collect();
    let s = format!(
        "{}-{}-{}-{}-{}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    );
    (
        s,
        rerun::external::re_sdk_types::datatypes::Uuid { bytes: b },
    )
}

/// Logs the layout's containers, views, viewport and (if given) the 3-D view's eye to the
/// blueprint stream `bp`.
fn log_layout(bp: &rerun::RecordingStream, eye: Option<&Eye>) -> rerun::RecordingStreamResult<()> {
    use rerun::external::re_sdk_types::blueprint::archetypes::{
        ContainerBlueprint, EyeControls3D, ViewBlueprint, ViewContents, ViewportBlueprint,
    };
    use rerun::external::re_sdk_types::blueprint::components::{
        ColumnShare, ContainerKind, GridColumns, IncludedContent, QueryExpression, RootContainer,
        ViewClass,
    };
    use rerun::external::re_sdk_types::components::{Name, Position3D, Vector3D};
    bp.set_time_sequence("blueprint", 0);
    let view = |id: &str, class: &str, name: &str, origin: &str| {
        bp.log(
            format!("view/{id}/ViewContents"),
            &ViewContents::new([QueryExpression("$origin/**".into())]),
        )?;
        bp.log(
            format!("view/{id}"),
            &ViewBlueprint::new(ViewClass(class.into()))
                .with_display_name(Name(name.into()))
                .with_space_origin(origin),
        )
    };
    let (scene, _) = part_id(1);
    view(&scene, "3D", "robot, CoM, capture point, forces", "/world")?;
    if let Some(e) = eye {
        bp.log(
            format!("view/{scene}/EyeControls3D"),
            &EyeControls3D::new()
                .with_position(Position3D::from(e.position))
                .with_look_target(Position3D::from(e.look_target))
                .with_eye_up(Vector3D::from([0.0, 0.0, 1.0])),
        )?;
    }
    let mut plots = Vec::new();
    for (k, (name, origin)) in PLOTS.iter().enumerate() {
        let (id, _) = part_id(10 + k as u128);
        view(&id, "TimeSeries", name, origin)?;
        plots.push(IncludedContent(format!("view/{id}").into()));
    }
    let (grid, _) = part_id(2);
    bp.log(
        format!("container/{grid}"),
        &ContainerBlueprint::new(ContainerKind::Grid)
            .with_contents(plots)
            .with_grid_columns(GridColumns(2.into())),
    )?;
    let (root, root_uuid) = part_id(3);
    bp.log(
        format!("container/{root}"),
        &ContainerBlueprint::new(ContainerKind::Horizontal)
            .with_contents([
                IncludedContent(format!("view/{scene}").into()),
                IncludedContent(format!("container/{grid}").into()),
            ])
            .with_col_shares([ColumnShare(0.5.into()), ColumnShare(0.5.into())]),
    )?;
    bp.log(
        "viewport",
        &ViewportBlueprint::new().with_root_container(RootContainer(root_uuid)),
    )?;
    Ok(())
}

/// Sends the default layout to `rec`: the 3-D scene on the left (its eye at `eye` if given, else
/// the viewer's own choice), the QP, torque, tracking, prediction and energy plots in a grid on
/// the right. The layout is written archetype by archetype (rerun 0.36's `Blueprint` builder has
/// no way to set a view's eye).
pub fn send_default_layout(
    rec: &rerun::RecordingStream,
    eye: Option<&Eye>,
) -> rerun::RecordingStreamResult<()> {
    use rerun::external::re_log_types::{BlueprintActivationCommand, RecordingId};
    let app = rec
        .store_info()
        .map(|i| i.application_id().clone())
        .unwrap_or_else(|| "wbc".into());
    let (bp, storage) = rerun::RecordingStreamBuilder::new(app)
        .recording_id(RecordingId::random())
        .blueprint()
        .memory()?;
    log_layout(&bp, eye)?;
    let msgs = storage.take();
    let Some(blueprint_id) = msgs.first().map(|m| m.store_id().clone()) else {
        return Ok(());
    };
    rec.send_blueprint(
        msgs,
        BlueprintActivationCommand {
            blueprint_id,
            make_active: true,
            make_default: true,
        },
    );
    Ok(())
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
            "plots/qp/level_time_us",
            (0..crate::controller::TIMED_LEVELS)
                .map(|k| match k {
                    k if k + 1 == crate::controller::TIMED_LEVELS => format!("levels {k}+ (µs)"),
                    k => format!("level {k} (µs)"),
                })
                .collect(),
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
