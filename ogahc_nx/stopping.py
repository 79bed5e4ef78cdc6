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
answer (``benchmarks/bench_quality.py``): about 0.05-0.2 at the rooms of room mazes and
cluster grids, 0.6-1 at any level of an open grid or of a random walk over a featureless
state space, whatever the size. The rule takes the level with the least door ratio if it
is below ``threshold`` (:data:`DOOR_RATIO_THRESHOLD`); otherwise there is no door, and it
keeps the top-level clusters (one cluster per connected component).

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

from .agglomerative import _roots
from .linkages import ncut_linkage_values

__all__ = ["AUTO", "DOOR_RATIO_THRESHOLD", "StopChoice", "choose_stop", "door_ratio_profile"]

#: The value of ``psi`` that asks for the automatic stop.
AUTO = "auto"

#: A level whose door ratio is below this has doors (measured: rooms and cluster grids
#: score 0.05-0.2, open grids and featureless random walks 0.6-1; see the module notes).
DOOR_RATIO_THRESHOLD = 0.4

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
        """A ψ that stops at level ``t`` (the middle of its range), or None."""
        if not self.reachable_by_psi(t):
            return None
        lo, hi = self.psi_low[t], self.psi_high[t]
        if math.isinf(lo) and math.isinf(hi):
            return 0.0
        if math.isinf(lo):
            return float(hi - max(1.0, abs(hi)) * 0.01)
        if math.isinf(hi):
            return float(lo)
        return float((lo + hi) / 2)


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
    kept: np.ndarray = field(default=None, repr=False, compare=False)
    profile: LevelProfile = field(default=None, repr=False, compare=False)

    def candidates(self, limit=5):
        """The levels with the least door ratio, one per number of clusters, best first.

        Returns
        -------
        list of dict
            ``n_clusters``, ``door_ratio`` and ``psi_range`` (None if no ψ reaches it).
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
            out.append({"n_clusters": k, "door_ratio": float(p.door_ratio[t]), "psi_range": rng})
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
            "psi_range": None if self.psi_range is None else [_finite(x) for x in self.psi_range],
            "candidates": [
                {**c, "psi_range": None if c["psi_range"] is None
                 else [_finite(x) for x in c["psi_range"]]}
                for c in self.candidates(limit)
            ],
        }

    def describe(self):
        """One line for the console."""
        if self.found:
            return (f"stop: auto (door ratio) chose {self.n_clusters} clusters: their doors are "
                    f"{self.door_ratio:.2f} times as thin as their rooms (< {self.threshold})")
        return (f"stop: auto (door ratio) found no door (best level {_best(self)}, threshold "
                f"{self.threshold}): one cluster per connected part")


def _best(choice):
    c = choice.candidates(1)
    return "none" if not c else f"{c[0]['door_ratio']:.2f} at {c[0]['n_clusters']} clusters"


def _finite(x):
    """JSON has no inf: ±inf become None."""
    x = float(x)
    return None if math.isinf(x) or math.isnan(x) else x


def _node_ratios(agg, min_size):
    """Per dendrogram node: volume, door ratio and top-level cluster; the merges' arrays."""
    n = agg.n
    first, second, linkage, merged_size = agg._merge_arrays()
    T = len(first)
    I, J, W, volume = agg._edges  # edges between distinct states; c(i, V) per state
    mass = agg.merge_masses()
    size = np.ones(n + T, dtype=np.int64)
    size[n:] = merged_size
    # Each node's top-level cluster R.
    parent = np.arange(n + T)
    parent[first] = parent[second] = np.arange(n, n + T)
    top = _roots(parent)
    # Node quantities, bottom-up (a node's id is larger than its children's):
    # vol = c(X, V), out = c(X, R \ X), inn = c(R \ X, X). One pass over the merges on
    # lists (a merge needs its children's sums). Edges to other top-level clusters (kept
    # apart by constraints) are not part of a door inside R.
    inside = top[I] == top[J]
    v = volume.tolist() + [0.0] * T
    o = np.bincount(I[inside], weights=W[inside], minlength=n).tolist() + [0.0] * T
    i_ = np.bincount(J[inside], weights=W[inside], minlength=n).tolist() + [0.0] * T
    across = mass.sum(axis=1).tolist() if T else []
    for x, a, b, c in zip(range(n, n + T), first.tolist(), second.tolist(), across):
        v[x] = v[a] + v[b]
        o[x] = max(o[a] + o[b] - c, 0.0)
        i_[x] = max(i_[a] + i_[b] - c, 0.0)
    vol, out, inn = np.array(v), np.array(o), np.array(i_)
    # door: N̂cut(X, R \ X); room: N̂cut of the merge that created X.
    door = -ncut_linkage_values(out, inn, vol, vol[top] - vol)
    room = np.full(n + T, np.inf)
    if T:
        room[n:] = -ncut_linkage_values(mass[:, 0], mass[:, 1], vol[first], vol[second])
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where((size >= min_size) & (room > 0), np.minimum(door / room, 1.0), 1.0)
    # Undoing merge t replaces node n + t (unless it is a top-level cluster, which does
    # not count) by its two children: the change of the weighted sum and of the volume.
    node = np.arange(n, n + T)
    inner = top[node] != node
    d_weighted = (vol[first] * ratio[first] + vol[second] * ratio[second]
                  - np.where(inner, vol[node] * ratio[node], 0.0))
    d_total = vol[first] + vol[second] - np.where(inner, vol[node], 0.0)
    return first, second, linkage, top[node], d_weighted, d_total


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
    first, second, linkage, _, d_weighted, d_total = _node_ratios(agg, min_size)
    n, T = agg.n, len(first)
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


def choose_stop(agg, *, threshold=DOOR_RATIO_THRESHOLD, min_size=MIN_ROOM_SIZE):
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
        A level has doors if its door ratio is below this.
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
    first, second, linkage, root, d_weighted, d_total = _node_ratios(agg, min_size)
    n, T = agg.n, len(first)
    # Per top-level cluster, its merges from the last back: undoing a prefix of them.
    order = np.lexsort((-np.arange(T), root))  # grouped by root, latest merge first
    r = root[order]
    starts = np.flatnonzero(np.r_[True, r[1:] != r[:-1]]) if T else np.zeros(0, dtype=np.int64)
    group = np.cumsum(np.r_[True, r[1:] != r[:-1]]) - 1 if T else np.zeros(0, dtype=np.int64)
    cw, ct = np.cumsum(d_weighted[order]), np.cumsum(d_total[order])
    base = np.r_[0, starts[1:]] if T else starts
    bw = np.r_[0.0, cw][base][group]  # the sums before each group
    bt = np.r_[0.0, ct][base][group]
    score = _mean(cw - bw, ct - bt)  # score[p]: the root's merges up to p undone
    undone = np.zeros(T, dtype=bool)
    weighted = total = 0.0
    if T:
        # each group's least score; among equals the fewest undone (the earliest p)
        best = np.lexsort((np.arange(T), score, group))
        firsts = best[np.r_[True, group[best][1:] != group[best][:-1]]]
        for p in firsts.tolist():
            if score[p] < threshold:
                g0 = starts[group[p]]
                undone[order[g0:p + 1]] = True
                weighted += cw[p] - bw[p]
                total += ct[p] - bt[p]
    found = bool(undone.any())
    kept = ~undone
    n_clusters = n - int(kept.sum())
    # the same partition as a prefix of the merges (a level), if it is one
    k = int(kept.sum())
    profile = door_ratio_profile(agg, min_size=min_size)
    prefix = bool(kept[:k].all())
    rng = ((float(profile.psi_low[k]), float(profile.psi_high[k]))
           if prefix and profile.reachable_by_psi(k) else None)
    ratio = float(_mean(np.array([weighted]), np.array([total]))[0]) if found else 1.0
    return StopChoice(rule="door-ratio", n_clusters=n_clusters, door_ratio=ratio,
                      threshold=float(threshold), found=found, psi_range=rng,
                      n_merges=k if prefix else None, kept=kept, profile=profile)
