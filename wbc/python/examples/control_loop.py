"""A control loop of one's own: wbc's controller on the built-in plant, pushed sideways at 1 s."""
import numpy as np

import wbc

robot = wbc.Robot.builtin("biped")
ctrl = wbc.Controller(robot)                      # the config's balance tasks and contacts
sim = wbc.Simulator(robot, push_force=[0.0, 120.0, 0.0], push_start=1.0, push_duration=0.1)
for tick in range(3000):                          # 3 s at 1 kHz
    q, v = sim.sense()                            # q = [x y z qx qy qz qw, joints], twist in the base frame
    cmd = ctrl.step(q, v)                         # one QP: torques, predicted q̈ and contact forces
    sim.step(cmd.tau)
print("fallen:", sim.fallen(), "| CoM", np.round(ctrl.com, 3), "| last tick:", cmd.status, cmd.stats["path"])
