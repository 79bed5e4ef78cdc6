"""ox.from_replay_buffer: a duck-typed Stable-Baselines3 replay buffer, against the
transitions that were added to it (kept in a plain list, the reference)."""
from collections import Counter

import numpy as np
import pytest

import ogahc_nx as ox

from sb3_stand_in import FakeReplayBuffer


def walks(n_steps, n_envs, seed, n_states=12):
    """Per step and env: (s, a, s_next, done, timeout) of random walks on a ring."""
    rng = np.random.default_rng(seed)
    s = rng.integers(0, n_states, n_envs)
    steps = []
    for _ in range(n_steps):
        a = rng.integers(0, 2, n_envs)
        t = (s + np.where(a == 1, 1, -1)) % n_states
        done = rng.random(n_envs) < 0.15
        timeout = done & (rng.random(n_envs) < 0.5)
        steps.append([(int(s[e]), int(a[e]), int(t[e]), bool(done[e]), bool(timeout[e]))
                      for e in range(n_envs)])
        s = np.where(done, rng.integers(0, n_states, n_envs), t)
    return steps


def fill(buffer, steps, encode):
    for row in steps:
        obs = encode([s for s, *_ in row])
        nxt = encode([t for _, _, t, _, _ in row])
        buffer.add(obs, nxt, [a for _, a, *_ in row], [d for *_, d, _ in row],
                   [to for *_, to in row])


def expected(steps):
    """The reference: counted triples and terminal states of the steps kept."""
    flat = [x for row in steps for x in row]
    counts = Counter((s, a, t) for s, a, t, _, _ in flat)
    terminal = {t for _, _, t, d, to in flat if d and not to}
    return counts, terminal


def counts_of(G):
    return Counter({(s, a, t): c for s, t, ac in G.edges(data="action_counts")
                    for a, c in ac.items()})


def dict_encode(states):
    """Dict observations: the state as a position plus a noise entry."""
    return {"pos": np.array([[s, 2 * s] for s in states], dtype=np.float32),
            "noise": np.array([[0.5]] * len(states), dtype=np.float32)}


def test_partly_filled_dict_buffer_of_two_envs():
    steps = walks(30, 2, seed=1)
    buffer = FakeReplayBuffer(50, 2, {"pos": (2,), "noise": (1,)})
    fill(buffer, steps, dict_encode)
    assert not buffer.full and buffer.pos == 30
    G = ox.from_replay_buffer(buffer, state_key="pos", dims=[0])
    counts, terminal = expected(steps)
    assert counts_of(G) == Counter({(float(s), a, float(t)): c for (s, a, t), c in counts.items()})
    assert terminal and G.graph["terminal_states"] == {float(t) for t in terminal}
    assert G.graph["source"] == {"replay_buffer": "FakeReplayBuffer", "transitions": 60, "envs": 2}
    # the rows not written (zeros) are not read: state 0.0 only if a walk visited it
    visited = {float(x) for row in steps for s, _, t, _, _ in row for x in (s, t)}
    assert set(G) == visited


def test_timeouts_are_not_terminal():
    steps = walks(40, 2, seed=2)
    buffer = FakeReplayBuffer(64, 2, {"pos": (2,), "noise": (1,)})
    fill(buffer, steps, dict_encode)
    G = ox.from_replay_buffer(buffer, state_fn=lambda o: int(o["pos"][0]))
    timed_out = {t for row in steps for _, _, t, d, to in row if d and to}
    _, terminal = expected(steps)
    assert timed_out - terminal, "the walks should have a state reached only by a timeout"
    assert G.graph["terminal_states"] == terminal


def test_a_full_buffer_that_wrapped_holds_the_last_rows():
    steps = walks(37, 2, seed=3)
    buffer = FakeReplayBuffer(16, 2, (1,))
    fill(buffer, steps, lambda states: np.array(states, dtype=np.float32)[:, None])
    assert buffer.full and buffer.pos == 37 % 16
    G = ox.from_replay_buffer(buffer)
    counts, terminal = expected(steps[-16:])
    assert counts_of(G) == counts
    assert G.graph["terminal_states"] == terminal


@pytest.mark.parametrize("n_steps", [9, 37])
def test_optimize_memory_usage(n_steps):
    """One array for both observations: a walk (the next observation is the next row's)."""
    rng = np.random.default_rng(n_steps)
    s, steps = 0, []
    for _ in range(n_steps):
        a = int(rng.integers(0, 2))
        t = (s + (1 if a else -1)) % 10
        steps.append([(s, a, t, False, False)])
        s = t
    buffer = FakeReplayBuffer(16, 1, (1,), optimize_memory_usage=True)
    fill(buffer, steps, lambda states: np.array(states, dtype=np.float32)[:, None])
    G = ox.from_replay_buffer(buffer)
    kept = steps if n_steps <= 16 else steps[-15:]  # row pos was overwritten
    assert counts_of(G) == expected(kept)[0]


def test_one_hot_buffer_names_the_bad_row():
    steps = walks(10, 2, seed=4)
    buffer = FakeReplayBuffer(20, 2, (12,))
    fill(buffer, steps, lambda states: np.eye(12, dtype=np.float32)[states])
    G = ox.from_replay_buffer(buffer, one_hot=True)
    assert counts_of(G) == expected(steps)[0]
    buffer.observations[3, 1, 0] = 1.0  # row 3, env 1: a second one (or a 2) in the row
    buffer.observations[3, 1, 1] = 1.0
    with pytest.raises(ox.ParameterError, match=r"observations row 7 is not one-hot: \[1\.0, 1\.0"):
        ox.from_replay_buffer(buffer, one_hot=True)


def test_errors_name_what_is_wrong():
    buffer = FakeReplayBuffer(8, 2, (1,))
    with pytest.raises(ox.ParameterError, match="holds no transition"):
        ox.from_replay_buffer(buffer)
    with pytest.raises(ox.ParameterError, match="has no attribute 'observations'"):
        ox.from_replay_buffer(object())
    buffer.pos = 3
    buffer.dones = np.zeros((8, 3))
    with pytest.raises(ox.ParameterError, match=r"dones must have the shape .* \(8, 2, \.\.\.\)"):
        ox.from_replay_buffer(buffer)
    buffer.n_envs = 4
    with pytest.raises(ox.ParameterError, match="its n_envs is 4"):
        ox.from_replay_buffer(buffer)
