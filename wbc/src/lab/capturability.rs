//! N-step capturability of the linear inverted pendulum with two finite feet (Koolen et al.,
//! "Capturability-based analysis and control of legged locomotion, Part 1", IJRR 2012), from
//! double support, along one push direction.
//!
//! With unit push direction `u` and every position measured along it from the standing capture
//! point, a support's reach is its support function `h(P) = max_{c ∈ P} c·u`. A step of foot f
//! goes: the unloading ramp (`T_u`, the CoP moving from the double support's edge `h(D)` to the
//! stance sole's `h(S)`: on average at `p_m = (h(D) + h(S))/2`), then the swing (`T_s`, the CoP at
//! `h(S)`), then touchdown at the point of its reach ellipse furthest along u (from its home `w₀`
//! beside the stance foot; semi-axes the step length and the outward or inward lateral room of
//! [`robots::StepLimits`]). Running `ξ̇ = ω (ξ − p)` backwards over both phases from the largest
//! capture point the new support can take with `k − 1` more steps gives
//!
//! `d_k = max(d_{k,0}, p_m + (p_s + (d'_{k−1} − p_s) e^{−ω T_s} − p_m) e^{−ω T_u})`,
//!
//! the later steps alternating feet, the first by either foot (the better). Side by side, along
//! the feet (`h(S) = h(D)`), this is Koolen's series `d_N = d_0 + l Σ_{i=1..N} e^{−iωΔt_s}` with
//! `Δt_s = T_u + T_s`; across the feet the stance sole's CoP during the swing is on the far side of
//! the polygon, and a side step adds little or nothing to the 0-step reach.

use nalgebra::Vector2;
use robots::StepLimits;

use super::bounds::convex_hull;

/// Landing points the planar bound tries per foot: [`PLANAR_ANGLES`] directions about the
/// foot's home at each of [`PLANAR_RADII`] shares of the reach, and the home itself.
pub const PLANAR_ANGLES: usize = 72;
/// See [`PLANAR_ANGLES`].
pub const PLANAR_RADII: [f64; 4] = [0.25, 0.5, 0.75, 1.0];

/// The Minkowski sum `a A ⊕ b B` of two convex polygons (the hull of the vertex sums).
fn minkowski(a: f64, pa: &[Vector2<f64>], b: f64, pb: &[Vector2<f64>]) -> Vec<Vector2<f64>> {
    let sums: Vec<Vector2<f64>> = pa
        .iter()
        .flat_map(|x| pb.iter().map(move |y| x * a + y * b))
        .collect();
    convex_hull(&sums)
}

/// The interval `[lo, hi]` of `t` with `t u` in the convex polygon (counter-clockwise), if any.
fn ray_interval(polygon: &[Vector2<f64>], u: &Vector2<f64>) -> Option<(f64, f64)> {
    let n = polygon.len();
    if n < 3 {
        return None;
    }
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for k in 0..n {
        let (a, b) = (polygon[k], polygon[(k + 1) % n]);
        // Inside: the cross product of the edge with (x − a) is ≥ 0, i.e. c0 + t c1 ≥ 0.
        let e = b - a;
        let (c0, c1) = (-(e.x * a.y - e.y * a.x), e.x * u.y - e.y * u.x);
        if c1.abs() < 1e-15 {
            if c0 < 0.0 {
                return None;
            }
        } else if c1 > 0.0 {
            lo = lo.max(-c0 / c1);
        } else {
            hi = hi.min(-c0 / c1);
        }
    }
    (lo <= hi).then_some((lo, hi))
}

/// Enough steps for N → ∞: each adds `e^{−ωΔt_s}` of the one before (≤ 0.5 for any step that
/// takes more than 0.2 s at ω ≥ 3.5), so 40 steps leave < 1e-12 of the first.
pub const UNBOUNDED_STEPS: usize = 40;

/// The two feet at the standing start and what a step can do.
#[derive(Clone, Debug)]
pub struct StepCapture<'a> {
    /// Step limits and timing.
    pub limits: &'a StepLimits,
    /// Each stepping sole's corners relative to its centre (world xy).
    pub shapes: [Vec<Vector2<f64>>; 2],
    /// The soles' centres at the standing start, relative to the standing capture point.
    pub centres: [Vector2<f64>; 2],
    /// The robot's forward axis (unit, world xy): the step length is along it.
    pub forward: Vector2<f64>,
    /// `ω = √(g/z)` (1/s).
    pub omega: f64,
}

impl StepCapture<'_> {
    /// The largest capture-point distance along the unit direction `u` from which the robot
    /// can stop in at most `steps` steps (`None`: N → ∞), given `d0`, its 0-step distance along
    /// u (the ray to the double support's boundary).
    pub fn distance(&self, u: &Vector2<f64>, d0: f64, steps: Option<usize>) -> f64 {
        let n = steps.unwrap_or(UNBOUNDED_STEPS);
        (0..2)
            .map(|f| self.recurse(u, n, self.centres, f, Some(d0)))
            .fold(d0, f64::max)
    }

    /// The largest capture-point distance along the unit direction `u` from which one step
    /// stops the robot in the plane, not only along u: the capture point runs in two dimensions
    /// once the stance sole alone carries the CoP (away from it, across the push when the
    /// stance foot is beside the push's line), and the step must land where it runs.
    ///
    /// With the capture point at `δ u` after the push, the CoP at `p₁` in the unloading ramp's
    /// `½ D ⊕ ½ S` (the 1-D bound's `p_m`) and at `p₂ ∈ S` during the swing (any CoP path in a
    /// convex set gives what a constant one in it gives), touchdown finds it at
    /// `ξ = E δ u − E_s (E_u − 1) p₁ − (E_s − 1) p₂`, `E_u = e^{ωT_u}`, `E_s = e^{ωT_s}`,
    /// `E = E_u E_s`. A landing l captures iff ξ is in the new support `B(l) = hull(S ∪ sole(l))`,
    /// i.e. iff `E δ u ∈ B(l) ⊕ E_s(E_u − 1)(½ D ⊕ ½ S) ⊕ (E_s − 1) S`, a convex polygon whose
    /// ray along u gives an interval of δ. The bound is the end of the interval that the union of
    /// these over both feet and the landings of the reach ellipse ([`PLANAR_ANGLES`] ×
    /// [`PLANAR_RADII`] and the home) makes with the 0-step interval `[0, d0]`. Along the feet
    /// it equals [`StepCapture::distance`]'s one step (tested); on the diagonals it is what the
    /// experiment can reach, where the distance along u alone lets the step's whole reach count.
    pub fn planar_distance(&self, u: &Vector2<f64>, d0: f64) -> f64 {
        let l = self.limits;
        let (eu, es) = (
            (self.omega * l.unload_time).exp(),
            (self.omega * l.swing_time).exp(),
        );
        let e = eu * es;
        let soles: [Vec<Vector2<f64>>; 2] = [0, 1].map(|k| {
            self.shapes[k]
                .iter()
                .map(|p| p + self.centres[k])
                .collect::<Vec<_>>()
        });
        let double = convex_hull(&soles.concat());
        let mut intervals = vec![(0.0, d0)];
        for swing in 0..2 {
            let stance = &soles[1 - swing];
            let ramp = minkowski(0.5, &double, 0.5, stance);
            let cop = minkowski(es * (eu - 1.0), &ramp, es - 1.0, stance);
            for c in self.planar_landings(swing) {
                let mut support = stance.clone();
                support.extend(self.shapes[swing].iter().map(|p| p + c));
                let new_support = convex_hull(&support);
                let reach = minkowski(1.0, &new_support, 1.0, &cop);
                if let Some((lo, hi)) = ray_interval(&reach, &(u * e)) {
                    intervals.push((lo, hi));
                }
            }
        }
        intervals.sort_by(|x, y| x.0.total_cmp(&y.0));
        let mut end = d0;
        for (lo, hi) in intervals {
            if lo <= end + 1e-12 {
                end = end.max(hi);
            }
        }
        end
    }

    /// The landings [`StepCapture::planar_distance`] tries for foot `swing`: its home beside the
    /// other foot, and [`PLANAR_ANGLES`] points of the reach ellipse about it (step length
    /// along the forward axis, the outward or inward lateral room across) at each of
    /// [`PLANAR_RADII`].
    fn planar_landings(&self, swing: usize) -> Vec<Vector2<f64>> {
        let l = self.limits;
        let (left, side) = (self.left(), self.side(swing));
        let home = self.centres[1 - swing] + left * side * l.geometry.standing_width;
        let a = l.max_step_length.max(0.0);
        let mut landings = vec![home];
        for &r in &PLANAR_RADII {
            for k in 0..PLANAR_ANGLES {
                let t = std::f64::consts::TAU * k as f64 / PLANAR_ANGLES as f64;
                let b = l.lateral_room(t.sin() >= 0.0);
                landings
                    .push(home + (self.forward * (a * t.cos()) + left * (side * b * t.sin())) * r);
            }
        }
        landings
    }

    /// `h` of sole k at centre c.
    fn reach_of(&self, u: &Vector2<f64>, k: usize, c: &Vector2<f64>) -> f64 {
        self.shapes[k]
            .iter()
            .map(|p| (p + c).dot(u))
            .fold(f64::NEG_INFINITY, f64::max)
    }

    fn left(&self) -> Vector2<f64> {
        Vector2::new(-self.forward.y, self.forward.x)
    }

    /// The side (+1 left, −1 right) foot k is on, from the standing start.
    fn side(&self, k: usize) -> f64 {
        let s = (self.centres[k] - self.centres[1 - k]).dot(&self.left());
        if s >= 0.0 {
            1.0
        } else {
            -1.0
        }
    }

    /// `d_k` with `swing` stepping next from `centres`; `d0` overrides the 0-step reach at the
    /// start (the ray distance).
    fn recurse(
        &self,
        u: &Vector2<f64>,
        k: usize,
        centres: [Vector2<f64>; 2],
        swing: usize,
        d0: Option<f64>,
    ) -> f64 {
        let stance = 1 - swing;
        let h_s = self.reach_of(u, stance, &centres[stance]);
        let h_d = h_s.max(self.reach_of(u, swing, &centres[swing]));
        let here = d0.unwrap_or(h_d);
        if k == 0 {
            return here;
        }
        let l = self.limits;
        let (side, left) = (self.side(swing), self.left());
        let w0 = l.geometry.standing_width;
        let home = centres[stance] + left * side * w0;
        let (uf, ul) = (u.dot(&self.forward), u.dot(&left) * side);
        let a = l.max_step_length.max(0.0);
        let b = l.lateral_room(ul >= 0.0);
        let norm = ((a * uf).powi(2) + (b * ul).powi(2)).sqrt();
        let step = if norm > 0.0 {
            (self.forward * (a * a * uf) + left * (side * b * b * ul)) / norm
        } else {
            Vector2::zeros()
        };
        let mut landed = centres;
        landed[swing] = home + step;
        let next = self.recurse(u, k - 1, landed, stance, None);
        let p_m = 0.5 * (h_d + h_s);
        let after_unload = h_s + (next - h_s) * (-self.omega * l.swing_time).exp();
        let start = p_m + (after_unload - p_m) * (-self.omega * l.unload_time).exp();
        here.max(start)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use robots::{StepGeometry, SteppingConfig};

    fn sole(l: f64, w: f64) -> Vec<Vector2<f64>> {
        [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
            .map(|(a, b)| Vector2::new(a * l / 2.0, b * w / 2.0))
            .to_vec()
    }

    fn limits(unload: f64) -> StepLimits {
        SteppingConfig {
            unload_time: Some(unload),
            ..Default::default()
        }
        .resolve(
            ["l".into(), "r".into()],
            StepGeometry {
                leg_length: 0.8,
                standing_width: 0.2,
                sole_width: 0.12,
                leg_reach: 0.25,
            },
        )
    }

    fn capture(l: &StepLimits) -> StepCapture<'_> {
        StepCapture {
            limits: l,
            shapes: [sole(0.22, 0.12), sole(0.22, 0.12)],
            centres: [Vector2::new(0.0, 0.1), Vector2::new(0.0, -0.1)],
            forward: Vector2::x(),
            omega: 3.6,
        }
    }

    #[test]
    fn along_the_feet_it_is_koolens_series() {
        // Forward, the stance sole's front edge is the polygon's: h(S) = h(D) = 0.11.
        let l = limits(0.05);
        let c = capture(&l);
        let (d0, len) = (0.11, l.max_step_length);
        let r = (-c.omega * l.time_to_touchdown()).exp();
        let u = Vector2::x();
        for n in 1..=4 {
            let series: f64 = d0 + len * (1..=n).map(|i| r.powi(i as i32)).sum::<f64>();
            assert!((c.distance(&u, d0, Some(n)) - series).abs() < 1e-12, "{n}");
        }
        let infinite = d0 + len * r / (1.0 - r);
        assert!((c.distance(&u, d0, None) - infinite).abs() < 1e-12);
        // One step dominates: it brings more than 60 % of what any number of steps brings.
        assert!(c.distance(&u, d0, Some(1)) - d0 > 0.6 * (infinite - d0));
    }

    #[test]
    fn across_the_feet_the_swing_cop_is_the_stance_soles() {
        // Sideways (left): the left foot steps out to 0.2 + W from the right one, whose CoP is
        // at its inner edge −0.04 during the swing: the side step's reach, run back over the
        // swing and the unloading ramp (CoP at (0.16 − 0.04)/2), falls short of d0 = 0.16.
        let l = limits(0.05);
        let c = capture(&l);
        let u = Vector2::y();
        let landed = -0.1 + l.max_step_width + 0.06;
        let after = -0.04 + (landed + 0.04) * (-c.omega * l.swing_time).exp();
        let start = 0.06 + (after - 0.06) * (-c.omega * l.unload_time).exp();
        assert!(start < 0.16);
        assert_eq!(c.distance(&u, 0.16, Some(1)), 0.16);
        // With no time to lose (instant unloading and swing) the step is worth its full reach.
        let mut quick = limits(0.0);
        quick.swing_time = 0.0;
        let c = capture(&quick);
        assert!((c.distance(&u, 0.16, Some(1)) - (landed)).abs() < 1e-12);
    }

    #[test]
    fn the_planar_bound_follows_the_capture_point_across_the_push() {
        let l = limits(0.05);
        let c = capture(&l);
        // Along the feet it is the bound along u (the reach's furthest points are landings it
        // tries); across them a side step adds nothing there either.
        for (u, d0) in [(Vector2::x(), 0.11), (-Vector2::x(), 0.11)] {
            let (planar, along) = (c.planar_distance(&u, d0), c.distance(&u, d0, Some(1)));
            assert!((planar - along).abs() < 1e-9, "{planar} {along}");
            assert!(planar > d0 + 0.05);
        }
        assert_eq!(c.planar_distance(&Vector2::y(), 0.16), 0.16);
        // On a diagonal the capture point also runs across, away from the stance sole: one
        // step still captures more than the ankle, but less than its reach along u promises.
        let u = Vector2::new(-1.0, 1.0).normalize();
        let d0 = 0.11 * 2f64.sqrt();
        let (planar, along) = (c.planar_distance(&u, d0), c.distance(&u, d0, Some(1)));
        assert!(
            planar > d0 && planar < along - 0.01,
            "{d0} {planar} {along}"
        );
        // A longer reach lets it capture more.
        let mut longer = limits(0.05);
        longer.max_step_length *= 1.5;
        let c2 = capture(&longer);
        assert!(c2.planar_distance(&u, d0) > planar);
    }
}
