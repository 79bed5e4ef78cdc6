"""Exactly rounded sums per row, mostly in NumPy (the clustering's volumes c(i, V)).

The volumes are exactly rounded so that they do not depend on the order of the edges
and exact ties between linkages stay ties; :func:`math.fsum` per row gives that, but
costs a Python call per state. Most rows' sums are exact in floating point anyway
(integer or dyadic weights), which TwoSum detects for all rows at once.
"""
import math

import numpy as np

__all__ = ["exact_row_sums"]


def exact_row_sums(I, W, n):
    """``c(i, V) = sum of W[k] over I[k] == i``, exactly rounded (as :func:`math.fsum`).

    Rows of at most eight terms are summed in NumPy, all rows at once, with an error
    term per addition (Knuth's TwoSum): where every error is zero each partial sum was
    exact, so the sum is the exact one -- what fsum returns. The other rows go to
    :func:`math.fsum`.

    Examples
    --------
    >>> import numpy as np
    >>> from ogahc_nx._exact_sums import exact_row_sums
    >>> exact_row_sums(np.array([0, 1, 0, 0]), np.array([0.1, 2.0, 0.2, 0.3]), 3)
    array([0.6, 2. , 0. ])
    """
    volume = np.zeros(n)
    if not len(I):
        return volume
    order = np.argsort(I, kind="stable")
    Is, Ws = I[order], W[order]
    starts = np.flatnonzero(np.r_[True, Is[1:] != Is[:-1]])
    sizes = np.diff(np.r_[starts, len(Is)])
    width = 8
    small = np.flatnonzero(sizes <= width)
    pad = np.zeros((len(small), width))
    col = np.arange(len(Is)) - np.repeat(starts, sizes)
    in_small = np.repeat(sizes <= width, sizes)
    row = np.repeat(np.arange(len(starts)), sizes)
    slot = np.full(len(starts), -1)
    slot[small] = np.arange(len(small))
    pad[slot[row[in_small]], col[in_small]] = Ws[in_small]
    total = pad[:, 0].copy()
    exact = np.ones(len(small), dtype=bool)
    for j in range(1, min(width, int(sizes.max()))):
        x = pad[:, j]
        s = total + x
        b = s - total
        exact &= (total - (s - b)) + (x - b) == 0
        total = s
    rows = Is[starts]
    volume[rows[small[exact]]] = total[exact]
    fsum = math.fsum
    rest = np.r_[np.flatnonzero(sizes > width), small[~exact]].tolist()
    if rest:
        bounds = starts.tolist() + [len(Is)]
        Wl = Ws.tolist()
        volume[rows[rest]] = [fsum(Wl[bounds[g]:bounds[g + 1]]) for g in rest]
    return volume


def sum_repeated_edges(I, J, W, n):
    """Repeated edges ``(I[k], J[k])`` merged into one, weighing their exactly rounded sum.

    ``I, J`` are positions in ``0 .. n-1``. Edges keep the order of their first
    occurrence; without repeats the arrays are returned as they are. The sums are those
    of :func:`exact_row_sums` (as :func:`math.fsum`), so a list with repeats clusters as
    the same list with each edge's weights summed beforehand, whatever their order.

    Examples
    --------
    >>> import numpy as np
    >>> from ogahc_nx._exact_sums import sum_repeated_edges
    >>> I, J, W = sum_repeated_edges(np.array([0, 1, 0]), np.array([1, 0, 1]),
    ...                              np.array([0.1, 1.0, 0.2]), 2)
    >>> I.tolist(), J.tolist(), W.tolist()
    ([0, 1], [1, 0], [0.30000000000000004, 1.0])
    """
    key = I * n + J
    if len(key) < 2 or (key[1:] > key[:-1]).all():  # sorted without repeats: nothing to do
        return I, J, W
    ordered = np.sort(key)  # a plain sort finds out cheaply (a tenth of np.unique's time)
    if (ordered[1:] != ordered[:-1]).all():
        return I, J, W
    unique, first, inverse = np.unique(key, return_index=True, return_inverse=True)
    order = np.argsort(first)
    keep = first[order]
    return I[keep], J[keep], exact_row_sums(inverse.ravel(), W, len(unique))[order]
