r"""SMOOTH(G, ρ): "assume high connectivity in the face of uncertainty" (Section 3.4).

For every state-action pair with :math:`N(s, a) < \rho`, the pseudo count
:math:`(\rho - N(s, a)) / k` is added to :math:`N(s, a, s')` for each :math:`s'` among the
:math:`k = \max(5, \rho)` nearest neighbours of :math:`s`, and :math:`N(s, a)` is set to
:math:`\rho`. Under-explored regions thus look densely connected, and the clustering does
not place bottlenecks there prematurely.

References
----------
.. [1] J. H. Metzen, "Online Skill Discovery using Graph-based Clustering", EWRL 2012,
   Section 3.4 (SMOOTH).
"""
import math
import warnings
from collections import namedtuple
from numbers import Number

import networkx as nx
import numpy as np
from networkx.utils import not_implemented_for

from .partitions import canonical_order
from .sample_graph import clear_cache, undirected_bfs_layers
from .errors import ParameterError
from .validation import check_arguments
from .weights import SCHEME_WEIGHTS, check_counts

__all__ = ["smooth", "nearest_neighbors", "pseudo_counts", "PseudoCounts", "smoothed_node_counts",
           "smoothed_edge_counts", "smoothed_weighted_edges", "resolve_neighbors"]



@not_implemented_for("undirected")
@not_implemented_for("multigraph")
def smooth(G, rho, *, neighbors="auto", actions=None, include_self=False):
    r"""SMOOTH(G, ρ): a copy of ``G`` with pseudo transitions for under-explored states.

    Parameters
    ----------
    G : networkx.DiGraph
        A sample transition graph (real counts). It is not changed.
    rho : float >= 0
        ρ. ``rho = 0`` returns a copy with unchanged counts.
    neighbors : {"auto", "euclidean", "hops"} or callable, default "auto"
        Which visited states are the k nearest neighbours of s:

        * ``"euclidean"``: states are numbers or equal-length numeric tuples/arrays;
          nearest by Euclidean distance (a :class:`scipy.spatial.cKDTree`, built once
          per call);
        * ``"hops"``: breadth-first distance in the undirected sample graph;
        * a callable ``(G, s, k) -> list of states`` (each must be a node of ``G``);
        * ``"auto"``: euclidean when every state is a tuple (or array) of numbers of one
          length — coordinates — and hops otherwise. Plain integer states are taken to
          be indices (as in Gymnasium's discrete environments, where states 3 and 4 of
          FrozenLake are not neighbours), so they use hops; pass ``"euclidean"`` if
          scalar states are positions on a line.

        Ties in distance are broken by the canonical node order (sorted states), so the
        result does not depend on insertion order. When G has fewer than k other
        states, all of them are used.
    actions : iterable, optional
        The actions that get pseudo counts. Default: ``G.graph["actions"]`` — every action
        of the action set, whether it was tried in s or not.
    include_self : bool, default False
        Whether s counts as its own neighbour (distance 0). By default it does not:
        pseudo transitions lead to *other* states, which is what makes an unexplored
        region look connected.

    Returns
    -------
    G' : networkx.DiGraph
        ``"action_counts"`` on nodes and edges hold real + pseudo counts (what the
        clustering uses); ``"pseudo_counts"`` holds the pseudo part alone (absent where
        there is none), so real counts are ``action_counts - pseudo_counts``. Edges that
        only pseudo transitions created are in G' only. ``G'.graph["rho"] = rho``.

    Notes
    -----
    :math:`k = \max(5, \lceil\rho\rceil)` (the paper writes :math:`\max(5, \rho)` for integer ρ).
    When G has fewer than k other states, the deficit :math:`\rho - N(s, a)` is shared
    equally among those found, so that :math:`\sum_{s'} N(s, a, s') = N(s, a) = \rho`
    holds in G' whenever it held in G.

    Examples
    --------
    A corridor of 8 states where only state 0 was tried (twice) with action "r":

    >>> import ogahc_nx as ox
    >>> G = ox.transition_graph([(0, "r", 1), (0, "r", 1)], actions=["r"])
    >>> G.add_nodes_from(range(2, 8), action_counts={})  # visited, never acted in
    >>> H = ox.smooth(G, 4, neighbors=lambda G, s, k: [t for t in range(s + 1, s + 1 + k) if t in G][:k])
    >>> H.nodes[0]["action_counts"], H.nodes[0]["pseudo_counts"]
    ({'r': 4}, {'r': 2})
    >>> H.edges[0, 1]["action_counts"]  # 2 real + (4 - 2) / 5 pseudo
    {'r': 2.4}
    >>> ox.smooth(G, 0).edges[0, 1]["action_counts"]
    {'r': 2}
    """
    check_arguments("smooth", rho=rho, neighbors=neighbors)
    return _smooth(G, rho, check_counts(G), neighbors, actions, include_self)


def _smooth(G, rho, node_counts, neighbors="auto", actions=None, include_self=False):
    """SMOOTH on a graph whose counts were validated (``node_counts`` from check_counts)."""
    pseudo = _pseudo_counts(G, rho, node_counts, neighbors, actions, include_self)
    # Plain dicts first, one NetworkX bulk insert at the end (views cost per access).
    order = canonical_order(G)
    nodes = {}
    for s in order:
        attrs = G._node[s].copy()
        attrs.pop("pseudo_counts", None)
        p = pseudo.get(s)
        if p is None:
            attrs["action_counts"] = node_counts[s].copy()
        else:
            attrs["action_counts"] = smoothed_node_counts(node_counts[s], p, rho)
            attrs["pseudo_counts"] = dict(p.node)
        nodes[s] = attrs
    succ = {}
    for s in order:
        out = succ[s] = {}
        for t, d in G._succ[s].items():
            attrs = d.copy()
            attrs.pop("pseudo_counts", None)
            attrs["action_counts"] = attrs.get("action_counts", {}).copy()
            out[t] = attrs
        p = pseudo.get(s)
        if p is not None:
            for t in p.near:
                d = out.get(t)
                if d is None:
                    d = out[t] = {"action_counts": {}}
                d["action_counts"] = smoothed_edge_counts(d["action_counts"], p)
                d["pseudo_counts"] = smoothed_edge_counts({}, p)
    actions = canonical_order(G.graph.get("actions", ()) if actions is None else actions)
    H = nx.DiGraph()
    H.graph.update(G.graph)
    H.graph["actions"] = set(G.graph.get("actions", ())) | set(actions)
    H.graph["rho"] = rho
    # Fill the new DiGraph's adjacency storage directly (what add_edges_from would build,
    # without copying every attribute dict once more). H is new and unused, so there is
    # no cached view to invalidate; clear the cache anyway, as NetworkX's own mutators do.
    H._node.update(nodes)
    pred = {s: {} for s in nodes}
    for s, out in succ.items():
        for t, d in out.items():
            pred[t][s] = d
    H._succ.update(succ)
    H._pred.update(pred)
    clear_cache(H)
    return H


PseudoCounts = namedtuple("PseudoCounts", ["near", "node", "edge"])
PseudoCounts.__doc__ = r"""SMOOTH's pseudo counts of one under-explored state s.

``near``: the neighbours s' that get pseudo transitions; ``node``: ``{a: ρ - N(s, a)}``,
the pseudo part of :math:`N'(s, a)`; ``edge``: ``{a: (ρ - N(s, a)) / len(near)}``, the
pseudo part of :math:`N'(s, a, s')` for every s' in ``near``.

Examples
--------
>>> from ogahc_nx.smoothing import PseudoCounts
>>> p = PseudoCounts(near=[1, 2], node={"r": 1}, edge={"r": 0.5})
>>> p.edge["r"] * len(p.near) == p.node["r"]
True
"""


def pseudo_counts(G, rho, node_counts, *, neighbors="auto", actions=None, include_self=False,
                  near_cache=None):
    r"""SMOOTH(G, ρ) as data: the pseudo counts of every state it changes.

    The one source of smoothed counts: :func:`smooth` builds G' from them, and
    :func:`smoothed_weighted_edges` (OGAHC) turns them into edge weights directly.

    Parameters
    ----------
    G : networkx.DiGraph
        A sample transition graph with valid counts.
    rho : float >= 0
    node_counts : dict
        ``{s: {a: N(s, a)}}`` of ``G`` (from :func:`ogahc_nx.weights.check_counts`).
    neighbors, actions, include_self :
        As for :func:`smooth`.
    near_cache : dict, optional
        Neighbour lists found before for the same node set and parameters (filled in
        here); neighbours depend on the visited states alone.

    Returns
    -------
    dict
        ``{s: PseudoCounts(near, node, edge)}`` for the states with :math:`N(s, a) < 
ho`
        for some action and at least one neighbour, in canonical order.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> from ogahc_nx.smoothing import pseudo_counts
    >>> from ogahc_nx.weights import check_counts
    >>> G = ox.transition_graph([(0, "r", 1), (1, "r", 2)], actions=["r"])
    >>> pseudo_counts(G, 2, check_counts(G))[0]
    PseudoCounts(near=[1, 2], node={'r': 1}, edge={'r': 0.5})
    """
    check_arguments("pseudo_counts", rho=rho, neighbors=neighbors)
    return _pseudo_counts(G, rho, node_counts, neighbors, actions, include_self, near_cache)


def _pseudo_counts(G, rho, node_counts, neighbors, actions, include_self, near_cache=None):
    """:func:`pseudo_counts` with ``rho`` and ``neighbors`` checked by the caller."""
    if rho == 0:
        return {}
    actions = canonical_order(G.graph.get("actions", ()) if actions is None else actions)
    deficits, near_all = _deficits(G, rho, node_counts, canonical_order(G), actions, neighbors,
                                   include_self, near_cache)
    out = {}
    for s, missing in deficits.items():
        near = near_all[s]
        if near:
            share = len(near)
            out[s] = PseudoCounts(near, dict(missing), {a: deficit / share for a, deficit in missing})
    return out


def smoothed_node_counts(counts, pseudo, rho):
    r""":math:`N'(s, a)`: ρ for the actions SMOOTH tops up, the real count otherwise.

    Examples
    --------
    >>> from ogahc_nx.smoothing import PseudoCounts, smoothed_node_counts
    >>> smoothed_node_counts({"r": 1, "l": 5}, PseudoCounts([1], {"r": 2}, {"r": 2.0}), 3)
    {'r': 3, 'l': 5}
    """
    return {**counts, **{a: rho for a in pseudo.node}}


def smoothed_edge_counts(edge_counts, pseudo):
    r""":math:`N'(s, a, s') = N(s, a, s') + (\rho - N(s, a)) / k` for a neighbour s' of s.

    Examples
    --------
    >>> from ogahc_nx.smoothing import PseudoCounts, smoothed_edge_counts
    >>> smoothed_edge_counts({"r": 1}, PseudoCounts([1, 2], {"r": 1, "l": 3}, {"r": 0.5, "l": 1.5}))
    {'r': 1.5, 'l': 1.5}
    """
    ec = dict(edge_counts)
    for a, add in pseudo.edge.items():
        ec[a] = ec.get(a, 0) + add
    return ec


def _deficits(G, rho, node_counts, order, actions, neighbors, include_self, near_cache=None):
    """``{s: [(a, rho - N(s, a)), ...]}`` for under-explored states, and their neighbours."""
    deficits = {}
    for s in order:
        counts = node_counts[s]
        missing = [(a, rho - counts.get(a, 0)) for a in actions if counts.get(a, 0) < rho]
        if missing:
            deficits[s] = missing
    if near_cache is None:
        near_cache = {}
    todo = [s for s in deficits if s not in near_cache]
    if todo:
        k = max(5, math.ceil(rho))
        near_cache.update(neighbor_finder(G, neighbors, k, include_self).many(todo))
    return deficits, near_cache


def smoothed_weighted_edges(G, rho, node_counts, scheme, *, neighbors="auto", actions=None,
                            include_self=False, near_cache=None):
    """``(s, s', w)`` of ``SMOOTH(G, rho)`` under ``scheme``, without building G'.

    The same numbers as ``weighted_edges(smooth(G, rho, ...), scheme)``, bit for bit
    (tested): the counts come from :func:`pseudo_counts`, :func:`smoothed_node_counts`
    and :func:`smoothed_edge_counts`, the weights from the scheme's function in
    :data:`ogahc_nx.weights.SCHEME_WEIGHTS`, as on the graph path. OGAHC needs only
    these weights, and building G' (a dict per edge and action) costs more than
    clustering it. ``G``'s counts must be valid (``node_counts`` as for
    :func:`pseudo_counts`).

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> from ogahc_nx.smoothing import smoothed_weighted_edges
    >>> from ogahc_nx.weights import check_counts
    >>> G = ox.transition_graph([(0, "r", 1), (1, "r", 2)], actions=["r"])
    >>> sorted(smoothed_weighted_edges(G, 2, check_counts(G), "on_policy"))[:3]
    [(0, 1, 1.5), (0, 2, 0.5), (1, 0, 0.5)]
    """
    check_arguments("smoothed_weighted_edges", rho=rho, neighbors=neighbors)
    weight = SCHEME_WEIGHTS[scheme]
    pseudo = _pseudo_counts(G, rho, node_counts, neighbors, actions, include_self, near_cache)
    succ, get_pseudo, edge_counts = G._succ, pseudo.get, smoothed_edge_counts
    for s in canonical_order(G):
        counts = node_counts[s]
        real = succ[s]
        p = get_pseudo(s)
        if p is None:  # not smoothed: the real counts
            for t, d in real.items():
                yield s, t, weight(d.get("action_counts", _EMPTY), counts)
            continue
        near = p.near
        smoothed = smoothed_node_counts(counts, p, rho)
        # Targets reached by pseudo transitions only all get the same weight
        # (their counts are smoothed_edge_counts({}, p), equal to p.edge).
        pseudo_only = weight(p.edge, smoothed)
        for t in near:
            if t not in real:
                yield s, t, pseudo_only
        near_set = set(near)
        for t, d in real.items():
            ec = d.get("action_counts", _EMPTY)
            yield s, t, weight(edge_counts(ec, p) if t in near_set else ec, smoothed)


_EMPTY = {}


@not_implemented_for("undirected")
@not_implemented_for("multigraph")
def nearest_neighbors(G, s, k, *, neighbors="auto", include_self=False, metric=None):
    """The k nearest visited states of ``s`` as :func:`smooth` picks them.

    Parameters
    ----------
    G : networkx.DiGraph
        A sample transition graph.
    s : node
    k : int
    neighbors : {"auto", "euclidean", "hops"} or callable, default "auto"
        As for :func:`smooth`.
    include_self : bool, default False
    metric :
        Deprecated alias of ``neighbors`` (removed in 0.3).

    Builds the search structure for this one query; :func:`smooth` builds it once for
    all states.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> G = ox.transition_graph([((x, 0), 0, (x + 1, 0)) for x in range(6)])
    >>> from ogahc_nx.smoothing import nearest_neighbors
    >>> nearest_neighbors(G, (2, 0), 3)
    [(1, 0), (3, 0), (0, 0)]
    >>> nearest_neighbors(G, (2, 0), 2, neighbors="hops")
    [(1, 0), (3, 0)]
    """
    if metric is not None:
        warnings.warn("nearest_neighbors(metric=...) is deprecated and will be removed in 0.3; "
                      "use neighbors=...", DeprecationWarning, stacklevel=3)
        neighbors = metric
    check_arguments("nearest_neighbors", neighbors=neighbors)
    return neighbor_finder(G, neighbors, k, include_self)(s)


class _Finder:
    """Nearest-neighbour search: ``finder(s)`` for one state, ``finder.many(states)``."""

    def __init__(self, one, many=None):
        self._one, self._many = one, many

    def __call__(self, s):
        return self._one(s)

    def many(self, states):
        if self._many is not None:
            return self._many(states)
        return {s: self._one(s) for s in states}


def resolve_neighbors(G, neighbors):
    """What ``neighbors`` means for G: ``"euclidean"``, ``"hops"`` or the callable itself.

    Resolves ``"auto"`` as :func:`smooth` documents it.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> from ogahc_nx.smoothing import resolve_neighbors
    >>> resolve_neighbors(ox.transition_graph([((0, 0), 0, (0, 1))]), "auto")
    'euclidean'
    >>> resolve_neighbors(ox.transition_graph([(0, 0, 1)]), "auto")
    'hops'
    """
    if callable(neighbors) or neighbors != "auto":
        return neighbors
    coords = _coordinates(G)
    return "euclidean" if coords is not None and _all_tuples(coords[0]) else "hops"


def neighbor_finder(G, neighbors, k, include_self):
    """The finder of SMOOTH's ``k`` neighbours of a state: ``finder(s)``, ``finder.many(states)``.

    One per rule of :func:`nearest_neighbors` (``"euclidean"``, ``"hops"``, a callable);
    OGAHC's compiled path (:mod:`ogahc_nx._smooth_arrays`) uses it for the rules it does
    not compile.
    """
    if callable(neighbors):
        return _Finder(_callable_finder(G, neighbors, k))
    neighbors = resolve_neighbors(G, neighbors)  # checked by the public functions
    if neighbors == "euclidean":
        coords = _coordinates(G)
        if coords is None:
            raise ParameterError(
                "neighbors='euclidean' needs numeric states (numbers or equal-length numeric "
                "tuples); use neighbors='hops' or a callable", "neighbors"
            )
        return _euclidean_finder(coords, k, include_self)
    return _Finder(_hops_finder(G, k, include_self))


def _all_tuples(states):
    return all(isinstance(s, (tuple, np.ndarray)) for s in states)


def _coordinates(G):
    """States as an (n, d) float array in canonical order, or None if not all numeric."""
    order = canonical_order(G)
    if not order:
        return None
    rows = []
    dim = None
    for s in order:
        if isinstance(s, Number) and not isinstance(s, bool):
            row = (s,)
        elif isinstance(s, (tuple, np.ndarray)) and all(
            isinstance(x, Number) and not isinstance(x, bool) for x in s
        ):
            row = tuple(s)
        else:
            return None
        if dim is None:
            dim = len(row)
        elif len(row) != dim or dim == 0:
            return None
        rows.append(row)
    coords = np.asarray(rows, dtype=float)
    if not np.isfinite(coords).all():
        return None
    return order, coords


def _euclidean_finder(coords, k, include_self):
    from scipy.spatial import cKDTree

    order, X = coords
    rank = {s: i for i, s in enumerate(order)}
    tree = cKDTree(X)
    n = len(order)
    want = min(k + (0 if include_self else 1), n)

    def settled(dist, m):
        # Enough candidates to break ties at the k-th distance by canonical order?
        return m == n or dist[-1] > dist[want - 1] * (1 + 1e-12) + 1e-12

    def pick(i, dist, idx):
        pairs = sorted(zip(dist.tolist(), idx.tolist()))  # (distance, canonical rank)
        chosen = [j for _, j in pairs if include_self or j != i][:k]
        return [order[j] for j in chosen]

    def one(s):
        i = rank[s]
        m = min(want + 8, n)
        while True:
            dist, idx = tree.query(X[i], k=m)
            dist, idx = np.atleast_1d(dist), np.atleast_1d(idx)
            if settled(dist, m):
                return pick(i, dist, idx)
            m = min(2 * m, n)

    def many(states):
        if not states:
            return {}
        rows = np.array([rank[s] for s in states])
        m = min(want + 8, n)
        dist, idx = tree.query(X[rows], k=m)
        dist, idx = dist.reshape(len(rows), -1), idx.reshape(len(rows), -1)
        return {s: pick(i, d, j) if settled(d, m) else one(s)
                for s, i, d, j in zip(states, rows.tolist(), dist, idx)}

    return _Finder(one, many)


def _hops_finder(G, k, include_self):
    rank = {s: i for i, s in enumerate(canonical_order(G))}.__getitem__

    def find(s):
        out = [s] if include_self else []
        if len(out) >= k:
            return out
        layers = undirected_bfs_layers(G, [s])
        next(layers)
        for layer in layers:  # ties within a layer: canonical order
            out.extend(sorted(layer, key=rank)[: k - len(out)])
            if len(out) >= k:
                break
        return out

    return find


def _callable_finder(G, func, k):
    def find(s):
        near = list(func(G, s, k))
        unknown = [t for t in near if t not in G]
        if unknown:
            raise ValueError(
                f"the neighbors callable returned states that are not in G for state {s!r}: "
                f"{unknown[:5]!r}"
            )
        if len(set(near)) != len(near):
            raise ValueError(f"the neighbors callable returned duplicate states for state {s!r}")
        return near

    return find
