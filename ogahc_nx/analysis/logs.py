"""Transition logs as the analysis reads them: a file, with a progress bar for large ones."""
import os
import sys
from pathlib import Path

import networkx as nx
import numpy as np

from ..errors import ParameterError, TransitionFileError
from ..sample_graph import add_transitions
from ..io.streams import STDIN
from .progress import progress_bar

__all__ = ["read_log", "decode_log", "PROGRESS_BYTES"]


#: Files larger than this many bytes are read with a progress bar (on a terminal).
PROGRESS_BYTES = 16 << 20


def read_log(path, *, format=None, state="state", action="action", next_state=None,
             episode=None, ordered=False, progress=None, scheduler=None):
    """Read a transition log for :func:`analyse_transitions`.

    Parameters
    ----------
    path : str or os.PathLike
        The log (``"-"`` for standard input, with ``format``); format and column options
        as for :func:`ogahc_nx.io.read_transitions`.
    ordered : bool, default False
        Return the transitions in file order (needed for online analysis) instead of
        the sample transition graph.
    progress : bool, optional
        Show a progress bar; by default for files over 16 MiB (on a terminal).
    scheduler : str, optional
        Count a partitioned Parquet data set on a Dask cluster (see
        :func:`ogahc_nx.io.read_transitions`); not with ``ordered``.

    Returns
    -------
    data : networkx.DiGraph or list
        The graph, or with ``ordered`` the transitions (a list of ``int`` arrays or
        tuples, one per chunk, flattened into one list of transitions).
    source : dict
        The file and the options, for :class:`AnalysisResult`.

    Raises
    ------
    FileNotFoundError, ogahc_nx.io.TransitionFileError, ValueError, ImportError
        As for :func:`ogahc_nx.io.read_transitions`.

    Examples
    --------
    >>> from ogahc_nx.analysis import DEMO_COLUMNS, demo_log_path, read_log
    >>> G, source = read_log(demo_log_path(), **DEMO_COLUMNS)
    >>> G.number_of_nodes(), source["state"]
    (400, ['x', 'y'])
    >>> T, _ = read_log(demo_log_path(), **DEMO_COLUMNS, ordered=True)
    >>> len(T), T[0]
    (20000, ((0, 0), 'up', (0, 1)))
    """
    from ..io import iter_transition_chunks, read_transitions

    p = Path(path)
    if scheduler is not None:
        if ordered:
            raise ParameterError("scheduler cannot be used for online analysis: the transitions "
                                 "are needed in order, on this machine", "scheduler")
        source = {"path": os.fspath(path), "scheduler": scheduler}
        options = dict(format=format, state=state, action=action, next_state=next_state,
                       episode=episode)
        source.update({k: v for k, v in options.items() if v is not None})
        return read_transitions(path, **options, scheduler=scheduler), source
    if os.fspath(path) != STDIN and not p.exists():
        raise FileNotFoundError(f"{path}: no such file or directory")
    if progress is None:
        progress = p.is_file() and p.stat().st_size > PROGRESS_BYTES
    options = dict(format=format, state=state, action=action, next_state=next_state,
                   episode=episode)
    source = {"path": os.fspath(path), **{k: v for k, v in options.items() if v is not None}}
    if not ordered and not (progress and sys.stderr.isatty()):
        return read_transitions(path, **options), source
    chunks = []
    with progress_bar(progress, desc=f"reading {p.name}", unit=" transitions", unit_scale=True) as bar:
        for chunk in iter_transition_chunks(path, **options):
            chunks.append(chunk)
            bar.update(len(chunk))
    if ordered:
        if chunks and all(isinstance(c, np.ndarray) for c in chunks):
            return np.concatenate(chunks), source
        return [t for c in chunks for t in (map(tuple, c.tolist()) if isinstance(c, np.ndarray) else c)], source
    G = nx.DiGraph()
    G.graph["actions"] = set()
    for c in chunks:
        add_transitions(G, c)
    if G.number_of_nodes() == 0:
        raise TransitionFileError(path, "no transitions in the file")
    return G, source


def decode_log(transitions, terminal_states, decoder, path, *, self_loops=None, **options):
    """Transitions of a log with their states decoded (one-hot, a state function).

    Parameters
    ----------
    transitions : list or numpy.ndarray
        The ordered transitions of :func:`read_log` (``ordered=True``).
    terminal_states : set or None
        Decoded as well.
    decoder : callable
        ``decoder(state) -> state`` (:func:`ogahc_nx.observations.observation_decoder`).
    path : str or os.PathLike
        The log, to name the line of a state the decoder refuses.
    self_loops : {"keep", "drop"}, optional
        Default ``"keep"`` (decoding is not an abstraction).
    **options
        The column options of :func:`read_log` (to find that line).

    Returns
    -------
    transitions : list of tuple
    terminal_states : set or None

    Raises
    ------
    ogahc_nx.TransitionFileError
        If the decoder refuses a state (an :class:`~ogahc_nx.errors.ObservationError`):
        the message names the file and the first line that holds the state.

    Examples
    --------
    >>> import os, tempfile
    >>> from ogahc_nx.analysis.logs import decode_log
    >>> from ogahc_nx.observations import one_hot_index
    >>> path = os.path.join(tempfile.mkdtemp(), "log.csv")
    >>> with open(path, "w") as f:
    ...     _ = f.write("a,b,action,na,nb\\n1,0,0,0,1\\n0,1,0,1,1\\n")
    >>> rows = [((1, 0), 0, (0, 1)), ((0, 1), 0, (1, 1))]
    >>> decode_log(rows, None, one_hot_index, path, state=["a", "b"], next_state=["na", "nb"])
    Traceback (most recent call last):
    ...
    ogahc_nx.errors.TransitionFileError: ..., line 3: one_hot: the observation (1, 1) is not one-hot (one 1 and zeros elsewhere expected)
    """
    from ..abstractions import SELF_LOOPS
    from ..errors import ObservationError
    from ..io.scan import state_line

    self_loops = self_loops or "keep"
    if self_loops not in SELF_LOOPS:
        raise ParameterError(f"self_loops must be one of {SELF_LOOPS}, got {self_loops!r}")
    if isinstance(transitions, np.ndarray):
        transitions = list(map(tuple, transitions.tolist()))
    decoded = {}  # each distinct state decoded once

    def decode(s):
        try:
            return decoded[s]
        except KeyError:
            d = decoded[s] = decoder(s)
            return d

    try:
        out = []
        for s, a, t in transitions:
            s, t = decode(s), decode(t)
            if self_loops == "keep" or s != t:
                out.append((s, a, t))
        if terminal_states:
            terminal_states = {decode(t) for t in terminal_states}
    except ObservationError as err:
        found = state_line(path, err.observation, **options)
        if found is None:
            raise
        where, columns = found
        file_error = TransitionFileError(path, str(err), location=where,
                                         column=columns[0] if len(columns) == 1 else None)
        file_error.parameter_error = err  # the command line names the option in its words
        raise file_error from None
    return out, terminal_states
