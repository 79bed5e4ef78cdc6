"""Tests of ogahc_nx.absorbing: terminal states left out of the clustering and attached afterwards."""
import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import ogahc_nx as ox
from reference import random_transitions


def attach_reference(G, partition, states):
    """Plain transcription: count the transitions into t from each (original) cluster."""
    original = [set(c) for c in partition]
    clusters = [set(c) for c in partition]
    extra = []
    for t in sorted(states):
        if any(t in c for c in clusters):
            continue
        counts = []
        for c in original:
            counts.append(sum(sum(G.edges[u, t]["action_counts"].values())
                              for u in c if G.has_edge(u, t)))
        if not counts or max(counts) == 0:
            extra.append(frozenset({t}))
        else:
            clusters[counts.index(max(counts))].add(t)
    return [frozenset(c) for c in clusters] + extra


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10_000), n_terminal=st.integers(1, 5))
def test_attach_states_matches_the_reference(seed, n_terminal):
    rng = np.random.default_rng(seed)
    G = ox.transition_graph(random_transitions(rng, 15))
    terminal = set(rng.choice(sorted(G), size=min(n_terminal, len(G) - 1), replace=False).tolist())
    rest = G.subgraph(set(G) - terminal).copy()
    partition = ox.agglomerative_clustering(rest, n_clusters=3)
    assert ox.attach_states(G, partition, terminal) == attach_reference(G, partition, terminal)


def test_unknown_state_and_bad_option():
    G = ox.transition_graph([(0, 0, 1)])
    with pytest.raises(ValueError, match="state 7 is not in the graph"):
        ox.attach_states(G, [{0}], {7})
    with pytest.raises(ValueError, match="terminal must be one of"):
        ox.cluster_with_terminal_states(G, {1}, terminal="drop", n_clusters=1)
    with pytest.raises(ValueError, match="every state is terminal"):
        ox.cluster_with_terminal_states(G, {0, 1}, n_clusters=1)


gym = pytest.importorskip("gymnasium")

# 8x8 FrozenLake with a wall of holes in column 4 and one gap in row 3
WALL = ["SFFFHFFF", "FFFFHFFF", "FFFFHFFF", "FFFFFFFF",
        "FFFFHFFF", "FFFFHFFF", "FFFFHFFF", "FFFFHFFG"]


def record_lake(desc=None, steps=20_000, seed=0):
    from ogahc_nx.recorder import TransitionRecorder

    kwargs = {"desc": desc} if desc else {"map_name": "8x8"}
    env = TransitionRecorder(gym.make("FrozenLake-v1", is_slippery=False, **kwargs))
    env.action_space.seed(seed)
    env.reset(seed=seed)
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    letters = np.asarray(env.unwrapped.desc).astype(str).ravel()
    return env, {i for i, c in enumerate(letters) if c in "HG"}


def test_frozenlake_8x8_wall_is_split_at_the_gap_once_holes_are_attached():
    env, truth = record_lake(WALL)
    G = env.graph
    assert env.terminal_states == truth & set(G)
    glued = ox.cluster_with_terminal_states(G, env.terminal_states, terminal="cluster", psi=-0.075)
    assert len(glued) == 1  # the holes join the two halves
    P = ox.cluster_with_terminal_states(G, env.terminal_states, psi=-0.075)
    halves = [{s for s in G if s % 8 < 4 and s not in truth}, {s for s in G if s % 8 > 4 and s not in truth}]
    assert len(P) == 2
    assert sorted(sorted(c - truth) for c in P) == sorted(
        sorted(h | ({28} if 0 in h else set())) for h in halves)  # the gap (3, 4) joins the left half
    # every hole went to the side it is entered from most often
    assert ox.attach_states(G, [c - truth for c in P], truth & set(G)) == P


def test_frozenlake_8x8_terminal_states_never_glue_clusters():
    env, truth = record_lake()
    G = env.graph
    moves = G.subgraph(set(G) - truth).to_undirected()
    for how, n in (("attach", 4), ("separate", 4)):
        P = ox.cluster_with_terminal_states(G, env.terminal_states, terminal=how, n_clusters=n)
        assert set().union(*P) == set(G)
        for c in P:
            rest = c - truth
            if rest:
                assert nx.is_connected(moves.subgraph(rest))
        if how == "separate":
            assert sum(1 for c in P if c <= truth) == len(truth & set(G))
        else:
            assert all(c - truth for c in P)
