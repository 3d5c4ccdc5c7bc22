//! The capture-point bound of the linear inverted pendulum (Pratt et al. 2006; Koolen et al. 2012).
//!
//! LIP: `ẍ = ω² (x − p)` with `ω = √(g / z)`, CoM height z, CoP p inside the support polygon S.
//! The instantaneous capture point `ξ = x + ẋ/ω` obeys `ξ̇ = ω (ξ − p)`: the robot can come to rest
//! without stepping iff ξ ∈ S. An impulse J (N·s) on a robot of mass m changes ẋ by J/m and ξ by
//! `J/(m ω)`. Starting from ξ₀, the largest impulse in direction u that keeps ξ in S is therefore
//! `J_max = m ω d`, d the distance from ξ₀ to the boundary of S along u.

use nalgebra::Vector2;
use robots::Robot;

/// Convex hull (counter-clockwise, Andrew's monotone chain) of points in the plane.
pub fn convex_hull(points: &[Vector2<f64>]) -> Vec<Vector2<f64>> {
    let mut p: Vec<Vector2<f64>> = points.to_vec();
    p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    p.dedup_by(|a, b| (*a - *b).norm() < 1e-12);
    if p.len() < 3 {
        return p;
    }
    let cross = |o: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>| (a - o).perp(&(b - o));
    let mut hull: Vec<Vector2<f64>> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &Vector2<f64>>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for q in iter {
            while hull.len() >= start + 2
                && cross(&hull[hull.len() - 2], &hull[hull.len() - 1], q) <= 0.0
            {
                hull.pop();
            }
            hull.push(*q);
        }
        hull.pop();
    }
    hull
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

/// The capture-point bound at the standing start for a push direction.
pub fn standing_bound(robot: &Robot, direction: &Vector2<f64>) -> f64 {
    let q0 = robot.standing_configuration();
    let model = &robot.model;
    let mut data = dynamics::Data::new(model);
    let v0 = vec![0.0; model.nv];
    if dynamics::compute_all_terms(model, &mut data, q0.as_slice(), &v0).is_err() {
        return 0.0;
    }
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
    let hull = convex_hull(&pts);
    let xi = Vector2::new(data.com.x, data.com.y);
    impulse_bound(
        model.total_mass(),
        -model.gravity.z,
        data.com.z,
        &hull,
        &xi,
        direction,
    )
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
