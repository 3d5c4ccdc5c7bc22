use nalgebra::Vector3;
use wbc::lab::trial::{run_trial, TickObserver, TrialOptions, TrialTick};
struct Obs(usize);
impl TickObserver for Obs {
    fn observe(&mut self, t: &TrialTick) {
        if t.time < 0.45 || t.time > 3.5 || t.tick % self.0 != 0 {
            return;
        }
        let cmd = t.controller.command();
        let d = t.plant.data();
        let (mut fz, mut mx, mut my) = (0.0, 0.0, 0.0);
        let (mut qz, mut qx) = (0.0, 0.0);
        for (k, st) in t.plant.contact_states().iter().enumerate() {
            if st.active {
                fz += st.force.z;
                mx += st.anchor.x * st.force.z;
                my += st.anchor.y * st.force.z;
            }
            if let Some(f) = cmd.forces.get(k) {
                qz += f.z;
                qx += st.anchor.x * f.z;
            }
        }
        let qcop = qx / qz.max(1e-9);
        let xmax = t
            .support_polygon
            .iter()
            .map(|p| p.x)
            .fold(f64::MIN, f64::max);
        let ymax = t
            .support_polygon
            .iter()
            .map(|p| p.y)
            .fold(f64::MIN, f64::max);
        let q = t.plant.q();
        let cd = t.controller.data(); print!("qcop {:+.4} cx {:+.4} vx {:+.4} z {:.4} Ly {:+.3} ", qcop, cd.com.x, cd.vcom.x, cd.com.z, cd.hg.angular.y);
        println!("{:.3} {:9} c {:+.4} {:+.4} {:.4} vc {:+.3} {:+.3} xi {:+.4} {:+.4} cop {:+.4} {:+.4} edge {:+.4} {:+.4} fz {:6.0} quat {:+.3} {:+.3} {:+.3}",
            t.time, cmd.status.name(), d.com.x, d.com.y, d.com.z, d.vcom.x, d.vcom.y, t.capture_point.x, t.capture_point.y,
            mx / fz.max(1e-9), my / fz.max(1e-9), xmax, ymax, fz, q[3], q[4], q[5]);
    }
}
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let robot = if a[1].ends_with(".toml") {
        robots::Robot::from_files(std::path::Path::new(&a[1]), None).unwrap()
    } else {
        robots::Robot::builtin(&a[1]).unwrap()
    };
    let fx: f64 = a[2].parse().unwrap();
    let fy: f64 = a[3].parse().unwrap();
    let every: usize = a.get(4).map(|s| s.parse().unwrap()).unwrap_or(10);
    let opts = TrialOptions {
        push_force: Vector3::new(fx, fy, 0.0),
        push_start: 0.5,
        duration: 4.0,
        ..Default::default()
    };
    let mut o = Obs(every);
    let s = run_trial(&robot, &opts, Some(&mut o)).unwrap();
    println!("{:?}", s.recovery);
}
