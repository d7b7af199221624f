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


W = np.full(JOINTS, 0.5 / JOINTS)  # x and y in [-1, 1] -> [0, 1]


def evaluate_arm(g):
    """(n, 10) genomes -> fitness (n,) = -variance of the angles, descriptors (n, 2).

    The angles are a = (g - 0.5) pi, so var(a) = pi^2 (mean(g^2) - mean(g)^2): two row
    reductions of g instead of numpy's var (five calls); cos and sin go into one (2, n, 10)
    array whose product with W gives both coordinates at once. 0.67x the time of the direct
    transcription (`evaluate_arm_plain`, kept for comparison) on machine A.
    """
    h = np.cumsum((g - 0.5) * np.pi, axis=1)
    trig = np.empty((2,) + g.shape)
    np.cos(h, out=trig[0])
    np.sin(h, out=trig[1])
    descriptors = (trig @ W).T + 0.5
    s = g.sum(axis=1)
    q = np.einsum("ij,ij->i", g, g)
    return (s * s * (1.0 / JOINTS) - q) * (np.pi * np.pi / JOINTS), descriptors


def evaluate_arm_plain(g):
    """The same function, transcribed directly."""
    a = (g - 0.5) * np.pi
    heading = np.cumsum(a, axis=1)
    x = np.cos(heading).sum(axis=1) / JOINTS
    y = np.sin(heading).sum(axis=1) / JOINTS
    return -a.var(axis=1), np.column_stack((0.5 * (x + 1.0), 0.5 * (y + 1.0)))


def run_once(evaluations, seed, evaluate=evaluate_arm):
    me = ite.MapElites(ite.Grid([64, 64], [0, 0], [1, 1], binning="uniform"),
                       ite.IsoLineEmitter(genome_dim=JOINTS, iso_stddev=0.01, line_stddev=0.2),
                       batch_size=128, num_random_init=1000, seed=seed,
                       insertion_rule="elitist", qd_score_offset=-3.0)
    t0 = time.perf_counter()
    while me.num_evaluations < evaluations:
        x = me.ask(max_size=evaluations - me.num_evaluations)
        me.tell(*evaluate(x))
    return time.perf_counter() - t0, me


def main():
    evaluations = int(sys.argv[1]) if len(sys.argv) > 1 else 1_000_000
    reps = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    seed = int(sys.argv[3]) if len(sys.argv) > 3 else 1
    times = {"evaluate_arm": [], "evaluate_arm_plain": []}
    for k in range(reps):  # the two fitness functions interleaved
        for evaluate in (evaluate_arm, evaluate_arm_plain):
            s, me = run_once(evaluations, seed, evaluate)
            times[evaluate.__name__].append(s)
            print(f"Python run {k + 1} ({evaluate.__name__}): {s:.3f} s")
            if evaluate is evaluate_arm:
                stats = me.stats()
    for name, t in times.items():
        print(f"Python median of {reps} ({name}): {sorted(t)[len(t) // 2]:.3f} s for "
              f"{evaluations} evaluations")
    print(f"archive (evaluate_arm): {stats['num_elites']} elites, coverage "
          f"{stats['coverage']:.4f}, qd_score {stats['qd_score']:.6f}")


if __name__ == "__main__":
    main()
