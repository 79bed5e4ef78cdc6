r"""Agreement between two partitions: the accordance ratio of Section 4, and its chance-corrected form.

.. math:: acc(P_1, P_2) = \frac{1}{|S|^2} \sum_{s, \bar s \in S}
          \delta\big(\delta(P_1(s), P_1(\bar s)), \delta(P_2(s), P_2(\bar s))\big)

the fraction of ordered state pairs (self-pairs included) on which two partitions agree
about "same cluster" vs "different clusters" (the Rand index over ordered pairs). Being
unadjusted, it is high for trivial partitions: on the 20 × 20 grids of Section 4 (seven
regions), every state in a cluster of its own scores about 0.82 on average (0.70–0.86).
The adjusted Rand index [2]_ corrects for that: 0 is what a random partition with the same
cluster sizes gets on average, 1 is identity. Both are computed from one contingency table.

References
----------
.. [1] J. H. Metzen, "Online Skill Discovery using Graph-based Clustering", EWRL 2012,
   Section 4 (the accordance ratio).
.. [2] L. Hubert and P. Arabie, "Comparing partitions", Journal of Classification 2,
   193–218 (1985).
"""
import numpy as np

from .partitions import check_partition

__all__ = ["accordance", "adjusted_rand_index"]

_MISSING = ("singleton", "cluster", "error")


def accordance(P1, P2, nodes=None, *, missing="singleton"):
    r"""Accordance ratio of two partitions, in :math:`O(n + k_1 k_2)` via a contingency table.

    With :math:`n_{ij} = |p_i \cap q_j|`, :math:`a_i = |p_i|`, :math:`b_j = |q_j|` and
    :math:`n = |S|`, the ordered pairs on which the partitions disagree number
    :math:`\sum_i a_i^2 + \sum_j b_j^2 - 2 \sum_{ij} n_{ij}^2`, so
    :math:`acc = 1 - (\sum a_i^2 + \sum b_j^2 - 2\sum n_{ij}^2) / n^2`.

    Parameters
    ----------
    P1, P2 : iterable of sets of nodes
        The partitions (lists of disjoint node sets).
    nodes : iterable, optional
        The state set S over which to compare. By default the union of the nodes of both
        partitions. Nodes of P1/P2 outside ``nodes`` are ignored.
    missing : {"singleton", "cluster", "error"}, default "singleton"
        How a node of S that a partition does not contain is treated: as a cluster of its
        own (``"singleton"``), all such nodes of that partition together as one extra
        cluster (``"cluster"``; e.g. states not yet visited), or a ``ValueError``.

    Returns
    -------
    float in [0, 1]

    See Also
    --------
    adjusted_rand_index : the same comparison, corrected for chance.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> ox.accordance([{0, 1}, {2, 3}], [{0, 1}, {2, 3}])
    1.0
    >>> ox.accordance([{0, 1}, {2, 3}], [{0, 1, 2, 3}])  # 8 of 16 ordered pairs differ
    0.5
    >>> ox.accordance([{0, 1}], [{0}, {1}], nodes=[0, 1, 2])  # 2 is a singleton in both
    0.7777777777777778
    """
    same_both, a, b, n = _pair_counts(P1, P2, nodes, missing, "accordance")
    disagree = float((a**2).sum() + (b**2).sum()) - 2 * same_both
    return float(1.0 - disagree / n**2)


def adjusted_rand_index(P1, P2, nodes=None, *, missing="singleton"):
    r"""Adjusted Rand index of two partitions: the pair agreement corrected for chance.

    From the contingency table of :func:`accordance` (:math:`n_{ij}`, row sums
    :math:`a_i`, column sums :math:`b_j`, :math:`n = |S|`), over unordered pairs of
    distinct states:

    .. math:: ARI = \frac{\sum_{ij} \binom{n_{ij}}{2} - E}{\tfrac12\big(\sum_i \binom{a_i}{2}
              + \sum_j \binom{b_j}{2}\big) - E}, \qquad
              E = \frac{\sum_i \binom{a_i}{2} \sum_j \binom{b_j}{2}}{\binom{n}{2}}

    (Hubert & Arabie, 1985). :math:`E` is the expected number of pairs together in both
    partitions when one of them is relabelled at random with its cluster sizes kept, so a
    partition unrelated to the other scores about 0 — whereas the unadjusted accordance of
    "every state alone" against seven regions of a 20 × 20 grid is about 0.85. Negative
    values mean less agreement than chance.

    Parameters
    ----------
    P1, P2 : iterable of sets of nodes
        The partitions (lists of disjoint node sets).
    nodes : iterable, optional
        The state set S; see :func:`accordance`.
    missing : {"singleton", "cluster", "error"}, default "singleton"
        How nodes of S missing from a partition are treated; see :func:`accordance`.

    Returns
    -------
    float in [-1, 1]
        1.0 for identical partitions. When the index is undefined (the denominator is 0:
        both partitions put every state alone, or both put all states together, or
        :math:`|S| = 1`) the partitions are identical and 1.0 is returned.

    See Also
    --------
    accordance : the unadjusted ratio of Section 4.

    References
    ----------
    .. [1] L. Hubert and P. Arabie, "Comparing partitions", Journal of Classification 2,
       193–218 (1985).

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> ox.adjusted_rand_index([{0, 1}, {2, 3}], [{0, 1}, {2, 3}])
    1.0
    >>> ox.adjusted_rand_index([{0, 1}, {2, 3}], [{0, 1, 2, 3}])  # one cluster: chance level
    0.0
    >>> ox.adjusted_rand_index([{0, 1}, {2, 3}], [{0, 2}, {1, 3}])  # worse than chance
    -0.5
    """
    same_both, a, b, n = _pair_counts(P1, P2, nodes, missing, "adjusted_rand_index")
    # Exact integer pair counts (C(x, 2) = (x^2 - x) / 2 and sum n_ij = n), one division at
    # the end: ARI = (2 t P - 2 t1 t2) / ((t1 + t2) P - 2 t1 t2) with P = C(n, 2).
    together_both = (round(same_both) - n) // 2
    together_1 = int((a * (a - 1)).sum()) // 2
    together_2 = int((b * (b - 1)).sum()) // 2
    pairs = n * (n - 1) // 2
    top = (together_1 + together_2) * pairs - 2 * together_1 * together_2
    if top == 0:
        return 1.0
    return float((2 * together_both * pairs - 2 * together_1 * together_2) / top)


def _pair_counts(P1, P2, nodes, missing, caller):
    r"""The contingency table's :math:`\sum_{ij} n_{ij}^2`, row sums, column sums and :math:`n`."""
    if missing not in _MISSING:
        raise ValueError(f"missing must be one of {_MISSING}, got {missing!r}")
    P1 = check_partition(P1, name="P1")
    P2 = check_partition(P2, name="P2")
    if nodes is None:
        universe = set().union(*P1, *P2)
    else:
        universe = set(nodes)
    if not universe:
        raise ValueError(f"{caller} needs at least one node")
    index = {v: i for i, v in enumerate(universe)}
    n = len(index)
    l1 = _labels(P1, index, missing, "P1")
    l2 = _labels(P2, index, missing, "P2")
    from scipy.sparse import coo_matrix  # (loads with the first use: import ogahc_nx stays quick)

    table = coo_matrix((np.ones(n), (l1, l2))).tocsr()
    table.sum_duplicates()
    same_both = float((table.data**2).sum())
    a = np.bincount(l1).astype(np.int64)
    b = np.bincount(l2).astype(np.int64)
    return same_both, a, b, n


def _labels(P, index, missing, name):
    labels = np.full(len(index), -1, dtype=np.int64)
    for k, cluster in enumerate(P):
        for v in cluster:
            i = index.get(v)
            if i is not None:
                labels[i] = k
    absent = labels < 0
    if absent.any():
        if missing == "error":
            inv = list(index)
            example = [inv[i] for i in np.flatnonzero(absent)[:5]]
            raise ValueError(f"{name} does not contain nodes {example!r} (missing='error')")
        if missing == "cluster":
            labels[absent] = len(P)
        else:
            labels[absent] = len(P) + np.arange(absent.sum())
    return labels
