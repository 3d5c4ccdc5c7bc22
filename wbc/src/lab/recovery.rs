//! Recovered, not just survived: whether the plant came to rest after the push, judged on the
//! plant's true state (not the controller's estimate) at the end of the run.
//!
//! A trial is **recovered** when, by the end of a settle window that starts when the push ends
//! (default 3 s; a shorter run is not judged):
//! - it did not fall;
//! - the CoM speed is below 0.05 m/s;
//! - the capture point `ξ = c + ċ/ω` is inside the support polygon with a positive margin;
//! - no stance contact point slid more than 1 cm (horizontally, over each stretch it stayed on
//!   the ground from the push start on: a point touching the ground at the push start, or
//!   touching it again after it left it (higher than [`LIFTED_HEIGHT`]: a step), is anchored
//!   where it is then);
//! - no joint went past its URDF limits by more than 1 mrad at any tick.
//!
//! Each failed condition is named. With the capture point a few millimetres outside the
//! polygon a robot tips over in ≈ 1.5 s; a 2.5 s trial still calls it survived, this does not.

use super::bounds;
use dynamics::{Data, Model};
use nalgebra::{DVector, Vector2, Vector3};
use serde::Serialize;
use sim::Simulator;

/// A contact point higher than this above the ground has left it (m): the support polygon's
/// own clearance ([`super::scenario::SUPPORT_CLEARANCE`]), so a point slides only while it is
/// support. A stepping foot's points leave the ground and are anchored again where they land;
/// a sole rolled onto an edge keeps its bearing points on the ground, and those measure its slide.
pub const LIFTED_HEIGHT: f64 = super::scenario::SUPPORT_CLEARANCE;

/// The thresholds of [`Recovery`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RecoveryCriteria {
    /// Settle window after the push ends (s).
    pub settle: f64,
    /// Largest final CoM speed (m/s).
    pub com_speed: f64,
    /// Largest horizontal slide of a stance contact point (m).
    pub slip: f64,
    /// Largest excursion of a joint past its limits (rad or m).
    pub joint_excess: f64,
}

impl Default for RecoveryCriteria {
    fn default() -> Self {
        RecoveryCriteria {
            settle: 3.0,
            com_speed: 0.05,
            slip: 0.01,
            joint_excess: 1e-3,
        }
    }
}

/// The recovery figures of a trial (`recovery` in `wbc balance --json`).
#[derive(Clone, Debug, Default, Serialize)]
pub struct Recovery {
    /// Final CoM speed (m/s).
    pub com_speed_mps: f64,
    /// Final capture-point margin inside the support polygon (m; negative outside).
    pub capture_point_margin_m: f64,
    /// Largest horizontal slide of a stance contact point (m).
    pub max_slip_m: f64,
    /// The plant contact point that slid the most.
    pub max_slip_point: Option<String>,
    /// Largest excursion of a joint past its limits over the run (rad or m).
    pub joint_limit_excess_rad: f64,
    /// The failed conditions: "fell", "com_speed", "capture_point", "slip", "joint_limit".
    pub failed: Vec<&'static str>,
}

/// Watches the plant during a trial for what recovery needs: the stance points' positions at
/// the push start and the largest joint-limit excursion.
#[derive(Clone, Debug)]
pub struct RecoveryWatch {
    criteria: RecoveryCriteria,
    data: Data,
    zero: DVector<f64>,
    anchors: Vec<Option<Vector3<f64>>>,
    /// The largest slide of a stretch on the ground that ended (a point that stepped), and
    /// the point's index.
    slip: (f64, usize),
    /// Whether the push started (points are anchored from then on).
    watching: bool,
    joint_excess: f64,
}

impl RecoveryWatch {
    /// A watch for `plant` with `criteria`.
    pub fn new(plant: &Simulator, criteria: RecoveryCriteria) -> RecoveryWatch {
        RecoveryWatch {
            criteria,
            data: Data::new(plant.model()),
            zero: DVector::zeros(plant.model().nv),
            anchors: Vec::new(),
            slip: (0.0, 0),
            watching: false,
            joint_excess: 0.0,
        }
    }

    /// The criteria.
    pub fn criteria(&self) -> &RecoveryCriteria {
        &self.criteria
    }

    /// World positions of the plant's contact points at its true configuration.
    fn point_positions(&mut self, plant: &Simulator) -> Vec<Vector3<f64>> {
        let model = plant.model();
        if dynamics::update_placements(model, &mut self.data, plant.q().as_slice()).is_err() {
            return Vec::new();
        }
        plant
            .contact_points()
            .iter()
            .map(|p| self.data.o_m_i[p.body].act_point(&p.point))
            .collect()
    }

    /// Records the stance points (those touching the ground) at the push start.
    pub fn mark_push_start(&mut self, plant: &Simulator) {
        let ground = plant.config.ground;
        let pts = self.point_positions(plant);
        self.anchors = pts
            .into_iter()
            .map(|w| (ground.distance(&w) < super::scenario::SUPPORT_CLEARANCE).then_some(w))
            .collect();
        self.watching = true;
    }

    /// After the push start: a point that left the ground ends its stretch (its slide so far
    /// kept), one that touches the ground again is anchored where it is. Reads the plant's own
    /// placements of its last substep (no kinematics of its own, no allocation: this runs every
    /// tick).
    fn follow_steps(&mut self, plant: &Simulator) {
        let ground = plant.config.ground;
        let d = plant.data();
        let points = plant.contact_points();
        for (i, (a, cp)) in self.anchors.iter_mut().zip(points).enumerate() {
            let w = d.o_m_i[cp.body].act_point(&cp.point);
            let h = ground.distance(&w);
            match a {
                Some(p) if h > LIFTED_HEIGHT => {
                    let slide = (w - *p).xy().norm();
                    if slide > self.slip.0 {
                        self.slip = (slide, i);
                    }
                    *a = None;
                }
                None if h < super::scenario::SUPPORT_CLEARANCE => *a = Some(w),
                _ => {}
            }
        }
    }

    /// Updates the joint-limit excursion from the plant's true configuration and
    /// follows the stance points' stretches on the ground (after the push start).
    pub fn observe(&mut self, plant: &Simulator) {
        if self.watching {
            self.follow_steps(plant);
        }
        let model = plant.model();
        let q = plant.q();
        for i in 0..model.n_actuated() {
            let j = model.actuated_joint(i);
            let e = (q[j.idx_q] - j.upper).max(j.lower - q[j.idx_q]);
            if e.is_finite() {
                self.joint_excess = self.joint_excess.max(e);
            }
        }
    }

    /// The judgement at the end of the run (`fell`: whether the trial fell).
    pub fn judge(&mut self, plant: &Simulator, fell: bool) -> Recovery {
        let c = self.criteria;
        let mut r = Recovery {
            joint_limit_excess_rad: self.joint_excess,
            ..Recovery::default()
        };
        let model: &Model = plant.model();
        let ok = dynamics::forward_kinematics(
            model,
            &mut self.data,
            plant.q().as_slice(),
            plant.v().as_slice(),
            self.zero.as_slice(),
        )
        .is_ok();
        if ok {
            dynamics::com::center_of_mass_from_kinematics(model, &mut self.data);
            let (com, vcom) = (self.data.com, self.data.vcom);
            r.com_speed_mps = vcom.norm();
            let omega = (-model.gravity.z / com.z.max(1e-3)).sqrt();
            let xi = Vector2::new(com.x + vcom.x / omega, com.y + vcom.y / omega);
            let hull = bounds::convex_hull(&super::scenario::support_points(plant));
            r.capture_point_margin_m = if hull.len() >= 3 {
                bounds::margin(&hull, &xi)
            } else {
                f64::NEG_INFINITY
            };
        } else {
            r.com_speed_mps = f64::INFINITY;
            r.capture_point_margin_m = f64::NEG_INFINITY;
        }
        let end = self.point_positions(plant);
        let (slip, point) = self
            .anchors
            .iter()
            .zip(&end)
            .enumerate()
            .filter_map(|(i, (a, e))| a.map(|a| ((e - a).xy().norm(), i)))
            .fold(self.slip, |best, x| if x.0 > best.0 { x } else { best });
        r.max_slip_m = slip;
        if slip > 0.0 {
            r.max_slip_point = plant.contact_points().get(point).map(|p| p.name.clone());
        }
        if fell {
            r.failed.push("fell");
        }
        // NaN fails every condition.
        let fails = |ok: bool, x: f64| !ok || x.is_nan();
        if fails(r.com_speed_mps < c.com_speed, r.com_speed_mps) {
            r.failed.push("com_speed");
        }
        if fails(r.capture_point_margin_m > 0.0, r.capture_point_margin_m) {
            r.failed.push("capture_point");
        }
        if fails(r.max_slip_m <= c.slip, r.max_slip_m) {
            r.failed.push("slip");
        }
        if fails(
            r.joint_limit_excess_rad <= c.joint_excess,
            r.joint_limit_excess_rad,
        ) {
            r.failed.push("joint_limit");
        }
        r
    }
}
