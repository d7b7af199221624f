"""The examples of examples/python run, each in under a minute."""
import os
import subprocess
import sys
import time

import pytest

from conftest import SOURCE_DIR

EXAMPLES = os.path.join(SOURCE_DIR, "examples", "python")


@pytest.mark.parametrize("name, outputs", [
    ("hexapod_map.py", ["hexapod_map.png", "hexapod_map_legs01.png"]),
    ("rastrigin_cvt.py", ["rastrigin_map.npz"]),
    ("mboa_robot.py", ["trace.csv"]),
    ("mboa_hexapod.py", ["trace.csv"]),
])
def test_example_runs(name, outputs, tmp_path):
    start = time.monotonic()
    r = subprocess.run([sys.executable, os.path.join(EXAMPLES, name), "--out", str(tmp_path)],
                       capture_output=True, text=True, timeout=120)
    elapsed = time.monotonic() - start
    assert r.returncode == 0, r.stdout + r.stderr
    assert elapsed < 60
    for f in outputs:
        assert (tmp_path / f).exists(), f
    assert r.stdout.strip()
