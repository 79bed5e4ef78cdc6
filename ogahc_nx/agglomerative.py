r"""Constrained agglomerative clustering (Algorithm 1) as contractions of a cluster graph.

Algorithm 1 merges, until no admissible pair has linkage :math:`\le \psi`, the admissible
pair of clusters connected in G with minimal linkage. Read literally it rescans all pairs
after every merge (:math:`O(n^3)`). Here the clusters are the nodes of a *cluster graph*
(an :class:`networkx.DiGraph`): node attributes ``size`` (:math:`|A|`) and ``volume``
(:math:`c(A, V)`), edge attribute ``mass`` (:math:`c(A, B)`). Merging A and B contracts them
into a fresh node whose masses are sums, so only pairs touching the new cluster get new
linkage values; candidate pairs wait in a heap with lazy deletion (an entry is stale once
one of its clusters has been merged). The cost is about :math:`O(E \log E)` on graphs
whose clusters keep small neighbourhoods (grids, mazes).

Ties are broken by the canonical order of the nodes (sorted, or by ``(type, repr)`` when
nodes are not comparable): each cluster is keyed by its first member in that order, and
among pairs of equal linkage the pair with the smaller ``(min key, max key)`` merges
first. The result therefore does not depend on node insertion order.
"""
import heapq
import math
from collections import namedtuple
from numbers import Integral, Real

import networkx as nx
import numpy as np

from .constraints import PartitionConstraint
from .linkage import LOWER_BOUND, check_criterion
from .partitions import canonical_order
from .weights import edge_weights, resolve_weights

__all__ = ["Agglomeration", "Merge", "agglomerative_clustering"]

Merge = namedtuple("Merge", ["first", "second", "new", "linkage", "size"])
Merge.__doc__ = """One contraction: clusters ``first`` and ``second`` merged into ``new``.

Cluster ids follow SciPy: ids ``0 .. n-1`` are the nodes in canonical order
(``Agglomeration.leaves``), the k-th merge creates id ``n + k``. ``linkage`` is the raw
linkage value l(first, second); ``size`` is the number of nodes of ``new``.
"""


class Agglomeration:
    r"""Algorithm 1 on the cluster graph of a sample transition graph, step by step.

    Parameters
    ----------
    G : networkx.DiGraph
        A sample transition graph (counts validated on construction).
    criterion : {"ncut", "m"}, default "ncut"
        Linkage criterion (see :func:`ogahc_nx.linkage`).
    weights : {"uniform", "on_policy", "off_policy"}, mapping or None
        Edge weights; ``None`` pairs M with uniform and N̂cut with off-policy weights.
    constraints : callable, PartitionConstraint, or list of them, optional
        Extra admissibility rules. A callable is the paper's predicate form
        ``c(p1, p2) -> bool`` on two frozensets of nodes (evaluated lazily, only for the
        best candidate; the slow, general form). A :class:`PartitionConstraint` is the
        structured cannot-link form used by OGAHC, checked in O(1) per candidate.

    Attributes
    ----------
    leaves : list
        The nodes of ``G`` in canonical order; node ``leaves[i]`` is cluster id ``i``.
    cluster_graph : networkx.DiGraph
        The current clusters (node attributes ``size``, ``volume``) and the connectivity
        mass between them (edge attribute ``mass`` = :math:`c(A, B)`). Updated in place by
        every merge; do not modify it.
    merges : list of Merge
        The merges performed so far.

    Examples
    --------
    Follow Algorithm 1 merge by merge on two rooms {0, 1, 2} and {3, 4, 5} whose states
    all reach each other, joined by a door between 2 and 3:

    >>> import ogahc_nx as ox
    >>> rooms = [(0, 1, 2), (3, 4, 5)]
    >>> moves = [(u, v, v) for r in rooms for u in r for v in r if u != v]
    >>> G = ox.transition_graph(moves + [(2, 3, 3), (3, 2, 2)])
    >>> agg = ox.Agglomeration(G)
    >>> for m in agg.steps(n_clusters=2):
    ...     print(sorted(agg.members(m.new)), round(m.linkage, 3))
    [0, 1] -1.333
    [0, 1, 2] -1.467
    [4, 5] -1.333
    [3, 4, 5] -1.467
    >>> agg.partition()
    [frozenset({0, 1, 2}), frozenset({3, 4, 5})]
    >>> agg.linkage_matrix().round(3)  # heights are 2 - Ncut; the last row joins at inf
    array([[0.   , 1.   , 0.667, 2.   ],
           [2.   , 6.   , 0.533, 3.   ],
           [4.   , 5.   , 0.667, 2.   ],
           [3.   , 8.   , 0.533, 3.   ],
           [7.   , 9.   ,   inf, 6.   ]])
    """

    def __init__(self, G, *, criterion="ncut", weights=None, constraints=None):
        check_criterion(criterion)
        self.criterion = criterion
        self.weights = resolve_weights(criterion, weights)
        w = edge_weights(G, self.weights)
        self.leaves = canonical_order(G)
        self.n = n = len(self.leaves)
        index = {v: i for i, v in enumerate(self.leaves)}
        self._structured, self._predicates = _split_constraints(constraints)

        H = nx.DiGraph()
        H.add_nodes_from((i, {"size": 1, "volume": 0}) for i in range(n))
        # The contraction loop works on the DiGraph's own adjacency dicts (the storage
        # behind H.succ / H.pred / H.nodes): the public views cost a wrapper per access.
        self._succ, self._pred, self._node = H._succ, H._pred, H._node
        volume = [0] * n
        succ, pred = self._succ, self._pred
        for (u, v), wt in w.items():
            i, j = index[u], index[v]
            volume[i] += wt
            if i != j:
                succ[i][j] = pred[j][i] = {"mass": wt}
        for i in range(n):
            self._node[i]["volume"] = volume[i]
        self.cluster_graph = H
        self._labels = [
            [c.labels.get(v) for v in self.leaves] for c in self._structured
        ]
        self._members = [[v] for v in self.leaves] if self._predicates else None
        self._children = {}
        self.merges = []
        self._key = list(range(n))  # cluster id -> canonical rank of its first member
        heap = []
        for i in range(n):
            for j in set(succ[i]).union(pred[i]):
                if i < j:
                    heap.append((self._linkage(i, j), i, j, i, j))
        heapq.heapify(heap)
        self._heap = heap

    # -- linkage on aggregated quantities -------------------------------------------------
    def _linkage(self, a, b):
        sa, sb = self._succ[a], self._succ[b]
        c_ab = sa[b]["mass"] if b in sa else 0
        c_ba = sb[a]["mass"] if a in sb else 0
        na, nb = self._node[a], self._node[b]
        cut = c_ab + c_ba
        if self.criterion == "ncut":
            if cut <= 0:
                return 0.0
            return -(cut / (na["volume"] + c_ba) + cut / (nb["volume"] + c_ab))
        size_a, size_b = na["size"], nb["size"]
        numerator = min(size_a, size_b) * math.log(max(size_a, size_b))
        if cut <= 0:
            return 0.0 if numerator == 0 else math.inf
        return numerator / cut

    # -- admissibility -------------------------------------------------------------------
    def _admissible(self, a, b):
        for labels in self._labels:
            la, lb = labels[a], labels[b]
            if la is not None and lb is not None and la != lb:
                return False
        if self._predicates:
            p1, p2 = frozenset(self._members[a]), frozenset(self._members[b])
            return all(pred(p1, p2) for pred in self._predicates)
        return True

    # -- the loop ----------------------------------------------------------------------
    def _next_pair(self, psi, n_clusters):
        """Pop stale/inadmissible entries; return the best admissible entry or None."""
        heap, node = self._heap, self._node
        while heap:
            if n_clusters is not None and len(node) <= n_clusters:
                return None
            entry = heap[0]
            a, b = entry[3], entry[4]
            if a not in node or b not in node:
                heapq.heappop(heap)
                continue
            if not self._admissible(a, b):
                heapq.heappop(heap)  # permanent: a and b never change while alive
                continue
            if psi is not None and entry[0] > psi:
                return None
            return heapq.heappop(heap)
        return None

    def _merge(self, entry):
        link, _, _, a, b = entry
        succ, pred, node = self._succ, self._pred, self._node
        new = self.n + len(self.merges)
        out, inn = {}, {}
        for x, other in ((a, b), (b, a)):
            for y, d in succ[x].items():
                if y != other:
                    out[y] = out.get(y, 0) + d["mass"]
                    del pred[y][x]
            for y, d in pred[x].items():
                if y != other:
                    inn[y] = inn.get(y, 0) + d["mass"]
                    del succ[y][x]
        na, nb = node.pop(a), node.pop(b)
        del succ[a], succ[b], pred[a], pred[b]
        size = na["size"] + nb["size"]
        node[new] = {"size": size, "volume": na["volume"] + nb["volume"]}
        succ[new] = {y: {"mass": m} for y, m in out.items()}
        pred[new] = {y: {"mass": m} for y, m in inn.items()}
        for y, d in succ[new].items():
            pred[y][new] = d
        for y, d in pred[new].items():
            succ[y][new] = d
        for labels in self._labels:
            labels.append(labels[a] if labels[a] is not None else labels[b])
        if self._members is not None:
            ma, mb = self._members[a], self._members[b]
            self._members.append(ma + mb)
            self._members[a] = self._members[b] = None
        self._children[new] = (a, b)
        key = self._key
        k_new = min(key[a], key[b])
        key.append(k_new)
        first, second = (a, b) if a < b else (b, a)
        merge = Merge(first, second, new, link, size)
        self.merges.append(merge)
        heap = self._heap
        for y in out.keys() | inn.keys():
            k_y = key[y]
            pair = (k_new, k_y) if k_new < k_y else (k_y, k_new)
            heapq.heappush(heap, (self._linkage(new, y), pair[0], pair[1], new, y))
        return merge

    def steps(self, *, psi=None, n_clusters=None):
        """Generate the merges of Algorithm 1 one by one, contracting as it goes.

        Stops when the best admissible pair has linkage > ``psi``, when ``n_clusters``
        clusters remain, or when no admissible connected pair is left (with neither
        argument, the full hierarchy of each connected component is built). Between two
        merges, :attr:`cluster_graph`, :meth:`members` and :meth:`partition` show the
        current state; the loop may be resumed later with other stopping arguments.

        Yields
        ------
        Merge
        """
        psi, n_clusters = _check_stop(psi, n_clusters, required=False)
        while True:
            entry = self._next_pair(psi, n_clusters)
            if entry is None:
                return
            yield self._merge(entry)

    def run(self, *, psi=None, n_clusters=None):
        """Merge until the stopping rule of :meth:`steps` holds; return the partition."""
        psi, n_clusters = _check_stop(psi, n_clusters, required=False)
        next_pair, merge = self._next_pair, self._merge
        entry = next_pair(psi, n_clusters)
        while entry is not None:
            merge(entry)
            entry = next_pair(psi, n_clusters)
        return self.partition()

    # -- results -----------------------------------------------------------------------
    def members(self, cluster):
        """The nodes of cluster id ``cluster`` (any id created so far), as a frozenset."""
        if not (0 <= cluster < self.n + len(self.merges)):
            raise ValueError(f"no cluster with id {cluster!r}")
        out, stack, children = [], [cluster], self._children
        while stack:
            c = stack.pop()
            if c < self.n:
                out.append(self.leaves[c])
            else:
                stack.extend(children[c])
        return frozenset(out)

    def clusters(self):
        """Ids of the current clusters, ordered by their first node in canonical order."""
        return sorted(self._node, key=self._key.__getitem__)

    def partition(self):
        """The current partition: a list of frozensets, ordered by first canonical node."""
        return [self.members(c) for c in self.clusters()]

    def linkage_matrix(self, *, complete=True):
        """The merge history as a SciPy linkage matrix.

        Row k is ``[first, second, height, size]`` (float64) and creates cluster id
        ``n + k``. ``height = linkage - lower bound`` (:math:`2 - \\hat N_{cut}` for N̂cut,
        :math:`M` for M), so heights are non-negative as
        :func:`scipy.cluster.hierarchy.dendrogram` requires. With ``complete=True`` the
        clusters still separate at the end (stopped by ψ or k, disconnected, or kept apart
        by constraints) are joined in canonical order at height ``inf``, giving the
        ``n - 1`` rows SciPy needs; see :func:`ogahc_nx.draw.draw_dendrogram`.
        """
        lower = LOWER_BOUND[self.criterion]
        rows = [[m.first, m.second, m.linkage - lower, m.size] for m in self.merges]
        if complete and self.n > 1:
            roots = self.clusters()
            nxt = self.n + len(self.merges)
            current, size = roots[0], self._node[roots[0]]["size"]
            for r in roots[1:]:
                size += self._node[r]["size"]
                rows.append([min(current, r), max(current, r), math.inf, size])
                current, nxt = nxt, nxt + 1
        return np.array(rows, dtype=np.float64).reshape(-1, 4)


def agglomerative_clustering(
    G, *, criterion="ncut", weights=None, psi=None, n_clusters=None, constraints=None
):
    r"""Constrained agglomerative clustering of a sample transition graph (Algorithm 1).

    Starting from singletons, repeatedly merge the admissible pair of clusters connected
    in G (an edge in either direction) with minimal linkage, until the minimal linkage
    exceeds ``psi`` or ``n_clusters`` clusters remain (or no admissible pair is left).

    Parameters
    ----------
    G : networkx.DiGraph
        A sample transition graph.
    criterion : {"ncut", "m"}, default "ncut"
        ``"ncut"``: :math:`-\hat N_{cut}`; ``"m"``: Mannor's M (see :func:`ogahc_nx.linkage`).
    weights : {"uniform", "on_policy", "off_policy"}, mapping or None
        ``None``: uniform for M, off-policy for N̂cut (the paper's pairing).
    psi : float, optional
        Threshold ψ: a pair merges while its linkage is :math:`\le \psi`.
    n_clusters : int, optional
        Stop at this many clusters. Exactly one of ``psi`` and ``n_clusters`` is required.
    constraints : callable, PartitionConstraint or list of them, optional
        Extra admissibility rules (see :class:`Agglomeration`).

    Returns
    -------
    list of frozenset
        The clusters, ordered by their first node in canonical order. Each is weakly
        connected in G (without constraints, also each weakly connected component ends
        up in whole clusters).

    Raises
    ------
    ValueError
        Unknown criterion or weights, bad counts in G, both or neither of
        ``psi``/``n_clusters``, ``psi`` NaN, ``n_clusters`` < 1.

    See Also
    --------
    Agglomeration : the same algorithm step by step, with the merge history and
        SciPy linkage matrix.

    Examples
    --------
    Two rooms {0, 1, 2} and {3, 4, 5} joined by a door between states 2 and 3
    (the rooms' linkage is -0.5):

    >>> import ogahc_nx as ox
    >>> rooms = [(0, 1, 2), (3, 4, 5)]
    >>> moves = [(u, v, v) for r in rooms for u in r for v in r if u != v]
    >>> G = ox.transition_graph(moves + [(2, 3, 3), (3, 2, 2)])
    >>> P = ox.agglomerative_clustering(G, psi=-0.6)
    >>> P
    [frozenset({0, 1, 2}), frozenset({3, 4, 5})]
    >>> ox.bottlenecks(G, P)
    {(0, 1): {2, 3}}
    >>> ox.agglomerative_clustering(G, psi=-0.5)
    [frozenset({0, 1, 2, 3, 4, 5})]
    """
    psi, n_clusters = _check_stop(psi, n_clusters, required=True)
    agg = Agglomeration(G, criterion=criterion, weights=weights, constraints=constraints)
    return agg.run(psi=psi, n_clusters=n_clusters)


def _check_stop(psi, n_clusters, *, required):
    if required and (psi is None) == (n_clusters is None):
        raise ValueError(
            "give exactly one of psi (linkage threshold) and n_clusters (number of clusters); "
            f"got psi={psi!r}, n_clusters={n_clusters!r}"
        )
    if psi is not None:
        if isinstance(psi, bool) or not isinstance(psi, Real):
            raise TypeError(f"psi must be a real number, got {psi!r}")
        if math.isnan(psi):
            raise ValueError("psi must not be NaN")
        psi = float(psi)
    if n_clusters is not None:
        if isinstance(n_clusters, bool) or not isinstance(n_clusters, Integral):
            raise TypeError(f"n_clusters must be an int, got {n_clusters!r}")
        if n_clusters < 1:
            raise ValueError(f"n_clusters must be >= 1, got {n_clusters}")
        n_clusters = int(n_clusters)
    return psi, n_clusters


def _split_constraints(constraints):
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
