//! The balance controller's gains and weights: what a config's `[gains]` table states, and the
//! defaults derived from the robot for every key it leaves out.
//!
//! The derivation makes the controller's response the same *in the robot's own units* on any robot,
//! from the linear inverted pendulum of its standing state (mass `m`, CoM height `h` above the
//! lowest contact point, `ω = √(g/h)`):
//!
//! | key | derived default | why |
//! |---|---|---|
//! | `com_kp` | `(2.8 ω)²` | the CoP the CoM task asks for, `p = c − c̈/ω²`, is then `7.84 e + 5.6 ė/ω` of the CoM error `e` whatever the size of the robot |
//! | `com_kd` | `2 √com_kp` | critical damping |
//! | `torso_kp` | `com_kp` | the torso settles on the CoM's time scale |
//! | `posture_kp` | `0.3 com_kp` | the posture yields to the CoM and torso |
//! | `angular_momentum_kd` | `1.4 ω` | centroidal angular momentum decays on the pendulum's time scale |
//! | `com_weight`, `torso_weight`, `posture_weight` | `1`, `0.5`, `0.05` | their rows are accelerations already (m/s², rad/s²) |
//! | `angular_momentum_weight` | `70 / (m h)²` | its rows are rates of angular momentum (N·m); divided by `m h` they are the CoM acceleration that shifts the CoP as much (`Δp = k̇/(m g) = h c̈/g`) |
//! | `force_weight` | `0.25 / (m g)²` | the forces regularised in units of the robot's weight |
//!
//! The constants are the built-in biped's hand-tuned values (`com_kp` 100, `torso_kp` 100,
//! `posture_kp` 30, `angular_momentum_kd` 5, weights 0.05 and 10⁻⁶ at m = 49 kg, h = 0.76 m,
//! ω = 3.6 s⁻¹) written in those units: the biped's derived gains are its tuned ones to 2 % (the
//! force weight to 8 %).

use serde::Deserialize;

/// The scale of a standing robot that the derived gains are made from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StandingScale {
    /// Total mass `m` (kg).
    pub mass: f64,
    /// CoM height `h` above the lowest contact point (m).
    pub com_height: f64,
    /// Gravity's magnitude `g` (m/s²).
    pub gravity: f64,
}

impl StandingScale {
    /// The pendulum's natural frequency `ω = √(g/h)` (1/s).
    pub fn omega(&self) -> f64 {
        (self.gravity / self.com_height).sqrt()
    }
}

/// `[gains]` as written in a robot config: every key optional, a missing one derived by
/// [`GainsConfig::resolve`].
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GainsConfig {
    /// CoM task stiffness (1/s²).
    pub com_kp: Option<f64>,
    /// CoM task damping (1/s).
    pub com_kd: Option<f64>,
    /// CoM task weight.
    pub com_weight: Option<f64>,
    /// Torso orientation stiffness (1/s²).
    pub torso_kp: Option<f64>,
    /// Torso orientation weight.
    pub torso_weight: Option<f64>,
    /// Posture stiffness (1/s²).
    pub posture_kp: Option<f64>,
    /// Posture weight.
    pub posture_weight: Option<f64>,
    /// Centroidal angular momentum damping (1/s).
    pub angular_momentum_kd: Option<f64>,
    /// Centroidal angular momentum weight (1/(N·m)²).
    pub angular_momentum_weight: Option<f64>,
    /// Contact force regularisation weight (1/N²).
    pub force_weight: Option<f64>,
}

/// The balance controller's gains and weights, every one stated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gains {
    /// CoM task stiffness (1/s²).
    pub com_kp: f64,
    /// CoM task damping (1/s).
    pub com_kd: f64,
    /// CoM task weight.
    pub com_weight: f64,
    /// Torso orientation stiffness (1/s²); its damping is `2√kp`.
    pub torso_kp: f64,
    /// Torso orientation weight.
    pub torso_weight: f64,
    /// Posture stiffness (1/s²); its damping is `2√kp`.
    pub posture_kp: f64,
    /// Posture weight.
    pub posture_weight: f64,
    /// Centroidal angular momentum damping (1/s).
    pub angular_momentum_kd: f64,
    /// Centroidal angular momentum weight (1/(N·m)²).
    pub angular_momentum_weight: f64,
    /// Contact force regularisation weight (1/N²).
    pub force_weight: f64,
}

impl Gains {
    /// Every gain and weight derived from the robot's standing scale (the module's table).
    pub fn derived(s: &StandingScale) -> Gains {
        let omega = s.omega();
        let com_kp = (2.8 * omega).powi(2);
        let mh = s.mass * s.com_height;
        let weight = s.mass * s.gravity;
        Gains {
            com_kp,
            com_kd: 2.0 * com_kp.sqrt(),
            com_weight: 1.0,
            torso_kp: com_kp,
            torso_weight: 0.5,
            posture_kp: 0.3 * com_kp,
            posture_weight: 0.05,
            angular_momentum_kd: 1.4 * omega,
            angular_momentum_weight: 70.0 / (mh * mh),
            force_weight: 0.25 / (weight * weight),
        }
    }

    /// The gains and weights as `(key, value)` pairs in the config's key names.
    pub fn entries(&self) -> [(&'static str, f64); 10] {
        [
            ("com_kp", self.com_kp),
            ("com_kd", self.com_kd),
            ("com_weight", self.com_weight),
            ("torso_kp", self.torso_kp),
            ("torso_weight", self.torso_weight),
            ("posture_kp", self.posture_kp),
            ("posture_weight", self.posture_weight),
            ("angular_momentum_kd", self.angular_momentum_kd),
            ("angular_momentum_weight", self.angular_momentum_weight),
            ("force_weight", self.force_weight),
        ]
    }
}

impl GainsConfig {
    /// The stated keys, each missing one derived ([`Gains::derived`]). A stated `com_kp` without
    /// `com_kd` gets `com_kd = 2√com_kp`; a stated `com_kp` also sets the torso and posture
    /// stiffnesses that are derived from it.
    pub fn resolve(&self, scale: &StandingScale) -> Gains {
        let d = Gains::derived(scale);
        let com_kp = self.com_kp.unwrap_or(d.com_kp);
        Gains {
            com_kp,
            com_kd: self.com_kd.unwrap_or(2.0 * com_kp.sqrt()),
            com_weight: self.com_weight.unwrap_or(d.com_weight),
            torso_kp: self.torso_kp.unwrap_or(com_kp),
            torso_weight: self.torso_weight.unwrap_or(d.torso_weight),
            posture_kp: self.posture_kp.unwrap_or(0.3 * com_kp),
            posture_weight: self.posture_weight.unwrap_or(d.posture_weight),
            angular_momentum_kd: self.angular_momentum_kd.unwrap_or(d.angular_momentum_kd),
            angular_momentum_weight: self
                .angular_momentum_weight
                .unwrap_or(d.angular_momentum_weight),
            force_weight: self.force_weight.unwrap_or(d.force_weight),
        }
    }

    /// The stated keys as `(key, value)` pairs, for validation.
    pub fn stated(&self) -> Vec<(&'static str, f64)> {
        [
            ("com_kp", self.com_kp),
            ("com_kd", self.com_kd),
            ("com_weight", self.com_weight),
            ("torso_kp", self.torso_kp),
            ("torso_weight", self.torso_weight),
            ("posture_kp", self.posture_kp),
            ("posture_weight", self.posture_weight),
            ("angular_momentum_kd", self.angular_momentum_kd),
            ("angular_momentum_weight", self.angular_momentum_weight),
            ("force_weight", self.force_weight),
        ]
        .into_iter()
        .filter_map(|(k, v)| v.map(|v| (k, v)))
        .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The built-in biped's standing scale (49.0 kg, CoM 0.756 m above its soles).
    const BIPED: StandingScale = StandingScale {
        mass: 49.0,
        com_height: 0.756,
        gravity: 9.81,
    };

    #[test]
    fn derived_gains_are_the_bipeds_tuned_ones() {
        let g = Gains::derived(&BIPED);
        let tuned = [
            (g.com_kp, 100.0),
            (g.torso_kp, 100.0),
            (g.posture_kp, 30.0),
            (g.angular_momentum_kd, 5.0),
            (g.angular_momentum_weight, 0.05),
            (g.force_weight, 1e-6),
        ];
        for (derived, hand) in tuned {
            assert!(
                (derived / hand - 1.0).abs() < 0.09,
                "derived {derived} vs tuned {hand}"
            );
        }
        assert_eq!(g.com_kd, 2.0 * g.com_kp.sqrt());
    }

    #[test]
    fn the_cop_response_is_scale_free() {
        // p − c = −c̈/ω² = −(kp e + kd ė)/ω²: the same multiple of e and of ė/ω on any robot.
        for s in [
            BIPED,
            StandingScale {
                mass: 2.5,
                com_height: 0.2,
                gravity: 9.81,
            },
        ] {
            let g = Gains::derived(&s);
            let w2 = s.omega().powi(2);
            assert!((g.com_kp / w2 - 7.84).abs() < 1e-12);
            assert!((g.com_kd / s.omega() - 5.6).abs() < 1e-12);
        }
    }

    #[test]
    fn stated_keys_win_and_stiffnesses_follow_a_stated_com_kp() {
        let cfg = GainsConfig {
            com_kp: Some(60.0),
            posture_weight: Some(0.01),
            ..GainsConfig::default()
        };
        let g = cfg.resolve(&BIPED);
        assert_eq!(g.com_kp, 60.0);
        assert_eq!(g.com_kd, 2.0 * 60f64.sqrt());
        assert_eq!(g.torso_kp, 60.0);
        assert_eq!(g.posture_kp, 18.0);
        assert_eq!(g.posture_weight, 0.01);
        assert_eq!(
            g.angular_momentum_weight,
            Gains::derived(&BIPED).angular_momentum_weight
        );
        assert_eq!(
            cfg.stated(),
            vec![("com_kp", 60.0), ("posture_weight", 0.01)]
        );
    }
}
