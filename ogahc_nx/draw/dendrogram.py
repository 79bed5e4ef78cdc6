"""Drawing the merge tree of Algorithm 1 from a SciPy linkage matrix."""
import math

import numpy as np

from ..validation import check_arguments

__all__ = ["draw_dendrogram"]


def draw_dendrogram(
    Z,
    *,
    ax=None,
    labels=None,
    cut=None,
    color_threshold=None,
    title=None,
    leaf_rotation=90,
    **dendrogram_kwargs,
):
    r"""Draw the merge tree of agglomerative clustering from a linkage matrix.

    Parameters
    ----------
    Z : array of shape (n - 1, 4), or a hierarchy object
        A SciPy linkage matrix ``[i, j, height, size]`` (row k creates cluster n + k), or
        an object with an attribute ``Z`` or a method ``linkage_matrix()`` returning one
        (and optionally ``leaves``, the node of each leaf id), such as
        :class:`ogahc_nx.Agglomeration`. Rows at height
        ``inf`` join clusters that are never connected; they are drawn dashed, at a level
        15% of the largest finite height above it, marked "∞" on the height axis.
    ax : matplotlib.axes.Axes, optional
    labels : sequence of str, False or None
        Leaf labels in leaf-id order. By default the hierarchy's ``leaves`` (or the leaf
        ids) for up to 80 leaves, none beyond; ``False`` for none.
    cut : float, optional
        Draw a horizontal line at this height (e.g. the threshold :math:`\psi` or the
        height that gives ``n_clusters``); ``inf`` draws it at the "∞" level.
    color_threshold : float, optional
        Links below this height are coloured by subtree (SciPy's colouring). By default
        ``cut`` if it is finite, else 70% of the largest finite height.
    title : str, optional
        By default ``"Dendrogram (n leaves)"``; ``""`` for none.
    leaf_rotation : float, default 90
    **dendrogram_kwargs
        Passed to :func:`scipy.cluster.hierarchy.dendrogram` (e.g. ``truncate_mode="lastp",
        p=30`` for large trees).

    Returns
    -------
    matplotlib.axes.Axes

    Raises
    ------
    ValueError
        If ``Z`` is not a valid linkage matrix (wrong shape, NaN or negative heights,
        bad cluster ids), ``labels`` has the wrong length, or ``cut`` is not a
        non-negative number.

    Examples
    --------
    Two pairs of states merge at heights 1 and 2; the pairs were never connected:

    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import numpy as np
    >>> from ogahc_nx.draw import draw_dendrogram
    >>> Z = np.array([[0, 1, 1.0, 2], [2, 3, 2.0, 2], [4, 5, np.inf, 4]])
    >>> ax = draw_dendrogram(Z, labels=["a", "b", "c", "d"], cut=1.5)
    >>> [t.get_text() for t in ax.get_xticklabels()]
    ['a', 'b', 'c', 'd']
    >>> ax.get_yticklabels()[-1].get_text()
    '∞'
    """
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection
    from matplotlib.lines import Line2D
    from scipy.cluster.hierarchy import dendrogram, is_valid_linkage

    leaves = None
    if hasattr(Z, "Z") or callable(getattr(Z, "linkage_matrix", None)):
        leaves = getattr(Z, "leaves", None)
        Z = Z.Z if hasattr(Z, "Z") else Z.linkage_matrix()
    try:
        Z = np.array(Z, dtype=float)
    except (TypeError, ValueError):
        raise ValueError("Z must be a numeric linkage matrix of shape (n - 1, 4)") from None
    if Z.ndim != 2 or Z.shape[1] != 4 or Z.shape[0] < 1:
        raise ValueError(f"Z must be a linkage matrix of shape (n - 1, 4), got shape {Z.shape}")
    heights = Z[:, 2]
    if np.isnan(heights).any() or (heights < 0).any():
        raise ValueError("Z has NaN or negative heights; heights must be >= 0 (or inf)")
    is_inf = np.isinf(heights)
    finite = heights[~is_inf]
    top = float(finite.max()) if finite.size else 0.0
    inf_level = top + 0.15 * (top if top > 0 else 1.0)
    Z[is_inf, 2] = inf_level
    n = Z.shape[0] + 1
    try:
        _check_merge_ids(Z[:, :2], n)
        is_valid_linkage(Z, throw=True, name="Z")
    except (TypeError, ValueError) as err:
        raise ValueError(f"Z is not a valid linkage matrix: {err}") from None

    check_arguments("draw_dendrogram", cut=cut)
    if labels is None and leaves is not None and n <= 80:
        labels = [str(v) for v in leaves]
    no_labels = labels is False or (labels is None and n > 80)
    if labels is False or labels is None:
        labels = None
    else:
        labels = [str(x) for x in labels]
        if len(labels) != n:
            raise ValueError(f"labels has {len(labels)} entries, but Z has {n} leaves")
    if color_threshold is None:
        color_threshold = cut if cut is not None and cut <= top else 0.7 * top
    dendrogram_kwargs.setdefault("above_threshold_color", "0.35")
    R = dendrogram(
        Z, no_plot=True, labels=labels, color_threshold=color_threshold, **dendrogram_kwargs
    )

    if ax is None:
        _, ax = plt.subplots(figsize=(max(5.0, min(14.0, 0.25 * len(R["ivl"]) + 2)), 4),
                             layout="constrained")
    solid, colours, dashed = [], [], []
    eps = 1e-12 * max(inf_level, 1.0)
    for xs, ys, colour in zip(R["icoord"], R["dcoord"], R["color_list"]):
        segments = [list(zip(xs[j:j + 2], ys[j:j + 2])) for j in range(3)]
        if is_inf.any() and ys[1] >= inf_level - eps:
            dashed.extend(segments)
        else:
            solid.extend(segments)
            colours.extend([colour] * 3)
    if solid:
        ax.add_collection(LineCollection(solid, colors=colours, linewidths=1.2))
    if dashed:
        inf_links = LineCollection(dashed, colors="0.55", linewidths=1.2, linestyles="--")
        inf_links.set_gid("ogahc_nx.inf_links")
        ax.add_collection(inf_links)

    n_shown = len(R["ivl"])
    ax.set_xlim(0, 10 * n_shown)
    ax.set_ylim(0, max(inf_level if is_inf.any() else top, 1e-12) * 1.06)
    if no_labels:
        ax.set_xticks([])
    else:
        ax.set_xticks(5 + 10 * np.arange(n_shown))
        ax.set_xticklabels(R["ivl"], rotation=leaf_rotation, fontsize="small")
    if is_inf.any():
        ticks = [t for t in ax.get_yticks() if 0 <= t <= top * (1 + 1e-9)]
        ax.set_yticks(ticks + [inf_level])
        ax.set_yticklabels([f"{t:g}" for t in ticks] + ["∞"])
    handles = []
    if is_inf.any():
        handles.append(Line2D([], [], color="0.55", ls="--", label="joined at ∞ (not connected)"))
    if cut is not None:
        y = inf_level if math.isinf(cut) else cut
        ax.axhline(y, color="crimson", ls=":", lw=1.4, zorder=3)
        handles.append(Line2D([], [], color="crimson", ls=":", label=f"cut at {cut:g}"))
    if handles:
        ax.legend(handles=handles, loc="upper right", fontsize="small")
    ax.set_ylabel("merge height")
    ax.set_xlabel("states" if not no_labels else f"{n} states")
    for side in ("top", "right"):
        ax.spines[side].set_visible(False)
    if title is None:
        title = f"Dendrogram ({n} leaves)"
    if title:
        ax.set_title(title)
    return ax


def _check_merge_ids(ids, n):
    """Row k of a linkage matrix merges two distinct, unused clusters with ids < n + k."""
    if not np.array_equal(ids, np.floor(ids)):
        raise ValueError("cluster ids (columns 0 and 1) must be whole numbers")
    used = set()
    for k, (i, j) in enumerate(ids.astype(np.int64).tolist()):
        for c in (i, j):
            if not 0 <= c < n + k:
                raise ValueError(f"row {k} merges cluster {c}, which does not exist yet")
            if c in used:
                raise ValueError(f"row {k} merges cluster {c}, which was already merged")
            used.add(c)
        if i == j:
            raise ValueError(f"row {k} merges cluster {i} with itself")
