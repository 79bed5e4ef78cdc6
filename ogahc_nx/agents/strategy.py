"""The interface of the skill discovery strategies: :class:`SkillDiscovery`.

Every strategy of :mod:`ogahc_nx.agents.discovery` (and LGP's, in
:mod:`ogahc_nx.agents.lgp_discovery`) subclasses :class:`SkillDiscovery`, which
:mod:`ogahc_nx.agents.discovery` and :mod:`ogahc_nx.agents` re-export. The
strategies check their arguments with :mod:`ogahc_nx.validation`.
"""
__all__ = ["SkillDiscovery"]


class SkillDiscovery:
    """The strategy interface: fed transitions, it maintains ``skills``.

    A strategy subclasses this class, sets ``name`` and overrides :meth:`observe`
    (counting ``n_steps`` and calling ``self._changed()`` when ``skills`` changed). The
    base class itself discovers nothing.

    Attributes
    ----------
    skills : dict
        ``{key: SkillPrototype}`` in order of first appearance.
    n_steps : int
        Transitions observed.
    events : list of (int, int)
        ``(step, number of skills)`` after every change of ``skills``.

    See Also
    --------
    make_discovery : A strategy by name.

    Examples
    --------
    Every strategy is fed the same way, one transition at a time:

    >>> from ogahc_nx.agents import SkillDiscovery, make_discovery
    >>> d = make_discovery("none")
    >>> isinstance(d, SkillDiscovery)
    True
    >>> [d.observe(s, 0, s + 1, done=s == 2) for s in range(3)]
    [False, False, False]
    >>> d.n_steps, d.skills, d.events
    (3, {}, [])
    """

    name = None

    def __init__(self):
        self.skills = {}
        self.n_steps = 0
        self.events = []

    def observe(self, s, a, s_next, done=False):
        """Record a transition; return True if ``skills`` changed.

        Parameters
        ----------
        s, a, s_next : hashable
            State, action and successor state of the transition.
        done : bool, default False
            Whether the episode ended in ``s_next`` (a terminal state).

        Returns
        -------
        bool
            True if ``skills`` has new or changed entries.
        """
        self.n_steps += 1
        return False

    def _changed(self):
        self.events.append((self.n_steps, len(self.skills)))
        return True

    def __repr__(self):
        return f"{type(self).__name__}({len(self.skills)} skills after {self.n_steps} steps)"

