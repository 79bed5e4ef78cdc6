"""Opening log files: transparent decompression, binary data and invalid UTF-8 named.

Internal to :mod:`ogahc_nx.io`. Text logs (CSV, TSV, JSON Lines) may be compressed:
``.gz``, ``.bz2`` and ``.xz`` with the standard library, ``.zst`` with pyarrow (the ``io``
extra). :func:`open_binary` opens a file decompressed, turning corrupt compressed data
into :class:`~ogahc_nx.TransitionFileError`; :func:`check_text` refuses a file that is
not text; :func:`bad_utf8_error` names the line of the first invalid UTF-8 byte.
"""
import bz2
import gzip
import io
import lzma
import os
import zlib

from ..errors import TransitionFileError

__all__ = ["COMPRESSIONS", "compression_of", "open_binary", "check_text", "bad_utf8_error",
           "strip_suffix"]

#: File suffix -> compression (read transparently).
COMPRESSIONS = {".gz": "gzip", ".bz2": "bz2", ".xz": "xz", ".zst": "zstd"}

_OPENERS = {"gzip": gzip.open, "bz2": bz2.open, "xz": lzma.open}
_CORRUPT = (OSError, EOFError, lzma.LZMAError, zlib.error, ValueError)


def strip_suffix(name):
    """``name`` without a compression suffix of :data:`COMPRESSIONS`."""
    lower = name.lower()
    for suffix in COMPRESSIONS:
        if lower.endswith(suffix):
            return name[: -len(suffix)]
    return name


def compression_of(path):
    """The compression of ``path`` by its suffix, or None."""
    lower = os.fspath(path).lower()
    return next((c for s, c in COMPRESSIONS.items() if lower.endswith(s)), None)


class _Checked(io.RawIOBase):
    """A decompressing stream whose corrupt data raises :class:`TransitionFileError`."""

    def __init__(self, raw, path, compression):
        self.raw, self.path, self.compression = raw, path, compression

    def readable(self):
        return True

    def readinto(self, buffer):
        try:
            data = self.raw.read(len(buffer))
        except _CORRUPT as exc:
            raise TransitionFileError(
                self.path, f"corrupt {self.compression} data: {exc}") from None
        buffer[: len(data)] = data
        return len(data)

    def close(self):
        self.raw.close()
        super().close()


def open_binary(path):
    """``path`` opened for reading bytes, decompressed by its suffix.

    Examples
    --------
    >>> import gzip, os, tempfile
    >>> from ogahc_nx.io.textfile import open_binary
    >>> path = os.path.join(tempfile.mkdtemp(), "log.csv.gz")
    >>> with gzip.open(path, "wt") as f:
    ...     _ = f.write("state,action,next_state\\n")
    >>> with open_binary(path) as f:
    ...     f.readline()
    b'state,action,next_state\\n'
    """
    compression = compression_of(path)
    if compression is None:
        return open(path, "rb")
    if compression == "zstd":
        try:
            import pyarrow as pa
        except ImportError:
            raise ImportError(
                "reading .zst files needs pyarrow: pip install 'ogahc_nx[io]'") from None
        raw = pa.input_stream(os.fspath(path), compression="zstd")
    else:
        raw = _OPENERS[compression](path, "rb")
    return io.BufferedReader(_Checked(raw, path, compression), buffer_size=1 << 16)


def check_text(path, head):
    """Raise unless ``head`` (the first bytes of the file) looks like text."""
    if b"\x00" in head:
        raise TransitionFileError(path, "not a text file (it holds NUL bytes: binary data?)")
    first = head.split(b"\n", 1)[0]
    try:
        first.decode("utf-8")
    except UnicodeDecodeError as exc:
        if exc.end < len(first) or len(head) < (1 << 16):  # not a character cut at the end
            raise TransitionFileError(
                path, "not a text file (line 1 is not valid UTF-8: binary data?)") from None


def bad_utf8_error(path):
    """The :class:`TransitionFileError` naming the first line that is not valid UTF-8.

    None if every line is valid UTF-8.
    """
    with open_binary(path) as f:
        for line_no, line in enumerate(f, start=1):
            try:
                line.decode("utf-8")
            except UnicodeDecodeError as exc:
                return TransitionFileError(
                    path,
                    f"not valid UTF-8 text (byte 0x{line[exc.start]:02x} at character "
                    f"{len(line[:exc.start].decode('utf-8')) + 1})",
                    location=f"line {line_no}",
                )
    return None
