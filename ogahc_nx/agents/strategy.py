"""The interface of the skill discovery strategies: :class:`SkillDiscovery`.

Every strategy of :mod:`ogahc_nx.agents.discovery` (and LGP's, in
:mod:`ogahc_nx.agents.lgp_discovery`) subclasses :class:`SkillDiscovery`, which
:mod:`ogahc_nx.agents.discovery` and :mod:`ogahc_nx.agents` re-export;
:func:`check_real` is the argument check the strategies share.
"""
from numbers import Real

__all__ = ["SkillDiscovery", "check_real"]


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


def check_real(name, value, *, low=-float("inf")):
    """``value`` as a float, checked to be a real number (not NaN, not a bool) >= ``low``.

    Parameters
    ----------
    name : str
        The argument's name, for the error message.
    value : object
        The value given.
    low : float, default -inf
        The smallest value allowed.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        Naming the argument and the value.

    Examples
    --------
    >>> from ogahc_nx.agents.strategy import check_real
    >>> check_real("rho", 10)
    10.0
    >>> check_real("rho", -1, low=0.0)
    Traceback (most recent call last):
    ...
    ValueError: rho must be a real number >= 0.0, got -1
    """
    if isinstance(value, bool) or not isinstance(value, Real) or value != value or value < low:
        raise ValueError(f"{name} must be a real number >= {low}, got {value!r}")
    return float(value)
