r"""The local search behind :func:`ogahc_nx.refine_partition`: moves that lower the k-way N̂cut.

:func:`ncut_term` is the one definition of a cluster's term of the objective.
:class:`EdgeModel` reads the weighted edges of a graph once, as arrays of canonical
ranks in canonical order (so that every sum is independent of insertion order).
:class:`LocalMoves` holds the labels and each cluster's masses and performs the moves:
single states (:meth:`LocalMoves.single_pass`), and the part of a cluster beyond one of
its bridges (:meth:`LocalMoves.bridge_round`).

References
----------
.. [1] J. H. Metzen, "Online Skill Discovery using Graph-based Clustering", EWRL 2012,
   Section 3.2.
.. [2] B. W. Kernighan and S. Lin, "An efficient heuristic procedure for partitioning
   graphs", Bell System Technical Journal 49(2), 291–307 (1970).
"""
from collections import deque

import numpy as np

from ._counts import counts_of
from ._exact_sums import exact_row_sums
from .errors import ParameterError
from .partitions import canonical_order
from .weights import edge_weight_arrays, weighted_edges

__all__ = ["TOLERANCE", "ncut_term", "EdgeModel", "LocalMoves", "partition_from_labels"]


#: A move is taken only if it lowers the objective by more than this (absolute; each
#: term lies in [0, 1], the rounding error of an incremental update is ~1e-16).
TOLERANCE = 1e-12


def ncut_term(cut_out, cut_in, volume):
    r"""One cluster's term of the k-way N̂cut.

    .. math:: \frac{c(A, \bar A) + c(\bar A, A)}{c(A, V) + c(\bar A, A)}

    with :math:`\bar A = V \setminus A`. The one definition of the term; for a partition
    into two clusters A and B the two terms add up to the linkage's
    :math:`\hat N_{cut}(A, B)` (:func:`ogahc_nx.linkage` is its negation). A cluster
    without cut mass has term 0 (self-loops count towards :math:`c(A, V)` only, as in
    :class:`ogahc_nx.Agglomeration`).

    Parameters
    ----------
    cut_out, cut_in : float
        :math:`c(A, V \setminus A)` and :math:`c(V \setminus A, A)`.
    volume : float
        :math:`c(A, V)`, self-loops included.

    Examples
    --------
    >>> from ogahc_nx.refinement import ncut_term
    >>> ncut_term(1.0, 1.0, 3.0)  # (1 + 1) / (3 + 1)
    0.5
    >>> ncut_term(0.0, 0.0, 3.0)
    0.0
    """
    cut = cut_out + cut_in
    if cut <= 0:
        return 0.0
    return cut / (volume + cut_in)  # volume >= cut_out, so the denominator is >= cut > 0


class EdgeModel:
    """The weighted edges of ``G`` as arrays of canonical ranks, sorted by (tail, head)."""

    def __init__(self, G, weights):
        model = counts_of(G) if isinstance(weights, str) else None
        self.leaves = leaves = model.states if model is not None else canonical_order(G)
        self.n = n = len(leaves)
        index = dict(zip(leaves, range(n)))
        if model is not None:  # counted at ingestion: no read-out of G's dicts
            I, J, W = model.weight_arrays(weights)
        elif isinstance(weights, str):
            I, J, W = edge_weight_arrays(G, weights, index)
        else:  # a mapping (validated by weighted_edges)
            edges = list(weighted_edges(G, weights))
            I = np.fromiter((index[u] for u, _, _ in edges), dtype=np.int64, count=len(edges))
            J = np.fromiter((index[v] for _, v, _ in edges), dtype=np.int64, count=len(edges))
            W = np.array([w for _, _, w in edges], dtype=np.float64)
        order = np.lexsort((J, I))  # canonical edge order: sums do not depend on G's order
        I, J, W = I[order], J[order], W[order]
        self.index = index
        self.volume = exact_row_sums(I, W, n)  # c(s, V), self-loop included
        cross = I != J
        self.I, self.J, self.W = I[cross], J[cross], W[cross]

    def labels(self, clusters):
        label = np.empty(self.n, dtype=np.int64)
        index = self.index
        for k, c in enumerate(clusters):
            label[[index[v] for v in c]] = k
        return label

    def cluster_masses(self, label, k):
        """``(c(A, V\\A), c(V\\A, A), c(A, V))`` of every cluster, as lists."""
        li, lj = label[self.I], label[self.J]
        cut = li != lj
        out = np.bincount(li[cut], weights=self.W[cut], minlength=k)
        inn = np.bincount(lj[cut], weights=self.W[cut], minlength=k)
        vol = np.bincount(label, weights=self.volume, minlength=k)
        return out.tolist(), inn.tolist(), vol.tolist()


def _rows(tails, columns, n):
    """Adjacency lists: for each tail, the entries of each array of ``columns`` (edge order)."""
    bounds = np.r_[0, np.cumsum(np.bincount(tails, minlength=n))].tolist()
    out = []
    for col in columns:
        col = col.tolist()
        out.append([col[bounds[i]:bounds[i + 1]] for i in range(n)])
    return out


class LocalMoves:
    r"""The state of the local search: labels, cluster masses, adjacency lists.

    ``nbrs[s]`` are the neighbours of state ``s`` in either direction (canonical
    order), ``w_to[s]`` and ``w_from[s]`` the weights :math:`w(s, u)` and
    :math:`w(u, s)` of each (0.0 where there is no edge). ``out_c``, ``inn_c``, ``vol_c``
    and ``term`` are each cluster's :math:`c(A, V \setminus A)`,
    :math:`c(V \setminus A, A)`, :math:`c(A, V)` and :func:`ncut_term`.
    """

    def __init__(self, model, clusters, structured, predicates):
        self.model = model
        n = model.n
        I, J, W = model.I, model.J, model.W
        # Undirected neighbours with the weights of both directions (a DiGraph has at
        # most one edge each way, so each sum below has one term: exact).
        lo, hi = np.minimum(I, J), np.maximum(I, J)
        pairs, inverse = np.unique(lo * n + hi, return_inverse=True)
        forward = I < J
        w_lohi = np.bincount(inverse, weights=np.where(forward, W, 0.0), minlength=len(pairs))
        w_hilo = np.bincount(inverse, weights=np.where(forward, 0.0, W), minlength=len(pairs))
        a, b = pairs // n, pairs % n
        self.pairs = (a, b, w_lohi, w_hilo)
        tails, heads = np.r_[a, b], np.r_[b, a]
        order = np.lexsort((heads, tails))
        self.nbrs, self.w_to, self.w_from = _rows(
            tails[order], (heads[order], np.r_[w_lohi, w_hilo][order], np.r_[w_hilo, w_lohi][order]), n)
        self.out_total = exact_row_sums(I, W, n).tolist()  # c(s, V \ {s})
        self.in_total = exact_row_sums(J, W, n).tolist()   # c(V \ {s}, s)
        self.volume = model.volume.tolist()
        self.k = len(clusters)
        # Change tracking: clusters get a new version on every move in or out; a state
        # remembers the clock of its last unsuccessful try (-1: never tried).
        self.clock, self.version, self.checked = 0, [0] * self.k, [-1] * n
        self.label_arr = model.labels(clusters)
        self.label = self.label_arr.tolist()
        self.size = [len(c) for c in clusters]
        self.predicates = predicates
        self.members = [set(model.index[v] for v in c) for c in clusters] if predicates else None
        # Per PartitionConstraint: each state's earlier label (None: unconstrained) and,
        # per cluster, how many of its states carry each label.
        self.constraint_labels, self.constraint_counts = [], []
        for c in structured:
            lab = [c.labels.get(v) for v in model.leaves]
            counts = [{} for _ in range(self.k)]
            for s, x in enumerate(lab):
                if x is not None:
                    cnt = counts[self.label[s]]
                    cnt[x] = cnt.get(x, 0) + 1
            for i, cnt in enumerate(counts):
                if len(cnt) > 1:
                    raise ParameterError(
                        f"partition breaks the constraint {c!r}: cluster {i} holds states of "
                        f"{len(cnt)} of its clusters"
                    )
            self.constraint_labels.append(lab)
            self.constraint_counts.append(counts)

    def run(self, max_passes, bridges):
        """Single passes until one moves nothing, then a bridge round; repeat while it moves."""
        passes, settled = 0, False
        while max_passes is None or passes < max_passes:
            passes += 1
            if not settled:
                settled = not self.single_pass()
            elif not bridges or not self.bridge_round():
                break
            else:
                settled = False
        self.label_arr[:] = self.label
        return self.label_arr

    def _recount(self):
        """Each cluster's masses from scratch (no rounding carried over from earlier moves)."""
        label_arr = self.label_arr
        label_arr[:] = self.label
        self.out_c, self.inn_c, self.vol_c = self.model.cluster_masses(label_arr, self.k)
        self.term = list(map(ncut_term, self.out_c, self.inn_c, self.vol_c))
        return label_arr

    def single_pass(self):
        """Try the boundary states in canonical order, and the neighbours of each moved
        state after it (a first-in first-out work list); True if a state moved.

        A state whose last unsuccessful try saw the current masses of its own cluster and
        of its neighbours' clusters is skipped: nothing its move depends on has changed
        (its masses to each cluster, those clusters' masses and members). A pass that
        moves nothing has therefore seen every boundary state fail: a local optimum.
        """
        label_arr = self._recount()
        I, J = self.model.I, self.model.J
        cut = label_arr[I] != label_arr[J]
        boundary = np.zeros(self.model.n, dtype=bool)
        boundary[I[cut]] = True
        boundary[J[cut]] = True
        if self.clock:  # only states whose clusters or neighbours' clusters changed
            ver = np.array(self.version)[label_arr]
            seen = ver.copy()
            np.maximum.at(seen, I, ver[J])
            np.maximum.at(seen, J, ver[I])
            boundary &= np.array(self.checked) < seen
        queue = deque(np.flatnonzero(boundary).tolist())
        queued = boundary.tolist()
        moved = False
        label, nbrs, size, try_move = self.label, self.nbrs, self.size, self._try_move
        version, checked = self.version, self.checked
        popleft, append = queue.popleft, queue.append
        while queue:
            s = popleft()
            queued[s] = False
            a = label[s]
            if size[a] == 1:
                continue
            t = checked[s]
            # Skip a state whose last try saw the current masses of its own and its
            # neighbours' clusters: nothing its move depends on has changed since.
            if t >= version[a] and all(t >= version[label[u]] for u in nbrs[s]):
                continue
            if try_move(s):
                moved = True
                for u in nbrs[s]:
                    if not queued[u]:
                        queued[u] = True
                        append(u)
            else:
                checked[s] = self.clock
        return moved

    def _try_move(self, s):
        """Move ``s`` to the adjacent cluster that lowers the objective most, if admissible."""
        label = self.label
        a = label[s]
        masses = {}  # cluster -> [c(s, B), c(B, s)]
        for u, wt, wf in zip(self.nbrs[s], self.w_to[s], self.w_from[s]):
            m = masses.get(label[u])
            if m is None:
                masses[label[u]] = [wt, wf]
            else:
                m[0] += wt
                m[1] += wf
        if len(masses) == 1 and a in masses:
            return False  # an inner state
        o_a, i_a = masses.pop(a, (0.0, 0.0))
        vol_s, out_s, in_s = self.volume[s], self.out_total[s], self.in_total[s]
        out_c, inn_c, vol_c, term = self.out_c, self.inn_c, self.vol_c, self.term
        # The source cluster without s.
        src = (out_c[a] - (out_s - o_a) + i_a, inn_c[a] - (in_s - i_a) + o_a, vol_c[a] - vol_s)
        gain_a = ncut_term(*src) - term[a]
        candidates = []
        for b, (o_b, i_b) in masses.items():
            dst = (out_c[b] - i_b + (out_s - o_b), inn_c[b] - o_b + (in_s - i_b), vol_c[b] + vol_s)
            delta = gain_a + ncut_term(*dst) - term[b]
            if delta < -TOLERANCE:
                candidates.append((delta, b, dst))
        if not candidates:
            return False
        candidates.sort(key=lambda c: (c[0], c[1]))
        connected = None
        for delta, b, dst in candidates:
            if not self._labels_allow(s, b):
                continue
            if connected is None:
                connected = self._stays_connected(s, a)
                if not connected:
                    return False
            if self.predicates and not self._predicates_allow([s], b):
                continue
            self._relabel(s, a, b)
            self._set_masses(a, src)
            self._set_masses(b, dst)
            return True
        return False

    def _set_masses(self, a, masses):
        """Cluster ``a`` changed: its new masses, and a new version of it."""
        self.out_c[a], self.inn_c[a], self.vol_c[a] = masses
        self.term[a] = ncut_term(*masses)
        self.clock += 1
        self.version[a] = self.clock

    def _labels_allow(self, s, b):
        for lab, counts in zip(self.constraint_labels, self.constraint_counts):
            x = lab[s]
            if x is not None and any(y != x for y in counts[b]):
                return False
        return True

    def _predicates_allow(self, piece, b):
        leaves = self.model.leaves
        p1 = frozenset(leaves[u] for u in self.members[b])
        p2 = frozenset(leaves[s] for s in piece)
        return all(pred(p1, p2) for pred in self.predicates)

    def _stays_connected(self, s, a):
        """Whether the neighbours of ``s`` in cluster ``a`` stay connected without ``s``.

        One breadth-first search per neighbour, inside the cluster, advanced in turns; two
        searches that meet merge. True when one search is left, False when a search runs
        out of states first (its states are a component of the cluster without ``s``).
        """
        label, nbrs = self.label, self.nbrs
        starts = [u for u in nbrs[s] if label[u] == a]
        if len(starts) <= 1:
            return True
        owner = {s: -1}
        parent = list(range(len(starts)))
        queues = []
        for i, u in enumerate(starts):
            owner[u] = i
            queues.append(deque([u]))

        def find(x):
            while parent[x] != x:
                parent[x] = parent[parent[x]]
                x = parent[x]
            return x

        roots = list(range(len(starts)))
        groups = len(starts)
        while True:
            for r in roots:
                if parent[r] != r:
                    continue
                queue = queues[r]
                if not queue:
                    return False
                x = queue.popleft()
                for y in nbrs[x]:
                    if label[y] != a:
                        continue
                    o = owner.get(y)
                    if o is None:
                        owner[y] = find(r)
                        queues[find(r)].append(y)
                        continue
                    if o < 0:
                        continue
                    ro, rr = find(o), find(r)
                    if ro == rr:
                        continue
                    if len(queues[ro]) > len(queues[rr]):
                        ro, rr = rr, ro
                    parent[ro] = rr  # rr absorbs ro's frontier
                    queues[rr].extend(queues[ro])
                    queues[ro] = deque()
                    groups -= 1
                    if groups == 1:
                        return True
            roots = [i for i in roots if parent[i] == i]

    # -- moves of the part of a cluster beyond one of its bridges --------------------------
    def bridge_round(self):
        """Move pieces of clusters cut off by a bridge, at most one per cluster; True if any moved.

        The bridges of every cluster (undirected edges inside it whose removal splits
        it) come from one depth-first search of ``G`` without its cut edges, with
        Tarjan's low points; the masses of each DFS subtree are summed bottom-up, so
        each side of each bridge is evaluated as one move without visiting its states.
        """
        label_arr = self._recount()
        k, n = self.k, self.model.n
        between = self._cluster_pairs(label_arr)
        label, nbrs, w_to, w_from = self.label, self.nbrs, self.w_to, self.w_from
        pre, parent, low, components = _dfs_bridges(nbrs, label, k)
        disc = [0] * n
        for i, v in enumerate(pre):
            disc[v] = i
        size = [1] * n
        vol = list(self.volume)
        cut_out, cut_in = [0.0] * n, [0.0] * n
        ext = [None] * n  # subtree -> {cluster: [c(S, B), c(B, S), neighbour pairs]}
        marks = [[1 if lab[v] is not None else 0 for v in range(n)] for lab in self.constraint_labels]
        candidates = []
        for v in reversed(pre):
            a = label[v]
            e = ext[v]
            for u, wt, wf in zip(nbrs[v], w_to[v], w_from[v]):
                b = label[u]
                if b != a:
                    if e is None:
                        e = ext[v] = {}
                    m = e.get(b)
                    if m is None:
                        e[b] = [wt, wf, 1]
                    else:
                        m[0] += wt
                        m[1] += wf
                        m[2] += 1
                    cut_out[v] += wt
                    cut_in[v] += wf
            p = parent[v]
            if p < 0:
                continue
            if low[v] > disc[p]:  # (p, v) is a bridge of cluster a
                self._bridge_moves(candidates, v, p, a, disc[v], size[v], vol[v], cut_out[v],
                                   cut_in[v], e or {}, [m[v] for m in marks],
                                   components[a] == 1, between[a])
            size[p] += size[v]
            vol[p] += vol[v]
            cut_out[p] += cut_out[v]
            cut_in[p] += cut_in[v]
            for m in marks:
                m[p] += m[v]
            if e:
                ep = ext[p]
                if ep is None or len(ep) < len(e):
                    ext[p], e, ep = e, ep, e
                for b, m in (e or {}).items():
                    mp = ep.get(b)
                    if mp is None:
                        ep[b] = list(m)
                    else:
                        mp[0] += m[0]
                        mp[1] += m[1]
                        mp[2] += m[2]
        if not candidates:
            return False
        candidates.sort(key=lambda c: c[:5])
        dirty, moved, groups = set(), False, None
        for delta, a, pos, side, b, src, dst, touched in candidates:
            if a in dirty or b in dirty:
                continue
            piece = pre[pos:pos + size[pre[pos]]]
            if side:
                if groups is None:  # the clusters at the start of the round
                    order = np.argsort(label_arr, kind="stable")
                    bounds = np.r_[0, np.cumsum(np.bincount(label_arr, minlength=k))].tolist()
                    order = order.tolist()
                    groups = [order[bounds[c]:bounds[c + 1]] for c in range(k)]
                inside = set(piece)
                piece = [s for s in groups[a] if s not in inside]
            if self.predicates and not self._predicates_allow(piece, b):
                continue
            for s in piece:
                self._relabel(s, a, b)
            self._set_masses(a, src)
            self._set_masses(b, dst)
            dirty.update(touched)
            dirty.update((a, b))
            moved = True
        return moved

    def _bridge_moves(self, candidates, v, p, a, pos, size, vol, cut_out, cut_in, ext, marks,
                      connected, between):
        """Append the improving moves of either side of bridge (p, v) of cluster ``a``."""
        i = self.nbrs[v].index(p)
        to_p, from_p = self.w_to[v][i], self.w_from[v][i]  # the bridge's c(v, p), c(p, v)
        out_c, inn_c, vol_c = self.out_c, self.inn_c, self.vol_c
        # A piece P moves out of a; c(P, V \ P), c(V \ P, P), c(P, V) of P and the
        # masses of a without P. Side 0: P is the subtree below v; side 1 (only if a is
        # connected): P is the rest of a, and a keeps the subtree.
        subtree = (cut_out + to_p, cut_in + from_p, vol)
        rest = (out_c[a] - cut_out + from_p, inn_c[a] - cut_in + to_p, vol_c[a] - vol)
        sides = [(0, subtree, rest, ext, marks)]
        if connected:
            others = {}
            for b, m in between.items():
                e = ext.get(b)
                if e is None:
                    others[b] = m
                elif m[2] > e[2]:
                    others[b] = [m[0] - e[0], m[1] - e[1], m[2] - e[2]]
            counts = [sum(c[a].values()) - x for c, x in zip(self.constraint_counts, marks)]
            sides.append((1, rest, subtree, others, counts))
        term = self.term
        for side, (out_s, in_s, vol_s), src, adjacent, labelled in sides:
            gain_a = ncut_term(*src) - term[a]
            for b in sorted(adjacent):
                o_b, i_b, _ = adjacent[b]
                dst = (out_c[b] - i_b + (out_s - o_b), inn_c[b] - o_b + (in_s - i_b),
                       vol_c[b] + vol_s)
                delta = gain_a + ncut_term(*dst) - term[b]
                if delta < -TOLERANCE and self._labels_allow_group(labelled, a, b):
                    candidates.append((delta, a, pos, side, b, src, dst, list(adjacent)))

    def _cluster_pairs(self, label_arr):
        """``between[a][b] = [c(a, b), c(b, a), neighbour pairs between a and b]``."""
        lo, hi, w_lohi, w_hilo = self.pairs
        la, lb = label_arr[lo], label_arr[hi]
        cut = la != lb
        la, lb, x, y = la[cut], lb[cut], w_lohi[cut], w_hilo[cut]
        swap = la > lb  # key each pair of clusters (a, b) with a < b
        la, lb = np.where(swap, lb, la), np.where(swap, la, lb)
        x, y = np.where(swap, y, x), np.where(swap, x, y)
        keys, inverse = np.unique(la * self.k + lb, return_inverse=True)
        ab = np.bincount(inverse, weights=x, minlength=len(keys))
        ba = np.bincount(inverse, weights=y, minlength=len(keys))
        count = np.bincount(inverse, minlength=len(keys))
        between = [{} for _ in range(self.k)]
        for key, x, y, c in zip(keys.tolist(), ab.tolist(), ba.tolist(), count.tolist()):
            a, b = divmod(key, self.k)
            between[a][b] = [x, y, c]
            between[b][a] = [y, x, c]
        return between

    def _labels_allow_group(self, labelled, a, b):
        """A piece of ``a`` with ``labelled[j]`` states labelled by constraint j may join ``b``."""
        for x, counts in zip(labelled, self.constraint_counts):
            if x and any(y not in counts[a] for y in counts[b]):
                return False
        return True

    def _relabel(self, s, a, b):
        self.label[s] = b
        self.size[a] -= 1
        self.size[b] += 1
        for lab, counts in zip(self.constraint_labels, self.constraint_counts):
            x = lab[s]
            if x is not None:
                ca = counts[a]
                ca[x] -= 1
                if not ca[x]:
                    del ca[x]
                counts[b][x] = counts[b].get(x, 0) + 1
        if self.members is not None:
            self.members[a].discard(s)
            self.members[b].add(s)


def _dfs_bridges(nbrs, label, k):
    """Depth-first search of the graph of undirected edges inside clusters.

    Returns ``(preorder, parent, low, components)``: states in preorder (roots in
    canonical order, neighbours in canonical order), each state's DFS parent (-1 for a
    root), Tarjan's low point (the smallest preorder number reachable from the
    subtree by one non-tree edge) and the number of DFS trees (weak components) of
    each cluster. Tree edge (p, v) is a bridge iff ``low[v] > preorder number of p``.
    """
    n = len(nbrs)
    disc, low, parent, pre = [-1] * n, [0] * n, [-1] * n, []
    components = [0] * k
    for r in range(n):
        if disc[r] >= 0:
            continue
        components[label[r]] += 1
        disc[r] = low[r] = len(pre)
        pre.append(r)
        stack = [(r, iter(nbrs[r]))]
        while stack:
            v, it = stack[-1]
            a = label[v]
            for w in it:
                if label[w] != a:
                    continue
                if disc[w] < 0:
                    parent[w] = v
                    disc[w] = low[w] = len(pre)
                    pre.append(w)
                    stack.append((w, iter(nbrs[w])))
                    break
                if w != parent[v] and disc[w] < low[v]:
                    low[v] = disc[w]
            else:
                stack.pop()
                p = parent[v]
                if p >= 0 and low[v] < low[p]:
                    low[p] = low[v]
    return pre, parent, low, components


def partition_from_labels(leaves, label, k):
    """Clusters as frozensets, ordered by their first state in canonical order."""
    groups = [[] for _ in range(k)]
    for s, c in enumerate(label.tolist()):
        groups[c].append(s)
    groups.sort(key=lambda g: g[0])  # states were appended in canonical order
    return [frozenset(leaves[s] for s in g) for g in groups]
