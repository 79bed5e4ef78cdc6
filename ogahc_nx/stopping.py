r"""Where to stop Algorithm 1 without a threshold: the door-ratio rule (``psi="auto"``).

A fixed ψ does not carry over between graphs: the linkage of a merge depends on the
volumes of the clusters, so the paper's ψ = -0.075 (tuned on 20 × 20 cluster grids)
merges every small graph into one cluster and splits large open rooms into pieces. The
rule here compares quantities of the same graph instead, so it does not depend on the
graph's size: *a door is much thinner than the rooms it separates*.

For each cluster X of a level of the dendrogram (the partition after the first t merges):

* its **door** is the N̂cut of X against the rest of its top-level cluster R
  (the final cluster of Algorithm 1 that contains X: a connected component, or a
  cluster that constraints keep apart),
  :math:`\hat N_{cut}(X, R \setminus X)`, computed from the masses between X and
  :math:`R \setminus X` (edges to other top-level clusters are no part of a door inside R);
* its **room** is the N̂cut of the merge that created X, :math:`\hat N_{cut}(X_1, X_2)`:
  the thinnest seam the agglomeration found inside X (its last and weakest merge);
* its **door ratio** is :math:`\min(1, \hat N_{cut}(X, R \setminus X) / \hat N_{cut}(X_1, X_2))`.
  Clusters of fewer than ``min_size`` states have no room to judge and count as 1.

A level's door ratio is the volume-weighted mean over its clusters that split a top-level
cluster (top-level clusters left whole do not count). Measured on graphs with a known
answer (``benchmarks/bench_quality.py``): 0.04-0.35 at the rooms of room mazes, cluster
grids, rings of cliques and Towers of Hanoi, 0.41-0.43 for planted partitions; 0.69 at the
best level of an open grid of any size, 0.8-0.9 for long random walks over a torus. Each
top-level cluster takes the level of its own sub-hierarchy with the least door ratio if
that is below ``threshold`` (:data:`DOOR_RATIO_THRESHOLD`), and otherwise stays whole: no
door, one cluster. The clusters of a cut are then examined in the same way, as top-level
clusters of their own sub-hierarchies, with the stricter :data:`NESTED_THRESHOLD`, so a
hierarchy of clear doors (rooms in wings, Hanoi's levels) is cut at its finest level;
:attr:`StopChoice.depth` says how many levels were found.

The rule is scale-free but not sample-size-free: a short random walk that covers a third
of an open room leaves a trail with real narrow places in the *sample*, and the rule
finds them; more data is the remedy (offline smoothing with ``rho`` did not help
reliably, measured in ``docs/quality.md``).

All masses come from the agglomeration's own weights, so the rule serves both linkage
criteria; for N̂cut the room of a merge is minus its linkage value, bit for bit. The cost
is one pass over the merges after the full hierarchy has been built (O(n)).

References
----------
.. [1] J. H. Metzen, "Online Skill Discovery using Graph-based Clustering", EWRL 2012,
   Sections 3.2-3.3 (N̂cut, Algorithm 1).
.. [2] Ö. Şimşek, A. P. Wolfe, A. G. Barto, "Identifying useful subgoals in reinforcement
   learning by local graph partitioning", ICML 2005 (N̂cut).
"""
import math
from dataclasses import dataclass, field

import numpy as np

from .linkages import ncut_linkage_values
from .merge_tree import roots

__all__ = ["AUTO", "DOOR_RATIO_THRESHOLD", "NESTED_THRESHOLD", "StopChoice", "choose_stop",
           "door_ratio_profile", "degeneracy", "alternatives"]

#: The value of ``psi`` that asks for the automatic stop.
AUTO = "auto"

#: A level whose door ratio is below this has doors. Measured (benchmarks/bench_quality.py
#: and the paper's 20 cluster-grid MDPs): rooms, cluster grids, cliques and Hanoi score
#: 0.04-0.35, planted partitions 0.41-0.43; open grids 0.69 at any size, long random walks
#: on a torus 0.8-0.9, and walks that cover a third of it 0.5-0.6.
DOOR_RATIO_THRESHOLD = 0.45

#: A cluster that was itself cut out by doors is cut again only below this door ratio: its
#: sample is a part of the data, and an under-explored room is a thin trail with narrow
#: places of its own (measured: the clusters inside the paper's cluster-grid regions and
#: the rooms of mazes score 0.5-0.8; the sparsely visited fourth room of MiniGrid's four
#: rooms 0.41; nested doors of the paper's MDPs 0.30).
NESTED_THRESHOLD = 0.4

#: Clusters with fewer states have no room inside them to compare a door with.
MIN_ROOM_SIZE = 3


@dataclass(frozen=True)
class LevelProfile:
    """The door ratio of every level of a dendrogram, and the ψ that reaches it.

    Level t is the partition after the first t merges; arrays are indexed by t
    (``0 .. n_merges``).

    Attributes
    ----------
    n_clusters : ndarray of int
        Clusters at each level.
    door_ratio : ndarray of float
        The level's door ratio (1.0 where no top-level cluster is split: the last level).
    psi_low, psi_high : ndarray of float
        Every ψ with ``psi_low[t] <= psi < psi_high[t]`` stops Algorithm 1 after exactly t
        merges; the level cannot be reached with a threshold where
        ``psi_low[t] >= psi_high[t]`` (the merges before it were not in increasing order),
        only with ``n_clusters``.
    """

    n_clusters: np.ndarray
    door_ratio: np.ndarray
    psi_low: np.ndarray
    psi_high: np.ndarray

    def reachable_by_psi(self, t):
        """Whether some ψ stops Algorithm 1 at level ``t``."""
        return bool(self.psi_low[t] < self.psi_high[t])

    def psi_for(self, t):
        """A short ψ that stops at level ``t`` (near the middle of its range), or None.

        The fewest significant digits that still fall in ``[psi_low, psi_high)``, so that
        the ψ a user types gives exactly this level.
        """
        if not self.reachable_by_psi(t):
            return None
        lo, hi = float(self.psi_low[t]), float(self.psi_high[t])
        if math.isinf(lo) and math.isinf(hi):
            return 0.0
        if math.isinf(lo):
            target = hi - max(1.0, abs(hi)) * 0.01
        elif math.isinf(hi):
            target = lo + max(1.0, abs(lo)) * 0.01
        else:
            target = (lo + hi) / 2
        for digits in range(3, 18):
            x = float(f"{target:.{digits}g}")
            if lo <= x < hi:
                return x
        return target


@dataclass(frozen=True)
class StopChoice:
    """The stop that ``psi="auto"`` chose, and why.

    Attributes
    ----------
    rule : str
        ``"door-ratio"``.
    n_clusters : int
        Clusters of the chosen cut.
    door_ratio : float
        The chosen cut's door ratio, over the top-level clusters it splits (1.0 when no
        level has doors).
    threshold : float
        Levels below it have doors.
    found : bool
        Whether a level with doors was found (else the top-level clusters are kept).
    psi_range : tuple of float or None
        ``(low, high)``: every ψ in ``[low, high)`` gives the same partition; None when
        no ψ does.
    n_merges : int or None
        When the cut is a level of the whole hierarchy (the partition after the first
        ``n_merges`` merges, which ``n_clusters=`` reproduces), that level; None when the
        top-level clusters are cut at different levels.
    depth : int
        How many levels of doors were found: a cluster of a cut that has doors inside it
        itself is cut again, so hierarchical structure is cut at its finest level.
    kept : ndarray of bool
        Which merges the cut keeps.
    profile : LevelProfile
        Every level's door ratio (for :func:`ogahc_nx.draw.draw_profile`).
    """

    rule: str
    n_clusters: int
    door_ratio: float
    threshold: float
    found: bool
    psi_range: tuple = None
    n_merges: int = None
    depth: int = 0
    kept: np.ndarray = field(default=None, repr=False, compare=False)
    profile: LevelProfile = field(default=None, repr=False, compare=False)

    def candidates(self, limit=5):
        """The levels with the least door ratio, one per number of clusters, best first.

        Returns
        -------
        list of dict
            ``n_clusters``, ``door_ratio``, ``psi_range`` and ``psi`` (a ψ in that range,
            :meth:`LevelProfile.psi_for`); both None if no ψ reaches the level.
        """
        p = self.profile
        order = np.lexsort((-np.arange(len(p.door_ratio)), p.door_ratio))
        out, seen = [], set()
        for t in order.tolist():
            k = int(p.n_clusters[t])
            if k in seen or p.door_ratio[t] >= 1.0:
                continue
            seen.add(k)
            rng = ((float(p.psi_low[t]), float(p.psi_high[t]))
                   if p.reachable_by_psi(t) else None)
            out.append({"n_clusters": k, "door_ratio": float(p.door_ratio[t]), "psi_range": rng,
                        "psi": p.psi_for(t)})
            if len(out) == limit:
                break
        return out

    def to_dict(self, *, limit=10):
        """A JSON-able summary: the rule, the chosen level and the best candidate levels."""
        return {
            "rule": self.rule,
            "n_clusters": self.n_clusters,
            "n_merges": self.n_merges,
            "door_ratio": _finite(self.door_ratio),
            "threshold": self.threshold,
            "found": self.found,
            "depth": self.depth,
            "psi_range": None if self.psi_range is None else [_finite(x) for x in self.psi_range],
            "candidates": [
                {**c, "psi_range": None if c["psi_range"] is None
                 else [_finite(x) for x in c["psi_range"]]}
                for c in self.candidates(limit)
            ],
        }

    def describe(self):
        """One line for the console: what the automatic stop chose, and why."""
        if self.found:
            same = ""
            if self.psi_range is not None:
                lo, hi = self.psi_range
                same = (f"; psi {lo:.3g} to {hi:.3g} gives the same"
                        if math.isfinite(lo) and math.isfinite(hi) else "")
            return (f"auto: {self.n_clusters} clusters, where the doors between them are "
                    f"{self.door_ratio:.2f} times as thin as the cuts inside (threshold "
                    f"{self.threshold:g}{same})")
        return (f"auto: no door (best level: {_best(self)}, threshold {self.threshold:g}), "
                f"one cluster per connected part")


def _best(choice):
    c = choice.candidates(1)
    return "none" if not c else f"{c[0]['door_ratio']:.2f} at {c[0]['n_clusters']} clusters"


def _finite(x):
    """JSON has no inf: ±inf become None."""
    x = float(x)
    return None if math.isinf(x) or math.isnan(x) else x


class _Tree:
    """The dendrogram of an agglomeration's merges, as arrays (node ids as in SciPy)."""

    def __init__(self, agg):
        self.n = n = agg.n
        self.first, self.second, self.linkage, merged_size = agg._merge_arrays()
        self.T = T = len(self.first)
        self.I, self.J, self.W, volume = agg._edges  # edges between distinct states
        self.mass = agg.merge_masses()
        self.size = np.ones(n + T, dtype=np.int64)
        self.size[n:] = merged_size
        self.parent = np.arange(n + T)
        self.parent[self.first] = self.parent[self.second] = np.arange(n, n + T)
        v = volume.tolist() + [0.0] * T  # c(X, V), bottom-up
        for x, a, b in zip(range(n, n + T), self.first.tolist(), self.second.tolist()):
            v[x] = v[a] + v[b]
        self.vol = np.array(v)
        self.seam = -ncut_linkage_values(self.mass[:, 0], self.mass[:, 1],
                                          self.vol[self.first], self.vol[self.second])

    def tops(self, universe):
        """Each node's nearest ancestor-or-self in the boolean mask ``universe`` (or -1)."""
        p = self.parent.copy()
        p[universe] = np.flatnonzero(universe)
        top = roots(p)
        return np.where(universe[top], top, -1)

    def ratios(self, top, min_size):
        """Door ratio of every node inside a universe R = ``top[node]`` (module notes)."""
        n, T = self.n, self.T
        I, J, W = self.I, self.J, self.W
        inside = (top[I] == top[J]) & (top[I] >= 0)
        # out = c(X, R \ X), inn = c(R \ X, X), bottom-up; edges leaving R (to other
        # top-level clusters, kept apart by constraints) are no part of a door inside R.
        o = np.bincount(I[inside], weights=W[inside], minlength=n).tolist() + [0.0] * T
        i_ = np.bincount(J[inside], weights=W[inside], minlength=n).tolist() + [0.0] * T
        across = self.mass.sum(axis=1).tolist() if T else []
        for x, a, b, c in zip(range(n, n + T), self.first.tolist(), self.second.tolist(), across):
            o[x] = max(o[a] + o[b] - c, 0.0)
            i_[x] = max(i_[a] + i_[b] - c, 0.0)
        vol = self.vol
        door = -ncut_linkage_values(np.array(o), np.array(i_), vol, vol[top] - vol)
        room = np.full(n + T, np.inf)
        room[n:] = self.seam
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where((self.size >= min_size) & (room > 0) & (top >= 0),
                            np.minimum(door / room, 1.0), 1.0)

    def deltas(self, top, ratio):
        """How undoing merge t changes the weighted sum of ratios and the volume.

        Undoing merge t replaces node n + t by its two children; a node that is its own
        universe does not count (a universe left whole is not scored).
        """
        n, T, vol = self.n, self.T, self.vol
        f, s, node = self.first, self.second, np.arange(n, n + T)
        inner = top[node] != node
        d_weighted = (vol[f] * ratio[f] + vol[s] * ratio[s]
                      - np.where(inner, vol[node] * ratio[node], 0.0))
        d_total = vol[f] + vol[s] - np.where(inner, vol[node], 0.0)
        return d_weighted, d_total


def _mean(weighted, total):
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(total > 0, np.clip(weighted / total, 0.0, 1.0), 1.0)


def door_ratio_profile(agg, *, min_size=MIN_ROOM_SIZE):
    """The door ratio of every level of an agglomeration's merges (see the module notes).

    Parameters
    ----------
    agg : ogahc_nx.Agglomeration
        An agglomeration after a run; every level of its merges so far is scored (run it
        to the end, ``agg.run()``, to score the whole hierarchy).
    min_size : int, default 3
        Clusters with fewer states count as door ratio 1.

    Returns
    -------
    LevelProfile

    Examples
    --------
    Two rooms of three states joined by a door: the level of two clusters has the least
    door ratio (the door's N̂cut is about a third of the rooms' seams).

    >>> import ogahc_nx as ox
    >>> from ogahc_nx.stopping import door_ratio_profile
    >>> rooms = [(0, 1, 2), (3, 4, 5)]
    >>> moves = [(u, v, v) for r in rooms for u in r for v in r if u != v]
    >>> agg = ox.Agglomeration(ox.transition_graph(moves + [(2, 3, 3), (3, 2, 2)]))
    >>> _ = agg.run()
    >>> p = door_ratio_profile(agg)
    >>> [(int(k), round(float(r), 3)) for k, r in zip(p.n_clusters, p.door_ratio)]
    [(6, 1.0), (5, 1.0), (4, 0.67), (3, 0.67), (2, 0.341), (1, 1.0)]
    """
    tree = _Tree(agg)
    universe = tree.parent == np.arange(tree.n + tree.T)  # the top-level clusters
    top = tree.tops(universe)
    return _profile(tree, *tree.deltas(top, tree.ratios(top, min_size)))


def _profile(tree, d_weighted, d_total):
    """The :class:`LevelProfile` of the top-level deltas of :meth:`_Tree.deltas`."""
    n, T, linkage = tree.n, tree.T, tree.linkage
    # Levels from the top down: level t has the merges t, t + 1, ... undone.
    weighted = np.append(np.cumsum(d_weighted[::-1])[::-1], 0.0)
    total = np.append(np.cumsum(d_total[::-1])[::-1], 0.0)
    score = _mean(weighted, total)
    # ψ ranges: stop after t merges iff max(linkage[:t]) <= psi < linkage[t].
    low = np.full(T + 1, -np.inf)
    if T:
        low[1:] = np.maximum.accumulate(linkage)
    high = np.append(linkage, np.inf)
    return LevelProfile(n_clusters=n - np.arange(T + 1), door_ratio=score, psi_low=low,
                        psi_high=high)


def choose_stop(agg, *, threshold=DOOR_RATIO_THRESHOLD, nested_threshold=NESTED_THRESHOLD,
                min_size=MIN_ROOM_SIZE):
    """Choose where to cut an agglomeration's hierarchy by the door-ratio rule.

    Each top-level cluster (the clusters Algorithm 1 ends with when it runs to the end:
    the connected components, or clusters that constraints keep apart) is cut at its own
    level: the level of its sub-hierarchy with the least door ratio, if that is below
    ``threshold``; otherwise it stays whole. With one top-level cluster (a connected
    graph without constraints) this is the level of the whole hierarchy with the least
    door ratio.

    Parameters
    ----------
    agg : ogahc_nx.Agglomeration
        An agglomeration run to the end (``agg.run()``: the whole hierarchy).
    threshold : float, default :data:`DOOR_RATIO_THRESHOLD`
        A level of a top-level cluster has doors if its door ratio is below this.
    nested_threshold : float, default :data:`NESTED_THRESHOLD`
        The same for a cluster that a cut with doors has made (a hierarchy of doors).
    min_size : int, default 3
        Smallest cluster whose room is judged.

    Returns
    -------
    StopChoice

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> from ogahc_nx.stopping import choose_stop
    >>> rooms = [(0, 1, 2), (3, 4, 5)]
    >>> moves = [(u, v, v) for r in rooms for u in r for v in r if u != v]
    >>> agg = ox.Agglomeration(ox.transition_graph(moves + [(2, 3, 3), (3, 2, 2)]))
    >>> _ = agg.run()
    >>> choice = choose_stop(agg)
    >>> choice.n_clusters, round(choice.door_ratio, 2), choice.found
    (2, 0.34, True)
    """
    tree = _Tree(agg)
    n, T = tree.n, tree.T
    undone = np.zeros(T, dtype=bool)
    universe = tree.parent == np.arange(n + T)  # the top-level clusters
    weighted = total = 0.0
    depth = 0
    top = tree.tops(universe)
    deltas = tree.deltas(top, tree.ratios(top, min_size))
    profile = _profile(tree, *deltas)
    while universe[n:].any():
        if depth:
            top = tree.tops(universe)
            deltas = tree.deltas(top, tree.ratios(top, min_size))
        d_weighted, d_total = deltas
        cut, w, t = _cut_universes(top[n:], d_weighted, d_total,
                                   threshold if depth == 0 else nested_threshold)
        if not cut.any():
            break
        depth += 1
        weighted, total = weighted + w, total + t
        undone |= cut
        # the clusters of this cut become the universes of the next round
        node = np.arange(n, n + T)
        children = np.concatenate([tree.first[cut], tree.second[cut]])
        universe = np.zeros(n + T, dtype=bool)
        universe[children] = True
        universe[node[undone]] = False
        universe[:n] = False  # a state alone has nothing to split
    found = bool(undone.any())
    kept = ~undone
    k = int(kept.sum())
    n_clusters = n - k
    # the same partition as a prefix of the merges (a level), if it is one
    prefix = bool(kept[:k].all())
    rng = ((float(profile.psi_low[k]), float(profile.psi_high[k]))
           if prefix and profile.reachable_by_psi(k) else None)
    ratio = float(_mean(np.array([weighted]), np.array([total]))[0]) if found else 1.0
    return StopChoice(rule="door-ratio", n_clusters=n_clusters, door_ratio=ratio,
                      threshold=float(threshold), found=found, psi_range=rng,
                      n_merges=k if prefix else None, depth=depth, kept=kept, profile=profile)


def _cut_universes(root, d_weighted, d_total, threshold):
    """Per universe, the prefix of its merges (latest first) to undo, if any scores low.

    ``root[t]``: the universe of merge t (-1: above every universe). Returns the merges
    to undo, and the weighted sum and volume of the cuts taken.
    """
    T = len(root)
    cut = np.zeros(T, dtype=bool)
    ids = np.flatnonzero(root >= 0)
    if not len(ids):
        return cut, 0.0, 0.0
    order = ids[np.lexsort((-ids, root[ids]))]  # grouped by universe, latest merge first
    r = root[order]
    new_group = np.r_[True, r[1:] != r[:-1]]
    starts = np.flatnonzero(new_group)
    group = np.cumsum(new_group) - 1
    cw, ct = np.cumsum(d_weighted[order]), np.cumsum(d_total[order])
    bw = np.r_[0.0, cw][starts][group]  # the sums before each group
    bt = np.r_[0.0, ct][starts][group]
    score = _mean(cw - bw, ct - bt)  # score[p]: the universe's merges up to p undone
    # each group's least score; among equals the fewest undone (the earliest p)
    best = np.lexsort((np.arange(len(order)), score, group))
    firsts = best[np.r_[True, group[best][1:] != group[best][:-1]]]
    weighted = total = 0.0
    for p in firsts.tolist():
        if score[p] < threshold:
            cut[order[starts[group[p]]:p + 1]] = True
            weighted += cw[p] - bw[p]
            total += ct[p] - bt[p]
    return cut, weighted, total


def degeneracy(partition, *, crumb_share=0.9):
    """Whether a partition looks degenerate, and how: None, or a short description.

    Degenerate are one cluster (of more than 3 states), all singletons (more than 3), and
    one giant cluster with crumbs: a cluster with at least ``crumb_share`` of the states
    while the others are tiny (each under 5 % of the states).

    Examples
    --------
    >>> from ogahc_nx.stopping import degeneracy
    >>> degeneracy([set(range(10))])
    'one cluster'
    >>> degeneracy([{i} for i in range(10)])
    'every state alone'
    >>> degeneracy([set(range(95)), {95, 96}, {97}, {98}, {99}])
    'one cluster of 95 % of the states, and 4 crumbs'
    >>> degeneracy([set(range(5)), set(range(5, 10))]) is None
    True
    """
    sizes = sorted((len(c) for c in partition), reverse=True)
    n = sum(sizes)
    if n <= 3:
        return None
    if len(sizes) == 1:
        return "one cluster"
    if sizes[0] == 1:
        return "every state alone"
    if sizes[0] >= crumb_share * n and all(s < 0.05 * n for s in sizes[1:]):
        return (f"one cluster of {100 * sizes[0] / n:.0f} % of the states, and "
                f"{len(sizes) - 1} crumb{'s' if len(sizes) > 2 else ''}")
    return None


def alternatives(choice, current, *, limit=3):
    """The levels where the partition would change most, as short phrases.

    ``choice``: the :func:`choose_stop` of the full hierarchy; ``current``: the number of
    clusters of the result. Levels whose door ratio shows doors come first.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> from ogahc_nx.stopping import alternatives, choose_stop
    >>> rooms = [(0, 1, 2), (3, 4, 5)]
    >>> moves = [(u, v, v) for r in rooms for u in r for v in r if u != v]
    >>> agg = ox.Agglomeration(ox.transition_graph(moves + [(2, 3, 3), (3, 2, 2)]))
    >>> _ = agg.run()
    >>> alternatives(choose_stop(agg), 1)[0]
    'psi from -1.33 to -0.5 gives 2 clusters (door ratio 0.34; --psi -0.917)'
    """
    out = []
    for c in choice.candidates(limit + 1):
        if c["n_clusters"] == current:
            continue
        k = c["n_clusters"]
        if c["psi_range"] is None or not all(map(math.isfinite, c["psi_range"])):
            where, option = f"n_clusters={k}", f"--n-clusters {k}"
        else:
            lo, hi = c["psi_range"]
            where, option = f"psi from {lo:.3g} to {hi:.3g}", f"--psi {c['psi']:g}"
        out.append(f"{where} gives {k} clusters (door ratio {c['door_ratio']:.2f}; {option})")
    return out[:limit]
