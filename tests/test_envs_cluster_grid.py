import itertools
import subprocess
import sys

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ogahc_nx as ox
from ogahc_nx.envs import ClusterGridMDP, epsilon_schedule, sample_trajectory
from ogahc_nx.envs.generators import GRID_ACTIONS, cluster_grid

try:
    import gymnasium
except ImportError:  # the gym extra is optional
    gymnasium = None

needs_gym = pytest.mark.skipif(gymnasium is None, reason="needs the gym extra")


def _expected_tensor(mdp):
    """P[s, a, s'] straight from the definition of Section 4."""
    size, chi, Gc = mdp.size, mdp.chi, mdp.connectivity_graph
    S = size * size
    P = np.zeros((S, 4, S))
    for (x, y), (a, (dx, dy)) in itertools.product(itertools.product(range(size), repeat=2), enumerate(GRID_ACTIONS)):
        s = x * size + y
        target = (x + dx, y + dy)
        d = target if Gc.has_edge((x, y), target) else (x, y)
        for ox_, oy in itertools.product((-1, 0, 1), repeat=2):
            c = (x + ox_, y + oy)
            p = 1 - 8 * chi / 9 if c == d else chi / 9
            if 0 <= c[0] < size and 0 <= c[1] < size:
                P[s, a, c[0] * size + c[1]] += p
            elif mdp.border == "stay":
                P[s, a, s] += p
        P[s, a] /= P[s, a].sum()  # a no-op for "stay"
    return P


@settings(max_examples=15, deadline=None)
@given(
    st.integers(2, 6),
    st.integers(1, 4),
    st.sampled_from([0.0, 0.05, 0.5, 1.0]),
    st.sampled_from(["stay", "renormalize"]),
    st.integers(0, 10**6),
)
def test_transition_model_matches_definition(size, k, chi, border, seed):
    mdp = ClusterGridMDP(size, min(k, size * size), chi, border=border, seed=seed)
    P = mdp.transition_tensor()
    np.testing.assert_allclose(P, _expected_tensor(mdp), atol=1e-12)
    np.testing.assert_allclose(P.sum(axis=2), 1.0, atol=1e-12)
    np.testing.assert_allclose(mdp.successor_probabilities.sum(axis=2), 1.0, atol=1e-12)


@pytest.mark.parametrize("border", ["stay", "renormalize"])
def test_border_rule_at_the_corner(border):
    chi = 0.45
    mdp = ClusterGridMDP(4, 2, chi, border=border, seed=0)
    P = mdp.transition_tensor()
    row = P[0, 0]  # (0, 0) moving to (-1, 0): off-grid, so d(s, a) = s
    others = [mdp.encode_state(c) for c in [(0, 1), (1, 0), (1, 1)]]
    if border == "stay":  # 5 off-grid cells fall back to s
        assert row[0] == pytest.approx(1 - 8 * chi / 9 + 5 * chi / 9)
        assert row[others] == pytest.approx([chi / 9] * 3)
    else:
        z = 1 - 8 * chi / 9 + 3 * chi / 9
        assert row[0] == pytest.approx((1 - 8 * chi / 9) / z)
        assert row[others] == pytest.approx([chi / 9 / z] * 3)
    assert np.count_nonzero(row) == 4
    assert P.sum(axis=2) == pytest.approx(np.ones((16, 4)))


def test_deterministic_successor_follows_connectivity_graph():
    mdp = ClusterGridMDP(8, 4, seed=3)
    Gc = mdp.connectivity_graph
    for s, (x, y) in enumerate(mdp.states):
        for a, (dx, dy) in enumerate(mdp.actions):
            target = (x + dx, y + dy)
            expected = target if Gc.has_edge((x, y), target) else (x, y)
            assert mdp.states[mdp.deterministic_successor[s, a]] == expected
    assert (mdp.transition_tensor().max(axis=2) == 1.0).all()  # chi = 0: deterministic


def test_structure_is_the_cluster_grid_and_deterministic_per_seed():
    a, b, c = (ClusterGridMDP(12, 5, 0.2, seed=s) for s in (4, 4, 5))
    Gc, gt = cluster_grid(12, 5, seed=4)
    assert a.ground_truth == b.ground_truth == gt
    assert nx.utils.edges_equal(a.connectivity_graph.edges, Gc.edges)
    assert (a.transition_matrix != b.transition_matrix).nnz == 0
    assert a.ground_truth != c.ground_truth
    assert all(nx.is_connected(a.connectivity_graph.subgraph(cl)) for cl in a.ground_truth)
    assert a.states[a.start_index] == a.start == (0, 0)
    assert a.states[a.terminal_index] == a.terminal == (11, 11)


@pytest.mark.parametrize("seed", range(4))
def test_optimal_policy_reaches_goal_from_everywhere_for_chi_zero(seed):
    mdp = ClusterGridMDP(20, 7, seed=seed)
    V, Q = mdp.value_iteration()
    policy = mdp.optimal_policy()
    dist = nx.single_source_shortest_path_length(mdp.connectivity_graph, mdp.terminal)
    for s, state in enumerate(mdp.states):
        assert V[s] == -dist[state]
        steps, t = 0, s
        while t != mdp.terminal_index:
            t = mdp.deterministic_successor[t, policy[t]]
            steps += 1
            assert steps <= dist[state]
        assert steps == dist[state]
    assert (Q.argmax(axis=1) == policy).all()


@pytest.mark.parametrize("border", ["stay", "renormalize"])
def test_value_iteration_solves_bellman_equation_with_noise(border):
    mdp = ClusterGridMDP(10, 4, 0.3, border=border, seed=1)
    V, Q = mdp.value_iteration()
    P = mdp.transition_tensor()
    backup = (-1.0 + P @ V).max(axis=1)
    backup[mdp.terminal_index] = 0.0
    np.testing.assert_allclose(V, backup, atol=1e-7)
    assert (V[: mdp.terminal_index] < -1 + 1e-9).all()
    V_disc, _ = mdp.value_iteration(gamma=0.9)
    assert (V_disc >= V - 1e-9).all() and (V_disc > -10).all()


def test_epsilon_schedule():
    d = 0.01
    eps = epsilon_schedule(500, d)
    for k in (0, 1, 7, 499):
        assert eps[k] == pytest.approx((1 - d) ** k)
    assert (epsilon_schedule(5, 0.0) == 1).all()
    assert epsilon_schedule(3, 1.0).tolist() == [1.0, 0.0, 0.0]
    for bad in (-0.1, 1.5, "x"):
        with pytest.raises(ValueError, match="epsilon_decay"):
            epsilon_schedule(3, bad)
    with pytest.raises(ValueError, match="n must"):
        epsilon_schedule(-1)


def _check_trajectory(mdp, T):
    P = mdp.transition_tensor()
    assert T.dtype == np.int64 and T.shape[1] == 3
    assert T[0, 0] == mdp.start_index
    assert (P[T[:, 0], T[:, 1], T[:, 2]] > 0).all()
    nxt = np.where(T[:-1, 2] == mdp.terminal_index, mdp.start_index, T[:-1, 2])
    assert (T[1:, 0] == nxt).all()  # continue, or restart at s0 after the terminal
    assert (T[:, 0] != mdp.terminal_index).all()


@pytest.mark.parametrize("chi", [0.0, 0.3])
def test_trajectory_is_a_valid_chain_with_restarts(chi):
    mdp = ClusterGridMDP(8, 3, chi, seed=2)
    T = sample_trajectory(mdp, 3000, epsilon_decay=0.01, seed=0)
    assert T.shape == (3000, 3)
    _check_trajectory(mdp, T)
    assert (T[:, 2] == mdp.terminal_index).sum() >= 5  # greedy later: many episodes
    if chi == 0:
        assert (T[:, 2] == mdp.deterministic_successor[T[:, 0], T[:, 1]]).all()
    decoded = mdp.decode_transitions(T[:5])
    assert decoded == [(mdp.states[s], mdp.actions[a], mdp.states[t]) for s, a, t in T[:5].tolist()]
    G = ox.transition_graph(decoded, actions=mdp.actions)
    assert (0, 0) in G


def test_greedy_trajectory_follows_policy_and_random_one_is_uniform():
    mdp = ClusterGridMDP(10, 4, seed=6)
    policy = mdp.optimal_policy()
    T = sample_trajectory(mdp, 500, epsilon_decay=1.0, seed=1)
    assert (T[1:, 1] == policy[T[1:, 0]]).all()  # epsilon = 0 from the second step on
    episode = nx.shortest_path_length(mdp.connectivity_graph, mdp.start, mdp.terminal)
    hits = np.flatnonzero(T[:, 2] == mdp.terminal_index)
    assert (np.diff(hits) == episode).all()
    U = sample_trajectory(mdp, 4000, epsilon_decay=0.0, seed=1)
    counts = np.bincount(U[:, 1], minlength=4) / 4000
    assert (abs(counts - 0.25) < 0.04).all()


def test_trajectory_deterministic_per_seed_and_custom_policy():
    mdp = ClusterGridMDP(8, 3, 0.2, seed=0)
    a = sample_trajectory(mdp, 800, epsilon_decay=1e-3, seed=5)
    b = sample_trajectory(mdp, 800, epsilon_decay=1e-3, seed=5)
    c = sample_trajectory(mdp, 800, epsilon_decay=1e-3, seed=6)
    assert (a == b).all() and not (a == c).all()
    left = np.full(mdp.n_states, 2)
    T = sample_trajectory(mdp, 50, epsilon_decay=1.0, policy=left, seed=0)
    assert (T[1:, 1] == 2).all()
    with pytest.raises(ValueError, match="policy"):
        sample_trajectory(mdp, 10, policy=np.zeros(3, dtype=int))
    with pytest.raises(ValueError, match="policy"):
        sample_trajectory(mdp, 10, policy=np.full(mdp.n_states, 4))
    assert sample_trajectory(mdp, 0, seed=0).shape == (0, 3)


def test_sampling_tables_reproduce_the_probabilities():
    mdp = ClusterGridMDP(5, 2, 0.6, seed=1)
    P = mdp.transition_tensor()
    u = (np.arange(9000) + 0.5) / 9000
    for s, a in [(0, 0), (12, 1), (24, 3), (7, 2)]:
        freq = np.bincount([mdp._sample_next(s, a, x) for x in u], minlength=mdp.n_states) / len(u)
        np.testing.assert_allclose(freq, P[s, a], atol=2 / 9000)


def test_step_and_reset():
    mdp = ClusterGridMDP(5, 2, seed=0)
    with pytest.raises(RuntimeError, match="reset"):
        mdp.step(0)
    assert mdp.reset(seed=0) == (0, 0)
    policy = mdp.optimal_policy()
    state, total, terminated = (0, 0), 0.0, False
    while not terminated:
        state, reward, terminated = mdp.step(int(policy[mdp.encode_state(state)]))
        total += reward
    assert state == mdp.terminal
    assert total == -nx.shortest_path_length(mdp.connectivity_graph, (0, 0), mdp.terminal)
    with pytest.raises(RuntimeError, match="reset"):
        mdp.step(0)
    mdp.reset()
    assert mdp.step((-1, 0))[0] == (0, 0)  # an action given as (dx, dy): bumps the border
    for bad in (4, -1, (1, 1), "up", True):
        with pytest.raises(ValueError, match="action"):
            mdp.step(bad)


def test_encoding():
    mdp = ClusterGridMDP(6, 2, seed=0)
    assert all(mdp.encode_state(mdp.decode_state(i)) == i for i in range(mdp.n_states))
    assert mdp.encode_state((2, 3)) == 15
    with pytest.raises(ValueError, match="state"):
        mdp.encode_state((6, 0))
    with pytest.raises(ValueError, match="index"):
        mdp.decode_state(36)
    with pytest.raises(ValueError, match="transitions"):
        mdp.decode_transitions(np.zeros((2, 2), dtype=int))


@pytest.mark.parametrize(
    "kwargs, exc, match",
    [
        ({"size": 1}, ValueError, "size"),
        ({"size": "20"}, TypeError, "size"),
        ({"chi": 1.5}, ValueError, "chi"),
        ({"chi": -0.1}, ValueError, "chi"),
        ({"border": "wrap"}, ValueError, "border"),
        ({"n_clusters": 0}, ValueError, "n_clusters"),
    ],
)
def test_bad_arguments(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        ClusterGridMDP(**kwargs, seed=0)
    with pytest.raises(ValueError, match="gamma"):
        ClusterGridMDP(3, 1, seed=0).value_iteration(gamma=0.0)


@needs_gym
def test_gymnasium_env_passes_check_env():
    from gymnasium.utils.env_checker import check_env

    from ogahc_nx.envs import ClusterGridEnv

    env = gymnasium.make("ogahc_nx/ClusterGrid-v0", size=8, n_clusters=3, chi=0.2, mdp_seed=0).unwrapped
    assert isinstance(env, ClusterGridEnv)
    check_env(env)
    assert env.observation_space == gymnasium.spaces.Discrete(64)
    assert env.action_space == gymnasium.spaces.Discrete(4)
    for s in (0, 9, 63):
        for a in range(4):
            assert sum(p for p, *_ in env.P[s][a]) == pytest.approx(1.0)
            assert all(done == (t == 63) and r == -1.0 for _, t, r, done in env.P[s][a])


@needs_gym
def test_gymnasium_make_and_episode():
    env = gymnasium.make("ogahc_nx/ClusterGrid-v0", size=6, n_clusters=2, mdp_seed=1)
    mdp = env.unwrapped.mdp
    obs, info = env.reset(seed=0)
    assert obs == 0 and info["state"] == (0, 0)
    policy = mdp.optimal_policy()
    terminated, steps = False, 0
    while not terminated:
        obs, reward, terminated, truncated, info = env.step(int(policy[obs]))
        assert reward == -1.0 and not truncated and info["state"] == mdp.states[obs]
        steps += 1
    assert obs == mdp.terminal_index
    assert steps == nx.shortest_path_length(mdp.connectivity_graph, (0, 0), (5, 5))
    env.close()
    env = gymnasium.make("ogahc_nx.envs:ogahc_nx/ClusterGrid-v0", size=4, n_clusters=1, mdp_seed=0)
    assert env.unwrapped.observation_space.n == 16
    env.close()


def test_core_imports_without_gymnasium():
    code = (
        "import sys; sys.modules['gymnasium'] = None\n"
        "import ogahc_nx, ogahc_nx.envs\n"
        "m = ogahc_nx.envs.ClusterGridMDP(4, 2, seed=0)\n"
        "try:\n    ogahc_nx.envs.ClusterGridEnv\nexcept ImportError as e:\n    print('extra' in str(e) and 'gym' in str(e))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "True"
