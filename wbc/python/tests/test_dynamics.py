"""The bindings' dynamics against Pinocchio's reference data (robots/*.json, robots/CONFORMANCE.md),
at the Rust crate's tolerance, and the course's statics identities through the Python API."""

import json

import numpy as np
import pytest

from wbc import dynamics as pin

from conftest import ROBOTS

#: The conformance metric's bound: max |ours − ref| / max(1, max |ref|) (the Rust tests' 1e-9).
TOL = 1e-9

FILES = ["talos/talos.json", "solo12/solo12.json", "panda/panda.json",
         "double_pendulum/double_pendulum_continuous.json"]


def err(ours, ref):
    ours, ref = np.asarray(ours, float), np.asarray(ref, float)
    assert ours.shape == ref.shape, (ours.shape, ref.shape)
    return np.abs(ours - ref).max() / max(1.0, np.abs(ref).max())


def load(rel):
    path = ROBOTS / rel
    doc = json.loads(path.read_text())
    model = pin.Model.from_urdf(str(path.parent / doc["urdf"]), free_flyer=doc["floating_base"])
    return model, doc


def state(model, doc, case):
    q, v = model.neutral(), np.zeros(model.nv)
    for name in doc["joints"]:
        q[model.idx_q(name)] = case["q"][name]
        v[model.idx_v(name)] = case["v"][name]
    if doc["floating_base"]:
        q[:7] = case["base_pose"]
        v[:6] = case["base_velocity"]
    return q, v


@pytest.mark.parametrize("rel", FILES)
def test_dynamics_match_pinocchio(rel):
    model, doc = load(rel)
    assert model.joint_names == doc["joints"], "the reference's dof order is Pinocchio's"
    if doc["floating_base"]:  # a fixed base's root link is the world's, not in the dynamics
        assert abs(model.total_mass - doc["total_mass"]) < 1e-9
    data = model.data()
    worst = {}

    def add(key, ours, ref):
        worst[key] = max(worst.get(key, 0.0), err(ours, ref))

    for case in doc["cases"]:
        q, v = state(model, doc, case)
        a, tau_in = np.array(case["a"]), np.array(case["tau_in"])
        add("M", pin.crba(model, data, q), case["M"])
        add("nle", pin.nle(model, data, q, v), case["nle"])
        add("g", pin.compute_generalized_gravity(model, data, q), case["g"])
        add("tau_rnea", pin.rnea(model, data, q, v, a), case["tau_rnea"])
        add("ddq_aba", pin.aba(model, data, q, v, tau_in), case["ddq_aba"])
        add("com", pin.center_of_mass(model, data, q), case["com"])
        pin.forward_kinematics(model, data, q)
        for f in doc["frames"]:
            add("frame_poses", pin.frame_placement(model, data, f), case["frame_poses"][f])
            add("frame_jacobians", pin.compute_frame_jacobian(model, data, q, f),
                case["frame_jacobians"][f])
    assert len(worst) == 8
    bad = {k: e for k, e in worst.items() if not e <= TOL}
    assert not bad, f"{doc['robot']}: errors above {TOL}: {bad}"


def test_compute_all_terms_fills_what_the_tick_reads():
    model, doc = load(FILES[0])
    data = model.data()
    q, v = state(model, doc, doc["cases"][3])
    pin.compute_all_terms(model, data, q, v)
    m_all, h_all, jcom_all = data.M, data.nle, data.Jcom
    check = model.data()
    assert err(m_all, pin.crba(model, check, q)) < 1e-12
    assert err(h_all, pin.nle(model, check, q, v)) < 1e-12
    assert err(jcom_all, pin.jacobian_center_of_mass(model, check, q)) < 1e-12
    # M is symmetric positive definite, and RNEA(q, v, ABA(q, v, τ)) = τ.
    assert np.abs(m_all - m_all.T).max() < 1e-12
    assert np.linalg.eigvalsh(m_all).min() > 0
    tau = np.random.default_rng(0).normal(size=model.nv)
    ddq = pin.aba(model, check, q, v, tau)
    assert err(pin.rnea(model, check, q, v, ddq), tau) < 1e-9


def test_statics_duality_on_the_2r_arm_pushing_a_wall():
    """The course's worked example: a 2R arm (unit links) at q = (0, π/2) pushes a wall with
    F = (10, 0) N at its tip; τ = JᵀF, and the wrench read back from τ is F."""
    model = pin.Model.from_urdf(str(ROBOTS / "arms" / "arm_2r.urdf"), free_flyer=False)
    data = model.data()
    q = np.array([0.0, np.pi / 2])
    tip = model.frame_names[-1]
    j = pin.compute_frame_jacobian(model, data, q, tip)
    wrench = np.array([10.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    tau = pin.torques_for_wrench(j, wrench)
    assert np.allclose(tau, j.T @ wrench, atol=1e-12)
    # Velocity–force duality: the power Fᵀ (J q̇) equals τᵀ q̇ for every q̇.
    qd = np.array([0.3, -0.7])
    assert abs(wrench @ (j @ qd) - tau @ qd) < 1e-12
    # The planar rows (x, y) are invertible here: the wrench comes back from the torques.
    e = pin.ellipsoids(j[[0, 1], :])
    assert np.allclose(e["velocity_semi_axes"] * e["force_semi_axes"], 1.0)
    assert e["manipulability"] == pytest.approx(abs(np.linalg.det(j[[0, 1], :])), rel=1e-12)


def test_frames_by_index_and_reference_frames():
    model, doc = load(FILES[1])
    data = model.data()
    q, _ = state(model, doc, doc["cases"][0])
    f = doc["frames"][0]
    by_name = pin.compute_frame_jacobian(model, data, q, f, "local")
    by_index = pin.compute_frame_jacobian(model, data, q, model.frame_id(f), "local")
    assert np.array_equal(by_name, by_index)
    # LOCAL = blockdiag(Rᵀ, Rᵀ) · LOCAL_WORLD_ALIGNED.
    lwa = pin.compute_frame_jacobian(model, data, q, f)
    pin.forward_kinematics(model, data, q)
    r = pin.frame_placement(model, data, f)[:3, :3]
    assert np.abs(by_name[:3] - r.T @ lwa[:3]).max() < 1e-12
    assert np.abs(by_name[3:] - r.T @ lwa[3:]).max() < 1e-12
