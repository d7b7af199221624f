#!/usr/bin/env python3
"""Row-by-row comparison of `ite eval` with the 2015 simulator's evaluations.

Usage: scripts/compare_calibration.py [--tsv tests/data/ode2015_hexapod.tsv] [--ite build/release/ite]
                                      [-- extra ite eval flags, e.g. --dt 0.005]
Prints, per group (intact, leg 1 removed, leg 3 removed, reference rows) and overall: the share
of rows with the same status, and for rows both simulators call alive: fitness within 0.02 m,
identical fitness, every duty factor within 0.02, the same cell, and Pearson's r of the fitness.
Standard library only.
"""
import argparse
import collections
import json
import math
import os
import subprocess
import sys
import tempfile

def pearson(xs, ys):
    n = len(xs)
    if n < 2:
        return float("nan")
    mx, my = sum(xs) / n, sum(ys) / n
    sxy = sum((x - mx) * (y - my) for x, y in zip(xs, ys))
    sxx = sum((x - mx) ** 2 for x in xs)
    syy = sum((y - my) ** 2 for y in ys)
    return sxy / math.sqrt(sxx * syy)

def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--tsv", default=os.path.join(here, "..", "tests", "data", "ode2015_hexapod.tsv"))
    ap.add_argument("--ite", default=os.path.join(here, "..", "build", "release", "ite"))
    ap.add_argument("extra", nargs="*", help="extra flags for ite eval (after --)")
    args = ap.parse_args()

    rows = [l.rstrip("\n").split("\t") for l in open(args.tsv) if not l.startswith("#")]
    rows = rows[1:]
    groups = collections.defaultdict(list)
    for r in rows:
        groups[(r[0], r[1])].append(r)
    status_map = {"alive": "ok", "died": "died", "invalid": "ode_error"}
    total = collections.Counter()
    fit_ours, fit_theirs = [], []
    mismatches = []
    print(f"{'group':<22}{'rows':>6}{'status':>9}{'both ok':>9}{'fit<=.02':>10}{'exact':>8}{'duty<=.02':>11}{'cell':>8}{'r':>8}")
    for (kind, removed), rs in sorted(groups.items()):
        with tempfile.NamedTemporaryFile("w", suffix=".txt", delete=False) as f:
            f.write("\n".join(" ".join(r[10:46]) for r in rs) + "\n")
            path = f.name
        cmd = [args.ite, "eval", "--params-file", path, "--json", "--quiet"]
        if removed != "-":
            cmd += ["--damage", ",".join("missing:" + x for x in removed.split(","))]
        out = subprocess.run(cmd + args.extra, capture_output=True, text=True)
        os.unlink(path)
        if out.returncode != 0:
            sys.exit(f"ite failed: {out.stderr}")
        res = [json.loads(l) for l in out.stdout.splitlines()]
        c = collections.Counter()
        fo, ft = [], []
        for r, j in zip(rs, res):
            ours = status_map[j["status"]]
            c["rows"] += 1
            if ours == r[2]:
                c["status"] += 1
            else:
                mismatches.append((kind, removed, r[2], ours, r[3], j["fitness"], j["reason"]))
            if ours == "ok" and r[2] == "ok":
                c["ok"] += 1
                f2015 = float(r[3])
                duty = [float(x) for x in r[4:10]]
                d = abs(j["fitness"] - f2015)
                c["fit"] += d <= 0.02 + 1e-9
                c["exact"] += d <= 1e-9
                c["duty"] += all(abs(a - b) <= 0.02 + 1e-9 for a, b in zip(j["descriptor"], duty))
                c["cell"] += j["cell"] == [int(math.floor(4 * x + 0.5)) for x in duty]
                fo.append(j["fitness"])
                ft.append(f2015)
        total += c
        fit_ours += fo
        fit_theirs += ft
        ok = max(c["ok"], 1)
        print(f"{kind + ' ' + removed:<22}{c['rows']:>6}{100*c['status']/c['rows']:>8.1f}%{c['ok']:>9}"
              f"{100*c['fit']/ok:>9.1f}%{100*c['exact']/ok:>7.1f}%{100*c['duty']/ok:>10.1f}%{100*c['cell']/ok:>7.1f}%"
              f"{pearson(fo, ft):>8.3f}")
    ok = max(total["ok"], 1)
    print(f"{'all':<22}{total['rows']:>6}{100*total['status']/total['rows']:>8.1f}%{total['ok']:>9}"
          f"{100*total['fit']/ok:>9.1f}%{100*total['exact']/ok:>7.1f}%{100*total['duty']/ok:>10.1f}%{100*total['cell']/ok:>7.1f}%"
          f"{pearson(fit_ours, fit_theirs):>8.3f}")
    print("\nrows with a different status (set, removed, 2015, ite, 2015 fitness, ite fitness, ite reason):")
    for m in mismatches:
        print("  ", m)

if __name__ == "__main__":
    main()
