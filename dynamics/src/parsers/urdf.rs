//! URDF → [`Model`] with `urdf-rs` (Pinocchio's `parsers/urdf`), and the diagnostics a user should
//! see about a file that parses (mimic joints, massless moving bodies).
//!
//! Joint order is depth-first from the root link (the one link that is no joint's child), a link's
//! child joints taken in ascending byte order of their names; fixed joints are merged into their
//! parent body; every URDF link and joint is kept as a named frame.

use crate::error::{Error, Result};
use crate::joint::JointKind;
use crate::model::{finish, push_frame, BuildOptions, FrameKind, JointModel, Model};
use crate::spatial::{rpy_to_matrix, Inertia, Se3};
use nalgebra::{Matrix3, Vector3};
use std::collections::HashMap;

/// A parsed URDF: the model and the notes on it.
#[derive(Clone, Debug)]
pub struct ParsedUrdf {
    /// The model.
    pub model: Model,
    /// Notes on a file that parsed (mimic joints treated as independent dofs, massless leaf
    /// bodies), for `wbc info`.
    pub diagnostics: Vec<String>,
}

/// Reads a URDF file into a model and its diagnostics.
pub fn parse_file(path: impl AsRef<std::path::Path>, options: BuildOptions) -> Result<ParsedUrdf> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
        path: path.display().to_string(),
        reason: e.to_string(),
    })?;
    parse(&text, options)
}

/// Parses URDF text into a model and its diagnostics.
pub fn parse(text: &str, options: BuildOptions) -> Result<ParsedUrdf> {
    build(&read(text)?, options)
}

/// Reads URDF text with `urdf-rs`, the one place every crate does: a `<texture>` without a
/// `filename` (which urdfdom, and so Pinocchio, accepts: iCub's URDF has 56) is dropped first,
/// since urdf-rs rejects it and a texture is nothing to dynamics or to the recorder's colours; a
/// panic of the XML parser is an error.
pub fn read(text: &str) -> Result<urdf_rs::Robot> {
    let text = without_empty_textures(text);
    std::panic::catch_unwind(|| urdf_rs::read_from_string(&text))
        .map_err(|_| Error::Parse("the XML parser panicked".into()))?
        .map_err(|e| Error::Parse(e.to_string()))
}

/// `text` without its `<texture …/>` (or `<texture …>…</texture>`) elements that name no
/// `filename`.
fn without_empty_textures(text: &str) -> std::borrow::Cow<'_, str> {
    if !text.contains("<texture") {
        return std::borrow::Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(start) = rest.find("<texture") {
        out.push_str(&rest[..start]);
        let after = &rest[start..];
        let Some(close) = after.find('>') else {
            out.push_str(after);
            return std::borrow::Cow::Owned(out);
        };
        let tag = &after[..=close];
        let end = if tag.ends_with("/>") {
            close + 1
        } else {
            after
                .find("</texture>")
                .map_or(close + 1, |e| e + "</texture>".len())
        };
        if tag.contains("filename") {
            out.push_str(&after[..end]);
        }
        rest = &after[end..];
    }
    out.push_str(rest);
    std::borrow::Cow::Owned(out)
}

fn vec3(v: &urdf_rs::Vec3) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

fn pose(p: &urdf_rs::Pose) -> Se3 {
    Se3::new(rpy_to_matrix(&vec3(&p.rpy)), vec3(&p.xyz))
}

fn finite_pose(p: &urdf_rs::Pose) -> bool {
    p.xyz.iter().chain(p.rpy.iter()).all(|x| x.is_finite())
}

fn link_inertia(link: &urdf_rs::Link) -> Result<Inertia> {
    let i = &link.inertial;
    let mass = i.mass.value;
    if !mass.is_finite() || mass < 0.0 {
        return Err(Error::InvalidMass {
            link: link.name.clone(),
            mass,
        });
    }
    let t = &i.inertia;
    let rot = Matrix3::new(
        t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
    );
    if !rot.iter().all(|x| x.is_finite()) || !finite_pose(&i.origin) {
        return Err(Error::InvalidInertia {
            link: link.name.clone(),
            reason: "non-finite value",
        });
    }
    // Negative eigenvalues are rejected beyond rounding: 1e-9 of the tensor's scale, and at least
    // of the link's mass at a millimetre (`m · 10⁻⁶ m²`), so that a point mass written with a
    // rounding-level product of inertia (iCub's ankles: all zeros but ixz = 1.4e-20) is a point
    // mass.
    let eig = rot.symmetric_eigenvalues();
    let scale = eig.amax().max(mass * 1e-6).max(1e-300);
    if eig.min() < -1e-9 * scale {
        return Err(Error::InvalidInertia {
            link: link.name.clone(),
            reason: "not positive semi-definite",
        });
    }
    let origin = pose(&i.origin);
    Ok(Inertia::new(
        mass,
        origin.translation,
        origin.rotation * rot * origin.rotation.transpose(),
    ))
}

struct Builder<'a> {
    robot: &'a urdf_rs::Robot,
    links: HashMap<&'a str, usize>,
    children: HashMap<&'a str, Vec<usize>>,
    model: Model,
    diagnostics: Vec<String>,
}

/// The tree of a URDF: links by name, each link's parent joint, each link's child joints in
/// ascending byte order of their names.
struct Tree<'a> {
    links: HashMap<&'a str, usize>,
    parent_joint: HashMap<&'a str, usize>,
    children: HashMap<&'a str, Vec<usize>>,
}

/// Indexes the tree, rejecting duplicate names, joints naming missing links and links with
/// several parents.
fn index_tree(robot: &urdf_rs::Robot) -> Result<Tree<'_>> {
    let mut links = HashMap::new();
    for (k, l) in robot.links.iter().enumerate() {
        if links.insert(l.name.as_str(), k).is_some() {
            return Err(Error::DuplicateName {
                kind: "link",
                name: l.name.clone(),
            });
        }
    }
    let mut joint_names = HashMap::new();
    let mut parent_joint: HashMap<&str, usize> = HashMap::new();
    let mut children: HashMap<&str, Vec<usize>> = HashMap::new();
    for (k, j) in robot.joints.iter().enumerate() {
        if joint_names.insert(j.name.as_str(), k).is_some() {
            return Err(Error::DuplicateName {
                kind: "joint",
                name: j.name.clone(),
            });
        }
        for (role, link) in [("parent", &j.parent.link), ("child", &j.child.link)] {
            if !links.contains_key(link.as_str()) {
                return Err(Error::MissingLink {
                    joint: j.name.clone(),
                    role,
                    link: link.clone(),
                });
            }
        }
        if let Some(&other) = parent_joint.get(j.child.link.as_str()) {
            return Err(Error::SeveralParents {
                link: j.child.link.clone(),
                first: robot.joints[other].name.clone(),
                second: j.name.clone(),
            });
        }
        parent_joint.insert(j.child.link.as_str(), k);
        children.entry(j.parent.link.as_str()).or_default().push(k);
    }
    for list in children.values_mut() {
        list.sort_by(|&a, &b| {
            robot.joints[a]
                .name
                .as_bytes()
                .cmp(robot.joints[b].name.as_bytes())
        });
    }
    Ok(Tree {
        links,
        parent_joint,
        children,
    })
}

/// The one link that is no joint's child.
fn find_root<'a>(robot: &'a urdf_rs::Robot, tree: &Tree<'a>) -> Result<&'a str> {
    let roots: Vec<&str> = robot
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|n| !tree.parent_joint.contains_key(n))
        .collect();
    match roots.as_slice() {
        [] => Err(Error::Cycle(robot.links[0].name.clone())),
        [r] => Ok(*r),
        many => Err(Error::SeveralRoots(
            many.iter().map(|s| s.to_string()).collect(),
        )),
    }
}

fn build(robot: &urdf_rs::Robot, options: BuildOptions) -> Result<ParsedUrdf> {
    if robot.links.is_empty() {
        return Err(Error::NoLinks);
    }
    let tree = index_tree(robot)?;
    let root = find_root(robot, &tree)?;
    let mut b = Builder {
        robot,
        links: tree.links,
        children: tree.children,
        model: Model {
            name: robot.name.clone(),
            gravity: Vector3::new(0.0, 0.0, -9.81),
            nq: 0,
            nv: 0,
            joints: Vec::new(),
            frames: Vec::new(),
            root_link: root.to_string(),
            world_inertia: Inertia::zero(),
            dof_joint: Vec::new(),
            dof_parent: Vec::new(),
            supports: Vec::new(),
            frame_index: HashMap::new(),
        },
        diagnostics: Vec::new(),
    };
    let root_body = if options.floating_base {
        let ff = JointKind::FreeFlyer;
        b.add_joint("root_joint", root, ff, None, Se3::identity(), None)?;
        Some(0)
    } else {
        None
    };
    b.visit(root, root_body)?;
    check_reached(robot, &b.model)?;
    let (mut model, mut diagnostics) = (b.model, b.diagnostics);
    finish(&mut model);
    for (i, j) in model.joints.iter().enumerate() {
        if j.inertia.mass <= 0.0 && !model.joints.iter().any(|c| c.parent == Some(i)) {
            diagnostics.push(format!(
                "joint '{}' moves a massless leaf body: M is singular and ABA undefined for it",
                j.name
            ));
        }
    }
    Ok(ParsedUrdf { model, diagnostics })
}

/// Every link was reached from the root; otherwise the unreached ones form a cycle.
fn check_reached(robot: &urdf_rs::Robot, model: &Model) -> Result<()> {
    let reached: std::collections::HashSet<&str> = model
        .frames
        .iter()
        .filter(|f| f.kind == FrameKind::Link)
        .map(|f| f.name.as_str())
        .collect();
    match robot
        .links
        .iter()
        .find(|l| !reached.contains(l.name.as_str()))
    {
        Some(missing) => Err(Error::Cycle(missing.name.clone())),
        None => Ok(()),
    }
}

impl<'a> Builder<'a> {
    fn add_joint(
        &mut self,
        name: &str,
        link: &str,
        kind: JointKind,
        parent: Option<usize>,
        placement: Se3,
        urdf: Option<&urdf_rs::Joint>,
    ) -> Result<usize> {
        let m = &mut self.model;
        let (mut lower, mut upper, mut velocity_limit, mut effort_limit) = (
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::INFINITY,
            f64::INFINITY,
        );
        let mut mimic = false;
        if let Some(j) = urdf {
            let l = &j.limit;
            if [l.lower, l.upper, l.effort, l.velocity]
                .iter()
                .any(|x| x.is_nan())
            {
                return Err(Error::NonFiniteJoint {
                    joint: j.name.clone(),
                    field: "limit",
                });
            }
            if j.joint_type != urdf_rs::JointType::Continuous && (l.lower != 0.0 || l.upper != 0.0)
            {
                lower = l.lower;
                upper = l.upper;
            }
            if l.velocity > 0.0 {
                velocity_limit = l.velocity;
            }
            if l.effort > 0.0 {
                effort_limit = l.effort;
            }
            if lower > upper {
                return Err(Error::InvalidLimits {
                    joint: j.name.clone(),
                    lower,
                    upper,
                });
            }
            if j.mimic.is_some() {
                mimic = true;
                self.diagnostics.push(format!(
                    "joint '{}' has a <mimic> tag: treated as an independent dof",
                    j.name
                ));
            }
        }
        let idx = m.joints.len();
        m.joints.push(JointModel {
            name: name.to_string(),
            link: link.to_string(),
            kind,
            parent,
            placement,
            inertia: Inertia::zero(),
            idx_q: m.nq,
            idx_v: m.nv,
            lower,
            upper,
            velocity_limit,
            effort_limit,
            mimic,
            armature: 0.0,
        });
        m.nq += kind.nq();
        m.nv += kind.nv();
        push_frame(m, name, FrameKind::Joint, Some(idx), Se3::identity());
        Ok(idx)
    }

    /// Depth-first, pre-order visit of the tree from `root`, rigidly attached to `root_body`.
    fn visit(&mut self, root: &'a str, root_body: Option<usize>) -> Result<()> {
        // An explicit stack, so that very deep trees cannot overflow the call stack. A joint is
        // numbered when its child link is popped, which is pre-order: Pinocchio's numbering.
        let mut stack: Vec<(&'a str, Attach)> = vec![(
            root,
            Attach::Rigid {
                body: root_body,
                placement: Se3::identity(),
                joint: None,
            },
        )];
        while let Some((link_name, attach)) = stack.pop() {
            let (body, placement) = match attach {
                Attach::Rigid {
                    body,
                    placement,
                    joint,
                } => {
                    if let Some(k) = joint {
                        let name = &self.robot.joints[k].name;
                        push_frame(&mut self.model, name, FrameKind::Joint, body, placement);
                    }
                    (body, placement)
                }
                Attach::Moving {
                    joint,
                    kind,
                    parent,
                    placement,
                } => {
                    let j = &self.robot.joints[joint];
                    let idx =
                        self.add_joint(&j.name, link_name, kind, parent, placement, Some(j))?;
                    (Some(idx), Se3::identity())
                }
            };
            let link = &self.robot.links[self.links[link_name]];
            let inertia = link_inertia(link)?.transformed(&placement);
            match body {
                Some(bi) => {
                    let j = &mut self.model.joints[bi];
                    j.inertia = j.inertia.add(&inertia);
                }
                None => self.model.world_inertia = self.model.world_inertia.add(&inertia),
            }
            push_frame(&mut self.model, link_name, FrameKind::Link, body, placement);
            let Some(kids) = self.children.get(link_name) else {
                continue;
            };
            for &k in kids.iter().rev() {
                let j = &self.robot.joints[k];
                if !finite_pose(&j.origin) {
                    return Err(Error::NonFiniteJoint {
                        joint: j.name.clone(),
                        field: "origin",
                    });
                }
                let attach = child_attach(j, k, body, placement * pose(&j.origin))?;
                let child = j.child.link.as_str();
                stack.push((child, attach));
            }
        }
        Ok(())
    }
}

/// How the child link of URDF joint `k` (`j`) hangs on `body`, at `jp` in it.
fn child_attach(j: &urdf_rs::Joint, k: usize, body: Option<usize>, jp: Se3) -> Result<Attach> {
    use urdf_rs::JointType as T;
    match j.joint_type {
        T::Fixed => Ok(Attach::Rigid {
            body,
            placement: jp,
            joint: Some(k),
        }),
        T::Revolute | T::Continuous | T::Prismatic => {
            let a = vec3(&j.axis.xyz);
            let n = a.norm();
            if !n.is_finite() || n < 1e-12 {
                return Err(Error::InvalidAxis {
                    joint: j.name.clone(),
                    axis: j.axis.xyz.0,
                });
            }
            let axis = a / n;
            let kind = if j.joint_type == T::Prismatic {
                JointKind::Prismatic { axis }
            } else {
                JointKind::Revolute { axis }
            };
            Ok(Attach::Moving {
                joint: k,
                kind,
                parent: body,
                placement: jp,
            })
        }
        ref other => Err(Error::UnsupportedJoint {
            joint: j.name.clone(),
            kind: format!("{other:?}").to_lowercase(),
        }),
    }
}

/// How a link hangs on the tree during the visit.
enum Attach {
    /// Rigidly on `body` (the root, or through the fixed URDF joint `joint`).
    Rigid {
        body: Option<usize>,
        placement: Se3,
        joint: Option<usize>,
    },
    /// Through a moving URDF joint, still to be numbered.
    Moving {
        joint: usize,
        kind: JointKind,
        parent: Option<usize>,
        placement: Se3,
    },
}
