r"""From observations to states: a key of a dict, components of a vector, an abstraction.

:func:`state_extractor` composes the steps the recorder, the episode readers and the
command line share, in this order:

1. ``state_key``: the entry ``obs[state_key]`` of a dict observation (Gymnasium's
   ``spaces.Dict``, e.g. MiniGrid's ``{"image", "direction", "mission"}``);
2. ``dims``: the components ``value[dims]`` of a vector;
3. ``one_hot``: a one-hot vector as the index of its one (:func:`one_hot_index`);
4. ``state_fn``: any function of what is left;
5. ``abstraction``: a :class:`~ogahc_nx.GridAbstraction`, a fitted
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
import importlib
import os
import sys
from collections.abc import Hashable, Mapping
from numbers import Integral

import numpy as np

from .errors import ObservationError, ParameterError

__all__ = ["state_extractor", "check_observation_space", "check_dims", "hashable",
           "one_hot_index", "one_hot_indices", "load_state_fn", "observation_decoder"]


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


def one_hot_indices(rows, *, what="observations"):
    """The index of the one in each one-hot row of ``rows`` (a 2-D array).

    A one-hot row holds a single 1 and zeros elsewhere (booleans, integers or floats);
    the index of the 1 is its state.

    Parameters
    ----------
    rows : array_like of shape (n, k)
        One row per observation.
    what : str, default "observations"
        How the rows are named in an error (``"observations row 3"``).

    Returns
    -------
    numpy.ndarray of int64, shape (n,)

    Raises
    ------
    ogahc_nx.ParameterError
        If ``rows`` is not 2-D and numeric, or a row is not one-hot; the message names
        the first such row and shows it.

    Examples
    --------
    >>> from ogahc_nx.observations import one_hot_indices
    >>> one_hot_indices([[0, 1, 0], [1, 0, 0], [0, 0, 1]]).tolist()
    [1, 0, 2]
    >>> one_hot_indices([[0, 1, 0], [0, 1, 1]])
    Traceback (most recent call last):
    ...
    ogahc_nx.errors.ParameterError: one_hot: observations row 1 is not one-hot: [0, 1, 1] (one 1 and zeros elsewhere expected)
    """
    arr = np.asarray(rows)
    if arr.ndim != 2 or arr.dtype.kind not in "biuf":
        raise ParameterError(f"one_hot needs {what} as rows of numbers (shape (n, k)), got "
                             f"{'shape ' + str(arr.shape) if arr.dtype.kind in 'biuf' else arr.dtype}", "one_hot")
    ones = arr == 1
    good = (ones.sum(axis=1) == 1) & ((ones | (arr == 0)).all(axis=1))
    if not good.all():
        i = int(np.flatnonzero(~good)[0])
        row = arr[i].tolist()
        shown = repr(row) if len(row) <= 20 else repr(row[:20])[:-1] + f", ... ({len(row)} values)]"
        raise ParameterError(f"one_hot: {what} row {i} is not one-hot: {shown} (one 1 and "
                             "zeros elsewhere expected)", "one_hot")
    return ones.argmax(axis=1).astype(np.int64)


def one_hot_index(observation):
    """The index of the one of a one-hot vector (a tuple or 1-D array).

    Examples
    --------
    >>> from ogahc_nx.observations import one_hot_index
    >>> one_hot_index((0, 0, 1, 0))
    2
    >>> one_hot_index((0, 2, 0))
    Traceback (most recent call last):
    ...
    ogahc_nx.errors.ObservationError: one_hot: the observation (0, 2, 0) is not one-hot (one 1 and zeros elsewhere expected)
    """
    arr = np.asarray(observation)
    if arr.ndim == 1 and arr.dtype.kind in "biuf":
        ones = arr == 1
        if ones.sum() == 1 and (ones | (arr == 0)).all():
            return int(ones.argmax())
    if arr.ndim == 0:
        raise ObservationError(f"one_hot: the observation {_shown(observation)} is a single "
                               "value, not a one-hot vector (of a log file, give the vector's "
                               "columns as the state columns, one per component)", observation, "one_hot")
    raise ObservationError(f"one_hot: the observation {_shown(observation)} is not one-hot "
                           "(one 1 and zeros elsewhere expected)", observation, "one_hot")


def _shown(x, limit=80, raw=False):
    text = repr(x if raw else hashable(x))
    return text if len(text) <= limit else text[:limit] + "..."


def load_state_fn(spec):
    """The state function named ``"MODULE:FUNCTION"``, wrapped so that its failures are user errors.

    ``MODULE`` is imported as Python imports it (from ``sys.path``, ``PYTHONPATH`` and the
    current directory); ``FUNCTION`` may be dotted (``module:Class.method``). The function
    gets one observation and must return a hashable state. Calls that raise, or return an
    unhashable value, raise :class:`~ogahc_nx.errors.ObservationError` naming the
    function, the observation and the error.

    Raises
    ------
    ogahc_nx.ParameterError
        If ``spec`` is not ``MODULE:FUNCTION``, the module cannot be imported (the
        message says why), it has no such attribute, or the attribute is not callable.

    Examples
    --------
    >>> from ogahc_nx.observations import load_state_fn
    >>> f = load_state_fn("math:floor")
    >>> f(2.7)
    2
    >>> f("a")
    Traceback (most recent call last):
    ...
    ogahc_nx.errors.ObservationError: state_fn math:floor raised TypeError on the observation 'a': must be real number, not str
    >>> load_state_fn("no_such_module_here:f")
    Traceback (most recent call last):
    ...
    ogahc_nx.errors.ParameterError: state_fn no_such_module_here:f: cannot import no_such_module_here (ModuleNotFoundError: No module named 'no_such_module_here'); is it on PYTHONPATH or in the current directory?
    """
    if not isinstance(spec, str):
        raise ParameterError(f"state_fn must be MODULE:FUNCTION, got {spec!r}", "state_fn")
    module_name, sep, name = spec.partition(":")
    if not sep or not module_name.strip() or not name.strip():
        raise ParameterError(f"state_fn must be MODULE:FUNCTION (e.g. mystates:position), "
                             f"got {spec!r}", "state_fn")
    cwd_added = os.getcwd() not in sys.path and "" not in sys.path
    if cwd_added:  # the command line's sys.path[0] is the script's directory, not the cwd
        sys.path.append(os.getcwd())
    try:
        module = importlib.import_module(module_name)
    except Exception as err:
        raise ParameterError(f"state_fn {spec}: cannot import {module_name} "
                             f"({type(err).__name__}: {err}); is it on PYTHONPATH or in the "
                             "current directory?", "state_fn") from None
    finally:
        if cwd_added:
            sys.path.remove(os.getcwd())
    fn = module
    for part in name.split("."):
        if not hasattr(fn, part):
            raise ParameterError(f"state_fn {spec}: {module_name} has no attribute {name!r}",
                                 "state_fn")
        fn = getattr(fn, part)
    if not callable(fn):
        raise ParameterError(f"state_fn {spec}: {name} is not callable, got "
                             f"{type(fn).__name__}", "state_fn")

    def state_fn(observation):
        try:
            s = fn(observation)
        except Exception as err:
            raise ObservationError(f"state_fn {spec} raised {type(err).__name__} on the "
                                   f"observation {_shown(observation)}: {err}",
                                   observation, "state_fn") from None
        if not isinstance(s, Hashable):
            raise ObservationError(f"state_fn {spec} returned {_shown(s, raw=True)} for the "
                                   f"observation "
                                   f"{_shown(observation)}: a state must be hashable (a "
                                   "number, string or tuple)", observation, "state_fn")
        return s

    state_fn.__name__ = spec
    return state_fn


def observation_decoder(*, one_hot=False, state_fn=None):
    """One function of an observation: its one-hot index (if ``one_hot``), then ``state_fn``.

    None if there is nothing to do. The order is that of :func:`state_extractor`.

    Examples
    --------
    >>> from ogahc_nx.observations import observation_decoder
    >>> decode = observation_decoder(one_hot=True, state_fn=lambda i: i // 2)
    >>> decode((0, 0, 0, 1)), observation_decoder() is None
    (1, True)
    """
    if state_fn is not None and not callable(state_fn):
        raise ParameterError(f"state_fn must be callable, got {state_fn!r}", "state_fn")
    if not one_hot:
        return state_fn
    if state_fn is None:
        return one_hot_index

    def decode(observation):
        try:
            return state_fn(one_hot_index(observation))
        except ObservationError as err:  # name the observation, not its index
            raise ObservationError(err.template, observation, err.parameters) from None

    decode.__name__ = f"one_hot+{getattr(state_fn, '__name__', 'state_fn')}"
    return decode


def state_extractor(*, state_key=None, dims=None, state_fn=None, abstraction=None,
                    one_hot=False):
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
    one_hot : bool, default False
        Take a one-hot vector (after ``state_key`` and ``dims``) as the index of its one
        (:func:`one_hot_index`); a vector that is not one-hot is an error.

    Returns
    -------
    callable
        Raises TypeError/ValueError naming the option when an observation does not fit
        (a dict without ``state_key``, a dict with no ``state_key`` or ``state_fn``,
        ``dims`` out of range, an unhashable state).
    """
    dims = check_dims(dims)
    if not isinstance(one_hot, (bool, np.bool_)):
        raise ParameterError(f"one_hot must be True or False, got {one_hot!r}", "one_hot")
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
        if one_hot:
            value = one_hot_index(value)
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
