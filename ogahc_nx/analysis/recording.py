"""Recording a random-policy run of a Gymnasium environment for the analysis."""
import warnings
from numbers import Integral

import numpy as np

from ..errors import ParameterError
from .progress import progress_bar

__all__ = ["record_environment"]


def record_environment(env_id, steps, *, seed=None, env_kwargs=None, progress=None):
    """Record a random-policy run of a Gymnasium environment.

    Actions are drawn uniformly from the action space (seeded by ``seed``); the
    environment is reset when an episode terminates or is truncated. Transitions are
    recorded with :class:`ogahc_nx.TransitionRecorder`.

    Parameters
    ----------
    env_id : str
        A registered Gymnasium id with a discrete observation space, e.g.
        ``"FrozenLake-v1"``, ``"CliffWalking-v1"`` or Taxi.
    steps : int
        Number of transitions to record.
    seed : int, optional
        Seeds the first reset and the action space.
    env_kwargs : dict, optional
        Passed to ``gymnasium.make``.
    progress : bool, optional
        Show a progress bar; by default for more than 100,000 steps (on a terminal).

    Returns
    -------
    transitions : list of tuple
        ``(s, a, s_next)`` in the order observed.
    info : dict
        ``source`` (for :class:`AnalysisResult`), ``actions`` (the action set) and
        ``cells`` (``{state: (row, col)}`` for grid maps such as FrozenLake and
        CliffWalking, else None).

    Raises
    ------
    ogahc_nx.ParameterError
        For an unknown id, bad ``steps`` or an observation space that is not discrete.
    ImportError
        If Gymnasium is not installed (the ``gym`` extra).

    Examples
    --------
    >>> from ogahc_nx.analysis import record_environment
    >>> transitions, info = record_environment("FrozenLake-v1", 5, seed=0)
    >>> len(transitions), info["actions"], info["cells"][5]
    (5, [0, 1, 2, 3], (1, 1))
    """
    try:
        import gymnasium as gym
    except ImportError:
        raise ImportError("recording an environment needs gymnasium: pip install 'ogahc_nx[gym]'") from None
    from ..recorder import TransitionRecorder

    if isinstance(steps, bool) or not isinstance(steps, Integral) or steps < 1:
        raise ParameterError(f"steps must be a positive int, got {steps!r}")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            if env_id.startswith("ogahc_nx/"):
                from ..envs import register_envs

                register_envs()
            env = gym.make(env_id, **(env_kwargs or {}))
        except gym.error.Error as err:  # its warnings would only repeat the error
            raise ParameterError(f"cannot make environment {env_id!r}: {_plain(err)}") from None
    for w in caught:
        warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    try:
        space = env.observation_space
        if not isinstance(space, (gym.spaces.Discrete, gym.spaces.MultiDiscrete, gym.spaces.Tuple)) or (
            isinstance(space, gym.spaces.Tuple)
            and not all(isinstance(s, gym.spaces.Discrete) for s in space.spaces)
        ):
            raise ParameterError(
                f"environment {env_id!r} has a {type(space).__name__} observation space "
                f"(shape {space.shape}); analysing it needs "
                "discrete states (Discrete, MultiDiscrete or a Tuple of Discrete)"
            )
        actions = (list(range(env.action_space.start, env.action_space.start + env.action_space.n))
                   if isinstance(env.action_space, gym.spaces.Discrete) else None)
        log = _TransitionLog()
        rec = TransitionRecorder(env, log)
        env.action_space.seed(seed)
        rec.reset(seed=seed)
        if progress is None:
            progress = steps > 100_000
        with progress_bar(progress, total=steps, desc=f"recording {env_id}", unit=" steps",
                       unit_scale=True) as bar:
            for _ in range(steps):
                _, _, terminated, truncated, _ = rec.step(env.action_space.sample())
                if terminated or truncated:
                    rec.reset()
                bar.update(1)
        cells = _map_cells(env.unwrapped, space)
        episodes = rec.episode_count
    finally:
        env.close()
    source = {"env": env_id, "steps": steps, "seed": seed, "policy": "uniform random",
              "episodes": episodes}
    if env_kwargs:
        source["env_kwargs"] = dict(env_kwargs)
    return log.transitions, {"source": source, "actions": actions, "cells": cells}


class _TransitionLog:
    """Collects what :class:`TransitionRecorder` observes, in order."""

    def __init__(self):
        self.transitions = []

    def observe(self, s, a, s_next):
        self.transitions.append((s, a, s_next))


def _map_cells(env, space):
    """``{state: (row, col)}`` for toy-text grid maps (FrozenLake's desc, CliffWalking's shape)."""
    import gymnasium as gym

    if not isinstance(space, gym.spaces.Discrete):
        return None
    shape = None
    desc = getattr(env, "desc", None)
    if desc is not None and np.ndim(desc) == 2:
        shape = np.shape(desc)
    elif isinstance(getattr(env, "shape", None), tuple) and len(env.shape) == 2:
        shape = env.shape
    if shape is None or shape[0] * shape[1] != space.n:
        return None
    start = int(space.start)
    return {start + i: divmod(i, shape[1]) for i in range(space.n)}


def _plain(err):
    """An exception's message without ANSI colour codes, on one line."""
    import re

    text = re.sub(r"\x1b\[[0-9;]*m", "", str(err))
    return " ".join(text.split())
