"""Counting coded ``(s, a, s')`` rows: the distinct rows of a file and their counts.

Internal to :mod:`ogahc_nx.io`. :class:`TripleCounts` gathers the coded rows of a file
chunk by chunk (for :func:`~ogahc_nx.io.read_transitions` and for the workers of a Dask
cluster, :mod:`ogahc_nx.io.distributed`); :func:`unique_triples` counts them in one
vectorised pass.
"""
import numpy as np

__all__ = ["TripleCounts", "unique_triples"]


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


def unique_triples(triples, weights, *, sorted_head=0):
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
    >>> from ogahc_nx.io.counting import unique_triples
    >>> rows, sums = unique_triples(np.array([[1, 0, 2], [0, 5, 1], [1, 0, 2]]), np.array([1, 1, 3]))
    >>> rows.tolist(), sums.tolist()
    ([[0, 5, 1], [1, 0, 2]], [1, 4])
    """
    if isinstance(triples, np.ndarray):
        triples, weights = [triples], [weights]
    parts = [(p, w) for p, w in zip(triples, weights) if len(p)]
    n = sum(len(p) for p, _ in parts)
    lo = [min(int(p[:, j].min()) for p, _ in parts) for j in range(3)]
    span = [max(int(p[:, j].max()) for p, _ in parts) - lo[j] + 1 for j in range(3)]
    weights = np.concatenate([np.ones(len(p), dtype=np.int64) if w is None else np.asarray(w, dtype=np.int64)
                              for p, w in parts])
    if span[0] * span[1] * span[2] >= 2**62:
        rows, inverse = np.unique(np.concatenate([p for p, _ in parts]), axis=0, return_inverse=True)
        sums = np.zeros(len(rows), dtype=np.int64)
        np.add.at(sums, inverse.reshape(-1), weights)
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
    head, tail, w_tail = key[:sorted_head], key[sorted_head:], weights[sorted_head:]
    if (w_tail == 1).all():
        tail.sort()
        starts = np.flatnonzero(np.r_[True, tail[1:] != tail[:-1]])
        tail, w_tail = tail[starts], np.diff(starts, append=len(tail))
    else:
        tail, w_tail = _sum_runs(tail, w_tail, np.argsort(tail))
    if sorted_head:  # two sorted runs: a stable argsort merges them in linear time
        key = np.concatenate([head, tail])
        key, sums = _sum_runs(key, np.concatenate([weights[:sorted_head], w_tail]),
                              np.argsort(key, kind="stable"))
    else:
        key, sums = tail, w_tail
    rest, t = np.divmod(key, span[2])
    s, a = np.divmod(rest, span[1])
    return np.column_stack([s + lo[0], a + lo[1], t + lo[2]]), sums


def _sum_runs(key, weights, order):
    """The distinct ``key[order]`` and the sums of their weights (``order`` sorts ``key``)."""
    key = key[order]
    starts = np.flatnonzero(np.r_[True, key[1:] != key[:-1]])
    return key[starts], np.add.reduceat(weights[order], starts)
