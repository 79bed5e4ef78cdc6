"""Declarative argument checks: constraints, and a table of them checked at once.

In the spirit of scikit-learn's ``_param_validation``: a table maps each argument to the
constraints it may satisfy (:class:`Interval`, :class:`Options`, ``"boolean"``,
``"callable"``, ``None``, a type); :func:`validate_parameters` checks values against it and
raises :class:`~ogahc_nx.errors.ParameterError` naming the argument. The tables of the
public entry points are in :mod:`ogahc_nx.validation`, which exports these names.
"""
import contextvars
import functools
from numbers import Integral, Real

from .errors import ParameterError

__all__ = ["Interval", "Options", "validate_parameters", "check_int", "check_real",
           "skip_nested_checks", "nested_checks_skipped"]

class Interval:
    """The numbers of ``kind`` (``Integral`` or ``Real``) between ``left`` and ``right``.

    ``None`` for a bound leaves that side open to infinity (where an infinite real is
    allowed); ``closed`` is ``"both"``, ``"left"``, ``"right"`` or ``"neither"``. Booleans
    are never numbers here, and NaN is in no interval. A value that satisfies it is
    returned as an ``int`` or a ``float``. ``description`` replaces the words of messages
    (``"a finite number >= 0"``); ``message`` the whole message, as for :class:`Options`.

    Examples
    --------
    >>> from numbers import Integral, Real
    >>> from ogahc_nx.validation import Interval
    >>> str(Interval(Integral, 1, None)), str(Interval(Real, 0, 1, closed="right"))
    ('an integer >= 1', 'a real number in (0, 1]')
    >>> Interval(Real, 0, None).is_satisfied_by(float("inf")), Interval(Integral, 1, None).is_satisfied_by(True)
    (True, False)
    """

    def __init__(self, kind, left, right, *, closed="both", description=None, message=None):
        if kind not in (Integral, Real):
            raise TypeError(f"kind must be numbers.Integral or numbers.Real, got {kind!r}")
        if closed not in ("both", "left", "right", "neither"):
            raise ValueError(f"closed must be 'both', 'left', 'right' or 'neither', got {closed!r}")
        self.kind, self.left, self.right, self.closed = kind, left, right, closed
        self.description, self.message = description, message

    def is_satisfied_by(self, value):
        if isinstance(value, bool) or not isinstance(value, self.kind) or value != value:
            return False
        if self.left is not None and (value < self.left or (
                value == self.left and self.closed in ("right", "neither"))):
            return False
        return self.right is None or not (value > self.right or (
            value == self.right and self.closed in ("left", "neither")))

    def convert(self, value):
        return int(value) if self.kind is Integral else float(value)

    def __str__(self):
        if self.description is not None:
            return self.description
        what = "an integer" if self.kind is Integral else "a real number"
        if self.left is None and self.right is None:
            return what
        if self.right is None:
            return f"{what} {'>=' if self.closed in ('both', 'left') else '>'} {self.left:g}"
        if self.left is None:
            return f"{what} {'<=' if self.closed in ('both', 'right') else '<'} {self.right:g}"
        low = "[" if self.closed in ("both", "left") else "("
        high = "]" if self.closed in ("both", "right") else ")"
        return f"{what} in {low}{self.left:g}, {self.right:g}{high}"


class Options:
    """One of a fixed set of values (strings of a vocabulary, ``True``/``False``, ...).

    ``message``, if given, is the whole message of a value that satisfies no constraint
    of its argument, formatted with ``name``, ``value`` and ``options`` (for a wording
    older than the tables: ``"unknown criterion {value!r}; expected one of {options}"``).

    Examples
    --------
    >>> from ogahc_nx.validation import Options
    >>> str(Options(("ncut", "m")))
    "one of ('ncut', 'm')"
    """

    def __init__(self, options, *, message=None):
        self.options = tuple(options)
        self.message = message

    def is_satisfied_by(self, value):
        # by equality and type, so that 1 is not True and 1.0 not the option 1
        return any(value == o and type(value) is type(o) for o in self.options)

    def convert(self, value):
        return value

    def __str__(self):
        return f"one of {self.options!r}"


class _Named:
    """``"boolean"``, ``"callable"``, ``None`` or a type, as a constraint."""

    def __init__(self, constraint):
        self.constraint = constraint

    def is_satisfied_by(self, value):
        c = self.constraint
        if c is None:
            return value is None
        if c == "boolean":
            return isinstance(value, (bool, _numpy_bool()))
        if c == "callable":
            return callable(value)
        return isinstance(value, c)

    def convert(self, value):
        return bool(value) if self.constraint == "boolean" else value

    def __str__(self):
        c = self.constraint
        if c is None:
            return "None"
        if c == "boolean":
            return "True or False"
        if c == "callable":
            return "a callable"
        return f"a {c.__name__}"


def _numpy_bool():
    """NumPy's bool type, if NumPy is loaded (a ``numpy.bool_`` is a boolean too)."""
    import sys

    np = sys.modules.get("numpy")
    return (np.bool_,) if np is not None else ()


def _constraint(c):
    return c if hasattr(c, "is_satisfied_by") else _Named(c)


def validate_parameters(constraints, values):
    """Check ``values`` against the table ``constraints``; return them converted.

    Parameters
    ----------
    constraints : dict
        ``{argument: [constraint, ...]}``; a value must satisfy one of the constraints of
        its argument: an :class:`Interval`, :class:`Options`, ``"boolean"``,
        ``"callable"``, ``None`` or a type.
    values : dict
        ``{argument: value}``; every argument must be in the table.

    Returns
    -------
    dict
        ``{argument: value}``, in the order of ``values``: integers as ``int``, reals as
        ``float``, booleans as ``bool``.

    Raises
    ------
    ogahc_nx.errors.ParameterError
        (a ``ValueError`` and a ``TypeError``) naming the first argument that satisfies
        none of its constraints, what it must be, and the bad value; its ``parameter``
        attribute is the argument's name.

    Examples
    --------
    >>> from numbers import Integral, Real
    >>> from ogahc_nx.validation import Interval, validate_parameters
    >>> table = {"t_o": [Interval(Integral, 1, None)], "t_p": [Interval(Real, 0, 1)]}
    >>> validate_parameters(table, {"t_o": 10, "t_p": 1})
    {'t_o': 10, 't_p': 1.0}
    >>> try:
    ...     validate_parameters(table, {"t_o": 0, "t_p": 0.2})
    ... except ValueError as err:
    ...     print(err, "|", err.parameter)
    t_o must be an integer >= 1, got 0 | t_o
    """
    if _NESTED.get():  # inside an entry point that checked them (skip_nested_checks)
        return dict(values)
    return _checked(constraints, values)


def _checked(constraints, values):
    checked = {}
    for name, value in values.items():
        allowed = [_constraint(c) for c in constraints[name]]
        for c in allowed:
            if c.is_satisfied_by(value):
                checked[name] = c.convert(value)
                break
        else:
            message = next((c.message for c in allowed if getattr(c, "message", None)), None)
            if message is None:
                what = " or ".join(str(c) for c in allowed)
                raise ParameterError(f"{name} must be {what}, got {value!r}", name)
            options = next((c.options for c in allowed if isinstance(c, Options)), ())
            raise ParameterError(message.format(name="{" + name + "}", value=value,
                                                options=options), name)
    return checked


def check_int(name, value, minimum=None, maximum=None):
    """One integer argument, checked with :func:`validate_parameters`; ``int(value)``.

    Examples
    --------
    >>> from ogahc_nx.validation import check_int
    >>> check_int("n_steps", 3, 1)
    3
    >>> check_int("n_steps", 2.5, 1)
    Traceback (most recent call last):
    ...
    ogahc_nx.errors.ParameterError: n_steps must be an integer >= 1, got 2.5
    """
    return validate_parameters({name: [Interval(Integral, minimum, maximum)]}, {name: value})[name]


def check_real(name, value, low=None, high=None, *, closed="both"):
    """One real argument (not NaN), checked with :func:`validate_parameters`; ``float(value)``.

    ``None`` for a bound leaves it open (infinite values allowed on that side).

    Examples
    --------
    >>> from ogahc_nx.validation import check_real
    >>> check_real("slip", 0, 0, 1)
    0.0
    >>> check_real("alpha", 0, 0, 1, closed="right")
    Traceback (most recent call last):
    ...
    ogahc_nx.errors.ParameterError: alpha must be a real number in (0, 1], got 0
    """
    return validate_parameters({name: [Interval(Real, low, high, closed=closed)]}, {name: value})[name]


#: True inside a function decorated with :func:`skip_nested_checks`.
_NESTED = contextvars.ContextVar("ogahc_nx_nested_checks_skipped", default=False)


def nested_checks_skipped():
    """Whether the caller runs inside a function decorated with :func:`skip_nested_checks`.

    Examples
    --------
    >>> from ogahc_nx.validation import nested_checks_skipped, skip_nested_checks
    >>> nested_checks_skipped(), skip_nested_checks(nested_checks_skipped)()
    (False, True)
    """
    return _NESTED.get()


def skip_nested_checks(func):
    """Run ``func`` with the argument checks of the public functions it calls skipped.

    For a function whose arguments its caller checked with the table of the entry point
    (as scikit-learn's ``prefer_skip_nested_validation``): the public functions it calls
    with those values (``agglomerative_clustering``, ``OGAHC``, ``smooth``, ...) do not
    check them again. :func:`validate_parameters` (and so :func:`check_arguments` and the
    ``check_*`` functions built on it) and :func:`check_stop` return the values as given
    inside; checks of data (graphs, partitions, files) still run.

    Examples
    --------
    >>> from ogahc_nx.validation import check_rho, skip_nested_checks
    >>> skip_nested_checks(lambda: check_rho(-1))()  # trusted: checked by the caller
    -1
    """
    @functools.wraps(func)
    def run(*args, **kwargs):
        token = _NESTED.set(True)
        try:
            return func(*args, **kwargs)
        finally:
            _NESTED.reset(token)

    return run
