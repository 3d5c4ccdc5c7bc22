//! The wrench a group of contact points (one foot's corners) exerts, for comparing the plant's
//! contact forces with the QP's per foot: how a sole's load is split among its corners is not
//! identifiable (any split with the same net wrench is the same physics), its net wrench and CoP
//! are.

use nalgebra::Vector3;

/// The net wrench of a foot's point forces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FootWrench {
    /// Net force `Σ f_i` (N, world).
    pub force: Vector3<f64>,
    /// Moment about the points' centroid `o`, `Σ (p_i − o) × f_i` (N·m, world).
    pub moment: Vector3<f64>,
    /// Centre of pressure `Σ p_i f_{z,i} / Σ f_{z,i}` (world; `None` when the foot carries less
    /// than [`COP_MIN_NORMAL_FORCE`]).
    pub cop: Option<Vector3<f64>>,
}

/// The normal force below which a foot's CoP is not defined (N).
pub const COP_MIN_NORMAL_FORCE: f64 = 10.0;

/// The net wrench of forces `forces[i]` at points `points[i]`.
pub fn foot_wrench(points: &[Vector3<f64>], forces: &[Vector3<f64>]) -> FootWrench {
    let n = points.len().max(1) as f64;
    let o = points.iter().sum::<Vector3<f64>>() / n;
    let mut w = FootWrench {
        force: Vector3::zeros(),
        moment: Vector3::zeros(),
        cop: None,
    };
    let (mut pz, mut fz) = (Vector3::zeros(), 0.0);
    for (p, f) in points.iter().zip(forces) {
        w.force += f;
        w.moment += (p - o).cross(f);
        pz += p * f.z;
        fz += f.z;
    }
    if fz >= COP_MIN_NORMAL_FORCE {
        w.cop = Some(pz / fz);
    }
    w
}

/// The per-foot errors between two wrenches: force (N), moment (N·m) and CoP (m; `None` unless
/// both CoPs are defined).
pub fn wrench_error(a: &FootWrench, b: &FootWrench) -> (f64, f64, Option<f64>) {
    let cop = match (a.cop, b.cop) {
        (Some(x), Some(y)) => Some((x - y).xy().norm()),
        _ => None,
    };
    (
        (a.force - b.force).norm(),
        (a.moment - b.moment).norm(),
        cop,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_redistributed_load_has_the_same_wrench_and_a_shifted_one_moves_the_cop() {
        let pts = [
            Vector3::new(0.1, 0.05, 0.0),
            Vector3::new(0.1, -0.05, 0.0),
            Vector3::new(-0.1, 0.05, 0.0),
            Vector3::new(-0.1, -0.05, 0.0),
        ];
        let even = [Vector3::new(0.0, 0.0, 100.0); 4];
        let w = foot_wrench(&pts, &even);
        assert_eq!(w.force, Vector3::new(0.0, 0.0, 400.0));
        assert!(w.moment.norm() < 1e-12);
        assert!(w.cop.unwrap().norm() < 1e-12);
        // Diagonal pairs swapped: same net wrench, different corners.
        let diag = [
            Vector3::new(0.0, 0.0, 150.0),
            Vector3::new(0.0, 0.0, 50.0),
            Vector3::new(0.0, 0.0, 50.0),
            Vector3::new(0.0, 0.0, 150.0),
        ];
        let (ef, em, ec) = wrench_error(&foot_wrench(&pts, &diag), &w);
        assert!(ef < 1e-12 && em < 1e-12 && ec.unwrap() < 1e-12);
        // All on the front corners: the CoP moves 0.1 m forward, moment 400 N · 0.1 m about y.
        let front = [
            Vector3::new(0.0, 0.0, 200.0),
            Vector3::new(0.0, 0.0, 200.0),
            Vector3::zeros(),
            Vector3::zeros(),
        ];
        let (ef, em, ec) = wrench_error(&foot_wrench(&pts, &front), &w);
        assert!(ef < 1e-12);
        assert!((em - 40.0).abs() < 1e-9, "{em}");
        assert!((ec.unwrap() - 0.1).abs() < 1e-12);
    }
}
