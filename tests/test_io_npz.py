"""Tests of ogahc_nx.io: NumPy .npz archives."""
import numpy as np
import pytest

from ogahc_nx.io import (
    TransitionFileError,
    read_transitions,
)

from io_files import (
    triple_counts,
)

pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")


def test_npz_two_dimensional_states_are_tuples(tmp_path):
    path = tmp_path / "xy.npz"
    np.savez(path, state=np.array([[0, 0], [0, 1]]), action=np.array([2, 2]),
             next_state=np.array([[0, 1], [0, 2]]))
    G = read_transitions(path)
    assert triple_counts(G) == {((0, 0), 2, (0, 1)): 1, ((0, 1), 2, (0, 2)): 1}


def test_ragged_npz(tmp_path):
    path = tmp_path / "t.npz"
    np.savez(path, state=[0, 1, 2], action=[0, 0], next_state=[1, 2, 0])
    with pytest.raises(TransitionFileError, match=r"t\.npz, row 2, column 'action'.*ragged"):
        read_transitions(path)
