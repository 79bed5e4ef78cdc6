r"""Sample transition graphs with a known structure, for measuring a clustering.

Each generator returns a :class:`GraphFamily`: a sample transition graph built with
:func:`ogahc_nx.transition_graph` from ``(s, a, s')`` transitions (so it carries the counts
the clustering reads), the ground truth as a list of partitions from coarse to fine, and
whether there is any structure to find. :func:`~ogahc_nx.envs.family_scores.score_partition`
compares a result with the truth.

=======================  ======================================  ===============================
generator                states                                  truth
=======================  ======================================  ===============================
towers_of_hanoi          :math:`3^n`, every legal move once      peg of the largest disc, of
                                                                 the two largest, ...
rooms_with_doors         ``R*C`` rooms of side ``L``, every       the rooms
                         move once
hierarchical_rooms       wings of rooms joined by corridors      the wings, then the rooms
open_grid                an open grid, every move once           none (one cluster)
torus_walk               a random walk on a torus grid           none (one cluster)
ring_of_cliques          cliques in a ring, slipping actions     the cliques
planted_partition_walk   a random walk on a planted partition    the blocks
cluster_grid_walk        a random walk in a ``ClusterGridMDP``   ``mdp.ground_truth``
four_room_walk           a random walk in the four-room maze     its rooms
frozen_lake              FrozenLake's map, slippery moves        unknown
=======================  ======================================  ===============================

Conventions shared by all generators:

* Grid worlds use the four moves :data:`~ogahc_nx.envs.generators.GRID_ACTIONS` (action
  ``i`` is ``GRID_ACTIONS[i]`` as ``(drow, dcol)``); a move into a wall or off the map leaves
  the state unchanged (a self-loop). States are ``row * width + col``; ``positions`` maps
  them to ``(col, -row)``, so that row 0 is drawn at the top by ``nx.draw``.
* "Every move once" means one transition per state-action pair (the whole model, seen
  once); the walks sample instead and visit only part of the states.
* Every level is a partition of exactly the nodes of ``G``: truth clusters are cut down to
  the visited states, and emptied clusters dropped. Structureless families have
  ``levels == []``.
* The same arguments (and seed) give the same graph, with nodes and edges inserted in the
  same order.
* A bad argument raises :class:`ogahc_nx.errors.ParameterError` (a ``ValueError``) that
  names it.
"""
import itertools
import math
from typing import NamedTuple

import networkx as nx
import numpy as np
from networkx.utils import np_random_state

from ..errors import ParameterError
from ..partitions import canonical_order
from ..sample_graph import transition_graph
from ..validation import check_arguments
from .cluster_grid import ClusterGridMDP
from .four_room import FourRoomMaze
from .generators import GRID_ACTIONS
from .trajectories import sample_trajectory

__all__ = [
    "GraphFamily",
    "towers_of_hanoi",
    "rooms_with_doors",
    "hierarchical_rooms",
    "open_grid",
    "torus_walk",
    "ring_of_cliques",
    "planted_partition_walk",
    "cluster_grid_walk",
    "four_room_walk",
    "frozen_lake",
    "FROZEN_LAKE_MAPS",
]

#: Gymnasium's standard FrozenLake maps (``S`` start, ``F`` frozen, ``H`` hole, ``G`` goal).
FROZEN_LAKE_MAPS = {
    "4x4": ("SFFF", "FHFH", "FFFH", "HFFG"),
    "8x8": ("SFFFFFFF", "FFFFFFFF", "FFFHFFFF", "FFFFFHFF",
            "FFFHFFFF", "FHHFFFHF", "FHFFHFHF", "FFFHFFFG"),
}


class GraphFamily(NamedTuple):
    """A sample transition graph with a known structure.

    Attributes
    ----------
    name : str
        A short label with the size, e.g. ``"hanoi-3"``.
    G : networkx.DiGraph
        The sample transition graph.
    levels : list of list of frozenset
        Ground-truth partitions of ``G``'s nodes, coarse to fine; ``[]`` when there is no
        structure (or it is unknown).
    structured : bool or None
        ``True``: the levels are the answer; ``False``: there is no bottleneck, the right
        answer is one cluster; ``None``: unknown.
    note : str
        How the graph was made, in one line.
    positions : dict or None
        ``{state: (x, y)}`` for drawing, where the states have a place.
    """

    name: str
    G: object
    levels: list
    structured: object
    note: str
    positions: object = None



def _partition(labels):
    """``{state: label}`` as a list of frozensets, clusters in canonical order of labels."""
    groups = {}
    for state, label in labels.items():
        groups.setdefault(label, []).append(state)
    return [frozenset(groups[k]) for k in canonical_order(groups)]


def _restrict(partition, G):
    """The clusters cut down to the nodes of ``G``, emptied ones dropped."""
    return [c for c in (frozenset(v for v in c if v in G) for c in partition) if c]


# -- grid worlds ---------------------------------------------------------------------------
def _grid_graph(free, *, terminal=None, slippery=False):
    """Every move from every free, non-terminal cell once (with ``slippery``: once per
    outcome, the intended move and the two perpendicular ones, as in FrozenLake)."""
    h, w = free.shape
    start = free if terminal is None else free & ~terminal
    rows, cols = np.nonzero(start)
    moves = np.array(GRID_ACTIONS)
    parts = []
    for a, (dr, dc) in enumerate(GRID_ACTIONS):
        outcomes = [(dr, dc)]
        if slippery:  # perpendicular moves: (0, ±1) for up/down, (±1, 0) for left/right
            outcomes += [tuple(m) for m in moves if m[0] * dr + m[1] * dc == 0]
        for er, ec in outcomes:
            r2, c2 = rows + er, cols + ec
            ok = (r2 >= 0) & (r2 < h) & (c2 >= 0) & (c2 < w)
            ok[ok] &= free[r2[ok], c2[ok]]
            r2, c2 = np.where(ok, r2, rows), np.where(ok, c2, cols)
            parts.append(np.column_stack([rows * w + cols, np.full(rows.size, a), r2 * w + c2]))
    G = transition_graph(np.concatenate(parts), actions=range(len(GRID_ACTIONS)))
    positions = {s: (s % w, -(s // w)) for s in canonical_order(G)}
    return G, positions


def _rooms_map(n_rows, n_cols, side):
    """``(free, room)`` of ``n_rows`` x ``n_cols`` rooms with one-cell doors in one-cell
    walls; ``room`` numbers the rooms row-major, a door belongs to the room above / left."""
    step = side + 1
    h, w = n_rows * step - 1, n_cols * step - 1
    free = np.ones((h, w), dtype=bool)
    free[side::step, :] = False
    free[:, side::step] = False
    r_idx, c_idx = np.arange(h) // step, np.arange(w) // step
    room = r_idx[:, None] * n_cols + c_idx[None, :]
    mid = side // 2
    for i in range(n_rows):
        for j in range(n_cols):
            if i + 1 < n_rows:  # door in the wall below room (i, j)
                free[i * step + side, j * step + mid] = True
            if j + 1 < n_cols:  # door in the wall right of room (i, j)
                free[i * step + mid, j * step + side] = True
    return free, room


def rooms_with_doors(n_rows=2, n_cols=2, side=10):
    """Square rooms in a grid, neighbouring rooms joined by one-cell doors.

    ``n_rows`` x ``n_cols`` rooms of ``side`` x ``side`` cells are separated by walls one
    cell thick; the wall between two neighbouring rooms has one door cell in its middle
    (at offset ``side // 2``). Every move of every cell is tried once. The one level is
    the rooms; a door cell belongs to the room above it (horizontal walls) or left of it
    (vertical walls).

    Parameters
    ----------
    n_rows, n_cols : int, default 2
        Rooms per column and per row (at least 1).
    side : int, default 10
        Side of a room in cells (at least 1).

    Returns
    -------
    GraphFamily
        ``n_rows * n_cols * side**2`` room cells plus one door cell per pair of neighbouring
        rooms.

    Examples
    --------
    >>> from ogahc_nx.envs import rooms_with_doors
    >>> f = rooms_with_doors(2, 2, 10)
    >>> len(f.G), [len(level) for level in f.levels], f.structured
    (404, [4], True)
    """
    n_rows, n_cols, side = check_arguments("rooms_with_doors", n_rows=n_rows, n_cols=n_cols,
                                           side=side).values()
    free, room = _rooms_map(n_rows, n_cols, side)
    G, positions = _grid_graph(free)
    w = free.shape[1]
    level = _partition({s: int(room[s // w, s % w]) for s in G})
    return GraphFamily(f"rooms-{n_rows}x{n_cols}-L{side}", G, [level], True,
                       f"{n_rows}x{n_cols} rooms of side {side}, one-cell doors, every move once",
                       positions)


def hierarchical_rooms(n_wings=2, n_rows=2, n_cols=2, side=6, corridor=4):
    """Wings of rooms side by side, neighbouring wings joined by a one-cell-wide corridor.

    Each wing is the map of :func:`rooms_with_doors` (``n_rows`` x ``n_cols`` rooms of side
    ``side``); wings are placed left to right, ``corridor`` wall columns apart, and the
    corridor runs through those columns along the middle row of the top rooms. Every move
    is tried once. Levels: the wings, then the rooms. The first ``ceil(corridor / 2)``
    corridor cells belong to the wing (and room) on the left, the others to the right.

    Parameters
    ----------
    n_wings : int, default 2
        Number of wings (at least 2).
    n_rows, n_cols, side : int
        The rooms of a wing, as in :func:`rooms_with_doors`.
    corridor : int, default 4
        Length of a corridor between two wings (at least 1).

    Returns
    -------
    GraphFamily

    Examples
    --------
    >>> from ogahc_nx.envs import hierarchical_rooms
    >>> f = hierarchical_rooms(3, 2, 2, side=5)
    >>> [len(level) for level in f.levels]
    [3, 12]
    """
    n_wings, n_rows, n_cols, side, corridor = check_arguments(
        "hierarchical_rooms", n_wings=n_wings, n_rows=n_rows, n_cols=n_cols, side=side,
        corridor=corridor).values()
    free1, room1 = _rooms_map(n_rows, n_cols, side)
    h, w1 = free1.shape
    per_wing = n_rows * n_cols
    width = n_wings * w1 + (n_wings - 1) * corridor
    free = np.zeros((h, width), dtype=bool)
    room = np.zeros((h, width), dtype=np.int64)
    row = side // 2
    left = (corridor + 1) // 2
    for k in range(n_wings):
        x = k * (w1 + corridor)
        free[:, x:x + w1] = free1
        room[:, x:x + w1] = room1 + k * per_wing
        if k + 1 < n_wings:
            free[row, x + w1:x + w1 + corridor] = True
            room[row, x + w1:x + w1 + left] = room1[row, -1] + k * per_wing
            room[row, x + w1 + left:x + w1 + corridor] = room1[row, 0] + (k + 1) * per_wing
    G, positions = _grid_graph(free)
    rooms = {s: int(room[s // width, s % width]) for s in G}
    levels = [_partition({s: r // per_wing for s, r in rooms.items()}), _partition(rooms)]
    return GraphFamily(f"wings-{n_wings}x{n_rows}x{n_cols}-L{side}", G, levels, True,
                       f"{n_wings} wings of {n_rows}x{n_cols} rooms (side {side}) joined by "
                       f"corridors of {corridor} cells, every move once", positions)


def open_grid(n_rows=10, n_cols=None):
    """An open grid without walls: no bottleneck, the right answer is one cluster.

    Parameters
    ----------
    n_rows : int, default 10
    n_cols : int, optional
        Default ``n_rows`` (a square).

    Returns
    -------
    GraphFamily
        Every move of every cell once; ``levels == []``, ``structured is False``.

    Examples
    --------
    >>> from ogahc_nx.envs import open_grid
    >>> f = open_grid(10)
    >>> len(f.G), f.levels, f.structured
    (100, [], False)
    """
    n_rows, n_cols = check_arguments("open_grid", n_rows=n_rows, n_cols=n_cols).values()
    n_cols = n_rows if n_cols is None else n_cols
    G, positions = _grid_graph(np.ones((n_rows, n_cols), dtype=bool))
    return GraphFamily(f"open-{n_rows}x{n_cols}", G, [], False,
                       f"open {n_rows}x{n_cols} grid, every move once", positions)


@np_random_state("seed")
def torus_walk(side=20, n_steps=2000, *, seed=None):
    """A uniformly random walk on a ``side`` x ``side`` torus: featureless, no structure.

    The walk starts in state 0 and takes ``n_steps`` uniformly random moves of
    :data:`~ogahc_nx.envs.generators.GRID_ACTIONS`, wrapping around at the edges. Short
    walks leave holes (unvisited cells) and thin parts in the graph, which is not
    structure either: the right answer is one cluster.

    Parameters
    ----------
    side : int, default 20
    n_steps : int, default 2000
    seed : int, random_state or None

    Returns
    -------
    GraphFamily
        ``levels == []``, ``structured is False``; positions ignore the wrap-around.

    Examples
    --------
    >>> from ogahc_nx.envs import torus_walk
    >>> f = torus_walk(10, 5000, seed=0)
    >>> len(f.G), f.structured
    (100, False)
    """
    side, n_steps = check_arguments("torus_walk", side=side, n_steps=n_steps).values()
    actions = np.floor(seed.random(n_steps) * len(GRID_ACTIONS)).astype(np.int64)
    d = np.array(GRID_ACTIONS, dtype=np.int64)[actions]
    r = np.concatenate([[0], np.cumsum(d[:, 0])]) % side
    c = np.concatenate([[0], np.cumsum(d[:, 1])]) % side
    s = r * side + c
    G = transition_graph(np.column_stack([s[:-1], actions, s[1:]]), actions=range(4))
    positions = {v: (v % side, -(v // side)) for v in canonical_order(G)}
    return GraphFamily(f"torus-{side}-T{n_steps}", G, [], False,
                       f"random walk of {n_steps} steps on a {side}x{side} torus", positions)


# -- puzzles and random graphs -------------------------------------------------------------
def towers_of_hanoi(n_discs=3):
    r"""The Towers of Hanoi with ``n_discs`` discs and three pegs, every legal move once.

    A state is a tuple of pegs (0, 1, 2), largest disc first: ``state[k]`` is the peg of
    the ``k``-th largest disc. Action ``(i, j)`` moves the top disc of peg ``i`` to peg
    ``j``; only legal moves are tried (each once), so the graph is the Sierpiński-like
    Hanoi graph: :math:`3^n` states, 3 moves per state except the 3 states with all discs
    on one peg, which have 2. Level ``k`` (``k = 1, ..., n - 1``) groups the states by the
    pegs of the ``k`` largest discs: :math:`3^k` clusters, neighbouring clusters of a level
    joined by a single move in each direction.

    Parameters
    ----------
    n_discs : int, default 3
        At least 2.

    Returns
    -------
    GraphFamily
        Positions are the Sierpiński triangle layout.

    Examples
    --------
    >>> from ogahc_nx.envs import towers_of_hanoi
    >>> f = towers_of_hanoi(3)
    >>> len(f.G), [len(level) for level in f.levels]
    (27, [3, 9])
    """
    n = check_arguments("towers_of_hanoi", n_discs=n_discs)["n_discs"]
    transitions = []
    for state in itertools.product(range(3), repeat=n):
        top = {}
        for k, peg in enumerate(state):  # the smallest disc on a peg comes last
            top[peg] = k
        for i, j in itertools.permutations(range(3), 2):
            if i in top and (j not in top or top[j] < top[i]):
                nxt = list(state)
                nxt[top[i]] = j
                transitions.append((state, (i, j), tuple(nxt)))
    G = transition_graph(transitions)
    levels = [_partition({s: s[:k] for s in G}) for k in range(1, n)]
    corners = ((0.0, 0.0), (1.0, 0.0), (0.5, math.sqrt(3) / 2))
    positions = {s: (sum(corners[p][0] * 2 ** (n - 1 - k) for k, p in enumerate(s)),
                     sum(corners[p][1] * 2 ** (n - 1 - k) for k, p in enumerate(s)))
                 for s in canonical_order(G)}
    return GraphFamily(f"hanoi-{n}", G, levels, True,
                       f"Towers of Hanoi, {n} discs, every legal move once", positions)


@np_random_state("seed")
def ring_of_cliques(n_cliques=6, clique_size=8, *, slip=0.2, tries=4, seed=None):
    """Cliques in a ring (a connected caveman graph) with slipping, stochastic actions.

    The states are those of ``networkx.ring_of_cliques(n_cliques, clique_size)``: clique
    ``i`` is ``range(i * clique_size, (i + 1) * clique_size)``, one edge joins each clique
    to the next. In state ``s``, action ``j`` aims at the ``j``-th neighbour of ``s`` (in
    sorted order): it gets there with probability ``1 - slip`` and otherwise to a
    uniformly drawn neighbour (possibly the intended one). Every action of every state is
    tried ``tries`` times. The one level is the cliques.

    Parameters
    ----------
    n_cliques : int, default 6
        At least 2.
    clique_size : int, default 8
        At least 2.
    slip : float, default 0.2
    tries : int, default 4
    seed : int, random_state or None

    Returns
    -------
    GraphFamily

    Examples
    --------
    >>> from ogahc_nx.envs import ring_of_cliques
    >>> f = ring_of_cliques(4, 5, seed=0)
    >>> len(f.G), [len(level) for level in f.levels]
    (20, [4])
    """
    n_cliques, clique_size, slip, tries = check_arguments(
        "ring_of_cliques", n_cliques=n_cliques, clique_size=clique_size, slip=slip,
        tries=tries).values()
    base = nx.ring_of_cliques(n_cliques, clique_size)
    transitions = []
    for s in range(len(base)):
        nbrs = sorted(base[s])
        u = seed.random((len(nbrs), tries, 2))
        for j, target in enumerate(nbrs):
            for k in range(tries):
                hit = u[j, k, 0] >= slip
                transitions.append((s, j, target if hit else nbrs[int(u[j, k, 1] * len(nbrs))]))
    G = transition_graph(transitions)
    level = _partition({s: s // clique_size for s in G})
    return GraphFamily(f"cliques-{n_cliques}x{clique_size}", G, [level], True,
                       f"ring of {n_cliques} cliques of {clique_size}, slip {slip:g}, "
                       f"every action {tries} times")


@np_random_state("seed")
def planted_partition_walk(n_blocks=4, block_size=25, p_in=0.3, p_out=0.01, n_steps=20000,
                           *, seed=None):
    """A random walk on a planted-partition graph (a stochastic block model).

    A graph on ``n_blocks * block_size`` states (block ``i`` is
    ``range(i * block_size, (i + 1) * block_size)``) joins two states of one block with
    probability ``p_in`` and of different blocks with ``p_out``, drawn again until it is
    connected (at most 100 draws). The walk starts in state 0; its single action
    ``"step"`` goes to a uniformly drawn neighbour, so the action has as many outcomes as
    the state has neighbours. The one level is the blocks (restricted to the visited
    states).

    Parameters
    ----------
    n_blocks, block_size : int
    p_in, p_out : float
    n_steps : int, default 20000
    seed : int, random_state or None

    Returns
    -------
    GraphFamily

    Raises
    ------
    ParameterError
        If no connected graph came out of 100 draws.

    Examples
    --------
    >>> from ogahc_nx.envs import planted_partition_walk
    >>> f = planted_partition_walk(3, 20, seed=0)
    >>> len(f.G), [len(level) for level in f.levels]
    (60, [3])
    """
    n_blocks, block_size, p_in, p_out, n_steps = check_arguments(
        "planted_partition_walk", n_blocks=n_blocks, block_size=block_size, p_in=p_in,
        p_out=p_out, n_steps=n_steps).values()
    n = n_blocks * block_size
    u, v = np.triu_indices(n, 1)
    p = np.where(u // block_size == v // block_size, p_in, p_out)
    for _ in range(100):
        keep = seed.random(u.size) < p
        base = nx.empty_graph(n)
        base.add_edges_from(zip(u[keep].tolist(), v[keep].tolist()))
        if nx.is_connected(base):
            break
    else:
        raise ParameterError(f"p_in={p_in}, p_out={p_out} gave no connected graph in 100 draws")
    nbrs = [sorted(base[s]) for s in range(n)]
    draws = seed.random(n_steps).tolist()
    s, transitions = 0, []
    for x in draws:
        t = nbrs[s][int(x * len(nbrs[s]))]
        transitions.append((s, "step", t))
        s = t
    G = transition_graph(transitions)
    level = _partition({s: s // block_size for s in G})
    return GraphFamily(f"sbm-{n_blocks}x{block_size}-T{n_steps}", G, [level], True,
                       f"random walk of {n_steps} steps on a planted partition, "
                       f"p_in={p_in:g}, p_out={p_out:g}")


# -- the package's environments ------------------------------------------------------------
@np_random_state("seed")
def cluster_grid_walk(size=20, n_clusters=7, chi=0.0, n_steps=30000, *, seed=None):
    r"""A uniformly random walk in a random :class:`ClusterGridMDP` (Section 4).

    The MDP (``seed`` first draws its structure) is sampled with
    :func:`sample_trajectory` at ``epsilon_decay=0`` (a uniformly random agent, restarting
    in :math:`s_0` after the terminal state), as in the paper's accordance analysis with
    30,000 transitions. ``chi = 0`` is the paper's deterministic setting; with
    :math:`\chi > 0` a move lands on a random neighbourhood cell with probability
    :math:`\chi`. The one level is ``mdp.ground_truth`` over state indices
    ``x * size + y`` (restricted to the visited states); positions are ``(x, y)``, as in
    the package's figures of the cluster grids.

    Parameters
    ----------
    size, n_clusters, chi
        As in :class:`ClusterGridMDP`.
    n_steps : int, default 30000
    seed : int, random_state or None

    Returns
    -------
    GraphFamily

    Examples
    --------
    >>> from ogahc_nx.envs import cluster_grid_walk
    >>> f = cluster_grid_walk(10, 3, n_steps=5000, seed=0)
    >>> [len(level) for level in f.levels]
    [3]
    """
    mdp = ClusterGridMDP(size, n_clusters, chi, seed=seed)
    policy = np.zeros(mdp.n_states, dtype=np.int64)  # never used at epsilon 1
    T = sample_trajectory(mdp, check_arguments("cluster_grid_walk", n_steps=n_steps)["n_steps"],
                          policy=policy, seed=seed)
    G = transition_graph(T, actions=range(mdp.n_actions))
    truth = [frozenset(x * mdp.size + y for x, y in c) for c in mdp.ground_truth]
    positions = {s: divmod(s, mdp.size) for s in canonical_order(G)}
    return GraphFamily(f"cluster-grid-{size}-k{n_clusters}-chi{mdp.chi:g}", G,
                       [_restrict(truth, G)], True,
                       f"ClusterGridMDP({size}, {n_clusters}, chi={mdp.chi:g}), random walk of "
                       f"{n_steps} transitions", positions)


@np_random_state("seed")
def four_room_walk(n_steps=30000, *, slip=0.0, seed=None):
    """A uniformly random walk in the packaged four-room maze (:class:`FourRoomMaze`).

    The walk starts in the first special state and takes ``n_steps`` uniformly random
    actions; with ``slip > 0`` an action is replaced by a random one with that
    probability (the maze's own slip), so an action has several outcomes. There are no
    tasks and no episodes. The one level is ``maze.ground_truth`` (doorways with the
    first adjacent room) over the state indices, restricted to the visited states.

    Parameters
    ----------
    n_steps : int, default 30000
    slip : float, default 0.0
    seed : int, random_state or None

    Returns
    -------
    GraphFamily

    Examples
    --------
    >>> from ogahc_nx.envs import four_room_walk
    >>> f = four_room_walk(30000, seed=0)
    >>> len(f.G), [len(level) for level in f.levels]
    (488, [4])
    """
    maze = FourRoomMaze(slip=slip)
    n_steps = check_arguments("four_room_walk", n_steps=n_steps)["n_steps"]
    chosen = np.floor(seed.random(n_steps) * maze.n_actions).astype(np.int64)
    slipped = seed.random(n_steps) < maze.slip
    executed = np.where(slipped, np.floor(seed.random(n_steps) * maze.n_actions), chosen)
    table = maze.next_state.tolist()
    s = maze.encode_state(maze.special_states[0])
    states = [0] * (n_steps + 1)
    states[0] = s
    for k, a in enumerate(executed.astype(np.int64).tolist()):
        s = table[s][a]
        states[k + 1] = s
    states = np.array(states, dtype=np.int64)
    G = transition_graph(np.column_stack([states[:-1], chosen, states[1:]]),
                         actions=range(maze.n_actions))
    truth = [frozenset(maze.encode_state(c) for c in room) for room in maze.ground_truth]
    positions = {s: (maze.floor[s][1], -maze.floor[s][0]) for s in canonical_order(G)}
    return GraphFamily(f"four-room-T{n_steps}", G, [_restrict(truth, G)], True,
                       f"four-room maze, random walk of {n_steps} steps, slip {maze.slip:g}",
                       positions)


def frozen_lake(map_name="8x8", *, slippery=True):
    """FrozenLake's standard map as a transition graph, built from the map (no Gymnasium).

    Every action of every frozen cell (``S`` and ``F``) is tried once per outcome: with
    ``slippery`` (Gymnasium's default) the intended move and the two perpendicular ones,
    each once, as Gymnasium's ``P`` gives each probability 1/3; otherwise only the
    intended move. Holes ``H`` and the goal ``G`` are terminal: they are reached but have
    no transitions out. The structure is unknown (``structured is None``,
    ``levels == []``): the holes narrow the lake but close off no region.

    Parameters
    ----------
    map_name : {"4x4", "8x8"}, default "8x8"
        One of :data:`FROZEN_LAKE_MAPS`.
    slippery : bool, default True

    Returns
    -------
    GraphFamily

    Examples
    --------
    >>> from ogahc_nx.envs import frozen_lake
    >>> f = frozen_lake("8x8")
    >>> len(f.G), f.structured
    (64, None)
    >>> f.G.out_degree(19)  # a hole (row 2, column 3)
    0
    """
    if map_name not in FROZEN_LAKE_MAPS:
        raise ParameterError(f"map_name must be one of {sorted(FROZEN_LAKE_MAPS)}, got {map_name!r}")
    cells = np.array([list(row) for row in FROZEN_LAKE_MAPS[map_name]])
    G, positions = _grid_graph(np.ones(cells.shape, dtype=bool),
                               terminal=np.isin(cells, ["H", "G"]), slippery=bool(slippery))
    kind = "slippery" if slippery else "deterministic"
    return GraphFamily(f"frozen-lake-{map_name}", G, [], None,
                       f"FrozenLake {map_name}, {kind} moves once per outcome, holes and goal "
                       "terminal", positions)
