#!/usr/bin/env python3
"""Outputs of `ite` kept from before the library-first move (issue 15), checked after it.

Every case runs one command with a fixed seed and keeps what it wrote: stdout, stderr (for
commands whose stderr carries no timing), and the files it made (maps: map.toml without the
creation time and code version, the payloads byte for byte, stats.csv without its time columns,
config.toml; traces, session logs, experiment CSV/JSON). `record DIR` writes them, `check DIR`
runs the same commands and compares: the same commands with the same seeds must give the same
bytes (timings aside).

    python3 tests/golden/golden.py record --ite build/release/ite --data data tests/golden/expected
    python3 tests/golden/golden.py check  --ite build/release/ite --data data tests/golden/expected
"""
import argparse
import csv
import difflib
import io
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

# columns and keys that hold times (they differ run to run)
TIME_COLUMNS = {"elapsed_s", "cpu_s", "wall_s", "time_s", "seconds", "compute_s",
                "median_adaptation_time_s"}
TIME_KEYS = {"elapsed_s", "cpu_s", "wall_s", "time_s", "seconds", "compute_s", "created_utc",
             "code_version", "adaptation_time_s", "median_adaptation_time_s"}


def cases(data: Path):
    """(name, argv after `ite`, stdin text or None, keep stderr, files to keep)."""
    hexmap = str(data / "maps" / "hexapod_duty")
    armmap = str(data / "maps" / "arm")
    quad = str(SOURCE_DIR / "examples" / "quadruped.xml")
    quadmap = str(data / "maps" / "quadruped_duty")
    out = []
    # map runs: the arm (no physics), the hexapod (the paper's settings and an emitter mix), MJCF
    out.append(("map_arm", ["map", "--robot", "arm", "--evals", "3000", "--seed", "3",
                            "--threads", "2", "--checkpoint-every", "3", "--quiet",
                            "--out", "{tmp}/run"], None, False, ["run"]))
    out.append(("map_hexapod", ["map", "--evals", "300", "--seed", "2", "--threads", "2",
                                "--checkpoint-every", "1", "--quiet", "--out", "{tmp}/run"],
                None, False, ["run"]))
    out.append(("map_hexapod_bandit",
                ["map", "--config", str(data / "map_building" / "configs" / "iso_cma_bandit.toml"),
                 "--evals", "800", "--seed", "5", "--threads", "2", "--quiet", "--out",
                 "{tmp}/run"], None, False, ["run"]))
    out.append(("map_mjcf", ["map", "--robot", "mjcf:" + quad, "--evals", "200", "--seed", "4",
                             "--threads", "2", "--quiet", "--out", "{tmp}/run"],
                None, False, ["run"]))
    # evaluations
    out.append(("eval_hexapod", ["eval", "--reference", "--damage", "missing:3", "--json"],
                None, True, []))
    out.append(("eval_arm", ["eval", "--robot", "arm", "--params",
                             "0.1 0.2 0.3 0.4 0.5 0.6 0.7 0.8", "--damage", "stuck:2", "--json"],
                None, True, []))
    # adaptation: every method on the hexapod, the arm and an MJCF robot
    for method in ["ite", "random", "bo-noprior", "bo-params", "policy-gradient"]:
        out.append((f"adapt_hexapod_{method}",
                    ["adapt", "--map", hexmap, "--damage", "missing:3", "--method", method,
                     "--trials", "6", "--seed", "7", "--json", "--trace", "{tmp}/trace.csv"],
                    None, True, ["trace.csv"]))
    out.append(("adapt_hexapod_slope", ["adapt", "--map", hexmap, "--slope", "10", "--trials", "5",
                                        "--noise", "none", "--json", "--trace", "{tmp}/trace.csv"],
                None, True, ["trace.csv"]))
    for method in ["ite", "bo-params"]:
        out.append((f"adapt_arm_{method}",
                    ["adapt", "--robot", "arm", "--map", armmap, "--damage", "stuck:2",
                     "--method", method, "--trials", "8", "--json", "--trace", "{tmp}/trace.csv"],
                    None, True, ["trace.csv"]))
    out.append(("adapt_mjcf", ["adapt", "--robot", "mjcf:" + quad, "--map", quadmap, "--trials",
                               "4", "--json", "--trace", "{tmp}/trace.csv"],
                None, True, ["trace.csv"]))
    # a physical-robot session: the driver's answers are fixed
    answers = "".join(json.dumps({"trial": k, "performance": 0.1 * k}) + "\n" for k in range(1, 5))
    out.append(("adapt_external", ["adapt", "--external", "--map", hexmap, "--trials", "4",
                                   "--log", "{tmp}/session.json"],
                answers, True, ["session.json"]))
    # experiments (small)
    out.append(("experiment_damage",
                ["experiment", "damage", "--scale", "small", "--replicates", "1", "--trials", "3",
                 "--only", "leg3", "--only", "C2", "--threads", "2", "--quiet", "--json", "--out",
                 "{tmp}/exp"], None, False, ["exp/raw.csv", "exp/summary.csv"]))
    out.append(("experiment_knockouts",
                ["experiment", "knockouts", "--scale", "small", "--replicates", "1", "--trials",
                 "4", "--only", "leg1", "--threads", "2", "--quiet", "--out", "{tmp}/exp"],
                None, False, ["exp/raw.csv", "exp/summary.csv"]))
    out.append(("experiment_descriptors",
                ["experiment", "descriptors", "--scale", "small", "--replicates", "1", "--trials",
                 "3", "--map-evals", "400", "--only", "leg1", "--threads", "2", "--quiet",
                 "--out", "{tmp}/exp"], None, False, ["exp/raw.csv", "exp/summary.csv"]))
    out.append(("experiment_arm",
                ["experiment", "arm", "--scale", "small", "--replicates", "1", "--trials", "5",
                 "--threads", "2", "--quiet", "--out", "{tmp}/exp"],
                None, False, ["exp"]))
    return out


def normalise_csv(text: str) -> str:
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        return text
    keep = [i for i, name in enumerate(rows[0]) if name not in TIME_COLUMNS]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    for r in rows:
        w.writerow([r[i] for i in keep if i < len(r)])
    return buf.getvalue()


def strip_keys(obj):
    if isinstance(obj, dict):
        return {k: strip_keys(v) for k, v in obj.items() if k not in TIME_KEYS}
    if isinstance(obj, list):
        return [strip_keys(v) for v in obj]
    return obj


def normalise_json_lines(text: str) -> str:
    out = []
    for line in text.splitlines():
        try:
            out.append(json.dumps(strip_keys(json.loads(line)), sort_keys=False))
        except ValueError:
            out.append(line)
    return "\n".join(out) + ("\n" if text.endswith("\n") else "")


SOURCE_DIR = Path(__file__).resolve().parents[2]


def placeholders(text: str, tmp: Path, data: Path) -> str:
    """The run's folder, the data folder and the source tree as {tmp}, {data}, {src}."""
    return (text.replace(str(tmp), "{tmp}").replace(str(data), "{data}")
            .replace(str(SOURCE_DIR), "{src}"))


def normalise_file(path: Path, tmp: Path, data: Path) -> bytes:
    name = path.name
    if name.endswith(".bin"):
        return path.read_bytes()
    text = placeholders(path.read_text(), tmp, data)
    if name.endswith(".csv"):
        return normalise_csv(text).encode()
    if name.endswith(".json"):
        try:
            return (json.dumps(strip_keys(json.loads(text)), indent=1) + "\n").encode()
        except ValueError:
            return text.encode()
    if name.endswith(".toml"):
        lines = [l for l in text.splitlines()
                 if not l.startswith("created_utc") and not l.startswith("code_version")]
        return ("\n".join(lines) + "\n").encode()
    return text.encode()


def run_case(ite: str, case, data: Path) -> dict:
    name, argv, stdin, keep_stderr, files = case
    tmp = Path(tempfile.mkdtemp(prefix=f"ite_golden_{name}_"))
    try:
        args = [ite] + [a.replace("{tmp}", str(tmp)) for a in argv]
        env = dict(os.environ, ITE_DATA_DIR=str(data), ITE_NO_FIGURES="1")
        p = subprocess.run(args, input=stdin, capture_output=True, text=True, env=env,
                           timeout=900)
        result = {"exit_code": str(p.returncode).encode(),
                  "stdout": normalise_json_lines(placeholders(p.stdout, tmp, data)).encode()}
        if keep_stderr or p.returncode != 0:
            result["stderr"] = placeholders(p.stderr, tmp, data).encode()
        for f in files:
            path = tmp / f
            if path.is_dir():
                for sub in sorted(path.rglob("*")):
                    if sub.is_file() and sub.suffix in {".csv", ".json", ".toml", ".bin"} \
                            and not sub.name.startswith("."):
                        result[str(sub.relative_to(tmp))] = normalise_file(sub, tmp, data)
            elif path.is_file():
                result[f] = normalise_file(path, tmp, data)
            else:
                result[f] = b"<missing>"
        return result
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("mode", choices=["record", "check"])
    ap.add_argument("expected", type=Path)
    ap.add_argument("--ite", required=True)
    ap.add_argument("--data", type=Path, required=True)
    ap.add_argument("--only", action="append", default=[], help="run only these cases")
    ap.add_argument("--skip", action="append", default=[], help="leave these cases out")
    a = ap.parse_args()
    all_cases = cases(a.data.resolve())
    names = [case[0] for case in all_cases]
    unknown = [n for n in a.only + a.skip if n not in names]
    if unknown:
        ap.error(f"unknown case(s) {', '.join(unknown)}; the cases are {', '.join(names)} "
                 "(repeat --only / --skip for several)")
    failures = 0
    for case in all_cases:
        name = case[0]
        if (a.only and name not in a.only) or name in a.skip:
            continue
        got = run_case(a.ite, case, a.data.resolve())
        folder = a.expected / name
        if a.mode == "record":
            shutil.rmtree(folder, ignore_errors=True)
            for key, value in got.items():
                target = folder / (key + ".out")
                target.parent.mkdir(parents=True, exist_ok=True)
                target.write_bytes(value)
            print(f"recorded {name}: {len(got)} outputs")
            continue
        expected = {str(p.relative_to(folder))[:-4]: p.read_bytes()
                    for p in folder.rglob("*.out")}
        bad = []
        for key in sorted(set(expected) | set(got)):
            if expected.get(key) != got.get(key):
                bad.append(key)
        if bad:
            failures += 1
            print(f"FAIL {name}: {', '.join(bad)} differ")
            for key in bad[:3]:
                e, g = expected.get(key, b""), got.get(key, b"")
                if key.endswith(".bin") or b"\0" in e or b"\0" in g:
                    print(f"  {key}: {len(e)} bytes expected, {len(g)} got")
                    continue
                diff = difflib.unified_diff(e.decode(errors="replace").splitlines(),
                                            g.decode(errors="replace").splitlines(),
                                            "expected", "got", lineterm="", n=1)
                print("\n".join(list(diff)[:20]))
        else:
            print(f"ok {name}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
