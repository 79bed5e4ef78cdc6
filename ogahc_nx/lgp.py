r"""Local Graph Partitioning (LGP) subgoal discovery (Şimşek, Wolfe & Barto 2005).

LGP looks only at the agent's most recent experience. Every ``update_frequency`` steps
the *local* transition graph of the last ``h`` transitions is cut into two parts by the
normalized cut; when the cut is good enough (:math:`-\hat N_{cut} > \psi`, with the
package's sign convention for ψ: :math:`\psi = -0.075`), the states on
its boundary :math:`b_G(A, B)` (both endpoints of every edge across the cut, as L-Cut
counts them) are *hits*. A state that has been visited at least :math:`t_o` times and
was a hit in a fraction :math:`\ge t_p` of the local graphs it was part of becomes a
subgoal. Its option's initiation set is fixed when the subgoal is created (L-Cut's rule):
the states of the block *opposite* to the subgoal, in the cuts that made it a hit, whose
hop distance to the subgoal in that cut's local graph is less than the option lag
:math:`l_o`.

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
  part of the local graph;
* before ``h`` transitions exist, the window holds all transitions so far;
* a *visit* of a state is a step taken from it, or the arrival in it at the end of an
  episode: every time step the agent spends in a state counts once (MMLF's
  ``minimumVisits``); the hit ratio :math:`n_{hit} / n_{seen}` counts local graphs, as
  in L-Cut;
* the hop distance is directed (a path from the state to the subgoal, through any states
  of the local graph) and unweighted; a subgoal's initiation set is the union over all
  accepted cuts up to its creation in which it was a hit, and never changes afterwards.
"""
import warnings
from collections import deque

import networkx as nx
import numpy as np

from .linkages import ncut_linkage_values
from .partitions import canonical_order
from .errors import ParameterError
from .validation import PAPER_PSI, caller_stacklevel, check_arguments

__all__ = ["ncut_bisection", "local_transition_graph", "LocalGraphPartitioning", "lgp_psi"]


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
    import scipy.sparse.csgraph  # (SciPy's sparse tools load with the first use)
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
    import scipy.linalg
    import scipy.sparse
    import scipy.sparse.linalg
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
    r"""Online LGP subgoal discovery (L-Cut), fed one transition at a time.

    Parameters
    ----------
    t_o : int, default 10
        Minimum number of visits of a state before it can become a subgoal (varied from 1
        to 30 by Metzen 2012; a visit is one time step spent in the state, see the module
        docstring).
    t_p : float, default 0.2
        Required hit ratio :math:`n_{hit} / n_{seen}` (hits per local graph the state was
        part of).
    psi : float, default -0.075
        Cut threshold on the linkage :math:`-\hat N_{cut}`, with the sign convention of the
        whole package (:data:`~ogahc_nx.validation.PAPER_PSI`): a cut is accepted when
        :math:`-\hat N_{cut} > \psi`, i.e. :math:`\hat N_{cut} < -\psi`, so ``psi <= 0``.
        The old positive default ``0.075`` (whose sign LGP ignored) is still accepted, as
        ``-0.075``, with a ``DeprecationWarning``; any other positive value is an error
        (it would never accept a cut: give its negative). See :func:`lgp_psi`.
    l_o : int, default 20
        Option lag: the initiation set holds the states of the opposite block whose hop
        distance to the subgoal is less than ``l_o`` (so at least 2).
    h : int, default 1000
        Window length: the local graph is built from the last ``h`` transitions.
    update_frequency : int, default 250
        A local graph is cut every ``update_frequency`` transitions.

    Attributes
    ----------
    subgoals : dict
        ``{subgoal: frozenset initiation set}`` in order of discovery; an initiation set
        is fixed when its subgoal appears.
    seen, hits, visits : dict
        ``{state: count}``: number of local graphs a state was part of / a hit in, and
        number of visits.
    n_windows, n_accepted : int
        Local graphs cut so far, and how many cuts were accepted.

    Examples
    --------
    A corridor 0..9 whose middle edge 4-5 is crossed only twice: about 100 steps in
    each half, one crossing each way. Both ends of the cut edge are hits; the initiation
    set of each is the states of the other half less than ``l_o = 3`` steps away.

    >>> from ogahc_nx.lgp import LocalGraphPartitioning
    >>> left, right = [0, 1, 2, 3, 4, 3, 2, 1], [5, 6, 7, 8, 9, 8, 7, 6]
    >>> path = left * 12 + [0, 1, 2, 3, 4] + right * 12 + [5, 4, 3, 2, 1, 0]
    >>> lgp = LocalGraphPartitioning(t_o=1, h=202, update_frequency=202, l_o=3)
    >>> for s, s_next in zip(path, path[1:]):
    ...     new = lgp.observe(s, 0, s_next)
    >>> new, lgp.n_accepted
    ([4, 5], 1)
    >>> {g: sorted(I) for g, I in lgp.subgoals.items()}
    {4: [5, 6], 5: [3, 4]}

    References
    ----------
    .. [1] Ö. Şimşek, A. P. Wolfe and A. G. Barto, "Identifying useful subgoals in
       reinforcement learning by local graph partitioning", ICML 2005.
    """

    def __init__(self, *, t_o=10, t_p=0.2, psi=PAPER_PSI, l_o=20, h=1000, update_frequency=250):
        p = check_arguments("LocalGraphPartitioning", t_o=t_o, t_p=t_p, psi=psi, l_o=l_o, h=h,
                            update_frequency=update_frequency)
        self.t_o, self.t_p, self.l_o, self.h = p["t_o"], p["t_p"], p["l_o"], p["h"]
        self.psi = lgp_psi(p["psi"])
        self.update_frequency = p["update_frequency"]
        self.window = deque(maxlen=self.h)
        self.subgoals = {}
        self.seen = {}
        self.hits = {}
        self.visits = {}
        self.n_windows = 0
        self.n_accepted = 0
        self.n_steps = 0
        self._reach = {}  # hit -> states of opposite blocks within the option lag

    def observe(self, s, a, s_next, done=False):
        """Record one transition; cut the local graph when an update is due.

        Parameters
        ----------
        s, a, s_next : hashable
            The transition (``a`` is not used by LGP).
        done : bool
            Whether the episode ended in ``s_next`` (then ``s_next`` is visited too).

        Returns
        -------
        list or None
            ``None`` when no update took place, else the subgoals that appeared in this
            update (possibly none).
        """
        self.window.append((s, s_next))
        visits = self.visits
        visits[s] = visits.get(s, 0) + 1
        if done:
            visits[s_next] = visits.get(s_next, 0) + 1
        self.n_steps += 1
        if self.n_steps % self.update_frequency:
            return None
        return self.update()

    def update(self):
        """Cut the current window now; return the subgoals that appeared."""
        N, states = self._window_counts()
        if len(states) < 2:
            return []
        self._cut(N, states)
        new = []
        for v in canonical_order(self._reach):
            if self._is_subgoal(v):
                self.subgoals[v] = frozenset(self._reach.pop(v))
                new.append(v)
        return new

    def near(self, v):
        """States of the current local graph less than ``l_o`` hops from ``v``.

        The hop distance is the one of the initiation sets (directed, from the state to
        ``v``, through any states of the window's local graph, ``v`` itself excluded);
        the opposite-block restriction of a cut does not apply. Used for skills whose
        target is not a cut state, e.g. a terminal state
        (:class:`~ogahc_nx.agents.LGPDiscovery` with ``terminal_skills=True``).

        Parameters
        ----------
        v : hashable
            A state.

        Returns
        -------
        frozenset
            Empty if ``v`` is not in the current window.

        Examples
        --------
        >>> from ogahc_nx.lgp import LocalGraphPartitioning
        >>> lgp = LocalGraphPartitioning(l_o=3)
        >>> for s in range(5):
        ...     _ = lgp.observe(s, 0, s + 1)
        >>> sorted(lgp.near(5)), sorted(lgp.near(9))
        ([3, 4], [])
        """
        import scipy.sparse.csgraph
        N, states = self._window_counts()
        index = {u: i for i, u in enumerate(states)}
        if v not in index:
            return frozenset()
        dist = scipy.sparse.csgraph.dijkstra(
            scipy.sparse.csr_array(N.T), directed=True, unweighted=True, indices=[index[v]], limit=self.l_o
        )[0]
        return frozenset(states[i] for i in np.flatnonzero(dist < self.l_o) if i != index[v])

    def _window_counts(self):
        """Dense transition counts of the window and its states in canonical order."""
        sources = [s for s, _ in self.window]
        targets = [s_next for _, s_next in self.window]
        states = canonical_order(set(sources).union(targets))
        index = {v: i for i, v in enumerate(states)}
        n, m = len(states), len(sources)
        flat = (np.fromiter(map(index.__getitem__, sources), dtype=np.intp, count=m) * n
                + np.fromiter(map(index.__getitem__, targets), dtype=np.intp, count=m))
        N = np.bincount(flat, minlength=n * n).reshape(n, n).astype(np.float64)
        return N, states

    def _cut(self, N, states):
        """Cut one local graph (dense counts over ``states``): count seen states and hits."""
        import scipy.sparse.csgraph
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
        if -ncut <= self.psi:
            return
        self.n_accepted += 1
        i, j = np.nonzero(N)
        across = mask[i] != mask[j]
        hit_index = np.unique(np.concatenate([i[across], j[across]]))
        # hop distances from every state to each hit: from the hit in the reversed graph
        dist = scipy.sparse.csgraph.dijkstra(
            scipy.sparse.csr_array(N.T), directed=True, unweighted=True, indices=hit_index, limit=self.l_o
        )
        for k, h in enumerate(hit_index):
            v = states[h]
            self.hits[v] = self.hits.get(v, 0) + 1
            if v in self.subgoals:
                continue
            near = np.flatnonzero((mask != mask[h]) & (dist[k] < self.l_o))
            self._reach.setdefault(v, set()).update(states[x] for x in near)

    def _is_subgoal(self, v):
        """L-Cut's test: at least ``t_o`` visits and a hit ratio of at least ``t_p``."""
        n_seen = self.seen.get(v, 0)
        return n_seen > 0 and self.visits.get(v, 0) >= self.t_o and self.hits.get(v, 0) >= self.t_p * n_seen


def lgp_psi(psi, *, name="psi"):
    r"""LGP's cut threshold ψ with the package's sign: :math:`\psi \le 0`.

    A cut is accepted when :math:`-\hat N_{cut} > \psi`. The old positive default,
    ``0.075`` (``-PAPER_PSI``; LGP ignored the sign), gives ``-0.075`` with a
    ``DeprecationWarning``; any other positive ψ is a
    :class:`~ogahc_nx.errors.ParameterError`: with :math:`\hat N_{cut} \ge 0`, no cut
    has :math:`-\hat N_{cut} > \psi > 0`.

    Examples
    --------
    >>> from ogahc_nx.lgp import lgp_psi
    >>> lgp_psi(-0.075)
    -0.075
    >>> lgp_psi(0.2)
    Traceback (most recent call last):
    ...
    ogahc_nx.errors.ParameterError: psi must be <= 0 (a cut is accepted when -Ncut > psi, and Ncut >= 0), got 0.2; LGP took |psi| before: give psi=-0.2
    """
    psi = float(psi)
    if psi == -PAPER_PSI:
        warnings.warn(f"{name}={psi!r} for LGP is deprecated: LGP's psi now has the package's "
                      f"sign (a cut is accepted when -Ncut > psi); give {name}={-psi!r}",
                      DeprecationWarning, stacklevel=caller_stacklevel())
        return -psi
    if psi > 0:
        raise ParameterError(f"{name} must be <= 0 (a cut is accepted when -Ncut > {name}, "
                             f"and Ncut >= 0), got {psi!r}; LGP took |{name}| before: give "
                             f"{name}={-psi!r}")
    return psi
