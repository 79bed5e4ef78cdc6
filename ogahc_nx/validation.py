r"""Argument checks shared by the clustering, SMOOTH and OGAHC, and the paper's constants.

Every public function validates its arguments once, at its boundary, with these checks;
each raises a ``TypeError`` or ``ValueError`` that names the argument and the bad value.

The checks of plain values are declarative, in the spirit of scikit-learn's
``_parameter_constraints``: a table maps each argument to the constraints it may satisfy
(:class:`Interval`, :class:`Options`, ``"boolean"``, ``"callable"``, ``None``, a type;
defined in :mod:`ogahc_nx._param_validation` and exported here), and
:func:`validate_parameters` checks them all at once, raising
:class:`~ogahc_nx.errors.ParameterError` (both a ``ValueError`` and a ``TypeError``) whose
message names the argument -- or, through ``names=``, the command-line option that set it.
The tables of the public entry points are here (``LGP_PARAMETERS``, ...), beside the
constants they use.

References
----------
.. [1] J. H. Metzen, "Online Skill Discovery using Graph-based Clustering", EWRL 2012,
   Sections 3.2-3.4 and 4 (ψ = -0.075; ψ_M = 50 is the experiments' value for M).
"""
import math
import os
import sys
from numbers import Integral, Real

import networkx as nx
from networkx.utils import not_implemented_for

from ._param_validation import (  # noqa: F401 (exported here: the names of the tables)
    Interval, Options, check_int, check_real, nested_checks_skipped, skip_nested_checks,
    validate_parameters)
from .errors import ParameterError

__all__ = [
    "AUTO_PSI",
    "CRITERIA",
    "DEFAULT_PSI",
    "M_PSI",
    "NEIGHBORS",
    "PAPER_PSI",
    "WEIGHT_SCHEMES",
    "PARAMETERS",
    "SELF_LOOPS",
    "TERMINAL_HANDLING",
    "Interval",
    "Options",
    "check_arguments",
    "check_int",
    "check_real",
    "validate_parameters",
    "check_criterion",
    "check_neighbors",
    "check_positive_int",
    "check_psi",
    "check_rho",
    "check_scheme",
    "check_stop",
    "check_transition_graph",
    "default_psi",
    "nested_checks_skipped",
    "skip_nested_checks",
]

#: The paper's threshold ψ for the N̂cut linkage (Section 4): pairs merge while
#: :math:`-\hat N_{cut} \le -0.075`.
PAPER_PSI = -0.075

#: ``psi=AUTO_PSI`` asks for the automatic stop (:mod:`ogahc_nx.stopping`).
AUTO_PSI = "auto"

#: The threshold ψ of Mannor's M linkage used by the experiments (the offline strategy of
#: Section 4.2). M is on another scale than :math:`-\hat N_{cut}`: :math:`M \ge 0`, so
#: :data:`PAPER_PSI` would never merge. For clusters of sizes :math:`a \le b` joined by
#: :math:`e` edges :math:`M = a \log b / e`: growing a room from singletons costs
#: :math:`M \lesssim 10`, joining two rooms of about 120 states through a one-state door
#: about 140; 50 lies between the two on the 23 x 23 four-room maze. It depends on the
#: sizes of the rooms, so it is a starting point, not a constant of the method.
M_PSI = 50.0

#: The linkage criteria of Section 3.2.
CRITERIA = ("ncut", "m")

#: The threshold ψ used when none is given (nor a number of clusters), by criterion.
DEFAULT_PSI = {"ncut": PAPER_PSI, "m": M_PSI}

#: The edge-weight schemes of Section 3.1.
WEIGHT_SCHEMES = ("uniform", "on_policy", "off_policy")

#: Named neighbour searches of SMOOTH (a callable is accepted too).
NEIGHBORS = ("auto", "euclidean", "hops")

#: Values of ``self_loops`` (abstractions, the recorder): keep or drop the transitions that
#: stay in their abstract state.
SELF_LOOPS = ("keep", "drop")

#: Values of ``terminal`` in :func:`ogahc_nx.cluster_with_terminal_states`.
TERMINAL_HANDLING = ("attach", "cluster", "separate")


def check_criterion(criterion):
    """Raise unless ``criterion`` is one of :data:`CRITERIA`.

    Examples
    --------
    >>> from ogahc_nx.validation import check_criterion
    >>> check_criterion("ncut")
    'ncut'
    >>> check_criterion("single")
    Traceback (most recent call last):
    ...
    ogahc_nx.errors.ParameterError: unknown criterion 'single'; expected one of ('ncut', 'm')
    """
    return validate_parameters(_CRITERION, {"criterion": criterion})["criterion"]


def default_psi(criterion):
    """The threshold ψ of ``criterion`` when none is given: :data:`DEFAULT_PSI`.

    Examples
    --------
    >>> from ogahc_nx.validation import default_psi
    >>> default_psi("ncut"), default_psi("m")
    (-0.075, 50.0)
    """
    if isinstance(criterion, str) and criterion in DEFAULT_PSI:  # checked by the caller's table
        return DEFAULT_PSI[criterion]
    check_criterion(criterion)  # raises


def check_scheme(weights, *, allow_none=True):
    """Raise unless ``weights`` names a scheme of :data:`WEIGHT_SCHEMES` (or is None).

    Examples
    --------
    >>> from ogahc_nx.validation import check_scheme
    >>> check_scheme("off_policy"), check_scheme(None)
    ('off_policy', None)
    """
    if weights is None and allow_none:
        return None
    return validate_parameters({"weights": [_SCHEME]}, {"weights": weights})["weights"]


def check_psi(psi, *, name="psi"):
    """ψ as a float: a real number, not NaN.

    Examples
    --------
    >>> from ogahc_nx.validation import check_psi, PAPER_PSI
    >>> check_psi(PAPER_PSI)
    -0.075
    """
    if isinstance(psi, bool) or not isinstance(psi, Real):
        raise ParameterError(f"{name} must be a real number, got {psi!r}", name)
    if math.isnan(psi):
        raise ParameterError(f"{name} must not be NaN", name)
    return float(psi)


def check_stop(psi, n_clusters, *, required):
    """The stopping rule of Algorithm 1: ``(psi, n_clusters)``, validated.

    With ``required=True`` exactly one of the two must be given. ``psi`` is a real
    number or ``"auto"`` (the automatic stop, which takes no ``n_clusters``). A rule
    between two arguments, so a function rather than an entry of a table.

    Examples
    --------
    >>> from ogahc_nx.validation import check_stop
    >>> check_stop(-0.5, None, required=True)
    (-0.5, None)
    >>> check_stop(None, None, required=True)
    Traceback (most recent call last):
    ...
    ogahc_nx.errors.ParameterError: give exactly one of psi (linkage threshold, or 'auto') and n_clusters (number of clusters); got psi=None, n_clusters=None
    """
    if nested_checks_skipped():  # checked by the entry point (skip_nested_checks)
        return psi, n_clusters
    if (required or psi == AUTO_PSI) and (psi is None) == (n_clusters is None):
        raise ParameterError(
            "give exactly one of psi (linkage threshold, or 'auto') and {n_clusters} (number "
            f"of clusters); got psi={psi!r}, n_clusters={n_clusters!r}", ("psi", "n_clusters")
        )
    if isinstance(psi, str):
        if psi != AUTO_PSI:
            raise ParameterError(f"psi must be a real number or {AUTO_PSI!r}, got {psi!r}", "psi")
    elif psi is not None:
        psi = check_psi(psi)
    if n_clusters is not None:
        if isinstance(n_clusters, bool) or not isinstance(n_clusters, Integral):
            raise ParameterError(f"n_clusters must be an int, got {n_clusters!r}", "n_clusters")
        if n_clusters < 1:
            raise ParameterError(f"n_clusters must be >= 1, got {n_clusters}", "n_clusters")
        n_clusters = int(n_clusters)
    return psi, n_clusters


def check_rho(rho):
    """ρ of SMOOTH: a finite real number >= 0 (returned as given).

    The table entry ``"rho"`` of :data:`PARAMETERS` (``smooth``, ``OGAHC``,
    ``analyse_transitions``) as a function, for the setter of ``OGAHC.rho``.

    Examples
    --------
    >>> from ogahc_nx.validation import check_rho
    >>> check_rho(2)
    2
    >>> check_rho(-1)
    Traceback (most recent call last):
    ...
    ogahc_nx.errors.ParameterError: rho must be a finite number >= 0, got -1
    """
    validate_parameters({"rho": [_RHO]}, {"rho": rho})
    return rho


def check_neighbors(neighbors):
    """SMOOTH's ``neighbors``: one of :data:`NEIGHBORS` or a callable.

    Examples
    --------
    >>> from ogahc_nx.validation import check_neighbors
    >>> check_neighbors("hops")
    'hops'
    """
    return validate_parameters({"neighbors": _NEIGHBORS}, {"neighbors": neighbors})["neighbors"]


def check_positive_int(value, name, *, allow_none=False):
    """A positive int (``every=``, ``m=``, ...); a ParameterError naming ``name`` otherwise.

    Examples
    --------
    >>> from ogahc_nx.validation import check_positive_int
    >>> check_positive_int(500, "every")
    500
    >>> check_positive_int(0, "every", allow_none=True)
    Traceback (most recent call last):
    ...
    ogahc_nx.errors.ParameterError: every must be a positive int or None, got 0
    """
    allowed = [_POSITIVE_INT, None] if allow_none else [_POSITIVE_INT]
    return validate_parameters({name: allowed}, {name: value})[name]


def check_transition_graph(G, *, name="G"):
    """Raise unless ``G`` is a sample transition graph: a directed simple graph.

    A ``TypeError`` for a non-graph; :class:`networkx.NetworkXNotImplemented` (through
    :func:`networkx.utils.not_implemented_for`, as the public functions use it) for an
    undirected graph or a multigraph, which would otherwise be clustered silently wrong.

    Examples
    --------
    >>> import networkx as nx
    >>> from ogahc_nx.validation import check_transition_graph
    >>> check_transition_graph(nx.MultiDiGraph())
    Traceback (most recent call last):
    ...
    networkx.exception.NetworkXNotImplemented: not implemented for multigraph type
    """
    if not isinstance(G, nx.Graph):
        raise TypeError(f"{name} must be a networkx.DiGraph sample transition graph, got {type(G).__name__}")
    return _directed_simple(G)


@not_implemented_for("undirected")
@not_implemented_for("multigraph")
def _directed_simple(G):
    return G


def check_arguments(entry, **values):
    """Check the arguments of the public entry point ``entry`` with its table.

    ``entry`` is a key of :data:`PARAMETERS` (``"smooth"``, ``"OGAHC"``, ...);
    ``values`` are some of its arguments. Returns them converted, as
    :func:`validate_parameters`; ``None`` where the table allows it (the default of an
    optional argument) needs no check.

    Examples
    --------
    >>> from ogahc_nx.validation import check_arguments
    >>> check_arguments("smooth", rho=2, neighbors="hops")
    {'rho': 2.0, 'neighbors': 'hops'}
    >>> check_arguments("smooth", rho=-1)
    Traceback (most recent call last):
    ...
    ogahc_nx.errors.ParameterError: rho must be a finite number >= 0, got -1
    """
    table = PARAMETERS[entry]
    given = {k: v for k, v in values.items() if v is not None or None not in table[k]}
    return {**values, **validate_parameters(table, given)}


# -- the tables of the public entry points ------------------------------------------------------
_POSITIVE_INT = Interval(Integral, 1, None, description="a positive int")
_POSITIVE_INTEGER = Interval(Integral, 1, None, description="a positive integer")
_NON_NEGATIVE_INT = Interval(Integral, 0, None, description="a non-negative int")
_NON_NEGATIVE_INTEGER = Interval(Integral, 0, None, description="a non-negative integer")
_REAL = Interval(Real, None, None)
_INT_1, _INT_2 = Interval(Integral, 1, None), Interval(Integral, 2, None)
_PROBABILITY = Interval(Real, 0, 1)
_HALF_OPEN = Interval(Real, 0, 0.5, closed="neither", description="a number in (0, 0.5)")
_GYM_SEED = Interval(Integral, 0, None, description="an int >= 0 (Gymnasium's seeds are)")
_RHO = Interval(Real, 0, math.inf, closed="left", description="a finite number >= 0")
_CRITERION = {"criterion": [Options(CRITERIA, message="unknown criterion {value!r}; expected one of {options}")]}
_SCHEME = Options(WEIGHT_SCHEMES, message="unknown weight scheme {value!r}; expected one of {options}")
_NEIGHBORS = [Options(NEIGHBORS), "callable"]

#: The argument tables of the public entry points: ``{entry point: {argument: [constraint,
#: ...]}}``, checked by :func:`check_arguments` once per call, where the entry point is
#: called (a public function calling another calls its unchecked private twin, or passes
#: on only what the other checks). The stopping rule ``psi``/``n_clusters`` is a relation
#: between two arguments: :func:`check_stop`; ``engine`` is checked where it is resolved
#: (:func:`ogahc_nx._engine.resolve_engine`, which also knows the graph and constraints).
PARAMETERS = {
    "Agglomeration": _CRITERION,
    "agglomerative_clustering": {"refine": ["boolean"]},
    # OGAHC's psi and rho: their setters (check_stop, check_rho), also on assignment
    "OGAHC": {**_CRITERION, "weights": [_SCHEME, None], "neighbors": _NEIGHBORS,
              "every": [_POSITIVE_INT, None],
              "history": [Interval(Integral, 0, None, message=(
                  "history must be None (keep every update), 0 (keep none) or a positive int "
                  "(keep the last ones), got {value!r}")), None]},
    "ogahc_partitions": {"every": [_POSITIVE_INT]},
    "offline_clustering": {"m": [_POSITIVE_INT, None]},
    "smooth": {"rho": [_RHO], "neighbors": _NEIGHBORS},
    "pseudo_counts": {"rho": [_RHO], "neighbors": _NEIGHBORS},
    "smoothed_weighted_edges": {"rho": [_RHO], "neighbors": _NEIGHBORS},
    "nearest_neighbors": {"neighbors": _NEIGHBORS},
    "refine_partition": {**_CRITERION, "bridges": ["boolean"], "max_passes": [_POSITIVE_INT, None]},
    "betweenness_bottlenecks": {"k": [_POSITIVE_INTEGER, None], "radius": [_POSITIVE_INTEGER],
                                "min_score": [_REAL, None]},
    "compare_bottlenecks": {"tolerance": [_NON_NEGATIVE_INTEGER]},
    "skill_prototypes": {"r_p": [_REAL]},
    "LocalGraphPartitioning": {
        "t_o": [Interval(Integral, 1, None)],
        "t_p": [Interval(Real, 0, 1)],
        "psi": [_REAL],
        "l_o": [Interval(Integral, 2, None)],
        "h": [Interval(Integral, 2, None)],
        "update_frequency": [Interval(Integral, 1, None)],
    },
    "read_transitions": {"chunk_size": [_POSITIVE_INTEGER]},
    # optional arguments (None: the default) are checked when given
    "analyse_transitions": {**_CRITERION, "weights": [_SCHEME], "online_every": [_POSITIVE_INT],
                            "rho": [_RHO], "refine": ["boolean"], "betweenness_k": [_NON_NEGATIVE_INT],
                            "tolerance": [_NON_NEGATIVE_INT], "terminal": [Options(TERMINAL_HANDLING)]},
    "cluster_with_terminal_states": {"terminal": [Options(TERMINAL_HANDLING)]},
    "abstract_transitions": {"self_loops": [Options(SELF_LOOPS)]},  # and abstract_counts
    "TransitionRecorder": {"self_loops": [Options(SELF_LOOPS)]},
    # agents (ogahc_nx.agents)
    "SkillLibrary": {"r_p": [_REAL]},  # and LGPDiscovery's r_p
    "OGAHCDiscovery": {"every": [_INT_1]},  # the rest: OGAHC's
    "OfflineClustering": {"m": [_INT_1], **_CRITERION},
    "HierarchicalAgent": {"n_states": [_INT_1], "n_actions": [_INT_1], "n_tasks": [_INT_1],
                          "gamma": [_PROBABILITY], "alpha": [Interval(Real, 0, 1, closed="right")],
                          "beta": [_PROBABILITY], "q_init": [_REAL],
                          "option_init": [Options(("prototype", "q_init"))]},
    "HierarchicalAgent.run_episode": {"slip": [_PROBABILITY]},
    "SkillOption": {"n_states": [_INT_1], "n_actions": [_INT_1]},
    "run_multitask": {"n_episodes": [_INT_1], "max_steps": [_INT_1]},
    # graph families and generators (ogahc_nx.envs)
    "FourRoomMaze": {"slip": [Interval(Real, 0, 1, description="a probability in [0, 1]")]},
    "ClusterGridMDP": {"size": [Interval(Integral, 2, None, description=(
                           "an integer >= 2 (start and terminal differ)"))],
                       "chi": [Interval(Real, 0, 1, description="a number in [0, 1]")]},
    "ContinuousRooms": {"step": [_HALF_OPEN], "door": [_HALF_OPEN],
                        "wall": [Interval(Real, 0, 0.5, closed="left", description="a number in [0, 0.5)")]},
    "ContinuousRooms.random_walk": {"n_steps": [_POSITIVE_INT], "repeat": [_POSITIVE_INT]},
    "epsilon_schedule": {"n": [_NON_NEGATIVE_INTEGER],
                         "epsilon_decay": [Interval(Real, 0, 1, description="a number in [0, 1]")]},
    "cluster_grid": {"size": [_INT_1], "n_clusters": [_INT_1]},
    "rooms_with_doors": {"n_rows": [_INT_1], "n_cols": [_INT_1], "side": [_INT_1]},
    "hierarchical_rooms": {"n_wings": [_INT_2], "n_rows": [_INT_1], "n_cols": [_INT_1],
                           "side": [_INT_1], "corridor": [_INT_1]},
    "open_grid": {"n_rows": [_INT_1], "n_cols": [_INT_1, None]},
    "torus_walk": {"side": [_INT_2], "n_steps": [_INT_1]},
    "towers_of_hanoi": {"n_discs": [_INT_2]},
    "ring_of_cliques": {"n_cliques": [_INT_2], "clique_size": [_INT_2], "slip": [_PROBABILITY],
                        "tries": [_INT_1]},
    "planted_partition_walk": {"n_blocks": [_INT_1], "block_size": [_INT_2], "p_in": [_PROBABILITY],
                               "p_out": [_PROBABILITY], "n_steps": [_INT_1]},
    "cluster_grid_walk": {"n_steps": [_INT_1]},
    "four_room_walk": {"n_steps": [_INT_1]},
    # experiments (ogahc_nx.experiments) and ogahc-nx experiment NAME's common options
    "experiment": {"n_mdps": [_POSITIVE_INTEGER, None], "workers": [_POSITIVE_INTEGER, None],
                   "n_transitions": [_POSITIVE_INTEGER, None], "seed": [_NON_NEGATIVE_INTEGER]},
    "linkage_experiment": {"n_mdps": [_POSITIVE_INT], "n_transitions": [_POSITIVE_INT]},
    "online_experiment": {"n_mdps": [_POSITIVE_INT], "n_transitions": [_POSITIVE_INT],
                          "every": [_POSITIVE_INT]},
    "multitask_experiment": {"runs": [_POSITIVE_INT], "episodes": [_POSITIVE_INT],
                             "slip": [Interval(Real, 0, 1, description="a probability in [0, 1]")]},
    "skill_kinds_experiment": {"runs": [_POSITIVE_INT], "episodes": [_POSITIVE_INT], "t_o": [_POSITIVE_INT]},
    "task_seeds": {"seed": [_NON_NEGATIVE_INT], "n_tasks": [_NON_NEGATIVE_INT]},
    "make_executor": {"workers": [_POSITIVE_INT]},
    # abstractions, baselines and drawings
    "KMeansAbstraction": {"n_states": [_POSITIVE_INT], "iterations": [_POSITIVE_INT]},
    "community_partition": {"seed": [_NON_NEGATIVE_INT, None],
                          "resolution": [Interval(Real, 0, math.inf, closed="neither",
                                                  description="a positive finite number")]},
    "draw_online": {"max_panels": [_POSITIVE_INTEGER], "ncols": [_POSITIVE_INTEGER]},
    "draw_dendrogram": {"cut": [Interval(Real, 0, None, description="a non-negative number"), None]},
    "record_environment": {"steps": [_POSITIVE_INT], "repeat_action": [_POSITIVE_INT],
                           "seed": [_GYM_SEED], "reset_seed": [_GYM_SEED]},
}


def caller_stacklevel():
    """The ``stacklevel`` for :func:`warnings.warn` that points at the user's code.

    The first frame outside ogahc_nx and networkx (whose ``not_implemented_for``
    wrappers add a number of frames that differs between the first call and later ones),
    counted from the function that calls :func:`warnings.warn`.

    Examples
    --------
    >>> import warnings
    >>> from ogahc_nx.validation import caller_stacklevel
    >>> caller_stacklevel() >= 1
    True
    """
    inside = (os.path.dirname(os.path.abspath(__file__)),
              os.path.dirname(os.path.abspath(nx.__file__)))
    frame, level = sys._getframe(1), 1  # the frame that will call warnings.warn
    while frame is not None and (frame.f_code.co_filename.startswith(inside)
                                 or "networkx.utils.decorators.argmap" in frame.f_code.co_filename):
        frame, level = frame.f_back, level + 1
    return level
