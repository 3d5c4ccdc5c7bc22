"""wbc's controller on MuJoCo, a plant nobody here wrote: the conventions, standing, and push
recovery against the built-in plant's."""

import math

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

import wbc  # noqa: E402
from wbc import dynamics as pin  # noqa: E402
from wbc.mujoco_plant import MujocoPlant, run_trial  # noqa: E402


def random_state(robot, seed):
    rng = np.random.default_rng(seed)
    q = robot.q0.copy()
    quat = rng.normal(size=4)
    q[3:7] = quat / np.linalg.norm(quat)
    lo, hi = robot.model.position_limits
    q[7:] = rng.uniform(np.maximum(lo, -1.0), np.minimum(hi, 1.0))
    v = rng.normal(size=robot.model.nv)
    return q, v


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_state_conversion_and_kinematics_agree(biped, seed):
    """wbc → MuJoCo → wbc is the identity, and both compute the same placements and the same
    CoM velocity: the quaternion order (w first in MuJoCo) and the base twist's frame (world
    linear velocity in MuJoCo, base frame in wbc) are converted, not assumed."""
    plant = MujocoPlant(biped)
    q, v = random_state(biped, seed)
    plant.set_state(q, v)
    q2, v2 = plant.state()
    assert np.abs(q2 - q).max() < 1e-12 and np.abs(v2 - v).max() < 1e-12
    model = biped.model
    data = model.data()
    pin.forward_kinematics(model, data, q)
    for frame in ["l_sole", "r_sole", biped.torso_frame]:
        h = pin.frame_placement(model, data, frame)
        b = plant.model.body(frame).id
        assert np.abs(h[:3, 3] - plant.data.xpos[b]).max() < 1e-12
        assert np.abs(h[:3, :3] - plant.data.xmat[b].reshape(3, 3)).max() < 1e-12
    pin.center_of_mass(model, data, q, v)
    mujoco.mj_subtreeVel(plant.model, plant.data)
    root = plant.model.body(plant.spec.worldbody.first_body().name).id
    assert np.abs(data.vcom - plant.data.subtree_linvel[root]).max() < 1e-10
    assert plant.model.body_subtreemass[root] == pytest.approx(model.total_mass, rel=1e-12)


def test_biped_stands_ten_seconds(biped):
    r = run_trial(biped, push_force=(0.0, 0.0, 0.0), push_start=0.5, push_duration=0.1,
                  duration=10.0)
    assert r.fell is None and r.ticks == 10_000
    assert r.recovered, r.recovery
    assert r.com_drift_m < 0.01
    assert r.recovery["max_slip_m"] < 1e-3
    assert r.solved_share == 1.0


def test_talos_stands_in_mujoco(talos):
    r = run_trial(talos, push_force=(0.0, 0.0, 0.0), push_start=0.5, duration=4.0)
    assert r.recovered, r.recovery
    assert r.com_drift_m < 0.01 and r.recovery["max_slip_m"] < 1e-3


def test_biped_recovers_six_tenths_of_the_builtin_impulse_in_eight_directions(biped):
    """The issue's floor: in every one of 8 directions MuJoCo recovers 0.6 × the impulse the
    built-in plant recovers (measured: 0.88–1.00 ×, README), the same trial otherwise."""
    builtin = wbc.lab.push_sweep(biped, directions=8, steps=5, strategy="ankle")
    failed = []
    for d in builtin["directions"]:
        impulse = 0.6 * d["survived_ns"]
        assert impulse > 0.5 * d["bound_ns"], "the built-in sweep found a real impulse"
        a = math.radians(d["angle_deg"])
        f = impulse / 0.1
        r = run_trial(biped, push_force=(f * math.cos(a), f * math.sin(a), 0.0),
                      push_start=0.5, push_duration=0.1, duration=3.6)
        if not r.recovered:
            failed.append((d["angle_deg"], r.fell, r.recovery["failed"]))
    assert not failed, failed


@pytest.mark.parametrize("angle", [0.0, 180.0])
def test_biped_steps_out_of_pushes_beyond_the_ankle_in_mujoco(biped, angle):
    """1.5 × the finite-push 0-step bound forward and backward: past what the ankle strategy can
    hold, caught by one step (wbc.Stepper on MuJoCo's sensed foot loads)."""
    a = math.radians(angle)
    bound = wbc.lab.bounds(biped, [math.cos(a), math.sin(a)], 0.1)["finite_push"]
    f = 1.5 * bound / 0.1
    push = dict(push_force=(f * math.cos(a), f * math.sin(a), 0.0), push_start=0.5,
                push_duration=0.1, duration=3.6)
    ankle = run_trial(biped, strategy="ankle", **push)
    assert not ankle.recovered
    step = run_trial(biped, strategy="step", **push)
    assert step.recovered, (step.fell, step.recovery)
    assert len(step.steps) >= 1 and all(s["touchdown_s"] is not None for s in step.steps)
    assert step.solved_share == 1.0
