//! Which points of a surface contact bear, and what they hold: a foot flat on the ground, one
//! rolling on an edge of its sole, or one pivoting on a corner.
//!
//! A surface contact's six motion rows hold its frame still, which the ground can do only while
//! its points span the sole. When the CoP sits on an edge, the least error of the model (a
//! latency, the plant's compliance) rolls the foot about that edge: its far points lift, and the
//! rows then ask the leg to stop a rotation the ground can no longer resist — past the torque
//! limits, an infeasible tick (Romeo, Talos: ankle roll at 2–9 rad/s under a diagonal push). A
//! point *lifts* when its rise above where it was when the contact was made (along the contact
//! normal, at the contact's reference placement), its speed looked ahead over [`LIFT_LOOKAHEAD`],
//! `h + T |ḣ|`, passes the lift height `h_l` (a tilt of [`LIFT_TILT`] across the sole's least
//! width, [`lift_height`]), and bears again below [`LANDING_SHARE`] of it, `h_l / 4`
//! (hysteresis). The
//! points that still bear decide the support ([`Support::of`]):
//!
//! - all, or three not on one line: **flat**, the six rows as made;
//! - on one line (an edge, direction `a`): **edge**, the rows hold the edge's midpoint and the two
//!   rotations about axes orthogonal to `a`; the rotation about `a` is free (its row zero);
//! - one point (or all within 1 mm): **corner**, the rows hold the point and the rotation about the
//!   contact normal; the two tilts are free.
//!
//! A lifted point's force bounds are zero (it carries nothing), and the free rotations get a cost
//! instead of a row: the flat rows' demand on them, weighted by [`crate::Contact::roll_weight`],
//! which brings the foot down again once the CoP leaves the edge. The controller admits a
//! rotation the ground cannot stop instead of asking the leg for it (as IHMC's momentum-based
//! controller does with its foot-rotation detection); flat again, the six rows hold the foot.

use nalgebra::Vector3;

/// The tilt of a sole at which it has lifted (rad, 0.49°): a point lifts when its rise passes
/// `h_l = θ_l w` ([`lift_height`]), the rise of a sole's far edge when the sole tilts by θ_l
/// across its least width w. A fixed height was a different tilt on every sole: 1 mm was 1.0° of
/// roll on G1's 6 cm soles and 0.4° on Talos's 14 cm ones. On G1 it let a sole carry the whole
/// weight on its toe edge with its heel off the plant's ground (by less than 1 mm) while the QP
/// held it flat; the QP's split between the two toe corners then swung by 200 N tick to tick,
/// the foot rocked onto its heel and the robot fell at 0.8 of the finite-push bound on its
/// diagonals. Measured over the humanoids' grid (0.6–0.9 of the bound, 8 directions; the biped,
/// Talos, Romeo, G1, Alexander): every cell recovers with zero failed ticks for θ_l from 7.5 to
/// 9.1 mrad; G1 falls on two diagonals at 6.5 and on one at 11.2 (1 mm on Alexander's soles).
/// 8.5 mrad is the band's middle: 1.2 mm on Talos, 1.0 on the biped, 0.85 on Romeo, 0.75 on
/// Alexander, 0.49 on G1 — all above the ±0.3 mm by which the plant's loaded corners settle as
/// the CoP moves.
pub const LIFT_TILT: f64 = 0.0085;

/// The lift height of a sole (m): [`LIFT_TILT`] times its least width across `normal` — the least
/// distance between two parallel lines enclosing the points' projection onto the plane normal to
/// `normal`, taken over the lines through two of the points (a hull edge attains it). A sole
/// whose points lie on one line uses its length; its width is at least [`CORNER_SPAN`].
pub fn lift_height(points: &[Vector3<f64>], normal: &Vector3<f64>) -> f64 {
    let n = normal.try_normalize(1e-12).unwrap_or(Vector3::z());
    let flat: Vec<Vector3<f64>> = points.iter().map(|p| p - n * n.dot(p)).collect();
    let extent_across = |d: &Vector3<f64>| {
        let (lo, hi) = flat
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                let x = d.dot(p);
                (lo.min(x), hi.max(x))
            });
        hi - lo
    };
    let (mut width, mut length) = (f64::INFINITY, 0.0_f64);
    for (i, a) in flat.iter().enumerate() {
        for b in &flat[i + 1..] {
            let edge = b - a;
            length = length.max(edge.norm());
            if let Some(across) = n.cross(&edge).try_normalize(1e-12) {
                width = width.min(extent_across(&across));
            }
        }
    }
    let width = if width.is_finite() && width >= CORNER_SPAN {
        width
    } else {
        length
    };
    LIFT_TILT * width.max(CORNER_SPAN)
}

/// The look-ahead of a point's rise (s): a point counts as `h + T |ḣ|` up, `ḣ` its speed along
/// the contact normal. Rising, a foot that starts to roll (Romeo under a diagonal push: far
/// corners at 0.1–0.2 m/s) counts as rolling a few milliseconds early, before its flat rows make
/// ticks infeasible; landing, a corner still coming down at 0.2 m/s bears only once the ground
/// has stopped it, instead of the flat rows asking the leg's torques to. 3 ms, measured: at
/// 10 ms G1's 47 g feet flicker between supports tick by tick (224 failed ticks at 0.8 of the
/// bound at 135°), at 0 Romeo's landing foot fails 2 ticks. A corner settling as the CoP moves
/// (mm/s) adds hundredths of a millimetre.
pub const LIFT_LOOKAHEAD: f64 = 0.003;

/// The share of the lift height below which a lifted point bears again (hysteresis): 0.25, a
/// point back within the ±0.3 mm by which a loaded corner of the plant settles. At 0.5 a landing
/// point counted as bearing while it was still 0.2 mm in the air and coming down at 0.1 m/s:
/// the QP put 118 N on it at once, the ankle's torque slapped Romeo's sole down onto it and
/// rocked it off the opposite corner (1–2 mm/ms), and the next tick's flat rows were infeasible
/// (one failed tick at 45° and 315°, 0.8–0.9 of the bound; none at 0.25).
pub const LANDING_SHARE: f64 = 0.25;

/// The share of the lift height below which a lifted point *at rest* bears again
/// ([`update_lifted`]): a corner that has come down onto the ground and carries nothing sits
/// higher than where it was when the contact was made loaded, by the plant's settle under load,
/// and on a narrow sole that is above [`LANDING_SHARE`] of the lift height (G1: 0.16 mm, over
/// 0.13 mm). Measured on the zoo's G1 (README, Stepping): one step at 1.5 × its 0-step bound
/// forward landed, but the rear sole, rolled onto its inner heel corner during the swing, kept
/// its three other corners lifted for good (one resting at 0.16 mm, two tilted 0.4–1.3 mm up),
/// so the CoP stayed pinned at that corner and at the front sole's inner toe, and a second
/// later the CoM ran off the support across the feet's diagonal (e-folding in 0.25 s, every
/// tick solved) and it fell. Raising [`LANDING_SHARE`] itself to 0.4 or 0.5 also lands a
/// coming-down corner early (Romeo: 1–3 failed ticks at 45°, 0.8–0.9 of the bound).
pub const REST_LANDING_SHARE: f64 = 0.5;

/// The look-ahead of a lifted point's rise for [`REST_LANDING_SHARE`] (s): at rest means that
/// `h + T_r |ḣ|` stays in the band, so a corner still coming down at 0.1 m/s (5 mm over
/// `T_r`) does not count, and one settling at a millimetre a second (0.05 mm) does.
pub const REST_LOOKAHEAD: f64 = 0.05;

/// Bearing points closer than this (m) count as one point: a corner.
pub const CORNER_SPAN: f64 = 1e-3;

/// Most points of a surface the support tracks (a bit mask): a surface with more never lifts.
pub const MAX_TRACKED_POINTS: usize = 64;

/// What a surface contact's bearing points hold (contact-frame quantities).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Support {
    /// The sole is held: all six rows.
    Flat,
    /// An edge bears: the rotation about `axis` (unit, contact frame) through `pivot` is free.
    Edge {
        /// The bearing points' centroid (contact frame).
        pivot: Vector3<f64>,
        /// The edge's direction (unit, contact frame).
        axis: Vector3<f64>,
    },
    /// One point bears: the two tilts about it are free, the rotation about the normal held.
    Corner {
        /// The bearing point (their centroid, contact frame).
        pivot: Vector3<f64>,
    },
}

impl Support {
    /// The support of `points` (contact frame) of which those with bit k of `lifted` set have
    /// lifted: flat when none or all have (a foot in the air is held as made), else by the
    /// bearing points' span (an edge when they lie within [`CORNER_SPAN`] of one line).
    pub fn of(points: &[Vector3<f64>], lifted: u64) -> Support {
        let bears = |k: usize| k >= MAX_TRACKED_POINTS || lifted & (1 << k) == 0;
        let n_bearing = (0..points.len()).filter(|&k| bears(k)).count();
        if n_bearing == 0 || n_bearing == points.len() {
            return Support::Flat;
        }
        let bearing = || {
            points
                .iter()
                .enumerate()
                .filter(|(k, _)| bears(*k))
                .map(|(_, p)| p)
        };
        let centroid = bearing().sum::<Vector3<f64>>() / n_bearing as f64;
        // The farthest bearing pair spans the support; a third point off their line makes it flat.
        let (mut a, mut b, mut span) = (centroid, centroid, 0.0);
        for p in bearing() {
            for q in bearing() {
                let d = (q - p).norm();
                if d > span {
                    (a, b, span) = (*p, *q, d);
                }
            }
        }
        if span < CORNER_SPAN {
            return Support::Corner { pivot: centroid };
        }
        let axis = (b - a) / span;
        let off_line = bearing()
            .map(|p| {
                let r = p - a;
                (r - axis * axis.dot(&r)).norm()
            })
            .fold(0.0, f64::max);
        if off_line < CORNER_SPAN {
            Support::Edge {
                pivot: centroid,
                axis,
            }
        } else {
            Support::Flat
        }
    }
}

/// Updates the lifted mask of a surface's points from their rise `h` (m) above their place at
/// contact and its rate `ḣ` (m/s, along the contact normal): a bearing point lifts when
/// `h + T |ḣ|` ([`LIFT_LOOKAHEAD`]) passes `lift_height`; a lifted one bears again when that
/// falls below [`LANDING_SHARE`] of it, or when it is at rest within [`REST_LANDING_SHARE`] of
/// it (`h + T_r |ḣ|` below that, [`REST_LOOKAHEAD`]).
pub fn update_lifted(
    lifted: u64,
    points: impl Iterator<Item = (f64, f64)>,
    lift_height: f64,
) -> u64 {
    let mut out = 0;
    for (k, (h, rate)) in points.enumerate().take(MAX_TRACKED_POINTS) {
        let was = lifted & (1 << k) != 0;
        let ahead = h + LIFT_LOOKAHEAD * rate.abs();
        let up = if was {
            ahead > LANDING_SHARE * lift_height
                && h + REST_LOOKAHEAD * rate.abs() > REST_LANDING_SHARE * lift_height
        } else {
            ahead > lift_height
        };
        if up {
            out |= 1 << k;
        }
    }
    out
}
