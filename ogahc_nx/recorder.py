r"""A Gymnasium wrapper that records the sample transition graph while any agent runs.

:class:`TransitionRecorder` watches every ``step`` of the environment it wraps and adds
the transition :math:`(s, a, s')` to a sample transition graph (Section 3.1), or hands it
to an online clusterer's ``observe(s, a, s_next)``. The agent is not changed in any way.

This module needs Gymnasium, the ``gym`` extra: ``pip install 'ogahc_nx[gym]'``.
"""
from collections.abc import Hashable

import networkx as nx

from .abstractions import action_abstraction as action_abstraction_fn
from .observations import check_observation_space, state_extractor
from .errors import ParameterError
from .sample_graph import add_transitions
from .validation import check_arguments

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
        ``state_fn(value) -> hashable`` makes a state of an observation (of its entry
        ``state_key`` and components ``dims`` when given). By default observations are
        made hashable as they are: numpy integers become Python ints (the integer
        observations of FrozenLake, CliffWalking and Taxi), numpy arrays and lists
        tuples. Observations that are dictionaries need ``state_key``, ``state_attr`` or
        a ``state_fn``.
    graph : networkx.DiGraph, optional
        Record into this sample transition graph. By default a new, empty one — unless a
        clusterer is given, which keeps its own graph: then :attr:`graph` is None (pass
        ``graph`` to record into a graph as well).
    state_key : hashable, optional
        Read the state from the entry ``obs[state_key]`` of a ``spaces.Dict``
        observation.
    dims : sequence of int, optional
        Keep only these components of a vector observation (e.g. ``[0]``, the position
        of MountainCar).
    state_attr : str, optional
        Read the state from the attribute ``env.unwrapped.<state_attr>`` after every
        reset and step instead of the observation (e.g. MiniGrid's ``"agent_pos"``).
    one_hot : bool, default False
        Observations (after ``state_key`` and ``dims``) are one-hot vectors: the state is
        the index of the one (before ``state_fn``); one that is not one-hot is an error.
    abstraction : callable, optional
        A :class:`~ogahc_nx.GridAbstraction`, a fitted
        :class:`~ogahc_nx.KMeansAbstraction` or any ``obs -> state``, applied last.
    action_abstraction : {"auto", "none", "sign", "grid"} or callable, default "auto"
        Labels of actions (see :func:`ogahc_nx.abstractions.action_abstraction`):
        discrete actions are kept, continuous ones get one label.
    self_loops : {"keep", "drop"}, optional
        Drop transitions whose state does not change. Default ``"drop"`` with an
        ``abstraction`` (staying inside a cell is not a move), else ``"keep"``.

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
    terminal_states : set
        States reached by a step with ``terminated=True`` (also kept in
        ``graph.graph["terminal_states"]``), for
        :func:`ogahc_nx.cluster_with_terminal_states`.
    num_self_loops_dropped : int
        Self-transitions left out (``self_loops="drop"``).

    Raises
    ------
    TypeError
        If ``clusterer`` has no ``observe`` method, ``state_fn`` is not callable, ``graph``
        is not a ``networkx.DiGraph``, or (at a reset or step) a state is not hashable.
    ValueError
        If ``state_key`` or ``dims`` do not fit the observation space (the message names
        the option), or ``state_attr`` is not an attribute of the environment.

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

    A state read from the environment instead of the observation, with the terminal
    state of the episode:

    >>> env = TransitionRecorder(gym.make("FrozenLake-v1", is_slippery=False),
    ...                          state_attr="s")
    >>> _ = env.reset(seed=0)
    >>> for action in [1, 2]:  # down, right: into the hole at row 1, column 1
    ...     _ = env.step(action)
    >>> sorted(env.graph.edges), env.terminal_states
    ([(0, 4), (4, 5)], {5})
    """

    def __init__(self, env, clusterer=None, *, state_fn=None, graph=None, state_key=None,
                 dims=None, state_attr=None, abstraction=None, action_abstraction="auto",
                 self_loops=None, one_hot=False):
        gym.utils.RecordConstructorArgs.__init__(
            self, clusterer=clusterer, state_fn=state_fn, graph=graph, state_key=state_key,
            dims=dims, state_attr=state_attr, abstraction=abstraction,
            action_abstraction=action_abstraction, self_loops=self_loops, one_hot=one_hot,
        )
        gym.Wrapper.__init__(self, env)
        if clusterer is not None and not callable(getattr(clusterer, "observe", None)):
            raise TypeError(
                f"clusterer must have a method observe(s, a, s_next), "
                f"got {type(clusterer).__name__}"
            )
        if graph is not None and not isinstance(graph, nx.DiGraph):
            raise TypeError(f"graph must be a networkx.DiGraph, got {type(graph).__name__}")
        if state_attr is not None and not isinstance(state_attr, str):
            raise ParameterError(f"state_attr must be an attribute name, got {state_attr!r}", "state_attr")
        if state_attr is None:
            check_observation_space(env.observation_space, state_key=state_key, dims=dims)
        elif state_key is not None:
            raise ParameterError("give state_attr or state_key, not both")
        self._extract = state_extractor(state_key=state_key, dims=dims, state_fn=state_fn,
                                        abstraction=abstraction, one_hot=one_hot)
        self._label = action_abstraction_fn(action_abstraction)
        if self_loops is None:
            self_loops = "keep" if abstraction is None else "drop"
        check_arguments("TransitionRecorder", self_loops=self_loops)
        if graph is None and clusterer is None:
            graph = nx.DiGraph()
        if graph is not None:
            graph.graph.setdefault("actions", set())
        self.graph = graph
        self.clusterer = clusterer
        self.state_fn = state_fn
        self.state_attr = state_attr
        self.abstraction = abstraction
        self.self_loops = self_loops
        self.num_transitions = 0
        self.num_self_loops_dropped = 0
        self.episode_count = 0
        self.terminal_states = set()
        self._state = None

    def _to_state(self, obs):
        if self.state_attr is not None:
            try:
                obs = getattr(self.env.unwrapped, self.state_attr)
            except AttributeError:
                raise ParameterError(
                    f"state_attr={self.state_attr!r}: the environment "
                    f"{type(self.env.unwrapped).__name__} has no such attribute", "state_attr"
                ) from None
        return self._extract(obs)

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
        if terminated:
            self.terminal_states.add(s_next)
            if self.graph is not None:
                self.graph.graph.setdefault("terminal_states", set()).add(s_next)
        if s is not None:  # None only if stepped before any reset (Gymnasium forbids it)
            a = self._label(action)
            if not isinstance(a, Hashable):
                raise TypeError(f"action {action!r} is not hashable")
            if self.self_loops == "drop" and s == s_next:
                self.num_self_loops_dropped += 1
            else:
                if self.graph is not None:
                    add_transitions(self.graph, ((s, a, s_next),))
                if self.clusterer is not None:
                    self.clusterer.observe(s, a, s_next)
                self.num_transitions += 1
        self._state = s_next
        return obs, reward, terminated, truncated, info
