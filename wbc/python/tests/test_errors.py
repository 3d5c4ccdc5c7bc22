"""Bad input from Python: a Python exception (a subclass of wbc.WbcError, itself a ValueError)
carrying the Rust error's message, never a crash, never NaN torques."""

import numpy as np
import pytest

import wbc
from wbc import dynamics as pin

from conftest import ROBOTS


def test_a_missing_urdf_names_the_file():
    with pytest.raises(wbc.ModelError, match="no_such.urdf"):
        pin.Model.from_urdf("/nonexistent/no_such.urdf")


def test_a_malformed_urdf_is_a_model_error():
    with pytest.raises(wbc.ModelError):
        pin.Model.from_urdf_string("<robot name='x'><link name='a'/><joint name='j' type='revolute'>"
                                   "<parent link='a'/><child link='missing'/></joint></robot>")


def test_an_unknown_frame_is_named(biped):
    model = biped.model
    with pytest.raises(wbc.ModelError, match="no_such_frame"):
        pin.compute_frame_jacobian(model, model.data(), biped.q0, "no_such_frame")
    with pytest.raises(wbc.ModelError, match="out of range"):
        pin.frame_placement(model, model.data(), 10_000)


def test_wrong_sizes_and_foreign_data_are_errors(biped, talos):
    model = biped.model
    with pytest.raises(wbc.ModelError, match="q"):
        pin.rnea(model, model.data(), np.zeros(3), np.zeros(model.nv), np.zeros(model.nv))
    with pytest.raises(wbc.ModelError, match="another model"):
        pin.crba(model, talos.model.data(), biped.q0)
    ctrl = wbc.Controller(biped)
    with pytest.raises(wbc.ControlError):
        ctrl.step(np.zeros(5), np.zeros(model.nv))


def test_unknown_names_in_the_controller(biped):
    ctrl = wbc.Controller(biped)
    with pytest.raises(wbc.ControlError, match="no_such_task"):
        ctrl.set_reference("no_such_task", [0.0, 0.0, 1.0])
    with pytest.raises(wbc.ControlError):
        ctrl.set_reference("com", [0.0, 1.0])  # a CoM reference has 3 values
    with pytest.raises(wbc.ControlError, match="no_such_contact"):
        ctrl.remove_contact("no_such_contact")
    with pytest.raises(wbc.ModelError, match="no_such_frame"):
        ctrl.add_contact("c", "no_such_frame")


def test_a_non_finite_state_gives_no_nan_torques(biped):
    ctrl = wbc.Controller(biped)
    q, v = biped.q0.copy(), np.zeros(biped.model.nv)
    assert ctrl.step(q, v).solved
    q[9] = np.nan
    try:
        cmd = ctrl.step(q, v)
    except wbc.ControlError as e:
        assert "finite" in str(e) or "NaN" in str(e)
    else:
        assert not cmd.solved and np.isfinite(cmd.tau).all()


def test_config_errors_name_the_key(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text((ROBOTS / "biped" / "biped.toml").read_text().replace(
        'torso_frame = "torso"', 'torso_frame = "torso"\nno_such_key = 1'))
    with pytest.raises(wbc.ConfigError, match="no_such_key"):
        wbc.Robot.from_config(str(bad), urdf=str(ROBOTS / "biped" / "biped.urdf"))
    with pytest.raises(wbc.ConfigError, match="no_such_robot"):
        wbc.Robot.builtin("no_such_robot")


def test_errors_are_value_errors_and_lab_options_are_checked(biped):
    assert issubclass(wbc.ModelError, wbc.WbcError) and issubclass(wbc.WbcError, ValueError)
    with pytest.raises(wbc.LabError, match="strategy"):
        wbc.lab.balance(biped, strategy="fly", duration=0.01)
    with pytest.raises(wbc.LabError, match="direction"):
        wbc.lab.bounds(biped, [0.0, 0.0])
