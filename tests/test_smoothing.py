import math

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ogahc_nx as ox
from ogahc_nx.smoothing import nearest_neighbors
from reference import literal_smooth, random_transitions


def line_graph():
    # States 0..6 on a line; in state 3 only action "r" was tried (once); in the others
    # both actions twice. Neighbours by hops.
    T = []
    for s in range(7):
        for a, d in (("l", -1), ("r", 1)):
            if s == 3 and a == "l":
                continue
            t = min(max(s + d, 0), 6)
            T += [(s, a, t)] * (1 if s == 3 else 2)
    return ox.transition_graph(T)


def test_smooth_by_hand():
    G = line_graph()
    H = ox.smooth(G, 2, neighbors="hops")
    # k = max(5, 2) = 5 hop-nearest neighbours of 3, ties by canonical order: 2, 4, 1, 5, 0
    assert nearest_neighbors(G, 3, 5, neighbors="hops") == [2, 4, 1, 5, 0]
    assert H.nodes[3]["action_counts"] == {"r": 2, "l": 2}
    assert H.nodes[3]["pseudo_counts"] == {"r": 1, "l": 2}
    for t in (2, 1, 5, 0):
        assert H.edges[3, t]["action_counts"]["l"] == pytest.approx(2 / 5)
        assert H.edges[3, t]["action_counts"]["r"] == pytest.approx(1 / 5)
    # real count 1 + pseudo 1/5 on the edge that was observed
    assert H.edges[3, 4]["action_counts"] == pytest.approx({"r": 1.2, "l": 0.4})
    assert H.edges[3, 4]["pseudo_counts"] == pytest.approx({"r": 0.2, "l": 0.4})
    # fully explored states are untouched, and G is not changed
    assert H.nodes[0]["action_counts"] == {"l": 2, "r": 2} and "pseudo_counts" not in H.nodes[0]
    assert G.nodes[3]["action_counts"] == {"r": 1} and not G.has_edge(3, 0)
    assert H.graph["rho"] == 2


def test_pseudo_counts_are_consistent():
    G = line_graph()
    H = ox.smooth(G, 7, neighbors="hops")  # k = 7 > 6 other states: all of them share
    for s in H:
        for a in ("l", "r"):
            out = sum(d["action_counts"].get(a, 0) for _, _, d in H.out_edges(s, data=True))
            assert out == pytest.approx(H.nodes[s]["action_counts"][a]) == pytest.approx(7)
        real = {(u, v): d for u, v, d in G.edges(data="action_counts")}
        for t, d in H.succ[s].items():
            pseudo = d.get("pseudo_counts", {})
            for a, n in d["action_counts"].items():
                assert n - pseudo.get(a, 0) == pytest.approx(real.get((s, t), {}).get(a, 0))


def test_rho_zero_is_identity():
    G = line_graph()
    H = ox.smooth(G, 0)
    assert dict(H.nodes(data="action_counts")) == dict(G.nodes(data="action_counts"))
    assert {(u, v): d for u, v, d in H.edges(data="action_counts")} == \
        {(u, v): d for u, v, d in G.edges(data="action_counts")}


def test_euclidean_neighbors_for_coordinates_and_ties():
    T = [((x, y), 0, (x, y)) for x in range(5) for y in range(5)]
    G = ox.transition_graph(T)
    # 4 states at distance 1, then 4 at sqrt(2): ties broken by sorted order
    assert nearest_neighbors(G, (2, 2), 5) == [(1, 2), (2, 1), (2, 3), (3, 2), (1, 1)]
    assert nearest_neighbors(G, (2, 2), 2, include_self=True) == [(2, 2), (1, 2)]
    # integer states are indices: "auto" uses hops for them
    G2 = ox.transition_graph([(0, 0, 5), (5, 0, 9), (9, 0, 1)])
    assert nearest_neighbors(G2, 0, 2) == [5, 9]
    assert nearest_neighbors(G2, 0, 2, neighbors="euclidean") == [1, 5]


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(0, 5), st.floats(0, 5))
def test_larger_rho_never_decreases_connectivity(seed, r1, r2):
    rho_small, rho_large = sorted((r1, r2))
    rng = np.random.default_rng(seed)
    G = ox.transition_graph(random_transitions(rng, int(rng.integers(5, 25)), n_transitions=30))
    nodes = sorted(G)
    labels = rng.integers(0, 3, len(nodes))
    parts = [{v for v, l in zip(nodes, labels) if l == k} for k in range(3)]
    parts = [p for p in parts if p]
    small = ox.smooth(G, rho_small, neighbors="hops")
    large = ox.smooth(G, rho_large, neighbors="hops")
    for A in parts:
        # Counts only grow: on-policy and uniform connectivity of every cluster pair.
        for B in parts:
            for scheme in ("on_policy", "uniform"):
                assert ox.connectivity_mass(large, A, B, weights=scheme) >= \
                    ox.connectivity_mass(small, A, B, weights=scheme) - 1e-9
        # Off-policy: the total connectivity c(A, V) (tried actions) never drops.
        assert ox.connectivity_mass(large, A, large, weights="off_policy") >= \
            ox.connectivity_mass(small, A, small, weights="off_policy") - 1e-9


def test_untried_actions_get_pseudo_counts():
    G = ox.transition_graph([(0, "a", 1), (1, "a", 2), (2, "a", 0)], actions=["a", "b"])
    H = ox.smooth(G, 1, neighbors="hops")
    assert H.nodes[0]["action_counts"] == {"a": 1, "b": 1}
    H2 = ox.smooth(G, 1, neighbors="hops", actions=["a"])
    assert "pseudo_counts" not in H2.nodes[0]


@pytest.mark.parametrize(
    "rho, kwargs, exc, match",
    [
        (-1, {}, ValueError, "rho must be a finite number >= 0"),
        (math.nan, {}, ValueError, "rho must be"),
        ("2", {}, TypeError, "rho must be a finite number >= 0, got .2."),
        (1, {"neighbors": "manhattan"}, ValueError, "neighbors must be one of"),
        (1, {"neighbors": lambda G, s, k: ["nowhere"]}, ValueError, "not in G"),
        (1, {"neighbors": lambda G, s, k: [1, 1]}, ValueError, "duplicate"),
        (1, {"neighbors": "euclidean"}, ValueError, "numeric states"),
    ],
)
def test_bad_input(rho, kwargs, exc, match):
    G = ox.transition_graph([("a", 0, "b"), ("b", 0, "c")], actions=[0, 1]) if "neighbors" in kwargs and kwargs["neighbors"] == "euclidean" \
        else ox.transition_graph([(0, 0, 1), (1, 0, 2)], actions=[0, 1])
    with pytest.raises(exc, match=match):
        ox.smooth(G, rho, **kwargs)


def test_bad_graph():
    with pytest.raises(nx.NetworkXNotImplemented, match="undirected"):
        ox.smooth(nx.Graph(), 1)
    with pytest.raises(nx.NetworkXNotImplemented, match="multigraph"):
        ox.smooth(nx.MultiDiGraph([(0, 1)]), 1)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from([0, 0.5, 1, 2, 3, 7]), st.sampled_from(["hops", "euclidean"]))
def test_smooth_equals_the_literal_smooth(seed, rho, metric):
    rng = np.random.default_rng(seed)
    moves = [(1, 0), (-1, 0), (0, 1), (0, -1)]
    T = []
    for _ in range(int(rng.integers(1, 60))):
        s = (int(rng.integers(5)), int(rng.integers(5)))
        a = moves[rng.integers(4)]
        T.append((s, a, (s[0] + a[0], s[1] + a[1]) if rng.random() < 0.8 else s))
    G = ox.transition_graph(T, actions=moves)
    H, L = ox.smooth(G, rho, neighbors=metric), literal_smooth(G, rho, metric=metric)
    assert set(H.edges) == set(L.edges)
    for s in G:  # exact equality: the same additions in the same order
        assert H.nodes[s]["action_counts"] == L.nodes[s]["action_counts"]
    for u, v in L.edges:
        assert H.edges[u, v]["action_counts"] == L.edges[u, v]["action_counts"]


def test_metric_is_a_deprecated_alias_of_neighbors():
    G = ox.transition_graph([(i, 0, i + 1) for i in range(6)])
    with pytest.warns(DeprecationWarning, match="use neighbors="):
        old = nearest_neighbors(G, 3, 2, metric="hops")
    assert old == nearest_neighbors(G, 3, 2, neighbors="hops") == [2, 4]


def test_bad_neighbors_are_refused_even_without_smoothing():
    G = ox.transition_graph([(0, 0, 1)])
    with pytest.raises(ValueError, match="neighbors must be one of"):
        ox.smooth(G, 0, neighbors="manhattan")


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from([0.5, 2, 6]))
def test_pseudo_counts_are_what_smooth_adds(seed, rho):
    from ogahc_nx.smoothing import pseudo_counts
    from ogahc_nx.weights import check_counts

    rng = np.random.default_rng(seed)
    G = ox.transition_graph(random_transitions(rng, int(rng.integers(3, 15)), n_transitions=20))
    H = ox.smooth(G, rho, neighbors="hops")
    pseudo = pseudo_counts(G, rho, check_counts(G), neighbors="hops")
    assert {s for s in H if "pseudo_counts" in H.nodes[s]} == set(pseudo)
    for s, p in pseudo.items():
        assert H.nodes[s]["pseudo_counts"] == p.node
        for t in p.near:
            assert H.edges[s, t]["pseudo_counts"] == p.edge
