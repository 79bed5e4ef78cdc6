r"""Refinement of a partition by local moves that lower the k-way N̂cut.

Algorithm 1 merges greedily and never undoes a merge: where two merges tie (symmetric
graphs) or an early merge was locally good, states end up on the wrong side of a
bottleneck. :func:`refine_partition` repairs such mistakes afterwards. It moves single
states across cluster boundaries, in the manner of the local moves of Kernighan and Lin
[2]_ (and of Louvain's first phase), and the part of a cluster beyond one of its bridges
as a whole, while a move strictly lowers the objective the :math:`-\hat N_{cut}` linkage
stands for. Every cluster keeps at least one state, stays weakly connected and respects
the constraints of Algorithm 2, so the refined partition can stand in for the
clustering's.

The objective is the k-way form of Şimşek et al.'s N̂cut (Section 3.2 of [1]_), one term
per cluster (:func:`ncut_term`, its one definition; for two clusters the sum is the
linkage's :math:`\hat N_{cut}(A, B)`). The search (:mod:`ogahc_nx._local_moves`) keeps
each cluster's masses up to date incrementally, so one pass costs :math:`O(|E|)`.

References
----------
.. [1] J. H. Metzen, "Online Skill Discovery using Graph-based Clustering", EWRL 2012,
   Section 3.2.
.. [2] B. W. Kernighan and S. Lin, "An efficient heuristic procedure for partitioning
   graphs", Bell System Technical Journal 49(2), 291–307 (1970).
"""
from networkx.utils import not_implemented_for

from ._gc import gc_paused
from ._local_moves import TOLERANCE, EdgeModel, LocalMoves, ncut_term, partition_from_labels
from .constraints import split_constraints
from .errors import ParameterError
from .partitions import check_partition
from .validation import check_arguments, check_transition_graph
from .weights import resolve_weights

__all__ = ["refine_partition", "partition_ncut", "ncut_term", "TOLERANCE"]


@not_implemented_for("undirected")
@not_implemented_for("multigraph")
def partition_ncut(G, partition, *, weights="off_policy"):
    r"""The k-way N̂cut of a partition: :func:`ncut_term` summed over its clusters.

    The objective :func:`refine_partition` lowers, computed the way it computes it.

    Parameters
    ----------
    G : networkx.DiGraph
        A sample transition graph.
    partition : iterable of sets of nodes
        Clusters covering all of ``G``.
    weights : {"uniform", "on_policy", "off_policy"} or mapping, default "off_policy"
        Edge weights (see :func:`ogahc_nx.edge_weights`).

    Returns
    -------
    float
        In :math:`[0, k]` for ``k`` clusters.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> from ogahc_nx.refinement import partition_ncut
    >>> G = ox.transition_graph([(0, "a", 1), (1, "a", 0), (1, "b", 2), (2, "a", 1)])
    >>> partition_ncut(G, [{0, 1}, {2}], weights="uniform")  # 2/(3+1) + 2/(1+1)
    1.5
    >>> -ox.linkage(G, {0, 1}, {2}, weights="uniform")
    1.5
    """
    model = EdgeModel(G, weights)
    clusters = check_partition(partition, G, cover=True)
    label = model.labels(clusters)
    out, inn, vol = model.cluster_masses(label, len(clusters))
    return float(sum(ncut_term(o, i, v) for o, i, v in zip(out, inn, vol)))


@not_implemented_for("undirected")
@not_implemented_for("multigraph")
def refine_partition(G, partition, *, constraints=None, weights=None, criterion="ncut",
                     bridges=True, max_passes=None):
    r"""Move states across cluster boundaries while that lowers the k-way N̂cut.

    The objective, for a partition :math:`P` of the states :math:`V`, is

    .. math:: \sum_{A \in P} \frac{c(A, V \setminus A) + c(V \setminus A, A)}
              {c(A, V) + c(V \setminus A, A)},

    for two clusters :math:`\hat N_{cut}(A, B)` of Section 3.2 [1]_, whose negation is
    the linkage Algorithm 1 merges by. Two kinds of moves lower it:

    * **single states**, the local moves of Kernighan and Lin [2]_: the states are
      visited in canonical order, and each state on a cluster boundary moves to the
      adjacent cluster (one it has an edge to or from) whose move lowers the
      objective the most, if any lowers it by more than :data:`TOLERANCE`; passes
      repeat until one moves nothing;
    * **pieces beyond a bridge** (``bridges=True``): where an undirected edge inside a
      cluster is its only link between two parts (a bridge of the cluster), either
      part may move as a whole to a cluster it has an edge to or from. This repairs
      what single moves cannot: a group of states that greedy merging put on the
      wrong side of a bottleneck, each of which is held in place by its neighbours in
      the group. Each round moves at most one piece per cluster, then the single
      moves run again.

    The search ends when neither kind of move lowers the objective, so the result is
    a local optimum: no admissible single move (and, with ``bridges=True``, no
    admissible piece move) lowers it by more than :data:`TOLERANCE`. A move is
    admissible when

    * the source cluster keeps at least one state (no cluster is emptied),
    * the source cluster stays weakly connected in ``G`` (a cluster that is not
      connected on input never gains a component),
    * every :class:`ogahc_nx.PartitionConstraint` still holds: no state joins a
      cluster that holds a state with another label of that constraint,
    * every predicate constraint ``c(p1, p2)`` holds for the target cluster and the
      moving states, ``c(B, S)`` (the merge of ``S`` into ``B`` would be admissible
      for Algorithm 1).

    Parameters
    ----------
    G : networkx.DiGraph
        A sample transition graph.
    partition : iterable of sets of nodes
        The clusters to refine (e.g. from :func:`ogahc_nx.agglomerative_clustering`);
        they must cover all of ``G``. Not modified.
    constraints : callable, PartitionConstraint, or list of them, optional
        As for :class:`ogahc_nx.Agglomeration`. ``partition`` must satisfy the
        :class:`ogahc_nx.PartitionConstraint` ones; predicates are evaluated only on
        the moves (lazily, for the best improving move of a state first).
    weights : {"uniform", "on_policy", "off_policy"}, mapping or None
        Edge weights of the masses ``c``; ``None`` is off-policy, the paper's pairing
        for N̂cut.
    criterion : {"ncut"}, default "ncut"
        The linkage whose objective is lowered. Only ``"ncut"``: Mannor's M is a
        linkage of two clusters with no partition objective that its merges lower (a
        sum of :math:`1/M` over cluster pairs is infinite for every partition with a
        singleton next to a singleton, and depends on all pairs a move touches), so
        ``"m"`` raises a :class:`ogahc_nx.ParameterError`.
    bridges : bool, default True
        Also move the pieces of clusters beyond their bridges (see above); with
        ``False``, single states only.
    max_passes : int, optional
        Stop after this many passes (a pass of single moves or a round of piece
        moves) even if moves remain; the result need not be a local optimum then. By
        default, until no move lowers the objective.

    Returns
    -------
    list of frozenset
        A new partition with as many clusters, ordered by first node in canonical order
        (as :meth:`ogahc_nx.Agglomeration.partition`).

    Raises
    ------
    ParameterError
        ``criterion="m"``, ``partition`` already breaks a ``PartitionConstraint``,
        ``bridges`` not a bool.
    ValueError
        Unknown criterion or weights, bad counts in ``G``, bad ``max_passes``,
        overlapping or empty clusters, a partition that does not cover ``G``.
    networkx.NetworkXError
        A cluster holds a node that is not in ``G``.

    See Also
    --------
    partition_ncut : the objective's value.

    Notes
    -----
    Deterministic and independent of node and edge insertion order: the states are
    visited in canonical order (:func:`ogahc_nx.partitions.canonical_order`), the edges
    are summed in that order, and ties between target clusters go to the cluster whose
    first state on input comes first. Self-loops count towards :math:`c(A, V)` only,
    as in :class:`ogahc_nx.Agglomeration`.

    Cost. Each cluster's masses :math:`c(A, V)`, :math:`c(A, V \setminus A)` and
    :math:`c(V \setminus A, A)` are recomputed at the start of every pass and updated
    after each move from the moving states' edges, so a pass costs :math:`O(|E|)`. The
    connectivity of the source cluster is checked only for an improving move of a
    state with two or more neighbours in it, by breadth-first searches from those
    neighbours inside the cluster that stop as soon as they meet. A round of piece
    moves finds the bridges of all clusters by one depth-first search (Tarjan's low
    points) and sums the masses of each DFS subtree bottom-up, in
    :math:`O(|E| \log |V|)`. On a 300 × 300 grid (90,000 states) partitioned by
    ψ = −0.075, refinement takes a few seconds.

    References
    ----------
    .. [1] J. H. Metzen, "Online Skill Discovery using Graph-based Clustering",
       EWRL 2012, Section 3.2.
    .. [2] B. W. Kernighan and S. Lin, "An efficient heuristic procedure for
       partitioning graphs", Bell System Technical Journal 49(2), 291–307 (1970).

    Examples
    --------
    Two rooms {0, 1, 2} and {3, 4, 5} joined by a door between 2 and 3; state 3 starts
    on the wrong side of the door and moves back:

    >>> import ogahc_nx as ox
    >>> rooms = [(0, 1, 2), (3, 4, 5)]
    >>> moves = [(u, v, v) for r in rooms for u in r for v in r if u != v]
    >>> G = ox.transition_graph(moves + [(2, 3, 3), (3, 2, 2)])
    >>> P = [{0, 1, 2, 3}, {4, 5}]
    >>> ox.refine_partition(G, P)
    [frozenset({0, 1, 2}), frozenset({3, 4, 5})]

    A constraint that keeps 3 with 2 keeps it there:

    >>> keep = ox.PartitionConstraint([{2, 3}, {4, 5}])
    >>> ox.refine_partition(G, P, constraints=keep)
    [frozenset({0, 1, 2, 3}), frozenset({4, 5})]
    """
    check_transition_graph(G)
    p = check_arguments("refine_partition", criterion=criterion, max_passes=max_passes,
                        bridges=bridges)
    if criterion != "ncut":
        raise ParameterError(
            f"refine_partition supports criterion='ncut' only, got {criterion!r}: Mannor's M "
            "has no partition objective for local moves to lower", "criterion"
        )
    max_passes = p["max_passes"]
    structured, predicates = split_constraints(constraints)
    model = EdgeModel(G, resolve_weights(criterion, weights))
    clusters = check_partition(partition, G, cover=True)
    rank = model.index  # cluster ids by first state in canonical order: the tie-break
    clusters.sort(key=lambda c: min(map(rank.__getitem__, c)))
    with gc_paused():
        label = LocalMoves(model, clusters, structured, predicates).run(max_passes, bridges)
    return partition_from_labels(model.leaves, label, len(clusters))
