r"""Drawing partitions, bottlenecks and dendrograms of transition graphs.

* :func:`draw_partition`: states coloured by cluster, boundary states :math:`b_G(A, B)`
  ringed, betweenness maxima starred, edges shaded by weight.
* :func:`draw_online`: small multiples of an OGAHC run (Algorithm 2) over time.
* :func:`draw_dendrogram`: the merge tree of Algorithm 1 from a SciPy linkage matrix.

Matplotlib is imported when a function is called, never at import time, and nothing here
calls ``plt.show()``: the functions return their Axes (or Figure) to the caller.
"""
import math
from collections.abc import Mapping
from numbers import Real

import networkx as nx
import numpy as np

from .boundaries import bottlenecks as _bottlenecks
from .partitions import canonical_order, check_partition
from .weights import edge_weights

__all__ = ["draw_partition", "draw_online", "draw_dendrogram", "grid_positions"]

#: Graphs up to this many nodes are laid out with Kamada-Kawai, larger ones with spring.
KAMADA_KAWAI_LIMIT = 300

_COORDS = ("xy", "rowcol")
_UNCLUSTERED = "0.85"
_STATES_GID = "ogahc_nx.states"
_MAXIMA_GID = "ogahc_nx.betweenness"
_EDGES_GID = "ogahc_nx.edges"


def grid_positions(nodes, coords="xy"):
    """Positions of grid states, or ``None`` if the states are not 2-D coordinates.

    Parameters
    ----------
    nodes : iterable
        States; grid states are tuples of two real numbers.
    coords : {"xy", "rowcol"}, default "xy"
        ``"xy"``: a state ``(x, y)`` is drawn at ``(x, y)``. ``"rowcol"``: a state
        ``(row, col)`` is drawn at ``(col, row)``, and the drawing functions invert the
        y axis so that row 0 is at the top, as in a printed maze.

    Returns
    -------
    dict or None

    Examples
    --------
    >>> from ogahc_nx.draw import grid_positions
    >>> grid_positions([(0, 1), (2, 3)], coords="rowcol")
    {(0, 1): (1, 0), (2, 3): (3, 2)}
    >>> grid_positions(["a", "b"]) is None
    True
    """
    _check_coords(coords)
    pos = {}
    for v in nodes:
        if not (isinstance(v, tuple) and len(v) == 2 and all(_is_real(x) for x in v)):
            return None
        pos[v] = (v[1], v[0]) if coords == "rowcol" else (v[0], v[1])
    return pos if pos else None


def draw_partition(
    G,
    partition,
    *,
    pos=None,
    coords="xy",
    ax=None,
    bottlenecks=True,
    betweenness=None,
    weights="off_policy",
    node_size=None,
    node_shape=None,
    cmap=None,
    title=None,
    legend=True,
):
    r"""Draw a partition of a transition graph with its bottlenecks.

    Parameters
    ----------
    G : networkx.DiGraph
        The sample transition graph. Edges are drawn undirected: the weight of
        :math:`\{s, s'\}` is :math:`w(s, s') + w(s', s)`.
    partition : list of sets of nodes
        Clusters (e.g. from :func:`ogahc_nx.agglomerative_clustering`). States of ``G`` in
        no cluster are drawn light grey.
    pos : dict, callable or None
        Node positions ``{s: (x, y)}``, or a layout function called with the undirected
        view of ``G`` (e.g. ``nx.spectral_layout``). By default grid positions when every
        state is a pair of numbers (see ``coords``), else ``nx.kamada_kawai_layout`` for
        graphs up to 300 states and ``nx.spring_layout(seed=0)`` for larger ones.
    coords : {"xy", "rowcol"}, default "xy"
        How grid states are read (see :func:`grid_positions`); ``"rowcol"`` for mazes
        indexed ``(row, col)``, drawn with row 0 at the top.
    ax : matplotlib.axes.Axes, optional
        Where to draw; by default a new figure.
    bottlenecks : bool or collection of states, default True
        Ring the boundary states (the union of :func:`ogahc_nx.bottlenecks`) in black; or
        ring the given states; ``False`` for none.
    betweenness : bool, sequence of (state, score) or mapping, optional
        Star these betweenness maxima (as returned by
        :func:`ogahc_nx.baselines.betweenness_bottlenecks`); ``True`` computes them with
        the defaults.
    weights : {"uniform", "on_policy", "off_policy"}, mapping or None, default "off_policy"
        Edge weights (see :func:`ogahc_nx.edge_weights`) that set edge width and
        opacity; ``None`` draws all edges alike.
    node_size : float, optional
        Marker area in points². By default grid states fill their cell and other
        layouts scale with the number of states.
    node_shape : str, optional
        Matplotlib marker; by default ``"s"`` (squares) on grids and ``"o"`` otherwise.
    cmap : str or matplotlib colormap, optional
        Cluster colours. A qualitative (listed, < 64 colours) map is used colour by
        colour and repeats after its last colour; other maps are sampled evenly. By
        default ``tab10`` for up to 10 clusters, ``tab20`` up to 20, else ``tab20``,
        ``tab20b`` and ``tab20c`` (60 colours). Colours go to clusters in the canonical
        order of their smallest state, so they do not depend on the order of
        ``partition`` and stay put while clusters grow.
    title : str, optional
        By default the number of clusters, boundary states and maxima; ``""`` for none.
    legend : bool, default True
        Legend for the markers (and the clusters, up to 10).

    Returns
    -------
    matplotlib.axes.Axes

    Raises
    ------
    networkx.NetworkXError
        If ``partition`` contains a node not in ``G``.
    ValueError
        For a bad ``coords`` or ``cmap``, or positions that miss states.
    TypeError
        If ``G`` is not a NetworkX graph or ``pos`` is neither a dict nor callable.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import ogahc_nx as ox
    >>> from ogahc_nx.draw import draw_partition
    >>> cells = [(x, y) for x in range(4) for y in range(2)]
    >>> moves = [(s, d, (s[0] + d, s[1])) for s in cells for d in (-1, 1)
    ...          if (s[0] + d, s[1]) in cells]
    >>> G = ox.transition_graph(moves)
    >>> ax = draw_partition(G, [{c for c in cells if c[0] < 2}, {c for c in cells if c[0] >= 2}])
    >>> ax.get_title()
    '2 clusters, 4 boundary states'
    """
    import matplotlib.pyplot as plt

    if not isinstance(G, nx.Graph):
        raise TypeError(f"G must be a networkx graph, got {type(G).__name__}")
    _check_coords(coords)
    clusters = check_partition(partition, G)
    positions, on_grid = _positions(G, pos, coords)
    if ax is None:
        width = 7.5 if legend else 6.0
        _, ax = plt.subplots(figsize=(width, 5 if on_grid else 6), layout="constrained")

    # colours: one per cluster, assigned in canonical order of the clusters' first state
    firsts = [canonical_order(c)[0] for c in clusters]
    rank = {v: i for i, v in enumerate(canonical_order(firsts))}
    order = sorted(range(len(clusters)), key=lambda i: rank[firsts[i]])
    palette = _palette(cmap, len(clusters))
    color_of = {i: palette[r] for r, i in enumerate(order)}
    label = {v: i for i, c in enumerate(clusters) for v in c}

    if bottlenecks is True:
        ringed = set().union(*_bottlenecks(G, clusters).values())
    elif bottlenecks is False or bottlenecks is None:
        ringed = set()
    else:
        ringed = set(bottlenecks)
        missing = [s for s in ringed if s not in G]
        if missing:
            raise ValueError(f"bottlenecks contains {missing[0]!r}, which is not in G")
    maxima = _maxima(G, betweenness)

    nodes = canonical_order(G)
    n = len(nodes)
    shape = node_shape if node_shape is not None else ("s" if on_grid else "o")
    size = node_size if node_size is not None else _default_size(ax, positions, nodes, on_grid)

    _draw_edges(ax, G, positions, weights)
    xy = np.array([positions[v] for v in nodes], dtype=float).reshape(n, 2)
    from matplotlib.colors import to_rgba

    face = np.array(
        [to_rgba(color_of[label[v]]) if v in label else to_rgba(_UNCLUSTERED) for v in nodes]
    ).reshape(n, 4)
    edge = np.array([(0, 0, 0, 1) if v in ringed else (0, 0, 0, 0) for v in nodes]).reshape(n, 4)
    ring_width = max(0.8, math.sqrt(size) / 7)
    states = ax.scatter(
        xy[:, 0], xy[:, 1], s=size, c=face, marker=shape, edgecolors=edge,
        linewidths=ring_width, zorder=2,
    )
    states.set_gid(_STATES_GID)
    if maxima:
        mxy = np.array([positions[s] for s in maxima], dtype=float)
        stars = ax.scatter(
            mxy[:, 0], mxy[:, 1], s=max(size * 0.7, 30), marker="*", c="white",
            edgecolors="black", linewidths=0.8, zorder=3,
        )
        stars.set_gid(_MAXIMA_GID)

    if on_grid:
        ax.set_aspect("equal")
        from matplotlib.ticker import MaxNLocator

        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))
        if coords == "rowcol":
            ax.set_xlabel("column")
            ax.set_ylabel("row")
            if not ax.yaxis_inverted():
                ax.invert_yaxis()
        else:
            ax.set_xlabel("x")
            ax.set_ylabel("y")
    else:
        ax.set_axis_off()
    if title is None:
        title = f"{_count(len(clusters), 'cluster')}, {_count(len(ringed), 'boundary state')}"
        if maxima:
            title += f"\n{_count(len(maxima), 'betweenness maximum', 'betweenness maxima')}"
    if title:
        ax.set_title(title)
    if legend:
        entries = [(color_of[i], f"cluster {i}") for i in order] if len(clusters) <= 10 else []
        handles = _legend_handles(
            shape, entries, bool(ringed), bool(maxima), len(label) < n, "unclustered"
        )
        if handles:
            ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1),
                      borderaxespad=0, fontsize="small", frameon=False)
    return ax


def draw_online(
    history,
    G=None,
    *,
    max_panels=6,
    ncols=3,
    pos=None,
    coords="xy",
    panel_size=3.2,
    show_seconds=True,
    suptitle="OGAHC partitions over time",
    **kwargs,
):
    r"""Small multiples of the partitions of an online clustering run.

    Parameters
    ----------
    history : sequence of records, or an object with a ``history`` attribute
        Records with ``n_transitions``, ``partition`` and (optional) ``seconds``, as
        attributes or keys (the ``history`` of :class:`ogahc_nx.OGAHC`).
    G : networkx.DiGraph, optional
        The (final) transition graph: gives edges and boundary states. Boundaries of
        early partitions are then taken over ``G``'s edges among the states clustered
        at that time. Without ``G`` only the states of the partitions are drawn.
    max_panels : int, default 6
        Number of panels: records evenly spread over the run, first and last included.
    ncols : int, default 3
    pos, coords
        As for :func:`draw_partition`; positions are computed once, over all states,
        and shared by every panel.
    panel_size : float, default 3.2
        Width and height of one panel in inches.
    show_seconds : bool, default True
        Add the records' ``seconds`` (clustering time) to the panel titles.
    suptitle : str, default "OGAHC partitions over time"
    **kwargs
        Passed to :func:`draw_partition` (e.g. ``weights``, ``betweenness``, ``cmap``).

    Returns
    -------
    matplotlib.figure.Figure
        One Axes per panel (titled with the number of transitions and clusters) and a
        figure legend.

    Raises
    ------
    ValueError
        If ``history`` is empty or ``max_panels`` is not a positive integer.
    TypeError
        If a record has no ``partition``.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from types import SimpleNamespace
    >>> from ogahc_nx.draw import draw_online
    >>> history = [SimpleNamespace(n_transitions=10, partition=[{(0, 0), (1, 0)}], seconds=0.1),
    ...            SimpleNamespace(n_transitions=20, partition=[{(0, 0)}, {(1, 0), (2, 0)}],
    ...                            seconds=0.2)]
    >>> fig = draw_online(history)
    >>> [ax.get_title() for ax in fig.axes]
    ['10 transitions, 1 cluster, 0.1 s', '20 transitions, 2 clusters, 0.2 s']
    """
    import matplotlib.pyplot as plt

    if hasattr(history, "history") and not isinstance(history, (list, tuple)):
        history = history.history
    history = list(history)
    if not history:
        raise ValueError("history is empty: nothing to draw")
    if not isinstance(max_panels, int) or isinstance(max_panels, bool) or max_panels < 1:
        raise ValueError(f"max_panels must be a positive integer, got {max_panels!r}")
    if not isinstance(ncols, int) or isinstance(ncols, bool) or ncols < 1:
        raise ValueError(f"ncols must be a positive integer, got {ncols!r}")
    _check_coords(coords)
    picks = np.unique(np.linspace(0, len(history) - 1, min(len(history), max_panels)).round())
    records = [history[int(i)] for i in picks]
    partitions = []
    for i, rec in zip(picks, records):
        part = _field(rec, "partition", int(i))
        partitions.append(check_partition(part, G, name=f"history[{int(i)}].partition"))
    if G is None:
        G = nx.DiGraph()
        for part in partitions:
            for c in part:
                G.add_nodes_from(canonical_order(c))
        kwargs.setdefault("weights", None)
    positions, on_grid = _positions(G, pos, coords)

    k = len(records)
    cols = min(ncols, k)
    rows = -(-k // cols)
    fig, axes = plt.subplots(
        rows, cols, figsize=(panel_size * cols + 1.5, panel_size * rows + 0.8),
        layout="constrained", squeeze=False,
    )
    for ax in axes.flat[k:]:
        ax.remove()
    kwargs.setdefault("legend", False)
    for ax, rec, part, i in zip(axes.flat, records, partitions, picks):
        n_transitions = _field(rec, "n_transitions", int(i), default=None)
        seconds = _field(rec, "seconds", int(i), default=None)
        parts = []
        if n_transitions is not None:
            parts.append(f"{n_transitions:,} transitions")
        parts.append(_count(len(part), "cluster"))
        if seconds is not None and show_seconds:
            parts.append(f"{seconds:.2g} s")
        draw_partition(G, part, pos=positions, coords=coords, ax=ax, title=", ".join(parts),
                       **kwargs)
    shape = kwargs.get("node_shape") or ("s" if on_grid else "o")
    has_ring = kwargs.get("bottlenecks", True) is not False and G.number_of_edges() > 0
    has_stars = bool(kwargs.get("betweenness"))
    some_unclustered = any(sum(map(len, part)) < len(G) for part in partitions)
    handles = _legend_handles(shape, [], has_ring, has_stars, some_unclustered,
                              "not yet clustered")
    if handles:
        fig.legend(handles=handles, loc="outside lower center", ncol=len(handles),
                   fontsize="small", frameon=False)
    if suptitle:
        fig.suptitle(suptitle)
    return fig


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

    if cut is not None:
        if isinstance(cut, bool) or not isinstance(cut, Real) or math.isnan(cut) or cut < 0:
            raise ValueError(f"cut must be a non-negative number, got {cut!r}")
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


# --- helpers -------------------------------------------------------------------------


def _count(n, one, many=None):
    return f"{n} {one if n == 1 else (many or one + 's')}"


def _is_real(x):
    return isinstance(x, Real) and not isinstance(x, bool) and math.isfinite(x)


def _check_coords(coords):
    if coords not in _COORDS:
        raise ValueError(f"coords must be one of {_COORDS}, got {coords!r}")


def _positions(G, pos, coords):
    """``(positions, on_grid)`` for every node of ``G``."""
    on_grid = False
    if pos is None:
        positions = grid_positions(G, coords)
        if positions is not None:
            on_grid = True
        elif len(G) == 0:
            positions = {}
        else:
            U = G.to_undirected(as_view=True) if G.is_directed() else G
            if len(G) <= KAMADA_KAWAI_LIMIT:
                positions = nx.kamada_kawai_layout(U)
            else:
                positions = nx.spring_layout(U, seed=0)
    elif isinstance(pos, Mapping):
        positions = pos
        grid = grid_positions(G, coords)
        on_grid = grid is not None and all(tuple(pos.get(v, ())) == grid[v] for v in G)
    elif callable(pos):
        U = G.to_undirected(as_view=True) if G.is_directed() else G
        positions = pos(U)
    else:
        raise TypeError(f"pos must be a dict, a layout function or None, got {type(pos).__name__}")
    missing = [v for v in G if v not in positions]
    if missing:
        raise ValueError(f"pos has no position for {len(missing)} states, e.g. {missing[0]!r}")
    return positions, on_grid


def _palette(cmap, n):
    import matplotlib as mpl
    from matplotlib.colors import ListedColormap, to_hex

    if cmap is None:
        names = ["tab10"] if n <= 10 else ["tab20"] if n <= 20 else ["tab20", "tab20b", "tab20c"]
        colors = [c for name in names for c in mpl.colormaps[name].colors]
    else:
        try:
            cm = mpl.colormaps[cmap] if isinstance(cmap, str) else cmap
        except KeyError:
            raise ValueError(f"unknown cmap {cmap!r}") from None
        if not callable(cm):
            raise ValueError(f"cmap must be a colormap name or object, got {cmap!r}")
        if isinstance(cm, ListedColormap) and cm.N < 64:
            colors = list(cm.colors)
        else:
            colors = [cm(x) for x in np.linspace(0, 1, max(n, 1))]
    colors = [to_hex(c) for c in colors]
    return [colors[i % len(colors)] for i in range(n)]


def _default_size(ax, positions, nodes, on_grid):
    n = max(len(nodes), 1)
    if not on_grid:
        return float(np.clip(6000 / n, 12, 300))
    xy = np.array([positions[v] for v in nodes], dtype=float)
    span_x = np.ptp(xy[:, 0]) + 1
    span_y = np.ptp(xy[:, 1]) + 1
    fig = ax.figure
    bbox = ax.get_position()
    width_pt = bbox.width * fig.get_figwidth() * 72
    height_pt = bbox.height * fig.get_figheight() * 72
    side = 0.85 * min(width_pt / span_x, height_pt / span_y)
    return float(np.clip(side, 1.5, 40) ** 2)


def _draw_edges(ax, G, positions, weights):
    from matplotlib.collections import LineCollection

    if weights is None:
        w = {e: 1 for e in G.edges()}
    elif G.is_directed():
        w = edge_weights(G, weights)
    else:
        w = {e: 1 for e in G.edges()}
    sym = {}
    for (u, v), x in w.items():
        if u == v or not x:
            continue
        key = (v, u) if (v, u) in sym else (u, v)
        sym[key] = sym.get(key, 0) + x
    if not sym:
        return None
    keys = list(sym)
    values = np.array([sym[e] for e in keys], dtype=float)
    scale = values / values.max()
    segments = [(positions[u], positions[v]) for u, v in keys]
    colors = np.zeros((len(keys), 4))
    colors[:, :3] = 0.3
    colors[:, 3] = 0.15 + 0.6 * scale
    lines = LineCollection(segments, colors=colors, linewidths=0.4 + 2.0 * scale, zorder=1)
    lines.set_gid(_EDGES_GID)
    ax.add_collection(lines)
    ax.autoscale_view()
    return lines


def _maxima(G, betweenness):
    if betweenness is None or betweenness is False:
        return []
    from .baselines import betweenness_bottlenecks, maxima_records

    if betweenness is True:
        records = betweenness_bottlenecks(G)
    else:
        records = maxima_records(G, betweenness)
    return [r.state for r in records]


def _legend_handles(shape, clusters, ring, stars, unclustered, unclustered_label):
    from matplotlib.lines import Line2D

    def marker(label, **kw):
        style = dict(marker=shape, ls="none", markersize=9, markerfacecolor="white",
                     markeredgecolor="none")
        style.update(kw)
        return Line2D([], [], label=label, **style)

    handles = [marker(name, markerfacecolor=c) for c, name in clusters]
    if unclustered:
        handles.append(marker(unclustered_label, markerfacecolor=_UNCLUSTERED))
    if ring:
        handles.append(marker("boundary state", markeredgecolor="black", markeredgewidth=1.5))
    if stars:
        handles.append(marker("betweenness maximum", marker="*", markersize=12,
                              markeredgecolor="black", markeredgewidth=0.8))
    return handles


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


def _field(record, name, i, default=...):
    if isinstance(record, Mapping):
        if name in record:
            return record[name]
    elif hasattr(record, name):
        return getattr(record, name)
    if default is ...:
        raise TypeError(f"history[{i}] has no {name!r} (attribute or key)")
    return default


# -- teaching helpers (contracted cluster graphs, accordance curves, sliders) ------------------
__all__ += ["draw_contraction", "draw_accordance_curves", "explore"]


def draw_contraction(H, members, *, coords="xy", ax=None, node_scale=40.0, title=None):
    r"""Draw the contracted cluster graph of Algorithm 1 after some merges: one disc per cluster.

    This is the graph Algorithm 1 works on (:attr:`ogahc_nx.Agglomeration.cluster_graph`,
    sizes and masses as stored there). Each cluster is placed at the mean grid position of
    its states; its disc's area is proportional to its size and labelled with it, and the
    edge between two clusters is labelled with :math:`c(A, B) + c(B, A)` (width grows with
    it).

    Parameters
    ----------
    H : networkx.DiGraph
        A cluster graph such as :attr:`ogahc_nx.Agglomeration.cluster_graph`: nodes with
        a ``"size"``, edges with a ``"mass"`` :math:`c(A, B)`.
    members : mapping or callable
        The states of each cluster: ``members[c]`` or ``members(c)`` (e.g.
        :meth:`ogahc_nx.Agglomeration.members`). The states must be grid coordinates.
    coords : {"xy", "rowcol"}, default "xy"
        How the states are read (see :func:`grid_positions`).
    ax : matplotlib.axes.Axes, optional
    node_scale : float, default 40
        Marker area (points²) per state of a cluster.
    title : str, optional
        By default the number of clusters; ``""`` for none.

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> from ogahc_nx.draw import draw_contraction
    >>> G = ox.transition_graph([((0, 0), "r", (1, 0)), ((1, 0), "l", (0, 0)),
    ...                          ((1, 0), "r", (2, 0)), ((2, 0), "l", (1, 0))])
    >>> agg = ox.Agglomeration(G)
    >>> _ = next(agg.steps())
    >>> ax = draw_contraction(agg.cluster_graph, agg.members)
    >>> ax.get_title()
    '2 clusters'
    """
    import matplotlib.pyplot as plt

    _check_coords(coords)
    get = members if callable(members) else members.__getitem__
    U = nx.Graph()
    U.add_nodes_from(H)
    for c, d, m in H.edges(data="mass"):
        if c != d:
            U.add_edge(c, d, mass=U.edges[c, d]["mass"] + m if U.has_edge(c, d) else m)
    pos = {}
    for c in U:
        grid = grid_positions(get(c), coords)
        if grid is None:
            raise ValueError(f"members of cluster {c!r} are not grid coordinates; "
                             "draw_contraction places clusters at their states' mean position")
        pos[c] = tuple(np.mean(list(grid.values()), axis=0))
    if ax is None:
        _, ax = plt.subplots()
    masses = [U.edges[e]["mass"] for e in U.edges]
    nx.draw_networkx_edges(U, pos, ax=ax, width=[0.5 + m / 2 for m in masses], edge_color="0.5")
    nx.draw_networkx_nodes(U, pos, ax=ax, node_size=[node_scale * H.nodes[c].get("size", 1) for c in U],
                           node_color="#9ecae1", edgecolors="k")
    nx.draw_networkx_labels(U, pos, labels={c: H.nodes[c].get("size", "") for c in U}, ax=ax, font_size=8)
    nx.draw_networkx_edge_labels(U, pos, edge_labels={e: f"{U.edges[e]['mass']:g}" for e in U.edges},
                                 ax=ax, font_size=7)
    if coords == "rowcol":
        ax.invert_yaxis()
    ax.set_title(_count(U.number_of_nodes(), "cluster") if title is None else title)
    ax.set_axis_off()
    return ax


def draw_accordance_curves(times, curves, *, shown=None, parameters=None, colors=None, fig=None, title=None):
    r"""Accordance over time and averaged over time, per setting, as in Figure 2.

    Upper panel: the mean over runs at each time, with a band of ± one standard error
    of the mean, for the settings in ``shown``. Lower panels, one per method: the
    average over time of each setting (mean ± SEM over runs).

    Parameters
    ----------
    times : sequence of int, length T
        The measurement times (x axis of the upper panel).
    curves : mapping
        ``{(method, value): array of shape (n_runs, T)}``, e.g.
        ``{("OGAHC", 1): ..., ("offline", 4000): ...}``; settings of one method share a
        lower panel, in the mapping's order.
    shown : collection of keys, optional
        The settings drawn in the upper panel (default: all).
    parameters : mapping, optional
        ``{method: parameter name}`` for the labels, e.g. ``{"OGAHC": "rho"}`` gives
        "OGAHC, rho = 1" and the lower axis label "OGAHC: rho".
    colors : mapping, optional
        ``{method: colour}`` of the lower panels; the upper panel uses ``viridis`` for
        the first method and shades of red for the others.
    fig : matplotlib.figure.Figure, optional
        An empty figure to draw on; by default a new one.
    title : str, optional
        Title of the upper panel.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import numpy as np
    >>> from ogahc_nx.draw import draw_accordance_curves
    >>> curves = {("OGAHC", 0): np.array([[0.5, 0.9], [0.6, 0.8]]),
    ...           ("offline", 1): np.array([[0.2, 0.7], [0.2, 0.9]])}
    >>> fig = draw_accordance_curves([1, 2], curves)
    >>> len(fig.axes)
    3
    """
    import matplotlib.pyplot as plt

    times = np.asarray(times)
    data = {k: np.atleast_2d(np.asarray(v, dtype=float)) for k, v in curves.items()}
    for key, v in data.items():
        if v.shape[1] != len(times):
            raise ValueError(f"curves[{key!r}] has {v.shape[1]} columns for {len(times)} times")
    methods = list(dict.fromkeys(method for method, _ in data))
    shown = list(data) if shown is None else [k for k in data if k in set(shown)]
    colors = dict(colors or {})
    parameters = dict(parameters or {})

    def label(key):
        method, value = key
        return f"{method}, {parameters[method]} = {value}" if method in parameters else f"{method}, {value}"

    if fig is None:
        fig = plt.figure(figsize=(12, 7.5), layout="constrained")
    top, bottom = fig.subfigures(2, 1, height_ratios=[1.15, 1])
    ax = top.subplots()
    first = [k for k in shown if k[0] == methods[0]]
    others = [k for k in shown if k[0] != methods[0]]
    palette = dict(zip(first, plt.cm.viridis(np.linspace(0, 0.9, max(len(first), 1)))))
    palette |= dict(zip(others, plt.cm.autumn(np.linspace(0, 0.6, max(len(others), 1)))))
    styles = ["--", ":", "-.", (0, (5, 1))]
    for key in shown:
        v = data[key]
        mean = v.mean(axis=0)
        ls = "-" if key[0] == methods[0] else styles[others.index(key) % len(styles)]
        ax.plot(times, mean, color=palette[key], ls=ls, label=label(key))
        if len(v) > 1:
            sem = v.std(axis=0, ddof=1) / np.sqrt(len(v))
            ax.fill_between(times, mean - sem, mean + sem, color=palette[key], alpha=0.15)
    ax.set_xlabel("transitions observed")
    ax.set_ylabel("accordance")
    n_runs = max(len(v) for v in data.values())
    ax.set_title(title or f"Accordance over time (mean ± s.e.m. over {n_runs} runs)")
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize="small")
    lows = np.atleast_1d(bottom.subplots(1, len(methods), sharey=True))
    for axis, method in zip(lows, methods):
        keys = [k for k in data if k[0] == method]
        per_run = [data[k].mean(axis=1) for k in keys]
        sems = [r.std(ddof=1) / np.sqrt(len(r)) if len(r) > 1 else 0.0 for r in per_run]
        axis.errorbar(range(len(keys)), [r.mean() for r in per_run], yerr=sems, marker="o", capsize=3,
                      color=colors.get(method, "tab:blue" if method == methods[0] else "crimson"))
        axis.set_xticks(range(len(keys)), [str(k[1]) for k in keys])
        axis.set_xlabel(f"{method}: {parameters[method]}" if method in parameters else method)
        axis.grid(axis="y", alpha=0.3)
    lows[0].set_ylabel("average accordance over time")
    bottom.suptitle("Average over the whole run")
    return fig


def explore(func, /, defaults=None, **params):
    r"""Draw once with the defaults, and add sliders for the parameters where widgets can be shown.

    ``func`` is first called with the default values as ordinary cell output, so the
    result is visible in every rendering of an executed notebook (a headless run such
    as the test suite's, a static page). In a Jupyter kernel with ipywidgets installed
    (the ``notebooks`` extra), a selection slider per parameter follows; moving one
    calls ``func`` again and shows its new output under the sliders.

    Parameters
    ----------
    func : callable
        Called with one keyword argument per parameter; it draws or prints.
    defaults : mapping, optional
        Start value per parameter (default: the first of its values).
    **params : sequence
        The values each parameter may take (a slider's stops, in order).

    Returns
    -------
    object
        The widget box (sliders and output area), or, without widgets, ``func``'s
        return value.

    Examples
    --------
    >>> from ogahc_nx.draw import explore
    >>> _ = explore(lambda rho: print("rho =", rho), rho=[0, 1, 10], defaults={"rho": 1})
    rho = 1
    """
    defaults = dict(defaults or {})
    unknown = set(defaults) - set(params)
    if unknown:
        raise ValueError(f"defaults for unknown parameters {sorted(unknown)!r}")
    values = {}
    for name, options in params.items():
        options = list(options)
        if not options:
            raise ValueError(f"parameter {name!r} needs at least one value")
        start = defaults.get(name, options[0])
        if start not in options:
            raise ValueError(f"default {start!r} of {name!r} is not one of its values {options!r}")
        values[name] = (options, start)
    result = func(**{name: start for name, (_, start) in values.items()})
    if not _in_kernel():
        return result
    try:
        import ipywidgets
    except ImportError:
        return result
    from IPython.display import display

    sliders = {name: ipywidgets.SelectionSlider(options=[(f"{v:g}" if _is_real(v) else str(v), v)
                                                          for v in options],
                                                 value=start, description=name, continuous_update=False)
               for name, (options, start) in values.items()}
    out = ipywidgets.Output()

    def redraw(_change):
        with out:
            out.clear_output(wait=True)
            func(**{name: slider.value for name, slider in sliders.items()})

    for slider in sliders.values():
        slider.observe(redraw, names="value")
    box = ipywidgets.VBox([*sliders.values(), out])
    display(box)
    return box


def _in_kernel():
    """Whether we run in a Jupyter kernel (where widgets can be displayed)."""
    try:
        from IPython import get_ipython
    except ImportError:
        return False
    shell = get_ipython()
    return shell is not None and hasattr(shell, "kernel")
