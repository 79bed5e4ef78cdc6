"""CSV and TSV files: streamed by pyarrow (the ``io`` extra), else by the :mod:`csv` module.

Internal to :mod:`ogahc_nx.io`; :func:`csv_chunks` yields the file in chunks.
Line numbers count the header as line 1 and assume one record per line.
"""
import csv

import numpy as np

from ..errors import TransitionFileError
from .chunks import Chunk, check_columns
from .coding import arrow_kind

__all__ = ["csv_chunks"]


def csv_chunks(path, delimiter, needed, chunk_size):
    """The ``needed`` columns of a CSV/TSV file in chunks of ``chunk_size`` rows."""
    try:
        import pyarrow as pa
        import pyarrow.csv as pacsv
    except ImportError:
        yield from _csv_chunks_stdlib(path, delimiter, needed, chunk_size)
        return

    with open(path, newline="", encoding="utf-8", errors="replace") as f:
        header_line = f.readline()
    if not header_line.strip():
        raise TransitionFileError(path, "the file is empty (no header line)", location="line 1")
    header = next(csv.reader([header_line], delimiter=delimiter))
    check_columns(path, header, needed)
    block_size = int(min(max(chunk_size * 32, 1 << 16), 1 << 26))
    try:
        schema = None
        reader = pacsv.open_csv(
            path,
            read_options=pacsv.ReadOptions(block_size=block_size),
            parse_options=pacsv.ParseOptions(delimiter=delimiter),
            convert_options=pacsv.ConvertOptions(
                include_columns=needed, strings_can_be_null=True
            ),
        )
        row = 0
        schema = reader.schema
        for batch in reader:
            for start in range(0, batch.num_rows, chunk_size):
                piece = batch.slice(start, chunk_size)
                cols = {name: piece.column(name) for name in needed}
                yield Chunk(path, cols, row, unit="line")
                row += piece.num_rows
    except pa.ArrowInvalid as exc:
        raise _diagnose_csv(path, delimiter, header, needed, schema, exc) from None


def _csv_chunks_stdlib(path, delimiter, needed, chunk_size):
    """CSV/TSV chunks with the :mod:`csv` module: the reader when pyarrow is not installed.

    Slower than pyarrow's streaming reader but with the same results and errors: each
    column of a chunk is parsed as integers, else floats, else strings; empty fields are
    missing values.
    """
    with open(path, newline="", encoding="utf-8", errors="replace") as f:
        reader = csv.reader(f, delimiter=delimiter)
        header = next(reader, None)
        if not header or not any(h.strip() for h in header):
            raise TransitionFileError(path, "the file is empty (no header line)", location="line 1")
        check_columns(path, header, needed)
        positions = [header.index(name) for name in needed]
        rows, first = [], 0
        for fields in reader:
            if not fields:
                continue
            if len(fields) != len(header):
                raise TransitionFileError(
                    path,
                    f"ragged row: {len(fields)} fields where the header has {len(header)}",
                    location=f"line {reader.line_num}",
                )
            rows.append([fields[p] for p in positions])
            if len(rows) == chunk_size:
                yield _parsed_chunk(path, needed, rows, first)
                first += len(rows)
                rows = []
        if rows:
            yield _parsed_chunk(path, needed, rows, first)


def _parsed_chunk(path, needed, rows, first):
    columns, missing = {}, {}
    for j, name in enumerate(needed):
        text = np.array([r[j] for r in rows], dtype=str)
        empty = text == ""
        for dtype in (np.int64, np.float64):
            try:
                values = np.zeros(len(text), dtype=dtype)
                values[~empty] = text[~empty].astype(dtype)
            except (ValueError, OverflowError):
                continue
            if empty.any():
                missing[name] = empty
            columns[name] = values
            break
        else:
            columns[name] = text
    return Chunk(path, columns, first, unit="line", missing=missing)


def _diagnose_csv(path, delimiter, header, needed, schema, exc):
    """Find the line behind a pyarrow CSV error, reading the file again with :mod:`csv`."""
    kinds = {}
    if schema is not None:
        for name in needed:
            kinds[name] = arrow_kind(schema.field(name).type)
    positions = {name: header.index(name) for name in needed}
    with open(path, newline="", encoding="utf-8", errors="replace") as f:
        for line_no, fields in enumerate(csv.reader(f, delimiter=delimiter), start=1):
            if line_no == 1 or not fields:
                continue
            if len(fields) != len(header):
                return TransitionFileError(
                    path,
                    f"ragged row: {len(fields)} fields where the header has {len(header)}",
                    location=f"line {line_no}",
                )
            for name, pos in positions.items():
                value = fields[pos]
                kind = kinds.get(name)
                if value == "" or kind not in ("i", "f"):
                    continue
                try:
                    int(value) if kind == "i" else float(value)
                except ValueError:
                    typ = "integer" if kind == "i" else "float"
                    return TransitionFileError(
                        path,
                        f"{value!r} is not an {typ} like the rows before it",
                        location=f"line {line_no}",
                        column=name,
                    )
    return TransitionFileError(path, f"cannot parse the file: {exc}")
