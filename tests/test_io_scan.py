"""read_terminal_states: terminated/truncated columns of a file, against the rows themselves."""
import numpy as np
import pytest

import ogahc_nx as ox
from ogahc_nx.io import read_terminal_states
from ogahc_nx.io.scan import state_line

from io_files import WRITERS

HEADER = ["state", "action", "next_state", "terminated", "truncated"]


def flagged_rows(n, seed):
    rng = np.random.default_rng(seed)
    rows = []
    for _ in range(n):
        s = int(rng.integers(0, 30))
        term = bool(rng.random() < 0.2)
        rows.append((s, int(rng.integers(0, 3)), (s + 1) % 30, term, term and bool(rng.random() < 0.4)))
    return rows


def reference(rows):
    return {t for _, _, t, term, trunc in rows if term and not trunc}


@pytest.mark.parametrize("fmt", ["csv", "jsonl", "parquet", "npz"])
@pytest.mark.parametrize("chunk_size", [7, 1 << 18])
def test_terminal_states_of_each_format(tmp_path, fmt, chunk_size):
    if fmt == "parquet":
        pytest.importorskip("pyarrow")
    rows = flagged_rows(300, seed=1)
    if fmt == "csv":  # text flags, several spellings
        spell = {True: ["true", "True", "1", "yes"], False: ["false", "FALSE", "0", "no"]}
        written = [(s, a, t, spell[x][i % 4], spell[y][(i + 1) % 4])
                   for i, (s, a, t, x, y) in enumerate(rows)]
    else:
        written = rows
    path = WRITERS[fmt](tmp_path / f"log.{fmt}", HEADER, written)
    got = read_terminal_states(path, terminated="terminated", truncated="truncated",
                               chunk_size=chunk_size)
    truncated_only = {t for _, _, t, x, y in rows if x and y} - reference(rows)
    assert truncated_only, "some states should be reached only by truncated rows"
    assert got == reference(rows)
    assert read_terminal_states(path, terminated="terminated", chunk_size=chunk_size) == {
        t for _, _, t, x, _ in rows if x}


def test_numbers_0_and_1_and_tuple_states(tmp_path):
    rows = [(0, 0, 0, 1, 1, 0), (1, 1, 0, 2, 1, 1), (2, 2, 0, 3, 3, 0)]
    path = WRITERS["csv"](tmp_path / "log.csv", ["x", "y", "action", "nx", "ny", "done"], rows)
    got = read_terminal_states(path, terminated="done", state=["x", "y"], next_state=["nx", "ny"])
    assert got == {(2, 1)}
    G = ox.read_transitions(path, state=["x", "y"], next_state=["nx", "ny"])
    assert got <= set(G)


@pytest.mark.parametrize("chunk_size", [1, 2, 3, 100])
def test_episode_rows_take_the_next_row_of_the_episode(tmp_path, chunk_size):
    # episode 0: 5 -> 6 -> 7, terminated at its step 1 (7 is terminal)
    # episode 1: 1 -> 2, truncated; episode 2: 3 -> 4 -> 8 terminated on its last row too
    rows = [(0, 5, 0, "false", "false"), (0, 6, 0, "true", "false"), (0, 7, None, None, None),
            (1, 1, 0, "true", "true"), (1, 2, None, "false", "false"),
            (2, 3, 0, "false", "false"), (2, 4, 1, "true", "false"), (2, 8, None, "true", None)]
    path = WRITERS["csv"](tmp_path / "ep.csv", ["episode", "state", "action", "terminated",
                                                "truncated"], rows)
    got = read_terminal_states(path, terminated="terminated", truncated="truncated",
                               episode="episode", chunk_size=chunk_size)
    assert got == {7, 8}


def test_a_missing_flag_inside_an_episode_is_an_error(tmp_path):
    rows = [(0, 5, 0, "false"), (0, 6, 0, None), (0, 7, None, None)]
    path = WRITERS["csv"](tmp_path / "ep.csv", ["episode", "state", "action", "terminated"], rows)
    with pytest.raises(ox.TransitionFileError, match=r"line 3, column 'terminated': missing flag"):
        read_terminal_states(path, terminated="terminated", episode="episode", chunk_size=2)


@pytest.mark.parametrize("fmt, bad, message", [
    ("csv", "maybe", r"log.csv, line 5, column 'terminated': 'maybe' is not a flag"),
    ("csv", 2, r"log.csv, line 5, column 'terminated': 2 is not a flag"),
    ("jsonl", "yes please", r"log.jsonl, line 4, column 'terminated': 'yes please' is not a flag"),
    ("jsonl", 0.5, r"log.jsonl, line 4, column 'terminated': 0.5 is not a flag"),
])
def test_a_flag_that_is_not_boolean_names_its_line(tmp_path, fmt, bad, message):
    base = "false" if isinstance(bad, str) else 0  # one type in the column (JSON Lines)
    rows = [(i, 0, i + 1, base, 0) for i in range(6)]
    rows[3] = (3, 0, 4, bad, 0)
    path = WRITERS[fmt](tmp_path / f"log.{fmt}", HEADER, rows)
    with pytest.raises(ox.TransitionFileError, match=message):
        read_terminal_states(path, terminated="terminated")


def test_a_missing_flag_in_transition_rows_is_an_error(tmp_path):
    rows = [(0, 0, 1, "true"), (1, 0, 2, "")]
    path = WRITERS["csv"](tmp_path / "log.csv", HEADER[:4], rows)
    with pytest.raises(ox.TransitionFileError, match="line 3, column 'terminated': missing"):
        read_terminal_states(path, terminated="terminated")


def test_state_line_finds_the_first_row(tmp_path):
    rows = [(0, 0, 1), (1, 0, 2), (2, 0, 1), (9, 0, 0)]
    path = WRITERS["csv"](tmp_path / "log.csv", HEADER[:3], rows)
    assert state_line(path, 2) == ("line 3", ["next_state"])
    assert state_line(path, 9) == ("line 5", ["state"])
    assert state_line(path, 42) is None


def test_read_transitions_takes_the_flag_columns(tmp_path):
    path = tmp_path / "log.csv"
    path.write_text("s,a,t,done,cut\n0,0,1,false,false\n1,0,2,true,false\n2,1,0,true,true\n5,0,6,1,0\n")
    columns = dict(state="s", action="a", next_state="t")
    G = ox.read_transitions(path, terminated="done", truncated="cut", **columns)
    assert G.graph["terminal_states"] == {2, 6} == ox.read_terminal_states(
        path, terminated="done", truncated="cut", **columns)
    assert ox.read_transitions(path, terminated="done", **columns).graph["terminal_states"] == {0, 2, 6}
    assert "terminal_states" not in ox.read_transitions(path, **columns).graph
    with pytest.raises(ox.ParameterError, match="truncated= needs terminated="):
        ox.read_transitions(path, truncated="cut", **columns)
