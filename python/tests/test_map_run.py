"""ite.MapRun: a checkpointed map run of a library robot (the arm: cheap) resumed in two parts
ends with the map of an uninterrupted run, and with the map of `ite map --robot arm` for the same
seed and budget."""
import os
import subprocess

import numpy as np
import pytest

import ite

SEED = 3


def _budget():
    batch = ite.make_robot("arm").info["map"]["batch_size"]
    return 6 * batch, 3 * batch  # the whole run, and where the first part stops


def _run(path, evaluations, **kw):
    with ite.MapRun.create(path, "arm", seed=SEED, checkpoint_every=2, **kw) as run:
        assert run.run(evaluations, threads=1)
        return run.map


def test_resumed_equals_uninterrupted_and_the_cli(tmp_path, cli):
    total, part = _budget()
    whole = _run(tmp_path / "whole", total)
    assert whole.info["evaluations"] == total and whole.info["robot"] == "arm"
    assert whole.info["seed"] == SEED and len(whole) > 0

    with ite.MapRun.create(tmp_path / "parts", "arm", seed=SEED, checkpoint_every=2) as run:
        assert not run.resumed
        assert run.run(part, threads=2)  # threads do not change the map
        assert run.evaluations == part
    with ite.MapRun.resume(tmp_path / "parts") as run:
        assert run.resumed and run.evaluations == part
        assert run.run(total, threads=1)
        resumed = run.map
    assert resumed.to_csv() == whole.to_csv()
    # and the files written are the map in memory
    assert ite.Map.load(tmp_path / "parts").to_csv() == whole.to_csv()

    out = tmp_path / f"cli_{os.getpid()}"
    r = subprocess.run([cli, "map", "--robot", "arm", "--seed", str(SEED), "--evals", str(total),
                        "--threads", "1", "--quiet", "--out", str(out)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    r = subprocess.run([cli, "map", "export", "--format", "csv", str(out)], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout == whole.to_csv()


def test_a_failing_progress_stops_after_a_checkpoint(tmp_path):
    total, part = _budget()
    whole = _run(tmp_path / "whole", total)
    seen = []

    def progress(p):
        seen.append(p["evaluations"])
        if p["evaluations"] >= part:
            raise KeyboardInterrupt  # what Ctrl-C raises, from inside the run

    with ite.MapRun.create(tmp_path / "cut", "arm", seed=SEED, checkpoint_every=2) as run:
        with pytest.raises(KeyboardInterrupt):
            run.run(total, threads=1, progress=progress)
    assert seen[-1] == part and seen == sorted(seen)
    with ite.MapRun.resume(tmp_path / "cut") as run:
        assert run.evaluations == part  # the checkpoint of the complete generations
        assert run.run(total, threads=1)
        assert run.map.to_csv() == whole.to_csv()


def test_run_directory_errors(tmp_path):
    total, _ = _budget()
    _run(tmp_path / "done", total)
    with pytest.raises(ite.ConfigError, match="already holds a map; continue it with --resume"):
        ite.MapRun.create(tmp_path / "done", "arm")
    with pytest.raises(ite.IoError, match="config.toml: cannot open the config file"):
        ite.MapRun.resume(tmp_path / "nothing")
    with ite.MapRun.resume(tmp_path / "done") as run:
        with pytest.raises(ite.IoError, match=str(os.getpid())):
            ite.MapRun.resume(tmp_path / "done")  # locked by this process
    with pytest.raises(ite.ConfigError, match="adaptation variant makes no map"):
        ite.MapRun.create(tmp_path / "reach", ite.make_robot("arm", variant="adaptation"))
    with pytest.raises(TypeError, match="make_robot's"):
        ite.MapRun.create(tmp_path / "x", ite.make_robot("arm"), seed=1)
    with ite.MapRun.create(tmp_path / "nobudget", "arm") as run:
        with pytest.raises(ite.ConfigError, match="budget"):
            run.run()
    assert run.closed
    with pytest.raises(ValueError, match="closed"):
        run.evaluations


def test_ctrl_c_writes_a_checkpoint_and_raises(tmp_path):
    import signal
    import sys
    import textwrap

    batch = ite.make_robot("arm").info["map"]["batch_size"]
    script = textwrap.dedent(f"""
        import sys, ite
        def progress(p):
            if p["generation"] == 1:
                print("running", flush=True)
        with ite.MapRun.create(sys.argv[1], "arm", seed={SEED}, checkpoint_every=1000) as run:
            run.run(10**12, threads=1, progress=progress)
        """)
    p = subprocess.Popen([sys.executable, "-c", script, str(tmp_path / "run")],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline() == "running\n"
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=120)
    assert p.returncode != 0 and "KeyboardInterrupt" in err, err
    with ite.MapRun.resume(tmp_path / "run") as run:
        # a checkpoint of the generations complete when the signal came (not every 1000)
        assert run.evaluations >= batch and run.evaluations % batch == 0
