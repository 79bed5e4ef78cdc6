r"""ogahc_nx — skills and bottlenecks in RL state-transition graphs (OGAHC) on NetworkX.

The public face is :data:`__all__`: the functions and classes a user needs, plus the
subpackages :mod:`ogahc_nx.io` (transition logs) and, loaded on first access (so that
``import ogahc_nx`` stays quick), :mod:`ogahc_nx.draw` (pictures), :mod:`ogahc_nx.envs`
(the paper's environments), :mod:`ogahc_nx.agents` (the hierarchical agent of Section 5),
:mod:`ogahc_nx.analysis` (what ``ogahc-nx analyse`` runs) and :mod:`ogahc_nx.experiments`
(the paper's figures). ``docs/architecture.md`` says which module owns what.

Importing the package imports neither Gymnasium nor pandas/pyarrow: the
:class:`TransitionRecorder` loads Gymnasium on first access, and the environments'
Gymnasium ids are registered by ``import ogahc_nx.envs.gym_envs`` (or
``gymnasium.make("ogahc_nx.envs.gym_envs:ogahc_nx/FourRoomMaze-v0")``).

Examples
--------
>>> import ogahc_nx as ox
>>> G = ox.transition_graph([(0, "r", 1), (1, "r", 2), (2, "l", 1), (1, "l", 0)])
>>> sorted(G.edges)
[(0, 1), (1, 0), (1, 2), (2, 1)]
"""
import importlib
import warnings

__version__ = "0.1.0"

from .sample_graph import add_transitions, transition_graph
from .weights import edge_weights
from .linkages import connectivity_mass, linkage
from .boundaries import boundary, bottlenecks
from .skills import SkillPrototype, skill_prototypes
from .constraints import PartitionConstraint
from .agglomerative import Agglomeration, Merge, agglomerative_clustering
from .refinement import refine_partition
from .metrics import accordance, adjusted_rand_index
from .smoothing import smooth
from .online import OGAHC, UpdateRecord, offline_clustering, ogahc_partitions
from .lgp import LocalGraphPartitioning
from .baselines import betweenness_bottlenecks, compare_bottlenecks
from .partition_baselines import community_partition, compare_partitions
from .errors import InputError, ParameterError, StateFileError, TransitionFileError
from .io import (from_arrays, from_episodes, from_replay_buffer, read_minari, read_partition,
                 read_terminal_states, read_transitions)
from .abstractions import GridAbstraction, KMeansAbstraction
from .absorbing import attach_states, cluster_with_terminal_states
from . import io  # noqa: F401  (a public subpackage; agents, draw, envs load on first access)

__all__ = [
    # the sample transition graph (Section 3.1)
    "transition_graph",
    "add_transitions",
    "edge_weights",
    # transition logs and live environments
    "read_transitions",
    "from_episodes",
    "from_arrays",
    "from_replay_buffer",
    "TransitionRecorder",
    "TransitionFileError",
    "read_minari",
    "read_partition",
    "read_terminal_states",
    # continuous observations and terminal states
    "GridAbstraction",
    "KMeansAbstraction",
    "cluster_with_terminal_states",
    "attach_states",
    # linkage criteria (Section 3.2)
    "connectivity_mass",
    "linkage",
    # Algorithm 1 (Section 3.3)
    "agglomerative_clustering",
    "Agglomeration",
    "Merge",
    "PartitionConstraint",
    "refine_partition",
    # Algorithm 2 (Section 3.4)
    "OGAHC",
    "ogahc_partitions",
    "UpdateRecord",
    "smooth",
    "offline_clustering",
    "StateFileError",
    # bottlenecks and skills (Section 3.5)
    "boundary",
    "bottlenecks",
    "skill_prototypes",
    "SkillPrototype",
    # evaluation and baselines
    "accordance",
    "adjusted_rand_index",
    "betweenness_bottlenecks",
    "compare_bottlenecks",
    "community_partition",
    "compare_partitions",
    "LocalGraphPartitioning",
    # errors a user can act on (the command line reports them in one line)
    "InputError",
    "ParameterError",
    # subpackages
    "agents",
    "draw",
    "envs",
    "io",
]

#: Names loaded on first access: Gymnasium is an optional extra.
_LAZY = {"TransitionRecorder": "ogahc_nx.recorder"}

#: Names that ``import ogahc_nx`` exposed before 0.2, with where they live now. They keep
#: working for one release with a DeprecationWarning.
_MOVED = {
    "BetweennessMaximum": "ogahc_nx.baselines",
    "BottleneckComparison": "ogahc_nx.baselines",
    "CRITERIA": "ogahc_nx.linkages",
    "DISTANCE_OPTIONS": "ogahc_nx.baselines",
    "GRID_ACTIONS": "ogahc_nx.envs.generators",
    "WEIGHT_SCHEMES": "ogahc_nx.weights",
    "canonical_order": "ogahc_nx.partitions",
    "check_partition": "ogahc_nx.partitions",
    "cluster_grid_transitions": "ogahc_nx.envs.generators",
    "decode_grid_state": "ogahc_nx.envs.generators",
    "encode_grid_state": "ogahc_nx.envs.generators",
    "episode_transitions": "ogahc_nx.io",
    "iter_transition_chunks": "ogahc_nx.io",
    "local_transition_graph": "ogahc_nx.lgp",
    "m_linkage_value": "ogahc_nx.linkages",
    "ncut_bisection": "ogahc_nx.lgp",
    "ncut_linkage_value": "ogahc_nx.linkages",
    "nearest_neighbors": "ogahc_nx.smoothing",
    "transition_distances": "ogahc_nx.baselines",
    "weighted_edges": "ogahc_nx.weights",
}


#: Documented subpackages loaded on first access (``ox.analysis.analyse_transitions``):
#: they import Matplotlib, SciPy's image tools or the experiments' dependencies only when
#: used (``import ogahc_nx`` took 0.63 s with them; 0.30 s now, with SciPy loaded on first use too).
_LAZY_SUBPACKAGES = ("agents", "analysis", "draw", "envs", "experiments")


def __getattr__(name):
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    if name in _LAZY_SUBPACKAGES:
        return importlib.import_module(f"ogahc_nx.{name}")
    if name in _MOVED:
        warnings.warn(
            f"ogahc_nx.{name} is deprecated and will be removed in 0.3; "
            f"use {_MOVED[name]}.{name}",
            DeprecationWarning,
            stacklevel=2,
        )
        return getattr(importlib.import_module(_MOVED[name]), name)
    raise AttributeError(f"module 'ogahc_nx' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__) | set(_LAZY_SUBPACKAGES))
