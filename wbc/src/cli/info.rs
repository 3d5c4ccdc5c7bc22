//! `wbc info FILE.urdf`: what the model builder made of a URDF.

use dynamics::parsers::urdf::ParsedUrdf;
use dynamics::{FrameKind, JointKind};
use std::fmt::Write;

/// A human-readable report: joints with type and limits, bodies and masses, nq/nv, frames, and the
/// parser's diagnostics as warnings.
pub fn report(parsed: &ParsedUrdf) -> String {
    let model = &parsed.model;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "robot '{}' (root link '{}')",
        model.name, model.root_link
    );
    let _ = writeln!(
        s,
        "nq = {}, nv = {}, actuated = {}, total mass = {:.6} kg",
        model.nq,
        model.nv,
        model.n_actuated(),
        model.total_mass()
    );
    let _ = writeln!(s, "\njoints (Pinocchio order):");
    let _ = writeln!(
        s,
        "  {:>3} {:<28} {:<10} {:>4} {:>11} {:>11} {:>9} {:>9}  body mass",
        "#", "name", "type", "idx_v", "lower", "upper", "vel", "effort"
    );
    for (i, j) in model.joints.iter().enumerate() {
        let kind = match j.kind {
            JointKind::FreeFlyer => "free-flyer",
            JointKind::Revolute { .. } if !j.lower.is_finite() => "continuous",
            JointKind::Revolute { .. } => "revolute",
            JointKind::Prismatic { .. } => "prismatic",
        };
        let _ = writeln!(
            s,
            "  {:>3} {:<28} {:<10} {:>4} {:>11.4} {:>11.4} {:>9.3} {:>9.3}  {:.4} kg ({})",
            i,
            j.name,
            kind,
            j.idx_v,
            j.lower,
            j.upper,
            j.velocity_limit,
            j.effort_limit,
            j.inertia.mass,
            j.link
        );
    }
    if model.world_inertia.mass > 0.0 {
        let _ = writeln!(
            s,
            "  fixed to the world: {:.4} kg (not in the dynamics)",
            model.world_inertia.mass
        );
    }
    let _ = writeln!(s, "\nframes ({}):", model.frames.len());
    for f in &model.frames {
        let kind = match f.kind {
            FrameKind::Link => "link",
            FrameKind::Joint => "joint",
            FrameKind::Operational => "op",
        };
        let body = f
            .parent
            .map(|b| model.joints[b].name.as_str())
            .unwrap_or("world");
        let _ = writeln!(s, "  {:<5} {:<32} on {}", kind, f.name, body);
    }
    let _ = writeln!(s, "\nwarnings ({}):", parsed.diagnostics.len());
    for w in &parsed.diagnostics {
        let _ = writeln!(s, "  - {w}");
    }
    s
}
