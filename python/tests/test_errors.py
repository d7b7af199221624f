"""C++ exceptions arrive as ite's Python exceptions with the C++ messages; wrong shapes, NaN and
wrong sizes raise clear ValueErrors."""
import numpy as np
import pytest

import ite
import toy


def test_exception_hierarchy():
    assert issubclass(ite.ConfigError, ValueError) and issubclass(ite.ConfigError, ite.Error)
    assert issubclass(ite.IoError, OSError) and issubclass(ite.IoError, ite.Error)
    assert issubclass(ite.NumericalError, ArithmeticError)
    assert issubclass(ite.SimError, ite.Error) and issubclass(ite.Error, RuntimeError)


def test_missing_map_is_an_io_error(tmp_path):
    with pytest.raises(ite.IoError, match=str(tmp_path / "nowhere")) as e:
        ite.Map.load(tmp_path / "nowhere")
    assert isinstance(e.value, OSError)


def test_bad_format_version_is_an_io_error(tmp_path, hexapod_map):
    hexapod_map.save(tmp_path / "m")
    header = tmp_path / "m" / "map.toml"
    header.write_text(header.read_text().replace("format_version = 1", "format_version = 99"))
    with pytest.raises(ite.IoError, match="format_version"):
        ite.Map.load(tmp_path / "m")


def test_config_errors_carry_the_cpp_message():
    with pytest.raises(ite.ConfigError, match="mutation_rate"):
        ite.SampledEmitter(mutation_rate=1.5)
    with pytest.raises(ite.ConfigError, match="binning"):
        ite.Grid([3], [0], [1], binning="nearest")
    with pytest.raises(ite.ConfigError, match="ranker = 'fitness', expected 'improvement', 'objective' or 'threshold'"):
        ite.CmaMeEmitter(ranker="fitness")
    with pytest.raises(ite.ConfigError, match="start = 'first', expected 'random' or 'best'"):
        ite.CmaMeEmitter(start="first")
    with pytest.raises(ite.ConfigError, match="lower"):
        ite.Grid([3, 3], [0, 1], [1, 1])
    with pytest.raises(ite.ConfigError, match="ucb_kappa"):
        ite.Mboa(ite.Map.load(__import__("conftest").HEXAPOD_MAP), ucb_kappa=-1.0)
    with pytest.raises(ValueError, match="insertion_rule"):
        toy.make("sampled", 1, 8).__class__(toy.grid(), ite.SampledEmitter(genome_dim=6),
                                            insertion_rule="best")
    with pytest.raises(ite.ConfigError, match="genome_dim"):
        ite.MultiEmitter([ite.SampledEmitter(genome_dim=6), ite.IsoLineEmitter(genome_dim=5)])


def test_tell_checks_shapes_and_nan():
    me = toy.make("sampled", seed=1, batch=8)
    x = me.ask()
    f, d, _ = toy.toy(x)
    with pytest.raises(ValueError, match=r"descriptors has shape \(8, 3\), expected \(8, 2\)"):
        me.tell(f, np.zeros((8, 3)))
    with pytest.raises(ValueError, match=r"fitness has shape \(7,\), expected \(8,\)"):
        me.tell(f[:7], d)
    bad = f.copy()
    bad[3] = np.nan
    with pytest.raises(ValueError, match=r"fitness\[3\] = nan is not finite; pass valid=False"):
        me.tell(bad, d)
    d2 = d.copy()
    d2[1, 0] = np.inf
    with pytest.raises(ValueError, match=r"descriptors\[1, 0\] = inf"):
        me.tell(f, d2)
    valid = np.ones(8, bool)
    valid[3] = False
    status = me.tell(bad, d, valid=valid)  # a NaN in an invalid row is fine
    assert status[3] == ite.NOT_ADDED
    with pytest.raises(ValueError, match="no batch is outstanding"):
        me.tell(f, d)
    me.ask()
    with pytest.raises(ValueError, match="MapElites::ask: the batch starting at evaluation 8 "
                                         "has not been told yet"):
        me.ask()


def test_wrong_genome_and_descriptor_sizes(hexapod_map):
    with pytest.raises(ValueError, match=r"start has shape \(5,\), expected \(36,\)"):
        ite.BoParams(genome_dim=36, start=np.zeros(5))
    with pytest.raises(ValueError, match=r"index_of: descriptor has shape \(5,\), expected \(6,\)"):
        ite.Grid.hexapod_duty().index_of(np.zeros(5))
    with pytest.raises(ValueError, match="expected a finite number"):
        ite.PolicyGradient(np.array([0.5, np.nan]))
    with pytest.raises(ValueError):  # ITE_CHECK: std::invalid_argument -> ValueError
        ite.PolicyGradient(np.array([0.5, 1.5]))
    mboa = ite.Mboa(hexapod_map)
    mboa.propose()
    with pytest.raises(ValueError, match="finite"):
        mboa.observe(float("nan"))
    with pytest.raises(TypeError, match="ite.Grid or an ite.Cvt"):
        ite.MapElites("grid", ite.SampledEmitter())
