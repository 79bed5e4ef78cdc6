r"""The analysis pipeline: cluster, find bottlenecks, compare with betweenness maxima.

:func:`analyse_transitions` is what ``ogahc-nx analyse`` runs, usable from a notebook as
well: it clusters a sample transition graph (Algorithm 1, or OGAHC's Algorithm 2 when
``online_every`` is given), takes the bottleneck boundaries :math:`b_G(A, B)` of the
partition, computes the betweenness maxima of Şimşek & Barto (2009) and compares the two
(and both with a ground truth, when there is one). Its parameters are checked once, by
:func:`check_parameters`.

Defaults
--------
Offline analysis of a complete log uses the paper's off-policy :math:`\hat N_{cut}`
linkage, the **automatic stop** ``psi="auto"`` (:mod:`ogahc_nx.stopping`; on the paper's
own cluster-grid MDPs it does as well as the paper's :math:`\psi = -0.075`, and unlike a
fixed ψ it does not depend on the size of the graph) and **no smoothing**
(:math:`\rho = 0`). Online analysis keeps the paper's :math:`\psi = -0.075` (measured:
OGAHC with ``psi="auto"`` commits to splits of the first, thin samples). SMOOTH's
pseudo transitions ("high connectivity in the face of uncertainty", Section 3.4) keep an
*online* clusterer from committing to bottlenecks before the states around them are
explored; once the whole log is in, they would only blur the estimate, and offline
clustering in the paper (Mannor et al.'s approach) uses none. With ``online_every`` the
default is the paper's best online value, :math:`\rho = 1` (Section 4.2).
"""
import math
import time
from dataclasses import dataclass, field

import networkx as nx
import numpy as np

from .._engine import resolve_engine
from ..absorbing import cluster_with_terminal_states, movement_graph
from ..baselines import betweenness_bottlenecks, compare_bottlenecks
from ..boundaries import bottlenecks as boundaries_of
from ..errors import ParameterError
from ..metrics import accordance, adjusted_rand_index
from ..online import OGAHC
from ..sample_graph import add_transitions
from ..smoothing import smooth
from ..agglomerative import Agglomeration
from ..stopping import alternatives, choose_stop, degeneracy
from ..validation import AUTO_PSI, check_arguments, check_stop, default_psi, skip_nested_checks
from .progress import progress_bar

__all__ = ["AnalysisResult", "analyse_transitions", "check_parameters", "run_analysis",
           "DEFAULT_OFFLINE_PSI",
           "EXACT_BETWEENNESS_LIMIT", "SAMPLED_BETWEENNESS_K", "DEFAULT_BETWEENNESS_SEED"]

#: The stop of an offline analysis: the door-ratio rule (:mod:`ogahc_nx.stopping`). An
#: online analysis stops at the criterion's ψ (:data:`ogahc_nx.validation.DEFAULT_PSI`).
DEFAULT_OFFLINE_PSI = AUTO_PSI
#: Betweenness is exact up to this many states and sampled above.
EXACT_BETWEENNESS_LIMIT = 2000
#: Source states sampled for betweenness above :data:`EXACT_BETWEENNESS_LIMIT`.
SAMPLED_BETWEENNESS_K = 500
#: Seed of sampled betweenness when none is given: the same input gives the same maxima.
DEFAULT_BETWEENNESS_SEED = 0


@dataclass
class AnalysisResult:
    """The result of :func:`analyse_transitions`.

    Attributes
    ----------
    graph : networkx.DiGraph
        The sample transition graph (real counts, no pseudo transitions).
    partition : list of frozenset
        The clusters; cluster ``i`` is ``partition[i]``.
    bottlenecks : dict
        ``{(i, j): set of states}``: the boundary of each connected cluster pair
        (:func:`ogahc_nx.bottlenecks`).
    betweenness : list of BetweennessMaximum or None
        Betweenness maxima, best first; None if the baseline was skipped.
    comparison : BottleneckComparison
        :func:`ogahc_nx.baselines.compare_bottlenecks` of the boundaries and the maxima
        (with ground-truth columns and ratios when a ground truth was given).
    parameters : dict
        Every parameter used, defaults filled in.
    timings : dict
        Seconds per stage (``read``, ``cluster``, ``bottlenecks``, ``betweenness``, ...).
    n_transitions : int
        Transitions in the graph.
    history : list of UpdateRecord or None
        The OGAHC updates (online analysis only).
    ground_truth_accordance : float or None
        :func:`ogahc_nx.accordance` of the partition and the ground truth over the
        visited states.
    ground_truth_ari : float or None
        :func:`ogahc_nx.adjusted_rand_index` of the same.
    source : dict
        Where the transitions came from (file and columns, or environment and steps).
    state_columns : list of str or None
        Names of the components of tuple states (e.g. ``["x", "y"]``) for the CSV files.
    cells : dict or None
        ``{state: (row, col)}`` for drawing states that are cells of a map.
    abstraction : object or None
        The state abstraction that made the states (drawn at ``abstraction.center(s)``).
    preprocessing : dict or None
        How observations became states (abstraction and its parameters, action
        abstraction, self-loops), for the summary.
    terminal_states : set
        The terminal states known (see ``terminal`` of :func:`analyse_transitions`).
    notes : list of str
        Remarks worth showing the user (sampled betweenness, skipped plots, ...).
    stop : ogahc_nx.stopping.StopChoice or None
        Offline: the door-ratio choice over the full hierarchy (the stop taken with
        ``psi="auto"``, the suggestion otherwise); its ``profile`` is drawn in
        ``profile.png``.
    degenerate : str or None
        Why the partition looks degenerate (one cluster, every state alone, one giant
        cluster with crumbs), or None.
    suggestions : list of str
        With a degenerate partition: the levels where it would change most.
    partition_baselines : list of PartitionComparison
        The community methods asked for with ``compare`` (empty otherwise).

    Examples
    --------
    >>> from ogahc_nx.analysis import analyse_transitions
    >>> moves = [(s, d, s + d) for s in range(7) for d in (-1, 1) if 0 <= s + d < 7]
    >>> result = analyse_transitions(moves, n_clusters=2)
    >>> result.n_transitions, result.boundary_states, result.parameters["weights"]
    (12, {3, 4}, 'off_policy')
    """

    graph: nx.DiGraph
    partition: list
    bottlenecks: dict
    betweenness: list
    comparison: object
    parameters: dict
    timings: dict
    n_transitions: int
    history: list = None
    ground_truth_accordance: float = None
    ground_truth_ari: float = None
    source: dict = field(default_factory=dict)
    state_columns: list = None
    cells: dict = None
    notes: list = field(default_factory=list)
    abstraction: object = None
    preprocessing: dict = None
    terminal_states: set = field(default_factory=set)
    stop: object = None
    degenerate: str = None
    suggestions: list = field(default_factory=list)
    partition_baselines: list = field(default_factory=list)

    @property
    def boundary_states(self):
        """The union of all bottleneck boundaries."""
        return set().union(*self.bottlenecks.values())


def analyse_transitions(
    transitions,
    *,
    criterion="ncut",
    weights=None,
    psi=None,
    n_clusters=None,
    rho=None,
    online_every=None,
    actions=None,
    betweenness_k=None,
    seed=None,
    ground_truth=None,
    tolerance=1,
    progress=False,
    terminal_states=None,
    terminal="attach",
    engine="auto",
    nx_backend=None,
    refine=False,
    compare=None,
):
    r"""Cluster transitions, find bottlenecks and compare them with betweenness maxima.

    Parameters
    ----------
    transitions : networkx.DiGraph, sequence of (s, a, s_next) or integer array
        A sample transition graph (offline analysis only), or the transitions in the
        order they were observed: tuples, or an ``int`` array of shape ``(n, 3)``.
    criterion : {"ncut", "m"}, default "ncut"
        The linkage criterion.
    weights : {"uniform", "on_policy", "off_policy"} or None
        Edge weights; ``None`` pairs N̂cut with off-policy and M with uniform weights.
    psi : float or "auto", optional
        Threshold ψ, or ``"auto"`` (the door-ratio stop of :mod:`ogahc_nx.stopping`).
        Default, unless ``n_clusters`` is given: ``"auto"`` offline; with ``online_every``
        the paper's -0.075 for N̂cut and 50 for M (:data:`ogahc_nx.validation.DEFAULT_PSI`).
    n_clusters : int, optional
        Stop at this many clusters instead of using ψ (offline only: OGAHC's granularity
        grows with the data through ψ, Section 3.4).
    rho : float, optional
        ρ of SMOOTH. Default 0 offline (a complete log needs no pseudo transitions;
        see the module notes) and 1 with ``online_every``.
    online_every : int, optional
        Run OGAHC (Algorithm 2), re-clustering after every ``online_every``
        transitions, in order, and a last time after the final one.
    actions : iterable, optional
        The full action set (actions never tried get pseudo counts when ρ > 0).
    betweenness_k : int, optional
        Source states sampled for betweenness. Default: exact up to 2,000 states,
        500 sampled sources above. 0 skips the baseline.
    seed : int, optional
        Seed of the sampled betweenness sources; by default
        :data:`DEFAULT_BETWEENNESS_SEED` (0), so that two runs agree. The seed used and
        the number of sampled sources are recorded in ``parameters`` (``"seed"``,
        ``"betweenness_k"``, ``"betweenness"``).
    ground_truth : list of sets, optional
        A true partition: adds its accordance with the clusters and the precision and
        recall of boundaries and maxima against the true doors (the boundary of the
        true partition).
    tolerance : int, default 1
        Hops within which a found state matches a true door.
    progress : bool, default False
        Show a progress bar over the online updates.
    terminal_states : collection, optional
        The terminal (absorbing) states, e.g. FrozenLake's holes and goal. By default
        ``G.graph["terminal_states"]`` of a graph that has it (the recorder and
        :func:`ogahc_nx.io.from_episodes` set it from ``terminated``).
    terminal : {"attach", "cluster", "separate"}, default "attach"
        How the (offline) clustering treats them
        (:func:`ogahc_nx.cluster_with_terminal_states`): by default they are left out and
        attached afterwards to the cluster they are most often entered from, so that a
        state shared by several regions does not glue them together. Boundaries are then
        taken over the moves between non-terminal states: entering a terminal state is
        not crossing a door. Online analysis clusters them as usual.
    engine : {"auto", "python", "numba"}, default "auto"
        Who runs the clustering (see :func:`ogahc_nx.agglomerative_clustering`).
    nx_backend : str, optional
        The NetworkX backend of the betweenness baseline (see
        :func:`ogahc_nx.baselines.betweenness_bottlenecks`), e.g. ``"parallel"``.
    refine : bool, default False
        Refine the offline partition (:func:`ogahc_nx.refine_partition`).
    compare : str or sequence of str, optional
        Community methods to run on the same graph next to the partition
        (:func:`ogahc_nx.compare_partitions`: ``"louvain"``, ``"leiden"``,
        ``"greedy_modularity"``, ``"label_propagation"``); the rows are in
        ``AnalysisResult.partition_baselines``.

    Returns
    -------
    AnalysisResult

    Raises
    ------
    ogahc_nx.ParameterError
        (a ``ValueError`` and ``TypeError``) For bad parameters (the message names the
        argument, see :func:`check_parameters`), ``online_every`` with a graph, or no
        transitions.

    Examples
    --------
    Two rooms {0, 1, 2} and {3, 4, 5} joined by a door between 2 and 3:

    >>> from ogahc_nx.analysis import analyse_transitions
    >>> rooms = [(0, 1, 2), (3, 4, 5)]
    >>> moves = [(u, v, v) for r in rooms for u in r for v in r if u != v]
    >>> result = analyse_transitions(moves + [(2, 3, 3), (3, 2, 2)], psi=-0.6)
    >>> result.partition
    [frozenset({0, 1, 2}), frozenset({3, 4, 5})]
    >>> result.bottlenecks
    {(0, 1): {2, 3}}
    >>> [(m.state, round(m.score, 2)) for m in result.betweenness]
    [(2, 0.6), (3, 0.6)]
    >>> result.comparison.summary["jaccard"]
    1.0
    """
    parameters = check_parameters(
        criterion=criterion, weights=weights, psi=psi, n_clusters=n_clusters, rho=rho,
        online_every=online_every, betweenness_k=betweenness_k, seed=seed, tolerance=tolerance,
        terminal=terminal, engine=engine, nx_backend=nx_backend, refine=refine,
        compare=compare,
    )
    return run_analysis(transitions, parameters, actions=actions, ground_truth=ground_truth,
                        progress=progress, terminal_states=terminal_states)


@skip_nested_checks
def run_analysis(transitions, parameters, *, actions=None, ground_truth=None, progress=False,
                 terminal_states=None):
    """:func:`analyse_transitions` with parameters already checked by :func:`check_parameters`.

    For callers that check the parameters before a long step (the command line checks
    its options before it reads the log): the parameters are not checked again, neither
    here nor by the public functions called with them
    (:func:`~ogahc_nx.validation.skip_nested_checks`).

    Parameters
    ----------
    transitions : networkx.DiGraph, sequence of (s, a, s_next) or integer array
        As for :func:`analyse_transitions`.
    parameters : dict
        What :func:`check_parameters` returned.
    actions, ground_truth, progress, terminal_states
        As for :func:`analyse_transitions`.

    Returns
    -------
    AnalysisResult

    Examples
    --------
    >>> from ogahc_nx.analysis import check_parameters, run_analysis
    >>> parameters = check_parameters(n_clusters=2)
    >>> moves = [(s, d, s + d) for s in range(7) for d in (-1, 1) if 0 <= s + d < 7]
    >>> run_analysis(moves, parameters).partition
    [frozenset({0, 1, 2, 3}), frozenset({4, 5, 6})]
    """
    start = time.perf_counter()
    p = dict(parameters, actions=None if actions is None else list(actions))
    criterion, betweenness_k, seed = p["criterion"], p["betweenness_k"], p["seed"]
    tolerance = p["tolerance"]
    timings = {}
    t = time.perf_counter()
    G, n_transitions, history = _sample_graph(transitions, p, progress)
    if terminal_states is None:
        terminal_states = G.graph.get("terminal_states", ())
    terminal = {s for s in terminal_states if s in G}
    handling = p.get("terminal", "attach")
    notes = []
    stop = None
    if history is None:
        t = time.perf_counter()
        H = smooth(G, p["rho"], actions=p["actions"]) if p["rho"] > 0 else G
        kept = {}
        partition = cluster_with_terminal_states(
            H, terminal, terminal=handling, cluster=_cluster, kept=kept, criterion=criterion,
            weights=p["weights"], psi=p["psi"], n_clusters=p["n_clusters"], engine=p["engine"],
            refine=p.get("refine", False),
        )
        stop = kept["stop"]
    else:
        partition = history[-1].partition
        if terminal and handling != "cluster":
            notes.append("online analysis clusters terminal states as usual")
            handling = "cluster"
    timings["cluster"] = time.perf_counter() - t

    t = time.perf_counter()
    moves = movement_graph(G, terminal if handling != "cluster" else ())
    pairs = boundaries_of(moves, partition)
    timings["bottlenecks"] = time.perf_counter() - t

    t = time.perf_counter()
    maxima, bt_mode, bt_k, bt_seed = _betweenness(G, betweenness_k, seed, notes, p["nx_backend"])
    timings["betweenness"] = time.perf_counter() - t

    t = time.perf_counter()
    comparison = compare_bottlenecks(
        G, partition, maxima or [], ground_truth=ground_truth, tolerance=tolerance
    )
    acc = ari = None
    if ground_truth is not None:
        acc = accordance(partition, ground_truth, nodes=G.nodes)
        ari = adjusted_rand_index(partition, ground_truth, nodes=G.nodes)
    baselines = []
    if p.get("compare"):
        from ..partition_baselines import compare_partitions

        baselines = compare_partitions(G, partition, methods=p["compare"],
                                       weights=p["weights"] or "off_policy")
    timings["comparison"] = time.perf_counter() - t
    timings["analysis"] = time.perf_counter() - start

    parameters = {
        "criterion": criterion,
        "weights": p["weights"] if p["weights"] is not None else (
            "off_policy" if criterion == "ncut" else "uniform"),
        "psi": p["psi"],
        "n_clusters": p["n_clusters"],
        "rho": p["rho"],
        "online_every": p["online_every"],
        "betweenness": bt_mode,
        "betweenness_k": bt_k,
        "seed": bt_seed,
        "tolerance": tolerance if ground_truth is not None else None,
    }
    if terminal:
        parameters["terminal"] = handling
    if p.get("refine"):
        parameters["refine"] = True
    if p.get("compare"):
        parameters["compare"] = list(p["compare"])
    degenerate = degeneracy(partition)
    suggestions = alternatives(stop, len(partition)) if degenerate and stop is not None else []
    return AnalysisResult(
        graph=G, partition=partition, bottlenecks=pairs, betweenness=maxima,
        comparison=comparison, parameters=parameters, timings=timings,
        n_transitions=int(n_transitions), history=history, ground_truth_accordance=acc,
        ground_truth_ari=ari,
        notes=notes, terminal_states=terminal, stop=stop, degenerate=degenerate,
        suggestions=suggestions, partition_baselines=baselines,
    )


def _cluster(H, *, kept, criterion, weights, psi, n_clusters, engine, refine):
    """Algorithm 1 on ``H`` with the stop asked for; the door-ratio choice in ``kept``.

    With a fixed ψ or k the hierarchy is run on to the end afterwards (the merges are
    resumable), so that the summary can say where the automatic stop would cut.
    """
    agg = Agglomeration(H, criterion=criterion, weights=weights)
    partition = agg.run(psi=psi, n_clusters=n_clusters, engine=engine)
    if psi != AUTO_PSI:
        agg.run(engine=engine)
        kept["stop"] = choose_stop(agg)
    else:
        kept["stop"] = agg.stop_
    if refine:
        from ..refinement import refine_partition

        partition = refine_partition(H, partition, weights=weights, criterion=criterion)
    return partition


def check_parameters(*, criterion="ncut", weights=None, psi=None, n_clusters=None, rho=None,
                     online_every=None, betweenness_k=None, seed=None, tolerance=1,
                     terminal="attach", engine="auto", nx_backend=None, refine=False,
                     compare=None):
    r"""Check the parameters of :func:`analyse_transitions` and fill in the defaults.

    This is the one place they are checked: :func:`analyse_transitions` calls it, and the
    command line calls it before reading its input and then :func:`run_analysis`, which
    does not check them again.

    Parameters
    ----------
    criterion, weights, psi, n_clusters, rho, online_every, betweenness_k, seed, tolerance, terminal, engine, nx_backend, refine, compare
        As for :func:`analyse_transitions`.

    Returns
    -------
    dict
        The parameters by name, ``psi`` and ``rho`` with their defaults filled in, for
        :func:`run_analysis`.

    Raises
    ------
    ogahc_nx.ParameterError
        (a ``ValueError`` and ``TypeError``) If a parameter is invalid or two conflict; the
        message names the parameter, and its ``parameter`` attribute is its name.

    Examples
    --------
    >>> from ogahc_nx.analysis import check_parameters
    >>> p = check_parameters(online_every=100)
    >>> p["psi"], p["rho"]
    (-0.075, 1)
    >>> check_parameters()["psi"]
    'auto'
    >>> check_parameters(psi=-0.1, n_clusters=3)
    Traceback (most recent call last):
    ...
    ogahc_nx.errors.ParameterError: give exactly one of psi (linkage threshold, or 'auto') and n_clusters ...
    """
    optional = {"weights": weights, "online_every": online_every, "rho": rho,
                "betweenness_k": betweenness_k}  # None: the default
    check_arguments("analyse_transitions", criterion=criterion, refine=refine, tolerance=tolerance,
                    terminal=terminal, **{k: v for k, v in optional.items() if v is not None})
    if psi is None and n_clusters is None:
        psi = DEFAULT_OFFLINE_PSI if online_every is None else default_psi(criterion)
    psi, n_clusters = check_stop(psi, n_clusters, required=True)
    if online_every is not None and n_clusters is not None:
        raise ParameterError(
            "n_clusters cannot be used with {online_every}: online clustering stops at "
            "the threshold psi, so that clusters refine as data arrives",
            ("n_clusters", "online_every"))
    if rho is None:
        rho = 0 if online_every is None else 1
    if compare is not None:
        from ..partition_baselines import check_methods

        compare = check_methods(compare)
    if refine and online_every is not None:
        raise ParameterError("refine applies to offline clustering, not with {online_every}",
                             ("refine", "online_every"))
    if refine and criterion != "ncut":
        raise ParameterError(f"refine needs criterion 'ncut', got criterion {criterion!r}",
                             ("refine", "criterion"))
    resolve_engine(engine)
    if nx_backend is not None:
        from ..baselines import backend_option

        try:
            backend_option(nx_backend)
        except (ImportError, TypeError) as err:
            raise ParameterError(f"nx_backend: {err}", "nx_backend") from None
    return {"criterion": criterion, "weights": weights, "psi": psi, "n_clusters": n_clusters,
            "rho": rho, "online_every": online_every, "betweenness_k": betweenness_k,
            "seed": seed, "tolerance": tolerance, "terminal": terminal, "engine": engine,
            "nx_backend": nx_backend, "refine": bool(refine), "compare": compare}


def _sample_graph(transitions, p, progress):
    """The sample transition graph, the number of transitions, and the OGAHC history."""
    history = None
    actions = p["actions"]
    if isinstance(transitions, nx.Graph) and (
            transitions.is_multigraph() or not transitions.is_directed()):
        raise ParameterError(
            f"transitions must be a networkx.DiGraph (a sample transition graph), not a "
            f"{type(transitions).__name__}", "transitions"
        )
    if isinstance(transitions, nx.DiGraph):
        if p["online_every"] is not None:
            raise ParameterError(
                "online_every needs the transitions in the order they were observed, "
                "not a transition graph", "online_every"
            )
        G = transitions
        n_transitions = sum(c for _, _, ac in G.edges(data="action_counts") for c in ac.values())
    else:
        if isinstance(transitions, np.ndarray) and transitions.ndim != 2:
            raise ParameterError(f"a transition array must have shape (n, 3), got {transitions.shape}")
        if p["online_every"] is None:
            G = nx.DiGraph()
            G.graph["actions"] = set()
            n_transitions = add_transitions(G, transitions)
        else:
            clusterer = OGAHC(criterion=p["criterion"], weights=p["weights"], psi=p["psi"],
                              rho=p["rho"], actions=actions, engine=p["engine"])
            n_transitions = _run_online(clusterer, transitions, p["online_every"], progress)
            G = clusterer.graph
            history = clusterer.history
    if G.number_of_nodes() == 0 or n_transitions == 0:
        raise ParameterError("no transitions to analyse")
    bad = next((s for s in G if not _finite_state(s)), None)
    if bad is not None:
        raise ParameterError(
            f"state {bad!r} is not finite: the outputs (partition.csv, summary.json) cannot "
            "keep it; missing or non-finite values are not states"
        )
    if actions is not None:
        G.graph.setdefault("actions", set()).update(actions)
    return G, n_transitions, history


def _finite_state(s):
    """False for a float state (or a tuple holding one) that is NaN or infinite."""
    if isinstance(s, float):
        return math.isfinite(s)
    if isinstance(s, tuple):
        return all(_finite_state(v) for v in s)
    return True


def _betweenness(G, betweenness_k, seed, notes, backend=None):
    """The betweenness maxima (None if skipped) and how they were computed."""
    n = G.number_of_nodes()
    if betweenness_k == 0:
        notes.append("betweenness baseline skipped (betweenness_k=0)")
        return None, "skipped", betweenness_k, seed
    k = betweenness_k
    if k is None and n > EXACT_BETWEENNESS_LIMIT:
        k = SAMPLED_BETWEENNESS_K
    if k is not None and k >= n:
        k = None
    if k is None:
        return betweenness_bottlenecks(G, k=None, seed=seed, backend=backend), "exact", betweenness_k, seed
    if seed is None:
        seed = DEFAULT_BETWEENNESS_SEED
    maxima = betweenness_bottlenecks(G, k=k, seed=seed, backend=backend)
    bt_mode = f"sampled from {k:,} of {n:,} source states (seed {seed})"
    notes.append(f"betweenness sampled from {k:,} of {n:,} source states with seed {seed}"
                 + (f" (exact up to {EXACT_BETWEENNESS_LIMIT:,} states; --betweenness-k K "
                    "sets the sample, 0 skips it; --seed another seed)"
                    if betweenness_k is None else ""))
    return maxima, bt_mode, k, seed


def _run_online(clusterer, transitions, every, progress):
    """Feed ``transitions`` to ``clusterer`` in batches of ``every``; return their number."""
    if not isinstance(transitions, np.ndarray):
        transitions = list(transitions)
    batches = (transitions[i:i + every] for i in range(0, len(transitions), every))
    total = -(-len(transitions) // every)
    with progress_bar(progress, total=total, desc="clustering online", unit="update") as bar:
        for batch in batches:
            clusterer.update(batch)
            bar.update(1)
    return clusterer.n_transitions
