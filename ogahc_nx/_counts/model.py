r"""The count model: a sample transition graph's counts as sorted arrays.

A :class:`TransitionCounts` holds what the clustering reads out of a sample transition
graph, once: the states in canonical order, the distinct observed triples
:math:`(s, a, s')` as rank arrays sorted by ``(s, s', a)`` with their counts
:math:`N(s, a, s')`, :math:`N(s, a)` for each triple, and the adjacency as CSR in both
directions. The ``nx.DiGraph`` stays the public model; a graph built by
:func:`ogahc_nx.transition_graph` or :func:`ogahc_nx.read_transitions` carries its count
model in NetworkX's per-graph cache (``G.__networkx_cache__``, cleared by every NetworkX
mutator and by :func:`ogahc_nx.add_transitions`), so clustering it does not read the
counts out of its dicts of dicts again (:func:`counts_of`).

:meth:`TransitionCounts.weight_arrays` is the array form of the three weight schemes of
:mod:`ogahc_nx.weights` (formed by the same floating-point operations: an off-policy weight
of an edge taken by at most two actions is ``n1 / N(s, a1) + n2 / N(s, a2)``, with more
actions the exactly rounded :func:`math.fsum`, as
:func:`ogahc_nx.weights.off_policy_weight`), so the weights are bit for bit those of the
graph path (``tests/test_counts.py`` checks it on random logs).
"""
import math

import numpy as np

from ..partitions import canonical_order
from ..validation import WEIGHT_SCHEMES
from .counting import integer_columns, ranks, run_starts

__all__ = ["TransitionCounts", "counts_of", "attach", "off_policy_arrays"]

# Above this, a key (s, s', a) of ranks would overflow int64: a lexicographic sort instead.
_KEY_LIMIT = 2**62

#: The key of the count model in ``G.__networkx_cache__``.
CACHE_KEY = "ogahc_nx.counts"


class TransitionCounts:
    r"""The counts of a sample transition graph as arrays (states in canonical order).

    Build one with :meth:`from_array` (an integer transitions array) or
    :meth:`from_coded` (coded triples and their decoders, as the file readers count them).

    Attributes
    ----------
    states : list
        The states in canonical order; state ``states[i]`` has rank ``i``.
    actions : list
        The actions by id.
    S, T, A : numpy.ndarray of int64
        One row per distinct observed triple, sorted by ``(S, T, A)``: tail rank, head
        rank, action id.
    C : numpy.ndarray of int64
        :math:`N(s, a, s')` of each row.

    Examples
    --------
    >>> import numpy as np
    >>> from ogahc_nx._counts import TransitionCounts
    >>> m = TransitionCounts.from_array(np.array([[5, 0, 7], [5, 1, 7], [7, 0, 5], [5, 0, 7]]))
    >>> m.states, m.S.tolist(), m.T.tolist(), m.A.tolist(), m.C.tolist()
    ([5, 7], [0, 0, 1], [1, 1, 0], [0, 1, 0], [2, 1, 1])
    >>> I, J, W = m.weight_arrays("off_policy")
    >>> I.tolist(), J.tolist(), W.tolist()
    ([0, 1], [1, 0], [2.0, 1.0])
    >>> m.out_csr()[0].tolist(), m.in_csr()[0].tolist()
    ([0, 1, 2], [0, 1, 2])
    """

    def __init__(self, states, actions, S, T, A, C):
        self.states, self.actions = states, actions
        self.S, self.T, self.A, self.C = S, T, A, C
        self.n_states = len(states)
        self.n_transitions = int(C.sum())
        self._edge_start = run_starts(S * max(self.n_states, 1) + T) if (
            self.n_states ** 2 < _KEY_LIMIT) else _pair_starts(S, T)
        self.n_edges = len(self._edge_start)

    # -- construction --------------------------------------------------------------------
    @classmethod
    def from_array(cls, transitions):
        """The count model of an integer ``(n, 3)`` or ``(n, 4)`` transitions array.

        States and actions are the array's integers (so the canonical order is numeric):
        ranks first (dense values need no sort), then one sort of one key
        ``(s, s', a)`` counts the triples and groups them by edge at once.
        """
        arr = np.asarray(transitions)
        if arr.dtype == object or not np.issubdtype(arr.dtype, np.integer):
            raise TypeError(
                f"the array path needs an integer (n, 3) or (n, 4) array, got dtype {arr.dtype}; "
                "build a graph with transition_graph for other states"
            )
        cols = integer_columns(arr)
        if cols is None:  # unsigned values beyond int64
            raise TypeError("the array path needs states and actions that fit in int64; "
                            "build a graph with transition_graph for larger ones")
        s, a, t = (np.asarray(cols[:, j], dtype=np.int64) for j in range(3))
        states, si, ti = ranks(s, t)
        actions, ai = ranks(a)
        S, T, A, C = _count_ranked(si, ti, ai, len(states), len(actions))
        return cls(states.tolist(), actions.tolist(), S, T, A, C)

    @classmethod
    def from_coded(cls, triples, counts, *, decode_state=None, decode_action=None):
        """The count model of sorted distinct coded triples ``(k, 3)`` and their counts.

        ``decode_state`` / ``decode_action`` turn an int64 array of codes into the list of
        the states / actions they stand for (a one-to-one coding, as the file readers'
        coders); by default the codes are the values.
        """
        dec_s = np.ndarray.tolist if decode_state is None else decode_state
        dec_a = np.ndarray.tolist if decode_action is None else decode_action
        triples = np.asarray(triples, dtype=np.int64).reshape(-1, 3)
        codes, inverse = np.unique(np.concatenate([triples[:, 0], triples[:, 2]]), return_inverse=True)
        values = dec_s(codes)
        states = canonical_order(values)
        if states == values:
            rank = np.arange(len(codes))
        else:
            position = dict(zip(states, range(len(states))))
            rank = np.fromiter(map(position.__getitem__, values), dtype=np.int64, count=len(codes))
        inverse = rank[inverse.reshape(-1)]
        k = len(triples)
        a_codes, ai = np.unique(triples[:, 1], return_inverse=True)
        S, T, A, C = _count_ranked(inverse[:k], inverse[k:], ai.reshape(-1), len(states),
                                   len(a_codes), np.asarray(counts, dtype=np.int64))
        return cls(states, dec_a(a_codes), S, T, A, C)

    @classmethod
    def from_ranked(cls, states, actions, S, T, A, C):
        """The count model of triples given as ranks (``S``, ``T`` into ``states``, ``A``
        into ``actions``, both in canonical order) with their counts ``C``, in any order;
        repeated triples are summed."""
        S, T, A, C = _count_ranked(np.asarray(S, dtype=np.int64), np.asarray(T, dtype=np.int64),
                                   np.asarray(A, dtype=np.int64), len(states), len(actions),
                                   np.asarray(C))
        return cls(states, actions, S, T, A, C)

    # -- derived arrays ------------------------------------------------------------------
    def node_action_counts(self):
        """:math:`N(s, a)` of each row's ``(S, A)`` (float64, exact below 2**53)."""
        n_a = max(len(self.actions), 1)
        if self.n_states * n_a <= max(1 << 24, 4 * len(self.S)):
            key = self.S * n_a + self.A
            n_sa = np.bincount(key, weights=self.C, minlength=self.n_states * n_a)
            return n_sa[key]
        uniq, inverse = np.unique(self.S * n_a + self.A, return_inverse=True)
        return np.bincount(inverse.reshape(-1), weights=self.C, minlength=len(uniq))[inverse.reshape(-1)]

    def edges(self):
        """``(I, J)``: the distinct edges ``(s, s')`` as ranks, sorted."""
        return self.S[self._edge_start], self.T[self._edge_start]

    def out_csr(self):
        """``(indptr, heads)``: the successors of each state (ranks), CSR, sorted."""
        I, J = self.edges()
        return np.searchsorted(I, np.arange(self.n_states + 1)), J

    def in_csr(self):
        """``(indptr, tails)``: the predecessors of each state (ranks), CSR, sorted."""
        I, J = self.edges()
        order = np.lexsort((I, J))
        return np.searchsorted(J[order], np.arange(self.n_states + 1)), I[order]

    def weight_arrays(self, scheme="off_policy"):
        """``(I, J, W)``: the weighted edges of :func:`ogahc_nx.weights.weighted_edges`.

        Edges sorted by ``(s, s')`` as ranks into :attr:`states`, self-loops included.
        """
        if scheme not in WEIGHT_SCHEMES:
            raise ValueError(f"unknown weight scheme {scheme!r}; expected one of {WEIGHT_SCHEMES}")
        I, J = self.edges()
        starts = self._edge_start
        if scheme == "uniform":
            W = np.ones(len(starts))
        elif scheme == "on_policy":
            W = np.add.reduceat(self.C, starts).astype(np.float64) if len(starts) else np.zeros(0)
        else:
            W = off_policy_arrays(self.C, self.node_action_counts(), starts)
        return I.astype(np.int64), J.astype(np.int64), W

    def fingerprint(self):
        """``(states, edges)``: what :func:`counts_of` compares with a graph."""
        return self.n_states, self.n_edges


def off_policy_arrays(n, N, starts):
    r"""Off-policy weights of edges as an array: the one array form of the off-policy scheme.

    ``n`` holds :math:`N(s, a, s')` of each (edge, action) row, ``N`` its :math:`N(s, a)`,
    and the rows of edge ``k`` are ``starts[k]`` up to the next start. The weight of an
    edge is :math:`\sum_a N(s, a, s') / N(s, a)` over its rows with a positive count,
    formed as :func:`ogahc_nx.weights.off_policy_weight` forms it: at most two terms added
    in order, more exactly rounded by :func:`math.fsum`. Used by :meth:`TransitionCounts.weight_arrays`
    and by the bulk read-out of a graph (:func:`ogahc_nx.weights.edge_weight_arrays`).

    Examples
    --------
    >>> import numpy as np
    >>> from ogahc_nx._counts.model import off_policy_arrays
    >>> off_policy_arrays(np.array([1., 3., 2.]), np.array([4., 4., 2.]), np.array([0, 2]))
    array([1., 1.])
    """
    n = np.asarray(n, dtype=np.float64)
    starts = np.asarray(starts, dtype=np.int64)
    terms = np.zeros(len(n))
    np.divide(n, N, out=terms, where=n > 0)  # off_policy_weight skips zero counts
    sizes = np.diff(starts, append=len(n))
    W = np.zeros(len(starts))
    some = np.flatnonzero(sizes)
    if len(some):
        W[some] = np.add.reduceat(terms, starts[some])  # (0.0 + t1) + t2 == t1 + t2
    for k in np.flatnonzero(sizes > 2).tolist():  # as off_policy_weight: exactly rounded
        W[k] = math.fsum(terms[starts[k]:starts[k] + sizes[k]].tolist())
    return W


def _count_ranked(si, ti, ai, n, n_a, weights=None):
    """Distinct ``(s, s', a)`` rank rows, sorted, and their counts (or summed ``weights``)."""
    n_a = max(n_a, 1)
    if n * n * n_a < _KEY_LIMIT:
        key = si * n
        key += ti
        key *= n_a
        key += ai
        if weights is None:
            key.sort()
            starts = run_starts(key)
            cnt = np.diff(starts, append=len(key))
        else:
            order = np.argsort(key, kind="stable")
            key = key[order]
            starts = run_starts(key)
            cnt = np.add.reduceat(weights[order], starts) if len(starts) else weights[:0]
        key = key[starts]
        A, key = key % n_a, key // n_a
        return key // n, key % n, A, cnt
    order = np.lexsort((ai, ti, si))
    si, ti, ai = si[order], ti[order], ai[order]
    new = np.r_[True, (si[1:] != si[:-1]) | (ti[1:] != ti[:-1]) | (ai[1:] != ai[:-1])]
    starts = np.flatnonzero(new)
    if weights is None:
        cnt = np.diff(starts, append=len(si))
    else:
        cnt = np.add.reduceat(weights[order], starts)
    return si[starts], ti[starts], ai[starts], cnt


def _pair_starts(S, T):
    if not len(S):
        return np.zeros(0, dtype=np.int64)
    return np.flatnonzero(np.r_[True, (S[1:] != S[:-1]) | (T[1:] != T[:-1])])


class _Pending:
    """A count model built on first use from counted triples (ingestion pays nothing).

    Pickled (or deep-copied) as the built model: the decoders may not pickle.
    """

    def __init__(self, triples, counts, decode_state, decode_action):
        self._args = (triples, counts, decode_state, decode_action)

    def build(self):
        triples, counts, dec_s, dec_a = self._args
        return TransitionCounts.from_coded(triples, counts, decode_state=dec_s, decode_action=dec_a)

    def __reduce__(self):
        model = self.build()
        return TransitionCounts, (model.states, model.actions, model.S, model.T, model.A, model.C)


def attach(G, triples, counts, *, decode_state=None, decode_action=None):
    """Attach to ``G`` the count model of the triples it was just filled with.

    ``triples`` / ``counts`` / the decoders as for :meth:`TransitionCounts.from_coded`;
    the model is built when :func:`counts_of` first asks for it.
    """
    cache = getattr(G, "__networkx_cache__", None)
    if cache is not None:
        cache[CACHE_KEY] = _Pending(triples, counts, decode_state, decode_action)


def counts_of(G):
    """The count model of ``G``'s ingestion (built now if not yet), or None.

    None as well when the graph no longer has the model's numbers of states and edges.
    NetworkX's mutators and :func:`ogahc_nx.add_transitions` drop the model; a caller
    that writes counts into the attribute dicts directly must call
    :func:`ogahc_nx.sample_graph.clear_cache` (as for NetworkX's own cache of backend
    conversions).

    Examples
    --------
    >>> import numpy as np
    >>> import ogahc_nx as ox
    >>> from ogahc_nx._counts import counts_of
    >>> G = ox.transition_graph(np.array([[0, 0, 1], [1, 0, 0]]))
    >>> counts_of(G).states
    [0, 1]
    >>> G.add_edge(1, 2, action_counts={0: 1})  # any change drops it
    >>> counts_of(G) is None
    True
    """
    cache = getattr(G, "__networkx_cache__", None)
    model = cache.get(CACHE_KEY) if cache else None
    if isinstance(model, _Pending):
        model = cache[CACHE_KEY] = model.build()
    if model is None or model.fingerprint() != (len(G), G.number_of_edges()):
        return None
    return model
