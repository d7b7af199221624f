"""The Python side of bench/robot_bench.cpp (issue 16, "Speed"): the same work through
`import ite`, to compare with the C++ figures run beside it.

    PYTHONPATH=build/release/python python3 bench/robot_python.py evaluate 16 3
    PYTHONPATH=build/release/python python3 bench/robot_python.py adapt 3
"""
import os
import statistics
import sys
import time

import ite

MAP = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "maps",
                   "hexapod_duty")


def damaged_hexapod():
    return ite.make_robot("hexapod", damage=["missing:3"], variant="adaptation")


def bench_evaluate(n, reps):
    genomes = ite.Map.load(MAP).genomes[:n]
    robot = damaged_hexapod()
    robot.evaluate(genomes, threads=1)  # warm-up (builds the evaluator)
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        robot.evaluate(genomes, threads=1)
        times.append(time.perf_counter() - t0)
        print(f"Python evaluate {n}: {times[-1]:.4f} s")
    m = statistics.median(times)
    print(f"Python evaluate median of {reps}: {m:.4f} s ({1e3 * m / n:.2f} ms per controller)")


def bench_adapt(reps):
    m = ite.Map.load(MAP)
    robot = damaged_hexapod()
    for simulated in (False, True):
        times = []
        for _ in range(reps):
            t0 = time.perf_counter()
            mboa = ite.Mboa(m, max_trials=20, stop_value=1e9)  # never stops early
            if simulated:
                result = ite.run_adaptation(mboa, robot, noise="none")
            else:
                result = ite.run_adaptation(mboa, lambda g: 0.5 * float(g.mean()))
            times.append(time.perf_counter() - t0)
            assert result.num_trials == 20
        what = "simulated hexapod, missing:3" if simulated else "cheap trial"
        print(f"Python M-BOA 20 trials ({what}): median of {reps}: "
              f"{statistics.median(times):.4f} s")


if __name__ == "__main__":
    if len(sys.argv) > 3 and sys.argv[1] == "evaluate":
        bench_evaluate(int(sys.argv[2]), int(sys.argv[3]))
    elif len(sys.argv) > 2 and sys.argv[1] == "adapt":
        bench_adapt(int(sys.argv[2]))
    else:
        sys.exit("usage: robot_python.py evaluate N REPS | adapt REPS")
