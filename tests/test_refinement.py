import copy
import itertools
import random

import networkx as nx
import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

import ogahc_nx as ox
from ogahc_nx.refinement import ncut_term, partition_ncut
from reference import random_transitions

seeds = st.integers(0, 2**32 - 1)
SCHEMES = [None, "uniform", "on_policy"]


def direct_ncut(G, partition, weights="off_policy"):
    """The k-way N̂cut from the direct formulas of ox.connectivity_mass."""
    V = set(G)
    total = 0.0
    for A in partition:
        rest = V - set(A)
        out = ox.connectivity_mass(G, A, rest, weights=weights)
        inn = ox.connectivity_mass(G, rest, A, weights=weights)
        vol = ox.connectivity_mass(G, A, V, weights=weights)
        if out + inn > 0:
            total += (out + inn) / (vol + inn)
    return total


def random_graph(seed, n_min=4, n_max=14):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(n_min, n_max + 1))
    return ox.transition_graph(random_transitions(rng, n, n_transitions=3 * n, p_jump=0.3))


def random_connected_partition(G, k, seed):
    """k (or more, one per extra weak component) weakly connected clusters grown from seeds."""
    rng = random.Random(seed)
    U = G.to_undirected(as_view=True)
    nodes = sorted(G)
    label = {v: i for i, v in enumerate(rng.sample(nodes, min(k, len(nodes))))}
    while len(label) < len(nodes):
        frontier = sorted({(u, label[v]) for v in label for u in U[v] if u not in label})
        if not frontier:  # a component without a seed
            label[min(v for v in nodes if v not in label)] = len(set(label.values()))
            continue
        u, c = rng.choice(frontier)
        label[u] = c
    clusters = {}
    for v, c in label.items():
        clusters.setdefault(c, set()).add(v)
    return list(clusters.values())


def labelling(partition):
    return {v: i for i, c in enumerate(partition) for v in c}


def weakly_connected(G, nodes):
    return nx.is_weakly_connected(G.subgraph(nodes))


def moved(partition, states, b):
    out = [set(c) - set(states) for c in partition]
    out[b] |= set(states)
    return out


def admissible_labels(constraint, states, target):
    if constraint is None:
        return True
    labels = {constraint.labels[v] for v in set(states) | set(target) if v in constraint.labels}
    return len(labels) <= 1


def improving_single_moves(G, partition, weights="off_policy", constraint=None):
    """Every admissible single-state move that lowers the objective, by brute force."""
    base = direct_ncut(G, partition, weights)
    lab = labelling(partition)
    out = []
    for s in sorted(G):
        a = lab[s]
        if len(partition[a]) == 1 or not weakly_connected(G, partition[a] - {s}):
            continue
        for b in sorted({lab[u] for u in itertools.chain(G.succ[s], G.pred[s])} - {a}):
            if not admissible_labels(constraint, [s], partition[b]):
                continue
            value = direct_ncut(G, moved(partition, [s], b), weights)
            if value < base - 1e-9:
                out.append((s, b, base - value))
    return out


def improving_bridge_moves(G, partition, weights="off_policy", constraint=None):
    """Every admissible move of one side of a bridge of a cluster that lowers the objective."""
    base = direct_ncut(G, partition, weights)
    lab = labelling(partition)
    out = []
    for a, A in enumerate(partition):
        H = G.subgraph(A).to_undirected()
        for u, v in nx.bridges(H):
            H2 = H.copy()
            H2.remove_edge(u, v)
            for side in (nx.node_connected_component(H2, u), nx.node_connected_component(H2, v)):
                targets = {lab[y] for x in side for y in itertools.chain(G.succ[x], G.pred[x])} - {a}
                for b in sorted(targets):
                    if not admissible_labels(constraint, side, partition[b]):
                        continue
                    value = direct_ncut(G, moved(partition, side, b), weights)
                    if value < base - 1e-9:
                        out.append((sorted(side), b, base - value))
    return out


def check_partition_shape(G, P, R):
    assert sorted(map(len, R)) and len(R) == len(P)
    assert all(isinstance(c, frozenset) and c for c in R)
    assert set().union(*R) == set(G) and sum(map(len, R)) == len(G)
    firsts = [min(c) for c in R]
    assert firsts == sorted(firsts)


# -- the objective ------------------------------------------------------------------------
@settings(max_examples=40, deadline=None)
@given(seeds, st.integers(1, 4), st.sampled_from(SCHEMES))
def test_partition_ncut_equals_the_direct_formula(seed, k, weights):
    G = random_graph(seed)
    P = random_connected_partition(G, k, seed)
    scheme = weights or "off_policy"
    assert partition_ncut(G, P, weights=scheme) == pytest.approx(direct_ncut(G, P, scheme), abs=1e-12)


@settings(max_examples=30, deadline=None)
@given(seeds)
def test_two_clusters_give_the_linkage(seed):
    G = random_graph(seed)
    nodes = sorted(G)
    A = set(nodes[: len(nodes) // 2])
    B = set(G) - A
    if not any(G.has_edge(u, v) or G.has_edge(v, u) for u in A for v in B):
        return
    assert partition_ncut(G, [A, B]) == pytest.approx(-ox.linkage(G, A, B), abs=1e-12)


def test_ncut_term_counts_self_loops_in_the_volume_only():
    # c({0}, V) = 1 (to 1) + 1 (self-loop); c({0}, V\{0}) = 1, c(V\{0}, {0}) = 1.
    G = ox.transition_graph([(0, "a", 1), (0, "b", 0), (1, "a", 0)])
    assert partition_ncut(G, [{0}, {1}], weights="uniform") == ncut_term(1, 1, 2) + ncut_term(1, 1, 1)
    assert partition_ncut(G, [{0}, {1}], weights="uniform") == pytest.approx(
        direct_ncut(G, [{0}, {1}], "uniform"))


# -- the local search ---------------------------------------------------------------------
@settings(max_examples=60, deadline=None)
@given(seeds, st.integers(2, 5), st.sampled_from(SCHEMES), st.booleans())
def test_refinement_reaches_a_local_optimum(seed, k, weights, bridges):
    G = random_graph(seed)
    P = random_connected_partition(G, k, seed)
    scheme = weights or "off_policy"
    R = ox.refine_partition(G, P, weights=weights, bridges=bridges)
    check_partition_shape(G, P, R)
    assert direct_ncut(G, R, scheme) <= direct_ncut(G, P, scheme) + 1e-12
    assert improving_single_moves(G, R, scheme) == []
    if bridges:
        assert improving_bridge_moves(G, R, scheme) == []
    assert all(weakly_connected(G, c) for c in R)


@settings(max_examples=30, deadline=None)
@given(seeds, st.integers(2, 5))
def test_refinement_of_the_clustering_never_increases_the_objective(seed, k):
    G = random_graph(seed)
    P = ox.agglomerative_clustering(G, n_clusters=k)
    R = ox.refine_partition(G, P)
    assert direct_ncut(G, R) <= direct_ncut(G, P) + 1e-12
    assert improving_single_moves(G, R) == []
    assert all(weakly_connected(G, c) for c in R)


def test_max_passes_stops_early():
    G, P, _ = hanoi_blocks(4, k=9)
    one = ox.refine_partition(G, P, max_passes=1)
    full = ox.refine_partition(G, P)
    assert direct_ncut(G, full) < direct_ncut(G, one) <= direct_ncut(G, P)


def test_a_move_that_would_disconnect_the_source_is_not_taken():
    # Cluster {2, 3, 4} is a star around 2, whose strongest tie is to cluster {0}.
    # Moving 2 to {0} is the only single move that lowers the objective, but it leaves
    # {3, 4} without an edge between them.
    w = {(0, 2): 1.25, (0, 3): 0.25, (0, 4): 0.25, (0, 0): 0.25, (2, 0): 2.6, (2, 2): 0.4,
         (3, 2): 1.0, (4, 2): 1.0}
    G = ox.transition_graph([(u, 0, v) for u, v in w])
    P = [{2, 3, 4}, {0}]
    assert direct_ncut(G, moved(P, [2], 1), w) < direct_ncut(G, P, w) - 0.2
    assert not weakly_connected(G, {3, 4})
    assert ox.refine_partition(G, P, weights=w, bridges=False) == [frozenset({0}), frozenset({2, 3, 4})]
    # The piece {2, 4} beyond the bridge (2, 3) may move: {3} stays connected.
    assert ox.refine_partition(G, P, weights=w) == [frozenset({0, 2, 4}), frozenset({3})]


def test_the_input_is_not_modified():
    G, P, _ = hanoi_blocks(3, k=3)
    P = [set(c) for c in P]
    before = copy.deepcopy(P)
    R = ox.refine_partition(G, P)
    assert P == before and R != [frozenset(c) for c in P]


# -- constraints --------------------------------------------------------------------------
def constrained_case(seed, k):
    """A graph, a connected partition, and a PartitionConstraint it satisfies."""
    G = random_graph(seed)
    P = random_connected_partition(G, k, seed)
    rng = random.Random(seed)
    old = {}
    for c in P:
        x = rng.randrange(3)  # clusters may share an earlier label
        for v in c:
            if rng.random() < 0.6:  # some states unconstrained (first visited since)
                old.setdefault(x, set()).add(v)
    return G, P, ox.PartitionConstraint(list(old.values()))


@settings(max_examples=50, deadline=None)
@given(seeds, st.integers(2, 5), st.booleans())
def test_constraints_are_never_broken(seed, k, bridges):
    G, P, constraint = constrained_case(seed, k)
    R = ox.refine_partition(G, P, constraints=constraint, bridges=bridges)
    for c in R:
        assert len({constraint.labels[v] for v in c if v in constraint.labels}) <= 1
    assert improving_single_moves(G, R, constraint=constraint) == []
    if bridges:
        assert improving_bridge_moves(G, R, constraint=constraint) == []


@settings(max_examples=30, deadline=None)
@given(seeds, st.integers(2, 5))
def test_predicates_equal_the_structured_constraint(seed, k):
    G, P, constraint = constrained_case(seed, k)
    predicates = [
        (lambda p1, p2, A=A, B=B: not ((p1 | p2) & A) or not ((p1 | p2) & B))
        for A, B in itertools.combinations(constraint.partition, 2)
    ]
    structured = ox.refine_partition(G, P, constraints=constraint)
    assert ox.refine_partition(G, P, constraints=predicates) == structured


def test_a_predicate_can_forbid_a_move():
    rooms = [(0, 1, 2), (3, 4, 5)]
    moves = [(u, v, v) for r in rooms for u in r for v in r if u != v]
    G = ox.transition_graph(moves + [(2, 3, 3), (3, 2, 2)])
    P = [{0, 1, 2, 3}, {4, 5}]
    assert ox.refine_partition(G, P) == [frozenset({0, 1, 2}), frozenset({3, 4, 5})]
    def apart_3_4(p1, p2):
        return 3 not in p1 | p2 or 4 not in p1 | p2

    R = ox.refine_partition(G, P, constraints=apart_3_4)
    assert R == [frozenset({0, 1, 2, 3}), frozenset({4, 5})]


# -- determinism --------------------------------------------------------------------------
@settings(max_examples=30, deadline=None)
@given(seeds, st.integers(2, 5), st.booleans())
@example(seed=2446, k=3, bridges=True)  # ties between target clusters went by input order
@example(seed=191, k=3, bridges=True)
def test_independent_of_insertion_order(seed, k, bridges):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(4, 15))
    T = random_transitions(rng, n, n_transitions=3 * n, p_jump=0.3)
    G = ox.transition_graph(T)
    shuffled = list(T)
    random.Random(seed).shuffle(shuffled)
    H = ox.transition_graph(shuffled)
    P = random_connected_partition(G, k, seed)
    Q = [set(c) for c in reversed(P)]
    assert ox.refine_partition(G, P, bridges=bridges) == ox.refine_partition(H, Q, bridges=bridges)


# -- the wrong side of a bridge (Towers of Hanoi) -----------------------------------------
def hanoi_blocks(n_discs, k):
    """The graph of every legal move tried once, its clustering into k clusters, and the
    true blocks (k = 3: by the largest disc's peg, k = 9: by the two largest discs')."""
    T = []
    for s in itertools.product(range(3), repeat=n_discs):  # s[d]: peg of disc d (0 smallest)
        tops = {}
        for d in range(n_discs):
            tops.setdefault(s[d], d)
        for p, q in itertools.permutations(range(3), 2):
            if p in tops and (q not in tops or tops[q] > tops[p]):
                t = list(s)
                t[tops[p]] = q
                T.append((s, (p, q), tuple(t)))
    G = ox.transition_graph(T)
    level = {3: 1, 9: 2}[k]
    truth = {}
    for s in G:
        truth.setdefault(s[n_discs - level:], set()).add(s)
    return G, ox.agglomerative_clustering(G, n_clusters=k), list(truth.values())


@pytest.mark.parametrize("n_discs, k", [(3, 3), (4, 3), (4, 9)])
def test_refinement_puts_the_pieces_back_across_the_bridges(n_discs, k):
    G, P, truth = hanoi_blocks(n_discs, k)
    assert ox.adjusted_rand_index(P, truth) < 0.9  # greedy merging got it wrong
    R = ox.refine_partition(G, P)
    assert sorted(map(sorted, R)) == sorted(map(sorted, truth))


def test_single_moves_alone_cannot_move_a_whole_triangle():
    # Hanoi 3: the clustering puts a triangle of 3 states on the wrong side; each of its
    # states is held by its two neighbours in the triangle.
    G, P, truth = hanoi_blocks(3, 3)
    assert sorted(map(len, P)) == [6, 9, 12]
    assert ox.refine_partition(G, P, bridges=False) == P
    assert ox.adjusted_rand_index(ox.refine_partition(G, P), truth) == 1.0


# -- bad inputs ---------------------------------------------------------------------------
def two_rooms():
    rooms = [(0, 1, 2), (3, 4, 5)]
    moves = [(u, v, v) for r in rooms for u in r for v in r if u != v]
    return ox.transition_graph(moves + [(2, 3, 3), (3, 2, 2)])


def test_criterion_m_is_refused_with_a_reason():
    with pytest.raises(ox.ParameterError, match="criterion='ncut' only, got 'm'"):
        ox.refine_partition(two_rooms(), [{0, 1, 2}, {3, 4, 5}], criterion="m")
    with pytest.raises(ValueError, match="unknown criterion 'single'"):
        ox.refine_partition(two_rooms(), [{0, 1, 2}, {3, 4, 5}], criterion="single")


@pytest.mark.parametrize("partition, error, message", [
    ([{0, 1, 2}, {3, 4}], ValueError, "does not cover the graph; missing e.g. \\[5\\]"),
    ([{0, 1, 2}, {3, 4, 5, 9}], nx.NetworkXError, "contains node 9, which is not in G"),
    ([{0, 1, 2, 3}, {3, 4, 5}], ValueError, "node 3 is in clusters 0 and 1"),
    ([{0, 1, 2}, set(), {3, 4, 5}], ValueError, "partition\\[1\\] is empty"),
    ("abc", TypeError, "must be an iterable of node sets"),
])
def test_bad_partitions(partition, error, message):
    with pytest.raises(error, match=message):
        ox.refine_partition(two_rooms(), partition)


def test_bad_options():
    G, P = two_rooms(), [{0, 1, 2}, {3, 4, 5}]
    with pytest.raises(ValueError, match="max_passes must be a positive int or None, got 0"):
        ox.refine_partition(G, P, max_passes=0)
    with pytest.raises(ox.ParameterError, match="bridges must be True or False, got 'yes'"):
        ox.refine_partition(G, P, bridges="yes")
    with pytest.raises(ValueError, match="unknown weight scheme 'offpolicy'"):
        ox.refine_partition(G, P, weights="offpolicy")
    with pytest.raises(TypeError, match="constraints must be a callable"):
        ox.refine_partition(G, P, constraints=3)
    with pytest.raises(nx.NetworkXNotImplemented):
        ox.refine_partition(G.to_undirected(), P)


def test_a_partition_that_breaks_its_constraint_is_refused():
    G = two_rooms()
    constraint = ox.PartitionConstraint([{2}, {3}])
    with pytest.raises(ox.ParameterError, match="cluster 0 holds states of 2 of its clusters"):
        ox.refine_partition(G, [{0, 1, 2, 3}, {4, 5}], constraints=constraint)


def test_weights_as_a_mapping():
    G = two_rooms()
    w = ox.edge_weights(G, "uniform")
    P = [{0, 1, 2, 3}, {4, 5}]
    assert ox.refine_partition(G, P, weights=w) == ox.refine_partition(G, P, weights="uniform")
    with pytest.raises(ValueError, match="weights has no value for edge"):
        ox.refine_partition(G, P, weights={(0, 1): 1.0})
