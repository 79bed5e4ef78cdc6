import dataclasses

import networkx as nx
import numpy as np
import pytest

import ogahc_nx as ox
from reference import random_transitions


def corridor(n=9):
    T = []
    for s in range(n):
        for d in (-1, 1):
            T.append((s, d, min(max(s + d, 0), n - 1)))
    return ox.transition_graph(T)


ROOMS = [{0, 1, 2}, {3, 4, 5}, {6, 7, 8}]


def test_three_room_corridor_state_by_state():
    G = corridor()
    protos = ox.skill_prototypes(G, ROOMS, r_p=-100.0, terminal_states=[8])
    kinds = [(p.kind, p.clusters) for p in protos]
    assert kinds == [("bottleneck", (0, 1)), ("bottleneck", (1, 2)), ("terminal", (2,))]
    ab, bc, term = protos
    # A* = {0,1,2,3}, B* = {2,...,6}; boundary {2, 3}
    assert ab.target == {2, 3}
    assert ab.region == {0, 1, 2, 3, 4, 5, 6}
    assert ab.initiation_set == {0, 1, 4, 5, 6}
    for s in range(9):
        assert ab.termination(s) == (0.0 if s in {0, 1, 4, 5, 6} else 1.0)
        for s_next in range(9):
            expected = -1.0 if s_next in ab.region else -101.0
            assert ab.pseudo_reward(s, 1, -1.0, s_next) == expected
    assert bc.target == {5, 6} and bc.initiation_set == {2, 3, 4, 7, 8}
    # terminal 8 from its cluster C = {6, 7, 8}: C* = {5, 6, 7, 8}
    assert term.target == {8} and term.region == {5, 6, 7, 8}
    assert term.initiation_set == {5, 6, 7}
    assert term.termination(8) == 1.0 and term.termination(6) == 0.0
    assert term.pseudo_reward(5, -1, -1.0, 4) == -101.0
    assert term.pseudo_reward(6, 1, -1.0, 7) == -1.0
    assert "bottleneck 0-1" in repr(ab) and "|I|=5" in repr(ab)
    with pytest.raises(dataclasses.FrozenInstanceError, match="cannot assign to field 'kind'"):
        ab.kind = "other"  # frozen


@pytest.mark.parametrize("seed", range(8))
def test_matches_definitions_on_random_graphs(seed):
    rng = np.random.default_rng(seed)
    G = ox.transition_graph(random_transitions(rng, 15))
    nodes = sorted(G)
    labels = rng.integers(0, 3, len(nodes))
    P = [frozenset(v for v, l in zip(nodes, labels) if l == k) for k in range(3)]
    P = [p for p in P if p]
    E = set(G.edges())

    def star(A):
        return {v for v in G for w in A if (v, w) in E}

    for p in ox.skill_prototypes(G, P, terminal_states=[nodes[0]]):
        if p.kind == "bottleneck":
            A, B = P[p.clusters[0]], P[p.clusters[1]]
            boundary = {v for v in G for w in G if (v, w) in E and ((v in A and w in B) or (v in B and w in A))}
            assert p.target == boundary
            assert p.initiation_set == (star(A) | star(B)) - boundary
        else:
            A = P[p.clusters[0]]
            assert p.initiation_set == star(A) - {nodes[0]}


def test_bad_input():
    G = corridor()
    with pytest.raises(ValueError, match="r_p"):
        ox.skill_prototypes(G, ROOMS, r_p=float("nan"))
    with pytest.raises(nx.NetworkXError, match=r"partition\[0\] contains node 99, which is not in G"):
        ox.skill_prototypes(G, [{0, 99}])
