r"""OGAHC — Online Graph-based Agglomerative Hierarchical Clustering (Algorithm 2).

Every update adds the new transitions to the sample transition graph G, smooths it
(:func:`ogahc_nx.smooth`), and re-clusters G' with Algorithm 1 under consistency
constraints: no cluster may contain nodes that an earlier update placed in two different
clusters. Because every partition obeys the constraints of the one before, the latest
partition carries all earlier constraints (two nodes separated once stay separated), so
one :class:`ogahc_nx.PartitionConstraint` of the previous partition is exactly
Algorithm 2's growing constraint set.

References
----------
.. [1] J. H. Metzen, "Online Skill Discovery using Graph-based Clustering", EWRL 2012,
   Section 3.4, Algorithm 2.
"""
import os
import time
from itertools import islice

import networkx as nx

from ._engine import (AUTO_SWITCH_SECONDS, KERNEL_MAX_STATES, kernels_load_without_compiling,
                      kernels_loaded, resolve_engine)
from .agglomerative import Agglomeration, agglomerative_clustering
from .constraints import PartitionConstraint
from .errors import ParameterError
from .history import StateIndex, UpdateRecord, check_history
from .persistence import (
    StateFileError,
    check_saved_partition,
    decode_value,
    encode_value,
    graph_from_json,
    graph_to_json,
    read_checked_json,
    write_json_atomic,
)
from .sample_graph import (
    add_counts,
    clear_cache,
    count_transitions,
    refuse_nan,
    transition_graph,
)
from .smoothing import resolve_neighbors, smoothed_weighted_edges
from .validation import AUTO_PSI, check_arguments, check_rho, check_stop, default_psi, skip_nested_checks
from .weights import resolve_weights

__all__ = ["OGAHC", "UpdateRecord", "offline_clustering", "ogahc_partitions"]

_FORMAT = "ogahc_nx.OGAHC/1"


class OGAHC:
    r"""The online clusterer of Algorithm 2.

    Parameters
    ----------
    criterion : {"ncut", "m"}, default "ncut"
    weights : scheme name or None
        ``None``: off-policy for N̂cut, uniform for M.
    psi : float or "auto", optional
        ψ: pairs merge while their linkage is :math:`\le \psi`. Default: the
        criterion's (:data:`ogahc_nx.validation.DEFAULT_PSI`), the paper's -0.075 for
        N̂cut and 50 for M. ``"auto"``: each update chooses its own stop by the
        door-ratio rule (:mod:`ogahc_nx.stopping`), within the consistency constraints
        (an earlier bottleneck is never merged away; a cluster splits further only where a
        level with doors is found); :attr:`stop_` holds the last choice.
    rho : float, default 1
        ρ of SMOOTH; 0 disables smoothing.
    neighbors : {"auto", "euclidean", "hops"} or callable, default "auto"
        Neighbours used by SMOOTH (see :func:`ogahc_nx.smooth`).
    actions : iterable, optional
        The full action set (actions never tried get pseudo counts too). Default: the
        actions seen so far.
    every : int, optional
        With :meth:`observe`: re-cluster after every ``every`` observed transitions.
    history : int or None, default None
        How many update records :attr:`history` keeps: None all of them, ``n`` the last
        ``n``, 0 none. A record costs one small integer per known state (its partition
        is built when read), so even unbounded histories stay small; bound it for very
        long runs.
    engine : {"auto", "python", "numba"}, default "auto"
        Who re-clusters (see :meth:`ogahc_nx.Agglomeration.run`). With the compiled
        kernel the clusterer also keeps the graph's counts as arrays (updated with each
        batch) and computes SMOOTH's neighbours and weights in compiled code, without a
        Python loop over the edges. Same partitions either way, bit for bit.
        ``"auto"`` uses the compiled kernels on graphs of 20,000 states and more, and on
        smaller ones when they are loaded in this process already, or once the Python
        engine's re-clusterings have taken ``ogahc_nx._engine.AUTO_SWITCH_SECONDS``
        (1 s) in all and the kernels load from Numba's cache without compiling. A long
        online run thus pays the load once (about 0.7 s), and a short one never; nothing
        is ever compiled for a small graph. :attr:`engine_` tells which engine ran last.

    Attributes
    ----------
    graph : networkx.DiGraph
        The sample transition graph with the real counts.
    partition : list of frozenset
        The latest partition (empty before the first update).
    history : list of UpdateRecord
        One record per update (the last ``history`` of them when bounded).
    engine_ : {"python", "numba"} or None
        The engine of the last update (None before the first).
    n_updates : int
        Updates made so far (also those whose records were dropped).
    n_transitions : int
        Transitions added to :attr:`graph` so far.

    Notes
    -----
    An :meth:`update` or :meth:`observe` that raises (a bad transition, a failing
    ``neighbors`` callable, an interrupt) leaves the clusterer exactly as it was: the
    batch is checked before anything changes, and counts added to the graph before the
    clustering failed are taken out again.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> rooms = [(0, 1, 2), (3, 4, 5)]
    >>> moves = [(u, v, v) for r in rooms for u in r for v in r if u != v]
    >>> moves += [(2, 3, 3), (3, 2, 2)]
    >>> clusterer = ox.OGAHC(psi=-0.6, rho=0)
    >>> clusterer.update(moves)
    [frozenset({0, 1, 2}), frozenset({3, 4, 5})]
    >>> clusterer.update(moves * 3)  # the rooms stay apart: consistency
    [frozenset({0, 1, 2}), frozenset({3, 4, 5})]
    >>> [r.n_transitions for r in clusterer.history]
    [14, 56]
    """

    def __init__(self, *, criterion="ncut", weights=None, psi=None, rho=1, neighbors="auto",
                 actions=None, every=None, history=None, engine="auto"):
        p = check_arguments("OGAHC", criterion=criterion, weights=weights, neighbors=neighbors,
                            every=every, history=history)
        resolve_engine(engine)
        self.psi = default_psi(criterion) if psi is None else psi  # psi and rho: their setters
        self.rho = rho
        self.criterion, self.weights, self.neighbors = criterion, weights, neighbors
        self.engine = engine
        self.actions = None if actions is None else list(actions)
        self.every = None if every is None else int(every)
        self.history_limit = p["history"]
        self.graph = _empty_graph(self.actions)
        self.partition = []
        self.history = []
        self.n_updates = 0
        self.n_transitions = 0
        self._index = StateIndex()  # the states of the history records, in order seen
        self._pending = []
        self._near, self._near_key = {}, None  # SMOOTH's neighbour lists (a cache)
        self._metric, self._metric_key = None, None  # what neighbors="auto" resolved to
        self._counts = None  # the graph's counts as arrays, for the compiled path
        self.stop_ = None  # with psi="auto": the last update's StopChoice
        self.engine_ = None
        self._python_seconds = 0.0  # re-clustering time of the Python engine under "auto"
        self._kernels_warm = None  # whether the kernels load without compiling (asked once)

    @property
    def psi(self):
        """ψ, checked on assignment (a real number, not NaN, or ``"auto"``)."""
        return self._psi

    @psi.setter
    def psi(self, value):
        if value is None:
            raise ParameterError(f"psi must be a real number or {AUTO_PSI!r}, not None", "psi")
        self._psi = check_stop(value, None, required=True)[0]

    @property
    def rho(self):
        """ρ of SMOOTH, checked on assignment (a finite number >= 0)."""
        return self._rho

    @rho.setter
    def rho(self, value):
        self._rho = check_rho(value)

    def __repr__(self):
        return (f"OGAHC(criterion={self.criterion!r}, psi={self.psi}, rho={self.rho}, "
                f"every={self.every}; {self.n_transitions} transitions, "
                f"{len(self.partition)} clusters, {self.n_updates} updates)")

    def update(self, transitions=()):
        """Add transitions (and any pending observations), smooth, re-cluster.

        Returns
        -------
        list of frozenset
            The new partition of all visited states.

        Raises
        ------
        ValueError, TypeError
            For a bad transition (wrong length, unhashable state, a state holding NaN, an
            array that is not integer); the clusterer is then unchanged.
        """
        start = time.perf_counter()
        batches = [count_transitions(self._pending), count_transitions(transitions)]
        n, undo = _add_counts_undoable(self.graph, batches)
        saved = self.partition, self._near, self._near_key, self._metric, self._metric_key
        try:
            self._advance_counts(batches, n)
            self._recluster(self.n_transitions + n)
        except BaseException:
            undo()
            self.partition, self._near, self._near_key, self._metric, self._metric_key = saved
            self._counts = None  # rebuilt from the graph when next needed
            raise
        self._pending = []
        self.n_transitions += n
        self._record(time.perf_counter() - start)
        return self.partition

    def _advance_counts(self, batches, n):
        """Add the batches to the count arrays too, if they were in step with the graph."""
        counts = self._counts
        if counts is None:
            return
        if counts.n_transitions != self.n_transitions:
            self._counts = None
            return
        for batch in batches:
            counts.add(batch)
        if not counts.matches(self.graph, self.n_transitions + n):
            self._counts = None

    def _neighbor_metric(self):
        """``resolve_neighbors(graph, neighbors)``, resolved again only for new states."""
        key = self.graph.number_of_nodes()
        if callable(self.neighbors) or key != self._metric_key:
            self._metric, self._metric_key = resolve_neighbors(self.graph, self.neighbors), key
        return self._metric

    @skip_nested_checks  # criterion, weights, rho, psi, neighbors: checked when they were set
    def _recluster(self, n_transitions):
        """Algorithm 1 on SMOOTH(G, rho) under the constraints of the last partition.

        ``n_transitions``: the transitions behind the graph's counts, this update's included.
        """
        if self.graph.number_of_nodes() == 0:
            self.partition = []
            return
        # The weights of SMOOTH(G, rho), computed without building G' (the same numbers as
        # smooth() followed by agglomerative_clustering(), bit for bit); the graph holds
        # only counts added by add_transitions, so they are valid. SMOOTH's neighbour
        # lists depend on the visited states (euclidean) or also on the edges (hops); the
        # graph only grows, so equal counts mean equal sets.
        metric = self._neighbor_metric()
        scheme = resolve_weights(self.criterion, self.weights)
        constraints = PartitionConstraint(self.partition) if self.partition else None
        start = time.perf_counter()
        engine = self._resolve_engine(self.graph.number_of_nodes())
        counts = self._count_arrays(n_transitions) if engine == "numba" else None
        if counts is None or metric != "hops":  # the compiled path finds hops itself
            key = (self.graph.number_of_nodes(),
                   None if metric == "euclidean" else self.graph.number_of_edges())
            if key != self._near_key or callable(metric):
                self._near, self._near_key = {}, key
        if counts is not None:  # the compiled path: counts, SMOOTH and weights as arrays
            from ._smooth_arrays import smoothed_edge_arrays

            leaves, I, J, W = smoothed_edge_arrays(
                self.graph, counts, self.rho, scheme, neighbors=metric, actions=self.actions,
                near_cache=self._near)
            agg = Agglomeration.from_edge_arrays(leaves, I, J, W, criterion=self.criterion,
                                                 constraints=constraints)
        else:
            edges = smoothed_weighted_edges(
                self.graph, self.rho, _node_counts(self.graph), scheme, neighbors=metric,
                actions=self.actions, near_cache=self._near)
            agg = Agglomeration.from_weighted_edges(
                self.graph, edges, criterion=self.criterion, constraints=constraints)
        self.partition = agg.run(psi=self.psi, engine=engine)
        self.stop_ = getattr(agg, "stop_", None)
        self.engine_ = engine
        if engine == "python":
            self._python_seconds += time.perf_counter() - start

    def _resolve_engine(self, n_states):
        """The engine of the next update: ``engine``, with ``"auto"``'s switch (class docstring)."""
        engine = resolve_engine(self.engine, n_states=n_states)
        if engine == "numba" or self.engine != "auto" or n_states > KERNEL_MAX_STATES:
            return engine
        if kernels_loaded():
            return "numba"
        if self._python_seconds >= AUTO_SWITCH_SECONDS:
            if self._kernels_warm is None:
                self._kernels_warm = kernels_load_without_compiling()
            if self._kernels_warm:
                return "numba"
        return engine

    def _count_arrays(self, n_transitions):
        """The count arrays of :attr:`graph` (built from it if not in step), or None.

        None also when the dense (state, action) tables would be too large (many
        actions): SMOOTH's weights then come from the graph, as with the Python engine.
        """
        from ._counts import MAX_TABLE_CELLS, CountArrays

        n_actions = len(self.graph.graph.get("actions", ())) + len(self.actions or ())
        if self.graph.number_of_nodes() * max(n_actions, 1) > MAX_TABLE_CELLS:
            self._counts = None
            return None
        if self._counts is None or not self._counts.matches(self.graph, n_transitions):
            self._counts = CountArrays.from_graph(self.graph, n_transitions)
        return self._counts

    def _record(self, seconds):
        self.n_updates += 1
        if self.history_limit == 0:
            return
        self._index.extend(self.graph)
        self.history.append(self._index.record(self.n_transitions, self.partition, seconds,
                                               self.history[-1] if self.history else None))
        if self.history_limit is not None and len(self.history) > self.history_limit:
            del self.history[:len(self.history) - self.history_limit]

    def observe(self, s, a, s_next):
        """Record one transition; re-cluster when ``every`` transitions are pending.

        Returns
        -------
        list of frozenset or None
            The new partition if this observation triggered an update, else None.

        Raises
        ------
        TypeError
            If a state or the action is not hashable; the clusterer is then unchanged
            (also when the update this observation triggers fails).
        ValueError
            If a state or the action is NaN or a tuple holding NaN.
        """
        try:
            hash((s, a, s_next))
        except TypeError:
            name, bad = next((n, x) for n, x in (("s", s), ("a", a), ("s_next", s_next))
                             if not _hashable(x))
            raise TypeError(f"observe: {name} must be hashable, got {bad!r}") from None
        refuse_nan(s, a, s_next, index=self.n_transitions + len(self._pending))
        self._pending.append((s, a, s_next))
        if self.every is not None and len(self._pending) >= self.every:
            try:
                return self.update()
            except BaseException:
                self._pending.pop()
                raise
        return None

    # -- saved state -------------------------------------------------------------------
    def save(self, path):
        """Save the full state (counts, parameters, partition, history, pending) as JSON.

        The write is atomic (temporary file, then rename). A callable ``neighbors`` cannot
        be saved; :meth:`load` then needs it again. The history is written compactly:
        the states once, then one base64 label array per record.
        """
        payload = {
            "params": {
                "criterion": self.criterion, "weights": self.weights, "psi": self.psi,
                "rho": self.rho, "every": self.every, "history": self.history_limit,
                "neighbors": None if callable(self.neighbors) else self.neighbors,
                "engine": self.engine,
                "actions": None if self.actions is None else [encode_value(a, what="action") for a in self.actions],
            },
            "graph": graph_to_json(self.graph),
            "n_transitions": self.n_transitions,
            "partition": [_encode_cluster(c) for c in self.partition],
            "n_updates": self.n_updates,
            "history": self._index.to_json(self.history, encode_value, _encode_cluster),
            "pending": [[encode_value(x, what="state") for x in t] for t in self._pending],
        }
        write_json_atomic(path, payload, kind=_FORMAT)

    @classmethod
    def load(cls, path, *, neighbors=None):
        """Load a clusterer saved by :meth:`save`; it continues exactly where it stopped.

        Raises
        ------
        StateFileError
            If the file is truncated, edited, or not an OGAHC state file, or its contents
            are inconsistent (a negative count, a partition or history record that does not
            cover exactly the states known then, a history that breaks the consistency
            constraints). The message starts with the file's path.
        """
        payload = read_checked_json(path, kind=_FORMAT)
        try:
            return cls._from_payload(payload, neighbors)
        except StateFileError as err:
            raise StateFileError(f"{os.fspath(path)}: {err}") from None
        except (KeyError, TypeError, ValueError, AttributeError) as err:
            raise StateFileError(f"{os.fspath(path)}: malformed OGAHC state "
                                 f"({type(err).__name__}: {err})") from None

    @classmethod
    def _from_payload(cls, payload, neighbors):
        p = payload["params"]
        if p["neighbors"] is None and neighbors is None:
            raise StateFileError("saved with a callable neighbors; pass neighbors= to load")
        actions = None if p["actions"] is None else [decode_value(a) for a in p["actions"]]
        self = cls(criterion=p["criterion"], weights=p["weights"], psi=p["psi"], rho=p["rho"],
                   neighbors=neighbors if neighbors is not None else p["neighbors"],
                   actions=actions, every=p["every"], history=p.get("history"),
                   engine=p.get("engine", "auto"))  # older state files have none
        self.graph = graph_from_json(payload["graph"])
        n = payload["n_transitions"]
        if isinstance(n, bool) or not isinstance(n, int) or n < 0:
            raise StateFileError(f"n_transitions is {n!r}, not a non-negative integer")
        self.n_transitions = n
        self.partition = [_decode_cluster(c) for c in payload["partition"]]
        check_saved_partition(self.partition, self.graph)
        history = payload["history"]
        if isinstance(history, list):  # the first format: every record's full partition
            self._index = StateIndex(self.graph)
            history = [[n, sec, len(part), part] for n, part, sec in history]
        else:
            self._index = StateIndex(decode_value(v) for v in history["states"])
            history = history["records"]
            if any(v not in self.graph for v in self._index.states):
                raise StateFileError("the saved history has a state that is not in the graph")
        self.history = self._index.records_from_json(history, _decode_cluster)
        self.n_updates = payload.get("n_updates", len(self.history))
        if isinstance(self.n_updates, bool) or not isinstance(self.n_updates, int):
            raise StateFileError(f"n_updates is {self.n_updates!r}, not an integer")
        if self.history_limit is not None and len(self.history) > self.history_limit:
            raise StateFileError(f"the history has {len(self.history)} records, more than its "
                                 f"limit history={self.history_limit}")
        check_history(self.history, self.partition, self.n_transitions, self.n_updates)
        self._pending = [_decode_transition(t) for t in payload["pending"]]
        return self


def ogahc_partitions(transitions, *, every, criterion="ncut", weights=None, psi=None, rho=1,
                     neighbors="auto", actions=None, history=None, engine="auto"):
    r"""Generate the partition of every OGAHC update (Algorithm 2), as a stream.

    The transitions are fed to one :class:`OGAHC` in chunks of ``every``; after each chunk
    (and after a last, shorter one) the clusterer re-clusters and the partition is
    yielded, like ``networkx.community.louvain_partitions``. The last partition is what
    ``OGAHC.update`` returns at the end; use the class directly to save state, observe
    one transition at a time or read the timings.

    Parameters
    ----------
    transitions : iterable of (s, a, s') or numpy array
        Consumed lazily, one chunk at a time (a generator of transitions works).
    every : int
        Transitions per update (the paper re-clusters every 500 steps).
    criterion, weights, psi, rho, neighbors, actions, history, engine :
        As for :class:`OGAHC`; ``psi`` defaults to the criterion's (the paper's
        ψ = -0.075 for N̂cut, 50 for M). The update records are not yielded: ``history``
        only bounds the memory they take in a long stream (``0`` keeps none).

    Yields
    ------
    list of frozenset
        The partition of all states visited so far, after each update.

    Raises
    ------
    ValueError
        For a bad parameter (before any transition is read).

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> rooms = [(0, 1, 2), (3, 4, 5)]
    >>> moves = [(u, v, v) for r in rooms for u in r for v in r if u != v]
    >>> moves += [(2, 3, 3), (3, 2, 2)]
    >>> for P in ox.ogahc_partitions(moves * 2, every=14, psi=-0.6, rho=0):
    ...     print([sorted(c) for c in P])
    [[0, 1, 2], [3, 4, 5]]
    [[0, 1, 2], [3, 4, 5]]

    References
    ----------
    .. [1] J. H. Metzen, "Online Skill Discovery using Graph-based Clustering",
       EWRL 2012, Algorithm 2.
    """
    every = check_arguments("ogahc_partitions", every=every)["every"]
    clusterer = OGAHC(criterion=criterion, weights=weights, psi=psi, rho=rho,
                      neighbors=neighbors, actions=actions, history=history, engine=engine)
    return _partitions(clusterer, transitions, every)


def _partitions(clusterer, transitions, every):
    if hasattr(transitions, "__len__") and hasattr(transitions, "__getitem__"):
        for i in range(0, len(transitions), every):
            yield clusterer.update(transitions[i:i + every])
        return
    it = iter(transitions)
    while True:
        chunk = list(islice(it, every))
        if not chunk:
            return
        yield clusterer.update(chunk)


def _decode_transition(t):
    if not (isinstance(t, list) and len(t) == 3):
        raise StateFileError(f"the pending observation {t!r} is not [s, a, s_next]")
    t = tuple(decode_value(x) for x in t)
    count_transitions([t])  # hashable
    return t


def _hashable(x):
    try:
        hash(x)
    except TypeError:
        return False
    return True


def _add_counts_undoable(G, batches):
    """Add each ``{(s, a, s'): n}`` batch to ``G`` in turn; return the total and an undo.

    The undo restores ``G`` exactly (node, edge and count order included): it subtracts
    the counts again and cuts each count dict back to its old length (new keys are
    appended last), so recording costs O(batch) lookups, not copies of the graph.
    """
    node, succ = G._node, G._succ
    actions = G.graph["actions"]
    was_empty = not node
    # The touched dicts and their lengths before, as two lists: a tuple per entry would
    # wake the garbage collector, which then walks the whole graph.
    new_nodes, new_edges, dicts, sizes = {}, set(), [], []
    new_action = was_empty
    for counts in [] if was_empty else batches:
        for s, a, t in counts:
            if not new_action and a not in actions:
                new_action = True
            if t not in node:
                new_nodes[t] = None
            if s not in node:
                new_nodes[s] = None
                continue
            attrs = node[s]
            d = attrs.get("action_counts")
            dicts.append(attrs if d is None else d)
            sizes.append(-1 if d is None else len(d))
            edge = succ[s].get(t)
            if edge is None:
                new_edges.add((s, t))
            else:
                d = edge.get("action_counts")
                dicts.append(edge if d is None else d)
                sizes.append(-1 if d is None else len(d))
    if new_action:  # the old set stays untouched for the undo
        G.graph["actions"] = set(actions)
    total = sum(add_counts(G, counts) for counts in batches if counts)

    def undo():
        G.graph["actions"] = actions
        if was_empty:
            for storage in (G._node, G._succ, G._pred):
                storage.clear()
            clear_cache(G)
            return
        for counts in batches:
            for (s, a, t), n in counts.items():
                if s not in new_nodes:
                    node[s]["action_counts"][a] -= n
                    if (s, t) not in new_edges:
                        succ[s][t]["action_counts"][a] -= n
        for d, size in zip(dicts, sizes):
            if size < 0:
                d.pop("action_counts", None)
            while len(d) > size >= 0:
                d.popitem()  # the keys added last
        for s, t in new_edges:
            if s not in new_nodes and t not in new_nodes:
                G.remove_edge(s, t)
        G.remove_nodes_from(new_nodes)
        clear_cache(G)

    return total, undo


def _node_counts(G):
    return {s: d.get("action_counts", {}) for s, d in G.nodes(data=True)}


def _empty_graph(actions):
    G = nx.DiGraph()
    G.graph["actions"] = set(actions or ())
    return G


def _encode_cluster(cluster):
    return sorted((encode_value(v, what="state") for v in cluster), key=repr)


def _decode_cluster(items):
    return frozenset(decode_value(v) for v in items)


def offline_clustering(transitions, m=None, *, psi=None, n_clusters=None, **kw):
    r"""The offline counterpart of OGAHC: cluster once, after ``m`` transitions, with all of them.

    This is essentially Mannor et al.'s approach (Section 4.2): no smoothing, no
    constraints, Algorithm 1 on the sample transition graph of the first ``m``
    transitions.

    Parameters
    ----------
    transitions : sequence of tuples or numpy array
    m : int, optional
        How many transitions to use (default: all).
    psi, n_clusters :
        Stopping rule as in :func:`ogahc_nx.agglomerative_clustering`; default the
        criterion's ψ (the paper's -0.075 for N̂cut, 50 for M).
    **kw :
        ``criterion``, ``weights``, ``constraints`` for the clustering.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> rooms = [(0, 1, 2), (3, 4, 5)]
    >>> moves = [(u, v, v) for r in rooms for u in r for v in r if u != v] + [(2, 3, 3), (3, 2, 2)]
    >>> ox.offline_clustering(moves, psi=-0.6)
    [frozenset({0, 1, 2}), frozenset({3, 4, 5})]
    """
    if check_arguments("offline_clustering", m=m)["m"] is not None:
        transitions = transitions[:m]
    if psi is None and n_clusters is None:
        psi = default_psi(kw.get("criterion", "ncut"))
    G = transition_graph(transitions)
    return agglomerative_clustering(G, psi=psi, n_clusters=n_clusters, **kw)

