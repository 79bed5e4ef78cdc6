r"""State and action abstractions: from continuous observations to the states of a graph.

A sample transition graph (Section 3.1) counts visits of *discrete* states. Logged RL data
often has continuous observation vectors (positions, velocities) and continuous actions;
every row would then be a state of its own. An abstraction maps an observation to a
hashable abstract state:

* :class:`GridAbstraction`: the cell of a regular grid, ``floor((x - origin) / cell_size)``
  per component (no fitting needed);
* :class:`KMeansAbstraction`: the nearest of ``n_states`` centres fitted by k-means
  (SciPy's ``kmeans2`` and ``cKDTree``).

Both have ``fit(X)``, ``transform(X)`` (vectorised, one row per observation),
``__call__(obs)`` (one observation -> a hashable state) and ``center(state)`` (where to
draw an abstract state). :func:`action_abstraction` makes the labels of continuous
actions, and :func:`abstract_transitions` applies both to raw transitions, dropping the
self-transitions an abstraction creates (``self_loops``).

Examples
--------
>>> import numpy as np
>>> from ogahc_nx import GridAbstraction
>>> grid = GridAbstraction(0.5)
>>> grid(np.array([0.2, 1.3]))
(0, 2)
>>> grid.center((0, 2))
array([0.25, 1.25])
"""
import numpy as np

from .errors import ParameterError
from .observations import hashable
from .validation import SELF_LOOPS, check_arguments

__all__ = [
    "GridAbstraction",
    "KMeansAbstraction",
    "action_abstraction",
    "abstract_transitions",
    "abstract_counts",
    "ACTION_ABSTRACTIONS",
    "SELF_LOOPS",
]

#: Names accepted by :func:`action_abstraction`.
ACTION_ABSTRACTIONS = ("auto", "none", "sign", "grid")


def _as_matrix(X, name="X"):
    """``X`` as a float array of shape (n, d); a 1-D array is one observation per entry."""
    try:
        A = np.asarray(X, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be numeric observations, got {type(X).__name__}") from None
    if A.ndim == 1:
        A = A[:, None]
    if A.ndim != 2:
        raise ParameterError(f"{name} must have shape (n, d), got shape {A.shape}")
    if not np.isfinite(A).all():
        row = int(np.flatnonzero(~np.isfinite(A).all(axis=1))[0])
        raise ParameterError(f"{name} has a non-finite value in row {row}: {A[row].tolist()}")
    return A


def _as_vector(obs, what="observation"):
    try:
        x = np.asarray(obs, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ParameterError(
            f"an abstraction needs a numeric {what} vector, got {obs!r}"
        ) from None
    return x


def _per_component(value, name, *, positive):
    try:
        v = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number or a sequence of numbers, got {value!r}") from None
    if v.size == 0 or not np.isfinite(v).all() or (positive and (v <= 0).any()):
        what = "positive finite" if positive else "finite"
        raise ParameterError(f"{name} must be {what} number(s), got {value!r}")
    return v


class GridAbstraction:
    r"""Abstract states as the cells of a regular grid.

    An observation :math:`x \in \mathbb{R}^d` becomes the tuple
    :math:`(\lfloor (x_i - o_i) / h_i \rfloor)_i` of Python ints, computed in floats.
    A cell index of :data:`MAX_CELL` (:math:`2^{53}`) or more in absolute value is an
    error naming the observation: there floats no longer tell neighbouring cells apart
    (a tiny cell size, or an origin far from the data, would put distinct observations
    into one cell, and int64 cell indices would overflow).

    Parameters
    ----------
    cell_size : float or sequence of float
        Cell side :math:`h_i` per component, or one side for all. Choose it about the
        length of a few steps: much smaller cells make most transitions self-transitions
        of a cell or jumps between non-neighbouring cells; much larger ones merge rooms.
    origin : float or sequence of float, default 0.0
        A corner of cell ``(0, ..., 0)``.

    Attributes
    ----------
    cell_size, origin : numpy.ndarray
        As given (broadcast to the observation's dimension once it is known).
    n_dims_ : int or None
        Dimension of the observations seen (None before the first).

    Raises
    ------
    ValueError
        If a cell size is not positive and finite, an origin not finite, an
        observation's dimension does not match ``cell_size``/``origin``, or a cell index
        is beyond :data:`MAX_CELL` (the message names the row and component).

    Examples
    --------
    >>> import numpy as np
    >>> from ogahc_nx import GridAbstraction
    >>> g = GridAbstraction([1.0, 0.1], origin=[-1.0, 0.0])
    >>> g.transform(np.array([[0.5, 0.25], [-1.0, -0.05]]))
    array([[ 1,  2],
           [ 0, -1]])
    >>> g((0.5, 0.25)), g.center((1, 2)).round(3).tolist()
    ((1, 2), [0.5, 0.25])
    """

    kind = "grid"
    #: What the grid cuts and the names of its parameters, for messages (the grid of
    #: action_abstraction("grid") labels actions, its sides are action_cell_size).
    _what, _size_name = "observation", "cell_size"

    def __init__(self, cell_size, *, origin=0.0):
        self.cell_size = _per_component(cell_size, "cell_size", positive=True)
        self.origin = _per_component(origin, "origin", positive=False)
        self.n_dims_ = None
        for v in (self.cell_size, self.origin):
            if v.size > 1:
                self._dims(v.size)

    def _dims(self, d):
        for name in ("cell_size", "origin"):
            v = getattr(self, name)
            if v.size not in (1, d):
                label = self._size_name if name == "cell_size" else name
                raise ParameterError(
                    f"{label} has {v.size} components but the {self._what}s have {d}", label
                )
        if self.n_dims_ is not None and self.n_dims_ != d:
            raise ParameterError(f"{self._what}s have {d} components, earlier ones {self.n_dims_}")
        self.n_dims_ = d

    def fit(self, X):
        """Check the dimension of the observations ``X`` (the grid needs no fitting)."""
        self._dims(_as_matrix(X).shape[1])
        return self

    def transform(self, X):
        """The cells of the rows of ``X``: an int array of shape (n, d)."""
        A = _as_matrix(X)
        self._dims(A.shape[1])
        return self._cells(A, "row {} of X")

    def __call__(self, obs):
        x = _as_vector(obs, self._what)
        self._dims(x.size)
        return tuple(self._cells(x[None, :], "the observation").tolist()[0])

    def _cells(self, A, where):
        """The cells of the rows of ``A`` as int64, or an error naming a row beyond range."""
        with np.errstate(over="ignore", invalid="ignore"):
            q = np.floor((A - self.origin) / self.cell_size)
        bad = ~(np.abs(q) < MAX_CELL)  # also inf (overflow) and NaN
        if not bad.any():
            return q.astype(np.int64)
        row, j = (int(v[0]) for v in np.nonzero(bad))
        h = float(self.cell_size[j if self.cell_size.size > 1 else 0])
        o = float(self.origin[j if self.origin.size > 1 else 0])
        raise _CellRangeError(
            row, f" ({_short(A[row])}): component {j} = {float(A[row, j])!r} lies "
            f"{float(q[row, j]):.3g} cells of size {h!r} from the origin {o!r}, beyond the "
            f"2**53 cells a grid numbers exactly; choose a larger cell_size or an origin "
            f"nearer the data", where.format(row))

    def center(self, state):
        """The centre of cell ``state``, a float array."""
        c = np.asarray(state, dtype=float).reshape(-1)
        return self.origin + (c + 0.5) * self.cell_size

    def params(self):
        """The abstraction and its parameters, for a summary."""
        return {"kind": "grid", "cell_size": self.cell_size.tolist(),
                "origin": self.origin.tolist()}

    def __repr__(self):
        h = self.cell_size.tolist()
        o = self.origin.tolist()
        return (f"GridAbstraction({h[0] if len(h) == 1 else h}"
                f"{'' if o == [0.0] else f', origin={o[0] if len(o) == 1 else o}'})")


#: Cell indices of a :class:`GridAbstraction` must stay below this in absolute value.
MAX_CELL = 2**53


class _CellRangeError(ParameterError):
    """An observation beyond the cells a grid numbers exactly; ``row`` is its row."""

    def __init__(self, row, detail, where):
        super().__init__(where + detail)
        self.row, self.detail = row, detail


def _short(x, n=6):
    values = x.tolist()
    return f"[{', '.join(map(repr, values[:n]))}{', ...' if len(values) > n else ''}]"


class KMeansAbstraction:
    r"""Abstract states as the nearest of ``n_states`` k-means centres.

    :meth:`fit` runs SciPy's ``kmeans2`` from k-means++ seeds on the observations,
    optionally standardised per component; a state is the index ``0 .. n_states - 1`` of
    the nearest centre (a ``cKDTree`` query). Centres are numbered in lexicographic order
    of their coordinates, and the rows are sorted before fitting, so the result depends on
    the set of observations and ``seed`` only, not on their order.

    Parameters
    ----------
    n_states : int
        Number of centres.
    seed : int, optional
        Seed of the k-means++ initialisation.
    standardize : bool, default True
        Scale every component to unit standard deviation before clustering (components
        such as a position and a velocity have very different scales); centres are
        reported in the original units.
    iterations : int, default 20
        Iterations of Lloyd's algorithm.

    Attributes
    ----------
    centers_ : numpy.ndarray of shape (n_states, d)
        The centres, after :meth:`fit`.

    Raises
    ------
    ValueError
        If ``n_states`` is not a positive int, the data has fewer distinct observations
        than ``n_states``, or the abstraction is used before :meth:`fit`.

    Examples
    --------
    >>> import numpy as np
    >>> from ogahc_nx import KMeansAbstraction
    >>> X = np.array([[0.0, 0.1], [0.1, 0.0], [5.0, 5.1], [5.1, 5.0]])
    >>> km = KMeansAbstraction(2, seed=0).fit(X)
    >>> km.transform(X).tolist(), km((4.9, 5.0))
    ([0, 0, 1, 1], 1)
    >>> km.center(1).round(2).tolist()
    [5.05, 5.05]
    """

    kind = "kmeans"

    def __init__(self, n_states, *, seed=None, standardize=True, iterations=20):
        check_arguments("KMeansAbstraction", n_states=n_states, iterations=iterations)
        self.n_states = int(n_states)
        self.seed = seed
        self.standardize = bool(standardize)
        self.iterations = int(iterations)
        self.centers_ = None
        self._tree = None

    def fit(self, X):
        """Fit the centres on the observations ``X`` (shape (n, d)); return self."""
        from scipy.cluster.vq import kmeans2
        from scipy.spatial import cKDTree

        A = _as_matrix(X)
        A = A[np.lexsort(A.T[::-1])]
        distinct = len(np.unique(A, axis=0))
        if distinct < self.n_states:
            raise ParameterError(
                f"n_states={self.n_states} but the data has only {distinct} distinct "
                "observations; choose fewer states", "n_states"
            )
        scale = A.std(axis=0) if self.standardize else np.ones(A.shape[1])
        scale[scale == 0] = 1.0
        B = A / scale
        init = _kmeans_plus_plus(B, self.n_states, np.random.default_rng(self.seed))
        centres, _ = kmeans2(B, init, iter=self.iterations, minit="matrix", missing="raise")
        centres = centres * scale
        centres = centres[np.lexsort(centres.T[::-1])]
        self._scale = scale
        self.centers_ = centres
        self._tree = cKDTree(centres / scale)
        return self

    def _check_fitted(self):
        if self.centers_ is None:
            raise ParameterError(
                "KMeansAbstraction is not fitted: call fit(X) on observations first "
                "(the readers and the command line do it on the whole log)"
            )

    def transform(self, X):
        """The index of the nearest centre of every row of ``X`` (an int array)."""
        self._check_fitted()
        A = _as_matrix(X)
        if A.shape[1] != self.centers_.shape[1]:
            raise ParameterError(
                f"observations have {A.shape[1]} components, the centres {self.centers_.shape[1]}"
            )
        return self._tree.query(A / self._scale)[1].astype(np.int64)

    def __call__(self, obs):
        return int(self.transform(_as_vector(obs)[None, :])[0])

    def center(self, state):
        """The coordinates of centre ``state``."""
        self._check_fitted()
        return self.centers_[int(state)].copy()

    def params(self):
        return {"kind": "kmeans", "n_states": self.n_states, "seed": self.seed,
                "standardize": self.standardize}

    def __repr__(self):
        return f"KMeansAbstraction({self.n_states}, seed={self.seed!r})"


def _kmeans_plus_plus(X, k, rng):
    """k-means++ seeds (Arthur & Vassilvitskii 2007) in O(k n): SciPy's ``minit="++"``
    recomputes all distances for every new centre, O(k² n)."""
    centres = np.empty((k, X.shape[1]))
    centres[0] = X[rng.integers(len(X))]
    d2 = ((X - centres[0]) ** 2).sum(axis=1)
    for i in range(1, k):
        total = d2.sum()
        j = rng.choice(len(X), p=d2 / total) if total > 0 else rng.integers(len(X))
        centres[i] = X[j]
        d2 = np.minimum(d2, ((X - centres[i]) ** 2).sum(axis=1))
    return centres


def _needs_fit(abstraction):
    return getattr(abstraction, "centers_", True) is None


def action_abstraction(kind="auto", *, cell_size=None):
    r"""A function that labels actions, for continuous action spaces.

    Parameters
    ----------
    kind : {"auto", "none", "sign", "grid"} or callable, default "auto"
        ``"none"``: one label (``0``) for every action — the graph's weights are then the
        empirical :math:`P(s' \mid s)` of the logged behaviour. ``"sign"``: the sign
        pattern of the action vector (a tuple of -1, 0, 1). ``"grid"``: the cell of a
        :class:`GridAbstraction` with side ``cell_size``. ``"auto"`` keeps discrete
        actions (ints, strings, ...) as they are and labels real-valued actions with
        ``"none"``: a continuous action is (almost) never repeated in the same state, so
        every :math:`N(s, a)` would be 1 and the off-policy estimate
        :math:`\hat P(s' \mid s, a)` would carry no information. A callable is used as it
        is.
    cell_size : float or sequence of float
        Required with ``"grid"``.

    Returns
    -------
    callable
        ``label(action) -> hashable``.

    Examples
    --------
    >>> import numpy as np
    >>> from ogahc_nx.abstractions import action_abstraction
    >>> action_abstraction("sign")(np.array([0.3, -0.1, 0.0]))
    (1, -1, 0)
    >>> auto = action_abstraction()
    >>> auto(2), auto(np.array([0.25])), auto("left")
    (2, 0, 'left')
    """
    if callable(kind):
        return kind
    if kind not in ACTION_ABSTRACTIONS:
        raise ParameterError(f"action abstraction must be one of {ACTION_ABSTRACTIONS}, got {kind!r}")
    if kind == "grid":
        if cell_size is None:
            raise ParameterError("the 'grid' action abstraction needs cell_size (--action-cell-size)")
        grid = GridAbstraction(cell_size)
        grid._what, grid._size_name = "action", "action_cell_size"
        return grid
    if cell_size is not None:
        raise ParameterError(f"cell_size is for the 'grid' action abstraction, not {kind!r}", "cell_size")
    if kind == "none":
        return _one_label
    if kind == "sign":
        return _sign_pattern
    return _auto_label


def _one_label(action):
    return 0


def _sign_pattern(action):
    return tuple(int(v) for v in np.sign(_as_vector(action, "action")))


def _is_continuous(a):
    if isinstance(a, (bool, np.bool_)):
        return False
    if isinstance(a, (float, np.floating)):
        return True
    if isinstance(a, (np.ndarray, list, tuple)):
        arr = np.asarray(a)
        return arr.dtype.kind == "f"
    return False


def _auto_label(action):
    if _is_continuous(action):
        return 0
    return hashable(action)


def abstract_transitions(transitions, *, abstraction=None, actions=None, self_loops=None):
    r"""Apply a state and an action abstraction to raw transitions.

    Parameters
    ----------
    transitions : iterable of (obs, action, next_obs)
        Raw transitions (observations as numeric vectors when an abstraction is given).
    abstraction : GridAbstraction, KMeansAbstraction or callable, optional
        Maps an observation to a state. A :class:`KMeansAbstraction` that is not fitted
        yet is fitted on all observations of ``transitions`` first.
    actions : str or callable, optional
        An action abstraction (see :func:`action_abstraction`); default ``"auto"``.
    self_loops : {"keep", "drop"}, optional
        What to do with transitions whose abstract state does not change. Default
        ``"drop"`` when ``abstraction`` is given, else ``"keep"``. With cells small
        relative to a step the self-transitions of a cell outweigh its moves to
        neighbours: every off-policy linkage shrinks and nothing merges. Without an
        abstraction a self-loop is a real event of the model (e.g. a move into a wall)
        and is kept.

    Returns
    -------
    list of tuple
        ``(s, a, s_next)`` with abstract states and action labels.

    Examples
    --------
    >>> from ogahc_nx import GridAbstraction
    >>> from ogahc_nx.abstractions import abstract_transitions
    >>> raw = [((0.1,), 0.5, (0.6,)), ((0.6,), 0.2, (0.8,)), ((0.8,), 0.4, (1.2,))]
    >>> abstract_transitions(raw, abstraction=GridAbstraction(0.5))
    [((0,), 0, (1,)), ((1,), 0, (2,))]
    >>> len(abstract_transitions(raw, abstraction=GridAbstraction(0.5), self_loops="keep"))
    3
    """
    if self_loops is None:
        self_loops = "keep" if abstraction is None else "drop"
    check_arguments("abstract_transitions", self_loops=self_loops)
    label = action_abstraction("auto" if actions is None else actions)
    transitions = list(transitions)
    try:
        states = _states_in_order([x for s, _, t in transitions for x in (s, t)], abstraction)
    except _CellRangeError as err:  # the rows were the states of the transitions
        i = err.row
        raise ParameterError(f"transition {i // 2}, its {'state' if i % 2 == 0 else 'next state'}"
                             f"{err.detail}") from None
    out = []
    drop = self_loops == "drop"
    for (_, a, _), s, t in zip(transitions, states[0::2], states[1::2]):
        if drop and s == t:
            continue
        out.append((s, label(a), t))
    return out


def abstract_counts(counts, *, abstraction=None, actions=None, self_loops=None):
    """:func:`abstract_transitions` for counted transitions ``{(s, a, s_next): n}``.

    A :class:`KMeansAbstraction` that is not fitted yet is fitted on the distinct states.

    Examples
    --------
    >>> from ogahc_nx import GridAbstraction
    >>> from ogahc_nx.abstractions import abstract_counts
    >>> abstract_counts({((0.1,), 0.5, (0.6,)): 2, ((0.6,), 0.2, (0.8,)): 1,
    ...                  ((0.2,), 0.3, (0.7,)): 1}, abstraction=GridAbstraction(0.5))
    {((0,), 0, (1,)): 3}
    """
    if self_loops is None:
        self_loops = "keep" if abstraction is None else "drop"
    check_arguments("abstract_transitions", self_loops=self_loops)
    label = action_abstraction("auto" if actions is None else actions)
    states = _state_map(list(dict.fromkeys(x for s, _, t in counts for x in (s, t))), abstraction)
    out = {}
    for (s, a, t), n in counts.items():
        s, t = states[_key(s)], states[_key(t)]
        if self_loops == "drop" and s == t:
            continue
        key = (s, label(a), t)
        out[key] = out.get(key, 0) + n
    return out


def _key(x):
    """A dict key for an observation (numpy arrays are not hashable)."""
    if isinstance(x, np.ndarray):  # the dtype too: int64 1 and float64 5e-324 have one byte string
        return x.tobytes() + str(x.shape).encode() + x.dtype.str.encode()
    return hashable(x)


def _state_map(observations, abstraction):
    """``{key(obs): state}`` for the observations (fitting an unfitted k-means on all of them)."""
    if abstraction is None:
        return {_key(o): hashable(o) for o in observations}
    if not callable(abstraction):
        raise ParameterError(f"abstraction must be callable, got {abstraction!r}", "abstraction")
    if not observations:
        return {}
    if not hasattr(abstraction, "transform"):
        return {_key(o): abstraction(o) for o in observations}
    return dict(zip(map(_key, observations), _transformed(observations, abstraction)))


def _states_in_order(observations, abstraction):
    """The state of each observation, in their order.

    A grid or k-means abstraction (one with ``transform``) maps all rows at once, and no
    observation is turned into a dict key; a plain callable is still called once per
    distinct observation (:func:`_state_map`).
    """
    if abstraction is None:
        return [hashable(o) for o in observations]
    if callable(abstraction) and hasattr(abstraction, "transform"):
        return _transformed(observations, abstraction) if observations else []
    states = _state_map(observations, abstraction)
    return [states[_key(o)] for o in observations]


def _transformed(observations, abstraction):
    """``abstraction.transform`` of the observations as a list of states (fitting it if needed)."""
    X = np.array([_as_vector(o) for o in observations])
    if _needs_fit(abstraction):
        abstraction.fit(X)
    Y = abstraction.transform(X).tolist()
    if Y and isinstance(Y[0], list):
        Y = [tuple(y) for y in Y]
    return Y


def describe(abstraction):
    """A JSON-ready description of a state abstraction (None for none)."""
    if abstraction is None:
        return None
    if hasattr(abstraction, "params"):
        return abstraction.params()
    return {"kind": "callable", "name": getattr(abstraction, "__name__", repr(abstraction))}

