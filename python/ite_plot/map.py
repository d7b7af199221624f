"""ite plot map: a behaviour-performance map coloured by fitness (called by `ite plot map`)."""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import numpy as np  # noqa: E402

import common  # noqa: E402
import layout  # noqa: E402
from common import plt  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--csv", required=True, help="cell,c0..,fitness")
    ap.add_argument("--out", required=True)
    ap.add_argument("--title", default="")
    ap.add_argument("--robot", default="")
    ap.add_argument("--num-cells", type=int, default=0)
    ap.add_argument("--layout", choices=["grid", "scatter"], required=True)
    ap.add_argument("--cells-per-dim", default="")
    ap.add_argument("--x-labels", default="", help="bin centres of dimension 0, comma-separated")
    ap.add_argument("--y-labels", default="", help="bin centres of dimension 1, comma-separated")
    ap.add_argument("--bounds", default="", help="2-D grids: lower0,upper0,lower1,upper1")
    a = ap.parse_args()

    rows = common.read_csv(a.csv, required=["cell", "fitness"])
    if not rows:
        common.fail(f"{a.csv}: no entries")
    dims = sorted((k for k in rows[0] if k.startswith("c") and k[1:].isdigit()),
                  key=lambda k: int(k[1:]))
    coords = np.array([[float(r[d]) for d in dims] for r in rows])
    fitness = np.array([float(r["fitness"]) for r in rows])
    coverage = f", coverage {100.0 * len(rows) / a.num_cells:.1f} %" if a.num_cells else ""
    stats = (f"best {fitness.max():.2f}, median {np.median(fitness):.2f}{coverage}")

    if a.layout == "grid":
        cpd = [int(v) for v in a.cells_per_dim.split(",")]
        img = layout.image(coords.astype(np.int64), fitness, cpd)
        rows_px, cols_px = img.shape
        size = 9 if len(cpd) > 2 else 7
        fig, ax = plt.subplots(figsize=(size, size * rows_px / cols_px + 0.8))
        cmap = plt.get_cmap("viridis").copy()
        cmap.set_bad("white")
        if len(cpd) == 2 and a.bounds:
            lo0, hi0, lo1, hi1 = (float(v) for v in a.bounds.split(","))
            im = ax.imshow(img, origin="lower", cmap=cmap, interpolation="nearest",
                           extent=(lo0, hi0, lo1, hi1))
            if a.robot == "arm":
                ax.set_xlabel("end-effector x (m)")
                ax.set_ylabel("end-effector y (m)")
                ax.plot([0], [0], marker="o", color="red", ms=5)  # the arm's base
            else:
                layout.axis_labels(ax, 2, a.robot)
        else:
            im = ax.imshow(img, origin="lower", cmap=cmap, interpolation="nearest")
            layout.draw_block_lines(ax, cpd)
            layout.axis_labels(ax, len(cpd), a.robot)
            layout.outer_ticks(ax, cpd, a.x_labels.split(",") if a.x_labels else [],
                               a.y_labels.split(",") if a.y_labels else [])
    else:
        fig, ax = plt.subplots(figsize=(8, 7))
        order = np.argsort(fitness)
        im = ax.scatter(coords[order, 0], coords[order, 1], c=fitness[order], s=6,
                        cmap="viridis")
        ax.set_xlabel("descriptor 0")
        ax.set_ylabel("descriptor 1")
    cb = fig.colorbar(im, ax=ax, shrink=0.8)
    labels = {"hexapod": "distance walked in 5 s (m)",
              "arm": "- variance of the joint angles (straighter is better)"}
    cb.set_label(labels.get(a.robot, "performance (fitness)"))
    ax.set_title(f"{a.title}\n{stats}; empty cells white", fontsize=9)
    common.save(fig, a.out)


if __name__ == "__main__":
    main()
