"""The storage dicts of a sample transition graph, built straight from counted triples.

The vectorised ingestion path of :func:`ogahc_nx.transition_graph` for an integer
array: :func:`fill_from_triples` writes into an empty ``nx.DiGraph`` exactly what
:func:`ogahc_nx.sample_graph._fill_empty` writes when it iterates the counts
``{(s, a, s'): n}`` in sorted order -- the same nodes, edges and attribute dicts, inserted
in the same order -- but decides that order with NumPy and builds each dict in one C-level
call (``dict(zip(...))``) per node, instead of several dict operations per triple.

What the per-triple loop does, and so what is reproduced here, for triples sorted by
``(s, a, s')``:

* a node is inserted when it first appears, as the tail ``s`` or the head ``s'`` of a
  triple (tail before head within a triple);
* ``N(s, a)`` (the node's ``"action_counts"``) lists the actions in ascending order;
* an edge ``(s, s')`` is created by its first triple (the smallest action), so the
  successors of ``s`` are ordered by ``(smallest action, s')`` and the predecessors of
  ``s'`` by ``s``; an edge's ``"action_counts"`` lists its actions in ascending order;
* the actions join ``G.graph["actions"]`` in order of first appearance.
"""
from itertools import islice

import networkx as nx
import numpy as np

from .model import attach

__all__ = ["fill_from_triples"]


def fill_from_triples(G, triples, counts, *, decode_state=None, decode_action=None):
    """Fill the empty ``G`` with sorted distinct ``triples`` ``(k, 3)`` and their ``counts``.

    ``triples`` must be int64 rows ``(s, a, s')`` sorted lexicographically without
    repeats (as :func:`ogahc_nx._counts.count_triples` returns them); ``counts``
    the positive count of each row. Returns the total count (a Python int). NetworkX's
    per-graph cache is cleared, and the count model of the triples attached to ``G``
    (:func:`ogahc_nx._counts.counts_of` builds it on first use).

    ``decode_state`` / ``decode_action``, if given, turn an int64 array of codes into
    the list of the states / actions they stand for (a one-to-one coding, as the file
    readers' coders): the graph is then the per-triple loop's over the decoded
    triples, visited in the order of the codes. By default the codes are the values.

    Examples
    --------
    >>> import networkx as nx
    >>> import numpy as np
    >>> from ogahc_nx._counts import fill_from_triples
    >>> G = nx.DiGraph(actions=set())
    >>> fill_from_triples(G, np.array([[0, 1, 1], [0, 2, 1], [1, 0, 0]]), np.array([2, 1, 3]))
    6
    >>> G.nodes[0]["action_counts"], G.edges[0, 1]["action_counts"], list(G.pred[0])
    ({1: 2, 2: 1}, {1: 2, 2: 1}, [1])
    """
    k = len(triples)
    actions = G.graph["actions"]
    if k == 0:
        return 0
    S, A, T = triples[:, 0], triples[:, 1], triples[:, 2]
    counts = np.asarray(counts, dtype=np.int64)
    dec_s = np.ndarray.tolist if decode_state is None else decode_state
    dec_a = np.ndarray.tolist if decode_action is None else decode_action
    lo = min(int(S[0]), int(T.min()))
    n_s = max(int(S[-1]), int(T.max())) - lo + 1

    # N(s, a): runs of equal (s, a) in the sorted triples, grouped by s.
    sa_start = np.flatnonzero(np.r_[True, (S[1:] != S[:-1]) | (A[1:] != A[:-1])])
    node_counts = _grouped_dicts(S[sa_start], dec_a(A[sa_start]),
                                 np.add.reduceat(counts, sa_start).tolist(), dec_s)

    # Edges: the triples reordered by (s, s', a); an edge is a run of equal (s, s').
    if n_s * n_s < 2**62:  # stable: within an edge the actions stay in ascending order
        by_edge = np.argsort((S - lo) * n_s + (T - lo), kind="stable")
    else:
        by_edge = np.lexsort((A, T, S))
    Se, Te = S[by_edge], T[by_edge]
    e_start = np.flatnonzero(np.r_[True, (Se[1:] != Se[:-1]) | (Te[1:] != Te[:-1])])
    e_size = np.diff(np.r_[e_start, k])
    # The loop creates an edge at its first triple (the smallest action), so in creation
    # order the edges are sorted by that triple's index -- distinct per edge: a scatter
    # instead of a sort.
    slot = np.full(k, -1, dtype=np.int64)
    slot[by_edge[e_start]] = np.arange(len(e_start))
    creation = slot[slot >= 0]
    e_start, e_size = e_start[creation], e_size[creation]
    es, et = Se[e_start], Te[e_start]
    attrs = _edge_attrs(A[by_edge], counts[by_edge], e_start, e_size, dec_a)
    succ = _grouped_dicts(es, dec_s(et), attrs, dec_s)
    by_head = np.argsort(et, kind="stable")
    pred = _grouped_dicts(et[by_head], dec_s(es[by_head]), list(map(attrs.__getitem__, by_head.tolist())),
                          dec_s)

    order = dec_s(_in_order_of_appearance(np.column_stack([S, T]).ravel()))  # s before s'
    get = node_counts.get
    G._node.update(zip(order, [{"action_counts": get(v) or {}} for v in order]))
    get = succ.get
    G._succ.update(zip(order, [get(v) or {} for v in order]))
    get = pred.get
    G._pred.update(zip(order, [get(v) or {} for v in order]))
    actions.update(dec_a(_in_order_of_appearance(A)))
    clear = getattr(nx, "_clear_cache", None)
    if clear is not None:
        clear(G)
    attach(G, triples, counts, decode_state=decode_state, decode_action=decode_action)
    return int(counts.sum())


def _grouped_dicts(keys, inner_keys, values, decode):
    """``{key: {inner_key: value}}`` over runs of equal ``keys`` (a sorted-by-key array)."""
    start = np.flatnonzero(np.r_[True, keys[1:] != keys[:-1]])
    sizes = np.diff(np.r_[start, len(keys)]).tolist()
    pairs = zip(inner_keys, values)
    return dict(zip(decode(keys[start]), [dict(islice(pairs, m)) for m in sizes]))


def _edge_attrs(actions, counts, start, size, decode):
    """``[{"action_counts": {a: n, ...}}]``, one per run ``actions[i:i + m]``, ``counts[i:i + m]``.

    Runs of one or two actions (nearly every edge) are built as dict displays in one
    comprehension, longer ones get their further actions added afterwards.
    """
    A1, C1 = decode(actions[start]), counts[start].tolist()
    if size.max() == 1:
        return [{"action_counts": {a: n}} for a, n in zip(A1, C1)]
    second = np.minimum(start + 1, len(actions) - 1)
    A2, C2 = decode(actions[second]), counts[second].tolist()
    out = [{"action_counts": {a1: n1, a2: n2}} if m == 2 else {"action_counts": {a1: n1}}
           for a1, n1, a2, n2, m in zip(A1, C1, A2, C2, size.tolist())]
    more = np.flatnonzero(size > 2)
    if len(more):
        A, C = decode(actions), counts.tolist()
        for e, i, m in zip(more.tolist(), start[more].tolist(), size[more].tolist()):
            out[e]["action_counts"].update(zip(A[i + 1:i + m], C[i + 1:i + m]))
    return out


def _in_order_of_appearance(values):
    """The distinct ``values`` in order of first appearance."""
    lo, n = int(values.min()), len(values)
    span = int(values.max()) - lo + 1
    if span <= max(1 << 24, 4 * n):
        first = np.full(span, n, dtype=np.int64)
        np.minimum.at(first, values - lo, np.arange(n))
        seen = np.flatnonzero(first < n)
        return seen[np.argsort(first[seen])] + lo
    uniq, first = np.unique(values, return_index=True)
    return uniq[np.argsort(first)]
