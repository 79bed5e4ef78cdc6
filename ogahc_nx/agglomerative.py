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
import math
import warnings
from numbers import Integral
import networkx as nx
import numpy as np
from networkx.utils import not_implemented_for

from ._counts import TransitionCounts, counts_of
from ._engine import resolve_engine
from ._gc import gc_paused
from ._python_engine import PythonEngine
from ._exact_sums import exact_row_sums, sum_repeated_edges
from .constraints import split_constraints
from .merge_tree import Merge, roots
from .linkages import LOWER_BOUND
from .errors import ParameterError
from .validation import (AUTO_PSI, check_arguments, check_scheme, check_stop, check_transition_graph,
                         default_psi, skip_nested_checks)
from .partitions import canonical_order
from .weights import edge_weight_arrays, resolve_weights, weighted_edges

__all__ = ["Agglomeration", "Merge", "agglomerative_clustering"]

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
        A snapshot of the current clusters (node attributes ``size``, ``volume``) and the
        connectivity mass between them (edge attribute ``mass`` = :math:`c(A, B)`).
    merges : list of Merge
        The merges performed so far.
    n_clusters_ : int
        The number of clusters now (``n`` before the first merge). Named with a
        trailing underscore, as scikit-learn names fitted quantities, to keep it apart
        from the ``n_clusters=`` stopping rule; ``n_clusters`` is a deprecated alias.
    engine_ : {"python", "numba"} or None
        The engine that runs the contraction (see :meth:`run`), None before the first
        :meth:`run` or :meth:`steps`.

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
            model = counts_of(G) if isinstance(self.weights, str) else None
            if model is not None:  # counted at ingestion: no read-out of G's dicts
                self._setup_arrays(model.states, *model.weight_arrays(self.weights), criterion,
                                   constraints)
            elif isinstance(self.weights, str):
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
        check_arguments("Agglomeration", criterion=criterion)
        self = cls.__new__(cls)
        self.weights = resolve_weights(criterion, weights)
        if not isinstance(self.weights, str):
            raise TypeError(f"from_transitions takes a weight scheme name, got {type(weights).__name__}")
        model = TransitionCounts.from_array(transitions)
        with gc_paused():
            self._setup_arrays(model.states, *model.weight_arrays(self.weights), criterion, constraints)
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
        self._engine = None  # the engine (PythonEngine or the kernel), made by the first run
        self._merge_list = []  # the merges as Merge tuples, read from the engine when asked

    @property
    def engine_(self):
        """The engine that runs this agglomeration: ``"python"``, ``"numba"`` or None (not yet)."""
        if self._engine is None:
            return None
        return "python" if isinstance(self._engine, PythonEngine) else "numba"

    def _merge_arrays(self):
        """``(first, second, linkage, size)`` of the merges so far, as arrays."""
        if self._engine is None:
            return (np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros(0),
                    np.zeros(0, dtype=np.int64))
        ids, values, sizes = self._engine.merges()
        return ids[:, 0].copy(), ids[:, 1].copy(), values.copy(), sizes.copy()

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
        if self._engine is None:
            return np.zeros((0, 2))
        return np.array(self._engine.merge_masses(), dtype=np.float64).reshape(-1, 2)

    @property
    def merges(self):
        """The merges performed so far, as a list of :class:`Merge`."""
        if self._engine is not None and len(self._merge_list) < self._engine.n_merges:
            with gc_paused():
                self._merge_list.extend(self._engine.merge_tuples(len(self._merge_list)))
        return self._merge_list

    @property
    def n_clusters_(self):
        """The number of clusters now (``n`` before the first merge)."""
        return self.n if self._engine is None else self._engine.n_clusters

    def _start(self, engine):
        """The engine for ``engine``: made on the first run/steps, then kept.

        A run of the compiled engine can be continued by the Python engine (its state is
        handed over); the other way round is an error, since the kernel cannot take over
        a cluster graph in progress.
        """
        engine = resolve_engine(engine, predicates=bool(self._predicates), n_states=self.n)
        if self._engine is None:
            labels = [[c.labels.get(v) for v in self.leaves] for c in self._structured]
            if engine == "numba":
                from ._kernel import Kernel

                table = np.array([[-1 if x is None else x for x in row] for row in labels],
                                 dtype=np.int64).reshape(len(labels), self.n)
                self._engine = Kernel(self.n, *self._edges, self.criterion, table)
            else:
                self._engine = PythonEngine(self.n, *self._edges, self.criterion, labels,
                                            self._predicates, self.leaves)
        elif engine != self.engine_:
            if engine == "numba":
                raise ValueError(
                    "this Agglomeration has run with the Python engine (steps() or "
                    "engine='python'), and the compiled engine cannot take over a run in "
                    "progress: start a new Agglomeration for engine='numba'")
            self._engine = PythonEngine.from_engine(self._engine, self.merges)
        return self.engine_

    @property
    def n_clusters(self):
        """Deprecated alias of :attr:`n_clusters_` (the live count), removed in 0.3."""
        warnings.warn("Agglomeration.n_clusters is deprecated and will be removed in 0.3; "
                      "use Agglomeration.n_clusters_", DeprecationWarning, stacklevel=2)
        return self.n_clusters_


    def steps(self, *, psi=None, n_clusters=None):
        """Generate the merges of Algorithm 1 one by one, contracting as it goes.

        Stops when the best admissible pair has linkage > ``psi``, when ``n_clusters``
        clusters remain, or when no admissible connected pair is left (with neither
        argument, the full hierarchy of each connected component is built). Between two
        merges, :attr:`cluster_graph`, :meth:`members` and :meth:`partition` show the
        current state; the loop may be resumed later with other stopping arguments.
        A fresh agglomeration steps with the Python engine; one that has run already
        steps with the engine it ran with.

        Yields
        ------
        Merge
        """
        psi, n_clusters = check_stop(psi, n_clusters, required=False)
        if self._engine is None:
            self._start("python")
        while self._engine.step(psi, n_clusters):
            yield self.merges[-1]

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
        give the same merges, bit for bit. A run of the compiled engine can be continued
        with ``engine="python"`` (the state is handed over); continuing a Python run with
        ``engine="numba"`` raises ``ValueError``.
        """
        psi, n_clusters = check_stop(psi, n_clusters, required=False)
        if psi == AUTO_PSI:
            from .stopping import choose_stop

            self.run(engine=engine)
            self.stop_ = choose_stop(self)
            return self._partition_of_merges(self.stop_.kept)
        if self._engine is not None and engine == "auto":
            engine = self.engine_
        self._start(engine)
        self._engine.run(psi, n_clusters)
        return self.partition()

    # -- results -----------------------------------------------------------------------
    def members(self, cluster):
        """The nodes of cluster id ``cluster`` (any id created so far), as a frozenset."""
        merges = self.merges
        if not (0 <= cluster < self.n + len(merges)):
            raise ValueError(f"no cluster with id {cluster!r}")
        out, stack, n = [], [cluster], self.n
        while stack:
            c = stack.pop()
            if c < n:
                out.append(self.leaves[c])
            else:
                m = merges[c - n]
                stack.append(m.first)
                stack.append(m.second)
        return frozenset(out)

    def _slots(self):
        """``(slots, sizes, volumes, ids)`` of the current clusters, ordered by key."""
        if self._engine is None:
            every = list(range(self.n))
            return every, [1] * self.n, self._edges[3].tolist(), every
        alive, size, volume, key, sid = self._engine.slots()
        slots = np.flatnonzero(alive)
        slots = slots[np.argsort(key[slots], kind="stable")]
        return slots.tolist(), size[slots].tolist(), volume[slots].tolist(), sid[slots].tolist()

    def clusters(self):
        """Ids of the current clusters, ordered by their first node in canonical order."""
        return self._slots()[3]

    def partition(self):
        """The current partition: a list of frozensets, ordered by first canonical node."""
        if self.n == 0:
            return []
        if self._engine is None:
            return [frozenset([v]) for v in self.leaves]
        leaf = self._engine.leaf_clusters()
        order = np.argsort(leaf, kind="stable")
        ids = leaf[order]
        starts = np.flatnonzero(np.r_[True, ids[1:] != ids[:-1]]).tolist() + [self.n]
        firsts = order[starts[:-1]].tolist()  # each cluster's first node in canonical order
        with gc_paused():  # millions of new objects: no collections while they are made
            members = list(map(self.leaves.__getitem__, order.tolist()))
            groups = sorted(zip(firsts, starts[:-1], starts[1:]))
            return [frozenset(members[i:j]) for _, i, j in groups]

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
        slots, sizes, volumes, ids = self._slots()
        sid = dict(zip(slots, ids))
        I, J, W = self._engine.masses()
        succ = {}
        for i, j, m in zip(I.tolist(), J.tolist(), W.tolist()):
            succ.setdefault(i, []).append((j, m))
        H = nx.DiGraph()
        H.add_nodes_from((c, {"size": z, "volume": v}) for c, z, v in zip(ids, sizes, volumes))
        H.add_edges_from((sid[u], sid[v], {"mass": m}) for u in slots
                         for v, m in succ.get(u, ()))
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
            _, sizes, _, ids = self._slots()
            nxt = self.n + len(self.merges)
            current, size = ids[0], sizes[0]
            for r, z in zip(ids[1:], sizes[1:]):
                size += z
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
    check_arguments("agglomerative_clustering", refine=refine)
    check_arguments("Agglomeration", criterion=criterion)
    if weights is None or isinstance(weights, str):  # (a mapping is data, checked with G)
        check_scheme(weights)
    if refine and criterion != "ncut":
        raise ParameterError(f"refine=True needs criterion='ncut', got criterion={criterion!r}",
                             ("refine", "criterion"))
    return _cluster(G, criterion, weights, psi, n_clusters, constraints, engine, refine)


@skip_nested_checks
def _cluster(G, criterion, weights, psi, n_clusters, constraints, engine, refine):
    """agglomerative_clustering on checked arguments (the calls below do not check them again)."""
    agg = Agglomeration(G, criterion=criterion, weights=weights, constraints=constraints)
    partition = agg.run(psi=psi, n_clusters=n_clusters, engine=engine)
    if refine:
        from .refinement import refine_partition

        partition = refine_partition(G, partition, constraints=constraints, weights=weights,
                                     criterion=criterion)
    return partition
