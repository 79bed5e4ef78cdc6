"""JSON encoding of states, actions and sample transition graphs, with atomic writes.

Never pickle: a state file is plain JSON that any tool can read. Tuples are tagged so
that ``(x, y)`` states come back as tuples; a SHA-256 checksum of the payload detects
truncated or edited files.
"""
import hashlib
import json
import math
import os
from numbers import Integral, Real

import networkx as nx
import numpy as np

from .atomic import atomic_path
from .errors import StateFileError

__all__ = ["StateFileError", "encode_value", "decode_value", "graph_to_json", "graph_from_json",
           "write_json_atomic", "read_checked_json", "jsonable"]


def encode_value(x, *, what="value"):
    """A JSON-compatible form of a state/action: numbers, strings, None, tagged tuples."""
    if x is None or isinstance(x, (str, bool)):
        return x
    if isinstance(x, Integral):
        return int(x)
    if isinstance(x, Real):
        return float(x)
    if isinstance(x, (tuple, np.ndarray)):
        return {"tuple": [encode_value(v, what=what) for v in x]}
    if isinstance(x, frozenset):
        return {"frozenset": [encode_value(v, what=what) for v in sorted(x, key=repr)]}
    raise TypeError(
        f"cannot save {what} {x!r} of type {type(x).__name__} as JSON; states and actions must "
        "be numbers, strings, None or tuples of them"
    )


def decode_value(x):
    """Inverse of :func:`encode_value`."""
    if isinstance(x, dict):
        if "tuple" in x:
            return tuple(decode_value(v) for v in x["tuple"])
        if "frozenset" in x:
            return frozenset(decode_value(v) for v in x["frozenset"])
        raise StateFileError(f"unknown tagged value {x!r}")
    if isinstance(x, list):
        raise StateFileError(f"untagged list {x!r} where a state or action was expected")
    return x


def jsonable(x):
    """``x`` with numpy scalars and arrays, tuples and paths turned into plain JSON values.

    Non-finite floats become ``None`` (JSON has no NaN); keys become strings; anything
    else unknown becomes its ``str``. For summaries and reports, not for state files
    (those use :func:`encode_value`, which round-trips).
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


def _decode_counts(pairs):
    return {decode_value(a): n for a, n in pairs}


def graph_to_json(G):
    """The counts of a sample transition graph as a JSON-compatible dict."""
    return {
        "actions": [encode_value(a, what="action") for a in G.graph.get("actions", ())],
        "nodes": [[encode_value(s, what="state"), _encode_counts(d.get("action_counts", {}))]
                  for s, d in G.nodes(data=True)],
        "edges": [[encode_value(u, what="state"), encode_value(v, what="state"),
                   _encode_counts(d.get("action_counts", {}))] for u, v, d in G.edges(data=True)],
    }


def graph_from_json(data):
    """Inverse of :func:`graph_to_json`."""
    G = nx.DiGraph()
    G.graph["actions"] = {decode_value(a) for a in data["actions"]}
    for s, counts in data["nodes"]:
        G.add_node(decode_value(s), action_counts=_decode_counts(counts))
    for u, v, counts in data["edges"]:
        G.add_edge(decode_value(u), decode_value(v), action_counts=_decode_counts(counts))
    return G


def _digest(payload):
    text = json.dumps(payload, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()


def write_json_atomic(path, payload, *, kind):
    """Write ``{"format": kind, "sha256": ..., "payload": payload}`` atomically.

    The file is written to a temporary file in the same directory, flushed to disk and
    renamed over ``path``: a crash leaves either the old file or the new one, never a
    partial file.
    """
    document = {"format": kind, "sha256": _digest(payload), "payload": payload}
    text = json.dumps(document, allow_nan=False)
    with atomic_path(path) as tmp:
        tmp.write_text(text)


def read_checked_json(path, *, kind):
    """Read a file written by :func:`write_json_atomic`; verify format and checksum."""
    path = os.fspath(path)
    try:
        with open(path) as f:
            document = json.load(f)
    except FileNotFoundError:
        raise
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise StateFileError(f"{path}: not a valid state file (truncated or corrupt JSON: {err})") from None
    if not isinstance(document, dict) or document.get("format") != kind:
        raise StateFileError(f"{path}: not a {kind} state file")
    payload = document.get("payload")
    if payload is None or document.get("sha256") != _digest(payload):
        raise StateFileError(f"{path}: checksum mismatch; the state file was edited or damaged")
    return payload
