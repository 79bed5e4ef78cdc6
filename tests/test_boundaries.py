import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ogahc_nx as ox
from reference import grid_rooms, random_transitions


def literal_boundary(G, A, B):
    """b_G(A, B) as the paper writes it: v with an edge (v, v*) in A x B or B x A."""
    return {v for v in G for w in G if G.has_edge(v, w) and ((v in A and w in B) or (v in B and w in A))}


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(2, 5))
def test_bottlenecks_equal_the_literal_boundaries(seed, k):
    rng = np.random.default_rng(seed)
    G = ox.transition_graph(random_transitions(rng, int(rng.integers(4, 20))))
    nodes = sorted(G)
    labels = rng.integers(k, size=len(nodes))
    P = [{v for v, l in zip(nodes, labels) if l == i} for i in range(k)]
    P = [c for c in P if c]
    found = ox.bottlenecks(G, P)
    for i, A in enumerate(P):
        for j in range(i + 1, len(P)):
            b = literal_boundary(G, A, P[j])
            assert found.get((i, j), set()) == b
            assert ox.boundary(G, A, P[j]) == b
    assert list(found) == sorted(found)


def test_two_rooms_boundary_is_the_door_and_its_neighbour():
    transitions, rooms, doors = grid_rooms(4, 4, n_rooms=2)
    G = ox.transition_graph(transitions)
    (door,) = doors
    left = rooms[0] | {door}
    (pair, states), = ox.bottlenecks(G, [left, rooms[1]]).items()
    assert pair == (0, 1) and states == {door, (door[0] + 1, door[1])}


def test_a_partition_with_unknown_nodes_is_an_error():
    G = ox.transition_graph([(0, 0, 1)])
    with pytest.raises(nx.NetworkXError, match="not in G"):
        ox.bottlenecks(G, [{0}, {7}])


@pytest.mark.parametrize("G", [nx.Graph([(0, 1)]), nx.MultiDiGraph([(0, 1)])])
def test_graph_kinds_are_guarded(G):
    with pytest.raises(nx.NetworkXNotImplemented):
        ox.bottlenecks(G, [{0}, {1}])
    with pytest.raises(nx.NetworkXNotImplemented):
        ox.boundary(G, {0}, {1})
    with pytest.raises(nx.NetworkXNotImplemented):
        ox.skill_prototypes(G, [{0}, {1}])
