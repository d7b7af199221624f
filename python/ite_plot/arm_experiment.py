"""Figures of `ite experiment arm`, in the style of Extended Data Fig. 7e-g of Cully et al. 2015:
per damage condition, IT&E against plain Bayesian optimisation -- (e) trials to reach the target
(box plots; runs that never reached it are drawn at trials + 1), (f) distance to the target after
all trials (box plots), (g) success rates (bars).

usage: arm_experiment.py RAW_CSV OUT_STEM   (writes OUT_STEM.png and OUT_STEM.svg)
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from ite_plot.common import fail, plt, read_csv, save, write_report  # noqa: E402

COLUMNS = ("condition_index", "condition", "replicate", "method", "success", "trials_to_success",
           "distance_after_trials_m", "trials")
METHODS = (("ite", "IT&E", "#1f77b4"), ("bo", "Bayesian optimisation", "#d62728"))


def main(argv):
    if len(argv) != 3:
        fail("usage: arm_experiment.py RAW_CSV OUT_STEM")
    raw, stem = argv[1], argv[2]
    rows = read_csv(raw, COLUMNS)
    if not rows:
        fail(f"{raw}: no rows")
    names = {}
    data = {}
    for r in rows:
        try:
            c = int(r["condition_index"])
            success = r["success"] == "1"
            budget = int(r["trials"])
            trials = int(r["trials_to_success"]) if success else budget + 1
            distance = float(r["distance_after_trials_m"])
        except ValueError as e:
            fail(f"{raw}: bad value ({e})")
        names[c] = r["condition"]
        d = data.setdefault((c, r["method"]), {"trials": [], "distance": [], "success": 0, "n": 0})
        d["trials"].append(trials)
        d["distance"].append(100.0 * distance)
        d["success"] += int(success)
        d["n"] += 1
    for ext in (".png", ".svg"):  # save() closes the figure: draw it once per format
        save(figure(names, data, rows), stem + ext)
    report(names, data, stem)


def report(names, data, stem):
    """report.md / report.html beside the figure: the paper's claims (Extended Data Fig. 7) and
    ours, per condition."""
    import statistics

    folder = os.path.dirname(os.path.abspath(stem))
    fig = os.path.basename(stem) + ".png"

    def pooled(method):
        runs = [d for (c, m), d in data.items() if m == method]
        n = sum(d["n"] for d in runs)
        success = sum(d["success"] for d in runs)
        trials = [t for d in runs for t in d["trials"]]
        dist = [x for d in runs for x in d["distance"]]
        return n, success / n if n else 0.0, statistics.median(trials), statistics.median(dist)

    n_i, s_i, t_i, d_i = pooled("ite")
    n_b, s_b, t_b, d_b = pooled("bo")
    lines = ["# ite experiment arm: the planar arm (Extended Data Fig. 7)", "",
             f"{len(names)} damage conditions, {n_i} IT&E and {n_b} plain-BO runs; a failed "
             "run counts as budget + 1 trials.", "",
             "## The paper's claims and ours", "", "| the paper | ours | |", "|---|---|---|",
             f"| IT&E reaches the target (within 5 cm) more often than plain BO | {100 * s_i:.0f} % "
             f"vs {100 * s_b:.0f} % | {'agrees' if s_i > s_b else 'differs'} |",
             f"| IT&E needs fewer trials than plain BO | median {t_i:g} vs {t_b:g} trials | "
             f"{'agrees' if t_i < t_b else 'differs'} |",
             f"| IT&E ends closer to the target after the budget | median {d_i:.1f} cm vs "
             f"{d_b:.1f} cm | {'agrees' if d_i < d_b else 'differs'} |",
             "", "## Figure", "", f"![{fig}]({fig})", "", "## Per condition", "",
             "| condition | IT&E success | BO success | IT&E median trials | BO median trials |",
             "|---|---|---|---|---|"]
    for c in sorted(names):
        i = data.get((c, "ite"), {"n": 0})
        b = data.get((c, "bo"), {"n": 0})
        def rate(d):
            return f"{100 * d['success'] / d['n']:.0f} %" if d["n"] else "-"
        def med(d):
            return f"{statistics.median(d['trials']):g}" if d["n"] else "-"
        lines.append(f"| {names[c]} | {rate(i)} | {rate(b)} | {med(i)} | {med(b)} |")
    lines += ["", "Raw results: `raw.csv`; summary: `summary.csv`, `summary.json`.", ""]
    write_report(folder, lines)


def figure(names, data, rows):
    """The three panels (e, f, g) of the figure."""
    conditions = sorted(names)
    labels = [names[c].replace(",", "\n") for c in conditions]
    x = list(range(len(conditions)))
    width = 0.38

    fig, axes = plt.subplots(3, 1, figsize=(13, 11), sharex=True)
    for k, (key, label, colour) in enumerate(METHODS):
        pos = [i + (k - 0.5) * width for i in x]
        for ax, what in ((axes[0], "trials"), (axes[1], "distance")):
            values = [data.get((c, key), {what: []})[what] for c in conditions]
            ax.boxplot(values, positions=pos, widths=width * 0.9, patch_artist=True,
                       boxprops={"facecolor": colour, "alpha": 0.45, "edgecolor": colour},
                       medianprops={"color": "black"}, whiskerprops={"color": colour},
                       capprops={"color": colour},
                       flierprops={"marker": ".", "markeredgecolor": colour, "markersize": 4},
                       manage_ticks=False)
        rates = [100.0 * data[(c, key)]["success"] / data[(c, key)]["n"] if (c, key) in data
                 else 0.0 for c in conditions]
        axes[2].bar(pos, rates, width * 0.9, color=colour, alpha=0.75, label=label)
    budget = int(rows[0]["trials"])
    axes[0].axhline(budget + 0.5, color="grey", lw=0.8, ls=":")
    axes[0].set_ylabel(f"trials to reach the target\n({budget + 1} = not reached)")
    axes[0].set_title("(e) trials to success (within 5 cm)", loc="left")
    axes[1].axhline(5.0, color="grey", lw=0.8, ls=":")
    axes[1].set_ylabel(f"distance after {budget} trials (cm)")
    axes[1].set_title(f"(f) accuracy after {budget} trials", loc="left")
    axes[2].set_ylabel("success rate (%)")
    axes[2].set_ylim(0, 105)
    axes[2].set_title("(g) success rate", loc="left")
    axes[2].legend(loc="lower right")
    axes[2].set_xticks(x)
    axes[2].set_xticklabels(labels, fontsize=8)
    replicates = max(d["n"] for d in data.values())
    fig.suptitle(f"Planar arm: IT&E vs Bayesian optimisation, {len(conditions)} damage "
                 f"conditions x {replicates} replicates")
    fig.tight_layout()
    return fig


if __name__ == "__main__":
    main(sys.argv)
