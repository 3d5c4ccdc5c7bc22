//! Contacts: a rigid surface (6-D motion constraint on the frame, forces at its corner points) or a
//! point (3-D constraint, one force), each point force in an exact friction cone whose apex sits
//! at the minimum normal force, `‖f_t‖ ≤ μ (f_n − f_min)` with `f_min ≤ f_n ≤ f_max`, and force
//! ramping at make and break. A point's first `f_min` newtons buy no friction: the controller keeps
//! a lightly loaded corner pressed without also asking it for friction at the edge of its cone,
//! which a light foot that unloads in the plant cannot give (G1's unloaded foot slid 4 cm under a
//! sideways push of 0.45 of the bound with the cone at zero, 1.4 cm with it at `f_min`).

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
    jac: Matrix6xX<f64>,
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
            jac: Matrix6xX::zeros(model.nv),
        }
    }

    /// The same contact with a surface normal `n` given in its frame (normalised): the tangents
    /// are the frame's x axis made orthogonal to n (its y axis when x is nearly along n) and
    /// `n × t₁`. A vendor foot frame need not have z along the sole's normal.
    pub fn with_normal(mut self, n: Vector3<f64>) -> Self {
        let n = n.try_normalize(1e-12).unwrap_or(Vector3::z());
        let seed = if n.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let t1 = (seed - n * n.dot(&seed)).normalize();
        self.local_axes = [n, t1, n.cross(&t1)];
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

    /// Writes this tick's frame Jacobian (LOCAL_WORLD_ALIGNED) into the contact's buffer and returns
    /// the motion rows' right-hand side `−J̇ v − k_d J v + k_p e` (6 entries; the first 3 for a
    /// point), taking the [`Contact::reference`] placement at the first call.
    pub fn update(&mut self, model: &Model, data: &Data) -> [f64; 6] {
        frame_jacobian(
            model,
            data,
            self.frame,
            ReferenceFrame::LocalWorldAligned,
            &mut self.jac,
        );
        let drift =
            frame_drift(model, data, self.frame, ReferenceFrame::LocalWorldAligned).to_vector();
        let vel =
            dynamics::frame_velocity(model, data, self.frame, ReferenceFrame::LocalWorldAligned)
                .to_vector();
        let m = dynamics::kinematics::frame_placement_of(model, data, self.frame);
        let (p0, r0) = *self.reference.get_or_insert((m.translation, m.rotation));
        let err = crate::frame::placement_error(&m, &p0, &r0);
        let mut rhs = [0.0; 6];
        for k in 0..6 {
            rhs[k] = self.kp * err[k] - drift[k] - self.kd * vel[k];
        }
        rhs
    }

    /// The frame Jacobian of the last [`Contact::update`] (6 × nv, LOCAL_WORLD_ALIGNED).
    pub fn frame_jacobian(&self) -> &Matrix6xX<f64> {
        &self.jac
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
