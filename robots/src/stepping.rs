//! `[stepping]`: a legged robot's step limits and step timing, the inputs of the 1-step and N-step
//! capture bounds (Koolen et al., "Capturability-based analysis and control of legged locomotion,
//! Part 1", IJRR 2012) and of reactive stepping.
//!
//! Every key is optional. A missing one is derived from the standing geometry: the leg length ℓ
//! (the base's height above the ground in the standing configuration), the legs' reach r (how far
//! a sole reaches horizontally from under its hip with the hip at its standing height,
//! `r = √(ℓ_s² − h²)`, `ℓ_s` the hip-to-sole distance of the leg straightened within its joint
//! limits and `h` the hip-to-sole height standing; the smaller of the two legs'), the standing
//! distance w₀ between the two feet's centres and the soles' least width s:
//!
//! | key | meaning | derived |
//! |---|---|---|
//! | `max_step_length` | how far the swing foot may land ahead of or behind its standing place (m) | 1.6 r (both legs leaning to 80 % of their reach) |
//! | `max_step_width` | the largest distance between the feet's centres across the step (m) | w₀ + 0.8 r (the swing leg leaning out) |
//! | `min_step_width` | the least (no crossing, no collision of the feet; m) | min(w₀, s + 0.02) |
//! | `swing_time` | lift-off to touchdown (s) | 0.25 |
//! | `lift_height` | the swing foot's apex above the ground (m) | 0.05 ℓ |
//! | `unload_time` | the force ramp that unloads the swing foot before lift-off (s) | 0.05 |
//! | `load_time` | the ramp that loads it after touchdown (s) | 0.05 |
//! | `feet` | the names of the two stepping contacts | the config's two contacts |
//!
//! The derived timing is that of a quick human step (0.3 s from the push to touchdown). The
//! joint limits enter the reach through the straightened leg (each joint of the hip-to-sole
//! chain at zero, clamped into its limits); the hip's range is not checked further. A robot whose config has neither a
//! `[stepping]` table nor exactly two contacts has no step limits (its stepping bounds are `None`).

use serde::Deserialize;

/// `[stepping]` as written in a robot config: every key optional, a missing one derived by
/// [`SteppingConfig::resolve`].
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SteppingConfig {
    /// Largest forward or backward step of the swing foot from its standing place (m).
    pub max_step_length: Option<f64>,
    /// Largest distance between the feet's centres across the step (m).
    pub max_step_width: Option<f64>,
    /// Least distance between the feet's centres across the step (m).
    pub min_step_width: Option<f64>,
    /// Lift-off to touchdown (s).
    pub swing_time: Option<f64>,
    /// The swing foot's apex above the ground (m).
    pub lift_height: Option<f64>,
    /// Unloading ramp before lift-off (s).
    pub unload_time: Option<f64>,
    /// Loading ramp after touchdown (s).
    pub load_time: Option<f64>,
    /// The two stepping contacts, by name.
    pub feet: Option<[String; 2]>,
}

/// The standing geometry the missing keys are derived from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepGeometry {
    /// Leg length ℓ: the base's height above the ground when standing (m).
    pub leg_length: f64,
    /// Horizontal distance w₀ between the two feet's centres when standing (m).
    pub standing_width: f64,
    /// The soles' least horizontal width s (m).
    pub sole_width: f64,
    /// The legs' horizontal reach r from under the hip at standing hip height (m).
    pub leg_reach: f64,
}

/// Step limits and timing, every one stated.
#[derive(Clone, Debug, PartialEq)]
pub struct StepLimits {
    /// Largest forward or backward step (m).
    pub max_step_length: f64,
    /// Largest distance between the feet's centres (m).
    pub max_step_width: f64,
    /// Least distance between the feet's centres (m).
    pub min_step_width: f64,
    /// Lift-off to touchdown (s).
    pub swing_time: f64,
    /// Swing apex height (m).
    pub lift_height: f64,
    /// Unloading ramp (s).
    pub unload_time: f64,
    /// Loading ramp (s).
    pub load_time: f64,
    /// The two stepping contacts.
    pub feet: [String; 2],
    /// The geometry the limits were resolved against.
    pub geometry: StepGeometry,
}

impl SteppingConfig {
    /// The stated keys, by name (for validation).
    pub fn stated(&self) -> Vec<(&'static str, f64)> {
        [
            ("max_step_length", self.max_step_length),
            ("max_step_width", self.max_step_width),
            ("min_step_width", self.min_step_width),
            ("swing_time", self.swing_time),
            ("lift_height", self.lift_height),
            ("unload_time", self.unload_time),
            ("load_time", self.load_time),
        ]
        .into_iter()
        .filter_map(|(k, v)| v.map(|v| (k, v)))
        .collect()
    }

    /// Every key stated: the table's, else the module's derivation from `g`.
    pub fn resolve(&self, feet: [String; 2], g: StepGeometry) -> StepLimits {
        let l = g.leg_length;
        StepLimits {
            max_step_length: self.max_step_length.unwrap_or(1.6 * g.leg_reach),
            max_step_width: self
                .max_step_width
                .unwrap_or(g.standing_width + 0.8 * g.leg_reach),
            min_step_width: self
                .min_step_width
                .unwrap_or(g.standing_width.min(g.sole_width + 0.02)),
            swing_time: self.swing_time.unwrap_or(0.25),
            lift_height: self.lift_height.unwrap_or(0.05 * l),
            unload_time: self.unload_time.unwrap_or(0.05),
            load_time: self.load_time.unwrap_or(0.05),
            feet,
            geometry: g,
        }
    }
}

impl StepLimits {
    /// The numeric limits by key, in the table's order.
    pub fn entries(&self) -> [(&'static str, f64); 7] {
        [
            ("max_step_length", self.max_step_length),
            ("max_step_width", self.max_step_width),
            ("min_step_width", self.min_step_width),
            ("swing_time", self.swing_time),
            ("lift_height", self.lift_height),
            ("unload_time", self.unload_time),
            ("load_time", self.load_time),
        ]
    }

    /// The shortest time from a push to the swing foot's touchdown, `Δt_s` = unloading ramp +
    /// swing (s).
    pub fn time_to_touchdown(&self) -> f64 {
        self.unload_time + self.swing_time
    }

    /// How far the swing foot can land from its standing place along the horizontal unit
    /// direction `u = (forward, outward)`: the radius along u of the ellipse whose semi-axes are
    /// the step length and the lateral room ([`StepLimits::lateral_room`]),
    /// `r(u) = 1 / √((u_x/L)² + (u_y/W)²)` (0 where an axis has no room and u has a component
    /// along it).
    pub fn reach(&self, u: [f64; 2]) -> f64 {
        let s = self.ellipse_norm(u);
        if s == 0.0 || !s.is_finite() {
            0.0
        } else {
            1.0 / s
        }
    }

    /// The lateral room of the reach ellipse from the swing foot's home `w₀` beside the stance
    /// foot: outward `max_step_width − w₀`, inward `w₀ − min_step_width` (no crossing), ≥ 0.
    pub fn lateral_room(&self, outward: bool) -> f64 {
        let w0 = self.geometry.standing_width;
        if outward {
            (self.max_step_width - w0).max(0.0)
        } else {
            (w0 - self.min_step_width).max(0.0)
        }
    }

    /// The reach ellipse's norm of a step `d = (forward, outward)` from the home,
    /// `√((d_f/L)² + (d_o/W)²)` with `W` the outward or inward [`StepLimits::lateral_room`] by the
    /// sign of `d_o`: ≤ 1 inside the reach; ∞ where an axis without room has a component.
    pub fn ellipse_norm(&self, d: [f64; 2]) -> f64 {
        let term = |c: f64, l: f64| {
            if c == 0.0 {
                0.0
            } else if l <= 0.0 {
                f64::INFINITY
            } else {
                (c / l).powi(2)
            }
        };
        (term(d[0], self.max_step_length) + term(d[1], self.lateral_room(d[1] >= 0.0))).sqrt()
    }
}
