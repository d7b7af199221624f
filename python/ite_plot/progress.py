"""ite plot progress: coverage, QD-score and best/mean fitness of an `ite map` run's stats.csv."""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402
from common import plt  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--stats", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--title", default="")
    a = ap.parse_args()
    need = ["evaluations", "coverage", "best", "mean", "qd_score"]
    rows = common.read_csv(a.stats, required=need)
    if not rows:
        common.fail(f"{a.stats}: no generations recorded yet")
    try:
        ev = [int(r["evaluations"]) for r in rows]
        cov = [100.0 * float(r["coverage"]) for r in rows]
        best = [float(r["best"]) for r in rows]
        mean = [float(r["mean"]) for r in rows]
        qd = [float(r["qd_score"]) for r in rows]
    except ValueError as e:
        common.fail(f"{a.stats}: a value is not a number ({e})")
    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
    axes[0].plot(ev, cov, color="tab:blue")
    axes[0].set_ylabel("coverage (% of cells filled)")
    axes[1].plot(ev, qd, color="tab:green")
    axes[1].set_ylabel("QD-score (sum of fitness - offset)")
    axes[2].plot(ev, best, color="tab:red", label="best")
    axes[2].plot(ev, mean, color="tab:orange", label="mean over filled cells")
    axes[2].set_ylabel("fitness")
    axes[2].legend(loc="lower right")
    for ax in axes:
        ax.set_xlabel("evaluations")
        ax.grid(alpha=0.3)
        ax.ticklabel_format(axis="x", style="sci", scilimits=(0, 3))
    fig.suptitle(f"{a.title}: {ev[-1]} evaluations, coverage {cov[-1]:.1f} %, "
                 f"best {best[-1]:.2f}, mean {mean[-1]:.2f}", fontsize=10)
    fig.tight_layout()
    common.save(fig, a.out)


if __name__ == "__main__":
    main()
