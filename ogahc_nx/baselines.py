r"""Betweenness bottlenecks (Şimşek & Barto 2009) as a baseline for OGAHC boundaries.

Şimşek & Barto (2009) define bottleneck states as the local maxima of betweenness
centrality on the transition graph. OGAHC (Metzen 2012, Section 3) instead takes the
boundaries :math:`b_G(A, B)` of a partition found by agglomerative clustering.
:func:`betweenness_bottlenecks` computes the former; :func:`compare_bottlenecks` sets the
two side by side (and against known doors, when there are any).

Betweenness counts shortest paths, so edge weights must be **distances**.
:func:`transition_distances` turns the transition counts into
:math:`d(s, s') = -\log \hat p(s' \mid s)`: likely transitions are short, so a corridor
the agent uses often lies *on* many shortest paths instead of looking far away.

References
----------
.. [1] Ö. Şimşek and A. G. Barto, "Skill characterization based on betweenness",
   NIPS 21, 2009.
.. [2] J. H. Metzen, "Online Skill Discovery using Graph-based Clustering",
   JMLR W&CP 24 (EWRL), 2012.
"""
import math
import warnings
from collections.abc import Mapping
from numbers import Real
from typing import NamedTuple

import networkx as nx
from networkx.utils import not_implemented_for

from .boundaries import bottlenecks
from .partitions import canonical_order, check_partition
from .sample_graph import undirected_bfs_layers
from .validation import caller_stacklevel, check_arguments
from .weights import edge_weights

__all__ = [
    "BetweennessMaximum",
    "betweenness_bottlenecks",
    "transition_distances",
    "compare_bottlenecks",
    "BottleneckComparison",
    "DISTANCE_OPTIONS",
]

#: Values accepted by the ``distance`` argument of :func:`betweenness_bottlenecks`.
DISTANCE_OPTIONS = (None, "on_policy", "off_policy")

#: −log p̂ distances are rounded to integer multiples of this many nats (see Notes).
_LOG_RESOLUTION = 1e-6

#: Scores closer than this fraction of the largest score count as equal.
_RTOL = 1e-9

_UNSET = object()  # weight= not given (its deprecated alias)


class BetweennessMaximum(NamedTuple):
    """A local maximum of betweenness: ``(state, score)``.

    Examples
    --------
    >>> from ogahc_nx.baselines import BetweennessMaximum
    >>> BetweennessMaximum(3, 0.6).state
    3
    """

    state: object
    score: float


def transition_distances(G, weights="on_policy"):
    r"""Edge distances :math:`d(s, s') = -\log \hat p(s' \mid s)` of a transition graph.

    Parameters
    ----------
    G : networkx.DiGraph
        A sample transition graph (see :func:`ogahc_nx.transition_graph`).
    weights : {"on_policy", "off_policy"}, default "on_policy"
        Which edge weights :math:`w` of :func:`ogahc_nx.edge_weights` are normalised per
        state into :math:`\hat p(s' \mid s) = w(s, s') / \sum_{s''} w(s, s'')`:

        * ``"on_policy"``: :math:`\hat p` is the empirical probability of the transition
          under the sampling policy (frequently taken transitions are short);
        * ``"off_policy"``: :math:`\hat p(s' \mid s) = \frac{1}{|A_s|} \sum_{a \in A_s}
          \hat P^a_{ss'}`, the probability under a uniformly random choice among the
          actions :math:`A_s` tried in ``s``, independent of the sampling policy.

    Returns
    -------
    dict
        ``{(s, s'): d}`` with :math:`d \ge 0` for every edge with :math:`\hat p > 0`.
        Self-loops are included (they take probability mass from the other edges of
        their state). Edges never observed (:math:`\hat p = 0`) are left out.

    Raises
    ------
    ValueError
        If ``weights`` is not one of the two options.

    Examples
    --------
    State 0 goes to 1 nine times and to 2 once; the frequent edge is the short one:

    >>> import ogahc_nx as ox
    >>> from ogahc_nx.baselines import transition_distances
    >>> G = ox.transition_graph([(0, "a", 1)] * 9 + [(0, "b", 2)])
    >>> d = transition_distances(G, "on_policy")
    >>> round(d[0, 1], 3), round(d[0, 2], 3)
    (0.105, 2.303)
    >>> d = transition_distances(G, "off_policy")  # each action tried: p = 1/2
    >>> round(d[0, 1], 3), round(d[0, 2], 3)
    (0.693, 0.693)
    """
    if weights not in ("on_policy", "off_policy"):
        raise ValueError(
            f"weights must be 'on_policy' or 'off_policy' to normalise into transition "
            f"probabilities, got {weights!r}"
        )
    w = edge_weights(G, weights)
    out_mass = {}
    for (u, _), x in w.items():
        out_mass[u] = out_mass.get(u, 0) + x
    distances = {}
    for (u, v), x in w.items():
        if x > 0:
            distances[u, v] = max(0.0, -math.log(x / out_mass[u]))
    return distances


@not_implemented_for("undirected")
@not_implemented_for("multigraph")
def betweenness_bottlenecks(
    G,
    *,
    k=None,
    distance=None,
    seed=None,
    radius=1,
    min_score=None,
    normalized=True,
    backend=None,
    weights=_UNSET,
    weight=_UNSET,
):
    r"""Bottleneck states as local maxima of betweenness (Şimşek & Barto 2009).

    Parameters
    ----------
    G : networkx.DiGraph
        A sample transition graph. Shortest paths follow the direction of transitions.
    k : int, optional
        Estimate betweenness from ``k`` sampled source states
        (``nx.betweenness_centrality(k=...)``) instead of all of them: about
        ``len(G) / k`` times faster. ``k >= len(G)`` computes the exact values.
    distance : {None, "on_policy", "off_policy"} or mapping, default None
        The length of an edge, which a shortest path minimises: ``distance=``, not
        ``weights=``, because NetworkX reads these numbers as lengths, not as the
        affinities that ``weights=`` names everywhere else in the package.
        ``weights=`` (and ``weight=``, older still) are its deprecated old names, removed
        in 0.3. ``None``: the number of transitions (hop count).
        ``"on_policy"`` / ``"off_policy"``: the distance :math:`-\log \hat p(s' \mid s)` of
        :func:`transition_distances`, i.e. shortest paths are the most probable paths.
        A mapping ``{(s, s'): distance}`` supplies distances directly (non-negative;
        edges missing from it are not used). Any other value, in particular an edge
        attribute name, is an error: raw counts or probabilities are not distances.
    seed : int, random.Random or None
        Random source for the sampled states (only used with ``k``).
    radius : int, default 1
        A state is a maximum if its score is at least that of every state within
        ``radius`` hops in the undirected sense (predecessors and successors).
        Larger radii suppress the ripples of betweenness inside open rooms.
    min_score : float, optional
        Only report maxima with at least this score. States with score 0 are never
        maxima.
    normalized : bool, default True
        Passed to ``nx.betweenness_centrality`` (scores divided by the number of
        ordered state pairs, :math:`(n - 1)(n - 2)`).
    backend : str, optional
        A NetworkX backend that computes the betweenness, through NetworkX's own
        dispatching (``nx.betweenness_centrality(..., backend=backend)``): e.g.
        ``"parallel"`` (package ``nx-parallel``, in the ``bench`` extra: the sources
        split over the CPU cores) or ``"cugraph"`` (package ``nx-cugraph``, on an NVIDIA
        GPU: ``pip install nx-cugraph-cu12 --extra-index-url=https://pypi.nvidia.com``).
        ``None`` lets NetworkX choose (its configured backend priority; plain NetworkX by
        default). The scores, and so the maxima, are those of NetworkX up to
        floating-point rounding.

    Returns
    -------
    list of BetweennessMaximum
        ``(state, score)`` named tuples, highest score first; equal scores in
        :func:`ogahc_nx.partitions.canonical_order` of the states.

    Raises
    ------
    networkx.NetworkXNotImplemented
        If ``G`` is undirected or a multigraph.
    ValueError
        For an unknown ``distance`` option, a negative or non-numeric distance, or a bad
        ``k``, ``radius`` or ``min_score``.
    ImportError
        If ``backend`` names a NetworkX backend that is not installed.

    Notes
    -----
    *Plateaus.* Scores that differ by less than :math:`10^{-9}` times the largest score
    are treated as equal, and the test is non-strict (:math:`\ge`): every state of a
    plateau that is a local maximum is reported, e.g. both cells of a door two cells
    wide, or all states of a cycle. The result does not depend on node insertion order
    (except through the sampled sources when ``k`` is given).

    *Distances.* With ``"on_policy"`` or ``"off_policy"``, :math:`-\log \hat p` is rounded
    to a whole number of :math:`10^{-6}` nats, and at least one: path lengths are
    then sums of integers and tie exactly (floating-point sums of logarithms do not,
    which would make equally probable paths look unequal), and a deterministic edge
    (:math:`\hat p = 1`) costs a tiny positive amount instead of nothing (zero-length
    cycles break the shortest-path counting of Brandes' algorithm).

    *Doorways.* In grid worlds the maxima are often the two cells flanking a one-cell
    doorway rather than the doorway itself: a flanking cell lies on almost every path
    through the door and on some paths inside its room as well. Compare with the true
    doors using ``tolerance=1`` in :func:`compare_bottlenecks`.

    Cost: :math:`O(k \cdot m)` for hop counts, :math:`O(k \cdot m \log n)` with
    distances (:math:`k = n` for the exact values).

    Examples
    --------
    Two rooms {0, 1, 2} and {4, 5, 6}, each fully connected, joined through state 3:

    >>> import ogahc_nx as ox
    >>> from ogahc_nx.baselines import betweenness_bottlenecks
    >>> pairs = [(0, 1), (0, 2), (1, 2), (2, 3), (3, 4), (4, 5), (4, 6), (5, 6)]
    >>> moves = [(u, v, v) for a, b in pairs for u, v in ((a, b), (b, a))]
    >>> G = ox.transition_graph(moves)
    >>> [(s, round(b, 3)) for s, b in betweenness_bottlenecks(G)]
    [(3, 0.6)]
    >>> sampled = betweenness_bottlenecks(G, k=4, seed=1)  # 4 of 7 sources
    >>> sampled == betweenness_bottlenecks(G, k=4, seed=1)  # reproducible with a seed
    True

    References
    ----------
    .. [1] Ö. Şimşek and A. G. Barto, "Skill characterization based on betweenness",
       NIPS 21, 2009.
    """
    for old, value in (("weights", weights), ("weight", weight)):
        if value is not _UNSET:
            warnings.warn(f"betweenness_bottlenecks({old}=...) is deprecated and will be removed "
                          "in 0.3; use distance=... (the edge lengths of the shortest paths)",
                          DeprecationWarning, stacklevel=caller_stacklevel())
            distance = value
    check_arguments("betweenness_bottlenecks", k=k, radius=radius, min_score=min_score)
    if k is not None and k >= len(G):
        k = None
    H, attr = _distance_graph(G, distance)
    if len(G) == 0:
        return []
    scores = nx.betweenness_centrality(H, k=k, normalized=normalized, weight=attr, seed=seed,
                                       **backend_option(backend))
    return local_maxima(G, scores, radius=radius, min_score=min_score)


def backend_option(backend):
    """``{"backend": backend}`` for NetworkX's dispatcher, checked to be installed."""
    if backend is None:
        return {}
    if not isinstance(backend, str):
        raise TypeError(f"backend must be the name of a NetworkX backend, got {backend!r}")
    from importlib.metadata import entry_points

    found = {e.name: e for e in entry_points(group="networkx.backends") if e.name != "nx_loopback"}
    installed = sorted(found)
    if backend in found:
        try:
            found[backend].load()
        except Exception as err:  # an installed backend built for another NetworkX
            raise ImportError(
                f"NetworkX backend {backend!r} is installed but fails to load "
                f"({type(err).__name__}: {err}); its version may not support "
                f"NetworkX {nx.__version__}"
            ) from None
    elif backend != "networkx":
        hint = {"parallel": "pip install nx-parallel (or pip install 'ogahc_nx[bench]')",
                "cugraph": "pip install nx-cugraph-cu12 --extra-index-url=https://pypi.nvidia.com"}
        raise ImportError(
            f"NetworkX backend {backend!r} is not installed (installed: {installed or 'none'}); "
            + hint.get(backend, f"install the package that provides the {backend!r} backend")
        )
    return {"backend": backend}


def local_maxima(G, scores, *, radius=1, min_score=None):
    """Local maxima of ``scores`` over undirected ``radius``-hop neighbourhoods, ranked."""
    top = max(scores.values(), default=0.0)
    if not top > 0:
        return []
    tol = _RTOL * top
    floor = tol if min_score is None else max(tol, min_score)
    pred, succ = G.pred, G.succ
    found = []
    for v, x in scores.items():
        if x < floor:
            continue
        if radius == 1:
            nbrs = (u for nbrs in (pred[v], succ[v]) for u in nbrs)
        else:
            nbrs = _within(G, v, radius)
        if all(scores[u] <= x + tol for u in nbrs):
            found.append(v)
    position = {v: i for i, v in enumerate(canonical_order(found))}
    found.sort(key=lambda v: (-_bucket(scores[v], tol), position[v]))
    return [BetweennessMaximum(v, float(scores[v])) for v in found]


def _bucket(x, tol):
    """Scores within ``tol`` of each other rank as equal."""
    return round(x / tol) if tol > 0 else x


def _within(G, v, radius):
    """Nodes at undirected hop distance 1..radius from ``v``."""
    layers = undirected_bfs_layers(G, [v], cutoff=radius)
    next(layers)
    return [u for layer in layers for u in layer]


def _distance_graph(G, distance):
    """``(graph, attribute name or None)`` to run betweenness on."""
    weight = distance
    if weight is None:
        return G, None
    if isinstance(weight, Mapping):
        distances = {}
        for e, d in weight.items():
            if e not in G.edges:
                raise ValueError(f"distance has a length for {e!r}, which is not an edge of G")
            if isinstance(d, bool) or not isinstance(d, Real) or not d >= 0 or math.isinf(d):
                raise ValueError(f"distance[{e!r}] = {d!r} is not a finite non-negative distance")
            distances[e] = d
    elif isinstance(weight, str) and weight in DISTANCE_OPTIONS:
        distances = {
            e: max(1, round(d / _LOG_RESOLUTION))
            for e, d in transition_distances(G, weight).items()
        }
    else:
        raise ValueError(
            f"unknown distance option {weight!r}; expected None (hop count), 'on_policy' or "
            "'off_policy' (-log transition probability), or a mapping {(s, s'): distance}"
        )
    H = nx.DiGraph()
    H.add_nodes_from(G)
    H.add_edges_from((u, v, {"distance": d}) for (u, v), d in distances.items() if u != v)
    return H, "distance"


class BottleneckComparison(NamedTuple):
    """Result of :func:`compare_bottlenecks`: ``(maxima, summary)``.

    Examples
    --------
    >>> from ogahc_nx.baselines import BottleneckComparison
    >>> maxima, summary = BottleneckComparison([], {})
    >>> maxima, summary
    ([], {})
    """

    maxima: object
    summary: object


def compare_bottlenecks(
    G,
    partition,
    betweenness=None,
    *,
    ground_truth=None,
    tolerance=0,
    as_frame=False,
    **betweenness_options,
):
    r"""Compare OGAHC boundary states with betweenness maxima (and with true doors).

    Parameters
    ----------
    G : networkx.DiGraph
        The sample transition graph.
    partition : list of sets of nodes
        A partition of (part of) ``G``, e.g. from :func:`ogahc_nx.agglomerative_clustering`.
        Its boundary states :math:`B` are the union of :func:`ogahc_nx.bottlenecks`.
    betweenness : sequence of (state, score) or mapping, optional
        The betweenness maxima :math:`M`, as returned by :func:`betweenness_bottlenecks`
        (or ``{state: score}``). By default they are computed with
        ``betweenness_options``.
    ground_truth : collection of states, or list of sets, optional
        The true bottleneck states :math:`T`: either the door states themselves (any
        collection of states), or a true partition given as a ``list``/``tuple`` of
        ``set``/``frozenset``, whose boundary (restricted to ``G``) is taken. True doors
        not in ``G`` (not visited yet) count as missed.
    tolerance : int, default 0
        For precision and recall, a found state matches a true door within this many
        undirected hops (0: only the door itself).
    as_frame : bool, default False
        Return a :class:`pandas.DataFrame` and a :class:`pandas.Series` instead of a
        list of dicts and a dict (requires pandas).
    **betweenness_options
        Passed to :func:`betweenness_bottlenecks` when ``betweenness`` is not given.

    Returns
    -------
    BottleneckComparison
        A named tuple ``(maxima, summary)``.

        ``maxima`` has one row per betweenness maximum, best first, with columns

        * ``rank`` (1 = highest score), ``state``, ``score``;
        * ``cluster``: index in ``partition`` of the state's cluster (``None`` if the
          state is not clustered);
        * ``is_boundary``: whether the state is an OGAHC boundary state;
        * ``distance_to_boundary``: undirected hop distance to the nearest boundary
          state (0 on the boundary, ``inf`` if none is reachable);
        * with ``ground_truth`` only: ``is_true``, and ``distance_to_true``.

        ``summary`` has ``n_boundary`` (:math:`|B|`), ``n_maxima`` (:math:`|M|`),
        ``n_overlap`` (:math:`|B \cap M|`), ``jaccard``
        (:math:`|B \cap M| / |B \cup M|`), ``mean_distance`` and ``max_distance`` (of
        ``distance_to_boundary`` over the maxima, finite values only); with
        ``ground_truth`` also ``n_true`` and ``precision_boundary``,
        ``recall_boundary``, ``precision_betweenness``, ``recall_betweenness``.
        Precision is the fraction of found states within ``tolerance`` of a true door,
        recall the fraction of true doors within ``tolerance`` of a found state.
        Undefined ratios (empty sets) are ``nan``.

    Raises
    ------
    networkx.NetworkXError
        If ``partition`` holds a node not in ``G``.
    ValueError
        For malformed ``betweenness`` entries, states of ``betweenness`` not in ``G``,
        or a bad ``tolerance``.
    ImportError
        If ``as_frame=True`` and pandas is not installed.

    Examples
    --------
    A corridor 0-1-...-6 split into {0, 1, 2} and {3, ..., 6}; the boundary is {2, 3}.
    Betweenness peaks in the middle, at 3:

    >>> import ogahc_nx as ox
    >>> from ogahc_nx.baselines import compare_bottlenecks
    >>> moves = [(s, d, s + d) for s in range(7) for d in (-1, 1) if 0 <= s + d < 7]
    >>> G = ox.transition_graph(moves)
    >>> rows, summary = compare_bottlenecks(G, [{0, 1, 2}, {3, 4, 5, 6}],
    ...                                        ground_truth={3})
    >>> [(r["state"], r["is_boundary"], r["distance_to_boundary"]) for r in rows]
    [(3, True, 0)]
    >>> summary["jaccard"], summary["precision_boundary"], summary["recall_betweenness"]
    (0.5, 0.5, 1.0)
    """
    clusters = check_partition(partition, G)
    check_arguments("compare_bottlenecks", tolerance=tolerance)
    if betweenness is None:
        maxima = betweenness_bottlenecks(G, **betweenness_options)
    else:
        if betweenness_options:
            raise TypeError(
                "betweenness options "
                f"{sorted(betweenness_options)} are only used when betweenness is not given"
            )
        maxima = maxima_records(G, betweenness)
    label = {v: i for i, c in enumerate(clusters) for v in c}
    boundary_states = set().union(*bottlenecks(G, clusters).values())
    found = [m.state for m in maxima]
    found_set = set(found)
    to_boundary = hop_distances(G, boundary_states)
    inf = math.inf

    true = None
    if ground_truth is not None:
        true = _true_states(G, ground_truth)
        true_in_G = {s for s in true if s in G}
        to_true = hop_distances(G, true_in_G)

    rows = []
    for rank, (s, score) in enumerate(maxima, start=1):
        row = {
            "rank": rank,
            "state": s,
            "score": score,
            "cluster": label.get(s),
            "is_boundary": s in boundary_states,
            "distance_to_boundary": to_boundary.get(s, inf),
        }
        if true is not None:
            row["is_true"] = s in true
            row["distance_to_true"] = to_true.get(s, inf)
        rows.append(row)

    overlap = len(boundary_states & found_set)
    union = len(boundary_states | found_set)
    finite = [r["distance_to_boundary"] for r in rows if r["distance_to_boundary"] != inf]
    summary = {
        "n_boundary": len(boundary_states),
        "n_maxima": len(found_set),
        "n_overlap": overlap,
        "jaccard": overlap / union if union else math.nan,
        "mean_distance": sum(finite) / len(finite) if finite else math.nan,
        "max_distance": max(finite) if finite else math.nan,
    }
    if true is not None:
        summary["n_true"] = len(true)
        for name, states in (("boundary", boundary_states), ("betweenness", found_set)):
            precision, recall = _precision_recall(G, states, true, to_true, tolerance)
            summary[f"precision_{name}"] = precision
            summary[f"recall_{name}"] = recall

    if as_frame:
        try:
            import pandas as pd
        except ImportError:  # pragma: no cover - depends on the environment
            raise ImportError(
                "as_frame=True needs pandas; install it with `pip install ogahc_nx[io]`"
            ) from None
        columns = list(rows[0]) if rows else _columns(true is not None)
        return BottleneckComparison(pd.DataFrame(rows, columns=columns), pd.Series(summary))
    return BottleneckComparison(rows, summary)


def _columns(with_truth):
    cols = ["rank", "state", "score", "cluster", "is_boundary", "distance_to_boundary"]
    return cols + (["is_true", "distance_to_true"] if with_truth else [])


def _precision_recall(G, found, true, to_true, tolerance):
    if not found:
        precision = math.nan
    else:
        precision = sum(1 for s in found if to_true.get(s, math.inf) <= tolerance) / len(found)
    if not true:
        return precision, math.nan
    to_found = hop_distances(G, found, cutoff=tolerance)
    recall = sum(1 for s in true if s in to_found) / len(true)
    return precision, recall


def _true_states(G, ground_truth):
    """True bottleneck states from doors or from a true partition."""
    if isinstance(ground_truth, (list, tuple)) and ground_truth and all(
        isinstance(c, (set, frozenset)) for c in ground_truth
    ):
        clusters = check_partition(ground_truth, name="ground_truth")
        restricted = [c & G.nodes for c in clusters]
        restricted = [c for c in restricted if c]
        return set().union(*bottlenecks(G, restricted).values())
    if isinstance(ground_truth, (str, bytes)):
        raise TypeError(f"ground_truth must be a collection of states, got {ground_truth!r}")
    try:
        return set(ground_truth)
    except TypeError:
        raise TypeError(
            "ground_truth must be a collection of door states or a list of sets (a true "
            f"partition), got {type(ground_truth).__name__}"
        ) from None


def maxima_records(G, betweenness, *, name="betweenness"):
    """Validate betweenness maxima given by the caller; return ranked records."""
    if isinstance(betweenness, Mapping):
        items = list(betweenness.items())
    else:
        if isinstance(betweenness, (str, bytes)):
            raise TypeError(
                f"{name} must be a sequence of (state, score) pairs, got {betweenness!r}"
            )
        try:
            items = list(betweenness)
        except TypeError:
            raise TypeError(
                f"{name} must be a sequence of (state, score) pairs or a mapping "
                f"{{state: score}}, got {type(betweenness).__name__}"
            ) from None
        for i, item in enumerate(items):
            if not isinstance(item, tuple) or len(item) != 2:
                raise ValueError(
                    f"{name}[{i}] = {item!r} is not a (state, score) pair; pass the output of "
                    "betweenness_bottlenecks or a mapping {state: score}"
                )
    records = []
    for s, score in items:
        if s not in G:
            raise ValueError(f"{name} contains state {s!r}, which is not in G")
        if isinstance(score, bool) or not isinstance(score, Real) or math.isnan(score):
            raise ValueError(f"{name}: the score of state {s!r} is {score!r}, not a number")
        records.append(BetweennessMaximum(s, float(score)))
    position = {v: i for i, v in enumerate(canonical_order(r.state for r in records))}
    records.sort(key=lambda r: (-r.score, position[r.state]))
    return records


def hop_distances(G, sources, *, cutoff=None):
    """Undirected hop distance from the nearest of ``sources`` (multi-source BFS).

    Returns ``{v: d}`` for the nodes reachable within ``cutoff`` hops.

    Examples
    --------
    >>> import networkx as nx
    >>> from ogahc_nx.baselines import hop_distances
    >>> hop_distances(nx.DiGraph([(0, 1), (2, 1), (2, 3)]), [0, 3], cutoff=1)
    {0: 0, 3: 0, 1: 1, 2: 1}
    """
    return {v: d for d, layer in enumerate(undirected_bfs_layers(G, sources, cutoff=cutoff))
            for v in layer}
