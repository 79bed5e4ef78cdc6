r"""The contraction loop of Algorithm 1, compiled with Numba (``engine="numba"``).

The same algorithm as :class:`ogahc_nx.Agglomeration`'s Python loop, on arrays laid out
for the caches (the loop's time goes to memory accesses at random clusters and pairs):

* the cluster graph is a table of pairs: one row per connected pair of clusters with its
  two ends, the masses :math:`c(A, B)` and :math:`c(B, A)` and the pair's current linkage
  value (an edge of mass 0 is present: it still connects);
* each slot keeps the list of its neighbours (either direction), each with the row of
  their pair, in a shared pool; the lists are compacted lazily (merged clusters are
  dropped when a list is walked), so no lookup by key is ever needed;
* each cluster keeps its best candidate pair, and the clusters wait in a binary heap in
  arrays that knows their positions (an indexed heap of clusters, as igraph's fast greedy
  keeps one), ordered by ``(linkage, min key, max key)`` as the Python heap's tuples are.
  Its top is the pair the Python engine's lazy heap pops: that heap's valid entries are
  exactly the current pairs with their current values, and no two pairs tie in this
  order. A cluster whose best pair was merged away and whose new pair with the merged
  cluster is worse keeps its old value as a lower bound and reads its pairs again only
  when it reaches the top.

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
from collections import namedtuple

import numpy as np
from numba import njit

from .merge_tree import Merge

__all__ = []

# -- layout ------------------------------------------------------------------------------
# The loop's time goes to memory accesses at random slots and pairs, so what it reads
# together sits together: one row of 8 float64 (one cache line) per slot, one row of 5
# per pair with its flags in an int8 array beside it (as fast as flags in the float64 row,
# or faster: benchmarks/bench_kernel_layout.py), one row of 2 int64 per neighbour-list
# entry. Slot ids, keys and sizes are integers below 2**53, exact in float64 (see
# ogahc_nx._engine.KERNEL_MAX_STATES).
#
# S[x]: slot x's cluster and its best candidate pair: the admissible pair {x, y} least in
# the Python heap's order (linkage, min key, max key), the keys as ``min key * n + max
# key``. DIRTY: that pair is gone and x's best is not less than BEST_V, BEST_K (a lower
# bound, read again when x reaches the top of the heap).
_ALIVE, _KEY, _SIZE, _VOLUME, _BEST_V, _BEST_K, _BEST_Y, _DIRTY = range(8)
# L[x]: x's neighbour list, entries (N[q, 0], N[q, 1]) = (neighbour, pair row) for q in
# START : START + LENGTH, room for CAP; and x's position in the heap (-1: not in it).
_START, _LENGTH, _CAP, _POS = range(4)
# R[r]: pair r joins END0 and END1; C01 = c(end 0, end 1), C10 = c(end 1, end 0); V its
# linkage. F[r], its flags: bit 0 / bit 1 when the edge end 0 -> end 1 / end 1 -> end 0
# exists (an absent direction keeps mass 0.0; a mass of 0 still connects), bit 2 when the
# constraints separate the pair (no candidate; labels are only ever filled in, so it
# stays so).
_END0, _END1, _C01, _C10, _V = range(5)
_SEPARATED = 4
# meta: clusters left, merges done, heap size, pool cells used.
_CLUSTERS, _MERGES, _HEAP, _POOL = range(4)
# The state the loop carries between runs: the arrays above, the heap (HK, Hx, below),
# mark, a scratch array of one entry per slot (-1 between merges; during a merge into a,
# mark[y] is the row of the pair {a, y}), and the pairs' flags F.
State = namedtuple("State", ["S", "L", "R", "N", "HK", "Hx", "meta", "mark", "F"])
# The clusters' ids and the merges, as the Python engine records them: stamp[x], the merge
# that last changed slot x (-1: none); sid[x], the id of x's cluster (n + t after merge t);
# per merge t: ids[t] (least first), values[t] (its linkage), sizes[t], masses[t] =
# (c(first, second), c(second, first)).
History = namedtuple("History", ["stamp", "sid", "ids", "values", "sizes", "masses"])


# -- the heap of slots ----------------------------------------------------------------------
# The slots with a best pair, in a binary heap in arrays (HK[i] = (BEST_V, BEST_K) of slot
# Hx[i]) with each slot's position in L[x, POS]: an indexed heap, as igraph's fast greedy
# keeps one. Its top is the least pair of the whole cluster graph: the pair the Python
# engine's lazy heap pops (its valid entries are exactly the current pairs with their
# current values; keys are unique per cluster, so no two pairs tie in this order).
@njit(cache=True, inline="always")
def _less(v1, k1, v2, k2):
    return v1 < v2 or (v1 == v2 and k1 < k2)


@njit(cache=True)
def _sift_up(HK, Hx, L, i):
    v, k, x = HK[i, 0], HK[i, 1], Hx[i]
    while i > 0:
        parent = (i - 1) >> 1
        if _less(v, k, HK[parent, 0], HK[parent, 1]):
            HK[i, 0], HK[i, 1] = HK[parent, 0], HK[parent, 1]
            Hx[i] = Hx[parent]
            L[Hx[i], _POS] = i
            i = parent
        else:
            break
    HK[i, 0], HK[i, 1], Hx[i] = v, k, x
    L[x, _POS] = i


@njit(cache=True)
def _sift_down(HK, Hx, L, size, i):
    v, k, x = HK[i, 0], HK[i, 1], Hx[i]
    while True:
        child = 2 * i + 1
        if child >= size:
            break
        right = child + 1
        if right < size and _less(HK[right, 0], HK[right, 1], HK[child, 0], HK[child, 1]):
            child = right
        if _less(HK[child, 0], HK[child, 1], v, k):
            HK[i, 0], HK[i, 1] = HK[child, 0], HK[child, 1]
            Hx[i] = Hx[child]
            L[Hx[i], _POS] = i
            i = child
        else:
            break
    HK[i, 0], HK[i, 1], Hx[i] = v, k, x
    L[x, _POS] = i


@njit(cache=True)
def _heap_set(HK, Hx, L, S, meta, x):
    """Put slot ``x`` at its place for its best pair (out of the heap if it has none)."""
    i = L[x, _POS]
    if S[x, _BEST_Y] < 0:
        if i >= 0:  # remove: the last entry fills the hole
            size = meta[_HEAP] - 1
            meta[_HEAP] = size
            L[x, _POS] = -1
            if i < size:
                last = Hx[size]
                HK[i, 0], HK[i, 1], Hx[i] = HK[size, 0], HK[size, 1], last
                L[last, _POS] = i
                _sift_up(HK, Hx, L, i)
                _sift_down(HK, Hx, L, size, L[last, _POS])
        return
    v, k = S[x, _BEST_V], S[x, _BEST_K]
    if i < 0:
        i = meta[_HEAP]
        meta[_HEAP] = i + 1
        HK[i, 0], HK[i, 1], Hx[i] = v, k, x
        _sift_up(HK, Hx, L, i)
        return
    up = _less(v, k, HK[i, 0], HK[i, 1])
    HK[i, 0], HK[i, 1] = v, k
    if up:
        _sift_up(HK, Hx, L, i)
    else:
        _sift_down(HK, Hx, L, meta[_HEAP], i)


# -- initial state -------------------------------------------------------------------------
@njit(cache=True, inline="always")
def _separated(labels, a, b):
    """Whether a structured constraint keeps slots ``a`` and ``b`` apart (labels differ)."""
    for c in range(labels.shape[0]):
        la, lb = labels[c, a], labels[c, b]
        if la >= 0 and lb >= 0 and la != lb:
            return True
    return False


@njit(cache=True, inline="always")
def _offer(S, x, v, k, y):
    """Make {x, y} slot x's best pair if it is less than the current one."""
    if S[x, _BEST_Y] < 0 or _less(v, k, S[x, _BEST_V], S[x, _BEST_K]):
        S[x, _BEST_V], S[x, _BEST_K], S[x, _BEST_Y] = v, k, y


@njit(cache=True, inline="always")
def _pair_key(S, n, x, y):
    k_x, k_y = S[x, _KEY], S[y, _KEY]
    return min(k_x, k_y) * n + max(k_x, k_y)


@njit(cache=True, inline="always")
def _columns(R, r, x):
    """Columns of c(x, y) and c(y, x) in pair row r, for its end x; their flag bits."""
    if R[r, _END0] == x:
        return _C01, _C10, 1, 2
    return _C10, _C01, 2, 1


@njit(cache=True)
def _initial_state(n, I, J, W, pair, order, volume, ncut, labels):
    """The cluster graph of the singletons, each slot's best pair and the heap of slots.

    ``I, J, W``: the edges without self-loops, each ``(i, j)`` once (``Agglomeration``
    sums repeated edges before either engine sees them, ``_exact_sums.sum_repeated_edges``).
    ``pair``: each edge's undirected pair ``min * n + max``; ``order``: the edges sorted
    by it, stably (each pair's edges in input order).
    """
    m = len(I)
    n_pairs = 0
    for r in range(m):
        if r == 0 or pair[order[r]] != pair[order[r - 1]]:
            n_pairs += 1
    S = np.zeros((n, 8), dtype=np.float64)
    for x in range(n):
        S[x, _ALIVE] = 1.0
        S[x, _KEY] = x
        S[x, _SIZE] = 1.0
        S[x, _VOLUME] = volume[x]
        S[x, _BEST_Y] = -1.0
    L = np.zeros((n, 4), dtype=np.int64)
    R = np.zeros((n_pairs, 5), dtype=np.float64)
    F = np.zeros(n_pairs, dtype=np.int8)
    r = 0
    p = 0
    while r < m:
        q = pair[order[r]]
        c_lohi = 0.0  # the summed masses, for the initial linkage
        c_hilo = 0.0
        flags = 0
        while r < m and pair[order[r]] == q:
            e = order[r]
            if I[e] < J[e]:
                c_lohi += W[e]
                R[p, _C01] = W[e]
                flags |= 1
            else:
                c_hilo += W[e]
                R[p, _C10] = W[e]
                flags |= 2
            r += 1
        a, b = q // n, q % n
        R[p, _END0], R[p, _END1] = a, b
        L[a, _CAP] += 1
        L[b, _CAP] += 1
        if _separated(labels, a, b):
            flags |= _SEPARATED
        else:
            cut = c_lohi + c_hilo
            if ncut and cut > 0:
                v = -(cut / (volume[a] + c_hilo) + cut / (volume[b] + c_lohi))
            else:  # no connectivity; or M of two singletons, whose numerator log(1) is 0
                v = 0.0
            R[p, _V] = v
            k = _pair_key(S, n, a, b)
            _offer(S, a, v, k, b)
            _offer(S, b, v, k, a)
        F[p] = flags
        p += 1
    total = 0
    for x in range(n):
        L[x, _START] = total
        total += L[x, _CAP]
    N = np.empty((max(2 * total, 16), 2), dtype=np.int64)
    for p in range(n_pairs):
        a, b = int(R[p, _END0]), int(R[p, _END1])
        q = L[a, _START] + L[a, _LENGTH]
        N[q, 0], N[q, 1] = b, p
        L[a, _LENGTH] += 1
        q = L[b, _START] + L[b, _LENGTH]
        N[q, 0], N[q, 1] = a, p
        L[b, _LENGTH] += 1
    # The heap of slots with a best pair, built in one pass.
    HK = np.empty((max(n, 1), 2), dtype=np.float64)
    Hx = np.empty(max(n, 1), dtype=np.int64)
    size = 0
    for x in range(n):
        L[x, _POS] = -1
        if S[x, _BEST_Y] >= 0:
            HK[size, 0], HK[size, 1], Hx[size] = S[x, _BEST_V], S[x, _BEST_K], x
            L[x, _POS] = size
            size += 1
    for i in range(size // 2 - 1, -1, -1):
        _sift_down(HK, Hx, L, size, i)
    meta = np.array([n, 0, size, total], dtype=np.int64)
    return State(S, L, R, N, HK, Hx, meta, np.full(n, -1, dtype=np.int64), F)


@njit(cache=True)
def _append(N, L, meta, u, y, r):
    """Append the entry (y, r) to slot u's list; return the (possibly reallocated) pool."""
    start, length = L[u, _START], L[u, _LENGTH]
    if length == L[u, _CAP]:
        new_cap = max(4, 2 * length)
        end = meta[_POOL]
        if end + new_cap > len(N):
            grown = max(2 * len(N), end + new_cap)
            bigger = np.empty((grown, 2), dtype=np.int64)
            bigger[:end] = N[:end]
            N = bigger
        N[end : end + length] = N[start : start + length]
        start = end
        L[u, _START] = end
        L[u, _CAP] = new_cap
        meta[_POOL] = end + new_cap
    N[start + length, 0] = y
    N[start + length, 1] = r
    L[u, _LENGTH] = length + 1
    return N


@njit(cache=True)
def _rescan(S, L, R, N, n, y, F):
    """Slot y's best pair from its pair rows (dropping merged slots from its list)."""
    S[y, _BEST_Y] = -1.0
    S[y, _DIRTY] = 0.0
    start = L[y, _START]
    w = start
    for q in range(start, start + L[y, _LENGTH]):
        z = N[q, 0]
        if S[z, _ALIVE] == 0:
            continue
        r = N[q, 1]
        N[w, 0] = z
        N[w, 1] = r
        w += 1
        if F[r] & _SEPARATED:
            continue
        _offer(S, y, R[r, _V], _pair_key(S, n, y, z), z)
    L[y, _LENGTH] = w - start


@njit(cache=True)
def _contract(state, hist, labels, logs, psi, stop_at, ncut):
    """Merge until the best admissible pair's linkage exceeds ``psi`` or ``stop_at``
    clusters remain; record the merges. Returns the (possibly reallocated) state."""
    S, L, R, N, HK, Hx, meta, mark, F = state
    stamp, sid, merge_ids, merge_vals, merge_size, merge_mass = hist
    n = len(S)
    n_labels = labels.shape[0]
    while True:
        if stop_at > 0 and meta[_CLUSTERS] <= stop_at:
            break
        if meta[_HEAP] == 0 or HK[0, 0] > psi:
            break
        a = Hx[0]
        if S[a, _DIRTY] != 0:  # a lower bound at the top: read a's pairs, look again
            _rescan(S, L, R, N, n, a, F)
            _heap_set(HK, Hx, L, S, meta, a)
            continue
        value = HK[0, 0]
        b = int(S[a, _BEST_Y])
        # -- contract b into a (the Python engine's _merge) --
        if L[a, _LENGTH] < L[b, _LENGTH]:
            a, b = b, a  # the slot with the longer list absorbs the other
        S[b, _ALIVE] = 0.0
        S[b, _BEST_Y] = -1.0
        _heap_set(HK, Hx, L, S, meta, b)
        start_a = L[a, _START]
        r_ab = -1
        for q in range(start_a, start_a + L[a, _LENGTH]):
            mark[N[q, 0]] = N[q, 1]
            if N[q, 0] == b:
                r_ab = N[q, 1]
        # the merge's cross masses c(a, b), c(b, a) (0.0 for an absent direction)
        ab, ba, f_ab, f_ba = _columns(R, r_ab, a)
        c_ab = R[r_ab, ab] if F[r_ab] & f_ab else 0.0
        c_ba = R[r_ab, ba] if F[r_ab] & f_ba else 0.0
        start_b = L[b, _START]
        for q in range(start_b, start_b + L[b, _LENGTH]):
            y = N[q, 0]
            if y == a or S[y, _ALIVE] == 0:
                continue
            r_b = N[q, 1]
            r_a = mark[y]
            if r_a < 0:  # {b, y} becomes {a, y}
                if R[r_b, _END0] == b:
                    R[r_b, _END0] = a
                else:
                    R[r_b, _END1] = a
                N = _append(N, L, meta, a, y, r_b)
                N = _append(N, L, meta, y, a, r_b)
                continue
            by, yb, f_by, f_yb = _columns(R, r_b, b)
            ay, ya, f_ay, f_ya = _columns(R, r_a, a)
            f_b = F[r_b]
            f_a = F[r_a]
            if f_b & f_by:  # c(a, y) = c(b, y) + c(a, y) (0.0 if absent)
                R[r_a, ay] = R[r_b, by] + R[r_a, ay]
                f_a |= f_ay
            if f_b & f_yb:  # c(y, a) = c(y, b) + c(y, a)
                R[r_a, ya] = R[r_b, yb] + R[r_a, ya]
                f_a |= f_ya
            F[r_a] = f_a
        start_a = L[a, _START]
        for q in range(start_a, start_a + L[a, _LENGTH]):
            mark[N[q, 0]] = -1
        meta[_CLUSTERS] -= 1
        t = meta[_MERGES]
        S[a, _SIZE] += S[b, _SIZE]
        S[a, _VOLUME] += S[b, _VOLUME]
        if S[b, _KEY] < S[a, _KEY]:
            S[a, _KEY] = S[b, _KEY]
        stamp[a] = t
        for c in range(n_labels):
            if labels[c, a] < 0:
                labels[c, a] = labels[c, b]
        sa, sb = sid[a], sid[b]
        merge_ids[t, 0] = min(sa, sb)
        merge_ids[t, 1] = max(sa, sb)
        if sa < sb:  # c(first, second), c(second, first)
            merge_mass[t, 0], merge_mass[t, 1] = c_ab, c_ba
        else:
            merge_mass[t, 0], merge_mass[t, 1] = c_ba, c_ab
        merge_vals[t] = value
        merge_size[t] = int(S[a, _SIZE])
        sid[a] = n + t
        meta[_MERGES] = t + 1
        # -- new linkage values of the pairs touching a, and the best pairs they change;
        # merged slots leave a's list --
        size_a, vol_a = S[a, _SIZE], S[a, _VOLUME]
        S[a, _BEST_Y] = -1.0
        S[a, _DIRTY] = 0.0
        w = start_a
        for q in range(start_a, start_a + L[a, _LENGTH]):
            y = N[q, 0]
            if S[y, _ALIVE] == 0:
                continue
            r = N[q, 1]
            N[w, 0] = y
            N[w, 1] = r
            w += 1
            best_y = S[y, _BEST_Y]
            if _separated(labels, a, y):  # and so it stays: no candidate again
                F[r] = F[r] | _SEPARATED
                if best_y == a or best_y == b:
                    S[y, _DIRTY] = 1.0
                continue
            ay, ya, f_ay, _ = _columns(R, r, a)
            has_ay = F[r] & f_ay != 0
            c_ay = R[r, ay]
            c_ya = R[r, ya]
            cut = c_ay + c_ya if has_ay else c_ya
            if ncut:
                if cut > 0:
                    if has_ay:
                        v = -(cut / (vol_a + c_ya) + cut / (S[y, _VOLUME] + c_ay))
                    else:
                        v = -(cut / (vol_a + c_ya) + cut / S[y, _VOLUME])
                else:
                    v = 0.0
            else:
                size_y = S[y, _SIZE]
                numerator = min(size_a, size_y) * logs[int(max(size_a, size_y))]
                if cut <= 0:
                    v = 0.0 if numerator == 0 else math.inf
                else:
                    v = numerator / cut
            R[r, _V] = v
            k = _pair_key(S, n, a, y)
            _offer(S, a, v, k, y)
            # y's other pairs are unchanged. {y, a} becomes y's best if it is less than
            # y's best so far. If that best was with a or b and {y, a} is more, y's best is
            # unknown but not less than before: y stays in the heap with its old value as
            # a lower bound (dirty) and reads its pairs again when it reaches the top.
            less = _less(v, k, S[y, _BEST_V], S[y, _BEST_K])
            if S[y, _DIRTY] != 0:
                if less:  # a lower bound still
                    S[y, _BEST_V], S[y, _BEST_K] = v, k
                    _heap_set(HK, Hx, L, S, meta, y)
            elif best_y == a or best_y == b:
                if less or (v == S[y, _BEST_V] and k == S[y, _BEST_K]):
                    S[y, _BEST_V], S[y, _BEST_K], S[y, _BEST_Y] = v, k, a
                    _heap_set(HK, Hx, L, S, meta, y)
                else:
                    S[y, _DIRTY] = 1.0
            elif best_y < 0 or less:
                S[y, _BEST_V], S[y, _BEST_K], S[y, _BEST_Y] = v, k, a
                _heap_set(HK, Hx, L, S, meta, y)
        L[a, _LENGTH] = w - start_a
        _heap_set(HK, Hx, L, S, meta, a)
    return State(S, L, R, N, HK, Hx, meta, mark, F)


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
        Edges between distinct singletons (int64, int64, float64), no ``(i, j)`` twice.
    volume : ndarray
        :math:`c(i, V)` per singleton, float64.
    criterion : {"ncut", "m"}
    labels : ndarray, shape (m, n), int64
        Structured constraints: the earlier cluster each singleton meets (-1: none).
    """

    def __init__(self, n, I, J, W, volume, criterion, labels):
        self.n, self.criterion = n, criterion
        self.ncut = criterion == "ncut"
        I = np.ascontiguousarray(I, dtype=np.int64)
        J = np.ascontiguousarray(J, dtype=np.int64)
        W = np.ascontiguousarray(W, dtype=np.float64)
        volume = np.ascontiguousarray(volume, dtype=np.float64)
        self.labels = np.array(labels, dtype=np.int64, order="C")
        pair = np.minimum(I, J) * n + np.maximum(I, J)
        # NumPy's stable sort (timsort) is fast on the long sorted runs edge lists have.
        order = np.argsort(pair, kind="stable")
        self._state = _initial_state(n, I, J, W, pair, order, volume, self.ncut, self.labels)
        rows = max(n - 1, 1)
        self._hist = History(
            stamp=np.full(n, -1, dtype=np.int64), sid=np.arange(n, dtype=np.int64),
            ids=np.zeros((rows, 2), dtype=np.int64), values=np.zeros(rows),
            sizes=np.zeros(rows, dtype=np.int64), masses=np.zeros((rows, 2)))
        if self.ncut:
            self._logs = np.zeros(1)
        else:  # math.log, as the Python engine: numpy's log may round differently
            self._logs = np.array([0.0] + [math.log(k) for k in range(1, n + 1)])

    @property
    def _meta(self):
        return self._state.meta

    def run(self, psi, n_clusters):
        """Merge until the stopping rule of :meth:`ogahc_nx.Agglomeration.steps` holds."""
        above = math.inf if psi is None else float(psi)
        self._state = _contract(
            self._state, self._hist, self.labels, self._logs, above,
            0 if n_clusters is None else int(n_clusters), self.ncut)

    def step(self, psi, n_clusters):
        """One merge under the stopping rule of :meth:`run`; False if none was made."""
        if self.n_clusters <= 1:  # (a stop at 0 clusters would mean no stop)
            return False
        before = self.n_merges
        k = self.n_clusters - 1 if n_clusters is None else max(int(n_clusters), self.n_clusters - 1)
        self.run(psi, k)
        return self.n_merges > before

    # -- results, as arrays ------------------------------------------------------------
    @property
    def n_merges(self):
        return int(self._meta[_MERGES])

    @property
    def n_clusters(self):
        return int(self._meta[_CLUSTERS])

    def merges(self):
        """``(ids (k, 2), linkage values (k,), sizes (k,))`` of the merges so far."""
        k, hist = self.n_merges, self._hist
        return hist.ids[:k], hist.values[:k], hist.sizes[:k]

    def merge_tuples(self, start):
        """The merges from ``start`` on, as :class:`~ogahc_nx.merge_tree.Merge` tuples."""
        ids, values, sizes = self.merges()
        rows = zip(ids[start:, 0].tolist(), ids[start:, 1].tolist(), values[start:].tolist(),
                   sizes[start:].tolist())
        return [Merge(first, second, t, value, size)
                for t, (first, second, value, size) in enumerate(rows, start=self.n + start)]

    def merge_masses(self):
        """``(k, 2)`` array: :math:`c(first, second)`, :math:`c(second, first)` per merge."""
        return self._hist.masses[:self.n_merges]

    def slots(self):
        """``(alive, size, volume, key, sid)`` per slot."""
        S = self._state.S
        return (S[:, _ALIVE] != 0, S[:, _SIZE].astype(np.int64), S[:, _VOLUME].copy(),
                S[:, _KEY].astype(np.int64), self._hist.sid)

    def stamps(self):
        """The merge that last changed each slot (-1: none)."""
        return self._hist.stamp

    def leaf_clusters(self):
        """The current cluster id of each leaf."""
        return _leaf_clusters(self.n, self._hist.ids, self.n_merges)

    def masses(self):
        """``(i, j, c(i, j))`` arrays of the cluster graph's masses between live slots,
        ordered by ``(i, j)``."""
        S, R = self._state.S, self._state.R
        ends = R[:, [_END0, _END1]].astype(np.int64)
        live = (S[ends[:, 0], _ALIVE] != 0) & (S[ends[:, 1], _ALIVE] != 0)
        R = R[live]
        ends = R[:, [_END0, _END1]].astype(np.int64)
        flags = self._state.F[live].astype(np.int64)
        fwd, back = (flags & 1) != 0, (flags & 2) != 0
        I = np.concatenate([ends[fwd, 0], ends[back, 1]])
        J = np.concatenate([ends[fwd, 1], ends[back, 0]])
        W = np.concatenate([R[fwd, _C01], R[back, _C10]])
        order = np.lexsort((J, I))
        return I[order], J[order], W[order]
