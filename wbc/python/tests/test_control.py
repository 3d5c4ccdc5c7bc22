"""The one-call-per-tick use from Python: a Python loop over the built-in plant is the Rust
closed loop of `wbc balance`, tick for tick; tasks, references and contacts from Python."""

import numpy as np
import pytest

import wbc

PUSH = dict(push_force=[0.0, 90.0, 0.0], push_start=0.3, push_duration=0.1)
TICKS = 700


def python_loop(robot, observer):
    ctrl = wbc.Controller(robot)
    sim = wbc.Simulator(robot, **PUSH)
    obs = wbc.DisturbanceObserver(ctrl, robot.torso_frame) if observer else None
    taus = []
    for _ in range(TICKS):
        q, v = sim.sense()
        if obs is not None:
            obs.update(ctrl, v, sim.contact_forces(), 1e-3)
        cmd = ctrl.step(q, v)
        assert cmd.solved, cmd.status
        taus.append(cmd.tau)
        sim.step(cmd.tau)
    return np.array(taus), sim


@pytest.mark.parametrize("observer", [False, True])
def test_python_loop_equals_the_rust_closed_loop(biped, observer):
    rust = wbc.lab.balance(biped, duration=TICKS * 1e-3, strategy="ankle", observer=observer,
                           return_torques=True, **PUSH)
    ours, sim = python_loop(biped, observer)
    assert rust["ticks"] == TICKS and rust["tau"].shape == ours.shape
    # The same code on the same state: equal to the last bit.
    assert np.array_equal(ours, rust["tau"]), np.abs(ours - rust["tau"]).max()
    assert sim.fallen() is None
    # The push moved the robot: the loop compared is not a standing still one.
    assert np.abs(ours[450] - ours[100]).max() > 1.0


def sway(robot, feed_forward):
    """Tracks a 2 cm, 0.5 Hz sideways CoM sway for 2 s; the RMS error of its second second."""
    ctrl = wbc.Controller(robot)
    sim = wbc.Simulator(robot)
    q, v = sim.sense()
    ctrl.step(q, v)
    c0 = ctrl.com.copy()
    w = 2 * np.pi * 0.5
    errors = []
    for k in range(2000):
        t = k * 1e-3
        pos = c0 + [0.0, 0.02 * np.sin(w * t), 0.0]
        if feed_forward:
            vel = [0.0, 0.02 * w * np.cos(w * t), 0.0]
            acc = [0.0, -0.02 * w * w * np.sin(w * t), 0.0]
            ctrl.set_reference("com", pos, vel, acc)
        else:
            ctrl.set_reference("com", pos)
        q, v = sim.sense()
        cmd = ctrl.step(q, v)
        sim.step(cmd.tau)
        if k >= 1000:
            errors.append(ctrl.com[1] - pos[1])
    assert sim.fallen() is None
    return float(np.sqrt(np.mean(np.square(errors))))


def test_set_reference_feeds_velocity_and_acceleration_forward(biped):
    with_ff, without = sway(biped, True), sway(biped, False)
    # The feed-forward reaches the task: it halves the error of the position alone (whose
    # stiffness lags the reference; measured 5.3 mm against 11.5 mm RMS on a 20 mm sway, the
    # rest being the posture and momentum tasks the CoM task shares the QP with).
    assert with_ff < 0.6 * without, (with_ff, without)
    assert with_ff < 0.4 * 0.02


def test_tasks_and_contacts_from_python(biped):
    model = biped.model
    ctrl = wbc.Controller.empty(model)
    pts = biped.contacts()[0]["points"]
    for c in biped.contacts():
        ctrl.add_contact(c["name"], c["frame"], points=c["points"], friction=0.8)
    ctrl.add_com_task(50.0)
    ctrl.add_frame_task("torso", biped.torso_frame, 100.0, weight=0.5, mask=[False] * 3 + [True] * 3)
    ctrl.add_posture_task(30.0, weight=0.05, q_ref=biped.q0)
    assert [t[0] for t in ctrl.tasks] == ["com", "torso", "posture"]
    assert pts.shape == (4, 3)
    q, v = biped.q0, np.zeros(model.nv)
    cmd = ctrl.step(q, v)
    assert cmd.solved
    # One priority level: the first entry of the per-level times is set, inside the tick.
    level_us = cmd.stats["level_us"]
    assert len(level_us) == 4 and level_us[0] > 0 and level_us[1:] == [0.0] * 3
    assert sum(level_us) <= cmd.stats["assemble_us"] + cmd.stats["solve_us"]
    # Newton for the whole robot at rest: Σ f_z = m (g + c̈_z), c̈ = J_com q̈ the QP's prediction.
    data = model.data()
    jcom = wbc.dynamics.jacobian_center_of_mass(model, data, q)
    fz = cmd.forces[:, 2].sum()
    m, g = model.total_mass, 9.81
    assert fz == pytest.approx(m * (g + (jcom @ cmd.qdd)[2]), rel=1e-6)
    ctrl.remove_contact("left_foot", 0.0)
    assert ctrl.contact_names == ["right_foot"]
    ctrl.set_task_weight("posture", 0.1)
    ctrl.remove_task("torso")
    assert [t[0] for t in ctrl.tasks] == ["com", "posture"]
    cmd = ctrl.step(q, v)
    assert cmd.forces.shape == (4, 3) and np.isfinite(cmd.tau).all()


def test_recorder_writes_a_readable_recording(biped, tmp_path):
    ctrl = wbc.Controller(biped)
    sim = wbc.Simulator(biped)
    path = tmp_path / "loop.rrd"
    rec = wbc.Recorder(str(path), biped)
    for k in range(50):
        q, v = sim.sense()
        cmd = ctrl.step(q, v)
        sim.step(cmd.tau)
        rec.log(ctrl, k, (k + 1) * 1e-3)
    rec.flush()
    assert path.stat().st_size > 10_000


def test_lab_functions_return_plain_dicts(biped, tmp_path):
    b = wbc.lab.bounds(biped, [0.0, 1.0], 0.1)
    assert 0 < b["impulsive"] < b["finite_push"]
    s = wbc.lab.balance(biped, push_force=[0.0, 60.0, 0.0], push_start=0.3, duration=3.5,
                        recording=str(tmp_path / "b.rrd"))
    assert s["recovered"] is True and s["robot"] == "biped"
    assert s["bounds_ns"]["finite_push"] == pytest.approx(b["finite_push"], rel=1e-9)
    assert (tmp_path / "b.rrd").stat().st_size > 10_000


def test_push_sweep_checks_below_the_edge_with_verify(biped):
    """`verify` pushes below each bisected edge give the floor: never above the edge, equal to
    it exactly when none of the checked pushes fell; without `verify` the keys are absent."""
    plain = wbc.lab.push_sweep(biped, directions=2, steps=2, strategy="ankle")
    assert all("floor_ns" not in d and "below_failures" not in d for d in plain["directions"])
    checked = wbc.lab.push_sweep(biped, directions=2, steps=2, strategy="ankle", verify=1)
    for p, d in zip(plain["directions"], checked["directions"]):
        assert d["survived_ns"] == p["survived_ns"], "the check does not move the edge"
        assert d["below_failures"] in (0, 1)
        assert d["floor_ns"] <= d["survived_ns"]
        assert (d["floor_ns"] == d["survived_ns"]) == (d["below_failures"] == 0)
