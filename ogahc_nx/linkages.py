r"""Connectivity mass and the linkage criteria of Section 3.2: their one definition.

:func:`m_linkage_value` (Mannor's M) and :func:`ncut_linkage_value` (:math:`-\hat N_{cut}`)
are the only scalar definitions of the two criteria; they take cluster sizes and
connectivity masses. :func:`linkage` evaluates them on explicit node sets of a graph (the
reference for teaching and tests), :class:`ogahc_nx.Agglomeration` on the aggregated
masses of its cluster graph after every merge. :func:`ncut_linkage_values` is the same
N̂cut formula on arrays, used where many pairs are evaluated at once (the initial heap of
the clustering, the prefix splits of :mod:`ogahc_nx.lgp`); it is tested bit for bit
against the scalar one.

References
----------
.. [1] J. H. Metzen, "Online Skill Discovery using Graph-based Clustering", EWRL 2012,
   Section 3.2.
"""
import math

import numpy as np
from networkx.utils import not_implemented_for

from .validation import CRITERIA, PAPER_PSI, check_criterion
from .weights import edge_weights, resolve_weights

__all__ = ["connectivity_mass", "linkage", "CRITERIA", "PAPER_PSI", "m_linkage_value",
           "ncut_linkage_value", "ncut_linkage_values"]

#: Smallest value each linkage can take; the dendrogram height is ``linkage - LOWER_BOUND``.
LOWER_BOUND = {"ncut": -2.0, "m": 0.0}


@not_implemented_for("undirected")
@not_implemented_for("multigraph")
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
    w = weights if isinstance(weights, dict) else _weights_out_of(G, A, weights)
    return _mass(G, w, A, B)


def _weights_out_of(G, nodes, weights):
    """:func:`~ogahc_nx.edge_weights` of the edges out of ``nodes`` only (and only they are
    checked): a loop over many node sets of a large graph stays linear in what it reads."""
    return edge_weights(G.edge_subgraph([(u, v) for u in nodes for v in G._succ[u]]), weights)


@not_implemented_for("undirected")
@not_implemented_for("multigraph")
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
    w = _weights_out_of(G, A | B, scheme)
    c_ab, c_ba = _mass(G, w, A, B), _mass(G, w, B, A)
    if criterion == "m":
        return m_linkage_value(len(A), len(B), c_ab, c_ba)
    all_nodes = set(G)
    return ncut_linkage_value(c_ab, c_ba, _mass(G, w, A, all_nodes), _mass(G, w, B, all_nodes))


def m_linkage_value(size_a, size_b, c_ab, c_ba):
    """Mannor's M(A, B) from sizes and connectivity masses (conventions: see :func:`linkage`).

    The one definition of M; :class:`ogahc_nx.Agglomeration` calls it after every merge.

    Examples
    --------
    >>> from ogahc_nx.linkages import m_linkage_value
    >>> round(m_linkage_value(2, 4, 1.0, 0.5), 4)  # 2 * log(4) / 1.5
    1.8484
    >>> m_linkage_value(3, 5, 0, 0)
    inf
    """
    numerator = min(size_a, size_b) * math.log(max(size_a, size_b))
    denominator = c_ab + c_ba
    if denominator <= 0:
        return 0.0 if numerator == 0 else math.inf
    return numerator / denominator


def ncut_linkage_value(c_ab, c_ba, c_av, c_bv):
    r""":math:`-\hat N_{cut}(A, B)` from connectivity masses (conventions: see :func:`linkage`).

    The one scalar definition of the N̂cut linkage; :class:`ogahc_nx.Agglomeration` calls
    it after every merge, :func:`ncut_linkage_values` is its array form.

    Parameters
    ----------
    c_ab, c_ba : float
        :math:`c(A, B)` and :math:`c(B, A)`.
    c_av, c_bv : float
        :math:`c(A, V)` and :math:`c(B, V)`.

    Examples
    --------
    >>> from ogahc_nx.linkages import ncut_linkage_value
    >>> ncut_linkage_value(1.0, 1.0, 1.0, 1.0)  # two states that always swap
    -2.0
    >>> ncut_linkage_value(0.0, 0.0, 3.0, 2.0)  # not connected
    0.0
    """
    cut = c_ab + c_ba
    if cut <= 0:
        return 0.0
    # c(A,V) >= c(A,B), so both denominators are >= cut > 0.
    return -(cut / (c_av + c_ba) + cut / (c_bv + c_ab))


def ncut_linkage_values(c_ab, c_ba, c_av, c_bv):
    r""":func:`ncut_linkage_value` on arrays of pairs, element by element (float64).

    The vectorised form, for callers that evaluate many pairs at once (the initial heap
    of :class:`ogahc_nx.Agglomeration` over all edges, the prefix splits of
    :mod:`ogahc_nx.lgp`): a Python call per pair costs several times the arithmetic
    there. Each element equals :func:`ncut_linkage_value` on the same four numbers, bit
    for bit (the same operations in the same order; tested).

    Examples
    --------
    >>> import numpy as np
    >>> from ogahc_nx.linkages import ncut_linkage_values
    >>> ncut_linkage_values(np.array([1.0, 0.0]), np.array([1.0, 0.0]),
    ...                     np.array([1.0, 3.0]), np.array([1.0, 2.0]))
    array([-2.,  0.])
    """
    c_ab, c_ba = np.asarray(c_ab, dtype=np.float64), np.asarray(c_ba, dtype=np.float64)
    c_av, c_bv = np.asarray(c_av, dtype=np.float64), np.asarray(c_bv, dtype=np.float64)
    cut = c_ab + c_ba
    with np.errstate(divide="ignore", invalid="ignore"):
        value = -(cut / (c_av + c_ba) + cut / (c_bv + c_ab))
    return np.where(cut > 0, value, 0.0)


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
    # Exactly rounded (math.fsum): the same value whatever the order in which the edges
    # were inserted or the sets iterate. A plain running sum differed from the
    # clustering's masses in the last bit and broke an exact tie the wrong way.
    succ = G.succ
    terms = [w[u, v] for u in A for v in succ[u] if v in B]
    if all(type(t) is int for t in terms):
        return sum(terms)
    return math.fsum(terms)
