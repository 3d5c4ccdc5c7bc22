"""wbc: a whole-body force controller for legged robots.

Every control tick solves one quadratic/conic program over the joint accelerations, torques and
contact forces (floating-base dynamics, torque limits, friction cones), exactly by a warm-started
active set or by clarabel. The package is the Rust library's bindings:

- ``wbc.dynamics``: the rigid-body model and Pinocchio's algorithms (``rnea``, ``crba``, ``aba``,
  ``nle``, ``compute_all_terms``, frame placements and Jacobians, the CoM, statics, ellipsoids);
- ``wbc.Robot``, ``wbc.Controller`` (``cmd = ctrl.step(q, v)``), ``wbc.DisturbanceObserver``,
  ``wbc.Stepper`` (reactive stepping before each tick);
- ``wbc.Simulator`` (the built-in plant) and ``wbc.RecoveryJudge`` (the recovery criteria of
  ``wbc balance`` for any plant's states);
- ``wbc.lab``: ``balance``, ``push_sweep``, ``bounds`` as plain dicts; ``wbc.Recorder`` for Rerun
  recordings of one's own loop;
- ``wbc.mujoco_plant``: the robot in MuJoCo, an independent plant (needs ``pip install mujoco``).

Conventions (Pinocchio's): q = [x, y, z, qx, qy, qz, qw, joints...] with a free flyer, the base
twist [v; w] in the base frame, wrenches and Jacobian rows [linear; angular].
"""

from . import _wbc
from ._wbc import (
    Command,
    ConfigError,
    Controller,
    ControlError,
    DisturbanceObserver,
    LabError,
    ModelError,
    Recorder,
    RecoveryJudge,
    Robot,
    SimError,
    Simulator,
    Stepper,
    WbcError,
    __version__,
)
from . import dynamics, lab

__all__ = [
    "Command",
    "ConfigError",
    "Controller",
    "ControlError",
    "DisturbanceObserver",
    "LabError",
    "ModelError",
    "Recorder",
    "RecoveryJudge",
    "Robot",
    "SimError",
    "Simulator",
    "Stepper",
    "WbcError",
    "dynamics",
    "lab",
    "__version__",
]
