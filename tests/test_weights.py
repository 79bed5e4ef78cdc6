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
