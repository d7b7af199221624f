#!/usr/bin/env python3
"""Step-by-step comparison of `ite eval --telemetry` with the 2015 simulator's per-step traces.

Usage: scripts/compare_traces.py [--traces ../shared/calibration/ode2015_traces] [--ite build/release/ite]
                                 [-- extra ite eval flags]
For each traced controller (index.tsv), runs it through `ite eval --telemetry` and prints the largest
body-position difference after physics steps 1, 10, 100 and the last trial step both simulated, the
first step at which the difference exceeds 1e-9 m, the largest servo-angle reading difference at
step 1, and both outcomes (status, fitness). Standard library only.
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile


def read_tsv(path):
    with open(path) as f:
        return list(csv.DictReader(f, delimiter="\t"))


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--traces", default=os.path.join(here, "..", "..", "shared", "calibration", "ode2015_traces"))
    ap.add_argument("--ite", default=os.path.join(here, "..", "build", "release", "ite"))
    ap.add_argument("extra", nargs="*", help="extra flags for ite eval (after --)")
    args = ap.parse_args()

    index = read_tsv(os.path.join(args.traces, "index.tsv"))
    print(f"{'trace':<16}{'2015':>16}{'ite':>16}{'dpos@1':>10}{'@10':>10}{'@100':>10}{'@last':>10}"
          f"{'first>1e-9':>12}{'dang@1':>10}")
    for entry in index:
        trace = read_tsv(os.path.join(args.traces, entry["file"]))
        params = " ".join(entry[f"p{k}"] for k in range(36))
        with tempfile.TemporaryDirectory() as tmp:
            tel = os.path.join(tmp, "t.csv")
            cmd = [args.ite, "eval", "--params", params, "--telemetry", tel, "--json", "--quiet"]
            if entry["removed"] != "-":
                cmd += ["--damage", ",".join("missing:" + x for x in entry["removed"].split(","))]
            out = subprocess.run(cmd + args.extra, capture_output=True, text=True)
            if out.returncode != 0:
                sys.exit(f"ite failed on {entry['file']}: {out.stderr}")
            result = json.loads(out.stdout.splitlines()[0])
            with open(tel) as f:
                ours = list(csv.DictReader(f))
        by_step = {int(r["step"]): r for r in trace if r["phase"] != "settle"}
        dpos = {}
        first = None
        # telemetry row k-1 is the state after physics step k
        for k, row in enumerate(ours, start=1):
            if k not in by_step:
                break
            ref = by_step[k]
            d = max(abs(float(row[c + "_m"]) - float(ref[c])) for c in "xyz")
            dpos[k] = d
            if first is None and d > 1e-9:
                first = k
        last = max(dpos) if dpos else None
        # servo readings used by step 1 (row 0 of the trace; ite's first telemetry row)
        dang = float("nan")
        if ours:
            diffs = []
            for leg in range(6):
                for j in range(3):
                    ref = by_step[0][f"ang{leg}_{j}"]
                    if ref != "NA":
                        diffs.append(abs(float(ours[0][f"angle{3 * leg + j}_rad"]) - float(ref)))
            dang = max(diffs) if diffs else float("nan")
        theirs = f"{entry['status']} {entry['fitness_m']}"
        mine = f"{'ok' if result['status'] == 'alive' else result['status']} {result['fitness']}"

        def fmt(k):
            return f"{dpos[k]:.1e}" if k in dpos else "-"
        print(f"{entry['file'][:-4]:<16}{theirs:>16}{mine:>16}{fmt(1):>10}{fmt(10):>10}{fmt(100):>10}"
              f"{fmt(last) if last else '-':>10}{str(first) if first else 'none':>12}{dang:>10.1e}")


if __name__ == "__main__":
    main()
