r"""Edge weights of the sample transition graph (Section 3.1).

Three schemes are defined by the paper:

* ``"uniform"`` (Mannor et al. 2004): :math:`w_{uni}(s, s') = 1`;
* ``"on_policy"`` (Şimşek et al. 2005): :math:`w_{on}(s, s') = \sum_a N(s, a, s')`, how often
  the transition was observed under the sampling policy;
* ``"off_policy"`` (Metzen 2012): :math:`w_{off}(s, s') = \sum_a N(s, a, s') / N(s, a)`, the
  sum over actions of the maximum-likelihood estimates :math:`\hat P^a_{ss'}`, independent of
  the sampling policy.
"""
import math
from collections.abc import Mapping

import networkx as nx

from .sample_graph import is_count

__all__ = ["edge_weights", "weighted_edges", "WEIGHT_SCHEMES"]

WEIGHT_SCHEMES = ("uniform", "on_policy", "off_policy")


def edge_weights(G, scheme="off_policy"):
    r"""Edge weights ``{(s, s'): w}`` of a sample transition graph.

    Parameters
    ----------
    G : networkx.DiGraph
        A sample transition graph (see :func:`ogahc_nx.transition_graph`).
    scheme : {"uniform", "on_policy", "off_policy"} or mapping
        The weighting of Section 3.1. A mapping ``{(s, s'): w}`` is validated and returned
        as a dict (weights chosen by the caller).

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
    if isinstance(scheme, Mapping):
        return _check_weight_mapping(G, scheme)
    return {(u, v): w for u, v, w in weighted_edges(G, scheme)}


def weighted_edges(G, scheme="off_policy"):
    """Iterate ``(s, s', w)`` over the edges of ``G``, validating the counts on the way.

    The single pass behind :func:`edge_weights` (and the clustering, which needs no
    intermediate dict). ``scheme`` as for :func:`edge_weights`.
    """
    if isinstance(scheme, Mapping):
        yield from ((u, v, w) for (u, v), w in _check_weight_mapping(G, scheme).items())
        return
    if scheme not in WEIGHT_SCHEMES:
        raise ValueError(f"unknown weight scheme {scheme!r}; expected one of {WEIGHT_SCHEMES}")
    node_counts = _check_node_counts(G)
    uniform, off_policy = scheme == "uniform", scheme == "off_policy"
    for u, nbrs in G.adjacency():
        n_u = node_counts[u]
        for v, d in nbrs.items():
            counts = d.get("action_counts", {})
            if type(counts) is not dict and not isinstance(counts, Mapping):
                raise ValueError(f"edge {(u, v)!r}: 'action_counts' must be a mapping, got {counts!r}")
            w = 0.0 if off_policy else 0
            for a, n in counts.items():
                t = type(n)
                if not ((t is int or t is float) and 0 <= n < math.inf) and not is_count(n):
                    raise ValueError(
                        f"edge {(u, v)!r}: N(s, a={a!r}, s') = {n!r} is not a finite non-negative count"
                    )
                if n:
                    n_ua = n_u.get(a)
                    if not n_ua:
                        raise ValueError(
                            f"edge {(u, v)!r}: N(s, a={a!r}, s') = {n!r} but node {u!r} has "
                            f"N(s, a) = {n_ua or 0!r}; node counts must cover edge counts"
                        )
                    w += n / n_ua if off_policy else n
            if off_policy and len(counts) > 2:  # exact rounding: independent of action order
                w = math.fsum(n / n_u[a] for a, n in counts.items() if n)
            yield u, v, (1 if uniform else w)


def check_counts(G):
    """Validate the counts of ``G``; return ``{s: {a: N(s, a)}}``.

    Raises a ``ValueError`` naming the node or edge with a bad count.
    """
    node_counts = _check_node_counts(G)
    for _ in weighted_edges(G, "on_policy"):
        pass
    return node_counts


def _check_node_counts(G):
    if not isinstance(G, nx.DiGraph):
        raise TypeError(f"G must be a networkx.DiGraph sample transition graph, got {type(G).__name__}")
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
    """The paper's pairing: M with uniform weights, N̂cut with off-policy weights."""
    if weights is None:
        return "uniform" if criterion == "m" else "off_policy"
    return weights

