r"""The Python engine of Algorithm 1: the contraction loop on a cluster graph of dicts.

The readable reference of the two engines (the compiled one is
:mod:`ogahc_nx._numba_engine`); both have the methods :class:`ogahc_nx.Agglomeration`
asks for (:data:`ogahc_nx._engine.ENGINE_METHODS`), and give the same merges bit for bit.

The cluster graph is kept as adjacency dicts of slots: ``succ[i][j] = c(i, j)`` and
``pred[j][i] = c(i, j)`` (the layout of ``nx.DiGraph``'s storage, with the mass stored
directly instead of in an attribute dict). A merged cluster keeps the slot of the merged
cluster with more neighbours, so only the other one's edges move; ``sid`` maps slots to
the public SciPy-style ids, and ``stamp`` (the merge that last changed a slot)
invalidates heap entries lazily. Candidate pairs wait in a heap of
``(linkage, min key, max key, slot, slot, stamp)``; ties are broken by the keys (the
canonical rank of each cluster's first node).
"""
import heapq
import math

import numpy as np

from ._gc import gc_paused
from .linkages import m_linkage_value, ncut_linkage_value, ncut_linkage_values
from .merge_tree import Merge, roots

__all__ = ["PythonEngine"]


class PythonEngine:
    """Algorithm 1's state and loop in Python (see the module docstring).

    Parameters
    ----------
    n : int
        Number of singletons.
    I, J, W, volume : ndarray
        Edges between distinct singletons (no ``(i, j)`` twice) and :math:`c(i, V)`.
    criterion : {"ncut", "m"}
    labels : list of lists
        Structured constraints: per constraint, the earlier cluster of each singleton
        (None: none).
    predicates : list of callables, optional
        The paper's predicate constraints ``c(p1, p2) -> bool`` on frozensets of ``leaves``.
    leaves : list, optional
        The nodes, needed with predicates.
    """

    def __init__(self, n, I, J, W, volume, criterion, labels, predicates=(), leaves=None):
        self.n, self.criterion = n, criterion
        self.labels = [list(row) for row in labels]
        self.predicates = list(predicates)
        self.members = [[v] for v in leaves] if self.predicates else None
        self.alive = [True] * n
        self._n_clusters = n
        self.volume = volume.tolist()
        self.size = [1] * n
        self.stamp = [-1] * n
        self.sid = list(range(n))
        self.key = list(range(n))  # slot -> canonical rank of the cluster's first node
        self.merge_list = []
        self.merge_mass = []  # (c(first, second), c(second, first)) per merge
        with gc_paused():
            succ = [{} for _ in range(n)]
            pred = [{} for _ in range(n)]
            for i, j, wt in zip(I.tolist(), J.tolist(), W.tolist()):
                succ[i][j] = wt
                pred[j][i] = wt
            self.succ, self.pred = succ, pred
            self.heap = self._initial_heap(I, J, W, volume)
        # Entries with linkage above the running psi can never merge in this run; they
        # wait here instead of in the heap (dense smoothed graphs push many of them).
        self.parked, self.park_above = [], math.inf

    @classmethod
    def from_engine(cls, other, merge_list):
        """Continue another engine's run (its state read through the common methods).

        The masses are the other engine's (the same numbers); every current pair gets a
        heap entry computed from them, as the pair's valid entry was. The other engine
        has no predicate constraints (the kernel takes none).
        """
        self = cls.__new__(cls)
        self.n, self.criterion = other.n, other.criterion
        alive, size, volume, key, sid = other.slots()
        self.alive, self.size, self.volume = alive.tolist(), size.tolist(), volume.tolist()
        self.key, self.sid = key.tolist(), sid.tolist()
        self._n_clusters = other.n_clusters
        self.labels = [[None if x < 0 else x for x in row] for row in np.asarray(other.labels).tolist()]
        self.predicates, self.members = [], None
        self.merge_list = list(merge_list)
        self.merge_mass = [tuple(m) for m in other.merge_masses().tolist()]
        self.stamp = other.stamps().tolist()
        I, J, W = other.masses()
        succ = [{} if a else None for a in self.alive]
        pred = [{} if a else None for a in self.alive]
        for i, j, wt in zip(I.tolist(), J.tolist(), W.tolist()):
            succ[i][j] = wt
            pred[j][i] = wt
        self.succ, self.pred = succ, pred
        size, volume, key, stamp = self.size, self.volume, self.key, self.stamp
        heap = []
        for a, out in enumerate(succ):
            if out is None:
                continue
            inn = pred[a]
            for y in set(out) | set(inn):
                if key[a] < key[y]:
                    c_ay, c_ya = out.get(y, 0.0), inn.get(y, 0.0)
                    if self.criterion == "ncut":
                        v = ncut_linkage_value(c_ay, c_ya, volume[a], volume[y])
                    else:
                        v = m_linkage_value(size[a], size[y], c_ay, c_ya)
                    heap.append((v, key[a], key[y], a, y, max(stamp[a], stamp[y])))
        heapq.heapify(heap)
        self.heap, self.parked, self.park_above = heap, [], math.inf
        return self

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

    # -- the loop --------------------------------------------------------------------
    def _admissible(self, a, b):
        for labels in self.labels:
            la, lb = labels[a], labels[b]
            if la is not None and lb is not None and la != lb:
                return False
        if self.predicates:
            p1, p2 = frozenset(self.members[a]), frozenset(self.members[b])
            return all(pred(p1, p2) for pred in self.predicates)
        return True

    def _next_pair(self, psi, n_clusters):
        """Pop stale/inadmissible entries; return the best admissible entry or None."""
        heap, alive, stamp, pop = self.heap, self.alive, self.stamp, heapq.heappop
        constrained = bool(self.labels or self.predicates)
        if n_clusters is not None and self._n_clusters <= n_clusters:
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
        succ, pred = self.succ, self.pred
        if len(succ[a]) + len(pred[a]) < len(succ[b]) + len(pred[b]):
            a, b = b, a  # a (more neighbours) absorbs b
        # Contract b into a: b's masses move over, and add up where both had an edge.
        out, inn = succ[a], pred[a]
        c_ab = out.pop(b, 0.0)
        c_ba = inn.pop(b, 0.0)
        _move_edges(succ[b], pred, out, a, b)
        _move_edges(pred[b], succ, inn, a, b)
        succ[b] = pred[b] = None
        self.alive[b] = False
        self._n_clusters -= 1
        size, volume, key, sid = self.size, self.volume, self.key, self.sid
        size[a] += size[b]
        volume[a] += volume[b]
        if key[b] < key[a]:
            key[a] = key[b]
        t = len(self.merge_list)
        self.stamp[a] = t
        for labels in self.labels:
            if labels[a] is None:
                labels[a] = labels[b]
        if self.members is not None:
            self.members[a].extend(self.members[b])
            self.members[b] = None
        new = self.n + t
        sa, sb = sid[a], sid[b]
        merge = Merge(min(sa, sb), max(sa, sb), new, value, size[a])
        self.merge_list.append(merge)
        self.merge_mass.append((c_ab, c_ba) if sa < sb else (c_ba, c_ab))
        sid[a] = new
        # Only pairs touching the merged cluster get new linkage values.
        heap, push = self.heap, heapq.heappush
        size_a, vol_a, k_a = size[a], volume[a], key[a]
        ncut = self.criterion == "ncut"
        inn_get = inn.get
        above, park = self.park_above, self.parked.append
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
        if above > self.park_above and self.parked:
            self.heap.extend(self.parked)
            heapq.heapify(self.heap)
            self.parked = []
        self.park_above = above

    # -- the common methods -----------------------------------------------------------
    def run(self, psi, n_clusters):
        """Merge until the best admissible pair is above ``psi``, or ``n_clusters`` remain."""
        self._set_threshold(psi)
        next_pair, merge = self._next_pair, self._merge
        entry = next_pair(psi, n_clusters)
        while entry is not None:
            merge(entry)
            entry = next_pair(psi, n_clusters)

    def step(self, psi, n_clusters):
        """One merge under the stopping rule of :meth:`run`; False if none was made."""
        self._set_threshold(psi)
        entry = self._next_pair(psi, n_clusters)
        if entry is None:
            return False
        self._merge(entry)
        return True

    @property
    def n_merges(self):
        return len(self.merge_list)

    @property
    def n_clusters(self):
        return self._n_clusters

    def merges(self):
        """``(ids (k, 2), linkage values (k,), sizes (k,))`` of the merges so far."""
        m, k = self.merge_list, len(self.merge_list)
        ids = np.empty((k, 2), dtype=np.int64)
        ids[:, 0] = np.fromiter((x.first for x in m), dtype=np.int64, count=k)
        ids[:, 1] = np.fromiter((x.second for x in m), dtype=np.int64, count=k)
        return (ids, np.fromiter((x.linkage for x in m), dtype=np.float64, count=k),
                np.fromiter((x.size for x in m), dtype=np.int64, count=k))

    def merge_tuples(self, start):
        """The merges from ``start`` on, as :class:`~ogahc_nx.merge_tree.Merge` tuples."""
        return self.merge_list[start:]

    def merge_masses(self):
        """``(k, 2)`` array: :math:`c(first, second)`, :math:`c(second, first)` per merge."""
        return np.array(self.merge_mass, dtype=np.float64).reshape(-1, 2)

    def slots(self):
        """``(alive, size, volume, key, sid)`` per slot, as arrays."""
        return (np.array(self.alive, dtype=np.bool_), np.array(self.size, dtype=np.int64),
                np.array(self.volume, dtype=np.float64), np.array(self.key, dtype=np.int64),
                np.array(self.sid, dtype=np.int64))

    def stamps(self):
        """The merge that last changed each slot (-1: none)."""
        return np.array(self.stamp, dtype=np.int64)

    def leaf_clusters(self):
        """The current cluster id of each leaf."""
        ids = self.merges()[0]
        parent = np.arange(self.n + len(ids))
        parent[ids[:, 0]] = parent[ids[:, 1]] = self.n + np.arange(len(ids))
        return roots(parent)[:self.n]

    def masses(self):
        """``(I, J, W)``: the cluster graph's edges between live slots."""
        edges = [(i, j, m) for i, out in enumerate(self.succ) if out is not None
                 for j, m in out.items()]
        I, J, W = zip(*edges) if edges else ((), (), ())
        return (np.array(I, dtype=np.int64), np.array(J, dtype=np.int64),
                np.array(W, dtype=np.float64))


def _move_edges(edges_b, back, own, a, b):
    """Move b's edges ``edges_b`` (one direction) to a: ``own`` is a's dict of that
    direction, ``back`` the other direction's dicts; masses add up where both had an edge."""
    for y, m in edges_b.items():
        if y != a:
            by = back[y]
            del by[b]
            m += own.get(y, 0.0)
            own[y] = by[a] = m
