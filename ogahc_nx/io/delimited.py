"""CSV and TSV files: streamed by pyarrow (the ``io`` extra), else by the :mod:`csv` module.

Internal to :mod:`ogahc_nx.io`; :func:`csv_chunks` yields the file in chunks. Both readers
read the needed columns as text and type them with
:class:`~ogahc_nx.io.textcolumns.TextColumnTypes`, so they give the same states and the
same errors. Files may be compressed (see :mod:`~ogahc_nx.io.textfile`); a UTF-8 byte
order mark is skipped. Line numbers count the header as line 1 and assume one record per
line. The header is the first line up to ``\n`` (of any length up to
:data:`MAX_HEADER_BYTES`; other Unicode line separators such as U+2028 are part of it, as
they are for both CSV parsers). A data row whose needed fields repeat their column names
(the header again: files concatenated with their headers) is an error naming its line,
wherever it is.
"""
import csv
import io

import numpy as np

from ..errors import TransitionFileError
from .chunks import Chunk, check_columns, shown
from .textcolumns import MISSING_TEXT, TextColumnTypes
from .textfile import check_text, compression_of, open_binary

__all__ = ["csv_chunks", "MAX_HEADER_BYTES"]

_HEAD = 1 << 16
#: The longest header line read (a longer first line is an error, not a header).
MAX_HEADER_BYTES = 1 << 24


def csv_chunks(path, delimiter, needed, chunk_size, groups):
    """The ``needed`` columns of a CSV/TSV file in chunks of ``chunk_size`` rows.

    ``groups`` lists the columns whose values are of one kind (see
    :class:`~ogahc_nx.io.textcolumns.TextColumnTypes`).
    """
    header, header_bytes = _header(path, delimiter)
    check_columns(path, header, needed)
    types = TextColumnTypes(groups)
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        chunks = _csv_chunks_stdlib(path, delimiter, header, needed, chunk_size)
    else:
        chunks = _csv_chunks_arrow(path, delimiter, header, needed, chunk_size, header_bytes)
    held = []  # chunks read before every column's type is decided
    for chunk in chunks:
        _check_no_header_row(chunk, needed, header[0])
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
    """The column names of the first line and its length in bytes (the file checked as text)."""
    with open_binary(path) as f:
        check_text(path, f.peek(_HEAD)[:_HEAD])
        line = f.readline(MAX_HEADER_BYTES + 1)
    if len(line) > MAX_HEADER_BYTES:
        raise TransitionFileError(path, f"the first line is longer than {MAX_HEADER_BYTES} bytes: "
                                  "not a header line", location="line 1")
    first = line.decode("utf-8-sig", errors="replace").rstrip("\r\n")
    if not first.strip():
        raise TransitionFileError(path, "the file is empty (no header line)", location="line 1")
    if '"' not in first:  # no quoting: any length (the csv module stops at 128 KiB)
        return first.split(delimiter), len(line)
    try:
        return next(csv.reader([first], delimiter=delimiter)), len(line)
    except csv.Error as exc:
        raise TransitionFileError(path, f"the header line cannot be read: {exc}", location="line 1") from None


def _check_no_header_row(chunk, needed, first_name):
    """Raise naming the first row of ``chunk`` whose needed fields are the column names."""
    repeats = None
    for name in needed:
        texts = chunk.columns[name]
        if isinstance(texts, np.ndarray):
            same = texts == name
            if name == first_name:  # the header of a concatenated file may keep its BOM
                same |= texts == "\ufeff" + name
        else:
            import pyarrow.compute as pc

            same = pc.equal(texts, name)
            if name == first_name:
                same = pc.or_(same, pc.equal(texts, "\ufeff" + name))
            same = same.fill_null(False).to_numpy(zero_copy_only=False)
        repeats = same if repeats is None else repeats & same
        if not repeats.any():
            return
    i = int(np.flatnonzero(repeats)[0])
    raise chunk.error(i, None, "this row repeats the header (files concatenated with their "
                      "headers?): a data row cannot hold the column names")


def _text_stream(path):
    """The file as text: UTF-8 (BOM skipped), undecodable bytes kept as surrogates."""
    return io.TextIOWrapper(open_binary(path), encoding="utf-8-sig", errors="surrogateescape",
                            newline="")


def _csv_chunks_arrow(path, delimiter, header, needed, chunk_size, header_bytes):
    import pyarrow as pa
    import pyarrow.csv as pacsv

    # A block must hold the header line (and rows about as long as it)
    block_size = int(max(min(max(chunk_size * 32, 1 << 16), 1 << 26), 4 * header_bytes))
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
        reader = _data_records(f, delimiter)
        try:
            rows, first = [], 0
            for fields in reader:
                if not fields:
                    continue
                if len(fields) != len(header):
                    raise _ragged(path, fields, header, reader.line_num + 1)
                rows.append([fields[p] for p in positions])
                if len(rows) == chunk_size:
                    yield _text_chunk(path, needed, rows, first)
                    first += len(rows)
                    rows = []
        except csv.Error as exc:
            raise TransitionFileError(path, f"not a valid CSV record: {exc}",
                                      location=f"line {reader.line_num + 1}") from None
        if rows:
            yield _text_chunk(path, needed, rows, first)


def _data_records(f, delimiter):
    """A :func:`csv.reader` of the records after the header line (parsed by :func:`_header`).

    Its ``line_num`` counts from the line after the header.
    """
    f.readline()
    return csv.reader(f, delimiter=delimiter)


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
        reader = _data_records(f, delimiter)
        try:
            for fields in reader:
                if not fields:
                    continue
                if len(fields) != len(header):
                    return _ragged(path, fields, header, reader.line_num + 1)
                for name, pos in positions.items():
                    try:
                        fields[pos].encode("utf-8")
                    except UnicodeEncodeError:
                        return TransitionFileError(path, "not valid UTF-8 text", column=name,
                                                   location=f"line {reader.line_num + 1}")
        except csv.Error as err:
            return TransitionFileError(path, f"not a valid CSV record: {err}",
                                       location=f"line {reader.line_num + 1}")
    problem = shown(" ".join(str(exc).split()), 200)
    return TransitionFileError(path, f"cannot parse the file: {problem}")
