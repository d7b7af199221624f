#!/usr/bin/env python3
"""What a map run's curves say about larger budgets (docs/map_building.md).

For each run folder of `ite map`, fits its stats rows between --from and --to evaluations:
coverage linear in log(evaluations), fitness sum (the QD score with offset 0) and best fitness
as power laws (linear in log-log), and prints the fits, the values they project at --at budgets
and the budgets at which they reach the --goal. A projection of one run's curve, not a
measurement: the curves bend (coverage saturates), so the further out, the rougher.

    PYTHONPATH=build/release/python python3 scripts/map_projection.py \\
        data/map_building/runs/iso_cma_opt_s1 --from 100000 --at 500000 --at 1000000

Reads the runs with ite.read_map_run_stats (the library's reader of run folders).
"""
import argparse
import math
import sys

import numpy as np

import ite


def fit(x, y):
    """Least-squares line y = a + b x: (a, b)."""
    b, a = np.polyfit(x, y, 1)
    return a, b


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("runs", nargs="+", help="run folders of ite map")
    p.add_argument("--from", dest="lo", type=int, default=30000,
                   help="fit the rows from this many evaluations (default 30000)")
    p.add_argument("--to", dest="hi", type=int, default=None,
                   help="fit the rows up to this many evaluations (default: the last)")
    p.add_argument("--at", type=int, action="append", default=None,
                   help="project at this budget (repeatable; default 500000 and 1000000)")
    p.add_argument("--goal", nargs=3, type=float, default=[0.80, 2.0, 12000.0],
                   metavar=("COVERAGE", "BEST", "FITNESS_SUM"),
                   help="the budgets to reach these (default: issue 14's 0.80 2.0 12000)")
    args = p.parse_args(argv)
    at = args.at or [500000, 1000000]
    goal_cov, goal_best, goal_sum = args.goal

    for run in args.runs:
        try:
            s = ite.read_map_run_stats(run)
        except ite.Error as e:
            print(f"map_projection: {e}", file=sys.stderr)
            return 2
        h = s.history
        hi = args.hi if args.hi is not None else int(h["evaluations"][-1])
        rows = (h["evaluations"] >= args.lo) & (h["evaluations"] <= hi)
        if rows.sum() < 3:
            print(f"map_projection: {run}: {int(rows.sum())} stats rows between {args.lo} and "
                  f"{hi} evaluations, expected at least 3 to fit", file=sys.stderr)
            return 2
        n = h["evaluations"][rows].astype(float)
        if np.any(h["fitness_sum"][rows] <= 0) or np.any(h["best"][rows] <= 0):
            print(f"map_projection: {run}: fitness sum or best <= 0 in the rows fitted; a power "
                  "law needs positive values", file=sys.stderr)
            return 2
        ln = np.log(n)
        c0, c1 = fit(ln, h["coverage"][rows])
        s0, s1 = fit(ln, np.log(h["fitness_sum"][rows]))
        b0, b1 = fit(ln, np.log(h["best"][rows]))
        last = int(np.nonzero(rows)[0][-1])
        print(f"{s.name}: fitted on {int(rows.sum())} rows, {int(n[0])}-{int(n[-1])} evaluations "
              f"(last: {100 * h['coverage'][last]:.1f} %, fitness sum "
              f"{h['fitness_sum'][last]:,.0f}, best {h['best'][last]:.2f})")
        print(f"  coverage {100 * c1:+.1f} points per e-fold; fitness sum ~ evals^{s1:.2f}; "
              f"best ~ evals^{b1:.3f}")
        for budget in at:
            x = math.log(budget)
            print(f"  at {budget:>9,}: coverage {100 * min(1.0, c0 + c1 * x):.0f} %, fitness sum "
                  f"{math.exp(s0 + s1 * x):,.0f}, best {math.exp(b0 + b1 * x):.2f}")

        upto = h["evaluations"] <= hi

        def reach(column, a, b, target, log_target):
            # a goal the run has met is measured, not projected
            met = np.nonzero(upto & (h[column] >= target))[0]
            if len(met):
                return f"reached at {int(h['evaluations'][met[0]]):,} (measured)"
            y = math.log(target) if log_target else target
            if b <= 0:
                return "not on this curve"
            return f"{math.exp((y - a) / b):,.0f}"

        print(f"  evaluations to reach coverage {100 * goal_cov:.0f} %: "
              f"{reach('coverage', c0, c1, goal_cov, False)}; fitness sum {goal_sum:,.0f}: "
              f"{reach('fitness_sum', s0, s1, goal_sum, True)}; best {goal_best:g}: "
              f"{reach('best', b0, b1, goal_best, True)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
