"""Example 2: a Python fitness function mapped with MAP-Elites ask/tell on a CVT.

    PYTHONPATH=build/release/python python3 examples/python/rastrigin_cvt.py --out /tmp/ex2

The 10-D Rastrigin function (genes in [0, 1] scaled to [-5.12, 5.12]; fitness = -Rastrigin,
0 is the optimum) with a 2-D descriptor (the first two genes), 1,000 CVT cells, Iso+LineDD,
50,000 evaluations in batches of 100, vectorised with numpy as pyribs' scheduler would be
driven. Writes OUT/rastrigin_map (an ite map) and OUT/rastrigin_map.npz.
"""
import argparse
import os
import time

import numpy as np

import ite

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--evals", type=int, default=50_000)
ap.add_argument("--out", default=".")
a = ap.parse_args()


def rastrigin(genomes):
    """(n, 10) genes in [0, 1] -> fitness (n,), descriptors (n, 2)."""
    x = (genomes - 0.5) * 10.24
    f = -(10.0 * x.shape[1] + np.sum(x * x - 10.0 * np.cos(2.0 * np.pi * x), axis=1))
    return f, genomes[:, :2]


cells = ite.Cvt(1000, [0.0, 0.0], [1.0, 1.0], num_samples=50_000, seed=1, threads=2)
me = ite.MapElites(cells, ite.IsoLineEmitter(genome_dim=10), batch_size=100,
                   num_random_init=500, seed=1, insertion_rule="elitist",
                   qd_score_offset=-500.0)
start = time.perf_counter()
while me.num_evaluations < a.evals:
    genomes = me.ask()
    fitness, descriptors = rastrigin(genomes)
    me.tell(fitness, descriptors)
    if me.num_generations % 100 == 0:
        s = me.stats()
        print(f"{me.num_evaluations:7d} evaluations: coverage {s['coverage']:.1%}, "
              f"best {s['best_fitness']:.2f}, QD score {s['qd_score']:.0f}")
elapsed = time.perf_counter() - start
print(f"{me.num_evaluations} evaluations in {elapsed:.2f} s "
      f"({me.num_evaluations / elapsed:,.0f} per second, Python fitness included)")

os.makedirs(a.out, exist_ok=True)
archive = me.to_map(robot="rastrigin", descriptor="genes01")
archive.save(os.path.join(a.out, "rastrigin_map"))
np.savez(os.path.join(a.out, "rastrigin_map.npz"), genomes=archive.genomes,
         descriptors=archive.descriptors, fitness=archive.fitness, cells=archive.cells,
         centroids=cells.centroids, history=me.history)
print(f"{len(archive)} elites in {a.out}/rastrigin_map and rastrigin_map.npz")
