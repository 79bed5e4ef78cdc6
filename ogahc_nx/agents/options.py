r"""Options over integer states: skills made from skill prototypes.

A skill prototype (:class:`ogahc_nx.SkillPrototype`) fixes an option's initiation set
:math:`I_o`, termination :math:`\beta_o` and pseudo reward :math:`R_o`; the option's
policy :math:`\pi_o` is learnt. :class:`SkillOption` holds the prototype as lookup tables
over the state indices ``0 .. n_states - 1`` together with the skill's action values
:math:`Q_o(s, a)`, so that the agent's inner loop does no set or graph work.

When a re-clustering changes a skill's prototype, :meth:`SkillOption.set_prototype`
swaps the tables: the skill (its key and its option values at the upper level) stays,
it never disappears. For a changed prototype the agent forgets the action values that
were learnt from failing the old objective by a move that now stays inside the region:
they could trap a greedy policy (see :meth:`SkillOption.set_prototype`); all other
values are kept.
"""
from numbers import Integral

import numpy as np

from ..validation import check_arguments

__all__ = ["SkillOption"]


class SkillOption:
    r"""A skill: a skill prototype over integer states plus its action values.

    Parameters
    ----------
    key : hashable
        The skill's stable identity (given by the discovery strategy).
    prototype : SkillPrototype
        Its states must be integers in ``range(n_states)``; others are ignored.
    n_states, n_actions : int
    q_init : float, default 0.0
        Initial action value (0 is optimistic for rewards of -1 per step).

    Attributes
    ----------
    initiation : list of bool
        ``initiation[s]``: :math:`s \in I_o`; :math:`\beta_o(s) = 0` there and 1 elsewhere.
    region : list of bool
        ``region[s]``: leaving the region costs the penalty :math:`r_p`.
    q : list of lists
        ``q[s][a]`` = :math:`Q_o(s, a)` (plain lists: fast scalar access).

    Examples
    --------
    >>> from ogahc_nx.skills import SkillPrototype
    >>> from ogahc_nx.agents.options import SkillOption
    >>> p = SkillPrototype("terminal", (0,), frozenset({0, 1}), frozenset({2}),
    ...                    frozenset({0, 1, 2}), -100.0, 2)
    >>> o = SkillOption("to-2", p, n_states=4, n_actions=2)
    >>> o.initiation, o.region
    ([True, True, False, False], [True, True, True, False])
    >>> o.termination(1), o.termination(2)
    (0.0, 1.0)
    >>> o.pseudo_reward(-1.0, 2), o.pseudo_reward(-1.0, 3)
    (-1.0, -101.0)
    >>> o.q_values.shape
    (4, 2)
    """

    __slots__ = ("key", "prototype", "initiation", "region", "r_p", "q", "q_init", "n_states", "n_actions")

    def __init__(self, key, prototype, n_states, n_actions, *, q_init=0.0):
        self.key = key
        p = check_arguments("SkillOption", n_states=n_states, n_actions=n_actions)
        self.n_states, self.n_actions = p["n_states"], p["n_actions"]
        self.q_init = float(q_init)
        self.q = [[self.q_init] * self.n_actions for _ in range(self.n_states)]
        self.prototype = None
        self.set_prototype(prototype)

    def set_prototype(self, prototype, *, forget_failures=False, successors=None):
        """Use a new prototype (after a re-clustering).

        With ``forget_failures=True`` action values at or below the old penalty ``r_p``
        restart from ``q_init``. Such a value was learnt from leaving the old region (an
        exit is worth ``r + r_p``; with the paper's r = -1, gamma = 0.99 and r_p = -100,
        wandering inside the region forever is worth more than -100). Under the new
        prototype the same move may lead into the region or to the target, but a greedy
        policy would never try it again: the skill would be trapped.

        ``successors[s][a]`` (the last observed successor of ``s`` under ``a``, negative
        if none) restricts the forgetting to the moves whose successor is inside the new
        region: an exit that still leaves the region keeps its value, so the skill does
        not retry it. Without ``successors`` every failure value is forgotten. All other
        values are kept, so a skill whose region only grows keeps what it learnt.
        """
        if forget_failures and self.prototype is not None:
            floor, q_init = self.r_p, self.q_init
            region = _mask(prototype.region, self.n_states)
            for s, row in enumerate(self.q):
                for a, value in enumerate(row):
                    if value <= floor:
                        if successors is not None:
                            t = successors[s][a]
                            if t < 0 or not region[t]:
                                continue
                        row[a] = q_init
        n = self.n_states
        self.prototype = prototype
        self.initiation = _mask(prototype.initiation_set, n)
        self.region = _mask(prototype.region, n)
        self.r_p = float(prototype.r_p)

    def termination(self, s):
        r""":math:`\beta_o(s)`: 0 in the initiation set, 1 elsewhere."""
        return 0.0 if self.initiation[s] else 1.0

    def pseudo_reward(self, r, s_next):
        r""":math:`R_o`: the reward ``r``, plus :math:`r_p` when ``s_next`` leaves the region."""
        return r if self.region[s_next] else r + self.r_p

    @property
    def q_values(self):
        """The action values as a ``(n_states, n_actions)`` float64 array (a copy)."""
        return np.array(self.q, dtype=np.float64)

    def __repr__(self):
        return f"SkillOption({self.key!r}, |I|={sum(self.initiation)})"


def _mask(states, n):
    mask = [False] * n
    for s in states:
        if isinstance(s, Integral) and 0 <= s < n:
            mask[s] = True
    return mask

