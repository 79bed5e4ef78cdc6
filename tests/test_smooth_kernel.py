"""OGAHC's compiled path (count arrays, SMOOTH's weights in Numba) against the reference, bit for bit."""
import math
import random

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

import ogahc_nx as ox
from ogahc_nx._counts import CountArrays
from ogahc_nx.online import _node_counts
from ogahc_nx.partitions import canonical_order
from ogahc_nx.smoothing import _hops_finder, smoothed_weighted_edges
from ogahc_nx.weights import on_policy_weight
from reference import random_transitions

pytest.importorskip("numba")
from ogahc_nx import _smooth_kernel as K  # noqa: E402
from ogahc_nx._smooth_arrays import smoothed_edge_arrays  # noqa: E402

seeds = st.integers(0, 2**32 - 1)
SCHEMES = ["uniform", "on_policy", "off_policy"]
RHOS = [0, 1, 2, 2.5, 3, 7, 10]


def random_log(seed, n_max=30, grid=False):
    rng = random.Random(seed)
    n, n_act = rng.randint(1, n_max), rng.randint(1, 5)
    if grid:  # tuple states, so that "euclidean" has coordinates
        side = max(2, int(math.isqrt(n)))
        cell = lambda: (rng.randrange(side), rng.randrange(side))  # noqa: E731
        return [(cell(), rng.randrange(n_act), cell()) for _ in range(rng.randint(1, 6 * n))], n_act
    return [(rng.randrange(n), rng.randrange(n_act), rng.randrange(n))
            for _ in range(rng.randint(1, 6 * n))], n_act


def as_triples(leaves, I, J, W):
    return sorted((leaves[i], leaves[j], w.hex()) for i, j, w in zip(I.tolist(), J.tolist(), W.tolist()))


def reference_triples(G, rho, scheme, **kw):
    return sorted((s, t, float(w).hex()) for s, t, w in smoothed_weighted_edges(G, rho, _node_counts(G), scheme, **kw))


# -- fsum ----------------------------------------------------------------------------------
finite = st.floats(allow_nan=False, allow_infinity=False, min_value=-1e300, max_value=1e300)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.one_of(finite, st.floats(0, 1), st.integers(0, 10**6).map(float)), max_size=12))
@example([1.0, 1e100, 1.0, -1e100])
@example([0.1, 0.2, 0.3])
@example([1e16, 1.0, 1e-16])
@example([])
def test_compiled_fsum_is_math_fsum(xs):
    x = np.array(xs, dtype=np.float64)
    got = K.fsum(x, 0, len(x), np.empty(len(x) + 1))
    assert got.hex() == math.fsum(xs).hex()


# -- neighbours and weights -------------------------------------------------------------------
@settings(max_examples=60, deadline=None)
@given(seeds, st.integers(1, 12), st.booleans())
def test_hop_neighbours_equal_the_reference_finder(seed, k, include_self):
    G = ox.transition_graph(random_log(seed)[0])
    C = CountArrays.from_graph(G, 0)
    order = np.argsort(C.s * len(C.states) + C.t, kind="stable")
    rt, s_rows = C.t[order], C.s[order]
    n = len(C.states)
    ptr, in_ptr = np.zeros(n + 1, np.int64), np.zeros(n + 1, np.int64)
    np.cumsum(np.bincount(s_rows, minlength=n), out=ptr[1:])
    np.cumsum(np.bincount(rt, minlength=n), out=in_ptr[1:])
    by_head = np.argsort(rt, kind="stable")
    sources = np.arange(n)
    p, idx = K.hop_neighbors(ptr, rt, in_ptr, s_rows[by_head], C.rank(), sources, k, include_self)
    find = _hops_finder(G, k, include_self)
    for i in range(n):
        assert [C.states[j] for j in idx[p[i]:p[i + 1]]] == find(C.states[i])


@settings(max_examples=120, deadline=None)
@given(seeds, st.sampled_from(RHOS), st.sampled_from(SCHEMES), st.sampled_from(["hops", "euclidean"]),
       st.integers(0, 2), st.booleans())
def test_smoothed_edge_arrays_equal_smoothed_weighted_edges(seed, rho, scheme, neighbors, extra, grid):
    transitions, n_act = random_log(seed, grid=grid)
    actions = None if extra == 0 else list(range(n_act + extra - 1))
    G = ox.transition_graph(transitions)
    leaves, I, J, W = smoothed_edge_arrays(G, CountArrays.from_graph(G, len(transitions)), rho, scheme,
                                           neighbors=neighbors, actions=actions)
    assert leaves == canonical_order(G)
    assert as_triples(leaves, I, J, W) == reference_triples(G, rho, scheme, neighbors=neighbors,
                                                            actions=actions)


def test_callable_neighbours_take_the_reference_finder():
    G = ox.transition_graph([(0, 0, 1), (1, 0, 2), (2, 0, 3), (3, 0, 0)])

    def ring(G, s, k):
        return [(s + 1) % 4, (s + 2) % 4][:k]

    leaves, I, J, W = smoothed_edge_arrays(G, CountArrays.from_graph(G, 4), 3, "off_policy", neighbors=ring)
    assert as_triples(leaves, I, J, W) == reference_triples(G, 3, "off_policy", neighbors=ring)


@settings(max_examples=40, deadline=None)
@given(seeds, st.sampled_from(RHOS), st.sampled_from(["ncut", "m"]), st.sampled_from(SCHEMES))
def test_edge_arrays_give_the_same_hierarchy(seed, rho, criterion, scheme):
    G = ox.transition_graph(random_log(seed)[0])
    leaves, I, J, W = smoothed_edge_arrays(G, CountArrays.from_graph(G, 0), rho, scheme, neighbors="hops")
    edges = smoothed_weighted_edges(G, rho, _node_counts(G), scheme, neighbors="hops")
    a = ox.Agglomeration.from_edge_arrays(leaves, I, J, W, criterion=criterion)
    b = ox.Agglomeration.from_weighted_edges(G, edges, criterion=criterion)
    a.run(n_clusters=1, engine="numba")
    b.run(n_clusters=1, engine="python")
    assert a.linkage_matrix().tobytes() == b.linkage_matrix().tobytes()


def test_from_edge_arrays_errors():
    with pytest.raises(ValueError, match="equal length"):
        ox.Agglomeration.from_edge_arrays([0, 1], [0], [1, 0], [1.0])
    with pytest.raises(ValueError, match="positions in leaves"):
        ox.Agglomeration.from_edge_arrays([0, 1], [0], [2], [1.0])
    with pytest.raises(ValueError, match="finite and non-negative"):
        ox.Agglomeration.from_edge_arrays([0, 1], [0], [1], [-1.0])


@settings(max_examples=100, deadline=None)
@given(st.lists(st.floats(0.01, 100), min_size=3, max_size=6), st.randoms())
def test_on_policy_weight_does_not_depend_on_the_action_order(values, rnd):
    counts = dict(enumerate(values))
    keys = list(counts)
    rnd.shuffle(keys)
    assert on_policy_weight({a: counts[a] for a in keys}, {}) == on_policy_weight(counts, {})


# -- OGAHC ---------------------------------------------------------------------------------
def run_both(batches, **params):
    runs = []
    for engine in ("python", "numba"):
        clusterer = ox.OGAHC(engine=engine, **params)
        runs.append([clusterer.update(b) for b in batches])
    return runs


@settings(max_examples=60, deadline=None)
@given(seeds, st.sampled_from(RHOS), st.sampled_from(["ncut", "m"]), st.sampled_from([None, *SCHEMES]),
       st.sampled_from(["auto", "hops", "euclidean"]), st.booleans())
def test_ogahc_compiled_path_equals_the_reference(seed, rho, criterion, weights, neighbors, grid):
    transitions, n_act = random_log(seed, grid=grid)
    if neighbors == "euclidean" and not grid:
        neighbors = "hops"
    rng = random.Random(seed)
    cuts = sorted(rng.sample(range(len(transitions) + 1), min(3, len(transitions) + 1)))
    batches = [transitions[a:b] for a, b in zip([0] + cuts, cuts + [len(transitions)])]
    psi = rng.choice([-0.075, -0.3, 0.2]) if criterion == "ncut" else rng.choice([1.0, 10.0])
    python, numba = run_both(batches, criterion=criterion, weights=weights, psi=psi, rho=rho,
                             neighbors=neighbors, actions=list(range(n_act + 1)))
    assert python == numba


def test_ogahc_compiled_path_keeps_its_arrays_in_step():
    rng = np.random.default_rng(3)
    transitions = random_transitions(rng, 30, n_transitions=300)
    clusterer = ox.OGAHC(rho=2, engine="numba")
    for part in np.array_split(np.arange(300), 5):
        clusterer.update([transitions[i] for i in part])
        built = CountArrays.from_graph(clusterer.graph, clusterer.n_transitions)
        kept = clusterer._counts
        assert kept.n_transitions == clusterer.n_transitions == int(kept.n.sum())
        rows = lambda C: sorted(zip(map(C.states.__getitem__, C.s), map(C.actions.__getitem__, C.a),  # noqa: E731
                                    map(C.states.__getitem__, C.t), C.n.tolist()))
        assert rows(kept) == rows(built)


def test_failed_update_rebuilds_the_arrays_and_agrees_afterwards():
    calls = {"n": 0}

    def flaky(G, s, k):
        calls["n"] += 1
        if calls["n"] == 40:
            raise RuntimeError("neighbour service down")
        return sorted((t for t in G if t != s), key=lambda t: (abs(t - s), t))[:k]

    rng = np.random.default_rng(5)
    transitions = random_transitions(rng, 25, n_transitions=200)
    batches = [transitions[i:i + 50] for i in range(0, 200, 50)]
    compiled = ox.OGAHC(rho=3, neighbors=flaky, engine="numba")
    reference = ox.OGAHC(rho=3, neighbors=flaky, engine="python")
    failed = 0
    for b in batches:
        for clusterer in (compiled, reference):
            before = clusterer.partition
            try:
                clusterer.update(b)
            except RuntimeError:
                failed += 1
                assert clusterer.partition == before and clusterer._counts is None
                clusterer.update(b)
        assert compiled.partition == reference.partition
    assert failed == 1


def test_many_actions_take_the_graph_path(monkeypatch):
    import ogahc_nx._counts as arrays

    monkeypatch.setattr(arrays, "MAX_TABLE_CELLS", 10)
    transitions = [(s, a, (s + 1) % 6) for s in range(6) for a in range(3)]
    compiled = ox.OGAHC(rho=2, engine="numba")
    assert compiled.update(transitions) == ox.OGAHC(rho=2, engine="python").update(transitions)
    assert compiled._counts is None
