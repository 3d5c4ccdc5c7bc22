"""The Python tick's overhead over the Rust tick, in one run on the same states.

    python wbc/python/examples/tick_overhead.py [--robot biped|talos] [--ticks 3000]

The Python loop (`ctrl.step(q, v)` from Python over the built-in plant) and the Rust closed loop
(`wbc.lab.balance`, whose `tick_us` times `Controller::step` inside Rust) see the same states
to the bit (tests/test_control.py), so the difference of their medians is what the binding
costs: argument conversion, the command's copy and the call.
"""
import argparse
import time

import numpy as np

import wbc

p = argparse.ArgumentParser()
p.add_argument("--robot", default="biped")
p.add_argument("--ticks", type=int, default=3000)
p.add_argument("--repeat", type=int, default=3)
a = p.parse_args()
robot = wbc.Robot.builtin(a.robot)
push = dict(push_force=[0.0, 100.0, 0.0], push_start=1.0, push_duration=0.1)
for _ in range(a.repeat):
    rust = wbc.lab.balance(robot, duration=a.ticks * 1e-3, strategy="ankle", observer=False, **push)
    ctrl, sim = wbc.Controller(robot), wbc.Simulator(robot, **push)
    times = []
    for _ in range(a.ticks):
        q, v = sim.sense()
        t0 = time.perf_counter()
        cmd = ctrl.step(q, v)
        tau = cmd.tau
        times.append((time.perf_counter() - t0) * 1e6)
        sim.step(tau)
    py_med, rs_med = float(np.median(times)), rust["tick_us"]["median"]
    print(f"{robot.name}: Python ctrl.step + cmd.tau median {py_med:.1f} µs, Rust Controller::step "
          f"median {rs_med:.1f} µs, overhead {py_med - rs_med:.1f} µs")
