r"""Argument checks shared by the clustering, SMOOTH and OGAHC, and the paper's constants.

Every public function validates its arguments once, at its boundary, with these checks;
each raises a ``TypeError`` or ``ValueError`` that names the argument and the bad value.

References
----------
.. [1] J. H. Metzen, "Online Skill Discovery using Graph-based Clustering", EWRL 2012,
   Sections 3.2-3.4 and 4 (ψ = -0.075; ψ_M = 50 is the experiments' value for M).
"""
import math
from numbers import Integral, Real

import networkx as nx
from networkx.utils import not_implemented_for

__all__ = [
    "AUTO_PSI",
    "CRITERIA",
    "DEFAULT_PSI",
    "M_PSI",
    "NEIGHBORS",
    "PAPER_PSI",
    "WEIGHT_SCHEMES",
    "check_criterion",
    "check_neighbors",
    "check_positive_int",
    "check_psi",
    "check_rho",
    "check_scheme",
    "check_stop",
    "check_transition_graph",
    "default_psi",
]

#: The paper's threshold ψ for the N̂cut linkage (Section 4): pairs merge while
#: :math:`-\hat N_{cut} \le -0.075`.
PAPER_PSI = -0.075

#: ``psi=AUTO_PSI`` asks for the automatic stop (:mod:`ogahc_nx.stopping`).
AUTO_PSI = "auto"

#: The threshold ψ of Mannor's M linkage used by the experiments (the offline strategy of
#: Section 4.2). M is on another scale than :math:`-\hat N_{cut}`: :math:`M \ge 0`, so
#: :data:`PAPER_PSI` would never merge. For clusters of sizes :math:`a \le b` joined by
#: :math:`e` edges :math:`M = a \log b / e`: growing a room from singletons costs
#: :math:`M \lesssim 10`, joining two rooms of about 120 states through a one-state door
#: about 140; 50 lies between the two on the 23 x 23 four-room maze. It depends on the
#: sizes of the rooms, so it is a starting point, not a constant of the method.
M_PSI = 50.0

#: The linkage criteria of Section 3.2.
CRITERIA = ("ncut", "m")

#: The threshold ψ used when none is given (nor a number of clusters), by criterion.
DEFAULT_PSI = {"ncut": PAPER_PSI, "m": M_PSI}

#: The edge-weight schemes of Section 3.1.
WEIGHT_SCHEMES = ("uniform", "on_policy", "off_policy")

#: Named neighbour searches of SMOOTH (a callable is accepted too).
NEIGHBORS = ("auto", "euclidean", "hops")


def check_criterion(criterion):
    """Raise ``ValueError`` unless ``criterion`` is one of :data:`CRITERIA`.

    Examples
    --------
    >>> from ogahc_nx.validation import check_criterion
    >>> check_criterion("ncut")
    'ncut'
    >>> check_criterion("single")
    Traceback (most recent call last):
    ...
    ValueError: unknown criterion 'single'; expected one of ('ncut', 'm')
    """
    if criterion not in CRITERIA:
        raise ValueError(f"unknown criterion {criterion!r}; expected one of {CRITERIA}")
    return criterion


def default_psi(criterion):
    """The threshold ψ of ``criterion`` when none is given: :data:`DEFAULT_PSI`.

    Examples
    --------
    >>> from ogahc_nx.validation import default_psi
    >>> default_psi("ncut"), default_psi("m")
    (-0.075, 50.0)
    """
    return DEFAULT_PSI[check_criterion(criterion)]


def check_scheme(weights, *, allow_none=True):
    """Raise ``ValueError`` unless ``weights`` names a scheme of :data:`WEIGHT_SCHEMES`.

    Examples
    --------
    >>> from ogahc_nx.validation import check_scheme
    >>> check_scheme("off_policy"), check_scheme(None)
    ('off_policy', None)
    """
    if weights is None and allow_none:
        return None
    if weights not in WEIGHT_SCHEMES:
        raise ValueError(f"unknown weight scheme {weights!r}; expected one of {WEIGHT_SCHEMES}")
    return weights


def check_psi(psi, *, name="psi"):
    """ψ as a float; ``TypeError`` for a non-real, ``ValueError`` for NaN.

    Examples
    --------
    >>> from ogahc_nx.validation import check_psi, PAPER_PSI
    >>> check_psi(PAPER_PSI)
    -0.075
    """
    if isinstance(psi, bool) or not isinstance(psi, Real):
        raise TypeError(f"{name} must be a real number, got {psi!r}")
    if math.isnan(psi):
        raise ValueError(f"{name} must not be NaN")
    return float(psi)


def check_stop(psi, n_clusters, *, required):
    """The stopping rule of Algorithm 1: ``(psi, n_clusters)``, validated.

    With ``required=True`` exactly one of the two must be given. ``psi`` is a real
    number or ``"auto"`` (the automatic stop, which takes no ``n_clusters``).

    Examples
    --------
    >>> from ogahc_nx.validation import check_stop
    >>> check_stop(-0.5, None, required=True)
    (-0.5, None)
    >>> check_stop(None, None, required=True)
    Traceback (most recent call last):
    ...
    ValueError: give exactly one of psi (linkage threshold, or 'auto') and n_clusters (number of clusters); got psi=None, n_clusters=None
    """
    if (required or psi == AUTO_PSI) and (psi is None) == (n_clusters is None):
        raise ValueError(
            "give exactly one of psi (linkage threshold, or 'auto') and n_clusters (number "
            f"of clusters); got psi={psi!r}, n_clusters={n_clusters!r}"
        )
    if isinstance(psi, str):
        if psi != AUTO_PSI:
            raise TypeError(f"psi must be a real number or {AUTO_PSI!r}, got {psi!r}")
    elif psi is not None:
        psi = check_psi(psi)
    if n_clusters is not None:
        if isinstance(n_clusters, bool) or not isinstance(n_clusters, Integral):
            raise TypeError(f"n_clusters must be an int, got {n_clusters!r}")
        if n_clusters < 1:
            raise ValueError(f"n_clusters must be >= 1, got {n_clusters}")
        n_clusters = int(n_clusters)
    return psi, n_clusters


def check_rho(rho):
    """ρ of SMOOTH: a finite real number >= 0.

    Examples
    --------
    >>> from ogahc_nx.validation import check_rho
    >>> check_rho(2)
    2
    >>> check_rho(-1)
    Traceback (most recent call last):
    ...
    ValueError: rho must be a finite number >= 0, got -1
    """
    if isinstance(rho, bool) or not isinstance(rho, Real):
        raise TypeError(f"rho must be a real number, got {rho!r}")
    if math.isnan(rho) or rho < 0 or math.isinf(rho):
        raise ValueError(f"rho must be a finite number >= 0, got {rho!r}")
    return rho


def check_neighbors(neighbors):
    """SMOOTH's ``neighbors``: one of :data:`NEIGHBORS` or a callable.

    Examples
    --------
    >>> from ogahc_nx.validation import check_neighbors
    >>> check_neighbors("hops")
    'hops'
    """
    if not callable(neighbors) and neighbors not in NEIGHBORS:
        raise ValueError(f"neighbors must be one of {NEIGHBORS} or a callable, got {neighbors!r}")
    return neighbors


def check_positive_int(value, name, *, allow_none=False):
    """A positive int (``every=``, ``m=``, ...); ``ValueError`` naming ``name`` otherwise.

    Examples
    --------
    >>> from ogahc_nx.validation import check_positive_int
    >>> check_positive_int(500, "every")
    500
    >>> check_positive_int(0, "every", allow_none=True)
    Traceback (most recent call last):
    ...
    ValueError: every must be a positive int or None, got 0
    """
    if value is None and allow_none:
        return None
    if isinstance(value, bool) or not isinstance(value, Integral) or value < 1:
        extra = " or None" if allow_none else ""
        raise ValueError(f"{name} must be a positive int{extra}, got {value!r}")
    return int(value)


def check_transition_graph(G, *, name="G"):
    """Raise unless ``G`` is a sample transition graph: a directed simple graph.

    A ``TypeError`` for a non-graph; :class:`networkx.NetworkXNotImplemented` (through
    :func:`networkx.utils.not_implemented_for`, as the public functions use it) for an
    undirected graph or a multigraph, which would otherwise be clustered silently wrong.

    Examples
    --------
    >>> import networkx as nx
    >>> from ogahc_nx.validation import check_transition_graph
    >>> check_transition_graph(nx.MultiDiGraph())
    Traceback (most recent call last):
    ...
    networkx.exception.NetworkXNotImplemented: not implemented for multigraph type
    """
    if not isinstance(G, nx.Graph):
        raise TypeError(f"{name} must be a networkx.DiGraph sample transition graph, got {type(G).__name__}")
    return _directed_simple(G)


@not_implemented_for("undirected")
@not_implemented_for("multigraph")
def _directed_simple(G):
    return G
