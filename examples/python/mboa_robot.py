"""Example 4: M-BOA with a Python "robot" callable (the physical-robot case).

    PYTHONPATH=build/release/python python3 examples/python/mboa_robot.py --out /tmp/ex4

The robot is any function params -> performance: on a real hexapod it would send the 36
parameters to the controller, run the gait for 5 s and return the distance walked. Here a
stand-in with a "damaged" leg 3: a gait walks as far as the map predicts, times the fraction
of time leg 3 is in the air (1 - its duty factor), with 5 % measurement noise.
Writes OUT/trace.csv (and prints the trace as a DataFrame when pandas is there).
"""
import argparse
import os

import numpy as np

import ite

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--map", default=os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                              "..", "..", "data", "maps", "hexapod_duty"))
ap.add_argument("--out", default=".")
ap.add_argument("--seed", type=int, default=1)
a = ap.parse_args()

m = ite.Map.load(a.map)
noise = np.random.default_rng(a.seed)
# the stand-in's hidden truth, keyed by the controller (a real robot needs no table)
truth = {g.tobytes(): f * (1.0 - d[3]) for g, f, d in zip(m.genomes, m.fitness, m.descriptors)}


def robot(params):
    """Runs one 5 s trial with the controller `params` (36 values in [0, 1]); metres walked."""
    walked = truth[np.asarray(params, dtype=np.float64).tobytes()]
    return max(0.0, walked * (1.0 + 0.05 * noise.standard_normal()))


def show(trial, proposal, value):
    print(f"trial {trial:2d}: cell {proposal.cell_index:5d}, predicted {proposal.mean:.3f} "
          f"+- {proposal.stddev:.3f} m, walked {value:.3f} m")


result = ite.run_adaptation(ite.Mboa(m), robot, callback=show)
print(f"{result.stop_reason} after {result.num_trials} trials; best: trial "
      f"{result.best_trial_index + 1}, {result.best_value:.3f} m")
os.makedirs(a.out, exist_ok=True)
t = result.trace
columns = ["trial", "entry_index", "cell_index", "mean", "stddev", "observed", "best_observed"]
np.savetxt(os.path.join(a.out, "trace.csv"), np.column_stack([t[c] for c in columns]),
           delimiter=",", header=",".join(columns), comments="", fmt="%.6g")
try:
    print(result.to_pandas()[columns].to_string(index=False))
except ImportError:
    pass
print(f"trace in {a.out}/trace.csv")
