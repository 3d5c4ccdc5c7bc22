//! A plant that is not the model's twin: the `[plant]` table of a robot config, or a
//! `--plant FILE.toml` holding the same keys at its top level. Every key has a default (the
//! ideal plant) and an error that names it.
//!
//! ```toml
//! mass_scale = 1.1                 # every link's mass and rotational inertia × 1.1
//! mass_random = 0.05               # and × (1 + U(−0.05, 0.05)) per link, seeded
//! com_offset = [0.02, 0.0, 0.0]    # the base body's CoM moved 2 cm (m, in its frame)
//! com_random = 0.005               # every link's CoM moved by U(−5, 5) mm per axis, seeded
//! armature = 0.01                  # rotor inertia per joint (kg·m²), not in the model
//! actuator_bandwidth = 60.0        # Hz, first-order lag of the torque
//! torque_speed = 1.5               # no-load speed = 1.5 × the URDF velocity limit
//! effort_scale = 1.0               # the plant's effort limits × this
//! torque_noise = 0.0               # N·m, Gaussian
//! joint_stops = true               # hard stops at the URDF position limits
//! latency = 0.001                  # s from command to joint
//! compute_latency = false          # add the tick's own overrun of the period to the latency
//! joint_friction = { coulomb = 0.3, viscous = 0.05 }
//! state_noise = { q_std = 1e-3, v_std = 1e-2, orientation_std = 2e-3, gyro_std = 1e-2,
//!                 base_velocity_std = 0.01, orientation_bias = [0.005, 0, 0],
//!                 base_velocity_bias = [0.02, 0, 0] }
//! ground = { stiffness = 1e7, damping = 40.0, friction = 0.6 }
//! patches = [{ contact = "left_foot", friction = 0.2 }]
//! [links.torso]                    # per-link overrides (URDF link names)
//! mass_scale = 1.2
//! com_offset = [0.0, 0.01, 0.0]
//! ```

use super::LabError;
use dynamics::Model;
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use robots::Robot;
use serde::Deserialize;
use sim::SimConfig;
use std::collections::BTreeMap;
use std::path::Path;

/// Joint friction of the plant.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct JointFriction {
    /// Coulomb friction torque (N·m or N).
    pub coulomb: f64,
    /// Viscous friction (N·m·s/rad or N·s/m).
    pub viscous: f64,
}

/// Noise and bias of the state the controller sees.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct StateNoise {
    /// Encoder noise (rad or m).
    pub q_std: f64,
    /// Joint velocity noise (rad/s or m/s).
    pub v_std: f64,
    /// IMU orientation noise per axis (rad).
    pub orientation_std: f64,
    /// Gyro noise (rad/s).
    pub gyro_std: f64,
    /// Base linear-velocity estimation noise (m/s).
    pub base_velocity_std: f64,
    /// Base orientation bias (rad, rotation vector in the root frame).
    pub orientation_bias: [f64; 3],
    /// Base linear-velocity bias (m/s, root frame).
    pub base_velocity_bias: [f64; 3],
}

impl StateNoise {
    /// Typical sensors: 1 mrad encoders, 0.01 rad/s joint velocities, 2 mrad IMU, 0.01 rad/s gyro.
    pub fn typical() -> StateNoise {
        StateNoise {
            q_std: 1e-3,
            v_std: 1e-2,
            orientation_std: 2e-3,
            gyro_std: 1e-2,
            ..StateNoise::default()
        }
    }
}

/// The plant's ground, where it differs from the default contact law.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct GroundMismatch {
    /// Hunt–Crossley stiffness (N/m^{3/2}).
    pub stiffness: Option<f64>,
    /// Hunt–Crossley damping (s/m).
    pub damping: Option<f64>,
    /// Friction coefficient under every contact point (the controller keeps its config's μ).
    pub friction: Option<f64>,
}

/// A patch of different friction under one contact.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FrictionPatch {
    /// The contact's name (`[[contacts]]` of the robot config).
    pub contact: String,
    /// Its friction coefficient.
    pub friction: f64,
}

/// One link's mass and CoM perturbation.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct LinkMismatch {
    /// Mass (and rotational inertia) scale.
    pub mass_scale: f64,
    /// CoM shift in the link frame (m).
    pub com_offset: [f64; 3],
}

impl Default for LinkMismatch {
    fn default() -> Self {
        LinkMismatch {
            mass_scale: 1.0,
            com_offset: [0.0; 3],
        }
    }
}

/// How the plant differs from the controller's model (see the module doc for the keys).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct PlantConfig {
    /// Every link's mass and rotational inertia × this.
    pub mass_scale: f64,
    /// Seeded per-link mass factor `1 + U(−x, x)`.
    pub mass_random: f64,
    /// The base body's CoM shift (m, its frame).
    pub com_offset: [f64; 3],
    /// Seeded per-link CoM shift `U(−x, x)` per axis (m).
    pub com_random: f64,
    /// Per-link overrides, by URDF link name.
    pub links: BTreeMap<String, LinkMismatch>,
    /// Rotor inertia per actuated joint (kg·m² or kg).
    pub armature: f64,
    /// Joint friction.
    pub joint_friction: JointFriction,
    /// Actuator bandwidth (Hz).
    pub actuator_bandwidth: Option<f64>,
    /// No-load speed as a multiple of each joint's URDF velocity limit.
    pub torque_speed: Option<f64>,
    /// The plant's effort limits × this.
    pub effort_scale: f64,
    /// Gaussian torque noise (N·m).
    pub torque_noise: f64,
    /// Hard joint stops at the URDF limits.
    pub joint_stops: bool,
    /// Noise and bias of the sensed state.
    pub state_noise: StateNoise,
    /// Ground stiffness, damping and friction.
    pub ground: GroundMismatch,
    /// Friction patches under named contacts.
    pub patches: Vec<FrictionPatch>,
    /// Latency from command to joint (s).
    pub latency: f64,
    /// Whether a tick that overruns its period delays its command by the overrun.
    pub compute_latency: bool,
}

impl Default for PlantConfig {
    fn default() -> Self {
        PlantConfig {
            mass_scale: 1.0,
            mass_random: 0.0,
            com_offset: [0.0; 3],
            com_random: 0.0,
            links: BTreeMap::new(),
            armature: 0.0,
            joint_friction: JointFriction::default(),
            actuator_bandwidth: None,
            torque_speed: None,
            effort_scale: 1.0,
            torque_noise: 0.0,
            joint_stops: false,
            state_noise: StateNoise::default(),
            ground: GroundMismatch::default(),
            patches: Vec::new(),
            latency: 0.0,
            compute_latency: false,
        }
    }
}

fn invalid(key: &str, reason: impl Into<String>) -> LabError {
    LabError::Plant {
        key: key.to_string(),
        reason: reason.into(),
    }
}

/// `value` must be finite and at least `min` (`key` names it in the error).
fn at_least(key: &str, value: f64, min: f64) -> Result<(), LabError> {
    if value.is_finite() && value >= min {
        Ok(())
    } else {
        Err(invalid(
            key,
            format!("must be finite and ≥ {min}, got {value}"),
        ))
    }
}

impl PlantConfig {
    /// The ideal plant (the model's twin).
    pub fn ideal() -> PlantConfig {
        PlantConfig::default()
    }

    /// Parses a plant table (TOML text with the keys at the top level).
    pub fn from_toml(text: &str) -> Result<PlantConfig, LabError> {
        let cfg: PlantConfig = toml::from_str(text).map_err(|e| LabError::Plant {
            key: "plant".into(),
            reason: e.message().to_string(),
        })?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Reads a `--plant FILE.toml`.
    pub fn from_file(path: &Path) -> Result<PlantConfig, LabError> {
        let text = std::fs::read_to_string(path).map_err(|e| LabError::io(path, e))?;
        Self::from_toml(&text).map_err(|e| match e {
            LabError::Plant { key, reason } => LabError::Plant {
                key: format!("{}: {key}", path.display()),
                reason,
            },
            e => e,
        })
    }

    /// The robot config's `[plant]` table, or the ideal plant.
    pub fn of_robot(robot: &Robot) -> Result<PlantConfig, LabError> {
        match &robot.config.plant {
            Some(table) => {
                let text = toml::to_string(table).map_err(|e| invalid("plant", e.to_string()))?;
                Self::from_toml(&text)
            }
            None => Ok(PlantConfig::ideal()),
        }
    }

    /// Checks every value, naming the key of the first bad one.
    pub fn validate(&self) -> Result<(), LabError> {
        at_least("mass_scale", self.mass_scale, 1e-3)?;
        at_least("mass_random", self.mass_random, 0.0)?;
        if self.mass_random >= 1.0 {
            return Err(invalid("mass_random", "must be below 1 (a fraction)"));
        }
        for (k, v) in self.com_offset.iter().enumerate() {
            at_least(&format!("com_offset[{k}]"), *v, f64::MIN)?;
        }
        at_least("com_random", self.com_random, 0.0)?;
        for (name, l) in &self.links {
            at_least(&format!("links.{name}.mass_scale"), l.mass_scale, 1e-3)?;
            for (k, v) in l.com_offset.iter().enumerate() {
                at_least(&format!("links.{name}.com_offset[{k}]"), *v, f64::MIN)?;
            }
        }
        at_least("armature", self.armature, 0.0)?;
        at_least("joint_friction.coulomb", self.joint_friction.coulomb, 0.0)?;
        at_least("joint_friction.viscous", self.joint_friction.viscous, 0.0)?;
        if let Some(f) = self.actuator_bandwidth {
            at_least("actuator_bandwidth", f, 1e-3)?;
        }
        if let Some(s) = self.torque_speed {
            at_least("torque_speed", s, 1e-3)?;
        }
        at_least("effort_scale", self.effort_scale, 1e-6)?;
        at_least("torque_noise", self.torque_noise, 0.0)?;
        let n = &self.state_noise;
        for (key, v) in [
            ("state_noise.q_std", n.q_std),
            ("state_noise.v_std", n.v_std),
            ("state_noise.orientation_std", n.orientation_std),
            ("state_noise.gyro_std", n.gyro_std),
            ("state_noise.base_velocity_std", n.base_velocity_std),
        ] {
            at_least(key, v, 0.0)?;
        }
        for k in 0..3 {
            at_least(
                "state_noise.orientation_bias",
                n.orientation_bias[k],
                f64::MIN,
            )?;
            at_least(
                "state_noise.base_velocity_bias",
                n.base_velocity_bias[k],
                f64::MIN,
            )?;
        }
        if let Some(k) = self.ground.stiffness {
            at_least("ground.stiffness", k, 1.0)?;
        }
        if let Some(c) = self.ground.damping {
            at_least("ground.damping", c, 0.0)?;
        }
        if let Some(mu) = self.ground.friction {
            at_least("ground.friction", mu, 0.0)?;
        }
        for (k, p) in self.patches.iter().enumerate() {
            at_least(&format!("patches[{k}].friction"), p.friction, 0.0)?;
        }
        at_least("latency", self.latency, 0.0)
    }

    /// The plant's model: the controller's with the mass, CoM and armature perturbations (seeded
    /// by `seed`). Unknown link names are an error naming the key.
    pub fn perturbed_model(&self, model: &Model, seed: u64) -> Result<Model, LabError> {
        let mut m = model.clone();
        for name in self.links.keys() {
            if !m.joints.iter().any(|j| &j.link == name) && m.frame_id(name).is_err() {
                return Err(invalid(
                    &format!("links.{name}"),
                    "no such link in the URDF",
                ));
            }
        }
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed ^ 0x9e37_79b9_7f4a_7c15);
        for (i, j) in m.joints.iter_mut().enumerate() {
            let link = self.links.get(&j.link).copied().unwrap_or_default();
            let mut scale = self.mass_scale * link.mass_scale;
            if self.mass_random > 0.0 {
                scale *= 1.0 + rng.random_range(-self.mass_random..=self.mass_random);
            }
            let mut shift = Vector3::from(link.com_offset);
            if i == 0 {
                shift += Vector3::from(self.com_offset);
            }
            if self.com_random > 0.0 {
                let r = self.com_random;
                shift += Vector3::from_fn(|_, _| rng.random_range(-r..=r));
            }
            j.inertia.mass *= scale;
            j.inertia.rotational *= scale;
            if j.inertia.mass > 0.0 {
                j.inertia.lever += shift;
            }
            if j.kind.nv() == 1 {
                j.armature += self.armature;
            }
        }
        Ok(m)
    }

    /// Applies the actuator, joint, sensor and ground keys to a simulator configuration.
    pub fn apply(&self, model: &Model, config: &mut SimConfig) {
        let a = &mut config.actuators;
        a.latency = self.latency;
        a.torque_noise_std = self.torque_noise;
        a.bandwidth_hz = self.actuator_bandwidth;
        a.coulomb_friction = self.joint_friction.coulomb;
        a.viscous_friction = self.joint_friction.viscous;
        let na = model.n_actuated();
        if self.effort_scale != 1.0 {
            a.effort_limits = Some(
                (0..na)
                    .map(|i| model.actuated_joint(i).effort_limit * self.effort_scale)
                    .collect(),
            );
        }
        a.no_load_speed = self.torque_speed.map(|s| {
            (0..na)
                .map(|i| model.actuated_joint(i).velocity_limit * s)
                .collect()
        });
        config.joint_stops = self.joint_stops;
        let n = &self.state_noise;
        config.sensors = sim::Sensors {
            q_std: n.q_std,
            v_std: n.v_std,
            orientation_std: n.orientation_std,
            gyro_std: n.gyro_std,
            base_velocity_std: n.base_velocity_std,
            orientation_bias: n.orientation_bias,
            base_velocity_bias: n.base_velocity_bias,
        };
        if let Some(k) = self.ground.stiffness {
            config.contact.stiffness = k;
        }
        if let Some(c) = self.ground.damping {
            config.contact.damping = c;
        }
    }

    /// Whether this is the ideal plant.
    pub fn is_ideal(&self) -> bool {
        self == &PlantConfig::ideal()
    }
}
