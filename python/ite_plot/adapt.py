"""ite plot adapt: the predicted performance over the map after each trial of an adaptation, with
the entries tested so far and an arrow to the next one (Extended Data Fig. 5/6 of Cully et al.).

Writes predicted.png/.svg (one colour scale for all panels) and predicted_normalised.png/.svg
(each panel divided by its own maximum, as the paper's normalised maps).
"""
import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import numpy as np  # noqa: E402

import common  # noqa: E402
import layout  # noqa: E402
from common import plt  # noqa: E402


def load(a):
    rows = common.read_csv(a.means, required=["entry", "mean0"])
    tested = common.read_csv(a.tested, required=["trial", "entry", "observed"])
    if not rows or not tested:
        common.fail(f"{a.means} / {a.tested}: nothing to draw")
    dims = sorted((k for k in rows[0] if k.startswith("c") and k[1:].isdigit()),
                  key=lambda k: int(k[1:]))
    steps = sorted((k for k in rows[0] if k.startswith("mean")), key=lambda k: int(k[4:]))
    coords = np.array([[float(r[d]) for d in dims] for r in rows])
    means = np.array([[float(r[s]) for s in steps] for r in rows])  # entries x steps
    t_coords = np.array([[float(r[d]) for d in dims] for r in tested])
    t_obs = np.array([float(r["observed"]) for r in tested])
    return coords, means, t_coords, t_obs


def positions(coords, a):
    if a.layout == "grid":
        cpd = [int(v) for v in a.cells_per_dim.split(",")]
        x, y = layout.flat_xy(coords.astype(np.int64), cpd)
        return x.astype(float), y.astype(float), cpd
    return coords[:, 0], coords[:, 1], None


def figure(coords, means, t_coords, t_obs, a, normalised):
    num_steps = means.shape[1]
    cols = min(5, num_steps)
    rows = math.ceil(num_steps / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.0 * cols, 3.1 * rows + 0.6), squeeze=False)
    px, py, cpd = positions(coords, a)
    tx, ty, _ = positions(t_coords, a)
    if normalised:
        maxima = means.max(axis=0)
        scale = np.where(maxima > 0, maxima, 1.0)
        values = means / scale
        vmin, vmax = np.nanpercentile(values, 2), 1.0
        label = "predicted performance / its maximum"
    else:
        values = means
        # a few very poor predictions would squash the scale: clip at the 2nd percentile
        vmin, vmax = np.nanpercentile(values, 2), np.nanmax(values)
        label = "predicted performance"
    cmap = plt.get_cmap("viridis").copy()
    cmap.set_bad("white")
    im = None
    for k in range(rows * cols):
        ax = axes[k // cols][k % cols]
        ax.set_xticks([])
        ax.set_yticks([])
        if k >= num_steps:
            ax.axis("off")
            continue
        if cpd is not None:
            img = layout.image(coords.astype(np.int64), values[:, k], cpd)
            im = ax.imshow(img, origin="lower", cmap=cmap, vmin=vmin, vmax=vmax,
                           interpolation="nearest")
            if len(cpd) > 2:
                layout.draw_block_lines(ax, cpd, color="0.5", levels=1)
        else:
            im = ax.scatter(px, py, c=values[:, k], s=3, cmap=cmap, vmin=vmin, vmax=vmax)
        done = min(k, len(t_obs))
        if done > 0:
            ax.scatter(tx[:done], ty[:done], s=28, facecolors="none", edgecolors="red", lw=1.2)
        if k < len(t_obs):  # the next trial: an arrow from the last tested entry
            ax.scatter([tx[k]], [ty[k]], s=60, marker="*", color="red", edgecolors="black",
                       lw=0.5)
            if k > 0:
                ax.annotate("", xy=(tx[k], ty[k]), xytext=(tx[k - 1], ty[k - 1]),
                            arrowprops=dict(arrowstyle="->", color="red", lw=1.2))
        if k == num_steps - 1 and len(t_obs) > 0:  # the result: the best tested entry
            b = int(np.argmax(t_obs))
            ax.scatter([tx[b]], [ty[b]], s=90, marker="s", facecolors="none", edgecolors="gold",
                       lw=2.0)
        if k == 0:
            title = f"the map (prior), max {means[:, k].max():.2f}"
        else:
            title = f"after trial {k}: observed {t_obs[k - 1]:.2f}\nmax predicted {means[:, k].max():.2f}"
        if k == num_steps - 1 and len(t_obs) > 0:
            title += f"\nbest tested (gold): trial {int(np.argmax(t_obs)) + 1}, {t_obs.max():.2f}"
        ax.set_title(title, fontsize=8)
    fig.colorbar(im, ax=axes, shrink=0.6, label=label)
    kind = "normalised" if normalised else "absolute"
    fig.suptitle(f"{a.title}: predicted performance after each trial ({kind}); red circles: "
                 f"tested, star: the next trial (arrow from the previous one)", fontsize=10)
    return fig


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--means", required=True)
    ap.add_argument("--tested", required=True)
    ap.add_argument("--out-dir", required=True)
    ap.add_argument("--title", default="adaptation")
    ap.add_argument("--layout", choices=["grid", "scatter"], required=True)
    ap.add_argument("--cells-per-dim", default="")
    a = ap.parse_args()
    coords, means, t_coords, t_obs = load(a)
    for normalised, name in ((False, "predicted"), (True, "predicted_normalised")):
        for ext in ("png", "svg"):
            fig = figure(coords, means, t_coords, t_obs, a, normalised)
            common.save(fig, os.path.join(a.out_dir, f"{name}.{ext}"))


if __name__ == "__main__":
    main()
