"""A wbc robot in MuJoCo: an independent plant for the controller (``pip install mujoco``).

MuJoCo has its own contact solver (soft constraints, elliptic friction cones here), integrator
and conventions; the built-in plant shares the controller's model and code. Running the same
controller on both is how a result is held against a plant that is not the model's twin.

The model is the robot's URDF through MuJoCo's URDF compiler (``discardvisual="false"
fusestatic="false"``, so every link stays a body and a sole frame stays addressable), edited with
``mujoco.MjSpec``:

- a free joint on the root link when the wbc model has a floating base;
- collisions only between the floor and one box per surface contact, spanning the contact's
  corners with its bottom face on the contact plane (a sphere for a point contact): the URDF's
  own collision geometry takes no part;
- one torque ``motor`` per actuated joint, its control range the wbc model's effort limit;
- elliptic friction cones, μ from the robot config (or ``friction``), a 1 ms time step;
- ``balanceinertia="true"``: MuJoCo refuses a body inertia that violates the triangle inequality
  (A + B ≥ C), which some vendor URDFs have (Romeo's ``RShoulderYawLink``) and wbc, like
  Pinocchio, accepts; MuJoCo then adjusts only those inertias, and the plant differs from the
  model there;
- MuJoCo's no-slip solver (``noslip_iterations``, default 10). MuJoCo's contacts are soft: a
  loaded sole creeps under tangential force well inside its friction cone. Measured on Talos
  pushed at 135°: the left sole crept 1.0 cm at |f_t|/f_n = 0.15–0.19 with μ = 0.8, which the
  recovery criteria count as slip (a rigid Coulomb contact sticks there). The no-slip pass
  removes the creep (1.8 mm, as on the built-in plant); ``noslip_iterations=0`` is MuJoCo's
  default contact, and the README gives the figures of both.

Conventions. MuJoCo's free-joint ``qpos`` is [x y z qw qx qy qz] (w first) and its ``qvel``
[v_world, ω_body]; wbc's q is [x y z qx qy qz qw] and its base twist [v; ω] is in the base
frame. ``MujocoPlant.state()`` converts; joints are matched by name.
"""

from __future__ import annotations

import re
import time
from dataclasses import dataclass, field

import numpy as np

import mujoco

from ._wbc import Controller, DisturbanceObserver, RecoveryJudge, Robot, Stepper
from . import dynamics as _dyn

#: The control period and MuJoCo time step (s).
TIMESTEP = 1e-3
#: Half-thickness of the sole boxes (m).
SOLE_HALF_THICKNESS = 0.005
#: MuJoCo's no-slip solver iterations (0: MuJoCo's default soft contacts, which creep).
NOSLIP_ITERATIONS = 10
#: Radius of a point contact's sphere (m).
POINT_RADIUS = 0.01


def _quat_xyzw_to_wxyz(q):
    return np.array([q[3], q[0], q[1], q[2]])


def _rotation_of_wxyz(q):
    m = np.zeros(9)
    mujoco.mju_quat2Mat(m, np.asarray(q, dtype=float))
    return m.reshape(3, 3)


def _without_missing_meshes(urdf: str, folder) -> str:
    """The URDF without the visual and collision elements whose mesh file is not on disk (the
    built-in robots ship without meshes): MuJoCo's compiler would stop at the first one, and
    neither takes part in this plant's contacts (the inertias come from ``<inertial>``)."""
    from pathlib import Path

    def missing(block: str) -> bool:
        m = re.search(r'<mesh[^>]*filename="([^"]+)"', block)
        if not m:
            return False
        name = m.group(1)
        if name.startswith("package://") or folder is None:
            return True
        return not (Path(folder) / name).is_file()

    return re.sub(r"<(visual|collision)\b.*?</\1>",
                  lambda m: "" if missing(m.group(0)) else m.group(0), urdf, flags=re.S)


class MujocoPlant:
    """The robot in MuJoCo, standing at ``robot.q0``.

    ``state()`` gives (q, v) in wbc's convention, ``step(tau)`` applies one period of torques,
    ``contact_forces()`` the sensed contact forces at the controller's contact points,
    ``push(force, point_world)`` an external force on the torso for the coming steps.
    """

    def __init__(self, robot: Robot, friction: float | None = None,
                 noslip_iterations: int = NOSLIP_ITERATIONS):
        self.robot = robot
        self.wbc_model = robot.model
        urdf = _without_missing_meshes(robot.urdf, robot.urdf_dir)
        tag = ('<mujoco><compiler discardvisual="false" fusestatic="false" '
               'balanceinertia="true" strippath="true"/></mujoco>')
        urdf = re.sub(r"(<robot[^>]*>)", r"\1" + tag, urdf, count=1)
        spec = mujoco.MjSpec.from_string(urdf)
        spec.option.timestep = TIMESTEP
        spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
        spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        spec.option.noslip_iterations = noslip_iterations
        for g in spec.geoms:
            g.contype = 0
            g.conaffinity = 0
        if self.wbc_model.has_free_flyer:
            spec.worldbody.first_body().add_freejoint()
        self.contacts = robot.contacts()
        mus = [friction if friction is not None else c["friction"] for c in self.contacts]
        floor = spec.worldbody.add_geom()
        floor.name = "floor"
        floor.type = mujoco.mjtGeom.mjGEOM_PLANE
        floor.size = [50.0, 50.0, 0.1]
        floor.contype = 1
        floor.conaffinity = 1
        floor.condim = 3
        floor.friction = [min(mus) if mus else 1.0, 0.0, 0.0]
        bodies = {b.name: b for b in spec.bodies}
        self.sole_geoms = []
        for c, mu in zip(self.contacts, mus):
            body = bodies.get(c["frame"])
            if body is None:
                raise ValueError(
                    f"contact '{c['name']}': frame '{c['frame']}' is not a URDF link "
                    "(MuJoCo needs a body to attach its sole geometry to)")
            pts = np.asarray(c["points"])
            geom = body.add_geom()
            geom.name = f"sole_{c['name']}"
            if c["kind"] == "surface":
                lo, hi = pts.min(axis=0), pts.max(axis=0)
                centre = 0.5 * (lo + hi)
                geom.type = mujoco.mjtGeom.mjGEOM_BOX
                geom.size = [0.5 * (hi[0] - lo[0]), 0.5 * (hi[1] - lo[1]), SOLE_HALF_THICKNESS]
                geom.pos = [centre[0], centre[1], centre[2] + SOLE_HALF_THICKNESS]
            else:
                geom.type = mujoco.mjtGeom.mjGEOM_SPHERE
                geom.size = [POINT_RADIUS, 0.0, 0.0]
                geom.pos = list(pts[0] + np.array([0.0, 0.0, POINT_RADIUS]))
            geom.contype = 1
            geom.conaffinity = 1
            geom.condim = 3
            geom.friction = [mu, 0.0, 0.0]
            geom.mass = 0.0
            geom.density = 0.0
            self.sole_geoms.append(geom.name)
        names = self.wbc_model.joint_names
        effort = self.wbc_model.effort_limits
        for name, e in zip(names, effort):
            a = spec.add_actuator()
            a.name = f"motor_{name}"
            a.target = name
            a.trntype = mujoco.mjtTrn.mjTRN_JOINT
            a.ctrllimited = 1
            a.ctrlrange = [-e, e]
        self.spec = spec
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.qadr = np.array([m.joint(n).qposadr[0] for n in names], dtype=int)
        self.vadr = np.array([m.joint(n).dofadr[0] for n in names], dtype=int)
        self.geom_ids = [m.geom(n).id for n in self.sole_geoms]
        self.floor_id = m.geom("floor").id
        self.torso_body = m.body(robot.torso_frame).id
        self._points = [np.asarray(c["points"]) for c in self.contacts]
        # Corner normal forces from a foot's (f_z, m_x, m_y) about its centre: the minimum-norm
        # solution of Σ f_k = f_z, Σ y_k f_k = m_x, −Σ x_k f_k = m_y.
        self._split = []
        for pts in self._points:
            rel = pts - 0.5 * (pts.min(axis=0) + pts.max(axis=0))
            self._split.append(np.linalg.pinv(np.vstack([np.ones(len(pts)), rel[:, 1], -rel[:, 0]])))
        self.set_state(robot.q0, np.zeros(self.wbc_model.nv))

    # ---- state in wbc's convention -------------------------------------------------------
    def set_state(self, q, v):
        """Sets MuJoCo's state from wbc's (q, v)."""
        q, v = np.asarray(q, float), np.asarray(v, float)
        d = self.data
        d.qpos[:] = 0.0
        d.qvel[:] = 0.0
        if self.wbc_model.has_free_flyer:
            d.qpos[0:3] = q[0:3]
            d.qpos[3:7] = _quat_xyzw_to_wxyz(q[3:7])
            r = _rotation_of_wxyz(d.qpos[3:7])
            d.qvel[0:3] = r @ v[0:3]
            d.qvel[3:6] = v[3:6]
            off_q, off_v = 7, 6
        else:
            off_q, off_v = 0, 0
        d.qpos[self.qadr] = q[off_q:]
        d.qvel[self.vadr] = v[off_v:]
        mujoco.mj_forward(self.model, d)

    def state(self):
        """(q, v) in wbc's convention: q = [x y z qx qy qz qw, joints], the base twist in the
        base frame."""
        d = self.data
        nv = self.wbc_model.nv
        q = np.empty(self.wbc_model.nq)
        v = np.empty(nv)
        if self.wbc_model.has_free_flyer:
            w = d.qpos[3:7]
            q[0:3] = d.qpos[0:3]
            q[3:6] = w[1:4]
            q[6] = w[0]
            r = _rotation_of_wxyz(w)
            v[0:3] = r.T @ d.qvel[0:3]
            v[3:6] = d.qvel[3:6]
            q[7:] = d.qpos[self.qadr]
            v[6:] = d.qvel[self.vadr]
        else:
            q[:] = d.qpos[self.qadr]
            v[:] = d.qvel[self.vadr]
        return q, v

    @property
    def time(self):
        """MuJoCo time (s)."""
        return self.data.time

    # ---- actuation and disturbances --------------------------------------------------------
    def push(self, force, point_world=None):
        """Applies ``force`` (world, N) on the torso body at ``point_world`` (default its
        centre of mass) until changed; ``push(np.zeros(3))`` ends it."""
        d = self.data
        f = np.asarray(force, float)
        wrench = np.zeros(6)
        wrench[0:3] = f
        if point_world is not None:
            wrench[3:6] = np.cross(np.asarray(point_world) - d.xipos[self.torso_body], f)
        d.xfrc_applied[self.torso_body] = wrench

    def torso_point(self, p_local):
        """A point given in the torso link's frame, in the world."""
        d = self.data
        return d.xpos[self.torso_body] + d.xmat[self.torso_body].reshape(3, 3) @ p_local

    def step(self, tau):
        """Applies the torques (n_actuated, in wbc's joint order) for one period."""
        self.data.ctrl[:] = tau
        mujoco.mj_step(self.model, self.data)

    # ---- sensing ------------------------------------------------------------------------
    def foot_wrenches(self):
        """Per contact: the ground's force on it and the moment about the sole centre, world
        (from MuJoCo's constraint forces: with elliptic cones a contact's force in its own frame
        is its ``efc_force`` rows, normal first)."""
        d = self.data
        out = np.zeros((len(self.contacts), 6))
        n = d.ncon
        if n == 0:
            return out
        con = d.contact
        geom = con.geom[:n]
        adr = con.efc_address[:n]
        frame = con.frame[:n].reshape(n, 3, 3)
        pos = con.pos[:n]
        f_c = d.efc_force[adr[:, None] + np.arange(3)]
        # The contact frame's rows are its axes (normal first), the normal from geom1 to
        # geom2, and the force is geom1's on geom2: the floor's on the foot, or its opposite.
        floor_first = geom[:, 0] == self.floor_id
        touches = floor_first | (geom[:, 1] == self.floor_id)
        other = np.where(floor_first, geom[:, 1], geom[:, 0])
        sign = np.where(floor_first, 1.0, -1.0)
        f = np.einsum("nij,ni->nj", frame, f_c) * sign[:, None]
        for k, gid in enumerate(self.geom_ids):
            mask = touches & (other == gid)
            if not mask.any():
                continue
            fk = f[mask]
            rk = pos[mask] - d.geom_xpos[gid]
            out[k, 0:3] = fk.sum(axis=0)
            out[k, 3] = (rk[:, 1] * fk[:, 2] - rk[:, 2] * fk[:, 1]).sum()
            out[k, 4] = (rk[:, 2] * fk[:, 0] - rk[:, 0] * fk[:, 2]).sum()
            out[k, 5] = (rk[:, 0] * fk[:, 1] - rk[:, 1] * fk[:, 0]).sum()
        return out

    def foot_loads(self, names):
        """The sensed normal forces (N) of the contacts ``names`` (the stepper's feet)."""
        w = self.foot_wrenches()
        index = {c["name"]: k for k, c in enumerate(self.contacts)}
        return [float(w[index[n], 2]) for n in names]

    def contact_forces(self, names=None):
        """The sensed contact forces at the contact points of ``names`` (default: every
        contact), in that order (world, n × 3) — pass ``controller.contact_names`` while the
        controller's contacts change (stepping). Each
        foot's measured wrench distributed over its corners (the minimum-norm normal forces with
        the foot's total normal force and tilting moments, the tangential force shared evenly) —
        what a six-axis foot sensor gives a real robot's estimator."""
        d = self.data
        rows = []
        wrenches = self.foot_wrenches()
        index = {c["name"]: k for k, c in enumerate(self.contacts)}
        ks = range(len(self.contacts)) if names is None else [index[n] for n in names]
        for k in ks:
            w = wrenches[k]
            pts = self._points[k]
            gid = self.geom_ids[k]
            if len(pts) == 1:
                rows.append(w[0:3])
                continue
            r = d.geom_xmat[gid].reshape(3, 3)
            f_s, m_s = r.T @ w[0:3], r.T @ w[3:6]
            fz = self._split[k] @ np.array([f_s[2], m_s[0], m_s[1]])
            local = np.column_stack([np.full(len(pts), f_s[0] / len(pts)),
                                     np.full(len(pts), f_s[1] / len(pts)), fz])
            rows.extend(local @ r.T)
        return np.asarray(rows).reshape(-1, 3)


@dataclass
class TrialResult:
    """One MuJoCo trial: the recovery judgement of ``wbc balance`` (``recovery``: its figures;
    ``fell``: the fall reason or None), the share of ticks whose QP solved, and the horizontal
    drift of the CoM from its standing place at the end (m)."""

    recovered: bool
    fell: str | None
    recovery: dict
    ticks: int
    solved_share: float
    com_drift_m: float
    #: The steps taken (the step strategy), as in ``wbc balance --json``.
    steps: list = field(default_factory=list)
    #: Wall-clock time of each ``Controller.step`` call from Python (µs).
    tick_us: list = field(default_factory=list, repr=False)


def standing_com_in_torso(robot: Robot):
    """The standing CoM in the torso link's frame: where ``wbc balance`` pushes (through the
    CoM, the bounds' experiment)."""
    model = robot.model
    data = model.data()
    q0 = robot.q0
    com = _dyn.center_of_mass(model, data, q0)
    _dyn.forward_kinematics(model, data, q0)
    h = _dyn.frame_placement(model, data, robot.torso_frame)
    return h[:3, :3].T @ (com - h[:3, 3])


def run_trial(robot: Robot, push_force=(0.0, 0.0, 0.0), push_start=0.5, push_duration=0.1,
              duration=3.6, friction=None, observer=True, strategy="ankle",
              plant: MujocoPlant | None = None,
              noslip_iterations: int = NOSLIP_ITERATIONS) -> TrialResult:
    """A push-recovery trial of wbc's balance controller on MuJoCo, as ``wbc push-sweep`` runs
    one on the built-in plant: the push through the standing CoM on the torso at ``push_start``
    for ``push_duration`` s, judged by ``wbc.RecoveryJudge`` (the criteria of ``wbc balance``)
    ``duration`` seconds after the start. ``observer`` runs the disturbance observer on the
    plant's sensed foot forces; ``strategy="step"`` runs ``wbc.Stepper`` before each tick on the
    feet's sensed loads, as ``wbc balance --strategy step`` does; ``plant`` a fresh ``MujocoPlant`` of one's own (else one is made with
    ``friction`` and ``noslip_iterations``)."""
    if strategy not in ("ankle", "step"):
        raise ValueError(f"strategy: '{strategy}' is not one of ankle, step")
    plant = plant or MujocoPlant(robot, friction, noslip_iterations)
    ctrl = Controller(robot, TIMESTEP)
    stepper = Stepper(ctrl, robot) if strategy == "step" else None
    obs = DisturbanceObserver(ctrl, robot.torso_frame) if observer else None
    judge = RecoveryJudge(robot)
    p_push = standing_com_in_torso(robot)
    force = np.asarray(push_force, float)
    ticks = int(round(duration / TIMESTEP))
    start, end = int(round(push_start / TIMESTEP)), int(round((push_start + push_duration) / TIMESTEP))
    model = robot.model
    com0 = _dyn.center_of_mass(model, model.data(), robot.q0)
    solved = 0
    fell = None
    times = []
    done = 0
    for tick in range(ticks):
        q, v = plant.state()
        if tick == start:
            judge.mark_push_start()
        if start <= tick < end:
            plant.push(force, plant.torso_point(p_push))
        elif tick == end:
            plant.push(np.zeros(3))
        if stepper is not None:
            stepper.update(ctrl, plant.foot_loads(stepper.feet))
        if obs is not None:
            obs.update(ctrl, v, plant.contact_forces(ctrl.contact_names), TIMESTEP)
        t0 = time.perf_counter()
        cmd = ctrl.step(q, v)
        times.append((time.perf_counter() - t0) * 1e6)
        solved += cmd.solved
        plant.step(cmd.tau)
        q, v = plant.state()
        done = tick + 1
        fell = judge.observe(q, v)
        if fell is not None:
            break
    res = judge.result()
    drift = float(np.linalg.norm(ctrl.com[:2] - com0[:2]))
    return TrialResult(
        recovered=bool(res["recovered"]) and done == ticks,
        fell=res["fell"],
        recovery=res["recovery"],
        ticks=done,
        solved_share=solved / max(done, 1),
        com_drift_m=drift,
        steps=stepper.steps() if stepper is not None else [],
        tick_us=times,
    )
