"""ite: Intelligent Trial and Error (Cully et al., Nature 2015) from Python.

The C++ library of ite (src/ite) with numpy arrays in and out (docs/python.md):

- maps: ``Map.load``, ``Map.save``, ``Map.import_2015``, ``.genomes``, ``.descriptors``,
  ``.fitness``, ``.cells``, ``.info``, ``.to_pandas()``;
- MAP-Elites ask/tell: ``MapElites(cells, emitter, ...)`` on ``Grid`` or ``Cvt`` cells with
  ``SampledEmitter``, ``PolynomialEmitter``, ``IsoLineEmitter``, ``CmaMeEmitter``,
  ``MultiEmitter`` (and ``Selector`` for curiosity);
- robots: ``make_robot("hexapod", damage=["missing:3"], ...)`` (the arm, ``"mjcf:FILE.xml"``)
  and ``robot.evaluate(genomes, threads=...)`` in parallel; ``MapRun.create(dir, robot)`` /
  ``MapRun.resume(dir)`` and ``run.run(evaluations)`` for checkpointed map runs;
  ``read_map_run_stats(dir)`` for a run's progress (``.history``, ``.to_pandas()``), to compare
  runs as ``ite plot compare`` does;
- adaptation: ``Mboa(map, ...)`` and the baselines ``RandomSearch``, ``BoNoPrior``,
  ``BoParams``, ``PolicyGradient`` with ``propose()`` / ``observe()`` / ``should_stop()``, and
  ``run_adaptation(adapter, robot)`` on a library robot or a Python callable
  ``params -> performance``;
- errors: ``Error``, ``ConfigError`` (a ValueError), ``IoError`` (an OSError), ``SimError``,
  ``NumericalError`` (an ArithmeticError), with the C++ messages; wrong arguments raise
  ValueError;
- figures: ``ite.plot`` (the scripts of ``ite plot``), imported on first use.

The C++ work (ask, tell, propose, observe, map files, CVT construction, robot evaluations, map
runs, adaptation on a library robot) runs without the GIL.
Objects are not synchronised: use one from one thread at a time.
"""

import math
from collections import namedtuple
from dataclasses import dataclass

import numpy as np

from ._ite import (  # noqa: F401
    IMPROVED,
    NEW,
    NOT_ADDED,
    Adapter,
    BoNoPrior,
    BoParams,
    CmaMeEmitter,
    ConfigError,
    Cvt,
    Emitter,
    Error,
    Grid,
    IoError,
    IsoLineEmitter,
    Map,
    MapElites,
    MapRun,
    MapRunStats,
    Mboa,
    MultiEmitter,
    NumericalError,
    PolicyGradient,
    PolynomialEmitter,
    Proposal,
    RandomSearch,
    Robot,
    SampledEmitter,
    Selector,
    SimError,
    __version__,
    _run_adaptation,
    _run_adaptation_robot,
    git_revision,
    make_robot,
    read_map_run_stats,
    robot_names,
)

__all__ = [
    "IMPROVED", "NEW", "NOT_ADDED", "Adapter", "AdaptationResult", "BoNoPrior", "BoParams",
    "CmaMeEmitter", "ConfigError", "Cvt", "Emitter", "Error", "Grid", "IoError",
    "IsoLineEmitter", "Map", "MapElites", "MapRun", "MapRunStats", "Mboa", "MultiEmitter",
    "NumericalError", "PolicyGradient", "PolynomialEmitter", "Proposal", "RandomSearch", "Robot",
    "SampledEmitter", "Selector", "SimError", "Evaluations", "make_robot", "read_map_run_stats",
    "robot_names",
    "run_adaptation", "plot",
]


def _records(columns):
    """A numpy record array from a dict of equal-length arrays (2-D ones become sub-arrays)."""
    names = list(columns)
    n = len(columns[names[0]]) if names else 0
    dtype = []
    for name in names:
        a = np.asarray(columns[name])
        dtype.append((name, a.dtype, a.shape[1:]) if a.ndim > 1 else (name, a.dtype))
    out = np.recarray(n, dtype=dtype)
    for name in names:
        out[name] = columns[name]
    return out


def _records_to_pandas(records):
    """A DataFrame of a record array; a sub-array field F of width k becomes columns F0..F{k-1}."""
    import pandas as pd  # optional (Debian: python3-pandas)

    data = {}
    for name in records.dtype.names:
        col = records[name]
        if col.ndim > 1:
            for j in range(col.shape[1]):
                data[f"{name}{j}"] = col[:, j]
        else:
            data[name] = col
    return pd.DataFrame(data)


# ---- Map ----

def _map_to_pandas(self):
    """The elites as a pandas DataFrame with the columns of ``ite map export --format csv``:
    cell_index, evaluation_index, fitness, d0.., p0.. (needs pandas)."""
    import pandas as pd  # optional (Debian: python3-pandas)

    data = {
        "cell_index": self.cells,
        "evaluation_index": self.evaluation_indices,
        "fitness": self.fitness,
    }
    for j in range(self.descriptor_dim):
        data[f"d{j}"] = self.descriptors[:, j]
    for j in range(self.genome_dim):
        data[f"p{j}"] = self.genomes[:, j]
    return pd.DataFrame(data)


Map.to_pandas = _map_to_pandas


# ---- MapElites ----

def _map_elites_history(self):
    """One record per generation told by this object: generation, num_evaluations, batch_size,
    num_invalid, num_new, num_improved, num_elites, coverage, best_fitness, mean_fitness,
    qd_score, elapsed_s (a numpy record array)."""
    return _records(self._history_columns())


def _map_elites_run(self, evaluate, num_evaluations):
    """ask / evaluate / tell until ``num_evaluations`` evaluations have been told in total (the
    last batch is truncated, as MapElites::run). ``evaluate(genomes)`` takes an (n, d) array and
    returns ``(fitness, descriptors)`` or ``(fitness, descriptors, valid)``."""
    while self.num_evaluations < num_evaluations:
        genomes = self.ask(max_size=num_evaluations - self.num_evaluations)
        result = evaluate(genomes)
        self.tell(*result)
    return self


MapElites.history = property(_map_elites_history)
MapElites.run = _map_elites_run


# ---- robots ----

#: What ``Robot.evaluate`` returns: fitness (n,), descriptors (n, descriptor_dim) (NaN where not
#: valid), valid (n,) bool; ``MapElites.tell(*robot.evaluate(x))`` inserts them.
Evaluations = namedtuple("Evaluations", "fitness descriptors valid")
#: ``Robot.evaluate(..., reasons=True)``: also why each row is not valid ('' when it is).
EvaluationsWithReasons = namedtuple("EvaluationsWithReasons", "fitness descriptors valid reasons")


def _robot_evaluate(self, genomes, threads=1, reasons=False):
    """Evaluates the rows of ``genomes`` (n, genome_dim), genes in [0, 1], on ``threads``
    threads (0: all cores) without the GIL, as ``ite eval`` does (the robot's trial: its
    ``variant``). The results do not depend on ``threads``.

    Returns ``Evaluations(fitness, descriptors, valid)`` (NaN fitness and descriptor where not
    valid), or with ``reasons=True`` also ``reasons``, a list of str. Raises ValueError for a
    wrong shape and, with the robot's message, for a gene that is NaN or outside [0, 1]."""
    fitness, descriptors, valid, why = self._evaluate(genomes, threads)
    if reasons:
        return EvaluationsWithReasons(fitness, descriptors, valid, why)
    return Evaluations(fitness, descriptors, valid)


Robot.evaluate = _robot_evaluate


def _map_run_create(out_dir, robot, threads=0, **spec):
    """Starts a map run of ``robot`` in ``out_dir`` (created; it must not hold a map) and locks
    the folder; writes ``out_dir/config.toml``. ``robot``: an ``ite.Robot``, or a robot name
    with ``make_robot``'s keywords in ``spec`` (``seed=``, ``evaluations=``,
    ``checkpoint_every=``, ``descriptor=``, ...). ``threads`` builds the cells (a CVT)."""
    if isinstance(robot, str):
        robot = make_robot(robot, **spec)
    elif spec:
        raise TypeError("MapRun.create: keywords " + ", ".join(sorted(spec)) +
                        " are make_robot's; give them with a robot name, not an ite.Robot")
    return MapRun._create(out_dir, robot, threads)


MapRun.create = staticmethod(_map_run_create)


def _map_run_stats_history(self):
    """One record per generation of the run's stats.csv: generation, evaluations, elites,
    coverage, best, mean, qd_score, fitness_sum (qd_score + elites * qd_score_offset: the sum of
    fitness over the elites), elapsed_s, cpu_s (NaN when the run has no complete cpu_s column)
    (a numpy record array)."""
    return _records(self._history_columns())


def _map_run_stats_to_pandas(self):
    """``history`` as a pandas DataFrame (needs pandas)."""
    return _records_to_pandas(self.history)


MapRunStats.history = property(_map_run_stats_history)
MapRunStats.to_pandas = _map_run_stats_to_pandas


# ---- adaptation ----

def _adapter_trace(self):
    """One record per observed trial: trial (1-based), entry_index, cell_index, prior, mean,
    stddev, ucb, observed, best_observed, max_mean, stop_threshold, stop_met, genome (sub-array)
    and descriptor (sub-array; NaN for the controller-space baselines)."""
    return _records(self._trace_columns())


Adapter.trace = property(_adapter_trace)


@dataclass
class AdaptationResult:
    """What ``run_adaptation`` returns."""

    trace: np.recarray       #: one record per trial (``Adapter.trace``'s, with measured, valid)
    best_trial_index: int    #: 0-based row of ``trace`` with the best observation
    stop_reason: str         #: 'criterion_met', 'budget_exhausted' or 'max_trials' (this loop's cap)

    @property
    def num_trials(self):
        return len(self.trace)

    @property
    def best(self):
        """The best trial's record."""
        return self.trace[self.best_trial_index]

    @property
    def best_params(self):
        """The parameters of the best trial (a copy)."""
        return np.array(self.trace.genome[self.best_trial_index])

    @property
    def best_value(self):
        return float(self.trace.observed[self.best_trial_index])

    def to_pandas(self):
        """The trace as a DataFrame (genome -> genome0.., descriptor -> descriptor0..)."""
        return _records_to_pandas(self.trace)


def run_adaptation(adapter, robot, max_trials=None, callback=None, noise=None, seed=1):
    """Adapts with ``adapter`` on a robot, trial by trial.

    ``robot`` is either a robot of the library (``ite.make_robot(..., variant="adaptation")``,
    e.g. the damaged hexapod): each trial runs its evaluator in C++, the observation model
    ``noise`` ("paper": the 2015 experiments' N(0.95, 0.1^2) factor; "none"; None: the robot's
    default, as ``ite adapt``) draws from ``Rng::derive(seed, 2)`` as ``ite adapt --seed``; an
    invalid trial (the robot fell) is observed as 0. Or any Python callable ``params ->
    performance`` (the physical-robot case): ``value = robot(p.genome)`` (a read-only float64
    array), observed as it is (``noise`` and ``seed`` do not apply).

    Each trial: ``p = adapter.propose()``, the trial, ``adapter.observe(value)``, then
    ``callback(trial, p, value)`` when given (``trial`` counts from 1). The loop ends when
    ``adapter.should_stop()`` (its stop rule or budget) or after ``max_trials`` trials.

    Returns an AdaptationResult (the trace as a numpy record array, with ``measured`` and
    ``valid`` columns; ``.to_pandas()``). Raises ValueError when a callable returns a value that
    is not a finite number.
    """
    if max_trials is not None and max_trials < 1:
        raise ValueError(f"run_adaptation: max_trials = {max_trials}, expected >= 1 or None")
    cap = 0 if max_trials is None else adapter.num_trials + max_trials
    first = adapter.num_trials
    measured = []
    valid = []
    trials = 0

    if isinstance(robot, Robot):
        def on_robot_trial(p, value, raw, ok):
            nonlocal trials
            trials += 1
            measured.append(raw)
            valid.append(ok)
            if callback is not None:
                callback(trials, p, value)

        # the one adaptation loop of the library (run::run_adaptation) on the robot's trial
        _run_adaptation_robot(adapter, robot, cap, "" if noise is None else noise, seed,
                              on_robot_trial)
    else:
        if noise is not None:
            raise ValueError("run_adaptation: noise is for a robot of the library (an "
                             "ite.Robot); a callable's value is observed as it is")

        def trial(genome):
            raw = robot(genome)
            try:
                value = float(raw)
            except (TypeError, ValueError):
                raise ValueError(f"run_adaptation: the robot returned {raw!r} for trial "
                                 f"{trials + 1}, expected a number") from None
            if not math.isfinite(value):
                raise ValueError(f"run_adaptation: the robot returned {value!r} for trial "
                                 f"{trials + 1}, expected a finite number")
            return value

        def on_trial(p, value):
            nonlocal trials
            trials += 1
            measured.append(value)
            valid.append(True)
            if callback is not None:
                callback(trials, p, value)

        # the one adaptation loop of the library (run::run_adaptation); max_trials in all
        _run_adaptation(adapter, trial, cap, on_trial)
    reason = adapter.stop_reason if adapter.should_stop() else "max_trials"
    columns = adapter._trace_columns()
    # this call's trials (a restored adapter's earlier ones have no measurement here: NaN)
    n = len(columns["trial"])
    columns["measured"] = np.concatenate([np.full(first, np.nan), np.asarray(measured, float)])[:n]
    columns["valid"] = np.concatenate([np.ones(first, bool), np.asarray(valid, bool)])[:n]
    return AdaptationResult(_records(columns), adapter.best_trial_index, reason)


def __getattr__(name):
    # ite.plot imports matplotlib: only when asked for
    if name == "plot":
        import importlib

        module = importlib.import_module(".plot", __name__)
        globals()["plot"] = module
        return module
    raise AttributeError(f"module 'ite' has no attribute {name!r}")
