//! The push-recovery bounds of the linear inverted pendulum, as one family (Pratt et al. 2006;
//! Koolen et al., "Capturability-based analysis and control of legged locomotion, Part 1",
//! IJRR 2012).
//!
//! LIP: `ẍ = ω² (x − p)` with `ω = √(g / z)`, CoM height z, CoP p inside the support polygon S.
//! The instantaneous capture point `ξ = x + ẋ/ω` obeys `ξ̇ = ω (ξ − p) + F/(m ω)` under a push
//! force F: the robot can come to rest without stepping iff ξ stays in S. Let d be the distance
//! from ξ₀ to the boundary of S along the push direction u.
//!
//! - **Impulsive 0-step bound.** An impulse J changes ẋ by J/m and ξ by `J/(m ω)` at once, so
//!   `J_imp = m ω d`.
//! - **Finite-push 0-step bound** (the yardstick for a push of duration T). With the CoP held at
//!   the edge during the push, `e = ξ − p` starts at `−d` and obeys `ė = ω e + F/(m ω)`:
//!   `e(T) = −d e^{ωT} + F (e^{ωT} − 1)/(m ω²)`. Capturable iff `e(T) ≤ 0`, i.e.
//!   `J_T = F T ≤ m ω d · ωT e^{ωT}/(e^{ωT} − 1)`. The factor tends to 1 as T → 0 and is 1.19 for
//!   the biped's ω = 3.59 s⁻¹ and T = 0.1 s: a finite push is easier to stop than an impulse,
//!   because the CoP works against it while it lasts.
//! - **Torque-limited finite-push bound**: the same with d replaced by the CoP's reach along the
//!   push direction that the torque limits and friction allow at the standing start
//!   ([`super::actuated_reach`]); the pendulum counts every CoP in the polygon as reachable, a
//!   robot only those its legs can carry (at most the finite-push bound).
//! - **Stepping bounds** (Koolen et al. 2012): a step lands the swing foot up to `l` further along
//!   the push direction ([`robots::StepLimits::reach`]) no sooner than `Δt_s` after the push
//!   (unloading ramp + swing). Meanwhile the capture point's distance beyond the CoP grows as
//!   `e^{ωt}`, so one step captures a capture point up to `l e^{−ωΔt_s}` beyond the 0-step
//!   reach, and N steps (each another Δt_s later) `d_N = d_0 + l Σ_{i=1..N} e^{−iωΔt_s}`;
//!   `J_N = m ω d_N` times the finite-push factor. The N-step bound reported is N → ∞,
//!   `d_∞ = d_0 + l e^{−ωΔt_s}/(1 − e^{−ωΔt_s})`. `None` for a robot without step limits
//!   ([`robots::Robot::step_limits`]).

use nalgebra::Vector2;
use robots::Robot;

/// Convex hull (counter-clockwise, Andrew's monotone chain) of points in the plane.
pub fn convex_hull(points: &[Vector2<f64>]) -> Vec<Vector2<f64>> {
    let (mut work, mut hull) = (Vec::new(), Vec::with_capacity(2 * points.len()));
    convex_hull_into(points, &mut work, &mut hull);
    hull
}

/// [`convex_hull`] into `hull`, sorting in `work` (both cleared first): no allocation once their
/// capacities hold `points.len()` and `2 points.len()` points.
pub fn convex_hull_into(
    points: &[Vector2<f64>],
    work: &mut Vec<Vector2<f64>>,
    hull: &mut Vec<Vector2<f64>>,
) {
    work.clear();
    work.extend_from_slice(points);
    work.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    work.dedup_by(|a, b| (*a - *b).norm() < 1e-12);
    hull.clear();
    if work.len() < 3 {
        hull.extend_from_slice(work);
        return;
    }
    let cross = |o: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>| (a - o).perp(&(b - o));
    let chain = |hull: &mut Vec<Vector2<f64>>, q: &Vector2<f64>, start: usize| {
        while hull.len() >= start + 2
            && cross(&hull[hull.len() - 2], &hull[hull.len() - 1], q) <= 0.0
        {
            hull.pop();
        }
        hull.push(*q);
    };
    for q in work.iter() {
        chain(hull, q, 0);
    }
    hull.pop();
    let start = hull.len();
    for q in work.iter().rev() {
        chain(hull, q, start);
    }
    hull.pop();
}

/// Distance from `origin` (inside the convex polygon) to its boundary along unit direction `u`;
/// 0 when the origin is outside.
pub fn distance_to_boundary(
    polygon: &[Vector2<f64>],
    origin: &Vector2<f64>,
    u: &Vector2<f64>,
) -> f64 {
    if polygon.len() < 3 || !inside(polygon, origin) {
        return 0.0;
    }
    let mut best = f64::INFINITY;
    for k in 0..polygon.len() {
        let a = polygon[k];
        let b = polygon[(k + 1) % polygon.len()];
        let e = b - a;
        let denom = u.perp(&e);
        if denom.abs() < 1e-15 {
            continue;
        }
        // origin + t u = a + s e
        let w = a - origin;
        let t = w.perp(&e) / denom;
        let s = w.perp(u) / denom;
        if t >= 0.0 && (-1e-12..=1.0 + 1e-12).contains(&s) {
            best = best.min(t);
        }
    }
    if best.is_finite() {
        best
    } else {
        0.0
    }
}

/// Whether a point lies inside (or on) a counter-clockwise convex polygon.
pub fn inside(polygon: &[Vector2<f64>], p: &Vector2<f64>) -> bool {
    (0..polygon.len()).all(|k| {
        let a = polygon[k];
        let b = polygon[(k + 1) % polygon.len()];
        (b - a).perp(&(p - a)) >= -1e-12
    })
}

/// Area of a counter-clockwise polygon (shoelace formula).
pub fn area(polygon: &[Vector2<f64>]) -> f64 {
    let n = polygon.len();
    (0..n)
        .map(|k| polygon[k].perp(&polygon[(k + 1) % n]))
        .sum::<f64>()
        / 2.0
}

/// Signed margin of p inside the polygon: distance to the nearest edge (negative outside).
pub fn margin(polygon: &[Vector2<f64>], p: &Vector2<f64>) -> f64 {
    (0..polygon.len())
        .map(|k| {
            let a = polygon[k];
            let b = polygon[(k + 1) % polygon.len()];
            let e = b - a;
            e.perp(&(p - a)) / e.norm()
        })
        .fold(f64::INFINITY, f64::min)
}

/// `J_max = m ω d` for a push in direction `u` (any length), CoM height `z`, gravity `g`.
pub fn impulse_bound(
    mass: f64,
    g: f64,
    z: f64,
    polygon: &[Vector2<f64>],
    xi: &Vector2<f64>,
    u: &Vector2<f64>,
) -> f64 {
    let n = u.norm();
    if n == 0.0 || z <= 0.0 {
        return 0.0;
    }
    let omega = (g / z).sqrt();
    mass * omega * distance_to_boundary(polygon, xi, &(u / n))
}

/// `ωT e^{ωT}/(e^{ωT} − 1)`: the finite-push factor of a push of duration T (1 at T = 0).
pub fn finite_push_factor(omega: f64, duration: f64) -> f64 {
    let x = omega * duration;
    if x < 1e-8 {
        1.0 + 0.5 * x
    } else {
        x * x.exp() / x.exp_m1()
    }
}

/// The bounds of one push direction (`bounds_ns` in `wbc balance --json`), N·s.
#[derive(Clone, Copy, Debug, Default, serde::Serialize, PartialEq)]
pub struct Bounds {
    /// `J_imp = m ω d`.
    pub impulsive: f64,
    /// `J_T = J_imp · ωT e^{ωT}/(e^{ωT} − 1)`, the yardstick of a push of duration T.
    pub finite_push: f64,
    /// `J_T` over the CoP reach the torque limits and friction allow,
    /// `m ω d_τ · ωT e^{ωT}/(e^{ωT} − 1)` ([`super::actuated_reach`]); 0 when that program does
    /// not solve.
    pub torque_limited: f64,
    /// The 1-step capture bound `m ω d_1` times the finite-push factor, `d_1` the capture-point
    /// distance one step can stop ([`super::capturability`]; along the feet
    /// `d_0 + l e^{−ωΔt_s}`); `None` without step limits.
    pub one_step: Option<f64>,
    /// The planar 1-step capture bound, `m ω d_1'` times the finite-push factor, `d_1'` the
    /// capture-point distance along the push that one step stops with the capture point
    /// followed in the plane ([`super::capturability::StepCapture::planar_distance`]): the
    /// yardstick where the stance foot is off the push's line (the diagonals), at most
    /// `one_step` and equal to it along the feet; `None` without step limits.
    pub one_step_planar: Option<f64>,
    /// The N-step capture bound, N → ∞, `m ω d_∞` times the finite-push factor (along the feet
    /// `d_0 + l e^{−ωΔt_s}/(1 − e^{−ωΔt_s})`); `None` without step limits.
    pub n_step: Option<f64>,
}

/// The bounds at the standing start for a push direction and duration, for the robot's own
/// model.
pub fn standing_bounds(robot: &Robot, direction: &Vector2<f64>, duration: f64) -> Bounds {
    standing_bounds_of(robot, &robot.model, direction, duration)
}

/// The bounds at the standing start for a push direction and duration, on `model` (the robot's,
/// or the plant's perturbed copy: a heavier plant needs a larger impulse for the same capture
/// point shift, and the yardstick is the plant's physics). `None` bounds where the model's
/// standing state cannot be computed are zeros.
pub fn standing_bounds_of(
    robot: &Robot,
    model: &dynamics::Model,
    direction: &Vector2<f64>,
    duration: f64,
) -> Bounds {
    let Some((hull, com)) = standing_support(robot, model) else {
        return Bounds::default();
    };
    let g = -model.gravity.z;
    let xi = Vector2::new(com.x, com.y);
    let impulsive = impulse_bound(model.total_mass(), g, com.z, &hull, &xi, direction);
    let omega = if com.z > 0.0 { (g / com.z).sqrt() } else { 0.0 };
    let factor = finite_push_factor(omega, duration);
    let n = direction.norm();
    let reach = if n > 0.0 {
        super::actuated_reach::actuated_reach(robot, model, &(direction / n)).unwrap_or(0.0)
    } else {
        0.0
    };
    // The program's reach never exceeds the polygon's but by its tolerance.
    let torque_limited = (model.total_mass() * omega * reach * factor).min(impulsive * factor);
    let limits = robot.step_limits();
    let capture = limits
        .as_ref()
        .and_then(|l| standing_step_capture(robot, model, l, &com.xy(), omega));
    let d0 = distance_to_boundary(&hull, &xi, &(direction / n.max(1e-300)));
    let stepping = |steps: Option<usize>| {
        let c = capture.as_ref()?;
        let u = if n > 0.0 { direction / n } else { *direction };
        Some(model.total_mass() * omega * c.distance(&u, d0, steps) * factor)
    };
    Bounds {
        impulsive,
        finite_push: impulsive * factor,
        torque_limited,
        one_step: stepping(Some(1)),
        one_step_planar: capture.as_ref().map(|c| {
            let u = if n > 0.0 { direction / n } else { *direction };
            model.total_mass() * omega * c.planar_distance(&u, d0) * factor
        }),
        n_step: stepping(None),
    }
}

/// The stepping feet of `limits` at the robot's standing configuration on `model`, relative to
/// the standing capture point `xi`, for [`super::capturability`].
fn standing_step_capture<'a>(
    robot: &Robot,
    model: &dynamics::Model,
    limits: &'a robots::StepLimits,
    xi: &Vector2<f64>,
    omega: f64,
) -> Option<super::capturability::StepCapture<'a>> {
    let q0 = robot.standing_configuration();
    let mut data = dynamics::Data::new(model);
    dynamics::update_placements(model, &mut data, q0.as_slice()).ok()?;
    let mut shapes: [Vec<Vector2<f64>>; 2] = Default::default();
    let mut centres = [Vector2::zeros(); 2];
    let mut forward = Vector2::x();
    for (k, name) in limits.feet.iter().enumerate() {
        let cc = robot.config.contacts.iter().find(|c| &c.name == name)?;
        let m =
            dynamics::kinematics::frame_placement_of(model, &data, model.frame_id(&cc.frame).ok()?);
        let pts: Vec<Vector2<f64>> = cc.points().iter().map(|p| m.act_point(p).xy()).collect();
        let centre = pts.iter().sum::<Vector2<f64>>() / pts.len().max(1) as f64;
        shapes[k] = pts.iter().map(|p| p - centre).collect();
        centres[k] = centre - xi;
        if k == 0 {
            let x = m.rotation.column(0);
            forward = Vector2::new(x.x, x.y).try_normalize(1e-9)?;
        }
    }
    Some(super::capturability::StepCapture {
        limits,
        shapes,
        centres,
        forward,
        omega,
    })
}

/// The support polygon and the CoM of `model` in the robot's standing configuration.
fn standing_support(
    robot: &Robot,
    model: &dynamics::Model,
) -> Option<(Vec<Vector2<f64>>, nalgebra::Vector3<f64>)> {
    let q0 = robot.standing_configuration();
    let mut data = dynamics::Data::new(model);
    let v0 = vec![0.0; model.nv];
    dynamics::compute_all_terms(model, &mut data, q0.as_slice(), &v0).ok()?;
    let mut pts = Vec::new();
    for cc in &robot.config.contacts {
        if let Ok(f) = model.frame_id(&cc.frame) {
            let m = dynamics::kinematics::frame_placement_of(model, &data, f);
            for p in cc.points() {
                let w = m.act_point(&p);
                pts.push(Vector2::new(w.x, w.y));
            }
        }
    }
    Some((convex_hull(&pts), data.com))
}

/// The impulsive capture-point bound at the standing start for a push direction.
pub fn standing_bound(robot: &Robot, direction: &Vector2<f64>) -> f64 {
    standing_bounds(robot, direction, 0.0).impulsive
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(cx: f64, cy: f64, l: f64, w: f64) -> Vec<Vector2<f64>> {
        vec![
            Vector2::new(cx + l / 2.0, cy + w / 2.0),
            Vector2::new(cx + l / 2.0, cy - w / 2.0),
            Vector2::new(cx - l / 2.0, cy + w / 2.0),
            Vector2::new(cx - l / 2.0, cy - w / 2.0),
        ]
    }

    #[test]
    fn rectangle_bound_matches_hand_computation() {
        // 0.2 × 0.1 m foot centred at the origin, CoM at 0.8 m, 40 kg, g = 9.81.
        let hull = convex_hull(&rect(0.0, 0.0, 0.2, 0.1));
        assert_eq!(hull.len(), 4);
        let omega = (9.81f64 / 0.8).sqrt();
        let xi = Vector2::zeros();
        // Forward: d = 0.1 m; sideways: d = 0.05 m; diagonal towards the corner (0.1, 0.05): d = √(0.1² + 0.05²).
        let fwd = impulse_bound(40.0, 9.81, 0.8, &hull, &xi, &Vector2::new(1.0, 0.0));
        assert!((fwd - 40.0 * omega * 0.1).abs() < 1e-12, "{fwd}");
        let side = impulse_bound(40.0, 9.81, 0.8, &hull, &xi, &Vector2::new(0.0, -3.0));
        assert!((side - 40.0 * omega * 0.05).abs() < 1e-12, "{side}");
        let diag = impulse_bound(40.0, 9.81, 0.8, &hull, &xi, &Vector2::new(0.1, 0.05));
        assert!(
            (diag - 40.0 * omega * (0.1f64.hypot(0.05))).abs() < 1e-12,
            "{diag}"
        );
        assert!((margin(&hull, &xi) - 0.05).abs() < 1e-12);
        assert!(inside(&hull, &xi));
        assert!(!inside(&hull, &Vector2::new(0.2, 0.0)));
    }

    /// The finite-push bound against the LIP itself: integrate `ξ̇ = ω(ξ − p) + F/(mω)` with the
    /// CoP at the edge during the push and find, by bisection on F, the largest push after which
    /// ξ is still inside; its impulse F T is the closed form.
    #[test]
    fn finite_push_bound_matches_the_integrated_pendulum() {
        let (m, omega, d) = (40.0, 3.59, 0.05);
        for t_push in [0.02, 0.1, 0.3] {
            let captured = |f: f64| {
                let (mut e, n) = (-d, 20_000);
                let h = t_push / n as f64;
                for _ in 0..n {
                    // Exact over each step for constant F: e' = ω e + F/(mω).
                    let c = f / (m * omega * omega);
                    e = (e + c) * (omega * h).exp() - c;
                }
                e <= 0.0
            };
            let (mut lo, mut hi) = (0.0, 1e5);
            for _ in 0..80 {
                let mid = 0.5 * (lo + hi);
                if captured(mid) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let closed = m * omega * d * finite_push_factor(omega, t_push);
            assert!(
                (lo * t_push - closed).abs() < 1e-9 * closed,
                "T = {t_push}: {} vs {closed}",
                lo * t_push
            );
        }
        assert!((finite_push_factor(3.59, 0.1) - 1.19).abs() < 0.005);
        assert!((finite_push_factor(3.59, 0.0) - 1.0).abs() < 1e-12);
    }

    /// The stepping gains against their sums: one step, three, and the limit.
    #[test]
    fn two_foot_polygon_bound_matches_hand_computation() {
        // Feet 0.22 × 0.12 m at y = ±0.1: the hull spans y ∈ [−0.16, 0.16], x ∈ [−0.11, 0.11].
        let mut pts = rect(0.0, 0.1, 0.22, 0.12);
        pts.extend(rect(0.0, -0.1, 0.22, 0.12));
        let hull = convex_hull(&pts);
        assert_eq!(hull.len(), 4, "{hull:?}");
        let xi = Vector2::new(0.01, 0.0);
        let omega = (9.81f64 / 0.75).sqrt();
        let lateral = impulse_bound(49.0, 9.81, 0.75, &hull, &xi, &Vector2::new(0.0, 1.0));
        assert!((lateral - 49.0 * omega * 0.16).abs() < 1e-12);
        let back = impulse_bound(49.0, 9.81, 0.75, &hull, &xi, &Vector2::new(-1.0, 0.0));
        assert!((back - 49.0 * omega * 0.12).abs() < 1e-12);
        // Outside the polygon there is no margin.
        assert_eq!(
            impulse_bound(
                49.0,
                9.81,
                0.75,
                &hull,
                &Vector2::new(0.5, 0.0),
                &Vector2::new(1.0, 0.0)
            ),
            0.0
        );
    }
}
