"""Drawing a partition: states coloured by cluster, boundary states ringed, maxima starred."""
import math

import networkx as nx
import numpy as np

from ..absorbing import movement_graph
from ..boundaries import bottlenecks as _bottlenecks
from ..partitions import canonical_order, check_partition
from ..weights import edge_weights
from .layout import (center_positions, check_coords, default_size, node_positions, cluster_layout,
                     grid_positions)
from .styles import (LABEL_LIMIT, LEGEND_LIMIT, UNCLUSTERED, count_items, draw_glyphs, handle_label,
                     label_clusters, legend_handles, cluster_styles)

__all__ = ["draw_partition"]

_STATES_GID = "ogahc_nx.states"
_MAXIMA_GID = "ogahc_nx.betweenness"
_EDGES_GID = "ogahc_nx.edges"
_TERMINAL_GID = "ogahc_nx.terminal"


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
        state is a pair of numbers (see ``coords``), else :func:`cluster_layout`: the
        cluster graph laid out first, then each cluster's states around its place.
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
        Legend for the markers and the clusters (up to :data:`LEGEND_LIMIT` clusters, in
        the numeric order of their indices).
    terminal_states : collection of states, optional
        Mark these states with a black cross (e.g. the holes and the goal of FrozenLake);
        the boundary states ringed by ``bottlenecks=True`` are then taken over the moves
        between the other states, as :func:`ogahc_nx.analysis.analyse_transitions` does.
    abstraction : object with ``center(state)``, optional
        Draw every state at ``abstraction.center(state)`` (its first two coordinates):
        the abstract states of a :class:`~ogahc_nx.GridAbstraction` or
        :class:`~ogahc_nx.KMeansAbstraction` appear where they are in the observation
        space, so a maze looks like the maze.
    labels : bool, optional
        Write each cluster's number at its most central state. By default when the
        legend cannot list the clusters (more than :data:`LEGEND_LIMIT`) or is off, up
        to :data:`LABEL_LIMIT` clusters (beyond, the numbers would cover the picture and
        take most of the drawing time).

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
    check_coords(coords)
    clusters = check_partition(partition, G)
    if abstraction is not None:
        if pos is not None:
            raise ValueError("give pos or abstraction, not both")
        pos = center_positions(G, abstraction)
    elif pos is None and len(G) and grid_positions(G, coords) is None:
        pos = cluster_layout(G, clusters,
                             weights=edge_weights(G, weights) if G.is_directed() and weights
                             else None)
    positions, on_grid = node_positions(G, pos, coords)
    if ax is None:
        width = 7.5 if legend else 6.0
        _, ax = plt.subplots(figsize=(width, 5 if on_grid else 6), layout="constrained")

    order, color_of, glyph_of = cluster_styles(G, clusters, cmap=cmap)
    label = {v: i for i, c in enumerate(clusters) for v in c}

    if bottlenecks is True:
        ringed = set().union(*_bottlenecks(movement_graph(G, terminal_states), clusters).values())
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
    size = node_size if node_size is not None else default_size(ax, positions, nodes, on_grid)

    _draw_edges(ax, G, positions, weights)
    xy = np.array([positions[v] for v in nodes], dtype=float).reshape(n, 2)
    from matplotlib.colors import to_rgba

    face = np.array(
        [to_rgba(color_of[label[v]]) if v in label else to_rgba(UNCLUSTERED) for v in nodes]
    ).reshape(n, 4)
    edge = np.array([(0, 0, 0, 1) if v in ringed else (0, 0, 0, 0) for v in nodes]).reshape(n, 4)
    ring_width = max(0.35 if size < 40 else 0.8, math.sqrt(size) / 7)  # thin rings on tiny cells
    states = ax.scatter(
        xy[:, 0], xy[:, 1], s=size, c=face, marker=shape, edgecolors=edge,
        linewidths=ring_width, zorder=2,
    )
    states.set_gid(_STATES_GID)
    glyph_size = max(size * 0.35, 4)
    draw_glyphs(ax, nodes, xy, label, glyph_of, glyph_size)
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
        labels = (not legend or len(clusters) > LEGEND_LIMIT) and len(clusters) <= LABEL_LIMIT
    if labels:
        label_clusters(ax, clusters, positions, order)
    if title is None:
        title = f"{count_items(len(clusters), 'cluster')}, {count_items(len(ringed), 'boundary state')}"
        if maxima:
            title += f"\n{count_items(len(maxima), 'betweenness maximum', 'betweenness maxima')}"
    if title:
        ax.set_title(title)
    if legend:
        entries = ([(color_of[i], f"cluster {i}", glyph_of[i]) for i in range(len(clusters))]
                   if len(clusters) <= LEGEND_LIMIT else [])
        handles = legend_handles(
            shape, entries, bool(ringed), bool(maxima), len(label) < n, "unclustered",
            terminal=bool(terminal),
        )
        if handles:
            from matplotlib.legend_handler import HandlerTuple

            ax.legend(handles=handles, labels=[handle_label(h) for h in handles],
                      loc="upper left", bbox_to_anchor=(1.01, 1),
                      borderaxespad=0, fontsize="small", frameon=False,
                      ncols=1 if len(handles) <= 14 else 2,
                      handler_map={tuple: HandlerTuple(ndivide=1)})
    return ax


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
    from ..baselines import betweenness_bottlenecks, maxima_records

    if betweenness is True:
        records = betweenness_bottlenecks(G)
    else:
        records = maxima_records(G, betweenness)
    return [r.state for r in records]
