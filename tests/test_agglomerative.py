import math
import random

import networkx as nx
import numpy as np
import pytest
import scipy.cluster.hierarchy as sch
from hypothesis import example, given, settings
from hypothesis import strategies as st

import ogahc_nx as ox
from reference import (grid_rooms, literal_algorithm_1, literal_algorithm_1_on_edges,
                       random_transitions, random_weighted_edges)

seeds = st.integers(0, 2**32 - 1)


def random_graph(seed, n_min=4, n_max=18):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(n_min, n_max + 1))
    return ox.transition_graph(random_transitions(rng, n))


@settings(max_examples=60, deadline=None)
@given(seeds, st.sampled_from([("ncut", None), ("ncut", "on_policy"), ("m", None), ("m", "off_policy")]),
       st.floats(-1.5, 0.0))
def test_fast_equals_literal_psi(seed, crit, psi):
    criterion, weights = crit
    G = random_graph(seed)
    if criterion == "m":
        psi = -psi * 3  # M is non-negative; spread psi over a useful range
    fast = ox.agglomerative_clustering(G, criterion=criterion, weights=weights, psi=psi)
    assert fast == literal_algorithm_1(G, criterion=criterion, weights=weights, psi=psi)


@settings(max_examples=60, deadline=None)
@given(seeds, st.integers(1, 6), st.sampled_from(["ncut", "m"]))
def test_fast_equals_literal_k(seed, k, criterion):
    G = random_graph(seed)
    fast = ox.agglomerative_clustering(G, criterion=criterion, n_clusters=k)
    assert fast == literal_algorithm_1(G, criterion=criterion, n_clusters=k)


@settings(max_examples=40, deadline=None)
@given(seeds, st.integers(2, 4))
@example(seed=80, n_old=2)  # an exact tie (-38/45 both) that an order-dependent sum broke
@example(seed=321, n_old=2)  # an exact tie (-5/6 both) broken by a rounded c(A, V)
def test_fast_equals_literal_with_constraints(seed, n_old):
    G = random_graph(seed)
    rng = random.Random(seed)
    nodes = sorted(G)
    old = [set() for _ in range(n_old)]
    for v in nodes:
        if rng.random() < 0.7:  # some nodes unconstrained (first visited since)
            old[rng.randrange(n_old)].add(v)
    old = [c for c in old if c]
    structured = ox.PartitionConstraint(old)
    fast = ox.agglomerative_clustering(G, n_clusters=1, constraints=structured)
    # The paper's form: one predicate per pair of earlier clusters.
    predicates = [
        (lambda p1, p2, A=A, B=B: not ((p1 | p2) & A) or not ((p1 | p2) & B))
        for i, A in enumerate(old) for B in old[i + 1:]
    ]
    assert fast == literal_algorithm_1(G, predicates, n_clusters=1)
    assert ox.agglomerative_clustering(G, n_clusters=1, constraints=predicates) == fast
    for cluster in fast:
        assert sum(bool(cluster & c) for c in old) <= 1


@settings(max_examples=50, deadline=None)
@given(seeds, st.floats(-1.2, -0.01))
def test_properties(seed, psi):
    G = random_graph(seed, n_max=40)
    P = ox.agglomerative_clustering(G, psi=psi)
    assert sorted(v for c in P for v in c) == sorted(G)
    for c in P:
        assert nx.is_weakly_connected(G.subgraph(c))
    U = G.to_undirected(as_view=True)
    for i, A in enumerate(P):
        for B in P[i + 1:]:
            if any(True for _ in nx.edge_boundary(U, A, B)):
                assert ox.linkage(G, A, B) > psi


@settings(max_examples=30, deadline=None)
@given(seeds, st.sampled_from(["ncut", "m"]))
def test_insertion_order_does_not_matter(seed, criterion):
    rng = np.random.default_rng(seed)
    transitions = random_transitions(rng, int(rng.integers(5, 30)))
    shuffled = list(transitions)
    random.Random(seed).shuffle(shuffled)
    G1, G2 = ox.transition_graph(transitions), ox.transition_graph(shuffled)
    for kw in ({"n_clusters": 3}, {"psi": -0.3 if criterion == "ncut" else 1.0}):
        assert ox.agglomerative_clustering(G1, criterion=criterion, **kw) == \
            ox.agglomerative_clustering(G2, criterion=criterion, **kw)


@settings(max_examples=30, deadline=None)
@given(seeds)
def test_relabelling_does_not_matter(seed):
    # Relabelling changes only the tie-breaking order, so the counts are perturbed by
    # continuous random factors (fractional counts are allowed): no exact ties remain.
    rng = np.random.default_rng(seed)
    transitions = random_transitions(rng, int(rng.integers(5, 30)))
    names = [f"s{i}" for i in rng.permutation(40)]
    G = ox.transition_graph(transitions)
    for _, _, counts in G.edges(data="action_counts"):
        for a in counts:
            counts[a] *= float(rng.uniform(0.5, 1.0))
    H = nx.relabel_nodes(G, {v: names[v] for v in G})
    P = ox.agglomerative_clustering(G, psi=-0.4)
    Q = ox.agglomerative_clustering(H, psi=-0.4)
    assert {frozenset(names[v] for v in c) for c in P} == set(Q)


def test_two_rooms_door_is_the_boundary():
    transitions, rooms, doors = grid_rooms(5, 5, n_rooms=2)
    G = ox.transition_graph(transitions)
    P = ox.agglomerative_clustering(G, n_clusters=2)
    assert len(P) == 2
    (door,) = doors
    # Each room lies within one cluster; the door joins one of them.
    for room in rooms:
        assert any(room <= c for c in P)
    [(pair, boundary)] = ox.bottlenecks(G, P).items()
    assert door in boundary and len(boundary) == 2  # the door and its neighbour
    # With psi = -0.075 (the paper's value) the rooms are found as well.
    assert len(ox.agglomerative_clustering(G, psi=-0.075)) == 2


def test_disconnected_components_never_merge():
    G = ox.transition_graph([(0, 0, 1), (1, 0, 0), (2, 0, 3), (3, 0, 2)])
    assert ox.agglomerative_clustering(G, n_clusters=1) == [frozenset({0, 1}), frozenset({2, 3})]


def test_predicate_constraint():
    G = ox.transition_graph([(i, 0, i + 1) for i in range(5)])
    small = lambda p1, p2: len(p1) + len(p2) <= 2  # noqa: E731
    P = ox.agglomerative_clustering(G, n_clusters=1, constraints=small)
    assert all(len(c) <= 2 for c in P)


def test_linkage_matrix_draws_and_matches_merges():
    transitions, rooms, _ = grid_rooms(4, 4, n_rooms=3)
    G = ox.transition_graph(transitions)
    agg = ox.Agglomeration(G)
    P = agg.run(psi=-0.075)
    Z = agg.linkage_matrix()
    assert Z.dtype == np.float64 and Z.shape == (G.number_of_nodes() - 1, 4)
    assert np.isinf(Z[:, 2]).sum() == len(P) - 1
    finite = Z[np.isfinite(Z[:, 2])]
    assert (finite[:, 2] >= 0).all()
    np.testing.assert_allclose(finite[:, 2], [m.linkage + 2 for m in agg.merges])
    # Row k creates cluster n + k: its size is the sum of its children's sizes.
    n = G.number_of_nodes()
    sizes = [1] * n + list(Z[:, 3])
    for i, j, _, size in Z:
        assert sizes[int(i)] + sizes[int(j)] == size
    Zd = Z.copy()
    Zd[np.isinf(Zd[:, 2]), 2] = finite[:, 2].max() + 1
    sch.is_valid_linkage(Zd, throw=True)
    d = sch.dendrogram(Zd, no_plot=True)
    assert len(d["leaves"]) == n
    # Cutting the tree below the inf rows (SciPy's fcluster, top-down) gives the partition.
    labels = sch.fcluster(Zd, t=finite[:, 2].max(), criterion="distance")
    leaves = agg.leaves
    cut = {frozenset(leaves[i] for i in np.flatnonzero(labels == k)) for k in set(labels)}
    assert cut == set(P) and len(P) == 3


def test_steps_can_be_followed_and_resumed():
    transitions, _, _ = grid_rooms(4, 4, n_rooms=2)
    G = ox.transition_graph(transitions)
    agg = ox.Agglomeration(G)
    first = list(agg.steps(n_clusters=10))
    assert len(agg.clusters()) == 10 and len(first) == G.number_of_nodes() - 10
    assert all(isinstance(m, ox.Merge) for m in first)
    rest = agg.run(n_clusters=2)
    assert rest == ox.agglomerative_clustering(G, n_clusters=2)
    assert agg.members(first[0].new) == {agg.leaves[first[0].first], agg.leaves[first[0].second]}
    H = agg.cluster_graph
    assert H.number_of_nodes() == 2
    assert sum(d["size"] for _, d in H.nodes(data=True)) == G.number_of_nodes()
    # The mass between the two clusters equals the direct connectivity mass.
    a, b = agg.clusters()
    assert H.edges[a, b]["mass"] == pytest.approx(
        ox.connectivity_mass(G, agg.members(a), agg.members(b)))


@pytest.mark.parametrize(
    "kwargs, exc, match",
    [
        ({"psi": -0.1, "n_clusters": 2}, ValueError, "exactly one of psi"),
        ({"psi": math.nan}, ValueError, "psi must not be NaN"),
        ({"psi": "low"}, TypeError, "psi must be a real number"),
        ({"n_clusters": 0}, ValueError, "n_clusters must be >= 1"),
        ({"n_clusters": 2.5}, TypeError, "n_clusters must be an int"),
        ({"psi": 0, "criterion": "single"}, ValueError, "unknown criterion 'single'"),
        ({"psi": 0, "weights": "offpolicy"}, ValueError, "unknown weight scheme"),
        ({"psi": 0, "constraints": 3}, TypeError, "constraints must be"),
        ({"psi": 0, "constraints": [3]}, TypeError, "neither callable"),
    ],
)
def test_bad_arguments(kwargs, exc, match):
    G = ox.transition_graph([(0, 0, 1), (1, 0, 0)])
    with pytest.raises(exc, match=match):
        ox.agglomerative_clustering(G, **kwargs)


def test_bad_counts_in_supplied_graph():
    G = nx.DiGraph()
    G.add_node(0, action_counts={0: 1})
    G.add_edge(0, 1, action_counts={0: -1})
    with pytest.raises(ValueError, match="not a finite non-negative count"):
        ox.agglomerative_clustering(G, psi=0)
    with pytest.raises(nx.NetworkXNotImplemented, match="undirected"):
        ox.agglomerative_clustering(nx.Graph([(0, 1)]), psi=0)
    with pytest.raises(TypeError, match="DiGraph"):
        ox.Agglomeration([(0, 1)])


@pytest.mark.parametrize("make", [
    lambda G: ox.agglomerative_clustering(G, psi=0),
    lambda G: ox.Agglomeration(G),
    lambda G: ox.edge_weights(G),
    lambda G: ox.smooth(G, 1),
    lambda G: ox.linkage(G, {0}, {1}),
    lambda G: ox.connectivity_mass(G, {0}, {1}),
])
def test_multigraphs_are_refused(make):
    # A MultiDiGraph is a DiGraph: without the guard it was clustered into singletons.
    G = nx.MultiDiGraph()
    G.add_edge(0, 1, action_counts={0: 1})
    G.add_edge(1, 0, action_counts={0: 1})
    with pytest.raises(nx.NetworkXNotImplemented, match="multigraph"):
        make(G)


@settings(max_examples=30, deadline=None)
@given(seeds, st.floats(-1.5, -0.05), st.floats(-1.5, -0.05))
def test_resuming_with_a_larger_psi_equals_one_run(seed, psi1, psi2):
    low, high = sorted((psi1, psi2))
    G = random_graph(seed, n_max=30)
    agg = ox.Agglomeration(G)
    agg.run(psi=low)
    assert agg.run(psi=high) == ox.agglomerative_clustering(G, psi=high)
    assert agg.run(n_clusters=1) == ox.agglomerative_clustering(G, n_clusters=1)


def test_n_clusters_is_a_deprecated_alias_of_n_clusters_():
    transitions, _, _ = grid_rooms(3, 3, n_rooms=2)
    agg = ox.Agglomeration(ox.transition_graph(transitions))
    assert agg.n_clusters_ == len(agg.leaves)
    agg.run(n_clusters=2)
    assert agg.n_clusters_ == 2 == len(agg.partition())
    with pytest.warns(DeprecationWarning, match="use Agglomeration.n_clusters_"):
        assert agg.n_clusters == 2


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 6),
                          st.one_of(st.sampled_from([0.0, 1.0, 0.5, 0.1, 1e16, 3.0, 1 / 3]),
                                    st.floats(0, 1e6, allow_nan=False))),
                max_size=60))
def test_exact_row_sums_are_fsum(rows):
    import numpy as np

    from ogahc_nx._exact_sums import exact_row_sums

    I = np.array([i for i, _ in rows], dtype=np.int64)
    W = np.array([w for _, w in rows], dtype=np.float64)
    expected = [math.fsum(w for i, w in rows if i == r) for r in range(8)]
    assert exact_row_sums(I, W, 8).tolist() == expected


def summed(edges):
    """The edge list with each (u, v)'s weights summed (math.fsum), in first-seen order."""
    groups = {}
    for u, v, w in edges:
        groups.setdefault((u, v), []).append(w)
    return [(u, v, math.fsum(ws)) for (u, v), ws in groups.items()]


@settings(max_examples=80, deadline=None)
@given(seeds, st.sampled_from(["ncut", "m"]), st.integers(1, 4), st.booleans())
def test_repeated_weighted_edges_are_summed_as_the_literal_algorithm_sums_them(
        seed, criterion, k, by_psi):
    # Before: the first linkages summed a repeated (u, v), the cluster graph kept its
    # last weight; the merges then differed from the literal algorithm's.
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 10))
    edges = random_weighted_edges(rng, n)
    stop = {"psi": -0.4 if criterion == "ncut" else 1.0} if by_psi else {"n_clusters": k}
    expected = literal_algorithm_1_on_edges(range(n), edges, criterion=criterion, **stop)
    agg = ox.Agglomeration.from_weighted_edges(range(n), edges, criterion=criterion)
    assert agg.run(engine="python", **stop) == expected
    I, J, W = (np.array(c) for c in zip(*edges))
    arrays = ox.Agglomeration.from_edge_arrays(list(range(n)), I, J, W, criterion=criterion)
    assert arrays.run(engine="python", **stop) == expected
    assert arrays.merges == agg.merges


@settings(max_examples=60, deadline=None)
@given(seeds, st.sampled_from(["ncut", "m"]))
def test_repeated_edges_cluster_as_their_sums_bit_for_bit(seed, criterion):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 30))
    edges = random_weighted_edges(rng, n, dyadic=False)
    shuffled = list(edges)
    random.Random(seed).shuffle(shuffled)
    runs = []
    for edge_list in (edges, summed(edges), shuffled):
        agg = ox.Agglomeration.from_weighted_edges(range(n), edge_list, criterion=criterion)
        agg.run(engine="python")
        runs.append(agg)
    for agg in runs[1:]:
        assert agg.merges == runs[0].merges
        assert agg.linkage_matrix().tobytes() == runs[0].linkage_matrix().tobytes()
        assert sorted(agg.cluster_graph.edges(data="mass")) == \
            sorted(runs[0].cluster_graph.edges(data="mass"))


def test_repeated_edges_are_summed_in_the_cluster_graph():
    agg = ox.Agglomeration.from_weighted_edges("ab", [("a", "b", 1.0), ("a", "b", 2.0)])
    assert agg.cluster_graph.edges[0, 1]["mass"] == 3.0
    assert agg.cluster_graph.nodes[0]["volume"] == 3.0
