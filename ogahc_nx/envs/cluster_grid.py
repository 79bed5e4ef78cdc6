r"""The random cluster-grid MDPs of Section 4, as a pure-NumPy model.

A :class:`ClusterGridMDP` is defined by a random connectivity graph :math:`G_c` from
:func:`ogahc_nx.envs.generators.cluster_grid` and a stochasticity :math:`\chi`. States are
the grid cells ``(x, y)``, coded as integers ``x * size + y``; actions are the indices
0–3 of :data:`~ogahc_nx.envs.generators.GRID_ACTIONS` ``((-1, 0), (1, 0), (0, -1), (0, 1))``.
The Gymnasium version is :class:`ogahc_nx.envs.ClusterGridEnv` (needs the ``gym`` extra).
"""
from bisect import bisect_right

import numpy as np
import scipy.sparse as sp
from networkx.utils import create_random_state

from .generators import GRID_ACTIONS, successor_table, cluster_grid
from ._actions import action_index
from ..validation import check_arguments

__all__ = ["ClusterGridMDP"]

#: The 3 × 3 neighbourhood of a cell (including the cell itself), row-major.
NEIGHBOURHOOD = tuple((dx, dy) for dx in (-1, 0, 1) for dy in (-1, 0, 1))

_BORDERS = ("stay", "renormalize")


class ClusterGridMDP:
    r"""A random MDP on a grid with a hidden cluster structure (Section 4 of [1]_).

    The connectivity graph :math:`G_c` and its ground-truth partition come from
    :func:`ogahc_nx.envs.generators.cluster_grid`. Every step gives reward :math:`-1`;
    episodes start in :math:`s_0 = (0, 0)` and end on entering
    :math:`s_t = (size - 1, size - 1)`. The deterministic successor is
    :math:`d(s, a) = s + a` if :math:`(s, s + a)` is an edge of :math:`G_c`, else
    :math:`s`, and

    .. math::

        P^a_{ss'} = 1 - \tfrac{8}{9}\chi \text{ for } s' = d(s, a), \qquad
        P^a_{ss'} = \tfrac{1}{9}\chi \text{ for the other 8 cells } s'
        \text{ of the } 3 \times 3 \text{ neighbourhood of } s,

    so with probability :math:`\chi` the agent lands on a uniformly drawn cell of the
    neighbourhood (which includes :math:`s` and may lie across a cluster boundary:
    for :math:`\chi > 0`, :math:`G_c` shapes only the edge weights of the sample
    transition graph, not its connectivity).

    Parameters
    ----------
    size : int, default 20
        Side length of the grid (at least 2), ``size ** 2`` states.
    n_clusters : int, default 7
        Number of clusters of :math:`G_c`.
    chi : float, default 0.0
        Stochasticity :math:`\chi \in [0, 1]`.
    border : {"stay", "renormalize"}, default "stay"
        What happens to the :math:`\chi / 9` of a neighbourhood cell outside the grid.
        ``"stay"``: it goes to :math:`s` itself, as if the agent had bumped into the
        border; :math:`d(s, a)` keeps exactly :math:`1 - \frac{8}{9}\chi`.
        ``"renormalize"``: off-grid cells are dropped and the row is rescaled to sum to
        1, so at the border every in-grid probability grows by the same factor.
    seed : int, random_state or None, default None
        Seed of the random structure (:math:`G_c`); the same seed gives the same MDP.
        The randomness of :meth:`step` is seeded separately through :meth:`reset`.

    Attributes
    ----------
    connectivity_graph : networkx.Graph
        :math:`G_c`, see :func:`ogahc_nx.envs.generators.cluster_grid`.
    ground_truth : list of frozenset
        The clusters of :math:`G_c` as frozensets of ``(x, y)``.
    states : list of tuple
        All states ``(x, y)``; ``states[i]`` has index ``i = x * size + y``.
    actions : tuple of tuple
        The four actions ``(dx, dy)``; action index ``i`` is ``actions[i]``.
    n_states, n_actions : int
    start, terminal : tuple
        :math:`s_0` and :math:`s_t`; ``start_index`` and ``terminal_index`` are their
        indices.
    deterministic_successor : numpy.ndarray of int, shape (n_states, n_actions)
        :math:`d(s, a)` as state indices.
    successors, successor_probabilities : numpy.ndarray, shape (n_states, n_actions, 9)
        The sparse model: from ``s`` under ``a`` the agent moves to
        ``successors[s, a, j]`` with probability ``successor_probabilities[s, a, j]``
        (``j`` runs over the 3 × 3 neighbourhood; an index may repeat, e.g. ``s`` at the
        border, and probabilities then add up). Each ``[s, a]`` row sums to 1.
    reward : float
        The reward of every step, ``-1.0``.

    Notes
    -----
    The full transition model is :attr:`transition_matrix`, a ``scipy.sparse``
    CSR array of shape ``(n_states * n_actions, n_states)`` whose row ``s * n_actions + a``
    is :math:`P^a_{s\cdot}` (at most 9 non-zeros per row, so it scales to
    :math:`10^5` states); :meth:`transition_tensor` gives the dense
    ``(n_states, n_actions, n_states)`` array for small grids. The rows of the terminal
    state describe the physical dynamics like any other; episodes just end on entering
    it, and value iteration treats it as absorbing with value 0.

    Examples
    --------
    >>> from ogahc_nx.envs import ClusterGridMDP
    >>> mdp = ClusterGridMDP(20, 7, chi=0.1, seed=0)
    >>> mdp.n_states, mdp.n_actions, len(mdp.ground_truth)
    (400, 4, 7)
    >>> P = mdp.transition_tensor()
    >>> P.shape, bool(abs(P.sum(axis=2) - 1).max() < 1e-12)
    ((400, 4, 400), True)
    >>> mdp.reset(seed=1)
    (0, 0)
    >>> state, reward, terminated = mdp.step(1)
    >>> reward, terminated
    (-1.0, False)

    References
    ----------
    .. [1] J. H. Metzen, "Online Skill Discovery using Graph-based Clustering",
       JMLR Workshop and Conference Proceedings 24 (EWRL 2012), Section 4.
    """

    reward = -1.0

    def __init__(self, size=20, n_clusters=7, chi=0.0, *, border="stay", seed=None):
        check_arguments("ClusterGridMDP", size=size, chi=chi)
        if border not in _BORDERS:
            raise ValueError(f"border must be one of {_BORDERS}, got {border!r}")
        self.size = int(size)
        self.chi = float(chi)
        self.border = border
        self.connectivity_graph, self.ground_truth = cluster_grid(size, n_clusters, seed=seed)
        self.n_clusters = len(self.ground_truth)
        self.states = [divmod(i, self.size) for i in range(self.size * self.size)]
        self.actions = GRID_ACTIONS
        self.n_states = len(self.states)
        self.n_actions = len(self.actions)
        self.start = (0, 0)
        self.terminal = (self.size - 1, self.size - 1)
        self.start_index = 0
        self.terminal_index = self.n_states - 1
        self.deterministic_successor = successor_table(self.connectivity_graph, self.size)
        self.successors, self.successor_probabilities = self._neighbourhood_model()
        self._transition_matrix = None
        self._policy = None
        self._tables = None
        self._rng = None
        self._state = None

    # -- model ------------------------------------------------------------------
    def _neighbourhood_model(self):
        size, chi = self.size, self.chi
        S, A = self.n_states, self.n_actions
        x, y = np.divmod(np.arange(S), size)
        offsets = np.array(NEIGHBOURHOOD)
        nx_ = x[:, None] + offsets[None, :, 0]
        ny_ = y[:, None] + offsets[None, :, 1]
        inside = (nx_ >= 0) & (nx_ < size) & (ny_ >= 0) & (ny_ < size)
        cells = np.where(inside, nx_ * size + ny_, np.arange(S)[:, None])  # (S, 9)
        succ = np.broadcast_to(cells[:, None, :], (S, A, 9)).copy()
        probs = np.full((S, A, 9), chi / 9.0)
        if self.border == "renormalize":
            probs[~np.broadcast_to(inside[:, None, :], (S, A, 9))] = 0.0
        # the slot of d(s, a) in the neighbourhood (a distinct in-grid cell per slot)
        d = self.deterministic_successor
        slot = (succ == d[:, :, None]) & inside[:, None, :]
        probs[slot] = 1.0 - 8.0 * chi / 9.0
        probs /= probs.sum(axis=2, keepdims=True)
        return succ, probs

    @property
    def transition_matrix(self):
        r"""The transition model as a CSR array of shape ``(n_states * n_actions, n_states)``.

        Row ``s * n_actions + a`` holds :math:`P^a_{s s'}` over ``s'``; explicit zeros are
        removed, duplicate neighbourhood entries are summed.
        """
        if self._transition_matrix is None:
            S, A = self.n_states, self.n_actions
            rows = np.repeat(np.arange(S * A), 9)
            P = sp.csr_array(
                (self.successor_probabilities.ravel(), (rows, self.successors.ravel())),
                shape=(S * A, S),
            )
            P.sum_duplicates()
            P.eliminate_zeros()
            self._transition_matrix = P
        return self._transition_matrix

    def transition_tensor(self):
        r"""The dense transition tensor ``P[s, a, s']`` of shape ``(n_states, n_actions, n_states)``.

        Meant for small grids (400 states: 5 MB); use :attr:`transition_matrix` for large
        ones.
        """
        return self.transition_matrix.toarray().reshape(self.n_states, self.n_actions, self.n_states)

    # -- encoding ---------------------------------------------------------------
    def encode_state(self, state):
        """The index ``x * size + y`` of the state ``(x, y)``; raises ValueError if off-grid."""
        try:
            x, y = state
        except (TypeError, ValueError):
            raise ValueError(f"state must be a pair (x, y), got {state!r}") from None
        if not (0 <= x < self.size and 0 <= y < self.size):
            raise ValueError(f"state {state!r} is not a cell of the {self.size} x {self.size} grid")
        return int(x) * self.size + int(y)

    def decode_state(self, index):
        """The state ``(x, y)`` of an index; raises ValueError if out of range."""
        if not 0 <= index < self.n_states:
            raise ValueError(f"index must be in [0, {self.n_states}), got {index!r}")
        return self.states[int(index)]

    def decode_transitions(self, transitions):
        r"""Decode an integer ``(n, 3)`` array of ``(s, a, s')`` indices.

        Returns a list of ``((x, y), (dx, dy), (x', y'))`` tuples, ready for
        ``ogahc_nx.transition_graph(..., actions=mdp.actions)``.
        """
        arr = np.asarray(transitions)
        if arr.ndim != 2 or arr.shape[1] != 3 or not np.issubdtype(arr.dtype, np.integer):
            raise ValueError(f"transitions must be an integer array of shape (n, 3), got {arr.dtype} {arr.shape}")
        states, actions = self.states, self.actions
        return [(states[s], actions[a], states[t]) for s, a, t in arr.tolist()]

    def _action_index(self, action):
        return action_index(action, self.actions)

    # -- planning ---------------------------------------------------------------
    def value_iteration(self, *, gamma=1.0, tol=1e-10, max_iter=100_000):
        r"""Optimal state values and action values by (vectorised) value iteration.

        Iterates :math:`Q(s, a) = -1 + \gamma \sum_{s'} P^a_{ss'} V(s')`,
        :math:`V(s) = \max_a Q(s, a)`, with :math:`V(s_t) = 0` (the terminal is
        absorbing), from :math:`V = 0` until the largest change is below ``tol``. With
        the default :math:`\gamma = 1` this is a stochastic shortest path problem:
        :math:`-V(s)` is the expected number of steps to :math:`s_t`, and the iteration
        converges because :math:`s_t` is reachable from every state.

        Parameters
        ----------
        gamma : float, default 1.0
            Discount factor in ``(0, 1]``.
        tol : float, default 1e-10
            Stopping threshold on :math:`\max_s |V_{k+1}(s) - V_k(s)|`.
        max_iter : int, default 100000

        Returns
        -------
        values : numpy.ndarray, shape (n_states,)
        action_values : numpy.ndarray, shape (n_states, n_actions)

        Raises
        ------
        ValueError
            If ``gamma`` is not in ``(0, 1]``.
        RuntimeError
            If the iteration does not converge within ``max_iter`` sweeps.
        """
        if not 0.0 < gamma <= 1.0:
            raise ValueError(f"gamma must be in (0, 1], got {gamma!r}")
        P = self.transition_matrix
        S, A = self.n_states, self.n_actions
        V = np.zeros(S)
        for _ in range(max_iter):
            Q = (self.reward + gamma * (P @ V)).reshape(S, A)
            V_new = Q.max(axis=1)
            V_new[self.terminal_index] = 0.0
            delta = np.abs(V_new - V).max()
            V = V_new
            if delta < tol:
                Q = (self.reward + gamma * (P @ V)).reshape(S, A)
                Q[self.terminal_index] = 0.0
                return V, Q
        raise RuntimeError(f"value iteration did not converge within max_iter={max_iter} sweeps")

    def optimal_policy(self, *, gamma=1.0):
        r"""The greedy policy of :meth:`value_iteration` as action indices, shape ``(n_states,)``.

        Ties go to the smallest action index. The result for the default ``gamma`` is
        cached. For :math:`\chi = 0` following it reaches :math:`s_t` from every state.
        """
        if gamma == 1.0 and self._policy is not None:
            return self._policy.copy()
        _, Q = self.value_iteration(gamma=gamma)
        # round away float noise so that ties really are ties
        policy = np.round(Q, 9).argmax(axis=1)
        if gamma == 1.0:
            self._policy = policy
        return policy.copy()

    # -- sampling ---------------------------------------------------------------
    def _sampling_tables(self):
        """Per row ``s * n_actions + a``: neighbourhood successors and cumulative probabilities."""
        if self._tables is None:
            cum = np.cumsum(self.successor_probabilities, axis=2).reshape(-1, 9)
            # dividing by the row total makes the last positive entry exactly 1.0, so
            # bisect_right(row, u) for u in [0, 1) never lands on a zero-probability slot
            cum /= cum[:, -1:]
            self._tables = (self.successors.reshape(-1, 9).tolist(), cum.tolist())
        return self._tables

    def _sample_next(self, s, a, u):
        """The successor index of ``(s, a)`` for a uniform number ``u`` in ``[0, 1)``."""
        successors, cumulative = self._sampling_tables()
        row = s * self.n_actions + a
        return successors[row][bisect_right(cumulative[row], u)]

    def reset(self, *, seed=None):
        """Start an episode in :math:`s_0`; ``seed`` reseeds the step randomness.

        Returns the start state ``(0, 0)``.
        """
        if seed is not None or self._rng is None:
            self._rng = create_random_state(seed)
        self._state = self.start_index
        return self.start

    def step(self, action):
        """Take an action (index or ``(dx, dy)``); returns ``(next_state, reward, terminated)``.

        Raises RuntimeError if no episode is running (call :meth:`reset`).
        """
        if self._state is None:
            raise RuntimeError("no episode is running: call reset() first (also after the terminal)")
        a = self._action_index(action)
        t = self._sample_next(self._state, a, self._rng.random())
        terminated = t == self.terminal_index
        self._state = None if terminated else t
        return self.states[t], self.reward, terminated

    def __repr__(self):
        return (
            f"{type(self).__name__}(size={self.size}, n_clusters={self.n_clusters}, "
            f"chi={self.chi}, border={self.border!r})"
        )
