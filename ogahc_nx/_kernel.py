r"""The contraction loop of Algorithm 1, compiled with Numba (``engine="numba"``).

The same algorithm as :class:`ogahc_nx.Agglomeration`'s Python loop, on arrays:

* the cluster graph's masses :math:`c(A, B)` live in one open-addressing hash table keyed
  by ``slot_A * n + slot_B`` (an edge of mass 0 is present: it still connects);
* each slot keeps the list of its neighbours (either direction) in a shared pool; the
  lists are compacted lazily (merged clusters are dropped when a list is walked);
* candidate pairs wait in a binary heap in arrays, ordered by ``(linkage, min key,
  max key)`` as the Python heap's tuples are, with the same lazy deletion by merge
  stamps and the same parking of entries above ψ.

Every linkage value and every mass is formed by the same IEEE operations in the same
order as in the Python engine (a merged mass is ``c(b, y) + c(a, y)``, a linkage is the
formula of :func:`ogahc_nx.linkages.ncut_linkage_value` /
:func:`ogahc_nx.linkages.m_linkage_value` on those masses; ``log`` of a cluster size is
read from a table computed with :func:`math.log`), so partitions and linkage matrices are
bit for bit those of the Python engine; ``tests/test_kernel.py`` checks that on random
graphs.

This module imports Numba; it is imported only when ``engine`` resolves to ``"numba"``
(see :mod:`ogahc_nx._engine`). Compiled functions are cached on disk (``cache=True``).
"""
import math

import numpy as np
from numba import njit

__all__ = []

_EMPTY = -1
_GOLDEN = -7046029254386353131  # 0x9E3779B97F4A7C15 as a signed 64-bit integer
# Columns of the integer part of a heap entry (the float part, the linkage, is apart).
_K1, _K2, _A, _B, _T = 0, 1, 2, 3, 4


# -- the mass table ------------------------------------------------------------------------
@njit(cache=True, inline="always")
def _probe(keys, key):
    """Index of ``key`` in ``keys``, or of the empty cell where it would go."""
    mask = len(keys) - 1
    h = key * _GOLDEN
    i = (h ^ (h >> 29)) & mask
    while True:
        k = keys[i]
        if k == key or k == _EMPTY:
            return i
        i = (i + 1) & mask


@njit(cache=True)
def _rebuilt_table(keys, vals, alive, n, capacity):
    """The table with only the masses between live slots, in ``capacity`` cells."""
    new_keys = np.full(capacity, _EMPTY, dtype=np.int64)
    new_vals = np.zeros(capacity, dtype=np.float64)
    used = 0
    for i in range(len(keys)):
        k = keys[i]
        if k != _EMPTY and alive[k // n] and alive[k % n]:
            j = _probe(new_keys, k)
            new_keys[j] = k
            new_vals[j] = vals[i]
            used += 1
    return new_keys, new_vals, used


@njit(cache=True)
def _capacity(m):
    c = 16
    while c < 2 * m + 16:
        c *= 2
    return c


# -- the heap ------------------------------------------------------------------------------
@njit(cache=True, inline="always")
def _less(hv, hi, i, j):
    if hv[i] != hv[j]:
        return hv[i] < hv[j]
    for c in range(5):
        if hi[i, c] != hi[j, c]:
            return hi[i, c] < hi[j, c]
    return False


@njit(cache=True, inline="always")
def _swap(hv, hi, i, j):
    hv[i], hv[j] = hv[j], hv[i]
    for c in range(5):
        t = hi[i, c]
        hi[i, c] = hi[j, c]
        hi[j, c] = t


@njit(cache=True)
def _sift_down(hv, hi, size, i):
    while True:
        left = 2 * i + 1
        if left >= size:
            return
        best = left
        right = left + 1
        if right < size and _less(hv, hi, right, left):
            best = right
        if _less(hv, hi, best, i):
            _swap(hv, hi, best, i)
            i = best
        else:
            return


@njit(cache=True)
def _sift_up(hv, hi, i):
    while i > 0:
        parent = (i - 1) // 2
        if _less(hv, hi, i, parent):
            _swap(hv, hi, i, parent)
            i = parent
        else:
            return


@njit(cache=True)
def _heapify(hv, hi, size):
    for i in range(size // 2 - 1, -1, -1):
        _sift_down(hv, hi, size, i)


@njit(cache=True)
def _grown(hv, hi, need):
    cap = max(2 * len(hv), need, 16)
    nv = np.empty(cap, dtype=np.float64)
    ni = np.empty((cap, 5), dtype=np.int64)
    nv[: len(hv)] = hv
    ni[: len(hv)] = hi
    return nv, ni


@njit(cache=True)
def _pop(hv, hi, size):
    """Remove the top entry (size > 0); return the new size."""
    size -= 1
    if size > 0:
        hv[0] = hv[size]
        hi[0] = hi[size]
        _sift_down(hv, hi, size, 0)
    return size


# -- initial state -------------------------------------------------------------------------
@njit(cache=True)
def _initial_state(n, I, J, W, volume, ncut):
    """The cluster graph of the singletons and the heap of all connected pairs.

    ``I, J, W``: the edges without self-loops, in the order the Python engine reads them
    (a repeated ``(i, j)`` keeps its last weight in the cluster graph, while the initial
    linkage sums all of them, as the Python engine's vectorised first pass does).
    """
    m = len(I)
    keys = np.full(_capacity(m), _EMPTY, dtype=np.int64)
    vals = np.zeros(len(keys), dtype=np.float64)
    used = 0
    # Undirected pairs in order of (lo, hi), their summed masses per direction.
    pair = np.empty(m, dtype=np.int64)
    for e in range(m):
        i, j = I[e], J[e]
        pair[e] = min(i, j) * n + max(i, j)
        c = _probe(keys, i * n + j)
        if keys[c] == _EMPTY:
            keys[c] = i * n + j
            used += 1
        vals[c] = W[e]
    order = np.argsort(pair, kind="mergesort")
    n_pairs = 0
    for r in range(m):
        if r == 0 or pair[order[r]] != pair[order[r - 1]]:
            n_pairs += 1
    hv = np.empty(max(n_pairs, 16), dtype=np.float64)
    hi = np.empty((len(hv), 5), dtype=np.int64)
    degree = np.zeros(n, dtype=np.int64)
    p = -1
    c_lohi = 0.0
    c_hilo = 0.0
    for r in range(m + 1):
        if r == m or r == 0 or pair[order[r]] != pair[order[r - 1]]:
            if r > 0:  # close pair p
                a = pair[order[r - 1]] // n
                b = pair[order[r - 1]] % n
                cut = c_lohi + c_hilo
                if ncut and cut > 0:
                    value = -(cut / (volume[a] + c_hilo) + cut / (volume[b] + c_lohi))
                else:
                    value = 0.0
                hv[p] = value
                hi[p, _K1] = a
                hi[p, _K2] = b
                hi[p, _A] = a
                hi[p, _B] = b
                hi[p, _T] = -1
                degree[a] += 1
                degree[b] += 1
            if r == m:
                break
            p += 1
            c_lohi = 0.0
            c_hilo = 0.0
        e = order[r]
        if I[e] < J[e]:
            c_lohi += W[e]
            c_hilo += 0.0
        else:
            c_lohi += 0.0
            c_hilo += W[e]
    _heapify(hv, hi, n_pairs)
    # Neighbour lists: slot i's neighbours are pool[start[i] : start[i] + length[i]].
    start = np.zeros(n, dtype=np.int64)
    total = 0
    for i in range(n):
        start[i] = total
        total += degree[i]
    pool = np.empty(max(2 * total, 16), dtype=np.int64)
    length = np.zeros(n, dtype=np.int64)
    for q in range(n_pairs):
        a, b = hi[q, _A], hi[q, _B]
        pool[start[a] + length[a]] = b
        length[a] += 1
        pool[start[b] + length[b]] = a
        length[b] += 1
    cap = degree.copy()
    meta = np.array([n, 0, n_pairs, used, total, 0], dtype=np.int64)
    return keys, vals, hv, hi, pool, start, length, cap, meta


# Positions in `meta`: clusters left, merges done, heap size, table cells used, pool
# cells used, parked entries.
_CLUSTERS, _MERGES, _HEAP, _USED, _POOL, _PARKED = 0, 1, 2, 3, 4, 5


@njit(cache=True)
def _append(pool, start, length, cap, meta, u, y):
    """Append neighbour y to slot u's list; return the (possibly reallocated) pool."""
    if length[u] == cap[u]:
        new_cap = max(4, 2 * cap[u])
        end = meta[_POOL]
        if end + new_cap > len(pool):
            bigger = np.empty(max(2 * len(pool), end + new_cap), dtype=np.int64)
            bigger[:end] = pool[:end]
            pool = bigger
        pool[end : end + length[u]] = pool[start[u] : start[u] + length[u]]
        start[u] = end
        cap[u] = new_cap
        meta[_POOL] = end + new_cap
    pool[start[u] + length[u]] = y
    length[u] += 1
    return pool


@njit(cache=True)
def _contract(state, clusters, labels, logs, psi, stop_at, ncut, park_above):
    """Merge until the best admissible pair's linkage exceeds ``psi`` or ``stop_at``
    clusters remain; record the merges. Returns the (possibly reallocated) state."""
    keys, vals, hv, hi, pool, start, length, cap, meta, pv, pi = state
    alive, stamp, size, volume, key, sid, merge_ids, merge_vals, merge_size = clusters
    n = len(alive)
    n_labels = labels.shape[0]
    while True:
        if stop_at > 0 and meta[_CLUSTERS] <= stop_at:
            break
        # -- the best admissible entry (the Python engine's _next_pair) --
        found = False
        while meta[_HEAP] > 0:
            a, b, t = hi[0, _A], hi[0, _B], hi[0, _T]
            if not (alive[a] and alive[b]) or stamp[a] > t or stamp[b] > t:
                meta[_HEAP] = _pop(hv, hi, meta[_HEAP])
                continue
            ok = True
            for c in range(n_labels):
                la, lb = labels[c, a], labels[c, b]
                if la >= 0 and lb >= 0 and la != lb:
                    ok = False
                    break
            if not ok:
                meta[_HEAP] = _pop(hv, hi, meta[_HEAP])
                continue
            found = True
            break
        if not found or hv[0] > psi:
            break
        value = hv[0]
        a, b = hi[0, _A], hi[0, _B]
        meta[_HEAP] = _pop(hv, hi, meta[_HEAP])
        # -- contract (the Python engine's _merge) --
        if length[a] < length[b]:
            a, b = b, a
        # Keep the mass table at most half full (moving b's masses adds at most
        # 2 * length[b] keys).
        if 2 * (meta[_USED] + 2 * length[b]) > len(keys):
            live = 0
            for i in range(len(keys)):
                k = keys[i]
                if k != _EMPTY and alive[k // n] and alive[k % n]:
                    live += 1
            keys, vals, used = _rebuilt_table(
                keys, vals, alive, n, _capacity(2 * (live + 2 * length[b])))
            meta[_USED] = used
        alive[b] = False
        for q in range(start[b], start[b] + length[b]):
            y = pool[q]
            if y == a or not alive[y]:
                continue
            i_ay = _probe(keys, a * n + y)
            i_ya = _probe(keys, y * n + a)
            adjacent = keys[i_ay] != _EMPTY or keys[i_ya] != _EMPTY
            i_by = _probe(keys, b * n + y)
            if keys[i_by] != _EMPTY:  # c(a, y) = c(b, y) + c(a, y)
                if keys[i_ay] == _EMPTY:
                    keys[i_ay] = a * n + y
                    vals[i_ay] = vals[i_by] + 0.0
                    meta[_USED] += 1
                else:
                    vals[i_ay] = vals[i_by] + vals[i_ay]
            i_yb = _probe(keys, y * n + b)
            if keys[i_yb] != _EMPTY:  # c(y, a) = c(y, b) + c(y, a)
                i_ya = _probe(keys, y * n + a)  # the insertion above may have taken the cell
                if keys[i_ya] == _EMPTY:
                    keys[i_ya] = y * n + a
                    vals[i_ya] = vals[i_yb] + 0.0
                    meta[_USED] += 1
                else:
                    vals[i_ya] = vals[i_yb] + vals[i_ya]
            if not adjacent:
                pool = _append(pool, start, length, cap, meta, a, y)
                pool = _append(pool, start, length, cap, meta, y, a)
        meta[_CLUSTERS] -= 1
        t = meta[_MERGES]
        size[a] += size[b]
        volume[a] += volume[b]
        if key[b] < key[a]:
            key[a] = key[b]
        stamp[a] = t
        for c in range(n_labels):
            if labels[c, a] < 0:
                labels[c, a] = labels[c, b]
        sa, sb = sid[a], sid[b]
        merge_ids[t, 0] = min(sa, sb)
        merge_ids[t, 1] = max(sa, sb)
        merge_vals[t] = value
        merge_size[t] = size[a]
        sid[a] = n + t
        meta[_MERGES] = t + 1
        # -- new linkage values of the pairs touching a --
        size_a, vol_a, k_a = size[a], volume[a], key[a]
        w = start[a]
        for q in range(start[a], start[a] + length[a]):
            y = pool[q]
            if not alive[y]:
                continue
            pool[w] = y
            w += 1
            i_ay = _probe(keys, a * n + y)
            i_ya = _probe(keys, y * n + a)
            has_ay = keys[i_ay] != _EMPTY
            c_ay = vals[i_ay] if has_ay else 0.0
            c_ya = vals[i_ya] if keys[i_ya] != _EMPTY else 0.0
            cut = c_ay + c_ya if has_ay else c_ya
            if ncut:
                if cut > 0:
                    if has_ay:
                        v = -(cut / (vol_a + c_ya) + cut / (volume[y] + c_ay))
                    else:
                        v = -(cut / (vol_a + c_ya) + cut / volume[y])
                else:
                    v = 0.0
            else:
                small, large = min(size_a, size[y]), max(size_a, size[y])
                numerator = small * logs[large]
                if cut <= 0:
                    v = 0.0 if numerator == 0 else math.inf
                else:
                    v = numerator / cut
            k_y = key[y]
            if v > park_above:
                r = meta[_PARKED]
                if r == len(pv):
                    pv, pi = _grown(pv, pi, r + 1)
                target_v, target_i, r_at = pv, pi, r
                meta[_PARKED] = r + 1
            else:
                r = meta[_HEAP]
                if r == len(hv):
                    hv, hi = _grown(hv, hi, r + 1)
                target_v, target_i, r_at = hv, hi, r
                meta[_HEAP] = r + 1
            target_v[r_at] = v
            target_i[r_at, _K1] = min(k_a, k_y)
            target_i[r_at, _K2] = max(k_a, k_y)
            target_i[r_at, _A] = a
            target_i[r_at, _B] = y
            target_i[r_at, _T] = t
            if not (v > park_above):
                _sift_up(hv, hi, r_at)
        length[a] = w - start[a]
    return keys, vals, hv, hi, pool, start, length, cap, meta, pv, pi


@njit(cache=True)
def _unpark(hv, hi, pv, pi, meta):
    """Move all parked entries into the heap."""
    size, parked = meta[_HEAP], meta[_PARKED]
    if size + parked > len(hv):
        hv, hi = _grown(hv, hi, size + parked)
    hv[size : size + parked] = pv[:parked]
    hi[size : size + parked] = pi[:parked]
    meta[_HEAP] = size + parked
    meta[_PARKED] = 0
    _heapify(hv, hi, size + parked)
    return hv, hi


@njit(cache=True)
def _leaf_clusters(n, merge_ids, n_merges):
    """For each leaf, the id of the cluster that contains it after ``n_merges`` merges."""
    parent = np.arange(n + n_merges)
    for t in range(n_merges):
        parent[merge_ids[t, 0]] = n + t
        parent[merge_ids[t, 1]] = n + t
    root = np.empty(n, dtype=np.int64)
    for i in range(n + n_merges - 1, -1, -1):  # parents have larger ids
        p = parent[i]
        if p != i:
            parent[i] = parent[p]
    for i in range(n):
        root[i] = parent[i]
    return root


class Kernel:
    """The kernel's state for one agglomeration; :meth:`run` continues where it stopped.

    Parameters
    ----------
    n : int
        Number of singletons.
    I, J, W : ndarray
        Edges between distinct singletons (int64, int64, float64).
    volume : ndarray
        :math:`c(i, V)` per singleton, float64.
    criterion : {"ncut", "m"}
    labels : ndarray, shape (m, n), int64
        Structured constraints: the earlier cluster each singleton meets (-1: none).
    """

    def __init__(self, n, I, J, W, volume, criterion, labels):
        self.n = n
        self.ncut = criterion == "ncut"
        I = np.ascontiguousarray(I, dtype=np.int64)
        J = np.ascontiguousarray(J, dtype=np.int64)
        W = np.ascontiguousarray(W, dtype=np.float64)
        volume = np.array(volume, dtype=np.float64)
        keys, vals, hv, hi, pool, start, length, cap, meta = _initial_state(
            n, I, J, W, volume, self.ncut)
        pv, pi = np.empty(16), np.empty((16, 5), dtype=np.int64)
        self._state = (keys, vals, hv, hi, pool, start, length, cap, meta, pv, pi)
        self._clusters = (
            np.ones(n, dtype=np.bool_), np.full(n, -1, dtype=np.int64),
            np.ones(n, dtype=np.int64), volume, np.arange(n, dtype=np.int64),
            np.arange(n, dtype=np.int64), np.zeros((max(n - 1, 1), 2), dtype=np.int64),
            np.zeros(max(n - 1, 1)), np.zeros(max(n - 1, 1), dtype=np.int64),
        )
        self.labels = np.ascontiguousarray(labels, dtype=np.int64).reshape(-1, n)
        if self.ncut:
            self._logs = np.zeros(1)
        else:  # math.log, as the Python engine: numpy's log may round differently
            self._logs = np.array([0.0] + [math.log(k) for k in range(1, n + 1)])
        self._park_above = math.inf

    @property
    def meta(self):
        return self._state[8]

    def run(self, psi, n_clusters):
        """Merge until the stopping rule of :meth:`ogahc_nx.Agglomeration.steps` holds."""
        above = math.inf if psi is None else psi
        if above > self._park_above and self.meta[_PARKED]:
            keys, vals, hv, hi, pool, start, length, cap, meta, pv, pi = self._state
            hv, hi = _unpark(hv, hi, pv, pi, meta)
            self._state = (keys, vals, hv, hi, pool, start, length, cap, meta, pv, pi)
        self._park_above = above
        self._state = _contract(
            self._state, self._clusters, self.labels, self._logs,
            math.inf if psi is None else float(psi), 0 if n_clusters is None else n_clusters,
            self.ncut, above)

    # -- results, as arrays ------------------------------------------------------------
    @property
    def n_merges(self):
        return int(self.meta[_MERGES])

    @property
    def n_clusters(self):
        return int(self.meta[_CLUSTERS])

    def merges(self):
        """``(ids (k, 2), linkage values (k,), sizes (k,))`` of the merges so far."""
        k = self.n_merges
        ids, values, sizes = self._clusters[6:9]
        return ids[:k], values[:k], sizes[:k]

    def slots(self):
        """``(alive, size, volume, key, sid)`` per slot."""
        alive, _, size, volume, key, sid = self._clusters[:6]
        return alive, size, volume, key, sid

    def leaf_clusters(self):
        ids = self._clusters[6]
        return _leaf_clusters(self.n, ids, self.n_merges)

    def masses(self):
        """``(i, j, c(i, j))`` arrays of the cluster graph between live slots."""
        keys, vals = self._state[0], self._state[1]
        alive = self._clusters[0]
        used = keys != _EMPTY
        k, v = keys[used], vals[used]
        i, j = k // self.n, k % self.n
        live = alive[i] & alive[j]
        return i[live], j[live], v[live]
