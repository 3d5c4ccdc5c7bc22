//! Shared helpers of the dynamics tests: a generator of random kinematic trees written as URDF
//! (so that the parser is exercised too).
#![allow(dead_code)]

use std::fmt::Write;

/// One link of a random tree.
#[derive(Clone, Debug)]
pub struct RandomLink {
    /// Index of the parent link (< own index).
    pub parent: usize,
    /// 0 revolute, 1 continuous, 2 prismatic, 3 fixed.
    pub joint_type: u8,
    /// Joint axis (any non-zero direction).
    pub axis: [f64; 3],
    /// Joint origin xyz.
    pub xyz: [f64; 3],
    /// Joint origin rpy.
    pub rpy: [f64; 3],
    /// Link mass (> 0).
    pub mass: f64,
    /// Second moments of the mass distribution along the principal axes (> 0); the inertia
    /// `diag(sy+sz, sx+sz, sx+sy)` then satisfies the triangle inequality.
    pub second_moments: [f64; 3],
    /// Rotation (rpy) of the principal axes.
    pub inertia_rpy: [f64; 3],
    /// Centre of mass.
    pub com: [f64; 3],
}

/// Writes a random tree as URDF. Link 0 is the root; joint k connects `links[k].parent` to link k.
pub fn random_tree_urdf(links: &[RandomLink]) -> String {
    let mut s = String::from("<robot name=\"random\">\n");
    for (k, l) in links.iter().enumerate() {
        let [sx, sy, sz] = l.second_moments;
        let _ = writeln!(
            s,
            "<link name=\"l{k}\"><inertial><origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/><mass value=\"{}\"/>\
             <inertia ixx=\"{}\" ixy=\"0\" ixz=\"0\" iyy=\"{}\" iyz=\"0\" izz=\"{}\"/></inertial></link>",
            l.com[0], l.com[1], l.com[2], l.inertia_rpy[0], l.inertia_rpy[1], l.inertia_rpy[2], l.mass,
            sy + sz, sx + sz, sx + sy
        );
        if k > 0 {
            let ty = ["revolute", "continuous", "prismatic", "fixed"][l.joint_type as usize % 4];
            let _ = writeln!(
                s,
                "<joint name=\"j{k}\" type=\"{ty}\"><parent link=\"l{}\"/><child link=\"l{k}\"/>\
                 <origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/><axis xyz=\"{} {} {}\"/>\
                 <limit lower=\"-2\" upper=\"2\" effort=\"50\" velocity=\"5\"/></joint>",
                l.parent,
                l.xyz[0],
                l.xyz[1],
                l.xyz[2],
                l.rpy[0],
                l.rpy[1],
                l.rpy[2],
                l.axis[0],
                l.axis[1],
                l.axis[2]
            );
        }
    }
    s.push_str("</robot>\n");
    s
}

/// proptest strategies for random trees.
pub mod strategies {
    use super::RandomLink;
    use proptest::prelude::*;

    fn v3(r: f64) -> impl Strategy<Value = [f64; 3]> {
        [-r..r, -r..r, -r..r]
    }

    fn axis() -> impl Strategy<Value = [f64; 3]> {
        v3(1.0).prop_filter("non-zero axis", |a| {
            a.iter().map(|x| x * x).sum::<f64>() > 0.05
        })
    }

    /// A random link whose parent is among the first `k` links.
    pub fn link(k: usize) -> impl Strategy<Value = RandomLink> {
        (
            0..k,
            0u8..4,
            axis(),
            v3(0.4),
            v3(3.2),
            0.1f64..5.0,
            [0.001f64..0.2, 0.001f64..0.2, 0.001f64..0.2],
            v3(3.2),
            v3(0.2),
        )
            .prop_map(
                |(parent, joint_type, axis, xyz, rpy, mass, second_moments, inertia_rpy, com)| {
                    RandomLink {
                        parent,
                        joint_type,
                        axis,
                        xyz,
                        rpy,
                        mass,
                        second_moments,
                        inertia_rpy,
                        com,
                    }
                },
            )
    }

    /// A random tree of 2 to `max` links (the root first); depth and branching follow from the
    /// random parents.
    pub fn tree(max: usize) -> impl Strategy<Value = Vec<RandomLink>> {
        (2..=max).prop_flat_map(|n| {
            let links: Vec<_> = (0..n).map(|k| link(k.max(1)).boxed()).collect();
            links
        })
    }
}
