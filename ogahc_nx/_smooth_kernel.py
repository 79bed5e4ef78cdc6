r"""SMOOTH's edge weights and hop neighbours, compiled with Numba (OGAHC's kernel path).

The compiled twin of :func:`ogahc_nx.smoothing.smoothed_weighted_edges` for the arrays of
:class:`ogahc_nx._counts.CountArrays`:

* :func:`hop_neighbors`: the k states nearest to each source in the sample graph read as
  undirected, by (hop distance, canonical rank), as the ``"hops"`` finder of
  :mod:`ogahc_nx.smoothing` picks them;
* :func:`smoothed_edges`: the weight of every edge of SMOOTH(G, ρ) under a scheme, from
  the real counts, the deficits :math:`\rho - N(s, a)` and the neighbour lists; the
  counts are formed as :func:`ogahc_nx.smoothing.smoothed_edge_counts` forms them and a
  weight is the exactly rounded sum (:func:`fsum`) of its per-action terms, which is what
  the weight functions of :mod:`ogahc_nx.weights` return (for one or two terms a plain
  sum is exactly rounded too);
* :func:`fsum`: CPython's :func:`math.fsum` (Shewchuk's partials, then the half-even
  correction), for finite values.

Bit for bit the reference's numbers (``tests/test_smooth_kernel.py``). This module
imports Numba; it is imported only when OGAHC's engine resolves to ``"numba"``.
"""
import numpy as np
from numba import njit

__all__ = []

UNIFORM, ON_POLICY, OFF_POLICY = 0, 1, 2
SCHEME_CODES = {"uniform": UNIFORM, "on_policy": ON_POLICY, "off_policy": OFF_POLICY}


@njit(cache=True)
def fsum(x, lo, hi, partials):
    """``math.fsum(x[lo:hi])`` for finite values; ``partials`` is scratch of size >= hi - lo."""
    n = 0
    for idx in range(lo, hi):
        v = x[idx]
        i = 0
        for j in range(n):
            y = partials[j]
            if abs(v) < abs(y):
                v, y = y, v
            h = v + y
            low = y - (h - v)
            if low != 0.0:
                partials[i] = low
                i += 1
            v = h
        n = i
        if v != 0.0:
            partials[n] = v
            n += 1
    total = 0.0
    if n > 0:
        n -= 1
        total = partials[n]
        low = 0.0
        while n > 0:
            v = total
            n -= 1
            y = partials[n]
            total = v + y
            low = y - (total - v)
            if low != 0.0:
                break
        if n > 0 and ((low < 0.0 and partials[n - 1] < 0.0) or (low > 0.0 and partials[n - 1] > 0.0)):
            y = low * 2.0
            v = total + y
            if y == v - total:
                total = v
    return total


@njit(cache=True, inline="always")
def _enqueue(ptr, idx, u, mark, q, queue, nxt):
    """Append the unmarked neighbours of ``u`` (CSR ``ptr, idx``) to ``queue[nxt:]``."""
    for e in range(ptr[u], ptr[u + 1]):
        v = idx[e]
        if mark[v] != q:
            mark[v] = q
            queue[nxt] = v
            nxt += 1
    return nxt


@njit(cache=True)
def hop_neighbors(out_ptr, out_idx, in_ptr, in_idx, rank, sources, k, include_self):
    """CSR ``(ptr, idx)`` of the k nearest states of each source, by (hops, rank).

    The graph is given twice as CSR (successors ``out_*``, predecessors ``in_*``) and
    read as undirected, as :func:`ogahc_nx.sample_graph.undirected_bfs_layers` reads it.
    """
    n = len(out_ptr) - 1
    mark = np.full(n, -1, np.int64)
    queue = np.empty(n, np.int64)
    ptr = np.zeros(len(sources) + 1, np.int64)
    out = np.empty(len(sources) * max(k, 1), np.int64)
    m = 0
    for q in range(len(sources)):
        s = sources[q]
        count = 0
        if include_self and k > 0:
            out[m] = s
            m += 1
            count = 1
        mark[s] = q
        queue[0] = s
        start, end = 0, 1
        while count < k and start < end:
            nxt = end
            for p in range(start, end):  # predecessors before successors
                nxt = _enqueue(in_ptr, in_idx, queue[p], mark, q, queue, nxt)
                nxt = _enqueue(out_ptr, out_idx, queue[p], mark, q, queue, nxt)
            # ties within a layer: canonical order (insertion sort: layers are small)
            for i in range(end + 1, nxt):
                v = queue[i]
                j = i - 1
                while j >= end and rank[queue[j]] > rank[v]:
                    queue[j + 1] = queue[j]
                    j -= 1
                queue[j + 1] = v
            take = min(k - count, nxt - end)
            for i in range(end, end + take):
                out[m] = queue[i]
                m += 1
            count += take
            start, end = end, nxt
        ptr[q + 1] = m
    return ptr, out[:m]


@njit(cache=True)
def smoothed_edges(ptr, rt, ra, rn, node, deficit, smoothed, near_ptr, near_idx, rho, scheme):
    """``(I, J, W)``: every edge of SMOOTH(G, ρ) with its weight.

    Rows ``ptr[s]:ptr[s + 1]`` are the real triples of state ``s`` sorted by successor
    (``rt``), with action ``ra`` and count ``rn``; ``node[s, a]`` is N(s, a);
    ``deficit[s, a]`` is ρ - N(s, a) where SMOOTH tops the action up, else 0;
    ``smoothed[s]`` says whether it does for ``s`` (which then has the neighbours
    ``near_idx[near_ptr[s]:near_ptr[s + 1]]``).
    """
    n, n_act = node.shape
    size = len(rt) + len(near_idx)
    I = np.empty(size, np.int64)
    J = np.empty(size, np.int64)
    W = np.empty(size, np.float64)
    near_mark = np.full(n, -1, np.int64)
    real_mark = np.full(n, -1, np.int64)
    terms = np.empty(n_act + 1, np.float64)
    partials = np.empty(len(terms), np.float64)
    cnt = np.zeros(n_act, np.float64)
    used = np.zeros(n_act, np.bool_)
    adds = np.zeros(n_act, np.float64)
    denom = np.zeros(n_act, np.float64)
    m = 0
    for s in range(n):
        lo, hi = ptr[s], ptr[s + 1]
        if not smoothed[s]:
            r = lo
            while r < hi:
                t = rt[r]
                k = 0
                while r < hi and rt[r] == t:
                    if scheme == OFF_POLICY:
                        terms[k] = rn[r] / node[s, ra[r]]
                    else:
                        terms[k] = rn[r]
                    k += 1
                    r += 1
                I[m], J[m] = s, t
                W[m] = 1.0 if scheme == UNIFORM else fsum(terms, 0, k, partials)
                m += 1
            continue
        a0, a1 = near_ptr[s], near_ptr[s + 1]
        share = a1 - a0
        for a in range(n_act):
            if deficit[s, a] > 0.0:
                adds[a] = deficit[s, a] / share
                denom[a] = rho
            else:
                adds[a] = 0.0
                denom[a] = node[s, a]
        for p in range(a0, a1):
            near_mark[near_idx[p]] = s
        for r in range(lo, hi):
            real_mark[rt[r]] = s
        # targets reached by pseudo transitions only
        for p in range(a0, a1):
            t = near_idx[p]
            if real_mark[t] == s:
                continue
            k = 0
            for a in range(n_act):
                if adds[a] > 0.0:
                    terms[k] = adds[a] / rho if scheme == OFF_POLICY else adds[a]
                    k += 1
            I[m], J[m] = s, t
            W[m] = 1.0 if scheme == UNIFORM else fsum(terms, 0, k, partials)
            m += 1
        r = lo
        while r < hi:
            t = rt[r]
            while r < hi and rt[r] == t:
                cnt[ra[r]] += rn[r]
                used[ra[r]] = True
                r += 1
            if near_mark[t] == s:
                for a in range(n_act):
                    if adds[a] > 0.0:
                        cnt[a] = cnt[a] + adds[a]
                        used[a] = True
            k = 0
            for a in range(n_act):
                if used[a]:
                    if cnt[a] != 0.0:
                        terms[k] = cnt[a] / denom[a] if scheme == OFF_POLICY else cnt[a]
                        k += 1
                    cnt[a] = 0.0
                    used[a] = False
            I[m], J[m] = s, t
            W[m] = 1.0 if scheme == UNIFORM else fsum(terms, 0, k, partials)
            m += 1
    return I[:m], J[:m], W[:m]
