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
//! `h + T |ḣ|`, passes the lift height `h_l`, and bears again below [`LANDING_SHARE`] of it,
//! `h_l / 4` (hysteresis). The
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

/// The lift height `h_l` to use (m): 1 mm above the point's place at contact, 0.29° of tilt on a
/// 20 cm sole — past the ±0.3 mm by which the plant's compliant corners settle as the CoP moves
/// across a loaded sole, well short of a roll.
pub const LIFT_HEIGHT: f64 = 1e-3;

/// The default lift height of a contact ([`crate::Contact::lift_height`]): [`LIFT_HEIGHT`], the
/// rolling support on (`f64::INFINITY` turns it off). On, Romeo's front diagonals have zero failed
/// ticks up to 0.9 of the finite-push bound (two from 0.6 when off),
/// G1's back-diagonal pockets are gone, and Talos recovers 0.9 of the bound in all 8 directions
/// (4 when off: its diagonals fell from 0.6). It leaves one pocket, on G1's front diagonals (a
/// fall at 0.8 of the bound, recovered at 0.75 and 0.9).
pub const DEFAULT_LIFT_HEIGHT: f64 = LIFT_HEIGHT;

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

/// Updates the lifted mask of a surface's points from their rise `heights[k]` (m) above their
/// place at contact (looked ahead, `h + T |ḣ|`): a bearing point lifts above `lift_height`, a
/// lifted one bears again below [`LANDING_SHARE`] of it.
pub fn update_lifted(lifted: u64, heights: impl Iterator<Item = f64>, lift_height: f64) -> u64 {
    let mut out = 0;
    for (k, h) in heights.enumerate().take(MAX_TRACKED_POINTS) {
        let was = lifted & (1 << k) != 0;
        let threshold = if was {
            LANDING_SHARE * lift_height
        } else {
            lift_height
        };
        if h > threshold {
            out |= 1 << k;
        }
    }
    out
}
