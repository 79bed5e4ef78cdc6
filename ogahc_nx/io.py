r"""Read sample transition graphs (Section 3.1) from files and episode records.

Transitions logged by an agent are usually kept in files. :func:`read_transitions` turns
such a file into the sample transition graph of Section 3.1 without ever holding the rows
as Python objects: the file is read in chunks of ``chunk_size`` rows, every state and
action column is coded to integers per chunk (integer columns are their own codes) and
the triples :math:`(s, a, s')` are counted in a vectorised pass. Only the distinct
triples, with their counts, become Python objects. :func:`iter_transition_chunks` hands
out the same chunks for code that streams transitions itself.

Two layouts are understood:

* **transition rows**: one row per transition, with columns for the state, the action and
  the successor state (``state``, ``action``, ``next_state`` by default);
* **episode rows**: one row per time step with an ``episode`` column and no successor
  column; consecutive rows of one episode make the transitions
  :math:`(s_t, a_t, s_{t+1})`.

:func:`from_episodes` does the same for episode records shaped like Minari's
``EpisodeData`` (``observations`` with one more entry than ``actions``), so Minari data
sets load without Minari being a dependency.

Formats: CSV and TSV (streamed by pyarrow when the ``io`` extra is installed, else by the
standard :mod:`csv` module, slower), Parquet (a file, or a directory read as one data
set; needs the ``io`` extra), JSON Lines and NumPy ``.npz`` (only NumPy).
"""
import csv
import json
import math
import os
from collections.abc import Hashable, Mapping
from numbers import Integral, Real

import networkx as nx
import numpy as np

from .sample_graph import _add_counts, add_transitions

__all__ = [
    "TransitionFileError",
    "read_transitions",
    "iter_transition_chunks",
    "episode_transitions",
    "from_episodes",
]

#: Default number of rows per chunk.
DEFAULT_CHUNK_SIZE = 1 << 18

_FORMATS = {
    ".csv": "csv",
    ".tsv": "tsv",
    ".tab": "tsv",
    ".jsonl": "jsonl",
    ".ndjson": "jsonl",
    ".npz": "npz",
    ".parquet": "parquet",
    ".pq": "parquet",
}
_FORMAT_NAMES = ("csv", "tsv", "jsonl", "npz", "parquet")


class TransitionFileError(ValueError):
    """A transition file cannot be read as transitions.

    The message names the file, the line (text formats, counted from 1 with the header as
    line 1) or row (binary formats, counted from 0) and the column. They are also kept as
    attributes.

    Attributes
    ----------
    path : str
        The file (for a Parquet data set: the file inside it).
    location : str or None
        ``"line N"`` or ``"row N"``, or None if the problem concerns the whole file.
    column : str or None
        The column concerned, if any.
    """

    def __init__(self, path, problem, *, location=None, column=None):
        self.path = os.fspath(path)
        self.location = location
        self.column = column
        where = [self.path]
        if location is not None:
            where.append(location)
        if column is not None:
            where.append(f"column {column!r}")
        super().__init__(f"{', '.join(where)}: {problem}")


# --------------------------------------------------------------------------------------
# Public functions
# --------------------------------------------------------------------------------------


def read_transitions(
    path,
    *,
    format=None,
    state="state",
    action="action",
    next_state=None,
    reward=None,
    episode=None,
    graph=None,
    actions=None,
    chunk_size=DEFAULT_CHUNK_SIZE,
):
    r"""Read a sample transition graph from a file of transitions.

    Parameters
    ----------
    path : str or os.PathLike
        A CSV, TSV, JSON Lines, ``.npz`` or Parquet file, or a directory of Parquet files
        (read as one data set, files in the order of their paths).
    format : {"csv", "tsv", "jsonl", "npz", "parquet"}, optional
        By default from the file's extension (``.csv``, ``.tsv``/``.tab``,
        ``.jsonl``/``.ndjson``, ``.npz``, ``.parquet``/``.pq``; a directory is Parquet).
    state : str or list of str, default "state"
        The state column, or several columns whose values form tuple states
        (``state=["x", "y"]`` gives states ``(x, y)``). In a ``.npz`` file a 2-D member also
        gives tuple states (one per row).
    action : str, default "action"
        The action column.
    next_state : str or list of str, optional
        The successor state column(s), matching ``state``: by default ``"next_state"`` for a
        single state column; required for several state columns. Not allowed with
        ``episode``.
    reward : str, optional
        A reward column. Rewards are not part of the graph (skills are task independent,
        Section 3); the column is only checked (present, numeric, no missing value) here
        and handed out by :func:`iter_transition_chunks`.
    episode : str, optional
        Read episode rows: one row per time step, ``episode`` naming the column that tells
        the episodes apart. See Notes.
    graph : networkx.DiGraph, optional
        Add the transitions to this sample transition graph instead of a new one. It is
        changed only once the whole file has been read and checked: after an error it is
        as it was.
    actions : iterable, optional
        The full action set, added to ``G.graph["actions"]`` (as for
        :func:`~ogahc_nx.transition_graph`).
    chunk_size : int, default 262144
        Rows read and counted at a time. Memory grows with ``chunk_size`` and with the
        number of distinct :math:`(s, a, s')`, not with the length of the file.

    Returns
    -------
    G : networkx.DiGraph
        The sample transition graph (``graph`` if given) with ``"action_counts"`` node and
        edge attributes as built by :func:`~ogahc_nx.transition_graph`. States read from
        integer columns are Python ints, from float columns floats, from string columns
        strings; several state columns give tuples.

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist.
    TransitionFileError
        (a ``ValueError``) If the file cannot be read as transitions: a missing column, a
        column of the wrong type (not integers, floats, strings or booleans, or changing
        type within the file), a missing, empty or NaN value, a ragged row, an empty file
        or one without a single transition. The message names the file, the line or row
        and the column.
    ValueError
        If ``format`` is unknown or the column arguments do not fit together.
    TypeError
        If ``graph`` is not a ``networkx.DiGraph``.
    ImportError
        If reading Parquet and ``pyarrow`` is missing (``ogahc_nx[io]``).

    See Also
    --------
    iter_transition_chunks : the same rows as a stream of chunks.
    from_episodes : transitions from in-memory episode records.

    Notes
    -----
    In episode rows, row :math:`t` and row :math:`t + 1` make the transition
    :math:`(s_t, a_t, s_{t+1})` when both belong to the same episode. The last row of an
    episode has no successor: its action is dropped (it may even be missing), and the
    state is still counted as the successor of the row before it. The last row of each
    chunk is carried over to the next chunk, so the chunk size never changes the result.
    The rows of an episode must be contiguous and in time order: an episode id seen again
    after another episode raises :class:`TransitionFileError`. Episodes may continue
    across the files of a Parquet data set.

    Line numbers of CSV files assume one record per line (no quoted line breaks).

    Examples
    --------
    >>> import json, os, tempfile
    >>> import ogahc_nx as ox
    >>> from ogahc_nx.io import read_transitions
    >>> path = os.path.join(tempfile.mkdtemp(), "steps.jsonl")
    >>> rows = [(0, 0, "r"), (0, 1, "r"), (0, 2, None), (1, 5, "l"), (1, 4, None)]
    >>> with open(path, "w") as f:
    ...     for ep, s, a in rows:
    ...         print(json.dumps({"episode": ep, "state": s, "action": a}), file=f)
    >>> G = read_transitions(path, episode="episode")
    >>> sorted(G.edges(data="action_counts"))
    [(0, 1, {'r': 1}), (1, 2, {'r': 1}), (5, 4, {'l': 1})]
    """
    if graph is None:
        G = nx.DiGraph()
        G.graph["actions"] = set()
    elif not isinstance(graph, nx.DiGraph):
        raise TypeError(f"graph must be a networkx.DiGraph, got {type(graph).__name__}")
    else:
        G = graph
    if actions is not None:
        actions = list(actions)
        for a in actions:
            if not isinstance(a, Hashable):
                raise TypeError(f"actions must be hashable, got {a!r}")
    reader = _TransitionReader(
        path, format, state, action, next_state, reward, episode, chunk_size
    )
    triples = np.empty((0, 3), dtype=np.int64)
    weights = np.empty(0, dtype=np.int64)
    for chunk in reader.chunks():
        # Count in numpy: the chunk's distinct coded triples are merged with those so far.
        if len(chunk.codes):
            triples, weights = _unique_triples(
                np.concatenate([triples, chunk.codes]),
                np.concatenate([weights, np.ones(len(chunk.codes), dtype=np.int64)]),
            )
    if not len(triples):
        raise TransitionFileError(reader.path, "no transitions in the file")
    s_dec, a_dec = reader.state_coder.decode_many, reader.action_coder.decode_many
    s_vals = s_dec(np.concatenate([triples[:, 0], triples[:, 2]]))
    n = len(triples)
    counts = dict(zip(zip(s_vals[:n], a_dec(triples[:, 1]), s_vals[n:]), weights.tolist()))
    # Nothing above touched G: it is updated only now, when the whole file is read.
    G.graph.setdefault("actions", set())
    if actions is not None:
        G.graph["actions"].update(actions)
    _add_counts(G, counts)
    return G


def iter_transition_chunks(
    path,
    *,
    format=None,
    state="state",
    action="action",
    next_state=None,
    reward=None,
    episode=None,
    chunk_size=DEFAULT_CHUNK_SIZE,
):
    r"""Stream the transitions of a file, one chunk at a time, in file order.

    Parameters are as for :func:`read_transitions`.

    Yields
    ------
    chunk : numpy.ndarray or list of tuples
        What :func:`~ogahc_nx.add_transitions` takes: an ``int64`` array of shape
        ``(n, 3)`` (``s, a, s_next``), or ``(n, 4)`` (``s, a, r, s_next``) with ``reward``,
        when all these columns hold integers; otherwise a list of ``(s, a, s_next)`` or
        ``(s, a, r, s_next)`` tuples. A chunk holds at most ``chunk_size`` transitions;
        chunks without a transition are skipped.

    Raises
    ------
    TransitionFileError, FileNotFoundError, ValueError, ImportError
        As for :func:`read_transitions`, when the bad chunk is reached: chunks before it
        have already been yielded.

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> from ogahc_nx.io import iter_transition_chunks
    >>> path = os.path.join(tempfile.mkdtemp(), "walk.npz")
    >>> np.savez(path, state=[0, 1, 2, 1], action=[1, 1, 0, 0], next_state=[1, 2, 1, 0])
    >>> for chunk in iter_transition_chunks(path, chunk_size=3):
    ...     print(chunk.tolist())
    [[0, 1, 1], [1, 1, 2], [2, 0, 1]]
    [[1, 0, 0]]
    """
    reader = _TransitionReader(
        path, format, state, action, next_state, reward, episode, chunk_size
    )
    for chunk in reader.chunks():
        codes = chunk.codes
        if len(codes) == 0:
            continue
        s_id, a_id = reader.state_coder.identity, reader.action_coder.identity
        r = chunk.rewards
        if s_id and a_id and (r is None or r.dtype.kind in "iu"):
            if r is None:
                yield codes
            else:
                yield np.column_stack([codes[:, 0], codes[:, 1], r, codes[:, 2]])
            continue
        s_vals = reader.state_coder.decode_many(np.concatenate([codes[:, 0], codes[:, 2]]))
        n = len(codes)
        a_vals = reader.action_coder.decode_many(codes[:, 1])
        if r is None:
            yield list(zip(s_vals[:n], a_vals, s_vals[n:]))
        else:
            yield list(zip(s_vals[:n], a_vals, r.tolist(), s_vals[n:]))


def episode_transitions(episodes, *, state_fn=None):
    r"""Generate the transitions of episode records shaped like Minari's ``EpisodeData``.

    Parameters
    ----------
    episodes : iterable
        Episode records, as objects with attributes or as mappings with keys:
        ``observations`` (one more entry than ``actions``: the last one is the final
        observation), ``actions``, and optionally ``terminations``, ``truncations``,
        ``rewards`` and ``id``. A Minari ``MinariDataset`` (or ``iterate_episodes()``)
        qualifies as it is. Observations may be a sequence or array (numpy rows become
        tuples, numpy scalars Python numbers) or, for dictionary observation spaces, a
        mapping of arrays (then ``state_fn`` is needed).
    state_fn : callable, optional
        ``state_fn(observation) -> hashable`` makes a state of one observation (for a
        mapping of arrays, of the mapping ``{key: value_t}`` of step ``t``). By default
        observations are only made hashable as described.

    Yields
    ------
    transition : tuple
        ``(s_t, a_t, s_{t+1})`` for every step of every episode, in order. Actions are
        made hashable like observations.

    Raises
    ------
    ValueError
        If an episode's ``observations`` do not have one entry more than its ``actions``,
        or ``terminations``/``truncations`` have the wrong length or end the episode
        before its last step. The message names the episode.
    TypeError
        If an episode lacks ``observations`` or ``actions``, if observations are a mapping
        and ``state_fn`` is not given, or a state or action is not hashable.

    Examples
    --------
    >>> import numpy as np
    >>> from ogahc_nx.io import episode_transitions
    >>> episode = {"observations": np.array([[0, 0], [0, 1], [1, 1]]),
    ...            "actions": np.array([3, 2]),
    ...            "terminations": np.array([False, True])}
    >>> list(episode_transitions([episode]))
    [((0, 0), 3, (0, 1)), ((0, 1), 2, (1, 1))]
    """
    for index, ep in enumerate(episodes):
        name = _episode_name(ep, index)
        obs = _episode_field(ep, "observations", name, required=True)
        acts = _episode_field(ep, "actions", name, required=True)
        if isinstance(obs, Mapping):
            if state_fn is None:
                raise TypeError(
                    f"{name}: observations are a mapping of {sorted(map(str, obs))}; "
                    "pass state_fn to turn {key: value} observations into states"
                )
            keys = list(obs)
            n_obs = _common_length(obs, name)
            states = [state_fn({k: obs[k][t] for k in keys}) for t in range(n_obs)]
        else:
            seq = obs.tolist() if isinstance(obs, np.ndarray) and state_fn is None else obs
            if state_fn is None:
                states = [_hashable(o) for o in seq]
            else:
                states = [state_fn(o) for o in seq]
        n_act = len(acts)
        if len(states) != n_act + 1:
            raise ValueError(
                f"{name}: observations must have one entry more than actions "
                f"(the final observation), got {len(states)} observations and {n_act} actions"
            )
        for field in ("terminations", "truncations"):
            flags = _episode_field(ep, field, name, required=False)
            if flags is None:
                continue
            flags = np.asarray(flags, dtype=bool)
            if flags.shape != (n_act,):
                raise ValueError(
                    f"{name}: {field} must have one entry per action ({n_act}), "
                    f"got shape {flags.shape}"
                )
            if n_act and flags[:-1].any():
                t = int(np.flatnonzero(flags[:-1])[0])
                raise ValueError(
                    f"{name}: {field}[{t}] is true before the last step {n_act - 1}; "
                    "an episode must end at its last step"
                )
        action_list = acts.tolist() if isinstance(acts, np.ndarray) else acts
        for t in range(n_act):
            s, a, s_next = states[t], _hashable(action_list[t]), states[t + 1]
            for what, x in (("state", s), ("action", a)):
                if not isinstance(x, Hashable):
                    raise TypeError(f"{name}, step {t}: {what} {x!r} is not hashable")
            yield (s, a, s_next)


def from_episodes(episodes, *, state_fn=None, graph=None, actions=None):
    r"""Build a sample transition graph from episode records (e.g. a Minari data set).

    Parameters
    ----------
    episodes : iterable
        As for :func:`episode_transitions`.
    state_fn : callable, optional
        As for :func:`episode_transitions`.
    graph : networkx.DiGraph, optional
        Add the transitions to this graph instead of a new one. It is changed only when
        all episodes have been read.
    actions : iterable, optional
        The full action set (as for :func:`~ogahc_nx.transition_graph`).

    Returns
    -------
    G : networkx.DiGraph
        The sample transition graph.

    Raises
    ------
    ValueError, TypeError
        As for :func:`episode_transitions`, and ValueError if there is no transition.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> from ogahc_nx.io import from_episodes
    >>> ep = SimpleNamespace(observations=[0, 1, 2], actions=[1, 1])
    >>> G = from_episodes([ep, ep])
    >>> G.edges[0, 1]["action_counts"], G.nodes[1]["action_counts"]
    ({1: 2}, {1: 2})
    """
    if graph is not None and not isinstance(graph, nx.DiGraph):
        raise TypeError(f"graph must be a networkx.DiGraph, got {type(graph).__name__}")
    staging = nx.DiGraph()
    staging.graph["actions"] = set()
    if actions is not None:
        staging.graph["actions"].update(actions)
    n = add_transitions(staging, episode_transitions(episodes, state_fn=state_fn))
    if graph is None:
        if n == 0:
            raise ValueError("episodes hold no transition")
        return staging
    counts = {
        (s, a, t): c
        for s, t, ac in staging.edges(data="action_counts")
        for a, c in ac.items()
    }
    graph.graph.setdefault("actions", set()).update(staging.graph["actions"])
    _add_counts(graph, counts)
    return graph


# --------------------------------------------------------------------------------------
# Episode records
# --------------------------------------------------------------------------------------


def _episode_name(ep, index):
    ep_id = ep.get("id") if isinstance(ep, Mapping) else getattr(ep, "id", None)
    return f"episode {index}" if ep_id is None else f"episode {index} (id {ep_id!r})"


def _episode_field(ep, field, name, *, required):
    if isinstance(ep, Mapping):
        value = ep.get(field)
    else:
        value = getattr(ep, field, None)
    if value is None and required:
        raise TypeError(
            f"{name} has no {field!r}: episodes need 'observations' and 'actions' "
            f"(as attributes or keys), got {type(ep).__name__}"
        )
    return value


def _common_length(obs, name):
    lengths = {k: len(v) for k, v in obs.items()}
    if len(set(lengths.values())) != 1:
        raise ValueError(f"{name}: observation arrays have different lengths {lengths}")
    return next(iter(lengths.values()))


def _hashable(x):
    """numpy scalars → Python scalars, arrays and lists → (nested) tuples."""
    if isinstance(x, np.ndarray):
        x = x.tolist()
    elif isinstance(x, np.generic):
        return x.item()
    if isinstance(x, list):
        return tuple(_hashable(v) for v in x)
    return x


# --------------------------------------------------------------------------------------
# Reading files: chunks of columns
# --------------------------------------------------------------------------------------


class _Chunk:
    """Columns of a run of rows: ``columns[name]`` is a numpy or pyarrow array."""

    __slots__ = ("path", "columns", "first_row", "lines", "unit", "missing")

    def __init__(self, path, columns, first_row, *, lines=None, unit="row", missing=None):
        self.path = path
        self.columns = columns
        self.missing = missing or {}
        self.first_row = first_row
        self.lines = lines  # explicit line numbers (JSON Lines) or None
        self.unit = unit

    def __len__(self):
        return len(next(iter(self.columns.values())))

    def locate(self, i):
        """The line or row of the chunk's ``i``-th row."""
        if self.lines is not None:
            return f"line {int(self.lines[i])}"
        if self.unit == "line":
            return f"line {self.first_row + i + 2}"  # line 1 is the header
        return f"row {self.first_row + i}"

    def error(self, i, column, problem):
        loc = None if i is None else self.locate(i)
        return TransitionFileError(self.path, problem, location=loc, column=column)


class _CodedChunk:
    __slots__ = ("codes", "rewards")

    def __init__(self, codes, rewards):
        self.codes = codes
        self.rewards = rewards


def _resolve_format(path, format):
    if format is not None:
        if not isinstance(format, str) or format.lower() not in _FORMAT_NAMES:
            raise ValueError(f"format must be one of {_FORMAT_NAMES}, got {format!r}")
        return format.lower()
    if os.path.isdir(path):
        return "parquet"
    name = path.lower()
    for suffix in (".gz", ".bz2"):
        if name.endswith(suffix):
            name = name[: -len(suffix)]
    ext = os.path.splitext(name)[1]
    if ext not in _FORMATS:
        raise ValueError(
            f"cannot tell the format of {path!r} from its extension {ext!r}: "
            f"pass format= one of {_FORMAT_NAMES}"
        )
    return _FORMATS[ext]


def _column_list(value, argument):
    if isinstance(value, str):
        return [value]
    if isinstance(value, (list, tuple)) and value and all(isinstance(v, str) for v in value):
        return list(value)
    raise TypeError(f"{argument} must be a column name or a non-empty list of names, got {value!r}")


def _require_pyarrow(what):
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        raise ImportError(
            f"reading {what} files needs pyarrow: pip install 'ogahc_nx[io]'"
        ) from None


class _TransitionReader:
    """Reads a file chunk by chunk and codes it to ``(n, 3)`` integer arrays."""

    def __init__(self, path, format, state, action, next_state, reward, episode, chunk_size):
        path = os.fspath(path)
        self.path = path
        if not os.path.exists(path):
            raise FileNotFoundError(2, "no such transition file", path)
        self.format = _resolve_format(path, format)
        if isinstance(chunk_size, bool) or not isinstance(chunk_size, Integral) or chunk_size < 1:
            raise ValueError(f"chunk_size must be a positive integer, got {chunk_size!r}")
        self.chunk_size = int(chunk_size)
        self.state = _column_list(state, "state")
        if not isinstance(action, str):
            raise TypeError(f"action must be a column name, got {action!r}")
        self.action = action
        if reward is not None and not isinstance(reward, str):
            raise TypeError(f"reward must be a column name or None, got {reward!r}")
        self.reward = reward
        if episode is not None and not isinstance(episode, str):
            raise TypeError(f"episode must be a column name or None, got {episode!r}")
        self.episode = episode
        if episode is not None:
            if next_state is not None:
                raise ValueError(
                    "next_state cannot be given with episode: in episode rows the successor "
                    "is the next row of the same episode"
                )
            self.next_state = None
        elif next_state is None:
            if len(self.state) > 1:
                raise ValueError(
                    f"next_state must be given as a list of {len(self.state)} columns "
                    f"matching state={self.state!r}"
                )
            self.next_state = ["next_state"]
        else:
            self.next_state = _column_list(next_state, "next_state")
            if len(self.next_state) != len(self.state):
                raise ValueError(
                    f"next_state={next_state!r} must have as many columns as state={state!r}"
                )
        needed = list(self.state) + [action]
        if self.next_state:
            needed += self.next_state
        if reward is not None:
            needed.append(reward)
        if episode is not None:
            needed.append(episode)
        self.needed = list(dict.fromkeys(needed))
        as_tuple = not isinstance(state, str)
        self._npz = None
        if self.format == "npz":
            as_tuple = self._expand_npz(as_tuple)
        self.state_coder = _StateCoder(len(self.state), as_tuple)
        self.action_coder = _ValueCoder()
        self.episode_coder = _ValueCoder()
        self.reward_kind = None

    def _expand_npz(self, as_tuple):
        """Load an ``.npz`` archive; split 2-D state members into tuple-state columns."""
        arrays = _load_npz(self.path, self.needed)
        widths = {}
        for group in ([self.state] + ([self.next_state] if self.next_state else [])):
            for name in group:
                if arrays[name].ndim == 2:
                    widths[name] = arrays[name].shape[1]
        for name in self.needed:
            if arrays[name].ndim == 2 and name not in widths:
                raise TransitionFileError(
                    self.path, f"must be 1-D, got shape {arrays[name].shape}", column=name
                )
        if widths:
            if len(self.state) > 1 or (self.next_state and len(self.next_state) > 1):
                name = next(iter(widths))
                raise TransitionFileError(
                    self.path, "a 2-D member cannot be combined with other state columns",
                    column=name,
                )
            groups = [self.state] + ([self.next_state] if self.next_state else [])
            shapes = {g[0]: arrays[g[0]].shape[1:] for g in groups}
            if len(set(shapes.values())) > 1:
                raise TransitionFileError(
                    self.path, f"state and next_state members differ in shape: {shapes}",
                    column=groups[-1][0],
                )
            for g in groups:
                name = g[0]
                arr = arrays.pop(name)
                g[:] = [f"{name}[{j}]" for j in range(arr.shape[1])]
                for j, col in enumerate(g):
                    arrays[col] = arr[:, j]
            as_tuple = True
        self._npz = arrays
        return as_tuple

    # -- raw chunks per format ---------------------------------------------------------

    def _raw_chunks(self):
        fmt = self.format
        if fmt in ("csv", "tsv"):
            return _csv_chunks(self.path, "\t" if fmt == "tsv" else ",", self.needed, self.chunk_size)
        if fmt == "parquet":
            return _parquet_chunks(self.path, self.needed, self.chunk_size)
        if fmt == "jsonl":
            return _jsonl_chunks(self.path, self.needed, self.chunk_size)
        return _npz_chunks(self.path, self._npz, self.chunk_size)

    # -- coding ------------------------------------------------------------------------

    def chunks(self):
        # The last row of the previous chunk: (state, action, episode codes, action
        # missing?, chunk, row), and its reward.
        carry = carry_reward = None
        seen_episodes = set()
        any_rows = False
        for chunk in self._raw_chunks():
            n = len(chunk)
            if n == 0:
                continue
            any_rows = True
            rewards = None
            if self.reward is not None:
                rewards = _reward_values(chunk, self.reward)
                kind = rewards.dtype.kind
                if self.reward_kind is None:
                    self.reward_kind = kind
                elif kind != self.reward_kind and not (kind in "iu" and self.reward_kind == "f"):
                    raise chunk.error(0, self.reward, "the reward column changes type here")
            if self.episode is None:
                s = self.state_coder.encode(chunk, self.state)
                t = self.state_coder.encode(chunk, self.next_state)
                a, _ = self.action_coder.encode(chunk, self.action)
                yield _CodedChunk(np.column_stack([s, a, t]), rewards)
                continue
            # Episode rows.
            s = self.state_coder.encode(chunk, self.state)
            a, a_missing = self.action_coder.encode(chunk, self.action, allow_missing=True)
            e, _ = self.episode_coder.encode(chunk, self.episode)
            self._check_contiguous(chunk, e, carry, seen_episodes)
            same = e[:-1] == e[1:]
            if a_missing is not None:
                bad = a_missing[:-1] & same
                if bad.any():
                    i = int(np.flatnonzero(bad)[0])
                    raise chunk.error(
                        i, self.action,
                        "missing action before the end of the episode (only the last row of "
                        "an episode may lack an action)",
                    )
            if carry is not None:
                c_s, c_a, c_e, c_missing, c_chunk, c_i = carry
                if c_e == e[0]:
                    if c_missing:
                        raise c_chunk.error(
                            c_i, self.action,
                            "missing action before the end of the episode (only the last "
                            "row of an episode may lack an action)",
                        )
                    head = np.array([[c_s, c_a, s[0]]], dtype=np.int64)
                else:
                    head = None
            else:
                head = None
            keep = np.flatnonzero(same)
            codes = np.column_stack([s[keep], a[keep], s[keep + 1]])
            r = rewards[keep] if rewards is not None else None
            if head is not None:
                codes = np.concatenate([head, codes])
                if r is not None:
                    r = np.concatenate([carry_reward, r])
            missing_last = bool(a_missing[-1]) if a_missing is not None else False
            carry = (int(s[-1]), int(a[-1]), int(e[-1]), missing_last, chunk, n - 1)
            carry_reward = rewards[-1:] if rewards is not None else None
            yield _CodedChunk(codes, r)
        if not any_rows:
            raise TransitionFileError(self.path, "the file has no data rows")

    def _check_contiguous(self, chunk, e, carry, seen):
        """Raise if an episode id starts again after another episode."""
        starts = np.flatnonzero(e[1:] != e[:-1]) + 1
        if carry is None or carry[2] != e[0]:
            starts = np.concatenate([[0], starts])
        for i in starts.tolist():
            code = int(e[i])
            if code in seen:
                value = self.episode_coder.decode(code)
                raise chunk.error(
                    i, self.episode,
                    f"episode {value!r} appears again after other episodes; the rows of an "
                    "episode must be contiguous and in time order",
                )
            seen.add(code)


def _unique_triples(triples, weights):
    """Distinct rows of an ``(n, 3)`` int64 array and the sums of their ``weights``."""
    lo = triples.min(axis=0)
    span = (triples.max(axis=0) - lo + 1).tolist()
    if span[0] * span[1] * span[2] < 2**62:
        shifted = triples - lo
        key = (shifted[:, 0] * span[1] + shifted[:, 1]) * span[2] + shifted[:, 2]
        uniq, inverse = np.unique(key, return_inverse=True)
        rest, t = np.divmod(uniq, span[2])
        s, a = np.divmod(rest, span[1])
        rows = np.column_stack([s, a, t]) + lo
    else:
        rows, inverse = np.unique(triples, axis=0, return_inverse=True)
    sums = np.bincount(inverse.reshape(-1), weights=weights, minlength=len(rows))
    return rows, np.rint(sums).astype(np.int64)


def _reward_values(chunk, column):
    arr, _ = _to_numpy(chunk, column, allow_missing=False)
    if arr.dtype.kind not in "iuf":
        raise chunk.error(0, column, f"rewards must be numbers, got {_describe(arr)}")
    return arr


# --------------------------------------------------------------------------------------
# Coding column values to integers
# --------------------------------------------------------------------------------------

_KIND_NAMES = {"i": "integers", "u": "integers", "f": "floats", "b": "booleans", "U": "strings",
               "O": "strings"}


def _describe(arr):
    return _KIND_NAMES.get(arr.dtype.kind, f"values of dtype {arr.dtype}")


def _pa_kind(typ):
    import pyarrow as pa

    if pa.types.is_dictionary(typ):
        typ = typ.value_type
    if pa.types.is_integer(typ):
        return "i"
    if pa.types.is_floating(typ):
        return "f"
    if pa.types.is_boolean(typ):
        return "b"
    if pa.types.is_string(typ) or pa.types.is_large_string(typ):
        return "O"
    if pa.types.is_null(typ):
        return None
    return str(typ)


def _to_numpy(chunk, column, *, allow_missing):
    """The column as a numpy array (int64, float64, bool or object of str) + missing mask.

    Missing values (null, empty, NaN) raise unless ``allow_missing``; then they are
    returned as a mask (None if there are none) and replaced by a placeholder.
    """
    arr = chunk.columns[column]
    missing = chunk.missing.get(column)
    if isinstance(arr, np.ndarray):
        kind = arr.dtype.kind
        if kind in "iu":
            if kind == "u" and arr.size and arr.max() > np.iinfo(np.int64).max:
                raise chunk.error(int(np.argmax(arr)), column, "integer too large for int64")
            out = arr.astype(np.int64, copy=False)
        elif kind == "f":
            out = arr.astype(np.float64, copy=False)
            bad = np.isnan(out)
            if bad.any():
                missing = bad if missing is None else (missing | bad)
        elif kind == "b":
            out = arr
        elif kind in "US":
            out = arr.astype(str).astype(object) if kind == "S" else arr.astype(object)
            bad = out == ""
            if bad.any():
                missing = bad if missing is None else (missing | bad)
        elif kind == "O":
            out = arr
        else:
            raise chunk.error(
                None, column, f"has dtype {arr.dtype}: expected integers, floats, strings or booleans"
            )
    else:  # pyarrow array
        import pyarrow as pa
        import pyarrow.compute as pc

        kind = _pa_kind(arr.type)
        if kind is None:  # all null
            raise chunk.error(0, column, "missing value")
        if len(kind) > 1:
            raise chunk.error(
                None, column, f"has type {kind}: expected integers, floats, strings or booleans"
            )
        if arr.null_count:
            missing = arr.is_null().to_numpy(zero_copy_only=False)
        if kind == "O":
            if pa.types.is_dictionary(arr.type):
                arr = arr.cast(arr.type.value_type)
            empty = pc.equal(arr, "").fill_null(False).to_numpy(zero_copy_only=False)
            if empty.any():
                missing = empty if missing is None else (missing | empty)
            out = _StringColumn(arr)
        else:
            if pa.types.is_dictionary(arr.type):
                arr = arr.cast(arr.type.value_type)
            if missing is not None:
                fill = {"i": 0, "f": 0.0, "b": False}[kind]
                arr = arr.fill_null(fill)
            out = arr.to_numpy(zero_copy_only=False)
            if kind == "i":
                out = out.astype(np.int64, copy=False)
            elif kind == "f":
                out = out.astype(np.float64, copy=False)
                nan = np.isnan(out)
                if nan.any():
                    missing = nan if missing is None else (missing | nan)
    if missing is not None and not allow_missing:
        i = int(np.flatnonzero(missing)[0])
        raise chunk.error(i, column, "missing value (empty, null or NaN)")
    return out, missing


class _StringColumn:
    """A pyarrow string array, coded with ``dictionary_encode`` (no Python str per row)."""

    __slots__ = ("arr",)
    dtype = np.dtype(object)

    def __init__(self, arr):
        self.arr = arr

    def __len__(self):
        return len(self.arr)


def _local_codes(values):
    """``(uniques list, inverse int64 array)`` of a numpy array or a :class:`_StringColumn`."""
    if isinstance(values, _StringColumn):
        enc = values.arr.dictionary_encode()
        indices = enc.indices.fill_null(0).to_numpy(zero_copy_only=False).astype(np.int64)
        return enc.dictionary.to_pylist(), indices
    if values.dtype == object:
        table = {}
        inverse = np.fromiter(
            (table.setdefault(v, len(table)) for v in values), dtype=np.int64, count=len(values)
        )
        return list(table), inverse
    uniques, inverse = np.unique(values, return_inverse=True)
    return uniques.tolist(), inverse.reshape(-1).astype(np.int64)


_CODER_KIND_NAMES = {"int": "integers", "float": "floats", "bool": "booleans", "str": "strings"}


class _ValueCoder:
    """Codes one column to int64: integers are their own codes, other values get ids."""

    def __init__(self):
        self.kind = None  # "int", "float", "bool", "str"
        self.column = None
        self.values = []  # code -> value (not for "int")
        self.index = {}  # value -> code

    @property
    def identity(self):
        return self.kind == "int"

    def decode(self, code):
        return code if self.kind == "int" else self.values[code]

    def decode_many(self, codes):
        codes = codes.tolist()
        if self.kind == "int":
            return codes
        vals = self.values
        return [vals[c] for c in codes]

    def encode(self, chunk, column, *, allow_missing=False):
        values, missing = _to_numpy(chunk, column, allow_missing=allow_missing)
        if missing is not None and missing.all():
            # Only missing values (allowed where they are dropped): no type to check.
            return np.zeros(len(missing), dtype=np.int64), missing
        kind = {"i": "int", "u": "int", "f": "float", "b": "bool", "O": "str"}[values.dtype.kind]
        if kind == "str" and not isinstance(values, _StringColumn):
            for i, v in enumerate(values):
                if not isinstance(v, str):
                    raise chunk.error(i, column, f"{v!r} is not a string like the rest")
        if self.kind is None:
            self.kind, self.column = kind, column
        elif kind != self.kind:
            raise chunk.error(
                0, column,
                f"holds {_KIND_NAMES[values.dtype.kind]} but column {self.column!r} holds "
                f"{_CODER_KIND_NAMES[self.kind]} up to here; a column must keep one type",
            )
        if kind == "int":
            codes = values
        else:
            uniques, inverse = _local_codes(values)
            if not uniques:  # only missing values, all masked
                return np.zeros(len(values), dtype=np.int64), missing
            index, table = self.index, self.values
            local_to_global = np.empty(len(uniques), dtype=np.int64)
            for j, v in enumerate(uniques):
                code = index.get(v)
                if code is None:
                    code = index[v] = len(table)
                    table.append(v)
                local_to_global[j] = code
            codes = local_to_global[inverse]
        return codes, missing


class _StateCoder:
    """Codes one or several state columns; several give tuple states."""

    def __init__(self, width, as_tuple):
        self.as_tuple = as_tuple
        self.parts = [_ValueCoder() for _ in range(width)]
        self.values = []
        self.index = {}

    @property
    def identity(self):
        return not self.as_tuple and self.parts[0].identity

    def decode(self, code):
        return self.values[code] if self.as_tuple else self.parts[0].decode(code)

    def decode_many(self, codes):
        if not self.as_tuple:
            return self.parts[0].decode_many(codes)
        vals = self.values
        return [vals[c] for c in codes.tolist()]

    def encode(self, chunk, columns):
        if not self.as_tuple:
            return self.parts[0].encode(chunk, columns[0])[0]
        sub = np.column_stack([p.encode(chunk, c)[0] for p, c in zip(self.parts, columns)])
        rows, inverse = np.unique(sub, axis=0, return_inverse=True)
        inverse = inverse.reshape(-1)
        local_to_global = np.empty(len(rows), dtype=np.int64)
        index, table = self.index, self.values
        for j, row in enumerate(rows.tolist()):
            key = tuple(p.decode(c) for p, c in zip(self.parts, row))
            code = index.get(key)
            if code is None:
                code = index[key] = len(table)
                table.append(key)
            local_to_global[j] = code
        return local_to_global[inverse]


# --------------------------------------------------------------------------------------
# Format readers: each yields _Chunk objects of at most chunk_size rows
# --------------------------------------------------------------------------------------


def _check_columns(path, available, needed, where="the header"):
    missing = [c for c in needed if c not in available]
    if missing:
        raise TransitionFileError(
            path,
            f"{where} has no column {missing[0]!r} (columns: {', '.join(map(str, available))})",
            column=missing[0],
        )


def _csv_chunks(path, delimiter, needed, chunk_size):
    try:
        import pyarrow as pa
        import pyarrow.csv as pacsv
    except ImportError:
        yield from _csv_chunks_stdlib(path, delimiter, needed, chunk_size)
        return

    with open(path, newline="", encoding="utf-8", errors="replace") as f:
        header_line = f.readline()
    if not header_line.strip():
        raise TransitionFileError(path, "the file is empty (no header line)", location="line 1")
    header = next(csv.reader([header_line], delimiter=delimiter))
    _check_columns(path, header, needed)
    block_size = int(min(max(chunk_size * 32, 1 << 16), 1 << 26))
    try:
        schema = None
        reader = pacsv.open_csv(
            path,
            read_options=pacsv.ReadOptions(block_size=block_size),
            parse_options=pacsv.ParseOptions(delimiter=delimiter),
            convert_options=pacsv.ConvertOptions(
                include_columns=needed, strings_can_be_null=True
            ),
        )
        row = 0
        schema = reader.schema
        for batch in reader:
            for start in range(0, batch.num_rows, chunk_size):
                piece = batch.slice(start, chunk_size)
                cols = {name: piece.column(name) for name in needed}
                yield _Chunk(path, cols, row, unit="line")
                row += piece.num_rows
    except pa.ArrowInvalid as exc:
        raise _diagnose_csv(path, delimiter, header, needed, schema, exc) from None


def _csv_chunks_stdlib(path, delimiter, needed, chunk_size):
    """CSV/TSV chunks with the :mod:`csv` module: the reader when pyarrow is not installed.

    Slower than pyarrow's streaming reader but with the same results and errors: each
    column of a chunk is parsed as integers, else floats, else strings; empty fields are
    missing values.
    """
    with open(path, newline="", encoding="utf-8", errors="replace") as f:
        reader = csv.reader(f, delimiter=delimiter)
        header = next(reader, None)
        if not header or not any(h.strip() for h in header):
            raise TransitionFileError(path, "the file is empty (no header line)", location="line 1")
        _check_columns(path, header, needed)
        positions = [header.index(name) for name in needed]
        rows, first = [], 0
        for fields in reader:
            if not fields:
                continue
            if len(fields) != len(header):
                raise TransitionFileError(
                    path,
                    f"ragged row: {len(fields)} fields where the header has {len(header)}",
                    location=f"line {reader.line_num}",
                )
            rows.append([fields[p] for p in positions])
            if len(rows) == chunk_size:
                yield _parsed_chunk(path, needed, rows, first)
                first += len(rows)
                rows = []
        if rows:
            yield _parsed_chunk(path, needed, rows, first)


def _parsed_chunk(path, needed, rows, first):
    columns, missing = {}, {}
    for j, name in enumerate(needed):
        text = np.array([r[j] for r in rows], dtype=str)
        empty = text == ""
        for dtype in (np.int64, np.float64):
            try:
                values = np.zeros(len(text), dtype=dtype)
                values[~empty] = text[~empty].astype(dtype)
            except (ValueError, OverflowError):
                continue
            if empty.any():
                missing[name] = empty
            columns[name] = values
            break
        else:
            columns[name] = text
    return _Chunk(path, columns, first, unit="line", missing=missing)


def _diagnose_csv(path, delimiter, header, needed, schema, exc):
    """Find the line behind a pyarrow CSV error, reading the file again with :mod:`csv`."""
    kinds = {}
    if schema is not None:
        for name in needed:
            kinds[name] = _pa_kind(schema.field(name).type)
    positions = {name: header.index(name) for name in needed}
    with open(path, newline="", encoding="utf-8", errors="replace") as f:
        for line_no, fields in enumerate(csv.reader(f, delimiter=delimiter), start=1):
            if line_no == 1 or not fields:
                continue
            if len(fields) != len(header):
                return TransitionFileError(
                    path,
                    f"ragged row: {len(fields)} fields where the header has {len(header)}",
                    location=f"line {line_no}",
                )
            for name, pos in positions.items():
                value = fields[pos]
                kind = kinds.get(name)
                if value == "" or kind not in ("i", "f"):
                    continue
                try:
                    int(value) if kind == "i" else float(value)
                except ValueError:
                    typ = "integer" if kind == "i" else "float"
                    return TransitionFileError(
                        path,
                        f"{value!r} is not an {typ} like the rows before it",
                        location=f"line {line_no}",
                        column=name,
                    )
    return TransitionFileError(path, f"cannot parse the file: {exc}")


def _parquet_chunks(path, needed, chunk_size):
    _require_pyarrow("Parquet")
    import pyarrow as pa
    import pyarrow.dataset as ds

    try:
        dataset = ds.dataset(path, format="parquet")
    except (pa.ArrowInvalid, OSError) as exc:
        raise TransitionFileError(path, f"not a readable Parquet file or data set: {exc}") from None
    _check_columns(path, dataset.schema.names, needed, where="the Parquet schema")
    fragments = sorted(dataset.get_fragments(), key=lambda frag: frag.path)
    if not fragments:
        raise TransitionFileError(path, "the Parquet data set has no files")
    schema = pa.schema([dataset.schema.field(n) for n in needed])
    for frag in fragments:
        row = 0
        try:
            for batch in frag.to_batches(
                schema=dataset.schema, columns=needed, batch_size=chunk_size,
                batch_readahead=0, fragment_readahead=0, use_threads=False,
            ):
                cols = {name: batch.column(name) for name in needed}
                yield _Chunk(frag.path, cols, row)
                row += batch.num_rows
        except (pa.ArrowInvalid, pa.ArrowTypeError) as exc:
            raise TransitionFileError(frag.path, f"cannot read as {schema}: {exc}") from None


def _jsonl_chunks(path, needed, chunk_size):
    lines, values = [], {name: [] for name in needed}
    any_line = False
    with open(path, encoding="utf-8") as f:
        for line_no, line in enumerate(f, start=1):
            if not line.strip():
                continue
            any_line = True
            try:
                obj = json.loads(line)
            except json.JSONDecodeError as exc:
                raise TransitionFileError(
                    path, f"not valid JSON: {exc.msg}", location=f"line {line_no}"
                ) from None
            if not isinstance(obj, dict):
                raise TransitionFileError(
                    path, f"expected a JSON object, got {type(obj).__name__}",
                    location=f"line {line_no}",
                )
            for name in needed:
                if name not in obj:
                    raise TransitionFileError(
                        path, f"no column {name!r} (keys: {', '.join(obj)})",
                        location=f"line {line_no}", column=name,
                    )
                v = obj[name]
                if v is not None and not isinstance(v, (str, Real)):
                    raise TransitionFileError(
                        path,
                        f"{json.dumps(v)} is a JSON {type(v).__name__}: expected a number, "
                        "a string or a boolean",
                        location=f"line {line_no}", column=name,
                    )
                values[name].append(v)
            lines.append(line_no)
            if len(lines) == chunk_size:
                yield _json_chunk(path, values, lines)
                lines, values = [], {name: [] for name in needed}
    if lines:
        yield _json_chunk(path, values, lines)
    elif not any_line:
        raise TransitionFileError(path, "the file is empty")


def _json_chunk(path, values, lines):
    lines = np.asarray(lines, dtype=np.int64)
    cols, missing = {}, {}
    for name, vals in values.items():
        cols[name], mask = _json_column(path, name, vals, lines)
        if mask is not None:
            missing[name] = mask
    return _Chunk(path, cols, 0, lines=lines, missing=missing)


def _json_kind(v):
    if v is None or v == "" or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    if isinstance(v, bool):
        return "b"
    if isinstance(v, Integral):
        return "i"
    if isinstance(v, Real):
        return "f"
    return "O"


_JSON_PLACEHOLDER = {"i": 0, "f": 0.0, "b": False, "O": ""}


def _json_column(path, name, vals, lines):
    """A numpy column of one chunk's JSON values, and its mask of missing values."""
    kinds = [_json_kind(v) for v in vals]
    found = set(kinds)
    mask = None
    if "" in found:
        found.discard("")
        mask = np.array([k == "" for k in kinds])
    if found == {"i", "f"}:
        found = {"f"}
    if len(found) > 1:
        first = next(k for k in kinds if k)
        i = next(j for j, k in enumerate(kinds) if k and k != first and {k, first} != {"i", "f"})
        _error_json(
            path, lines[i], name,
            f"{json.dumps(vals[i])} is not of the type of the values before it "
            f"({_KIND_NAMES[first]}); a column must keep one type",
        )
    kind = found.pop() if found else "O"
    if mask is not None:
        fill = _JSON_PLACEHOLDER[kind]
        vals = [fill if k == "" else v for v, k in zip(vals, kinds)]
    if kind == "i":
        try:
            return np.array(vals, dtype=np.int64), mask
        except OverflowError:
            i = next(j for j, v in enumerate(vals) if not -(2**63) <= v < 2**63)
            _error_json(path, lines[i], name, "integer too large for int64")
    if kind == "f":
        return np.array(vals, dtype=np.float64), mask
    if kind == "b":
        return np.array(vals, dtype=bool), mask
    arr = np.empty(len(vals), dtype=object)
    arr[:] = vals
    return arr, mask


def _error_json(path, line, column, problem):
    raise TransitionFileError(path, problem, location=f"line {int(line)}", column=column)


def _load_npz(path, needed):
    """The members of an ``.npz`` archive named in ``needed`` (loaded whole)."""
    try:
        archive = np.load(path, allow_pickle=False)
    except (ValueError, OSError, EOFError) as exc:
        raise TransitionFileError(path, f"not a readable .npz file: {exc}") from None
    if not isinstance(archive, np.lib.npyio.NpzFile):
        raise TransitionFileError(path, "not an .npz archive (a single .npy array?)")
    with archive:
        _check_columns(path, archive.files, needed, where="the archive")
        arrays = {}
        for name in needed:
            try:
                arrays[name] = archive[name]
            except ValueError as exc:  # object arrays need pickle
                raise TransitionFileError(
                    path, f"cannot be loaded without pickle: {exc}", column=name
                ) from None
    length, length_of = None, None
    for name, arr in arrays.items():
        if arr.ndim == 0 or arr.ndim > 2:
            raise TransitionFileError(
                path, f"must be 1-D (or 2-D for tuple states), got shape {arr.shape}", column=name
            )
        if length is None:
            length, length_of = len(arr), name
        elif len(arr) != length:
            raise TransitionFileError(
                path,
                f"has {len(arr)} rows but {length_of!r} has {length}: columns are ragged",
                location=f"row {min(len(arr), length)}",
                column=name,
            )
    if not length:
        raise TransitionFileError(path, "the file has no data rows")
    return arrays


def _npz_chunks(path, arrays, chunk_size):
    length = len(next(iter(arrays.values())))
    for start in range(0, length, chunk_size):
        yield _Chunk(path, {k: v[start:start + chunk_size] for k, v in arrays.items()}, start)
