"""Edge weights as arrays, straight from an integer transitions array (the large-log path).

:func:`weighted_edge_arrays` computes what :func:`ogahc_nx.weights.weighted_edges` yields
for ``transition_graph(transitions)``, without building the ``nx.DiGraph``: the counts
come from one sort of the rows' ranks (the same columns and the same checks as
:func:`ogahc_nx.transition_graph`'s counting, ``sample_graph._integer_columns``), and each
weight is the array form of the scheme's one definition in
:data:`ogahc_nx.weights.SCHEME_WEIGHTS`, formed by the same floating-point operations
(an off-policy weight of an edge taken by at most two actions is
``n1 / N(s, a1) + n2 / N(s, a2)``, with more actions the exactly rounded
:func:`math.fsum`, as :func:`ogahc_nx.weights.off_policy_weight`), so the weights are bit
for bit those of the graph path (``tests/test_edge_arrays.py`` and
``tests/test_kernel.py`` check it on random logs).
"""
import math

import numpy as np

from .sample_graph import _integer_columns, _run_starts
from .weights import WEIGHT_SCHEMES

__all__ = ["weighted_edge_arrays"]

# Above this, a key (s, s', a) of ranks would overflow int64: a lexicographic sort instead.
_KEY_LIMIT = 2**62


def weighted_edge_arrays(transitions, scheme="off_policy"):
    """``(states, I, J, W)``: sorted states and the weighted edges between their indices.

    Parameters
    ----------
    transitions : numpy array of int, shape (n, 3) or (n, 4)
        Rows ``(s, a, s')`` (or ``(s, a, r, s')``) with integer states and actions.
    scheme : {"uniform", "on_policy", "off_policy"}

    Returns
    -------
    states : list of int
        Every state (sorted: the canonical order).
    I, J : ndarray of int64
        Indices into ``states`` of each edge's ends.
    W : ndarray of float64
        The edge weights (self-loops included).
    """
    if scheme not in WEIGHT_SCHEMES:
        raise ValueError(f"unknown weight scheme {scheme!r}; expected one of {WEIGHT_SCHEMES}")
    arr = np.asarray(transitions)
    if arr.dtype == object or not np.issubdtype(arr.dtype, np.integer):
        raise TypeError(
            f"the array path needs an integer (n, 3) or (n, 4) array, got dtype {arr.dtype}; "
            "build a graph with transition_graph for other states"
        )
    cols = _integer_columns(arr)
    if cols is None:  # unsigned values beyond int64
        raise TypeError("the array path needs states and actions that fit in int64; "
                        "build a graph with transition_graph for larger ones")
    s, a, t = (np.asarray(cols[:, j], dtype=np.int64) for j in range(3))
    # Ranks first (states and actions are usually dense integers: no sort), then one
    # sort of one key (s, s', a) counts the triples and groups them by edge at once.
    states, si, ti = _ranks(s, t)
    actions, ai = _ranks(a)
    n, n_a = len(states), max(len(actions), 1)
    if n * n * n_a < _KEY_LIMIT:
        key = si * n
        key += ti
        key *= n_a
        key += ai
        del si, ti, ai
        key.sort()
        starts = _run_starts(key)
        cnt = np.diff(starts, append=len(key))
        key = key[starts]
        a_u = key % n_a
        key //= n_a  # the edge s * n + s' of each distinct triple
        starts = _run_starts(key)
        edge = key[starts]
        I, J = edge // n, edge % n
        key //= n
        s_u = key
    else:  # n**2 * n_a beyond int64: a lexicographic sort of the rank columns
        order = np.lexsort((ai, ti, si))
        si, ti, ai = si[order], ti[order], ai[order]
        same = np.r_[False, (si[1:] == si[:-1]) & (ti[1:] == ti[:-1])]
        new = ~(same & np.r_[False, ai[1:] == ai[:-1]])
        starts = np.flatnonzero(new)
        cnt = np.diff(starts, append=len(si))
        s_u, a_u = si[starts], ai[starts]
        starts = np.flatnonzero(~same[starts])
        I, J = s_u[starts], ti[new][starts]
    n_sa = np.bincount(s_u * n_a + a_u, weights=cnt, minlength=n * n_a)  # N(s, a), exact below 2**53
    if scheme == "uniform":
        W = np.ones(len(starts))
    elif scheme == "on_policy":
        W = np.add.reduceat(cnt, starts).astype(np.float64) if len(starts) else np.zeros(0)
    else:
        terms = cnt / n_sa[s_u * n_a + a_u]
        W = np.add.reduceat(terms, starts) if len(starts) else np.zeros(0)
        sizes = np.diff(starts, append=len(s_u))
        for k in np.flatnonzero(sizes > 2).tolist():  # as weighted_edges: exactly rounded
            W[k] = math.fsum(terms[starts[k]:starts[k] + sizes[k]].tolist())
    return states.tolist(), I.astype(np.int64), J.astype(np.int64), W


def _ranks(*arrays):
    """The sorted distinct values of the integer ``arrays`` and the rank of each entry.

    Values over a span not much larger than their number (the usual case: grid cells,
    action indices, hashed ids compacted by a reader) are ranked by a mask over the span,
    without sorting; others by :func:`numpy.unique`.
    """
    if not len(arrays[0]):
        return (np.zeros(0, np.int64),) + tuple(np.zeros(0, np.int64) for _ in arrays)
    lo = min(int(x.min()) for x in arrays)
    span = max(int(x.max()) for x in arrays) - lo + 1
    if span > 4 * sum(map(len, arrays)):
        values = np.unique(np.concatenate(arrays))
        return (values,) + tuple(np.searchsorted(values, x) for x in arrays)
    seen = np.zeros(span, dtype=np.bool_)
    for x in arrays:
        seen[x - lo] = True
    rank = np.cumsum(seen) - 1
    return (np.flatnonzero(seen) + lo,) + tuple(rank[x - lo] for x in arrays)
