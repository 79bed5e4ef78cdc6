"""--state-fn MODULE:FUNC: a state function from a module on the path; its failures are one line, exit 2."""
import json
import os
import subprocess
import sys
import textwrap
import uuid

import pytest

import ogahc_nx as ox
from ogahc_nx.observations import load_state_fn

from cli_helpers import read_csv, run_cli
from io_files import write_csv

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

MODULE = """
def room(obs):
    x, y = obs
    return int(x >= 5)

def row(obs):
    return obs[0]

def fails(obs):
    if obs[0] == 3:
        raise KeyError("no room for x=3")
    return obs[0]

def unhashable(obs):
    return [obs]

not_a_function = 3
"""


@pytest.fixture
def module(tmp_path, monkeypatch):
    """A fresh module of state functions under tmp_path, on sys.path; its name."""
    name = f"states_{uuid.uuid4().hex[:8]}"
    (tmp_path / f"{name}.py").write_text(textwrap.dedent(MODULE))
    monkeypatch.syspath_prepend(str(tmp_path))
    yield name
    sys.modules.pop(name, None)


def grid_log(path):
    rows = []
    for x in range(10):
        for y in range(3):
            if x < 9:
                rows.append((x, y, 0, x + 1, y))
                rows.append((x + 1, y, 1, x, y))
            if y < 2:
                rows.append((x, y, 2, x, y + 1))
    return write_csv(path, ["x", "y", "action", "nx", "ny"], rows), rows


ARGS = ["--state", "x", "y", "--next-state", "nx", "ny"]


def test_cli_state_fn_makes_the_states(tmp_path, capsys, module):
    path, rows = grid_log(tmp_path / "grid.csv")
    code, out, err = run_cli(["analyse", str(path), *ARGS, "--state-fn", f"{module}:row",
                              "--n-clusters", "2", "--out", str(tmp_path / "out"), "--no-plot"], capsys)
    assert code == 0, err
    assert f"state function {module}:row" in out
    partition = read_csv(tmp_path / "out" / "partition.csv")
    assert sorted(int(r["state"]) for r in partition) == list(range(10))
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["abstraction"]["state_fn"] == f"{module}:row"
    # self-loops (moves along y stay in the same x) are kept, as without a state function
    assert summary["counts"]["transitions"] == len(rows)


def test_api_the_same_function_gives_the_same_graph(tmp_path, module):
    path, rows = grid_log(tmp_path / "grid.csv")
    f = load_state_fn(f"{module}:room")
    G = ox.from_arrays([r[:2] for r in rows], [r[2] for r in rows], [r[3:] for r in rows], state_fn=f)
    assert set(G) == {0, 1} and G.edges[0, 1]["action_counts"] == {0: 3}


@pytest.mark.parametrize("func, message", [
    ("fails", "grid.csv, line 18: --state-fn {m}:fails raised KeyError on the observation (3, 0): 'no room for x=3'"),
    ("unhashable", "--state-fn {m}:unhashable returned [(0, 0)] for the observation (0, 0): a state must be hashable"),
    ("not_a_function", "--state-fn {m}:not_a_function: not_a_function is not callable"),
    ("missing", "--state-fn {m}:missing: {m} has no attribute 'missing'"),
])
def test_cli_a_failing_function_is_one_line_and_exit_2(tmp_path, capsys, module, func, message):
    path, _ = grid_log(tmp_path / "grid.csv")
    code, _, err = run_cli(["analyse", str(path), *ARGS, "--state-fn", f"{module}:{func}",
                            "--out", str(tmp_path / "out"), "--no-plot"], capsys)
    assert code == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    assert message.format(m=module) in err


@pytest.mark.parametrize("spec, message", [
    ("no_such_module_xyz:f", "--state-fn no_such_module_xyz:f: cannot import no_such_module_xyz "
                             "(ModuleNotFoundError"),
    ("nocolon", "--state-fn must be MODULE:FUNCTION"),
])
def test_cli_an_unimportable_function_fails_before_reading(tmp_path, capsys, spec, message):
    code, _, err = run_cli(["analyse", str(tmp_path / "not-read.csv"), "--state-fn", spec,
                            "--out", str(tmp_path / "out")], capsys)
    assert code == 2 and message in err and err.count("\n") == 1


def test_a_module_that_raises_on_import(tmp_path, monkeypatch, capsys):
    name = f"broken_{uuid.uuid4().hex[:8]}"
    (tmp_path / f"{name}.py").write_text("raise RuntimeError('half-written module')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    code, _, err = run_cli(["analyse", str(tmp_path / "x.csv"), "--state-fn", f"{name}:f",
                            "--out", str(tmp_path / "out")], capsys)
    assert code == 2
    assert f"cannot import {name} (RuntimeError: half-written module)" in err


def test_the_installed_command_imports_from_pythonpath_and_the_current_directory(tmp_path):
    """A real process: sys.path[0] is not the current directory there."""
    path, _ = grid_log(tmp_path / "grid.csv")
    lib = tmp_path / "lib"
    lib.mkdir()
    (lib / "onpath.py").write_text(textwrap.dedent(MODULE))
    (tmp_path / "incwd.py").write_text(textwrap.dedent(MODULE))
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([ROOT, str(lib)])}
    script = "import sys; from ogahc_nx.cli import main; sys.exit(main())"
    for spec in ("onpath:fails", "incwd:fails"):
        proc = subprocess.run([sys.executable, "-c", script, "analyse", "grid.csv", *ARGS,
                               "--state-fn", spec, "--out", "out", "--no-plot"],
                              cwd=tmp_path, env=env, capture_output=True, text=True)
        assert proc.returncode == 2, proc.stderr
        assert proc.stderr.count("\n") == 1 and "raised KeyError" in proc.stderr
