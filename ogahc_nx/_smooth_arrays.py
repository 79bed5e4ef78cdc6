r"""SMOOTH(G, ρ)'s edge weights as arrays, for OGAHC's compiled path.

:func:`smoothed_edge_arrays` returns what
:func:`ogahc_nx.smoothing.smoothed_weighted_edges` yields — the same edges with the same
weights, bit for bit — as arrays of canonical ranks, ready for
:class:`ogahc_nx.Agglomeration`'s kernel. It reads the counts from the count model of a
:class:`ogahc_nx._counts.CountArrays` kept in step with the graph
(:meth:`~ogahc_nx._counts.CountArrays.model`: canonical ranks, rows sorted by
:math:`(s, s', a)`) instead of from the dicts of dicts, finds ``"hops"`` neighbours with a
compiled breadth-first search (euclidean and callable neighbours use the finders of
:mod:`ogahc_nx.smoothing`), and forms counts and weights in :mod:`ogahc_nx._smooth_kernel`.

The rules are those of :func:`ogahc_nx.smoothing.pseudo_counts`: a state is smoothed when
some action of ``actions`` has :math:`N(s, a) < \rho` and the state has a neighbour; its
:math:`k = \max(5, \lceil \rho \rceil)` neighbours each get
:math:`(\rho - N(s, a)) / k` pseudo transitions for every such action, and those actions
count :math:`N'(s, a) = \rho`.
"""
import math

import numpy as np

from .partitions import canonical_order
from .smoothing import neighbor_finder, resolve_neighbors

__all__ = ["smoothed_edge_arrays"]


def smoothed_edge_arrays(G, counts, rho, scheme, *, neighbors="auto", actions=None,
                         near_cache=None):
    """``(leaves, I, J, W)``: SMOOTH(G, ρ)'s weighted edges, ends as canonical ranks.

    Parameters
    ----------
    G : networkx.DiGraph
        The sample graph (for euclidean and callable neighbours, and its action set).
    counts : CountArrays
        G's counts as arrays (``counts.matches(G, ...)``).
    rho, scheme, neighbors, actions, near_cache :
        As for :func:`ogahc_nx.smoothing.smoothed_weighted_edges`.

    Returns
    -------
    leaves : list
        The states in canonical order.
    I, J : numpy.ndarray of int64
        Ranks (in ``leaves``) of each edge's tail and head.
    W : numpy.ndarray of float64
        The edge weights.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> from ogahc_nx._counts import CountArrays
    >>> from ogahc_nx._smooth_arrays import smoothed_edge_arrays
    >>> G = ox.transition_graph([(0, "r", 1), (1, "r", 2)], actions=["r"])
    >>> leaves, I, J, W = smoothed_edge_arrays(G, CountArrays.from_graph(G, 2), 2, "on_policy")
    >>> sorted(zip(I.tolist(), J.tolist(), W.tolist()))[:3]
    [(0, 1, 1.5), (0, 2, 0.5), (1, 0, 0.5)]
    """
    from . import _smooth_kernel as K

    acts = canonical_order(G.graph.get("actions", ()) if actions is None else actions)
    counts.action_ids(acts)  # actions not seen yet get columns of zeros
    model = counts.model()  # states and actions as canonical ranks, rows sorted by (s, s', a)
    position = dict(zip(model.actions, range(len(model.actions))))
    cols = np.array([position[a] for a in acts], dtype=np.int64)
    n = model.n_states
    node = counts.node_table()
    rt, ra, rn = model.T, model.A, np.asarray(model.C, dtype=np.float64)
    ptr = np.searchsorted(model.S, np.arange(n + 1))

    deficit = np.zeros(node.shape)
    smoothed = np.zeros(n, dtype=np.bool_)
    near_ptr = np.zeros(n + 1, dtype=np.int64)
    near_idx = np.zeros(0, dtype=np.int64)
    if rho > 0 and len(cols):
        sub = node[:, cols]
        need = sub < rho
        cand = np.flatnonzero(need.any(axis=1))
        k = max(5, math.ceil(rho))
        metric = resolve_neighbors(G, neighbors)
        if metric == "hops":
            by_head = np.argsort(rt, kind="stable")
            in_ptr = np.zeros(n + 1, dtype=np.int64)
            np.cumsum(np.bincount(rt, minlength=n), out=in_ptr[1:])
            p, idx = K.hop_neighbors(ptr, rt, in_ptr, model.S[by_head], np.arange(n), cand, k, False)
        else:
            p, idx = _finder_neighbors(G, model.states, metric, cand, k, near_cache)
        sizes = np.diff(p)
        keep = cand[sizes > 0]
        smoothed[keep] = True
        lengths = np.zeros(n, dtype=np.int64)
        lengths[cand] = sizes
        np.cumsum(lengths, out=near_ptr[1:])
        near_idx = idx
        gap = np.where(need[keep], rho - sub[keep], 0.0)
        deficit[keep[:, None], cols[None, :]] = gap
    I, J, W = K.smoothed_edges(ptr, rt, ra, rn, node, deficit, smoothed, near_ptr, near_idx,
                               float(rho), K.SCHEME_CODES[scheme])
    return model.states, I, J, W


def _finder_neighbors(G, states, metric, cand, k, near_cache):
    """Neighbour lists of the ``cand`` ranks (in ``states``) from :mod:`ogahc_nx.smoothing`'s
    finders, as CSR of ranks."""
    near_cache = {} if near_cache is None else near_cache
    todo = [states[i] for i in cand.tolist() if states[i] not in near_cache]
    if todo:
        near_cache.update(neighbor_finder(G, metric, k, False).many(todo))
    rank = dict(zip(states, range(len(states))))
    lists = [[rank[t] for t in near_cache[states[i]]] for i in cand.tolist()]
    ptr = np.zeros(len(lists) + 1, dtype=np.int64)
    np.cumsum([len(x) for x in lists], out=ptr[1:])
    idx = np.fromiter((i for x in lists for i in x), dtype=np.int64, count=int(ptr[-1]))
    return ptr, idx
