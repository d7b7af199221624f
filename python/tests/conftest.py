"""Shared fixtures of the Python module's tests (run by ctest: python.* tests, label python)."""
import os
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE_DIR = os.environ.get("ITE_SOURCE_DIR", os.path.dirname(os.path.dirname(HERE)))
sys.path.insert(0, HERE)  # toy.py

HEXAPOD_MAP = os.path.join(SOURCE_DIR, "data", "maps", "hexapod_duty")


@pytest.fixture(scope="session")
def hexapod_map():
    import ite

    return ite.Map.load(HEXAPOD_MAP)


@pytest.fixture(scope="session")
def reference():
    """Runs ite_py_reference (python/tests/reference_run.cpp) and returns its stdout."""
    exe = os.environ.get("ITE_PY_REFERENCE", "")
    if not exe or not os.path.exists(exe):
        pytest.fail("ITE_PY_REFERENCE is not set or missing: run these tests through ctest")

    def run(*args):
        r = subprocess.run([exe] + [str(a) for a in args], capture_output=True, text=True,
                           timeout=120)
        assert r.returncode == 0, r.stderr
        return r.stdout

    return run


@pytest.fixture(scope="session")
def cli():
    """The ite CLI of the same build, when it was built (ITE_CLI)."""
    if "ITE_CLI" not in os.environ:
        pytest.fail("ITE_CLI is not set: run these tests through ctest")
    exe = os.environ["ITE_CLI"]
    if not exe:
        # ctest sets ITE_CLI empty in a build without the CLI (the core preset, no physics)
        pytest.skip("this build has no ite CLI (ITE_WITH_ODE=OFF)")
    if not os.path.exists(exe):
        pytest.fail(f"ITE_CLI={exe} does not exist")
    return exe
