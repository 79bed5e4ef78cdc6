r"""Replay buffers shaped like Stable-Baselines3's, read by duck typing.

Stable-Baselines3 keeps the transitions of an off-policy learner (DQN, SAC, TD3, ...) in
``model.replay_buffer``, a ``ReplayBuffer`` (or ``DictReplayBuffer`` for ``Dict``
observation spaces) of arrays shaped ``(buffer_size, n_envs, ...)``:
``observations``, ``next_observations`` (dicts of such arrays in a ``DictReplayBuffer``),
``actions``, ``dones`` and ``timeouts``, with the write position ``pos`` and the flag
``full``. :func:`from_replay_buffer` reads any object with these attributes, without
importing Stable-Baselines3, and hands the filled rows of every environment column to
:func:`~ogahc_nx.io.from_arrays`.
"""
from collections.abc import Mapping
from numbers import Integral

import numpy as np

from ..errors import ParameterError
from .arrays import from_arrays

__all__ = ["from_replay_buffer"]

_SHAPE = ("from_replay_buffer reads objects shaped like Stable-Baselines3's ReplayBuffer "
          "(observations, next_observations, actions, dones, timeouts, pos, full)")


def from_replay_buffer(buffer, *, state_key=None, dims=None, one_hot=False, state_fn=None,
                       abstraction=None, action_abstraction="auto", self_loops=None,
                       action_set=None):
    r"""The sample transition graph of the transitions in a replay buffer.

    Parameters
    ----------
    buffer : object
        Shaped like Stable-Baselines3's ``ReplayBuffer`` or ``DictReplayBuffer`` (for
        example ``model.replay_buffer``): arrays ``observations``, ``next_observations``
        (dicts of arrays for ``Dict`` observations), ``actions``, ``dones`` and
        optionally ``timeouts``, each of shape ``(buffer_size, n_envs, ...)``; ``pos``
        (the next row to write) and ``full``. Only the rows written are read (the first
        ``pos``, or all when ``full``), from every environment column. A buffer made with
        ``optimize_memory_usage=True`` (no ``next_observations``: Stable-Baselines3 then
        has no such attribute; None counts the same; the next observation of row ``i`` is
        ``observations[i + 1]``) is read too; once full, its
        row ``pos`` is left out, as Stable-Baselines3 does when it samples.
    state_key, dims, one_hot, state_fn, abstraction, action_abstraction, self_loops, action_set
        As for :func:`~ogahc_nx.io.from_arrays`. A ``Discrete`` observation or action
        (stored with shape ``(1,)``) gives integer states or actions.

    Returns
    -------
    G : networkx.DiGraph
        The sample transition graph. ``G.graph["terminal_states"]`` holds the next
        states of the transitions with ``dones`` and not ``timeouts`` (episodes that
        terminated; a buffer made with ``handle_timeout_termination=False`` has no
        timeouts, so every done counts). ``G.graph["source"]`` says what was read:
        ``{"replay_buffer": class name, "transitions": n, "envs": n_envs}``.

    Raises
    ------
    ogahc_nx.ParameterError
        If ``buffer`` lacks one of the attributes, its arrays do not have the shape
        ``(buffer_size, n_envs, ...)``, it holds no transition, or as for
        :func:`~ogahc_nx.io.from_arrays`.

    Examples
    --------
    A buffer of two environments, three of its four rows written:

    >>> from types import SimpleNamespace
    >>> import numpy as np
    >>> import ogahc_nx as ox
    >>> obs = np.array([[[0], [5]], [[1], [6]], [[2], [7]], [[0], [0]]])  # (4, 2, 1)
    >>> nxt = np.array([[[1], [6]], [[2], [7]], [[3], [8]], [[0], [0]]])
    >>> dones = np.array([[0, 0], [0, 0], [1, 1], [0, 0]], dtype=np.float32)
    >>> timeouts = np.array([[0, 0], [0, 0], [0, 1], [0, 0]], dtype=np.float32)
    >>> buffer = SimpleNamespace(observations=obs, next_observations=nxt,
    ...                          actions=np.ones((4, 2, 1), dtype=np.int64), dones=dones,
    ...                          timeouts=timeouts, pos=3, full=False, n_envs=2)
    >>> G = ox.from_replay_buffer(buffer)
    >>> sorted(G.edges())
    [(0, 1), (1, 2), (2, 3), (5, 6), (6, 7), (7, 8)]
    >>> G.graph["terminal_states"]  # env 1 was cut off by a time limit: 8 is not terminal
    {3}
    >>> G.graph["source"]
    {'replay_buffer': 'SimpleNamespace', 'transitions': 6, 'envs': 2}
    """
    for name in ("observations", "actions", "dones", "pos", "full"):
        if not hasattr(buffer, name):
            raise ParameterError(f"the buffer ({type(buffer).__name__}) has no attribute "
                                 f"{name!r}: {_SHAPE}")
    observations = buffer.observations
    first = _first_array(observations)
    if first.ndim < 2:
        raise ParameterError(f"the buffer's observations must have the shape (buffer_size, "
                             f"n_envs, ...), got {first.shape}")
    size, n_envs = first.shape[:2]
    declared = getattr(buffer, "n_envs", n_envs)
    if declared != n_envs:
        raise ParameterError(f"the buffer's observations have {n_envs} environment columns, "
                             f"its n_envs is {declared!r}")
    pos, full = buffer.pos, bool(buffer.full)
    if isinstance(pos, bool) or not isinstance(pos, (Integral, np.integer)) or not 0 <= pos <= size:
        raise ParameterError(f"the buffer's pos must be a row index (0 .. {size}), got {pos!r}")
    rows = np.arange(size) if full else np.arange(int(pos))
    next_observations = getattr(buffer, "next_observations", None)
    if next_observations is None:  # optimize_memory_usage: one array for both
        if full:
            rows = rows[rows != pos]
        next_rows = (rows + 1) % size
        next_observations = observations
    else:
        next_rows = rows
    if not len(rows):
        raise ParameterError("the replay buffer holds no transition (pos 0, not full)")

    def flat(arr, which, name):
        arr = np.asarray(arr)
        if arr.shape[:2] != (size, n_envs):
            raise ParameterError(f"the buffer's {name} must have the shape (buffer_size, "
                                 f"n_envs, ...) = ({size}, {n_envs}, ...), got {arr.shape}")
        arr = arr[which]
        return arr.reshape((len(which) * n_envs,) + arr.shape[2:])

    def flat_obs(obs, which, name):
        if isinstance(obs, Mapping):
            return {k: flat(v, which, f"{name}[{k!r}]") for k, v in obs.items()}
        return flat(obs, which, name)

    timeouts = getattr(buffer, "timeouts", None)
    G = from_arrays(
        flat_obs(observations, rows, "observations"),
        flat(buffer.actions, rows, "actions"),
        flat_obs(next_observations, next_rows, "next_observations"),
        terminated=flat(buffer.dones, rows, "dones"),
        truncated=None if timeouts is None else flat(timeouts, rows, "timeouts"),
        state_key=state_key, dims=dims, one_hot=one_hot, state_fn=state_fn,
        abstraction=abstraction, action_abstraction=action_abstraction,
        self_loops=self_loops, action_set=action_set,
    )
    G.graph["source"] = {"replay_buffer": type(buffer).__name__,
                         "transitions": int(len(rows) * n_envs), "envs": int(n_envs)}
    return G


def _first_array(observations):
    if isinstance(observations, Mapping):
        if not observations:
            raise ParameterError("the buffer's observations are an empty dict")
        return np.asarray(next(iter(observations.values())))
    if observations is None:
        raise ParameterError(f"the buffer's observations are None: {_SHAPE}")
    return np.asarray(observations)
