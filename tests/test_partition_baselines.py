import json
import math
import random
import sys

import networkx as nx
import pytest

import ogahc_nx as ox
from ogahc_nx.cli import is_user_error
from ogahc_nx.errors import ParameterError
from ogahc_nx.partition_baselines import (
    DEFAULT_METHODS,
    PARTITION_METHODS,
    PartitionComparison,
    _community_graph,
    community_partition,
    compare_partitions,
    format_comparison,
)

GRID_MOVES = ((-1, 0), (1, 0), (0, -1), (0, 1))


def undirected_moves(edges):
    """Each undirected edge tried once in each direction, the action named by the target."""
    return [(u, v, v) for a, b in edges for u, v in ((a, b), (b, a))]


def ring_of_cliques(n_cliques=4, size=5):
    """Transition graph of ``nx.ring_of_cliques`` and its planted partition (the cliques)."""
    G = ox.transition_graph(undirected_moves(nx.ring_of_cliques(n_cliques, size).edges))
    return G, [set(range(size * i, size * (i + 1))) for i in range(n_cliques)]


def two_rooms_with_door(size=6):
    """Two fully connected rooms of ``size`` states joined through one door state.

    ``nx.barbell_graph(size, 1)``: rooms ``0..size-1`` and ``size+1..2 size``, door
    ``size``; the door belongs to either room.
    """
    G = ox.transition_graph(undirected_moves(nx.barbell_graph(size, 1).edges))
    return G, set(range(size)), set(range(size + 1, 2 * size + 1)), size


def open_grid_moves(n):
    cells = {(r, c) for r in range(n) for c in range(n)}
    return [((r, c), a, (r + dr, c + dc)) for r, c in sorted(cells)
            for a, (dr, dc) in enumerate(GRID_MOVES) if (r + dr, c + dc) in cells]


# --- the input graph of the community methods -------------------------------------------


def test_community_graph_sums_both_directions_and_drops_self_loops():
    # 0 -a-> 1 three times, 0 -a-> 0 once (N(0, a) = 4); 1 -b-> 0 once; 2 -c-> 2 only.
    G = ox.transition_graph([(0, "a", 1)] * 3 + [(0, "a", 0), (1, "b", 0), (2, "c", 2)])
    H, nodes = _community_graph(G, "off_policy")
    assert nodes == [0, 1, 2]
    assert sorted(H.nodes) == [0, 1, 2]  # the state with only a self-loop stays, alone
    assert list(H.edges(data="weight")) == [(0, 1, 3 / 4 + 1.0)]
    H, _ = _community_graph(G, "on_policy")
    assert list(H.edges(data="weight")) == [(0, 1, 3 + 1)]
    H, _ = _community_graph(G, "uniform")
    assert list(H.edges(data="weight")) == [(0, 1, 2)]


def test_states_without_transitions_to_others_are_clusters_of_their_own():
    moves = undirected_moves([(0, 1), (1, 2), (0, 2)]) + [(9, "stay", 9)]
    G = ox.transition_graph(moves)
    for method in ("louvain", "greedy_modularity", "label_propagation"):
        assert community_partition(G, method) == [frozenset({0, 1, 2}), frozenset({9})]


def test_clusters_are_ordered_by_their_first_state_in_canonical_order():
    G, planted = ring_of_cliques()
    names = {v: f"s{v:02d}" for v in G}  # "s00" < "s01" < ... as the integers
    H = nx.relabel_nodes(G, {v: names[v] for v in reversed(list(G))})
    found = community_partition(H, "louvain")
    assert found == [frozenset(names[v] for v in c) for c in planted]
    assert [min(c) for c in found] == sorted(min(c) for c in found)


# --- the methods find planted rooms ---------------------------------------------------


@pytest.mark.parametrize("method", DEFAULT_METHODS)
def test_methods_find_the_cliques_of_a_ring(method):
    G, planted = ring_of_cliques()
    found = community_partition(G, method)
    assert len(found) == 4
    assert ox.adjusted_rand_index(found, planted) == 1.0


def test_louvain_finds_two_rooms_joined_by_a_door():
    G, room_a, room_b, door = two_rooms_with_door()
    found = community_partition(G, "louvain")
    assert len(found) == 2
    best = max(ox.adjusted_rand_index(found, [room_a | {door}, room_b]),
               ox.adjusted_rand_index(found, [room_a, room_b | {door}]))
    assert best == 1.0


def test_resolution_changes_the_number_of_clusters():
    G, _ = ring_of_cliques(4, 5)
    assert len(community_partition(G, "louvain", resolution=0.01)) == 1
    assert len(community_partition(G, "louvain")) == 4


# --- determinism ----------------------------------------------------------------------


@pytest.mark.parametrize("method", DEFAULT_METHODS)
def test_same_seed_same_partition_whatever_the_insertion_order(method):
    moves = open_grid_moves(10)
    shuffled = moves[:]
    random.Random(3).shuffle(shuffled)
    G1, G2 = ox.transition_graph(moves), ox.transition_graph(shuffled)
    assert list(G1) != list(G2)
    if method != "greedy_modularity":
        # networkx alone is not independent of the insertion order on this graph, so the
        # equality below is not for free
        run = {"louvain": nx.community.louvain_communities,
               "label_propagation": nx.community.asyn_lpa_communities}[method]
        naive = [sorted(map(sorted, run(G.to_undirected(), seed=0))) for G in (G1, G2)]
        assert naive[0] != naive[1]
    assert community_partition(G1, method, seed=5) == community_partition(G2, method, seed=5)


# --- arguments ------------------------------------------------------------------------


def test_unknown_method_names_the_bad_value_and_the_known_ones():
    G, planted = ring_of_cliques()
    with pytest.raises(ParameterError, match=r"'kmeans' in method; expected one of \('louvain'"):
        community_partition(G, "kmeans")
    with pytest.raises(ParameterError, match=r"'kmeans' in methods;.*'leiden'\)"):
        compare_partitions(G, planted, methods="louvain, kmeans")
    with pytest.raises(ParameterError, match="'' in methods"):
        compare_partitions(G, planted, methods="louvain,,leiden")
    with pytest.raises(ParameterError, match="methods is empty"):
        compare_partitions(G, planted, methods=())
    with pytest.raises(ParameterError, match="sequence of method names"):
        compare_partitions(G, planted, methods=3)
    assert is_user_error(ParameterError("x"))


@pytest.mark.parametrize("bad", [{"seed": -1}, {"seed": 1.5}, {"seed": True},
                                 {"resolution": 0}, {"resolution": "1"},
                                 {"resolution": math.inf}])
def test_bad_seed_or_resolution(bad):
    G, planted = ring_of_cliques()
    name = next(iter(bad))
    with pytest.raises(ParameterError, match=name):
        community_partition(G, "louvain", **bad)
    with pytest.raises(ParameterError, match=name):
        compare_partitions(G, planted, **bad)


def test_methods_as_string_or_tuple_in_the_given_order_once_each():
    G, planted = ring_of_cliques()
    rows = compare_partitions(G, planted, methods=" greedy_modularity ,louvain,louvain")
    assert [r.method for r in rows] == ["greedy_modularity", "louvain"]
    rows = compare_partitions(G, planted, methods=("label_propagation",))
    assert [r.method for r in rows] == ["label_propagation"]
    assert [r.method for r in compare_partitions(G, planted)] == list(DEFAULT_METHODS)


def test_undirected_graphs_are_refused():
    with pytest.raises(nx.NetworkXNotImplemented):
        community_partition(nx.Graph([(0, 1)]), "louvain")
    with pytest.raises(nx.NetworkXNotImplemented):
        compare_partitions(nx.Graph([(0, 1)]), [{0, 1}])


# --- leiden ---------------------------------------------------------------------------


def test_leiden_finds_the_cliques_and_is_reproducible():
    pytest.importorskip("leidenalg")
    pytest.importorskip("igraph")
    G, planted = ring_of_cliques(5, 6)
    found = community_partition(G, "leiden", seed=2)
    assert ox.adjusted_rand_index(found, planted) == 1.0
    moves = open_grid_moves(10)
    random.Random(1).shuffle(moves)
    G1, G2 = ox.transition_graph(open_grid_moves(10)), ox.transition_graph(moves)
    assert community_partition(G1, "leiden", seed=4) == community_partition(G2, "leiden", seed=4)
    row, = compare_partitions(G, planted, methods="leiden")
    assert (row.method, row.n_clusters, row.ari) == ("leiden", 5, 1.0)


def test_leiden_missing_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "leidenalg", None)  # import leidenalg fails
    G, planted = ring_of_cliques()
    with pytest.raises(ImportError, match=r"pip install 'ogahc_nx\[leiden\]'") as info:
        compare_partitions(G, planted, methods="louvain,leiden")
    assert is_user_error(info.value)  # the command line reports it in one line
    with pytest.raises(ImportError, match="leidenalg"):
        community_partition(G, "leiden")


# --- compare_partitions ---------------------------------------------------------------


def test_boundary_comparison_against_hand_computed_values():
    # Two triangles {0, 1, 2} and {3, 4, 5} joined by the move between 2 and 3; every
    # method finds the triangles, whose boundary is {2, 3}. Ours is {0, 1} | {2, ..., 5}:
    # transitions 0 <-> 2 and 1 <-> 2 cross it, so our boundary is {0, 1, 2}.
    pairs = [(0, 1), (0, 2), (1, 2), (2, 3), (3, 4), (3, 5), (4, 5)]
    G = ox.transition_graph(undirected_moves(pairs))
    ours = [{0, 1}, {2, 3, 4, 5}]
    rows = compare_partitions(G, ours)
    assert len(rows) == 3
    for row in rows:
        assert row.partition == [frozenset({0, 1, 2}), frozenset({3, 4, 5})]
        assert (row.n_clusters, row.n_boundary, row.n_boundary_ours, row.n_shared) == (2, 2, 3, 1)
        assert row.precision == 1 / 2 and row.recall == 1 / 3
        # contingency [[2, 1], [0, 3]]: sum C(n_ij, 2) = 4, rows 6, columns 7, pairs 15
        expected = (4 - 6 * 7 / 15) / ((6 + 7) / 2 - 6 * 7 / 15)
        assert row.ari == pytest.approx(expected, abs=1e-12)
        assert row.seconds >= 0


def test_no_boundary_gives_nan_ratios_and_json_null():
    G, planted = ring_of_cliques()
    everything = [set(G)]
    row = compare_partitions(G, everything, methods="louvain")[0]
    assert row.n_boundary_ours == 0 and row.n_shared == 0 and math.isnan(row.recall)
    assert row.precision == 0.0 and row.ari == 0.0
    d = row.to_dict()
    assert d["recall"] is None and d["precision"] == 0.0
    row = compare_partitions(G, everything, methods="louvain", resolution=0.01)[0]
    assert row.n_clusters == 1 and math.isnan(row.precision) and math.isnan(row.recall)
    assert "precision n/a, recall n/a" in format_comparison(row)


def test_rows_are_json_able_and_print_one_line_each():
    pytest.importorskip("leidenalg")
    G, planted = ring_of_cliques()
    rows = compare_partitions(G, planted, methods=PARTITION_METHODS)
    text = json.dumps([r.to_dict() for r in rows], allow_nan=False)
    back = json.loads(text)
    assert [d["method"] for d in back] == list(PARTITION_METHODS)
    for d, row in zip(back, rows):
        assert set(d) == set(PartitionComparison._fields) - {"partition"}
        assert (d["n_clusters"], d["ari"], d["precision"], d["recall"]) == (4, 1.0, 1.0, 1.0)
        line = format_comparison(row)
        assert "\n" not in line and line.startswith(f"{row.method}: 4 clusters, ARI 1.00")


def test_partition_outside_the_graph_is_an_error():
    G, planted = ring_of_cliques()
    with pytest.raises(nx.NetworkXError, match="99"):
        compare_partitions(G, planted + [{99}])


def test_states_missing_from_our_partition_count_as_singletons():
    G, planted = ring_of_cliques()
    partial = [c for c in planted[1:]] + [set(list(planted[0])[:1])]
    row, = compare_partitions(G, partial, methods="greedy_modularity")
    full = [c for c in planted[1:]] + [{v} for v in planted[0]]
    assert row.ari == ox.adjusted_rand_index(row.partition, full)
    assert row.ari < 1.0


@pytest.mark.parametrize("method", DEFAULT_METHODS)
def test_seconds_include_the_work_of_lazy_methods(method, monkeypatch):
    # asyn_lpa_communities is a generator: its work happens when it is consumed, which
    # must be inside the timed call
    import time

    def slow(run):
        def wrapper(*args, **kwargs):
            for c in run(*args, **kwargs):
                time.sleep(0.02)
                yield c
        return wrapper

    name = {"louvain": "louvain_communities", "greedy_modularity":
            "greedy_modularity_communities", "label_propagation": "asyn_lpa_communities"}[method]
    monkeypatch.setattr(nx.community, name, slow(getattr(nx.community, name)))
    G, planted = ring_of_cliques()
    row, = compare_partitions(G, planted, methods=method)
    assert row.n_clusters == 4 and row.seconds >= 4 * 0.02
