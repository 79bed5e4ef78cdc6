"""Tests of ogahc_nx.io: CSV and TSV files, with and without pyarrow."""
import sys

import pytest

from ogahc_nx.io import (
    TransitionFileError,
    read_transitions,
)
from ogahc_nx.sample_graph import transition_graph

from io_files import (  # noqa: F401 (csv_reader is a fixture)
    assert_same_graph,
    csv_reader,
    triple_counts,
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


HEADER_LINE = "state,action,next_state\n"


@pytest.mark.parametrize("before", [3, 998, 999, 1000, 2000])
@pytest.mark.parametrize("chunk_size", [1, 7, 1 << 18])
def test_a_row_repeating_the_header_is_refused_with_its_line(tmp_path, csv_reader, before,
                                                              chunk_size):
    # Two files concatenated: within the first 1,000 rows the columns became strings and
    # "state" a state; after them, a type error that did not say why.
    path = tmp_path / "cat.csv"
    path.write_text(HEADER_LINE + "1,0,2\n" * before + HEADER_LINE + "2,0,3\n" * 5)
    with pytest.raises(TransitionFileError, match=rf"cat.csv, line {before + 2}: this row "
                       "repeats the header"):
        read_transitions(path, chunk_size=chunk_size)


@pytest.mark.parametrize("header, repeat", [
    ("state,action,next_state", "\ufeffstate,action,next_state"),  # a second file's BOM
    ("state,action,next_state", '"state","action","next_state"'),  # quoted
    ("x,state,action,next_state", "y,state,action,next_state"),  # columns not read
])
def test_repeated_headers_with_a_bom_quotes_or_other_columns(tmp_path, csv_reader, header,
                                                             repeat):
    path = tmp_path / "cat.tsv"
    first = "a,1,0,2" if header.startswith("x") else "1,0,2"
    text = "\n".join([header, first, repeat, first]) + "\n"
    path.write_text(text.replace(",", "\t"), encoding="utf-8")
    with pytest.raises(TransitionFileError, match="line 3: this row repeats the header"):
        read_transitions(path)


def test_a_state_named_like_its_column_is_not_a_header(tmp_path, csv_reader):
    path = tmp_path / "t.csv"
    path.write_text(HEADER_LINE + "state,0,next\nnext,0,state\n")
    assert triple_counts(read_transitions(path)) == {("state", 0, "next"): 1,
                                                   ("next", 0, "state"): 1}


@pytest.mark.parametrize("chunk_size", [1, 1 << 18])
def test_a_header_over_64_kib_is_read_whole(tmp_path, csv_reader, chunk_size):
    path = tmp_path / "wide.csv"
    path.write_text("x" * 150_000 + ",state,action,next_state\n1,5,0,6\n")
    assert triple_counts(read_transitions(path, chunk_size=chunk_size)) == {(5, 0, 6): 1}


def test_a_header_with_a_unicode_line_separator_is_one_line(tmp_path, csv_reader):
    path = tmp_path / "t.csv"
    path.write_text("a\u2028b,state,action,next_state\n1,5,0,6\n", encoding="utf-8")
    assert triple_counts(read_transitions(path)) == {(5, 0, 6): 1}


def test_messages_quoting_long_file_content_are_cut(tmp_path, csv_reader):
    wide = tmp_path / "wide.csv"
    wide.write_text(",".join(f"c{i}" + "x" * 5000 for i in range(30)) + "\n1\n")
    long_value = tmp_path / "long.csv"
    long_value.write_text(HEADER_LINE + "1,0,2\n" * 1000 + "y" * 100_000 + ",0,1\n")
    for path, match in ((wide, "no column 'state'"), (long_value, "line 1002")):
        with pytest.raises(TransitionFileError, match=match) as info:
            read_transitions(path)
        assert len(str(info.value)) < 3000, str(info.value)[:300]
