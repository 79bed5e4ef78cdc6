"""Chunks of columns, the unit every format reader yields.

Internal to :mod:`ogahc_nx.io`: each format module (:mod:`~ogahc_nx.io.delimited`,
:mod:`~ogahc_nx.io.jsonl`, :mod:`~ogahc_nx.io.npz`, :mod:`~ogahc_nx.io.parquet`) yields
:class:`Chunk` objects of at most ``chunk_size`` rows; a chunk knows how to name the line
or row of each of its rows in an error.
"""
from ..errors import TransitionFileError

__all__ = ["Chunk", "CodedChunk", "check_columns", "require_pyarrow", "shown", "SHOWN_CHARS"]

#: Characters of a value from a file quoted in an error message, at most.
SHOWN_CHARS = 60


def shown(value, limit=SHOWN_CHARS):
    """``repr(value)`` for an error message: cut to about ``limit`` characters.

    A value read from a file (a column name, a field) may be megabytes long; a message
    quotes its start and says how long it is.

    Examples
    --------
    >>> from ogahc_nx.io.chunks import shown
    >>> shown("state"), shown("x" * 1000, limit=10)
    ("'state'", "'xxxxxxxxxx'... (1000 characters)")
    """
    if isinstance(value, str) and len(value) > limit:
        return f"{value[:limit]!r}... ({len(value)} characters)"
    text = repr(value)
    if len(text) > limit + 2:
        return f"{text[:limit]}... ({len(text)} characters)"
    return text


class Chunk:
    """Columns of a run of rows: ``columns[name]`` is a numpy or pyarrow array."""

    __slots__ = ("path", "columns", "first_row", "lines", "unit", "missing", "numbers_mix")

    def __init__(self, path, columns, first_row, *, lines=None, unit="row", missing=None,
                 numbers_mix=False):
        self.path = path
        # Integers may mix with floats in a column (JSON Lines): the column is then of
        # floats, wherever its first float is.
        self.numbers_mix = numbers_mix
        self.columns = columns
        self.missing = missing or {}
        self.first_row = first_row
        self.lines = lines  # explicit line numbers (JSON Lines) or None
        self.unit = unit

    def __len__(self):
        return len(next(iter(self.columns.values())))

    def locate(self, i):
        """The line or row of the chunk's ``i``-th row."""
        if self.lines is not None:
            return f"line {int(self.lines[i])}"
        if self.unit == "line":
            return f"line {self.first_row + i + 2}"  # line 1 is the header
        return f"row {self.first_row + i}"

    def error(self, i, column, problem):
        loc = None if i is None else self.locate(i)
        return TransitionFileError(self.path, problem, location=loc, column=column)


class CodedChunk:
    """The ``(n, 3)`` coded triples of a chunk and its rewards (or None).

    ``widened`` tells, for the state and the action coder, whether it switched from
    integers as their own codes to a table in this chunk: codes kept from earlier chunks
    must then be recoded (``coder.recode``).
    """

    __slots__ = ("codes", "rewards", "widened")

    def __init__(self, codes, rewards, widened=(False, False)):
        self.codes = codes
        self.rewards = rewards
        self.widened = widened


def require_pyarrow(what):
    """Raise an ImportError naming the ``io`` extra if pyarrow is missing."""
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        raise ImportError(
            f"reading {what} files needs pyarrow: pip install 'ogahc_nx[io]'"
        ) from None


def check_columns(path, available, needed, where="the header"):
    """Raise :class:`TransitionFileError` naming the first column of ``needed`` missing,
    or the first one that ``available`` has more than once (which would be read is a guess).
    """
    available = list(available)
    twice = next((c for c in needed if available.count(c) > 1), None)
    if twice is not None:
        raise TransitionFileError(
            path, f"{where} has the column {twice!r} {available.count(twice)} times; rename "
            "the copies, so that it is clear which one to read", column=twice)
    missing = [c for c in needed if c not in available]
    if missing:
        names = [str(n) for n in available]
        listed = [n if n.isprintable() and len(n) <= SHOWN_CHARS else shown(n)
                  for n in names[:_LISTED_COLUMNS]]
        if len(names) > _LISTED_COLUMNS:
            listed.append(f"and {len(names) - _LISTED_COLUMNS} more")
        raise TransitionFileError(
            path, f"{where} has no column {missing[0]!r} (columns: {', '.join(listed)})",
            column=missing[0],
        )


_LISTED_COLUMNS = 30
