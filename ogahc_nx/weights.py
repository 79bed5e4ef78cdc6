r"""Edge weights of the sample transition graph (Section 3.1).

Three schemes are defined by the paper:

* ``"uniform"`` (Mannor et al. 2004): :math:`w_{uni}(s, s') = 1`;
* ``"on_policy"`` (Şimşek et al. 2005): :math:`w_{on}(s, s') = \sum_a N(s, a, s')`, how often
  the transition was observed under the sampling policy;
* ``"off_policy"`` (Metzen 2012): :math:`w_{off}(s, s') = \sum_a N(s, a, s') / N(s, a)`, the
  sum over actions of the maximum-likelihood estimates :math:`\hat P^a_{ss'}`, independent of
  the sampling policy.

Each scheme has one definition, a function of one edge's counts :math:`N(s, a, s')` and
its tail's counts :math:`N(s, a)` (:func:`uniform_weight`, :func:`on_policy_weight`,
:func:`off_policy_weight`, looked up by name in :data:`SCHEME_WEIGHTS`). Both the graph
path (:func:`weighted_edges`) and OGAHC's fused SMOOTH path
(:func:`ogahc_nx.smoothing.smoothed_weighted_edges`) call them. The clustering's bulk
read-out (:func:`edge_weight_arrays`) computes off-policy weights in NumPy by the same
floating-point operations, tested bit for bit against :func:`off_policy_weight`.

References
----------
.. [1] J. H. Metzen, "Online Skill Discovery using Graph-based Clustering", EWRL 2012,
   Section 3.1.
"""
import math
import operator
import warnings
from collections.abc import Mapping
from itertools import chain, repeat
from numbers import Integral
from operator import itemgetter, methodcaller

import numpy as np
from networkx.utils import not_implemented_for

from ._counts import off_policy_arrays
from .sample_graph import is_count
from .validation import WEIGHT_SCHEMES, caller_stacklevel, check_scheme, check_transition_graph

__all__ = ["edge_weights", "weighted_edges", "WEIGHT_SCHEMES", "SCHEME_WEIGHTS",
           "uniform_weight", "on_policy_weight", "off_policy_weight"]


def uniform_weight(edge_counts, node_counts):
    r""":math:`w_{uni}(s, s') = 1` (Mannor et al. 2004), whatever the counts.

    Examples
    --------
    >>> from ogahc_nx.weights import uniform_weight
    >>> uniform_weight({"a": 3}, {"a": 4})
    1
    """
    return 1


def on_policy_weight(edge_counts, node_counts):
    r""":math:`w_{on}(s, s') = \sum_a N(s, a, s')` (Şimşek et al. 2005).

    ``edge_counts`` is ``{a: N(s, a, s')}``; ``node_counts`` (``{a: N(s, a)}``) is not used.
    Zero counts are skipped, so an int total stays an int. Fractional counts (the pseudo
    counts of :func:`ogahc_nx.smooth`) of more than two actions are summed exactly rounded
    (:func:`math.fsum`), as in :func:`off_policy_weight`: the weight does not depend on
    the order in which the actions were first seen.

    Examples
    --------
    >>> from ogahc_nx.weights import on_policy_weight
    >>> on_policy_weight({"a": 3, "b": 1}, {"a": 4, "b": 1})
    4
    >>> on_policy_weight({"a": 0.1, "b": 0.2, "c": 0.3}, {})  # not 0.6000000000000001
    0.6
    """
    w = 0
    for n in edge_counts.values():
        if n:
            w += n
    if len(edge_counts) > 2 and not isinstance(w, Integral):
        return math.fsum(n for n in edge_counts.values() if n)
    return w


def off_policy_weight(edge_counts, node_counts):
    r""":math:`w_{off}(s, s') = \sum_a N(s, a, s') / N(s, a)` (Metzen 2012).

    ``edge_counts`` is ``{a: N(s, a, s')}``, ``node_counts`` is ``{a: N(s, a)}`` (positive
    wherever the edge count is). With more than two actions the sum is exactly rounded
    (:func:`math.fsum`), so it does not depend on the order of the actions.

    Examples
    --------
    >>> from ogahc_nx.weights import off_policy_weight
    >>> off_policy_weight({"a": 3, "b": 1}, {"a": 4, "b": 1})  # 3/4 + 1/1
    1.75
    """
    if len(edge_counts) > 2:
        return math.fsum(n / node_counts[a] for a, n in edge_counts.items() if n)
    w = 0.0
    for a, n in edge_counts.items():
        if n:
            w += n / node_counts[a]
    return w


#: Scheme name -> its weight function ``f(edge_counts, node_counts)``.
_UNSET = object()  # edge_weights' deprecated scheme= not given

SCHEME_WEIGHTS = {"uniform": uniform_weight, "on_policy": on_policy_weight,
                  "off_policy": off_policy_weight}


@not_implemented_for("undirected")
@not_implemented_for("multigraph")
def edge_weights(G, weights="off_policy", *, scheme=_UNSET):
    r"""Edge weights ``{(s, s'): w}`` of a sample transition graph.

    Parameters
    ----------
    G : networkx.DiGraph
        A sample transition graph (see :func:`ogahc_nx.transition_graph`).
    weights : {"uniform", "on_policy", "off_policy"} or mapping, default "off_policy"
        The weighting of Section 3.1 (named ``weights=`` as everywhere in the package).
        A mapping ``{(s, s'): w}`` is validated and returned as a dict (weights chosen by
        the caller).
    scheme :
        Deprecated alias of ``weights`` (removed in 0.3).

    Returns
    -------
    dict
        One weight per edge of ``G``, self-loops included (they count towards
        :math:`c(A, V)`).

    Raises
    ------
    ValueError
        For an unknown scheme, negative/NaN/non-numeric counts, or an edge count
        :math:`N(s, a, s') > 0` whose node count :math:`N(s, a)` is zero or missing
        (off-policy weights would divide by zero).

    Notes
    -----
    A node without an ``"action_counts"`` attribute takes :math:`N(s, a) = \sum_{s'}
    N(s, a, s')`; an edge without one counts as never observed (weight 0, except
    uniform). Counts may be fractional (pseudo counts of :func:`ogahc_nx.smooth`).

    Examples
    --------
    A biased sampling policy tries action ``"a"`` nine times and ``"b"`` once in state 0;
    both actions are deterministic. On-policy weights reflect the bias, off-policy
    weights do not:

    >>> import ogahc_nx as ox
    >>> G = ox.transition_graph([(0, "a", 1)] * 9 + [(0, "b", 2)])
    >>> ox.edge_weights(G, "on_policy")
    {(0, 1): 9, (0, 2): 1}
    >>> ox.edge_weights(G, "off_policy")
    {(0, 1): 1.0, (0, 2): 1.0}
    >>> ox.edge_weights(G, "uniform")
    {(0, 1): 1, (0, 2): 1}
    """
    weights = _scheme_alias("edge_weights", weights, scheme)
    if isinstance(weights, Mapping):
        return _check_weight_mapping(G, weights)
    return {(u, v): w for u, v, w in weighted_edges(G, weights)}


def weighted_edges(G, weights="off_policy", *, scheme=_UNSET):
    """Iterate ``(s, s', w)`` over the edges of ``G``, validating the counts on the way.

    Behind :func:`edge_weights` (the clustering reads the same weights as arrays,
    :func:`edge_weight_arrays`). ``weights`` as for :func:`edge_weights` (``scheme=`` is
    its deprecated old name, removed in 0.3); the weight of each edge is the scheme's
    function of :data:`SCHEME_WEIGHTS`. The counts are checked in bulk first; only if a
    check fails are the edges checked one by one, so that the error names the first bad
    node or edge (edges before it are yielded).

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> from ogahc_nx.weights import weighted_edges
    >>> G = ox.transition_graph([(0, "a", 1), (0, "a", 0)])
    >>> list(weighted_edges(G, "off_policy"))
    [(0, 1, 0.5), (0, 0, 0.5)]
    """
    return _weighted_edges(G, _scheme_alias("weighted_edges", weights, scheme))


def _scheme_alias(function, weights, scheme):
    """``weights``, or the deprecated ``scheme=`` given instead of it (with a warning
    that points at the first caller outside this package and networkx's decorators)."""
    if scheme is _UNSET:
        return weights
    if weights != "off_policy":
        raise TypeError(f"{function}() takes weights= or its deprecated alias scheme=, not both")
    warnings.warn(f"{function}(G, scheme=...) is deprecated and will be removed in 0.3; "
                  "use weights=...", DeprecationWarning, stacklevel=caller_stacklevel())
    return scheme


def _weighted_edges(G, weights):
    if isinstance(weights, Mapping):
        yield from ((u, v, w) for (u, v), w in _check_weight_mapping(G, weights).items())
        return
    weight = SCHEME_WEIGHTS[check_scheme(weights, allow_none=False)]
    node_counts = _check_node_counts(G)
    lists = _edge_lists(G, node_counts)
    if lists is None or _count_values(lists[2]) is None or not _covered(*lists[2:]):
        # a count needs the detailed check (and its error message)
        yield from _checked_weighted_edges(G, weight, node_counts)
        return
    tails, heads, edge_counts, tail_counts = lists
    yield from zip(tails, heads, map(weight, edge_counts, tail_counts))


def edge_weight_arrays(G, scheme, index):
    """``(I, J, W)``: the edges of :func:`weighted_edges` as arrays of node indices and weights.

    What the clustering reads out of a sample transition graph, without a tuple per
    edge. ``scheme`` is a scheme name; ``index`` maps every node to its index. Edges
    come in ``G``'s order. Off-policy weights are computed in NumPy by the same
    floating-point operations as :func:`off_policy_weight` (at most two actions: the
    quotients added in order; more: :func:`math.fsum`), so they are bit for bit that
    function's (``tests/test_weights.py`` checks it); other schemes call their function
    per edge.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> from ogahc_nx.weights import edge_weight_arrays
    >>> G = ox.transition_graph([(0, "a", 1), (0, "a", 0)])
    >>> edge_weight_arrays(G, "off_policy", {0: 0, 1: 1})
    (array([0, 0]), array([1, 0]), array([0.5, 0.5]))
    """
    weight = SCHEME_WEIGHTS[check_scheme(scheme, allow_none=False)]
    node_counts, node_values = _node_counts_and_values(G)
    rank = index.__getitem__
    adj = _adjacency(G)
    n = None if adj is None else _count_values(adj[2])
    if n is not None:
        succ, nbrs, edge_counts, sizes = adj
        I = np.repeat(_ranks(succ, rank, len(succ)), sizes)
        J = _ranks(chain.from_iterable(nbrs), rank, len(I))
        if weight is off_policy_weight:
            W = _off_policy_array(edge_counts, n, I, node_counts, node_values, rank)
            if W is not None:
                return I, J, W
        else:
            tail_counts = _tail_counts(succ, node_counts, sizes)
            if _covered(edge_counts, tail_counts):
                return I, J, np.array(list(map(weight, edge_counts, tail_counts)), dtype=np.float64)
    edges = list(_checked_weighted_edges(G, weight, node_counts))
    tails, heads, masses = map(list, zip(*edges)) if edges else ([], [], [])
    return _ranks(tails, rank, len(tails)), _ranks(heads, rank, len(heads)), np.array(masses, dtype=np.float64)


def _ranks(nodes, rank, count):
    return np.fromiter(map(rank, nodes), dtype=np.int64, count=count)


def _edge_lists(G, node_counts):
    """``(tails, heads, edge counts, tail counts)``, one item per edge, in ``G``'s order,
    or ``None`` as :func:`_adjacency`."""
    adj = _adjacency(G)
    if adj is None:
        return None
    succ, nbrs, edge_counts, sizes = adj
    tails = list(chain.from_iterable(map(repeat, succ, sizes)))
    heads = list(chain.from_iterable(nbrs))
    return tails, heads, edge_counts, _tail_counts(succ, node_counts, sizes)


def _adjacency(G):
    """``(succ, [succ[u] for u], edge counts, out-degrees)`` by C-level passes over the
    adjacency dicts; ``None`` for an edge without an ``"action_counts"`` dict
    (:func:`_checked_weighted_edges` handles it)."""
    succ = G._succ
    nbrs = list(succ.values())
    if set(map(type, nbrs)) - {dict}:
        return None
    try:
        edge_counts = list(map(itemgetter("action_counts"), chain.from_iterable(map(dict.values, nbrs))))
    except (KeyError, TypeError):
        return None
    if set(map(type, edge_counts)) - {dict}:
        return None
    return succ, nbrs, edge_counts, np.array(list(map(len, nbrs)), dtype=np.int64)


def _tail_counts(succ, node_counts, sizes):
    """The tail's ``{a: N(s, a)}`` of every edge."""
    return list(chain.from_iterable(map(repeat, map(node_counts.__getitem__, succ), sizes.tolist())))


def _count_values(counts):
    """The values of a list of count dicts as one float64 array, or ``None`` unless every
    one is a plain finite non-negative int or float (anything else: the detailed check)."""
    return _plain_array(list(chain.from_iterable(map(dict.values, counts))))


def _plain_array(values):
    """``values`` (a list) as float64 if all are finite non-negative ints or floats, else None."""
    if set(map(type, values)) - {int, float}:
        return None
    try:
        arr = np.array(values, dtype=np.float64)
    except OverflowError:  # an int beyond float range
        return None
    if not (arr >= 0).all() or not np.isfinite(arr).all():
        return None
    return arr


def _covered(edge_counts, tail_counts):
    """Node counts cover edge counts: every edge's actions have a positive tail count
    (stricter than needed -- a zero edge count needs none -- so ``False`` means: check
    each edge)."""
    if not all(map(operator.le, map(dict.keys, edge_counts), map(dict.keys, tail_counts))):
        return False
    values = list(chain.from_iterable(map(dict.values, tail_counts)))
    return not values or bool((np.array(values, dtype=np.float64) > 0).all())


def _action_ids(actions, count):
    """``(ids, mapping)``: an int64 id per action of the iterable ``actions`` (``count`` of them).

    Actions that are small non-negative ints are their own ids (``mapping`` None, no
    lookups); otherwise ids follow first appearance and ``mapping`` is ``{action: id}``.
    """
    actions = list(actions)
    distinct = dict.fromkeys(actions)
    if not set(map(type, distinct)) - {int} and (not distinct or (
            min(distinct) >= 0 and max(distinct) < 4 * len(distinct) + 64)):
        return np.array(actions, dtype=np.int64) if actions else np.zeros(0, dtype=np.int64), None
    aid = dict(zip(distinct, range(len(distinct))))
    return np.fromiter(map(aid.__getitem__, actions), dtype=np.int64, count=count), aid


def _off_policy_array(edge_counts, n, I, node_counts, node_values, rank):
    """:func:`off_policy_weight` of every edge as a float64 array; ``n`` the edge counts.

    The tail counts N(s, a) of all (edge, action) pairs are looked up at once, in an
    array of the node counts indexed by (node, action). ``None`` when an edge count has
    no positive tail count (an error, or a zero count the detailed check accepts), or
    when an integer is too large for an exact float64 (Python divides such integers
    exactly; NumPy would round them first). ``I`` holds the tails' indices (``rank``:
    node -> index), ``node_values`` the node counts' values in order (or None).
    """
    ncs = list(node_counts.values())
    nc_sizes = np.array(list(map(len, ncs)), dtype=np.int64)
    nc_aid, aid = _action_ids(chain.from_iterable(map(dict.keys, ncs)), int(nc_sizes.sum()))
    n_act = max(len(aid) if aid is not None else int(nc_aid.max(initial=0)) + 1, 1)
    nc_key = np.repeat(_ranks(node_counts, rank, len(ncs)), nc_sizes)
    nc_key *= n_act
    nc_key += nc_aid
    nc_val = _count_values(ncs) if node_values is None else node_values
    if nc_val is None:
        return None
    sizes = np.array(list(map(len, edge_counts)), dtype=np.int64)
    keys = list(chain.from_iterable(map(dict.keys, edge_counts)))
    if aid is None and not set(map(type, keys)) - {int}:
        term_key = np.array(keys, dtype=np.int64) if keys else np.zeros(0, dtype=np.int64)
        if len(term_key) and (term_key.min() < 0 or term_key.max() >= n_act):
            return None  # an action no node has a count of
    else:
        if aid is None:  # the node counts' actions are their own ids
            aid = {a: a for a in range(n_act)}
        try:
            term_key = np.fromiter(map(aid.__getitem__, keys), dtype=np.int64, count=len(keys))
        except KeyError:  # an action without a tail count
            return None
    term_key += np.repeat(I, sizes) * n_act
    if len(node_counts) * n_act <= max(1 << 22, 4 * len(nc_key)):
        table = np.zeros(len(node_counts) * n_act)
        table[nc_key] = nc_val
        N = table[term_key]
    else:
        order = np.argsort(nc_key)
        pos = np.searchsorted(nc_key[order], term_key)
        N = nc_val[order][np.minimum(pos, len(order) - 1)]
        N[nc_key[order][np.minimum(pos, len(order) - 1)] != term_key] = 0.0
    if (N[n > 0] <= 0).any() or (len(n) and max(n.max(), N.max()) >= 2**53):
        return None
    return off_policy_arrays(n, N, np.cumsum(sizes) - sizes)


def _checked_weighted_edges(G, weight, node_counts):
    """:func:`weighted_edges` edge by edge, raising at the first bad count."""
    for u, nbrs in G.adjacency():
        n_u = node_counts[u]
        for v, d in nbrs.items():
            counts = d.get("action_counts", {})
            if type(counts) is not dict and not isinstance(counts, Mapping):
                raise ValueError(f"edge {(u, v)!r}: 'action_counts' must be a mapping, got {counts!r}")
            for a, n in counts.items():
                t = type(n)
                if not ((t is int or t is float) and 0 <= n < math.inf) and not is_count(n):
                    raise ValueError(
                        f"edge {(u, v)!r}: N(s, a={a!r}, s') = {n!r} is not a finite non-negative count"
                    )
                if n and not n_u.get(a):
                    raise ValueError(
                        f"edge {(u, v)!r}: N(s, a={a!r}, s') = {n!r} but node {u!r} has "
                        f"N(s, a) = {n_u.get(a) or 0!r}; node counts must cover edge counts"
                    )
            yield u, v, weight(counts, n_u)


def check_counts(G):
    """Validate the counts of ``G``; return ``{s: {a: N(s, a)}}``.

    Raises a ``ValueError`` naming the node or edge with a bad count.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> from ogahc_nx.weights import check_counts
    >>> check_counts(ox.transition_graph([(0, "a", 1), (0, "b", 1)]))
    {0: {'a': 1, 'b': 1}, 1: {}}
    """
    node_counts = _check_node_counts(G)
    for _ in weighted_edges(G, "on_policy"):
        pass
    return node_counts


def _check_node_counts(G):
    return _node_counts_and_values(G)[0]


def _node_counts_and_values(G):
    """``({s: {a: N(s, a)}}, all the N(s, a) as a float64 array or None)``, validated."""
    check_transition_graph(G)
    attrs = list(G._node.values())
    if not set(map(type, attrs)) - {dict}:
        counts = list(map(methodcaller("get", "action_counts"), attrs))
        if not set(map(type, counts)) - {dict}:
            values = _count_values(counts)
            if values is not None:
                return dict(zip(G._node, counts)), values
    return _checked_node_counts(G), None


def _checked_node_counts(G):
    """:func:`_check_node_counts` node by node, raising at the first bad count."""
    node_counts = {}
    for s, d in G.nodes(data=True):
        counts = d.get("action_counts")
        if type(counts) is dict:
            pass
        elif counts is None:
            counts = {}
            for _, _, ed in G.out_edges(s, data=True):
                for a, n in ed.get("action_counts", {}).items():
                    if not is_count(n):
                        raise ValueError(
                            f"edge {(s, _)!r}: N(s, a={a!r}, s') = {n!r} is not a finite non-negative count"
                        )
                    counts[a] = counts.get(a, 0) + n
        elif not isinstance(counts, Mapping):
            raise ValueError(f"node {s!r}: 'action_counts' must be a mapping {{a: N(s,a)}}, got {counts!r}")
        for a, n in counts.items():
            t = type(n)
            if not ((t is int or t is float) and 0 <= n < math.inf) and not is_count(n):
                raise ValueError(f"node {s!r}: N(s, a={a!r}) = {n!r} is not a finite non-negative count")
        node_counts[s] = counts
    return node_counts


def _check_weight_mapping(G, weights):
    out = {}
    for e in G.edges():
        try:
            w = weights[e]
        except KeyError:
            raise ValueError(f"weights has no value for edge {e!r}") from None
        if not is_count(w):
            raise ValueError(f"weights[{e!r}] = {w!r} is not a finite non-negative number")
        out[e] = w
    return out


def resolve_weights(criterion, weights):
    """The paper's pairing: M with uniform weights, N̂cut with off-policy weights.

    Examples
    --------
    >>> from ogahc_nx.weights import resolve_weights
    >>> resolve_weights("m", None), resolve_weights("ncut", None), resolve_weights("m", "on_policy")
    ('uniform', 'off_policy', 'on_policy')
    """
    if weights is None:
        return "uniform" if criterion == "m" else "off_policy"
    return weights

