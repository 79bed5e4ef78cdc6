r"""Connectivity mass and the linkage criteria of Section 3.2, evaluated directly.

These functions evaluate the formulas on explicit node sets. They are the reference for
teaching and tests; :mod:`ogahc_nx.agglomerative` evaluates the same formulas on
aggregated cluster-graph quantities (:func:`m_linkage_value`, :func:`ncut_linkage_value`).
"""
import math

from .weights import edge_weights, resolve_weights

__all__ = ["connectivity_mass", "linkage", "CRITERIA", "m_linkage_value", "ncut_linkage_value"]

CRITERIA = ("ncut", "m")

#: Smallest value each linkage can take; the dendrogram height is ``linkage - LOWER_BOUND``.
LOWER_BOUND = {"ncut": -2.0, "m": 0.0}


def connectivity_mass(G, A, B, *, weights="off_policy"):
    r"""Directed connectivity mass :math:`c(A, B) = \sum_{e \in E \cap (A \times B)} w(e)`.

    Parameters
    ----------
    G : networkx.DiGraph
        A sample transition graph.
    A, B : iterable of nodes
        Node sets (need not be disjoint; ``B = G`` gives :math:`c(A, V)`).
    weights : {"uniform", "on_policy", "off_policy"} or mapping, default "off_policy"
        Edge weights (see :func:`ogahc_nx.edge_weights`).

    Returns
    -------
    float

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> G = ox.transition_graph([(0, "a", 1), (1, "a", 2), (2, "a", 2), (1, "b", 0)])
    >>> ox.connectivity_mass(G, {0, 1}, {2}, weights="uniform")
    1
    >>> ox.connectivity_mass(G, {2}, G, weights="off_policy")  # the self-loop
    1.0
    """
    A, B = _node_set(G, A, "A"), _node_set(G, B, "B")
    w = weights if isinstance(weights, dict) else edge_weights(G, weights)
    return _mass(G, w, A, B)


def linkage(G, A, B, *, criterion="ncut", weights=None):
    r"""Linkage :math:`l(A, B)` of two disjoint node sets; large values mean "bottleneck".

    Parameters
    ----------
    G : networkx.DiGraph
        A sample transition graph.
    A, B : iterable of nodes
        Disjoint, non-empty node sets.
    criterion : {"ncut", "m"}, default "ncut"
        ``"ncut"`` returns :math:`-\hat N_{cut}(A, B)` with

        .. math:: \hat N_{cut}(A,B) = \frac{c(A,B)+c(B,A)}{c(A,V)+c(B,A)}
                  + \frac{c(B,A)+c(A,B)}{c(B,V)+c(A,B)},

        ``"m"`` returns Mannor's

        .. math:: M(A,B) = \frac{\min(|A|,|B|)\,\log\max(|A|,|B|)}{c(A,B)+c(B,A)}.
    weights : scheme name, mapping or None
        ``None`` is the paper's pairing: uniform weights for M, off-policy for N̂cut.

    Returns
    -------
    float

    Notes
    -----
    Conventions (the paper is silent): :math:`\log` is natural, so :math:`M = 0` whenever
    the larger set is a singleton (:math:`\log 1 = 0`). For M, zero connectivity
    (:math:`c(A,B)+c(B,A) = 0`) gives :math:`+\infty` (unless the numerator is 0 too, which
    gives 0). For N̂cut a fraction with zero numerator is 0; for a pair joined by an edge
    of positive weight no denominator can be zero, because :math:`c(A,V) \ge c(A,B)`.
    :math:`-\hat N_{cut} \in [-2, 0]`.

    Examples
    --------
    Two states that always move to each other:

    >>> import ogahc_nx as ox
    >>> G = ox.transition_graph([(0, "a", 1), (1, "a", 0)])
    >>> ox.linkage(G, {0}, {1})  # -((1+1)/(1+1) + (1+1)/(1+1)): no bottleneck at all
    -2.0
    >>> ox.linkage(G, {0}, {1}, criterion="m")  # 1 * log(1) / 2
    0.0
    """
    check_criterion(criterion)
    A, B = _node_set(G, A, "A"), _node_set(G, B, "B")
    if not A or not B:
        raise ValueError("linkage needs two non-empty node sets A and B")
    if A & B:
        raise ValueError(f"A and B must be disjoint; they share {sorted(map(repr, A & B))[:5]}")
    scheme = resolve_weights(criterion, weights)
    w = edge_weights(G, scheme)
    c_ab, c_ba = _mass(G, w, A, B), _mass(G, w, B, A)
    if criterion == "m":
        return m_linkage_value(len(A), len(B), c_ab, c_ba)
    all_nodes = set(G)
    return ncut_linkage_value(c_ab, c_ba, _mass(G, w, A, all_nodes), _mass(G, w, B, all_nodes))


def m_linkage_value(size_a, size_b, c_ab, c_ba):
    """Mannor's M(A, B) from sizes and connectivity masses (conventions: see :func:`linkage`)."""
    numerator = min(size_a, size_b) * math.log(max(size_a, size_b))
    denominator = c_ab + c_ba
    if denominator <= 0:
        return 0.0 if numerator == 0 else math.inf
    return numerator / denominator


def ncut_linkage_value(c_ab, c_ba, c_av, c_bv):
    """:math:`-\\hat N_{cut}(A, B)` from connectivity masses (conventions: see :func:`linkage`)."""
    cut = c_ab + c_ba
    if cut <= 0:
        return 0.0
    # c(A,V) >= c(A,B), so both denominators are >= cut > 0.
    return -(cut / (c_av + c_ba) + cut / (c_bv + c_ab))


def check_criterion(criterion):
    if criterion not in CRITERIA:
        raise ValueError(f"unknown criterion {criterion!r}; expected one of {CRITERIA}")


def _node_set(G, nodes, name):
    try:
        nodes = set(nodes)
    except TypeError:
        raise TypeError(f"{name} must be an iterable of nodes, got {type(nodes).__name__}") from None
    missing = [v for v in nodes if v not in G]
    if missing:
        raise ValueError(f"{name} contains nodes not in G: {missing[:5]!r}")
    return nodes


def _mass(G, w, A, B):
    total = 0
    succ = G.succ
    for u in A:
        for v in succ[u]:
            if v in B:
                total += w[u, v]
    return total
