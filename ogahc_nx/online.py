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
import time
from itertools import islice
from dataclasses import dataclass

import networkx as nx

from .agglomerative import Agglomeration, agglomerative_clustering
from .constraints import PartitionConstraint
from .persistence import (
    StateFileError,
    check_partition,
    decode_value,
    encode_value,
    graph_from_json,
    graph_to_json,
    read_checked_json,
    write_json_atomic,
)
from .sample_graph import add_transitions, transition_graph
from .smoothing import resolve_neighbors, smoothed_weighted_edges
from .validation import (
    PAPER_PSI,
    check_criterion,
    check_neighbors,
    check_positive_int,
    check_psi,
    check_rho,
    check_scheme,
)
from .weights import resolve_weights

__all__ = ["OGAHC", "UpdateRecord", "offline_clustering", "ogahc_partitions"]

_FORMAT = "ogahc_nx.OGAHC/1"


@dataclass(frozen=True)
class UpdateRecord:
    """One OGAHC update: transitions seen so far, the partition, and the seconds taken.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> c = ox.OGAHC(rho=0, psi=-0.5)
    >>> _ = c.update([(0, 0, 1), (1, 0, 0)])
    >>> record = c.history[0]
    >>> record.n_transitions, record.partition, record.n_clusters
    (2, [frozenset({0, 1})], 1)
    """

    n_transitions: int
    partition: list
    seconds: float

    @property
    def n_clusters(self):
        return len(self.partition)


class OGAHC:
    r"""The online clusterer of Algorithm 2.

    Parameters
    ----------
    criterion : {"ncut", "m"}, default "ncut"
    weights : scheme name or None
        ``None``: off-policy for N̂cut, uniform for M.
    psi : float, default -0.075
        ψ: pairs merge while their linkage is :math:`\le \psi`.
    rho : float, default 1
        ρ of SMOOTH; 0 disables smoothing.
    neighbors : {"auto", "euclidean", "hops"} or callable, default "auto"
        Neighbours used by SMOOTH (see :func:`ogahc_nx.smooth`).
    actions : iterable, optional
        The full action set (actions never tried get pseudo counts too). Default: the
        actions seen so far.
    every : int, optional
        With :meth:`observe`: re-cluster after every ``every`` observed transitions.

    Attributes
    ----------
    graph : networkx.DiGraph
        The sample transition graph with the real counts.
    partition : list of frozenset
        The latest partition (empty before the first update).
    history : list of UpdateRecord
        One record per update.
    n_transitions : int
        Transitions added to :attr:`graph` so far.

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

    def __init__(self, *, criterion="ncut", weights=None, psi=PAPER_PSI, rho=1, neighbors="auto",
                 actions=None, every=None):
        check_criterion(criterion)
        check_scheme(weights)
        if psi is None:
            raise ValueError("psi must be a real number, not None")
        self.psi = check_psi(psi)
        self.rho = check_rho(rho)
        check_neighbors(neighbors)
        check_positive_int(every, "every", allow_none=True)
        self.criterion, self.weights, self.neighbors = criterion, weights, neighbors
        self.actions = None if actions is None else list(actions)
        self.every = None if every is None else int(every)
        self.graph = _empty_graph(self.actions)
        self.partition = []
        self.history = []
        self.n_transitions = 0
        self._pending = []
        self._near, self._near_key = {}, None  # SMOOTH's neighbour lists (a cache)

    def __repr__(self):
        return (f"OGAHC(criterion={self.criterion!r}, psi={self.psi}, rho={self.rho}, "
                f"every={self.every}; {self.n_transitions} transitions, "
                f"{len(self.partition)} clusters, {len(self.history)} updates)")

    def update(self, transitions=()):
        """Add transitions (and any pending observations), smooth, re-cluster.

        Returns
        -------
        list of frozenset
            The new partition of all visited states.
        """
        start = time.perf_counter()
        pending, self._pending = self._pending, []
        self.n_transitions += add_transitions(self.graph, pending) if pending else 0
        self.n_transitions += add_transitions(self.graph, transitions)
        if self.graph.number_of_nodes() == 0:
            self.partition = []
        else:
            # The weights of SMOOTH(G, rho), computed without building G' (the same
            # numbers as smooth() followed by agglomerative_clustering(), bit for bit);
            # the graph holds only counts added by add_transitions, so they are valid.
            # SMOOTH's neighbour lists depend on the visited states (euclidean) or also on
            # the edges (hops); the graph only grows, so equal counts mean equal sets.
            metric = resolve_neighbors(self.graph, self.neighbors)
            key = (self.graph.number_of_nodes(),
                   None if metric == "euclidean" else self.graph.number_of_edges())
            if key != self._near_key or callable(metric):
                self._near, self._near_key = {}, key
            edges = smoothed_weighted_edges(
                self.graph, self.rho, _node_counts(self.graph),
                resolve_weights(self.criterion, self.weights), neighbors=self.neighbors,
                actions=self.actions, near_cache=self._near,
            )
            constraints = PartitionConstraint(self.partition) if self.partition else None
            agg = Agglomeration.from_weighted_edges(
                self.graph, edges, criterion=self.criterion, constraints=constraints)
            self.partition = agg.run(psi=self.psi)
        self.history.append(UpdateRecord(self.n_transitions, self.partition, time.perf_counter() - start))
        return self.partition

    def observe(self, s, a, s_next):
        """Record one transition; re-cluster when ``every`` transitions are pending.

        Returns
        -------
        list of frozenset or None
            The new partition if this observation triggered an update, else None.
        """
        self._pending.append((s, a, s_next))
        if self.every is not None and len(self._pending) >= self.every:
            return self.update()
        return None

    # -- saved state -------------------------------------------------------------------
    def save(self, path):
        """Save the full state (counts, parameters, partition, history, pending) as JSON.

        The write is atomic (temporary file, then rename). A callable ``neighbors`` cannot
        be saved; :meth:`load` then needs it again.
        """
        payload = {
            "params": {
                "criterion": self.criterion, "weights": self.weights, "psi": self.psi,
                "rho": self.rho, "every": self.every,
                "neighbors": None if callable(self.neighbors) else self.neighbors,
                "actions": None if self.actions is None else [encode_value(a, what="action") for a in self.actions],
            },
            "graph": graph_to_json(self.graph),
            "n_transitions": self.n_transitions,
            "partition": [_encode_cluster(c) for c in self.partition],
            "history": [[r.n_transitions, [_encode_cluster(c) for c in r.partition], r.seconds]
                        for r in self.history],
            "pending": [[encode_value(x, what="state") for x in t] for t in self._pending],
        }
        write_json_atomic(path, payload, kind=_FORMAT)

    @classmethod
    def load(cls, path, *, neighbors=None):
        """Load a clusterer saved by :meth:`save`; it continues exactly where it stopped.

        Raises
        ------
        StateFileError
            If the file is truncated, edited, or not an OGAHC state file.
        """
        payload = read_checked_json(path, kind=_FORMAT)
        try:
            p = payload["params"]
            if p["neighbors"] is None and neighbors is None:
                raise StateFileError(f"{path}: saved with a callable neighbors; pass neighbors= to load")
            actions = None if p["actions"] is None else [decode_value(a) for a in p["actions"]]
            self = cls(criterion=p["criterion"], weights=p["weights"], psi=p["psi"], rho=p["rho"],
                       neighbors=neighbors if neighbors is not None else p["neighbors"],
                       actions=actions, every=p["every"])
            self.graph = graph_from_json(payload["graph"])
            self.n_transitions = int(payload["n_transitions"])
            self.partition = [_decode_cluster(c) for c in payload["partition"]]
            check_partition(self.partition, self.graph)
            self.history = [UpdateRecord(int(n), [_decode_cluster(c) for c in part], float(sec))
                            for n, part, sec in payload["history"]]
            self._pending = [tuple(decode_value(x) for x in t) for t in payload["pending"]]
        except StateFileError:
            raise
        except (KeyError, TypeError, ValueError) as err:
            raise StateFileError(f"{path}: malformed OGAHC state ({type(err).__name__}: {err})") from None
        return self


def ogahc_partitions(transitions, *, every, criterion="ncut", weights=None, psi=PAPER_PSI, rho=1,
                     neighbors="auto", actions=None):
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
    criterion, weights, psi, rho, neighbors, actions :
        As for :class:`OGAHC`; ``psi`` defaults to the paper's ψ = -0.075.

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
    every = check_positive_int(every, "every")
    clusterer = OGAHC(criterion=criterion, weights=weights, psi=psi, rho=rho,
                      neighbors=neighbors, actions=actions)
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
        Stopping rule as in :func:`ogahc_nx.agglomerative_clustering`; default
        ``psi=-0.075``, the paper's value.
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
    if m is not None:
        check_positive_int(m, "m")
        transitions = transitions[:m]
    if psi is None and n_clusters is None:
        psi = PAPER_PSI
    G = transition_graph(transitions)
    return agglomerative_clustering(G, psi=psi, n_clusters=n_clusters, **kw)

