"""ite.MapRun: a checkpointed map run of a library robot (the arm: cheap) resumed in two parts
ends with the map of an uninterrupted run, and with the map of `ite map --robot arm` for the same
seed and budget."""
import math
import os
import re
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


def test_run_stats_are_the_runs_stats_csv_and_its_map(tmp_path, cli):
    import csv

    total, _ = _budget()
    seen = []
    with ite.MapRun.create(tmp_path / "poly_s4", "arm", seed=SEED, checkpoint_every=2) as run:
        assert run.run(total, threads=1, progress=seen.append)
        final = run.map
    s = ite.read_map_run_stats(tmp_path / "poly_s4")
    assert (s.name, s.robot, s.emitter) == ("poly_s4", "arm", "polynomial")
    assert s.offset_source == "map.toml" and s.qd_score_offset == -3.0  # the arm archive's
    assert s.no_cpu_reason == ""
    h = s.history
    assert len(s) == len(h) == len(seen) == total // (total // 6)
    # every column, against the file read with the csv module and what the progress saw
    with open(tmp_path / "poly_s4" / "stats.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(h)
    for name in ("generation", "evaluations", "elites"):
        assert list(h[name]) == [int(r[name]) for r in rows]
    for name in ("coverage", "best", "mean", "qd_score", "elapsed_s", "cpu_s"):
        np.testing.assert_allclose(h[name], [float(r[name]) for r in rows], rtol=0, atol=1e-9)
    assert list(h["evaluations"]) == [p["evaluations"] for p in seen]
    # the fitness sum: the QD score with offset 0, the elites times their mean, and at the end
    # the sum over the map's elites
    np.testing.assert_allclose(h["fitness_sum"], h["elites"] * h["mean"], rtol=0, atol=1e-3)  # printed digits
    assert h["fitness_sum"][-1] == pytest.approx(final.fitness.sum(), abs=1e-3)
    # row_at: the last record within the budget, None past the run's end
    for budget in range(0, total + 2, 37):
        within = np.nonzero(h["evaluations"] <= budget)[0]
        expected = int(within[-1]) if len(within) and budget <= total else None
        assert s.row_at(budget) == expected, budget
    df = s.to_pandas()
    assert list(df["fitness_sum"]) == list(h["fitness_sum"])

    with pytest.raises(ite.ConfigError, match="no stats.csv"):
        ite.read_map_run_stats(tmp_path)
    (tmp_path / "bad").mkdir()
    header = (tmp_path / "poly_s4" / "stats.csv").read_text().splitlines()[0]
    (tmp_path / "bad" / "stats.csv").write_text(header + "\n1,x\n")  # a row cut short
    with pytest.raises(ite.Error, match=r"bad/stats.csv:2: 2 fields"):
        ite.read_map_run_stats(tmp_path / "bad")


def test_map_projection_recovers_exact_curves(tmp_path, capsys):
    """scripts/map_projection.py on a run whose curves are exactly its model's: coverage
    0.1 + 0.05 ln(n / 1000), fitness sum 2 n^0.7, best 0.1 n^0.2; it must give back the slopes,
    the values at a budget and the budgets for a goal in closed form."""
    import importlib.util

    from conftest import SOURCE_DIR

    spec = importlib.util.spec_from_file_location(
        "map_projection", os.path.join(SOURCE_DIR, "scripts", "map_projection.py"))
    proj = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(proj)

    run = tmp_path / "exact_s1"
    run.mkdir()
    offset = -1.0  # the default when neither map.toml nor config.toml says
    lines = ["generation,evaluations,batch_size,invalid,new,improved,elites,coverage,best,mean,"
             "qd_score,elapsed_s"]
    for g in range(1, 101):
        n = 1000 * g
        cov = 0.1 + 0.05 * math.log(n / 1000)
        fsum = 2 * n ** 0.7
        elites = 1000 + g  # any count: the fitness sum comes from qd_score and the offset
        lines.append(f"{g},{n},1000,0,1,1,{elites},{cov!r},{0.1 * n ** 0.2!r},"
                     f"{fsum / elites!r},{fsum - offset * elites!r},1.0")
    (run / "stats.csv").write_text("\n".join(lines) + "\n")
    assert proj.main([str(run), "--from", "1000", "--at", "200000",
                      "--goal", "0.5", "3.0", "50000"]) == 0
    out = capsys.readouterr().out
    assert "coverage +5.0 points per e-fold; fitness sum ~ evals^0.70; best ~ evals^0.200" in out

    def numbers(pattern):
        m = re.search(pattern, out)
        assert m, (pattern, out)
        return [float(g.replace(",", "")) for g in m.groups()]

    at = 200000
    cov, fsum, best = numbers(r"at   200,000: coverage (\d+) %, fitness sum ([\d,]+), best "
                              r"([\d.]+)")
    assert cov == round(100 * (0.1 + 0.05 * math.log(at / 1000)))
    assert fsum == pytest.approx(2 * at ** 0.7, abs=1)
    assert best == pytest.approx(0.1 * at ** 0.2, abs=0.006)
    cov_n, sum_n, best_n = numbers(r"coverage 50 %: ([\d,]+); fitness sum 50,000: ([\d,]+); "
                                   r"best 3: ([\d,]+)")
    assert cov_n == pytest.approx(1000 * math.exp((0.5 - 0.1) / 0.05), rel=1e-6)
    assert sum_n == pytest.approx((50000 / 2) ** (1 / 0.7), rel=1e-6)
    assert best_n == pytest.approx((3.0 / 0.1) ** (1 / 0.2), rel=1e-6)
    # a goal the run has met is the first row that meets it, not a projection: coverage 20 %
    # at n = 1000 e^2 = 7,389, so the row at 8,000; best 2.0 at n = 20^5 is still projected
    assert proj.main([str(run), "--from", "1000", "--goal", "0.2", "2.0", "50000"]) == 0
    out = capsys.readouterr().out
    assert "coverage 20 %: reached at 8,000 (measured); fitness sum 50,000: " in out, out
    assert numbers(r"best 2: ([\d,]+)") == [pytest.approx(20 ** 5, rel=1e-6)]
    # too few rows to fit: an error naming the run, no traceback
    assert proj.main([str(run), "--from", "99500"]) == 2
    assert "exact_s1: 1 stats rows between 99500" in capsys.readouterr().err
