r"""A Gymnasium wrapper that records the sample transition graph while any agent runs.

:class:`TransitionRecorder` watches every ``step`` of the environment it wraps and adds
the transition :math:`(s, a, s')` to a sample transition graph (Section 3.1), or hands it
to an online clusterer's ``observe(s, a, s_next)``. The agent is not changed in any way.

This module needs Gymnasium, the ``gym`` extra: ``pip install 'ogahc_nx[gym]'``.
"""
from collections.abc import Hashable, Mapping

import networkx as nx

from .io.coding import hashable as _hashable
from .sample_graph import add_transitions

try:
    import gymnasium as gym
except ImportError:  # pragma: no cover - exercised only without the extra
    raise ImportError(
        "ogahc_nx.recorder needs gymnasium: pip install 'ogahc_nx[gym]'"
    ) from None

__all__ = ["TransitionRecorder"]


class TransitionRecorder(gym.Wrapper, gym.utils.RecordConstructorArgs):
    r"""Record the transitions of an environment into a sample transition graph.

    Every ``step(action)`` between two resets adds the transition
    ``(state_fn(obs), action, state_fn(next_obs))`` — to :attr:`graph`, and to
    ``clusterer.observe(s, a, s_next)`` when a clusterer is given. The step that ends an
    episode (``terminated`` or ``truncated``) is recorded like any other; ``reset`` starts
    a new episode, so no transition links the last state of one episode to the first of
    the next.

    Parameters
    ----------
    env : gymnasium.Env
        The environment to watch.
    clusterer : object, optional
        An online clusterer such as :class:`ogahc_nx.OGAHC`: anything with a method
        ``observe(s, a, s_next)``, called once per step.
    state_fn : callable, optional
        ``state_fn(obs) -> hashable`` makes a state of an observation. By default
        observations are made hashable as they are: numpy integers become Python ints (the
        integer observations of FrozenLake, CliffWalking and Taxi), numpy arrays and lists
        tuples. Observations that are dictionaries need a ``state_fn``.
    graph : networkx.DiGraph, optional
        Record into this sample transition graph. By default a new, empty one — unless a
        clusterer is given, which keeps its own graph: then :attr:`graph` is None (pass
        ``graph`` to record into a graph as well).

    Attributes
    ----------
    graph : networkx.DiGraph or None
        The sample transition graph recorded so far (``"action_counts"`` attributes as
        built by :func:`~ogahc_nx.transition_graph`).
    clusterer : object or None
        The clusterer fed.
    num_transitions : int
        Transitions recorded since the wrapper was made.
    episode_count : int
        Resets seen since the wrapper was made.

    Raises
    ------
    TypeError
        If ``clusterer`` has no ``observe`` method, ``state_fn`` is not callable, ``graph``
        is not a ``networkx.DiGraph``, or (at a reset or step) a state is not hashable.

    See Also
    --------
    ogahc_nx.io.from_episodes : the same graph from recorded episodes.

    Notes
    -----
    Actions are made hashable like observations (numpy integers become ints, arrays
    tuples). Stepping on after ``terminated``/``truncated`` without a reset records those
    transitions too (what they mean is up to the environment).

    Examples
    --------
    >>> import gymnasium as gym
    >>> from ogahc_nx.recorder import TransitionRecorder
    >>> env = TransitionRecorder(gym.make("FrozenLake-v1", is_slippery=False))
    >>> obs, info = env.reset(seed=0)
    >>> for action in [2, 2, 1]:  # right, right, down
    ...     obs, reward, terminated, truncated, info = env.step(action)
    >>> sorted(env.graph.edges(data="action_counts"))
    [(0, 1, {2: 1}), (1, 2, {2: 1}), (2, 6, {1: 1})]
    >>> env.num_transitions
    3
    """

    def __init__(self, env, clusterer=None, *, state_fn=None, graph=None):
        gym.utils.RecordConstructorArgs.__init__(
            self, clusterer=clusterer, state_fn=state_fn, graph=graph
        )
        gym.Wrapper.__init__(self, env)
        if clusterer is not None and not callable(getattr(clusterer, "observe", None)):
            raise TypeError(
                f"clusterer must have a method observe(s, a, s_next), "
                f"got {type(clusterer).__name__}"
            )
        if state_fn is not None and not callable(state_fn):
            raise TypeError(f"state_fn must be callable, got {state_fn!r}")
        if graph is not None and not isinstance(graph, nx.DiGraph):
            raise TypeError(f"graph must be a networkx.DiGraph, got {type(graph).__name__}")
        if graph is None and clusterer is None:
            graph = nx.DiGraph()
        if graph is not None:
            graph.graph.setdefault("actions", set())
        self.graph = graph
        self.clusterer = clusterer
        self.state_fn = state_fn
        self.num_transitions = 0
        self.episode_count = 0
        self._state = None

    def _to_state(self, obs):
        if self.state_fn is not None:
            s = self.state_fn(obs)
            if not isinstance(s, Hashable):
                raise TypeError(f"state_fn must return a hashable state, got {s!r}")
            return s
        if isinstance(obs, Mapping):
            raise TypeError(
                f"observations are dictionaries (keys {sorted(map(str, obs))}); "
                "pass state_fn to turn them into hashable states"
            )
        s = _hashable(obs)
        if not isinstance(s, Hashable):
            raise TypeError(
                f"observation {obs!r} is not hashable; pass state_fn to turn it into a state"
            )
        return s

    def reset(self, *, seed=None, options=None):
        """Reset the environment and start a new episode (no transition is recorded)."""
        obs, info = super().reset(seed=seed, options=options)
        self._state = self._to_state(obs)
        self.episode_count += 1
        return obs, info

    def step(self, action):
        """Step the environment and record ``(s, action, s_next)``."""
        obs, reward, terminated, truncated, info = super().step(action)
        s_next = self._to_state(obs)
        s = self._state
        if s is not None:  # None only if stepped before any reset (Gymnasium forbids it)
            a = _hashable(action)
            if not isinstance(a, Hashable):
                raise TypeError(f"action {action!r} is not hashable")
            if self.graph is not None:
                add_transitions(self.graph, ((s, a, s_next),))
            if self.clusterer is not None:
                self.clusterer.observe(s, a, s_next)
            self.num_transitions += 1
        self._state = s_next
        return obs, reward, terminated, truncated, info
