"""Example 1: the shipped hexapod map (data/maps/hexapod_duty) in numpy, and two heat maps.

    PYTHONPATH=build/release/python python3 examples/python/hexapod_map.py --out /tmp/ex1

Writes OUT/hexapod_map.png (ite plot map's figure: the 6-D grid as nested 5 x 5 blocks) and
OUT/hexapod_map_legs01.png (the best distance for each duty factor of legs 0 and 1, over the
other four legs, with numpy).
"""
import argparse
import os

import numpy as np

import ite

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--map", default=os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                              "..", "..", "data", "maps", "hexapod_duty"))
ap.add_argument("--out", default=".")
a = ap.parse_args()

m = ite.Map.load(a.map)
print(m)
print(f"genomes {m.genomes.shape}, descriptors {m.descriptors.shape}, "
      f"coverage {m.stats()['coverage']:.1%}, {m.info['evaluations']} evaluations")
best = int(np.argmax(m.fitness))
print(f"best gait: {m.fitness[best]:.2f} m in 5 s, cell {m.cells[best]}, duty factors "
      + " ".join(f"{v:.2f}" for v in m.descriptors[best]))
walkers = m.fitness > 1.0
print(f"{walkers.sum()} controllers walk more than 1 m; their mean duty factors: "
      + " ".join(f"{v:.2f}" for v in m.descriptors[walkers].mean(axis=0)))

os.makedirs(a.out, exist_ok=True)
ite.plot.map(m, os.path.join(a.out, "hexapod_map.png"))

# numpy: the best distance per (leg 0, leg 1) duty-factor bin, over the other four legs
grid = m.cell_space
bins = np.array([grid.multi_index(int(c))[:2] for c in m.cells])
best01 = np.full((5, 5), np.nan)
for (i, j), f in zip(bins, m.fitness):
    best01[j, i] = f if np.isnan(best01[j, i]) else max(best01[j, i], f)
plt = ite.plot.common.plt
fig, ax = plt.subplots(figsize=(5, 4.2))
im = ax.imshow(best01, origin="lower", extent=(-0.125, 1.125, -0.125, 1.125), cmap="viridis")
ax.set_xlabel("duty factor, leg 0")
ax.set_ylabel("duty factor, leg 1")
fig.colorbar(im, ax=ax).set_label("best distance in 5 s (m)")
ax.set_title("shipped hexapod map: best over legs 2-5", fontsize=9)
ite.plot.common.save(fig, os.path.join(a.out, "hexapod_map_legs01.png"))
print(f"figures in {a.out}/: hexapod_map.png hexapod_map_legs01.png")
