r"""The sample transition graph of Section 3.1.

A sample transition graph is an :class:`networkx.DiGraph` whose nodes are the visited
states and whose edges are the observed one-step transitions. The counts of the paper are
stored as attributes:

* node attribute ``"action_counts"``: ``{a: N(s, a)}``,
* edge attribute ``"action_counts"``: ``{a: N(s, a, s')}``,
* graph attribute ``"actions"``: the set of actions seen (or declared).
"""
import math
from collections import Counter
from collections.abc import Hashable
from numbers import Integral, Number

import networkx as nx
import numpy as np

from ._gc import gc_paused
from ._counts import count_triples, fill_from_triples

__all__ = ["transition_graph", "add_transitions"]



def transition_graph(transitions, *, actions=None):
    r"""Build the sample transition graph from observed transitions.

    Parameters
    ----------
    transitions : iterable of tuples or numpy array
        Each item is ``(s, a, s_next)`` or ``(s, a, r, s_next)`` (the reward is ignored:
        skills are task independent). States and actions may be any hashable objects.
        An integer array of shape ``(n, 3)`` or ``(n, 4)`` takes a vectorised path.
    actions : iterable, optional
        The full action set :math:`A`. Actions never tried are still part of
        ``G.graph["actions"]`` (smoothing gives them pseudo counts). By default the set of
        actions seen.

    Returns
    -------
    G : networkx.DiGraph
        Nodes carry ``"action_counts"`` ``{a: N(s, a)}``, edges ``"action_counts"``
        ``{a: N(s, a, s')}``, ``G.graph["actions"]`` is a set. States only ever observed as
        successors are nodes with empty action counts.

    Notes
    -----
    A graph built from an integer array (and one read by :func:`ogahc_nx.read_transitions`)
    also keeps its counts as sorted arrays, in NetworkX's per-graph cache
    (``G.__networkx_cache__``), so that clustering it reads none of its dicts. Every
    NetworkX mutator (``add_edge``, ``remove_node``, ...) and :func:`add_transitions` drop
    them. Code that writes counts into the attribute dicts directly
    (``G.edges[u, v]["action_counts"][a] = n``) must call
    :func:`ogahc_nx.sample_graph.clear_cache` afterwards, as for NetworkX's own cache.

    Raises
    ------
    ValueError
        If there are no transitions, a transition has the wrong length, or a state or
        action is NaN or a tuple holding NaN (the message names the transition).
    TypeError
        If a state or action is not hashable.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> G = ox.transition_graph([(0, "r", 1), (1, "r", 2), (1, "l", 0), (1, "r", 2)])
    >>> G.nodes[1]["action_counts"]
    {'r': 2, 'l': 1}
    >>> G.edges[1, 2]["action_counts"]
    {'r': 2}
    >>> sorted(G.graph["actions"])
    ['l', 'r']
    >>> G.nodes[2]["action_counts"]  # only ever a successor
    {}
    """
    G = nx.DiGraph()
    G.graph["actions"] = set()
    if actions is not None:
        G.graph["actions"].update(_check_actions(actions))
    n = add_transitions(G, transitions)
    if n == 0:
        raise ValueError("transitions is empty: a transition graph needs at least one (s, a, s_next)")
    return G


def add_transitions(G, transitions):
    r"""Add observed transitions to a sample transition graph in place.

    This is the UPDATE step of Algorithm 2: counts are added to ``G``'s attributes.

    Parameters
    ----------
    G : networkx.DiGraph
        A sample transition graph (e.g. from :func:`transition_graph`, or empty).
    transitions : iterable of tuples or numpy array
        As for :func:`transition_graph`. An integer numpy array of shape ``(n, 3)``
        (columns ``s, a, s_next``) or ``(n, 4)`` (``s, a, r, s_next``) is counted in a
        vectorised pass (``np.bincount``, or a sort of one int64 key per row) and, into
        an empty graph, its dicts are built from the counted arrays, so that 10**7 rows
        ingest in about a second; its states and actions become Python ints.

    Returns
    -------
    n : int
        The number of transitions added.

    Examples
    --------
    >>> import numpy as np
    >>> import ogahc_nx as ox
    >>> G = ox.transition_graph([(0, 1, 1)])
    >>> ox.add_transitions(G, np.array([[0, 1, 1], [1, 0, 0], [0, 1, 1]]))
    3
    >>> G.nodes[0]["action_counts"], G.edges[0, 1]["action_counts"]
    ({1: 3}, {1: 3})
    """
    if not isinstance(G, nx.DiGraph):
        raise TypeError(f"G must be a networkx.DiGraph, got {type(G).__name__}")
    G.graph.setdefault("actions", set())
    with gc_paused():
        if isinstance(transitions, np.ndarray) and not G._node:
            counted = count_triples(transitions)
            if counted is not None:  # an empty graph: its dicts straight from arrays
                return fill_from_triples(G, *counted)
            return _fill_empty(G, _count_iterable(transitions.tolist()))
        return add_counts(G, count_transitions(transitions))


def count_transitions(transitions):
    """The ``{(s, a, s_next): n}`` counts of transitions, checked, without touching a graph.

    Raises the errors of :func:`add_transitions` (wrong length, unhashable state, bad
    array), so a caller can validate a batch before changing anything.

    Examples
    --------
    >>> from ogahc_nx.sample_graph import count_transitions
    >>> dict(count_transitions([(0, "r", 1), (0, "r", 0.5, 1)]))  # (s, a, reward, s_next) too
    {(0, 'r', 1): 2}
    """
    if isinstance(transitions, np.ndarray):
        return _count_array(transitions)
    return _count_iterable(transitions)


def _check_actions(actions):
    actions = list(actions)
    for a in actions:
        if not isinstance(a, Hashable):
            raise TypeError(f"actions must be hashable, got {a!r}")
    return actions


def _count_iterable(transitions):
    """Count ``(s, a, s')`` triples of an iterable of 3- or 4-tuples."""
    try:
        iterator = iter(transitions)
    except TypeError:
        raise TypeError(
            f"transitions must be an iterable of (s, a, s_next) tuples, got {type(transitions).__name__}"
        ) from None
    counts = Counter()
    get = counts.get  # dict.get: a Counter's += on a new key calls __missing__ in Python
    clean = set()  # the states and actions checked for NaN
    for i, t in enumerate(iterator):
        try:
            length = len(t)
        except TypeError:
            raise TypeError(f"transition {i} is {t!r}, not a (s, a, s_next) tuple") from None
        if length == 3:
            key = (t[0], t[1], t[2])
        elif length == 4:
            key = (t[0], t[1], t[3])
        else:
            raise ValueError(
                f"transition {i} has length {length}; expected (s, a, s_next) or (s, a, r, s_next)"
            )
        try:
            n = get(key)
        except TypeError:
            bad = next(x for x in key if not isinstance(x, Hashable))
            raise TypeError(f"transition {i}: states and actions must be hashable, got {bad!r}") from None
        if n is None:  # a new triple: check its states and action for NaN, once each
            s, a, t = key
            if s not in clean or t not in clean or a not in clean:
                for what, x in (("s", s), ("a", a), ("s_next", t)):
                    if _holds_nan(x):
                        _raise_nan(i, what, x)
                    clean.add(x)
            counts[key] = 1
        else:
            counts[key] = n + 1
    return counts


def _holds_nan(x):
    """Whether ``x`` is NaN or a tuple (or frozenset) holding NaN, at any depth.

    NaN is unequal to itself, so every NaN would become a state of its own (and a
    frozenset of a partition would hold several): no entry point accepts it.

    Examples
    --------
    >>> from ogahc_nx.sample_graph import _holds_nan
    >>> _holds_nan((1, (2.0, float("nan")))), _holds_nan((1, "nan", 2.5))
    (True, False)
    """
    t = type(x)
    if t is int or t is str:
        return False
    if t is float:
        return x != x
    if t is tuple or t is frozenset:
        for v in x:
            if _holds_nan(v):
                return True
        return False
    if isinstance(x, (tuple, frozenset)):
        return any(_holds_nan(v) for v in x)
    if isinstance(x, Number):  # numpy scalars, Decimal, complex
        try:
            return bool(x != x)
        except ArithmeticError:  # a signalling Decimal NaN
            return True
    return False


def refuse_nan(s, a, s_next, *, index):
    """Raise ``ValueError`` naming transition ``index`` if a state or the action holds NaN.

    Examples
    --------
    >>> from ogahc_nx.sample_graph import refuse_nan
    >>> refuse_nan((0, float("nan")), 1, (0, 1), index=7)
    Traceback (most recent call last):
    ...
    ValueError: transition 7: s (0, nan) holds NaN; NaN is not a state or action (NaN != NaN, so every NaN would count as a new one): drop or replace such transitions
    """
    for what, x in (("s", s), ("a", a), ("s_next", s_next)):
        if _holds_nan(x):
            _raise_nan(index, what, x)


def _raise_nan(i, what, value):
    kind = "holds NaN" if isinstance(value, (tuple, frozenset)) else "is NaN"
    raise ValueError(
        f"transition {i}: {what} {value!r} {kind}; NaN is not a state or action (NaN != NaN, "
        "so every NaN would count as a new one): drop or replace such transitions"
    )


def _count_array(arr):
    """Vectorised counting of an integer ``(n, 3)`` or ``(n, 4)`` array."""
    counted = count_triples(arr)
    if counted is None:  # objects, or unsigned values beyond int64: exact Python values
        return _count_iterable(arr.tolist())
    triples, cnt = counted
    return dict(zip(map(tuple, triples.tolist()), cnt.tolist()))


def add_counts(G, counts):
    """Add a ``{(s, a, s'): n}`` mapping to the graph's attributes; return the total.

    The counts must be checked (:func:`count_transitions`). NetworkX's per-graph cache
    is cleared: the counts change in place, so a count model kept with ``G`` is stale.
    """
    actions = G.graph["actions"]
    # The storage behind G.nodes / G.succ: the public views cost a wrapper per lookup,
    # which dominates ingestion of millions of transitions.
    node, succ = G._node, G._succ
    if not node:
        return _fill_empty(G, counts)
    total = 0
    for (s, a, t), n in counts.items():
        if t not in node:
            G.add_node(t, action_counts={})
        if s not in node:
            G.add_node(s, action_counts={})
        node_counts = node[s].get("action_counts")
        if node_counts is None:
            node_counts = node[s]["action_counts"] = {}
        node_counts[a] = node_counts.get(a, 0) + n
        edge = succ[s].get(t)
        if edge is None:
            G.add_edge(s, t, action_counts={a: n})
        else:
            edge_counts = edge.get("action_counts")
            if edge_counts is None:
                edge_counts = edge["action_counts"] = {}
            edge_counts[a] = edge_counts.get(a, 0) + n
        actions.add(a)
        total += n
    clear_cache(G)
    return total


def _fill_empty(G, counts):
    """add_counts for an empty graph: build its storage dicts in one pass."""
    actions = G.graph["actions"]
    node, succ, pred = {}, {}, {}
    total = 0
    for (s, a, t), n in counts.items():
        attrs = node.get(s)
        if attrs is None:
            attrs = node[s] = {"action_counts": {}}
            succ[s], pred[s] = {}, {}
        if t not in node:
            node[t] = {"action_counts": {}}
            succ[t], pred[t] = {}, {}
        nc = attrs["action_counts"]
        nc[a] = nc.get(a, 0) + n
        edge = succ[s].get(t)
        if edge is None:
            succ[s][t] = pred[t][s] = {"action_counts": {a: n}}
        else:
            ec = edge["action_counts"]
            ec[a] = ec.get(a, 0) + n
        actions.add(a)
        total += n
    G._node.update(node)
    G._succ.update(succ)
    G._pred.update(pred)
    clear_cache(G)
    return total


def clear_cache(G):
    """Invalidate NetworkX's per-graph cache after writing into ``G``'s storage dicts.

    NetworkX's own mutators (``add_edge``, ...) call ``nx._clear_cache``; code that fills
    ``G._node`` / ``G._succ`` / ``G._pred`` directly for speed must do the same, or a
    cached conversion (``G.__networkx_cache__``, used by backends) goes stale.

    Examples
    --------
    >>> import networkx as nx
    >>> from ogahc_nx.sample_graph import clear_cache
    >>> G = nx.DiGraph()
    >>> G.__networkx_cache__["stale"] = 1
    >>> clear_cache(G)
    >>> G.__networkx_cache__
    {}
    """
    clear = getattr(nx, "_clear_cache", None)
    if clear is not None:
        clear(G)
    else:  # older NetworkX: the attribute may exist without the helper
        getattr(G, "__networkx_cache__", {}).clear()


def undirected_bfs_layers(G, sources, *, cutoff=None):
    """Breadth-first layers of ``G`` read as undirected: nodes at hop distance 0, 1, 2, ...

    The one BFS over predecessors and successors behind SMOOTH's ``"hops"`` neighbours
    and the betweenness baseline's neighbourhoods and distances. ``networkx.bfs_layers``
    on ``G.to_undirected(as_view=True)`` gives the same layers, several times slower
    (a view object per neighbour lookup).

    Parameters
    ----------
    G : networkx.DiGraph
    sources : iterable of nodes
        Layer 0 (sources not in ``G`` are skipped, duplicates count once).
    cutoff : int, optional
        Stop after the layer at this distance.

    Yields
    ------
    list
        The nodes of one layer, in order of discovery (predecessors before successors).
        Lazily: a caller that stops early pays only for the layers it read.

    Examples
    --------
    >>> import networkx as nx
    >>> from ogahc_nx.sample_graph import undirected_bfs_layers
    >>> G = nx.DiGraph([(0, 1), (2, 1), (2, 3)])
    >>> list(undirected_bfs_layers(G, [0]))
    [[0], [1], [2], [3]]
    >>> list(undirected_bfs_layers(G, [1], cutoff=1))
    [[1], [0, 2]]
    """
    succ, pred = G._succ, G._pred
    seen = set()
    layer = []
    for s in sources:
        if s in succ and s not in seen:
            seen.add(s)
            layer.append(s)
    depth = 0
    while layer:
        yield layer
        if cutoff is not None and depth >= cutoff:
            return
        nxt = []
        for u in layer:
            for nbrs in (pred[u], succ[u]):
                for v in nbrs:
                    if v not in seen:
                        seen.add(v)
                        nxt.append(v)
        layer = nxt
        depth += 1


def is_count(x):
    """True for a finite, non-negative real number (int or float, not bool)."""
    t = type(x)
    if t is int:
        return x >= 0
    if t is float:
        return 0 <= x < math.inf
    if t is bool:
        return False
    if isinstance(x, Integral):
        return x >= 0
    try:
        return bool(np.isfinite(x)) and x >= 0
    except TypeError:
        return False
