r"""Terminal (absorbing) states: keep them from gluing clusters together.

A terminal state — FrozenLake's holes and goal, a task's goal — is entered from many
neighbours and never left (the episode ends). In the sample transition graph it is a
sink shared by the states around it: the linkage between two regions that both lead into
it is large, and clusters merge *through* it although no agent can walk through it.

:func:`cluster_with_terminal_states` therefore clusters the graph without the terminal
states and then gives each of them to the cluster it is most often entered from
(:func:`attach_states`). The transition probabilities of the other states are unchanged:
their counts :math:`N(s, a)` still include the moves into terminal states.

Examples
--------
Two rooms {0, 1, 2} and {3, 4, 5}, each with a door into a shared goal ``"G"``:

>>> import ogahc_nx as ox
>>> rooms = [(0, 1, 2), (3, 4, 5)]
>>> moves = [(u, v, v) for r in rooms for u in r for v in r if u != v]
>>> G = ox.transition_graph(moves + [(2, "g", "G"), (2, "g", "G"), (3, "g", "G")])
>>> ox.cluster_with_terminal_states(G, {"G"}, psi=-0.5)
[frozenset({0, 1, 2, 'G'}), frozenset({3, 4, 5})]
"""
from .agglomerative import agglomerative_clustering
from .errors import ParameterError
from .partitions import canonical_order, check_partition
from .validation import TERMINAL_HANDLING, check_arguments

__all__ = ["attach_states", "cluster_with_terminal_states", "movement_graph", "TERMINAL_HANDLING"]



def attach_states(G, partition, states):
    r"""Add each of ``states`` to the cluster it is most often entered from.

    Parameters
    ----------
    G : networkx.DiGraph
        A sample transition graph containing the clustered states and ``states``.
    partition : list of sets
        Clusters of other states of ``G``.
    states : iterable
        States to attach (states already in a cluster are left where they are).

    Returns
    -------
    list of frozenset
        The clusters, in the same order, with the states added; a state entered from no
        clustered state becomes a singleton cluster appended at the end (in canonical
        order). Ties go to the cluster listed first.

    Raises
    ------
    networkx.NetworkXError
        If the partition holds a state that is not in ``G``.
    ogahc_nx.errors.ParameterError
        If one of ``states`` is not in ``G``.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> G = ox.transition_graph([(0, 1, 8), (1, 1, 8), (1, 0, 0), (5, 0, 8), (5, 0, 9)])
    >>> ox.attach_states(G, [{0, 1}, {5}], {8, 9})
    [frozenset({0, 1, 8}), frozenset({9, 5})]
    """
    clusters = [set(c) for c in check_partition(partition, G)]
    label = {v: i for i, c in enumerate(clusters) for v in c}
    extra = []
    for t in canonical_order(set(states)):
        if t not in G:
            raise ParameterError(f"state {t!r} is not in the graph")
        if t in label:
            continue
        entered = [0] * len(clusters)
        for u, _, ac in G.in_edges(t, data="action_counts"):
            if u in label:
                entered[label[u]] += sum((ac or {}).values()) if ac else 1
        best = max(range(len(clusters)), key=lambda i: (entered[i], -i), default=None)
        if best is None or entered[best] == 0:
            extra.append(frozenset({t}))
        else:
            clusters[best].add(t)
    return [frozenset(c) for c in clusters] + extra


def cluster_with_terminal_states(G, terminal_states, *, terminal="attach",
                                 cluster=agglomerative_clustering, **kwargs):
    r"""Cluster a sample transition graph that has terminal states.

    Parameters
    ----------
    G : networkx.DiGraph
        A sample transition graph.
    terminal_states : iterable
        The terminal states (those of them not in ``G`` are ignored).
    terminal : {"attach", "cluster", "separate"}, default "attach"
        ``"attach"``: cluster the other states, then add every terminal state to the
        cluster it is most often entered from (:func:`attach_states`). ``"separate"``:
        cluster the other states; every terminal state is a cluster of its own.
        ``"cluster"``: cluster all states as usual (terminal states are ordinary sinks).
    cluster : callable, default :func:`ogahc_nx.agglomerative_clustering`
        ``cluster(H, **kwargs) -> partition``.
    **kwargs
        Passed to ``cluster`` (``criterion``, ``weights``, ``psi``, ``n_clusters``, ...).

    Returns
    -------
    list of frozenset

    Raises
    ------
    ogahc_nx.errors.ParameterError
        For an unknown ``terminal``, or if every state is terminal.

    Notes
    -----
    With ``n_clusters`` the count applies to the non-terminal states; ``"separate"`` adds
    one cluster per terminal state.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> G = ox.transition_graph([(0, "r", 1), (1, "l", 0), (1, "r", "goal")])
    >>> ox.cluster_with_terminal_states(G, ["goal"], terminal="separate", n_clusters=1)
    [frozenset({0, 1}), frozenset({'goal'})]
    """
    check_arguments("cluster_with_terminal_states", terminal=terminal)
    absorbing = {t for t in terminal_states if t in G}
    if terminal == "cluster" or not absorbing:
        return cluster(G, **kwargs)
    rest = [v for v in G if v not in absorbing]
    if not rest:
        raise ParameterError("every state is terminal: nothing to cluster")
    H = G.subgraph(rest).copy()
    partition = cluster(H, **kwargs)
    if terminal == "separate":
        return [frozenset(c) for c in partition] + [frozenset({t}) for t in canonical_order(absorbing)]
    return attach_states(G, partition, absorbing)


def movement_graph(G, terminal_states):
    """``G`` without the transitions into or out of ``terminal_states`` (``G`` itself if none).

    The boundaries of a partition over this graph are the doors between clusters:
    entering a terminal state is not crossing one. The nodes are all kept.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> from ogahc_nx.absorbing import movement_graph
    >>> G = ox.transition_graph([(0, "r", 1), (1, "r", "goal")])
    >>> sorted(movement_graph(G, {"goal"}).edges), len(movement_graph(G, {"goal"}))
    ([(0, 1)], 3)
    """
    if not terminal_states:
        return G
    moves = G.copy()
    moves.remove_edges_from([(u, v) for u, v in G.edges()
                             if u in terminal_states or v in terminal_states])
    return moves
