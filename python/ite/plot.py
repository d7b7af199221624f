"""ite.plot: the figures of ``ite plot`` (python/ite_plot) from Python.

The scripts stay what ``ite plot`` runs (files given by path, ``import common``); this module
loads them as ``ite.plot.script(name)`` without putting their folder on ``sys.path``, and adds
functions that take ``ite.Map`` objects directly:

- ``map_image(m)``: a grid map as the 2-D fitness image of ``ite plot map`` (Fig. 4's nested
  layout for more than two dimensions; NaN for empty cells);
- ``map(m, out, title=None)``: the heat map of ``ite plot map`` written to ``out``
  (.png, .svg or .pdf);
- ``main(name, argv)``: runs a script's command line (``main("progress", ["--stats", ...])``);
- ``layout`` and ``common``: the scripts' helper modules.

Matplotlib (python3-matplotlib) is imported with the Agg backend (files, no window).
"""

import builtins
import contextlib
import importlib.util
import os
import sys
import tempfile
import types

import numpy as np

_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "ite_plot")
if not os.path.isdir(_DIR):  # the source tree: python/ite next to python/ite_plot
    _DIR = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "ite_plot")

SCRIPTS = ("common", "layout", "map", "adapt", "progress", "compare", "experiment",
           "arm_experiment")


@contextlib.contextmanager
def _script_imports():
    """While a script loads: its `import common` / `import layout` / `from ite_plot.common ...`
    resolve to ite.plot's modules; sys.path and sys.modules are restored afterwards."""
    names = ("common", "layout", "ite_plot", "ite_plot.common", "ite_plot.layout")
    saved_modules = {k: sys.modules.get(k) for k in names}
    saved_path = list(sys.path)
    try:
        if "common" in _loaded:
            sys.modules["common"] = sys.modules["ite_plot.common"] = _loaded["common"]
        if "layout" in _loaded:
            sys.modules["layout"] = sys.modules["ite_plot.layout"] = _loaded["layout"]
        package = types.ModuleType("ite_plot")
        package.__path__ = [_DIR]
        for k in ("common", "layout"):
            if k in _loaded:
                setattr(package, k, _loaded[k])
        sys.modules["ite_plot"] = package
        yield
    finally:
        sys.path[:] = saved_path
        for k, v in saved_modules.items():
            if v is None:
                sys.modules.pop(k, None)
            else:
                sys.modules[k] = v


_loaded = {}


def script(name):
    """The module of python/ite_plot/NAME.py, loaded once as ite.plot._scripts.NAME."""
    if name not in SCRIPTS:
        raise ValueError(f"ite.plot.script: '{name}', expected one of {', '.join(SCRIPTS)}")
    if name in _loaded:
        return _loaded[name]
    if name not in ("common", "layout"):
        script("common")
        script("layout")
    path = os.path.join(_DIR, name + ".py")
    full = f"{__name__}._scripts.{name}"
    spec = importlib.util.spec_from_file_location(full, path)
    module = importlib.util.module_from_spec(spec)
    with _script_imports():
        spec.loader.exec_module(module)
    sys.modules[full] = module
    _loaded[name] = module
    return module


def main(name, argv):
    """Runs a script's command line as ``ite plot`` does (``python3 ite_plot/NAME.py ARGV``).
    Raises ite.Error when the script stops with an error (its message is on stderr)."""
    module = script(name)
    saved = sys.argv
    sys.argv = [os.path.join(_DIR, name + ".py")] + [str(a) for a in argv]
    try:
        module.main()
    except SystemExit as e:
        if e.code not in (None, 0):
            from . import Error

            raise Error(f"ite.plot.{name}: the figure script failed (exit {e.code}; its "
                        f"message is above)") from None
    finally:
        sys.argv = saved


def __getattr__(name):
    if name in ("common", "layout"):
        return script(name)
    raise AttributeError(f"module 'ite.plot' has no attribute {name!r}")


def _grid_coords(m):
    grid = m.cell_space
    if not hasattr(grid, "cells_per_dim"):
        raise ValueError("ite.plot: a CVT map has no grid layout; use its descriptors "
                         "(m.descriptors) in a scatter plot")
    return np.array([grid.multi_index(int(c)) for c in m.cells], dtype=np.int64), grid


def map_image(m):
    """The fitness of a grid map as a 2-D image (rows = y), NaN for empty cells: dimensions
    0, 2, 4, ... along x and 1, 3, 5, ... along y, the first pair outermost (Fig. 4)."""
    coords, grid = _grid_coords(m)
    return script("layout").image(coords, np.asarray(m.fitness), list(grid.cells_per_dim))


def map(m, out, title=None):  # noqa: A001 (the name of `ite plot map`)
    """Draws a map as ``ite plot map`` does and writes it to ``out`` (.png, .svg or .pdf)."""
    if len(m) == 0:
        raise ValueError("ite.plot.map: the map has no entries to plot")
    info = m.info
    if title is None:
        title = (f"{info['robot']} map ({info['descriptor']} descriptor, {info['damage']}), "
                 f"{info['evaluations']} evaluations, {len(m)} entries")
    with tempfile.TemporaryDirectory(prefix="ite_plot.") as tmp:
        csv = os.path.join(tmp, "map.csv")
        grid = m.cell_space
        if hasattr(grid, "cells_per_dim"):
            coords, _ = _grid_coords(m)
            args = ["--layout", "grid",
                    "--cells-per-dim", ",".join(str(n) for n in grid.cells_per_dim)]
            if grid.num_dims == 2:
                args.append("--bounds=" + ",".join(
                    repr(v) for v in (grid.lower[0], grid.upper[0], grid.lower[1],
                                      grid.upper[1])))
            else:
                for dim, flag in ((0, "--x-labels"), (1, "--y-labels")):
                    labels = []
                    for b in builtins.range(grid.cells_per_dim[dim]):
                        mi = [0] * grid.num_dims
                        mi[dim] = b
                        labels.append(f"{grid.cell_centre(_flat(grid, mi))[dim]:.2g}")
                    args.append(f"{flag}={','.join(labels)}")
        else:
            coords = np.asarray(m.descriptors)[:, :2]
            args = ["--layout", "scatter"]
        with open(csv, "w") as f:
            f.write("cell," + ",".join(f"c{j}" for j in builtins.range(coords.shape[1]))
                    + ",fitness\n")
            for c, row, fit in zip(m.cells, coords, m.fitness):
                f.write(f"{c}," + ",".join(repr(v) for v in row.tolist()) + f",{fit:.6g}\n")
        main("map", ["--csv", csv, "--out", os.fspath(out), "--title", title,
                     "--robot", info["robot"], "--num-cells", str(m.num_cells)] + args)
    return out


def _flat(grid, multi_index):
    flat = 0
    for n, i in zip(grid.cells_per_dim, multi_index):
        flat = flat * n + i
    return flat
