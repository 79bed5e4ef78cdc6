"""Tests of ogahc_nx.analysis.frozenlake_log: the Q-learning log shipped with the package.

That the shipped file is what :func:`write_frozenlake_log` writes is the module's doctest.
"""
import gzip
import os

import ogahc_nx as ox
from ogahc_nx.analysis.frozenlake_log import (
    FROZENLAKE_AGENT,
    FROZENLAKE_COLUMNS,
    frozenlake_log_path,
    frozenlake_map,
    read_frozenlake_log,
)


def _counts(G):
    return sorted(G.edges(data="action_counts")), sorted(G.nodes(data="action_counts"))


def test_the_loader_gives_the_graph_of_the_generic_reader():
    G = read_frozenlake_log()
    H = ox.read_transitions(frozenlake_log_path(), **FROZENLAKE_COLUMNS)
    assert _counts(G) == _counts(H)
    with gzip.open(frozenlake_log_path(), "rt") as f:
        n_rows = sum(1 for _ in f) - 1
    assert sum(sum(c.values()) for _, c in G.nodes(data="action_counts")) == n_rows


def test_terminal_states_are_the_holes_and_the_goal_of_the_map():
    G = read_frozenlake_log()
    lake = frozenlake_map()
    ends = {(r, c) for r, row in enumerate(lake) for c, ch in enumerate(row) if ch in "HG"}
    assert G.graph["terminal_states"] == ends
    assert all(G.out_degree(s) == 0 for s in ends)  # an episode ends there
    assert set(G) <= {(r, c) for r in range(8) for c in range(8)}


def test_episodes_keeps_the_first_episodes_only():
    early = read_frozenlake_log(episodes=10)
    with gzip.open(frozenlake_log_path(), "rt") as f:
        next(f)
        n_rows = sum(1 for line in f if int(line.split(",", 1)[0]) < 10)
    assert sum(sum(c.values()) for _, c in early.nodes(data="action_counts")) == n_rows
    assert 0 < n_rows < 2000
    assert len(early) < len(read_frozenlake_log())


def test_the_file_is_small_and_holds_every_episode_of_the_run():
    assert os.path.getsize(frozenlake_log_path()) < 300_000
    with gzip.open(frozenlake_log_path(), "rt") as f:
        next(f)
        episodes = {int(line.split(",", 1)[0]) for line in f}
    assert episodes == set(range(FROZENLAKE_AGENT["episodes"]))
