r"""Transitions held as arrays: one row per transition, as RL libraries keep them.

:func:`from_arrays` takes the observations, actions and next observations of ``n``
transitions (arrays with ``n`` rows, or dicts of such arrays for ``Dict`` observation
spaces), turns each observation into a state and hands the rows
:math:`(s, a, s')` to :func:`~ogahc_nx.transition_graph`, the one place where
transitions are counted. Flags ``terminated`` and ``truncated`` (Gymnasium's meaning)
give the terminal states: the next state of a row that terminated and was not truncated.

:func:`array_states` is the decoding step alone. It follows the order of
:func:`ogahc_nx.observations.state_extractor` (``state_key``, ``dims``, ``one_hot``,
``state_fn``), vectorised over the rows where it can be.
"""
from collections.abc import Hashable, Mapping

import numpy as np

from ..errors import ParameterError
from ..observations import check_dims, hashable, one_hot_indices
from ..sample_graph import transition_graph

__all__ = ["from_arrays", "array_states"]


def from_arrays(observations, actions, next_observations, *, terminated=None, truncated=None,
                state_key=None, dims=None, one_hot=False, state_fn=None, abstraction=None,
                action_abstraction="auto", self_loops=None, action_set=None):
    r"""The sample transition graph of transitions held as arrays.

    Parameters
    ----------
    observations, next_observations : array_like or dict of array_like
        The observation and the next observation of each transition: ``n`` rows
        (``observations[i]`` is the observation of transition ``i``), or, for a ``Dict``
        observation space, a dict of such arrays (then give ``state_key`` or
        ``state_fn``). Rows of one component (shape ``(n,)`` or ``(n, 1)``) give scalar
        states; longer rows give tuples (nested tuples for images).
    actions : array_like
        The action of each transition: shape ``(n,)``, ``(n, 1)`` (scalar actions) or
        ``(n, d)`` (tuples).
    terminated, truncated : array_like of bool, optional
        Per transition: the episode ended by termination (a terminal state was reached),
        or was cut off (a time limit). The next states of the rows with ``terminated``
        and not ``truncated`` are the terminal states, kept in
        ``G.graph["terminal_states"]``. Booleans, or numbers that are 0 or 1.
    state_key : hashable, optional
        For dict observations: the entry that is the state.
    dims : sequence of int, optional
        Keep these components of each observation row.
    one_hot : bool, default False
        Rows are one-hot vectors: the state is the index of the one. A row that is not
        one-hot is an error naming it.
    state_fn : callable, optional
        ``state_fn(observation) -> hashable state``, applied to each row (after
        ``state_key``, ``dims`` and ``one_hot``); for dict observations without
        ``state_key`` it gets ``{key: value}`` of one row.
    abstraction : GridAbstraction, KMeansAbstraction or callable, optional
        Maps the states to abstract states (:mod:`ogahc_nx.abstractions`); an unfitted
        :class:`~ogahc_nx.KMeansAbstraction` is fitted on all states first.
    action_abstraction : {"auto", "none", "sign", "grid"} or callable, default "auto"
        Labels of the actions (:func:`ogahc_nx.abstractions.action_abstraction`).
    self_loops : {"keep", "drop"}, optional
        Default ``"drop"`` with an ``abstraction``, else ``"keep"``.
    action_set : iterable, optional
        The full action set (``actions=`` of :func:`~ogahc_nx.transition_graph`).

    Returns
    -------
    G : networkx.DiGraph
        The sample transition graph, as :func:`~ogahc_nx.transition_graph` builds it,
        with ``G.graph["terminal_states"]`` (a set; only with ``terminated``).

    Raises
    ------
    ogahc_nx.ParameterError
        If the arrays have different numbers of rows, a flag is not boolean, an option
        does not fit the observations, a row is not one-hot (named), or no transition is
        left. An exception raised by ``state_fn`` propagates.

    Notes
    -----
    Integer states and actions (scalars, without an abstraction, action labels or
    dropped self-loops) go to :func:`~ogahc_nx.transition_graph` as one ``(n, 3)``
    integer array, its vectorised path (a million rows in about 0.1 s); other rows as
    tuples. Both give the same graph.

    See Also
    --------
    from_replay_buffer : the arrays of a Stable-Baselines3 replay buffer.
    from_episodes : episode records (Minari's ``EpisodeData``).

    Examples
    --------
    >>> import numpy as np
    >>> import ogahc_nx as ox
    >>> obs = np.eye(3, dtype=np.float32)[[0, 1, 2, 1]]  # one-hot rows
    >>> nxt = np.eye(3, dtype=np.float32)[[1, 2, 1, 0]]
    >>> G = ox.from_arrays(obs, [1, 1, 0, 0], nxt, one_hot=True,
    ...                    terminated=[False, False, False, True])
    >>> sorted(G.edges(data="action_counts"))
    [(0, 1, {1: 1}), (1, 0, {0: 1}), (1, 2, {1: 1}), (2, 1, {0: 1})]
    >>> G.graph["terminal_states"]
    {0}
    """
    options = dict(state_key=state_key, dims=dims, one_hot=one_hot, state_fn=state_fn,
                   integers=True)
    states = array_states(observations, what="observations", **options)
    next_states = array_states(next_observations, what="next_observations", **options)
    acts = _actions(actions)
    n = len(states)
    for name, values in (("actions", acts), ("next_observations", next_states)):
        if len(values) != n:
            raise ParameterError(f"{name} has {len(values):,} rows, observations {n:,}: one "
                                 "row per transition expected")
    terminal = None
    if terminated is not None:
        ended = _flags(terminated, "terminated", n)
        if truncated is not None:
            ended &= ~_flags(truncated, "truncated", n)
        terminal = set(_take(next_states, np.flatnonzero(ended)))
    elif truncated is not None:
        raise ParameterError("truncated needs terminated (a terminal state is the next state "
                             "of a transition that terminated and was not truncated)")
    plain = (abstraction is None and self_loops in (None, "keep")
             and action_abstraction == "auto")
    if plain and all(isinstance(x, np.ndarray) for x in (states, acts, next_states)):
        # integer states and actions: transition_graph's vectorised path
        raw = np.column_stack([states, acts, next_states]) if n else []
    else:
        from ..abstractions import abstract_transitions

        states, next_states = (x.tolist() if isinstance(x, np.ndarray) else x
                               for x in (states, next_states))
        raw = abstract_transitions(zip(states, _as_list(acts), next_states),
                                   abstraction=abstraction, actions=action_abstraction,
                                   self_loops=self_loops)
    if not len(raw):
        raise ParameterError("no transitions" + (" left: every transition stays in its "
                                                 "(abstract) state" if n else ""))
    G = transition_graph(raw, actions=action_set)
    if terminal is not None:
        if abstraction is not None:
            terminal = {abstraction(t) for t in terminal}
        G.graph["terminal_states"] = {t for t in terminal if t in G}
    return G


def array_states(observations, *, what="observations", state_key=None, dims=None,
                 one_hot=False, state_fn=None, integers=False):
    """The state of each row of ``observations`` (see :func:`from_arrays`), as a list.

    With ``integers``, integer states (scalars) come as an ``int64`` array instead.

    Examples
    --------
    >>> import numpy as np
    >>> from ogahc_nx.io.arrays import array_states
    >>> array_states({"pos": np.array([[1, 7, 3], [2, 8, 4]]), "t": np.array([0, 1])},
    ...              state_key="pos", dims=[0, 2])
    [(1, 3), (2, 4)]
    >>> array_states(np.array([[3], [4]]))
    [3, 4]
    """
    dims = check_dims(dims)
    if not isinstance(one_hot, (bool, np.bool_)):
        raise ParameterError(f"one_hot must be True or False, got {one_hot!r}")
    if state_fn is not None and not callable(state_fn):
        raise ParameterError(f"state_fn must be callable, got {state_fn!r}")
    value = observations
    if isinstance(value, Mapping):
        keys = sorted(map(str, value))
        if state_key is not None:
            if state_key not in value:
                raise ParameterError(f"state_key={state_key!r} is not a key of the {what} "
                                     f"(keys {keys})")
            value = value[state_key]
        elif state_fn is None:
            raise ParameterError(f"{what} are dictionaries (keys {keys}); pass state_key "
                                 "(one entry) or state_fn")
        elif dims is not None or one_hot:
            raise ParameterError("dims and one_hot need one array of observations: pass "
                                 "state_key for a dict")
        else:
            arrays = {k: np.asarray(v) for k, v in value.items()}
            lengths = {len(v) for v in arrays.values()}
            if len(lengths) != 1:
                raise ParameterError(f"the arrays of the {what} have different lengths "
                                     f"{ {k: len(v) for k, v in arrays.items()} }")
            n = lengths.pop()
            return _applied(state_fn, ({k: v[i] for k, v in arrays.items()} for i in range(n)))
    elif state_key is not None:
        raise ParameterError(f"state_key={state_key!r} needs dict {what}, got "
                             f"{type(value).__name__}")
    arr = np.asarray(value)
    if arr.ndim == 0:
        raise ParameterError(f"{what} must hold one row per transition, got a scalar {arr!r}")
    if dims is not None:
        if arr.ndim != 2:
            raise ParameterError(f"dims needs {what} as vectors (shape (n, k)), got shape "
                                 f"{arr.shape}")
        k = arr.shape[1]
        if any(not -k <= i < k for i in dims):
            raise ParameterError(f"dims must index the {k} components of the {what} "
                                 f"(0 .. {k - 1}), got {list(dims)}")
        arr = arr[:, list(dims)]
    if one_hot:
        arr = one_hot_indices(arr, what=what)
    if state_fn is not None:
        return _applied(state_fn, arr)
    if arr.ndim == 2 and arr.shape[1] == 1:
        arr = arr[:, 0]
    if arr.ndim == 1 and arr.dtype != object:
        if integers and arr.dtype.kind in "iu" and _fits_int64(arr):
            return arr.astype(np.int64, copy=False)
        return arr.tolist()
    if arr.ndim == 2 and arr.dtype != object:
        return list(map(tuple, arr.tolist()))
    states = [hashable(row) for row in arr]
    bad = next((i for i, s in enumerate(states) if not isinstance(s, Hashable)), None)
    if bad is not None:
        raise ParameterError(f"{what} row {bad} is a {type(states[bad]).__name__}, not a "
                             "hashable state: pass state_fn (or state_key for a dict)")
    return states


def _applied(state_fn, rows):
    out = []
    for row in rows:
        s = state_fn(row)
        if not isinstance(s, Hashable):
            raise ParameterError(f"state_fn must return a hashable state, got {s!r}")
        out.append(s)
    return out


def _actions(actions):
    """The actions as a list, or an ``int64`` array if they are integers (scalars)."""
    arr = np.asarray(actions)
    if arr.ndim == 0:
        raise ParameterError(f"actions must hold one row per transition, got a scalar {arr!r}")
    if arr.ndim == 2 and arr.shape[1] == 1:
        arr = arr[:, 0]
    if arr.ndim == 1:
        if arr.dtype.kind in "iu" and _fits_int64(arr):
            return arr.astype(np.int64, copy=False)
        return arr.tolist() if arr.dtype != object else [hashable(x) for x in arr]
    return [hashable(row) for row in arr]


def _fits_int64(arr):
    return arr.dtype.kind == "i" or not arr.size or int(arr.max()) <= np.iinfo(np.int64).max


def _as_list(x):
    return x.tolist() if isinstance(x, np.ndarray) else x


def _take(values, rows):
    if isinstance(values, np.ndarray):
        return values[rows].tolist()
    return [values[i] for i in rows.tolist()]


def _flags(values, name, n):
    """``values`` as a boolean array of ``n`` rows (booleans, or numbers 0 and 1)."""
    arr = np.asarray(values)
    if arr.ndim == 2 and arr.shape[1] == 1:
        arr = arr[:, 0]
    if arr.ndim != 1 or len(arr) != n:
        raise ParameterError(f"{name} must hold one flag per transition ({n:,}), got shape "
                             f"{arr.shape}")
    if arr.dtype.kind == "b":
        return arr.copy()
    if arr.dtype.kind in "iuf":
        bad = (arr != 0) & (arr != 1)
        if not bad.any():
            return arr == 1
        i = int(np.flatnonzero(bad)[0])
        raise ParameterError(f"{name} must be booleans (or 0 and 1), got {arr[i].item()!r} in "
                             f"row {i}")
    raise ParameterError(f"{name} must be booleans (or 0 and 1), got {arr.dtype} values")
