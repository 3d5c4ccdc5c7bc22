"""wbc's balance controller on MuJoCo: the robot stands, is pushed through its CoM, and is judged
by the recovery criteria of `wbc balance`.

    python wbc/python/examples/mujoco_balance.py [--robot biped|talos] [--push 0,120,0] [--viewer]
"""
import argparse

import numpy as np

import wbc
from wbc.mujoco_plant import MujocoPlant, run_trial

p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
p.add_argument("--robot", default="biped")
p.add_argument("--robot-config", help="a robot config file instead of --robot")
p.add_argument("--push", default="0,120,0", help="push force (N, world) for 0.1 s at 0.5 s")
p.add_argument("--duration", type=float, default=3.6)
p.add_argument("--noslip-iterations", type=int, default=10)
p.add_argument("--viewer", action="store_true", help="watch it in MuJoCo's passive viewer")
a = p.parse_args()

robot = wbc.Robot.from_config(a.robot_config) if a.robot_config else wbc.Robot.builtin(a.robot)
force = np.array([float(x) for x in a.push.split(",")])
plant = MujocoPlant(robot, noslip_iterations=a.noslip_iterations)
if a.viewer:
    import mujoco.viewer
    viewer = mujoco.viewer.launch_passive(plant.model, plant.data)
    step = plant.step
    plant.step = lambda tau: (step(tau), viewer.sync())
r = run_trial(robot, push_force=force, push_start=0.5, push_duration=0.1, duration=a.duration,
              plant=plant)
impulse = np.linalg.norm(force) * 0.1
bound = wbc.lab.bounds(robot, force[:2], 0.1)["finite_push"] if np.linalg.norm(force[:2]) > 0 else float("nan")
print(f"{robot.name} on MuJoCo: push {impulse:.1f} N·s = {impulse / bound:.2f} × the finite-push 0-step bound")
print(f"recovered: {r.recovered}  fell: {r.fell}  ticks: {r.ticks}  solved: {r.solved_share:.1%}")
print(f"recovery: {r.recovery}")
print(f"Controller.step from Python: median {np.median(r.tick_us):.1f} µs, p99 {np.percentile(r.tick_us, 99):.1f} µs")
