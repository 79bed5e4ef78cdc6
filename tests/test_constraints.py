import random

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ogahc_nx as ox
from reference import literal_algorithm_1, random_transitions


def paper_predicates(partition):
    """Algorithm 2's constraints: one predicate per pair (pA, pB) of the old partition."""
    return [(lambda p1, p2, A=A, B=B: not ((p1 | p2) & A) or not ((p1 | p2) & B))
            for i, A in enumerate(partition) for B in partition[i + 1:]]


@settings(max_examples=80, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_structured_form_equals_the_paper_predicates(seed):
    rnd = random.Random(seed)
    nodes = list(range(12))
    old = [set() for _ in range(3)]
    for v in nodes:
        if rnd.random() < 0.7:
            old[rnd.randrange(3)].add(v)
    old = [frozenset(c) for c in old if c]
    constraint = ox.PartitionConstraint(old)
    predicates = paper_predicates(old)
    for _ in range(30):
        p1 = frozenset(rnd.sample(nodes, rnd.randint(1, 4)))
        p2 = frozenset(rnd.sample([v for v in nodes if v not in p1], rnd.randint(1, 4)))
        assert constraint(p1, p2) == all(c(p1, p2) for c in predicates)


def test_new_states_are_unconstrained_and_foreign_nodes_ignored():
    keep = ox.PartitionConstraint([{0, 1}, {2}, {"gone"}])
    assert keep(frozenset({0}), frozenset({5}))  # 5: first visited since
    assert keep(frozenset({0, 5}), frozenset({1}))
    assert not keep(frozenset({0, 5}), frozenset({2}))
    G = ox.transition_graph([(0, 0, 1), (1, 0, 2), (2, 0, 5), (5, 0, 0)])
    assert ox.agglomerative_clustering(G, n_clusters=1, constraints=keep) == ox.agglomerative_clustering(
        G, n_clusters=1, constraints=paper_predicates([{0, 1}, {2}, {"gone"}]))


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_clustering_under_the_constraint_equals_literal_algorithm_1(seed):
    rng = np.random.default_rng(seed)
    G = ox.transition_graph(random_transitions(rng, int(rng.integers(4, 14))))
    old = ox.agglomerative_clustering(G, psi=-0.9)
    fast = ox.agglomerative_clustering(G, n_clusters=1, constraints=ox.PartitionConstraint(old))
    assert fast == literal_algorithm_1(G, paper_predicates(old), n_clusters=1)
    for cluster in fast:
        assert sum(bool(cluster & c) for c in old) <= 1


def test_bad_partitions():
    with pytest.raises(ValueError, match="PartitionConstraint partition is not a partition"):
        ox.PartitionConstraint([{0, 1}, {1}])
    with pytest.raises(TypeError, match="must be an iterable of node sets"):
        ox.PartitionConstraint(5)
    assert "2 clusters, 3 nodes" in repr(ox.PartitionConstraint([{0, 1}, {2}]))
