"""ite plot compare: several `ite map` runs in one figure.

Coverage, fitness sum over the elites (QD-score with offset 0) and best fitness, against
evaluations (top row) and against CPU time (bottom row). Runs of one group (seeds) are drawn as
their median with the min-max range shaded, on a common grid (linear interpolation between the
stats rows) over the span all of them reached. The numbers come from `ite plot compare`: one
CSV row per run and generation (group,run,evaluations,coverage_pct,fitness_sum,best,hours;
hours empty for a run left out of the time row).
"""
import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402
from common import plt  # noqa: E402

# the paper's hexapod maps at 40 M evaluations (Cully et al. 2015; ../shared/ITE_SPEC.md)
PAPER = {"coverage_pct": (84.0, 84.0), "fitness_sum": (16000.0, 16350.0), "best": (2.1, 2.3)}
PANELS = [("coverage_pct", "coverage (% of cells filled)"),
          ("fitness_sum", "fitness sum over elites (QD-score, offset 0)"),
          ("best", "best fitness")]
GRID_POINTS = 400


def read_runs(path):
    """{group: {run: {column: np.array}}} in the order of the file."""
    need = ["group", "run", "evaluations", "coverage_pct", "fitness_sum", "best", "hours"]
    rows = common.read_csv(path, required=need)
    if not rows:
        common.fail(f"{path}: no rows")
    groups = {}
    for line, r in enumerate(rows, start=2):
        run = groups.setdefault(r["group"], {}).setdefault(r["run"], {c: [] for c in need[2:]})
        for c in need[2:]:
            v = r[c]
            try:
                run[c].append(float(v) if v != "" else np.nan)
            except ValueError:
                common.fail(f"{path}:{line}: column '{c}' is '{v}', expected a number")
    for runs in groups.values():
        for run in runs.values():
            for c in run:
                run[c] = np.asarray(run[c], dtype=float)
    return groups


def band(runs, x_key, y_key):
    """(grid, median, min, max) of the runs' y on a common x grid, or None when they share no
    span of x."""
    xs = [r[x_key] for r in runs]
    lo = max(x[0] for x in xs)
    hi = min(x[-1] for x in xs)
    if not hi > lo:
        return None
    grid = np.linspace(lo, hi, GRID_POINTS)
    ys = np.array([np.interp(grid, r[x_key], r[y_key]) for r in runs])
    return grid, np.median(ys, axis=0), ys.min(axis=0), ys.max(axis=0)


def draw(ax, runs, x_key, y_key, color, label):
    """Draws one group: a line for a single run, median + min-max range for several."""
    runs = [r for r in runs if np.all(np.isfinite(r[x_key]))]
    if not runs:
        return
    if len(runs) > 1:
        b = band(runs, x_key, y_key)
        if b is not None:
            grid, med, lo, hi = b
            ax.fill_between(grid, lo, hi, color=color, alpha=0.25, linewidth=0)
            ax.plot(grid, med, color=color, label=label)
            return
    for k, r in enumerate(runs):  # one run, or runs with no common span: each on its own
        ax.plot(r[x_key], r[y_key], color=color, label=label if k == 0 else None)


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--data", required=True)
    ap.add_argument("--out", action="append", required=True)
    ap.add_argument("--time", choices=["cpu", "wall"], default="cpu")
    ap.add_argument("--note", action="append", default=[])
    ap.add_argument("--paper", action="store_true")
    ap.add_argument("--fitness-unit", default="")
    a = ap.parse_args()
    groups = read_runs(a.data)

    fig, axes = plt.subplots(2, 3, figsize=(15, 8.5))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    time_label = ("CPU time (h, all threads)" if a.time == "cpu"
                  else "wall-clock time (h; no cpu_s in these runs)")
    for g, (name, runs) in enumerate(groups.items()):
        color = colors[g % len(colors)]
        rs = list(runs.values())
        label = name if len(rs) == 1 else f"{name} ({len(rs)} runs: median, min-max)"
        for col, (key, _) in enumerate(PANELS):
            draw(axes[0][col], rs, "evaluations", key, color, label)
            draw(axes[1][col], rs, "hours", key, color, label)
    unit = f" ({a.fitness_unit})" if a.fitness_unit else ""
    for col, (key, ylabel) in enumerate(PANELS):
        ylabel += unit if key != "coverage_pct" else ""
        for row in range(2):
            ax = axes[row][col]
            if a.paper:
                lo, hi = PAPER[key]
                text = "paper, 40 M evaluations"
                if lo == hi:
                    ax.axhline(lo, color="black", linestyle="--", linewidth=1, label=text)
                else:
                    ax.axhspan(lo, hi, color="black", alpha=0.12, label=text)
                ax.annotate(f"paper: {lo:g}" + (f"-{hi:g}" if hi != lo else ""),
                            xy=(0.01, hi), xycoords=("axes fraction", "data"),
                            xytext=(0, 2), textcoords="offset points", fontsize=7,
                            va="bottom", color="dimgray")
            ax.set_ylabel(ylabel)
            ax.set_xlabel("evaluations" if row == 0 else time_label)
            ax.grid(alpha=0.3)
            if row == 0:
                ax.ticklabel_format(axis="x", style="sci", scilimits=(0, 3))
    handles, labels = axes[0][0].get_legend_handles_labels()
    if not handles:
        handles, labels = axes[1][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper center", ncol=min(4, len(labels)), fontsize=9,
               frameon=False, bbox_to_anchor=(0.5, 1.0))
    fig.tight_layout(rect=(0, 0.03 * len(a.note), 1, 0.95))
    for k, note in enumerate(a.note):
        fig.text(0.01, 0.005 + 0.025 * (len(a.note) - 1 - k), f"note: {note}", fontsize=8,
                 color="dimgray")
    common.save_many(fig, a.out)


if __name__ == "__main__":
    main()
