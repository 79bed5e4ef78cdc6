r"""Bottleneck areas: boundaries of connected cluster pairs (Sections 3 and 3.5).

For disjoint node sets A and B the boundary is

.. math:: b_G(A, B) = \{v \in V \mid \exists v^* \in V : (v, v^*) \in E \cap (A \times B \cup B \times A)\},

the states from which a one-step transition crosses between A and B.

References
----------
.. [1] J. H. Metzen, "Online Skill Discovery using Graph-based Clustering", EWRL 2012,
   Sections 3 and 3.5.
"""
from networkx.utils import not_implemented_for

from .partitions import check_partition

__all__ = ["bottlenecks", "boundary"]


@not_implemented_for("undirected")
@not_implemented_for("multigraph")
def boundary(G, A, B):
    r"""The boundary :math:`b_G(A, B)` of two disjoint node sets.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> G = ox.transition_graph([(0, "r", 1), (1, "r", 2), (2, "l", 1), (2, "r", 3)])
    >>> sorted(ox.boundary(G, {0, 1}, {2, 3}))
    [1, 2]
    """
    A, B = set(A), set(B)
    out = set()
    for u, v in G.edges():
        if (u in A and v in B) or (u in B and v in A):
            out.add(u)
    return out


@not_implemented_for("undirected")
@not_implemented_for("multigraph")
def bottlenecks(G, partition):
    r"""Boundary :math:`b_G(A, B)` of every connected pair of clusters.

    Parameters
    ----------
    G : networkx.DiGraph
        The sample transition graph.
    partition : list of sets of nodes
        Clusters; index ``i`` refers to ``partition[i]``.

    Returns
    -------
    dict
        ``{(i, j): set of boundary states}`` with ``i < j``, one entry per pair of
        clusters joined by at least one edge (in either direction), in sorted key order.

    Examples
    --------
    Two rooms {0, 1} and {2, 3} joined by a door between 1 and 2:

    >>> import ogahc_nx as ox
    >>> G = ox.transition_graph([(0, "r", 1), (1, "l", 0), (1, "r", 2), (2, "l", 1),
    ...                          (2, "r", 3), (3, "l", 2)])
    >>> ox.bottlenecks(G, [{0, 1}, {2, 3}])
    {(0, 1): {1, 2}}
    """
    clusters = check_partition(partition, G)
    label = {v: i for i, c in enumerate(clusters) for v in c}
    found = {}
    for u, v in G.edges():
        i, j = label.get(u), label.get(v)
        if i is None or j is None or i == j:
            continue
        key = (i, j) if i < j else (j, i)
        found.setdefault(key, set()).add(u)
    return dict(sorted(found.items()))
