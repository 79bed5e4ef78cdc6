"""NumPy ``.npz`` archives: one member per column, loaded whole (no pickle).

Internal to :mod:`ogahc_nx.io`. A 2-D state member gives tuple states, one per row.
"""
import zipfile
import zlib

import numpy as np

from ..errors import TransitionFileError
from .chunks import Chunk, check_columns

__all__ = ["load_npz", "split_state_members", "npz_chunks"]


#: What a damaged archive raises while it is opened or a member is read.
_DAMAGED = (zipfile.BadZipFile, zlib.error, EOFError, OSError, KeyError)


def load_npz(path, needed):
    """The members of an ``.npz`` archive named in ``needed`` (loaded whole)."""
    with open(path, "rb") as f:
        magic = f.read(6)
        if magic == b"\x93NUMPY":
            raise TransitionFileError(path, "not an .npz archive (a single .npy array?)")
        if magic[:2] != b"PK":
            raise TransitionFileError(path, "not an .npz archive (an .npz file is a zip "
                                      "archive of .npy arrays; this one is not a zip archive)")
        f.seek(0)
        try:
            archive = np.load(f, allow_pickle=False)
        except (ValueError,) + _DAMAGED as exc:
            raise TransitionFileError(path, f"a damaged or truncated .npz archive: {exc}") from None
        with archive:
            check_columns(path, archive.files, needed, where="the archive")
            arrays = {name: _member(path, archive, name) for name in needed}
    length, length_of = None, None
    for name, arr in arrays.items():
        if arr.ndim == 0 or arr.ndim > 2:
            raise TransitionFileError(
                path, f"must be 1-D (or 2-D for tuple states), got shape {arr.shape}", column=name
            )
        if length is None:
            length, length_of = len(arr), name
        elif len(arr) != length:
            raise TransitionFileError(
                path,
                f"has {len(arr)} rows but {length_of!r} has {length}: columns are ragged",
                location=f"row {min(len(arr), length)}",
                column=name,
            )
    if not length:
        raise TransitionFileError(path, "the file has no data rows")
    return arrays


def _member(path, archive, name):
    try:
        return archive[name]
    except _DAMAGED as exc:
        raise TransitionFileError(
            path, f"a damaged or truncated .npz archive: {exc}", column=name
        ) from None
    except ValueError as exc:
        problem = ("holds Python objects, which are never loaded (loading them would run code "
                   "from the file); save numbers or strings"
                   if "pickle" in str(exc) else f"not a readable array: {exc}")
        raise TransitionFileError(path, problem, column=name) from None


def split_state_members(path, arrays, needed, state, next_state):
    """Split 2-D state members of ``arrays`` into one column per component.

    ``state`` and ``next_state`` (lists of member names; ``next_state`` may be None) are
    changed in place to name the new columns (``"obs[0]"``, ``"obs[1]"``, ...), which
    replace the 2-D members in ``arrays``. Returns True if a member was split (the states
    are then tuples).
    """
    widths = {}
    for group in ([state] + ([next_state] if next_state else [])):
        for name in group:
            if arrays[name].ndim == 2:
                widths[name] = arrays[name].shape[1]
                if not widths[name]:
                    raise TransitionFileError(
                        path, f"a 2-D state member needs at least one column, got shape "
                        f"{arrays[name].shape}", column=name)
    for name in needed:
        if arrays[name].ndim == 2 and name not in widths:
            raise TransitionFileError(
                path, f"must be 1-D, got shape {arrays[name].shape}", column=name
            )
    if not widths:
        return False
    if len(state) > 1 or (next_state and len(next_state) > 1):
        name = next(iter(widths))
        raise TransitionFileError(
            path, "a 2-D member cannot be combined with other state columns",
            column=name,
        )
    groups = [state] + ([next_state] if next_state else [])
    shapes = {g[0]: arrays[g[0]].shape[1:] for g in groups}
    if len(set(shapes.values())) > 1:
        raise TransitionFileError(
            path, f"state and next_state members differ in shape: {shapes}",
            column=groups[-1][0],
        )
    for g in groups:
        name = g[0]
        arr = arrays.pop(name)
        g[:] = [f"{name}[{j}]" for j in range(arr.shape[1])]
        for j, col in enumerate(g):
            arrays[col] = arr[:, j]
    return True


def npz_chunks(path, arrays, chunk_size):
    """Chunks of ``chunk_size`` rows of the loaded ``arrays``."""
    length = len(next(iter(arrays.values())))
    for start in range(0, length, chunk_size):
        yield Chunk(path, {k: v[start:start + chunk_size] for k, v in arrays.items()}, start)
