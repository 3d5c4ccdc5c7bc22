"""Rigid-body dynamics with Pinocchio's names and conventions.

``model = Model.from_urdf(path, free_flyer=True)``, ``data = model.data()``, then the algorithms
fill ``data`` and return their main result: ``rnea`` -> tau, ``crba`` -> M, ``aba`` -> ddq,
``nle`` -> h(q, v). Frames are given by name or index; Jacobians take ``reference`` "local",
"world" or "local_world_aligned" (the default).
"""

from ._wbc import (
    Data,
    Model,
    aba,
    center_of_mass,
    compute_all_terms,
    compute_coriolis_matrix,
    compute_frame_jacobian,
    compute_generalized_gravity,
    compute_joint_jacobians,
    crba,
    ellipsoids,
    estimate_contact_wrench,
    forward_kinematics,
    frame_placement,
    get_frame_jacobian,
    is_singular,
    jacobian_center_of_mass,
    kinetic_energy,
    nle,
    potential_energy,
    rnea,
    torques_for_wrench,
    wrench_from_torques,
)

__all__ = [
    "Data",
    "Model",
    "aba",
    "center_of_mass",
    "compute_all_terms",
    "compute_coriolis_matrix",
    "compute_frame_jacobian",
    "compute_generalized_gravity",
    "compute_joint_jacobians",
    "crba",
    "ellipsoids",
    "estimate_contact_wrench",
    "forward_kinematics",
    "frame_placement",
    "get_frame_jacobian",
    "is_singular",
    "jacobian_center_of_mass",
    "kinetic_energy",
    "nle",
    "potential_energy",
    "rnea",
    "torques_for_wrench",
    "wrench_from_torques",
]
