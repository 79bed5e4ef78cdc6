"""Tests of ogahc_nx.io: read_transitions and iter_transition_chunks: every format gives the same graph; errors name file, line and column."""
import networkx as nx
import numpy as np
import pytest

from ogahc_nx.io import (
    TransitionFileError,
    iter_transition_chunks,
    read_transitions,
)
from ogahc_nx.sample_graph import transition_graph

from io_files import (
    triple_counts,
    node_counts,
    assert_same_graph,
    write_csv,
    WRITERS,
    random_walk,
    HEADER,
)

pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")


@pytest.mark.parametrize("fmt", ["csv", "jsonl", "parquet", "npz"])
@pytest.mark.parametrize("chunk_size", [1, 7, 1 << 20])
def test_formats_give_the_transition_graph(tmp_path, fmt, chunk_size):
    rows = random_walk(500, seed=1)
    path = WRITERS[fmt](tmp_path / f"walk.{fmt}", ["state", "action", "next_state"], rows)
    G = read_transitions(path, chunk_size=chunk_size)
    assert_same_graph(G, transition_graph(rows))
    assert all(type(s) is int for s in G)
    assert all(type(a) is int for a in G.graph["actions"])


def test_value_types_are_kept(tmp_path):
    rows = [("a", 0.5, "b"), ("b", 1.5, "c"), ("a", 0.5, "b")]
    header = ["state", "action", "next_state"]
    for fmt in ("csv", "jsonl", "parquet", "npz"):
        G = read_transitions(WRITERS[fmt](tmp_path / f"t.{fmt}", header, rows))
        assert triple_counts(G) == {("a", 0.5, "b"): 2, ("b", 1.5, "c"): 1}, fmt
        assert {type(a) for a in G.graph["actions"]} == {float}
        assert {type(s) for s in G} == {str}
    floats = [(0.25, "up", 0.5), (0.5, "down", 0.25)]
    for fmt in ("csv", "jsonl", "parquet", "npz"):
        G = read_transitions(WRITERS[fmt](tmp_path / f"f.{fmt}", header, floats))
        assert triple_counts(G) == {(0.25, "up", 0.5): 1, (0.5, "down", 0.25): 1}, fmt
        assert {type(s) for s in G} == {float}
        assert {type(a) for a in G.graph["actions"]} == {str}


def test_custom_column_names_and_extra_columns(tmp_path):
    rows = [(9, 0, "u", 1, 0.0), (9, 1, "d", 0, 1.0)]
    path = write_csv(tmp_path / "t.csv", ["ignored", "s", "act", "s2", "r"], rows)
    G = read_transitions(path, state="s", action="act", next_state="s2", reward="r")
    assert triple_counts(G) == {(0, "u", 1): 1, (1, "d", 0): 1}


@pytest.mark.parametrize("fmt", ["csv", "jsonl", "parquet"])
def test_multi_column_states_are_tuples(tmp_path, fmt):
    rows = [(0, 0, "E", 1, 0), (1, 0, "S", 1, 1), (0, 0, "E", 1, 0)]
    path = WRITERS[fmt](tmp_path / f"xy.{fmt}", ["x", "y", "action", "nx", "ny"], rows)
    G = read_transitions(path, state=["x", "y"], next_state=["nx", "ny"], chunk_size=2)
    assert triple_counts(G) == {((0, 0), "E", (1, 0)): 2, ((1, 0), "S", (1, 1)): 1}
    with pytest.raises(ValueError, match="next_state must be given as a list of 2"):
        read_transitions(path, state=["x", "y"])
    with pytest.raises(ValueError, match="as many columns"):
        read_transitions(path, state=["x", "y"], next_state=["nx"])


def test_determinism(tmp_path):
    rows = [(f"s{s}", a, f"s{t}") for s, a, t in random_walk(300, seed=3)]
    path = write_csv(tmp_path / "walk.csv", ["state", "action", "next_state"], rows)
    G1, G2 = read_transitions(path, chunk_size=16), read_transitions(path, chunk_size=16)
    assert list(G1.nodes(data=True)) == list(G2.nodes(data=True))
    assert list(G1.edges(data=True)) == list(G2.edges(data=True))


def test_graph_argument_adds_and_declares_actions(tmp_path):
    rows = [(0, 1, 1), (1, 1, 2)]
    path = write_csv(tmp_path / "t.csv", ["state", "action", "next_state"], rows)
    G = transition_graph([(0, 1, 1)])
    out = read_transitions(path, graph=G, actions=[0, 1, 2])
    assert out is G
    assert triple_counts(G) == {(0, 1, 1): 2, (1, 1, 2): 1}
    assert G.graph["actions"] == {0, 1, 2}
    with pytest.raises(TypeError, match="graph must be a networkx.DiGraph"):
        read_transitions(path, graph=nx.Graph())


def test_iter_transition_chunks_shapes(tmp_path):
    rows = [(0, 1, 1.0, 1), (1, 1, 0.0, 2), (2, 0, 1.0, 1)]
    path = write_csv(tmp_path / "t.csv", ["state", "action", "reward", "next_state"], rows)
    chunks = list(iter_transition_chunks(path, chunk_size=2))
    assert [c.dtype for c in chunks] == [np.int64, np.int64]
    assert np.concatenate(chunks).tolist() == [[0, 1, 1], [1, 1, 2], [2, 0, 1]]
    with_r = list(iter_transition_chunks(path, reward="reward"))
    assert with_r == [[(0, 1, 1.0, 1), (1, 1, 0.0, 2), (2, 0, 1.0, 1)]]
    G = nx.DiGraph()
    for chunk in iter_transition_chunks(path, reward="reward", chunk_size=1):
        from ogahc_nx.sample_graph import add_transitions

        add_transitions(G, chunk)
    assert triple_counts(G) == {(0, 1, 1): 1, (1, 1, 2): 1, (2, 0, 1): 1}


def test_missing_path(tmp_path):
    with pytest.raises(FileNotFoundError, match="nope.csv"):
        read_transitions(tmp_path / "nope.csv")


@pytest.mark.parametrize("fmt", ["csv", "jsonl", "parquet", "npz"])
def test_missing_column(tmp_path, fmt):
    path = WRITERS[fmt](tmp_path / f"t.{fmt}", ["state", "act", "next_state"], [(0, 1, 1)])
    with pytest.raises(TransitionFileError, match=r"t\.\w+.*column 'action'") as info:
        read_transitions(path)
    assert info.value.column == "action"
    assert str(path) in str(info.value)
    if fmt == "jsonl":
        assert info.value.location == "line 1"


@pytest.mark.parametrize(
    "fmt, rows, where, column",
    [
        ("csv", [(0, 1, 1), (1, None, 2)], "line 3", "action"),
        ("csv", [(0.5, 1, 1.0), (1.0, 1, "nan")], "line 3", "next_state"),
        ("csv", [("a", 1, "b"), ("", 1, "b")], "line 3", "state"),
        ("jsonl", [(0, 1, 1), (1, 1, None)], "line 2", "next_state"),
        ("jsonl", [(0, 1, 1), (1, "", 2)], "line 2", "action"),
        ("parquet", [(0, 1, 1), (None, 1, 2), (1, 1, 2)], "row 1", "state"),
        ("parquet", [(0.5, 1, 1.0), (1.0, 1, float("nan"))], "row 1", "next_state"),
        ("npz", [(0.5, 1, 1.0), (float("nan"), 1, 2.0)], "row 1", "state"),
    ],
)
def test_missing_value(tmp_path, fmt, rows, where, column):
    path = WRITERS[fmt](tmp_path / f"t.{fmt}", HEADER, rows)
    G = transition_graph([("x", "y", "z")])
    before = triple_counts(G)
    with pytest.raises(TransitionFileError) as info:
        read_transitions(path, graph=G, chunk_size=1)
    message = str(info.value)
    assert str(path) in message and where in message and repr(column) in message
    assert "missing or non-finite value" in message
    assert (info.value.location, info.value.column) == (where, column)
    assert triple_counts(G) == before and len(G) == 2  # left as it was


@pytest.mark.parametrize("fmt", ["csv", "jsonl", "npz", "parquet"])
def test_empty_file(tmp_path, fmt):
    if fmt in ("csv", "jsonl"):
        empty = tmp_path / f"empty.{fmt}"
        empty.write_text("")
        with pytest.raises(TransitionFileError, match=r"empty\.\w+.*empty"):
            read_transitions(empty)
    path = WRITERS[fmt](tmp_path / f"t.{fmt}", HEADER, []) if fmt != "npz" else None
    if fmt == "npz":
        path = tmp_path / "t.npz"
        np.savez(path, state=np.array([], int), action=np.array([], int),
                 next_state=np.array([], int))
    if fmt == "jsonl":
        return  # an empty JSON Lines file is the only empty form
    with pytest.raises(TransitionFileError, match="no data rows"):
        read_transitions(path)


def test_no_transition(tmp_path):
    path = write_csv(tmp_path / "ep.csv", ["episode", "state", "action"], [(0, 1, 1), (1, 2, 2)])
    with pytest.raises(TransitionFileError, match="no transitions"):
        read_transitions(path, episode="episode")


def test_unreadable_files(tmp_path):
    bad = tmp_path / "t.parquet"
    bad.write_text("state,action,next_state\n")
    with pytest.raises(TransitionFileError, match=r"t\.parquet.*Parquet"):
        read_transitions(bad)
    bad = tmp_path / "t.npz"
    bad.write_text("not a zip")
    with pytest.raises(TransitionFileError, match=r"t\.npz.*npz"):
        read_transitions(bad)


def test_graph_unchanged_after_error_in_a_later_chunk(tmp_path):
    rows = random_walk(100, seed=7) + [(0, None, 1)]
    path = write_csv(tmp_path / "t.csv", HEADER, rows)
    G = transition_graph([(0, 1, 1)])
    with pytest.raises(TransitionFileError, match="line 102"):
        read_transitions(path, graph=G, chunk_size=10)
    assert triple_counts(G) == {(0, 1, 1): 1}
    assert node_counts(G) == {0: {1: 1}, 1: {}}


def test_argument_errors(tmp_path):
    path = write_csv(tmp_path / "t.csv", HEADER, [(0, 1, 1)])
    with pytest.raises(ValueError, match="chunk_size must be a positive integer"):
        read_transitions(path, chunk_size=0)
    with pytest.raises(TypeError, match="state must be a column name"):
        read_transitions(path, state=3)
    with pytest.raises(TypeError, match="action must be a column name"):
        read_transitions(path, action=["action"])
