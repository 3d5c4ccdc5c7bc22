//! Reactive stepping: when the capture point is about to leave the support polygon, a step
//! planned from it (Pratt's capture point; Koolen et al. 2012; Englsberger's DCM), carried out by
//! the same controller and QP as standing.
//!
//! The [`Stepper`] runs beside [`Controller::step`], once per tick before it, and drives the
//! controller through its public interface only (contacts broken and made with force ramps, one
//! SE(3) swing task with feed-forward, the CoM reference). Its phases:
//!
//! 1. **Standing** (double support): each tick the capture point is predicted
//!    [`StepperSettings::trigger_horizon`] ahead with the CoP at its best place in the polygon and
//!    the disturbance observer's force ([`planner::predicted_capture_point`]). When it leaves the
//!    polygon by more than the trigger margin and a step does better than staying (the step's
//!    capture margin at touchdown times `e^{−ωΔt_s}` against the prediction's margin in the
//!    polygon: a side step usually does worse, [`super::capturability`]), the foot on the side it
//!    is heading to (later: the other foot) has its contact broken with the `unload_time` ramp.
//! 2. **Unloading**: the ramp takes the foot's force bound to zero; the contact is then gone.
//! 3. **Swinging**: the swing task ([`SWING_TASK`]) follows a [`swing::SwingTrajectory`] to the
//!    landing point, re-planned every tick from the measured capture point predicted at touchdown
//!    with the commanded stance CoP ([`planner::landing_point`], step adjustment) until
//!    [`StepperSettings::freeze_share`] of the swing is left; touchdown is detected from the
//!    plant's sensed normal force on the foot (after half the swing), and a late foot keeps
//!    descending until it is sensed.
//! 4. **Loading**: the contact is made again where the foot landed, its sole held flat (zero
//!    relative velocity: the swing reference ends at rest), with the `load_time` ramp; the CoM
//!    task brings the capture point onto the landed sole ([`StepperSettings::capture_gain`]),
//!    then shifts the CoM to the middle of the new support ([`WEIGHT_SHIFT_TIME`]). Back in
//!    standing, a second step follows when the capture point is still leaving (N-step), up to
//!    [`StepperSettings::max_steps`].
//!
//! [`Controller::step`]: crate::Controller::step

pub mod planner;
pub mod swing;

use crate::{ControlError, Controller};
use dynamics::ReferenceFrame;
use nalgebra::{DVector, Vector2, Vector3};
use planner::{
    landing_point, nearest_point, predicted_capture_point, HullScratch, Landing, Soles, StanceFrame,
};
use robots::StepLimits;
use serde::Serialize;
use std::sync::Arc;
use swing::SwingTrajectory;
use tasks::{Contact, FrameTask, VectorReference};

/// The swing tasks' name prefix: the task that swings the foot of contact `C` is
/// `swing_foot_C` (one per foot, made at its first lift-off and then removed and restored by
/// name, [`Controller::restore_task`], so that a step allocates nothing).
pub const SWING_TASK: &str = "swing_foot";

/// The posture task the stepper masks during a swing ([`crate::lab::scenario`]'s, a
/// `tasks::PostureTask`): the swinging leg's joints are the swing task's, and the posture's pull
/// toward the standing angles would make the foot lag its reference.
pub const POSTURE_TASK: &str = "posture";

/// How the stepper decides and moves (defaults measured on the built-in biped; see the README's
/// stepping figures).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepperSettings {
    /// How far ahead the capture point is predicted for the step decision (s).
    pub trigger_horizon: f64,
    /// A step starts when the predicted capture point is outside the polygon by more than this
    /// (m; negative: already when it comes this close to the edge).
    pub trigger_margin: f64,
    /// The landing offset `b` beyond the capture point at touchdown, as a share of half the
    /// sole's least width.
    pub capture_offset_share: f64,
    /// The landing point stays fixed over this last share of the swing.
    pub freeze_share: f64,
    /// At most this many steps per run.
    pub max_steps: usize,
    /// The swing task's stiffness (1/s²; damping `2√kp`).
    pub swing_kp: f64,
    /// The swing task's weight.
    pub swing_weight: f64,
    /// During a swing, the posture task's rows on the joints that carry the swing foot keep
    /// this share of their weight ([`Controller::set_task_mask`]); 1 (the default) leaves the
    /// posture whole. The posture's pull toward the standing angles is most of the swing foot's
    /// lag at the apex (on the biped's 1.5 × forward step, 17 mm low with 1, 10 mm with 0.1),
    /// not of its lag at touchdown (the CoM task's share of the trade-off).
    /// Measured on the built-in biped and Talos (README, Stepping; before the swing's
    /// horizontal window widened to 90 %, after which 0.1 took the biped's 1.5 × forward
    /// landing from 9.2 to 4.0 mm): 0.1 halved the landing miss
    /// of the four 1.5 × trials (13–18 mm → 3–7 mm) and raised the biped's 135° and 180° sweep
    /// results by 17 % and 6 %, but the biped's step-adjustment trial (a side push during the
    /// swing) fell; 0.15 and 0.25 cost Talos's backward sweep (1.57 → 1.48, 1.15); 0 cost the
    /// biped's backward 38 %. No share was better everywhere, so the default keeps the posture.
    pub swing_posture_share: f64,
    /// A soft landing (`None`, the default: the time-based descent only). Measured (README,
    /// Stepping): it brings the four 1.5 × trials' landings within 3.5 mm of the plan at
    /// 0.04–0.09 m/s, where the default misses by 7.9–11.1 mm at 0.19–0.38 m/s, but it costs
    /// recovery (the 8-direction sweeps forward: the biped 2.07 → 1.66 × the 0-step bound,
    /// Talos 1.70 → 1.58): late in the swing the CoM task uses the swinging leg as a reaction
    /// mass, and a foot held to its reference lends it less.
    pub soft_landing: Option<SoftLanding>,
    /// Touchdown: the foot's sensed normal force exceeds this share of the robot's weight.
    pub touchdown_load_share: f64,
    /// After touchdown, the capture point is brought to the landed sole's centre at this rate
    /// (1/s): `ξ̇ = −k (ξ − ξ*)`, i.e. the CoP `p* = ξ + (k/ω)(ξ − ξ*)` and the CoM acceleration
    /// `ω² (c − p*)` (Englsberger's DCM control), instead of the CoM task's own stiffness toward
    /// the support's middle, which would ask for the CoP at the sole's edge and roll it.
    pub capture_gain: f64,
    /// The capture ends, and the weight shift to the support's middle begins, when the capture
    /// point and the CoM are this close to the landed sole's centre (m), or after
    /// `capture_timeout` seconds.
    pub capture_tolerance: f64,
    /// See `capture_tolerance` (s).
    pub capture_timeout: f64,
}

impl Default for StepperSettings {
    fn default() -> Self {
        StepperSettings {
            trigger_horizon: 0.1,
            trigger_margin: 0.0,
            capture_offset_share: 1.5,
            freeze_share: 0.25,
            max_steps: 4,
            swing_kp: 400.0,
            swing_weight: 1.0,
            swing_posture_share: 1.0,
            soft_landing: None,
            touchdown_load_share: 0.05,
            capture_gain: 2.0,
            capture_tolerance: 0.01,
            capture_timeout: 0.5,
        }
    }
}

/// A landing that puts the sole down on its planned point at a chosen speed: over the swing's
/// shares [`LANDING_RAMP`] the swing task's weight rises smoothly (`3u² − 2u³`) from
/// `swing_weight` to `weight × swing_weight`, and the descent follows the approach of
/// [`swing::Approach`] (never faster than `touchdown_speed + 20 h` at the sole's height `h`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoftLanding {
    /// The speed at which the sole meets the ground (m/s, > 0).
    pub touchdown_speed: f64,
    /// The swing task's weight at touchdown, as a multiple of `swing_weight` (≥ 1).
    pub weight: f64,
}

impl Default for SoftLanding {
    /// 0.05 m/s and × 10: the four 1.5 × trials land at 0.04–0.09 m/s (README, Stepping).
    fn default() -> Self {
        SoftLanding {
            touchdown_speed: 0.05,
            weight: 10.0,
        }
    }
}

/// The shares of the swing over which a soft landing raises the swing task's weight.
pub const LANDING_RAMP: (f64, f64) = (0.6, 0.9);

/// Step records kept without allocating (more allocate).
const STEP_RECORDS: usize = 16;

/// One step taken (`steps` in `wbc balance --json`).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct StepRecord {
    /// The stepping contact.
    pub foot: Arc<str>,
    /// When the contact was gone (s).
    pub liftoff_s: f64,
    /// When the foot was sensed on the ground (s); `None`: it never landed.
    pub touchdown_s: Option<f64>,
    /// The last planned landing point of the sole's centre (m, world).
    pub planned_xy: [f64; 2],
    /// The stance sole's centre when the landing was last planned (m, world): the reach
    /// ellipse of `StepLimits` is about the swing foot's home beside it.
    pub stance_xy: [f64; 2],
    /// The stance sole's heading then (rad, its x axis from the world's +x about +z): the
    /// ellipse's forward axis.
    pub stance_heading_rad: f64,
    /// Where the sole's centre landed (m, world).
    pub landed_xy: Option<[f64; 2]>,
    /// The sole centre's downward speed at the first tick the plant sensed a load on the foot in
    /// the second half of the swing (m/s): the speed of the impact. `None`: no contact yet.
    pub impact_speed_mps: Option<f64>,
}

/// The stepper's phase.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Phase {
    /// Double support, watching the capture point.
    Standing,
    /// The foot's contact ramps down.
    Unloading {
        /// Index of the swing foot (in the stepper's feet).
        foot: usize,
    },
    /// The foot is in the air.
    Swinging {
        /// Index of the swing foot.
        foot: usize,
        /// +1 when it swings on the stance foot's left, −1 on its right.
        side: f64,
    },
    /// The foot's contact ramps up after touchdown.
    Loading {
        /// Index of the foot.
        foot: usize,
        /// When the ramp ends (s).
        until: f64,
    },
}

/// The sole's rotation made parallel to the ground: `R` turned by the smallest rotation that
/// takes its normal `R n` (`n` the contact normal in the sole frame) onto the world's z, its yaw
/// kept. A foot that lifts off rolled onto its toes lands flat.
fn flat_rotation(r: &nalgebra::Matrix3<f64>, n: &Vector3<f64>) -> nalgebra::Matrix3<f64> {
    let rn = r * n;
    match nalgebra::Rotation3::rotation_between(&rn, &Vector3::z()) {
        Some(align) => align.matrix() * r,
        None => *r,
    }
}

/// The CoP of the last command's contact forces, `Σ f_z,i p_i / Σ f_z,i` over the controller's
/// contact points (world xy); `None` without normal force.
fn commanded_cop(ctrl: &Controller) -> Option<Vector2<f64>> {
    let forces = &ctrl.command().forces;
    let (mut moment, mut total, mut i) = (Vector2::zeros(), 0.0, 0);
    for c in ctrl.contacts() {
        let m = dynamics::kinematics::frame_placement_of(ctrl.model(), ctrl.data(), c.frame);
        for p in c.local_points() {
            let f = forces.get(i)?;
            moment += m.act_point(p).xy() * f.z;
            total += f.z;
            i += 1;
        }
    }
    (total > 1e-6).then(|| moment / total)
}

/// How a plan runs the capture point forward: from `xi` for `horizon` seconds with the CoP at
/// `cop` (default: the stance sole's point nearest to it) and the CoP shift `shift` of an
/// external force, `ω` the pendulum's.
#[derive(Clone, Copy, Debug)]
struct Prediction {
    xi: Vector2<f64>,
    shift: Vector2<f64>,
    omega: f64,
    horizon: f64,
    cop: Option<Vector2<f64>>,
}

impl Prediction {
    /// No external force, the CoP at its best in the stance sole.
    fn pushless(xi: Vector2<f64>, omega: f64, horizon: f64) -> Self {
        Prediction {
            xi,
            shift: Vector2::zeros(),
            omega,
            horizon,
            cop: None,
        }
    }
}

/// What the CoM reference does after a touchdown: first the capture point is brought onto the
/// landed sole's centre (the CoP then stays inside that sole, instead of at its edge), then the
/// CoM moves to the middle of the new support along a minimum-jerk curve.
#[derive(Clone, Copy, Debug, PartialEq)]
struct CaptureTarget {
    /// The landed sole's centre (m).
    landed: Vector2<f64>,
    /// The middle of the new support (m).
    middle: Vector2<f64>,
    /// The CoM height held meanwhile (m).
    height: f64,
    /// When the capture hands over to the shift at the latest (s).
    until: f64,
    /// Once shifting: the start time and the CoM's start position.
    shift: Option<(f64, Vector2<f64>)>,
}

/// How long the CoM takes from the landed sole to the middle of the support (s).
pub const WEIGHT_SHIFT_TIME: f64 = 1.0;

/// A stepping foot: its contact as the controller had it at the start, and its sole's centre.
#[derive(Clone, Debug)]
struct Foot {
    contact: Contact,
    centre: Vector3<f64>,
    /// The contact's name, shared with the step records without allocating.
    name: Arc<str>,
    /// Its swing task's name (`SWING_TASK` + `_` + contact).
    swing_task: String,
    /// The posture mask of its swing (`swing_posture_share` on the joints that carry the foot,
    /// 1 elsewhere), or
    /// empty when the controller has no posture task over the actuated joints.
    posture_mask: Vec<f64>,
}

/// Reactive stepping beside a controller (see the module documentation).
pub struct Stepper {
    /// Decision and motion settings.
    pub settings: StepperSettings,
    limits: StepLimits,
    feet: [Foot; 2],
    phase: Phase,
    steps: Vec<StepRecord>,
    swing: Option<SwingTrajectory>,
    landing: Option<Landing>,
    mass: f64,
    com_height: Option<f64>,
    frame_reference: VectorReference,
    com_reference: VectorReference,
    polygon: Vec<Vector2<f64>>,
    shape: Vec<Vector2<f64>>,
    hulls: HullScratch,
    capture: Option<CaptureTarget>,
    reach: Vec<Vector2<f64>>,
    capture_point: Vector2<f64>,
    /// The posture mask outside a swing (all ones; empty without a posture task).
    posture_unmasked: Vec<f64>,
}

/// The posture mask that leaves the joints carrying `frame` (those on its path to the root) to
/// the swing task: `share` on them, 1 on every other actuated joint.
fn leg_mask(model: &dynamics::Model, frame: usize, share: f64) -> Vec<f64> {
    let body = model.frames[frame].parent;
    (0..model.n_actuated())
        .map(|i| {
            let joint = model.dof_joint[model.actuated_offset() + i];
            match body {
                Some(b) if model.is_ancestor(joint, b) => share,
                _ => 1.0,
            }
        })
        .collect()
}

impl Stepper {
    /// A stepper for `ctrl`'s two feet named by `limits.feet` (contacts of the controller now),
    /// with the default settings ([`Stepper::with_settings`]).
    pub fn new(ctrl: &mut Controller, limits: StepLimits) -> Result<Stepper, ControlError> {
        Stepper::with_settings(ctrl, limits, StepperSettings::default())
    }

    /// A stepper for `ctrl`'s two feet named by `limits.feet` (contacts of the controller now).
    /// Each foot's swing task ([`SWING_TASK`]) is made here, with `settings.swing_kp` and
    /// `swing_weight`, and kept removed until its lift-off restores it: after this, stepping
    /// allocates nothing. A posture task named [`POSTURE_TASK`] over the actuated joints is
    /// masked during each swing (`settings.swing_posture_share` on the swinging leg) and unmasked
    /// (all ones) at touchdown: the stepper owns that task's mask. An error when the share is
    /// outside [0, 1], or a soft landing's speed is not > 0 or its weight not ≥ 1.
    pub fn with_settings(
        ctrl: &mut Controller,
        limits: StepLimits,
        settings: StepperSettings,
    ) -> Result<Stepper, ControlError> {
        let na = ctrl.model().n_actuated();
        let has_posture = ctrl
            .tasks()
            .iter()
            .any(|t| t.task.name() == POSTURE_TASK && t.task.dim() == na);
        if has_posture && !(0.0..=1.0).contains(&settings.swing_posture_share) {
            return Err(ControlError::TaskMask {
                task: POSTURE_TASK.to_string(),
                len: na,
            });
        }
        if let Some(l) = settings.soft_landing {
            if !(l.touchdown_speed.is_finite() && l.touchdown_speed > 0.0) {
                return Err(ControlError::StepperSetting {
                    key: "soft_landing.touchdown_speed",
                    value: l.touchdown_speed,
                    range: "finite and > 0 (m/s)",
                });
            }
            if !(l.weight.is_finite() && l.weight >= 1.0) {
                return Err(ControlError::StepperSetting {
                    key: "soft_landing.weight",
                    value: l.weight,
                    range: "finite and ≥ 1 (a multiple of swing_weight)",
                });
            }
        }
        let foot = |name: &str| -> Result<Foot, ControlError> {
            let c = ctrl
                .contacts()
                .iter()
                .find(|c| c.name == name)
                .ok_or_else(|| ControlError::UnknownName(name.to_string()))?;
            let pts = c.local_points();
            let centre = pts.iter().sum::<Vector3<f64>>() / pts.len().max(1) as f64;
            let mut contact = c.clone();
            contact.reference = None;
            let posture_mask = if has_posture {
                leg_mask(ctrl.model(), c.frame, settings.swing_posture_share)
            } else {
                Vec::new()
            };
            Ok(Foot {
                name: Arc::from(name),
                swing_task: format!("{SWING_TASK}_{name}"),
                contact,
                centre,
                posture_mask,
            })
        };
        let feet = [foot(&limits.feet[0])?, foot(&limits.feet[1])?];
        let stepper = Stepper {
            settings,
            feet,
            limits,
            phase: Phase::Standing,
            steps: Vec::with_capacity(STEP_RECORDS),
            swing: None,
            landing: None,
            mass: ctrl.model().total_mass(),
            com_height: None,
            frame_reference: VectorReference::constant(DVector::zeros(6)),
            com_reference: VectorReference::constant(DVector::zeros(3)),
            polygon: Vec::with_capacity(16),
            shape: Vec::with_capacity(8),
            hulls: HullScratch::with_capacity(16),
            capture: None,
            reach: Vec::with_capacity(planner::REACH_SAMPLES + 1),
            capture_point: Vector2::zeros(),
            posture_unmasked: if has_posture {
                vec![1.0; na]
            } else {
                Vec::new()
            },
        };
        for foot in 0..2 {
            stepper.make_swing_task(ctrl, foot)?;
            ctrl.remove_task(&stepper.feet[foot].swing_task)?;
        }
        Ok(stepper)
    }

    /// Adds foot `foot`'s swing task, holding the foot where it is (SE(3), `swing_kp` with
    /// critical damping, `swing_weight`).
    fn make_swing_task(&self, ctrl: &mut Controller, foot: usize) -> Result<(), ControlError> {
        let frame = self.feet[foot].contact.frame;
        let m = dynamics::kinematics::frame_placement_of(ctrl.model(), ctrl.data(), frame);
        let mut task = FrameTask::new(
            &self.feet[foot].swing_task,
            ctrl.model(),
            frame,
            [true; 6],
            m.translation,
            m.rotation,
            self.settings.swing_kp,
        );
        task.kd = 2.0 * self.settings.swing_kp.sqrt();
        ctrl.add_task(Box::new(task), self.settings.swing_weight)
    }

    /// The steps taken so far.
    pub fn steps(&self) -> &[StepRecord] {
        &self.steps
    }

    /// The phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The step limits.
    pub fn limits(&self) -> &StepLimits {
        &self.limits
    }

    /// The landing point being planned or last planned.
    pub fn landing(&self) -> Option<&Landing> {
        self.landing.as_ref()
    }

    /// The swing trajectory of the step in progress.
    pub fn swing(&self) -> Option<&SwingTrajectory> {
        match self.phase {
            Phase::Swinging { .. } => self.swing.as_ref(),
            _ => None,
        }
    }

    /// The name of foot `k` (0 or 1).
    pub fn foot_name(&self, k: usize) -> &str {
        &self.feet[k.min(1)].contact.name
    }

    /// The index of the foot named `name`.
    fn foot_index(&self, name: &str) -> Option<usize> {
        self.feet.iter().position(|f| f.contact.name == name)
    }

    /// The boundary of the region the swing foot's centre can land in (world xy, closed), as
    /// last planned: the reach ellipse about its home beside the stance foot.
    pub fn reach_region(&self) -> &[Vector2<f64>] {
        &self.reach
    }

    /// The capture point the last update saw (m, world).
    pub fn capture_point(&self) -> Vector2<f64> {
        self.capture_point
    }

    /// One tick, before [`Controller::step`]: `loads[k]` is foot k's sensed normal force (N, the
    /// foot's force sensing). Reads the controller's last dynamics (its CoM, the feet) and
    /// external-force estimate; changes its contacts, swing task and CoM reference.
    pub fn update(&mut self, ctrl: &mut Controller, loads: [f64; 2]) -> Result<(), ControlError> {
        let t = ctrl.time();
        if t <= 0.0 {
            return Ok(());
        }
        let (com, vcom) = (ctrl.data().com, ctrl.data().vcom);
        let g = -ctrl.model().gravity.z;
        if !(com.z > 1e-3 && com.iter().chain(vcom.iter()).all(|x| x.is_finite())) {
            return Ok(());
        }
        let z0 = *self.com_height.get_or_insert(com.z);
        let omega = (g / com.z).sqrt();
        let xi = com.xy() + vcom.xy() / omega;
        self.capture_point = xi;
        let shift = self.force_shift(ctrl, omega);
        if matches!(self.phase, Phase::Loading { .. } | Phase::Standing) {
            self.capture_tick(ctrl, &com, &vcom, omega)?;
        }
        match self.phase {
            Phase::Standing => self.watch(ctrl, &xi, &shift, omega),
            Phase::Unloading { foot } => {
                if ctrl
                    .contacts()
                    .iter()
                    .any(|c| c.name == self.feet[foot].contact.name)
                {
                    return Ok(());
                }
                self.lift_off(ctrl, foot)?;
                self.swing_tick(ctrl, loads, &xi, &shift, omega, z0)
            }
            Phase::Swinging { .. } => self.swing_tick(ctrl, loads, &xi, &shift, omega, z0),
            Phase::Loading { until, .. } => {
                if t >= until {
                    self.phase = Phase::Standing;
                }
                Ok(())
            }
        }
    }

    /// After a touchdown: the CoM reference that makes the CoM task a capture-point controller
    /// toward the landed sole's centre (its position and velocity the CoM's own, so its
    /// stiffness and damping act only on the height; its acceleration `ω² (c − p*)`), then the
    /// minimum-jerk shift of the CoM to the support's middle (position, velocity and
    /// acceleration feed-forward), which then stays the CoM task's constant reference.
    fn capture_tick(
        &mut self,
        ctrl: &mut Controller,
        com: &Vector3<f64>,
        vcom: &Vector3<f64>,
        omega: f64,
    ) -> Result<(), ControlError> {
        let Some(mut target) = self.capture else {
            return Ok(());
        };
        let t = ctrl.time();
        let xi = com.xy() + vcom.xy() / omega;
        let tol = self.settings.capture_tolerance;
        let r = &mut self.com_reference;
        r.position[2] = target.height;
        r.velocity[2] = 0.0;
        r.acceleration[2] = 0.0;
        if target.shift.is_none()
            && (t >= target.until
                || ((xi - target.landed).norm() < tol
                    && (com.xy() - target.landed).norm() < 2.0 * tol))
        {
            target.shift = Some((t, com.xy()));
        }
        match target.shift {
            None => {
                let cop = xi + (xi - target.landed) * (self.settings.capture_gain / omega);
                for k in 0..2 {
                    r.position[k] = com[k];
                    r.velocity[k] = vcom[k];
                    r.acceleration[k] = omega * omega * (com[k] - cop[k]);
                }
                self.capture = Some(target);
            }
            Some((t0, start)) => {
                let tt = WEIGHT_SHIFT_TIME;
                let s = ((t - t0) / tt).clamp(0.0, 1.0);
                let (p, dp, ddp) = (
                    10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5),
                    (30.0 * s * s - 60.0 * s.powi(3) + 30.0 * s.powi(4)) / tt,
                    (60.0 * s - 180.0 * s * s + 120.0 * s.powi(3)) / (tt * tt),
                );
                let d = target.middle - start;
                for k in 0..2 {
                    r.position[k] = start[k] + d[k] * p;
                    r.velocity[k] = d[k] * dp;
                    r.acceleration[k] = d[k] * ddp;
                }
                self.capture = (s < 1.0).then_some(target);
            }
        }
        ctrl.set_reference("com", &self.com_reference)
    }

    /// Ends the capture control at once: the CoM task holds the support's middle.
    fn end_capture(&mut self, ctrl: &mut Controller) -> Result<(), ControlError> {
        let Some(target) = self.capture.take() else {
            return Ok(());
        };
        let r = &mut self.com_reference;
        for k in 0..2 {
            r.position[k] = target.middle[k];
        }
        r.position[2] = target.height;
        r.velocity.fill(0.0);
        r.acceleration.fill(0.0);
        ctrl.set_reference("com", &self.com_reference)
    }

    /// The CoP shift `F/(m ω²)` of the observer's external force (world xy): the base
    /// coordinates of a free-flyer's generalised force are the total external force in the
    /// base frame.
    fn force_shift(&self, ctrl: &Controller, omega: f64) -> Vector2<f64> {
        let tau = ctrl.external_force();
        if tau.len() < 3 || !ctrl.model().has_free_flyer() {
            return Vector2::zeros();
        }
        let f = ctrl.data().o_m_i[0].rotation * Vector3::new(tau[0], tau[1], tau[2]);
        let s = f.xy() / (self.mass * omega * omega);
        if s.iter().all(|x| x.is_finite()) {
            s
        } else {
            Vector2::zeros()
        }
    }

    /// Foot k's sole corners (world xy) appended to the polygon buffer, its centre and x axis.
    fn sole(&mut self, ctrl: &Controller, k: usize) -> (Vector3<f64>, Vector3<f64>) {
        let f = &self.feet[k];
        let m =
            dynamics::kinematics::frame_placement_of(ctrl.model(), ctrl.data(), f.contact.frame);
        for p in f.contact.local_points() {
            self.polygon.push(m.act_point(p).xy());
        }
        (m.act_point(&f.centre), m.rotation.column(0).into_owned())
    }

    /// The downward speed of foot k's sole centre (m/s, world), from the state of the
    /// controller's last tick: `−e_zᵀ R (v + ω × c)` with the frame's local twist `(v, ω)`.
    fn sole_descent_speed(&self, ctrl: &Controller, k: usize) -> f64 {
        let f = &self.feet[k];
        let (model, data) = (ctrl.model(), ctrl.data());
        let m = dynamics::kinematics::frame_placement_of(model, data, f.contact.frame);
        let twist = dynamics::kinematics::frame_velocity_local(model, data, f.contact.frame);
        -(m.rotation * (twist.linear + twist.angular.cross(&f.centre))).z
    }

    /// Standing: starts a step when the predicted capture point leaves the polygon.
    fn watch(
        &mut self,
        ctrl: &mut Controller,
        xi: &Vector2<f64>,
        shift: &Vector2<f64>,
        omega: f64,
    ) -> Result<(), ControlError> {
        if self.steps.len() >= self.settings.max_steps {
            return Ok(());
        }
        self.polygon.clear();
        let (c0, _) = self.sole(ctrl, 0);
        let (c1, _) = self.sole(ctrl, 1);
        let hull = self.hulls.hull_of(&self.polygon);
        if hull.len() < 3 {
            return Ok(());
        }
        let cop = nearest_point(hull, xi);
        let ahead = predicted_capture_point(xi, &cop, shift, omega, self.settings.trigger_horizon);
        let ankle = super::bounds::margin(hull, &ahead);
        if ankle >= -self.settings.trigger_margin {
            return Ok(());
        }
        // The first step: the foot on the side the capture point heads to; the next ones
        // alternate (the stance foot of a step swings next).
        let foot = match self.steps.last().and_then(|r| self.foot_index(&r.foot)) {
            Some(last) => 1 - last,
            None => {
                let mid = 0.5 * (c0.xy() + c1.xy());
                let u = ahead - mid;
                if (c0.xy() - mid).dot(&u) >= (c1.xy() - mid).dot(&u) {
                    0
                } else {
                    1
                }
            }
        };
        // Step only when it does better than the ankle: the step's capture margin at touchdown,
        // brought back to now by e^{−ωΔt_s} (a capture-point distance grows by e^{ωΔt_s} over
        // the step), against the margin of the predicted capture point in the polygon. A side
        // step, whose stance CoP during the swing is on the far foot, often does worse (see
        // [`super::capturability`]).
        if self.step_margin(ctrl, foot, &ahead, omega) < ankle {
            return Ok(());
        }
        self.end_capture(ctrl)?;
        ctrl.remove_contact(&self.feet[foot].contact.name, self.limits.unload_time)?;
        self.phase = Phase::Unloading { foot };
        Ok(())
    }

    /// The landing for a step of `foot` (on `side` of the stance foot; `None`: the side it is on
    /// now) when the capture point runs forward as `run` says.
    fn plan(
        &mut self,
        ctrl: &Controller,
        foot: usize,
        side: Option<f64>,
        run: Prediction,
    ) -> Landing {
        let Prediction {
            xi,
            shift,
            omega,
            horizon,
            cop,
        } = run;
        self.polygon.clear();
        let (c_swing, _) = self.sole(ctrl, foot);
        let n = self.polygon.len();
        let (c_stance, x_stance) = self.sole(ctrl, 1 - foot);
        self.shape.clear();
        self.shape
            .extend(self.polygon[..n].iter().map(|p| p - c_swing.xy()));
        let stance_hull = self.hulls.hull_of(&self.polygon[n..]);
        let cop = cop.unwrap_or_else(|| nearest_point(stance_hull, &xi));
        let xi_td = predicted_capture_point(&xi, &cop, &shift, omega, horizon);
        let stance = StanceFrame::new(c_stance, x_stance);
        let side = side.unwrap_or(if stance.local(&c_swing.xy()).y >= 0.0 {
            1.0
        } else {
            -1.0
        });
        let offset = self.settings.capture_offset_share * 0.5 * self.limits.geometry.sole_width;
        planner::reach_boundary(&self.limits, &stance, side, &mut self.reach);
        let mut soles = Soles {
            stance: &self.polygon[n..],
            swing: &self.shape,
            scratch: &mut self.hulls,
        };
        landing_point(&self.limits, &stance, side, &xi_td, offset, &mut soles)
    }

    /// The capture margin of a step of `foot` starting now, in present-time units: the margin
    /// at touchdown of the capture point `xi` run for the time to touchdown with the CoP at the
    /// stance sole (the push over) inside the planned landing's support, times `e^{−ωΔt_s}`.
    fn step_margin(
        &mut self,
        ctrl: &Controller,
        foot: usize,
        xi: &Vector2<f64>,
        omega: f64,
    ) -> f64 {
        let t = self.limits.time_to_touchdown();
        let landing = self.plan(ctrl, foot, None, Prediction::pushless(*xi, omega, t));
        landing.margin * (-omega * t).exp()
    }

    /// The contact is gone: the swing task takes the foot from where it is.
    fn lift_off(&mut self, ctrl: &mut Controller, foot: usize) -> Result<(), ControlError> {
        let t = ctrl.time();
        self.polygon.clear();
        let (c_swing, _) = self.sole(ctrl, foot);
        let (c_stance, x_stance) = self.sole(ctrl, 1 - foot);
        let stance = StanceFrame::new(c_stance, x_stance);
        let side = if stance.local(&c_swing.xy()).y >= 0.0 {
            1.0
        } else {
            -1.0
        };
        let frame = self.feet[foot].contact.frame;
        let m = dynamics::kinematics::frame_placement_of(ctrl.model(), ctrl.data(), frame);
        let flat = flat_rotation(&m.rotation, &self.feet[foot].contact.local_axes[0]);
        let l = &self.limits;
        self.swing = Some(SwingTrajectory::new(
            t,
            l.swing_time,
            l.lift_height,
            m.translation,
            flat,
        ));
        let name = &self.feet[foot].swing_task;
        if ctrl.restore_task(name).is_ok() {
            // A soft landing left its weight raised.
            if let Some(entry) = ctrl.task_mut(name) {
                entry.weight = self.settings.swing_weight;
            }
            // The foot's swing task from an earlier step: held where the foot is now.
            let r = &mut self.frame_reference;
            let theta = dynamics::spatial::log3(&m.rotation);
            for k in 0..3 {
                r.position[k] = m.translation[k];
                r.position[k + 3] = theta[k];
            }
            r.velocity.fill(0.0);
            r.acceleration.fill(0.0);
            ctrl.set_reference(name, &self.frame_reference)?;
        } else {
            // The controller no longer keeps it (more tasks removed since): made again (an
            // active task of that name makes `add_task` fail with `DuplicateName`).
            self.make_swing_task(ctrl, foot)?;
        }
        if !self.feet[foot].posture_mask.is_empty() {
            ctrl.set_task_mask(POSTURE_TASK, &self.feet[foot].posture_mask)?;
        }
        self.steps.push(StepRecord {
            foot: Arc::clone(&self.feet[foot].name),
            liftoff_s: t,
            touchdown_s: None,
            planned_xy: [c_swing.x, c_swing.y],
            stance_xy: [stance.centre.x, stance.centre.y],
            stance_heading_rad: stance.heading(),
            landed_xy: None,
            impact_speed_mps: None,
        });
        self.phase = Phase::Swinging { foot, side };
        Ok(())
    }

    /// Swinging: re-plan the landing, detect touchdown, else follow the trajectory.
    fn swing_tick(
        &mut self,
        ctrl: &mut Controller,
        loads: [f64; 2],
        xi: &Vector2<f64>,
        shift: &Vector2<f64>,
        omega: f64,
        com_height: f64,
    ) -> Result<(), ControlError> {
        let Phase::Swinging { foot, side } = self.phase else {
            return Ok(());
        };
        let t = ctrl.time();
        let Some(swing) = self.swing.as_ref() else {
            return Ok(());
        };
        let (t0, duration, touchdown) = (swing.t0, swing.duration, swing.touchdown_time());
        let rotation = swing.rotation;
        let weight = self.mass * -ctrl.model().gravity.z;
        let late = t - t0 > 0.5 * duration;
        let unsensed = self
            .steps
            .last()
            .is_some_and(|r| r.impact_speed_mps.is_none());
        if late && loads[foot] > 0.0 && unsensed {
            let speed = self.sole_descent_speed(ctrl, foot);
            if let Some(r) = self.steps.last_mut() {
                r.impact_speed_mps = Some(speed);
            }
        }
        if late && loads[foot] > self.settings.touchdown_load_share * weight {
            return self.touch_down(ctrl, foot, com_height);
        }
        let remaining = touchdown - t;
        if remaining > self.settings.freeze_share * duration {
            // The stance CoP the controller commands (its CoM task may not put it at the edge).
            let cop = commanded_cop(ctrl);
            let run = Prediction {
                xi: *xi,
                shift: *shift,
                omega,
                horizon: remaining,
                cop,
            };
            let landing = self.plan(ctrl, foot, Some(side), run);
            let goal = landing.point - (rotation * self.feet[foot].centre).xy();
            if let (Some(s), Some(r)) = (self.swing.as_mut(), self.steps.last_mut()) {
                s.goal = goal;
                r.planned_xy = [landing.point.x, landing.point.y];
                r.stance_xy = [landing.stance.centre.x, landing.stance.centre.y];
                r.stance_heading_rad = landing.stance.heading();
            }
            self.landing = Some(landing);
        }
        let dt = ctrl.settings.dt;
        let approach = self.settings.soft_landing.map(|l| {
            let frame = self.feet[foot].contact.frame;
            let (model, data) = (ctrl.model(), ctrl.data());
            let m = dynamics::kinematics::frame_placement_of(model, data, frame);
            let v = dynamics::frame_velocity(model, data, frame, ReferenceFrame::LocalWorldAligned);
            let kp = self.settings.swing_kp;
            swing::Approach {
                z: m.translation.z,
                vz: v.linear.z,
                touchdown_speed: l.touchdown_speed,
                gain_ratio: kp / (2.0 * kp.sqrt()),
            }
        });
        if let Some(l) = self.settings.soft_landing {
            let (a, b) = LANDING_RAMP;
            let u = (((t + dt - t0) / duration - a) / (b - a)).clamp(0.0, 1.0);
            let w = self.settings.swing_weight * (1.0 + (l.weight - 1.0) * u * u * (3.0 - 2.0 * u));
            if let Some(entry) = ctrl.task_mut(&self.feet[foot].swing_task) {
                entry.weight = w;
            }
        }
        let Some(swing) = self.swing.as_mut() else {
            return Ok(());
        };
        let (p, v, a) = swing.advance(t, dt, approach);
        let theta = dynamics::spatial::log3(&swing.rotation);
        let r = &mut self.frame_reference;
        for k in 0..3 {
            r.position[k] = p[k];
            r.position[k + 3] = theta[k];
        }
        for k in 0..6 {
            r.velocity[k] = v[k];
            r.acceleration[k] = a[k];
        }
        ctrl.set_reference(&self.feet[foot].swing_task, &self.frame_reference)
    }

    /// The foot is on the ground: its contact is made where it is, with the loading ramp, and
    /// the CoM reference moves to the middle of the new support.
    fn touch_down(
        &mut self,
        ctrl: &mut Controller,
        foot: usize,
        com_height: f64,
    ) -> Result<(), ControlError> {
        let t = ctrl.time();
        ctrl.remove_task(&self.feet[foot].swing_task)?;
        if !self.posture_unmasked.is_empty() {
            ctrl.set_task_mask(POSTURE_TASK, &self.posture_unmasked)?;
        }
        // The contact holds the sole where it landed, flat: a sole that touches down on an edge
        // is brought onto its face by the contact's own stiffness. It is the contact broken at
        // lift-off, made again (no allocation); a controller that no longer keeps it gets the
        // stepper's copy.
        let contact = &self.feet[foot].contact;
        let m = dynamics::kinematics::frame_placement_of(ctrl.model(), ctrl.data(), contact.frame);
        let reference = Some((
            m.translation,
            flat_rotation(&m.rotation, &contact.local_axes[0]),
        ));
        let ramp = self.limits.load_time;
        if ctrl
            .restore_contact(&contact.name, reference, ramp)
            .is_err()
        {
            let mut contact = contact.clone();
            contact.reference = reference;
            ctrl.add_contact(contact, ramp)?;
        }
        self.polygon.clear();
        let (c_swing, _) = self.sole(ctrl, foot);
        let (c_stance, _) = self.sole(ctrl, 1 - foot);
        if let Some(r) = self.steps.last_mut() {
            r.touchdown_s = Some(t);
            r.landed_xy = Some([c_swing.x, c_swing.y]);
        }
        // The capture point to the middle of the new support, the CoM no higher than it is
        // now: a long step leaves the legs no room for the standing height.
        self.capture = Some(CaptureTarget {
            landed: c_swing.xy(),
            middle: 0.5 * (c_swing.xy() + c_stance.xy()),
            height: com_height.min(ctrl.data().com.z),
            until: t + self.settings.capture_timeout,
            shift: None,
        });
        self.phase = Phase::Loading {
            foot,
            until: t + self.limits.load_time,
        };
        Ok(())
    }
}
