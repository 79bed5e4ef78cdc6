"""The array path's counting and weights (``_edge_arrays``) against the graph path."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ogahc_nx as ox
from ogahc_nx import _edge_arrays
from ogahc_nx.weights import weighted_edges
from reference import random_transitions

SCHEMES = ["uniform", "on_policy", "off_policy"]


def graph_edges(T, scheme):
    """The graph path's ``(states, I, J, W)``: weighted_edges of transition_graph(T)."""
    G = ox.transition_graph(T)
    states = sorted(G)
    rank = {s: i for i, s in enumerate(states)}
    edges = sorted((rank[u], rank[v], w) for u, v, w in weighted_edges(G, scheme))
    return states, edges


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from(SCHEMES), st.integers(1, 7),
       st.sampled_from([1, 3, 10**12]), st.booleans())
def test_edge_arrays_equal_the_graph_path(seed, scheme, n_actions, action_spread, lexsort):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 40))
    T = np.array(random_transitions(rng, n, n_actions=n_actions,
                                    n_transitions=int(rng.integers(1, 10 * n))), dtype=np.int64)
    T[:, 1] = T[:, 1] * action_spread - 5  # sparse (and negative) action ids take np.unique
    limit = _edge_arrays._KEY_LIMIT
    try:
        if lexsort:  # the path for n**2 * n_actions beyond int64, on small inputs
            _edge_arrays._KEY_LIMIT = 0
        states, I, J, W = _edge_arrays.weighted_edge_arrays(T, scheme)
    finally:
        _edge_arrays._KEY_LIMIT = limit
    want_states, want = graph_edges(T, scheme)
    assert states == want_states
    got = list(zip(I.tolist(), J.tolist(), W.tolist()))
    assert got == sorted(got)  # edges come sorted by (s, s')
    assert [(i, j) for i, j, _ in got] == [(i, j) for i, j, _ in want]
    assert np.array([w for *_, w in got], dtype=np.float64).tobytes() == \
        np.array([w for *_, w in want], dtype=np.float64).tobytes()


def test_edge_arrays_take_unsigned_ids_that_fit_and_refuse_others():
    T = np.array([[0, 0, 1], [1, 0, 0], [1, 1, 1]], dtype=np.uint64)
    states, I, J, W = _edge_arrays.weighted_edge_arrays(T)
    assert states == [0, 1] and I.tolist() == [0, 1, 1] and J.tolist() == [1, 0, 1]
    T[0, 0] = np.uint64(2**63)
    with pytest.raises(TypeError, match="fit in int64"):
        _edge_arrays.weighted_edge_arrays(T)


def test_ranks_by_mask_and_by_unique_agree():
    rng = np.random.default_rng(0)
    for spread in (1, 2, 1000):
        a = rng.integers(0, 50, 100) * spread - 7
        b = rng.integers(0, 50, 80) * spread - 7
        values, ra, rb = _edge_arrays._ranks(a, b)
        want = np.unique(np.concatenate([a, b]))
        assert values.tolist() == want.tolist()
        assert ra.tolist() == np.searchsorted(want, a).tolist()
        assert rb.tolist() == np.searchsorted(want, b).tolist()
