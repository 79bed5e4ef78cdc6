"""Skill discovery strategies: the interface, skill identity, each strategy on a short run."""
import numpy as np
import pytest

import ogahc_nx as ox
from ogahc_nx.agents import (
    STRATEGIES,
    LGPDiscovery,
    NoDiscovery,
    OfflineClustering,
    OGAHCDiscovery,
    SkillDiscovery,
    SkillLibrary,
    make_discovery,
    run_multitask,
)


def corridor(n):
    return [(s, d, s + d) for s in range(n) for d in (-1, 1) if 0 <= s + d < n]


def test_library_keys_are_stable_and_never_disappear():
    G = ox.transition_graph(corridor(8))
    lib = SkillLibrary(terminal_skills=True)
    assert lib.update(G, [set(range(4)), set(range(4, 8))], terminal_states=[7])
    first = dict(lib.skills)
    assert list(first) == [("bottleneck", 0), ("terminal", 7, 1)]
    # the same partition again: nothing changes, the objects are kept
    assert not lib.update(G, [set(range(4)), set(range(4, 8))], terminal_states=[7])
    assert all(lib.skills[k] is first[k] for k in first)
    # the right cluster splits: door 3-4 keeps its key, a door 5-6 appears, the terminal
    # skill of state 7 now comes from the cluster {6, 7} and keeps its key (overlap)
    assert lib.update(G, [set(range(4)), {4, 5}, {6, 7}], terminal_states=[7])
    assert sorted(lib.skills[("bottleneck", 0)].target) == [3, 4]
    assert [sorted(p.target) for k, p in lib.skills.items() if p.kind == "bottleneck"] == [[3, 4], [5, 6]]
    assert sorted(lib.skills[("terminal", 7, 1)].region) == [5, 6, 7]
    # a partition without that door: its skill stays with the last prototype
    assert lib.update(G, [set(range(6)), {6, 7}], terminal_states=[7])
    assert sorted(lib.skills[("bottleneck", 0)].target) == [3, 4]
    assert len(lib.skills) == 3


def test_none_and_factory():
    assert STRATEGIES == ("none", "predefined", "ogahc", "offline", "lgp")
    d = make_discovery("none")
    assert isinstance(d, NoDiscovery) and isinstance(d, SkillDiscovery)
    assert d.observe(0, 0, 1, False) is False and d.skills == {} and d.n_steps == 1
    assert make_discovery(d) is d
    with pytest.raises(ValueError, match="takes no params"):
        make_discovery("none", {"rho": 1})
    with pytest.raises(ValueError, match="needs graph= and partition="):
        make_discovery("predefined")
    with pytest.raises(ValueError, match="rho"):
        make_discovery("ogahc", {"rho": -1})
    with pytest.raises(ValueError, match="every"):
        make_discovery("ogahc", {"every": 0})
    with pytest.raises(ValueError, match="not both"):
        make_discovery("offline", {"psi": 10.0, "n_clusters": 4})
    with pytest.raises(ValueError, match="criterion"):
        make_discovery("offline", {"criterion": "betweenness"})
    with pytest.raises(ValueError, match="t_o"):
        make_discovery("lgp", {"t_o": 0})


def two_room_walk(n, seed):
    """A random walk in two 4x4 rooms (states 0-15 and 16-31) joined by one door 7-16.

    Four moves (-1, +1, -4, +4); a move into a wall stays (a self-loop), so every action
    gets tried everywhere. The door is the +1 move of state 7 and the -1 move of 16.
    """
    rng = np.random.default_rng(seed)

    def step(s, a):
        base, cell = (0, s) if s < 16 else (16, s - 16)
        r, c = divmod(cell, 4)
        if (s, a) == (7, 1):
            return 16
        if (s, a) == (16, -1):
            return 7
        if a in (-1, 1) and 0 <= c + a < 4:
            return s + a
        if a in (-4, 4) and 0 <= r + a // 4 < 4:
            return s + a
        return s

    s, out = 0, []
    for _ in range(n):
        a = (-1, 1, -4, 4)[rng.integers(4)]
        t = step(s, a)
        out.append((s, a, t))
        s = t
    return out


def test_ogahc_reclusters_on_schedule_and_skips_unchanged_graphs():
    d = OGAHCDiscovery(rho=1, every=100)
    changes = [d.observe(s, a, t, False) for s, a, t in two_room_walk(3000, 0)]
    assert any(changes) and d.skills
    assert d.n_reclusterings <= 3000 // 100
    # every (s, a, s') seen, all N(s, a) >= rho: the graph no longer changes
    before = d.n_reclusterings
    for s, a, t in two_room_walk(2000, 0):
        d.observe(s, a, t, False)
    assert d.n_reclusterings == before
    assert len(d.partition) >= 2
    assert d.events[-1][1] == len(d.skills)


def test_offline_clusters_once_after_m_quiet_steps():
    d = OfflineClustering(m=500, criterion="m", psi=5.0)
    walk = two_room_walk(4000, 1)
    for i, (s, a, t) in enumerate(walk):
        if d.observe(s, a, t, False):
            at = i + 1
    assert d.clustered_at == at and d.graph is not None
    assert len(d.events) == 1 and d.skills
    skills = dict(d.skills)
    d.observe(0, 1, 1, True)
    assert d.skills == skills


def test_lgp_strategy_makes_subgoal_skills():
    d = LGPDiscovery(t_o=2, h=400, update_frequency=100, l_o=10)
    for s, a, t in two_room_walk(3000, 2):
        d.observe(s, a, t, False)
    assert d.skills
    for (kind, g), p in d.skills.items():
        assert kind == "subgoal" and p.target == {g} and g not in p.initiation_set
        assert p.region == p.initiation_set | {g}
        assert p.termination(g) == 1.0 and p.pseudo_reward(g, 0, -1.0, g) == -1.0


def _walk_ending_in(goal, n, seed):
    """The two-room walk with ``done`` whenever it reaches ``goal`` (episodes chained)."""
    return [(s, a, t, t == goal) for s, a, t in two_room_walk(n, seed)]


def test_lgp_terminal_skills_are_off_by_default():
    d = LGPDiscovery(t_o=2, h=400, update_frequency=100, l_o=10)
    for s, a, t, done in _walk_ending_in(20, 3000, 2):
        d.observe(s, a, t, done)
    assert d.skills and all(kind == "subgoal" for kind, *_ in d.skills)


def test_lgp_terminal_skills_off_is_the_default_and_on_adds_skills_to_a_run():
    a = run_multitask("lgp", {"t_o": 1}, seed=3, n_episodes=8)
    b = run_multitask("lgp", {"t_o": 1, "terminal_skills": False}, seed=3, n_episodes=8)
    np.testing.assert_array_equal(a["episode_rewards"], b["episode_rewards"])
    c = run_multitask("lgp", {"t_o": 1, "terminal_skills": True}, seed=3, n_episodes=8)
    assert len(a["subgoals"]) == a["n_skills"][-1]
    assert c["n_skills"][-1] > len(c["subgoals"])  # subgoal skills plus terminal-state skills


@pytest.mark.parametrize(
    "strategy, params, n_episodes",
    [("ogahc", {"rho": 1}, 12), ("offline", {"m": 2000}, 25), ("lgp", {"t_o": 1}, 12), ("predefined", {}, 2)],
)
def test_each_strategy_produces_skills_on_a_short_run(strategy, params, n_episodes):
    r = run_multitask(strategy, params, seed=0, n_episodes=n_episodes)
    assert r["strategy"] == strategy
    assert r["n_skills"][-1] > 0 and r["skill_events"]
    assert np.all(np.diff(r["n_skills"]) >= 0)  # skills never disappear


@pytest.mark.parametrize("strategy, params", [("ogahc", {"rho": 2}), ("lgp", {"t_o": 1})])
def test_discovery_runs_are_deterministic(strategy, params):
    a = run_multitask(strategy, params, seed=5, n_episodes=6)
    b = run_multitask(strategy, params, seed=5, n_episodes=6)
    np.testing.assert_array_equal(a["episode_rewards"], b["episode_rewards"])
    assert a["skill_events"] == b["skill_events"]
