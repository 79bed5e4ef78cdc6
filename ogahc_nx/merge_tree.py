r"""The merge tree of Algorithm 1: its rows (:class:`Merge`) and the clusters at a cut.

A run of Algorithm 1 is a sequence of merges, numbered as in SciPy's linkage matrix:
ids ``0 .. n-1`` are the nodes in canonical order, the k-th merge creates id ``n + k``.
:class:`Merge` is one row (re-exported as :class:`ogahc_nx.Merge` and
:class:`ogahc_nx.agglomerative.Merge`). :func:`roots` reads a forest of such ids, as a
parent array, down to each node's topmost ancestor: the clusters of
:class:`~ogahc_nx.Agglomeration` at a cut and the universes of
:func:`ogahc_nx.stopping.choose_stop`.

References
----------
.. [1] J. H. Metzen, "Online Skill Discovery using Graph-based Clustering", EWRL 2012,
   Section 3.3, Algorithm 1.
"""
from collections import namedtuple

import numpy as np

__all__ = ["Merge", "roots"]

Merge = namedtuple("Merge", ["first", "second", "new", "linkage", "size"])
Merge.__doc__ = """One contraction: clusters ``first`` and ``second`` merged into ``new``.

Cluster ids follow SciPy: ids ``0 .. n-1`` are the nodes in canonical order
(``Agglomeration.leaves``), the k-th merge creates id ``n + k``. ``linkage`` is the raw
linkage value l(first, second); ``size`` is the number of nodes of ``new``.

Examples
--------
>>> import ogahc_nx as ox
>>> agg = ox.Agglomeration(ox.transition_graph([(0, 0, 1), (1, 0, 0)]))
>>> agg.run(n_clusters=1)
[frozenset({0, 1})]
>>> agg.merges
[Merge(first=0, second=1, new=2, linkage=-2.0, size=2)]
"""


def roots(parent):
    """Each node's topmost ancestor, for a forest whose parents have larger ids.

    Parameters
    ----------
    parent : numpy.ndarray of int
        ``parent[i]`` is the parent of node ``i`` (``parent[i] > i``), or ``i`` itself
        for a root.

    Returns
    -------
    numpy.ndarray of int
        The root of every node. Pointer jumping: O(log depth) vectorised passes.

    Examples
    --------
    Nodes 0 and 1 merged into 3, then 3 and 2 into 4; node 5 stands alone:

    >>> import numpy as np
    >>> from ogahc_nx.merge_tree import roots
    >>> roots(np.array([3, 3, 4, 4, 4, 5])).tolist()
    [4, 4, 4, 4, 4, 5]
    """
    top = parent
    while True:
        up = top[top]
        if np.array_equal(up, top):
            return top
        top = up
