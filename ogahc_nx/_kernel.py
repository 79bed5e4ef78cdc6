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

_EMPTY = -1.0
_GOLDEN = -7046029254386353131  # 0x9E3779B97F4A7C15 as a signed 64-bit integer


# -- the mass table ------------------------------------------------------------------------
# One row per connected pair of slots lo < hi: (key, c(lo, hi), c(hi, lo), flags) with key =
# lo * n + hi as a float64 (exact below 2**53), -1 for an empty row, and flags bit 0 / bit 1
# set when the edge lo -> hi / hi -> lo exists (a mass of 0 still connects; an absent
# direction keeps mass 0.0). One probe finds both directions of a pair.
@njit(cache=True, inline="always")
def _probe(T, key):
    """Row of ``key`` in ``T``, or of the empty row where it would go."""
    mask = len(T) - 1
    h = key * _GOLDEN
    i = (h ^ (h >> 29)) & mask
    fkey = float(key)
    while True:
        k = T[i, 0]
        if k == fkey or k == _EMPTY:
            return i
        i = (i + 1) & mask


@njit(cache=True, inline="always")
def _row(T, n, u, v):
    """Row of the pair {u, v} (inserted empty if missing) and whether it existed."""
    key = min(u, v) * n + max(u, v)
    r = _probe(T, key)
    if T[r, 0] == _EMPTY:
        T[r, 0] = key
        T[r, 1] = 0.0
        T[r, 2] = 0.0
        T[r, 3] = 0.0
        return r, False
    return r, True


@njit(cache=True)
def _rebuilt_table(T, alive, n, capacity):
    """The table with only the pairs of live slots, in ``capacity`` rows."""
    new = np.full((capacity, 4), _EMPTY, dtype=np.float64)
    used = 0
    for i in range(len(T)):
        if T[i, 0] != _EMPTY:
            k = int(T[i, 0])
            if alive[k // n] and alive[k % n]:
                j = _probe(new, k)
                new[j, :] = T[i, :]
                used += 1
    return new, used


@njit(cache=True)
def _capacity(m):
    c = 16
    while c < 2 * m + 16:
        c *= 2
    return c


# -- the heap ------------------------------------------------------------------------------
# An entry is a row of one float64 array: the linkage, the pair's keys ``min key * n + max
# key`` (ordered as the Python engine's ``(min key, max key)``), the slots ``a * n + b``
# and the merge stamp. Integers below 2**53 are exact in float64, and one row is one
# memory access. Only the first two columns order entries: two entries with equal ones
# belong to the same pair of clusters, and at most one of them is valid.
@njit(cache=True)
def _sift_down(H, size, i):
    v, k, ab, t = H[i, 0], H[i, 1], H[i, 2], H[i, 3]
    while True:
        child = 2 * i + 1
        if child >= size:
            break
        right = child + 1
        if right < size and (H[right, 0] < H[child, 0] or (
                H[right, 0] == H[child, 0] and H[right, 1] < H[child, 1])):
            child = right
        if H[child, 0] < v or (H[child, 0] == v and H[child, 1] < k):
            H[i, 0], H[i, 1], H[i, 2], H[i, 3] = H[child, 0], H[child, 1], H[child, 2], H[child, 3]
            i = child
        else:
            break
    H[i, 0], H[i, 1], H[i, 2], H[i, 3] = v, k, ab, t


@njit(cache=True)
def _push(H, size, v, k, ab, t):
    """Add an entry at row ``size`` (capacity checked by the caller) and sift it up."""
    i = size
    while i > 0:
        parent = (i - 1) >> 1
        if v < H[parent, 0] or (v == H[parent, 0] and k < H[parent, 1]):
            H[i, 0], H[i, 1], H[i, 2], H[i, 3] = H[parent, 0], H[parent, 1], H[parent, 2], H[parent, 3]
            i = parent
        else:
            break
    H[i, 0], H[i, 1], H[i, 2], H[i, 3] = v, k, ab, t


@njit(cache=True)
def _heapify(H, size):
    for i in range(size // 2 - 1, -1, -1):
        _sift_down(H, size, i)


@njit(cache=True)
def _grown(H, need):
    bigger = np.empty((max(2 * len(H), need, 16), 4), dtype=np.float64)
    bigger[: len(H)] = H
    return bigger


@njit(cache=True)
def _pop(H, size):
    """Remove the top entry (size > 0); return the new size."""
    size -= 1
    if size > 0:
        H[0, 0], H[0, 1], H[0, 2], H[0, 3] = H[size, 0], H[size, 1], H[size, 2], H[size, 3]
        _sift_down(H, size, 0)
    return size


# -- initial state -------------------------------------------------------------------------
# Positions in `meta`: clusters left, merges done, heap size, table cells used, pool cells
# used, parked entries.
_CLUSTERS, _MERGES, _HEAP, _USED, _POOL, _PARKED = 0, 1, 2, 3, 4, 5


@njit(cache=True)
def _initial_state(n, I, J, W, volume, ncut):
    """The cluster graph of the singletons and the heap of all connected pairs.

    ``I, J, W``: the edges without self-loops, in the order the Python engine reads them
    (a repeated ``(i, j)`` keeps its last weight in the cluster graph, while the initial
    linkage sums all of them, as the Python engine's vectorised first pass does).
    """
    m = len(I)
    T = np.full((_capacity(m), 4), _EMPTY, dtype=np.float64)
    used = 0
    pair = np.empty(m, dtype=np.int64)
    for e in range(m):
        i, j = I[e], J[e]
        pair[e] = min(i, j) * n + max(i, j)
        r, found = _row(T, n, i, j)
        used += not found
        side = 0 if i < j else 1
        T[r, 1 + side] = W[e]
        T[r, 3] = float(int(T[r, 3]) | (1 << side))
    # Undirected pairs in order of (lo, hi), with their masses summed per direction.
    order = np.argsort(pair, kind="mergesort")
    n_pairs = 0
    for r in range(m):
        if r == 0 or pair[order[r]] != pair[order[r - 1]]:
            n_pairs += 1
    H = np.empty((max(2 * n_pairs, 16), 4), dtype=np.float64)
    degree = np.zeros(n, dtype=np.int64)
    p = 0
    r = 0
    while r < m:
        q = pair[order[r]]
        c_lohi = 0.0
        c_hilo = 0.0
        while r < m and pair[order[r]] == q:
            e = order[r]
            if I[e] < J[e]:
                c_lohi += W[e]
            else:
                c_hilo += W[e]
            r += 1
        a, b = q // n, q % n
        cut = c_lohi + c_hilo
        if ncut and cut > 0:
            H[p, 0] = -(cut / (volume[a] + c_hilo) + cut / (volume[b] + c_lohi))
        else:  # no connectivity; or M of two singletons, whose numerator log(1) is 0
            H[p, 0] = 0.0
        H[p, 1] = q
        H[p, 2] = q
        H[p, 3] = -1
        degree[a] += 1
        degree[b] += 1
        p += 1
    _heapify(H, n_pairs)
    # Neighbour lists: slot i's neighbours are pool[start[i] : start[i] + length[i]].
    start = np.zeros(n, dtype=np.int64)
    total = 0
    for i in range(n):
        start[i] = total
        total += degree[i]
    pool = np.empty(max(2 * total, 16), dtype=np.int64)
    length = np.zeros(n, dtype=np.int64)
    for q in range(n_pairs):
        a, b = int(H[q, 2]) // n, int(H[q, 2]) % n
        pool[start[a] + length[a]] = b
        length[a] += 1
        pool[start[b] + length[b]] = a
        length[b] += 1
    meta = np.array([n, 0, n_pairs, used, total, 0], dtype=np.int64)
    return T, pool, start, length, degree, meta, H, np.empty((16, 4))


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


@njit(cache=True, inline="always")
def _separated(labels, a, b):
    """Whether a structured constraint keeps slots ``a`` and ``b`` apart (labels differ)."""
    for c in range(labels.shape[0]):
        la, lb = labels[c, a], labels[c, b]
        if la >= 0 and lb >= 0 and la != lb:
            return True
    return False


@njit(cache=True)
def _contract(state, clusters, labels, logs, psi, stop_at, ncut, park_above):
    """Merge until the best admissible pair's linkage exceeds ``psi`` or ``stop_at``
    clusters remain; record the merges. Returns the (possibly reallocated) state."""
    T, pool, start, length, cap, meta, H, P = state
    alive, stamp, size, volume, key, sid, merge_ids, merge_vals, merge_size = clusters
    n = len(alive)
    n_labels = labels.shape[0]
    while True:
        if stop_at > 0 and meta[_CLUSTERS] <= stop_at:
            break
        # -- the best admissible entry (the Python engine's _next_pair) --
        found = False
        while meta[_HEAP] > 0:
            ab = int(H[0, 2])
            a, b, t = ab // n, ab % n, H[0, 3]
            if not (alive[a] and alive[b]) or stamp[a] > t or stamp[b] > t:
                meta[_HEAP] = _pop(H, meta[_HEAP])
                continue
            if _separated(labels, a, b):  # permanent, as in the Python engine
                meta[_HEAP] = _pop(H, meta[_HEAP])
                continue
            found = True
            break
        if not found or H[0, 0] > psi:
            break
        value = H[0, 0]
        ab = int(H[0, 2])
        a, b = ab // n, ab % n
        meta[_HEAP] = _pop(H, meta[_HEAP])
        # -- contract b into a (the Python engine's _merge) --
        if length[a] < length[b]:
            a, b = b, a  # the slot with the longer list absorbs the other
        # Keep the mass table at most half full (moving b's masses adds at most
        # length[b] pairs).
        if 2 * (meta[_USED] + length[b]) > len(T):
            live = 0
            for i in range(len(T)):
                if T[i, 0] != _EMPTY:
                    k = int(T[i, 0])
                    if alive[k // n] and alive[k % n]:
                        live += 1
            T, used = _rebuilt_table(T, alive, n, _capacity(2 * (live + length[b])))
            meta[_USED] = used
        alive[b] = False
        for q in range(start[b], start[b] + length[b]):
            y = pool[q]
            if y == a or not alive[y]:
                continue
            r_b, _ = _row(T, n, b, y)
            by, yb = (1, 2) if b < y else (2, 1)  # columns of c(b, y) and c(y, b)
            f_b = int(T[r_b, 3])
            r_a, adjacent = _row(T, n, a, y)
            meta[_USED] += not adjacent
            ay, ya = (1, 2) if a < y else (2, 1)
            f_a = int(T[r_a, 3])
            if f_b & (1 << (by - 1)):  # c(a, y) = c(b, y) + c(a, y) (0.0 if absent)
                T[r_a, ay] = T[r_b, by] + T[r_a, ay]
                f_a |= 1 << (ay - 1)
            if f_b & (1 << (yb - 1)):  # c(y, a) = c(y, b) + c(y, a)
                T[r_a, ya] = T[r_b, yb] + T[r_a, ya]
                f_a |= 1 << (ya - 1)
            T[r_a, 3] = float(f_a)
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
        # -- new linkage values of the pairs touching a; merged slots leave a's list --
        size_a, vol_a, k_a = size[a], volume[a], key[a]
        w = start[a]
        for q in range(start[a], start[a] + length[a]):
            y = pool[q]
            if not alive[y]:
                continue
            pool[w] = y
            w += 1
            # A pair the constraints separate now stays separated (labels are only ever
            # filled in): its entry would be popped and dropped unused, so it is not made.
            if _separated(labels, a, y):
                continue
            r, _ = _row(T, n, a, y)
            ay, ya = (1, 2) if a < y else (2, 1)
            has_ay = int(T[r, 3]) & (1 << (ay - 1)) != 0
            c_ay = T[r, ay]
            c_ya = T[r, ya]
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
                numerator = min(size_a, size[y]) * logs[max(size_a, size[y])]
                if cut <= 0:
                    v = 0.0 if numerator == 0 else math.inf
                else:
                    v = numerator / cut
            k_y = key[y]
            k = min(k_a, k_y) * n + max(k_a, k_y)
            if v > park_above:  # cannot merge in this run: wait outside the heap
                r = meta[_PARKED]
                if r == len(P):
                    P = _grown(P, r + 1)
                P[r, 0], P[r, 1], P[r, 2], P[r, 3] = v, k, a * n + y, t
                meta[_PARKED] = r + 1
            else:
                r = meta[_HEAP]
                if r == len(H):
                    H = _grown(H, r + 1)
                _push(H, r, v, k, a * n + y, t)
                meta[_HEAP] = r + 1
        length[a] = w - start[a]
    return T, pool, start, length, cap, meta, H, P


@njit(cache=True)
def _unpark(H, P, meta):
    """Move all parked entries into the heap; return the heap."""
    size, m = meta[_HEAP], meta[_PARKED]
    if size + m > len(H):
        H = _grown(H, size + m)
    H[size : size + m] = P[:m]
    meta[_HEAP] = size + m
    meta[_PARKED] = 0
    _heapify(H, size + m)
    return H


@njit(cache=True)
def _leaf_clusters(n, merge_ids, n_merges):
    """For each leaf, the id of the cluster that contains it after ``n_merges`` merges."""
    parent = np.arange(n + n_merges)
    for t in range(n_merges):
        parent[merge_ids[t, 0]] = n + t
        parent[merge_ids[t, 1]] = n + t
    for i in range(n + n_merges - 1, -1, -1):  # a parent has a larger id than its children
        parent[i] = parent[parent[i]]
    return parent[:n].copy()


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
        self._state = _initial_state(n, I, J, W, volume, self.ncut)
        rows = max(n - 1, 1)
        self._clusters = (
            np.ones(n, dtype=np.bool_), np.full(n, -1, dtype=np.int64),
            np.ones(n, dtype=np.int64), volume, np.arange(n, dtype=np.int64),
            np.arange(n, dtype=np.int64), np.zeros((rows, 2), dtype=np.int64),
            np.zeros(rows), np.zeros(rows, dtype=np.int64),
        )
        self.labels = np.ascontiguousarray(labels, dtype=np.int64)
        if self.ncut:
            self._logs = np.zeros(1)
        else:  # math.log, as the Python engine: numpy's log may round differently
            self._logs = np.array([0.0] + [math.log(k) for k in range(1, n + 1)])
        self._park_above = math.inf

    @property
    def _meta(self):
        return self._state[5]

    def run(self, psi, n_clusters):
        """Merge until the stopping rule of :meth:`ogahc_nx.Agglomeration.steps` holds."""
        above = math.inf if psi is None else float(psi)
        if above > self._park_above and self._meta[_PARKED]:
            state = list(self._state)
            state[6] = _unpark(state[6], state[7], state[5])
            self._state = tuple(state)
        self._park_above = above
        self._state = _contract(
            self._state, self._clusters, self.labels, self._logs, above,
            0 if n_clusters is None else int(n_clusters), self.ncut, above)

    # -- results, as arrays ------------------------------------------------------------
    @property
    def n_merges(self):
        return int(self._meta[_MERGES])

    @property
    def n_clusters(self):
        return int(self._meta[_CLUSTERS])

    def merges(self):
        """``(ids (k, 2), linkage values (k,), sizes (k,))`` of the merges so far."""
        k = self.n_merges
        ids, values, sizes = self._clusters[6:9]
        return ids[:k], values[:k], sizes[:k]

    def slots(self):
        """``(alive, size, volume, key, sid)`` per slot."""
        alive, _, size, volume, key, sid = self._clusters[:6]
        return alive, size, volume, key, sid

    def stamps(self):
        """The merge that last changed each slot (-1: none)."""
        return self._clusters[1]

    def leaf_clusters(self):
        """The current cluster id of each leaf."""
        return _leaf_clusters(self.n, self._clusters[6], self.n_merges)

    def masses(self):
        """``(i, j, c(i, j))`` arrays of the cluster graph's masses between live slots."""
        T = self._state[0]
        alive = self._clusters[0]
        rows = T[T[:, 0] != _EMPTY]
        k = rows[:, 0].astype(np.int64)
        lo, hi = k // self.n, k % self.n
        rows, lo, hi = rows[alive[lo] & alive[hi]], lo[alive[lo] & alive[hi]], hi[alive[lo] & alive[hi]]
        flags = rows[:, 3].astype(np.int64)
        fwd, back = (flags & 1) != 0, (flags & 2) != 0
        return (np.concatenate([lo[fwd], hi[back]]), np.concatenate([hi[fwd], lo[back]]),
                np.concatenate([rows[fwd, 1], rows[back, 2]]))
