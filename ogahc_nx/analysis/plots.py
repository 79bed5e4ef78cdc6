"""The pictures of an analysis: ``partition.png``, ``clusters.png``, ``profile.png``, ``online.png``."""
from numbers import Real

import networkx as nx

from .summary import count

__all__ = ["plot_skipped", "plot_partition", "plot_clusters", "plot_online", "plot_profile",
           "PLOT_LIMIT_LAYOUT", "PLOT_DPI",
           "PLOT_LIMIT_GRID"]


#: Without grid coordinates, graphs larger than this are not drawn (the layout is slow:
#: about 5 s for 5,000 states in 25 clusters, 20 s if they were one cluster).
PLOT_LIMIT_LAYOUT = 6000
#: Dots per inch of ``partition.png`` and ``clusters.png``: a picture of a graph without
#: positions is 8.5 x 7 inches, about 935 x 770 pixels (cut to what is drawn).
PLOT_DPI = 110
#: With grid coordinates, graphs larger than this are not drawn.
PLOT_LIMIT_GRID = 40000


def plot_skipped(result):
    """Why the plots of ``result`` are not drawn (too many states), or None.

    Graphs with more than :data:`PLOT_LIMIT_GRID` states on a grid, or more than
    :data:`PLOT_LIMIT_LAYOUT` without grid coordinates, would take too long to draw.

    Examples
    --------
    >>> from ogahc_nx.analysis import analyse_transitions
    >>> from ogahc_nx.analysis.plots import plot_skipped
    >>> moves = [(s, d, s + d) for s in range(7) for d in (-1, 1) if 0 <= s + d < 7]
    >>> plot_skipped(analyse_transitions(moves, n_clusters=2)) is None
    True
    """
    n = result.graph.number_of_nodes()
    grid = result.cells is not None or result.abstraction is not None or all(
        isinstance(v, tuple) and len(v) == 2 and all(isinstance(x, Real) for x in v)
        for v in result.graph
    )
    limit = PLOT_LIMIT_GRID if grid else PLOT_LIMIT_LAYOUT
    if n > limit:
        return (f"plots skipped: {n} states {'on a grid' if grid else 'without grid coordinates'}"
                f" (more than {limit} would take too long to draw)")
    return None


def _drawable(result):
    """Graph, partition, maxima and coords as drawn (integer map states as (row, col))."""
    G, P, maxima, coords = result.graph, result.partition, result.betweenness, "xy"
    if result.cells is not None:
        cells = result.cells
        G = nx.relabel_nodes(G, cells, copy=True)
        P = [frozenset(cells[v] for v in c) for c in P]
        maxima = None if maxima is None else [(cells[m.state], m.score) for m in maxima]
        coords = "rowcol"
    return G, P, maxima, coords


def _terminal(result):
    cells = result.cells
    return {cells[v] if cells else v for v in result.terminal_states} or None


def plot_partition(result, path, title):
    """Draw the clusters, boundary states and betweenness maxima of ``result`` to ``path``.

    States that are pairs of numbers (or have ``result.cells``, e.g. from
    :func:`ogahc_nx.draw.grid_shape_cells`) are drawn as grid cells, others with
    :func:`ogahc_nx.draw.cluster_layout` (the clusters first, then their states);
    ``title`` (optional) prefixes the plot's title.

    Examples
    --------
    >>> import os, tempfile
    >>> from ogahc_nx.analysis import analyse_transitions
    >>> from ogahc_nx.analysis.plots import plot_partition
    >>> moves = [(s, d, s + d) for s in range(7) for d in (-1, 1) if 0 <= s + d < 7]
    >>> path = os.path.join(tempfile.mkdtemp(), "partition.png")
    >>> plot_partition(analyse_transitions(moves, n_clusters=2), path, "corridor")
    >>> os.path.getsize(path) > 0
    True
    """
    from matplotlib.figure import Figure

    from ..draw import draw_partition

    from ..draw import grid_positions

    G, P, maxima, coords = _drawable(result)
    grid = result.abstraction is None and grid_positions(G, coords) is not None
    if grid:
        xs = [v[1] if coords == "rowcol" else v[0] for v in G]
        ys = [v[0] if coords == "rowcol" else v[1] for v in G]
        w, h = max(xs) - min(xs) + 1, max(ys) - min(ys) + 1
        cell = min(0.6, 6.5 / max(w, h))
        size = (max(w * cell, 2.5) + 2.4, max(h * cell, 2.0) + 1.3)
    else:
        size = (8.5, 7.0)
    fig = Figure(figsize=size, layout="constrained")
    ax = fig.add_subplot()
    n_max = 0 if maxima is None else len(maxima)
    head = f"{title}: " if title else ""
    text = (f"{head}{count(len(P), 'cluster')}, "
            f"{count(len(result.boundary_states), 'boundary state')} (ringed)"
            + (f"\n{count(n_max, 'betweenness maximum', 'betweenness maxima')} (stars)"
               if maxima is not None else ""))
    cells = result.cells
    ringed = {cells[v] if cells else v for v in result.boundary_states}
    draw_partition(G, P, ax=ax, coords=coords, betweenness=maxima or False, title=text,
                   bottlenecks=ringed, terminal_states=_terminal(result),
                   abstraction=result.abstraction)
    if grid:  # room for the markers of the outermost cells
        ax.set_xlim(min(xs) - 0.7, max(xs) + 0.7)
        lo, hi = min(ys) - 0.7, max(ys) + 0.7
        ax.set_ylim((hi, lo) if coords == "rowcol" else (lo, hi))
    fig.savefig(path, dpi=PLOT_DPI, bbox_inches="tight")


def plot_clusters(result, path, title):
    """Draw the cluster graph of ``result`` (:func:`ogahc_nx.draw.draw_cluster_graph`) to ``path``.

    Examples
    --------
    >>> import os, tempfile
    >>> from ogahc_nx.analysis import analyse_transitions
    >>> from ogahc_nx.analysis.plots import plot_clusters
    >>> moves = [(s, d, s + d) for s in range(7) for d in (-1, 1) if 0 <= s + d < 7]
    >>> path = os.path.join(tempfile.mkdtemp(), "clusters.png")
    >>> plot_clusters(analyse_transitions(moves, n_clusters=2), path, "corridor")
    >>> os.path.getsize(path) > 0
    True
    """
    from matplotlib.figure import Figure

    from ..draw import draw_cluster_graph

    G, P, _, coords = _drawable(result)
    n = len(P)
    side = 5.5 if n <= 12 else 7.5 if n <= 30 else 9.5
    fig = Figure(figsize=(side, side * 0.85), layout="constrained")
    ax = fig.add_subplot()
    head = f"{title}: " if title else ""
    draw_cluster_graph(G, P, ax=ax, coords=coords, abstraction=result.abstraction,
                       terminal_states=_terminal(result),
                       weights=result.parameters.get("weights") or "off_policy",
                       title=f"{head}{count(n, 'cluster')}: size ~ states, "
                             "line ~ connectivity mass c(A, B)")
    fig.savefig(path, dpi=PLOT_DPI, bbox_inches="tight")


def plot_online(result, path, title):
    """Draw the OGAHC partitions over time of an online ``result`` to ``path``.

    Examples
    --------
    >>> import os, tempfile
    >>> from ogahc_nx.analysis import analyse_transitions
    >>> from ogahc_nx.analysis.plots import plot_online
    >>> moves = [(s, d, s + d) for s in range(7) for d in (-1, 1) if 0 <= s + d < 7]
    >>> result = analyse_transitions(moves * 2, online_every=12)
    >>> path = os.path.join(tempfile.mkdtemp(), "online.png")
    >>> plot_online(result, path, None)
    >>> os.path.getsize(path) > 0
    True
    """
    import matplotlib.pyplot as plt

    from ..draw import draw_online

    G, _, _, coords = _drawable(result)
    history = result.history
    if result.cells is not None:
        cells = result.cells
        from ..online import UpdateRecord

        history = [UpdateRecord(r.n_transitions, [frozenset(cells[v] for v in c) for c in r.partition],
                                r.seconds) for r in history]
    head = f"{title}: " if title else ""
    fig = draw_online(history, G, coords=coords,
                      suptitle=f"{head}OGAHC partitions over time (every "
                               f"{result.parameters['online_every']} transitions)")
    try:
        fig.savefig(path, dpi=100, bbox_inches="tight")
    finally:
        plt.close(fig)


def plot_profile(result, path, title):
    """``profile.png``: clusters and door ratio against ψ, the stop taken marked."""
    import matplotlib.pyplot as plt

    from ..draw import draw_profile

    p = result.parameters
    fixed = p["psi"] if p["psi"] != "auto" and p["n_clusters"] is None else None
    axes = draw_profile(result.stop, psi=fixed,
                        title=None if not title else f"{title}: where to stop")
    fig = axes[0].figure
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
