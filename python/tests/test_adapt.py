"""Adaptation: M-BOA and the baselines from Python propose what the C++ adapters propose for the
same map, seed and observations (reference_run.cpp); run_adaptation with a Python callable."""
import json

import numpy as np
import pytest

import ite
import toy

TRIALS = 12


def _make(method, m, seed, trials):
    if method == "ite":
        return ite.Mboa(m, max_trials=trials)
    if method == "random":
        return ite.RandomSearch(m, max_trials=trials, seed=seed)
    if method == "bo-noprior":
        return ite.BoNoPrior(m, max_trials=trials, seed=seed)
    if method == "bo-params":
        return ite.BoParams(genome_dim=m.genome_dim, max_trials=trials, seed=seed,
                            num_random_candidates=200, num_local_candidates=200)
    if method == "policy-gradient":
        return ite.PolicyGradient(m.genomes[0], max_trials=trials, seed=seed)
    raise ValueError(method)


@pytest.mark.parametrize("method", ["ite", "random", "bo-noprior", "bo-params",
                                    "policy-gradient"])
def test_proposals_equal_the_cpp_adapter(method, hexapod_map, reference):
    from conftest import HEXAPOD_MAP

    lines = reference("adapt", method, HEXAPOD_MAP, 4, TRIALS).splitlines()
    adapter = _make(method, hexapod_map, 4, TRIALS)
    result = ite.run_adaptation(adapter, toy.toy_observation)
    assert result.num_trials == len(lines) >= 1
    t = result.trace
    for k, line in enumerate(lines):
        v = line.split()
        assert int(v[0]) == t.entry_index[k] and int(v[1]) == t.cell_index[k], f"trial {k + 1}"
        assert float(v[2]) == t.observed[k]
        for j, name in enumerate(("mean", "stddev", "ucb")):
            a, b = float(v[3 + j]), t[name][k]
            assert (np.isnan(a) and np.isnan(b)) or a == b, f"trial {k + 1} {name}"
        np.testing.assert_array_equal(np.array(v[6:], dtype=float), t.genome[k])


def test_mboa_first_proposal_is_the_best_map_entry(hexapod_map):
    mboa = ite.Mboa(hexapod_map)
    p = mboa.propose()
    assert p.entry_index == int(np.argmax(hexapod_map.fitness))
    np.testing.assert_array_equal(p.genome, hexapod_map.genomes[p.entry_index])
    np.testing.assert_array_equal(mboa.mean, hexapod_map.fitness)  # no data: mean = prior
    assert mboa.num_entries == len(hexapod_map)
    with pytest.raises(ValueError, match="waiting"):
        mboa.propose()


def test_run_adaptation_stops_and_reports(hexapod_map):
    # a "damaged robot": half the map's prediction
    fitness = {tuple(g): f for g, f in zip(hexapod_map.genomes.tolist(), hexapod_map.fitness)}
    seen = []
    result = ite.run_adaptation(ite.Mboa(hexapod_map), lambda x: 0.5 * fitness[tuple(x.tolist())],
                                callback=lambda k, p, v: seen.append((k, p.entry_index, v)))
    assert result.stop_reason in ("criterion_met", "budget_exhausted")
    assert [s[0] for s in seen] == list(range(1, result.num_trials + 1))
    assert result.best_value == max(result.trace.observed)
    np.testing.assert_array_equal(result.best_params, result.trace.genome[result.best_trial_index])
    assert result.trace.trial[0] == 1 and result.trace.descriptor.shape == (result.num_trials, 6)
    __import__("pandas")  # installed by scripts/install_deps.sh: never skipped
    df = result.to_pandas()
    assert len(df) == result.num_trials and "genome35" in df.columns and "descriptor5" in df.columns


def test_max_trials_caps_the_loop(hexapod_map):
    result = ite.run_adaptation(ite.RandomSearch(hexapod_map, max_trials=10, seed=1),
                                lambda x: 0.0, max_trials=3)
    assert result.num_trials == 3 and result.stop_reason == "max_trials"


def test_mboa_state_restores_the_session(hexapod_map):
    a = ite.Mboa(hexapod_map)
    for _ in range(3):
        p = a.propose()
        a.observe(toy.toy_observation(p.genome))
    state = a.state()
    assert json.loads(state)["format"] == "ite.mboa_state"
    b = ite.Mboa.restore(hexapod_map, state)
    assert b.num_trials == 3
    pa, pb = a.propose(), b.propose()
    assert pa.entry_index == pb.entry_index and pa.ucb == pb.ucb


def test_robot_returning_nan_raises(hexapod_map):
    with pytest.raises(ValueError, match="expected a finite number"):
        ite.run_adaptation(ite.Mboa(hexapod_map), lambda x: float("nan"))
    with pytest.raises(ValueError, match="expected a number"):
        ite.run_adaptation(ite.Mboa(hexapod_map), lambda x: "fast")


def _cli_adapt(cli, tmp_path, *flags):
    """`ite adapt --json --trace` on the damaged hexapod: (the JSON outcome, the trace rows)."""
    import csv
    import os
    import subprocess

    from conftest import HEXAPOD_MAP

    trace = tmp_path / f"trace_{os.getpid()}.csv"
    r = subprocess.run([cli, "adapt", "--json", "--quiet", "--map", HEXAPOD_MAP, "--damage",
                        "missing:3", "--trace", str(trace)] + list(flags),
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    with open(trace) as f:
        return json.loads(r.stdout), list(csv.DictReader(f))


@pytest.mark.parametrize("method, flags", [
    ("ite", ["--seed", "5"]),                                   # the paper's noise (default)
    ("random", ["--method", "random", "--seed", "7", "--trials", "5"]),
    ("ite", ["--seed", "2", "--noise", "none", "--trials", "6"]),
])
def test_library_robot_equals_ite_adapt(method, flags, hexapod_map, cli, tmp_path):
    robot = ite.make_robot("hexapod", damage=["missing:3"], variant="adaptation")
    seed = int(flags[flags.index("--seed") + 1])
    trials = int(flags[flags.index("--trials") + 1]) if "--trials" in flags else 20
    noise = flags[flags.index("--noise") + 1] if "--noise" in flags else None
    adapter = (ite.Mboa(hexapod_map, max_trials=trials) if method == "ite"
               else ite.RandomSearch(hexapod_map, max_trials=trials, seed=seed))
    seen = []
    result = ite.run_adaptation(adapter, robot, noise=noise, seed=seed,
                                callback=lambda k, p, v: seen.append(k))
    expected, rows = _cli_adapt(cli, tmp_path, *flags)
    assert result.num_trials == expected["trials"] == len(rows) == len(seen)
    assert (result.stop_reason == "criterion_met") == expected["stopped"]
    assert result.best_value == expected["best_performance"]
    assert result.best_trial_index + 1 == expected["best_trial"]
    np.testing.assert_array_equal(result.best_params, expected["best_params"])
    t = result.trace
    for k, row in enumerate(rows):
        assert t.entry_index[k] == int(row["entry"]), k
        assert t.measured[k] == float(row["measured"]), k
        assert t.observed[k] == float(row["observed"]), k
        np.testing.assert_equal(t["mean"][k], float(row["predicted_mean"]))  # NaN: random
    assert t.valid.all()
    if noise is None:  # the paper's noise: what was observed is not what was measured
        assert (t.measured != t.observed).any()
    else:
        np.testing.assert_array_equal(t.measured, t.observed)


def test_library_robot_errors(hexapod_map):
    robot = ite.make_robot("hexapod", damage="missing:3", variant="adaptation")
    with pytest.raises(ite.ConfigError, match="noise = 'loud', expected 'paper' or 'none'"):
        ite.run_adaptation(ite.Mboa(hexapod_map), robot, noise="loud")
    with pytest.raises(ValueError, match="noise is for a robot of the library"):
        ite.run_adaptation(ite.Mboa(hexapod_map), lambda x: 0.0, noise="paper")
    # one trial at a time: max_trials caps the loop (a stop value no gait reaches keeps M-BOA
    # going, whatever the map), and the trace says what was measured
    result = ite.run_adaptation(ite.Mboa(hexapod_map, stop_value=100.0), robot, max_trials=2,
                                noise="none")
    assert result.num_trials == 2 and result.stop_reason == "max_trials"
    ev = robot.evaluate(result.trace.genome)
    np.testing.assert_array_equal(result.trace.measured, np.where(ev.valid, ev.fitness, 0.0))
