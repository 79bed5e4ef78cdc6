"""``ox.from_replay_buffer`` on real Stable-Baselines3 buffers (skipped without SB3).

SB3 (and PyTorch) are not in the ``test`` extra; ``tests/test_replay_buffer.py`` checks the
same layout with a stand-in. Here a DQN fills its buffer on FrozenLake and the graph is
compared with the transitions read out of the buffer by hand.
"""
import numpy as np
import pytest

import ogahc_nx as ox

sb3 = pytest.importorskip("stable_baselines3")
gym = pytest.importorskip("gymnasium")
from stable_baselines3.common.env_util import make_vec_env  # noqa: E402


def by_hand(buf, one_hot=False, key=None):
    """The (s, a, s') rows and terminal states of a buffer, read literally."""
    n = buf.buffer_size if buf.full else buf.pos
    obs = buf.observations if key is None else buf.observations[key]
    nxt = getattr(buf, "next_observations", None)
    nxt = None if nxt is None else (nxt if key is None else nxt[key])
    timeouts = getattr(buf, "timeouts", np.zeros_like(buf.dones))
    state = (lambda o: int(np.argmax(o))) if one_hot else (lambda o: int(np.asarray(o).reshape(-1)[0]))
    rows, terminal = [], set()
    for i in range(n):
        if buf.full and nxt is None and i == buf.pos:
            continue  # SB3 never samples this row when it keeps no next observations
        for e in range(buf.n_envs):
            t = state(nxt[i, e] if nxt is not None else obs[(i + 1) % buf.buffer_size, e])
            rows.append((state(obs[i, e]), int(np.asarray(buf.actions[i, e]).reshape(-1)[0]), t))
            if buf.dones[i, e] and not timeouts[i, e]:
                terminal.add(t)
    return rows, terminal


def assert_same(G, rows, terminal):
    H = ox.transition_graph(rows)
    assert sorted(G.edges(data=True)) == sorted(H.edges(data=True))
    assert set(G.graph.get("terminal_states", ())) == terminal


@pytest.mark.parametrize("buffer_size, steps, options", [
    (5000, 1500, {}),                                       # partly filled, two envs
    (600, 1000, {}),                                        # full and wrapped
    (5000, 1000, {"optimize_memory_usage": True,            # no next_observations
                  "replay_buffer_kwargs": {"handle_timeout_termination": False}}),
])
def test_a_dqn_replay_buffer(buffer_size, steps, options):
    env = make_vec_env("FrozenLake-v1", n_envs=2, seed=0, env_kwargs={"is_slippery": False})
    model = sb3.DQN("MlpPolicy", env, buffer_size=buffer_size, learning_starts=100, seed=0,
                    verbose=0, **options).learn(steps)
    assert_same(ox.from_replay_buffer(model.replay_buffer), *by_hand(model.replay_buffer))


def test_a_dict_replay_buffer_with_a_one_hot_entry():
    class DictObs(gym.ObservationWrapper):
        def __init__(self, env):
            super().__init__(env)
            n = env.observation_space.n
            self.observation_space = gym.spaces.Dict({
                "pos": gym.spaces.Box(0, 1, (n,), np.float32),
                "noise": gym.spaces.Box(0, 1, (1,), np.float32)})

        def observation(self, s):
            v = np.zeros(self.env.observation_space.n, np.float32)
            v[s] = 1
            return {"pos": v, "noise": np.random.random(1).astype(np.float32)}

    env = make_vec_env(lambda: DictObs(gym.make("FrozenLake-v1", is_slippery=False)), n_envs=2, seed=0)
    model = sb3.DQN("MultiInputPolicy", env, buffer_size=5000, learning_starts=100, seed=0,
                    verbose=0).learn(800)
    G = ox.from_replay_buffer(model.replay_buffer, state_key="pos", one_hot=True)
    assert_same(G, *by_hand(model.replay_buffer, one_hot=True, key="pos"))
