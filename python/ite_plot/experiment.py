"""Figures and report of an `ite experiment` folder (damage, knockouts, slopes).

Reads DIR/summary.json and DIR/raw.csv; writes DIR/<figure>.png and .svg, DIR/report.md and
DIR/report.html (the figures beside the paper's claims, and whether ours agree).
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import matplotlib.ticker  # noqa: E402
import numpy as np  # noqa: E402

import common  # noqa: E402
from common import plt  # noqa: E402

METHOD_COLOURS = {"ite": "tab:blue", "random": "tab:gray", "bo-noprior": "tab:orange",
                  "bo-params": "tab:green", "policy-gradient": "tab:red"}
METHOD_LABELS = {"ite": "IT&E", "random": "map + random search",
                 "bo-noprior": "BO in behaviour space (no map prior)",
                 "bo-params": "BO in the 36-D controller space",
                 "policy-gradient": "policy gradient (Kohl & Stone 2004)"}


def load(folder):
    try:
        with open(os.path.join(folder, "summary.json")) as f:
            summary = json.load(f)
    except (OSError, ValueError) as e:
        common.fail(f"{folder}/summary.json: cannot read ({e})")
    rows = common.read_csv(os.path.join(folder, "raw.csv"),
                           required=["condition", "method", "trials", "best_measured",
                                     "reference", "curve"])
    for r in rows:
        r["curve"] = [float(v) for v in r["curve"].split(";") if v]
    return summary, rows


def save_both(fig, folder, name):
    """Saves the figure as DIR/NAME.png and DIR/NAME.svg; returns the file names."""
    common.save_many(fig, [os.path.join(folder, f"{name}.png"), os.path.join(folder, f"{name}.svg")])
    return [f"{name}.png", f"{name}.svg"]


def damage_figure(summary, rows, folder):
    conds = [c for c in summary["conditions"] if "ite" in c["methods"]]
    labels = [c["label"] for c in conds]
    fig, axes = plt.subplots(1, 2, figsize=(14, 0.45 * len(conds) + 2), sharey=True)
    perf = [[float(r["best_measured"]) for r in rows
             if r["condition"] == c["condition"] and r["method"] == "ite"] for c in conds]
    trials = [[float(r["trials"]) for r in rows
               if r["condition"] == c["condition"] and r["method"] == "ite"] for c in conds]
    ref = [c["methods"]["ite"]["reference"] for c in conds]
    y = np.arange(len(conds))
    axes[0].boxplot(perf, positions=y, vert=False, widths=0.6, patch_artist=True,
                    boxprops=dict(facecolor="lightsteelblue"), medianprops=dict(color="navy"))
    axes[0].scatter(ref, y, marker="D", color="tab:red", zorder=3, label="reference tripod gait")
    axes[0].set_xlabel("distance walked in 5 s by the gait found (m)")
    axes[0].legend(loc="lower right", fontsize=8)
    axes[1].boxplot(trials, positions=y, vert=False, widths=0.6, patch_artist=True,
                    boxprops=dict(facecolor="lightsteelblue"), medianprops=dict(color="navy"))
    axes[1].set_xlabel("trials until M-BOA stopped")
    axes[0].set_yticks(y)
    axes[0].set_yticklabels(labels)
    axes[0].invert_yaxis()
    for ax in axes:
        ax.grid(axis="x", alpha=0.3)
    fig.suptitle("Adaptation to damage with IT&E (cf. Fig. 3 of Cully et al. 2015): "
                 f"{summary['replicates']} replicates per condition and map", fontsize=10)
    fig.tight_layout()
    return save_both(fig, folder, "damage")


def colour(m, methods):
    if m in METHOD_COLOURS:
        return METHOD_COLOURS[m]
    return plt.get_cmap("tab20")(methods.index(m) % 20)


def knockouts_figures(summary, rows, folder):
    """The knock-outs (or descriptors) figures: best-so-far curves and box plots after 17/150."""
    kind = summary["experiment"]
    seen = []
    for r in rows:
        if r["method"] not in seen:
            seen.append(r["method"])
    methods = [m for m in METHOD_LABELS if m in seen] if kind == "knockouts" else seen
    baseline = summary.get("baseline", "ite")
    budget = max(len(r["curve"]) for r in rows)
    fig, ax = plt.subplots(figsize=(9, 5))
    for m in methods:
        curves = [r["curve"] for r in rows if r["method"] == m]
        length = max(len(c) for c in curves)
        padded = np.array([c + [c[-1]] * (length - len(c)) for c in curves])
        x = np.arange(1, length + 1)
        med = np.median(padded, axis=0)
        lo = np.percentile(padded, 25, axis=0)
        hi = np.percentile(padded, 75, axis=0)
        ax.plot(x, med, color=colour(m, methods), label=METHOD_LABELS.get(m, m))
        ax.fill_between(x, lo, hi, color=colour(m, methods), alpha=0.12)
    for k in (17, 150):
        if k <= budget:
            ax.axvline(k, color="0.5", ls=":", lw=1)
    ax.set_xlabel("trials")
    ax.set_ylabel("performance of the best controller so far (m in 5 s)")
    ax.set_xscale("log")
    ax.xaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    if kind == "knockouts":
        ax.set_title("IT&E and its knock-outs on the six leg removals (cf. Extended Data Fig. 2): "
                     "median, 25-75 %", fontsize=10)
    else:
        ax.set_title("IT&E with maps of each behaviour descriptor, six leg removals (cf. Extended "
                     "Data Fig. 4): median, 25-75 %", fontsize=10)
    files = save_both(fig, folder, f"{kind}_progress")

    checkpoints = sorted({min(k, budget) for k in (17, 150)})
    fig, axes = plt.subplots(1, len(checkpoints), figsize=(6 * len(checkpoints), 5), squeeze=False)
    for ax, k in zip(axes[0], checkpoints):
        data = [[r["curve"][min(k, len(r["curve"])) - 1] for r in rows if r["method"] == m]
                for m in methods]
        bp = ax.boxplot(data, patch_artist=True, widths=0.6)
        for patch, m in zip(bp["boxes"], methods):
            patch.set_facecolor(colour(m, methods))
            patch.set_alpha(0.5)
        ax.set_xticks(range(1, len(methods) + 1))
        ax.set_xticklabels([METHOD_LABELS.get(m, m).split(" (")[0] for m in methods],
                           rotation=25, ha="right", fontsize=8)
        if "reference_median" in summary:
            ax.axhline(summary["reference_median"], color="tab:red", ls="--", lw=1,
                       label="reference gait (median)")
            ax.legend(fontsize=7, loc="lower right")
        ax.set_ylabel("performance (m in 5 s)")
        ax.set_title(f"after {k} trials", fontsize=10)
        ax.grid(axis="y", alpha=0.3)
        pm = summary.get("methods", {})
        for i, m in enumerate(methods):
            p = pm.get(m, {}).get(f"p_vs_{baseline}_after_{k}")
            if p is not None:
                ax.annotate(f"p={p:.2g}", (i + 1, ax.get_ylim()[1]), ha="center", va="top",
                            fontsize=7)
    fig.tight_layout()
    files += save_both(fig, folder, f"{kind}_box")
    return files


def slopes_figure(summary, rows, folder):
    conds = summary["conditions"]
    bases = []
    for c in conds:
        base = c["condition"].split("@")[0]
        if base not in bases:
            bases.append(base)
    cols = min(4, len(bases))
    nrows = (len(bases) + cols - 1) // cols
    fig, axes = plt.subplots(nrows, cols, figsize=(4 * cols, 3.2 * nrows), squeeze=False,
                             sharey=True)
    for i, base in enumerate(bases):
        ax = axes[i // cols][i % cols]
        cs = [c for c in conds if c["condition"].split("@")[0] == base and "ite" in c["methods"]]
        slopes = [c["slope_deg"] for c in cs]
        med = [c["methods"]["ite"]["performance"]["median"] for c in cs]
        lo = [c["methods"]["ite"]["performance"]["q25"] for c in cs]
        hi = [c["methods"]["ite"]["performance"]["q75"] for c in cs]
        ref = [c["methods"]["ite"]["reference"] for c in cs]
        ax.plot(slopes, med, "o-", color="tab:blue", label="IT&E")
        ax.fill_between(slopes, lo, hi, color="tab:blue", alpha=0.2)
        ax.plot(slopes, ref, "s--", color="tab:red", label="reference gait")
        ax.set_title(cs[0]["label"].split(",")[0] if cs else base, fontsize=9)
        ax.set_xlabel("slope (degrees)")
        ax.grid(alpha=0.3)
        if i % cols == 0:
            ax.set_ylabel("m in 5 s")
        if i == 0:
            ax.legend(fontsize=7)
    for j in range(len(bases), nrows * cols):
        axes[j // cols][j % cols].axis("off")
    fig.suptitle("Slopes (cf. Extended Data Fig. 3): IT&E (median, 25-75 %) vs the reference "
                 "gait", fontsize=10)
    fig.tight_layout()
    return save_both(fig, folder, "slopes")


def report(summary, figures, folder):
    name = summary["experiment"]
    title = {"damage": "Adaptation to damage (Fig. 3)",
             "knockouts": "IT&E and its knock-outs (Extended Data Fig. 2)",
             "slopes": "Slopes (Extended Data Fig. 3)",
             "descriptors": "Alternative behaviour descriptors (Extended Data Fig. 4)"}.get(name, name)
    lines = [f"# ite experiment {name}: {title}", "",
             f"Scale: {summary['scale']}; {summary['adaptations']} adaptations; maps: "
             + ", ".join(summary["maps"]) + f"; replicates per condition and map: "
             f"{summary['replicates']}; trial budget {summary['budget']}"
             + (" (M-BOA's stop criterion on)" if summary["stop_criterion"] else
                " (every method runs the whole budget)") + ".", "",
             "## The paper's claims and ours", "",
             "| the paper | ours | |", "|---|---|---|"]
    for c in summary["claims"]:
        lines.append(f"| {c['paper']} | {c['ours']} | {'agrees' if c['agrees'] else 'differs'} |")
    lines += ["", "## Figures", ""]
    for f in figures:
        if f.endswith(".png"):
            lines += [f"![{f}]({f})", ""]
    lines += ["## Per condition", "", "| condition | method | n | median trials | median "
              "performance (m) | 25-75 % | reference gait (m) | beats the reference |",
              "|---|---|---|---|---|---|---|---|"]
    for c in summary["conditions"]:
        for m, s in c["methods"].items():
            p = s["performance"]
            lines.append(f"| {c['label']} | {m} | {s['n']} | {s['trials']['median']:g} | "
                         f"{p['median']:.2f} | {p['q25']:.2f}-{p['q75']:.2f} | "
                         f"{s['reference']:.2f} | {s['beats_reference']}/{s['n']} |")
    if "methods" in summary:
        b = summary.get("baseline", "ite")
        bl = METHOD_LABELS.get(b, b)
        lines += ["", "## Pooled over the leg removals", "",
                  f"| method | n | median after 17 | median after 150 | p vs {bl} (17) | "
                  f"p vs {bl} (150) |", "|---|---|---|---|---|---|"]
        for m, s in summary["methods"].items():
            def g(key, fmt="{:.2f}"):
                return fmt.format(s[key]) if key in s else "-"
            lines.append(f"| {METHOD_LABELS.get(m, m)} | {s['n']} | {g('median_after_17')} | "
                         f"{g('median_after_150')} | {g(f'p_vs_{b}_after_17', '{:.3g}')} | "
                         f"{g(f'p_vs_{b}_after_150', '{:.3g}')} |")
    lines += ["", "Raw results: `raw.csv` (one adaptation per row; `curve` = the true performance "
              "of the best-observed controller after each trial). Summary: `summary.csv`, "
              "`summary.json`.", ""]
    common.write_report(folder, lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--dir", required=True)
    a = ap.parse_args()
    summary, rows = load(a.dir)
    if not rows:
        common.fail(f"{a.dir}/raw.csv: no adaptations recorded")
    kind = summary["experiment"]
    if kind == "damage":
        figures = damage_figure(summary, rows, a.dir)
    elif kind in ("knockouts", "descriptors"):
        figures = knockouts_figures(summary, rows, a.dir)
    elif kind == "slopes":
        figures = slopes_figure(summary, rows, a.dir)
    else:
        common.fail(f"{a.dir}/summary.json: unknown experiment '{kind}'")
    report(summary, figures, a.dir)


if __name__ == "__main__":
    main()
