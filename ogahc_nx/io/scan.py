r"""A second look at a transition file: terminal states from flag columns, the line of a state.

:func:`read_terminal_states` reads the ``terminated`` (and ``truncated``) columns of a
file, Gymnasium's and Minari's flags, and returns the terminal states: the next state of
every row that terminated and was not truncated. It reads the file with the same
:class:`~ogahc_nx.io.reader.TransitionReader` (same columns, same checks, same messages)
as :func:`~ogahc_nx.io.read_transitions`, but counts nothing: the graph comes from
:func:`~ogahc_nx.io.read_transitions`, the terminal states from here.

:func:`state_line` finds the first line (or row) of a file that holds a given state, so
that an error about a state (an observation that is not one-hot, a state function that
fails on it) can name where it is.
"""
import numpy as np

from ..errors import ParameterError, TransitionFileError
from .chunks import shown
from .coding import StringColumn, to_numpy
from .reader import DEFAULT_CHUNK_SIZE, TransitionReader
from .streams import is_stream

__all__ = ["read_terminal_states", "state_line", "FLAG_TEXTS"]

#: Texts of a flag column read as true and as false (compared in lower case).
FLAG_TEXTS = {"true": True, "false": False, "t": True, "f": False, "yes": True, "no": False,
              "1": True, "0": False, "1.0": True, "0.0": False}


def read_terminal_states(path, *, terminated, truncated=None, format=None, state="state",
                         action="action", next_state=None, episode=None,
                         chunk_size=DEFAULT_CHUNK_SIZE):
    r"""The terminal states of a transition file with flag columns.

    Parameters
    ----------
    path : str or os.PathLike
        A transition file, as for :func:`~ogahc_nx.io.read_transitions` (not standard
        input or a FIFO: the file is read once more for its flags).
    terminated : str
        The column that is true where the episode ended by termination: the next state
        of such a row is terminal (Gymnasium's ``terminated``, Minari's ``terminations``).
    truncated : str, optional
        The column that is true where the episode was cut off (a time limit): a row with
        both flags true is not a termination.
    format, state, action, next_state, episode, chunk_size
        As for :func:`~ogahc_nx.io.read_transitions`. With ``episode`` (episode rows)
        the next state of a row is the state of the next row of its episode; the last
        row of an episode has none, its flags are not read (they may be missing).

    Returns
    -------
    set
        The terminal states, as :func:`~ogahc_nx.io.read_transitions` reads the states
        (for :func:`ogahc_nx.cluster_with_terminal_states`, or as
        ``G.graph["terminal_states"]``).

    Raises
    ------
    TransitionFileError
        As for :func:`~ogahc_nx.io.read_transitions`, and if a flag is not boolean:
        booleans, the numbers 0 and 1, or the texts true/false, t/f, yes/no, 1/0 in any
        case. The message names the file, the line (or row) and the column.
    ogahc_nx.ParameterError
        If a flag argument is not a column name, or ``path`` is standard input or a FIFO.

    Examples
    --------
    >>> import os, tempfile
    >>> import ogahc_nx as ox
    >>> from ogahc_nx.io import read_terminal_states
    >>> path = os.path.join(tempfile.mkdtemp(), "log.csv")
    >>> with open(path, "w") as f:
    ...     _ = f.write("state,action,next_state,terminated,truncated\n"
    ...                 "0,1,1,false,false\n1,1,2,true,false\n5,1,6,true,true\n")
    >>> G = ox.read_transitions(path)
    >>> G.graph["terminal_states"] = read_terminal_states(path, terminated="terminated",
    ...                                                   truncated="truncated")
    >>> G.graph["terminal_states"]
    {2}
    """
    for name, column in (("terminated", terminated), ("truncated", truncated)):
        if column is not None and not isinstance(column, str):
            raise ParameterError(f"{name} must be a column name, got {column!r}")
    if terminated is None:
        raise ParameterError("terminated must be a column name, got None")
    if is_stream(path):
        raise ParameterError("terminated reads the file a second time: give a file, not "
                             "standard input or a FIFO")
    flags = [terminated] + ([truncated] if truncated is not None else [])
    reader = TransitionReader(path, format, state, action, next_state, None, episode,
                              chunk_size, flags=flags)
    try:
        if episode is None:
            return _transition_rows(reader, terminated, truncated)
        return _episode_rows(reader, terminated, truncated, episode)
    except TransitionFileError as err:
        raise reader._named(err) from None
    finally:
        reader.close()


def state_line(path, value, *, format=None, state="state", action="action", next_state=None,
               episode=None, chunk_size=DEFAULT_CHUNK_SIZE):
    """``(location, columns)`` of the first row of ``path`` whose state or next state is ``value``.

    ``location`` is ``"line N"`` (text formats) or ``"row N"``, ``columns`` the state or
    next-state columns that hold it; None if no row does.

    Examples
    --------
    >>> import os, tempfile
    >>> from ogahc_nx.io.scan import state_line
    >>> path = os.path.join(tempfile.mkdtemp(), "log.csv")
    >>> with open(path, "w") as f:
    ...     _ = f.write("x,y,action,nx,ny\\n0,1,0,1,0\\n1,0,0,1,1\\n")
    >>> state_line(path, (1, 1), state=["x", "y"], next_state=["nx", "ny"])
    ('line 3', ['nx', 'ny'])
    """
    reader = TransitionReader(path, format, state, action, next_state, None, episode, chunk_size)
    groups = [reader.state] + ([reader.next_state] if reader.next_state else [])
    try:
        for chunk in reader._raw_chunks():
            hits = []
            for columns in groups:
                rows = _states(reader, chunk, columns)
                where = next((i for i, s in enumerate(rows) if s == value), None)
                if where is not None:
                    hits.append((where, columns))
            if hits:
                i, columns = min(hits, key=lambda h: h[0])
                return chunk.locate(i), list(columns)
    except TransitionFileError as err:
        raise reader._named(err) from None
    finally:
        reader.close()
    return None


def _transition_rows(reader, terminated, truncated):
    terminal = set()
    for chunk in reader._raw_chunks():
        if len(chunk) == 0:
            continue
        ended = _flags(chunk, terminated)[0]
        if truncated is not None:
            ended &= ~_flags(chunk, truncated)[0]
        rows = np.flatnonzero(ended)
        if len(rows):
            terminal.update(_states(reader, chunk, reader.next_state, rows))
    return terminal


def _episode_rows(reader, terminated, truncated, episode):
    """Terminal states of episode rows: the state of the row after a flagged row."""
    terminal = set()
    pending = None  # the last row of the previous chunk: (episode, ended, missing error)
    for chunk in reader._raw_chunks():
        n = len(chunk)
        if n == 0:
            continue
        e = np.asarray(_values(chunk, episode), dtype=object)
        same = np.zeros(n, dtype=bool)  # row i has a successor in this chunk
        same[:-1] = e[:-1] == e[1:]
        ended, missing_error = np.ones(n, dtype=bool), [None] * n
        for column, negate in ((terminated, False), (truncated, True)):
            if column is None:
                continue
            flags, missing = _flags(chunk, column, allow_missing=True)
            ended &= ~flags if negate else flags
            if missing is not None:
                for i in np.flatnonzero(missing).tolist():
                    if missing_error[i] is None:
                        missing_error[i] = chunk.error(i, column, "missing flag before the end "
                                                       "of the episode")
        if pending is not None and pending[0] == e[0]:
            p_episode, p_ended, p_error = pending
            if p_error is not None:
                raise p_error
            if p_ended:
                terminal.update(_states(reader, chunk, reader.state, np.array([0])))
        bad = next((i for i in np.flatnonzero(same).tolist() if missing_error[i] is not None), None)
        if bad is not None:
            raise missing_error[bad]
        rows = np.flatnonzero(ended & same)
        if len(rows):
            terminal.update(_states(reader, chunk, reader.state, rows + 1))
        pending = (e[-1], bool(ended[-1]) and missing_error[-1] is None, missing_error[-1])
    return terminal


def _values(chunk, column, rows=None, *, allow_missing=False):
    """The values of a column (of the rows given) as Python objects."""
    out, _ = to_numpy(chunk, column, allow_missing=allow_missing)
    if isinstance(out, StringColumn):
        arr = out.arr if rows is None else out.arr.take(rows)
        return arr.to_pylist()
    return (out if rows is None else out[rows]).tolist()


def _states(reader, chunk, columns, rows=None):
    """The states of the rows (all by default) read from ``columns``, as the reader makes them."""
    parts = [_values(chunk, c, rows) for c in columns]
    if reader.state_coder.as_tuple:
        return list(zip(*parts))
    return parts[0]


def _flags(chunk, column, *, allow_missing=False):
    """A flag column as booleans, and its missing mask (None if nothing is missing)."""
    out, missing = to_numpy(chunk, column, allow_missing=allow_missing)
    present = np.ones(len(chunk), dtype=bool) if missing is None else ~missing
    if isinstance(out, StringColumn) or out.dtype == object:
        texts = out.arr.to_pylist() if isinstance(out, StringColumn) else out.tolist()
        flags = np.zeros(len(texts), dtype=bool)
        for i, text in enumerate(texts):
            if not present[i]:
                continue
            value = FLAG_TEXTS.get(text.strip().lower()) if isinstance(text, str) else None
            if value is None:
                raise _not_a_flag(chunk, i, column, text)
            flags[i] = value
        return flags, missing
    if out.dtype.kind == "b":
        return out & present, missing
    bad = present & (out != 0) & (out != 1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise _not_a_flag(chunk, i, column, out[i].item())
    return (out == 1) & present, missing


def _not_a_flag(chunk, i, column, value):
    return chunk.error(i, column, f"{shown(value)} is not a flag: expected true or false "
                       "(or 1/0, yes/no)")
