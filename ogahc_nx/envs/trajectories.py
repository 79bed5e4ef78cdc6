r"""ε-greedy sample trajectories of the cluster-grid MDPs (Section 4)."""
from bisect import bisect_right

import numpy as np
from networkx.utils import np_random_state

from ..validation import check_arguments
from .generators import random_integers

__all__ = ["epsilon_schedule", "sample_trajectory"]


def epsilon_schedule(n, epsilon_decay=0.0):
    r"""The exploration rate of each of ``n`` steps: :math:`\epsilon_k = (1 - d)^k`.

    :math:`\epsilon` starts at 1 and is decayed after every step by
    :math:`\epsilon \leftarrow \epsilon (1 - d)` with :math:`d` = ``epsilon_decay``.

    Parameters
    ----------
    n : int
        Number of steps.
    epsilon_decay : float, default 0.0
        The decay :math:`d \in [0, 1]`.

    Returns
    -------
    epsilon : numpy.ndarray, shape (n,)
        ``epsilon[k]`` is the rate used for step ``k`` (zero-based).

    Raises
    ------
    ValueError
        If ``n`` is negative or ``epsilon_decay`` is not in ``[0, 1]``.

    Examples
    --------
    >>> from ogahc_nx.envs import epsilon_schedule
    >>> epsilon_schedule(4, 0.5)
    array([1.   , 0.5  , 0.25 , 0.125])
    """
    check_arguments("epsilon_schedule", n=n, epsilon_decay=epsilon_decay)
    return (1.0 - float(epsilon_decay)) ** np.arange(n, dtype=np.float64)


@np_random_state("seed")
def sample_trajectory(mdp, n, *, epsilon_decay=0.0, policy=None, seed=None):
    r"""Sample ``n`` transitions of an ε-greedy agent in a :class:`ClusterGridMDP`.

    The agent takes the action of ``policy`` (by default the optimal policy) with
    probability :math:`1 - \epsilon` and a uniformly random action (possibly the same)
    otherwise; :math:`\epsilon` follows :func:`epsilon_schedule`. Episodes start in
    :math:`s_0`; after a transition into the terminal :math:`s_t`, the next transition
    starts again from :math:`s_0`. This is the sampling of Section 4 of [1]_.

    Parameters
    ----------
    mdp : ClusterGridMDP
        The environment.
    n : int
        Number of transitions.
    epsilon_decay : float, default 0.0
        Decay of :math:`\epsilon` after every step, in ``[0, 1]`` (0 is a uniformly
        random agent).
    policy : array_like of int, shape (n_states,), optional
        Greedy action index per state; by default ``mdp.optimal_policy()``.
    seed : int, random_state or None, default None
        Indicator of random number generation state.

    Returns
    -------
    transitions : numpy.ndarray of int64, shape (n, 3)
        Rows ``(s, a, s')`` of state indices (``x * size + y``) and action indices;
        ``mdp.decode_transitions(transitions)`` gives ``((x, y), (dx, dy), (x', y'))``
        tuples. :func:`ogahc_nx.transition_graph` ingests the array directly.

    Raises
    ------
    ValueError
        If ``n`` or ``epsilon_decay`` is out of range, or ``policy`` has the wrong
        shape or an invalid action.

    Notes
    -----
    All random numbers (exploration coins, random actions, successor draws) are drawn
    up front in three vectorised calls, successors are looked up in precomputed
    cumulative tables (or directly in :math:`d(s, a)` when :math:`\chi = 0`), so the
    per-step loop is a few list look-ups: 30,000 steps take a few tens of
    milliseconds.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> from ogahc_nx.envs import ClusterGridMDP, sample_trajectory
    >>> mdp = ClusterGridMDP(20, 7, seed=0)
    >>> T = sample_trajectory(mdp, 1000, epsilon_decay=1e-3, seed=1)
    >>> T.shape, T.dtype
    ((1000, 3), dtype('int64'))
    >>> G = ox.transition_graph(mdp.decode_transitions(T), actions=mdp.actions)
    >>> G.has_node((0, 0))
    True

    References
    ----------
    .. [1] J. H. Metzen, "Online Skill Discovery using Graph-based Clustering",
       JMLR Workshop and Conference Proceedings 24 (EWRL 2012), Section 4.
    """
    rng = seed
    epsilon = epsilon_schedule(n, epsilon_decay)
    S, A = mdp.n_states, mdp.n_actions
    if policy is None:
        policy = mdp.optimal_policy()
    policy = np.asarray(policy)
    if policy.shape != (S,) or not np.issubdtype(policy.dtype, np.integer):
        raise ValueError(f"policy must be an integer array of shape ({S},), got {policy.dtype} {policy.shape}")
    if policy.size and (policy.min() < 0 or policy.max() >= A):
        raise ValueError(f"policy holds an action outside [0, {A})")
    explore = rng.random(n) < epsilon
    random_action = random_integers(rng, A, n)
    u = rng.random(n)
    # the action of step k, or -1 where it is the policy's (known only once s is known)
    chosen = np.where(explore, random_action, -1).tolist()
    pol = policy.tolist()
    s0, st = mdp.start_index, mdp.terminal_index
    states, actions, nexts = [0] * n, [0] * n, [0] * n
    s = s0
    if mdp.chi == 0.0:
        det = mdp.deterministic_successor.ravel().tolist()
        for k in range(n):
            a = chosen[k]
            if a < 0:
                a = pol[s]
            t = det[s * A + a]
            states[k] = s
            actions[k] = a
            nexts[k] = t
            s = s0 if t == st else t
    else:
        succ, cum = mdp._sampling_tables()
        u = u.tolist()
        for k in range(n):
            a = chosen[k]
            if a < 0:
                a = pol[s]
            row = s * A + a
            t = succ[row][bisect_right(cum[row], u[k])]
            states[k] = s
            actions[k] = a
            nexts[k] = t
            s = s0 if t == st else t
    out = np.empty((n, 3), dtype=np.int64)
    out[:, 0] = states
    out[:, 1] = actions
    out[:, 2] = nexts
    return out
