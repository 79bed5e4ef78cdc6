"""JSON encoding of states, actions and sample transition graphs, with atomic writes.

Never pickle: a state file is plain JSON that any tool can read. Tuples are tagged so
that ``(x, y)`` states come back as tuples; a SHA-256 checksum of the payload detects
truncated or edited files.
"""
import hashlib
import json
import math
import os
import stat
from numbers import Integral, Real

import networkx as nx
import numpy as np

from .atomic import MAX_STATE_BYTES, atomic_path, read_checked_json, write_json_atomic  # noqa: F401
from .errors import StateFileError

__all__ = ["StateFileError", "encode_value", "decode_value", "graph_to_json", "graph_from_json",
           "write_json_atomic", "read_checked_json", "jsonable", "check_saved_partition",
           "MAX_STATE_BYTES"]


def encode_value(x, *, what="value"):
    """A JSON-compatible form of a state/action: numbers, strings, None, tagged tuples.

    Examples
    --------
    >>> from ogahc_nx.persistence import encode_value
    >>> encode_value((1, "a")), encode_value(2.5)
    ({'tuple': [1, 'a']}, 2.5)
    """
    if x is None or isinstance(x, (str, bool)):
        return x
    if isinstance(x, Integral):
        return int(x)
    if isinstance(x, Real):
        if not math.isfinite(x):
            raise ValueError(
                f"cannot save {what} {x!r}: JSON has no infinite or NaN numbers, so the state "
                "file could not give it back"
            )
        return float(x)
    if isinstance(x, (tuple, np.ndarray)):
        try:
            return {"tuple": [encode_value(v, what=what) for v in x]}
        except ValueError as err:
            raise ValueError(f"cannot save {what} {x!r}: {str(err).split(': ', 1)[1]}") from None
    if isinstance(x, frozenset):
        return {"frozenset": [encode_value(v, what=what) for v in sorted(x, key=repr)]}
    raise TypeError(
        f"cannot save {what} {x!r} of type {type(x).__name__} as JSON; states and actions must "
        "be numbers, strings, None or tuples of them"
    )


def decode_value(x):
    """Inverse of :func:`encode_value`.

    Raises
    ------
    StateFileError
        If ``x`` is not what :func:`encode_value` gives (an unknown tag, an untagged
        list, tuples nested too deeply).

    Examples
    --------
    >>> from ogahc_nx.persistence import decode_value
    >>> decode_value({"tuple": [1, "a"]})
    (1, 'a')
    """
    try:
        return _decode(x)
    except RecursionError:
        raise StateFileError("a state nested too deeply to be read") from None


def _decode(x):
    if isinstance(x, dict):
        if "tuple" in x and isinstance(x["tuple"], list):
            return tuple(_decode(v) for v in x["tuple"])
        if "frozenset" in x and isinstance(x["frozenset"], list):
            return frozenset(_decode(v) for v in x["frozenset"])
        raise StateFileError(f"unknown tagged value {x!r}")
    if isinstance(x, list):
        raise StateFileError(f"untagged list {x!r} where a state or action was expected")
    return x


def jsonable(x):
    """``x`` with numpy scalars and arrays, tuples and paths turned into plain JSON values.

    Non-finite floats become ``None`` (JSON has no NaN); keys become strings; anything
    else unknown becomes its ``str``. For summaries and reports, not for state files
    (those use :func:`encode_value`, which round-trips).

    Examples
    --------
    >>> import numpy as np
    >>> from ogahc_nx.persistence import jsonable
    >>> jsonable({1: np.float64(0.5), "x": (np.int64(2), float("nan"))})
    {'1': 0.5, 'x': [2, None]}
    """
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple, np.ndarray)):
        return [jsonable(v) for v in (x.tolist() if isinstance(x, np.ndarray) else x)]
    if x is None or isinstance(x, str):
        return x
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (Integral, np.integer)):
        return int(x)
    if isinstance(x, (Real, np.floating)):
        x = float(x)
        return x if math.isfinite(x) else None
    return str(x)


def _encode_counts(counts):
    return [[encode_value(a, what="action"), n] for a, n in counts.items()]


def _decode_counts(pairs, where):
    """``{action: count}`` of saved pairs; every count a non-negative integer."""
    if not isinstance(pairs, list):
        raise StateFileError(f"the action counts of {where} are not a list")
    counts = {}
    for pair in pairs:
        if not (isinstance(pair, list) and len(pair) == 2):
            raise StateFileError(f"the action counts of {where} hold {pair!r}, not an "
                                 "[action, count] pair")
        a, n = decode_value(pair[0]), pair[1]
        if isinstance(n, bool) or not isinstance(n, int) or n < 0:
            raise StateFileError(f"the count of action {a!r} at {where} is {n!r}, not a "
                                 "non-negative integer")
        counts[a] = n
    return counts


def graph_to_json(G):
    """The counts of a sample transition graph as a JSON-compatible dict.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> from ogahc_nx.persistence import graph_to_json
    >>> graph_to_json(ox.transition_graph([(0, "a", 1)]))["edges"]
    [[0, 1, [['a', 1]]]]
    """
    return {
        "actions": [encode_value(a, what="action") for a in G.graph.get("actions", ())],
        "nodes": [[encode_value(s, what="state"), _encode_counts(d.get("action_counts", {}))]
                  for s, d in G.nodes(data=True)],
        "edges": [[encode_value(u, what="state"), encode_value(v, what="state"),
                   _encode_counts(d.get("action_counts", {}))] for u, v, d in G.edges(data=True)],
    }


def graph_from_json(data):
    """Inverse of :func:`graph_to_json`, checking what it reads.

    Raises
    ------
    StateFileError
        If a count is not a non-negative integer, a state is listed twice, an edge
        joins states that are not among the nodes, or a state's counts are not the sums
        of its edges' counts, action by action (the message names them).

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> from ogahc_nx.persistence import graph_from_json, graph_to_json
    >>> G = ox.transition_graph([(0, "a", 1)])
    >>> graph_from_json(graph_to_json(G)).edges[0, 1]
    {'action_counts': {'a': 1}}
    """
    G = nx.DiGraph()
    G.graph["actions"] = {decode_value(a) for a in data["actions"]}
    for s, counts in data["nodes"]:
        s = decode_value(s)
        if s in G:
            raise StateFileError(f"state {s!r} is listed twice in the saved graph")
        G.add_node(s, action_counts=_decode_counts(counts, f"state {s!r}"))
    for u, v, counts in data["edges"]:
        u, v = decode_value(u), decode_value(v)
        for x in (u, v):
            if x not in G:
                raise StateFileError(f"the saved edge ({u!r}, {v!r}) joins state {x!r}, which "
                                     "is not among the saved states")
        G.add_edge(u, v, action_counts=_decode_counts(counts, f"edge ({u!r}, {v!r})"))
    _check_count_sums(G)
    return G


def _check_count_sums(G):
    """The invariant of a sample transition graph: ``N(s, a) = sum_s' N(s, a, s')``.

    Every state's action counts are the sums of its out-edges' counts (the same actions,
    the same totals), and every action is in ``G.graph["actions"]``; an edited file that
    breaks it would fail later, inside an update, with a ``KeyError``.
    """
    actions = G.graph["actions"]
    for s, node_counts in G.nodes(data="action_counts"):
        sums = {}
        for t, counts in G._succ[s].items():
            for a, n in counts["action_counts"].items():
                sums[a] = sums.get(a, 0) + n
        if sums != node_counts:
            a = next(a for a in {**node_counts, **sums}
                     if node_counts.get(a) != sums.get(a))
            raise StateFileError(
                f"state {s!r}, action {a!r}: the saved count N(s, a) is "
                f"{node_counts.get(a, 'missing')}, but its edges' counts add up to "
                f"{sums.get(a, 0)}")
        missing = next((a for a in node_counts if a not in actions), None)
        if missing is not None:
            raise StateFileError(f"state {s!r} has a count of action {missing!r}, which is "
                                 "not among the saved actions")


def check_saved_partition(partition, G, *, what="the saved partition"):
    """Raise :class:`StateFileError` unless ``partition`` covers exactly the states of ``G``.

    Each state must be in exactly one cluster, and no cluster may be empty.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> from ogahc_nx.persistence import check_saved_partition
    >>> G = ox.transition_graph([(0, "r", 1), (1, "r", 2)])
    >>> check_saved_partition([frozenset({0, 1}), frozenset({2})], G)
    >>> try:
    ...     check_saved_partition([frozenset({0, 1})], G)
    ... except ox.StateFileError as err:
    ...     print(err)
    the saved partition has no cluster for state 2
    """
    seen = set()
    for cluster in partition:
        if not cluster:
            raise StateFileError(f"{what} has an empty cluster")
        for v in cluster:
            if v in seen:
                raise StateFileError(f"{what} puts state {v!r} in two clusters")
            if v not in G:
                raise StateFileError(f"{what} has state {v!r}, which is not in the graph")
            seen.add(v)
    if len(seen) != G.number_of_nodes():
        missing = next(v for v in G if v not in seen)
        raise StateFileError(f"{what} has no cluster for state {missing!r}")


