"""Local Graph Partitioning as a skill discovery strategy (``"lgp"``): one skill per subgoal.

:class:`LGPDiscovery` wraps :class:`ogahc_nx.lgp.LocalGraphPartitioning` in the
:class:`~ogahc_nx.agents.strategy.SkillDiscovery` interface of the other strategies
(:mod:`ogahc_nx.agents.discovery`, which re-exports it).
"""
from ..lgp import LocalGraphPartitioning
from ..skills import SkillPrototype
from ..validation import PAPER_PSI, check_arguments
from .strategy import SkillDiscovery

__all__ = ["LGPDiscovery"]


class LGPDiscovery(SkillDiscovery):
    r"""Local Graph Partitioning skill discovery: one skill per LGP subgoal.

    The skill for subgoal :math:`g` with initiation set :math:`I_g` (see
    :class:`ogahc_nx.lgp.LocalGraphPartitioning`: the states of the opposite block of the
    cuts that made :math:`g` a hit, closer to :math:`g` than the option lag) is the
    prototype with target :math:`\{g\}`, region :math:`I_g \cup \{g\}`: it terminates
    on reaching :math:`g` (reward ``r``) or on leaving the region (reward
    :math:`r + r_p`). Its key is ``("subgoal", g)``. As in L-Cut, the skill is made once,
    when the subgoal appears, and never changes.

    Parameters
    ----------
    t_o : int, default 10
        Minimum number of visits of a subgoal (varied from 1 to 30).
    t_p, psi, l_o, h, update_frequency
        See :class:`~ogahc_nx.lgp.LocalGraphPartitioning` (defaults are Section 5's:
        0.2, -0.075, 20, 1000, 250). ``psi`` has the package's sign: a cut is accepted
        when :math:`-\hat N_{cut} > \psi`; the old ``psi=0.075`` works, with a
        ``DeprecationWarning``.
    r_p : float, default -100.0
    terminal_skills : bool, default False
        Also make a skill for every terminal state :math:`s_t` (a state in which an
        episode ended), as Metzen (2012, Section 3.5) does for the clusterings: key
        ``("terminal", s_t)``, target :math:`\{s_t\}`, initiation set the states less
        than :math:`l_o` hops from :math:`s_t` in the local graph
        (:meth:`~ogahc_nx.lgp.LocalGraphPartitioning.near`; there is no cut, so no
        opposite block), region that set plus :math:`s_t`. It is made, and fixed, at the
        first LGP update at which :math:`s_t` has been visited at least ``t_o`` times and
        lies in the window. Neither Şimşek et al. (2005) nor Metzen (2012) says that LGP
        has such skills (the default, ``False``, is L-Cut's bottleneck skills only); on the
        four-room maze they carry most of the gain of the predefined skills, so this
        option tells how much of LGP's gap is the missing terminal-state skills.

    Examples
    --------
    >>> from ogahc_nx.agents import LGPDiscovery
    >>> left, right = [0, 1, 2, 3, 4, 3, 2, 1], [5, 6, 7, 8, 9, 8, 7, 6]
    >>> path = left * 12 + [0, 1, 2, 3, 4] + right * 12 + [5, 4, 3, 2, 1, 0]
    >>> d = LGPDiscovery(t_o=1, h=202, update_frequency=202, l_o=3)
    >>> changed = [d.observe(s, 0, t) for s, t in zip(path, path[1:])]
    >>> {k: sorted(p.initiation_set) for k, p in d.skills.items()}
    {('subgoal', 4): [5, 6], ('subgoal', 5): [3, 4]}
    """

    name = "lgp"

    def __init__(
        self, *, t_o=10, t_p=0.2, psi=PAPER_PSI, l_o=20, h=1000, update_frequency=250, r_p=-100.0,
        terminal_skills=False
    ):
        super().__init__()
        self.r_p = check_arguments("SkillLibrary", r_p=r_p)["r_p"]
        self.lgp = LocalGraphPartitioning(t_o=t_o, t_p=t_p, psi=psi, l_o=l_o, h=h, update_frequency=update_frequency)
        self.terminal_skills = bool(terminal_skills)
        self._pending_terminals = []  # terminal states without a skill, in order of first encounter

    def observe(self, s, a, s_next, done=False):
        self.n_steps += 1
        if done and self.terminal_skills and ("terminal", s_next) not in self.skills \
                and s_next not in self._pending_terminals:
            self._pending_terminals.append(s_next)
        new = self.lgp.observe(s, a, s_next, done)
        if new is None:
            return False
        changed = False
        for g in new:
            initiation = self.lgp.subgoals[g]
            target = frozenset([g])
            self.skills[("subgoal", g)] = SkillPrototype(
                "subgoal", (), initiation, target, initiation | target, self.r_p
            )
            changed = True
        if self._pending_terminals:
            changed |= self._make_terminal_skills()
        return self._changed() if changed else False

    def _make_terminal_skills(self):
        """Skills for the pending terminal states that are due (see ``terminal_skills``)."""
        made = False
        for s_t in list(self._pending_terminals):
            if self.lgp.visits.get(s_t, 0) < self.lgp.t_o:
                continue
            initiation = self.lgp.near(s_t)
            if not initiation:
                continue
            target = frozenset([s_t])
            self.skills[("terminal", s_t)] = SkillPrototype(
                "terminal", (), initiation, target, initiation | target, self.r_p, s_t
            )
            self._pending_terminals.remove(s_t)
            made = True
        return made
