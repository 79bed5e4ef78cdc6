r"""Gymnasium versions of the cluster-grid MDPs and of the four-room maze.

This module imports :mod:`gymnasium` (the ``gym`` extra: ``pip install ogahc_nx[gym]``);
the rest of :mod:`ogahc_nx.envs` works without it. Importing this module registers the ids
``ogahc_nx/ClusterGrid-v0`` and ``ogahc_nx/FourRoomMaze-v0``;
``gymnasium.make("ogahc_nx.envs.gym_envs:ogahc_nx/ClusterGrid-v0")`` imports and registers
in one go.
"""
import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .cluster_grid import ClusterGridMDP
from .continuous_rooms import ContinuousRooms
from .four_room import FourRoomMaze

__all__ = ["ClusterGridEnv", "FourRoomMazeEnv", "ContinuousRoomsEnv"]


class ClusterGridEnv(gym.Env):
    r"""The random cluster-grid MDP of Section 4 as a :class:`gymnasium.Env`.

    Observations are state indices ``x * size + y`` in ``Discrete(size ** 2)``
    (``info["state"]`` is the cell ``(x, y)``), actions are ``Discrete(4)`` indices into
    :data:`~ogahc_nx.envs.generators.GRID_ACTIONS`. Reward :math:`-1` per step; the episode
    terminates on entering :math:`(size - 1, size - 1)` and is never truncated by the
    environment itself (pass ``max_episode_steps`` to :func:`gymnasium.make` for a
    limit). The step randomness comes from ``self.np_random``, seeded by
    ``reset(seed=...)``; the MDP's structure is fixed at construction.

    Parameters
    ----------
    size, n_clusters, chi, border
        As for :class:`~ogahc_nx.envs.ClusterGridMDP`.
    mdp_seed : int or None, default None
        Seed of the MDP's random structure (``seed`` of
        :class:`~ogahc_nx.envs.ClusterGridMDP`).
    mdp : ClusterGridMDP, optional
        Use this MDP instead of building one (the other parameters are then ignored).

    Attributes
    ----------
    mdp : ClusterGridMDP
        The model: ground truth, connectivity graph, transition matrix, optimal policy.
    P : dict
        Toy-text style model ``P[s][a] = [(p, s', r, terminated), ...]``.

    Examples
    --------
    >>> import gymnasium
    >>> import ogahc_nx.envs
    >>> env = gymnasium.make("ogahc_nx/ClusterGrid-v0", size=10, n_clusters=3, mdp_seed=0)
    >>> obs, info = env.reset(seed=1)
    >>> obs, info
    (0, {'state': (0, 0)})
    >>> len(env.unwrapped.mdp.ground_truth)
    3
    """

    metadata = {"render_modes": [], "render_fps": 4}

    def __init__(self, size=20, n_clusters=7, chi=0.0, *, border="stay", mdp_seed=None, mdp=None):
        if mdp is None:
            mdp = ClusterGridMDP(size, n_clusters, chi, border=border, seed=mdp_seed)
        elif not isinstance(mdp, ClusterGridMDP):
            raise TypeError(f"mdp must be a ClusterGridMDP, got {type(mdp).__name__}")
        self.mdp = mdp
        self.observation_space = spaces.Discrete(mdp.n_states)
        self.action_space = spaces.Discrete(mdp.n_actions)
        self._state = None
        self._P = None

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._state = self.mdp.start_index
        return self._state, {"state": self.mdp.start}

    def step(self, action):
        if self._state is None:
            raise RuntimeError("call reset() before step()")
        a = self.mdp._action_index(action)
        t = self.mdp._sample_next(self._state, a, self.np_random.random())
        self._state = t
        terminated = t == self.mdp.terminal_index
        return t, self.mdp.reward, terminated, False, {"state": self.mdp.states[t]}

    @property
    def P(self):
        if self._P is None:
            P = self.mdp.transition_matrix
            A, st, r = self.mdp.n_actions, self.mdp.terminal_index, self.mdp.reward
            self._P = {
                s: {
                    a: [
                        (float(p), int(t), r, int(t) == st)
                        for t, p in zip(
                            P.indices[P.indptr[s * A + a] : P.indptr[s * A + a + 1]],
                            P.data[P.indptr[s * A + a] : P.indptr[s * A + a + 1]],
                        )
                    ]
                    for a in range(A)
                }
                for s in range(self.mdp.n_states)
            }
        return self._P


class FourRoomMazeEnv(gym.Env):
    r"""The multi-task four-room maze of Section 5 as a :class:`gymnasium.Env`.

    Observations are ``MultiDiscrete([n_states, n_tasks])`` arrays
    ``[state_index, task_index]`` (488 floor cells and 12 tasks for the packaged maze;
    ``info["state"]`` is the cell ``(row, col)`` and ``info["task"]`` the pair
    ``(s0, st)``). Actions are ``Discrete(4)``: up, down, left, right. Reward :math:`-1`
    per step; each episode draws a task uniformly with ``self.np_random`` (or takes
    ``options={"task": index}``) and terminates on reaching its goal; there is no
    truncation unless ``max_episode_steps`` is passed to :func:`gymnasium.make`. With
    ``slip > 0`` a step executes, with that probability, a uniformly random action instead
    of the chosen one (drawn from ``self.np_random`` as
    :meth:`~ogahc_nx.envs.FourRoomMaze.step` draws them).

    Parameters
    ----------
    layout, doorway_room, slip
        As for :class:`~ogahc_nx.envs.FourRoomMaze`.
    maze : FourRoomMaze, optional
        Use this maze instead of building one (its ``slip`` is used).

    Attributes
    ----------
    maze : FourRoomMaze
        The model: ``next_state`` table, ground truth, doorways, tasks.
    P : dict
        Toy-text style model ``P[s][a] = [(p, s', -1.0, False), ...]`` (slips included;
        terminal flags depend on the task, so they are all False here).

    Examples
    --------
    >>> import gymnasium
    >>> import ogahc_nx.envs
    >>> env = gymnasium.make("ogahc_nx/FourRoomMaze-v0")
    >>> obs, info = env.reset(seed=0, options={"task": 1})
    >>> obs.tolist(), info["task"]
    ([115, 1], ((6, 6), (18, 6)))
    """

    metadata = {"render_modes": ["ansi"], "render_fps": 4}

    def __init__(self, layout=None, *, doorway_room="first", slip=0.0, maze=None, render_mode=None):
        if maze is None:
            maze = FourRoomMaze(layout, doorway_room=doorway_room, slip=slip)
        elif not isinstance(maze, FourRoomMaze):
            raise TypeError(f"maze must be a FourRoomMaze, got {type(maze).__name__}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}, got {render_mode!r}")
        self.maze = maze
        self.render_mode = render_mode
        self.observation_space = spaces.MultiDiscrete([maze.n_states, maze.n_tasks])
        self.action_space = spaces.Discrete(maze.n_actions)
        self._state = None
        self._task = None

    def _obs(self):
        return np.array([self._state, self._task], dtype=np.int64)

    def _info(self):
        return {"state": self.maze.floor[self._state], "task": self.maze.tasks[self._task]}

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        task = (options or {}).get("task")
        if task is None:
            task = int(self.np_random.integers(self.maze.n_tasks))
        self._task = self.maze._task_index(task)
        self._state = int(self.maze.task_start[self._task])
        return self._obs(), self._info()

    def step(self, action):
        if self._state is None:
            raise RuntimeError("call reset() before step()")
        a = self.maze._action_index(action)
        slip = self.maze.slip
        if slip and self.np_random.random() < slip:
            a = int(self.np_random.random() * self.maze.n_actions)
        self._state = int(self.maze.next_state[self._state, a])
        terminated = self._state == int(self.maze.task_goal[self._task])
        return self._obs(), self.maze.reward, terminated, False, self._info()

    def render(self):
        if self.render_mode == "ansi":
            return self.maze.render(None if self._state is None else self.maze.floor[self._state])
        return None

    @property
    def P(self):
        maze = self.maze
        return {
            s: {
                a: [(p, t, maze.reward, False) for t, p in maze._successor_probabilities(s, a).items()]
                for a in range(maze.n_actions)
            }
            for s in range(maze.n_states)
        }


class ContinuousRoomsEnv(gym.Env):
    r"""The continuous four rooms of :class:`~ogahc_nx.envs.ContinuousRooms` as a Gymnasium env.

    Observations are positions in ``Box(0, 1, (2,))``, actions directions in
    ``Box(-1, 1, (2,))``. Every episode starts at a uniformly drawn position (or
    ``options={"start": (x, y)}``), reward :math:`-1` per step, no termination; pass
    ``max_episode_steps`` to :func:`gymnasium.make` for a limit.

    Examples
    --------
    >>> import gymnasium
    >>> import ogahc_nx.envs
    >>> env = gymnasium.make("ogahc_nx/ContinuousRooms-v0")
    >>> obs, _ = env.reset(seed=0, options={"start": (0.47, 0.25)})
    >>> obs, *_ = env.step(np.array([1.0, 0.0], dtype=np.float32))
    >>> obs.round(2).tolist()
    [0.49, 0.25]
    """

    metadata = {"render_modes": [], "render_fps": 4}

    def __init__(self, step=0.02, door=0.1, wall=0.04):
        self.rooms = ContinuousRooms(step, door, wall)
        self.observation_space = spaces.Box(0.0, 1.0, (2,), dtype=np.float64)
        self.action_space = spaces.Box(-1.0, 1.0, (2,), dtype=np.float32)
        self._position = None

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        start = (options or {}).get("start")
        if start is None:
            start = self.np_random.uniform(0.0, 1.0, 2)
        self._position = np.array(start, dtype=np.float64).reshape(2)
        return self._position.copy(), {}

    def step(self, action):
        if self._position is None:
            raise RuntimeError("call reset() before step()")
        self._position = self.rooms.move(self._position, action)
        return self._position.copy(), -1.0, False, False, {}


from . import register_envs as _register_envs  # noqa: E402  (after the classes it names)

_register_envs()
