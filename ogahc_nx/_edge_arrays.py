"""Edge weights as arrays, straight from an integer transitions array (the large-log path).

:func:`weighted_edge_arrays` computes what :func:`ogahc_nx.weights.weighted_edges` yields
for ``transition_graph(transitions)``, without building the ``nx.DiGraph``: the counts
come from the same vectorised counting as :func:`ogahc_nx.transition_graph`, and each
weight is the array form of the scheme's one definition in
:data:`ogahc_nx.weights.SCHEME_WEIGHTS`, formed by the same floating-point operations
(an off-policy weight of an edge taken by at most two actions is
``n1 / N(s, a1) + n2 / N(s, a2)``, with more actions the exactly rounded
:func:`math.fsum`, as :func:`ogahc_nx.weights.off_policy_weight`), so the weights are bit
for bit those of the graph path (``tests/test_kernel.py`` checks it on random logs).
"""
import math

import numpy as np

from .sample_graph import _count_triples
from .weights import WEIGHT_SCHEMES

__all__ = ["weighted_edge_arrays"]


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
    counted = _count_triples(arr)
    if not isinstance(counted, tuple):  # unsigned values beyond int64
        raise TypeError("the array path needs states and actions that fit in int64; "
                        "build a graph with transition_graph for larger ones")
    triples, cnt = counted
    s, a, t = triples[:, 0], triples[:, 1], triples[:, 2]
    states, si, ti = _ranks(s, t)
    actions, ai = np.unique(a, return_inverse=True)
    ai = ai.ravel()
    n_sa = np.bincount(si * len(actions) + ai, weights=cnt,
                       minlength=len(states) * len(actions))  # N(s, a), exact below 2**53
    # Group the (s, a, s') rows by edge (s, s'): sorted by (s, s', a), one sort of one key
    # where it fits in int64 (the triples are distinct, so any sort gives this order).
    if len(states) ** 2 * max(len(actions), 1) < 2**62:
        order = np.argsort((si * len(states) + ti) * len(actions) + ai)
    else:
        order = np.lexsort((ai, ti, si))
    edge = (si * len(states) + ti)[order]
    starts = np.flatnonzero(np.r_[True, edge[1:] != edge[:-1]]) if len(edge) else np.zeros(0, np.int64)
    I, J = si[order][starts], ti[order][starts]
    if scheme == "uniform":
        W = np.ones(len(starts))
    elif scheme == "on_policy":
        W = np.add.reduceat(cnt[order], starts).astype(np.float64) if len(starts) else np.zeros(0)
    else:
        terms = cnt[order] / n_sa[(si * len(actions) + ai)[order]]
        W = np.add.reduceat(terms, starts) if len(starts) else np.zeros(0)
        sizes = np.diff(np.r_[starts, len(edge)])
        for k in np.flatnonzero(sizes > 2).tolist():  # as weighted_edges: exactly rounded
            W[k] = math.fsum(terms[starts[k]:starts[k] + sizes[k]].tolist())
    return states.tolist(), I.astype(np.int64), J.astype(np.int64), W


def _ranks(s, t):
    """The sorted distinct states of ``s`` and ``t`` and the rank of each entry.

    Integer states over a span not much larger than their number (the usual case: grid
    cells, hashed ids compacted by a reader) are ranked by a mask over the span, without
    sorting; others by :func:`numpy.unique`.
    """
    if not len(s):
        return np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, np.int64)
    lo = min(int(s.min()), int(t.min()))
    span = max(int(s.max()), int(t.max())) - lo + 1
    if span > 4 * (len(s) + len(t)):
        states = np.unique(np.concatenate([s, t]))
        return states, np.searchsorted(states, s), np.searchsorted(states, t)
    seen = np.zeros(span, dtype=np.bool_)
    seen[s - lo] = True
    seen[t - lo] = True
    rank = np.cumsum(seen) - 1
    return np.flatnonzero(seen) + lo, rank[s - lo], rank[t - lo]
