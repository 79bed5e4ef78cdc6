"""Tests of ogahc_nx.io: reading transition files and episode records."""
import json
import sys
from collections import Counter
from types import SimpleNamespace

import networkx as nx
import numpy as np
import pytest

from ogahc_nx.io import (
    TransitionFileError,
    episode_transitions,
    from_episodes,
    iter_transition_chunks,
    read_transitions,
)
from ogahc_nx.sample_graph import transition_graph

pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")


# --------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------


def triple_counts(G):
    """{(s, a, s'): N(s, a, s')} of a transition graph."""
    return {
        (s, a, t): n for s, t, ac in G.edges(data="action_counts") for a, n in ac.items()
    }


def node_counts(G):
    return {s: dict(ac) for s, ac in G.nodes(data="action_counts")}


def assert_same_graph(G, H):
    assert triple_counts(G) == triple_counts(H)
    assert node_counts(G) == node_counts(H)
    assert set(G) == set(H)
    assert G.graph["actions"] == H.graph["actions"]


def write_csv(path, header, rows, sep=","):
    with open(path, "w") as f:
        f.write(sep.join(header) + "\n")
        for row in rows:
            f.write(sep.join("" if v is None else str(v) for v in row) + "\n")
    return path


def write_jsonl(path, header, rows):
    with open(path, "w") as f:
        for row in rows:
            f.write(json.dumps(dict(zip(header, row))) + "\n")
    return path


def write_parquet(path, header, rows):
    cols = list(zip(*rows)) if rows else [[] for _ in header]
    pq.write_table(pa.table({h: list(c) for h, c in zip(header, cols)}), path)
    return path


def write_npz(path, header, rows):
    cols = list(zip(*rows))
    np.savez(path, **{h: np.array(c) for h, c in zip(header, cols)})
    return path


WRITERS = {"csv": write_csv, "jsonl": write_jsonl, "parquet": write_parquet, "npz": write_npz}


def random_walk(n, seed, width=6):
    """Transitions of a random walk on a width x width grid (integer states)."""
    rng = np.random.default_rng(seed)
    moves = np.array([-width, 1, width, -1])
    s, rows = 0, []
    for a in rng.integers(0, 4, n).tolist():
        t = s + int(moves[a])
        if not 0 <= t < width * width or (a in (1, 3) and t // width != s // width):
            t = s
        rows.append((s, a, t))
        s = t
    return rows


def random_episodes(seed, n_episodes=6, max_len=9):
    """Episode rows (episode, state, action) and the transitions they make."""
    rng = np.random.default_rng(seed)
    rows, transitions = [], []
    for ep in range(n_episodes):
        length = int(rng.integers(1, max_len))
        states = rng.integers(0, 5, length).tolist()
        acts = rng.integers(0, 3, length).tolist()
        for t in range(length):
            rows.append((100 + ep, states[t], acts[t]))
            if t + 1 < length:
                transitions.append((states[t], acts[t], states[t + 1]))
    return rows, transitions


# --------------------------------------------------------------------------------------
# each format gives the graph of the same transitions
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("fmt", ["csv", "jsonl", "parquet", "npz"])
@pytest.mark.parametrize("chunk_size", [1, 7, 1 << 20])
def test_formats_give_the_transition_graph(tmp_path, fmt, chunk_size):
    rows = random_walk(500, seed=1)
    path = WRITERS[fmt](tmp_path / f"walk.{fmt}", ["state", "action", "next_state"], rows)
    G = read_transitions(path, chunk_size=chunk_size)
    assert_same_graph(G, transition_graph(rows))
    assert all(type(s) is int for s in G)
    assert all(type(a) is int for a in G.graph["actions"])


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


def test_npz_two_dimensional_states_are_tuples(tmp_path):
    path = tmp_path / "xy.npz"
    np.savez(path, state=np.array([[0, 0], [0, 1]]), action=np.array([2, 2]),
             next_state=np.array([[0, 1], [0, 2]]))
    G = read_transitions(path)
    assert triple_counts(G) == {((0, 0), 2, (0, 1)): 1, ((0, 1), 2, (0, 2)): 1}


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


# --------------------------------------------------------------------------------------
# episode rows
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("fmt", ["csv", "jsonl", "parquet", "npz"])
def test_episode_rows_do_not_depend_on_chunk_size(tmp_path, fmt):
    rows, transitions = random_episodes(seed=4)
    path = WRITERS[fmt](tmp_path / f"ep.{fmt}", ["episode", "state", "action"], rows)
    expected = Counter(transitions)
    for chunk_size in (1, 2, 3, 5, len(rows) - 1, len(rows), 1 << 20):
        G = read_transitions(path, episode="episode", chunk_size=chunk_size)
        assert triple_counts(G) == expected, chunk_size
        streamed = Counter()
        for chunk in iter_transition_chunks(path, episode="episode", chunk_size=chunk_size):
            assert len(chunk) <= chunk_size + 1
            streamed.update(map(tuple, chunk.tolist()))
        assert streamed == expected, chunk_size


def test_episode_rows_order_and_boundaries(tmp_path):
    # A one-step episode makes no transition; the same state in the next episode does
    # not join it.
    rows = [(1, "a", 0), (1, "b", 1), (2, "b", 0), (3, "c", 1), (3, "a", 1), (3, "b", 0)]
    path = write_csv(tmp_path / "ep.csv", ["episode", "state", "action"], rows)
    G = read_transitions(path, episode="episode", chunk_size=2)
    assert triple_counts(G) == {("a", 0, "b"): 1, ("c", 1, "a"): 1, ("a", 1, "b"): 1}
    # Chunks of rows [1a 1b | 2b 3c | 3a 3b]: the middle one makes no transition (and is
    # skipped), the last one starts with the row carried over from the middle one.
    assert list(iter_transition_chunks(path, episode="episode", chunk_size=2)) == [
        [("a", 0, "b")], [("c", 1, "a"), ("a", 1, "b")]
    ]


@pytest.mark.parametrize("fmt", ["csv", "jsonl", "parquet"])
def test_episode_last_action_may_be_missing(tmp_path, fmt):
    rows = [(0, 5, 1), (0, 6, 1), (0, 7, None), (1, 5, 0), (1, 4, None)]
    path = WRITERS[fmt](tmp_path / f"ep.{fmt}", ["episode", "state", "action"], rows)
    for chunk_size in (1, 2, 3, 100):
        G = read_transitions(path, episode="episode", chunk_size=chunk_size)
        assert triple_counts(G) == {(5, 1, 6): 1, (6, 1, 7): 1, (5, 0, 4): 1}


@pytest.mark.parametrize("chunk_size", [1, 2, 100])
def test_episode_missing_action_inside_episode(tmp_path, chunk_size):
    rows = [(0, 5, 1), (0, 6, None), (0, 7, 1), (0, 8, None)]
    path = write_csv(tmp_path / "ep.csv", ["episode", "state", "action"], rows)
    with pytest.raises(TransitionFileError, match=r"ep\.csv, line 3, column 'action'"):
        read_transitions(path, episode="episode", chunk_size=chunk_size)


@pytest.mark.parametrize("chunk_size", [1, 2, 100])
def test_episode_rows_must_be_contiguous(tmp_path, chunk_size):
    rows = [(0, 5, 1), (0, 6, 1), (1, 5, 0), (0, 7, 0)]
    path = write_csv(tmp_path / "ep.csv", ["episode", "state", "action"], rows)
    with pytest.raises(
        TransitionFileError, match=r"line 5, column 'episode': episode 0 appears again"
    ):
        read_transitions(path, episode="episode", chunk_size=chunk_size)


def test_episode_with_next_state_is_refused(tmp_path):
    path = write_csv(tmp_path / "ep.csv", ["episode", "state", "action"], [(0, 1, 1)])
    with pytest.raises(ValueError, match="next_state cannot be given with episode"):
        read_transitions(path, episode="episode", next_state="state")


def test_episode_multi_column_states(tmp_path):
    rows = [(0, 0, 0, "E"), (0, 1, 0, "S"), (0, 1, 1, None), (1, 0, 0, "S"), (1, 0, 1, "E")]
    path = write_parquet(tmp_path / "ep.parquet", ["episode", "x", "y", "action"], rows)
    G = read_transitions(path, state=["x", "y"], episode="episode", chunk_size=2)
    assert triple_counts(G) == {
        ((0, 0), "E", (1, 0)): 1, ((1, 0), "S", (1, 1)): 1, ((0, 0), "S", (0, 1)): 1
    }


def test_parquet_directory_is_one_dataset(tmp_path):
    rows, transitions = random_episodes(seed=5, n_episodes=8)
    folder = tmp_path / "steps"
    folder.mkdir()
    # Episodes run on across the files; file names sort in row order.
    parts = [rows[:7], rows[7:8], rows[8:20], rows[20:]]
    for i, part in enumerate(parts):
        write_parquet(folder / f"part-{i:03d}.parquet", ["episode", "state", "action"], part)
    (folder / "_SUCCESS").write_text("")
    for chunk_size in (1, 4, 1000):
        G = read_transitions(folder, episode="episode", chunk_size=chunk_size)
        assert triple_counts(G) == Counter(transitions)
    flat = random_walk(200, seed=6)
    flat_dir = tmp_path / "flat"
    flat_dir.mkdir()
    for i in range(0, 200, 64):
        write_parquet(flat_dir / f"{i:04d}.parquet", ["state", "action", "next_state"],
                      flat[i:i + 64])
    assert_same_graph(read_transitions(flat_dir, format="parquet"), transition_graph(flat))


# --------------------------------------------------------------------------------------
# chunks
# --------------------------------------------------------------------------------------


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


# --------------------------------------------------------------------------------------
# bad input: one clear error naming file, line/row and column
# --------------------------------------------------------------------------------------

HEADER = ["state", "action", "next_state"]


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
    assert "missing value" in message
    assert (info.value.location, info.value.column) == (where, column)
    assert triple_counts(G) == before and len(G) == 2  # left as it was


def test_ragged_csv_row(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text("state,action,next_state\n0,1,1\n1,1,2\n2,1\n3,1,4\n")
    with pytest.raises(TransitionFileError, match=r"t\.csv, line 4: ragged row: 2 fields"):
        read_transitions(path)
    path.write_text("state,action,next_state\n0,1,1\n1,1,2,9\n")
    with pytest.raises(TransitionFileError, match="line 3: ragged row: 4 fields"):
        read_transitions(path)


def test_ragged_npz(tmp_path):
    path = tmp_path / "t.npz"
    np.savez(path, state=[0, 1, 2], action=[0, 0], next_state=[1, 2, 0])
    with pytest.raises(TransitionFileError, match=r"t\.npz, row 2, column 'action'.*ragged"):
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


@pytest.mark.parametrize(
    "line, column, problem",
    [
        ('{"state": [0, 1], "action": 1, "next_state": 2}', "state", "is a JSON list"),
        ('{"state": 1, "action": "up", "next_state": 2}', "action", "keep one type"),
        ('{"state": 1, "action": 1, "next_state": {"a": 1}}', "next_state", "is a JSON dict"),
    ],
)
def test_jsonl_wrong_type(tmp_path, line, column, problem):
    path = tmp_path / "t.jsonl"
    path.write_text('{"state": 0, "action": 1, "next_state": 1}\n' + line + "\n")
    with pytest.raises(TransitionFileError, match=problem) as info:
        read_transitions(path)
    assert (info.value.location, info.value.column) == ("line 2", column)


def test_jsonl_type_change_across_chunks(tmp_path):
    path = write_jsonl(tmp_path / "t.jsonl", HEADER, [(0, 1, 1), (1, 1, 2), ("a", 1, 2)])
    with pytest.raises(TransitionFileError, match="line 3, column 'state'.*one type"):
        read_transitions(path, chunk_size=2)


def test_jsonl_bad_json(tmp_path):
    path = tmp_path / "t.jsonl"
    path.write_text('{"state": 0, "action": 1, "next_state": 1}\n\n{"state": 0,\n')
    with pytest.raises(TransitionFileError, match=r"t\.jsonl, line 3: not valid JSON"):
        read_transitions(path)


def test_state_and_next_state_types_must_agree(tmp_path):
    path = write_parquet(tmp_path / "t.parquet", HEADER, [(0, 1, "a")])
    with pytest.raises(TransitionFileError, match="'next_state': holds strings but column 'state'"):
        read_transitions(path)


def test_parquet_wrong_column_type(tmp_path):
    path = tmp_path / "t.parquet"
    pq.write_table(pa.table({"state": [[0, 1]], "action": [1], "next_state": [[1, 1]]}), path)
    with pytest.raises(TransitionFileError, match="column 'state': has type list"):
        read_transitions(path)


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


def test_parquet_needs_the_io_extra(tmp_path, monkeypatch):
    path = write_parquet(tmp_path / "t.parquet", HEADER, [(0, 1, 1)])
    monkeypatch.setitem(sys.modules, "pyarrow", None)
    with pytest.raises(ImportError, match=r"ogahc_nx\[io\]"):
        read_transitions(path)
    # formats of the core need no extra
    npz = write_npz(tmp_path / "t.npz", HEADER, [(0, 1, 1)])
    assert triple_counts(read_transitions(npz)) == {(0, 1, 1): 1}


# --------------------------------------------------------------------------------------
# episode records (Minari's EpisodeData shape)
# --------------------------------------------------------------------------------------


def test_from_episodes_objects_and_dicts():
    ep1 = SimpleNamespace(
        id=0,
        observations=np.array([0, 4, 8, 9], dtype=np.int64),
        actions=np.array([1, 1, 2]),
        rewards=np.zeros(3),
        terminations=np.array([False, False, True]),
        truncations=np.array([False, False, False]),
    )
    ep2 = {"observations": [0, 1], "actions": [np.int64(2)]}
    transitions = list(episode_transitions([ep1, ep2]))
    assert transitions == [(0, 1, 4), (4, 1, 8), (8, 2, 9), (0, 2, 1)]
    assert all(type(x) is int for t in transitions for x in t)
    G = from_episodes([ep1, ep2], actions=range(4))
    assert triple_counts(G) == Counter(transitions)
    assert G.graph["actions"] == {0, 1, 2, 3}


def test_from_episodes_array_and_dict_observations():
    ep = {"observations": np.array([[0.0, 1.0], [0.5, 1.0]]), "actions": np.array([[1, 0]])}
    assert list(episode_transitions([ep])) == [((0.0, 1.0), (1, 0), (0.5, 1.0))]
    dict_ep = {
        "observations": {"pos": np.array([0, 1, 2]), "key": np.array([0, 0, 1])},
        "actions": np.array([3, 3]),
    }
    with pytest.raises(TypeError, match="pass state_fn"):
        list(episode_transitions([dict_ep]))
    fn = lambda o: (int(o["pos"]), bool(o["key"]))  # noqa: E731
    assert list(episode_transitions([dict_ep], state_fn=fn)) == [
        ((0, False), 3, (1, False)), ((1, False), 3, (2, True))
    ]


def test_from_episodes_graph_argument():
    G = transition_graph([(0, 1, 1)])
    out = from_episodes([{"observations": [0, 1, 0], "actions": [1, 0]}], graph=G)
    assert out is G
    assert triple_counts(G) == {(0, 1, 1): 2, (1, 0, 0): 1}
    bad = [{"observations": [0, 1], "actions": [1]}, {"observations": [0], "actions": [1]}]
    with pytest.raises(ValueError, match="episode 1"):
        from_episodes(bad, graph=G)
    assert triple_counts(G) == {(0, 1, 1): 2, (1, 0, 0): 1}


@pytest.mark.parametrize(
    "episode, error, match",
    [
        ({"observations": [0, 1], "actions": [1, 1]}, ValueError, "one entry more"),
        ({"observations": [0, 1, 2], "actions": [1, 1], "terminations": [True, False]},
         ValueError, r"terminations\[0\] is true before the last step"),
        ({"observations": [0, 1, 2], "actions": [1, 1], "truncations": [False]},
         ValueError, "truncations must have one entry per action"),
        ({"observations": [0, 1]}, TypeError, "has no 'actions'"),
        ({"id": 7, "observations": [{}, {}], "actions": [1]}, TypeError,
         r"episode 0 \(id 7\), step 0: state \{\} is not hashable"),
    ],
)
def test_from_episodes_errors(episode, error, match):
    with pytest.raises(error, match=match):
        from_episodes([episode])


def test_from_episodes_empty():
    with pytest.raises(ValueError, match="no transition"):
        from_episodes([])


@pytest.mark.filterwarnings("ignore::UserWarning")
def test_minari_dataset(tmp_path, monkeypatch):
    """A tiny Minari data set created locally (nothing downloaded) loads as it is."""
    minari = pytest.importorskip("minari")
    gym = pytest.importorskip("gymnasium")
    from minari.data_collector import EpisodeBuffer

    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    env = gym.make("FrozenLake-v1", is_slippery=False)
    env.action_space.seed(0)
    buffers, steps = [], 0
    for episode in range(5):
        obs, _ = env.reset(seed=episode)
        record = dict(observations=[obs], actions=[], rewards=[], terminations=[],
                      truncations=[])
        done = False
        while not done:
            action = env.action_space.sample()
            obs, reward, terminated, truncated, _ = env.step(action)
            for key, value in zip(
                ["observations", "actions", "rewards", "terminations", "truncations"],
                [obs, action, reward, terminated, truncated],
            ):
                record[key].append(value)
            done = terminated or truncated
            steps += 1
        buffers.append(EpisodeBuffer(id=episode, infos={}, **record))
    # (Minari's DataCollector would need jax; building the buffers directly does not.)
    minari.create_dataset_from_buffers(
        "ogahc/frozenlake-random-v0", buffers, env=env, eval_env=env,
        algorithm_name="random", author="ogahc_nx tests", data_format="arrow",
    )
    dataset = minari.load_dataset("ogahc/frozenlake-random-v0")
    assert dataset.total_steps == steps
    G = from_episodes(dataset)
    assert sum(triple_counts(G).values()) == steps
    assert all(type(s) is int for s in G)
    P = env.unwrapped.P
    for s, a, t in triple_counts(G):
        assert [succ for _, succ, _, _ in P[s][a]] == [t]
    env.close()


# --------------------------------------------------------------------------------------
# CSV without pyarrow: the standard-library reader gives the same results and errors
# --------------------------------------------------------------------------------------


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
    path.write_text("x,y,action,nx,ny\n0,0,up,0,1\n0,1,down,0,0\n0.5,1,up,1,1\n")
    with pytest.raises(TransitionFileError, match="line 4, column 'x'.*must keep one type"):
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
    path.write_text("state,action,next_state\n0,1,1\n1,up,2\n")
    with pytest.raises(TransitionFileError) as info:
        read_transitions(path, chunk_size=1)
    assert (info.value.location, info.value.column) == ("line 3", "action")
