"""A stand-in for Stable-Baselines3 in the tests: its replay buffer's layout and a random DQN.

Stable-Baselines3 (and PyTorch) need not be installed to test the reading of its replay
buffers: :class:`FakeReplayBuffer` has the attributes and the ``add`` of SB3's
``ReplayBuffer``/``DictReplayBuffer``; :func:`stand_in_module` is a module
``stable_baselines3`` whose ``DQN`` only acts at random (as SB3's DQN does before
``learning_starts``) and fills such a buffer, for the README's example.
"""
import types

import numpy as np

__all__ = ["FakeReplayBuffer", "stand_in_module"]


class FakeReplayBuffer:
    """The attributes and the ``add`` of Stable-Baselines3's (Dict)ReplayBuffer, nothing more.

    Arrays of shape (buffer_size, n_envs, ...); ``pos`` wraps around and sets ``full``;
    with ``optimize_memory_usage`` the next observation is written to row ``pos + 1`` of
    ``observations`` and ``next_observations`` is None.
    """

    def __init__(self, buffer_size, n_envs, obs_shapes, *, optimize_memory_usage=False,
                 action_dim=1, obs_dtype=np.float32):
        self.buffer_size, self.n_envs = buffer_size, n_envs
        self.optimize_memory_usage = optimize_memory_usage
        self.pos, self.full = 0, False

        def zeros(shape):
            return np.zeros((buffer_size, n_envs) + shape, dtype=obs_dtype)

        if isinstance(obs_shapes, dict):
            self.observations = {k: zeros(s) for k, s in obs_shapes.items()}
            self.next_observations = {k: zeros(s) for k, s in obs_shapes.items()}
        else:
            self.observations = zeros(obs_shapes)
            self.next_observations = None if optimize_memory_usage else zeros(obs_shapes)
        self.actions = np.zeros((buffer_size, n_envs, action_dim), dtype=np.int64)
        self.rewards = np.zeros((buffer_size, n_envs), dtype=np.float32)
        self.dones = np.zeros((buffer_size, n_envs), dtype=np.float32)
        self.timeouts = np.zeros((buffer_size, n_envs), dtype=np.float32)

    def add(self, obs, next_obs, action, done, timeout):
        def put(target, row, value):
            if isinstance(target, dict):
                for k in target:
                    target[k][row] = value[k]
            else:
                target[row] = value

        put(self.observations, self.pos, obs)
        if self.optimize_memory_usage:
            put(self.observations, (self.pos + 1) % self.buffer_size, next_obs)
        else:
            put(self.next_observations, self.pos, next_obs)
        self.actions[self.pos] = np.asarray(action).reshape(self.n_envs, -1)
        self.dones[self.pos] = done
        self.timeouts[self.pos] = timeout
        self.pos += 1
        if self.pos == self.buffer_size:
            self.full, self.pos = True, 0


class DQN:
    """SB3's DQN before ``learning_starts``: random actions, every step kept in the buffer."""

    def __init__(self, policy, env, *, buffer_size=1_000_000, learning_starts=100, seed=None,
                 **kwargs):
        import gymnasium as gym

        self.env = gym.make(env) if isinstance(env, str) else env
        self.seed = seed
        self.replay_buffer = FakeReplayBuffer(buffer_size, 1, (1,), obs_dtype=np.int64)

    def learn(self, total_timesteps):
        env, buffer = self.env, self.replay_buffer
        obs, _ = env.reset(seed=self.seed)
        env.action_space.seed(self.seed)
        for _ in range(total_timesteps):
            action = env.action_space.sample()
            next_obs, _, terminated, truncated, _ = env.step(action)
            # SB3 keeps the real final observation, and marks a time limit as a timeout
            buffer.add([[obs]], [[next_obs]], [action], [terminated or truncated],
                       [truncated and not terminated])
            obs = env.reset()[0] if terminated or truncated else next_obs
        return self


def stand_in_module():
    """A module ``stable_baselines3`` with :class:`DQN`."""
    module = types.ModuleType("stable_baselines3")
    module.DQN = DQN
    return module
