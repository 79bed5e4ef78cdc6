"""Streams as transition files: standard input (``-``), FIFOs and other non-regular files.

Internal to :mod:`ogahc_nx.io`. A stream can be read only once, but the readers open a
file more than once (the CSV header, then the rows, and again to find the line of an
error), and ``.npz`` archives and Parquet files need to seek. A stream is therefore read
once, into a temporary file, which is then read like any file and removed when the
reader is done (error messages name the stream, not the copy). The copy takes as much
disk space as the stream.

The format comes from ``format=`` or the stream's name (a FIFO ``log.csv.gz``);
standard input has no name, so it needs ``format=``. A compressed text stream without a
compression suffix (standard input) is recognised by its first bytes.
"""
import os
import shutil
import stat
import sys
import tempfile
import weakref

from .textfile import compression_of

__all__ = ["STDIN", "STDIN_NAME", "is_stream", "StreamCopy"]

#: The path that names standard input.
STDIN = "-"
#: Standard input as error messages name it.
STDIN_NAME = "<stdin>"

_MAGIC = {b"\x1f\x8b": ".gz", b"BZh": ".bz2", b"\xfd7zXZ\x00": ".xz", b"\x28\xb5\x2f\xfd": ".zst"}


def is_stream(path):
    """Whether ``path`` is standard input (``"-"``) or a file that is not a regular file.

    Examples
    --------
    >>> import os, tempfile
    >>> from ogahc_nx.io.streams import is_stream
    >>> fifo = os.path.join(tempfile.mkdtemp(), "log.csv")
    >>> os.mkfifo(fifo)
    >>> is_stream("-"), is_stream(fifo), is_stream(os.path.dirname(fifo))
    (True, True, False)
    """
    if path == STDIN:
        return True
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return False
    return not (stat.S_ISREG(mode) or stat.S_ISDIR(mode))


class StreamCopy:
    """A stream read once into a temporary file (``path``), removed by :meth:`remove`.

    Parameters
    ----------
    stream : str
        ``"-"`` for standard input, or the path of a FIFO (or another non-regular file).
    text : bool
        Whether the format is a text format (a compressed stream is then recognised by
        its first bytes when its name has no compression suffix).
    """

    def __init__(self, stream, text):
        suffix = compression_of(stream) and os.path.splitext(stream)[1]
        source = sys.stdin.buffer if stream == STDIN else open(stream, "rb")
        try:
            head = source.read(1 << 16)
            if not suffix and text:
                suffix = next((s for m, s in _MAGIC.items() if head.startswith(m)), "")
            fd, self.path = tempfile.mkstemp(prefix="ogahc-nx-stream-", suffix=suffix or "")
            self._remove = weakref.finalize(self, _unlink, self.path)
            with os.fdopen(fd, "wb") as out:
                out.write(head)
                shutil.copyfileobj(source, out, 1 << 20)
        finally:
            if source is not sys.stdin.buffer:
                source.close()

    def remove(self):
        """Remove the copy (once; also done when the object is collected)."""
        self._remove()


def _unlink(path):
    try:
        os.unlink(path)
    except FileNotFoundError:
        pass
