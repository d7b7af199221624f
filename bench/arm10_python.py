"""The QD core through Python on the task of hucebot/fast_map-elites (issue 16, "Speed"): the
twin of bench/arm10_bench.cpp (the same arm, grid, emitter, budget and seed), with ask / a
vectorised numpy fitness / tell, one thread.

    PYTHONPATH=build/release/python python3 bench/arm10_python.py [EVALUATIONS [REPS [SEED]]]
"""
import sys
import time

import numpy as np

import ite

JOINTS = 10


def evaluate_arm(g):
    """(n, 10) genomes -> fitness (n,) = -variance of the angles, descriptors (n, 2)."""
    a = (g - 0.5) * np.pi
    heading = np.cumsum(a, axis=1)
    x = np.cos(heading).sum(axis=1) / JOINTS
    y = np.sin(heading).sum(axis=1) / JOINTS
    return -a.var(axis=1), np.column_stack((0.5 * (x + 1.0), 0.5 * (y + 1.0)))


def run_once(evaluations, seed):
    me = ite.MapElites(ite.Grid([64, 64], [0, 0], [1, 1], binning="uniform"),
                       ite.IsoLineEmitter(genome_dim=JOINTS, iso_stddev=0.01, line_stddev=0.2),
                       batch_size=128, num_random_init=1000, seed=seed,
                       insertion_rule="elitist", qd_score_offset=-3.0)
    t0 = time.perf_counter()
    while me.num_evaluations < evaluations:
        x = me.ask(max_size=evaluations - me.num_evaluations)
        me.tell(*evaluate_arm(x))
    return time.perf_counter() - t0, me


def main():
    evaluations = int(sys.argv[1]) if len(sys.argv) > 1 else 1_000_000
    reps = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    seed = int(sys.argv[3]) if len(sys.argv) > 3 else 1
    times = []
    for k in range(reps):
        s, me = run_once(evaluations, seed)
        times.append(s)
        print(f"Python run {k + 1}: {s:.3f} s")
    print(f"Python median of {reps}: {sorted(times)[len(times) // 2]:.3f} s for {evaluations} "
          "evaluations")
    stats = me.stats()
    print(f"archive: {stats['num_elites']} elites, coverage {stats['coverage']:.4f}, "
          f"qd_score {stats['qd_score']:.6f}")


if __name__ == "__main__":
    main()
