"""Experiments as plain dicts: the JSON of ``wbc balance --json`` and ``wbc push-sweep``.

``balance(robot, push_force=[0, 120, 0])`` runs one push-recovery trial on the built-in plant;
``push_sweep(robot, directions=8)`` bisects the recovered impulse per direction; ``bounds(robot,
direction)`` gives the capture bounds a push is measured against. Each trial is independent and
deterministic in its arguments, so a study is a loop (or a Ray/Dask map) over calls.
"""

from ._wbc import Recorder, balance, bounds, convex_hull, push_sweep, write_sweep

__all__ = ["Recorder", "balance", "bounds", "convex_hull", "push_sweep", "write_sweep"]
