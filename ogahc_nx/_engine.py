"""Which engine runs the contraction loop of Algorithm 1: ``"auto"``, ``"python"``, ``"numba"``.

The Python engine (:class:`ogahc_nx.Agglomeration`'s own loop) is the readable reference;
``"numba"`` is the compiled kernel of :mod:`ogahc_nx._kernel` (the ``fast`` extra),
bit for bit the same results. Finding out whether Numba is installed does not import it.
"""
import contextlib
import importlib
import importlib.util
import sys

from .errors import ParameterError

__all__ = ["ENGINES", "ENGINE_METHODS", "AUTO_KERNEL_MIN_STATES", "AUTO_SWITCH_SECONDS", "KERNEL_MAX_STATES",
           "KERNEL_COMPILE_SECONDS", "resolve_engine", "numba_available", "kernel_cache_is_cold",
           "kernels_loaded", "kernels_load_without_compiling", "compile_notice"]

ENGINES = ("auto", "python", "numba")

#: What :class:`ogahc_nx.Agglomeration` asks of an engine: the Python engine
#: (:class:`ogahc_nx._python_engine.PythonEngine`) and the compiled one
#: (:class:`ogahc_nx._kernel.Kernel`) both have these, with the same meaning
#: (``tests/test_engines.py`` checks it). ``run(psi, n_clusters)`` and
#: ``step(psi, n_clusters)`` merge; the others read the state as arrays.
ENGINE_METHODS = ("run", "step", "n_merges", "n_clusters", "merges", "merge_tuples",
                  "merge_masses", "slots", "stamps", "leaf_clusters", "masses")

#: ``"auto"`` runs the kernel from this many states on. Below it the Python engine is
#: faster than loading the compiled kernel from Numba's cache (about 0.3-0.5 s here; the
#: very first call, which compiles it, about 20 s), so a small graph never pays that.
AUTO_KERNEL_MIN_STATES = 20_000

#: :class:`ogahc_nx.OGAHC` with ``"auto"`` moves the updates of a smaller graph to the
#: compiled kernels once its re-clusterings with the Python engine have taken this many
#: seconds in all, if the kernels then load from Numba's cache without compiling (about
#: 0.7 s for both, here): a clusterer that keeps re-clustering pays the load once and
#: gains on every later update, while a short run never pays it.
AUTO_SWITCH_SECONDS = 1.0

#: The kernel orders pairs by ``min key * n + max key`` in float64, exact while n**2 is
#: below 2**53: up to this many states (``"auto"`` uses the Python engine beyond).
KERNEL_MAX_STATES = 94_906_265

#: About how long the clustering kernel takes to compile on its first call with an empty
#: Numba cache, on two cores (``benchmarks/bench_compile.py``: 12-27 s, by load).
KERNEL_COMPILE_SECONDS = 20

_notice = None  # compile_notice's callback, None outside it (the library says nothing)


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
    ogahc_nx.ParameterError
        (a ``ValueError``) Unknown engine, or ``"numba"`` with predicate constraints or more than
        :data:`KERNEL_MAX_STATES` states.
    ImportError
        ``"numba"`` without Numba installed (names the ``fast`` extra).
    """
    if engine not in ENGINES:
        raise ParameterError(f"unknown engine {engine!r}; expected one of {ENGINES}", "engine")
    if engine == "python":
        return "python"
    if engine == "numba":
        if predicates:
            raise ParameterError(
                "engine='numba' cannot evaluate predicate constraints (Python callables); "
                "use engine='python', or express them as a PartitionConstraint", "engine"
            )
        if not numba_available():
            raise ImportError("engine='numba' needs Numba: pip install 'ogahc_nx[fast]'")
        if n_states is not None and n_states > KERNEL_MAX_STATES:
            raise ParameterError(
                f"engine='numba' handles up to {KERNEL_MAX_STATES:,} states (its pair keys "
                f"are exact in float64 up to there); this graph has {n_states:,}: use "
                "engine='python'", "engine"
            )
        return _announced("numba", n_states)
    if predicates or (n_states is not None and not
                      AUTO_KERNEL_MIN_STATES <= n_states <= KERNEL_MAX_STATES):
        return "python"
    return _announced("numba", n_states) if numba_available() else "python"


#: The compiled functions that a first call compiles (their callees compile with them),
#: per kernel: the contraction loop, and OGAHC's SMOOTH.
KERNEL_ENTRY_POINTS = {
    "cluster": ("ogahc_nx._kernel", ("_initial_state", "_contract", "_leaf_clusters")),
    "smooth": ("ogahc_nx._smooth_kernel", ("hop_neighbors", "smoothed_edges")),
}


def kernel_cache_is_cold(kernel="cluster"):
    """True if the next call of the compiled ``kernel`` compiles it (nothing in the cache).

    ``kernel``: a key of :data:`KERNEL_ENTRY_POINTS`. Imports Numba and the kernel module
    (nothing is compiled) and reads the index files of Numba's on-disk cache: an entry
    point is cold when it is not yet compiled in this process and the cache holds no
    version of it for the current source file and CPU. Reads Numba internals; where they
    are not as expected, answers False (no announcement rather than a wrong one).
    """
    module, names = KERNEL_ENTRY_POINTS[kernel]
    module = importlib.import_module(module)
    for name in names:
        dispatcher = getattr(module, name)
        if getattr(dispatcher, "overloads", None):
            continue  # compiled or loaded in this process already
        try:
            magic = dispatcher.targetctx.codegen().magic_tuple()
            index = dispatcher._cache._cache_file._load_index()
            if not any(key[1] == magic for key in index):
                return True
        except Exception:  # a Numba whose cache is laid out otherwise
            return False
    return False


def kernels_loaded(kernels=("cluster", "smooth")):
    """True if every one of ``kernels`` is compiled or loaded in this process already.

    Checked without importing Numba: a kernel whose module was never imported is not
    loaded. Keys of :data:`KERNEL_ENTRY_POINTS`.
    """
    for kernel in kernels:
        module, names = KERNEL_ENTRY_POINTS[kernel]
        module = sys.modules.get(module)
        # (under NUMBA_DISABLE_JIT the entry points are plain functions: not loaded)
        if module is None or not all(getattr(getattr(module, name), "overloads", None)
                                     for name in names):
            return False
    return True


def kernels_load_without_compiling(kernels=("cluster", "smooth")):
    """True if Numba is installed and none of ``kernels`` would compile on its next call.

    Imports Numba and the kernel modules where needed (see :func:`kernel_cache_is_cold`);
    False where they cannot be imported or are not compiled kernels (``NUMBA_DISABLE_JIT``).
    """
    if not numba_available():
        return False
    try:
        for kernel in kernels:
            module, names = KERNEL_ENTRY_POINTS[kernel]
            module = importlib.import_module(module)
            if not all(hasattr(getattr(module, name), "overloads") for name in names):
                return False  # NUMBA_DISABLE_JIT: the "kernels" would run as Python
        return not any(kernel_cache_is_cold(kernel) for kernel in kernels)
    except ImportError:  # a Numba that does not import
        return False


@contextlib.contextmanager
def compile_notice(callback):
    """Within the block, call ``callback(line)`` once before the clustering kernel compiles.

    The command line's way to say why its first run with the compiled engine pauses:
    ``callback`` gets ``"compiling the clustering kernel, once, about N s"`` when an
    engine resolves to ``"numba"`` for a run (``n_states`` known) while the kernel's
    cache is cold (:func:`kernel_cache_is_cold`), at most once per block. Outside such a
    block the library prints nothing.

    Examples
    --------
    >>> from ogahc_nx._engine import compile_notice, resolve_engine
    >>> with compile_notice(print):
    ...     resolve_engine("python", n_states=10**6)  # no kernel, no line
    'python'
    """
    global _notice
    previous, _notice = _notice, [callback]
    try:
        yield
    finally:
        _notice = previous


def _announced(engine, n_states):
    """``engine``, after the :func:`compile_notice` line if the kernel is about to compile."""
    notice = _notice
    if notice and n_states is not None:
        callback = notice.pop()  # checked once per block: the cache only warms up
        if kernel_cache_is_cold("cluster"):
            callback(f"compiling the clustering kernel, once, about {KERNEL_COMPILE_SECONDS} s")
    return engine
