import math
import random

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ogahc_nx as ox
from ogahc_nx.linkages import PAPER_PSI, m_linkage_value, ncut_linkage_value, ncut_linkage_values
from reference import random_transitions


@pytest.fixture
def G():
    # 0 <-> 1 (action a), 1 -> 2 (b, 1 of 2 tries; the other stays in 1), 2 -> 2 (a).
    return ox.transition_graph([(0, "a", 1), (1, "a", 0), (1, "b", 2), (1, "b", 1), (2, "a", 2)])


def test_connectivity_mass_by_hand(G):
    assert ox.connectivity_mass(G, {0}, {1}, weights="uniform") == 1
    assert ox.connectivity_mass(G, {1}, {2}, weights="off_policy") == pytest.approx(0.5)
    assert ox.connectivity_mass(G, {1}, {2}, weights="on_policy") == 1
    # c({1}, V) off-policy = N(1,a,0)/N(1,a) + (N(1,b,1) + N(1,b,2))/N(1,b) = 2 tried actions.
    assert ox.connectivity_mass(G, {1}, G, weights="off_policy") == pytest.approx(2.0)
    assert ox.connectivity_mass(G, {2}, {0, 1}, weights="off_policy") == 0


def test_ncut_by_hand(G):
    # A = {0, 1}, B = {2}: c(A,B) = 0.5, c(B,A) = 0, c(A,V) = 1 + 2 = 3, c(B,V) = 1.
    expected = -(0.5 / (3 + 0) + 0.5 / (1 + 0.5))
    assert ox.linkage(G, {0, 1}, {2}) == pytest.approx(expected)
    # On-policy: c(A,B) = 1, c(A,V) = 1 + 3 = 4, c(B,V) = 1.
    assert ox.linkage(G, {0, 1}, {2}, weights="on_policy") == pytest.approx(-(1 / 4 + 1 / 2))


def test_m_by_hand(G):
    # min(2, 1) log(max(2, 1)) / (c(A,B) + c(B,A)) with uniform weights: log 2 / 1.
    assert ox.linkage(G, {0, 1}, {2}, criterion="m") == pytest.approx(math.log(2))
    assert ox.linkage(G, {0}, {1}, criterion="m") == 0.0  # log(1) = 0 for singletons
    assert ox.linkage(G, {0}, {2}, criterion="m") == 0.0  # not connected, numerator 0
    assert ox.linkage(G, {0, 1}, {2}, criterion="m", weights="off_policy") == pytest.approx(math.log(2) / 0.5)


def test_m_unconnected_larger_sets_is_infinite():
    G = ox.transition_graph([(0, "a", 1), (1, "a", 0), (2, "a", 3), (3, "a", 2)])
    assert ox.linkage(G, {0, 1}, {2, 3}, criterion="m") == math.inf
    assert ox.linkage(G, {0, 1}, {2, 3}) == 0.0


def test_on_vs_off_policy_under_biased_sampling():
    # Two deterministic actions from 0: 'stay' (self-loop) and 'go' (to 1). A biased policy
    # tries 'stay' 99 times. On-policy weights see almost no connection to 1; off-policy
    # weights see the environment: 'go' reaches 1 with probability 1.
    biased = ox.transition_graph([(0, "stay", 0)] * 99 + [(0, "go", 1), (1, "back", 0)])
    fair = ox.transition_graph([(0, "stay", 0)] * 5 + [(0, "go", 1)] * 5 + [(1, "back", 0)])
    on_b = ox.linkage(biased, {0}, {1}, weights="on_policy")
    on_f = ox.linkage(fair, {0}, {1}, weights="on_policy")
    assert on_b > on_f + 0.3  # on-policy: the bias looks like a bottleneck
    assert ox.linkage(biased, {0}, {1}) == pytest.approx(ox.linkage(fair, {0}, {1}))


def test_ncut_range():
    G = ox.transition_graph([(0, "a", 1), (1, "a", 0)])
    assert ox.linkage(G, {0}, {1}) == -2.0


@pytest.mark.parametrize(
    "kwargs, exc, match",
    [
        ({"criterion": "mannor"}, ValueError, "unknown criterion 'mannor'"),
        ({"weights": "offpolicy"}, ValueError, "unknown weight scheme"),
    ],
)
def test_bad_arguments(G, kwargs, exc, match):
    with pytest.raises(exc, match=match):
        ox.linkage(G, {0}, {1}, **kwargs)


def test_bad_sets(G):
    with pytest.raises(ValueError, match="disjoint"):
        ox.linkage(G, {0, 1}, {1})
    with pytest.raises(ValueError, match="not in G"):
        ox.linkage(G, {0}, {9})
    with pytest.raises(ValueError, match="non-empty"):
        ox.linkage(G, set(), {1})
    with pytest.raises(TypeError, match="iterable"):
        ox.connectivity_mass(G, 3, {1})


finite = st.floats(0, 50, allow_nan=False, allow_subnormal=False)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(finite, finite, finite, finite), min_size=1, max_size=20))
def test_vectorised_ncut_equals_scalar_bit_for_bit(rows):
    c_ab, c_ba, extra_a, extra_b = (np.array(col) for col in zip(*rows))
    c_av, c_bv = c_ab + extra_a, c_ba + extra_b  # c(A, V) >= c(A, B)
    got = ncut_linkage_values(c_ab, c_ba, c_av, c_bv)
    want = [ncut_linkage_value(*map(float, r)) for r in zip(c_ab, c_ba, c_av, c_bv)]
    assert got.tolist() == want
    assert [math.copysign(1, x) for x in got.tolist()] == [math.copysign(1, x) for x in want]


def test_m_of_two_singletons_is_zero():
    # The clustering's initial heap relies on it instead of calling m_linkage_value.
    assert m_linkage_value(1, 1, 0.3, 0.0) == 0.0 == m_linkage_value(1, 1, 0, 0)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_linkage_does_not_depend_on_insertion_order(seed):
    # Exactly rounded masses: the same bits however the edges were inserted.
    rng = np.random.default_rng(seed)
    T = random_transitions(rng, int(rng.integers(5, 25)))
    shuffled = list(T)
    random.Random(seed).shuffle(shuffled)
    G, H = ox.transition_graph(T), ox.transition_graph(shuffled)
    nodes = sorted(G)
    A, B = set(nodes[: len(nodes) // 2]), set(nodes[len(nodes) // 2:])
    assert ox.linkage(G, A, B) == ox.linkage(H, A, B)
    assert ox.connectivity_mass(G, A, G) == ox.connectivity_mass(H, A, H)


def test_paper_psi():
    assert PAPER_PSI == -0.075 and ox.OGAHC().psi == PAPER_PSI


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from(["ncut", "m"]),
       st.sampled_from([None, "uniform", "on_policy", "off_policy"]))
def test_linkage_reads_only_the_edges_out_of_its_sets_and_equals_the_whole_graph_formula(seed, criterion, weights):
    import math

    from ogahc_nx.linkages import m_linkage_value, ncut_linkage_value
    from reference import random_transitions

    rng = np.random.default_rng(seed)
    n = int(rng.integers(4, 30))
    G = ox.transition_graph(random_transitions(rng, n, n_transitions=int(rng.integers(n, 5 * n))))
    nodes = sorted(G)
    rng.shuffle(nodes)
    k = int(rng.integers(1, len(nodes)))
    A, B = set(nodes[:k]), set(nodes[k:k + int(rng.integers(1, len(nodes) - k + 1))])
    w = ox.edge_weights(G, ("uniform" if criterion == "m" else "off_policy") if weights is None else weights)

    def mass(X, Y):  # over the weights of the whole graph, literally
        terms = [w[u, v] for u, v in G.edges if u in X and v in Y]
        return sum(terms) if all(type(t) is int for t in terms) else math.fsum(terms)

    if criterion == "m":
        want = m_linkage_value(len(A), len(B), mass(A, B), mass(B, A))
    else:
        want = ncut_linkage_value(mass(A, B), mass(B, A), mass(A, set(G)), mass(B, set(G)))
    assert ox.linkage(G, A, B, criterion=criterion, weights=weights) == want
    if weights is not None:
        assert ox.connectivity_mass(G, A, B, weights=weights) == mass(A, B)


def test_a_weight_mapping_needs_values_only_for_the_edges_it_reads():
    G = ox.transition_graph([(0, 0, 1), (1, 0, 0), (1, 0, 2), (2, 0, 3), (3, 0, 2)])
    w = {(0, 1): 1.0, (1, 0): 1.0, (1, 2): 0.5}  # nothing for the edges out of 2 and 3
    assert ox.linkage(G, {0}, {1}, weights=w) == -((2 / 2.5) + (2 / 2))  # c(A, V) = 1, c(B, V) = 1.5
    with pytest.raises(ValueError, match="no value for edge"):
        ox.linkage(G, {2}, {3}, weights=w)
