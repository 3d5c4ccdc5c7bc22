//! Contacts: a rigid surface (6-D motion constraint on the frame, forces at its corner points) or a
//! point (3-D constraint, one force), each point force in an exact friction cone whose apex sits
//! at the minimum normal force, `‖f_t‖ ≤ μ (f_n − f_min)` with `f_min ≤ f_n ≤ f_max`, and force
//! ramping at make and break. A point's first `f_min` newtons buy no friction: the controller keeps
//! a lightly loaded corner pressed without also asking it for friction at the edge of its cone,
//! which a light foot that unloads in the plant cannot give (G1's unloaded foot slid 4 cm under a
//! sideways push of 0.45 of the bound with the cone at zero, 1.4 cm with it at `f_min`).

use crate::support::{lift_height, update_lifted, Support};
use dynamics::{frame_drift, frame_jacobian, Data, Model, ReferenceFrame};
use nalgebra::{Matrix3, Matrix6xX, Vector3};

/// Where a contact's forces act.
#[derive(Clone, Debug)]
pub enum ContactShape {
    /// Points in the contact frame (a sole's corners); the whole frame is held (6 rows).
    Surface(Vec<Vector3<f64>>),
    /// The frame origin; its position is held (3 rows).
    Point,
}

/// Linear ramp of the contact's force bounds: `f_max(t) = ramp · f_max` with `ramp ∈ [0, 1]`
/// changing at `rate` per second (negative while breaking).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ramp {
    /// Current scale of the normal-force bounds.
    pub scale: f64,
    /// Rate of change (1/s).
    pub rate: f64,
}

/// The default Baumgarte stiffness of the contact motion rows (1/s², [`Contact::kp`]); with the
/// damping `k_d = 10` 1/s the contact error decays with ω = 10 rad/s, ζ = 0.5. Measured on Talos
/// (8-direction sweep, ratio to the finite-push bound): sideways 0.45 without it, 0.52 at 30,
/// 0.80 at 100 and 300.
pub const CONTACT_KP: f64 = 100.0;

/// The default weight of a rolling contact's flattening cost ([`Contact::roll_weight`]): the
/// torso task's (its rows are angular accelerations too), so that a foot rolled onto an edge is
/// brought flat as firmly as the torso is held upright, and yields to the CoM.
pub const ROLL_WEIGHT: f64 = 0.5;

/// A contact between a robot frame and the environment.
#[derive(Clone, Debug)]
pub struct Contact {
    /// Name.
    pub name: String,
    /// Frame index.
    pub frame: usize,
    /// Shape.
    pub shape: ContactShape,
    /// Friction coefficient μ.
    pub mu: f64,
    /// Minimum normal force per point (N).
    pub fmin: f64,
    /// Maximum normal force per point (N).
    pub fmax: f64,
    /// Baumgarte damping of the contact motion rows (1/s):
    /// `J q̈ = −J̇ v − k_d J v + k_p e` (see [`Contact::kp`]).
    pub kd: f64,
    /// Baumgarte stiffness of the contact motion rows (1/s², default [`CONTACT_KP`]): `e` is the
    /// frame's error from the placement it had when the contact was made ([`Contact::reference`]),
    /// position `p* − p` and orientation `−log₃(R R*ᵀ)` (world axes), as TSID's contacts hold their
    /// reference with `Kp`. Velocity damping alone lets a foot that has crept keep its new place:
    /// the unloaded foot of a humanoid pushed sideways twists on its last newtons.
    pub kp: f64,
    /// The placement the contact holds (world position and rotation): the frame's placement at the
    /// first [`Contact::update`] after the contact was made.
    pub reference: Option<(Vector3<f64>, Matrix3<f64>)>,
    /// Force ramp.
    pub ramp: Ramp,
    /// While breaking: per point, the normal force the ramp scales its upper bound down from (the
    /// force at the start of the ramp); empty: `fmax`.
    pub ramp_from: Vec<f64>,
    /// A surface's contact normal and tangents in its frame, `[n, t₁, t₂]` (orthonormal;
    /// default the frame's z, x, y axes; see [`Contact::with_normal`]).
    pub local_axes: [Vector3<f64>; 3],
    /// A surface point that rises more than this above its place at contact has lifted (m;
    /// default [`lift_height`] of the points about the normal, a tilt of
    /// [`crate::support::LIFT_TILT`] across the sole's least width, set again by
    /// [`Contact::with_normal`]; `f64::INFINITY` turns the rolling support off): its
    /// force bounds become zero and the motion rows hold what the
    /// bearing points can ([`crate::support`]).
    pub lift_height: f64,
    /// Weight of the cost that brings a rolling foot flat again (default [`ROLL_WEIGHT`]): the
    /// free rotations' rows of the flat contact, `a_kᵀ J_ang q̈ = a_kᵀ(k_p e − J̇v − k_d ω)` for each
    /// free axis `a_k`, as a least-squares cost instead of a constraint.
    pub roll_weight: f64,
    lifted: u64,
    free_axes: [Option<Vector3<f64>>; 2],
    free_targets: [f64; 2],
    support: Support,
    jac: Matrix6xX<f64>,
    motion: Matrix6xX<f64>,
}

impl Contact {
    /// A contact on `frame` of `model`.
    pub fn new(
        model: &Model,
        name: &str,
        frame: usize,
        shape: ContactShape,
        mu: f64,
        fmin: f64,
        fmax: f64,
    ) -> Self {
        let lift_height = match &shape {
            ContactShape::Surface(points) => lift_height(points, &Vector3::z()),
            ContactShape::Point => f64::INFINITY,
        };
        Contact {
            name: name.to_string(),
            frame,
            shape,
            mu,
            fmin,
            fmax,
            kd: 10.0,
            kp: CONTACT_KP,
            reference: None,
            ramp: Ramp {
                scale: 1.0,
                rate: 0.0,
            },
            ramp_from: Vec::new(),
            local_axes: [Vector3::z(), Vector3::x(), Vector3::y()],
            lift_height,
            roll_weight: ROLL_WEIGHT,
            lifted: 0,
            free_axes: [None, None],
            free_targets: [0.0; 2],
            support: Support::Flat,
            jac: Matrix6xX::zeros(model.nv),
            motion: Matrix6xX::zeros(model.nv),
        }
    }

    /// The same contact with a surface normal `n` given in its frame (normalised): the tangents
    /// are the frame's x axis made orthogonal to n (its y axis when x is nearly along n) and
    /// `n × t₁`. A vendor foot frame need not have z along the sole's normal.
    /// A surface's [`Contact::lift_height`] is taken again across the new normal.
    pub fn with_normal(mut self, n: Vector3<f64>) -> Self {
        let n = n.try_normalize(1e-12).unwrap_or(Vector3::z());
        let seed = if n.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let t1 = (seed - n * n.dot(&seed)).normalize();
        self.local_axes = [n, t1, n.cross(&t1)];
        if let ContactShape::Surface(points) = &self.shape {
            self.lift_height = lift_height(points, &n);
        }
        self
    }

    /// Number of force points.
    pub fn n_points(&self) -> usize {
        match &self.shape {
            ContactShape::Surface(p) => p.len(),
            ContactShape::Point => 1,
        }
    }

    /// Number of motion rows (6 surface, 3 point).
    pub fn n_motion_rows(&self) -> usize {
        match self.shape {
            ContactShape::Surface(_) => 6,
            ContactShape::Point => 3,
        }
    }

    /// The point offsets in the contact frame.
    pub fn local_points(&self) -> &[Vector3<f64>] {
        match &self.shape {
            ContactShape::Surface(p) => p,
            ContactShape::Point => std::slice::from_ref(&ORIGIN),
        }
    }

    /// Writes this tick's frame Jacobian (LOCAL_WORLD_ALIGNED) and motion rows into the contact's
    /// buffers and returns the rows' right-hand side (6 entries; the first 3 for a point), taking
    /// the [`Contact::reference`] placement at the first call.
    ///
    /// Flat ([`Support::Flat`]), the rows are the frame's, `J q̈ = −J̇ v − k_d J v + k_p e`. A
    /// surface whose bearing points are an edge or a corner ([`crate::support`]) holds that
    /// pivot instead, at world arm `r = R p_pivot`: linear rows `J_lin − [r]× J_ang` with the
    /// pivot's drift `a_lin + α × r + ω × (ω × r)`, velocity `v + ω × r` and error from its
    /// place at contact, and the angular rows in a basis whose free axes' rows are zero.
    pub fn update(&mut self, model: &Model, data: &Data) -> [f64; 6] {
        frame_jacobian(
            model,
            data,
            self.frame,
            ReferenceFrame::LocalWorldAligned,
            &mut self.jac,
        );
        let drift = frame_drift(model, data, self.frame, ReferenceFrame::LocalWorldAligned);
        let vel =
            dynamics::frame_velocity(model, data, self.frame, ReferenceFrame::LocalWorldAligned);
        let m = dynamics::kinematics::frame_placement_of(model, data, self.frame);
        let (p0, r0) = match self.reference {
            Some(r) => r,
            None => {
                self.lifted = 0;
                *self.reference.insert((m.translation, m.rotation))
            }
        };
        let err = crate::frame::placement_error(&m, &p0, &r0);
        let (drift_v, vel_v) = (drift.to_vector(), vel.to_vector());
        let mut rhs = [0.0; 6];
        for k in 0..6 {
            rhs[k] = self.kp * err[k] - drift_v[k] - self.kd * vel_v[k];
        }
        self.update_support(&m, &p0, &r0, &vel);
        let (pivot, free) = match self.support {
            Support::Flat => {
                self.free_axes = [None, None];
                return rhs;
            }
            Support::Edge { pivot, axis } => (pivot, [Some(m.rotation * axis), None]),
            Support::Corner { pivot } => {
                let [_, t1, t2] = self.local_axes;
                (pivot, [Some(m.rotation * t1), Some(m.rotation * t2)])
            }
        };
        // The pivot's linear rows: its Jacobian, drift, velocity and error from its place at
        // contact.
        let arm = m.rotation * pivot;
        let w = vel.angular;
        dynamics::jacobian::point_jacobian_from_frame(
            &self.jac,
            &arm,
            &mut self.motion.fixed_rows_mut::<3>(0),
        );
        let e_lin = p0 + r0 * pivot - (m.translation + arm);
        let lin = self.kp * e_lin
            - (drift.linear + drift.angular.cross(&arm) + w.cross(&w.cross(&arm)))
            - self.kd * (vel.linear + w.cross(&arm));
        // The angular rows in the basis [free axes…, held axes…]; the free ones are zero, their
        // demand kept for the flattening cost.
        let ang = Vector3::new(rhs[3], rhs[4], rhs[5]);
        self.free_axes = free;
        for (t, a) in self.free_targets.iter_mut().zip(free) {
            *t = a.map_or(0.0, |a| a.dot(&ang));
        }
        let (basis, n_free) = rotation_basis(free);
        for col in 0..self.jac.ncols() {
            let ja = Vector3::new(self.jac[(3, col)], self.jac[(4, col)], self.jac[(5, col)]);
            for (k, b) in basis.iter().enumerate() {
                self.motion[(3 + k, col)] = if k < n_free { 0.0 } else { b.dot(&ja) };
            }
        }
        for (k, b) in basis.iter().enumerate() {
            rhs[k] = lin[k];
            rhs[3 + k] = if k < n_free { 0.0 } else { b.dot(&ang) };
        }
        rhs
    }

    /// Which of a surface's points have lifted, from the frame's placement `m` and twist `vel`
    /// (LOCAL_WORLD_ALIGNED) against its placement at contact `(p0, r0)`, and the support they
    /// leave ([`crate::support`]); a point contact is always flat.
    fn update_support(
        &mut self,
        m: &dynamics::spatial::Se3,
        p0: &Vector3<f64>,
        r0: &Matrix3<f64>,
        vel: &dynamics::spatial::Motion,
    ) {
        let ContactShape::Surface(points) = &self.shape else {
            self.support = Support::Flat;
            return;
        };
        let n0 = r0 * self.local_axes[0];
        let heights = points.iter().map(|p| {
            let arm = m.rotation * p;
            let rise = n0.dot(&(m.translation + arm - p0 - r0 * p));
            (rise, n0.dot(&(vel.linear + vel.angular.cross(&arm))))
        });
        self.lifted = update_lifted(self.lifted, heights, self.lift_height);
        self.support = Support::of(points, self.lifted);
    }

    /// The frame Jacobian of the last [`Contact::update`] (6 × nv, LOCAL_WORLD_ALIGNED).
    pub fn frame_jacobian(&self) -> &Matrix6xX<f64> {
        &self.jac
    }

    /// The motion rows of the last [`Contact::update`] (6 × nv; the first 3 for a point): the
    /// frame Jacobian while flat, else the pivot's (see [`Contact::update`]).
    pub fn motion_jacobian(&self) -> &Matrix6xX<f64> {
        match self.support {
            Support::Flat => &self.jac,
            _ => &self.motion,
        }
    }

    /// Adds the flattening cost of a rolling contact to a level's cost `½ xᵀH x + gᵀx` (q̈ block):
    /// for each free axis `a` of the last [`Contact::update`], `½ w (aᵀJ_ang q̈ − b_a)²` with `b_a`
    /// the flat contact's demand on that axis ([`Contact::roll_weight`]). Nothing while flat.
    /// Like [`crate::Task::add_to_cost`], it writes H's lower triangle only.
    pub fn add_roll_cost(&self, h: &mut nalgebra::DMatrix<f64>, g: &mut nalgebra::DVector<f64>) {
        let w = self.roll_weight;
        for (a, b) in self.free_axes.iter().zip(self.free_targets) {
            let Some(a) = a else { continue };
            let row =
                |c: usize| a.x * self.jac[(3, c)] + a.y * self.jac[(4, c)] + a.z * self.jac[(5, c)];
            // The lower triangle, as `Task::add_to_cost` (the caller mirrors it).
            for j in 0..self.jac.ncols() {
                let aj = w * row(j);
                if aj == 0.0 {
                    continue;
                }
                g[j] -= aj * b;
                for i in j..self.jac.ncols() {
                    h[(i, j)] += aj * row(i);
                }
            }
        }
    }

    /// What the bearing points held at the last [`Contact::update`].
    pub fn support(&self) -> Support {
        self.support
    }

    /// Whether point k had lifted at the last [`Contact::update`] (its force bounds are zero).
    pub fn is_lifted(&self, k: usize) -> bool {
        k < crate::support::MAX_TRACKED_POINTS && self.lifted & (1 << k) != 0
    }

    /// Upper bound of point k's normal force now: `scale · f_from,k` (`f_from` the force at the start
    /// of a break ramp, else `fmax`).
    pub fn max_normal_force(&self, k: usize) -> f64 {
        self.ramp_from.get(k).copied().unwrap_or(self.fmax) * self.ramp.scale
    }

    /// The contact normal and two tangents (world): a surface's [`Contact::local_axes`] (by default
    /// its frame's z, x and y axes); for a point contact the ground normal (world z, flat ground),
    /// since a point foot's frame can point anywhere.
    pub fn normal_and_tangents(
        &self,
        model: &Model,
        data: &Data,
    ) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        match self.shape {
            ContactShape::Surface(_) => {
                let r = dynamics::kinematics::frame_placement_of(model, data, self.frame).rotation;
                let [n, t1, t2] = &self.local_axes;
                (r * n, r * t1, r * t2)
            }
            ContactShape::Point => (Vector3::z(), Vector3::x(), Vector3::y()),
        }
    }

    /// Makes a broken contact again (the state a new contact starts from, without allocating):
    /// holding `reference` (`None`: the frame's placement at the next [`Contact::update`]), its
    /// force bounds ramping up from zero over `ramp_time` (at once when `ramp_time ≤ 0`), every
    /// point bearing and the sole flat.
    pub fn remake(&mut self, reference: Option<(Vector3<f64>, Matrix3<f64>)>, ramp_time: f64) {
        self.reference = reference;
        self.ramp = if ramp_time > 0.0 {
            Ramp {
                scale: 0.0,
                rate: 1.0 / ramp_time,
            }
        } else {
            Ramp {
                scale: 1.0,
                rate: 0.0,
            }
        };
        self.ramp_from.clear();
        self.lifted = 0;
        self.free_axes = [None, None];
        self.free_targets = [0.0; 2];
        self.support = Support::Flat;
    }

    /// Advances the ramp by dt; returns true when a breaking contact has reached zero.
    pub fn advance_ramp(&mut self, dt: f64) -> bool {
        self.ramp.scale = (self.ramp.scale + self.ramp.rate * dt).clamp(0.0, 1.0);
        if self.ramp.scale >= 1.0 && self.ramp.rate > 0.0 {
            self.ramp.rate = 0.0;
        }
        self.ramp.rate < 0.0 && self.ramp.scale <= 0.0
    }
}

static ORIGIN: Vector3<f64> = Vector3::new(0.0, 0.0, 0.0);

/// An orthonormal basis of world axes whose first entries are the free axes given (one or two,
/// orthonormal), and how many are free.
fn rotation_basis(free: [Option<Vector3<f64>>; 2]) -> ([Vector3<f64>; 3], usize) {
    match free {
        [Some(a), Some(b)] => ([a, b, a.cross(&b)], 2),
        [Some(a), None] | [None, Some(a)] => {
            let seed = if a.x.abs() < 0.9 {
                Vector3::x()
            } else {
                Vector3::y()
            };
            let b = (seed - a * a.dot(&seed)).normalize();
            ([a, b, a.cross(&b)], 1)
        }
        [None, None] => ([Vector3::x(), Vector3::y(), Vector3::z()], 0),
    }
}
