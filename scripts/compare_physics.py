#!/usr/bin/env python3
"""Compares two `ite eval --json` outputs on the same controllers (e.g. two physics steps, or
ODE against MuJoCo): Pearson r of the fitness over the controllers alive in both, the fraction
landing in the same duty-factor cell, and how often both agree on alive/died.

    scripts/compare_physics.py A.json B.json
"""
import json
import math
import sys


def load(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    a, b = load(sys.argv[1]), load(sys.argv[2])
    if len(a) != len(b):
        sys.exit(f"error: {len(a)} results in {sys.argv[1]}, {len(b)} in {sys.argv[2]}")
    both = [(x, y) for x, y in zip(a, b) if x["alive"] and y["alive"]]
    xs = [x["fitness"] for x, _ in both]
    ys = [y["fitness"] for _, y in both]
    n = len(both)
    mx, my = sum(xs) / n, sum(ys) / n
    sxy = sum((x - mx) * (y - my) for x, y in zip(xs, ys))
    sxx = sum((x - mx) ** 2 for x in xs)
    syy = sum((y - my) ** 2 for y in ys)
    r = sxy / math.sqrt(sxx * syy)
    same = sum(x["cell"] == y["cell"] for x, y in both)
    agree = sum(x["alive"] == y["alive"] for x, y in zip(a, b))
    duty = [abs(p - q) for x, y in both for p, q in zip(x["descriptor"], y["descriptor"])]
    print(f"controllers: {len(a)}, alive in both: {n}, alive/died agree: {agree}/{len(a)}")
    print(f"fitness Pearson r: {r:.3f}")
    print(f"same duty-factor cell: {same}/{n} = {100.0 * same / n:.1f} %")
    print(f"mean |duty factor difference| per leg: {sum(duty) / len(duty):.3f}")
    print(f"mean fitness: {mx:.3f} m vs {my:.3f} m")


if __name__ == "__main__":
    main()
