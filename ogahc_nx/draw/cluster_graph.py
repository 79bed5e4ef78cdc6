"""Drawing the cluster graph: one node per cluster, edges weighted by connectivity mass."""
import networkx as nx
import numpy as np

from ..absorbing import movement_graph
from ..boundaries import bottlenecks as _bottlenecks
from ..partitions import canonical_order, check_partition
from ..weights import edge_weights
from .layout import (center_positions, check_coords, component_layout, default_size,
                     node_positions, grid_positions)
from .styles import LABEL_LIMIT, LEGEND_LIMIT, count_items, draw_glyphs, cluster_styles

__all__ = ["draw_cluster_graph"]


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
    terminal_states=None,
):
    r"""Draw the cluster graph: one node per cluster, edges weighted by connectivity mass.

    The quotient graph of ``G`` by the partition (as :func:`networkx.quotient_graph`):
    node :math:`A` is drawn with an area proportional to :math:`|A|` and labelled with
    its index and size; clusters :math:`A, B` joined by a transition are joined by a line
    whose width is proportional to :math:`c(A, B) + c(B, A)`
    (:func:`ogahc_nx.connectivity_mass`) and which is labelled with that mass and the
    number of boundary states :math:`|b_G(A, B)|` (:func:`ogahc_nx.bottlenecks`; only
    the number beyond :data:`LEGEND_LIMIT` clusters). Beyond :data:`LABEL_LIMIT`
    clusters nothing is labelled: the nodes and lines alone, drawn in seconds. The
    picture stays readable however many states the clusters hold.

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
        ``nx.kamada_kawai_layout`` of each connected component of the cluster graph (hop
        distances), the components side by side.
    ax : matplotlib.axes.Axes, optional
    weights : {"uniform", "on_policy", "off_policy"} or mapping, default "off_policy"
        Edge weights of the connectivity mass.
    cmap : optional
        Cluster colours, as for :func:`draw_partition` (the same colours for the same
        clusters).
    title : str, optional
        By default the numbers of clusters and of connected cluster pairs.
    edge_labels : bool, default True
        Label the edges with mass and boundary size (up to :data:`LABEL_LIMIT` clusters).
    terminal_states : collection of states, optional
        Leave the transitions into and out of these states out of the masses and
        boundaries (entering a terminal state is not crossing a door), as
        :func:`ogahc_nx.analysis.analyse_transitions` does.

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
    check_coords(coords)
    clusters = check_partition(partition, G)
    label = {v: i for i, c in enumerate(clusters) for v in c}
    w = edge_weights(G, weights) if G.is_directed() else {e: 1 for e in G.edges()}
    moves = movement_graph(G, terminal_states)
    if terminal_states:
        w = {(u, v): x for (u, v), x in w.items() if moves.has_edge(u, v)}
    mass = {}
    for (u, v), x in w.items():
        a, b = label.get(u), label.get(v)
        if a is None or b is None or a == b:
            continue
        key = (min(a, b), max(a, b))
        mass[key] = mass.get(key, 0.0) + float(x)
    # The quotient graph by the partition, from the masses summed in one pass over the
    # edges (nx.quotient_graph tests every pair of clusters: minutes for thousands).
    Q = nx.Graph()
    Q.add_nodes_from(range(len(clusters)))
    Q.add_edges_from((a, b, {"mass": m}) for (a, b), m in mass.items())
    texts = len(clusters) <= LABEL_LIMIT
    pairs = _bottlenecks(moves, clusters) if edge_labels and texts else {}

    if abstraction is not None:
        if pos is not None:
            raise ValueError("give pos or abstraction, not both")
        pos = center_positions(G, abstraction)
    state_pos = None
    if pos is not None or grid_positions(G, coords) is not None:
        state_pos, _ = node_positions(G, pos, coords)
    if state_pos is not None:
        where = {}
        for i, c in enumerate(clusters):
            pts = np.array([state_pos[v] for v in canonical_order(c)], dtype=float).reshape(-1, 2)
            where[i] = tuple(pts[((pts - pts.mean(axis=0)) ** 2).sum(axis=1).argmin()])
    else:
        where = component_layout(Q)

    if ax is None:
        _, ax = plt.subplots(figsize=(7, 6), layout="constrained")
    order, color_of, glyph_of = cluster_styles(G, clusters, cmap=cmap)
    sizes = np.array([len(c) for c in clusters], dtype=float)
    biggest = default_size(ax, where, list(where), False, fill=0.7, top=60) if len(where) > 1 else 2000.0
    area = biggest * (0.15 + 0.85 * sizes / max(sizes.max(), 1)) if len(sizes) else sizes
    edges = sorted(Q.edges(data="mass"), key=lambda e: (min(e[:2]), max(e[:2])))
    if edges:
        top = max(m for _, _, m in edges)
        segs = [(where[a], where[b]) for a, b, _ in edges]
        widths = [0.6 + 7.0 * m / top for _, _, m in edges]
        lines = LineCollection(segs, colors="0.45", linewidths=widths, alpha=0.75, zorder=1)
        lines.set_gid("ogahc_nx.cluster_edges")
        ax.add_collection(lines)
        if edge_labels and texts:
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
    draw_glyphs(ax, list(range(len(clusters))), xy, {i: i for i in range(len(clusters))},
                 glyph_of, area * 0.25)
    import matplotlib.patheffects as pe

    for i in range(len(clusters) if texts else 0):
        ax.annotate(f"{i}\n{count_items(len(clusters[i]), 'state')}", xy[i], xytext=(0, 0),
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
        title = f"{count_items(len(clusters), 'cluster')}, {count_items(len(edges), 'connected pair')}"
    if title:
        ax.set_title(title)
    return ax
