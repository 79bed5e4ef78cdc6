"""Tests of ogahc_nx.io: JSON Lines files."""
from collections import Counter

import pytest

from ogahc_nx.io import (
    TransitionFileError,
    read_transitions,
)

from io_files import (
    triple_counts,
    write_jsonl,
    write_parquet,
    HEADER,
)

pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")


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


def _lines(path, rows, header=HEADER):
    import json

    path.write_text("".join(json.dumps(dict(zip(header, r))) + "\n" for r in rows))
    return path


def _as_floats(counts):
    return {tuple(float(v) if isinstance(v, int) else v for v in k): n
            for k, n in counts.items()}


@pytest.mark.parametrize("float_at", [0, 1, 40, 99])
@pytest.mark.parametrize("chunk_size", [1, 3, 1 << 18])
def test_integers_and_floats_mix_wherever_the_first_float_is(tmp_path, float_at, chunk_size):
    # The documented rule: integers may mix with floats. It held only when both met in
    # one chunk of one column: state 0.5 with integer successors failed at line 1, one
    # float after a chunk of integers failed.
    rows = [(i % 7, i % 2, (i + 1) % 7) for i in range(100)]
    rows[float_at] = (0.5, rows[float_at][1], rows[float_at][2])
    path = _lines(tmp_path / "mix.jsonl", rows)
    G = read_transitions(path, chunk_size=chunk_size)
    assert triple_counts(G) == _as_floats(Counter(rows)) and all(type(s) is float for s in G)
    episodes = _lines(tmp_path / "ep.jsonl", [(0, r[0], r[1]) for r in rows],
                      ["episode", "state", "action"])
    G = read_transitions(episodes, episode="episode", chunk_size=chunk_size)
    assert all(type(s) is float for s in G) and 0.5 in G and len(G) == 8


@pytest.mark.parametrize("chunk_size", [1, 4, 1 << 18])
def test_integers_and_floats_mix_in_tuple_states_and_actions(tmp_path, chunk_size):
    rows = [(1, 2, 0, 2, 2), (2, 2, 1, 3, 2), (3, 2, 0.5, 3, 2.5), (3, 2.5, 1, 1, 2)]
    path = _lines(tmp_path / "xy.jsonl", rows, ["x", "y", "action", "nx", "ny"])
    G = read_transitions(path, state=["x", "y"], next_state=["nx", "ny"], chunk_size=chunk_size)
    assert triple_counts(G) == {((1, 2.0), 0.0, (2, 2.0)): 1, ((2, 2.0), 1.0, (3, 2.0)): 1,
                                ((3, 2.0), 0.5, (3, 2.5)): 1, ((3, 2.5), 1.0, (1, 2.0)): 1}
    assert all(type(x) is int and type(y) is float for x, y in G)  # only y has a float
    assert all(type(a) is float for _, _, ac in G.edges(data="action_counts") for a in ac)


@pytest.mark.parametrize("chunk_size", [1, 1 << 18])
@pytest.mark.parametrize("float_first", [True, False])
def test_an_integer_a_float_cannot_hold_with_floats_is_an_error_anywhere(tmp_path, chunk_size,
                                                                           float_first):
    rows = [(0.5, 0, 1), (1, 0, 2**63 + 1)] if float_first else [(2**63 + 1, 0, 1), (1, 0, 0.5)]
    path = _lines(tmp_path / "big.jsonl", rows)
    with pytest.raises(TransitionFileError, match="9223372036854775809 cannot be kept exactly"):
        read_transitions(path, chunk_size=chunk_size)


def test_booleans_still_do_not_mix_with_numbers(tmp_path):
    path = _lines(tmp_path / "b.jsonl", [(1, 0, 2), (2, 0, True)])
    with pytest.raises(TransitionFileError, match="line 2, column 'next_state'"):
        read_transitions(path, chunk_size=1)
