r"""Resumable sweeps: keep each finished task's result, skip it when the sweep is run again.

A sweep interrupted part-way (a lost worker, a killed job) loses nothing but the tasks
that were running. :class:`TaskStore` is a directory with

* ``sweep.json`` — what the sweep is (experiment name, parameters, seed): a store made
  for other parameters is refused, so results of two different sweeps never mix;
* one file per finished task, ``<key>.pkl``, written atomically as the task completes.
  The key is a SHA-256 of the task itself (its seed sequence and parameters, in a
  canonical encoding), so a task is recognised whatever its position in the sweep.

The results are stored as pickles of what the task returned, so a resumed sweep writes
the same bytes as an uninterrupted one (the measured wall times of the tasks included:
those of the earlier run are kept).
"""
import hashlib
import json
import pickle
from numbers import Integral, Real
from pathlib import Path

import numpy as np

from ..atomic import atomic_path
from ..errors import InputError

__all__ = ["TaskStore", "ResumeError", "task_key"]

_FORMAT = "ogahc_nx.TaskStore/1"


class ResumeError(InputError, ValueError):
    """A task store that does not belong to this sweep, or is damaged."""


def _canonical(x):
    """A JSON-able, order-independent description of a task (for its key)."""
    if isinstance(x, np.random.SeedSequence):
        return {"SeedSequence": [_canonical(x.entropy), list(x.spawn_key), x.pool_size]}
    if isinstance(x, dict):
        return {"dict": sorted(([_canonical(k), _canonical(v)] for k, v in x.items()),
                               key=lambda kv: json.dumps(kv[0], sort_keys=True))}
    if isinstance(x, (list, tuple)):
        return [_canonical(v) for v in x]
    if isinstance(x, (set, frozenset)):
        return {"set": sorted((_canonical(v) for v in x), key=json.dumps)}
    if isinstance(x, np.ndarray):
        return {"array": [str(x.dtype), list(x.shape), x.tolist()]}
    if isinstance(x, (bool, np.bool_)) or x is None or isinstance(x, str):
        return x if not isinstance(x, np.bool_) else bool(x)
    if isinstance(x, Integral):
        return int(x)
    if isinstance(x, Real):
        return {"float": float(x).hex()}
    return {"repr": f"{type(x).__module__}.{type(x).__qualname__}:{x!r}"}


def task_key(func, task):
    """The key of ``func(task)``: a SHA-256 (hex) of the function's name and the task.

    Examples
    --------
    >>> from ogahc_nx.experiments.checkpoint import task_key
    >>> task_key(abs, {"a": 1, "b": 2}) == task_key(abs, {"b": 2, "a": 1})
    True
    >>> task_key(abs, {"a": 1}) == task_key(abs, {"a": 1.0})
    False
    """
    name = f"{getattr(func, '__module__', '')}.{getattr(func, '__qualname__', repr(func))}"
    text = json.dumps([name, _canonical(task)], sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


class TaskStore:
    """A directory of finished task results for one sweep.

    Parameters
    ----------
    directory : path-like
        Created if missing.
    identity : dict
        What the sweep is (e.g. ``{"experiment": ..., "parameters": ..., "seed": ...}``);
        JSON-able. Stored in ``sweep.json`` on first use.
    resume : bool, default False
        Use the results already in ``directory``. Without it, results of an earlier run
        are discarded and the sweep starts afresh.

    Raises
    ------
    ResumeError
        With ``resume=True``, if ``directory`` holds results of a sweep with another
        identity (the message names the first differing field), or ``sweep.json`` is
        unreadable.

    Examples
    --------
    >>> import tempfile
    >>> from ogahc_nx.experiments import run_tasks
    >>> from ogahc_nx.experiments.checkpoint import TaskStore
    >>> folder = tempfile.mkdtemp()
    >>> store = TaskStore(folder, {"sweep": "abs", "n": 3})
    >>> run_tasks(abs, [-3, 1, -2], workers=1, progress=False, store=store)
    [3, 1, 2]
    >>> again = TaskStore(folder, {"sweep": "abs", "n": 3}, resume=True)
    >>> len(again), run_tasks(abs, [-3, 1, -2], workers=1, progress=False, store=again)
    (3, [3, 1, 2])
    >>> TaskStore(folder, {"sweep": "abs", "n": 4}, resume=True)
    Traceback (most recent call last):
    ...
    ogahc_nx.experiments.checkpoint.ResumeError: ...: made by a sweep with other parameters (n: 3 here, 4 asked for); ...
    """

    def __init__(self, directory, identity, *, resume=False):
        self.directory = Path(directory)
        self.identity = json.loads(json.dumps(identity, sort_keys=True, default=repr))
        self.directory.mkdir(parents=True, exist_ok=True)
        manifest = self.directory / "sweep.json"
        if resume and manifest.exists():
            try:
                doc = json.loads(manifest.read_text(encoding="utf-8"))
                if doc.get("format") != _FORMAT:
                    raise ValueError(f"not a task store (format {doc.get('format')!r})")
                stored = doc["identity"]
            except (OSError, ValueError, KeyError, TypeError) as err:
                raise ResumeError(f"{manifest}: cannot resume from it ({err})") from None
            if stored != self.identity:
                where = _first_difference(stored, self.identity)
                raise ResumeError(
                    f"{self.directory}: made by a sweep with other parameters ({where}); "
                    "rerun without --resume to start afresh, or use another output directory"
                )
        else:
            for old in self.directory.glob("*.pkl"):
                old.unlink()
            with atomic_path(manifest) as tmp:
                tmp.write_text(json.dumps({"format": _FORMAT, "identity": self.identity},
                                          indent=2, sort_keys=True) + "\n", encoding="utf-8")

    def __len__(self):
        return sum(1 for _ in self.directory.glob("*.pkl"))

    def _path(self, key):
        return self.directory / f"{key}.pkl"

    def get(self, key):
        """``(True, result)`` if the task with ``key`` finished before, else ``(False, None)``."""
        path = self._path(key)
        try:
            with open(path, "rb") as f:
                stored_key, result = pickle.load(f)
        except FileNotFoundError:
            return False, None
        except (OSError, pickle.UnpicklingError, EOFError, ValueError, TypeError) as err:
            raise ResumeError(f"{path}: damaged task result ({type(err).__name__}: {err}); "
                              "delete the file to recompute that task") from None
        if stored_key != key:
            raise ResumeError(f"{path}: holds the result of another task; delete it to recompute")
        return True, result

    def put(self, key, result):
        """Keep one task's result (atomically: the file is complete or absent)."""
        with atomic_path(self._path(key)) as tmp:
            with open(tmp, "wb") as f:
                pickle.dump((key, result), f, protocol=pickle.HIGHEST_PROTOCOL)


def _first_difference(a, b, path=""):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if a.get(k, "<missing>") != b.get(k, "<missing>"):
                return _first_difference(a.get(k, "<missing>"), b.get(k, "<missing>"),
                                         f"{path}.{k}" if path else str(k))
    return f"{path or 'identity'}: {a!r} here, {b!r} asked for"
