import math

import networkx as nx
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ogahc_nx as ox


def biased_graph():
    # State 0: action "a" (deterministic to 1) is preferred 9:1 over "b" (to 2 or 3).
    return ox.transition_graph([(0, "a", 1)] * 9 + [(0, "b", 2), (0, "b", 3), (0, "b", 2)] + [(0, "a", 1)] * 9)


def test_three_schemes_on_biased_policy():
    G = biased_graph()
    assert ox.edge_weights(G, "uniform") == {(0, 1): 1, (0, 2): 1, (0, 3): 1}
    assert ox.edge_weights(G, "on_policy") == {(0, 1): 18, (0, 2): 2, (0, 3): 1}
    off = ox.edge_weights(G, "off_policy")
    assert off[0, 1] == pytest.approx(1.0)  # P(1 | 0, a) = 18/18
    assert off[0, 2] == pytest.approx(2 / 3)  # P(2 | 0, b)
    assert off[0, 3] == pytest.approx(1 / 3)
    # Off-policy weights sum to the number of tried actions.
    assert sum(off.values()) == pytest.approx(2)


def test_off_policy_independent_of_sampling_frequency():
    G1 = ox.transition_graph([(0, "a", 1), (0, "b", 2)])
    G2 = ox.transition_graph([(0, "a", 1)] * 50 + [(0, "b", 2)])
    assert ox.edge_weights(G1, "off_policy") == ox.edge_weights(G2, "off_policy")
    assert ox.edge_weights(G1, "on_policy") != ox.edge_weights(G2, "on_policy")


def test_mapping_weights_are_checked():
    G = ox.transition_graph([(0, "a", 1)])
    assert ox.edge_weights(G, {(0, 1): 0.5}) == {(0, 1): 0.5}
    with pytest.raises(ValueError, match="no value for edge"):
        ox.edge_weights(G, {})
    with pytest.raises(ValueError, match="not a finite"):
        ox.edge_weights(G, {(0, 1): -1})


def test_unknown_scheme():
    G = ox.transition_graph([(0, "a", 1)])
    with pytest.raises(ValueError, match="unknown weight scheme 'offpolicy'"):
        ox.edge_weights(G, "offpolicy")


@pytest.mark.parametrize("bad", [-1, math.nan, math.inf, "3", None])
def test_bad_edge_counts(bad):
    G = nx.DiGraph()
    G.add_node(0, action_counts={"a": 1})
    G.add_edge(0, 1, action_counts={"a": bad})
    with pytest.raises(ValueError, match=r"edge \(0, 1\)"):
        ox.edge_weights(G, "off_policy")


@pytest.mark.parametrize("bad", [-2, math.nan])
def test_bad_node_counts(bad):
    G = nx.DiGraph()
    G.add_node(0, action_counts={"a": bad})
    G.add_edge(0, 1, action_counts={"a": 1})
    with pytest.raises(ValueError, match="node 0"):
        ox.edge_weights(G, "uniform")


def test_edge_count_without_node_count():
    G = nx.DiGraph()
    G.add_node(0, action_counts={"b": 1})
    G.add_edge(0, 1, action_counts={"a": 1})
    with pytest.raises(ValueError, match="node counts must cover"):
        ox.edge_weights(G, "off_policy")


def test_missing_node_counts_are_derived_from_edges():
    G = nx.DiGraph()
    G.add_edge(0, 1, action_counts={"a": 3})
    G.add_edge(0, 2, action_counts={"a": 1})
    assert ox.edge_weights(G, "off_policy") == {(0, 1): 0.75, (0, 2): 0.25}


@settings(max_examples=80, deadline=None)
@given(st.dictionaries(st.integers(0, 5), st.integers(0, 9), max_size=6), st.randoms())
def test_scheme_functions_are_the_formulas_of_section_3_1(edge, rnd):
    from fractions import Fraction

    from ogahc_nx.weights import SCHEME_WEIGHTS, off_policy_weight, on_policy_weight

    node = {a: n + rnd.randint(0, 3) or 1 for a, n in edge.items()}  # N(s, a) >= N(s, a, s')
    assert SCHEME_WEIGHTS["uniform"](edge, node) == 1
    assert on_policy_weight(edge, node) == sum(edge.values())
    exact = sum((Fraction(n, node[a]) for a, n in edge.items()), Fraction(0))
    assert off_policy_weight(edge, node) == pytest.approx(float(exact), rel=1e-15, abs=0)
    if len(edge) > 2:  # the quotients summed exactly: the order of the actions does not matter
        assert off_policy_weight(edge, node) == math.fsum(n / node[a] for a, n in edge.items())
        items = list(edge.items())
        rnd.shuffle(items)
        assert off_policy_weight(dict(items), node) == off_policy_weight(edge, node)


# -- the bulk read-out against the edge-by-edge reference ------------------------------------
count_values = st.one_of(st.integers(0, 6), st.sampled_from([0.5, 1e-3, 2.25, 0.0, 2**53 + 1, 3]))


@st.composite
def count_graphs(draw):
    """Random sample transition graphs with int and float counts, up to 4 actions per
    edge, zero counts, and (sometimes) node counts above the edges' sums."""
    n = draw(st.integers(1, 7))
    # int actions are their own ids in the bulk read-out; others (and negative ints) are mapped
    alphabet = draw(st.sampled_from(["abcd", [0, 1, 2, 3], [0, 5, -1, 2], [1, 2.0, True, 3]]))
    G = nx.DiGraph()
    G.add_nodes_from(range(n))
    edges = draw(st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)), max_size=20, unique=True))
    for u, v in edges:
        counts = draw(st.dictionaries(st.sampled_from(alphabet), count_values, max_size=4))
        G.add_edge(u, v, action_counts=counts)
    for u in G:
        nc = {}
        for _, _, ec in G.out_edges(u, data="action_counts"):
            for a, c in ec.items():
                nc[a] = nc.get(a, 0) + c
        extra = draw(st.dictionaries(st.sampled_from(list(alphabet) + [7]), st.integers(1, 3), max_size=2))
        for a, c in extra.items():
            nc[a] = nc.get(a, 0) + c
        G.nodes[u]["action_counts"] = nc
    return G


def _reference_edges(G, scheme):
    from ogahc_nx.weights import SCHEME_WEIGHTS, _check_node_counts, _checked_weighted_edges

    return list(_checked_weighted_edges(G, SCHEME_WEIGHTS[scheme], _check_node_counts(G)))


@settings(max_examples=200, deadline=None)
@given(count_graphs(), st.sampled_from(["uniform", "on_policy", "off_policy"]))
def test_bulk_weights_bit_for_bit_equal_the_scheme_functions(G, scheme):
    import numpy as np

    from ogahc_nx.weights import edge_weight_arrays, weighted_edges

    try:
        expected = _reference_edges(G, scheme)
    except ValueError as err:  # zero node count under a positive edge count
        with pytest.raises(ValueError, match=str(err)[:20]):
            list(weighted_edges(G, scheme))
        with pytest.raises(ValueError):
            edge_weight_arrays(G, scheme, {v: i for i, v in enumerate(G)})
        return
    got = list(weighted_edges(G, scheme))
    assert got == expected
    assert [type(w) for *_, w in got] == [type(w) for *_, w in expected]
    index = {v: i for i, v in enumerate(reversed(list(G)))}
    I, J, W = edge_weight_arrays(G, scheme, index)
    assert list(zip(I.tolist(), J.tolist())) == [(index[u], index[v]) for u, v, _ in expected]
    assert W.dtype == np.float64
    assert W.tobytes() == np.array([w for *_, w in expected], dtype=np.float64).tobytes()


def test_bulk_weights_fall_back_to_the_detailed_errors():
    from ogahc_nx.weights import edge_weight_arrays

    G = ox.transition_graph([(0, "a", 1), (1, "b", 0)])
    G.edges[1, 0]["action_counts"]["c"] = 2  # no N(1, c)
    with pytest.raises(ValueError, match=r"edge \(1, 0\).*N\(s, a\) = 0"):
        edge_weight_arrays(G, "off_policy", {0: 0, 1: 1})
    G.edges[1, 0]["action_counts"]["c"] = True
    with pytest.raises(ValueError, match="not a finite non-negative count"):
        edge_weight_arrays(G, "on_policy", {0: 0, 1: 1})


def test_bulk_off_policy_weights_with_many_actions():
    """Many (node, action) pairs: the tail counts are looked up by sorting, not in a table."""
    import numpy as np

    from ogahc_nx.weights import edge_weight_arrays

    rows = [(i, i % 2100, (i * 7 + 1) % 3000) for i in range(3000)]
    rows += [(i, (i + 5) % 2100, (i * 3) % 3000) for i in range(0, 3000, 3)]
    G = ox.transition_graph(rows * 2 + rows[::5])
    expected = _reference_edges(G, "off_policy")
    I, J, W = edge_weight_arrays(G, "off_policy", {v: v for v in G})
    assert (I.tolist(), J.tolist()) == ([u for u, _, _ in expected], [v for _, v, _ in expected])
    assert W.tobytes() == np.array([w for *_, w in expected]).tobytes()
    G.edges[expected[0][0], expected[0][1]]["action_counts"][2099] = 1  # not a count of that tail
    with pytest.raises(ValueError, match="node counts must cover edge counts"):
        edge_weight_arrays(G, "off_policy", {v: v for v in G})


@pytest.mark.parametrize("action", [0, 5, -1, 1.5])
def test_bulk_weights_int_actions_without_a_tail_count(action):
    from ogahc_nx.weights import edge_weight_arrays

    G = ox.transition_graph([(0, 0, 1), (1, 1, 0)])
    G.edges[1, 0]["action_counts"][action] = 2  # node 1 has no N(1, action)
    with pytest.raises(ValueError, match="node counts must cover edge counts"):
        edge_weight_arrays(G, "off_policy", {0: 0, 1: 1})


def test_edge_weights_takes_weights_and_the_deprecated_scheme():
    G = ox.transition_graph([(0, "a", 1)] * 9 + [(0, "b", 2)])
    assert ox.edge_weights(G, weights="on_policy") == {(0, 1): 9, (0, 2): 1}
    with pytest.warns(DeprecationWarning, match="use weights=") as record:
        assert ox.edge_weights(G, scheme="on_policy") == {(0, 1): 9, (0, 2): 1}
    assert record[0].filename == __file__  # the warning points at the caller
    with pytest.raises(TypeError, match="not both"):
        ox.edge_weights(G, weights="uniform", scheme="on_policy")


def test_weighted_edges_takes_weights_like_edge_weights_and_the_deprecated_scheme():
    from ogahc_nx.weights import weighted_edges

    G = ox.transition_graph([(0, "a", 1)] * 9 + [(0, "b", 2)])
    assert list(weighted_edges(G, weights="on_policy")) == [(0, 1, 9), (0, 2, 1)]
    with pytest.warns(DeprecationWarning, match=r"weighted_edges\(G, scheme=...\) is deprecated") as record:
        assert list(weighted_edges(G, scheme="on_policy")) == [(0, 1, 9), (0, 2, 1)]
    assert record[0].filename == __file__
    with pytest.raises(TypeError, match="not both"):
        weighted_edges(G, weights="uniform", scheme="on_policy")
