"""The automatic stop (psi="auto"): the door-ratio rule against its literal definition."""
import math
import random

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import ogahc_nx as ox
from ogahc_nx.stopping import choose_stop, door_ratio_profile
from reference import grid_rooms, literal_door_ratios, random_transitions

MOVES = [(-1, 0), (1, 0), (0, -1), (0, 1)]


def grid(cells):
    """Every move of every cell tried once; a move into a wall stays."""
    T = [((r, c), a, (r + dr, c + dc) if (r + dr, c + dc) in cells else (r, c))
         for (r, c) in cells for a, (dr, dc) in enumerate(MOVES)]
    return ox.transition_graph(T)


def open_grid(n):
    return grid({(r, c) for r in range(n) for c in range(n)})


def rooms(n_rooms, side):
    """Rooms of side x side cells in a row, walls of one cell, one-cell doors."""
    cells, truth = set(), []
    for k in range(n_rooms):
        room = {(r, k * (side + 1) + c) for r in range(side) for c in range(side)}
        cells |= room
        truth.append(room)
        if k:
            cells.add((side // 2, k * (side + 1) - 1))
            truth[k].add((side // 2, k * (side + 1) - 1))
    return grid(cells), [frozenset(t) for t in truth]


def random_graph(seed, n_states):
    rng = np.random.default_rng(seed)
    return ox.transition_graph(random_transitions(rng, n_states))


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10**6), n=st.integers(2, 14), criterion=st.sampled_from(["ncut", "m"]))
def test_door_ratios_match_their_literal_definition(seed, n, criterion):
    G = random_graph(seed, n)
    agg = ox.Agglomeration(G, criterion=criterion)
    agg.run()
    fast = door_ratio_profile(agg).door_ratio
    np.testing.assert_allclose(fast, literal_door_ratios(G, agg, criterion=criterion),
                               rtol=1e-9, atol=1e-12)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10**6), n=st.integers(2, 30))
def test_merge_masses_are_the_masses_across_each_merge(seed, n):
    G = random_graph(seed, n)
    agg = ox.Agglomeration(G)
    agg.run()
    for m, (c_ab, c_ba) in zip(agg.merges, agg.merge_masses()):
        A, B = agg.members(m.first), agg.members(m.second)
        assert math.isclose(c_ab, ox.connectivity_mass(G, A, B), rel_tol=1e-12, abs_tol=1e-12)
        assert math.isclose(c_ba, ox.connectivity_mass(G, B, A), rel_tol=1e-12, abs_tol=1e-12)


def test_merge_masses_equal_bit_for_bit_in_both_engines():
    pytest.importorskip("numba")
    G, _ = rooms(3, 6)
    py, nb = ox.Agglomeration(G), ox.Agglomeration(G)
    py.run(engine="python")
    nb.run(engine="numba")
    assert py.merge_masses().tobytes() == nb.merge_masses().tobytes()
    assert py.run(psi="auto") == nb.run(psi="auto")


@pytest.mark.parametrize("n", [5, 10, 20, 40])
def test_an_open_grid_of_any_size_is_one_cluster(n):
    G = open_grid(n)
    agg = ox.Agglomeration(G)
    assert agg.run(psi="auto") == [frozenset(G)]
    assert not agg.stop_.found
    # while the paper's fixed psi splits the large ones
    if n >= 30:
        assert len(ox.agglomerative_clustering(G, psi=-0.075)) > 1


def test_a_long_random_walk_on_a_torus_is_one_cluster():
    rng = np.random.default_rng(0)
    s, T = (0, 0), []
    for a in rng.integers(0, 4, 20_000).tolist():
        t = ((s[0] + MOVES[a][0]) % 25, (s[1] + MOVES[a][1]) % 25)
        T.append((s, a, t))
        s = t
    assert len(ox.agglomerative_clustering(ox.transition_graph(T), psi="auto")) == 1


@pytest.mark.parametrize("n_rooms, side", [(2, 5), (3, 10), (4, 20)])
def test_rooms_joined_by_doors_are_found_at_any_size(n_rooms, side):
    G, truth = rooms(n_rooms, side)
    agg = ox.Agglomeration(G)
    P = agg.run(psi="auto")
    assert len(P) == n_rooms
    assert ox.adjusted_rand_index(P, truth) > 0.9
    assert agg.stop_.found and agg.stop_.door_ratio < 0.2


def test_the_cluster_grid_mdp_of_the_paper():
    mdp = ox.envs.ClusterGridMDP(size=20, n_clusters=7, seed=0)
    T = mdp.decode_transitions(ox.envs.sample_trajectory(mdp, 30_000, seed=0))
    P = ox.agglomerative_clustering(ox.transition_graph(T), psi="auto")
    assert ox.adjusted_rand_index(P, mdp.ground_truth) > 0.9


def test_the_choice_records_a_psi_that_reproduces_it():
    G, _ = rooms(3, 6)
    agg = ox.Agglomeration(G)
    P = agg.run(psi="auto")
    choice = agg.stop_
    assert choice.n_merges is not None and choice.psi_range is not None
    lo, hi = choice.psi_range
    for psi in (lo, (lo + hi) / 2):
        assert ox.agglomerative_clustering(G, psi=psi) == P
    assert ox.agglomerative_clustering(G, n_clusters=choice.n_clusters) == P
    assert agg.partition_at(choice.n_merges) == P
    for c in choice.candidates(10):  # the psi offered for a level gives that level
        if c["psi"] is not None:
            assert len(ox.agglomerative_clustering(G, psi=c["psi"])) == c["n_clusters"]
    d = choice.to_dict()
    assert d["n_clusters"] == 3 and d["candidates"][0]["n_clusters"] == 3
    assert "3 clusters" in choice.describe()


def test_auto_does_not_depend_on_insertion_order():
    G, _ = rooms(3, 5)
    H = nx.DiGraph()
    H.graph.update(G.graph)
    H.add_nodes_from(reversed(list(G.nodes(data=True))))
    H.add_edges_from(reversed(list(G.edges(data=True))))
    assert ox.agglomerative_clustering(G, psi="auto") == ox.agglomerative_clustering(H, psi="auto")


def test_each_component_is_cut_on_its_own():
    A, truth_a = rooms(2, 6)
    B = open_grid(8)
    G = nx.union(A, nx.relabel_nodes(B, {v: ("b",) + v for v in B}))
    G.graph.update(A.graph)
    P = ox.agglomerative_clustering(G, psi="auto")
    assert len(P) == 3  # the two rooms, and the open grid whole
    assert frozenset(("b",) + v for v in B) in P


def test_auto_takes_no_n_clusters_and_no_other_string():
    G, _ = rooms(2, 4)
    with pytest.raises(ValueError, match="exactly one of psi"):
        ox.agglomerative_clustering(G, psi="auto", n_clusters=2)
    with pytest.raises(TypeError, match="real number or 'auto'"):
        ox.agglomerative_clustering(G, psi="automatic")


def test_ogahc_auto_keeps_every_earlier_bottleneck():
    G, truth = rooms(3, 6)
    T = [(u, a, v) for u, v, d in G.edges(data=True) for a in d["action_counts"]]
    clusterer = ox.OGAHC(psi="auto", rho=0)
    rng = random.Random(0)
    previous = None
    for _ in range(6):
        P = clusterer.update(rng.sample(T, len(T) // 3))
        assert clusterer.stop_ is not None
        if previous:
            for c in P:  # never merges states of two earlier clusters
                assert sum(1 for p in previous if c & p) <= 1
        previous = P


def test_a_graph_without_merges():
    G = ox.transition_graph([(0, 0, 0)])
    agg = ox.Agglomeration(G)
    assert agg.run(psi="auto") == [frozenset({0})]
    assert agg.stop_.n_clusters == 1 and not agg.stop_.found


SMALL_FAMILIES = [
    ("towers_of_hanoi", {"n_discs": 3}),
    ("towers_of_hanoi", {"n_discs": 4}),
    ("rooms_with_doors", {"n_rows": 2, "n_cols": 2, "side": 6}),
    ("hierarchical_rooms", {"n_wings": 2, "n_rows": 2, "n_cols": 2, "side": 5}),
    ("open_grid", {"n_rows": 10}),
    ("open_grid", {"n_rows": 25}),
    ("torus_walk", {"side": 10, "n_steps": 1000, "seed": 0}),
    ("ring_of_cliques", {"n_cliques": 6, "clique_size": 8, "seed": 0}),
    ("planted_partition_walk", {"n_blocks": 4, "block_size": 25, "seed": 0}),
    ("cluster_grid_walk", {"chi": 0.0, "seed": 0}),
    ("cluster_grid_walk", {"chi": 0.2, "seed": 0}),
    ("four_room_walk", {"n_steps": 30000, "seed": 0}),
]


@pytest.mark.parametrize("name, kwargs", SMALL_FAMILIES,
                         ids=[f"{n}-{'-'.join(map(str, k.values()))}" for n, k in SMALL_FAMILIES])
def test_auto_meets_its_target_on_each_family(name, kwargs):
    from ogahc_nx.envs import family_scores

    family = getattr(ox.envs, name)(**kwargs)
    score = family_scores.score_partition(family, ox.agglomerative_clustering(family.G, psi="auto"))
    assert score.target_met, score  # ARI >= 0.9 at a level, or at most 2 clusters
