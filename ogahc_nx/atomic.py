"""Atomic file writes: a file is the old one or the complete new one, a set of files too.

:func:`atomic_path` replaces one file (a temporary file renamed over it);
:func:`write_json_atomic` and :func:`read_checked_json` write and check JSON documents with a
format name and a checksum that way (state files, checkpoints, the journal below). A set of files
cannot be renamed into a directory in one step, so :func:`staged_files` replaces one with
a journal:

1. the new files are written to a staging folder inside the output directory
   (``.ogahc-nx-staging-*``) and flushed to disk;
2. a journal (``.ogahc-nx-swap.json``: which files go in, which were there) is written
   atomically; from then on the update is decided;
3. the old files are moved into the staging folder, the manifest (e.g. ``summary.json``)
   first, then the new ones into the directory, the manifest last;
4. the journal is removed, then the staging folder.

A failure in step 3 moves everything back (the journal says so first). A process killed
anywhere leaves either no journal (the old files, untouched) or a journal, which the
next update of that directory (or :func:`recover_outputs`) follows to the end before
doing anything else; it also removes the staging folders of killed runs. So at every
moment the manifest, when present, lies beside exactly the files of its own run, and once
an interrupted update is recovered the directory holds the complete old or the complete
new set. Updates of one directory take turns (a lock on it); files named as inputs
(``keep=``) are never replaced or removed.
"""
import contextlib
import errno
import hashlib
import json
import os
import shutil
import stat
import tempfile
import time
from pathlib import Path

from .errors import InputError, ParameterError, StateFileError

try:
    import fcntl
except ImportError:  # pragma: no cover - not on POSIX: no locks
    fcntl = None

__all__ = ["atomic_path", "write_json_atomic", "read_checked_json", "MAX_STATE_BYTES",
           "staged_files", "recover_outputs", "check_inputs_kept",
           "OutputWriteError", "InputOverwriteError", "OutputBusyError", "JOURNAL",
           "STAGE_PREFIX"]

#: The journal of an update in progress, in the output directory.
JOURNAL = ".ogahc-nx-swap.json"
#: How the staging folders inside the output directory begin.
STAGE_PREFIX = ".ogahc-nx-staging-"
_JOURNAL_FORMAT = "ogahc_nx.OutputSwap/1"
_PREVIOUS = ".previous"  # the old files, inside the staging folder
#: Errors of a full (or read-only) disk: the user's to fix.
_SPACE_ERRNOS = {getattr(errno, name) for name in ("ENOSPC", "EDQUOT", "EFBIG", "EROFS")
                 if hasattr(errno, name)}
#: How long an update waits for another update of the same directory (seconds).
LOCK_TIMEOUT = 60.0


class OutputWriteError(InputError, OSError):
    """A file could not be written: the disk is full (or read-only); nothing was replaced.

    An :class:`OSError` with the ``errno`` of the cause; its message is one line.
    """

    def __init__(self, cause, message):
        super().__init__(cause.errno, message)

    def __str__(self):
        return self.strerror


class InputOverwriteError(ParameterError):
    """An output would replace or remove a file that the command reads."""


class OutputBusyError(InputError, OSError):
    """Another process keeps updating the same output directory."""

    def __str__(self):
        return self.strerror


def _is_space_error(err):
    return isinstance(err, OSError) and err.errno in _SPACE_ERRNOS


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path beside ``path``; rename it over ``path`` on success.

    The temporary file lives in the target's directory (so the rename is atomic on POSIX
    file systems) and is flushed to disk before the rename. If the block raises, the
    temporary file is removed and ``path`` is left as it was.

    Raises
    ------
    OutputWriteError
        If the disk is full or read-only (``path`` is unchanged).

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
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        os.close(fd)
        tmp = Path(tmp)
        yield tmp
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.chmod(tmp, _mode_for(path))  # mkstemp creates files readable by their owner only
        os.replace(tmp, path)
    except BaseException as err:
        if tmp is not None:
            with contextlib.suppress(FileNotFoundError):
                tmp.unlink()
        if _is_space_error(err) and not isinstance(err, InputError):
            raise OutputWriteError(err, f"cannot write {os.fspath(path)!r}: {err.strerror}; "
                                        "the file there is unchanged") from err
        raise


def _mode_for(path):
    """The mode of the replaced file if there is one, else what the umask allows."""
    try:
        return os.stat(path).st_mode & 0o7777
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


# -- one checked JSON file ---------------------------------------------------------------
def _digest(payload):
    text = json.dumps(payload, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()


def write_json_atomic(path, payload, *, kind):
    """Write ``{"format": kind, "sha256": ..., "payload": payload}`` atomically.

    The file is written to a temporary file in the same directory, flushed to disk and
    renamed over ``path``: a crash leaves either the old file or the new one, never a
    partial file.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from ogahc_nx.atomic import read_checked_json, write_json_atomic
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "state.json"
    >>> write_json_atomic(path, {"n": 1}, kind="example/1")
    >>> read_checked_json(path, kind="example/1")
    {'n': 1}
    """
    if os.path.exists(path) and (not os.access(path, os.W_OK)
                                 or not os.stat(path).st_mode & stat.S_IWUSR):
        raise PermissionError(13, "the file is read-only; not overwritten", os.fspath(path))
    document = {"format": kind, "sha256": _digest(payload), "payload": payload}
    text = json.dumps(document, allow_nan=False)
    with atomic_path(path) as tmp:
        tmp.write_text(text)


#: The largest state file :func:`read_checked_json` reads (bytes).
MAX_STATE_BYTES = 4 << 30


def _reject_constant(name):
    raise StateFileError(f"{name} is not a number a state file may hold")


def read_checked_json(path, *, kind):
    """Read a file written by :func:`write_json_atomic`; verify format and checksum.

    Raises :class:`StateFileError` for a truncated, edited or foreign file (and
    ``FileNotFoundError`` for a missing one); see :func:`write_json_atomic` for an example.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from ogahc_nx.atomic import read_checked_json
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "bad.json"
    >>> _ = path.write_text("{}")
    >>> read_checked_json(path, kind="example/1")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ogahc_nx.errors.StateFileError: ...bad.json: not a example/1 state file
    """
    path = os.fspath(path)
    with open(path, "rb") as f:
        if not stat.S_ISREG(os.fstat(f.fileno()).st_mode):
            raise StateFileError(f"{path}: not a state file (not a regular file)")
        size = os.fstat(f.fileno()).st_size
        if size > MAX_STATE_BYTES:
            raise StateFileError(f"{path}: not a state file ({size:,} bytes, more than the "
                                 f"{MAX_STATE_BYTES:,} a state file may have)")
        data = f.read(size + 1)  # not MAX_STATE_BYTES: read(n) allocates n bytes first
    try:
        document = json.loads(data.decode("utf-8"), parse_constant=_reject_constant)
    except StateFileError as err:
        raise StateFileError(f"{path}: not a valid state file ({err})") from None
    except RecursionError:
        raise StateFileError(f"{path}: not a valid state file (JSON nested too deeply)") from None
    except (ValueError, UnicodeDecodeError) as err:  # JSONDecodeError is a ValueError
        raise StateFileError(f"{path}: not a valid state file (truncated or corrupt JSON: {err})") from None
    if not isinstance(document, dict) or document.get("format") != kind:
        raise StateFileError(f"{path}: not a {kind} state file")
    payload = document.get("payload")
    try:
        digest = None if payload is None else _digest(payload)
    except RecursionError:
        raise StateFileError(f"{path}: not a valid state file (JSON nested too deeply)") from None
    if payload is None or document.get("sha256") != digest:
        raise StateFileError(f"{path}: checksum mismatch; the state file was edited or damaged")
    return payload


# -- a set of files ---------------------------------------------------------------------------
@contextlib.contextmanager
def staged_files(out_dir, *, replaces=(), manifest=None, keep=()):
    """Yield a staging directory inside ``out_dir``; move the files written there into it.

    The files are moved in only when the block succeeds, and all or none (see the module
    docstring for how, and what a kill leaves): the files they replace, and the names of
    ``replaces`` that this update does not write (which are removed), are moved aside
    first and put back if a move fails. The staging directory lives inside ``out_dir``,
    so ``out_dir`` may be ``"."`` or have a parent that may not be written to. If
    ``out_dir`` did not exist and the block fails, it is removed again.

    Parameters
    ----------
    out_dir : path-like
    replaces : iterable of str, or callable
        Further file names of this kind of output: removed unless written. A callable
        is called with ``out_dir`` while the update holds the directory's lock (e.g. to
        read the names from the previous manifest) and returns the names.
    manifest : str, optional
        The file that describes the set (e.g. ``"summary.json"``): it leaves first and
        arrives last, so whenever it is present, the files beside it are its own set.
    keep : iterable of path-like
        Files (or directories of files) that must survive: the inputs being read. An
        update that would replace or remove one of them is refused.

    Raises
    ------
    IsADirectoryError
        If a directory is in the way of a file to write or remove (nothing is changed).
    InputOverwriteError
        If a file to replace or remove is one of ``keep`` (nothing is changed).
    OutputWriteError
        If the disk is full or read-only (the previous files are kept).
    OutputBusyError
        If another update of ``out_dir`` does not end within :data:`LOCK_TIMEOUT`.

    Examples
    --------
    >>> import os, tempfile
    >>> from ogahc_nx.atomic import staged_files
    >>> out = os.path.join(tempfile.mkdtemp(), "results")
    >>> with staged_files(out, manifest="b.json") as stage:
    ...     _ = (stage / "a.csv").write_text("1")
    ...     _ = (stage / "b.json").write_text("{}")
    >>> sorted(os.listdir(out))
    ['a.csv', 'b.json']
    """
    out = Path(out_dir)
    keep = list(keep)
    created = [d for d in [out, *out.absolute().parents] if not d.exists()]
    out.mkdir(parents=True, exist_ok=True)
    stage = held = None
    try:
        with _locked(out):  # a live run's stage is held from its start: never removed
            stage = Path(tempfile.mkdtemp(prefix=STAGE_PREFIX, dir=out))
            held = _lock(stage, wait=False)
        try:
            yield stage
            written = sorted(p.name for p in stage.iterdir())
            with _locked(out):
                _recover(out, keep, current=stage)
                names = list(replaces(out) if callable(replaces) else replaces)
                check_inputs_kept(out, [*written, *names], keep)
                _swap_in(stage, out, written, names, manifest)
        finally:
            if not _journal_names(out, stage):  # else it holds the only copies
                shutil.rmtree(stage, ignore_errors=True)
            if held is not None:
                os.close(held)
    except BaseException as err:
        for d in created:  # a failed first update leaves no empty directories behind
            with contextlib.suppress(OSError):
                d.rmdir()
        cause = err.__cause__ if isinstance(err, OutputWriteError) else err
        if _is_space_error(cause) and (stage is None or not _journal_names(out, stage)):
            raise OutputWriteError(cause, f"cannot write the outputs in {os.fspath(out)!r}: "
                                          f"{cause.strerror}; the previous outputs are "
                                          "unchanged") from cause
        raise


def _journal_names(out, stage):
    """Whether the journal in ``out`` names ``stage`` (an update of it is not finished)."""
    try:
        return _read_journal(out)["stage"] == stage.name
    except (OSError, StateFileError):
        return False


def _swap_in(stage, out, written, replaces, manifest):
    names = list(dict.fromkeys([*written, *replaces]))
    for name in names:
        target = out / name
        if target.is_dir() and not target.is_symlink():
            raise IsADirectoryError(21, "a directory is in the way of an output file",
                                    os.fspath(target))
    (stage / _PREVIOUS).mkdir()
    _fsync_dir(stage)
    journal = {"stage": stage.name, "written": written, "manifest": manifest,
               "old": [n for n in names if os.path.lexists(out / n)], "direction": "forward"}
    _write_journal(out, journal)  # the update is decided
    try:
        _apply(out, journal)
    except BaseException:
        journal["direction"] = "back"
        with contextlib.suppress(OSError):  # without it, a kill now completes the update
            _write_journal(out, journal)
        _apply(out, journal)
        raise


def _ordered(names, manifest, *, first):
    rest = [n for n in names if n != manifest]
    if manifest not in names:
        return rest
    return [manifest, *rest] if first else [*rest, manifest]


def _apply(out, journal):
    """Carry out (``"forward"``) or undo (``"back"``) the update of ``journal``; idempotent.

    Every file is moved, never deleted, so that both directions stay possible from any
    point: a new file is in the staging folder or in ``out``, an old one in ``out`` or in
    the staging folder's ``.previous``.
    """
    stage = out / journal["stage"]
    previous = stage / _PREVIOUS
    written, old, manifest = journal["written"], journal["old"], journal["manifest"]
    if journal["direction"] == "forward":
        for name in _ordered(old, manifest, first=True):
            if not os.path.lexists(previous / name) and os.path.lexists(out / name):
                os.replace(out / name, previous / name)
        for name in _ordered(written, manifest, first=False):
            if os.path.lexists(stage / name):
                os.replace(stage / name, out / name)
    else:
        for name in _ordered(written, manifest, first=True):
            is_old = name in old and not os.path.lexists(previous / name)
            if not is_old and not os.path.lexists(stage / name) and os.path.lexists(out / name):
                os.replace(out / name, stage / name)
        for name in _ordered(old, manifest, first=False):
            if os.path.lexists(previous / name):
                os.replace(previous / name, out / name)
    _fsync_dir(out)
    os.unlink(out / JOURNAL)  # done
    _fsync_dir(out)


# -- the journal ------------------------------------------------------------------------------
def _write_journal(out, journal):
    write_json_atomic(out / JOURNAL, journal, kind=_JOURNAL_FORMAT)
    _fsync_dir(out)


def _plain_name(name, *, stage=False):
    """Whether ``name`` is a file name inside a directory (an output's, or a stage's)."""
    return (isinstance(name, str) and name not in ("", ".", "..") and "/" not in name
            and (os.sep not in name) and not (os.altsep and os.altsep in name)
            and "\0" not in name and name != JOURNAL
            and name.startswith(STAGE_PREFIX) == stage)


def _read_journal(out):
    """The journal in ``out``, checked (``FileNotFoundError`` if there is none)."""
    path = out / JOURNAL
    try:
        j = read_checked_json(path, kind=_JOURNAL_FORMAT)
    except StateFileError as err:
        raise StateFileError(f"{err}; an interrupted update of the outputs cannot be "
                             f"completed: check the files in {os.fspath(out)!r}, then "
                             f"delete {JOURNAL}") from None
    ok = (isinstance(j, dict) and set(j) == {"stage", "written", "old", "manifest", "direction"}
          and _plain_name(j["stage"], stage=True)
          and all(isinstance(j[k], list) and all(map(_plain_name, j[k])) for k in ("written", "old"))
          and (j["manifest"] is None or _plain_name(j["manifest"]))
          and j["direction"] in ("forward", "back"))
    if not ok:
        raise StateFileError(f"{os.fspath(path)}: not a journal of an update of the outputs; "
                             f"check the files in {os.fspath(out)!r}, then delete {JOURNAL}")
    return j


def recover_outputs(out_dir, *, keep=()):
    """Finish an interrupted update of ``out_dir``; remove the staging folders of killed runs.

    Every update by :func:`staged_files` does this first; call it to repair a directory
    without writing anything new. A directory without a journal is left as it is
    (except for staging folders and journal temporaries that no live process owns).

    Returns
    -------
    list of str
        What was done, one sentence each (empty if nothing).

    Raises
    ------
    ogahc_nx.StateFileError
        If the journal is damaged (nothing is moved).
    InputOverwriteError
        If finishing the update would replace or remove one of ``keep``.

    Examples
    --------
    >>> import tempfile
    >>> from ogahc_nx.atomic import recover_outputs
    >>> recover_outputs(tempfile.mkdtemp())
    []
    """
    out = Path(out_dir)
    if not out.is_dir():
        return []
    with _locked(out):
        return _recover(out, list(keep))


def _recover(out, keep, current=None):
    done = []
    try:
        journal = _read_journal(out)
    except FileNotFoundError:
        journal = None
    if journal is not None:
        stage = out / journal["stage"]
        if stage.is_dir() and not stage.is_symlink():
            check_inputs_kept(out, [*journal["written"], *journal["old"]], keep)
            _apply(out, journal)
            done.append("completed an interrupted update of the outputs" if
                        journal["direction"] == "forward" else
                        "undid an interrupted, failed update of the outputs")
        else:
            os.unlink(out / JOURNAL)
            done.append("removed the journal of an update whose staging folder is gone")
    protected = _identities(keep)
    stale = 0
    for entry in os.scandir(out):
        if entry.name.startswith(f".{JOURNAL}.") and entry.name.endswith(".tmp"):
            with contextlib.suppress(OSError):
                os.unlink(entry.path)
        elif (entry.name.startswith(STAGE_PREFIX) and entry.is_dir(follow_symlinks=False)
              and (current is None or entry.name != current.name)
              and not _is_live(entry.path) and not _holds(entry.path, protected)):
            shutil.rmtree(entry.path, ignore_errors=True)
            stale += 1
    if stale:
        done.append(f"removed {stale} staging folder{'s' if stale > 1 else ''} of killed runs")
    return done


# -- inputs are kept --------------------------------------------------------------------------
def _identities(paths):
    """``(device, inode)`` of every file (and directory) at or below ``paths``."""
    ids = set()
    for path in paths:
        try:
            st = os.stat(path)
        except (OSError, ValueError):
            continue
        ids.add((st.st_dev, st.st_ino))
        if os.path.isdir(path):
            for root, dirs, files in os.walk(path):
                for name in dirs + files:
                    with contextlib.suppress(OSError):
                        st = os.stat(os.path.join(root, name))
                        ids.add((st.st_dev, st.st_ino))
    return ids


def _holds(path, ids):
    return bool(ids) and bool(_identities([path]) & ids)


def check_inputs_kept(out_dir, names, keep):
    """Raise :class:`InputOverwriteError` if a file ``out_dir / name`` is one of ``keep``.

    ``keep`` holds the paths a command reads (files, or directories of files); a name
    counts as one of them when it is the same file (a hard or symbolic link included).
    An ``out_dir`` inside a directory of ``keep`` (a data set) is refused as well: new
    files would become part of the data set.

    Examples
    --------
    >>> import os, tempfile
    >>> from ogahc_nx.atomic import check_inputs_kept
    >>> out = tempfile.mkdtemp()
    >>> log = os.path.join(out, "online.csv")
    >>> open(log, "w").close()
    >>> check_inputs_kept(out, ["partition.csv"], [log])
    >>> try:
    ...     check_inputs_kept(out, ["online.csv"], [log])
    ... except ValueError as err:
    ...     print(str(err).split(":")[0])
    will not replace ...online.csv'
    """
    keep = [os.fspath(k) for k in keep]
    ids = _identities(keep)
    if not ids:
        return
    out = os.path.realpath(out_dir)
    for k in keep:
        if os.path.isdir(k):
            top = os.path.realpath(k)
            if os.path.commonpath([out, top]) == top:
                raise InputOverwriteError(
                    f"will not write the outputs into {os.fspath(out_dir)!r}: it is inside "
                    f"{k!r}, a data set this command reads; write the outputs to another "
                    "directory")
    for name in names:
        target = os.path.join(os.fspath(out_dir), name)
        try:
            st = os.stat(target)
        except OSError:
            continue
        if (st.st_dev, st.st_ino) in ids:
            raise InputOverwriteError(
                f"will not replace {target!r}: it is an input of this command and has the "
                "name of an output file; write the outputs to another directory, or rename "
                "the input")


# -- locks ------------------------------------------------------------------------------------
def _lock(directory, *, wait):
    """An open descriptor of ``directory`` with an exclusive lock (None without locks)."""
    if fcntl is None:
        return None
    fd = os.open(directory, os.O_RDONLY)
    deadline = time.monotonic() + LOCK_TIMEOUT
    while True:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return fd
        except BlockingIOError:
            if not wait or time.monotonic() > deadline:
                os.close(fd)
                raise
            time.sleep(0.01)
        except OSError:  # a file system without locks: go on without
            os.close(fd)
            return None


@contextlib.contextmanager
def _locked(out):
    """Hold the lock of the output directory ``out``: its updates take turns."""
    try:
        fd = _lock(out, wait=True)
    except BlockingIOError:
        raise OutputBusyError(errno.EBUSY, f"another process is updating the outputs in "
                                           f"{os.fspath(out)!r} and did not finish within "
                                           f"{LOCK_TIMEOUT:g} s; try again later") from None
    try:
        yield
    finally:
        if fd is not None:
            os.close(fd)


def _is_live(path):
    """Whether a live process holds the staging folder ``path``."""
    if fcntl is None:  # pragma: no cover - no locks: only folders a day old are stale
        with contextlib.suppress(OSError):
            return time.time() - os.stat(path).st_mtime < 86400
        return True
    try:
        fd = _lock(path, wait=False)
    except BlockingIOError:
        return True
    except OSError:
        return True
    if fd is not None:
        os.close(fd)
    return False


def _fsync_dir(path):
    """Flush the entries of a directory (its renames) to disk, where that is possible."""
    with contextlib.suppress(OSError, AttributeError):
        fd = os.open(path, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
