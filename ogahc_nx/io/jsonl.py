"""JSON Lines files: one JSON object per line, with the standard library only.

Internal to :mod:`ogahc_nx.io`. Blank lines are skipped; ``null``, ``""`` and non-finite
numbers are missing values; a column keeps one type, except that integers may mix with
floats: a column (or the ``state`` and ``next_state`` columns together) holding a float
anywhere is a column of floats, its integers read as floats (an integer a float cannot
hold exactly is an error), whatever line the first float is on.
Integers are kept exactly whatever their size; a UTF-8 byte order mark is skipped; the
file may be compressed (see :mod:`~ogahc_nx.io.textfile`).
"""
import json
import math
from numbers import Integral, Real

import numpy as np

from ..errors import TransitionFileError
from .chunks import SHOWN_CHARS, Chunk, shown
from .coding import KIND_NAMES
from .textfile import check_text, open_binary

__all__ = ["jsonl_chunks"]


def jsonl_chunks(path, needed, chunk_size):
    """The ``needed`` keys of a JSON Lines file as columns, in chunks of ``chunk_size`` lines."""
    lines, values = [], {name: [] for name in needed}
    any_line = False
    with open_binary(path) as f:
        check_text(path, f.peek(1 << 16)[: 1 << 16])
        for line_no, raw in enumerate(f, start=1):
            try:
                line = raw.decode("utf-8-sig" if line_no == 1 else "utf-8")
            except UnicodeDecodeError as exc:
                raise TransitionFileError(
                    path, f"not valid UTF-8 text (byte 0x{raw[exc.start]:02x})",
                    location=f"line {line_no}",
                ) from None
            if not line.strip():
                continue
            any_line = True
            try:
                obj = json.loads(line)
            except json.JSONDecodeError as exc:
                raise TransitionFileError(
                    path, f"not valid JSON: {exc.msg} (character {exc.pos + 1})",
                    location=f"line {line_no}",
                ) from None
            except RecursionError:
                raise TransitionFileError(
                    path, "not valid JSON here: nested too deeply", location=f"line {line_no}"
                ) from None
            except ValueError as exc:  # e.g. an integer of too many digits
                raise TransitionFileError(
                    path, f"not valid JSON here: {exc}", location=f"line {line_no}"
                ) from None
            if not isinstance(obj, dict):
                raise TransitionFileError(
                    path, f"expected a JSON object, got {type(obj).__name__}",
                    location=f"line {line_no}",
                )
            for name in needed:
                if name not in obj:
                    raise TransitionFileError(
                        path, f"no column {name!r} (keys: {_keys(obj)})",
                        location=f"line {line_no}", column=name,
                    )
                v = obj[name]
                if v is not None and not isinstance(v, (str, Real)):
                    raise TransitionFileError(
                        path,
                        f"{shown(json.dumps(v))} is a JSON {type(v).__name__}: expected a number, "
                        "a string or a boolean",
                        location=f"line {line_no}", column=name,
                    )
                values[name].append(v)
            lines.append(line_no)
            if len(lines) == chunk_size:
                yield _json_chunk(path, values, lines)
                lines, values = [], {name: [] for name in needed}
    if lines:
        yield _json_chunk(path, values, lines)
    elif not any_line:
        raise TransitionFileError(path, "the file is empty")


def _json_chunk(path, values, lines):
    lines = np.asarray(lines, dtype=np.int64)
    cols, missing = {}, {}
    for name, vals in values.items():
        cols[name], mask = _json_column(path, name, vals, lines)
        if mask is not None:
            missing[name] = mask
    return Chunk(path, cols, 0, lines=lines, missing=missing, numbers_mix=True)


def _json_kind(v):
    if v is None or v == "" or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    if isinstance(v, bool):
        return "b"
    if isinstance(v, Integral):
        return "i"
    if isinstance(v, Real):
        return "f"
    return "O"


_JSON_PLACEHOLDER = {"i": 0, "f": 0.0, "b": False, "O": ""}


def _json_column(path, name, vals, lines):
    """A numpy column of one chunk's JSON values, and its mask of missing values."""
    kinds = [_json_kind(v) for v in vals]
    found = set(kinds)
    mask = None
    if "" in found:
        found.discard("")
        mask = np.array([k == "" for k in kinds])
    if found == {"i", "f"}:
        found = {"f"}
    if len(found) > 1:
        first = next(k for k in kinds if k)
        i = next(j for j, k in enumerate(kinds) if k and k != first and {k, first} != {"i", "f"})
        _error_json(
            path, lines[i], name,
            f"{shown(json.dumps(vals[i]))} is not of the type of the values before it "
            f"({KIND_NAMES[first]}); a column must keep one type",
        )
    kind = found.pop() if found else "O"
    if mask is not None:
        fill = _JSON_PLACEHOLDER[kind]
        vals = [fill if k == "" else v for v, k in zip(vals, kinds)]
    if kind == "i":
        try:
            return np.array(vals, dtype=np.int64), mask
        except OverflowError:  # beyond int64: kept exactly as Python ints
            arr = np.empty(len(vals), dtype=object)
            arr[:] = vals
            return arr, mask
    if kind == "f":
        for i, v in enumerate(vals):
            if isinstance(v, Integral) and not -(2**53) <= v <= 2**53 and not _exact_float(v):
                _error_json(path, lines[i], name,
                            f"the integer {shown(v)} cannot be kept exactly in a column of floats")
        return np.array(vals, dtype=np.float64), mask
    if kind == "b":
        return np.array(vals, dtype=bool), mask
    arr = np.empty(len(vals), dtype=object)
    arr[:] = vals
    return arr, mask


def _exact_float(v):
    try:
        return float(v) == v
    except OverflowError:
        return False


def _keys(obj, limit=30):
    """The keys of a JSON object for a message, long ones cut, at most ``limit`` of them."""
    keys = [k if k.isprintable() and len(k) <= SHOWN_CHARS else shown(k) for k in list(obj)[:limit]]
    return ", ".join(keys + ([f"and {len(obj) - limit} more"] if len(obj) > limit else []))


def _error_json(path, line, column, problem):
    raise TransitionFileError(path, problem, location=f"line {int(line)}", column=column)
