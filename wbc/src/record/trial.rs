//! A [`Recorder`] as the observer of a [`crate::lab`] trial: the plant's state, contact forces,
//! applied torques and push go into the tick's [`PlantFrame`].

use super::{PlantFrame, Recorder, TickFrame};
use crate::lab::trial::{TickObserver, TrialTick};

impl TickObserver for Recorder {
    fn observe(&mut self, t: &TrialTick) {
        let plant = t.plant;
        let d = plant.data();
        let points: Vec<_> = plant
            .contact_points()
            .iter()
            .map(|p| d.o_m_i[p.body].act_point(&p.point))
            .collect();
        let push = plant
            .pushes()
            .iter()
            .find(|p| p.active(t.time))
            .map(|p| (d.o_m_i[p.body].act_point(&p.point), p.force));
        let report = plant.last_report();
        self.log_tick(&TickFrame {
            tick: t.tick,
            time: t.time,
            controller: t.controller,
            capture_point: Some(t.capture_point),
            support_polygon: t.support_polygon,
            plant: Some(PlantFrame {
                data: d,
                contact_points: &points,
                contact_forces: plant.mean_contact_forces(),
                tau_applied: report.tau_applied.as_slice(),
                qdd: report.qdd_mean.as_slice(),
                push,
            }),
        });
        if let Some(s) = t.stepper {
            self.log_stepping(s);
        }
    }

    fn destination(&self) -> Option<String> {
        Some(self.path().to_string())
    }
}
