r"""Skill prototypes for bottlenecks and terminal states (Section 3.5).

For a connected cluster pair (A, B), with :math:`A^* = \{v \in V \mid \exists v' \in A :
(v, v') \in E\}` (the states with a transition into A):

.. math::
    I_{AB} &= (A^* \cup B^*) \setminus b_G(A, B) \\
    \beta_{AB}(s) &= 0 \text{ if } s \in I_{AB} \text{ else } 1 \\
    R_{AB}(s, a, r, s') &= r \text{ if } s' \in A^* \cup B^* \text{ else } r_p + r

and for a terminal state :math:`s_t` adjacent to a cluster A:

.. math::
    I_{As_t} = A^* \setminus \{s_t\}, \quad
    \beta_{As_t}(s) = 0 \text{ if } s \in I_{As_t} \text{ else } 1, \quad
    R_{As_t}(s, a, r, s') = r \text{ if } s' \in A^* \text{ else } r_p + r.

References
----------
.. [1] J. H. Metzen, "Online Skill Discovery using Graph-based Clustering", EWRL 2012,
   Section 3.5.
"""
from dataclasses import dataclass, field

from networkx.utils import not_implemented_for

from .boundaries import bottlenecks
from .partitions import canonical_order, check_partition
from .validation import check_arguments

__all__ = ["SkillPrototype", "skill_prototypes"]


@dataclass(frozen=True)
class SkillPrototype:
    r"""A skill prototype :math:`(I, \beta, R)` of Section 3.5.

    Attributes
    ----------
    kind : {"bottleneck", "terminal"}
    clusters : tuple of int
        Indices into the partition: ``(i, j)`` for a bottleneck, ``(i,)`` for a terminal.
    initiation_set : frozenset
        :math:`I`: where the skill may be invoked (and where it keeps running).
    target : frozenset
        What the skill should reach: the boundary :math:`b_G(A, B)`, or ``{s_t}``.
    region : frozenset
        :math:`A^* \cup B^*` (or :math:`A^*`): leaving it fails the skill's objective.
    r_p : float
        Penalty added to the reward when the skill leaves its region.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> G = ox.transition_graph([(0, "r", 1), (1, "l", 0), (1, "r", 2), (2, "l", 1)])
    >>> skill = ox.skill_prototypes(G, [{0, 1}, {2}])[0]
    >>> skill.kind, skill.clusters, sorted(skill.target)
    ('bottleneck', (0, 1), [1, 2])
    """

    kind: str
    clusters: tuple
    initiation_set: frozenset
    target: frozenset
    region: frozenset
    r_p: float = -100.0
    terminal_state: object = field(default=None, compare=True)

    def termination(self, s):
        r"""Termination probability :math:`\beta(s)`: 0 inside the initiation set, else 1."""
        return 0.0 if s in self.initiation_set else 1.0

    def pseudo_reward(self, s, a, r, s_next):
        r"""Skill reward :math:`R(s, a, r, s')`: ``r``, plus ``r_p`` if ``s'`` leaves the region."""
        return r if s_next in self.region else self.r_p + r

    def succeeded(self, s):
        """True if ``s`` is a state the skill aims for."""
        return s in self.target

    def __repr__(self):
        where = "-".join(map(str, self.clusters))
        target = _short(self.target)
        return (
            f"SkillPrototype({self.kind} {where}: |I|={len(self.initiation_set)}, "
            f"target={target}, r_p={self.r_p})"
        )


@not_implemented_for("undirected")
@not_implemented_for("multigraph")
def skill_prototypes(G, partition, *, r_p=-100.0, terminal_states=()):
    r"""Skill prototypes of every bottleneck and of every (cluster, terminal state) pair.

    Parameters
    ----------
    G : networkx.DiGraph
        The sample transition graph (its edges define :math:`A^*` and the boundaries).
    partition : list of sets of nodes
    r_p : float, default -100.0
        Penalty for failing a skill's objective (leaving its region).
    terminal_states : iterable of nodes
        Identified terminal states :math:`s_t`. A cluster A is *adjacent* to :math:`s_t`
        when :math:`s_t \in A^*` or :math:`s_t \in A` (a transition links them).
        Terminal states not in ``G`` are ignored. The region of a terminal prototype is
        :math:`A^* \cup \{s_t\}`: an absorbing :math:`s_t` has no transition into A, so
        a literal :math:`R_{As_t}` would penalise reaching the skill's own target.

    Returns
    -------
    list of SkillPrototype
        Bottleneck prototypes in the order of :func:`ogahc_nx.bottlenecks`, then terminal
        prototypes by terminal state (in the order given) and cluster index.

    Examples
    --------
    A corridor 0-1-2-3 split into rooms {0, 1} and {2, 3}:

    >>> import ogahc_nx as ox
    >>> moves = [(s, d, s + d) for s in range(4) for d in (-1, 1) if 0 <= s + d < 4]
    >>> G = ox.transition_graph(moves)
    >>> [p] = ox.skill_prototypes(G, [{0, 1}, {2, 3}])
    >>> sorted(p.target), sorted(p.initiation_set)
    ([1, 2], [0, 3])
    >>> p.termination(0), p.termination(1)
    (0.0, 1.0)
    """
    check_arguments("skill_prototypes", r_p=r_p)
    clusters = check_partition(partition, G)
    pred = G.pred
    stars = [frozenset(u for v in c for u in pred[v]) for c in clusters]
    prototypes = []
    for (i, j), target in bottlenecks(G, clusters).items():
        region = stars[i] | stars[j]
        target = frozenset(target)
        prototypes.append(
            SkillPrototype("bottleneck", (i, j), region - target, target, region, float(r_p))
        )
    for st in terminal_states:
        if st not in G:
            continue
        for i, c in enumerate(clusters):
            if st in stars[i] or st in c:
                # s_t itself is success, never a failure of the objective, even when it
                # has no transition into A (an absorbing goal is not in A*).
                region = stars[i] | {st}
                prototypes.append(
                    SkillPrototype(
                        "terminal", (i,), region - {st}, frozenset([st]), region, float(r_p), st
                    )
                )
    return prototypes


def _short(states, n=4):
    items = canonical_order(states)
    text = ", ".join(map(repr, items[:n]))
    if len(items) > n:
        text += f", ... ({len(items)} states)"
    return "{" + text + "}"
