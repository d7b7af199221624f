"""MAP-Elites ask/tell from Python equals the C++ run (reference_run.cpp) for the same seed,
for every emitter; state()/restore() continue exactly; the archive as a Map."""
import os
import pickle

import numpy as np
import pytest

import ite
import toy

EVALS = 3000
BATCH = 64


@pytest.mark.parametrize("name", toy.SETUPS)
def test_ask_tell_equals_the_cpp_run(name, reference, tmp_path):
    out = tmp_path / "cpp"
    reference("map-elites", name, 7, EVALS, BATCH, out)
    cpp = ite.Map.load(out)
    me = toy.drive(toy.make(name, seed=7, batch=BATCH), EVALS)
    py = me.to_map()
    assert len(py) == len(cpp) > 10
    np.testing.assert_array_equal(py.cells, cpp.cells)
    np.testing.assert_array_equal(py.evaluation_indices, cpp.evaluation_indices)
    np.testing.assert_array_equal(py.genomes, cpp.genomes)
    np.testing.assert_array_equal(py.fitness, cpp.fitness)
    np.testing.assert_array_equal(py.descriptors, cpp.descriptors)
    state = me.state()
    cpp_header = (out / "map.toml").read_text()
    assert state["rng_state"] in cpp_header
    assert cpp.info["evaluations"] == state["num_evaluations"] == EVALS
    assert cpp.info["generations"] == state["num_generations"]


@pytest.mark.parametrize("name", ["cma_me", "cma_mae", "cma_opt", "multi_bandit", "curiosity"])
def test_restore_continues_exactly(name):
    whole = toy.drive(toy.make(name, seed=3, batch=32), 1600)
    first = toy.drive(toy.make(name, seed=3, batch=32), 800)
    state = pickle.loads(pickle.dumps(first.state()))
    resumed = toy.make(name, seed=3, batch=32)
    resumed.restore(state)
    toy.drive(resumed, 1600)
    a, b = whole.state(), resumed.state()
    assert a["rng_state"] == b["rng_state"] and a["emitter_state"] == b["emitter_state"]
    for key in a["elites"]:
        np.testing.assert_array_equal(a["elites"][key], b["elites"][key])


def test_restore_from_a_saved_checkpoint_map(tmp_path):
    whole = toy.drive(toy.make("multi_bandit", seed=5, batch=32), 1000)
    first = toy.drive(toy.make("multi_bandit", seed=5, batch=32), 512)  # a batch boundary
    first.to_map(robot="toy").save(tmp_path / "run")
    saved = ite.Map.load(tmp_path / "run")
    assert saved.is_checkpoint and saved.info["robot"] == "toy"
    resumed = toy.make("multi_bandit", seed=5, batch=32)
    resumed.restore(saved)
    toy.drive(resumed, 1000)
    np.testing.assert_array_equal(resumed.archive.genomes, whole.archive.genomes)


def test_ask_shapes_counters_and_history():
    me = toy.make("sampled", seed=1, batch=16)
    x = me.ask()
    assert x.shape == (16, toy.GENOME_DIM) and x.dtype == np.float64 and x.flags.writeable
    assert me.has_outstanding_batch
    f, d, v = toy.toy(x)
    status = me.tell(f, d, valid=v)
    assert status.shape == (16,)
    assert set(np.unique(status)) <= {ite.NOT_ADDED, ite.NEW, ite.IMPROVED}
    # into an empty archive: one NEW per cell filled (IMPROVED: a cell that an earlier genome of
    # the same batch had filled)
    assert np.count_nonzero(status == ite.NEW) == me.num_elites
    assert np.all(status[~v] == ite.NOT_ADDED)
    assert me.num_evaluations == 16 and me.num_generations == 1
    h = me.history
    assert h.num_new[0] == np.count_nonzero(status == ite.NEW)
    assert h.num_invalid[0] == np.count_nonzero(~v)
    assert me.archive.info["elites"] == me.num_elites == h.num_elites[0]


def test_run_helper_truncates_the_last_batch():
    me = toy.make("polynomial", seed=2, batch=50)
    me.run(toy.toy, 130)
    assert me.num_evaluations == 130 and list(me.history.batch_size) == [50, 50, 30]


def test_cvt_cells_and_centroids():
    c = ite.Cvt(20, [0.0, -1.0], [1.0, 1.0], num_samples=2000, seed=1)
    assert c.centroids.shape == (20, 2) and c.num_cells == 20
    same = ite.Cvt.from_centroids(c.centroids, c.lower, c.upper)
    pts = np.random.default_rng(0).uniform(-1, 1, (100, 2))
    np.testing.assert_array_equal(c.index_of(pts), same.index_of(pts))
    assert c.index_of(np.array([np.nan, 0.0])) == -1


def _cli_emitter_text(run):
    """The emitter `ite map` recorded in a committed run's header (data/map_building/runs)."""
    from conftest import SOURCE_DIR

    path = os.path.join(SOURCE_DIR, "data", "map_building", "runs", run, "map.toml")
    with open(path, encoding="utf-8") as f:
        for line in f:
            if line.startswith("emitter = "):
                return line.split("=", 1)[1].strip().strip("'")
    raise AssertionError(f"{path}: no emitter line")


def _config_emitters():
    """The emitters of data/map_building/configs/*.toml, made from Python."""
    iso_c = ite.IsoLineEmitter(iso_stddev=0.01, line_stddev=0.2, selector="curiosity")
    cma = ite.CmaMeEmitter(sigma0=0.1, num_emitters=14)
    return {
        "sampled_s1": ite.SampledEmitter(),
        "iso_line_s1": ite.IsoLineEmitter(iso_stddev=0.01, line_stddev=0.2),
        "cma_me_s1": ite.CmaMeEmitter(sigma0=0.1, num_emitters=28),
        "iso_cma_fixed_s1": ite.MultiEmitter([iso_c, cma], shares=[1, 1]),
        "iso_cma_bandit_s1": ite.MultiEmitter([iso_c, cma], allocation="bandit", num_active=1,
                                              exploration=1.0),
        "iso_cma_opt_s1": ite.MultiEmitter(
            [iso_c, cma, ite.CmaMeEmitter(sigma0=0.1, lambda_=40, ranker="objective",
                                          start="best")], shares=[0.45, 0.45, 0.1]),
    }


@pytest.mark.parametrize("run", sorted(_config_emitters()))
def test_python_emitters_record_the_cli_text(run):
    # the same settings made from Python and by `ite map --config` give a map the same emitter
    assert _config_emitters()[run].describe() == _cli_emitter_text(run)
