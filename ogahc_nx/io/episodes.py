r"""Episodes: episode rows of a file, and episode records shaped like Minari's.

An episode is a run of time steps :math:`s_0, a_0, s_1, a_1, \dots, s_T`; its transitions
are :math:`(s_t, a_t, s_{t+1})`. Two shapes are understood:

* **episode rows** of a transition file (one row per time step and an episode column,
  read by :func:`~ogahc_nx.io.read_transitions` with ``episode=``): :class:`EpisodeRows`
  pairs consecutive rows of the same episode, chunk by chunk;
* **episode records** shaped like Minari's ``EpisodeData`` (``observations`` with one
  more entry than ``actions``): :func:`episode_transitions` and :func:`from_episodes`,
  so Minari data sets load without Minari being a dependency.
"""
from collections.abc import Hashable, Mapping

import networkx as nx
import numpy as np

from ..sample_graph import add_counts, add_transitions
from ..errors import ParameterError
from ..observations import hashable
from .chunks import shown

__all__ = ["episode_transitions", "from_episodes"]

_MISSING_ACTION = (
    "missing action before the end of the episode (only the last row of an episode may "
    "lack an action)"
)


class EpisodeRows:
    """Pairs consecutive rows of an episode into transitions, across chunks.

    Internal to :mod:`ogahc_nx.io`: the reader hands each chunk's coded columns to
    :meth:`pair`. The last row of each chunk is carried over to the next chunk, so the
    chunk size never changes the result. The last row of an episode has no successor:
    its action is dropped (it may be missing). The rows of an episode must be
    contiguous: an episode id seen again after another episode is an error.

    Parameters
    ----------
    episode_coder : ValueCoder
        The coder of the episode column (to name an episode in an error).
    action, episode : str
        The action and episode column names (for errors).
    """

    def __init__(self, episode_coder, action, episode):
        self.episode_coder = episode_coder
        self.action = action
        self.episode = episode
        # The last row of the previous chunk: (state, action, episode codes, action
        # missing?, chunk, row), and its reward.
        self.carry = self.carry_reward = None
        self.seen = set()

    def pair(self, chunk, s, a, a_missing, e, rewards):
        """The coded ``(n, 3)`` transitions of a chunk's rows and their rewards (or None)."""
        carry = self.carry
        n = len(s)
        self._check_contiguous(chunk, e)
        same = e[:-1] == e[1:]
        if a_missing is not None:
            bad = a_missing[:-1] & same
            if bad.any():
                raise chunk.error(int(np.flatnonzero(bad)[0]), self.action, _MISSING_ACTION)
        head = None
        if carry is not None:
            c_s, c_a, c_e, c_missing, c_chunk, c_i = carry
            if c_e == e[0]:
                if c_missing:
                    raise c_chunk.error(c_i, self.action, _MISSING_ACTION)
                head = np.array([[c_s, c_a, s[0]]], dtype=np.int64)
        keep = np.flatnonzero(same)
        codes = np.column_stack([s[keep], a[keep], s[keep + 1]])
        r = rewards[keep] if rewards is not None else None
        if head is not None:
            codes = np.concatenate([head, codes])
            if r is not None:
                r = np.concatenate([self.carry_reward, r])
        missing_last = bool(a_missing[-1]) if a_missing is not None else False
        self.carry = (int(s[-1]), int(a[-1]), int(e[-1]), missing_last, chunk, n - 1)
        self.carry_reward = rewards[-1:] if rewards is not None else None
        return codes, r

    def recode(self, state_coder, action_coder, episode_coder):
        """Recode the kept codes of the coders given (not None) that switched to a table."""
        if episode_coder is not None:
            self.seen = set(episode_coder.recode(np.array(sorted(self.seen), dtype=np.int64))
                            .tolist())
        if self.carry is None:
            return
        carry = list(self.carry)
        for j, coder in enumerate((state_coder, action_coder, episode_coder)):
            if coder is not None:
                carry[j] = int(coder.recode(np.array([carry[j]], dtype=np.int64))[0])
        self.carry = tuple(carry)

    def _check_contiguous(self, chunk, e):
        """Raise if an episode id starts again after another episode."""
        carry, seen = self.carry, self.seen
        starts = np.flatnonzero(e[1:] != e[:-1]) + 1
        if carry is None or carry[2] != e[0]:
            starts = np.concatenate([[0], starts])
        for i in starts.tolist():
            code = int(e[i])
            if code in seen:
                value = self.episode_coder.decode(code)
                raise chunk.error(
                    i, self.episode,
                    f"episode {shown(value)} appears again after other episodes; the rows of an "
                    "episode must be contiguous and in time order",
                )
            seen.add(code)


def episode_transitions(episodes, *, state_fn=None):
    r"""Generate the transitions of episode records shaped like Minari's ``EpisodeData``.

    Parameters
    ----------
    episodes : iterable
        Episode records, as objects with attributes or as mappings with keys:
        ``observations`` (one more entry than ``actions``: the last one is the final
        observation), ``actions``, and optionally ``terminations``, ``truncations``,
        ``rewards`` and ``id``. A Minari ``MinariDataset`` (or ``iterate_episodes()``)
        qualifies as it is. Observations may be a sequence or array (numpy rows become
        tuples, numpy scalars Python numbers) or, for dictionary observation spaces, a
        mapping of arrays (then ``state_fn`` is needed).
    state_fn : callable, optional
        ``state_fn(observation) -> hashable`` makes a state of one observation (for a
        mapping of arrays, of the mapping ``{key: value_t}`` of step ``t``). By default
        observations are only made hashable as described.

    Yields
    ------
    transition : tuple
        ``(s_t, a_t, s_{t+1})`` for every step of every episode, in order. Actions are
        made hashable like observations.

    Raises
    ------
    ValueError
        If an episode's ``observations`` do not have one entry more than its ``actions``,
        or ``terminations``/``truncations`` have the wrong length or end the episode
        before its last step. The message names the episode.
    TypeError
        If an episode lacks ``observations`` or ``actions``, if observations are a mapping
        and ``state_fn`` is not given, or a state or action is not hashable.

    Examples
    --------
    >>> import numpy as np
    >>> from ogahc_nx.io import episode_transitions
    >>> episode = {"observations": np.array([[0, 0], [0, 1], [1, 1]]),
    ...            "actions": np.array([3, 2]),
    ...            "terminations": np.array([False, True])}
    >>> list(episode_transitions([episode]))
    [((0, 0), 3, (0, 1)), ((0, 1), 2, (1, 1))]
    """
    return _transitions(episodes, state_fn, None)


def _transitions(episodes, state_fn, terminal):
    """:func:`episode_transitions`; adds the final state of terminated episodes to ``terminal``."""
    for index, ep in enumerate(episodes):
        name = _episode_name(ep, index)
        obs = _episode_field(ep, "observations", name, required=True)
        acts = _episode_field(ep, "actions", name, required=True)
        if isinstance(obs, Mapping):
            if state_fn is None:
                raise TypeError(
                    f"{name}: observations are a mapping of {sorted(map(str, obs))}; "
                    "pass state_fn to turn {key: value} observations into states"
                )
            keys = list(obs)
            n_obs = _common_length(obs, name)
            states = [state_fn({k: obs[k][t] for k in keys}) for t in range(n_obs)]
        else:
            seq = obs.tolist() if isinstance(obs, np.ndarray) and state_fn is None else obs
            if state_fn is None:
                states = [hashable(o) for o in seq]
            else:
                states = [state_fn(o) for o in seq]
        n_act = len(acts)
        if len(states) != n_act + 1:
            raise ValueError(
                f"{name}: observations must have one entry more than actions "
                f"(the final observation), got {len(states)} observations and {n_act} actions"
            )
        for field in ("terminations", "truncations"):
            flags = _episode_field(ep, field, name, required=False)
            if flags is None:
                continue
            flags = np.asarray(flags, dtype=bool)
            if flags.shape != (n_act,):
                raise ValueError(
                    f"{name}: {field} must have one entry per action ({n_act}), "
                    f"got shape {flags.shape}"
                )
            if n_act and flags[:-1].any():
                t = int(np.flatnonzero(flags[:-1])[0])
                raise ValueError(
                    f"{name}: {field}[{t}] is true before the last step {n_act - 1}; "
                    "an episode must end at its last step"
                )
            if field == "terminations" and terminal is not None and n_act and flags[-1]:
                terminal.add(states[-1])
        action_list = acts.tolist() if isinstance(acts, np.ndarray) else acts
        for t in range(n_act):
            s, a, s_next = states[t], hashable(action_list[t]), states[t + 1]
            for what, x in (("state", s), ("action", a)):
                if not isinstance(x, Hashable):
                    raise TypeError(f"{name}, step {t}: {what} {x!r} is not hashable")
            yield (s, a, s_next)


def from_episodes(episodes, *, state_fn=None, graph=None, actions=None, state_key=None,
                  dims=None, abstraction=None, action_abstraction="auto", self_loops=None,
                  one_hot=False):
    r"""Build a sample transition graph from episode records (e.g. a Minari data set).

    Parameters
    ----------
    episodes : iterable
        As for :func:`episode_transitions`.
    state_fn : callable, optional
        As for :func:`episode_transitions` (applied after ``state_key`` and ``dims``).
    graph : networkx.DiGraph, optional
        Add the transitions to this graph instead of a new one. It is changed only when
        all episodes have been read.
    actions : iterable, optional
        The full action set (as for :func:`~ogahc_nx.transition_graph`).
    state_key : hashable, optional
        For dict observations (a mapping of arrays, e.g. Minari's for a ``Dict`` space):
        the state is the entry ``state_key``.
    dims : sequence of int, optional
        Keep only these components of vector observations.
    one_hot : bool, default False
        Observations (after ``state_key`` and ``dims``) are one-hot vectors: the state is
        the index of the one (before ``state_fn``).
    abstraction : GridAbstraction, KMeansAbstraction or callable, optional
        Maps an observation (after ``state_key``/``dims``/``state_fn``) to an abstract
        state; a :class:`~ogahc_nx.KMeansAbstraction` that is not fitted yet is fitted on
        all observations of the episodes.
    action_abstraction : {"auto", "none", "sign", "grid"} or callable, default "auto"
        Labels of actions (:func:`ogahc_nx.abstractions.action_abstraction`): discrete
        actions are kept, continuous ones get one label.
    self_loops : {"keep", "drop"}, optional
        Default ``"drop"`` with an abstraction, else ``"keep"``
        (:func:`ogahc_nx.abstractions.abstract_transitions`).

    Returns
    -------
    G : networkx.DiGraph
        The sample transition graph. ``G.graph["terminal_states"]`` holds the last state
        of every episode whose last ``terminations`` entry is true (for
        :func:`ogahc_nx.cluster_with_terminal_states`).

    Raises
    ------
    ValueError, TypeError
        As for :func:`episode_transitions`, and ValueError if there is no transition.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> from ogahc_nx.io import from_episodes
    >>> ep = SimpleNamespace(observations=[0, 1, 2], actions=[1, 1])
    >>> G = from_episodes([ep, ep])
    >>> G.edges[0, 1]["action_counts"], G.nodes[1]["action_counts"]
    ({1: 2}, {1: 2})
    """
    if graph is not None and (not isinstance(graph, nx.DiGraph) or graph.is_multigraph()):
        raise ParameterError(f"graph must be a networkx.DiGraph, got {type(graph).__name__}", "graph")
    from ..abstractions import abstract_transitions
    from ..observations import state_extractor

    staging = nx.DiGraph()
    staging.graph["actions"] = set()
    if actions is not None:
        staging.graph["actions"].update(actions)
    fitting = getattr(abstraction, "centers_", True) is None
    extract = None
    if state_key is not None or dims is not None or state_fn is not None or one_hot:
        extract = state_extractor(state_key=state_key, dims=dims, state_fn=state_fn,
                                  abstraction=None if fitting else abstraction,
                                  one_hot=one_hot)
    elif abstraction is not None and not fitting:
        extract = state_extractor(abstraction=abstraction)
    terminal = set()
    raw = list(_transitions(episodes, extract, terminal))
    raw_count = len(raw)
    if fitting:
        raw = abstract_transitions(raw, abstraction=abstraction, actions=action_abstraction,
                                   self_loops=self_loops)
        terminal = {abstraction(t) for t in terminal}
    else:
        raw = abstract_transitions(raw, actions=action_abstraction,
                                   self_loops=self_loops or ("keep" if abstraction is None else "drop"))
    n = add_transitions(staging, raw)
    if terminal:
        staging.graph["terminal_states"] = {t for t in terminal if t in staging}
    if graph is None:
        if n == 0:
            raise ParameterError("episodes hold no transition"
                                 + (" (all were self-loops of the abstraction)" if raw_count else ""))
        return staging
    counts = {
        (s, a, t): c
        for s, t, ac in staging.edges(data="action_counts")
        for a, c in ac.items()
    }
    graph.graph.setdefault("actions", set()).update(staging.graph["actions"])
    if terminal:
        graph.graph.setdefault("terminal_states", set()).update(staging.graph["terminal_states"])
    add_counts(graph, counts)
    return graph


def _episode_name(ep, index):
    ep_id = ep.get("id") if isinstance(ep, Mapping) else getattr(ep, "id", None)
    return f"episode {index}" if ep_id is None else f"episode {index} (id {ep_id!r})"


def _episode_field(ep, field, name, *, required):
    if isinstance(ep, Mapping):
        value = ep.get(field)
    else:
        value = getattr(ep, field, None)
    if value is None and required:
        raise TypeError(
            f"{name} has no {field!r}: episodes need 'observations' and 'actions' "
            f"(as attributes or keys), got {type(ep).__name__}"
        )
    return value


def _common_length(obs, name):
    lengths = {k: len(v) for k, v in obs.items()}
    if len(set(lengths.values())) != 1:
        raise ValueError(f"{name}: observation arrays have different lengths {lengths}")
    return next(iter(lengths.values()))
