"""Atomic file writes: a file is either the old one or the complete new one, never partial.

:func:`atomic_path` replaces one file; :func:`staged_files` replaces a set of files in a
directory all or none.
"""
import contextlib
import os
import shutil
import tempfile
from pathlib import Path

__all__ = ["atomic_path", "staged_files"]


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path beside ``path``; rename it over ``path`` on success.

    The temporary file lives in the target's directory (so the rename is atomic on POSIX
    file systems) and is flushed to disk before the rename. If the block raises, the
    temporary file is removed and ``path`` is left as it was.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from ogahc_nx.atomic import atomic_path
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "out.txt"
    >>> with atomic_path(target) as tmp:
    ...     _ = tmp.write_text("done")
    >>> target.read_text()
    'done'
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    tmp = Path(tmp)
    try:
        yield tmp
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.chmod(tmp, _mode_for(path))  # mkstemp creates files readable by their owner only
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        raise


def _mode_for(path):
    """The mode of the replaced file if there is one, else what the umask allows."""
    try:
        return os.stat(path).st_mode & 0o7777
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


@contextlib.contextmanager
def staged_files(out_dir, *, replaces=()):
    """Yield a staging directory inside ``out_dir``; move the files written there into it.

    The files are moved in only when the block succeeds, and all or none: the files they
    replace (and the names of ``replaces`` that this update does not write, which are
    removed) are first moved aside and put back if a move fails. The staging directory
    lives inside ``out_dir``, so ``out_dir`` may be ``"."`` or have a parent that may
    not be written to. If ``out_dir`` did not exist and the block fails, it is removed
    again.

    Raises
    ------
    IsADirectoryError
        If a directory is in the way of a file to write or remove (nothing is changed).

    Examples
    --------
    >>> import os, tempfile
    >>> from ogahc_nx.atomic import staged_files
    >>> out = os.path.join(tempfile.mkdtemp(), "results")
    >>> with staged_files(out) as stage:
    ...     _ = (stage / "a.csv").write_text("1")
    ...     _ = (stage / "b.json").write_text("{}")
    >>> sorted(os.listdir(out))
    ['a.csv', 'b.json']
    """
    out = Path(out_dir)
    created = [d for d in [out, *out.absolute().parents] if not d.exists()]
    out.mkdir(parents=True, exist_ok=True)
    stage = Path(tempfile.mkdtemp(prefix=".ogahc-nx-staging-", dir=out))
    try:
        yield stage
        written = sorted(p.name for p in stage.iterdir())
        _swap_in(stage, out, written, replaces)
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        for d in created:  # a failed first update leaves no empty directories behind
            with contextlib.suppress(OSError):
                d.rmdir()
        raise
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def _swap_in(stage, out, written, replaces):
    names = list(dict.fromkeys([*written, *replaces]))
    for name in names:
        target = out / name
        if target.is_dir() and not target.is_symlink():
            raise IsADirectoryError(21, "a directory is in the way of an output file",
                                    os.fspath(target))
    previous = stage / ".previous"
    previous.mkdir()
    moved_old, moved_new = [], []
    try:
        for name in names:
            if os.path.lexists(out / name):
                os.replace(out / name, previous / name)
                moved_old.append(name)
        for name in written:
            os.replace(stage / name, out / name)
            moved_new.append(name)
    except BaseException:
        for name in moved_new:
            with contextlib.suppress(OSError):
                os.unlink(out / name)
        for name in moved_old:
            with contextlib.suppress(OSError):
                os.replace(previous / name, out / name)
        raise
