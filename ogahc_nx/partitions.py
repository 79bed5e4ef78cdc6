"""Validation and canonical ordering of partitions (lists of frozensets of nodes)."""
import networkx as nx

__all__ = ["canonical_order", "check_partition"]


def canonical_order(nodes):
    """Nodes in an order that does not depend on insertion order.

    Sorted by value when the nodes are mutually comparable, otherwise by
    ``(type name, repr)``. Used to break ties deterministically.

    Examples
    --------
    >>> from ogahc_nx.partitions import canonical_order
    >>> canonical_order([3, 1, 2]), canonical_order(["b", 1, "a"])
    ([1, 2, 3], [1, 'a', 'b'])
    """
    nodes = list(nodes)
    try:
        return sorted(nodes)
    except TypeError:
        return sorted(nodes, key=lambda v: (type(v).__name__, repr(v)))


def check_partition(partition, G=None, *, name="partition", cover=False):
    """Validate a partition and return it as a list of frozensets.

    Parameters
    ----------
    partition : iterable of iterables of nodes
    G : graph, optional
        If given, every node must be in ``G``; with ``cover=True`` the clusters must also
        cover all of ``G``'s nodes.
    name : str
        The argument's name, for error messages.

    Raises
    ------
    ValueError
        For overlapping or empty clusters, or nodes not in ``G``.

    Examples
    --------
    >>> from ogahc_nx.partitions import check_partition
    >>> check_partition([{0, 1}, [2]])
    [frozenset({0, 1}), frozenset({2})]
    >>> check_partition([{0, 1}, {1}])
    Traceback (most recent call last):
    ...
    ValueError: partition is not a partition: node 1 is in clusters 0 and 1
    """
    if isinstance(partition, (str, bytes)) or not _iterable(partition):
        raise TypeError(f"{name} must be an iterable of node sets, got {type(partition).__name__}")
    clusters = []
    seen = {}
    for i, cluster in enumerate(partition):
        if isinstance(cluster, (str, bytes)) or not _iterable(cluster):
            raise TypeError(f"{name}[{i}] must be a set of nodes, got {cluster!r}")
        cluster = frozenset(cluster)
        if not cluster:
            raise ValueError(f"{name}[{i}] is empty")
        for v in cluster:
            if v in seen:
                raise ValueError(f"{name} is not a partition: node {v!r} is in clusters {seen[v]} and {i}")
            seen[v] = i
            if G is not None and v not in G:
                raise nx.NetworkXError(f"{name}[{i}] contains node {v!r}, which is not in G")
        clusters.append(cluster)
    if cover and G is not None and len(seen) != len(G):
        missing = [v for v in G if v not in seen][:5]
        raise ValueError(f"{name} does not cover the graph; missing e.g. {missing!r}")
    return clusters


def _iterable(x):
    try:
        iter(x)
    except TypeError:
        return False
    return True
