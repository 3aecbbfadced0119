"""pgmreg.pgm learning: forward sampling against the exact joint, EM against counting and the
network that drew the data, samples CSV files, and the same answers as the C++ tools."""

import subprocess

import numpy as np
import pytest

from pgmreg import pgm

from conftest import REPO

@pytest.fixture
def sprinkler():
    """The sprinkler network, each child listed last: 0 wet grass | 2 sprinkler, 3 rain; 1 cloudy."""
    return REPO / "data" / "demo" / "sprinkler.uai"


def joint(net):
    """P(x) at every joint state, variables in id order (C order), by the product of tables."""
    p = np.zeros(net.graph.cards)
    for x in np.ndindex(*net.graph.cards):
        p[x] = np.exp(net.graph.log_score(list(x)))
    return p


def test_network_reads_children_and_forward_samples_the_joint(sprinkler):
    net = pgm.BayesNet.read(sprinkler)
    assert net.child(3) == 0 and net.cpt_of(0) == 3
    assert net.topological_order == [1, 2, 3, 0]
    p = joint(net)
    assert p.sum() == pytest.approx(1.0, abs=1e-12)
    samples = pgm.forward_sample(net, 100000, seed=3)
    assert samples.shape == (100000, 4) and samples.dtype == np.int32
    freq = np.zeros(net.graph.cards)
    np.add.at(freq, tuple(samples.T), 1.0 / len(samples))
    # Binomial frequencies: within 5 standard errors.
    assert np.all(np.abs(freq - p) <= 5 * np.sqrt(p * (1 - p) / len(samples)) + 1e-12)
    np.testing.assert_array_equal(samples, pgm.forward_sample(net, 100000, seed=3))


def test_em_counts_complete_data_and_recovers_tables_with_missing_cells(sprinkler):
    net = pgm.BayesNet.read(sprinkler)
    data = pgm.forward_sample(net, 20000, seed=1)
    options = pgm.EmOptions()
    options.pseudo_count = 0.0
    counted = pgm.learn_em(net.with_uniform_tables(), data, options=options)
    # Complete data: P(cloudy = 1) is its frequency.
    cloudy = np.exp(counted.net.graph.factors[net.cpt_of(1)].log_values)
    assert cloudy[1] == pytest.approx(np.mean(data[:, 1] == 1), abs=1e-12)
    rng = np.random.default_rng(2)
    hidden = data.copy()
    hidden[rng.random(hidden.shape) < 0.2] = -1
    r = pgm.learn_em(net.with_uniform_tables(), hidden)
    assert r.converged and len(r.objective) == r.iterations + 1
    assert np.all(np.diff(r.objective) >= -1e-9 * np.abs(r.objective[:-1]))
    for f in range(4):
        learned = np.exp(r.net.graph.factors[f].log_values)
        truth = np.exp(net.graph.factors[f].log_values)
        np.testing.assert_allclose(learned, truth, atol=0.03)


def test_samples_csv_round_trip_and_errors(tmp_path):
    data = np.array([[1, -1, 0], [0, 2, -1]])
    pgm.write_samples_csv(tmp_path / "d.csv", data, columns=[2, 0, 1])
    assert (tmp_path / "d.csv").read_text() == "2,0,1\n1,,0\n0,2,\n"
    columns, back = pgm.read_samples_csv(tmp_path / "d.csv", cards=[3, 2, 2])
    assert columns == [2, 0, 1]
    np.testing.assert_array_equal(back, data)
    (tmp_path / "bad.csv").write_text("0\n5\n")
    with pytest.raises(pgm.ParseError, match=r"bad.csv:2: column 1 \(variable 0\) holds '5'"):
        pgm.read_samples_csv(tmp_path / "bad.csv", cards=[2])


def test_same_tables_as_pgm_learn(sprinkler, tmp_path, pgm_learn_cli):
    net = pgm.BayesNet.read(sprinkler)
    data = pgm.forward_sample(net, 3000, seed=4)
    data[np.random.default_rng(5).random(data.shape) < 0.3] = -1
    pgm.write_samples_csv(tmp_path / "d.csv", data)
    subprocess.run([pgm_learn_cli, str(sprinkler), str(tmp_path / "d.csv"), "--init", "uniform",
                    "-o", str(tmp_path / "learned.uai")], check=True, capture_output=True)
    by_cli = pgm.BayesNet.read(tmp_path / "learned.uai")
    here = pgm.learn_em(pgm.BayesNet.read(sprinkler, structure_only=True), data).net
    for f in range(4):
        # The file holds each probability to 17 significant digits.
        np.testing.assert_allclose(np.exp(by_cli.graph.factors[f].log_values),
                                   np.exp(here.graph.factors[f].log_values), rtol=1e-15, atol=1e-300)
