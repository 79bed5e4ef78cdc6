"""Counting integer ``(s, a, s')`` rows: the one counting routine of the count model.

:func:`count_triples` counts the rows of one integer transitions array (the vectorised
ingestion of :func:`ogahc_nx.transition_graph` and :func:`ogahc_nx.add_transitions`: one
``np.bincount`` or one sort of one int64 key, in place, which is what 10**7 rows need);
:func:`unique_triples` counts coded rows in parts with weights, merging a sorted head
(the coded rows of a log file, gathered chunk by chunk by :class:`TripleCounts`, for
:func:`ogahc_nx.read_transitions` and the workers of a Dask cluster);
:func:`ranks` turns integer values into their ranks among the distinct values (the
canonical order of integer states). Both are used by
:class:`ogahc_nx._counts.TransitionCounts`.
"""
import numpy as np

__all__ = ["count_triples", "unique_triples", "TripleCounts", "integer_columns", "ranks", "run_starts"]

#: Integer key ranges up to this size are counted with ``np.bincount``; larger ones sort.
_BINCOUNT_LIMIT = 1 << 24


def integer_columns(arr):
    """The ``(s, a, s')`` columns of an integer transitions array (a view where possible).

    None when the array must be counted as tuples (an object array, or unsigned values
    beyond int64); a clear error for a wrong shape or a non-integer numeric dtype.
    """
    if arr.ndim != 2 or arr.shape[1] not in (3, 4):
        raise ValueError(
            f"a transitions array must have shape (n, 3) or (n, 4), got shape {arr.shape}"
        )
    if not np.issubdtype(arr.dtype, np.integer):
        if arr.dtype == object or not np.issubdtype(arr.dtype, np.number):
            return None
        raise TypeError(
            f"a transitions array must hold integers for the vectorised path, got dtype {arr.dtype}; "
            "pass a list of tuples for other state types"
        )
    if arr.dtype.kind == "u" and arr.shape[0] and arr.max() > np.iinfo(np.int64).max:
        return None
    return arr[:, [0, 1, 3]] if arr.shape[1] == 4 else arr


def run_starts(key):
    """Positions where a sorted array's value changes (the first included)."""
    if not len(key):
        return np.zeros(0, dtype=np.int64)
    new = np.empty(len(key), dtype=np.bool_)
    new[0] = True
    np.not_equal(key[1:], key[:-1], out=new[1:])
    return np.flatnonzero(new)


def count_triples(arr):
    """``(triples (k, 3) int64 sorted by (s, a, s'), counts (k,))`` of an integer array.

    A non-integer numeric array is an error; for an object array, or unsigned values
    beyond int64, None: the caller counts them as tuples (exact Python values).
    """
    cols = integer_columns(arr)
    if cols is None:  # objects, or unsigned values beyond int64
        return None
    if cols.shape[0] == 0:
        return np.zeros((0, 3), dtype=np.int64), np.zeros(0, dtype=np.int64)
    s, a, t = (np.asarray(cols[:, j], dtype=np.int64) for j in range(3))  # views for int64
    amin, amax = int(a.min()), int(a.max())
    n_a = amax - amin + 1
    span = 2**62
    if cols.flags.c_contiguous:
        # One contiguous pass for bounds on s and s' (the actions' included: a wider
        # range gives the same triples), against two strided passes per column.
        smin, smax = int(cols.min()), int(cols.max())
        span = (smax - smin + 1) ** 2 * n_a
    if span >= 2**62:
        smin, smax = min(int(s.min()), int(t.min())), max(int(s.max()), int(t.max()))
    n_s = smax - smin + 1
    span = n_s * n_a * n_s
    if span >= 2**62:
        uniq, cnt = np.unique(cols.astype(np.int64), axis=0, return_counts=True)
        return uniq, cnt
    # key = ((s - smin) * n_a + (a - amin)) * n_s + (t - smin), in place: at 10**7 rows
    # every temporary array costs as much as the arithmetic.
    key = s - smin
    part = a - amin
    key *= n_a
    key += part
    key *= n_s
    np.subtract(t, smin, out=part)
    key += part
    del part
    if span <= max(_BINCOUNT_LIMIT, 4 * len(key)):
        binned = np.bincount(key, minlength=0)
        uniq_key = np.flatnonzero(binned)
        cnt = binned[uniq_key]
    else:
        key.sort()
        starts = run_starts(key)
        uniq_key = key[starts]
        cnt = np.diff(starts, append=len(key))
    t_u = uniq_key % n_s + smin
    rest = uniq_key // n_s
    triples = np.column_stack([rest // n_a + smin, rest % n_a + amin, t_u])
    return triples, cnt


class TripleCounts:
    """Distinct coded ``(s, a, s')`` rows and their counts, gathered chunk by chunk.

    Chunks wait until they hold as many rows as the distinct rows counted so far (and
    at least ``batch``), then all are counted in one pass: the work stays linear in
    the rows read (counting the distinct rows again after every chunk made it
    quadratic), and memory stays within about twice the distinct rows plus a batch.
    """

    def __init__(self, batch):
        self.batch = batch
        self._triples = np.empty((0, 3), dtype=np.int64)
        self._weights = np.empty(0, dtype=np.int64)
        self._pending, self._weights_pending, self._n_pending = [], [], 0
        self._sorted = True

    def recoded(self):
        """The rows of :meth:`merged` were changed in place: sort them again."""
        self._sorted = False

    def add(self, codes, weights=None):
        """Add ``(n, 3)`` int64 rows, each counted once (or ``weights`` times)."""
        self._pending.append(codes)
        self._weights_pending.append(weights)
        self._n_pending += len(codes)
        if self._n_pending >= max(self.batch, len(self._triples)):
            self.merged()

    def merged(self):
        """``(triples, counts)``: the distinct rows so far, sorted, and their counts."""
        if self._n_pending or not (self._sorted or len(self._triples) == 0):
            self._triples, self._weights = unique_triples(
                [self._triples, *self._pending], [self._weights, *self._weights_pending],
                sorted_head=len(self._triples) if self._sorted else 0)
            self._pending, self._weights_pending, self._n_pending = [], [], 0
            self._sorted = True
        return self._triples, self._weights


def unique_triples(triples, weights=None, *, sorted_head=0):
    """Distinct rows of an ``(n, 3)`` int64 array, sorted, and the sums of their ``weights``.

    ``triples`` may also be a list of such arrays (counted as their concatenation,
    without building it) and ``weights`` a list with one array per part, ``None``
    for weights of 1. ``sorted_head``: the first rows are known to be distinct and
    sorted already (the counts so far, before new chunks): the others are sorted alone
    -- a plain sort when all their weights are 1 -- and the two runs merged, instead
    of one argsort of all.

    Examples
    --------
    >>> import numpy as np
    >>> from ogahc_nx._counts.counting import unique_triples
    >>> rows, sums = unique_triples(np.array([[1, 0, 2], [0, 5, 1], [1, 0, 2]]), np.array([1, 1, 3]))
    >>> rows.tolist(), sums.tolist()
    ([[0, 5, 1], [1, 0, 2]], [1, 4])
    """
    if isinstance(triples, np.ndarray):
        triples, weights = [triples], [weights]
    parts = [(p, w) for p, w in zip(triples, weights) if len(p)]
    n = sum(len(p) for p, _ in parts)
    lo, span = _bounds([p for p, _ in parts])
    unweighted = not sorted_head and all(w is None for _, w in parts)
    if span[0] * span[1] * span[2] >= 2**62:
        rows = np.concatenate([p for p, _ in parts])
        if unweighted:
            return np.unique(rows, axis=0, return_counts=True)
        rows, inverse = np.unique(rows, axis=0, return_inverse=True)
        sums = np.zeros(len(rows), dtype=np.int64)
        np.add.at(sums, inverse.reshape(-1), _weights(parts))
        return rows, sums
    # One int64 key per row, written part by part into one array: at 10**7 rows every
    # temporary costs as much as the arithmetic (fresh pages).
    key = np.empty(n, dtype=np.int64)
    buf = np.empty(max(len(p) for p, _ in parts), dtype=np.int64)
    at = 0
    for p, _ in parts:
        k, b = key[at:at + len(p)], buf[:len(p)]
        np.subtract(p[:, 0], lo[0], out=k)
        k *= span[1]
        np.subtract(p[:, 1], lo[1], out=b)
        k += b
        k *= span[2]
        np.subtract(p[:, 2], lo[2], out=b)
        k += b
        at += len(p)
    del buf
    total = span[0] * span[1] * span[2]
    if unweighted and not sorted_head and total <= max(_BINCOUNT_LIMIT, 4 * n):
        binned = np.bincount(key, minlength=0)
        key = np.flatnonzero(binned)
        sums = binned[key]
        return _decode(key, lo, span), sums
    weights = None if unweighted else _weights(parts)
    head, tail = key[:sorted_head], key[sorted_head:]
    if unweighted or (weights[sorted_head:] == 1).all():
        tail.sort()
        starts = run_starts(tail)
        tail, w_tail = tail[starts], np.diff(starts, append=len(tail))
    else:
        tail, w_tail = _sum_runs(tail, weights[sorted_head:], np.argsort(tail))
    if sorted_head:  # two sorted runs: a stable argsort merges them in linear time
        key = np.concatenate([head, tail])
        key, sums = _sum_runs(key, np.concatenate([weights[:sorted_head], w_tail]),
                              np.argsort(key, kind="stable"))
    else:
        key, sums = tail, w_tail
    return _decode(key, lo, span), sums


def _bounds(parts):
    """Per column, the least value and the span of the values of all ``parts``."""
    lo = [min(int(p[:, j].min()) for p in parts) for j in range(3)]
    hi = [max(int(p[:, j].max()) for p in parts) for j in range(3)]
    return lo, [h - l + 1 for l, h in zip(lo, hi)]


def _weights(parts):
    return np.concatenate([np.ones(len(p), dtype=np.int64) if w is None else np.asarray(w, dtype=np.int64)
                           for p, w in parts])


def _decode(key, lo, span):
    rest, t = np.divmod(key, span[2])
    s, a = np.divmod(rest, span[1])
    return np.column_stack([s + lo[0], a + lo[1], t + lo[2]])


def _sum_runs(key, weights, order):
    """The distinct ``key[order]`` and the sums of their weights (``order`` sorts ``key``)."""
    key = key[order]
    starts = np.flatnonzero(np.r_[True, key[1:] != key[:-1]])
    return key[starts], np.add.reduceat(weights[order], starts)


def ranks(*arrays):
    """The sorted distinct values of the integer ``arrays`` and the rank of each entry.

    Values over a span not much larger than their number (the usual case: grid cells,
    action indices, hashed ids compacted by a reader) are ranked by a mask over the span,
    without sorting; others by :func:`numpy.unique`.
    """
    if not len(arrays[0]):
        return (np.zeros(0, np.int64),) + tuple(np.zeros(0, np.int64) for _ in arrays)
    lo = min(int(x.min()) for x in arrays)
    span = max(int(x.max()) for x in arrays) - lo + 1
    if span > 4 * sum(map(len, arrays)):
        values = np.unique(np.concatenate(arrays))
        return (values,) + tuple(np.searchsorted(values, x) for x in arrays)
    seen = np.zeros(span, dtype=np.bool_)
    for x in arrays:
        seen[x - lo] = True
    rank = np.cumsum(seen) - 1
    return (np.flatnonzero(seen) + lo,) + tuple(rank[x - lo] for x in arrays)
