"""Admissibility constraints for constrained agglomerative clustering (Sections 3.3, 3.4).

Algorithm 1 takes a constraint set C of predicates ``c(p1, p2) -> bool``; a pair of
clusters may merge only if every predicate holds. Algorithm 2 adds, for every pair of
clusters (pA, pB) of the previous partition, the predicate "the merged cluster does not
meet both pA and pB". Written as |P|² closures this is slow; :class:`PartitionConstraint`
is the same rule in structured form: each cluster remembers the one earlier cluster it
meets, and a pair is admissible iff the two remembered clusters agree (or one is unset).
:func:`split_constraints` sorts a constraint set into the two forms, for
:class:`~ogahc_nx.Agglomeration` and :func:`~ogahc_nx.refine_partition`.

References
----------
.. [1] J. H. Metzen, "Online Skill Discovery using Graph-based Clustering", EWRL 2012,
   Sections 3.3 and 3.4.
"""
from .partitions import check_partition

__all__ = ["PartitionConstraint", "split_constraints"]


class PartitionConstraint:
    """Cannot-link rule: a merged cluster may intersect at most one cluster of ``partition``.

    Equivalent to Algorithm 2's constraints ``(p1 ∪ p2) ∩ pA = ∅ ∨ (p1 ∪ p2) ∩ pB = ∅``
    for all pairs ``pA ≠ pB`` of ``partition``. Nodes not in ``partition`` (states first
    visited since) are unconstrained. Nodes of ``partition`` that are not in the graph
    being clustered are ignored.

    Parameters
    ----------
    partition : iterable of sets of nodes
        The earlier partition.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> G = ox.transition_graph([(0, "r", 1), (1, "r", 2), (2, "l", 1), (1, "l", 0)])
    >>> ox.agglomerative_clustering(G, n_clusters=1)
    [frozenset({0, 1, 2})]
    >>> keep = ox.PartitionConstraint([{0, 1}, {2}])
    >>> ox.agglomerative_clustering(G, n_clusters=1, constraints=keep)
    [frozenset({0, 1}), frozenset({2})]
    """

    def __init__(self, partition):
        self.partition = check_partition(partition, name="PartitionConstraint partition")
        self.labels = {v: i for i, c in enumerate(self.partition) for v in c}

    def __call__(self, p1, p2):
        """The predicate form: True if ``p1 ∪ p2`` meets at most one earlier cluster."""
        met = {self.labels[v] for v in p1 if v in self.labels}
        met.update(self.labels[v] for v in p2 if v in self.labels)
        return len(met) <= 1

    def __repr__(self):
        return f"PartitionConstraint({len(self.partition)} clusters, {len(self.labels)} nodes)"


def split_constraints(constraints):
    """A constraint set as its structured part and its predicates.

    Parameters
    ----------
    constraints : callable, PartitionConstraint, list of them, or None
        The ``constraints`` argument of :func:`ogahc_nx.agglomerative_clustering`.

    Returns
    -------
    structured : list of PartitionConstraint
    predicates : list of callable
        The other callables ``c(p1, p2) -> bool``, in their order.

    Raises
    ------
    TypeError
        If ``constraints`` is not iterable or holds something that is not callable.

    Examples
    --------
    >>> from ogahc_nx.constraints import PartitionConstraint, split_constraints
    >>> keep = PartitionConstraint([{0, 1}, {2}])
    >>> split_constraints([keep, max])
    ([PartitionConstraint(2 clusters, 3 nodes)], [<built-in function max>])
    >>> split_constraints(None)
    ([], [])
    """
    if constraints is None:
        return [], []
    if isinstance(constraints, PartitionConstraint) or callable(constraints):
        constraints = [constraints]
    structured, predicates = [], []
    try:
        items = list(constraints)
    except TypeError:
        raise TypeError(
            "constraints must be a callable (p1, p2) -> bool, a PartitionConstraint, "
            f"or a list of them; got {type(constraints).__name__}"
        ) from None
    for c in items:
        if isinstance(c, PartitionConstraint):
            structured.append(c)
        elif callable(c):
            predicates.append(c)
        else:
            raise TypeError(f"constraint {c!r} is neither callable nor a PartitionConstraint")
    return structured, predicates
