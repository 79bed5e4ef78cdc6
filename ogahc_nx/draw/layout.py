"""Where states are drawn: grid cells, abstract states at their centres, or a layout.

Internal to :mod:`ogahc_nx.draw` (:func:`grid_positions` is public there).
"""
import math
from collections.abc import Mapping
from numbers import Real

import networkx as nx
import numpy as np

from ..errors import ParameterError
from ..partitions import canonical_order

__all__ = ["grid_positions", "grid_shape_cells", "cluster_layout", "KAMADA_KAWAI_LIMIT"]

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
    check_coords(coords)
    pos = {}
    for v in nodes:
        if not (isinstance(v, tuple) and len(v) == 2 and all(is_real(x) for x in v)):
            return None
        pos[v] = (v[1], v[0]) if coords == "rowcol" else (v[0], v[1])
    return pos if pos else None


def grid_shape_cells(nodes, shape):
    """The cell ``(row, col)`` of every integer state of a ``rows x cols`` grid.

    State ``s`` is the cell at row ``s // cols``, column ``s % cols`` (row-major, as
    FrozenLake, Taxi's positions or ``numpy.ravel_multi_index`` number them). The result
    is what :attr:`ogahc_nx.analysis.AnalysisResult.cells` holds, so the pictures draw the
    states as a map: ``result.cells = grid_shape_cells(result.graph, (8, 8))``.

    Parameters
    ----------
    nodes : iterable of int
        The states.
    shape : (int, int)
        ``(rows, cols)``, both positive.

    Returns
    -------
    dict
        ``{state: (row, col)}``.

    Raises
    ------
    ogahc_nx.errors.ParameterError
        For a bad ``shape``, or a state that is not an integer in ``0 .. rows*cols - 1``
        (the message names the state).

    Examples
    --------
    >>> from ogahc_nx.draw import grid_shape_cells
    >>> grid_shape_cells([0, 5, 7], (2, 4))
    {0: (0, 0), 5: (1, 1), 7: (1, 3)}
    >>> grid_shape_cells([0, 8], (2, 4))
    Traceback (most recent call last):
    ...
    ogahc_nx.errors.ParameterError: grid shape 2 x 4: state 8 is outside the grid (states 0 to 7)
    """
    try:
        rows, cols = (int(x) for x in shape)
        ok = rows >= 1 and cols >= 1 and all(float(x) == int(x) for x in shape)
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise ParameterError(
            f"grid shape must be two positive integers (rows, cols), got {shape!r}")
    n = rows * cols
    cells = {}
    for s in nodes:
        if isinstance(s, bool) or not isinstance(s, (int, np.integer)):
            raise ParameterError(f"grid shape {rows} x {cols}: state {s!r} is not an integer; "
                                 f"a grid shape places integer states only")
        if not 0 <= s < n:
            raise ParameterError(f"grid shape {rows} x {cols}: state {s!r} is outside the grid "
                                 f"(states 0 to {n - 1})")
        cells[s] = (int(s) // cols, int(s) % cols)
    return cells


def cluster_layout(G, partition, *, weights=None):
    """Positions that show the clusters: the cluster graph first, then each cluster's states.

    The clusters are placed by a layout of the cluster graph (one node per cluster; two
    clusters joined by a transition are drawn closer the larger their connectivity mass
    and the smaller they are). Each cluster's states are then laid out (the layout of its
    induced subgraph, undirected) in a disc around its place, of a radius that grows with
    the square root of its size, but stays below 0.45 of the distance to the nearest
    other cluster, so the clusters never overlap. States of ``G`` in no cluster are laid
    out as one more cluster. The positions depend only on the graph and the partition,
    not on the order of nodes, edges or clusters.

    Parameters
    ----------
    G : networkx.Graph
        The (sample transition) graph.
    partition : list of sets
        Clusters of states of ``G``.
    weights : mapping, optional
        ``{(u, v): weight}`` of the edges, summed into the connectivity masses between
        clusters (e.g. :func:`ogahc_nx.edge_weights`); by default every edge weighs 1.

    Returns
    -------
    dict
        ``{state: (x, y)}``.

    Examples
    --------
    >>> import networkx as nx
    >>> from ogahc_nx.draw import cluster_layout
    >>> G = nx.barbell_graph(5, 0)
    >>> pos = cluster_layout(G, [set(range(5)), set(range(5, 10))])
    >>> sorted(pos) == list(range(10))
    True
    >>> max(pos[v][0] for v in range(5)) < min(pos[v][0] for v in range(5, 10))
    True
    """
    clusters = [canonical_order(c) for c in partition if c]
    covered = set().union(*clusters)
    rest = [v for v in canonical_order(G) if v not in covered]
    if rest:
        clusters.append(rest)
    if not clusters:
        return {}
    rank = {v: r for r, v in enumerate(canonical_order([c[0] for c in clusters]))}
    clusters.sort(key=lambda c: rank[c[0]])
    label = {v: i for i, c in enumerate(clusters) for v in c}
    w = weights if weights is not None else {e: 1.0 for e in G.edges()}
    mass = {}
    for (u, v), x in w.items():
        a, b = label.get(u), label.get(v)
        if a is None or b is None or a == b or not x:
            continue
        key = (min(a, b), max(a, b))
        mass[key] = mass.get(key, 0.0) + float(x)
    k = len(clusters)
    root = np.sqrt([len(c) for c in clusters])
    centres = _cluster_centres(k, mass, root)
    if k > 1:
        from scipy.spatial import cKDTree

        d = cKDTree(centres).query(centres, k=2)[0][:, 1]
        d = np.where(d > 0, d, np.median(d[d > 0]) if (d > 0).any() else 1.0)
        unit = float(np.median(0.45 * d / root))
        radius = np.minimum(unit * root, 0.45 * d)
    else:
        radius = np.ones(1)
    U = G.to_undirected(as_view=True) if G.is_directed() else G
    pos = {}
    for i, c in enumerate(clusters):
        pts = _local_layout(U, c)
        pts -= pts.mean(axis=0)
        extent = np.sqrt((pts ** 2).sum(axis=1)).max()
        if extent > 0:
            pts *= radius[i] / extent
        for v, p in zip(c, pts + centres[i]):
            pos[v] = (float(p[0]), float(p[1]))
    return pos


def _cluster_centres(k, mass, root):
    """Places of ``k`` clusters: Kamada-Kawai with edge lengths from sizes and masses.

    Two clusters joined by a transition should lie ``(√|A| + √|B|)(1.5 - m/(2 m_max))``
    apart (m their connectivity mass). Connected components of the cluster graph are laid
    out one by one, in those units, and packed in rows, largest first.
    """
    top = max(mass.values()) if mass else 1.0
    Q = nx.Graph()
    Q.add_nodes_from(range(k))
    for (a, b), m in sorted(mass.items()):
        Q.add_edge(a, b, length=(root[a] + root[b]) * (1.5 - 0.5 * m / top))
    comps = sorted((sorted(c) for c in nx.connected_components(Q)), key=lambda c: (-len(c), c))
    gap = float(np.median([x for _, _, x in Q.edges(data="length")])) if mass else 2 * root.max()
    pieces = []
    for comp in comps:
        pts = _component_centres(Q.subgraph(comp), comp)
        pad = root[comp][:, None] * np.ones((1, 2))  # room for the cluster around its place
        lo, hi = (pts - pad).min(axis=0), (pts + pad).max(axis=0)
        pieces.append((comp, pts - lo, hi - lo))
    total = sum(float(np.prod(size + gap)) for _, _, size in pieces)
    width = max(np.sqrt(total) * 1.2, max(size[0] for _, _, size in pieces))
    centres = np.zeros((k, 2))
    x = y = row_height = 0.0
    for comp, pts, size in pieces:
        if x > 0 and x + size[0] > width:
            x, y, row_height = 0.0, y - row_height - gap, 0.0
        centres[comp] = pts + np.array([x, y - size[1]])
        x += size[0] + gap
        row_height = max(row_height, size[1])
    return centres


def _component_centres(H, comp):
    """Places of the clusters ``comp`` of one connected component ``H``, in length units."""
    if len(comp) == 1:
        return np.zeros((1, 2))
    if len(comp) == 2:
        return np.array([[0.0, 0.0], [H.edges[comp[0], comp[1]]["length"], 0.0]])
    if len(comp) > KAMADA_KAWAI_LIMIT:
        U = nx.Graph()
        U.add_nodes_from(comp)
        U.add_edges_from(sorted(H.edges()))
        pos = _force_layout(U)
    else:
        pos = nx.kamada_kawai_layout(H, dist=dict(nx.shortest_path_length(H, weight="length")))
    pts = np.array([pos[i] for i in comp], dtype=float)
    want = np.array([x for _, _, x in H.edges(data="length")])
    index = {v: j for j, v in enumerate(comp)}
    got = np.array([np.linalg.norm(pts[index[u]] - pts[index[v]]) for u, v in H.edges()])
    return pts * (want.mean() / got.mean() if got.mean() > 0 else 1.0)


def _filled_distances(H, weight):
    """Shortest-path lengths of ``H``, pairs in different components at the longest plus one."""
    dist = dict(nx.shortest_path_length(H, weight=weight))
    longest = max((d for row in dist.values() for d in row.values()), default=0.0)
    far = longest + (1.0 if weight is None else longest * 0.5 + 1.0)
    return {u: {v: dist[u].get(v, far) for v in H} for u in H}


def _local_layout(U, nodes):
    """A layout of the subgraph of ``U`` induced by ``nodes`` (in that order), as an array."""
    if len(nodes) == 1:
        return np.zeros((1, 2))
    if len(nodes) == 2:
        return np.array([[-1.0, 0.0], [1.0, 0.0]])
    index = {v: i for i, v in enumerate(nodes)}
    H = nx.Graph()
    H.add_nodes_from(range(len(nodes)))
    H.add_edges_from(sorted((min(index[u], index[v]), max(index[u], index[v]))
                            for u, v in U.subgraph(nodes).edges() if u != v))
    if len(H) <= KAMADA_KAWAI_LIMIT:
        pos = nx.kamada_kawai_layout(H, dist=_filled_distances(H, None))
    else:
        pos = _force_layout(H)
    return np.array([pos[i] for i in range(len(nodes))], dtype=float)


def is_real(x):
    return isinstance(x, Real) and not isinstance(x, bool) and math.isfinite(x)


def check_coords(coords):
    if coords not in _COORDS:
        raise ValueError(f"coords must be one of {_COORDS}, got {coords!r}")


def node_positions(G, pos, coords):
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


def center_positions(G, abstraction):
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


def component_layout(Q):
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


def default_size(ax, positions, nodes, on_grid, *, fill=0.8, top=17):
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
