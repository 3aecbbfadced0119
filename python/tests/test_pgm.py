"""pgmreg.pgm against independent answers: enumeration in NumPy, the shared UAI reference
solutions, and round trips through the file formats."""

import itertools
import math
import threading
import time

import numpy as np
import pytest

from pgmreg import pgm


def joint_table(cards, factors):
    """The unnormalised joint of (variables, table) factors by NumPy broadcasting."""
    logp = np.zeros(cards)
    for variables, table in factors:
        shape = [1] * len(cards)
        order = np.argsort(variables)
        t = np.transpose(np.log(table), order)
        for v, c in zip(sorted(variables), t.shape):
            shape[v] = c
        logp = logp + t.reshape(shape)
    return logp


def small_model(rng):
    cards = [2, 3, 2, 4]
    factors = [([0], rng.random(2) + 0.1), ([1, 0], rng.random((3, 2)) + 0.1),
               ([2, 1], rng.random((2, 3)) + 0.1), ([1, 3], rng.random((3, 4)) + 0.1)]
    g = pgm.FactorGraph(cards)
    for variables, table in factors:
        g.add_factor(pgm.Factor(variables, [cards[v] for v in variables], table.ravel()))
    return cards, factors, g


def test_marginals_and_log_z_match_enumeration():
    # Tolerance 1e-12: exact algorithms on a tiny model differ from NumPy only by rounding.
    cards, factors, g = small_model(np.random.default_rng(1))
    logp = joint_table(cards, factors)
    log_z = np.log(np.exp(logp).sum())
    p = np.exp(logp - log_z)
    for algorithm in ["tree", "jtree", "brute", "auto"]:
        r = pgm.solve(g, algorithm=algorithm)
        assert r.exact
        assert r.log_z == pytest.approx(log_z, abs=1e-12)
        for v in range(len(cards)):
            other = tuple(a for a in range(len(cards)) if a != v)
            np.testing.assert_allclose(r.beliefs[v], p.sum(axis=other), atol=1e-12)


def test_map_matches_enumeration_and_evidence_conditions():
    cards, factors, g = small_model(np.random.default_rng(2))
    logp = joint_table(cards, factors)
    r = pgm.solve(g, semiring="max")
    assert tuple(r.map) == np.unravel_index(np.argmax(logp), logp.shape)
    assert r.log_z == pytest.approx(logp.max(), abs=1e-12)
    assert g.log_score(list(r.map)) == pytest.approx(logp.max(), abs=1e-12)
    # Evidence x1 = 2, as a dict and as an Evidence: the conditional of the enumeration.
    cond = np.exp(logp[:, 2, :, :])
    for evidence in [{1: 2}, pgm.Evidence({1: 2})]:
        r = pgm.solve(g, evidence)
        np.testing.assert_allclose(r.beliefs[0], cond.sum(axis=(1, 2)) / cond.sum(), atol=1e-12)
        np.testing.assert_allclose(r.beliefs[1], [0, 0, 1], atol=0)
        assert r.log_z == pytest.approx(math.log(cond.sum()), abs=1e-12)


def test_soft_evidence_multiplies_in():
    cards, factors, g = small_model(np.random.default_rng(3))
    e = pgm.Evidence()
    e.set_likelihood(3, np.array([1.0, 0.5, 0.0, 2.0]))
    joint = np.exp(joint_table(cards, factors)) * np.array([1.0, 0.5, 0.0, 2.0])
    r = pgm.solve(g, e)
    np.testing.assert_allclose(r.beliefs[0], joint.sum(axis=(1, 2, 3)) / joint.sum(), atol=1e-12)


def test_factor_algebra_and_layout():
    a = pgm.Factor([1, 0], [3, 2], np.arange(1, 7, dtype=float))  # given over (x1, x0)
    assert a.variables == [0, 1] and a.cards == [2, 3]
    # Stored over the sorted scope (x0, x1): the transpose of the given table.
    np.testing.assert_allclose(np.exp(a.log_values), np.arange(1, 7).reshape(3, 2).T)
    b = pgm.Factor([0], [2], np.log([2.0, 3.0]), log=True)
    prod = a * b
    np.testing.assert_allclose(np.exp(prod.log_values),
                               np.arange(1, 7).reshape(3, 2).T * np.array([[2.0], [3.0]]))
    np.testing.assert_allclose(np.exp(a.marginal([1]).log_values), [3, 7, 11])
    np.testing.assert_allclose(np.exp(a.marginal([1], "max").log_values), [2, 4, 6])
    np.testing.assert_allclose(np.exp(a.reduce(0, 1).log_values), [2, 4, 6])
    assert np.exp(a.normalised().log_values).sum() == pytest.approx(1.0)


def test_pairwise_mrf_with_tables_and_computed_potentials():
    # A chain of 4 variables with 30 states: points on a line, the seed paper's Gaussian of the
    # distance, as a DistancePotential and as the same TablePotential, and a SeparablePotential.
    rng = np.random.default_rng(4)
    n, states = 4, 30
    points = [rng.random((states, 3)) for _ in range(n)]
    a, delta = 0.4, 0.2
    mrf_computed, mrf_table = pgm.PairwiseMRF([states] * n), pgm.PairwiseMRF([states] * n)
    for v in range(n):
        u = np.log(rng.random(states) + 0.05)
        mrf_computed.set_unary(v, u)
        mrf_table.set_unary(v, u)
    for v in range(n - 1):
        d = np.linalg.norm(points[v][:, None, :] - points[v + 1][None, :, :], axis=2)
        mrf_computed.add_edge(v, v + 1, pgm.DistancePotential(points[v], points[v + 1], a, delta))
        mrf_table.add_edge(v, v + 1, pgm.TablePotential(-(a - d) ** 2 / (2 * delta**2)))
    for semiring in ["sum", "max"]:
        c = pgm.tree_bp(mrf_computed, semiring=semiring)
        t = pgm.tree_bp(mrf_table, semiring=semiring)
        assert c.log_z == pytest.approx(t.log_z, abs=1e-9)
        for bc, bt in zip(c.beliefs, t.beliefs):
            np.testing.assert_allclose(bc, bt, atol=1e-9)
        if semiring == "max":
            assert list(c.map) == list(t.map)
    # The factor-graph form agrees with the MRF's own answer.
    exact = pgm.junction_tree(mrf_table.to_factor_graph())
    assert exact.log_z == pytest.approx(pgm.tree_bp(mrf_table).log_z, abs=1e-9)
    # Separable: g_i + h_j in place of a distance.
    g, h = rng.random(states), rng.random(states)
    sep = pgm.PairwiseMRF([states, states])
    sep.add_edge(0, 1, pgm.SeparablePotential(g, h, 1.0, 0.3))
    tab = pgm.PairwiseMRF([states, states])
    tab.add_edge(0, 1, pgm.TablePotential(-(1.0 - (g[:, None] + h[None, :])) ** 2 / (2 * 0.09)))
    assert pgm.tree_bp(sep).log_z == pytest.approx(pgm.tree_bp(tab).log_z, abs=1e-9)


def test_tree_bp_sum_absolute_tolerance():
    # 400 states per variable: the spatial kernel, which by default drops what weighs below 1e-5
    # of each message's largest entry weighted by the receiver; 0 turns that off. Both within
    # 1e-6 of the stored table's answer (the C++ tests' bound on marginals).
    rng = np.random.default_rng(5)
    n, states = 3, 400
    points = rng.random((states, 3))
    d = np.linalg.norm(points[:, None, :] - points[None, :, :], axis=2)
    computed, table = pgm.PairwiseMRF([states] * n), pgm.PairwiseMRF([states] * n)
    for v in range(n):
        u = -np.sum((points - points[v * 50]) ** 2, axis=1) / (2 * 0.1**2)
        computed.set_unary(v, u)
        table.set_unary(v, u)
    for v in range(n - 1):
        computed.add_edge(v, v + 1, pgm.DistancePotential(points, points, 0.3, 0.05))
        table.add_edge(v, v + 1, pgm.TablePotential(-(0.3 - d) ** 2 / (2 * 0.05**2)))
    options = pgm.TreeBPOptions()
    assert options.messages.sum_absolute_tolerance == pytest.approx(1e-5)
    reference = pgm.tree_bp(table)
    for tolerance in [1e-5, 0.0]:
        options.messages.sum_absolute_tolerance = tolerance
        r = pgm.tree_bp(computed, options=options)
        assert r.log_z == pytest.approx(reference.log_z, abs=1e-6)
        for b, bt in zip(r.beliefs, reference.beliefs):
            np.testing.assert_allclose(b, bt, atol=1e-6)


def test_loopy_trws_and_gibbs_on_a_cycle():
    rng = np.random.default_rng(5)
    n, k = 6, 3
    mrf = pgm.PairwiseMRF([k] * n)
    for v in range(n):
        mrf.add_edge(v, (v + 1) % n, pgm.TablePotential(rng.normal(size=(k, k))))
    exact_sum = pgm.brute_force(mrf.to_factor_graph())
    exact_max = pgm.brute_force(mrf.to_factor_graph(), semiring="max")
    loopy = pgm.loopy_bp(mrf)
    assert loopy.converged and not loopy.exact
    assert loopy.log_z == pytest.approx(exact_sum.log_z, abs=0.5)
    t = pgm.trws(mrf)
    assert t.bound >= exact_max.log_z - 1e-9 >= t.log_z - 1e-9 - (t.bound - t.log_z)
    assert t.log_z <= exact_max.log_z + 1e-9
    options = pgm.GibbsOptions()
    options.samples, options.seed = 20000, 3
    for block_states in (0, 9):  # single-site, and each pair drawn jointly
        options.block_states = block_states
        s = pgm.gibbs(mrf, options=options)
        assert s.r_hat < 1.1
        # Rao-Blackwellised estimates from 4 x 20,000 sweeps: well within 0.02 of the truth.
        for b, e in zip(s.beliefs, exact_sum.beliefs):
            np.testing.assert_allclose(b, e, atol=0.02)


def test_errors_are_python_exceptions_with_the_cpp_message(tmp_path):
    with pytest.raises(pgm.ModelError, match="negative"):
        pgm.Factor([0], [2], np.array([0.5, -1.0]))
    g = pgm.FactorGraph([2, 2])
    with pytest.raises(pgm.EvidenceError):
        pgm.solve(g, {0: 5})
    with pytest.raises(pgm.Error, match="semiring"):
        pgm.solve(g, semiring="product")
    bad = tmp_path / "bad.uai"
    bad.write_text("MARKOV\n2\n2 2\n1\n2 0 1\n4\n0.1 0.2\n")  # truncated table
    with pytest.raises(pgm.ParseError, match="bad.uai"):
        pgm.read_uai_model(bad)
    assert issubclass(pgm.ParseError, pgm.Error) and issubclass(pgm.Error, RuntimeError)


def test_uai_and_fg_round_trips(tmp_path):
    cards, _, g = small_model(np.random.default_rng(6))
    pgm.write_uai_model(tmp_path / "m.uai", g)
    kind, back = pgm.read_uai_model(tmp_path / "m.uai")
    assert kind == "MARKOV" and back.cards == cards
    assert pgm.solve(back).log_z == pytest.approx(pgm.solve(g).log_z, abs=1e-9)
    pgm.write_libdai_fg(tmp_path / "m.fg", g)
    assert pgm.solve(pgm.read_libdai_fg(tmp_path / "m.fg")).log_z == pytest.approx(
        pgm.solve(g).log_z, abs=1e-9)
    r = pgm.solve(g)
    pgm.write_uai_result(tmp_path / "m.uai.MAR", "MAR", r)
    read = pgm.read_uai_result(tmp_path / "m.uai.MAR")
    assert read["task"] == "MAR"
    for b, e in zip(read["solutions"][0]["marginals"], r.beliefs):
        np.testing.assert_allclose(b, e, atol=1e-9)


def test_inference_releases_the_gil():
    # While one thread samples for about half a second, the main thread keeps running Python:
    # with the GIL held it could not run at all until the call returned.
    rng = np.random.default_rng(7)
    mrf = pgm.PairwiseMRF([3] * 6)
    for v in range(6):
        mrf.add_edge(v, (v + 1) % 6, pgm.TablePotential(rng.normal(size=(3, 3))))
    options = pgm.GibbsOptions()
    options.samples = 200000
    # The main thread notes the time while the worker is in the call. Held, the GIL would leave
    # one gap in those times as long as the call itself; released, gaps are only the OS
    # scheduler's (milliseconds, even with OpenMP's threads on both cores). Rates of spinning
    # are no measure: a loaded CI machine gives the main thread a tenth of its usual speed.
    results, call = [], {}

    def sample():
        call["start"] = time.perf_counter()
        results.append(pgm.gibbs(mrf, options=options))
        call["end"] = time.perf_counter()

    worker = threading.Thread(target=sample)
    seen = []
    worker.start()
    while worker.is_alive():
        seen.append(time.perf_counter())
    worker.join()
    assert len(results) == 1
    inside = [call["start"]] + [t for t in seen if call["start"] < t < call["end"]] + [call["end"]]
    longest_gap = max(b - a for a, b in zip(inside, inside[1:]))
    duration = call["end"] - call["start"]
    assert duration > 0.1, f"the call took {duration:.3f} s, too short to tell"
    assert longest_gap < 0.5 * duration, (
        f"the main thread stood still {longest_gap:.3f} s of the call's {duration:.3f} s")
    # And answers do not depend on the thread that asks.
    _, _, g = small_model(np.random.default_rng(7))
    expected = pgm.solve(g).log_z
    logs = []
    threads = [threading.Thread(target=lambda: logs.append(pgm.solve(g).log_z)) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert logs == [expected] * 4


INSTANCES = ["spec-example/markov.uai", "merlin/ChestClinic.uai", "merlin/cancer.uai",
             "uai2014/Grids_12.uai", "uai2014/Promedus_24.uai", "uai2014/ObjectDetection_32.uai"]


@pytest.mark.parametrize("name", INSTANCES)
def test_shared_uai_instances_match_their_reference_solutions(shared_data, name):
    path = shared_data / "uai" / name
    _, g = pgm.read_uai_model(path)
    evid = path.with_name(path.name + ".evid")
    evidence = pgm.read_uai_evidence(evid, g)[0] if evid.exists() else None
    pr = pgm.read_uai_result(path.with_name(path.name + ".PR"))["solutions"][0]["log10_z"]
    mar = pgm.read_uai_result(path.with_name(path.name + ".MAR"))["solutions"][0]["marginals"]
    map_ref = pgm.read_uai_result(path.with_name(path.name + ".MAP"))["solutions"][0]["assignment"]
    r = pgm.solve(g, evidence)
    # The reference files are rounded to 6 significant digits (PROVENANCE.md): 1e-3 in log10 Z
    # relative to its size, 1e-6 in a marginal.
    assert r.log_z / math.log(10) == pytest.approx(pr, abs=1e-3 * max(1.0, abs(pr)))
    for b, e in zip(r.beliefs, mar):
        np.testing.assert_allclose(b, e, atol=1e-6)
    m = pgm.solve(g, evidence, semiring="max")
    assert g.log_score(list(m.map)) == pytest.approx(g.log_score(map_ref), abs=1e-9)
