"""The push-recovery sweep on two plants: MuJoCo beside the built-in one.

    python -m wbc.mujoco_sweep --robot biped --directions 8 [--steps 8] [--out DIR]

Per push direction, the largest impulse wbc's balance controller recovers from, bisected the
way ``wbc push-sweep`` does (0.1 s pushes through the CoM on the torso at 0.5 s, 3.6 s trials,
the first trial at 1.5 × the finite-push 0-step bound, growing by 1.5 while it recovers, then
halving), on MuJoCo and on the built-in plant, beside the bounds; ``--strategy step`` steps
(``wbc.Stepper``) on both. Writes ``DIR/mujoco_sweep.json``
(both curves and their ratio per direction), and ``DIR/sweep.json``, ``sweep.csv`` and
``recovery_map.png`` for the MuJoCo sweep with the built-in plant's curve drawn beside it.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import mujoco

from . import lab
from ._wbc import Robot
from .mujoco_plant import NOSLIP_ITERATIONS, run_trial

PUSH_START = 0.5
TRIAL_DURATION = 3.6


def load_robot(name: str | None, config: str | None) -> Robot:
    """A built-in robot by name, or a robot from its config file."""
    return Robot.from_config(config) if config else Robot.builtin(name or "biped")


def bisect_direction(args) -> dict:
    """One direction's bisection on MuJoCo: (robot name, config, angle, steps, push duration)."""
    name, config, angle, steps, duration, noslip, strategy = args
    robot = load_robot(name, config)
    a = math.radians(angle)
    b = lab.bounds(robot, [math.cos(a), math.sin(a)], duration)
    bound = b["finite_push"]

    def recovers(impulse: float) -> bool:
        f = impulse / duration
        r = run_trial(robot, push_force=(f * math.cos(a), f * math.sin(a), 0.0),
                      push_start=PUSH_START, push_duration=duration, duration=TRIAL_DURATION,
                      noslip_iterations=noslip, strategy=strategy)
        taken[0] = len(r.steps)
        return r.recovered

    # The schedule of `wbc push-sweep` (wbc::lab::sweep::bisect), trial for trial.
    taken, steps_at_lo = [0], 0
    lo, hi, done = 0.0, 1.5 * max(bound, 1.0), 0
    while done < steps and recovers(hi):
        lo, hi, done, steps_at_lo = hi, hi * 1.5, done + 1, taken[0]
    while done < steps:
        mid = 0.5 * (lo + hi)
        if recovers(mid):
            lo, steps_at_lo = mid, taken[0]
        else:
            hi = mid
        done += 1

    def ratio(x):
        return lo / x if x > 0 else math.inf

    return {
        "angle_deg": angle,
        "survived_ns": lo,
        "fell_ns": hi,
        "bound_ns": bound,
        "ratio": ratio(bound),
        "bound_impulsive_ns": b["impulsive"],
        "ratio_impulsive": ratio(b["impulsive"]),
        "bound_torque_limited_ns": b["torque_limited"],
        "ratio_torque_limited": ratio(b["torque_limited"]),
        "bound_one_step_ns": b["one_step"] if strategy == "step" else None,
        "ratio_one_step": ratio(b["one_step"]) if strategy == "step" and b["one_step"] else None,
        "bound_one_step_planar_ns": b["one_step_planar"] if strategy == "step" else None,
        "ratio_one_step_planar": (ratio(b["one_step_planar"])
                                  if strategy == "step" and b["one_step_planar"] else None),
        "steps": steps_at_lo,
    }


def mujoco_sweep(robot_name: str | None, config: str | None, directions: int, steps: int,
                 duration: float = 0.1, jobs: int | None = None,
                 noslip_iterations: int = NOSLIP_ITERATIONS, strategy: str = "ankle") -> dict:
    """The MuJoCo sweep as a ``sweep.json`` dict (``plant`` names MuJoCo)."""
    robot = load_robot(robot_name, config)
    angles = [360.0 * k / directions for k in range(directions)]
    work = [(robot_name, config, a, steps, duration, noslip_iterations, strategy) for a in angles]
    jobs = jobs or os.cpu_count() or 1
    if jobs > 1:
        with ProcessPoolExecutor(jobs) as pool:
            rows = list(pool.map(bisect_direction, work))
    else:
        rows = [bisect_direction(w) for w in work]
    return {
        "robot": robot.name,
        "strategy": strategy,
        "push_duration_s": duration,
        "plant_mismatch": True,
        "directions": rows,
        "plant": f"MuJoCo {mujoco.__version__}"
                 + ("" if noslip_iterations else ", soft contacts without no-slip"),
    }


def compare(mj: dict, builtin: dict) -> list[dict]:
    """Per direction: both plants' recovered impulses, their ratio and the bound."""
    out = []
    for a, b in zip(mj["directions"], builtin["directions"]):
        out.append({
            "angle_deg": a["angle_deg"],
            "mujoco_ns": a["survived_ns"],
            "builtin_ns": b["survived_ns"],
            "mujoco_to_builtin": a["survived_ns"] / b["survived_ns"] if b["survived_ns"] > 0 else math.inf,
            "bound_ns": a["bound_ns"],
            "mujoco_ratio": a["ratio"],
            "builtin_ratio": b["ratio"],
        })
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m wbc.mujoco_sweep", description=__doc__.split("\n\n")[0])
    p.add_argument("--robot", default="biped", help="built-in robot (biped, talos)")
    p.add_argument("--robot-config", help="a robot config file (instead of --robot)")
    p.add_argument("--directions", type=int, default=8)
    p.add_argument("--steps", type=int, default=8, help="trials per direction")
    p.add_argument("--push-duration", type=float, default=0.1)
    p.add_argument("--strategy", choices=["ankle", "step"], default="ankle")
    p.add_argument("--jobs", type=int, default=None, help="processes (default: all cores)")
    p.add_argument("--noslip-iterations", type=int, default=NOSLIP_ITERATIONS,
                   help="MuJoCo's no-slip solver iterations (0: its default soft contacts)")
    p.add_argument("--out", default="mujoco_sweep", help="output folder")
    a = p.parse_args(argv)
    if a.directions < 1 or a.steps < 1:
        p.error("--directions and --steps must be at least 1")
    robot = load_robot(a.robot, a.robot_config)
    builtin = lab.push_sweep(robot, directions=a.directions, steps=a.steps,
                             push_duration=a.push_duration, trial_duration=TRIAL_DURATION,
                             strategy=a.strategy)
    builtin["plant"] = "built-in"
    mj = mujoco_sweep(a.robot, a.robot_config, a.directions, a.steps, a.push_duration, a.jobs,
                      a.noslip_iterations, a.strategy)
    rows = compare(mj, builtin)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    lab.write_sweep(mj, str(out), compare=builtin)
    (out / "mujoco_sweep.json").write_text(json.dumps(
        {"robot": robot.name, "mujoco": mj, "builtin": builtin, "directions": rows}, indent=2))
    print(f"{robot.name}: recovered impulse (N·s), {a.push_duration} s pushes through the CoM, "
          f"{a.strategy} strategy")
    print(f"{'angle':>6} {'MuJoCo':>8} {'built-in':>9} {'MuJoCo/built-in':>16} {'bound':>7}")
    for r in rows:
        print(f"{r['angle_deg']:6.1f} {r['mujoco_ns']:8.2f} {r['builtin_ns']:9.2f} "
              f"{r['mujoco_to_builtin']:16.2f} {r['bound_ns']:7.2f}")
    print(f"wrote {out / 'mujoco_sweep.json'}, {out / 'recovery_map.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
