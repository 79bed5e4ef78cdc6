r"""Skill discovery strategies behind one small interface, fed transition by transition.

Every strategy is a :class:`SkillDiscovery`: the agent calls
``observe(s, a, s_next, done)`` after every primitive step; a ``True`` return means that
``strategy.skills`` (an insertion-ordered ``{key: SkillPrototype}``) has new or changed
entries. Keys are stable identities: a key, once there, never disappears, and its
prototype may change when the strategy re-clusters.

=============  ===========================================================================
``"none"``     :class:`NoDiscovery`: no skills (the agent has only the prototype option).
``"predefined"`` :class:`PredefinedSkills`: skill prototypes of a given (ground-truth)
               partition from the start.
``"ogahc"``    :class:`OGAHCDiscovery`: OGAHC (Algorithm 2) re-clustering on a schedule.
``"offline"``  :class:`OfflineClustering`: one agglomerative clustering (Mannor et al.
               2004) after ``m`` steps in which no novel state was encountered.
``"lgp"``      :class:`LGPDiscovery`: Local Graph Partitioning (Şimşek et al. 2005), see
               :mod:`ogahc_nx.lgp`.
=============  ===========================================================================

Skill identity across re-clusterings (:class:`SkillLibrary`): a bottleneck skill is "the
same skill" as an earlier one when their bottleneck areas (targets) overlap, a terminal
skill when it leads to the same terminal state from an overlapping region; overlaps are
matched one to one, largest first. Under OGAHC's consistency constraints a bottleneck
persists, so its skill changes (its clusters grow or split) but keeps its key. A key
that a re-clustering no longer produces keeps its last prototype: skills never
disappear.

Terminal states (for the terminal-state skills of Section 3.5) are the states in which an
episode ended (``done``), in order of first encounter.
"""

from ..errors import ParameterError
from ..online import OGAHC
from ..skills import SkillPrototype, skill_prototypes
from ..sample_graph import transition_graph
from ..validation import PAPER_PSI, check_arguments, check_stop
from .lgp_discovery import LGPDiscovery
from .strategy import SkillDiscovery

__all__ = [
    "SkillDiscovery",
    "SkillLibrary",
    "NoDiscovery",
    "PredefinedSkills",
    "OGAHCDiscovery",
    "OfflineClustering",
    "LGPDiscovery",
    "make_discovery",
    "STRATEGIES",
]

STRATEGIES = ("none", "predefined", "ogahc", "offline", "lgp")

#: Default M-linkage threshold of the offline strategy (see :class:`OfflineClustering`).
OFFLINE_M_PSI = 50.0


class NoDiscovery(SkillDiscovery):
    """No skill discovery: the agent learns with the prototype option only.

    Examples
    --------
    >>> from ogahc_nx.agents import NoDiscovery
    >>> d = NoDiscovery()
    >>> d.observe(0, 0, 1), d.skills
    (False, {})
    """

    name = "none"


class SkillLibrary:
    r"""Skill prototypes of successive partitions under stable keys.

    A new prototype takes over the key of the earlier prototype of the same kind (and, for
    terminal skills, the same terminal state) whose target (bottlenecks) or region
    (terminal skills) it overlaps most; each earlier key is taken over at most once, the
    largest overlaps first. Prototypes that overlap no earlier one get fresh keys.
    Earlier keys that nothing takes over keep their last prototype.

    Parameters
    ----------
    r_p : float, default -100.0
        Penalty of the skill prototypes.
    terminal_skills : bool, default True
        Also make skills for reaching terminal states from adjacent clusters.

    Attributes
    ----------
    skills : dict
        ``{key: SkillPrototype}`` with keys ``("bottleneck", n)`` or
        ``("terminal", s_t, n)``, ``n`` counting the keys made so far.

    Examples
    --------
    A corridor 0..5 first split into {0, 1, 2} and {3, 4, 5}, then the second cluster
    splits: the door 2-3 keeps its key, the new door 3-4 gets a new one.

    >>> import ogahc_nx as ox
    >>> from ogahc_nx.agents import SkillLibrary
    >>> G = ox.transition_graph([(s, d, s + d) for s in range(6) for d in (-1, 1) if 0 <= s + d < 6])
    >>> lib = SkillLibrary()
    >>> lib.update(G, [{0, 1, 2}, {3, 4, 5}])
    True
    >>> {k: sorted(p.target) for k, p in lib.skills.items()}
    {('bottleneck', 0): [2, 3]}
    >>> lib.update(G, [{0, 1, 2}, {3}, {4, 5}])
    True
    >>> {k: sorted(p.target) for k, p in lib.skills.items()}
    {('bottleneck', 0): [2, 3], ('bottleneck', 1): [3, 4]}
    """

    def __init__(self, *, r_p=-100.0, terminal_skills=True):
        self.r_p = check_arguments("SkillLibrary", r_p=r_p)["r_p"]
        self.terminal_skills = bool(terminal_skills)
        self.skills = {}
        self._n_keys = 0

    def update(self, G, partition, terminal_states=()):
        """Make the skill prototypes of ``partition`` of ``G``; return True if any changed."""
        terminals = list(terminal_states) if self.terminal_skills else []
        prototypes = skill_prototypes(G, partition, r_p=self.r_p, terminal_states=terminals)
        groups = {}
        for p in prototypes:
            groups.setdefault(_group(p), []).append(p)
        old_groups = {}
        for key, p in self.skills.items():
            old_groups.setdefault(_group(p), []).append(key)
        changed = False
        for group, new in groups.items():
            old_keys = old_groups.get(group, [])
            pairs = []
            for i, p in enumerate(new):
                for j, key in enumerate(old_keys):
                    n = len(_anchor(p) & _anchor(self.skills[key]))
                    if n:
                        pairs.append((-n, i, j))
            pairs.sort()
            keys = [None] * len(new)
            taken = set()
            for _, i, j in pairs:
                if keys[i] is None and j not in taken:
                    keys[i] = old_keys[j]
                    taken.add(j)
            for i, p in enumerate(new):
                key = keys[i]
                if key is None:
                    key = group + (self._n_keys,)
                    self._n_keys += 1
                old = self.skills.get(key)
                if old is None or not _same_sets(old, p):
                    self.skills[key] = p
                    changed = True
        return changed


def _group(p):
    return ("bottleneck",) if p.kind == "bottleneck" else (p.kind, p.terminal_state)


def _anchor(p):
    return p.target if p.kind == "bottleneck" else p.region


class PredefinedSkills(SkillDiscovery):
    """Skill prototypes of a given partition, available from the first step.

    Parameters
    ----------
    G : networkx.DiGraph
        The transition graph the prototypes are computed on (e.g. the true one).
    partition : list of sets of nodes
        E.g. the ground-truth rooms.
    terminal_states : iterable
        Terminal states that get terminal-state skills from the start.
    r_p : float, default -100.0
    terminal_skills : bool, default True

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> from ogahc_nx.agents import PredefinedSkills
    >>> G = ox.transition_graph([(s, d, s + d) for s in range(4) for d in (-1, 1) if 0 <= s + d < 4])
    >>> d = PredefinedSkills(G, [{0, 1}, {2, 3}], terminal_states=[3])
    >>> list(d.skills)
    [('bottleneck', 0), ('terminal', 3, 1)]
    """

    name = "predefined"

    def __init__(self, G, partition, *, terminal_states=(), r_p=-100.0, terminal_skills=True):
        super().__init__()
        library = SkillLibrary(r_p=r_p, terminal_skills=terminal_skills)
        library.update(G, partition, terminal_states)
        self.library = library
        self.skills = library.skills
        self.events.append((0, len(self.skills)))


class _GraphStrategy(SkillDiscovery):
    """Shared bookkeeping: the transitions so far, terminal states, the skill library."""

    def __init__(self, *, r_p, terminal_skills, actions):
        super().__init__()
        self.library = SkillLibrary(r_p=r_p, terminal_skills=terminal_skills)
        self.skills = self.library.skills
        self.actions = None if actions is None else list(actions)
        self.terminal_states = []
        self.partition = None
        self._terminal_set = set()

    def _note_terminal(self, s_next, done):
        if done and s_next not in self._terminal_set:
            self._terminal_set.add(s_next)
            self.terminal_states.append(s_next)
            return True
        return False


class OGAHCDiscovery(_GraphStrategy):
    r"""OGAHC skill discovery: re-cluster the smoothed sample transition graph on a schedule.

    Parameters
    ----------
    rho : float, default 1
        Smoothing strength :math:`\rho` (varied from 0 to 30 in Section 5).
    psi : float, default -0.075
        Linkage threshold :math:`\psi`.
    criterion : {"ncut", "m"}, default "ncut"
    weights : scheme or None
        ``None`` is the paper's pairing (off-policy weights for N̂cut).
    every : int, default 500
        Re-cluster every ``every`` transitions (Section 4.2 uses 500).
    neighbors : default "auto"
        Passed to :class:`ogahc_nx.OGAHC` (the k nearest neighbours of smoothing).
    actions : iterable, optional
        The full action set (untried actions are smoothed too).
    r_p : float, default -100.0
    terminal_skills : bool, default True
    skip_unchanged : bool, default True
        Skip a scheduled re-clustering when the smoothed graph cannot have changed since
        the last one: no new ``(s, a, s')`` triple, no new terminal state, no count
        :math:`N(s, a) < \rho` increased, and (off-policy or on-policy weights) no
        stochastic ``(s, a)`` or (on-policy) no count at all increased. Re-clustering an
        unchanged graph only re-applies the constraints of its own partition; skipping
        it keeps the cost of a run proportional to the novelty it sees.
    engine : {"auto", "python", "numba"}, default "auto"
        Passed to :class:`ogahc_nx.OGAHC`. On graphs below 20,000 states ``"auto"``
        starts with the Python engine and moves to the compiled kernels once its
        re-clusterings have taken 1 s in all, if the kernels load from Numba's cache
        without compiling (about 0.7 s, once per process): an agent that re-clusters
        hundreds of times per run then gains without asking for ``"numba"``. Same skills
        either way.

    Attributes
    ----------
    skills : dict
        ``{key: SkillPrototype}``, see :class:`SkillLibrary`.
    partition : list of frozenset or None
        The partition of the last re-clustering (None before the first).
    terminal_states : list
        States in which an episode ended, in order of first encounter.
    n_reclusterings : int
        Re-clusterings made so far (skipped ones not counted).
    clusterer : ogahc_nx.OGAHC
        The online clusterer; ``clusterer.graph`` is the sample transition graph.

    Raises
    ------
    ValueError
        If ``rho`` is negative, ``psi`` or ``r_p`` is not a real number, or ``every`` is
        not a positive integer.

    Examples
    --------
    A random walk of 3,000 steps in an 8 x 8 cluster-grid MDP with 3 clusters, fed
    transition by transition; OGAHC re-clusters every 500 steps:

    >>> from ogahc_nx.agents import OGAHCDiscovery
    >>> from ogahc_nx.envs import ClusterGridMDP, sample_trajectory
    >>> from ogahc_nx.metrics import accordance
    >>> mdp = ClusterGridMDP(8, 3, seed=0)
    >>> T = mdp.decode_transitions(sample_trajectory(mdp, 3000, seed=0))
    >>> d = OGAHCDiscovery(rho=1, actions=mdp.actions)
    >>> changed = [d.observe(s, a, t, done=t == mdp.terminal) for s, a, t in T]
    >>> d.n_reclusterings, len(d.partition), round(accordance(d.partition, mdp.ground_truth), 3)
    (6, 3, 0.982)
    >>> d.events
    [(500, 1), (1000, 1), (1500, 1), (2000, 2), (2500, 2), (3000, 4)]
    >>> {k: sorted(p.target) for k, p in d.skills.items()}  # doctest: +NORMALIZE_WHITESPACE
    {('terminal', (7, 7), 0): [(7, 7)], ('bottleneck', 1): [(1, 2), (2, 2)],
     ('bottleneck', 2): [(4, 6), (5, 6)], ('bottleneck', 3): [(6, 4), (6, 5)]}
    """

    name = "ogahc"

    def __init__(
        self,
        *,
        rho=1,
        psi=PAPER_PSI,
        criterion="ncut",
        weights=None,
        every=500,
        neighbors="auto",
        actions=None,
        r_p=-100.0,
        terminal_skills=True,
        skip_unchanged=True,
        engine="auto",
    ):
        super().__init__(r_p=r_p, terminal_skills=terminal_skills, actions=actions)
        self.every = check_arguments("OGAHCDiscovery", every=every)["every"]
        self.criterion = criterion
        self.weights = weights
        self.skip_unchanged = bool(skip_unchanged)
        self.clusterer = _ogahc(  # checks rho, psi, criterion, weights, neighbors, engine
            criterion=criterion, weights=weights, psi=psi, rho=rho, neighbors=neighbors, actions=self.actions,
            engine=engine,
        )
        self.rho, self.psi = self.clusterer.rho, self.clusterer.psi
        self.n_reclusterings = 0
        self._pending = []
        self._counts = {}
        self._succ = {}
        self._stochastic = set()
        self._dirty = False
        self._always_dirty = weights == "on_policy"

    def observe(self, s, a, s_next, done=False):
        self.n_steps += 1
        self._pending.append((s, a, s_next))
        key = (s, a)
        n = self._counts.get(key, 0)
        self._counts[key] = n + 1
        if n < self.rho:
            self._dirty = True
        first = self._succ.get(key)
        if first is None:
            self._succ[key] = {s_next}
            self._dirty = True
        elif s_next not in first:
            first.add(s_next)
            self._stochastic.add(key)
            self._dirty = True
        elif key in self._stochastic and self.weights != "uniform" and self.criterion != "m":
            self._dirty = True
        if self._note_terminal(s_next, done):
            self._dirty = True
        if self._always_dirty:
            self._dirty = True
        if self.n_steps % self.every:
            return False
        if self.skip_unchanged and not self._dirty:
            return False
        return self.recluster()

    def recluster(self):
        """Re-cluster now with all transitions so far; return True if skills changed.

        Returns
        -------
        bool
            True if ``skills`` has new or changed entries (False also when nothing was
            observed since the last re-clustering).
        """
        if not self._pending and self.partition is not None:
            return False
        partition = self.clusterer.update(self._pending) if self._pending else self.clusterer.partition
        self._pending = []
        self._dirty = False
        self.n_reclusterings += 1
        self.partition = partition
        if self.library.update(self.clusterer.graph, partition, self.terminal_states):
            return self._changed()
        return False


class OfflineClustering(_GraphStrategy):
    r"""Offline clustering (Mannor et al. 2004), once, after ``m`` steps without novelty.

    The clustering runs when ``m`` consecutive transitions have not led to a state never
    seen before; it uses all transitions so far, without smoothing or constraints, and the
    skills are fixed from then on.

    Parameters
    ----------
    m : int, default 30000
        Novelty-free steps before clustering (varied from 5000 to 50000 in Section 5).
    criterion : {"m", "ncut"}, default "m"
        Mannor's M-linkage (with uniform weights) or :math:`-\hat N_{cut}` (off-policy).
    psi : float, optional
        Stopping threshold on the criterion's own scale. Default: 50 for M (see Notes),
        -0.075 for N̂cut (the paper's :math:`|\psi| = 0.075`).
    n_clusters : int, optional
        Stop at this many clusters instead (then ``psi`` must be None).
    weights : scheme or None
    actions : iterable, optional
    r_p : float, default -100.0
    terminal_skills : bool, default True

    Notes
    -----
    M is on a different scale than :math:`-\hat N_{cut}`: :math:`M \ge 0`, and for
    clusters of sizes :math:`a \le b` joined by :math:`e` edges it is
    :math:`a \log b / e`. Growing a room from singletons costs :math:`M \lesssim 10`
    (a cluster absorbs a strip of states through many edges), joining two rooms of about
    120 states through a one-state door (4 uniform edges) costs about
    :math:`120 \log 120 / 4 \approx 140`. The default :math:`\psi_M = 50` lies between the
    two on the 23 x 23 four-room maze; it is a parameter because it depends on room sizes.

    Attributes
    ----------
    skills : dict
        ``{key: SkillPrototype}``, see :class:`SkillLibrary`; fixed after the clustering.
    clustered_at : int or None
        The step after which the clustering ran (None before).
    graph : networkx.DiGraph or None
        The sample transition graph that was clustered.
    partition : list of frozenset or None
        The partition found.
    terminal_states : list
        States in which an episode ended before the clustering.

    Raises
    ------
    ValueError
        If ``m`` or ``n_clusters`` is not a positive integer, ``criterion`` is unknown,
        both ``psi`` and ``n_clusters`` are given, or ``psi`` or ``r_p`` is not a real
        number.

    Examples
    --------
    The random walk of the :class:`OGAHCDiscovery` example, clustered into 3 clusters
    after 500 steps without a new state:

    >>> from ogahc_nx.agents import OfflineClustering
    >>> from ogahc_nx.envs import ClusterGridMDP, sample_trajectory
    >>> from ogahc_nx.metrics import accordance
    >>> mdp = ClusterGridMDP(8, 3, seed=0)
    >>> T = mdp.decode_transitions(sample_trajectory(mdp, 3000, seed=0))
    >>> d = OfflineClustering(m=500, n_clusters=3, actions=mdp.actions)
    >>> changed = [d.observe(s, a, t, done=t == mdp.terminal) for s, a, t in T]
    >>> d.clustered_at, d.events, round(accordance(d.partition, mdp.ground_truth), 3)
    (1320, [(1320, 4)], 0.972)
    >>> list(d.skills)  # doctest: +NORMALIZE_WHITESPACE
    [('bottleneck', 0), ('bottleneck', 1), ('bottleneck', 2), ('terminal', (7, 7), 3)]
    >>> OfflineClustering(psi=50.0, n_clusters=3)
    Traceback (most recent call last):
    ...
    ogahc_nx.errors.ParameterError: give psi or n_clusters, not both
    """

    name = "offline"

    def __init__(
        self,
        *,
        m=30000,
        criterion="m",
        psi=None,
        n_clusters=None,
        weights=None,
        actions=None,
        r_p=-100.0,
        terminal_skills=True,
    ):
        super().__init__(r_p=r_p, terminal_skills=terminal_skills, actions=actions)
        self.m = check_arguments("OfflineClustering", m=m, criterion=criterion)["m"]
        if psi is None and n_clusters is None:
            psi = OFFLINE_M_PSI if criterion == "m" else PAPER_PSI
        if psi is not None and n_clusters is not None:
            raise ParameterError("give psi or {n_clusters}, not both", ("psi", "n_clusters"))
        self.criterion = criterion
        self.psi, self.n_clusters = check_stop(psi, n_clusters, required=True)
        self.weights = weights
        self.clustered_at = None
        self.graph = None
        self._transitions = []
        self._seen = set()
        self._quiet = 0

    def observe(self, s, a, s_next, done=False):
        self.n_steps += 1
        if self.clustered_at is not None:
            return False
        self._transitions.append((s, a, s_next))
        self._note_terminal(s_next, done)
        seen = self._seen
        if s in seen and s_next in seen:
            self._quiet += 1
        else:
            seen.add(s)
            seen.add(s_next)
            self._quiet = 0
        if self._quiet < self.m:
            return False
        return self.cluster()

    def cluster(self):
        """Cluster all transitions so far now; return True if skills were made.

        Returns
        -------
        bool
            True if the clustering produced skills.
        """
        from ..agglomerative import agglomerative_clustering

        G = transition_graph(self._transitions, actions=self.actions)
        self.graph = G
        self._transitions = []
        self.clustered_at = self.n_steps
        self.partition = agglomerative_clustering(
            G, criterion=self.criterion, weights=self.weights, psi=self.psi, n_clusters=self.n_clusters
        )
        if self.library.update(G, self.partition, self.terminal_states):
            return self._changed()
        return False


def make_discovery(strategy, params=None, *, graph=None, partition=None, terminal_states=(), actions=None):
    """Build a discovery strategy by name.

    Parameters
    ----------
    strategy : {"none", "predefined", "ogahc", "offline", "lgp"} or SkillDiscovery
        A :class:`SkillDiscovery` instance is returned as it is.
    params : dict, optional
        Keyword arguments of the strategy's class (e.g. ``{"rho": 10}`` for ``"ogahc"``,
        ``{"t_o": 5}`` for ``"lgp"``, ``{"m": 30000}`` for ``"offline"``).
    graph, partition, terminal_states
        For ``"predefined"``: the graph, the partition and the terminal states whose
        skills exist from the start.
    actions : iterable, optional
        The action set, for ``"ogahc"`` and ``"offline"`` (unless in ``params``).

    Returns
    -------
    SkillDiscovery

    Examples
    --------
    >>> from ogahc_nx.agents import make_discovery
    >>> make_discovery("lgp", {"t_o": 5}).lgp.t_o
    5
    >>> make_discovery("mine")
    Traceback (most recent call last):
    ...
    ValueError: unknown strategy 'mine'; expected one of ('none', 'predefined', 'ogahc', 'offline', 'lgp')
    """
    if isinstance(strategy, SkillDiscovery):
        return strategy
    params = dict(params or {})
    if strategy == "none":
        if params:
            raise ValueError(f"strategy 'none' takes no params, got {sorted(params)}")
        return NoDiscovery()
    if strategy == "predefined":
        if graph is None or partition is None:
            raise ValueError("strategy 'predefined' needs graph= and partition=")
        params.setdefault("terminal_states", terminal_states)
        return PredefinedSkills(graph, partition, **params)
    if strategy == "ogahc":
        params.setdefault("actions", actions)
        return OGAHCDiscovery(**params)
    if strategy == "offline":
        params.setdefault("actions", actions)
        return OfflineClustering(**params)
    if strategy == "lgp":
        return LGPDiscovery(**params)
    raise ValueError(f"unknown strategy {strategy!r}; expected one of {STRATEGIES}")


def _same_sets(p, q):
    return p.initiation_set == q.initiation_set and p.target == q.target and p.region == q.region


def _ogahc(**kwargs):
    """The online clusterer, re-clustering only when asked (``every=None``)."""
    return OGAHC(every=None, **kwargs)

