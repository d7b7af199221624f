"""Maps: the shipped hexapod map read from its C++ files, round trips through Map.save, the CSV
of `ite map export --format csv`, the 2015 importer and pandas."""
import io
import os
import subprocess

import numpy as np
import pytest

import ite
from conftest import HEXAPOD_MAP


def test_shipped_map_as_numpy(hexapod_map):
    m = hexapod_map
    info = m.info
    n = info["elites"]
    assert (info["robot"], info["descriptor"], info["genome_dim"]) == ("hexapod", "duty", 36)
    assert m.genomes.shape == (n, 36) and m.descriptors.shape == (n, 6)
    assert m.fitness.shape == (n,) and m.cells.shape == (n,) and m.cells.dtype == np.int64
    assert np.all(np.diff(m.cells) > 0)  # cell order
    assert np.all((m.genomes >= 0) & (m.genomes <= 1))
    np.testing.assert_array_equal(ite.Grid.hexapod_duty().index_of(m.descriptors), m.cells)
    assert info["cells"]["cells_per_dim"] == [5] * 6 and info["checkpoint"]
    # read-only, and the same array on each access
    assert not m.genomes.flags.writeable
    with pytest.raises(ValueError):
        m.fitness[0] = 1.0
    assert m.genomes is m.genomes
    s = m.stats()
    assert s["num_elites"] == n and s["best_fitness"] == m.fitness.max()


def test_save_round_trip_is_identical(hexapod_map, tmp_path):
    hexapod_map.save(tmp_path / "copy")
    again = ite.Map.load(tmp_path / "copy" / "map.toml")
    for key in ("genomes", "descriptors", "fitness", "cells", "evaluation_indices"):
        np.testing.assert_array_equal(getattr(again, key), getattr(hexapod_map, key))
    assert again.info == hexapod_map.info
    # the payload the C++ writer produced from the Python object is the shipped one
    assert again.to_csv() == hexapod_map.to_csv()
    shipped = [f for f in os.listdir(HEXAPOD_MAP) if f.endswith(".bin")]
    copied = [f for f in os.listdir(tmp_path / "copy") if f.endswith(".bin")]
    assert shipped == copied
    assert (tmp_path / "copy" / copied[0]).read_bytes() == open(
        os.path.join(HEXAPOD_MAP, shipped[0]), "rb").read()


def _parse_csv(text):
    return np.loadtxt(io.StringIO(text), delimiter=",", skiprows=1, ndmin=2)


def test_csv_and_pandas_equal_the_arrays(hexapod_map):
    m = hexapod_map
    rows = _parse_csv(m.to_csv())
    header = m.to_csv().splitlines()[0].split(",")
    assert header[:3] == ["cell_index", "evaluation_index", "fitness"]
    np.testing.assert_array_equal(rows[:, 0], m.cells)
    np.testing.assert_array_equal(rows[:, 2], m.fitness)
    np.testing.assert_array_equal(rows[:, 3:9], m.descriptors)
    np.testing.assert_array_equal(rows[:, 9:], m.genomes)
    pd = __import__("pandas")  # installed by scripts/install_deps.sh: never skipped
    df = m.to_pandas()
    assert list(df.columns) == header
    assert isinstance(df, pd.DataFrame) and len(df) == len(m)
    np.testing.assert_array_equal(df.to_numpy(dtype=float), rows)


def test_cli_export_equals_to_csv(hexapod_map, cli):
    r = subprocess.run([cli, "map", "export", "--format", "csv", HEXAPOD_MAP],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert r.stdout == hexapod_map.to_csv()


def test_import_2015_round_trip(hexapod_map, tmp_path):
    path = tmp_path / "archive.dat"
    path.write_text(hexapod_map.to_ite2015())
    m = ite.Map.import_2015(path)
    assert len(m) == len(hexapod_map)
    np.testing.assert_array_equal(m.cells, hexapod_map.cells)
    np.testing.assert_allclose(m.genomes, hexapod_map.genomes, rtol=0, atol=1e-12)
    np.testing.assert_allclose(m.fitness, hexapod_map.fitness, rtol=0, atol=1e-12)


def test_from_arrays_and_save(tmp_path):
    grid = ite.Grid([4, 4], [0, 0], [1, 1], binning="uniform")
    genomes = np.array([[0.1, 0.2, 0.3], [0.9, 0.8, 0.7], [0.5, 0.5, 0.5]])
    descriptors = genomes[:, :2]
    m = ite.Map.from_arrays(grid, genomes, [1.0, 2.0, 3.0], descriptors)
    assert list(m.cells) == sorted(grid.index_of(descriptors).tolist())
    m.save(tmp_path / "m")
    back = ite.Map.load(tmp_path / "m")
    np.testing.assert_array_equal(back.genomes, m.genomes)
    assert back.info["robot"] == "custom" and not back.is_checkpoint
    with pytest.raises(ValueError, match="one elite per cell"):
        ite.Map.from_arrays(grid, genomes[[0, 0]], [1.0, 2.0], descriptors[[0, 0]])


def test_cvt_map_round_trip(tmp_path):
    import toy

    me = toy.drive(toy.make("iso_line", seed=1, batch=32), 400)
    m = me.to_map()
    m.save(tmp_path / "cvt")
    back = ite.Map.load(tmp_path / "cvt")
    assert back.info["cells"]["kind"] == "cvt" and back.info["cells"]["num_cells"] == 50
    np.testing.assert_array_equal(back.cell_space.centroids, m.cell_space.centroids)
    np.testing.assert_array_equal(back.genomes, m.genomes)
