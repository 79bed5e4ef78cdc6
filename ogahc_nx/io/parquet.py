"""Parquet files and data sets (directories of Parquet files), read with pyarrow.

Internal to :mod:`ogahc_nx.io`: needs the ``io`` extra.

A directory is one data set. Its files are read in **natural order** of their paths
relative to the directory (:func:`natural_key`: runs of digits compare as numbers, so
``part-2`` comes before ``part-10``); a ``_metadata`` or ``_common_metadata`` summary
file, like every file whose name starts with ``_`` or ``.``, is not read and does not
change the order. Every file must hold the needed columns with the same kind of values as
the first file (integers of any width, floats of any width, strings or booleans): a
column of integers in one file and of strings in another is an error, as it is within a
single file; integers of different widths (``int32`` and ``int64``) are read exactly.
"""
import os
import re

from ..errors import TransitionFileError
from .chunks import Chunk, check_columns, require_pyarrow
from .coding import KIND_NAMES, arrow_kind

__all__ = ["parquet_chunks", "natural_key", "check_file_kinds"]

_DIGITS = re.compile(r"([0-9]+)")


def natural_key(path):
    """A sort key of ``path`` in which runs of digits compare as numbers.

    Examples
    --------
    >>> from ogahc_nx.io.parquet import natural_key
    >>> sorted(["part-10.parquet", "part-2.parquet", "part-1.parquet"], key=natural_key)
    ['part-1.parquet', 'part-2.parquet', 'part-10.parquet']
    """
    parts = _DIGITS.split(os.fspath(path))
    return [int(p) if i % 2 else p for i, p in enumerate(parts)], path


def parquet_chunks(path, needed, chunk_size):
    """The ``needed`` columns of a Parquet file or data set, file by file (natural order)."""
    require_pyarrow("Parquet")
    import pyarrow as pa
    import pyarrow.dataset as ds

    if os.path.isdir(path) and not any(
            name.lower().endswith((".parquet", ".pq")) for _, _, files in os.walk(path)
            for name in files):
        raise TransitionFileError(path, f"no Parquet files in {path} (a data set is a "
                                  "directory of .parquet or .pq files)")
    try:
        dataset = ds.dataset(path, format="parquet")
    except (pa.ArrowInvalid, OSError) as exc:
        raise TransitionFileError(path, f"not a readable Parquet file or data set: {exc}") from None
    check_columns(path, dataset.schema.names, needed, where="the Parquet schema")
    root = os.fspath(path)
    fragments = sorted(dataset.get_fragments(),
                       key=lambda frag: natural_key(os.path.relpath(frag.path, root)))
    if not fragments:
        raise TransitionFileError(path, "the Parquet data set has no files")
    kinds = None  # column -> (kind, type, file) of the first file
    for frag in fragments:
        try:
            schema = frag.physical_schema
        except (pa.ArrowInvalid, OSError) as exc:
            raise TransitionFileError(frag.path, f"not a readable Parquet file: {exc}") from None
        check_columns(frag.path, schema.names, needed, where="the Parquet schema")
        kinds = _check_kinds(frag.path, schema, needed, kinds)
        row = 0
        try:
            # Each file with its own schema: a cast to the first file's would turn
            # the string "007" into the integer 7.
            for batch in frag.to_batches(
                schema=schema, columns=needed, batch_size=chunk_size,
                batch_readahead=0, fragment_readahead=0, use_threads=False,
            ):
                cols = {name: batch.column(name) for name in needed}
                yield Chunk(frag.path, cols, row)
                row += batch.num_rows
        except (pa.ArrowInvalid, pa.ArrowTypeError, OSError) as exc:
            raise TransitionFileError(frag.path, f"not a readable Parquet file: "
                                      f"{' '.join(str(exc).split())}") from None


def check_file_kinds(files, needed):
    """Raise unless the Parquet ``files`` hold the ``needed`` columns with one kind each."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    kinds = None
    for path in files:
        try:
            schema = pq.read_schema(path)
        except (pa.ArrowInvalid, OSError) as exc:
            raise TransitionFileError(path, f"not a readable Parquet file: {exc}") from None
        check_columns(path, schema.names, needed, where="the Parquet schema")
        kinds = _check_kinds(path, schema, needed, kinds)


def _check_kinds(path, schema, needed, kinds):
    """The kinds of the needed columns, checked against those of the first file."""
    mine = {}
    for name in needed:
        typ = schema.field(name).type
        mine[name] = (arrow_kind(typ), typ)
    if kinds is None:
        return {name: (kind, typ, path) for name, (kind, typ) in mine.items()}
    for name, (kind, typ) in mine.items():
        first_kind, first_typ, first_path = kinds[name]
        if first_kind is None:  # a column of nulls only (reported as missing values)
            kinds[name] = (kind, typ, path)
            continue
        if kind is None:
            continue
        if kind != first_kind:
            raise TransitionFileError(
                path,
                f"holds {_kind_name(kind, typ)} but {os.path.basename(first_path)!r} holds "
                f"{_kind_name(first_kind, first_typ)}: the files of a data set must hold one "
                "kind of values per column",
                column=name,
            )
    return kinds


def _kind_name(kind, typ):
    return f"{KIND_NAMES[kind]} ({typ})" if kind in KIND_NAMES else f"values of type {typ}"
