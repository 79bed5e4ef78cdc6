r"""Drawing partitions, bottlenecks and dendrograms of transition graphs.

* :func:`draw_partition`: states coloured by cluster, boundary states :math:`b_G(A, B)`
  ringed, betweenness maxima starred, edges shaded by weight.
* :func:`draw_cluster_graph`: one node per cluster (sized by :math:`|A|`), edges weighted by
  the connectivity mass :math:`c(A, B)` and labelled with the boundary pairs.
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

__all__ = ["draw_partition", "draw_cluster_graph", "draw_online", "draw_dendrogram",
           "grid_positions", "cluster_styles"]

#: Graphs up to this many nodes are laid out with Kamada-Kawai, larger ones with spring.
KAMADA_KAWAI_LIMIT = 300

_COORDS = ("xy", "rowcol")
_UNCLUSTERED = "0.85"
_STATES_GID = "ogahc_nx.states"
_MAXIMA_GID = "ogahc_nx.betweenness"
_EDGES_GID = "ogahc_nx.edges"
_GLYPHS_GID = "ogahc_nx.glyphs"
_TERMINAL_GID = "ogahc_nx.terminal"

#: Colours of maximum contrast (Kelly 1965; without white, black and grey), the default
#: palette beyond 10 clusters: no two of them are light and dark shades of one hue, as
#: the pairs of ``tab20`` are.
KELLY_COLORS = (
    "#f3c300", "#875692", "#f38400", "#a1caf1", "#be0032", "#c2b280", "#008856",
    "#e68fac", "#0067a5", "#f99379", "#604e97", "#f6a600", "#b3446c", "#dcd300",
    "#882d17", "#8db600", "#654522", "#e25822", "#2b3d26",
)
#: Glyphs drawn on the states of a cluster once the colours run out: cluster style k is
#: colour ``k % n_colours`` with glyph ``k // n_colours`` (none for the first round).
GLYPHS = ("", "x", "+", "o", "^", "s", "v", "D", "1", "*")
#: Clusters listed in the legend; beyond, clusters are labelled on the drawing.
LEGEND_LIMIT = 20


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
    terminal_states=None,
    abstraction=None,
    labels=None,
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
        Cluster colours (see :func:`cluster_styles`): by default ``tab10`` up to 10
        clusters, else the 19 colours of :data:`KELLY_COLORS`; past the last colour,
        clusters get the colours again with a glyph (×, +, ○, ...) drawn on their states,
        chosen so that neighbouring clusters differ in colour where possible.
    title : str, optional
        By default the number of clusters, boundary states and maxima; ``""`` for none.
    legend : bool, default True
        Legend for the markers and the clusters (up to :data:`LEGEND_LIMIT` clusters).
    terminal_states : collection of states, optional
        Mark these states with a black cross (e.g. the holes and the goal of FrozenLake).
    abstraction : object with ``center(state)``, optional
        Draw every state at ``abstraction.center(state)`` (its first two coordinates):
        the abstract states of a :class:`~ogahc_nx.GridAbstraction` or
        :class:`~ogahc_nx.KMeansAbstraction` appear where they are in the observation
        space, so a maze looks like the maze.
    labels : bool, optional
        Write each cluster's number at its most central state. By default when the
        legend cannot list the clusters (more than :data:`LEGEND_LIMIT`) or is off.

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
    if abstraction is not None:
        if pos is not None:
            raise ValueError("give pos or abstraction, not both")
        pos = _center_positions(G, abstraction)
    positions, on_grid = _positions(G, pos, coords)
    if ax is None:
        width = 7.5 if legend else 6.0
        _, ax = plt.subplots(figsize=(width, 5 if on_grid else 6), layout="constrained")

    order, color_of, glyph_of = cluster_styles(G, clusters, cmap=cmap)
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
    ring_width = max(0.35 if size < 40 else 0.8, math.sqrt(size) / 7)  # thin rings on tiny cells
    states = ax.scatter(
        xy[:, 0], xy[:, 1], s=size, c=face, marker=shape, edgecolors=edge,
        linewidths=ring_width, zorder=2,
    )
    states.set_gid(_STATES_GID)
    glyph_size = max(size * 0.35, 4)
    glyph_handles = _draw_glyphs(ax, nodes, xy, label, glyph_of, glyph_size)
    terminal = [v for v in nodes if terminal_states is not None and v in terminal_states]
    if terminal:
        txy = np.array([positions[v] for v in terminal], dtype=float)
        marks = ax.scatter(txy[:, 0], txy[:, 1], s=max(size * 0.5, 12), marker="X", c="black",
                           edgecolors="white", linewidths=0.5, zorder=3)
        marks.set_gid(_TERMINAL_GID)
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
    elif abstraction is not None:
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("observation component 0")
        ax.set_ylabel("observation component 1")
    else:
        ax.set_axis_off()
    if labels is None:
        labels = not legend or len(clusters) > LEGEND_LIMIT
    if labels:
        _label_clusters(ax, clusters, positions, order)
    if title is None:
        title = f"{_count(len(clusters), 'cluster')}, {_count(len(ringed), 'boundary state')}"
        if maxima:
            title += f"\n{_count(len(maxima), 'betweenness maximum', 'betweenness maxima')}"
    if title:
        ax.set_title(title)
    if legend:
        entries = ([(color_of[i], f"cluster {i}", glyph_of[i]) for i in order]
                   if len(clusters) <= LEGEND_LIMIT else [])
        handles = _legend_handles(
            shape, entries, bool(ringed), bool(maxima), len(label) < n, "unclustered",
            terminal=bool(terminal),
        )
        if handles:
            from matplotlib.legend_handler import HandlerTuple

            ax.legend(handles=handles, labels=[_handle_label(h) for h in handles],
                      loc="upper left", bbox_to_anchor=(1.01, 1),
                      borderaxespad=0, fontsize="small", frameon=False,
                      ncols=1 if len(handles) <= 14 else 2,
                      handler_map={tuple: HandlerTuple(ndivide=1)})
    return ax


def draw_cluster_graph(
    G,
    partition,
    *,
    pos=None,
    coords="xy",
    abstraction=None,
    ax=None,
    weights="off_policy",
    cmap=None,
    title=None,
    edge_labels=True,
):
    r"""Draw the cluster graph: one node per cluster, edges weighted by connectivity mass.

    The quotient graph of ``G`` by the partition (:func:`networkx.quotient_graph`): node
    :math:`A` is drawn with an area proportional to :math:`|A|` and labelled with its
    index and size; clusters :math:`A, B` joined by a transition are joined by a line
    whose width is proportional to :math:`c(A, B) + c(B, A)`
    (:func:`ogahc_nx.connectivity_mass`) and which is labelled with that mass and the
    number of boundary states :math:`|b_G(A, B)|` (:func:`ogahc_nx.bottlenecks`; only
    the number beyond :data:`LEGEND_LIMIT` clusters). The picture stays readable however
    many states the clusters hold.

    Parameters
    ----------
    G : networkx.DiGraph
        The sample transition graph.
    partition : list of sets
        Clusters of states of ``G``.
    pos, coords, abstraction
        Where the states are (as for :func:`draw_partition`). A cluster is drawn at the
        position of its state nearest the mean position of its states, so the cluster
        graph lies over the map. Without positions (states that are not grid cells and
        no ``pos``/``abstraction``), the clusters are laid out by
        ``nx.kamada_kawai_layout`` of the cluster graph (distances ``1 / mass``).
    ax : matplotlib.axes.Axes, optional
    weights : {"uniform", "on_policy", "off_policy"} or mapping, default "off_policy"
        Edge weights of the connectivity mass.
    cmap : optional
        Cluster colours, as for :func:`draw_partition` (the same colours for the same
        clusters).
    title : str, optional
        By default the numbers of clusters and of connected cluster pairs.
    edge_labels : bool, default True
        Label the edges with mass and boundary size.

    Returns
    -------
    matplotlib.axes.Axes

    Raises
    ------
    networkx.NetworkXError
        If ``partition`` holds a node not in ``G``.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import ogahc_nx as ox
    >>> from ogahc_nx.draw import draw_cluster_graph
    >>> rooms = [(0, 1, 2), (3, 4, 5)]
    >>> moves = [(u, v, v) for r in rooms for u in r for v in r if u != v]
    >>> G = ox.transition_graph(moves + [(2, 3, 3), (3, 2, 2)])
    >>> ax = draw_cluster_graph(G, [{0, 1, 2}, {3, 4, 5}])
    >>> ax.get_title()
    '2 clusters, 1 connected pair'
    >>> sorted(t.get_text() for t in ax.texts)
    ['0\n3 states', '1\n3 states', 'c 2\n2 boundary']
    """
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    if not isinstance(G, nx.Graph):
        raise TypeError(f"G must be a networkx graph, got {type(G).__name__}")
    _check_coords(coords)
    clusters = check_partition(partition, G)
    label = {v: i for i, c in enumerate(clusters) for v in c}
    w = edge_weights(G, weights) if G.is_directed() else {e: 1 for e in G.edges()}
    mass = {}
    for (u, v), x in w.items():
        a, b = label.get(u), label.get(v)
        if a is None or b is None or a == b:
            continue
        key = (min(a, b), max(a, b))
        mass[key] = mass.get(key, 0.0) + float(x)
    blocks = [frozenset(c) for c in clusters]
    index = {c: i for i, c in enumerate(blocks)}
    Q = nx.quotient_graph(
        G.to_undirected(as_view=True) if G.is_directed() else G, blocks,
        edge_relation=lambda b, c: (min(index[b], index[c]), max(index[b], index[c])) in mass,
        edge_data=lambda b, c: {"mass": mass[(min(index[b], index[c]), max(index[b], index[c]))]},
        relabel=False,
    )
    Q = nx.relabel_nodes(Q, index)
    pairs = _bottlenecks(G, clusters)

    if abstraction is not None:
        if pos is not None:
            raise ValueError("give pos or abstraction, not both")
        pos = _center_positions(G, abstraction)
    state_pos = None
    if pos is not None or grid_positions(G, coords) is not None:
        state_pos, _ = _positions(G, pos, coords)
    if state_pos is not None:
        where = {}
        for i, c in enumerate(clusters):
            pts = np.array([state_pos[v] for v in canonical_order(c)], dtype=float).reshape(-1, 2)
            where[i] = tuple(pts[((pts - pts.mean(axis=0)) ** 2).sum(axis=1).argmin()])
    else:
        where = _component_layout(Q)

    if ax is None:
        _, ax = plt.subplots(figsize=(7, 6), layout="constrained")
    order, color_of, glyph_of = cluster_styles(G, clusters, cmap=cmap)
    sizes = np.array([len(c) for c in clusters], dtype=float)
    biggest = _default_size(ax, where, list(where), False, fill=0.7, top=60) if len(where) > 1 else 2000.0
    area = biggest * (0.15 + 0.85 * sizes / max(sizes.max(), 1)) if len(sizes) else sizes
    edges = sorted(Q.edges(data="mass"), key=lambda e: (min(e[:2]), max(e[:2])))
    if edges:
        top = max(m for _, _, m in edges)
        segs = [(where[a], where[b]) for a, b, _ in edges]
        widths = [0.6 + 7.0 * m / top for _, _, m in edges]
        lines = LineCollection(segs, colors="0.45", linewidths=widths, alpha=0.75, zorder=1)
        lines.set_gid("ogahc_nx.cluster_edges")
        ax.add_collection(lines)
        if edge_labels:
            for a, b, m in edges:
                key = (min(a, b), max(a, b))
                nb = len(pairs.get(key, ()))
                (x0, y0), (x1, y1) = where[a], where[b]
                text = f"{nb}" if len(clusters) > LEGEND_LIMIT else f"c {m:.2g}\n{nb} boundary"
                ax.text((x0 + x1) / 2, (y0 + y1) / 2, text,
                        ha="center", va="center", fontsize="x-small", zorder=3,
                        bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.8))
    xy = np.array([where[i] for i in range(len(clusters))], dtype=float).reshape(-1, 2)
    nodes = ax.scatter(xy[:, 0], xy[:, 1], s=area, c=[color_of[i] for i in range(len(clusters))],
                       edgecolors="black", linewidths=0.8, zorder=2)
    nodes.set_gid("ogahc_nx.clusters")
    _draw_glyphs(ax, list(range(len(clusters))), xy, {i: i for i in range(len(clusters))},
                 glyph_of, area * 0.25)
    import matplotlib.patheffects as pe

    for i in range(len(clusters)):
        ax.annotate(f"{i}\n{_count(len(clusters[i]), 'state')}", xy[i], xytext=(0, 0),
                    textcoords="offset points", ha="center", va="center",
                    fontsize="x-small" if len(clusters) > 12 else "small", zorder=4,
                    path_effects=[pe.withStroke(linewidth=2.5, foreground="white")])
    ax.autoscale_view()
    ax.margins(0.12)
    if state_pos is not None:
        ax.set_aspect("equal", adjustable="datalim")
        if coords == "rowcol" and grid_positions(G, coords) is not None and pos is None:
            if not ax.yaxis_inverted():
                ax.invert_yaxis()
    ax.set_axis_off()
    if title is None:
        title = f"{_count(len(clusters), 'cluster')}, {_count(len(edges), 'connected pair')}"
    if title:
        ax.set_title(title)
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


def cluster_styles(G, clusters, *, cmap=None):
    """The colour and glyph of every cluster, as :func:`draw_partition` draws them.

    Clusters are ranked in the canonical order of their smallest state, so the styles do
    not depend on the order of ``clusters`` and stay put while clusters grow. Up to as
    many clusters as the palette has colours, the cluster of rank r gets colour r.
    Beyond, every cluster (in rank order) gets the first unused (colour, glyph) style
    whose colour no already styled neighbouring cluster (one joined by an edge of ``G``)
    has, if there is one.

    Parameters
    ----------
    G : networkx.Graph
    clusters : list of sets
    cmap : str or colormap, optional
        As for :func:`draw_partition`.

    Returns
    -------
    order : list of int
        Cluster indices by rank.
    color_of : dict
        ``{cluster index: hex colour}``.
    glyph_of : dict
        ``{cluster index: index into GLYPHS}`` (0: no glyph).

    Examples
    --------
    >>> import networkx as nx
    >>> from ogahc_nx.draw import cluster_styles
    >>> G = nx.path_graph(25)
    >>> order, colour, glyph = cluster_styles(G, [{i} for i in range(25)])
    >>> len({(colour[i], glyph[i]) for i in order}), max(glyph.values())
    (25, 1)
    >>> all(colour[i] != colour[i + 1] for i in range(24))
    True
    """
    firsts = [canonical_order(c)[0] for c in clusters]
    rank = {v: i for i, v in enumerate(canonical_order(firsts))}
    order = sorted(range(len(clusters)), key=lambda i: rank[firsts[i]])
    palette = _palette(cmap, len(clusters))
    n_colors = len(dict.fromkeys(palette))
    if len(clusters) <= n_colors:
        return order, {i: palette[r] for r, i in enumerate(order)}, {i: 0 for i in order}
    colours = list(dict.fromkeys(palette))
    label = {v: i for i, c in enumerate(clusters) for v in c}
    neighbours = {i: set() for i in order}
    for u, v in G.edges():
        a, b = label.get(u), label.get(v)
        if a is not None and b is not None and a != b:
            neighbours[a].add(b)
            neighbours[b].add(a)
    styles = [(c, g) for g in range(len(GLYPHS)) for c in range(len(colours))]
    used, color_of, glyph_of = set(), {}, {}
    for i in order:
        taken = {color_of[j] for j in neighbours[i] if j in color_of}
        free = [st for st in styles if st not in used]
        if not free:  # more clusters than styles: reuse them
            used.clear()
            free = styles
        pick = next((st for st in free if colours[st[0]] not in taken), free[0])
        used.add(pick)
        color_of[i], glyph_of[i] = colours[pick[0]], pick[1]
    return order, color_of, glyph_of


def _handle_label(h):
    return (h[0] if isinstance(h, tuple) else h).get_label()


def _draw_glyphs(ax, nodes, xy, label, glyph_of, size):
    """Overlay the glyphs of clusters styled past the first round of colours."""
    by_glyph = {}
    for k, v in enumerate(nodes):
        g = glyph_of.get(label.get(v), 0) if v in label else 0
        if g:
            by_glyph.setdefault(g, []).append(k)
    for g, idx in sorted(by_glyph.items()):
        m = GLYPHS[g]
        hollow = m in "o^svD"
        style = dict(c="none", edgecolors="black") if hollow else dict(c="black")
        art = ax.scatter(xy[idx, 0], xy[idx, 1], s=np.asarray(size)[idx] if np.ndim(size) else size,
                         marker=m, zorder=2.5,
                         linewidths=0.8, **style)
        art.set_gid(_GLYPHS_GID)
    return bool(by_glyph)


def _label_clusters(ax, clusters, positions, order):
    """Write each cluster's index at its state nearest the cluster's mean position."""
    import matplotlib.patheffects as pe

    for i in order:
        pts = np.array([positions[v] for v in clusters[i]], dtype=float).reshape(-1, 2)
        if not len(pts):
            continue
        centre = pts.mean(axis=0)
        x, y = pts[((pts - centre) ** 2).sum(axis=1).argmin()]
        ax.annotate(str(i), (x, y), ha="center", va="center", fontsize="small",
                    fontweight="bold", zorder=4,
                    path_effects=[pe.withStroke(linewidth=2.5, foreground="white")])


def _component_layout(Q):
    """Kamada-Kawai (distances 1 / mass) per connected component, components in a row-major grid."""
    comps = sorted((sorted(c) for c in nx.connected_components(Q)), key=lambda c: (-len(c), c))
    cols = max(1, math.ceil(math.sqrt(len(comps))))
    where = {}
    for k, comp in enumerate(comps):
        H = Q.subgraph(comp)
        if len(comp) == 1:
            local = {comp[0]: np.zeros(2)}
        else:
            dist = {(a, b): 1.0 / m if m > 0 else 1e9 for a, b, m in H.edges(data="mass")}
            D = nx.Graph()
            D.add_weighted_edges_from((a, b, d) for (a, b), d in dist.items())
            local = nx.kamada_kawai_layout(D, weight="weight")
        pts = np.array([local[v] for v in comp], dtype=float)
        pts -= pts.mean(axis=0)
        extent = np.abs(pts).max() or 1.0
        pts = 0.4 * pts / extent
        r, c = divmod(k, cols)
        for v, p in zip(comp, pts):
            where[v] = (float(c + p[0]), float(-r + p[1]))
    return where


def _center_positions(G, abstraction):
    center = getattr(abstraction, "center", None)
    if not callable(center):
        raise TypeError(
            f"abstraction must have a method center(state), got {type(abstraction).__name__}"
        )
    pos = {}
    for v in G:
        c = np.asarray(center(v), dtype=float).reshape(-1)
        pos[v] = (float(c[0]), float(c[1]) if c.size > 1 else 0.0)
    return pos


def _palette(cmap, n):
    import matplotlib as mpl
    from matplotlib.colors import ListedColormap, to_hex

    if cmap is None:
        colors = list(mpl.colormaps["tab10"].colors) if n <= 10 else list(KELLY_COLORS)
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
    return colors if cmap is None else [colors[i % len(colors)] for i in range(n)]


def _default_size(ax, positions, nodes, on_grid, *, fill=0.8, top=17):
    """Marker area (points²) that makes neighbouring states nearly touch."""
    n = max(len(nodes), 1)
    xy = np.array([positions[v] for v in nodes], dtype=float).reshape(-1, 2)
    fig = ax.figure
    bbox = ax.get_position()
    width_pt = bbox.width * fig.get_figwidth() * 72
    height_pt = bbox.height * fig.get_figheight() * 72
    if on_grid:
        spacing, fill, top = 1.0, 0.85, 40
    elif n < 2:
        return 300.0
    else:
        from scipy.spatial import cKDTree

        d = cKDTree(xy).query(xy, k=2)[0][:, 1]
        d = d[d > 0]
        spacing = float(np.median(d)) if d.size else 1.0
    span_x = np.ptp(xy[:, 0]) / spacing + 1
    span_y = np.ptp(xy[:, 1]) / spacing + 1
    side = fill * min(width_pt / span_x, height_pt / span_y)
    return float(np.clip(side, 1.5, top) ** 2)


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
    # thinner and fainter lines as the graph grows, so that the states stay visible
    crowd = min(1.0, 12.0 / math.sqrt(len(keys)))
    colors = np.zeros((len(keys), 4))
    colors[:, :3] = 0.3
    colors[:, 3] = (0.1 + 0.65 * scale) * max(crowd, 0.35)
    lines = LineCollection(segments, colors=colors, linewidths=(0.3 + 2.1 * scale) * max(crowd, 0.2),
                           zorder=1)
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


def _legend_handles(shape, clusters, ring, stars, unclustered, unclustered_label, *,
                    terminal=False):
    from matplotlib.lines import Line2D

    def marker(label, **kw):
        style = dict(marker=shape, ls="none", markersize=9, markerfacecolor="white",
                     markeredgecolor="none")
        style.update(kw)
        return Line2D([], [], label=label, **style)

    handles = []
    for entry in clusters:
        c, name = entry[0], entry[1]
        glyph = entry[2] if len(entry) > 2 else 0
        base = marker(name, markerfacecolor=c)
        if glyph:
            handles.append((base, _glyph_line(glyph)))
        else:
            handles.append(base)
    if unclustered:
        handles.append(marker(unclustered_label, markerfacecolor=_UNCLUSTERED))
    if ring:
        handles.append(marker("boundary state", markeredgecolor="black", markeredgewidth=1.5))
    if stars:
        handles.append(marker("betweenness maximum", marker="*", markersize=12,
                              markeredgecolor="black", markeredgewidth=0.8))
    if terminal:
        handles.append(marker("terminal state", marker="X", markersize=8,
                              markerfacecolor="black", markeredgecolor="white"))
    return handles


def _glyph_line(glyph):
    from matplotlib.lines import Line2D

    return Line2D([], [], ls="none", marker=GLYPHS[glyph], markersize=5,
                  markerfacecolor="none" if GLYPHS[glyph] in "o^svD" else "black",
                  markeredgecolor="black", markeredgewidth=1.0)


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
