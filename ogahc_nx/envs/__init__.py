r"""Environments of the paper's experiments.

* :class:`ClusterGridMDP` — the random cluster-grid MDPs of Section 4, with
  :func:`sample_trajectory` for ε-greedy sample transitions;
* :class:`FourRoomMaze` — the multi-task four-room maze of Section 5;
* :mod:`~ogahc_nx.envs.graph_families` — sample transition graphs with a known structure
  (Towers of Hanoi, rooms, open grids, random walks, ...), scored by
  :func:`score_partition` (:mod:`~ogahc_nx.envs.family_scores`).

Both are pure NumPy. Their Gymnasium versions :class:`ClusterGridEnv` and
:class:`FourRoomMazeEnv` (ids ``ogahc_nx/ClusterGrid-v0`` and
``ogahc_nx/FourRoomMaze-v0``) need the ``gym`` extra; they are loaded on first access. Importing this package does not
import Gymnasium: the ids are registered by ``import ogahc_nx.envs.gym_envs``, by
:func:`register_envs`, or in one go by
``gymnasium.make("ogahc_nx.envs.gym_envs:ogahc_nx/FourRoomMaze-v0")``.
"""
from .cluster_grid import *  # noqa: F401,F403
from .four_room import *  # noqa: F401,F403
from .trajectories import *  # noqa: F401,F403
from .graph_families import *  # noqa: F401,F403
from .family_scores import *  # noqa: F401,F403
from .continuous_rooms import ContinuousRooms
from . import cluster_grid as _cluster_grid, four_room as _four_room, trajectories as _trajectories
from . import graph_families as _graph_families, family_scores as _family_scores

__all__ = (_cluster_grid.__all__ + _four_room.__all__ + _trajectories.__all__
           + _graph_families.__all__ + _family_scores.__all__
           + ["ContinuousRooms", "register_envs"])

#: Gymnasium ids and entry points of the environments.
GYMNASIUM_ENVS = {
    "ogahc_nx/ClusterGrid-v0": "ogahc_nx.envs.gym_envs:ClusterGridEnv",
    "ogahc_nx/FourRoomMaze-v0": "ogahc_nx.envs.gym_envs:FourRoomMazeEnv",
    "ogahc_nx/ContinuousRooms-v0": "ogahc_nx.envs.gym_envs:ContinuousRoomsEnv",
}

_GYM_CLASSES = ("ClusterGridEnv", "FourRoomMazeEnv", "ContinuousRoomsEnv")


def __getattr__(name):
    if name in _GYM_CLASSES:
        try:
            from . import gym_envs
        except ImportError as err:
            raise ImportError(
                f"ogahc_nx.envs.{name} needs Gymnasium: install the extra with "
                "`pip install ogahc_nx[gym]`"
            ) from err
        return getattr(gym_envs, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def register_envs():
    """Register the Gymnasium ids (idempotent); needs the ``gym`` extra.

    Registers every id of :data:`GYMNASIUM_ENVS` that is not registered yet, with an
    entry point that imports :mod:`ogahc_nx.envs.gym_envs` only when
    :func:`gymnasium.make` is called. Called on ``import ogahc_nx.envs.gym_envs``.

    Returns
    -------
    None

    Raises
    ------
    ImportError
        If Gymnasium is not installed.

    Examples
    --------
    >>> import gymnasium
    >>> from ogahc_nx.envs import register_envs
    >>> register_envs()
    >>> register_envs()  # a second call changes nothing
    >>> "ogahc_nx/FourRoomMaze-v0" in gymnasium.registry
    True
    >>> env = gymnasium.make("ogahc_nx/FourRoomMaze-v0")
    >>> env.action_space
    Discrete(4)
    >>> obs, info = env.reset(seed=0)
    >>> sorted(info)
    ['state', 'task']
    >>> env.close()
    """
    try:
        from gymnasium.envs.registration import register, registry
    except ImportError as err:
        raise ImportError("registering the environments needs Gymnasium: `pip install ogahc_nx[gym]`") from err
    for env_id, entry_point in GYMNASIUM_ENVS.items():
        if env_id not in registry:
            register(id=env_id, entry_point=entry_point)
