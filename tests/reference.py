"""Obviously-correct references for the fast paths (used by the tests only)."""
from itertools import combinations

import ogahc_nx as ox
from ogahc_nx.partitions import canonical_order


def literal_algorithm_1(G, constraints=(), *, criterion="ncut", weights=None, psi=None, n_clusters=None):
    """Algorithm 1 of the paper, transcribed literally: rescan all pairs after every merge.

    Ties are broken as documented for the fast implementation: by the canonical ranks of
    the two clusters' first nodes.
    """
    def connected(p1, p2):
        return any(G.has_edge(u, v) or G.has_edge(v, u) for u in p1 for v in p2)

    def link(p1, p2):
        return ox.linkage(G, p1, p2, criterion=criterion, weights=weights)

    return _literal_loop(canonical_order(G), connected, link, constraints, psi, n_clusters)


def literal_algorithm_1_on_edges(nodes, edges, constraints=(), *, criterion="ncut", psi=None,
                                 n_clusters=None):
    r"""Algorithm 1 on a list of weighted edges ``(u, v, w)``, repeats allowed, literally.

    The connectivity mass is the sum over the listed edges, each occurrence counted:
    :math:`c(A, B) = \sum_{(u, v, w),\, u \in A,\, v \in B} w` (math.fsum); two
    clusters are connected when a listed edge joins them (whatever its weight).
    """
    import math

    from ogahc_nx.linkages import m_linkage_value, ncut_linkage_value

    def mass(A, B):
        return math.fsum(w for u, v, w in edges if u in A and v in B)

    def connected(p1, p2):
        return any((u in p1 and v in p2) or (u in p2 and v in p1) for u, v, _ in edges)

    everything = frozenset(nodes)

    def link(p1, p2):
        if criterion == "m":
            return m_linkage_value(len(p1), len(p2), mass(p1, p2), mass(p2, p1))
        return ncut_linkage_value(mass(p1, p2), mass(p2, p1), mass(p1, everything),
                                  mass(p2, everything))

    return _literal_loop(canonical_order(set(nodes)), connected, link, constraints, psi, n_clusters)


def _literal_loop(order, connected, link, constraints, psi, n_clusters):
    rank = {v: i for i, v in enumerate(order)}
    P = [frozenset([v]) for v in order]
    C = list(constraints) + [connected]
    while True:
        if n_clusters is not None and len(P) <= n_clusters:
            break
        M = [(p1, p2) for p1, p2 in combinations(P, 2) if all(c(p1, p2) for c in C)]
        if not M:
            break

        def key(pair):
            k1, k2 = sorted(min(rank[v] for v in p) for p in pair)
            return (link(pair[0], pair[1]), k1, k2)

        best = min(M, key=key)
        if psi is not None and key(best)[0] > psi:
            break
        P = [p for p in P if p not in best] + [best[0] | best[1]]
    return sorted(P, key=lambda p: min(rank[v] for v in p))


def random_transitions(rng, n_states, n_actions=3, n_transitions=None, p_jump=0.15):
    """A random walk on a ring of states with random local jumps and random actions."""
    if n_transitions is None:
        n_transitions = 6 * n_states
    out = []
    s = 0
    for _ in range(n_transitions):
        a = int(rng.integers(n_actions))
        if rng.random() < p_jump:
            t = int(rng.integers(n_states))
        else:
            t = int((s + rng.integers(-2, 3)) % n_states)
        out.append((s, a, t))
        s = t if rng.random() > 0.05 else int(rng.integers(n_states))
    return out


def grid_rooms(width=5, height=5, n_rooms=2, repeats=2):
    """Deterministic transitions of side-by-side square rooms joined by one-cell doors.

    Returns (transitions, rooms, doors) with states (x, y), every action of every cell
    tried ``repeats`` times.
    """
    cells = set()
    for r in range(n_rooms):
        for x in range(width):
            for y in range(height):
                cells.add((r * (width + 1) + x, y))
    doors = {(r * (width + 1) - 1, height // 2) for r in range(1, n_rooms)}
    cells |= doors
    moves = [(1, 0), (-1, 0), (0, 1), (0, -1)]
    transitions = []
    for s in sorted(cells):
        for a in moves:
            t = (s[0] + a[0], s[1] + a[1])
            t = t if t in cells else s
            transitions += [(s, a, t)] * repeats
    rooms = [frozenset(c for c in cells if r * (width + 1) <= c[0] < r * (width + 1) + width)
             for r in range(n_rooms)]
    return transitions, rooms, doors


GRID_MOVES = [(-1, 0), (1, 0), (0, -1), (0, 1)]


def grid_world(cells):
    """Transition graph of deterministic four-neighbour moves on ``cells``; a move into a
    wall stays put. Actions are indices into :data:`GRID_MOVES`."""
    cells = set(cells)
    moves = []
    for r, c in sorted(cells):
        for a, (dr, dc) in enumerate(GRID_MOVES):
            nxt = (r + dr, c + dc)
            moves.append(((r, c), a, nxt if nxt in cells else (r, c)))
    return ox.transition_graph(moves)


def literal_neighbors(G, s, k, metric):
    """The k nearest other states of s, found the slow obvious way.

    ``"hops"``: breadth-first distance in the undirected graph (networkx), ``"euclidean"``:
    distance between coordinate tuples; ties by canonical rank. Only states at finite
    distance count.
    """
    import math

    import networkx as nx

    rank = {v: i for i, v in enumerate(canonical_order(G))}
    if metric == "hops":
        dist = nx.single_source_shortest_path_length(G.to_undirected(as_view=True), s)
    else:
        dist = {t: math.dist(s if isinstance(s, tuple) else (s,), t if isinstance(t, tuple) else (t,))
                for t in G}
    others = sorted((d, rank[t], t) for t, d in dist.items() if t != s)
    return [t for _, _, t in others[:k]]


def literal_smooth(G, rho, *, metric="hops", actions=None):
    """SMOOTH(G, ρ) of Section 3.4, transcribed: a new graph with the smoothed counts.

    For every (s, a) with N(s, a) < ρ, each of the k = max(5, ⌈ρ⌉) nearest neighbours s'
    of s gets N(s, a, s') += (ρ − N(s, a)) / k and N(s, a) becomes ρ. When fewer than k
    neighbours exist, the deficit is shared among those found (the documented choice).
    """
    import math

    import networkx as nx

    actions = sorted(G.graph["actions"] if actions is None else actions)
    k = max(5, math.ceil(rho))
    H = nx.DiGraph()
    for s in G:
        H.add_node(s, action_counts=dict(G.nodes[s]["action_counts"]))
    for u, v, d in G.edges(data=True):
        H.add_edge(u, v, action_counts=dict(d["action_counts"]))
    if rho == 0:
        return H
    for s in canonical_order(G):
        n_s = G.nodes[s]["action_counts"]
        low = [a for a in actions if n_s.get(a, 0) < rho]
        near = literal_neighbors(G, s, k, metric) if low else []
        if not near:
            continue
        for a in low:
            share = (rho - n_s.get(a, 0)) / len(near)
            for t in near:
                if not H.has_edge(s, t):
                    H.add_edge(s, t, action_counts={})
                counts = H.edges[s, t]["action_counts"]
                counts[a] = counts.get(a, 0) + share
            H.nodes[s]["action_counts"][a] = rho
    return H


def literal_algorithm_2(chunks, *, psi, rho, metric="hops", actions=None, weights=None):
    """Algorithm 2 of the paper, update by update, with its growing constraint set.

    After every chunk of transitions: G += chunk; G' = SMOOTH(G, ρ); P = Algorithm 1 on
    G' under all constraints so far; then for every pair (pA, pB) of P the constraint
    "(p1 ∪ p2) ∩ pA = ∅ ∨ (p1 ∪ p2) ∩ pB = ∅" joins C. Returns the partitions.
    """
    import networkx as nx

    G = nx.DiGraph(actions=set(actions or ()))
    constraints, partitions = [], []
    for chunk in chunks:
        ox.add_transitions(G, chunk)
        P = literal_algorithm_1(literal_smooth(G, rho, metric=metric, actions=actions), constraints,
                                weights=weights, psi=psi)
        constraints += [
            (lambda p1, p2, A=A, B=B: not ((p1 | p2) & A) or not ((p1 | p2) & B))
            for i, A in enumerate(P) for B in P[i + 1:]
        ]
        partitions.append(P)
    return partitions


def literal_door_ratios(G, agg, *, weights=None, criterion="ncut", min_size=3):
    """The door ratio of every level of ``agg``'s merges, from the direct formulas.

    Transcribes ``ogahc_nx.stopping``'s definition: for each cluster X of a level that is
    not a whole top-level cluster R, door = N̂cut(X, R \\ X) with masses between X and
    R \\ X only, room = N̂cut of the merge that made X (children A, B), ratio =
    min(1, door / room) (1 for clusters under ``min_size`` states); the level's value is
    the mean weighted by c(X, V), 1 where no top-level cluster is split.
    """
    from ogahc_nx.linkages import ncut_linkage_value

    w = ox.edge_weights(G, weights or ("uniform" if criterion == "m" else "off_policy"))

    def c(A, B):
        return sum(wt for (u, v), wt in w.items() if u in A and v in B and u != v)

    def vol(A):
        return sum(wt for (u, v), wt in w.items() if u in A)

    merges = agg.merges
    roots = agg.partition_at(len(merges))
    children = {m.new: (agg.members(m.first), agg.members(m.second)) for m in merges}
    made_by = {agg.members(m.new): m.new for m in merges}
    scores = []
    for t in range(len(merges) + 1):
        num = den = 0.0
        for X in agg.partition_at(t):
            R = next(r for r in roots if X <= r)
            if X == R:
                continue
            rest = R - X
            door = -ncut_linkage_value(c(X, rest), c(rest, X), vol(X), vol(rest))
            ratio = 1.0
            if len(X) >= min_size:
                A, B = children[made_by[X]]
                room = -ncut_linkage_value(c(A, B), c(B, A), vol(A), vol(B))
                if room > 0:
                    ratio = min(1.0, door / room)
            num += vol(X) * ratio
            den += vol(X)
        scores.append(min(max(num / den, 0.0), 1.0) if den > 0 else 1.0)
    return scores


def random_weighted_edges(rng, n, *, dyadic=True):
    """A random list of weighted edges ``(u, v, w)`` on nodes ``0 .. n-1`` with repeats.

    About a third of the entries repeat an earlier ``(u, v)`` with another weight;
    self-loops and zero weights occur. ``dyadic``: weights are multiples of 1/4 (every
    sum exact, so exact ties stay ties whatever the order of summation); otherwise
    exponential reals.
    """
    edges = []
    for _ in range(int(rng.integers(1, 4 * n))):
        if edges and rng.random() < 0.35:
            u, v, _ = edges[int(rng.integers(len(edges)))]
        else:
            u, v = int(rng.integers(n)), int(rng.integers(n))
        w = int(rng.integers(0, 9)) / 4 if dyadic else float(rng.exponential())
        edges.append((u, v, w))
    return edges
