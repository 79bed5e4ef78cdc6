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


def test_float32_and_float64_of_one_number_are_not_two_states(tmp_path):
    # float32 0.1 and float64 0.1 are different numbers: they made the states 0.1 and
    # 0.10000000149011612.
    path = tmp_path / "p.npz"
    np.savez(path, state=np.array([0.1, 0.2], np.float32), action=[0, 0],
             next_state=np.array([0.2, 0.1]))
    with pytest.raises(TransitionFileError, match="row 0, column 'next_state': the float64 "
                       "value 0.2 cannot be held by float32"):
        read_transitions(path)
    np.savez(path, state=np.array([0.1, 0.2]), action=[0, 0],
             next_state=np.array([0.2, 0.1], np.float32))
    with pytest.raises(TransitionFileError, match="column 'next_state': holds float32 values "
                       "but column 'state' held the float64 value 0.1"):
        read_transitions(path)


def test_float32_and_float64_with_exact_values_are_the_same_states(tmp_path):
    path = tmp_path / "p.npz"
    values = [0.5, 0.25, 3.0, np.float32(0.1).item()]
    np.savez(path, state=np.array(values, np.float32), action=[0] * 4,
             next_state=np.array(values[1:] + values[:1]))
    G = read_transitions(path, chunk_size=1)
    assert sorted(G) == sorted(values) and G.number_of_edges() == 4


def test_float16_and_float64_tuple_states(tmp_path):
    path = tmp_path / "xy.npz"
    np.savez(path, state=np.array([[0.5, 1.0], [1.5, 2.0]], np.float16), action=[0, 0],
             next_state=np.array([[1.5, 2.0], [0.5, 1e10]]))
    with pytest.raises(TransitionFileError, match="value 10000000000.0 cannot be held by float16"):
        read_transitions(path)


def test_npz_state_of_no_columns_is_an_error(tmp_path):
    path = tmp_path / "t.npz"
    np.savez(path, state=np.zeros((3, 0)), action=[0, 0, 0], next_state=np.zeros((3, 0)))
    with pytest.raises(TransitionFileError, match=r"column 'state': .*got shape \(3, 0\)"):
        read_transitions(path)


@pytest.mark.parametrize("obs", [np.arange(6).reshape(3, 2), np.arange(3)])
def test_one_member_as_state_and_next_state_is_a_parameter_error(tmp_path, obs):
    from ogahc_nx.errors import ParameterError

    path = tmp_path / "t.npz"
    np.savez(path, obs=obs, action=[0, 0, 0])
    with pytest.raises(ParameterError, match="next_state='obs' names the same column"):
        read_transitions(path, state="obs", next_state="obs")
