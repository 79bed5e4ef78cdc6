import itertools

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from networkx.utils import create_random_state

import ogahc_nx as ox
from ogahc_nx.envs.generators import (
    GRID_ACTIONS,
    _voronoi_labels,
    cluster_grid,
    cluster_grid_transitions,
    decode_grid_state,
    encode_grid_state,
)

grids = st.tuples(st.integers(2, 12), st.integers(1, 9), st.integers(0, 2**32 - 1)).filter(
    lambda t: t[1] <= t[0] ** 2
)


def _neighbour_pairs(size):
    for x, y in itertools.product(range(size), repeat=2):
        if x + 1 < size:
            yield (x, y), (x + 1, y)
        if y + 1 < size:
            yield (x, y), (x, y + 1)


def _label_of(ground_truth):
    return {s: i for i, c in enumerate(ground_truth) for s in c}


@settings(max_examples=40, deadline=None)
@given(grids)
def test_partition_covers_grid_in_centre_order(args):
    size, k, seed = args
    Gc, gt = cluster_grid(size, k, seed=seed)
    cells = set(itertools.product(range(size), repeat=2))
    assert len(gt) == k
    assert all(isinstance(c, frozenset) and c for c in gt)
    assert sum(map(len, gt)) == size * size
    assert set().union(*gt) == cells == set(Gc)
    centres = Gc.graph["centers"]
    assert centres == sorted(set(centres)) and len(centres) == k
    assert all(centres[i] in gt[i] for i in range(k))
    label = _label_of(gt)
    assert all(Gc.nodes[s]["cluster"] == label[s] for s in Gc)


@settings(max_examples=40, deadline=None)
@given(grids)
def test_clusters_connected_and_one_door_per_adjacent_pair(args):
    size, k, seed = args
    Gc, gt = cluster_grid(size, k, seed=seed)
    label = _label_of(gt)
    for c in gt:
        assert nx.is_connected(Gc.subgraph(c))
    adjacent = set()
    for u, v in _neighbour_pairs(size):
        if label[u] == label[v]:
            assert Gc.has_edge(u, v) and not Gc.edges[u, v]["door"]
        else:
            adjacent.add((min(label[u], label[v]), max(label[u], label[v])))
    crossing = {}
    for u, v, door in Gc.edges(data="door"):
        assert abs(u[0] - v[0]) + abs(u[1] - v[1]) == 1
        assert door == (label[u] != label[v])
        if door:
            pair = (min(label[u], label[v]), max(label[u], label[v]))
            crossing.setdefault(pair, []).append((u, v))
    assert set(crossing) == adjacent
    assert all(len(edges) == 1 for edges in crossing.values())
    assert set(Gc.graph["doors"]) == adjacent
    for (i, j), (u, v) in Gc.graph["doors"].items():
        assert i < j and label[u] == i and label[v] == j and Gc.has_edge(u, v)
    assert nx.is_connected(Gc)


@pytest.mark.parametrize("size", range(2, 13))
def test_most_cells_join_a_closest_centre(size):
    # Only the few cells cut off from their centre's region may be reassigned. A fixed
    # table of cases (every k, two seeds: 190 grids) instead of random seeds, one of
    # which could break the bound by chance.
    for k, seed in itertools.product(range(1, min(9, size * size) + 1), range(2)):
        Gc, gt = cluster_grid(size, k, seed=seed)
        centres = np.array(Gc.graph["centers"])
        off = 0
        for i, c in enumerate(gt):
            for x, y in c:
                d2 = ((centres - (x, y)) ** 2).sum(axis=1)
                off += d2[i] != d2.min()
        assert off <= max(2, 0.1 * size * size), (size, k, seed)


def test_reassignment_happens_and_keeps_connectivity():
    # some seeds give a disconnected Voronoi region: they must have been repaired
    repaired = 0
    for seed in range(40):
        Gc, gt = cluster_grid(20, 7, seed=seed)
        centres = np.array(Gc.graph["centers"])
        for i, c in enumerate(gt):
            for x, y in c:
                d2 = ((centres - (x, y)) ** 2).sum(axis=1)
                repaired += d2[i] != d2.min()
        assert all(nx.is_connected(Gc.subgraph(c)) for c in gt)
    assert repaired > 0


def test_ties_broken_at_random():
    centres = np.array([[0, 0], [0, 2]])
    seen = {int(_voronoi_labels(3, centres, create_random_state(s))[0, 1]) for s in range(30)}
    assert seen == {0, 1}
    labels = _voronoi_labels(3, centres, create_random_state(0))
    assert labels[0, 0] == 0 and labels[2, 2] == 1  # strict winners are not random


def test_same_seed_same_output_and_seeds_differ():
    a = cluster_grid(15, 5, seed=7)
    b = cluster_grid(15, 5, seed=7)
    c = cluster_grid(15, 5, seed=8)
    assert a[1] == b[1]
    assert nx.utils.edges_equal(a[0].edges(data=True), b[0].edges(data=True))
    assert a[0].graph == b[0].graph
    assert a[1] != c[1]
    g1 = cluster_grid(10, 3, seed=np.random.default_rng(3))
    g2 = cluster_grid(10, 3, seed=np.random.default_rng(3))
    assert g1[1] == g2[1]


def test_single_cluster_has_no_doors():
    Gc, gt = cluster_grid(4, 1, seed=0)
    assert gt == [frozenset(Gc)]
    assert Gc.graph["doors"] == {} and Gc.number_of_edges() == 2 * 4 * 3


@pytest.mark.parametrize(
    "kwargs, exc, match",
    [
        ({"size": 0}, ValueError, "size"),
        ({"size": 2.5}, TypeError, "size"),
        ({"size": 3, "n_clusters": 10}, ValueError, "n_clusters"),
        ({"n_clusters": 0}, ValueError, "n_clusters"),
        ({"n_clusters": True}, TypeError, "n_clusters"),
    ],
)
def test_bad_arguments(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        cluster_grid(**kwargs, seed=0)


@settings(max_examples=20, deadline=None)
@given(grids)
def test_transitions_try_every_pair_once(args):
    size, k, seed = args
    Gc, _ = cluster_grid(size, k, seed=seed)
    T = cluster_grid_transitions(Gc)
    assert len(T) == 4 * size * size
    assert len({(s, a) for s, a, _ in T}) == len(T)
    for s, a, t in T:
        target = (s[0] + GRID_ACTIONS[a][0], s[1] + GRID_ACTIONS[a][1])
        assert t == (target if Gc.has_edge(s, target) else s)
    A = cluster_grid_transitions(Gc, states="index")
    assert A.dtype == np.int64 and A.shape == (len(T), 3)
    decoded = [(decode_grid_state(s, size), a, decode_grid_state(t, size)) for s, a, t in A.tolist()]
    assert decoded == T


def test_transition_graph_of_transitions_matches_connectivity():
    Gc, _ = cluster_grid(12, 4, seed=5)
    G = ox.transition_graph(cluster_grid_transitions(Gc, states="index"))
    G = nx.relabel_nodes(G, lambda i: divmod(i, 12))
    undirected = {frozenset(e) for e in G.edges() if e[0] != e[1]}
    assert undirected == {frozenset(e) for e in Gc.edges()}


def test_transitions_without_size_attribute_and_bad_input():
    Gc, _ = cluster_grid(5, 2, seed=1)
    H = nx.Graph(Gc.edges())
    H.add_nodes_from(Gc)
    assert cluster_grid_transitions(H) == cluster_grid_transitions(Gc)
    with pytest.raises(ValueError, match="states"):
        cluster_grid_transitions(Gc, states="xy")
    with pytest.raises(TypeError, match="Gc"):
        cluster_grid_transitions(nx.DiGraph(Gc))


def test_encode_decode_round_trip():
    size = 7
    for i in range(size * size):
        assert encode_grid_state(decode_grid_state(i, size), size) == i
    assert decode_grid_state(size + 2, size) == (1, 2)
    with pytest.raises(ValueError, match="state"):
        encode_grid_state((7, 0), size)
    with pytest.raises(ValueError, match="index"):
        decode_grid_state(49, size)
