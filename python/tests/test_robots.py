"""The library's robots from Python: make_robot and Robot.evaluate give the numbers of
`ite eval --json` on the same controllers, whatever the threads; bad values raise the C++
messages."""
import json
import os
import subprocess

import numpy as np
import pytest

import ite


def _eval_json(cli, genomes, tmp_path, *flags):
    """`ite eval --json --params-file` on the rows of `genomes`: one dict per controller."""
    f = tmp_path / f"params_{os.getpid()}.txt"
    f.write_text("\n".join(" ".join(repr(float(v)) for v in g) for g in genomes) + "\n")
    r = subprocess.run([cli, "eval", "--json", "--quiet", "--threads", "1", "--params-file",
                        str(f)] + list(flags), capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    return [json.loads(line) for line in r.stdout.splitlines()]


def _cli_error(cli, *args):
    r = subprocess.run([cli] + list(args), capture_output=True, text=True, timeout=120)
    assert r.returncode != 0
    return r.stderr


@pytest.fixture(scope="module")
def damaged():
    return ite.make_robot("hexapod", damage=["missing:3"], slope_deg=0, physics="ode",
                          variant="adaptation")


def _controllers(hexapod_map):
    # the map's best and three others, and one that falls on a missing leg 3
    order = np.argsort(-hexapod_map.fitness)
    return np.array(hexapod_map.genomes[[order[0], order[10], order[500], order[3000]]])


def test_hexapod_shape_and_info(damaged):
    assert damaged.name == "hexapod" and damaged.genome_dim == 36 and damaged.descriptor_dim == 6
    assert damaged.condition == "missing:3"
    info = damaged.info
    assert info["name"] == "hexapod" and info["default_noise"] == "paper"
    assert info["default_map"] == "hexapod_duty" and info["map"]["damage"] == "missing:3"
    assert info["map"]["evaluation"]["variant"] == "adaptation"
    assert "hexapod" in repr(damaged) and "hexapod" in ite.robot_names()


@pytest.mark.parametrize("variant", ["adaptation", "map"])
def test_hexapod_equals_ite_eval(variant, hexapod_map, cli, tmp_path):
    robot = ite.make_robot("hexapod", damage="missing:3", variant=variant)
    x = _controllers(hexapod_map)
    ev = robot.evaluate(x, reasons=True)
    expected = _eval_json(cli, x, tmp_path, "--damage", "missing:3", "--variant", variant)
    assert len(expected) == len(x) == len(ev.fitness)
    for i, e in enumerate(expected):
        assert bool(ev.valid[i]) == e["alive"], i
        assert ev.reasons[i] == e["reason"], i
        if e["alive"]:
            assert ev.fitness[i] == e["fitness"], i
            np.testing.assert_array_equal(ev.descriptors[i], e["descriptor"])
        else:
            assert np.isnan(ev.fitness[i]) and np.isnan(ev.descriptors[i]).all()
    if variant == "map":
        assert not ev.valid.all(), "one controller should fall under the map's death rules"


def test_threads_do_not_change_the_results(damaged, hexapod_map):
    x = _controllers(hexapod_map)
    one = damaged.evaluate(x, threads=1)
    two = damaged.evaluate(x, threads=2)
    again = damaged.evaluate(x, threads=1)  # evaluators reused: the same numbers
    for a in (two, again):
        np.testing.assert_array_equal(one.fitness, a.fitness)
        np.testing.assert_array_equal(one.descriptors, a.descriptors)
        np.testing.assert_array_equal(one.valid, a.valid)


def test_arm_equals_ite_eval(cli, tmp_path):
    rng = np.random.default_rng(3)
    x = rng.uniform(size=(20, 8))
    ev = ite.make_robot("arm").evaluate(x)  # its map trial (a damaged arm: variant adaptation)
    expected = _eval_json(cli, x, tmp_path, "--robot", "arm")
    assert ev.valid.all()
    np.testing.assert_array_equal(ev.fitness, [e["performance"] for e in expected])
    np.testing.assert_array_equal(ev.descriptors, [e["end_effector"] for e in expected])


def test_evaluate_feeds_map_elites():
    arm = ite.make_robot("arm")
    me = ite.MapElites(ite.Grid([10, 10], [-1, -1], [1, 1]), ite.PolynomialEmitter(genome_dim=8),
                       batch_size=16, num_random_init=16, seed=2)
    for _ in range(3):
        me.tell(*arm.evaluate(me.ask()))
    assert me.num_evaluations == 48 and me.num_elites > 0


def test_bad_genomes_raise_the_cpp_message(damaged, cli):
    with pytest.raises(ValueError, match=r"Robot.evaluate: genomes has shape \(2, 35\), "
                                         r"expected \(n, 36\)"):
        damaged.evaluate(np.full((2, 35), 0.5))
    with pytest.raises(ValueError, match=r"genomes has shape \(36,\)"):
        damaged.evaluate(np.full(36, 0.5))
    x = np.full((3, 36), 0.5)
    x[1, 4] = np.nan
    x[2, 0] = 1.5
    with pytest.raises(ValueError) as e:
        damaged.evaluate(x, threads=2)
    # the first bad row, with the controller's own message
    assert str(e.value) == ("Robot.evaluate: genomes[1]: HexapodController: parameter p4 is nan, "
                            "expected a number in [0, 1]")
    arm = ite.make_robot("arm")
    with pytest.raises(ValueError, match=r"genomes\[0\]: arm: genome\[7\] = 2, expected in \[0, 1\]"):
        arm.evaluate(np.array([[0.5] * 7 + [2.0]]))
    assert len(damaged.evaluate(np.zeros((0, 36))).fitness) == 0


@pytest.mark.parametrize("kwargs, cli_args", [
    ({"damage": "missing:9"}, ["eval", "--reference", "--damage", "missing:9"]),
    ({"name": "walker"}, ["map", "--robot", "walker", "--out", "/nonexistent/x"]),
    ({"variant": "sideways"}, None),
    ({"name": "arm", "slope_deg": 5.0}, None),
    # ite map builds its robot with make_robot too
    ({"physics": "bullet"}, ["map", "--physics", "bullet", "--out", "/nonexistent/x"]),
    ({"name": "arm", "descriptor": "duty"},
     ["map", "--robot", "arm", "--descriptor", "duty", "--out", "/nonexistent/x"]),
])
def test_bad_robots_raise_config_error(kwargs, cli_args, cli):
    kwargs = dict(kwargs)
    name = kwargs.pop("name", "hexapod")
    with pytest.raises(ite.ConfigError) as e:
        ite.make_robot(name, **kwargs)
    message = str(e.value)
    assert message
    if cli_args is not None:
        assert message in _cli_error(cli, *cli_args)  # the CLI's message
    if "variant" in kwargs:
        assert message == "variant 'sideways': expected 'map' or 'adaptation'"
