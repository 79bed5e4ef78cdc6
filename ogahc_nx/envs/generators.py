r"""Random cluster-grid connectivity graphs (Section 4).

The randomly generated MDPs of the cluster accordance analysis live on a
``size`` × ``size`` grid of states :math:`(x, y)`. Their implicit connectivity graph
:math:`G_c` is built from a random partition of the grid into ``n_clusters`` regions
(a Voronoi partition around uniformly drawn centres): 4-neighbours in the same region
are connected, and every pair of adjacent regions is joined by exactly one randomly
drawn "door" edge. The regions are the ground-truth partition that a skill discovery
method should recover.

States are encoded as integers by ``index = x * size + y`` (row-major order of the
grid), see :func:`encode_grid_state` and :func:`decode_grid_state`.
"""

import networkx as nx
import numpy as np
from networkx.utils import np_random_state
from scipy import ndimage

from ..validation import check_arguments

__all__ = [
    "GRID_ACTIONS",
    "cluster_grid",
    "cluster_grid_transitions",
    "encode_grid_state",
    "decode_grid_state",
]

#: The four actions of the cluster-grid MDPs, as ``(dx, dy)``; action ``i`` is
#: ``GRID_ACTIONS[i]``.
GRID_ACTIONS = ((-1, 0), (1, 0), (0, -1), (0, 1))

_FOUR_CONNECTED = ndimage.generate_binary_structure(2, 1)



def random_integers(rng, high, size):
    """Uniform integers in ``[0, high)`` from a ``RandomState`` or a ``Generator``.

    Shared by the environments' samplers (public within :mod:`ogahc_nx.envs`, not
    re-exported): NumPy names the method ``integers`` on a ``Generator`` and ``randint``
    on the legacy ``RandomState`` that ``@np_random_state`` may pass.

    Examples
    --------
    >>> import numpy as np
    >>> from ogahc_nx.envs.generators import random_integers
    >>> random_integers(np.random.default_rng(0), 4, 3).tolist()
    [3, 2, 2]
    """
    if hasattr(rng, "integers"):
        return rng.integers(0, high, size=size)
    return rng.randint(0, high, size=size)


@np_random_state("seed")
def cluster_grid(size=20, n_clusters=7, *, seed=None):
    r"""Connectivity graph :math:`G_c` and ground-truth partition of a random cluster grid.

    This is the construction of Section 4 of [1]_: ``n_clusters`` distinct centres are
    drawn uniformly from the ``size`` × ``size`` grid cells, every cell joins the cluster
    of its closest centre (Euclidean distance, ties broken uniformly at random), cells
    that are 4-neighbours in the same cluster are connected, and for every pair of
    adjacent clusters one randomly drawn pair of 4-neighbours, one cell in each cluster,
    is connected as well (the "door" between them).

    Parameters
    ----------
    size : int, default 20
        Side length of the grid; the states are ``(x, y)`` with ``0 <= x, y < size``.
    n_clusters : int, default 7
        Number of centres (clusters), at most ``size ** 2``.
    seed : int, random_state or None, default None
        Indicator of random number generation state (a NumPy ``RandomState`` or
        ``Generator`` is accepted as well). The same seed gives the same output.

    Returns
    -------
    Gc : networkx.Graph
        Nodes are the ``size ** 2`` cells ``(x, y)`` (Python ints), each with node
        attribute ``"cluster"`` (the index of its cluster in ``ground_truth``). Edges join
        4-neighbours inside a cluster; door edges carry ``door=True``, all others
        ``door=False``. Graph attributes: ``"size"``, ``"centers"`` (the centre of cluster
        ``i`` is ``centers[i]``) and ``"doors"`` (a dict mapping each pair ``(i, j)`` of
        adjacent clusters, ``i < j``, to its door ``(u, v)`` with ``u`` in cluster ``i``
        and ``v`` in cluster ``j``).
    ground_truth : list of frozenset
        The clusters as frozensets of ``(x, y)``. Cluster ``i`` contains ``centers[i]``;
        the clusters are ordered by their centres (lexicographically), so the order is
        deterministic.

    Raises
    ------
    TypeError
        If ``size`` or ``n_clusters`` is not an integer.
    ValueError
        If ``size < 1``, ``n_clusters < 1`` or ``n_clusters > size ** 2``.

    Notes
    -----
    The intersection of a Voronoi region with the grid need not be 4-connected (thin
    slivers along a diagonal boundary, and random tie-breaking on cells equidistant from
    two centres, can leave cells of a cluster cut off from its centre). Since every
    ground-truth cluster must be connected in :math:`G_c`, such cut-off pieces are
    reassigned: each piece joins the adjacent cluster whose centre is closest to the
    piece (smallest squared distance from any of its cells; remaining ties go to the
    cluster with the smaller index), repeating until every cluster is the 4-connected
    component of its centre. This affects only a few boundary cells and keeps the
    partition as close to the Voronoi partition as connectivity allows. As a result
    :math:`G_c` is connected, and two clusters are *adjacent* when some cell of one is a
    4-neighbour of some cell of the other.

    The construction is vectorised; a grid with :math:`10^5` cells (``size=317``) takes
    well under a second, most of it in building the NetworkX graph.

    Examples
    --------
    >>> import networkx as nx
    >>> from ogahc_nx.envs.generators import cluster_grid
    >>> Gc, ground_truth = cluster_grid(20, 7, seed=42)
    >>> Gc.number_of_nodes(), len(ground_truth)
    (400, 7)
    >>> sum(len(c) for c in ground_truth)
    400
    >>> all(nx.is_connected(Gc.subgraph(c)) for c in ground_truth)
    True
    >>> sum(1 for _, _, door in Gc.edges(data="door") if door) == len(Gc.graph["doors"])
    True

    References
    ----------
    .. [1] J. H. Metzen, "Online Skill Discovery using Graph-based Clustering",
       JMLR Workshop and Conference Proceedings 24 (EWRL 2012), Section 4.
    """
    size, n_clusters = check_arguments("cluster_grid", size=size, n_clusters=n_clusters).values()
    n_cells = size * size
    if n_clusters > n_cells:
        raise ValueError(
            f"n_clusters must be at most size ** 2 = {n_cells} (distinct centres), got {n_clusters}"
        )
    rng = seed
    centre_idx = np.sort(rng.choice(n_cells, size=n_clusters, replace=False))
    centres = np.column_stack(np.divmod(centre_idx, size))  # lexicographic order
    labels = _voronoi_labels(size, centres, rng)
    labels = _make_clusters_connected(labels, centres)
    doors = _draw_doors(labels, rng)
    Gc = _connectivity_graph(labels, doors)
    Gc.graph["size"] = size
    Gc.graph["centers"] = [tuple(c) for c in centres.tolist()]
    flat = labels.ravel()
    order = np.argsort(flat, kind="stable")
    bounds = np.searchsorted(flat[order], np.arange(n_clusters + 1))
    xs, ys = np.divmod(order, size)
    cells = list(zip(xs.tolist(), ys.tolist()))
    ground_truth = [frozenset(cells[bounds[i] : bounds[i + 1]]) for i in range(n_clusters)]
    return Gc, ground_truth


def _voronoi_labels(size, centres, rng, block=4096):
    """Closest-centre labels of all cells (exact integer distances, random tie-breaking).

    Works in blocks of cells so that memory stays O(block * n_centres); the random keys
    are drawn block by block in cell order, the same stream as one draw of the full
    (cells, centres) array.
    """
    coords = np.indices((size, size)).reshape(2, -1).T  # (n_cells, 2), row-major
    labels = np.empty(len(coords), dtype=np.int64)
    for start in range(0, len(coords), block):
        diff = coords[start:start + block, None, :] - centres[None, :, :]
        d2 = np.einsum("ijk,ijk->ij", diff, diff)
        closest = d2 == d2.min(axis=1, keepdims=True)
        # a uniform random key per (cell, centre); the largest key among the closest wins
        keys = np.where(closest, rng.random(d2.shape), -1.0)
        labels[start:start + block] = keys.argmax(axis=1)
    return labels.reshape(size, size)


def _core_cells(labels, centres):
    """Cells 4-connected to their own cluster's centre within their cluster."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    size = labels.shape[0]
    idx = np.arange(size * size).reshape(size, size)
    same_h = labels[:, :-1] == labels[:, 1:]
    same_v = labels[:-1, :] == labels[1:, :]
    u = np.concatenate([idx[:, :-1][same_h], idx[:-1, :][same_v]])
    v = np.concatenate([idx[:, 1:][same_h], idx[1:, :][same_v]])
    graph = coo_matrix((np.ones(len(u), dtype=np.int8), (u, v)), shape=(size * size,) * 2)
    _, comp = connected_components(graph, directed=False)
    centre_comp = comp[idx[centres[:, 0], centres[:, 1]]]
    return (comp == centre_comp[labels.ravel()]).reshape(size, size)


def _make_clusters_connected(labels, centres):
    """Reassign pieces of clusters cut off from their centre (see ``cluster_grid`` Notes)."""
    labels = labels.copy()
    size = labels.shape[0]
    n_clusters = len(centres)
    coords = np.indices((size, size)).transpose(1, 2, 0)
    while True:
        core = _core_cells(labels, centres)
        if core.all():
            return labels
        # the cut-off pieces, each labelled by a positive integer
        pieces, n_pieces = ndimage.label(~core, structure=_FOUR_CONNECTED)
        # a core cell next to a cut-off cell: candidate cluster for that cell's piece
        core_label = np.where(core, labels, -1)
        padded = np.pad(core_label, 1, constant_values=-1)
        best = np.full((n_pieces + 1, n_clusters), np.iinfo(np.int64).max, dtype=np.int64)
        for dx, dy in GRID_ACTIONS:
            neighbour = padded[1 + dx : 1 + dx + size, 1 + dy : 1 + dy + size]
            mask = (pieces > 0) & (neighbour >= 0)
            cand = neighbour[mask]
            d = coords[mask] - centres[cand]
            np.minimum.at(best, (pieces[mask], cand), (d * d).sum(axis=1))
        # pieces that touch a core region join the closest one; others wait a round
        reachable = best.min(axis=1) < np.iinfo(np.int64).max
        target = best.argmin(axis=1)  # smallest cluster index among ties
        move = reachable[pieces] & (pieces > 0)
        labels[move] = target[pieces[move]]


def _adjacent_pairs(size):
    """All 4-neighbour pairs of the grid as flat cell indices ``(u, v)`` with ``u < v``."""
    idx = np.arange(size * size).reshape(size, size)
    u = np.concatenate([idx[:-1, :].ravel(), idx[:, :-1].ravel()])
    v = np.concatenate([idx[1:, :].ravel(), idx[:, 1:].ravel()])
    return u, v


def _draw_doors(labels, rng):
    """One uniformly drawn 4-neighbour pair per pair of adjacent clusters."""
    size = labels.shape[0]
    flat = labels.ravel()
    u, v = _adjacent_pairs(size)
    lu, lv = flat[u], flat[v]
    boundary = lu != lv
    u, v, lu, lv = u[boundary], v[boundary], lu[boundary], lv[boundary]
    # orient every boundary pair from the smaller to the larger cluster index
    swap = lu > lv
    u, v = np.where(swap, v, u), np.where(swap, u, v)
    lu, lv = np.minimum(lu, lv), np.maximum(lu, lv)
    n_clusters = int(flat.max()) + 1
    perm = rng.permutation(len(u))
    pair_key = (lu * n_clusters + lv)[perm]
    keys, first = np.unique(pair_key, return_index=True)
    chosen = perm[first]
    return {
        (int(k // n_clusters), int(k % n_clusters)): (int(a), int(b))
        for k, a, b in zip(keys, u[chosen], v[chosen])
    }


def _connectivity_graph(labels, doors):
    size = labels.shape[0]
    flat = labels.ravel()
    u, v = _adjacent_pairs(size)
    inside = flat[u] == flat[v]
    u, v = u[inside], v[inside]
    cells = [divmod(i, size) for i in range(size * size)]
    Gc = nx.Graph()
    Gc.add_nodes_from((cells[i], {"cluster": c}) for i, c in enumerate(flat.tolist()))
    Gc.add_edges_from((cells[a], cells[b], {"door": False}) for a, b in zip(u.tolist(), v.tolist()))
    Gc.add_edges_from((cells[a], cells[b], {"door": True}) for a, b in doors.values())
    Gc.graph["doors"] = {pair: (cells[a], cells[b]) for pair, (a, b) in sorted(doors.items())}
    return Gc


def encode_grid_state(state, size):
    r"""The integer index ``x * size + y`` of a grid state ``(x, y)``.

    Parameters
    ----------
    state : tuple of int
        The cell ``(x, y)``.
    size : int
        Side length of the grid.

    Returns
    -------
    index : int

    Raises
    ------
    ValueError
        If ``state`` is not a cell of the grid.

    Examples
    --------
    >>> from ogahc_nx.envs.generators import encode_grid_state
    >>> encode_grid_state((2, 3), 20)
    43
    """
    try:
        x, y = state
    except (TypeError, ValueError):
        raise ValueError(f"state must be a pair (x, y), got {state!r}") from None
    if not (0 <= x < size and 0 <= y < size):
        raise ValueError(f"state {state!r} is not a cell of the {size} x {size} grid")
    return int(x) * size + int(y)


def decode_grid_state(index, size):
    r"""The grid state ``(x, y)`` of an integer index ``x * size + y``.

    For many indices at once, ``np.divmod(indices, size)`` gives the ``x`` and ``y``
    arrays; a transition graph built from integer-coded states is decoded with
    ``nx.relabel_nodes(G, lambda i: divmod(i, size))``.

    Parameters
    ----------
    index : int
        The state index, ``0 <= index < size ** 2``.
    size : int
        Side length of the grid.

    Returns
    -------
    state : tuple of int
        The cell ``(x, y)``.

    Raises
    ------
    ValueError
        If ``index`` is out of range.

    Examples
    --------
    >>> from ogahc_nx.envs.generators import decode_grid_state
    >>> decode_grid_state(43, 20)
    (2, 3)
    """
    if not 0 <= index < size * size:
        raise ValueError(f"index must be in [0, {size * size}), got {index!r}")
    x, y = divmod(int(index), size)
    return (x, y)


def _grid_size(Gc):
    """The side length of a cluster-grid graph (graph attribute, else from its nodes)."""
    if "size" in Gc.graph:
        return int(Gc.graph["size"])
    if Gc.number_of_nodes() == 0:
        raise ValueError("Gc has no nodes")
    return max(max(x, y) for x, y in Gc) + 1


def successor_table(Gc, size=None):
    r"""Deterministic successors :math:`d(s, a)` as an int array ``(size ** 2, 4)``.

    ``d(s, a) = s + a`` if ``(s, s + a)`` is an edge of ``Gc``, else ``s``; states and
    successors are indices ``x * size + y``; actions in the order of
    :data:`GRID_ACTIONS`. Shared by the transition generators and
    :class:`ogahc_nx.envs.ClusterGridMDP` (public within :mod:`ogahc_nx.envs`).

    Examples
    --------
    >>> import networkx as nx
    >>> from ogahc_nx.envs.generators import successor_table
    >>> Gc = nx.Graph([((0, 0), (0, 1)), ((0, 0), (1, 0))])
    >>> Gc.add_node((1, 1))
    >>> successor_table(Gc, 2).shape
    (4, 4)
    """
    if not isinstance(Gc, nx.Graph) or Gc.is_directed():
        raise TypeError(f"Gc must be an undirected networkx.Graph, got {type(Gc).__name__}")
    if size is None:
        size = _grid_size(Gc)
    n_cells = size * size
    n_edges = Gc.number_of_edges()
    if n_edges:
        flat = np.fromiter(
            (c for e in Gc.edges() for node in e for c in node), dtype=np.int64, count=4 * n_edges
        ).reshape(n_edges, 2, 2)
    else:
        flat = np.zeros((0, 2, 2), dtype=np.int64)
    if flat.size and (flat.min() < 0 or flat.max() >= size):
        raise ValueError(f"Gc has a node outside the {size} x {size} grid")
    a = flat[:, 0, 0] * size + flat[:, 0, 1]
    b = flat[:, 1, 0] * size + flat[:, 1, 1]
    diff = flat[:, 1] - flat[:, 0]
    succ = np.repeat(np.arange(n_cells, dtype=np.int64)[:, None], len(GRID_ACTIONS), axis=1)
    for k, (dx, dy) in enumerate(GRID_ACTIONS):
        forward = (diff[:, 0] == dx) & (diff[:, 1] == dy)
        backward = (diff[:, 0] == -dx) & (diff[:, 1] == -dy)
        succ[a[forward], k] = b[forward]
        succ[b[backward], k] = a[backward]
    return succ


def cluster_grid_transitions(Gc, *, states="tuple"):
    r"""Every state-action pair of a cluster grid tried once, deterministically.

    The transition of ``(s, a)`` goes to the deterministic successor
    :math:`d(s, a) = s + a` if :math:`(s, s + a)` is an edge of ``Gc`` and to ``s``
    otherwise (the :math:`\chi = 0` dynamics of Section 4). The transitions come in the
    order of the state index ``x * size + y`` and then of the action index, so the
    output depends on ``Gc`` alone. This is a quick, exploration-free sample for demos
    and benchmarks: its sample transition graph has ``Gc``'s edges (in both
    directions) plus a self-loop for every blocked move.

    Parameters
    ----------
    Gc : networkx.Graph
        A connectivity graph on grid cells ``(x, y)``, e.g. from :func:`cluster_grid`.
        The side length is ``Gc.graph["size"]`` if set, else one more than the largest
        coordinate.
    states : {"tuple", "index"}, default "tuple"
        ``"tuple"``: a list of ``((x, y), a, (x', y'))`` tuples. ``"index"``: an
        ``int64`` array of shape ``(4 * size ** 2, 3)`` with rows ``(s, a, s')`` and
        states coded as ``x * size + y`` (decode with :func:`decode_grid_state`), the
        form that :func:`ogahc_nx.transition_graph` ingests fastest; use it for large
        grids. In both forms ``a`` is the action index into :data:`GRID_ACTIONS`.

    Returns
    -------
    transitions : list of tuple or numpy.ndarray

    Raises
    ------
    TypeError
        If ``Gc`` is not an undirected graph.
    ValueError
        If ``states`` is not ``"tuple"`` or ``"index"``, or a node lies outside the grid.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> from ogahc_nx.envs.generators import cluster_grid, cluster_grid_transitions
    >>> Gc, ground_truth = cluster_grid(20, 7, seed=1)
    >>> T = cluster_grid_transitions(Gc)
    >>> len(T), T[0]
    (1600, ((0, 0), 0, (0, 0)))
    >>> A = cluster_grid_transitions(Gc, states="index")
    >>> A.shape, A.dtype
    ((1600, 3), dtype('int64'))
    >>> G = ox.transition_graph(A)
    >>> G.number_of_nodes()
    400
    """
    if states not in ("tuple", "index"):
        raise ValueError(f'states must be "tuple" or "index", got {states!r}')
    size = _grid_size(Gc)
    succ = successor_table(Gc, size)
    n_cells, n_actions = succ.shape
    out = np.empty((n_cells * n_actions, 3), dtype=np.int64)
    out[:, 0] = np.repeat(np.arange(n_cells), n_actions)
    out[:, 1] = np.tile(np.arange(n_actions), n_cells)
    out[:, 2] = succ.ravel()
    if states == "index":
        return out
    cells = [divmod(i, size) for i in range(n_cells)]
    return [(cells[s], a, cells[t]) for s, a, t in out.tolist()]
