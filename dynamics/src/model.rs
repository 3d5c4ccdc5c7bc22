//! The immutable kinematic tree (Pinocchio's `Model`); built from URDF by [`crate::parsers::urdf`].
//!
//! Joint order is depth-first from the root link, a link's child joints taken in ascending byte
//! order of their names (Pinocchio's order). Fixed joints are merged into their parent body; every
//! URDF link and joint is kept as a named [`Frame`]. With a free-flyer root the first joint is the
//! 6-DoF `root_joint` and `q = [x, y, z, qx, qy, qz, qw, joints…]`.

use crate::error::{Error, Result};
use crate::joint::JointKind;
use crate::spatial::{Inertia, Se3};
use nalgebra::Vector3;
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
    /// Rotor inertia reflected through the gear, `I_r n²` (kg·m² or kg), added to the joint's
    /// diagonal of M (Pinocchio's `model.armature`; 0 from URDF, which cannot state it): CRBA adds
    /// it to `M_ii`, RNEA adds `armature · q̈_i`, ABA adds it to `D_i = Sᵀ Iᴬ S`. The free-flyer has
    /// none.
    pub armature: f64,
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
    pub(crate) frame_index: HashMap<String, usize>,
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
        crate::parsers::urdf::parse_file(path, BuildOptions { floating_base })
            .map(|parsed| parsed.model)
    }

    /// Builds the model from URDF text (see [`crate::parsers::urdf`]): validates the tree (one
    /// root, no cycle, links present, supported joint types, finite numbers, physical inertias),
    /// orders joints as Pinocchio does and merges fixed joints.
    pub fn from_urdf_str(text: &str, options: BuildOptions) -> Result<Model> {
        crate::parsers::urdf::parse(text, options).map(|parsed| parsed.model)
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

    /// Actuated joint `i` (0-based over τ, i.e. dof `actuated_offset() + i`).
    pub fn actuated_joint(&self, i: usize) -> &JointModel {
        &self.joints[self.dof_joint[self.actuated_offset() + i]]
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

/// Appends a frame; the first frame of a name keeps it in the name index.
pub(crate) fn push_frame(
    m: &mut Model,
    name: &str,
    kind: FrameKind,
    parent: Option<usize>,
    placement: Se3,
) {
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

/// Fills the dof maps and supports from the joints (after the last joint is added).
pub(crate) fn finish(m: &mut Model) {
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
    }
}
