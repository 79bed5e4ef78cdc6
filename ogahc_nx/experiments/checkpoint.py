r"""Resumable sweeps: keep each finished task's result, skip it when the sweep is run again.

A sweep interrupted part-way (a lost worker, a killed job) loses nothing but the tasks
that were running. :class:`TaskStore` is a directory with

* ``sweep.json`` — what the sweep is (experiment name, parameters, seed): a store made
  for other parameters is refused, so results of two different sweeps never mix;
* one file per finished task, ``<key>.json``, written atomically as the task completes.
  The key is a SHA-256 of the task itself (its seed sequence and parameters, in a
  canonical encoding), so a task is recognised whatever its position in the sweep.

Data, never code: every file is JSON in the checked format of the state files
(:func:`ogahc_nx.persistence.write_json_atomic`: a format name with a version, and a
SHA-256 of the payload). A result is kept as typed data (:func:`encode_result`): ints,
floats (bit for bit, NaN and infinities included), strings, lists, tuples, dicts and
NumPy arrays and scalars of booleans and numbers; nothing in a store names a class or a
function, and nothing is unpickled. A resumed sweep therefore writes the same bytes as
an uninterrupted one (the measured wall times of the tasks included: those of the
earlier run are kept). A file that fails its checks is refused with a
:class:`ResumeError` naming it, never run; the pickles (``*.pkl``) of earlier versions
are never opened.
"""
import base64
import hashlib
import json
import math
import re
from numbers import Integral, Real
from pathlib import Path

import numpy as np

from ..errors import InputError, StateFileError
from ..persistence import read_checked_json, write_json_atomic

__all__ = ["TaskStore", "ResumeError", "task_key", "encode_result", "decode_result"]

#: The format of ``sweep.json`` (version 1 kept pickled results).
_FORMAT = "ogahc_nx.TaskStore/2"
#: The format of one task's result file.
_RESULT_FORMAT = "ogahc_nx.TaskResult/1"
_KEY = re.compile(r"[0-9a-f]{64}")
#: The NumPy dtypes a result may hold: booleans and numbers of a portable size, no objects.
_DTYPE = re.compile(r"[<>|=]?(b1|[iu][1248]|f[248]|c(8|16))")


class ResumeError(InputError, ValueError):
    """A task store that does not belong to this sweep, or is damaged."""


# -- results as data ------------------------------------------------------------------------
def encode_result(x):
    """A task result as JSON data that :func:`decode_result` turns back into an equal result.

    Exact: the types come back as they went in (``tuple`` stays ``tuple``, ``np.float32``
    stays ``np.float32``, an ``int`` never becomes a ``float``), floats bit for bit (NaN
    and infinities included), arrays with their dtype and shape. Dicts keep the order and
    the types of their keys.

    Raises
    ------
    TypeError
        For anything else (sets, objects of other classes, arrays of objects): a
        checkpoint holds data only.

    Examples
    --------
    >>> import numpy as np
    >>> from ogahc_nx.experiments.checkpoint import decode_result, encode_result
    >>> encode_result({"n": 2, "xs": (0.5, float("inf"))})
    {'dict': [['n', 2], ['xs', {'tuple': [0.5, {'float': 'inf'}]}]]}
    >>> back = decode_result(encode_result([np.arange(3, dtype=np.int8), np.float32(0.1)]))
    >>> back[0].dtype, back[0].tolist(), type(back[1]).__name__
    (dtype('int8'), [0, 1, 2], 'float32')
    """
    if x is None or type(x) in (bool, str, int):
        return x
    if type(x) is float:
        return x if math.isfinite(x) else {"float": repr(x)}
    if type(x) is list:
        return [encode_result(v) for v in x]
    if type(x) is tuple:
        return {"tuple": [encode_result(v) for v in x]}
    if type(x) is dict:
        return {"dict": [[encode_result(k), encode_result(v)] for k, v in x.items()]}
    if type(x) is np.ndarray or isinstance(x, np.generic):
        dtype = x.dtype
        if dtype.fields is not None or not _DTYPE.fullmatch(dtype.str):
            raise TypeError(f"cannot keep a NumPy value of dtype {dtype} in a checkpoint: "
                            "only booleans and numbers (no objects, strings or records)")
        data = base64.b64encode(np.ascontiguousarray(x).tobytes()).decode("ascii")
        if isinstance(x, np.generic):
            return {"scalar": [dtype.str, data]}
        return {"ndarray": [dtype.str, list(x.shape), data]}
    raise TypeError(f"cannot keep a value of type {type(x).__module__}.{type(x).__qualname__} "
                    "in a checkpoint: a task result may hold None, bool, int, float, str, "
                    "list, tuple, dict and NumPy arrays or scalars of numbers")


def decode_result(x):
    """Inverse of :func:`encode_result`; builds data only, whatever ``x`` holds.

    Raises
    ------
    ValueError
        If ``x`` is not what :func:`encode_result` gives (an unknown tag, a dtype that is
        not a number, data of the wrong length).

    Examples
    --------
    >>> from ogahc_nx.experiments.checkpoint import decode_result
    >>> decode_result({"dict": [[{"tuple": [1, 2]}, {"float": "nan"}]]})
    {(1, 2): nan}
    >>> decode_result({"ndarray": ["|O", [1], ""]})
    Traceback (most recent call last):
    ...
    ValueError: not a checkpoint value: dtype '|O' is not a number
    """
    try:
        return _decode(x)
    except RecursionError:
        raise ValueError("not a checkpoint value: nested too deeply") from None


def _decode(x):
    if x is None or isinstance(x, (bool, str, int, float)):
        return x
    if isinstance(x, list):
        return [_decode(v) for v in x]
    if not (isinstance(x, dict) and len(x) == 1):
        raise ValueError(f"not a checkpoint value: {_short(x)}")
    (tag, value), = x.items()
    if tag == "float" and value in ("nan", "inf", "-inf"):
        return float(value)
    if tag == "tuple" and isinstance(value, list):
        return tuple(_decode(v) for v in value)
    if tag == "dict" and isinstance(value, list) and all(
            isinstance(kv, list) and len(kv) == 2 for kv in value):
        out = {}
        for k, v in value:
            k = _decode(k)
            try:
                out[k] = _decode(v)
            except TypeError:  # an unhashable key
                raise ValueError(f"not a checkpoint value: a dict key {_short(k)}") from None
        return out
    if tag == "scalar" and isinstance(value, list) and len(value) == 2:
        return _array(value[0], [], value[1])[()]
    if tag == "ndarray" and isinstance(value, list) and len(value) == 3:
        return _array(*value)
    raise ValueError(f"not a checkpoint value: {_short(x)}")


def _array(dtype, shape, data):
    if not (isinstance(dtype, str) and _DTYPE.fullmatch(dtype)):
        raise ValueError(f"not a checkpoint value: dtype {dtype!r} is not a number")
    if not (isinstance(shape, list) and all(type(n) is int and n >= 0 for n in shape)):
        raise ValueError(f"not a checkpoint value: array shape {_short(shape)}")
    dtype = np.dtype(dtype)
    try:
        raw = base64.b64decode(data, validate=True) if isinstance(data, str) else None
    except ValueError:
        raw = None
    if raw is None or len(raw) != dtype.itemsize * math.prod(shape):
        raise ValueError(f"not a checkpoint value: the data of a {dtype} array of shape "
                         f"{tuple(shape)} has the wrong length")
    return np.frombuffer(raw, dtype=dtype).reshape(shape).copy()


def _short(x, limit=80):
    text = repr(x)
    return text if len(text) <= limit else text[:limit] + "..."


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
                stored = read_checked_json(manifest, kind=_FORMAT)["identity"]
            except StateFileError as err:
                raise ResumeError(f"cannot resume: {err}{_old_store_hint(manifest)}; rerun "
                                  "without --resume to start afresh") from None
            except (OSError, KeyError, TypeError) as err:
                raise ResumeError(f"{manifest}: cannot resume from it ({err})") from None
            if stored != self.identity:
                where = _first_difference(stored, self.identity)
                raise ResumeError(
                    f"{self.directory}: made by a sweep with other parameters ({where}); "
                    "rerun without --resume to start afresh, or use another output directory"
                )
        else:
            for old in [*self._files(), *self.directory.glob("*.pkl")]:
                old.unlink()  # results of an earlier sweep (pickles of old versions unread)
            write_json_atomic(manifest, {"identity": self.identity}, kind=_FORMAT)

    def _files(self):
        return [p for p in self.directory.glob("*.json") if _KEY.fullmatch(p.stem)]

    def __len__(self):
        return len(self._files())

    def _path(self, key):
        if not (isinstance(key, str) and _KEY.fullmatch(key)):
            raise ValueError(f"not a task key: {key!r}")
        return self.directory / f"{key}.json"

    def get(self, key):
        """``(True, result)`` if the task with ``key`` finished before, else ``(False, None)``.

        Raises
        ------
        ResumeError
            If the task's file fails its checks (format, checksum, contents) or holds
            the result of another task.
        """
        path = self._path(key)
        try:
            payload = read_checked_json(path, kind=_RESULT_FORMAT)
        except FileNotFoundError:
            return False, None
        except (StateFileError, OSError) as err:
            raise ResumeError(f"damaged task result: {err}; delete the file to recompute "
                              "that task") from None
        try:
            if not isinstance(payload, dict) or set(payload) != {"key", "result"}:
                raise ValueError("not a task result")
            result = decode_result(payload["result"])
        except ValueError as err:
            raise ResumeError(f"{path}: damaged task result ({err}); delete the file to "
                              "recompute that task") from None
        if payload["key"] != key:
            raise ResumeError(f"{path}: holds the result of another task; delete it to recompute")
        return True, result

    def put(self, key, result):
        """Keep one task's result (atomically: the file is complete or absent).

        Raises
        ------
        TypeError
            If ``result`` is not data :func:`encode_result` can keep.
        """
        write_json_atomic(self._path(key), {"key": key, "result": encode_result(result)},
                          kind=_RESULT_FORMAT)


def _old_store_hint(manifest):
    """Why a ``sweep.json`` of an earlier version is refused (its results are pickles)."""
    try:
        doc = json.loads(manifest.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return ""
    if isinstance(doc, dict) and doc.get("format") == "ogahc_nx.TaskStore/1":
        return (" (made by an earlier version of ogahc_nx, which kept its results as "
                "pickles; they are never loaded)")
    return ""


def _first_difference(a, b, path=""):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if a.get(k, "<missing>") != b.get(k, "<missing>"):
                return _first_difference(a.get(k, "<missing>"), b.get(k, "<missing>"),
                                         f"{path}.{k}" if path else str(k))
    return f"{path or 'identity'}: {a!r} here, {b!r} asked for"
