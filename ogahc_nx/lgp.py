r"""Local Graph Partitioning (LGP) subgoal discovery (Şimşek, Wolfe & Barto 2005).

LGP looks only at the agent's most recent experience. Every ``update_frequency`` steps
the *local* transition graph of the last ``h`` transitions is cut into two parts by the
normalized cut; when the cut is good enough (:math:`\hat N_{cut} < |\psi|`), the states on
its boundary :math:`b_G(A, B)` are *hits*. A state that has been part of at least
:math:`t_o` local graphs and was a hit in a fraction :math:`\ge t_p` of them becomes a
subgoal; its option may be invoked in the states visited within :math:`l_o` steps before
reaching it.

The cut is found by spectral bisection (Shi & Malik 2000): with :math:`W` the symmetrised
transition counts (:math:`W = N + N^T`, :math:`N_{uv}` the number of observed ``u -> v``
transitions) and :math:`D` its degree matrix, take the eigenvector :math:`v_2` of the
second-smallest eigenvalue of the normalized Laplacian

.. math:: L = I - D^{-1/2} W D^{-1/2},

order the states by :math:`y = D^{-1/2} v_2` and return the prefix split of that order
with the smallest

.. math:: \hat N_{cut}(A,B) = \frac{c(A,B) + c(B,A)}{c(A,V) + c(B,A)}
          + \frac{c(B,A) + c(A,B)}{c(B,V) + c(A,B)}

(the criterion of Section 3.2, on the directed counts :math:`c(A,B) = \sum_{A \times B}
N_{uv}`, i.e. on-policy weights as in Şimşek et al.).

Details that Metzen (2012) does not state and that are parameters or documented choices
here:

* a local graph that is not weakly connected (transitions of separate episodes) is cut
  on its largest weakly connected component; only the states of that component count as
  "seen" in the window;
* before ``h`` transitions exist, the window holds all transitions so far;
* the initiation set of a subgoal grows at every update by the states visited within
  ``l_o`` steps before a visit of the subgoal in the current window (never crossing an
  episode end), so a subgoal's option appears once and then only grows.
"""
from collections import deque
from numbers import Integral, Real

import networkx as nx
import numpy as np
import scipy.linalg
import scipy.sparse
import scipy.sparse.csgraph
import scipy.sparse.linalg

from .linkages import ncut_linkage_values
from .partitions import canonical_order

__all__ = ["ncut_bisection", "local_transition_graph", "LocalGraphPartitioning"]


def local_transition_graph(transitions):
    """The weighted transition graph of a window of transitions.

    Parameters
    ----------
    transitions : iterable of tuples
        ``(s, a, s_next)`` or ``(s, a, s_next, done)`` (actions and ``done`` are
        ignored).

    Returns
    -------
    networkx.DiGraph
        Edge attribute ``"weight"``: how often ``s -> s_next`` occurred (the on-policy
        weights :math:`w_{on}`).

    Examples
    --------
    >>> from ogahc_nx.lgp import local_transition_graph
    >>> G = local_transition_graph([(0, "r", 1), (1, "l", 0), (0, "r", 1)])
    >>> G[0][1]["weight"], G[1][0]["weight"]
    (2, 1)
    """
    G = nx.DiGraph()
    for i, t in enumerate(transitions):
        if len(t) not in (3, 4):
            raise ValueError(f"transition {i} is {t!r}; expected (s, a, s_next[, done])")
        u, v = t[0], t[2]
        if G.has_edge(u, v):
            G[u][v]["weight"] += 1
        else:
            G.add_edge(u, v, weight=1)
    return G


def ncut_bisection(G, *, weight="weight"):
    r"""Split a graph into two by spectral bisection under the normalized cut.

    Parameters
    ----------
    G : networkx.Graph or networkx.DiGraph
        At least two nodes. Directed edges are the counts :math:`N_{uv}`; an undirected
        edge counts in both directions.
    weight : str or None, default "weight"
        Edge attribute holding the (non-negative) weight; ``None`` weighs every edge 1.

    Returns
    -------
    A, B : frozenset
        The two parts (``A`` holds the first node of ``G`` in canonical order).
    ncut : float
        :math:`\hat N_{cut}(A, B)` (module docstring); 0 for a graph that is not weakly
        connected, which is split into its largest weakly connected component and the
        rest.

    Raises
    ------
    ValueError
        If ``G`` has fewer than two nodes or a negative or non-finite weight.

    Examples
    --------
    Two rooms, each a 3-clique, joined by a door between states 2 and 3:

    >>> import networkx as nx
    >>> from ogahc_nx.lgp import ncut_bisection
    >>> G = nx.Graph([(0, 1), (0, 2), (1, 2), (2, 3), (3, 4), (3, 5), (4, 5)])
    >>> A, B, ncut = ncut_bisection(G, weight=None)
    >>> sorted(A), sorted(B), round(ncut, 3)
    ([0, 1, 2], [3, 4, 5], 0.5)
    """
    if not isinstance(G, (nx.Graph, nx.DiGraph)):
        raise TypeError(f"G must be a networkx graph, got {type(G).__name__}")
    if len(G) < 2:
        raise ValueError(f"G must have at least two nodes to be bisected, got {len(G)}")
    nodes = canonical_order(G)
    N = nx.to_numpy_array(G, nodelist=nodes, weight=weight, dtype=np.float64)
    if not np.all(np.isfinite(N)) or (N < 0).any():
        raise ValueError(f"edge weights {weight!r} must be finite and non-negative")
    mask, ncut = _bisect(N)
    A = frozenset(v for v, m in zip(nodes, mask) if m)
    B = frozenset(v for v, m in zip(nodes, mask) if not m)
    if nodes[0] not in A:
        A, B = B, A
    return A, B, ncut


def _bisect(N, *, connected=False):
    """Spectral bisection of a dense count matrix; returns (boolean mask of A, N̂cut).

    For a matrix that is not weakly connected, the mask is the largest component.
    ``connected=True`` promises a weakly connected matrix (the check is skipped).
    """
    n = N.shape[0]
    W = N + N.T
    if not connected:
        n_comp, labels = scipy.sparse.csgraph.connected_components(
            scipy.sparse.csr_array(W), directed=False
        )
        if n_comp > 1:
            largest = np.bincount(labels).argmax()
            return labels == largest, 0.0
    deg = W.sum(axis=1)
    d_isqrt = 1.0 / np.sqrt(deg)
    y = _fiedler(W, d_isqrt) * d_isqrt
    order = np.argsort(y, kind="stable")
    position = np.empty(n, dtype=np.intp)
    position[order] = np.arange(n)
    i, j = np.nonzero(N)
    ncuts = _prefix_ncuts_of_edges(position[i], position[j], N[i, j], N.sum(axis=1)[order])
    k = int(np.argmin(ncuts)) + 1  # A = order[:k]
    mask = np.zeros(n, dtype=bool)
    mask[order[:k]] = True
    return mask, float(ncuts[k - 1])


#: Graphs with more nodes than this use a sparse shift-invert Lanczos eigensolver.
_DENSE_LIMIT = 100


def _fiedler(W, d_isqrt):
    """Eigenvector of the second-smallest eigenvalue of the normalized Laplacian of W."""
    n = W.shape[0]
    if n > _DENSE_LIMIT:
        A = scipy.sparse.csc_array(W)
        A = scipy.sparse.diags_array(d_isqrt) @ A @ scipy.sparse.diags_array(d_isqrt)
        L = (scipy.sparse.identity(n, format="csc") - A).tocsc()
        v0 = np.linspace(1.0, 2.0, n)  # a fixed start vector: deterministic results
        try:
            vals, vecs = scipy.sparse.linalg.eigsh(L, k=2, sigma=-1e-3, which="LM", v0=v0)
            return vecs[:, np.argsort(vals)[1]]
        except (scipy.sparse.linalg.ArpackError, RuntimeError):
            pass  # fall back to the dense solver
    L = np.eye(n) - d_isqrt[:, None] * W * d_isqrt[None, :]
    _, vecs = scipy.linalg.eigh(L, subset_by_index=[1, 1])
    return vecs[:, 0]


def _prefix_ncuts(P):
    r"""N̂cut of every split ``A = [0, k)``, ``B = [k, n)`` of a (permuted) count matrix."""
    i, j = np.nonzero(P)
    return _prefix_ncuts_of_edges(i, j, P[i, j], P.sum(axis=1))


def _prefix_ncuts_of_edges(i, j, w, rows):
    r"""N̂cut of every prefix split ``A = [0, k)``, ``k = 1 .. n - 1``, from the edges ``i -> j``.

    ``rows[i]`` is the out-weight of position ``i``. An edge ``i -> j`` with ``i < j`` is
    in :math:`c(A_k, B_k)` for ``i < k <= j``, one with ``j < i`` in :math:`c(B_k, A_k)`
    for ``j < k <= i``: range additions, summed by one cumulative sum over a difference
    array (O(edges + n) instead of the O(n^2) of cumulative sums over the dense matrix;
    exact for integer counts).
    """
    n = rows.shape[0]
    fwd, bwd = i < j, j < i
    c_ab = _range_sums(i[fwd] + 1, j[fwd] + 1, w[fwd], n)
    c_ba = _range_sums(j[bwd] + 1, i[bwd] + 1, w[bwd], n)
    c_av = np.cumsum(rows)[:-1]
    c_bv = rows.sum() - c_av
    return 0.0 - ncut_linkage_values(c_ab, c_ba, c_av, c_bv)  # N̂cut = -linkage


def _range_sums(lo, hi, w, n):
    """``out[k - 1] = sum of w[e] with lo[e] <= k < hi[e]``, for ``k = 1 .. n - 1``."""
    diff = np.bincount(lo, weights=w, minlength=n + 1) - np.bincount(hi, weights=w, minlength=n + 1)
    return np.cumsum(diff)[1:n]


class LocalGraphPartitioning:
    r"""Online LGP subgoal discovery, fed one transition at a time.

    Parameters
    ----------
    t_o : int, default 10
        Minimum number of local graphs a state must have been part of before it can
        become a subgoal (varied from 1 to 30 by Metzen 2012).
    t_p : float, default 0.2
        Required hit ratio :math:`n_{hit} / n_{seen}`.
    psi : float, default 0.075
        Cut threshold :math:`|\psi|`: a cut is accepted when :math:`\hat N_{cut} < |\psi|`
        (the sign is ignored, so ``-0.075`` works too).
    l_o : int, default 20
        Option lag: the initiation set holds the states visited within ``l_o`` steps
        before reaching the subgoal.
    h : int, default 1000
        Window length: the local graph is built from the last ``h`` transitions.
    update_frequency : int, default 250
        A local graph is cut every ``update_frequency`` transitions.

    Attributes
    ----------
    subgoals : dict
        ``{subgoal: frozenset initiation set}`` in order of discovery.
    seen, hits : dict
        ``{state: count}``: number of local graphs a state was part of / a hit in.
    n_windows, n_accepted : int
        Local graphs cut so far, and how many cuts were accepted.

    Examples
    --------
    A corridor 0..9 whose middle edge 4-5 is crossed only twice: about 100 steps in
    each half, one crossing each way.

    >>> from ogahc_nx.lgp import LocalGraphPartitioning
    >>> left, right = [0, 1, 2, 3, 4, 3, 2, 1], [5, 6, 7, 8, 9, 8, 7, 6]
    >>> path = left * 12 + [0, 1, 2, 3, 4] + right * 12 + [5, 4, 3, 2, 1, 0]
    >>> lgp = LocalGraphPartitioning(t_o=1, h=202, update_frequency=202, l_o=2)
    >>> for s, s_next in zip(path, path[1:]):
    ...     changed = lgp.observe(s, 0, s_next)
    >>> changed, lgp.n_accepted
    ([4, 5], 1)
    >>> {g: sorted(I) for g, I in lgp.subgoals.items()}
    {4: [2, 3, 5, 6], 5: [3, 4, 6, 7]}
    """

    def __init__(self, *, t_o=10, t_p=0.2, psi=0.075, l_o=20, h=1000, update_frequency=250):
        self.t_o = _check_int("t_o", t_o, 1)
        self.t_p = _check_real("t_p", t_p, 0.0, 1.0)
        psi = _check_real("psi", psi, -np.inf, np.inf)
        self.psi = abs(psi)
        self.l_o = _check_int("l_o", l_o, 1)
        self.h = _check_int("h", h, 2)
        self.update_frequency = _check_int("update_frequency", update_frequency, 1)
        self.window = deque(maxlen=self.h)
        self.subgoals = {}
        self.seen = {}
        self.hits = {}
        self.n_windows = 0
        self.n_accepted = 0
        self.n_steps = 0

    def observe(self, s, a, s_next, done=False):
        """Record one transition; cut the local graph when an update is due.

        Parameters
        ----------
        s, a, s_next : hashable
            The transition (``a`` is not used by LGP).
        done : bool
            Whether the episode ended in ``s_next`` (initiation sets never reach across).

        Returns
        -------
        list or None
            ``None`` when no update took place, else the subgoals whose option appeared
            or whose initiation set grew in this update (possibly empty).
        """
        self.window.append((s, s_next, bool(done)))
        self.n_steps += 1
        if self.n_steps % self.update_frequency:
            return None
        return self.update()

    def update(self):
        """Cut the current window now; return the subgoals that appeared or grew."""
        if not self.window:
            return []
        sources = [s for s, _, _ in self.window]
        targets = [s_next for _, s_next, _ in self.window]
        states = canonical_order(set(sources).union(targets))
        index = {v: i for i, v in enumerate(states)}
        n = len(states)
        if n >= 2:
            m = len(sources)
            flat = (np.fromiter(map(index.__getitem__, sources), dtype=np.intp, count=m) * n
                    + np.fromiter(map(index.__getitem__, targets), dtype=np.intp, count=m))
            N = np.bincount(flat, minlength=n * n).reshape(n, n).astype(np.float64)
            self._cut(N, states)
        return self._grow_initiation_sets()

    def _cut(self, N, states):
        self.n_windows += 1
        W = N + N.T
        n_comp, labels = scipy.sparse.csgraph.connected_components(
            scipy.sparse.csr_array(W), directed=False
        )
        if n_comp > 1:
            keep = np.flatnonzero(labels == np.bincount(labels).argmax())
            N = N[np.ix_(keep, keep)]
            states = [states[i] for i in keep]
        for v in states:
            self.seen[v] = self.seen.get(v, 0) + 1
        if len(states) < 2:
            return
        mask, ncut = _bisect(N, connected=True)
        if ncut >= self.psi:
            return
        self.n_accepted += 1
        i, j = np.nonzero(N)
        for i in np.unique(i[mask[i] != mask[j]]):  # sources of edges across the cut
            v = states[i]
            self.hits[v] = self.hits.get(v, 0) + 1
        for v in states:
            n_seen = self.seen[v]
            if v not in self.subgoals and n_seen >= self.t_o and self.hits.get(v, 0) >= self.t_p * n_seen:
                self.subgoals[v] = frozenset()

    def _grow_initiation_sets(self):
        if not self.subgoals:
            return []
        grown = {}
        path = list(self.window)
        subgoals = self.subgoals
        for i, (_, s_next, _) in enumerate(path):
            if s_next not in subgoals:
                continue
            add = grown.setdefault(s_next, set())
            for j in range(i, max(i - self.l_o, -1), -1):
                s, _, done = path[j]
                if j < i and done:
                    break
                if s != s_next:
                    add.add(s)
        changed = []
        for g in list(subgoals):
            new = subgoals[g] | grown.get(g, set())
            if new != subgoals[g]:
                subgoals[g] = frozenset(new)
                changed.append(g)
        return changed


def _check_int(name, value, minimum):
    if isinstance(value, bool) or not isinstance(value, Integral) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _check_real(name, value, low, high):
    if isinstance(value, bool) or not isinstance(value, Real) or not (low <= value <= high):
        raise ValueError(f"{name} must be a real number in [{low}, {high}], got {value!r}")
    return float(value)
