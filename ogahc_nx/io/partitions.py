"""Reading a partition back from a CSV file in the format of ``partition.csv``."""
import ast
import csv
import math
import os
import re

from ..errors import PartitionFileError
from ..partitions import canonical_order

__all__ = ["read_partition"]

#: Columns of ``partition.csv`` that are not state components.
_NOT_STATE = ("cluster", "row", "col")
_INT = re.compile(r"[+-]?\d+\Z")


def read_partition(path):
    """Read a partition from a CSV file: state columns, then ``cluster``.

    The format is that of the ``partition.csv`` that ``ogahc-nx analyse`` writes: one row
    per state, the state in one column (``state``) or one column per component (any
    names; they make tuple states), and the state's ``cluster`` (any label). Columns
    ``row`` and ``col`` (the cells of map environments) are ignored. Values are typed
    per column as the log readers type them: integers if every value of the column is
    one, else floats if every value is one, else text; a single ``state`` column written
    as a tuple (``"(1, 2)"``) is read as that tuple.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    list of frozenset
        The clusters, ordered by their first state in canonical order.

    Raises
    ------
    ogahc_nx.errors.PartitionFileError
        (an :class:`ogahc_nx.InputError`) A missing ``cluster`` column or state column,
        an empty file, an empty value, a state listed twice; the message names the file,
        the line and the column.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> import ogahc_nx as ox
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "truth.csv"
    >>> _ = path.write_text("x,y,cluster\\n0,0,a\\n0,1,a\\n5,5,b\\n")
    >>> ox.read_partition(path)
    [frozenset({(0, 1), (0, 0)}), frozenset({(5, 5)})]
    """
    path = os.fspath(path)
    try:
        with open(path, newline="", encoding="utf-8-sig") as f:
            rows = list(csv.reader(f))
    except UnicodeDecodeError as err:
        raise PartitionFileError(path, f"not UTF-8 text ({err.reason})") from None
    if not rows or not any(rows[0]):
        raise PartitionFileError(path, "empty file: expected a header with state columns and 'cluster'")
    header = [h.strip() for h in rows[0]]
    if "cluster" not in header:
        raise PartitionFileError(path, f"no column 'cluster' in the header {_short(header)}",
                                 location="line 1")
    state_cols = [i for i, h in enumerate(header) if h not in _NOT_STATE]
    if not state_cols:
        raise PartitionFileError(path, "no state column before 'cluster'", location="line 1")
    if len(set(header)) != len(header):
        twice = next(h for h in header if header.count(h) > 1)
        raise PartitionFileError(path, f"column {twice!r} appears twice", location="line 1")
    c = header.index("cluster")
    body = []
    for number, row in enumerate(rows[1:], start=2):
        if not any(cell.strip() for cell in row):
            continue
        if len(row) != len(header):
            raise PartitionFileError(path, f"{len(row)} values, the header has {len(header)}",
                                     location=f"line {number}")
        for i in state_cols + [c]:
            if not row[i].strip():
                raise PartitionFileError(path, "empty value", location=f"line {number}",
                                         column=header[i])
        body.append((number, row))
    if not body:
        raise PartitionFileError(path, "no states: the file has a header only")
    columns = {i: _typed([row[i].strip() for _, row in body]) for i in state_cols}
    clusters, seen = {}, {}
    for k, (number, row) in enumerate(body):
        values = [columns[i][k] for i in state_cols]
        state = values[0] if len(values) == 1 else tuple(values)
        if state in seen:
            raise PartitionFileError(path, f"state {state!r} is listed twice (first on line "
                                           f"{seen[state]})", location=f"line {number}")
        seen[state] = number
        clusters.setdefault(row[c].strip(), []).append(state)
    parts = [frozenset(states) for states in clusters.values()]
    first = {v: i for i, v in enumerate(canonical_order(seen))}
    return sorted(parts, key=lambda p: min(first[v] for v in p))


def _typed(values):
    """The values of one column as ints, else floats, else text (tuples where written)."""
    if all(_INT.match(v) for v in values):
        return [int(v) for v in values]
    try:
        floats = [float(v) for v in values]
    except ValueError:
        return [_literal(v) for v in values]
    if all(math.isfinite(x) for x in floats):
        return floats
    return list(values)


def _literal(text):
    """A tuple written as its repr (mixed-width states), else the text itself."""
    if text.startswith("(") and text.endswith(")"):
        try:
            value = ast.literal_eval(text)
        except (ValueError, SyntaxError):
            return text
        if isinstance(value, tuple):
            return value
    return text


def _short(items, limit=8):
    items = list(items)
    return str(items[:limit])[:-1] + (", ...]" if len(items) > limit else "]")
