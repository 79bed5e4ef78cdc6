"""The bridge between :class:`ogahc_nx.Agglomeration` and the compiled kernel's state.

A mixin of :class:`~ogahc_nx.Agglomeration`: after (or during) a run of the Numba kernel
(:mod:`ogahc_nx._kernel`), these methods copy the kernel's clusters and merges into the
Python-side attributes, read its partition, or hand a run over to the Python engine
(its cluster graph and heap rebuilt from the kernel's masses).
"""
import heapq
import math

import numpy as np

from ._gc import gc_paused
from .linkages import m_linkage_value, ncut_linkage_value
from .merge_tree import Merge

__all__ = ["KernelBridge"]


class KernelBridge:
    """Methods of :class:`~ogahc_nx.Agglomeration` that read the kernel's state."""

    def _python_state_from_kernel(self):
        """Continue a kernel run with the Python engine: its cluster graph and heap.

        The masses are the kernel's (the same numbers); every current pair gets a heap
        entry computed from them, as the pair's valid entry was.
        """
        self._sync_from_kernel()
        self.merges  # the Python engine appends to the full list of Merge tuples
        I, J, W = self._kernel.masses()
        succ = [{} if alive else None for alive in self._alive]
        pred = [{} if alive else None for alive in self._alive]
        for i, j, wt in zip(I.tolist(), J.tolist(), W.tolist()):
            succ[i][j] = wt
            pred[j][i] = wt
        self._succ, self._pred = succ, pred
        self._stamp = self._kernel.stamps().tolist()
        size, volume, key, stamp = self._size, self._volume, self._key, self._stamp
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
        self._heap, self._parked, self._park_above = heap, [], math.inf
        self._engine, self._kernel = "python", None

    def _sync_from_kernel(self):
        """Copy the kernel's clusters and new merges into the Python-side attributes."""
        k = self._kernel
        alive, size, volume, key, sid = k.slots()
        self._alive, self._size, self._volume = alive.tolist(), size.tolist(), volume.tolist()
        self._key, self._sid = key.tolist(), sid.tolist()
        self.n_clusters_ = k.n_clusters
        self._labels = [[None if x < 0 else x for x in row] for row in k.labels.tolist()]

    def _materialise(self):
        """The kernel's merges as :class:`Merge` tuples (built when first asked for)."""
        ids, values, sizes = self._kernel.merges()
        start = len(self._merge_list)
        self._merge_mass.extend(map(tuple, self._kernel.merge_masses()[start:].tolist()))
        rows = zip(ids[start:, 0].tolist(), ids[start:, 1].tolist(),
                   values[start:].tolist(), sizes[start:].tolist())
        with gc_paused():
            for t, (first, second, value, size) in enumerate(rows, start=self.n + start):
                self._merge_list.append(Merge(first, second, t, value, size))
                self._children[t] = (first, second)

    def _partition_from_kernel(self):
        if self.n == 0:
            return []
        leaf = self._kernel.leaf_clusters()
        order = np.argsort(leaf, kind="stable")
        ids = leaf[order]
        starts = np.flatnonzero(np.r_[True, ids[1:] != ids[:-1]]).tolist() + [self.n]
        firsts = order[starts[:-1]].tolist()  # each cluster's first node in canonical order
        with gc_paused():  # millions of new objects: no collections while they are made
            members = list(map(self.leaves.__getitem__, order.tolist()))
            groups = sorted(zip(firsts, starts[:-1], starts[1:]))
            return [frozenset(members[i:j]) for _, i, j in groups]
