//! Logging a trial's stepping: the planned landing, the swing foot's reference, the region the
//! swing foot can reach, and the footsteps taken (`world/steps/...`).

use super::Recorder;
use crate::lab::stepping::Stepper;

/// Ground height of the footstep marks (m), above the support polygon's.
const MARK_HEIGHT: f32 = 0.002;

impl Recorder {
    /// Logs the stepper's state: `world/steps/planned` (the landing point being planned, orange),
    /// `world/steps/reach` (the boundary of the region the swing foot can land in, while a step
    /// is planned), `world/steps/swing_reference` (the swing task's reference, while swinging)
    /// and `world/steps/landed` (every touchdown so far, labelled by foot, blue).
    pub fn log_stepping(&mut self, stepper: &Stepper) {
        let rec = &self.rec;
        let stepping = !matches!(stepper.phase(), crate::lab::stepping::Phase::Standing);
        match (stepper.landing(), stepping) {
            (Some(l), true) => {
                let _ = rec.log(
                    "world/steps/planned",
                    &rerun::Points3D::new([[l.point.x as f32, l.point.y as f32, MARK_HEIGHT]])
                        .with_radii([0.02])
                        .with_colors([rerun::Color::from_rgb(255, 150, 0)]),
                );
                let strip: Vec<[f32; 3]> = stepper
                    .reach_region()
                    .iter()
                    .map(|p| [p.x as f32, p.y as f32, MARK_HEIGHT])
                    .collect();
                let _ = rec.log(
                    "world/steps/reach",
                    &rerun::LineStrips3D::new([strip])
                        .with_colors([rerun::Color::from_rgb(255, 150, 0)]),
                );
            }
            _ => {
                let _ = rec.log("world/steps/planned", &rerun::Clear::flat());
                let _ = rec.log("world/steps/reach", &rerun::Clear::flat());
            }
        }
        match stepper.swing() {
            Some(s) => {
                let r = s.reference;
                let _ = rec.log(
                    "world/steps/swing_reference",
                    &rerun::Points3D::new([[r.x as f32, r.y as f32, r.z as f32]])
                        .with_radii([0.012])
                        .with_colors([rerun::Color::from_rgb(255, 220, 0)]),
                );
            }
            None => {
                let _ = rec.log("world/steps/swing_reference", &rerun::Clear::flat());
            }
        }
        let landed: Vec<([f32; 3], String)> = stepper
            .steps()
            .iter()
            .enumerate()
            .filter_map(|(i, s)| {
                s.landed_xy.map(|p| {
                    (
                        [p[0] as f32, p[1] as f32, MARK_HEIGHT],
                        format!("{} {}", s.foot, i + 1),
                    )
                })
            })
            .collect();
        if !landed.is_empty() {
            let _ = rec.log(
                "world/steps/landed",
                &rerun::Points3D::new(landed.iter().map(|l| l.0))
                    .with_radii([0.02])
                    .with_labels(landed.iter().map(|l| l.1.clone()))
                    .with_colors([rerun::Color::from_rgb(40, 120, 255)]),
            );
        }
    }
}
