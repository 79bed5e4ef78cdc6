"""ogahc-nx analyse --terminated COL --truncated COL: terminal states from a log's flag columns."""
import json

import numpy as np
import pytest

from cli_helpers import read_csv, run_cli, two_rooms
from io_files import write_csv, write_jsonl


def rooms_log(seed=0, n=6000, side=5):
    """A random walk over two rooms; entering cell (0, 0) or (4, 10) ends an episode.

    (0, 0) terminates; (4, 10) is only ever cut off by a time limit (truncated).
    """
    cells = sorted(two_rooms(side))
    rng = np.random.default_rng(seed)
    moves = [(0, 1), (1, 0), (0, -1), (-1, 0)]
    rows, s = [], (2, 2)
    for _ in range(n):
        a = int(rng.integers(0, 4))
        t = (s[0] + moves[a][0], s[1] + moves[a][1])
        if t not in cells:
            t = s
        term, trunc = t == (0, 0), t == (4, 10)
        rows.append((*s, a, *t, "true" if term or trunc else "false", "true" if trunc else "false"))
        s = (2, 2) if term or trunc else t
    return rows


HEADER = ["x", "y", "action", "nx", "ny", "terminated", "truncated"]
COLUMNS = ["--state", "x", "y", "--next-state", "nx", "ny"]


@pytest.mark.parametrize("write, ext", [(write_csv, "csv"), (write_jsonl, "jsonl")])
def test_terminated_and_not_truncated_is_terminal(tmp_path, capsys, write, ext):
    rows = rooms_log()
    assert any(r[-1] == "true" for r in rows) and any(r[-2] == "true" and r[-1] == "false" for r in rows)
    path = write(tmp_path / f"log.{ext}", HEADER, rows)
    code, out, err = run_cli(["analyse", str(path), *COLUMNS, "--terminated", "terminated",
                              "--truncated", "truncated", "--n-clusters", "2",
                              "--out", str(tmp_path / "flags"), "--no-plot"], capsys)
    assert code == 0, err
    assert "terminal     1 terminal state" in out
    # the same run with the terminal state given by hand
    code, _, err = run_cli(["analyse", str(path), *COLUMNS, "--terminal-states", "[0, 0]",
                            "--n-clusters", "2", "--out", str(tmp_path / "hand"), "--no-plot"], capsys)
    assert code == 0, err
    a, b = (json.loads((tmp_path / d / "summary.json").read_text()) for d in ("flags", "hand"))
    assert a["counts"] == b["counts"] and a["counts"]["terminal_states"] == 1
    assert (a["source"]["terminated"], a["source"]["truncated"]) == ("terminated", "truncated")
    assert read_csv(tmp_path / "flags" / "partition.csv") == read_csv(tmp_path / "hand" / "partition.csv")
    # without --truncated the time limit's state is terminal too
    code, out, err = run_cli(["analyse", str(path), *COLUMNS, "--terminated", "terminated",
                              "--out", str(tmp_path / "both"), "--no-plot"], capsys)
    assert code == 0, err
    assert "terminal     2 terminal states" in out


def test_episode_rows(tmp_path, capsys):
    rows = []
    for ep in range(40):
        walk = [0, 1, 2, 3, 4, 5] if ep % 2 else [9, 8, 7, 6, 5]
        for t, s in enumerate(walk):
            last = t == len(walk) - 1
            rows.append((ep, s, None if last else 0, "1" if t == len(walk) - 2 else "0"))
    path = write_csv(tmp_path / "ep.csv", ["episode", "state", "action", "done"], rows)
    code, out, err = run_cli(["analyse", str(path), "--episode", "episode", "--terminated", "done",
                              "--out", str(tmp_path / "out"), "--no-plot"], capsys)
    assert code == 0, err
    assert "terminal     1 terminal state" in out


@pytest.mark.parametrize("value, shown", [("maybe", "'maybe'"), ("2", "'2'")])
def test_a_non_boolean_terminated_column_is_one_line_naming_the_line(tmp_path, capsys, value, shown):
    rows = rooms_log(n=50)
    rows[9] = rows[9][:-2] + (value, "false")
    path = write_csv(tmp_path / "log.csv", HEADER, rows)
    code, _, err = run_cli(["analyse", str(path), *COLUMNS, "--terminated", "terminated",
                            "--out", str(tmp_path / "out"), "--no-plot"], capsys)
    assert code == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    assert f"log.csv, line 11, column 'terminated': {shown} is not a flag" in err


@pytest.mark.parametrize("argv, message", [
    (["--truncated", "truncated"], "--truncated needs --terminated"),
    (["--terminated", "terminated", "--terminal-states", "[0, 0]"],
     "give --terminated or --terminal-states, not both"),
    (["--terminated", "no_such"], "has no column 'no_such'"),
])
def test_option_errors(tmp_path, capsys, argv, message):
    path = write_csv(tmp_path / "log.csv", HEADER, rooms_log(n=50))
    code, _, err = run_cli(["analyse", str(path), *COLUMNS, *argv, "--out", str(tmp_path / "o"),
                            "--no-plot"], capsys)
    assert code == 2 and message in err and err.count("\n") == 1


def test_terminated_is_for_log_files(tmp_path, capsys):
    pytest.importorskip("gymnasium")
    code, _, err = run_cli(["analyse", "--env", "FrozenLake-v1", "--terminated", "t",
                            "--out", str(tmp_path / "o")], capsys)
    assert code == 2 and "--terminated is for log files" in err
