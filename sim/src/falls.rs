//! Fall detection: a trial ends cleanly (never with a crash) when the state stops being finite,
//! the base drops below a height, or a body that is not a foot touches the ground: its geometry
//! probes within `geometry_clearance` of it, or, for a body without probes, its origin within
//! `body_clearance`.

use crate::simulator::Simulator;

/// Why a trial counts as a fall.
#[derive(Clone, Debug, PartialEq)]
pub enum FallReason {
    /// The base fell below the configured height.
    BaseTooLow(f64),
    /// A body other than the feet touched the ground.
    BodyOnGround(String),
    /// The state stopped being finite.
    NonFinite,
}

impl std::fmt::Display for FallReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FallReason::BaseTooLow(z) => write!(f, "base height {z:.3} m below the limit"),
            FallReason::BodyOnGround(b) => write!(f, "body '{b}' touched the ground"),
            FallReason::NonFinite => write!(f, "state became non-finite"),
        }
    }
}

impl Simulator {
    /// A fall, if any: non-finite state, base too low, or a non-foot body at the ground (by its
    /// geometry probes, or its origin).
    pub fn fallen(&mut self) -> Option<FallReason> {
        if !self.q.iter().chain(self.v.iter()).all(|x| x.is_finite()) {
            return Some(FallReason::NonFinite);
        }
        if dynamics::update_placements(&self.model, &mut self.data, self.q.as_slice()).is_err() {
            return Some(FallReason::NonFinite);
        }
        if self.model.has_free_flyer() && self.q[2] < self.config.min_base_height {
            return Some(FallReason::BaseTooLow(self.q[2]));
        }
        for (i, j) in self.model.joints.iter().enumerate() {
            if self.foot_bodies[i] {
                continue;
            }
            let o = &self.data.o_m_i[i];
            let probes = &self.body_probes[i];
            let (d, clearance) = if probes.is_empty() {
                (
                    self.config.ground.distance(&o.translation),
                    self.config.body_clearance,
                )
            } else {
                let d = probes
                    .iter()
                    .map(|p| self.config.ground.distance(&o.act_point(p)))
                    .fold(f64::INFINITY, f64::min);
                (d, self.config.geometry_clearance)
            };
            if d < clearance {
                return Some(FallReason::BodyOnGround(j.link.clone()));
            }
        }
        None
    }
}
