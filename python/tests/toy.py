"""The toy task and the MAP-Elites setups of the equality tests: must stay equal to
reference_run.cpp's."""
import numpy as np

import ite

GENOME_DIM = 6


def toy(genomes):
    """fitness = -sum_i (x_i - 0.5)^2 (in gene order), descriptor = (x_0, x_1); invalid when
    x_2 > 0.9. Elementwise float64 operations in the C++ order, so bit-identical."""
    f = np.zeros(len(genomes))
    for i in range(genomes.shape[1]):
        d = genomes[:, i] - 0.5
        f -= d * d
    valid = ~(genomes[:, 2] > 0.9)
    return f, genomes[:, :2].copy(), valid


def toy_observation(genome):
    """-sum_i (g_i - 0.3)^2 in gene order (Python floats: IEEE doubles, as in C++)."""
    v = 0.0
    for x in genome.tolist():
        v -= (x - 0.3) * (x - 0.3)
    return v


def grid():
    return ite.Grid([10, 10], [0.0, 0.0], [1.0, 1.0], binning="uniform")


def cvt():
    return ite.Cvt(50, [0.0, 0.0], [1.0, 1.0], num_samples=5000, num_iterations=20, seed=3)


def setup(name):
    """(cells, emitter, insertion_rule) of a named setup."""
    g = GENOME_DIM
    sampled = ite.SampledEmitter(genome_dim=g)
    polynomial = ite.PolynomialEmitter(genome_dim=g)
    iso = ite.IsoLineEmitter(genome_dim=g)
    if name == "sampled":
        return grid(), sampled, "paper"
    if name == "polynomial":
        return grid(), polynomial, "elitist"
    if name == "iso_line":
        return cvt(), iso, "elitist"
    if name == "curiosity":
        return grid(), ite.IsoLineEmitter(genome_dim=g, selector="curiosity"), "elitist"
    if name == "cma_me":
        return grid(), ite.CmaMeEmitter(genome_dim=g, sigma0=0.2, num_emitters=2), "elitist"
    if name == "cma_mae":
        return grid(), ite.CmaMeEmitter(genome_dim=g, sigma0=0.2, num_emitters=2,
                                        ranker="threshold", learning_rate=0.1,
                                        threshold_min=-1.0), "elitist"
    if name == "cma_opt":
        opt = ite.CmaMeEmitter(genome_dim=g, sigma0=0.2, ranker="objective", start="best")
        return grid(), ite.MultiEmitter([iso, opt]), "elitist"
    if name == "multi_fixed":
        return cvt(), ite.MultiEmitter([sampled, iso], allocation="fixed",
                                       shares=[1.0, 3.0]), "elitist"
    if name == "multi_bandit":
        cma = ite.CmaMeEmitter(genome_dim=g, sigma0=0.2)
        poly_c = ite.PolynomialEmitter(genome_dim=g, selector=ite.Selector("curiosity"))
        return grid(), ite.MultiEmitter([iso, cma, poly_c], allocation="bandit",
                                        num_active=2), "paper"
    raise ValueError(name)


SETUPS = ["sampled", "polynomial", "iso_line", "curiosity", "cma_me", "cma_mae", "cma_opt", "multi_fixed",
          "multi_bandit"]


def make(name, seed, batch):
    cells, emitter, rule = setup(name)
    return ite.MapElites(cells, emitter, batch_size=batch, num_random_init=2 * batch, seed=seed,
                         insertion_rule=rule)


def drive(me, evals):
    while me.num_evaluations < evals:
        x = me.ask(max_size=evals - me.num_evaluations)
        me.tell(*toy(x))
    return me
