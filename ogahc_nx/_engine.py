"""Which engine runs the contraction loop of Algorithm 1: ``"auto"``, ``"python"``, ``"numba"``.

The Python engine (:class:`ogahc_nx.Agglomeration`'s own loop) is the readable reference;
``"numba"`` is the compiled kernel of :mod:`ogahc_nx._kernel` (the ``fast`` extra),
bit for bit the same results. Finding out whether Numba is installed does not import it.
"""
import importlib.util

__all__ = ["ENGINES", "AUTO_KERNEL_MIN_STATES", "KERNEL_MAX_STATES", "resolve_engine",
           "numba_available"]

ENGINES = ("auto", "python", "numba")

#: ``"auto"`` runs the kernel from this many states on. Below it the Python engine is
#: faster than loading the compiled kernel from Numba's cache (about 0.3-0.5 s here; the
#: very first call, which compiles it, about 20 s), so a small graph never pays that.
AUTO_KERNEL_MIN_STATES = 20_000

#: The kernel orders pairs by ``min key * n + max key`` in float64, exact while n**2 is
#: below 2**53: up to this many states (``"auto"`` uses the Python engine beyond).
KERNEL_MAX_STATES = 94_906_265


def numba_available():
    """True if Numba can be imported (checked without importing it)."""
    return importlib.util.find_spec("numba") is not None


def resolve_engine(engine, *, predicates=False, n_states=None):
    """``"python"`` or ``"numba"`` for the ``engine`` argument.

    ``"auto"`` is Numba when it is installed, no predicate constraint is given (predicates
    are Python callables, evaluated by the Python engine only) and the graph has at least
    :data:`AUTO_KERNEL_MIN_STATES` and at most :data:`KERNEL_MAX_STATES` states
    (``n_states``; None counts as large).

    Raises
    ------
    ValueError
        Unknown engine, or ``"numba"`` with predicate constraints or more than
        :data:`KERNEL_MAX_STATES` states.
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
        if n_states is not None and n_states > KERNEL_MAX_STATES:
            raise ValueError(
                f"engine='numba' handles up to {KERNEL_MAX_STATES:,} states (its pair keys "
                f"are exact in float64 up to there); this graph has {n_states:,}: use "
                "engine='python'"
            )
        return "numba"
    if predicates or (n_states is not None and not
                      AUTO_KERNEL_MIN_STATES <= n_states <= KERNEL_MAX_STATES):
        return "python"
    return "numba" if numba_available() else "python"
