r"""The two-level agent of Section 5, learning by 1-step intra-option Q-learning.

Lower level: the skills (:class:`~ogahc_nx.agents.options.SkillOption`, made from skill
prototypes) and the *prototype option* :math:`o_0`, which may be invoked in every state,
terminates in every state with probability :math:`\beta_0 = 0.01` and learns from the
external reward. Upper level: a greedy policy over the options available in the current
state; it never picks a primitive action itself (the action space is *abstracted*, not
augmented).

The task :math:`k` is part of the state of the upper level and of the prototype option
(both learn from the task's external reward); skills see the environment state
:math:`s` only, so they transfer between tasks.

Update rules
------------
After every primitive transition :math:`(s, a, r, s')` in task :math:`k` (``done``:
:math:`s'` ended the episode), with step size :math:`\alpha` and discount
:math:`\gamma`, all of the following are applied, every target computed from the values
before the transition:

*Prototype option* (Q-learning on the external reward):

.. math::
    Q_0(k, s, a) \leftarrow Q_0(k, s, a)
        + \alpha \left[ r + \gamma \max_{a'} Q_0(k, s', a') - Q_0(k, s, a) \right]

with the bracketed max replaced by 0 when ``done``.

*Skills* (intra-option: every skill :math:`o` with :math:`s \in I_o` learns from the
transition, whichever option took it), with the pseudo reward
:math:`r_o = R_o(s, a, r, s') = r` if :math:`s'` is in the skill's region, else
:math:`r + r_p`:

.. math::
    Q_o(s, a) \leftarrow Q_o(s, a) + \alpha \left[ r_o
        + \gamma \, (1 - \beta_o(s')) \max_{a'} Q_o(s', a') - Q_o(s, a) \right]

(:math:`\beta_o(s') = 0` for :math:`s' \in I_o`, else 1). The end of an episode does not
cut the skill's bootstrap: it belongs to the task, which skills ignore.

*Upper level* (intra-option Q-learning of option values, Precup 2000; Sutton, Precup &
Singh 1999): every option :math:`o` available in :math:`s` whose greedy policy is
consistent with :math:`a` (:math:`a \in \arg\max_{a'} Q_o(s, a')`, which always holds for
the executing option) is updated as

.. math::
    Q_U(k, s, o) &\leftarrow Q_U(k, s, o)
        + \alpha \left[ r + \gamma \, U(k, s', o) - Q_U(k, s, o) \right], \\
    U(k, s', o) &= (1 - \beta_o(s')) \, Q_U(k, s', o)
        + \beta_o(s') \max_{o' : s' \in I_{o'}} Q_U(k, s', o'),

and :math:`U = 0` when ``done``.

Action values start at ``q_init`` (0: optimistic for rewards of -1 per step); policies
are greedy with ties broken uniformly at random, which with optimistic values is the
only exploration.

When the options change (a skill appears, or its initiation set changes), an upper-level
value :math:`Q_U(k, s, o)` of a pair that was not available before starts, by default,
from the value of the prototype option there, :math:`Q_U(k, s, o_0)`, in every task
(``option_init="prototype"``): the agent neither abandons a learnt policy for an
optimistic 0 nor shuns the new skill. ``option_init="q_init"`` starts it from
``q_init`` instead. The paper's settings are :math:`\gamma = 0.99`, :math:`\alpha = 1`,
:math:`r_p = -100`, :math:`\beta_0 = 0.01`.
"""
from collections.abc import Mapping

import numpy as np
from networkx.utils import create_py_random_state

from ..validation import check_arguments

from .options import SkillOption

__all__ = ["HierarchicalAgent", "PROTOTYPE_OPTION"]

#: Index of the prototype option among the agent's options.
PROTOTYPE_OPTION = 0



class HierarchicalAgent:
    r"""Two-level agent: upper level over options, skills and a prototype option below.

    Parameters
    ----------
    n_states : int
        States are the integers ``0 .. n_states - 1``.
    n_actions : int
        Primitive actions are ``0 .. n_actions - 1``.
    n_tasks : int, default 1
        Tasks are ``0 .. n_tasks - 1`` (a state dimension of the upper level and the
        prototype option).
    gamma : float, default 0.99
    alpha : float, default 1.0
    beta : float, default 0.01
        Termination probability of the prototype option in every state.
    q_init : float, default 0.0
        Initial value of every action value and of the option values at the start.
    option_init : {"prototype", "q_init"}, default "prototype"
        Initial upper-level value of a (state, option) pair that becomes available when
        the options change: the prototype option's value in that state and task, or
        ``q_init`` (module docstring).
    seed : int, random.Random or None
        Tie-breaking and prototype-option terminations.

    Attributes
    ----------
    skills : list of SkillOption
        Option ``i + 1`` is ``skills[i]``; option 0 is the prototype option. Skills are
        only ever added or changed.

    Examples
    --------
    A chain 0 - 1 - 2 with actions left (0) and right (1); the goal is state 2:

    >>> from ogahc_nx.agents import HierarchicalAgent
    >>> next_state = [[0, 1], [0, 2], [2, 2]]
    >>> agent = HierarchicalAgent(3, 2, seed=1)
    >>> lengths = [agent.run_episode(next_state, 0, 0, 2)[1] for _ in range(10)]
    >>> lengths[-1]  # greedy and optimal after a few episodes
    2
    >>> agent.prototype_q[0].round(2).tolist()
    [[-2.97, -1.99], [-1.99, -1.0], [0.0, 0.0]]
    """

    def __init__(
        self, n_states, n_actions, n_tasks=1, *, gamma=0.99, alpha=1.0, beta=0.01, q_init=0.0,
        option_init="prototype", seed=None
    ):
        p = check_arguments("HierarchicalAgent", n_states=n_states, n_actions=n_actions,
                            n_tasks=n_tasks, gamma=gamma, alpha=alpha, beta=beta, q_init=q_init,
                            option_init=option_init)
        self.n_states, self.n_actions, self.n_tasks = p["n_states"], p["n_actions"], p["n_tasks"]
        self.gamma, self.alpha, self.beta, self.q_init = p["gamma"], p["alpha"], p["beta"], p["q_init"]
        self.option_init = option_init
        self.rng = create_py_random_state(seed)
        n = self.n_states * self.n_tasks
        self._qp = [[self.q_init] * self.n_actions for _ in range(n)]
        self._qu = [[self.q_init] for _ in range(n)]
        self._avail = [[PROTOTYPE_OPTION] for _ in range(self.n_states)]
        self._succ = [[-1] * self.n_actions for _ in range(self.n_states)]  # last successors
        self.skills = []
        self._by_key = {}

    # ------------------------------------------------------------------ options
    @property
    def n_options(self):
        """Number of options, the prototype option included."""
        return 1 + len(self.skills)

    def set_skills(self, skills):
        """Add new skills and update changed ones; skills not mentioned are kept.

        Parameters
        ----------
        skills : mapping
            ``{key: SkillPrototype}``; a key seen before updates that skill's prototype
            (its option values are kept, and its action values too, except those learnt
            from failing the old objective by a move whose last observed successor is
            inside the new region, see :meth:`SkillOption.set_prototype`), a new key
            adds an option whose action values start at ``q_init``. Upper-level values
            of newly available (state, option) pairs start as ``option_init`` says.

        Returns
        -------
        int
            The number of options added.
        """
        if not isinstance(skills, Mapping):
            raise TypeError(f"skills must be a mapping {{key: SkillPrototype}}, got {type(skills).__name__}")
        added = changed = 0
        for key, prototype in skills.items():
            option = self._by_key.get(key)
            if option is None:
                option = SkillOption(key, prototype, self.n_states, self.n_actions, q_init=self.q_init)
                self._by_key[key] = option
                self.skills.append(option)
                added += 1
            elif option.prototype is not prototype:
                if option.prototype != prototype:
                    option.set_prototype(prototype, forget_failures=True, successors=self._succ)
                changed += 1
        if added:
            q_init = self.q_init
            for row in self._qu:
                row.extend([q_init] * added)
        if added or changed:
            avail = [[PROTOTYPE_OPTION] for _ in range(self.n_states)]
            for i, option in enumerate(self.skills, start=1):
                for s, inside in enumerate(option.initiation):
                    if inside:
                        avail[s].append(i)
            if self.option_init == "prototype":
                n, qu = self.n_states, self._qu
                for s, (old, new) in enumerate(zip(self._avail, avail)):
                    fresh = set(new).difference(old)
                    for k in range(self.n_tasks) if fresh else ():
                        row = qu[k * n + s]
                        for o in fresh:
                            row[o] = row[PROTOTYPE_OPTION]
            self._avail = avail
        return added

    def available_options(self, s):
        """Options that may be invoked in state ``s`` (0 is the prototype option)."""
        return list(self._avail[s])

    # ------------------------------------------------------------------ acting
    def choose_option(self, task, s):
        """Greedy upper-level choice among the options available in ``s``."""
        q = self._qu[task * self.n_states + s]
        avail = self._avail[s]
        if len(avail) == 1:
            return avail[0]
        values = [q[o] for o in avail]
        return avail[_greedy(values, self.rng.random)]

    def choose_action(self, task, s, option):
        """Greedy action of ``option`` in ``s``."""
        row = self._qp[task * self.n_states + s] if option == 0 else self.skills[option - 1].q[s]
        return _greedy(row, self.rng.random)

    def terminates(self, option, s_next):
        r"""Sample whether ``option`` terminates in ``s_next`` (:math:`\beta_o(s')`)."""
        if option == 0:
            return self.rng.random() < self.beta
        return not self.skills[option - 1].initiation[s_next]

    # ------------------------------------------------------------------ learning
    def learn(self, task, s, a, r, s_next, done):
        r"""Apply all intra-option updates for one transition (module docstring).

        Parameters
        ----------
        task : int
        s, a, s_next : int
            State, action and successor state.
        r : float
            External reward.
        done : bool
            Whether ``s_next`` ended the episode.

        Examples
        --------
        One update by hand: :math:`\alpha = 0.5`, :math:`\gamma = 0.9`, reward -1 from
        state 0 to state 1, all values 0, so every target is -1:

        >>> from ogahc_nx.agents import HierarchicalAgent
        >>> agent = HierarchicalAgent(3, 2, alpha=0.5, gamma=0.9)
        >>> agent.learn(0, 0, 1, -1.0, 1, False)
        >>> agent.prototype_q[0, 0].tolist(), agent.upper_q[0, 0].tolist()
        ([0.0, -0.5], [-0.5])
        """
        n = self.n_states
        ks = task * n + s
        ks2 = task * n + s_next
        gamma, alpha = self.gamma, self.alpha
        qu = self._qu[ks]
        qu2 = self._qu[ks2]
        if ks2 == ks:
            qu2 = qu2[:]
        qp = self._qp
        self._succ[s][a] = s_next
        row = qp[ks]
        consistent = row[a] >= max(row)
        if done:
            row[a] += alpha * (r - row[a])
            vmax2 = 0.0
        else:
            row[a] += alpha * (r + gamma * max(qp[ks2]) - row[a])
            avail2 = self._avail[s_next]
            vmax2 = max([qu2[o] for o in avail2]) if len(avail2) > 1 else qu2[0]
        if consistent:
            u = 0.0 if done else (1.0 - self.beta) * qu2[0] + self.beta * vmax2
            qu[0] += alpha * (r + gamma * u - qu[0])
        avail = self._avail[s]
        if len(avail) > 1:
            skills = self.skills
            for o in avail[1:]:
                skill = skills[o - 1]
                q = skill.q
                row = q[s]
                consistent = row[a] >= max(row)
                cont = skill.initiation[s_next]
                r_o = r if skill.region[s_next] else r + skill.r_p
                if cont:
                    row[a] += alpha * (r_o + gamma * max(q[s_next]) - row[a])
                else:
                    row[a] += alpha * (r_o - row[a])
                if consistent:
                    u = 0.0 if done else (qu2[o] if cont else vmax2)
                    qu[o] += alpha * (r + gamma * u - qu[o])

    def run_episode(self, next_state, task, start, goal, *, reward=-1.0, max_steps=100_000, discovery=None,
                    slip=0.0, env_random=None):
        """Act and learn for one episode in a (possibly slippery) grid environment.

        Parameters
        ----------
        next_state : sequence of sequences of int
            ``next_state[s][a]``: the successor of ``s`` under ``a`` (a list of lists is
            fastest; a numpy array works too).
        task, start, goal : int
            The episode ends when ``goal`` is reached (or after ``max_steps`` steps).
        reward : float, default -1.0
            The external reward of every step.
        max_steps : int, default 100000
        discovery : SkillDiscovery, optional
            Fed every transition; when it reports new or changed skills they are given to
            :meth:`set_skills` at once.
        slip : float, default 0.0
            With this probability a step executes a uniformly random action (possibly
            the chosen one) instead of the chosen one; the agent and the discovery
            strategy see the chosen action. Drawn as in
            :meth:`ogahc_nx.envs.FourRoomMaze.step`.
        env_random : callable, optional
            The environment's random numbers in [0, 1) for the slips (e.g. the
            ``random`` method of a seeded :class:`random.Random`); needed when
            ``slip > 0``.

        Returns
        -------
        total_reward : float
        n_steps : int
        """
        slip = check_arguments("HierarchicalAgent.run_episode", slip=slip)["slip"]
        if slip and env_random is None:
            raise ValueError("slip > 0 needs env_random, the environment's random numbers")
        n_actions = self.n_actions
        rng = self.rng.random
        learn = self.learn
        observe = discovery.observe if discovery is not None else None
        beta = self.beta
        n = self.n_states
        qp = self._qp
        s = start
        o = self.choose_option(task, s)
        total = 0.0
        steps = 0
        base = task * n
        while True:
            row = qp[base + s] if o == 0 else self.skills[o - 1].q[s]
            a = _greedy(row, rng)
            if slip and env_random() < slip:
                s_next = next_state[s][int(env_random() * n_actions)]
            else:
                s_next = next_state[s][a]
            done = s_next == goal
            learn(task, s, a, reward, s_next, done)
            total += reward
            steps += 1
            if observe is not None and observe(s, a, s_next, done):
                self.set_skills(discovery.skills)
            if done or steps >= max_steps:
                return total, steps
            if o == 0:
                if rng() < beta:
                    o = self.choose_option(task, s_next)
            elif not self.skills[o - 1].initiation[s_next]:
                o = self.choose_option(task, s_next)
            s = s_next

    # ------------------------------------------------------------------ values
    @property
    def prototype_q(self):
        """Prototype option's action values, shape ``(n_tasks, n_states, n_actions)``."""
        return np.array(self._qp, dtype=np.float64).reshape(self.n_tasks, self.n_states, self.n_actions)

    @property
    def upper_q(self):
        """Option values, shape ``(n_tasks, n_states, n_options)`` (a copy)."""
        return np.array(self._qu, dtype=np.float64).reshape(self.n_tasks, self.n_states, self.n_options)


def _greedy(values, random):
    """Index of a maximal value, ties broken uniformly with ``random()``."""
    m = max(values)
    if values.count(m) == 1:
        return values.index(m)
    ties = [i for i, v in enumerate(values) if v == m]
    return ties[int(random() * len(ties))]

