r"""The multi-task four-room maze of Section 5, as a pure-NumPy model.

The layout is a text grid: ``#`` wall, ``.`` floor, digits ``1``–``9`` special states
(floor cells too). The packaged maze (``ogahc_nx/data/four_room_maze_23x23.txt``) is a
23 × 23 interior split into four 11 × 11 rooms, joined by four one-cell doorways, with
the four special states ``1``–``4`` in the centres of the rooms. The Gymnasium version
is :class:`ogahc_nx.envs.FourRoomMazeEnv` (needs the ``gym`` extra).
"""
import itertools
import os
from importlib import resources
from numbers import Integral

import networkx as nx
import numpy as np
from networkx.utils import create_random_state
from scipy import ndimage

from .generators import GRID_ACTIONS
from ._actions import action_index
from ..validation import check_arguments

__all__ = ["FourRoomMaze", "read_maze_layout"]

_PACKAGED_LAYOUT = "four_room_maze_23x23.txt"
_DOORWAY_ROOMS = ("first", "last", "separate")
_FOUR_CONNECTED = ndimage.generate_binary_structure(2, 1)


def read_maze_layout(layout=None):
    r"""Read and check a maze layout.

    Parameters
    ----------
    layout : str, os.PathLike or None, default None
        ``None`` for the packaged 23 × 23 four-room maze; a string containing a newline
        (or a blank string) is the layout text itself; any other string or path-like is
        a file to read.
        Trailing whitespace of each line and trailing blank lines are ignored.

    Returns
    -------
    rows : list of str
        The layout lines; ``rows[r][c]`` is the cell ``(r, c)``.

    Raises
    ------
    ValueError
        For an empty layout, a character other than ``#``, ``.`` or ``1``–``9``, rows of
        different lengths, a repeated special-state digit, fewer than two special states,
        or floor cells not connected to each other; the message gives the line (and
        column) numbers, counted from 1.
    TypeError
        If ``layout`` is neither None, a string nor a path.

    Examples
    --------
    >>> from ogahc_nx.envs import read_maze_layout
    >>> read_maze_layout("####\n#1.#\n#.2#\n####")
    ['####', '#1.#', '#.2#', '####']
    >>> read_maze_layout("####\n#1x#\n####")
    Traceback (most recent call last):
    ...
    ValueError: layout line 2, column 3: unexpected character 'x'; expected '#', '.' or a digit 1-9
    """
    if layout is None:
        text = resources.files("ogahc_nx").joinpath("data", _PACKAGED_LAYOUT).read_text(encoding="utf-8")
    elif isinstance(layout, str) and ("\n" in layout or not layout.strip()):
        text = layout
    elif isinstance(layout, (str, os.PathLike)):
        with open(layout, encoding="utf-8") as f:
            text = f.read()
    else:
        raise TypeError(f"layout must be None, a layout string or a path, got {type(layout).__name__}")
    rows = [line.rstrip() for line in text.splitlines()]
    while rows and not rows[-1]:
        rows.pop()
    if not rows:
        raise ValueError("layout is empty")
    width = len(rows[0])
    specials = {}
    for r, row in enumerate(rows):
        if len(row) != width:
            raise ValueError(
                f"layout line {r + 1} has {len(row)} characters but line 1 has {width}: "
                "all rows must have the same length"
            )
        for c, ch in enumerate(row):
            if ch in "#.":
                continue
            if ch not in "123456789":
                raise ValueError(
                    f"layout line {r + 1}, column {c + 1}: unexpected character {ch!r}; "
                    "expected '#', '.' or a digit 1-9"
                )
            if ch in specials:
                r0, c0 = specials[ch]
                raise ValueError(
                    f"layout line {r + 1}, column {c + 1}: special state {ch!r} appears twice "
                    f"(first at line {r0 + 1}, column {c0 + 1})"
                )
            specials[ch] = (r, c)
    if len(specials) < 2:
        raise ValueError(
            f"layout has {len(specials)} special state(s) (digits 1-9); at least 2 are needed for tasks"
        )
    floor = np.array([[ch != "#" for ch in row] for row in rows])
    components, n_components = ndimage.label(floor, structure=_FOUR_CONNECTED)
    if n_components > 1:
        first = components[specials[min(specials)]]
        r, c = np.argwhere((components != first) & floor)[0]
        raise ValueError(
            f"layout line {r + 1}, column {c + 1}: floor cell not connected to special state "
            f"{min(specials)!r}; all floor cells must be reachable"
        )
    return rows


class FourRoomMaze:
    r"""The multi-task maze world of Section 5 of [1]_.

    States are the floor cells ``(row, col)`` (zero-based from the top-left character of
    the layout), indexed in row-major order. Four moves
    ``(drow, dcol)`` = :data:`~ogahc_nx.envs.generators.GRID_ACTIONS` (up, down, left,
    right); a move into a wall (or off the layout) leaves the state unchanged. The moves
    are deterministic unless ``slip > 0``: then with probability ``slip`` the action is
    replaced by a uniformly random one of the four (possibly the intended one), so the
    intended move happens with probability :math:`1 - p + p/4`. Every step
    gives reward :math:`-1`. A task is an ordered pair :math:`(s_0, s_t)` of distinct
    special states; each episode draws a task uniformly at random, starts in
    :math:`s_0` and terminates on entering :math:`s_t`. The task index is an extra
    observation dimension (used for the policy, ignored by skill discovery).

    Parameters
    ----------
    layout : str, os.PathLike or None, default None
        The maze, see :func:`read_maze_layout`; by default the packaged 23 × 23
        four-room maze.
    doorway_room : {"first", "last", "separate"}, default "first"
        Where the doorway cells go in :attr:`ground_truth`. Rooms are numbered in the
        row-major order of their first cell. ``"first"``: each doorway joins the adjacent
        room with the smallest number; ``"last"``: the largest; ``"separate"``: each
        doorway is a cluster of its own, after the rooms.
    slip : float, default 0.0
        Probability :math:`p` that a step executes a uniformly random action instead of
        the chosen one. The draws come from the environment's random numbers (seeded by
        ``reset(seed=...)``): first a uniform number decides whether the step slips,
        then a second one picks the action, ``int(u * n_actions)``.

    Attributes
    ----------
    floor : list of tuple
        The floor cells (states) in index order; 488 for the packaged maze.
    n_states, n_actions, n_tasks : int
    actions : tuple of tuple
    special_states : tuple of tuple
        The special states, ordered by their digit.
    tasks : tuple of tuple
        All ordered pairs ``(s0, st)`` of distinct special states, in
        ``itertools.permutations`` order (12 for four special states).
    task_start, task_goal : numpy.ndarray of int
        State indices of each task's start and goal.
    doorways : tuple of tuple
        The bottleneck cells: floor cells with walls on both sides along one axis and
        floor on both sides along the other, in row-major order. For the packaged maze
        ``((6, 12), (12, 6), (12, 18), (18, 12))``.
    rooms : list of frozenset
        The 4-connected components of the floor without the doorways.
    ground_truth : list of frozenset
        The rooms with the doorways assigned according to ``doorway_room``. For the
        packaged maze the rooms are top-left, top-right, bottom-left, bottom-right, of
        sizes 123, 122, 122, 121 with ``"first"`` and 121, 122, 122, 123 with ``"last"``.
    next_state : numpy.ndarray of int, shape (n_states, n_actions)
        The intended successors as state indices (the whole model when ``slip = 0``):
        the fast stepping path.
    connectivity_graph : networkx.Graph
        The floor cells with an edge between 4-neighbours.
    reward : float
        ``-1.0``.

    Examples
    --------
    >>> from ogahc_nx.envs import FourRoomMaze
    >>> maze = FourRoomMaze()
    >>> maze.n_states, maze.n_tasks, [len(room) for room in maze.ground_truth]
    (488, 12, [123, 122, 122, 121])
    >>> maze.special_states
    ((6, 6), (6, 18), (18, 6), (18, 18))
    >>> maze.reset(seed=0, task=0)
    ((6, 6), 0)
    >>> maze.step(0)  # up
    ((5, 6), -1.0, False)

    A slippery maze: a move succeeds with probability 1 - 0.2 + 0.2 / 4 = 0.85.

    >>> slippery = FourRoomMaze(slip=0.2)
    >>> {t: round(p, 3) for t, p in slippery.transition_probabilities((6, 6), 0).items()}
    {(5, 6): 0.85, (7, 6): 0.05, (6, 5): 0.05, (6, 7): 0.05}

    References
    ----------
    .. [1] J. H. Metzen, "Online Skill Discovery using Graph-based Clustering",
       JMLR Workshop and Conference Proceedings 24 (EWRL 2012), Section 5.
    """

    reward = -1.0

    def __init__(self, layout=None, *, doorway_room="first", slip=0.0):
        if doorway_room not in _DOORWAY_ROOMS:
            raise ValueError(f"doorway_room must be one of {_DOORWAY_ROOMS}, got {doorway_room!r}")
        self.doorway_room = doorway_room
        self.slip = check_arguments("FourRoomMaze", slip=slip)["slip"]
        rows = read_maze_layout(layout)
        self.layout = "\n".join(rows)
        self.shape = (len(rows), len(rows[0]))
        is_floor = np.array([[ch != "#" for ch in row] for row in rows])
        self._is_floor = is_floor
        self.floor = [tuple(rc) for rc in np.argwhere(is_floor).tolist()]
        self.n_states = len(self.floor)
        self.actions = GRID_ACTIONS
        self.n_actions = len(self.actions)
        self._index = np.full(self.shape, -1, dtype=np.int64)
        self._index[is_floor] = np.arange(self.n_states)
        specials = sorted((ch, (r, c)) for r, row in enumerate(rows) for c, ch in enumerate(row) if ch.isdigit())
        self.special_states = tuple(rc for _, rc in specials)
        self.tasks = tuple(itertools.permutations(self.special_states, 2))
        self.n_tasks = len(self.tasks)
        self.task_start = np.array([self.encode_state(s) for s, _ in self.tasks], dtype=np.int64)
        self.task_goal = np.array([self.encode_state(t) for _, t in self.tasks], dtype=np.int64)
        self.next_state = self._next_state_table()
        self.doorways = self._find_doorways()
        self.rooms, self.ground_truth = self._partition()
        self.connectivity_graph = nx.Graph()
        self.connectivity_graph.add_nodes_from(self.floor)
        self.connectivity_graph.add_edges_from(
            (self.floor[s], self.floor[t])
            for s, t in zip(np.repeat(np.arange(self.n_states), self.n_actions), self.next_state.ravel())
            if s != t
        )
        self._rng = None
        self._state = None
        self._task = None

    # -- structure --------------------------------------------------------------
    def _floor_at(self, r, c):
        """Floor mask at arrays of cells, off-layout cells are walls."""
        h, w = self.shape
        inside = (r >= 0) & (r < h) & (c >= 0) & (c < w)
        out = np.zeros(r.shape, dtype=bool)
        out[inside] = self._is_floor[r[inside], c[inside]]
        return out

    def _next_state_table(self):
        cells = np.array(self.floor).reshape(-1, 2)
        table = np.empty((self.n_states, self.n_actions), dtype=np.int64)
        for k, (dr, dc) in enumerate(self.actions):
            r, c = cells[:, 0] + dr, cells[:, 1] + dc
            ok = self._floor_at(r, c)
            table[:, k] = np.arange(self.n_states)
            table[ok, k] = self._index[r[ok], c[ok]]
        return table

    def _find_doorways(self):
        cells = np.array(self.floor).reshape(-1, 2)
        r, c = cells[:, 0], cells[:, 1]
        up, down = self._floor_at(r - 1, c), self._floor_at(r + 1, c)
        left, right = self._floor_at(r, c - 1), self._floor_at(r, c + 1)
        door = (~up & ~down & left & right) | (~left & ~right & up & down)
        return tuple(self.floor[i] for i in np.flatnonzero(door))

    def _partition(self):
        mask = self._is_floor.copy()
        for r, c in self.doorways:
            mask[r, c] = False
        labels, n_rooms = ndimage.label(mask, structure=_FOUR_CONNECTED)
        # number the rooms by their first cell in row-major order
        firsts = [np.flatnonzero(labels.ravel() == k)[0] for k in range(1, n_rooms + 1)]
        order = np.argsort(firsts)
        renumber = np.zeros(n_rooms + 1, dtype=np.int64) - 1
        renumber[order + 1] = np.arange(n_rooms)
        room_of = renumber[labels]  # -1 for walls and doorways
        rooms = [frozenset(map(tuple, np.argwhere(room_of == k).tolist())) for k in range(n_rooms)]
        if self.doorway_room == "separate" or not rooms:
            return rooms, rooms + [frozenset([d]) for d in self.doorways]
        members = [set(room) for room in rooms]
        pending = list(self.doorways)
        pick = min if self.doorway_room == "first" else max
        while pending:
            # doorways next to a room (or to an already assigned doorway) join it
            assigned = {}
            for r, c in pending:
                adjacent = {
                    room_of[r + dr, c + dc]
                    for dr, dc in self.actions
                    if 0 <= r + dr < self.shape[0] and 0 <= c + dc < self.shape[1]
                }
                adjacent.discard(-1)
                if adjacent:
                    assigned[(r, c)] = pick(adjacent)
            if not assigned:  # cannot happen for a connected floor with a room
                break
            for (r, c), k in assigned.items():
                members[k].add((r, c))
                room_of[r, c] = k
            pending = [d for d in pending if d not in assigned]
        return rooms, [frozenset(m) for m in members]

    # -- encoding ---------------------------------------------------------------
    def encode_state(self, state):
        """The index of the floor cell ``(row, col)``; raises ValueError for walls."""
        try:
            r, c = state
        except (TypeError, ValueError):
            raise ValueError(f"state must be a pair (row, col), got {state!r}") from None
        if not (0 <= r < self.shape[0] and 0 <= c < self.shape[1]) or self._index[r, c] < 0:
            raise ValueError(f"state {state!r} is not a floor cell of the maze")
        return int(self._index[r, c])

    def decode_state(self, index):
        """The floor cell ``(row, col)`` of a state index."""
        if not 0 <= index < self.n_states:
            raise ValueError(f"index must be in [0, {self.n_states}), got {index!r}")
        return self.floor[int(index)]

    def successor(self, state, action):
        """The deterministic successor ``(row, col)`` of a state under an action index."""
        return self.floor[self.next_state[self.encode_state(state), self._action_index(action)]]

    def _action_index(self, action):
        return action_index(action, self.actions)

    def transition_probabilities(self, state, action):
        """``{successor (row, col): probability}`` of a move, slips included.

        Successors reached by several actions (e.g. bumps into walls) are merged; the
        keys are in action order.
        """
        s, a = self.encode_state(state), self._action_index(action)
        return {self.floor[t]: p for t, p in self._successor_probabilities(s, a).items()}

    def _successor_probabilities(self, s, a):
        """``{successor index: probability}`` of action index ``a`` in state index ``s``."""
        row = self.next_state[s]
        out = {}
        for b in range(self.n_actions):
            t = int(row[b])
            p = self.slip / self.n_actions + (1.0 - self.slip) * (b == a)
            if p > 0:
                out[t] = out.get(t, 0.0) + p
        return out

    def _task_index(self, task):
        if isinstance(task, bool) or not isinstance(task, (Integral, np.integer)) or not 0 <= task < self.n_tasks:
            raise ValueError(f"task must be an index in [0, {self.n_tasks}), got {task!r}")
        return int(task)

    # -- episodes ---------------------------------------------------------------
    def reset(self, *, seed=None, task=None):
        """Start an episode; returns ``(start_state, task_index)``.

        ``task`` chooses the task index, by default one is drawn uniformly; ``seed``
        reseeds the task draws.
        """
        if seed is not None or self._rng is None:
            self._rng = create_random_state(seed)
        if task is None:
            task = int(self._rng.random() * self.n_tasks)
        self._task = self._task_index(task)
        self._state = int(self.task_start[self._task])
        return self.floor[self._state], self._task

    def step(self, action):
        """Move; returns ``(next_state, reward, terminated)``.

        Raises RuntimeError if no episode is running (call :meth:`reset`).
        """
        if self._state is None:
            raise RuntimeError("no episode is running: call reset() first (also after reaching the goal)")
        a = self._action_index(action)
        if self.slip and self._rng.random() < self.slip:
            a = int(self._rng.random() * self.n_actions)
        t = int(self.next_state[self._state, a])
        terminated = t == self.task_goal[self._task]
        self._state = None if terminated else t
        return self.floor[t], self.reward, bool(terminated)

    def render(self, state=None):
        """The layout as text, with ``A`` at ``state`` (a ``(row, col)``) if given."""
        rows = [list(row) for row in self.layout.split("\n")]
        if state is not None:
            r, c = self.decode_state(self.encode_state(state))
            rows[r][c] = "A"
        return "\n".join("".join(row) for row in rows)

    def __repr__(self):
        slip = f", slip={self.slip:g}" if self.slip else ""
        return f"{type(self).__name__}(shape={self.shape}, n_states={self.n_states}, n_tasks={self.n_tasks}{slip})"


