r"""Community detection (Louvain, Leiden, ...) as baselines for OGAHC partitions.

OGAHC (Metzen 2012, Section 3) partitions the sample transition graph by agglomerative
clustering with the N̂cut linkage and a threshold ψ. A user's obvious alternative is a
modularity-based community method, which chooses the number of clusters itself.
:func:`community_partition` runs one of them on the same transition graph;
:func:`compare_partitions` sets several of them next to a partition of ours: the number
of clusters, the adjusted Rand index, and the boundary states :math:`b_G(A, B)` of
:func:`ogahc_nx.bottlenecks` (as :func:`ogahc_nx.baselines.compare_bottlenecks` does for
betweenness maxima).

**The input of the community methods.** They work on undirected weighted graphs. The
directed sample transition graph becomes the undirected graph on the same states with

.. math:: w_{\{s, s'\}} = w(s, s') + w(s', s), \qquad s \ne s',

where :math:`w` is one of the package's weight schemes (:func:`ogahc_nx.edge_weights`;
off-policy by default, the paper's choice, so that a biased sampling policy does not
make a corridor look thick). Pairs of total weight 0 get no edge. **Self-loops are
dropped**: a transition that stays put does not say on which side of a boundary its
state belongs, and in modularity it only inflates the state's degree (in label
propagation it is a vote for the state's own label), so states next to walls would be
pulled apart from their rooms by the mere presence of the wall. The betweenness
baseline drops them as well. The N̂cut linkage of OGAHC does count self-loops, in the
volume :math:`c(A, V)`; this is a difference between the methods, not an accident.

**Determinism.** The undirected graph is built with the states relabelled
:math:`0, \dots, n - 1` in canonical order (:func:`ogahc_nx.partitions.canonical_order`)
and its edges added in sorted order. The randomised methods (Louvain, label
propagation, Leiden) visit nodes in insertion order shuffled by ``seed``, so with the
same seed the result does not depend on the order in which the states or transitions
were added to ``G``, nor on the hashes of the states.

References
----------
.. [1] V. D. Blondel, J.-L. Guillaume, R. Lambiotte and E. Lefebvre, "Fast unfolding of
   communities in large networks", J. Stat. Mech. P10008 (2008).
.. [2] A. Clauset, M. E. J. Newman and C. Moore, "Finding community structure in very
   large networks", Phys. Rev. E 70, 066111 (2004).
.. [3] U. N. Raghavan, R. Albert and S. Kumara, "Near linear time algorithm to detect
   community structures in large-scale networks", Phys. Rev. E 76, 036106 (2007).
.. [4] V. A. Traag, L. Waltman and N. J. van Eck, "From Louvain to Leiden: guaranteeing
   well-connected communities", Scientific Reports 9, 5233 (2019).
.. [5] J. H. Metzen, "Online Skill Discovery using Graph-based Clustering",
   JMLR W&CP 24 (EWRL), 2012.
"""
import math
import time
from typing import NamedTuple

import networkx as nx
from networkx.utils import not_implemented_for

from .boundaries import bottlenecks
from .errors import ParameterError
from .metrics import adjusted_rand_index
from .partitions import canonical_order, check_partition
from .validation import check_arguments
from .weights import edge_weights

__all__ = [
    "PARTITION_METHODS",
    "DEFAULT_METHODS",
    "community_partition",
    "compare_partitions",
    "PartitionComparison",
    "format_comparison",
]

#: The community methods :func:`community_partition` knows ("leiden" needs the
#: ``leiden`` extra).
PARTITION_METHODS = ("louvain", "greedy_modularity", "label_propagation", "leiden")

#: The methods :func:`compare_partitions` runs by default (networkx only).
DEFAULT_METHODS = ("louvain", "greedy_modularity", "label_propagation")

_LEIDEN_HINT = "pip install 'ogahc_nx[leiden]'"


def _community_graph(G, weights):
    """``(H, nodes)``: the undirected input graph on ``0..n-1`` and the states in its order."""
    nodes = canonical_order(G)
    index = {v: i for i, v in enumerate(nodes)}
    total = {}
    for (u, v), x in edge_weights(G, weights).items():
        if u == v or not x:
            continue
        i, j = index[u], index[v]
        key = (i, j) if i < j else (j, i)
        total[key] = total.get(key, 0) + x  # at most two terms: w(u, v) + w(v, u)
    H = nx.Graph()
    H.add_nodes_from(range(len(nodes)))
    H.add_weighted_edges_from((i, j, x) for (i, j), x in sorted(total.items()))
    return H, nodes


def _check_method(method, name="method"):
    if not isinstance(method, str) or method not in PARTITION_METHODS:
        raise ParameterError(
            f"unknown community method {method!r} in {name}; expected one of {PARTITION_METHODS}"
        )
    if method == "leiden":
        _leiden_modules()
    return method


def check_methods(methods):
    """The method names of ``methods`` (a sequence or a comma-separated string), checked.

    Raises :class:`ogahc_nx.ParameterError` for an unknown name, or for ``"leiden"``
    without leidenalg installed.

    Examples
    --------
    >>> from ogahc_nx.partition_baselines import check_methods
    >>> check_methods("louvain, greedy_modularity,louvain")
    ('louvain', 'greedy_modularity')
    """
    if isinstance(methods, str):
        names = [m.strip() for m in methods.split(",")]
    else:
        try:
            names = list(methods)
        except TypeError:
            raise ParameterError(
                "methods must be a sequence of method names or a comma-separated string, "
                f"got {methods!r}", "methods"
            ) from None
    if not names:
        raise ParameterError(f"methods is empty; expected some of {PARTITION_METHODS}", "methods")
    checked = []
    for m in names:
        _check_method(m, name="methods")
        if m not in checked:
            checked.append(m)
    return tuple(checked)


def _leiden_modules():
    try:
        import igraph
        import leidenalg
    except ImportError:
        raise ImportError(
            f"method 'leiden' needs the leidenalg and igraph packages: {_LEIDEN_HINT}"
        ) from None
    return igraph, leidenalg


def _run(H, method, seed, resolution):
    """The communities of ``H`` (on ``0..n-1``) found by ``method``, as a list of sets.

    Always a list, never a generator (``asyn_lpa_communities`` is one): the work is done
    here, inside the timing of :func:`compare_partitions`.
    """
    if method == "louvain":
        found = nx.community.louvain_communities(H, weight="weight", resolution=resolution,
                                                 seed=seed)
    elif method == "greedy_modularity":
        found = nx.community.greedy_modularity_communities(H, weight="weight",
                                                           resolution=resolution)
    elif method == "label_propagation":
        found = nx.community.asyn_lpa_communities(H, weight="weight", seed=seed)
    else:
        igraph, leidenalg = _leiden_modules()
        edges = list(H.edges(data="weight"))
        g = igraph.Graph(n=len(H), edges=[(i, j) for i, j, _ in edges], directed=False)
        found = leidenalg.find_partition(
            g, leidenalg.RBConfigurationVertexPartition,
            weights=[float(x) for _, _, x in edges], resolution_parameter=float(resolution),
            n_iterations=-1, seed=seed,
        )
    return [set(c) for c in found]


def _as_partition(communities, nodes):
    """Clusters of states, ordered by their first state in canonical order."""
    clusters = sorted((sorted(c) for c in communities if c), key=lambda c: c[0])
    return [frozenset(nodes[i] for i in c) for c in clusters]


@not_implemented_for("undirected")
@not_implemented_for("multigraph")
def community_partition(G, method="louvain", *, weights="off_policy", seed=0, resolution=1):
    r"""A partition of the sample transition graph by one of the community methods.

    Parameters
    ----------
    G : networkx.DiGraph
        A sample transition graph (see :func:`ogahc_nx.transition_graph`). The methods
        run on its undirected form: weight :math:`w(s, s') + w(s', s)` per pair of
        distinct states, self-loops dropped (see the module's notes).
    method : {"louvain", "greedy_modularity", "label_propagation", "leiden"}
        * ``"louvain"``: ``nx.community.louvain_communities`` (Blondel et al. 2008), the
          last level of its hierarchy;
        * ``"greedy_modularity"``: ``nx.community.greedy_modularity_communities``
          (Clauset, Newman & Moore 2004), deterministic;
        * ``"label_propagation"``: ``nx.community.asyn_lpa_communities``, the
          asynchronous label propagation of Raghavan et al. (2007). Chosen over the
          semi-synchronous ``label_propagation_communities`` because it reads the edge
          weights and takes a seed (the semi-synchronous one ignores weights);
        * ``"leiden"``: ``leidenalg.find_partition`` (Traag et al. 2019) with the
          ``RBConfigurationVertexPartition`` (modularity with a resolution), run until an
          iteration brings no improvement. Needs the ``leiden`` extra.
    weights : {"off_policy", "on_policy", "uniform"} or mapping, default "off_policy"
        The edge weights :math:`w` of :func:`ogahc_nx.edge_weights`.
    seed : int or None, default 0
        Random seed of Louvain, label propagation and Leiden (greedy modularity has no
        randomness). ``None`` draws a fresh one.
    resolution : float, default 1
        The resolution γ of modularity (Louvain, greedy modularity, Leiden): larger values
        give more, smaller clusters. Label propagation has none and ignores it.

    Returns
    -------
    list of frozenset
        A partition of all states of ``G`` (states without transitions to other states
        are clusters of their own), ordered by the first state of each cluster in
        canonical order (:func:`ogahc_nx.partitions.canonical_order`).

    Raises
    ------
    ParameterError
        For an unknown ``method``, a bad ``seed`` or ``resolution``.
    ImportError
        For ``method="leiden"`` when leidenalg or igraph is not installed (the message
        names the extra to install).
    ValueError
        For an unknown weight scheme or malformed counts (from
        :func:`ogahc_nx.edge_weights`).

    Notes
    -----
    With the same ``seed`` the result does not depend on the order in which the states
    and transitions were added to ``G``.

    Examples
    --------
    Two triangles {0, 1, 2} and {3, 4, 5} joined by the move between 2 and 3:

    >>> import ogahc_nx as ox
    >>> from ogahc_nx.partition_baselines import community_partition
    >>> pairs = [(0, 1), (0, 2), (1, 2), (2, 3), (3, 4), (3, 5), (4, 5)]
    >>> G = ox.transition_graph([(u, v, v) for a, b in pairs for u, v in ((a, b), (b, a))])
    >>> community_partition(G, "louvain")
    [frozenset({0, 1, 2}), frozenset({3, 4, 5})]
    >>> community_partition(G, "greedy_modularity")
    [frozenset({0, 1, 2}), frozenset({3, 4, 5})]
    >>> community_partition(G, "k-means")
    Traceback (most recent call last):
    ...
    ogahc_nx.errors.ParameterError: unknown community method 'k-means' in method; expected one of ('louvain', 'greedy_modularity', 'label_propagation', 'leiden')
    """
    _check_method(method)
    check_arguments("community_partition", seed=seed, resolution=resolution)
    H, nodes = _community_graph(G, weights)
    return _as_partition(_run(H, method, seed, resolution), nodes)


class PartitionComparison(NamedTuple):
    """One row of :func:`compare_partitions`: a community method against our partition.

    Attributes
    ----------
    method : str
        The method's name (see :func:`community_partition`).
    n_clusters : int
        Its number of clusters.
    ari : float
        Adjusted Rand index of its partition against ours, over the states of ``G``.
    n_boundary : int
        Its boundary states: states with a transition into another of its clusters
        (the union of :func:`ogahc_nx.bottlenecks`).
    n_boundary_ours : int
        Our boundary states, counted the same way.
    n_shared : int
        States in both boundaries.
    precision : float
        ``n_shared / n_boundary``: the fraction of its boundary states that are ours too
        (NaN if it has none).
    recall : float
        ``n_shared / n_boundary_ours``: the fraction of our boundary states that it finds
        (NaN if we have none).
    seconds : float
        Run time of the method on the prepared undirected graph (building that graph,
        shared by all methods, is not included; for Leiden, the conversion to igraph is).
    partition : list of frozenset
        Its partition, as returned by :func:`community_partition`.

    Examples
    --------
    >>> from ogahc_nx.partition_baselines import PartitionComparison
    >>> row = PartitionComparison("louvain", 2, 1.0, 2, 2, 2, 1.0, 1.0, 0.001,
    ...                           [frozenset({0}), frozenset({1})])
    >>> row.to_dict()["ari"], "partition" in row.to_dict()
    (1.0, False)
    """

    method: str
    n_clusters: int
    ari: float
    n_boundary: int
    n_boundary_ours: int
    n_shared: int
    precision: float
    recall: float
    seconds: float
    partition: list

    def to_dict(self):
        """The row without its partition, as a dict of JSON values (NaN becomes None).

        ``json.dumps(row.to_dict(), allow_nan=False)`` works; ``seconds`` is rounded to
        microseconds.

        Examples
        --------
        >>> import json, math
        >>> from ogahc_nx.partition_baselines import PartitionComparison
        >>> row = PartitionComparison("leiden", 1, 0.0, 0, 4, 0, math.nan, 0.0, 0.5, [])
        >>> json.dumps(row.to_dict(), allow_nan=False)
        '{"method": "leiden", "n_clusters": 1, "ari": 0.0, "n_boundary": 0, "n_boundary_ours": 4, "n_shared": 0, "precision": null, "recall": 0.0, "seconds": 0.5}'
        """
        out = {}
        for name in self._fields[:-1]:
            x = getattr(self, name)
            if isinstance(x, float):
                x = None if math.isnan(x) else (round(x, 6) if name == "seconds" else x)
            out[name] = x
        return out


def format_comparison(row):
    """One console line for a row of :func:`compare_partitions`.

    Examples
    --------
    >>> from ogahc_nx.partition_baselines import PartitionComparison, format_comparison
    >>> row = PartitionComparison("louvain", 4, 0.8125, 12, 8, 6, 0.5, 0.75, 0.0123, [])
    >>> print(format_comparison(row))
    louvain: 4 clusters, ARI 0.81 against ours; 12 boundary states, 6 of our 8 (precision 0.50, recall 0.75); 0.012 s
    """
    return (
        f"{row.method}: {row.n_clusters} cluster{'' if row.n_clusters == 1 else 's'}, "
        f"ARI {row.ari:.2f} against ours; {row.n_boundary} boundary states, "
        f"{row.n_shared} of our {row.n_boundary_ours} (precision {_ratio(row.precision)}, "
        f"recall {_ratio(row.recall)}); {row.seconds:.3f} s"
    )


def _ratio(x):
    return "n/a" if math.isnan(x) else f"{x:.2f}"


def _boundary_states(G, clusters):
    return set().union(*bottlenecks(G, clusters).values())


@not_implemented_for("undirected")
@not_implemented_for("multigraph")
def compare_partitions(G, partition, *, methods=DEFAULT_METHODS, weights="off_policy", seed=0,
                       resolution=1):
    r"""Community methods next to our partition: clusters, ARI and boundary states.

    Parameters
    ----------
    G : networkx.DiGraph
        The sample transition graph ``partition`` was computed on.
    partition : list of sets of states
        Our partition (e.g. of :func:`ogahc_nx.agglomerative_clustering`). States of ``G``
        in none of its clusters count as clusters of their own (as in
        :func:`ogahc_nx.adjusted_rand_index`).
    methods : sequence of str or str, default ("louvain", "greedy_modularity", "label_propagation")
        Methods of :func:`community_partition`, as a sequence or a comma-separated
        string (``"louvain,leiden"``); repeated names run once.
    weights, seed, resolution
        As for :func:`community_partition`, the same for every method.

    Returns
    -------
    list of PartitionComparison
        One row per method, in the order of ``methods``. Boundary states are compared
        exactly (a state counts as shared only if it is in both boundaries); precision
        is taken of the method's boundary against ours, recall of ours by the method's.
        :meth:`PartitionComparison.to_dict` makes a row JSON-able,
        :func:`format_comparison` a console line.

    Raises
    ------
    ParameterError
        For an unknown or empty ``methods`` (checked before anything runs), or a bad
        ``seed`` or ``resolution``.
    ImportError
        If ``methods`` has ``"leiden"`` and leidenalg or igraph is not installed.
    networkx.NetworkXError
        If ``partition`` holds a state not in ``G``.

    Examples
    --------
    Two triangles joined by the move between 2 and 3. Our partition puts 3 with the
    first triangle, so our boundary is {3, 4, 5} and the methods' (correct) one {2, 3}:

    >>> import ogahc_nx as ox
    >>> pairs = [(0, 1), (0, 2), (1, 2), (2, 3), (3, 4), (3, 5), (4, 5)]
    >>> G = ox.transition_graph([(u, v, v) for a, b in pairs for u, v in ((a, b), (b, a))])
    >>> rows = ox.compare_partitions(G, [{0, 1, 2, 3}, {4, 5}], methods="louvain,greedy_modularity")
    >>> [(r.method, r.n_clusters, r.n_boundary, r.n_shared, r.precision) for r in rows]
    [('louvain', 2, 2, 1, 0.5), ('greedy_modularity', 2, 2, 1, 0.5)]
    >>> round(rows[0].recall, 3), round(rows[0].ari, 3)
    (0.333, 0.324)
    """
    methods = check_methods(methods)
    check_arguments("community_partition", seed=seed, resolution=resolution)
    ours = check_partition(partition, G)
    H, nodes = _community_graph(G, weights)
    ours_boundary = _boundary_states(G, ours)
    rows = []
    for method in methods:
        start = time.perf_counter()
        communities = _run(H, method, seed, resolution)
        seconds = time.perf_counter() - start
        theirs = _as_partition(communities, nodes)
        boundary = _boundary_states(G, theirs)
        shared = len(boundary & ours_boundary)
        rows.append(PartitionComparison(
            method=method,
            n_clusters=len(theirs),
            ari=adjusted_rand_index(theirs, ours, G),
            n_boundary=len(boundary),
            n_boundary_ours=len(ours_boundary),
            n_shared=shared,
            precision=shared / len(boundary) if boundary else math.nan,
            recall=shared / len(ours_boundary) if ours_boundary else math.nan,
            seconds=seconds,
            partition=theirs,
        ))
    return rows
