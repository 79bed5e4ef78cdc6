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
