r"""Transition files: the sample transition graph of a file, or its transitions in chunks.

:func:`read_transitions` turns a file into the sample transition graph of Section 3.1
without ever holding the rows as Python objects: the file is read in chunks of
``chunk_size`` rows, every state and action column is coded to integers per chunk
(integer columns are their own codes) and the triples :math:`(s, a, s')` are counted in a
vectorised pass. Only the distinct triples, with their counts, become Python objects.
:func:`iter_transition_chunks` hands out the same chunks for code that streams
transitions itself.
"""
import os
from collections.abc import Hashable

import networkx as nx
import numpy as np

from .._gc import gc_paused
from ..errors import ParameterError, TransitionFileError
from .._counts import fill_from_triples
from ..sample_graph import add_counts, clear_cache
from .._counts import TripleCounts
from .reader import DEFAULT_CHUNK_SIZE, TransitionReader
from .scan import read_terminal_states

__all__ = ["read_transitions", "iter_transition_chunks", "DEFAULT_CHUNK_SIZE"]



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
    abstraction=None,
    action_abstraction="auto",
    self_loops=None,
    scheduler=None,
    terminated=None,
    truncated=None,
):
    r"""Read a sample transition graph from a file of transitions.

    Parameters
    ----------
    path : str or os.PathLike
        A CSV, TSV, JSON Lines, ``.npz`` or Parquet file, or a directory of Parquet files
        (read as one data set, files in natural order of their paths: ``part-2`` before
        ``part-10``; every file with the same kind of values per column). CSV, TSV and
        JSON Lines files may be compressed (``.gz``, ``.bz2``, ``.xz``; ``.zst`` with the
        ``io`` extra) and may start with a UTF-8 byte order mark. ``"-"`` is standard
        input (with ``format``); standard input and FIFOs are read once, into a temporary
        copy.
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
    abstraction : GridAbstraction, KMeansAbstraction or callable, optional
        Map the states read (e.g. continuous positions from ``state=["x", "y"]``) to
        abstract states (:mod:`ogahc_nx.abstractions`); a
        :class:`~ogahc_nx.KMeansAbstraction` that is not fitted yet is fitted on the
        distinct states of the file.
    action_abstraction : {"auto", "none", "sign", "grid"} or callable, default "auto"
        Labels of the actions (:func:`ogahc_nx.abstractions.action_abstraction`):
        discrete actions are kept, real-valued ones get one label.
    self_loops : {"keep", "drop"}, optional
        Drop the transitions that stay in their (abstract) state; default ``"drop"`` with
        an ``abstraction``, else ``"keep"``.
    scheduler : str, optional
        Count a partitioned Parquet data set (a directory of files, or a glob such as
        ``"logs/*.parquet"``) on a Dask cluster: the address of its scheduler, or
        ``"local"`` for a ``LocalCluster`` on this machine (the ``distributed`` extra).
        Each file is read and counted on a worker by the same reader (same checks, same
        errors); only the distinct triples and their counts travel back, and the graph
        is built here. Not with ``episode`` (an episode may continue in the next file).
    terminated, truncated : str, optional
        Columns of flags, as Gymnasium's ``step`` returns them: a terminal state is the
        next state of a row that terminated and was not truncated (a time limit says
        nothing about the state). They become ``G.graph["terminal_states"]``, abstracted
        with the states (:func:`ogahc_nx.io.read_terminal_states` reads them alone; the
        file is read twice, so not from standard input).

    Returns
    -------
    G : networkx.DiGraph
        The sample transition graph (``graph`` if given) with ``"action_counts"`` node and
        edge attributes as built by :func:`~ogahc_nx.transition_graph`. States read from
        integer columns are Python ints, exactly whatever their size (64-bit hashes
        included), from float columns floats, from string columns strings; several
        state columns give tuples.

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist.
    TransitionFileError
        (a ``ValueError``) If the file cannot be read as transitions: a missing column, a
        column of the wrong type (not integers, floats, strings or booleans, or changing
        type within the file), a missing or non-finite value, a ragged row, invalid
        UTF-8, binary or damaged data (a truncated archive or compressed file), an empty
        file or one without a single transition. The message names the file, the line or
        row and the column.
    ogahc_nx.ParameterError
        (a ``ValueError`` and ``TypeError``) If ``format`` is unknown, the column
        arguments do not fit together, ``chunk_size`` is not a positive int or ``graph``
        is not a ``networkx.DiGraph``.
    TypeError
        If an action of ``actions`` is not hashable.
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

    In CSV and TSV files (read the same with and without pyarrow) a column is of
    integers if its first 1,000 values are integers (signed, blanks around allowed), of
    floats if they are numbers, else of strings; a later value that does not fit is an
    error naming its line. ``""``, ``NA``, ``N/A``, ``n/a``, ``#N/A``, ``null``,
    ``NULL``, ``None``, ``NaN``, ``nan`` are missing values. In every format a missing
    or non-finite value (``inf``) is an error (except the action of an episode's last
    row); an integer that a float column cannot hold exactly is an error, and so is text
    that is not valid UTF-8. A CSV row that repeats the header is an error naming its line.
    In JSON Lines, integers may mix with floats: a column holding a float on any line
    is a column of floats. Floats of different precisions (``float32`` and ``float64``
    in ``.npz`` or Parquet) are read only while every value is exact in the narrowest
    one, so that one number is one state.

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
    terminal = None
    if terminated is not None or truncated is not None:
        if terminated is None:
            raise ParameterError("{truncated=} needs {terminated=} (a terminal state is the next state "
                                 "of a row that terminated and was not truncated)",
                                 ("truncated", "terminated"))
        terminal = read_terminal_states(path, terminated=terminated, truncated=truncated, format=format,
                                        state=state, action=action, next_state=next_state,
                                        episode=episode, chunk_size=chunk_size)
    G = _read_graph(path, format=format, state=state, action=action, next_state=next_state,
                    reward=reward, episode=episode, graph=graph, actions=actions,
                    chunk_size=chunk_size, abstraction=abstraction,
                    action_abstraction=action_abstraction, self_loops=self_loops,
                    scheduler=scheduler)
    if terminal is not None:
        if abstraction is not None:
            terminal = {abstraction(t) for t in terminal}
        G.graph["terminal_states"] = {t for t in terminal if t in G}
    return G


def _read_graph(path, *, format, state, action, next_state, reward, episode, graph, actions,
                chunk_size, abstraction, action_abstraction, self_loops, scheduler):
    """read_transitions without the flag columns."""
    if graph is None:
        G = nx.DiGraph()
        G.graph["actions"] = set()
    elif not isinstance(graph, nx.DiGraph) or graph.is_multigraph():
        raise ParameterError(f"graph must be a networkx.DiGraph, got {type(graph).__name__}", "graph")
    else:
        G = graph
    if actions is not None:
        actions = list(actions)
        for a in actions:
            if not isinstance(a, Hashable):
                raise TypeError(f"actions must be hashable, got {a!r}")
    if scheduler is not None:
        from .distributed import distributed_counts

        if format not in (None, "parquet"):
            raise ParameterError(f"{{scheduler=}} reads Parquet data sets, not {{format=}}{format!r}",
                                 ("scheduler", "format"))
        counts = distributed_counts(path, scheduler, (state, action, next_state, reward, episode,
                                                      chunk_size))
        if not counts:
            raise TransitionFileError(os.fspath(path), "no transitions in the file")
        counts = _abstracted(counts, os.fspath(path), abstraction, action_abstraction, self_loops)
        return _add_to_graph(G, counts, actions)
    reader = TransitionReader(
        path, format, state, action, next_state, reward, episode, chunk_size
    )
    counted = TripleCounts(batch=16 * chunk_size)
    for chunk in reader.chunks():
        state_widened, action_widened = chunk.widened
        if state_widened or action_widened:
            # Earlier chunks were coded with integers as their own codes: recode them all
            # at once (the codes the table gives depend on the order they are met in).
            triples, weights = counted.merged()
            if state_widened and len(triples):
                triples[:, 0] = reader.state_coder.recode(triples[:, 0])
                triples[:, 2] = reader.state_coder.recode(triples[:, 2])
            if action_widened and len(triples):
                triples[:, 1] = reader.action_coder.recode(triples[:, 1])
            counted.recoded()
        if len(chunk.codes):
            counted.add(chunk.codes)
    triples, weights = counted.merged()
    if not len(triples):
        raise TransitionFileError(reader.path, "no transitions in the file")
    s_dec, a_dec = reader.state_coder.decode_many, reader.action_coder.decode_many
    plain = abstraction is None and self_loops is None and action_abstraction == "auto"
    if plain and not G._node:
        # Straight from the sorted coded triples into the graph's dicts: the graph the
        # counts dict below would give, without a tuple per triple.
        _prepare_graph(G, actions)
        with gc_paused():
            fill_from_triples(G, triples, weights, decode_state=s_dec, decode_action=a_dec)
        return G
    s_vals = s_dec(np.concatenate([triples[:, 0], triples[:, 2]]))
    n = len(triples)
    counts = dict(zip(zip(s_vals[:n], a_dec(triples[:, 1]), s_vals[n:]), weights.tolist()))
    counts = _abstracted(counts, reader.path, abstraction, action_abstraction, self_loops)
    return _add_to_graph(G, counts, actions)


def _prepare_graph(G, actions):
    G.graph.setdefault("actions", set())
    if actions is not None:
        G.graph["actions"].update(actions)


def _abstracted(counts, path, abstraction, action_abstraction, self_loops):
    """The counts over abstract states and action labels (the counts unchanged without)."""
    if abstraction is None and self_loops is None and action_abstraction == "auto":
        return counts
    from ..abstractions import abstract_counts

    counts = abstract_counts(counts, abstraction=abstraction, actions=action_abstraction,
                             self_loops=self_loops)
    if not counts:
        raise TransitionFileError(path, "no transitions left: every transition "
                                  "stays in its (abstract) state")
    return counts


def _add_to_graph(G, counts, actions):
    # Nothing before touched G: it is updated only now, when the whole file is read.
    _prepare_graph(G, actions)
    with gc_paused():
        add_counts(G, counts)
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
    TransitionFileError, FileNotFoundError, ParameterError, ImportError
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
    reader = TransitionReader(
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
