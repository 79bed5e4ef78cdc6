"""Counting integer ``(s, a, s')`` rows: the one counting routine of the count model.

:func:`count_triples` counts the rows of an integer transitions array (the vectorised
ingestion of :func:`ogahc_nx.transition_graph`, :func:`ogahc_nx.add_transitions`);
:func:`ranks` turns integer values into their ranks among the distinct values (the
canonical order of integer states). Both are used by
:class:`ogahc_nx._counts.TransitionCounts`.
"""
import numpy as np

__all__ = ["count_triples", "integer_columns", "ranks", "run_starts"]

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
