"""Recording a random-policy run of a Gymnasium environment for the analysis."""
import warnings

import numpy as np

from ..errors import ParameterError
from ..validation import check_arguments
from .progress import progress_bar

__all__ = ["check_env_kwargs", "record_environment", "refuse_only_self_loops"]


def record_environment(env_id, steps, *, seed=None, env_kwargs=None, progress=None,
                       state_key=None, dims=None, state_attr=None, abstraction=None,
                       action_abstraction="auto", self_loops=None, repeat_action=1,
                       action_subset=None, reset_seed=None, state_fn=None):
    """Record a random-policy run of a Gymnasium environment.

    Actions are drawn uniformly from the action space (seeded by ``seed``), each held for
    ``repeat_action`` steps; the environment is reset when an episode terminates or is
    truncated. Transitions are recorded with :class:`ogahc_nx.TransitionRecorder`.

    Parameters
    ----------
    env_id : str
        A registered Gymnasium id, e.g. ``"FrozenLake-v1"``, ``"Taxi-v3"``,
        ``"MountainCar-v0"`` (with an abstraction) or, with Gymnasium's ``module:EnvId``
        form, ``"minigrid:MiniGrid-FourRooms-v0"`` (with ``state_attr="agent_pos"``).
    steps : int
        Number of transitions to record.
    seed : int, optional
        Seeds the first reset, the actions and a k-means abstraction.
    env_kwargs : dict, optional
        Passed to ``gymnasium.make``.
    progress : bool, optional
        Show a progress bar (on a terminal); by default for more than 100,000 steps.
    state_key, dims, state_attr, state_fn
        Where and how the state is read (see :class:`ogahc_nx.TransitionRecorder`).
    abstraction : GridAbstraction, KMeansAbstraction or callable, optional
        Maps observations to abstract states; a k-means abstraction is fitted on all
        observations of the run. Needed for continuous (``Box`` of floats) observations.
    action_abstraction : {"auto", "none", "sign", "grid"} or callable, default "auto"
    self_loops : {"keep", "drop"}, optional
        Default ``"drop"`` with an abstraction, else ``"keep"``.
    repeat_action : int, default 1
        Hold each random action for this many steps (random walks with continuous
        dynamics explore far better that way).
    action_subset : sequence, optional
        Draw discrete actions from these only (e.g. MiniGrid's 0, 1, 2: turn and move).
    reset_seed : int, optional
        Reset every episode with this seed: environments such as MiniGrid draw a new
        layout at every reset, and a graph of many layouts has no structure to find.

    Returns
    -------
    transitions : list of tuple
        ``(s, a, s_next)`` in the order observed.
    info : dict
        ``source`` (for :class:`AnalysisResult`), ``actions`` (the action set),
        ``cells`` (``{state: (row, col)}`` for grid maps such as FrozenLake and
        CliffWalking, else None), ``terminal_states``, ``abstraction`` and
        ``preprocessing`` (for the summary).

    Raises
    ------
    ogahc_nx.ParameterError
        For an unknown id (with a hint at ``module:EnvId`` when a package of that name is
        installed), bad options (a negative seed; ``env_kwargs`` that ``gymnasium.make``
        would crash on, see :func:`check_env_kwargs`), or an observation space the
        options do not fit (the message names the option).
    ImportError
        If Gymnasium is not installed (the ``gym`` extra).

    Examples
    --------
    >>> from ogahc_nx.analysis import record_environment
    >>> transitions, info = record_environment("FrozenLake-v1", 5, seed=0)
    >>> len(transitions), info["actions"], info["cells"][5]
    (5, [0, 1, 2, 3], (1, 1))
    >>> import ogahc_nx as ox
    >>> T, info = record_environment("MountainCar-v0", 300, seed=0, repeat_action=10,
    ...                              abstraction=ox.GridAbstraction([0.1, 0.01]))
    >>> T[0][0], info["preprocessing"]["self_loops"]
    ((-5, 0), 'drop')
    """
    try:
        import gymnasium as gym
    except ImportError:
        raise ImportError("recording an environment needs gymnasium: pip install 'ogahc_nx[gym]'") from None
    from ..abstractions import abstract_transitions, describe
    from ..observations import hashable
    from ..recorder import TransitionRecorder

    seeds = {k: v for k, v in (("seed", seed), ("reset_seed", reset_seed)) if v is not None}
    check_arguments("record_environment", steps=steps, repeat_action=repeat_action, **seeds)
    if env_id.startswith("ogahc_nx/"):
        from ..envs import register_envs

        register_envs()
    check_env_kwargs(gym, env_id, env_kwargs)
    env = _make(gym, env_id, env_kwargs)
    try:
        space = env.observation_space
        custom = (state_key is not None or dims is not None or state_attr is not None
                  or state_fn is not None)
        if not custom:
            _check_space(gym, env_id, space, abstraction)
        sample = _sampler(gym, env.action_space, action_subset, seed)
        if isinstance(env.action_space, gym.spaces.Discrete):
            actions = sorted(action_subset) if action_subset is not None else list(
                range(env.action_space.start, env.action_space.start + env.action_space.n))
        else:
            actions = None
        log = _TransitionLog()
        rec = TransitionRecorder(env, log, state_key=state_key, dims=dims, state_attr=state_attr,
                                 state_fn=state_fn, action_abstraction=hashable)
        rec.reset(seed=seed if reset_seed is None else reset_seed)
        if progress is None:
            progress = steps > 100_000
        action, held = None, 0
        with progress_bar(progress, total=steps, desc=f"recording {env_id}", unit=" steps",
                          unit_scale=True) as bar:
            for _ in range(steps):
                if held == 0:
                    action, held = sample(), repeat_action
                held -= 1
                _, _, terminated, truncated, _ = rec.step(action)
                if terminated or truncated:
                    rec.reset(seed=reset_seed)
                    held = 0
                bar.update(1)
        cells = None if custom or abstraction is not None else _map_cells(env.unwrapped, space)
        episodes = rec.episode_count
        terminal = set(rec.terminal_states)
    finally:
        env.close()
    if self_loops is None:
        self_loops = "keep" if abstraction is None else "drop"
    raw = log.transitions
    transitions = abstract_transitions(raw, abstraction=abstraction, actions=action_abstraction,
                                       self_loops=self_loops)
    refuse_only_self_loops(len(raw), transitions, abstraction, what="recorded")
    if abstraction is not None:
        terminal = {abstraction(t) for t in terminal}
    source = {"env": env_id, "steps": steps, "seed": seed, "policy": "uniform random",
              "episodes": episodes}
    for key, value in (("env_kwargs", env_kwargs), ("repeat_action", repeat_action),
                       ("action_subset", action_subset), ("reset_seed", reset_seed)):
        if value is not None and not (key == "repeat_action" and value == 1):
            source[key] = list(value) if key == "action_subset" else (
                dict(value) if key == "env_kwargs" else value)
    preprocessing = None
    if custom or abstraction is not None or action_abstraction != "auto" or self_loops != "keep":
        preprocessing = {"state": describe(abstraction), "state_key": state_key,
                         "dims": None if dims is None else list(dims), "state_attr": state_attr,
                         "actions": action_abstraction if isinstance(action_abstraction, str)
                         else "callable", "self_loops": self_loops,
                         "self_loops_dropped": len(raw) - len(transitions)}
    return transitions, {"source": source, "actions": actions, "cells": cells,
                         "terminal_states": terminal, "abstraction": abstraction,
                         "preprocessing": preprocessing}


#: Keywords of ``gymnasium.make`` itself and their check: (test, what it must be).
_MAKE_KWARGS = {
    "max_episode_steps": (lambda v: v is None or (type(v) is int and v >= 1), "a positive int or null"),
    "disable_env_checker": (lambda v: v is None or type(v) is bool, "true, false or null"),
    "autoreset": (lambda v: type(v) is bool, "true or false"),
    "apply_api_compatibility": (lambda v: v is None or type(v) is bool, "true, false or null"),
    "render_mode": (lambda v: v is None or type(v) is str, "a string or null"),
}


def check_env_kwargs(gym, env_id, env_kwargs):
    """Refuse keyword arguments that ``gymnasium.make`` would take and then crash on.

    The keywords of ``gymnasium.make`` (``max_episode_steps`` ...) are checked by
    :data:`_MAKE_KWARGS`; the others against the defaults of the environment's
    constructor (its signature and the keyword arguments of its registration): a string
    where the default is a bool (``"False"`` is true) or a number is refused, naming the
    keyword. An id Gymnasium does not know is left to ``gymnasium.make`` to report.

    Examples
    --------
    >>> import gymnasium as gym
    >>> from ogahc_nx.analysis.recording import check_env_kwargs
    >>> check_env_kwargs(gym, "FrozenLake-v1", {"is_slippery": False, "map_name": "8x8"})
    >>> check_env_kwargs(gym, "FrozenLake-v1", {"is_slippery": "no"})
    Traceback (most recent call last):
    ...
    ogahc_nx.errors.ParameterError: env_kwargs is_slippery must be true or false (the default of FrozenLake-v1 is True), got 'no'
    """
    for key, value in (env_kwargs or {}).items():
        if key in _MAKE_KWARGS:
            test, what = _MAKE_KWARGS[key]
            if not test(value):
                raise ParameterError(f"env_kwargs {key} must be {what}, got {value!r}", "env_kwargs")
    defaults = _constructor_defaults(gym, env_id)
    for key, value in (env_kwargs or {}).items():
        if key in _MAKE_KWARGS or key not in defaults:
            continue
        default = defaults[key]
        if isinstance(default, bool) and not isinstance(value, bool):
            raise ParameterError(f"env_kwargs {key} must be true or false (the default of "
                                 f"{env_id} is {default}), got {value!r}", "env_kwargs")
        if isinstance(default, (int, float)) and not isinstance(default, bool) and isinstance(value, str):
            raise ParameterError(f"env_kwargs {key} must be a number (the default of "
                                 f"{env_id} is {default!r}), got the string {value!r}")


def _constructor_defaults(gym, env_id):
    """``{keyword: default}`` of an environment's constructor; empty if it cannot be found."""
    import inspect

    try:
        spec = gym.spec(env_id)
        creator = spec.entry_point
        if isinstance(creator, str):
            from gymnasium.envs.registration import load_env_creator

            creator = load_env_creator(creator)
        parameters = inspect.signature(creator).parameters.values()
    except Exception:  # noqa: BLE001 - an unknown id or entry point: gymnasium.make reports it
        return {}
    defaults = {p.name: p.default for p in parameters
                if p.default is not inspect.Parameter.empty}
    defaults.update(spec.kwargs or {})
    return defaults


def refuse_only_self_loops(n_raw, transitions, abstraction, *, what="read"):
    """Raise if dropping self-loops left none of ``n_raw`` transitions (a too coarse abstraction).

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> from ogahc_nx.analysis.recording import refuse_only_self_loops
    >>> refuse_only_self_loops(300, [], ox.KMeansAbstraction(1))
    Traceback (most recent call last):
    ...
    ogahc_nx.errors.ParameterError: all 300 read transitions stay in their abstract state and were dropped as self-loops: the state abstraction (k-means, 1 centre) is too coarse; give more centres or smaller cells, or keep them with self_loops='keep'
    """
    from ..abstractions import describe

    if n_raw and not len(transitions):
        described = describe(abstraction)
        name = "the state abstraction" + (f" ({_describe_text(described)})" if described else "")
        raise ParameterError(
            f"all {n_raw:,} {what} transitions stay in their abstract state and were dropped "
            f"as self-loops: {name} is too coarse; give more centres or smaller cells, or "
            "keep them with {self_loops=}'keep'", "self_loops")


def _describe_text(described):
    if isinstance(described, dict) and described.get("kind") == "kmeans":
        k = described.get("n_states")
        return f"k-means, {k} centre{'' if k == 1 else 's'}"
    if isinstance(described, dict) and described.get("kind") == "grid":
        return f"grid, cells of side {described.get('cell_size')}"
    return str(described)


def _make(gym, env_id, env_kwargs):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            env = gym.make(env_id, **(env_kwargs or {}))
        except gym.error.Error as err:  # its warnings would only repeat the error
            raise ParameterError(f"cannot make environment {env_id!r}: {_plain(err)}"
                                 f"{_module_hint(env_id)}") from None
        except TypeError as err:  # a keyword the environment does not take
            raise ParameterError(f"cannot make environment {env_id!r} with env_kwargs "
                                 f"{env_kwargs}: {err}") from None
    for w in caught:
        warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    return env


def _module_hint(env_id):
    """A hint at Gymnasium's ``module:EnvId`` form when a package named like the id exists."""
    import importlib.util

    if ":" in env_id:
        return ""
    head = env_id.split("/")[0] if "/" in env_id else env_id.split("-")[0]
    for name in dict.fromkeys([head.lower(), head.lower().replace("-", "_")]):
        try:
            found = importlib.util.find_spec(name) is not None
        except (ImportError, ValueError):
            found = False
        if found:
            return (f"; the package {name!r} is installed: its environments are registered "
                    f"when it is imported, try {name}:{env_id}")
    return ""


def _check_space(gym, env_id, space, abstraction):
    spaces = gym.spaces
    if isinstance(space, spaces.Dict):
        raise ParameterError(
            f"environment {env_id!r} has a Dict observation space (keys "
            f"{sorted(map(str, space.spaces))}); choose the state with --state-key KEY "
            "(state_key) or --state-attr NAME (state_attr, an attribute of env.unwrapped "
            "such as MiniGrid's agent_pos)"
        )
    if isinstance(space, spaces.Box) and abstraction is None and np.issubdtype(space.dtype, np.floating):
        raise ParameterError(
            f"environment {env_id!r} has continuous observations (Box, shape {space.shape}); "
            "give a state abstraction: --cell-size H [H ...] (GridAbstraction) or --kmeans N "
            "(KMeansAbstraction)"
        )
    if not isinstance(space, (spaces.Discrete, spaces.MultiDiscrete, spaces.Tuple, spaces.Box)) or (
        isinstance(space, spaces.Tuple) and not all(isinstance(s, spaces.Discrete) for s in space.spaces)
    ):
        raise ParameterError(
            f"environment {env_id!r} has a {type(space).__name__} observation space; "
            "analysing it needs discrete states (Discrete, MultiDiscrete, a Tuple of Discrete), "
            "a state abstraction, --state-key or --state-attr"
        )


def _sampler(gym, space, subset, seed):
    """A function drawing random actions (from ``subset`` if given), seeded by ``seed``."""
    space.seed(seed)
    if subset is None:
        return space.sample
    if not isinstance(space, gym.spaces.Discrete):
        raise ParameterError(f"action_subset needs a Discrete action space, got {space}", "action_subset")
    allowed = list(dict.fromkeys(subset))
    bad = [a for a in allowed if not space.contains(a)]
    if not allowed or bad:
        raise ParameterError(f"action_subset {list(subset)} has actions outside the action space {space}")
    rng = np.random.default_rng(seed)
    return lambda: allowed[int(rng.integers(len(allowed)))]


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
