"""Which engine runs the contraction loop of Algorithm 1: ``"auto"``, ``"python"``, ``"numba"``.

The Python engine (:class:`ogahc_nx.Agglomeration`'s own loop) is the readable reference;
``"numba"`` is the compiled kernel of :mod:`ogahc_nx._kernel` (the ``fast`` extra),
bit for bit the same results. Finding out whether Numba is installed does not import it.
"""
import importlib.util

__all__ = ["ENGINES", "resolve_engine", "numba_available"]

ENGINES = ("auto", "python", "numba")


def numba_available():
    """True if Numba can be imported (checked without importing it)."""
    return importlib.util.find_spec("numba") is not None


def resolve_engine(engine, *, predicates=False):
    """``"python"`` or ``"numba"`` for the ``engine`` argument.

    ``"auto"`` is Numba when installed and no predicate constraint is given (predicates
    are Python callables, evaluated by the Python engine only).

    Raises
    ------
    ValueError
        Unknown engine, or ``"numba"`` with predicate constraints.
    ImportError
        ``"numba"`` without Numba installed (names the ``fast`` extra).
    """
    if engine not in ENGINES:
        raise ValueError(f"unknown engine {engine!r}; expected one of {ENGINES}")
    if engine == "python":
        return "python"
    if engine == "numba":
        if predicates:
            raise ValueError(
                "engine='numba' cannot evaluate predicate constraints (Python callables); "
                "use engine='python', or express them as a PartitionConstraint"
            )
        if not numba_available():
            raise ImportError("engine='numba' needs Numba: pip install 'ogahc_nx[fast]'")
        return "numba"
    return "numba" if not predicates and numba_available() else "python"
