r"""Scores of a clustering against a :class:`~ogahc_nx.envs.graph_families.GraphFamily`.

:func:`score_partition` takes the adjusted Rand index at the level of the truth that
matches best and the boundary precision and recall there; :func:`score_boundary_states`
scores bare boundary states (e.g. betweenness maxima) at the level where they fit best.
The targets of :data:`TARGETS` say when a result counts as right.
"""
import math
from typing import NamedTuple

from ..baselines import compare_bottlenecks
from ..metrics import adjusted_rand_index
from ..partitions import check_partition

__all__ = ["FamilyScore", "score_partition", "score_boundary_states", "TARGETS"]

#: When a result counts as right: ARI at the best level on a structured family, number
#: of clusters on a structureless one.
TARGETS = {"min_ari": 0.9, "max_clusters": 2}


class FamilyScore(NamedTuple):
    """Result of :func:`score_partition` / :func:`score_boundary_states`.

    ``n_clusters`` (``None`` for bare boundary states), ``ari`` (the adjusted Rand index
    at the best-matching level, NaN without levels), ``level`` (its index in
    ``family.levels``, or ``None``), boundary ``precision`` and ``recall`` at that level
    (NaN without levels), and ``target_met``: ARI ≥ 0.9 on a structured family, at most
    2 clusters on a structureless one, ``None`` when the truth is unknown.
    """

    n_clusters: object
    ari: float
    level: object
    precision: float
    recall: float
    target_met: object


def _target(family, n_clusters, ari):
    if family.structured is None:
        return None
    if family.structured:
        return bool(ari >= TARGETS["min_ari"])
    return n_clusters is not None and n_clusters <= TARGETS["max_clusters"]


def score_partition(family, partition, *, tolerance=1):
    """Score a partition of ``family.G`` against the family's truth.

    The ARI (:func:`ogahc_nx.adjusted_rand_index` over all nodes of ``G``, unclustered
    nodes alone) is taken at the best-matching level (the coarsest on ties). The boundary
    precision and recall are those of :func:`ogahc_nx.compare_bottlenecks` at that level:
    the partition's boundary states against the true level's, a match within
    ``tolerance`` hops.

    Parameters
    ----------
    family : GraphFamily
    partition : list of sets of nodes
    tolerance : int, default 1

    Returns
    -------
    FamilyScore

    Examples
    --------
    >>> from ogahc_nx.envs import towers_of_hanoi, score_partition
    >>> f = towers_of_hanoi(3)
    >>> s = score_partition(f, f.levels[1])
    >>> s.n_clusters, s.ari, s.level, s.precision, s.recall, s.target_met
    (9, 1.0, 1, 1.0, 1.0, True)
    >>> score_partition(f, [set(f.G)]).ari  # one cluster scores chance level
    0.0
    """
    clusters = check_partition(partition, family.G)
    n = len(clusters)
    if not family.levels:
        return FamilyScore(n, math.nan, None, math.nan, math.nan, _target(family, n, math.nan))
    aris = [adjusted_rand_index(clusters, level, nodes=family.G) for level in family.levels]
    best = max(range(len(aris)), key=lambda i: (aris[i], -i))
    _, s = compare_bottlenecks(family.G, clusters, {}, ground_truth=family.levels[best],
                               tolerance=tolerance)
    return FamilyScore(n, aris[best], best, s["precision_boundary"], s["recall_boundary"],
                       _target(family, n, aris[best]))


def score_boundary_states(family, states, *, tolerance=1):
    """Precision and recall of bare boundary states (e.g. betweenness maxima).

    The level is the one with the best F1 of precision and recall (the coarsest on
    ties); ``n_clusters`` and ``ari`` are undefined (``None``, NaN) and so is
    ``target_met``.

    Parameters
    ----------
    family : GraphFamily
    states : iterable of nodes of ``family.G``
    tolerance : int, default 1

    Returns
    -------
    FamilyScore

    Examples
    --------
    >>> from ogahc_nx.envs import rooms_with_doors, score_boundary_states
    >>> f = rooms_with_doors(1, 2, 3)  # two 3x3 rooms; the door is row 1, column 3
    >>> score_boundary_states(f, [1 * 7 + 3])[3:5]
    (1.0, 1.0)
    """
    found = {v: 1.0 for v in states}
    best = FamilyScore(None, math.nan, None, math.nan, math.nan, None)
    best_f1 = -1.0
    everything = [set(family.G)]
    for i, level in enumerate(family.levels):
        _, s = compare_bottlenecks(family.G, everything, found, ground_truth=level,
                                   tolerance=tolerance)
        p, r = s["precision_betweenness"], s["recall_betweenness"]
        f1 = 2 * p * r / (p + r) if p + r > 0 else 0.0  # NaN (nothing found) fails too
        if f1 > best_f1 or best.level is None:
            best, best_f1 = FamilyScore(None, math.nan, i, p, r, None), f1
    return best
