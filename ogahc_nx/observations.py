r"""From observations to states: a key of a dict, components of a vector, an abstraction.

:func:`state_extractor` composes the steps the recorder, the episode readers and the
command line share, in this order:

1. ``state_key``: the entry ``obs[state_key]`` of a dict observation (Gymnasium's
   ``spaces.Dict``, e.g. MiniGrid's ``{"image", "direction", "mission"}``);
2. ``dims``: the components ``value[dims]`` of a vector;
3. ``state_fn``: any function of what is left;
4. ``abstraction``: a :class:`~ogahc_nx.GridAbstraction`, a fitted
   :class:`~ogahc_nx.KMeansAbstraction` or any callable; without one the value is only
   made hashable (:func:`hashable`: numpy scalars -> Python numbers, arrays -> tuples).

:func:`check_observation_space` validates ``state_key`` and ``dims`` against a Gymnasium
space up front, so that a wrong option fails with a message naming it, not at the first
step.

Examples
--------
>>> import numpy as np
>>> from ogahc_nx.observations import state_extractor
>>> f = state_extractor(state_key="pos", dims=[0, 2])
>>> f({"pos": np.array([1, 7, 3]), "mission": "go"})
(1, 3)
"""
from collections.abc import Hashable, Mapping
from numbers import Integral

import numpy as np

from .errors import ParameterError

__all__ = ["state_extractor", "check_observation_space", "check_dims", "hashable"]


def hashable(x):
    """A logged value as a hashable state or action.

    numpy scalars become Python scalars, arrays and lists (nested) tuples; anything else
    is returned as it is (and may still be unhashable, e.g. a dict: callers check).

    Parameters
    ----------
    x : object
        An observation or action as an environment or a log gives it.

    Returns
    -------
    object
        ``x`` as a Python scalar or (nested) tuple.

    Examples
    --------
    >>> import numpy as np
    >>> from ogahc_nx.observations import hashable
    >>> hashable(np.int64(3)), hashable(np.array([[0, 1], [2, 3]])), hashable([1, [2]])
    (3, ((0, 1), (2, 3)), (1, (2,)))
    """
    if isinstance(x, np.ndarray):
        x = x.tolist()
    elif isinstance(x, np.generic):
        return x.item()
    if isinstance(x, list):
        return tuple(hashable(v) for v in x)
    return x


def check_dims(dims, name="dims"):
    """``dims`` as a tuple of ints (None stays None)."""
    if dims is None:
        return None
    if isinstance(dims, (Integral, np.integer)) and not isinstance(dims, bool):
        dims = [dims]
    try:
        out = tuple(dims)
    except TypeError:
        raise ParameterError(f"{name} must be a sequence of ints, got {dims!r}") from None
    if not out or not all(isinstance(i, (Integral, np.integer)) and not isinstance(i, bool) for i in out):
        raise ParameterError(f"{name} must be a non-empty sequence of ints, got {dims!r}")
    return tuple(int(i) for i in out)


def state_extractor(*, state_key=None, dims=None, state_fn=None, abstraction=None):
    """A function ``obs -> hashable state`` (see the module notes for the order of steps).

    Parameters
    ----------
    state_key : hashable, optional
        Take ``obs[state_key]`` of a dict observation.
    dims : sequence of int, optional
        Keep these components of a vector (after ``state_key``).
    state_fn : callable, optional
        Applied next.
    abstraction : callable, optional
        Applied last (a fitted abstraction).

    Returns
    -------
    callable
        Raises TypeError/ValueError naming the option when an observation does not fit
        (a dict without ``state_key``, a dict with no ``state_key`` or ``state_fn``,
        ``dims`` out of range, an unhashable state).
    """
    dims = check_dims(dims)
    if state_fn is not None and not callable(state_fn):
        raise ParameterError(f"state_fn must be callable, got {state_fn!r}", "state_fn")
    if abstraction is not None and not callable(abstraction):
        raise ParameterError(f"abstraction must be callable, got {abstraction!r}", "abstraction")
    if getattr(abstraction, "centers_", True) is None:
        raise ParameterError(
            "the KMeansAbstraction is not fitted: call fit(X) on observations first"
        )

    def extract(obs):
        value = obs
        if state_key is not None:
            if not isinstance(value, Mapping):
                raise ParameterError(
                    f"state_key={state_key!r} needs dict observations, got {type(obs).__name__}", "state_key"
                )
            if state_key not in value:
                raise ParameterError(
                    f"state_key={state_key!r} is not a key of the observation "
                    f"(keys {sorted(map(str, value))})", "state_key"
                )
            value = value[state_key]
        if dims is not None:
            arr = np.asarray(value)
            if arr.ndim != 1:
                raise ParameterError(
                    f"dims needs vector observations, got shape {arr.shape}"
                    + ("" if state_key is not None or not isinstance(value, Mapping)
                       else " (a dict: give state_key)")
                )
            bad = [i for i in dims if not -arr.size <= i < arr.size]
            if bad:
                raise ParameterError(
                    f"dims must index the {arr.size} components of the observation "
                    f"(0 .. {arr.size - 1}), got {list(dims)}", "dims"
                )
            value = arr[list(dims)]
        if state_fn is not None:
            value = state_fn(value)
        elif isinstance(value, Mapping) and abstraction is None:
            raise ParameterError(
                f"observations are dictionaries (keys {sorted(map(str, value))}); pass "
                "state_key (one entry), state_fn or, for an environment, state_attr"
            )
        if abstraction is not None:
            s = abstraction(value)
        elif state_fn is not None:
            s = value
            if not isinstance(s, Hashable):
                raise ParameterError(f"state_fn must return a hashable state, got {s!r}", "state_fn")
        else:
            s = hashable(value)
            if isinstance(s, tuple):  # e.g. a tuple of numpy ints read with state_attr
                s = tuple(hashable(x) for x in s)
        if not isinstance(s, Hashable):
            raise ParameterError(f"the state {s!r} is not hashable; pass state_fn or an abstraction")
        return s

    return extract


def check_observation_space(space, *, state_key=None, dims=None):
    """Check ``state_key`` and ``dims`` against a Gymnasium observation space.

    Returns the space the state is read from (the entry of a Dict space, or ``space``).

    Raises
    ------
    ValueError
        If ``state_key`` is given for a space that is not a Dict, or names no entry of
        it; if ``dims`` is given for a space that is not a 1-D Box/MultiDiscrete or is
        out of its range.

    Examples
    --------
    >>> import gymnasium as gym
    >>> from ogahc_nx.observations import check_observation_space
    >>> check_observation_space(gym.spaces.Box(0, 1, (2,)), state_key="observation")
    Traceback (most recent call last):
    ...
    ogahc_nx.errors.ParameterError: state_key='observation' needs a Dict observation space, got Box(0.0, 1.0, (2,), float32)
    """
    import gymnasium as gym

    dims = check_dims(dims)
    sub = space
    if state_key is not None:
        if not isinstance(space, gym.spaces.Dict):
            raise ParameterError(f"state_key={state_key!r} needs a Dict observation space, got {space}", "state_key")
        if state_key not in space.spaces:
            raise ParameterError(
                f"state_key={state_key!r} is not a key of the observation space "
                f"(keys {sorted(map(str, space.spaces))})", "state_key"
            )
        sub = space.spaces[state_key]
    if dims is not None:
        shape = getattr(sub, "shape", None)
        if not isinstance(sub, (gym.spaces.Box, gym.spaces.MultiDiscrete)) or shape is None or len(shape) != 1:
            hint = " (give state_key for a Dict space)" if isinstance(sub, gym.spaces.Dict) else ""
            raise ParameterError(f"dims needs a 1-D Box or MultiDiscrete space, got {sub}{hint}", "dims")
        bad = [i for i in dims if not -shape[0] <= i < shape[0]]
        if bad:
            raise ParameterError(
                f"dims must index the {shape[0]} components of the observation "
                f"(0 .. {shape[0] - 1}), got {list(dims)}", "dims"
            )
    return sub
