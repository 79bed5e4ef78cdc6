r"""Four rooms in the unit square with continuous positions and moves.

The square :math:`[0, 1)^2` is divided into four rooms by a vertical wall around
:math:`x = 1/2` and a horizontal wall around :math:`y = 1/2`, both ``wall`` thick; each
half of each wall has one doorway (an opening of width ``door``). The state is the
position :math:`(x, y)`, an action is a direction vector :math:`a \in [-1, 1]^2`, and a
step moves the agent by ``step * a / max(1, |a|)``; a move that would end in or pass
through a wall (or leave the square) leaves the agent where it is. A random walk through it is
the continuous counterpart of the paper's four-room maze: a grid or k-means abstraction of
the positions should give back the four rooms.

:class:`ContinuousRooms` is pure NumPy; its Gymnasium version is
:class:`~ogahc_nx.envs.gym_envs.ContinuousRoomsEnv` (id ``ogahc_nx/ContinuousRooms-v0``).
"""
import numpy as np

from ..validation import check_arguments

__all__ = ["ContinuousRooms"]


class ContinuousRooms:
    r"""Four rooms with continuous positions (see the module notes).

    Parameters
    ----------
    step : float, default 0.02
        Length of a move with ``|a| >= 1``.
    door : float, default 0.1
        Width of each doorway; the doorways are centred at 1/4 and 3/4 of each wall.
    wall : float, default 0.04
        Thickness of the walls (0 for walls of no thickness).

    Examples
    --------
    >>> import numpy as np
    >>> from ogahc_nx.envs import ContinuousRooms
    >>> rooms = ContinuousRooms()
    >>> rooms.move(np.array([0.47, 0.10]), np.array([1.0, 0.0])).tolist()  # the wall
    [0.47, 0.1]
    >>> rooms.move(np.array([0.47, 0.25]), np.array([1.0, 0.0])).round(2).tolist()  # a door
    [0.49, 0.25]
    >>> rooms.room(np.array([[0.1, 0.9], [0.7, 0.2]])).tolist()
    [1, 2]
    """

    def __init__(self, step=0.02, door=0.1, wall=0.04):
        check_arguments("ContinuousRooms", step=step, door=door, wall=wall)
        self.step = float(step)
        self.door = float(door)
        self.wall = float(wall)
        self.doors = ((0.25 - door / 2, 0.25 + door / 2), (0.75 - door / 2, 0.75 + door / 2))

    def _in_door(self, u):
        return any(lo < u < hi for lo, hi in self.doors)

    def move(self, position, action):
        """The position after one move from ``position`` with direction ``action``."""
        a = np.clip(np.asarray(action, dtype=float).reshape(2), -1.0, 1.0)
        norm = float(np.hypot(a[0], a[1]))
        target = position + self.step * a / max(1.0, norm)
        if not ((0 <= target) & (target < 1)).all():
            return position.copy()
        for d in (0, 1):
            other = 1 - d
            if (position[d] - 0.5) * (target[d] - 0.5) <= 0:  # passes the wall's middle
                if not self._in_door((position[other] + target[other]) / 2):
                    return position.copy()
            if abs(target[d] - 0.5) < self.wall / 2 and not self._in_door(target[other]):
                return position.copy()
        return target

    def room(self, positions):
        """The room of each position: ``2 * (x >= 1/2) + (y >= 1/2)`` (doorways split in the middle)."""
        P = np.asarray(positions, dtype=float).reshape(-1, 2)
        return (2 * (P[:, 0] >= 0.5) + (P[:, 1] >= 0.5)).astype(np.int64)

    def random_walk(self, n_steps, *, repeat=5, start=(0.25, 0.25), seed=None):
        """A random walk: a uniform direction, held for ``repeat`` moves, then a new one.

        Returns
        -------
        dict
            ``observations`` (shape ``(n_steps + 1, 2)``) and ``actions`` (shape
            ``(n_steps, 2)``): one episode, as :func:`ogahc_nx.io.from_episodes` reads it.
        """
        check_arguments("ContinuousRooms.random_walk", n_steps=n_steps, repeat=repeat)
        rng = np.random.default_rng(seed)
        angles = rng.uniform(0, 2 * np.pi, -(-n_steps // repeat))
        directions = np.repeat(np.column_stack([np.cos(angles), np.sin(angles)]), repeat, axis=0)
        directions = directions[:n_steps]
        obs = np.empty((n_steps + 1, 2))
        obs[0] = start
        for t in range(n_steps):
            obs[t + 1] = self.move(obs[t], directions[t])
        return {"observations": obs, "actions": directions}
