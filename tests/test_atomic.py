"""ogahc_nx.atomic: a set of outputs is replaced as one, whenever the process dies."""
import errno
import json
import os
import subprocess
import sys
import threading

import pytest

import ogahc_nx
from ogahc_nx import atomic
from ogahc_nx.atomic import (JOURNAL, STAGE_PREFIX, InputOverwriteError, OutputBusyError,
                             OutputWriteError, recover_outputs, staged_files)
from ogahc_nx.errors import InputError, StateFileError

PACKAGE = os.path.dirname(ogahc_nx.__file__)

#: Runs jobs, each a list of steps, each step in a forked process that updates (or, without
#: files, recovers) a directory with ``staged_files`` and dies, as a kill would
#: (``os._exit``: no clean-up), on its K-th call of ``os.replace``/``os.rename``. Prints,
#: per job, the exit codes of its steps (9: killed) and, for a step that completed, the
#: number of calls it made. Only ``ogahc_nx.atomic`` and what it imports are loaded.
DYING = """
import json, os, sys, types
package = types.ModuleType("ogahc_nx")
package.__path__ = [sys.argv[1]]
sys.modules["ogahc_nx"] = package
from pathlib import Path
import ogahc_nx.atomic as atomic
import ogahc_nx.persistence
replaces = json.loads(sys.argv[2])
report = []
for job in json.loads(sys.argv[3]):
    codes = []
    for step in job["steps"]:
        pid = os.fork()
        if pid == 0:
            calls, real = [0], os.replace
            def dying(src, dst):
                calls[0] += 1
                if calls[0] == step["kill_at"]:
                    os._exit(9)
                return real(src, dst)
            os.replace = os.rename = dying
            out = Path(job["out"])
            if step["files"] is None:
                atomic.recover_outputs(out)
            else:
                with atomic.staged_files(out, replaces=replaces, manifest="summary.json") as stage:
                    for name, text in step["files"].items():
                        (stage / name).write_text(text)
            os._exit(100 + min(calls[0], 99))
        codes.append(os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1]))
    report.append(codes)
print(json.dumps(report))
"""


def run_jobs(jobs):
    """Run DYING on ``[(out, [(kill_at, files or None), ...]), ...]``; the exit codes."""
    if not hasattr(os, "fork"):
        pytest.skip("needs os.fork")
    arg = [{"out": str(out), "steps": [{"kill_at": k, "files": f} for k, f in steps]}
           for out, steps in jobs]
    proc = subprocess.run([sys.executable, "-c", DYING, PACKAGE, json.dumps(REPLACES),
                           json.dumps(arg)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


REPLACES = ["a.csv", "b.csv", "online.csv", "summary.json"]
OLD = {"a.csv": "old a", "online.csv": "old online",
       "summary.json": json.dumps({"files": ["a.csv", "online.csv", "summary.json"]})}
NEW = {"a.csv": "new a", "b.csv": "new b",
       "summary.json": json.dumps({"files": ["a.csv", "b.csv", "summary.json"]})}


def outputs(out):
    """The output files in ``out`` (hidden entries and other files aside)."""
    return {n: (out / n).read_text() for n in REPLACES if (out / n).exists()}


def hidden(out):
    return sorted(n for n in os.listdir(out) if n.startswith("."))


def with_old_outputs(tmp_path):
    out = tmp_path / "out"
    out.mkdir(parents=True)
    for name, text in OLD.items():
        (out / name).write_text(text)
    (out / "mine.txt").write_text("not an output")
    return out


def check_manifest(out):
    """If the manifest is there, the outputs beside it are its own set, complete."""
    if (out / "summary.json").exists():
        assert outputs(out) in (OLD, NEW)


def test_a_kill_at_any_rename_leaves_the_old_or_the_new_set(tmp_path):
    n_calls = 7  # the journal, three old files aside, three new ones in
    outs = [with_old_outputs(tmp_path / f"k{k}") for k in range(n_calls + 2)]
    codes = run_jobs([(out, [(k, NEW)]) for k, out in enumerate(outs)])
    assert codes[0] == codes[-1] == [100 + n_calls]  # never killed: completed
    assert codes[1:-1] == [[9]] * n_calls
    assert outputs(outs[0]) == NEW and hidden(outs[0]) == []
    for k, out in enumerate(outs[1:-1], start=1):
        check_manifest(out)
        assert (out / JOURNAL).exists() == (k > 1)  # decided once the journal is in place
        assert recover_outputs(out)  # the next run: finish, remove the staging folder
        assert outputs(out) == (OLD if k == 1 else NEW), k
        assert hidden(out) == [] and (out / "mine.txt").read_text() == "not an output"


@pytest.mark.parametrize("first_kill", [3, 6])
def test_a_kill_while_recovering_is_recovered_too(tmp_path, first_kill):
    outs = [with_old_outputs(tmp_path / f"k{k}") for k in range(1, 9)]
    codes = run_jobs([(out, [(first_kill, NEW), (k, None)]) for k, out in enumerate(outs, 1)])
    assert [c[0] for c in codes] == [9] * len(outs)
    killed = [c[1] == 9 for c in codes]
    assert any(killed) and not all(killed)  # killed while recovering, and (later K) not
    for out in outs:
        check_manifest(out)
        recover_outputs(out)
        assert outputs(out) == NEW and hidden(out) == []


class Failure(Exception):
    pass


@pytest.mark.parametrize("failure", [OSError(errno.ENOSPC, "No space left on device"),
                                     KeyboardInterrupt(), Failure("disk error")],
                         ids=["ENOSPC", "KeyboardInterrupt", "other"])
def test_an_error_at_any_rename_puts_the_old_set_back(tmp_path, monkeypatch, failure):
    real, calls = os.replace, []

    def failing(src, dst):
        calls.append(dst)
        if len(calls) == k:
            raise failure
        return real(src, dst)

    for k in range(1, 8):
        out = with_old_outputs(tmp_path / f"{k}")
        calls.clear()
        monkeypatch.setattr(os, "replace", failing)
        with pytest.raises(type(failure) if not isinstance(failure, OSError) else OutputWriteError):
            with staged_files(out, replaces=REPLACES, manifest="summary.json") as stage:
                for name, text in NEW.items():
                    (stage / name).write_text(text)
        monkeypatch.undo()
        assert outputs(out) == OLD and hidden(out) == [], k


def test_a_full_disk_is_one_line_and_keeps_the_old_set(tmp_path):
    out = with_old_outputs(tmp_path)
    with pytest.raises(OutputWriteError) as info:
        with staged_files(out, replaces=REPLACES, manifest="summary.json") as stage:
            (stage / "a.csv").write_text("partial")
            raise OSError(errno.ENOSPC, "No space left on device")
    assert isinstance(info.value, InputError) and info.value.errno == errno.ENOSPC
    assert str(info.value) == (f"cannot write the outputs in {str(out)!r}: No space left on "
                               "device; the previous outputs are unchanged")
    assert outputs(out) == OLD and hidden(out) == []


# -- staging folders, concurrent runs ------------------------------------------------------------
def test_stale_staging_folders_are_removed_and_live_ones_kept(tmp_path):
    out = with_old_outputs(tmp_path)
    stale = out / f"{STAGE_PREFIX}killed"
    (stale / ".previous").mkdir(parents=True)
    (stale / "a.csv").write_text("of a killed run")
    live = out / f"{STAGE_PREFIX}live"
    live.mkdir()
    (out / f".{JOURNAL}.x1.tmp").write_text("{")
    fd = atomic._lock(live, wait=False)  # a run that is still writing its files
    try:
        with staged_files(out, replaces=REPLACES, manifest="summary.json") as stage:
            for name, text in NEW.items():
                (stage / name).write_text(text)
        assert hidden(out) == [live.name]
    finally:
        os.close(fd)
    assert recover_outputs(out) == ["removed 1 staging folder of killed runs"]
    assert hidden(out) == [] and outputs(out) == NEW


def test_concurrent_updates_take_turns(tmp_path):
    out = tmp_path / "out"
    errors = []
    sets = [{"a.csv": f"run {i}", "summary.json": json.dumps({"files": ["a.csv", "summary.json"],
                                                             "run": i})} for i in range(8)]

    def update(files):
        try:
            with staged_files(out, replaces=REPLACES, manifest="summary.json") as stage:
                for name, text in files.items():
                    (stage / name).write_text(text)
        except BaseException as err:  # noqa: BLE001 - reported below
            errors.append(err)

    threads = [threading.Thread(target=update, args=(s,)) for s in sets]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    assert outputs(out) in sets and hidden(out) == []


def test_an_update_that_cannot_get_its_turn_is_one_line(tmp_path, monkeypatch):
    out = with_old_outputs(tmp_path)
    monkeypatch.setattr(atomic, "LOCK_TIMEOUT", 0.05)
    fd = atomic._lock(out, wait=True)  # another process, updating for ever
    try:
        with pytest.raises(OutputBusyError, match="another process is updating the outputs"):
            with staged_files(out, replaces=REPLACES, manifest="summary.json") as stage:
                (stage / "a.csv").write_text("new")
    finally:
        os.close(fd)
    assert outputs(out) == OLD and hidden(out) == []


# -- the journal is checked data -------------------------------------------------------------------
def test_a_damaged_journal_is_refused_and_moves_nothing(tmp_path):
    out = with_old_outputs(tmp_path)
    (out / JOURNAL).write_text('{"format": "ogahc_nx.OutputSwap/1", "sha256": "0", "payload": {}}')
    with pytest.raises(StateFileError, match="checksum mismatch.*interrupted update"):
        recover_outputs(out)
    assert outputs(out) == OLD


@pytest.mark.parametrize("edit", [
    {"stage": "../elsewhere"}, {"stage": f"{STAGE_PREFIX}x/../../y"}, {"old": ["../mine.txt"]},
    {"written": ["/etc/passwd"]}, {"direction": "sideways"}, {"old": [JOURNAL]},
])
def test_a_journal_naming_paths_outside_is_refused(tmp_path, edit):
    from ogahc_nx.persistence import write_json_atomic

    out = with_old_outputs(tmp_path / "out")
    journal = {"stage": f"{STAGE_PREFIX}x", "written": ["a.csv"], "old": ["a.csv"],
               "manifest": None, "direction": "forward", **edit}
    (out / f"{STAGE_PREFIX}x" / ".previous").mkdir(parents=True)
    write_json_atomic(out / JOURNAL, journal, kind="ogahc_nx.OutputSwap/1")
    with pytest.raises(StateFileError, match="not a journal"):
        recover_outputs(out)
    assert outputs(out) == OLD and (out / "mine.txt").exists()


# -- inputs are never replaced -------------------------------------------------------------------
def test_an_input_with_an_output_name_is_never_replaced(tmp_path):
    out = with_old_outputs(tmp_path)
    before = (out / "online.csv").read_bytes()
    for keep in ([out / "online.csv"], [out], [str(out / "online.csv")]):
        with pytest.raises(InputOverwriteError, match="online.csv': it is an input|inside"):
            with staged_files(out, replaces=REPLACES, manifest="summary.json", keep=keep) as stage:
                (stage / "a.csv").write_text("new")
        assert outputs(out) == OLD and hidden(out) == []
    elsewhere = tmp_path / "log.csv"
    os.link(out / "online.csv", elsewhere)  # the same file under another name
    with pytest.raises(InputOverwriteError):
        with staged_files(out, replaces=REPLACES, keep=[elsewhere]) as stage:
            (stage / "a.csv").write_text("new")
    assert (out / "online.csv").read_bytes() == before


def test_a_full_disk_while_replacing_one_file_keeps_it(tmp_path, monkeypatch):
    import ogahc_nx as ox

    path = tmp_path / "state.json"
    c = ox.OGAHC(every=None)
    c.observe(0, 1, 1)
    c.save(path)
    before = path.read_bytes()

    def full(self, *args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(type(path), "write_text", full)
    with pytest.raises(OutputWriteError, match=r"state.json': No space left on device; the "
                                                "file there is unchanged"):
        c.save(path)
    assert path.read_bytes() == before and sorted(os.listdir(tmp_path)) == ["state.json"]
