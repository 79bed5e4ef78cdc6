"""The compiled engine (``engine="numba"``) against the Python engine, bit for bit."""
import os
import random
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ogahc_nx as ox
from ogahc_nx import _engine
from reference import (grid_rooms, literal_algorithm_1_on_edges, random_transitions,
                       random_weighted_edges)

pytest.importorskip("numba")

seeds = st.integers(0, 2**32 - 1)
SCHEMES = ["uniform", "on_policy", "off_policy"]


def random_graph(seed, n_min=4, n_max=40):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(n_min, n_max + 1))
    return ox.transition_graph(random_transitions(rng, n, n_transitions=int(rng.integers(n, 8 * n))))


def old_partition(G, seed, n_old):
    rng = random.Random(seed)
    old = [set() for _ in range(n_old)]
    for v in sorted(G):
        if rng.random() < 0.7:  # some nodes unconstrained (first visited since)
            old[rng.randrange(n_old)].add(v)
    return [c for c in old if c]


def both(make, **stop):
    """Run two fresh agglomerations, one per engine; return them."""
    out = []
    for engine in ("python", "numba"):
        agg = make()
        agg.run(engine=engine, **stop)
        out.append(agg)
    return out


def assert_same(py, nb):
    assert py.partition() == nb.partition()
    assert py.merges == nb.merges  # ids, linkage values (exact float equality), sizes
    Zp, Zn = py.linkage_matrix(), nb.linkage_matrix()
    assert Zp.tobytes() == Zn.tobytes()
    assert py.clusters() == nb.clusters()


@settings(max_examples=80, deadline=None)
@given(seeds, st.sampled_from(["ncut", "m"]), st.sampled_from(SCHEMES),
       st.floats(-2.0, 3.0), st.integers(1, 8), st.booleans(), st.integers(0, 3))
def test_engines_agree(seed, criterion, scheme, psi, k, by_psi, n_constraints):
    G = random_graph(seed)
    constraints = [ox.PartitionConstraint(old_partition(G, seed + i, 2 + i))
                   for i in range(n_constraints)] or None
    stop = {"psi": psi} if by_psi else {"n_clusters": k}
    py, nb = both(lambda: ox.Agglomeration(G, criterion=criterion, weights=scheme,
                                           constraints=constraints), **stop)
    assert_same(py, nb)
    assert ox.agglomerative_clustering(G, criterion=criterion, weights=scheme,
                                       constraints=constraints, engine="numba", **stop) \
        == py.partition()


@settings(max_examples=40, deadline=None)
@given(seeds, st.sampled_from(["ncut", "m"]))
def test_engines_agree_on_the_full_hierarchy(seed, criterion):
    G = random_graph(seed)
    py, nb = both(lambda: ox.Agglomeration(G, criterion=criterion))
    assert_same(py, nb)


@settings(max_examples=40, deadline=None)
@given(seeds, st.sampled_from(["ncut", "m"]), st.integers(0, 5))
def test_engines_agree_on_real_valued_weights_with_repeated_edges(seed, criterion, zeros):
    # from_weighted_edges accepts any non-negative weights (zero included) and
    # repeated edges; real-valued weights exercise the summation order of masses.
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 40))
    m = int(rng.integers(n, 6 * n))
    edges = [(int(rng.integers(n)), int(rng.integers(n)), float(rng.exponential()))
             for _ in range(m)]
    edges += [(int(rng.integers(n)), int(rng.integers(n)), 0.0) for _ in range(zeros)]
    py, nb = both(lambda: ox.Agglomeration.from_weighted_edges(range(n), edges, criterion=criterion))
    assert_same(py, nb)


@settings(max_examples=30, deadline=None)
@given(seeds, st.floats(-1.5, -0.05), st.floats(-1.5, -0.05))
def test_resumed_kernel_runs_equal_python_runs(seed, psi1, psi2):
    low, high = sorted((psi1, psi2))
    G = random_graph(seed)
    py, nb = ox.Agglomeration(G), ox.Agglomeration(G)
    for stop in ({"psi": low}, {"psi": high}, {"n_clusters": 2}, {"psi": None}):
        assert py.run(engine="python", **stop) == nb.run(engine="numba", **stop)
    assert_same(py, nb)


@settings(max_examples=30, deadline=None)
@given(seeds, st.integers(1, 6))
def test_steps_continue_a_kernel_run(seed, k):
    G = random_graph(seed)
    py, nb = ox.Agglomeration(G), ox.Agglomeration(G)
    py.run(psi=-0.5, engine="python")
    nb.run(psi=-0.5, engine="numba")
    assert sorted(map(tuple, py.cluster_graph.edges(data="mass"))) == \
        sorted(map(tuple, nb.cluster_graph.edges(data="mass")))
    assert list(py.steps(n_clusters=k)) == list(nb.steps(n_clusters=k))
    assert_same(py, nb)
    assert nb.run(psi=None) == py.run(psi=None)  # each keeps its engine ("auto")


@settings(max_examples=12, deadline=None)
@given(seeds, st.sampled_from(["ncut", "m"]), st.sampled_from([0.0, 0.3, 1.0]),
       st.integers(0, 2))
def test_engines_agree_on_larger_graphs_with_hubs(seed, criterion, hub_share, n_constraints):
    # Hundreds of states, so that clusters grow long neighbour lists (the kernel's pool
    # grows), best pairs are merged away often (its lower bounds are read again), and a
    # hub state (an absorbing state many states reach) meets most clusters.
    rng = np.random.default_rng(seed)
    n = int(rng.integers(300, 700))
    transitions = random_transitions(rng, n, n_transitions=4 * n)
    hub = [(int(s), 0, n) for s in np.flatnonzero(rng.random(n) < hub_share)]
    G = ox.transition_graph(transitions + hub)
    constraints = [ox.PartitionConstraint(old_partition(G, seed + i, 3 + 2 * i))
                   for i in range(n_constraints)] or None
    py, nb = both(lambda: ox.Agglomeration(G, criterion=criterion, constraints=constraints))
    assert_same(py, nb)


def test_kernel_on_rooms_finds_the_rooms():
    transitions, rooms, _ = grid_rooms(6, 6, n_rooms=3)
    G = ox.transition_graph(transitions)
    P = ox.agglomerative_clustering(G, n_clusters=3, engine="numba")
    assert all(any(room <= c for c in P) for room in rooms)


@settings(max_examples=25, deadline=None)
@given(seeds, st.sampled_from([0, 1, 2.5]), st.sampled_from(["ncut", "m"]))
def test_ogahc_engines_agree(seed, rho, criterion):
    rng = np.random.default_rng(seed)
    transitions = random_transitions(rng, int(rng.integers(6, 40)))
    runs = []
    for engine in ("python", "numba"):
        clusterer = ox.OGAHC(psi=-0.3 if criterion == "ncut" else 1.0, rho=rho,
                             criterion=criterion, engine=engine)
        for part in np.array_split(np.arange(len(transitions)), 3):
            clusterer.update([transitions[i] for i in part])
        runs.append([r.partition for r in clusterer.history])
    assert runs[0] == runs[1]


def test_engine_errors(monkeypatch):
    G = ox.transition_graph([(0, 0, 1), (1, 0, 0), (1, 0, 2)])
    with pytest.raises(ValueError, match="unknown engine 'fortran'"):
        ox.agglomerative_clustering(G, psi=0, engine="fortran")
    with pytest.raises(ValueError, match="cannot evaluate predicate constraints"):
        ox.agglomerative_clustering(G, psi=0, engine="numba", constraints=lambda p, q: True)
    # "auto" falls back to Python for predicates, and when Numba is missing.
    assert ox.agglomerative_clustering(G, psi=0, constraints=lambda p, q: True) == [frozenset({0, 1, 2})]
    # "auto" keeps small graphs on Python: loading the compiled kernel costs more there.
    assert _engine.resolve_engine("auto", n_states=_engine.AUTO_KERNEL_MIN_STATES - 1) == "python"
    assert _engine.resolve_engine("auto", n_states=_engine.AUTO_KERNEL_MIN_STATES) == (
        "numba" if _engine.numba_available() else "python")
    # Beyond the kernel's exact pair keys: "auto" takes Python, "numba" says why not.
    assert _engine.KERNEL_MAX_STATES ** 2 < 2**53 <= (_engine.KERNEL_MAX_STATES + 1) ** 2
    assert _engine.resolve_engine("auto", n_states=_engine.KERNEL_MAX_STATES + 1) == "python"
    with pytest.raises(ValueError, match="handles up to 94,906,265 states"):
        _engine.resolve_engine("numba", n_states=_engine.KERNEL_MAX_STATES + 1)
    monkeypatch.setattr(_engine, "numba_available", lambda: False)
    assert _engine.resolve_engine("auto") == "python"
    with pytest.raises(ImportError, match=r"ogahc_nx\[fast\]"):
        ox.agglomerative_clustering(G, psi=0, engine="numba")
    with pytest.raises(ValueError, match="unknown engine"):
        ox.OGAHC(engine="gpu")


def test_importing_the_package_does_not_import_numba():
    code = ("import sys, ogahc_nx as ox; G = ox.transition_graph([(0, 0, 1)]); "
            "ox.agglomerative_clustering(G, psi=0, engine='python'); "
            "print('numba' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


@settings(max_examples=40, deadline=None)
@given(seeds, st.sampled_from(["ncut", "m"]), st.sampled_from(SCHEMES), st.integers(1, 6),
       st.sampled_from([3, 4]))
def test_array_path_equals_the_graph_path(seed, criterion, scheme, n_actions, width):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 40))
    T = np.array(random_transitions(rng, n, n_actions=n_actions), dtype=np.int64) - 3  # negative ids too
    if width == 4:  # (s, a, r, s')
        T = np.column_stack([T[:, :2], rng.integers(-1, 2, len(T)), T[:, 2]])
    old = ox.PartitionConstraint(old_partition(ox.transition_graph(T), seed, 3))
    for stop in ({"psi": -0.4 if criterion == "ncut" else 1.5}, {"n_clusters": 2}):
        for engine in ("python", "numba"):
            graph = ox.Agglomeration(ox.transition_graph(T), criterion=criterion, weights=scheme,
                                     constraints=old)
            arrays = ox.Agglomeration.from_transitions(T, criterion=criterion, weights=scheme,
                                                       constraints=old)
            graph.run(engine=engine, **stop)
            arrays.run(engine=engine, **stop)
            assert arrays.leaves == graph.leaves
            assert_same(graph, arrays)


@settings(max_examples=60, deadline=None)
@given(seeds, st.sampled_from([1, 10, 10**6, 2**40]))
def test_array_path_with_sparse_and_dense_state_ids(seed, spread):
    # ids spread over a span much larger than their number take np.unique, dense ones a mask
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 30))
    ids = np.sort(rng.choice(n * spread, size=n, replace=False)) - n * spread // 2
    T = np.array(random_transitions(rng, n, n_actions=3), dtype=np.int64)
    T[:, 0], T[:, 2] = ids[T[:, 0]], ids[T[:, 2]]
    graph = ox.Agglomeration(ox.transition_graph(T))
    arrays = ox.Agglomeration.from_transitions(T)
    graph.run(n_clusters=1, engine="python")
    arrays.run(n_clusters=1, engine="python")
    assert arrays.leaves == graph.leaves
    assert_same(graph, arrays)


def test_array_path_errors():
    with pytest.raises(TypeError, match="needs an integer"):
        ox.Agglomeration.from_transitions(np.array([[0.5, 0, 1]]))
    with pytest.raises(ValueError, match=r"shape \(n, 3\) or \(n, 4\)"):
        ox.Agglomeration.from_transitions(np.zeros((3, 2), dtype=int))
    with pytest.raises(ValueError, match="unknown weight scheme"):
        ox.Agglomeration.from_transitions(np.zeros((3, 3), dtype=int), weights="offpolicy")
    assert ox.Agglomeration.from_transitions(np.zeros((0, 3), dtype=int)).run(psi=0) == []


@pytest.mark.parametrize("engine", ["python", "numba"])
def test_empty_and_single_state_graphs(engine):
    import networkx as nx

    assert ox.agglomerative_clustering(nx.DiGraph(), psi=0, engine=engine) == []
    G = ox.transition_graph([(0, 0, 0)])
    agg = ox.Agglomeration(G)
    assert agg.run(n_clusters=1, engine=engine) == [frozenset({0})]
    assert agg.linkage_matrix().shape == (0, 4)


@settings(max_examples=60, deadline=None)
@given(seeds, st.sampled_from(["ncut", "m"]), st.integers(1, 4), st.booleans())
def test_kernel_sums_repeated_edges_as_the_literal_algorithm(seed, criterion, k, by_psi):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 10))
    edges = random_weighted_edges(rng, n)
    stop = {"psi": -0.4 if criterion == "ncut" else 1.0} if by_psi else {"n_clusters": k}
    expected = literal_algorithm_1_on_edges(range(n), edges, criterion=criterion, **stop)
    I, J, W = (np.array(c) for c in zip(*edges))
    for agg in (ox.Agglomeration.from_weighted_edges(range(n), edges, criterion=criterion),
                ox.Agglomeration.from_edge_arrays(list(range(n)), I, J, W, criterion=criterion)):
        assert agg.run(engine="numba", **stop) == expected
        # continued by the Python engine from the kernel's masses (_kernel_bridge)
        list(agg.steps(n_clusters=1))
        assert agg.partition() == literal_algorithm_1_on_edges(
            range(n), edges, criterion=criterion, n_clusters=1)


def test_the_kernel_cache_check_sees_a_cold_and_a_warm_cache(tmp_path):
    # In a fresh process with an empty cache directory nothing is cached; once the kernel
    # ran in this process it is not cold (compiled or loaded here).
    code = ("import sys; from ogahc_nx._engine import kernel_cache_is_cold; "
            "print(kernel_cache_is_cold('cluster'), kernel_cache_is_cold('smooth'))")
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env=env)
    assert out.stdout.split() == ["True", "True"]
    ox.agglomerative_clustering(ox.transition_graph([(0, 0, 1)]), psi=0, engine="numba")
    assert _engine.kernel_cache_is_cold("cluster") is False


def test_the_command_line_says_once_that_the_kernel_compiles(monkeypatch, tmp_path, capsys):
    from cli_helpers import run_cli
    from ogahc_nx.analysis import demo_log_path

    checked = []
    monkeypatch.setattr(_engine, "kernel_cache_is_cold", lambda kernel: checked.append(kernel) or True)
    base = ["analyse", demo_log_path(), "--state", "x", "y", "--next-state", "next_x", "next_y",
            "--no-plot", "--betweenness-k", "0"]
    code, out, err = run_cli(base + ["--engine", "numba", "--out", str(tmp_path / "a")], capsys)
    assert code == 0, err
    assert err.count("compiling the clustering kernel, once, about") == 1
    assert "compiling" not in out and checked == ["cluster"]
    code, _, err = run_cli(base + ["--engine", "python", "--out", str(tmp_path / "b")], capsys)
    assert code == 0 and "compiling" not in err
    # the library itself says nothing
    ox.agglomerative_clustering(ox.transition_graph([(0, 0, 1)]), psi=0, engine="numba")
    assert capsys.readouterr() == ("", "") and checked == ["cluster"]
