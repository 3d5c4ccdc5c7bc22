//! A starter robot config from a URDF (`wbc init`): floating base or not, the feet (the lowest
//! links in the posture, with their collision geometry as contact points), the torso frame (the
//! root link) and the posture (zero, clamped into the limits, or an SRDF's named state), written
//! as commented TOML that [`crate::parse_config`] reads back.

use crate::contact_geometry::BOTTOM_TOLERANCE;
use crate::meshes::{mesh_vertices, MeshError, MeshSearch};
use crate::ConfigError;
use dynamics::{BuildOptions, Model};
use nalgebra::{Rotation3, Vector3};
use std::collections::BTreeMap;
use std::fmt::Write;

/// Links whose lowest point is within this height of the lowest link's are feet (m).
pub const FOOT_TOLERANCE: f64 = 0.01;

/// The sole written for a biped's foot without primitive collision geometry (m).
pub const PLACEHOLDER_SOLE: [f64; 2] = [0.20, 0.10];

/// What `wbc init` is told besides the URDF.
#[derive(Clone, Debug, Default)]
pub struct StarterOptions {
    /// SRDF text and the name of the `group_state` to take the posture from.
    pub srdf_state: Option<(String, String)>,
    /// Force a floating (true) or fixed (false) base; default: floating unless the URDF has a
    /// link named `world`.
    pub floating_base: Option<bool>,
    /// Where the URDF's mesh files are: a foot without primitive collision geometry gets its sole
    /// from its collision (else visual) mesh.
    pub meshes: MeshSearch,
}

/// A mesh-only foot whose bottom face is smaller than this in either direction is a point foot
/// (a quadruped's rounded foot), at its lowest vertex (m).
pub const MIN_SOLE: f64 = 0.03;

/// One foot found in the URDF.
#[derive(Clone, Debug)]
struct Foot {
    link: String,
    /// Primitive collision points near the foot's bottom (link frame).
    points: usize,
    /// The lowest point in the link frame.
    lowest: Vector3<f64>,
    /// A mesh-only foot's sole, when its mesh could be read.
    sole: Option<MeshSole>,
    /// Why a mesh-only foot's mesh could not be read.
    mesh_note: Option<String>,
    /// The mesh file a mesh-only foot's lowest point comes from.
    mesh_file: Option<String>,
}

/// The sole of a foot with only mesh geometry: the bounding rectangle, along the foot's heading,
/// of the mesh's vertices within [`BOTTOM_TOLERANCE`] of its lowest, at the lowest height.
#[derive(Clone, Debug)]
struct MeshSole {
    /// Its corners in the link frame (front-left, front-right, back-left, back-right).
    corners: [Vector3<f64>; 4],
    /// Length (along the heading) and width (m).
    size: [f64; 2],
    /// The mesh file's name.
    file: String,
}

/// The joint values of the SRDF's `group_state` named `state` (`<joint name=… value=…/>`). A
/// joint with several values (a free-flyer's `x y z qx qy qz qw`, as Pinocchio's SRDFs state the
/// root joint) is skipped: the base placement comes from the feet, which the standing
/// configuration puts on the ground.
pub fn srdf_state(srdf: &str, state: &str) -> Result<BTreeMap<String, f64>, ConfigError> {
    let bad = |reason: String| ConfigError::Invalid {
        key: "srdf".into(),
        reason,
    };
    let open = srdf
        .match_indices("<group_state")
        .map(|(i, _)| i)
        .find(|&i| attribute(&srdf[i..], "name").as_deref() == Some(state))
        .ok_or_else(|| bad(format!("no group_state named '{state}'")))?;
    let end = srdf[open..]
        .find("</group_state>")
        .map(|e| open + e)
        .ok_or_else(|| bad(format!("group_state '{state}' is not closed")))?;
    let mut values = BTreeMap::new();
    for (i, _) in srdf[open..end].match_indices("<joint") {
        let tag = &srdf[open + i..end];
        let (Some(name), Some(value)) = (attribute(tag, "name"), attribute(tag, "value")) else {
            continue;
        };
        if value.split_whitespace().count() > 1 {
            continue;
        }
        let v: f64 = value
            .trim()
            .parse()
            .map_err(|_| bad(format!("joint '{name}' has value '{value}'")))?;
        values.insert(name, v);
    }
    Ok(values)
}

/// The value of `key="…"` in the first tag of `text`.
fn attribute(text: &str, key: &str) -> Option<String> {
    let tag = &text[..text.find('>')?];
    let pat = format!("{key}=");
    let i = tag.find(&pat)? + pat.len();
    let quote = tag[i..].chars().next()?;
    let rest = &tag[i + 1..];
    Some(rest[..rest.find(quote)?].to_string())
}

/// The posture: the SRDF state's values, else 0 clamped into each joint's limits.
fn posture(model: &Model, state: Option<&BTreeMap<String, f64>>) -> BTreeMap<String, f64> {
    let mut out = BTreeMap::new();
    for i in 0..model.n_actuated() {
        let j = model.actuated_joint(i);
        let v = state
            .and_then(|s| s.get(&j.name).copied())
            .unwrap_or(0.0)
            .clamp(j.lower.min(j.upper), j.upper.max(j.lower));
        out.insert(j.name.clone(), v);
    }
    out
}

/// Primitive collision points of a link in its frame (see [`crate::contact_geometry`]).
fn primitive_points(link: &urdf_rs::Link, up: &Vector3<f64>) -> Vec<Vector3<f64>> {
    let mut pts = Vec::new();
    for c in &link.collision {
        let o = &c.origin;
        let r = Rotation3::from_euler_angles(o.rpy[0], o.rpy[1], o.rpy[2]);
        let centre = Vector3::from(*o.xyz);
        match &c.geometry {
            urdf_rs::Geometry::Sphere { radius } => pts.push(centre - up * *radius),
            urdf_rs::Geometry::Box { size } => {
                let h = Vector3::from(**size) / 2.0;
                for k in 0..8 {
                    let s = |b: usize| if k & b == 0 { -1.0 } else { 1.0 };
                    pts.push(centre + r * Vector3::new(s(1) * h.x, s(2) * h.y, s(4) * h.z));
                }
            }
            _ => {}
        }
    }
    pts
}

/// A link's mesh vertices (link frame) and the first mesh file's name.
type LinkMesh = (Vec<Vector3<f64>>, String);

/// The mesh vertices of a link in its frame: its collision meshes, else its visual meshes (each
/// scaled and placed by its `origin`), with the first mesh file's name; `Err` when a mesh
/// named by the link cannot be found or read; `Ok(None)` when the link names no mesh.
fn link_mesh_vertices(
    link: &urdf_rs::Link,
    meshes: &MeshSearch,
) -> Result<Option<LinkMesh>, MeshError> {
    let collision: Vec<_> = link
        .collision
        .iter()
        .map(|c| (&c.origin, &c.geometry))
        .collect();
    let visual: Vec<_> = link
        .visual
        .iter()
        .map(|v| (&v.origin, &v.geometry))
        .collect();
    let is_mesh = |g: &urdf_rs::Geometry| matches!(g, urdf_rs::Geometry::Mesh { .. });
    let chosen = if collision.iter().any(|(_, g)| is_mesh(g)) {
        collision
    } else {
        visual
    };
    let mut out = Vec::new();
    let mut first = None;
    for (origin, geometry) in chosen {
        let urdf_rs::Geometry::Mesh { filename, scale } = geometry else {
            continue;
        };
        let path = meshes
            .resolve(filename)
            .ok_or_else(|| MeshError::NotFound {
                filename: filename.clone(),
            })?;
        let vertices = mesh_vertices(&path)?;
        let scale = scale
            .map(|s| Vector3::from(*s))
            .unwrap_or(Vector3::repeat(1.0));
        let r = Rotation3::from_euler_angles(origin.rpy[0], origin.rpy[1], origin.rpy[2]);
        let at = Vector3::from(*origin.xyz);
        out.extend(vertices.iter().map(|v| at + r * v.component_mul(&scale)));
        first.get_or_insert_with(|| {
            path.file_name()
                .map(|n| n.to_string_lossy().to_string())
                .unwrap_or_default()
        });
    }
    Ok(first.map(|f| (out, f)))
}

/// The sole of a mesh-only foot placed at `m` (link in world) from its vertices (link frame):
/// the bounding rectangle, along the link's heading (its x axis projected on the ground), of the
/// vertices within [`BOTTOM_TOLERANCE`] of the lowest, at the lowest height; `None` when it is
/// smaller than [`MIN_SOLE`] either way.
fn mesh_sole(m: &dynamics::Se3, vertices: &[Vector3<f64>], file: &str) -> Option<MeshSole> {
    let world: Vec<Vector3<f64>> = vertices.iter().map(|v| m.act_point(v)).collect();
    let z = world.iter().map(|w| w.z).fold(f64::INFINITY, f64::min);
    let x = m.rotation * Vector3::x();
    let heading = Vector3::new(x.x, x.y, 0.0)
        .try_normalize(1e-6)
        .unwrap_or(Vector3::x());
    let side = Vector3::z().cross(&heading);
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for w in world.iter().filter(|w| w.z <= z + BOTTOM_TOLERANCE) {
        for (k, axis) in [heading, side].iter().enumerate() {
            let s = w.dot(axis);
            lo[k] = lo[k].min(s);
            hi[k] = hi[k].max(s);
        }
    }
    let size = [hi[0] - lo[0], hi[1] - lo[1]];
    if !(size[0] >= MIN_SOLE && size[1] >= MIN_SOLE) {
        return None;
    }
    let to_link = m.inverse();
    let corner = |s: f64, t: f64| to_link.act_point(&(heading * s + side * t + Vector3::z() * z));
    Some(MeshSole {
        corners: [
            corner(hi[0], hi[1]),
            corner(hi[0], lo[1]),
            corner(lo[0], hi[1]),
            corner(lo[0], lo[1]),
        ],
        size,
        file: file.to_string(),
    })
}

/// Whether body `a` is an ancestor of body `b` (through the joints' parents).
fn is_ancestor(model: &Model, a: usize, b: usize) -> bool {
    let mut at = model.joints[b].parent;
    while let Some(p) = at {
        if p == a {
            return true;
        }
        at = model.joints[p].parent;
    }
    false
}

/// A link placed at `m` as a foot, with the height of its lowest point: that of its primitive
/// collision geometry, else of its mesh, else its origin; `None` for a link with neither geometry
/// nor mass (a sensor or marker frame).
fn foot_candidate(
    link: &urdf_rs::Link,
    m: &dynamics::Se3,
    meshes: &MeshSearch,
) -> Option<(f64, Foot)> {
    let up = m.rotation.transpose() * Vector3::z();
    let prim = primitive_points(link, &up);
    let (mut sole, mut mesh_note, mut mesh_file, mut local) = (None, None, None, prim.clone());
    if prim.is_empty() {
        match link_mesh_vertices(link, meshes) {
            Ok(Some((vertices, file))) if !vertices.is_empty() => {
                sole = mesh_sole(m, &vertices, &file);
                local = vertices;
                mesh_file = Some(file);
            }
            Ok(_) if link.inertial.mass.value <= 0.0 => return None,
            Ok(_) => {}
            Err(e) => mesh_note = Some(e.to_string()),
        }
    }
    if local.is_empty() {
        local.push(Vector3::zeros());
    }
    let (z, lowest) = local
        .iter()
        .map(|p| (m.act_point(p).z, *p))
        .min_by(|a, b| a.0.total_cmp(&b.0))?;
    let points = prim
        .iter()
        .filter(|p| m.act_point(p).z <= z + BOTTOM_TOLERANCE)
        .count();
    Some((
        z,
        Foot {
            link: link.name.clone(),
            points,
            lowest,
            sole,
            mesh_note,
            mesh_file,
        },
    ))
}

/// The feet: per moving body, the link that reaches lowest ([`foot_candidate`]), among those
/// within [`FOOT_TOLERANCE`] of the lowest link; a body with a foot below it in its chain is no
/// foot (the distal link is).
fn find_feet(
    model: &Model,
    robot: &urdf_rs::Robot,
    q: &[f64],
    meshes: &MeshSearch,
) -> Result<Vec<Foot>, ConfigError> {
    let mut data = dynamics::Data::new(model);
    dynamics::update_placements(model, &mut data, q).map_err(|source| ConfigError::Model {
        path: "URDF".into(),
        source,
    })?;
    let mut found: Vec<(usize, f64, Foot)> = Vec::new();
    for link in &robot.links {
        let Ok(f) = model.frame_id(&link.name) else {
            continue;
        };
        let Some(body) = model.frames[f].parent else {
            continue;
        };
        let m = dynamics::kinematics::frame_placement_of(model, &data, f);
        if let Some((z, foot)) = foot_candidate(link, &m, meshes) {
            found.push((body, z, foot));
        }
    }
    let ground = found.iter().map(|f| f.1).fold(f64::INFINITY, f64::min);
    let mut feet: BTreeMap<usize, (f64, Foot)> = BTreeMap::new();
    for (body, z, foot) in found {
        if z > ground + FOOT_TOLERANCE {
            continue;
        }
        let better = feet
            .get(&body)
            .is_none_or(|(bz, b)| (foot.points > b.points) || (foot.points == b.points && z < *bz));
        if better {
            feet.insert(body, (z, foot));
        }
    }
    let bodies: Vec<usize> = feet.keys().copied().collect();
    feet.retain(|&a, _| !bodies.iter().any(|&b| is_ancestor(model, a, b)));
    Ok(feet.into_values().map(|(_, f)| f).collect())
}

/// One `[[contacts]]` entry of the starter config (`n_feet`: how many feet the robot has).
fn write_foot(s: &mut String, foot: &Foot, n_feet: usize) {
    let _ = writeln!(
        s,
        "\n[[contacts]]\nname = \"{}\"\nframe = \"{}\"",
        foot.link, foot.link
    );
    if let Some(sole) = &foot.sole {
        let corners: Vec<String> = sole
            .corners
            .iter()
            .map(|c| format!("[{:.4}, {:.4}, {:.4}]", c.x, c.y, c.z))
            .collect();
        let _ = writeln!(
            s,
            "kind = \"surface\"\npoints = [{}]   # the bottom of {}: its vertices within {} mm of its lowest, their bounding rectangle along the foot's heading ({:.3} × {:.3} m)",
            corners.join(", "),
            sole.file,
            BOTTOM_TOLERANCE * 1e3,
            sole.size[0],
            sole.size[1]
        );
    } else if foot.points == 0 && n_feet <= 2 {
        // One or two feet without primitive geometry (a humanoid's mesh feet): a point
        // foot cannot balance; a placeholder sole to measure.
        let _ = writeln!(
            s,
            "kind = \"surface\"\nsize = [{:.2}, {:.2}]   # no sphere or box collision geometry{}: a placeholder sole centred on the link origin; measure yours (and use `offset`, `rpy`)",
            PLACEHOLDER_SOLE[0],
            PLACEHOLDER_SOLE[1],
            foot.mesh_note
                .as_ref()
                .map(|n| format!(" and {n}"))
                .unwrap_or_default()
        );
    } else if foot.points >= 3 {
        let _ = writeln!(
            s,
            "kind = \"surface\"\nfrom_collision = true   # {} collision points at the bottom of the link",
            foot.points
        );
    } else {
        let l = foot.lowest;
        let what = match (&foot.mesh_file, foot.points) {
            (_, 1..) => "collision point".to_string(),
            (Some(file), _) => format!("vertex of {file}"),
            (None, _) => "point: its origin (no sphere or box collision geometry)".to_string(),
        };
        let _ = writeln!(
            s,
            "kind = \"point\"\noffset = [{:.6}, {:.6}, {:.6}]   # the link's lowest {what} (link frame)",
            l.x, l.y, l.z
        );
    }
    let _ = writeln!(
        s,
        "friction = 0.8   # μ on the ground; the controller's cones keep friction_margin = 0.2 of it spare"
    );
}

/// The starter config of a URDF (`urdf_key`: the value of its `urdf` key).
pub fn starter_config(
    urdf: &str,
    urdf_key: &str,
    opts: &StarterOptions,
) -> Result<String, ConfigError> {
    let robot = dynamics::parsers::urdf::read(urdf).map_err(|source| ConfigError::Model {
        path: urdf_key.into(),
        source,
    })?;
    let floating = opts
        .floating_base
        .unwrap_or(!robot.links.iter().any(|l| l.name == "world"));
    let model = Model::from_urdf_str(
        urdf,
        BuildOptions {
            floating_base: floating,
        },
    )
    .map_err(|source| ConfigError::Model {
        path: urdf_key.into(),
        source,
    })?;
    let state = match &opts.srdf_state {
        Some((srdf, name)) => Some(srdf_state(srdf, name)?),
        None => None,
    };
    let posture = posture(&model, state.as_ref());
    let mut q = dynamics::neutral(&model);
    for (name, v) in &posture {
        if let Ok(j) = model.joint_id(name) {
            q[model.joints[j].idx_q] = *v;
        }
    }
    let feet = find_feet(&model, &robot, q.as_slice(), &opts.meshes)?;
    let torso = model
        .joints
        .first()
        .map(|j| j.link.clone())
        .unwrap_or_default();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Starter config written by `wbc init` for {urdf_key}: check the feet, the torso frame and\n\
         # the posture, then `wbc balance --urdf {urdf_key} --robot-config THIS.toml`.\n\
         urdf = \"{urdf_key}\"\n\
         floating_base = {floating}      # {}\n\
         torso_frame = \"{torso}\"   # the root link: pushes act here, the orientation task holds it",
        if opts.floating_base.is_some() {
            "as asked"
        } else if floating {
            "the URDF has no `world` link"
        } else {
            "the URDF is fixed to a `world` link"
        }
    );
    if feet.is_empty() {
        let _ = writeln!(s, "# No foot found: add [[contacts]] entries.");
    }
    for foot in &feet {
        write_foot(&mut s, foot, feet.len());
    }
    let _ = writeln!(
        s,
        "\n[posture]   # {}",
        match &opts.srdf_state {
            Some((_, name)) =>
                format!("the SRDF's group_state '{name}' (others 0, clamped into the limits)"),
            None => "zero, clamped into the joint limits".to_string(),
        }
    );
    for (name, v) in &posture {
        let _ = writeln!(s, "{name} = {v}");
    }
    write_derived_gains(&mut s, urdf, urdf_key);
    Ok(s)
}

/// `v` to four significant digits, in plain notation between 10⁻² and 10⁵.
fn four_digits(v: f64) -> String {
    if v != 0.0 && !(1e-2..1e5).contains(&v.abs()) {
        return format!("{v:.3e}");
    }
    let decimals = (3 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.decimals$}")
}

/// The derived gains of the config written so far, as a commented `[gains]` table to edit (written
/// only when the config loads, i.e. it has feet).
fn write_derived_gains(s: &mut String, urdf: &str, urdf_key: &str) {
    let Ok(config) = crate::parse_config(s, urdf_key) else {
        return;
    };
    let Ok(robot) = crate::Robot::from_parts("starter", urdf, config, None) else {
        return;
    };
    let scale = robot.standing_scale();
    let _ = writeln!(
        s,
        "\n# The gains, each one derived from the robot (m = {:.1} kg, CoM {:.3} m above the feet,\n\
         # ω = {:.2} 1/s; formulas in the `robots::gains` docs). Uncomment a key to override it.\n\
         # [gains]",
        scale.mass,
        scale.com_height,
        scale.omega()
    );
    for (key, v) in robot.gains().entries() {
        let _ = writeln!(s, "# {key} = {}", four_digits(v));
    }
    if let Some(l) = robot.step_limits() {
        let g = l.geometry;
        let _ = writeln!(
            s,
            "\n# The step limits, derived from the legs (reach {:.3} m from under the hips, feet {:.3} m\n\
             # apart, soles {:.3} m wide; `robots::stepping`). A `[stepping]` table makes `step` the\n\
             # default strategy of `wbc balance` and `wbc push-sweep`. Uncomment a key to override it.\n\
             # [stepping]",
            g.leg_reach, g.standing_width, g.sole_width
        );
        for (key, v) in l.entries() {
            let _ = writeln!(s, "# {key} = {}", four_digits(v));
        }
        let _ = writeln!(s, "# feet = [\"{}\", \"{}\"]", l.feet[0], l.feet[1]);
    }
}

#[cfg(test)]
mod tests {
    use super::srdf_state;

    #[test]
    fn an_srdf_state_skips_the_multi_valued_root_joint_and_rejects_junk() {
        let srdf = r#"<robot><group_state name="standing" group="all">
            <joint name="root_joint" value="0. 0. 0.335 0. 0. 0. 1." />
            <joint name="FL_thigh_joint" value="0.8" />
            <joint name="FL_calf_joint" value="-1.6"/>
        </group_state></robot>"#;
        let v = srdf_state(srdf, "standing").unwrap();
        assert_eq!(v.len(), 2);
        assert_eq!(v["FL_thigh_joint"], 0.8);
        assert_eq!(v["FL_calf_joint"], -1.6);
        let junk = srdf.replace("0.8", "fast");
        assert!(srdf_state(&junk, "standing").is_err());
        assert!(srdf_state(srdf, "sitting").is_err());
    }
}
