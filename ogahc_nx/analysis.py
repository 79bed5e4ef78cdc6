r"""One-call analysis of a transition log: clusters, bottlenecks and the betweenness baseline.

:func:`analyse_transitions` is what ``ogahc-nx analyse`` runs, usable from a notebook as
well: it clusters a sample transition graph (Algorithm 1, or OGAHC's Algorithm 2 when
``online_every`` is given), takes the bottleneck boundaries :math:`b_G(A, B)` of the
partition, computes the betweenness maxima of Şimşek & Barto (2009) and compares the two
(and both with a ground truth, when there is one). :func:`write_outputs` writes the
result as CSV, JSON and PNG files, atomically; :func:`format_summary` gives the short
text the command prints.

Inputs come from :func:`read_log` (a file, via :func:`ogahc_nx.io.read_transitions`) or
:func:`record_environment` (a random-policy run of a Gymnasium environment).

The package ships an example log, a logged trajectory of the cluster-grid MDP
:data:`DEMO_MDP` (:func:`demo_log_path`; made by :func:`write_demo_log`), which
``ogahc-nx demo`` analyses; its ground truth is :func:`demo_ground_truth`.

Defaults
--------
Offline analysis of a complete log uses the paper's off-policy :math:`\hat N_{cut}`
linkage with :math:`\psi = -0.075` and **no smoothing** (:math:`\rho = 0`). SMOOTH's
pseudo transitions ("high connectivity in the face of uncertainty", Section 3.4) keep an
*online* clusterer from committing to bottlenecks before the states around them are
explored; once the whole log is in, they would only blur the estimate, and offline
clustering in the paper (Mannor et al.'s approach) uses none. With ``online_every`` the
default is the paper's best online value, :math:`\rho = 1` (Section 4.2).
"""
import csv
import json
import math
import os
import shutil
import sys
import tempfile
import time
import warnings
from dataclasses import dataclass, field
from numbers import Integral, Real
from pathlib import Path

import networkx as nx
import numpy as np

from .metrics import accordance
from .agglomerative import _check_stop, agglomerative_clustering
from .persistence import jsonable
from .baselines import betweenness_bottlenecks, compare_bottlenecks
from .boundaries import bottlenecks as _bottlenecks
from .linkages import PAPER_PSI, check_criterion
from .online import OGAHC
from .partitions import canonical_order
from .smoothing import _check_rho, smooth
from .sample_graph import add_transitions
from .weights import WEIGHT_SCHEMES

__all__ = [
    "AnalysisResult",
    "analyse_transitions",
    "read_log",
    "record_environment",
    "write_outputs",
    "format_summary",
    "demo_log_path",
    "demo_ground_truth",
    "write_demo_log",
    "DEMO_MDP",
    "OUTPUT_FILES",
]

#: The paper's threshold ψ (Sections 4 and 5).
DEFAULT_PSI = PAPER_PSI

#: Betweenness is exact up to this many states and sampled above.
EXACT_BETWEENNESS_LIMIT = 2000

#: Source states sampled for betweenness above :data:`EXACT_BETWEENNESS_LIMIT`.
SAMPLED_BETWEENNESS_K = 500

#: Every file :func:`write_outputs` may write; nothing else in the directory is touched.
OUTPUT_FILES = (
    "partition.csv", "bottlenecks.csv", "betweenness.csv", "online.csv",
    "summary.json", "partition.png", "online.png",
)

#: Without grid coordinates, graphs larger than this are not drawn (the layout is slow).
PLOT_LIMIT_LAYOUT = 3000
#: With grid coordinates, graphs larger than this are not drawn.
PLOT_LIMIT_GRID = 40000

#: Files larger than this many bytes are read with a progress bar (on a terminal).
PROGRESS_BYTES = 16 << 20

#: The cluster-grid MDP of the example log (arguments of :class:`ogahc_nx.envs.ClusterGridMDP`).
DEMO_MDP = {"size": 20, "n_clusters": 7, "chi": 0.0, "seed": 0}
#: How the example log was sampled (arguments of :func:`ogahc_nx.envs.sample_trajectory`).
DEMO_TRAJECTORY = {"n": 20000, "epsilon_decay": 0.0, "seed": 1}
#: File name of the example log inside the package's ``data`` directory.
DEMO_LOG = "demo_transitions.csv"
#: The column options that read the example log.
DEMO_COLUMNS = {"state": ["x", "y"], "action": "action", "next_state": ["next_x", "next_y"]}
#: Action names of the example log, by action index of the cluster-grid MDP.
DEMO_ACTION_NAMES = ("left", "right", "down", "up")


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
    source : dict
        Where the transitions came from (file and columns, or environment and steps).
    state_columns : list of str or None
        Names of the components of tuple states (e.g. ``["x", "y"]``) for the CSV files.
    cells : dict or None
        ``{state: (row, col)}`` for drawing states that are cells of a map.
    notes : list of str
        Remarks worth showing the user (sampled betweenness, skipped plots, ...).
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
    source: dict = field(default_factory=dict)
    state_columns: list = None
    cells: dict = None
    notes: list = field(default_factory=list)

    @property
    def boundary_states(self):
        """The union of all bottleneck boundaries."""
        return set().union(*self.bottlenecks.values())


# --------------------------------------------------------------------------------------
# Analysis
# --------------------------------------------------------------------------------------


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
    psi : float, optional
        Threshold ψ; default -0.075 (the paper's value) unless ``n_clusters`` is given.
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
        Seed of the sampled betweenness sources.
    ground_truth : list of sets, optional
        A true partition: adds its accordance with the clusters and the precision and
        recall of boundaries and maxima against the true doors (the boundary of the
        true partition).
    tolerance : int, default 1
        Hops within which a found state matches a true door.
    progress : bool, default False
        Show a progress bar over the online updates.

    Returns
    -------
    AnalysisResult

    Raises
    ------
    ValueError, TypeError
        For bad parameters (the message names the argument), both ``psi`` and
        ``n_clusters``, ``n_clusters`` with ``online_every``, ``online_every`` with a
        graph, or no transitions.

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
    start = time.perf_counter()
    check_criterion(criterion)
    if weights is not None and weights not in WEIGHT_SCHEMES:
        raise ValueError(f"unknown weight scheme {weights!r}; expected one of {WEIGHT_SCHEMES}")
    if psi is None and n_clusters is None:
        psi = DEFAULT_PSI
    psi, n_clusters = _check_stop(psi, n_clusters, required=True)
    if online_every is not None:
        if isinstance(online_every, bool) or not isinstance(online_every, Integral) or online_every < 1:
            raise ValueError(f"online_every must be a positive int, got {online_every!r}")
        if n_clusters is not None:
            raise ValueError(
                "n_clusters cannot be used with online_every: online clustering stops at "
                "the threshold psi, so that clusters refine as data arrives"
            )
    rho = (0 if online_every is None else 1) if rho is None else _check_rho(rho)
    if betweenness_k is not None and (
        isinstance(betweenness_k, bool) or not isinstance(betweenness_k, Integral) or betweenness_k < 0
    ):
        raise ValueError(f"betweenness_k must be a non-negative int, got {betweenness_k!r}")
    if isinstance(tolerance, bool) or not isinstance(tolerance, Integral) or tolerance < 0:
        raise ValueError(f"tolerance must be a non-negative int, got {tolerance!r}")
    actions = None if actions is None else list(actions)

    timings = {}
    history = None
    t = time.perf_counter()
    if isinstance(transitions, nx.DiGraph):
        if online_every is not None:
            raise ValueError(
                "online_every needs the transitions in the order they were observed, "
                "not a transition graph"
            )
        G = transitions
        n_transitions = sum(c for _, _, ac in G.edges(data="action_counts") for c in ac.values())
    else:
        if isinstance(transitions, np.ndarray) and transitions.ndim != 2:
            raise ValueError(f"a transition array must have shape (n, 3), got {transitions.shape}")
        if online_every is None:
            G = nx.DiGraph()
            G.graph["actions"] = set()
            n_transitions = add_transitions(G, transitions)
        else:
            clusterer = OGAHC(criterion=criterion, weights=weights, psi=psi, rho=rho, actions=actions)
            n_transitions = _run_online(clusterer, transitions, online_every, progress)
            G = clusterer.graph
            history = clusterer.history
    if G.number_of_nodes() == 0 or n_transitions == 0:
        raise ValueError("no transitions to analyse")
    if actions is not None:
        G.graph.setdefault("actions", set()).update(actions)

    if history is None:
        t = time.perf_counter()
        H = smooth(G, rho, actions=actions) if rho > 0 else G
        partition = agglomerative_clustering(
            H, criterion=criterion, weights=weights, psi=psi, n_clusters=n_clusters
        )
    else:
        partition = history[-1].partition
    timings["cluster"] = time.perf_counter() - t

    t = time.perf_counter()
    pairs = _bottlenecks(G, partition)
    timings["bottlenecks"] = time.perf_counter() - t

    n = G.number_of_nodes()
    notes = []
    t = time.perf_counter()
    if betweenness_k == 0:
        maxima, bt_mode = None, "skipped"
        notes.append("betweenness baseline skipped (betweenness_k=0)")
    else:
        k = betweenness_k
        if k is None and n > EXACT_BETWEENNESS_LIMIT:
            k = SAMPLED_BETWEENNESS_K
        if k is not None and k >= n:
            k = None
        maxima = betweenness_bottlenecks(G, k=k, seed=seed)
        bt_mode = "exact" if k is None else f"sampled from {k:,} of {n:,} source states"
        if k is not None and betweenness_k is None:
            notes.append(f"betweenness is exact up to {EXACT_BETWEENNESS_LIMIT:,} states and "
                         f"sampled above (betweenness_k; --betweenness-k K, 0 skips it)")
    timings["betweenness"] = time.perf_counter() - t

    t = time.perf_counter()
    comparison = compare_bottlenecks(
        G, partition, maxima or [], ground_truth=ground_truth, tolerance=tolerance
    )
    acc = None
    if ground_truth is not None:
        acc = accordance(partition, ground_truth, nodes=G.nodes)
    timings["comparison"] = time.perf_counter() - t
    timings["analysis"] = time.perf_counter() - start

    parameters = {
        "criterion": criterion,
        "weights": weights if weights is not None else ("off_policy" if criterion == "ncut" else "uniform"),
        "psi": psi,
        "n_clusters": n_clusters,
        "rho": rho,
        "online_every": online_every,
        "betweenness": bt_mode,
        "betweenness_k": betweenness_k,
        "seed": seed,
        "tolerance": tolerance if ground_truth is not None else None,
    }
    return AnalysisResult(
        graph=G, partition=partition, bottlenecks=pairs, betweenness=maxima,
        comparison=comparison, parameters=parameters, timings=timings,
        n_transitions=int(n_transitions), history=history, ground_truth_accordance=acc,
        notes=notes,
    )


def _run_online(clusterer, transitions, every, progress):
    """Feed ``transitions`` to ``clusterer`` in batches of ``every``; return their number."""
    if not isinstance(transitions, np.ndarray):
        transitions = list(transitions)
    batches = (transitions[i:i + every] for i in range(0, len(transitions), every))
    total = -(-len(transitions) // every)
    with _progress(progress, total=total, desc="clustering online", unit="update") as bar:
        for batch in batches:
            clusterer.update(batch)
            bar.update(1)
    return clusterer.n_transitions


def _progress(enabled, **kwargs):
    """A tqdm bar, shown only if ``enabled`` and stderr is a terminal."""
    from tqdm.auto import tqdm

    return tqdm(disable=True if not enabled else None, leave=False, file=sys.stderr, **kwargs)


# --------------------------------------------------------------------------------------
# Inputs
# --------------------------------------------------------------------------------------


def read_log(path, *, format=None, state="state", action="action", next_state=None,
             episode=None, ordered=False, progress=None):
    """Read a transition log for :func:`analyse_transitions`.

    Parameters
    ----------
    path : str or os.PathLike
        The log; format and column options as for :func:`ogahc_nx.io.read_transitions`.
    ordered : bool, default False
        Return the transitions in file order (needed for online analysis) instead of
        the sample transition graph.
    progress : bool, optional
        Show a progress bar; by default for files over 16 MiB (on a terminal).

    Returns
    -------
    data : networkx.DiGraph or list
        The graph, or with ``ordered`` the transitions (a list of ``int`` arrays or
        tuples, one per chunk, flattened into one list of transitions).
    source : dict
        The file and the options, for :class:`AnalysisResult`.

    Raises
    ------
    FileNotFoundError, ogahc_nx.io.TransitionFileError, ValueError, ImportError
        As for :func:`ogahc_nx.io.read_transitions`.
    """
    from .io import iter_transition_chunks, read_transitions

    p = Path(path)
    if not p.exists():
        raise FileNotFoundError(f"{path}: no such file or directory")
    if progress is None:
        progress = p.is_file() and p.stat().st_size > PROGRESS_BYTES
    options = dict(format=format, state=state, action=action, next_state=next_state,
                   episode=episode)
    source = {"path": os.fspath(path), **{k: v for k, v in options.items() if v is not None}}
    if not ordered and not (progress and sys.stderr.isatty()):
        return read_transitions(path, **options), source
    chunks = []
    with _progress(progress, desc=f"reading {p.name}", unit=" transitions", unit_scale=True) as bar:
        for chunk in iter_transition_chunks(path, **options):
            chunks.append(chunk)
            bar.update(len(chunk))
    if ordered:
        if chunks and all(isinstance(c, np.ndarray) for c in chunks):
            return np.concatenate(chunks), source
        return [t for c in chunks for t in (map(tuple, c.tolist()) if isinstance(c, np.ndarray) else c)], source
    G = nx.DiGraph()
    G.graph["actions"] = set()
    for c in chunks:
        add_transitions(G, c)
    if G.number_of_nodes() == 0:
        from .io import TransitionFileError

        raise TransitionFileError(path, "no transitions in the file")
    return G, source


def record_environment(env_id, steps, *, seed=None, env_kwargs=None, progress=None):
    """Record a random-policy run of a Gymnasium environment.

    Actions are drawn uniformly from the action space (seeded by ``seed``); the
    environment is reset when an episode terminates or is truncated. Transitions are
    recorded with :class:`ogahc_nx.TransitionRecorder`.

    Parameters
    ----------
    env_id : str
        A registered Gymnasium id with a discrete observation space, e.g.
        ``"FrozenLake-v1"``, ``"CliffWalking-v1"`` or Taxi.
    steps : int
        Number of transitions to record.
    seed : int, optional
        Seeds the first reset and the action space.
    env_kwargs : dict, optional
        Passed to ``gymnasium.make``.
    progress : bool, optional
        Show a progress bar; by default for more than 100,000 steps (on a terminal).

    Returns
    -------
    transitions : list of tuple
        ``(s, a, s_next)`` in the order observed.
    info : dict
        ``source`` (for :class:`AnalysisResult`), ``actions`` (the action set) and
        ``cells`` (``{state: (row, col)}`` for grid maps such as FrozenLake and
        CliffWalking, else None).

    Raises
    ------
    ValueError
        For an unknown id, bad ``steps`` or an observation space that is not discrete.
    ImportError
        If Gymnasium is not installed (the ``gym`` extra).
    """
    try:
        import gymnasium as gym
    except ImportError:
        raise ImportError("recording an environment needs gymnasium: pip install 'ogahc_nx[gym]'") from None
    from .recorder import TransitionRecorder

    if isinstance(steps, bool) or not isinstance(steps, Integral) or steps < 1:
        raise ValueError(f"steps must be a positive int, got {steps!r}")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            if env_id.startswith("ogahc_nx/"):
                from .envs import register_envs

                register_envs()
            env = gym.make(env_id, **(env_kwargs or {}))
        except gym.error.Error as err:  # its warnings would only repeat the error
            raise ValueError(f"cannot make environment {env_id!r}: {_plain(err)}") from None
    for w in caught:
        warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    try:
        space = env.observation_space
        if not isinstance(space, (gym.spaces.Discrete, gym.spaces.MultiDiscrete, gym.spaces.Tuple)) or (
            isinstance(space, gym.spaces.Tuple)
            and not all(isinstance(s, gym.spaces.Discrete) for s in space.spaces)
        ):
            raise ValueError(
                f"environment {env_id!r} has a {type(space).__name__} observation space "
                f"(shape {space.shape}); analysing it needs "
                "discrete states (Discrete, MultiDiscrete or a Tuple of Discrete)"
            )
        actions = (list(range(env.action_space.start, env.action_space.start + env.action_space.n))
                   if isinstance(env.action_space, gym.spaces.Discrete) else None)
        log = _TransitionLog()
        rec = TransitionRecorder(env, log)
        env.action_space.seed(seed)
        rec.reset(seed=seed)
        if progress is None:
            progress = steps > 100_000
        with _progress(progress, total=steps, desc=f"recording {env_id}", unit=" steps",
                       unit_scale=True) as bar:
            for _ in range(steps):
                _, _, terminated, truncated, _ = rec.step(env.action_space.sample())
                if terminated or truncated:
                    rec.reset()
                bar.update(1)
        cells = _map_cells(env.unwrapped, space)
        episodes = rec.episode_count
    finally:
        env.close()
    source = {"env": env_id, "steps": steps, "seed": seed, "policy": "uniform random",
              "episodes": episodes}
    if env_kwargs:
        source["env_kwargs"] = dict(env_kwargs)
    return log.transitions, {"source": source, "actions": actions, "cells": cells}


class _TransitionLog:
    """Collects what :class:`TransitionRecorder` observes, in order."""

    def __init__(self):
        self.transitions = []

    def observe(self, s, a, s_next):
        self.transitions.append((s, a, s_next))


def _map_cells(env, space):
    """``{state: (row, col)}`` for toy-text grid maps (FrozenLake's desc, CliffWalking's shape)."""
    import gymnasium as gym

    if not isinstance(space, gym.spaces.Discrete):
        return None
    shape = None
    desc = getattr(env, "desc", None)
    if desc is not None and np.ndim(desc) == 2:
        shape = np.shape(desc)
    elif isinstance(getattr(env, "shape", None), tuple) and len(env.shape) == 2:
        shape = env.shape
    if shape is None or shape[0] * shape[1] != space.n:
        return None
    start = int(space.start)
    return {start + i: divmod(i, shape[1]) for i in range(space.n)}


def _plain(err):
    """An exception's message without ANSI colour codes, on one line."""
    import re

    text = re.sub(r"\x1b\[[0-9;]*m", "", str(err))
    return " ".join(text.split())


# --------------------------------------------------------------------------------------
# Outputs
# --------------------------------------------------------------------------------------


def write_outputs(result, out_dir, *, plot=True, title=None):
    """Write an analysis to ``out_dir``: CSV tables, ``summary.json`` and plots.

    Files (see :data:`OUTPUT_FILES`):

    * ``partition.csv``: one row per state, the state's column(s) and ``cluster``;
    * ``bottlenecks.csv``: one row per boundary state of each connected cluster pair:
      ``cluster_i, cluster_j``, the state, and the ``cluster`` it is in;
    * ``betweenness.csv``: the betweenness maxima, best first: ``rank``, the state,
      ``score``, ``cluster``, ``is_boundary``, ``distance_to_boundary`` (hops; empty if
      no boundary is reachable), and with a ground truth ``is_true``,
      ``distance_to_true``;
    * ``online.csv`` (online analysis only): one row per OGAHC update;
    * ``summary.json``: counts, parameters, comparison, timings, package version;
    * ``partition.png`` and, online, ``online.png`` (unless ``plot=False``).

    The files are first written to a temporary directory next to ``out_dir`` and only
    moved into place once all of them are complete, so an error never leaves
    half-written outputs. An existing ``out_dir`` may hold other files: only the files
    above are replaced, and those of them this run does not write (e.g. ``online.csv``
    of an earlier online run, or the plots with ``plot=False``) are removed, so the
    directory always describes one run.

    Parameters
    ----------
    result : AnalysisResult
    out_dir : str or os.PathLike
        Created (with parents) if missing.
    plot : bool, default True
        Draw ``partition.png`` (and ``online.png``). Large graphs without grid
        coordinates are not drawn (a note says so).
    title : str, optional
        A prefix for the plot titles (e.g. the input's name).

    Returns
    -------
    list of str
        The names of the files written.

    Raises
    ------
    ValueError
        If ``out_dir`` exists and is not a directory.
    """
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ValueError(f"output directory {os.fspath(out)!r} exists and is not a directory")
    parent = out.absolute().parent
    parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".tmp", dir=parent))
    try:
        written = _write_all(result, tmp, plot=plot, title=title)
        if not out.exists():
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o777 & ~umask)
            try:
                os.rename(tmp, out)  # the whole directory at once
                return written
            except OSError:
                out.mkdir(parents=True, exist_ok=True)
        for name in written:
            os.replace(tmp / name, out / name)
        for name in OUTPUT_FILES:
            if name not in written and (out / name).is_file():
                (out / name).unlink()
        return written
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)


def _write_all(result, d, *, plot, title):
    from . import __version__

    written = []
    timings = dict(result.timings)
    t = time.perf_counter()
    fields, values = _state_fields(result)
    label = {v: i for i, c in enumerate(result.partition) for v in c}
    with open(d / "partition.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(fields + ["cluster"])
        for v in canonical_order(result.graph):
            w.writerow(values(v) + [_cell(label.get(v))])
    written.append("partition.csv")

    with open(d / "bottlenecks.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["cluster_i", "cluster_j"] + fields + ["cluster"])
        for (i, j), states in result.bottlenecks.items():
            for v in canonical_order(states):
                w.writerow([i, j] + values(v) + [label[v]])
    written.append("bottlenecks.csv")

    rows = result.comparison.maxima
    extra = ["is_true", "distance_to_true"] if result.parameters.get("tolerance") is not None else []
    with open(d / "betweenness.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["rank"] + fields + ["score", "cluster", "is_boundary", "distance_to_boundary"] + extra)
        for r in rows:
            w.writerow([r["rank"]] + values(r["state"]) + [
                repr(float(r["score"])), _cell(r["cluster"]), r["is_boundary"],
                _cell(r["distance_to_boundary"]),
            ] + [_cell(r[c]) for c in extra])
    written.append("betweenness.csv")

    if result.history is not None:
        with open(d / "online.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["update", "n_transitions", "n_states", "n_clusters", "seconds"])
            for k, rec in enumerate(result.history, start=1):
                w.writerow([k, rec.n_transitions, sum(len(c) for c in rec.partition),
                            rec.n_clusters, f"{rec.seconds:.6f}"])
        written.append("online.csv")
    timings["tables"] = time.perf_counter() - t

    notes = list(result.notes)
    if plot:
        t = time.perf_counter()
        skipped = _plot_skipped(result)
        if skipped:
            notes.append(skipped)
        else:
            _plot_partition(result, d / "partition.png", title)
            written.append("partition.png")
            if result.history is not None:
                _plot_online(result, d / "online.png", title)
                written.append("online.png")
        timings["plot"] = time.perf_counter() - t

    summary = summary_dict(result)
    summary["timings"] = {k: round(v, 4) for k, v in timings.items()}
    summary["notes"] = notes
    summary["files"] = written + ["summary.json"]
    summary["ogahc_nx_version"] = __version__
    with open(d / "summary.json", "w") as f:
        json.dump(summary, f, indent=2, allow_nan=False)
        f.write("\n")
    written.append("summary.json")
    result.timings.update({k: timings[k] for k in ("tables", "plot") if k in timings})
    result.notes[:] = notes
    return written


def summary_dict(result):
    """The JSON-ready summary of an :class:`AnalysisResult` (without timings of writing)."""
    from . import __version__

    G = result.graph
    comp = {k: jsonable(v) for k, v in result.comparison.summary.items()}
    counts = {
        "states": G.number_of_nodes(),
        "transitions": result.n_transitions,
        "distinct_state_pairs": G.number_of_edges(),
        "actions": len(G.graph.get("actions", ())),
        "clusters": len(result.partition),
        "bottleneck_pairs": len(result.bottlenecks),
        "boundary_states": len(result.boundary_states),
        "betweenness_maxima": None if result.betweenness is None else len(result.betweenness),
    }
    if result.history is not None:
        counts["online_updates"] = len(result.history)
    out = {
        "ogahc_nx_version": __version__,
        "source": jsonable(result.source),
        "counts": counts,
        "parameters": jsonable(result.parameters),
        "comparison": comp,
        "clusters": [
            {"cluster": i, "size": len(c),
             "neighbours": sorted({j for p in result.bottlenecks for j in p if i in p} - {i})}
            for i, c in enumerate(result.partition)
        ],
    }
    if result.ground_truth_accordance is not None:
        out["ground_truth"] = {
            "accordance": jsonable(result.ground_truth_accordance),
            "n_true_doors": comp.get("n_true"),
            "tolerance": result.parameters.get("tolerance"),
            "precision_boundary": comp.get("precision_boundary"),
            "recall_boundary": comp.get("recall_boundary"),
            "precision_betweenness": comp.get("precision_betweenness"),
            "recall_betweenness": comp.get("recall_betweenness"),
        }
    out["timings"] = {k: round(v, 4) for k, v in result.timings.items()}
    return out


def _plot_skipped(result):
    n = result.graph.number_of_nodes()
    grid = result.cells is not None or all(
        isinstance(v, tuple) and len(v) == 2 and all(isinstance(x, Real) for x in v)
        for v in result.graph
    )
    limit = PLOT_LIMIT_GRID if grid else PLOT_LIMIT_LAYOUT
    if n > limit:
        return (f"plots skipped: {n} states {'on a grid' if grid else 'without grid coordinates'}"
                f" (more than {limit} would take too long to draw)")
    return None


def _drawable(result):
    """Graph, partition, maxima and coords as drawn (integer map states as (row, col))."""
    G, P, maxima, coords = result.graph, result.partition, result.betweenness, "xy"
    if result.cells is not None:
        cells = result.cells
        G = nx.relabel_nodes(G, cells, copy=True)
        P = [frozenset(cells[v] for v in c) for c in P]
        maxima = None if maxima is None else [(cells[m.state], m.score) for m in maxima]
        coords = "rowcol"
    return G, P, maxima, coords


def _plot_partition(result, path, title):
    from matplotlib.figure import Figure

    from .draw import draw_partition

    G, P, maxima, coords = _drawable(result)
    grid = result.cells is not None or all(
        isinstance(v, tuple) and len(v) == 2 for v in G
    )
    if grid:
        xs = [v[1] if coords == "rowcol" else v[0] for v in G]
        ys = [v[0] if coords == "rowcol" else v[1] for v in G]
        w, h = max(xs) - min(xs) + 1, max(ys) - min(ys) + 1
        cell = min(0.6, 6.5 / max(w, h))
        size = (max(w * cell, 2.5) + 2.4, max(h * cell, 2.0) + 1.3)
    else:
        size = (8.5, 7.0)
    fig = Figure(figsize=size, layout="constrained")
    ax = fig.add_subplot()
    n_max = 0 if maxima is None else len(maxima)
    head = f"{title}: " if title else ""
    text = (f"{head}{_count(len(P), 'cluster')}, "
            f"{_count(len(result.boundary_states), 'boundary state')} (ringed)"
            + (f"\n{_count(n_max, 'betweenness maximum', 'betweenness maxima')} (stars)"
               if maxima is not None else ""))
    draw_partition(G, P, ax=ax, coords=coords, betweenness=maxima or False, title=text)
    if grid:  # room for the markers of the outermost cells
        ax.set_xlim(min(xs) - 0.7, max(xs) + 0.7)
        lo, hi = min(ys) - 0.7, max(ys) + 0.7
        ax.set_ylim((hi, lo) if coords == "rowcol" else (lo, hi))
    fig.savefig(path, dpi=110, bbox_inches="tight")


def _plot_online(result, path, title):
    import matplotlib.pyplot as plt

    from .draw import draw_online

    G, _, _, coords = _drawable(result)
    history = result.history
    if result.cells is not None:
        cells = result.cells
        from .online import UpdateRecord

        history = [UpdateRecord(r.n_transitions, [frozenset(cells[v] for v in c) for c in r.partition],
                                r.seconds) for r in history]
    head = f"{title}: " if title else ""
    fig = draw_online(history, G, coords=coords,
                      suptitle=f"{head}OGAHC partitions over time (every "
                               f"{result.parameters['online_every']} transitions)")
    try:
        fig.savefig(path, dpi=100, bbox_inches="tight")
    finally:
        plt.close(fig)


def _state_fields(result):
    """CSV header and a row function for the states of ``result``."""
    states = list(result.graph)
    names = result.state_columns
    widths = {len(v) if isinstance(v, tuple) else None for v in states}
    if len(widths) == 1 and None not in widths:
        (width,) = widths
        if not names or len(names) != width:
            names = [f"state_{i}" for i in range(width)]
        fields, values = list(names), (lambda v: [_cell(x) for x in v])
    elif widths == {None}:
        fields = [names[0] if names and len(names) == 1 else "state"]
        values = lambda v: [_cell(v)]  # noqa: E731
    else:
        fields, values = ["state"], (lambda v: [repr(v) if isinstance(v, tuple) else _cell(v)])
    if result.cells is not None:
        cells = result.cells
        return fields + ["row", "col"], (lambda v: values(v) + list(cells.get(v, ("", ""))))
    return fields, values


def _cell(x):
    if x is None:
        return ""
    if isinstance(x, float) and math.isinf(x):
        return ""
    return x


# --------------------------------------------------------------------------------------
# Text
# --------------------------------------------------------------------------------------


def format_summary(result, *, out_dir=None, files=None):
    """The short, readable summary that ``ogahc-nx analyse`` prints.

    Examples
    --------
    >>> from ogahc_nx.analysis import analyse_transitions, format_summary
    >>> moves = [(s, d, s + d) for s in range(7) for d in (-1, 1) if 0 <= s + d < 7]
    >>> print(format_summary(analyse_transitions(moves, n_clusters=2)))  # doctest: +ELLIPSIS
    states       7 (12 transitions, 12 distinct state pairs, 2 actions)
    clusters     2 (ncut linkage, off_policy weights, n_clusters 2, offline)
    bottlenecks  2 boundary states between 1 connected cluster pair
    betweenness  1 local maximum (exact): 1 on a boundary, Jaccard 0.50, mean distance 0.0 hops
    time         ... s (cluster ..., betweenness ...)
    """
    p = result.parameters
    G = result.graph
    lines = []
    lines.append(
        f"states       {G.number_of_nodes():,} ({result.n_transitions:,} transitions, "
        f"{G.number_of_edges():,} distinct state pairs, "
        f"{_count(len(G.graph.get('actions', ())), 'action')})"
    )
    stop = f"n_clusters {p['n_clusters']}" if p["n_clusters"] is not None else f"psi {p['psi']:g}"
    mode = (f"online, re-clustered every {p['online_every']:,} transitions "
            f"({_count(len(result.history), 'update')})" if p["online_every"] else "offline")
    smooth_txt = f", rho {p['rho']:g}" if p["rho"] or p["online_every"] else ""
    lines.append(f"clusters     {len(result.partition):,} ({p['criterion']} linkage, {p['weights']} weights, "
                 f"{stop}{smooth_txt}, {mode})")
    n_pairs = len(result.bottlenecks)
    lines.append(f"bottlenecks  {_count(len(result.boundary_states), 'boundary state')} between "
                 f"{_count(n_pairs, 'connected cluster pair')}")
    s = result.comparison.summary
    if result.betweenness is None:
        lines.append("betweenness  skipped")
    else:
        mean = s["mean_distance"]
        mean_txt = "" if math.isnan(mean) else f", mean distance {mean:.1f} hops"
        jac = "" if math.isnan(s["jaccard"]) else f", Jaccard {s['jaccard']:.2f}"
        lines.append(
            f"betweenness  {_count(s['n_maxima'], 'local maximum', 'local maxima')} ({p['betweenness']}): "
            f"{s['n_overlap']} on a boundary{jac}{mean_txt}"
        )
    if result.ground_truth_accordance is not None:
        tol = p["tolerance"]
        lines.append(f"truth        accordance {result.ground_truth_accordance:.3f} with the true partition")
        lines.append(f"doors        {_count(s['n_true'], 'true door state')} (matched within "
                     f"{_count(tol, 'hop')}): boundaries precision "
                     f"{_ratio(s['precision_boundary'])}, recall {_ratio(s['recall_boundary'])}")
        lines.append(f"             betweenness maxima precision {_ratio(s['precision_betweenness'])}, "
                     f"recall {_ratio(s['recall_betweenness'])}")
    t = result.timings
    total = sum(t.get(k, 0) for k in ("analysis", "read", "record", "tables", "plot"))
    parts = [f"{k} {t[k]:.2f}" for k in ("read", "record", "cluster", "betweenness", "plot")
             if k in t]
    lines.append(f"time         {total:.2f} s ({', '.join(parts)})")
    for note in result.notes:
        lines.append(f"note         {note}")
    if out_dir is not None and files:
        lines.append(f"wrote        {os.path.join(os.fspath(out_dir), '')}: {', '.join(files)}")
    return "\n".join(lines)


def _count(n, one, many=None):
    return f"{n:,} {one if n == 1 else (many or one + 's')}"


def _ratio(x):
    return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.2f}"


# --------------------------------------------------------------------------------------
# The example log
# --------------------------------------------------------------------------------------


def demo_log_path():
    """The path of the example log shipped with the package.

    A logged trajectory of the cluster-grid MDP :data:`DEMO_MDP`: 20,000 transitions of
    a uniformly random agent (:data:`DEMO_TRAJECTORY`), one row per transition with
    columns ``episode, step, x, y, action, next_x, next_y`` (states as cells
    ``(x, y)``, actions named ``left, right, down, up``). Read it with
    ``state=["x", "y"], next_state=["next_x", "next_y"]`` (:data:`DEMO_COLUMNS`).

    Examples
    --------
    >>> from ogahc_nx.analysis import DEMO_COLUMNS, demo_log_path
    >>> from ogahc_nx.io import read_transitions
    >>> G = read_transitions(demo_log_path(), **DEMO_COLUMNS)
    >>> G.number_of_nodes(), sorted(G.graph["actions"])
    (400, ['down', 'left', 'right', 'up'])
    """
    from importlib.resources import files

    return os.fspath(files("ogahc_nx") / "data" / DEMO_LOG)


def demo_ground_truth():
    """The true partition of the example log's MDP (clusters of ``(x, y)`` cells)."""
    from .envs import ClusterGridMDP

    return ClusterGridMDP(**DEMO_MDP).ground_truth


def write_demo_log(path):
    """Write the example log (see :func:`demo_log_path`) to ``path``.

    Samples :data:`DEMO_TRAJECTORY` from ``ClusterGridMDP(**DEMO_MDP)`` with
    :func:`ogahc_nx.envs.sample_trajectory`. A new episode starts after each transition
    into the terminal cell. The output is the same on every run.

    Returns
    -------
    int
        The number of rows written.
    """
    from .envs import ClusterGridMDP, sample_trajectory

    mdp = ClusterGridMDP(**DEMO_MDP)
    T = sample_trajectory(mdp, **DEMO_TRAJECTORY)
    size = mdp.size
    episode = step = 0
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["episode", "step", "x", "y", "action", "next_x", "next_y"])
        for s, a, s_next in T.tolist():
            x, y = divmod(s, size)
            nx_, ny_ = divmod(s_next, size)
            w.writerow([episode, step, x, y, DEMO_ACTION_NAMES[a], nx_, ny_])
            step += 1
            if s_next == mdp.terminal_index:
                episode, step = episode + 1, 0
    return len(T)
