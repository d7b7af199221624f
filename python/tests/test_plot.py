"""ite.plot: the ite plot scripts loaded as a package, and maps drawn from Map objects."""
import os
import subprocess
import sys

import numpy as np

import ite
from conftest import SOURCE_DIR


def test_map_image_has_the_papers_layout(hexapod_map):
    img = ite.plot.map_image(hexapod_map)
    assert img.shape == (125, 125)
    assert np.count_nonzero(~np.isnan(img)) == len(hexapod_map)
    assert np.nanmax(img) == hexapod_map.fitness.max()


def test_map_figure_from_a_map_object(hexapod_map, tmp_path):
    out = tmp_path / "map.png"
    ite.plot.map(hexapod_map, out)
    assert out.stat().st_size > 10000
    grid = ite.Grid([8, 8], [0, 0], [1, 1], binning="uniform")
    g = np.random.default_rng(1).uniform(0, 1, (40, 3))
    m = ite.Map.from_arrays(grid, g[:1], [1.0], g[:1, :2])
    ite.plot.map(m, tmp_path / "small.svg")
    assert (tmp_path / "small.svg").exists()


def test_scripts_load_without_touching_sys_path_or_modules():
    before = list(sys.path)
    for name in ite.plot.SCRIPTS:
        assert hasattr(ite.plot.script(name), "__file__")
    assert sys.path == before
    assert "common" not in sys.modules and "layout" not in sys.modules
    assert ite.plot.layout.image_shape([5] * 6) == (125, 125)


def test_the_cli_still_runs_the_scripts_by_path():
    script = os.path.join(SOURCE_DIR, "python", "ite_plot", "map.py")
    r = subprocess.run([sys.executable, script, "--help"], capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 0 and "--csv" in r.stdout
