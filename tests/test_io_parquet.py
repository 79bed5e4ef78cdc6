"""Tests of ogahc_nx.io: Parquet files and data sets."""
import sys
from collections import Counter

import pytest

from ogahc_nx.io import (
    TransitionFileError,
    read_transitions,
)
from ogahc_nx.sample_graph import transition_graph

from io_files import (
    triple_counts,
    assert_same_graph,
    write_parquet,
    write_npz,
    random_walk,
    random_episodes,
    HEADER,
)

pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")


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


def test_parquet_wrong_column_type(tmp_path):
    path = tmp_path / "t.parquet"
    pq.write_table(pa.table({"state": [[0, 1]], "action": [1], "next_state": [[1, 1]]}), path)
    with pytest.raises(TransitionFileError, match="column 'state': has type list"):
        read_transitions(path)


def test_parquet_needs_the_io_extra(tmp_path, monkeypatch):
    path = write_parquet(tmp_path / "t.parquet", HEADER, [(0, 1, 1)])
    monkeypatch.setitem(sys.modules, "pyarrow", None)
    with pytest.raises(ImportError, match=r"ogahc_nx\[io\]"):
        read_transitions(path)
    # formats of the core need no extra
    npz = write_npz(tmp_path / "t.npz", HEADER, [(0, 1, 1)])
    assert triple_counts(read_transitions(npz)) == {(0, 1, 1): 1}


def test_dataset_files_are_read_in_natural_order(tmp_path):
    # part-2 before part-10: in text order episodes would run 19 -> 100 and 119 -> 20.
    folder = tmp_path / "steps"
    folder.mkdir()
    for k in range(12):
        pq.write_table(pa.table({"episode": [0] * 10, "state": list(range(10 * k, 10 * k + 10)),
                                 "action": [0] * 10}), folder / f"part-{k}.parquet")
    pq.write_metadata(pa.schema([("episode", pa.int64())]), folder / "_common_metadata")
    G = read_transitions(folder, episode="episode")
    assert sorted(G.edges) == [(s, s + 1) for s in range(119)]


def test_natural_key_orders_digit_runs_as_numbers():
    from ogahc_nx.io.parquet import natural_key

    names = ["p10/a.pq", "p2/a10.pq", "p2/a9.pq", "p1.pq", "p01.pq"]
    assert sorted(names, key=natural_key) == ["p01.pq", "p1.pq", "p2/a9.pq", "p2/a10.pq",
                                              "p10/a.pq"]


@pytest.mark.parametrize("first, second, kinds", [
    ([1, 2], ["007", "2"], "strings .* integers"),
    ([1.5, 2.5], [True, False], "booleans .* floats"),
])
def test_dataset_files_of_different_column_types_are_refused(tmp_path, first, second, kinds):
    folder = tmp_path / "mix"
    folder.mkdir()
    pq.write_table(pa.table({"state": first, "action": [0, 0], "next_state": first[::-1]}),
                   folder / "a.parquet")
    pq.write_table(pa.table({"state": second, "action": [0, 0], "next_state": second[::-1]}),
                   folder / "b.parquet")
    with pytest.raises(TransitionFileError, match=f"b.parquet, column 'state': holds {kinds}"):
        read_transitions(folder)


def test_dataset_files_of_int32_and_int64_are_read_exactly(tmp_path):
    folder = tmp_path / "widths"
    folder.mkdir()
    pq.write_table(pa.table({"state": pa.array([1, 2], pa.int32()), "action": [0, 0],
                             "next_state": pa.array([2, 3], pa.int32())}), folder / "a.parquet")
    pq.write_table(pa.table({"state": [3, 2**40], "action": [0, 0], "next_state": [2**40, 1]}),
                   folder / "b.parquet")
    G = read_transitions(folder)
    assert triple_counts(G) == {(1, 0, 2): 1, (2, 0, 3): 1, (3, 0, 2**40): 1, (2**40, 0, 1): 1}


def test_float32_and_float64_files_of_one_data_set(tmp_path):
    folder = tmp_path / "floats"
    folder.mkdir()
    pq.write_table(pa.table({"state": [0.5], "action": [0], "next_state": [0.1]}),
                   folder / "part-1.parquet")
    pq.write_table(pa.table({"state": pa.array([0.1], pa.float32()), "action": [0],
                             "next_state": pa.array([0.5], pa.float32())}), folder / "part-2.parquet")
    with pytest.raises(TransitionFileError, match="part-2.parquet, row 0, column 'state': holds "
                       "float32 values but column 'state' held the float64 value 0.1"):
        read_transitions(folder)
