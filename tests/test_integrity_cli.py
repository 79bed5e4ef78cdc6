"""Hostile-input cases of ``ogahc-nx analyse`` options: each one line and exit 2, or a note.

Regression tests of the second integrity round (options, columns, defaults, messages).
"""
import json

import pytest

from ogahc_nx.analysis import demo_log_path

from cli_helpers import read_csv, run_cli

DEMO = [demo_log_path(), "--state", "x", "y", "--next-state", "next_x", "next_y"]


def one_line_error(code, err, *needles):
    assert code == 2, err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    for needle in needles:
        assert needle in err, err


# -- the M criterion's own default psi -----------------------------------------------------


def test_criterion_m_merges_with_its_default_psi(tmp_path, capsys):
    # offline the default stop is psi auto for both criteria; online M has its own psi
    for extra, psi in (([], "auto"), (["--online-every", "5000"], 50.0)):
        out = tmp_path / f"m{len(extra)}"
        code, stdout, err = run_cli(["analyse", *DEMO, "--criterion", "m", "--no-plot",
                                     "--betweenness-k", "0", "--out", str(out), *extra], capsys)
        assert code == 0, err
        summary = json.loads((out / "summary.json").read_text())
        assert summary["parameters"]["psi"] == psi
        assert 1 < summary["counts"]["clusters"] < summary["counts"]["states"]
        assert f"psi {psi:g}" in stdout if psi != "auto" else "psi auto" in stdout


# -- --env-kwargs, --seed and --reset-seed are checked before the environment is made -------


def test_python_false_is_false(tmp_path, capsys):
    pytest.importorskip("gymnasium")
    out = tmp_path / "lake"
    code, _, err = run_cli(["analyse", "--env", "FrozenLake-v1", "--steps", "400", "--seed", "0",
                            "--env-kwargs", "is_slippery=False", "--no-plot",
                            "--betweenness-k", "0", "--out", str(out)], capsys)
    assert code == 0, err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["source"]["env_kwargs"] == {"is_slippery": False}
    # Not slippery: every (state, action) has one successor.
    from ogahc_nx.analysis import record_environment

    T, _ = record_environment("FrozenLake-v1", 400, seed=0, env_kwargs={"is_slippery": False})
    successors = {}
    for s, a, t in T:
        successors.setdefault((s, a), set()).add(t)
    assert all(len(v) == 1 for v in successors.values())


@pytest.mark.parametrize("argv, needles", [
    (["--env-kwargs", "is_slippery=no"], ["--env-kwargs is_slippery must be true or false",
                                          "default of FrozenLake-v1 is True", "'no'"]),
    (["--env-kwargs", "is_slippery=1"], ["is_slippery must be true or false"]),
    (["--env-kwargs", 'desc=["SF","FG"'], ["--env-kwargs desc:", "is not valid JSON"]),
    (["--env-kwargs", "desc={'a': 1}"], ["is not valid JSON"]),
    (["--env-kwargs", "max_episode_steps=0"], ["max_episode_steps must be a positive int"]),
    (["--env-kwargs", "max_episode_steps=ten"], ["max_episode_steps must be a positive int"]),
    (["--env-kwargs", "success_rate=high"], ["success_rate must be a number"]),
    (["--reset-seed", "-1"], ["--reset-seed must be an int >= 0"]),
    (["--seed", "-1"], ["--seed must be an int >= 0"]),
])
def test_bad_environment_options_are_one_line(tmp_path, capsys, argv, needles):
    pytest.importorskip("gymnasium")
    code, _, err = run_cli(["analyse", "--env", "FrozenLake-v1", "--steps", "50", *argv,
                            "--no-plot", "--out", str(tmp_path / "o")], capsys)
    one_line_error(code, err, *needles)
    assert not (tmp_path / "o").exists()


def test_python_none_and_true_are_constants():
    from ogahc_nx.commands.analyse import parse_env_kwargs

    assert parse_env_kwargs(["a=None", "b=True", "c=null", "d='x'", "e=\"x\""]) == {
        "a": None, "b": True, "c": None, "d": "'x'", "e": "x"}


# -- --terminal-states ---------------------------------------------------------------------


@pytest.fixture
def triangle(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text("state,action,next_state\n0,0,1\n1,0,2\n2,0,0\n")
    return str(path)


@pytest.mark.parametrize("values, needles", [
    (["last", "3"], ["--terminal-states last stands alone"]),
    (["2", "last"], ["--terminal-states last stands alone"]),
    (["5"], ["--terminal-states 5: 5 is no state of the log", "look like 0, 1, 2"]),
    (["7", "1"], ["7 is no state of the log"]),
    (['"1"'], ["'1' is no state of the log"]),
    (["[0, 1]"], ["(0, 1) is no state of the log"]),
])
def test_terminal_states_that_match_no_state_are_refused(tmp_path, capsys, triangle, values,
                                                         needles):
    code, _, err = run_cli(["analyse", triangle, "--terminal-states", *values, "--no-plot",
                            "--out", str(tmp_path / "o")], capsys)
    one_line_error(code, err, *needles)


def test_terminal_states_that_match_are_used(tmp_path, capsys, triangle):
    out = tmp_path / "o"
    code, _, err = run_cli(["analyse", triangle, "--terminal-states", "2", "--no-plot",
                            "--out", str(out)], capsys)
    assert code == 0, err
    assert json.loads((out / "summary.json").read_text())["counts"]["terminal_states"] == 1


def test_n_clusters_with_separate_terminal_states_says_why(tmp_path, capsys):
    pytest.importorskip("gymnasium")
    out = tmp_path / "lake"
    code, stdout, err = run_cli(["analyse", "--env", "FrozenLake-v1", "--steps", "5000",
                                 "--seed", "0", "--n-clusters", "3", "--terminal", "separate",
                                 "--betweenness-k", "0", "--no-plot", "--out", str(out)], capsys)
    assert code == 0, err
    summary = json.loads((out / "summary.json").read_text())
    n = summary["counts"]["clusters"]
    assert n > 3
    note = f"{n} clusters, not --n-clusters 3: --n-clusters counts the clusters of the " \
           f"non-terminal states (3); --terminal separate adds the {n - 3} terminal states"
    assert any(x.startswith(note) for x in summary["notes"])
    assert note in stdout


# -- duplicate and colliding column names --------------------------------------------------


def test_a_repeated_state_column_is_refused(tmp_path, capsys):
    path = tmp_path / "d.csv"
    path.write_text("state,action,next_state,state\n0,0,1,5\n1,0,2,6\n")
    code, _, err = run_cli(["analyse", str(path), "--no-plot", "--out", str(tmp_path / "o")],
                           capsys)
    one_line_error(code, err, "has the column 'state' 2 times")


@pytest.mark.parametrize("names", [["cluster"], ["rank", "score"], ["cluster", "state_cluster"],
                                   ["row", "col"]])
def test_state_columns_named_like_output_columns_get_distinct_headers(tmp_path, capsys, names):
    nexts = [f"next_{n}" for n in names]
    path = tmp_path / "d.csv"
    rows = [[0, 0, 1, 1], [1, 0, 2, 2], [2, 0, 0, 0]]
    width = len(names)
    lines = [",".join(names + ["action"] + nexts)]
    for s, a, t, _ in rows:
        lines.append(",".join([str(s)] * width + [str(a)] + [str(t)] * width))
    path.write_text("\n".join(lines) + "\n")
    out = tmp_path / "o"
    code, _, err = run_cli(["analyse", str(path), "--state", *names, "--next-state", *nexts,
                            "--no-plot", "--out", str(out)], capsys)
    assert code == 0, err
    for table in ("partition.csv", "bottlenecks.csv", "betweenness.csv"):
        header = (out / table).read_text().splitlines()[0].split(",")
        assert len(header) == len(set(header)), (table, header)
    rows = read_csv(out / "partition.csv")
    assert {r["cluster"] for r in rows} <= {"0", "1", "2"}


# -- messages: paths and names are not rewritten, control characters are escaped ----------


def test_error_texts_keep_paths_and_column_names(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "online_every").mkdir()
    (tmp_path / "online_every" / "next_state.csv").write_text("state,action,next_state\n0,0,\n")
    (tmp_path / "next_state").write_text("state,action,next_state\n0,0,\n")
    code, _, err = run_cli(["analyse", "online_every/next_state.csv", "--no-plot", "--out", "o"],
                           capsys)
    one_line_error(code, err, "error: online_every/next_state.csv, line 2, column 'next_state'")
    code, _, err = run_cli(["analyse", "next_state", "--format", "csv", "--no-plot",
                            "--out", "o"], capsys)
    one_line_error(code, err, "error: next_state, line 2, column 'next_state'")


@pytest.mark.parametrize("message", [
    "online_every/next_state.csv: bad",
    "C:\\data\\next_state.csv: bad",
    "log_next_state.tsv, line 2: next_state is empty",
    "column 'online_every' of next_state",
    "Gymnasium's seeds: next_state and 'online_every'",
])
def test_cli_message_rewrites_only_the_parameters_an_error_names(message):
    from ogahc_nx.cli import cli_message
    from ogahc_nx.errors import ParameterError, StateFileError

    names = {"next_state": "--next-state", "online_every": "--online-every"}
    assert cli_message(StateFileError(message), names) == message  # no parameter: as it is
    assert cli_message(ParameterError(message), names) == message
    err = ParameterError("{next_state} is empty in " + message, "next_state")
    assert cli_message(err, names) == "--next-state is empty in " + message


def test_escape_codes_in_states_do_not_reach_the_terminal(tmp_path, capsys):
    path = tmp_path / "esc.csv"
    path.write_text('state,action,next_state\n"red\x1b[31m",0,"b\u202e"\n"b\u202e",0,"red\x1b[31m"\n')
    code, stdout, err = run_cli(["analyse", str(path), "--no-plot", "--out",
                                 str(tmp_path / "o")], capsys)
    assert code == 0, err
    assert "\x1b" not in stdout and "\u202e" not in stdout
    assert "red\\x1b[31m" in stdout and "b\\u202e" in stdout
    # the files keep the states as they are
    assert "red\x1b[31m" in (tmp_path / "o" / "partition.csv").read_text()


def test_an_error_naming_a_state_with_control_characters_is_one_line(tmp_path, capsys):
    path = tmp_path / "t.csv"
    path.write_text("state,action,next_state\n0,0,1\n1,0,0\n")
    code, _, err = run_cli(["analyse", str(path), "--terminal-states", '"a\\nb\\u001b[2J"',
                            "--no-plot", "--out", str(tmp_path / "o")], capsys)
    one_line_error(code, err, "'a\\nb\\x1b[2J' is no state")
    assert "\x1b" not in err


# -- abstractions: the real reason -----------------------------------------------------------


def test_an_abstraction_that_leaves_only_self_loops_says_so(tmp_path, capsys):
    pytest.importorskip("gymnasium")
    code, _, err = run_cli(["analyse", "--env", "MountainCar-v0", "--steps", "300", "--kmeans",
                            "1", "--no-plot", "--out", str(tmp_path / "o")], capsys)
    one_line_error(code, err, "all 300 recorded transitions stay in their abstract state",
                   "(k-means, 1 centre) is too coarse", "--self-loops 'keep'")
    path = tmp_path / "f.csv"
    path.write_text("state,action,next_state\n0.1,0,0.2\n0.2,0,0.1\n")
    code, _, err = run_cli(["analyse", str(path), "--cell-size", "5", "--no-plot",
                            "--out", str(tmp_path / "o")], capsys)
    one_line_error(code, err, "all 2 read transitions stay in their abstract state")


def test_action_abstraction_errors_speak_of_actions(tmp_path, capsys):
    pytest.importorskip("gymnasium")
    code, _, err = run_cli(["analyse", "--env", "MountainCarContinuous-v0", "--steps", "50",
                            "--cell-size", "0.1", "0.01", "--action-abstraction", "grid",
                            "--action-cell-size", "0.1", "0.2", "--no-plot",
                            "--out", str(tmp_path / "o")], capsys)
    one_line_error(code, err, "--action-cell-size has 2 components but the actions have 1")
    path = tmp_path / "a.csv"
    path.write_text("state,action,next_state\n0,x,1\n1,y,0\n")
    code, _, err = run_cli(["analyse", str(path), "--action-abstraction", "sign", "--no-plot",
                            "--out", str(tmp_path / "o")], capsys)
    one_line_error(code, err, "needs a numeric action vector, got 'x'")
    assert "observation" not in err
