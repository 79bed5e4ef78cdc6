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

__all__ = ["read_log", "PROGRESS_BYTES"]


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
