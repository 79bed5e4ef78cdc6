r"""The accordance ratio of Section 4.

.. math:: acc(P_1, P_2) = \frac{1}{|S|^2} \sum_{s, \bar s \in S}
          \delta\big(\delta(P_1(s), P_1(\bar s)), \delta(P_2(s), P_2(\bar s))\big)

the fraction of ordered state pairs (self-pairs included) on which two partitions agree
about "same cluster" vs "different clusters" (the Rand index over ordered pairs).

References
----------
.. [1] J. H. Metzen, "Online Skill Discovery using Graph-based Clustering", EWRL 2012,
   Section 4 (the accordance ratio).
"""
import numpy as np
from scipy.sparse import coo_matrix

from .partitions import check_partition

__all__ = ["accordance"]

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
    if missing not in _MISSING:
        raise ValueError(f"missing must be one of {_MISSING}, got {missing!r}")
    P1 = check_partition(P1, name="P1")
    P2 = check_partition(P2, name="P2")
    if nodes is None:
        universe = set().union(*P1, *P2)
    else:
        universe = set(nodes)
    if not universe:
        raise ValueError("accordance needs at least one node")
    index = {v: i for i, v in enumerate(universe)}
    n = len(index)
    l1 = _labels(P1, index, missing, "P1")
    l2 = _labels(P2, index, missing, "P2")
    table = coo_matrix((np.ones(n), (l1, l2))).tocsr()
    table.sum_duplicates()
    same_both = float((table.data**2).sum())
    a = np.bincount(l1).astype(float)
    b = np.bincount(l2).astype(float)
    disagree = (a**2).sum() + (b**2).sum() - 2 * same_both
    return float(1.0 - disagree / n**2)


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
