//! Where to step: the capture point predicted at touchdown by the linear inverted pendulum, the
//! landing point that leaves the new support room to stop it, clipped to the step limits.
//!
//! With the CoP held at `p` and a constant external force `F` (the disturbance observer's
//! estimate), `ξ̇ = ω (ξ − p) + F / (m ω)`, so with `p' = p − F / (m ω²)`
//! `ξ(t + Δ) = p' + (ξ − p') e^{ωΔ}` (DESIGN.md, Stepping).

use nalgebra::{Vector2, Vector3};
use robots::StepLimits;

/// The capture point `Δ` seconds ahead with the CoP at `p` and the CoP shift `F/(mω²)` of a
/// constant external force (`force_shift`): `p' + (ξ − p') e^{ωΔ}`, `p' = p − force_shift`.
pub fn predicted_capture_point(
    xi: &Vector2<f64>,
    cop: &Vector2<f64>,
    force_shift: &Vector2<f64>,
    omega: f64,
    horizon: f64,
) -> Vector2<f64> {
    let p = cop - force_shift;
    p + (xi - p) * (omega * horizon.max(0.0)).exp()
}

/// The point of the convex polygon (counter-clockwise) nearest to `x`: `x` itself inside.
pub fn nearest_point(polygon: &[Vector2<f64>], x: &Vector2<f64>) -> Vector2<f64> {
    match polygon.len() {
        0 => *x,
        1 => polygon[0],
        _ if polygon.len() >= 3 && super::super::bounds::inside(polygon, x) => *x,
        n => {
            let mut best = polygon[0];
            let mut best_d = f64::INFINITY;
            for k in 0..n {
                let (a, b) = (polygon[k], polygon[(k + 1) % n]);
                let e = b - a;
                let s = ((x - a).dot(&e) / e.norm_squared().max(1e-18)).clamp(0.0, 1.0);
                let p = a + e * s;
                let d = (x - p).norm_squared();
                if d < best_d {
                    best_d = d;
                    best = p;
                }
            }
            best
        }
    }
}

/// The stance foot's frame on the ground: its centre and heading (the sole frame's x axis
/// projected on the ground), in which step limits are stated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StanceFrame {
    /// The stance sole's centre (m).
    pub centre: Vector2<f64>,
    /// Unit forward axis.
    pub forward: Vector2<f64>,
}

impl StanceFrame {
    /// From the stance sole's centre and its frame's x axis (world).
    pub fn new(centre: Vector3<f64>, x_axis: Vector3<f64>) -> Self {
        let forward = Vector2::new(x_axis.x, x_axis.y)
            .try_normalize(1e-9)
            .unwrap_or(Vector2::x());
        StanceFrame {
            centre: centre.xy(),
            forward,
        }
    }

    /// The unit lateral (left) axis.
    pub fn left(&self) -> Vector2<f64> {
        Vector2::new(-self.forward.y, self.forward.x)
    }

    /// World point → (forward, left) coordinates from the centre.
    pub fn local(&self, p: &Vector2<f64>) -> Vector2<f64> {
        let d = p - self.centre;
        Vector2::new(d.dot(&self.forward), d.dot(&self.left()))
    }

    /// (forward, left) coordinates → world point.
    pub fn world(&self, l: &Vector2<f64>) -> Vector2<f64> {
        self.centre + self.forward * l.x + self.left() * l.y
    }

    /// The forward axis's heading (rad, from the world's +x about +z).
    pub fn heading(&self) -> f64 {
        self.forward.y.atan2(self.forward.x)
    }
}

/// A planned landing point of the swing sole's centre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Landing {
    /// Where the capture point asks for (the capture point at touchdown plus the stopping
    /// offset), before the limits.
    pub wanted: Vector2<f64>,
    /// Within the step limits: the landing point.
    pub point: Vector2<f64>,
    /// Whether the limits moved it.
    pub clipped: bool,
    /// The capture point's margin at touchdown inside the support the landing makes (m;
    /// negative: this step alone does not capture).
    pub margin: f64,
    /// The stance foot's frame the landing was planned in (the reach ellipse's).
    pub stance: StanceFrame,
}

/// Buffers for convex hulls computed every tick (no allocation once they have grown to the
/// soles' corner count).
#[derive(Clone, Debug, Default)]
pub struct HullScratch {
    points: Vec<Vector2<f64>>,
    work: Vec<Vector2<f64>>,
    /// The last hull computed.
    pub hull: Vec<Vector2<f64>>,
}

impl HullScratch {
    /// Buffers for hulls of up to `n` points.
    pub fn with_capacity(n: usize) -> Self {
        HullScratch {
            points: Vec::with_capacity(n),
            work: Vec::with_capacity(n),
            hull: Vec::with_capacity(2 * n),
        }
    }

    /// The convex hull of `points` into [`HullScratch::hull`].
    pub fn hull_of(&mut self, points: &[Vector2<f64>]) -> &[Vector2<f64>] {
        super::super::bounds::convex_hull_into(points, &mut self.work, &mut self.hull);
        &self.hull
    }
}

/// The soles the landing is judged with: the stance sole's corners (world xy) and the swing
/// sole's corners about its centre, with the buffers their hulls are computed in.
#[derive(Debug)]
pub struct Soles<'a> {
    /// The stance sole's corners (world xy).
    pub stance: &'a [Vector2<f64>],
    /// The swing sole's corners relative to its centre (world axes).
    pub swing: &'a [Vector2<f64>],
    /// Hull buffers.
    pub scratch: &'a mut HullScratch,
}

impl Soles<'_> {
    /// The margin of `xi` inside the hull of the stance sole and the swing sole centred at `c`.
    pub fn capture_margin(&mut self, c: &Vector2<f64>, xi: &Vector2<f64>) -> f64 {
        let s = &mut *self.scratch;
        s.points.clear();
        s.points.extend_from_slice(self.stance);
        s.points.extend(self.swing.iter().map(|p| p + c));
        super::super::bounds::convex_hull_into(&s.points, &mut s.work, &mut s.hull);
        if s.hull.len() < 3 {
            return f64::NEG_INFINITY;
        }
        super::super::bounds::margin(&s.hull, xi)
    }
}

/// Points sampled on the reach boundary when the wanted landing is out of reach.
pub const REACH_SAMPLES: usize = 64;

/// The reach boundary point at angle `t` about the swing foot's home (stance-frame coordinates
/// from the home): `(L cos t, side · W sin t)`, `W` the outward room for `sin t ≥ 0`, the inward
/// one below.
fn reach_point(limits: &StepLimits, side: f64, t: f64) -> Vector2<f64> {
    let (c, s) = (t.cos(), t.sin());
    let room = limits.lateral_room(s >= 0.0);
    Vector2::new(limits.max_step_length.max(0.0) * c, side * s * room)
}

/// Writes the closed reach boundary ([`REACH_SAMPLES`] + 1 points, world xy) of a swing foot on
/// `side` of `stance` into `out` (cleared first; no allocation within its capacity).
pub fn reach_boundary(
    limits: &StepLimits,
    stance: &StanceFrame,
    side: f64,
    out: &mut Vec<Vector2<f64>>,
) {
    out.clear();
    let home = Vector2::new(0.0, side * limits.geometry.standing_width);
    for k in 0..=REACH_SAMPLES {
        let t = std::f64::consts::TAU * k as f64 / REACH_SAMPLES as f64;
        out.push(stance.world(&(home + reach_point(limits, side, t))));
    }
}

/// The landing point for the swing sole's centre, on side `side` (+1 left of the stance foot,
/// −1 right), when the capture point will be at `xi_touchdown`: `ξ_td + b u` with `u` the unit
/// direction from the stance centre to `ξ_td` and `b = offset` (the new sole's CoP then has room
/// to push `ξ` back toward the stance foot, Englsberger's DCM offset), no narrower than the
/// standing width (a capture point between the feet needs no narrower stance). The reachable
/// region is the ellipse about the swing foot's home `(0, side · w₀)` in the stance frame with
/// semi-axes `max_step_length` forward and back and `max_step_width − w₀` outward,
/// `w₀ − min_step_width` inward (no crossing; the reach of [`StepLimits::reach`]). Out of
/// reach, the landing is the boundary point ([`REACH_SAMPLES`] of them) whose support holds
/// `ξ_td` with the largest margin.
pub fn landing_point(
    limits: &StepLimits,
    stance: &StanceFrame,
    side: f64,
    xi_touchdown: &Vector2<f64>,
    offset: f64,
    soles: &mut Soles,
) -> Landing {
    let u = (xi_touchdown - stance.centre)
        .try_normalize(1e-9)
        .unwrap_or(stance.left() * side);
    let wanted = xi_touchdown + u * offset;
    let w0 = limits.geometry.standing_width;
    let home = Vector2::new(0.0, side * w0);
    let mut d = stance.local(&wanted) - home;
    // A capture point that lands between the feet is inside the new polygon across them
    // whatever the width: the foot then keeps its standing width (a step never narrows the
    // stance to follow it).
    if d.y * side < 0.0 {
        d.y = 0.0;
    }
    let inside = limits.ellipse_norm([d.x, d.y * side]) <= 1.0;
    let world = |d: &Vector2<f64>| stance.world(&(home + d));
    if inside {
        let point = world(&d);
        return Landing {
            wanted,
            point,
            clipped: false,
            margin: soles.capture_margin(&point, xi_touchdown),
            stance: *stance,
        };
    }
    // The largest margin; among equal ones (within 1 mm) the nearest to the wanted point.
    let mut best = Landing {
        wanted,
        point: world(&Vector2::zeros()),
        clipped: true,
        margin: f64::NEG_INFINITY,
        stance: *stance,
    };
    let (mut best_distance, mut best_t) = (f64::INFINITY, 0.0);
    // Considers the boundary point at parameter t; returns the best parameter so far.
    let mut consider = |t: f64| {
        let point = world(&reach_point(limits, side, t));
        let margin = soles.capture_margin(&point, xi_touchdown);
        let distance = (point - wanted).norm();
        if margin > best.margin + 1e-3 || (margin > best.margin - 1e-3 && distance < best_distance)
        {
            best.point = point;
            best.margin = best.margin.max(margin);
            best_distance = distance;
            best_t = t;
        }
        best_t
    };
    let step = std::f64::consts::TAU / REACH_SAMPLES as f64;
    let mut t0 = 0.0;
    for k in 0..REACH_SAMPLES {
        t0 = consider(step * k as f64);
    }
    // The samples' neighbourhood of the best one, [`REACH_REFINE`] times finer: the landing
    // moves along the boundary in steps of a few millimetres as the capture point moves, not
    // from sample to sample (2–4 cm apart on a humanoid's reach).
    for k in 1..REACH_REFINE {
        let dt = step * k as f64 / REACH_REFINE as f64;
        consider(t0 - dt);
        consider(t0 + dt);
    }
    best
}

/// How much finer [`landing_point`] samples the reach boundary about its best coarse sample.
pub const REACH_REFINE: usize = 8;

#[cfg(test)]
mod tests {
    use super::*;
    use robots::StepGeometry;

    fn sole() -> Vec<Vector2<f64>> {
        [(0.11, 0.06), (0.11, -0.06), (-0.11, 0.06), (-0.11, -0.06)]
            .map(|(x, y)| Vector2::new(x, y))
            .to_vec()
    }

    /// The right foot standing at (0, −0.1), the left one swinging, with [`limits`]: the stance
    /// frame, the swing sole's shape, the stance sole's corners and the hulls' scratch.
    struct RightStance {
        limits: StepLimits,
        stance: StanceFrame,
        shape: Vec<Vector2<f64>>,
        corners: Vec<Vector2<f64>>,
        scratch: HullScratch,
    }

    impl RightStance {
        fn new() -> Self {
            let stance = StanceFrame::new(Vector3::new(0.0, -0.1, 0.0), Vector3::x());
            let corners = sole().iter().map(|p| p + stance.centre).collect();
            RightStance {
                limits: limits(),
                stance,
                shape: sole(),
                corners,
                scratch: HullScratch::default(),
            }
        }

        /// The limits, the stance frame and the soles [`landing_point`] takes.
        fn split(&mut self) -> (&StepLimits, &StanceFrame, Soles<'_>) {
            let soles = Soles {
                stance: &self.corners,
                swing: &self.shape,
                scratch: &mut self.scratch,
            };
            (&self.limits, &self.stance, soles)
        }
    }

    fn limits() -> StepLimits {
        robots::SteppingConfig::default().resolve(
            ["l".into(), "r".into()],
            StepGeometry {
                leg_length: 0.8,
                standing_width: 0.2,
                sole_width: 0.12,
                leg_reach: 0.25,
            },
        )
    }

    #[test]
    fn prediction_is_the_pendulum_solution() {
        let (xi, p) = (Vector2::new(0.05, 0.0), Vector2::new(0.02, 0.0));
        let w = 3.5;
        let x = predicted_capture_point(&xi, &p, &Vector2::zeros(), w, 0.2);
        assert!((x.x - (0.02 + 0.03 * (0.7f64).exp())).abs() < 1e-12);
        // A force whose CoP shift equals ξ − p holds ξ still.
        let held = predicted_capture_point(&xi, &xi, &Vector2::zeros(), w, 1.0);
        assert!((held - xi).norm() < 1e-12);
    }

    #[test]
    fn a_reachable_landing_is_kept_and_a_far_one_goes_to_the_reach_boundary() {
        let mut fixture = RightStance::new();
        let (l, stance, mut soles) = fixture.split();
        let near = landing_point(l, stance, 1.0, &Vector2::new(0.1, 0.1), 0.0, &mut soles);
        assert!(!near.clipped && (near.point - Vector2::new(0.1, 0.1)).norm() < 1e-12);
        assert!(near.margin > 0.0);
        // Far forward: the full step length ahead of home (the boundary sample on the axis).
        let far = landing_point(l, stance, 1.0, &Vector2::new(2.0, 0.1), 0.0, &mut soles);
        assert!(far.clipped && far.margin < 0.0);
        assert!((far.point - Vector2::new(l.max_step_length, 0.1)).norm() < 1e-12);
        // Every landing is reachable: on or inside the ellipse.
        let diag = landing_point(l, stance, 1.0, &Vector2::new(0.6, 0.7), 0.0, &mut soles);
        let d = diag.point - Vector2::new(0.0, 0.1);
        let room = l.max_step_width - l.geometry.standing_width;
        assert!((d.x / l.max_step_length).powi(2) + (d.y / room).powi(2) <= 1.0 + 1e-9);
    }

    #[test]
    fn out_of_reach_the_landing_captures_with_the_largest_margin() {
        // Diagonal: radial scaling toward the wanted point would leave the capture point
        // outside; the chosen boundary point holds it with a margin no sample beats.
        let mut fixture = RightStance::new();
        let (l, stance, mut soles) = fixture.split();
        let xi = Vector2::new(0.3, 0.3);
        let x = landing_point(l, stance, 1.0, &xi, 0.03, &mut soles);
        assert!(x.clipped && x.margin > 0.0, "{x:?}");
        let room = l.max_step_width - l.geometry.standing_width;
        // Radial scaling of the wanted step onto the ellipse does worse.
        let d = x.wanted - Vector2::new(0.0, 0.1);
        let radial = Vector2::new(0.0, 0.1)
            + d / ((d.x / l.max_step_length).powi(2) + (d.y / room).powi(2)).sqrt();
        assert!(
            soles.capture_margin(&radial, &xi) < x.margin,
            "{} {}",
            soles.capture_margin(&radial, &xi),
            x.margin
        );
        for k in 0..360 {
            let t = (k as f64).to_radians();
            let p = Vector2::new(
                l.max_step_length * t.cos(),
                0.1 + room.max(0.0) * t.sin().max(0.0)
                    + (l.geometry.standing_width - l.min_step_width) * t.sin().min(0.0),
            );
            assert!(soles.capture_margin(&p, &xi) <= x.margin + 2e-3);
        }
    }

    #[test]
    fn out_of_reach_the_landing_moves_in_small_steps_as_the_capture_point_moves() {
        // A capture point running back and out past the reach (the biped's 135° push, in the
        // stance frame of its right foot), 1 mm a tick: the landing follows it along the
        // boundary in steps of at most half the coarse samples' spacing (measured: 1.9 cm, where
        // the coarse search alone jumps 3.8 cm, a whole sample), so that a plan re-made every
        // tick of the swing does not jerk the foot from sample to sample.
        let mut fixture = RightStance::new();
        let (l, stance, mut soles) = fixture.split();
        let coarse = std::f64::consts::TAU / REACH_SAMPLES as f64 * l.max_step_length;
        let mut last: Option<Vector2<f64>> = None;
        let mut largest: f64 = 0.0;
        for k in 0..120 {
            let s = k as f64 * 1e-3;
            let xi = Vector2::new(-0.10 - s, 0.30 + 0.5 * s);
            let x = landing_point(l, stance, 1.0, &xi, 0.09, &mut soles);
            assert!(x.clipped, "{x:?}");
            if let Some(p) = last {
                largest = largest.max((x.point - p).norm());
            }
            last = Some(x.point);
        }
        assert!(
            largest < 0.6 * coarse,
            "{largest} against samples {coarse} apart"
        );
    }

    #[test]
    fn the_swing_foot_never_crosses_the_stance_foot() {
        let mut fixture = RightStance::new();
        let (l, stance, mut soles) = fixture.split();
        // The capture point to the right of the right (stance) foot, the left foot swinging: it
        // keeps its standing width.
        let x = landing_point(l, stance, 1.0, &Vector2::new(0.0, -0.5), 0.0, &mut soles);
        assert!(stance.local(&x.point).y >= l.min_step_width - 1e-12);
        // Backward and a little inward: the whole length goes back (to the refined search's
        // resolution), the width no narrower than the minimum.
        let back = landing_point(l, stance, 1.0, &Vector2::new(-1.0, 0.05), 0.0, &mut soles);
        let local = stance.local(&back.point);
        assert!((local.x + l.max_step_length).abs() < 1e-3, "{back:?}");
        assert!(local.y >= l.min_step_width - 1e-12, "{back:?}");
        assert!(local.y <= l.geometry.standing_width + 1e-12, "{back:?}");
    }
}
