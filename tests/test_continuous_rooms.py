"""A continuous-state maze (four rooms joined by doorways, continuous moves): the default
pipeline — a grid or k-means abstraction, self-loops dropped, one action label — gives
back the rooms."""
import functools

import numpy as np
import pytest

import ogahc_nx as ox
from ogahc_nx.abstractions import abstract_transitions
from ogahc_nx.envs import ContinuousRooms


@functools.lru_cache(maxsize=None)  # the same walk serves several tests; they only read it
def rooms_walk(n=60_000, seed=0, step=0.01):
    rooms = ContinuousRooms(step=step)
    ep = rooms.random_walk(n, repeat=5, seed=seed)
    obs, acts = ep["observations"], ep["actions"]
    return rooms, ep, [(obs[t], acts[t], obs[t + 1]) for t in range(n)]


def true_rooms(rooms, G, abstraction):
    truth = [set() for _ in range(4)]
    for s in G:
        truth[int(rooms.room(abstraction.center(s))[0])].add(s)
    return [t for t in truth if t]


def test_moves_respect_the_walls():
    rooms = ContinuousRooms(step=0.02)
    ep = rooms.random_walk(20_000, seed=3)
    r = rooms.room(ep["observations"])
    crossing = np.flatnonzero(r[1:] != r[:-1])
    assert len(crossing) > 10
    for t in crossing:  # every change of room goes through a doorway
        a, b = ep["observations"][t], ep["observations"][t + 1]
        mid = (a + b) / 2
        d = 0 if (a[0] - 0.5) * (b[0] - 0.5) <= 0 else 1
        assert any(lo < mid[1 - d] < hi for lo, hi in rooms.doors)
    assert ((ep["observations"] >= 0) & (ep["observations"] < 1)).all()


@pytest.mark.parametrize("seed", [0, 1])
def test_grid_abstraction_recovers_the_rooms(seed):
    rooms, _, raw = rooms_walk(seed=seed)
    grid = ox.GridAbstraction(0.05)
    G = ox.transition_graph(abstract_transitions(raw, abstraction=grid))
    P = ox.agglomerative_clustering(G, psi=-0.075)
    assert len(P) == 4
    assert ox.accordance(P, true_rooms(rooms, G, grid)) >= 0.97


def test_kmeans_abstraction_recovers_the_rooms():
    rooms, _, raw = rooms_walk(n=40_000, seed=1)
    km = ox.KMeansAbstraction(400, seed=0)
    G = ox.transition_graph(abstract_transitions(raw, abstraction=km))
    P = ox.agglomerative_clustering(G, psi=-0.075)
    assert len(P) == 4
    assert ox.accordance(P, true_rooms(rooms, G, km)) >= 0.97


def test_cells_that_straddle_a_wall_glue_the_rooms():
    """Why the docs say: align cells with the walls, or make them smaller than a wall."""
    rooms, _, raw = rooms_walk(seed=0)
    grid = ox.GridAbstraction(0.05, origin=0.025)  # cells [0.475, 0.525) hold the whole wall
    G = ox.transition_graph(abstract_transitions(raw, abstraction=grid))
    assert len(ox.agglomerative_clustering(G, psi=-0.075)) < 4


def test_keeping_self_loops_of_large_cells_stops_the_merging():
    """The measured example of the docs: cells of 5 steps, self-loops kept -> many clusters."""
    rooms, _, raw = rooms_walk(seed=0)
    grid = ox.GridAbstraction(0.05)
    kept = ox.transition_graph(abstract_transitions(raw, abstraction=grid, self_loops="keep"))
    assert len(ox.agglomerative_clustering(kept, psi=-0.075)) > 8


def test_the_default_pipeline_from_episodes_recovers_the_rooms():
    from ogahc_nx.analysis import analyse_transitions

    rooms, episode, _ = rooms_walk(seed=3)
    grid = ox.GridAbstraction(0.05)
    G = ox.from_episodes([episode], abstraction=grid)  # self-loops dropped, one action label
    assert G.graph["actions"] == {0} and not any(s == t for s, t in G.edges)
    result = analyse_transitions(G, betweenness_k=0)  # N-cut, off-policy, psi -0.075
    assert len(result.partition) == 4
    assert ox.accordance(result.partition, true_rooms(rooms, G, grid)) >= 0.97
    # every boundary state lies next to a doorway
    for s in result.boundary_states:
        x, y = grid.center(s)
        near_wall = abs(x - 0.5) < 0.1 or abs(y - 0.5) < 0.1
        assert near_wall
