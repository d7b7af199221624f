#!/usr/bin/env python3
"""A robot driver for `ite adapt --external` that plays the robot with the simulator.

It starts `ite adapt --external ...`, reads each proposed controller (one JSON line), runs it on
the simulated damaged hexapod with `ite eval --variant adaptation`, and answers with the distance
covered. A driver for a physical robot has the same shape: replace `measure()` by "run the
controller on the robot for 5 s and measure how far it walked".

Usage:
  examples/simulated_robot_driver.py --ite build/release/ite --damage missing:1 \\
      -- --log session.json [--map DIR] [--trials N]
(everything after `--` goes to `ite adapt --external`). Protocol: docs/robot_protocol.md.
"""
import argparse
import json
import subprocess
import sys


def measure(ite, params, damage):
    """Runs one 5 s trial of `params` on the simulated damaged robot; returns metres."""
    cmd = [ite, "eval", "--variant", "adaptation", "--json", "--params", " ".join(map(repr, params))]
    for d in damage:
        cmd += ["--damage", d]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    result = json.loads(out)
    return result["fitness"] if result["alive"] else 0.0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ite", default="build/release/ite")
    ap.add_argument("--damage", action="append", default=[])
    ap.add_argument("adapt_args", nargs="*")
    args = ap.parse_args()
    session = subprocess.Popen([args.ite, "adapt", "--external"] + args.adapt_args,
                               stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, bufsize=1)
    for line in session.stdout:
        message = json.loads(line)
        if message.get("done"):
            print(json.dumps(message))
            break
        distance = measure(args.ite, message["params"], args.damage)
        print(f"trial {message['trial']}: predicted {message['predicted']:.3f} m, walked {distance:.3f} m",
              file=sys.stderr)
        session.stdin.write(json.dumps({"trial": message["trial"], "performance": distance}) + "\n")
        session.stdin.flush()
    session.stdin.close()
    return session.wait()


if __name__ == "__main__":
    sys.exit(main())
