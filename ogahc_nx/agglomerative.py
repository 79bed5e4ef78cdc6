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

References
----------
.. [1] J. H. Metzen, "Online Skill Discovery using Graph-based Clustering", EWRL 2012,
   Section 3.3, Algorithm 1.
"""
import heapq
import math
import warnings
from numbers import Integral
import networkx as nx
import numpy as np
from networkx.utils import not_implemented_for

from ._engine import resolve_engine
from ._gc import gc_paused
from ._kernel_bridge import KernelBridge
from ._exact_sums import exact_row_sums, sum_repeated_edges
from .constraints import split_constraints
from .merge_tree import Merge, roots
from .linkages import LOWER_BOUND, m_linkage_value, ncut_linkage_value, ncut_linkage_values
from .errors import ParameterError
from .validation import AUTO_PSI, check_arguments, check_stop, check_transition_graph, default_psi
from .partitions import canonical_order
from .weights import edge_weight_arrays, resolve_weights, weighted_edges

__all__ = ["Agglomeration", "Merge", "agglomerative_clustering"]

class Agglomeration(KernelBridge):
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
        A snapshot of the current clusters (node attributes ``size``, ``volume``) and the
        connectivity mass between them (edge attribute ``mass`` = :math:`c(A, B)`).
    merges : list of Merge
        The merges performed so far.
    n_clusters_ : int
        The number of clusters now (``n`` before the first merge). Named with a
        trailing underscore, as scikit-learn names fitted quantities, to keep it apart
        from the ``n_clusters=`` stopping rule; ``n_clusters`` is a deprecated alias.

    References
    ----------
    .. [1] J. H. Metzen, "Online Skill Discovery using Graph-based Clustering",
       EWRL 2012, Algorithm 1.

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
        check_transition_graph(G)
        check_arguments("Agglomeration", criterion=criterion)
        self.weights = resolve_weights(criterion, weights)
        with gc_paused():
            if isinstance(self.weights, str):
                leaves = canonical_order(G)
                I, J, W = edge_weight_arrays(G, self.weights, dict(zip(leaves, range(len(leaves)))))
                self._setup_arrays(leaves, I, J, W, criterion, constraints)
            else:
                self._setup(canonical_order(G), weighted_edges(G, self.weights), criterion, constraints)

    @classmethod
    def from_weighted_edges(cls, nodes, edges, *, criterion="ncut", constraints=None):
        """Algorithm 1 on weights computed elsewhere.

        Parameters
        ----------
        nodes : iterable
            All nodes (isolated ones included).
        edges : iterable of (u, v, w)
            Directed edges with non-negative weights w(u, v); self-loops count towards
            :math:`c(A, V)` only. A repeated ``(u, v)`` is one edge whose weight is the
            sum of its repeats (exactly rounded, as :func:`math.fsum`): the result is
            that of the list with the repeats summed beforehand.
        criterion, constraints :
            As for :class:`Agglomeration`.

        Examples
        --------
        >>> import ogahc_nx as ox
        >>> edges = [("a", "b", 1.0), ("b", "a", 1.0), ("b", "c", 0.1), ("c", "c", 1.0)]
        >>> agg = ox.Agglomeration.from_weighted_edges("abc", edges)
        >>> [sorted(c) for c in agg.run(psi=-0.5)]
        [['a', 'b'], ['c']]
        """
        check_arguments("Agglomeration", criterion=criterion)
        self = cls.__new__(cls)
        self.weights = None
        with gc_paused():
            self._setup(canonical_order(set(nodes)), edges, criterion, constraints, check=True)
        return self

    @classmethod
    def from_edge_arrays(cls, leaves, I, J, W, *, criterion="ncut", constraints=None):
        """Algorithm 1 on weighted edges given as arrays of positions in ``leaves``.

        The array twin of :meth:`from_weighted_edges` (no tuple per edge): OGAHC's
        compiled path passes SMOOTH's weights this way.

        Parameters
        ----------
        leaves : list
            All nodes, in canonical order (:func:`ogahc_nx.partitions.canonical_order`).
        I, J : array of int
            Tail and head of each edge, as positions in ``leaves``.
        W : array of float
            Non-negative weights w(I, J); a repeated ``(I, J)`` is summed, as in
            :meth:`from_weighted_edges`.
        criterion, constraints :
            As for :class:`Agglomeration`.

        Examples
        --------
        >>> import numpy as np
        >>> import ogahc_nx as ox
        >>> agg = ox.Agglomeration.from_edge_arrays(
        ...     ["a", "b", "c"], np.array([0, 1, 1, 2]), np.array([1, 0, 2, 2]),
        ...     np.array([1.0, 1.0, 0.1, 1.0]))
        >>> [sorted(c) for c in agg.run(psi=-0.5)]
        [['a', 'b'], ['c']]
        """
        check_arguments("Agglomeration", criterion=criterion)
        leaves = list(leaves)
        I, J = np.asarray(I, dtype=np.int64), np.asarray(J, dtype=np.int64)
        W = np.asarray(W, dtype=np.float64)
        if not (I.ndim == J.ndim == W.ndim == 1 and len(I) == len(J) == len(W)):
            raise ValueError("I, J and W must be one-dimensional arrays of equal length")
        if len(I) and not (0 <= min(I.min(), J.min()) and max(I.max(), J.max()) < len(leaves)):
            raise ValueError(f"edge ends must be positions in leaves (0 to {len(leaves) - 1})")
        if not (np.isfinite(W).all() and (W >= 0).all()):
            raise ValueError("edge weights must be finite and non-negative")
        self = cls.__new__(cls)
        self.weights = None
        I, J, W = sum_repeated_edges(I, J, W, len(leaves))
        with gc_paused():
            self._setup_arrays(leaves, I, J, W, criterion, constraints)
        return self

    @classmethod
    def from_transitions(cls, transitions, *, criterion="ncut", weights=None, constraints=None):
        """Algorithm 1 on an integer transitions array, without building a graph.

        The path for large logs (10**6 states and more): the counts go from the array
        straight into the clustering as arrays, skipping the ``nx.DiGraph`` (whose
        dicts of dicts cost most of the time and memory at that size). The result is
        that of ``Agglomeration(transition_graph(transitions), ...)``, bit for bit.

        Parameters
        ----------
        transitions : numpy array of int, shape (n, 3) or (n, 4)
            Rows ``(s, a, s')`` (or ``(s, a, r, s')``) with integer states and actions.
        criterion, weights, constraints :
            As for :class:`Agglomeration`; ``weights`` is a scheme name or None.

        Examples
        --------
        >>> import numpy as np
        >>> import ogahc_nx as ox
        >>> rooms = [(0, 1, 2), (3, 4, 5)]
        >>> moves = [(u, v, v) for r in rooms for u in r for v in r if u != v]
        >>> T = np.array(moves + [(2, 3, 3), (3, 2, 2)])
        >>> ox.Agglomeration.from_transitions(T).run(psi=-0.6)
        [frozenset({0, 1, 2}), frozenset({3, 4, 5})]
        """
        from ._edge_arrays import weighted_edge_arrays

        check_arguments("Agglomeration", criterion=criterion)
        self = cls.__new__(cls)
        self.weights = resolve_weights(criterion, weights)
        if not isinstance(self.weights, str):
            raise TypeError(f"from_transitions takes a weight scheme name, got {type(weights).__name__}")
        states, I, J, W = weighted_edge_arrays(transitions, self.weights)
        with gc_paused():
            self._setup_arrays(states, I, J, W, criterion, constraints)
        return self

    def _setup(self, leaves, edges, criterion, constraints, check=False):
        index = dict(zip(leaves, range(len(leaves))))
        edges = edges if isinstance(edges, list) else list(edges)
        tails, heads, masses = zip(*edges) if edges else ((), (), ())
        rank = index.__getitem__
        try:
            I = np.fromiter(map(rank, tails), dtype=np.int64, count=len(tails))
            J = np.fromiter(map(rank, heads), dtype=np.int64, count=len(heads))
        except KeyError as err:
            raise ValueError(f"edge endpoint {err.args[0]!r} is not among the nodes") from None
        W = np.asarray(masses, dtype=np.float64)
        if check:  # edges from the caller (a graph's edges are unique, its weights checked)
            if not (np.isfinite(W).all() and (W >= 0).all()):
                raise ValueError("edge weights must be finite and non-negative")
            I, J, W = sum_repeated_edges(I, J, W, len(leaves))
        self._setup_arrays(leaves, I, J, W, criterion, constraints)

    def _setup_arrays(self, leaves, I, J, W, criterion, constraints):
        self.criterion = criterion
        self.leaves = leaves
        self.n = n = len(self.leaves)
        self._structured, self._predicates = split_constraints(constraints)
        # c(i, V) exactly rounded (math.fsum), as ogahc_nx.connectivity_mass sums it: the
        # same value whatever the order of G's edges, and exact ties between linkages
        # stay ties (a rounded running sum broke one the wrong way).
        volume = exact_row_sums(I, W, n)
        cross = I != J
        self._edges = (I[cross], J[cross], W[cross], volume)
        self._engine = None  # "python" or "numba", fixed by the first run or steps
        self._kernel = None
        self._alive = [True] * n
        self.n_clusters_ = n
        self._volume = volume.tolist()
        self._size = [1] * n
        self._stamp = [-1] * n
        self._sid = list(range(n))
        self._key = list(range(n))  # slot -> canonical rank of the cluster's first node
        self._labels = [[c.labels.get(v) for v in self.leaves] for c in self._structured]
        self._members = [[v] for v in self.leaves] if self._predicates else None
        self._children = {}
        self._merge_list = []
        self._merge_mass = []  # (c(first, second), c(second, first)) per merge

    def _merge_arrays(self):
        """``(first, second, linkage, size)`` of the merges so far, as arrays."""
        if self._engine == "numba" and len(self._merge_list) < self._kernel.n_merges:
            ids, values, sizes = self._kernel.merges()
            return ids[:, 0].copy(), ids[:, 1].copy(), values.copy(), sizes.copy()
        m = self._merge_list
        T = len(m)
        return (np.fromiter((x.first for x in m), dtype=np.int64, count=T),
                np.fromiter((x.second for x in m), dtype=np.int64, count=T),
                np.fromiter((x.linkage for x in m), dtype=np.float64, count=T),
                np.fromiter((x.size for x in m), dtype=np.int64, count=T))

    def merge_masses(self):
        r"""The connectivity masses across each merge, as a ``(k, 2)`` float64 array.

        Row t is :math:`c(A, B)` and :math:`c(B, A)` for merge t of clusters
        ``A = merges[t].first`` and ``B = merges[t].second``, taken from the cluster graph
        just before the contraction (0.0 for a direction without an edge). With the node
        volumes they give every dendrogram node's cut (:mod:`ogahc_nx.stopping` uses
        them for the automatic stop).

        Examples
        --------
        >>> import ogahc_nx as ox
        >>> agg = ox.Agglomeration(ox.transition_graph([(0, 0, 1), (1, 0, 0), (1, 1, 1)]))
        >>> agg.run(n_clusters=1)
        [frozenset({0, 1})]
        >>> agg.merge_masses()
        array([[1., 1.]])
        """
        if self._engine == "numba" and len(self._merge_mass) < self._kernel.n_merges:
            return self._kernel.merge_masses().copy()
        return np.array(self._merge_mass, dtype=np.float64).reshape(-1, 2)

    @property
    def merges(self):
        """The merges performed so far, as a list of :class:`Merge`."""
        if self._engine == "numba" and len(self._merge_list) < self._kernel.n_merges:
            self._materialise()
        return self._merge_list

    def _start(self, engine):
        """Fix the engine on the first run/steps; build that engine's state."""
        engine = resolve_engine(engine, predicates=bool(self._predicates), n_states=self.n)
        if self._engine is None:
            self._engine = engine
            if engine == "numba":
                from ._kernel import Kernel

                labels = np.array([[-1 if x is None else x for x in row] for row in self._labels],
                                  dtype=np.int64).reshape(len(self._labels), self.n)
                self._kernel = Kernel(self.n, *self._edges, self.criterion, labels)
            else:
                with gc_paused():
                    self._python_state()
        elif engine != self._engine and self._engine == "numba" and engine == "python":
            self._python_state_from_kernel()
        return self._engine

    def _python_state(self):
        # The cluster graph, as adjacency dicts of slots: succ[i][j] = c(i, j) and
        # pred[j][i] = c(i, j) (the layout of nx.DiGraph's storage, with the mass stored
        # directly instead of in an attribute dict; `cluster_graph` exports a DiGraph).
        # A merged cluster keeps the slot of the merged cluster with more neighbours, so
        # only the other one's edges move; `_sid` maps slots to the public SciPy-style
        # ids, and `_stamp` (the merge that last changed a slot) invalidates heap
        # entries lazily.
        I, J, W, volume = self._edges
        succ = [{} for _ in range(self.n)]
        pred = [{} for _ in range(self.n)]
        for i, j, wt in zip(I.tolist(), J.tolist(), W.tolist()):
            succ[i][j] = wt
            pred[j][i] = wt
        self._succ, self._pred = succ, pred
        self._heap = self._initial_heap(I, J, W, volume)
        # Entries with linkage above the running psi can never merge in this run; they
        # wait here instead of in the heap (dense smoothed graphs push many of them).
        self._parked, self._park_above = [], math.inf

    def _initial_heap(self, I, J, W, volume):
        """Heap entries of all connected pairs of singletons, linkages vectorised."""
        if not len(I):
            return []
        lo, hi = np.minimum(I, J), np.maximum(I, J)
        pair, inverse = np.unique(lo * self.n + hi, return_inverse=True)
        forward = I < J  # the edge goes lo -> hi
        c_lohi = np.bincount(inverse, weights=np.where(forward, W, 0.0), minlength=len(pair))
        c_hilo = np.bincount(inverse, weights=np.where(forward, 0.0, W), minlength=len(pair))
        a, b = pair // self.n, pair % self.n
        if self.criterion == "ncut":
            value = ncut_linkage_values(c_lohi, c_hilo, volume[a], volume[b])
        else:  # m_linkage_value(1, 1, ...) = 0: log(1) = 0 in the numerator
            value = np.zeros(len(pair))
        a, b = a.tolist(), b.tolist()
        heap = list(zip(value.tolist(), a, b, a, b, [-1] * len(a)))
        heapq.heapify(heap)
        return heap

    @property
    def n_clusters(self):
        """Deprecated alias of :attr:`n_clusters_` (the live count), removed in 0.3."""
        warnings.warn("Agglomeration.n_clusters is deprecated and will be removed in 0.3; "
                      "use Agglomeration.n_clusters_", DeprecationWarning, stacklevel=2)
        return self.n_clusters_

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
        heap, alive, stamp, pop = self._heap, self._alive, self._stamp, heapq.heappop
        constrained = bool(self._labels or self._predicates)
        if n_clusters is not None and self.n_clusters_ <= n_clusters:
            return None
        while heap:
            entry = heap[0]
            a, b, t = entry[3], entry[4], entry[5]
            if not (alive[a] and alive[b]) or stamp[a] > t or stamp[b] > t:
                pop(heap)
                continue
            if constrained and not self._admissible(a, b):
                pop(heap)  # permanent: the pair's clusters never change while it is valid
                continue
            if psi is not None and entry[0] > psi:
                return None
            return pop(heap)
        return None

    def _merge(self, entry):
        value, _, _, a, b, _ = entry
        succ, pred = self._succ, self._pred
        if len(succ[a]) + len(pred[a]) < len(succ[b]) + len(pred[b]):
            a, b = b, a  # a (more neighbours) absorbs b
        # Contract b into a: b's masses move over, and add up where both had an edge.
        out, inn = succ[a], pred[a]
        c_ab = out.pop(b, 0.0)
        c_ba = inn.pop(b, 0.0)
        for y, m in succ[b].items():
            if y != a:
                py = pred[y]
                del py[b]
                m += out.get(y, 0.0)
                out[y] = py[a] = m
        for y, m in pred[b].items():
            if y != a:
                sy = succ[y]
                del sy[b]
                m += inn.get(y, 0.0)
                inn[y] = sy[a] = m
        succ[b] = pred[b] = None
        self._alive[b] = False
        self.n_clusters_ -= 1
        size, volume, key, sid = self._size, self._volume, self._key, self._sid
        size[a] += size[b]
        volume[a] += volume[b]
        if key[b] < key[a]:
            key[a] = key[b]
        t = len(self._merge_list)
        self._stamp[a] = t
        for labels in self._labels:
            if labels[a] is None:
                labels[a] = labels[b]
        if self._members is not None:
            self._members[a].extend(self._members[b])
            self._members[b] = None
        new = self.n + t
        sa, sb = sid[a], sid[b]
        self._children[new] = (sa, sb)
        merge = Merge(min(sa, sb), max(sa, sb), new, value, size[a])
        self._merge_list.append(merge)
        self._merge_mass.append((c_ab, c_ba) if sa < sb else (c_ba, c_ab))
        sid[a] = new
        # Only pairs touching the merged cluster get new linkage values.
        heap, push = self._heap, heapq.heappush
        size_a, vol_a, k_a = size[a], volume[a], key[a]
        ncut = self.criterion == "ncut"
        inn_get = inn.get
        above, park = self._park_above, self._parked.append
        for y, c_ay in out.items():
            c_ya = inn_get(y, 0.0)
            if ncut:
                v = ncut_linkage_value(c_ay, c_ya, vol_a, volume[y])
            else:
                v = m_linkage_value(size_a, size[y], c_ay, c_ya)
            k_y = key[y]
            entry = (v, k_a, k_y, a, y, t) if k_a < k_y else (v, k_y, k_a, a, y, t)
            park(entry) if v > above else push(heap, entry)
        for y, c_ya in inn.items():
            if y in out:
                continue
            if ncut:  # c(a, y) = 0
                v = ncut_linkage_value(0.0, c_ya, vol_a, volume[y])
            else:
                v = m_linkage_value(size_a, size[y], 0.0, c_ya)
            k_y = key[y]
            entry = (v, k_a, k_y, a, y, t) if k_a < k_y else (v, k_y, k_a, a, y, t)
            park(entry) if v > above else push(heap, entry)
        return merge

    def _set_threshold(self, psi):
        """Park entries above ``psi`` from now on; re-admit parked ones it no longer excludes."""
        above = math.inf if psi is None else psi
        if above > self._park_above and self._parked:
            self._heap.extend(self._parked)
            heapq.heapify(self._heap)
            self._parked = []
        self._park_above = above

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
        psi, n_clusters = check_stop(psi, n_clusters, required=False)
        self._start("python")
        self._set_threshold(psi)
        while True:
            entry = self._next_pair(psi, n_clusters)
            if entry is None:
                return
            yield self._merge(entry)

    def run(self, *, psi=None, n_clusters=None, engine="auto"):
        """Merge until the stopping rule of :meth:`steps` holds; return the partition.

        ``psi="auto"`` chooses the stop itself (the door-ratio rule of
        :mod:`ogahc_nx.stopping`): it builds the whole hierarchy (so :attr:`merges`,
        :meth:`linkage_matrix` and :func:`ogahc_nx.draw.draw_profile` show every level),
        records the choice and its reasons in :attr:`stop_` (a
        :class:`~ogahc_nx.stopping.StopChoice`) and returns the partition at the chosen
        levels (each top-level cluster at its own level); :meth:`partition` itself shows
        the top of the hierarchy.

        ``engine``: ``"python"`` (this class's loop, the reference), ``"numba"`` (the
        compiled kernel of the ``fast`` extra; structured constraints only, no
        predicates) or ``"auto"`` (Numba when installed, no predicate is given and the graph
        has at least ``ogahc_nx._engine.AUTO_KERNEL_MIN_STATES`` = 20,000 states, below which
        loading the compiled kernel costs more than it saves; once an agglomeration has
        started with one engine, ``"auto"`` keeps it). Both engines
        give the same merges, bit for bit. :meth:`steps` is Python only; it continues a
        run of the kernel where it stopped.
        """
        psi, n_clusters = check_stop(psi, n_clusters, required=False)
        if psi == AUTO_PSI:
            from .stopping import choose_stop

            self.run(engine=engine)
            self.stop_ = choose_stop(self)
            return self._partition_of_merges(self.stop_.kept)
        if self._engine is not None and engine == "auto":
            engine = self._engine
        if self._start(engine) == "numba":
            self._kernel.run(psi, n_clusters)
            self._sync_from_kernel()
            return self.partition()
        self._set_threshold(psi)
        next_pair, merge = self._next_pair, self._merge
        entry = next_pair(psi, n_clusters)
        while entry is not None:
            merge(entry)
            entry = next_pair(psi, n_clusters)
        return self.partition()

    # -- results -----------------------------------------------------------------------
    def members(self, cluster):
        """The nodes of cluster id ``cluster`` (any id created so far), as a frozenset."""
        if not (0 <= cluster < self.n + len(self.merges)):  # (builds the kernel's merges)
            raise ValueError(f"no cluster with id {cluster!r}")
        out, stack, children = [], [cluster], self._children
        while stack:
            c = stack.pop()
            if c < self.n:
                out.append(self.leaves[c])
            else:
                stack.extend(children[c])
        return frozenset(out)

    def _slots(self):
        alive = self._alive
        return sorted((c for c in range(self.n) if alive[c]), key=self._key.__getitem__)

    def clusters(self):
        """Ids of the current clusters, ordered by their first node in canonical order."""
        return [self._sid[c] for c in self._slots()]

    def partition(self):
        """The current partition: a list of frozensets, ordered by first canonical node."""
        if self._engine == "numba":
            return self._partition_from_kernel()
        return [self.members(c) for c in self.clusters()]

    def partition_at(self, n_merges):
        """The partition after the first ``n_merges`` merges (a level of the hierarchy).

        Parameters
        ----------
        n_merges : int
            0 (all singletons) to ``len(merges)`` (the current partition).

        Returns
        -------
        list of frozenset
            Ordered by first node in canonical order, as :meth:`partition`.

        Examples
        --------
        >>> import ogahc_nx as ox
        >>> agg = ox.Agglomeration(ox.transition_graph([(0, 0, 1), (1, 0, 2), (2, 0, 1)]))
        >>> agg.run()
        [frozenset({0, 1, 2})]
        >>> agg.partition_at(1)
        [frozenset({0}), frozenset({1, 2})]
        """
        T = len(self._merge_arrays()[0])
        if isinstance(n_merges, bool) or not isinstance(n_merges, Integral) or not (
                0 <= n_merges <= T):
            raise ParameterError(f"n_merges must be an int from 0 to {T}, got {n_merges!r}", "n_merges")
        return self._partition_of_merges(np.arange(T) < n_merges)

    def _partition_of_merges(self, keep):
        """The partition made by the merges where the boolean array ``keep`` is True.

        ``keep`` must be closed under ancestry downwards (a kept merge's children are
        kept merges or leaves), as a prefix of the merges or the stop of
        :func:`ogahc_nx.stopping.choose_stop` is.
        """
        first, second, _, _ = self._merge_arrays()
        n, T = self.n, len(first)
        parent = np.arange(n + T)
        kept = np.flatnonzero(keep)
        parent[first[kept]] = parent[second[kept]] = n + kept
        label = roots(parent)[:n]
        order = np.argsort(label, kind="stable")  # leaves are in canonical order
        ids = label[order]
        starts = np.flatnonzero(np.r_[True, ids[1:] != ids[:-1]]).tolist() + [n]
        groups = sorted((order[i], i, j) for i, j in zip(starts[:-1], starts[1:])) if n else []
        members = [self.leaves[i] for i in order.tolist()]
        return [frozenset(members[i:j]) for _, i, j in groups]

    @property
    def cluster_graph(self):
        """The current cluster graph, as a new :class:`networkx.DiGraph`.

        Nodes are the current cluster ids with attributes ``size`` (:math:`|A|`) and
        ``volume`` (:math:`c(A, V)`); an edge ``(A, B)`` carries ``mass`` =
        :math:`c(A, B)`. A snapshot: later merges do not change it.
        """
        if self._engine is None:
            self._start("python")
        if self._engine == "numba":
            I, J, W = self._kernel.masses()
            succ = [{} for _ in range(self.n)]
            for i, j, m in zip(I.tolist(), J.tolist(), W.tolist()):
                succ[i][j] = m
        else:
            succ = self._succ
        sid = self._sid
        H = nx.DiGraph()
        H.add_nodes_from(
            (sid[c], {"size": self._size[c], "volume": self._volume[c]}) for c in self._slots()
        )
        H.add_edges_from(
            (sid[u], sid[v], {"mass": m}) for u in self._slots() for v, m in succ[u].items()
        )
        return H

    def linkage_matrix(self, *, complete=True):
        """The merge history as a SciPy linkage matrix.

        Row k is ``[first, second, height, size]`` (float64) and creates cluster id
        ``n + k``. ``height = linkage - lower bound`` (:math:`2 - \\hat N_{cut}` for N̂cut,
        :math:`M` for M), so heights are non-negative as
        :func:`scipy.cluster.hierarchy.dendrogram` requires. With ``complete=True`` the
        clusters still separate at the end (stopped by ψ or k, disconnected, or kept apart
        by constraints) are joined in canonical order at height ``inf``, giving the
        ``n - 1`` rows SciPy needs (replace ``inf`` by a finite height before drawing, as
        :func:`ogahc_nx.draw.draw_dendrogram` does).
        """
        lower = LOWER_BOUND[self.criterion]
        rows = [[m.first, m.second, m.linkage - lower, m.size] for m in self.merges]
        if complete and self.n > 1:
            slots = self._slots()
            nxt = self.n + len(self.merges)
            current, size = self._sid[slots[0]], self._size[slots[0]]
            for c in slots[1:]:
                r = self._sid[c]
                size += self._size[c]
                rows.append([min(current, r), max(current, r), math.inf, size])
                current, nxt = nxt, nxt + 1
        return np.array(rows, dtype=np.float64).reshape(-1, 4)


@not_implemented_for("undirected")
@not_implemented_for("multigraph")
def agglomerative_clustering(
    G, *, criterion="ncut", weights=None, psi=None, n_clusters=None, constraints=None,
    engine="auto", refine=False,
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
    psi : float or "auto", optional
        Threshold ψ: a pair merges while its linkage is :math:`\le \psi`. ``"auto"``
        chooses where to stop from the graph itself, whatever its size (the door-ratio
        rule of :mod:`ogahc_nx.stopping`: a level is taken where the cuts between its
        clusters are much thinner than the cuts inside them; one cluster per connected
        component where there is no such level). :meth:`Agglomeration.run` with
        ``psi="auto"`` also says why (``Agglomeration.stop_``).
    n_clusters : int, optional
        Stop at this many clusters. Give at most one of ``psi`` and ``n_clusters``; with
        neither, the threshold of the criterion (:data:`ogahc_nx.validation.DEFAULT_PSI`):
        the paper's :math:`\psi = -0.075` for N̂cut, :math:`\psi_M = 50` for M, whose
        scale differs (as ``ogahc-nx``).
    constraints : callable, PartitionConstraint or list of them, optional
        Extra admissibility rules (see :class:`Agglomeration`).
    engine : {"auto", "python", "numba"}, default "auto"
        Who runs the contraction loop (see :meth:`Agglomeration.run`): the compiled
        kernel (``pip install 'ogahc_nx[fast]'``) or the Python reference; the results
        are the same, bit for bit. ``"auto"``: Numba when installed, no predicate
        constraint is given and ``G`` has at least 20,000 states.
    refine : bool, default False
        Afterwards, move states across cluster boundaries while that lowers the k-way
        N̂cut (:func:`ogahc_nx.refine_partition`; the same constraints hold). Repairs
        states that the greedy merges put on the wrong side of a bottleneck, e.g. where
        merges tie on symmetric graphs. N̂cut criterion only.

    Returns
    -------
    list of frozenset
        The clusters, ordered by their first node in canonical order. Each is weakly
        connected in G (without constraints, also each weakly connected component ends
        up in whole clusters).

    Raises
    ------
    ValueError
        Unknown criterion, weights or engine, bad counts in G, both or neither of
        ``psi``/``n_clusters``, ``psi`` NaN, ``n_clusters`` < 1, ``engine="numba"``
        with a predicate constraint.
    ImportError
        ``engine="numba"`` without Numba installed.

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
    >>> ox.agglomerative_clustering(G, psi="auto")  # the door is thin: it stops there
    [frozenset({0, 1, 2}), frozenset({3, 4, 5})]
    """
    if psi is None and n_clusters is None:
        psi = default_psi(criterion)  # -0.075 for N̂cut, 50 for M (validation.DEFAULT_PSI)
    psi, n_clusters = check_stop(psi, n_clusters, required=True)
    check_arguments("agglomerative_clustering", refine=refine)  # criterion: Agglomeration's
    if refine and criterion != "ncut":
        raise ParameterError(f"refine=True needs criterion='ncut', got criterion={criterion!r}",
                             ("refine", "criterion"))
    agg = Agglomeration(G, criterion=criterion, weights=weights, constraints=constraints)
    partition = agg.run(psi=psi, n_clusters=n_clusters, engine=engine)
    if refine:
        from .refinement import refine_partition

        partition = refine_partition(G, partition, constraints=constraints, weights=weights,
                                     criterion=criterion)
    return partition
