"""Tests of ogahc_nx.io: CSV and TSV files, with and without pyarrow."""
import sys

import pytest

from ogahc_nx.io import (
    TransitionFileError,
    read_transitions,
)
from ogahc_nx.sample_graph import transition_graph

from io_files import (
    assert_same_graph,
    write_csv,
    WRITERS,
    random_walk,
    HEADER,
)

pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")


def test_tsv_by_extension_and_format_argument(tmp_path):
    rows = random_walk(50, seed=2)
    header = ["state", "action", "next_state"]
    tsv = write_csv(tmp_path / "walk.tsv", header, rows, sep="\t")
    txt = write_csv(tmp_path / "walk.txt", header, rows, sep="\t")
    expected = transition_graph(rows)
    assert_same_graph(read_transitions(tsv), expected)
    assert_same_graph(read_transitions(txt, format="tsv"), expected)
    with pytest.raises(ValueError, match="format"):
        read_transitions(txt)
    with pytest.raises(ValueError, match="format must be one of"):
        read_transitions(txt, format="xlsx")


def test_ragged_csv_row(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text("state,action,next_state\n0,1,1\n1,1,2\n2,1\n3,1,4\n")
    with pytest.raises(TransitionFileError, match=r"t\.csv, line 4: ragged row: 2 fields"):
        read_transitions(path)
    path.write_text("state,action,next_state\n0,1,1\n1,1,2,9\n")
    with pytest.raises(TransitionFileError, match="line 3: ragged row: 4 fields"):
        read_transitions(path)


def test_csv_type_change_in_a_later_block(tmp_path):
    # pyarrow infers column types from the first block; a value of another type further
    # down must be reported with its line.
    rows = [(i % 50, i % 4, (i + 1) % 50) for i in range(30000)] + [(1, "up", 2)]
    path = write_csv(tmp_path / "t.csv", HEADER, rows)
    with pytest.raises(TransitionFileError) as info:
        read_transitions(path, chunk_size=100)
    assert (info.value.location, info.value.column) == ("line 30002", "action")
    assert "'up' is not an integer" in str(info.value)


@pytest.fixture
def no_pyarrow(monkeypatch):
    monkeypatch.setitem(sys.modules, "pyarrow", None)
    monkeypatch.setitem(sys.modules, "pyarrow.csv", None)



@pytest.mark.parametrize("chunk_size", [1, 7, 1 << 20])
def test_csv_without_pyarrow_gives_the_same_graph(tmp_path, no_pyarrow, chunk_size):
    rows = random_walk(500, seed=1)
    path = WRITERS["csv"](tmp_path / "walk.csv", ["state", "action", "next_state"], rows)
    G = read_transitions(path, chunk_size=chunk_size)
    assert_same_graph(G, transition_graph(rows))
    assert all(type(s) is int for s in G)


def test_csv_without_pyarrow_types_and_tuples(tmp_path, no_pyarrow):
    path = tmp_path / "t.csv"
    path.write_text("x,y,action,nx,ny\n0,0,up,0,1\n0,1,down,0,0\n1,1,up,1,2\n")
    G = read_transitions(path, state=["x", "y"], next_state=["nx", "ny"], chunk_size=2)
    assert set(G.graph["actions"]) == {"up", "down"}
    assert ((0, 0), (0, 1)) in G.edges and ((1, 1), (1, 2)) in G.edges
    # A column's type is decided on its first values whatever the chunk size: here floats.
    path.write_text("x,y,action,nx,ny\n0,0,up,0,1\n0,1,down,0,0\n0.5,1,up,1,1\n")
    G = read_transitions(path, state=["x", "y"], next_state=["nx", "ny"], chunk_size=2)
    assert (0.5, 1) in G and all(isinstance(s[0], float) for s in G)
    rows = "".join(f"{i},0,up,{i},1\n" for i in range(1000)) + "0.5,1,up,1,1\n"
    path.write_text("x,y,action,nx,ny\n" + rows)
    with pytest.raises(TransitionFileError, match="line 1002, column 'x'.*must keep one type"):
        read_transitions(path, state=["x", "y"], next_state=["nx", "ny"], chunk_size=2)


def test_csv_without_pyarrow_errors(tmp_path, no_pyarrow):
    path = tmp_path / "t.csv"
    path.write_text("state,action,next_state\n0,1,1\n1,1,2\n2,1\n")
    with pytest.raises(TransitionFileError, match=r"t\.csv, line 4: ragged row: 2 fields"):
        read_transitions(path)
    path.write_text("state,action,next_state\n0,1,1\n1,,2\n")
    with pytest.raises(TransitionFileError) as info:
        read_transitions(path, chunk_size=1)
    assert (info.value.location, info.value.column) == ("line 3", "action")
    path.write_text("state,act,next_state\n0,1,1\n")
    with pytest.raises(TransitionFileError, match="no column 'action'"):
        read_transitions(path)
    path.write_text("")
    with pytest.raises(TransitionFileError, match="empty"):
        read_transitions(path)
    path.write_text("state,action,next_state\n" + "0,1,1\n" * 1000 + "1,up,2\n")
    with pytest.raises(TransitionFileError) as info:
        read_transitions(path, chunk_size=1)
    assert (info.value.location, info.value.column) == ("line 1002", "action")
