"""Example 3: M-BOA on the damaged simulated hexapod, trial by trial.

    PYTHONPATH=build/release/python python3 examples/python/mboa_hexapod.py --out /tmp/ex3

The shipped map (data/maps/hexapod_duty, made on the intact robot) and the library's hexapod
with a leg missing, on its adaptation trial (the 2015 adaptation simulator: 5 s, a fall scores
0), observed through the 2015 experiments' noise: what `ite adapt --damage missing:3` does, with
the same numbers for the same seed. Each trial runs in C++ (no GIL); the callback prints it.
Writes OUT/trace.csv.
"""
import argparse
import os

import numpy as np

import ite

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--map", default=os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                              "..", "..", "data", "maps", "hexapod_duty"))
ap.add_argument("--damage", default="missing:3", help="e.g. missing:3, shortened:1:0.5")
ap.add_argument("--seed", type=int, default=1, help="of the observation noise (ite adapt --seed)")
ap.add_argument("--out", default=".")
a = ap.parse_args()

m = ite.Map.load(a.map)
robot = ite.make_robot("hexapod", damage=[a.damage], variant="adaptation")
robot.check_map(m, a.map)
reference = robot.reference_performance
print(f"the hexapod ({robot.condition}) on its adaptation trial: the reference tripod gait walks "
      f"{reference:.2f} m; the map's best gait walked {m.fitness.max():.2f} m intact")


def show(trial, p, observed):
    print(f"trial {trial:2d}: cell {p.cell_index:5d}, predicted {p.mean:.3f} +- {p.stddev:.3f} m, "
          f"observed {observed:.3f} m")


result = ite.run_adaptation(ite.Mboa(m), robot, seed=a.seed, callback=show)
best = result.best
print(f"{result.stop_reason} after {result.num_trials} trials; best: trial "
      f"{result.best_trial_index + 1}, measured {best.measured:.3f} m (observed "
      f"{best.observed:.3f} m), cell {best.cell_index}; the reference gait: {reference:.3f} m")
os.makedirs(a.out, exist_ok=True)
t = result.trace
columns = ["trial", "entry_index", "cell_index", "mean", "stddev", "measured", "observed",
           "best_observed"]
np.savetxt(os.path.join(a.out, "trace.csv"), np.column_stack([t[c] for c in columns]),
           delimiter=",", header=",".join(columns), comments="", fmt="%.6g")
print(f"trace in {a.out}/trace.csv")
