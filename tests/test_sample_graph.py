import math

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ogahc_nx as ox


def test_counts_on_nodes_and_edges():
    G = ox.transition_graph([(0, "a", 1), (0, "a", 1), (0, "b", 2), (1, "a", 0, )], actions=["a", "b", "c"])
    assert G.nodes[0]["action_counts"] == {"a": 2, "b": 1}
    assert G.edges[0, 1]["action_counts"] == {"a": 2}
    assert G.edges[0, 2]["action_counts"] == {"b": 1}
    assert G.nodes[2]["action_counts"] == {}  # only a successor
    assert G.graph["actions"] == {"a", "b", "c"}


def test_reward_column_is_ignored():
    G = ox.transition_graph([((0, 0), "up", -1.0, (0, 1))])
    assert list(G.edges) == [((0, 0), (0, 1))]


def test_add_transitions_in_place_and_returns_count():
    G = ox.transition_graph([(0, 0, 1)])
    assert ox.add_transitions(G, [(0, 0, 1), (1, 1, 2)]) == 2
    assert G.edges[0, 1]["action_counts"] == {0: 2}
    assert G.nodes[1]["action_counts"] == {1: 1}


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.integers(-3, 30), st.integers(0, 4), st.integers(-3, 30)), min_size=1, max_size=80),
       st.booleans())
def test_numpy_path_equals_tuple_path(rows, four_columns):
    arr = np.array(rows, dtype=np.int64)
    if four_columns:
        arr = np.column_stack([arr[:, 0], arr[:, 1], np.zeros(len(arr), dtype=np.int64), arr[:, 2]])
    G1 = ox.transition_graph(arr)
    G2 = ox.transition_graph(rows)
    assert dict(G1.nodes(data="action_counts")) == dict(G2.nodes(data="action_counts"))
    assert set(G1.edges) == set(G2.edges)
    for u, v, d in G2.edges(data="action_counts"):
        assert G1.edges[u, v]["action_counts"] == d
    assert all(type(s) is int for s in G1)


def test_numpy_path_wide_ids_uses_sorting():
    arr = np.array([[0, 0, 10**12], [10**12, 1, 0], [0, 0, 10**12]])
    G = ox.transition_graph(arr)
    assert G.edges[0, 10**12]["action_counts"] == {0: 2}


@pytest.mark.parametrize(
    "transitions, exc, match",
    [
        ([], ValueError, "empty"),
        ([(0, 1)], ValueError, "length 2"),
        ([(0, 1, 2, 3, 4)], ValueError, "length 5"),
        ([([0], 1, 2)], TypeError, "hashable"),
        ([5], TypeError, "not a"),
        (np.zeros((3, 2), dtype=int), ValueError, "shape"),
        (np.zeros((3, 3)), TypeError, "dtype"),
        (7, TypeError, "iterable"),
    ],
)
def test_bad_transitions(transitions, exc, match):
    with pytest.raises(exc, match=match):
        ox.transition_graph(transitions)


def test_add_transitions_needs_digraph():
    with pytest.raises(TypeError, match="DiGraph"):
        ox.add_transitions(nx.Graph(), [(0, 0, 1)])


def test_is_count():
    from ogahc_nx.sample_graph import is_count

    assert is_count(0) and is_count(2.5) and is_count(np.int64(3))
    assert not is_count(-1) and not is_count(math.nan) and not is_count(True) and not is_count("1")


def test_views_and_networkx_cache_are_fresh_after_add_transitions():
    # add_transitions on an empty graph fills the storage dicts directly; a graph that
    # was used before (views taken, NetworkX's cache filled) must not go stale.
    G = nx.DiGraph()
    G.graph["actions"] = set()
    nodes, edges = G.nodes, G.edges  # cached views
    assert len(nodes) == 0 and len(edges) == 0
    G.__networkx_cache__["stale"] = "a conversion of the empty graph"
    ox.add_transitions(G, [(0, "a", 1), (1, "a", 2)])
    assert "stale" not in G.__networkx_cache__
    assert list(nodes) == [0, 1, 2] and sorted(edges) == [(0, 1), (1, 2)]
    A = nx.to_scipy_sparse_array(G, nodelist=[0, 1, 2], weight=None)
    assert A.toarray().tolist() == [[0, 1, 0], [0, 0, 1], [0, 0, 0]]
    ox.add_transitions(G, [(2, "a", 0)])  # the incremental path
    assert sorted(edges) == [(0, 1), (1, 2), (2, 0)]
    assert nx.to_scipy_sparse_array(G, nodelist=[0, 1, 2], weight=None).toarray()[2, 0] == 1


def test_smooth_returns_a_graph_with_fresh_views():
    G = ox.transition_graph([(0, "a", 1), (1, "a", 2)], actions=["a", "b"])
    H = ox.smooth(G, 2, neighbors="hops")
    assert H.__networkx_cache__ == {}
    assert set(H.edges) >= set(G.edges) and len(H.pred[0]) == len(list(H.predecessors(0)))
