import math
import random

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ogahc_nx as ox
from ogahc_nx.sample_graph import undirected_bfs_layers
from reference import grid_world, random_transitions
from ogahc_nx.baselines import (
    BetweennessMaximum,
    betweenness_bottlenecks,
    compare_bottlenecks,
    hop_distances,
    transition_distances,
)

def undirected_moves(pairs):
    return [(u, v, v) for a, b in pairs for u, v in ((a, b), (b, a))]


DOOR = (2, 5)
ROOM_A = {(r, c) for r in range(5) for c in range(5)}
ROOM_B = {(r, c) for r in range(5) for c in range(6, 11)}


@pytest.fixture
def two_rooms():
    return grid_world(ROOM_A | ROOM_B | {DOOR})


def corridor(n=7):
    return ox.transition_graph(undirected_moves([(i, i + 1) for i in range(n - 1)]))


# --- betweenness_bottlenecks --------------------------------------------------------


def test_two_rooms_maxima_are_at_the_door(two_rooms):
    found = betweenness_bottlenecks(two_rooms)
    assert all(isinstance(m, BetweennessMaximum) for m in found)
    # The cells flanking a one-cell doorway carry all paths through it plus some
    # within-room paths, so they (not the doorway) are the maxima: nothing in the rooms.
    assert {m.state for m in found} == {(2, 4), (2, 6)}
    scores = nx.betweenness_centrality(two_rooms)
    assert scores[DOOR] > max(s for v, s in scores.items() if v not in {(2, 4), (2, 6), DOOR})
    for weight in ("on_policy", "off_policy"):
        assert {m.state for m in betweenness_bottlenecks(two_rooms, distance=weight)} == {
            (2, 4),
            (2, 6),
        }
    _, summary = compare_bottlenecks(
        two_rooms, [ROOM_A | {DOOR}, ROOM_B], found, ground_truth={DOOR}, tolerance=1
    )
    assert summary["recall_betweenness"] == 1.0
    assert summary["precision_betweenness"] == 1.0


def test_ranked_by_score_then_canonical_order():
    # Two hubs b=1 and d=3 with pendant leaves, joined through c=2:
    # betweenness b < d, and c is a dip between them.
    pairs = [(0, 1), (1, 2), (2, 3), (3, 4)]
    pairs += [(1, 10 + i) for i in range(3)] + [(3, 20 + i) for i in range(4)]
    G = ox.transition_graph(undirected_moves(pairs))
    found = betweenness_bottlenecks(G, normalized=False)
    assert [m.state for m in found] == [3, 1]
    assert [m.score for m in found] == [80.0, 68.0]
    assert [m.state for m in betweenness_bottlenecks(G, radius=2)] == [3]
    assert [m.state for m in betweenness_bottlenecks(G, min_score=70, normalized=False)] == [3]


def test_weak_maxima_are_kept_unless_min_score():
    # a star with 6 leaves (centre: 30 ordered pairs) and a separate path 100-101-102 (2)
    pairs = [(0, i) for i in range(1, 7)] + [(100, 101), (101, 102)]
    G = ox.transition_graph(undirected_moves(pairs))
    found = betweenness_bottlenecks(G, normalized=False)
    assert found == [(0, 30.0), (101, 2.0)]
    assert betweenness_bottlenecks(G, normalized=False, min_score=2.5) == [(0, 30.0)]


def test_plateau_reports_all_states_in_canonical_order():
    nodes = list(range(6))
    pairs = [(i, (i + 1) % 6) for i in nodes]
    random.Random(3).shuffle(pairs)
    G = ox.transition_graph(undirected_moves(pairs))
    found = betweenness_bottlenecks(G)
    assert [m.state for m in found] == nodes
    assert len({m.score for m in found}) == 1
    assert betweenness_bottlenecks(G, min_score=found[0].score + 1) == []


def test_no_maxima_without_betweenness():
    G = ox.transition_graph([(0, "a", 1), (1, "a", 0)])
    assert betweenness_bottlenecks(G) == []


def test_sampled_betweenness(two_rooms):
    a = betweenness_bottlenecks(two_rooms, k=20, seed=7)
    assert a == betweenness_bottlenecks(two_rooms, k=20, seed=7)
    assert a != betweenness_bottlenecks(two_rooms, k=20, seed=8)
    assert betweenness_bottlenecks(two_rooms, k=10**6) == betweenness_bottlenecks(two_rooms)


def shortcut_graph():
    """s -> t directly (tried once) or through the corridor c (tried 99 times)."""
    moves = [("s", "a", "c")] * 99 + [("s", "b", "t")] + [("c", "a", "t")] * 5
    return ox.transition_graph(moves)


def test_frequent_corridor_is_short_with_log_probability_distances():
    G = shortcut_graph()
    d = transition_distances(G, "on_policy")
    assert d["s", "c"] < d["s", "t"]
    assert d["s", "c"] == pytest.approx(-math.log(0.99))
    assert d["c", "t"] == 0.0
    # -log p: the corridor is the most probable path, so c lies on it
    assert [m.state for m in betweenness_bottlenecks(G, distance="on_policy")] == ["c"]
    # hop count: the direct edge is shorter, c is on no shortest path s -> t
    assert nx.betweenness_centrality(G)["c"] == 0
    assert betweenness_bottlenecks(G) == []
    # the pitfall: raw counts read as distances make the busy corridor look far away
    counts = ox.edge_weights(G, "on_policy")
    assert "c" not in [m.state for m in betweenness_bottlenecks(G, distance=counts)]
    # off-policy: each action tried in s counts once, p = 1/2 either way -> direct wins
    d_off = transition_distances(G, "off_policy")
    assert d_off["s", "c"] == pytest.approx(math.log(2)) == d_off["s", "t"]
    assert "c" not in [m.state for m in betweenness_bottlenecks(G, distance="off_policy")]


def test_transition_distances_normalise_over_self_loops_and_skip_unseen():
    G = ox.transition_graph([(0, "a", 0), (0, "a", 1), (0, "b", 2)])
    G.add_edge(1, 2, action_counts={})  # an edge without observations
    d = transition_distances(G, "on_policy")
    assert d[0, 0] == pytest.approx(math.log(3)) == d[0, 1]
    assert (1, 2) not in d


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"distance": "counts"}, "unknown distance option"),
        ({"distance": "weight"}, "unknown distance option"),
        ({"distance": 1.0}, "unknown distance option"),
        ({"distance": {(0, 1): -1.0}}, r"distance\[\(0, 1\)\]"),
        ({"distance": {(0, 5): 1.0}}, "not an edge"),
        ({"k": 0}, "k must"),
        ({"k": 2.5}, "k must"),
        ({"radius": 0}, "radius"),
        ({"min_score": "high"}, "min_score"),
    ],
)
def test_bad_arguments(kwargs, match):
    G = corridor()
    with pytest.raises(ValueError, match=match):
        betweenness_bottlenecks(G, **kwargs)


def test_bad_graph_and_distance_option():
    with pytest.raises(nx.NetworkXNotImplemented, match="undirected"):
        betweenness_bottlenecks(nx.path_graph(3))
    with pytest.raises(nx.NetworkXNotImplemented, match="multigraph"):
        betweenness_bottlenecks(nx.MultiDiGraph([(0, 1)]))


@pytest.mark.parametrize("old", ["weights", "weight"])
def test_weights_and_weight_are_deprecated_names_of_distance(old):
    G = corridor()
    with pytest.warns(DeprecationWarning, match=f"betweenness_bottlenecks\\({old}=.*use distance=") as record:
        got = betweenness_bottlenecks(G, **{old: "on_policy"})
    assert record[0].filename == __file__  # the warning points at the caller
    assert got == betweenness_bottlenecks(G, distance="on_policy")
    with pytest.warns(DeprecationWarning), pytest.raises(ValueError, match="unknown distance option"):
        betweenness_bottlenecks(G, **{old: "counts"})  # the old name is not ignored


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(0, 3))
def test_hop_distances_equal_networkx(seed, cutoff):
    rng = np.random.default_rng(seed)
    G = ox.transition_graph(random_transitions(rng, int(rng.integers(3, 25))))
    sources = sorted(G)[:2]
    U = G.to_undirected(as_view=True)
    want = nx.multi_source_dijkstra_path_length(U, sources, cutoff=cutoff, weight=lambda u, v, d: 1)
    assert hop_distances(G, sources, cutoff=cutoff) == want
    layers = dict(enumerate(nx.bfs_layers(U, sources)))
    got = list(undirected_bfs_layers(G, sources))
    assert [set(x) for x in got] == [set(layers[d]) for d in range(len(layers))]
    with pytest.raises(ValueError, match="weights"):
        transition_distances(corridor(), "uniform")


# --- compare_bottlenecks ------------------------------------------------------------

HAND = {5: 1.0, 3: 0.5, 0: 0.1}


def test_compare_by_hand():
    G = corridor()
    rows, summary = compare_bottlenecks(G, [{0, 1, 2}, {3, 4, 5, 6}], HAND)
    assert [(r["rank"], r["state"], r["cluster"], r["is_boundary"], r["distance_to_boundary"])
            for r in rows] == [(1, 5, 1, False, 2), (2, 3, 1, True, 0), (3, 0, 0, False, 2)]
    assert [r["score"] for r in rows] == [1.0, 0.5, 0.1]
    assert "is_true" not in rows[0]
    assert summary == {
        "n_boundary": 2,
        "n_maxima": 3,
        "n_overlap": 1,
        "jaccard": 0.25,
        "mean_distance": pytest.approx(4 / 3),
        "max_distance": 2,
    }


def test_compare_against_true_doors():
    G = corridor()
    partition = [{0, 1, 2}, {3, 4, 5, 6}]
    rows, s = compare_bottlenecks(G, partition, HAND, ground_truth={3})
    assert [r["is_true"] for r in rows] == [False, True, False]
    assert [r["distance_to_true"] for r in rows] == [2, 0, 3]
    assert (s["n_true"], s["precision_boundary"], s["recall_boundary"]) == (1, 0.5, 1.0)
    assert s["precision_betweenness"] == pytest.approx(1 / 3)
    assert s["recall_betweenness"] == 1.0
    _, s = compare_bottlenecks(G, partition, HAND, ground_truth={3}, tolerance=1)
    assert s["precision_boundary"] == 1.0
    assert s["precision_betweenness"] == pytest.approx(1 / 3)
    _, s = compare_bottlenecks(G, partition, HAND, ground_truth={3}, tolerance=2)
    assert s["precision_betweenness"] == pytest.approx(2 / 3)
    # a door that was never visited is missed by both
    _, s = compare_bottlenecks(G, partition, HAND, ground_truth=[3, 99])
    assert (s["n_true"], s["recall_boundary"], s["recall_betweenness"]) == (2, 0.5, 0.5)


def test_compare_against_true_partition():
    G = corridor()
    truth = [{0, 1, 2, 3}, {4, 5, 6, 7, 8}]  # 7, 8 not visited: restricted to G
    _, s = compare_bottlenecks(G, [{0, 1, 2}, {3, 4, 5, 6}], HAND, ground_truth=truth)
    assert s["n_true"] == 2  # boundary {3, 4}
    assert (s["precision_boundary"], s["recall_boundary"]) == (0.5, 0.5)
    assert s["precision_betweenness"] == pytest.approx(1 / 3)
    assert s["recall_betweenness"] == 0.5


def test_compare_defaults_and_partial_partition():
    G = corridor()
    rows, s = compare_bottlenecks(G, [{0, 1}, {2}])
    assert [r["state"] for r in rows] == [3]
    assert rows[0]["cluster"] is None
    assert rows[0]["distance_to_boundary"] == 1  # boundary {1, 2}
    rows, s = compare_bottlenecks(G, [{0, 1, 2, 3, 4, 5, 6}], {})
    assert rows == [] and s["n_boundary"] == 0 and math.isnan(s["jaccard"])


def test_compare_unreachable_boundary_is_inf():
    G = corridor(3)
    ox.add_transitions(G, [(10, "a", 11), (11, "a", 10)])
    rows, s = compare_bottlenecks(G, [{10}, {11}], {1: 1.0})
    assert rows[0]["distance_to_boundary"] == math.inf
    assert math.isnan(s["mean_distance"])


def test_compare_as_frame():
    pd = pytest.importorskip("pandas")
    G = corridor()
    rows, s = compare_bottlenecks(G, [{0, 1, 2}, {3, 4, 5, 6}], HAND, ground_truth={3},
                                  as_frame=True)
    assert isinstance(rows, pd.DataFrame) and isinstance(s, pd.Series)
    assert list(rows.columns) == ["rank", "state", "score", "cluster", "is_boundary",
                                  "distance_to_boundary", "is_true", "distance_to_true"]
    assert rows["state"].tolist() == [5, 3, 0]
    assert s["jaccard"] == 0.25
    empty, _ = compare_bottlenecks(G, [{0, 1, 2}, {3, 4, 5, 6}], {}, as_frame=True)
    assert len(empty) == 0 and "distance_to_boundary" in empty.columns


def test_compare_bad_arguments():
    G = corridor()
    with pytest.raises(nx.NetworkXError, match="not in G"):
        compare_bottlenecks(G, [{0, 1}, {99}], HAND)
    with pytest.raises(ValueError, match="not in G"):
        compare_bottlenecks(G, [{0, 1}], {99: 1.0})
    with pytest.raises(ValueError, match="pair"):
        compare_bottlenecks(G, [{0, 1}], [3, 5])
    with pytest.raises(ValueError, match="score"):
        compare_bottlenecks(G, [{0, 1}], {3: "high"})
    with pytest.raises(ValueError, match="tolerance"):
        compare_bottlenecks(G, [{0, 1}], HAND, tolerance=-1)
    with pytest.raises(TypeError, match="only used"):
        compare_bottlenecks(G, [{0, 1}], HAND, k=3)
    with pytest.raises(TypeError, match="ground_truth"):
        compare_bottlenecks(G, [{0, 1}], HAND, ground_truth=3)


def test_backend_is_passed_to_networkx_dispatch(two_rooms):
    G = two_rooms
    assert betweenness_bottlenecks(G, backend="networkx") == betweenness_bottlenecks(G)
    with pytest.raises(ImportError, match="'no-such-backend' is not installed"):
        betweenness_bottlenecks(G, backend="no-such-backend")
    with pytest.raises(TypeError, match="backend must be the name"):
        betweenness_bottlenecks(G, backend=3)


def test_parallel_backend_finds_the_same_maxima(two_rooms):
    from importlib.metadata import entry_points

    backends = {e.name: e for e in entry_points(group="networkx.backends")}
    if "parallel" not in backends:
        pytest.skip("nx-parallel is not installed")
    try:
        backends["parallel"].load()
    except ImportError as err:
        with pytest.raises(ImportError, match="installed but fails to load"):
            betweenness_bottlenecks(two_rooms, backend="parallel")
        pytest.skip(f"this nx-parallel does not support this NetworkX: {err}")
    G = two_rooms
    assert [m.state for m in betweenness_bottlenecks(G, backend="parallel")] == \
        [m.state for m in betweenness_bottlenecks(G)]
