"""Where states are drawn: grid cells, abstract states at their centres, or a layout.

Internal to :mod:`ogahc_nx.draw` (:func:`grid_positions` is public there).
"""
import math
from collections.abc import Mapping
from numbers import Real

import networkx as nx
import numpy as np


__all__ = ["grid_positions", "KAMADA_KAWAI_LIMIT"]

#: Graphs up to this many nodes are laid out with Kamada-Kawai, larger ones with spring.
KAMADA_KAWAI_LIMIT = 300
#: Beyond this many nodes the spring layout runs fewer iterations (see ``_force_layout``).
SPRING_ITERATIONS_LIMIT = 1000

_COORDS = ("xy", "rowcol")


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
            positions = _force_layout(U)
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


def _force_layout(U):
    """Kamada-Kawai up to :data:`KAMADA_KAWAI_LIMIT` nodes, else ``spring_layout(seed=0)``.

    NetworkX's spring layout minimises an all-pairs energy beyond 500 nodes (seconds per
    iteration at 3,000): beyond :data:`SPRING_ITERATIONS_LIMIT` nodes it runs 15
    iterations instead of 50, enough for the picture, a third of the time.
    """
    if len(U) <= KAMADA_KAWAI_LIMIT:
        return nx.kamada_kawai_layout(U)
    if len(U) <= SPRING_ITERATIONS_LIMIT:
        return nx.spring_layout(U, seed=0)
    start = nx.spectral_layout(U)  # a start that already has the graph's shape
    return nx.spring_layout(U, pos=start, seed=0, iterations=15)


def _component_layout(Q):
    """Kamada-Kawai (hop distances) per connected component, components in a row-major grid.

    A component of more than :data:`KAMADA_KAWAI_LIMIT` clusters is laid out by
    :func:`_force_layout` with a spring layout instead (Kamada-Kawai's all-pairs energy
    took minutes for thousands of clusters), as :func:`draw_partition` lays out states.
    """
    comps = sorted((sorted(c) for c in nx.connected_components(Q)), key=lambda c: (-len(c), c))
    cols = max(1, math.ceil(math.sqrt(len(comps))))
    where = {}
    for k, comp in enumerate(comps):
        H = Q.subgraph(comp)
        if len(comp) == 1:
            local = {comp[0]: np.zeros(2)}
        else:
            # hop distances: lines of one length, the mass is shown by their width
            local = _force_layout(nx.Graph(H.edges()))
        pts = np.array([local[v] for v in comp], dtype=float)
        pts -= pts.mean(axis=0)
        extent = np.abs(pts).max() or 1.0
        pts = 0.4 * pts / extent
        r, c = divmod(k, cols)
        for v, p in zip(comp, pts):
            where[v] = (float(c + p[0]), float(-r + p[1]))
    return where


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
