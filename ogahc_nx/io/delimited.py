"""CSV and TSV files: streamed by pyarrow (the ``io`` extra), else by the :mod:`csv` module.

Internal to :mod:`ogahc_nx.io`; :func:`csv_chunks` yields the file in chunks. Both readers
read the needed columns as text and type them with
:class:`~ogahc_nx.io.textcolumns.TextColumnTypes`, so they give the same states and the
same errors. Files may be compressed (see :mod:`~ogahc_nx.io.textfile`); a UTF-8 byte
order mark is skipped. Line numbers count the header as line 1 and assume one record per
line.
"""
import csv
import io

import numpy as np

from ..errors import TransitionFileError
from .chunks import Chunk, check_columns
from .textcolumns import MISSING_TEXT, TextColumnTypes
from .textfile import check_text, compression_of, open_binary

__all__ = ["csv_chunks"]

_HEAD = 1 << 16


def csv_chunks(path, delimiter, needed, chunk_size, groups):
    """The ``needed`` columns of a CSV/TSV file in chunks of ``chunk_size`` rows.

    ``groups`` lists the columns whose values are of one kind (see
    :class:`~ogahc_nx.io.textcolumns.TextColumnTypes`).
    """
    header = _header(path, delimiter)
    check_columns(path, header, needed)
    types = TextColumnTypes(groups)
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        chunks = _csv_chunks_stdlib(path, delimiter, header, needed, chunk_size)
    else:
        chunks = _csv_chunks_arrow(path, delimiter, header, needed, chunk_size)
    held = []  # chunks read before every column's type is decided
    for chunk in chunks:
        if not types.decided:
            types.observe(chunk)
            held.append(chunk)
            if not types.decided:
                continue
        for c in held or [chunk]:
            for name in needed:
                types.convert(c, name)
            yield c
        held = []
    types.finish()
    for c in held:
        for name in needed:
            types.convert(c, name)
        yield c


def _header(path, delimiter):
    """The column names of the first line (after checking the file is text)."""
    with open_binary(path) as f:
        head = f.read(_HEAD)
    check_text(path, head)
    lines = head.decode("utf-8-sig", errors="replace").splitlines()
    first = lines[0] if lines else ""
    if not first.strip():
        raise TransitionFileError(path, "the file is empty (no header line)", location="line 1")
    try:
        return next(csv.reader([first], delimiter=delimiter))
    except csv.Error as exc:
        raise TransitionFileError(path, f"the header line cannot be read: {exc}", location="line 1") from None


def _text_stream(path):
    """The file as text: UTF-8 (BOM skipped), undecodable bytes kept as surrogates."""
    return io.TextIOWrapper(open_binary(path), encoding="utf-8-sig", errors="surrogateescape",
                            newline="")


def _csv_chunks_arrow(path, delimiter, header, needed, chunk_size):
    import pyarrow as pa
    import pyarrow.csv as pacsv

    block_size = int(min(max(chunk_size * 32, 1 << 16), 1 << 26))
    source = open_binary(path) if compression_of(path) else None
    try:
        reader = pacsv.open_csv(
            source if source is not None else path,
            read_options=pacsv.ReadOptions(block_size=block_size),
            parse_options=pacsv.ParseOptions(delimiter=delimiter),
            convert_options=pacsv.ConvertOptions(
                include_columns=needed, column_types={n: pa.string() for n in needed},
                null_values=list(MISSING_TEXT), strings_can_be_null=True,
                quoted_strings_can_be_null=True,
            ),
        )
        row = 0
        for batch in reader:
            for start in range(0, batch.num_rows, chunk_size):
                piece = batch.slice(start, chunk_size)
                cols = {name: piece.column(name) for name in needed}
                yield Chunk(path, cols, row, unit="line")
                row += piece.num_rows
    except pa.ArrowInvalid as exc:
        raise _diagnose_csv(path, delimiter, header, needed, exc) from None
    finally:
        if source is not None:
            source.close()


def _csv_chunks_stdlib(path, delimiter, header, needed, chunk_size):
    """CSV/TSV chunks with the :mod:`csv` module: the reader when pyarrow is not installed.

    Slower than pyarrow's streaming reader but with the same results and errors.
    """
    positions = [header.index(name) for name in needed]
    with _text_stream(path) as f:
        reader = csv.reader(f, delimiter=delimiter)
        try:
            next(reader, None)
            rows, first = [], 0
            for fields in reader:
                if not fields:
                    continue
                if len(fields) != len(header):
                    raise _ragged(path, fields, header, reader.line_num)
                rows.append([fields[p] for p in positions])
                if len(rows) == chunk_size:
                    yield _text_chunk(path, needed, rows, first)
                    first += len(rows)
                    rows = []
        except csv.Error as exc:
            raise TransitionFileError(path, f"not a valid CSV record: {exc}",
                                      location=f"line {reader.line_num}") from None
        if rows:
            yield _text_chunk(path, needed, rows, first)


def _ragged(path, fields, header, line_no):
    return TransitionFileError(
        path, f"ragged row: {len(fields)} fields where the header has {len(header)}",
        location=f"line {line_no}",
    )


def _text_chunk(path, needed, rows, first):
    columns = {name: np.array([r[j] for r in rows], dtype=str) for j, name in enumerate(needed)}
    chunk = Chunk(path, columns, first, unit="line")
    for name, texts in columns.items():
        _check_utf8(chunk, name, texts)
    return chunk


def _check_utf8(chunk, name, texts):
    """Raise naming the first value holding bytes that were not valid UTF-8."""
    try:
        "".join(texts.tolist()).encode("utf-8")
    except UnicodeEncodeError:
        for i, t in enumerate(texts.tolist()):
            try:
                t.encode("utf-8")
            except UnicodeEncodeError:
                raise chunk.error(i, name, "not valid UTF-8 text") from None


def _diagnose_csv(path, delimiter, header, needed, exc):
    """Find the line behind a pyarrow CSV error, reading the file again with :mod:`csv`."""
    positions = {name: header.index(name) for name in needed}
    with _text_stream(path) as f:
        reader = csv.reader(f, delimiter=delimiter)
        try:
            for line_no, fields in enumerate(reader, start=1):
                if line_no == 1 or not fields:
                    continue
                if len(fields) != len(header):
                    return _ragged(path, fields, header, reader.line_num)
                for name, pos in positions.items():
                    try:
                        fields[pos].encode("utf-8")
                    except UnicodeEncodeError:
                        return TransitionFileError(path, "not valid UTF-8 text", column=name,
                                                   location=f"line {reader.line_num}")
        except csv.Error as err:
            return TransitionFileError(path, f"not a valid CSV record: {err}",
                                       location=f"line {reader.line_num}")
    return TransitionFileError(path, f"cannot parse the file: {exc}")
