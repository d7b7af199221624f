#!/usr/bin/env python3
"""The paper's adaptation experiment in shape: for each damage and seed, run `ite adapt` (M-BOA,
2015 noise) and report the median number of trials, the median performance found and the
reference gait under the same damage.

Usage: scripts/adaptation_experiment.py [--ite build/release/ite] [--map DIR] [--seeds 10]
                                        [--method ite] [--out results.csv]
Prints a Markdown table; --out writes every run as CSV. Standard library only.
"""
import argparse
import json
import os
import statistics
import subprocess

# the six single-leg removals of the paper's simulations, and analogues of its physical
# conditions C2-C6 (C1 is the intact robot)
DAMAGES = [
    ("leg 0 removed", ["missing:0"]),
    ("leg 1 removed", ["missing:1"]),
    ("leg 2 removed", ["missing:2"]),
    ("leg 3 removed (C4)", ["missing:3"]),
    ("leg 4 removed", ["missing:4"]),
    ("leg 5 removed", ["missing:5"]),
    ("C2: leg 5 shortened by half", ["shortened:5"]),
    ("C3: leg 2 unpowered", ["unpowered:2"]),
    ("C5: legs 1 and 4 removed", ["missing:1,missing:4"]),
    ("C6: leg 0 repaired", ["repaired:0"]),
    ("C1: intact", []),
]


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ite", default=os.path.join(here, "..", "build", "release", "ite"))
    ap.add_argument("--map", default=None)
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--method", default="ite")
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    rows = []
    print("| damage | median trials | median performance (m) | reference gait (m) | runs beating the reference |")
    print("|---|---|---|---|---|")
    for label, damage in DAMAGES:
        trials, best, beats, ref = [], [], 0, None
        for seed in range(1, args.seeds + 1):
            cmd = [args.ite, "adapt", "--json", "--quiet", "--seed", str(seed), "--method", args.method]
            if args.map:
                cmd += ["--map", args.map]
            for d in damage:
                cmd += ["--damage", d]
            out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
            r = json.loads(out)
            trials.append(r["trials"])
            best.append(r["best_performance"])
            ref = r["reference_performance"]
            beats += r["best_performance"] > ref
            rows.append((label, seed, r["trials"], r["stopped"], r["best_performance"], ref))
        print(f"| {label} | {statistics.median(trials):g} | {statistics.median(best):.2f} | {ref:.2f} | {beats}/{args.seeds} |")
    if args.out:
        with open(args.out, "w") as f:
            f.write("damage,seed,trials,stopped,best_performance,reference_performance\n")
            for r in rows:
                f.write(",".join(str(x) for x in r) + "\n")


if __name__ == "__main__":
    main()
