//! Built-in robots and the robot-config format (TOML) that names what URDF cannot: contact frames
//! and their corner points, the nominal posture, gains and weights, torque limits where the URDF has
//! none. A user URDF plus such a file works exactly like a built-in robot.
#![warn(missing_docs)]

use dynamics::{BuildOptions, Model};
use nalgebra::{DVector, Vector3};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use thiserror::Error;

pub mod contact_geometry;
pub mod gains;
pub mod meshes;
pub mod starter;
pub mod stepping;

pub use gains::{Gains, GainsConfig, StandingScale};
pub use stepping::{StepGeometry, StepLimits, SteppingConfig};

/// Errors of config loading and validation; each names the offending key or frame.
#[derive(Debug, Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read {path}: {reason}")]
    Io {
        /// Path.
        path: String,
        /// Reason.
        reason: String,
    },
    /// TOML syntax or a wrong/missing key.
    #[error("robot config {path}: {reason}")]
    Parse {
        /// Path.
        path: String,
        /// The TOML parser's message (names the key).
        reason: String,
    },
    /// A key whose value is not allowed.
    #[error("robot config: `{key}` {reason}")]
    Invalid {
        /// The key, e.g. `contacts[0].friction`.
        key: String,
        /// What is wrong.
        reason: String,
    },
    /// The URDF failed to build.
    #[error("URDF {path}: {source}")]
    Model {
        /// Path of the URDF.
        path: String,
        /// The model error.
        source: dynamics::Error,
    },
    /// No built-in robot of that name.
    #[error("unknown built-in robot '{0}' (available: biped, solo12, talos)")]
    UnknownRobot(String),
}

/// How a contact touches the ground.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum ContactKind {
    /// A rectangle in the frame's x–y plane; its four corners are the contact points.
    Surface,
    /// The frame origin is the contact point.
    Point,
}

/// One `[[contacts]]` entry.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactConfig {
    /// Contact name.
    pub name: String,
    /// The frame (URDF link or joint).
    pub frame: String,
    /// Surface or point.
    pub kind: ContactKind,
    /// Surface size `[length along x, width along y]` (m) of the rectangle whose corners are the
    /// contact points, centred on the frame origin unless `offset` moves it.
    pub size: Option<[f64; 2]>,
    /// Where the rectangle (or a point contact's point) sits in the frame (m): a vendor URDF's
    /// sole is usually a few centimetres below its ankle frame.
    #[serde(default)]
    pub offset: [f64; 3],
    /// The rectangle's orientation in the frame (roll, pitch, yaw, rad; URDF's convention).
    #[serde(default)]
    pub rpy: [f64; 3],
    /// Explicit contact points in the frame (m), instead of a rectangle.
    pub points: Option<Vec<[f64; 3]>>,
    /// Take the contact points from the frame's link's collision geometry: each sphere's lowest
    /// point and each box's bottom corners in the standing posture (see [`contact_geometry`]).
    #[serde(default)]
    pub from_collision: bool,
    /// The contact normal in the frame; default the rectangle's z axis (after `rpy`), or, for
    /// explicit or collision points, the frame direction that points up in the standing posture.
    pub normal: Option<[f64; 3]>,
    /// Friction coefficient μ of the foot on the ground (the simulated plant's, too).
    #[serde(default = "default_friction")]
    pub friction: f64,
    /// The share of μ the controller keeps in reserve: its friction cones have
    /// `μ_c = (1 − friction_margin) μ` ([`ContactConfig::controller_friction`]; default
    /// [`DEFAULT_FRICTION_MARGIN`]).
    #[serde(default = "default_friction_margin")]
    pub friction_margin: f64,
    /// Minimum normal force per contact point (N); default [`DEFAULT_MIN_LOAD_SHARE`] of the
    /// robot's weight (see [`ContactConfig::min_normal_force_for`]).
    #[serde(default)]
    pub min_normal_force: Option<f64>,
    /// Maximum normal force per contact point (N).
    #[serde(default = "default_fmax")]
    pub max_normal_force: f64,
}

/// The default minimum normal force per contact point as a share of the robot's weight (1 %):
/// a corner at zero load holds no friction, so a foot the controller lets unload completely
/// slides and twists under the leg's reaction (the biped's trailing foot slid 9 mm under a
/// 0.36-of-the-bound sideways push with no minimum, 0.4 mm with 5 N). The controller's friction
/// cones have their apex at this minimum (`‖f_t‖ ≤ μ (f_n − f_min)`), so a point held at it carries
/// no friction. A larger share keeps unloading feet down but holds the CoP off the support's edge:
/// over the zoo, 2 % and 3 % raise the worst direction and lower the best (README, "The zoo").
pub const DEFAULT_MIN_LOAD_SHARE: f64 = 0.01;

/// The default friction margin (20 %). The controller's forces are a prediction: the plant's contact
/// forces differ from them by the model's errors, most on a lightly loaded point, where the
/// least error tips a force on the cone over it and the point slides. With the whole μ, a diagonal
/// push of 0.34 of the bound slid ANYmal's unloading foot 35 mm; with 0.8 μ, 8 mm. In an
/// 8-direction sweep of the zoo the margin raised the worst direction of Go2 from 0.49 to 0.82 of
/// the bound, Romeo's from 0.49 to 0.68 and the biped's from 0.66 to 0.75 (README, "The zoo").
pub const DEFAULT_FRICTION_MARGIN: f64 = 0.2;

fn default_friction() -> f64 {
    0.8
}
fn default_friction_margin() -> f64 {
    DEFAULT_FRICTION_MARGIN
}
fn default_fmax() -> f64 {
    1500.0
}

impl ContactConfig {
    /// The friction coefficient of the controller's cones, `(1 − friction_margin) μ`.
    pub fn controller_friction(&self) -> f64 {
        (1.0 - self.friction_margin) * self.friction
    }

    /// The minimum normal force per point for a robot of weight `weight` (N): the configured
    /// value, else [`DEFAULT_MIN_LOAD_SHARE`] × weight.
    pub fn min_normal_force_for(&self, weight: f64) -> f64 {
        self.min_normal_force
            .unwrap_or(DEFAULT_MIN_LOAD_SHARE * weight)
    }

    /// The contact points in the contact frame: explicit `points` (also those resolved from the
    /// collision geometry), else the four corners of the rectangle (front-left, front-right,
    /// back-left, back-right) placed by `offset` and `rpy`, or a point contact's `offset`.
    pub fn points(&self) -> Vec<Vector3<f64>> {
        if let Some(pts) = &self.points {
            return pts.iter().map(|p| Vector3::from(*p)).collect();
        }
        let offset = Vector3::from(self.offset);
        match (self.kind, self.size) {
            (ContactKind::Surface, Some([l, w])) => {
                let (a, b) = (l / 2.0, w / 2.0);
                let r = self.rotation();
                [(a, b), (a, -b), (-a, b), (-a, -b)]
                    .iter()
                    .map(|&(x, y)| offset + r * Vector3::new(x, y, 0.0))
                    .collect()
            }
            _ => vec![offset],
        }
    }

    /// The rectangle's rotation in the frame, `R = Rz(yaw) Ry(pitch) Rx(roll)` of `rpy`.
    pub fn rotation(&self) -> nalgebra::Matrix3<f64> {
        let [r, p, y] = self.rpy;
        *nalgebra::Rotation3::from_euler_angles(r, p, y).matrix()
    }

    /// The unit contact normal in the frame: `normal` if given, else the rectangle's z axis.
    pub fn local_normal(&self) -> Vector3<f64> {
        match self.normal {
            Some(n) => Vector3::from(n)
                .try_normalize(1e-12)
                .unwrap_or(Vector3::z()),
            None => self.rotation().column(2).into(),
        }
    }
}

/// A robot config file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotConfig {
    /// URDF path, relative to the config file.
    pub urdf: String,
    /// Whether the root gets a free-flyer joint.
    #[serde(default = "yes")]
    pub floating_base: bool,
    /// Frame pushed by default and whose orientation the torso task regulates.
    pub torso_frame: String,
    /// Contacts.
    pub contacts: Vec<ContactConfig>,
    /// Nominal joint positions (joints not listed stay at 0).
    #[serde(default)]
    pub posture: BTreeMap<String, f64>,
    /// Effort limits for joints whose URDF has none (or to lower them).
    #[serde(default)]
    pub effort_limits: BTreeMap<String, f64>,
    /// Controller gains and weights as stated; the rest are derived ([`Robot::gains`]).
    #[serde(default)]
    pub gains: GainsConfig,
    /// How the simulated plant differs from this model (`[plant]`; parsed and validated by the
    /// lab's plant module, whose errors name the key).
    #[serde(default)]
    pub plant: Option<toml::Table>,
    /// Step limits and timing (`[stepping]`; missing keys derived, see [`stepping`]).
    #[serde(default)]
    pub stepping: Option<SteppingConfig>,
}

fn yes() -> bool {
    true
}

/// A loaded robot: model, config and the nominal standing configuration.
#[derive(Clone, Debug)]
pub struct Robot {
    /// Name (built-in name or the URDF's).
    pub name: String,
    /// The rigid-body model.
    pub model: Model,
    /// The config.
    pub config: RobotConfig,
    /// URDF text (for visual geometry in recordings).
    pub urdf_text: String,
    /// Folder the URDF lives in (mesh paths resolve from it), if on disk.
    pub urdf_dir: Option<PathBuf>,
}

/// The extents of `points` along x and y (`max − min` of each coordinate, m): a sole's length
/// and width in the frame its points are given in.
pub fn xy_extent(points: &[Vector3<f64>]) -> [f64; 2] {
    let extent = |k: usize| {
        let (lo, hi) = points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p[k]), hi.max(p[k]))
            });
        hi - lo
    };
    [extent(0), extent(1)]
}

/// The folder of the robot data (`robots/` in the source tree): one folder per robot with its
/// URDF, its robot config and, for the robots Pinocchio was run on, the conformance reference
/// beside the URDF (`robots/CONFORMANCE.md` describes the format).
pub fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The Pinocchio conformance references shipped with the robots, by robot name:
/// `talos`, `solo12`, `panda`, `double_pendulum_continuous`.
pub const CONFORMANCE_ROBOTS: [&str; 4] =
    ["talos", "solo12", "panda", "double_pendulum_continuous"];

/// Path of a robot's file in [`data_dir`]: `robot_file("talos", "urdf")` is `talos/talos.urdf`,
/// `robot_file("double_pendulum_continuous", "json")` is
/// `double_pendulum/double_pendulum_continuous.json`.
pub fn robot_file(name: &str, extension: &str) -> PathBuf {
    let folder = match name {
        "double_pendulum_continuous" => "double_pendulum",
        "arm_2r" | "rp_arm" | "arm_7dof" => "arms",
        other => other,
    };
    data_dir().join(folder).join(format!("{name}.{extension}"))
}

const BIPED_URDF: &str = include_str!("../biped/biped.urdf");
const BIPED_TOML: &str = include_str!("../biped/biped.toml");
const SOLO_URDF: &str = include_str!("../solo12/solo12.urdf");
const SOLO_TOML: &str = include_str!("../solo12/solo12.toml");
const TALOS_URDF: &str = include_str!("../talos/talos.urdf");
const TALOS_TOML: &str = include_str!("../talos/talos.toml");

impl Robot {
    /// A built-in robot: `biped`, `solo12` or `talos`.
    pub fn builtin(name: &str) -> Result<Robot, ConfigError> {
        let (urdf, toml) = match name {
            "biped" => (BIPED_URDF, BIPED_TOML),
            "solo12" => (SOLO_URDF, SOLO_TOML),
            "talos" => (TALOS_URDF, TALOS_TOML),
            other => return Err(ConfigError::UnknownRobot(other.to_string())),
        };
        let config = parse_config(toml, name)?;
        Robot::from_parts(name, urdf, config, None)
    }

    /// A robot from a config file (its `urdf` key relative to the file), or an explicit URDF path
    /// that overrides the key.
    pub fn from_files(
        config_path: &Path,
        urdf_override: Option<&Path>,
    ) -> Result<Robot, ConfigError> {
        let text = std::fs::read_to_string(config_path).map_err(|e| ConfigError::Io {
            path: config_path.display().to_string(),
            reason: e.to_string(),
        })?;
        let config = parse_config(&text, &config_path.display().to_string())?;
        let urdf_path = match urdf_override {
            Some(p) => p.to_path_buf(),
            None => config_path
                .parent()
                .unwrap_or(Path::new("."))
                .join(&config.urdf),
        };
        let urdf = std::fs::read_to_string(&urdf_path).map_err(|e| ConfigError::Io {
            path: urdf_path.display().to_string(),
            reason: e.to_string(),
        })?;
        let name = urdf_path
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_default();
        Robot::from_parts(
            &name,
            &urdf,
            config,
            urdf_path.parent().map(Path::to_path_buf),
        )
    }

    fn from_parts(
        name: &str,
        urdf: &str,
        mut config: RobotConfig,
        dir: Option<PathBuf>,
    ) -> Result<Robot, ConfigError> {
        let mut model = Model::from_urdf_str(
            urdf,
            BuildOptions {
                floating_base: config.floating_base,
            },
        )
        .map_err(|source| ConfigError::Model {
            path: config.urdf.clone(),
            source,
        })?;
        validate(&config, &mut model)?;
        contact_geometry::resolve(&mut config, &model, urdf)?;
        Ok(Robot {
            name: name.to_string(),
            model,
            config,
            urdf_text: urdf.to_string(),
            urdf_dir: dir,
        })
    }

    /// The nominal posture as q, with the base placed so that the lowest contact point rests on
    /// the ground at z = 0 (identity base orientation).
    pub fn standing_configuration(&self) -> DVector<f64> {
        let model = &self.model;
        let mut q = dynamics::neutral(model);
        for (name, value) in &self.config.posture {
            if let Ok(j) = model.joint_id(name) {
                q[model.joints[j].idx_q] = *value;
            }
        }
        let mut data = dynamics::Data::new(model);
        if dynamics::update_placements(model, &mut data, q.as_slice()).is_ok() {
            let lowest = self.lowest_contact_point(&data);
            if model.has_free_flyer() && lowest.is_finite() {
                q[2] = -lowest;
            }
        }
        q
    }
}

impl Robot {
    /// The standing scale the derived gains come from: the total mass, and the CoM height above
    /// the lowest contact point at [`Robot::standing_configuration`] (for a fixed base, above the
    /// lowest contact point too; at least 1 cm).
    pub fn standing_scale(&self) -> StandingScale {
        let model = &self.model;
        let q = self.standing_configuration();
        let mut data = dynamics::Data::new(model);
        let mut height = f64::NAN;
        if dynamics::update_placements(model, &mut data, q.as_slice()).is_ok() {
            dynamics::com::center_of_mass_position(model, &mut data);
            height = data.com.z - self.lowest_contact_point(&data);
        }
        let gravity = model.gravity.norm();
        StandingScale {
            mass: model.total_mass(),
            com_height: if height.is_finite() {
                height.max(0.01)
            } else {
                1.0
            },
            gravity: if gravity > 0.0 { gravity } else { 9.81 },
        }
    }

    /// The controller's gains: the config's `[gains]` with every missing key derived from
    /// [`Robot::standing_scale`] ([`gains`] documents the formulas).
    pub fn gains(&self) -> Gains {
        self.config.gains.resolve(&self.standing_scale())
    }

    /// The step limits ([`stepping`]): the `[stepping]` table's keys, the missing ones derived
    /// from the standing geometry. `None` for a fixed base, or without a table's `feet` when the
    /// config does not have exactly two contacts.
    pub fn step_limits(&self) -> Option<StepLimits> {
        let table = self.config.stepping.clone().unwrap_or_default();
        let feet = match (&table.feet, self.config.contacts.as_slice()) {
            (Some(f), _) => f.clone(),
            (None, [a, b]) => [a.name.clone(), b.name.clone()],
            (None, _) => return None,
        };
        if !self.model.has_free_flyer() {
            return None;
        }
        let q0 = self.standing_configuration();
        let mut data = dynamics::Data::new(&self.model);
        dynamics::update_placements(&self.model, &mut data, q0.as_slice()).ok()?;
        let mut centres = Vec::with_capacity(2);
        let mut sole_width = f64::INFINITY;
        let mut leg_reach = f64::INFINITY;
        for name in &feet {
            let c = self.config.contacts.iter().find(|c| &c.name == name)?;
            let f = self.model.frame_id(&c.frame).ok()?;
            leg_reach = leg_reach.min(self.leg_reach(f, q0.as_slice(), &data)?);
            let m = dynamics::kinematics::frame_placement_of(&self.model, &data, f);
            let pts: Vec<Vector3<f64>> = c.points().iter().map(|p| m.act_point(p)).collect();
            let centre = pts.iter().sum::<Vector3<f64>>() / pts.len().max(1) as f64;
            let [x, y] = xy_extent(&pts);
            sole_width = sole_width.min(x.min(y));
            centres.push(centre);
        }
        let d = centres[0] - centres[1];
        let geometry = StepGeometry {
            leg_length: q0[2],
            standing_width: d.x.hypot(d.y),
            sole_width,
            leg_reach,
        };
        Some(table.resolve(feet, geometry))
    }

    /// How far the sole of `frame` reaches horizontally from under its hip with the hip at its
    /// standing height: `r = √(ℓ² − h²)`, `ℓ` the hip-to-sole distance with the leg's joints at
    /// zero clamped into their limits (straight, for the usual URDF convention), `h` the
    /// hip-to-sole height standing (`data` holds the standing placements at `q0`). The hip is the
    /// joint of the sole's chain attached to the floating base. At least [`Robot::MIN_LEAN`] ℓ (a
    /// straight leg leaning 11.5°), so that a robot standing on straight legs can step.
    fn leg_reach(&self, frame: usize, q0: &[f64], data: &dynamics::Data) -> Option<f64> {
        let model = &self.model;
        let mut chain = Vec::new();
        let mut j = model.frames[frame].parent?;
        while let Some(p) = model.joints[j].parent {
            chain.push(j);
            if p == 0 {
                break;
            }
            j = p;
        }
        let hip = *chain.last()?;
        let height = |d: &dynamics::Data| {
            let sole = dynamics::kinematics::frame_placement_of(model, d, frame).translation;
            d.o_m_i[hip].translation - sole
        };
        let h = height(data).z;
        let mut q = q0.to_vec();
        for &k in &chain {
            let jm = &model.joints[k];
            if matches!(
                jm.kind,
                dynamics::JointKind::Revolute { .. } | dynamics::JointKind::Prismatic { .. }
            ) {
                q[jm.idx_q] = 0.0f64.clamp(jm.lower, jm.upper);
            }
        }
        let mut straight = dynamics::Data::new(model);
        dynamics::update_placements(model, &mut straight, &q).ok()?;
        let l = height(&straight).norm();
        Some((l * l - h * h).max(0.0).sqrt().max(Self::MIN_LEAN * l))
    }

    /// The least leg reach, as a share of the straight leg's length: the reach of a leg standing
    /// straight and leaning by 11.5° (its hip 2 % lower).
    pub const MIN_LEAN: f64 = 0.2;

    /// The lowest contact point's height in the placements of `data`.
    fn lowest_contact_point(&self, data: &dynamics::Data) -> f64 {
        let mut lowest = f64::INFINITY;
        for c in &self.config.contacts {
            if let Ok(f) = self.model.frame_id(&c.frame) {
                let m = dynamics::kinematics::frame_placement_of(&self.model, data, f);
                for p in c.points() {
                    lowest = lowest.min(m.act_point(&p).z);
                }
            }
        }
        lowest
    }
}

/// Parses config text; errors name the key (from the TOML parser).
pub fn parse_config(text: &str, path: &str) -> Result<RobotConfig, ConfigError> {
    toml::from_str(text).map_err(|e| ConfigError::Parse {
        path: path.to_string(),
        reason: e.to_string(),
    })
}

/// Checks a config against its model; applies `effort_limits`.
pub fn validate(config: &RobotConfig, model: &mut Model) -> Result<(), ConfigError> {
    let invalid = |key: String, reason: String| Err(ConfigError::Invalid { key, reason });
    if model.frame_id(&config.torso_frame).is_err() {
        return invalid(
            "torso_frame".into(),
            format!(
                "names frame '{}' that the URDF does not have",
                config.torso_frame
            ),
        );
    }
    if config.contacts.is_empty() {
        return invalid(
            "contacts".into(),
            "is empty: at least one contact is needed to stand".into(),
        );
    }
    for (k, c) in config.contacts.iter().enumerate() {
        validate_contact(k, c, model)?;
    }
    validate_joint_tables(config, model)?;
    if let Some(st) = &config.stepping {
        validate_stepping(st, config)?;
    }
    for (key, v) in config.gains.stated() {
        if !(v.is_finite() && v >= 0.0) {
            return invalid(
                format!("gains.{key}"),
                format!("must be finite and ≥ 0, got {v}"),
            );
        }
    }
    Ok(())
}

/// `[stepping]`: positive finite lengths and times, widths in order, feet that name contacts.
fn validate_stepping(st: &SteppingConfig, config: &RobotConfig) -> Result<(), ConfigError> {
    let invalid = |key: String, reason: String| Err(ConfigError::Invalid { key, reason });
    for (key, v) in st.stated() {
        let ok = if key == "min_step_width" {
            v.is_finite() && v >= 0.0
        } else {
            v.is_finite() && v > 0.0
        };
        if !ok {
            return invalid(
                format!("stepping.{key}"),
                format!("must be finite and positive, got {v}"),
            );
        }
    }
    if let (Some(lo), Some(hi)) = (st.min_step_width, st.max_step_width) {
        if lo >= hi {
            return invalid(
                "stepping.min_step_width".into(),
                format!("({lo}) must be below max_step_width ({hi})"),
            );
        }
    }
    match &st.feet {
        Some(feet) => {
            for name in feet {
                if !config.contacts.iter().any(|c| &c.name == name) {
                    return invalid(
                        "stepping.feet".into(),
                        format!("names '{name}', which is not a contact of the config"),
                    );
                }
            }
            if feet[0] == feet[1] {
                return invalid("stepping.feet".into(), "names one contact twice".into());
            }
        }
        None if config.contacts.len() != 2 => {
            return invalid(
                "stepping.feet".into(),
                format!(
                    "is needed: the config has {} contacts, not two",
                    config.contacts.len()
                ),
            )
        }
        None => {}
    }
    Ok(())
}

/// One contact's frame, friction, force bounds and geometry.
fn validate_contact(k: usize, c: &ContactConfig, model: &Model) -> Result<(), ConfigError> {
    let invalid = |key: String, reason: String| Err(ConfigError::Invalid { key, reason });
    match model.frame_id(&c.frame) {
        Err(_) => {
            return invalid(
                format!("contacts[{k}].frame"),
                format!("names frame '{}' that the URDF does not have", c.frame),
            )
        }
        Ok(f) if model.frames[f].parent.is_none() => {
            return invalid(
                format!("contacts[{k}].frame"),
                format!("'{}' is fixed to the world, not on a moving link", c.frame),
            )
        }
        Ok(_) => {}
    }
    if !(c.friction_margin.is_finite() && (0.0..1.0).contains(&c.friction_margin)) {
        return invalid(
            format!("contacts[{k}].friction_margin"),
            format!("must be in [0, 1), got {}", c.friction_margin),
        );
    }
    if !(c.friction.is_finite() && c.friction > 0.0) {
        return invalid(
            format!("contacts[{k}].friction"),
            format!("must be > 0, got {}", c.friction),
        );
    }
    let fmin = c.min_normal_force.unwrap_or(0.0);
    if !(fmin >= 0.0 && c.max_normal_force > fmin) {
        return invalid(
            format!("contacts[{k}].max_normal_force"),
            "must exceed min_normal_force ≥ 0".into(),
        );
    }
    validate_contact_geometry(k, c)
}

/// One contact's geometry: finite offset, rpy, normal and points; a rectangle's size, or points,
/// or collision geometry, exactly one of them for a surface.
fn validate_contact_geometry(k: usize, c: &ContactConfig) -> Result<(), ConfigError> {
    let invalid = |key: String, reason: String| Err(ConfigError::Invalid { key, reason });
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    for (key, ok) in [
        ("offset", finite(&c.offset)),
        ("rpy", finite(&c.rpy)),
        (
            "normal",
            c.normal
                .is_none_or(|n| finite(&n) && Vector3::from(n).norm() > 1e-9),
        ),
        (
            "points",
            c.points
                .as_ref()
                .is_none_or(|p| !p.is_empty() && p.iter().all(|x| finite(x))),
        ),
    ] {
        if !ok {
            return invalid(
                format!("contacts[{k}].{key}"),
                "must be finite (a normal non-zero, points not empty)".into(),
            );
        }
    }
    let explicit = c.points.is_some() || c.from_collision;
    if explicit && c.size.is_some() {
        return invalid(
            format!("contacts[{k}].size"),
            "give `size` or `points`/`from_collision`, not both".into(),
        );
    }
    if c.points.is_some() && c.from_collision {
        return invalid(
            format!("contacts[{k}].points"),
            "give `points` or `from_collision`, not both".into(),
        );
    }
    match (c.kind, c.size) {
        (ContactKind::Surface, None) if !explicit => {
            return invalid(
                format!("contacts[{k}].size"),
                "is required for kind = \"surface\" (or give `points` or `from_collision`)".into(),
            )
        }
        (ContactKind::Surface, Some([l, w]))
            if !(l > 0.0 && w > 0.0 && l.is_finite() && w.is_finite()) =>
        {
            return invalid(
                format!("contacts[{k}].size"),
                format!("must be positive, got [{l}, {w}]"),
            )
        }
        (ContactKind::Point, Some(_)) => {
            return invalid(
                format!("contacts[{k}].size"),
                "is not allowed for kind = \"point\"".into(),
            )
        }
        _ => {}
    }
    Ok(())
}

/// The `[posture]` and `[effort_limits]` tables: known joints, finite values; the effort limits
/// are written into the model.
fn validate_joint_tables(config: &RobotConfig, model: &mut Model) -> Result<(), ConfigError> {
    let invalid = |key: String, reason: String| Err(ConfigError::Invalid { key, reason });
    for (name, v) in &config.posture {
        if model.joint_id(name).is_err() {
            return invalid(
                format!("posture.{name}"),
                "names a joint that the URDF does not have".into(),
            );
        }
        if !v.is_finite() {
            return invalid(format!("posture.{name}"), "is not finite".into());
        }
    }
    for (name, v) in &config.effort_limits {
        let Ok(j) = model.joint_id(name) else {
            return invalid(
                format!("effort_limits.{name}"),
                "names a joint that the URDF does not have".into(),
            );
        };
        if v.is_nan() || *v <= 0.0 {
            return invalid(
                format!("effort_limits.{name}"),
                format!("must be > 0, got {v}"),
            );
        }
        model.joints[j].effort_limit = *v;
    }
    Ok(())
}

/// The course's worked-example robots (fixed base, no contacts).
pub mod course {
    /// Planar 2R arm with unit links (joints about z, ee frame `ee` at the tip of link 2).
    pub const ARM_2R_URDF: &str = include_str!("../arms/arm_2r.urdf");
    /// Revolute + prismatic arm: joint `theta1` about z, joint `d2` sliding along link 1; link
    /// parameters `m1 = 2, l1 = 0.5, Izz1 = 0.1, m2 = 1.5, Izz2 = 0.05`; gravity along −y.
    pub const RP_ARM_URDF: &str = include_str!("../arms/rp_arm.urdf");
    /// Parameters of [`RP_ARM_URDF`]: (m1, l1, Izz1, m2, Izz2).
    pub const RP_ARM_PARAMETERS: (f64, f64, f64, f64, f64) = (2.0, 0.5, 0.1, 1.5, 0.05);
    /// A 7-DoF arm in the spirit of the Barrett WAM (tool frame `tool`).
    pub const ARM_7DOF_URDF: &str = include_str!("../arms/arm_7dof.urdf");
}
