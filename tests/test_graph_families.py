"""The graph families of ogahc_nx.envs.graph_families and their scores.

Each family's structure is checked against a count made another way (a formula, the
underlying networkx graph, the environment's own model); the paper's ψ = −0.075 result on
each family at small size is recorded as measured.
"""
import math
from collections import Counter

import networkx as nx
import numpy as np
import pytest

import ogahc_nx as ox
from ogahc_nx.envs import (
    FROZEN_LAKE_MAPS,
    FourRoomMaze,
    cluster_grid_walk,
    four_room_walk,
    frozen_lake,
    hierarchical_rooms,
    open_grid,
    planted_partition_walk,
    ring_of_cliques,
    rooms_with_doors,
    score_boundary_states,
    score_partition,
    torus_walk,
    towers_of_hanoi,
)
from ogahc_nx.errors import ParameterError

#: name -> a small instance of every family (the seeded ones with seed 0).
SMALL = {
    "hanoi-3": lambda: towers_of_hanoi(3),
    "hanoi-4": lambda: towers_of_hanoi(4),
    "rooms": lambda: rooms_with_doors(2, 3, 5),
    "wings": lambda: hierarchical_rooms(3, 2, 2, side=5, corridor=3),
    "open": lambda: open_grid(10, 7),
    "torus": lambda: torus_walk(10, 1000, seed=0),
    "cliques": lambda: ring_of_cliques(6, 8, seed=0),
    "sbm": lambda: planted_partition_walk(4, 25, seed=0),
    "cluster-grid": lambda: cluster_grid_walk(20, 7, 0.0, 30000, seed=0),
    "cluster-grid-chi": lambda: cluster_grid_walk(20, 7, 0.2, 30000, seed=0),
    "four-room": lambda: four_room_walk(30000, seed=0),
    "frozen-lake": lambda: frozen_lake("8x8"),
}
SEEDED = {
    "torus": lambda seed: torus_walk(10, 1000, seed=seed),
    "cliques": lambda seed: ring_of_cliques(6, 8, seed=seed),
    "sbm": lambda seed: planted_partition_walk(4, 25, seed=seed),
    "cluster-grid-chi": lambda seed: cluster_grid_walk(20, 7, 0.2, 5000, seed=seed),
    "four-room": lambda seed: four_room_walk(3000, slip=0.2, seed=seed),
}


@pytest.fixture(scope="module")
def families():
    return {name: make() for name, make in SMALL.items()}


def crossing_edges(G, partition):
    """Directed edges of G between different clusters."""
    label = {v: i for i, c in enumerate(partition) for v in c}
    return [(u, v) for u, v in G.edges if label[u] != label[v]]


def n_transitions(G):
    return sum(sum(c.values()) for _, c in G.nodes(data="action_counts"))


# -- every family ----------------------------------------------------------------------------
@pytest.mark.parametrize("name", SMALL)
def test_levels_are_partitions_of_the_nodes_coarse_to_fine(families, name):
    f = families[name]
    assert isinstance(f.G, nx.DiGraph) and f.G.graph["actions"]
    for level in f.levels:
        assert ox.partitions.check_partition(level, f.G, cover=True) == level
        assert sum(map(len, level)) == len(f.G)
    for coarse, fine in zip(f.levels, f.levels[1:]):
        assert len(coarse) < len(fine)
        assert all(any(c <= d for d in coarse) for c in fine)  # the fine level nests
    assert (f.levels != []) == bool(f.structured)
    assert f.positions is None or set(f.positions) == set(f.G)


@pytest.mark.parametrize("name", SEEDED)
def test_same_seed_same_graph_other_seed_other_graph(name):
    a, b, c = SEEDED[name](3), SEEDED[name](3), SEEDED[name](4)
    assert list(a.G.nodes(data=True)) == list(b.G.nodes(data=True))
    assert list(a.G.edges(data=True)) == list(b.G.edges(data=True))
    assert a.levels == b.levels
    assert list(a.G.edges(data=True)) != list(c.G.edges(data=True))


#: ψ = −0.075 (the paper's threshold) on the small families: (clusters, ARI at the best
#: level), as measured when the families were added; ARI None for families without truth.
PAPER_PSI_MEASURED = {
    "hanoi-3": (1, 0.0),
    "hanoi-4": (3, 1.0),
    "rooms": (6, 0.9234),
    "wings": (12, 0.9239),
    "open": (1, None),
    "torus": (1, None),
    "cliques": (4, 0.6594),
    "sbm": (1, 0.0),
    "cluster-grid": (7, 0.9825),
    "cluster-grid-chi": (6, 0.8332),
    "four-room": (4, 0.9781),
    "frozen-lake": (1, None),
}


@pytest.mark.parametrize("name", SMALL)
def test_paper_psi_result_as_measured(families, name):
    f = families[name]
    score = score_partition(f, ox.agglomerative_clustering(f.G, psi=-0.075))
    clusters, ari = PAPER_PSI_MEASURED[name]
    assert score.n_clusters == clusters
    if ari is None:
        assert math.isnan(score.ari)
    else:
        assert score.ari == pytest.approx(ari, abs=5e-4)


# -- each family's structure, counted another way ---------------------------------------------
@pytest.mark.parametrize("n", [2, 3, 4])
def test_hanoi_counts(n):
    f = towers_of_hanoi(n)
    assert len(f.G) == 3 ** n
    # 3 legal moves per state, 2 where all discs are on one peg; every move once
    assert f.G.number_of_edges() == n_transitions(f.G) == 3 * 3 ** n - 3
    assert [len(level) for level in f.levels] == [3 ** k for k in range(1, n)]
    assert nx.number_of_selfloops(f.G) == 0
    for k, level in enumerate(f.levels, start=1):
        # neighbouring clusters: one move each way; contracted, they are the Hanoi graph
        # of k discs, which has 3 (3^k - 1) / 2 edges
        pairs = Counter(frozenset(e) for e in crossing_edges(f.G, level))
        assert set(pairs.values()) == {2}
        assert len(pairs) == 3 * (3 ** k - 1) // 2
    assert (0,) * n in f.G and f.G.out_degree((0,) * n) == 2


def test_hanoi_moves_are_legal():
    f = towers_of_hanoi(3)
    for s, t, counts in f.G.edges(data="action_counts"):
        ((i, j),) = counts
        moved = [k for k in range(3) if s[k] != t[k]]
        assert len(moved) == 1 and s[moved[0]] == i and t[moved[0]] == j
        k = moved[0]  # no smaller disc (larger index) on the source or the target peg
        assert all(s[m] not in (i, j) for m in range(k + 1, 3))


def test_rooms_counts():
    n_rows, n_cols, side = 2, 3, 5
    f = rooms_with_doors(n_rows, n_cols, side)
    n_doors = n_rows * (n_cols - 1) + n_cols * (n_rows - 1)
    assert len(f.G) == n_rows * n_cols * side ** 2 + n_doors
    assert n_transitions(f.G) == 4 * len(f.G)
    (rooms,) = f.levels
    assert len(rooms) == n_rows * n_cols
    assert len(crossing_edges(f.G, rooms)) == 2 * n_doors  # door cell <-> the next room


def _door_owners(n_rows, n_cols):
    """The room that owns each door: the one above (horizontal walls) or left."""
    for i in range(n_rows):
        for j in range(n_cols):
            if i + 1 < n_rows:
                yield (i, j)
            if j + 1 < n_cols:
                yield (i, j)


def test_rooms_are_the_cells_between_walls_doors_above_or_left():
    side, step = 5, 6
    f = rooms_with_doors(2, 3, side)
    width = 3 * step - 1
    room = {}
    for s in f.G:
        r, c = divmod(s, width)
        if r % step == side:  # a door in a horizontal wall: the room above
            r -= 1
        elif c % step == side:  # a door in a vertical wall: the room on the left
            c -= 1
        room[s] = (r // step, c // step)
    expected = {frozenset(v for v in room if room[v] == k) for k in set(room.values())}
    assert set(f.levels[0]) == expected
    owners = Counter(_door_owners(2, 3))
    assert sorted(map(len, f.levels[0])) == sorted(25 + owners[i, j] for i in range(2) for j in range(3))


def test_wings_counts():
    n_wings, side, corridor = 3, 5, 3
    f = hierarchical_rooms(n_wings, 2, 2, side=side, corridor=corridor)
    wing = rooms_with_doors(2, 2, side)
    assert len(f.G) == n_wings * len(wing.G) + (n_wings - 1) * corridor
    wings, rooms = f.levels
    assert len(wings) == n_wings and len(rooms) == 4 * n_wings
    assert len(crossing_edges(f.G, wings)) == 2 * (n_wings - 1)  # one corridor each
    assert len(crossing_edges(f.G, rooms)) == 2 * (n_wings * 4 + n_wings - 1)


def test_open_grid_and_torus_have_no_structure():
    f = open_grid(10, 7)
    assert len(f.G) == 70 and f.structured is False and f.levels == []
    bumps = sum(sum(f.G.edges[v, v]["action_counts"].values()) for v, _ in nx.selfloop_edges(f.G))
    assert bumps == 2 * 10 + 2 * 7  # one per border cell side, two in each corner
    assert all(c == {a: 1 for a in range(4)} for _, c in f.G.nodes(data="action_counts"))
    short, long = torus_walk(20, 300, seed=0), torus_walk(20, 30000, seed=0)
    assert n_transitions(short.G) == 300 and len(short.G) < 400 == len(long.G)
    assert nx.number_of_selfloops(long.G) == 0  # no border on a torus
    assert long.G.out_degree(0) == 4


def test_ring_of_cliques_slip_zero_is_the_networkx_graph():
    f = ring_of_cliques(5, 4, slip=0.0, tries=2, seed=0)
    base = nx.ring_of_cliques(5, 4)
    assert set(f.G.edges) == {(u, v) for e in base.edges for u, v in (e, e[::-1])}
    assert all(set(c.values()) == {2} for _, c in f.G.nodes(data="action_counts"))
    assert f.levels == [[frozenset(range(4 * i, 4 * i + 4)) for i in range(5)]]


def test_ring_of_cliques_slip_gives_several_outcomes():
    f = ring_of_cliques(5, 4, slip=0.5, tries=8, seed=0)
    outcomes = Counter()
    for s, _, counts in f.G.edges(data="action_counts"):
        for a in counts:
            outcomes[s, a] += 1
    assert max(outcomes.values()) > 1


def test_planted_partition_walk_counts():
    f = planted_partition_walk(3, 20, n_steps=5000, seed=1)
    assert n_transitions(f.G) == 5000 and f.G.graph["actions"] == {"step"}
    assert [len(level) for level in f.levels] == [3]
    assert f.levels[0] == [frozenset(v for v in range(20 * i, 20 * i + 20) if v in f.G)
                           for i in range(3)]
    with pytest.raises(ParameterError, match="no connected graph"):
        planted_partition_walk(4, 5, p_in=0.0, p_out=0.0, seed=0)


def test_cluster_grid_walk_moves_are_local():
    f = cluster_grid_walk(10, 3, 0.0, 3000, seed=2)
    assert n_transitions(f.G) == 3000 and len(f.levels[0]) == 3
    for s, t in f.G.edges:
        (x, y), (x2, y2) = divmod(s, 10), divmod(t, 10)
        assert abs(x - x2) + abs(y - y2) <= 1  # chi = 0: a grid move or a bump
    noisy = cluster_grid_walk(10, 3, 0.8, 3000, seed=2)
    assert any(abs(s // 10 - t // 10) + abs(s % 10 - t % 10) == 2 for s, t in noisy.G.edges)


def test_four_room_walk_follows_the_maze(families):
    f = families["four-room"]
    maze = FourRoomMaze()
    assert len(f.G) == maze.n_states == 488
    assert sorted(map(len, f.levels[0])) == sorted(map(len, maze.ground_truth))
    for s, t, counts in f.G.edges(data="action_counts"):
        assert all(maze.next_state[s, a] == t for a in counts)


@pytest.mark.parametrize("map_name", sorted(FROZEN_LAKE_MAPS))
@pytest.mark.parametrize("slippery", [True, False])
def test_frozen_lake_terminal_cells(map_name, slippery):
    f = frozen_lake(map_name, slippery=slippery)
    cells = "".join(FROZEN_LAKE_MAPS[map_name])
    assert len(f.G) == len(cells) and f.structured is None and f.levels == []
    for s, ch in enumerate(cells):
        counts = f.G.nodes[s]["action_counts"]
        if ch in "HG":
            assert counts == {} and f.G.out_degree(s) == 0
        else:
            assert counts == {a: 3 if slippery else 1 for a in range(4)}


@pytest.mark.parametrize("make, kwargs", [
    (towers_of_hanoi, {"n_discs": 1}),
    (rooms_with_doors, {"side": 0}),
    (hierarchical_rooms, {"n_wings": 1}),
    (open_grid, {"n_rows": 2.5}),
    (torus_walk, {"n_steps": 0}),
    (ring_of_cliques, {"slip": 1.5}),
    (planted_partition_walk, {"p_in": -0.1}),
    (frozen_lake, {"map_name": "9x9"}),
])
def test_bad_arguments_name_themselves(make, kwargs):
    (arg,) = kwargs
    with pytest.raises(ParameterError, match=arg):
        make(**kwargs)


# -- scores ----------------------------------------------------------------------------------
def test_score_partition_takes_the_best_level():
    f = towers_of_hanoi(4)
    for i, level in enumerate(f.levels):
        s = score_partition(f, level)
        assert (s.ari, s.level, s.precision, s.recall, s.target_met) == (1.0, i, 1.0, 1.0, True)
    one = score_partition(f, [set(f.G)])
    assert one.ari == 0.0 and one.recall == 0.0 and math.isnan(one.precision)
    assert one.level == 0 and one.target_met is False


def test_score_partition_structureless_target_is_at_most_two_clusters():
    f = open_grid(6)
    nodes = sorted(f.G)
    assert score_partition(f, [nodes[:10], nodes[10:]]).target_met is True
    assert score_partition(f, [nodes[:10], nodes[10:20], nodes[20:]]).target_met is False
    assert score_partition(frozen_lake("4x4"), [set(range(16))]).target_met is None


def test_score_boundary_states_picks_the_level_that_fits():
    f = hierarchical_rooms(2, 2, 2, side=5, corridor=3)
    wings, rooms = f.levels
    corridor = set().union(*ox.bottlenecks(f.G, wings).values())
    doors = set().union(*ox.bottlenecks(f.G, rooms).values())
    assert score_boundary_states(f, corridor)[2:5] == (0, 1.0, 1.0)
    assert score_boundary_states(f, doors)[2:5] == (1, 1.0, 1.0)
    nothing = score_boundary_states(f, [])
    assert math.isnan(nothing.precision) and nothing.recall == 0.0


def test_positions_are_grid_cells():
    f = rooms_with_doors(1, 2, 3)
    assert f.positions[0] == (0, 0) and f.positions[1 * 7 + 3] == (3, -1)
    assert np.allclose(towers_of_hanoi(2).positions[(2, 2)], (0.5 * 3, math.sqrt(3) / 2 * 3))
