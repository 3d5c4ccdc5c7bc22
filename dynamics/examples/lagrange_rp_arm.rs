//! The course's revolute + prismatic arm: M, G, the Christoffel matrices B and C and V = B[q̇q̇] + C[q̇²]
//! from the energy-based formulation, beside CRBA and RNEA and the closed forms of the notes.
//!
//! `cargo run --release -p dynamics --example lagrange_rp_arm`

use dynamics::lagrange::{self, Christoffel};
use dynamics::{BuildOptions, Data, Model};
use nalgebra::Vector3;

fn main() -> Result<(), dynamics::Error> {
    let mut model = Model::from_urdf_str(
        include_str!("../../robots/arms/rp_arm.urdf"),
        BuildOptions::default(),
    )?;
    model.gravity = Vector3::new(0.0, -9.81, 0.0);
    let (m1, l1, i1, m2, i2) = (2.0, 0.5, 0.1, 1.5, 0.05);
    let mut data = Data::new(&model);
    let (q, qd) = ([0.7, 0.8], [1.2, -0.4]);
    let d2 = q[1];
    let ml = lagrange::mass_matrix(&model, &mut data, &q)?;
    dynamics::crba(&model, &mut data, &q)?;
    println!(
        "M (Lagrange) = {ml}M (CRBA) = {}closed form m11 = {:.6}, m22 = {m2}",
        data.mass_matrix,
        m1 * l1 * l1 + i1 + m2 * d2 * d2 + i2
    );
    let g = lagrange::gravity_vector(&model, &mut data, &q)?;
    println!(
        "G (Lagrange) = {:?}; closed form [{:.6}, {:.6}]",
        g.as_slice(),
        (m1 * l1 + m2 * d2) * 9.81 * q[0].cos(),
        m2 * 9.81 * q[0].sin()
    );
    let ch = Christoffel::compute(&model, &mut data, &q)?;
    println!(
        "B = {} (closed form [2 m2 d2, 0] = [{:.4}, 0])",
        ch.coriolis_b(),
        2.0 * m2 * d2
    );
    println!(
        "C = {} (closed form [[0, 0], [−m2 d2, 0]] = {:.4})",
        ch.centrifugal_c(),
        -m2 * d2
    );
    dynamics::nonlinear_effects(&model, &mut data, &q, &qd)?;
    let nle = data.nle.clone();
    dynamics::compute_generalized_gravity(&model, &mut data, &q)?;
    println!(
        "V (Christoffel) = {:?}; V (RNEA) = {:?}",
        ch.v(&qd).as_slice(),
        (&nle - &data.gravity).as_slice()
    );
    Ok(())
}
