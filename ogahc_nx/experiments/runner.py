r"""Run the tasks of an experiment on a :class:`concurrent.futures.Executor` and write its outputs.

An experiment is a list of independent *tasks* (typically one task per random MDP, all
settings of that MDP inside it) and a top-level, picklable function that maps one task
to its result. :func:`run_tasks` fans the tasks out

* in-process, one after the other (``workers=1``; for debugging and profiling),
* over a local process pool (the default; one worker per CPU), or
* over a Dask cluster (``scheduler="tcp://host:8786"``; the ``distributed`` extra),
  through :meth:`distributed.Client.get_executor`, so that a sweep of thousands of
  MDPs needs no change but the scheduler address,

and returns the results in task order, whatever order they finish in. Randomness must
come from the task itself: :func:`task_seeds` gives every task its own
:class:`numpy.random.SeedSequence` derived from ``(seed, task index)`` alone, and
:func:`derive_seed` turns it into integer seeds for named purposes inside the task. The
numbers therefore do not depend on the executor, the worker count or the scheduling
order, and task ``i`` of a run with 50 tasks equals task ``i`` of a run with 5.

The output helpers :func:`write_csv`, :func:`write_summary` and :func:`save_figure` write
atomically: to a temporary file in the target directory, renamed over the target only
when complete, so an interrupted run never leaves a half-written file behind.
"""
import contextlib
import csv
import io
import json
import math
import multiprocessing
import os
import zlib
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from numbers import Integral
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from ..validation import check_arguments
from ..atomic import atomic_path, staged_files
from ..persistence import jsonable

__all__ = [
    "run_tasks",
    "make_executor",
    "task_seeds",
    "derive_seed",
    "write_csv",
    "write_summary",
    "write_experiment_outputs",
    "save_figure",
    "add_runner_arguments",
    "task_store",
    "mean_sem",
    "ttest_pvalue",
    "SINGLE_THREAD_ENV",
    "POOL_PRELOAD",
]

#: Environment of process-pool workers: one BLAS/OpenMP thread each. With one thread per
#: core already busy with a task, oversubscribed BLAS threads make eigen-solves and
#: dense linear algebra orders of magnitude slower.
SINGLE_THREAD_ENV = {
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "VECLIB_MAXIMUM_THREADS": "1",
    "NUMEXPR_NUM_THREADS": "1",
}


# -- seeds ----------------------------------------------------------------------------------
def task_seeds(seed, n_tasks):
    """One :class:`numpy.random.SeedSequence` per task, from ``(seed, task index)`` alone.

    Task ``i`` gets ``SeedSequence(seed, spawn_key=(i,))``, the ``i``-th child of
    ``SeedSequence(seed).spawn(...)``: it does not depend on ``n_tasks``, so a larger
    sweep extends a smaller one.

    Parameters
    ----------
    seed : int >= 0
    n_tasks : int >= 0

    Returns
    -------
    list of numpy.random.SeedSequence

    Examples
    --------
    >>> from ogahc_nx.experiments import task_seeds
    >>> a, b = task_seeds(7, 2), task_seeds(7, 5)
    >>> [s.spawn_key for s in a]
    [(0,), (1,)]
    >>> a[1].generate_state(1) == b[1].generate_state(1)
    array([ True])
    """
    seed, n_tasks = check_arguments("task_seeds", seed=seed, n_tasks=n_tasks).values()
    return [np.random.SeedSequence(seed, spawn_key=(i,)) for i in range(n_tasks)]


def derive_seed(seq, *keys):
    """A 32-bit integer seed for one named purpose inside a task.

    The seed depends only on ``seq`` (see :func:`task_seeds`) and ``keys``; integer keys
    are used as they are, any other key (a string, a float parameter value) by the CRC-32
    of its ``repr``. Use distinct keys for distinct random streams of a task, e.g.
    ``derive_seed(seq, "mdp")`` and ``derive_seed(seq, "trajectory", chi, eps)``.

    Returns
    -------
    int in ``[0, 2**32)``, usable as ``seed=`` of NumPy and NetworkX functions.

    Examples
    --------
    >>> from ogahc_nx.experiments import derive_seed, task_seeds
    >>> seq = task_seeds(0, 1)[0]
    >>> derive_seed(seq, "mdp") == derive_seed(seq, "mdp") != derive_seed(seq, "trajectory")
    True
    """
    if not isinstance(seq, np.random.SeedSequence):
        raise TypeError(f"seq must be a numpy.random.SeedSequence, got {type(seq).__name__}")
    path = tuple(seq.spawn_key) + tuple(_key_int(k) for k in keys)
    child = np.random.SeedSequence(seq.entropy, spawn_key=path)
    return int(child.generate_state(1, dtype=np.uint32)[0])


def _key_int(key):
    if isinstance(key, Integral) and not isinstance(key, bool) and key >= 0:
        return int(key)
    return zlib.crc32(repr(key).encode()) | (1 << 32)  # never equal to a small int key


# -- executors ------------------------------------------------------------------------------
#: What the fork server of the local pools imports once, before it forks any worker.
POOL_PRELOAD = ("numpy", "scipy.sparse", "networkx", "ogahc_nx", "ogahc_nx.experiments.figure1",
                "ogahc_nx.experiments.figure2", "ogahc_nx.experiments.figure4",
                "ogahc_nx.experiments.skill_kinds")


def _pool_context():
    """The start method of the pool workers: a preloaded fork server, else spawn."""
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("spawn")
    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload(["__main__", *POOL_PRELOAD])  # (read when the server starts)
    return ctx


def _default_workers():
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


@contextlib.contextmanager
def _environment(env):
    saved = {k: os.environ.get(k) for k in env}
    os.environ.update(env)
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


@contextlib.contextmanager
def make_executor(*, workers=None, scheduler=None):
    """A :class:`concurrent.futures.Executor` for :func:`run_tasks`, as a context manager.

    Parameters
    ----------
    workers : int, optional
        Size of the local process pool (default: the CPUs available to this process).
        ``1`` yields ``None``: run in-process. Ignored with ``scheduler``.
    scheduler : str, optional
        Address of a Dask scheduler (``"tcp://host:8786"``). Yields
        ``distributed.Client(scheduler).get_executor()``; the client is closed on exit.
        Needs the ``distributed`` extra on this machine and ``ogahc_nx`` installed on the
        workers.

    Yields
    ------
    concurrent.futures.Executor or None

    Raises
    ------
    ValueError
        If the scheduler cannot be reached.
    ImportError
        If ``scheduler`` is given and ``distributed`` is not installed.

    Notes
    -----
    Pool workers never fork the (possibly multi-threaded) parent. Where the platform has
    one (Linux, macOS), they are forked from a *fork server*: a fresh single-threaded
    interpreter started with the first pool, with :data:`SINGLE_THREAD_ENV` in its
    environment, that imports NumPy, SciPy, NetworkX, the package and its experiments once
    (:data:`POOL_PRELOAD`, and the main script) and is reused by every later pool of the
    process. A worker then starts in milliseconds instead of paying these imports (about
    0.7 s each). Elsewhere (Windows) the workers are spawned, each a fresh interpreter with
    :data:`SINGLE_THREAD_ENV`. Either way every worker runs single-threaded BLAS from its
    first NumPy import on; the parent's environment is restored when the pool shuts down
    (the fork server keeps the environment it started with; one that other code of the
    process started before is reused as it is).
    """
    if scheduler is not None:
        if not isinstance(scheduler, str) or not scheduler:
            raise ParameterError(f"scheduler must be a Dask scheduler address string, got {scheduler!r}")
        try:
            from distributed import Client
        except ImportError:
            raise ImportError(
                "running on a Dask cluster (scheduler=...) needs the 'distributed' extra: "
                "pip install 'ogahc_nx[distributed]'"
            ) from None
        try:
            client = Client(scheduler)
        except OSError as err:  # unreachable or not a scheduler: the user's address
            raise ParameterError(f"cannot connect to the Dask scheduler at {scheduler!r}: {err}") from None
        try:
            yield client.get_executor()
        finally:
            client.close()
        return
    workers = _default_workers() if workers is None else check_arguments(
        "make_executor", workers=workers)["workers"]
    if workers == 1:
        yield None
        return
    with _environment(SINGLE_THREAD_ENV):
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=_pool_context())
        try:
            yield pool
        finally:
            pool.shutdown(wait=True, cancel_futures=True)


def run_tasks(func, tasks, *, workers=None, scheduler=None, executor=None, progress=True, desc=None,
              store=None):
    """Apply ``func`` to every task, in parallel; return the results in task order.

    Parameters
    ----------
    func : callable
        ``func(task) -> result``; a top-level (picklable) function unless ``workers=1``.
        Results must be picklable.
    tasks : iterable
        The tasks (picklable), each passed to ``func`` as its only argument.
    workers : int, optional
        Local process-pool size (default: CPUs available); ``1`` runs in-process.
    scheduler : str, optional
        A Dask scheduler address: run on that cluster (see :func:`make_executor`).
    executor : concurrent.futures.Executor, optional
        Use this executor (not shut down here) instead of making one; ``workers`` and
        ``scheduler`` must then be left unset.
    progress : bool, default True
        Show a tqdm progress bar (on stderr), advanced as tasks complete.
    desc : str, optional
        Label of the progress bar.
    store : ogahc_nx.experiments.checkpoint.TaskStore, optional
        Keep each task's result as it completes, and take the results of tasks already
        in the store instead of running them again (a resumed sweep). The results must
        then be data (see :func:`~ogahc_nx.experiments.checkpoint.encode_result`): the
        store keeps JSON, never pickles.

    Returns
    -------
    list
        ``[func(t) for t in tasks]``, computed wherever.

    Raises
    ------
    Exception
        The first exception raised by a task (the remaining tasks are cancelled).

    Examples
    --------
    >>> from ogahc_nx.experiments import run_tasks
    >>> run_tasks(abs, [-3, 1, -2], workers=1, progress=False)
    [3, 1, 2]
    """
    from tqdm.auto import tqdm

    if not callable(func):
        raise TypeError(f"func must be callable, got {type(func).__name__}")
    tasks = list(tasks)
    results = [None] * len(tasks)
    todo, keys = list(range(len(tasks))), None
    if store is not None:
        from .checkpoint import task_key

        keys = [task_key(func, t) for t in tasks]
        todo = []
        for i, key in enumerate(keys):
            found, result = store.get(key)
            if found:
                results[i] = result
            else:
                todo.append(i)
    bar = tqdm(total=len(tasks), initial=len(tasks) - len(todo), desc=desc, disable=not progress,
               unit="task", dynamic_ncols=True)

    def done(i, result):
        results[i] = result
        if store is not None:
            store.put(keys[i], result)
        bar.update(1)

    try:
        if executor is not None:
            if workers is not None or scheduler is not None:
                raise ParameterError("give either executor or workers/scheduler, not both")
            if not isinstance(executor, Executor):
                raise TypeError(f"executor must be a concurrent.futures.Executor, got {type(executor).__name__}")
            _run_on(executor, func, tasks, todo, done)
            return results
        if not todo:
            return results
        with make_executor(workers=workers, scheduler=scheduler) as ex:
            if ex is None:
                for i in todo:
                    done(i, func(tasks[i]))
            else:
                _run_on(ex, func, tasks, todo, done)
            return results
    finally:
        bar.close()


def _run_on(executor, func, tasks, todo, done):
    futures = {executor.submit(func, tasks[i]): i for i in todo}
    try:
        for fut in as_completed(futures):
            done(futures[fut], fut.result())
    except BaseException:
        for fut in futures:
            fut.cancel()
        raise


# -- outputs --------------------------------------------------------------------------------
@contextlib.contextmanager
def _atomic_path(path):
    """:func:`ogahc_nx.atomic.atomic_path`, creating the target's directory first."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        yield tmp


def write_csv(path, rows, *, fieldnames=None):
    """Write a tidy table (a sequence of dicts, one per row) as CSV, atomically.

    Parameters
    ----------
    path : str or path-like
    rows : sequence of dict
        Every row has the same keys (a missing key is an error, not a blank cell).
    fieldnames : sequence of str, optional
        Column order; by default the keys of the first row.

    Returns
    -------
    pathlib.Path
        ``path``.

    Notes
    -----
    Floats are written with ``repr`` (the shortest string that round-trips), ``None``
    as an empty cell.
    """
    rows = list(rows)
    if fieldnames is None:
        if not rows:
            raise ValueError("write_csv needs rows or fieldnames")
        fieldnames = list(rows[0])
    fieldnames = list(fieldnames)
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=fieldnames, extrasaction="raise", lineterminator="\n")
    writer.writeheader()
    for i, row in enumerate(rows):
        missing = [k for k in fieldnames if k not in row]
        if missing:
            raise ValueError(f"row {i} has no value for columns {missing}")
        writer.writerow({k: _cell(v) for k, v in row.items()})
    with _atomic_path(path) as tmp:
        with open(tmp, "w", newline="", encoding="utf-8") as f:
            f.write(buf.getvalue())
    return Path(path)


def _cell(v):
    if v is None:
        return ""
    if isinstance(v, (np.floating, float)):
        return repr(float(v))
    if isinstance(v, np.integer):
        return int(v)
    return v


def write_summary(path, summary, *, parameters=None, seed=None):
    """Write an experiment summary as JSON, atomically, stamped with what produced it.

    The file holds ``summary`` plus ``"parameters"``, ``"seed"`` and
    ``"ogahc_nx_version"`` (and the NumPy, SciPy, NetworkX versions). NumPy scalars and
    arrays become JSON numbers and lists; NaN and infinities become ``null``.

    Parameters
    ----------
    path : str or path-like
    summary : dict
    parameters : dict, optional
        The run's parameters; also taken from ``summary["parameters"]``.
    seed : int, optional
        The run's seed; also taken from ``summary["seed"]``.

    Returns
    -------
    dict
        The document written.
    """
    import networkx
    import scipy

    from .. import __version__

    if not isinstance(summary, dict):
        raise TypeError(f"summary must be a dict, got {type(summary).__name__}")
    doc = dict(summary)
    if parameters is not None:
        doc["parameters"] = parameters
    if seed is not None:
        doc["seed"] = seed
    doc.setdefault("parameters", {})
    doc.setdefault("seed", None)
    doc["ogahc_nx_version"] = __version__
    doc["versions"] = {"numpy": np.__version__, "scipy": scipy.__version__, "networkx": networkx.__version__}
    doc = jsonable(doc)
    text = json.dumps(doc, indent=2, allow_nan=False) + "\n"
    with _atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
    return doc


def write_experiment_outputs(out, name, summary, *, tables=(), figures=(), kept=(), seed=None):
    """Write an experiment's outputs into ``out`` and its summary as ``{name}.json``.

    Parameters
    ----------
    out : path-like
    name : str
        The experiment's name: the summary goes to ``out / f"{name}.json"``.
    summary : dict
        Updated in place: ``"outputs"`` lists the files — by name in the JSON (so a
        results folder can move), as full paths in the returned dict — and ``"seed"``.
    tables : iterable of (file name, rows)
        Tidy CSVs (see :func:`write_csv`).
    figures : iterable of (file name, matplotlib figure)
        Saved with :func:`save_figure` (and closed).
    kept : iterable of file names
        Outputs already in ``out`` that this call does not rewrite (listed only).
    seed : int, optional
    """
    out = Path(out)
    with staged_files(out, manifest=f"{name}.json") as stage:  # all or none replace the old
        names = [write_csv(stage / file, rows).name for file, rows in tables]
        names += list(kept)
        names += [save_figure(fig, stage / file).name for file, fig in figures]
        names.append(f"{name}.json")
        summary["outputs"] = names
        write_summary(stage / f"{name}.json", summary, seed=seed)
    paths = [out / n for n in names]
    summary["outputs"] = [str(p) for p in paths]
    summary["seed"] = seed
    return summary


def new_figure(nrows=1, ncols=1, **kwargs):
    """A figure and its axes, made without pyplot: no backend is chosen or changed.

    The experiments draw their figures with this, so that plotting from a notebook or a
    GUI session leaves its backend (and ``plt.show()``) alone, and a headless run needs no
    display. Keyword arguments go to :class:`matplotlib.figure.Figure` (e.g. ``figsize``).

    Examples
    --------
    >>> from ogahc_nx.experiments.runner import new_figure
    >>> fig, (a, b) = new_figure(2, 1, figsize=(4, 5))
    >>> len(fig.axes), fig.get_size_inches().tolist()
    (2, [4.0, 5.0])
    """
    from matplotlib.figure import Figure

    fig = Figure(**kwargs)
    return fig, fig.subplots(nrows, ncols)


def save_figure(fig, path, *, dpi=150):
    """Save a matplotlib figure atomically (format from the suffix) and close it.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    import matplotlib.pyplot as plt

    path = Path(path)
    fmt = path.suffix.lstrip(".") or "png"
    try:
        with _atomic_path(path) as tmp:
            fig.savefig(tmp, format=fmt, dpi=dpi, bbox_inches="tight", metadata=_figure_metadata(fmt))
    finally:
        plt.close(fig)
    return path


def _figure_metadata(fmt):
    # No creation dates or software versions: the same run gives the same bytes.
    if fmt == "png":
        return {"Software": None}
    if fmt in ("pdf", "svg"):
        return {"Creator": None, "Producer": None, "CreationDate": None} if fmt == "pdf" else {"Date": None}
    return None


# -- statistics -----------------------------------------------------------------------------
def mean_sem(values):
    """``{"mean", "sem", "n"}`` of a sample; the SEM is ``std(ddof=1) / sqrt(n)``.

    The SEM of a single value, and everything of an empty sample, is ``None`` (JSON
    ``null``): not a number one could plot as zero.

    Examples
    --------
    >>> from ogahc_nx.experiments import mean_sem
    >>> mean_sem([0.5, 0.75, 1.0])
    {'mean': 0.75, 'sem': 0.1443, 'n': 3}
    >>> mean_sem([0.5])
    {'mean': 0.5, 'sem': None, 'n': 1}
    """
    x = np.asarray(list(values), dtype=float)
    n = int(x.size)
    if n == 0:
        return {"mean": None, "sem": None, "n": 0}
    mean = float(math.fsum(x.tolist()) / n)
    sem = float(np.std(x, ddof=1) / math.sqrt(n)) if n > 1 else None
    return {"mean": mean, "sem": sem, "n": n}


def ttest_pvalue(a, b):
    """Two-sided p-value of Student's independent two-sample t-test (equal variances).

    :func:`scipy.stats.ttest_ind` with ``equal_var=True``, as in the paper. ``None``
    when the test is undefined (fewer than two values in a sample; both samples
    constant) instead of a NaN with a warning.

    Examples
    --------
    >>> from ogahc_nx.experiments import ttest_pvalue
    >>> round(ttest_pvalue([0.9, 0.8, 0.85, 0.95], [0.6, 0.7, 0.65, 0.75]), 4)
    0.0047
    >>> ttest_pvalue([1.0, 1.0], [1.0, 1.0]) is None
    True
    """
    import warnings

    from scipy import stats

    a, b = np.asarray(list(a), dtype=float), np.asarray(list(b), dtype=float)
    if a.size < 2 or b.size < 2:
        return None
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore", RuntimeWarning)
        p = float(stats.ttest_ind(a, b, equal_var=True).pvalue)
    return p if math.isfinite(p) else None


# -- command line ---------------------------------------------------------------------------
def add_runner_arguments(parser, *, default_seed=0):
    """Add the options every experiment shares to an :mod:`argparse` parser.

    ``--out DIR`` (required), ``--seed``, ``--quick``, ``--workers``, ``--scheduler``,
    ``--no-progress``, ``--resume``. An experiment adds its own (e.g. ``--n-mdps``) next to them.
    """
    parser.add_argument("--out", required=True, metavar="DIR", help="directory for the CSV, JSON and PNG outputs")
    parser.add_argument("--seed", type=int, default=default_seed, help=f"master seed (default {default_seed})")
    parser.add_argument("--quick", action="store_true", help="a small run, for a first look and for tests")
    parser.add_argument("--workers", type=int, default=None, metavar="N",
                        help="local worker processes (default: one per CPU; 1 = in-process)")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="run on a Dask cluster at this scheduler address (needs the 'distributed' extra)")
    parser.add_argument("--no-progress", dest="progress", action="store_false", help="no progress bar")
    parser.add_argument("--resume", action="store_true",
                        help="reuse the results of tasks finished by an interrupted run into the same "
                             "--out (refused if that run had other parameters)")
    return parser


def task_store(out, name, parameters, seed, *, resume=False):
    """The :class:`~ogahc_nx.experiments.checkpoint.TaskStore` of an experiment's sweep.

    ``out / ".tasks" / name``, identified by the experiment's name, parameters and seed;
    ``None`` when ``out`` is None (nothing is kept). With ``resume`` the results of an
    earlier run with the same identity are reused.
    """
    if out is None:
        if resume:
            raise ParameterError("resume needs out, the output directory of the interrupted run")
        return None
    from .checkpoint import TaskStore

    identity = {"experiment": name, "parameters": jsonable(parameters), "seed": seed}
    return TaskStore(Path(out) / ".tasks" / name, identity, resume=resume)
