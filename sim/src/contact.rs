//! Ground plane and the compliant contact law.
//!
//! Normal (Hunt & Crossley 1975): with penetration `δ ≥ 0` and its rate `δ̇`,
//! `f_n = max(0, k δ^{3/2} (1 + c δ̇))`. The force is zero and C¹-smooth at touchdown (`δ = 0`),
//! its damping vanishes with δ (no sticky impulse at first contact), and it never pulls.
//!
//! Tangential: a stiction spring–damper anchored where the point touched down,
//! `f_t = −k_t (p_t − anchor) − d_t ṗ_t`. When `‖f_t‖ > μ f_n` the force is capped on the Coulomb
//! cone, `f_t ← μ f_n f_t/‖f_t‖`, and the anchor is dragged so that the spring alone would produce the
//! capped force (the point slides). This holds a resting foot still (micro-slip `‖f_t‖/k_t`) and
//! reproduces Coulomb sliding without a velocity threshold.

use nalgebra::Vector3;

/// A flat ground, optionally tilted: the plane through `(0, 0, height)` with unit `normal`.
#[derive(Clone, Copy, Debug)]
pub struct Ground {
    /// Height of the plane at the world origin (m).
    pub height: f64,
    /// Unit normal (default +z). A slope of angle θ about the y axis has `[sin θ, 0, cos θ]`.
    pub normal: Vector3<f64>,
    /// Coulomb friction coefficient μ.
    pub friction: f64,
}

impl Default for Ground {
    fn default() -> Self {
        Ground {
            height: 0.0,
            normal: Vector3::z(),
            friction: 0.8,
        }
    }
}

impl Ground {
    /// A plane tilted by `angle` (rad) about the world y axis.
    pub fn slope(angle: f64, friction: f64) -> Ground {
        Ground {
            height: 0.0,
            normal: Vector3::new(angle.sin(), 0.0, angle.cos()),
            friction,
        }
    }

    /// Signed distance of a point above the plane.
    pub fn distance(&self, p: &Vector3<f64>) -> f64 {
        self.normal.dot(p) - self.height * self.normal.z
    }
}

/// Parameters of the contact law (per contact point).
#[derive(Clone, Copy, Debug)]
pub struct ContactParams {
    /// Normal stiffness `k` (N/m^{3/2}).
    pub stiffness: f64,
    /// Hunt–Crossley damping `c` (s/m).
    pub damping: f64,
    /// Tangential stiffness `k_t` (N/m).
    pub tangential_stiffness: f64,
    /// Tangential damping `d_t` (N·s/m).
    pub tangential_damping: f64,
}

impl Default for ContactParams {
    /// `k = 2·10⁷ N/m^{3/2}`: a 110 N corner load (a 90 kg robot on eight sole corners) rests at
    /// 0.36 mm penetration. `c = 20 s/m` damps a settling foot in a few oscillations. `k_t = 3·10⁵ N/m`
    /// keeps micro-slip under 0.4 mm at a 110 N tangential load; `d_t = 600 N·s/m`.
    fn default() -> Self {
        ContactParams {
            stiffness: 2.0e7,
            damping: 20.0,
            tangential_stiffness: 3.0e5,
            tangential_damping: 600.0,
        }
    }
}

/// State of one contact point.
#[derive(Clone, Copy, Debug, Default)]
pub struct ContactState {
    /// Whether the point is touching the ground.
    pub active: bool,
    /// Whether it is sliding (the Coulomb cap was hit during the last substep).
    pub sliding: bool,
    /// Stiction anchor on the ground plane (world).
    pub anchor: Vector3<f64>,
    /// Last contact force on the robot (world, N).
    pub force: Vector3<f64>,
    /// Last penetration depth (m, ≥ 0 when active).
    pub penetration: f64,
}

/// Evaluates the law at a point with world position `p` and velocity `pd`, updating `state`.
/// Returns the force on the robot (world).
///
/// `limits` caps the law for numerical stability at the integration step: the effective stiffness
/// and damping seen by the point's effective mass stay inside the integrator's stability region.
pub fn contact_force(
    ground: &Ground,
    params: &ContactParams,
    limits: &StabilityLimits,
    friction: f64,
    p: &Vector3<f64>,
    pd: &Vector3<f64>,
    state: &mut ContactState,
) -> Vector3<f64> {
    let n = ground.normal;
    let delta = -ground.distance(p);
    if delta <= 0.0 {
        *state = ContactState {
            active: false,
            sliding: false,
            anchor: *p,
            force: Vector3::zeros(),
            penetration: 0.0,
        };
        return Vector3::zeros();
    }
    // Project the point on the plane for the anchor bookkeeping.
    let p_plane = p + n * delta;
    if !state.active {
        state.anchor = p_plane;
    }
    state.active = true;
    state.penetration = delta;
    let delta_dot = -n.dot(pd);
    // Beyond δ_max the spring continues linearly with the slope it has there (C¹), the largest
    // stiffness the step can integrate.
    let k = params.stiffness;
    let spring = if delta <= limits.max_penetration {
        k * delta.powf(1.5)
    } else {
        let dm = limits.max_penetration;
        k * dm.powf(1.5) + 1.5 * k * dm.sqrt() * (delta - dm)
    };
    let damping = (spring * params.damping).min(limits.max_damping);
    let fn_mag = (spring + damping * delta_dot).max(0.0);
    let vt = pd - n * n.dot(pd);
    let et = p_plane - state.anchor;
    let et = et - n * n.dot(&et);
    let kt = params.tangential_stiffness.min(limits.max_stiffness);
    let dt = params.tangential_damping.min(limits.max_damping);
    let mut ft = -et * kt - vt * dt;
    let limit = friction * fn_mag;
    let norm = ft.norm();
    state.sliding = norm > limit;
    if state.sliding {
        ft = if norm > 0.0 {
            ft * (limit / norm)
        } else {
            Vector3::zeros()
        };
        // Drag the anchor towards the point: the spring's stretch shrinks to what the cap leaves
        // it, never grows (re-pointing it along the capped force, damping included, would store
        // energy the sliding point never gave).
        let stretch = et.norm();
        if stretch * kt > limit {
            state.anchor = p_plane - et * (limit / (kt * stretch));
        }
    }
    let f = n * fn_mag + ft;
    state.force = f;
    f
}

/// The elastic energy the contact law stores at a point (J): the normal spring's
/// `∫₀^δ k s^{3/2} ds = (2/5) k δ^{5/2}` (continued by its linear extension past `δ_max`,
/// `k δ_m^{3/2} (δ − δ_m) + (3/4) k √δ_m (δ − δ_m)²`) and the tangential spring's `½ k_t ‖e_t‖²`,
/// `e_t` the stretch from the stiction anchor, both under the same caps as [`contact_force`]. The
/// dampers and the Coulomb cap only take energy out, so that with this potential added the total
/// energy of a passive robot never rises (`tests/physics.rs` holds the plant to it).
pub fn contact_potential(
    ground: &Ground,
    params: &ContactParams,
    limits: &StabilityLimits,
    p: &Vector3<f64>,
    state: &ContactState,
) -> f64 {
    let n = ground.normal;
    let delta = -ground.distance(p);
    if delta <= 0.0 || !state.active {
        return 0.0;
    }
    let k = params.stiffness;
    let dm = limits.max_penetration;
    let normal = if delta <= dm {
        0.4 * k * delta.powf(2.5)
    } else {
        let e = delta - dm;
        0.4 * k * dm.powf(2.5) + k * dm.powf(1.5) * e + 0.75 * k * dm.sqrt() * e * e
    };
    let p_plane = p + n * delta;
    let et = p_plane - state.anchor;
    let et = et - n * n.dot(&et);
    let kt = params.tangential_stiffness.min(limits.max_stiffness);
    normal + 0.5 * kt * et.norm_squared()
}

/// Stability caps of the contact law for a body of effective mass `m` (all its contact points
/// together; see `Simulator`'s stability update) integrated with step `h`: stiffness
/// `≤ m (1.5/h)²` (|ω h| ≤ 1.5) and damping `≤ 2 m/h` (|λ h| ≤ 2). Every mode
/// `z = h s`, `s² + (d/m) s + k/m = 0`, within both caps lies inside the stability region of RK4
/// (|R(z)| ≤ 1 on the whole rectangle, checked in the tests; the region reaches 2.79 on the real
/// axis and 2.83 on the imaginary one).
#[derive(Clone, Copy, Debug)]
pub struct StabilityLimits {
    /// Largest tangential stiffness and normal stiffness slope (N/m).
    pub max_stiffness: f64,
    /// Largest damping coefficient (N·s/m).
    pub max_damping: f64,
    /// Penetration at which the normal law's slope `1.5 k √δ` reaches `max_stiffness`.
    pub max_penetration: f64,
}

impl StabilityLimits {
    /// No caps.
    pub fn none() -> Self {
        StabilityLimits {
            max_stiffness: f64::INFINITY,
            max_damping: f64::INFINITY,
            max_penetration: f64::INFINITY,
        }
    }

    /// Caps for effective mass `m` (kg) and step `h` (s) under the law's normal stiffness `k`.
    pub fn for_mass(m: f64, h: f64, k: f64) -> Self {
        let max_stiffness = m * (1.5 / h).powi(2);
        StabilityLimits {
            max_stiffness,
            max_damping: 2.0 * m / h,
            max_penetration: (max_stiffness / (1.5 * k)).powi(2),
        }
    }
}
