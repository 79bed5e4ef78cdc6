r"""The count model of a growing sample transition graph, updated batch by batch.

:class:`ogahc_nx.OGAHC` adds every batch of transitions to its ``nx.DiGraph`` (what users
see) and, for the compiled path, to a :class:`CountArrays` as well: integer ids for states
and actions in the order first seen, one row per observed :math:`(s, a, s')` with its
count :math:`N(s, a, s')`, and a dense table of :math:`N(s, a)`. Keeping the arrays in
step costs O(batch) per update; reading the same numbers out of the dicts of dicts would
cost a Python loop over all edges and actions at every update.

What the clustering reads is the one count model, :class:`~ogahc_nx._counts.TransitionCounts`
(states in canonical order, rows sorted by :math:`(s, s', a)`, CSR in both directions):
:meth:`CountArrays.model` forms it from the rows (one sort, kept until the next batch), and
:meth:`CountArrays.node_table` gives :math:`N(s, a)` in the model's state order. The arrays
hold exactly the graph's counts (as float64, exact below :math:`2^{53}`), so the weights
computed from them (:mod:`ogahc_nx._smooth_arrays`) are those of the graph path.
"""
import numpy as np

from ..partitions import canonical_order
from .model import TransitionCounts

__all__ = ["CountArrays", "MAX_TABLE_CELLS"]

#: Largest number of (state, action) cells of the dense N(s, a) table that OGAHC's compiled
#: path builds (2**26 cells: 512 MiB as float64; SMOOTH's deficits take as much again).
MAX_TABLE_CELLS = 2**26


class CountArrays:
    """Ids, :math:`N(s, a, s')` rows and the :math:`N(s, a)` table of a sample graph.

    Build one with :meth:`from_graph`; :meth:`add` adds a batch ``{(s, a, s'): n}`` (the
    counts :func:`ogahc_nx.sample_graph.count_transitions` returns). :meth:`matches`
    tells whether the arrays still describe a graph (same numbers of nodes, edges and
    transitions), so a caller can rebuild them after anything it did not see.

    Attributes
    ----------
    states : list
        The states by id (first seen first).
    actions : list
        The actions by id.
    s, a, t : numpy.ndarray of int64
        One row per observed triple: state id, action id, successor id.
    n : numpy.ndarray of float64
        :math:`N(s, a, s')` of each row.
    node : numpy.ndarray of float64, shape (n_states, n_actions)
        :math:`N(s, a)`.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> from ogahc_nx._counts import CountArrays
    >>> G = ox.transition_graph([(0, "r", 1), (0, "r", 1), (1, "l", 0)])
    >>> C = CountArrays.from_graph(G, 3)
    >>> C.states, C.actions, C.n.tolist(), C.node.tolist()
    ([0, 1], ['l', 'r'], [2.0, 1.0], [[0.0, 2.0], [1.0, 0.0]])
    >>> C.add({(1, "l", 2): 1})
    >>> C.states, C.t.tolist(), C.n_edges
    ([0, 1, 2], [1, 0, 2], 3)
    >>> m = C.model()  # the count model: canonical ranks, rows sorted by (s, s', a)
    >>> m.states, m.S.tolist(), m.T.tolist(), m.C.tolist()
    ([0, 1, 2], [0, 1, 1], [1, 0, 2], [2.0, 1.0, 1.0])
    """

    def __init__(self):
        self.states, self.state_id = [], {}
        self.actions, self.action_id = [], {}
        self._row = {}  # (sid, aid, tid) -> row
        self._edges = set()  # (sid, tid)
        self.s = self.a = self.t = np.zeros(0, dtype=np.int64)
        self.n = np.zeros(0)
        self.node = np.zeros((0, 0))
        self.n_transitions = 0
        self._rank = None
        self._model = None

    @classmethod
    def from_graph(cls, G, n_transitions):
        """The arrays of a sample transition graph with valid counts, or None.

        None if an edge has no positive count (such an edge has a weight but no row
        here). ``n_transitions`` is the number of transitions behind G's counts.
        """
        self = cls()
        self._ids(G._node)
        self.action_ids(canonical_order(G.graph.get("actions", ())))
        rows = {}
        for s, nbrs in G._succ.items():
            for t, d in nbrs.items():
                counts = d.get("action_counts")
                if not counts or not any(counts.values()):
                    return None
                for a, n in counts.items():
                    if n:
                        rows[(s, a, t)] = n
        self.add(rows, node_counts={s: d.get("action_counts", {}) for s, d in G._node.items()})
        self.n_transitions = n_transitions
        return self

    @property
    def n_edges(self):
        return len(self._edges)

    def matches(self, G, n_transitions):
        """True if these arrays hold the counts of ``G`` behind ``n_transitions`` transitions.

        Checked by sizes (states and transitions), which is enough for a graph that only
        grows by counted transitions, as OGAHC's does.
        """
        return len(self.states) == len(G) and self.n_transitions == n_transitions

    def _ids(self, states):
        before = len(self.states)
        out = _intern(states, self.state_id, self.states)
        if len(self.states) != before:
            self._rank = None
        return out

    def action_ids(self, actions):
        """Ids of ``actions`` (new ones get a column of zeros in :attr:`node`)."""
        out = _intern(actions, self.action_id, self.actions)
        self._grow_node()
        return out

    def _grow_node(self):
        rows, cols = self.node.shape
        if rows < len(self.states) or cols < len(self.actions):
            self._model = None
            node = np.zeros((len(self.states), len(self.actions)))
            node[:rows, :cols] = self.node
            self.node = node

    def add(self, counts, *, node_counts=None):
        """Add a batch ``{(s, a, s'): n}``; ``node_counts`` (``{s: {a: N(s, a)}}``) only
        when building from a graph whose node counts are given separately."""
        if not counts and node_counts is None:
            return
        self._model = None
        keys = list(counts)
        ss = self._ids(k[0] for k in keys)
        tt = self._ids(k[2] for k in keys)
        aa = self.action_ids(k[1] for k in keys)
        ns = np.fromiter(counts.values(), dtype=np.float64, count=len(keys))
        row, edges = self._row, self._edges
        new, old, old_n = [], [], []
        for i, key in enumerate(zip(ss, aa, tt)):
            r = row.get(key)
            if r is None:
                row[key] = len(self.s) + len(new)
                new.append(i)
                edges.add((key[0], key[2]))
            else:
                old.append(r)
                old_n.append(ns[i])
        if old:
            np.add.at(self.n, np.array(old), np.array(old_n))
        if new:
            new = np.array(new)
            self.s = np.concatenate([self.s, np.array(ss)[new]])
            self.a = np.concatenate([self.a, np.array(aa)[new]])
            self.t = np.concatenate([self.t, np.array(tt)[new]])
            self.n = np.concatenate([self.n, ns[new]])
        self._grow_node()
        if node_counts is None:
            if keys:
                np.add.at(self.node, (np.array(ss), np.array(aa)), ns)
        else:
            for x, d in node_counts.items():
                i = self.state_id[x]
                for a, n in d.items():
                    self.node[i, self.action_ids([a])[0]] = n
        self.n_transitions += sum(counts.values())

    def rank(self):
        """Canonical rank of every state id (:func:`ogahc_nx.partitions.canonical_order`)."""
        if self._rank is None or len(self._rank) != len(self.states):
            order = canonical_order(self.states)
            rank = np.empty(len(order), dtype=np.int64)
            rank[[self.state_id[x] for x in order]] = np.arange(len(order))
            self._rank, self._order = rank, order
        return self._rank

    def order(self):
        """The states in canonical order (rank 0 first)."""
        self.rank()
        return self._order

    def model(self):
        """The counts as the count model (:class:`~ogahc_nx._counts.TransitionCounts`).

        States and actions in canonical order (:meth:`order`), the rows sorted by
        ``(s, s', a)`` of their ranks; formed by one sort of the rows and kept until the
        next batch.
        """
        return self._model_and_table()[0]

    def node_table(self):
        """:math:`N(s, a)` in the model's order: states and actions as canonical ranks."""
        return self._model_and_table()[1]

    def _model_and_table(self):
        if self._model is None:
            rank, (a_rank, actions) = self.rank(), self._action_ranks()
            model = TransitionCounts.from_ranked(self.order(), actions, rank[self.s],
                                                 rank[self.t], a_rank[self.a], self.n)
            by_rank = np.empty(len(rank), dtype=np.int64)
            by_rank[rank] = np.arange(len(rank))
            by_a_rank = np.empty(len(a_rank), dtype=np.int64)
            by_a_rank[a_rank] = np.arange(len(a_rank))
            self._model = model, self.node[np.ix_(by_rank, by_a_rank)]
        return self._model

    def _action_ranks(self):
        """``(rank of every action id, the actions in canonical order)``."""
        actions = canonical_order(self.actions)
        rank = np.empty(len(actions), dtype=np.int64)
        rank[[self.action_id[a] for a in actions]] = np.arange(len(actions))
        return rank, actions


def _intern(values, ids, items):
    """The id of each value (``ids[x]``), giving new values the next ids (appended to ``items``)."""
    out = []
    for x in values:
        i = ids.get(x)
        if i is None:
            i = ids[x] = len(items)
            items.append(x)
        out.append(i)
    return out
