//! The immutable kinematic tree (Pinocchio's `Model`), built from URDF with `urdf-rs`.
//!
//! Joint order is depth-first from the root link, a link's child joints taken in ascending byte
//! order of their names (Pinocchio's order). Fixed joints are merged into their parent body; every
//! URDF link and joint is kept as a named [`Frame`]. With a free-flyer root the first joint is the
//! 6-DoF `root_joint` and `q = [x, y, z, qx, qy, qz, qw, joints…]`.

use crate::error::{Error, Result};
use crate::joint::JointKind;
use crate::spatial::{rpy_to_matrix, Inertia, Se3};
use nalgebra::{Matrix3, Vector3};
use std::collections::HashMap;

/// One moving joint and the body it carries (index `i` in `Model::joints`).
#[derive(Clone, Debug)]
pub struct JointModel {
    /// Joint name (`root_joint` for the free-flyer).
    pub name: String,
    /// Name of the URDF link that is the joint's child (the body's first link).
    pub link: String,
    /// The motion the joint allows.
    pub kind: JointKind,
    /// Parent joint (body) index, `None` for a joint attached to the world.
    pub parent: Option<usize>,
    /// Placement of the joint frame in the parent body frame (or in the world).
    pub placement: Se3,
    /// Spatial inertia of the body, fixed children merged, in the joint frame.
    pub inertia: Inertia,
    /// First index in q.
    pub idx_q: usize,
    /// First index in v.
    pub idx_v: usize,
    /// Lower position limit (−∞ when none; free-flyer: −∞).
    pub lower: f64,
    /// Upper position limit (+∞ when none).
    pub upper: f64,
    /// Velocity limit (+∞ when none).
    pub velocity_limit: f64,
    /// Effort limit (+∞ when none).
    pub effort_limit: f64,
    /// The URDF had a `<mimic>` tag: modelled as an independent DoF.
    pub mimic: bool,
}

/// What a frame stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameKind {
    /// A URDF link's frame.
    Link,
    /// A URDF joint's frame (fixed or moving; the child link's origin).
    Joint,
    /// Added by the user (for example a contact point).
    Operational,
}

/// A named frame rigidly attached to a body (or to the world).
#[derive(Clone, Debug)]
pub struct Frame {
    /// Frame name.
    pub name: String,
    /// Link, joint or operational frame.
    pub kind: FrameKind,
    /// The body (joint index) it is attached to, `None` for the world.
    pub parent: Option<usize>,
    /// Placement in the parent body frame.
    pub placement: Se3,
}

/// The rigid-body model.
#[derive(Clone, Debug)]
pub struct Model {
    /// Robot name from the URDF.
    pub name: String,
    /// Gravity acceleration in the world frame (default `[0, 0, −9.81]`).
    pub gravity: Vector3<f64>,
    /// Configuration dimension.
    pub nq: usize,
    /// Tangent dimension.
    pub nv: usize,
    /// The moving joints in depth-first order; `parent < index` always.
    pub joints: Vec<JointModel>,
    /// All frames.
    pub frames: Vec<Frame>,
    /// Name of the root link.
    pub root_link: String,
    /// Inertia rigidly attached to the world (a fixed-base robot's root link); not in the dynamics.
    pub world_inertia: Inertia,
    /// For each dof, the joint that owns it.
    pub dof_joint: Vec<usize>,
    /// For each dof, the previous dof on the path to the root (`None` at a root): the sparsity of M.
    pub dof_parent: Vec<Option<usize>>,
    /// For each joint, the dofs of it and of all its ancestors, ascending (root first).
    pub supports: Vec<Vec<usize>>,
    /// Notes on the URDF for `wbc info` (mimic joints, massless moving bodies, …).
    pub warnings: Vec<String>,
    frame_index: HashMap<String, usize>,
}

/// Options of [`Model::from_urdf_str`].
#[derive(Clone, Copy, Debug, Default)]
pub struct BuildOptions {
    /// Put a 6-DoF free-flyer joint between the world and the root link.
    pub floating_base: bool,
}

impl Model {
    /// Reads a URDF file. See [`Model::from_urdf_str`].
    pub fn from_urdf_file(path: impl AsRef<std::path::Path>, floating_base: bool) -> Result<Model> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        Model::from_urdf_str(&text, BuildOptions { floating_base })
    }

    /// Builds the model from URDF text: validates the tree (one root, no cycle, links present,
    /// supported joint types, finite numbers, physical inertias), orders joints as Pinocchio does and
    /// merges fixed joints.
    pub fn from_urdf_str(text: &str, options: BuildOptions) -> Result<Model> {
        let robot = std::panic::catch_unwind(|| urdf_rs::read_from_string(text))
            .map_err(|_| Error::Parse("the XML parser panicked".into()))?
            .map_err(|e| Error::Parse(e.to_string()))?;
        build(&robot, options)
    }

    /// Number of moving joints (bodies).
    pub fn njoints(&self) -> usize {
        self.joints.len()
    }

    /// Whether the first joint is a free-flyer.
    pub fn has_free_flyer(&self) -> bool {
        matches!(
            self.joints.first().map(|j| j.kind),
            Some(JointKind::FreeFlyer)
        )
    }

    /// Number of actuated dofs (nv minus the free-flyer's 6).
    pub fn n_actuated(&self) -> usize {
        if self.has_free_flyer() {
            self.nv - 6
        } else {
            self.nv
        }
    }

    /// First actuated dof index in v (6 with a free-flyer, else 0).
    pub fn actuated_offset(&self) -> usize {
        self.nv - self.n_actuated()
    }

    /// Index of a frame by name (links and joints share the namespace; a link and its parent joint
    /// have the same placement, so either match gives the same frame).
    pub fn frame_id(&self, name: &str) -> Result<usize> {
        self.frame_index
            .get(name)
            .copied()
            .ok_or_else(|| Error::UnknownFrame(name.to_string()))
    }

    /// Index of a moving joint by name.
    pub fn joint_id(&self, name: &str) -> Result<usize> {
        self.joints
            .iter()
            .position(|j| j.name == name)
            .ok_or_else(|| Error::UnknownJoint(name.to_string()))
    }

    /// Adds an operational frame at `placement` relative to an existing frame; returns its index.
    pub fn add_frame(&mut self, name: &str, relative_to: usize, placement: Se3) -> Result<usize> {
        if self.frame_index.contains_key(name) {
            return Err(Error::DuplicateName {
                kind: "frame",
                name: name.to_string(),
            });
        }
        let base = self
            .frames
            .get(relative_to)
            .ok_or_else(|| Error::UnknownFrame(name.into()))?;
        let frame = Frame {
            name: name.to_string(),
            kind: FrameKind::Operational,
            parent: base.parent,
            placement: base.placement * placement,
        };
        self.frames.push(frame);
        self.frame_index
            .insert(name.to_string(), self.frames.len() - 1);
        Ok(self.frames.len() - 1)
    }

    /// Total mass of the moving bodies (kg).
    pub fn total_mass(&self) -> f64 {
        self.joints.iter().map(|j| j.inertia.mass).sum()
    }

    /// Whether joint `ancestor` is `j` or on the path from `j` to the root.
    pub fn is_ancestor(&self, ancestor: usize, mut j: usize) -> bool {
        loop {
            if j == ancestor {
                return true;
            }
            match self.joints[j].parent {
                Some(p) => j = p,
                None => return false,
            }
        }
    }

    /// Names of the actuated joints, in v order.
    pub fn actuated_joint_names(&self) -> Vec<&str> {
        self.joints
            .iter()
            .filter(|j| !matches!(j.kind, JointKind::FreeFlyer))
            .map(|j| j.name.as_str())
            .collect()
    }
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
    let eig = rot.symmetric_eigenvalues();
    let scale = eig.amax().max(1e-300);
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
}

fn build(robot: &urdf_rs::Robot, options: BuildOptions) -> Result<Model> {
    if robot.links.is_empty() {
        return Err(Error::NoLinks);
    }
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
    let roots: Vec<&str> = robot
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|n| !parent_joint.contains_key(n))
        .collect();
    let root = match roots.as_slice() {
        [] => return Err(Error::Cycle(robot.links[0].name.clone())),
        [r] => *r,
        many => {
            return Err(Error::SeveralRoots(
                many.iter().map(|s| s.to_string()).collect(),
            ))
        }
    };
    let mut b = Builder {
        robot,
        links,
        children,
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
            warnings: Vec::new(),
            frame_index: HashMap::new(),
        },
    };
    let root_body = if options.floating_base {
        b.add_joint(
            "root_joint",
            root,
            JointKind::FreeFlyer,
            None,
            Se3::identity(),
            None,
        )?;
        Some(0)
    } else {
        None
    };
    b.visit(root, root_body)?;
    let visited = b
        .model
        .frames
        .iter()
        .filter(|f| f.kind == FrameKind::Link)
        .count();
    if visited < robot.links.len() {
        let reached: std::collections::HashSet<&str> = b
            .model
            .frames
            .iter()
            .filter(|f| f.kind == FrameKind::Link)
            .map(|f| f.name.as_str())
            .collect();
        let missing = robot
            .links
            .iter()
            .find(|l| !reached.contains(l.name.as_str()))
            .expect("one missing");
        return Err(Error::Cycle(missing.name.clone()));
    }
    let mut model = b.model;
    finish(&mut model);
    Ok(model)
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
                m.warnings.push(format!(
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
                let jp = placement * pose(&j.origin);
                let child = j.child.link.as_str();
                use urdf_rs::JointType as T;
                let attach = match j.joint_type {
                    T::Fixed => Attach::Rigid {
                        body,
                        placement: jp,
                        joint: Some(k),
                    },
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
                        Attach::Moving {
                            joint: k,
                            kind,
                            parent: body,
                            placement: jp,
                        }
                    }
                    ref other => {
                        return Err(Error::UnsupportedJoint {
                            joint: j.name.clone(),
                            kind: format!("{other:?}").to_lowercase(),
                        })
                    }
                };
                stack.push((child, attach));
            }
        }
        Ok(())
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

fn push_frame(m: &mut Model, name: &str, kind: FrameKind, parent: Option<usize>, placement: Se3) {
    m.frames.push(Frame {
        name: name.to_string(),
        kind,
        parent,
        placement,
    });
    m.frame_index
        .entry(name.to_string())
        .or_insert(m.frames.len() - 1);
}

fn finish(m: &mut Model) {
    m.dof_joint = vec![0; m.nv];
    m.dof_parent = vec![None; m.nv];
    m.supports = Vec::with_capacity(m.joints.len());
    for (i, j) in m.joints.iter().enumerate() {
        let mut support = match j.parent {
            Some(p) => m.supports[p].clone(),
            None => Vec::new(),
        };
        let last_parent_dof = support.last().copied();
        for k in 0..j.kind.nv() {
            let dof = j.idx_v + k;
            m.dof_joint[dof] = i;
            m.dof_parent[dof] = if k == 0 {
                last_parent_dof
            } else {
                Some(dof - 1)
            };
            support.push(dof);
        }
        m.supports.push(support);
        if j.inertia.mass <= 0.0 && !m.joints.iter().any(|c| c.parent == Some(i)) {
            m.warnings.push(format!(
                "joint '{}' moves a massless leaf body: M is singular and ABA undefined for it",
                j.name
            ));
        }
    }
}
