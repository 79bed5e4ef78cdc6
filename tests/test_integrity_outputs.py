"""Outputs replaced all or nothing, state files checked, the command line's words and defaults."""
import json
import os
import stat

import numpy as np
import pytest

import ogahc_nx as ox
from ogahc_nx import atomic, persistence
from ogahc_nx.analysis import (EXACT_BETWEENNESS_LIMIT, SAMPLED_BETWEENNESS_K, analyse_transitions,
                               check_output_dir, write_outputs)
from ogahc_nx.analysis import outputs as outputs_module
from ogahc_nx.analysis import pipeline as pipeline_module
from ogahc_nx.analysis.pipeline import DEFAULT_BETWEENNESS_SEED
from ogahc_nx.errors import ParameterError, StateFileError
from ogahc_nx.io import read_transitions
from cli_helpers import TABLES, run_cli

MOVES = [(s, d, s + d) for s in range(7) for d in (-1, 1) if 0 <= s + d < 7]


def contents(d):
    return {p: (d / p).read_bytes() for p in sorted(os.listdir(d))}


# -- 7. --out replaced atomically ---------------------------------------------------------------

def test_failure_while_swapping_in_keeps_the_previous_results(tmp_path, monkeypatch):
    out = tmp_path / "out"
    write_outputs(analyse_transitions(MOVES, n_clusters=2), out, plot=False)
    (out / "mine.txt").write_text("not ours")
    before = contents(out)
    real_replace, calls = os.replace, []

    def failing_replace(src, dst):
        calls.append(dst)
        if len(calls) == 6:  # after the old files are moved aside and two new ones are in
            raise OSError(28, "No space left on device")
        return real_replace(src, dst)

    monkeypatch.setattr(outputs_module.os, "replace", failing_replace)
    with pytest.raises(OSError, match="No space"):
        write_outputs(analyse_transitions(MOVES, n_clusters=3), out, plot=False)
    monkeypatch.undo()
    assert contents(out) == before


def test_a_directory_in_the_way_changes_nothing(tmp_path):
    out = tmp_path / "out"
    write_outputs(analyse_transitions(MOVES, n_clusters=2), out, plot=False)
    (out / "partition.png").mkdir()
    before = contents(out / "partition.png"), {p: (out / p).read_bytes() for p in TABLES}
    with pytest.raises(IsADirectoryError):
        write_outputs(analyse_transitions(MOVES, n_clusters=3), out, plot=True)
    assert (contents(out / "partition.png"), {p: (out / p).read_bytes() for p in TABLES}) == before
    assert sorted(p for p in os.listdir(out) if p.startswith(".")) == []


def test_out_dot_and_an_unwritable_parent(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert "summary.json" in write_outputs(analyse_transitions(MOVES), ".", plot=False)
    assert sorted(p for p in os.listdir(".") if p.startswith(".")) == []
    parent = tmp_path / "locked"
    (parent / "out").mkdir(parents=True)
    parent.chmod(0o555)
    try:
        write_outputs(analyse_transitions(MOVES), parent / "out", plot=False)
        assert (parent / "out" / "summary.json").exists()
        if os.access(parent, os.W_OK):
            pytest.skip("running as a user who may write anywhere")
        with pytest.raises(PermissionError):
            check_output_dir(parent / "new")
    finally:
        parent.chmod(0o755)


def test_out_is_checked_before_the_analysis(tmp_path, capsys, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    called = []
    monkeypatch.setattr("ogahc_nx.commands.analyse.run_analysis",
                        lambda *a, **k: called.append(1))
    code, _, err = run_cli(["analyse", str(tmp_path / "missing.csv"), "--out",
                            str(blocker / "sub")], capsys)
    assert code == 2 and "not a directory" in err and not called
    code, _, err = run_cli(["demo", "--out", str(blocker)], capsys)
    assert code == 2 and "not a directory" in err and err.count("\n") == 1


#: Runs ``ogahc-nx ARGV --out BASE/kK`` for K = FIRST, FIRST + 1, ... up to LAST or until a
#: run completes, each in a forked process that dies (``os._exit``, like a kill) on its
#: K-th rename, into a copy of the directory OLD; prints "K exit-code" per run (100 + the
#: command's exit code for a run that completed). One interpreter start for all K.
DYING_CLI = """
import os, shutil, sys
from ogahc_nx.cli import main
old, base, first, last, argv = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), sys.argv[5:]
stdout, sys.stdout = sys.stdout, open(os.devnull, "w")
main(argv + ["--out", os.path.join(base, "warm")])  # the lazy imports, once
shutil.rmtree(os.path.join(base, "warm"))
sys.stdout = stdout
for k in range(first, last + 1):
    out = os.path.join(base, f"k{k}")
    shutil.copytree(old, out)
    pid = os.fork()
    if pid == 0:
        calls, real = [0], os.replace
        def dying(src, dst):
            calls[0] += 1
            if calls[0] == k:
                os._exit(9)
            return real(src, dst)
        os.replace = os.rename = dying
        sys.stdout = open(os.devnull, "w")
        os._exit(100 + main(argv + ["--out", out]))
    code = os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1])
    print(k, code, flush=True)
    if code != 9:
        break
"""


def kill_runs(old, base, argv, first=1, last=100):
    """``{K: exit code}`` of DYING_CLI (9: killed)."""
    import subprocess
    import sys

    if not hasattr(os, "fork"):
        pytest.skip("needs os.fork")
    proc = subprocess.run([sys.executable, "-c", DYING_CLI, str(old), str(base), str(first),
                           str(last), *argv], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    return {int(k): int(code) for k, code in (line.split() for line in proc.stdout.splitlines())}


def write_log(path, n=7):
    rows = [(s, d, s + d) for s in range(n) for d in (-1, 1) if 0 <= s + d < n]
    path.write_text("state,action,next_state\n" + "".join(f"{a},{b},{c}\n" for a, b, c in rows))
    return path


def outputs_of(out):
    """The output files in ``out`` (summary.json without its timings)."""
    files = {}
    for name in outputs_module.OUTPUT_FILES:
        if (out / name).exists():
            data = (out / name).read_bytes()
            if name == "summary.json":
                doc = json.loads(data)
                doc.pop("timings")
                data = doc
            elif name == "online.csv":  # without the seconds of each update
                data = [line.rsplit(b",", 1)[0] for line in data.splitlines()]
            files[name] = data
    return files


def hidden(out):
    return sorted(n for n in os.listdir(out) if n.startswith("."))


def test_a_killed_analyse_leaves_one_complete_set(tmp_path, capsys):
    log = write_log(tmp_path / "log.csv")
    old = ["analyse", str(log), "--no-plot", "--online-every", "4"]
    new = ["analyse", str(log), "--no-plot", "--n-clusters", "2"]
    sets = {}
    for name, argv in (("old", old), ("new", new)):
        assert run_cli(argv + ["--out", str(tmp_path / name)], capsys)[0] == 0
        sets[name] = outputs_of(tmp_path / name)
    assert "online.csv" in sets["old"] and "online.csv" not in sets["new"]
    codes = kill_runs(tmp_path / "old", tmp_path, new)
    *killed, last = sorted(codes)
    assert codes[last] == 100 and all(codes[k] == 9 for k in killed)
    assert len(killed) > 5  # the journal, the old files aside, the new ones in
    for k in codes:
        out = tmp_path / f"k{k}"
        if (out / "summary.json").exists():  # the manifest lies beside its own set
            assert outputs_of(out) in (sets["old"], sets["new"]), k
        # the next run completes the interrupted one, then writes its own set
        assert run_cli(old + ["--out", str(out)], capsys)[0] == 0
        assert outputs_of(out) == sets["old"] and hidden(out) == [], k


def test_an_interrupted_analyse_is_completed_before_anything_else(tmp_path, capsys):
    log = write_log(tmp_path / "log.csv")
    new = ["analyse", str(log), "--no-plot", "--n-clusters", "2"]
    assert run_cli(new + ["--out", str(tmp_path / "new")], capsys)[0] == 0
    old = tmp_path / "old"
    assert run_cli(["analyse", str(log), "--no-plot", "--online-every", "4", "--out", str(old)],
                   capsys)[0] == 0
    assert kill_runs(old, tmp_path, new, first=4, last=4) == {4: 9}
    out = tmp_path / "k4"
    assert not (out / "summary.json").exists() and (out / atomic.JOURNAL).exists()
    assert atomic.recover_outputs(out) == ["completed an interrupted update of the outputs",
                                           "removed 1 staging folder of killed runs"]
    assert outputs_of(out) == outputs_of(tmp_path / "new") and hidden(out) == []


@pytest.mark.parametrize("name", outputs_module.OUTPUT_FILES)
def test_an_input_named_like_an_output_is_never_replaced(tmp_path, capsys, name):
    out = tmp_path / "dl"
    out.mkdir()
    log = write_log(out / name)
    before = log.read_bytes()
    code, _, err = run_cli(["analyse", str(log), "--format", "csv", "--no-plot",
                            "--out", str(out)], capsys)
    assert code == 2 and err.count("\n") == 1, err
    assert f"will not replace {str(log)!r}: it is an input of this command" in err
    assert log.read_bytes() == before and sorted(os.listdir(out)) == [name]


def test_links_and_data_sets_count_as_inputs(tmp_path, capsys):
    out = tmp_path / "dl"
    log = write_log(tmp_path / "log.csv")
    assert run_cli(["analyse", str(log), "--no-plot", "--out", str(out)], capsys)[0] == 0
    before = contents(out)
    (out / "partition.csv").unlink()
    os.link(log, out / "partition.csv")  # the input under an output's name
    code, _, err = run_cli(["analyse", str(log), "--no-plot", "--out", str(out)], capsys)
    assert code == 2 and "will not replace" in err and err.count("\n") == 1
    (out / "partition.csv").unlink()
    (out / "partition.csv").symlink_to(log)
    code, _, err = run_cli(["analyse", str(log), "--no-plot", "--out", str(out)], capsys)
    assert code == 2 and "will not replace" in err
    assert log.read_text().startswith("state,action,next_state")
    # the library refuses too, whoever calls it
    result = ox.analysis.analyse_transitions(MOVES)
    result.source = {"path": str(log)}
    with pytest.raises(atomic.InputOverwriteError):
        write_outputs(result, out, plot=False)
    assert (out / "partition.csv").is_symlink()
    (out / "partition.csv").unlink()
    # a directory of files read as one data set, and --out inside it
    data = tmp_path / "data"
    data.mkdir()
    write_log(data / "part-0.csv")
    for target in (data, data / "results"):
        with pytest.raises(atomic.InputOverwriteError, match="inside"):
            check_output_dir(target, reads=[data])
    check_output_dir(tmp_path / "elsewhere", reads=[data])
    assert before


def test_a_full_disk_is_one_line_and_keeps_the_old_outputs(tmp_path, capsys, monkeypatch):
    import errno

    log = write_log(tmp_path / "log.csv")
    out = tmp_path / "out"
    assert run_cli(["analyse", str(log), "--no-plot", "--out", str(out)], capsys)[0] == 0
    before = contents(out)

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(outputs_module.json, "dump", full)
    code, _, err = run_cli(["analyse", str(log), "--no-plot", "--n-clusters", "2",
                            "--out", str(out)], capsys)
    assert code == 2 and err.count("\n") == 1, err
    assert "No space left on device; the previous outputs are unchanged" in err
    assert contents(out) == before


def test_concurrent_runs_into_one_out_take_turns(tmp_path, monkeypatch):
    import threading

    out = tmp_path / "out"
    write_outputs(analyse_transitions(MOVES, n_clusters=1), out, plot=False)
    real = os.replace
    a_swapping, b_swapping, waited = threading.Event(), threading.Event(), []

    def replace(src, dst):  # run A pauses at its first rename until run B renames too
        if threading.current_thread().name == "B":
            b_swapping.set()
        elif not waited:
            waited.append(True)
            a_swapping.set()
            b_swapping.wait(1.0)  # B waits for its turn (the lock): A goes on after 1 s
        return real(src, dst)

    errors = []

    def run(k):
        try:
            write_outputs(analyse_transitions(MOVES, n_clusters=k), out, plot=False)
        except Exception as err:  # noqa: BLE001 - reported below
            errors.append(err)

    monkeypatch.setattr(os, "replace", replace)
    a = threading.Thread(target=run, args=(2,), name="A")
    a.start()
    assert a_swapping.wait(30)
    b = threading.Thread(target=run, args=(3,), name="B")
    b.start()
    a.join(), b.join()
    monkeypatch.undo()
    assert errors == []
    summary = json.loads((out / "summary.json").read_text())
    assert summary["counts"]["clusters"] == 3  # the run that swapped last
    assert sorted(summary["files"]) == sorted(os.listdir(out))


# -- 8. state files ----------------------------------------------------------------------------

def saved(tmp_path):
    c = ox.OGAHC(every=None)
    for t in MOVES:
        c.observe(*t)
    c.update()
    path = tmp_path / "s.json"
    c.save(path)
    return path, json.loads(path.read_text())


def rewrite(path, document, payload):
    document["payload"] = payload
    document["sha256"] = atomic._digest(payload)
    path.write_text(json.dumps(document))


@pytest.mark.parametrize("edit, problem", [
    (lambda p: p["graph"]["nodes"][0][1][0].__setitem__(1, -3), "not a non-negative integer"),
    (lambda p: p["graph"]["nodes"][0][1][0].__setitem__(1, 1.5), "not a non-negative integer"),
    (lambda p: p["graph"]["edges"][0][2][0].__setitem__(1, "7"), "not a non-negative integer"),
    (lambda p: p["graph"]["edges"].append([99, 0, [[1, 1]]]), "not among the saved states"),
    (lambda p: p["graph"]["nodes"].append(p["graph"]["nodes"][0]), "listed twice"),
    (lambda p: p["partition"].pop(), "no cluster for state"),
    (lambda p: p["partition"].append([0]), "in two clusters"),
    (lambda p: p["partition"].append([]), "empty cluster"),
    (lambda p: p["partition"][0].append(42), "not in the graph"),
])
def test_edited_contents_are_named(tmp_path, edit, problem):
    path, document = saved(tmp_path)
    payload = document["payload"]
    edit(payload)
    rewrite(path, document, payload)
    with pytest.raises(StateFileError, match=problem):
        ox.OGAHC.load(path)


@pytest.mark.parametrize("text", [
    "[" * 100000 + "]" * 100000,
    '{"format": "ogahc", "sha256": "x", "payload": ' + "[" * 100000 + "]" * 100000 + "}",
    '{"format": "ogahc", "sha256": "x", "payload": {"n": NaN}}',
    '{"format": "ogahc", "sha256": "x", "payload": {"n": Infinity}}',
    '{"n": ' + "9" * 5000 + "}",
    "\xff\xfe",
])
def test_hostile_state_files_are_state_file_errors(tmp_path, text):
    path = tmp_path / "s.json"
    path.write_bytes(text.encode("utf-8", "surrogateescape") if text != "\xff\xfe"
                     else b"\xff\xfe")
    with pytest.raises(StateFileError):
        ox.OGAHC.load(path)


def test_special_and_huge_files_are_state_file_errors(tmp_path, monkeypatch):
    if os.path.exists("/dev/zero"):
        with pytest.raises(StateFileError, match="not a regular file"):
            ox.OGAHC.load("/dev/zero")
    path, _ = saved(tmp_path)
    monkeypatch.setattr(atomic, "MAX_STATE_BYTES", 100)
    with pytest.raises(StateFileError, match="more than"):
        ox.OGAHC.load(path)


def test_deeply_nested_tuple_state_is_a_state_file_error():
    value = {"tuple": [1]}
    for _ in range(5000):
        value = {"tuple": [value]}
    with pytest.raises(StateFileError, match="nested too deeply"):
        persistence.decode_value(value)


def test_save_keeps_a_read_only_file(tmp_path):
    path, _ = saved(tmp_path)
    before = path.read_bytes()
    path.chmod(0o444)
    c = ox.OGAHC(every=None)
    c.observe(0, 1, 1)
    c.update()
    with pytest.raises(PermissionError, match="read-only"):
        c.save(path)
    assert path.read_bytes() == before


def test_save_respects_the_umask(tmp_path):
    old = os.umask(0o077)
    try:
        path, _ = saved(tmp_path)
    finally:
        os.umask(old)
    assert stat.S_IMODE(path.stat().st_mode) == 0o600
    path.chmod(0o640)
    c = ox.OGAHC(every=None)
    c.save(path)  # replacing keeps the file's mode
    assert stat.S_IMODE(path.stat().st_mode) == 0o640


@pytest.mark.parametrize("state", [float("inf"), float("-inf"), (1, float("-inf"))])
def test_save_refuses_non_finite_states_by_name(tmp_path, state):
    c = ox.OGAHC(every=None)
    c.observe(state, 0, 1)  # NaN is refused here already (tests/test_nan_states.py)
    with pytest.raises(ValueError, match="cannot save state") as info:
        c.save(tmp_path / "s.json")
    assert f"cannot save state {state!r}:" in str(info.value)
    assert not (tmp_path / "s.json").exists()


# -- 11. the command line's words ----------------------------------------------------------------

def test_cli_messages_name_options(tmp_path, capsys):
    (tmp_path / "log.xyz").write_text("x")
    log = tmp_path / "t.csv"
    log.write_text("state,action,next_state\n0,0,1\n")
    for argv, words in (
        (["analyse", str(tmp_path / "log.xyz"), "--out", str(tmp_path / "o")], "--format"),
        (["analyse", str(log), "--episode", "e", "--next-state", "n", "--out",
          str(tmp_path / "o")], "--next-state"),
        (["analyse", str(log), "--state", "a", "b", "--out", str(tmp_path / "o")],
         "--next-state"),
    ):
        code, _, err = run_cli(argv, capsys)
        assert code == 2 and words in err and err.count("\n") == 1, err
        assert "format=" not in err and "next_state must" not in err


def test_api_messages_name_parameters(tmp_path):
    (tmp_path / "log.xyz").write_text("x")
    with pytest.raises(ParameterError, match="format="):
        read_transitions(tmp_path / "log.xyz")


@pytest.mark.parametrize("value", ["-inf", "-1e-3", "-0.5"])
def test_negative_psi_is_an_argument(tmp_path, capsys, value):
    code, out, err = run_cli(["demo", "--no-plot", "--psi", value, "--out",
                              str(tmp_path / "d")], capsys)
    assert code == 0, err
    summary = json.loads((tmp_path / "d" / "summary.json").read_text())
    assert float(summary["parameters"]["psi"]) == float(value)


# -- 12. sampled betweenness is reproducible --------------------------------------------------

def test_sampled_betweenness_has_a_default_seed_and_says_so(monkeypatch):
    # The documented defaults; the run below scales them down (the same code path, on a
    # 144-state graph instead of 2,116 states, where 500 sampled sources take minutes).
    assert (EXACT_BETWEENNESS_LIMIT, SAMPLED_BETWEENNESS_K, DEFAULT_BETWEENNESS_SEED) == (2000, 500, 0)
    monkeypatch.setattr(pipeline_module, "EXACT_BETWEENNESS_LIMIT", 100)
    monkeypatch.setattr(pipeline_module, "SAMPLED_BETWEENNESS_K", 50)
    side = 12  # 144 states: above the (scaled) exact limit
    rng = np.random.default_rng(0)
    moves = [(1, 0), (-1, 0), (0, 1), (0, -1)]
    rows, (x, y) = [], (0, 0)
    for a in rng.integers(0, 4, 6000).tolist():
        u, v = min(max(x + moves[a][0], 0), side - 1), min(max(y + moves[a][1], 0), side - 1)
        rows.append((x * side + y, a, u * side + v))
        x, y = u, v
    G = ox.transition_graph(rows)
    assert G.number_of_nodes() > 100
    runs = [analyse_transitions(G, betweenness_k=None, n_clusters=4) for _ in range(2)]
    assert [m.state for m in runs[0].betweenness] == [m.state for m in runs[1].betweenness]
    p = runs[0].parameters
    assert p["seed"] == 0 and p["betweenness_k"] == 50
    assert p["betweenness"].startswith("sampled from 50 of") and "seed 0" in p["betweenness"]
    assert any("seed 0" in n for n in runs[0].notes)
    other = analyse_transitions(G, seed=7, n_clusters=4).parameters
    assert other["seed"] == 7 and "seed 7" in other["betweenness"]
    exact = analyse_transitions(MOVES).parameters
    assert exact["betweenness"] == "exact" and exact["seed"] is None


def test_experiment_outputs_are_replaced_all_or_none(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ogahc_nx.experiments.runner import write_experiment_outputs as write_experiment

    out = tmp_path / "exp"
    write_experiment(out, "run", {"a": 1}, tables=[("t.csv", [{"x": 1}])])
    before = contents(out)
    fig = plt.figure()

    def broken(*args, **kwargs):
        raise RuntimeError("cannot draw")

    fig.savefig = broken
    with pytest.raises(RuntimeError, match="cannot draw"):
        write_experiment(out, "run", {"a": 2}, tables=[("t.csv", [{"x": 2}])],
                         figures=[("f.png", fig)])
    assert contents(out) == before
    summary = write_experiment(out, "run", {"a": 3}, tables=[("t.csv", [{"x": 3}])])
    assert summary["outputs"] == [str(out / "t.csv"), str(out / "run.json")]
    assert sorted(os.listdir(out)) == ["run.json", "t.csv"]
